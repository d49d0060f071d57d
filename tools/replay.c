/* replay.c: the second pass over a take (tools/replay.h). */
#include "replay.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "skelcal/bvh.h"
#include "skelcal/residual.h"
#include "skelcal/stream.h"

int skc_replay_meta(const char *path, struct skc_capture_meta *m, char *err, size_t errcap)
{
    static char text[8192];
    char meta[4200];
    size_t len;
    memset(m, 0, sizeof *m);
    snprintf(meta, sizeof meta, "%s.meta", path);
    FILE *f = fopen(meta, "rb");
    if (!f)
        return 0;
    fclose(f);
    if (skc_cli_slurp(meta, text, sizeof text, &len) != 0 ||
        skc_capture_meta_parse(text, len, m) != SKC_OK) {
        snprintf(err, errcap, "%s: not a capture description", meta);
        return -1;
    }
    return 1;
}

void skc_replay_opts(const struct skc_capture_meta *m, struct skc_driver_opts *o)
{
    memset(o, 0, sizeof *o);
    o->scale_in = m->scale_in;
    memcpy(o->fob_address, m->fob_address, sizeof o->fob_address);
}

skc_status skc_replay_feed(struct skc_stream *s, const char *path,
                           const struct skc_capture_meta *meta, char *err, size_t errcap)
{
    FILE *in = fopen(path, "rb");
    if (!in) {
        snprintf(err, errcap, "cannot open %s: %s", path, strerror(errno));
        return SKC_ERR_IO;
    }
    static uint8_t buf[1 << 16];
    uint64_t at = 0;
    int next = 0, n = meta ? meta->n_restarts : 0;
    for (;;) {
        size_t want = sizeof buf;
        while (next < n && meta->restart[next] <= at) {
            if (skc_stream_restart(s, NAN) != SKC_OK) {
                fclose(in);
                snprintf(err, errcap, "%s: a restart mark in a source that cannot restart", path);
                return SKC_ERR_PROTO;
            }
            next++;
        }
        if (next < n && meta->restart[next] - at < want)
            want = (size_t)(meta->restart[next] - at);
        size_t got = fread(buf, 1, want, in);
        if (got == 0)
            break;
        skc_stream_feed(s, buf, got, NAN);
        at += got;
    }
    int bad = ferror(in);
    fclose(in);
    if (bad) {
        snprintf(err, errcap, "error reading %s", path);
        return SKC_ERR_IO;
    }
    skc_stream_finish(s, NAN);
    return SKC_OK;
}

struct ctx {
    const struct skc_calib *fit;
    struct skc_calib *pass;
    struct skc_replay_out *out;
    struct skc_bvh bvh;
    int failed;
};

static void on_frame(void *p, const struct skc_frame *f)
{
    struct ctx *x = p;
    if (!x->pass->last_present)
        return;
    if (x->out->bvh && skc_bvh_frame(&x->bvh, x->out->bvh, x->pass->last, x->pass->last_present))
        x->failed = 1;
    if (x->out->residuals &&
        skc_residual_frame(x->out->residuals, x->fit, f->time_s, x->pass->last,
                           x->pass->last_present))
        x->failed = 1;
    if (x->out->stats)
        skc_replay_stats_frame(x->out, x->fit, x->pass, f->time_s);
}

void skc_replay_stats_frame(struct skc_replay_out *o, const struct skc_calib *fit,
                            const struct skc_calib *pass, double time_s)
{
    for (int i = 0; i < fit->n; i++) {
        int q = fit->tree.parent[i];
        if (q < 0 || fit->joint[i].type == SKC_JOINT_UNDETERMINED ||
            !((pass->last_present >> i) & 1u) || !((pass->last_present >> q) & 1u))
            continue;
        double e[3];
        double r = skc_joint_residual(&fit->joint[i], &pass->last[i], &pass->last[q], e);
        o->j_frames[i]++;
        o->j_sum2[i] += r * r;
        if (r > o->j_max_m[i]) {
            o->j_max_m[i] = r;
            o->j_worst_s[i] = time_s;
        }
    }
}

