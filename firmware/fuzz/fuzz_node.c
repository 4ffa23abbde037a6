/* Fuzz harness: a node's CAN receive path and control loop (firmware/src/rc_node.c, rc_ring.c,
 * rc_bus.c, rc_e2e.c, the gait behind them) through the POSIX port's entry points: every frame
 * to rc_sim_io_rx (firmware/port/sim: the simulation's I/O frames to the node's I/O interface,
 * every other frame to rc_node_rx) and rc_node_step for wall-clock time
 * (firmware/port/posix/main.c); in simulated-clock mode SimTick frames carry the time.
 *
 * Input: a config byte (bit 0 node 2, bit 1 simulated clock, bit 2 the parameter store fails),
 * then operations, each an op byte (low 3 bits the kind, high 5 bits a selector) and its bytes:
 *   0 raw frame: a DBC id (or any 11-bit id), a DLC 0..15 (above 8 must be refused), bytes;
 *   1 E2E frame: one of the protected messages with its correct CRC and a counter that steps by
 *     1, 2, 0 (repeat) or anything, the other bytes from the input;
 *   2 HostCommand and 3 ParamRequest, built field by field (E2E applied as in 1);
 *   4 wall-clock time passes (rc_node_step) and 5 a SimTick (time forward, or anywhere);
 *   6 plant inputs: measured legs, clamp switches, ultrasonic readings;
 *   7 the other node: its ClampState, node 2's Centring set, node 1's ClampRequest.
 * Frames are handed over in buffers of exactly their DLC (a read past it is an ASan report).
 *
 * Invariants (abort = finding):
 *   - rx_frames counts each frame of DLC <= 8; rx_rejected only grows, by at most one per frame;
 *   - a rejected frame changes nothing but the counters, the E2E receive state (length and CRC
 *     failures not even that) and the record of a refused command; a frame failing length, CRC
 *     or counter gets no answer at all;
 *   - a frame the node does not take (another participant's traffic, its own ids, the other
 *     node's inputs, simulation I/O on a wall-clock node) changes nothing and is not answered;
 *   - a HostCommand that passes length and CRC and addresses the node is answered by exactly one
 *     CommandAck (same Seq and command, the node's state after it) unless its counter is stale;
 *     a refusal (or a retry) changes nothing, a refusal is counted, and an accepted command was
 *     allowed in the state before it (the table in check_command);
 *   - a ParamRequest for the node gets one ParamReply (same Seq, op); a failure changes nothing;
 *   - everything the node sends is one of its own ids with the DBC length, every protected frame
 *     carries a valid CRC and a counter stepping by 1;
 *   - the interlock: SimClampOut asks to release a clamp only while the other node's last fresh
 *     ClampState (CRC valid, counter stepped by 1..2, within peer_timeout_ms; tracked here
 *     independently of the firmware) says CLOSED_CONFIRMED;
 *   - a SimTick (simulated clock) is answered by exactly one SimStepDone echoing it, as the last
 *     frame of the step; states and enums stay in their ranges.
 */
#include "fuzz_common.h"
#include "rc_node.h"
#include "rc_sim_io.h"
#include "ringclimb.h"
#include "ringclimb_e2e_ids.h"

#define FZ_SENT_MAX 256u

typedef struct {
    uint32_t id;
    uint8_t len;
    uint8_t data[8];
} fz_frame_t;

typedef struct {
    uint16_t frame_id;
    uint8_t data_id;
    uint8_t length;
} fz_e2e_t;

#define FZ_E2E_ROW(name, fid, did, len, delta) {fid, did, len},
static const fz_e2e_t fz_e2e[] = {RINGCLIMB_E2E_MESSAGES(FZ_E2E_ROW)};
#define FZ_E2E_COUNT (sizeof fz_e2e / sizeof fz_e2e[0])

/* Every id of the DBC, for the raw-frame operation. */
static const uint16_t fz_ids[] = {
    0x010, 0x021, 0x022, 0x031, 0x032, 0x041, 0x042, 0x051, 0x052, 0x060, 0x061, 0x062,
    0x081, 0x082, 0x091, 0x092, 0x0A1, 0x101, 0x102, 0x111, 0x121, 0x700, 0x701, 0x711,
    0x712, 0x720, 0x721, 0x731, 0x732, 0x741, 0x742, 0x7E0, 0x7E1, 0x7E2,
};
#define FZ_N_IDS (sizeof fz_ids / sizeof fz_ids[0])

static struct {
    rc_node_t node;
    rc_node_t before;
    rc_node_t norm_a;
    rc_node_t norm_b;
    rc_hal_t hal;
    rc_sim_io_t simio;
    rc_io_port_t io;
    uint8_t id;
    bool sim;
    bool store_fail;
    uint32_t wall_ms;
    uint32_t sim_us;
    uint32_t tick;
    uint8_t tx_counter[FZ_E2E_COUNT]; /* the harness as sender of each protected message */
    fz_frame_t sent[FZ_SENT_MAX];
    unsigned nsent;
    bool out_seen[FZ_E2E_COUNT];     /* the node as sender: last counter per protected message */
    uint8_t out_counter[FZ_E2E_COUNT];
    /* the other node's ClampState as this harness judges it */
    bool peer_synced;
    uint8_t peer_last;
    bool peer_seen;
    uint8_t peer_state;
    uint32_t peer_ms;
    /* the ideal plant of op 6: what the node last commanded */
    uint16_t leg_set_10um[RC_LEGS];
    bool release_own;
    uint8_t request_peer; /* node 1's last ClampRequest: 1 close, 2 open */
    uint8_t plant_interval;
} g;

static int fz_e2e_index(uint32_t frame_id)
{
    for (unsigned k = 0; k < FZ_E2E_COUNT; ++k) {
        if (fz_e2e[k].frame_id == frame_id) {
            return (int)k;
        }
    }
    return -1;
}

static bool fz_moving(rc_state_t s)
{
    return s == RC_ST_CENTRING || s == RC_ST_MOVING || s == RC_ST_CLAMPING ||
           s == RC_ST_RELEASING || s == RC_ST_HOMING;
}

