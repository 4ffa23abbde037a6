/* ringclimb ports — the HIL simulation's I/O frames (see rc_sim_io.h). */
#include "rc_sim_io.h"

#include "rc_fixed.h"
#include "ringclimb.h"
#include "ringclimb_e2e_ids.h"

/* The per-node messages are laid out identically for both nodes, node 2's identifiers and E2E
 * data ids node 1's plus one (RC_NODE_ID): the generated node-1 pack/unpack serve both. */
_Static_assert(RINGCLIMB_SIM_ULTRASONIC_N2_FRAME_ID == RINGCLIMB_SIM_ULTRASONIC_N1_FRAME_ID + 1u,
               "ids");
_Static_assert(RINGCLIMB_SIM_CLAMP_IN_N2_FRAME_ID == RINGCLIMB_SIM_CLAMP_IN_N1_FRAME_ID + 1u,
               "ids");
_Static_assert(RINGCLIMB_SIM_CLAMP_OUT_N2_FRAME_ID == RINGCLIMB_SIM_CLAMP_OUT_N1_FRAME_ID + 1u,
               "ids");
_Static_assert(RINGCLIMB_SIM_CLAMP_OUT_N2_E2E_DATA_ID ==
                   RINGCLIMB_SIM_CLAMP_OUT_N1_E2E_DATA_ID + 1u,
               "ids");
_Static_assert(RINGCLIMB_SIM_STEP_DONE_N2_FRAME_ID == RINGCLIMB_SIM_STEP_DONE_N1_FRAME_ID + 1u,
               "ids");
/* SimLegPos456_N1 carries legs 4-6 where SimLegPos123_N1 carries legs 1-3: one decoder. */
_Static_assert(RINGCLIMB_SIM_LEG_POS456_N1_LENGTH == RINGCLIMB_SIM_LEG_POS123_N1_LENGTH,
               "layout");

/* Leg setpoints travel in 10 µm steps within the signals' range (380-580 mm). */
#define RC_SIM_LEG_MIN_10UM 38000
#define RC_SIM_LEG_MAX_10UM 58000

void rc_sim_io_init(rc_sim_io_t *sim, rc_node_t *node)
{
    *sim = (rc_sim_io_t){.node = node}; /* the alive counters start at 0 (rc_e2e_tx_init) */
}

/* ---------------------------------------------------------------- frames in */

