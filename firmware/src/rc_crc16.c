/* ringclimb firmware core — CRC-16/IBM-3740 (see rc_crc16.h). Bitwise: the messages are short. */
#include "rc_crc16.h"

uint16_t rc_crc16_update(uint16_t crc, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; ++i) {
        crc = (uint16_t)(crc ^ (uint16_t)((uint16_t)data[i] << 8));
        for (int b = 0; b < 8; ++b) {
            bool top = (crc & 0x8000u) != 0u;
            crc = (uint16_t)(crc << 1);
            if (top) {
                crc = (uint16_t)(crc ^ 0x1021u);
            }
        }
    }
    return crc;
}

uint16_t rc_crc16(const uint8_t *data, size_t len)
{
    return rc_crc16_update(RC_CRC16_INIT, data, len);
}
