/* The whole plant step of a native plant in one call (simulator code, float64).
 *
 * A line-by-line translation of hil.plant.plant.Plant.step_us on its compiled kernels: clamps,
 * the pads' contacts, which rings hold, the legs' rate limit, forward kinematics of the free
 * ring, its section on the local tube, the sensors due in (t0, t1] with their noise, and the
 * outputs (quantised legs, end stops, contact masks, readings) with the clearance of both
 * rings for the invariant check.  The Python plant stays the definition: a plant steps through
 * here only when it runs on the compiled kernels anyway (hil/plant/plant.py, "fast" mode), and
 * tests/test_plant_native.py checks that both give the same outputs bit for bit.
 *
 * The state is two arrays owned by Python (numpy): D (doubles) and I (int64), at the offsets
 * below; pg_step_layout() reports them so that the Python side can check its copy.  Whatever
 * Python must do itself (re-anchoring a ring's local tube model on the exact structure) is
 * asked for by a return value: pg_plant_step returns 1 with I[NEED_ANCHOR + r] set, Python
 * re-anchors and calls pg_plant_finish.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "plantgeo.h"
#include "rc_e2e.h"     /* the firmware's E2E check (firmware/src), the protocol's definition */
#include "ringclimb.h" /* the DBC's pack functions (firmware/gen, generated with cantools) */

/* ---- D: doubles ---------------------------------------------------------------------------- */
enum {
    D_SPEED, D_STOP_LO, D_STOP_HI, D_LEG_Q, D_REACH, D_CTRAVEL, D_INNER, D_REANCHOR, D_ROUGH,
    D_MOUNT, D_COS_HALF, D_RMIN, D_RMAX, D_US_Q, D_NOISE, D_FK_RES,
    D_RHO = 16,          /* [2] per base ring */
    D_TOL = 18,          /* [2] */
    D_MAX_STEP = 20,     /* [2] */
    D_MAX_COS = 22,      /* [2] */
    D_DET = 24,          /* [2] the solvers' last determinant sign */
    D_PAD_DIRS = 26,     /* [3][3] */
    D_SENSOR_DIRS = 35,  /* [3][3] */
    D_LEG_POS = 44,      /* [6] */
    D_LEG_SP = 50,       /* [6] */
    D_LEG_BEFORE = 56,   /* [6] scratch */
    D_POSE = 62,         /* [2][12] p, R row-major */
    D_U = 86,            /* [2] section parameter relative to the tube's s0 */
    D_SEC = 88,          /* [2][2] */
    D_GAP = 92,          /* [2] clearance (bark bound subtracted) */
    D_PADG = 94,         /* [2][3] */
    D_RANGE = 100,       /* [2][3] true ranges of the current poses */
    D_US_M = 106,        /* [2][3] latest readings (m) */
    D_REL_PREV = 112,    /* [12] the relative pose before the last move */
    D_SCRATCH = 124,     /* [24] */
    D_SIZE = 148
};

/* ---- I: int64 ------------------------------------------------------------------------------ */
enum {
    I_FULL_US, I_N_CIRCLE, I_NI, I_NBR, I_NB, I_BEAM_AXIS, I_STEPS, I_ROUGH, I_PERIOD,
    I_PHASE = 9,         /* [2] */
    I_MAX_ITER = 11,     /* [2] */
    I_P_INTERIOR = 13, I_P_BROUGH, I_P_BOUNDARY, I_P_CIRCLE,
    I_P_SOLVER_A = 17,   /* [2] */
    I_P_SOLVER_B = 19,   /* [2] */
    I_P_TUBE = 21,       /* [2] */
    I_T_US = 23, I_TICK, I_FALLEN, I_HAS_SP, I_ENABLED, I_STOP_MASK,
    I_TRAVEL = 29,       /* [2] */
    I_RELEASE = 31,      /* [2] */
    I_BLOCKED = 33,      /* [2] */
    I_ARMED = 35,        /* [2] */
    I_GAP_OK = 37,       /* [2] */
    I_PADG_OK = 39,      /* [2] */
    I_RANGE_OK = 41,     /* [2][3] */
    I_US_ECHO = 47,      /* [2][3] */
    I_US_T = 53,         /* [2][3] */
    I_US_UM = 59,        /* [2][3] */
    I_CONTACT = 65,      /* [2] pad contact masks */
    I_HAVE_LAST = 67, I_LAST_BASE, I_LAST_TICK, I_MOVED_BY_HAND, I_KIN_STATUS, I_FK_TOTAL,
    I_NEED_ANCHOR = 73,  /* [2] */
    I_FELL_NOW = 75,
    I_UPDATED = 76,      /* [2] */
    I_LEG10 = 78,        /* [6] */
    I_P_NOISE = 84, I_NOISE_N, I_NOISE_I, I_P_EV, I_EV_CAP, I_N_EV, I_T0,
    I_SIZE = 91
};