skc_status skc_replay(const char *path, const struct skc_capture_meta *meta, const char *format,
               const struct skc_driver_opts *opts, const char *const *names, int n_names,
               double rate_hz,
               const struct skc_calib *fit, struct skc_replay_out *out, char *err, size_t errcap)
{
    static struct skc_calib pass;
    static struct skc_stream st;
    static struct ctx x;
    memset(&x, 0, sizeof x);
    x.fit = fit;
    x.pass = &pass;
    x.out = out;
    /* the same sensors in the same order, the fitted tree given: validation
    ** runs exactly as in the first pass; slips are not looked for again */
    skc_calib_init(&pass, SKC_HIER_GIVEN);
    pass.slip.enabled = 0;
    for (int i = 0; i < fit->n; i++) {
        int idx;
        if (skc_calib_sensor(&pass, fit->sensor[i].name, &idx) != SKC_OK || idx != i) {
            snprintf(err, errcap, "replay: cannot name sensor %s", fit->sensor[i].name);
            return SKC_ERR_ARG;
        }
    }
    for (int i = 0; i < fit->n; i++)
        if (skc_calib_set_parent(&pass, i, fit->tree.parent[i]) != SKC_OK) {
            snprintf(err, errcap, "replay: the fitted tree");
            return SKC_ERR_ARG;
        }
    if (skc_stream_init(&st, &pass, format, opts, names, n_names, rate_hz) != SKC_OK) {
        snprintf(err, errcap, "replay: format %s", format);
        return SKC_ERR_ARG;
    }
    st.on_frame = on_frame;
    st.ctx = &x;
    double dt = fit->frames > 1 ? (fit->last_time_s - fit->first_time_s) / (double)(fit->frames - 1)
                                : 0.0;
    if (!st.parser.drv->timed && st.rate_hz > 0.0)
        dt = 1.0 / st.rate_hz; /* the take's clock itself (stream.h) */
    if (!(dt > 0.0))
        dt = 1.0 / (rate_hz > 0 ? rate_hz : 100.0);
    if (out->bvh && skc_bvh_begin(&x.bvh, out->bvh, fit, dt, fit->frames,
                                  out->bvh_scale > 0 ? out->bvh_scale : 100.0) != SKC_OK) {
        snprintf(err, errcap, "replay: cannot start the BVH");
        return SKC_ERR_IO;
    }
    if (out->residuals && skc_residual_header(out->residuals) != SKC_OK) {
        snprintf(err, errcap, "replay: cannot write the residual log");
        return SKC_ERR_IO;
    }
    skc_status fed = skc_replay_feed(&st, path, meta, err, errcap);
    if (fed != SKC_OK)
        return fed;
    out->bvh_frames = x.bvh.frames;
    out->bvh_held = x.bvh.held;
    if (x.failed) {
        snprintf(err, errcap, "replay: write error");
        return SKC_ERR_IO;
    }
    /* a resumed take's capture may hold frames the checkpoint did not count
    ** (and the other way round): the BVH has every frame the capture has */
    if (out->bvh && skc_bvh_finish(&x.bvh, out->bvh) != SKC_OK) {
        snprintf(err, errcap, "replay: %llu frames, %llu declared, and the BVH cannot be "
                              "corrected in place", (unsigned long long)x.bvh.frames,
                 (unsigned long long)fit->frames);
        return SKC_ERR_IO;
    }
    return SKC_OK;
}

/* ---- the look-back: slips found at the end of the take ------------------- */

/* Per joint (by child) and block of frames: the sums of its residual against
** the final fit, in the child's frame (0-2) and in the parent's (3-5). A
** longer take halves the resolution (blocks merge in pairs) rather than
** running out of room. */
#define LB_BLOCKS SKC_LOOKBACK_BLOCKS
#define LB_MIN_SIDE_S SKC_LOOKBACK_MIN_SIDE_S
#define LB_MIN_M SKC_LOOKBACK_MIN_M
#define LB_AGREE SKC_LOOKBACK_AGREE

static struct lookback {
    const struct skc_calib *fit;
    struct skc_calib *pass;
    double t0[LB_BLOCKS];
    float s[SKC_MAX_SENSORS][LB_BLOCKS][6];
    uint16_t n[SKC_MAX_SENSORS][LB_BLOCKS];
    int nb, per, in_cur;
    /* the refit: cut times of each joint, its segments' sums */
    int n_cuts[SKC_MAX_SENSORS];
    double cut[SKC_MAX_SENSORS][SKC_MAX_SLIPS];
    struct skc_pair seg[SKC_MAX_SENSORS][SKC_MAX_SLIPS + 1];
    struct skc_joint segfit[SKC_MAX_SENSORS][SKC_MAX_SLIPS + 1];
    /* the shift: segment k's residuals against segment k + 1's fit (the one
    ** after the cut), in the child's and the parent's frame */
    double dsum[SKC_MAX_SENSORS][SKC_MAX_SLIPS][6];
    double dn[SKC_MAX_SENSORS][SKC_MAX_SLIPS];
    int refit; /* 0: the residual blocks, 1: the segments' sums, 2: the shifts */
} lb;

