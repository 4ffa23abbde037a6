/* ringclimb firmware core — robot geometry and limits (brief §2), all in integer units.
 *
 * Joint centres are held in whole micrometres, computed once from the ring radius and the joint
 * angles with the core's own trigonometry; the float64 references use the same rounded values.
 */
#ifndef RC_ROBOT_H
#define RC_ROBOT_H

#include "rc_types.h"

typedef struct {
    int32_t a_um[RC_LEGS][3];       /* joint centres on ring A, in A's frame (z = 0) */
    int32_t b_um[RC_LEGS][3];       /* joint centres on ring B, in B's frame (z = 0) */
    int32_t joint_radius_um;        /* radius of the joint circles: homogenises the Jacobian */
    int32_t leg_min_um;             /* stroke limits, inclusive, between joint centres */
    int32_t leg_max_um;
    int32_t joint_angle_max_mdeg;   /* max angle between a leg and either ring's normal */
    q30_t cos_joint_max_q30;        /* cos of the above, derived by rc_robot_derive */
    int32_t cond_max;               /* singularity guard: refuse at condition number >= this */
    int32_t sensor_radius_um;       /* ultrasonic sensors (fixed at 90, 210, 330 deg) mounting */
    int32_t sensor_min_um;          /* valid reading range, inclusive */
    int32_t sensor_max_um;
    int32_t fit_max_radius_um;      /* circle fits with a larger radius are "degenerate" */
} rc_robot_t;

/* Ring radius and joint angles in millidegrees -> joint centres, plus the default limits. */
int rc_robot_init(rc_robot_t *robot, int32_t ring_radius_um, const int32_t alpha_mdeg[RC_LEGS],
                  const int32_t beta_mdeg[RC_LEGS]);

/* The default robot of the brief. */
void rc_robot_default(rc_robot_t *robot);

/* Recompute derived fields (cos_joint_max_q30) after a limit changed. Returns RC_ERR_RANGE when a
 * limit is outside its documented domain (angle 1..89 deg, cond_max 2..1000, strokes ordered). */
int rc_robot_derive(rc_robot_t *robot);

#endif
