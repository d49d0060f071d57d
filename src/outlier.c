/*
** outlier.c: corrupted records caught at the joints (skelcal/outlier.h).
*/
#include "skelcal/outlier.h"

#include <math.h>
#include <string.h>

void skc_outlier_init(struct skc_outlier *o)
{
    memset(o, 0, sizeof *o);
}

int skc_outlier_armed(const struct skc_joint *j)
{
    return j->type != SKC_JOINT_UNDETERMINED && j->sigma_m < SKC_OUTLIER_ARM_SIGMA_M &&
           j->n >= SKC_OUTLIER_ARM_FRAMES && isfinite(j->rms_m);
}

int skc_outlier_far(const struct skc_joint *j, double r, double k)
{
    return r > k * j->rms_m + SKC_OUTLIER_FLOOR_M;
}

int skc_outlier_far_sq(const struct skc_joint *j, double r2, double k)
{
    double b = k * j->rms_m + SKC_OUTLIER_FLOOR_M;
    int side = skc_pose_sqrt_side(r2, b);
    return side >= 0 ? !side : sqrt(r2) > b;
}

#if SKC_OUTLIER_FLOAT
/* e = R_c c + t_c - (R_p l + t_p) in single precision, and a bound on its
** error. With u = 2^-24: each input rounds by u to float, each product of
** two by u more, the sum of the eight terms of a coordinate by 7u, so
** coordinate i is off by at most ~10u m_i (m_i the sum of the terms'
** magnitudes); the squares, their sum and the sqrtf by ~2.5u of |e|. err
** allows 4 times that (2.5e-6 sum m_i + 1e-6 |e|), plus an absolute 1e-37
** for subnormals; an Inf or a NaN anywhere makes the float test unsure. */
static float fresid(const float Rc[9], const float tc[3], const float Rp[9], const float tp[3],
                    const struct skc_joint *j, float *err)
{
    float c[3], l[3], s = 0.0f, m = 0.0f;
    for (int a = 0; a < 3; a++) {
        c[a] = (float)j->c[a];
        l[a] = (float)j->l[a];
    }
    for (int i = 0; i < 3; i++) {
        const float *rc = Rc + 3 * i, *rp = Rp + 3 * i;
        float e = rc[0] * c[0] + rc[1] * c[1] + rc[2] * c[2] + tc[i] -
                  (rp[0] * l[0] + rp[1] * l[1] + rp[2] * l[2] + tp[i]);
        s += e * e;
        m += fabsf(rc[0] * c[0]) + fabsf(rc[1] * c[1]) + fabsf(rc[2] * c[2]) + fabsf(tc[i]) +
             fabsf(rp[0] * l[0]) + fabsf(rp[1] * l[1]) + fabsf(rp[2] * l[2]) + fabsf(tp[i]);
    }
    float d = sqrtf(s);
    *err = 2.5e-6f * m + 1e-6f * d + 1e-37f;
    return d;
}
#endif

/* The joints' residuals in one frame, each computed once and read by every
** rule that judges by it: the double |e|^2 (exact, as skc_joint_residual's
** square) where it is needed, the float |e| and its error first where the
** FPU has no double. */
struct resid {
    const struct skc_pose *pose;
    const struct skc_joint *joint;
    const int *parent;
    uint64_t have;                  /* r2[k] computed */
    double r2[SKC_MAX_SENSORS];
#if SKC_OUTLIER_FLOAT
    uint64_t fhave, conv;           /* fd[k] computed; sensor s in fR/ft */
    float fd[SKC_MAX_SENSORS], ferr[SKC_MAX_SENSORS];
    float fR[SKC_MAX_SENSORS][9], ft[SKC_MAX_SENSORS][3];
#endif
};

static void resid_init(struct resid *x, const int *parent, const struct skc_joint *joint,
                       const struct skc_pose *pose)
{
    x->pose = pose;
    x->joint = joint;
    x->parent = parent;
    x->have = 0;
#if SKC_OUTLIER_FLOAT
    x->fhave = x->conv = 0;
#endif
}

