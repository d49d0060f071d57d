/*
** calib.c: the streaming calibrator (include/skelcal/calib.h).
**
** Per frame: each present sample is validated (src/pose.c), then every pair
** of accepted sensors to accumulate is updated in O(1): all pairs of accepted sensors when the
** hierarchy is inferred, only (child, given parent) edges when it is given.
** Pair (i, j) is always stored with the lower index first; a joint whose
** child has the higher index reads it swapped (skc_pair_swap).
*/
#include "skelcal/calib.h"

#include <math.h>
#include <string.h>

#include "skelcal/hinge.h"
#include "skelcal/rot.h"

/* Pair updates: straight into the double sums, or through the float blocks
** of skelcal/pair_block.h (SKC_PAIR_FLOAT_BLOCK, for an FPU without double),
** which whatever reads or replaces c->pair folds in first (PAIRS_FOLD). */
#if SKC_PAIR_FLOAT_BLOCK
#define PAIRS_FRAME(c, ok) skc_pair_blocks_frame(&(c)->blocks, (c)->pair, (c)->n, ok, (c)->last)
#define PAIR_ADD(c, k, lo, hi) skc_pair_blocks_add(&(c)->blocks, k, lo, hi)
#define PAIRS_FOLD(c) skc_pair_blocks_flush(&(c)->blocks, (c)->pair, (c)->n)
#else
#define PAIRS_FRAME(c, ok) ((void)0)
#define PAIR_ADD(c, k, lo, hi) skc_pair_add(&(c)->pair[k], &(c)->last[lo], &(c)->last[hi])
#define PAIRS_FOLD(c) ((void)0)
#endif

void skc_calib_init(struct skc_calib *c, enum skc_hier_mode mode)
{
    memset(c, 0, sizeof *c);
    c->mode = mode;
    c->root_wanted = -1;
    for (int k = 0; k < SKC_MAX_PAIRS; k++)
        c->weight[k] = (double)INFINITY; /* not weighed: no edge */
    c->first_time_s = c->last_time_s = (double)NAN;
#if SKC_TREE_EVIDENCE
    c->block_t0 = (double)NAN; /* evidence[] zeroed: empty */
#endif
    for (int i = 0; i < SKC_MAX_SENSORS; i++)
        c->sensor[i].given_parent = -1;
    skc_slip_init(&c->slip);
    skc_outlier_init(&c->outlier);
}

/* The tree's parent of i as far as known now: given, or the last solve's. */
static int tree_parent(const struct skc_calib *c, int i)
{
    if (c->mode == SKC_HIER_GIVEN)
        return c->sensor[i].given_parent;
    return c->solved ? c->tree.parent[i] : -1;
}

/* A pair's sums were replaced or reset: its hierarchy evidence goes too. */
static void forget_evidence(struct skc_calib *c, int k)
{
#if SKC_TREE_EVIDENCE
    skc_tree_evidence_reset(&c->evidence[k]);
#else
    (void)c;
    (void)k;
#endif
}

/* INFER: once the open block holds SKC_TREE_BLOCK_S of take (or
** SKC_TREE_BLOCK_FRAMES frames when frames carry no time, or time went
** back), every pair's frames since its last block become one block of
** hierarchy evidence (tree.h). Called before the frame is accumulated. */
static void evidence_blocks(struct skc_calib *c, double time_s)
{
#if SKC_TREE_EVIDENCE
    int timed = isfinite(time_s) && isfinite(c->block_t0);
    if (c->block_frames > 0 &&
        (timed ? time_s - c->block_t0 >= SKC_TREE_BLOCK_S || time_s < c->block_t0
               : c->block_frames >= SKC_TREE_BLOCK_FRAMES)) {
        int np = c->n * (c->n - 1) / 2;
        PAIRS_FOLD(c);
        for (int k = 0; k < np; k++) {
            skc_tree_evidence_close(&c->evidence[k], &c->pair[k]);
            if (c->evidence[k].mark.n == c->pair[k].n) /* the block closed */
                c->evidence[k].mark_frame = c->frames - 1;
        }
        c->block_frames = 0;
    }
    if (c->block_frames++ == 0)
        c->block_t0 = time_s;
#else
    (void)c;
    (void)time_s;
#endif
}

/* A joint is watched for slips once its fit has been good, with the same
** parent, for SKC_SLIP_STABLE_SOLVES solves in a row. An inferred tree is
** provisional until every body has moved: while only the elbow has turned,
** forearm-chest fits as well as a real joint (at the elbow), and the
** shoulder's first motion would look like the forearm sensor slipping. So
** with the hierarchy inferred, the watch starts only once the calibration is
** complete: the tree settled (every pair has turned) and every joint of it
** known to SKC_DONE_SIGMA_M. */

int skc_calib_watched(const struct skc_calib *c, int child)
{
    return c->solved && c->tree.parent[child] >= 0 && c->stable[child] >= SKC_SLIP_STABLE_SOLVES &&
           (c->mode == SKC_HIER_GIVEN || c->complete);
}

