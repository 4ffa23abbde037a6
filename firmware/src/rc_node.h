/* ringclimb firmware core — one ring controller ("node"): identity, state, faults, parameters,
 * the CAN protocol (heartbeats, status, host commands with acknowledgement, parameter access,
 * simulation ticks) and the validation of every received frame.
 *
 * Everything that touches the world goes through rc_hal_t.  The node is driven by two calls:
 * rc_node_rx for each received CAN frame and rc_node_step with the current time (wall mode); in
 * simulated-clock mode the plant's SimTick frames carry the time and each one is answered with a
 * SimStepDone once the node's step is complete (lock-step).
 *
 * Host commands: each host process starts its own alive counter, so the command freshness state
 * is reset after RC_COMMAND_SILENCE_MS without a valid command (the next frame is then taken as
 * initial); a command repeating the last Seq within that time is a retry and is re-acknowledged
 * with the first result, not executed again.
 *
 * Received frames addressed to this node are validated (length, E2E CRC and alive counter where
 * the protocol protects the message, target, value ranges, state); a failed check increments
 * rx_rejected, records the reason, and changes nothing else.
 */
#ifndef RC_NODE_H
#define RC_NODE_H

#include "rc_e2e.h"
#include "rc_params.h"
#include "rc_robot.h"

#define RC_FW_VERSION "0.1.0"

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
    RC_PST_REFUSED_MOVING = 4,
    RC_PST_BAD_OP = 5,
    RC_PST_STORE_FAILED = 6,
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

#define RC_CLIMB_MAX_MM 20000
#define RC_COMMAND_SILENCE_MS 1000u /* largest climb/descend distance a command may ask for */

typedef struct {
    void *ctx;
    /* Send one classic CAN frame; NULL when the node has no bus. Returns 0 or negative. */
    int (*can_send)(void *ctx, uint32_t id, const uint8_t *data, uint8_t len);
    /* Persist the parameter set; NULL when there is no storage. Returns 0 or negative. */
    int (*params_store)(void *ctx, const rc_params_t *params);
} rc_hal_t;

typedef struct {
    uint8_t id;    /* 1 = ring A (gait master), 2 = ring B */
    bool sim_clock; /* time comes from SimTick frames */
    rc_state_t state;
    uint32_t faults; /* RC_FAULT_* bits of the active faults */
    rc_clamp_t clamp;
    uint8_t pad_contact;
    rc_robot_t robot;
    rc_params_t params;
    const rc_hal_t *hal;
    uint32_t now_ms;
    uint32_t boot_ms;
    uint32_t last_heartbeat_ms;
    bool heartbeat_due;
    uint32_t sim_tick;
    /* the job the host asked for (executed by the gait) */
    rc_cmd_t job;
    int32_t job_target_mm;
    uint32_t interval;
    /* counters */
    uint32_t rx_frames;
    uint32_t rx_rejected;
    rc_reject_t last_reject;
    uint32_t last_reject_id;
    uint32_t tx_frames;
    uint32_t tx_errors;
    /* end-to-end state */
    rc_e2e_rx_t rx_command;
    uint32_t last_command_ms; /* when the last valid host command arrived */
    bool have_last_command;
    uint8_t last_seq;         /* its Seq, command and result: a retry is re-acked, not re-run */
    rc_cmd_t last_cmd;
    rc_result_t last_result;
    uint16_t last_detail;
    rc_e2e_tx_t tx_ack;
} rc_node_t;

int rc_node_init(rc_node_t *node, uint8_t id, bool sim_clock, const rc_hal_t *hal);

/* Replace the parameter set (validated; applied to the robot). */
int rc_node_load_params(rc_node_t *node, const rc_params_t *params);

void rc_node_rx(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len);

/* Wall-clock mode: advance to now_ms and do what is due. */
void rc_node_step(rc_node_t *node, uint32_t now_ms);

/* A host command from any transport; *detail gets a result detail (0 if none). */
rc_result_t rc_node_command(rc_node_t *node, rc_cmd_t cmd, int32_t arg_mm, uint16_t *detail);

/* Parameter access from any transport. */
rc_param_status_t rc_node_param_get(const rc_node_t *node, int index, int32_t *value);
rc_param_status_t rc_node_param_set(rc_node_t *node, int index, int32_t value);

bool rc_node_is_moving(const rc_node_t *node);

const char *rc_node_state_name(rc_state_t state);
const char *rc_node_clamp_name(rc_clamp_t clamp);
const char *rc_node_result_name(rc_result_t result);
const char *rc_node_reject_name(rc_reject_t reject);

#endif
