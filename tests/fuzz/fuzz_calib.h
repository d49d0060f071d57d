/*
** fuzz_calib.h: invariants of a calibrator, whatever filled it (the stream
** harness's bytes, the checkpoint harness's image): counters that add up,
** pairs that hold only frames their sensors gave (given: only tree edges),
** finite accumulators; and after skc_calib_solve a valid tree (parents
** first, components), well-formed joints, finite or NaN results, both
** reports written.
*/
#ifndef SKELCAL_FUZZ_CALIB_H
#define SKELCAL_FUZZ_CALIB_H

#include "fuzz_common.h"

#include <stdio.h>

#include "skelcal/calib.h"
#include "skelcal/report.h"

static inline void fz_check_calib(const struct skc_calib *c)
{
    FZ_CHECK(c->n >= 0 && c->n <= SKC_MAX_SENSORS);
    uint64_t rej = 0, cor = 0, rsum = 0, csum = 0;
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        rsum += c->rejected[r];
        csum += c->corrected[r];
    }
    uint64_t accepted[SKC_MAX_SENSORS];
    for (int i = 0; i < c->n; i++) {
        const struct skc_sensor *s = &c->sensor[i];
        FZ_CHECK(s->rejected <= s->samples);
        FZ_CHECK(s->corrected <= s->samples - s->rejected);
        FZ_CHECK(s->given_parent >= -1 && s->given_parent < c->n && s->given_parent != i);
        accepted[i] = s->samples - s->rejected;
        FZ_CHECK(accepted[i] >= s->corrected);
        rej += s->rejected;
        cor += s->corrected;
        FZ_CHECK(strnlen(s->name, SKC_NAME_MAX) > 0 && strnlen(s->name, SKC_NAME_MAX) < SKC_NAME_MAX);
    }
    FZ_CHECK(rej == rsum && cor == csum);
    FZ_CHECK(c->n == SKC_MAX_SENSORS || (c->last_present >> c->n) == 0);
    for (int i = 0; i < c->n; i++)
        if (c->last_present >> i & 1u) {
            FZ_CHECK(fz_all_finite(c->last[i].t, 3));
            FZ_CHECK(fz_is_rotation(c->last[i].R, 1e-9));
        }
    for (int j = 1; j < c->n; j++)
        for (int i = 0; i < j; i++) {
            const struct skc_pair *p = &c->pair[skc_calib_pair_index(i, j)];
            FZ_CHECK(p->n <= c->frames);
            FZ_CHECK(p->n <= accepted[i] && p->n <= accepted[j]);
            if (c->mode == SKC_HIER_GIVEN && c->sensor[i].given_parent != j &&
                c->sensor[j].given_parent != i)
                FZ_CHECK(p->n == 0);
            FZ_CHECK(fz_all_finite(p->A, 21) && fz_all_finite(p->b, 6) && isfinite(p->dd));
        }
}

static inline void fz_check_solved(const struct skc_calib *c, FILE *sink)
{
    const struct skc_tree *t = &c->tree;
    FZ_CHECK(t->n == c->n);
    FZ_CHECK(t->root >= 0 && t->root < t->n && t->parent[t->root] < 0);
    FZ_CHECK(t->components >= 1 && t->components <= t->n);
    int seen[SKC_MAX_SENSORS] = {0};
    for (int k = 0; k < t->n; k++) {
        int b = t->order[k];
        FZ_CHECK(b >= 0 && b < t->n && !seen[b]);
        seen[b] = 1;
        FZ_CHECK(t->parent[b] < 0 || seen[t->parent[b]]); /* parents first */
        FZ_CHECK(t->component[b] >= 0 && t->component[b] < t->components);
        if (t->parent[b] >= 0)
            FZ_CHECK(t->component[t->parent[b]] == t->component[b]);
    }
    if (c->mode == SKC_HIER_GIVEN)
        for (int i = 0; i < c->n; i++)
            FZ_CHECK(t->parent[i] == c->sensor[i].given_parent);
    for (int i = 0; i < c->n; i++) {
        const struct skc_joint *j = &c->joint[i];
        int p = t->parent[i];
        if (p < 0)
            continue;
        FZ_CHECK(j->n == c->pair[skc_calib_pair_index(i, p)].n);
        for (int k = 0; k < 6; k++) {
            FZ_CHECK(isfinite(j->sv[k]) && j->sv[k] >= 0.0);
            if (k)
                FZ_CHECK(j->sv[k] <= j->sv[k - 1] * (1.0 + 1e-9) + 1e-300);
        }
        switch (j->type) {
        case SKC_JOINT_UNDETERMINED:
            FZ_CHECK(j->why != NULL);
            break;
        case SKC_JOINT_HINGE:
            FZ_CHECK(j->rank == 5);
            FZ_CHECK(fabs(sqrt(j->axis_c[0] * j->axis_c[0] + j->axis_c[1] * j->axis_c[1] +
                               j->axis_c[2] * j->axis_c[2]) - 1.0) < 1e-6);
            /* fall through */
        case SKC_JOINT_BALL:
            FZ_CHECK(j->why == NULL);
            FZ_CHECK(j->type == SKC_JOINT_HINGE || j->rank == 6);
            FZ_CHECK(j->n >= SKC_MIN_FRAMES);
            FZ_CHECK(fz_all_finite(j->c, 3) && fz_all_finite(j->l, 3));
            FZ_CHECK(isfinite(j->rms_m) && j->rms_m >= 0.0);
            FZ_CHECK(!isnan(j->sigma_m) && j->sigma_m >= 0.0);
            break;
        default:
            FZ_CHECK(!"unknown joint type");
        }
    }
    for (int b = 0; b < c->n; b++) {
        double v[3], e[3];
        if (skc_calib_placement(c, b, v) == SKC_OK)
            FZ_CHECK(fz_all_finite(v, 3));
        double r = skc_calib_last_residual(c, b, e);
        FZ_CHECK(isnan(r) || (isfinite(r) && r >= 0.0));
        for (int k = 0; k < c->n; k++) {
            double d = skc_calib_joint_distance(c, b, b, k);
            FZ_CHECK(isnan(d) || (isfinite(d) && d >= 0.0));
        }
    }
    FZ_CHECK(skc_report_json(sink, c, NULL) == SKC_OK);
    FZ_CHECK(skc_report_table(sink, c) == SKC_OK);
}

#endif
