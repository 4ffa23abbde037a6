/* ringclimb firmware core — inverse kinematics and contour condition (see rc_ik.h). */
#include "rc_ik.h"

#include "rc_fixed.h"

#define RC_POS_LIMIT_UM 2000000 /* |p| components accepted by rc_ik (format headroom) */

typedef struct {
    int64_t v_q8[RC_LEGS][3];  /* leg vectors, 1/256 µm */
    int32_t rb_um[RC_LEGS][3]; /* R b_i, µm */
    uint64_t s_q16[RC_LEGS];   /* |v_i|^2 in (1/256 µm)^2 */
    int32_t len_q8[RC_LEGS];
    int32_t len_um[RC_LEGS];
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

static void rc_leg_vectors(const rc_robot_t *robot, const rc_pose_t *pose, rc_legs_t *legs)
{
    const q30_t *m = pose->r.m;
    for (int i = 0; i < RC_LEGS; ++i) {
        const int32_t *b = robot->b_um[i];
        uint64_t s = 0;
        for (int c = 0; c < 3; ++c) {
            /* R b in Q30 µm: |.| < 3 * 2^30 * 2^21 */
            int64_t rb = (int64_t)m[3 * c] * b[0] + (int64_t)m[3 * c + 1] * b[1] +
                         (int64_t)m[3 * c + 2] * b[2];
            int64_t acc = rb + (((int64_t)pose->p_um[c] - robot->a_um[i][c]) * ((int64_t)1 << 30));
            int64_t v = rc_shr_round(acc, 22u);
            legs->v_q8[i][c] = v;
            legs->rb_um[i][c] = (int32_t)rc_shr_round(rb, 30u);
            s += (uint64_t)(v * v);
        }
        legs->s_q16[i] = s;
        uint32_t r = rc_isqrt64_floor(s);
        legs->len_q8[i] = (int32_t)rc_isqrt64_round_from_floor(s, r);
        legs->len_um[i] = rc_round_sqrt_q16_from_floor(s, r);
    }
}

/* ---------------------------------------------------------------- singularity guard */

#define RC_GUARD_PIVOT_EPS ((int64_t)16) /* Q30: pivots at or below this count as zero */
/* Absolute margin (Q30 LSB) added to the shift: covers the rounding of M (|E|_2 < 6 * 2 LSB). */
#define RC_GUARD_ABS_MARGIN 64
#define RC_GUARD_ENTRY_MAX (((int64_t)1 << 31) - 1) /* PD Schur complements stay below 2^30 */

/* Entry (i, j) of a * a / 2^30, rounded, for a symmetric with |entries| < 2^31 (|acc| < 6 * 2^62
 * is not reached: the callers' entries are below 2^30 + 2, so |acc| < 6 * 2^61). */
static int64_t rc_sym_sq_entry(const int32_t a[6][6], int i, int j)
{
    int64_t acc = 0;
    for (int k = 0; k < 6; ++k) {
        acc += (int64_t)a[i][k] * a[k][j];
    }
    return rc_shr_round(acc, 30u);
}

/* The even shift that brings dmax below 2^30 (rc_sym_normalise's rule). */
static unsigned rc_norm_shift(int64_t dmax)
{
    unsigned sh = 0;
    while ((dmax >> sh) >= ((int64_t)1 << 30)) {
        sh += 2u;
    }
    return sh;
}

static int32_t rc_norm_entry(int64_t v, unsigned sh)
{
    return (int32_t)(sh > 0u ? rc_shr_round(v, sh) : v);
}

/* s = bound / cond_max^2 rounded up, plus margins for the rounding of M (relative 2^-16 on the
 * bound, RC_GUARD_ABS_MARGIN absolute). */
static int64_t rc_guard_shift(uint64_t bound_q30, uint64_t cond_max_sq)
{
    bound_q30 += (bound_q30 >> 16) + 1u;
    return (int64_t)((bound_q30 + cond_max_sq - 1u) / cond_max_sq) + RC_GUARD_ABS_MARGIN;
}

/* Is M - s I positive definite?  Symmetric Gaussian elimination on a copy; every pivot must
 * exceed RC_GUARD_PIVOT_EPS. */
static bool rc_guard_pd(const int32_t m_in[6][6], int64_t s)
{
    int32_t m[6][6];
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            m[i][j] = m_in[i][j];
        }
        int64_t d = (int64_t)m[i][i] - s;
        if (d <= RC_GUARD_PIVOT_EPS) {
            return false; /* a diagonal entry is an upper bound of the pivots to come */
        }
        m[i][i] = (int32_t)d;
    }
    for (int k = 0; k < 6; ++k) {
        int64_t piv = m[k][k];
        if (piv <= RC_GUARD_PIVOT_EPS) {
            return false;
        }
        uint64_t inv = ((uint64_t)1 << 62) / (uint64_t)piv; /* < 2^58 */
        for (int i = k + 1; i < 6; ++i) {
            /* l = m_ik / piv in Q30 */
            int64_t l = rc_mul64x32_shr_inl((int64_t)inv, (int32_t)m[i][k], 32u);
            for (int j = k + 1; j <= i; ++j) {
                /* l usually fits 32 bits: then one 32x32 product (exact either way) */
                int64_t prod = (l >= INT32_MIN && l <= INT32_MAX)
                                   ? rc_shr_round((int64_t)(int32_t)l * m[j][k], 30u)
                                   : rc_mul64x32_shr_inl(l, (int32_t)m[j][k], 30u);
                int64_t v = m[i][j] - prod;
                if (v >= RC_GUARD_ENTRY_MAX || v <= -RC_GUARD_ENTRY_MAX) {
                    return false; /* cannot happen for a positive definite matrix */
                }
                m[i][j] = (int32_t)v;
                m[j][i] = (int32_t)v;
            }
        }
    }
    return true;
}