static void lb_compact(void)
{
    int half = lb.nb / 2;
    for (int b = 0; b < half; b++) {
        lb.t0[b] = lb.t0[2 * b];
        for (int i = 0; i < lb.fit->n; i++) {
            for (int a = 0; a < 6; a++)
                lb.s[i][b][a] = lb.s[i][2 * b][a] + lb.s[i][2 * b + 1][a];
            lb.n[i][b] = (uint16_t)(lb.n[i][2 * b] + lb.n[i][2 * b + 1]);
        }
    }
    lb.nb = half;
    lb.per *= 2;
}

static void lb_frame(void *p, const struct skc_frame *f)
{
    (void)p;
    const struct skc_calib *fit = lb.fit;
    uint64_t pr = lb.pass->last_present;
    const struct skc_pose *pose = lb.pass->last;
    if (!pr)
        return;
    if (lb.refit) {
        for (int i = 0; i < fit->n; i++) {
            int q = fit->tree.parent[i];
            if (q < 0 || !lb.n_cuts[i] || !(pr >> i & 1u) || !(pr >> q & 1u))
                continue;
            int k = 0;
            while (k < lb.n_cuts[i] && lb.cut[i][k] <= f->time_s)
                k++;
            if (lb.refit == 1) {
                skc_pair_add(&lb.seg[i][k], &pose[i], &pose[q]);
                continue;
            }
            if (k == lb.n_cuts[i] || lb.segfit[i][k + 1].type == SKC_JOINT_UNDETERMINED)
                continue;
            double e[3];
            (void)skc_joint_residual(&lb.segfit[i][k + 1], &pose[i], &pose[q], e);
            for (int a = 0; a < 3; a++)
                for (int r = 0; r < 3; r++) {
                    lb.dsum[i][k][a] += pose[i].R[3 * r + a] * e[r];
                    lb.dsum[i][k][3 + a] += pose[q].R[3 * r + a] * e[r];
                }
            lb.dn[i][k]++;
        }
        return;
    }
    if (lb.nb == 0 || lb.in_cur == lb.per) {
        if (lb.nb == LB_BLOCKS)
            lb_compact();
        lb.t0[lb.nb] = f->time_s;
        for (int i = 0; i < fit->n; i++) {
            memset(lb.s[i][lb.nb], 0, sizeof lb.s[i][lb.nb]);
            lb.n[i][lb.nb] = 0;
        }
        lb.nb++;
        lb.in_cur = 0;
    }
    int b = lb.nb - 1;
    lb.in_cur++;
    for (int i = 0; i < fit->n; i++) {
        int q = fit->tree.parent[i];
        if (q < 0 || !(pr >> i & 1u) || !(pr >> q & 1u) ||
            fit->joint[i].type == SKC_JOINT_UNDETERMINED)
            continue;
        double e[3];
        (void)skc_joint_residual(&fit->joint[i], &pose[i], &pose[q], e);
        for (int a = 0; a < 3; a++) {
            double ec = 0, ep = 0;
            for (int r = 0; r < 3; r++) {
                ec += pose[i].R[3 * r + a] * e[r];
                ep += pose[q].R[3 * r + a] * e[r];
            }
            lb.s[i][b][a] += (float)ec;
            lb.s[i][b][3 + a] += (float)ep;
        }
        lb.n[i][b]++;
    }
}

/* The step of the joint points of body s as joint i sees it over blocks
** [lo, hi): x = -R_s^T e where s is the child, +R_s^T e where it is the parent
** (slip.h), summed into sum[3], frames into *n. */
static void lb_sum(int s, int i, int lo, int hi, double sum[3], double *n)
{
    int off = i == s ? 0 : 3;
    double sg = i == s ? -1.0 : 1.0;
    sum[0] = sum[1] = sum[2] = 0;
    *n = 0;
    for (int b = lo; b < hi; b++) {
        for (int a = 0; a < 3; a++)
            sum[a] += sg * (double)lb.s[i][b][off + a];
        *n += lb.n[i][b];
    }
}

