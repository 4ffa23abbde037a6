/* ringclimb firmware core — robot geometry (see rc_robot.h). */
#include "rc_robot.h"

#include "rc_fixed.h"

static const int32_t rc_default_alpha_mdeg[RC_LEGS] = {-10000, 10000, 110000, 130000, 230000, 250000};
static const int32_t rc_default_beta_mdeg[RC_LEGS] = {-50000, 50000, 70000, 170000, 190000, 290000};

static void rc_joint_um(int32_t radius_um, int32_t angle_mdeg, int32_t out_um[3])
{
    q30_t s;
    q30_t c;
    rc_sincos(rc_udeg_to_bam((int64_t)angle_mdeg * 1000), &s, &c);
    out_um[0] = (int32_t)rc_shr_round((int64_t)radius_um * c, 30u);
    out_um[1] = (int32_t)rc_shr_round((int64_t)radius_um * s, 30u);
    out_um[2] = 0;
}

int rc_robot_derive(rc_robot_t *robot)
{
    if (robot->joint_angle_max_mdeg < 1000 || robot->joint_angle_max_mdeg > 89000 ||
        robot->cond_max < 2 || robot->cond_max > 1000 || robot->leg_min_um <= 0 ||
        robot->leg_max_um <= robot->leg_min_um || robot->joint_radius_um <= 0 ||
        robot->sensor_min_um <= 0 || robot->sensor_max_um <= robot->sensor_min_um ||
        robot->fit_max_radius_um <= 0 || robot->fit_max_radius_um > 2000000) {
        return RC_ERR_RANGE;
    }
    q30_t s;
    rc_sincos(rc_udeg_to_bam((int64_t)robot->joint_angle_max_mdeg * 1000), &s,
              &robot->cos_joint_max_q30);
    return RC_OK;
}

int rc_robot_init(rc_robot_t *robot, int32_t ring_radius_um, const int32_t alpha_mdeg[RC_LEGS],
                  const int32_t beta_mdeg[RC_LEGS])
{
    if (robot == NULL || ring_radius_um <= 0 || ring_radius_um > 1000000) {
        return RC_ERR_ARG;
    }
    for (int i = 0; i < RC_LEGS; ++i) {
        rc_joint_um(ring_radius_um, alpha_mdeg[i], robot->a_um[i]);
        rc_joint_um(ring_radius_um, beta_mdeg[i], robot->b_um[i]);
    }
    robot->joint_radius_um = ring_radius_um;
    robot->leg_min_um = 380000;
    robot->leg_max_um = 580000;
    robot->joint_angle_max_mdeg = 40000;
    robot->cond_max = 10;
    robot->sensor_radius_um = 240000;
    robot->sensor_min_um = 20000;
    robot->sensor_max_um = 400000;
    robot->fit_max_radius_um = 1000000;
    return rc_robot_derive(robot);
}

void rc_robot_default(rc_robot_t *robot)
{
    (void)rc_robot_init(robot, 300000, rc_default_alpha_mdeg, rc_default_beta_mdeg);
}
