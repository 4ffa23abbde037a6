/* Compiled hot paths of the HIL plant (hil/plant), float64.
 *
 * This is simulator code, not firmware: it uses double and libm freely. Each function is a
 * line-by-line translation of a Python reference that stays in the tree and is what the tests
 * compare against (tests/test_plant_native.py):
 *
 *   pg_signed_distance  hil.plant.structures.LocalTube.signed_distance
 *   pg_ray_hit          hil.plant.structures.LocalTube.ray_hit (cylinder hit + refine_hit)
 *   pg_cone_range       hil.plant.sensors.UltrasonicModel._cone_range
 *   pg_cone_range_all   the same without pruning the rough cone's rays: the definition
 *                       pg_cone_range equals bit for bit (its reference in the tests)
 *   pg_ring_gap         hil.plant.plant.Plant._gap (before the bark bound is subtracted)
 *   pg_fk_solve         hil.plant.kinematics.PoseSolver.solve
 *
 * A local tube is passed as one array of doubles (layout PG_* below, written by
 * hil/plant/native.py): c0, t0, k0, n1, n2 (3 each), r0, dr0, s0, k0.k0, smooth flag,
 * number of bark modes, then the modes as amp[n], m[n], kz[n], phase[n].
 * Matrices are row-major 3x3; ray and point arrays are (n, 3) row-major.
 */
#include <math.h>
#include <stddef.h>

#include "plantgeo.h"

#define PG_C0 0
#define PG_T0 3
#define PG_K0 6
#define PG_N1 9
#define PG_N2 12
#define PG_R0 15
#define PG_DR0 16
#define PG_S0 17
#define PG_KK 18
#define PG_SMOOTH 19
#define PG_NMODES 20
#define PG_MODES 21

int pg_abi_version(void);
int pg_tube_layout(int64_t *out, int n);
void pg_signed_distance(const double *tube, const double *x, int n, int bark, double *out);
void pg_ray_hit(const double *tube, const double *q, int q_per_ray, const double *D, int n,
                int newton_steps, double *out);
double pg_cone_range(const double *tube, const double *q, const double *b, const double *z,
                     const double *interior, int n_interior, const double *boundary_rough,
                     int n_boundary_rough, const double *boundary, int n_boundary,
                     double cos_half, int rough);
double pg_cone_range_all(const double *tube, const double *q, const double *b, const double *z,
                         const double *interior, int n_interior, const double *boundary_rough,
                         int n_boundary_rough, const double *boundary, int n_boundary,
                         double cos_half, int rough);
double pg_ring_gap(const double *tube, const double *p, const double *R, const double *circle,
                   int n, double inner);
int pg_fk_solve(const double *base, const double *moving, double rho, const double *L,
                const double *p0, const double *R0, double tol, int max_iter, double max_step,
                double max_step_cos, double *det_sign, double *p_out, double *R_out,
                int *iterations, double *residual);

int pg_abi_version(void) { return 3; }

/* The packed tube's offsets PG_C0 .. PG_MODES in that order (the tests compare them with what
 * hil/plant/native.py packs); returns how many. */
int pg_tube_layout(int64_t *out, int n)
{
    static const int64_t layout[] = {PG_C0, PG_T0, PG_K0, PG_N1,     PG_N2,     PG_R0,
                                     PG_DR0, PG_S0, PG_KK, PG_SMOOTH, PG_NMODES, PG_MODES};
    int m = (int)(sizeof layout / sizeof layout[0]);
    for (int i = 0; i < m && i < n; ++i) {
        out[i] = layout[i];
    }
    return m;
}

static inline double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void radial(const double *tube, const double *x, double *u_out, double *rv, double *rho)
{
    const double *c0 = tube + PG_C0, *t0 = tube + PG_T0, *k0 = tube + PG_K0;
    double w[3] = {x[0] - c0[0], x[1] - c0[1], x[2] - c0[2]};
    double u0 = dot3(w, t0);
    double kk = tube[PG_KK];
    double u;
    if (kk == 0.0) {
        u = u0;
        for (int i = 0; i < 3; ++i) {
            rv[i] = w[i] - u0 * t0[i];
        }
    } else {
        double wk = dot3(w, k0);
        double u2 = u0 * u0;
        double den = 1.0 + 1.5 * kk * u2 - wk;
        if (!(den >= 0.2)) {
            den = isnan(den) ? den : 0.2; /* np.maximum keeps a NaN */
        }
        u = u0 + u0 * (wk - 0.5 * kk * u2) / den;
        for (int i = 0; i < 3; ++i) {
            rv[i] = w[i] - u * (t0[i] + 0.5 * u * k0[i]);
        }
    }
    *u_out = u;
    *rho = sqrt(dot3(rv, rv));
}

static double surface_radius(const double *tube, double u, const double *rv)
{
    double r = tube[PG_R0] + tube[PG_DR0] * u;
    int n = (int)tube[PG_NMODES];
    if (n > 0) {
        const double *amp = tube + PG_MODES, *m = amp + n, *kz = m + n, *ph = kz + n;
        double phi = atan2(dot3(rv, tube + PG_N2), dot3(rv, tube + PG_N1));
        double s = tube[PG_S0] + u;
        double acc = 0.0;
        for (int k = 0; k < n; ++k) {
            acc += cos(phi * m[k] + s * kz[k] + ph[k]) * amp[k];
        }
        r += acc;
    }
    return r;
}

