/* ringclimb firmware core — the I/O interface: a ring controller's sensors, legs and clamp, and
 * the clock of its control step, between the core and the port that wires them.
 *
 * The core touches no hardware.  The port measures — the three ultrasonic sensors, the six leg
 * position sensors (node 1), the clamp's pad switches and end switches — and hands the core what
 * it measured through the input calls below; it gives the core its time and asks for control
 * steps; once per control step the core hands back what to drive: the six leg setpoints (node 1)
 * and the clamp drive.  The CAN protocol (rc_node_rx, rc_hal.h) is separate from this interface:
 * on a ring board the ultrasonics sit on timers, the legs on motor drivers and the pads on GPIO;
 * the HIL simulation's I/O frames (firmware/port/sim/rc_sim_io.h) are one implementation of it.
 *
 *   port                              core (rc_node -> rc_ring -> rc_gait)              port
 *   ----                              ------------------------------------              ----
 *   echo times     -- rc_node_ranges_in -->  stuck check, circle fit (rc_centring)
 *   leg positions  -- rc_node_legs_in ---->  measured legs (node 1)
 *   pads, switches -- rc_node_clamp_in --->  clamp state
 *   clock          -- rc_node_control_step(now_ms)  (simulated clock: every tick)
 *                  -- rc_node_step(now_ms)          (wall clock: every loop pass)
 *                                             |  control step: gait (node 1), interlock
 *                                             v
 *                                        rc_io_port_t.out(ctx, &out)  ------------> drives
 *                                        then the step's CAN frames (rc_hal_t.can_send)
 *
 * Calling rules (the contract, in the manner of a driver interface):
 *   - One context.  Every call on a node comes from one thread of execution, the port's main
 *     loop; none runs while another call on the same node is under way, none comes from an
 *     interrupt.  An interrupt that captures an echo or a switch edge keeps the value; the main
 *     loop hands it over.
 *   - Inputs any time.  The input calls may come at any time between control steps and in any
 *     order; a control step uses the latest value of each.  Each input call takes a complete,
 *     consistent reading (all three sensors of one set; legs first..first+count-1 of one
 *     sample) and acts on it at once: a sensor set is fitted when it arrives.
 *   - A rejected input changes nothing.  An input call returns RC_OK, or a negative code when
 *     the reading is impossible (RC_ERR_RANGE) or the arguments are outside their domain
 *     (RC_ERR_ARG); the node then keeps what it had.  How a port reports a rejected reading is
 *     the port's business (the simulation counts its frame as rejected, rc_bus.h).
 *   - Time.  now_ms is the port's clock in milliseconds, wrapping at 2^32; it never goes
 *     backwards between calls (a simulated clock: the simulator's time).  The t_ms of a reading
 *     is on the same clock.
 *   - Outputs once per control step.  The core calls rc_io_port_t.out exactly once in every
 *     control step, from inside rc_node_control_step / rc_node_step, before the step sends any
 *     frame.  The hook must not call back into the node — a port whose drives are bus
 *     frames may send them on the node's bus (rc_bus_send, rc_bus_send_e2e) — and must return
 *     promptly; the outputs stay as commanded until the next call.
 *   - Power-up and loss of the core.  Until the first call of out, and whenever the core stops
 *     calling it, the port leaves the clamp unpowered (the press is spring-applied: it closes)
 *     and the legs disabled.
 */
#ifndef RC_IO_H
#define RC_IO_H

#include "rc_types.h"

typedef struct rc_node_s rc_node_t; /* rc_node.h */

/* ---------------------------------------------------------------- inputs into the core */

/* One set of the three ultrasonic readings, sensors 1..3 at index 0..2 (mounted at 90°, 210°,
 * 330° on the ring, rc_robot_t). */
typedef struct {
    /* range_um[k]: the distance sensor k+1 measured along its beam, from the transducer toward
     * the ring centre, in µm, at the sensor's resolution (0.1 mm for the default sensors).  The
     * sensor's range is 20,000..400,000 µm (robot sensor_min_um..sensor_max_um); a reading
     * outside it is taken in and fails the fit. */
    int32_t range_um[RC_SENSORS];
    /* t_ms[k]: when sensor k+1's echo was timed (the port's clock, see Time); kept with the
     * reading. */
    uint32_t t_ms[RC_SENSORS];
    /* echo: bit k set: sensor k+1 received an echo in its window.  Without the echo the range
     * is what the sensor reports all the same (kept and reported, never fitted).  Bits 3..7
     * zero. */
    uint8_t echo;
} rc_io_ranges_t;

