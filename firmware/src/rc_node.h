/* ringclimb firmware core — one ring controller ("node"): identity, state, faults, parameters,
 * the CAN protocol (heartbeats, status, host commands with acknowledgement, parameter access)
 * and the validation of every received frame.  Its control loop is rc_ring (owned here).
 *
 * What touches the world goes through two port interfaces given to rc_node_init: the CAN bus and
 * the parameter storage (rc_hal.h), and the ring's sensors, legs and clamp with the clock of the
 * control step (rc_io.h).  The node is driven by rc_node_rx for each received CAN frame, the
 * input calls of rc_io.h, and the clock: rc_node_step with the current time (wall clock), or
 * rc_node_control_step once per tick of a simulated clock (the port answers the simulator).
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

#include "rc_bus.h"
#include "rc_e2e.h"
#include "rc_gait.h"
#include "rc_hal.h"
#include "rc_io.h"
#include "rc_params.h"
#include "rc_proto.h"
#include "rc_ring.h"
#include "rc_robot.h"

#define RC_FW_VERSION "0.1.0"

#define RC_CLIMB_MAX_MM 20000       /* largest climb/descend distance a command may ask for */
#define RC_COMMAND_SILENCE_MS 1000u /* a host session ends after this without a valid command */

struct rc_node_s {
    uint8_t id;    /* 1 = ring A (gait master), 2 = ring B */
    bool sim_clock; /* time comes from rc_node_control_step (a simulated clock) */
    rc_state_t state;
    uint32_t faults; /* RC_FAULT_* bits of the active faults */
    rc_robot_t robot;
    rc_params_t params;
    rc_bus_t bus;  /* the CAN link (the HAL) and its counters */
    uint32_t now_ms;
    uint32_t boot_ms;
    uint32_t last_heartbeat_ms;
    uint32_t last_control_ms;
    bool heartbeat_due;
    /* the job the host asked for, handed to the gait at the next control step */
    rc_cmd_t job;
    int32_t job_target_mm;
    rc_cmd_t pending_cmd;
    int32_t pending_mm;
    bool estop;
    rc_ring_ctl_t ring; /* the control loop: own clamp, sensors, legs, gait (node 1) */
    /* end-to-end state */
    rc_e2e_rx_t rx_command;
    uint32_t last_command_ms; /* when the last valid host command arrived */
    bool have_last_command;
    uint8_t last_seq;         /* its Seq, command and result: a retry is re-acked, not re-run */
    rc_cmd_t last_cmd;
    rc_result_t last_result;
    uint16_t last_detail;
    rc_e2e_tx_t tx_ack;
    /* non-volatile parameters: what boot found, and the PARAM_LOST fault report to send */
    uint8_t nv_state;         /* rc_node_nv_t */
    uint16_t nv_detail;       /* bank 0 status | bank 1 status << 8 (rc_nv_bank_t) */
    bool nv_report_pending;
    /* the parameter write rule: the other node's state, and whether anything moved a clamp */
    bool peer_heard;          /* a heartbeat of the other node was received */
    uint8_t peer_state;
    uint32_t peer_state_ms;
    bool released_once;       /* own clamp output released since power-up */
};

/* What the non-volatile parameter storage gave at boot. */
typedef enum {
    RC_NODE_NV_NONE = 0,   /* no storage */
    RC_NODE_NV_STORED = 1, /* a stored set is in use */
    RC_NODE_NV_BLANK = 2,  /* storage never written: defaults */
    RC_NODE_NV_LOST = 3,   /* no valid set: defaults, fault PARAM_LOST raised */
} rc_node_nv_t;

/* hal: CAN and parameter storage (rc_hal.h); io: the output hook of the sensors, legs and clamp
 * (rc_io.h).  Either may be NULL, and any of their callbacks; both are kept by pointer. */
int rc_node_init(rc_node_t *node, uint8_t id, bool sim_clock, const rc_hal_t *hal,
                 const rc_io_port_t *io);

/* Replace the parameter set (validated; applied to the robot). */
int rc_node_load_params(rc_node_t *node, const rc_params_t *params);

/* Record what boot found in the storage (state, bank statuses as in the FaultReport detail).
 * RC_NODE_NV_LOST raises the PARAM fault (Heartbeat bit, FaultReport PARAM_LOST, console
 * `status`); motion commands are then refused with FAULT_ACTIVE until RESUME clears it. */
void rc_node_nv_boot(rc_node_t *node, rc_node_nv_t state, uint16_t detail);

/* A received CAN frame (any identifier; the node takes what is its own, counts every frame in
 * node->bus).  A port whose I/O comes as bus frames hands those to rc_io.h instead. */
void rc_node_rx(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len);

/* A host command from any transport; *detail gets a result detail (0 if none). */
rc_result_t rc_node_command(rc_node_t *node, rc_cmd_t cmd, int32_t arg_mm, uint16_t *detail);

/* Parameter access from any transport.  A SET is range-checked and accepted only while the
 * robot is idle with both rings clamped (rc_node.c: rc_node_param_write_allowed). */
rc_param_status_t rc_node_param_get(const rc_node_t *node, int index, int32_t *value);
rc_param_status_t rc_node_param_set(rc_node_t *node, int index, int32_t value);

bool rc_node_is_moving(const rc_node_t *node);

const char *rc_node_state_name(rc_state_t state);
const char *rc_node_clamp_name(rc_clamp_t clamp);
const char *rc_node_result_name(rc_result_t result);
const char *rc_node_reject_name(rc_reject_t reject);

#endif
