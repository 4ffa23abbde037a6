/* ringclimb firmware core — pose update (see rc_pose.h). */
#include "rc_pose.h"

#include "rc_fixed.h"

static bool rc_step_in_range(int32_t v)
{
    return v <= RC_POSE_STEP_MAX_UM && v >= -RC_POSE_STEP_MAX_UM;
}

int rc_pose_step(const rc_pose_t *in, int32_t dx_um, int32_t dy_um, int32_t delta_um,
                 rc_pose_t *out)
{
    if (in == NULL || out == NULL) {
        return RC_ERR_ARG;
    }
    if (!rc_step_in_range(dx_um) || !rc_step_in_range(dy_um) || !rc_step_in_range(delta_um)) {
        return RC_ERR_RANGE;
    }
    const q30_t *m = in->r.m;
    int64_t w[3];
    int32_t p[3];
    for (int c = 0; c < 3; ++c) {
        w[c] = (int64_t)m[3 * c] * dx_um + (int64_t)m[3 * c + 1] * dy_um +
               (int64_t)m[3 * c + 2] * delta_um; /* Q30 µm, |.| < 2^52 */
        int64_t pc = (int64_t)in->p_um[c] + rc_shr_round(w[c], 30u);
        if (pc > INT32_MAX || pc < INT32_MIN) {
            return RC_ERR_OVERFLOW;
        }
        p[c] = (int32_t)pc;
    }
    q30_t z[3];
    int rc = rc_vec_normalise(w, z);
    if (rc != RC_OK) {
        return rc;
    }
    if (delta_um < 0) {
        z[0] = -z[0];
        z[1] = -z[1];
        z[2] = -z[2];
    }
    q30_t y_old[3];
    rc_mat3_col(&in->r, 1, y_old);
    int64_t xv[3];
    q30_t x[3];
    rc_vec_cross_q30(y_old, z, xv);
    rc = rc_vec_normalise(xv, x);
    if (rc != RC_OK) {
        return rc;
    }
    int64_t yv[3];
    q30_t y[3];
    rc_vec_cross_q30(z, x, yv);
    rc = rc_vec_normalise(yv, y);
    if (rc != RC_OK) {
        return rc;
    }
    for (int c = 0; c < 3; ++c) {
        out->p_um[c] = p[c];
        out->r.m[3 * c] = x[c];
        out->r.m[3 * c + 1] = y[c];
        out->r.m[3 * c + 2] = z[c];
    }
    return RC_OK;
}

void rc_pose_from_euler(const int32_t p_um[3], int64_t roll_udeg, int64_t pitch_udeg,
                        int64_t yaw_udeg, rc_pose_t *out)
{
    for (int c = 0; c < 3; ++c) {
        out->p_um[c] = p_um[c];
    }
    rc_mat3_from_euler_zyx(rc_udeg_to_bam(roll_udeg), rc_udeg_to_bam(pitch_udeg),
                           rc_udeg_to_bam(yaw_udeg), &out->r);
}
