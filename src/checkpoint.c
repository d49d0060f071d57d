/* checkpoint.c: the accumulators as a byte image (include/skelcal/checkpoint.h). */
#include "skelcal/checkpoint.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const uint8_t magic[8] = {'S', 'K', 'C', 'C', 'K', 'P', 'T', '\n'};
#define VERSION SKC_CHECKPOINT_VERSION
#define HEADER 32u

uint32_t skc_crc32(const uint8_t *p, size_t n)
{
    /* nibble table: 16 entries, no static state to build */
    static const uint32_t t[16] = {
        0x00000000u, 0x1db71064u, 0x3b6e20c8u, 0x26d930acu, 0x76dc4190u, 0x6b6b51f4u,
        0x4db26158u, 0x5005713cu, 0xedb88320u, 0xf00f9344u, 0xd6d6a3e8u, 0xcb61b38cu,
        0x9b64c2b0u, 0x86d3d2d4u, 0xa00ae278u, 0xbdbdf21cu};
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        c = (c >> 4) ^ t[c & 15u];
        c = (c >> 4) ^ t[c & 15u];
    }
    return c ^ 0xFFFFFFFFu;
}

/* ---- writing ------------------------------------------------------------ */

struct out {
    uint8_t *p;
    size_t len, cap;
    int full;
};

static void put_u(struct out *o, uint64_t v, int bytes)
{
    if (o->len + (size_t)bytes > o->cap) {
        o->full = 1;
        return;
    }
    for (int i = 0; i < bytes; i++)
        o->p[o->len++] = (uint8_t)(v >> (8 * i));
}

static void put_f(struct out *o, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    put_u(o, u, 8);
}

static void put_fs(struct out *o, const double *v, int n)
{
    for (int i = 0; i < n; i++)
        put_f(o, v[i]);
}

static void put_i(struct out *o, int v)
{
    put_u(o, (uint32_t)v, 4);
}

static void put_event(struct out *o, const struct skc_slip_event *e)
{
    put_i(o, e->sensor);
    put_f(o, e->time_s);
    put_f(o, e->detect_s);
    put_f(o, e->confirm_s);
    put_f(o, e->shift_m);
    put_fs(o, e->shift, 3);
    put_i(o, e->side_moved);
    put_i(o, e->found_at_end);
    put_i(o, e->transient);
    put_f(o, e->end_s);
    put_i(o, e->n_joints);
    for (int k = 0; k < SKC_SLIP_SEG_MAX; k++) {
        const struct skc_slip_segment *s = &e->before[k];
        put_i(o, e->joint[k]);
        put_i(o, s->child);
        put_i(o, s->parent);
        put_i(o, (int)s->type);
        put_fs(o, s->c, 3);
        put_fs(o, s->l, 3);
        put_f(o, s->rms_m);
        put_f(o, s->sigma_m);
        put_u(o, s->frames, 8);
    }
}

/* The early-seconds store (struct skc_outlier): its counts, each sensor's
** course rms sums, the held frames (a pose: 7 f32). */
#define OUTLIER_BYTES (4 + 5 * 8)
#define COURSE_BYTES (3 * 8)
#define HELD_BYTES (5 * 8 + 8 + SKC_MAX_SENSORS * (4 + 7 * 4))

static void put_f32(struct out *o, float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    put_u(o, u, 4);
}

static void put_outlier(struct out *o, const struct skc_outlier *ol, int n)
{
    put_u(o, ol->joint_frames, 8);
    put_u(o, ol->held_frames, 8);
    put_u(o, ol->held_dropped, 8);
    put_u(o, ol->late, 8);
    put_u(o, ol->late_joints, 8);
    for (int s = 0; s < n; s++) {
        put_f(o, ol->course[s].ss_t);
        put_f(o, ol->course[s].ss_r);
        put_u(o, ol->course[s].n, 8);
    }
    put_i(o, ol->n_held);
    for (int k = 0; k < ol->n_held; k++) {
        const struct skc_outlier_held *h = &ol->held[k];
        put_u(o, h->frame, 8);
        put_u(o, h->ok, 8);
        put_u(o, h->judge, 8);
        put_u(o, h->held_out, 8);
        put_u(o, h->scored_by, 8);
        put_f(o, h->score);
        for (int s = 0; s < n; s++)
            put_i(o, h->parent[s]);
        for (int s = 0; s < n; s++) {
            if (!(h->ok >> s & 1u))
                continue;
            for (int a = 0; a < 4; a++)
                put_f32(o, h->pose[s].q[a]);
            for (int a = 0; a < 3; a++)
                put_f32(o, h->pose[s].t[a]);
        }
    }
}

#define EVENT_BYTES (4 + 4 * 8 + 3 * 8 + 4 + 4 + 4 + 8 + 4 + SKC_SLIP_SEG_MAX * (4 * 4 + 8 * 8 + 8))
#define PAIR_BYTES (4 + 28 * 8 + 8)

