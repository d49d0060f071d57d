/* test_console_model.c: what skelcal-console shows for given status lines
** (tools/console/model.c), without a terminal: rows recomputed from the
** lines' own numbers, alerts until acknowledged, the layout at 80x24. */
#include "testutil.h"

#include "console/model.h"
#include "skelcal/console.h"
#include "skelcal/logfmt.h"
#include "synth.h"

static struct con_model m;
static struct con_screen s;

static void feed(const char *line)
{
    con_model_line(&m, line, strlen(line));
}

/* The row that starts (after indentation) with name followed by a space. */
static const struct con_row *row_of(const char *name, int *indent)
{
    for (int i = 0; i < s.n; i++) {
        const char *t = s.row[i].text;
        int k = 0;
        while (t[k] == ' ')
            k++;
        size_t n = strlen(name);
        if (strncmp(t + k, name, n) == 0 && t[(size_t)k + n] == ' ') {
            if (indent)
                *indent = k;
            return &s.row[i];
        }
    }
    return NULL;
}

static int screen_has(const char *text)
{
    for (int i = 0; i < s.n; i++)
        if (strstr(s.row[i].text, text))
            return 1;
    return 0;
}

static void check_fits(int cols, int rows)
{
    assert_true(s.n <= rows);
    for (int i = 0; i < s.n; i++)
        assert_true((int)strlen(s.row[i].text) <= cols);
}

/* The calibrator's own lines for a three-body chain with a hinge: every row
** shows what those lines say, recomputed here from the calibration. */
static void test_rows_from_the_writer(void **state)
{
    (void)state;
    static struct skc_calib c;
    struct synth sy;
    synth_init(&sy, 4, 5);
    sy.hinge[2] = 1;
    sy.noise_pos_m = 0.001;
    skc_calib_init(&c, SKC_HIER_INFER);
    synth_name_all(&c, 4);
    assert_int_equal(skc_calib_set_root(&c, 0), SKC_OK);
    /* few frames: some joints not done yet, so bars are partly full */
    assert_int_equal(synth_feed(&sy, &c, 90, -1), SKC_OK);
    assert_int_equal(skc_calib_solve(&c), SKC_OK);
    struct skc_watch w;
    /* a threshold below the first joint's sigma, so some bars are partial */
    double done_m = 0.8 * c.joint[1].sigma_m;
    assert_true(done_m > 1e-6);
    skc_watch_init(&w, done_m);
    static struct test_lines ls;
    skc_console_events(&w, &c, 1797249600.0, test_collect, &ls);
    struct skc_console_stats st = {12.0, 60.0, 1000, 2, 3, 1, 0, 0, "fob"};
    struct skc_line l;
    skc_console_summary(&l, &c, &st, &w, 1797249600.0);
    test_collect(&ls, skc_line_end(&l));
    skc_console_joints(&w, &c, 1797249600.0, test_collect, &ls);

    con_model_init(&m, "test");
    for (char *p = ls.text, *e; (e = strchr(p, '\n')) != NULL; p = e + 1)
        assert_int_equal(con_model_line(&m, p, (size_t)(e - p + 1)), 1);
    assert_int_equal(m.ignored, 0);
    con_render(&m, 80, 24, &s);
    check_fits(80, 24);
    assert_true(screen_has(" fob  device up"));
    assert_true(screen_has("frames 90 "));
    int partial = 0;
    for (int i = 0; i < c.n; i++) {
        int indent = -1, depth = 0;
        for (int p = c.tree.parent[i]; p >= 0; p = c.tree.parent[p])
            depth++;
        const struct con_row *r = row_of(c.sensor[i].name, &indent);
        assert_non_null(r);
        assert_int_equal(indent, 2 * depth);
        if (c.tree.parent[i] < 0) {
            assert_non_null(strstr(r->text, " root"));
            continue;
        }
        const struct skc_joint *j = &c.joint[i];
        struct skc_guide g;
        skc_guide_joint(j, done_m, &g);
        char want[64];
        snprintf(want, sizeof want, " %6.2f %6.2f ", 1e3 * j->rms_m, 1e3 * j->sigma_m);
        assert_non_null(strstr(r->text, want));
        /* the bar: a tenth per 10 % of (threshold / sigma)^2, full only when done */
        double progress = g.state == SKC_GUIDE_DONE ? 1.0 : fmin(1.0, pow(done_m / j->sigma_m, 2));
        int fill = g.state == SKC_GUIDE_DONE ? 10 : (int)floor(progress * 10 + 1e-9);
        if (fill == 10 && g.state != SKC_GUIDE_DONE)
            fill = 9;
        partial += fill > 0 && fill < 10;
        char bar[16] = "[";
        for (int k = 0; k < 10; k++)
            strcat(bar, k < fill ? "#" : ".");
        strcat(bar, "]");
        const char *after = strstr(r->text, bar);
        assert_non_null(after);
        /* then the advice, as much as 80 columns hold: in brief, what to do */
        after += strlen(bar) + 1;
        char brief[96];
        const char *advice = g.state == SKC_GUIDE_DONE ? "done" : brief;
        if (g.state == SKC_GUIDE_WEAK) {
            assert_true(sscanf(g.advice, "needs more motion: rotate about sensor %c or %c",
                               &brief[60], &brief[61]) == 2);
            snprintf(brief, 60, "rotate about sensor %c or %c", brief[60], brief[61]);
        } else if (g.state == SKC_GUIDE_ONE_AXIS) {
            char a;
            assert_true(sscanf(g.advice, "only one axis so far (about sensor %c)", &a) == 1);
            /* the two axes it has not turned about */
            snprintf(brief, sizeof brief, "rotate about sensor %c or %c", a == 'x' ? 'y' : 'x',
                     a == 'z' ? 'y' : 'z');
        } else {
            snprintf(brief, sizeof brief, "%s", g.advice);
        }
        size_t shown = strlen(after) < strlen(advice) ? strlen(after) : strlen(advice);
        assert_true(shown >= 4);
        assert_memory_equal(after, advice, shown);
        assert_int_equal(r->color, g.state == SKC_GUIDE_DONE                               ? CON_DONE
                                   : g.state == SKC_GUIDE_WEAK || g.state == SKC_GUIDE_ONE_AXIS ? CON_WORKING
                                                                                          : CON_NEEDS);
        if (j->type == SKC_JOINT_HINGE) {
            snprintf(want, sizeof want, "axis %+.2f %+.2f %+.2f", j->axis_c[0], j->axis_c[1],
                     j->axis_c[2]);
            assert_non_null(strstr(r->text, want));
        }
    }
    assert_true(partial > 0); /* the threshold made some bars partial */
}