struct lb_cand {
    int sensor, block;
    double score, D[3];
    int joints[SKC_SLIP_SEG_MAX], n_joints;
};

/* The joints of body s with residuals in blocks [lo, hi), into c. */
static void lb_joints(int s, int lo, int hi, struct lb_cand *c)
{
    const struct skc_calib *fit = lb.fit;
    memset(c, 0, sizeof *c);
    c->sensor = s;
    for (int i = 0; i < fit->n; i++) {
        int q = fit->tree.parent[i];
        if (q < 0 || (i != s && q != s) || c->n_joints == SKC_SLIP_SEG_MAX)
            continue;
        double sum[3], n;
        lb_sum(s, i, lo, hi, sum, &n);
        if (n > 0)
            c->joints[c->n_joints++] = i;
    }
}

/* The step at block bb of [lo, hi) of c's joints (step[k], weights w[k]) and
** their weighted mean c->D; |D|^2, 0 when no joint has both sides. */
static double lb_step(int lo, int bb, int hi, struct lb_cand *c, double step[][3], double *w)
{
    double wsum = 0, d2 = 0;
    c->D[0] = c->D[1] = c->D[2] = 0;
    for (int k = 0; k < c->n_joints; k++) {
        double s1[3], n1, s2[3], n2;
        lb_sum(c->sensor, c->joints[k], lo, bb, s1, &n1);
        lb_sum(c->sensor, c->joints[k], bb, hi, s2, &n2);
        w[k] = n1 > 0 && n2 > 0 ? n1 * n2 / (n1 + n2) : 0;
        for (int a = 0; a < 3; a++) {
            step[k][a] = w[k] > 0 ? s2[a] / n2 - s1[a] / n1 : 0;
            c->D[a] += w[k] * step[k][a];
        }
        wsum += w[k];
    }
    if (wsum <= 0)
        return 0;
    for (int a = 0; a < 3; a++) {
        c->D[a] /= wsum;
        d2 += c->D[a] * c->D[a];
    }
    return d2;
}

/* Whether the mean of x over blocks [lo, hi) less ref lies along D by at
** least LB_AGREE of |D|, stacked over the joints of the candidate. */
static int lb_holds(const struct lb_cand *c, int lo, int hi, const double ref[3], double sgn)
{
    double sum[3] = {0, 0, 0}, n = 0, d2 = 0;
    for (int k = 0; k < c->n_joints; k++) {
        double s[3], m;
        lb_sum(c->sensor, c->joints[k], lo, hi, s, &m);
        for (int a = 0; a < 3; a++)
            sum[a] += s[a];
        n += m;
    }
    if (n <= 0)
        return 1;
    double along = 0;
    for (int a = 0; a < 3; a++) {
        along += sgn * (sum[a] / n - ref[a]) * c->D[a];
        d2 += c->D[a] * c->D[a];
    }
    return along >= LB_AGREE * d2;
}

