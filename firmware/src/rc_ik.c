/* ringclimb firmware core — inverse kinematics and contour condition (see rc_ik.h). */
#include "rc_ik.h"

#include "rc_fixed.h"

#define RC_POS_LIMIT_UM 2000000 /* |p| components accepted by rc_ik (format headroom) */

/* |p| <= 2 m, |a|, |R b| <= |b| < 2^21 µm (ring radius <= 1 m): |v| < 4.2 m, 2^30 at 1/256 µm. */
typedef struct {
    int32_t v_q8[RC_LEGS][3];  /* leg vectors, 1/256 µm */
    int32_t rb_um[RC_LEGS][3]; /* R b_i, µm */
    uint64_t s_q16[RC_LEGS];   /* |v_i|^2 in (1/256 µm)^2 */
} rc_legs_t;

static bool rc_pose_in_domain(const rc_pose_t *pose)
{
    for (int i = 0; i < 3; ++i) {
        if (pose->p_um[i] > RC_POS_LIMIT_UM || pose->p_um[i] < -RC_POS_LIMIT_UM) {
            return false;
        }
    }
    for (int i = 0; i < 9; ++i) {
        if (pose->r.m[i] > RC_Q30_ONE || pose->r.m[i] < -RC_Q30_ONE) {
            return false;
        }
    }
    return true;
}

static void rc_leg_vectors(const rc_robot_t *robot, const rc_pose_t *pose, rc_legs_t *legs,
                           int32_t len_q8[RC_LEGS], int32_t len_um[RC_LEGS])
{
    const q30_t *m = pose->r.m;
    for (int i = 0; i < RC_LEGS; ++i) {
        const int32_t *b = robot->b_um[i];
        uint64_t s = 0;
        for (int c = 0; c < 3; ++c) {
            /* R b in Q30 µm: |.| < 3 * 2^30 * 2^21 */
            int64_t rb = (int64_t)m[3 * c] * b[0] + (int64_t)m[3 * c + 1] * b[1] +
                         (int64_t)m[3 * c + 2] * b[2];
            /* + (p - a) 2^30 as two multiply-accumulates (exact, no int32 overflow) */
            int64_t acc = rb + (int64_t)pose->p_um[c] * ((int32_t)1 << 30) +
                          (int64_t)robot->a_um[i][c] * -((int32_t)1 << 30);
            int32_t v = (int32_t)rc_shr_round(acc, 22u);
            legs->v_q8[i][c] = v;
            /* R b to the µm for the guard's Jacobian (ties up: within 1/2 µm either way) */
            legs->rb_um[i][c] = (int32_t)((rb + ((int64_t)1 << 29)) >> 30);
            s += (uint64_t)((int64_t)v * v);
        }
        legs->s_q16[i] = s;
        uint32_t r = rc_isqrt64_floor(s);
        len_q8[i] = (int32_t)rc_isqrt64_round_from_floor(s, r);
        len_um[i] = rc_round_sqrt_q16_from_floor(s, r);
    }
}

/* ---------------------------------------------------------------- singularity guard */

#define RC_GUARD_PIVOT_EPS ((int64_t)16) /* Q30: pivots at or below this count as zero */
/* Absolute margin (Q30 LSB) added to the shift: covers the rounding of M (|E|_2 < 6 * 2 LSB). */
#define RC_GUARD_ABS_MARGIN 64
#define RC_GUARD_ENTRY_MAX (((int64_t)1 << 31) - 1) /* PD Schur complements stay below 2^30 */

/* Symmetric 6x6 matrices are held as their lower triangle, row by row: (i, j), j <= i, at
 * rc_row[i] + j. */
#define RC_TRI 21
typedef int32_t rc_sym6_t[RC_TRI];
static const uint8_t rc_row[6] = {0, 1, 3, 6, 10, 15};

static int32_t rc_sym_at(const rc_sym6_t a, int i, int j)
{
    return i >= j ? a[rc_row[i] + j] : a[rc_row[j] + i];
}

/* Entry (i, j) of a * a / 2^30, rounded, for a symmetric with |entries| < 2^31 (|acc| < 6 * 2^62
 * is not reached: the callers' entries are below 2^30 + 2, so |acc| < 6 * 2^61). */
static int64_t rc_sym_sq_entry(const rc_sym6_t a, int i, int j)
{
    int64_t acc = 0;
    for (int k = 0; k < 6; ++k) {
        acc += (int64_t)rc_sym_at(a, i, k) * rc_sym_at(a, k, j);
    }
    return rc_shr_round(acc, 30u);
}