#define N_RING_SENSORS 3
#define N_PADS 3
#define EV_WIDTH 6 /* ring, sensor, t_us, value_um, echo, true_m */

int pg_step_layout(int64_t *out, int n);
int pg_plant_step(double *D, int64_t *I, int64_t dt_us, const double *setpoints, int release_a,
                  int release_b, int enabled);
void pg_plant_finish(double *D, int64_t *I);
void pg_plant_refresh(double *D, int64_t *I);
int pg_plant_step_10um(double *D, int64_t *I, int64_t dt_us, int has_setpoints, int64_t s1,
                       int64_t s2, int64_t s3, int64_t s4, int64_t s5, int64_t s6, int release_a,
                       int release_b, int enabled);
int pg_plant_frames(const int64_t *I, uint8_t *out, int size);
int pg_plant_all_hold(double *D, int64_t *I, double lo, double hi, double deadband);
int pg_bus_layout(void);
int pg_bus_offsets(int64_t *out, int n);
int pg_bus_take(int64_t *E, int fid, const uint8_t *data, int len);

/* The offsets, in the order hil/plant/native.py lists them (StepLayout). */
int pg_step_layout(int64_t *out, int n)
{
    static const int64_t layout[] = {
        D_SPEED, D_STOP_LO, D_STOP_HI, D_LEG_Q, D_REACH, D_CTRAVEL, D_INNER, D_REANCHOR,
        D_ROUGH, D_MOUNT, D_COS_HALF, D_RMIN, D_RMAX, D_US_Q, D_NOISE, D_FK_RES, D_RHO, D_TOL,
        D_MAX_STEP, D_MAX_COS, D_DET, D_PAD_DIRS, D_SENSOR_DIRS, D_LEG_POS, D_LEG_SP,
        D_LEG_BEFORE, D_POSE, D_U, D_SEC, D_GAP, D_PADG, D_RANGE, D_US_M, D_REL_PREV, D_SCRATCH,
        D_SIZE,
        I_FULL_US, I_N_CIRCLE, I_NI, I_NBR, I_NB, I_BEAM_AXIS, I_STEPS, I_ROUGH, I_PERIOD,
        I_PHASE, I_MAX_ITER, I_P_INTERIOR, I_P_BROUGH, I_P_BOUNDARY, I_P_CIRCLE, I_P_SOLVER_A,
        I_P_SOLVER_B, I_P_TUBE, I_T_US, I_TICK, I_FALLEN, I_HAS_SP, I_ENABLED, I_STOP_MASK,
        I_TRAVEL, I_RELEASE, I_BLOCKED, I_ARMED, I_GAP_OK, I_PADG_OK, I_RANGE_OK, I_US_ECHO,
        I_US_T, I_US_UM, I_CONTACT, I_HAVE_LAST, I_LAST_BASE, I_LAST_TICK, I_MOVED_BY_HAND,
        I_KIN_STATUS, I_FK_TOTAL, I_NEED_ANCHOR, I_FELL_NOW, I_UPDATED, I_LEG10, I_P_NOISE,
        I_NOISE_N, I_NOISE_I, I_P_EV, I_EV_CAP, I_N_EV, I_T0, I_SIZE,
    };
    int m = (int)(sizeof layout / sizeof layout[0]);
    for (int i = 0; i < m && i < n; ++i) {
        out[i] = layout[i];
    }
    return m;
}