/* A sensor's pose track and outlier counts: 8 ints, 3 + 1 + 3 + 1 + 1 + 3 + 1 +
** 9 + 9 + 1 doubles (struct skc_pose_track, struct skc_outlier). */
#define TRACK_BYTES (8 * 4 + 32 * 8)

/* The validator's state of one sensor: a resumed take judges its next sample
** as the uninterrupted take does (a track that starts afresh cannot tell a
** mirrored first sample, and forgets the course the hemisphere choice uses). */
static void put_track(struct out *o, const struct skc_pose_track *t, unsigned run, unsigned j_run)
{
    put_i(o, t->have);
    put_fs(o, t->last_t, 3);
    put_f(o, t->last_time_s);
    put_i(o, t->flipped);
    put_i(o, (int)t->pending);
    put_fs(o, t->pending_t, 3);
    put_f(o, t->pending_time_s);
    put_f(o, t->pending_since_s);
    put_i(o, t->have2);
    put_fs(o, t->prev_t, 3);
    put_f(o, t->prev_time_s);
    put_fs(o, t->last_R, 9);
    put_fs(o, t->prev_R, 9);
    put_i(o, (int)t->spikes);
    put_i(o, t->have_speed);
    put_f(o, t->speed_m_s);
    put_i(o, (int)run);
    put_i(o, (int)j_run);
}

/* The last solve's results and the slip watch built on them: a resumed take
** judges its next frames (outliers, slips) with the fit the uninterrupted
** take had, and its next solve counts stable[] from the same point. */
static const char *const whys[] = {"too few frames", "no relative rotation",
                                   "restarted after a slip"};
#define N_WHYS (int)(sizeof whys / sizeof whys[0])
#define JOINT_BYTES (4 + 4 + 12 * 8 + 4 + 3 * 8 + 3 * 8 + 6 * 8 + 36 * 8 + 4 + 8)
#define PAIRSUM_BYTES (28 * 8 + 8)
#define BLOCK_BYTES (PAIRSUM_BYTES + 6 * 8 + 4 + 8)
#define WATCH_BYTES (4 + (1 + SKC_SLIP_BLOCKS) * BLOCK_BYTES + 5 * 4 + 7 * 8)
#define SOLVE_BYTES(n)                                                                         \
    (5 * 4 + 3 * 4 + (size_t)(n) * (3 * 4 + 4 + JOINT_BYTES) + (size_t)SKC_MAX_PAIRS * 8 +     \
     (size_t)(n) * WATCH_BYTES + 4 + EVENT_BYTES + 8 + 3 * 4 +                                 \
     (size_t)SKC_SLIP_SEG_MAX * PAIRSUM_BYTES + EVENT_BYTES)

static void put_pairsum(struct out *o, const struct skc_pair *p)
{
    put_fs(o, p->A, 21);
    put_fs(o, p->b, 6);
    put_f(o, p->dd);
    put_u(o, p->n, 8);
}

static void put_joint(struct out *o, const struct skc_joint *j, int why)
{
    put_i(o, (int)j->type);
    put_i(o, why);
    put_fs(o, j->c, 3);
    put_fs(o, j->l, 3);
    put_fs(o, j->axis_c, 3);
    put_fs(o, j->axis_l, 3);
    put_i(o, (int)j->rule);
    put_f(o, j->shift_m);
    put_f(o, j->rms_m);
    put_f(o, j->sigma_m);
    put_fs(o, j->weak_c, 3);
    put_fs(o, j->sv, 6);
    put_fs(o, j->V, 36);
    put_i(o, j->rank);
    put_u(o, j->n, 8);
}

static void put_block(struct out *o, const struct skc_slip_block *b)
{
    put_pairsum(o, &b->pair);
    put_fs(o, b->m_c, 3);
    put_fs(o, b->m_p, 3);
    put_u(o, b->n, 4);
    put_f(o, b->t0_s);
}

/* 0 when a joint's reason is none of those the library gives. */
static int put_solve(struct out *o, const struct skc_calib *c)
{
    put_i(o, c->solved);
    put_i(o, c->complete);
    put_i(o, c->settled);
    put_u(o, c->steady, 8);
    put_i(o, c->weigh_next);
    put_i(o, c->weighed);
    put_i(o, c->tree.n);
    put_i(o, c->tree.root);
    put_i(o, c->tree.components);
    for (int i = 0; i < c->n; i++) {
        int why = 0;
        if (c->joint[i].why) {
            while (why < N_WHYS && strcmp(whys[why], c->joint[i].why) != 0)
                why++;
            if (why == N_WHYS)
                return 0;
            why++;
        }
        put_i(o, c->tree.parent[i]);
        put_i(o, c->tree.order[i]);
        put_i(o, c->tree.component[i]);
        put_i(o, c->stable[i]);
        put_joint(o, &c->joint[i], why);
    }
    for (int k = 0; k < c->n * (c->n - 1) / 2; k++)
        put_f(o, c->weight[k]);
    for (int i = 0; i < c->n; i++) {
        const struct skc_slip_joint *w = &c->slip.j[i];
        put_i(o, w->parent);
        put_block(o, &w->cur);
        for (int k = 0; k < SKC_SLIP_BLOCKS; k++)
            put_block(o, &w->ring[k]);
        put_i(o, w->head);
        put_i(o, w->filled);
        put_i(o, w->quiet);
        put_i(o, w->over);
        put_i(o, w->flagged);
        put_f(o, w->base2);
        put_fs(o, w->win_c, 3);
        put_fs(o, w->win_p, 3);
    }
    const struct skc_slip_pending *pd = &c->slip.pending;
    put_i(o, pd->active);
    put_event(o, &pd->ev);
    put_f(o, pd->deadline_s);
    put_i(o, pd->windows);
    put_i(o, pd->agree);
    put_i(o, SKC_SLIP_SEG_MAX);
    for (int k = 0; k < SKC_SLIP_SEG_MAX; k++)
        put_pairsum(o, &pd->shadow[k]);
    put_event(o, &c->slip.last_transient);
    return 1;
}

