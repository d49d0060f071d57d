/*
** skelcal/stream.h: one take's input path, bytes to calibrator:
**
**     bytes -> parser (a row of the driver table: a tracker or the pose CSV)
**           -> samples -> framer
**           -> time stamp -> skc_calib_add_frame -> on_frame hook
**
** Used alike by the daemon (bytes from the port) and the offline tool (bytes
** from a file or a raw capture), so both compute the same thing.
*/
#ifndef SKELCAL_STREAM_H
#define SKELCAL_STREAM_H

#include <stddef.h>
#include <stdint.h>

#include "skelcal/calib.h"
#include "skelcal/driver.h"
#include "skelcal/frame.h"

/* Called after each frame reached the calibrator (poses in cal->last). */
typedef void (*skc_stream_frame_fn)(void *ctx, const struct skc_frame *f);
/* Called after each solve the stream ran (st: skc_calib_solve's status). */
typedef void (*skc_stream_solve_fn)(void *ctx, skc_status st);

struct skc_stream {
    struct skc_calib *cal;
    struct skc_parser parser;          /* the source's driver */
    struct skc_framer framer;
    int map[SKC_MAX_SENSORS];          /* source sensor -> calibrator index, -1 = none yet */
    double rate_hz;                    /* trackers: nominal frames per second */
    struct skc_driver_opts opts;       /* trackers: as given to the driver */
    struct skc_driver_stats base;      /* counters of parsers before a restart */
    uint64_t ticks;                    /* trackers: frames framed so far, the
                                       ** take's clock: frame k is at k / rate_hz */
    double solve_interval_s;           /* solve every this much take time; 0 = never */
    uint64_t solve_k;                  /* solves run: the last at first_time_s +
                                       ** solve_k * solve_interval_s */
    uint64_t solves;                   /* skc_calib_solve calls the stream made */
    uint64_t gaps;                     /* restarts (hang-ups) the clock ran across */
    int skip;                          /* 1: frames at or before skip_until_s are
                                       ** clocked but not given to the calibrator
                                       ** (a resumed take re-reading its capture:
                                       ** the checkpoint holds them already) */
    double skip_until_s;
    double gap_take_s;                 /* take time of the last one */
    uint64_t gap_frames;               /* frames skc_stream_gap counted into the
                                       ** clock across the last gap */
    double last_t;                     /* take time of the last frame clocked */
    double time_offset_s;              /* added to a source's own timestamps: 0
                                       ** unless they began again after a gap
                                       ** (the tracker was switched off) */
    int rebase;                        /* 1: since a restart, no timestamped frame */
    int broken;                        /* 1: since a restart, no frame reached the
                                       ** calibrator (its tracks break at the next,
                                       ** skc_calib_track_break) */
    int stamped;                       /* 1: the last frame had its source's time */
    uint64_t frames;                   /* frames passed to the calibrator */
    uint64_t unknown_sensors;          /* samples whose sensor could not be named */
    skc_status last_error;             /* first calibrator error, SKC_OK if none */
    skc_stream_frame_fn on_frame;
    skc_stream_solve_fn on_solve;
    void *ctx;
    struct skc_frame framed;           /* a frame as the source numbers sensors */
    struct skc_frame done;             /* the same renumbered for the calibrator */
};

/* format: "csv" or a tracker's driver name. names (may be NULL): sensor names
** in address order for a tracker (bird / station 1 first); a tracker sensor
** beyond them is called s<address>. rate_hz: the trackers' frame rate for
** stamping frames when the caller has no clock (offline); 0 = the driver's
** nominal rate. SKC_ERR_ARG for an unknown format or a bad name. */
skc_status skc_stream_init(struct skc_stream *s, struct skc_calib *cal, const char *format,
                           const struct skc_driver_opts *opts, const char *const *names,
                           int n_names, double rate_hz) SKC_CHECK;

/* Feed bytes. now_s: the time they arrived (daemon), or NaN (offline); it
** never enters the take: every route computes the same numbers from the
** same bytes.
**
** The take's clock: frames without a time of their own (FOB, Fastrak) are
** stamped from the tracker's rate and the frames framed so far (with those
** counted across gaps, skc_stream_gap), t = k / rate_hz; timestamps a
** source carries (CSV, Liberty's counter) win.
** The cadence: with solve_interval_s > 0 the stream solves (skc_calib_solve,
** then on_solve) at the first frame at or past first_time_s + k *
** solve_interval_s for k = 1, 2, ...: the slip watch, restarts and guidance
** see the same solves in the daemon, in a replay at any speed, offline. */
void skc_stream_feed(struct skc_stream *s, const uint8_t *buf, size_t len, double now_s);

/* The tracker reconnected: the frame in progress is delivered, the parser
** starts afresh (its counters carried over), the take's clock continues
** from the last frame (the gap is counted in gaps, at gap_take_s), and the
** sensors' tracks start afresh at the next frame the calibrator gets
** (skc_calib_track_break: their hemispheres judged again). A tracker
** with a timestamp of its own is started without zeroing it (keep_clock),
** so the frames sampled while nobody read stay on the clock; should its
** timestamps begin again below the last frame's (it was switched off), they
** are moved on to continue one frame after it. */
skc_status skc_stream_restart(struct skc_stream *s, double now_s) SKC_CHECK;

/* The frames a tracker without a counter of its own (FOB, Fastrak) sent
** across the gap since the last restart, while nobody read: counted into the
** clock, so the first frame after the gap is at (k + frames + 1) / rate_hz
** for the last frame k before it. The daemon measures them once, at the
** reconnect; the capture's .meta keeps them (gap_frames) for every replay.
** Ignored (gap_frames 0) when the last frame carried its source's time. */
void skc_stream_gap(struct skc_stream *s, uint64_t frames);

/* The solve grid: how many whole intervals of take time t is past the
** take's first frame at first_s (a small tolerance: k / rate lands on the
** grid). The stream solves when this passes the last it solved at. */
double skc_stream_grid(double t, double first_s, double interval_s);

/* The calibrator was loaded from a checkpoint: the solve cadence, and the
** clock, continue after its last frame (a caller that re-reads the take's
** capture with skip set recounts the clock from 0 instead). */
void skc_stream_resume(struct skc_stream *s);

/* End of input: the last line / frame. */
void skc_stream_finish(struct skc_stream *s, double now_s);

/* Parser counters: bytes, good and bad records (with those the framer
** dropped as out of their frame's address sequence), skipped bytes. */
void skc_stream_stats(const struct skc_stream *s, struct skc_driver_stats *out);

/* The parser's first error message, or NULL. */
const char *skc_stream_error(const struct skc_stream *s);

#endif
