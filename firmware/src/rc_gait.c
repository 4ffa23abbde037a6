/* ringclimb firmware core — the gait (see rc_gait.h). */
#include "rc_gait.h"

#include "rc_fixed.h"
#include "rc_pose.h"

#define RC_GAIT_MIN_STEP_UM 1000        /* bisection stops at a 1 mm step */
#define RC_GAIT_BISECT_ITER 6
#define RC_GAIT_SETTLE_MS 80u           /* a full sensor cycle (3 x 20 ms) plus one period */
#define RC_GAIT_SETTLE_TIMEOUT_MS 2000u
#define RC_GAIT_LEG_MARGIN_MS 2000u     /* leg travel time budget beyond distance / speed */
#define RC_GAIT_TURN_URAD 17453         /* 1 deg: the adaptive step's target turn per interval */
#define RC_GAIT_HOME_TURN_Q30 37480660  /* 2 deg in rad, Q30: largest turn of a homing sub-step */
#define RC_GAIT_LATERAL_Q30 93940286    /* tan(5 deg), Q30: largest centring shift per step */
#define RC_GAIT_FEEDBACK_UM 100000      /* axis steering: offset feedback baseline past the step */
#define RC_GAIT_KAPPA_BASE_UM 30000     /* curvature: the shortest travel a turn is divided by */
#define RC_GAIT_OFFSET_MAX_UM 10000     /* a centring offset beyond this is an outlier */
#define RC_GAIT_KAPPA_BEND 150          /* µrad/mm (radius < 6.7 m): a bend, for the centring */

/* ---------------------------------------------------------------- frame helpers */

static void rc_pose_inverse(const rc_pose_t *in, rc_pose_t *out)
{
    const q30_t *m = in->r.m;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            out->r.m[3 * r + c] = m[3 * c + r];
        }
    }
    for (int c = 0; c < 3; ++c) {
        int64_t acc = (int64_t)m[c] * in->p_um[0] + (int64_t)m[3 + c] * in->p_um[1] +
                      (int64_t)m[6 + c] * in->p_um[2];
        out->p_um[c] = (int32_t)-rc_shr_round(acc, 30u);
    }
}

/* X' = X Rx(pi) on both rings: p' = F p, R' = F R F with F = diag(1, -1, -1). */
static void rc_pose_flip(const rc_pose_t *in, rc_pose_t *out)
{
    static const int32_t f[3] = {1, -1, -1};
    for (int r = 0; r < 3; ++r) {
        out->p_um[r] = f[r] * in->p_um[r];
        for (int c = 0; c < 3; ++c) {
            out->r.m[3 * r + c] = f[r] * f[c] * in->r.m[3 * r + c];
        }
    }
}

void rc_gait_phase_pose(const rc_pose_t *pose_ba, rc_ring_t free, rc_pose_t *out)
{
    if (free == RC_RING_B) {
        *out = *pose_ba;
        return;
    }
    rc_pose_t ab;
    rc_pose_inverse(pose_ba, &ab);
    rc_pose_flip(&ab, out);
}

void rc_gait_pose_ba_from_phase(const rc_pose_t *phase_pose, rc_ring_t free, rc_pose_t *out)
{
    if (free == RC_RING_B) {
        *out = *phase_pose;
        return;
    }
    rc_pose_t ab;
    rc_pose_flip(phase_pose, &ab);
    rc_pose_inverse(&ab, out);
}

void rc_gait_phase_robot(const rc_robot_t *robot, rc_ring_t free, rc_robot_t *out)
{
    *out = *robot;
    if (free == RC_RING_B) {
        return;
    }
    for (int i = 0; i < RC_LEGS; ++i) {
        out->a_um[i][0] = robot->b_um[i][0];
        out->a_um[i][1] = -robot->b_um[i][1];
        out->a_um[i][2] = -robot->b_um[i][2];
        out->b_um[i][0] = robot->a_um[i][0];
        out->b_um[i][1] = -robot->a_um[i][1];
        out->b_um[i][2] = -robot->a_um[i][2];
    }
}

static void rc_gait_store(const rc_pose_t *pose, rc_gait_pose_rec_t *rec)
{
    for (int c = 0; c < 3; ++c) {
        rec->p_um[c] = pose->p_um[c];
        rec->x_q30[c] = pose->r.m[3 * c];
        rec->z_q30[c] = pose->r.m[3 * c + 2];
    }
}

static void rc_gait_load(const rc_gait_pose_rec_t *rec, rc_pose_t *pose)
{
    int64_t yv[3];
    q30_t y[3];
    rc_vec_cross_q30(rec->z_q30, rec->x_q30, yv);
    if (rc_vec_normalise(yv, y) != RC_OK) {
        y[0] = 0; /* unreachable: a stored frame is orthonormal */
        y[1] = RC_Q30_ONE;
        y[2] = 0;
    }
    for (int c = 0; c < 3; ++c) {
        pose->p_um[c] = rec->p_um[c];
        pose->r.m[3 * c] = rec->x_q30[c];
        pose->r.m[3 * c + 1] = y[c];
        pose->r.m[3 * c + 2] = rec->z_q30[c];
    }
}

/* ---------------------------------------------------------------- small helpers */

static int32_t rc_abs32(int32_t v)
{
    return v < 0 ? -v : v;
}

static rc_ring_t rc_other(rc_ring_t r)
{
    return r == RC_RING_A ? RC_RING_B : RC_RING_A;
}

static void rc_gait_enter(rc_gait_t *g, rc_gait_state_t s, uint32_t now_ms)
{
    g->state = s;
    g->t_state_ms = now_ms;
}

static void rc_gait_fault(rc_gait_t *g, rc_gait_fault_t f, uint32_t now_ms, rc_gait_out_t *out)
{
    g->fault = f;
    g->job = RC_CMD_NONE;
    out->fault_raised = true;
    rc_gait_enter(g, RC_GS_FAULT, now_ms);
}

/* +1 climbing, -1 descending, along the free ring's own normal; flipped for A' (see header). */
static int32_t rc_gait_sign(const rc_gait_t *g)
{
    int32_t s = g->job == RC_CMD_DESCEND ? -1 : 1;
    return g->free == RC_RING_A ? -s : s;
}