size_t skc_checkpoint_max_size(void)
{
    return HEADER + 12 + (size_t)SKC_MAX_SENSORS * (SKC_NAME_MAX + 4 + 24 + TRACK_BYTES) + 8 + 16 +
           2 * (4 + 8 * SKC_POSE_REASONS) + 4 + (size_t)SKC_MAX_PAIRS * PAIR_BYTES + 24 +
           2 * SKC_MAX_SENSORS + 4 + (size_t)SKC_MAX_SLIPS * EVENT_BYTES + OUTLIER_BYTES +
           (size_t)SKC_MAX_SENSORS * COURSE_BYTES + (size_t)SKC_OUTLIER_HOLD * HELD_BYTES + 4 +
           SKC_CHECKPOINT_SESSION_MAX + SOLVE_BYTES(SKC_MAX_SENSORS);
}

skc_status skc_checkpoint_encode(const struct skc_calib *c, uint8_t *buf, size_t cap,
                                 size_t *len)
{
    return skc_checkpoint_encode_session(c, "", buf, cap, len);
}

skc_status skc_checkpoint_encode_session(const struct skc_calib *c, const char *session,
                                         uint8_t *buf, size_t cap, size_t *len)
{
    size_t slen = session ? strlen(session) : 0;
    if (slen > SKC_CHECKPOINT_SESSION_MAX)
        return SKC_ERR_ARG;
    for (size_t k = 0; k < slen; k++)
        if (session[k] < 0x20 || session[k] > 0x7e)
            return SKC_ERR_ARG;
    if (cap < HEADER)
        return SKC_ERR_FULL;
    struct out o = {buf, HEADER, cap, 0};
    put_i(&o, (int)c->mode);
    put_i(&o, c->n);
    put_i(&o, c->root_wanted);
    for (int i = 0; i < c->n; i++) {
        const struct skc_sensor *s = &c->sensor[i];
        if (o.len + SKC_NAME_MAX > o.cap) {
            o.full = 1;
            break;
        }
        memset(o.p + o.len, 0, SKC_NAME_MAX);
        memcpy(o.p + o.len, s->name, strlen(s->name));
        o.len += SKC_NAME_MAX;
        put_i(&o, s->given_parent);
        put_u(&o, s->samples, 8);
        put_u(&o, s->rejected, 8);
        put_u(&o, s->corrected, 8);
        put_track(&o, &s->track, c->outlier.run[i], c->outlier.j_run[i]);
    }
    put_u(&o, c->frames, 8);
    put_f(&o, c->first_time_s);
    put_f(&o, c->last_time_s);
    put_i(&o, SKC_POSE_REASONS);
    for (int r = 0; r < SKC_POSE_REASONS; r++)
        put_u(&o, c->rejected[r], 8);
    put_i(&o, SKC_POSE_REASONS);
    for (int r = 0; r < SKC_POSE_REASONS; r++)
        put_u(&o, c->corrected[r], 8);
    int pairs = c->n * (c->n - 1) / 2, used = 0;
    for (int k = 0; k < pairs; k++)
        used += c->pair[k].n > 0;
    put_i(&o, used);
    for (int k = 0; k < pairs; k++) {
        const struct skc_pair *p = &c->pair[k];
        if (!p->n)
            continue;
        put_i(&o, k);
        put_fs(&o, p->A, 21);
        put_fs(&o, p->b, 6);
        put_f(&o, p->dd);
        put_u(&o, p->n, 8);
    }
    put_u(&o, c->slip.events, 8);
    put_u(&o, c->slip.suspected, 8);
    put_u(&o, c->slip.transient, 8);
    for (int i = 0; i < SKC_MAX_SENSORS; i++)
        put_u(&o, c->slip.transients_of[i], 2);
    put_i(&o, c->slip.n_events);
    for (int k = 0; k < c->slip.n_events; k++)
        put_event(&o, &c->slip.ev[k]);
    put_outlier(&o, &c->outlier, c->n);
    if (!put_solve(&o, c))
        return SKC_ERR_ARG;
    put_u(&o, slen, 4);
    for (size_t k = 0; k < slen; k++)
        put_u(&o, (uint8_t)session[k], 1);
    if (o.full)
        return SKC_ERR_FULL;
    uint64_t payload = o.len - HEADER;
    memcpy(buf, magic, 8);
    struct out h = {buf, 8, HEADER, 0};
    put_u(&h, VERSION, 4);
    put_u(&h, SKC_MAX_SENSORS, 4);
    put_u(&h, payload, 8);
    put_u(&h, skc_crc32(buf + HEADER, (size_t)payload), 4);
    put_u(&h, 0, 4);
    *len = o.len;
    return SKC_OK;
}

