/* ringclimb — batch entry points over the core's kernels, for the test library and the target's
 * vector tests only (never linked into a node image).  Arrays are flat and row-major. */
#ifndef RC_BATCH_H
#define RC_BATCH_H

#include "rc_fit.h"
#include "rc_fixed.h"
#include "rc_ik.h"
#include "rc_pose.h"

/* n poses: p_um[3n], r_q30[9n] -> len_um[6n], len_q8[6n], code[n], leg[n] */
void rc_batch_ik(const rc_robot_t *robot, size_t n, const int32_t *p_um, const int32_t *r_q30,
                 int32_t *len_um, int32_t *len_q8, int32_t *code, int32_t *leg);

/* n reading triples d_um[3n] -> out[6n] = dx_um, dy_um, r_um, dx_q8, dy_q8, r_q8; code[n] */
void rc_batch_fit(const rc_robot_t *robot, size_t n, const int32_t *d_um, int32_t *out,
                  int32_t *code);

/* n angles -> sin, cos (Q30) */
void rc_batch_sincos(size_t n, const uint32_t *bam, int32_t *sin_q30, int32_t *cos_q30);

/* n values -> correctly rounded square roots */
void rc_batch_isqrt(size_t n, const uint64_t *x, uint32_t *root);

/* n pose steps: pose (p_um[3n], r_q30[9n]) and step[3n] = dx, dy, delta -> out pose, code[n] */
void rc_batch_pose_step(size_t n, const int32_t *p_um, const int32_t *r_q30, const int32_t *step,
                        int32_t *out_p_um, int32_t *out_r_q30, int32_t *code);

/* n typed poses: p_um[3n], angles_udeg[3n] (roll, pitch, yaw) -> r_q30[9n] */
void rc_batch_euler(size_t n, const int64_t *angles_udeg, int32_t *r_q30);

#endif