static rc_ring_t rc_gait_leading(const rc_gait_t *g)
{
    return g->job == RC_CMD_DESCEND ? RC_RING_A : RC_RING_B;
}

/* ---------------------------------------------------------------- planning */

/* The paper's update (steering 0): the free ring advances delta along its normal while shifting
 * by the measured offset, its new normal pointing at the corrected centre (rc_pose_step).  Every
 * correction therefore also tilts the ring; offsets within the dead band are taken as sensor
 * noise (else noise would make the normal wander), and the shift is what exceeds the band, capped
 * at tan(5 deg) of the step (a short step with a large shift would tilt the ring steeply). */
static int rc_gait_candidate_paper(const rc_gait_t *g, const rc_params_t *p,
                                   const rc_pose_t *phase, int32_t dx_um, int32_t dy_um,
                                   int32_t delta_um, rc_pose_t *cand)
{
    int64_t lat2 = (int64_t)dx_um * dx_um + (int64_t)dy_um * dy_um;
    int64_t band = p->v[RC_P_CENTRING_DEADBAND_UM];
    int64_t cap = rc_shr_round((int64_t)delta_um * RC_GAIT_LATERAL_Q30, 30u);
    if (lat2 <= band * band) {
        dx_um = 0;
        dy_um = 0;
    } else {
        int64_t lat = (int64_t)rc_isqrt64((uint64_t)lat2);
        int64_t keep = lat - band < cap ? lat - band : cap;
        dx_um = (int32_t)rc_div_round((int64_t)dx_um * keep, lat);
        dy_um = (int32_t)rc_div_round((int64_t)dy_um * keep, lat);
    }
    int32_t dy_phase = g->free == RC_RING_A ? -dy_um : dy_um;
    return rc_pose_step(phase, dx_um, dy_phase, rc_gait_sign(g) * delta_um, cand);
}

/* Axis steering (steering 1): the structure's centre line is estimated from both rings.  In the
 * phase frame the fixed ring's centre is c0 = (its offset, 0) — averaged over the phase, the ring
 * does not move — and the free ring's is c1 = p + dx X + dy Y.  For a circular arc the tangent at
 * c1 is the fixed ring's normal e_z mirrored about the chord u = c1 - c0: m = 2 (u.e_z) u - e_z.
 * The new normal is t = (u + m) / 2 plus a correction from the offset measured after this ring's
 * previous step of the phase, which is that step's direction error times its length:
 * t += (c1 - p) / (step_prev + 100 mm) (the 100 mm keep short, noisy steps from steering hard).
 * The chord alone would leave a ring tilted by half the bend between the rings, the mirror alone
 * passes the fixed ring's error on undamped; the offset feedback removes what both leave.  The
 * ring moves to c1' + delta t with normal t, c1' half way from p to c1 on a nearly straight
 * structure and c1 itself in a bend: a centring correction shifts it without tilting it, and
 * the direction carries the sensors' noise divided by the ring spacing, not by the step. */
static int rc_gait_candidate_axis(const rc_gait_t *g, const rc_pose_t *phase, int32_t dx_um,
                                  int32_t dy_um, int32_t delta_um, rc_pose_t *cand)
{
    int32_t dy_phase = g->free == RC_RING_A ? -dy_um : dy_um;
    int32_t fdy_phase = g->free == RC_RING_A ? -g->fix_dy_um : g->fix_dy_um;
    const q30_t *m = phase->r.m;
    rc_pose_t virt = *phase;
    int64_t u[3];
    int64_t off[3];
    for (int c = 0; c < 3; ++c) {
        off[c] = rc_shr_round((int64_t)m[3 * c] * dx_um + (int64_t)m[3 * c + 1] * dy_phase, 30u);
        int64_t c1 = (int64_t)phase->p_um[c] + off[c];
        if (c1 > INT32_MAX || c1 < INT32_MIN) {
            return RC_ERR_OVERFLOW;
        }
        /* on a nearly straight structure the ring moves half way to the measured centre (a
         * measurement's noise is halved in the position, a real offset is gone after a few
         * intervals); in a bend all the way (the offset there is mostly the bend's lag) */
        int64_t shift = g->kappa_urad_mm > RC_GAIT_KAPPA_BEND ? off[c] : off[c] / 2;
        virt.p_um[c] = (int32_t)(phase->p_um[c] + shift);
        u[c] = c1;
    }
    u[0] -= g->fix_dx_um;
    u[1] -= fdy_phase;
    q30_t uh[3];
    int rc = rc_vec_normalise(u, uh);
    if (rc != RC_OK) {
        return rc;
    }
    int64_t t[3]; /* 2 t, Q30 */
    for (int c = 0; c < 3; ++c) {
        t[c] = (int64_t)uh[c] + rc_shr_round((int64_t)uh[2] * uh[c] * 2, 30u);
        if (g->phase_intervals > 0u && g->last_step_um > 0) {
            t[c] += rc_div_round(off[c] * RC_Q30_ONE,
                                 rc_gait_sign(g) * (g->last_step_um + RC_GAIT_FEEDBACK_UM));
        }
    }
    t[2] -= RC_Q30_ONE;
    q30_t th[3];
    rc = rc_vec_normalise(t, th);
    if (rc != RC_OK) {
        return rc;
    }
    /* a pose at c1 whose normal is t: rc_pose_step then advances delta along t and rebuilds the
     * frame from the old Y (rc_pose_step reads only Y and Z of the rotation for a pure advance) */
    for (int c = 0; c < 3; ++c) {
        virt.r.m[3 * c + 2] = th[c];
    }
    return rc_pose_step(&virt, 0, 0, rc_gait_sign(g) * delta_um, cand);
}

