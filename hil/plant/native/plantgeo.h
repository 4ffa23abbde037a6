/* The plant's compiled entry points shared between plantgeo.c (geometry, sensors, forward
 * kinematics) and plantstep.c (the whole per-tick step).  Simulator code, float64. */
#ifndef PLANTGEO_H
#define PLANTGEO_H

#include <stdint.h>

double pg_sensor_range(const double *tube, const double *pose, const double *dir, double mount,
                       int beam_axis, int steps, const double *interior, int n_interior,
                       const double *boundary_rough, int n_boundary_rough,
                       const double *boundary, int n_boundary, double cos_half, int rough);
void pg_pad_gaps(const double *tube, const double *pose, const double *pad_dirs, int n,
                 double inner, double *out);
double pg_pose_gap(const double *tube, const double *pose, const double *circle, int n,
                   double inner);
int pg_section(const double *tube, const double *pose, double u, double *out);
int pg_place_free(const double *base_pose, const double *free_pose, const double *prev_rel,
                  int use_prev, const double *a, const double *b, double rho, const double *L,
                  double tol, int max_iter, double max_step, double max_step_cos,
                  double *det_sign, double *rel_out, double *free_out, int *iterations,
                  double *residual);

#endif
