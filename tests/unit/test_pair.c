/*
** test_pair.c: the O(1) accumulators against the stacked system they stand
** for, and the streaming solve against LAPACK's SVD of that stacked 3n x 6
** system on the same frames (the paper's batch method).
*/
#include "testutil.h"

#include <lapacke.h>

#include "bench/pair_ref.h"
#include "skelcal/joint.h"
#include "skelcal/pair.h"
#include "sim/rng.h"
#include "synth.h"

enum { NF = 600 };

/* Frames of a two-body synthetic joint (body 1 child of body 0), the
** accumulators of pair (child = 1, parent = 0) and the stacked Q, d. */
static void make(struct synth *s, int nf, struct skc_pair *p, double *Q, double *d)
{
    skc_pair_reset(p);
    for (int k = 0; k < nf; k++) {
        struct skc_pose pose[2];
        synth_pair_frame(s, 0.05 * k, p, pose);
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) {
                Q[6 * (3 * k + i) + j] = pose[1].R[3 * i + j];
                Q[6 * (3 * k + i) + 3 + j] = -pose[0].R[3 * i + j];
            }
            d[3 * k + i] = pose[0].t[i] - pose[1].t[i];
        }
    }
}

static void test_accumulators_equal_stacked_sums(void **state)
{
    (void)state;
    static double Q[3 * NF * 6], d[3 * NF];
    struct synth s;
    synth_init(&s, 2, 7);
    s.noise_pos_m = 0.002;
    s.noise_rot_rad = 0.01;
    struct skc_pair p;
    make(&s, NF, &p, Q, d);
    double A[36];
    skc_pair_unpack(&p, A);
    assert_int_equal(p.n, NF);
    for (int i = 0; i < 6; i++) {
        double bi = 0.0;
        for (int k = 0; k < 3 * NF; k++)
            bi += Q[6 * k + i] * d[k];
        assert_near(p.b[i], bi, 1e-9 * fabs(bi) + 1e-12);
        for (int j = 0; j < 6; j++) {
            double aij = 0.0;
            for (int k = 0; k < 3 * NF; k++)
                aij += Q[6 * k + i] * Q[6 * k + j];
            assert_near(A[6 * i + j], aij, 1e-9 * NF);
        }
    }
    double dd = 0.0;
    for (int k = 0; k < 3 * NF; k++)
        dd += d[k] * d[k];
    assert_near(p.dd, dd, 1e-12 * dd);
}

static void test_merge_sub_swap(void **state)
{
    (void)state;
    static double Q[3 * NF * 6], d[3 * NF];
    struct synth s;
    synth_init(&s, 2, 8);
    struct skc_pair whole, first, second;
    make(&s, NF, &whole, Q, d);
    synth_init(&s, 2, 8);
    make(&s, NF / 3, &first, Q, d);
    /* the rest: the whole minus the first third */
    second = whole;
    skc_pair_sub(&second, &first);
    assert_int_equal(second.n, NF - NF / 3);
    skc_pair_merge(&second, &first);
    for (int i = 0; i < 21; i++)
        assert_near(second.A[i], whole.A[i], 1e-9);
    for (int i = 0; i < 6; i++)
        assert_near(second.b[i], whole.b[i], 1e-9);
    /* swapped twice is the same; swapped solves to the halves exchanged */
    struct skc_pair sw, sw2;
    skc_pair_swap(&whole, &sw);
    skc_pair_swap(&sw, &sw2);
    assert_memory_equal(&sw2, &whole, sizeof whole);
    struct skc_joint j1, j2;
    assert_int_equal(skc_joint_solve(&whole, &j1), SKC_OK);
    assert_int_equal(skc_joint_solve(&sw, &j2), SKC_OK);
    for (int i = 0; i < 3; i++) {
        assert_near(j1.c[i], j2.l[i], 1e-12);
        assert_near(j1.l[i], j2.c[i], 1e-12);
    }
    assert_near(j1.rms_m, j2.rms_m, 1e-12);
    assert_int_equal(skc_pair_packed_index(5, 5), 20);
    assert_int_equal(skc_pair_packed_index(4, 1), skc_pair_packed_index(1, 4));
}

/* x from LAPACK's SVD of the stacked system, minimum norm (dgelss-like). */
static void lapack_solve(double *Q, double *d, int rows, double x[6], double sv[6])
{
    static double U[3 * NF * 6];
    double VT[36], superb[5];
    assert_int_equal(LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'S', 'A', rows, 6, Q, 6, sv, U, 6, VT, 6,
                                    superb),
                     0);
    for (int i = 0; i < 6; i++)
        x[i] = 0.0;
    for (int k = 0; k < 6; k++) {
        if (sv[k] <= 1e-7 * sv[0])
            continue;
        double ud = 0.0;
        for (int r = 0; r < rows; r++)
            ud += U[6 * r + k] * d[r];
        for (int i = 0; i < 6; i++)
            x[i] += ud / sv[k] * VT[6 * k + i];
    }
}

