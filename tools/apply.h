/*
** apply.h: a take played through an earlier skeleton (a report JSON v1 read
** by skc_skeleton_parse) instead of fitted: the take's accumulators against
** the skeleton's centres, how well each joint still fits, and which sensors
** were moved on the body (re-taped) since, with their placement re-estimated
** from this take while the rest of the skeleton is kept.
*/
#ifndef SKELCAL_TOOLS_APPLY_H
#define SKELCAL_TOOLS_APPLY_H

#include "skelcal/calib.h"
#include "skelcal/capture.h"
#include "skelcal/driver.h"
#include "skelcal/report.h"
#include "replay.h"

struct skc_apply_joint {
    int child, parent;  /* -1 child: no joint (a root or undetermined) */
    uint64_t frames;    /* take frames with both sensors */
    double dc[3];       /* child's centre re-estimated (parent side held) minus the skeleton's, child frame, m */
    double dl[3];       /* parent's side likewise, parent frame, m */
    double tol_m;       /* what either may move and the joint still fits */
    int fits;
};

struct skc_apply_moved {
    int sensor;
    double shift[3];    /* mean of its sides' re-estimates minus the skeleton, sensor frame, m */
    double shift_m;
    int reestimated;    /* its joints' centres on it replaced from the take */
};

struct skc_apply {
    struct skc_calib take;                 /* the take, skeleton's tree given */
    struct skc_unused unused;              /* the take's input that reached no frame */
    struct skc_apply_joint j[SKC_MAX_SENSORS];
    int n_moved;
    struct skc_apply_moved moved[SKC_MAX_SENSORS];
};

/* A calibrator for a take through skel: skel's sensors in its order, its
** tree given, no slip watch (a moved sensor is found against the skeleton).
** names (n_names, may be 0): the take's sensor names, each must be skel's.
** 0; -1 runtime, -2 a name not in the skeleton (one line in err). */
int skc_apply_begin(struct skc_calib *take, const struct skc_calib *skel,
                    const char *const *names, int n_names, char *err, size_t errcap);

/* After the take reached a->take (skc_apply_begin, then its frames): its
** sensors are skel's, each seen, and it is solved (any pending pair terms
** folded). path names the take in err. 0; -1, -2 as skc_apply_begin. */
int skc_apply_end(struct skc_apply *a, const struct skc_calib *skel, const char *path,
                  char *err, size_t errcap);

/* Accumulate the take at path (as skc_replay takes it) on skel's sensors and
** tree. 0; -1 runtime (one line in err); -2 the take's sensors are not the
** skeleton's (one line in err: which sensor). */
int skc_apply_take(struct skc_apply *a, const struct skc_calib *skel, const char *path,
                   const struct skc_capture_meta *meta, const char *format,
                   const struct skc_driver_opts *opts, const char *const *names, int n_names,
                   double rate_hz, char *err, size_t errcap);

/* After skc_apply_take: each joint's fit and the moved sensors. With
** reestimate, the moved sensors' centres in skel are replaced by the take's
** (each with its neighbours' sides held). */
void skc_apply_check(struct skc_apply *a, struct skc_calib *skel, int reestimate);

/* skel's counts (frames, times, samples, rejected and corrected) set to the
** take's: a report or BVH of skel then describes the take through it. */
void skc_apply_counts(struct skc_calib *skel, const struct skc_calib *take);

/* The report's members of a take through a skeleton ("fit", "moved"): for
** skc_report_json_extra, ctx a struct skc_apply_fit. */
struct skc_apply_fit {
    const struct skc_apply *a;            /* after skc_apply_check */
    const struct skc_replay_out *stats;   /* the take's residuals against the skeleton */
    const struct skc_calib *skel;
};
void skc_apply_fit_json(FILE *f, const void *ctx);

/* Joint k's rms residual in stats (NaN without frames). */
double skc_apply_rms(const struct skc_replay_out *stats, int k);

#endif
