/*
** skelcal/calib.h: the streaming calibrator. It owns the sensors, validates
** their samples, accumulates the normal equations of every pair it needs and,
** on demand, solves them into joints, a hierarchy, limb lengths and sensor
** placements.
**
** Memory: the whole calibrator is this struct, sized at compile time by
** include/skelcal/config.h; the caller owns it (static or automatic storage;
** sizeof is 246 KiB for 32 sensors, 102 KiB for 16 at the defaults, so prefer
** static). Nothing allocates.
**
**   static struct skc_calib cal;
**   skc_calib_init(&cal, SKC_HIER_INFER);
**   skc_calib_sensor(&cal, "pelvis", &i) ...         names, in any order
**   skc_calib_add_frame(&cal, &frame) ...            as frames arrive
**   skc_calib_solve(&cal) ...                        whenever results are wanted
**   cal.tree, cal.joint[child], skc_calib_limb_length(), skc_calib_placement()
*/
#ifndef SKELCAL_CALIB_H
#define SKELCAL_CALIB_H

#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/error.h"
#include "skelcal/frame.h"
#include "skelcal/joint.h"
#include "skelcal/outlier.h"
#include "skelcal/pair.h"
#include "skelcal/pair_block.h"
#include "skelcal/pose.h"
#include "skelcal/slip.h"
#include "skelcal/tree.h"

enum skc_hier_mode {
    SKC_HIER_INFER = 0, /* unknown: accumulate all m(m-1)/2 pairs, MST on solve */
    SKC_HIER_GIVEN      /* given: accumulate only the tree's edges */
};

struct skc_sensor {
    char name[SKC_NAME_MAX];
    int given_parent;             /* SKC_HIER_GIVEN: parent index, -1 = root */
    struct skc_pose_track track;  /* validation state */
    uint64_t samples;             /* samples seen */
    uint64_t rejected;            /* of which refused */
    uint64_t corrected;           /* of which repaired (e.g. unflipped) */
};

struct skc_calib {
    enum skc_hier_mode mode;
    int n;                              /* sensors named so far */
    int root_wanted;                    /* -1: the tree's centre */
    struct skc_sensor sensor[SKC_MAX_SENSORS];
    struct skc_pair pair[SKC_MAX_PAIRS]; /* pair (i < j) at skc_calib_pair_index */
    uint64_t frames;                    /* frames with at least one sample accepted */
    uint64_t rejected[SKC_POSE_REASONS];
    uint64_t corrected[SKC_POSE_REASONS];
    double first_time_s;                /* time of the first frame accumulated */
    double last_time_s;                 /* time of the last frame added */

    /* 1: the input broke off (skc_calib_track_break) and no frame came since */
    int broken;
    /* whose fitted joints judge the hemispheres after a break: NULL = this
    ** calibrator's own, once solved; a second pass over a take sets the
    ** first pass's fit (the same sensors in the same order) */
    const struct skc_calib *joints_from;

    /* the last frame's accepted poses (per-frame residuals, slip tests) */
    uint64_t last_present;
    struct skc_pose last[SKC_MAX_SENSORS];

    /* corrupted records refused at the settled joints (src/outlier.c) */
    struct skc_outlier outlier;

    /* slip detection (src/slip.c): watches the tree's joints frame by frame */
    struct skc_slip slip;