/* The even shift that brings dmax (>= 0) below 2^30 (rc_sym_normalise's rule): from its bit
 * length. */
static unsigned rc_norm_shift(int64_t dmax)
{
    uint64_t u = (uint64_t)dmax;
    uint32_t hi = (uint32_t)(u >> 32);
    unsigned bits = hi != 0u ? 64u - (unsigned)__builtin_clz(hi)
                  : (uint32_t)u != 0u ? 32u - (unsigned)__builtin_clz((uint32_t)u) : 0u;
    return bits > 30u ? (bits - 29u) & ~1u : 0u;
}

/* rc_shr_round(v, sh) (v itself for sh = 0) for a result known to fit int32; 0 < sh < 32 takes
 * the low word of the rounded 64-bit sum only. */
static inline __attribute__((always_inline)) int32_t rc_norm_entry(int64_t v, unsigned sh)
{
    if (sh == 0u) {
        return (int32_t)v;
    }
    if (sh >= 32u) {
        return (int32_t)rc_shr_round(v, sh);
    }
    uint64_t t = (uint64_t)v + ((uint64_t)1 << (sh - 1u)) + (uint64_t)(v >> 63);
    return (int32_t)(((uint32_t)t >> sh) | ((uint32_t)(t >> 32) << (32u - sh)));
}

/* s = bound / cond_max^2 rounded up, plus margins for the rounding of M (relative 2^-16 on the
 * bound, RC_GUARD_ABS_MARGIN absolute). */
static __attribute__((noinline, cold)) int64_t rc_guard_shift(uint64_t bound_q30,
                                                             uint64_t cond_max_sq)
{
    bound_q30 += (bound_q30 >> 16) + 1u;
    uint64_t r;
    return (int64_t)rc_udiv64(bound_q30 + cond_max_sq - 1u, cond_max_sq, &r) + RC_GUARD_ABS_MARGIN;
}

/* round(x / 2^s), ties rounded up, for a result known to fit int32 (1 <= s <= 62). */
static inline int32_t rc_rnd32(int64_t x, unsigned s)
{
    return (int32_t)((x + ((int64_t)1 << (s - 1u))) >> s);
}

/* 1 / d for 0 < d < 2^31 as a normalised 32-bit reciprocal: d 2^e in [2^31, 2^32) and
 * rcp = floor((2^63 - 1) / (d 2^e)) in [2^31, 2^32), so that x / d = x rcp 2^(e - 63) to within
 * a relative 2^-31.  One rc_udiv64_32. */
static uint32_t rc_recip(int32_t d, unsigned *e)
{
    *e = (unsigned)__builtin_clz((uint32_t)d);
    uint32_t rem;
    return rc_udiv64_32(((uint64_t)1 << 63) - 1u, (uint32_t)d << *e, &rem);
}

/* 2^62 / d for 0 < d < 2^31, to within a relative 2^-31 (from rc_recip): x / d in Q30 is then
 * rc_mulu64x32_shr32(rc_recip62(d), x), two 32x32->64 products. */
static uint64_t rc_recip62(int32_t d)
{
    unsigned e;
    uint32_t rcp = rc_recip(d, &e);
    return ((uint64_t)rcp << e) >> 1;
}

/* Is M - s I positive definite?  Symmetric Gaussian elimination on a copy (right-looking: the
 * Schur complement updated after every pivot); every pivot must exceed RC_GUARD_PIVOT_EPS.  The
 * multipliers l = m_ik / pivot (Q30) come from the pivot's normalised reciprocal (within 1 LSB +
 * a relative 2^-31), every update product is rounded to within 1/2 LSB.  Any multiplier size;
 * the fallback of rc_guard_pd. */
