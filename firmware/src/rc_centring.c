/* ringclimb firmware core — beam-aware centring estimate (see rc_centring.h for the model, the
 * derivation and the contract).
 *
 * Notation as in the header: R the sensor radius, d_i the readings, D = d_1 + d_2 + d_3,
 * f_i = 3 d_i - D (zero sum), F2 = sum f_i^2, F3 = f_1 f_2 f_3, K9 = 27 R^2 - 2 F2,
 * M9 = 54 R^2 - F2, T = D/3 + r the mean sensor-to-centre distance, the positive root of
 *     G(T) = 108 K9 T^2 - 216 F3 T - M9^2.
 * Bounds used below (R < 2^19, 0 < d_i < 2^19, and after the check K9 > 0):
 *     F2 < 13.5 R^2 < 2^41.8;  f_i^2 <= 2/3 F2 < 9 R^2, so |f_i| < 3R < 2^20.6;
 *     (f_2 - f_3)^2 <= 2 F2 < 27 R^2, so |f_2 - f_3| < 5.2 R;
 *     |F3| <= 2 (F2/6)^1.5 < 6.75 R^3 < 2^59.8 (the extreme of a zero-sum triple: t (2, -1, -1));
 *     0 < K9 <= 27 R^2 < 2^42.8;  40.5 R^2 < M9 <= 54 R^2 < 2^43.8.
 */
#include "rc_centring.h"

#include "rc_fixed.h"

/* 1/sqrt(3) = (A + B 2^-31) 2^-31 to 2^-63: A = floor(2^31/sqrt(3)), B = round of the rest */
#define RC_INV_SQRT3_A 1239850262
#define RC_INV_SQRT3_B 543570074
#define RC_INV_108_Q31 19884108       /* round(2^31 / 108) */
#define RC_T_CAP_Q8 ((int64_t)1 << 30) /* T beyond 2^22 µm: far beyond any accepted radius */
#define RC_NEWTON_MAX 4
#define RC_STEP_DONE_Q22 ((int64_t)1 << 18) /* a Newton step below 2^-4 µm leaves < 2^-20 µm */

static uint64_t rc_uabs(int64_t x)
{
    return x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
}

/* rc_shr_round(x, s): round(x / 2^s), ties away from zero, 1 <= s <= 62 (branch-free, a few
 * instructions for a constant s). */
static inline int64_t rc_beam_shr(int64_t x, unsigned s)
{
    return rc_shr_round(x, s);
}

/* First estimate of T in 1/256 µm from the closed form of  K9 T^2 - 2 F3 T - M9^2 / 108 = 0
 * (G / 108), in units of L = 2^l >= R > L/2 so that the scaling is a shift of the exact integers
 * (Q25, int32: K = K9 / L^2 < 27, M = M9 / L^2 < 54, F = F3 / L^3, |F| < 6.75):
 *     T / L = (F + sqrt(disc)) / K            (F >= 0)
 *           = (M^2 / 108) / (sqrt(disc) - F)  (F < 0),    disc = F^2 + K M^2 / 108,
 * both free of cancellation.  Within 2^-8 µm of T in the accepted domain (K > 2); it only seeds
 * Newton.  Returns RC_ERR_DEGENERATE when T > 2^22 µm. */
static int rc_beam_estimate(int64_t r_um, int64_t k9, int64_t f3, int64_t m9, int32_t *t0_q8)
{
    unsigned l = 14u; /* R >= 2^14 */
    while (l < 19u && (r_um >> l) != 0) {
        ++l;
    }
    int32_t kq = (int32_t)rc_beam_shr(k9, 2u * l - 25u);  /* [0, 27 * 2^25) */
    int32_t mq = (int32_t)rc_beam_shr(m9, 2u * l - 25u);  /* (10, 54) * 2^25 */
    int32_t fq = (int32_t)rc_beam_shr(f3, 3u * l - 25u);  /* |.| < 6.75 * 2^25 */
    int32_t m2 = (int32_t)rc_mul64x32_shr((int64_t)mq * mq, RC_INV_108_Q31, 56u); /* M^2/108 < 27 */
    int64_t disc = (int64_t)fq * fq + (int64_t)kq * m2;   /* Q50, < 776 * 2^50 */
    int32_t sq = (int32_t)rc_isqrt64((uint64_t)disc);    /* Q25 */
    int32_t num;
    int32_t den;
    if (fq >= 0) {
        if (kq <= 0) {
            return RC_ERR_DEGENERATE; /* K < 2^-26: T > M / sqrt(108 K) L > 2^22 µm */
        }
        num = fq + sq; /* < 35 * 2^25 */
        den = kq;
    } else {
        num = m2;
        den = sq - fq; /* > 0 */
    }
    int64_t scaled = (int64_t)num * ((int64_t)1 << (l + 8u)); /* < 2^30.2 * 2^27 */
    if (scaled > RC_T_CAP_Q8 * den) {
        return RC_ERR_DEGENERATE;
    }
    *t0_q8 = (int32_t)rc_div_round(scaled, den); /* (0, 2^30] */
    return RC_OK;
}

