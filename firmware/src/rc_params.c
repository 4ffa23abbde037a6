/* ringclimb firmware core — parameters (see rc_params.h). */
#include "rc_params.h"

#include "rc_text.h"

static const rc_param_def_t rc_param_table[RC_PARAM_COUNT] = {
    /* {name, min, max, default}, each after what it means; the CAN id is the index + 1 */
    /* shortest leg, joint to joint */
    [RC_P_LEG_MIN_UM] = {"leg_min_um", 300000, 600000, 380000}, /* id 1 */
    /* longest leg, joint to joint */
    [RC_P_LEG_MAX_UM] = {"leg_max_um", 300000, 700000, 580000}, /* id 2 */
    /* max angle between a leg and a ring normal */
    [RC_P_JOINT_ANGLE_MAX_MDEG] = {"joint_angle_max_mdeg", 5000, 80000, 40000}, /* id 3 */
    /* singularity guard: Jacobian condition limit */
    [RC_P_COND_MAX] = {"cond_max", 5, 1000, 10}, /* id 4 */
    /* interval step (fixed mode, and start) */
    [RC_P_STEP_UM] = {"step_um", 5000, 60000, 30000}, /* id 5 */
    /* smallest adaptive step */
    [RC_P_STEP_MIN_UM] = {"step_min_um", 5000, 60000, 5000}, /* id 6 */
    /* largest adaptive step */
    [RC_P_STEP_MAX_UM] = {"step_max_um", 5000, 60000, 60000}, /* id 7 */
    /* 1: adapt the step to the curvature */
    [RC_P_STEP_ADAPTIVE] = {"step_adaptive", 0, 1, 1}, /* id 8 */
    /* 1: beam-aware centring, 0: paper's */
    [RC_P_CENTRING_BEAM] = {"centring_beam", 0, 1, 1}, /* id 9 */
    /* ultrasonic beam half-angle */
    [RC_P_BEAM_HALF_ANGLE_MDEG] = {"beam_half_angle_mdeg", 1000, 25000, 12000}, /* id 10 */
    /* control period */
    [RC_P_CONTROL_PERIOD_MS] = {"control_period_ms", 5, 100, 20}, /* id 11 */
    /* heartbeat period */
    [RC_P_HEARTBEAT_MS] = {"heartbeat_ms", 20, 1000, 100}, /* id 12 */
    /* other node's frames older than this are stale */
    [RC_P_PEER_TIMEOUT_MS] = {"peer_timeout_ms", 100, 5000, 200}, /* id 13 */
    /* clamp must confirm within this */
    [RC_P_CLAMP_TIMEOUT_MS] = {"clamp_timeout_ms", 700, 10000, 2000}, /* id 14 */
    /* leg speed command */
    [RC_P_LEG_SPEED_UM_S] = {"leg_speed_um_s", 1000, 25000, 25000}, /* id 15 */
    /* leg counts as arrived within this */
    [RC_P_LEG_TOLERANCE_UM] = {"leg_tolerance_um", 10, 5000, 200}, /* id 16 */
    /* shortest valid reading */
    [RC_P_SENSOR_MIN_UM] = {"sensor_min_um", 1000, 100000, 20000}, /* id 17 */
    /* longest valid reading */
    [RC_P_SENSOR_MAX_UM] = {"sensor_max_um", 100000, 1000000, 400000}, /* id 18 */
    /* fits beyond this radius are degenerate */
    [RC_P_FIT_MAX_RADIUS_UM] = {"fit_max_radius_um", 100000, 2000000, 1000000}, /* id 19 */
    /* least gap kept between a ring and the structure */
    [RC_P_CLEARANCE_MIN_UM] = {"clearance_min_um", 0, 100000, 10000}, /* id 20 */
    /* paper steering: offsets below this are not applied */
    [RC_P_CENTRING_DEADBAND_UM] = {"centring_deadband_um", 0, 20000, 3000}, /* id 21 */
    /* 1: along the axis of both centres, 0: paper's */
    [RC_P_STEERING] = {"steering", 0, 1, 1}, /* id 22 */
};

const rc_param_def_t *rc_param_def(int index)
{
    if (index < 0 || index >= (int)RC_PARAM_COUNT) {
        return NULL;
    }
    return &rc_param_table[index];
}

int rc_param_find_name(const char *name)
{
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        if (rc_str_eq(rc_param_table[i].name, name)) {
            return i;
        }
    }
    return RC_PARAM_ERR_UNKNOWN;
}

int rc_param_find_id(uint16_t id)
{
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        if (rc_param_id(i) == id) {
            return i;
        }
    }
    return RC_PARAM_ERR_UNKNOWN;
}

void rc_params_defaults(rc_params_t *p)
{
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        p->v[i] = rc_param_table[i].def;
    }
}

int rc_params_check(const rc_params_t *p)
{
    for (int i = 0; i < (int)RC_PARAM_COUNT; ++i) {
        if (p->v[i] < rc_param_table[i].min || p->v[i] > rc_param_table[i].max) {
            return RC_PARAM_ERR_RANGE;
        }
    }
    if (p->v[RC_P_LEG_MIN_UM] >= p->v[RC_P_LEG_MAX_UM] ||
        p->v[RC_P_STEP_MIN_UM] > p->v[RC_P_STEP_MAX_UM] ||
        p->v[RC_P_SENSOR_MIN_UM] >= p->v[RC_P_SENSOR_MAX_UM]) {
        return RC_PARAM_ERR_RANGE;
    }
    return RC_OK;
}

int rc_params_set(rc_params_t *p, int index, int32_t value)
{
    if (rc_param_def(index) == NULL) {
        return RC_PARAM_ERR_UNKNOWN;
    }
    rc_params_t trial = *p;
    trial.v[index] = value;
    if (rc_params_check(&trial) != RC_OK) {
        return RC_PARAM_ERR_RANGE;
    }
    *p = trial;
    return RC_OK;
}

int rc_params_apply(const rc_params_t *p, rc_robot_t *robot)
{
    if (rc_params_check(p) != RC_OK) {
        return RC_PARAM_ERR_RANGE;
    }
    rc_robot_t trial = *robot;
    trial.leg_min_um = p->v[RC_P_LEG_MIN_UM];
    trial.leg_max_um = p->v[RC_P_LEG_MAX_UM];
    trial.joint_angle_max_mdeg = p->v[RC_P_JOINT_ANGLE_MAX_MDEG];
    trial.cond_max = p->v[RC_P_COND_MAX];
    trial.sensor_min_um = p->v[RC_P_SENSOR_MIN_UM];
    trial.sensor_max_um = p->v[RC_P_SENSOR_MAX_UM];
    trial.fit_max_radius_um = p->v[RC_P_FIT_MAX_RADIUS_UM];
    if (rc_robot_derive(&trial) != RC_OK) {
        return RC_PARAM_ERR_RANGE;
    }
    *robot = trial;
    return RC_OK;
}