/* Slip watch of the tree's joints for one frame (see include/skelcal/slip.h). */
static void watch_slips(struct skc_calib *c, uint64_t ok, double time_s)
{
    static const uint64_t one = 1;
    int flagged = 0, parent[SKC_MAX_SENSORS];
    uint64_t blocks = 0;
    for (int i = 0; i < c->n; i++) {
        int p = parent[i] = tree_parent(c, i);
        if (p < 0 || !(ok & one << i) || !(ok & one << p))
            continue;
        int watch = c->tree.parent[i] == p && skc_calib_watched(c, i);
        const struct skc_joint *j = watch ? &c->joint[i] : NULL;
        int r = skc_slip_observe(&c->slip, i, p, &c->last[i], &c->last[p], j, time_s);
        flagged |= r & SKC_SLIP_FLAG;
        blocks |= (r & SKC_SLIP_BLOCK) ? one << i : 0;
    }
    struct skc_slip_event ev;
    if (skc_slip_frame(&c->slip, c->n, parent, ok, c->last, blocks, flagged, time_s, &ev))
        skc_calib_restart(c, &ev);
}

void skc_calib_restart(struct skc_calib *c, struct skc_slip_event *ev)
{
    int b = ev->sensor, k = 0;
    PAIRS_FOLD(c);
    for (int i = 0; i < c->n; i++) {
        int p = tree_parent(c, i);
        if (p < 0 || (i != b && p != b))
            continue;
        /* the joint starts again from the frames since the onset ... */
        struct skc_pair since;
        skc_slip_since(&c->slip, i, ev->time_s, &since);
        if (k < SKC_SLIP_SEG_MAX) {
            /* ... and what it had fitted before ends at the onset: the sums
            ** less those frames, solved (the last solve also held up to the
            ** confirmation's seconds of slipped frames) */
            struct skc_slip_segment *seg = &ev->before[k];
            struct skc_pair before;
            struct skc_joint j;
            skc_calib_joint_pair(c, i, p, &before);
            skc_pair_sub(&before, &since);
            if (skc_joint_solve(&before, &j) != SKC_OK) {
                memset(&j, 0, sizeof j);
                j.type = SKC_JOINT_UNDETERMINED;
                j.rms_m = (double)NAN;
                j.sigma_m = (double)INFINITY;
            }
            ev->joint[k++] = i;
            seg->child = i;
            seg->parent = p;
            seg->type = j.type;
            memcpy(seg->c, j.c, sizeof seg->c);
            memcpy(seg->l, j.l, sizeof seg->l);
            seg->rms_m = j.rms_m;
            seg->sigma_m = j.sigma_m;
            seg->frames = before.n;
        }
        struct skc_pair *dst = &c->pair[skc_calib_pair_index(i, p)];
        if (i < p)
            *dst = since;
        else
            skc_pair_swap(&since, dst);
        forget_evidence(c, skc_calib_pair_index(i, p));
        skc_slip_forget(&c->slip, i);
        c->stable[i] = 0;
        if (c->solved) {
            memset(&c->joint[i], 0, sizeof c->joint[i]);
            c->joint[i].type = SKC_JOINT_UNDETERMINED;
            c->joint[i].why = "restarted after a slip";
            c->joint[i].sigma_m = (double)INFINITY;
            c->joint[i].rms_m = (double)NAN;
        }
    }
    ev->n_joints = k;
    /* In the inferred mode b's other pairs are left as they are: they are no
    ** joints, only the evidence against them, which the slip makes stronger. */
    if (c->slip.n_events < SKC_MAX_SLIPS)
        c->slip.ev[c->slip.n_events++] = *ev;
    c->slip.events++;
    c->slip.pending.active = 0;
}

int skc_calib_find(const struct skc_calib *c, const char *name)
{
    for (int i = 0; i < c->n; i++)
        if (strcmp(c->sensor[i].name, name) == 0)
            return i;
    return -1;
}

skc_status skc_calib_sensor(struct skc_calib *c, const char *name, int *index)
{
    size_t len = name ? strlen(name) : 0;
    if (len == 0 || len >= SKC_NAME_MAX || strpbrk(name, " ,\t\r\n\"\\") != NULL)
        return SKC_ERR_ARG;
    int i = skc_calib_find(c, name);
    if (i < 0) {
        if (c->n >= SKC_MAX_SENSORS)
            return SKC_ERR_FULL;
        i = c->n++;
        memcpy(c->sensor[i].name, name, len + 1);
        skc_pose_track_init(&c->sensor[i].track);
        c->solved = 0;
    }
    *index = i;
    return SKC_OK;
}

skc_status skc_calib_set_parent(struct skc_calib *c, int child, int parent)
{
    if (c->mode != SKC_HIER_GIVEN || c->frames > 0 || child < 0 || child >= c->n ||
        parent < -1 || parent >= c->n || parent == child)
        return SKC_ERR_ARG;
    c->sensor[child].given_parent = parent;
    return SKC_OK;
}