/* Newton on G from the estimate.  G is convex and G' > 0 beyond its vertex, so from any T0 with
 * G'(T0) > 0 the first step lands at or above the positive root T+ and the next ones descend to
 * it; the other root T- satisfies T+ - T- >= T+, so a step of size e leaves an error below
 * e^2 / T+ (T+ >= 0.44 R >= 2^12.8 µm).  Stopping after a step below 2^-4 µm leaves < 2^-20 µm.
 * G(T0) / 2^32 and G'(T0) / 2^32 come from the exact integers through rc_mul64x32_shr roundings:
 * |error of G| <= 163 units, i.e. 163 * 2^32 / G' in T (< 2^-25 µm at R = 240 mm in the accepted
 * domain).  From the estimate (within 2^-8 µm in the accepted domain) one step suffices; two in
 * ~3e-4 of arbitrary inputs, all far outside it.
 * Returns T in 2^-22 µm, or RC_ERR_DEGENERATE when T leaves (0, 2^22] µm or does not settle. */
static int rc_beam_newton(int64_t k9, int64_t f3, int64_t m9, int32_t t0_q8, int64_t *t_q22)
{
    int32_t t0 = t0_q8;
    int32_t mh = (int32_t)(m9 >> 22); /* < 2^21.8 */
    int32_t ml = (int32_t)(m9 & (((int64_t)1 << 22) - 1));
    int64_t gc = rc_mul64x32_shr(m9, mh, 10u) + rc_mul64x32_shr(m9, ml, 32u); /* M9^2/2^32 */
    for (int it = 0; it < RC_NEWTON_MAX; ++it) {
        /* T = t0 / 256, 0 < t0 <= 2^30 */
        int64_t a1 = rc_mul64x32_shr(k9, t0, 11u);       /* K9 t0 / 2^11 < 2^61.8 */
        int64_t ga = 108 * rc_mul64x32_shr(a1, t0, 37u); /* 108 K9 T^2 / 2^32 < 2^61.6 */
        int64_t gb = 216 * rc_mul64x32_shr(f3, t0, 40u); /* 216 F3 T / 2^32 < 2^57.6 */
        int64_t g = ga - gb - gc;                            /* G(T) / 2^32, |.| < 2^62 */
        int64_t gp = 216 * (rc_mul64x32_shr(k9, t0, 40u) - rc_beam_shr(f3, 32u)); /* < 2^41 */
        /* |g| < 2^40 in every case seen (the estimate is close where G' is large); larger
         * residuals are scaled down with G' so that g 2^22 cannot overflow. */
        unsigned sh = 0u;
        while (sh < 23u && (rc_uabs(g) >> sh) >= ((uint64_t)1 << 40)) {
            ++sh;
        }
        if (sh > 0u) {
            g = rc_beam_shr(g, sh);
            gp = rc_beam_shr(gp, sh);
        }
        if (gp <= 0) {
            return RC_ERR_DEGENERATE; /* left of G's vertex: not near the positive root */
        }
        int64_t step_q22 = rc_div_round(g * ((int64_t)1 << 22), gp); /* |.| < 2^62 */
        int64_t t = (int64_t)t0 * ((int64_t)1 << 14) - step_q22;    /* |t0 2^14| <= 2^44 */
        if (rc_uabs(step_q22) < (uint64_t)RC_STEP_DONE_Q22) {
            *t_q22 = t;
            return RC_OK;
        }
        int64_t next = rc_beam_shr(t, 14u);
        if (next > RC_T_CAP_Q8 || next < 1) {
            return RC_ERR_DEGENERATE;
        }
        t0 = (int32_t)next;
    }
    return RC_ERR_DEGENERATE; /* not settled: only far from any accepted solution */
}