static int rc_gait_candidate(const rc_gait_t *g, const rc_params_t *p, const rc_pose_t *phase,
                             int32_t dx_um, int32_t dy_um, int32_t delta_um, rc_pose_t *cand)
{
    if (p->v[RC_P_STEERING] != 0 && g->fix_n > 0u) {
        return rc_gait_candidate_axis(g, phase, dx_um, dy_um, delta_um, cand);
    }
    return rc_gait_candidate_paper(g, p, phase, dx_um, dy_um, delta_um, cand);
}

static int rc_gait_try(const rc_gait_t *g, const rc_params_t *p, const rc_robot_t *probot,
                       const rc_pose_t *phase, int32_t dx, int32_t dy, int32_t delta,
                       rc_pose_t *cand, rc_ik_out_t *ik)
{
    int rc = rc_gait_candidate(g, p, phase, dx, dy, delta, cand);
    if (rc != RC_OK) {
        return rc;
    }
    return rc_ik(probot, cand, ik);
}

/* The legs must reach their targets within the travel time at the commanded speed plus a
 * margin, else RC_GF_LEG_TRACKING. */
static void rc_gait_set_deadline(rc_gait_t *g, const rc_params_t *p, uint32_t now_ms)
{
    int32_t dmax = 0;
    for (int i = 0; i < RC_LEGS; ++i) {
        int32_t d = rc_abs32(g->leg_target_um[i] - g->leg_cmd_um[i]);
        if (d > dmax) {
            dmax = d;
        }
    }
    /* dmax < 2^22 µm (legs are shorter than 4 m): the product fits 32 bits */
    uint32_t travel_ms = (uint32_t)dmax * 1000u / (uint32_t)p->v[RC_P_LEG_SPEED_UM_S];
    g->t_deadline_ms = now_ms + travel_ms + RC_GAIT_LEG_MARGIN_MS;
}

static void rc_gait_command_legs(rc_gait_t *g, const rc_ik_out_t *ik, const rc_params_t *p,
                                 uint32_t now_ms)
{
    for (int i = 0; i < RC_LEGS; ++i) {
        g->leg_target_um[i] = ik->len_um[i];
    }
    rc_gait_set_deadline(g, p, now_ms);
}

static void rc_gait_report(const rc_gait_t *g, const rc_pose_t *pose, int32_t step,
                           const rc_ik_out_t *ik, int verdict, int32_t dx, int32_t dy,
                           rc_gait_out_t *out)
{
    out->new_interval = true;
    out->ik_pose = *pose;
    out->ik_frame_a_in_b = g->free == RC_RING_A;
    out->ik_step_um = step;
    for (int i = 0; i < RC_LEGS; ++i) {
        out->ik_len_q8[i] = ik->len_q8[i];
    }
    out->ik_verdict = verdict;
    out->used_dx_um = dx;
    out->used_dy_um = dy;
    out->used_ring = g->free;
}

/* Adapt the step to the curvature: the turn of the free ring's normal over the last interval per
 * unit of travel, smoothed over intervals (an exponential mean, 1/4: the sensors' noise turns the
 * normal a little at every step, a bend turns it steadily), gives the next step as the travel
 * that turns the normal by the target.  The step grows at most twofold per interval. */
static void rc_gait_adapt(rc_gait_t *g, const rc_params_t *p, const rc_pose_t *phase_new,
                          int32_t delta_done)
{
    q30_t z[3];
    rc_mat3_col(&phase_new->r, 2, z);
    if (p->v[RC_P_STEP_ADAPTIVE] != 0 && g->have_z_prev && delta_done > 0) {
        int64_t c = rc_shr_round(rc_vec_dot_q30(g->z_prev, z), 30u); /* cos(turn), Q30 */
        int64_t one_minus = RC_Q30_ONE - c;
        int64_t kappa = 0; /* µrad per mm */
        if (one_minus > 0) {
            /* turn = sqrt(2 (1 - c)) rad */
            uint32_t turn = rc_isqrt64((uint64_t)(2 * one_minus) << 30); /* Q30 */
            int64_t base = delta_done > RC_GAIT_KAPPA_BASE_UM ? delta_done : RC_GAIT_KAPPA_BASE_UM;
            kappa = rc_div_round((int64_t)turn * 1000000000, base << 30);
        }
        g->kappa_urad_mm += (int32_t)rc_div_round(kappa - g->kappa_urad_mm, 4);
        int64_t step = p->v[RC_P_STEP_MAX_UM];
        if (g->kappa_urad_mm > 0) {
            step = rc_div_round((int64_t)RC_GAIT_TURN_URAD * 1000, g->kappa_urad_mm);
        }
        int64_t grow = 2 * (int64_t)g->step_um;
        if (step > grow) {
            step = grow;
        }
        if (step > p->v[RC_P_STEP_MAX_UM]) {
            step = p->v[RC_P_STEP_MAX_UM];
        }
        if (step < p->v[RC_P_STEP_MIN_UM]) {
            step = p->v[RC_P_STEP_MIN_UM];
        }
        g->step_um = (int32_t)step;
    }
    for (int i = 0; i < 3; ++i) {
        g->z_prev[i] = z[i];
    }
    g->have_z_prev = true;
}

