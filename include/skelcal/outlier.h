/*
** skelcal/outlier.h: corrupted records caught where the model knows best, at
** the joints.
**
** A record corrupted on the line (a flipped bit no checksum catches, bytes of
** two records run together) can pass every per-sensor check (src/pose.c)
** while its sensor is centimetres from where the body put it. The joints see
** it: a rigid body's sensor moved by d is d off at every one of its joints at
** once, while its neighbours still sit on their other joints. So, once the
** joints are settled: a sample whose residual against the current fit is
** beyond SKC_OUTLIER_K_ALL times that joint's own rms (plus
** SKC_OUTLIER_FLOOR_M) on every settled joint of its sensor, and far in all
** (the root sum of squares over those joints of the residual less the
** floor, in rms, beyond SKC_OUTLIER_K: one joint beyond it, or two beyond
** K / sqrt 2 each), while at least one neighbour across
** those joints fits one of its own other settled joints, is a corrupted
** record. A slip is the same thing persisting: after SKC_OUTLIER_RUN such
** samples in a row the sensor's samples pass again (the slip detector's,
** src/slip.c) until one fits its joints again.
**
** A joint beyond SKC_OUTLIER_K_JOINT times its rms whose cause the joints
** cannot place on one body (its sensors' other joints fit, or are not in
** the frame) keeps both samples but is held out of that joint's sums for
** this frame (held_out; also at most SKC_OUTLIER_RUN frames in a row).
**
** Nothing is judged before a joint is settled (the caller says which are),
** but the first seconds are not left to the per-sensor checks alone: a frame
** accumulated while some of its sensors could not be judged is held
** (struct skc_outlier_held), its poses kept, and judged again once those
** sensors' joints have settled; a sample the settled joints then call a
** corrupted record is taken back out of the sums (the caller's: they are
** sums, so a sample's contribution subtracts). The store holds the
** SKC_OUTLIER_HOLD frames that look worst (skc_outlier_hold): by their
** residuals against the fit so far (the worst ratio to its joint's rms),
** before any fit by how far a sample leaves its own track's
** constant-velocity course (in that sensor's own rms of it). A held frame's
** joint far off (SKC_OUTLIER_K) that no refused sample explains comes out
** of that frame's sums too.
*/
#ifndef SKELCAL_OUTLIER_H
#define SKELCAL_OUTLIER_H

#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/joint.h"
#include "skelcal/pose.h"

/* A held pose, small: a unit quaternion and a position, in float (its
** contribution taken back from the sums is then the one added to within
** float rounding, ~1e-7 of one frame's). */
struct skc_outlier_pose {
    float q[4];
    float t[3];
};

/* A frame accumulated before all its sensors could be judged. */
struct skc_outlier_held {
    uint64_t frame;                     /* the caller's frame count when held */
    uint64_t ok;                        /* sensors accumulated in it */
    uint64_t judge;                     /* of them, those still to be judged */
    uint64_t held_out;                  /* joints held out of its sums */
    double score;                       /* how bad it looked (see above) */
    uint64_t scored_by;                 /* the fit's print score was last
                                           judged by (0: as held) */
    signed char parent[SKC_MAX_SENSORS];/* the tree when held (its held_out's) */
    struct skc_outlier_pose pose[SKC_MAX_SENSORS];
};

/* Held frame h's poses (of h->ok) as poses again. */
void skc_outlier_held_poses(const struct skc_outlier_held *h, int n, struct skc_pose *pose);

/* A sensor's departures from its own course (held frames' score without a
** fit): sums of their squares, in position (m^2) and rotation (rad^2). */
struct skc_outlier_course {
    double ss_t, ss_r;
    uint64_t n;
};

struct skc_outlier {
    unsigned run[SKC_MAX_SENSORS];   /* outlying samples in a row, per sensor */
    unsigned j_run[SKC_MAX_SENSORS]; /* frames in a row joint k was held out */
    uint64_t held_out;               /* joint k (bit k) held out of this frame */
    uint64_t joint_frames;           /* frames held out of a joint, in all */
    int n_held;                      /* held[0 .. n_held): frames to judge again */
    struct skc_outlier_held held[SKC_OUTLIER_HOLD];
    struct skc_outlier_course course[SKC_MAX_SENSORS];
    uint64_t held_frames;            /* frames ever held */
    uint64_t held_dropped;           /* of them, pushed out by worse ones unjudged */
    uint64_t late;                   /* samples of held frames refused later */
    uint64_t late_joints;            /* joints of held frames taken out later */
    /* the held frames judged in the caller's last frame that took anything
    ** out: each one's frame number, the sensors refused, the joints held out */
    int n_late;
    uint64_t late_frame[SKC_OUTLIER_HOLD];
    uint64_t late_sensors[SKC_OUTLIER_HOLD];
    uint64_t late_joint_mask[SKC_OUTLIER_HOLD];
};