/* The DBC length of an id this node may send; 0 if it is not the node's to send. */
static uint8_t fz_tx_length(uint32_t id)
{
    uint32_t base = id - (g.id - 1u); /* the node-1 id of a per-node message */
    switch (base) {
    case RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID: return RINGCLIMB_CLAMP_REQUEST_N1_LENGTH;
    case RINGCLIMB_CLAMP_STATE_N1_FRAME_ID: return RINGCLIMB_CLAMP_STATE_N1_LENGTH;
    case RINGCLIMB_COMMAND_ACK_N1_FRAME_ID: return RINGCLIMB_COMMAND_ACK_N1_LENGTH;
    case RINGCLIMB_FAULT_REPORT_N1_FRAME_ID: return RINGCLIMB_FAULT_REPORT_N1_LENGTH;
    case RINGCLIMB_PARAM_REPLY_N1_FRAME_ID: return RINGCLIMB_PARAM_REPLY_N1_LENGTH;
    case RINGCLIMB_HEARTBEAT_N1_FRAME_ID: return RINGCLIMB_HEARTBEAT_N1_LENGTH;
    case RINGCLIMB_STATUS_N1_FRAME_ID: return RINGCLIMB_STATUS_N1_LENGTH;
    case RINGCLIMB_CENTRING_N1_FRAME_ID: return RINGCLIMB_CENTRING_N1_LENGTH;
    case RINGCLIMB_SIM_CLAMP_OUT_N1_FRAME_ID: return RINGCLIMB_SIM_CLAMP_OUT_N1_LENGTH;
    case RINGCLIMB_SIM_STEP_DONE_N1_FRAME_ID: return g.sim ? RINGCLIMB_SIM_STEP_DONE_N1_LENGTH : 0u;
    default: break;
    }
    if (g.id != 1u) {
        return 0u;
    }
    switch (id) { /* node 1 only */
    case RINGCLIMB_PROGRESS_N1_FRAME_ID: return RINGCLIMB_PROGRESS_N1_LENGTH;
    case RINGCLIMB_IK_POSE_N1_FRAME_ID: return RINGCLIMB_IK_POSE_N1_LENGTH;
    case RINGCLIMB_IK_LEGS_N1_FRAME_ID: return RINGCLIMB_IK_LEGS_N1_LENGTH;
    case RINGCLIMB_SIM_LEG_SET123_N1_FRAME_ID: return RINGCLIMB_SIM_LEG_SET123_N1_LENGTH;
    case RINGCLIMB_SIM_LEG_SET456_N1_FRAME_ID: return RINGCLIMB_SIM_LEG_SET456_N1_LENGTH;
    default: return 0u;
    }
}

/* Is id one the node takes in (in this clock mode)? */
static bool fz_rx_id(uint32_t id)
{
    uint8_t n = g.id;
    uint8_t peer = n == 1u ? 2u : 1u;
    if (id == RINGCLIMB_HOST_COMMAND_FRAME_ID || id == RINGCLIMB_PARAM_REQUEST_FRAME_ID ||
        id == RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, peer) ||
        id == RC_NODE_ID(RINGCLIMB_HEARTBEAT_N1_FRAME_ID, peer)) {
        return true; /* the peer's heartbeat: its state, for the parameter write rule */
    }
    if (n == 1u && id == RINGCLIMB_CENTRING_N2_FRAME_ID) {
        return true;
    }
    if (n == 2u && id == RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID) {
        return true;
    }
    return (g.sim && id == RINGCLIMB_SIM_TICK_FRAME_ID) || /* a wall node ignores the time */
           id == RC_NODE_ID(RINGCLIMB_SIM_CLAMP_IN_N1_FRAME_ID, n) ||
           id == RC_NODE_ID(RINGCLIMB_SIM_ULTRASONIC_N1_FRAME_ID, n) ||
           (n == 1u && (id == RINGCLIMB_SIM_LEG_POS123_N1_FRAME_ID ||
                        id == RINGCLIMB_SIM_LEG_POS456_N1_FRAME_ID));
}

/* Returns whether the frame asks to release the clamp. */
static bool fz_check_release(const uint8_t *data, uint8_t len)
{
    struct ringclimb_sim_clamp_out_n1_t m;
    FZ_CHECK(ringclimb_sim_clamp_out_n1_unpack(&m, data, len) == 0, "SimClampOut unpack");
    if (m.release == 0u) {
        return false;
    }
    uint32_t timeout = (uint32_t)g.node.params.v[RC_P_PEER_TIMEOUT_MS];
    FZ_CHECK(g.peer_seen && g.peer_state == (uint8_t)RC_CLAMP_CLOSED_CONFIRMED &&
                 g.node.now_ms - g.peer_ms <= timeout,
             "node %u releases its clamp without a fresh CLOSED_CONFIRMED from the other node "
             "(seen %d state %u age %u ms, timeout %u)",
             (unsigned)g.id, g.peer_seen, (unsigned)g.peer_state,
             (unsigned)(g.node.now_ms - g.peer_ms), (unsigned)timeout);
    return true;
}

static int fz_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t len)
{
    (void)ctx;
    FZ_CHECK(id <= 0x7FFu && len <= 8u, "sent id 0x%X len %u", (unsigned)id, (unsigned)len);
    uint8_t want = fz_tx_length(id);
    FZ_CHECK(want != 0u, "node %u sent id 0x%03X, not its own", (unsigned)g.id, (unsigned)id);
    FZ_CHECK(len == want, "id 0x%03X sent with DLC %u, DBC %u", (unsigned)id, (unsigned)len,
             (unsigned)want);
    int k = fz_e2e_index(id);
    if (k >= 0) {
        FZ_CHECK(rc_e2e_check(fz_e2e[k].data_id, data, len, fz_e2e[k].length) == RC_E2E_OK,
                 "id 0x%03X sent with a bad CRC", (unsigned)id);
        uint8_t c = rc_e2e_counter(data);
        FZ_CHECK(!g.out_seen[k] || c == ((g.out_counter[k] + 1u) & 15u),
                 "id 0x%03X counter %u after %u", (unsigned)id, (unsigned)c,
                 (unsigned)g.out_counter[k]);
        g.out_seen[k] = true;
        g.out_counter[k] = c;
    }
    if (id == RC_NODE_ID(RINGCLIMB_SIM_CLAMP_OUT_N1_FRAME_ID, g.id)) {
        g.release_own = fz_check_release(data, len);
    } else if (id == RINGCLIMB_SIM_LEG_SET123_N1_FRAME_ID) {
        struct ringclimb_sim_leg_set123_n1_t m;
        (void)ringclimb_sim_leg_set123_n1_unpack(&m, data, len);
        g.leg_set_10um[0] = m.leg1_set_10um;
        g.leg_set_10um[1] = m.leg2_set_10um;
        g.leg_set_10um[2] = m.leg3_set_10um;
    } else if (id == RINGCLIMB_SIM_LEG_SET456_N1_FRAME_ID) {
        struct ringclimb_sim_leg_set456_n1_t m;
        (void)ringclimb_sim_leg_set456_n1_unpack(&m, data, len);
        g.leg_set_10um[3] = m.leg4_set_10um;
        g.leg_set_10um[4] = m.leg5_set_10um;
        g.leg_set_10um[5] = m.leg6_set_10um;
    } else if (id == RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID) {
        struct ringclimb_clamp_request_n1_t m;
        (void)ringclimb_clamp_request_n1_unpack(&m, data, len);
        g.request_peer = m.request;
    }
    FZ_CHECK(g.nsent < FZ_SENT_MAX, "more than %u frames from one call", FZ_SENT_MAX);
    fz_frame_t *f = &g.sent[g.nsent++];
    f->id = id;
    f->len = len;
    memcpy(f->data, data, len);
    return 0;
}