skc_status skc_calib_set_root(struct skc_calib *c, int root)
{
    if (root < -1 || root >= c->n)
        return SKC_ERR_ARG;
    c->root_wanted = root;
    return SKC_OK;
}

/* The samples of ok that the settled joints call corrupted records
** (skelcal/outlier.h), counted; their tracks are not committed (they stay
** as before them), so the next sample is judged against the body's real
** course. A
** joint judges as soon as its fit is good enough (skc_outlier_armed) and
** the solve before agreed with it (steady): with the hierarchy given, from
** the first solve that has it so; inferred, once the tree is complete and
** the joint has kept its parent for SKC_SLIP_STABLE_SOLVES solves (before,
** a joint may be no joint at all). sigma_m alone does not say the centre is
** known: a joint still until now (one body moved at a time) is first solved
** from a second of motion among minutes of rest, where the rotations' own
** noise biases the centre, which sigma_m, from the normal equations, does
** not see (on a clean take 2.2 mm, the centre 2-3 cm off; the next solves
** moved it there). */
static uint64_t outliers(struct skc_calib *c, uint64_t ok, uint64_t *settled_out)
{
    static const uint64_t one = 1;
    c->outlier.held_out = 0;
    *settled_out = 0;
    if (!c->solved || !(c->mode == SKC_HIER_GIVEN || c->complete))
        return 0;
    uint64_t settled = 0;
    for (int i = 0; i < c->n; i++)
        if (c->tree.parent[i] >= 0 && skc_outlier_armed(&c->joint[i]) &&
            (c->steady & one << i) &&
            (c->mode == SKC_HIER_GIVEN || c->stable[i] >= SKC_SLIP_STABLE_SOLVES))
            settled |= one << i;
    *settled_out = settled;
    uint64_t off = skc_outlier_frame(&c->outlier, c->n, c->tree.parent, c->joint, settled, ok,
                                     c->last);
    for (int i = 0; i < c->n; i++)
        if (off & one << i) {
            c->sensor[i].rejected++;
            c->rejected[SKC_POSE_OUTLIER]++;
        }
    return off;
}

/* Whether held frame h added pair (s, j) to the sums (as skc_calib_add_frame
** adds: the given edges, or every pair; not a joint held out of it). */
static int was_added(const struct skc_calib *c, const struct skc_outlier_held *h, int s, int j)
{
    static const uint64_t one = 1;
    if (j == s || !(h->ok & one << j) || !(h->ok & one << s))
        return 0;
    if (c->mode == SKC_HIER_GIVEN && c->sensor[s].given_parent != j &&
        c->sensor[j].given_parent != s)
        return 0;
    return !((h->held_out & one << s && h->parent[s] == j) ||
             (h->held_out & one << j && h->parent[j] == s));
}

/* Held frame h's contribution to pair (s, j) out of its sums, and out of its
** hierarchy evidence when its block has closed since (tree.h). */
static void sub_pair(struct skc_calib *c, const struct skc_outlier_held *h,
                     const struct skc_pose *pose, int s, int j)
{
    int lo = s < j ? s : j, hi = s < j ? j : s, k = skc_calib_pair_index(lo, hi);
    struct skc_pair x;
    skc_pair_reset(&x);
    skc_pair_add(&x, &pose[lo], &pose[hi]);
    skc_pair_sub(&c->pair[k], &x);
#if SKC_TREE_EVIDENCE
    if (c->mode == SKC_HIER_INFER && h->frame <= c->evidence[k].mark_frame)
        skc_tree_evidence_take_back(&c->evidence[k], &x);
#else
    (void)h;
#endif
}

/* The held frame h's samples of off are corrupted records: their
** contributions come out of the pairs they went into, and they are counted as
** refused; the joints of joints (not explained by them) come out of that
** frame's sums as a joint held out at the time would have. */
static void take_back(struct skc_calib *c, const struct skc_outlier_held *h, uint64_t off,
                      uint64_t joints)
{
    static const uint64_t one = 1;
    uint64_t gone = 0;
    struct skc_pose pose[SKC_MAX_SENSORS];
    skc_outlier_held_poses(h, c->n, pose);
    PAIRS_FOLD(c);
    for (int k = 0; k < c->n; k++) {
        int p = c->tree.parent[k];
        if ((joints & one << k) && p >= 0 && was_added(c, h, k, p)) {
            sub_pair(c, h, pose, k, p);
            c->outlier.late_joints++;
        }
    }
    for (int s = 0; s < c->n; s++) {
        if (!(off & one << s))
            continue;
        for (int j = 0; j < c->n; j++)
            if (!(gone & one << j) && was_added(c, h, s, j))
                sub_pair(c, h, pose, s, j);
        gone |= one << s;
        c->sensor[s].rejected++;
        c->rejected[SKC_POSE_OUTLIER]++;
        c->outlier.late++;
    }
}