static const char *slip_line =
    "ts=2026-12-14T10:00:33.500Z event=slip sensor=l_shank time_s=33.02 detected_s=33.37 "
    "shift_mm=19.6 shift_sensor_mm=0.2,-19.6,-0.8 joints=l_shank-l_thigh,l_foot-l_shank "
    "action=\"joints restarted; redo the take if the fit before matters\"\n";

static void chain(void)
{
    const char *names[] = {"pelvis", "l_thigh", "l_shank", "l_foot", "r_thigh", "r_shank",
                           "r_foot", "chest", "head", "l_upperarm", "l_forearm", "l_hand",
                           "r_upperarm", "r_forearm", "r_hand"};
    const char *parents[] = {"-", "pelvis", "l_thigh", "l_shank", "pelvis", "r_thigh",
                             "r_shank", "pelvis", "chest", "chest", "l_upperarm",
                             "l_forearm", "chest", "r_upperarm", "r_forearm"};
    char line[512];
    /* children before their parents: the order comes from the tree */
    for (int k = 14; k >= 1; k--) {
        snprintf(line, sizeof line,
                 "ts=2026-12-14T10:00:01.000Z event=joint_status joint=%s parent=%s type=ball "
                 "state=weak rms_mm=5.00 sigma_mm=%.2f progress=%.3f rotation_deg=20.0 "
                 "s6_rel=0.1 frames=100 advice=\"needs more motion: rotate about sensor x or "
                 "y, +-3.0 mm so far\"\n",
                 names[k], parents[k], 1.0 + k, 0.05 * k);
        feed(line);
    }
}

