/* ringclimb firmware core — the node's parameters: one table of names, CAN ids, units, ranges and
 * defaults.  Values are int32 in the unit their name carries.  Writes are range-checked here and
 * cross-checked (rc_params_apply) against the robot's derived limits before they take effect. */
#ifndef RC_PARAMS_H
#define RC_PARAMS_H

#include "rc_robot.h"

/* The table itself (indices RC_P_*, RC_PARAM_COUNT, and RC_PARAM_TABLE: name, range, default
 * and meaning of each parameter) is generated from protocol/params.toml. */
#include "rc_params_table.h"

typedef struct {
    const char *name;
    int32_t min;
    int32_t max;
    int32_t def;
} rc_param_def_t; /* what each parameter means: protocol/params.toml */

typedef struct {
    int32_t v[RC_PARAM_COUNT];
} rc_params_t;

enum {
    RC_PARAM_ERR_UNKNOWN = -40, /* no parameter of that name or id */
    RC_PARAM_ERR_RANGE = -41,   /* outside its range, or inconsistent with another parameter */
};

const rc_param_def_t *rc_param_def(int index);

/* A parameter's CAN ParamRequest id: its index + 1 (the table's order is the id order). */
static inline uint16_t rc_param_id(int index)
{
    return (uint16_t)(index + 1);
}
int rc_param_find_name(const char *name); /* index or RC_PARAM_ERR_UNKNOWN */
int rc_param_find_id(uint16_t id);        /* index or RC_PARAM_ERR_UNKNOWN */

void rc_params_defaults(rc_params_t *p);

/* Range-check one value and the whole set's consistency; on success store it. */
int rc_params_set(rc_params_t *p, int index, int32_t value);

/* Consistency of a whole set (each value in range, min < max pairs ordered). */
int rc_params_check(const rc_params_t *p);

/* Copy the geometric limits into the robot (and re-derive). */
int rc_params_apply(const rc_params_t *p, rc_robot_t *robot);

#endif
