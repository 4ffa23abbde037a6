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
    /* Bring the largest component to [2^30, 2^31) (shift up small vectors, down large ones) so the
     * norm has 30+ significant bits and the squares' sum stays below 2^64. */
    unsigned up = 0;
    unsigned down = 0;
    uint64_t m = mx;
    if (m == 0u) {
        return RC_ERR_DEGENERATE;
    }
    while (m >= ((uint64_t)1 << 31)) {
        m >>= 1;
        ++down;
    }
    while (m < ((uint64_t)1 << 30)) {
        m <<= 1;
        ++up;
    }
    if (up > 0u && mx < 16u) {
        return RC_ERR_DEGENERATE; /* a handful of LSB carries no direction */
    }
    int64_t w[3];
    for (int i = 0; i < 3; ++i) {
        w[i] = down > 0u ? rc_shr_round(v[i], down) : v[i] * ((int64_t)1 << up);
    }
    uint64_t n2 = (uint64_t)(w[0] * w[0]) + (uint64_t)(w[1] * w[1]) + (uint64_t)(w[2] * w[2]);
    uint32_t n = rc_isqrt64(n2);
    if (n == 0u) {
        return RC_ERR_DEGENERATE;
    }
    for (int i = 0; i < 3; ++i) {
        out_q30[i] = (q30_t)rc_div_round(w[i] * ((int64_t)1 << 30), (int64_t)n);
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

void rc_mat3_from_euler_zyx(uint32_t roll_bam, uint32_t pitch_bam, uint32_t yaw_bam,
                            rc_mat3_q30_t *out)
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
