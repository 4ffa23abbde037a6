/**
 * @file ringclimb_e2e_ids.h
 *
 * @brief E2E parameters of the safety-relevant messages, generated from protocol/ringclimb.dbc by protocol/generate.py (cantools); do not edit.
 *
 * For each protected message: the data id that starts its CRC, its DBC length (a
 * received frame of any other length is rejected) and the largest accepted counter
 * step. Byte 0 is the CRC, bits 0..3 of byte 1 the alive counter (see rc_e2e.h).
 */

#ifndef RINGCLIMB_E2E_IDS_H
#define RINGCLIMB_E2E_IDS_H

#include <stdbool.h>
#include <stdint.h>

#define RINGCLIMB_PROTOCOL_VERSION (1u)
#define RINGCLIMB_E2E_CRC_BYTE (0u)
#define RINGCLIMB_E2E_COUNTER_BYTE (1u)
#define RINGCLIMB_E2E_MESSAGE_COUNT (11u)

#define RINGCLIMB_HOST_COMMAND_E2E_DATA_ID (0x10u)
#define RINGCLIMB_HOST_COMMAND_E2E_MAX_DELTA (2u)
#define RINGCLIMB_CLAMP_REQUEST_N1_E2E_DATA_ID (0x21u)
#define RINGCLIMB_CLAMP_REQUEST_N1_E2E_MAX_DELTA (2u)
#define RINGCLIMB_CLAMP_REQUEST_N2_E2E_DATA_ID (0x22u)
#define RINGCLIMB_CLAMP_REQUEST_N2_E2E_MAX_DELTA (2u)
#define RINGCLIMB_CLAMP_STATE_N1_E2E_DATA_ID (0x31u)
#define RINGCLIMB_CLAMP_STATE_N1_E2E_MAX_DELTA (2u)
#define RINGCLIMB_CLAMP_STATE_N2_E2E_DATA_ID (0x32u)
#define RINGCLIMB_CLAMP_STATE_N2_E2E_MAX_DELTA (2u)
#define RINGCLIMB_COMMAND_ACK_N1_E2E_DATA_ID (0x41u)
#define RINGCLIMB_COMMAND_ACK_N1_E2E_MAX_DELTA (2u)
#define RINGCLIMB_COMMAND_ACK_N2_E2E_DATA_ID (0x42u)
#define RINGCLIMB_COMMAND_ACK_N2_E2E_MAX_DELTA (2u)
#define RINGCLIMB_SIM_LEG_SET123_N1_E2E_DATA_ID (0x61u)
#define RINGCLIMB_SIM_LEG_SET123_N1_E2E_MAX_DELTA (2u)
#define RINGCLIMB_SIM_LEG_SET456_N1_E2E_DATA_ID (0x62u)
#define RINGCLIMB_SIM_LEG_SET456_N1_E2E_MAX_DELTA (2u)
#define RINGCLIMB_SIM_CLAMP_OUT_N1_E2E_DATA_ID (0x51u)
#define RINGCLIMB_SIM_CLAMP_OUT_N1_E2E_MAX_DELTA (2u)
#define RINGCLIMB_SIM_CLAMP_OUT_N2_E2E_DATA_ID (0x52u)
#define RINGCLIMB_SIM_CLAMP_OUT_N2_E2E_MAX_DELTA (2u)

/* X(name, frame_id, data_id, length, max_delta) for every protected message. */
#define RINGCLIMB_E2E_MESSAGES(X) \
    X(host_command, 0x010u, 0x10u, 8u, 2u) \
    X(clamp_request_n1, 0x021u, 0x21u, 3u, 2u) \
    X(clamp_request_n2, 0x022u, 0x22u, 3u, 2u) \
    X(clamp_state_n1, 0x031u, 0x31u, 6u, 2u) \
    X(clamp_state_n2, 0x032u, 0x32u, 6u, 2u) \
    X(command_ack_n1, 0x041u, 0x41u, 8u, 2u) \
    X(command_ack_n2, 0x042u, 0x42u, 8u, 2u) \
    X(sim_leg_set123_n1, 0x700u, 0x61u, 8u, 2u) \
    X(sim_leg_set456_n1, 0x701u, 0x62u, 8u, 2u) \
    X(sim_clamp_out_n1, 0x711u, 0x51u, 3u, 2u) \
    X(sim_clamp_out_n2, 0x712u, 0x52u, 3u, 2u) \

/** E2E parameters of one protected message. */
typedef struct {
    uint16_t frame_id;
    uint8_t data_id;
    uint8_t length;
    uint8_t max_delta;
} ringclimb_e2e_info_t;

/**
 * Look up the E2E parameters of a standard frame id.
 *
 * @return true and fills *info_p when frame_id is a protected message, false otherwise.
 */
static inline bool ringclimb_e2e_lookup(uint32_t frame_id, ringclimb_e2e_info_t *info_p)
{
    switch (frame_id) {
    case 0x010u:
        info_p->frame_id = 0x010u;
        info_p->data_id = 0x10u;
        info_p->length = 8u;
        info_p->max_delta = 2u;
        return true;
    case 0x021u:
        info_p->frame_id = 0x021u;
        info_p->data_id = 0x21u;
        info_p->length = 3u;
        info_p->max_delta = 2u;
        return true;
    case 0x022u:
        info_p->frame_id = 0x022u;
        info_p->data_id = 0x22u;
        info_p->length = 3u;
        info_p->max_delta = 2u;
        return true;
    case 0x031u:
        info_p->frame_id = 0x031u;
        info_p->data_id = 0x31u;
        info_p->length = 6u;
        info_p->max_delta = 2u;
        return true;
    case 0x032u:
        info_p->frame_id = 0x032u;
        info_p->data_id = 0x32u;
        info_p->length = 6u;
        info_p->max_delta = 2u;
        return true;
    case 0x041u:
        info_p->frame_id = 0x041u;
        info_p->data_id = 0x41u;
        info_p->length = 8u;
        info_p->max_delta = 2u;
        return true;
    case 0x042u:
        info_p->frame_id = 0x042u;
        info_p->data_id = 0x42u;
        info_p->length = 8u;
        info_p->max_delta = 2u;
        return true;
    case 0x700u:
        info_p->frame_id = 0x700u;
        info_p->data_id = 0x61u;
        info_p->length = 8u;
        info_p->max_delta = 2u;
        return true;
    case 0x701u:
        info_p->frame_id = 0x701u;
        info_p->data_id = 0x62u;
        info_p->length = 8u;
        info_p->max_delta = 2u;
        return true;
    case 0x711u:
        info_p->frame_id = 0x711u;
        info_p->data_id = 0x51u;
        info_p->length = 3u;
        info_p->max_delta = 2u;
        return true;
    case 0x712u:
        info_p->frame_id = 0x712u;
        info_p->data_id = 0x52u;
        info_p->length = 3u;
        info_p->max_delta = 2u;
        return true;
    default:
        return false;
    }
}

#endif /* RINGCLIMB_E2E_IDS_H */