static __attribute__((cold)) bool rc_guard_pd_general(const rc_sym6_t m_in, int64_t s)
{
    rc_sym6_t m;
    for (int k = 0; k < RC_TRI; ++k) {
        m[k] = m_in[k];
    }
    for (int i = 0; i < 6; ++i) {
        int64_t d = (int64_t)m[rc_row[i] + i] - s;
        if (d <= RC_GUARD_PIVOT_EPS) {
            return false; /* a diagonal entry is an upper bound of the pivots to come */
        }
        m[rc_row[i] + i] = (int32_t)d;
    }
    for (int k = 0; k < 6; ++k) {
        int32_t piv = m[rc_row[k] + k];
        if (piv <= RC_GUARD_PIVOT_EPS) {
            return false;
        }
        unsigned e;
        uint32_t rcp = rc_recip(piv, &e);
        for (int i = k + 1; i < 6; ++i) {
            /* l = m_ik / piv in Q30: m_ik rcp / 2^(33 - e), |l| < 2^58 */
            int64_t l = rc_mul64x32_shr((int64_t)rcp, m[rc_row[i] + k], 33u - e);
            for (int j = k + 1; j <= i; ++j) {
                int64_t v = m[rc_row[i] + j] - rc_mul64x32_shr(l, m[rc_row[j] + k], 30u);
                if (v >= RC_GUARD_ENTRY_MAX || v <= -RC_GUARD_ENTRY_MAX) {
                    return false; /* cannot happen for a positive definite matrix */
                }
                m[rc_row[i] + j] = (int32_t)v;
            }
        }
    }
    return true;
}

/* The same test in Crout (dot-product) form, for the usual case: each entry of L D L^T is formed
 * once, as one int64 sum of products, and rounded once.  w_ik = (M - s I)_ik - sum_{t<k} l_it w_kt
 * (Q30, w_kk the pivot), l_ik = w_ik / w_kk (Q29, from the pivot's normalised reciprocal, within
 * 1 LSB).  Returns 1 (positive definite: every pivot > RC_GUARD_PIVOT_EPS), 0 (a pivot is not),
 * or -1 when a value leaves the ranges that keep every sum below 2^63 (|l| < 2, |w_ik| < 2^30
 * below the diagonal, pivots < 2^31): the caller then runs rc_guard_pd_general. */
static int rc_guard_pd_crout(const rc_sym6_t a, int64_t s)
{
    int32_t w[RC_TRI];
    int32_t l[RC_TRI];
    for (int k = 0; k < 6; ++k) {
        const int32_t *wk = &w[rc_row[k]];
        const int32_t *lk = &l[rc_row[k]];
        /* the pivot: |d0 2^29| < 2^60, each |l w| < 2^60, at most 5 of them */
        int64_t dot = 0;
        for (int t = 0; t < k; ++t) {
            dot += (int64_t)lk[t] * wk[t];
        }
        int64_t d0 = (int64_t)a[rc_row[k] + k] - s; /* s > 0: d0 < 2^31 */
        if (d0 <= RC_GUARD_PIVOT_EPS) {
            return 0; /* a diagonal entry bounds its pivot: dot >= 0 (l and w share signs) */
        }
        int64_t pv = (d0 * ((int64_t)1 << 29) - dot + ((int64_t)1 << 28)) >> 29;
        if (pv <= RC_GUARD_PIVOT_EPS) {
            return 0;
        }
        if (k == 5) {
            return 1;
        }
        if (pv > INT32_MAX) {
            return -1;
        }
        uint64_t inv = rc_recip62((int32_t)pv); /* l (Q29) = w inv / 2^33 */
        for (int i = k + 1; i < 6; ++i) {
            const int32_t *li = &l[rc_row[i]];
            dot = 0;
            for (int t = 0; t < k; ++t) {
                dot += (int64_t)li[t] * wk[t];
            }
            int64_t v = ((int64_t)a[rc_row[i] + k] * ((int64_t)1 << 29) - dot +
                         ((int64_t)1 << 28)) >> 29;
            if (v >= ((int64_t)1 << 30) || v <= -((int64_t)1 << 30)) {
                return -1;
            }
            int32_t wv = (int32_t)v;
            w[rc_row[i] + k] = wv;
            uint32_t uw = wv < 0 ? 0u - (uint32_t)wv : (uint32_t)wv;
            /* round(uw inv / 2^33) from the two partial products (the low word only carries) */
            uint64_t lo = (uint64_t)(uint32_t)inv * uw;
            uint64_t hi = (uint64_t)(uint32_t)(inv >> 32) * uw + (lo >> 32);
            uint64_t la = (hi + 1u) >> 1;
            if (la >= ((uint64_t)1 << 30)) {
                return -1;
            }
            l[rc_row[i] + k] = wv < 0 ? -(int32_t)la : (int32_t)la;
        }
    }
    return 1;
}