/* Held frames whose sensors the settled joints can judge now are judged.
** The joints' rms still holds the corrupted records about to be taken back
** (a 10 cm one in 700 frames adds 4 mm^2 to a joint's 25): after a frame's
** take-back the rms of each joint is recomputed from the sums that are left,
** at the same centres, and the frames judged clean are judged again with it
** (up to three passes). */
static void recheck_held(struct skc_calib *c, uint64_t settled)
{
    struct skc_outlier *o = &c->outlier;
    o->n_late = 0;
    if (!settled)
        return;
    struct skc_joint jt[SKC_MAX_SENSORS];
    memcpy(jt, c->joint, sizeof jt);
    enum { WAIT, CLEAN, OUT } state[SKC_OUTLIER_HOLD];
    for (int k = 0; k < o->n_held; k++)
        state[k] = CLEAN;
    for (int pass = 0; pass < 3; pass++) {
        int took = 0;
        for (int k = 0; k < o->n_held; k++) {
            uint64_t off, joints;
            if (state[k] != CLEAN)
                continue;
            if (!skc_outlier_recheck(o, k, c->n, c->tree.parent, jt, settled, &off, &joints)) {
                state[k] = WAIT;
                continue;
            }
            if (!(off | joints))
                continue;
            state[k] = OUT;
            took = 1;
            take_back(c, &o->held[k], off, joints);
            if (o->n_late < SKC_OUTLIER_HOLD) {
                o->late_frame[o->n_late] = o->held[k].frame;
                o->late_sensors[o->n_late] = off;
                o->late_joint_mask[o->n_late++] = joints;
            }
        }
        if (!took)
            break;
        for (int i = 0; i < c->n; i++) {
            int p = c->tree.parent[i];
            if (p < 0 || jt[i].type == SKC_JOINT_UNDETERMINED)
                continue;
            struct skc_pair pr;
            double x[6];
            skc_calib_joint_pair(c, i, p, &pr);
            memcpy(x, jt[i].c, sizeof jt[i].c);
            memcpy(x + 3, jt[i].l, sizeof jt[i].l);
            if (pr.n > 0)
                jt[i].rms_m = sqrt(skc_pair_sse(&pr, x) / (double)pr.n);
        }
    }
    /* from the end: a release moves the last frame into the freed slot */
    for (int k = o->n_held - 1; k >= 0; k--)
        if (state[k] != WAIT)
            skc_outlier_release(o, k);
}

/* A frame just accumulated with samples its joints could not judge (not all
** settled) is held, to be judged once they can (skelcal/outlier.h). Before the
** first solve of an inferred tree no sensor has a joint yet: all are held.
** The tracks are still those before the frame (its samples are committed
** after): the ones to judge are copied for the store's score. */
static void hold(struct skc_calib *c, uint64_t ok, uint64_t settled)
{
    static const uint64_t one = 1;
    int parent[SKC_MAX_SENSORS];
    for (int i = 0; i < c->n; i++)
        parent[i] = tree_parent(c, i);
    uint64_t judge = ok & ~skc_outlier_judged(c->n, parent, settled, ok);
    if (c->mode == SKC_HIER_GIVEN || c->solved)
        judge &= skc_outlier_judged(c->n, parent, ~(uint64_t)0, ok);
    if (!judge)
        return;
    struct skc_pose_track before[SKC_MAX_SENSORS];
    for (int i = 0; i < c->n; i++)
        if (judge & one << i)
            before[i] = c->sensor[i].track;
    skc_outlier_hold(&c->outlier, c->frames, c->n, parent, c->solved ? c->joint : NULL, ok, judge,
                     c->outlier.held_out, c->last, before, c->last_time_s);
}

/* A sensor's first sample: t or -t? Its own track cannot tell (src/pose.c),
** the body can: a tracker reports a sensor beyond its hemisphere's plane
** mirrored through the transmitter, 2|t| from where it is, and so from the
** rest of the suit. The side whose median distance to the other sensors
** (their tracks where they have one, else as reported in this frame) is
** shorter by more than SKC_HEMI_BODY_MARGIN_M is where it is; mirrored only
** then, and never within SKC_HEMI_MIN_SEP_M / 2 of the transmitter. */
static double median_dist(double *d, int n)
{
    for (int a = 1; a < n; a++)
        for (int b = a; b > 0 && d[b - 1] > d[b]; b--) {
            double x = d[b];
            d[b] = d[b - 1];
            d[b - 1] = x;
        }
    return n % 2 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
}