/* The best single step of sensor s's joints over blocks [lo, hi): the split
** that most reduces their residual sum of squares. 1 with *c filled when it
** is a slip (large enough, the same on every joint, persistent on both
** sides), else 0. */
static int lb_best(int s, int lo, int hi, double min_side_blocks, struct lb_cand *c)
{
    double tot[SKC_SLIP_SEG_MAX][3], ntot[SKC_SLIP_SEG_MAX];
    lb_joints(s, lo, hi, c);
    if (!c->n_joints)
        return 0;
    for (int k = 0; k < c->n_joints; k++)
        lb_sum(s, c->joints[k], lo, hi, tot[k], &ntot[k]);
    double run[SKC_SLIP_SEG_MAX][3] = {{0}}, nrun[SKC_SLIP_SEG_MAX] = {0};
    double best = 0;
    int bb = -1;
    for (int b = lo; b < hi - 1; b++) {
        double gain = 0;
        for (int k = 0; k < c->n_joints; k++) {
            int i = c->joints[k], off = i == s ? 0 : 3;
            double sg = i == s ? -1.0 : 1.0;
            for (int a = 0; a < 3; a++)
                run[k][a] += sg * (double)lb.s[i][b][off + a];
            nrun[k] += lb.n[i][b];
            double n1 = nrun[k], n2 = ntot[k] - n1;
            if (n1 <= 0 || n2 <= 0)
                continue;
            for (int a = 0; a < 3; a++) {
                double d = (tot[k][a] - run[k][a]) / n2 - run[k][a] / n1;
                gain += n1 * n2 / ntot[k] * d * d;
            }
        }
        if (b + 1 - lo >= min_side_blocks && hi - b - 1 >= min_side_blocks && gain > best)
            best = gain, bb = b + 1;
    }
    if (bb < 0)
        return 0;
    double step[SKC_SLIP_SEG_MAX][3], w[SKC_SLIP_SEG_MAX];
    double d2 = lb_step(lo, bb, hi, c, step, w);
    if (d2 < LB_MIN_M * LB_MIN_M)
        return 0;
    for (int k = 0; k < c->n_joints; k++) {
        double e2 = 0;
        for (int a = 0; a < 3; a++)
            e2 += (step[k][a] - c->D[a]) * (step[k][a] - c->D[a]);
        if (w[k] > 0 && e2 > LB_AGREE * LB_AGREE * d2)
            return 0; /* not the same on every joint: not this body */
    }
    /* persistent: every quarter of each side sits on its own level */
    double before[3] = {0, 0, 0}, after[3] = {0, 0, 0}, nb_ = 0, na_ = 0;
    for (int k = 0; k < c->n_joints; k++) {
        double s1[3], n1, s2[3], n2;
        lb_sum(s, c->joints[k], lo, bb, s1, &n1);
        lb_sum(s, c->joints[k], bb, hi, s2, &n2);
        for (int a = 0; a < 3; a++)
            before[a] += s1[a], after[a] += s2[a];
        nb_ += n1, na_ += n2;
    }
    for (int a = 0; a < 3; a++)
        before[a] /= nb_, after[a] /= na_;
    for (int q = 0; q < 4; q++) {
        int a0 = bb + (hi - bb) * q / 4, a1 = bb + (hi - bb) * (q + 1) / 4;
        int b0 = lo + (bb - lo) * q / 4, b1 = lo + (bb - lo) * (q + 1) / 4;
        if (!lb_holds(c, a0, a1, before, 1.0) || !lb_holds(c, b0, b1, after, -1.0))
            return 0;
    }
    c->block = bb;
    c->score = sqrt(d2) * sqrt((double)c->n_joints);
    return 1;
}

/* Whether candidates a and b share a joint. */
static int lb_share(const struct lb_cand *a, const struct lb_cand *b)
{
    for (int i = 0; i < a->n_joints; i++)
        for (int k = 0; k < b->n_joints; k++)
            if (a->joints[i] == b->joints[k])
                return 1;
    return 0;
}

/* Binary segmentation: the strongest slip in blocks [lo, hi), then each side.
** The body that slipped shows the step on all its joints, a neighbour on the
** one they share: the best must beat every neighbour's claim at the same
** time by LB_NAME, or the sensor cannot be named and nothing is reported
** there. Two sensors with one joint between them never can be: either may
** have moved, and a posture-dependent error (field distortion, skin) steps
** alike when a hinge is held at two angles. */
#define LB_NAME SKC_LOOKBACK_NAME
static void lb_search(int lo, int hi, double min_side, struct lb_cand *found, int *n_found)
{
    struct lb_cand cand[SKC_MAX_SENSORS];
    int nc = 0, best = -1;
    for (int s = 0; s < lb.fit->n; s++)
        if (lb_best(s, lo, hi, min_side, &cand[nc])) {
            if (best < 0 || cand[nc].score > cand[best].score)
                best = nc;
            nc++;
        }
    if (best < 0 || *n_found >= SKC_MAX_SLIPS)
        return;
    const struct lb_cand *c = &cand[best];
    int named = 1;
    for (int o = 0; o < lb.fit->n; o++) {
        struct lb_cand other;
        double step[SKC_SLIP_SEG_MAX][3], w[SKC_SLIP_SEG_MAX];
        if (o == c->sensor)
            continue;
        lb_joints(o, lo, hi, &other);
        if (!lb_share(c, &other))
            continue;
        double d2 = lb_step(lo, c->block, hi, &other, step, w);
        if (c->score < LB_NAME * sqrt(d2) * sqrt((double)other.n_joints) ||
            (c->n_joints == 1 && other.n_joints == 1))
            named = 0;
    }
    /* a slip the live watch found is already split there: only its sides
    ** are looked at again */
    for (int e = 0; e < lb.fit->slip.n_events; e++) {
        const struct skc_slip_event *ev = &lb.fit->slip.ev[e];
        if (ev->sensor == c->sensor && fabs(ev->time_s - lb.t0[c->block]) < LB_MIN_SIDE_S)
            named = 0;
    }
    if (named)
        found[(*n_found)++] = *c;
    int at = c->block;
    lb_search(lo, at, min_side, found, n_found);
    lb_search(at, hi, min_side, found, n_found);
}