static const double *ptr(const int64_t *I, int k)
{
    return (const double *)(intptr_t)I[k];
}

/* Python's // and % on integers (floor division, a non-negative remainder for n > 0) */
static int64_t floor_div(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

static int64_t floor_mod(int64_t a, int64_t b)
{
    return a - floor_div(a, b) * b;
}

/* Python's max(a, b) and min(a, b): the first argument unless the second is greater/smaller */
static double py_max(double a, double b) { return b > a ? b : a; }
static double py_min(double a, double b) { return b < a ? b : a; }

/* ---- legs (hil.plant.actuators.LegActuators) ----------------------------------------------- */
static int64_t stop_mask(const double *D)
{
    const double eps = 1e-12;
    double lo = D[D_STOP_LO] + eps, hi = D[D_STOP_HI] - eps;
    int64_t m = 0;
    for (int i = 0; i < 6; ++i) {
        double x = D[D_LEG_POS + i];
        if (x <= lo || x >= hi) {
            m |= (int64_t)1 << i;
        }
    }
    return m;
}

/* LegActuators.step without a fault hook: returns whether a leg moved */
static int legs_step(double *D, int64_t *I, int64_t dt_us, int blocked)
{
    if (!I[I_HAS_SP] || !I[I_ENABLED] || blocked) {
        I[I_STOP_MASK] = stop_mask(D);
        return 0;
    }
    double lo = D[D_STOP_LO], hi = D[D_STOP_HI];
    double vmax = D[D_SPEED] * (double)dt_us * 1e-6;
    double next[6];
    int moved = 0;
    for (int i = 0; i < 6; ++i) {
        double x = D[D_LEG_POS + i];
        double target = py_min(py_max(D[D_LEG_SP + i], lo), hi);
        double d = target - x;
        double delta = py_min(py_max(d, -vmax), vmax);
        if (delta != 0.0) {
            moved = 1;
        }
        next[i] = fabs(d) <= vmax ? target : x + delta;
    }
    if (moved) {
        for (int i = 0; i < 6; ++i) {
            D[D_LEG_POS + i] = next[i];
        }
    }
    I[I_STOP_MASK] = stop_mask(D);
    return moved;
}

/* ---- rings ------------------------------------------------------------------------------- */
static void invalidate(int64_t *I, int r)
{
    I[I_GAP_OK + r] = 0;
    I[I_PADG_OK + r] = 0;
    for (int k = 0; k < N_RING_SENSORS; ++k) {
        I[I_RANGE_OK + N_RING_SENSORS * r + k] = 0;
    }
}

static const double *pad_gaps(double *D, int64_t *I, int r)
{
    double *g = D + D_PADG + N_PADS * r;
    if (!I[I_PADG_OK + r]) {
        pg_pad_gaps(ptr(I, I_P_TUBE + r), D + D_POSE + 12 * r, D + D_PAD_DIRS, N_PADS,
                    D[D_INNER], g);
        I[I_PADG_OK + r] = 1;
    }
    return g;
}

/* Plant._contacts as a mask (bit k = pad k+1) */
static int64_t contacts(double *D, int64_t *I, int r)
{
    int64_t travel = I[I_TRAVEL + r];
    if (travel == 0 || (I[I_BLOCKED + r] && I[I_ARMED + r])) {
        return 0;
    }
    const double *g = pad_gaps(D, I, r);
    double ext = (double)travel / (double)I[I_FULL_US] * D[D_REACH] - D[D_CTRAVEL];
    int64_t m = 0;
    for (int k = 0; k < N_PADS; ++k) {
        if (ext >= g[k]) { /* NaN: no contact */
            m |= (int64_t)1 << k;
        }
    }
    return m;
}

static int holding(double *D, int64_t *I, int r)
{
    return contacts(D, I, r) == (1 << N_PADS) - 1;
}

static double ring_gap(double *D, int64_t *I, int r)
{
    if (!I[I_GAP_OK + r]) {
        D[D_GAP + r] = pg_pose_gap(ptr(I, I_P_TUBE + r), D + D_POSE + 12 * r, ptr(I, I_P_CIRCLE),
                                   (int)I[I_N_CIRCLE], D[D_INNER]) - D[D_ROUGH];
        I[I_GAP_OK + r] = 1;
    }
    return D[D_GAP + r];
}

static double true_range(double *D, int64_t *I, int r, int k)
{
    int slot = N_RING_SENSORS * r + k;
    if (!I[I_RANGE_OK + slot]) {
        D[D_RANGE + slot] = pg_sensor_range(
            ptr(I, I_P_TUBE + r), D + D_POSE + 12 * r, D + D_SENSOR_DIRS + 3 * k, D[D_MOUNT],
            (int)I[I_BEAM_AXIS], (int)I[I_STEPS], ptr(I, I_P_INTERIOR), (int)I[I_NI],
            ptr(I, I_P_BROUGH), (int)I[I_NBR], ptr(I, I_P_BOUNDARY), (int)I[I_NB],
            D[D_COS_HALF], (int)I[I_ROUGH]);
        I[I_RANGE_OK + slot] = 1;
    }
    return D[D_RANGE + slot];
}

/* Plant._place_free_native: FK from the holding ring, the section of the free ring's new pose
 * (first anchor only; a re-anchor is left to Python) */
static void place_free(double *D, int64_t *I, int base)
{
    int free_ring = 1 - base;
    int use_prev = I[I_HAVE_LAST] && I[I_LAST_BASE] == base && I[I_LAST_TICK] == I[I_TICK] - 1;
    if (!I[I_HAVE_LAST] || I[I_LAST_BASE] != base || I[I_MOVED_BY_HAND]) {
        D[D_DET + base] = 0.0;
        I[I_MOVED_BY_HAND] = 0;
    }
    double *rel_new = D + D_SCRATCH, *free_new = D + D_SCRATCH + 12;
    int it = 0;
    double res = 0.0;
    int status = pg_place_free(
        D + D_POSE + 12 * base, D + D_POSE + 12 * free_ring, D + D_REL_PREV, use_prev,
        ptr(I, I_P_SOLVER_A + base), ptr(I, I_P_SOLVER_B + base), D[D_RHO + base],
        D + D_LEG_POS, D[D_TOL + base], (int)I[I_MAX_ITER + base], D[D_MAX_STEP + base],
        D[D_MAX_COS + base], D + D_DET + base, rel_new, free_new, &it, &res);
    for (int i = 0; i < 12; ++i) {
        D[D_REL_PREV + i] = rel_new[i];
    }
    I[I_FK_TOTAL] += it;
    I[I_HAVE_LAST] = 1;
    I[I_LAST_BASE] = base;
    I[I_LAST_TICK] = I[I_TICK];
    if (status != 0) {
        I[I_KIN_STATUS] = status;
        D[D_FK_RES] = res;
        for (int i = 0; i < 6; ++i) {
            D[D_LEG_POS + i] = D[D_LEG_BEFORE + i];
        }
        I[I_STOP_MASK] = stop_mask(D);
        return;
    }
    double *pose = D + D_POSE + 12 * free_ring;
    for (int i = 0; i < 12; ++i) {
        pose[i] = free_new[i];
    }
    invalidate(I, free_ring);
    double out[3];
    pg_section(ptr(I, I_P_TUBE + free_ring), pose, D[D_U + free_ring], out);
    D[D_U + free_ring] = out[0];
    if (fabs(out[0]) <= D[D_REANCHOR]) {
        D[D_SEC + 2 * free_ring] = out[1];
        D[D_SEC + 2 * free_ring + 1] = out[2];
    } else {
        I[I_NEED_ANCHOR + free_ring] = 1;
    }
}

/* The outputs derived from the state: contact masks, clearances, quantised legs */
void pg_plant_refresh(double *D, int64_t *I)
{
    for (int r = 0; r < 2; ++r) {
        I[I_CONTACT + r] = contacts(D, I, r);
        (void)ring_gap(D, I, r);
    }
    double q = D[D_LEG_Q];
    for (int i = 0; i < 6; ++i) {
        I[I_LEG10 + i] = (int64_t)nearbyint(nearbyint(D[D_LEG_POS + i] / q) * q * 1e5);
    }
}

/* Plant._fire over (I[T0], I[T_US]] and the outputs */
void pg_plant_finish(double *D, int64_t *I)
{
    int64_t t0 = I[I_T0], t1 = I[I_T_US];
    int64_t n = N_RING_SENSORS, period = I[I_PERIOD];
    const double *noise = ptr(I, I_P_NOISE);
    double *ev = (double *)(intptr_t)I[I_P_EV];
    int64_t n_ev = 0;
    for (int r = 0; r < 2; ++r) {
        I[I_UPDATED + r] = 0;
        if (t1 <= t0) {
            continue;
        }
        int64_t phase = I[I_PHASE + r];
        int64_t j = floor_div((t0 - phase) * n, period);
        while (phase + floor_div(j * period, n) <= t0) {
            ++j;
        }
        while (phase + floor_div((j - 1) * period, n) > t0) {
            --j;
        }
        for (;;) {
            int64_t tf = phase + floor_div(j * period, n);
            if (tf > t1) {
                break;
            }
            int k = (int)floor_mod(j, n);
            ++j;
            double true_m = true_range(D, I, r, k);
            double nz = 0.0;
            if (D[D_NOISE] > 0.0) {
                nz = I[I_NOISE_I] < I[I_NOISE_N] ? noise[I[I_NOISE_I]] : 0.0;
                ++I[I_NOISE_I]; /* Python checks the count before every step */
            }
            double v = 0.0;
            int echo = 0;
            if (isfinite(true_m) && D[D_RMIN] <= true_m && true_m <= D[D_RMAX]) {
                v = py_max(true_m + nz, 0.0);
                v = nearbyint(v / D[D_US_Q]) * D[D_US_Q];
                echo = 1;
            }
            int slot = N_RING_SENSORS * r + k;
            D[D_US_M + slot] = v;
            I[I_US_ECHO + slot] = echo;
            I[I_US_T + slot] = tf;
            I[I_UPDATED + r] = 1;
            if (n_ev < I[I_EV_CAP]) {
                double *e = ev + EV_WIDTH * n_ev;
                e[0] = r;
                e[1] = k;
                e[2] = (double)tf;
                e[3] = echo ? nearbyint(v * 1e6) : 0.0;
                e[4] = echo;
                e[5] = true_m;
            }
            ++n_ev;
        }
        if (I[I_UPDATED + r]) {
            for (int k = 0; k < N_RING_SENSORS; ++k) {
                int slot = N_RING_SENSORS * r + k;
                I[I_US_UM + slot] =
                    I[I_US_ECHO + slot] ? (int64_t)nearbyint(D[D_US_M + slot] * 1e6) : 0;
            }
        }
    }
    I[I_N_EV] = n_ev;
    pg_plant_refresh(D, I);
}

/* Plant.step_us up to the sensors (returns 1 when a ring's tube must be re-anchored first:
 * Python does it, then calls pg_plant_finish), else everything (returns 0). */
int pg_plant_step(double *D, int64_t *I, int64_t dt_us, const double *setpoints, int release_a,
                  int release_b, int enabled)
{
    int release[2] = {release_a != 0, release_b != 0};
    I[I_HAS_SP] = setpoints != NULL;
    if (setpoints != NULL) {
        for (int i = 0; i < 6; ++i) {
            D[D_LEG_SP + i] = setpoints[i];
        }
    }
    I[I_T0] = I[I_T_US];
    I[I_KIN_STATUS] = 0;
    I[I_FELL_NOW] = 0;
    I[I_NEED_ANCHOR] = 0;
    I[I_NEED_ANCHOR + 1] = 0;
    I[I_ENABLED] = enabled != 0;
    if (!I[I_FALLEN]) {
        for (int r = 0; r < 2; ++r) {
            if (I[I_BLOCKED + r] && !I[I_ARMED + r] && (release[r] || !holding(D, I, r))) {
                I[I_ARMED + r] = 1;
            } else if (!I[I_BLOCKED + r]) {
                I[I_ARMED + r] = 0;
            }
            I[I_RELEASE + r] = release[r];
            int64_t t = I[I_TRAVEL + r];
            I[I_TRAVEL + r] = release[r] ? (t - dt_us > 0 ? t - dt_us : 0)
                                         : (t + dt_us < I[I_FULL_US] ? t + dt_us : I[I_FULL_US]);
        }
        int hold_a = holding(D, I, 0), hold_b = holding(D, I, 1);
        if (!hold_a && !hold_b) {
            I[I_FALLEN] = 1;
            I[I_FELL_NOW] = 1;
        } else {
            for (int i = 0; i < 6; ++i) {
                D[D_LEG_BEFORE + i] = D[D_LEG_POS + i];
            }
            if (legs_step(D, I, dt_us, hold_a && hold_b)) {
                place_free(D, I, hold_a ? 0 : 1);
            }
        }
    }
    I[I_T_US] += dt_us;
    I[I_TICK] += 1;
    if (I[I_NEED_ANCHOR] || I[I_NEED_ANCHOR + 1]) {
        return 1;
    }
    pg_plant_finish(D, I);
    return 0;
}

/* pg_plant_step with the setpoints as the SimLegSet frames carry them (10 µm units): the same
 * conversion as the Python side's float64(v) * 1e-5 */
int pg_plant_step_10um(double *D, int64_t *I, int64_t dt_us, int has_setpoints, int64_t s1,
                       int64_t s2, int64_t s3, int64_t s4, int64_t s5, int64_t s6, int release_a,
                       int release_b, int enabled)
{
    double sp[6] = {(double)s1 * 1e-5, (double)s2 * 1e-5, (double)s3 * 1e-5,
                    (double)s4 * 1e-5, (double)s5 * 1e-5, (double)s6 * 1e-5};
    return pg_plant_step(D, I, dt_us, has_setpoints ? sp : NULL, release_a, release_b, enabled);
}

/* The plant's sim I/O frames of the current state (hil.sim.plant_bus.PlantBus.inputs without
 * fault injection), packed by the DBC's generated code, in the order SimLegPos123_N1,
 * SimLegPos456_N1, SimClampIn_N1, SimUltrasonic_N1, SimClampIn_N2, SimUltrasonic_N2: 36 bytes.
 * Returns the bytes written, or -1 when a value is outside its signal's range (the Python
 * packers then raise the error) or the buffer is too small. */
int pg_plant_frames(const int64_t *I, uint8_t *out, int size)
{
    if (size < 36) {
        return -1;
    }
    for (int k = 0; k < 6; ++k) {
        if (I[I_LEG10 + k] < 0 || I[I_LEG10 + k] > 65535) {
            return -1;
        }
    }
    for (int k = 0; k < 6; ++k) {
        if (I[I_US_UM + k] < 0 || I[I_US_UM + k] > 1048575) {
            return -1;
        }
    }
    uint8_t tick_low = (uint8_t)(I[I_TICK] & 0xFF);
    uint8_t stop = (uint8_t)I[I_STOP_MASK];
    struct ringclimb_sim_leg_pos123_n1_t a = {
        .leg1_pos_10um = (uint16_t)I[I_LEG10], .leg2_pos_10um = (uint16_t)I[I_LEG10 + 1],
        .leg3_pos_10um = (uint16_t)I[I_LEG10 + 2], .tick_low = tick_low,
        .end_stop = (uint8_t)(stop & 7u), .drive_fault = 0};
    struct ringclimb_sim_leg_pos456_n1_t b = {
        .leg4_pos_10um = (uint16_t)I[I_LEG10 + 3], .leg5_pos_10um = (uint16_t)I[I_LEG10 + 4],
        .leg6_pos_10um = (uint16_t)I[I_LEG10 + 5], .tick_low = tick_low,
        .end_stop = (uint8_t)((stop >> 3) & 7u), .drive_fault = 0};
    int n = 0;
    if (ringclimb_sim_leg_pos123_n1_pack(out, &a, 8) != 8 ||
        ringclimb_sim_leg_pos456_n1_pack(out + 8, &b, 8) != 8) {
        return -1;
    }
    n = 16;
    for (int r = 0; r < 2; ++r) {
        int64_t travel = I[I_TRAVEL + r];
        uint8_t pads = (uint8_t)I[I_CONTACT + r];
        uint8_t closed = travel == I[I_FULL_US], open = travel == 0;
        const int64_t *um = I + I_US_UM + 3 * r, *echo = I + I_US_ECHO + 3 * r;
        int rc_c, rc_u;
/* ring r's SimClampIn and SimUltrasonic frames (node N = r + 1: the same signals) */
#define PACK_RING_IO(N)                                                                        \
    do {                                                                                       \
        struct ringclimb_sim_clamp_in_##N##_t c = {                                            \
            .pad_contact = pads, .closed_sw = closed, .open_sw = open, .tick_low = tick_low};  \
        struct ringclimb_sim_ultrasonic_##N##_t u = {                                          \
            .us1_um = (uint32_t)(echo[0] ? um[0] : 0),                                         \
            .us2_um = (uint32_t)(echo[1] ? um[1] : 0),                                         \
            .us3_um = (uint32_t)(echo[2] ? um[2] : 0), .echo1 = echo[0] != 0,                  \
            .echo2 = echo[1] != 0, .echo3 = echo[2] != 0};                                     \
        rc_c = ringclimb_sim_clamp_in_##N##_pack(out + n, &c, 2);                              \
        rc_u = ringclimb_sim_ultrasonic_##N##_pack(out + n + 2, &u, 8);                        \
    } while (0)
        if (r == 0) {
            PACK_RING_IO(n1);
        } else {
            PACK_RING_IO(n2);
        }
#undef PACK_RING_IO
        if (rc_c != 2 || rc_u != 8) {
            return -1;
        }
        n += 10;
    }
    return n;
}