static void test_alerts_stay_until_acknowledged(void **state)
{
    (void)state;
    con_model_init(&m, "unix:/tmp/s");
    chain();
    feed(slip_line);
    feed("ts=2026-12-14T10:00:40.000Z event=slip_transient sensor=pelvis time_s=40.0 "
         "shift_mm=12.5 count=1 total=2 advice=\"the sensor is loose: re-tape it; its slips no "
         "longer restart anything\"\n");
    feed("ts=2026-12-14T10:00:41.000Z event=slip_transient sensor=chest time_s=41.0 "
         "shift_mm=8.0 count=1 total=3 advice=\"moved and came back: is the sensor loose? "
         "nothing restarted\"\n");
    assert_int_equal(m.n_alerts, 2);
    /* many more lines later the alerts are still there */
    for (int k = 0; k < 50; k++)
        feed("ts=2026-12-14T10:00:42.000Z event=summary elapsed_s=42.0 rate_hz=120.0 "
             "frames=5040 slips=1 device=up\n");
    con_render(&m, 80, 24, &s);
    check_fits(80, 24);
    assert_true(screen_has("! SLIP l_shank 19.6 mm at 33.02 s, restarted l_shank-l_thigh,l_foot-l_shank"));
    /* the advice in brief at 80 columns, whole when wide */
    assert_non_null(strstr(row_of("l_thigh", NULL)->text, "] rotate about sensor x or y"));
    assert_null(strstr(row_of("l_thigh", NULL)->text, ", +-"));
    feed("ts=2026-12-14T10:00:43.000Z event=guidance joint=r_shank parent=r_thigh "
         "state=one_axis sigma_mm=4.00 rotation_deg=30.0 s6_rel=0.0010 advice=\"only one axis "
         "so far (about sensor z), rotate about another\"\n");
    feed("ts=2026-12-14T10:00:43.000Z event=guidance joint=r_foot parent=r_shank "
         "state=no_data sigma_mm=inf rotation_deg=0.0 s6_rel=0.0000 advice=\"restarted after a "
         "slip: move it again\"\n");
    con_render(&m, 80, 24, &s);
    assert_non_null(strstr(row_of("r_shank", NULL)->text, "] rotate about sensor x or y"));
    assert_int_equal(row_of("r_shank", NULL)->color, CON_WORKING);
    assert_non_null(strstr(row_of("r_foot", NULL)->text, "] slipped: move it again"));
    assert_int_equal(row_of("r_foot", NULL)->color, CON_NEEDS);
    con_render(&m, 160, 40, &s);
    assert_non_null(strstr(row_of("l_thigh", NULL)->text,
                           "] needs more motion: rotate about sensor x or y, +-3.0 mm so far"));
    con_render(&m, 80, 24, &s);
    assert_true(screen_has("l_shank-l_thigh,l_foot-l_shank"));
    assert_true(screen_has("! LOOSE pelvis moved 12.5 mm and back: re-tape it"));
    assert_false(screen_has("LOOSE chest"));
    assert_true(screen_has("slips 1"));
    assert_false(screen_has("not seen here")); /* the summary counts the one alerted */
    /* every joint row, in tree order, even at 80x24 */
    int last = -1;
    /* depth first, children in the order first seen (r_hand's line came first) */
    const char *order[] = {"pelvis", "chest", "r_upperarm", "r_forearm", "r_hand",
                           "l_upperarm", "head", "r_thigh", "r_shank", "l_thigh", "l_foot"};
    for (int k = 0; k < 11; k++) {
        const struct con_row *r = row_of(order[k], NULL);
        assert_non_null(r);
        assert_true(r - s.row > last);
        last = (int)(r - s.row);
    }
    for (int k = 0; k < m.n_nodes; k++)
        assert_non_null(row_of(m.node[k].name, NULL));
    assert_int_equal(con_model_ack(&m), 1);
    con_render(&m, 80, 24, &s);
    assert_false(screen_has("! SLIP"));
    assert_true(screen_has("! LOOSE pelvis"));
    assert_int_equal(con_model_ack(&m), 1);
    assert_int_equal(con_model_ack(&m), 0);
    con_render(&m, 80, 24, &s);
    assert_false(screen_has("! "));
}

