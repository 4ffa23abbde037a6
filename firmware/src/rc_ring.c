/* ringclimb firmware core — the control loop (see rc_ring.h). */
#include "rc_ring.h"

#include "rc_centring.h"
#include "rc_fixed.h"
#include "rc_pose.h"
#include "ringclimb.h"
#include "ringclimb_e2e_ids.h"

#define RC_RING_NEUTRAL_TOL_UM 2000 /* legs within this of each other: the neutral pose */
#define RC_RING_STUCK_FRAMES 12u     /* a sensor unchanged this long while others change */

#define RC_CLAMP_STATE_PERIOD_MS 50u
#define RC_PROGRESS_PERIOD_MS 500u
#define RC_CENTRING_TX_TICKS 3u /* node 2 reports a centring set every 3 periods (60 ms) */

static rc_reject_t rc_e2e_reason(int rc)
{
    return rc == RC_E2E_ERR_LEN ? RC_REJ_LENGTH : rc == RC_E2E_ERR_CRC ? RC_REJ_CRC
                                                                       : RC_REJ_COUNTER;
}

void rc_ring_init(rc_node_t *node)
{
    rc_ring_io_t *io = &node->io;
    for (int i = 0; i < RC_SENSORS; ++i) {
        io->us_um[i] = 0;
        io->b_set_q8[i] = 0;
        io->b_set_us[i] = 0;
    }
    io->us_echo = 0;
    io->us_stuck = 0;
    for (int k = 0; k < RC_SENSORS; ++k) {
        io->us_same[k] = 0;
    }
    io->us_valid = false;
    io->fit_code = RC_ERR_RANGE;
    io->fit_beam = false;
    io->fit_seq = 0;
    io->ticks_since_centring_tx = 0;
    for (int i = 0; i < RC_LEGS; ++i) {
        io->leg_um[i] = 0;
    }
    io->legs_seen = 0;
    io->legs_ms = 0;
    (void)rc_e2e_rx_init(&io->rx_peer_clamp, 2u);
    io->peer_clamp = RC_CLAMP_UNKNOWN;
    io->peer_clamp_ms = 0;
    io->peer_clamp_seen = false;
    (void)rc_e2e_rx_init(&io->rx_request, 2u);
    io->request = 0;
    io->request_ms = 0;
    io->request_seen = false;
    io->b_set_mask = 0;
    io->b_set_interval = 0;
    io->b_set_status = 0;
    io->b_fit_code = RC_ERR_RANGE;
    io->b_dx_um = 0;
    io->b_dy_um = 0;
    io->b_seq = 0;
    io->release = false;
    rc_e2e_tx_init(&io->tx_clamp_out);
    rc_e2e_tx_init(&io->tx_clamp_state);
    rc_e2e_tx_init(&io->tx_request);
    rc_e2e_tx_init(&io->tx_legs123);
    rc_e2e_tx_init(&io->tx_legs456);
    io->request_seq = 0;
    io->last_request = 0;
    io->last_clamp_state_ms = 0;
    io->last_progress_ms = 0;
    io->last_control_ms = 0;
    io->clamp_since_ms = 0;
    io->clamp_reported = RC_CLAMP_UNKNOWN;
    rc_pose_t start;
    int32_t p0[3] = {0, 0, 0};
    rc_pose_from_euler(p0, 0, 0, 0, &start);
    rc_gait_init(&node->gait, &start);
}

/* ---------------------------------------------------------------- inputs */

static void rc_ring_fit(rc_node_t *node)
{
    rc_ring_io_t *io = &node->io;
    io->fit_beam = false;
    if (io->us_echo != 7u) {
        io->fit_code = RC_ERR_RANGE; /* a sensor without echo: no circle */
    } else if (node->params.v[RC_P_CENTRING_BEAM] != 0) {
        /* beam-aware where its model applies (the structure's centre inside every cone), else
         * the paper's plain fit */
        io->fit_code = rc_fit_beam3(&node->robot, io->us_um,
                                    node->params.v[RC_P_BEAM_HALF_ANGLE_MDEG], &io->fit);
        io->fit_beam = io->fit_code == RC_OK;
        if (io->fit_code == RC_ERR_BEAM) {
            io->fit_code = rc_fit_circle3(&node->robot, io->us_um, &io->fit);
        }
    } else {
        io->fit_code = rc_fit_circle3(&node->robot, io->us_um, &io->fit);
    }
    io->fit_seq++;
}

