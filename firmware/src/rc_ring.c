/* ringclimb firmware core — the control loop (see rc_ring.h). */
#include "rc_ring.h"

#include "rc_centring.h"
#include "rc_fixed.h"
#include "rc_pose.h"
#include "ringclimb.h"
#include "ringclimb_e2e_ids.h"

#define RC_RING_NEUTRAL_TOL_UM 2000 /* legs within this of each other: the neutral pose */
#define RC_RING_STUCK_FRAMES 12u     /* reading sets with a sensor unchanged, others changing */

#define RC_CLAMP_STATE_PERIOD_MS 50u
#define RC_PROGRESS_PERIOD_MS 500u
#define RC_CENTRING_TX_TICKS 3u /* node 2 reports a centring set every 3 periods (60 ms) */

static rc_reject_t rc_e2e_reason(int rc)
{
    return rc == RC_E2E_ERR_LEN ? RC_REJ_LENGTH : rc == RC_E2E_ERR_CRC ? RC_REJ_CRC
                                                                       : RC_REJ_COUNTER;
}

void rc_ring_init(rc_ring_ctl_t *ring, uint8_t id, const rc_robot_t *robot,
                  const rc_params_t *params, rc_bus_t *bus, const rc_io_port_t *io)
{
    /* readings, counters, times and flags start at zero, the alive counters of the frames it
     * sends too (rc_e2e_tx_init) */
    *ring = (rc_ring_ctl_t){0};
    ring->id = id;
    ring->robot = robot;
    ring->params = params;
    ring->bus = bus;
    ring->io = io;
    ring->clamp = RC_CLAMP_UNKNOWN;
    ring->fit_code = RC_ERR_RANGE;
    ring->peer_clamp = RC_CLAMP_UNKNOWN;
    ring->b_fit_code = RC_ERR_RANGE;
    ring->clamp_reported = RC_CLAMP_UNKNOWN;
    (void)rc_e2e_rx_init(&ring->rx_peer_clamp, 2u);
    (void)rc_e2e_rx_init(&ring->rx_request, 2u);
    rc_pose_t start;
    int32_t p0[3] = {0, 0, 0};
    rc_pose_from_euler(p0, 0, 0, 0, &start);
    rc_gait_init(&ring->gait, &start);
}

/* ---------------------------------------------------------------- inputs */

static void rc_ring_fit(rc_ring_ctl_t *ring)
{
    ring->fit_beam = false;
    if (ring->us_echo != 7u) {
        ring->fit_code = RC_ERR_RANGE; /* a sensor without echo: no circle */
    } else if (ring->params->v[RC_P_CENTRING_BEAM] != 0) {
        /* beam-aware where its model applies (the structure's centre inside every cone), else
         * the paper's plain fit */
        ring->fit_code = rc_fit_beam3(ring->robot, ring->us_um,
                                      ring->params->v[RC_P_BEAM_HALF_ANGLE_MDEG], &ring->fit);
        ring->fit_beam = ring->fit_code == RC_OK;
        if (ring->fit_code == RC_ERR_BEAM) {
            ring->fit_code = rc_fit_circle3(ring->robot, ring->us_um, &ring->fit);
        }
    } else {
        ring->fit_code = rc_fit_circle3(ring->robot, ring->us_um, &ring->fit);
    }
    ring->fit_seq++;
}

int rc_ring_ranges_in(rc_ring_ctl_t *ring, const rc_io_ranges_t *in)
{
    /* A stuck sensor: its reading stays the same, to the µm, while the others' keep changing
     * (they fire in turn; noise or motion changes every reading).  After RC_RING_STUCK_FRAMES
     * such sets it counts as silent until its reading changes again. */
    unsigned changed = 0;
    for (unsigned k = 0; k < RC_SENSORS; ++k) {
        changed |= (in->range_um[k] != ring->us_um[k] ? 1u : 0u) << k;
    }
    ring->us_stuck = 0;
    for (unsigned k = 0; k < RC_SENSORS; ++k) {
        if ((changed >> k) & 1u) {
            ring->us_same[k] = 0;
        } else if (changed != 0u && ring->us_same[k] < UINT8_MAX) {
            ring->us_same[k]++;
        }
        if (ring->us_same[k] >= RC_RING_STUCK_FRAMES) {
            ring->us_stuck |= (uint8_t)(1u << k);
        }
        ring->us_um[k] = in->range_um[k];
        ring->us_ms[k] = in->t_ms[k];
    }
    ring->us_echo = (uint8_t)(in->echo & ~ring->us_stuck);
    ring->us_valid = true;
    rc_ring_fit(ring);
    return RC_OK;
}

