/* ringclimb firmware core — fixed-point arithmetic: square root, trigonometry, rounding helpers.
 *
 * Accuracy (tested from Python against float64 over the whole circle and at the edges):
 *   rc_isqrt64   correctly rounded: |result - sqrt(x)| <= 0.5 for every x (saturates at 2^32-1)
 *   rc_sincos    |sin, cos error| <= 1 LSB of Q30 (<= 9.4e-10) for every input angle
 */
#ifndef RC_FIXED_H
#define RC_FIXED_H

#include "rc_types.h"

/* round(sqrt(x)), correctly rounded to the nearest integer; saturates to UINT32_MAX. */
uint32_t rc_isqrt64(uint64_t x);

/* floor(sqrt(x)). */
uint32_t rc_isqrt64_floor(uint64_t x);

/* rc_isqrt64(x) and rc_round_sqrt_q16(x) given r = rc_isqrt64_floor(x): one root, both roundings. */
static inline uint32_t rc_isqrt64_round_from_floor(uint64_t x, uint32_t r)
{
    uint64_t r2 = (uint64_t)r * r;
    if (x - r2 > (uint64_t)r) {
        return r == UINT32_MAX ? UINT32_MAX : r + 1u;
    }
    return r;
}

static inline int32_t rc_round_sqrt_q16_from_floor(uint64_t s_q16, uint32_t r)
{
    uint64_t k = r >> 8;
    uint64_t b = (k << 8) + 128u;
    return (int32_t)(k + (s_q16 >= b * b ? 1u : 0u));
}

/* Signed division rounded to nearest, ties away from zero. den must be non-zero. */
int64_t rc_div_round(int64_t num, int64_t den);

/* Arithmetic shift right by s (1..62) with round-half-away-from-zero. */
static inline int64_t rc_shr_round(int64_t x, unsigned s)
{
    uint64_t half = (uint64_t)1 << (s - 1u);
    if (x >= 0) {
        return (int64_t)(((uint64_t)x + half) >> s);
    }
    return -(int64_t)(((uint64_t)0 - (uint64_t)x + half) >> s);
}

/* Saturate an int64 to int32. */
static inline int32_t rc_sat32(int64_t x)
{
    if (x > INT32_MAX) {
        return INT32_MAX;
    }
    if (x < INT32_MIN) {
        return INT32_MIN;
    }
    return (int32_t)x;
}

/* round(a * b / 2^s) computed exactly for any int64 a and int32 b, 1 <= s <= 62; the result must
 * fit int64 (it does whenever |a*b| < 2^(62+s)). Ties round away from zero. */
int64_t rc_mul64x32_shr(int64_t a, int32_t b, unsigned s);
static inline int64_t rc_mul64x32_shr_inl(int64_t a, int32_t b, unsigned s)
{
    bool neg = (a < 0) != (b < 0);
    uint64_t ua = a < 0 ? (uint64_t)0 - (uint64_t)a : (uint64_t)a;
    uint64_t ub = b < 0 ? (uint64_t)0 - (uint64_t)(int64_t)b : (uint64_t)(int64_t)b;
    uint64_t lo = (ua & 0xFFFFFFFFu) * ub;
    uint64_t hi = (ua >> 32) * ub;
    uint64_t half_lo = s <= 32u ? ((uint64_t)1 << (s - 1u)) : 0u;
    uint64_t half_hi = s > 32u ? ((uint64_t)1 << (s - 33u)) : 0u;
    uint64_t lo2 = lo + half_lo;
    hi += half_hi + (lo2 < lo ? ((uint64_t)1 << 32) : 0u);
    hi += lo2 >> 32;
    lo2 &= 0xFFFFFFFFu;
    uint64_t q;
    if (s >= 32u) {
        q = hi >> (s - 32u);
    } else {
        q = (hi << (32u - s)) | (lo2 >> s);
    }
    return neg ? -(int64_t)q : (int64_t)q;
}

/* Micro-degrees (any value, wraps) to a binary angle, rounded to the nearest BAM step. */
uint32_t rc_udeg_to_bam(int64_t angle_udeg);

/* sin and cos of a binary angle in Q30. */
void rc_sincos(uint32_t angle_bam, q30_t *sin_q30, q30_t *cos_q30);

/* round(sqrt(s) / 256), exactly, for s a squared length in (1/256 µm)^2: the correctly rounded
 * length in µm of a vector held at 1/256 µm. */
int32_t rc_round_sqrt_q16(uint64_t s_q16);

#endif