static void rc_sim_take_tick(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_sim_tick_t tick;
    if (len != RINGCLIMB_SIM_TICK_LENGTH) {
        rc_bus_reject(&node->bus, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_sim_tick_unpack(&tick, data, len);
    rc_node_control_step(node, tick.time_us / 1000u);
    /* the step is done: its frames went out during it, this one ends them (lock-step) */
    struct ringclimb_sim_step_done_n1_t done = {0};
    uint8_t buf[8];
    done.tick = tick.tick;
    done.state = (uint8_t)node->state;
    rc_bus_send(&node->bus, RC_NODE_ID(RINGCLIMB_SIM_STEP_DONE_N1_FRAME_ID, node->id), buf,
                ringclimb_sim_step_done_n1_pack(buf, &done, sizeof buf));
}

static void rc_sim_take_clamp(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_sim_clamp_in_n1_t m;
    if (len != RINGCLIMB_SIM_CLAMP_IN_N1_LENGTH) {
        rc_bus_reject(&node->bus, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_sim_clamp_in_n1_unpack(&m, data, len);
    rc_io_clamp_in_t in;
    in.pad_contact = m.pad_contact;
    in.closed_sw = m.closed_sw != 0u;
    in.open_sw = m.open_sw != 0u;
    if (rc_node_clamp_in(node, &in) != RC_OK) {
        rc_bus_reject(&node->bus, id, RC_REJ_RANGE); /* both end switches */
    }
}

static void rc_sim_take_ranges(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_sim_ultrasonic_n1_t m;
    if (len != RINGCLIMB_SIM_ULTRASONIC_N1_LENGTH) {
        rc_bus_reject(&node->bus, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_sim_ultrasonic_n1_unpack(&m, data, len);
    /* the plant's readings of this tick: taken at the node's current time */
    rc_io_ranges_t in;
    in.range_um[0] = (int32_t)m.us1_um;
    in.range_um[1] = (int32_t)m.us2_um;
    in.range_um[2] = (int32_t)m.us3_um;
    for (int k = 0; k < RC_SENSORS; ++k) {
        in.t_ms[k] = node->now_ms;
    }
    in.echo = (uint8_t)((m.echo1 & 1u) | ((m.echo2 & 1u) << 1) | ((m.echo3 & 1u) << 2));
    (void)rc_node_ranges_in(node, &in);
}

static void rc_sim_take_legs(rc_node_t *node, uint32_t id, const uint8_t *data, uint8_t len)
{
    struct ringclimb_sim_leg_pos123_n1_t m;
    if (len != RINGCLIMB_SIM_LEG_POS123_N1_LENGTH) {
        rc_bus_reject(&node->bus, id, RC_REJ_LENGTH);
        return;
    }
    (void)ringclimb_sim_leg_pos123_n1_unpack(&m, data, len);
    int32_t len_um[3] = {(int32_t)m.leg1_pos_10um * 10, (int32_t)m.leg2_pos_10um * 10,
                         (int32_t)m.leg3_pos_10um * 10};
    uint8_t first = id == RINGCLIMB_SIM_LEG_POS123_N1_FRAME_ID ? 0u : 3u;
    (void)rc_node_legs_in(node, first, 3u, len_um, node->now_ms);
}

void rc_sim_io_rx(rc_sim_io_t *sim, uint32_t id, const uint8_t *data, uint8_t len)
{
    rc_node_t *node = sim->node;
    uint8_t n = node->id;
    enum { RC_SIM_TICK, RC_SIM_CLAMP, RC_SIM_RANGES, RC_SIM_LEGS } kind;
    if (id == RINGCLIMB_SIM_TICK_FRAME_ID && node->sim_clock) {
        kind = RC_SIM_TICK;
    } else if (id == RC_NODE_ID(RINGCLIMB_SIM_CLAMP_IN_N1_FRAME_ID, n)) {
        kind = RC_SIM_CLAMP;
    } else if (id == RC_NODE_ID(RINGCLIMB_SIM_ULTRASONIC_N1_FRAME_ID, n)) {
        kind = RC_SIM_RANGES;
    } else if (n == 1u && (id == RINGCLIMB_SIM_LEG_POS123_N1_FRAME_ID ||
                           id == RINGCLIMB_SIM_LEG_POS456_N1_FRAME_ID)) {
        kind = RC_SIM_LEGS;
    } else {
        rc_node_rx(node, id, data, len); /* the protocol, and other participants' traffic */
        return;
    }
    if (!rc_bus_rx(&node->bus, id, len)) {
        return;
    }
    switch (kind) {
    case RC_SIM_TICK: rc_sim_take_tick(node, id, data, len); break;
    case RC_SIM_CLAMP: rc_sim_take_clamp(node, id, data, len); break;
    case RC_SIM_RANGES: rc_sim_take_ranges(node, id, data, len); break;
    default: rc_sim_take_legs(node, id, data, len); break;
    }
}

/* ---------------------------------------------------------------- frames out */

static uint16_t rc_sim_leg_10um(int32_t um)
{
    int64_t v = rc_div_round(um, 10);
    return (uint16_t)(v < RC_SIM_LEG_MIN_10UM ? RC_SIM_LEG_MIN_10UM
                      : v > RC_SIM_LEG_MAX_10UM ? RC_SIM_LEG_MAX_10UM
                                                : v);
}

void rc_sim_io_out(void *ctx, const rc_io_out_t *out)
{
    rc_sim_io_t *sim = ctx;
    rc_node_t *node = sim->node;
    uint8_t buf[8];
    const int32_t *set = out->leg_set_um;
    if (set != NULL) {
        struct ringclimb_sim_leg_set123_n1_t a = {0};
        a.enable = out->legs_enable ? 1u : 0u;
        a.leg1_set_10um = rc_sim_leg_10um(set[0]);
        a.leg2_set_10um = rc_sim_leg_10um(set[1]);
        a.leg3_set_10um = rc_sim_leg_10um(set[2]);
        rc_bus_send_e2e(&node->bus, RINGCLIMB_SIM_LEG_SET123_N1_FRAME_ID,
                        RINGCLIMB_SIM_LEG_SET123_N1_E2E_DATA_ID, &sim->tx_legs123, buf,
                        ringclimb_sim_leg_set123_n1_pack(buf, &a, sizeof buf));
        struct ringclimb_sim_leg_set456_n1_t b = {0};
        b.enable = a.enable;
        b.leg4_set_10um = rc_sim_leg_10um(set[3]);
        b.leg5_set_10um = rc_sim_leg_10um(set[4]);
        b.leg6_set_10um = rc_sim_leg_10um(set[5]);
        rc_bus_send_e2e(&node->bus, RINGCLIMB_SIM_LEG_SET456_N1_FRAME_ID,
                        RINGCLIMB_SIM_LEG_SET456_N1_E2E_DATA_ID, &sim->tx_legs456, buf,
                        ringclimb_sim_leg_set456_n1_pack(buf, &b, sizeof buf));
    }
    struct ringclimb_sim_clamp_out_n1_t m = {0};
    m.release = out->release ? 1u : 0u;
    rc_bus_send_e2e(&node->bus, RC_NODE_ID(RINGCLIMB_SIM_CLAMP_OUT_N1_FRAME_ID, node->id),
                    (uint8_t)RC_NODE_ID(RINGCLIMB_SIM_CLAMP_OUT_N1_E2E_DATA_ID, node->id),
                    &sim->tx_clamp_out, buf, ringclimb_sim_clamp_out_n1_pack(buf, &m, sizeof buf));
}
