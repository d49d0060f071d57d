/*
** test_bvh.c: the BVH export read back by an independent reader written here
** to the rules Blender's importer applies (keywords, brace structure, channel
** counts, "Frames:" / "Frame Time:", one line of exactly the channels per
** frame), then forward kinematics on it: on an exact synthetic skeleton every
** joint lands on the true joint within 1e-6 m in every frame, and every end
** site on its sensor.
*/
#include "testutil.h"

#include "skelcal/bvh.h"
#include "synth.h"

#include "bvhread.h"

/* ---- the tests ----------------------------------------------------------- */

static struct skc_calib cal;

static char *export_synthetic(struct synth *s, int nf, double scale, size_t *len)
{
    skc_calib_init(&cal, SKC_HIER_INFER);
    synth_name_all(&cal, s->m);
    assert_int_equal(cal.n, s->m);
    assert_int_equal(skc_calib_set_root(&cal, 0), SKC_OK);
    assert_int_equal(synth_feed(s, &cal, nf, -1), SKC_OK);
    assert_int_equal(skc_calib_solve(&cal), SKC_OK);
    char *buf = NULL;
    FILE *out = open_memstream(&buf, len);
    assert_non_null(out);
    struct skc_bvh bvh;
    assert_int_equal(skc_bvh_begin(&bvh, out, &cal, 1.0 / 60, (uint64_t)nf, scale), SKC_OK);
    for (int k = 0; k < nf; k++) {
        struct skc_pose pose[SYNTH_MAX];
        synth_pose(s, k / 60.0, pose);
        assert_int_equal(skc_bvh_frame(&bvh, out, pose, ((uint64_t)1 << s->m) - 1), SKC_OK);
    }
    assert_int_equal(skc_bvh_finish(&bvh, out), SKC_OK);
    assert_int_equal(fclose(out), 0);
    return buf;
}

static void test_exact_skeleton_round_trip(void **state)
{
    (void)state;
    struct synth s;
    synth_init_human(&s, 12);
    enum { NF = 600 };
    size_t len;
    char *text = export_synthetic(&s, NF, 100.0, &len);
    static struct bvh_file b;
    assert_true(parse_bvh(text, &b));
    assert_int_equal(b.n, 15);
    assert_int_equal(b.frames, NF);
    assert_int_equal(b.channels, 6 + 3 * 14);
    assert_near(b.frame_time, 1.0 / 60, 1e-8);
    /* BVH joint name -> body */
    int body[MAXJ];
    for (int i = 0; i < b.n; i++) {
        assert_int_equal(sscanf(b.j[i].name, "b%d", &body[i]), 1);
        if (b.j[i].parent >= 0) /* BVH joints come after their parents */
            assert_int_equal(s.parent[body[i]], body[b.j[i].parent]);
    }
    double worst = 0.0, worst_end = 0.0, worst_rot = 0.0;
    static double C0[MAXJ][9]; /* W^T R of frame 0: the constant of each body */
    for (long f = 0; f < NF; f++) {
        double pos[MAXJ][3], endp[MAXJ][3], W[MAXJ][9];
        struct skc_pose pose[SYNTH_MAX];
        fk_rot(&b, f, 100.0, pos, endp, W);
        synth_pose(&s, (double)f / 60.0, pose);
        for (int i = 0; i < b.n; i++) {
            int u = body[i], p = s.parent[u];
            double truth[3];
            if (p < 0) {
                memcpy(truth, pose[u].t, sizeof truth); /* the root sits at its sensor */
            } else {
                skc_mat3_apply(pose[p].R, s.l[u], truth);
                for (int a = 0; a < 3; a++)
                    truth[a] += pose[p].t[a];
            }
            for (int a = 0; a < 3; a++)
                worst = fmax(worst, fabs(pos[i][a] - truth[a]));
            if (b.j[i].end)
                for (int a = 0; a < 3; a++)
                    worst_end = fmax(worst_end, fabs(endp[i][a] - pose[u].t[a]));
            /* the file's rotation of each body is the sensor's measured one
            ** up to a constant of that body: W^T R the same in every frame */
            double C[9];
            skc_mat3_tmul(W[i], pose[u].R, C);
            if (f == 0)
                memcpy(C0[i], C, sizeof C);
            for (int a = 0; a < 9; a++)
                worst_rot = fmax(worst_rot, fabs(C[a] - C0[i][a]));
        }
    }
    print_message("BVH rotations: W^T R constant per body to %.2g\n", worst_rot);
    assert_true(worst_rot < 1e-6); /* angles written to 1e-6 deg */
    print_message("BVH forward kinematics vs truth: joints %.2g m, end sites %.2g m\n", worst,
                  worst_end);
    assert_true(worst < 1e-6);
    assert_true(worst_end < 1e-6);
    free(b.motion);
    free(text);
}

