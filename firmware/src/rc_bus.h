/* ringclimb firmware core — a node's CAN link: frames out through the HAL (rc_hal.h), and the
 * counters the node reports in its Status frames and the console's `status` for what it
 * received, rejected and sent.
 *
 * Everything that takes frames from the bus counts them here first (rc_bus_rx); a frame that
 * fails a check is recorded with rc_bus_reject (reason and identifier) and changes nothing else.
 */
#ifndef RC_BUS_H
#define RC_BUS_H

#include "rc_e2e.h"
#include "rc_hal.h"
#include "rc_proto.h"

/* Node-specific messages are laid out identically for both nodes; node 2's identifiers and E2E
 * data ids are node 1's plus one. */
#define RC_NODE_ID(base_n1, node) ((uint32_t)(base_n1) + (uint32_t)(node) - 1u)

typedef struct {
    const rc_hal_t *hal;
    uint32_t rx_frames;      /* frames received with a DLC of 0..8, whoever they were for */
    uint32_t rx_rejected;    /* of those and of the longer ones: frames refused */
    rc_reject_t last_reject; /* the last refusal: why */
    uint32_t last_reject_id; /* and which identifier */
    uint32_t tx_frames;      /* frames the HAL took */
    uint32_t tx_errors;      /* frames not packed or not taken */
} rc_bus_t;

void rc_bus_init(rc_bus_t *bus, const rc_hal_t *hal);

/* Take a received frame: a DLC above 8 is rejected (RC_REJ_LENGTH, false); any other is
 * counted in rx_frames (true). */
bool rc_bus_rx(rc_bus_t *bus, uint32_t id, uint8_t len);

/* Count a rejected received frame and record why. */
void rc_bus_reject(rc_bus_t *bus, uint32_t id, rc_reject_t why);

/* Send one frame through the HAL (len < 0: a packing error, counted as a transmit error). */
void rc_bus_send(rc_bus_t *bus, uint32_t id, const uint8_t *data, int len);

/* Send a packed frame of len bytes (< 0: a packing error) with its E2E protection: the alive
 * counter of tx and the CRC over data_id (rc_e2e.h) written into data first. */
void rc_bus_send_e2e(rc_bus_t *bus, uint32_t id, uint8_t data_id, rc_e2e_tx_t *tx,
                     uint8_t *data, int len);

#endif
