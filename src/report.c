/*
** report.c: the skeleton report as JSON v1 and as a table
** (include/skelcal/report.h). Metres in the JSON, millimetres in the table.
*/
#include "skelcal/report.h"

#include "skelcal/guide.h"

#include <math.h>
#include <string.h>

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; s && *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

void skc_report_json_str(FILE *f, const char *s)
{
    json_str(f, s);
}

static void json_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.10g", v);
    else
        fputs("null", f);
}

static void json_vec(FILE *f, const double *v, int n)
{
    fputc('[', f);
    for (int i = 0; i < n; i++) {
        if (i)
            fputs(", ", f);
        json_num(f, v[i]);
    }
    fputc(']', f);
}

/* 1 when s is a JSON number as a whole: -?digits[.digits][e[+-]digits]. */
static int json_number_text(const char *s)
{
    if (!s)
        return 0;
    if (*s == '-')
        s++;
    if (!(*s >= '0' && *s <= '9'))
        return 0;
    if (*s == '0' && s[1] >= '0' && s[1] <= '9')
        return 0;
    while (*s >= '0' && *s <= '9')
        s++;
    if (*s == '.') {
        if (!(*++s >= '0' && *s <= '9'))
            return 0;
        while (*s >= '0' && *s <= '9')
            s++;
    }
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-')
            s++;
        if (!(*s >= '0' && *s <= '9'))
            return 0;
        while (*s >= '0' && *s <= '9')
            s++;
    }
    return *s == '\0';
}

static void json_kvs(FILE *f, const char *name, const struct skc_kv *kv, int n)
{
    fprintf(f, "  \"%s\": {", name);
    for (int i = 0; i < n; i++) {
        fputs(i ? ", " : "", f);
        json_str(f, kv[i].key);
        fputs(": ", f);
        if (kv[i].number && json_number_text(kv[i].value))
            fputs(kv[i].value, f);
        else
            json_str(f, kv[i].value);
    }
    fputs("},\n", f);
}

static void json_counts(FILE *f, const char *name, const uint64_t *count)
{
    fprintf(f, "  \"%s\": {", name);
    int first = 1;
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        if (!count[r])
            continue;
        fprintf(f, "%s\"%s\": %llu", first ? "" : ", ", skc_pose_reason_str((enum skc_pose_reason)r),
                (unsigned long long)count[r]);
        first = 0;
    }
    fputs("},\n", f);
}

static const char *name_of(const struct skc_calib *c, int i)
{
    return i >= 0 ? c->sensor[i].name : NULL;
}

static void json_joint(FILE *f, const struct skc_calib *c, int i)
{
    const struct skc_joint *j = &c->joint[i];
    fputs("    {\"child\": ", f);
    json_str(f, name_of(c, i));
    fputs(", \"parent\": ", f);
    json_str(f, name_of(c, c->tree.parent[i]));
    fprintf(f, ", \"type\": \"%s\",\n     ", skc_joint_type_str(j->type));
    if (j->type == SKC_JOINT_UNDETERMINED) {
        fputs("\"c_child_m\": null, \"c_parent_m\": null, \"why\": ", f);
        json_str(f, j->why);
    } else {
        fputs("\"c_child_m\": ", f);
        json_vec(f, j->c, 3);
        fputs(", \"c_parent_m\": ", f);
        json_vec(f, j->l, 3);
    }
    fputs(",\n     \"rms_m\": ", f);
    json_num(f, j->rms_m);
    fputs(", \"sigma_m\": ", f);
    json_num(f, j->sigma_m);
    if (j->type == SKC_JOINT_HINGE) {
        fputs(",\n     \"axis_child\": ", f);
        json_vec(f, j->axis_c, 3);
        fputs(", \"axis_parent\": ", f);
        json_vec(f, j->axis_l, 3);
        fprintf(f, ",\n     \"centre_rule\": \"%s\", \"centre_shift_m\": ",
                skc_centre_rule_str(j->rule));
        json_num(f, j->shift_m);
    }
    fputs(",\n     \"singular_values\": ", f);
    json_vec(f, j->sv, 6);
    struct skc_guide g;
    skc_guide_joint(j, SKC_DONE_SIGMA_M, &g);
    fprintf(f, ", \"guidance\": \"%s\", \"frames\": %llu}", skc_guide_state_str(g.state),
            (unsigned long long)j->n);
}