void pg_signed_distance(const double *tube, const double *x, int n, int bark, double *out)
{
    for (int i = 0; i < n; ++i) {
        double u, rv[3], rho;
        radial(tube, x + 3 * i, &u, rv, &rho);
        out[i] = bark ? rho - surface_radius(tube, u, rv) : rho - (tube[PG_R0] + tube[PG_DR0] * u);
    }
}

static double cylinder_hit(const double *tube, const double *q, const double *D)
{
    const double *c0 = tube + PG_C0, *t0 = tube + PG_T0;
    double w[3] = {q[0] - c0[0], q[1] - c0[1], q[2] - c0[2]};
    double wt = dot3(w, t0), dt = dot3(D, t0);
    double wp[3], Dp[3];
    for (int i = 0; i < 3; ++i) {
        wp[i] = w[i] - wt * t0[i];
        Dp[i] = D[i] - dt * t0[i];
    }
    double a = dot3(Dp, Dp);
    double b = dot3(wp, Dp);
    double c = dot3(wp, wp) - tube[PG_R0] * tube[PG_R0];
    if (c <= 0.0) {
        return 0.0;
    }
    double disc = b * b - a * c;
    if (!(disc >= 0.0) || !(a > 1e-12)) {
        return NAN;
    }
    double t = (-b - sqrt(disc)) / a;
    return t >= 0.0 ? t : NAN;
}

/* The end of a Newton step of refine_hit: t + step, step = -g/dg (when dg < -0.05) clamped
 * to ±1 cm, then max(·, 0). Every operation is monotone in g (dg < 0), so g ∈ [g_lo, g_hi]
 * puts the result in [newton_end(t, g_lo, dg), newton_end(t, g_hi, dg)] (rounding included). */
static double newton_end(double t, double g, double dg)
{
    double step = dg < -0.05 ? -g / dg : 0.0;
    if (step > 0.01) {
        step = 0.01;
    } else if (step < -0.01) {
        step = -0.01;
    }
    t = t + step;
    if (t < 0.0) { /* np.maximum(t, 0): a NaN stays NaN */
        t = 0.0;
    }
    return t;
}

static double refine_hit(const double *tube, const double *q, const double *D, double t,
                         int newton_steps)
{
    for (int k = 0; k < newton_steps; ++k) {
        double x[3] = {q[0] + t * D[0], q[1] + t * D[1], q[2] + t * D[2]};
        double u, rv[3], rho;
        radial(tube, x, &u, rv, &rho);
        t = newton_end(t, rho - surface_radius(tube, u, rv), dot3(rv, D) / rho);
    }
    return t;
}

static double ray_hit1(const double *tube, const double *q, const double *D, int newton_steps)
{
    double t = cylinder_hit(tube, q, D);
    if (tube[PG_SMOOTH] != 0.0) {
        return t;
    }
    return refine_hit(tube, q, D, t, newton_steps);
}

void pg_ray_hit(const double *tube, const double *q, int q_per_ray, const double *D, int n,
                int newton_steps, double *out)
{
    for (int i = 0; i < n; ++i) {
        out[i] = ray_hit1(tube, q_per_ray ? q + 3 * i : q, D + 3 * i, newton_steps);
    }
}

static void ray_of(const double *coef, const double *basis, double *out)
{
    for (int i = 0; i < 3; ++i) {
        out[i] = coef[0] * basis[i] + coef[1] * basis[3 + i] + coef[2] * basis[6 + i];
    }
}

/* ---- the rough cone: the minimum over rays of one Newton step on the bark ----------------- */

/* Ray i of the rough cone's set: the interior rays, the boundary rays, then the foot direction
 * (when it lies in the cone). */
static void rough_ray(int i, const double *basis, const double *foot, const double *interior,
                      int n_interior, const double *boundary_rough, double *D)
{
    if (i < n_interior) {
        ray_of(interior + 3 * i, basis, D);
    } else if (foot == NULL) {
        ray_of(boundary_rough + 3 * (i - n_interior), basis, D);
    } else {
        D[0] = foot[0];
        D[1] = foot[1];
        D[2] = foot[2];
    }
}

/* The definition: every ray's refined hit (ray_hit1 with one Newton step), the first smallest
 * that is not NaN. */
static double cone_rough_all(const double *tube, const double *q, const double *basis,
                             const double *foot, int foot_in, const double *interior,
                             int n_interior, const double *boundary_rough, int n_boundary_rough)
{
    double best = NAN;
    int n_rays = n_interior + n_boundary_rough + (foot_in ? 1 : 0);
    for (int i = 0; i < n_rays; ++i) {
        double D[3];
        rough_ray(i, basis, i < n_interior + n_boundary_rough ? NULL : foot, interior,
                  n_interior, boundary_rough, D);
        double t = ray_hit1(tube, q, D, 1);
        if (!isnan(t) && (isnan(best) || t < best)) {
            best = t;
        }
    }
    return best;
}


