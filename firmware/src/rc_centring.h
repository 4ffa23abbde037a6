/* ringclimb firmware core — beam-aware centring estimate (brief §3, beyond the paper).
 *
 * MODEL.  Sensor i sits at s_i = R n_i (R = sensor_radius_um, n_i the unit vector at 90, 210,
 * 330 degrees in the ring frame) and looks along -n_i with a cone of half-angle theta.  A wide
 * beam returns the NEAREST echo in its cone.  For a circular cross-section (centre c, radius r)
 * whose centre direction lies inside the cone, the nearest surface point lies on the segment from
 * s_i to c, so the reading d_i constrains the distance from the sensor to the centre:
 *     |s_i - c| = d_i + r =: t_i                                    (i = 1, 2, 3)
 * (the paper's plain method, rc_fit_circle3, instead puts a surface point on the beam axis at
 * distance d_i, which is biased when the structure is off-centre).  Three readings, three
 * unknowns (cx, cy, r): a problem of Apollonius.
 *
 * DERIVATION (symmetric form; e_i = d_i - mean(d), E = sum e_i^2, P = e_1 e_2 e_3, T = mean(d) + r
 * so that t_i = T + e_i).  Since |s_i| = R and sum n_i = 0:
 *     t_i^2 = R^2 - 2R n_i.c + |c|^2,   so   2T e_i + e_i^2 - E/3 = -2R n_i.c      (linear in c)
 *     sum t_i^2 = 3R^2 + 3|c|^2,        so   |c|^2 = T^2 + E/3 - R^2.
 * The linear equations give c as a function of T (multiply by n_i and sum: sum n_i n_i^T = 3/2 I),
 * with w_i = 2T e_i + e_i^2:
 *     c(T) = -(1/(3R)) sum_i w_i n_i,   sqrt(3) cx = (w_2 - w_3) / (2R),   cy = (E - 3 w_1) / (6R),
 * and substituting into |c|^2, with |sum e_i n_i|^2 = 3E/2, (sum e_i n_i).(sum e_i^2 n_i) =
 * 3/2 sum e_i^3 = 9P/2 and |sum e_i^2 n_i|^2 = 3/2 sum e_i^4 - E^2/2 = E^2/4 (zero-sum triple),
 * leaves (9R^2 - 6E) T^2 - 18 P T - (6R^2 - E)^2 / 4 = 0, that is
 *     k T^2 - 6 P T - W^2/12 = 0,   k = 3R^2 - 2E,   W = 6R^2 - E.
 * With k > 0 the roots have opposite signs (product -W^2/(12k) < 0): exactly one positive root,
 *     T = (3P + sqrt(9P^2 + k W^2/12)) / k = (W^2/12) / (sqrt(9P^2 + k W^2/12) - 3P),
 * and then r = T - mean(d).  k -> 0 is the straight-wall limit (E = 3R^2/2 exactly for the
 * perpendicular distances from the three sensors to a line): the circle of infinite radius, the
 * analogue of collinear points in the plain fit.  Centred structure: E = P = 0, T = R, c = 0.
 * In integers (f_i = 3 e_i = 3 d_i - sum d, F2 = sum f_i^2, F3 = f_1 f_2 f_3):
 *     9k = K9 = 27R^2 - 2F2,   9W = M9 = 54R^2 - F2,   G(T) = 108 K9 T^2 - 216 F3 T - M9^2 = 0.
 *
 * CONE.  Sensor i sees the centre inside its cone iff the angle between c - s_i and -n_i is at
 * most theta:  R - n_i.c >= t_i cos(theta);  with the linear equations that is, exactly,
 *     54R^2 + 18T f_i + 3f_i^2 - F2 >= 18R (3T + f_i) cos(theta).
 * For theta <= 25 deg every centre inside all three cones has E <= 1.04 R^2 (k >= 0.93 R^2), far
 * from the k = 0 limit; at about 28 deg the cones would reach the corners of the sensor triangle
 * where k <= 0.  Hence the half-angle domain below.
 *
 * FIXED POINT (rc_centring.c states a bound for every intermediate; all below 2^63).
 *   1. Exact int64 integers D, f_i, F2, F3 (|F3| < 2^60), K9, M9 (< 2^44); K9 <= 0 is rejected.
 *   2. Estimate T0 (1/256 µm) from the closed form with the integers scaled to Q25 by shifts (in
 *      units of the power of two L, L/2 <= R < L): one rc_isqrt64, one division, the
 *      cancellation-free branch chosen by the sign of F3.  Within 2^-8 µm in the accepted domain.
 *   3. Newton on G: G(T0) and G'(T0) from the exact integers through rc_mul64x32_shr (G to 163
 *      units of 2^32, i.e. < 2^-25 µm in T at R = 240 mm), one division per step; G is convex
 *      with T+ - T- >= T+, so a step of e leaves < e^2 / T+.  One step in the accepted domain
 *      (stops after a step < 2^-4 µm; at most 4).  |T - T_exact| < 2^-22 µm (tested).
 *   4. cy and sqrt(3) cx from c(T) in 1/65536 µm (two divisions), 1/sqrt(3) to 2^-62 (two Q31
 *      words); r = T - D/3 without a division (D mod 3 picks a constant).
 *   5. Cone: the exact-form inequality above in 1/256 µm, cos(theta) from rc_sincos (Q30).
 * Accuracy against float64 on 10^7 random inputs: dx, dy, r within 0.5 + 8e-6 µm (correctly
 * rounded except within 8e-6 µm of a tie), the q8 values within 0.5 + 0.003 LSB.  Verdicts agree
 * except within rounding of a threshold (a cone edge, k = 0, r = 0, fit_max_radius_um).
 *
 * ARGUMENTS AND UNITS.
 *   robot              sensor_radius_um R in [2^14, 2^19) µm (16.4 .. 524 mm), sensor_min_um,
 *                      sensor_max_um (reading range, inclusive), fit_max_radius_um in [1, 2^21].
 *   d_um[3]            readings in µm (int32), sensors at 90, 210, 330 deg; must be within
 *                      [sensor_min_um, sensor_max_um] and within [1, 2^19) µm.
 *   beam_half_angle_mdeg  cone half-angle theta in millidegrees, 1 .. 25000 (brief §2: 12000).
 *   out                same struct as the plain fit (rc_fit.h): dx_um, dy_um = structure centre in
 *                      the ring frame, r_um = its radius, µm rounded to nearest; *_q8 the same at
 *                      1/256 µm.  Written only on RC_OK.
 *
 * RETURNS (checked in this order).
 *   RC_ERR_ARG         null pointer, or beam_half_angle_mdeg outside 1 .. 25000.
 *   RC_ERR_RANGE       a reading outside its range, or R / fit_max_radius_um outside the above.
 *   RC_ERR_DEGENERATE  no finite circle: k <= 0 (the straight-wall limit and beyond: readings
 *                      spread like the distances to a line or more), or a radius or centre
 *                      component beyond fit_max_radius_um (nearly straight walls).
 *   RC_ERR_BEAM        the beam-aware model does not apply: the solution has r <= 0 (a reading
 *                      longer than the sensor's distance to the centre), or puts the centre outside
 *                      the cone of at least one sensor (the nearest echo is then on the cone's
 *                      edge, not toward the centre: fall back to the plain fit or re-centre).
 *   RC_OK              out holds the estimate.
 *
 * COST (one call): 4 exact 64-bit divisions (estimate, Newton step, cy, sqrt(3) cx), each
 * through rc_udiv64 (two 32-bit hardware divisions on the Cortex-M4, no libgcc 64-bit division)
 * + 1 square root (32-bit hardware divisions only) + 1 rc_sincos + ~12 64x32 products
 * (rc_mul64x32_shr, out of line); 1 division more per extra Newton step (only far outside the
 * accepted domain).  The plain fit: 3 divisions + 1 square root.  Under qemu -icount
 * (mps2-an386, built -Os, ~2.1 KiB of Thumb-2 code): ~2000 instructions per call in the accepted
 * domain; the plain fit ~800 (hil.bench_target).

 * STRAIGHT WALLS.  Exact perpendicular distances to a line give k = 0 exactly (DEGENERATE).  Once
 * rounded to the µm, k may come out slightly positive; the root is then either huge (DEGENERATE
 * by fit_max_radius_um) or a finite spurious one with r <= 0 or off-cone (BEAM): never RC_OK.
 */
#ifndef RC_CENTRING_H
#define RC_CENTRING_H

#include "rc_fit.h"

/* The solution puts the centre outside a sensor's cone, or r <= 0 (see above).  rc_types.h has no
 * suitable code; -5 is free there. */

#define RC_BEAM_HALF_ANGLE_MIN_MDEG 1
#define RC_BEAM_HALF_ANGLE_MAX_MDEG 25000
#define RC_BEAM_SENSOR_RADIUS_MIN_UM ((int32_t)1 << 14)
#define RC_BEAM_SENSOR_RADIUS_LIMIT_UM ((int32_t)1 << 19) /* exclusive */
#define RC_BEAM_READING_LIMIT_UM ((int32_t)1 << 19)       /* exclusive */
#define RC_BEAM_FIT_MAX_LIMIT_UM ((int32_t)1 << 21)       /* inclusive */

int rc_fit_beam3(const rc_robot_t *robot, const int32_t d_um[RC_SENSORS],
                 int32_t beam_half_angle_mdeg, rc_fit_out_t *out);

#endif