static void test_streaming_solve_matches_lapack_svd(void **state)
{
    (void)state;
    static double Q[3 * NF * 6], d[3 * NF];
    for (int seed = 1; seed <= 20; seed++) {
        struct synth s;
        synth_init(&s, 2, (uint64_t)seed);
        /* magnetic-level noise: a well-conditioned but inexact system */
        s.noise_pos_m = 0.0018;
        s.noise_rot_rad = 0.5 * M_PI / 180.0;
        struct skc_pair p;
        make(&s, NF, &p, Q, d);
        struct skc_joint j;
        assert_int_equal(skc_joint_solve(&p, &j), SKC_OK);
        assert_int_equal(j.type, SKC_JOINT_BALL);
        double x[6], sv[6];
        lapack_solve(Q, d, 3 * NF, x, sv);
        for (int i = 0; i < 3; i++) {
            assert_near(j.c[i], x[i], 1e-9);
            assert_near(j.l[i], x[3 + i], 1e-9);
        }
        for (int k = 0; k < 6; k++)
            assert_near(j.sv[k], sv[k], 1e-9 * sv[0]);
    }
}

static void test_residual_from_accumulators(void **state)
{
    (void)state;
    static double Q[3 * NF * 6], d[3 * NF], Qc[3 * NF * 6];
    struct synth s;
    synth_init(&s, 2, 3);
    s.noise_pos_m = 0.003;
    struct skc_pair p;
    make(&s, NF, &p, Q, d);
    memcpy(Qc, Q, sizeof Q);
    struct skc_joint j;
    assert_int_equal(skc_joint_solve(&p, &j), SKC_OK);
    double x[6];
    memcpy(x, j.c, sizeof j.c);
    memcpy(x + 3, j.l, sizeof j.l);
    double sse = 0.0;
    for (int r = 0; r < 3 * NF; r++) {
        double e = -d[r];
        for (int i = 0; i < 6; i++)
            e += Qc[6 * r + i] * x[i];
        sse += e * e;
    }
    assert_near(skc_pair_sse(&p, x), sse, 1e-9 * sse);
    assert_near(j.rms_m, sqrt(sse / NF), 1e-9);
    /* with 3 mm per coordinate the residual per frame is ~3 mm * sqrt(3) */
    assert_true(j.rms_m > 0.003 && j.rms_m < 0.008);
}

static void test_ill_conditioned_still_agrees(void **state)
{
    /* little motion (0.1 rad): cond(Q) ~ 1e2, cond(A) ~ 1e4; the normal
    ** equations still reproduce LAPACK's stacked SVD to ~1e-9 m relative
    ** to the centre's own uncertainty */
    (void)state;
    static double Q[3 * NF * 6], d[3 * NF];
    struct synth s;
    synth_init(&s, 2, 11);
    s.amp_rad = 0.1;
    s.noise_pos_m = 1e-4;
    struct skc_pair p;
    make(&s, NF, &p, Q, d);
    struct skc_joint j;
    assert_int_equal(skc_joint_solve(&p, &j), SKC_OK);
    double x[6], sv[6];
    lapack_solve(Q, d, 3 * NF, x, sv);
    assert_true(sv[5] / sv[0] < 0.1);
    assert_int_equal(j.type, SKC_JOINT_BALL);
    for (int i = 0; i < 3; i++) {
        assert_near(j.c[i], x[i], 1e-8);
        assert_near(j.l[i], x[3 + i], 1e-8);
    }
}

/* The sums straight from their definition, one frame's Q = [R_a -R_b] and
** d = t_b - t_a at a time: A_ij += sum_k Q_ki Q_kj and b_i += sum_k Q_ki d_k
** (k = 0, 1, 2 in order, from 0), the diagonal blocks the identity the header
** promises. Negation is exact, so these are the doubles skc_pair_add must
** give to the last bit. */
static void reference_add(struct skc_pair *p, const struct skc_pose *a, const struct skc_pose *b)
{
    double Q[3][6], d[3];
    skc_pair_ref_frame(a, b, Q, d);
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++) {
            double s = 0.0;
            if ((i < 3) != (j < 3))
                for (int k = 0; k < 3; k++)
                    s += Q[k][i] * Q[k][j];
            else
                s = i == j ? 1.0 : 0.0;
            p->A[skc_pair_packed_index(i, j)] += s;
        }
    for (int i = 0; i < 6; i++) {
        double s = 0.0;
        for (int k = 0; k < 3; k++)
            s += Q[k][i] * d[k];
        p->b[i] += s;
    }
    double s = 0.0;
    for (int k = 0; k < 3; k++)
        s += d[k] * d[k];
    p->dd += s;
    p->n++;
}