#define PG_MAX_CONE_RAYS 512
#define PG_MAX_MODES 256
#define PG_BARK_SANE 1e100 /* bound on |tube parameters|, |u| and rho: cos's argument is finite */
#define PG_BARK_MARGIN 1e-9 /* m, added to every bound on the bark (they are rigorous already) */
#define PG_COS_ARG_MAX 1e6 /* |argument| up to which cos_poly's error is bounded */
/* |cos_poly(x) - cos(x)| for |x| ≤ PG_COS_ARG_MAX: the first omitted Taylor term at
 * |r| ≤ π + 1e-9, r^16/16! < 4.31e-6, the reduction's error (≤ 1e-14 (|x| + 1) ≤ 1.1e-8), the
 * coefficients' and Horner's rounding (< 1e-14) and libm's cos (1 ulp) */
#define PG_COS_POLY_ERR 5e-6

/* cos(x) for |x| ≤ PG_COS_ARG_MAX, to within PG_COS_POLY_ERR: x reduced by the nearest
 * multiple of 2π (|r| ≤ π + |x|·1e-15; the error of r is below |x|·2e-16 + 2.3e-16), then the
 * Taylor polynomial of degree 14. */
static double cos_poly(double x)
{
    double k = (double)(int)(x * 0.15915494309189535 + (x >= 0.0 ? 0.5 : -0.5));
    double r = x - k * 6.283185307179586;
    double r2 = r * r;
    return 1.0 + r2 * (-0.5 + r2 * (4.1666666666666664e-02 + r2 * (-1.3888888888888889e-03 +
           r2 * (2.4801587301587302e-05 + r2 * (-2.7557319223985893e-07 +
           r2 * (2.0876756987868100e-09 + r2 * -1.1470745597729725e-11))))));
}

/* One ray of the rough cone between the tiers of cone_rough_pruned. */
struct cone_ray {
    double lb, ub, r, t, u, rho, dg, rv[3];
};

/* The bark's modes for tier 1: in decreasing |amp|, with the sums of |amp| from each on, and
 * the bound on the error of a sum of cos_poly terms against the computed bark. */
struct cone_bark {
    int n, order[PG_MAX_MODES];
    double rest[PG_MAX_MODES + 1], err;
    double rest_err[PG_MAX_MODES]; /* rest[j + 1] + err */
};

/* Tier 1 of cone_rough_pruned on ray p: the modes in decreasing |amp| with cos_poly for cos,
 * the ones not evaluated yet bounded by their |amp|, stopping as soon as that proves p's value
 * above bound. Returns 0 then; 1 with p->lb, p->ub within ~2·A·PG_COS_POLY_ERR/|dg| of each
 * other; -1 when an argument is too large for cos_poly (p keeps its tier-0 lb). */
static int bark_tier1(const double *tube, const struct cone_bark *cb, struct cone_ray *p,
                      double bound)
{
    int n = cb->n;
    const double *amp = tube + PG_MODES, *m = amp + n, *kz = m + n, *ph = kz + n;
    double phi = atan2(dot3(p->rv, tube + PG_N2), dot3(p->rv, tube + PG_N1));
    double s = tube[PG_S0] + p->u;
    /* the value exceeds bound about when the bark's upper bound is below H (never when
     * bound - t ≥ 0.01, the largest step): a cheap test before the rigorous one */
    double lim = bound - p->t;
    double H = lim < 0.01 ? (p->rho - p->r) + lim * p->dg : -INFINITY;
    double acc = 0.0;
    for (int j = 0; j < n; ++j) {
        int k = cb->order[j];
        double x = phi * m[k] + s * kz[k] + ph[k];
        if (!(fabs(x) <= PG_COS_ARG_MAX)) {
            return -1;
        }
        acc += cos_poly(x) * amp[k];
        double hi = acc + cb->rest_err[j];
        if (hi < H && j + 1 < n && newton_end(p->t, p->rho - (p->r + hi), p->dg) > bound) {
            return 0;
        }
    }
    p->lb = newton_end(p->t, p->rho - (p->r + (acc + cb->err)), p->dg);
    p->ub = newton_end(p->t, p->rho - (p->r + (acc - cb->err)), p->dg);
    return 1;
}

/* cone_rough_all without evaluating the bark of rays that cannot be the minimum.
 *
 * A ray's refined hit is newton_end(t, g, dg) with g = rho - surface_radius(u, rv) at the
 * cylinder hit. surface_radius is r = r0 + dr0·u plus acc = Σ amp_k cos(·), a sum of n terms;
 * newton_end is monotone in g, and the computed g in acc (rounding is monotone), so bounds on
 * the computed acc give bounds lb ≤ value ≤ ub. Three tiers, each skipping the rays whose lb
 * exceeds `bound`, the smallest value or upper bound seen so far (≥ the minimum):
 *  0. no trigonometry: |acc| ≤ A = Σ|amp_k| (|cos| ≤ 1); when dg ≥ -0.05 the step is 0 and
 *     the value exact without the bark;
 *  1. acc to within A·PG_COS_POLY_ERR with a polynomial for cos (bark_tier1), first on the
 *     rays of smallest tier-0 lb, which sets a tight bound early;
 *  2. the exact value, by refine_hit's very operations on the very operands.
 * Every ray skipped is strictly larger than the minimum. The minimum is then taken over the
 * evaluated values in the original ray order, so the result (ties and the sign of a zero
 * included) is the bit-for-bit cone_rough_all. Bounded parameters (|·| ≤ PG_BARK_SANE,
 * checked per tube, and |u|, rho per ray) keep every intermediate finite, so an evaluated
 * value is never NaN when one of its bounds is used; a tube outside them, or too many rays or
 * modes, runs cone_rough_all. */