/* hil.plant.invariants._all_hold on the current state: 1 only when the invariant check has no
 * finding (every ring-holding, leg, setpoint and clearance condition holds); 0 sends the tick
 * to the full Python check.  lo/hi: the stroke widened by the check's tolerance. */
int pg_plant_all_hold(double *D, int64_t *I, double lo, double hi, double deadband)
{
    int hold_a = holding(D, I, 0), hold_b = holding(D, I, 1);
    if (I[I_FALLEN] || !(hold_a || hold_b) || I[I_KIN_STATUS]) {
        return 0;
    }
    for (int k = 0; k < 6; ++k) {
        double x = D[D_LEG_POS + k];
        if (!(lo <= x && x <= hi)) {
            return 0;
        }
    }
    if (I[I_HAS_SP]) {
        for (int k = 0; k < 6; ++k) {
            double x = D[D_LEG_SP + k];
            if (!(lo <= x && x <= hi)) {
                return 0;
            }
        }
        if (hold_a && hold_b && I[I_ENABLED]) {
            for (int k = 0; k < 6; ++k) {
                if (!(fabs(D[D_LEG_SP + k] - D[D_LEG_POS + k]) <= deadband)) {
                    return 0;
                }
            }
        }
    }
    return ring_gap(D, I, 0) > 0.0 && ring_gap(D, I, 1) > 0.0;
}

