/* ringclimb firmware core — fixed-point arithmetic: square root, trigonometry, rounding helpers.
 *
 * Accuracy (tested from Python against float64 over the whole circle and at the edges):
 *   rc_isqrt64   correctly rounded: |result - sqrt(x)| <= 0.5 for every x (saturates at 2^32-1)
 *   rc_sincos    |sin, cos error| <= 1 LSB of Q30 (<= 9.4e-10) for every input angle
 *   rc_udiv64    exact quotient and remainder (tested against Python's integers)
 * Cost on the Cortex-M4 (no 64-bit divide instruction): the divisions of the control interval's
 * kernels run on the 32-bit hardware divider (UDIV) through rc_udiv64_32 / rc_udiv64, never on
 * libgcc's 64-bit division (__aeabi_uldivmod, 100-250 instructions, and 850 B of flash: the node
 * image links none of it); products are 32x32->64 (SMULL/UMULL/SMLAL).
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

/* floor(n / d) with the remainder in *rem, for d > 0 and n < d * 2^32 (the quotient fits 32
 * bits): two 32-bit hardware divisions (Knuth's algorithm D on 16-bit digits), no call to the
 * 64-bit division of libgcc (~100-250 instructions on the Cortex-M4). */
uint32_t rc_udiv64_32(uint64_t n, uint32_t d, uint32_t *rem);

/* floor(n / d) with the remainder in *rem, exactly, for any n and d > 0 (one rc_udiv64_32, plus
 * one 32-bit division when d < 2^32 <= n / d). */
uint64_t rc_udiv64(uint64_t n, uint64_t d, uint64_t *rem);

/* Signed division rounded to nearest, ties away from zero. den must be non-zero. */
int64_t rc_div_round(int64_t num, int64_t den);

/* Arithmetic shift right by s (1..62) with round-half-away-from-zero, for |x| < 2^63 - 2^(s-1).
 * Branch-free: x < 0 rounds as floor((x + half - 1) / 2^s). */
static inline int64_t rc_shr_round(int64_t x, unsigned s)
{
    uint64_t half = (uint64_t)1 << (s - 1u);
    uint64_t sign = (uint64_t)(x >> 63); /* 0 or all ones */
    return (int64_t)((uint64_t)x + half + sign) >> s;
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
    uint32_t ub = b < 0 ? 0u - (uint32_t)b : (uint32_t)b; /* |b| <= 2^31 */
    uint64_t lo = (uint64_t)(uint32_t)ua * ub;          /* two 32x32->64 products */
    uint64_t hi = (uint64_t)(uint32_t)(ua >> 32) * ub;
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

/* round(a * b / 2^32), ties away from zero, for 0 <= a < 2^63 and any int32 b: two 32x32->64
 * multiplies (the same value as rc_mul64x32_shr_inl(a, b, 32)). */
static inline int64_t rc_mulu64x32_shr32(uint64_t a, int32_t b)
{
    uint32_t ub = b < 0 ? 0u - (uint32_t)b : (uint32_t)b;
    uint64_t lo = (uint64_t)(uint32_t)a * ub + 0x80000000u;
    uint64_t q = (uint64_t)(uint32_t)(a >> 32) * ub + (lo >> 32);
    return b < 0 ? -(int64_t)q : (int64_t)q;
}

/* Micro-degrees (any value, wraps) to a binary angle, rounded to the nearest BAM step. */
uint32_t rc_udeg_to_bam(int64_t angle_udeg);

/* sin and cos of a binary angle in Q30. */
void rc_sincos(uint32_t angle_bam, q30_t *sin_q30, q30_t *cos_q30);

/* round(sqrt(s) / 256), exactly, for s a squared length in (1/256 µm)^2: the correctly rounded
 * length in µm of a vector held at 1/256 µm. */
int32_t rc_round_sqrt_q16(uint64_t s_q16);

#endif