/* Joint k's |e|^2 in double */
static double resid_r2(struct resid *x, int k)
{
    static const uint64_t one = 1;
    if (!(x->have & one << k)) {
        double e[3];
        x->r2[k] = skc_joint_residual_sq(&x->joint[k], &x->pose[k], &x->pose[x->parent[k]], e);
        x->have |= one << k;
    }
    return x->r2[k];
}

/* Joint k's residual as skc_joint_residual returns it */
static double resid_r(struct resid *x, int k)
{
    return sqrt(resid_r2(x, k));
}

#if SKC_OUTLIER_FLOAT
static void resid_conv(struct resid *x, int s)
{
    static const uint64_t one = 1;
    if (x->conv & one << s)
        return;
    for (int a = 0; a < 9; a++)
        x->fR[s][a] = (float)x->pose[s].R[a];
    for (int a = 0; a < 3; a++)
        x->ft[s][a] = (float)x->pose[s].t[a];
    x->conv |= one << s;
}
#endif

/* skc_outlier_far(joint k, its residual, kk), decided the cheap way where it
** is clear: in float first (where the FPU has no double) against the float
** of the bound, off by a relative 1e-6 at most, far beyond the roundings of
** the bound and of the double test; then on the squares; the sqrt only
** within a relative 1e-12 of the bound. */
static int resid_far(struct resid *x, int k, double kk)
{
    const struct skc_joint *j = &x->joint[k];
#if SKC_OUTLIER_FLOAT
    static const uint64_t one = 1;
    if (!(x->fhave & one << k)) {
        int p = x->parent[k];
        resid_conv(x, k);
        resid_conv(x, p);
        x->fd[k] = fresid(x->fR[k], x->ft[k], x->fR[p], x->ft[p], j, &x->ferr[k]);
        x->fhave |= one << k;
    }
    double b = kk * j->rms_m + SKC_OUTLIER_FLOOR_M;
    if (b > 1e-30 && b < 1e30) {
        float bf = (float)b, d = x->fd[k], err = x->ferr[k];
        if (d + err < bf * (1.0f - 1e-6f))
            return 0;
        if (d - err > bf * (1.0f + 1e-6f))
            return 1;
    }
#endif
    return skc_outlier_far_sq(j, resid_r2(x, k), kk);
}

/* Joint k of body s: its point in s's frame (*in_s) and in the world as the
** body across it places it (w). */
static void across(const int *parent, const struct skc_joint *joint, const struct skc_pose *pose,
                   int s, int k, const double **in_s, double w[3])
{
    int nb = k == s ? parent[k] : k;
    const double *p_nb = k == s ? joint[k].l : joint[k].c;
    *in_s = k == s ? joint[k].c : joint[k].l;
    skc_mat3_apply(pose[nb].R, p_nb, w);
    for (int a = 0; a < 3; a++)
        w[a] += pose[nb].t[a];
}

/* Whether the bodies across joints a and b of s agree with each other: the
** two joint points they place are as far apart as s's own limb between them
** says. */
static int neighbours_agree(const int *parent, const struct skc_joint *joint,
                            const struct skc_pose *pose, int s, int a, int b)
{
    const double *pa, *pb;
    double wa[3], wb[3], d = 0.0, l = 0.0;
    across(parent, joint, pose, s, a, &pa, wa);
    across(parent, joint, pose, s, b, &pb, wb);
    for (int i = 0; i < 3; i++) {
        d += (wa[i] - wb[i]) * (wa[i] - wb[i]);
        l += (pa[i] - pb[i]) * (pa[i] - pb[i]);
    }
    double tol = SKC_OUTLIER_K_ALL * (joint[a].rms_m + joint[b].rms_m) + SKC_OUTLIER_FLOOR_M;
    return fabs(sqrt(d) - sqrt(l)) <= tol;
}

