/* ringclimb firmware core — node: protocol, state and validation (see rc_node.h). */
#include "rc_node.h"

#include "rc_ring.h"

#include "ringclimb.h"
#include "ringclimb_e2e_ids.h"

/* Node-specific messages are laid out identically for both nodes; node 2's identifiers and
 * E2E data ids are node 1's plus one.  The generated node-1 pack/unpack serve both. */
_Static_assert(RINGCLIMB_HEARTBEAT_N2_FRAME_ID == RINGCLIMB_HEARTBEAT_N1_FRAME_ID + 1u, "ids");
_Static_assert(RINGCLIMB_COMMAND_ACK_N2_FRAME_ID == RINGCLIMB_COMMAND_ACK_N1_FRAME_ID + 1u, "ids");
_Static_assert(RINGCLIMB_COMMAND_ACK_N2_E2E_DATA_ID == RINGCLIMB_COMMAND_ACK_N1_E2E_DATA_ID + 1u,
               "ids");
_Static_assert(RINGCLIMB_PARAM_REPLY_N2_FRAME_ID == RINGCLIMB_PARAM_REPLY_N1_FRAME_ID + 1u, "ids");
_Static_assert(RINGCLIMB_STATUS_N2_FRAME_ID == RINGCLIMB_STATUS_N1_FRAME_ID + 1u, "ids");
_Static_assert(RINGCLIMB_FAULT_REPORT_N2_FRAME_ID == RINGCLIMB_FAULT_REPORT_N1_FRAME_ID + 1u,
               "ids");

#define RC_TARGET_ALL 15u
#define RC_E2E_MAX_DELTA 2u

int rc_node_load_params(rc_node_t *node, const rc_params_t *params)
{
    rc_robot_t robot = node->robot;
    if (rc_params_apply(params, &robot) != RC_OK) {
        return RC_ERR_RANGE;
    }
    node->params = *params;
    node->robot = robot;
    return RC_OK;
}

static void rc_node_send_nv_fault(rc_node_t *node)
{
    struct ringclimb_fault_report_n1_t m = {0};
    uint8_t buf[8];
    uint32_t sent = node->bus.tx_frames;
    m.node = node->id;
    m.active = (node->faults & RC_FAULT_PARAM) != 0u ? 1u : 0u;
    m.code = (uint8_t)RC_FC_PARAM_LOST;
    m.count = 1u;
    m.detail = (int32_t)node->nv_detail;
    rc_bus_send(&node->bus, RC_NODE_ID(RINGCLIMB_FAULT_REPORT_N1_FRAME_ID, node->id), buf,
                ringclimb_fault_report_n1_pack(buf, &m, sizeof buf));
    node->nv_report_pending = node->bus.tx_frames == sent; /* no bus: again with the heartbeat */
}

void rc_node_nv_boot(rc_node_t *node, rc_node_nv_t state, uint16_t detail)
{
    node->nv_state = (uint8_t)state;
    node->nv_detail = detail;
    if (state == RC_NODE_NV_LOST) {
        node->faults |= RC_FAULT_PARAM;
        node->nv_report_pending = true;
    }
}

/* RESUME acknowledges a PARAM_LOST fault (reported as cleared). */
static void rc_node_clear_nv_fault(rc_node_t *node)
{
    if ((node->faults & RC_FAULT_PARAM) != 0u) {
        node->faults &= ~(uint32_t)RC_FAULT_PARAM;
        node->nv_report_pending = true;
    }
}

int rc_node_init(rc_node_t *node, uint8_t id, bool sim_clock, const rc_hal_t *hal,
                 const rc_io_port_t *io)
{
    if (node == NULL || (id != 1u && id != 2u)) {
        return RC_ERR_ARG;
    }
    /* counters, times and flags start at zero, the alive counter of CommandAck too
     * (rc_e2e_tx_init) */
    *node = (rc_node_t){0};
    node->id = id;
    node->sim_clock = sim_clock;
    node->state = RC_ST_IDLE;
    node->heartbeat_due = true;
    node->job = RC_CMD_NONE;
    node->pending_cmd = RC_CMD_NONE;
    node->last_cmd = RC_CMD_NONE;
    node->last_result = RC_RES_OK;
    node->nv_state = (uint8_t)RC_NODE_NV_NONE;
    node->peer_state = (uint8_t)RC_ST_BOOT;
    rc_robot_default(&node->robot);
    rc_params_defaults(&node->params);
    (void)rc_params_apply(&node->params, &node->robot);
    rc_bus_init(&node->bus, hal);
    rc_ring_init(&node->ring, id, &node->robot, &node->params, &node->bus, io);
    (void)rc_e2e_rx_init(&node->rx_command, RC_E2E_MAX_DELTA);
    return RC_OK;
}

