/* residual.c: the residual log (include/skelcal/residual.h). */
#include "skelcal/residual.h"

#include <math.h>

skc_status skc_residual_header(FILE *f)
{
    fputs("time_s,joint,parent,residual_m,ex_m,ey_m,ez_m,segment\n", f);
    return ferror(f) ? SKC_ERR_IO : SKC_OK;
}

/* The centres joint i had at time t: the segment before the first later slip
** that restarted it, else the final fit. *segment: slips of i before t. */
static const struct skc_joint *fit_at(const struct skc_calib *c, int i, double t,
                                      struct skc_joint *tmp, int *segment)
{
    const struct skc_slip_event *first = NULL;
    int k_first = 0;
    *segment = 0;
    for (int e = 0; e < c->slip.n_events; e++) {
        const struct skc_slip_event *ev = &c->slip.ev[e];
        if (ev->transient)
            continue; /* fitted as one segment with the frames around it */
        for (int k = 0; k < ev->n_joints; k++) {
            if (ev->before[k].child != i)
                continue;
            if (ev->time_s <= t)
                (*segment)++;
            else if (!first || ev->time_s < first->time_s) {
                first = ev;
                k_first = k;
            }
        }
    }
    if (!first)
        return &c->joint[i];
    const struct skc_slip_segment *sg = &first->before[k_first];
    *tmp = c->joint[i];
    tmp->type = sg->type;
    for (int a = 0; a < 3; a++) {
        tmp->c[a] = sg->c[a];
        tmp->l[a] = sg->l[a];
    }
    return tmp;
}

skc_status skc_residual_frame(FILE *f, const struct skc_calib *fit, double time_s,
                              const struct skc_pose *pose, uint64_t present)
{
    if (!fit->solved)
        return SKC_ERR_ARG;
    for (int k = 0; k < fit->n; k++) {
        int i = fit->tree.order[k], p = fit->tree.parent[i];
        if (p < 0 || !(present >> i & 1u) || !(present >> p & 1u))
            continue;
        struct skc_joint tmp;
        int segment;
        const struct skc_joint *j = fit_at(fit, i, time_s, &tmp, &segment);
        if (j->type == SKC_JOINT_UNDETERMINED)
            continue;
        double e[3], r = skc_joint_residual(j, &pose[i], &pose[p], e);
        fprintf(f, "%.6f,%s,%s,%.9f,%.9f,%.9f,%.9f,%d\n", time_s, fit->sensor[i].name,
                fit->sensor[p].name, r, e[0], e[1], e[2], segment);
    }
    return ferror(f) ? SKC_ERR_IO : SKC_OK;
}