int rc_ring_legs_in(rc_ring_ctl_t *ring, uint8_t first, uint8_t count, const int32_t *len_um,
                    uint32_t t_ms)
{
    if (count > RC_LEGS || first > RC_LEGS - count) {
        return RC_ERR_ARG;
    }
    for (unsigned i = 0; i < count; ++i) {
        ring->leg_um[first + i] = len_um[i];
    }
    ring->legs_seen |= (uint8_t)(((1u << count) - 1u) << first);
    ring->legs_ms = t_ms;
    return RC_OK;
}

int rc_ring_clamp_in(rc_ring_ctl_t *ring, const rc_io_clamp_in_t *in)
{
    if (in->closed_sw && in->open_sw) {
        return RC_ERR_RANGE; /* both end switches: impossible */
    }
    ring->pad_contact = in->pad_contact;
    if (in->closed_sw) {
        /* closed: confirmed only when every pad touches the structure */
        ring->clamp = in->pad_contact == 7u ? RC_CLAMP_CLOSED_CONFIRMED : RC_CLAMP_FAULT;
    } else if (in->open_sw) {
        ring->clamp = RC_CLAMP_OPEN;
    } else {
        ring->clamp = ring->release ? RC_CLAMP_OPENING : RC_CLAMP_CLOSING;
    }
    return RC_OK;
}

static void rc_ring_rx_clamp_state(rc_ring_ctl_t *ring, uint32_t id, const uint8_t *data,
                                   uint8_t len, uint8_t data_id)
{
    int rc = rc_e2e_rx_check(&ring->rx_peer_clamp, data_id, data, len,
                             (uint8_t)RINGCLIMB_CLAMP_STATE_N1_LENGTH);
    if (rc != RC_E2E_OK) {
        rc_bus_reject(ring->bus, id, rc_e2e_reason(rc));
        return;
    }
    struct ringclimb_clamp_state_n1_t m;
    (void)ringclimb_clamp_state_n1_unpack(&m, data, len);
    if (!ringclimb_clamp_state_n1_state_is_in_range(m.state)) {
        rc_bus_reject(ring->bus, id, RC_REJ_RANGE);
        return;
    }
    if (!ring->rx_peer_clamp.fresh) {
        return; /* an initial frame: a reference, not yet evidence */
    }
    ring->peer_clamp = (rc_clamp_t)m.state;
    ring->peer_clamp_ms = ring->now_ms;
    ring->peer_clamp_seen = true;
}

static void rc_ring_rx_request(rc_ring_ctl_t *ring, uint32_t id, const uint8_t *data,
                               uint8_t len)
{
    int rc = rc_e2e_rx_check(&ring->rx_request, RINGCLIMB_CLAMP_REQUEST_N1_E2E_DATA_ID, data, len,
                             (uint8_t)RINGCLIMB_CLAMP_REQUEST_N1_LENGTH);
    if (rc != RC_E2E_OK) {
        rc_bus_reject(ring->bus, id, rc_e2e_reason(rc));
        return;
    }
    struct ringclimb_clamp_request_n1_t m;
    (void)ringclimb_clamp_request_n1_unpack(&m, data, len);
    if (!ringclimb_clamp_request_n1_request_is_in_range(m.request)) {
        rc_bus_reject(ring->bus, id, RC_REJ_RANGE);
        return;
    }
    if (!ring->rx_request.fresh) {
        return;
    }
    ring->request = m.request;
    ring->request_ms = ring->now_ms;
    ring->request_seen = true;
}