    /* results of the last skc_calib_solve */
    int solved;
    struct skc_tree tree;
    struct skc_joint joint[SKC_MAX_SENSORS]; /* joint[i]: i and tree.parent[i] */
    double weight[SKC_MAX_PAIRS];            /* INFER: edge weight (m) or INFINITY:
                                             ** motion-weighted rms (tree.h) */
    int stable[SKC_MAX_SENSORS];             /* solves in a row joint[i] kept its
                                             ** parent with a good fit (slip watch) */
    uint64_t steady;                         /* bit i: the last solve put joint[i]'s
                                             ** centre within SKC_OUTLIER_ARM_SIGMA_M
                                             ** of the one before, in both frames
                                             ** (src/outlier.c judges only then) */
    int complete;                            /* every joint of the tree known to
                                             ** SKC_DONE_SIGMA_M (slip watch, INFER) */
    int weigh_next;                          /* INFER: the pair skc_calib_weigh weighs next */
    int weighed;                             /* pairs it weighed since the last solve */
    int settled;                             /* INFER: every pair of sensors has
                                             ** turned against each other, so no
                                             ** two bodies can still be one; until
                                             ** then the tree is provisional (a
                                             ** head rolled alone links every body
                                             ** to the head) */
#if SKC_TREE_EVIDENCE
    /* INFER: each pair's hierarchy evidence (tree.h) in blocks of
    ** SKC_TREE_BLOCK_S of take. Whoever replaces or resets pair[k] resets
    ** evidence[k] too. */
    struct skc_tree_evidence evidence[SKC_MAX_PAIRS];
    double block_t0;                         /* time of the open block's first frame */
    uint64_t block_frames;                   /* frames in the open block */
#endif
#if SKC_PAIR_FLOAT_BLOCK
    /* pair terms not yet folded into pair[] (src/calib.c, pair_block.h) */
    struct skc_pair_blocks blocks;
#endif
};

void skc_calib_init(struct skc_calib *c, enum skc_hier_mode mode);

/* Index of the sensor called name, adding it if new. SKC_ERR_ARG for an empty
** or too long name (>= SKC_NAME_MAX) or one with spaces or commas;
** SKC_ERR_FULL past SKC_MAX_SENSORS. */
skc_status skc_calib_sensor(struct skc_calib *c, const char *name, int *index) SKC_CHECK;

/* Index of name, or -1. */
int skc_calib_find(const struct skc_calib *c, const char *name);

/* SKC_HIER_GIVEN: parent of child (-1 for the root). Only before the first
** frame (SKC_ERR_ARG after), since only tree edges are accumulated. */
skc_status skc_calib_set_parent(struct skc_calib *c, int child, int parent) SKC_CHECK;

/* SKC_HIER_INFER: orient the inferred tree from this sensor (-1: centre). */
skc_status skc_calib_set_root(struct skc_calib *c, int root) SKC_CHECK;

/* Validate each sample of f (src/pose.c; refusals and repairs counted in
** rejected[] / corrected[] and per sensor) and accumulate every pair whose
** two sensors were both accepted. A sample of a sensor index >= n is
** refused with SKC_ERR_ARG, nothing accumulated. */
skc_status skc_calib_add_frame(struct skc_calib *c, const struct skc_frame *f) SKC_CHECK;

/* A slip was decided (skc_slip_attribute): keep what the affected joints had
** fitted in ev->before, restart them from the frames since the onset, and
** record the event (c->slip.ev). Called by skc_calib_add_frame itself; public
** for tests and for an operator's "sensor re-taped" button. */
void skc_calib_restart(struct skc_calib *c, struct skc_slip_event *ev);

/* Several takes of the same sensors as one: src's accumulators (pair sums,
** hierarchy evidence, frame and sample counts) added into dst's, sensors
** matched by name, so that dst then solves to the fit of all their frames.
** Slip events are not carried over (each take keeps its own). SKC_ERR_ARG
** when the two differ in mode, in their sensors' names, or (GIVEN) in a
** parent; *bad is then the first differing sensor of src (or of dst when src
** lacks it, as -1 - index). */
skc_status skc_calib_merge(struct skc_calib *dst, struct skc_calib *src, int *bad) SKC_CHECK;

/* Whether the live slip watch judges the joint of child (its fit good for
** SKC_SLIP_STABLE_SOLVES solves; with the hierarchy inferred, only once the
** calibration is complete). A slip before is found only at the end of the
** take, looking back over it (tools/replay.h). */
int skc_calib_watched(const struct skc_calib *c, int child);