/* Plan one interval of a sensor-guided phase.  Returns true when the legs were commanded. */
static bool rc_gait_plan(rc_gait_t *g, const rc_gait_cfg_t *cfg, const rc_gait_in_t *in,
                         rc_gait_out_t *out, bool *phase_over)
{
    const rc_params_t *p = cfg->params;
    rc_robot_t probot;
    rc_gait_phase_robot(cfg->robot, g->free, &probot);
    rc_pose_t phase;
    rc_gait_phase_pose(&g->pose_ba, g->free, &phase);
    int32_t dx = in->centring_dx_um[g->free];
    int32_t dy = in->centring_dy_um[g->free];
    int32_t want = p->v[RC_P_STEP_ADAPTIVE] != 0 ? g->step_um : p->v[RC_P_STEP_UM];
    bool trailing = g->free != rc_gait_leading(g);
    if (trailing && g->job != RC_CMD_HOME) {
        int32_t remaining = g->target_um - rc_abs32(g->progress_um[g->free]);
        if (remaining < p->v[RC_P_STEP_MIN_UM]) { /* within a minimum step: arrived */
            *phase_over = true;
            return false;
        }
        if (want > remaining) {
            want = remaining;
        }
    }
    rc_pose_t cand;
    rc_ik_out_t ik;
    int32_t delta = want;
    int verdict = rc_gait_try(g, p, &probot, &phase, dx, dy, delta, &cand, &ik);
    if (verdict != RC_OK) {
        /* the contour condition: find the largest feasible step, then end the phase */
        int32_t lo = 0;
        int32_t hi = want;
        for (int k = 0; k < RC_GAIT_BISECT_ITER && hi - lo > RC_GAIT_MIN_STEP_UM / 2; ++k) {
            int32_t mid = lo + (hi - lo) / 2;
            rc_pose_t c2;
            rc_ik_out_t ik2;
            if (rc_gait_try(g, p, &probot, &phase, dx, dy, mid, &c2, &ik2) == RC_OK) {
                lo = mid;
                cand = c2;
                ik = ik2;
            } else {
                hi = mid;
            }
        }
        *phase_over = true;
        if (lo < RC_GAIT_MIN_STEP_UM) {
            rc_gait_report(g, &phase, 0, &ik, verdict, dx, dy, out);
            return false;
        }
        delta = lo;
    }
    /* accept the interval */
    rc_gait_report(g, &cand, delta, &ik, RC_OK, dx, dy, out);
    rc_gait_command_legs(g, &ik, p, in->now_ms);
    rc_gait_adapt(g, p, &cand, delta);
    rc_gait_pose_ba_from_phase(&cand, g->free, &g->pose_ba);
    g->progress_um[g->free] += g->job == RC_CMD_DESCEND ? -delta : delta;
    g->last_step_um = delta;
    g->intervals++;
    return true;
}

/* Homing: the next sub-step of the straight move back to the stored pose. */
static bool rc_gait_plan_home(rc_gait_t *g, const rc_gait_cfg_t *cfg, const rc_gait_in_t *in,
                              rc_gait_out_t *out)
{
    if (g->home_substeps_left == 0u) {
        return false;
    }
    rc_robot_t probot;
    rc_gait_phase_robot(cfg->robot, g->free, &probot);
    rc_pose_t cur;
    rc_pose_t goal;
    rc_gait_phase_pose(&g->pose_ba, g->free, &cur);
    rc_gait_phase_pose(&g->home_goal, g->free, &goal);
    rc_pose_t next;
    if (g->home_substeps_left == 1u) {
        next = goal;
    } else {
        /* a 1/n share of the way: position linear, axes blended and re-orthonormalised */
        int64_t n = (int64_t)g->home_substeps_left;
        for (int c = 0; c < 3; ++c) {
            next.p_um[c] = cur.p_um[c] + (int32_t)rc_div_round(
                                             (int64_t)goal.p_um[c] - cur.p_um[c], n);
        }
        int64_t zb[3];
        int64_t yb[3];
        for (int r = 0; r < 3; ++r) {
            zb[r] = cur.r.m[3 * r + 2] + rc_div_round((int64_t)goal.r.m[3 * r + 2] -
                                                          cur.r.m[3 * r + 2], n);
            yb[r] = cur.r.m[3 * r + 1] + rc_div_round((int64_t)goal.r.m[3 * r + 1] -
                                                          cur.r.m[3 * r + 1], n);
        }
        q30_t z[3];
        q30_t y0[3];
        q30_t x[3];
        q30_t y[3];
        int64_t xv[3];
        int64_t yv[3];
        if (rc_vec_normalise(zb, z) != RC_OK || rc_vec_normalise(yb, y0) != RC_OK) {
            rc_gait_fault(g, RC_GF_HOMING, in->now_ms, out);
            return false;
        }
        rc_vec_cross_q30(y0, z, xv);
        if (rc_vec_normalise(xv, x) != RC_OK) {
            rc_gait_fault(g, RC_GF_HOMING, in->now_ms, out);
            return false;
        }
        rc_vec_cross_q30(z, x, yv);
        if (rc_vec_normalise(yv, y) != RC_OK) {
            rc_gait_fault(g, RC_GF_HOMING, in->now_ms, out);
            return false;
        }
        for (int r = 0; r < 3; ++r) {
            next.r.m[3 * r] = x[r];
            next.r.m[3 * r + 1] = y[r];
            next.r.m[3 * r + 2] = z[r];
        }
    }
    rc_ik_out_t ik;
    int verdict = rc_ik(&probot, &next, &ik);
    rc_gait_report(g, &next, 0, &ik, verdict, 0, 0, out);
    if (verdict != RC_OK) {
        rc_gait_fault(g, RC_GF_HOMING, in->now_ms, out);
        return false;
    }
    rc_gait_command_legs(g, &ik, cfg->params, in->now_ms);
    rc_gait_pose_ba_from_phase(&next, g->free, &g->pose_ba);
    g->home_substeps_left--;
    g->intervals++;
    return true;
}

/* Number of sub-steps for a homing move: the larger of the position and axis changes, in steps
 * of at most step_max (axes: 2 degrees' worth per step). */
static uint32_t rc_gait_home_substeps(const rc_gait_t *g, const rc_params_t *p)
{
    rc_pose_t cur;
    rc_pose_t goal;
    rc_gait_phase_pose(&g->pose_ba, g->free, &cur);
    rc_gait_phase_pose(&g->home_goal, g->free, &goal);
    int64_t d2 = 0;
    for (int c = 0; c < 3; ++c) {
        int64_t d = (int64_t)goal.p_um[c] - cur.p_um[c];
        d2 += d * d;
    }
    uint32_t dist = rc_isqrt64((uint64_t)d2);
    uint32_t n = dist / (uint32_t)p->v[RC_P_STEP_MAX_UM] + 1u;
    int64_t a2 = 0;
    for (int k = 0; k < 9; ++k) {
        int64_t d = (int64_t)goal.r.m[k] - cur.r.m[k];
        a2 += d * d;
    }
    uint32_t ang = rc_isqrt64((uint64_t)a2); /* Q30, ~ rotation angle in rad * sqrt(2) */
    uint32_t na = ang / (uint32_t)RC_GAIT_HOME_TURN_Q30 + 1u;
    return na > n ? na : n;
}

