/* ringclimb firmware core — fixed-point arithmetic (see rc_fixed.h). */
#include "rc_fixed.h"

/* floor(sqrt(h)) for h in [2^30, 2^32): the tangent of sqrt at the start c = i 2^29 of h's
 * eighth of the range (i = h >> 29: an upper bound, sqrt is concave; S_i = ceil(sqrt(c)), K_i =
 * 2^32 / (2 sqrt(c)) rounded up) is within 3.1 % above the root; two integer Newton steps from
 * above leave floor(sqrt(h)) or one more, one comparison settles it.  Checked for every h. */
static const uint16_t rc_sqrt_tan_s[8] = {0, 0, 32768, 40133, 46341, 51811, 56756, 61304};
static const uint32_t rc_sqrt_tan_k[8] = {0, 0, 65536, 53510, 46341, 41449, 37838, 35031};

static uint32_t rc_isqrt32_norm(uint32_t h)
{
    uint32_t i = h >> 29;
    uint32_t y = rc_sqrt_tan_s[i] +
                 (uint32_t)(((uint64_t)(h - (i << 29)) * rc_sqrt_tan_k[i]) >> 32) + 1u;
    y = (y + h / y) >> 1;
    y = (y + h / y) >> 1;
    if ((uint64_t)y * y > h) {
        --y;
    }
    return y;
}

static unsigned rc_clz64(uint64_t x)
{
    uint32_t hi = (uint32_t)(x >> 32);
    return hi != 0u ? (unsigned)__builtin_clz(hi) : 32u + (unsigned)__builtin_clz((uint32_t)x);
}

uint32_t rc_isqrt64_floor(uint64_t x)
{
    /* Estimate, then make it exact: normalise x by an even shift into [2^62, 2^64), take the
     * 16-bit root s of the top word and one Taylor step for the next 16 bits (within a few
     * units of the root), then step the estimate until r^2 <= xn < (r+1)^2, tracking the
     * remainder e = xn - r^2.  The result is floor(sqrt(xn)) shifted back, which is
     * floor(sqrt(x)). */
    if (x == 0u) {
        return 0u;
    }
    unsigned z = rc_clz64(x) & ~1u;
    uint64_t xn = x << z;
    uint32_t h = (uint32_t)(xn >> 32);
    uint32_t s = rc_isqrt32_norm(h);
    uint32_t rem = h - s * s; /* 0 .. 2 s */
    /* rem <= 2 s < 2^17: rem 2^15 fits 32 bits (a hardware division) */
    uint64_t r64 = ((uint64_t)s << 16) + ((rem << 15) / s);
    uint32_t r = r64 > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)r64;
    int64_t e = (int64_t)(xn - (uint64_t)r * r); /* |.| < 2^36 */
    while (e < 0) {
        e += 2 * (int64_t)r - 1;
        --r;
    }
    while (r < 0xFFFFFFFFu && e > 2 * (int64_t)r) {
        ++r;
        e -= 2 * (int64_t)r - 1;
    }
    return r >> (z / 2u);
}

uint32_t rc_isqrt64(uint64_t x)
{
    uint32_t r = rc_isqrt64_floor(x);
    /* sqrt(x) >= r + 0.5  <=>  x >= r^2 + r + 0.25  <=>  x > r^2 + r (integers). */
    uint64_t r2 = (uint64_t)r * r;
    if (x - r2 > (uint64_t)r) {
        if (r == UINT32_MAX) {
            return UINT32_MAX;
        }
        r += 1u;
    }
    return r;
}