static void test_noisy_joints_stay_together(void **state)
{
    /* with noise the measured joint points of child and parent disagree (the
    ** residual); through the BVH each joint is one point: the child's
    ** sensor rotation and the parent's chain agree on it exactly, and the
    ** offsets are the fitted limb vectors */
    (void)state;
    struct synth s;
    synth_init(&s, 8, 3);
    s.noise_pos_m = 0.002;
    s.noise_rot_rad = 0.01;
    size_t len;
    char *text = export_synthetic(&s, 400, 1.0, &len);
    static struct bvh_file b;
    assert_true(parse_bvh(text, &b));
    for (int i = 0; i < b.n; i++) {
        int u, p;
        assert_int_equal(sscanf(b.j[i].name, "b%d", &u), 1);
        if (b.j[i].parent < 0)
            continue;
        assert_int_equal(sscanf(b.j[b.j[i].parent].name, "b%d", &p), 1);
        double off[3];
        for (int a = 0; a < 3; a++)
            off[a] = cal.joint[u].l[a] - (cal.tree.parent[p] >= 0 ? cal.joint[p].c[a] : 0.0);
        for (int a = 0; a < 3; a++)
            assert_near(b.j[i].off[a], off[a], 1e-6);
    }
    free(b.motion);
    free(text);
}

static void test_euler_round_trip(void **state)
{
    (void)state;
    uint64_t r = 3;
    for (int k = 0; k < 2000; k++) {
        double q[4];
        for (int i = 0; i < 4; i++)
            q[i] = synth_normal(&r);
        double R[9], R2[9], z, x, y;
        skc_quat_to_matrix(q, R);
        if (k == 0) { /* gimbal lock: x = 90 deg */
            skc_bvh_matrix_zxy(0.3, M_PI / 2, -0.2, R);
        }
        skc_bvh_euler_zxy(R, &z, &x, &y);
        skc_bvh_matrix_zxy(z, x, y, R2);
        for (int i = 0; i < 9; i++)
            assert_near(R2[i], R[i], 1e-9);
    }
}

static void test_frame_count_corrected(void **state)
{
    /* declared 5, wrote 3: the count is put right in place */
    (void)state;
    struct synth s;
    synth_init(&s, 3, 2);
    size_t len;
    char *text = export_synthetic(&s, 50, 100.0, &len);
    free(text);
    FILE *f = tmpfile();
    assert_non_null(f);
    struct skc_bvh bvh;
    assert_int_equal(skc_bvh_begin(&bvh, f, &cal, 0.01, 5, 100.0), SKC_OK);
    struct skc_pose pose[SYNTH_MAX];
    synth_pose(&s, 0.0, pose);
    for (int k = 0; k < 3; k++)
        assert_int_equal(skc_bvh_frame(&bvh, f, pose, 7), SKC_OK);
    assert_int_equal(skc_bvh_finish(&bvh, f), SKC_OK);
    rewind(f);
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    static struct bvh_file b;
    assert_true(parse_bvh(buf, &b));
    assert_int_equal(b.frames, 3);
    free(b.motion);
}

static void test_refusals(void **state)
{
    (void)state;
    struct skc_bvh bvh;
    skc_calib_init(&cal, SKC_HIER_INFER);
    assert_int_equal(skc_bvh_begin(&bvh, stdout, &cal, 0.01, 10, 100.0), SKC_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_skeleton_round_trip),
        cmocka_unit_test(test_noisy_joints_stay_together),
        cmocka_unit_test(test_euler_round_trip),
        cmocka_unit_test(test_frame_count_corrected),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
