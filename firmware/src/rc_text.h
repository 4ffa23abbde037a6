/* ringclimb firmware core — text helpers for the console: a bounded output buffer, integer
 * formatting and strict decimal parsing.  No libc. */
#ifndef RC_TEXT_H
#define RC_TEXT_H

#include "rc_types.h"

#define RC_TEXT_CAP 512

typedef struct {
    char data[RC_TEXT_CAP];
    size_t len;
    bool truncated; /* set when an append did not fit */
} rc_text_t;

void rc_text_clear(rc_text_t *t);
void rc_text_str(rc_text_t *t, const char *s);
void rc_text_int(rc_text_t *t, int64_t v);
/* Upper-case hex, exactly `digits` digits: the low digits of v, or zero-padded beyond 8. */
void rc_text_hex(rc_text_t *t, uint32_t v, unsigned digits);
/* Fixed-point decimal: v / 10^decimals (decimals 0..18), printed with exactly `decimals`
 * fraction digits. */
void rc_text_fixed(rc_text_t *t, int64_t v, unsigned decimals);

/* Strict decimal: [+-]digits[.digits], at most 12 integer digits and at most 18 - decimals
 * (so the result fits int64).  The value is scaled by 10^decimals (decimals 0..9) and rounded
 * half away from zero.  Returns RC_OK or RC_ERR_SYNTAX. */
int rc_parse_fixed(const char *s, unsigned decimals, int64_t *out);

/* Strict integer: [+-]digits, value within [lo, hi]: RC_OK, RC_ERR_SYNTAX or RC_ERR_RANGE. */
int rc_parse_int(const char *s, int64_t lo, int64_t hi, int64_t *out);

bool rc_str_eq(const char *a, const char *b);

#endif
