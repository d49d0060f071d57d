/*
** replay.h: the second pass over a take. The calibrator never stores frames,
** so what needs the final fit frame by frame (the BVH with the residual
** removed, the residual log) reads the take again: the same file, or the
** daemon's capture, through the same input path and the same validation.
*/
#ifndef SKELCAL_TOOLS_REPLAY_H
#define SKELCAL_TOOLS_REPLAY_H

#include <stdio.h>

#include "skelcal/calib.h"
#include "skelcal/capture.h"
#include "skelcal/driver.h"
#include "skelcal/stream.h"

struct skc_replay_out {
    FILE *bvh;           /* NULL: no BVH */
    double bvh_scale;    /* BVH units per metre (100: cm) */
    FILE *residuals;     /* NULL: no residual log */
    uint64_t bvh_frames, bvh_held, residual_lines;
    /* with stats = 1, each joint's residual over the replay (indexed by the
    ** child; joints with a centre whose two sensors are in the frame) */
    int stats;
    uint64_t j_frames[SKC_MAX_SENSORS];
    double j_sum2[SKC_MAX_SENSORS];   /* sum of |e|^2, m^2 */
    double j_max_m[SKC_MAX_SENSORS];  /* worst |e| */
    double j_worst_s[SKC_MAX_SENSORS]; /* time of that frame */
};

/* One frame into out's per-joint statistics: pass's poses (cal->last, the
** frame just added) against fit's joints, at take time time_s. What
** skc_replay does per frame with stats = 1; a live take does it as frames
** arrive. */
void skc_replay_stats_frame(struct skc_replay_out *o, const struct skc_calib *fit,
                            const struct skc_calib *pass, double time_s);

/* A raw capture's description, path.meta: read into *m, none there (*m
** zeroed), or unreadable or malformed (*m zeroed, one line in err). */
enum skc_replay_meta_status { SKC_META_NONE, SKC_META_READ, SKC_META_BAD };
enum skc_replay_meta_status skc_replay_meta(const char *path, struct skc_capture_meta *m,
                                            char *err, size_t errcap);

/* The parser options of a capture: what its live pass learned at start-up
** (scale, FOB addresses, sensor count), never guessed again. */
void skc_replay_opts(const struct skc_capture_meta *m, struct skc_driver_opts *o);

/* Feed the file at path into s to its end (skc_stream_finish included),
** restarting the stream at the restart offsets of meta (NULL: none), as the
** live pass did. SKC_OK, or SKC_ERR_IO (the file) / SKC_ERR_PROTO (a restart
** mark in a source that cannot restart) with one line in err. */
skc_status skc_replay_feed(struct skc_stream *s, const char *path,
                           const struct skc_capture_meta *meta, char *err, size_t errcap);

/* Replay path (format, opts, names, rate as for skc_stream_init; meta its
** capture's description or NULL) against the solved fit. SKC_OK; else
** SKC_ERR_ARG (the take does not fit the fit's sensors, tree or format) or
** SKC_ERR_IO (reading, writing), with a message in err. */
skc_status skc_replay(const char *path, const struct skc_capture_meta *meta, const char *format,
               const struct skc_driver_opts *opts, const char *const *names, int n_names,
               double rate_hz,
               const struct skc_calib *fit, struct skc_replay_out *out, char *err, size_t errcap);

/* The end of a take looks back over all of it with the final fit (fit,
** solved): a persistent step in the residuals of every joint of one sensor,
** the same in that sensor's frame, is a slip, wherever it happened, before the
** live watch armed too. Each is located (binary segmentation: the split that
** best reduces the residual sum of squares of the sensor's joints, then each
** side again), its joints refitted segment by segment from the capture (a
** further pass), and recorded in fit->slip like a live slip, found_at_end set;
** the joints keep the fit of their last segment. A step that came back is a
** transient (transient, end_s), fitted as one segment without its frames. A
** live slip's onset is located again (the watch may have seen it long after)
** and its joints refitted from there. The number of steps found plus live
** slips moved (0: the fit unchanged), or -1 with one line in err. */
int skc_replay_lookback(const char *path, const struct skc_capture_meta *meta,
                        const char *format, const struct skc_driver_opts *opts,
                        const char *const *names, int n_names, double rate_hz,
                        struct skc_calib *fit, char *err, size_t errcap);

#endif
