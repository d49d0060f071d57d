/*
** slip.c: online slip detection, attribution and restart (the design is in
** include/skelcal/slip.h).
*/
#include "skelcal/slip.h"

#include <math.h>
#include <string.h>


void skc_slip_init(struct skc_slip *s)
{
    memset(s, 0, sizeof *s);
    s->enabled = 1;
    for (int i = 0; i < SKC_MAX_SENSORS; i++)
        s->j[i].parent = -1;
}

void skc_slip_forget(struct skc_slip *s, int child)
{
    memset(&s->j[child], 0, sizeof s->j[child]);
    s->j[child].parent = -1;
}

int skc_slip_armed(const struct skc_joint *j)
{
    return j && j->type != SKC_JOINT_UNDETERMINED && j->sigma_m < SKC_SLIP_ARM_SIGMA_M &&
           j->n >= SKC_SLIP_ARM_FRAMES;
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* Window means of the joint's ring (complete blocks only). 0 if too few. */
static int window(const struct skc_slip_joint *w, double mc[3], double mp[3])
{
    double sc[3] = {0, 0, 0}, sp[3] = {0, 0, 0};
    uint32_t n = 0;
    for (int b = 0; b < w->filled; b++) {
        for (int i = 0; i < 3; i++) {
            sc[i] += w->ring[b].m_c[i];
            sp[i] += w->ring[b].m_p[i];
        }
        n += w->ring[b].n;
    }
    if (w->filled < SKC_SLIP_BLOCKS || n < SKC_SLIP_BLOCKS * SKC_SLIP_BLOCK_FRAMES / 2)
        return 0;
    for (int i = 0; i < 3; i++) {
        mc[i] = sc[i] / n;
        mp[i] = sp[i] / n;
    }
    return 1;
}

/* A block completed: test the window. */
static int evaluate(struct skc_slip_joint *w)
{
    if (!window(w, w->win_c, w->win_p))
        return 0;
    double a = norm3(w->win_c), b = norm3(w->win_p), stat = a > b ? a : b;
    if (w->quiet < SKC_SLIP_BLOCKS) { /* still learning this joint's quiet level */
        w->base2 = w->quiet ? w->base2 + (stat * stat - w->base2) / (w->quiet + 1) : stat * stat;
        w->quiet++;
        return 0;
    }
    double thr = SKC_SLIP_K * sqrt(w->base2);
    if (thr < SKC_SLIP_MIN_M)
        thr = SKC_SLIP_MIN_M;
    if (stat > thr) {
        w->over++;
        w->flagged = w->over >= SKC_SLIP_PERSIST;
        return w->flagged;
    }
    w->over = 0;
    w->flagged = 0;
    w->base2 += SKC_SLIP_QUIET_ALPHA * (stat * stat - w->base2);
    w->quiet++;
    return 0;
}

/* Frames in the joint's open block. */
static uint64_t cur_frames(const struct skc_slip_joint *w)
{
#if SKC_PAIR_FLOAT_BLOCK
    return w->cur.pair.n + w->fcur.s.n;
#else
    return w->cur.pair.n;
#endif
}

#if SKC_PAIR_FLOAT_BLOCK
/* A pose pair in float for skc_pair_fone_add: R_c, R_p, d = t_p - t_c. */
static void to_float(const struct skc_pose *c, const struct skc_pose *p, float Rc[9], float Rp[9],
                     double d[3])
{
    for (int i = 0; i < 9; i++) {
        Rc[i] = (float)c->R[i];
        Rp[i] = (float)p->R[i];
    }
    for (int i = 0; i < 3; i++)
        d[i] = p->t[i] - c->t[i];
}

/* One frame of the joint into its open block, in float: the pair terms,
** and when armed the residual e = R_c c - R_p l - d seen in both frames. */
static void observe_float(struct skc_slip_joint *w, const struct skc_pose *c,
                          const struct skc_pose *p, const struct skc_joint *j)
{
    float Rc[9], Rp[9];
    double d[3];
    to_float(c, p, Rc, Rp, d);
    skc_pair_fone_add(&w->fcur, Rc, Rp, d);
    if (!skc_slip_armed(j))
        return;
    float jc[3], jl[3], e[3];
    for (int i = 0; i < 3; i++) {
        jc[i] = (float)j->c[i];
        jl[i] = (float)j->l[i];
    }
    for (int i = 0; i < 3; i++)
        e[i] = Rc[3 * i] * jc[0] + Rc[3 * i + 1] * jc[1] + Rc[3 * i + 2] * jc[2] -
               (Rp[3 * i] * jl[0] + Rp[3 * i + 1] * jl[1] + Rp[3 * i + 2] * jl[2]) - (float)d[i];
    for (int i = 0; i < 3; i++) {
        w->fm_c[i] += Rc[i] * e[0] + Rc[3 + i] * e[1] + Rc[6 + i] * e[2];
        w->fm_p[i] += Rp[i] * e[0] + Rp[3 + i] * e[1] + Rp[6 + i] * e[2];
    }
    w->cur.n++;
}
#endif

int skc_slip_observe(struct skc_slip *s, int child, int parent, const struct skc_pose *c,
                     const struct skc_pose *p, const struct skc_joint *j, double time_s)
{
    if (!s->enabled)
        return 0;
    struct skc_slip_joint *w = &s->j[child];
    if (w->parent != parent) {
        skc_slip_forget(s, child);
        w->parent = parent;
    }
    struct skc_slip_block *b = &w->cur;
    if (cur_frames(w) == 0)
        b->t0_s = time_s;
#if SKC_PAIR_FLOAT_BLOCK
    observe_float(w, c, p, j);
    if (cur_frames(w) < SKC_SLIP_BLOCK_FRAMES)
        return 0;
    skc_pair_fone_fold(&w->fcur, &b->pair);
    for (int i = 0; i < 3; i++) {
        b->m_c[i] = (double)w->fm_c[i];
        b->m_p[i] = (double)w->fm_p[i];
        w->fm_c[i] = w->fm_p[i] = 0.0f;
    }
#else
    skc_pair_add(&b->pair, c, p);
    if (skc_slip_armed(j)) {
        double pc[3], pl[3], e[3], u[3];
        skc_mat3_apply(c->R, j->c, pc);
        skc_mat3_apply(p->R, j->l, pl);
        for (int i = 0; i < 3; i++)
            e[i] = pc[i] + c->t[i] - pl[i] - p->t[i];
        skc_mat3_tapply(c->R, e, u);
        for (int i = 0; i < 3; i++)
            b->m_c[i] += u[i];
        skc_mat3_tapply(p->R, e, u);
        for (int i = 0; i < 3; i++)
            b->m_p[i] += u[i];
        b->n++;
    }
    if (b->pair.n < SKC_SLIP_BLOCK_FRAMES)
        return 0;
#endif
    /* the block is complete: into the ring; a block without residuals (not
    ** armed yet) empties the ring, so windows never mix armed and not */
    w->ring[w->head] = *b;
    w->head = (w->head + 1) % SKC_SLIP_BLOCKS;
    if (w->filled < SKC_SLIP_BLOCKS)
        w->filled++;
    memset(b, 0, sizeof *b);
    if (w->ring[(w->head + SKC_SLIP_BLOCKS - 1) % SKC_SLIP_BLOCKS].n == 0) {
        w->filled = 0;
        return 0;
    }
    return SKC_SLIP_BLOCK | (evaluate(w) ? SKC_SLIP_FLAG : 0);
}

/* The displacement joint `child`'s window shows on body b's side (b is the
** child or the parent), in b's frame: see the sign rule in slip.h. */
static void side_shift(const struct skc_slip_joint *w, int b_is_child, double D[3])
{
    for (int i = 0; i < 3; i++)
        D[i] = b_is_child ? -w->win_c[i] : w->win_p[i];
}

/* Joint i's watch if it is a learned joint of body b (b its child or its
** parent, *is_child saying which), else NULL. */
static const struct skc_slip_joint *joint_of_body(const struct skc_slip *s, const int *parent,
                                                  int i, int b, int *is_child)
{
    const struct skc_slip_joint *w = &s->j[i];
    *is_child = i == b;
    if ((!*is_child && parent[i] != b) || parent[i] < 0 || w->parent != parent[i] ||
        w->quiet < SKC_SLIP_BLOCKS)
        return NULL;
    return w;
}

/* Mean displacement over b's watched joints; returns how many. */
static int body_shift(const struct skc_slip *s, int n, const int *parent, int b, double D[3])
{
    int k = 0;
    D[0] = D[1] = D[2] = 0.0;
    for (int i = 0; i < n; i++) {
        int is_child;
        const struct skc_slip_joint *w = joint_of_body(s, parent, i, b, &is_child);
        if (!w)
            continue;
        double d[3];
        side_shift(w, is_child, d);
        for (int a = 0; a < 3; a++)
            D[a] += d[a];
        k++;
    }
    for (int a = 0; a < 3 && k; a++)
        D[a] /= k;
    return k;
}

/* Onset: walk back from the newest block while b's side of joint i shows more
** than half of the shift D (same direction). */
static double onset(const struct skc_slip_joint *w, int b_is_child, const double D[3],
                    double fallback)
{
    double t = fallback, half = 0.5 * norm3(D);
    for (int k = 1; k <= w->filled; k++) {
        const struct skc_slip_block *blk = &w->ring[(w->head + SKC_SLIP_BLOCKS - k) % SKC_SLIP_BLOCKS];
        if (blk->n == 0)
            break;
        double d[3], dot = 0.0;
        for (int a = 0; a < 3; a++) {
            d[a] = (b_is_child ? -blk->m_c[a] : blk->m_p[a]) / blk->n;
            dot += d[a] * D[a];
        }
        if (dot / (norm3(D) + 1e-300) < half)
            break;
        t = blk->t0_s;
    }
    return t;
}

/* The shift measured on the blocks since the onset only (the window also
** holds frames from before it): the mean over b's joints of their b-side
** block means. Returns 0 if no block qualifies (keep the window's figure). */
static int shift_since(const struct skc_slip *s, int n, const int *parent, int b, double onset_s,
                       double D[3])
{
    double sum[3] = {0, 0, 0};
    int joints = 0;
    for (int i = 0; i < n; i++) {
        int is_child;
        const struct skc_slip_joint *w = joint_of_body(s, parent, i, b, &is_child);
        if (!w)
            continue;
        double m[3] = {0, 0, 0};
        uint32_t cnt = 0;
        for (int k = 0; k < w->filled; k++) {
            const struct skc_slip_block *blk = &w->ring[k];
            if (!blk->n || blk->t0_s < onset_s)
                continue;
            for (int a = 0; a < 3; a++)
                m[a] += is_child ? -blk->m_c[a] : blk->m_p[a];
            cnt += blk->n;
        }
        if (!cnt)
            continue;
        for (int a = 0; a < 3; a++)
            sum[a] += m[a] / cnt;
        joints++;
    }
    for (int a = 0; a < 3 && joints; a++)
        D[a] = sum[a] / joints;
    return joints;
}

static int attribute(struct skc_slip *s, int n, const int *parent, double now_s,
                     struct skc_slip_event *ev)
{
    int best = -1;
    double best_score = 0.0, best_D[3] = {0, 0, 0};
    for (int i = 0; i < n; i++) {
        if (!s->j[i].flagged || parent[i] < 0)
            continue;
        int cand[2] = {i, parent[i]};
        for (int k = 0; k < 2; k++) {
            double D[3];
            int m = body_shift(s, n, parent, cand[k], D);
            double score = m ? norm3(D) * sqrt((double)m) : 0.0;
            if (score > best_score) {
                best_score = score;
                best = cand[k];
                memcpy(best_D, D, sizeof best_D);
            }
        }
    }
    if (best < 0)
        return 0;
    memset(ev, 0, sizeof *ev);
    ev->sensor = best;
    ev->detect_s = now_s;
    ev->shift_m = norm3(best_D);
    memcpy(ev->shift, best_D, sizeof ev->shift);
    ev->side_moved = 1;
    ev->time_s = now_s;
    for (int i = 0; i < n; i++) {
        int is_child = i == best, is_parent = parent[i] == best;
        if (parent[i] < 0 || (!is_child && !is_parent))
            continue;
        if (ev->n_joints < SKC_SLIP_SEG_MAX)
            ev->joint[ev->n_joints++] = i;
        if (s->j[i].flagged) {
            double t = onset(&s->j[i], is_child, best_D, now_s);
            ev->time_s = t < ev->time_s ? t : ev->time_s;
        }
    }
    double D[3];
    if (shift_since(s, n, parent, best, ev->time_s, D)) {
        memcpy(ev->shift, D, sizeof ev->shift);
        ev->shift_m = norm3(D);
    }
    return 1;
}

/* The sum of child's ring blocks that started at or after onset_s (and the
** block being filled). */
static void ring_since(const struct skc_slip *s, int child, double onset_s, struct skc_pair *out)
{
    const struct skc_slip_joint *w = &s->j[child];
    skc_pair_reset(out);
    for (int k = 0; k < w->filled; k++) {
        const struct skc_slip_block *b = &w->ring[k];
        if (b->pair.n && b->t0_s >= onset_s)
            skc_pair_merge(out, &b->pair);
    }
    if (w->cur.pair.n)
        skc_pair_merge(out, &w->cur.pair);
#if SKC_PAIR_FLOAT_BLOCK
    skc_pair_fone_peek(&w->fcur, out);
#endif
}

void skc_slip_since(const struct skc_slip *s, int child, double onset_s, struct skc_pair *out)
{
    const struct skc_slip_pending *pd = &s->pending;
    for (int k = 0; pd->active && k < pd->ev.n_joints; k++)
        if (pd->ev.joint[k] == child) {
            *out = pd->shadow[k];
#if SKC_PAIR_FLOAT_BLOCK
            skc_pair_fone_peek(&pd->fshadow[k], out);
#endif
            return;
        }
    ring_since(s, child, onset_s, out);
}

int skc_slip_frame(struct skc_slip *s, int n, const int *parent, uint64_t accepted,
                   const struct skc_pose *pose, uint64_t blocks, int flagged, double now_s,
                   struct skc_slip_event *confirmed)
{
    static const uint64_t one = 1;
    struct skc_slip_pending *pd = &s->pending;
    if (!s->enabled)
        return 0;
    if (!pd->active) {
        if (!flagged || !attribute(s, n, parent, now_s, &pd->ev))
            return 0;
        /* suspected: the affected joints start shadow sums from the onset */
        pd->active = 1;
        pd->deadline_s = now_s + SKC_SLIP_CONFIRM_S;
        pd->windows = pd->agree = 0;
        for (int k = 0; k < pd->ev.n_joints; k++)
            ring_since(s, pd->ev.joint[k], pd->ev.time_s, &pd->shadow[k]);
#if SKC_PAIR_FLOAT_BLOCK
        memset(pd->fshadow, 0, sizeof pd->fshadow);
#endif
        s->suspected++;
        return 0;
    }
    /* pending: keep the shadows going; check each new window of the body */
    int b = pd->ev.sensor, checked = 0;
    for (int k = 0; k < pd->ev.n_joints; k++) {
        int i = pd->ev.joint[k], p = parent[i];
        if (p < 0 || !(accepted & one << i) || !(accepted & one << p))
            continue;
#if SKC_PAIR_FLOAT_BLOCK
        float Rc[9], Rp[9];
        double d[3];
        to_float(&pose[i], &pose[p], Rc, Rp, d);
        skc_pair_fone_add(&pd->fshadow[k], Rc, Rp, d);
        if (pd->fshadow[k].s.n >= SKC_PAIR_BLOCK_FRAMES)
            skc_pair_fone_fold(&pd->fshadow[k], &pd->shadow[k]);
#else
        skc_pair_add(&pd->shadow[k], &pose[i], &pose[p]);
#endif
        checked |= (int)(blocks >> i & 1u);
    }
    if (checked) {
        double D[3];
        const double *D0 = pd->ev.shift;
        double d0 = norm3(D0);
        if (body_shift(s, n, parent, b, D)) {
            double along = (D[0] * D0[0] + D[1] * D0[1] + D[2] * D0[2]) / (d0 + 1e-300);
            pd->windows++;
            pd->agree += along >= 0.5 * d0;
        }
    }
    if (now_s < pd->deadline_s)
        return 0;
    pd->ev.confirm_s = now_s;
    int loose = s->transients_of[b] >= SKC_SLIP_LOOSE_AFTER;
    int yes = !loose && pd->windows > 0 && pd->agree >= SKC_SLIP_CONFIRM_FRAC * pd->windows;
    if (yes) {
        *confirmed = pd->ev; /* the caller restarts, through skc_slip_since */
        return 1;
    }
    s->transient++;
    if (s->transients_of[b] < UINT16_MAX)
        s->transients_of[b]++;
    s->last_transient = pd->ev;
    pd->active = 0;
    return 0;
}
