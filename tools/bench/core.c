/*
** bench_core: the streaming core's speed and size, each figure beside its
** target and, for the solve, beside the paper's batch method (LAPACK dgesvd
** of the stacked 3n x 6 system) measured in the same run on the same frames.
** Numbers are printed, not asserted: timing belongs here, not in the tests.
*/
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/pair_ref.h"
#include "measure.h"
#include "sim/rng.h"
#include "peer.h"
#include "skelcal/calib.h"
#include "skelcal/joint.h"
#include "skelcal/pair.h"

static uint64_t rng = 88172645463325252ull;
static struct skc_pair pr_blas[4];
static double uniform(void)
{
    return skc_rng_uniform64(&rng);
}

/* A smooth random pose stream for body b at frame k (a rough skeleton: every
** body rotates about its own wandering axis, positions near each other). */
static void pose_at(int b, int k, struct skc_pose *p)
{
    double t = k / 120.0, w = 0.7 + 0.1 * b;
    double ax[3] = {sin(w * t + b), cos(0.3 * w * t + 2 * b), 0.5};
    double n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    for (int i = 0; i < 3; i++)
        ax[i] /= n;
    skc_axis_angle_to_matrix(ax, 1.2 * sin(0.9 * t + b), p->R);
    p->t[0] = 0.3 * sin(0.2 * t + b);
    p->t[1] = 0.1 * b + 0.02 * cos(t);
    p->t[2] = 1.0 + 0.05 * sin(0.5 * t * b);
}

/* The definition, the peer of the pair update: one frame's Q = [R_a -R_b]
** (3 x 6) and d, then A += Q^T Q (upper triangle, 21 sums of 3) and
** b += Q^T d, loops as written (tests/unit/test_pair.c checks skc_pair_add
** against the same sums bit for bit). */
static void definition_add(struct skc_pair *p, const struct skc_pose *a, const struct skc_pose *b)
{
    double Q[3][6], d[3];
    skc_pair_ref_frame(a, b, Q, d);
    double *A = p->A;
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++, A++)
            for (int k = 0; k < 3; k++)
                *A += Q[k][i] * Q[k][j];
    for (int i = 0; i < 6; i++)
        for (int k = 0; k < 3; k++)
            p->b[i] += Q[k][i] * d[k];
    for (int k = 0; k < 3; k++)
        p->dd += d[k] * d[k];
    p->n++;
}

/* The same frame through a BLAS: the rank-3 update by dsyrk, b by dgemv. */
static const struct skc_peer_lib *blas_lib;
static double blas_A[4][36];
static void blas_add(struct skc_pair *p, const struct skc_pose *a, const struct skc_pose *b)
{
    double F[3][6], Q[18], d[3]; /* Q column-major 3 x 6 */
    skc_pair_ref_frame(a, b, F, d);
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < 6; j++)
            Q[3 * j + k] = F[k][j];
    const int n = 6, three = 3, one = 1;
    const double alpha = 1.0;
    double *A = blas_A[p - pr_blas];
    blas_lib->dsyrk("U", "T", &n, &three, &alpha, Q, &three, &alpha, A, &n, 1, 1);
    blas_lib->dgemv("T", &three, &n, &alpha, Q, &three, d, &one, &alpha, p->b, &one, 1);
    p->dd += d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    p->n++;
}

typedef void add_fn(struct skc_pair *, const struct skc_pose *, const struct skc_pose *);

/* ns per update over n updates rotating over 4 accumulators. */
static double bench_update(add_fn *add, struct skc_pair pr[4], long n)
{
    enum { SIDES = 64 };
    static struct skc_pose side[SIDES];
    for (int i = 0; i < SIDES; i++)
        pose_at(i % 8, i, &side[i]);
    for (int i = 0; i < 4; i++)
        skc_pair_reset(&pr[i]);
    double t0 = skc_measure_now_s();
    for (long k = 0; k < n; k++)
        add(&pr[k & 3], &side[k & (SIDES - 1)], &side[(k * 7 + 3) & (SIDES - 1)]);
    double dt = skc_measure_now_s() - t0;
    volatile double sink = pr[0].A[3] + pr[1].b[2] + pr[2].dd + pr[3].A[20];
    (void)sink;
    return dt / (double)n * 1e9;
}

