/* ringclimb firmware core — the pose update of paper §4.4 step 3.
 *
 * The moving ring's frame (X, Y, Z) = columns of pose->r, origin pose->p_um, all in the fixed
 * ring's frame.  The ring advances delta_um along Z while shifting by (dx_um, dy_um) in its plane:
 *   w = dx X + dy Y + delta Z,  p' = p + w,
 *   Z' = w/|w| (or -w/|w| when delta < 0: descending keeps Z pointing the same way along the
 *   structure), X' = normalise(Y x Z'), Y' = normalise(Z' x X').  No trigonometry.
 * Positions round to the µm, axes are re-normalised in Q30.
 */
#ifndef RC_POSE_H
#define RC_POSE_H

#include "rc_ik.h"

#define RC_POSE_STEP_MAX_UM 1000000 /* |dx|, |dy|, |delta| accepted by rc_pose_step */

int rc_pose_step(const rc_pose_t *in, int32_t dx_um, int32_t dy_um, int32_t delta_um,
                 rc_pose_t *out);

/* Pose from a position and typed angles (intrinsic Z-Y-X, micro-degrees). */
void rc_pose_from_euler(const int32_t p_um[3], int64_t roll_udeg, int64_t pitch_udeg,
                        int64_t yaw_udeg, rc_pose_t *out);

#endif