static int fz_store(void *ctx, const rc_params_t *params)
{
    (void)ctx;
    FZ_CHECK(rc_params_check(params) == RC_OK, "an inconsistent parameter set reached storage");
    return g.store_fail ? -1 : 0;
}

enum {
    FZ_N_COUNTERS = 1u, /* frame counters, last reject, transmit counters */
    FZ_N_E2E = 2u,      /* E2E receive state and host-command session */
    FZ_N_LAST = 4u,     /* the record of the last command (for retries) */
    FZ_N_HB = 8u,       /* a heartbeat asked for */
};

static void fz_normalize(rc_node_t *n, unsigned what)
{
    if ((what & FZ_N_COUNTERS) != 0u) {
        n->bus.rx_frames = 0;
        n->bus.rx_rejected = 0;
        n->bus.last_reject = RC_REJ_NONE;
        n->bus.last_reject_id = 0;
        n->bus.tx_frames = 0;
        n->bus.tx_errors = 0;
        memset(&n->tx_ack, 0, sizeof n->tx_ack);
    }
    if ((what & FZ_N_E2E) != 0u) {
        memset(&n->rx_command, 0, sizeof n->rx_command);
        memset(&n->ring.rx_peer_clamp, 0, sizeof n->ring.rx_peer_clamp);
        memset(&n->ring.rx_request, 0, sizeof n->ring.rx_request);
        n->last_command_ms = 0;
        n->have_last_command = false;
    }
    if ((what & FZ_N_LAST) != 0u) {
        n->last_seq = 0;
        n->last_cmd = RC_CMD_NONE;
        n->last_result = RC_RES_OK;
        n->last_detail = 0;
    }
    if ((what & FZ_N_HB) != 0u) {
        n->heartbeat_due = false;
    }
}

/* The node is as before, up to the fields in `what`. */
static bool fz_unchanged(unsigned what)
{
    memcpy(&g.norm_a, &g.before, sizeof g.norm_a);
    memcpy(&g.norm_b, &g.node, sizeof g.norm_b);
    fz_normalize(&g.norm_a, what);
    fz_normalize(&g.norm_b, what);
    return memcmp(&g.norm_a, &g.norm_b, sizeof g.norm_a) == 0;
}

static void fz_check_ranges(void)
{
    const rc_node_t *n = &g.node;
    FZ_CHECK((unsigned)n->state <= (unsigned)RC_ST_FAULT, "state %d", (int)n->state);
    FZ_CHECK((unsigned)n->ring.clamp <= (unsigned)RC_CLAMP_FAULT, "clamp %d",
             (int)n->ring.clamp);
    FZ_CHECK((unsigned)n->ring.gait.state <= (unsigned)RC_GS_FAULT, "gait state %d",
             (int)n->ring.gait.state);
    FZ_CHECK((unsigned)n->bus.last_reject <= (unsigned)RC_REJ_TARGET, "last_reject %d",
             (int)n->bus.last_reject);
    FZ_CHECK(rc_params_check(&n->params) == RC_OK, "parameters inconsistent");
}

/* The peer's ClampState as the protocol defines freshness (protocol/README.md). */
static void fz_model_peer(uint32_t id, const uint8_t *data, uint8_t len)
{
    uint8_t peer = g.id == 1u ? 2u : 1u;
    if (id != RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, peer)) {
        return;
    }
    uint8_t did = (uint8_t)RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_E2E_DATA_ID, peer);
    if (len != RINGCLIMB_CLAMP_STATE_N1_LENGTH || data[0] != rc_e2e_crc(did, data, len)) {
        return;
    }
    uint8_t c = data[1] & 15u;
    if (!g.peer_synced) {
        g.peer_synced = true;
        g.peer_last = c;
        return; /* initial: a reference, not evidence */
    }
    uint8_t delta = (uint8_t)((c - g.peer_last) & 15u);
    if (delta == 0u) {
        return;
    }
    g.peer_last = c;
    uint8_t state = (uint8_t)(data[1] >> 4);
    if (delta <= RINGCLIMB_CLAMP_STATE_N1_E2E_MAX_DELTA && state <= (uint8_t)RC_CLAMP_FAULT) {
        g.peer_seen = true;
        g.peer_state = state;
        g.peer_ms = g.node.now_ms;
    }
}

static void fz_step_checks(void);

static const fz_frame_t *fz_find_sent(uint32_t id, unsigned *count)
{
    const fz_frame_t *first = NULL;
    *count = 0;
    for (unsigned i = 0; i < g.nsent; ++i) {
        if (g.sent[i].id == id) {
            if (first == NULL) {
                first = &g.sent[i];
            }
            ++*count;
        }
    }
    return first;
}

