/* test_logfmt.c: the status-line reader against the writer (src/console.c):
** every event the calibrator writes read back to the numbers it was written
** from, values with quotes, backslashes and control characters, cut lines,
** garbage. */
#include "testutil.h"

#include "skelcal/console.h"
#include "skelcal/logfmt.h"
#include "synth.h"

static struct skc_logfmt f;

static enum skc_logfmt_status parse(const char *s)
{
    return skc_logfmt_parse(&f, s, strlen(s));
}

static void test_values_round_trip(void **state)
{
    (void)state;
    static const char *values[] = {
        "abc", "", "a b", "\"", "\\", "\\\"", "a=b", "=", "x\"y\\z w", " lead", "trail ",
        "tab\there", "nl\nx", "del\x7f", "\x01\x1f", "=\"\\ ", "ünï", "joints restarted; redo"};
    for (size_t k = 0; k < sizeof values / sizeof values[0]; k++) {
        struct skc_line l;
        skc_line_begin(&l, 1797249600.5, "test");
        skc_line_str(&l, "v", values[k]);
        skc_line_int(&l, "after", (long long)k);
        const char *line = skc_line_end(&l);
        assert_int_equal(parse(line), SKC_LOGFMT_OK);
        assert_int_equal(f.n, 4);
        assert_string_equal(skc_logfmt_get(&f, "ts"), "2026-12-14T12:00:00.500Z");
        assert_string_equal(skc_logfmt_get(&f, "event"), "test");
        /* as written: control characters and DEL become spaces */
        char want[64];
        size_t n = 0;
        for (const char *c = values[k]; *c; c++)
            want[n++] = (unsigned char)*c < 0x20 || *c == 0x7f ? ' ' : *c;
        want[n] = '\0';
        assert_string_equal(skc_logfmt_get(&f, "v"), want);
        double after = -1;
        assert_true(skc_logfmt_num(&f, "after", &after));
        assert_near(after, (double)k, 0);
    }
}

static void test_numbers(void **state)
{
    (void)state;
    struct skc_line l;
    skc_line_begin(&l, 0, "n");
    skc_line_num(&l, "a", 1.23456, 2);
    skc_line_num(&l, "b", NAN, 2);
    skc_line_num(&l, "c", INFINITY, 2);
    skc_line_num(&l, "d", -INFINITY, 2);
    skc_line_int(&l, "e", -42);
    double v[3] = {0.0011, -0.002, 0.0125};
    skc_line_vec(&l, "f", v, 1e3, 1);
    assert_int_equal(parse(skc_line_end(&l)), SKC_LOGFMT_OK);
    double x = 0, w[3] = {0, 0, 0};
    assert_true(skc_logfmt_num(&f, "a", &x));
    assert_near(x, 1.23, 1e-12);
    assert_true(skc_logfmt_num(&f, "b", &x) && isnan(x));
    assert_true(skc_logfmt_num(&f, "c", &x) && isinf(x) && x > 0);
    assert_true(skc_logfmt_num(&f, "d", &x) && isinf(x) && x < 0);
    assert_true(skc_logfmt_num(&f, "e", &x));
    assert_near(x, -42, 0);
    assert_true(skc_logfmt_vec(&f, "f", w));
    assert_near(w[0], 1.1, 1e-12);
    assert_near(w[1], -2.0, 1e-12);
    assert_near(w[2], 12.5, 1e-12);
    /* not numbers: the text, a vector as a number, a number as a vector */
    x = 7;
    assert_false(skc_logfmt_num(&f, "event", &x));
    assert_false(skc_logfmt_num(&f, "f", &x));
    assert_false(skc_logfmt_num(&f, "missing", &x));
    assert_false(skc_logfmt_vec(&f, "a", w));
    assert_near(x, 7, 0);
    assert_int_equal(parse("a=0x10 b=infinity c=1,2 d=1,2,3,4 e=1e999 g=nan(1) h=2e-3"),
                     SKC_LOGFMT_OK);
    const char *bad[] = {"a", "b", "e", "g"};
    for (int k = 0; k < 4; k++)
        assert_false(skc_logfmt_num(&f, bad[k], &x));
    assert_false(skc_logfmt_vec(&f, "c", w));
    assert_false(skc_logfmt_vec(&f, "d", w));
    assert_true(skc_logfmt_num(&f, "h", &x));
    assert_near(x, 0.002, 1e-15);
}

static void discard(void *ctx, const char *line)
{
    (void)ctx;
    (void)line;
}