bool rc_node_is_moving(const rc_node_t *node)
{
    switch (node->state) {
    case RC_ST_CENTRING:
    case RC_ST_MOVING:
    case RC_ST_CLAMPING:
    case RC_ST_RELEASING:
    case RC_ST_HOMING:
        return true;
    default:
        return false;
    }
}

/* ---------------------------------------------------------------- outgoing frames */

static void rc_node_send_heartbeat(rc_node_t *node)
{
    struct ringclimb_heartbeat_n1_t hb = {0};
    uint8_t buf[8];
    hb.state = (uint8_t)node->state;
    hb.role = node->id == 1u ? 1u : 2u;
    hb.free = node->ring.clamp == RC_CLAMP_OPEN ? 1u : 0u;
    hb.sim_clock = node->sim_clock ? 1u : 0u;
    hb.clamp = (uint8_t)node->ring.clamp;
    hb.faults = (uint16_t)(node->faults & 0xFFFFu);
    uint32_t up_s = (node->now_ms - node->boot_ms) / 1000u;
    hb.uptime_s = (uint16_t)(up_s > 0xFFFFu ? 0xFFFFu : up_s);
    hb.rejected_low = (uint8_t)(node->bus.rx_rejected & 0xFFu);
    hb.interval_low = (uint8_t)(node->ring.interval & 0xFFu);
    rc_bus_send(&node->bus, RC_NODE_ID(RINGCLIMB_HEARTBEAT_N1_FRAME_ID, node->id), buf,
                ringclimb_heartbeat_n1_pack(buf, &hb, sizeof buf));
}

static void rc_node_send_status(rc_node_t *node)
{
    struct ringclimb_status_n1_t st = {0};
    uint8_t buf[8];
    const rc_bus_t *bus = &node->bus;
    st.rx_frames = (uint16_t)(bus->rx_frames & 0xFFFFu);
    st.rejected = (uint16_t)(bus->rx_rejected > 0xFFFFu ? 0xFFFFu : bus->rx_rejected);
    st.last_reject = (uint8_t)bus->last_reject;
    st.last_reject_id = (uint16_t)(bus->last_reject_id & 0x7FFu);
    st.protocol_version = (uint8_t)RINGCLIMB_PROTOCOL_VERSION;
    rc_bus_send(&node->bus, RC_NODE_ID(RINGCLIMB_STATUS_N1_FRAME_ID, node->id), buf,
                ringclimb_status_n1_pack(buf, &st, sizeof buf));
}

static void rc_node_send_ack(rc_node_t *node, uint8_t seq, rc_cmd_t cmd, rc_result_t res,
                             uint16_t detail)
{
    struct ringclimb_command_ack_n1_t ack = {0};
    uint8_t buf[8];
    ack.node = node->id;
    ack.seq = seq;
    ack.command = (uint8_t)cmd;
    ack.result = (uint8_t)res;
    ack.state = (uint8_t)node->state;
    ack.detail = detail;
    rc_bus_send_e2e(&node->bus, RC_NODE_ID(RINGCLIMB_COMMAND_ACK_N1_FRAME_ID, node->id),
                    (uint8_t)RC_NODE_ID(RINGCLIMB_COMMAND_ACK_N1_E2E_DATA_ID, node->id),
                    &node->tx_ack, buf, ringclimb_command_ack_n1_pack(buf, &ack, sizeof buf));
}