/* A console that connects late: the summary's count of slips it never saw. */
static void test_slips_before_connecting(void **state)
{
    (void)state;
    con_model_init(&m, "x");
    chain();
    feed("ts=2026-12-14T10:00:42.000Z event=summary frames=5040 slips=2 device=up\n");
    assert_int_equal(m.n_alerts, 1);
    feed("ts=2026-12-14T10:00:43.000Z event=summary frames=5160 slips=2 device=up\n");
    assert_int_equal(m.n_alerts, 1);
    feed(slip_line);
    feed("ts=2026-12-14T10:00:44.000Z event=summary frames=5280 slips=3 device=up\n");
    assert_int_equal(m.n_alerts, 2);
    con_render(&m, 80, 24, &s);
    assert_true(screen_has("! SLIP 2 slips not seen here: see the daemon's log and report"));
    assert_true(screen_has("! SLIP l_shank 19.6 mm"));
}

static void test_small_and_wide_terminals(void **state)
{
    (void)state;
    con_model_init(&m, "x");
    chain();
    feed(slip_line);
    con_render(&m, 80, 12, &s);
    check_fits(80, 12);
    assert_true(screen_has("! SLIP l_shank"));   /* the alert before the joints */
    assert_true(screen_has("more (a taller terminal shows them)"));
    con_render(&m, 200, 60, &s);
    check_fits(200, 60);
    assert_true(screen_has("l_shank-l_thigh,l_foot-l_shank"));
    const struct con_row *r = row_of("l_hand", NULL);
    assert_non_null(r);
    /* wide: a 20-character bar, 0.05 * 11 of it full */
    assert_non_null(strstr(r->text, "[###########.........]"));
    /* 80 columns: a 10-character bar, whole tenths only (0.05 shows none, 0.15 one) */
    con_render(&m, 80, 40, &s);
    const char *bars[][2] = {{"l_thigh", "[..........]"}, {"l_shank", "[#.........]"},
                             {"l_foot", "[#.........]"}, {"r_foot", "[###.......]"}};
    for (int k = 0; k < 4; k++) {
        r = row_of(bars[k][0], NULL);
        assert_non_null(r);
        assert_non_null(strstr(r->text, bars[k][1]));
    }
    con_render(&m, 10, 3, &s); /* clamped to the smallest layout */
    check_fits(CON_COLS_MIN, CON_ROWS_MIN);
    /* every row the plain view prints */
    con_render(&m, 80, 0, &s);
    assert_non_null(row_of("r_hand", NULL));
    assert_true(screen_has("event") == 0);
}

static void test_any_line(void **state)
{
    (void)state;
    con_model_init(&m, "x");
    chain();
    const char *junk[] = {"", "garbage", "\x01\x02\xff", "a=\"open", "event=", "=x y=",
                          "ts=2026-12-14T10:00:01.000Z event=joint_status joint=",
                          "ts=2026-12-14T10:00:01.000Z event=joint_status joint=l_foot "
                          "parent=l_shank progress=notanumber sigma_mm=inf"};
    for (size_t k = 0; k < sizeof junk / sizeof junk[0]; k++)
        feed(junk[k]);
    assert_int_equal(m.ignored, 6);
    feed("ts=2026-12-14T10:00:02.000Z event=brand_new colour=\"bright blue\" n=3\n");
    con_render(&m, 80, 24, &s);
    assert_true(screen_has("10:00:02 brand_new colour=\"bright blue\" n=3"));
    assert_true(screen_has("6 ignored"));
    const struct con_row *r = row_of("l_foot", NULL);
    assert_non_null(r);
    assert_non_null(strstr(r->text, "     - [")); /* sigma inf: no number */
    /* a cycle a line claims does not hang or hide the bodies */
    feed("ts=2026-12-14T10:00:03.000Z event=hierarchy root=pelvis "
         "parents=pelvis:l_foot,l_thigh:pelvis trees=1\n");
    con_render(&m, 80, 0, &s);
    for (int k = 0; k < m.n_nodes; k++)
        assert_non_null(row_of(m.node[k].name, NULL));
    /* more bodies than fit: counted, not written past the end */
    char line[256];
    for (int k = 0; k < CON_NODES + 5; k++) {
        snprintf(line, sizeof line, "ts=x event=guidance joint=extra%d parent=pelvis state=done "
                                    "advice=done\n", k);
        feed(line);
    }
    assert_int_equal(m.n_nodes, CON_NODES);
    assert_true(m.nodes_missed > 0);
    /* a daemon started again: a new take, the last one's rows and alerts go */
    feed(slip_line);
    unsigned long lines = m.lines;
    feed("ts=2026-12-14T11:00:00.000Z event=started port=/dev/ttyUSB0 tracker=fob\n");
    con_render(&m, 80, 24, &s);
    assert_int_equal(m.n_nodes, 0);
    assert_int_equal(m.n_alerts, 0);
    assert_int_equal(m.lines, lines + 1);
    assert_true(screen_has("skelcal-console  x  fob"));
    assert_true(screen_has("11:00:00 started port=/dev/ttyUSB0 tracker=fob"));
    assert_false(screen_has("brand_new"));
}