static double cone_rough_pruned(const double *tube, const double *q, const double *basis,
                                const double *foot, int foot_in, const double *interior,
                                int n_interior, const double *boundary_rough,
                                int n_boundary_rough)
{
    int n_rays = n_interior + n_boundary_rough + (foot_in ? 1 : 0);
    int n_modes = (int)tube[PG_NMODES];
    int sane = n_modes > 0 && n_modes <= PG_MAX_MODES && tube[PG_SMOOTH] == 0.0 &&
               n_rays > 0 && n_rays <= PG_MAX_CONE_RAYS;
    for (int k = 0; sane && k < PG_MODES + 4 * n_modes; ++k) {
        sane = k == PG_SMOOTH || k == PG_NMODES || fabs(tube[k]) <= PG_BARK_SANE; /* not NaN */
    }
    if (!sane) {
        return cone_rough_all(tube, q, basis, foot, foot_in, interior, n_interior,
                              boundary_rough, n_boundary_rough);
    }
    const double *amp = tube + PG_MODES;
    struct cone_bark cb;
    cb.n = n_modes;
    for (int k = 0; k < n_modes; ++k) { /* insertion sort by decreasing |amp| */
        int j = k;
        while (j > 0 && fabs(amp[cb.order[j - 1]]) < fabs(amp[k])) {
            cb.order[j] = cb.order[j - 1];
            --j;
        }
        cb.order[j] = k;
    }
    cb.rest[n_modes] = 0.0;
    for (int j = n_modes - 1; j >= 0; --j) {
        cb.rest[j] = cb.rest[j + 1] + fabs(amp[cb.order[j]]);
    }
    /* |computed bark| ≤ the sum of |amp| in the original order ≤ A (the sums' orders differ by
     * less than 2n·eps relative) */
    double A = cb.rest[0] * (1.0 + 1e-15 * (double)n_modes) + PG_BARK_MARGIN;
    /* and the rounding of the n products and sums and of rest[] (2n·eps relative) */
    cb.err = cb.rest[0] * (PG_COS_POLY_ERR + 1e-15 * (double)n_modes) + PG_BARK_MARGIN;
    for (int j = 0; j < n_modes; ++j) {
        cb.rest_err[j] = cb.rest[j + 1] + cb.err;
    }

    struct cone_ray ray[PG_MAX_CONE_RAYS];
    int pend[PG_MAX_CONE_RAYS]; /* rays whose value needs the bark, in ray order */
    double val[PG_MAX_CONE_RAYS]; /* NaN: missed, or skipped */
    unsigned char tier1[PG_MAX_CONE_RAYS]; /* tier 1 done */
    enum { N_SEED = 4 };
    int seed[N_SEED]; /* the pending rays of smallest tier-0 lb, in increasing lb */
    double bound = INFINITY;
    int n_pend = 0, n_seed = 0;
    for (int i = 0; i < n_rays; ++i) {
        double D[3];
        rough_ray(i, basis, i < n_interior + n_boundary_rough ? NULL : foot, interior,
                  n_interior, boundary_rough, D);
        val[i] = NAN;
        double t = cylinder_hit(tube, q, D);
        if (isnan(t)) {
            continue; /* refine_hit keeps the NaN */
        }
        struct cone_ray *p = &ray[i];
        double x[3] = {q[0] + t * D[0], q[1] + t * D[1], q[2] + t * D[2]};
        radial(tube, x, &p->u, p->rv, &p->rho);
        p->t = t;
        p->dg = dot3(p->rv, D) / p->rho;
        if (!(p->dg < -0.05)) { /* no step: the bark does not enter */
            val[i] = newton_end(t, 0.0, p->dg);
            if (val[i] < bound) {
                bound = val[i];
            }
            continue;
        }
        p->r = tube[PG_R0] + tube[PG_DR0] * p->u; /* surface_radius's first line */
        /* (the tier-0 upper bound, t + 6 mm/|dg| or so, would not help) */
        p->lb = newton_end(t, p->rho - (p->r + A), p->dg);
        if (!(fabs(p->u) <= PG_BARK_SANE) || !(p->rho <= PG_BARK_SANE)) {
            p->lb = -INFINITY; /* straight to tier 2 */
        }
        pend[n_pend++] = i;
        tier1[i] = 0;
        int j = n_seed < N_SEED ? n_seed++ : N_SEED;
        while (j > 0 && ray[seed[j - 1]].lb > p->lb) {
            if (j < N_SEED) {
                seed[j] = seed[j - 1];
            }
            --j;
        }
        if (j < N_SEED) {
            seed[j] = i;
        }
    }
    /* tier 1: the seeds, then the other pending rays in ray order */
    for (int j = 0; j < n_seed + n_pend; ++j) {
        int i = j < n_seed ? seed[j] : pend[j - n_seed];
        struct cone_ray *p = &ray[i];
        if (tier1[i] || p->lb > bound || p->lb == -INFINITY) {
            continue;
        }
        tier1[i] = 1;
        int st = bark_tier1(tube, &cb, p, bound);
        if (st == 0) {
            p->lb = INFINITY; /* larger than the minimum */
        } else if (st == 1 && p->ub < bound) {
            bound = p->ub;
        }
    }
    /* tier 2 */
    for (int j = 0; j < n_pend; ++j) {
        struct cone_ray *p = &ray[pend[j]];
        if (p->lb > bound) {
            continue;
        }
        double v = newton_end(p->t, p->rho - surface_radius(tube, p->u, p->rv), p->dg);
        val[pend[j]] = v;
        if (v < bound) {
            bound = v;
        }
    }
    double best = NAN;
    for (int i = 0; i < n_rays; ++i) {
        if (!isnan(val[i]) && (isnan(best) || val[i] < best)) {
            best = val[i];
        }
    }
    return best;
}

