/* test_guide.c: operator guidance states and words, and the console lines. */
#include "testutil.h"

#include "skelcal/console.h"
#include "skelcal/guide.h"
#include "synth.h"

static void solve_two(struct synth *s, int nf, struct skc_joint *j)
{
    struct skc_pair p;
    skc_pair_reset(&p);
    for (int k = 0; k < nf; k++) {
        struct skc_pose pose[2];
        synth_pair_frame(s, 0.05 * k, &p, pose);
    }
    assert_int_equal(skc_joint_solve(&p, j), SKC_OK);
}

static void test_states(void **state)
{
    (void)state;
    struct synth s;
    struct skc_joint j;
    struct skc_guide g;
    /* exact, rich motion: done */
    synth_init(&s, 2, 1);
    solve_two(&s, 400, &j);
    skc_guide_joint(&j, SKC_DONE_SIGMA_M, &g);
    assert_int_equal(g.state, SKC_GUIDE_DONE);
    assert_string_equal(g.advice, "done");
    /* a few noisy frames of little motion: weak, with the axes to use */
    synth_init(&s, 2, 2);
    s.amp_rad = 0.15;
    s.noise_pos_m = 0.003;
    solve_two(&s, 40, &j);
    skc_guide_joint(&j, SKC_DONE_SIGMA_M, &g);
    assert_int_equal(g.state, SKC_GUIDE_WEAK);
    assert_true(g.sigma_m > SKC_DONE_SIGMA_M);
    assert_non_null(strstr(g.advice, "needs more motion: rotate about sensor"));
    /* the same done at a looser threshold */
    skc_guide_joint(&j, 1.0, &g);
    assert_int_equal(g.state, SKC_GUIDE_DONE);
    /* one axis only, with noise: one_axis until done as a hinge */
    synth_init(&s, 2, 3);
    s.hinge[1] = 1;
    s.noise_pos_m = 0.002;
    solve_two(&s, 30, &j);
    assert_int_equal(j.type, SKC_JOINT_HINGE);
    skc_guide_joint(&j, 1e-4, &g);
    assert_int_equal(g.state, SKC_GUIDE_ONE_AXIS);
    assert_non_null(strstr(g.advice, "only one axis so far"));
    assert_non_null(strstr(g.advice, "rotate about another"));
    /* no relative motion */
    synth_init(&s, 2, 4);
    s.still[1] = 1;
    s.noise_pos_m = 0.002;
    solve_two(&s, 200, &j);
    skc_guide_joint(&j, SKC_DONE_SIGMA_M, &g);
    assert_int_equal(g.state, SKC_GUIDE_MORE_MOTION);
    assert_string_equal(g.advice, "needs more motion");
    /* nothing yet */
    solve_two(&s, 3, &j);
    skc_guide_joint(&j, SKC_DONE_SIGMA_M, &g);
    assert_int_equal(g.state, SKC_GUIDE_NO_DATA);
    assert_string_equal(skc_guide_state_str(SKC_GUIDE_ONE_AXIS), "one_axis");
}

static void test_logfmt_lines(void **state)
{
    (void)state;
    struct skc_line l;
    skc_line_begin(&l, 1797249600.25, "summary");
    skc_line_str(&l, "plain", "abc");
    skc_line_str(&l, "spaced", "a b \"q\"");
    skc_line_str(&l, "empty", "");
    skc_line_str(&l, "nl", "a\nb"); /* a name cannot start a line of its own */
    skc_line_str(&l, "bs", "a\\b");
    skc_line_num(&l, "x", 1.23456, 2);
    skc_line_num(&l, "n", NAN, 2);
    skc_line_int(&l, "k", -7);
    double v[3] = {0.001, -0.002, 0.0125};
    skc_line_vec(&l, "c_mm", v, 1e3, 1);
    const char *line = skc_line_end(&l);
    assert_string_equal(line, "ts=2026-12-14T12:00:00.250Z event=summary plain=abc "
                              "spaced=\"a b \\\"q\\\"\" empty=\"\" nl=\"a b\" "
                              "bs=\"a\\\\b\" x=1.23 n=nan k=-7 "
                              "c_mm=1.0,-2.0,12.5\n");
    /* a line too long is cut at a field and says so */
    skc_line_begin(&l, 0, "long");
    char big[200];
    memset(big, 'x', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    for (int i = 0; i < 20; i++)
        skc_line_str(&l, "k", big);
    line = skc_line_end(&l);
    assert_true(strlen(line) < SKC_LINE_MAX);
    assert_non_null(strstr(line, " truncated=1\n"));
}

static void test_console_events(void **state)
{
    (void)state;
    static struct skc_calib c;
    struct synth s;
    synth_init(&s, 3, 5);
    s.hinge[2] = 1;
    skc_calib_init(&c, SKC_HIER_INFER);
    synth_name_all(&c, 3);
    assert_int_equal(c.n, 3);
    assert_int_equal(skc_calib_set_root(&c, 0), SKC_OK);
    struct skc_watch w;
    skc_watch_init(&w, 0);
    assert_int_equal(synth_feed(&s, &c, 600, 300), SKC_OK); /* one bad sample */
    assert_int_equal(skc_calib_solve(&c), SKC_OK);
    struct test_lines ls = {"", 0};
    int n = skc_console_events(&w, &c, 0, test_collect, &ls);
    assert_int_equal(n, ls.n);
    assert_non_null(strstr(ls.text, "event=hierarchy root=b0 parents=b0:-,b1:b0,b2:"));
    assert_non_null(strstr(ls.text, "event=joint_solved joint=b1 parent=b0 type=ball"));
    assert_non_null(strstr(ls.text, "event=hinge joint=b2 "));
    assert_non_null(strstr(ls.text, "axis_child="));
    assert_non_null(strstr(ls.text, "event=bad_data reason=nonfinite action=rejected count=1"));
    assert_non_null(strstr(ls.text, "event=guidance joint=b1 parent=b0 state=done"));
    assert_non_null(strstr(ls.text, " rotation_deg="));
    assert_non_null(strstr(ls.text, " s6_rel="));
    assert_non_null(strstr(ls.text, "event=all_done joints=2"));
    /* nothing changed: nothing said */
    ls.text[0] = '\0';
    ls.n = 0;
    assert_int_equal(skc_console_events(&w, &c, 0, test_collect, &ls), 0);
    struct skc_console_stats st = {12.0, 60.0, 1000, 2, 3, 1, 4, 5, NULL};
    struct skc_line l;
    skc_console_summary(&l, &c, &st, &w, 0);
    const char *line = skc_line_end(&l);
    assert_non_null(strstr(line, "frames=600 bytes=1000 bad_records=2 bad_bytes=3 "
                                 "time_backwards=4 duplicates=5 rejected=1 "));
    assert_non_null(strstr(line, "joints_solved=2/2 hinges=1 done=2/2 slips=0"));
    assert_non_null(strstr(line, "device=up"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_states),
        cmocka_unit_test(test_logfmt_lines),
        cmocka_unit_test(test_console_events),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
