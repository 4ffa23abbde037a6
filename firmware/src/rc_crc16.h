/* ringclimb firmware core — CRC-16/IBM-3740 (poly 0x1021, init 0xFFFF, not reflected, xorout 0;
 * check value 0x29B1 over "123456789"), used by the console's machine mode and by the
 * non-volatile parameter records (rc_nv.h). */
#ifndef RC_CRC16_H
#define RC_CRC16_H

#include "rc_types.h"

#define RC_CRC16_INIT 0xFFFFu

uint16_t rc_crc16(const uint8_t *data, size_t len);

/* Continue a CRC over more bytes: rc_crc16(d, n) == rc_crc16_update(RC_CRC16_INIT, d, n), and a
 * message may be fed in pieces. */
uint16_t rc_crc16_update(uint16_t crc, const uint8_t *data, size_t len);

#endif
