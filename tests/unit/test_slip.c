/*
** test_slip.c: the slip mechanism on small clear cases: a clean noisy take
** stays silent; a 10 mm slip is detected, the right sensor named, the shift
** measured, the joints restarted and re-converged to the new placement.
** (The targets over many simulated takes are measured by build/bench/slip.)
** The watch's block sums against skc_pair_add and the residuals recomputed
** here, exact on the double path and within pair_block.h's bounds on the
** float one; with SKC_SLIP_DUMP=FILE every event is written to FILE, so
** that make test-float can hold the float build's events to the double
** build's (tests/slip_paths.sh).
*/
#include "testutil.h"

#include "skelcal/calib.h"
#include "synth.h"

static struct skc_calib cal;

/* One line per slip decision of the last run, for tests/slip_paths.sh. */
static void dump(const char *tag)
{
    const char *path = getenv("SKC_SLIP_DUMP");
    if (!path)
        return;
    FILE *f = fopen(path, "a");
    assert_non_null(f);
    fprintf(f, "run %s events %llu suspected %llu transient %llu\n", tag,
            (unsigned long long)cal.slip.events, (unsigned long long)cal.slip.suspected,
            (unsigned long long)cal.slip.transient);
    for (int k = 0; k < cal.slip.n_events; k++) {
        const struct skc_slip_event *e = &cal.slip.ev[k];
        fprintf(f, "event %s sensor %d onset %.6f detect %.6f confirm %.6f joints %d shift %.9e %.9e %.9e\n",
                tag, e->sensor, e->time_s, e->detect_s, e->confirm_s, e->n_joints, e->shift[0],
                e->shift[1], e->shift[2]);
        for (int j = 0; j < e->n_joints; j++) {
            const struct skc_slip_segment *g = &e->before[j];
            fprintf(f, "segment %s child %d frames %llu c %.9e %.9e %.9e l %.9e %.9e %.9e\n", tag,
                    g->child, (unsigned long long)g->frames, g->c[0], g->c[1], g->c[2], g->l[0],
                    g->l[1], g->l[2]);
        }
    }
    for (int i = 1; i < cal.n; i++)
        if (cal.tree.parent[i] >= 0 && cal.joint[i].type != SKC_JOINT_UNDETERMINED)
            fprintf(f, "joint %s child %d frames %llu c %.9e %.9e %.9e l %.9e %.9e %.9e\n", tag,
                    i, (unsigned long long)cal.joint[i].n, cal.joint[i].c[0], cal.joint[i].c[1],
                    cal.joint[i].c[2], cal.joint[i].l[0], cal.joint[i].l[1], cal.joint[i].l[2]);
    fclose(f);
}

