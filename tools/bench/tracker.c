/* tracker.c: a tracker emulated on a pty's master (tools/bench/tracker.h). */
#include "tracker.h"

#include <string.h>
#include <unistd.h>

#include "measure.h"

void skc_bench_tracker_reset(struct skc_bench_tracker *t)
{
    t->off = t->len = 0;
    t->streaming = 0;
    t->sent = 0;
    t->rchar_base = -1;
}

size_t skc_bench_tracker_queue(struct skc_bench_tracker *t, const uint8_t *b, size_t n)
{
    if (t->off && t->off == t->len)
        t->off = t->len = 0;
    if (t->len + n > t->cap && t->off) { /* make room: what has gone out */
        memmove(t->q, t->q + t->off, t->len - t->off);
        t->len -= t->off;
        t->off = 0;
    }
    if (n > t->cap - t->len)
        n = t->cap - t->len;
    memcpy(t->q + t->len, b, n);
    t->len += n;
    return n;
}

size_t skc_bench_tracker_pending(const struct skc_bench_tracker *t)
{
    return t->len - t->off;
}

void skc_bench_tracker_flush(struct skc_bench_tracker *t)
{
    while (t->off < t->len) {
        ssize_t w = write(t->master, t->q + t->off, t->len - t->off);
        if (w <= 0)
            return;
        t->off += (size_t)w;
        if (t->streaming)
            t->sent += (uint64_t)w;
    }
}

void skc_bench_tracker_serve(struct skc_bench_tracker *t)
{
    uint8_t in[512], reply[1024];
    ssize_t n = read(t->master, in, sizeof in);
    for (ssize_t i = 0; i < n; i++) {
        size_t rl = 0;
        enum skc_dev_event ev = skc_device_host_byte(&t->dev, in[i], reply, sizeof reply, &rl);
        if (rl)
            skc_bench_tracker_queue(t, reply, rl);
        if (ev == SKC_DEV_STREAM_ON && !t->streaming) {
            skc_bench_tracker_flush(t);
            t->streaming = 1;
            if (t->io_fd >= 0)
                t->rchar_base = skc_measure_rchar(t->io_fd);
        } else if (ev == SKC_DEV_POINT && !t->streaming && t->point) {
            uint8_t rec[256];
            for (int s = 0; s < t->n_point; s++)
                skc_bench_tracker_queue(
                    t, rec, skc_device_encode(&t->dev, &t->point[s], rec, sizeof rec));
        }
    }
    skc_bench_tracker_flush(t);
}