static __attribute__((noinline, cold)) bool rc_guard_pd(const rc_sym6_t m, int64_t s)
{
    int rc = rc_guard_pd_crout(m, s);
    return rc < 0 ? rc_guard_pd_general(m, s) : rc == 1;
}

/* Stage 2 of the guard, tight: lambda_max <= ||M^4||_F^(1/4), in Q30.  M2 = M^2 / 2^sh2 keeps Q30
 * headroom.  Kept out of line and returning the bound only: its matrices are on the stack only
 * while it runs, not under the positive-definiteness test that follows. */
static __attribute__((noinline, cold)) uint64_t rc_guard_tight_bound(const rc_sym6_t m)
{
    int64_t d2[6];
    int64_t d2max = 0;
    for (int i = 0; i < 6; ++i) {
        d2[i] = rc_sym_sq_entry(m, i, i);
        if (d2[i] > d2max) {
            d2max = d2[i];
        }
    }
    unsigned sh2 = rc_norm_shift(d2max);
    rc_sym6_t m2;
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j <= i; ++j) {
            m2[rc_row[i] + j] = rc_norm_entry(i == j ? d2[i] : rc_sym_sq_entry(m, i, j), sh2);
        }
    }
    /* ||M4||_F^2 over all 36 entries (the off-diagonal ones twice), M4 never stored */
    uint64_t f = 0;
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j <= i; ++j) {
            int64_t e = rc_shr_round(rc_sym_sq_entry(m2, i, j), 4u); /* Q26, |e| < 2^29 */
            uint64_t e2 = (uint64_t)(e * e);                          /* Q52 */
            f += i == j ? e2 : 2u * e2;
        }
    }
    /* Each root rounded up so the bound stays an upper bound. */
    uint64_t f1 = (uint64_t)rc_isqrt64_floor(f) + 1u;           /* ||M4||_F, Q26 */
    uint64_t f2 = (uint64_t)rc_isqrt64_floor(f1 << 26) + 1u;    /* ^(1/2), Q26 */
    uint64_t f3 = (uint64_t)rc_isqrt64_floor(f2 << 26) + 1u;    /* ^(1/4), Q26 */
    /* lambda_up(M) = f3 * 2^(sh2/2), in Q30: */
    return (f3 << 4) << (sh2 / 2u);
}

/* Stage 0 of the guard, coarse and without elimination: a 13-bit Jacobian, its exact Gram matrix
 * and Gershgorin's discs, with a rigorous bound on the rounding.  Returns true when it proves
 * cond(J) < cond_max; false decides nothing (the exact stages follow).
 *
 * J* = 2^(13 - k) * J' (J' = r_joint J, rows [r_joint u_i, (R b_i) x u_i], cond(J*) = cond(J)),
 * k = bitlen(r_joint) + 1 >= 13, so r_joint < 2^(k - 1), and the stage gives up unless every
 * |(R b_i)_c| <= 2^(k - 1) (it holds when the joints lie within the joint radius).  Held:
 *   u^_i = trunc(2^13 floor(v_i / 2^m) / (L_i >> m)), L_i = len_q8 (|L_i - |v_i|| <= 1/2),
 *        m = bitlen(L_i) - 16: |u^_ic - 2^13 u_ic| <= 2^13 (1 + (1 + 2^-6)) / 2^15 + 1 < 1.6
 *        (1/2^15 each for the floors of v and L, < 1 for the truncation; the leg vector's own
 *        rounding, 2^-9 µm against |v| >= 4 mm, adds < 0.02);
 *   row i of J^ = [floor(r_joint u^_i / 2^k), floor((R b_i)_um x u^_i / 2^k)].
 * (The floors by 2^k are exact: the high word of (x 2^(32 - k)) y.)
 * Entry errors against J*: translation < 1 + 1/2 * 1.6 = 1.8; rotation < 1 + 2 * 1/2 * 1.6 +
 * 2^(13 - k) |(R b rounding, 1/2 µm a component) x u| < 1 + 1.6 + 1 = 3.6.  So ||J^ - J*||_2
 * <= ||.||_F < sqrt(18 (1.8^2 + 3.6^2)) < 18 < phi = 24.  Every |J^ entry| < 2^13 (|u^| < 2^13
 * + 3, |R b| <= sqrt(3) 2^(k - 1)), so M^ = J^T J^ is exact in int32 (|m_ij| < 6 2^26) and positive
 * semidefinite.  Gershgorin: lambda_min(M^) >= lo = min_i(m_ii - r_i), lambda_max(M^) <= hi =
 * min(trace, max_i(m_ii + r_i)), r_i = sum_{j != i} |m_ij|.  With S >= sqrt(hi) >=
 * sigma_max(J^): c^2 lo > (S + phi (1 + c))^2 gives c (sigma_min(J^) - phi) > S + phi >=
 * sigma_max(J*), i.e. cond(J) < c. */
