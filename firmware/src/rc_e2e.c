/* ringclimb firmware core — end-to-end protection (see rc_e2e.h for the definition). */
#include "rc_e2e.h"

#define RC_E2E_POLY 0x2Fu
#define RC_E2E_INIT 0xFFu
#define RC_E2E_XOROUT 0xFFu

/* One byte through the CRC register, MSB first (bitwise: 8 bounded steps, no table). */
static uint8_t crc8_step(uint8_t reg, uint8_t byte)
{
    uint8_t r = (uint8_t)(reg ^ byte);
    unsigned bit;

    for (bit = 0u; bit < 8u; bit++) {
        if ((r & 0x80u) != 0u) {
            r = (uint8_t)((uint8_t)(r << 1) ^ RC_E2E_POLY);
        } else {
            r = (uint8_t)(r << 1);
        }
    }
    return r;
}

uint8_t rc_e2e_crc8(const uint8_t *data, size_t len)
{
    uint8_t reg = RC_E2E_INIT;
    size_t i;

    if (data == NULL) {
        len = 0u;
    }
    for (i = 0u; i < len; i++) {
        reg = crc8_step(reg, data[i]);
    }
    return (uint8_t)(reg ^ RC_E2E_XOROUT);
}

static bool len_ok(uint8_t len)
{
    return len >= RC_E2E_MIN_LEN && len <= RC_E2E_MAX_LEN;
}

uint8_t rc_e2e_crc(uint8_t data_id, const uint8_t *payload, uint8_t len)
{
    uint8_t reg = RC_E2E_INIT;
    uint8_t i;

    if (payload == NULL || !len_ok(len)) {
        return 0u;
    }
    reg = crc8_step(reg, data_id);
    reg = crc8_step(reg, 0u); /* the CRC byte itself counts as zero */
    for (i = 1u; i < len; i++) {
        reg = crc8_step(reg, payload[i]);
    }
    return (uint8_t)(reg ^ RC_E2E_XOROUT);
}

int rc_e2e_protect(uint8_t data_id, uint8_t *payload, uint8_t len, uint8_t counter)
{
    if (payload == NULL || data_id == 0u) {
        return RC_E2E_ERR_ARG;
    }
    if (!len_ok(len)) {
        return RC_E2E_ERR_LEN;
    }
    payload[RC_E2E_COUNTER_BYTE] = (uint8_t)((payload[RC_E2E_COUNTER_BYTE] & 0xF0u) |
                                             (counter & RC_E2E_COUNTER_MASK));
    payload[RC_E2E_CRC_BYTE] = rc_e2e_crc(data_id, payload, len);
    return RC_E2E_OK;
}

int rc_e2e_check(uint8_t data_id, const uint8_t *payload, uint8_t len, uint8_t expected_len)
{
    if (payload == NULL || data_id == 0u || !len_ok(expected_len)) {
        return RC_E2E_ERR_ARG;
    }
    if (len != expected_len) {
        return RC_E2E_ERR_LEN;
    }
    if (payload[RC_E2E_CRC_BYTE] != rc_e2e_crc(data_id, payload, len)) {
        return RC_E2E_ERR_CRC;
    }
    return RC_E2E_OK;
}

uint8_t rc_e2e_counter(const uint8_t *payload)
{
    if (payload == NULL) {
        return 0u;
    }
    return (uint8_t)(payload[RC_E2E_COUNTER_BYTE] & RC_E2E_COUNTER_MASK);
}

int rc_e2e_rx_init(rc_e2e_rx_t *rx, uint8_t max_delta)
{
    if (rx == NULL || max_delta < 1u || max_delta > RC_E2E_MAX_DELTA_LIMIT) {
        return RC_E2E_ERR_ARG;
    }
    rx->last_counter = 0u;
    rx->max_delta = max_delta;
    rx->synced = false;
    rx->fresh = false;
    return RC_E2E_OK;
}

void rc_e2e_rx_reset(rc_e2e_rx_t *rx)
{
    if (rx != NULL) {
        rx->synced = false;
        rx->fresh = false;
    }
}

int rc_e2e_rx_counter(rc_e2e_rx_t *rx, uint8_t counter)
{
    uint8_t delta;

    if (rx == NULL || rx->max_delta < 1u || rx->max_delta > RC_E2E_MAX_DELTA_LIMIT) {
        return RC_E2E_ERR_ARG;
    }
    counter = (uint8_t)(counter & RC_E2E_COUNTER_MASK);
    if (!rx->synced) {
        rx->last_counter = counter;
        rx->synced = true;
        rx->fresh = false;
        return RC_E2E_OK;
    }
    delta = (uint8_t)((uint8_t)(counter - rx->last_counter) & RC_E2E_COUNTER_MASK);
    if (delta == 0u) {
        return RC_E2E_ERR_REPEATED;
    }
    rx->last_counter = counter;
    if (delta > rx->max_delta) {
        rx->fresh = false;
        return RC_E2E_ERR_SEQUENCE;
    }
    rx->fresh = true;
    return RC_E2E_OK;
}

int rc_e2e_rx_check(rc_e2e_rx_t *rx, uint8_t data_id, const uint8_t *payload, uint8_t len,
                    uint8_t expected_len)
{
    int rc;

    if (rx == NULL) {
        return RC_E2E_ERR_ARG;
    }
    rc = rc_e2e_check(data_id, payload, len, expected_len);
    if (rc != RC_E2E_OK) {
        return rc;
    }
    return rc_e2e_rx_counter(rx, rc_e2e_counter(payload));
}

void rc_e2e_tx_init(rc_e2e_tx_t *tx)
{
    if (tx != NULL) {
        tx->counter = 0u;
    }
}

int rc_e2e_tx_protect(rc_e2e_tx_t *tx, uint8_t data_id, uint8_t *payload, uint8_t len)
{
    int rc;

    if (tx == NULL) {
        return RC_E2E_ERR_ARG;
    }
    rc = rc_e2e_protect(data_id, payload, len, tx->counter);
    if (rc == RC_E2E_OK) {
        tx->counter = (uint8_t)((tx->counter + 1u) & RC_E2E_COUNTER_MASK);
    }
    return rc;
}
