/* ringclimb firmware core — a ring's control loop: the sensors, legs and clamp it serves (their
 * inputs, rc_io.h), the clamp interlock between the two nodes, the gait (node 1), and the
 * per-interval telemetry.
 *
 * Owned and driven by rc_node, which hands it the inputs, the frames of the control loop
 * (ClampState of the other node, ClampRequest, Centring_N2) and one call per control period;
 * it reports back what the node keeps (the faults raised, the gait's node state, the interval
 * count) through its own state and rc_ring_control's result.  It knows nothing of the node above
 * it: it sends and rejects frames on the node's bus (rc_bus.h) and drives the outputs through
 * the port's hook (rc_io_port_t).
 *
 * Node 1 (ring A, gait master): its own sensors' fit and ring B's centring (Centring_N2 sets)
 * feed the gait; each period it hands the port the leg setpoints and its clamp drive, and sends
 * the ClampRequest for ring B, the interval telemetry (IkPose, IkLegs, its own Centring set when
 * ring A moved), fault reports and progress.  Node 2 (ring B): it opens its clamp only on a
 * fresh ClampRequest to open with ring A confirmed closed, and sends its Centring set every
 * third period.  Both send ClampState every 50 ms.
 */
#ifndef RC_RING_H
#define RC_RING_H

#include "rc_bus.h"
#include "rc_fit.h"
#include "rc_gait.h"
#include "rc_io.h"
#include "rc_params.h"

typedef struct {
    /* wiring (rc_ring_init): the owner's identity, robot, parameters, bus and I/O port */
    uint8_t id;               /* 1 = ring A (gait master), 2 = ring B */
    const rc_robot_t *robot;
    const rc_params_t *params;
    rc_bus_t *bus;
    const rc_io_port_t *io;
    uint32_t now_ms;          /* the owner's time, set before every call */
    /* own clamp: its state from the switches, and the drive */
    rc_clamp_t clamp;
    uint8_t pad_contact;
    bool release;             /* the drive as last commanded: true = released */
    /* own ultrasonic sensors and the latest fit of them */
    int32_t us_um[RC_SENSORS];
    uint32_t us_ms[RC_SENSORS]; /* when each reading was taken (rc_io_ranges_t.t_ms) */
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
    uint8_t legs_seen;        /* bit i: leg i+1 has been measured */
    uint32_t legs_ms;         /* when the last of them were measured */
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
    /* the frames it sends and their protection */
    rc_e2e_tx_t tx_clamp_state;
    rc_e2e_tx_t tx_request;
    uint8_t request_seq;
    uint8_t last_request;
    uint32_t last_clamp_state_ms;
    uint32_t last_progress_ms;
    uint32_t clamp_since_ms;
    rc_clamp_t clamp_reported;
    uint32_t interval;        /* node 1: the number of the last interval planned */
    rc_gait_t gait;           /* node 1 only */
} rc_ring_ctl_t;

void rc_ring_init(rc_ring_ctl_t *ring, uint8_t id, const rc_robot_t *robot,
                  const rc_params_t *params, rc_bus_t *bus, const rc_io_port_t *io);

/* The inputs (rc_io.h: rc_node_ranges_in, rc_node_legs_in, rc_node_clamp_in). */
int rc_ring_ranges_in(rc_ring_ctl_t *ring, const rc_io_ranges_t *in);
int rc_ring_legs_in(rc_ring_ctl_t *ring, uint8_t first, uint8_t count, const int32_t *len_um,
                    uint32_t t_ms);
int rc_ring_clamp_in(rc_ring_ctl_t *ring, const rc_io_clamp_in_t *in);

/* Handle a frame of the control loop (counted by the caller); false if the id is not one of
 * them. */
bool rc_ring_rx(rc_ring_ctl_t *ring, uint32_t can_id, const uint8_t *data, uint8_t len);

/* One control period: hand the port the outputs, send the control loop's frames.  estop: an
 * emergency stop is active (node 2 keeps its clamp closed; node 1's gait state is then not the
 * node's); command, command_mm: a new job for the gait (node 1; RC_CMD_NONE otherwise).
 * *faults_raised gets the RC_FAULT_* bits of the faults raised in this period (0 if none); the
 * gait's state (gait.node_state) and the interval count (interval) are the node's to report. */
void rc_ring_control(rc_ring_ctl_t *ring, bool estop, rc_cmd_t command, int32_t command_mm,
                     uint32_t *faults_raised);

#endif