static int rc_guard_from_legs(const rc_robot_t *robot, const rc_legs_t *legs)
{
    /* Rows of J' = r_joint * J: [r_joint * u_i, (R b_i) x u_i], units µm * 2^10. */
    int32_t jac[RC_LEGS][6];
    for (int i = 0; i < RC_LEGS; ++i) {
        uint64_t inv = ((uint64_t)1 << 62) / (uint64_t)legs->len_q8[i]; /* len >= leg_min */
        q30_t u[3];
        for (int c = 0; c < 3; ++c) {
            u[c] = (q30_t)rc_mul64x32_shr_inl((int64_t)inv, (int32_t)legs->v_q8[i][c], 32u);
        }
        const int32_t *rb = legs->rb_um[i];
        int64_t lin[3];
        int64_t ang[3];
        for (int c = 0; c < 3; ++c) {
            lin[c] = (int64_t)robot->joint_radius_um * u[c];
        }
        ang[0] = (int64_t)rb[1] * u[2] - (int64_t)rb[2] * u[1];
        ang[1] = (int64_t)rb[2] * u[0] - (int64_t)rb[0] * u[2];
        ang[2] = (int64_t)rb[0] * u[1] - (int64_t)rb[1] * u[0];
        for (int c = 0; c < 3; ++c) {
            jac[i][c] = (int32_t)rc_shr_round(lin[c], 20u);
            jac[i][3 + c] = (int32_t)rc_shr_round(ang[c], 20u);
        }
    }
    /* M = J'^T J', then normalised to Q30 with its largest diagonal in [2^28, 2^30): the
     * diagonal first (it fixes the shift), then every entry shifted as it is formed.  For a PSD
     * matrix |m_ab| <= max diagonal, so the normalised entries fit int32. */
    int64_t d[6];
    int64_t dmax = 0;
    for (int a = 0; a < 6; ++a) {
        int64_t acc = 0;
        for (int i = 0; i < RC_LEGS; ++i) {
            acc += (int64_t)jac[i][a] * jac[i][a];
        }
        d[a] = acc;
        if (acc > dmax) {
            dmax = acc;
        }
    }
    unsigned sh = rc_norm_shift(dmax);
    int32_t m[6][6];
    for (int a = 0; a < 6; ++a) {
        for (int b = 0; b <= a; ++b) {
            int64_t acc = d[a];
            if (b != a) {
                acc = 0;
                for (int i = 0; i < RC_LEGS; ++i) {
                    acc += (int64_t)jac[i][a] * jac[i][b];
                }
            }
            m[a][b] = rc_norm_entry(acc, sh);
            m[b][a] = m[a][b];
        }
    }
    /* Stage 1, cheap: lambda_max <= trace(M).  Certifies the common, well-conditioned pose. */
    uint64_t t2 = (uint64_t)robot->cond_max * (uint64_t)robot->cond_max;
    uint64_t trace_q30 = 0;
    for (int i = 0; i < 6; ++i) {
        trace_q30 += (uint64_t)m[i][i];
    }
    if (rc_guard_pd(m, rc_guard_shift(trace_q30, t2))) {
        return RC_OK;
    }
    /* Stage 2, tight: lambda_max <= ||M^4||_F^(1/4).  M2 = M^2 / 2^sh2 keeps Q30 headroom. */
    int64_t d2[6];
    int64_t d2max = 0;
    for (int i = 0; i < 6; ++i) {
        d2[i] = rc_sym_sq_entry(m, i, i);
        if (d2[i] > d2max) {
            d2max = d2[i];
        }
    }
    unsigned sh2 = rc_norm_shift(d2max);
    int32_t m2[6][6];
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j <= i; ++j) {
            m2[i][j] = rc_norm_entry(i == j ? d2[i] : rc_sym_sq_entry(m, i, j), sh2);
            m2[j][i] = m2[i][j];
        }
    }
    /* ||M4||_F^2 over all 36 entries (the off-diagonal ones twice), M4 never stored */
    uint64_t f = 0;
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j <= i; ++j) {
            int64_t e = rc_shr_round(rc_sym_sq_entry(m2, i, j), 4u); /* Q26, |e| < 2^29 */
            uint64_t e2 = (uint64_t)(e * e);                         /* Q52 */
            f += i == j ? e2 : 2u * e2;
        }
    }
    /* Each root rounded up so the bound stays an upper bound. */
    uint64_t f1 = (uint64_t)rc_isqrt64_floor(f) + 1u;           /* ||M4||_F, Q26 */
    uint64_t f2 = (uint64_t)rc_isqrt64_floor(f1 << 26) + 1u;    /* ^(1/2), Q26 */
    uint64_t f3 = (uint64_t)rc_isqrt64_floor(f2 << 26) + 1u;    /* ^(1/4), Q26 */
    /* lambda_up(M) = f3 * 2^(sh2/2), in Q30: */
    uint64_t lam_q30 = (f3 << 4) << (sh2 / 2u);
    return rc_guard_pd(m, rc_guard_shift(lam_q30, t2)) ? RC_OK : RC_ERR_SINGULAR;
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
    rc_leg_vectors(robot, pose, &legs);
    for (int i = 0; i < RC_LEGS; ++i) {
        out->len_um[i] = legs.len_um[i];
        out->len_q8[i] = legs.len_q8[i];
    }
    /* 1. stroke, exact for the held leg vector */
    uint64_t min_q8 = (uint64_t)robot->leg_min_um << 8;
    uint64_t max_q8 = (uint64_t)robot->leg_max_um << 8;
    for (int i = 0; i < RC_LEGS; ++i) {
        if (legs.s_q16[i] < min_q8 * min_q8) {
            out->leg = i;
            return RC_ERR_LEG_SHORT;
        }
        if (legs.s_q16[i] > max_q8 * max_q8) {
            out->leg = i;
            return RC_ERR_LEG_LONG;
        }
    }
    /* 2. angle to ring A's normal (0,0,1): v_z / |v| >= cos(limit) */
    int64_t cmax = robot->cos_joint_max_q30;
    for (int i = 0; i < RC_LEGS; ++i) {
        if (legs.v_q8[i][2] * RC_Q30_ONE < cmax * legs.len_q8[i]) {
            out->leg = i;
            return RC_ERR_JOINT_A;
        }
    }
    /* 3. angle to ring B's normal (third column of R) */
    q30_t zb[3];
    rc_mat3_col(&pose->r, 2, zb);
    for (int i = 0; i < RC_LEGS; ++i) {
        int64_t dot = (int64_t)zb[0] * legs.v_q8[i][0] + (int64_t)zb[1] * legs.v_q8[i][1] +
                      (int64_t)zb[2] * legs.v_q8[i][2];
        if (dot < cmax * legs.len_q8[i]) {
            out->leg = i;
            return RC_ERR_JOINT_B;
        }
    }
    /* 4. singularity guard */
    return rc_guard_from_legs(robot, &legs);
}

int rc_ik_guard(const rc_robot_t *robot, const rc_pose_t *pose)
{
    if (robot == NULL || pose == NULL || !rc_pose_in_domain(pose)) {
        return RC_ERR_ARG;
    }
    rc_legs_t legs;
    rc_leg_vectors(robot, pose, &legs);
    for (int i = 0; i < RC_LEGS; ++i) {
        if (legs.len_q8[i] < ((int32_t)1 << 20)) {
            return RC_ERR_SINGULAR; /* a leg of under 4 mm: no meaningful direction */
        }
    }
    return rc_guard_from_legs(robot, &legs);
}