int rc_fit_beam3(const rc_robot_t *robot, const int32_t d_um[RC_SENSORS],
                 int32_t beam_half_angle_mdeg, rc_fit_out_t *out)
{
    if (robot == NULL || d_um == NULL || out == NULL) {
        return RC_ERR_ARG;
    }
    if (beam_half_angle_mdeg < RC_BEAM_HALF_ANGLE_MIN_MDEG ||
        beam_half_angle_mdeg > RC_BEAM_HALF_ANGLE_MAX_MDEG) {
        return RC_ERR_ARG;
    }
    int64_t r_um = robot->sensor_radius_um;
    int64_t fit_max = robot->fit_max_radius_um;
    if (r_um < RC_BEAM_SENSOR_RADIUS_MIN_UM || r_um >= RC_BEAM_SENSOR_RADIUS_LIMIT_UM ||
        fit_max < 1 || fit_max > RC_BEAM_FIT_MAX_LIMIT_UM) {
        return RC_ERR_RANGE;
    }
    int64_t dsum = 0;
    for (int i = 0; i < RC_SENSORS; ++i) {
        if (d_um[i] < robot->sensor_min_um || d_um[i] > robot->sensor_max_um || d_um[i] < 1 ||
            d_um[i] >= RC_BEAM_READING_LIMIT_UM) {
            return RC_ERR_RANGE;
        }
        dsum += d_um[i];
    }
    int64_t f[RC_SENSORS];
    int64_t f2 = 0;
    for (int i = 0; i < RC_SENSORS; ++i) {
        f[i] = 3 * (int64_t)d_um[i] - dsum; /* |.| < 2^20 */
        f2 += f[i] * f[i];
    }
    int64_t r2 = r_um * r_um;
    int64_t k9 = 27 * r2 - 2 * f2;
    if (k9 <= 0) {
        return RC_ERR_DEGENERATE; /* the straight-wall limit or beyond */
    }
    int64_t m9 = 54 * r2 - f2;
    int64_t f3 = f[0] * f[1] * f[2];

    int32_t t0_q8 = 0;
    int rc = rc_beam_estimate(r_um, k9, f3, m9, &t0_q8);
    if (rc != RC_OK) {
        return rc;
    }
    int64_t t_q22 = 0;
    rc = rc_beam_newton(k9, f3, m9, t0_q8, &t_q22);
    if (rc != RC_OK) {
        return rc;
    }

    /* r = T - D/3, with D/3 split as whole µm and round(2^22 * (D mod 3) / 3) */
    static const int64_t third_q22[3] = {0, 1398101, 2796203};
    uint32_t dq = (uint32_t)dsum / 3u;
    uint32_t dr = (uint32_t)dsum - 3u * dq;
    int64_t r_q22 = t_q22 - (int64_t)dq * ((int64_t)1 << 22) - third_q22[dr];
    if (r_q22 > fit_max * ((int64_t)1 << 22)) {
        return RC_ERR_DEGENERATE;
    }
    /* Now 0 < T <= fit_max + D/3 + 2^-22 < 2^21.33 µm. */
    int64_t t_q16 = rc_beam_shr(t_q22, 6u); /* < 2^37.4 */
    /* 54 R cy = F2 - 18 T f_1 - 3 f_1^2;  18 R sqrt(3) cx = 6 T (f_2 - f_3) + f_2^2 - f_3^2 */
    int64_t ny = (f2 - 3 * f[0] * f[0]) * 65536 - 18 * f[0] * t_q16;          /* < 2^62.4 */
    int64_t nx = 6 * (f[1] - f[2]) * t_q16 + (f[1] * f[1] - f[2] * f[2]) * 65536; /* < 2^61.6 */
    int64_t cy_q16 = rc_div_round(ny, 54 * r_um);
    int64_t u_q16 = rc_div_round(nx, 18 * r_um); /* sqrt(3) cx, |.| < 2^43.5 */
    int64_t cx_q24 = rc_mul64x32_shr(u_q16, RC_INV_SQRT3_A, 23u) +
                     rc_mul64x32_shr(u_q16, RC_INV_SQRT3_B, 54u); /* < 2^51 */
    int64_t cx_q8 = rc_beam_shr(cx_q24, 16u);
    int64_t cx_um = rc_beam_shr(cx_q24, 24u);
    int64_t cy_q8 = rc_beam_shr(cy_q16, 8u);
    int64_t cy_um = rc_beam_shr(cy_q16, 16u);
    if (rc_uabs(cx_um) > (uint64_t)fit_max || rc_uabs(cy_um) > (uint64_t)fit_max) {
        return RC_ERR_DEGENERATE;
    }
    if (r_q22 <= 0) {
        return RC_ERR_BEAM;
    }
    /* Cone of sensor i, times 256:
     *     (54R^2 + 3f_i^2 - F2) 256 + 18 f_i T_q8 >= 18R (3T_q8 + 256 f_i) cos(theta) */
    /* theta as a binary angle, round(mdeg 2^32 / 360000) = round(mdeg 2^27 / 11250) =
     * 11930 mdeg + round(5228 mdeg / 11250), as 2^27 = 11930 * 11250 + 5228: 32-bit only (the same
     * value as rc_udeg_to_bam(1000 mdeg), without its two 64-bit divisions) */
    uint32_t mdeg = (uint32_t)beam_half_angle_mdeg; /* 1 .. 25000 */
    uint32_t theta_bam = 11930u * mdeg + (5228u * mdeg + 5625u) / 11250u;
    q30_t sin_q30;
    q30_t cos_q30;
    rc_sincos(theta_bam, &sin_q30, &cos_q30);
    int64_t t_q8 = rc_beam_shr(t_q22, 14u); /* < 2^29.4 */
    int64_t base = 54 * r2 - f2;
    for (int i = 0; i < RC_SENSORS; ++i) {
        int64_t lhs = (base + 3 * f[i] * f[i]) * 256 + 18 * f[i] * t_q8;   /* < 2^55 */
        int64_t rhs = rc_mul64x32_shr(18 * r_um * (3 * t_q8 + 256 * f[i]), cos_q30, 30u);
        if (lhs < rhs) {
            return RC_ERR_BEAM;
        }
    }
    out->dx_um = (int32_t)cx_um;
    out->dy_um = (int32_t)cy_um;
    out->r_um = (int32_t)rc_beam_shr(r_q22, 22u);
    out->dx_q8 = (int32_t)cx_q8;
    out->dy_q8 = (int32_t)cy_q8;
    out->r_q8 = (int32_t)rc_beam_shr(r_q22, 14u);
    return RC_OK;
}