static void rc_node_send_param_reply(rc_node_t *node, uint8_t seq, uint8_t op,
                                     rc_param_status_t status, uint16_t param_id, int32_t value)
{
    struct ringclimb_param_reply_n1_t rep = {0};
    uint8_t buf[8];
    rep.seq = seq;
    rep.op = op;
    rep.status = (uint8_t)status;
    rep.param_id = param_id;
    rep.value = value;
    rc_bus_send(&node->bus, RC_NODE_ID(RINGCLIMB_PARAM_REPLY_N1_FRAME_ID, node->id), buf,
                ringclimb_param_reply_n1_pack(buf, &rep, sizeof buf));
}

/* ---------------------------------------------------------------- commands and parameters */

rc_result_t rc_node_command(rc_node_t *node, rc_cmd_t cmd, int32_t arg_mm, uint16_t *detail)
{
    *detail = 0;
    switch (cmd) {
    case RC_CMD_CLIMB:
    case RC_CMD_DESCEND:
    case RC_CMD_HOME:
        if (node->id != 1u) {
            return RC_RES_NOT_MASTER;
        }
        if (cmd != RC_CMD_HOME && (arg_mm <= 0 || arg_mm > RC_CLIMB_MAX_MM)) {
            *detail = (uint16_t)RC_CLIMB_MAX_MM;
            return RC_RES_BAD_ARG;
        }
        if (node->estop || node->state == RC_ST_FAULT || (node->faults & RC_FAULT_PARAM) != 0u) {
            *detail = (uint16_t)(node->faults & 0xFFFFu);
            return RC_RES_FAULT_ACTIVE;
        }
        if (rc_node_is_moving(node) || node->pending_cmd != RC_CMD_NONE) {
            return RC_RES_BUSY;
        }
        node->job = cmd;
        node->job_target_mm = cmd == RC_CMD_HOME ? 0 : arg_mm;
        node->pending_cmd = cmd;
        node->pending_mm = node->job_target_mm;
        node->state = RC_ST_RELEASING; /* the gait starts by opening the free ring */
        return RC_RES_OK;
    case RC_CMD_STOP:
        if (node->estop || node->state == RC_ST_FAULT) {
            return RC_RES_FAULT_ACTIVE;
        }
        node->job = RC_CMD_NONE;
        if (node->id == 1u && (rc_node_is_moving(node) || node->pending_cmd != RC_CMD_NONE)) {
            node->pending_cmd = RC_CMD_STOP; /* the gait finishes the interval and clamps */
        }
        return RC_RES_OK;
    case RC_CMD_ESTOP:
        node->job = RC_CMD_NONE;
        node->estop = true;
        node->state = RC_ST_ESTOP;
        node->faults |= RC_FAULT_ESTOP;
        node->pending_cmd = RC_CMD_ESTOP;
        return RC_RES_OK;
    case RC_CMD_RESUME:
        if (!node->estop && node->state != RC_ST_FAULT && node->state != RC_ST_STOPPED) {
            /* nothing to resume: idle stays idle; a moving robot is not interrupted */
            if (rc_node_is_moving(node)) {
                return RC_RES_REFUSED_STATE;
            }
            rc_node_clear_nv_fault(node);
            return RC_RES_OK;
        }
        rc_node_clear_nv_fault(node);
        node->estop = false;
        node->faults = 0;
        node->pending_cmd = RC_CMD_NONE;
        rc_gait_resume(&node->ring.gait);
        node->state = RC_ST_IDLE;
        return RC_RES_OK;
    case RC_CMD_REPORT:
        node->heartbeat_due = true;
        node->nv_report_pending = node->nv_report_pending || (node->faults & RC_FAULT_PARAM) != 0u;
        return RC_RES_OK;
    default:
        return RC_RES_UNKNOWN_COMMAND;
    }
}

rc_param_status_t rc_node_param_get(const rc_node_t *node, int index, int32_t *value)
{
    if (rc_param_def(index) == NULL) {
        return RC_PST_UNKNOWN_ID;
    }
    *value = node->params.v[index];
    return RC_PST_OK;
}

/* The parameter write rule: the robot idle with both rings clamped.
 *  - idle: this node IDLE with no command pending, and the other node's latest heartbeat
 *    (fresh: within peer_timeout_ms + heartbeat_ms) says IDLE;
 *  - own ring clamped: the clamp output not released and the clamp confirmed closed (closed
 *    switch and every pad in contact);
 *  - other ring clamped: its latest ClampState (E2E checked, fresh) says CLOSED_CONFIRMED.
 * Power-up: until the first clamp reading, the first ClampState and the first heartbeat of the
 * other node, with the own clamp never released since power-up, nothing can have opened a ring
 * (the presses are spring-applied, power-released) and both rings are taken as clamped. */
