/* ringclimb — batch entry point of the beam-aware centring estimate (see rc_batch_beam.h). */
#include "rc_batch_beam.h"

void rc_batch_fit_beam(const rc_robot_t *robot, size_t n, const int32_t *d_um,
                       int32_t beam_half_angle_mdeg, int32_t *out, int32_t *code)
{
    for (size_t i = 0; i < n; ++i) {
        rc_fit_out_t f = {0, 0, 0, 0, 0, 0};
        code[i] = rc_fit_beam3(robot, &d_um[3u * i], beam_half_angle_mdeg, &f);
        out[6u * i + 0u] = f.dx_um;
        out[6u * i + 1u] = f.dy_um;
        out[6u * i + 2u] = f.r_um;
        out[6u * i + 3u] = f.dx_q8;
        out[6u * i + 4u] = f.dy_q8;
        out[6u * i + 5u] = f.r_q8;
    }
}
