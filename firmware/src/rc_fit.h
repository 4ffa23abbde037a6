/* ringclimb firmware core — circle-fit centring (paper §4.3, eq. 5).
 *
 * The three ultrasonic sensors sit at 90, 210 and 330 degrees on a circle of sensor_radius_um,
 * beams toward the ring centre.  Reading d_i (µm) puts a surface point at rho_i = sensor_radius -
 * d_i along the sensor's direction.  The circumcircle of the three points gives the structure's
 * centre (dx, dy) in the ring frame and its radius.  With the sensors' fixed layout the linear
 * system has integer coefficients in rho (the sqrt(3) of the layout is applied once, at the end):
 *   u = sqrt(3) dx:  rho2 u + (2 rho1 + rho2) dy = rho1^2 - rho2^2
 *                   -rho3 u + (2 rho1 + rho3) dy = rho1^2 - rho3^2
 * so dy is an exact rational and dx one multiplication away; both are correctly rounded to the µm
 * (dx to within 2^-20 µm of that).
 *
 * Errors: RC_ERR_RANGE for a reading outside [sensor_min_um, sensor_max_um] (or a mounting that
 * puts |rho| beyond 2^19 µm), RC_ERR_DEGENERATE for collinear or nearly collinear points (a centre
 * or radius beyond fit_max_radius_um).
 */
#ifndef RC_FIT_H
#define RC_FIT_H

#include "rc_robot.h"

typedef struct {
    int32_t dx_um; /* structure centre in the ring frame */
    int32_t dy_um;
    int32_t r_um;  /* structure radius */
    int32_t dx_q8; /* the same at 1/256 µm */
    int32_t dy_q8;
    int32_t r_q8;
} rc_fit_out_t;

int rc_fit_circle3(const rc_robot_t *robot, const int32_t d_um[RC_SENSORS], rc_fit_out_t *out);

#endif
