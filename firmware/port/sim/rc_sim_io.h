/* ringclimb ports — the HIL simulation's I/O: the node's sensors, legs, clamp and clock as the
 * plant simulator's frames in the simulation range of the bus (0x700-0x7EF, protocol/README.md),
 * one implementation of the core's I/O interface (firmware/src/rc_io.h).  Shared by the ports
 * that run against the simulator: the POSIX process (`ringfw`) and the Cortex-M4 images.
 *
 *   SimUltrasonic_Nn  -> rc_node_ranges_in   (the three readings and echoes, at the node's time)
 *   SimLegPos123_N1,
 *   SimLegPos456_N1   -> rc_node_legs_in     (node 1; 10 µm steps to µm)
 *   SimClampIn_Nn     -> rc_node_clamp_in
 *   SimTick           -> rc_node_control_step(time), then SimStepDone_Nn (simulated clock only;
 *                        a wall-clock node leaves SimTick to rc_node_rx, which ignores it)
 *   rc_io_port_t.out  -> SimLegSet123_N1, SimLegSet456_N1 (node 1), SimClampOut_Nn, each
 *                        E2E-protected with its own alive counter
 *
 * The frames go in and out over the node's bus (rc_bus.h) like any other: they count in the
 * node's rx_frames and tx_frames, and a malformed one (DLC, both end switches) is rejected there
 * with its identifier.  Every other frame goes to rc_node_rx.
 *
 * Wiring (one adapter per node):
 *     rc_sim_io_t sim;  rc_node_t node;
 *     const rc_io_port_t io = {&sim, rc_sim_io_out};
 *     rc_node_init(&node, id, sim_clock, &hal, &io);
 *     rc_sim_io_init(&sim, &node);
 *     ...  for each received frame:  rc_sim_io_rx(&sim, id, data, len);
 */
#ifndef RC_SIM_IO_H
#define RC_SIM_IO_H

#include "rc_node.h"

typedef struct {
    rc_node_t *node;
    rc_e2e_tx_t tx_clamp_out;
    rc_e2e_tx_t tx_legs123;
    rc_e2e_tx_t tx_legs456;
} rc_sim_io_t;

void rc_sim_io_init(rc_sim_io_t *sim, rc_node_t *node);

/* A frame received from the bus: the simulation I/O of this node to the node's I/O inputs and
 * clock, every other frame to rc_node_rx. */
void rc_sim_io_rx(rc_sim_io_t *sim, uint32_t id, const uint8_t *data, uint8_t len);

/* The output hook (rc_io_port_t.out, ctx = the adapter): the outputs as sim frames. */
void rc_sim_io_out(void *ctx, const rc_io_out_t *out);

#endif
