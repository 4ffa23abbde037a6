/* ringclimb firmware core — shared types, fixed-point formats and error codes.
 *
 * Units and formats used throughout the core (every variable name carries its unit):
 *   *_um     int32   micrometres                     range ±2147 m (we use |x| < 10 m)
 *   *_q8     int32   micrometres / 256 (8 fraction bits), for full-precision telemetry
 *   *_q30    int32   dimensionless, value = raw / 2^30, range [-2, 2); unit vectors, rotations
 *   *_udeg   int64   micro-degrees (typed angles)
 *   *_bam    uint32  binary angle, 2^32 per full turn (wraps naturally)
 * Products of two int32 quantities are formed in int64; every narrowing is an explicit rounding
 * (round half away from zero unless a function says otherwise) with saturation where noted.
 */
#ifndef RC_TYPES_H
#define RC_TYPES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef int32_t q30_t;

#define RC_Q30_ONE ((q30_t)(1L << 30))

/* Error codes: functions return RC_OK (0) or one of these negative values. */
enum {
    RC_OK = 0,
    RC_ERR_ARG = -1,          /* null pointer or argument outside its documented domain */
    RC_ERR_RANGE = -2,        /* an input reading or value is outside its allowed range */
    RC_ERR_DEGENERATE = -3,   /* geometry is degenerate (collinear points, zero vector) */
    RC_ERR_OVERFLOW = -4,     /* a result would not fit its fixed-point format */
    RC_ERR_BEAM = -5,         /* beam-aware centring: the model does not apply (rc_centring.h) */
    RC_ERR_LEG_SHORT = -10,   /* contour: a leg shorter than its stroke allows */
    RC_ERR_LEG_LONG = -11,    /* contour: a leg longer than its stroke allows */
    RC_ERR_JOINT_A = -12,     /* contour: leg too far from ring A's normal */
    RC_ERR_JOINT_B = -13,     /* contour: leg too far from ring B's normal */
    RC_ERR_SINGULAR = -14,    /* contour: configuration too close to a singularity */
    RC_ERR_SYNTAX = -20,      /* console: malformed command or argument */
    /* -30..-34 are RC_E2E_ERR_* (rc_e2e.h), -40..-41 RC_PARAM_ERR_* (rc_params.h) */
};

#define RC_LEGS 6
#define RC_SENSORS 3

#endif