static rc_param_status_t rc_node_param_write_allowed(const rc_node_t *node)
{
    uint32_t timeout = (uint32_t)node->params.v[RC_P_PEER_TIMEOUT_MS];
    const rc_ring_ctl_t *ring = &node->ring;
    bool power_up = !node->peer_heard && !ring->peer_clamp_seen &&
                    ring->clamp == RC_CLAMP_UNKNOWN && !node->released_once;
    bool peer_idle = node->peer_heard &&
                     node->now_ms - node->peer_state_ms <=
                         timeout + (uint32_t)node->params.v[RC_P_HEARTBEAT_MS] &&
                     node->peer_state == (uint8_t)RC_ST_IDLE;
    if (node->state != RC_ST_IDLE || node->pending_cmd != RC_CMD_NONE ||
        (!power_up && !peer_idle)) {
        return RC_PST_REFUSED_MOVING;
    }
    bool own = !ring->release && ring->clamp == RC_CLAMP_CLOSED_CONFIRMED;
    bool other = ring->peer_clamp_seen && node->now_ms - ring->peer_clamp_ms <= timeout &&
                 ring->peer_clamp == RC_CLAMP_CLOSED_CONFIRMED;
    return power_up || (own && other) ? RC_PST_OK : RC_PST_REFUSED_UNCLAMPED;
}

rc_param_status_t rc_node_param_set(rc_node_t *node, int index, int32_t value)
{
    if (rc_param_def(index) == NULL) {
        return RC_PST_UNKNOWN_ID;
    }
    rc_param_status_t allowed = rc_node_param_write_allowed(node);
    if (allowed != RC_PST_OK) {
        return allowed;
    }
    rc_params_t trial = node->params;
    if (rc_params_set(&trial, index, value) != RC_OK) {
        return RC_PST_OUT_OF_RANGE;
    }
    rc_robot_t robot = node->robot;
    if (rc_params_apply(&trial, &robot) != RC_OK) {
        return RC_PST_OUT_OF_RANGE;
    }
    const rc_hal_t *hal = node->bus.hal;
    if (hal != NULL && hal->params_store != NULL && hal->params_store(hal->ctx, &trial) != 0) {
        return RC_PST_STORE_FAILED; /* nothing changed: the stored set is still the old one */
    }
    if (node->nv_state != (uint8_t)RC_NODE_NV_NONE) {
        node->nv_state = (uint8_t)RC_NODE_NV_STORED;
    }
    node->params = trial;
    node->robot = robot;
    return RC_PST_OK;
}

/* ---------------------------------------------------------------- received frames */

static bool rc_target_is_me(const rc_node_t *node, uint8_t target)
{
    return target == node->id || target == RC_TARGET_ALL;
}