static void random_pose(struct skc_sim_rng *r, struct skc_pose *p)
{
    skc_sim_rng_rotation(r, p->R);
    for (int i = 0; i < 3; i++)
        p->t[i] = 2.0 * skc_sim_rng_uniform(r) - 1.0;
}

static void assert_pairs_identical(const struct skc_pair *x, const struct skc_pair *y)
{
    for (int i = 0; i < 21; i++)
        assert_memory_equal(&x->A[i], &y->A[i], sizeof(double));
    for (int i = 0; i < 6; i++)
        assert_memory_equal(&x->b[i], &y->b[i], sizeof(double));
    assert_memory_equal(&x->dd, &y->dd, sizeof(double));
    assert_int_equal(x->n, y->n);
}

static void test_update_is_the_definition_to_the_bit(void **state)
{
    (void)state;
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 1, 0);
    enum { PAIRS = 4, FRAMES = 50000 };
    struct skc_pair fast[PAIRS], ref[PAIRS];
    for (int q = 0; q < PAIRS; q++) {
        skc_pair_reset(&fast[q]);
        skc_pair_reset(&ref[q]);
    }
    for (int k = 0; k < FRAMES; k++) {
        struct skc_pose a, b;
        random_pose(&r, &a);
        random_pose(&r, &b);
        skc_pair_add(&fast[k % PAIRS], &a, &b);
        reference_add(&ref[k % PAIRS], &a, &b);
    }
    for (int q = 0; q < PAIRS; q++)
        assert_pairs_identical(&fast[q], &ref[q]);
}

static void test_row_update_equals_single_updates(void **state)
{
    (void)state;
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 2, 0);
    enum { S = 33 };
    static struct skc_pair row[S], one[S];
    struct skc_pose pose[S + 1];
    for (int i = 0; i < S; i++) {
        skc_pair_reset(&row[i]);
        skc_pair_reset(&one[i]);
    }
    for (int k = 0; k < 2000; k++) {
        for (int i = 0; i <= S; i++)
            random_pose(&r, &pose[i]);
        uint64_t mask = skc_sim_rng_next(&r);
        int count = (int)(skc_sim_rng_next(&r) % (S + 1));
        skc_pair_add_row(row, pose, mask, count, &pose[S]);
        for (int i = 0; i < count; i++)
            if (mask >> i & 1u)
                skc_pair_add(&one[i], &pose[i], &pose[S]);
    }
    for (int i = 0; i < S; i++)
        assert_pairs_identical(&row[i], &one[i]);
    assert_true(one[0].n > 0 && one[S - 1].n > 0);
}

/* Poses whose products and sums meet exact zeros and ones: rotations by
** multiples of 90 degrees about the axes (entries 0, +-1, some -0) and
** positions on a coarse grid, often equal (d = 0). */
static void grid_pose(struct skc_sim_rng *r, struct skc_pose *p)
{
    static const double c[4] = {1.0, 0.0, -1.0, -0.0}, s4[4] = {0.0, 1.0, -0.0, -1.0};
    int k = (int)(skc_sim_rng_next(r) % 4), axis = (int)(skc_sim_rng_next(r) % 3);
    double R[9] = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    int u = (axis + 1) % 3, v = (axis + 2) % 3;
    R[3 * u + u] = c[k];
    R[3 * v + v] = c[k];
    R[3 * u + v] = -s4[k];
    R[3 * v + u] = s4[k];
    if (skc_sim_rng_next(r) % 2)
        memcpy(p->R, R, sizeof R);
    else
        skc_sim_rng_rotation(r, p->R);
    for (int i = 0; i < 3; i++)
        p->t[i] = 0.25 * (double)((int)(skc_sim_rng_next(r) % 3) - 1);
}

