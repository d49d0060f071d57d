/*
** test_pair_block.c: the single-precision block path (skelcal/pair_block.h)
** against the double path (skc_pair_add) on the same frames: the sums
** themselves, and the joints solved from them over a 1-hour take at 240 Hz,
** exact and noisy; then the calibrator's own sums against skc_pair_add,
** equal in the default build and within the float bounds in a build with
** SKC_PAIR_FLOAT_BLOCK=1 (make test-float).
*/
#include "testutil.h"

#include "skelcal/calib.h"
#include "skelcal/joint.h"
#include "skelcal/pair.h"
#include "skelcal/pair_block.h"
#include "synth.h"

enum { M = 5, NP = M * (M - 1) / 2 };

static int slot(int i, int j)
{
    return j * (j - 1) / 2 + i; /* i < j, as skc_calib_pair_index */
}

/* Poses of frame k of s at 240 Hz: exact, or with the noise set in s. */
static void frame_poses(struct synth *s, long k, struct skc_pose *pose)
{
    double t = (double)k / 240.0;
    if (s->noise_pos_m == 0.0 && s->noise_rot_rad == 0.0) {
        synth_pose(s, t, pose);
        return;
    }
    struct skc_sample smp[SYNTH_MAX];
    synth_samples(s, t, smp);
    for (int b = 0; b < s->m; b++) {
        skc_quat_to_matrix(smp[b].q, pose[b].R);
        memcpy(pose[b].t, smp[b].t_m, sizeof pose[b].t);
    }
}

/* Both paths over nf frames, all pairs. Every 997th frame loses sensor 3
** (a new block mask twice), so the fold on a mask change runs too. */
static struct skc_pair_blocks blocks;
static void run_both(struct synth *s, long nf, struct skc_pair *dbl, struct skc_pair *flt)
{
    static const uint64_t one = 1;
    for (int k = 0; k < NP; k++) {
        skc_pair_reset(&dbl[k]);
        skc_pair_reset(&flt[k]);
    }
    skc_pair_blocks_init(&blocks);
    struct skc_pose pose[SYNTH_MAX];
    for (long f = 0; f < nf; f++) {
        frame_poses(s, f, pose);
        uint64_t ok = (one << M) - 1;
        if (f % 997 == 0)
            ok &= ~(one << 3);
        skc_pair_blocks_frame(&blocks, flt, M, ok, pose);
        for (int j = 1; j < M; j++)
            for (int i = 0; i < j; i++)
                if ((ok & one << i) && (ok & one << j)) {
                    skc_pair_add(&dbl[slot(i, j)], &pose[i], &pose[j]);
                    skc_pair_blocks_add(&blocks, slot(i, j), i, j);
                }
    }
    skc_pair_blocks_flush(&blocks, flt, M);
}

/* The sums: counts and diagonal blocks exact, the rest within the bounds of
** pair_block.h (per frame: A 1.9e-6, b 1.9e-6 (|delta| + |D0|), dd likewise). */
static void test_sums_match_double(void **state)
{
    (void)state;
    struct synth s;
    synth_init(&s, M, 11);
    s.noise_pos_m = 0.001;
    s.noise_rot_rad = 0.005;
    struct skc_pair dbl[NP], flt[NP];
    const long nf = 5000;
    run_both(&s, nf, dbl, flt);
    int differ = 0;
    for (int k = 0; k < NP; k++) {
        assert_int_equal(flt[k].n, dbl[k].n);
        double n = (double)dbl[k].n;
        for (int i = 0; i < 6; i++)
            for (int j = i; j < 6; j++) {
                int q = skc_pair_packed_index(i, j);
                if ((i < 3) == (j < 3))
                    assert_true(flt[k].A[q] == dbl[k].A[q]);
                else
                    assert_near(flt[k].A[q], dbl[k].A[q], 2e-6 * n);
                differ |= flt[k].A[q] != dbl[k].A[q];
            }
        for (int i = 0; i < 6; i++)
            assert_near(flt[k].b[i], dbl[k].b[i], 2e-6 * n * 2.0);
        assert_near(flt[k].dd, dbl[k].dd, 2e-6 * n * 4.0);
        assert_true(skc_pair_plausible(&flt[k]));
    }
    assert_true(differ); /* the float path did run in float */
}

