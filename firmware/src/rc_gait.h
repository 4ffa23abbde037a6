/* ringclimb firmware core — the grip/extend gait (brief §3, paper §4.2–4.4) as a pure step
 * function over explicit state: rc_gait_step(gait, cfg, in, out) is called once per control
 * period by the gait master (node 1, ring A) with what the node observed, and says what to
 * command.  No globals; all memory is in rc_gait_t.
 *
 * Phases.  One ring is "free" (its clamp open) while the other holds.  An interval: take the free
 * ring's centring (dx, dy), step its pose — by the paper's update (advance delta along its normal,
 * shift by (dx, dy); parameter steering = 0) or, by default, along the centre line estimated
 * through both rings' centres (steering = 1, see rc_gait_candidate_axis) — run IK with the
 * contour condition, command the legs, wait until they arrive and the sensors have seen the new
 * position.  The step adapts to the curvature (the smoothed turn of the normal per mm).  When the next step fails the contour
 * condition, the largest feasible step (bisected down to 1 mm) is taken and the phase ends: the
 * free ring clamps; only once its clamp is confirmed is the other released.  Climbing moves ring B
 * then ring A; descending moves A then B.  Every phase's starting pose is stored, so `home`
 * replays them in reverse without sensors.
 *
 * Frames.  The gait holds pose_ba: ring B's frame in ring A's frame.  While B is free, the pose
 * stepped and fed to IK is pose_ba itself (legs from A's joints a_i to B's joints b_i).  While A
 * is free it is the pose of A' in B', where X' = X * Rx(pi) flips a ring's frame (y -> -y,
 * z -> -z) so that the free ring again sits on the +z side of the fixed one; IK then uses the
 * joint sets (F b_i, F a_i), F = diag(1, -1, -1).  Telemetry reports which (IkPose.Frame).
 *
 * Safety.  The clamp interlock: the gait releases a ring only when in->clamp of the other ring is
 * CLOSED_CONFIRMED from a fresh, valid frame (the node clears it to UNKNOWN when stale).  Every
 * wait has a timeout that ends in RC_GAIT_FAULT with both clamps commanded closed and the legs
 * holding where they are.  STOP holds the legs and clamps the free ring; ESTOP the same, at once.
 */
#ifndef RC_GAIT_H
#define RC_GAIT_H

#include "rc_fit.h"
#include "rc_ik.h"
#include "rc_params.h"
#include "rc_proto.h"

#define RC_GAIT_PATH_MAX 64 /* stored phases (homing); a climb that needs more stops safely */

/* A stored pose: position and two axes (the third follows from them). */
typedef struct {
    int32_t p_um[3];
    q30_t x_q30[3];
    q30_t z_q30[3];
} rc_gait_pose_rec_t;

typedef enum {
    RC_RING_A = 0,
    RC_RING_B = 1,
} rc_ring_t;

typedef enum {
    RC_GS_IDLE = 0,      /* both clamped, waiting for a job */
    RC_GS_RELEASE,       /* opening the free ring's clamp */
    RC_GS_SETTLE,        /* waiting for a centring measured after the last motion */
    RC_GS_MOVE,          /* legs travelling to the interval's lengths */
    RC_GS_CLAMP,         /* closing the free ring's clamp at the end of a phase */
    RC_GS_HOLD,          /* stopping: legs held, free ring clamping */
    RC_GS_STOPPED,       /* stopped by command, both clamped */
    RC_GS_FAULT,         /* a timeout or an impossible step: legs held, clamps closed */
} rc_gait_state_t;

typedef enum {
    RC_GF_NONE = 0,
    RC_GF_CLAMP_TIMEOUT,   /* a clamp did not confirm (closed or open) in time */
    RC_GF_PEER_TIMEOUT,    /* the other ring's clamp state is not known (stale) */
    RC_GF_LEG_TRACKING,    /* the legs did not reach their setpoints in time */
    RC_GF_CENTRING,        /* no valid centring in time, or the fit failed */
    RC_GF_IK,              /* not even a 1 mm step passes the contour condition at phase start */
    RC_GF_PATH_FULL,       /* the path store is full */
    RC_GF_HOMING,          /* a homing sub-step failed the contour condition */
    RC_GF_POSE_UNKNOWN,    /* started with unequal legs (a restart mid-climb): pose not known */
} rc_gait_fault_t;

/* What the node observed this period. */
typedef struct {
    uint32_t now_ms;
    rc_clamp_t clamp[2];          /* per ring; UNKNOWN when not known from a fresh frame */
    bool legs_valid;
    int32_t leg_um[RC_LEGS];      /* measured leg lengths */
    bool centring_valid[2];       /* a centring result for the ring is held */
    uint32_t centring_seq[2];     /* increments with each new result */
    int centring_code[2];         /* RC_OK or the fit's error */
    int32_t centring_dx_um[2];
    int32_t centring_dy_um[2];
    rc_cmd_t command;             /* a new job this period (RC_CMD_NONE otherwise) */
    int32_t command_mm;
} rc_gait_in_t;

