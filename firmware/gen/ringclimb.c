/**
 * @file ringclimb.c
 *
 * @brief This source file generated from protocol/ringclimb.dbc by protocol/generate.py (cantools); do not edit
 *
 * @copyright Copyright (c) 2018-2019 Erik Moqvist
 *
 * @par License
 * The MIT License (MIT)
 *
 * Permission is hereby granted, free of charge, to any person
 * obtaining a copy of this software and associated documentation
 * files (the "Software"), to deal in the Software without
 * restriction, including without limitation the rights to use, copy,
 * modify, merge, publish, distribute, sublicense, and/or sell copies
 * of the Software, and to permit persons to whom the Software is
 * furnished to do so, subject to the following conditions:
 *
 * The above copyright notice and this permission notice shall be
 * included in all copies or substantial portions of the Software.
 *
 * THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND,
 * EXPRESS OR IMPLIED, INCLUDING BUT NOT LIMITED TO THE WARRANTIES OF
 * MERCHANTABILITY, FITNESS FOR A PARTICULAR PURPOSE AND
 * NONINFRINGEMENT. IN NO EVENT SHALL THE AUTHORS OR COPYRIGHT HOLDERS
 * BE LIABLE FOR ANY CLAIM, DAMAGES OR OTHER LIABILITY, WHETHER IN AN
 * ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM, OUT OF OR IN
 * CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE
 * SOFTWARE.
 */

#include "ringclimb.h"

/* Added by protocol/generate.py: the freestanding core has no <string.h>. */
static void ringclimb_zero(void *dst_p, size_t size)
{
    uint8_t *p = (uint8_t *)dst_p;
    size_t i;

    for (i = 0u; i < size; i++) {
        p[i] = 0u;
    }
}

static inline uint8_t pack_left_shift_u8(
    uint8_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint8_t)((uint8_t)(value << shift) & mask);
}

static inline uint8_t pack_left_shift_u16(
    uint16_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint8_t)((uint8_t)(value << shift) & mask);
}

static inline uint8_t pack_left_shift_u32(
    uint32_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint8_t)((uint8_t)(value << shift) & mask);
}

static inline uint8_t pack_right_shift_u16(
    uint16_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint8_t)((uint8_t)(value >> shift) & mask);
}

static inline uint8_t pack_right_shift_u32(
    uint32_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint8_t)((uint8_t)(value >> shift) & mask);
}

static inline uint16_t unpack_left_shift_u16(
    uint8_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint16_t)((uint16_t)(value & mask) << shift);
}

static inline uint32_t unpack_left_shift_u32(
    uint8_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint32_t)((uint32_t)(value & mask) << shift);
}

static inline uint8_t unpack_right_shift_u8(
    uint8_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint8_t)((uint8_t)(value & mask) >> shift);
}

static inline uint16_t unpack_right_shift_u16(
    uint8_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint16_t)((uint16_t)(value & mask) >> shift);
}

static inline uint32_t unpack_right_shift_u32(
    uint8_t value,
    uint8_t shift,
    uint8_t mask)
{
    return (uint32_t)((uint32_t)(value & mask) >> shift);
}

int ringclimb_host_command_pack(
    uint8_t *dst_p,
    const struct ringclimb_host_command_t *src_p,
    size_t size)
{
    uint32_t arg;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->target, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u8(src_p->command, 0u, 0xffu);
    dst_p[3] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);
    arg = (uint32_t)src_p->arg;
    dst_p[4] |= pack_left_shift_u32(arg, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(arg, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(arg, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(arg, 24u, 0xffu);

    return (8);
}

int ringclimb_host_command_unpack(
    struct ringclimb_host_command_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t arg;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->target = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->command = unpack_right_shift_u8(src_p[2], 0u, 0xffu);
    dst_p->seq = unpack_right_shift_u8(src_p[3], 0u, 0xffu);
    arg = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    arg |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    arg |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    arg |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);
    dst_p->arg = (int32_t)arg;

    return (0);
}

int ringclimb_host_command_init(struct ringclimb_host_command_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_host_command_t));

    return 0;
}

bool ringclimb_host_command_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_host_command_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_host_command_target_is_in_range(uint8_t value)
{
    return ((value >= 1u) && (value <= 15u));
}

bool ringclimb_host_command_command_is_in_range(uint8_t value)
{
    return ((value >= 1u) && (value <= 7u));
}

bool ringclimb_host_command_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_host_command_arg_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_clamp_request_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_clamp_request_n1_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 3);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->request, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);

    return (3);
}

int ringclimb_clamp_request_n1_unpack(
    struct ringclimb_clamp_request_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->request = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->seq = unpack_right_shift_u8(src_p[2], 0u, 0xffu);

    return (0);
}

int ringclimb_clamp_request_n1_init(struct ringclimb_clamp_request_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_clamp_request_n1_t));

    return 0;
}

bool ringclimb_clamp_request_n1_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_clamp_request_n1_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_clamp_request_n1_request_is_in_range(uint8_t value)
{
    return (value <= 2u);
}

bool ringclimb_clamp_request_n1_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_clamp_request_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_clamp_request_n2_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 3);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->request, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);

    return (3);
}

int ringclimb_clamp_request_n2_unpack(
    struct ringclimb_clamp_request_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->request = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->seq = unpack_right_shift_u8(src_p[2], 0u, 0xffu);

    return (0);
}

int ringclimb_clamp_request_n2_init(struct ringclimb_clamp_request_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_clamp_request_n2_t));

    return 0;
}

bool ringclimb_clamp_request_n2_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_clamp_request_n2_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_clamp_request_n2_request_is_in_range(uint8_t value)
{
    return (value <= 2u);
}

bool ringclimb_clamp_request_n2_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_clamp_state_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_clamp_state_n1_t *src_p,
    size_t size)
{
    if (size < 6u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 6);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->state, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u8(src_p->pad_contact, 0u, 0x07u);
    dst_p[2] |= pack_left_shift_u8(src_p->closed_sw, 3u, 0x08u);
    dst_p[2] |= pack_left_shift_u8(src_p->open_sw, 4u, 0x10u);
    dst_p[2] |= pack_left_shift_u8(src_p->release, 5u, 0x20u);
    dst_p[3] |= pack_left_shift_u8(src_p->req_seq, 0u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->time_in_state_ms, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->time_in_state_ms, 8u, 0xffu);

    return (6);
}

int ringclimb_clamp_state_n1_unpack(
    struct ringclimb_clamp_state_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 6u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->state = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->pad_contact = unpack_right_shift_u8(src_p[2], 0u, 0x07u);
    dst_p->closed_sw = unpack_right_shift_u8(src_p[2], 3u, 0x08u);
    dst_p->open_sw = unpack_right_shift_u8(src_p[2], 4u, 0x10u);
    dst_p->release = unpack_right_shift_u8(src_p[2], 5u, 0x20u);
    dst_p->req_seq = unpack_right_shift_u8(src_p[3], 0u, 0xffu);
    dst_p->time_in_state_ms = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->time_in_state_ms |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);

    return (0);
}

int ringclimb_clamp_state_n1_init(struct ringclimb_clamp_state_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_clamp_state_n1_t));

    return 0;
}

bool ringclimb_clamp_state_n1_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_clamp_state_n1_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_clamp_state_n1_state_is_in_range(uint8_t value)
{
    return (value <= 5u);
}

bool ringclimb_clamp_state_n1_pad_contact_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_clamp_state_n1_closed_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_clamp_state_n1_open_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_clamp_state_n1_release_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_clamp_state_n1_req_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_clamp_state_n1_time_in_state_ms_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

int ringclimb_clamp_state_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_clamp_state_n2_t *src_p,
    size_t size)
{
    if (size < 6u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 6);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->state, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u8(src_p->pad_contact, 0u, 0x07u);
    dst_p[2] |= pack_left_shift_u8(src_p->closed_sw, 3u, 0x08u);
    dst_p[2] |= pack_left_shift_u8(src_p->open_sw, 4u, 0x10u);
    dst_p[2] |= pack_left_shift_u8(src_p->release, 5u, 0x20u);
    dst_p[3] |= pack_left_shift_u8(src_p->req_seq, 0u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->time_in_state_ms, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->time_in_state_ms, 8u, 0xffu);

    return (6);
}

int ringclimb_clamp_state_n2_unpack(
    struct ringclimb_clamp_state_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 6u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->state = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->pad_contact = unpack_right_shift_u8(src_p[2], 0u, 0x07u);
    dst_p->closed_sw = unpack_right_shift_u8(src_p[2], 3u, 0x08u);
    dst_p->open_sw = unpack_right_shift_u8(src_p[2], 4u, 0x10u);
    dst_p->release = unpack_right_shift_u8(src_p[2], 5u, 0x20u);
    dst_p->req_seq = unpack_right_shift_u8(src_p[3], 0u, 0xffu);
    dst_p->time_in_state_ms = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->time_in_state_ms |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);

    return (0);
}

int ringclimb_clamp_state_n2_init(struct ringclimb_clamp_state_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_clamp_state_n2_t));

    return 0;
}