static void rc_ring_rx_centring_b(rc_ring_ctl_t *ring, uint32_t id, const uint8_t *data,
                                  uint8_t len)
{
    struct ringclimb_centring_n1_t m;
    if (len != RINGCLIMB_CENTRING_N1_LENGTH) {
        rc_bus_reject(ring->bus, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_centring_n1_unpack(&m, data, len);
    if (m.index > 5u) {
        rc_bus_reject(ring->bus, id, RC_REJ_RANGE);
        return;
    }
    if (ring->b_set_mask != 0u && m.interval != ring->b_set_interval) {
        ring->b_set_mask = 0; /* a new set began: drop the incomplete one */
    }
    ring->b_set_interval = m.interval;
    ring->b_set_status = m.fit_status;
    switch (m.index) {
    case 0: ring->b_set_q8[0] = m.dx_q8; break;
    case 1: ring->b_set_q8[1] = m.dy_q8; break;
    case 2: ring->b_set_q8[2] = m.radius_q8; break;
    case 3: ring->b_set_us[0] = m.us1_um; break;
    case 4: ring->b_set_us[1] = m.us2_um; break;
    default: ring->b_set_us[2] = m.us3_um; break;
    }
    ring->b_set_mask = (uint8_t)(ring->b_set_mask | (1u << m.index));
    if (ring->b_set_mask == 0x3Fu) {
        ring->b_set_mask = 0;
        ring->b_fit_code = ring->b_set_status == 0u ? RC_OK : RC_ERR_DEGENERATE;
        ring->b_dx_um = (int32_t)rc_shr_round(ring->b_set_q8[0], 8u);
        ring->b_dy_um = (int32_t)rc_shr_round(ring->b_set_q8[1], 8u);
        ring->b_seq++;
    }
}

bool rc_ring_rx(rc_ring_ctl_t *ring, uint32_t can_id, const uint8_t *data, uint8_t len)
{
    uint8_t n = ring->id;
    uint8_t peer = n == 1u ? 2u : 1u;
    if (can_id == RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, peer)) {
        rc_ring_rx_clamp_state(ring, can_id, data, len,
                               (uint8_t)RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_E2E_DATA_ID, peer));
    } else if (n == 2u && can_id == RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID) {
        rc_ring_rx_request(ring, can_id, data, len);
    } else if (n == 1u && can_id == RINGCLIMB_CENTRING_N2_FRAME_ID) {
        rc_ring_rx_centring_b(ring, can_id, data, len);
    } else {
        return false;
    }
    return true;
}

/* ---------------------------------------------------------------- outputs */

/* The drives, handed to the port (rc_io.h): legs (node 1: leg_set_um, else NULL) and clamp. */
static void rc_ring_out(const rc_ring_ctl_t *ring, const int32_t *leg_set_um, bool legs_enable)
{
    const rc_io_port_t *io = ring->io;
    if (io == NULL || io->out == NULL) {
        return;
    }
    rc_io_out_t out;
    out.leg_set_um = leg_set_um;
    out.legs_enable = legs_enable;
    out.release = ring->release;
    io->out(io->ctx, &out);
}

static void rc_ring_send_clamp_state(rc_ring_ctl_t *ring)
{
    struct ringclimb_clamp_state_n1_t m = {0};
    uint8_t buf[8];
    m.state = (uint8_t)ring->clamp;
    m.pad_contact = ring->pad_contact;
    m.closed_sw = ring->clamp == RC_CLAMP_CLOSED_CONFIRMED ? 1u : 0u;
    m.open_sw = ring->clamp == RC_CLAMP_OPEN ? 1u : 0u;
    m.release = ring->release ? 1u : 0u;
    m.req_seq = ring->request_seq;
    uint32_t t = ring->now_ms - ring->clamp_since_ms;
    m.time_in_state_ms = (uint16_t)(t > 0xFFFFu ? 0xFFFFu : t);
    rc_bus_send_e2e(ring->bus, RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, ring->id),
                    (uint8_t)RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_E2E_DATA_ID, ring->id),
                    &ring->tx_clamp_state, buf, ringclimb_clamp_state_n1_pack(buf, &m, sizeof buf));
}

static void rc_ring_send_request(rc_ring_ctl_t *ring, bool open_b)
{
    uint8_t req = open_b ? 2u : 1u;
    if (req != ring->last_request) {
        ring->request_seq++;
        ring->last_request = req;
    }
    struct ringclimb_clamp_request_n1_t m = {0};
    uint8_t buf[8];
    m.request = req;
    m.seq = ring->request_seq;
    rc_bus_send_e2e(ring->bus, RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID,
                    RINGCLIMB_CLAMP_REQUEST_N1_E2E_DATA_ID, &ring->tx_request, buf,
                    ringclimb_clamp_request_n1_pack(buf, &m, sizeof buf));
}