/* An accepted command must have been allowed in the state before it. */
static void fz_check_command(const struct ringclimb_host_command_t *m)
{
    const rc_node_t *b = &g.before;
    const rc_node_t *a = &g.node;
    bool blocked = b->estop || b->state == RC_ST_FAULT;
    switch ((rc_cmd_t)m->command) {
    case RC_CMD_CLIMB:
    case RC_CMD_DESCEND:
    case RC_CMD_HOME:
        FZ_CHECK(g.id == 1u, "node 2 accepted a motion command");
        FZ_CHECK(m->command == RC_CMD_HOME || (m->arg >= 1 && m->arg <= RC_CLIMB_MAX_MM),
                 "motion accepted with arg %d", (int)m->arg);
        FZ_CHECK(!blocked && !fz_moving(b->state) && b->pending_cmd == RC_CMD_NONE,
                 "motion command accepted in state %s (estop %d, pending %d)",
                 rc_node_state_name(b->state), b->estop, (int)b->pending_cmd);
        FZ_CHECK(a->state == RC_ST_RELEASING, "motion accepted, state %s",
                 rc_node_state_name(a->state));
        break;
    case RC_CMD_STOP:
        FZ_CHECK(!blocked, "stop accepted during estop/fault");
        break;
    case RC_CMD_ESTOP:
        FZ_CHECK(a->estop && a->state == RC_ST_ESTOP, "estop accepted, state %s",
                 rc_node_state_name(a->state));
        break;
    case RC_CMD_RESUME:
        if (b->estop || b->state == RC_ST_FAULT || b->state == RC_ST_STOPPED) {
            FZ_CHECK(a->state == RC_ST_IDLE && !a->estop, "resume accepted, state %s",
                     rc_node_state_name(a->state));
        } else {
            FZ_CHECK(!fz_moving(b->state) && fz_unchanged(FZ_N_COUNTERS | FZ_N_E2E | FZ_N_LAST),
                     "resume with nothing to resume changed the node");
        }
        break;
    case RC_CMD_REPORT:
        FZ_CHECK(fz_unchanged(FZ_N_COUNTERS | FZ_N_E2E | FZ_N_LAST | FZ_N_HB),
                 "report changed the node");
        break;
    default:
        FZ_CHECK(false, "command %u accepted", (unsigned)m->command);
    }
}

static void fz_after_command(const uint8_t *data, uint8_t len, uint32_t drej)
{
    if (len != RINGCLIMB_HOST_COMMAND_LENGTH ||
        rc_e2e_check(RINGCLIMB_HOST_COMMAND_E2E_DATA_ID, data, len, len) != RC_E2E_OK) {
        return; /* covered by the rejection checks */
    }
    struct ringclimb_host_command_t m;
    FZ_CHECK(ringclimb_host_command_unpack(&m, data, len) == 0, "unpack");
    unsigned acks = 0;
    const fz_frame_t *ack_f =
        fz_find_sent(RC_NODE_ID(RINGCLIMB_COMMAND_ACK_N1_FRAME_ID, g.id), &acks);
    if (drej == 1u && g.node.bus.last_reject == RC_REJ_COUNTER) {
        FZ_CHECK(acks == 0u, "a stale command acknowledged");
        return; /* every node checks every command's counter, whoever it addresses */
    }
    bool for_me = m.target == g.id || m.target == 15u;
    if (!for_me) {
        FZ_CHECK(acks == 0u && drej == 0u, "a command for node %u acked/rejected by node %u",
                 (unsigned)m.target, (unsigned)g.id);
        FZ_CHECK(fz_unchanged(FZ_N_COUNTERS | FZ_N_E2E), "a command for another node acted on");
        return;
    }
    FZ_CHECK(acks == 1u, "%u acks for one command", acks);
    struct ringclimb_command_ack_n1_t ack;
    FZ_CHECK(ringclimb_command_ack_n1_unpack(&ack, ack_f->data, ack_f->len) == 0, "ack unpack");
    FZ_CHECK(ack.node == g.id && ack.seq == m.seq && ack.command == m.command,
             "ack node %u seq %u cmd %u for seq %u cmd %u", (unsigned)ack.node,
             (unsigned)ack.seq, (unsigned)ack.command, (unsigned)m.seq, (unsigned)m.command);
    FZ_CHECK(ack.state == (uint8_t)g.node.state, "ack state %u, node %u", (unsigned)ack.state,
             (unsigned)g.node.state);
    const rc_node_t *b = &g.before;
    bool retry = b->have_last_command && b->now_ms - b->last_command_ms < RC_COMMAND_SILENCE_MS &&
                 m.seq == b->last_seq && (rc_cmd_t)m.command == b->last_cmd;
    if (retry) {
        FZ_CHECK(ack.result == (uint8_t)b->last_result && drej == 0u,
                 "a retry answered %u (first %u), rejected %u", (unsigned)ack.result,
                 (unsigned)b->last_result, (unsigned)drej);
        FZ_CHECK(fz_unchanged(FZ_N_COUNTERS | FZ_N_E2E), "a retry executed again");
        return;
    }
    if (ack.result != (uint8_t)RC_RES_OK) {
        FZ_CHECK(drej == 1u, "command %u refused (result %u) but not counted",
                 (unsigned)m.command, (unsigned)ack.result);
        FZ_CHECK(fz_unchanged(FZ_N_COUNTERS | FZ_N_E2E | FZ_N_LAST),
                 "a refused command %u (result %u) changed the node", (unsigned)m.command,
                 (unsigned)ack.result);
        return;
    }
    FZ_CHECK(drej == 0u, "an accepted command counted as rejected");
    fz_check_command(&m);
}