/* ---------------------------------------------------------------- the step function */

void rc_gait_init(rc_gait_t *gait, const rc_pose_t *start_pose_ba)
{
    gait->state = RC_GS_IDLE;
    gait->node_state = RC_ST_IDLE;
    gait->fault = RC_GF_NONE;
    gait->job = RC_CMD_NONE;
    gait->target_um = 0;
    gait->free = RC_RING_B;
    gait->pose_lost = false;
    gait->recover_pending = false;
    gait->pose_unknown = false;
    gait->hold_closing = false;
    gait->phase_intervals = 0;
    gait->idle_phases = 0;
    gait->pose_ba = *start_pose_ba;
    gait->progress_um[0] = 0;
    gait->progress_um[1] = 0;
    gait->step_um = 30000;
    gait->have_z_prev = false;
    for (int i = 0; i < 3; ++i) {
        gait->z_prev[i] = 0;
    }
    gait->t_state_ms = 0;
    gait->t_deadline_ms = 0;
    gait->settle_seq = 0;
    gait->settle_until_ms = 0;
    for (int i = 0; i < RC_LEGS; ++i) {
        gait->leg_target_um[i] = 0;
        gait->leg_cmd_um[i] = 0;
    }
    gait->legs_initialised = false;
    gait->intervals = 0;
    gait->outliers = 0;
    gait->cycles = 0;
    gait->path_len = 0;
    gait->home_goal = *start_pose_ba;
    gait->home_substeps_left = 0;
}

static void rc_gait_start_phase(rc_gait_t *g, rc_ring_t free, uint32_t now_ms)
{
    g->free = free;
    g->hold_closing = false;
    g->fix_n = 0; /* the fixed ring's centre is averaged afresh in each phase */
    g->phase_intervals = 0;
    g->have_z_prev = false;
    rc_gait_enter(g, RC_GS_RELEASE, now_ms);
}

static void rc_gait_begin_job(rc_gait_t *g, const rc_gait_cfg_t *cfg, const rc_gait_in_t *in)
{
    const rc_params_t *p = cfg->params;
    g->job = in->command;
    g->fault = RC_GF_NONE;
    g->idle_phases = 0;
    g->step_um = p->v[RC_P_STEP_UM];
    g->kappa_urad_mm = 0;
    if (in->command == RC_CMD_HOME) {
        if (g->path_len == 0u) {
            g->job = RC_CMD_NONE; /* already home */
            return;
        }
        g->path_len--;
        rc_gait_load(&g->path_pose[g->path_len], &g->home_goal);
        rc_gait_start_phase(g, (rc_ring_t)g->path_ring[g->path_len], in->now_ms);
        g->home_substeps_left = rc_gait_home_substeps(g, p);
        return;
    }
    g->target_um = in->command_mm * 1000;
    g->progress_um[0] = 0;
    g->progress_um[1] = 0;
    rc_gait_start_phase(g, rc_gait_leading(g), in->now_ms);
}

static void rc_gait_outputs(const rc_gait_t *g, const rc_gait_in_t *in, rc_gait_out_t *out)
{
    bool free_open = g->state == RC_GS_RELEASE || g->state == RC_GS_SETTLE ||
                     g->state == RC_GS_MOVE || (g->state == RC_GS_HOLD && !g->hold_closing);
    out->release[RC_RING_A] = free_open && g->free == RC_RING_A;
    out->release[RC_RING_B] = free_open && g->free == RC_RING_B;
    out->legs_enable = g->legs_initialised && in->legs_valid;
    for (int i = 0; i < RC_LEGS; ++i) {
        out->leg_set_um[i] = g->leg_cmd_um[i];
    }
}

static rc_state_t rc_gait_node_state(const rc_gait_t *g)
{
    switch (g->state) {
    case RC_GS_IDLE: return RC_ST_IDLE;
    case RC_GS_RELEASE: return RC_ST_RELEASING;
    case RC_GS_SETTLE: return g->job == RC_CMD_HOME ? RC_ST_HOMING : RC_ST_CENTRING;
    case RC_GS_MOVE: return g->job == RC_CMD_HOME ? RC_ST_HOMING : RC_ST_MOVING;
    case RC_GS_CLAMP: return RC_ST_CLAMPING;
    case RC_GS_HOLD: return RC_ST_CLAMPING;
    case RC_GS_STOPPED: return RC_ST_STOPPED;
    default: return RC_ST_FAULT;
    }
}

static bool rc_legs_arrived(const rc_gait_t *g, const rc_gait_in_t *in, int32_t tol)
{
    if (!in->legs_valid) {
        return false;
    }
    for (int i = 0; i < RC_LEGS; ++i) {
        if (g->leg_cmd_um[i] != g->leg_target_um[i] ||
            rc_abs32(in->leg_um[i] - g->leg_target_um[i]) > tol) {
            return false;
        }
    }
    return true;
}

/* Move the commanded setpoints toward the targets, all legs finishing together. */
static void rc_gait_interpolate(rc_gait_t *g, const rc_params_t *p)
{
    int32_t rmax = 0;
    for (int i = 0; i < RC_LEGS; ++i) {
        int32_t d = rc_abs32(g->leg_target_um[i] - g->leg_cmd_um[i]);
        if (d > rmax) {
            rmax = d;
        }
    }
    /* speed <= 25,000 µm/s and period <= 100 ms (their ranges): the product fits 32 bits */
    int32_t step = p->v[RC_P_LEG_SPEED_UM_S] * p->v[RC_P_CONTROL_PERIOD_MS] / 1000;
    for (int i = 0; i < RC_LEGS; ++i) {
        if (rmax <= step) {
            g->leg_cmd_um[i] = g->leg_target_um[i];
        } else {
            int64_t d = (int64_t)g->leg_target_um[i] - g->leg_cmd_um[i];
            g->leg_cmd_um[i] += (int32_t)rc_div_round(d * step, rmax);
        }
    }
}