/* What the gait commands this period. */
typedef struct {
    bool legs_enable;
    int32_t leg_set_um[RC_LEGS];
    bool release[2];              /* per ring: true = clamp open */
    bool new_interval;            /* an interval was planned: telemetry below is fresh */
    rc_pose_t ik_pose;            /* the pose fed to IK (phase frame, see the header comment) */
    bool ik_frame_a_in_b;
    int32_t ik_step_um;
    int32_t ik_len_q8[RC_LEGS];
    int ik_verdict;
    int32_t used_dx_um;
    int32_t used_dy_um;
    rc_ring_t used_ring;
    bool fault_raised;            /* a fault began this period (code in gait->fault) */
} rc_gait_out_t;

typedef struct {
    rc_gait_state_t state;
    rc_state_t node_state;        /* the node state this maps to (heartbeats) */
    rc_gait_fault_t fault;
    rc_cmd_t job;                 /* CLIMB, DESCEND or HOME while running */
    int32_t target_um;
    rc_ring_t free;               /* the ring that moves in this phase */
    bool pose_lost;               /* an emergency stop interrupted a motion: pose unknown */
    bool recover_pending;         /* resume: finish the interrupted interval (see the .c) */
    bool pose_unknown;            /* started off the neutral pose: no motion, no resume */
    bool hold_closing;            /* stopping: the legs arrived, the free ring is closing */
    uint32_t phase_intervals;     /* intervals of the current phase */
    uint32_t idle_phases;         /* consecutive phases without a single interval */
    rc_pose_t pose_ba;            /* B in A, last valid */
    int32_t progress_um[2];       /* signed travel of each ring along the path */
    int32_t step_um;              /* the current interval step (adaptive) */
    int32_t fix_dx_um;            /* the fixed ring's centring, averaged over the phase */
    int32_t fix_dy_um;
    uint32_t fix_seq;             /* the last of its results taken in */
    uint32_t fix_n;               /* results averaged (capped: a running mean, then 1/8) */
    int32_t last_step_um;         /* the free ring's previous step in this phase */
    q30_t z_prev[3];              /* free ring's normal before the last interval (curvature) */
    int32_t kappa_urad_mm;        /* smoothed curvature: turn of the normal per mm of travel */
    bool have_z_prev;
    uint32_t t_state_ms;          /* when the current state began */
    uint32_t t_deadline_ms;
    uint32_t settle_seq;          /* centring results must be newer than this */
    uint32_t settle_until_ms;
    int32_t leg_target_um[RC_LEGS];
    int32_t leg_cmd_um[RC_LEGS];  /* the setpoint sent (interpolated toward the target) */
    bool legs_initialised;
    uint32_t intervals;
    uint32_t cycles;
    uint32_t outliers;            /* centring results not acted on (implausible offsets) */
    /* homing replay: each phase's moving ring and starting pose */
    uint8_t path_ring[RC_GAIT_PATH_MAX];
    rc_gait_pose_rec_t path_pose[RC_GAIT_PATH_MAX];
    uint32_t path_len;
    rc_pose_t home_goal;          /* homing: the pose this phase returns to */
    uint32_t home_substeps_left;
} rc_gait_t;

typedef struct {
    const rc_robot_t *robot;
    const rc_params_t *params;
} rc_gait_cfg_t;

void rc_gait_init(rc_gait_t *gait, const rc_pose_t *start_pose_ba);

/* Leave FAULT or STOPPED for IDLE (the `resume` command); after an emergency stop that froze
 * the legs mid-interval the gait then finishes that interval (release, move, clamp) first. */
void rc_gait_resume(rc_gait_t *gait);

void rc_gait_step(rc_gait_t *gait, const rc_gait_cfg_t *cfg, const rc_gait_in_t *in,
                  rc_gait_out_t *out);

/* The joint sets and pose of the phase in which `free` moves (see the header comment). */
void rc_gait_phase_robot(const rc_robot_t *robot, rc_ring_t free, rc_robot_t *out);
void rc_gait_phase_pose(const rc_pose_t *pose_ba, rc_ring_t free, rc_pose_t *out);
void rc_gait_pose_ba_from_phase(const rc_pose_t *phase_pose, rc_ring_t free, rc_pose_t *out);

const char *rc_gait_state_name(rc_gait_state_t state);
const char *rc_gait_fault_name(rc_gait_fault_t fault);

#endif