static int first_mirrored(const struct skc_calib *c, const struct skc_frame *f, int i,
                          uint64_t accepted)
{
    static const uint64_t one = 1;
    const double *t = f->sample[i].t_m;
    if (!isfinite(t[0]) || !isfinite(t[1]) || !isfinite(t[2]) ||
        2.0 * sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) < SKC_HEMI_MIN_SEP_M)
        return 0;
    double da[SKC_MAX_SENSORS], dm[SKC_MAX_SENSORS];
    int m = 0;
    for (int j = 0; j < c->n; j++) {
        if (j == i)
            continue;
        const double *o = NULL;
        if (accepted & one << j) /* this frame's, not committed yet */
            o = c->last[j].t;
        else if (c->sensor[j].track.have)
            o = c->sensor[j].track.last_t;
        else if (f->present & one << j)
            o = f->sample[j].t_m;
        if (!o || !isfinite(o[0]) || !isfinite(o[1]) || !isfinite(o[2]))
            continue;
        double a = 0.0, b = 0.0;
        for (int k = 0; k < 3; k++) {
            a += (t[k] - o[k]) * (t[k] - o[k]);
            b += (t[k] + o[k]) * (t[k] + o[k]);
        }
        da[m] = sqrt(a);
        dm[m] = sqrt(b);
        m++;
    }
    if (m < 2)
        return 0;
    return median_dist(dm, m) + SKC_HEMI_BODY_MARGIN_M < median_dist(da, m);
}

void skc_calib_track_break(struct skc_calib *c)
{
    for (int i = 0; i < c->n; i++)
        skc_pose_track_init(&c->sensor[i].track);
    c->broken = 1;
}

/* After a break: which sensors of f are mirrored (*decided: those the fit
** tells, skc_calib_track_break). A joint's centre seen from the child,
** R_c c + s_c t_c, and from the parent, R_p l + s_p t_p, meet for the right
** signs s; the other sign of t_c misses by about 2 |t_c|. */
static uint64_t mirrored_by_joints(const struct skc_calib *c, const struct skc_frame *f,
                                   uint64_t *decided)
{
    static const uint64_t one = 1;
    const struct skc_calib *fit = c->joints_from ? c->joints_from : c;
    *decided = 0;
    if (!fit->solved || fit->n != c->n)
        return 0;
    const int *parent = fit->tree.parent;
    double R[SKC_MAX_SENSORS][9], q[4];
    int order[SKC_MAX_SENSORS], n = 0;
    uint64_t in = 0;
    for (int i = 0; i < c->n; i++)
        if (f->present & one << i)
            skc_sample_rotation(&f->sample[i], R[i], q);
    for (int pass = 0; pass < c->n && n < c->n; pass++) /* parents first */
        for (int i = 0; i < c->n; i++)
            if (!(in & one << i) && (parent[i] < 0 || (in & one << parent[i]))) {
                order[n++] = i;
                in |= one << i;
            }
    uint64_t mirrored = 0;
    for (int r = 0; r < c->n; r++) {
        if (parent[r] >= 0 || !(f->present & one << r))
            continue;
        double cost[2];
        uint64_t mir[2], dec[2], seen[2];
        for (int side = 0; side < 2; side++) {
            mir[side] = side ? one << r : 0;
            dec[side] = one << r;
            seen[side] = one << r; /* given a side, told or not */
            cost[side] = 0.0;
            for (int k = 0; k < n; k++) {
                int i = order[k], p = parent[i];
                const struct skc_joint *j = &fit->joint[i];
                if (p < 0 || !(seen[side] & one << p) || !(f->present & one << i) ||
                    j->type == SKC_JOINT_UNDETERMINED)
                    continue;
                double sp = (mir[side] >> p & 1u) ? -1.0 : 1.0, wp[3], wc[3];
                skc_mat3_apply(R[p], j->l, wp);
                skc_mat3_apply(R[i], j->c, wc);
                double e_as = 0.0, e_mir = 0.0;
                for (int a = 0; a < 3; a++) {
                    double at_parent = wp[a] + sp * f->sample[p].t_m[a];
                    double d1 = wc[a] + f->sample[i].t_m[a] - at_parent;
                    double d2 = wc[a] - f->sample[i].t_m[a] - at_parent;
                    e_as += d1 * d1;
                    e_mir += d2 * d2;
                }
                e_as = sqrt(e_as);
                e_mir = sqrt(e_mir);
                /* the nearer side carries the tree on; told only when the
                ** other misses clearly (near the transmitter both fit) */
                seen[side] |= one << i;
                if (e_mir < e_as)
                    mir[side] |= one << i;
                if (fabs(e_as - e_mir) >= SKC_HEMI_MIN_SEP_M)
                    dec[side] |= one << i;
                cost[side] += e_mir < e_as ? e_mir : e_as;
            }
        }
        /* the root's side: the one its tree fits better, clearly */
        if (seen[0] == one << r || fabs(cost[0] - cost[1]) < SKC_HEMI_MIN_SEP_M)
            continue;
        int side = cost[1] < cost[0];
        *decided |= dec[side];
        mirrored |= mir[side];
    }
    return mirrored;
}

