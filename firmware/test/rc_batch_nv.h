/* ringclimb — non-volatile parameters over a simulated flash with a power cut, for the test
 * library only (never linked into a node image).
 *
 * mem holds the two banks back to back (2 * bank_size bytes).  Erase sets a bank's bytes to
 * 0xFF one after the other from offset 0; program ANDs bytes in one after the other (flash only
 * clears bits).  With budget >= 0, the power fails after that many bytes have been erased or
 * programmed: the byte in progress and every later one are left as they were and every further
 * storage call fails. */
#ifndef RC_BATCH_NV_H
#define RC_BATCH_NV_H

#include "rc_nv.h"

/* Boot from mem: values[RC_PARAM_COUNT] get the set; info = rc, active bank, bank 0 status,
 * bank 1 status; *seq the active bank's seq.  Returns rc. */
int rc_batch_nv_boot(const uint8_t *mem, uint32_t bank_size, int32_t *values, int32_t *info,
                     uint32_t *seq);

/* Boot from mem, then write values with the power failing after budget bytes (budget < 0:
 * none).  *used = bytes erased or programmed by the write.  Returns the write's rc. */
int rc_batch_nv_write(uint8_t *mem, uint32_t bank_size, const int32_t *values, int32_t budget,
                      int32_t *used);

/* rc_nv_encode of values with seq. */
int rc_batch_nv_encode(uint32_t seq, const int32_t *values, uint8_t *buf, uint32_t cap);

/* The parameter table: ids[RC_PARAM_COUNT], defaults, minima, maxima; returns RC_PARAM_COUNT. */
int rc_batch_nv_table(int32_t *ids, int32_t *def, int32_t *min, int32_t *max);

#endif