/* Node's own centring set: the fit and the three readings it used (telemetry). */
static void rc_ring_send_centring(rc_ring_ctl_t *ring, uint8_t interval)
{
    uint8_t buf[8];
    for (uint8_t k = 0; k < 6u; ++k) {
        struct ringclimb_centring_n1_t m = {0};
        m.interval = interval;
        m.index = k;
        m.dx_q8 = ring->fit.dx_q8;
        m.dy_q8 = ring->fit.dy_q8;
        m.radius_q8 = ring->fit.r_q8;
        m.us1_um = ring->us_um[0];
        m.us2_um = ring->us_um[1];
        m.us3_um = ring->us_um[2];
        m.fit_status = ring->fit_code == RC_OK ? 0u
                       : ring->fit_code == RC_ERR_DEGENERATE ? 2u
                                                             : 3u;
        m.method = ring->fit_beam ? 1u : 0u;
        m.valid = ring->us_echo;
        m.used = ring->us_echo;
        rc_bus_send(ring->bus, RC_NODE_ID(RINGCLIMB_CENTRING_N1_FRAME_ID, ring->id), buf,
                    ringclimb_centring_n1_pack(buf, &m, sizeof buf));
    }
}

static uint8_t rc_verdict(int rc)
{
    switch (rc) {
    case RC_OK: return 0u;
    case RC_ERR_LEG_SHORT: return 1u;
    case RC_ERR_LEG_LONG: return 2u;
    case RC_ERR_JOINT_A:
    case RC_ERR_JOINT_B: return 3u;
    case RC_ERR_SINGULAR: return 4u;
    default: return 6u;
    }
}

static void rc_ring_send_interval(rc_ring_ctl_t *ring, const rc_gait_out_t *g)
{
    uint8_t buf[8];
    uint8_t interval = (uint8_t)(ring->gait.intervals & 0xFFu);
    const rc_pose_t *pose = &g->ik_pose;
    for (uint8_t k = 0; k < 13u; ++k) {
        struct ringclimb_ik_pose_n1_t m = {0};
        m.interval = interval;
        m.index = k;
        m.pos_x_um = pose->p_um[0];
        m.pos_y_um = pose->p_um[1];
        m.pos_z_um = pose->p_um[2];
        m.r11_q30 = pose->r.m[0];
        m.r12_q30 = pose->r.m[1];
        m.r13_q30 = pose->r.m[2];
        m.r21_q30 = pose->r.m[3];
        m.r22_q30 = pose->r.m[4];
        m.r23_q30 = pose->r.m[5];
        m.r31_q30 = pose->r.m[6];
        m.r32_q30 = pose->r.m[7];
        m.r33_q30 = pose->r.m[8];
        m.step_um = g->ik_step_um;
        m.verdict = rc_verdict(g->ik_verdict);
        m.frame = g->ik_frame_a_in_b ? 1u : 0u;
        rc_bus_send(ring->bus, RINGCLIMB_IK_POSE_N1_FRAME_ID, buf,
                    ringclimb_ik_pose_n1_pack(buf, &m, sizeof buf));
    }
    for (uint8_t k = 0; k < 6u; ++k) {
        struct ringclimb_ik_legs_n1_t m = {0};
        m.interval = interval;
        m.index = k;
        m.leg1_q8 = g->ik_len_q8[0];
        m.leg2_q8 = g->ik_len_q8[1];
        m.leg3_q8 = g->ik_len_q8[2];
        m.leg4_q8 = g->ik_len_q8[3];
        m.leg5_q8 = g->ik_len_q8[4];
        m.leg6_q8 = g->ik_len_q8[5];
        m.verdict = rc_verdict(g->ik_verdict);
        m.limit_mask = 0u;
        rc_bus_send(ring->bus, RINGCLIMB_IK_LEGS_N1_FRAME_ID, buf,
                    ringclimb_ik_legs_n1_pack(buf, &m, sizeof buf));
    }
    if (g->used_ring == RC_RING_A && g->ik_step_um != 0) {
        rc_ring_send_centring(ring, interval);
    }
}