skc_status skc_calib_add_frame(struct skc_calib *c, const struct skc_frame *f)
{
    static const uint64_t one = 1;
    if (c->n < SKC_MAX_SENSORS && (f->present >> c->n) != 0)
        return SKC_ERR_ARG;
    uint64_t ok = 0;
    uint64_t decided = 0, by_joints = 0;
    if (c->broken) {
        by_joints = mirrored_by_joints(c, f, &decided);
        c->broken = 0;
    }
    /* each sample checked against its track as it is, the track committed
    ** once the joints have accepted it too (outliers(), below) */
    struct skc_pose_accept acc[SKC_MAX_SENSORS];
    for (int i = 0; i < c->n; i++) {
        if (!(f->present & one << i))
            continue;
        struct skc_sensor *s = &c->sensor[i];
        struct skc_pose pose;
        enum skc_pose_reason why = SKC_POSE_NONFINITE;
        s->samples++;
        struct skc_sample first;
        const struct skc_sample *in = &f->sample[i];
        int mirrored = !s->track.have && ((decided >> i & 1u) ? (int)(by_joints >> i & 1u)
                                                              : first_mirrored(c, f, i, ok));
        if (mirrored) {
            first = *in;
            for (int a = 0; a < 3; a++)
                first.t_m[a] = -first.t_m[a];
            in = &first;
        }
        enum skc_pose_verdict v = skc_pose_judge(&s->track, in, &pose, &why, &acc[i]);
        if (mirrored && v == SKC_POSE_ACCEPT) {
            v = acc[i].verdict = SKC_POSE_CORRECT;
            why = acc[i].reason = SKC_POSE_HEMISPHERE;
        }
        if (v == SKC_POSE_REJECT) {
            s->rejected++;
            c->rejected[why]++;
            continue;
        }
        if (v == SKC_POSE_CORRECT) {
            s->corrected++;
            c->corrected[why]++;
        }
        for (int a = 0; a < 9; a++) /* not memcpy: byte by byte where freestanding */
            c->last[i].R[a] = pose.R[a];
        for (int a = 0; a < 3; a++)
            c->last[i].t[a] = pose.t[a];
        ok |= one << i;
    }
    uint64_t settled;
    ok &= ~outliers(c, ok, &settled);
    recheck_held(c, settled);
    c->last_present = ok;
    if (!ok)
        return SKC_OK;
    if (c->frames++ == 0)
        c->first_time_s = f->time_s;
    c->last_time_s = f->time_s;
#if SKC_PAIR_FLOAT_BLOCK
    /* a frame that leaves a pair out is a block of its own: a block's
    ** per-sensor sums serve every pair of it (pair_block.h) */
    int alone = (c->outlier.held_out & ok) != 0;
    if (alone)
        PAIRS_FOLD(c);
#endif
    if (c->mode == SKC_HIER_GIVEN) {
        PAIRS_FRAME(c, ok);
        for (int i = 0; i < c->n; i++) {
            int p = c->sensor[i].given_parent;
            if (p < 0 || !(ok & one << i) || !(ok & one << p))
                continue;
            if (c->outlier.held_out & one << i)
                continue;
            int lo = i < p ? i : p, hi = i < p ? p : i;
            PAIR_ADD(c, skc_calib_pair_index(lo, hi), lo, hi);
        }
    } else {
        evidence_blocks(c, f->time_s); /* folds the blocks first: before this frame's */
        PAIRS_FRAME(c, ok);
        for (int j = 1; j < c->n; j++) {
            if (!(ok & one << j))
                continue;
            int row = j * (j - 1) / 2;
            uint64_t held = 0; /* pairs left out of this frame's sums (src/outlier.c) */
            for (int i = 0; i < j && c->outlier.held_out; i++)
                if ((c->outlier.held_out & one << j && c->tree.parent[j] == i) ||
                    (c->outlier.held_out & one << i && c->tree.parent[i] == j))
                    held |= one << i;
#if SKC_PAIR_FLOAT_BLOCK
            for (int i = 0; i < j; i++)
                if ((ok & ~held) & one << i)
                    PAIR_ADD(c, row + i, i, j);
#else
            skc_pair_add_row(&c->pair[row], c->last, ok & ~held, j, &c->last[j]);
#endif
        }
    }
#if SKC_PAIR_FLOAT_BLOCK
    if (alone)
        PAIRS_FOLD(c);
#endif
    hold(c, ok, settled);
    for (int i = 0; i < c->n; i++)
        if (ok & one << i)
            skc_pose_commit(&c->sensor[i].track, &acc[i], &c->last[i]);
    watch_slips(c, ok, f->time_s);
    return SKC_OK;
}