/* The line of event for joint (or the first of event with joint NULL),
** parsed into f; 0 if none. */
static int find(const struct test_lines *ls, const char *event, const char *joint)
{
    const char *p = ls->text;
    while (*p) {
        const char *end = strchr(p, '\n');
        assert_non_null(end);
        assert_int_equal(skc_logfmt_parse(&f, p, (size_t)(end - p + 1)), SKC_LOGFMT_OK);
        const char *e = skc_logfmt_get(&f, "event"), *j = skc_logfmt_get(&f, "joint");
        if (e && strcmp(e, event) == 0 && (!joint || (j && strcmp(j, joint) == 0)))
            return 1;
        p = end + 1;
    }
    return 0;
}

static double num(const char *key)
{
    double v = NAN;
    assert_true(skc_logfmt_num(&f, key, &v));
    return v;
}

/* Every line the calibrator's console writes, read back to its numbers. */
static void test_calibrator_events(void **state)
{
    (void)state;
    static struct skc_calib c;
    struct synth s;
    synth_init(&s, 3, 5);
    s.hinge[2] = 1;
    s.noise_pos_m = 0.001; /* sigma above zero, so a threshold can lie below it */
    skc_calib_init(&c, SKC_HIER_INFER);
    synth_name_all(&c, 3);
    assert_int_equal(skc_calib_set_root(&c, 0), SKC_OK);
    struct skc_watch w;
    skc_watch_init(&w, 0);
    assert_int_equal(synth_feed(&s, &c, 600, 300), SKC_OK);
    assert_int_equal(skc_calib_solve(&c), SKC_OK);
    static struct test_lines ls;
    int n = skc_console_events(&w, &c, 1797249600.0, test_collect, &ls);
    n += skc_console_joints(&w, &c, 1797249600.0, test_collect, &ls);
    struct skc_console_stats st = {12.0, 60.0, 1000, 2, 3, 1, 0, 0, "fob"};
    struct skc_line l;
    skc_console_summary(&l, &c, &st, &w, 1797249600.0);
    test_collect(&ls, skc_line_end(&l));
    assert_int_equal(n + 1, ls.n);

    assert_true(find(&ls, "hierarchy", NULL));
    assert_string_equal(skc_logfmt_get(&f, "root"), "b0");
    char parents[64];
    snprintf(parents, sizeof parents, "b0:-,b1:%s,b2:%s", c.sensor[c.tree.parent[1]].name,
             c.sensor[c.tree.parent[2]].name);
    assert_string_equal(skc_logfmt_get(&f, "parents"), parents);
    for (int i = 1; i < 3; i++) {
        const struct skc_joint *j = &c.joint[i];
        const char *name = c.sensor[i].name;
        assert_true(find(&ls, j->type == SKC_JOINT_HINGE ? "hinge" : "joint_solved", name));
        assert_string_equal(skc_logfmt_get(&f, "parent"), c.sensor[c.tree.parent[i]].name);
        assert_string_equal(skc_logfmt_get(&f, "type"), skc_joint_type_str(j->type));
        assert_near(num("rms_mm"), 1e3 * j->rms_m, 0.005);
        assert_near(num("sigma_mm"), 1e3 * j->sigma_m, 0.005);
        assert_near(num("frames"), (double)j->n, 0);
        double v[3];
        assert_true(skc_logfmt_vec(&f, "c_child_mm", v));
        for (int a = 0; a < 3; a++)
            assert_near(v[a], 1e3 * j->c[a], 0.05);

        struct skc_guide g;
        skc_guide_joint(j, SKC_DONE_SIGMA_M, &g);
        assert_true(find(&ls, "joint_status", name));
        assert_string_equal(skc_logfmt_get(&f, "state"), skc_guide_state_str(g.state));
        assert_string_equal(skc_logfmt_get(&f, "advice"), g.advice);
        assert_near(num("sigma_mm"), 1e3 * j->sigma_m, 0.005);
        assert_near(num("rms_mm"), 1e3 * j->rms_m, 0.005);
        double want = j->sigma_m <= SKC_DONE_SIGMA_M
                          ? 1.0
                          : pow(SKC_DONE_SIGMA_M / j->sigma_m, 2);
        assert_near(num("progress"), want, 0.0005);
        assert_near(num("rotation_deg"), g.rotation * 180.0 / M_PI, 0.05);
        if (j->type == SKC_JOINT_HINGE) {
            assert_true(skc_logfmt_vec(&f, "axis_child", v));
            for (int a = 0; a < 3; a++)
                assert_near(v[a], j->axis_c[a], 0.0005);
        } else {
            assert_null(skc_logfmt_get(&f, "axis_child"));
        }
        assert_true(find(&ls, "guidance", name));
        assert_string_equal(skc_logfmt_get(&f, "advice"), g.advice);
    }
    /* progress below done: against a threshold under every joint's sigma */
    struct skc_watch strict;
    double done_m = 0.5 * fmin(c.joint[1].sigma_m, c.joint[2].sigma_m);
    assert_true(done_m > 1e-6);
    skc_watch_init(&strict, done_m);
    static struct test_lines ls2;
    assert_int_equal(skc_console_joints(&strict, &c, 0, test_collect, &ls2), 2);
    for (int i = 1; i < 3; i++) {
        assert_true(find(&ls2, "joint_status", c.sensor[i].name));
        assert_string_equal(skc_logfmt_get(&f, "state"),
                            c.joint[i].type == SKC_JOINT_HINGE ? "one_axis" : "weak");
        assert_near(num("progress"), pow(done_m / c.joint[i].sigma_m, 2), 0.0005);
    }
    assert_true(find(&ls, "bad_data", NULL));
    assert_string_equal(skc_logfmt_get(&f, "reason"), "nonfinite");
    assert_near(num("count"), 1, 0);
    assert_true(find(&ls, "all_done", NULL));
    assert_near(num("joints"), 2, 0);
    assert_near(num("done_sigma_mm"), 1e3 * SKC_DONE_SIGMA_M, 0.005);
    assert_true(find(&ls, "summary", NULL));
    assert_near(num("elapsed_s"), 12.0, 0);
    assert_near(num("frames"), 600, 0);
    assert_near(num("bad_records"), 2, 0);
    assert_string_equal(skc_logfmt_get(&f, "done"), "2/2");
    assert_string_equal(skc_logfmt_get(&f, "tracker"), "fob");
    assert_string_equal(skc_logfmt_get(&f, "device"), "up");
}

