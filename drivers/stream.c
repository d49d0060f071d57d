/* stream.c: one take's input path (include/skelcal/stream.h). */
#include "skelcal/stream.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

skc_status skc_stream_init(struct skc_stream *s, struct skc_calib *cal, const char *format,
                           const struct skc_driver_opts *opts, const char *const *names,
                           int n_names, double rate_hz)
{
    memset(s, 0, sizeof *s);
    s->cal = cal;
    for (int i = 0; i < SKC_MAX_SENSORS; i++)
        s->map[i] = -1;
    struct skc_driver_opts o = opts ? *opts : (struct skc_driver_opts){0};
    if (o.n_sensors == 0 && n_names > 0)
        o.n_sensors = (unsigned)n_names;
    s->opts = o;
    skc_status st = skc_parser_init(&s->parser, format ? format : "csv", &o);
    if (st != SKC_OK)
        return st;
    s->rate_hz = rate_hz > 0.0 ? rate_hz : s->parser.drv->default_rate_hz;
    if (s->parser.drv->timed) { /* the rows' times make the frames, names come with them */
        skc_framer_init(&s->framer, 1, 0);
        return SKC_OK;
    }
    uint64_t expected = 0;
    for (unsigned i = 0; i < o.n_sensors && i < SKC_MAX_SENSORS; i++)
        expected |= (uint64_t)1 << i;
    skc_framer_init(&s->framer, 0, expected);
    for (int i = 0; i < n_names && i < SKC_MAX_SENSORS; i++) {
        st = skc_calib_sensor(cal, names[i], &s->map[i]);
        if (st != SKC_OK)
            return st;
    }
    return SKC_OK;
}

/* Calibrator index of source sensor k, naming it on first sight. */
static int sensor_of(struct skc_stream *s, unsigned k)
{
    if (k >= SKC_MAX_SENSORS)
        return -1;
    if (s->map[k] >= 0)
        return s->map[k];
    char fallback[16];
    const char *name = skc_parser_sensor_name(&s->parser, k);
    if (!name) {
        snprintf(fallback, sizeof fallback, "s%u", k + 1);
        name = fallback;
    }
    int idx;
    if (skc_calib_sensor(s->cal, name, &idx) != SKC_OK)
        return -1;
    s->map[k] = idx;
    return idx;
}

double skc_stream_grid(double t, double first_s, double interval_s)
{
    return floor((t - first_s) / interval_s + 1e-9);
}

/* Solve when take time t has crossed the next multiple of the interval
** after the first frame. */
static void cadence(struct skc_stream *s, double t)
{
    if (!(s->solve_interval_s > 0.0))
        return;
    double k = skc_stream_grid(t, s->cal->first_time_s, s->solve_interval_s);
    if (!(k > (double)s->solve_k))
        return;
    s->solve_k = (uint64_t)k;
    s->solves++;
    skc_status st = skc_calib_solve(s->cal);
    if (s->on_solve)
        s->on_solve(s->ctx, st);
}

/* A frame in source numbering: renumber, stamp, hand to the calibrator. */
static void deliver(struct skc_stream *s, const struct skc_frame *src, double now_s)
{
    struct skc_frame *f = &s->done;
    (void)now_s; /* arrival paces nothing in the take */
    double t = src->time_s;
    double off = 0.0;
    if (isnan(t)) {
        t = s->rate_hz > 0.0 ? (double)s->ticks / s->rate_hz : 0.0;
    } else {
        if (s->rebase && s->ticks > 0 && t + s->time_offset_s <= s->last_t)
            s->time_offset_s = s->last_t + (s->rate_hz > 0.0 ? 1.0 / s->rate_hz : 0.0) - t;
        off = s->time_offset_s;
        t += off;
        s->rebase = 0;
    }
    s->ticks++;
    s->last_t = t;
    s->stamped = !isnan(src->time_s);
    if (s->skip && t <= s->skip_until_s) {
        s->broken = 0; /* the checkpoint's tracks are from after any break */
        return;
    }
    if (s->broken) {
        skc_calib_track_break(s->cal); /* the sensors moved on unseen */
        s->broken = 0;
    }
    f->time_s = t;
    f->present = 0;
    for (unsigned k = 0; k < SKC_MAX_SENSORS; k++) {
        if (!(src->present >> k & 1u))
            continue;
        int i = sensor_of(s, k);
        if (i < 0) {
            s->unknown_sensors++;
            continue;
        }
        f->sample[i] = src->sample[k];
        f->sample[i].sensor = (unsigned)i;
        if (isnan(f->sample[i].time_s))
            f->sample[i].time_s = t;
        else
            f->sample[i].time_s += off;
        f->present |= (uint64_t)1 << i;
    }
    if (!f->present)
        return;
    skc_status st = skc_calib_add_frame(s->cal, f);
    if (st != SKC_OK) {
        if (s->last_error == SKC_OK)
            s->last_error = st;
        return;
    }
    s->frames++;
    if (s->on_frame)
        s->on_frame(s->ctx, f);
    cadence(s, t);
}