/* The input broke off and resumed (a tracker reconnected): what each sensor
** did meanwhile is unknown, so its next sample starts its track afresh, not
** from a course the gap has cut. Its hemisphere, t or -t, in the first frame
** after: once there is a fit (joints_from), the side that holds the fitted
** joints together, from each root of the tree down (the root's side the one
** its tree fits better); a sensor the joints cannot tell (no determined
** joint to a sensor in the frame, both sides within SKC_HEMI_MIN_SEP_M of
** fitting) is judged against the rest of the suit as a first sample is. */
void skc_calib_track_break(struct skc_calib *c);

/* Solve: every accumulated pair (INFER: weights, MST, orientation), then each
** tree joint, then each hinge's centre placed on its axis (skelcal/hinge.h).
** SKC_ERR_ARG when the given hierarchy has a cycle or no root. */
skc_status skc_calib_solve(struct skc_calib *c) SKC_CHECK;

/* The inferred solve spread over frames, for a CPU that cannot weigh every
** pair at once (tools/mcu/README.md, "Budget"): skc_calib_solve is
** skc_calib_weigh of every pair, then skc_calib_solve_weighed.
**
** skc_calib_weigh (INFER): weighs the next `pairs` pairs (round robin, each
** from its sums as they are then: one joint fit each, ~0.5 M cycles on a
** Cortex-M4F), storing weight[]; *swept = 1 once every pair has been
** weighed since the last solve. SKC_ERR_ARG in the GIVEN mode.
** skc_calib_solve_weighed: skc_calib_solve with the hierarchy from weight[]
** as it stands (INFER; a pair never weighed is no edge), or from the given
** parents; then the tree's joints and hinges. Call it when swept: the tree
** is then that of sums at most one sweep old, the joints those of now. */
skc_status skc_calib_weigh(struct skc_calib *c, int pairs, int *swept) SKC_CHECK;
skc_status skc_calib_solve_weighed(struct skc_calib *c) SKC_CHECK;

/* Pair slot of sensors i != j (unordered). Inline, with the accessor below,
** so that the modules the calibrator calls (src/hinge.c) can read its pairs
** without calling back into calib.c. */
static inline int skc_calib_pair_index(int i, int j)
{
    return i < j ? j * (j - 1) / 2 + i : i * (i - 1) / 2 + j;
}

/* The accumulators of the joint child-parent, oriented with child first. */
static inline void skc_calib_joint_pair(const struct skc_calib *c, int child, int parent,
                                        struct skc_pair *out)
{
    const struct skc_pair *p = &c->pair[skc_calib_pair_index(child, parent)];
    if (child < parent)
        *out = *p;
    else
        skc_pair_swap(p, out);
}

/* A joint is named by its child body: joint k joins k and tree.parent[k].
** The point of joint k in body's frame is joint[k].c when k == body, and
** joint[k].l when body is k's parent. After solve: the distance (m) between
** joints ja and jb, both on body (a limb length: ja = body, jb = a child);
** NAN when either is not on body or has no centre. */
double skc_calib_joint_distance(const struct skc_calib *c, int body, int ja, int jb);

/* The point of joint k in body's frame (see above). SKC_ERR_ARG if k is not a
** joint of body or has no centre. */
skc_status skc_calib_joint_point(const struct skc_calib *c, int body, int k,
                                 double out[3]) SKC_CHECK;

/* After solve: sensor origin relative to its inboard joint, in the sensor's
** frame (m): -c. SKC_ERR_ARG for a root or an undetermined joint. */
skc_status skc_calib_placement(const struct skc_calib *c, int body, double out[3]) SKC_CHECK;

/* Residual (m) of the joint child-parent in the last frame added; NAN when
** not both sensors were accepted in it or the joint has no centre. */
double skc_calib_last_residual(const struct skc_calib *c, int child, double e[3]);

#endif