/* Recovery after an emergency stop froze the legs mid-interval (pose_lost): with the other ring
 * confirmed closed the free ring opens again and its legs finish the interrupted interval — the
 * lengths of the stored pose, which passed IK and the contour condition when it was planned —
 * then it clamps and the pose is known again. */
static void rc_gait_begin_recovery(rc_gait_t *g, const rc_gait_cfg_t *cfg, uint32_t now_ms,
                                   rc_gait_out_t *out)
{
    rc_robot_t probot;
    rc_pose_t phase;
    rc_ik_out_t ik;
    g->recover_pending = false;
    rc_gait_phase_robot(cfg->robot, g->free, &probot);
    rc_gait_phase_pose(&g->pose_ba, g->free, &phase);
    if (rc_ik(&probot, &phase, &ik) != RC_OK) {
        rc_gait_fault(g, RC_GF_LEG_TRACKING, now_ms, out); /* parameters changed since */
        return;
    }
    for (int i = 0; i < RC_LEGS; ++i) {
        g->leg_target_um[i] = ik.len_um[i];
    }
    g->job = RC_CMD_RESUME;
    g->fault = RC_GF_NONE;
    rc_gait_enter(g, RC_GS_RELEASE, now_ms);
}

/* A ring that the gait has centred sits within a few mm of the centre line: a larger offset comes
 * from a bad reading (a spike, a stuck sensor) and is not acted on. */
static bool rc_gait_plausible(int32_t dx_um, int32_t dy_um)
{
    int64_t lim = RC_GAIT_OFFSET_MAX_UM;
    return (int64_t)dx_um * dx_um + (int64_t)dy_um * dy_um <= lim * lim;
}

/* Average the fixed ring's centring over the phase: it does not move while it holds, so each
 * new result refines c0 (a running mean over the first 8, then an exponential mean, 1/8). */
static void rc_gait_track_fixed(rc_gait_t *g, const rc_gait_in_t *in)
{
    rc_ring_t fixed = rc_other(g->free);
    if (!in->centring_valid[fixed] || in->centring_code[fixed] != RC_OK ||
        (g->fix_n > 0u && in->centring_seq[fixed] == g->fix_seq) ||
        !rc_gait_plausible(in->centring_dx_um[fixed], in->centring_dy_um[fixed])) {
        return;
    }
    g->fix_seq = in->centring_seq[fixed];
    if (g->fix_n < 8u) {
        g->fix_n++;
    }
    int64_t n = (int64_t)g->fix_n;
    g->fix_dx_um += (int32_t)rc_div_round((int64_t)in->centring_dx_um[fixed] - g->fix_dx_um, n);
    g->fix_dy_um += (int32_t)rc_div_round((int64_t)in->centring_dy_um[fixed] - g->fix_dy_um, n);
}

/* ---------------------------------------------------------------- the step, state by state */

/* The measured legs, the first time they are known: the setpoints start where the legs are. */
static void rc_gait_take_legs(rc_gait_t *g, const rc_gait_in_t *in)
{
    if (g->legs_initialised || !in->legs_valid) {
        return;
    }
    for (int i = 0; i < RC_LEGS; ++i) {
        g->leg_cmd_um[i] = in->leg_um[i];
        g->leg_target_um[i] = in->leg_um[i];
    }
    g->legs_initialised = true;
}

/* A new job or a stop from the node, before the current state's work. */
static void rc_gait_command(rc_gait_t *g, const rc_gait_cfg_t *cfg, const rc_gait_in_t *in,
                            rc_gait_out_t *out)
{
    uint32_t now = in->now_ms;
    if (in->command == RC_CMD_ESTOP) {
        if (g->state == RC_GS_MOVE || g->state == RC_GS_HOLD) {
            g->pose_lost = !rc_legs_arrived(g, in, cfg->params->v[RC_P_LEG_TOLERANCE_UM]);
        }
        for (int i = 0; i < RC_LEGS; ++i) { /* hold where the legs are */
            if (in->legs_valid) {
                g->leg_cmd_um[i] = in->leg_um[i];
                g->leg_target_um[i] = in->leg_um[i];
            }
        }
        g->job = RC_CMD_NONE;
        rc_gait_enter(g, RC_GS_STOPPED, now);
    } else if (in->command == RC_CMD_STOP) {
        if (g->state == RC_GS_RELEASE || g->state == RC_GS_SETTLE || g->state == RC_GS_MOVE ||
            g->state == RC_GS_CLAMP) {
            /* finish a leg motion under way, then clamp; a clamp already closing stays so */
            g->hold_closing = g->state != RC_GS_MOVE;
            rc_gait_enter(g, RC_GS_HOLD, now);
        }
    } else if ((in->command == RC_CMD_CLIMB || in->command == RC_CMD_DESCEND ||
                in->command == RC_CMD_HOME) &&
               (g->state == RC_GS_IDLE || g->state == RC_GS_STOPPED)) {
        if (g->pose_lost) {
            /* an emergency stop froze the legs mid-interval: the pose is not known until
             * `resume` has finished that interval */
            rc_gait_fault(g, RC_GF_LEG_TRACKING, now, out);
        } else {
            rc_gait_begin_job(g, cfg, in);
            if (g->job == RC_CMD_NONE) {
                rc_gait_enter(g, RC_GS_IDLE, now);
            }
        }
    }
}

/* RELEASE: the free ring opens, only with the other confirmed closed. */
static void rc_gait_on_release(rc_gait_t *g, const rc_params_t *p, const rc_gait_in_t *in,
                               rc_gait_out_t *out)
{
    uint32_t now = in->now_ms;
    if (in->clamp[rc_other(g->free)] != RC_CLAMP_CLOSED_CONFIRMED) {
        /* the interlock: never open the free ring without the other confirmed closed */
        if (now - g->t_state_ms > (uint32_t)p->v[RC_P_PEER_TIMEOUT_MS]) {
            rc_gait_fault(g, RC_GF_PEER_TIMEOUT, now, out);
        }
        return;
    }
    if (in->clamp[g->free] == RC_CLAMP_OPEN && g->job == RC_CMD_RESUME) {
        rc_gait_set_deadline(g, p, now);
        g->settle_until_ms = UINT32_MAX; /* marker: clamp after this move */
        rc_gait_enter(g, RC_GS_MOVE, now);
    } else if (in->clamp[g->free] == RC_CLAMP_OPEN) {
        g->settle_seq = in->centring_seq[g->free];
        g->settle_until_ms = now + RC_GAIT_SETTLE_MS;
        rc_gait_enter(g, RC_GS_SETTLE, now);
    } else if (now - g->t_state_ms > (uint32_t)p->v[RC_P_CLAMP_TIMEOUT_MS]) {
        rc_gait_fault(g, RC_GF_CLAMP_TIMEOUT, now, out);
    }
}