/* Poses of a child/parent pair over nf frames: a ball joint with 2 mm noise. */
static void make_poses(int nf, struct skc_pose *ch, struct skc_pose *par)
{
    const double c[3] = {0.02, -0.03, 0.25}, l[3] = {0.01, 0.2, -0.02};
    for (int k = 0; k < nf; k++) {
        pose_at(1, k, &par[k]);
        double Rrel[9], ax[3] = {sin(0.01 * k), cos(0.013 * k), sin(0.007 * k + 1)};
        double n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        for (int i = 0; i < 3; i++)
            ax[i] /= n;
        skc_axis_angle_to_matrix(ax, 0.9 * sin(0.02 * k), Rrel);
        skc_mat3_mul(par[k].R, Rrel, ch[k].R);
        double X[3], Rc[3];
        skc_mat3_apply(par[k].R, l, X);
        skc_mat3_apply(ch[k].R, c, Rc);
        for (int i = 0; i < 3; i++)
            ch[k].t[i] = X[i] + par[k].t[i] - Rc[i] + 0.002 * (uniform() - 0.5);
    }
}

/* skelcal's way: accumulate, then solve. */
static void stream_solve(int nf, const struct skc_pose *ch, const struct skc_pose *par,
                         struct skc_pair *p, struct skc_joint *j)
{
    skc_pair_reset(p);
    for (int k = 0; k < nf; k++) {
        skc_pair_add(p, &ch[k], &par[k]);
    }
    if (skc_joint_solve(p, j) != SKC_OK)
        exit(1);
}

/* The paper's way (tools/bench/peer.h), or skelcal's normal equations, on library l. */
static void batch_solve(const struct skc_peer_lib *l, enum skc_peer_method how, int nf,
                        const struct skc_pose *ch, const struct skc_pose *par, double *Q,
                        double *d, double *U, double x[6])
{
    size_t rows = 3 * (size_t)nf;
    for (int k = 0; k < nf; k++)
        skc_peer_rows(Q, d, rows, 3 * (size_t)k, ch[k].R, ch[k].t, par[k].R, par[k].t);
    if (skc_peer_solve_on(l, how, Q, d, U, rows, x) != 0)
        exit(1);
}

static void row(const char *what, double v, const char *unit, const char *target)
{
    printf("%-58s %10.3f %-3s %12s\n", what, v, unit, target);
}

static void ratio(const char *what, double x, const char *target)
{
    printf("%-58s %10.1f x   %12s\n", what, x, target);
}