bool ringclimb_clamp_state_n2_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_clamp_state_n2_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_clamp_state_n2_state_is_in_range(uint8_t value)
{
    return (value <= 5u);
}

bool ringclimb_clamp_state_n2_pad_contact_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_clamp_state_n2_closed_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_clamp_state_n2_open_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_clamp_state_n2_release_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_clamp_state_n2_req_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_clamp_state_n2_time_in_state_ms_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

int ringclimb_command_ack_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_command_ack_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->node, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);
    dst_p[3] |= pack_left_shift_u8(src_p->command, 0u, 0xffu);
    dst_p[4] |= pack_left_shift_u8(src_p->result, 0u, 0xffu);
    dst_p[5] |= pack_left_shift_u8(src_p->state, 0u, 0xffu);
    dst_p[6] |= pack_left_shift_u16(src_p->detail, 0u, 0xffu);
    dst_p[7] |= pack_right_shift_u16(src_p->detail, 8u, 0xffu);

    return (8);
}

int ringclimb_command_ack_n1_unpack(
    struct ringclimb_command_ack_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->node = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->seq = unpack_right_shift_u8(src_p[2], 0u, 0xffu);
    dst_p->command = unpack_right_shift_u8(src_p[3], 0u, 0xffu);
    dst_p->result = unpack_right_shift_u8(src_p[4], 0u, 0xffu);
    dst_p->state = unpack_right_shift_u8(src_p[5], 0u, 0xffu);
    dst_p->detail = unpack_right_shift_u16(src_p[6], 0u, 0xffu);
    dst_p->detail |= unpack_left_shift_u16(src_p[7], 8u, 0xffu);

    return (0);
}

int ringclimb_command_ack_n1_init(struct ringclimb_command_ack_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_command_ack_n1_t));

    return 0;
}

bool ringclimb_command_ack_n1_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_command_ack_n1_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_command_ack_n1_node_is_in_range(uint8_t value)
{
    return ((value >= 1u) && (value <= 2u));
}

bool ringclimb_command_ack_n1_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_command_ack_n1_command_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_command_ack_n1_result_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_command_ack_n1_state_is_in_range(uint8_t value)
{
    return (value <= 9u);
}

bool ringclimb_command_ack_n1_detail_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

int ringclimb_command_ack_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_command_ack_n2_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->node, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);
    dst_p[3] |= pack_left_shift_u8(src_p->command, 0u, 0xffu);
    dst_p[4] |= pack_left_shift_u8(src_p->result, 0u, 0xffu);
    dst_p[5] |= pack_left_shift_u8(src_p->state, 0u, 0xffu);
    dst_p[6] |= pack_left_shift_u16(src_p->detail, 0u, 0xffu);
    dst_p[7] |= pack_right_shift_u16(src_p->detail, 8u, 0xffu);

    return (8);
}

int ringclimb_command_ack_n2_unpack(
    struct ringclimb_command_ack_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->node = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->seq = unpack_right_shift_u8(src_p[2], 0u, 0xffu);
    dst_p->command = unpack_right_shift_u8(src_p[3], 0u, 0xffu);
    dst_p->result = unpack_right_shift_u8(src_p[4], 0u, 0xffu);
    dst_p->state = unpack_right_shift_u8(src_p[5], 0u, 0xffu);
    dst_p->detail = unpack_right_shift_u16(src_p[6], 0u, 0xffu);
    dst_p->detail |= unpack_left_shift_u16(src_p[7], 8u, 0xffu);

    return (0);
}

int ringclimb_command_ack_n2_init(struct ringclimb_command_ack_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_command_ack_n2_t));

    return 0;
}

bool ringclimb_command_ack_n2_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_command_ack_n2_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_command_ack_n2_node_is_in_range(uint8_t value)
{
    return ((value >= 1u) && (value <= 2u));
}

bool ringclimb_command_ack_n2_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_command_ack_n2_command_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_command_ack_n2_result_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_command_ack_n2_state_is_in_range(uint8_t value)
{
    return (value <= 9u);
}

bool ringclimb_command_ack_n2_detail_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

int ringclimb_fault_report_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_fault_report_n1_t *src_p,
    size_t size)
{
    uint32_t detail;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->node, 0u, 0x0fu);
    dst_p[0] |= pack_left_shift_u8(src_p->active, 4u, 0x10u);
    dst_p[1] |= pack_left_shift_u8(src_p->code, 0u, 0xffu);
    dst_p[2] |= pack_left_shift_u16(src_p->count, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->count, 8u, 0xffu);
    detail = (uint32_t)src_p->detail;
    dst_p[4] |= pack_left_shift_u32(detail, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(detail, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(detail, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(detail, 24u, 0xffu);

    return (8);
}

int ringclimb_fault_report_n1_unpack(
    struct ringclimb_fault_report_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t detail;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->node = unpack_right_shift_u8(src_p[0], 0u, 0x0fu);
    dst_p->active = unpack_right_shift_u8(src_p[0], 4u, 0x10u);
    dst_p->code = unpack_right_shift_u8(src_p[1], 0u, 0xffu);
    dst_p->count = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->count |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    detail = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    detail |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    detail |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    detail |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);
    dst_p->detail = (int32_t)detail;

    return (0);
}

int ringclimb_fault_report_n1_init(struct ringclimb_fault_report_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_fault_report_n1_t));

    return 0;
}

bool ringclimb_fault_report_n1_node_is_in_range(uint8_t value)
{
    return ((value >= 1u) && (value <= 2u));
}

bool ringclimb_fault_report_n1_active_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_fault_report_n1_code_is_in_range(uint8_t value)
{
    return (value <= 23u);
}

bool ringclimb_fault_report_n1_count_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_fault_report_n1_detail_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_fault_report_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_fault_report_n2_t *src_p,
    size_t size)
{
    uint32_t detail;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->node, 0u, 0x0fu);
    dst_p[0] |= pack_left_shift_u8(src_p->active, 4u, 0x10u);
    dst_p[1] |= pack_left_shift_u8(src_p->code, 0u, 0xffu);
    dst_p[2] |= pack_left_shift_u16(src_p->count, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->count, 8u, 0xffu);
    detail = (uint32_t)src_p->detail;
    dst_p[4] |= pack_left_shift_u32(detail, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(detail, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(detail, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(detail, 24u, 0xffu);

    return (8);
}

int ringclimb_fault_report_n2_unpack(
    struct ringclimb_fault_report_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t detail;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->node = unpack_right_shift_u8(src_p[0], 0u, 0x0fu);
    dst_p->active = unpack_right_shift_u8(src_p[0], 4u, 0x10u);
    dst_p->code = unpack_right_shift_u8(src_p[1], 0u, 0xffu);
    dst_p->count = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->count |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    detail = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    detail |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    detail |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    detail |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);
    dst_p->detail = (int32_t)detail;

    return (0);
}

int ringclimb_fault_report_n2_init(struct ringclimb_fault_report_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_fault_report_n2_t));

    return 0;
}

bool ringclimb_fault_report_n2_node_is_in_range(uint8_t value)
{
    return ((value >= 1u) && (value <= 2u));
}

bool ringclimb_fault_report_n2_active_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_fault_report_n2_code_is_in_range(uint8_t value)
{
    return (value <= 23u);
}

bool ringclimb_fault_report_n2_count_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_fault_report_n2_detail_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_param_request_pack(
    uint8_t *dst_p,
    const struct ringclimb_param_request_t *src_p,
    size_t size)
{
    uint32_t value;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->target, 0u, 0x0fu);
    dst_p[0] |= pack_left_shift_u8(src_p->op, 4u, 0xf0u);
    dst_p[1] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);
    dst_p[2] |= pack_left_shift_u16(src_p->param_id, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->param_id, 8u, 0xffu);
    value = (uint32_t)src_p->value;
    dst_p[4] |= pack_left_shift_u32(value, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(value, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(value, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(value, 24u, 0xffu);

    return (8);
}

int ringclimb_param_request_unpack(
    struct ringclimb_param_request_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t value;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->target = unpack_right_shift_u8(src_p[0], 0u, 0x0fu);
    dst_p->op = unpack_right_shift_u8(src_p[0], 4u, 0xf0u);
    dst_p->seq = unpack_right_shift_u8(src_p[1], 0u, 0xffu);
    dst_p->param_id = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->param_id |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    value = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    value |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    value |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    value |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);
    dst_p->value = (int32_t)value;

    return (0);
}

int ringclimb_param_request_init(struct ringclimb_param_request_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_param_request_t));

    return 0;
}

bool ringclimb_param_request_target_is_in_range(uint8_t value)
{
    return ((value >= 1u) && (value <= 2u));
}

bool ringclimb_param_request_op_is_in_range(uint8_t value)
{
    return (value <= 2u);
}

bool ringclimb_param_request_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_param_request_param_id_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_param_request_value_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_param_reply_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_param_reply_n1_t *src_p,
    size_t size)
{
    uint32_t value;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->op, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->status, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u16(src_p->param_id, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->param_id, 8u, 0xffu);
    value = (uint32_t)src_p->value;
    dst_p[4] |= pack_left_shift_u32(value, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(value, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(value, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(value, 24u, 0xffu);

    return (8);
}

int ringclimb_param_reply_n1_unpack(
    struct ringclimb_param_reply_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t value;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->seq = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->op = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->status = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->param_id = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->param_id |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    value = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    value |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    value |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    value |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);
    dst_p->value = (int32_t)value;

    return (0);
}

int ringclimb_param_reply_n1_init(struct ringclimb_param_reply_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_param_reply_n1_t));

    return 0;
}