static void rc_ring_rx_ultrasonic(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_sim_ultrasonic_n1_t m;
    if (len != RINGCLIMB_SIM_ULTRASONIC_N1_LENGTH) {
        rc_node_reject(node, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_sim_ultrasonic_n1_unpack(&m, data, len);
    rc_ring_io_t *io = &node->io;
    int32_t us[RC_SENSORS] = {(int32_t)m.us1_um, (int32_t)m.us2_um, (int32_t)m.us3_um};
    /* A stuck sensor: its reading stays the same, to the µm, while the others' keep changing
     * (they fire in turn; noise or motion changes every reading).  After RC_RING_STUCK_FRAMES
     * such frames it counts as silent until its reading changes again. */
    unsigned changed = 0;
    for (unsigned k = 0; k < RC_SENSORS; ++k) {
        changed |= (us[k] != io->us_um[k] ? 1u : 0u) << k;
    }
    io->us_stuck = 0;
    for (unsigned k = 0; k < RC_SENSORS; ++k) {
        if ((changed >> k) & 1u) {
            io->us_same[k] = 0;
        } else if (changed != 0u && io->us_same[k] < UINT8_MAX) {
            io->us_same[k]++;
        }
        if (io->us_same[k] >= RC_RING_STUCK_FRAMES) {
            io->us_stuck |= (uint8_t)(1u << k);
        }
        io->us_um[k] = us[k];
    }
    io->us_echo = (uint8_t)((m.echo1 & 1u) | ((m.echo2 & 1u) << 1) | ((m.echo3 & 1u) << 2));
    io->us_echo &= (uint8_t)~io->us_stuck;
    io->us_valid = true;
    rc_ring_fit(node);
}

static void rc_ring_rx_legs(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len,
                            int first)
{
    struct ringclimb_sim_leg_pos123_n1_t m;
    if (len != RINGCLIMB_SIM_LEG_POS123_N1_LENGTH) {
        rc_node_reject(node, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_sim_leg_pos123_n1_unpack(&m, data, len);
    rc_ring_io_t *io = &node->io;
    io->leg_um[first] = (int32_t)m.leg1_pos_10um * 10;
    io->leg_um[first + 1] = (int32_t)m.leg2_pos_10um * 10;
    io->leg_um[first + 2] = (int32_t)m.leg3_pos_10um * 10;
    io->legs_seen |= first == 0 ? 1u : 2u;
    io->legs_ms = node->now_ms;
}

static void rc_ring_rx_clamp_state(rc_node_t *node, uint32_t id, const uint8_t *data,
                                   uint8_t len, uint8_t data_id)
{
    rc_ring_io_t *io = &node->io;
    int rc = rc_e2e_rx_check(&io->rx_peer_clamp, data_id, data, len,
                             (uint8_t)RINGCLIMB_CLAMP_STATE_N1_LENGTH);
    if (rc != RC_E2E_OK) {
        rc_node_reject(node, id, rc_e2e_reason(rc));
        return;
    }
    struct ringclimb_clamp_state_n1_t m;
    (void)ringclimb_clamp_state_n1_unpack(&m, data, len);
    if (!ringclimb_clamp_state_n1_state_is_in_range(m.state)) {
        rc_node_reject(node, id, RC_REJ_RANGE);
        return;
    }
    if (!io->rx_peer_clamp.fresh) {
        return; /* an initial frame: a reference, not yet evidence */
    }
    io->peer_clamp = (rc_clamp_t)m.state;
    io->peer_clamp_ms = node->now_ms;
    io->peer_clamp_seen = true;
}

static void rc_ring_rx_request(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len)
{
    rc_ring_io_t *io = &node->io;
    int rc = rc_e2e_rx_check(&io->rx_request, RINGCLIMB_CLAMP_REQUEST_N1_E2E_DATA_ID, data, len,
                             (uint8_t)RINGCLIMB_CLAMP_REQUEST_N1_LENGTH);
    if (rc != RC_E2E_OK) {
        rc_node_reject(node, id, rc_e2e_reason(rc));
        return;
    }
    struct ringclimb_clamp_request_n1_t m;
    (void)ringclimb_clamp_request_n1_unpack(&m, data, len);
    if (!ringclimb_clamp_request_n1_request_is_in_range(m.request)) {
        rc_node_reject(node, id, RC_REJ_RANGE);
        return;
    }
    if (!io->rx_request.fresh) {
        return;
    }
    io->request = m.request;
    io->request_ms = node->now_ms;
    io->request_seen = true;
}

static void rc_ring_rx_centring_b(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_centring_n1_t m;
    if (len != RINGCLIMB_CENTRING_N2_LENGTH) {
        rc_node_reject(node, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_centring_n1_unpack(&m, data, len);
    rc_ring_io_t *io = &node->io;
    if (m.index > 5u) {
        rc_node_reject(node, id, RC_REJ_RANGE);
        return;
    }
    if (io->b_set_mask != 0u && m.interval != io->b_set_interval) {
        io->b_set_mask = 0; /* a new set began: drop the incomplete one */
    }
    io->b_set_interval = m.interval;
    io->b_set_status = m.fit_status;
    switch (m.index) {
    case 0: io->b_set_q8[0] = m.dx_q8; break;
    case 1: io->b_set_q8[1] = m.dy_q8; break;
    case 2: io->b_set_q8[2] = m.radius_q8; break;
    case 3: io->b_set_us[0] = m.us1_um; break;
    case 4: io->b_set_us[1] = m.us2_um; break;
    default: io->b_set_us[2] = m.us3_um; break;
    }
    io->b_set_mask = (uint8_t)(io->b_set_mask | (1u << m.index));
    if (io->b_set_mask == 0x3Fu) {
        io->b_set_mask = 0;
        io->b_fit_code = io->b_set_status == 0u ? RC_OK : RC_ERR_DEGENERATE;
        io->b_dx_um = (int32_t)rc_shr_round(io->b_set_q8[0], 8u);
        io->b_dy_um = (int32_t)rc_shr_round(io->b_set_q8[1], 8u);
        io->b_seq++;
    }
}

bool rc_ring_rx(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len)
{
    uint8_t n = node->id;
    uint8_t peer = n == 1u ? 2u : 1u;
    if (can_id == RC_NODE_ID(RINGCLIMB_SIM_ULTRASONIC_N1_FRAME_ID, n)) {
        rc_ring_rx_ultrasonic(node, can_id, data, len);
    } else if (n == 1u && can_id == RINGCLIMB_SIM_LEG_POS123_N1_FRAME_ID) {
        rc_ring_rx_legs(node, can_id, data, len, 0);
    } else if (n == 1u && can_id == RINGCLIMB_SIM_LEG_POS456_N1_FRAME_ID) {
        rc_ring_rx_legs(node, can_id, data, len, 3);
    } else if (can_id == RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, peer)) {
        rc_ring_rx_clamp_state(node, can_id, data, len,
                               (uint8_t)RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_E2E_DATA_ID, peer));
    } else if (n == 2u && can_id == RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID) {
        rc_ring_rx_request(node, can_id, data, len);
    } else if (n == 1u && can_id == RINGCLIMB_CENTRING_N2_FRAME_ID) {
        rc_ring_rx_centring_b(node, can_id, data, len);
    } else {
        return false;
    }
    return true;
}

/* ---------------------------------------------------------------- outputs */

static void rc_ring_send_clamp_out(rc_node_t *node)
{
    struct ringclimb_sim_clamp_out_n1_t m = {0};
    uint8_t buf[8];
    m.release = node->io.release ? 1u : 0u;
    int len = ringclimb_sim_clamp_out_n1_pack(buf, &m, sizeof buf);
    uint8_t did = (uint8_t)RC_NODE_ID(RINGCLIMB_SIM_CLAMP_OUT_N1_E2E_DATA_ID, node->id);
    if (len < 0 || rc_e2e_tx_protect(&node->io.tx_clamp_out, did, buf, (uint8_t)len) != 0) {
        len = -1;
    }
    rc_node_send(node, RC_NODE_ID(RINGCLIMB_SIM_CLAMP_OUT_N1_FRAME_ID, node->id), buf, len);
}

static void rc_ring_send_clamp_state(rc_node_t *node)
{
    struct ringclimb_clamp_state_n1_t m = {0};
    uint8_t buf[8];
    m.state = (uint8_t)node->clamp;
    m.pad_contact = node->pad_contact;
    m.closed_sw = node->clamp == RC_CLAMP_CLOSED_CONFIRMED ? 1u : 0u;
    m.open_sw = node->clamp == RC_CLAMP_OPEN ? 1u : 0u;
    m.release = node->io.release ? 1u : 0u;
    m.req_seq = node->io.request_seq;
    uint32_t t = node->now_ms - node->io.clamp_since_ms;
    m.time_in_state_ms = (uint16_t)(t > 0xFFFFu ? 0xFFFFu : t);
    int len = ringclimb_clamp_state_n1_pack(buf, &m, sizeof buf);
    uint8_t did = (uint8_t)RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_E2E_DATA_ID, node->id);
    if (len < 0 || rc_e2e_tx_protect(&node->io.tx_clamp_state, did, buf, (uint8_t)len) != 0) {
        len = -1;
    }
    rc_node_send(node, RC_NODE_ID(RINGCLIMB_CLAMP_STATE_N1_FRAME_ID, node->id), buf, len);
}

static uint16_t rc_leg_10um(int32_t um)
{
    int64_t v = rc_div_round(um, 10);
    return (uint16_t)(v < 38000 ? 38000 : v > 58000 ? 58000 : v);
}

static void rc_ring_send_legs(rc_node_t *node, const rc_gait_out_t *g)
{
    uint8_t buf[8];
    struct ringclimb_sim_leg_set123_n1_t a = {0};
    a.enable = g->legs_enable ? 1u : 0u;
    a.leg1_set_10um = rc_leg_10um(g->leg_set_um[0]);
    a.leg2_set_10um = rc_leg_10um(g->leg_set_um[1]);
    a.leg3_set_10um = rc_leg_10um(g->leg_set_um[2]);
    int len = ringclimb_sim_leg_set123_n1_pack(buf, &a, sizeof buf);
    if (len < 0 || rc_e2e_tx_protect(&node->io.tx_legs123, RINGCLIMB_SIM_LEG_SET123_N1_E2E_DATA_ID,
                                     buf, (uint8_t)len) != 0) {
        len = -1;
    }
    rc_node_send(node, RINGCLIMB_SIM_LEG_SET123_N1_FRAME_ID, buf, len);
    struct ringclimb_sim_leg_set456_n1_t b = {0};
    b.enable = a.enable;
    b.leg4_set_10um = rc_leg_10um(g->leg_set_um[3]);
    b.leg5_set_10um = rc_leg_10um(g->leg_set_um[4]);
    b.leg6_set_10um = rc_leg_10um(g->leg_set_um[5]);
    len = ringclimb_sim_leg_set456_n1_pack(buf, &b, sizeof buf);
    if (len < 0 || rc_e2e_tx_protect(&node->io.tx_legs456, RINGCLIMB_SIM_LEG_SET456_N1_E2E_DATA_ID,
                                     buf, (uint8_t)len) != 0) {
        len = -1;
    }
    rc_node_send(node, RINGCLIMB_SIM_LEG_SET456_N1_FRAME_ID, buf, len);
}

static void rc_ring_send_request(rc_node_t *node, bool open_b)
{
    rc_ring_io_t *io = &node->io;
    uint8_t req = open_b ? 2u : 1u;
    if (req != io->last_request) {
        io->request_seq++;
        io->last_request = req;
    }
    struct ringclimb_clamp_request_n1_t m = {0};
    uint8_t buf[8];
    m.request = req;
    m.seq = io->request_seq;
    int len = ringclimb_clamp_request_n1_pack(buf, &m, sizeof buf);
    if (len < 0 || rc_e2e_tx_protect(&io->tx_request, RINGCLIMB_CLAMP_REQUEST_N1_E2E_DATA_ID, buf,
                                     (uint8_t)len) != 0) {
        len = -1;
    }
    rc_node_send(node, RINGCLIMB_CLAMP_REQUEST_N1_FRAME_ID, buf, len);
}

/* Node's own centring set: the fit and the three readings it used (telemetry). */
static void rc_ring_send_centring(rc_node_t *node, uint8_t interval)
{
    const rc_ring_io_t *io = &node->io;
    uint8_t buf[8];
    for (uint8_t k = 0; k < 6u; ++k) {
        struct ringclimb_centring_n1_t m = {0};
        m.interval = interval;
        m.index = k;
        m.dx_q8 = io->fit.dx_q8;
        m.dy_q8 = io->fit.dy_q8;
        m.radius_q8 = io->fit.r_q8;
        m.us1_um = io->us_um[0];
        m.us2_um = io->us_um[1];
        m.us3_um = io->us_um[2];
        m.fit_status = io->fit_code == RC_OK ? 0u
                       : io->fit_code == RC_ERR_DEGENERATE ? 2u
                                                           : 3u;
        m.method = io->fit_beam ? 1u : 0u;
        m.valid = io->us_echo;
        m.used = io->us_echo;
        rc_node_send(node, RC_NODE_ID(RINGCLIMB_CENTRING_N1_FRAME_ID, node->id), buf,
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

static void rc_ring_send_interval(rc_node_t *node, const rc_gait_out_t *g)
{
    uint8_t buf[8];
    uint8_t interval = (uint8_t)(node->gait.intervals & 0xFFu);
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
        rc_node_send(node, RINGCLIMB_IK_POSE_N1_FRAME_ID, buf,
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
        rc_node_send(node, RINGCLIMB_IK_LEGS_N1_FRAME_ID, buf,
                     ringclimb_ik_legs_n1_pack(buf, &m, sizeof buf));
    }
    if (g->used_ring == RC_RING_A && g->ik_step_um != 0) {
        rc_ring_send_centring(node, interval);
    }
}

static void rc_ring_send_fault(rc_node_t *node, uint8_t code, int32_t detail)
{
    struct ringclimb_fault_report_n1_t m = {0};
    uint8_t buf[8];
    m.node = node->id;
    m.active = 1u;
    m.code = code;
    m.count = 1u;
    m.detail = detail;
    rc_node_send(node, RC_NODE_ID(RINGCLIMB_FAULT_REPORT_N1_FRAME_ID, node->id), buf,
                 ringclimb_fault_report_n1_pack(buf, &m, sizeof buf));
}

/* ---------------------------------------------------------------- the control step */

static rc_clamp_t rc_peer_clamp(const rc_node_t *node)
{
    const rc_ring_io_t *io = &node->io;
    if (!io->peer_clamp_seen ||
        node->now_ms - io->peer_clamp_ms > (uint32_t)node->params.v[RC_P_PEER_TIMEOUT_MS]) {
        return RC_CLAMP_UNKNOWN;
    }
    return io->peer_clamp;
}

/* The neutral pose for the measured legs: the robot is placed by hand with equal legs. */
static void rc_ring_start_pose(rc_node_t *node)
{
    int64_t mean = 0;
    int32_t lo = INT32_MAX;
    int32_t hi = INT32_MIN;
    for (int i = 0; i < RC_LEGS; ++i) {
        mean += node->io.leg_um[i];
        lo = node->io.leg_um[i] < lo ? node->io.leg_um[i] : lo;
        hi = node->io.leg_um[i] > hi ? node->io.leg_um[i] : hi;
    }
    mean = (int32_t)mean / RC_LEGS; /* six lengths below 2^22 µm: the sum fits 32 bits */
    const rc_robot_t *r = &node->robot;
    int64_t dx = (int64_t)r->b_um[0][0] - r->a_um[0][0];
    int64_t dy = (int64_t)r->b_um[0][1] - r->a_um[0][1];
    int64_t h2 = mean * mean - dx * dx - dy * dy;
    rc_pose_t start;
    int32_t p[3] = {0, 0, h2 > 0 ? (int32_t)rc_isqrt64((uint64_t)h2) : 0};
    rc_pose_from_euler(p, 0, 0, 0, &start);
    rc_gait_init(&node->gait, &start);
    /* unequal legs: the robot was not put down at the neutral pose (a restart mid-climb); with
     * no forward kinematics on board its pose is not known, so nothing may move */
    node->gait.pose_unknown = hi - lo > RC_RING_NEUTRAL_TOL_UM;
}

static uint8_t rc_fault_code(rc_gait_fault_t f)
{
    switch (f) {
    case RC_GF_CLAMP_TIMEOUT: return RINGCLIMB_FAULT_REPORT_N1_CODE_CLAMP_TIMEOUT_CHOICE;
    case RC_GF_PEER_TIMEOUT: return RINGCLIMB_FAULT_REPORT_N1_CODE_PEER_TIMEOUT_CHOICE;
    case RC_GF_LEG_TRACKING: return RINGCLIMB_FAULT_REPORT_N1_CODE_LEG_TRACKING_CHOICE;
    case RC_GF_CENTRING: return RINGCLIMB_FAULT_REPORT_N1_CODE_SENSOR_NO_ECHO_CHOICE;
    case RC_GF_IK:
    case RC_GF_PATH_FULL:
    case RC_GF_HOMING: return RINGCLIMB_FAULT_REPORT_N1_CODE_IK_UNREACHABLE_CHOICE;
    case RC_GF_POSE_UNKNOWN: return RINGCLIMB_FAULT_REPORT_N1_CODE_POSE_UNKNOWN_CHOICE;
    default: return RINGCLIMB_FAULT_REPORT_N1_CODE_NONE_CHOICE;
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

static void rc_ring_master(rc_node_t *node)
{
    rc_ring_io_t *io = &node->io;
    rc_gait_t *g = &node->gait;
    bool legs_valid = io->legs_seen == 3u;
    if (legs_valid && !g->legs_initialised && g->state == RC_GS_IDLE) {
        rc_ring_start_pose(node);
    }
    rc_gait_in_t in;
    in.now_ms = node->now_ms;
    in.clamp[RC_RING_A] = node->clamp;
    in.clamp[RC_RING_B] = rc_peer_clamp(node);
    in.legs_valid = legs_valid;
    for (int i = 0; i < RC_LEGS; ++i) {
        in.leg_um[i] = io->leg_um[i];
    }
    in.centring_valid[RC_RING_A] = io->us_valid;
    in.centring_seq[RC_RING_A] = io->fit_seq;
    in.centring_code[RC_RING_A] = io->fit_code;
    in.centring_dx_um[RC_RING_A] = io->fit.dx_um;
    in.centring_dy_um[RC_RING_A] = io->fit.dy_um;
    in.centring_valid[RC_RING_B] = io->b_seq > 0u;
    in.centring_seq[RC_RING_B] = io->b_seq;
    in.centring_code[RC_RING_B] = io->b_fit_code;
    in.centring_dx_um[RC_RING_B] = io->b_dx_um;
    in.centring_dy_um[RC_RING_B] = io->b_dy_um;
    in.command = node->pending_cmd;
    in.command_mm = node->pending_mm;
    node->pending_cmd = RC_CMD_NONE;
    rc_gait_out_t out;
    rc_gait_cfg_t cfg = {&node->robot, &node->params};
    rc_gait_step(g, &cfg, &in, &out);
    /* the interlock, once more: the own ring opens only with ring B confirmed closed */
    io->release = out.release[RC_RING_A] && in.clamp[RC_RING_B] == RC_CLAMP_CLOSED_CONFIRMED;
    rc_ring_send_legs(node, &out);
    rc_ring_send_clamp_out(node);
    rc_ring_send_request(node, out.release[RC_RING_B]);
    if (out.new_interval) {
        node->interval = g->intervals;
        rc_ring_send_interval(node, &out);
    }
    if (out.fault_raised) {
        node->faults |= rc_fault_bit(g->fault);
        rc_ring_send_fault(node, rc_fault_code(g->fault), (int32_t)g->fault);
    }
    if (!node->estop) {
        node->state = g->node_state;
    }
    if (node->now_ms - io->last_progress_ms >= RC_PROGRESS_PERIOD_MS && g->job != RC_CMD_NONE) {
        io->last_progress_ms = node->now_ms;
        struct ringclimb_progress_n1_t m = {0};
        uint8_t buf[8];
        m.travel_um = g->progress_um[g->job == RC_CMD_DESCEND ? 1 : 0];
        m.target_um = g->target_um;
        rc_node_send(node, RINGCLIMB_PROGRESS_N1_FRAME_ID, buf,
                     ringclimb_progress_n1_pack(buf, &m, sizeof buf));
    }
}

static void rc_ring_follower(rc_node_t *node)
{
    rc_ring_io_t *io = &node->io;
    bool request_fresh =
        io->request_seen &&
        node->now_ms - io->request_ms <= (uint32_t)node->params.v[RC_P_PEER_TIMEOUT_MS];
    bool want_open = request_fresh && io->request == 2u && !node->estop;
    /* the interlock: open only with ring A confirmed closed by a fresh, valid frame */
    io->release = want_open && rc_peer_clamp(node) == RC_CLAMP_CLOSED_CONFIRMED;
    rc_ring_send_clamp_out(node);
    if (++io->ticks_since_centring_tx >= RC_CENTRING_TX_TICKS && io->us_valid) {
        io->ticks_since_centring_tx = 0;
        rc_ring_send_centring(node, (uint8_t)(io->fit_seq & 0xFFu));
    }
}

void rc_ring_control(rc_node_t *node)
{
    rc_ring_io_t *io = &node->io;
    if (node->id == 1u) {
        rc_ring_master(node);
    } else {
        rc_ring_follower(node);
    }
    if (node->clamp != io->clamp_reported) {
        io->clamp_reported = node->clamp;
        io->clamp_since_ms = node->now_ms;
    }
    if (node->now_ms - io->last_clamp_state_ms >= RC_CLAMP_STATE_PERIOD_MS) {
        io->last_clamp_state_ms = node->now_ms;
        rc_ring_send_clamp_state(node);
    }
}
