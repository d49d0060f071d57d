/* frame.c: samples grouped into frames (include/skelcal/frame.h). */
#include "skelcal/frame.h"

#include <math.h>
#include <string.h>

void skc_framer_init(struct skc_framer *fr, int by_time, uint64_t expected)
{
    memset(fr, 0, sizeof *fr);
    fr->by_time = by_time;
    fr->expected = expected;
}

/* The time most of the open frame's stamped records carry (*votes of the *n
** stamped ones; NAN: none stamped). */
static double common_time(const struct skc_frame *f, unsigned *votes, unsigned *n)
{
    double t = (double)NAN;
    *votes = *n = 0;
    for (unsigned i = 0; i < SKC_MAX_SENSORS; i++) {
        if (!(f->present >> i & 1u) || isnan(f->sample[i].time_s))
            continue;
        ++*n;
        unsigned v = 0;
        for (unsigned k = 0; k < SKC_MAX_SENSORS; k++)
            v += (f->present >> k & 1u) && f->sample[k].time_s == f->sample[i].time_s;
        if (v > *votes) {
            *votes = v;
            t = f->sample[i].time_s;
        }
    }
    return t;
}

/* Trackers whose records carry a time stamp one measurement cycle: the
** records of a frame agree on it. When most of them agree, the others' time
** was corrupted on the line: dropped (disordered). */
static void agree_on_time(struct skc_framer *fr)
{
    struct skc_frame *f = &fr->cur;
    unsigned n, votes;
    double t = common_time(f, &votes, &n);
    if (n < 3 || 2 * votes <= n)
        return;
    for (unsigned i = 0; i < SKC_MAX_SENSORS; i++)
        if ((f->present >> i & 1u) && !isnan(f->sample[i].time_s) && f->sample[i].time_s != t) {
            f->present &= ~((uint64_t)1 << i);
            fr->disordered++;
        }
    f->time_s = t;
}

static void emit(struct skc_framer *fr, struct skc_frame *done)
{
    struct skc_frame *f = &fr->cur;
    if (!fr->by_time)
        agree_on_time(fr);
    done->time_s = f->time_s;
    done->present = f->present;
    for (unsigned i = 0; i < SKC_MAX_SENSORS; i++)
        if (f->present >> i & 1u)
            done->sample[i] = f->sample[i];
    f->present = 0;
    fr->frames++;
}

/* by time (CSV rows): a new time or a repeated sensor closes the frame */
static int add_by_time(struct skc_framer *fr, const struct skc_sample *s, struct skc_frame *done)
{
    uint64_t bit = (uint64_t)1 << s->sensor;
    struct skc_frame *f = &fr->cur;
    int closed = 0;
    if (f->present) {
        int same_time = s->time_s == f->time_s || (isnan(s->time_s) && isnan(f->time_s));
        if (!same_time && s->time_s < f->time_s) {
            fr->backwards++;
            return 0;
        }
        if (same_time && (f->present & bit)) {
            fr->duplicates++;
            return 0;
        }
        if (!same_time) {
            emit(fr, done);
            closed = 1;
        }
    }
    if (!f->present)
        f->time_s = s->time_s;
    f->sample[s->sensor] = *s;
    f->present |= bit;
    return closed;
}

/* Put s into the open frame, after the last. */
static void place(struct skc_framer *fr, const struct skc_sample *s)
{
    struct skc_frame *f = &fr->cur;
    if (!f->present)
        f->time_s = s->time_s;
    f->sample[s->sensor] = *s;
    f->present |= (uint64_t)1 << s->sensor;
    fr->prev_sensor = f->present == (uint64_t)1 << s->sensor ? -1 : (int)fr->last_sensor;
    fr->last_sensor = s->sensor;
}

static int complete(const struct skc_framer *fr)
{
    return fr->expected && (fr->cur.present & fr->expected) == fr->expected;
}

/* Whether an address carries on the open frame (rises past its last). */
static int in_order(const struct skc_framer *fr, unsigned sensor)
{
    return !fr->cur.present || sensor > fr->last_sensor;
}

/* The address that follows a in the expected cycle (a + 1 when none is
** expected). */
static unsigned next_after(const struct skc_framer *fr, unsigned a)
{
    for (unsigned k = a + 1; k < SKC_MAX_SENSORS; k++)
        if (!fr->expected || (fr->expected >> k & 1u))
            return k;
    return SKC_MAX_SENSORS;
}

static int add_tracker(struct skc_framer *fr, const struct skc_sample *s, struct skc_frame *done)
{
    int closed = 0;
    if (fr->held) {
        struct skc_sample h = fr->hold;
        fr->held = 0;
        int last = (int)fr->last_sensor;
        unsigned first = 0; /* the cycle's first address */
        while (fr->expected && first < SKC_MAX_SENSORS - 1 && !(fr->expected >> first & 1u))
            first++;
        unsigned votes, stamped;
        double t_open = common_time(&fr->cur, &votes, &stamped);
        if (fr->cur.present && !isnan(h.time_s) && h.time_s == s->time_s && !isnan(t_open) &&
            h.time_s != t_open) {
            /* time stamps (a Liberty): h and s agree on a time the open
            ** frame does not have (the one most of its records carry: one
            ** record's stamp may be corrupted): h began the next cycle,
            ** whatever the addresses in between (sensors missing from a
            ** frame) */
            emit(fr, done);
            closed = 1;
            place(fr, &h);
        } else if (h.sensor == fr->last_sensor && h.sensor != first && fr->prev_sensor >= 0 &&
            s->sensor == next_after(fr, h.sensor)) {
            /* ... L, L, L+: the first L took the place of another: dropped */
            fr->cur.present &= ~((uint64_t)1 << fr->last_sensor);
            fr->last_sensor = (unsigned)fr->prev_sensor;
            fr->prev_sensor = -1;
            fr->disordered++;
            place(fr, &h);
        } else if (s->sensor == next_after(fr, h.sensor)) {
            if (fr->prev_sensor >= 0 && (int)h.sensor > fr->prev_sensor && (int)h.sensor < last) {
                /* ... b, L, h, h+ with b < h < L: L leapt ahead of its place */
                fr->cur.present &= ~((uint64_t)1 << fr->last_sensor);
                fr->last_sensor = (unsigned)fr->prev_sensor;
                fr->prev_sensor = -1;
                fr->disordered++;
                place(fr, &h);
            } else {
                /* s carries on from h: h began the next cycle */
                emit(fr, done);
                closed = 1;
                place(fr, &h);
            }
        } else {
            /* s carries on the frame, or nothing does: h's address was
            ** corrupted */
            fr->disordered++;
        }
    }
    if (!in_order(fr, s->sensor)) {
        fr->hold = *s;
        fr->held = 1;
        return closed;
    }
    place(fr, s);
    if (!closed && complete(fr)) {
        emit(fr, done);
        return 1;
    }
    return closed;
}

int skc_framer_add(struct skc_framer *fr, const struct skc_sample *s, struct skc_frame *done)
{
    if (s->sensor >= SKC_MAX_SENSORS) {
        fr->out_of_range++;
        return 0;
    }
    return fr->by_time ? add_by_time(fr, s, done) : add_tracker(fr, s, done);
}

int skc_framer_flush(struct skc_framer *fr, struct skc_frame *done)
{
    /* a sample held at the end: nothing after it to say what it was */
    if (fr->held) {
        fr->held = 0;
        fr->disordered++;
    }
    if (!fr->cur.present)
        return 0;
    emit(fr, done);
    return 1;
}
