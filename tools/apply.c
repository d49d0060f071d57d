/* apply.c: a take through an earlier skeleton (tools/apply.h). */
#include "apply.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "replay.h"
#include "skelcal/stream.h"

int skc_apply_begin(struct skc_calib *take, const struct skc_calib *skel,
                    const char *const *names, int n_names, char *err, size_t errcap)
{
    skc_calib_init(take, SKC_HIER_GIVEN);
    take->slip.enabled = 0;
    for (int i = 0; i < skel->n; i++) {
        int idx;
        if (skc_calib_sensor(take, skel->sensor[i].name, &idx) != SKC_OK || idx != i) {
            snprintf(err, errcap, "the skeleton's sensor %s", skel->sensor[i].name);
            return -1;
        }
    }
    for (int i = 0; i < skel->n; i++)
        if (skc_calib_set_parent(take, i, skel->tree.parent[i]) != SKC_OK) {
            snprintf(err, errcap, "the skeleton's tree at %s", skel->sensor[i].name);
            return -1;
        }
    for (int i = 0; i < n_names; i++)
        if (skc_calib_find(take, names[i]) < 0) {
            snprintf(err, errcap, "sensor %s is not in the skeleton", names[i]);
            return -2;
        }
    return 0;
}

int skc_apply_end(struct skc_apply *a, const struct skc_calib *skel, const char *path,
                  char *err, size_t errcap)
{
    struct skc_calib *t = &a->take;
    if (t->n > skel->n) {
        snprintf(err, errcap, "%s: sensor %s is not in the skeleton", path,
                 t->sensor[skel->n].name);
        return -2;
    }
    for (int i = 0; i < skel->n; i++)
        if (t->sensor[i].samples == 0) {
            snprintf(err, errcap, "%s: the skeleton's sensor %s is not in the take", path,
                     skel->sensor[i].name);
            return -2;
        }
    if (t->frames == 0) {
        snprintf(err, errcap, "%s: no usable frames", path);
        return -1;
    }
    if (skc_calib_solve(t) != SKC_OK) { /* folds any pending pair terms */
        snprintf(err, errcap, "%s: the take's own solve failed", path);
        return -1;
    }
    return 0;
}

int skc_apply_take(struct skc_apply *a, const struct skc_calib *skel, const char *path,
                   const struct skc_capture_meta *meta, const char *format,
                   const struct skc_driver_opts *opts, const char *const *names, int n_names,
                   double rate_hz, char *err, size_t errcap)
{
    static struct skc_stream st;
    a->n_moved = 0;
    memset(&a->unused, 0, sizeof a->unused);
    int rc = skc_apply_begin(&a->take, skel, names, n_names, err, errcap);
    if (rc == -2) {
        char why[256];
        snprintf(why, sizeof why, "%s", err);
        snprintf(err, errcap, "%s: %s", path, why);
    }
    if (rc != 0)
        return rc;
    if (skc_stream_init(&st, &a->take, format, opts, names, n_names, rate_hz) != SKC_OK) {
        snprintf(err, errcap, "format %s", format);
        return -1;
    }
    if (skc_replay_feed(&st, path, meta, err, errcap) != 0)
        return -1;
    skc_cli_unused(&st, &a->unused);
    return skc_apply_end(a, skel, path, err, errcap);
}

void skc_apply_counts(struct skc_calib *skel, const struct skc_calib *t)
{
    skel->frames = t->frames;
    skel->first_time_s = t->first_time_s;
    skel->last_time_s = t->last_time_s;
    memcpy(skel->rejected, t->rejected, sizeof skel->rejected);
    memcpy(skel->corrected, t->corrected, sizeof skel->corrected);
    for (int i = 0; i < skel->n; i++) {
        skel->sensor[i].samples = t->sensor[i].samples;
        skel->sensor[i].rejected = t->sensor[i].rejected;
        skel->sensor[i].corrected = t->sensor[i].corrected;
    }
}

double skc_apply_rms(const struct skc_replay_out *o, int k)
{
    return o->j_frames[k] ? sqrt(o->j_sum2[k] / (double)o->j_frames[k]) : (double)NAN;
}

void skc_apply_fit_json(FILE *f, const void *ctx)
{
    const struct skc_apply_fit *x = ctx;
    const struct skc_calib *c = x->skel;
    const struct skc_replay_out *o = x->stats;
    fputs("  \"fit\": [", f);
    int first = 1;
    for (int k = 0; k < c->n; k++) {
        const struct skc_apply_joint *j = &x->a->j[k];
        if (j->child < 0)
            continue;
        fputs(first ? "\n    {\"child\": " : ",\n    {\"child\": ", f);
        first = 0;
        skc_report_json_str(f, c->sensor[k].name);
        fputs(", \"parent\": ", f);
        skc_report_json_str(f, c->sensor[j->parent].name);
        fprintf(f, ", \"frames\": %llu, \"rms_m\": %.10g, \"max_m\": %.10g, \"worst_time_s\": %.10g,\n"
                   "     \"shift_child_m\": [%.10g, %.10g, %.10g], \"shift_parent_m\": [%.10g, %.10g, %.10g], "
                   "\"tolerance_m\": %.10g, \"fits\": %s}",
                (unsigned long long)o->j_frames[k], skc_apply_rms(o, k), o->j_max_m[k],
                o->j_worst_s[k], j->dc[0], j->dc[1], j->dc[2], j->dl[0], j->dl[1], j->dl[2],
                j->tol_m, j->fits ? "true" : "false");
    }
    fputs("],\n  \"moved\": [", f);
    for (int m = 0; m < x->a->n_moved; m++) {
        const struct skc_apply_moved *mv = &x->a->moved[m];
        fputs(m ? ",\n    {\"sensor\": " : "\n    {\"sensor\": ", f);
        skc_report_json_str(f, c->sensor[mv->sensor].name);
        fprintf(f, ", \"shift_m\": %.10g, \"shift_sensor_m\": [%.10g, %.10g, %.10g], \"reestimated\": %s}",
                mv->shift_m, mv->shift[0], mv->shift[1], mv->shift[2],
                mv->reestimated ? "true" : "false");
    }
    fputs("],\n", f);
}

