/* ringclimb firmware core — non-volatile parameters that no power cut can corrupt.
 *
 * Two banks, each holding at most one record: the parameter set, a sequence number and a CRC.
 * A write goes to the inactive bank with seq + 1 and never touches the active one; boot takes
 * the valid bank with the newer seq.  A power cut at any point of a write therefore leaves the
 * old set (the untouched bank) or the new one (the write completed), never a mix.
 *
 * Record (little-endian), from offset 0 of a bank:
 *   0   4     magic "RCNV"
 *   4   1     format version (1)
 *   5   1     0
 *   6   2     n, the number of entries
 *   8   4     seq
 *   12  6n    entries: parameter id (u16, the CAN id of rc_params.c), value (i32)
 *   ..  2     CRC-16/IBM-3740 (rc_crc16.h) over bytes 0 .. 12+6n-1
 *   C   8     commit marker "RCNVDONE", C = 12+6n+2 rounded up to a multiple of 8
 * Entries name parameters by id, so a record written by a firmware with more or fewer
 * parameters still loads: unknown ids are skipped, parameters missing from it keep their
 * defaults, and the set must then pass rc_params_check.
 *
 * A write: (1) retire the target bank (program its first 8 bytes to 0, flash can always clear
 * bits), (2) erase it (all 0xFF), (3) program magic .. CRC, (4) program the commit marker,
 * (5) read it back and decode it.  A bank is valid only with the magic, the exact commit marker,
 * a matching CRC and a consistent set, so a bank being retired, erased or programmed is never
 * valid until step 4 completes (see docs/nv-params.md for the argument and its assumptions).
 *
 * The storage is reached through rc_nv_io_t only (a target backs it with two flash pages, the
 * POSIX port with a file); each call must be complete (durable) when it returns 0, and calls
 * must reach the medium in the order they are made. */
#ifndef RC_NV_H
#define RC_NV_H

#include "rc_params.h"

#define RC_NV_VERSION 1u
#define RC_NV_HEADER_LEN 12u
#define RC_NV_ENTRY_LEN 6u
#define RC_NV_COMMIT_LEN 8u
/* bytes of a record of n entries (commit marker included) */
#define RC_NV_RECORD_LEN(n) \
    ((((RC_NV_HEADER_LEN + RC_NV_ENTRY_LEN * (uint32_t)(n) + 2u) + 7u) & ~7u) + RC_NV_COMMIT_LEN)
#define RC_NV_RECORD_MAX RC_NV_RECORD_LEN(RC_PARAM_COUNT)

typedef struct {
    void *ctx;
    uint32_t bank_size; /* bytes in each of the two banks (0 and 1) */
    /* Set every byte of a bank to 0xFF. */
    int (*erase)(void *ctx, uint8_t bank);
    /* Program bytes at off in a bank (on flash: clears bits only; the core programs erased
     * bytes, and zeros when it retires a bank). */
    int (*program)(void *ctx, uint8_t bank, uint32_t off, const uint8_t *data, uint32_t len);
    int (*read)(void *ctx, uint8_t bank, uint32_t off, uint8_t *data, uint32_t len);
} rc_nv_io_t;

/* What boot found in a bank. */
typedef enum {
    RC_NV_BANK_VALID = 0,
    RC_NV_BANK_BLANK = 1, /* every byte erased: never written */
    RC_NV_BANK_BAD = 2,   /* anything else: torn, retired, corrupted, inconsistent */
    RC_NV_BANK_IO = 3,    /* the storage failed to read */
} rc_nv_bank_t;

enum {
    RC_NV_BLANK = 1,            /* rc_nv_boot: both banks blank, defaults (not a fault) */
    RC_NV_ERR_IO = -50,         /* a storage call failed (a write: the active bank is intact) */
    RC_NV_ERR_NONE_VALID = -51, /* rc_nv_boot: no valid bank and not both blank: defaults */
    RC_NV_ERR_VERIFY = -52,     /* the written bank does not read back as written */
    RC_NV_ERR_SIZE = -53,       /* a record does not fit the bank */
};

typedef struct {
    const rc_nv_io_t *io;
    int8_t active;     /* bank holding the set in use, -1 when none */
    uint32_t seq;      /* its sequence number (0 when none) */
    uint8_t bank[2];   /* rc_nv_bank_t of each bank, from boot and the writes since */
} rc_nv_t;

/* Find the newest valid set: RC_OK (loaded into *out), RC_NV_BLANK or RC_NV_ERR_NONE_VALID
 * (both: *out = defaults). */
int rc_nv_boot(rc_nv_t *nv, const rc_nv_io_t *io, rc_params_t *out);

/* Store a set in the inactive bank with seq + 1; on success that bank becomes the active one.
 * RC_OK or a negative RC_NV_ERR_* / RC_PARAM_ERR_RANGE; on failure the active bank is intact. */
int rc_nv_write(rc_nv_t *nv, const rc_params_t *p);

/* The record of a set with sequence number seq: its length, or RC_NV_ERR_SIZE if cap is short.
 * Bytes between the CRC and the commit marker are 0xFF (left erased). */
int rc_nv_encode(uint32_t seq, const rc_params_t *p, uint8_t *buf, uint32_t cap);

/* a is newer than b, modulo 2^32 (a - b in 1 .. 2^31 - 1) */
bool rc_nv_seq_newer(uint32_t a, uint32_t b);

#endif
