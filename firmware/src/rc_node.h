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
#include "rc_fit.h"
#include "rc_gait.h"
#include "rc_ik.h"
#include "rc_params.h"
#include "rc_proto.h"
#include "rc_robot.h"

#define RC_FW_VERSION "0.1.0"

#define RC_CLIMB_MAX_MM 20000
#define RC_COMMAND_SILENCE_MS 1000u /* largest climb/descend distance a command may ask for */

typedef struct {
    void *ctx;
    /* Send one classic CAN frame; NULL when the node has no bus. Returns 0 or negative. */
    int (*can_send)(void *ctx, uint32_t id, const uint8_t *data, uint8_t len);
    /* Persist the parameter set; NULL when there is no storage. Returns 0 or negative. */
    int (*params_store)(void *ctx, const rc_params_t *params);
} rc_hal_t;

/* What a node knows of the world (filled from received frames; see rc_ring.c). */
typedef struct {
    /* own ultrasonic sensors and the latest fit of them */
    int32_t us_um[RC_SENSORS];
    uint8_t us_echo;          /* bit k: sensor k+1 returned an echo (and is not stuck) */
    uint8_t us_same[RC_SENSORS]; /* frames sensor k+1 did not change while another did */
    uint8_t us_stuck;         /* bit k: sensor k+1 is taken as stuck (see rc_ring.c) */
    bool us_valid;
    int fit_code;             /* RC_OK or the fit's error */
    bool fit_beam;            /* the fit is the beam-aware estimate (else the plain one) */
    rc_fit_out_t fit;
    uint32_t fit_seq;         /* increments with every new fit */
    uint32_t ticks_since_centring_tx;
    /* node 1: the legs */
    int32_t leg_um[RC_LEGS];
    uint8_t legs_seen;        /* bit 0: legs 1-3 received, bit 1: legs 4-6 */
    uint32_t legs_ms;
    /* the other ring's clamp state (E2E protected, fresh within peer_timeout_ms) */
    rc_e2e_rx_t rx_peer_clamp;
    rc_clamp_t peer_clamp;
    uint32_t peer_clamp_ms;
    bool peer_clamp_seen;
    /* node 2: the gait master's clamp request (E2E protected) */
    rc_e2e_rx_t rx_request;
    uint8_t request;          /* 0 none, 1 close, 2 open */
    uint32_t request_ms;
    bool request_seen;
    /* node 1: ring B's centring, assembled from a Centring_N2 set */
    int32_t b_set_q8[3];
    int32_t b_set_us[3];
    uint8_t b_set_mask;
    uint8_t b_set_interval;
    uint8_t b_set_status;
    int b_fit_code;
    int32_t b_dx_um;
    int32_t b_dy_um;
    uint32_t b_seq;
    /* own clamp output and its protection */
    bool release;
    rc_e2e_tx_t tx_clamp_out;
    rc_e2e_tx_t tx_clamp_state;
    rc_e2e_tx_t tx_request;
    rc_e2e_tx_t tx_legs123;
    rc_e2e_tx_t tx_legs456;
    uint8_t request_seq;
    uint8_t last_request;
    uint32_t last_clamp_state_ms;
    uint32_t last_progress_ms;
    uint32_t last_control_ms;
    uint32_t clamp_since_ms;
    rc_clamp_t clamp_reported;
} rc_ring_io_t;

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
    /* the job the host asked for, handed to the gait at the next control step */
    rc_cmd_t job;
    int32_t job_target_mm;
    rc_cmd_t pending_cmd;
    int32_t pending_mm;
    bool estop;
    rc_ring_io_t io;
    rc_gait_t gait; /* node 1 only */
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
    /* non-volatile parameters: what boot found, and the PARAM_LOST fault report to send */
    uint8_t nv_state;         /* rc_node_nv_t */
    uint16_t nv_detail;       /* bank 0 status | bank 1 status << 8 (rc_nv_bank_t) */
    bool nv_report_pending;
    /* the parameter write rule: the other node's state, and whether anything moved a clamp */
    bool peer_heard;          /* a heartbeat of the other node was received */
    uint8_t peer_state;
    uint32_t peer_state_ms;
    bool released_once;       /* own clamp output released since power-up */
} rc_node_t;

/* What the non-volatile parameter storage gave at boot. */
typedef enum {
    RC_NODE_NV_NONE = 0,   /* no storage */
    RC_NODE_NV_STORED = 1, /* a stored set is in use */
    RC_NODE_NV_BLANK = 2,  /* storage never written: defaults */
    RC_NODE_NV_LOST = 3,   /* no valid set: defaults, fault PARAM_LOST raised */
} rc_node_nv_t;

int rc_node_init(rc_node_t *node, uint8_t id, bool sim_clock, const rc_hal_t *hal);

/* Replace the parameter set (validated; applied to the robot). */
int rc_node_load_params(rc_node_t *node, const rc_params_t *params);

/* Record what boot found in the storage (state, bank statuses as in the FaultReport detail).
 * RC_NODE_NV_LOST raises the PARAM fault (Heartbeat bit, FaultReport PARAM_LOST, console
 * `status`); motion commands are then refused with FAULT_ACTIVE until RESUME clears it. */
void rc_node_nv_boot(rc_node_t *node, rc_node_nv_t state, uint16_t detail);

void rc_node_rx(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len);

/* Node-specific messages are laid out identically for both nodes; node 2's identifiers and E2E
 * data ids are node 1's plus one. */
#define RC_NODE_ID(base_n1, node) ((uint32_t)(base_n1) + (uint32_t)(node) - 1u)

/* Send one frame through the HAL (len < 0: a packing error), counting sent and failed frames. */
void rc_node_send(rc_node_t *node, uint32_t id, const uint8_t *data, int len);

/* Count a rejected received frame and record why; nothing else changes. */
void rc_node_reject(rc_node_t *node, uint32_t can_id, rc_reject_t why);

/* Wall-clock mode: advance to now_ms and do what is due. */
void rc_node_step(rc_node_t *node, uint32_t now_ms);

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