/* One side of joint k re-estimated with the other held: the rows of the
** normal equations A x = b for that side, whose diagonal block is n I. */
static void side(const struct skc_pair *p, const struct skc_joint *j, int child_side, double out[3])
{
    double A[36];
    skc_pair_unpack(p, A);
    double n = (double)p->n;
    int r0 = child_side ? 0 : 3, c0 = child_side ? 3 : 0;
    const double *held = child_side ? j->l : j->c;
    for (int i = 0; i < 3; i++) {
        double s = p->b[r0 + i];
        for (int k = 0; k < 3; k++)
            s -= A[(r0 + i) * 6 + c0 + k] * held[k];
        out[i] = s / n;
    }
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* Sensor s's side of joint k (k's child side when s == k): its delta. */
static const double *side_delta(const struct skc_apply *a, int s, int k)
{
    return a->j[k].child == s ? a->j[k].dc : a->j[k].dl;
}

void skc_apply_check(struct skc_apply *a, struct skc_calib *skel, int reestimate)
{
    const struct skc_calib *t = &a->take;
    int n = skel->n;
    double c_new[SKC_MAX_SENSORS][3], l_new[SKC_MAX_SENSORS][3];
    for (int k = 0; k < n; k++) {
        struct skc_apply_joint *aj = &a->j[k];
        memset(aj, 0, sizeof *aj);
        aj->child = -1;
        int p = skel->tree.parent[k];
        const struct skc_joint *j = &skel->joint[k];
        if (p < 0 || j->type == SKC_JOINT_UNDETERMINED)
            continue;
        struct skc_pair pr;
        skc_calib_joint_pair(t, k, p, &pr);
        if (pr.n == 0)
            continue;
        aj->child = k;
        aj->parent = p;
        aj->frames = pr.n;
        side(&pr, j, 1, c_new[k]);
        side(&pr, j, 0, l_new[k]);
        for (int i = 0; i < 3; i++) {
            aj->dc[i] = c_new[k][i] - j->c[i];
            aj->dl[i] = l_new[k][i] - j->l[i];
        }
        double sig = isfinite(j->sigma_m) ? j->sigma_m : 0.0;
        aj->tol_m = fmax(SKC_RETAPE_MIN_M, SKC_RETAPE_K * sig);
        aj->fits = norm3(aj->dc) <= aj->tol_m && norm3(aj->dl) <= aj->tol_m;
    }
    /* Attribution: a moved sensor misfits on every joint it has, and its own
    ** sides all show the same shift; a neighbour's side of the shared joint
    ** shows it only averaged over their relative rotation. Greedy: the
    ** sensor with most misfits (then the largest smallest shift) explains its
    ** joints; repeat while a misfit is unexplained. */
    int explained[SKC_MAX_SENSORS] = {0}, chosen[SKC_MAX_SENSORS] = {0};
    for (;;) {
        int best = -1, best_count = 0;
        double best_min = 0.0;
        for (int s = 0; s < n; s++) {
            if (chosen[s])
                continue;
            int count = 0, all = 1, fresh = 0;
            double mn = (double)INFINITY;
            for (int k = 0; k < n; k++) {
                if (a->j[k].child < 0 || (k != s && a->j[k].parent != s))
                    continue;
                if (a->j[k].fits) {
                    all = 0;
                    break;
                }
                count++;
                fresh |= !explained[k];
                mn = fmin(mn, norm3(side_delta(a, s, k)));
            }
            if (!all || count == 0 || !fresh)
                continue;
            if (count > best_count || (count == best_count && mn > best_min)) {
                best = s;
                best_count = count;
                best_min = mn;
            }
        }
        if (best < 0)
            break;
        chosen[best] = 1;
        struct skc_apply_moved *m = &a->moved[a->n_moved++];
        memset(m, 0, sizeof *m);
        m->sensor = best;
        int cnt = 0;
        for (int k = 0; k < n; k++) {
            if (a->j[k].child < 0 || (k != best && a->j[k].parent != best))
                continue;
            explained[k] = 1;
            const double *d = side_delta(a, best, k);
            for (int i = 0; i < 3; i++)
                m->shift[i] += d[i];
            cnt++;
        }
        for (int i = 0; i < 3; i++)
            m->shift[i] /= cnt;
        m->shift_m = norm3(m->shift);
        if (!reestimate)
            continue;
        m->reestimated = 1;
        for (int k = 0; k < n; k++) {
            if (a->j[k].child < 0)
                continue;
            if (k == best)
                memcpy(skel->joint[k].c, c_new[k], sizeof c_new[k]);
            else if (a->j[k].parent == best)
                memcpy(skel->joint[k].l, l_new[k], sizeof l_new[k]);
        }
    }
}
