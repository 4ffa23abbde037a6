/* ringclimb — batch entry points (see rc_batch.h). */
#include "rc_batch.h"

static void rc_load_pose(const int32_t *p_um, const int32_t *r_q30, size_t i, rc_pose_t *pose)
{
    for (size_t c = 0; c < 3u; ++c) {
        pose->p_um[c] = p_um[3u * i + c];
    }
    for (size_t k = 0; k < 9u; ++k) {
        pose->r.m[k] = r_q30[9u * i + k];
    }
}

void rc_batch_ik(const rc_robot_t *robot, size_t n, const int32_t *p_um, const int32_t *r_q30,
                 int32_t *len_um, int32_t *len_q8, int32_t *code, int32_t *leg)
{
    for (size_t i = 0; i < n; ++i) {
        rc_pose_t pose;
        rc_ik_out_t out;
        rc_load_pose(p_um, r_q30, i, &pose);
        code[i] = rc_ik(robot, &pose, &out);
        leg[i] = out.leg;
        for (size_t k = 0; k < (size_t)RC_LEGS; ++k) {
            len_um[6u * i + k] = out.len_um[k];
            len_q8[6u * i + k] = out.len_q8[k];
        }
    }
}

void rc_batch_fit(const rc_robot_t *robot, size_t n, const int32_t *d_um, int32_t *out,
                  int32_t *code)
{
    for (size_t i = 0; i < n; ++i) {
        rc_fit_out_t f = {0, 0, 0, 0, 0, 0};
        code[i] = rc_fit_circle3(robot, &d_um[3u * i], &f);
        out[6u * i + 0u] = f.dx_um;
        out[6u * i + 1u] = f.dy_um;
        out[6u * i + 2u] = f.r_um;
        out[6u * i + 3u] = f.dx_q8;
        out[6u * i + 4u] = f.dy_q8;
        out[6u * i + 5u] = f.r_q8;
    }
}

void rc_batch_sincos(size_t n, const uint32_t *bam, int32_t *sin_q30, int32_t *cos_q30)
{
    for (size_t i = 0; i < n; ++i) {
        rc_sincos(bam[i], &sin_q30[i], &cos_q30[i]);
    }
}

void rc_batch_isqrt(size_t n, const uint64_t *x, uint32_t *root)
{
    for (size_t i = 0; i < n; ++i) {
        root[i] = rc_isqrt64(x[i]);
    }
}

void rc_batch_pose_step(size_t n, const int32_t *p_um, const int32_t *r_q30, const int32_t *step,
                        int32_t *out_p_um, int32_t *out_r_q30, int32_t *code)
{
    for (size_t i = 0; i < n; ++i) {
        rc_pose_t in;
        rc_pose_t out;
        rc_load_pose(p_um, r_q30, i, &in);
        out = in;
        code[i] = rc_pose_step(&in, step[3u * i], step[3u * i + 1u], step[3u * i + 2u], &out);
        for (size_t c = 0; c < 3u; ++c) {
            out_p_um[3u * i + c] = out.p_um[c];
        }
        for (size_t k = 0; k < 9u; ++k) {
            out_r_q30[9u * i + k] = out.r.m[k];
        }
    }
}

void rc_batch_euler(size_t n, const int64_t *angles_udeg, int32_t *r_q30)
{
    for (size_t i = 0; i < n; ++i) {
        rc_mat3_q30_t r;
        rc_mat3_from_euler_zyx(rc_udeg_to_bam(angles_udeg[3u * i]),
                               rc_udeg_to_bam(angles_udeg[3u * i + 1u]),
                               rc_udeg_to_bam(angles_udeg[3u * i + 2u]), &r);
        for (size_t k = 0; k < 9u; ++k) {
            r_q30[9u * i + k] = r.m[k];
        }
    }
}