/* The slip lines of a real slip (a noisy human, one sensor moved 10 mm at
** 40 s, solved every second as the daemon does), read back to the event. */
static void test_slip_events(void **state)
{
    (void)state;
    static struct skc_calib c;
    static struct test_lines ls;
    struct synth s;
    synth_init_human(&s, 7);
    s.noise_pos_m = 0.0018;
    s.noise_rot_rad = 0.5 * M_PI / 180.0;
    s.slip_body = 12;
    s.slip_t = 40.0;
    s.slip_d[1] = 0.010;
    skc_calib_init(&c, SKC_HIER_GIVEN);
    synth_name_all(&c, s.m);
    for (int i = 0; i < s.m; i++)
        assert_int_equal(skc_calib_set_parent(&c, i, s.parent[i]), SKC_OK);
    struct skc_watch w;
    skc_watch_init(&w, 0);
    struct skc_frame fr;
    for (int k = 0; k < 50 * 120; k++) {
        synth_samples(&s, k / 120.0, fr.sample);
        fr.time_s = k / 120.0;
        fr.present = ((uint64_t)1 << s.m) - 1;
        assert_int_equal(skc_calib_add_frame(&c, &fr), SKC_OK);
        if (k % 120 == 119) {
            assert_int_equal(skc_calib_solve(&c), SKC_OK);
            /* the lines around the slip, not those of the start */
            skc_console_events(&w, &c, 0, k > 38 * 120 ? test_collect : discard, &ls);
        }
    }
    assert_int_equal(c.slip.events, 1);
    const struct skc_slip_event *ev = &c.slip.ev[0];
    assert_true(find(&ls, "slip_suspected", NULL));
    assert_string_equal(skc_logfmt_get(&f, "sensor"), c.sensor[ev->sensor].name);
    assert_true(find(&ls, "slip", NULL));
    assert_string_equal(skc_logfmt_get(&f, "sensor"), c.sensor[ev->sensor].name);
    assert_near(num("time_s"), ev->time_s, 0.005);
    assert_near(num("detected_s"), ev->detect_s, 0.005);
    assert_near(num("shift_mm"), 1e3 * ev->shift_m, 0.05);
    double v[3];
    assert_true(skc_logfmt_vec(&f, "shift_sensor_mm", v));
    for (int a = 0; a < 3; a++)
        assert_near(v[a], 1e3 * ev->shift[a], 0.05);
    char joints[256] = "";
    for (int k = 0; k < ev->n_joints; k++)
        snprintf(joints + strlen(joints), sizeof joints - strlen(joints), "%s%s-%s",
                 k ? "," : "", c.sensor[ev->joint[k]].name,
                 c.sensor[ev->before[k].parent].name);
    assert_string_equal(skc_logfmt_get(&f, "joints"), joints);
    assert_string_equal(skc_logfmt_get(&f, "action"),
                        "joints restarted; redo the take if the fit before matters");
}