/* The clamp's switches: the press system's three pad contacts and its two end switches. */
typedef struct {
    uint8_t pad_contact; /* bit k set: pad k+1 touches the structure; bits 3..7 zero */
    bool closed_sw;      /* end switch: the press is fully closed */
    bool open_sw;        /* end switch: the press is fully open */
} rc_io_clamp_in_t;

/* A set of ultrasonic readings.  The core checks each sensor for being stuck (the same reading,
 * to the µm, while the others change), takes a stuck sensor as silent, and fits the structure's
 * centre (plain or beam-aware circle fit, rc_centring.h) when all three have an echo.  Returns
 * RC_OK. */
int rc_node_ranges_in(rc_node_t *node, const rc_io_ranges_t *in);

/* Measured leg lengths: len_um[i] is the length of leg first+i+1 between its joint centres, in
 * µm (380,000..580,000 µm for the default robot, robot leg_min_um..leg_max_um), measured at
 * t_ms.  count legs from leg first+1, first + count <= RC_LEGS (else RC_ERR_ARG, nothing
 * taken).  The gait (node 1) starts from the measured legs once every leg has been given at
 * least once; node 2 drives no legs and keeps what it is given unused.  Returns RC_OK. */
int rc_node_legs_in(rc_node_t *node, uint8_t first, uint8_t count, const int32_t *len_um,
                    uint32_t t_ms);

/* The clamp's switches.  Both end switches at once is impossible (RC_ERR_RANGE, nothing taken).
 * Closed with every pad in contact is CLOSED_CONFIRMED, closed with a pad not in contact a clamp
 * FAULT, open is OPEN, neither OPENING or CLOSING after the drive.  Returns RC_OK. */
int rc_node_clamp_in(rc_node_t *node, const rc_io_clamp_in_t *in);

/* ---------------------------------------------------------------- the clock */

/* Simulated clock (rc_node_init with sim_clock = true): the time is now_ms; run one control
 * step (outputs, the control loop's frames) and the node's periodic frames (heartbeat, status)
 * that are due.  Called once per simulator tick, after the tick's inputs; the port answers the
 * simulator itself when it returns. */
void rc_node_control_step(rc_node_t *node, uint32_t now_ms);

/* Wall clock (sim_clock = false): advance to now_ms and do what is due — a control step every
 * control_period_ms (parameter), the periodic frames.  Called every pass of the main loop, at
 * least once per control period.  Does nothing on a simulated-clock node. */
void rc_node_step(rc_node_t *node, uint32_t now_ms);

/* ---------------------------------------------------------------- outputs out of the core */

/* What to drive, handed to the port once per control step. */
typedef struct {
    /* Leg setpoints (node 1): leg_set_um[i] is the commanded length of leg i+1 between its
     * joint centres, in µm; within the robot's stroke (leg_min_um..leg_max_um) whenever the
     * gait moves, the measured lengths while it holds.  The drive moves each leg toward its
     * setpoint at up to the robot's leg speed; the core interpolates, so successive setpoints
     * are at most one control period's travel apart.  NULL on node 2 (it drives no legs).
     * Valid during the call only. */
    const int32_t *leg_set_um;
    /* The leg drives may move (node 1): false holds every leg where it is (before the legs have
     * been measured, and on node 2). */
    bool legs_enable;
    /* The clamp drive: true releases (powers the press open), false closes it (unpowered: the
     * springs apply it).  True only while the other ring is confirmed clamped (the interlock,
     * rc_ring.h). */
    bool release;
} rc_io_out_t;

/* The port's side: the output hook, given to rc_node_init beside the HAL.  out may be NULL (a
 * port that drives nothing, e.g. a console-only image). */
typedef struct {
    void *ctx; /* handed to out */
    void (*out)(void *ctx, const rc_io_out_t *out);
} rc_io_port_t;

#endif