/* Every kernel this CPU runs (skc_pair_kernel: the portable one, AVX2,
** AVX-512F), single and row updates, on random and on grid poses: each sum
** the definition's double to the bit. */
static void test_every_kernel_is_the_definition_to_the_bit(void **state)
{
    (void)state;
    enum { S = 40, FRAMES = 3000, KERNELS = 3 };
    static const int most[KERNELS] = {0, 4, 8};
    static struct skc_pair one[KERNELS][S], row[KERNELS][S], ref[S];
    struct skc_pose pose[S + 1];
    int lanes[KERNELS];
    for (int w = 0; w < KERNELS; w++) {
        lanes[w] = skc_pair_kernel(most[w]);
        struct skc_sim_rng r;
        skc_sim_rng_seed(&r, 15, 9, 0);
        for (int i = 0; i < S; i++) {
            skc_pair_reset(&one[w][i]);
            skc_pair_reset(&row[w][i]);
            if (w == 0)
                skc_pair_reset(&ref[i]);
        }
        for (int k = 0; k < FRAMES; k++) {
            int grid = k % 2;
            for (int i = 0; i <= S; i++)
                (grid ? grid_pose : random_pose)(&r, &pose[i]);
            uint64_t mask = k % 3 ? skc_sim_rng_next(&r) : ~(uint64_t)0;
            int count = k % 5 ? (int)(skc_sim_rng_next(&r) % (S + 1)) : S;
            skc_pair_add_row(row[w], pose, mask, count, &pose[S]);
            for (int i = 0; i < count; i++)
                if (mask >> i & 1u) {
                    skc_pair_add(&one[w][i], &pose[i], &pose[S]);
                    if (w == 0)
                        reference_add(&ref[i], &pose[i], &pose[S]);
                }
        }
        for (int i = 0; i < S; i++) {
            assert_pairs_identical(&one[w][i], &ref[i]);
            assert_pairs_identical(&row[w][i], &ref[i]);
        }
    }
    skc_pair_kernel(SKC_PAIR_WIDEST);
    assert_true(lanes[0] >= 1 && lanes[1] >= lanes[0] && lanes[2] >= lanes[1]);
    print_message("pair kernels: %d, %d and %d lanes\n", lanes[0], lanes[1], lanes[2]);
    assert_true(ref[0].n > 0 && ref[S - 1].n > FRAMES / 10);
}

/* Accumulators that start at -0 (a checkpoint may hold them so: -0 == 0
** passes skc_pair_plausible) and at large values: every kernel gives the
** definition's doubles where a frame adds something and leaves the rest,
** the diagonal blocks' zeros, as they were (-0 stays -0, where the
** definition's + 0.0 would make it +0); the counter carries past 2^32. */
static void test_every_kernel_keeps_what_a_frame_does_not_touch(void **state)
{
    (void)state;
    static const int most[3] = {0, 4, 8};
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 10, 0);
    struct skc_pose pose[3];
    for (int i = 0; i < 3; i++)
        random_pose(&r, &pose[i]);
    struct skc_pair start;
    for (int i = 0; i < 21; i++)
        start.A[i] = i % 3 ? -0.0 : 1e300;
    for (int i = 0; i < 6; i++)
        start.b[i] = i % 2 ? -0.0 : 1e300;
    start.dd = -0.0;
    start.n = ((uint64_t)1 << 32) - 1;
    struct skc_pair ref = start;
    reference_add(&ref, &pose[0], &pose[2]);
    for (int i = 0; i < 6; i++)
        for (int j = i + 1; j < 6; j++)
            if ((i < 3) == (j < 3)) {
                int k = skc_pair_packed_index(i, j);
                ref.A[k] = start.A[k];
            }
    for (int w = 0; w < 3; w++) {
        skc_pair_kernel(most[w]);
        struct skc_pair one = start, row[2] = {start, start};
        skc_pair_add(&one, &pose[0], &pose[2]);
        skc_pair_add_row(row, pose, 1, 2, &pose[2]);
        assert_pairs_identical(&one, &ref);
        assert_pairs_identical(&row[0], &ref);
        assert_pairs_identical(&row[1], &start);
        assert_true(signbit(one.A[skc_pair_packed_index(1, 2)]));
        assert_true(one.n == (uint64_t)1 << 32);
    }
    skc_pair_kernel(SKC_PAIR_WIDEST);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accumulators_equal_stacked_sums),
        cmocka_unit_test(test_merge_sub_swap),
        cmocka_unit_test(test_streaming_solve_matches_lapack_svd),
        cmocka_unit_test(test_residual_from_accumulators),
        cmocka_unit_test(test_ill_conditioned_still_agrees),
        cmocka_unit_test(test_update_is_the_definition_to_the_bit),
        cmocka_unit_test(test_row_update_equals_single_updates),
        cmocka_unit_test(test_every_kernel_is_the_definition_to_the_bit),
        cmocka_unit_test(test_every_kernel_keeps_what_a_frame_does_not_touch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