#define RC_GUARD_FAST_PHI 24
static __attribute__((noinline)) bool rc_guard_fast(const rc_robot_t *robot, const rc_legs_t *legs,
                                                    const int32_t len_q8[RC_LEGS])
{
    int32_t rho = robot->joint_radius_um;
    if (rho <= 0) {
        return false;
    }
    unsigned k = 33u - (unsigned)__builtin_clz((uint32_t)rho); /* bitlen(r_joint) + 1 */
    if (k < 13u || k > 31u) {
        return false;
    }
    /* floor(x y / 2^k) as the high word of (x 2^(32 - k)) y: exact, one product */
    unsigned sh = 32u - k;
    int32_t rho_s = (int32_t)((uint32_t)rho << sh);
    uint32_t half = (uint32_t)1 << (k - 1u);
    uint32_t out = 0; /* bit k or above set: some |(R b)_c| > 2^(k - 1) */
    int32_t jt[6][RC_LEGS];
    for (int i = 0; i < RC_LEGS; ++i) {
        int32_t len = len_q8[i];
        if (len < ((int32_t)1 << 20)) {
            return false;
        }
        unsigned m = 16u - (unsigned)__builtin_clz((uint32_t)len); /* bitlen(len) - 16 */
        int32_t lh = len >> m;
        const int32_t *v = legs->v_q8[i];
        int32_t u0 = (int32_t)((uint32_t)(v[0] >> m) << 13) / lh;
        int32_t u1 = (int32_t)((uint32_t)(v[1] >> m) << 13) / lh;
        int32_t u2 = (int32_t)((uint32_t)(v[2] >> m) << 13) / lh;
        const int32_t *rb = legs->rb_um[i];
        out |= ((uint32_t)rb[0] + half) | ((uint32_t)rb[1] + half) | ((uint32_t)rb[2] + half);
        int32_t b0 = (int32_t)((uint32_t)rb[0] << sh);
        int32_t b1 = (int32_t)((uint32_t)rb[1] << sh);
        int32_t b2 = (int32_t)((uint32_t)rb[2] << sh);
        jt[0][i] = (int32_t)(((int64_t)rho_s * u0) >> 32);
        jt[1][i] = (int32_t)(((int64_t)rho_s * u1) >> 32);
        jt[2][i] = (int32_t)(((int64_t)rho_s * u2) >> 32);
        jt[3][i] = (int32_t)(((int64_t)b1 * u2 + (int64_t)b2 * -u1) >> 32);
        jt[4][i] = (int32_t)(((int64_t)b2 * u0 + (int64_t)b0 * -u2) >> 32);
        jt[5][i] = (int32_t)(((int64_t)b0 * u1 + (int64_t)b1 * -u0) >> 32);
    }
    if ((out >> k) != 0u) {
        return false;
    }
    /* M^ entry by entry, only what the discs need: the diagonal and the sums r_i (r_a gets
     * |m_ab| from its own row, b < a, and from the rows after it). */
    uint32_t d[6];
    uint32_t r[6];
    for (int a = 0; a < 6; ++a) {
        const int32_t *ja = jt[a];
        uint32_t ra = 0;
        for (int b = 0; b < a; ++b) {
            const int32_t *jb = jt[b];
            int32_t x = ja[0] * jb[0] + ja[1] * jb[1] + ja[2] * jb[2] + ja[3] * jb[3] +
                        ja[4] * jb[4] + ja[5] * jb[5];
            uint32_t ax = x < 0 ? 0u - (uint32_t)x : (uint32_t)x;
            ra += ax;
            r[b] += ax;
        }
        r[a] = ra;
        d[a] = (uint32_t)(ja[0] * ja[0] + ja[1] * ja[1] + ja[2] * ja[2] + ja[3] * ja[3] +
                          ja[4] * ja[4] + ja[5] * ja[5]);
    }
    /* |d - r_i| < 2^31: int32; d + r_i, the trace < 2^32 */
    int32_t lo = INT32_MAX;
    uint32_t hi = 0;
    uint32_t tr = 0;
    for (int i = 0; i < 6; ++i) {
        int32_t l = (int32_t)(d[i] - r[i]);
        tr += d[i];
        lo = l < lo ? l : lo;
        hi = d[i] + r[i] > hi ? d[i] + r[i] : hi;
    }
    if (lo <= 0) {
        return false;
    }
    hi = hi < tr ? hi : tr; /* >= 1: lo > 0 */
    /* S >= sqrt(hi) without a root: from y >= sqrt(hi), (y + ceil(hi / y)) / 2 rounded up is
     * again >= sqrt(hi) (y + hi / y >= 2 sqrt(hi)) and closer; y0 = 2^ceil(bitlen / 2) is within
     * a factor 2 above, two steps within 2.5 % (plus the roundings up). */
    unsigned hb = 32u - (unsigned)__builtin_clz(hi);
    uint32_t y = (uint32_t)1 << ((hb + 1u) / 2u);
    y = (y + (hi + y - 1u) / y + 1u) / 2u;
    y = (y + (hi + y - 1u) / y + 1u) / 2u;
    uint64_t sq = (uint64_t)y + (uint64_t)RC_GUARD_FAST_PHI * (1u + (uint64_t)robot->cond_max);
    uint64_t c2 = (uint64_t)robot->cond_max * (uint64_t)robot->cond_max;
    return (uint64_t)lo * c2 > sq * sq;
}