static void json_slip(FILE *f, const struct skc_calib *c, const struct skc_slip_event *ev)
{
    fputs("    {\"sensor\": ", f);
    json_str(f, name_of(c, ev->sensor));
    fputs(", \"time_s\": ", f);
    json_num(f, ev->time_s);
    fputs(", \"detected_s\": ", f);
    json_num(f, ev->detect_s);
    fputs(", \"confirmed_s\": ", f);
    json_num(f, ev->confirm_s);
    fputs(", \"shift_m\": ", f);
    json_num(f, ev->shift_m);
    fputs(", \"shift_sensor_m\": ", f);
    json_vec(f, ev->shift, 3);
    fprintf(f, ", \"found_at_end\": %s", ev->found_at_end ? "true" : "false");
    fprintf(f, ", \"kind\": \"%s\", \"end_s\": ", ev->transient ? "transient" : "slip");
    if (ev->transient)
        json_num(f, ev->end_s);
    else
        fputs("null", f);
    fputs(",\n     \"joints\": [", f);
    for (int k = 0; k < ev->n_joints; k++) {
        char jn[2 * SKC_NAME_MAX + 2];
        snprintf(jn, sizeof jn, "%s-%s", name_of(c, ev->before[k].child),
                 name_of(c, ev->before[k].parent));
        fputs(k ? ", " : "", f);
        json_str(f, jn);
    }
    fputs("],\n     \"segment_before\": [", f);
    for (int k = 0; k < ev->n_joints; k++) {
        const struct skc_slip_segment *sg = &ev->before[k];
        fputs(k ? ",\n       " : "\n       ", f);
        fputs("{\"child\": ", f);
        json_str(f, name_of(c, sg->child));
        fputs(", \"parent\": ", f);
        json_str(f, name_of(c, sg->parent));
        fprintf(f, ", \"type\": \"%s\", \"c_child_m\": ", skc_joint_type_str(sg->type));
        json_vec(f, sg->c, 3);
        fputs(", \"c_parent_m\": ", f);
        json_vec(f, sg->l, 3);
        fputs(", \"rms_m\": ", f);
        json_num(f, sg->rms_m);
        fputs(", \"sigma_m\": ", f);
        json_num(f, sg->sigma_m);
        fprintf(f, ", \"frames\": %llu}", (unsigned long long)sg->frames);
    }
    fputs("]}", f);
}

static void json_body(FILE *f, const struct skc_calib *c, int b)
{
    double pl[3];
    fputs("    {\"sensor\": ", f);
    json_str(f, name_of(c, b));
    fputs(", \"placement_m\": ", f);
    if (skc_calib_placement(c, b, pl) == SKC_OK)
        json_vec(f, pl, 3);
    else
        fputs("null", f);
    fputs(",\n     \"limbs\": [", f);
    int first = 1, root = c->tree.parent[b] < 0;
    for (int k = 0; k < c->n; k++) {
        if (c->tree.parent[k] != b)
            continue;
        if (!root) {
            fprintf(f, "%s{\"to\": ", first ? "" : ", ");
            json_str(f, name_of(c, k));
            fputs(", \"length_m\": ", f);
            json_num(f, skc_calib_joint_distance(c, b, b, k));
            fputc('}', f);
            first = 0;
            continue;
        }
        /* a root has no inboard joint: distances between its joints */
        for (int m = k + 1; m < c->n; m++) {
            if (c->tree.parent[m] != b)
                continue;
            fprintf(f, "%s{\"from\": ", first ? "" : ", ");
            json_str(f, name_of(c, k));
            fputs(", \"to\": ", f);
            json_str(f, name_of(c, m));
            fputs(", \"length_m\": ", f);
            json_num(f, skc_calib_joint_distance(c, b, k, m));
            fputc('}', f);
            first = 0;
        }
    }
    fputs("]}", f);
}

skc_status skc_report_json(FILE *f, const struct skc_calib *c, const struct skc_report_meta *meta)
{
    return skc_report_json_extra(f, c, meta, NULL, NULL);
}