bool ringclimb_param_reply_n1_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_param_reply_n1_op_is_in_range(uint8_t value)
{
    return (value <= 2u);
}

bool ringclimb_param_reply_n1_status_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_param_reply_n1_param_id_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_param_reply_n1_value_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_param_reply_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_param_reply_n2_t *src_p,
    size_t size)
{
    uint32_t value;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->seq, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->op, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->status, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u16(src_p->param_id, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->param_id, 8u, 0xffu);
    value = (uint32_t)src_p->value;
    dst_p[4] |= pack_left_shift_u32(value, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(value, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(value, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(value, 24u, 0xffu);

    return (8);
}

int ringclimb_param_reply_n2_unpack(
    struct ringclimb_param_reply_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t value;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->seq = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->op = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->status = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->param_id = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->param_id |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    value = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    value |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    value |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    value |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);
    dst_p->value = (int32_t)value;

    return (0);
}

int ringclimb_param_reply_n2_init(struct ringclimb_param_reply_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_param_reply_n2_t));

    return 0;
}

bool ringclimb_param_reply_n2_seq_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_param_reply_n2_op_is_in_range(uint8_t value)
{
    return (value <= 2u);
}

bool ringclimb_param_reply_n2_status_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_param_reply_n2_param_id_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_param_reply_n2_value_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_heartbeat_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_heartbeat_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->state, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->role, 0u, 0x03u);
    dst_p[1] |= pack_left_shift_u8(src_p->free, 2u, 0x04u);
    dst_p[1] |= pack_left_shift_u8(src_p->sim_clock, 3u, 0x08u);
    dst_p[1] |= pack_left_shift_u8(src_p->clamp, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u16(src_p->faults, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->faults, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->uptime_s, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->uptime_s, 8u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->rejected_low, 0u, 0xffu);
    dst_p[7] |= pack_left_shift_u8(src_p->interval_low, 0u, 0xffu);

    return (8);
}

int ringclimb_heartbeat_n1_unpack(
    struct ringclimb_heartbeat_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->state = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->role = unpack_right_shift_u8(src_p[1], 0u, 0x03u);
    dst_p->free = unpack_right_shift_u8(src_p[1], 2u, 0x04u);
    dst_p->sim_clock = unpack_right_shift_u8(src_p[1], 3u, 0x08u);
    dst_p->clamp = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->faults = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->faults |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->uptime_s = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->uptime_s |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);
    dst_p->rejected_low = unpack_right_shift_u8(src_p[6], 0u, 0xffu);
    dst_p->interval_low = unpack_right_shift_u8(src_p[7], 0u, 0xffu);

    return (0);
}

int ringclimb_heartbeat_n1_init(struct ringclimb_heartbeat_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_heartbeat_n1_t));

    return 0;
}

bool ringclimb_heartbeat_n1_state_is_in_range(uint8_t value)
{
    return (value <= 9u);
}

bool ringclimb_heartbeat_n1_role_is_in_range(uint8_t value)
{
    return (value <= 2u);
}

bool ringclimb_heartbeat_n1_free_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_heartbeat_n1_sim_clock_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_heartbeat_n1_clamp_is_in_range(uint8_t value)
{
    return (value <= 5u);
}

bool ringclimb_heartbeat_n1_faults_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_heartbeat_n1_uptime_s_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_heartbeat_n1_rejected_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_heartbeat_n1_interval_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_heartbeat_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_heartbeat_n2_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->state, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->role, 0u, 0x03u);
    dst_p[1] |= pack_left_shift_u8(src_p->free, 2u, 0x04u);
    dst_p[1] |= pack_left_shift_u8(src_p->sim_clock, 3u, 0x08u);
    dst_p[1] |= pack_left_shift_u8(src_p->clamp, 4u, 0xf0u);
    dst_p[2] |= pack_left_shift_u16(src_p->faults, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->faults, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->uptime_s, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->uptime_s, 8u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->rejected_low, 0u, 0xffu);
    dst_p[7] |= pack_left_shift_u8(src_p->interval_low, 0u, 0xffu);

    return (8);
}

int ringclimb_heartbeat_n2_unpack(
    struct ringclimb_heartbeat_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->state = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->role = unpack_right_shift_u8(src_p[1], 0u, 0x03u);
    dst_p->free = unpack_right_shift_u8(src_p[1], 2u, 0x04u);
    dst_p->sim_clock = unpack_right_shift_u8(src_p[1], 3u, 0x08u);
    dst_p->clamp = unpack_right_shift_u8(src_p[1], 4u, 0xf0u);
    dst_p->faults = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->faults |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->uptime_s = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->uptime_s |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);
    dst_p->rejected_low = unpack_right_shift_u8(src_p[6], 0u, 0xffu);
    dst_p->interval_low = unpack_right_shift_u8(src_p[7], 0u, 0xffu);

    return (0);
}

int ringclimb_heartbeat_n2_init(struct ringclimb_heartbeat_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_heartbeat_n2_t));

    return 0;
}

bool ringclimb_heartbeat_n2_state_is_in_range(uint8_t value)
{
    return (value <= 9u);
}

bool ringclimb_heartbeat_n2_role_is_in_range(uint8_t value)
{
    return (value <= 2u);
}

bool ringclimb_heartbeat_n2_free_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_heartbeat_n2_sim_clock_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_heartbeat_n2_clamp_is_in_range(uint8_t value)
{
    return (value <= 5u);
}

bool ringclimb_heartbeat_n2_faults_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_heartbeat_n2_uptime_s_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_heartbeat_n2_rejected_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_heartbeat_n2_interval_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_status_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_status_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u16(src_p->rx_frames, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u16(src_p->rx_frames, 8u, 0xffu);
    dst_p[2] |= pack_left_shift_u16(src_p->rejected, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->rejected, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u8(src_p->last_reject, 0u, 0xffu);
    dst_p[5] |= pack_left_shift_u16(src_p->last_reject_id, 0u, 0xffu);
    dst_p[6] |= pack_right_shift_u16(src_p->last_reject_id, 8u, 0x07u);
    dst_p[7] |= pack_left_shift_u8(src_p->protocol_version, 0u, 0xffu);

    return (8);
}

int ringclimb_status_n1_unpack(
    struct ringclimb_status_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->rx_frames = unpack_right_shift_u16(src_p[0], 0u, 0xffu);
    dst_p->rx_frames |= unpack_left_shift_u16(src_p[1], 8u, 0xffu);
    dst_p->rejected = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->rejected |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->last_reject = unpack_right_shift_u8(src_p[4], 0u, 0xffu);
    dst_p->last_reject_id = unpack_right_shift_u16(src_p[5], 0u, 0xffu);
    dst_p->last_reject_id |= unpack_left_shift_u16(src_p[6], 8u, 0x07u);
    dst_p->protocol_version = unpack_right_shift_u8(src_p[7], 0u, 0xffu);

    return (0);
}

int ringclimb_status_n1_init(struct ringclimb_status_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_status_n1_t));

    return 0;
}

bool ringclimb_status_n1_rx_frames_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_status_n1_rejected_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_status_n1_last_reject_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_status_n1_last_reject_id_is_in_range(uint16_t value)
{
    return (value <= 2047u);
}

bool ringclimb_status_n1_protocol_version_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_status_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_status_n2_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u16(src_p->rx_frames, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u16(src_p->rx_frames, 8u, 0xffu);
    dst_p[2] |= pack_left_shift_u16(src_p->rejected, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->rejected, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u8(src_p->last_reject, 0u, 0xffu);
    dst_p[5] |= pack_left_shift_u16(src_p->last_reject_id, 0u, 0xffu);
    dst_p[6] |= pack_right_shift_u16(src_p->last_reject_id, 8u, 0x07u);
    dst_p[7] |= pack_left_shift_u8(src_p->protocol_version, 0u, 0xffu);

    return (8);
}

int ringclimb_status_n2_unpack(
    struct ringclimb_status_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->rx_frames = unpack_right_shift_u16(src_p[0], 0u, 0xffu);
    dst_p->rx_frames |= unpack_left_shift_u16(src_p[1], 8u, 0xffu);
    dst_p->rejected = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->rejected |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->last_reject = unpack_right_shift_u8(src_p[4], 0u, 0xffu);
    dst_p->last_reject_id = unpack_right_shift_u16(src_p[5], 0u, 0xffu);
    dst_p->last_reject_id |= unpack_left_shift_u16(src_p[6], 8u, 0x07u);
    dst_p->protocol_version = unpack_right_shift_u8(src_p[7], 0u, 0xffu);

    return (0);
}

int ringclimb_status_n2_init(struct ringclimb_status_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_status_n2_t));

    return 0;
}