static void fz_after_param(const uint8_t *data, uint8_t len, uint32_t drej)
{
    if (len != RINGCLIMB_PARAM_REQUEST_LENGTH) {
        return;
    }
    struct ringclimb_param_request_t req;
    FZ_CHECK(ringclimb_param_request_unpack(&req, data, len) == 0, "unpack");
    unsigned replies = 0;
    const fz_frame_t *rf = fz_find_sent(RC_NODE_ID(RINGCLIMB_PARAM_REPLY_N1_FRAME_ID, g.id),
                                        &replies);
    if (req.target != g.id) {
        FZ_CHECK(replies == 0u && drej == 0u && fz_unchanged(FZ_N_COUNTERS),
                 "a parameter request for node %u handled by node %u", (unsigned)req.target,
                 (unsigned)g.id);
        return;
    }
    FZ_CHECK(replies == 1u, "%u replies to one parameter request", replies);
    struct ringclimb_param_reply_n1_t rep;
    FZ_CHECK(ringclimb_param_reply_n1_unpack(&rep, rf->data, rf->len) == 0, "reply unpack");
    FZ_CHECK(rep.seq == req.seq && rep.op == req.op, "reply seq/op");
    rc_param_status_t st = (rc_param_status_t)rep.status;
    if (st != RC_PST_OK) {
        FZ_CHECK(fz_unchanged(FZ_N_COUNTERS), "a failed parameter request changed the node");
    }
    bool counted = st == RC_PST_UNKNOWN_ID || st == RC_PST_OUT_OF_RANGE || st == RC_PST_BAD_OP ||
                   st == RC_PST_REFUSED_MOVING || st == RC_PST_REFUSED_UNCLAMPED;
    FZ_CHECK(drej == (counted ? 1u : 0u), "status %u, rejected %u", (unsigned)st, (unsigned)drej);
    if (req.op == 1u && st == RC_PST_OK) {
        int index = rc_param_find_id(req.param_id);
        FZ_CHECK(index >= 0 && !fz_moving(g.before.state), "set accepted while moving");
        FZ_CHECK(g.node.params.v[index] == req.value && rep.value == req.value,
                 "set %d, holds %d, replied %d", (int)req.value, (int)g.node.params.v[index],
                 (int)rep.value);
        FZ_CHECK(!g.store_fail, "a set took effect although storing it failed");
    }
}

static void fz_after_tick(const uint8_t *data, uint8_t len, uint32_t drej)
{
    unsigned done = 0;
    const fz_frame_t *df =
        fz_find_sent(RC_NODE_ID(RINGCLIMB_SIM_STEP_DONE_N1_FRAME_ID, g.id), &done);
    if (!g.sim || len != RINGCLIMB_SIM_TICK_LENGTH) {
        FZ_CHECK(done == 0u, "a step done without a valid tick in sim mode");
        (void)drej;
        return;
    }
    FZ_CHECK(done == 1u && df == &g.sent[g.nsent - 1u], "%u step-done frames, last %d", done,
             df == &g.sent[g.nsent - 1u]);
    struct ringclimb_sim_tick_t t;
    struct ringclimb_sim_step_done_n1_t d;
    FZ_CHECK(ringclimb_sim_tick_unpack(&t, data, len) == 0 &&
                 ringclimb_sim_step_done_n1_unpack(&d, df->data, df->len) == 0,
             "unpack");
    FZ_CHECK(d.tick == t.tick && d.state == (uint8_t)g.node.state, "step done tick %u for %u",
             (unsigned)d.tick, (unsigned)t.tick);
}

/* Hand one frame to the node and check everything about its reaction. */
static void fz_deliver(uint32_t id, const uint8_t *bytes, uint8_t len)
{
    uint8_t *data = malloc(len > 0u ? len : 1u);
    FZ_CHECK(data != NULL, "malloc");
    memcpy(data, bytes, len);
    fz_model_peer(id, data, len);
    memcpy(&g.before, &g.node, sizeof g.before);
    g.nsent = 0;
    rc_sim_io_rx(&g.simio, id, data, len);
    const rc_node_t *b = &g.before;
    const rc_node_t *a = &g.node;
    FZ_CHECK(a->bus.rx_rejected >= b->bus.rx_rejected &&
                 a->bus.rx_rejected - b->bus.rx_rejected <= 1u,
             "rx_rejected %u -> %u", (unsigned)b->bus.rx_rejected, (unsigned)a->bus.rx_rejected);
    uint32_t drej = a->bus.rx_rejected - b->bus.rx_rejected;
    FZ_CHECK(a->bus.rx_frames == b->bus.rx_frames + (len <= 8u ? 1u : 0u), "rx_frames");
    if (len > 8u) {
        FZ_CHECK(drej == 1u && a->bus.last_reject == RC_REJ_LENGTH && g.nsent == 0u,
                 "DLC %u not refused", (unsigned)len);
    }
    if (drej != 0u) {
        rc_reject_t why = a->bus.last_reject;
        FZ_CHECK(why != RC_REJ_NONE && a->bus.last_reject_id == id, "reject record");
        FZ_CHECK(fz_unchanged(FZ_N_COUNTERS | FZ_N_E2E | FZ_N_LAST),
                 "frame 0x%03X rejected (%s) but the node changed", (unsigned)id,
                 rc_node_reject_name(why));
        if (why == RC_REJ_LENGTH || why == RC_REJ_CRC || why == RC_REJ_COUNTER) {
            FZ_CHECK(g.nsent == 0u, "frame 0x%03X failed %s and was answered", (unsigned)id,
                     rc_node_reject_name(why));
        }
        if (why == RC_REJ_LENGTH || why == RC_REJ_CRC) {
            /* not even the E2E state moves; only a host-command session that had ended
             * restarts (the next command would restart it anyway) */
            bool recent = b->have_last_command &&
                          b->now_ms - b->last_command_ms < RC_COMMAND_SILENCE_MS;
            FZ_CHECK(memcmp(&a->ring.rx_peer_clamp, &b->ring.rx_peer_clamp,
                            sizeof a->ring.rx_peer_clamp) == 0 &&
                         memcmp(&a->ring.rx_request, &b->ring.rx_request,
                                sizeof a->ring.rx_request) == 0 &&
                         (memcmp(&a->rx_command, &b->rx_command, sizeof a->rx_command) == 0 ||
                          (!recent && !a->rx_command.synced)),
                     "frame 0x%03X failed %s and moved the E2E state", (unsigned)id,
                     rc_node_reject_name(why));
        }
    }
    if (len <= 8u && !fz_rx_id(id)) {
        FZ_CHECK(drej == 0u && g.nsent == 0u && fz_unchanged(FZ_N_COUNTERS),
                 "node %u (%s clock) acted on frame 0x%03X, not one it takes", (unsigned)g.id,
                 g.sim ? "sim" : "wall", (unsigned)id);
    }
    if (len <= 8u && id == RINGCLIMB_HOST_COMMAND_FRAME_ID) {
        fz_after_command(data, len, drej);
    }
    if (len <= 8u && id == RINGCLIMB_PARAM_REQUEST_FRAME_ID) {
        fz_after_param(data, len, drej);
    }
    if (len <= 8u && id == RINGCLIMB_SIM_TICK_FRAME_ID) {
        fz_after_tick(data, len, drej);
    }
    fz_check_ranges();
    free(data);
}