static int lb_pass(const char *path, const struct skc_capture_meta *meta, const char *format,
                   const struct skc_driver_opts *opts, const char *const *names, int n_names,
                   double rate_hz, char *err, size_t errcap)
{
    static struct skc_calib pass;
    static struct skc_stream st;
    const struct skc_calib *fit = lb.fit;
    skc_calib_init(&pass, SKC_HIER_GIVEN);
    pass.slip.enabled = 0;
    for (int i = 0; i < fit->n; i++) {
        int idx;
        if (skc_calib_sensor(&pass, fit->sensor[i].name, &idx) != SKC_OK || idx != i) {
            snprintf(err, errcap, "look-back: cannot name sensor %s", fit->sensor[i].name);
            return -1;
        }
    }
    for (int i = 0; i < fit->n; i++)
        if (skc_calib_set_parent(&pass, i, fit->tree.parent[i]) != SKC_OK) {
            snprintf(err, errcap, "look-back: the fitted tree");
            return -1;
        }
    if (skc_stream_init(&st, &pass, format, opts, names, n_names, rate_hz) != SKC_OK) {
        snprintf(err, errcap, "look-back: format %s", format);
        return -1;
    }
    lb.pass = &pass;
    st.on_frame = lb_frame;
    st.ctx = NULL;
    return skc_replay_feed(&st, path, meta, err, errcap);
}

static void lb_segment(const struct skc_pair *pr, int child, int parent,
                       struct skc_slip_segment *sg, struct skc_joint *j)
{
    if (skc_joint_solve(pr, j) != SKC_OK) {
        memset(j, 0, sizeof *j);
        j->type = SKC_JOINT_UNDETERMINED;
        j->rms_m = (double)NAN;
        j->sigma_m = (double)INFINITY;
    }
    if (!sg)
        return;
    sg->child = child;
    sg->parent = parent;
    sg->type = j->type;
    memcpy(sg->c, j->c, sizeof sg->c);
    memcpy(sg->l, j->l, sizeof sg->l);
    sg->rms_m = j->rms_m;
    sg->sigma_m = j->sigma_m;
    sg->frames = pr->n;
}

static int cmp_cand(const void *a, const void *b)
{
    const struct lb_cand *x = a, *y = b;
    return (x->block > y->block) - (x->block < y->block);
}