/* The cone's frame at apex q: the ray basis (axis b, ring normal z, their cross product), the
 * radial decomposition of q, and the foot of the perpendicular onto the centre line with whether
 * it lies inside the cone. */
typedef struct {
    double basis[9];
    double u, rv[3], rho;
    double foot[3];
    int foot_in;
} cone_frame_t;

static void cone_frame(const double *tube, const double *q, const double *b, const double *z,
                       double cos_half, cone_frame_t *c)
{
    const double basis[9] = {b[0], b[1], b[2], z[0], z[1], z[2], b[1] * z[2] - b[2] * z[1],
                             b[2] * z[0] - b[0] * z[2], b[0] * z[1] - b[1] * z[0]};
    for (int i = 0; i < 9; ++i) {
        c->basis[i] = basis[i];
    }
    radial(tube, q, &c->u, c->rv, &c->rho);
    for (int i = 0; i < 3; ++i) {
        c->foot[i] = -c->rv[i] / c->rho;
    }
    c->foot_in = dot3(c->foot, b) >= cos_half;
}

#define PG_MAX_BOUNDARY 4096

double pg_cone_range(const double *tube, const double *q, const double *b, const double *z,
                     const double *interior, int n_interior, const double *boundary_rough,
                     int n_boundary_rough, const double *boundary, int n_boundary,
                     double cos_half, int rough)
{
    cone_frame_t cf;
    cone_frame(tube, q, b, z, cos_half, &cf);
    const double *basis = cf.basis, *foot = cf.foot, *rv = cf.rv;
    double u = cf.u, rho = cf.rho;
    int foot_in = cf.foot_in;
    if (rough) {
        return cone_rough_pruned(tube, q, basis, foot, foot_in, interior, n_interior,
                                 boundary_rough, n_boundary_rough);
    }
    if (foot_in) {
        double gap = rho - surface_radius(tube, u, rv);
        return gap > 0.0 ? gap / sqrt(1.0 + tube[PG_DR0] * tube[PG_DR0]) : 0.0;
    }
    if (n_boundary <= 0 || n_boundary > PG_MAX_BOUNDARY) {
        return NAN;
    }
    double t[PG_MAX_BOUNDARY];
    int j = -1;
    for (int i = 0; i < n_boundary; ++i) {
        double D[3];
        ray_of(boundary + 3 * i, basis, D);
        t[i] = cylinder_hit(tube, q, D);
        if (!isnan(t[i]) && (j < 0 || t[i] < t[j])) {
            j = i;
        }
    }
    if (j < 0) {
        return NAN;
    }
    int exact = tube[PG_SMOOTH] != 0.0;
    double f[3] = {NAN, NAN, NAN};
    for (int it = 0; it < 4; ++it) {
        int idx[3] = {(j - 1 + n_boundary) % n_boundary, j, (j + 1) % n_boundary};
        for (int k = 0; k < 3; ++k) {
            if (exact) {
                f[k] = t[idx[k]];
            } else {
                double D[3];
                ray_of(boundary + 3 * idx[k], basis, D);
                f[k] = refine_hit(tube, q, D, t[idx[k]], 2);
            }
        }
        if (isnan(f[1]) || !(f[1] > f[0] || f[1] > f[2])) {
            break;
        }
        j = f[0] < f[2] ? idx[0] : idx[2];
    }
    double fm = f[0], f0 = f[1], fp = f[2];
    if (isnan(f0)) {
        double m = NAN; /* np.nanmin of the three */
        for (int k = 0; k < 3; ++k) {
            if (!isnan(f[k]) && (isnan(m) || f[k] < m)) {
                m = f[k];
            }
        }
        return m;
    }
    double den = fm - 2.0 * f0 + fp;
    if (isfinite(fm) && isfinite(fp) && den > 0.0) {
        f0 -= (fp - fm) * (fp - fm) / (8.0 * den);
    }
    return f0;
}

#define PG_MAX_GAP 4096