/* SETTLE: a centring measured after the last motion plans the next interval (homing: the next
 * sub-step of the stored path); the phase ends when no step is left. */
static void rc_gait_on_settle(rc_gait_t *g, const rc_gait_cfg_t *cfg, const rc_gait_in_t *in,
                              rc_gait_out_t *out)
{
    uint32_t now = in->now_ms;
    bool phase_over = false;
    bool moved;
    if (g->job == RC_CMD_HOME) {
        moved = rc_gait_plan_home(g, cfg, in, out);
        phase_over = !moved && g->state != RC_GS_FAULT;
    } else {
        bool fresh = in->centring_valid[g->free] &&
                     in->centring_seq[g->free] - g->settle_seq >= 2u && now >= g->settle_until_ms;
        if (fresh && in->centring_code[g->free] == RC_OK &&
            !rc_gait_plausible(in->centring_dx_um[g->free], in->centring_dy_um[g->free])) {
            /* an outlier (a spike, a stuck sensor): wait for the next result */
            g->outliers++;
            g->settle_seq = in->centring_seq[g->free] - 1u;
            fresh = false;
        }
        if (!fresh || in->centring_code[g->free] != RC_OK) {
            if (now - g->t_state_ms > RC_GAIT_SETTLE_TIMEOUT_MS) {
                rc_gait_fault(g, RC_GF_CENTRING, now, out);
            }
            return;
        }
        moved = rc_gait_plan(g, cfg, in, out, &phase_over);
    }
    if (g->state == RC_GS_FAULT) {
        return;
    }
    if (moved) {
        g->phase_intervals++;
        rc_gait_enter(g, RC_GS_MOVE, now);
        if (phase_over) {
            g->settle_until_ms = UINT32_MAX; /* marker: the phase ends after this move */
        }
    } else if (phase_over) {
        rc_gait_enter(g, RC_GS_CLAMP, now);
    }
}

/* MOVE and HOLD: the legs travel to the interval's lengths (HOLD: stopping, then the free ring
 * clamps). */
static void rc_gait_on_move(rc_gait_t *g, const rc_params_t *p, const rc_gait_in_t *in,
                            rc_gait_out_t *out)
{
    uint32_t now = in->now_ms;
    int32_t tol = p->v[RC_P_LEG_TOLERANCE_UM];
    rc_ring_t other = rc_other(g->free);
    if (in->clamp[other] != RC_CLAMP_CLOSED_CONFIRMED ||
        (in->clamp[g->free] != RC_CLAMP_OPEN && !g->hold_closing)) {
        /* the holding ring is no longer confirmed closed, or the free ring is not open: no
         * leg may move (the fault holds them, in rc_gait_step; resume finishes the interval
         * once the clamps are confirmed again) */
        rc_gait_fault(g, in->clamp[other] == RC_CLAMP_UNKNOWN ||
                             in->clamp[g->free] == RC_CLAMP_UNKNOWN
                         ? RC_GF_PEER_TIMEOUT
                         : RC_GF_CLAMP_TIMEOUT,
                      now, out);
        return;
    }
    /* following error: a leg more than two steps and the tolerance behind its last
     * command has stalled or lost its drive; stop before the others pull the free ring off
     * its planned pose (the deadline below only catches what stays within this) */
    for (int i = 0; i < RC_LEGS && in->legs_valid; ++i) {
        if (rc_abs32(in->leg_um[i] - g->leg_cmd_um[i]) >
            p->v[RC_P_LEG_SPEED_UM_S] * p->v[RC_P_CONTROL_PERIOD_MS] / 500 + tol) {
            rc_gait_fault(g, RC_GF_LEG_TRACKING, now, out);
            return;
        }
    }
    rc_gait_interpolate(g, p);
    if (rc_legs_arrived(g, in, tol)) {
        if (g->state == RC_GS_HOLD) {
            if (!g->hold_closing) {
                g->hold_closing = true;
                g->t_state_ms = now; /* the clamp timeout runs from here */
            }
            if (in->clamp[g->free] == RC_CLAMP_CLOSED_CONFIRMED &&
                in->clamp[other] == RC_CLAMP_CLOSED_CONFIRMED) {
                g->pose_lost = false; /* the legs finished their motion */
                g->job = RC_CMD_NONE;
                rc_gait_enter(g, RC_GS_STOPPED, now);
            }
            return; /* outputs close the free clamp while holding */
        }
        bool ends = g->settle_until_ms == UINT32_MAX ||
                    (g->job == RC_CMD_HOME && g->home_substeps_left == 0u);
        if (ends) {
            rc_gait_enter(g, RC_GS_CLAMP, now);
        } else {
            g->settle_seq = in->centring_seq[g->free];
            g->settle_until_ms = now + RC_GAIT_SETTLE_MS;
            rc_gait_enter(g, RC_GS_SETTLE, now);
        }
    } else if (now > g->t_deadline_ms) {
        rc_gait_fault(g, RC_GF_LEG_TRACKING, now, out);
    }
    if (g->state == RC_GS_HOLD && g->hold_closing &&
        now - g->t_state_ms > (uint32_t)p->v[RC_P_CLAMP_TIMEOUT_MS]) {
        rc_gait_fault(g, RC_GF_CLAMP_TIMEOUT, now, out);
    }
}

/* CLAMP: the free ring closes; once it holds, the phase is over and the next one begins (or the
 * job ends). */