/* Every cut of a written line reads as OK or CUT, never as garbage, and keeps
** the pairs before the cut. */
static void test_cut_lines(void **state)
{
    (void)state;
    struct skc_line l;
    skc_line_begin(&l, 0, "slip");
    skc_line_str(&l, "sensor", "l_shank");
    skc_line_num(&l, "shift_mm", 19.6, 1);
    skc_line_str(&l, "joints", "l_shank-l_thigh,l_foot-l_shank");
    skc_line_str(&l, "action", "joints \"restarted\"; a\\b");
    const char *line = skc_line_end(&l);
    static struct skc_logfmt full;
    size_t len = strlen(line);
    assert_int_equal(skc_logfmt_parse(&full, line, len), SKC_LOGFMT_OK);
    assert_int_equal(full.n, 6);
    for (size_t cut = 0; cut < len; cut++) {
        enum skc_logfmt_status st = skc_logfmt_parse(&f, line, cut);
        assert_true(st == SKC_LOGFMT_OK || st == SKC_LOGFMT_CUT);
        assert_true(f.n <= full.n);
        for (int k = 0; k + 1 < f.n; k++) {
            assert_string_equal(f.key[k], full.key[k]);
            assert_string_equal(f.val[k], full.val[k]);
        }
    }
    /* the writer's own cut: a long line ends truncated=1 and still reads */
    skc_line_begin(&l, 0, "long");
    char big[200];
    memset(big, 'x', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    for (int i = 0; i < 20; i++)
        skc_line_str(&l, "k", big);
    assert_int_equal(parse(skc_line_end(&l)), SKC_LOGFMT_OK);
    assert_string_equal(skc_logfmt_get(&f, "truncated"), "1");
    assert_string_equal(skc_logfmt_get(&f, "k"), big);
}

static void test_garbage(void **state)
{
    (void)state;
    assert_int_equal(parse(""), SKC_LOGFMT_OK);
    assert_int_equal(f.n, 0);
    assert_int_equal(parse("a=1 b=\"x y\"\r\n"), SKC_LOGFMT_OK);
    assert_string_equal(skc_logfmt_get(&f, "b"), "x y");
    assert_int_equal(parse("a=1 a=2"), SKC_LOGFMT_OK);
    assert_string_equal(skc_logfmt_get(&f, "a"), "2");
    struct {
        const char *s;
        enum skc_logfmt_status want;
        int pairs;
    } cases[] = {
        {"=x", SKC_LOGFMT_BAD, 0},       {"a=b=c", SKC_LOGFMT_BAD, 0},
        {"a=\"x\"y", SKC_LOGFMT_BAD, 0}, {"a=1 b\"=2", SKC_LOGFMT_BAD, 1},
        {"a=\"\\n\"", SKC_LOGFMT_BAD, 0}, {"a=\"x\ty\"", SKC_LOGFMT_BAD, 0},
        {"a=1\tb=2", SKC_LOGFMT_BAD, 0}, {"a=1\nb=2", SKC_LOGFMT_BAD, 0},
        {"a=1 b", SKC_LOGFMT_CUT, 1},    {"a=\"open", SKC_LOGFMT_CUT, 0},
        {"a=\"x\\", SKC_LOGFMT_CUT, 0},  {"hello world", SKC_LOGFMT_BAD, 0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        assert_int_equal(parse(cases[k].s), cases[k].want);
        assert_int_equal(f.n, cases[k].pairs);
    }
    assert_int_equal(skc_logfmt_parse(&f, "a=1\0b=2", 7), SKC_LOGFMT_BAD);
    static char big[SKC_LINE_MAX + 2];
    memset(big, 'a', sizeof big - 1);
    big[1] = '=';
    assert_int_equal(skc_logfmt_parse(&f, big, SKC_LINE_MAX + 1), SKC_LOGFMT_LONG);
    assert_int_equal(skc_logfmt_parse(&f, big, SKC_LINE_MAX), SKC_LOGFMT_OK);
    char many[SKC_LOGFMT_PAIRS * 4 + 8] = "";
    for (int k = 0; k <= SKC_LOGFMT_PAIRS; k++)
        strcat(many, "a=1 ");
    assert_int_equal(parse(many), SKC_LOGFMT_PAIRS_FULL);
    assert_int_equal(f.n, SKC_LOGFMT_PAIRS);
    assert_string_equal(skc_logfmt_status_str(SKC_LOGFMT_CUT), "cut line");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_values_round_trip), cmocka_unit_test(test_numbers),
        cmocka_unit_test(test_calibrator_events), cmocka_unit_test(test_slip_events),
        cmocka_unit_test(test_cut_lines),
        cmocka_unit_test(test_garbage),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