/* x . y of two 6-vectors, exact in int64 (6 products, one multiply-accumulate each). */
static inline int64_t rc_dot6(const int32_t x[6], const int32_t y[6])
{
    return (int64_t)x[0] * y[0] + (int64_t)x[1] * y[1] + (int64_t)x[2] * y[2] +
           (int64_t)x[3] * y[3] + (int64_t)x[4] * y[4] + (int64_t)x[5] * y[5];
}

/* M = J'^T J' normalised to Q30 (below).  Out of line so that J' is off the stack before the
 * positive-definiteness tests run. */
static __attribute__((noinline, cold)) void rc_guard_matrix(const rc_robot_t *robot,
                                                      const rc_legs_t *legs,
                                                      const int32_t len_q8[RC_LEGS], rc_sym6_t m)
{
    /* Rows of J' = r_joint * J: [r_joint * u_i, (R b_i) x u_i], units µm * 2^10; held by
     * columns (jt[a][i] = J'_ia) so that the Gram entries below are stride-1 dot products. */
    int32_t jt[6][RC_LEGS];
    for (int i = 0; i < RC_LEGS; ++i) {
        /* u = v / |v| in Q30 from the reciprocal of the length (within 1 LSB) */
        uint64_t inv = rc_recip62(len_q8[i]);
        q30_t u[3];
        for (int c = 0; c < 3; ++c) {
            u[c] = (q30_t)rc_mulu64x32_shr32(inv, legs->v_q8[i][c]); /* |.| <= 2^30 */
        }
        const int32_t *rb = legs->rb_um[i];
        int64_t ang[3];
        ang[0] = (int64_t)rb[1] * u[2] - (int64_t)rb[2] * u[1];
        ang[1] = (int64_t)rb[2] * u[0] - (int64_t)rb[0] * u[2];
        ang[2] = (int64_t)rb[0] * u[1] - (int64_t)rb[1] * u[0];
        for (int c = 0; c < 3; ++c) {
            jt[c][i] = rc_rnd32((int64_t)robot->joint_radius_um * u[c], 20u);
            jt[3 + c][i] = rc_rnd32(ang[c], 20u);
        }
    }
    /* M = J'^T J', then normalised to Q30 with its largest diagonal in [2^28, 2^30): the
     * diagonal first (it fixes the shift), then every entry shifted as it is formed.  For a PSD
     * matrix |m_ab| <= max diagonal, so the normalised entries fit int32. */
    int64_t d[6];
    int64_t dmax = 0;
    for (int a = 0; a < 6; ++a) {
        int64_t acc = rc_dot6(jt[a], jt[a]);
        d[a] = acc;
        if (acc > dmax) {
            dmax = acc;
        }
    }
    unsigned sh = rc_norm_shift(dmax);
    for (int a = 0; a < 6; ++a) {
        int32_t *row = &m[rc_row[a]];
        for (int b = 0; b < a; ++b) {
            row[b] = rc_norm_entry(rc_dot6(jt[a], jt[b]), sh);
        }
        row[a] = rc_norm_entry(d[a], sh);
    }
}