skc_status skc_calib_merge(struct skc_calib *dst, struct skc_calib *src, int *bad)
{
    int map[SKC_MAX_SENSORS];
    *bad = 0;
    if (dst->mode != src->mode)
        return SKC_ERR_ARG;
    for (int i = 0; i < src->n; i++) {
        map[i] = skc_calib_find(dst, src->sensor[i].name);
        if (map[i] < 0) {
            *bad = i;
            return SKC_ERR_ARG;
        }
    }
    for (int i = 0; i < dst->n; i++)
        if (skc_calib_find(src, dst->sensor[i].name) < 0) {
            *bad = -1 - i;
            return SKC_ERR_ARG;
        }
    if (src->mode == SKC_HIER_GIVEN)
        for (int i = 0; i < src->n; i++) {
            int p = src->sensor[i].given_parent;
            if ((p < 0 ? -1 : map[p]) != dst->sensor[map[i]].given_parent) {
                *bad = i;
                return SKC_ERR_ARG;
            }
        }
    PAIRS_FOLD(dst);
    PAIRS_FOLD(src);
    for (int i = 0; i < src->n; i++)
        for (int j = i + 1; j < src->n; j++) {
            int ks = skc_calib_pair_index(i, j), kd = skc_calib_pair_index(map[i], map[j]);
            struct skc_pair p = src->pair[ks];
            /* a pair's first sensor is its lower index */
            if (map[i] > map[j])
                skc_pair_swap(&src->pair[ks], &p);
            skc_pair_merge(&dst->pair[kd], &p);
#if SKC_TREE_EVIDENCE
            struct skc_tree_evidence e = src->evidence[ks];
            if (map[i] > map[j]) {
                skc_pair_swap(&src->evidence[ks].mark, &e.mark);
                skc_pair_swap(&src->evidence[ks].sum, &e.sum);
            }
            /* the two open blocks stay open as one: dst's pair minus mark */
            skc_pair_merge(&dst->evidence[kd].mark, &e.mark);
            skc_pair_merge(&dst->evidence[kd].sum, &e.sum);
            dst->evidence[kd].wn += e.wn;
#endif
        }
    for (int i = 0; i < src->n; i++) {
        struct skc_sensor *d = &dst->sensor[map[i]];
        d->samples += src->sensor[i].samples;
        d->rejected += src->sensor[i].rejected;
        d->corrected += src->sensor[i].corrected;
    }
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        dst->rejected[r] += src->rejected[r];
        dst->corrected[r] += src->corrected[r];
    }
    dst->frames += src->frames;
    dst->solved = 0;
    return SKC_OK;
}

/* INFER: pair k's weight from its sums as they are now (on the float path
** with the open block's frames, peeked: the block stays open). With the
** evidence kept (tree.h): the pair's motion-weighted rms; without: the
** plain rms of its joint fit. */
static skc_status weigh_pair(struct skc_calib *c, int k)
{
#if SKC_PAIR_FLOAT_BLOCK
    struct skc_pair now;
    skc_pair_blocks_peek(&c->blocks, c->pair, k, &now);
    const struct skc_pair *p = &now;
#else
    const struct skc_pair *p = &c->pair[k];
#endif
#if SKC_TREE_EVIDENCE
    return skc_tree_evidence_weight(&c->evidence[k], p, &c->weight[k]);
#else
    struct skc_joint jt;
    skc_status st = skc_joint_solve(p, &jt);
    if (st != SKC_OK)
        return st;
    c->weight[k] = jt.type == SKC_JOINT_UNDETERMINED ? (double)INFINITY : jt.rms_m;
    return SKC_OK;
#endif
}

skc_status skc_calib_weigh(struct skc_calib *c, int pairs, int *swept)
{
    int np = c->n * (c->n - 1) / 2;
    *swept = 0;
    if (c->mode != SKC_HIER_INFER || pairs < 0)
        return SKC_ERR_ARG;
    for (int m = 0; m < pairs && c->weighed < np; m++) {
        if (c->weigh_next >= np)
            c->weigh_next = 0;
        skc_status st = weigh_pair(c, c->weigh_next);
        if (st != SKC_OK)
            return st;
        c->weigh_next++;
        c->weighed++;
    }
    *swept = c->weighed >= np;
    return SKC_OK;
}

/* INFER: the minimum spanning tree over the pairs' weights. With the
** evidence kept, over the weights less the sensors' floors. */
static skc_status infer_tree(struct skc_calib *c)
{
    double w[SKC_MAX_SENSORS * SKC_MAX_SENSORS];
    int n = c->n;
    c->settled = 1;
    for (int j = 0; j < n; j++) {
        w[j * n + j] = (double)INFINITY;
        for (int i = 0; i < j; i++) {
            int k = skc_calib_pair_index(i, j);
            w[i * n + j] = w[j * n + i] = c->weight[k];
            c->settled &= isfinite(c->weight[k]);
        }
    }
#if SKC_TREE_EVIDENCE
    return skc_tree_mst_floor(n, w, SKC_TREE_FLOOR_SHARE, c->root_wanted, &c->tree);
#else
    return skc_tree_mst(n, w, c->root_wanted, &c->tree);
#endif
}

