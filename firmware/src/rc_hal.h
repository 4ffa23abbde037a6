/* ringclimb firmware core — the hardware abstraction a port provides for the CAN bus and the
 * parameter storage.  (The ring's sensors, legs and clamp have an interface of their own,
 * rc_io.h.)
 *
 * The port fills one rc_hal_t and hands it to rc_node_init; the node keeps the pointer, so the
 * table lives as long as the node.  Every callback is called from the node's calls only (the
 * port's main loop), never from an interrupt, and must not call back into the node.
 */
#ifndef RC_HAL_H
#define RC_HAL_H

#include "rc_params.h"

typedef struct {
    void *ctx; /* handed to every callback */
    /* Send one classic CAN frame (11-bit id, len 0..8 bytes); NULL when the node has no bus.
     * Returns 0 when the frame was queued for transmission, negative when it was not. */
    int (*can_send)(void *ctx, uint32_t id, const uint8_t *data, uint8_t len);
    /* Persist the parameter set before it takes effect; NULL when there is no storage.
     * Returns 0 when the set is stored, negative when the stored set is still the old one. */
    int (*params_store)(void *ctx, const rc_params_t *params);
} rc_hal_t;

#endif
