/* synth.c: exact synthetic skeletons for the core tests (tests/unit/synth.h). */
#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/rng.h"
#include "skelcal/calib.h"

static const double two_pi = 6.283185307179586;

double synth_uniform(uint64_t *s)
{
    return skc_rng_uniform64(s);
}

double synth_normal(uint64_t *s)
{
    double u = synth_uniform(s), v = synth_uniform(s);
    if (u < 1e-300)
        u = 1e-300;
    return sqrt(-2.0 * log(u)) * cos(two_pi * v);
}

static void random_point(uint64_t *r, double lo, double hi, double p[3])
{
    double d[3], n = 0.0;
    for (int i = 0; i < 3; i++) {
        d[i] = synth_normal(r);
        n += d[i] * d[i];
    }
    double len = lo + (hi - lo) * synth_uniform(r);
    for (int i = 0; i < 3; i++)
        p[i] = d[i] / sqrt(n) * len;
}

static void setup(struct synth *s, uint64_t seed)
{
    s->slip_body = -1;
    s->rng = seed * 2654435761u + 1;
    s->amp_rad = 0.7;
    for (int i = 0; i < s->m; i++) {
        random_point(&s->rng, 0.05, 0.40, s->c[i]);
        random_point(&s->rng, 0.05, 0.40, s->l[i]);
        random_point(&s->rng, 1.0, 1.0, s->axis[i]);
        for (int a = 0; a < 3; a++)
            for (int k = 0; k < 2; k++) {
                s->freq[i][a][k] = 0.05 + 0.45 * synth_uniform(&s->rng);
                s->phase[i][a][k] = two_pi * synth_uniform(&s->rng);
            }
    }
}

void synth_init(struct synth *s, int m, uint64_t seed)
{
    memset(s, 0, sizeof *s);
    s->m = m;
    uint64_t r = seed ^ 0x5eed;
    s->parent[0] = -1;
    for (int i = 1; i < m; i++)
        s->parent[i] = (int)(synth_uniform(&r) * i);
    setup(s, seed);
}

void synth_init_human(struct synth *s, uint64_t seed)
{
    static const int par[15] = {-1, 0, 1, 1, 3, 4, 1, 6, 7, 0, 9, 10, 0, 12, 13};
    memset(s, 0, sizeof *s);
    s->m = 15;
    memcpy(s->parent, par, sizeof par);
    setup(s, seed);
}

/* Rotation of joint i at time t relative to its parent (or the root's own). */
static void joint_rotation(const struct synth *s, int i, double t, double R[9])
{
    double w[3];
    for (int a = 0; a < 3; a++)
        w[a] = s->amp_rad * 0.5 *
               (sin(two_pi * s->freq[i][a][0] * t + s->phase[i][a][0]) +
                sin(two_pi * s->freq[i][a][1] * t + s->phase[i][a][1]));
    if (s->still[i]) {
        w[0] = 0.3;
        w[1] = -0.2;
        w[2] = 0.1;
    }
    if (s->hinge[i]) {
        skc_axis_angle_to_matrix(s->axis[i], 1.5 * w[0] + 0.5, R);
        if (s->wobble[i] > 0.0) {
            /* the ball motion less its component along the axis, scaled */
            const double *a = s->axis[i];
            double wa = w[0] * a[0] + w[1] * a[1] + w[2] * a[2], r[3], W[9], T[9];
            for (int k = 0; k < 3; k++)
                r[k] = s->wobble[i] * (w[k] - wa * a[k]);
            double ang = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
            if (ang > 0.0) {
                for (int k = 0; k < 3; k++)
                    r[k] /= ang;
                skc_axis_angle_to_matrix(r, ang, W);
                skc_mat3_mul(R, W, T);
                memcpy(R, T, sizeof T);
            }
        }
        return;
    }
    double ang = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    double ax[3] = {1, 0, 0};
    if (ang > 0)
        for (int a = 0; a < 3; a++)
            ax[a] = w[a] / ang;
    skc_axis_angle_to_matrix(ax, ang, R);
}