int main(void)
{
    char load[64];
    skc_measure_load(load, sizeof load);
    printf("skelcal core benchmark (SKC_MAX_SENSORS=%d)\nload average at the start: %s\n"
           "clock: %s\n",
           SKC_MAX_SENSORS, load, skc_measure_clock_name());
    static struct skc_peer_lib sys, ob;
    int have_ob = skc_peer_libs_open(&sys, &ob, stdout);
    if (have_ob < 0) {
        fprintf(stderr, "bench_core: the system's LAPACK lacks dgesvd_/dsyev_/dsyrk_/dgemv_\n");
        return 1;
    }
    printf("\n%-58s %14s %12s\n", "measure", "value", "target");

    /* the pair update, best of 3, beside the definition and a BLAS per frame */
    static struct skc_pair pr[4];
    double ns = 1e9, ns_def = 1e9, ns_blas = 1e9;
    blas_lib = have_ob ? &ob : &sys;
    /* both kernels in the same run (the same doubles; skelcal/pair.h) */
    int lanes = skc_pair_kernel(SKC_PAIR_WIDEST), lanes0 = skc_pair_kernel(0);
    double ns0 = 1e9;
    skc_pair_kernel(SKC_PAIR_WIDEST);
    for (int rep = 0; rep < 3; rep++) {
        ns = fmin(ns, bench_update(skc_pair_add, pr, 20000000));
        if (lanes != lanes0) {
            skc_pair_kernel(0);
            ns0 = fmin(ns0, bench_update(skc_pair_add, pr, 20000000));
            skc_pair_kernel(SKC_PAIR_WIDEST);
        }
        ns_def = fmin(ns_def, bench_update(definition_add, pr, 5000000));
        ns_blas = fmin(ns_blas, bench_update(blas_add, pr_blas, 1000000));
    }
    printf("pair kernel: %d doubles an instruction (the portable one: %d)\n", lanes, lanes0);
    row("pair update (skc_pair_add, best of 3 x 20e6)", ns, "ns", "<= 8 ns");
    if (lanes != lanes0)
        row("  the same, the portable kernel", ns0, "ns", "");
    row("  peer: the definition's loops (A += Q^T Q, b += Q^T d)", ns_def, "ns", "");
    ratio("  ratio (definition / skc_pair_add)", ns_def / ns, "");
    char label[96];
    snprintf(label, sizeof label, "  peer: dsyrk + dgemv of the frame's 3 x 6 Q, %s",
             blas_lib->name);
    row(label, ns_blas, "ns", "");
    ratio("  ratio (BLAS per frame / skc_pair_add)", ns_blas / ns, "");

    enum { NF = 10000 };
    static struct skc_pose ch[NF], par[NF];
    make_poses(NF, ch, par);
    struct skc_pair p;
    struct skc_joint j;
    stream_solve(2000, ch, par, &p, &j);
    enum { SOLVES = 200000 };
    double t0 = skc_measure_now_s();
    for (int k = 0; k < SOLVES; k++) {
        p.dd += 1e-12; /* defeat hoisting */
        if (skc_joint_solve(&p, &j) != SKC_OK)
            return 1;
    }
    double us_solve = (skc_measure_now_s() - t0) / SOLVES * 1e6;
    row("joint solve (Jacobi 6x6, type, sigma)", us_solve, "us", "<= 2 us");

    /* all pairs of 32 sensors + MST */
    static struct skc_calib cal;
    skc_calib_init(&cal, SKC_HIER_INFER);
    int m = SKC_MAX_SENSORS < 32 ? SKC_MAX_SENSORS : 32;
    for (int i = 0; i < m; i++) {
        char name[16];
        int idx;
        snprintf(name, sizeof name, "s%d", i);
        if (skc_calib_sensor(&cal, name, &idx) != SKC_OK)
            return 1;
    }
    static struct skc_frame f;
    for (int k = 0; k < 600; k++) {
        f.time_s = k / 120.0;
        f.present = 0;
        for (int i = 0; i < m; i++) {
            struct skc_pose ps;
            pose_at(i, k, &ps);
            struct skc_sample *s = &f.sample[i];
            memset(s, 0, sizeof *s);
            s->time_s = f.time_s;
            s->sensor = (unsigned)i;
            s->form = SKC_ROT_MATRIX;
            memcpy(s->R, ps.R, sizeof ps.R);
            memcpy(s->t_m, ps.t, sizeof ps.t);
            f.present |= (uint64_t)1 << i;
        }
        if (skc_calib_add_frame(&cal, &f) != SKC_OK)
            return 1;
    }
    enum { FULL = 200 };
    t0 = skc_measure_now_s();
    for (int k = 0; k < FULL; k++)
        if (skc_calib_solve(&cal) != SKC_OK)
            return 1;
    double ms_all = (skc_measure_now_s() - t0) / FULL * 1e3;
    snprintf(label, sizeof label, "all %d pairs solved + MST, %d sensors", m * (m - 1) / 2, m);
    row(label, ms_all, "ms", "<= 1.5 ms");
    /* per frame: validation + all-pairs accumulation, best of 3 x 2000 */
    enum { FR = 2000 };
    double us_frame = 1e9, us_pairs = 1e9, us_pairs0 = 1e9;
    static struct skc_pair pairs[SKC_MAX_PAIRS];
    uint64_t all = m < 64 ? ((uint64_t)1 << m) - 1 : ~(uint64_t)0;
    for (int rep = 0; rep < 3; rep++) {
        t0 = skc_measure_now_s();
        for (int k = 0; k < FR; k++) {
            f.time_s = (600 + rep * FR + k) / 120.0;
            for (int i = 0; i < m; i++)
                f.sample[i].time_s = f.time_s;
            if (skc_calib_add_frame(&cal, &f) != SKC_OK)
                return 1;
        }
        us_frame = fmin(us_frame, (skc_measure_now_s() - t0) / FR * 1e6);
        /* the pair loop alone, as skc_calib_add_frame runs it, each kernel */
        for (int w = lanes != lanes0 ? 0 : 1; w <= 1; w++) {
            skc_pair_kernel(w ? SKC_PAIR_WIDEST : 0);
            t0 = skc_measure_now_s();
            for (int k = 0; k < FR; k++)
                for (int jj = 1; jj < m; jj++)
                    skc_pair_add_row(&pairs[jj * (jj - 1) / 2], cal.last, all, jj,
                                     &cal.last[jj]);
            double us = (skc_measure_now_s() - t0) / FR * 1e6;
            if (w)
                us_pairs = fmin(us_pairs, us);
            else
                us_pairs0 = fmin(us_pairs0, us);
        }
    }
    snprintf(label, sizeof label, "frame in (validate %d + %d pair updates)", m, m * (m - 1) / 2);
    row(label, us_frame, "us", "<= 6 us");
    snprintf(label, sizeof label, "  of which the %d pair updates", m * (m - 1) / 2);
    row(label, us_pairs, "us", "");
    if (lanes != lanes0) {
        row("    the same, the portable kernel", us_pairs0, "us", "");
        row("  frame in less the pair updates (validation, slip watch)", us_frame - us_pairs, "us",
            "");
    }
    volatile double sink = pairs[7].A[4];
    (void)sink;

    /* the peers on the same 10,000 frames: stacked SVD and normal equations on
    ** each library, best of 5 each */
    static double Q[3 * NF * 6], d[3 * NF], U[3 * NF * 6];
    double t_stream = 1e9;
    struct peer_run {
        const struct skc_peer_lib *lib;
        enum skc_peer_method how;
        const char *what;
        double t, diff;
    } run[4] = {
        {&sys, SKC_PEER_SVD, "stack + LAPACKE dgesvd (30000x6), netlib", 1e9, 0.0},
        {&ob, SKC_PEER_SVD, "stack + dgesvd (30000x6), OpenBLAS", 1e9, 0.0},
        {&sys, SKC_PEER_NORMAL, "stack + dsyrk + dgemv + dsyev, netlib", 1e9, 0.0},
        {&ob, SKC_PEER_NORMAL, "stack + dsyrk + dgemv + dsyev, OpenBLAS", 1e9, 0.0},
    };
    for (int rep = 0; rep < 5; rep++) {
        t0 = skc_measure_now_s();
        stream_solve(NF, ch, par, &p, &j);
        t_stream = fmin(t_stream, skc_measure_now_s() - t0);
        for (int r = 0; r < 4; r++) {
            if (run[r].lib == &ob && !have_ob)
                continue;
            double x[6];
            t0 = skc_measure_now_s();
            batch_solve(run[r].lib, run[r].how, NF, ch, par, Q, d, U, x);
            run[r].t = fmin(run[r].t, skc_measure_now_s() - t0);
            run[r].diff = 0.0;
            for (int i = 0; i < 3; i++)
                run[r].diff = fmax(run[r].diff, fmax(fabs(x[i] - j.c[i]), fabs(x[3 + i] - j.l[i])));
        }
    }
    row("10,000 frames: accumulate + solve (skelcal)", t_stream * 1e3, "ms", "");
    for (int r = 0; r < 4; r++) {
        if (run[r].lib == &ob && !have_ob) {
            printf("  peer: %-52s not run (no OpenBLAS)\n", run[r].what);
            continue;
        }
        snprintf(label, sizeof label, "  peer: %s", run[r].what);
        row(label, run[r].t * 1e3, "ms", "");
        const char *target = r == 1 ? ">= 20 x" : r == 0 ? ">= 10 x" : "";
        ratio("    ratio (peer / skelcal)", run[r].t / t_stream, target);
        printf("%-58s %10.2e m\n", "    largest centre difference", run[r].diff);
    }
    printf("%-58s %10.1f KiB %11s\n", "sizeof(struct skc_calib)", (double)sizeof cal / 1024.0,
           "<= 256 KiB");
    return 0;
}
