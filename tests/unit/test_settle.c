/*
** test_settle.c: clean data is never judged corrupted. skelcal-sim's human
** exercise take (one body moved at a time, after long rests) with the fob
** noise preset, the same options as on the command line, into the
** calibrator as skelcal-solve runs it (solved every second), the hierarchy
** given and inferred:
**   - no sample is refused (outlier or otherwise), none taken back later,
**     and no joint held out of any frame's sums (src/outlier.c);
**   - after every solve, the steady mask (the joints src/outlier.c may judge
**     by) is recomputed here from the two solves' centres: a joint with the
**     same parent, solved both times, whose centre moved less than
**     SKC_OUTLIER_ARM_SIGMA_M in both frames;
**   - the judge did judge: by the end every joint is steady and armed.
*/
#include "testutil.h"

#include "sim/cli.h"
#include "sim/gen.h"
#include "skelcal/calib.h"
#include "skelcal/outlier.h"

static struct skc_calib cal;
static struct skc_frame frame;
static struct skc_sim_frame sf;
static struct skc_joint before[SKC_MAX_SENSORS];
static int before_parent[SKC_MAX_SENSORS];

static double dist(const double a[3], const double b[3])
{
    double s = 0.0;
    for (int i = 0; i < 3; i++)
        s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s);
}

/* The steady mask from the joints before the solve and after. */
static uint64_t steady_of(const struct skc_calib *c, int have_before)
{
    uint64_t m = 0;
    for (int i = 0; i < c->n && have_before; i++) {
        const struct skc_joint *a = &before[i], *b = &c->joint[i];
        if (c->tree.parent[i] < 0 || c->tree.parent[i] != before_parent[i] ||
            a->type == SKC_JOINT_UNDETERMINED || b->type == SKC_JOINT_UNDETERMINED)
            continue;
        if (dist(a->c, b->c) < SKC_OUTLIER_ARM_SIGMA_M && dist(a->l, b->l) < SKC_OUTLIER_ARM_SIGMA_M)
            m |= (uint64_t)1 << i;
    }
    return m;
}

static void run(int given)
{
    static char a0[] = "skelcal-sim", a1[] = "--model", a2[] = "human", a3[] = "--motion",
                a4[] = "exercise", a5[] = "--no-hinges", a6[] = "--preset", a7[] = "fob",
                a8[] = "--out", a9[] = "x";
    char *argv[] = {a0, a1, a2, a3, a4, a5, a6, a7, a8, a9};
    struct skc_sim_config cfg;
    char out[64], err[512] = "";
    int help = 0;
    assert_int_equal(skc_sim_cli_parse(10, argv, &cfg, out, sizeof out, &help, err, sizeof err),
                     SKC_OK);
    struct skc_sim *sim = calloc(1, sizeof *sim);
    assert_non_null(sim);
    if (skc_sim_open(sim, &cfg, err, sizeof err) != SKC_OK)
        fail_msg("%s", err);
    int n = sim->rig.n;
    assert_true(n <= SKC_MAX_SENSORS);

    skc_calib_init(&cal, given ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    for (int i = 0; i < n; i++) {
        int idx;
        assert_int_equal(skc_calib_sensor(&cal, sim->rig.b[i].name, &idx), SKC_OK);
        assert_int_equal(idx, i);
    }
    if (given)
        for (int i = 0; i < n; i++)
            assert_int_equal(skc_calib_set_parent(&cal, i, sim->rig.b[i].parent), SKC_OK);
    else
        assert_int_equal(skc_calib_set_root(&cal, 0), SKC_OK);
    int solves = 0;
    for (size_t k = 0; k < sim->frames; k++) {
        skc_sim_measured_frame(sim, k, &sf, &frame);
        assert_int_equal(skc_calib_add_frame(&cal, &frame), SKC_OK);
        /* as skelcal-solve's stream: once take time crosses each second */
        if (k == 0 || k % 120 != 0)
            continue;
        int had = cal.solved;
        memcpy(before, cal.joint, sizeof before);
        memcpy(before_parent, cal.tree.parent, sizeof before_parent);
        assert_int_equal(skc_calib_solve(&cal), SKC_OK);
        assert_int_equal(cal.steady, steady_of(&cal, had));
        solves++;
    }
    assert_true(solves >= 50);
    assert_int_equal(cal.frames, sim->frames);
    uint64_t refused = 0;
    for (int r = 0; r < SKC_POSE_REASONS; r++)
        refused += cal.rejected[r];
    print_message("%s: %llu refused (%llu outlier), %llu taken back, %llu joint frames held "
                  "out, %llu late joints\n",
                  given ? "given" : "inferred", (unsigned long long)refused,
                  (unsigned long long)cal.rejected[SKC_POSE_OUTLIER],
                  (unsigned long long)cal.outlier.late,
                  (unsigned long long)cal.outlier.joint_frames,
                  (unsigned long long)cal.outlier.late_joints);
    for (int i = 0; i < n; i++) {
        assert_int_equal(cal.sensor[i].samples, sim->frames);
        assert_int_equal(cal.sensor[i].rejected, 0);
    }
    assert_int_equal(refused, 0);
    assert_int_equal(cal.outlier.late, 0);
    assert_int_equal(cal.outlier.joint_frames, 0);
    assert_int_equal(cal.outlier.late_joints, 0);
    /* every joint could judge by the end: the take did test the judge */
    for (int i = 0; i < n; i++) {
        if (cal.tree.parent[i] < 0)
            continue;
        assert_true(cal.steady >> i & 1u);
        assert_true(skc_outlier_armed(&cal.joint[i]));
    }
    skc_sim_close(sim);
    free(sim);
}

static void test_exercise_given(void **state)
{
    (void)state;
    run(1);
}

static void test_exercise_inferred(void **state)
{
    (void)state;
    run(0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exercise_given),
        cmocka_unit_test(test_exercise_inferred),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