/* The sensors of ok whose samples the settled joints call corrupted
** records (before the run rule); *judged_out the joints that judged,
** *fits_out those of them within SKC_OUTLIER_K_ALL; res their residuals. */
static uint64_t suspects(int n, const int *parent, const struct skc_joint *joint, uint64_t settled,
                         uint64_t ok, const struct skc_pose *pose, struct resid *res,
                         uint64_t *judged_out, uint64_t *fits_out)
{
    static const uint64_t one = 1;
    /* each judging joint (both sensors in the frame): fits, or is off by
    ** SKC_OUTLIER_K_ALL (off) */
    uint64_t judged = 0, fits = 0;
    for (int k = 0; k < n; k++) {
        int p = parent[k];
        if (p < 0 || !(settled & one << k) || !(ok & one << k) || !(ok & one << p) ||
            !isfinite(joint[k].rms_m))
            continue;
        judged |= one << k;
        if (!resid_far(res, k, SKC_OUTLIER_K_ALL))
            fits |= one << k;
    }
    /* sensor s is off when every judged joint of s is off, far in all (the
    ** root sum of squares of their q beyond SKC_OUTLIER_K: one joint beyond
    ** it, or two each beyond SKC_OUTLIER_K_ALL and together), and the bodies
    ** across them are right: one sits on another joint of its own, or two of
    ** them agree with each other (neighbours_agree) */
    uint64_t off = 0;
    for (int s = 0; s < n; s++) {
        int mine = 0, all_off = 1, confirmed = 0, first = -1;
        double qq = 0.0;
        for (int k = 0; k < n && all_off; k++) {
            if (!(judged & one << k) || (k != s && parent[k] != s))
                continue;
            mine++;
            if (first < 0)
                first = k;
            else if (!confirmed)
                confirmed = neighbours_agree(parent, joint, pose, s, first, k);
            all_off = !(fits & one << k);
            if (all_off) {
                /* q: its residual less the floor, in rms (read only while
                ** all are off, so only off joints take the sqrt) */
                double q = (resid_r(res, k) - SKC_OUTLIER_FLOOR_M) / joint[k].rms_m;
                qq += q > 0.0 ? q * q : 0.0;
            }
            int nb = k == s ? parent[k] : k;
            /* nb's other judged joints: its own (nb, parent[nb]) and its children's */
            for (int m = 0; m < n && !confirmed; m++)
                if (m != k && (fits & one << m) && (m == nb || parent[m] == nb))
                    confirmed = 1;
        }
        if (mine > 0 && all_off && qq > SKC_OUTLIER_K * SKC_OUTLIER_K && confirmed)
            off |= one << s;
    }
    *judged_out = judged;
    *fits_out = fits;
    return off;
}

uint64_t skc_outlier_frame(struct skc_outlier *o, int n, const int *parent,
                           const struct skc_joint *joint, uint64_t settled, uint64_t ok,
                           const struct skc_pose *pose)
{
    static const uint64_t one = 1;
    struct resid res;
    resid_init(&res, parent, joint, pose);
    uint64_t judged, fits, off = 0;
    uint64_t sus = suspects(n, parent, joint, settled, ok, pose, &res, &judged, &fits);
    for (int s = 0; s < n; s++) {
        int mine = 0, fit = 0;
        for (int k = 0; k < n; k++)
            if ((judged & one << k) && (k == s || parent[k] == s)) {
                mine = 1;
                fit |= (fits & one << k) != 0;
            }
        if (sus & one << s) {
            if (o->run[s] < SKC_OUTLIER_RUN)
                off |= one << s;
            if (o->run[s] < UINT32_MAX)
                o->run[s]++;
        } else if (mine && fit) {
            o->run[s] = 0;
        }
    }
    /* what is left: a joint far off that no refused sample explains */
    o->held_out = 0;
    for (int k = 0; k < n; k++) {
        int p = parent[k];
        if (!(judged & one << k) || (off & (one << k | one << p)))
            continue;
        if (resid_far(&res, k, SKC_OUTLIER_K_JOINT)) {
            if (o->j_run[k] < SKC_OUTLIER_RUN) {
                o->held_out |= one << k;
                o->joint_frames++;
            }
            if (o->j_run[k] < UINT32_MAX)
                o->j_run[k]++;
        } else {
            o->j_run[k] = 0;
        }
    }
    return off;
}