/* 120 Hz take of the synthetic human, solving every second like the daemon. */
static void run(struct synth *s, double seconds, int given)
{
    skc_calib_init(&cal, given ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    synth_name_all(&cal, s->m);
    assert_int_equal(cal.n, s->m);
    if (given)
        for (int i = 0; i < s->m; i++)
            assert_int_equal(skc_calib_set_parent(&cal, i, s->parent[i]), SKC_OK);
    else
        assert_int_equal(skc_calib_set_root(&cal, 0), SKC_OK);
    struct skc_frame f;
    int frames = (int)(seconds * 120.0);
    for (int k = 0; k < frames; k++) {
        double t = k / 120.0;
        synth_samples(s, t, f.sample);
        f.time_s = t;
        f.present = ((uint64_t)1 << s->m) - 1;
        assert_int_equal(skc_calib_add_frame(&cal, &f), SKC_OK);
        if (k % 120 == 119)
            assert_int_equal(skc_calib_solve(&cal), SKC_OK);
    }
}

static void noisy_human(struct synth *s, uint64_t seed)
{
    synth_init_human(s, seed);
    s->noise_pos_m = 0.0018;
    s->noise_rot_rad = 0.5 * M_PI / 180.0;
}

static void test_clean_take_is_silent(void **state)
{
    (void)state;
    for (int seed = 1; seed <= 2; seed++) {
        struct synth s;
        noisy_human(&s, (uint64_t)seed);
        run(&s, 120.0, seed == 1);
        dump(seed == 1 ? "clean1" : "clean2");
        assert_int_equal(cal.slip.events, 0);
        /* and the watch was really on: the joints were armed */
        int armed = 0;
        for (int i = 1; i < s.m; i++)
            armed += skc_slip_armed(&cal.joint[i]);
        assert_true(armed >= s.m - 2);
    }
}

static void check_slip(int body, const double d[3], int given)
{
    struct synth s;
    noisy_human(&s, 7);
    s.slip_body = body;
    s.slip_t = 40.0;
    memcpy(s.slip_d, d, sizeof s.slip_d);
    run(&s, 60.0, given);
    char tag[16];
    snprintf(tag, sizeof tag, "slip%d%c", body, given ? 'g' : 'i');
    dump(tag);
    assert_int_equal(cal.slip.events, 1);
    const struct skc_slip_event *ev = &cal.slip.ev[0];
    print_message("slip of b%d: named b%d, onset %.2f s, detected %.2f s, shift %.1f mm "
                  "(true %.1f)\n", body, ev->sensor, ev->time_s, ev->detect_s,
                  1e3 * ev->shift_m, 1e3 * sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    assert_int_equal(ev->sensor, body);
    assert_true(ev->detect_s >= 40.0 && ev->detect_s < 41.0);
    assert_true(fabs(ev->time_s - 40.0) < 0.3);
    /* the joint points moved by -d in the sensor's frame */
    for (int a = 0; a < 3; a++)
        assert_near(ev->shift[a], -d[a], 0.003);
    /* every joint of the body restarted, the segment before kept */
    int want = 0;
    for (int i = 0; i < s.m; i++)
        want += i == body ? s.parent[i] >= 0 : s.parent[i] == body;
    assert_int_equal(ev->n_joints, want);
    for (int k = 0; k < ev->n_joints; k++) {
        const struct skc_slip_segment *seg = &ev->before[k];
        assert_true(seg->type == SKC_JOINT_BALL);
        /* the segment ends at the onset, not at the confirming solve: its
        ** frames are those before it, its centres the placement before */
        long long onset_frames = llround(ev->time_s * 120.0);
        assert_true(llabs((long long)seg->frames - onset_frames) <= 1);
        double before_err = 0.0;
        for (int a = 0; a < 3; a++)
            before_err = fmax(before_err, fmax(fabs(seg->c[a] - s.c[seg->child][a]),
                                               fabs(seg->l[a] - s.l[seg->child][a])));
        print_message("  segment before %s: %llu frames, centres %.3f mm from the truth\n",
                      cal.sensor[seg->child].name, (unsigned long long)seg->frames,
                      1e3 * before_err);
        assert_true(before_err < 0.0005);
        /* and 20 s later converged to the new placement (within 2 mm) */
        int i = seg->child;
        const struct skc_joint *j = &cal.joint[i];
        assert_int_equal(j->type, SKC_JOINT_BALL);
        assert_true(j->n < 3000);
        double err = 0.0;
        for (int a = 0; a < 3; a++) {
            double truth_c = s.c[i][a] - (i == body ? d[a] : 0.0);
            double truth_l = s.l[i][a] - (s.parent[i] == body ? d[a] : 0.0);
            err = fmax(err, fmax(fabs(j->c[a] - truth_c), fabs(j->l[a] - truth_l)));
        }
        assert_true(err < 0.002);
    }
}

static void test_slip_of_a_middle_body(void **state)
{
    (void)state;
    const double d[3] = {0.006, -0.008, 0.0}; /* 10 mm */
    check_slip(10, d, 1); /* a shank: knee and ankle move */
    check_slip(1, d, 0);  /* the chest, hierarchy inferred: four joints */
}

static void test_slip_of_a_leaf(void **state)
{
    (void)state;
    const double d[3] = {0.0, 0.0, -0.010};
    check_slip(5, d, 1); /* a hand */
}

static void test_knock_is_transient(void **state)
{
    /* the sensor moves 10 mm and comes back 1 s later: suspected at once,
    ** found transient, nothing restarted, nothing lost; twice: loose */
    (void)state;
    struct synth s;
    noisy_human(&s, 8);
    s.slip_body = 12;
    s.slip_t = 40.0;
    s.slip_until = 41.0;
    s.slip_d[1] = 0.010;
    run(&s, 50.0, 1);
    dump("knock");
    assert_int_equal(cal.slip.suspected, 1);
    assert_int_equal(cal.slip.transient, 1);
    assert_int_equal(cal.slip.events, 0);
    assert_int_equal(cal.slip.last_transient.sensor, 12);
    assert_true(cal.joint[12].n > 5000); /* the joint kept all its frames */
    assert_int_equal(cal.joint[12].type, SKC_JOINT_BALL);
}

/* One joint watched by itself: each completed ring block's pair sums are
** skc_pair_add's over its frames, and its residual sums those of the joint's
** e = R_c c + t_c - R_p l - t_p recomputed here in double. */
static struct skc_slip watch;
static void test_block_sums(void **state)
{
    (void)state;
    struct synth s;
    synth_init(&s, 2, 21);
    s.noise_pos_m = 0.001;
    s.noise_rot_rad = 0.005;
    skc_slip_init(&watch);
    /* a fitted joint a little off the truth, so the residuals are not zero */
    struct skc_joint j;
    memset(&j, 0, sizeof j);
    j.type = SKC_JOINT_BALL;
    j.sigma_m = 0.001;
    j.n = SKC_SLIP_ARM_FRAMES;
    for (int a = 0; a < 3; a++) {
        j.c[a] = s.c[1][a] + 0.002 * (a + 1);
        j.l[a] = s.l[1][a] - 0.001 * a;
    }
    assert_true(skc_slip_armed(&j));
    struct skc_pair ref;
    double rc[3], rp[3];
    double worst_A = 0.0, worst_b = 0.0, worst_dd = 0.0, worst_m = 0.0;
    int blocks = 0;
    const int nb = 3 * SKC_SLIP_BLOCKS;
    for (int f = 0; f < nb * SKC_SLIP_BLOCK_FRAMES; f++) {
        if (f % SKC_SLIP_BLOCK_FRAMES == 0) {
            skc_pair_reset(&ref);
            memset(rc, 0, sizeof rc);
            memset(rp, 0, sizeof rp);
        }
        struct skc_sample smp[SYNTH_MAX];
        struct skc_pose pose[2];
        synth_samples(&s, f / 240.0, smp);
        for (int b = 0; b < 2; b++) {
            skc_quat_to_matrix(smp[b].q, pose[b].R);
            memcpy(pose[b].t, smp[b].t_m, sizeof pose[b].t);
        }
        skc_pair_add(&ref, &pose[1], &pose[0]);
        double e[3];
        for (int i = 0; i < 3; i++) {
            e[i] = pose[1].t[i] - pose[0].t[i];
            for (int k = 0; k < 3; k++)
                e[i] += pose[1].R[3 * i + k] * j.c[k] - pose[0].R[3 * i + k] * j.l[k];
        }
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                rc[i] += pose[1].R[3 * k + i] * e[k];
                rp[i] += pose[0].R[3 * k + i] * e[k];
            }
        int r = skc_slip_observe(&watch, 1, 0, &pose[1], &pose[0], &j, f / 240.0);
        if ((f + 1) % SKC_SLIP_BLOCK_FRAMES != 0) {
            assert_int_equal(r & SKC_SLIP_BLOCK, 0);
            continue;
        }
        const struct skc_slip_joint *w = &watch.j[1];
        const struct skc_slip_block *blk = &w->ring[(w->head + SKC_SLIP_BLOCKS - 1) % SKC_SLIP_BLOCKS];
        assert_int_equal(blk->pair.n, SKC_SLIP_BLOCK_FRAMES);
        assert_int_equal(blk->n, SKC_SLIP_BLOCK_FRAMES);
        assert_near(blk->t0_s, (f + 1 - SKC_SLIP_BLOCK_FRAMES) / 240.0, 1e-12);
        for (int q = 0; q < 21; q++)
            worst_A = fmax(worst_A, fabs(blk->pair.A[q] - ref.A[q]));
        for (int q = 0; q < 6; q++)
            worst_b = fmax(worst_b, fabs(blk->pair.b[q] - ref.b[q]));
        worst_dd = fmax(worst_dd, fabs(blk->pair.dd - ref.dd));
        for (int i = 0; i < 3; i++)
            worst_m = fmax(worst_m, fmax(fabs(blk->m_c[i] - rc[i]), fabs(blk->m_p[i] - rp[i])));
        blocks++;
    }
    assert_int_equal(blocks, nb);
    print_message("slip blocks of %d frames against skc_pair_add: A %.2g, b %.2g m, dd %.2g m^2, "
                  "residual sums %.2g m\n", SKC_SLIP_BLOCK_FRAMES, worst_A, worst_b, worst_dd,
                  worst_m);
    const double n = SKC_SLIP_BLOCK_FRAMES;
#if SKC_PAIR_FLOAT_BLOCK
    /* pair_block.h, per frame: A 2e-6, b 2e-6 (|delta| + |D0|), dd likewise;
    ** the residuals, a few float roundings of terms below 1 m */
    assert_true(worst_A > 0.0);
    assert_true(worst_A <= 2e-6 * n);
    assert_true(worst_b <= 2e-6 * n * 2.0);
    assert_true(worst_dd <= 2e-6 * n * 4.0);
    assert_true(worst_m <= 1e-6 * n);
#else
    assert_true(worst_A == 0.0 && worst_b == 0.0 && worst_dd == 0.0);
    assert_true(worst_m <= 1e-15 * n);
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_block_sums),
        cmocka_unit_test(test_clean_take_is_silent),
        cmocka_unit_test(test_slip_of_a_middle_body),
        cmocka_unit_test(test_slip_of_a_leaf),
        cmocka_unit_test(test_knock_is_transient),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