/* ---- the plant's input latch (hil.sim.plant_bus.PlantBus on the compiled path) -------------
 * E (int64): the latest accepted leg setpoints (10 µm) with a mask of those received, the
 * legs' enable, both clamps' release drive, and per plant-bound message (SimLegSet123_N1,
 * SimLegSet456_N1, SimClampOut_N1, SimClampOut_N2, set by Python from the DBC) its frame id,
 * E2E data id, length and counter check state. */
enum {
    E_SP = 0,        /* [6] */
    E_HAVE = 6,      /* bit i: setpoint i received */
    E_ENABLE = 7,
    E_RELEASE = 8,   /* [2] */
    E_MSG = 10,      /* [4][E_MSG_WIDTH] */
    E_MSG_WIDTH = 7, /* fid, data id, length, max delta, last counter, synced, fresh */
    E_SIZE = E_MSG + 4 * E_MSG_WIDTH
};

int pg_bus_layout(void) { return E_SIZE; }

/* The latch's offsets E_SP, E_HAVE, E_ENABLE, E_RELEASE, E_MSG, E_MSG_WIDTH, E_SIZE (the tests
 * compare them with hil.plant.native.InputLatch); returns how many. */
int pg_bus_offsets(int64_t *out, int n)
{
    static const int64_t layout[] = {E_SP, E_HAVE, E_ENABLE, E_RELEASE, E_MSG, E_MSG_WIDTH,
                                     E_SIZE};
    int m = (int)(sizeof layout / sizeof layout[0]);
    for (int i = 0; i < m && i < n; ++i) {
        out[i] = layout[i];
    }
    return m;
}

