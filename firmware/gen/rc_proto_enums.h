/**
 * @file rc_proto_enums.h
 *
 * @brief The DBC's value tables and fault bits as C constants, generated from protocol/ringclimb.dbc by protocol/generate.py; do not edit.
 *
 * One enum per value table (protocol.generate.ENUMS names them); a table whose values
 * are 0..n-1 also has its count (*_COUNT), e.g. for name tables indexed by the value.
 */

#ifndef RC_PROTO_ENUMS_H
#define RC_PROTO_ENUMS_H

/* Node states (DBC Heartbeat.State, CommandAck.State, SimStepDone.State). */
typedef enum {
    RC_ST_BOOT = 0,
    RC_ST_IDLE = 1,
    RC_ST_CENTRING = 2,
    RC_ST_MOVING = 3,
    RC_ST_CLAMPING = 4,
    RC_ST_RELEASING = 5,
    RC_ST_HOMING = 6,
    RC_ST_STOPPED = 7,
    RC_ST_ESTOP = 8,
    RC_ST_FAULT = 9,
} rc_state_t;
#define RC_ST_COUNT (10u)

/* Clamp states (DBC Heartbeat.Clamp, ClampState.State). */
typedef enum {
    RC_CLAMP_UNKNOWN = 0,
    RC_CLAMP_OPEN = 1,
    RC_CLAMP_CLOSING = 2,
    RC_CLAMP_CLOSED_CONFIRMED = 3,
    RC_CLAMP_OPENING = 4,
    RC_CLAMP_FAULT = 5,
} rc_clamp_t;
#define RC_CLAMP_COUNT (6u)

/* Node roles (DBC Heartbeat.Role). */
typedef enum {
    RC_ROLE_NONE = 0,
    RC_ROLE_GAIT_MASTER = 1,
    RC_ROLE_FOLLOWER = 2,
} rc_role_t;
#define RC_ROLE_COUNT (3u)

/* Host commands (DBC HostCommand.Command, CommandAck.Command). */
typedef enum {
    RC_CMD_NONE = 0,
    RC_CMD_CLIMB = 1,
    RC_CMD_DESCEND = 2,
    RC_CMD_STOP = 3,
    RC_CMD_HOME = 4,
    RC_CMD_ESTOP = 5,
    RC_CMD_RESUME = 6,
    RC_CMD_REPORT = 7,
} rc_cmd_t;
#define RC_CMD_COUNT (8u)

/* Nodes a host command addresses (DBC HostCommand.Target). */
typedef enum {
    RC_TGT_NODE1 = 1,
    RC_TGT_NODE2 = 2,
    RC_TGT_ALL = 15,
} rc_target_t;

/* Command results (DBC CommandAck.Result). */
typedef enum {
    RC_RES_OK = 0,
    RC_RES_REFUSED_STATE = 1,
    RC_RES_BAD_ARG = 2,
    RC_RES_UNKNOWN_COMMAND = 3,
    RC_RES_BUSY = 4,
    RC_RES_INTERLOCK = 5,
    RC_RES_FAULT_ACTIVE = 6,
    RC_RES_NOT_MASTER = 7,
} rc_result_t;
#define RC_RES_COUNT (8u)

/* Clamp actions one node asks of the other (DBC ClampRequest.Request). */
typedef enum {
    RC_CREQ_NONE = 0,
    RC_CREQ_CLOSE = 1,
    RC_CREQ_OPEN = 2,
} rc_clamp_req_t;
#define RC_CREQ_COUNT (3u)

/* Parameter operations (DBC ParamRequest.Op, ParamReply.Op). */
typedef enum {
    RC_POP_GET = 0,
    RC_POP_SET = 1,
    RC_POP_GET_BY_INDEX = 2,
} rc_param_op_t;
#define RC_POP_COUNT (3u)

/* Parameter access status (DBC ParamReply.Status). */
typedef enum {
    RC_PST_OK = 0,
    RC_PST_UNKNOWN_ID = 1,
    RC_PST_OUT_OF_RANGE = 2,
    RC_PST_READ_ONLY = 3,
    RC_PST_REFUSED_MOVING = 4,
    RC_PST_BAD_OP = 5,
    RC_PST_STORE_FAILED = 6,
    RC_PST_REFUSED_UNCLAMPED = 7,
} rc_param_status_t;
#define RC_PST_COUNT (8u)

/* Reasons a received frame was rejected (DBC Status.LastReject). */
typedef enum {
    RC_REJ_NONE = 0,
    RC_REJ_LENGTH = 1,
    RC_REJ_CRC = 2,
    RC_REJ_COUNTER = 3,
    RC_REJ_RANGE = 4,
    RC_REJ_STATE = 5,
    RC_REJ_UNKNOWN_ID = 6,
    RC_REJ_TARGET = 7,
} rc_reject_t;
#define RC_REJ_COUNT (8u)