uint32_t rc_udiv64_32(uint64_t n, uint32_t d, uint32_t *rem)
{
    /* Normalise d to [2^31, 2^32) and divide the shifted 64-bit numerator by 16-bit
     * digits: each quotient digit is estimated from the top digit of d (one hardware division)
     * and corrected at most twice (Knuth, TAOCP vol. 2, 4.3.1, algorithm D). */
    unsigned s = (unsigned)__builtin_clz(d);
    uint32_t v = d << s;
    uint32_t vn1 = v >> 16;
    uint32_t vn0 = v & 0xFFFFu;
    uint64_t nn = n << s; /* n < d 2^32 <= 2^(64 - s): nothing is lost */
    uint32_t un32 = (uint32_t)(nn >> 32);
    uint32_t un10 = (uint32_t)nn;
    uint32_t un1 = un10 >> 16;
    uint32_t un0 = un10 & 0xFFFFu;
    uint32_t q1 = un32 / vn1;
    uint32_t rhat = un32 - q1 * vn1;
    while (q1 > 0xFFFFu || q1 * vn0 > ((rhat << 16) | un1)) {
        --q1;
        rhat += vn1;
        if (rhat > 0xFFFFu) {
            break;
        }
    }
    uint32_t un21 = (un32 << 16) + un1 - q1 * v; /* mod 2^32: the true value is below v */
    uint32_t q0 = un21 / vn1;
    rhat = un21 - q0 * vn1;
    while (q0 > 0xFFFFu || q0 * vn0 > ((rhat << 16) | un0)) {
        --q0;
        rhat += vn1;
        if (rhat > 0xFFFFu) {
            break;
        }
    }
    *rem = ((un21 << 16) + un0 - q0 * v) >> s;
    return (q1 << 16) + q0;
}

uint64_t rc_udiv64(uint64_t n, uint64_t d, uint64_t *rem)
{
    uint32_t dh = (uint32_t)(d >> 32);
    uint32_t r;
    if (dh == 0u) {
        uint32_t dl = (uint32_t)d;
        uint32_t nh = (uint32_t)(n >> 32);
        uint32_t qh = 0;
        if (nh >= dl) {
            qh = nh / dl;
            nh -= qh * dl;
        }
        uint32_t ql = rc_udiv64_32(((uint64_t)nh << 32) | (uint32_t)n, dl, &r);
        *rem = r;
        return ((uint64_t)qh << 32) | ql;
    }
    /* d >= 2^32, so q < 2^32: divide by the top 32 bits of d (normalised), which over-estimates
     * q by at most one after the decrement below; one multiply-subtract settles it (Hacker's
     * Delight, 9-5, divDu). */
    unsigned s = (unsigned)__builtin_clz(dh);
    uint32_t v1 = (uint32_t)((d << s) >> 32);
    uint64_t q = ((uint64_t)rc_udiv64_32(n >> 1, v1, &r) << s) >> 31;
    if (q != 0u) {
        --q;
    }
    uint64_t rr = n - q * d;
    if (rr >= d) {
        ++q;
        rr -= d;
    }
    *rem = rr;
    return q;
}

int64_t rc_div_round(int64_t num, int64_t den)
{
    bool neg = (num < 0) != (den < 0);
    uint64_t n = num < 0 ? (uint64_t)0 - (uint64_t)num : (uint64_t)num;
    uint64_t d = den < 0 ? (uint64_t)0 - (uint64_t)den : (uint64_t)den;
    uint64_t r;
    uint64_t q = rc_udiv64(n, d, &r);
    if (r >= d - r) { /* r >= d/2, ties away from zero */
        q += 1u;
    }
    return neg ? -(int64_t)q : (int64_t)q;
}

int64_t rc_mul64x32_shr(int64_t a, int32_t b, unsigned s)
{
    return rc_mul64x32_shr_inl(a, b, s);
}

#define RC_UDEG_TURN 360000000LL

/* Off the control interval (parameters, console, gait planning): built for size. */
__attribute__((cold)) uint32_t rc_udeg_to_bam(int64_t angle_udeg)
{
    uint64_t mag = angle_udeg < 0 ? (uint64_t)0 - (uint64_t)angle_udeg : (uint64_t)angle_udeg;
    uint64_t m;
    (void)rc_udiv64(mag, (uint64_t)RC_UDEG_TURN, &m);
    if (angle_udeg < 0 && m != 0u) {
        m = (uint64_t)RC_UDEG_TURN - m; /* the angle modulo a turn, in [0, turn) */
    }
    /* m < 3.6e8 < 2^29, so m * 2^32 < 2^61. */
    uint64_t rem;
    uint64_t bam = rc_udiv64(m * ((uint64_t)1 << 32) + (uint64_t)(RC_UDEG_TURN / 2),
                             (uint64_t)RC_UDEG_TURN, &rem);
    return (uint32_t)(bam & 0xFFFFFFFFu); /* 2^32 wraps to 0 */
}