static void rc_ring_send_fault(rc_ring_ctl_t *ring, uint8_t code, int32_t detail)
{
    struct ringclimb_fault_report_n1_t m = {0};
    uint8_t buf[8];
    m.node = ring->id;
    m.active = 1u;
    m.code = code;
    m.count = 1u;
    m.detail = detail;
    rc_bus_send(ring->bus, RC_NODE_ID(RINGCLIMB_FAULT_REPORT_N1_FRAME_ID, ring->id), buf,
                ringclimb_fault_report_n1_pack(buf, &m, sizeof buf));
}

/* ---------------------------------------------------------------- the control step */

static rc_clamp_t rc_peer_clamp(const rc_ring_ctl_t *ring)
{
    if (!ring->peer_clamp_seen ||
        ring->now_ms - ring->peer_clamp_ms > (uint32_t)ring->params->v[RC_P_PEER_TIMEOUT_MS]) {
        return RC_CLAMP_UNKNOWN;
    }
    return ring->peer_clamp;
}

/* The neutral pose for the measured legs: the robot is placed by hand with equal legs. */
static void rc_ring_start_pose(rc_ring_ctl_t *ring)
{
    int64_t mean = 0;
    int32_t lo = INT32_MAX;
    int32_t hi = INT32_MIN;
    for (int i = 0; i < RC_LEGS; ++i) {
        mean += ring->leg_um[i];
        lo = ring->leg_um[i] < lo ? ring->leg_um[i] : lo;
        hi = ring->leg_um[i] > hi ? ring->leg_um[i] : hi;
    }
    mean = (int32_t)mean / RC_LEGS; /* six lengths below 2^22 µm: the sum fits 32 bits */
    const rc_robot_t *r = ring->robot;
    int64_t dx = (int64_t)r->b_um[0][0] - r->a_um[0][0];
    int64_t dy = (int64_t)r->b_um[0][1] - r->a_um[0][1];
    int64_t h2 = mean * mean - dx * dx - dy * dy;
    rc_pose_t start;
    int32_t p[3] = {0, 0, h2 > 0 ? (int32_t)rc_isqrt64((uint64_t)h2) : 0};
    rc_pose_from_euler(p, 0, 0, 0, &start);
    rc_gait_init(&ring->gait, &start);
    /* unequal legs: the robot was not put down at the neutral pose (a restart mid-climb); with
     * no forward kinematics on board its pose is not known, so nothing may move */
    ring->gait.pose_unknown = hi - lo > RC_RING_NEUTRAL_TOL_UM;
}

static uint8_t rc_fault_code(rc_gait_fault_t f)
{
    switch (f) {
    case RC_GF_CLAMP_TIMEOUT: return RC_FC_CLAMP_TIMEOUT;
    case RC_GF_PEER_TIMEOUT: return RC_FC_PEER_TIMEOUT;
    case RC_GF_LEG_TRACKING: return RC_FC_LEG_TRACKING;
    case RC_GF_CENTRING: return RC_FC_SENSOR_NO_ECHO;
    case RC_GF_IK:
    case RC_GF_PATH_FULL:
    case RC_GF_HOMING: return RC_FC_IK_UNREACHABLE;
    case RC_GF_POSE_UNKNOWN: return RC_FC_POSE_UNKNOWN;
    default: return RC_FC_NONE;
    }
}

static uint32_t rc_fault_bit(rc_gait_fault_t f)
{
    switch (f) {
    case RC_GF_CLAMP_TIMEOUT: return RC_FAULT_CLAMP;
    case RC_GF_PEER_TIMEOUT: return RC_FAULT_PEER_TIMEOUT;
    case RC_GF_LEG_TRACKING: return RC_FAULT_LEG;
    case RC_GF_CENTRING: return RC_FAULT_SENSOR;
    default: return RC_FAULT_IK;
    }
}

