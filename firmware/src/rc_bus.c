/* ringclimb firmware core — a node's CAN link (see rc_bus.h). */
#include "rc_bus.h"

void rc_bus_init(rc_bus_t *bus, const rc_hal_t *hal)
{
    *bus = (rc_bus_t){.hal = hal, .last_reject = RC_REJ_NONE}; /* the counters at zero */
}

bool rc_bus_rx(rc_bus_t *bus, uint32_t id, uint8_t len)
{
    if (len > 8u) {
        rc_bus_reject(bus, id, RC_REJ_LENGTH);
        return false;
    }
    bus->rx_frames++;
    return true;
}

void rc_bus_reject(rc_bus_t *bus, uint32_t id, rc_reject_t why)
{
    bus->rx_rejected++;
    bus->last_reject = why;
    bus->last_reject_id = id;
}

void rc_bus_send(rc_bus_t *bus, uint32_t id, const uint8_t *data, int len)
{
    if (len < 0) {
        bus->tx_errors++;
        return;
    }
    if (bus->hal == NULL || bus->hal->can_send == NULL) {
        return;
    }
    if (bus->hal->can_send(bus->hal->ctx, id, data, (uint8_t)len) == 0) {
        bus->tx_frames++;
    } else {
        bus->tx_errors++;
    }
}

void rc_bus_send_e2e(rc_bus_t *bus, uint32_t id, uint8_t data_id, rc_e2e_tx_t *tx,
                     uint8_t *data, int len)
{
    if (len < 0 || rc_e2e_tx_protect(tx, data_id, data, (uint8_t)len) != RC_E2E_OK) {
        len = -1;
    }
    rc_bus_send(bus, id, data, len);
}
