/* ringclimb firmware core — a node's control loop: the sensors, legs and clamp it serves, the
 * clamp interlock between the two nodes, the gait (node 1), and the per-interval telemetry.
 * Called from rc_node (frames in, control steps); not used on its own. */
#ifndef RC_RING_H
#define RC_RING_H

#include "rc_node.h"

void rc_ring_init(rc_node_t *node);

/* Handle a frame of the control loop; false if the id is not one of them. */
bool rc_ring_rx(rc_node_t *node, uint32_t can_id, const uint8_t *data, uint8_t len);

/* One control period: decide and send the outputs. */
void rc_ring_control(rc_node_t *node);

#endif