static void rc_gait_on_clamp(rc_gait_t *g, const rc_params_t *p, const rc_gait_in_t *in,
                             rc_gait_out_t *out)
{
    uint32_t now = in->now_ms;
    if (in->clamp[g->free] != RC_CLAMP_CLOSED_CONFIRMED) {
        if (now - g->t_state_ms > (uint32_t)p->v[RC_P_CLAMP_TIMEOUT_MS]) {
            rc_gait_fault(g, RC_GF_CLAMP_TIMEOUT, now, out);
        }
        return;
    }
    /* the free ring holds: the phase is over */
    if (g->job == RC_CMD_RESUME) {
        g->pose_lost = false;
        g->job = RC_CMD_NONE;
        rc_gait_enter(g, RC_GS_IDLE, now);
        return;
    }
    g->idle_phases = g->phase_intervals == 0u ? g->idle_phases + 1u : 0u;
    if (g->idle_phases >= 2u && g->job != RC_CMD_HOME) {
        rc_gait_fault(g, RC_GF_IK, now, out); /* neither ring can take a step */
        return;
    }
    if (g->job == RC_CMD_HOME) {
        if (g->path_len == 0u) {
            g->job = RC_CMD_NONE;
            rc_gait_enter(g, RC_GS_IDLE, now);
            return;
        }
        g->path_len--;
        rc_gait_load(&g->path_pose[g->path_len], &g->home_goal);
        rc_gait_start_phase(g, (rc_ring_t)g->path_ring[g->path_len], now);
        g->home_substeps_left = rc_gait_home_substeps(g, p);
        return;
    }
    if (g->free != rc_gait_leading(g)) { /* the trailing ring holds: a cycle is complete */
        g->cycles++;
        if (rc_abs32(g->progress_um[g->free]) + p->v[RC_P_STEP_MIN_UM] > g->target_um) {
            g->job = RC_CMD_NONE;
            rc_gait_enter(g, RC_GS_IDLE, now);
            return;
        }
    }
    if (g->path_len >= RC_GAIT_PATH_MAX) {
        rc_gait_fault(g, RC_GF_PATH_FULL, now, out);
        return;
    }
    rc_gait_start_phase(g, rc_other(g->free), now);
}

/* Record the start pose of every sensor-guided phase when it begins (for homing). */
static void rc_gait_record_phase(rc_gait_t *g, uint32_t now_ms)
{
    if (g->state == RC_GS_RELEASE && g->t_state_ms == now_ms && g->job != RC_CMD_HOME &&
        g->job != RC_CMD_NONE && g->job != RC_CMD_RESUME && g->path_len < RC_GAIT_PATH_MAX) {
        g->path_ring[g->path_len] = (uint8_t)g->free;
        rc_gait_store(&g->pose_ba, &g->path_pose[g->path_len]);
        g->path_len++;
    }
}

/* A fault was raised: it holds the legs where they are; if they were still on their way the
 * pose is not known (resume finishes the interval). */
static void rc_gait_hold_on_fault(rc_gait_t *g, const rc_params_t *p, const rc_gait_in_t *in)
{
    if (!rc_legs_arrived(g, in, p->v[RC_P_LEG_TOLERANCE_UM])) {
        g->pose_lost = true;
    }
    for (int i = 0; i < RC_LEGS; ++i) {
        g->leg_cmd_um[i] = in->leg_um[i];
    }
}

void rc_gait_step(rc_gait_t *g, const rc_gait_cfg_t *cfg, const rc_gait_in_t *in,
                  rc_gait_out_t *out)
{
    const rc_params_t *p = cfg->params;
    out->new_interval = false;
    out->fault_raised = false;
    rc_gait_take_legs(g, in);
    rc_gait_track_fixed(g, in);
    if (g->pose_unknown && g->state == RC_GS_IDLE) {
        rc_gait_fault(g, RC_GF_POSE_UNKNOWN, in->now_ms, out);
    }
    rc_gait_command(g, cfg, in, out);
    if (g->state == RC_GS_IDLE && g->recover_pending) {
        rc_gait_begin_recovery(g, cfg, in->now_ms, out);
    }
    switch (g->state) {
    case RC_GS_RELEASE: rc_gait_on_release(g, p, in, out); break;
    case RC_GS_SETTLE: rc_gait_on_settle(g, cfg, in, out); break;
    case RC_GS_MOVE:
    case RC_GS_HOLD: rc_gait_on_move(g, p, in, out); break;
    case RC_GS_CLAMP: rc_gait_on_clamp(g, p, in, out); break;
    default: break; /* IDLE, STOPPED, FAULT: until a command */
    }
    rc_gait_record_phase(g, in->now_ms);
    if (out->fault_raised && in->legs_valid) {
        rc_gait_hold_on_fault(g, p, in);
    }
    g->node_state = rc_gait_node_state(g);
    rc_gait_outputs(g, in, out);
}

const char *rc_gait_state_name(rc_gait_state_t state)
{
    static const char *const names[] = {"idle",  "release", "settle",  "move",
                                        "clamp", "hold",    "stopped", "fault"};
    return (unsigned)state < 8u ? names[state] : "?";
}

const char *rc_gait_fault_name(rc_gait_fault_t fault)
{
    static const char *const names[] = {"none",         "clamp_timeout", "peer_timeout",
                                        "leg_tracking", "centring",      "ik",
                                        "path_full",    "homing",        "pose_unknown"};
    return (unsigned)fault < 9u ? names[fault] : "?";
}

void rc_gait_resume(rc_gait_t *gait)
{
    if (gait->pose_unknown) {
        return; /* without forward kinematics the pose cannot be recovered: it stays a fault */
    }
    if (gait->state == RC_GS_FAULT || gait->state == RC_GS_STOPPED) {
        gait->state = RC_GS_IDLE;
        gait->node_state = RC_ST_IDLE;
        gait->fault = RC_GF_NONE;
        gait->job = RC_CMD_NONE;
        gait->recover_pending = gait->pose_lost; /* the next step finishes the interval */
    }
}