/* Centres (both frames) of every tree joint, float path against double. */
static double centre_gap(const struct synth *s, const struct skc_pair *dbl,
                         const struct skc_pair *flt, double *rms_gap)
{
    double worst = 0.0;
    *rms_gap = 0.0;
    for (int b = 1; b < M; b++) {
        int p = s->parent[b], i = b < p ? b : p, j = b < p ? p : b;
        struct skc_joint jd, jf;
        assert_int_equal(skc_joint_solve(&dbl[slot(i, j)], &jd), SKC_OK);
        assert_int_equal(skc_joint_solve(&flt[slot(i, j)], &jf), SKC_OK);
        assert_int_equal(jd.type, jf.type);
        assert_int_not_equal(jd.type, SKC_JOINT_UNDETERMINED);
        for (int a = 0; a < 3; a++)
            worst = fmax(worst, fmax(fabs(jd.c[a] - jf.c[a]), fabs(jd.l[a] - jf.l[a])));
        *rms_gap = fmax(*rms_gap, fabs(jd.rms_m - jf.rms_m));
    }
    return worst;
}

/* An hour at 240 Hz (864,000 frames, all 10 pairs of 5 bodies). */
enum { HOUR = 240 * 3600 };

static struct skc_pair hd[NP], hf[NP];

static void test_hour_exact(void **state)
{
    (void)state;
    struct synth s;
    synth_init(&s, M, 5);
    run_both(&s, HOUR, hd, hf);
    double rms_gap, gap = centre_gap(&s, hd, hf, &rms_gap);
    print_message("exact hour: centres within %.3g m of the double path, rms within %.3g m\n",
                  gap, rms_gap);
    assert_true(gap <= 1e-6);
    assert_true(rms_gap <= 1e-4);
}

static void test_hour_noisy(void **state)
{
    (void)state;
    struct synth s;
    synth_init(&s, M, 6);
    s.noise_pos_m = 0.001;
    s.noise_rot_rad = 0.005;
    run_both(&s, HOUR, hd, hf);
    double rms_gap, gap = centre_gap(&s, hd, hf, &rms_gap);
    print_message("noisy hour: centres within %.3g m of the double path, rms within %.3g m\n",
                  gap, rms_gap);
    assert_true(gap <= 1e-5);
    assert_true(rms_gap <= 1e-5);
}

/* The calibrator's sums (whichever path this build compiled) against
** skc_pair_add on the poses it accepted, both modes. */
/* The largest difference per frame between the calibrator's sums and the
** reference's, pair by pair (their frame counts must be the same). */
static double sums_gap(const struct skc_pair *got, const struct skc_pair *ref, int np)
{
    double worst = 0.0;
    for (int k = 0; k < np; k++) {
        const struct skc_pair *p = &got[k];
        assert_int_equal(p->n, ref[k].n);
        double n = (double)ref[k].n;
        for (int q = 0; q < 21; q++)
            worst = fmax(worst, fabs(p->A[q] - ref[k].A[q]) / (n + 1.0));
        for (int q = 0; q < 6; q++)
            worst = fmax(worst, fabs(p->b[q] - ref[k].b[q]) / (n + 1.0));
        worst = fmax(worst, fabs(p->dd - ref[k].dd) / (n + 1.0));
    }
    return worst;
}

/* The calibrator on s's bodies (m of them): named, and the hierarchy
** given (s's parents) or inferred from body 0. */
static void calib_start(struct skc_calib *c, const struct synth *s, int m, enum skc_hier_mode mode)
{
    skc_calib_init(c, mode);
    synth_name_all(c, m);
    if (mode == SKC_HIER_INFER)
        assert_int_equal(skc_calib_set_root(c, 0), SKC_OK);
    else
        for (int b = 1; b < m; b++)
            assert_int_equal(skc_calib_set_parent(c, b, s->parent[b]), SKC_OK);
}

/* Frame f of s at 240 Hz, every one of its m sensors present. */
static void synth_frame(struct synth *s, long f, int m, struct skc_frame *fr)
{
    double t = (double)f / 240.0;
    synth_samples(s, t, fr->sample);
    fr->time_s = t;
    fr->present = ((uint64_t)1 << m) - 1;
}