skc_status skc_calib_solve(struct skc_calib *c)
{
    if (c->mode == SKC_HIER_INFER) {
        /* every pair weighed afresh, in slot order */
        int swept, np = c->n * (c->n - 1) / 2;
        c->weigh_next = c->weighed = 0;
        skc_status st = skc_calib_weigh(c, np, &swept);
        if (st != SKC_OK) {
            c->solved = 0;
            return st;
        }
    }
    return skc_calib_solve_weighed(c);
}

skc_status skc_calib_solve_weighed(struct skc_calib *c)
{
    int prev_parent[SKC_MAX_SENSORS];
    PAIRS_FOLD(c);
    for (int i = 0; i < c->n; i++)
        prev_parent[i] = c->solved ? c->tree.parent[i] : -2;
    c->solved = 0;
    if (c->n < 1)
        return SKC_ERR_ARG;
    skc_status st;
    if (c->mode == SKC_HIER_GIVEN) {
        int parent[SKC_MAX_SENSORS];
        for (int i = 0; i < c->n; i++)
            parent[i] = c->sensor[i].given_parent;
        st = skc_tree_from_parents(c->n, parent, &c->tree);
    } else {
        st = infer_tree(c);
        c->weighed = 0; /* the next sweep starts */
    }
    if (st != SKC_OK)
        return st;
    int complete = 1;
    /* the centres before, to tell whether this solve moved them (steady) */
    double was_c[SKC_MAX_SENSORS][3], was_l[SKC_MAX_SENSORS][3];
    uint64_t had = 0;
    for (int i = 0; i < c->n; i++) {
        int p = c->tree.parent[i];
        int same = c->joint[i].n > 0 && p == prev_parent[i];
        if (same && c->joint[i].type != SKC_JOINT_UNDETERMINED)
            had |= (uint64_t)1 << i;
        memcpy(was_c[i], c->joint[i].c, sizeof was_c[i]);
        memcpy(was_l[i], c->joint[i].l, sizeof was_l[i]);
        memset(&c->joint[i], 0, sizeof c->joint[i]);
        if (p < 0) {
            c->stable[i] = 0;
            continue;
        }
        struct skc_pair pr;
        skc_calib_joint_pair(c, i, p, &pr);
        st = skc_joint_solve(&pr, &c->joint[i]);
        if (st != SKC_OK)
            return st;
        c->stable[i] = same && skc_slip_armed(&c->joint[i]) ? c->stable[i] + 1 : 0;
        complete &= c->joint[i].type != SKC_JOINT_UNDETERMINED &&
                    c->joint[i].sigma_m <= SKC_DONE_SIGMA_M;
    }
    /* hinges need their neighbours' centres: placed once all are solved */
    skc_hinge_place(c);
    c->steady = 0;
    for (int i = 0; i < c->n; i++)
        if ((had >> i & 1u) && c->joint[i].type != SKC_JOINT_UNDETERMINED &&
            skc_v3_dist(was_c[i], c->joint[i].c) < SKC_OUTLIER_ARM_SIGMA_M &&
            skc_v3_dist(was_l[i], c->joint[i].l) < SKC_OUTLIER_ARM_SIGMA_M)
            c->steady |= (uint64_t)1 << i;
    c->complete = complete && c->tree.components == 1 &&
                  (c->mode == SKC_HIER_GIVEN || c->settled);
    c->solved = 1;
    return SKC_OK;
}

skc_status skc_calib_joint_point(const struct skc_calib *c, int body, int k, double out[3])
{
    if (!c->solved || body < 0 || body >= c->n || k < 0 || k >= c->n ||
        c->tree.parent[k] < 0 || c->joint[k].type == SKC_JOINT_UNDETERMINED)
        return SKC_ERR_ARG;
    const double *p;
    if (k == body)
        p = c->joint[k].c;
    else if (c->tree.parent[k] == body)
        p = c->joint[k].l;
    else
        return SKC_ERR_ARG;
    memcpy(out, p, 3 * sizeof *out);
    return SKC_OK;
}

double skc_calib_joint_distance(const struct skc_calib *c, int body, int ja, int jb)
{
    double a[3], b[3];
    if (skc_calib_joint_point(c, body, ja, a) != SKC_OK ||
        skc_calib_joint_point(c, body, jb, b) != SKC_OK)
        return (double)NAN;
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

skc_status skc_calib_placement(const struct skc_calib *c, int body, double out[3])
{
    double p[3];
    skc_status st = skc_calib_joint_point(c, body, body, p);
    if (st != SKC_OK)
        return st;
    for (int i = 0; i < 3; i++)
        out[i] = -p[i];
    return SKC_OK;
}

double skc_calib_last_residual(const struct skc_calib *c, int child, double e[3])
{
    static const uint64_t one = 1;
    if (!c->solved || child < 0 || child >= c->n)
        return (double)NAN;
    int p = c->tree.parent[child];
    if (p < 0 || c->joint[child].type == SKC_JOINT_UNDETERMINED ||
        !(c->last_present & one << child) || !(c->last_present & one << p))
        return (double)NAN;
    return skc_joint_residual(&c->joint[child], &c->last[child], &c->last[p], e);
}
