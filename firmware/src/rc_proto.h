/* ringclimb firmware core — the protocol's enumerations (the DBC's value tables), shared by the
 * node and the gait. */
#ifndef RC_PROTO_H
#define RC_PROTO_H

#include "rc_types.h"

/* Node states (DBC value table "State"). */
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

/* Host commands (DBC "Command"). */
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

/* Command results (DBC "Result"). */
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

/* Parameter access status (DBC "Status" of ParamReply). */
typedef enum {
    RC_PST_OK = 0,
    RC_PST_UNKNOWN_ID = 1,
    RC_PST_OUT_OF_RANGE = 2,
    RC_PST_READ_ONLY = 3,
    RC_PST_REFUSED_MOVING = 4,     /* a SET while a node is not idle */
    RC_PST_BAD_OP = 5,
    RC_PST_STORE_FAILED = 6,
    RC_PST_REFUSED_UNCLAMPED = 7,  /* a SET while a ring is not confirmed clamped */
} rc_param_status_t;

/* Reasons a received frame was rejected (DBC "LastReject"). */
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

/* Clamp states (DBC "Clamp"). */
typedef enum {
    RC_CLAMP_UNKNOWN = 0,
    RC_CLAMP_OPEN = 1,
    RC_CLAMP_CLOSING = 2,
    RC_CLAMP_CLOSED_CONFIRMED = 3,
    RC_CLAMP_OPENING = 4,
    RC_CLAMP_FAULT = 5,
} rc_clamp_t;

/* Active-fault bits of the heartbeat (DBC "Faults", FaultBit in protocol/enums.py). */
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

#endif