double pg_ring_gap(const double *tube, const double *p, const double *R, const double *circle,
                   int n, double inner)
{
    if (n <= 0 || n > PG_MAX_GAP) {
        return NAN;
    }
    double d[PG_MAX_GAP];
    int j = 0;
    for (int i = 0; i < n; ++i) {
        double c = circle[i], s = circle[n + i];
        double x[3];
        for (int k = 0; k < 3; ++k) {
            x[k] = p[k] + inner * (R[3 * k + 0] * c + R[3 * k + 1] * s);
        }
        pg_signed_distance(tube, x, 1, 0, &d[i]);
        if (d[i] < d[j] || (isnan(d[i]) && !isnan(d[j]))) { /* np.argmin: first NaN wins */
            j = i;
        }
    }
    double fm = d[(j - 1 + n) % n], f0 = d[j], fp = d[(j + 1) % n];
    double den = fm - 2.0 * f0 + fp;
    return den > 0.0 ? f0 - (fp - fm) * (fp - fm) / (8.0 * den) : f0;
}

/* LU with partial pivoting (as LAPACK's getrf); returns 0, or -1 on an exactly zero pivot.
 * A is overwritten; *det gets the determinant. */
static int lu_solve6(double A[6][6], double *bvec, double *det)
{
    double d = 1.0;
    for (int c = 0; c < 6; ++c) {
        int piv = c;
        double best = fabs(A[c][c]);
        for (int r = c + 1; r < 6; ++r) {
            if (fabs(A[r][c]) > best) {
                best = fabs(A[r][c]);
                piv = r;
            }
        }
        if (A[piv][c] == 0.0) {
            *det = 0.0;
            return -1;
        }
        if (piv != c) {
            for (int k = 0; k < 6; ++k) {
                double tmp = A[c][k];
                A[c][k] = A[piv][k];
                A[piv][k] = tmp;
            }
            double tmp = bvec[c];
            bvec[c] = bvec[piv];
            bvec[piv] = tmp;
            d = -d;
        }
        d *= A[c][c];
        for (int r = c + 1; r < 6; ++r) {
            double f = A[r][c] / A[c][c];
            A[r][c] = f;
            for (int k = c + 1; k < 6; ++k) {
                A[r][k] -= f * A[c][k];
            }
            bvec[r] -= f * bvec[c];
        }
    }
    for (int r = 5; r >= 0; --r) {
        double acc = bvec[r];
        for (int k = r + 1; k < 6; ++k) {
            acc -= A[r][k] * bvec[k];
        }
        bvec[r] = acc / A[r][r];
    }
    *det = d;
    return 0;
}

static double det6(double J[6][6])
{
    double A[6][6];
    double bvec[6] = {0};
    double d;
    for (int r = 0; r < 6; ++r) {
        for (int c = 0; c < 6; ++c) {
            A[r][c] = J[r][c];
        }
    }
    (void)lu_solve6(A, bvec, &d);
    return d;
}

static void rodrigues(double wx, double wy, double wz, double *M)
{
    double a2 = wx * wx + wy * wy + wz * wz;
    double c1, c2;
    if (a2 < 1e-8) {
        c1 = 1.0 - a2 / 6.0 + a2 * a2 / 120.0;
        c2 = 0.5 - a2 / 24.0 + a2 * a2 / 720.0;
    } else {
        double a = sqrt(a2);
        c1 = sin(a) / a;
        c2 = (1.0 - cos(a)) / a2;
    }
    M[0] = 1.0 - c2 * (wy * wy + wz * wz);
    M[1] = -c1 * wz + c2 * wx * wy;
    M[2] = c1 * wy + c2 * wx * wz;
    M[3] = c1 * wz + c2 * wx * wy;
    M[4] = 1.0 - c2 * (wx * wx + wz * wz);
    M[5] = -c1 * wx + c2 * wy * wz;
    M[6] = -c1 * wy + c2 * wx * wz;
    M[7] = c1 * wx + c2 * wy * wz;
    M[8] = 1.0 - c2 * (wx * wx + wy * wy);
}

/* Status codes (hil/plant/native.py names them): 0 ok, 1 singular Jacobian, 2 no convergence,
 * 3 crossed a singularity, 4 moved too far, 5 turned too far. */