static void rc_node_rx_command(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_host_command_t msg;
    /* Every node checks every host command (the host's alive counter runs over all of them,
     * whichever node they address); only then does the target decide who acts. */
    bool recent = node->have_last_command &&
                  node->now_ms - node->last_command_ms < RC_COMMAND_SILENCE_MS;
    if (!recent) {
        rc_e2e_rx_reset(&node->rx_command); /* a new host session starts its own counter */
    }
    int rc = rc_e2e_rx_check(&node->rx_command, RINGCLIMB_HOST_COMMAND_E2E_DATA_ID, data, len,
                             RINGCLIMB_HOST_COMMAND_LENGTH);
    if (rc == RC_E2E_ERR_LEN) {
        rc_bus_reject(&node->bus, can_id, RC_REJ_LENGTH);
        return;
    }
    if (rc == RC_E2E_ERR_CRC) {
        rc_bus_reject(&node->bus, can_id, RC_REJ_CRC);
        return;
    }
    if (rc != RC_E2E_OK) {
        rc_bus_reject(&node->bus, can_id, RC_REJ_COUNTER);
        return;
    }
    if (ringclimb_host_command_unpack(&msg, data, len) != 0) {
        rc_bus_reject(&node->bus, can_id, RC_REJ_LENGTH);
        return;
    }
    node->last_command_ms = node->now_ms;
    if (!rc_target_is_me(node, msg.target)) {
        node->have_last_command = true;
        return;
    }
    if (recent && msg.seq == node->last_seq && (rc_cmd_t)msg.command == node->last_cmd) {
        rc_node_send_ack(node, msg.seq, node->last_cmd, node->last_result, node->last_detail);
        return; /* a retry of the command just executed */
    }
    node->have_last_command = true;
    if (!ringclimb_host_command_command_is_in_range(msg.command)) {
        rc_bus_reject(&node->bus, can_id, RC_REJ_RANGE);
        rc_node_send_ack(node, msg.seq, (rc_cmd_t)msg.command, RC_RES_UNKNOWN_COMMAND, 0);
        return;
    }
    uint16_t detail;
    rc_result_t res = rc_node_command(node, (rc_cmd_t)msg.command, msg.arg, &detail);
    if (res != RC_RES_OK) {
        /* refused (it changed nothing): a rejected frame, counted, and acknowledged with why */
        rc_bus_reject(&node->bus, can_id,
                      res == RC_RES_BAD_ARG      ? RC_REJ_RANGE
                      : res == RC_RES_NOT_MASTER ? RC_REJ_TARGET
                                                 : RC_REJ_STATE);
    }
    node->last_seq = msg.seq;
    node->last_cmd = (rc_cmd_t)msg.command;
    node->last_result = res;
    node->last_detail = detail;
    rc_node_send_ack(node, msg.seq, (rc_cmd_t)msg.command, res, detail);
}

