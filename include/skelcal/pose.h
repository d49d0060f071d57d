/*
** skelcal/pose.h: a validated rigid transform and the per-sensor checks every
** sample passes before it can reach an accumulator (rotations: skelcal/rot.h).
**
** A pose maps a sensor's frame into the world: x_world = R x_sensor + t.
** R is row-major, orthonormal to rounding after skc_pose_check; t in metres.
*/
#ifndef SKELCAL_POSE_H
#define SKELCAL_POSE_H

#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/error.h"
#include "skelcal/rot.h"
#include "skelcal/sample.h"

struct skc_pose {
    double R[9];
    double t[3];
};

/* ---- validation ---------------------------------------------------------- */

/* Why a sample was refused or repaired. The names (skc_pose_reason_str) are
** the report's "rejected" / "corrected" keys. */
enum skc_pose_reason {
    SKC_POSE_NONFINITE = 0, /* NaN or Inf anywhere */
    SKC_POSE_QUAT_NORM,     /* |q| off 1 by more than SKC_QUAT_NORM_TOL */
    SKC_POSE_NOT_ROTATION,  /* R not orthonormal within SKC_ORTHO_TOL, or det <= 0 */
    SKC_POSE_RANGE,         /* farther than SKC_MAX_RANGE_M, or saturated */
    SKC_POSE_JUMP,          /* moved farther than a body can (config.h) */
    SKC_POSE_TIME,          /* time went backwards, or is not finite */
    SKC_POSE_HEMISPHERE,    /* position mirrored through the transmitter */
    SKC_POSE_REACQUIRED,    /* jumps that agreed with each other: followed */
    SKC_POSE_SPIKE,         /* off the track's own smooth course for one sample */
    SKC_POSE_OUTLIER,       /* off every joint of its sensor (src/outlier.c) */
    SKC_POSE_REASONS
};
const char *skc_pose_reason_str(enum skc_pose_reason r);

/* What one sensor's track remembers between samples. */
struct skc_pose_track {
    int have;              /* an accepted sample exists */
    double last_t[3];      /* position of the last accepted sample (unflipped) */
    double last_time_s;
    int flipped;           /* the last accepted sample was a mirrored one */
    unsigned pending;      /* consecutive rejected jumps that agree */
    double pending_t[3];   /* where the latest of them was */
    double pending_time_s; /* and when */
    double pending_since_s;/* when the first of them was */
    int have2;             /* a second accepted sample exists (prev_*) */
    double prev_t[3];      /* the accepted sample before last_t */
    double prev_time_s;
    double last_R[9], prev_R[9];
    unsigned spikes;       /* consecutive spikes refused */
    int have_speed;        /* speed_m_s is measured */
    double speed_m_s;      /* between the last two accepted samples (NaN: over
                           ** prev_t -> last_t, not worked out yet:
                           ** skc_pose_speed) */
};

/* Outcome of skc_pose_check. */
enum skc_pose_verdict {
    SKC_POSE_ACCEPT = 0,   /* *out is the sample as measured */
    SKC_POSE_CORRECT,      /* *out is the sample repaired; *reason says how */
    SKC_POSE_REJECT        /* nothing usable; *reason says why */
};

void skc_pose_track_init(struct skc_pose_track *tr);

/* How skc_pose_check decides cheaply where its thresholds are clear (from
** squares and bounds, the sqrt / acos test only near them; the decisions
** are the exact test's, either way): 1 in single precision, for an FPU
** without double (the Cortex-M4F's FPv4-SP, where a double operation is a
** library call), 0 in double. */
#ifndef SKC_POSE_FLOAT
#if defined(__ARM_FP) && !(__ARM_FP & 8)
#define SKC_POSE_FLOAT 1
#else
#define SKC_POSE_FLOAT 0
#endif
#endif

/* Validate one sample of the sensor tracked by tr (tr is updated). Checks in
** order: finite, rotation (quaternion norm or orthonormality; then
** normalised), range, time order, continuity (jump / hemisphere flip:
** a position whose mirror -t continues the track is unflipped), smoothness
** (a spike: a sample off the constant-velocity prediction from the two before
** it, in position or rotation). A sample with NaN time skips the time checks
** and the spike test, and the speed bound uses only the slack. */
enum skc_pose_verdict skc_pose_check(struct skc_pose_track *tr, const struct skc_sample *s,
                                     struct skc_pose *out, enum skc_pose_reason *reason);

/* skc_pose_check in two halves, for a caller that may still refuse an
** accepted sample (the joints: src/calib.c) without saving the track to
** put it back. skc_pose_judge decides; a refusal changes tr at once (the
** runs of jumps and spikes it counts), an acceptance leaves tr as it was
** and fills *acc; skc_pose_commit(tr, acc, out) then takes the accepted
** sample into the track, as skc_pose_check does. A caller may make an
** accepted sample CORRECT / SKC_POSE_HEMISPHERE before committing it (a
** first sample it unflipped itself). */
struct skc_pose_accept {
    double time_s;
    double pending_since_s;        /* SKC_POSE_REACQUIRED: the jumps' start */
    enum skc_pose_verdict verdict; /* ACCEPT or CORRECT */
    enum skc_pose_reason reason;   /* CORRECT: why */
    int spike_tested;              /* the spike test ran (and its run ends) */
};
enum skc_pose_verdict skc_pose_judge(struct skc_pose_track *tr, const struct skc_sample *s,
                                     struct skc_pose *out, enum skc_pose_reason *reason,
                                     struct skc_pose_accept *acc);
void skc_pose_commit(struct skc_pose_track *restrict tr, const struct skc_pose_accept *acc,
                     const struct skc_pose *restrict out);

/* The check's exact parts, which its reference (tools/bench/pose_ref.h)
** shares. skc_pose_matrix_rotation: 1 when M is orthonormal within
** SKC_ORTHO_TOL with a positive determinant, R then the rotation it is
** re-orthonormalised to; 0 when it is not a rotation. skc_pose_reach: how far
** a sensor can get in dt s (config.h) from tr's speed (tr NULL: none).
** skc_pose_predict_rotation: the last step of tr (prev_R -> last_R) again,
** scaled to r = dt / dt0, applied to last_R. skc_pose_angle: the rotation
** angle (rad) of R, by the acos of its trace. */
int skc_pose_matrix_rotation(const double M[9], double R[9]);
/* The track's speed (m/s) as the reach uses it; NaN when it has none. */
double skc_pose_speed(const struct skc_pose_track *tr);
double skc_pose_reach(const struct skc_pose_track *tr, double dt);
void skc_pose_predict_rotation(const struct skc_pose_track *tr, double r, double Rpred[9]);
double skc_pose_angle(const double R[9]);

/* sqrt(x) against b, from the square where it is clearly on one side (a
** relative 1e-12; b in (1e-100, 1e100)): 1 clearly under (sqrt(x) < b), 0
** clearly over (sqrt(x) > b), -1 too near to tell (or x NaN): then the
** correctly rounded sqrt decides, as it would have alone. */
int skc_pose_sqrt_side(double x, double b);

#endif