void synth_pose(const struct synth *s, double t, struct skc_pose *pose)
{
    for (int i = 0; i < s->m; i++) {
        double Rrel[9];
        joint_rotation(s, i, t, Rrel);
        int p = s->parent[i];
        if (p < 0) {
            memcpy(pose[i].R, Rrel, sizeof Rrel);
            pose[i].t[0] = 0.6 + 0.3 * sin(two_pi * 0.07 * t);
            pose[i].t[1] = -0.4 + 0.2 * cos(two_pi * 0.05 * t);
            pose[i].t[2] = 0.9 + 0.1 * sin(two_pi * 0.11 * t);
            continue;
        }
        double X[3], Rc[3];
        skc_mat3_mul(pose[p].R, Rrel, pose[i].R);
        skc_mat3_apply(pose[p].R, s->l[i], X);
        skc_mat3_apply(pose[i].R, s->c[i], Rc);
        for (int a = 0; a < 3; a++)
            pose[i].t[a] = X[a] + pose[p].t[a] - Rc[a];
    }
}

void synth_samples(struct synth *s, double t, struct skc_sample *out)
{
    struct skc_pose pose[SYNTH_MAX];
    synth_pose(s, t, pose);
    if (s->slip_body >= 0 && t >= s->slip_t && (s->slip_until <= 0 || t < s->slip_until)) {
        double w[3];
        skc_mat3_apply(pose[s->slip_body].R, s->slip_d, w);
        for (int a = 0; a < 3; a++)
            pose[s->slip_body].t[a] += w[a];
    }
    for (int i = 0; i < s->m; i++) {
        struct skc_sample *o = &out[i];
        memset(o, 0, sizeof *o);
        o->time_s = t;
        o->sensor = (unsigned)i;
        o->form = SKC_ROT_QUAT;
        double R[9];
        memcpy(R, pose[i].R, sizeof R);
        if (s->noise_rot_rad > 0) {
            double ax[3], N[9];
            random_point(&s->rng, 1.0, 1.0, ax);
            skc_axis_angle_to_matrix(ax, s->noise_rot_rad * synth_normal(&s->rng), N);
            skc_mat3_mul(pose[i].R, N, R);
        }
        skc_matrix_to_quat(R, o->q);
        for (int a = 0; a < 3; a++)
            o->t_m[a] = pose[i].t[a] + s->noise_pos_m * synth_normal(&s->rng);
    }
}

void synth_pair_frame(struct synth *s, double t, struct skc_pair *p, struct skc_pose pose[2])
{
    struct skc_sample smp[SYNTH_MAX];
    synth_samples(s, t, smp);
    for (int b = 0; b < 2; b++) {
        skc_quat_to_matrix(smp[b].q, pose[b].R);
        memcpy(pose[b].t, smp[b].t_m, sizeof pose[b].t);
    }
    skc_pair_add(p, &pose[1], &pose[0]);
}

void synth_name_all(struct skc_calib *c, int m)
{
    for (int i = 0; i < m; i++) {
        char name[16];
        int idx;
        snprintf(name, sizeof name, "b%d", i);
        if (skc_calib_sensor(c, name, &idx) != SKC_OK || idx != i)
            return; /* the caller's assertions will say so */
    }
}

skc_status synth_feed(struct synth *s, struct skc_calib *c, int frames, int bad_frame)
{
    static struct skc_frame f;
    for (int k = 0; k < frames; k++) {
        synth_samples(s, k / 60.0, f.sample);
        f.time_s = k / 60.0;
        f.present = ((uint64_t)1 << s->m) - 1;
        if (k == bad_frame)
            f.sample[1].q[0] = (double)NAN;
        skc_status st = skc_calib_add_frame(c, &f);
        if (st != SKC_OK)
            return st;
    }
    return SKC_OK;
}