int pg_fk_solve(const double *base, const double *moving, double rho, const double *L,
                const double *p0, const double *R0, double tol, int max_iter, double max_step,
                double max_step_cos, double *det_sign, double *p_out, double *R_out,
                int *iterations, double *residual)
{
    double p[3] = {p0[0], p0[1], p0[2]};
    double R[9];
    for (int i = 0; i < 9; ++i) {
        R[i] = R0[i];
    }
    double J[6][6];
    double det0 = *det_sign;
    int it = 0;
    double res = INFINITY;
    for (;;) {
        double rb[6][3], v[6][3], f[6];
        res = 0.0;
        for (int i = 0; i < 6; ++i) {
            const double *bi = moving + 3 * i;
            for (int k = 0; k < 3; ++k) {
                rb[i][k] = R[3 * k] * bi[0] + R[3 * k + 1] * bi[1] + R[3 * k + 2] * bi[2];
                v[i][k] = rb[i][k] + (p[k] - base[3 * i + k]);
            }
            f[i] = sqrt(dot3(v[i], v[i])) - L[i];
            double af = fabs(f[i]);
            if (isnan(af) || af > res) {
                res = isnan(res) ? res : af;
            }
        }
        if (res < tol || it == max_iter || !isfinite(res)) {
            break;
        }
        double rhs[6];
        for (int i = 0; i < 6; ++i) {
            double len = f[i] + L[i];
            double u[3] = {v[i][0] / len, v[i][1] / len, v[i][2] / len};
            J[i][0] = u[0];
            J[i][1] = u[1];
            J[i][2] = u[2];
            J[i][3] = (rb[i][1] * u[2] - rb[i][2] * u[1]) / rho;
            J[i][4] = (rb[i][2] * u[0] - rb[i][0] * u[2]) / rho;
            J[i][5] = (rb[i][0] * u[1] - rb[i][1] * u[0]) / rho;
            rhs[i] = -f[i];
        }
        double A[6][6];
        for (int r = 0; r < 6; ++r) {
            for (int c = 0; c < 6; ++c) {
                A[r][c] = J[r][c];
            }
        }
        double d;
        if (lu_solve6(A, rhs, &d) != 0) {
            *iterations = it;
            *residual = res;
            return 1;
        }
        if (it == 0 && det0 == 0.0) {
            det0 = d;
        }
        for (int k = 0; k < 3; ++k) {
            p[k] += rhs[k];
        }
        double M[9], Rn[9];
        rodrigues(rhs[3] / rho, rhs[4] / rho, rhs[5] / rho, M);
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
                Rn[3 * r + c] = M[3 * r] * R[c] + M[3 * r + 1] * R[3 + c] + M[3 * r + 2] * R[6 + c];
            }
        }
        for (int i = 0; i < 9; ++i) {
            R[i] = Rn[i];
        }
        ++it;
    }
    *iterations = it;
    *residual = res;
    if (!(res < tol)) {
        return 2;
    }
    if (it > 0) {
        double det1 = det6(J);
        if (det0 == 0.0 || copysign(1.0, det0) != copysign(1.0, det1)) {
            *det_sign = 0.0;
            return 3;
        }
        *det_sign = copysign(1.0, det1);
    }
    double dp[3] = {p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]};
    if (dot3(dp, dp) > max_step * max_step) {
        return 4;
    }
    double tr = 0.0;
    for (int i = 0; i < 9; ++i) {
        tr += R[i] * R0[i];
    }
    if (0.5 * (tr - 1.0) < max_step_cos) {
        return 5;
    }
    for (int k = 0; k < 3; ++k) {
        p_out[k] = p[k];
    }
    for (int i = 0; i < 9; ++i) {
        R_out[i] = R[i];
    }
    return 0;
}

/* ---- per-ring entry points on a pose buffer [p(3), R(9) row-major] ------------------------- */

/* (declared in plantgeo.h: plantstep.c calls them) */

static void mat_vec(const double *R, const double *v, double *out)
{
    for (int i = 0; i < 3; ++i) {
        out[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
    }
}

/* hil.plant.sensors.UltrasonicModel.true_range (apex_and_axis, then the model) */
double pg_sensor_range(const double *tube, const double *pose, const double *dir, double mount,
                       int beam_axis, int steps, const double *interior, int n_interior,
                       const double *boundary_rough, int n_boundary_rough,
                       const double *boundary, int n_boundary, double cos_half, int rough)
{
    const double *p = pose, *R = pose + 3;
    double e[3];
    mat_vec(R, dir, e);
    double q[3] = {p[0] + mount * e[0], p[1] + mount * e[1], p[2] + mount * e[2]};
    double b[3] = {-e[0], -e[1], -e[2]};
    if (beam_axis) {
        return ray_hit1(tube, q, b, steps);
    }
    double z[3] = {R[2], R[5], R[8]};
    return pg_cone_range(tube, q, b, z, interior, n_interior, boundary_rough, n_boundary_rough,
                         boundary, n_boundary, cos_half, rough);
}

/* hil.plant.plant.Plant._pad_gaps: rays from the pads' rest positions inward */
void pg_pad_gaps(const double *tube, const double *pose, const double *pad_dirs, int n,
                 double inner, double *out)
{
    const double *p = pose, *R = pose + 3;
    for (int i = 0; i < n; ++i) {
        double e[3];
        mat_vec(R, pad_dirs + 3 * i, e);
        double q[3] = {p[0] + inner * e[0], p[1] + inner * e[1], p[2] + inner * e[2]};
        double D[3] = {-e[0], -e[1], -e[2]};
        out[i] = ray_hit1(tube, q, D, 2);
    }
}

double pg_pose_gap(const double *tube, const double *pose, const double *circle, int n,
                   double inner)
{
    return pg_ring_gap(tube, pose, pose + 3, circle, n, inner);
}

/* hil.plant.plant.Plant._update_section, one anchor: Newton on (C(u) − p)·z = 0 from u, then
 * the section in ring coordinates.  out = [u, x, y]. */
int pg_section(const double *tube, const double *pose, double u, double *out)
{
    const double *p = pose, *R = pose + 3;
    const double *c0 = tube + PG_C0, *t0 = tube + PG_T0, *k0 = tube + PG_K0;
    double z[3] = {R[2], R[5], R[8]};
    double d[3] = {c0[0] - p[0], c0[1] - p[1], c0[2] - p[2]};
    double a0 = dot3(d, z), a1 = dot3(t0, z), a2 = dot3(k0, z);
    for (int k = 0; k < 8; ++k) {
        double f = a0 + u * (a1 + 0.5 * a2 * u);
        double fp = a1 + a2 * u;
        double du = fabs(fp) > 1e-3 ? -f / fp : 0.0;
        u += du;
        if (fabs(du) < 1e-13) {
            break;
        }
    }
    double c[3];
    for (int i = 0; i < 3; ++i) {
        c[i] = c0[i] + (t0[i] * u + k0[i] * (0.5 * u * u)) - p[i];
    }
    out[0] = u;
    out[1] = R[0] * c[0] + R[3] * c[1] + R[6] * c[2]; /* Rᵀ c */
    out[2] = R[1] * c[0] + R[4] * c[1] + R[7] * c[2];
    return 0;
}

static void mat_mul(const double *A, const double *B, double *out) /* A B */
{
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            out[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
        }
    }
}