static void sample(struct skc_stream *s, const struct skc_sample *smp, double now_s)
{
    if (skc_framer_add(&s->framer, smp, &s->framed))
        deliver(s, &s->framed, now_s);
}

void skc_stream_feed(struct skc_stream *s, const uint8_t *buf, size_t len, double now_s)
{
    struct skc_sample smp;
    while (len > 0) {
        enum skc_feed got;
        size_t used = skc_parser_feed_many(&s->parser, buf, len, &smp, &got);
        if (got == SKC_FEED_SAMPLE)
            sample(s, &smp, now_s);
        buf += used;
        len -= used;
    }
}

void skc_stream_finish(struct skc_stream *s, double now_s)
{
    struct skc_sample smp;
    if (skc_parser_finish(&s->parser, &smp) == SKC_FEED_SAMPLE)
        sample(s, &smp, now_s);
    if (skc_framer_flush(&s->framer, &s->framed))
        deliver(s, &s->framed, now_s);
}

skc_status skc_stream_restart(struct skc_stream *s, double now_s)
{
    if (!skc_driver_is_tracker(s->parser.drv)) /* a file does not reconnect */
        return SKC_ERR_ARG;
    if (skc_framer_flush(&s->framer, &s->framed))
        deliver(s, &s->framed, now_s);
    struct skc_driver_stats total;
    skc_stream_stats(s, &total);
    s->base = total;
    s->base.bad_records -= s->framer.disordered; /* the framer keeps its own count */
    s->gaps++;
    s->gap_frames = 0;
    s->broken = 1;
    s->gap_take_s = s->rate_hz > 0.0 ? (double)s->ticks / s->rate_hz : s->cal->last_time_s;
    if (s->stamped)
        s->gap_take_s = s->last_t;
    s->rebase = 1;
    s->opts.keep_clock = 1;
    return skc_parser_init(&s->parser, s->parser.drv->name, &s->opts);
}

void skc_stream_gap(struct skc_stream *s, uint64_t frames)
{
    s->gap_frames = 0;
    if (s->stamped || !(s->rate_hz > 0.0))
        return; /* the source's own time stamps count the gap */
    s->ticks += frames;
    s->gap_frames = frames;
}

void skc_stream_resume(struct skc_stream *s)
{
    const struct skc_calib *c = s->cal;
    if (c->frames == 0)
        return;
    if (s->rate_hz > 0.0)
        s->ticks = (uint64_t)llround(c->last_time_s * s->rate_hz) + 1;
    s->last_t = c->last_time_s;
    if (s->solve_interval_s > 0.0) {
        double k = skc_stream_grid(c->last_time_s, c->first_time_s, s->solve_interval_s);
        s->solve_k = k > 0.0 ? (uint64_t)k : 0;
    }
}

void skc_stream_stats(const struct skc_stream *s, struct skc_driver_stats *out)
{
    skc_parser_stats(&s->parser, out);
    out->bytes += s->base.bytes;
    out->records += s->base.records;
    /* records whole but out of their frame's address sequence are bad too */
    out->bad_records += s->base.bad_records + s->framer.disordered;
    out->skipped += s->base.skipped;
}

const char *skc_stream_error(const struct skc_stream *s)
{
    return skc_parser_error(&s->parser);
}