uint64_t skc_outlier_judged(int n, const int *parent, uint64_t settled, uint64_t ok)
{
    static const uint64_t one = 1;
    /* one pass over the joints, not one per sensor: a joint in the frame
    ** (both its sensors in ok) gives both a joint, and unsettled, keeps
    ** both from being judged */
    uint64_t mine = 0, unsettled = 0;
    for (int k = 0; k < n; k++) {
        int p = parent[k];
        if (p < 0 || !(ok & one << k) || !(ok & one << p))
            continue;
        uint64_t both = one << k | one << p;
        mine |= both;
        if (!(settled & one << k))
            unsettled |= both;
    }
    return ok & mine & ~unsettled;
}

/* How far a sample leaves its own track's constant-velocity course (tr: the
** track before it; with one sample, standing still): in position and in
** rotation (rad), each in the sensor's own rms of them before it (cs), which
** this sample then joins. Clean noise rarely passes 2.5 on any of 15
** sensors; a record moved by 3 cm does. A first sample, or one of the first
** SKC_OUTLIER_COURSE_MIN, has no course to judge by: it looks as bad as any. */
static double course_score(const struct skc_pose *pose, const struct skc_pose_track *tr,
                           double time_s, struct skc_outlier_course *cs)
{
    if (!tr->have)
        return (double)INFINITY;
    /* how far on, in steps of the last two samples (one without times) */
    double u = tr->have2 ? 1.0 : 0.0, dt0 = tr->last_time_s - tr->prev_time_s;
    if (tr->have2 && isfinite(time_s) && isfinite(dt0) && dt0 > 0.0 &&
        time_s - tr->last_time_s > 0.0)
        u = (time_s - tr->last_time_s) / dt0;
    double pred[3], v[3], inc[9], Rp[9], d[9];
    for (int a = 0; a < 3; a++)
        pred[a] = tr->have2 ? tr->last_t[a] + u * (tr->last_t[a] - tr->prev_t[a]) : tr->last_t[a];
    /* the rotation's course: last (prev^T last)^u, turning in the sensor's frame */
    if (tr->have2) {
        skc_mat3_tmul(tr->prev_R, tr->last_R, inc);
        skc_matrix_to_rotvec(inc, v);
        skc_v3_scale(v, v, u);
        skc_rotvec_to_matrix(v, inc);
        skc_mat3_mul(tr->last_R, inc, Rp);
    } else {
        skc_mat3_copy(Rp, tr->last_R);
    }
    skc_mat3_tmul(Rp, pose->R, d);
    double dt = skc_v3_dist(pose->t, pred), dr = skc_rot_angle(d);
    double score = (double)INFINITY;
    if (cs->n >= SKC_OUTLIER_COURSE_MIN) {
        double rt = sqrt(cs->ss_t / (double)cs->n), rr = sqrt(cs->ss_r / (double)cs->n);
        score = fmax(rt > 0.0 ? dt / rt : 0.0, rr > 0.0 ? dr / rr : 0.0);
        /* a departure joins the rms at most SKC_OUTLIER_K of it: a corrupted
        ** record early on would swell it (a 3 cm one in ten samples, to 9 mm)
        ** and hide the next */
        dt = fmin(dt, SKC_OUTLIER_K * rt);
        dr = fmin(dr, SKC_OUTLIER_K * rr);
    }
    cs->ss_t += dt * dt;
    cs->ss_r += dr * dr;
    cs->n++;
    return score;
}