static struct skc_calib cal;
static void calib_against_double(enum skc_hier_mode mode)
{
    static const uint64_t one = 1;
    struct synth s;
    synth_init(&s, M, 8);
    s.noise_pos_m = 0.0005;
    calib_start(&cal, &s, M, mode);
    struct skc_pair ref[NP];
    for (int k = 0; k < NP; k++)
        skc_pair_reset(&ref[k]);
    struct skc_frame fr;
    memset(&fr, 0, sizeof fr);
    const long nf = 3000;
    for (long f = 0; f < nf; f++) {
        synth_frame(&s, f, M, &fr);
        if (f % 101 == 50)
            fr.present &= ~(one << 2);
        assert_int_equal(skc_calib_add_frame(&cal, &fr), SKC_OK);
        uint64_t ok = cal.last_present;
        for (int j = 1; j < M; j++)
            for (int i = 0; i < j; i++) {
                int edge = s.parent[i] == j || s.parent[j] == i;
                if ((ok & one << i) && (ok & one << j) && (mode == SKC_HIER_INFER || edge))
                    skc_pair_add(&ref[slot(i, j)], &cal.last[i], &cal.last[j]);
            }
    }
    assert_int_equal(skc_calib_solve(&cal), SKC_OK);
    double worst = sums_gap(cal.pair, ref, NP);
#if SKC_PAIR_FLOAT_BLOCK
    assert_true(worst > 0.0 && worst <= 4e-6); /* float blocks, within their bound */
#else
    assert_true(worst == 0.0); /* the double path itself */
#endif
    for (int b = 1; b < M; b++) {
        assert_int_equal(cal.tree.parent[b], s.parent[b]);
        assert_int_not_equal(cal.joint[b].type, SKC_JOINT_UNDETERMINED);
    }
}

static void test_calib_given(void **state)
{
    (void)state;
    calib_against_double(SKC_HIER_GIVEN);
}

static void test_calib_inferred(void **state)
{
    (void)state;
    calib_against_double(SKC_HIER_INFER);
}

/* A joint held out of a frame's sums (src/outlier.c: far off, its cause
** not on one body) while its sensors stay in the frame: the calibrator's
** sums are skc_pair_add's over the frames it did not hold out, whichever
** path (the float blocks' per-sensor sums must not count that frame for
** the pair). Every 50th frame once settled, a body's sample is turned 3
** degrees about the line to its own joint's centre: that joint stays, the
** joint of its child (a body with a child of its own, so that no sample
** can be blamed) moves off. */
enum { HM = 15, HP = HM * (HM - 1) / 2 };
static void test_held_out_frames(void **state)
{
    (void)state;
    static const uint64_t one = 1;
    struct synth s;
    synth_init_human(&s, 12);
    s.noise_pos_m = 0.0005;
    assert_int_equal(s.m, HM);
    int body = -1, child = -1;
    for (int k = 0; k < HM && body < 0; k++) {
        int b = s.parent[k];
        if (b <= 0)
            continue;
        for (int g = 0; g < HM; g++)
            if (s.parent[g] == k)
                body = b, child = k;
    }
    assert_true(body > 0);
    const double *cb = s.c[body];
    double cn = sqrt(cb[0] * cb[0] + cb[1] * cb[1] + cb[2] * cb[2]), th = 3.0 * M_PI / 180.0;
    const double turn[4] = {cos(th / 2), sin(th / 2) * cb[0] / cn, sin(th / 2) * cb[1] / cn,
                            sin(th / 2) * cb[2] / cn};
    calib_start(&cal, &s, HM, SKC_HIER_GIVEN);
    static struct skc_pair ref[HP];
    for (int k = 0; k < HP; k++)
        skc_pair_reset(&ref[k]);
    struct skc_frame fr;
    memset(&fr, 0, sizeof fr);
    uint64_t held = 0;
    for (long f = 0; f < 7200; f++) {
        synth_frame(&s, f, HM, &fr);
        if (f > 2400 && f % 50 == 0) {
            double *q = fr.sample[body].q, a4[4];
            memcpy(a4, q, sizeof a4);
            q[0] = a4[0] * turn[0] - a4[1] * turn[1] - a4[2] * turn[2] - a4[3] * turn[3];
            q[1] = a4[0] * turn[1] + a4[1] * turn[0] + a4[2] * turn[3] - a4[3] * turn[2];
            q[2] = a4[0] * turn[2] - a4[1] * turn[3] + a4[2] * turn[0] + a4[3] * turn[1];
            q[3] = a4[0] * turn[3] + a4[1] * turn[2] - a4[2] * turn[1] + a4[3] * turn[0];
        }
        assert_int_equal(skc_calib_add_frame(&cal, &fr), SKC_OK);
        uint64_t ok = cal.last_present;
        for (int b = 1; b < HM; b++) {
            int p = s.parent[b], i = b < p ? b : p, j = b < p ? p : b;
            if (!(ok & one << b) || !(ok & one << p))
                continue;
            if (cal.outlier.held_out & one << b) {
                held++;
                continue;
            }
            skc_pair_add(&ref[slot(i, j)], &cal.last[i], &cal.last[j]);
        }
        if (f % 240 == 239)
            assert_int_equal(skc_calib_solve(&cal), SKC_OK);
    }
    assert_int_equal(skc_calib_solve(&cal), SKC_OK);
    print_message("held out: %llu joint frames (joint of %d); refused: outliers %llu, jumps %llu, "
                  "spikes %llu\n", (unsigned long long)held, child,
                  (unsigned long long)cal.rejected[SKC_POSE_OUTLIER],
                  (unsigned long long)cal.rejected[SKC_POSE_JUMP],
                  (unsigned long long)cal.rejected[SKC_POSE_SPIKE]);
    assert_true(held >= 50);
    double worst = sums_gap(cal.pair, ref, HP);
    print_message("  sums against skc_pair_add: within %.3g per frame\n", worst);
#if SKC_PAIR_FLOAT_BLOCK
    assert_true(worst > 0.0 && worst <= 4e-6);
#else
    assert_true(worst == 0.0);
#endif
}