static void rc_ring_master(rc_ring_ctl_t *ring, rc_cmd_t command, int32_t command_mm,
                           uint32_t *faults_raised)
{
    rc_gait_t *g = &ring->gait;
    bool legs_valid = ring->legs_seen == 0x3Fu;
    if (legs_valid && !g->legs_initialised && g->state == RC_GS_IDLE) {
        rc_ring_start_pose(ring);
    }
    rc_gait_in_t in;
    in.now_ms = ring->now_ms;
    in.clamp[RC_RING_A] = ring->clamp;
    in.clamp[RC_RING_B] = rc_peer_clamp(ring);
    in.legs_valid = legs_valid;
    for (int i = 0; i < RC_LEGS; ++i) {
        in.leg_um[i] = ring->leg_um[i];
    }
    in.centring_valid[RC_RING_A] = ring->us_valid;
    in.centring_seq[RC_RING_A] = ring->fit_seq;
    in.centring_code[RC_RING_A] = ring->fit_code;
    in.centring_dx_um[RC_RING_A] = ring->fit.dx_um;
    in.centring_dy_um[RC_RING_A] = ring->fit.dy_um;
    in.centring_valid[RC_RING_B] = ring->b_seq > 0u;
    in.centring_seq[RC_RING_B] = ring->b_seq;
    in.centring_code[RC_RING_B] = ring->b_fit_code;
    in.centring_dx_um[RC_RING_B] = ring->b_dx_um;
    in.centring_dy_um[RC_RING_B] = ring->b_dy_um;
    in.command = command;
    in.command_mm = command_mm;
    rc_gait_out_t out;
    rc_gait_cfg_t cfg = {ring->robot, ring->params};
    rc_gait_step(g, &cfg, &in, &out);
    /* the interlock, once more: the own ring opens only with ring B confirmed closed */
    ring->release = out.release[RC_RING_A] && in.clamp[RC_RING_B] == RC_CLAMP_CLOSED_CONFIRMED;
    rc_ring_out(ring, out.leg_set_um, out.legs_enable);
    rc_ring_send_request(ring, out.release[RC_RING_B]);
    if (out.new_interval) {
        ring->interval = g->intervals;
        rc_ring_send_interval(ring, &out);
    }
    if (out.fault_raised) {
        *faults_raised = rc_fault_bit(g->fault);
        rc_ring_send_fault(ring, rc_fault_code(g->fault), (int32_t)g->fault);
    }
    if (ring->now_ms - ring->last_progress_ms >= RC_PROGRESS_PERIOD_MS && g->job != RC_CMD_NONE) {
        ring->last_progress_ms = ring->now_ms;
        struct ringclimb_progress_n1_t m = {0};
        uint8_t buf[8];
        m.travel_um = g->progress_um[g->job == RC_CMD_DESCEND ? 1 : 0];
        m.target_um = g->target_um;
        rc_bus_send(ring->bus, RINGCLIMB_PROGRESS_N1_FRAME_ID, buf,
                    ringclimb_progress_n1_pack(buf, &m, sizeof buf));
    }
}

static void rc_ring_follower(rc_ring_ctl_t *ring, bool estop)
{
    bool request_fresh =
        ring->request_seen &&
        ring->now_ms - ring->request_ms <= (uint32_t)ring->params->v[RC_P_PEER_TIMEOUT_MS];
    bool want_open = request_fresh && ring->request == 2u && !estop;
    /* the interlock: open only with ring A confirmed closed by a fresh, valid frame */
    ring->release = want_open && rc_peer_clamp(ring) == RC_CLAMP_CLOSED_CONFIRMED;
    rc_ring_out(ring, NULL, false);
    if (++ring->ticks_since_centring_tx >= RC_CENTRING_TX_TICKS && ring->us_valid) {
        ring->ticks_since_centring_tx = 0;
        rc_ring_send_centring(ring, (uint8_t)(ring->fit_seq & 0xFFu));
    }
}

void rc_ring_control(rc_ring_ctl_t *ring, bool estop, rc_cmd_t command, int32_t command_mm,
                     uint32_t *faults_raised)
{
    *faults_raised = 0;
    if (ring->id == 1u) {
        rc_ring_master(ring, command, command_mm, faults_raised);
    } else {
        rc_ring_follower(ring, estop);
    }
    if (ring->clamp != ring->clamp_reported) {
        ring->clamp_reported = ring->clamp;
        ring->clamp_since_ms = ring->now_ms;
    }
    if (ring->now_ms - ring->last_clamp_state_ms >= RC_CLAMP_STATE_PERIOD_MS) {
        ring->last_clamp_state_ms = ring->now_ms;
        rc_ring_send_clamp_state(ring);
    }
}