/* How bad a frame looks for the sensors of judge: the worst ratio of a
** residual to its joint's rms over their solved joints in the frame (a
** corrupted record is far off at one joint at least); a sensor with none by
** its course (before, may be NULL: then fallback). */
static double frame_score(int n, const int *parent, const struct skc_joint *joint, uint64_t ok,
                          uint64_t judge, const struct skc_pose *pose,
                          const struct skc_pose_track *before, double time_s,
                          struct skc_outlier_course *cs, double fallback)
{
    static const uint64_t one = 1;
    double worst = -1.0, r2[SKC_MAX_SENSORS];
    uint64_t scored = 0;
#if SKC_OUTLIER_FLOAT
    /* where the sqrt is a library call, the worst ratio by its square
    ** first: the ratio itself (a sqrt) only for the joints whose squares
    ** are within 1e-12 of the largest, which the largest ratio's is (the
    ** two differ by a few roundings), so fmax sees the same winner; a NaN
    ** square is kept for the exact pass, and every joint where the squares
    ** lose precision (a bound beyond 1e100, the largest square below
    ** 1e-290). Where it is an instruction, the ratio of each at once. */
    double s2[SKC_MAX_SENSORS], top = -1.0;
    uint64_t mine = 0;
#endif
    for (int k = 0; joint && k < n; k++) {
        int p = parent[k];
        if (p < 0 || !((judge & one << k) || (judge & one << p)) || !(ok & one << k) ||
            !(ok & one << p) || joint[k].type == SKC_JOINT_UNDETERMINED ||
            !isfinite(joint[k].rms_m))
            continue;
        double e[3], b = joint[k].rms_m + SKC_OUTLIER_FLOOR_M;
        r2[k] = skc_joint_residual_sq(&joint[k], &pose[k], &pose[p], e);
        scored |= one << k | one << p;
#if SKC_OUTLIER_FLOAT
        s2[k] = r2[k] / (b * b);
        top = fmax(top, s2[k]);
        if (!(b < 1e100))
            top = (double)INFINITY;
        mine |= one << k;
#else
        worst = fmax(worst, sqrt(r2[k]) / b);
#endif
    }
#if SKC_OUTLIER_FLOAT
    for (int k = 0; k < n; k++)
        if ((mine & one << k) && !(top > 1e-290 && top < (double)INFINITY &&
                                   s2[k] < top * (1.0 - 1e-12)))
            worst = fmax(worst, sqrt(r2[k]) / (joint[k].rms_m + SKC_OUTLIER_FLOOR_M));
#endif
    for (int s = 0; before && s < n; s++)
        if ((judge & one << s) && !(scored & one << s))
            worst = fmax(worst, course_score(&pose[s], &before[s], time_s, &cs[s]));
    return worst < 0.0 ? fallback : worst;
}

/* A held frame scored under the same print scores the same again, so it is
** decoded and scored again only when the fit has changed (a solve, a
** restart), not on every frame that comes while the store is full. */
uint64_t skc_outlier_fit_print(int n, const int *parent, const struct skc_joint *joint)
{
    uint64_t h = 0x9e3779b97f4a7c15u;
    if (!joint)
        return 1;
    for (int k = 0; k < n; k++) {
        uint64_t w[9];
        double d[7] = {joint[k].rms_m, joint[k].c[0], joint[k].c[1], joint[k].c[2],
                       joint[k].l[0], joint[k].l[1], joint[k].l[2]};
        memcpy(w, d, sizeof d);
        w[7] = (uint64_t)(int64_t)parent[k];
        w[8] = (uint64_t)joint[k].type;
        for (int a = 0; a < 9; a++) {
            h ^= w[a];
            h *= 0x100000001b3u;
            h ^= h >> 29;
        }
    }
    return h ? h : 2;
}