int skc_replay_lookback(const char *path, const struct skc_capture_meta *meta,
                        const char *format, const struct skc_driver_opts *opts,
                        const char *const *names, int n_names, double rate_hz,
                        struct skc_calib *fit, char *err, size_t errcap)
{
    if (!fit->solved)
        return 0;
    memset(&lb, 0, sizeof lb);
    lb.fit = fit;
    lb.per = 1;
    if (lb_pass(path, meta, format, opts, names, n_names, rate_hz, err, errcap) != 0)
        return -1;
    if (lb.nb < 2)
        return 0;
    double span = lb.t0[lb.nb - 1] - lb.t0[0];
    double min_side = span > 0 ? LB_MIN_SIDE_S * (double)(lb.nb - 1) / span : (double)lb.nb;
    static struct lb_cand found[SKC_MAX_SLIPS];
    int n_found = 0;
    lb_search(0, lb.nb, min_side, found, &n_found);
    if (!n_found)
        return 0;
    qsort(found, (size_t)n_found, sizeof found[0], cmp_cand);
    /* the joints cut where either of their sensors slipped */
    for (int e = 0; e < n_found; e++) {
        double t = lb.t0[found[e].block];
        for (int k = 0; k < found[e].n_joints; k++) {
            int i = found[e].joints[k];
            if (lb.n_cuts[i] < SKC_MAX_SLIPS)
                lb.cut[i][lb.n_cuts[i]++] = t;
        }
    }
    /* a joint cut here that the live watch restarted keeps that cut too: its
    ** last segment starts after both */
    for (int e = 0; e < fit->slip.n_events; e++) {
        const struct skc_slip_event *ev = &fit->slip.ev[e];
        for (int k = 0; k < ev->n_joints; k++) {
            int i = ev->joint[k];
            if (lb.n_cuts[i] && lb.n_cuts[i] < SKC_MAX_SLIPS)
                lb.cut[i][lb.n_cuts[i]++] = ev->time_s;
        }
    }
    for (int i = 0; i < fit->n; i++) /* in time order: insertion sort */
        for (int a = 1; a < lb.n_cuts[i]; a++)
            for (int b = a; b > 0 && lb.cut[i][b - 1] > lb.cut[i][b]; b--) {
                double tmp = lb.cut[i][b];
                lb.cut[i][b] = lb.cut[i][b - 1];
                lb.cut[i][b - 1] = tmp;
            }
    for (int i = 0; i < SKC_MAX_SENSORS; i++)
        for (int k = 0; k <= SKC_MAX_SLIPS; k++)
            skc_pair_reset(&lb.seg[i][k]);
    memset(lb.dsum, 0, sizeof lb.dsum);
    memset(lb.dn, 0, sizeof lb.dn);
    lb.refit = 1;
    if (lb_pass(path, meta, format, opts, names, n_names, rate_hz, err, errcap) != 0)
        return -1;
    for (int i = 0; i < fit->n; i++)
        for (int k = 0; k <= lb.n_cuts[i]; k++)
            lb_segment(&lb.seg[i][k], i, fit->tree.parent[i], NULL, &lb.segfit[i][k]);
    lb.refit = 2;
    if (lb_pass(path, meta, format, opts, names, n_names, rate_hz, err, errcap) != 0)
        return -1;
    for (int e = 0; e < n_found; e++) {
        struct lb_cand *c = &found[e];
        /* the shift from the fit after the slip, which the segment before
        ** misses by exactly it (the fit of the whole take is biased by both:
        ** its residual steps are only where to cut) */
        double D[3] = {0, 0, 0}, n = 0, t = lb.t0[c->block];
        for (int k = 0; k < c->n_joints; k++) {
            int i = c->joints[k], seg = 0, off = i == c->sensor ? 0 : 3;
            double sg = i == c->sensor ? -1.0 : 1.0;
            while (seg < lb.n_cuts[i] && lb.cut[i][seg] < t)
                seg++;
            if (seg == lb.n_cuts[i] || !(lb.dn[i][seg] > 0))
                continue;
            for (int a = 0; a < 3; a++)
                D[a] -= sg * lb.dsum[i][seg][off + a];
            n += lb.dn[i][seg];
        }
        if (n > 0)
            for (int a = 0; a < 3; a++)
                c->D[a] = D[a] / n;
    }
    for (int e = 0; e < n_found; e++) {
        const struct lb_cand *c = &found[e];
        struct skc_slip_event ev;
        memset(&ev, 0, sizeof ev);
        ev.sensor = c->sensor;
        ev.time_s = lb.t0[c->block];
        ev.detect_s = ev.confirm_s = fit->last_time_s;
        ev.found_at_end = 1;
        ev.side_moved = 1;
        memcpy(ev.shift, c->D, sizeof ev.shift);
        ev.shift_m = sqrt(c->D[0] * c->D[0] + c->D[1] * c->D[1] + c->D[2] * c->D[2]);
        for (int k = 0; k < c->n_joints; k++) {
            int i = c->joints[k], seg = 0;
            while (seg < lb.n_cuts[i] && lb.cut[i][seg] < ev.time_s)
                seg++;
            struct skc_joint j;
            ev.joint[k] = i;
            lb_segment(&lb.seg[i][seg], i, fit->tree.parent[i], &ev.before[k], &j);
        }
        ev.n_joints = c->n_joints;
        if (fit->slip.n_events < SKC_MAX_SLIPS)
            fit->slip.ev[fit->slip.n_events++] = ev;
        fit->slip.events++;
    }
    /* each cut joint is what it fitted after its last cut */
    for (int i = 0; i < fit->n; i++)
        if (lb.n_cuts[i])
            lb_segment(&lb.seg[i][lb.n_cuts[i]], i, fit->tree.parent[i], NULL, &fit->joint[i]);
    return n_found;
}