skc_status skc_report_json_extra(FILE *f, const struct skc_calib *c,
                                 const struct skc_report_meta *meta,
                                 void (*extra)(FILE *f, const void *ctx), const void *ctx)
{
    if (!c->solved)
        return SKC_ERR_ARG;
    fputs("{\n  \"skelcal_report\": 1,\n", f);
    if (meta) {
        json_kvs(f, "provenance", meta->provenance, meta->n_provenance);
        json_kvs(f, "settings", meta->settings, meta->n_settings);
    }
    fprintf(f, "  \"frames\": %llu,\n", (unsigned long long)c->frames);
    json_counts(f, "rejected", c->rejected);
    json_counts(f, "corrected", c->corrected);
    if (meta && meta->unused)
        fprintf(f,
                "  \"unused\": {\"time_backwards\": %llu, \"duplicate_sensor\": %llu, "
                "\"sensor_out_of_range\": %llu, \"bad_records\": %llu},\n",
                (unsigned long long)meta->unused->time_backwards,
                (unsigned long long)meta->unused->duplicate_sensor,
                (unsigned long long)meta->unused->sensor_out_of_range,
                (unsigned long long)meta->unused->bad_records);
    if (meta && meta->n_warnings > 0) {
        fputs("  \"warnings\": [", f);
        for (int i = 0; i < meta->n_warnings; i++) {
            fputs(i ? ", " : "", f);
            json_str(f, meta->warnings[i]);
        }
        fputs("],\n", f);
    }
    if (extra)
        extra(f, ctx);
    fprintf(f, "  \"hierarchy\": \"%s\",\n", c->mode == SKC_HIER_GIVEN ? "given" : "inferred");
    fputs("  \"root\": ", f);
    json_str(f, name_of(c, c->tree.root));
    fputs(",\n  \"parents\": {", f);
    for (int i = 0; i < c->n; i++) {
        fputs(i ? ", " : "", f);
        json_str(f, name_of(c, i));
        fputs(": ", f);
        if (c->tree.parent[i] >= 0)
            json_str(f, name_of(c, c->tree.parent[i]));
        else
            fputs("null", f);
    }
    fputs("},\n  \"unconnected\": [", f);
    int first = 1;
    for (int i = 0; i < c->n; i++)
        if (c->tree.component[i] != 0 && c->tree.parent[i] < 0) {
            fputs(first ? "" : ", ", f);
            json_str(f, name_of(c, i));
            first = 0;
        }
    fputs("],\n  \"sensors\": [", f);
    for (int i = 0; i < c->n; i++) {
        const struct skc_sensor *s = &c->sensor[i];
        fputs(i ? ",\n    " : "\n    ", f);
        fputs("{\"name\": ", f);
        json_str(f, s->name);
        fprintf(f, ", \"samples\": %llu, \"rejected\": %llu, \"corrected\": %llu}",
                (unsigned long long)s->samples, (unsigned long long)s->rejected,
                (unsigned long long)s->corrected);
    }
    fputs("],\n  \"joints\": [", f);
    first = 1;
    for (int k = 0; k < c->n; k++) {
        int i = c->tree.order[k];
        if (c->tree.parent[i] < 0)
            continue;
        fputs(first ? "\n" : ",\n", f);
        json_joint(f, c, i);
        first = 0;
    }
    fputs("],\n  \"bodies\": [", f);
    for (int k = 0; k < c->n; k++) {
        fputs(k ? ",\n" : "\n", f);
        json_body(f, c, c->tree.order[k]);
    }
    fputs("],\n  \"slips\": [", f);
    for (int k = 0; k < c->slip.n_events; k++) {
        fputs(k ? ",\n" : "\n", f);
        json_slip(f, c, &c->slip.ev[k]);
    }
    fprintf(f, "],\n  \"slips_detected\": %llu, \"slips_transient\": %llu\n}\n",
            (unsigned long long)c->slip.events, (unsigned long long)c->slip.transient);
    return ferror(f) ? SKC_ERR_IO : SKC_OK;
}

