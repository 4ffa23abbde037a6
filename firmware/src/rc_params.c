/* ringclimb firmware core — parameters (see rc_params.h). */
#include "rc_params.h"

#include "rc_text.h"

/* {name, min, max, default} of each parameter, in index order (the CAN id is the index + 1):
 * generated from protocol/params.toml */
#define RC_PARAM_DEF(index, name, min, max, def) [index] = {name, min, max, def},
static const rc_param_def_t rc_param_table[RC_PARAM_COUNT] = {RC_PARAM_TABLE(RC_PARAM_DEF)};
#undef RC_PARAM_DEF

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