/* ---- reading ------------------------------------------------------------ */

struct in {
    const uint8_t *p;
    size_t pos, len;
    int short_;
};

static uint64_t get_u(struct in *i, int bytes)
{
    uint64_t v = 0;
    if (i->pos + (size_t)bytes > i->len) {
        i->short_ = 1;
        return 0;
    }
    for (int k = 0; k < bytes; k++)
        v |= (uint64_t)i->p[i->pos++] << (8 * k);
    return v;
}

static double get_f(struct in *i)
{
    uint64_t u = get_u(i, 8);
    double v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static void get_fs(struct in *i, double *v, int n)
{
    for (int k = 0; k < n; k++)
        v[k] = get_f(i);
}

static int get_i(struct in *i);

/* put_track's reverse; 0 when a flag or a count is impossible or a number is
** not finite where the track uses it. */
static int get_track(struct in *i, struct skc_pose_track *t, unsigned *run, unsigned *j_run)
{
    t->have = get_i(i);
    get_fs(i, t->last_t, 3);
    t->last_time_s = get_f(i);
    t->flipped = get_i(i);
    int pending = get_i(i);
    get_fs(i, t->pending_t, 3);
    t->pending_time_s = get_f(i);
    t->pending_since_s = get_f(i);
    t->have2 = get_i(i);
    get_fs(i, t->prev_t, 3);
    t->prev_time_s = get_f(i);
    get_fs(i, t->last_R, 9);
    get_fs(i, t->prev_R, 9);
    int spikes = get_i(i);
    t->have_speed = get_i(i);
    t->speed_m_s = get_f(i);
    int r = get_i(i), jr = get_i(i);
    if ((t->have & ~1) || (t->flipped & ~1) || (t->have2 & ~1) || (t->have_speed & ~1) ||
        pending < 0 || spikes < 0 || r < 0 || jr < 0)
        return 0;
    t->pending = (unsigned)pending;
    t->spikes = (unsigned)spikes;
    *run = (unsigned)r;
    *j_run = (unsigned)jr;
    for (int k = 0; k < 3; k++)
        if (t->have && (!isfinite(t->last_t[k]) || fabs(t->last_t[k]) > SKC_MAX_RANGE_M))
            return 0;
    return !t->have || isfinite(t->last_time_s);
}

static int get_i(struct in *i)
{
    return (int)(int32_t)(uint32_t)get_u(i, 4);
}

static void get_event(struct in *i, struct skc_slip_event *e)
{
    e->sensor = get_i(i);
    e->time_s = get_f(i);
    e->detect_s = get_f(i);
    e->confirm_s = get_f(i);
    e->shift_m = get_f(i);
    get_fs(i, e->shift, 3);
    e->side_moved = get_i(i);
    e->found_at_end = get_i(i);
    e->transient = get_i(i);
    e->end_s = get_f(i);
    e->n_joints = get_i(i);
    for (int k = 0; k < SKC_SLIP_SEG_MAX; k++) {
        struct skc_slip_segment *s = &e->before[k];
        e->joint[k] = get_i(i);
        s->child = get_i(i);
        s->parent = get_i(i);
        s->type = (enum skc_joint_type)get_i(i);
        get_fs(i, s->c, 3);
        get_fs(i, s->l, 3);
        s->rms_m = get_f(i);
        s->sigma_m = get_f(i);
        s->frames = get_u(i, 8);
    }
}

static float get_f32(struct in *i)
{
    uint32_t u = (uint32_t)get_u(i, 4);
    float v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static skc_status refuse(char *err, size_t cap, const char *why);

/* put_outlier's reverse (frames: the frames the image holds, n its sensors);
** refused when the store is impossible or larger than this build's. */
static skc_status get_outlier(struct in *i, struct skc_outlier *ol, int n, uint64_t frames,
                              char *err, size_t errcap)
{
    const uint64_t mine = n >= 64 ? ~(uint64_t)0 : ((uint64_t)1 << n) - 1;
    ol->joint_frames = get_u(i, 8);
    ol->held_frames = get_u(i, 8);
    ol->held_dropped = get_u(i, 8);
    ol->late = get_u(i, 8);
    ol->late_joints = get_u(i, 8);
    for (int s = 0; s < n; s++) {
        struct skc_outlier_course *cs = &ol->course[s];
        cs->ss_t = get_f(i);
        cs->ss_r = get_f(i);
        cs->n = get_u(i, 8);
        if (!(cs->ss_t >= 0.0) || !(cs->ss_r >= 0.0) || !isfinite(cs->ss_t) ||
            !isfinite(cs->ss_r) || cs->n > frames)
            return refuse(err, errcap, "a sensor's course sums are impossible");
    }
    int nh = get_i(i);
    if (nh > SKC_OUTLIER_HOLD) {
        snprintf(err, errcap, "checkpoint refused: %d held frames, this build holds %d", nh,
                 SKC_OUTLIER_HOLD);
        return SKC_ERR_PROTO;
    }
    if (nh < 0 || (uint64_t)nh > ol->held_frames || ol->held_dropped > ol->held_frames)
        return refuse(err, errcap, "bad held frame count");
    ol->n_held = nh;
    for (int k = 0; k < nh; k++) {
        struct skc_outlier_held *h = &ol->held[k];
        h->frame = get_u(i, 8);
        h->ok = get_u(i, 8);
        h->judge = get_u(i, 8);
        h->held_out = get_u(i, 8);
        h->scored_by = get_u(i, 8);
        h->score = get_f(i);
        if (h->frame > frames || (h->ok & ~mine) || !h->ok || (h->judge & ~h->ok) ||
            (h->held_out & ~mine) || isnan(h->score))
            return refuse(err, errcap, "a held frame is impossible");
        for (int s = 0; s < SKC_MAX_SENSORS; s++) {
            int p = s < n ? get_i(i) : -1;
            if (p < -1 || p >= n || p == s)
                return refuse(err, errcap, "a held frame's tree is impossible");
            h->parent[s] = (signed char)p;
        }
        for (int s = 0; s < n; s++) {
            if (!(h->ok >> s & 1u))
                continue;
            float m = 0.0f;
            for (int a = 0; a < 4; a++) {
                h->pose[s].q[a] = get_f32(i);
                m += h->pose[s].q[a] * h->pose[s].q[a];
            }
            for (int a = 0; a < 3; a++) {
                h->pose[s].t[a] = get_f32(i);
                if (!isfinite(h->pose[s].t[a]) || (double)fabsf(h->pose[s].t[a]) > SKC_MAX_RANGE_M)
                    return refuse(err, errcap, "a held pose is impossible");
            }
            if (!isfinite(m) || fabsf(m - 1.0f) > 1e-3f)
                return refuse(err, errcap, "a held pose is impossible");
        }
    }
    return SKC_OK;
}

static void get_pairsum(struct in *i, struct skc_pair *p)
{
    get_fs(i, p->A, 21);
    get_fs(i, p->b, 6);
    p->dd = get_f(i);
    p->n = get_u(i, 8);
}

/* put_joint's reverse; 0 when its type, rule, reason or rank is impossible. */
static int get_joint(struct in *i, struct skc_joint *j)
{
    int type = get_i(i), why = get_i(i);
    get_fs(i, j->c, 3);
    get_fs(i, j->l, 3);
    get_fs(i, j->axis_c, 3);
    get_fs(i, j->axis_l, 3);
    int rule = get_i(i);
    j->shift_m = get_f(i);
    j->rms_m = get_f(i);
    j->sigma_m = get_f(i);
    get_fs(i, j->weak_c, 3);
    get_fs(i, j->sv, 6);
    get_fs(i, j->V, 36);
    j->rank = get_i(i);
    j->n = get_u(i, 8);
    if (type < SKC_JOINT_UNDETERMINED || type > SKC_JOINT_HINGE || rule < 0 ||
        rule > SKC_CENTRE_MIDPOINT || why < 0 || why > N_WHYS || j->rank < 0 || j->rank > 6)
        return 0;
    j->type = (enum skc_joint_type)type;
    j->rule = (enum skc_centre_rule)rule;
    j->why = why ? whys[why - 1] : NULL;
    for (int a = 0; a < 3; a++)
        if (type != SKC_JOINT_UNDETERMINED && (!isfinite(j->c[a]) || !isfinite(j->l[a])))
            return 0;
    return 1;
}

static int get_block(struct in *i, struct skc_slip_block *b)
{
    get_pairsum(i, &b->pair);
    get_fs(i, b->m_c, 3);
    get_fs(i, b->m_p, 3);
    b->n = (uint32_t)get_u(i, 4);
    b->t0_s = get_f(i);
    return b->pair.n == 0 || skc_pair_plausible(&b->pair);
}

/* put_solve's reverse, into a calibrator whose sensors are read (n). */
static skc_status get_solve(struct in *i, struct skc_calib *c, char *err, size_t errcap)
{
    int n = c->n;
    c->solved = get_i(i);
    c->complete = get_i(i);
    c->settled = get_i(i);
    c->steady = get_u(i, 8);
    c->weigh_next = get_i(i);
    c->weighed = get_i(i);
    c->tree.n = get_i(i);
    c->tree.root = get_i(i);
    c->tree.components = get_i(i);
    int np = n * (n - 1) / 2;
    if ((c->solved & ~1) || (c->complete & ~1) || (c->settled & ~1) ||
        (n < 64 && (c->steady >> n) != 0) || c->weigh_next < 0 ||
        c->weigh_next > np || c->weighed < 0 || c->weighed > np ||
        (c->solved && c->tree.n != n) || c->tree.n < 0 || c->tree.n > n ||
        c->tree.root < -1 || c->tree.root >= n || c->tree.components < 0 ||
        c->tree.components > n)
        return refuse(err, errcap, "the last solve's tree is impossible");
    for (int s = 0; s < n; s++) {
        c->tree.parent[s] = get_i(i);
        c->tree.order[s] = get_i(i);
        c->tree.component[s] = get_i(i);
        c->stable[s] = get_i(i);
        /* a tree never built is all zeros */
        if (c->tree.parent[s] < -1 || c->tree.parent[s] >= n ||
            (c->tree.n > 0 && c->tree.parent[s] == s) ||
            c->tree.order[s] < 0 || c->tree.order[s] >= n || c->tree.component[s] < 0 ||
            c->tree.component[s] >= (n > 0 ? n : 1) || c->stable[s] < 0)
            return refuse(err, errcap, "the last solve's tree is impossible");
        if (!get_joint(i, &c->joint[s]))
            return refuse(err, errcap, "a joint of the last solve is impossible");
    }
    for (int k = 0; k < np; k++) {
        c->weight[k] = get_f(i);
        if (isnan(c->weight[k]) || c->weight[k] < 0.0)
            return refuse(err, errcap, "a pair's weight is impossible");
    }
    for (int s = 0; s < n; s++) {
        struct skc_slip_joint *w = &c->slip.j[s];
        w->parent = get_i(i);
        int ok = get_block(i, &w->cur);
        for (int k = 0; k < SKC_SLIP_BLOCKS; k++)
            ok &= get_block(i, &w->ring[k]);
        w->head = get_i(i);
        w->filled = get_i(i);
        w->quiet = get_i(i);
        w->over = get_i(i);
        w->flagged = get_i(i);
        w->base2 = get_f(i);
        get_fs(i, w->win_c, 3);
        get_fs(i, w->win_p, 3);
        if (!ok || w->parent < -1 || w->parent >= n || w->parent == s || w->head < 0 ||
            w->head >= SKC_SLIP_BLOCKS || w->filled < 0 || w->filled > SKC_SLIP_BLOCKS ||
            w->quiet < 0 || w->over < 0 || (w->flagged & ~1) || !(w->base2 >= 0.0) ||
            !isfinite(w->base2))
            return refuse(err, errcap, "a joint's slip watch is impossible");
    }
    struct skc_slip_pending *pd = &c->slip.pending;
    pd->active = get_i(i);
    get_event(i, &pd->ev);
    pd->deadline_s = get_f(i);
    pd->windows = get_i(i);
    pd->agree = get_i(i);
    if (get_i(i) != SKC_SLIP_SEG_MAX)
        return refuse(err, errcap, "another number of slip segments");
    int ok = 1;
    for (int k = 0; k < SKC_SLIP_SEG_MAX; k++) {
        get_pairsum(i, &pd->shadow[k]);
        ok &= pd->shadow[k].n == 0 || skc_pair_plausible(&pd->shadow[k]);
    }
    if (!ok || (pd->active & ~1) || pd->windows < 0 || pd->agree < 0 ||
        pd->agree > pd->windows ||
        (pd->active && (pd->ev.sensor < 0 || pd->ev.sensor >= n || pd->ev.n_joints < 0 ||
                        pd->ev.n_joints > SKC_SLIP_SEG_MAX)))
        return refuse(err, errcap, "the slip suspected is impossible");
    for (int k = 0; pd->active && k < pd->ev.n_joints; k++)
        if (pd->ev.joint[k] < 0 || pd->ev.joint[k] >= n)
            return refuse(err, errcap, "the slip suspected is impossible");
    get_event(i, &c->slip.last_transient);
    return SKC_OK;
}

/* The sensors lo < hi of pair slot idx (skc_calib_pair_index's inverse). */
static void pair_sensors(int idx, int *lo, int *hi)
{
    int j = 1;
    while (j * (j + 1) / 2 <= idx)
        j++;
    *hi = j;
    *lo = idx - j * (j - 1) / 2;
}

static skc_status refuse(char *err, size_t cap, const char *why)
{
    snprintf(err, cap, "checkpoint refused: %s", why);
    return SKC_ERR_PROTO;
}

skc_status skc_checkpoint_decode(const uint8_t *buf, size_t len, struct skc_calib *out,
                                 char *err, size_t errcap)
{
    char session[SKC_CHECKPOINT_SESSION_MAX + 1];
    return skc_checkpoint_decode_session(buf, len, out, session, err, errcap);
}

skc_status skc_checkpoint_decode_session(const uint8_t *buf, size_t len, struct skc_calib *out,
                                         char session[SKC_CHECKPOINT_SESSION_MAX + 1],
                                         char *err, size_t errcap)
{
    session[0] = '\0';
    if (len < HEADER || memcmp(buf, magic, 8) != 0)
        return refuse(err, errcap, "not a skelcal checkpoint");
    struct in h = {buf, 8, HEADER, 0};
    uint32_t version = (uint32_t)get_u(&h, 4), cap = (uint32_t)get_u(&h, 4);
    uint64_t payload = get_u(&h, 8);
    uint32_t crc = (uint32_t)get_u(&h, 4), reserved = (uint32_t)get_u(&h, 4);
    if (reserved != 0)
        return refuse(err, errcap, "not a skelcal checkpoint (reserved header bytes set)");
    if (version != VERSION) {
        snprintf(err, errcap, "checkpoint refused: version %u, this skelcal reads %u",
                 (unsigned)version, VERSION);
        return SKC_ERR_PROTO;
    }
    if (cap != SKC_MAX_SENSORS) {
        snprintf(err, errcap, "checkpoint refused: written by a build for %u sensors, this one "
                              "holds %d", (unsigned)cap, SKC_MAX_SENSORS);
        return SKC_ERR_PROTO;
    }
    if (payload != len - HEADER)
        return refuse(err, errcap, "truncated or padded (length does not match its header)");
    if (skc_crc32(buf + HEADER, (size_t)payload) != crc)
        return refuse(err, errcap, "checksum mismatch (the file is corrupt)");

    struct in i = {buf, HEADER, len, 0};
    int mode = get_i(&i), n = get_i(&i), root = get_i(&i);
    if ((mode != SKC_HIER_INFER && mode != SKC_HIER_GIVEN) || n < 0 || n > SKC_MAX_SENSORS ||
        root < -1 || root >= (n > 0 ? n : 1))
        return refuse(err, errcap, "bad mode, sensor count or root");
    skc_calib_init(out, (enum skc_hier_mode)mode);
    for (int s = 0; s < n; s++) {
        if (i.pos + SKC_NAME_MAX > i.len)
            return refuse(err, errcap, "truncated sensor list");
        char name[SKC_NAME_MAX];
        memcpy(name, i.p + i.pos, SKC_NAME_MAX);
        i.pos += SKC_NAME_MAX;
        if (name[SKC_NAME_MAX - 1] != '\0')
            return refuse(err, errcap, "a sensor name is not terminated");
        int idx;
        if (skc_calib_sensor(out, name, &idx) != SKC_OK || idx != s)
            return refuse(err, errcap, "bad or repeated sensor name");
        struct skc_sensor *sn = &out->sensor[s];
        sn->given_parent = get_i(&i);
        sn->samples = get_u(&i, 8);
        sn->rejected = get_u(&i, 8);
        sn->corrected = get_u(&i, 8);
        if (!get_track(&i, &sn->track, &out->outlier.run[s], &out->outlier.j_run[s]))
            return refuse(err, errcap, "a sensor's pose track is impossible");
        if (sn->given_parent < -1 || sn->given_parent >= n || sn->given_parent == s ||
            (mode == SKC_HIER_INFER && sn->given_parent != -1))
            return refuse(err, errcap, "bad given parent");
        if (sn->rejected > sn->samples || sn->corrected > sn->samples - sn->rejected)
            return refuse(err, errcap, "a sensor's counts do not add up");
    }
    for (int s = 0; s < n; s++) { /* the given parents form a forest */
        int up = s, steps = 0;
        while (up >= 0 && steps++ <= n)
            up = out->sensor[up].given_parent;
        if (up >= 0)
            return refuse(err, errcap, "the given hierarchy has a cycle");
    }
    out->root_wanted = root;
    out->frames = get_u(&i, 8);
    out->first_time_s = get_f(&i);
    out->last_time_s = get_f(&i);
    for (int which = 0; which < 2; which++) {
        int reasons = get_i(&i);
        if (reasons != SKC_POSE_REASONS)
            return refuse(err, errcap, "another set of rejection reasons");
        for (int r = 0; r < SKC_POSE_REASONS; r++)
            (which ? out->corrected : out->rejected)[r] = get_u(&i, 8);
    }
    uint64_t by_reason[2] = {0, 0}, by_sensor[2] = {0, 0};
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        by_reason[0] += out->rejected[r];
        by_reason[1] += out->corrected[r];
    }
    for (int s = 0; s < n; s++) {
        by_sensor[0] += out->sensor[s].rejected;
        by_sensor[1] += out->sensor[s].corrected;
    }
    if (by_reason[0] != by_sensor[0] || by_reason[1] != by_sensor[1])
        return refuse(err, errcap, "the rejection counts by reason and by sensor differ");
    int pairs = get_i(&i), slots = n * (n - 1) / 2, last = -1;
    if (pairs < 0 || pairs > slots)
        return refuse(err, errcap, "bad pair count");
    for (int k = 0; k < pairs; k++) {
        int idx = get_i(&i);
        if (idx <= last || idx >= slots)
            return refuse(err, errcap, "bad pair index");
        last = idx;
        struct skc_pair *p = &out->pair[idx];
        get_fs(&i, p->A, 21);
        get_fs(&i, p->b, 6);
        p->dd = get_f(&i);
        p->n = get_u(&i, 8);
        if (!skc_pair_plausible(p))
            return refuse(err, errcap, "an accumulator no rotations and positions could give");
        int lo, hi;
        pair_sensors(idx, &lo, &hi);
        if (p->n > out->frames ||
            p->n > out->sensor[lo].samples - out->sensor[lo].rejected ||
            p->n > out->sensor[hi].samples - out->sensor[hi].rejected ||
            (mode == SKC_HIER_GIVEN && out->sensor[lo].given_parent != hi &&
             out->sensor[hi].given_parent != lo))
            return refuse(err, errcap, "a pair holds frames its sensors did not give");
    }
    out->slip.events = get_u(&i, 8);
    out->slip.suspected = get_u(&i, 8);
    out->slip.transient = get_u(&i, 8);
    for (int s = 0; s < SKC_MAX_SENSORS; s++)
        out->slip.transients_of[s] = (uint16_t)get_u(&i, 2);
    int ne = get_i(&i);
    if (ne < 0 || ne > SKC_MAX_SLIPS || (uint64_t)ne > out->slip.events)
        return refuse(err, errcap, "bad slip event count");
    out->slip.n_events = ne;
    for (int k = 0; k < ne; k++) {
        struct skc_slip_event *e = &out->slip.ev[k];
        get_event(&i, e);
        if (e->sensor < 0 || e->sensor >= n || e->n_joints < 0 || e->n_joints > SKC_SLIP_SEG_MAX)
            return refuse(err, errcap, "bad slip event");
        for (int m = 0; m < e->n_joints; m++)
            if (e->before[m].child < 0 || e->before[m].child >= n || e->before[m].parent < 0 ||
                e->before[m].parent >= n)
                return refuse(err, errcap, "bad slip segment");
    }
    if (get_outlier(&i, &out->outlier, n, out->frames, err, errcap) != SKC_OK)
        return SKC_ERR_PROTO;
    if (get_solve(&i, out, err, errcap) != SKC_OK)
        return SKC_ERR_PROTO;
    uint64_t slen = get_u(&i, 4);
    if (slen > SKC_CHECKPOINT_SESSION_MAX || i.pos + slen > i.len)
        return refuse(err, errcap, "bad session description");
    for (uint64_t k = 0; k < slen; k++) {
        uint8_t ch = i.p[i.pos++];
        if (ch < 0x20 || ch > 0x7e)
            return refuse(err, errcap, "bad session description");
        session[k] = (char)ch;
    }
    session[slen] = '\0';
    if (i.short_ || i.pos != i.len)
        return refuse(err, errcap, "its content does not fill its length exactly");
    return SKC_OK;
}

/* The name a session without --sensors gives sensor i (drivers/stream.c). */
static int default_name(const char *name, int i)
{
    char d[16];
    snprintf(d, sizeof d, "s%d", i + 1);
    return strcmp(name, d) == 0;
}

int skc_checkpoint_is(const uint8_t *buf, size_t len)
{
    return len >= 8 && memcmp(buf, magic, 8) == 0;
}

skc_status skc_checkpoint_match(const struct skc_calib *loaded, const struct skc_calib *want,
                                char *err, size_t errcap)
{
    if (loaded->mode != want->mode) {
        snprintf(err, errcap, "checkpoint is from a session with the hierarchy %s",
                 loaded->mode == SKC_HIER_GIVEN ? "given" : "inferred");
        return SKC_ERR_ARG;
    }
    if (want->n == 0) {
        /* no names given: the sensors will be s1, s2, ... as they come */
        for (int i = 0; i < loaded->n; i++)
            if (!default_name(loaded->sensor[i].name, i)) {
                snprintf(err, errcap, "checkpoint's sensor %d is %s, this session names none "
                         "(s%d)", i + 1, loaded->sensor[i].name, i + 1);
                return SKC_ERR_ARG;
            }
        return SKC_OK;
    }
    int n = want->n < loaded->n ? want->n : loaded->n;
    for (int i = 0; i < n; i++) {
        if (strcmp(loaded->sensor[i].name, want->sensor[i].name) != 0) {
            snprintf(err, errcap, "checkpoint's sensor %d is %s, this session's is %s", i + 1,
                     loaded->sensor[i].name, want->sensor[i].name);
            return SKC_ERR_ARG;
        }
        if (want->mode == SKC_HIER_GIVEN &&
            loaded->sensor[i].given_parent != want->sensor[i].given_parent) {
            snprintf(err, errcap, "checkpoint's hierarchy differs at %s", want->sensor[i].name);
            return SKC_ERR_ARG;
        }
    }
    if (want->n != loaded->n) {
        snprintf(err, errcap, "checkpoint has %d sensors, this session names %d", loaded->n,
                 want->n);
        return SKC_ERR_ARG;
    }
    return SKC_OK;
}
