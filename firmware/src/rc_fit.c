/* ringclimb firmware core — circle-fit centring (see rc_fit.h). */
#include "rc_fit.h"

#include "rc_fixed.h"

#define RC_INV_SQRT3_Q31 1239850262 /* round(2^31 / sqrt(3)) */
#define RC_RHO_LIMIT_UM ((int32_t)1 << 19)

static uint64_t rc_uabs(int64_t x)
{
    return x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
}

/* round(num * 2^s / den) for |num| < 2^60, den > 0, using num = q den + r to stay in range. */
static int64_t rc_div_scaled(int64_t num, int64_t den, unsigned s)
{
    int64_t q = num / den;
    int64_t r = num - q * den;
    return q * ((int64_t)1 << s) + rc_div_round(r * ((int64_t)1 << s), den);
}

int rc_fit_circle3(const rc_robot_t *robot, const int32_t d_um[RC_SENSORS], rc_fit_out_t *out)
{
    if (robot == NULL || d_um == NULL || out == NULL) {
        return RC_ERR_ARG;
    }
    int64_t rho[RC_SENSORS];
    for (int i = 0; i < RC_SENSORS; ++i) {
        if (d_um[i] < robot->sensor_min_um || d_um[i] > robot->sensor_max_um) {
            return RC_ERR_RANGE;
        }
        int64_t r = (int64_t)robot->sensor_radius_um - d_um[i];
        if (r >= RC_RHO_LIMIT_UM || r <= -RC_RHO_LIMIT_UM) {
            return RC_ERR_RANGE;
        }
        rho[i] = r;
    }
    int64_t r1 = rho[0];
    int64_t r2 = rho[1];
    int64_t r3 = rho[2];
    int64_t ka = r1 * r1 - r2 * r2; /* |.| < 2^38 */
    int64_t kb = r1 * r1 - r3 * r3;
    int64_t det = 2 * (r1 * r2 + r1 * r3 + r2 * r3); /* |.| < 2^41 */
    int64_t nu = ka * (2 * r1 + r3) - kb * (2 * r1 + r2); /* |.| < 2^60 */
    int64_t ny = r2 * kb + r3 * ka;
    if (det == 0) {
        return RC_ERR_DEGENERATE;
    }
    if (det < 0) {
        det = -det;
        nu = -nu;
        ny = -ny;
    }
    /* Centre within fit_max_radius: |dy| <= Rmax and |dx| = |u|/sqrt(3) <= Rmax (tested as
     * |u| <= 2 Rmax first, exactly after the division). Rmax * det < 2^21 * 2^41. */
    uint64_t lim = (uint64_t)robot->fit_max_radius_um * (uint64_t)det;
    if (rc_uabs(ny) > lim || rc_uabs(nu) > 2u * lim) {
        return RC_ERR_DEGENERATE;
    }
    int64_t dy_q8 = rc_div_scaled(ny, det, 8u);
    int64_t u_q22 = rc_div_scaled(nu, det, 22u);
    int64_t dx_q8 = rc_mul64x32_shr_inl(u_q22, RC_INV_SQRT3_Q31, 45u);
    int64_t dx_um = rc_mul64x32_shr_inl(u_q22, RC_INV_SQRT3_Q31, 53u);
    int64_t dy_um = rc_div_round(ny, det);
    int64_t ex = dx_q8;
    int64_t ey = r1 * 256 - dy_q8;
    uint64_t s_q16 = (uint64_t)(ex * ex) + (uint64_t)(ey * ey);
    int32_t r_um = rc_round_sqrt_q16(s_q16);
    if (rc_uabs(dx_um) > (uint64_t)robot->fit_max_radius_um || r_um > robot->fit_max_radius_um) {
        return RC_ERR_DEGENERATE;
    }
    out->dx_um = (int32_t)dx_um;
    out->dy_um = (int32_t)dy_um;
    out->r_um = r_um;
    out->dx_q8 = (int32_t)dx_q8;
    out->dy_q8 = (int32_t)dy_q8;
    out->r_q8 = (int32_t)rc_isqrt64(s_q16);
    return RC_OK;
}