/* Apply the E2E protection of message k with a counter chosen by mode. */
static void fz_protect(unsigned k, uint8_t *buf, uint8_t mode)
{
    uint8_t step;
    switch (mode & 7u) {
    case 4: step = 2u; break;
    case 5: step = 0u; break;
    case 6: step = (uint8_t)(3u + (mode >> 3) % 13u); break;
    case 7: step = (uint8_t)(mode >> 3); break;
    default: step = 1u; break;
    }
    g.tx_counter[k] = (uint8_t)((g.tx_counter[k] + step) & 15u);
    (void)rc_e2e_protect(fz_e2e[k].data_id, buf, fz_e2e[k].length, g.tx_counter[k]);
}

static void fz_send_e2e(unsigned k, uint8_t *buf, uint8_t mode)
{
    fz_protect(k, buf, mode);
    fz_deliver(fz_e2e[k].frame_id, buf, fz_e2e[k].length);
}

static void fz_send_packed(uint32_t id, const uint8_t *buf, int len)
{
    FZ_CHECK(len >= 0, "pack");
    fz_deliver(id, buf, (uint8_t)len);
}

static void op_raw(fz_in_t *in, uint8_t sel)
{
    uint32_t id = sel < 24u ? fz_ids[(sel + fz_u8(in)) % FZ_N_IDS] : (uint32_t)(fz_u16(in) & 0x7FFu);
    uint8_t len = (uint8_t)(fz_u8(in) & 15u);
    uint8_t buf[16] = {0};
    (void)fz_bytes(in, buf, len < 8u ? len : 8u);
    fz_deliver(id, buf, len);
}

static void op_e2e(fz_in_t *in, uint8_t sel)
{
    unsigned k = sel % FZ_E2E_COUNT;
    uint8_t buf[8] = {0};
    uint8_t mode = fz_u8(in);
    (void)fz_bytes(in, buf + 1, (size_t)fz_e2e[k].length - 1u);
    fz_send_e2e(k, buf, mode);
}

static void op_command(fz_in_t *in, uint8_t sel)
{
    static const uint8_t targets[] = {1u, 2u, 15u, 0u, 3u, 1u, 2u, 15u};
    struct ringclimb_host_command_t m = {0};
    m.target = targets[sel & 7u];
    m.command = (uint8_t)(fz_u8(in) % 10u);
    m.seq = fz_u8(in);
    uint8_t a = fz_u8(in);
    m.arg = (sel & 8u) != 0u ? (int32_t)fz_u32(in) : (int32_t)a * 100 - 1000;
    uint8_t buf[8];
    int len = ringclimb_host_command_pack(buf, &m, sizeof buf);
    FZ_CHECK(len == (int)RINGCLIMB_HOST_COMMAND_LENGTH, "pack");
    fz_send_e2e((unsigned)fz_e2e_index(RINGCLIMB_HOST_COMMAND_FRAME_ID), buf,
                (uint8_t)((sel & 16u) != 0u ? fz_u8(in) : 0u));
}

static void op_param(fz_in_t *in, uint8_t sel)
{
    struct ringclimb_param_request_t m = {0};
    m.target = (uint8_t)((sel & 3u) == 3u ? fz_u8(in) & 15u : (sel & 1u) + 1u);
    m.op = (uint8_t)(((sel >> 2) & 3u) == 3u ? fz_u8(in) & 15u : (sel >> 2) & 3u);
    m.seq = fz_u8(in);
    uint8_t p = fz_u8(in);
    int pi = (int)(p % (RC_PARAM_COUNT + 2u));
    const rc_param_def_t *d = rc_param_def(pi);
    m.param_id = m.op == 2u ? p : d != NULL ? rc_param_id(pi) : (uint16_t)(p * 37u);
    int32_t v = (int32_t)fz_u32(in);
    if (d != NULL && (sel & 16u) == 0u) { /* mostly a value inside the declared range */
        int64_t span = (int64_t)d->max - d->min + 1;
        v = (int32_t)(d->min + (int64_t)((uint32_t)v % (uint64_t)span));
    }
    m.value = v;
    uint8_t buf[8];
    fz_send_packed(RINGCLIMB_PARAM_REQUEST_FRAME_ID, buf,
                   ringclimb_param_request_pack(buf, &m, sizeof buf));
}

static void op_wall(fz_in_t *in, uint8_t sel)
{
    uint32_t dt = (sel & 1u) != 0u ? (uint32_t)fz_u16(in) * 16u : 1u + (uint32_t)fz_u8(in) * 4u;
    unsigned reps = 1u + (sel >> 1) % 8u;
    for (unsigned r = 0; r < reps; ++r) {
        g.wall_ms += dt;
        g.nsent = 0;
        rc_node_step(&g.node, g.wall_ms);
        fz_step_checks();
    }
}

static void op_tick(fz_in_t *in, uint8_t sel)
{
    struct ringclimb_sim_tick_t t = {0};
    if ((sel & 1u) != 0u) {
        g.sim_us = fz_u32(in); /* time anywhere, backwards too */
    } else {
        g.sim_us += 1000u * (1u + fz_u8(in) % 100u);
    }
    t.tick = ++g.tick;
    t.time_us = g.sim_us;
    uint8_t buf[8];
    fz_send_packed(RINGCLIMB_SIM_TICK_FRAME_ID, buf, ringclimb_sim_tick_pack(buf, &t, sizeof buf));
}

static void fz_step_checks(void)
{
    /* a wall-clock step: no frame taken, so only what it sends is checked (in fz_can_send) */
    for (unsigned i = 0; i < g.nsent; ++i) {
        FZ_CHECK(g.sent[i].id != RC_NODE_ID(RINGCLIMB_SIM_STEP_DONE_N1_FRAME_ID, g.id),
                 "a step done without a tick");
    }
    fz_check_ranges();
}

/* One step of an ideal plant: the legs where they were commanded, the own clamp as driven,
 * the other ring's clamp as requested, centred readings with a little noise, then the tick.
 * Sequences of these let the gait run whole phases. */