/* One node output for the plant: the E2E check (length, CRC, counter: hil.sim.simcodec.
 * FastE2EReceiver's verdicts, by the firmware's rc_e2e_rx_check), then the signals into the
 * latch.  Returns 1 accepted (OK or INITIAL), 0 rejected, -1 not one of the four messages. */
int pg_bus_take(int64_t *E, int fid, const uint8_t *data, int len)
{
    int k = 0;
    while (k < 4 && E[E_MSG + E_MSG_WIDTH * k] != fid) {
        ++k;
    }
    if (k == 4) {
        return -1;
    }
    int64_t *m = E + E_MSG + E_MSG_WIDTH * k;
    rc_e2e_rx_t rx = {.last_counter = (uint8_t)m[4], .max_delta = (uint8_t)m[3],
                      .synced = m[5] != 0, .fresh = m[6] != 0};
    if (len < 0 || len > 8) {
        return 0;
    }
    int rc = rc_e2e_rx_check(&rx, (uint8_t)m[1], data, (uint8_t)len, (uint8_t)m[2]);
    m[4] = rx.last_counter;
    m[5] = rx.synced;
    m[6] = rx.fresh;
    if (rc != RC_E2E_OK) {
        return 0;
    }
    if (k == 0) {
        struct ringclimb_sim_leg_set123_n1_t a;
        if (ringclimb_sim_leg_set123_n1_unpack(&a, data, (size_t)len) != 0) {
            return 0;
        }
        E[E_SP] = a.leg1_set_10um;
        E[E_SP + 1] = a.leg2_set_10um;
        E[E_SP + 2] = a.leg3_set_10um;
        E[E_HAVE] |= 7;
        E[E_ENABLE] = a.enable != 0;
    } else if (k == 1) {
        struct ringclimb_sim_leg_set456_n1_t b;
        if (ringclimb_sim_leg_set456_n1_unpack(&b, data, (size_t)len) != 0) {
            return 0;
        }
        E[E_SP + 3] = b.leg4_set_10um;
        E[E_SP + 4] = b.leg5_set_10um;
        E[E_SP + 5] = b.leg6_set_10um;
        E[E_HAVE] |= 0x38;
        E[E_ENABLE] = b.enable != 0;
    } else if (k == 2) {
        struct ringclimb_sim_clamp_out_n1_t c;
        if (ringclimb_sim_clamp_out_n1_unpack(&c, data, (size_t)len) != 0) {
            return 0;
        }
        E[E_RELEASE] = c.release != 0;
    } else {
        struct ringclimb_sim_clamp_out_n2_t c;
        if (ringclimb_sim_clamp_out_n2_unpack(&c, data, (size_t)len) != 0) {
            return 0;
        }
        E[E_RELEASE + 1] = c.release != 0;
    }
    return 1;
}
