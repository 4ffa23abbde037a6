/* ringclimb — batch entry point of the beam-aware centring estimate (rc_centring.h), for the test
 * library and the target's vector tests only (never linked into a node image).  Arrays are flat
 * and row-major, as in rc_batch.h. */
#ifndef RC_BATCH_BEAM_H
#define RC_BATCH_BEAM_H

#include "rc_centring.h"

/* n reading triples d_um[3n], one cone half-angle for all -> out[6n] = dx_um, dy_um, r_um, dx_q8,
 * dy_q8, r_q8 (zeros where code != RC_OK); code[n] */
void rc_batch_fit_beam(const rc_robot_t *robot, size_t n, const int32_t *d_um,
                       int32_t beam_half_angle_mdeg, int32_t *out, int32_t *code);

#endif
