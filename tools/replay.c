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

enum skc_replay_meta_status skc_replay_meta(const char *path, struct skc_capture_meta *m,
                                            char *err, size_t errcap)
{
    static char text[8192];
    char meta[4200];
    size_t len;
    memset(m, 0, sizeof *m);
    snprintf(meta, sizeof meta, "%s.meta", path);
    FILE *f = fopen(meta, "rb");
    if (!f)
        return SKC_META_NONE;
    fclose(f);
    if (skc_cli_slurp(meta, text, sizeof text, &len) != 0 ||
        skc_capture_meta_parse(text, len, m) != SKC_OK) {
        snprintf(err, errcap, "%s: not a capture description", meta);
        memset(m, 0, sizeof *m);
        return SKC_META_BAD;
    }
    return SKC_META_READ;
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
            skc_stream_gap(s, meta->gap_frames[next]); /* as the live clock counted it */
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
    pass.joints_from = fit; /* hemispheres after a break: as the fit has them */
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

/* A step of sensor's joints: a slip at block (end < 0) or a transient over
** blocks [block, end); live >= 0: the live slip fit->slip.ev[live] located. */
struct lb_cand {
    int sensor, block, end, live;
    double score, D[3];
    int joints[SKC_SLIP_SEG_MAX], n_joints;
};

static struct lookback {
    const struct skc_calib *fit;
    struct skc_calib *pass;
    double t0[SKC_LOOKBACK_BLOCKS];
    float s[SKC_MAX_SENSORS][SKC_LOOKBACK_BLOCKS][6];
    uint16_t n[SKC_MAX_SENSORS][SKC_LOOKBACK_BLOCKS];
    int nb, per, in_cur;
    /* the refit: cut times of each joint, the windows left out of its sums
    ** (transients: [out0, out1), found step out_of), its segments' sums */
    int n_cuts[SKC_MAX_SENSORS];
    double cut[SKC_MAX_SENSORS][SKC_MAX_SLIPS];
    int n_out[SKC_MAX_SENSORS];
    double out0[SKC_MAX_SENSORS][SKC_MAX_SLIPS], out1[SKC_MAX_SENSORS][SKC_MAX_SLIPS];
    int out_of[SKC_MAX_SENSORS][SKC_MAX_SLIPS];
    struct skc_pair seg[SKC_MAX_SENSORS][SKC_MAX_SLIPS + 1];
    struct skc_joint segfit[SKC_MAX_SENSORS][SKC_MAX_SLIPS + 1];
    /* the shift: segment k's residuals against segment k + 1's fit (the one
    ** after the cut), in the child's and the parent's frame; a transient's
    ** frames against the fit of the segment around them, by step and joint */
    double dsum[SKC_MAX_SENSORS][SKC_MAX_SLIPS][6];
    double dn[SKC_MAX_SENSORS][SKC_MAX_SLIPS];
    double tsum[SKC_MAX_SLIPS][SKC_MAX_SENSORS][6];
    double tn[SKC_MAX_SLIPS][SKC_MAX_SENSORS];
    /* a joint the live watch restarted: its residual blocks against the fit
    ** after its located onset (the fit after the restart can rest on a few
    ** seconds of one posture) */
    int use_ref[SKC_MAX_SENSORS];
    struct skc_joint ref[SKC_MAX_SENSORS];
    int refit; /* 0: the residual blocks, 1: the segments' sums, 2: the shifts,
               ** 3: locating a live slip (struct locate) */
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

/* Locating a live slip of sensor s: the sums of its joints over
** [t_lo, t_hi) in bins, bin 0 before the window [w_lo, w_hi), bin nbins + 1
** after it; the time of each bin's first frame. */
static struct locate {
    int sensor, nj, joints[SKC_SLIP_SEG_MAX], nbins;
    double t_lo, t_hi, w_lo, w_hi;
    struct skc_pair bin[SKC_SLIP_SEG_MAX][SKC_LOOKBACK_LOCATE_BINS + 2];
    double first_s[SKC_LOOKBACK_LOCATE_BINS + 2];
} loc;

static void lb_locate_frame(uint64_t pr, const struct skc_pose *pose, double t)
{
    if (!(t >= loc.t_lo && t < loc.t_hi))
        return;
    int b = t < loc.w_lo ? 0
          : t >= loc.w_hi ? loc.nbins + 1
                          : 1 + (int)((t - loc.w_lo) / (loc.w_hi - loc.w_lo) * loc.nbins);
    if (b > loc.nbins)
        b = loc.nbins + 1;
    if (t < loc.first_s[b])
        loc.first_s[b] = t;
    for (int k = 0; k < loc.nj; k++) {
        int i = loc.joints[k], q = lb.fit->tree.parent[i];
        if (q >= 0 && (pr >> i & 1u) && (pr >> q & 1u))
            skc_pair_add(&loc.bin[k][b], &pose[i], &pose[q]);
    }
}

/* The refit passes: frame f into joint i's segment sums (1), or its residual
** against the segment after its cut / around its transient (2). */
static void lb_refit_frame(int i, int q, const struct skc_pose *pose, double time_s)
{
    int k = 0, o = 0;
    while (k < lb.n_cuts[i] && lb.cut[i][k] <= time_s)
        k++;
    while (o < lb.n_out[i] && !(lb.out0[i][o] <= time_s && time_s < lb.out1[i][o]))
        o++;
    int out = o < lb.n_out[i];
    if (lb.refit == 1) {
        if (!out)
            skc_pair_add(&lb.seg[i][k], &pose[i], &pose[q]);
        return;
    }
    const struct skc_joint *j = out ? &lb.segfit[i][k]
                                    : k < lb.n_cuts[i] ? &lb.segfit[i][k + 1] : NULL;
    if (!j || j->type == SKC_JOINT_UNDETERMINED)
        return;
    double *sum = out ? lb.tsum[lb.out_of[i][o]][i] : lb.dsum[i][k];
    double *cnt = out ? &lb.tn[lb.out_of[i][o]][i] : &lb.dn[i][k];
    double e[3];
    (void)skc_joint_residual(j, &pose[i], &pose[q], e);
    for (int a = 0; a < 3; a++)
        for (int r = 0; r < 3; r++) {
            sum[a] += pose[i].R[3 * r + a] * e[r];
            sum[3 + a] += pose[q].R[3 * r + a] * e[r];
        }
    (*cnt)++;
}

static void lb_frame(void *p, const struct skc_frame *f)
{
    (void)p;
    const struct skc_calib *fit = lb.fit;
    uint64_t pr = lb.pass->last_present;
    const struct skc_pose *pose = lb.pass->last;
    if (!pr)
        return;
    if (lb.refit == 3) {
        lb_locate_frame(pr, pose, f->time_s);
        return;
    }
    if (lb.refit) {
        for (int i = 0; i < fit->n; i++) {
            int q = fit->tree.parent[i];
            if (q >= 0 && (lb.n_cuts[i] || lb.n_out[i]) && (pr >> i & 1u) && (pr >> q & 1u))
                lb_refit_frame(i, q, pose, f->time_s);
        }
        return;
    }
    if (lb.nb == 0 || lb.in_cur == lb.per) {
        if (lb.nb == SKC_LOOKBACK_BLOCKS)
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
        const struct skc_joint *j = lb.use_ref[i] ? &lb.ref[i] : &fit->joint[i];
        if (q < 0 || !(pr >> i & 1u) || !(pr >> q & 1u) || j->type == SKC_JOINT_UNDETERMINED)
            continue;
        double e[3];
        (void)skc_joint_residual(j, &pose[i], &pose[q], e);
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

/* Joint i of body s inside blocks [a, b) and outside them in [lo, hi). */
static void lb_sides(int s, int i, int lo, int a, int b, int hi, double in[3], double *nin,
                     double out[3], double *nout)
{
    double t[3], m;
    lb_sum(s, i, a, b, in, nin);
    lb_sum(s, i, lo, a, out, nout);
    lb_sum(s, i, b, hi, t, &m);
    for (int x = 0; x < 3; x++)
        out[x] += t[x];
    *nout += m;
}

/* The joints of body s with residuals in blocks [lo, hi), into c. */
static void lb_joints(int s, int lo, int hi, struct lb_cand *c)
{
    const struct skc_calib *fit = lb.fit;
    memset(c, 0, sizeof *c);
    c->sensor = s;
    c->end = c->live = -1;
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

/* The step of c's joints inside blocks [a, b) against outside them in
** [lo, hi) (step[k], weights w[k]) and their weighted mean c->D; |D|^2, 0
** when no joint has both. A slip at a is b = hi. */
static double lb_step(int lo, int a, int b, int hi, struct lb_cand *c, double step[][3],
                      double *w)
{
    double wsum = 0, d2 = 0;
    c->D[0] = c->D[1] = c->D[2] = 0;
    for (int k = 0; k < c->n_joints; k++) {
        double s1[3], n1, s2[3], n2;
        lb_sides(c->sensor, c->joints[k], lo, a, b, hi, s2, &n2, s1, &n1);
        w[k] = n1 > 0 && n2 > 0 ? n1 * n2 / (n1 + n2) : 0;
        for (int x = 0; x < 3; x++) {
            step[k][x] = w[k] > 0 ? s2[x] / n2 - s1[x] / n1 : 0;
            c->D[x] += w[k] * step[k][x];
        }
        wsum += w[k];
    }
    if (wsum <= 0)
        return 0;
    for (int x = 0; x < 3; x++) {
        c->D[x] /= wsum;
        d2 += c->D[x] * c->D[x];
    }
    return d2;
}

/* The mean of x over blocks [lo, hi), stacked over c's joints, into m; the
** frames. */
static double lb_mean(const struct lb_cand *c, int lo, int hi, double m[3])
{
    double n = 0;
    m[0] = m[1] = m[2] = 0;
    for (int k = 0; k < c->n_joints; k++) {
        double s[3], nk;
        lb_sum(c->sensor, c->joints[k], lo, hi, s, &nk);
        for (int a = 0; a < 3; a++)
            m[a] += s[a];
        n += nk;
    }
    if (n > 0)
        for (int a = 0; a < 3; a++)
            m[a] /= n;
    return n;
}

/* Whether the mean of x over blocks [lo, hi) less ref lies along D by at
** least SKC_LOOKBACK_AGREE of |D|, stacked over the joints of the candidate. */
static int lb_holds(const struct lb_cand *c, int lo, int hi, const double ref[3], double sgn)
{
    double m[3], along = 0, d2 = 0;
    if (lb_mean(c, lo, hi, m) <= 0)
        return 1;
    for (int a = 0; a < 3; a++) {
        along += sgn * (m[a] - ref[a]) * c->D[a];
        d2 += c->D[a] * c->D[a];
    }
    return along >= SKC_LOOKBACK_AGREE * d2;
}

/* The split of blocks [lo, hi), at least min_side blocks each side, that
** most reduces the residual sum of squares of c's joints: the first block
** after it, or -1; its gain in *gain. */
static int lb_split(const struct lb_cand *c, int lo, int hi, double min_side, double *gain)
{
    int s = c->sensor;
    double tot[SKC_SLIP_SEG_MAX][3], ntot[SKC_SLIP_SEG_MAX];
    for (int k = 0; k < c->n_joints; k++)
        lb_sum(s, c->joints[k], lo, hi, tot[k], &ntot[k]);
    double run[SKC_SLIP_SEG_MAX][3] = {{0}}, nrun[SKC_SLIP_SEG_MAX] = {0};
    double best = 0;
    int bb = -1;
    for (int b = lo; b < hi - 1; b++) {
        double g = 0;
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
                g += n1 * n2 / ntot[k] * d * d;
            }
        }
        if (b + 1 - lo >= min_side && hi - b - 1 >= min_side && g > best)
            best = g, bb = b + 1;
    }
    *gain = best;
    return bb;
}

/* Whether the step of c over [a, b) against the rest of [lo, hi) is large
** enough and the same on every joint (c->D set). */
static int lb_agree(int lo, int a, int b, int hi, struct lb_cand *c)
{
    double step[SKC_SLIP_SEG_MAX][3], w[SKC_SLIP_SEG_MAX];
    double d2 = lb_step(lo, a, b, hi, c, step, w);
    if (d2 < SKC_LOOKBACK_MIN_M * SKC_LOOKBACK_MIN_M)
        return 0;
    for (int k = 0; k < c->n_joints; k++) {
        double e2 = 0;
        for (int x = 0; x < 3; x++)
            e2 += (step[k][x] - c->D[x]) * (step[k][x] - c->D[x]);
        if (w[k] > 0 && e2 > SKC_LOOKBACK_AGREE * SKC_LOOKBACK_AGREE * d2)
            return 0; /* not the same on every joint: not this body */
    }
    return 1;
}

/* Persistent: every quarter of [a, b) sits on the inside's level, every
** quarter of [lo, a) and of [b, hi) on the outside's (c->D from lb_agree). */
static int lb_persist(int lo, int a, int b, int hi, const struct lb_cand *c)
{
    double in[3] = {0, 0, 0}, out[3] = {0, 0, 0}, nin = 0, nout = 0;
    for (int k = 0; k < c->n_joints; k++) {
        double s1[3], n1, s2[3], n2;
        lb_sides(c->sensor, c->joints[k], lo, a, b, hi, s2, &n2, s1, &n1);
        for (int x = 0; x < 3; x++)
            in[x] += s2[x], out[x] += s1[x];
        nin += n2, nout += n1;
    }
    if (!(nin > 0) || !(nout > 0))
        return 0;
    for (int x = 0; x < 3; x++)
        in[x] /= nin, out[x] /= nout;
    for (int q = 0; q < 4; q++) {
        if (!lb_holds(c, a + (b - a) * q / 4, a + (b - a) * (q + 1) / 4, out, 1.0) ||
            !lb_holds(c, lo + (a - lo) * q / 4, lo + (a - lo) * (q + 1) / 4, in, -1.0) ||
            !lb_holds(c, b + (hi - b) * q / 4, b + (hi - b) * (q + 1) / 4, in, -1.0))
            return 0;
    }
    return 1;
}

/* The best step of sensor s's joints over blocks [lo, hi), into *c: a slip
** (the split that most reduces their residual sum of squares; large enough,
** the same on every joint, persistent on both sides) or, failing that, a
** transient (that split is one of its ends, the best split of the side
** holding it the other; the inside persistently off the outside, the level
** after within SKC_LOOKBACK_AGREE of |D| of the level before). 1 when found, else 0. */
static int lb_best(int s, int lo, int hi, double min_side, struct lb_cand *c)
{
    double g, g1, g2;
    lb_joints(s, lo, hi, c);
    if (!c->n_joints)
        return 0;
    int bb = lb_split(c, lo, hi, min_side, &g);
    if (bb < 0)
        return 0;
    if (lb_agree(lo, bb, hi, hi, c) && lb_persist(lo, bb, hi, hi, c)) {
        c->block = bb;
    } else {
        int b1 = lb_split(c, lo, bb, min_side, &g1), b2 = lb_split(c, bb, hi, min_side, &g2);
        int a = bb, b = b2;
        if (b1 >= 0 && (b2 < 0 || g1 >= g2))
            a = b1, b = bb;
        if (b < 0 || !lb_agree(lo, a, b, hi, c) || !lb_persist(lo, a, b, hi, c))
            return 0;
        double m0[3], m1[3], r2 = 0, d2 = 0;
        if (lb_mean(c, lo, a, m0) <= 0 || lb_mean(c, b, hi, m1) <= 0)
            return 0;
        for (int x = 0; x < 3; x++) {
            r2 += (m1[x] - m0[x]) * (m1[x] - m0[x]);
            d2 += c->D[x] * c->D[x];
        }
        if (r2 > SKC_LOOKBACK_AGREE * SKC_LOOKBACK_AGREE * d2)
            return 0; /* did not come back: two slips, each found on its own side */
        c->block = a;
        c->end = b;
    }
    double d2 = c->D[0] * c->D[0] + c->D[1] * c->D[1] + c->D[2] * c->D[2];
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

/* Binary segmentation: the strongest step in blocks [lo, hi), then each side
** (and a transient's inside). The body that slipped shows the step on all
** its joints, a neighbour on the one they share: the best must beat every
** neighbour's claim at the same time by SKC_LOOKBACK_NAME, or the sensor cannot be
** named and nothing is reported there. Two sensors with one joint between
** them never can be: either may have moved, and a posture-dependent error
** (field distortion, skin) steps alike when a joint is held at two angles:
** the two-sensor recordings in tests/data/real step by 4-17 mm so, with
** the step's direction held in one sensor's frame up to 1.9 times better
** than in the other's, while a simulated slip on such a take holds it no
** better (1.00: the joint is at rest most of the time). */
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
    struct lb_cand *c = &cand[best];
    int at = c->block, end = c->end >= 0 ? c->end : hi, report = 1;
    for (int o = 0; o < lb.fit->n; o++) {
        struct lb_cand other;
        double step[SKC_SLIP_SEG_MAX][3], w[SKC_SLIP_SEG_MAX];
        if (o == c->sensor)
            continue;
        lb_joints(o, lo, hi, &other);
        if (!lb_share(c, &other))
            continue;
        double d2 = lb_step(lo, at, end, hi, &other, step, w);
        if (c->score < SKC_LOOKBACK_NAME * sqrt(d2) * sqrt((double)other.n_joints) ||
            (c->n_joints == 1 && other.n_joints == 1))
            report = 0;
    }
    /* a slip the live watch found is already split there: only its sides
    ** are looked at again; and a joint it (or a slip found here) cut has no
    ** one fit over the take (its residuals step with posture about either
    ** placement), so a step that comes back there is not taken for a
    ** transient */
    for (int e = 0; e < lb.fit->slip.n_events; e++) {
        const struct skc_slip_event *ev = &lb.fit->slip.ev[e];
        for (int k = 0; k < ev->n_joints; k++)
            for (int m = 0; m < c->n_joints; m++)
                if (ev->joint[k] == c->joints[m] &&
                    (fabs(ev->time_s - lb.t0[at]) < SKC_LOOKBACK_MIN_SIDE_S || c->end >= 0))
                    report = 0;
    }
    for (int f = 0; f < *n_found; f++)
        if (c->end >= 0 && found[f].end < 0 && lb_share(c, &found[f]))
            report = 0;
    if (report)
        found[(*n_found)++] = *c;
    lb_search(lo, at, min_side, found, n_found);
    if (end < hi)
        lb_search(at, end, min_side, found, n_found);
    lb_search(end, hi, min_side, found, n_found);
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
    pass.joints_from = fit;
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

/* The residual sum of squares of joint k of the located sensor fitted with
** one centre pair over before + after and a step D of its joint point in
** the sensor's frame after (slip.h: c + D where it is the child, l + D
** where it is the parent): unknowns [c; l; D], normal equations from the two
** pairs' sums, solved by Cholesky with a ridge of 1e-9 per frame (a hinge's
** axis leaves them singular; the sum of squares does not depend on it).
** INFINITY when there are no frames on one side. */
static double lb_step_rss(const struct skc_pair *before, const struct skc_pair *after,
                          int child, double D[3])
{
    if (before->n < 1 || after->n < 1)
        return (double)INFINITY;
    double At[36], Aa[36], M[81], x[9], r[9];
    struct skc_pair tot = *before;
    skc_pair_merge(&tot, after);
    skc_pair_unpack(&tot, At);
    skc_pair_unpack(after, Aa);
    int o = child ? 0 : 3;
    for (int a = 0; a < 9; a++)
        for (int b = 0; b < 9; b++) {
            int ia = a < 6 ? a : o + a - 6, ib = b < 6 ? b : o + b - 6;
            M[9 * a + b] = a < 6 && b < 6 ? At[6 * a + b] : Aa[6 * ia + ib];
        }
    for (int a = 0; a < 9; a++) {
        r[a] = a < 6 ? tot.b[a] : after->b[o + a - 6];
        M[10 * a] += 1e-9 * (double)tot.n;
    }
    for (int a = 0; a < 9; a++) { /* M = L L^T in place (lower) */
        for (int b = 0; b <= a; b++) {
            double v = M[9 * a + b];
            for (int k = 0; k < b; k++)
                v -= M[9 * a + k] * M[9 * b + k];
            if (a == b) {
                if (!(v > 0))
                    return (double)INFINITY;
                M[9 * a + a] = sqrt(v);
            } else
                M[9 * a + b] = v / M[9 * b + b];
        }
    }
    for (int a = 0; a < 9; a++) { /* L y = r */
        double v = r[a];
        for (int k = 0; k < a; k++)
            v -= M[9 * a + k] * x[k];
        x[a] = v / M[9 * a + a];
    }
    double fit = 0; /* b^T M^-1 b = |y|^2 */
    for (int a = 0; a < 9; a++)
        fit += x[a] * x[a];
    for (int a = 8; a >= 6; a--) { /* L^T x = y, down to D */
        double v = x[a];
        for (int k = a + 1; k < 9; k++)
            v -= M[9 * k + a] * x[k];
        x[a] = v / M[9 * a + a];
    }
    memcpy(D, x + 6, 3 * sizeof *D);
    return tot.dd - fit;
}

/* One locating pass over [t_lo, t_hi), the window [w_lo, w_hi) in bins; the
** split (the first frame of the bin after it, no later than latest) where
** the step model (lb_step_rss) fits the sensor's joints best, or NAN; the
** fits after it into after[], the step's D into D (the joints' mean, by
** their information: frames each side over their misfit). Each joint weighs by its own level of misfit
** (the profile likelihood of Gaussian residuals, sum of n log RSS): a joint
** the ball model fits poorly (a shoulder with its girdle) would otherwise
** swamp the step on a joint that fits well. */
static double lb_locate_pass(const char *path, const struct skc_capture_meta *meta,
                             const char *format, const struct skc_driver_opts *opts,
                             const char *const *names, int n_names, double rate_hz,
                             double latest, struct skc_joint *after, double D[3], char *err,
                             size_t errcap, int *failed)
{
    for (int k = 0; k < loc.nj; k++)
        for (int b = 0; b < loc.nbins + 2; b++)
            skc_pair_reset(&loc.bin[k][b]);
    for (int b = 0; b < loc.nbins + 2; b++)
        loc.first_s[b] = (double)INFINITY;
    lb.refit = 3;
    *failed = lb_pass(path, meta, format, opts, names, n_names, rate_hz, err, errcap) != 0;
    lb.refit = 0;
    if (*failed)
        return (double)NAN;
    static struct skc_pair before[SKC_SLIP_SEG_MAX], total[SKC_SLIP_SEG_MAX];
    for (int k = 0; k < loc.nj; k++) {
        skc_pair_reset(&total[k]);
        for (int b = 0; b < loc.nbins + 2; b++)
            skc_pair_merge(&total[k], &loc.bin[k][b]);
        before[k] = loc.bin[k][0];
    }
    double best = (double)INFINITY, at = (double)NAN;
    for (int m = 1; m < loc.nbins + 2; m++) {
        if (m > 1)
            for (int k = 0; k < loc.nj; k++)
                skc_pair_merge(&before[k], &loc.bin[k][m - 1]);
        if (!isfinite(loc.first_s[m]) || loc.first_s[m] > latest)
            continue;
        double rss = 0, Dk[SKC_SLIP_SEG_MAX][3], var[SKC_SLIP_SEG_MAX];
        for (int k = 0; k < loc.nj; k++) {
            struct skc_pair rest = total[k];
            skc_pair_sub(&rest, &before[k]);
            double r = lb_step_rss(&before[k], &rest, loc.joints[k] == loc.sensor, Dk[k]);
            double floor = 1e-12 * (double)total[k].n; /* exact data */
            rss += (double)total[k].n * log(r > floor ? r : floor);
            var[k] = (r > floor ? r : floor) / (double)total[k].n;
        }
        if (rss < best) {
            double wsum = 0;
            best = rss;
            at = loc.first_s[m];
            D[0] = D[1] = D[2] = 0;
            for (int k = 0; k < loc.nj; k++) {
                struct skc_pair rest = total[k];
                skc_pair_sub(&rest, &before[k]);
                double w = (double)before[k].n * (double)rest.n / (double)total[k].n / var[k];
                for (int a = 0; a < 3 && w > 0; a++)
                    D[a] += w * Dk[k][a];
                wsum += w;
                lb_segment(&rest, loc.joints[k], lb.fit->tree.parent[loc.joints[k]], NULL,
                           &after[k]);
            }
            for (int a = 0; a < 3 && wsum > 0; a++)
                D[a] /= wsum;
        }
    }
    return at;
}

/* A live slip is dated when the watch sees it, which can be long after it
** happened (the watch not yet armed, the shift growing): its onset is where
** the step model fits its joints best between the sensor's live slips
** before and after it (a pass in coarse bins, then one frame by frame
** around the best), no later than its detection; its shift that model's D
** (one centre pair for the whole span: a segment's own fit can rest on one
** posture, a shoulder's on one axis). The live event is moved there; the
** located ones into moved (their joints are refitted with the look-back's). */
static int lb_relocate(const char *path, const struct skc_capture_meta *meta,
                       const char *format, const struct skc_driver_opts *opts,
                       const char *const *names, int n_names, double rate_hz,
                       struct skc_calib *fit, struct lb_cand *moved, char *err, size_t errcap)
{
    int n_moved = 0;
    for (int e = 0; e < fit->slip.n_events; e++) {
        struct skc_slip_event *ev = &fit->slip.ev[e];
        if (ev->found_at_end || ev->sensor < 0 || ev->n_joints <= 0)
            continue;
        double t_lo = fit->first_time_s, t_hi = (double)INFINITY;
        for (int o = 0; o < fit->slip.n_events; o++) {
            const struct skc_slip_event *x = &fit->slip.ev[o];
            if (o == e || x->found_at_end || x->sensor != ev->sensor)
                continue;
            if (x->time_s < ev->time_s && x->time_s > t_lo)
                t_lo = x->time_s;
            if (x->time_s > ev->time_s && x->time_s < t_hi)
                t_hi = x->time_s;
        }
        double latest = ev->detect_s < t_hi ? ev->detect_s : t_hi;
        static struct skc_joint after[SKC_SLIP_SEG_MAX];
        double D[3];
        int failed;
        loc.sensor = ev->sensor;
        loc.nj = ev->n_joints;
        memcpy(loc.joints, ev->joint, sizeof loc.joints);
        loc.t_lo = t_lo;
        loc.t_hi = t_hi;
        loc.w_lo = t_lo;
        loc.w_hi = latest + 1e-9;
        loc.nbins = SKC_LOOKBACK_LOCATE_BINS;
        double at = lb_locate_pass(path, meta, format, opts, names, n_names, rate_hz, latest,
                                   after, D, err, errcap, &failed);
        if (failed)
            return -1;
        if (isnan(at))
            continue;
        /* frame by frame: the coarse bins on either side of the best */
        double w = (loc.w_hi - loc.w_lo) / SKC_LOOKBACK_LOCATE_BINS;
        loc.w_lo = at - w > t_lo ? at - w : t_lo;
        loc.w_hi = at + w < latest + 1e-9 ? at + w : latest + 1e-9;
        double fine = lb_locate_pass(path, meta, format, opts, names, n_names, rate_hz, latest,
                                     after, D, err, errcap, &failed);
        if (failed)
            return -1;
        if (isnan(fine) || fine == ev->time_s)
            continue;
        ev->time_s = fine;
        struct lb_cand *c = &moved[n_moved++];
        memset(c, 0, sizeof *c);
        c->sensor = ev->sensor;
        c->end = -1;
        c->live = e;
        memcpy(c->D, D, sizeof c->D);
        c->n_joints = ev->n_joints;
        memcpy(c->joints, ev->joint, sizeof c->joints);
        if (isinf(t_hi))
            for (int k = 0; k < loc.nj; k++) {
                lb.use_ref[loc.joints[k]] = 1;
                lb.ref[loc.joints[k]] = after[k];
            }
    }
    return n_moved;
}

static int cmp_cand(const void *a, const void *b)
{
    const struct lb_cand *x = a, *y = b;
    return (x->block > y->block) - (x->block < y->block);
}

/* Step c's shift (sensor frame) from the refit: a slip's segment before
** against the fit after, which it misses by exactly the shift (the fit of
** the whole take is biased by both: its residual steps are only where to
** cut); a transient's frames against the fit around them. */
static void lb_shift(struct lb_cand *c, int e)
{
    double D[3] = {0, 0, 0}, n = 0, t = lb.t0[c->block];
    for (int k = 0; k < c->n_joints; k++) {
        int i = c->joints[k], seg = 0, off = i == c->sensor ? 0 : 3;
        double sg = i == c->sensor ? -1.0 : 1.0;
        if (c->end >= 0) {
            for (int a = 0; a < 3; a++)
                D[a] += sg * lb.tsum[e][i][off + a];
            n += lb.tn[e][i];
            continue;
        }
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

int skc_replay_lookback(const char *path, const struct skc_capture_meta *meta,
                        const char *format, const struct skc_driver_opts *opts,
                        const char *const *names, int n_names, double rate_hz,
                        struct skc_calib *fit, char *err, size_t errcap)
{
    if (!fit->solved)
        return 0;
    static struct lb_cand moved[SKC_MAX_SLIPS];
    memset(&lb, 0, sizeof lb);
    lb.fit = fit;
    lb.per = 1;
    int n_moved = lb_relocate(path, meta, format, opts, names, n_names, rate_hz, fit, moved,
                              err, errcap);
    if (n_moved < 0)
        return -1;
    if (lb_pass(path, meta, format, opts, names, n_names, rate_hz, err, errcap) != 0)
        return -1;
    if (lb.nb < 2)
        return 0;
    double span = lb.t0[lb.nb - 1] - lb.t0[0];
    double min_side =
        span > 0 ? SKC_LOOKBACK_MIN_SIDE_S * (double)(lb.nb - 1) / span : (double)lb.nb;
    static struct lb_cand found[SKC_MAX_SLIPS];
    int n_found = 0;
    lb_search(0, lb.nb, min_side, found, &n_found);
    if (!n_found && !n_moved)
        return 0;
    qsort(found, (size_t)n_found, sizeof found[0], cmp_cand);
    /* the joints cut where either of their sensors slipped, a transient's
    ** frames left out of their sums */
    int touched[SKC_MAX_SENSORS] = {0};
    for (int e = 0; e < n_found; e++) {
        double t = lb.t0[found[e].block];
        for (int k = 0; k < found[e].n_joints; k++) {
            int i = found[e].joints[k];
            touched[i] = 1;
            if (found[e].end >= 0 && lb.n_out[i] < SKC_MAX_SLIPS) {
                lb.out0[i][lb.n_out[i]] = t;
                lb.out1[i][lb.n_out[i]] = lb.t0[found[e].end];
                lb.out_of[i][lb.n_out[i]++] = e;
            } else if (found[e].end < 0 && lb.n_cuts[i] < SKC_MAX_SLIPS)
                lb.cut[i][lb.n_cuts[i]++] = t;
        }
    }
    for (int e = 0; e < n_moved; e++)
        for (int k = 0; k < moved[e].n_joints; k++)
            touched[moved[e].joints[k]] = 1;
    /* a joint refitted here keeps the cuts of the live watch's restarts
    ** (located): its last segment starts after all of them */
    for (int e = 0; e < fit->slip.n_events; e++) {
        const struct skc_slip_event *ev = &fit->slip.ev[e];
        for (int k = 0; k < ev->n_joints; k++) {
            int i = ev->joint[k];
            if (touched[i] && lb.n_cuts[i] < SKC_MAX_SLIPS)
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
    lb.refit = 1;
    if (lb_pass(path, meta, format, opts, names, n_names, rate_hz, err, errcap) != 0)
        return -1;
    for (int i = 0; i < fit->n; i++)
        for (int k = 0; k <= lb.n_cuts[i]; k++)
            lb_segment(&lb.seg[i][k], i, fit->tree.parent[i], NULL, &lb.segfit[i][k]);
    lb.refit = 2;
    if (lb_pass(path, meta, format, opts, names, n_names, rate_hz, err, errcap) != 0)
        return -1;
    for (int e = 0; e < n_found; e++)
        lb_shift(&found[e], e);
    /* each step's joints: the segment that ends at it (a transient: the one
    ** around it, which leaves it out) */
    for (int e = 0; e < n_found + n_moved; e++) {
        const struct lb_cand *c = e < n_found ? &found[e] : &moved[e - n_found];
        struct skc_slip_event ev;
        memset(&ev, 0, sizeof ev);
        if (c->live >= 0)
            ev = fit->slip.ev[c->live];
        else {
            ev.sensor = c->sensor;
            ev.time_s = lb.t0[c->block];
            ev.detect_s = ev.confirm_s = fit->last_time_s;
            ev.found_at_end = 1;
            ev.side_moved = 1;
            ev.transient = c->end >= 0;
            ev.end_s = c->end >= 0 ? lb.t0[c->end] : 0.0;
        }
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
        if (c->live >= 0)
            fit->slip.ev[c->live] = ev;
        else {
            if (fit->slip.n_events < SKC_MAX_SLIPS)
                fit->slip.ev[fit->slip.n_events++] = ev;
            fit->slip.events++;
        }
    }
    /* each refitted joint is what it fitted after its last cut */
    for (int i = 0; i < fit->n; i++)
        if (touched[i])
            lb_segment(&lb.seg[i][lb.n_cuts[i]], i, fit->tree.parent[i], NULL, &fit->joint[i]);
    return n_found + n_moved;
}