/* A take through a given skeleton: each joint_fit line's numbers are the
** model's and its row's, a joint beyond its tolerance is flagged, a moved
** sensor stays until acknowledged, a slip dated back keeps both times. */
static void test_skeleton_fit(void **state)
{
    (void)state;
    con_model_init(&m, "x");
    const char *joint[] = {"l_thigh", "l_shank", "l_foot"}, *parent[] = {"pelvis", "l_thigh",
                                                                         "l_shank"};
    const double rms[] = {3.25, 7.5, 1.0}, max[] = {9.75, 21.125, 2.5}, worst[] = {1.5, 12.25, 0.125};
    const double shift[] = {0.5, 14.75, 2.0}, tol[] = {6.0, 6.0, 8.5};
    const long long frames[] = {1200, 1180, 990};
    char line[512], want[256];
    for (int k = 0; k < 3; k++) {
        snprintf(line, sizeof line,
                 "ts=2026-12-14T10:00:05.000Z event=joint_fit joint=%s parent=%s frames=%lld "
                 "rms_mm=%.2f max_mm=%.2f worst_s=%.3f shift_mm=%.2f tol_mm=%.2f fits=%s\n",
                 joint[k], parent[k], frames[k], rms[k], max[k], worst[k], shift[k], tol[k],
                 shift[k] <= tol[k] ? "yes" : "no");
        feed(line);
    }
    assert_int_equal(m.n_nodes, 4); /* and the root, pelvis */
    for (int k = 0; k < 3; k++) {
        const struct con_node *j = NULL;
        for (int i = 0; i < m.n_nodes; i++)
            if (strcmp(m.node[i].name, joint[k]) == 0)
                j = &m.node[i];
        assert_non_null(j);
        assert_string_equal(j->parent, parent[k]);
        assert_true(j->has_fit);
        assert_int_equal(j->fits, shift[k] <= tol[k]);
        assert_int_equal(j->fit_frames, frames[k]);
        assert_near(j->fit_rms_mm, rms[k], 0.005);
        assert_near(j->fit_max_mm, max[k], 0.005);
        assert_near(j->fit_worst_s, worst[k], 0.0005);
        assert_near(j->fit_shift_mm, shift[k], 0.005);
        assert_near(j->fit_tol_mm, tol[k], 0.005);
    }
    con_render(&m, 80, 24, &s);
    check_fits(80, 24);
    for (int k = 0; k < 3; k++) {
        int fits = shift[k] <= tol[k];
        const struct con_row *r = row_of(joint[k], NULL);
        assert_non_null(r);
        snprintf(want, sizeof want, " %-6s %6.2f %6.2f %6.2f %6.2f %8.3f %7lld",
                 fits ? "fits" : "NO FIT", rms[k], shift[k], tol[k], max[k], worst[k], frames[k]);
        assert_non_null(strstr(r->text, want));
        assert_int_equal(r->color, fits ? CON_DONE : CON_NEEDS);
    }
    assert_true(screen_has("skeleton: 1 of 3 joints do not fit: l_shank"));
    assert_true(screen_has(" fit    rms mm  shift tol mm max mm  worst s  frames"));
    assert_false(screen_has("progress"));
    /* l_shank fits again: every joint does */
    feed("ts=2026-12-14T10:00:06.000Z event=joint_fit joint=l_shank parent=l_thigh frames=1300 "
         "rms_mm=2.00 max_mm=5.00 worst_s=3.000 shift_mm=1.00 tol_mm=6.00 fits=yes\n");
    con_render(&m, 80, 24, &s);
    assert_true(screen_has("skeleton: all 3 joints fit"));
    assert_non_null(strstr(row_of("l_shank", NULL)->text, " fits     2.00   1.00   6.00"));

    /* a sensor moved: which, when, how far; kept through many lines */
    feed("ts=2026-12-14T10:00:41.500Z event=sensor_moved sensor=l_foot shift_mm=15.2 "
         "shift_sensor_mm=0.4,-15.1,1.2 seen=persistently advice=\"skelcal-solve --skeleton "
         "--reestimate on the capture re-estimates its placement\"\n");
    for (int k = 0; k < 40; k++)
        feed("ts=2026-12-14T10:00:42.000Z event=summary elapsed_s=42.0 frames=5040 slips=0\n");
    assert_int_equal(m.n_alerts, 1);
    assert_string_equal(m.alert[0].kind, "MOVED");
    assert_string_equal(m.alert[0].sensor, "l_foot");
    snprintf(want, sizeof want, "l_foot moved 15.2 mm at 10:00:41 (in %d solves in a row; "
             "0.4,-15.1,1.2 mm in its frame)", SKC_MOVED_PERSIST);
    assert_non_null(strstr(m.alert[0].text, want));
    con_render(&m, 80, 24, &s);
    check_fits(80, 24);
    assert_true(screen_has("! MOVED l_foot moved 15.2 mm at 10:00:41"));
    assert_int_equal(con_model_ack(&m), 1);
    con_render(&m, 80, 24, &s);
    assert_false(screen_has("MOVED"));
    feed("ts=2026-12-14T10:09:00.000Z event=sensor_moved sensor=head shift_mm=9.0 "
         "shift_sensor_mm=9,0,0 seen=at_end advice=x\n");
    assert_non_null(strstr(m.alert[0].text, "head moved 9.0 mm at 10:09:00 (found at the end; "));
    /* the take's stop leaves it up: only 'a' or a new take takes it away */
    feed("ts=2026-12-14T10:09:01.000Z event=stopped frames=5040 exit=0\n");
    con_render(&m, 80, 24, &s);
    assert_true(screen_has("! MOVED head moved 9.0 mm"));
    con_model_ack(&m);

    /* a slip dated back at the end: the onset, and when it was seen */
    feed(slip_line);
    /* another sensor's leaves the alert as it was */
    feed("ts=2026-12-14T10:09:02.000Z event=slip_located sensor=l_foot time_s=1.00 "
         "was_s=33.02 shift_mm=5.0 action=x\n");
    assert_non_null(strstr(m.alert[0].text, "l_shank 19.6 mm at 33.02 s, restarted"));
    feed("ts=2026-12-14T10:09:02.000Z event=slip_located sensor=l_shank time_s=30.40 "
         "was_s=33.02 shift_mm=19.6 action=\"dated back\"\n");
    con_render(&m, 160, 0, &s);
    assert_true(screen_has("! SLIP l_shank 19.6 mm at 30.40 s (seen 33.02 s), restarted "
                           "l_shank-l_thigh,l_foot-l_shank"));
    /* a second one for a time the alert no longer gives leaves it */
    feed("ts=2026-12-14T10:09:02.000Z event=slip_located sensor=l_shank time_s=1.00 "
         "was_s=33.02 shift_mm=5.0 action=x\n");
    con_render(&m, 160, 0, &s);
    assert_true(screen_has("! SLIP l_shank 19.6 mm at 30.40 s (seen 33.02 s), restarted"));
    assert_true(screen_has("10:09:02 slip_located sensor=l_shank time_s=1.00"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rows_from_the_writer),
        cmocka_unit_test(test_alerts_stay_until_acknowledged),
        cmocka_unit_test(test_slips_before_connecting),
        cmocka_unit_test(test_small_and_wide_terminals),
        cmocka_unit_test(test_any_line),
        cmocka_unit_test(test_skeleton_fit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
