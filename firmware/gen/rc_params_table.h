/**
 * @file rc_params_table.h
 *
 * @brief The node's parameter table, generated from protocol/params.toml by protocol/generate.py; do not edit.
 *
 * A parameter's CAN id (ParamRequest.ParamId) is its index + 1 (rc_param_id); values are
 * int32 in the unit the name carries. RC_PARAM_TABLE(X) lists every parameter in index
 * order as X(index, name, min, max, default); rc_params.c expands it into its table.
 */

#ifndef RC_PARAMS_TABLE_H
#define RC_PARAMS_TABLE_H

typedef enum {
    RC_P_LEG_MIN_UM = 0,            /* id 1 */
    RC_P_LEG_MAX_UM = 1,            /* id 2 */
    RC_P_JOINT_ANGLE_MAX_MDEG = 2,  /* id 3 */
    RC_P_COND_MAX = 3,              /* id 4 */
    RC_P_STEP_UM = 4,               /* id 5 */
    RC_P_STEP_MIN_UM = 5,           /* id 6 */
    RC_P_STEP_MAX_UM = 6,           /* id 7 */
    RC_P_STEP_ADAPTIVE = 7,         /* id 8 */
    RC_P_CENTRING_BEAM = 8,         /* id 9 */
    RC_P_BEAM_HALF_ANGLE_MDEG = 9,  /* id 10 */
    RC_P_CONTROL_PERIOD_MS = 10,    /* id 11 */
    RC_P_HEARTBEAT_MS = 11,         /* id 12 */
    RC_P_PEER_TIMEOUT_MS = 12,      /* id 13 */
    RC_P_CLAMP_TIMEOUT_MS = 13,     /* id 14 */
    RC_P_LEG_SPEED_UM_S = 14,       /* id 15 */
    RC_P_LEG_TOLERANCE_UM = 15,     /* id 16 */
    RC_P_SENSOR_MIN_UM = 16,        /* id 17 */
    RC_P_SENSOR_MAX_UM = 17,        /* id 18 */
    RC_P_FIT_MAX_RADIUS_UM = 18,    /* id 19 */
    RC_P_CLEARANCE_MIN_UM = 19,     /* id 20 */
    RC_P_CENTRING_DEADBAND_UM = 20, /* id 21 */
    RC_P_STEERING = 21,             /* id 22 */
    RC_PARAM_COUNT
} rc_param_index_t;

/* X(index, name, min, max, default), each after what it means [unit]. */
#define RC_PARAM_TABLE(X) \
    /* shortest leg, joint to joint [um] */ \
    X(RC_P_LEG_MIN_UM, "leg_min_um", 300000, 600000, 380000) \
    /* longest leg, joint to joint [um] */ \
    X(RC_P_LEG_MAX_UM, "leg_max_um", 300000, 700000, 580000) \
    /* max angle between a leg and a ring normal [mdeg] */ \
    X(RC_P_JOINT_ANGLE_MAX_MDEG, "joint_angle_max_mdeg", 5000, 80000, 40000) \
    /* singularity guard: Jacobian condition limit */ \
    X(RC_P_COND_MAX, "cond_max", 5, 1000, 10) \
    /* interval step (fixed mode, and start) [um] */ \
    X(RC_P_STEP_UM, "step_um", 5000, 60000, 30000) \
    /* smallest adaptive step [um] */ \
    X(RC_P_STEP_MIN_UM, "step_min_um", 5000, 60000, 5000) \
    /* largest adaptive step [um] */ \
    X(RC_P_STEP_MAX_UM, "step_max_um", 5000, 60000, 60000) \
    /* 1: adapt the step to the curvature */ \
    X(RC_P_STEP_ADAPTIVE, "step_adaptive", 0, 1, 1) \
    /* 1: beam-aware centring, 0: paper's */ \
    X(RC_P_CENTRING_BEAM, "centring_beam", 0, 1, 1) \
    /* ultrasonic beam half-angle [mdeg] */ \
    X(RC_P_BEAM_HALF_ANGLE_MDEG, "beam_half_angle_mdeg", 1000, 25000, 12000) \
    /* control period [ms] */ \
    X(RC_P_CONTROL_PERIOD_MS, "control_period_ms", 5, 100, 20) \
    /* heartbeat period [ms] */ \
    X(RC_P_HEARTBEAT_MS, "heartbeat_ms", 20, 1000, 100) \
    /* other node's frames older than this are stale [ms] */ \
    X(RC_P_PEER_TIMEOUT_MS, "peer_timeout_ms", 100, 5000, 200) \
    /* clamp must confirm within this [ms] */ \
    X(RC_P_CLAMP_TIMEOUT_MS, "clamp_timeout_ms", 700, 10000, 2000) \
    /* leg speed command [um/s] */ \
    X(RC_P_LEG_SPEED_UM_S, "leg_speed_um_s", 1000, 25000, 25000) \
    /* leg counts as arrived within this [um] */ \
    X(RC_P_LEG_TOLERANCE_UM, "leg_tolerance_um", 10, 5000, 200) \
    /* shortest valid reading [um] */ \
    X(RC_P_SENSOR_MIN_UM, "sensor_min_um", 1000, 100000, 20000) \
    /* longest valid reading [um] */ \
    X(RC_P_SENSOR_MAX_UM, "sensor_max_um", 100000, 1000000, 400000) \
    /* fits beyond this radius are degenerate [um] */ \
    X(RC_P_FIT_MAX_RADIUS_UM, "fit_max_radius_um", 100000, 2000000, 1000000) \
    /* least gap kept between a ring and the structure [um] */ \
    X(RC_P_CLEARANCE_MIN_UM, "clearance_min_um", 0, 100000, 10000) \
    /* paper steering: offsets below this are not applied [um] */ \
    X(RC_P_CENTRING_DEADBAND_UM, "centring_deadband_um", 0, 20000, 3000) \
    /* 1: along the axis of both centres, 0: paper's */ \
    X(RC_P_STEERING, "steering", 0, 1, 1) \

#endif /* RC_PARAMS_TABLE_H */