/* Taylor series on |x| <= pi/4 (truncation error below 1e-11), evaluated in Q32/Q34:
 *   sin x = x - x^3 Ps(z),       Ps = 1/3! - z/5! + z^2/7! - z^3/9! + z^4/11!
 *   cos x = 1 - z/2 + z^2 Pc(z), Pc = 1/4! - z/6! + z^2/8! - z^3/10! + z^4/12!,  z = x^2.
 * Coefficients in Q34; every product stays below 2^63. */
static const int64_t rc_sin_coef_q34[5] = {2863311531, -143165577, 3408704, -47343, 430};
static const int64_t rc_cos_coef_q34[5] = {715827883, -23860929, 426088, -4734, 36};

#define RC_TWO_PI_Q32 26986075409ULL /* round(2 pi * 2^32) */

static int64_t rc_horner_q34(const int64_t *coef, int64_t z_q32)
{
    int64_t acc = coef[4];
    for (int k = 3; k >= 0; --k) {
        acc = coef[k] + rc_shr_round(acc * z_q32, 32u);
    }
    return acc;
}

void rc_sincos(uint32_t angle_bam, q30_t *sin_q30, q30_t *cos_q30)
{
    uint32_t quadrant = angle_bam >> 30;
    uint32_t f = angle_bam & 0x3FFFFFFFu;          /* angle within the quadrant, 2^30 = 90 deg */
    bool upper = f > 0x20000000u;                  /* beyond 45 deg: use the complement */
    uint32_t g = upper ? 0x40000000u - f : f;      /* 0 .. 2^29 */
    /* x = g / 2^30 * pi/2 rad = g * 2 pi / 2^32; in Q32 that is g * 2 pi (< 2^31.7). */
    int64_t x_q32 = (int64_t)(((uint64_t)g * RC_TWO_PI_Q32 + ((uint64_t)1 << 31)) >> 32);
    /* x^2 < 0.62 * 2^64: form it unsigned */
    int64_t z_q32 = (int64_t)(((uint64_t)x_q32 * (uint64_t)x_q32 + ((uint64_t)1 << 31)) >> 32);
    int64_t x3_q32 = rc_shr_round(x_q32 * z_q32, 32u);
    int64_t z2_q32 = rc_shr_round(z_q32 * z_q32, 32u);
    int64_t s_q32 = x_q32 - rc_shr_round(x3_q32 * rc_horner_q34(rc_sin_coef_q34, z_q32), 34u);
    int64_t c_q32 = ((int64_t)1 << 32) - rc_shr_round(z_q32, 1u) +
                    rc_shr_round(z2_q32 * rc_horner_q34(rc_cos_coef_q34, z_q32), 34u);
    int64_t s = rc_shr_round(s_q32, 2u);
    int64_t c = rc_shr_round(c_q32, 2u);
    if (upper) {
        int64_t t = s;
        s = c;
        c = t;
    }
    int64_t sq;
    int64_t cq;
    switch (quadrant) {
    case 0u: sq = s; cq = c; break;
    case 1u: sq = c; cq = -s; break;
    case 2u: sq = -s; cq = -c; break;
    default: sq = -c; cq = s; break;
    }
    *sin_q30 = (q30_t)sq;
    *cos_q30 = (q30_t)cq;
}

int32_t rc_round_sqrt_q16(uint64_t s_q16)
{
    uint32_t r = rc_isqrt64_floor(s_q16);
    uint64_t k = r >> 8;
    uint64_t b = (k << 8) + 128u; /* (k + 0.5) µm in 1/256 µm */
    return (int32_t)(k + (s_q16 >= b * b ? 1u : 0u));
}