static int rc_guard_from_legs(const rc_robot_t *robot, const rc_legs_t *legs,
                              const int32_t len_q8[RC_LEGS])
{
    /* Stage 0, coarse (see rc_guard_fast): decides the usual pose; the exact stages below, built
     * for size (cold), run for the poses it cannot decide. */
    if (rc_guard_fast(robot, legs, len_q8)) {
        return RC_OK;
    }
    rc_sym6_t m;
    rc_guard_matrix(robot, legs, len_q8, m);
    uint64_t t2 = (uint64_t)robot->cond_max * (uint64_t)robot->cond_max;
    /* Stage 1: lambda_max <= trace(M). */
    uint64_t trace_q30 = 0;
    for (int i = 0; i < 6; ++i) {
        trace_q30 += (uint64_t)m[rc_row[i] + i];
    }
    if (rc_guard_pd(m, rc_guard_shift(trace_q30, t2))) {
        return RC_OK;
    }
    /* Stage 2, tight (see rc_guard_tight_bound) */
    return rc_guard_pd(m, rc_guard_shift(rc_guard_tight_bound(m), t2)) ? RC_OK : RC_ERR_SINGULAR;
}

int rc_ik(const rc_robot_t *robot, const rc_pose_t *pose, rc_ik_out_t *out)
{
    if (robot == NULL || pose == NULL || out == NULL) {
        return RC_ERR_ARG;
    }
    out->leg = -1;
    if (!rc_pose_in_domain(pose)) {
        for (int i = 0; i < RC_LEGS; ++i) {
            out->len_um[i] = 0;
            out->len_q8[i] = 0;
        }
        return RC_ERR_RANGE;
    }
    rc_legs_t legs;
    rc_leg_vectors(robot, pose, &legs, out->len_q8, out->len_um);
    /* 1. stroke, exact for the held leg vector */
    uint64_t min_q8 = (uint64_t)robot->leg_min_um << 8;
    uint64_t max_q8 = (uint64_t)robot->leg_max_um << 8;
    uint64_t min_s = min_q8 * min_q8;
    uint64_t max_s = max_q8 * max_q8;
    for (int i = 0; i < RC_LEGS; ++i) {
        if (legs.s_q16[i] < min_s) {
            out->leg = i;
            return RC_ERR_LEG_SHORT;
        }
        if (legs.s_q16[i] > max_s) {
            out->leg = i;
            return RC_ERR_LEG_LONG;
        }
    }
    /* 2. angle to ring A's normal (0,0,1): v_z / |v| >= cos(limit) */
    int32_t cmax = robot->cos_joint_max_q30;
    for (int i = 0; i < RC_LEGS; ++i) {
        if ((int64_t)legs.v_q8[i][2] * RC_Q30_ONE < (int64_t)cmax * out->len_q8[i]) {
            out->leg = i;
            return RC_ERR_JOINT_A;
        }
    }
    /* 3. angle to ring B's normal (third column of R) */
    const q30_t *m = pose->r.m;
    for (int i = 0; i < RC_LEGS; ++i) {
        const int32_t *v = legs.v_q8[i];
        int64_t dot = (int64_t)m[2] * v[0] + (int64_t)m[5] * v[1] + (int64_t)m[8] * v[2];
        if (dot < (int64_t)cmax * out->len_q8[i]) {
            out->leg = i;
            return RC_ERR_JOINT_B;
        }
    }
    /* 4. singularity guard */
    return rc_guard_from_legs(robot, &legs, out->len_q8);
}

int rc_ik_guard(const rc_robot_t *robot, const rc_pose_t *pose)
{
    if (robot == NULL || pose == NULL || !rc_pose_in_domain(pose)) {
        return RC_ERR_ARG;
    }
    rc_legs_t legs;
    int32_t len_q8[RC_LEGS];
    int32_t len_um[RC_LEGS];
    rc_leg_vectors(robot, pose, &legs, len_q8, len_um);
    for (int i = 0; i < RC_LEGS; ++i) {
        if (len_q8[i] < ((int32_t)1 << 20)) {
            return RC_ERR_SINGULAR; /* a leg of under 4 mm: no meaningful direction */
        }
    }
    return rc_guard_from_legs(robot, &legs, len_q8);
}