/* Fault codes (DBC FaultReport.Code). */
typedef enum {
    RC_FC_NONE = 0,
    RC_FC_PEER_TIMEOUT = 1,
    RC_FC_SENSOR_NO_ECHO = 2,
    RC_FC_SENSOR_RANGE = 3,
    RC_FC_CLAMP_TIMEOUT = 4,
    RC_FC_CLAMP_SWITCH_MISMATCH = 5,
    RC_FC_LEG_TRACKING = 6,
    RC_FC_LEG_LIMIT = 7,
    RC_FC_IK_UNREACHABLE = 8,
    RC_FC_SINGULARITY = 9,
    RC_FC_CLEARANCE = 10,
    RC_FC_INTERLOCK = 11,
    RC_FC_E2E_CRC = 12,
    RC_FC_E2E_COUNTER = 13,
    RC_FC_FRAME_LENGTH = 14,
    RC_FC_VALUE_RANGE = 15,
    RC_FC_PARAM_STORE = 16,
    RC_FC_SIM_TIMEOUT = 17,
    RC_FC_ESTOP = 18,
    RC_FC_WATCHDOG = 19,
    RC_FC_PARAM_LOST = 20,
    RC_FC_POSE_UNKNOWN = 21,
    RC_FC_PARAM_FALLBACK = 22,
    RC_FC_DUPLICATE_NODE = 23,
} rc_fault_code_t;
#define RC_FC_COUNT (24u)

/* Centring fit results (DBC Centring.FitStatus). */
typedef enum {
    RC_FST_OK = 0,
    RC_FST_TOO_FEW_READINGS = 1,
    RC_FST_DEGENERATE = 2,
    RC_FST_OUT_OF_RANGE = 3,
    RC_FST_NOT_RUN = 4,
} rc_fit_status_t;
#define RC_FST_COUNT (5u)

/* Centring methods (DBC Centring.Method). */
typedef enum {
    RC_FM_PLAIN = 0,
    RC_FM_BEAM_AWARE = 1,
} rc_fit_method_t;
#define RC_FM_COUNT (2u)

/* IK and contour check results (DBC IkPose.Verdict, IkLegs.Verdict). */
typedef enum {
    RC_IKV_OK = 0,
    RC_IKV_STROKE_MIN = 1,
    RC_IKV_STROKE_MAX = 2,
    RC_IKV_JOINT_ANGLE = 3,
    RC_IKV_SINGULAR = 4,
    RC_IKV_CLEARANCE = 5,
    RC_IKV_OVERFLOW = 6,
    RC_IKV_NOT_RUN = 7,
} rc_ik_verdict_t;
#define RC_IKV_COUNT (8u)

/* Frames of the pose fed to IK (DBC IkPose.Frame). */
typedef enum {
    RC_PF_B_IN_A = 0,
    RC_PF_A_IN_B = 1,
} rc_pose_frame_t;
#define RC_PF_COUNT (2u)

/* Values of a centring set (multiplexer) (DBC Centring.Index). */
typedef enum {
    RC_CIX_DX = 0,
    RC_CIX_DY = 1,
    RC_CIX_RADIUS = 2,
    RC_CIX_US1 = 3,
    RC_CIX_US2 = 4,
    RC_CIX_US3 = 5,
} rc_centring_index_t;
#define RC_CIX_COUNT (6u)

/* Values of an IK pose set (multiplexer) (DBC IkPose.Index). */
typedef enum {
    RC_PIX_POS_X = 0,
    RC_PIX_POS_Y = 1,
    RC_PIX_POS_Z = 2,
    RC_PIX_R11 = 3,
    RC_PIX_R12 = 4,
    RC_PIX_R13 = 5,
    RC_PIX_R21 = 6,
    RC_PIX_R22 = 7,
    RC_PIX_R23 = 8,
    RC_PIX_R31 = 9,
    RC_PIX_R32 = 10,
    RC_PIX_R33 = 11,
    RC_PIX_STEP = 12,
} rc_ik_pose_index_t;
#define RC_PIX_COUNT (13u)

/* Values of an IK legs set (multiplexer) (DBC IkLegs.Index). */
typedef enum {
    RC_LIX_LEG1 = 0,
    RC_LIX_LEG2 = 1,
    RC_LIX_LEG3 = 2,
    RC_LIX_LEG4 = 3,
    RC_LIX_LEG5 = 4,
    RC_LIX_LEG6 = 5,
} rc_ik_legs_index_t;
#define RC_LIX_COUNT (6u)

/* Active-fault bits (DBC Heartbeat.Faults: the bit list of its comment). */
enum {
    RC_FAULT_PEER_TIMEOUT = 1u << 0,
    RC_FAULT_SENSOR = 1u << 1,
    RC_FAULT_CLAMP = 1u << 2,
    RC_FAULT_LEG = 1u << 3,
    RC_FAULT_IK = 1u << 4,
    RC_FAULT_INTERLOCK = 1u << 5,
    RC_FAULT_E2E = 1u << 6,
    RC_FAULT_PARAM = 1u << 7,
    RC_FAULT_SIM_TIMEOUT = 1u << 8,
    RC_FAULT_WATCHDOG = 1u << 9,
    RC_FAULT_ESTOP = 1u << 10,
};

#endif /* RC_PROTO_ENUMS_H */