static void rc_node_rx_param(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_param_request_t req;
    if (len != RINGCLIMB_PARAM_REQUEST_LENGTH) {
        rc_bus_reject(&node->bus, can_id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_param_request_unpack(&req, data, len);
    if (req.target != node->id) {
        return;
    }
    int32_t value = 0;
    rc_param_status_t st;
    uint16_t pid = req.param_id;
    if (req.op == 0u || req.op == 1u) {
        int index = rc_param_find_id(req.param_id);
        if (index < 0) {
            st = RC_PST_UNKNOWN_ID;
        } else if (req.op == 0u) {
            st = rc_node_param_get(node, index, &value);
        } else {
            st = rc_node_param_set(node, index, req.value);
            (void)rc_node_param_get(node, index, &value);
        }
    } else if (req.op == 2u) {
        /* get by index: enumerate the table */
        const rc_param_def_t *def = rc_param_def((int)req.param_id);
        if (def == NULL) {
            st = RC_PST_UNKNOWN_ID;
        } else {
            st = rc_node_param_get(node, (int)req.param_id, &value);
            pid = rc_param_id((int)req.param_id);
        }
    } else {
        st = RC_PST_BAD_OP;
    }
    if (st == RC_PST_UNKNOWN_ID || st == RC_PST_OUT_OF_RANGE || st == RC_PST_BAD_OP ||
        st == RC_PST_REFUSED_MOVING || st == RC_PST_REFUSED_UNCLAMPED) {
        rc_bus_reject(&node->bus, can_id,
                      st == RC_PST_UNKNOWN_ID ? RC_REJ_UNKNOWN_ID
                      : st == RC_PST_OUT_OF_RANGE || st == RC_PST_BAD_OP ? RC_REJ_RANGE
                                                                        : RC_REJ_STATE);
    }
    rc_node_send_param_reply(node, req.seq, req.op, st, pid, value);
}

static void rc_node_periodic(rc_node_t *node)
{
    uint32_t period = (uint32_t)node->params.v[RC_P_HEARTBEAT_MS];
    if (node->heartbeat_due || node->now_ms - node->last_heartbeat_ms >= period) {
        node->heartbeat_due = false;
        node->last_heartbeat_ms = node->now_ms;
        rc_node_send_heartbeat(node);
        rc_node_send_status(node);
        if (node->nv_report_pending) {
            rc_node_send_nv_fault(node);
        }
    }
}

void rc_node_rx(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len)
{
    if (!rc_bus_rx(&node->bus, can_id, len)) {
        return;
    }
    if (can_id == RINGCLIMB_HOST_COMMAND_FRAME_ID) {
        rc_node_rx_command(node, can_id, data, len);
    } else if (can_id == RINGCLIMB_PARAM_REQUEST_FRAME_ID) {
        rc_node_rx_param(node, can_id, data, len);
    } else if (can_id == RC_NODE_ID(RINGCLIMB_HEARTBEAT_N1_FRAME_ID, 3u - node->id)) {
        /* the other node's state (signal State, bits 0-7) for the parameter write rule */
        if (len != RINGCLIMB_HEARTBEAT_N1_LENGTH) {
            rc_bus_reject(&node->bus, can_id, RC_REJ_LENGTH);
            return;
        }
        node->peer_heard = true;
        node->peer_state = data[0];
        node->peer_state_ms = node->now_ms;
    } else {
        (void)rc_ring_rx(&node->ring, can_id, data, len);
    }
    /* every other identifier is another participant's traffic */
}

/* ---------------------------------------------------------------- the I/O seam (rc_io.h) */

int rc_node_ranges_in(rc_node_t *node, const rc_io_ranges_t *in)
{
    return rc_ring_ranges_in(&node->ring, in);
}

int rc_node_legs_in(rc_node_t *node, uint8_t first, uint8_t count, const int32_t *len_um,
                    uint32_t t_ms)
{
    return rc_ring_legs_in(&node->ring, first, count, len_um, t_ms);
}

int rc_node_clamp_in(rc_node_t *node, const rc_io_clamp_in_t *in)
{
    return rc_ring_clamp_in(&node->ring, in);
}

/* One control step at node->now_ms: the control loop, then what it reports kept by the node. */
static void rc_node_control(rc_node_t *node)
{
    rc_ring_ctl_t *ring = &node->ring;
    rc_cmd_t cmd = node->pending_cmd;
    if (node->id == 1u) {
        node->pending_cmd = RC_CMD_NONE; /* handed to the gait */
    }
    uint32_t raised;
    rc_ring_control(ring, node->estop, cmd, node->pending_mm, &raised);
    node->faults |= raised;
    if (node->id == 1u && !node->estop) {
        node->state = ring->gait.node_state;
    }
    node->released_once = node->released_once || ring->release;
}

void rc_node_control_step(rc_node_t *node, uint32_t now_ms)
{
    node->now_ms = now_ms;
    node->ring.now_ms = now_ms;
    rc_node_control(node);
    rc_node_periodic(node);
}

void rc_node_step(rc_node_t *node, uint32_t now_ms)
{
    if (node->sim_clock) {
        return; /* time moves with rc_node_control_step only */
    }
    node->now_ms = now_ms;
    node->ring.now_ms = now_ms;
    if (now_ms - node->last_control_ms >= (uint32_t)node->params.v[RC_P_CONTROL_PERIOD_MS]) {
        node->last_control_ms = now_ms;
        rc_node_control(node);
    }
    rc_node_periodic(node);
}

/* ---------------------------------------------------------------- names */

const char *rc_node_state_name(rc_state_t state)
{
    static const char *const names[] = {"boot",      "idle",   "centring", "moving", "clamping",
                                        "releasing", "homing", "stopped",  "estop",  "fault"};
    return (unsigned)state < 10u ? names[state] : "?";
}

const char *rc_node_clamp_name(rc_clamp_t clamp)
{
    static const char *const names[] = {"unknown", "open",    "closing",
                                        "closed",  "opening", "fault"};
    return (unsigned)clamp < 6u ? names[clamp] : "?";
}

const char *rc_node_result_name(rc_result_t result)
{
    static const char *const names[] = {"ok",   "refused_state", "bad_arg",      "unknown_command",
                                        "busy", "interlock",     "fault_active", "not_master"};
    return (unsigned)result < 8u ? names[result] : "?";
}

const char *rc_node_reject_name(rc_reject_t reject)
{
    static const char *const names[] = {"none",  "length", "crc",        "counter",
                                        "range", "state",  "unknown_id", "target"};
    return (unsigned)reject < 8u ? names[reject] : "?";
}