void skc_outlier_init(struct skc_outlier *o);

/* One frame. n sensors; parent[i] the tree (-1: root); joint[i] the joint of
** i and parent[i]; settled bit i: joint[i] may judge (its fit has settled);
** ok: the sensors accepted so far in this frame, pose[] theirs. Returns the
** sensors of ok whose samples are corrupted records (to be refused). */
uint64_t skc_outlier_frame(struct skc_outlier *o, int n, const int *parent,
                           const struct skc_joint *joint, uint64_t settled, uint64_t ok,
                           const struct skc_pose *pose);

/* Which sensors of ok a frame judges with these settled joints: those with
** at least one joint in the frame (both sensors in ok), all of them settled. */
uint64_t skc_outlier_judged(int n, const int *parent, uint64_t settled, uint64_t ok);

/* Hold a frame whose sensors judge (ok, not all judged) could not be judged:
** frame its number, held_out and parent as it was accumulated with, pose[]
** its poses, before[] their tracks before it and time_s its time (NAN: none)
** for the score without a fit (joint NULL, or no joint of a sensor solved).
** Kept if the store has room or it scores worse than the best held frame,
** which it replaces. */
void skc_outlier_hold(struct skc_outlier *o, uint64_t frame, int n, const int *parent,
                      const struct skc_joint *joint, uint64_t ok, uint64_t judge,
                      uint64_t held_out, const struct skc_pose *pose,
                      const struct skc_pose_track *before, double time_s);

/* Judge held frame k again if every sensor it still has to judge can be
** judged now (skc_outlier_judged; a sensor with no joint in the frame never
** can and is let go): returns 1, *off the sensors whose samples are
** corrupted records and *joints the joints (bit k: k and parent[k]) far
** off that those do not explain, as skc_outlier_frame holds out (the caller
** takes them out of its sums, then calls skc_outlier_release), else 0. */
int skc_outlier_recheck(const struct skc_outlier *o, int k, int n, const int *parent,
                        const struct skc_joint *joint, uint64_t settled, uint64_t *off,
                        uint64_t *joints);

/* A print of what a held frame's score reads of the fit: the tree and each
** joint's type, rms and centres (not its sigma or frame count). Never 0; 1
** without a fit (joint NULL). */
uint64_t skc_outlier_fit_print(int n, const int *parent, const struct skc_joint *joint);

/* Forget held frame k. */
void skc_outlier_release(struct skc_outlier *o, int k);

/* Whether joint j's fit is good enough to judge by: a centre known to
** SKC_OUTLIER_ARM_SIGMA_M from SKC_OUTLIER_ARM_FRAMES frames. */
int skc_outlier_armed(const struct skc_joint *j);

/* Whether residual r (m) is beyond k times joint j's rms (plus
** SKC_OUTLIER_FLOOR_M). */
int skc_outlier_far(const struct skc_joint *j, double r, double k);

/* skc_outlier_far of r = sqrt(r2) (correctly rounded), the same answer
** from the square r2 (m^2) where it is clearly on one side of the bound:
** the sqrt only near it. */
int skc_outlier_far_sq(const struct skc_joint *j, double r2, double k);

/* The judging's cheap tier in single precision (the float of each
** residual, with its error bound, decides where the bound is clearly on
** one side; the double where not: the same decisions either way): where
** the FPU has no double (SKC_POSE_FLOAT) or the pair terms are summed in
** float blocks (SKC_PAIR_FLOAT_BLOCK, the chips' builds). */
#ifndef SKC_OUTLIER_FLOAT
#define SKC_OUTLIER_FLOAT (SKC_POSE_FLOAT || SKC_PAIR_FLOAT_BLOCK)
#endif

#endif