bool ringclimb_status_n2_rx_frames_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_status_n2_rejected_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_status_n2_last_reject_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_status_n2_last_reject_id_is_in_range(uint16_t value)
{
    return (value <= 2047u);
}

bool ringclimb_status_n2_protocol_version_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_progress_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_progress_n1_t *src_p,
    size_t size)
{
    uint32_t target_um;
    uint32_t travel_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    travel_um = (uint32_t)src_p->travel_um;
    dst_p[0] |= pack_left_shift_u32(travel_um, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u32(travel_um, 8u, 0xffu);
    dst_p[2] |= pack_right_shift_u32(travel_um, 16u, 0xffu);
    dst_p[3] |= pack_right_shift_u32(travel_um, 24u, 0xffu);
    target_um = (uint32_t)src_p->target_um;
    dst_p[4] |= pack_left_shift_u32(target_um, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(target_um, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(target_um, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(target_um, 24u, 0xffu);

    return (8);
}

int ringclimb_progress_n1_unpack(
    struct ringclimb_progress_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t target_um;
    uint32_t travel_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    travel_um = unpack_right_shift_u32(src_p[0], 0u, 0xffu);
    travel_um |= unpack_left_shift_u32(src_p[1], 8u, 0xffu);
    travel_um |= unpack_left_shift_u32(src_p[2], 16u, 0xffu);
    travel_um |= unpack_left_shift_u32(src_p[3], 24u, 0xffu);
    dst_p->travel_um = (int32_t)travel_um;
    target_um = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    target_um |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    target_um |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    target_um |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);
    dst_p->target_um = (int32_t)target_um;

    return (0);
}

int ringclimb_progress_n1_init(struct ringclimb_progress_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_progress_n1_t));

    return 0;
}

bool ringclimb_progress_n1_travel_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_progress_n1_target_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_centring_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_centring_n1_t *src_p,
    size_t size)
{
    uint32_t dx_q8;
    uint32_t dy_q8;
    uint32_t radius_q8;
    uint32_t us1_um;
    uint32_t us2_um;
    uint32_t us3_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->interval, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->index, 0u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->fit_status, 0u, 0x0fu);
    dst_p[6] |= pack_left_shift_u8(src_p->method, 4u, 0x30u);
    dst_p[7] |= pack_left_shift_u8(src_p->valid, 0u, 0x07u);
    dst_p[7] |= pack_left_shift_u8(src_p->used, 3u, 0x38u);

    switch (src_p->index) {

    case 0:
        dx_q8 = (uint32_t)src_p->dx_q8;
        dst_p[2] |= pack_left_shift_u32(dx_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(dx_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(dx_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(dx_q8, 24u, 0xffu);
        break;

    case 1:
        dy_q8 = (uint32_t)src_p->dy_q8;
        dst_p[2] |= pack_left_shift_u32(dy_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(dy_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(dy_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(dy_q8, 24u, 0xffu);
        break;

    case 2:
        radius_q8 = (uint32_t)src_p->radius_q8;
        dst_p[2] |= pack_left_shift_u32(radius_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(radius_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(radius_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(radius_q8, 24u, 0xffu);
        break;

    case 3:
        us1_um = (uint32_t)src_p->us1_um;
        dst_p[2] |= pack_left_shift_u32(us1_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(us1_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(us1_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(us1_um, 24u, 0xffu);
        break;

    case 4:
        us2_um = (uint32_t)src_p->us2_um;
        dst_p[2] |= pack_left_shift_u32(us2_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(us2_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(us2_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(us2_um, 24u, 0xffu);
        break;

    case 5:
        us3_um = (uint32_t)src_p->us3_um;
        dst_p[2] |= pack_left_shift_u32(us3_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(us3_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(us3_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(us3_um, 24u, 0xffu);
        break;

    default:
        break;
    }

    return (8);
}

int ringclimb_centring_n1_unpack(
    struct ringclimb_centring_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t dx_q8;
    uint32_t dy_q8;
    uint32_t radius_q8;
    uint32_t us1_um;
    uint32_t us2_um;
    uint32_t us3_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->interval = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->index = unpack_right_shift_u8(src_p[1], 0u, 0xffu);
    dst_p->fit_status = unpack_right_shift_u8(src_p[6], 0u, 0x0fu);
    dst_p->method = unpack_right_shift_u8(src_p[6], 4u, 0x30u);
    dst_p->valid = unpack_right_shift_u8(src_p[7], 0u, 0x07u);
    dst_p->used = unpack_right_shift_u8(src_p[7], 3u, 0x38u);

    switch (dst_p->index) {

    case 0:
        dx_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        dx_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        dx_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        dx_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->dx_q8 = (int32_t)dx_q8;
        break;

    case 1:
        dy_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        dy_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        dy_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        dy_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->dy_q8 = (int32_t)dy_q8;
        break;

    case 2:
        radius_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        radius_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        radius_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        radius_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->radius_q8 = (int32_t)radius_q8;
        break;

    case 3:
        us1_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        us1_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        us1_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        us1_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->us1_um = (int32_t)us1_um;
        break;

    case 4:
        us2_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        us2_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        us2_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        us2_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->us2_um = (int32_t)us2_um;
        break;

    case 5:
        us3_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        us3_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        us3_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        us3_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->us3_um = (int32_t)us3_um;
        break;

    default:
        break;
    }

    return (0);
}

int ringclimb_centring_n1_init(struct ringclimb_centring_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_centring_n1_t));

    return 0;
}

bool ringclimb_centring_n1_interval_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n1_index_is_in_range(uint8_t value)
{
    return (value <= 5u);
}

bool ringclimb_centring_n1_dx_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n1_dy_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n1_radius_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n1_us1_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n1_us2_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n1_us3_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n1_fit_status_is_in_range(uint8_t value)
{
    return (value <= 4u);
}

bool ringclimb_centring_n1_method_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_centring_n1_valid_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_centring_n1_used_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

int ringclimb_centring_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_centring_n2_t *src_p,
    size_t size)
{
    uint32_t dx_q8;
    uint32_t dy_q8;
    uint32_t radius_q8;
    uint32_t us1_um;
    uint32_t us2_um;
    uint32_t us3_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->interval, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->index, 0u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->fit_status, 0u, 0x0fu);
    dst_p[6] |= pack_left_shift_u8(src_p->method, 4u, 0x30u);
    dst_p[7] |= pack_left_shift_u8(src_p->valid, 0u, 0x07u);
    dst_p[7] |= pack_left_shift_u8(src_p->used, 3u, 0x38u);

    switch (src_p->index) {

    case 0:
        dx_q8 = (uint32_t)src_p->dx_q8;
        dst_p[2] |= pack_left_shift_u32(dx_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(dx_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(dx_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(dx_q8, 24u, 0xffu);
        break;

    case 1:
        dy_q8 = (uint32_t)src_p->dy_q8;
        dst_p[2] |= pack_left_shift_u32(dy_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(dy_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(dy_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(dy_q8, 24u, 0xffu);
        break;

    case 2:
        radius_q8 = (uint32_t)src_p->radius_q8;
        dst_p[2] |= pack_left_shift_u32(radius_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(radius_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(radius_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(radius_q8, 24u, 0xffu);
        break;

    case 3:
        us1_um = (uint32_t)src_p->us1_um;
        dst_p[2] |= pack_left_shift_u32(us1_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(us1_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(us1_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(us1_um, 24u, 0xffu);
        break;

    case 4:
        us2_um = (uint32_t)src_p->us2_um;
        dst_p[2] |= pack_left_shift_u32(us2_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(us2_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(us2_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(us2_um, 24u, 0xffu);
        break;

    case 5:
        us3_um = (uint32_t)src_p->us3_um;
        dst_p[2] |= pack_left_shift_u32(us3_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(us3_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(us3_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(us3_um, 24u, 0xffu);
        break;

    default:
        break;
    }

    return (8);
}

int ringclimb_centring_n2_unpack(
    struct ringclimb_centring_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t dx_q8;
    uint32_t dy_q8;
    uint32_t radius_q8;
    uint32_t us1_um;
    uint32_t us2_um;
    uint32_t us3_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->interval = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->index = unpack_right_shift_u8(src_p[1], 0u, 0xffu);
    dst_p->fit_status = unpack_right_shift_u8(src_p[6], 0u, 0x0fu);
    dst_p->method = unpack_right_shift_u8(src_p[6], 4u, 0x30u);
    dst_p->valid = unpack_right_shift_u8(src_p[7], 0u, 0x07u);
    dst_p->used = unpack_right_shift_u8(src_p[7], 3u, 0x38u);

    switch (dst_p->index) {

    case 0:
        dx_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        dx_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        dx_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        dx_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->dx_q8 = (int32_t)dx_q8;
        break;

    case 1:
        dy_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        dy_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        dy_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        dy_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->dy_q8 = (int32_t)dy_q8;
        break;

    case 2:
        radius_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        radius_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        radius_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        radius_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->radius_q8 = (int32_t)radius_q8;
        break;

    case 3:
        us1_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        us1_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        us1_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        us1_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->us1_um = (int32_t)us1_um;
        break;

    case 4:
        us2_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        us2_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        us2_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        us2_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->us2_um = (int32_t)us2_um;
        break;

    case 5:
        us3_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        us3_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        us3_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        us3_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->us3_um = (int32_t)us3_um;
        break;

    default:
        break;
    }

    return (0);
}

int ringclimb_centring_n2_init(struct ringclimb_centring_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_centring_n2_t));

    return 0;
}

bool ringclimb_centring_n2_interval_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n2_index_is_in_range(uint8_t value)
{
    return (value <= 5u);
}

bool ringclimb_centring_n2_dx_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n2_dy_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n2_radius_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n2_us1_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n2_us2_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n2_us3_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_centring_n2_fit_status_is_in_range(uint8_t value)
{
    return (value <= 4u);
}

bool ringclimb_centring_n2_method_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_centring_n2_valid_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_centring_n2_used_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

int ringclimb_ik_pose_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_ik_pose_n1_t *src_p,
    size_t size)
{
    uint32_t pos_x_um;
    uint32_t pos_y_um;
    uint32_t pos_z_um;
    uint32_t r11_q30;
    uint32_t r12_q30;
    uint32_t r13_q30;
    uint32_t r21_q30;
    uint32_t r22_q30;
    uint32_t r23_q30;
    uint32_t r31_q30;
    uint32_t r32_q30;
    uint32_t r33_q30;
    uint32_t step_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->interval, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->index, 0u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->verdict, 0u, 0x0fu);
    dst_p[6] |= pack_left_shift_u8(src_p->frame, 4u, 0x10u);

    switch (src_p->index) {

    case 0:
        pos_x_um = (uint32_t)src_p->pos_x_um;
        dst_p[2] |= pack_left_shift_u32(pos_x_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(pos_x_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(pos_x_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(pos_x_um, 24u, 0xffu);
        break;

    case 1:
        pos_y_um = (uint32_t)src_p->pos_y_um;
        dst_p[2] |= pack_left_shift_u32(pos_y_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(pos_y_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(pos_y_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(pos_y_um, 24u, 0xffu);
        break;

    case 2:
        pos_z_um = (uint32_t)src_p->pos_z_um;
        dst_p[2] |= pack_left_shift_u32(pos_z_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(pos_z_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(pos_z_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(pos_z_um, 24u, 0xffu);
        break;

    case 3:
        r11_q30 = (uint32_t)src_p->r11_q30;
        dst_p[2] |= pack_left_shift_u32(r11_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r11_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r11_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r11_q30, 24u, 0xffu);
        break;

    case 4:
        r12_q30 = (uint32_t)src_p->r12_q30;
        dst_p[2] |= pack_left_shift_u32(r12_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r12_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r12_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r12_q30, 24u, 0xffu);
        break;

    case 5:
        r13_q30 = (uint32_t)src_p->r13_q30;
        dst_p[2] |= pack_left_shift_u32(r13_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r13_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r13_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r13_q30, 24u, 0xffu);
        break;

    case 6:
        r21_q30 = (uint32_t)src_p->r21_q30;
        dst_p[2] |= pack_left_shift_u32(r21_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r21_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r21_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r21_q30, 24u, 0xffu);
        break;

    case 7:
        r22_q30 = (uint32_t)src_p->r22_q30;
        dst_p[2] |= pack_left_shift_u32(r22_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r22_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r22_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r22_q30, 24u, 0xffu);
        break;

    case 8:
        r23_q30 = (uint32_t)src_p->r23_q30;
        dst_p[2] |= pack_left_shift_u32(r23_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r23_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r23_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r23_q30, 24u, 0xffu);
        break;

    case 9:
        r31_q30 = (uint32_t)src_p->r31_q30;
        dst_p[2] |= pack_left_shift_u32(r31_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r31_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r31_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r31_q30, 24u, 0xffu);
        break;

    case 10:
        r32_q30 = (uint32_t)src_p->r32_q30;
        dst_p[2] |= pack_left_shift_u32(r32_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r32_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r32_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r32_q30, 24u, 0xffu);
        break;

    case 11:
        r33_q30 = (uint32_t)src_p->r33_q30;
        dst_p[2] |= pack_left_shift_u32(r33_q30, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(r33_q30, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(r33_q30, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(r33_q30, 24u, 0xffu);
        break;

    case 12:
        step_um = (uint32_t)src_p->step_um;
        dst_p[2] |= pack_left_shift_u32(step_um, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(step_um, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(step_um, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(step_um, 24u, 0xffu);
        break;

    default:
        break;
    }

    return (8);
}

int ringclimb_ik_pose_n1_unpack(
    struct ringclimb_ik_pose_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t pos_x_um;
    uint32_t pos_y_um;
    uint32_t pos_z_um;
    uint32_t r11_q30;
    uint32_t r12_q30;
    uint32_t r13_q30;
    uint32_t r21_q30;
    uint32_t r22_q30;
    uint32_t r23_q30;
    uint32_t r31_q30;
    uint32_t r32_q30;
    uint32_t r33_q30;
    uint32_t step_um;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->interval = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->index = unpack_right_shift_u8(src_p[1], 0u, 0xffu);
    dst_p->verdict = unpack_right_shift_u8(src_p[6], 0u, 0x0fu);
    dst_p->frame = unpack_right_shift_u8(src_p[6], 4u, 0x10u);

    switch (dst_p->index) {

    case 0:
        pos_x_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        pos_x_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        pos_x_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        pos_x_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->pos_x_um = (int32_t)pos_x_um;
        break;

    case 1:
        pos_y_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        pos_y_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        pos_y_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        pos_y_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->pos_y_um = (int32_t)pos_y_um;
        break;

    case 2:
        pos_z_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        pos_z_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        pos_z_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        pos_z_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->pos_z_um = (int32_t)pos_z_um;
        break;

    case 3:
        r11_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r11_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r11_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r11_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r11_q30 = (int32_t)r11_q30;
        break;

    case 4:
        r12_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r12_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r12_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r12_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r12_q30 = (int32_t)r12_q30;
        break;

    case 5:
        r13_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r13_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r13_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r13_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r13_q30 = (int32_t)r13_q30;
        break;

    case 6:
        r21_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r21_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r21_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r21_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r21_q30 = (int32_t)r21_q30;
        break;

    case 7:
        r22_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r22_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r22_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r22_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r22_q30 = (int32_t)r22_q30;
        break;

    case 8:
        r23_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r23_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r23_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r23_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r23_q30 = (int32_t)r23_q30;
        break;

    case 9:
        r31_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r31_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r31_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r31_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r31_q30 = (int32_t)r31_q30;
        break;

    case 10:
        r32_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r32_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r32_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r32_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r32_q30 = (int32_t)r32_q30;
        break;

    case 11:
        r33_q30 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        r33_q30 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        r33_q30 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        r33_q30 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->r33_q30 = (int32_t)r33_q30;
        break;

    case 12:
        step_um = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        step_um |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        step_um |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        step_um |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->step_um = (int32_t)step_um;
        break;

    default:
        break;
    }

    return (0);
}

int ringclimb_ik_pose_n1_init(struct ringclimb_ik_pose_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_ik_pose_n1_t));

    return 0;
}

bool ringclimb_ik_pose_n1_interval_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_index_is_in_range(uint8_t value)
{
    return (value <= 12u);
}

bool ringclimb_ik_pose_n1_pos_x_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_pos_y_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_pos_z_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r11_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r12_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r13_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r21_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r22_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r23_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r31_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r32_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_r33_q30_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_step_um_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_pose_n1_verdict_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_ik_pose_n1_frame_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

int ringclimb_ik_legs_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_ik_legs_n1_t *src_p,
    size_t size)
{
    uint32_t leg1_q8;
    uint32_t leg2_q8;
    uint32_t leg3_q8;
    uint32_t leg4_q8;
    uint32_t leg5_q8;
    uint32_t leg6_q8;

    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->interval, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->index, 0u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->verdict, 0u, 0x0fu);
    dst_p[7] |= pack_left_shift_u8(src_p->limit_mask, 0u, 0x3fu);

    switch (src_p->index) {

    case 0:
        leg1_q8 = (uint32_t)src_p->leg1_q8;
        dst_p[2] |= pack_left_shift_u32(leg1_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(leg1_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(leg1_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(leg1_q8, 24u, 0xffu);
        break;

    case 1:
        leg2_q8 = (uint32_t)src_p->leg2_q8;
        dst_p[2] |= pack_left_shift_u32(leg2_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(leg2_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(leg2_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(leg2_q8, 24u, 0xffu);
        break;

    case 2:
        leg3_q8 = (uint32_t)src_p->leg3_q8;
        dst_p[2] |= pack_left_shift_u32(leg3_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(leg3_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(leg3_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(leg3_q8, 24u, 0xffu);
        break;

    case 3:
        leg4_q8 = (uint32_t)src_p->leg4_q8;
        dst_p[2] |= pack_left_shift_u32(leg4_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(leg4_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(leg4_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(leg4_q8, 24u, 0xffu);
        break;

    case 4:
        leg5_q8 = (uint32_t)src_p->leg5_q8;
        dst_p[2] |= pack_left_shift_u32(leg5_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(leg5_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(leg5_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(leg5_q8, 24u, 0xffu);
        break;

    case 5:
        leg6_q8 = (uint32_t)src_p->leg6_q8;
        dst_p[2] |= pack_left_shift_u32(leg6_q8, 0u, 0xffu);
        dst_p[3] |= pack_right_shift_u32(leg6_q8, 8u, 0xffu);
        dst_p[4] |= pack_right_shift_u32(leg6_q8, 16u, 0xffu);
        dst_p[5] |= pack_right_shift_u32(leg6_q8, 24u, 0xffu);
        break;

    default:
        break;
    }

    return (8);
}

int ringclimb_ik_legs_n1_unpack(
    struct ringclimb_ik_legs_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    uint32_t leg1_q8;
    uint32_t leg2_q8;
    uint32_t leg3_q8;
    uint32_t leg4_q8;
    uint32_t leg5_q8;
    uint32_t leg6_q8;

    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->interval = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->index = unpack_right_shift_u8(src_p[1], 0u, 0xffu);
    dst_p->verdict = unpack_right_shift_u8(src_p[6], 0u, 0x0fu);
    dst_p->limit_mask = unpack_right_shift_u8(src_p[7], 0u, 0x3fu);

    switch (dst_p->index) {

    case 0:
        leg1_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        leg1_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        leg1_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        leg1_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->leg1_q8 = (int32_t)leg1_q8;
        break;

    case 1:
        leg2_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        leg2_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        leg2_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        leg2_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->leg2_q8 = (int32_t)leg2_q8;
        break;

    case 2:
        leg3_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        leg3_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        leg3_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        leg3_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->leg3_q8 = (int32_t)leg3_q8;
        break;

    case 3:
        leg4_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        leg4_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        leg4_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        leg4_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->leg4_q8 = (int32_t)leg4_q8;
        break;

    case 4:
        leg5_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        leg5_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        leg5_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        leg5_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->leg5_q8 = (int32_t)leg5_q8;
        break;

    case 5:
        leg6_q8 = unpack_right_shift_u32(src_p[2], 0u, 0xffu);
        leg6_q8 |= unpack_left_shift_u32(src_p[3], 8u, 0xffu);
        leg6_q8 |= unpack_left_shift_u32(src_p[4], 16u, 0xffu);
        leg6_q8 |= unpack_left_shift_u32(src_p[5], 24u, 0xffu);
        dst_p->leg6_q8 = (int32_t)leg6_q8;
        break;

    default:
        break;
    }

    return (0);
}

int ringclimb_ik_legs_n1_init(struct ringclimb_ik_legs_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_ik_legs_n1_t));

    return 0;
}

bool ringclimb_ik_legs_n1_interval_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_legs_n1_index_is_in_range(uint8_t value)
{
    return (value <= 5u);
}

bool ringclimb_ik_legs_n1_leg1_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_legs_n1_leg2_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_legs_n1_leg3_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_legs_n1_leg4_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_legs_n1_leg5_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_legs_n1_leg6_q8_is_in_range(int32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_ik_legs_n1_verdict_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_ik_legs_n1_limit_mask_is_in_range(uint8_t value)
{
    return (value <= 63u);
}

int ringclimb_sim_leg_set123_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_leg_set123_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->enable, 4u, 0x10u);
    dst_p[2] |= pack_left_shift_u16(src_p->leg1_set_10um, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->leg1_set_10um, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->leg2_set_10um, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->leg2_set_10um, 8u, 0xffu);
    dst_p[6] |= pack_left_shift_u16(src_p->leg3_set_10um, 0u, 0xffu);
    dst_p[7] |= pack_right_shift_u16(src_p->leg3_set_10um, 8u, 0xffu);

    return (8);
}

int ringclimb_sim_leg_set123_n1_unpack(
    struct ringclimb_sim_leg_set123_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->enable = unpack_right_shift_u8(src_p[1], 4u, 0x10u);
    dst_p->leg1_set_10um = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->leg1_set_10um |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->leg2_set_10um = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->leg2_set_10um |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);
    dst_p->leg3_set_10um = unpack_right_shift_u16(src_p[6], 0u, 0xffu);
    dst_p->leg3_set_10um |= unpack_left_shift_u16(src_p[7], 8u, 0xffu);

    return (0);
}

int ringclimb_sim_leg_set123_n1_init(struct ringclimb_sim_leg_set123_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_leg_set123_n1_t));

    return 0;
}

bool ringclimb_sim_leg_set123_n1_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_set123_n1_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_sim_leg_set123_n1_enable_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_leg_set123_n1_leg1_set_10um_is_in_range(uint16_t value)
{
    return ((value >= 38000u) && (value <= 58000u));
}

bool ringclimb_sim_leg_set123_n1_leg2_set_10um_is_in_range(uint16_t value)
{
    return ((value >= 38000u) && (value <= 58000u));
}

bool ringclimb_sim_leg_set123_n1_leg3_set_10um_is_in_range(uint16_t value)
{
    return ((value >= 38000u) && (value <= 58000u));
}

int ringclimb_sim_leg_set456_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_leg_set456_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->enable, 4u, 0x10u);
    dst_p[2] |= pack_left_shift_u16(src_p->leg4_set_10um, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->leg4_set_10um, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->leg5_set_10um, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->leg5_set_10um, 8u, 0xffu);
    dst_p[6] |= pack_left_shift_u16(src_p->leg6_set_10um, 0u, 0xffu);
    dst_p[7] |= pack_right_shift_u16(src_p->leg6_set_10um, 8u, 0xffu);

    return (8);
}

int ringclimb_sim_leg_set456_n1_unpack(
    struct ringclimb_sim_leg_set456_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->enable = unpack_right_shift_u8(src_p[1], 4u, 0x10u);
    dst_p->leg4_set_10um = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->leg4_set_10um |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->leg5_set_10um = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->leg5_set_10um |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);
    dst_p->leg6_set_10um = unpack_right_shift_u16(src_p[6], 0u, 0xffu);
    dst_p->leg6_set_10um |= unpack_left_shift_u16(src_p[7], 8u, 0xffu);

    return (0);
}

int ringclimb_sim_leg_set456_n1_init(struct ringclimb_sim_leg_set456_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_leg_set456_n1_t));

    return 0;
}

bool ringclimb_sim_leg_set456_n1_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_set456_n1_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_sim_leg_set456_n1_enable_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_leg_set456_n1_leg4_set_10um_is_in_range(uint16_t value)
{
    return ((value >= 38000u) && (value <= 58000u));
}

bool ringclimb_sim_leg_set456_n1_leg5_set_10um_is_in_range(uint16_t value)
{
    return ((value >= 38000u) && (value <= 58000u));
}

bool ringclimb_sim_leg_set456_n1_leg6_set_10um_is_in_range(uint16_t value)
{
    return ((value >= 38000u) && (value <= 58000u));
}

int ringclimb_sim_clamp_out_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_clamp_out_n1_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 3);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->release, 4u, 0x10u);

    return (3);
}

int ringclimb_sim_clamp_out_n1_unpack(
    struct ringclimb_sim_clamp_out_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->release = unpack_right_shift_u8(src_p[1], 4u, 0x10u);

    return (0);
}

int ringclimb_sim_clamp_out_n1_init(struct ringclimb_sim_clamp_out_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_clamp_out_n1_t));

    return 0;
}

bool ringclimb_sim_clamp_out_n1_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_clamp_out_n1_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_sim_clamp_out_n1_release_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

int ringclimb_sim_clamp_out_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_clamp_out_n2_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 3);

    dst_p[0] |= pack_left_shift_u8(src_p->crc, 0u, 0xffu);
    dst_p[1] |= pack_left_shift_u8(src_p->counter, 0u, 0x0fu);
    dst_p[1] |= pack_left_shift_u8(src_p->release, 4u, 0x10u);

    return (3);
}

int ringclimb_sim_clamp_out_n2_unpack(
    struct ringclimb_sim_clamp_out_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 3u) {
        return (-EINVAL);
    }

    dst_p->crc = unpack_right_shift_u8(src_p[0], 0u, 0xffu);
    dst_p->counter = unpack_right_shift_u8(src_p[1], 0u, 0x0fu);
    dst_p->release = unpack_right_shift_u8(src_p[1], 4u, 0x10u);

    return (0);
}

int ringclimb_sim_clamp_out_n2_init(struct ringclimb_sim_clamp_out_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_clamp_out_n2_t));

    return 0;
}

bool ringclimb_sim_clamp_out_n2_crc_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_clamp_out_n2_counter_is_in_range(uint8_t value)
{
    return (value <= 15u);
}

bool ringclimb_sim_clamp_out_n2_release_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

int ringclimb_sim_leg_pos123_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_leg_pos123_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u16(src_p->leg1_pos_10um, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u16(src_p->leg1_pos_10um, 8u, 0xffu);
    dst_p[2] |= pack_left_shift_u16(src_p->leg2_pos_10um, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->leg2_pos_10um, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->leg3_pos_10um, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->leg3_pos_10um, 8u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->tick_low, 0u, 0xffu);
    dst_p[7] |= pack_left_shift_u8(src_p->end_stop, 0u, 0x07u);
    dst_p[7] |= pack_left_shift_u8(src_p->drive_fault, 3u, 0x38u);

    return (8);
}

int ringclimb_sim_leg_pos123_n1_unpack(
    struct ringclimb_sim_leg_pos123_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->leg1_pos_10um = unpack_right_shift_u16(src_p[0], 0u, 0xffu);
    dst_p->leg1_pos_10um |= unpack_left_shift_u16(src_p[1], 8u, 0xffu);
    dst_p->leg2_pos_10um = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->leg2_pos_10um |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->leg3_pos_10um = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->leg3_pos_10um |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);
    dst_p->tick_low = unpack_right_shift_u8(src_p[6], 0u, 0xffu);
    dst_p->end_stop = unpack_right_shift_u8(src_p[7], 0u, 0x07u);
    dst_p->drive_fault = unpack_right_shift_u8(src_p[7], 3u, 0x38u);

    return (0);
}

int ringclimb_sim_leg_pos123_n1_init(struct ringclimb_sim_leg_pos123_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_leg_pos123_n1_t));

    return 0;
}

bool ringclimb_sim_leg_pos123_n1_leg1_pos_10um_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos123_n1_leg2_pos_10um_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos123_n1_leg3_pos_10um_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos123_n1_tick_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos123_n1_end_stop_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_sim_leg_pos123_n1_drive_fault_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

int ringclimb_sim_leg_pos456_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_leg_pos456_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u16(src_p->leg4_pos_10um, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u16(src_p->leg4_pos_10um, 8u, 0xffu);
    dst_p[2] |= pack_left_shift_u16(src_p->leg5_pos_10um, 0u, 0xffu);
    dst_p[3] |= pack_right_shift_u16(src_p->leg5_pos_10um, 8u, 0xffu);
    dst_p[4] |= pack_left_shift_u16(src_p->leg6_pos_10um, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u16(src_p->leg6_pos_10um, 8u, 0xffu);
    dst_p[6] |= pack_left_shift_u8(src_p->tick_low, 0u, 0xffu);
    dst_p[7] |= pack_left_shift_u8(src_p->end_stop, 0u, 0x07u);
    dst_p[7] |= pack_left_shift_u8(src_p->drive_fault, 3u, 0x38u);

    return (8);
}

int ringclimb_sim_leg_pos456_n1_unpack(
    struct ringclimb_sim_leg_pos456_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->leg4_pos_10um = unpack_right_shift_u16(src_p[0], 0u, 0xffu);
    dst_p->leg4_pos_10um |= unpack_left_shift_u16(src_p[1], 8u, 0xffu);
    dst_p->leg5_pos_10um = unpack_right_shift_u16(src_p[2], 0u, 0xffu);
    dst_p->leg5_pos_10um |= unpack_left_shift_u16(src_p[3], 8u, 0xffu);
    dst_p->leg6_pos_10um = unpack_right_shift_u16(src_p[4], 0u, 0xffu);
    dst_p->leg6_pos_10um |= unpack_left_shift_u16(src_p[5], 8u, 0xffu);
    dst_p->tick_low = unpack_right_shift_u8(src_p[6], 0u, 0xffu);
    dst_p->end_stop = unpack_right_shift_u8(src_p[7], 0u, 0x07u);
    dst_p->drive_fault = unpack_right_shift_u8(src_p[7], 3u, 0x38u);

    return (0);
}

int ringclimb_sim_leg_pos456_n1_init(struct ringclimb_sim_leg_pos456_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_leg_pos456_n1_t));

    return 0;
}

bool ringclimb_sim_leg_pos456_n1_leg4_pos_10um_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos456_n1_leg5_pos_10um_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos456_n1_leg6_pos_10um_is_in_range(uint16_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos456_n1_tick_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_leg_pos456_n1_end_stop_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_sim_leg_pos456_n1_drive_fault_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

int ringclimb_sim_clamp_in_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_clamp_in_n1_t *src_p,
    size_t size)
{
    if (size < 2u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 2);

    dst_p[0] |= pack_left_shift_u8(src_p->pad_contact, 0u, 0x07u);
    dst_p[0] |= pack_left_shift_u8(src_p->closed_sw, 3u, 0x08u);
    dst_p[0] |= pack_left_shift_u8(src_p->open_sw, 4u, 0x10u);
    dst_p[1] |= pack_left_shift_u8(src_p->tick_low, 0u, 0xffu);

    return (2);
}

int ringclimb_sim_clamp_in_n1_unpack(
    struct ringclimb_sim_clamp_in_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 2u) {
        return (-EINVAL);
    }

    dst_p->pad_contact = unpack_right_shift_u8(src_p[0], 0u, 0x07u);
    dst_p->closed_sw = unpack_right_shift_u8(src_p[0], 3u, 0x08u);
    dst_p->open_sw = unpack_right_shift_u8(src_p[0], 4u, 0x10u);
    dst_p->tick_low = unpack_right_shift_u8(src_p[1], 0u, 0xffu);

    return (0);
}

int ringclimb_sim_clamp_in_n1_init(struct ringclimb_sim_clamp_in_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_clamp_in_n1_t));

    return 0;
}

bool ringclimb_sim_clamp_in_n1_pad_contact_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_sim_clamp_in_n1_closed_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_clamp_in_n1_open_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_clamp_in_n1_tick_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_sim_clamp_in_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_clamp_in_n2_t *src_p,
    size_t size)
{
    if (size < 2u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 2);

    dst_p[0] |= pack_left_shift_u8(src_p->pad_contact, 0u, 0x07u);
    dst_p[0] |= pack_left_shift_u8(src_p->closed_sw, 3u, 0x08u);
    dst_p[0] |= pack_left_shift_u8(src_p->open_sw, 4u, 0x10u);
    dst_p[1] |= pack_left_shift_u8(src_p->tick_low, 0u, 0xffu);

    return (2);
}

int ringclimb_sim_clamp_in_n2_unpack(
    struct ringclimb_sim_clamp_in_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 2u) {
        return (-EINVAL);
    }

    dst_p->pad_contact = unpack_right_shift_u8(src_p[0], 0u, 0x07u);
    dst_p->closed_sw = unpack_right_shift_u8(src_p[0], 3u, 0x08u);
    dst_p->open_sw = unpack_right_shift_u8(src_p[0], 4u, 0x10u);
    dst_p->tick_low = unpack_right_shift_u8(src_p[1], 0u, 0xffu);

    return (0);
}

int ringclimb_sim_clamp_in_n2_init(struct ringclimb_sim_clamp_in_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_clamp_in_n2_t));

    return 0;
}

bool ringclimb_sim_clamp_in_n2_pad_contact_is_in_range(uint8_t value)
{
    return (value <= 7u);
}

bool ringclimb_sim_clamp_in_n2_closed_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_clamp_in_n2_open_sw_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_clamp_in_n2_tick_low_is_in_range(uint8_t value)
{
    (void)value;

    return (true);
}

int ringclimb_sim_ultrasonic_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_ultrasonic_n1_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u32(src_p->us1_um, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u32(src_p->us1_um, 8u, 0xffu);
    dst_p[2] |= pack_right_shift_u32(src_p->us1_um, 16u, 0x0fu);
    dst_p[2] |= pack_left_shift_u32(src_p->us2_um, 4u, 0xf0u);
    dst_p[3] |= pack_right_shift_u32(src_p->us2_um, 4u, 0xffu);
    dst_p[4] |= pack_right_shift_u32(src_p->us2_um, 12u, 0xffu);
    dst_p[5] |= pack_left_shift_u32(src_p->us3_um, 0u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(src_p->us3_um, 8u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(src_p->us3_um, 16u, 0x0fu);
    dst_p[7] |= pack_left_shift_u8(src_p->echo1, 4u, 0x10u);
    dst_p[7] |= pack_left_shift_u8(src_p->echo2, 5u, 0x20u);
    dst_p[7] |= pack_left_shift_u8(src_p->echo3, 6u, 0x40u);

    return (8);
}

int ringclimb_sim_ultrasonic_n1_unpack(
    struct ringclimb_sim_ultrasonic_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->us1_um = unpack_right_shift_u32(src_p[0], 0u, 0xffu);
    dst_p->us1_um |= unpack_left_shift_u32(src_p[1], 8u, 0xffu);
    dst_p->us1_um |= unpack_left_shift_u32(src_p[2], 16u, 0x0fu);
    dst_p->us2_um = unpack_right_shift_u32(src_p[2], 4u, 0xf0u);
    dst_p->us2_um |= unpack_left_shift_u32(src_p[3], 4u, 0xffu);
    dst_p->us2_um |= unpack_left_shift_u32(src_p[4], 12u, 0xffu);
    dst_p->us3_um = unpack_right_shift_u32(src_p[5], 0u, 0xffu);
    dst_p->us3_um |= unpack_left_shift_u32(src_p[6], 8u, 0xffu);
    dst_p->us3_um |= unpack_left_shift_u32(src_p[7], 16u, 0x0fu);
    dst_p->echo1 = unpack_right_shift_u8(src_p[7], 4u, 0x10u);
    dst_p->echo2 = unpack_right_shift_u8(src_p[7], 5u, 0x20u);
    dst_p->echo3 = unpack_right_shift_u8(src_p[7], 6u, 0x40u);

    return (0);
}

int ringclimb_sim_ultrasonic_n1_init(struct ringclimb_sim_ultrasonic_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_ultrasonic_n1_t));

    return 0;
}

bool ringclimb_sim_ultrasonic_n1_us1_um_is_in_range(uint32_t value)
{
    return (value <= 1048575u);
}

bool ringclimb_sim_ultrasonic_n1_us2_um_is_in_range(uint32_t value)
{
    return (value <= 1048575u);
}

bool ringclimb_sim_ultrasonic_n1_us3_um_is_in_range(uint32_t value)
{
    return (value <= 1048575u);
}

bool ringclimb_sim_ultrasonic_n1_echo1_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_ultrasonic_n1_echo2_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_ultrasonic_n1_echo3_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

int ringclimb_sim_ultrasonic_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_ultrasonic_n2_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u32(src_p->us1_um, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u32(src_p->us1_um, 8u, 0xffu);
    dst_p[2] |= pack_right_shift_u32(src_p->us1_um, 16u, 0x0fu);
    dst_p[2] |= pack_left_shift_u32(src_p->us2_um, 4u, 0xf0u);
    dst_p[3] |= pack_right_shift_u32(src_p->us2_um, 4u, 0xffu);
    dst_p[4] |= pack_right_shift_u32(src_p->us2_um, 12u, 0xffu);
    dst_p[5] |= pack_left_shift_u32(src_p->us3_um, 0u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(src_p->us3_um, 8u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(src_p->us3_um, 16u, 0x0fu);
    dst_p[7] |= pack_left_shift_u8(src_p->echo1, 4u, 0x10u);
    dst_p[7] |= pack_left_shift_u8(src_p->echo2, 5u, 0x20u);
    dst_p[7] |= pack_left_shift_u8(src_p->echo3, 6u, 0x40u);

    return (8);
}

int ringclimb_sim_ultrasonic_n2_unpack(
    struct ringclimb_sim_ultrasonic_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->us1_um = unpack_right_shift_u32(src_p[0], 0u, 0xffu);
    dst_p->us1_um |= unpack_left_shift_u32(src_p[1], 8u, 0xffu);
    dst_p->us1_um |= unpack_left_shift_u32(src_p[2], 16u, 0x0fu);
    dst_p->us2_um = unpack_right_shift_u32(src_p[2], 4u, 0xf0u);
    dst_p->us2_um |= unpack_left_shift_u32(src_p[3], 4u, 0xffu);
    dst_p->us2_um |= unpack_left_shift_u32(src_p[4], 12u, 0xffu);
    dst_p->us3_um = unpack_right_shift_u32(src_p[5], 0u, 0xffu);
    dst_p->us3_um |= unpack_left_shift_u32(src_p[6], 8u, 0xffu);
    dst_p->us3_um |= unpack_left_shift_u32(src_p[7], 16u, 0x0fu);
    dst_p->echo1 = unpack_right_shift_u8(src_p[7], 4u, 0x10u);
    dst_p->echo2 = unpack_right_shift_u8(src_p[7], 5u, 0x20u);
    dst_p->echo3 = unpack_right_shift_u8(src_p[7], 6u, 0x40u);

    return (0);
}

int ringclimb_sim_ultrasonic_n2_init(struct ringclimb_sim_ultrasonic_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_ultrasonic_n2_t));

    return 0;
}

bool ringclimb_sim_ultrasonic_n2_us1_um_is_in_range(uint32_t value)
{
    return (value <= 1048575u);
}

bool ringclimb_sim_ultrasonic_n2_us2_um_is_in_range(uint32_t value)
{
    return (value <= 1048575u);
}

bool ringclimb_sim_ultrasonic_n2_us3_um_is_in_range(uint32_t value)
{
    return (value <= 1048575u);
}

bool ringclimb_sim_ultrasonic_n2_echo1_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_ultrasonic_n2_echo2_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

bool ringclimb_sim_ultrasonic_n2_echo3_is_in_range(uint8_t value)
{
    return (value <= 1u);
}

int ringclimb_sim_tick_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_tick_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 8);

    dst_p[0] |= pack_left_shift_u32(src_p->tick, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u32(src_p->tick, 8u, 0xffu);
    dst_p[2] |= pack_right_shift_u32(src_p->tick, 16u, 0xffu);
    dst_p[3] |= pack_right_shift_u32(src_p->tick, 24u, 0xffu);
    dst_p[4] |= pack_left_shift_u32(src_p->time_us, 0u, 0xffu);
    dst_p[5] |= pack_right_shift_u32(src_p->time_us, 8u, 0xffu);
    dst_p[6] |= pack_right_shift_u32(src_p->time_us, 16u, 0xffu);
    dst_p[7] |= pack_right_shift_u32(src_p->time_us, 24u, 0xffu);

    return (8);
}

int ringclimb_sim_tick_unpack(
    struct ringclimb_sim_tick_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 8u) {
        return (-EINVAL);
    }

    dst_p->tick = unpack_right_shift_u32(src_p[0], 0u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[1], 8u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[2], 16u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[3], 24u, 0xffu);
    dst_p->time_us = unpack_right_shift_u32(src_p[4], 0u, 0xffu);
    dst_p->time_us |= unpack_left_shift_u32(src_p[5], 8u, 0xffu);
    dst_p->time_us |= unpack_left_shift_u32(src_p[6], 16u, 0xffu);
    dst_p->time_us |= unpack_left_shift_u32(src_p[7], 24u, 0xffu);

    return (0);
}

int ringclimb_sim_tick_init(struct ringclimb_sim_tick_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_tick_t));

    return 0;
}

bool ringclimb_sim_tick_tick_is_in_range(uint32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_tick_time_us_is_in_range(uint32_t value)
{
    (void)value;

    return (true);
}

int ringclimb_sim_step_done_n1_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_step_done_n1_t *src_p,
    size_t size)
{
    if (size < 5u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 5);

    dst_p[0] |= pack_left_shift_u32(src_p->tick, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u32(src_p->tick, 8u, 0xffu);
    dst_p[2] |= pack_right_shift_u32(src_p->tick, 16u, 0xffu);
    dst_p[3] |= pack_right_shift_u32(src_p->tick, 24u, 0xffu);
    dst_p[4] |= pack_left_shift_u8(src_p->state, 0u, 0xffu);

    return (5);
}

int ringclimb_sim_step_done_n1_unpack(
    struct ringclimb_sim_step_done_n1_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 5u) {
        return (-EINVAL);
    }

    dst_p->tick = unpack_right_shift_u32(src_p[0], 0u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[1], 8u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[2], 16u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[3], 24u, 0xffu);
    dst_p->state = unpack_right_shift_u8(src_p[4], 0u, 0xffu);

    return (0);
}

int ringclimb_sim_step_done_n1_init(struct ringclimb_sim_step_done_n1_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_step_done_n1_t));

    return 0;
}

bool ringclimb_sim_step_done_n1_tick_is_in_range(uint32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_step_done_n1_state_is_in_range(uint8_t value)
{
    return (value <= 9u);
}

int ringclimb_sim_step_done_n2_pack(
    uint8_t *dst_p,
    const struct ringclimb_sim_step_done_n2_t *src_p,
    size_t size)
{
    if (size < 5u) {
        return (-EINVAL);
    }

    ringclimb_zero(&dst_p[0], 5);

    dst_p[0] |= pack_left_shift_u32(src_p->tick, 0u, 0xffu);
    dst_p[1] |= pack_right_shift_u32(src_p->tick, 8u, 0xffu);
    dst_p[2] |= pack_right_shift_u32(src_p->tick, 16u, 0xffu);
    dst_p[3] |= pack_right_shift_u32(src_p->tick, 24u, 0xffu);
    dst_p[4] |= pack_left_shift_u8(src_p->state, 0u, 0xffu);

    return (5);
}

int ringclimb_sim_step_done_n2_unpack(
    struct ringclimb_sim_step_done_n2_t *dst_p,
    const uint8_t *src_p,
    size_t size)
{
    if (size < 5u) {
        return (-EINVAL);
    }

    dst_p->tick = unpack_right_shift_u32(src_p[0], 0u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[1], 8u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[2], 16u, 0xffu);
    dst_p->tick |= unpack_left_shift_u32(src_p[3], 24u, 0xffu);
    dst_p->state = unpack_right_shift_u8(src_p[4], 0u, 0xffu);

    return (0);
}

int ringclimb_sim_step_done_n2_init(struct ringclimb_sim_step_done_n2_t *msg_p)
{
    if (msg_p == NULL) return -1;

    ringclimb_zero(msg_p, sizeof(struct ringclimb_sim_step_done_n2_t));

    return 0;
}

bool ringclimb_sim_step_done_n2_tick_is_in_range(uint32_t value)
{
    (void)value;

    return (true);
}

bool ringclimb_sim_step_done_n2_state_is_in_range(uint8_t value)
{
    return (value <= 9u);
}