/* The inferred solve spread over frames (skc_calib_weigh, then
** skc_calib_solve_weighed) against skc_calib_solve: weighed a few pairs a
** call with no frame between, the same weights, tree and joints to the bit;
** weighed one pair a frame while the take goes on, the true tree. */
static struct skc_calib twin;
static void test_weigh_amortised(void **state)
{
    (void)state;
    struct synth s;
    synth_init(&s, M, 9);
    s.noise_pos_m = 0.0005;
    calib_start(&cal, &s, M, SKC_HIER_INFER);
    int swept = 0, sweeps = 0;
    assert_int_equal(skc_calib_weigh(&cal, 0, &swept), SKC_OK);
    assert_int_equal(swept, 0);
    struct skc_frame fr;
    memset(&fr, 0, sizeof fr);
    for (long f = 0; f < 2400; f++) {
        synth_frame(&s, f, M, &fr);
        assert_int_equal(skc_calib_add_frame(&cal, &fr), SKC_OK);
        if (f < 240)
            continue;
        assert_int_equal(skc_calib_weigh(&cal, 1, &swept), SKC_OK);
        if (swept) {
            assert_int_equal(skc_calib_solve_weighed(&cal), SKC_OK);
            sweeps++;
            for (int b = 0; b < M; b++)
                assert_int_equal(cal.tree.parent[b], s.parent[b]);
        }
    }
    assert_int_equal(sweeps, (2400 - 240) / NP);
    /* now at one moment: three pairs a call against the whole solve */
    twin = cal;
    assert_int_equal(skc_calib_solve(&twin), SKC_OK);
    int calls = 0;
    do {
        assert_int_equal(skc_calib_weigh(&cal, 3, &swept), SKC_OK);
        calls++;
    } while (!swept);
    assert_int_equal(calls, (NP + 2) / 3);
    assert_int_equal(skc_calib_solve_weighed(&cal), SKC_OK);
    for (int k = 0; k < NP; k++) {
        assert_true(cal.weight[k] == twin.weight[k]);
        assert_true(isfinite(cal.weight[k]));
#if !SKC_TREE_EVIDENCE
        /* the plain rule: the rms of the pair's own joint fit */
        struct skc_joint jt;
        assert_int_equal(skc_joint_solve(&cal.pair[k], &jt), SKC_OK);
        assert_true(cal.weight[k] == jt.rms_m);
#endif
    }
    for (int b = 0; b < M; b++) {
        assert_int_equal(cal.tree.parent[b], s.parent[b]);
        assert_int_equal(twin.tree.parent[b], s.parent[b]);
        assert_memory_equal(cal.joint[b].c, twin.joint[b].c, sizeof cal.joint[b].c);
        assert_memory_equal(cal.joint[b].l, twin.joint[b].l, sizeof cal.joint[b].l);
    }
    assert_int_equal(cal.settled, 1);
    /* the given mode has nothing to weigh */
    skc_calib_init(&twin, SKC_HIER_GIVEN);
    assert_int_equal(skc_calib_weigh(&twin, 1, &swept), SKC_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sums_match_double),
        cmocka_unit_test(test_hour_exact),
        cmocka_unit_test(test_hour_noisy),
        cmocka_unit_test(test_calib_given),
        cmocka_unit_test(test_calib_inferred),
        cmocka_unit_test(test_weigh_amortised),
        cmocka_unit_test(test_held_out_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