static void op_ideal_plant(fz_in_t *in, uint8_t sel)
{
    uint8_t buf[8];
    uint8_t jitter = fz_u8(in);
    uint8_t peer = g.id == 1u ? 2u : 1u;
    if (g.id == 1u) {
        struct ringclimb_sim_leg_pos123_n1_t a = {0};
        struct ringclimb_sim_leg_pos456_n1_t b = {0};
        uint16_t p[RC_LEGS];
        for (int i = 0; i < RC_LEGS; ++i) {
            p[i] = g.leg_set_10um[i] != 0u ? g.leg_set_10um[i] : 48000u;
            if ((sel & 2u) != 0u) {
                p[i] = (uint16_t)(p[i] + ((jitter >> i) & 1u)); /* 10 um off, here and there */
            }
        }
        a.leg1_pos_10um = p[0];
        a.leg2_pos_10um = p[1];
        a.leg3_pos_10um = p[2];
        b.leg4_pos_10um = p[3];
        b.leg5_pos_10um = p[4];
        b.leg6_pos_10um = p[5];
        fz_send_packed(RINGCLIMB_SIM_LEG_POS123_N1_FRAME_ID, buf,
                       ringclimb_sim_leg_pos123_n1_pack(buf, &a, sizeof buf));
        fz_send_packed(RINGCLIMB_SIM_LEG_POS456_N1_FRAME_ID, buf,
                       ringclimb_sim_leg_pos456_n1_pack(buf, &b, sizeof buf));
    }
    struct ringclimb_sim_clamp_in_n1_t c = {0};
    c.pad_contact = g.release_own ? 0u : 7u;
    c.closed_sw = g.release_own ? 0u : 1u;
    c.open_sw = g.release_own ? 1u : 0u;
    fz_send_packed(RC_NODE_ID(RINGCLIMB_SIM_CLAMP_IN_N1_FRAME_ID, g.id), buf,
                   ringclimb_sim_clamp_in_n1_pack(buf, &c, sizeof buf));
    struct ringclimb_sim_ultrasonic_n1_t u = {0};
    int32_t off = (int32_t)(int8_t)jitter * 20;
    u.us1_um = (uint32_t)(90000 + off);
    u.us2_um = (uint32_t)(90000 - off);
    u.us3_um = 90000u;
    u.echo1 = u.echo2 = u.echo3 = 1u;
    fz_send_packed(RC_NODE_ID(RINGCLIMB_SIM_ULTRASONIC_N1_FRAME_ID, g.id), buf,
                   ringclimb_sim_ultrasonic_n1_pack(buf, &u, sizeof buf));
    struct ringclimb_clamp_state_n1_t m = {0};
    bool peer_open = g.id == 1u && g.request_peer == 2u;
    m.state = peer_open ? (uint8_t)RC_CLAMP_OPEN : (uint8_t)RC_CLAMP_CLOSED_CONFIRMED;
    m.pad_contact = peer_open ? 0u : 7u;
    m.closed_sw = peer_open ? 0u : 1u;
    m.open_sw = peer_open ? 1u : 0u;
    (void)ringclimb_clamp_state_n1_pack(buf, &m, sizeof buf);
    fz_send_e2e((unsigned)fz_e2e_index(RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, peer)), buf,
                0u);
    if (g.id == 1u) { /* ring B's centring set */
        struct ringclimb_centring_n1_t cs = {0};
        cs.interval = ++g.plant_interval;
        cs.radius_q8 = 150000 * 256;
        cs.dx_q8 = off * 256;
        cs.dy_q8 = -off * 128;
        cs.us1_um = cs.us2_um = cs.us3_um = 90000;
        for (uint8_t k = 0; k < 6u; ++k) {
            cs.index = k;
            fz_send_packed(RINGCLIMB_CENTRING_N2_FRAME_ID, buf,
                           ringclimb_centring_n1_pack(buf, &cs, sizeof buf));
        }
    } else {
        struct ringclimb_clamp_request_n1_t r = {0};
        r.request = (uint8_t)(1u + ((sel >> 2) & 1u));
        (void)ringclimb_clamp_request_n1_pack(buf, &r, sizeof buf);
        fz_send_e2e((unsigned)fz_e2e_index(RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID), buf, 0u);
    }
    struct ringclimb_sim_tick_t t = {0};
    g.sim_us += 20000u;
    t.tick = ++g.tick;
    t.time_us = g.sim_us;
    fz_send_packed(RINGCLIMB_SIM_TICK_FRAME_ID, buf, ringclimb_sim_tick_pack(buf, &t, sizeof buf));
    if (!g.sim) {
        g.wall_ms += 20u;
        g.nsent = 0;
        rc_node_step(&g.node, g.wall_ms);
        fz_step_checks();
    }
}

static void op_plant(fz_in_t *in, uint8_t sel)
{
    uint8_t buf[8];
    if ((sel & 16u) != 0u) {
        op_ideal_plant(in, sel);
        return;
    }
    if ((sel & 1u) != 0u && g.id == 1u) { /* measured legs, 380..580 mm and a little beyond */
        struct ringclimb_sim_leg_pos123_n1_t a = {0};
        struct ringclimb_sim_leg_pos456_n1_t b = {0};
        a.leg1_pos_10um = (uint16_t)(37500u + fz_u8(in) * 85u);
        a.leg2_pos_10um = (uint16_t)(37500u + fz_u8(in) * 85u);
        a.leg3_pos_10um = (uint16_t)(37500u + fz_u8(in) * 85u);
        b.leg4_pos_10um = (uint16_t)(37500u + fz_u8(in) * 85u);
        b.leg5_pos_10um = (uint16_t)(37500u + fz_u8(in) * 85u);
        b.leg6_pos_10um = (uint16_t)(37500u + fz_u8(in) * 85u);
        fz_send_packed(RINGCLIMB_SIM_LEG_POS123_N1_FRAME_ID, buf,
                       ringclimb_sim_leg_pos123_n1_pack(buf, &a, sizeof buf));
        fz_send_packed(RINGCLIMB_SIM_LEG_POS456_N1_FRAME_ID, buf,
                       ringclimb_sim_leg_pos456_n1_pack(buf, &b, sizeof buf));
    }
    if ((sel & 2u) != 0u) { /* clamp switches and pads */
        struct ringclimb_sim_clamp_in_n1_t c = {0};
        uint8_t s = fz_u8(in);
        c.pad_contact = (uint8_t)(s & 7u);
        c.closed_sw = (uint8_t)((s >> 3) & 1u);
        c.open_sw = (uint8_t)((s >> 4) & 1u);
        fz_send_packed(RC_NODE_ID(RINGCLIMB_SIM_CLAMP_IN_N1_FRAME_ID, g.id), buf,
                       ringclimb_sim_clamp_in_n1_pack(buf, &c, sizeof buf));
    }
    if ((sel & 4u) != 0u) { /* three readings, 20..400 mm mostly */
        struct ringclimb_sim_ultrasonic_n1_t u = {0};
        u.us1_um = (uint32_t)(15000u + fz_u16(in) * 6u) & 0xFFFFFu;
        u.us2_um = (uint32_t)(15000u + fz_u16(in) * 6u) & 0xFFFFFu;
        u.us3_um = (uint32_t)(15000u + fz_u16(in) * 6u) & 0xFFFFFu;
        uint8_t e = (sel & 8u) != 0u ? fz_u8(in) : 7u;
        u.echo1 = e & 1u;
        u.echo2 = (e >> 1) & 1u;
        u.echo3 = (e >> 2) & 1u;
        fz_send_packed(RC_NODE_ID(RINGCLIMB_SIM_ULTRASONIC_N1_FRAME_ID, g.id), buf,
                       ringclimb_sim_ultrasonic_n1_pack(buf, &u, sizeof buf));
    }
}