skc_status skc_report_table(FILE *f, const struct skc_calib *c)
{
    if (!c->solved)
        return SKC_ERR_ARG;
    fprintf(f, "frames %llu, sensors %d, hierarchy %s, root %s\n", (unsigned long long)c->frames,
            c->n, c->mode == SKC_HIER_GIVEN ? "given" : "inferred", name_of(c, c->tree.root));
    fprintf(f, "\n%-12s %-12s %-12s %-28s %-28s %8s %8s %7s\n", "joint", "parent", "type",
            "centre in child (mm)", "centre in parent (mm)", "rms mm", "sigma mm", "frames");
    for (int k = 0; k < c->n; k++) {
        int i = c->tree.order[k], p = c->tree.parent[i];
        if (p < 0)
            continue;
        const struct skc_joint *j = &c->joint[i];
        char cc[40] = "-", cl[40] = "-";
        if (j->type != SKC_JOINT_UNDETERMINED) {
            snprintf(cc, sizeof cc, "%8.1f %8.1f %8.1f", 1e3 * j->c[0], 1e3 * j->c[1], 1e3 * j->c[2]);
            snprintf(cl, sizeof cl, "%8.1f %8.1f %8.1f", 1e3 * j->l[0], 1e3 * j->l[1], 1e3 * j->l[2]);
        }
        fprintf(f, "%-12s %-12s %-12s %-28s %-28s %8.2f %8.2f %7llu\n", name_of(c, i),
                name_of(c, p), skc_joint_type_str(j->type), cc, cl, 1e3 * j->rms_m,
                1e3 * j->sigma_m, (unsigned long long)j->n);
        if (j->type == SKC_JOINT_HINGE)
            fprintf(f, "%-12s axis in child %+.3f %+.3f %+.3f, in parent %+.3f %+.3f %+.3f\n", "",
                    j->axis_c[0], j->axis_c[1], j->axis_c[2], j->axis_l[0], j->axis_l[1],
                    j->axis_l[2]);
        if (j->type == SKC_JOINT_HINGE)
            fprintf(f, "%-12s centre by %s, %+.1f mm along the axis from the min-norm point\n", "",
                    skc_centre_rule_str(j->rule), 1e3 * j->shift_m);
        if (j->type == SKC_JOINT_UNDETERMINED)
            fprintf(f, "%-12s undetermined: %s\n", "", j->why);
    }
    fputs("\nlimbs (mm)\n", f);
    for (int b = 0; b < c->n; b++) {
        for (int k = 0; k < c->n; k++) {
            if (c->tree.parent[k] != b)
                continue;
            if (c->tree.parent[b] >= 0) {
                fprintf(f, "  %-12s %s -> %s  %.1f\n", name_of(c, b), name_of(c, b), name_of(c, k),
                        1e3 * skc_calib_joint_distance(c, b, b, k));
                continue;
            }
            for (int m = k + 1; m < c->n; m++)
                if (c->tree.parent[m] == b)
                    fprintf(f, "  %-12s %s <-> %s  %.1f\n", name_of(c, b), name_of(c, k),
                            name_of(c, m), 1e3 * skc_calib_joint_distance(c, b, k, m));
        }
    }
    fputs("\nsensor placements relative to the inboard joint (mm, sensor frame)\n", f);
    for (int b = 0; b < c->n; b++) {
        double pl[3];
        if (skc_calib_placement(c, b, pl) == SKC_OK)
            fprintf(f, "  %-12s %8.1f %8.1f %8.1f\n", name_of(c, b), 1e3 * pl[0], 1e3 * pl[1],
                    1e3 * pl[2]);
    }
    for (int k = 0; k < c->slip.n_events; k++) {
        const struct skc_slip_event *ev = &c->slip.ev[k];
        if (ev->transient)
            fprintf(f, "\ntransient: %s moved %.1f mm from %.2f to %.2f s and came back (found at "
                       "the end); %d joints fitted without those frames\n",
                    name_of(c, ev->sensor), 1e3 * ev->shift_m, ev->time_s, ev->end_s,
                    ev->n_joints);
        else if (ev->found_at_end)
            fprintf(f, "\nslip: %s at %.2f s (found at the end), shift %.1f mm; %d joints refitted\n",
                    name_of(c, ev->sensor), ev->time_s, 1e3 * ev->shift_m, ev->n_joints);
        else
            fprintf(f, "\nslip: %s at %.2f s (detected %.2f s), shift %.1f mm; %d joints restarted\n",
                    name_of(c, ev->sensor), ev->time_s, ev->detect_s, 1e3 * ev->shift_m,
                    ev->n_joints);
    }
    int any = 0;
    for (int r = 0; r < SKC_POSE_REASONS; r++)
        any |= c->rejected[r] || c->corrected[r];
    if (any) {
        fputs("\nsamples", f);
        for (int r = 0; r < SKC_POSE_REASONS; r++) {
            if (c->rejected[r])
                fprintf(f, "  rejected %s: %llu", skc_pose_reason_str((enum skc_pose_reason)r),
                        (unsigned long long)c->rejected[r]);
            if (c->corrected[r])
                fprintf(f, "  corrected %s: %llu", skc_pose_reason_str((enum skc_pose_reason)r),
                        (unsigned long long)c->corrected[r]);
        }
        fputc('\n', f);
    }
    return ferror(f) ? SKC_ERR_IO : SKC_OK;
}
