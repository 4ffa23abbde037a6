/* ringclimb firmware core — inverse kinematics with the contour condition.
 *
 * A pose is the moving ring's frame expressed in the fixed ring's frame: position p_um (µm) and
 * rotation r (Q30, columns = moving ring's axes).  For ring A fixed and ring B moving, leg i joins
 * a_i (on A) to b_i (on B): v_i = p + R b_i - a_i.  Lengths are correctly rounded to the µm for the
 * internal leg vector, which itself is held at 1/256 µm.
 *
 * Contour condition, checked in this order (first failing check and leg reported):
 *   1. stroke: leg_min_um <= |v_i| <= leg_max_um           (RC_ERR_LEG_SHORT / RC_ERR_LEG_LONG)
 *   2. angle between v_i and ring A's normal <= limit      (RC_ERR_JOINT_A)
 *   3. angle between v_i and ring B's normal <= limit      (RC_ERR_JOINT_B)
 *   4. singularity guard: certified cond(J) < cond_max     (RC_ERR_SINGULAR, leg = -1)
 *
 * Singularity guard. J is the homogenised leg Jacobian, row i = [u_i, (R b_i x u_i) / r_joint].
 * With M = J^T J (normalised), the guard takes an upper bound of lambda_max(M), sets
 * s = bound / cond_max^2 (rounded up, plus rounding margins), and proves M - s I positive definite
 * by symmetric elimination (every pivot > eps).  Success certifies lambda_min > lambda_max /
 * cond_max^2, i.e. cond(J) < cond_max, so the verdict is conservative against the float64
 * reference.  Two bounds are tried in turn: trace(M) (cheap), then ||M^4||_F^(1/4) (tight).
 * Before them, a coarse stage decides the usual, well-conditioned pose without M or any
 * elimination: J to 13 bits (one hardware division per leg component), its Gram matrix exact in
 * int32, Gershgorin's discs for lambda_min and lambda_max, and a rigorous bound phi on the
 * 13-bit rounding (c (sigma_min - phi) > sigma_max + phi); it only ever accepts, and poses it
 * cannot decide go to the exact stages.  A pose is refused only when the tight bound fails, so
 * the guard may refuse poses whose true condition number lies within a factor 6^(1/16) ~ 1.12
 * below the threshold (the looseness of the M^4 bound), and never accepts one above it.
 */
#ifndef RC_IK_H
#define RC_IK_H

#include "rc_robot.h"
#include "rc_vec.h"

typedef struct {
    int32_t p_um[3];
    rc_mat3_q30_t r;
} rc_pose_t;

typedef struct {
    int32_t len_um[RC_LEGS]; /* correctly rounded leg lengths (valid whenever rc_ik returns) */
    int32_t len_q8[RC_LEGS]; /* the same at 1/256 µm */
    int32_t leg;             /* 0-based leg of the failed check, -1 when none applies */
} rc_ik_out_t;

/* Leg lengths for the pose plus the contour condition. Returns RC_OK when the pose is valid, one
 * of RC_ERR_LEG_SHORT, RC_ERR_LEG_LONG, RC_ERR_JOINT_A, RC_ERR_JOINT_B, RC_ERR_SINGULAR, or
 * RC_ERR_ARG/RC_ERR_RANGE for inputs outside the formats' domain (|p| > 2 m, R entries > 1). */
int rc_ik(const rc_robot_t *robot, const rc_pose_t *pose, rc_ik_out_t *out);

/* The singularity guard alone (exposed for tests): RC_OK or RC_ERR_SINGULAR. */
int rc_ik_guard(const rc_robot_t *robot, const rc_pose_t *pose);

#endif