static void mat_tmul(const double *A, const double *B, double *out) /* Aᵀ B */
{
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            out[3 * r + c] = A[r] * B[c] + A[3 + r] * B[3 + c] + A[6 + r] * B[6 + c];
        }
    }
}

static void mat_mult(const double *A, const double *B, double *out) /* A Bᵀ */
{
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            out[3 * r + c] = A[3 * r] * B[3 * c] + A[3 * r + 1] * B[3 * c + 1] +
                             A[3 * r + 2] * B[3 * c + 2];
        }
    }
}

/* hil.plant.plant.Plant._place_free + _set_pose's polar step: the free ring's pose relative to
 * the base ring, the seed (constant-velocity prediction from prev_rel when use_prev), FK, and
 * the new world pose with one Newton-Schulz step.  rel_out = [p_rel, R_rel] before the move
 * (the next tick's prev_rel); free_out = the new free pose (only written on success). */
int pg_place_free(const double *base_pose, const double *free_pose, const double *prev_rel,
                  int use_prev, const double *a, const double *b, double rho, const double *L,
                  double tol, int max_iter, double max_step, double max_step_cos,
                  double *det_sign, double *rel_out, double *free_out, int *iterations,
                  double *residual)
{
    const double *pb = base_pose, *Rb = base_pose + 3, *pf = free_pose, *Rf = free_pose + 3;
    double dpf[3] = {pf[0] - pb[0], pf[1] - pb[1], pf[2] - pb[2]};
    double p_rel[3], R_rel[9];
    p_rel[0] = Rb[0] * dpf[0] + Rb[3] * dpf[1] + Rb[6] * dpf[2];
    p_rel[1] = Rb[1] * dpf[0] + Rb[4] * dpf[1] + Rb[7] * dpf[2];
    p_rel[2] = Rb[2] * dpf[0] + Rb[5] * dpf[1] + Rb[8] * dpf[2];
    mat_tmul(Rb, Rf, R_rel);
    double p_seed[3], R_seed[9];
    if (use_prev) {
        double tmp[9];
        for (int i = 0; i < 3; ++i) {
            p_seed[i] = 2.0 * p_rel[i] - prev_rel[i];
        }
        mat_mult(R_rel, prev_rel + 3, tmp); /* R_rel prevᵀ */
        mat_mul(tmp, R_rel, R_seed);
    } else {
        for (int i = 0; i < 3; ++i) {
            p_seed[i] = p_rel[i];
        }
        for (int i = 0; i < 9; ++i) {
            R_seed[i] = R_rel[i];
        }
    }
    for (int i = 0; i < 3; ++i) {
        rel_out[i] = p_rel[i];
    }
    for (int i = 0; i < 9; ++i) {
        rel_out[3 + i] = R_rel[i];
    }
    double ps[3], Rs[9];
    int status = pg_fk_solve(a, b, rho, L, p_seed, R_seed, tol, max_iter, max_step,
                             max_step_cos, det_sign, ps, Rs, iterations, residual);
    if (status != 0) {
        return status;
    }
    double Rw[9], RtR[9], M[9];
    mat_vec(Rb, ps, free_out);
    for (int i = 0; i < 3; ++i) {
        free_out[i] += pb[i];
    }
    mat_mul(Rb, Rs, Rw);
    /* R ← 0.5 R (3 I − Rᵀ R) */
    mat_tmul(Rw, Rw, RtR);
    for (int i = 0; i < 9; ++i) {
        M[i] = (i % 4 == 0 ? 3.0 : 0.0) - RtR[i];
    }
    mat_mul(Rw, M, free_out + 3);
    for (int i = 0; i < 9; ++i) {
        free_out[3 + i] *= 0.5;
    }
    return 0;
}

/* pg_cone_range evaluating the bark on every ray of the rough cone (cone_rough_all): the
 * definition the pruned pg_cone_range must equal bit for bit (tests/test_plant_native.py). */
double pg_cone_range_all(const double *tube, const double *q, const double *b, const double *z,
                         const double *interior, int n_interior, const double *boundary_rough,
                         int n_boundary_rough, const double *boundary, int n_boundary,
                         double cos_half, int rough)
{
    if (!rough) {
        return pg_cone_range(tube, q, b, z, interior, n_interior, boundary_rough,
                             n_boundary_rough, boundary, n_boundary, cos_half, 0);
    }
    cone_frame_t cf;
    cone_frame(tube, q, b, z, cos_half, &cf);
    return cone_rough_all(tube, q, cf.basis, cf.foot, cf.foot_in, interior, n_interior,
                          boundary_rough, n_boundary_rough);
}
