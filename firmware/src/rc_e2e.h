/* ringclimb firmware core — end-to-end (E2E) protection of the safety-relevant CAN frames.
 *
 * Definition (protocol/README.md; protocol/e2e.py is the Python twin and the tests check both
 * agree):
 *   - byte 0 of the payload is the CRC, bits 0..3 of byte 1 the 4-bit alive counter;
 *   - CRC = CRC-8/AUTOSAR (poly 0x2F, init 0xFF, xorout 0xFF, not reflected, check 0xDF over
 *     "123456789") over [data_id, 0x00, payload[1], ..., payload[len-1]] — the message's data id
 *     (DBC attribute E2EDataId, see firmware/gen/ringclimb_e2e_ids.h) and the payload with the
 *     CRC byte counted as zero;
 *   - a received frame must have exactly the DBC length;
 *   - the counter steps by 1 (mod 16) per transmission; a receiver accepts steps 1..max_delta,
 *     rejects 0 (repeated) and larger steps (wrong sequence: rejected, but taken as the new
 *     reference so the next in-sequence frame is accepted). The first frame after init/reset is
 *     accepted with rx->fresh still false; frames failing length or CRC never change the state.
 *
 * No globals, no libc: every state lives in caller-owned structs.
 */
#ifndef RC_E2E_H
#define RC_E2E_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define RC_E2E_CRC_BYTE 0u
#define RC_E2E_COUNTER_BYTE 1u
#define RC_E2E_COUNTER_MASK 0x0Fu
#define RC_E2E_MIN_LEN 2u  /* CRC and counter */
#define RC_E2E_MAX_LEN 8u  /* classic CAN */
#define RC_E2E_MAX_DELTA_LIMIT 14u

/* Return codes: 0 or one of these. */
enum {
    RC_E2E_OK = 0,
    RC_E2E_ERR_ARG = -30,      /* null pointer, data id 0, max_delta outside 1..14 */
    RC_E2E_ERR_LEN = -31,      /* payload length outside 2..8 or not the expected length */
    RC_E2E_ERR_CRC = -32,      /* CRC mismatch */
    RC_E2E_ERR_REPEATED = -33, /* counter did not move */
    RC_E2E_ERR_SEQUENCE = -34, /* counter moved by more than max_delta */
};

/* Receive-side freshness state of one message from one sender. */
typedef struct {
    uint8_t last_counter; /* counter of the last CRC-valid frame */
    uint8_t max_delta;    /* largest accepted counter step, 1..14 */
    bool synced;          /* a reference counter is held */
    bool fresh;           /* the last accepted frame moved the counter by 1..max_delta */
} rc_e2e_rx_t;

/* Transmit-side counter of one message. */
typedef struct {
    uint8_t counter; /* counter of the next frame */
} rc_e2e_tx_t;

/* Plain CRC-8/AUTOSAR of len bytes (len may be 0). */
uint8_t rc_e2e_crc8(const uint8_t *data, size_t len);

/* The E2E CRC of a payload for data_id (payload[0] counted as zero); 0 if arguments invalid. */
uint8_t rc_e2e_crc(uint8_t data_id, const uint8_t *payload, uint8_t len);

/* Write counter (low nibble of byte 1, high nibble kept) and then the CRC into byte 0. */
int rc_e2e_protect(uint8_t data_id, uint8_t *payload, uint8_t len, uint8_t counter);

/* Stateless check: length == expected_len (2..8) and CRC. */
int rc_e2e_check(uint8_t data_id, const uint8_t *payload, uint8_t len, uint8_t expected_len);

/* The alive counter of a payload (len must be >= 2; 0 for a null pointer). */
uint8_t rc_e2e_counter(const uint8_t *payload);

/* Freshness state. */
int rc_e2e_rx_init(rc_e2e_rx_t *rx, uint8_t max_delta);
void rc_e2e_rx_reset(rc_e2e_rx_t *rx);
/* Judge a counter value against the state and update it (no CRC involved). */
int rc_e2e_rx_counter(rc_e2e_rx_t *rx, uint8_t counter);
/* Full receive check: length, CRC, then counter freshness. */
int rc_e2e_rx_check(rc_e2e_rx_t *rx, uint8_t data_id, const uint8_t *payload, uint8_t len,
                    uint8_t expected_len);

/* Transmit: protect with the tx counter, then advance it (mod 16). */
void rc_e2e_tx_init(rc_e2e_tx_t *tx);
int rc_e2e_tx_protect(rc_e2e_tx_t *tx, uint8_t data_id, uint8_t *payload, uint8_t len);

#endif
