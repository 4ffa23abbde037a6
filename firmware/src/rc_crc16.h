/* ringclimb firmware core — CRC-16/IBM-3740 (poly 0x1021, init 0xFFFF, not reflected, xorout 0;
 * check value 0x29B1 over "123456789"), used by the console's machine mode. */
#ifndef RC_CRC16_H
#define RC_CRC16_H

#include "rc_types.h"

uint16_t rc_crc16(const uint8_t *data, size_t len);

#endif