void skc_outlier_hold(struct skc_outlier *o, uint64_t frame, int n, const int *parent,
                      const struct skc_joint *joint, uint64_t ok, uint64_t judge,
                      uint64_t held_out, const struct skc_pose *pose,
                      const struct skc_pose_track *before, double time_s)
{
    static const uint64_t one = 1;
    double score = frame_score(n, parent, joint, ok, judge, pose, before, time_s, o->course, 0.0);
    int k = o->n_held;
    o->held_frames++;
    if (k == SKC_OUTLIER_HOLD) {
        /* full: the best-looking frame (by the fit as it is now) goes */
        double best = (double)INFINITY;
        uint64_t print = skc_outlier_fit_print(n, parent, joint);
        for (int m = 0; m < o->n_held; m++) {
            struct skc_outlier_held *h = &o->held[m];
            if (h->scored_by != print) {
                struct skc_pose hp[SKC_MAX_SENSORS];
                skc_outlier_held_poses(h, n, hp);
                h->score = frame_score(n, parent, joint, h->ok, h->judge, hp, NULL, (double)NAN,
                                       NULL, h->score);
                h->scored_by = print;
            }
            if (h->score < best) {
                best = h->score;
                k = m;
            }
        }
        o->held_dropped++;
        if (!(score > best))
            return;
    } else {
        o->n_held++;
    }
    struct skc_outlier_held *h = &o->held[k];
    h->frame = frame;
    h->ok = ok;
    h->judge = judge;
    h->held_out = held_out;
    h->score = score;
    h->scored_by = 0;
    for (int i = 0; i < SKC_MAX_SENSORS; i++) {
        h->parent[i] = (signed char)(i < n ? parent[i] : -1);
        if (ok & one << i) {
            double q[4];
            skc_matrix_to_quat(pose[i].R, q);
            for (int a = 0; a < 4; a++)
                h->pose[i].q[a] = (float)q[a];
            for (int a = 0; a < 3; a++)
                h->pose[i].t[a] = (float)pose[i].t[a];
        }
    }
}

int skc_outlier_recheck(const struct skc_outlier *o, int k, int n, const int *parent,
                        const struct skc_joint *joint, uint64_t settled, uint64_t *off,
                        uint64_t *joints)
{
    static const uint64_t one = 1;
    const struct skc_outlier_held *h = &o->held[k];
    /* the sensors with a joint in the frame: only they can be judged */
    uint64_t need = h->judge & skc_outlier_judged(n, parent, ~(uint64_t)0, h->ok);
    *off = *joints = 0;
    if (need & ~skc_outlier_judged(n, parent, settled, h->ok))
        return 0;
    uint64_t judged, fits;
    struct skc_pose hp[SKC_MAX_SENSORS];
    skc_outlier_held_poses(h, n, hp);
    struct resid res;
    resid_init(&res, parent, joint, hp);
    *off = need & suspects(n, parent, joint, settled, h->ok, hp, &res, &judged, &fits);
    /* as skc_outlier_frame: a joint far off that no refused sample explains */
    for (int j = 0; j < n; j++) {
        int p = parent[j];
        if ((judged & one << j) && (need & (one << j | one << p)) &&
            !(*off & (one << j | one << p)) && resid_far(&res, j, SKC_OUTLIER_K))
            *joints |= one << j;
    }
    return 1;
}

void skc_outlier_release(struct skc_outlier *o, int k)
{
    o->held[k] = o->held[--o->n_held];
}

void skc_outlier_held_poses(const struct skc_outlier_held *h, int n, struct skc_pose *pose)
{
    for (int i = 0; i < n; i++) {
        if (!(h->ok >> i & 1u))
            continue;
        double q[4], m = 0.0;
        for (int a = 0; a < 4; a++) {
            q[a] = (double)h->pose[i].q[a];
            m += q[a] * q[a];
        }
        for (int a = 0; a < 4; a++)
            q[a] /= sqrt(m);
        skc_quat_to_matrix(q, pose[i].R);
        for (int a = 0; a < 3; a++)
            pose[i].t[a] = (double)h->pose[i].t[a];
    }
}