static void op_peer(fz_in_t *in, uint8_t sel)
{
    uint8_t peer = g.id == 1u ? 2u : 1u;
    uint8_t buf[8];
    if ((sel & 1u) == 0u) { /* the other node's ClampState */
        struct ringclimb_clamp_state_n1_t m = {0};
        uint8_t s = fz_u8(in);
        m.state = (sel & 2u) != 0u ? (uint8_t)(s & 15u) : (uint8_t)(s % 6u);
        m.pad_contact = m.state == 3u ? 7u : (uint8_t)((s >> 4) & 7u);
        m.closed_sw = m.state == 3u ? 1u : 0u;
        m.open_sw = m.state == 1u ? 1u : 0u;
        m.req_seq = fz_u8(in);
        int len = ringclimb_clamp_state_n1_pack(buf, &m, sizeof buf);
        FZ_CHECK(len == (int)RINGCLIMB_CLAMP_STATE_N1_LENGTH, "pack");
        fz_send_e2e((unsigned)fz_e2e_index(RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, peer)),
                    buf, (sel & 4u) != 0u ? fz_u8(in) : 0u);
    } else if (g.id == 1u) { /* node 2's centring set: six frames, one value each */
        struct ringclimb_centring_n1_t c = {0};
        c.interval = fz_u8(in);
        c.fit_status = (uint8_t)(fz_u8(in) % 5u);
        int32_t dx = (int32_t)(int16_t)fz_u16(in) * 256;
        int32_t dy = (int32_t)(int16_t)fz_u16(in) * 256;
        for (uint8_t k = 0; k < 6u; ++k) {
            c.index = (sel & 2u) != 0u ? (uint8_t)(fz_u8(in) & 7u) : k;
            c.dx_q8 = dx;
            c.dy_q8 = dy;
            c.radius_q8 = 150000 * 256;
            c.us1_um = c.us2_um = c.us3_um = 90000;
            fz_send_packed(RINGCLIMB_CENTRING_N2_FRAME_ID, buf,
                           ringclimb_centring_n1_pack(buf, &c, sizeof buf));
        }
    } else { /* node 1's clamp request to node 2 */
        struct ringclimb_clamp_request_n1_t r = {0};
        r.request = (uint8_t)((sel & 2u) != 0u ? fz_u8(in) & 15u : fz_u8(in) % 3u);
        r.seq = fz_u8(in);
        int len = ringclimb_clamp_request_n1_pack(buf, &r, sizeof buf);
        FZ_CHECK(len == (int)RINGCLIMB_CLAMP_REQUEST_N1_LENGTH, "pack");
        fz_send_e2e((unsigned)fz_e2e_index(RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID), buf,
                    (sel & 4u) != 0u ? fz_u8(in) : 0u);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in_t in = {data, size};
    uint8_t cfg = fz_u8(&in);
    g.id = (cfg & 1u) != 0u ? 2u : 1u;
    g.sim = (cfg & 2u) != 0u;
    g.store_fail = (cfg & 4u) != 0u;
    g.wall_ms = 0;
    g.sim_us = 0;
    g.tick = 0;
    memset(g.tx_counter, 0, sizeof g.tx_counter);
    memset(g.out_seen, 0, sizeof g.out_seen);
    g.peer_synced = false;
    g.peer_seen = false;
    memset(g.leg_set_10um, 0, sizeof g.leg_set_10um);
    g.release_own = false;
    g.request_peer = 0;
    g.plant_interval = 0;
    g.hal.ctx = NULL;
    g.hal.can_send = fz_can_send;
    g.hal.params_store = fz_store;
    g.io.ctx = &g.simio;
    g.io.out = rc_sim_io_out;
    g.nsent = 0;
    FZ_CHECK(rc_node_init(&g.node, g.id, g.sim, &g.hal, &g.io) == RC_OK, "init");
    rc_sim_io_init(&g.simio, &g.node);
    fz_check_ranges();
    static int trace = -1; /* FZ_TRACE=1: the node's state after every operation, on stderr */
    if (trace < 0) {
        trace = getenv("FZ_TRACE") != NULL;
    }
    unsigned ops = 0;
    while (fz_more(&in) && ops++ < 2048u) {
        uint8_t op = fz_u8(&in);
        uint8_t sel = (uint8_t)(op >> 3);
        switch (op & 7u) {
        case 0: op_raw(&in, sel); break;
        case 1: op_e2e(&in, sel); break;
        case 2: op_command(&in, sel); break;
        case 3: op_param(&in, sel); break;
        case 4: op_wall(&in, sel); break;
        case 5: op_tick(&in, sel); break;
        case 6: op_plant(&in, sel); break;
        default: op_peer(&in, sel); break;
        }
        if (trace) {
            fprintf(stderr, "op %3u kind %u: state %s gait %s fault %s intervals %u clamp %s "
                    "rejected %u last %s\n", ops, op & 7u, rc_node_state_name(g.node.state),
                    rc_gait_state_name(g.node.ring.gait.state),
                    rc_gait_fault_name(g.node.ring.gait.fault),
                    (unsigned)g.node.ring.gait.intervals, rc_node_clamp_name(g.node.ring.clamp),
                    (unsigned)g.node.bus.rx_rejected, rc_node_reject_name(g.node.bus.last_reject));
        }
    }
    return 0;
}
