/*
** sim_out.c: pose CSV v1 and ground-truth JSON writers.
*/
#include "out.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "skelcal/pose.h"
#include "skelcal/report.h"
#include "skelcal/rot.h"

int skc_sim_fmt_double(char *buf, size_t n, double x)
{
    if (x == 0.0)
        x = 0.0; /* -0 prints as 0 */
    int len = 0;
    for (int digits = 15; digits <= 17; digits++) {
        len = snprintf(buf, n, "%.*g", digits, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    return len;
}

/* ---- CSV ---------------------------------------------------------------- */

static void print_noise_comment(const struct skc_sim *sim, FILE *f)
{
    const struct skc_sim_config *c = &sim->cfg;
    fprintf(f, "# noise: preset=%s pos_sigma_m=%g rot_sigma_deg=%g quantize_in=%g skin_m=%g",
            c->preset, c->meas.pos_sigma_m, c->meas.rot_sigma_deg, c->meas.quant_in,
            c->skin_m);
    if (sim->loose_body >= 0)
        fprintf(f, " loose=%s:%g:%s", sim->rig.b[sim->loose_body].name, c->loose_m,
                sim->rig.b[sim->loose_driver].name);
    else
        fprintf(f, " loose=none");
    fprintf(f, " hemisphere=%s dropout=%g slips=%d\n", c->hemi_name[0] ? c->hemi_name : "none",
            c->meas.dropout, sim->nslips);
}

skc_status skc_sim_write_csv(struct skc_sim *sim, FILE *f)
{
    const struct skc_sim_config *c = &sim->cfg;
    fprintf(f, "# skelcal pose CSV v1, simulated by skelcal-sim\n");
    fprintf(f, "# model=%s motion=%s seed=%llu rate_hz=%g frames=%zu sensors=%d placement=%s%s\n",
            skc_sim_model_name(sim), c->motion, (unsigned long long)c->seed, sim->rate_hz,
            sim->frames, sim->rig.n, c->random_placement ? "random" : "nominal",
            (!sim->skel && c->model == SKC_SIM_HUMAN && !c->hinges) ? " no-hinges" : "");
    print_noise_comment(sim, f);
    fprintf(f, "# ground truth: the .truth.json beside this file\n");
    fprintf(f, "time,sensor,x,y,z,qw,qx,qy,qz\n");
    struct skc_sim_frame *fr = malloc(sizeof *fr);
    if (!fr)
        return SKC_ERR_IO;
    sim->dropped = 0;
    for (int i = 0; i < SKC_SIM_MAX_BODIES; i++) {
        sim->flips[i].n = 0;
        sim->flips[i].open_since = -1;
    }
    for (size_t k = 0; k < sim->frames; k++) {
        skc_sim_frame(sim, k, fr);
        skc_sim_note_frame(sim, k, fr);
        char tbuf[48];
        snprintf(tbuf, sizeof tbuf, "%.9f", fr->time_s);
        for (int i = 0; i < sim->rig.n; i++) {
            const struct skc_sim_sample *s = &fr->s[i];
            if (!s->present)
                continue;
            char line[512];
            size_t n = (size_t)snprintf(line, sizeof line, "%s,%s", tbuf, sim->rig.b[i].name);
            const double v[7] = {s->tm[0], s->tm[1], s->tm[2], s->qm[0],
                                 s->qm[1], s->qm[2], s->qm[3]};
            for (int k2 = 0; k2 < 7; k2++) {
                line[n++] = ',';
                n += (size_t)skc_sim_fmt_double(line + n, sizeof line - n, v[k2]);
            }
            line[n++] = '\n';
            fwrite(line, 1, n, f);
        }
    }
    free(fr);
    return ferror(f) ? SKC_ERR_IO : SKC_OK;
}

/* ---- JSON ---------------------------------------------------------------- */

static void jnum(FILE *f, double x)
{
    char b[40];
    if (!isfinite(x)) {
        fputs("null", f);
        return;
    }
    skc_sim_fmt_double(b, sizeof b, x);
    fputs(b, f);
}

static void jvec(FILE *f, const double v[3])
{
    fputc('[', f);
    for (int k = 0; k < 3; k++) {
        if (k)
            fputs(", ", f);
        jnum(f, v[k]);
    }
    fputc(']', f);
}

static void jstr(FILE *f, const char *s)
{
    skc_report_json_str(f, s);
}

/* A member of an object whose members are one a line at indent ind plus
** four spaces: the comma before all but the first, the name, ": ". */
static void jkey(FILE *f, int first, const char *ind, const char *name)
{
    fprintf(f, "%s\n%s    ", first ? "" : ",", ind);
    jstr(f, name);
    fputs(": ", f);
}

/* A joint's truth, its closing brace left to the caller. */
static void jjoint(FILE *f, const char *parent, const struct skc_sim_joint_truth *jt)
{
    fprintf(f, "{\"parent\": ");
    jstr(f, parent);
    fprintf(f, ", \"c_child_m\": ");
    jvec(f, jt->c_child);
    fprintf(f, ", \"c_parent_m\": ");
    jvec(f, jt->c_parent);
}

static size_t slip_frame(const struct skc_sim *sim, double T)
{
    double k = ceil(T * sim->rate_hz);
    size_t kk = k > 0 ? (size_t)k : 0;
    while (kk > 0 && (double)(kk - 1) / sim->rate_hz >= T)
        kk--;
    while ((double)kk / sim->rate_hz < T)
        kk++;
    return kk;
}

static void write_slip(const struct skc_sim *sim, FILE *f, int s, const char *ind)
{
    const struct skc_sim_slip *sl = &sim->slips[s];
    const struct skc_sim_rig *rig = &sim->rig;
    double db[3];
    skc_v3_scale(db, sl->shift_b, sl->shift_m > 0 ? 1.0 / sl->shift_m : 0.0);
    fprintf(f, "{\"sensor\": ");
    jstr(f, rig->b[sl->body].name);
    fprintf(f, ", \"time_s\": ");
    jnum(f, sl->time_s);
    fprintf(f, ", \"frame\": %zu, \"shift_m\": ", slip_frame(sim, sl->time_s));
    jnum(f, sl->shift_m);
    fprintf(f, ",\n%s  \"direction_sensor\": ", ind);
    jvec(f, sl->dir);
    fprintf(f, ", \"direction_bone\": ");
    jvec(f, db);
    fprintf(f, ",\n%s  \"joints_after\": {", ind);
    int first = 1;
    for (int i = 0; i < rig->n; i++) {
        if (rig->b[i].parent < 0 || (i != sl->body && rig->b[i].parent != sl->body))
            continue;
        struct skc_sim_joint_truth jt;
        skc_sim_joint_at(sim, i, sl->time_s, &jt);
        jkey(f, first, ind, rig->b[i].name);
        jjoint(f, rig->b[rig->b[i].parent].name, &jt);
        fputc('}', f);
        first = 0;
    }
    fprintf(f, "\n%s  }}", ind);
}

skc_status skc_sim_write_truth(const struct skc_sim *sim, FILE *f)
{
    const struct skc_sim_config *c = &sim->cfg;
    const struct skc_sim_rig *rig = &sim->rig;
    int n = rig->n;
    fprintf(f, "{\n  \"skelcal_sim_truth\": 1,\n  \"model\": ");
    jstr(f, skc_sim_model_name(sim));
    fprintf(f, ",\n  \"motion\": ");
    jstr(f, c->motion);
    fprintf(f, ",\n  \"seed\": %llu,\n  \"rate_hz\": ", (unsigned long long)c->seed);
    jnum(f, sim->rate_hz);
    fprintf(f, ",\n  \"frames\": %zu,\n  \"duration_s\": ", sim->frames);
    jnum(f, (double)(sim->frames - 1) / sim->rate_hz);
    fprintf(f, ",\n  \"hinges\": %s,\n  \"placement\": \"%s\",\n",
            (!sim->skel && c->model == SKC_SIM_HUMAN && c->hinges) ? "true" : "false",
            c->random_placement ? "random" : "nominal");
    static const double zup[3] = {0, 0, 1}, yup[3] = {0, 1, 0};
    fprintf(f, "  \"world\": {\"up\": ");
    jvec(f, sim->skel ? yup : zup);
    fprintf(f, ", \"transmitter_m\": ");
    jvec(f, c->transmitter);
    fprintf(f, "},\n  \"sensors\": [");
    for (int i = 0; i < n; i++) {
        fputs(i ? ", " : "", f);
        jstr(f, rig->b[i].name);
    }
    fprintf(f, "],\n  \"root\": ");
    jstr(f, rig->b[0].name);

    fprintf(f, ",\n  \"parents\": {");
    for (int i = 0; i < n; i++) {
        jkey(f, i == 0, "", rig->b[i].name);
        if (rig->b[i].parent < 0)
            fputs("null", f);
        else
            jstr(f, rig->b[rig->b[i].parent].name);
    }
    fprintf(f, "\n  },\n  \"joints\": {");
    int first = 1;
    for (int i = 0; i < n; i++) {
        const struct skc_sim_body *b = &rig->b[i];
        if (b->parent < 0)
            continue;
        struct skc_sim_joint_truth jt;
        skc_sim_joint_at(sim, i, -1.0, &jt);
        jkey(f, first, "", b->name);
        first = 0;
        jjoint(f, rig->b[b->parent].name, &jt);
        fprintf(f, ",\n      \"hinge\": %s, \"dof\": %d", b->hinge ? "true" : "false", b->dof);
        if (b->hinge) {
            fprintf(f, ", \"axis_child\": ");
            jvec(f, jt.axis_child);
            fprintf(f, ", \"axis_parent\": ");
            jvec(f, jt.axis_parent);
        }
        if (b->has_range) {
            fprintf(f, ",\n      \"range_deg\": [");
            for (int k = 0; k < 3; k++)
                fprintf(f, "%s[%g, %g]", k ? ", " : "", b->lo_deg[k], b->hi_deg[k]);
            fputc(']', f);
        }
        fputc('}', f);
    }
    fprintf(f, "\n  },\n  \"limbs\": {");
    for (int i = 0; i < n; i++) {
        jkey(f, i == 0, "", rig->b[i].name);
        fputc('[', f);
        int m = 0;
        for (int j = 0; j < n; j++) {
            if (rig->b[j].parent != i)
                continue;
            if (rig->b[i].parent >= 0) {
                fprintf(f, "%s{\"to\": ", m++ ? ", " : "");
                jstr(f, rig->b[j].name);
                fprintf(f, ", \"length_m\": ");
                jnum(f, skc_v3_norm(rig->b[j].joint_p));
                fputc('}', f);
            } else {
                for (int k = j + 1; k < n; k++) {
                    if (rig->b[k].parent != i)
                        continue;
                    fprintf(f, "%s{\"between\": [", m++ ? ", " : "");
                    jstr(f, rig->b[j].name);
                    fputs(", ", f);
                    jstr(f, rig->b[k].name);
                    fprintf(f, "], \"length_m\": ");
                    jnum(f, skc_v3_dist(rig->b[j].joint_p, rig->b[k].joint_p));
                    fputc('}', f);
                }
            }
        }
        fputc(']', f);
    }
    fprintf(f, "\n  },\n  \"placements\": {");
    for (int i = 0; i < n; i++) {
        jkey(f, i == 0, "", rig->b[i].name);
        if (rig->b[i].parent < 0) {
            fputs("null", f);
        } else {
            struct skc_sim_joint_truth jt;
            skc_sim_joint_at(sim, i, -1.0, &jt);
            skc_v3_scale(jt.c_child, jt.c_child, -1.0);
            jvec(f, jt.c_child);
        }
    }
    fprintf(f, "\n  },\n  \"mounts\": {");
    for (int i = 0; i < n; i++) {
        double q[4];
        skc_matrix_to_quat(rig->b[i].mount_R, q);
        jkey(f, i == 0, "", rig->b[i].name);
        fprintf(f, "{\"bone_m\": ");
        jvec(f, rig->b[i].mount_p);
        fprintf(f, ", \"q_bone_sensor\": [");
        for (int k = 0; k < 4; k++) {
            fputs(k ? ", " : "", f);
            jnum(f, q[k]);
        }
        fprintf(f, "], \"joint_clearance_m\": ");
        jnum(f, skc_sim_rig_joint_clearance(rig, i));
        fputc('}', f);
    }
    fprintf(f, "\n  },\n  \"slip\": ");
    if (sim->nslips == 0)
        fputs("null", f);
    else
        write_slip(sim, f, 0, "  ");
    fprintf(f, ",\n  \"slips\": [");
    for (int s = 0; s < sim->nslips; s++) {
        fprintf(f, "%s\n    ", s ? "," : "");
        write_slip(sim, f, s, "    ");
    }
    fprintf(f, "%s],\n", sim->nslips ? "\n  " : "");

    const struct skc_sim_measure *m = &c->meas;
    fprintf(f, "  \"noise\": {\"preset\": ");
    jstr(f, c->preset);
    fprintf(f, ", \"pos_sigma_m\": ");
    jnum(f, m->pos_sigma_m);
    fprintf(f, ", \"rot_sigma_deg\": ");
    jnum(f, m->rot_sigma_deg);
    fprintf(f, ",\n    \"quantize_in\": ");
    jnum(f, m->quant_in);
    fprintf(f, ", \"pos_step_m\": ");
    jnum(f, m->quant_in > 0 ? m->quant_in * 0.0254 / SKC_SIM_QUANT_STEPS : 0.0);
    fprintf(f, ", \"quat_step\": ");
    jnum(f, m->quant_in > 0 ? 1.0 / SKC_SIM_QUANT_STEPS : 0.0);
    fprintf(f, ",\n    \"skin_m\": ");
    jnum(f, c->skin_m);
    fprintf(f, ", \"loose\": ");
    if (sim->loose_body >= 0) {
        fprintf(f, "{\"sensor\": ");
        jstr(f, rig->b[sim->loose_body].name);
        fprintf(f, ", \"driver\": ");
        jstr(f, rig->b[sim->loose_driver].name);
        fprintf(f, ", \"shift_m\": ");
        jnum(f, c->loose_m);
        fprintf(f, ", \"tilt_deg\": ");
        jnum(f, c->loose_m * 1000.0 * 0.5);
        fprintf(f, ", \"direction_bone\": ");
        jvec(f, sim->loose_dir);
        fputc('}', f);
    } else {
        fputs("null", f);
    }
    fprintf(f, ",\n    \"dropout\": ");
    jnum(f, m->dropout);
    fprintf(f, ", \"hemisphere\": ");
    if (c->hemi_name[0])
        jstr(f, c->hemi_name);
    else
        fputs("null", f);
    fprintf(f, "},\n  \"dropped_samples\": %zu,\n  \"hemisphere\": ", sim->dropped);
    if (skc_v3_dot(m->hemi, m->hemi) > 0.0) {
        fprintf(f, "{\"normal\": ");
        jvec(f, m->hemi);
        fprintf(f, ", \"flips\": {");
        int fi = 0;
        for (int i = 0; i < n; i++) {
            const struct skc_sim_flips *fl = &sim->flips[i];
            if (fl->n == 0)
                continue;
            fprintf(f, "%s\n    ", fi++ ? "," : "");
            jstr(f, rig->b[i].name);
            fputs(": [", f);
            for (size_t r = 0; r < fl->n; r++)
                fprintf(f, "%s[%zu, %zu]", r ? ", " : "", fl->r[r][0], fl->r[r][1]);
            fputc(']', f);
        }
        fprintf(f, "%s}}", fi ? "\n  " : "");
    } else {
        fputs("null", f);
    }
    fprintf(f, ",\n  \"source\": ");
    if (sim->skel) {
        const struct skc_sim_skel *sk = sim->skel;
        fprintf(f, "{\"format\": ");
        jstr(f, sk->format);
        fprintf(f, ", \"scale_m_per_unit\": ");
        jnum(f, sk->scale);
        fprintf(f, ", \"file_rate_hz\": ");
        jnum(f, sk->rate_hz);
        fprintf(f, ", \"file_frames\": %zu, \"joints_in_file\": %d,\n    \"joint_drift_m\": ",
                sk->frames, sk->n);
        jnum(f, sim->drift_m);
        fprintf(f, ", \"bones\": {");
        for (int i = 0; i < n; i++) {
            fprintf(f, "%s", i ? ", " : "");
            jstr(f, rig->b[i].name);
            fputs(": ", f);
            jstr(f, sk->name[sim->map[i]]);
        }
        fprintf(f, "}}");
    } else {
        fputs("null", f);
    }
    fprintf(f, "\n}\n");
    return ferror(f) ? SKC_ERR_IO : SKC_OK;
}

static skc_status write_one(struct skc_sim *sim, const char *path, int truth, char *err,
                            size_t errlen)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return SKC_ERR_IO;
    }
    static char buf[1 << 20];
    setvbuf(f, buf, _IOFBF, sizeof buf);
    skc_status st = truth ? skc_sim_write_truth(sim, f) : skc_sim_write_csv(sim, f);
    int e = errno;
    if (fclose(f) != 0 && st == SKC_OK) {
        e = errno;
        st = SKC_ERR_IO;
    }
    if (st != SKC_OK)
        snprintf(err, errlen, "%s: %s", path, strerror(e ? e : EIO));
    return st;
}

skc_status skc_sim_write_files(struct skc_sim *sim, const char *prefix, char *err,
                               size_t errlen)
{
    size_t n = strlen(prefix) + 16;
    char *path = malloc(n);
    if (!path) {
        snprintf(err, errlen, "out of memory");
        return SKC_ERR_IO;
    }
    snprintf(path, n, "%s.csv", prefix);
    skc_status st = write_one(sim, path, 0, err, errlen);
    if (st == SKC_OK) {
        snprintf(path, n, "%s.truth.json", prefix);
        st = write_one(sim, path, 1, err, errlen);
    }
    free(path);
    return st;
}
