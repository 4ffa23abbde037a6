/* ringclimb firmware core — circle-fit centring (see rc_fit.h). */
#include "rc_fit.h"

#include "rc_fixed.h"

#define RC_INV_SQRT3_Q31 1239850262 /* round(2^31 / sqrt(3)) */
#define RC_RHO_LIMIT_UM ((int32_t)1 << 19)

static uint64_t rc_uabs(int64_t x)
{
    return x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
}

/* |num| / den for |num| < 2^60, 0 < den < 2^42, as num = q den + r (q, r >= 0 for the magnitude):
 * round(|num| 2^s / den) = q 2^s + round(r 2^s / den) for s <= 22 (r 2^s < 2^64), ties away from
 * zero.  Exact, without libgcc's 64-bit division. */
typedef struct {
    uint64_t q;
    uint64_t r;
    uint64_t den;
} rc_quot_t;

static rc_quot_t rc_quot(uint64_t num, uint64_t den)
{
    rc_quot_t d;
    d.den = den;
    d.q = rc_udiv64(num, den, &d.r);
    return d;
}

static uint64_t rc_quot_scaled(const rc_quot_t *d, unsigned s)
{
    uint64_t r;
    uint64_t f = rc_udiv64(d->r << s, d->den, &r);
    f += r >= d->den - r ? 1u : 0u;
    return (d->q << s) + f;
}

static int64_t rc_signed(uint64_t mag, bool neg)
{
    return neg ? -(int64_t)mag : (int64_t)mag;
}

int rc_fit_circle3(const rc_robot_t *robot, const int32_t d_um[RC_SENSORS], rc_fit_out_t *out)
{
    if (robot == NULL || d_um == NULL || out == NULL) {
        return RC_ERR_ARG;
    }
    int32_t rho[RC_SENSORS];
    for (int i = 0; i < RC_SENSORS; ++i) {
        if (d_um[i] < robot->sensor_min_um || d_um[i] > robot->sensor_max_um) {
            return RC_ERR_RANGE;
        }
        int64_t r = (int64_t)robot->sensor_radius_um - d_um[i];
        if (r >= RC_RHO_LIMIT_UM || r <= -RC_RHO_LIMIT_UM) {
            return RC_ERR_RANGE;
        }
        rho[i] = (int32_t)r;
    }
    int32_t r1 = rho[0];
    int32_t r2 = rho[1];
    int32_t r3 = rho[2];
    int64_t s1 = (int64_t)r1 * r1;
    int64_t ka = s1 - (int64_t)r2 * r2; /* |.| < 2^38 */
    int64_t kb = s1 - (int64_t)r3 * r3;
    int64_t det = 2 * ((int64_t)r1 * r2 + (int64_t)r1 * r3 + (int64_t)r2 * r3); /* |.| < 2^41 */
    int64_t nu = ka * (2 * r1 + r3) - kb * (2 * r1 + r2); /* |.| < 2^60 */
    int64_t ny = kb * r2 + ka * r3;
    if (det == 0) {
        return RC_ERR_DEGENERATE;
    }
    if (det < 0) {
        det = -det;
        nu = -nu;
        ny = -ny;
    }
    /* Centre within fit_max_radius: |dy| <= Rmax and |dx| = |u|/sqrt(3) <= Rmax (tested as
     * |u| <= 2 Rmax first, exactly after the division). Rmax * det < 2^21 * 2^41. */
    uint64_t lim = (uint64_t)robot->fit_max_radius_um * (uint64_t)det;
    if (rc_uabs(ny) > lim || rc_uabs(nu) > 2u * lim) {
        return RC_ERR_DEGENERATE;
    }
    /* one quotient of ny by det gives dy both to the µm and to 1/256 µm */
    rc_quot_t qy = rc_quot(rc_uabs(ny), (uint64_t)det);
    int64_t dy_um = rc_signed(qy.q + (qy.r >= qy.den - qy.r ? 1u : 0u), ny < 0);
    int64_t dy_q8 = rc_signed(rc_quot_scaled(&qy, 8u), ny < 0);
    rc_quot_t qu = rc_quot(rc_uabs(nu), (uint64_t)det);
    int64_t u_q22 = rc_signed(rc_quot_scaled(&qu, 22u), nu < 0);
    /* dx = u / sqrt(3): round(|u| c / 2^s) for s = 45 and 53 (c = 2^31 / sqrt(3)) from the top
     * of one product, h = floor(|u| c / 2^32): below bit 32 nothing can carry into the rounding */
    uint64_t ua = rc_uabs(u_q22); /* < 2^45 */
    uint64_t h = (ua >> 32) * (uint64_t)RC_INV_SQRT3_Q31 +
                 (((uint64_t)(uint32_t)ua * (uint64_t)RC_INV_SQRT3_Q31) >> 32);
    int64_t dx_q8 = rc_signed((h + ((uint64_t)1 << 12)) >> 13, u_q22 < 0);
    int64_t dx_um = rc_signed((h + ((uint64_t)1 << 20)) >> 21, u_q22 < 0);
    /* |dx_q8| <= 2 Rmax / sqrt(3) 2^8 < 2^29.3, |r1 2^8 - dy_q8| < 2^27 + 2^29: int32 squares */
    int32_t ex = (int32_t)dx_q8;
    int32_t ey = (int32_t)((int64_t)r1 * 256 - dy_q8);
    uint64_t s_q16 = (uint64_t)((int64_t)ex * ex) + (uint64_t)((int64_t)ey * ey);
    uint32_t root = rc_isqrt64_floor(s_q16); /* one root, both roundings */
    int32_t r_um = rc_round_sqrt_q16_from_floor(s_q16, root);
    if (rc_uabs(dx_um) > (uint64_t)robot->fit_max_radius_um || r_um > robot->fit_max_radius_um) {
        return RC_ERR_DEGENERATE;
    }
    out->dx_um = (int32_t)dx_um;
    out->dy_um = (int32_t)dy_um;
    out->r_um = r_um;
    out->dx_q8 = (int32_t)dx_q8;
    out->dy_q8 = (int32_t)dy_q8;
    out->r_q8 = (int32_t)rc_isqrt64_round_from_floor(s_q16, root);
    return RC_OK;
}
