/* ringclimb firmware core — vectors and rotations (see rc_vec.h). */
#include "rc_vec.h"

#include "rc_fixed.h"

int64_t rc_vec_dot_q30(const q30_t a[3], const q30_t b[3])
{
    return (int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2];
}

void rc_vec_cross_q30(const q30_t a[3], const q30_t b[3], int64_t out_q60[3])
{
    out_q60[0] = (int64_t)a[1] * b[2] - (int64_t)a[2] * b[1];
    out_q60[1] = (int64_t)a[2] * b[0] - (int64_t)a[0] * b[2];
    out_q60[2] = (int64_t)a[0] * b[1] - (int64_t)a[1] * b[0];
}

static uint64_t rc_abs64(int64_t x)
{
    return x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
}

int rc_vec_normalise(const int64_t v[3], q30_t out_q30[3])
{
    uint64_t mx = rc_abs64(v[0]);
    if (rc_abs64(v[1]) > mx) {
        mx = rc_abs64(v[1]);
    }
    if (rc_abs64(v[2]) > mx) {
        mx = rc_abs64(v[2]);
    }
    if (mx >= ((uint64_t)1 << 62)) {
        return RC_ERR_OVERFLOW;
    }
    if (mx == 0u) {
        return RC_ERR_DEGENERATE;
    }
    /* Bring the largest component to [2^30, 2^31) (shift up small vectors, down large ones) so the
     * norm has 30+ significant bits and the squares' sum stays below 2^64: from the bit length
     * of the largest component. */
    uint32_t hi = (uint32_t)(mx >> 32);
    unsigned bits = hi != 0u ? 64u - (unsigned)__builtin_clz(hi)
                             : 32u - (unsigned)__builtin_clz((uint32_t)mx);
    if (bits < 31u && mx < 16u) {
        return RC_ERR_DEGENERATE; /* a handful of LSB carries no direction */
    }
    /* |w| <= 2^31 (rounding may reach it): as magnitudes they fit uint32 */
    int64_t w[3];
    uint32_t aw[3];
    for (int i = 0; i < 3; ++i) {
        w[i] = bits > 31u ? rc_shr_round(v[i], bits - 31u) : v[i] * ((int64_t)1 << (31u - bits));
        aw[i] = (uint32_t)rc_abs64(w[i]);
    }
    uint64_t n2 = (uint64_t)aw[0] * aw[0] + (uint64_t)aw[1] * aw[1] + (uint64_t)aw[2] * aw[2];
    uint32_t n = rc_isqrt64(n2); /* >= max |w| >= 2^30 */
    /* round(w 2^30 / n), ties away from zero, exactly: the quotient (<= 2^30) is estimated from
     * one normalised reciprocal of n (n 2^e in [2^31, 2^32), e = 0 or 1, rcp = floor((2^63 - 1)
     * / (n 2^e))), at most 2 below the true one, and settled by its remainder. */
    unsigned e = (unsigned)__builtin_clz(n);
    uint32_t rem;
    uint32_t rcp = rc_udiv64_32(((uint64_t)1 << 63) - 1u, n << e, &rem);
    for (int i = 0; i < 3; ++i) {
        uint64_t num = (uint64_t)aw[i] << 30;
        uint32_t q = (uint32_t)(((uint64_t)aw[i] * rcp) >> 32) >> (1u - e);
        uint64_t r = num - (uint64_t)q * n;
        while (r >= n) {
            ++q;
            r -= n;
        }
        q += r >= (uint64_t)n - r ? 1u : 0u;
        out_q30[i] = w[i] < 0 ? -(q30_t)q : (q30_t)q;
    }
    return RC_OK;
}

void rc_mat3_col(const rc_mat3_q30_t *r, int c, q30_t out_q30[3])
{
    out_q30[0] = r->m[c];
    out_q30[1] = r->m[3 + c];
    out_q30[2] = r->m[6 + c];
}

static q30_t rc_mul_q30(q30_t a, q30_t b)
{
    return (q30_t)rc_shr_round((int64_t)a * b, 30u);
}

/* Typed poses and the start pose only, never the control interval: built for size (cold). */
__attribute__((cold)) void rc_mat3_from_euler_zyx(uint32_t roll_bam, uint32_t pitch_bam,
                                                 uint32_t yaw_bam, rc_mat3_q30_t *out)
{
    q30_t sr, cr, sp, cp, sy, cy;
    rc_sincos(roll_bam, &sr, &cr);
    rc_sincos(pitch_bam, &sp, &cp);
    rc_sincos(yaw_bam, &sy, &cy);
    q30_t spsr = rc_mul_q30(sp, sr);
    q30_t spcr = rc_mul_q30(sp, cr);
    out->m[0] = rc_mul_q30(cy, cp);
    out->m[1] = (q30_t)rc_shr_round((int64_t)cy * spsr - (int64_t)sy * cr, 30u);
    out->m[2] = (q30_t)rc_shr_round((int64_t)cy * spcr + (int64_t)sy * sr, 30u);
    out->m[3] = rc_mul_q30(sy, cp);
    out->m[4] = (q30_t)rc_shr_round((int64_t)sy * spsr + (int64_t)cy * cr, 30u);
    out->m[5] = (q30_t)rc_shr_round((int64_t)sy * spcr - (int64_t)cy * sr, 30u);
    out->m[6] = -sp;
    out->m[7] = rc_mul_q30(cp, sr);
    out->m[8] = rc_mul_q30(cp, cr);
}
