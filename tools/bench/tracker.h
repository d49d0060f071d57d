/*
** tracker.h: a tracker emulated on a pty's master, as the benchmarks and the
** soak run one against skelcald: the driver's device side answers the host's
** commands, and what goes out waits in a queue until the pty takes it.
*/
#ifndef SKELCAL_TOOLS_BENCH_TRACKER_H
#define SKELCAL_TOOLS_BENCH_TRACKER_H

#include <stddef.h>
#include <stdint.h>

#include "skelcal/driver.h"

struct skc_bench_tracker {
    struct skc_device dev; /* skc_device_init'ed by the caller */
    int master;            /* the pty's master, non-blocking (skc_cli_pty_open) */
    uint8_t *q;            /* the queue, cap bytes, the caller's */
    size_t cap, off, len;  /* bytes q[off..len) wait to go out */
    int streaming;         /* the host has started the stream */
    uint64_t sent;         /* bytes into the pty since the stream started */
    /* A POINT before the stream (a host stopping any old stream) is answered
    ** with these n_point records, or not at all when point is NULL. */
    const struct skc_sample *point;
    int n_point;
    int io_fd;            /* the host's /proc/PID/io, or -1 */
    long long rchar_base; /* the host's rchar when the stream started (its
                          ** start-up's reads are all done then), or -1 */
};

/* Nothing queued, not streaming, nothing sent; dev, master, q, cap, point
** and io_fd are left as they are. */
void skc_bench_tracker_reset(struct skc_bench_tracker *t);

/* Queue n bytes: how many fit (the rest is not queued). */
size_t skc_bench_tracker_queue(struct skc_bench_tracker *t, const uint8_t *b, size_t n);

/* Bytes waiting to go out. */
size_t skc_bench_tracker_pending(const struct skc_bench_tracker *t);

/* Write what waits until the pty is full. */
void skc_bench_tracker_flush(struct skc_bench_tracker *t);

/* The host's bytes read and answered, then flushed. The replies before the
** stream are not stream bytes (sent counts from the stream's start). */
void skc_bench_tracker_serve(struct skc_bench_tracker *t);

#endif
