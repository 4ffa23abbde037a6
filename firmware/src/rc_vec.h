/* ringclimb firmware core — 3-vectors and 3x3 rotations in fixed point.
 *
 * rc_mat3_q30_t is row-major: m[3*row + col]; a rotation's columns are the rotated frame's axes.
 */
#ifndef RC_VEC_H
#define RC_VEC_H

#include "rc_types.h"

typedef struct {
    q30_t m[9];
} rc_mat3_q30_t;

/* a . b of two Q30 vectors, result in Q60 (int64). */
int64_t rc_vec_dot_q30(const q30_t a[3], const q30_t b[3]);

/* a x b of two Q30 vectors, result components in Q60 (int64, |.| < 2^61). */
void rc_vec_cross_q30(const q30_t a[3], const q30_t b[3], int64_t out_q60[3]);

/* Normalise any int64 vector (any common scale, |components| < 2^62) to a Q30 unit vector.
 * Returns RC_ERR_DEGENERATE for a (near) zero vector. */
int rc_vec_normalise(const int64_t v[3], q30_t out_q30[3]);

/* Column c of a rotation. */
void rc_mat3_col(const rc_mat3_q30_t *r, int c, q30_t out_q30[3]);

/* R = Rz(yaw) * Ry(pitch) * Rx(roll) from binary angles (intrinsic Z-Y-X). */
void rc_mat3_from_euler_zyx(uint32_t roll_bam, uint32_t pitch_bam, uint32_t yaw_bam,
                            rc_mat3_q30_t *out);

#endif
