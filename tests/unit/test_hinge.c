/*
** test_hinge.c: the point of a hinge axis reported as its centre
** (src/hinge.c), on exact synthetic limbs whose true joint is known:
**   limb_line: a limb straight through the hinge at extension (bones at 70
**     degrees to the axis, not square to it): the placed centre is the true
**     joint within 1 mm in both frames for every sensor placement along the
**     axis, while the minimum-norm point moves with the sensors
**   two hinges in a row (elbow and wrist): both placed, each from the other
**   midpoint: one side without a joint; two bodies alone: the expected
**     point computed here from the truth
**   fit: a hinge with play about the centre: the least-squares point
**   the residual does not depend on the point on the axis (exact and noisy);
**     the residual log is written at the placed centre
**   report, table, status line, BVH, limb lengths and placements all use
**     the placed centre; the status line comes again when the rule changes
*/
#include "testutil.h"

#include "skelcal/bvh.h"
#include "skelcal/calib.h"
#include "skelcal/console.h"
#include "skelcal/report.h"
#include "skelcal/residual.h"
#include "skelcal/rot.h"
#include "synth.h"

static struct skc_calib cal;

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double dist3(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(dot3(d, d));
}

/* A unit vector orthogonal to unit a, turned by phi about a. */
static void ortho(const double a[3], double phi, double out[3])
{
    double e[3] = {1, 0, 0};
    if (fabs(a[0]) > 0.6) {
        e[0] = 0;
        e[1] = 1;
    }
    double p[3], q[3], ea = dot3(e, a);
    for (int i = 0; i < 3; i++)
        p[i] = e[i] - ea * a[i];
    double n = sqrt(dot3(p, p));
    for (int i = 0; i < 3; i++)
        p[i] /= n;
    q[0] = a[1] * p[2] - a[2] * p[1];
    q[1] = a[2] * p[0] - a[0] * p[2];
    q[2] = a[0] * p[1] - a[1] * p[0];
    for (int i = 0; i < 3; i++)
        out[i] = cos(phi) * p[i] + sin(phi) * q[i];
}

/* Unit vector at angle ang (rad) to unit a, its orthogonal part ortho(a, phi). */
static void at_angle(const double a[3], double ang, double phi, double out[3])
{
    double p[3];
    ortho(a, phi, p);
    for (int i = 0; i < 3; i++)
        out[i] = cos(ang) * a[i] + sin(ang) * p[i];
}

/* Body b's bone from its inboard joint along dir (its frame) for len m: the
** outboard joint k = b + 1 sits there (synth's l[k]). */
static void bone(struct synth *s, int b, const double dir[3], double len)
{
    for (int i = 0; i < 3; i++)
        s->l[b + 1][i] = s->c[b][i] + len * dir[i];
}

/* Bone ending at body b's outboard joint: its inboard joint is len m from the
** outboard joint k along dir (b's frame). */
static void bone_to(struct synth *s, int b, const double dir[3], double len)
{
    for (int i = 0; i < 3; i++)
        s->c[b][i] = s->l[b + 1][i] + len * dir[i];
}

/* Body b's sensor moved by d along unit u (its frame): its joints move by -d u. */
static void move_sensor(struct synth *s, int b, const double u[3], double d)
{
    for (int i = 0; i < 3; i++) {
        s->c[b][i] -= d * u[i];
        if (b + 1 < s->m)
            s->l[b + 1][i] -= d * u[i];
    }
}

static void chain(struct synth *s, int m, uint64_t seed)
{
    synth_init(s, m, seed);
    for (int i = 0; i < m; i++)
        s->parent[i] = i - 1;
}

/* Solve s (given hierarchy) from nf frames at 60 Hz. */
static void solve(struct synth *s, int nf)
{
    skc_calib_init(&cal, SKC_HIER_GIVEN);
    synth_name_all(&cal, s->m);
    assert_int_equal(cal.n, s->m);
    for (int i = 1; i < s->m; i++)
        assert_int_equal(skc_calib_set_parent(&cal, i, s->parent[i]), SKC_OK);
    assert_int_equal(synth_feed(s, &cal, nf, -1), SKC_OK);
    assert_int_equal(skc_calib_solve(&cal), SKC_OK);
}

/* The minimum-norm centre of joint k, straight from its accumulators. */
static void min_norm(int k, struct skc_joint *out)
{
    struct skc_pair pr;
    skc_calib_joint_pair(&cal, k, cal.tree.parent[k], &pr);
    assert_int_equal(skc_joint_solve(&pr, out), SKC_OK);
}

/* Hip-thigh-knee-shank-ankle: bodies 0 pelvis, 1 thigh, 2 shank, 3 foot; the
** knee (joint 2) a hinge about a; hip 0.42 m and ankle 0.39 m from the knee,
** both bones at 70 degrees to the axis, collinear at extension. Thigh and
** shank sensors moved by dt, ds along the axis from synth's random places. */
static void leg(struct synth *s, uint64_t seed, double dt, double ds)
{
    chain(s, 4, seed);
    s->hinge[2] = 1;
    const double *a = s->axis[2];
    double u[3], w[3];
    at_angle(a, 70.0 * M_PI / 180.0, 0.3, u);  /* knee to hip, thigh frame */
    at_angle(a, 110.0 * M_PI / 180.0, 2.1, w); /* knee to ankle, shank frame */
    bone_to(s, 1, u, 0.42);
    bone(s, 2, w, 0.39);
    move_sensor(s, 1, a, dt);
    move_sensor(s, 2, a, ds);
}

static void test_limb_line_any_placement(void **state)
{
    (void)state;
    static const double place[][2] = {{0, 0}, {0.08, -0.05}, {-0.10, 0.10}, {0.05, 0.12},
                                      {-0.07, -0.09}};
    const int np = (int)(sizeof place / sizeof place[0]);
    double body_l[5][3], mn_l[5][3];
    for (int k = 0; k < np; k++) {
        struct synth s;
        leg(&s, 11, place[k][0], place[k][1]);
        solve(&s, 2400);
        const struct skc_joint *j = &cal.joint[2];
        assert_int_equal(j->type, SKC_JOINT_HINGE);
        assert_int_equal(j->rule, SKC_CENTRE_LIMB_LINE);
        double ec = dist3(j->c, s.c[2]), el = dist3(j->l, s.l[2]);
        print_message("placement %+.2f %+.2f m: knee %.2g / %.2g m from the truth\n",
                      place[k][0], place[k][1], ec, el);
        assert_true(ec < 1e-3);
        assert_true(el < 1e-3);
        /* the axis stays the solve's, the shift leads back to the min-norm point */
        struct skc_joint mn;
        min_norm(2, &mn);
        for (int i = 0; i < 3; i++) {
            assert_near(j->axis_c[i], mn.axis_c[i], 1e-15);
            assert_near(j->axis_l[i], mn.axis_l[i], 1e-15);
            assert_near(j->c[i] - j->shift_m * j->axis_c[i], mn.c[i], 1e-6);
        }
        assert_near(j->sigma_m, mn.sigma_m, 1e-15);
        /* in body-fixed terms (the sensor's move undone) */
        for (int i = 0; i < 3; i++) {
            body_l[k][i] = j->l[i] + place[k][0] * s.axis[2][i];
            mn_l[k][i] = mn.l[i] + place[k][0] * s.axis[2][i];
        }
        /* limb lengths, placement: from the placed centre */
        assert_near(skc_calib_joint_distance(&cal, 1, 1, 2), 0.42, 1e-3);
        assert_near(skc_calib_joint_distance(&cal, 2, 2, 3), 0.39, 1e-3);
        double pl[3];
        assert_int_equal(skc_calib_placement(&cal, 2, pl), SKC_OK);
        for (int i = 0; i < 3; i++)
            assert_near(pl[i], -s.c[2][i], 1e-3);
    }
    double spread = 0.0, spread_mn = 0.0;
    for (int k = 1; k < np; k++) {
        double d = dist3(body_l[k], body_l[0]), dm = dist3(mn_l[k], mn_l[0]);
        spread = d > spread ? d : spread;
        spread_mn = dm > spread_mn ? dm : spread_mn;
    }
    print_message("placed knee spread %.2g m; min-norm point spread %.3f m\n", spread, spread_mn);
    assert_true(spread < 1e-3);
    assert_true(spread_mn > 0.03); /* what the rule removes */
}

/* Shoulder, elbow hinge, wrist hinge, hand, fingers: bodies 0..4, hinges at
** joints 2 and 3, each limb straight through its hinge at extension. */
static void test_two_hinges_in_a_row(void **state)
{
    (void)state;
    static const double place[][3] = {{0, 0, 0}, {0.06, -0.08, 0.05}, {-0.09, 0.07, -0.06}};
    for (int k = 0; k < 3; k++) {
        struct synth s;
        chain(&s, 5, 23);
        s.hinge[2] = s.hinge[3] = 1;
        const double *a2 = s.axis[2], *a3 = s.axis[3];
        double u1[3], w2[3], w3[3], p[3];
        at_angle(a2, 75.0 * M_PI / 180.0, 0.4, u1); /* elbow to shoulder, upper arm */
        at_angle(a2, 105.0 * M_PI / 180.0, 1.7, w2); /* elbow to wrist, forearm */
        bone_to(&s, 1, u1, 0.30);
        bone(&s, 2, w2, 0.26);
        /* wrist to fingers, hand: the same angle to a3 as the forearm's bone */
        double c3 = dot3(w2, a3);
        ortho(a3, 0.9, p);
        for (int i = 0; i < 3; i++)
            w3[i] = c3 * a3[i] + sqrt(1.0 - c3 * c3) * p[i];
        bone(&s, 3, w3, 0.09);
        move_sensor(&s, 2, a2, place[k][0]);
        move_sensor(&s, 3, a3, place[k][1]);
        move_sensor(&s, 1, a2, place[k][2]);
        solve(&s, 3000);
        for (int h = 2; h <= 3; h++) {
            const struct skc_joint *j = &cal.joint[h];
            assert_int_equal(j->type, SKC_JOINT_HINGE);
            assert_int_equal(j->rule, SKC_CENTRE_LIMB_LINE);
            double ec = dist3(j->c, s.c[h]), el = dist3(j->l, s.l[h]);
            print_message("placement %d hinge %d: %.2g / %.2g m from the truth\n", k, h, ec, el);
            assert_true(ec < 1e-3);
            assert_true(el < 1e-3);
        }
        assert_near(skc_calib_joint_distance(&cal, 2, 2, 3), 0.26, 1e-3);
    }
}

/* Expected midpoint-rule point: s = (s_H + s_K) / 2 about the true joint,
** H and K the references (parent and child frames), the axis a unit in both. */
static void expect_midpoint(const struct synth *s, int k, const double H[3], const double K[3],
                            double c[3], double l[3])
{
    const double *a = s->axis[k];
    double dH[3], dK[3];
    for (int i = 0; i < 3; i++) {
        dH[i] = H[i] - s->l[k][i];
        dK[i] = K[i] - s->c[k][i];
    }
    double m = 0.5 * (dot3(dH, a) + dot3(dK, a));
    for (int i = 0; i < 3; i++) {
        c[i] = s->c[k][i] + m * a[i];
        l[i] = s->l[k][i] + m * a[i];
    }
}

static void test_midpoint(void **state)
{
    (void)state;
    static const double zero[3] = {0, 0, 0};
    double c[3], l[3];
    /* pelvis, thigh, shank: the shank has no joint but the knee */
    struct synth s;
    chain(&s, 3, 5);
    s.hinge[2] = 1;
    solve(&s, 2400);
    const struct skc_joint *j = &cal.joint[2];
    assert_int_equal(j->type, SKC_JOINT_HINGE);
    assert_int_equal(j->rule, SKC_CENTRE_MIDPOINT);
    expect_midpoint(&s, 2, s.c[1], zero, c, l);
    assert_true(dist3(j->c, c) < 1e-6);
    assert_true(dist3(j->l, l) < 1e-6);
    struct skc_joint mn;
    min_norm(2, &mn);
    assert_true(dist3(mn.c, c) > 0.01); /* the hip moves it off the min-norm point */
    /* two bodies alone: both sensors */
    chain(&s, 2, 6);
    s.hinge[1] = 1;
    solve(&s, 2400);
    j = &cal.joint[1];
    assert_int_equal(j->type, SKC_JOINT_HINGE);
    assert_int_equal(j->rule, SKC_CENTRE_MIDPOINT);
    expect_midpoint(&s, 1, zero, zero, c, l);
    assert_true(dist3(j->c, c) < 1e-6);
    assert_true(dist3(j->l, l) < 1e-6);
}

/* A hinge with play: secondary rotations about axes through the true centre
** fix the point along the axis, whatever the neighbours say. */
static void test_fit(void **state)
{
    (void)state;
    for (int k = 0; k < 3; k++) {
        struct synth s;
        chain(&s, 3, 40 + (uint64_t)k);
        s.hinge[2] = 1;
        s.wobble[2] = 0.09;
        move_sensor(&s, 2, s.axis[2], 0.05 * (k + 1)); /* the min-norm point well off */
        solve(&s, 2400);
        const struct skc_joint *j = &cal.joint[2];
        print_message("play: s6/s5 %.3f, shift %.3f m, rule %s, %.2g m from the truth\n",
                      j->sv[5] / j->sv[4], j->shift_m, skc_centre_rule_str(j->rule),
                      dist3(j->c, s.c[2]));
        assert_int_equal(j->type, SKC_JOINT_HINGE);
        assert_int_equal(j->rule, SKC_CENTRE_FIT);
        assert_true(fabs(j->shift_m) > 0.01);
        assert_true(dist3(j->c, s.c[2]) < 1e-6);
        assert_true(dist3(j->l, s.l[2]) < 1e-6);
        assert_true(j->rms_m < 1e-6);
    }
}

/* rms over the frames of s, recomputed from the poses at centres c, l. */
static double rms_at(struct synth *s, int k, const double c[3], const double l[3], int nf)
{
    double sum = 0.0;
    int p = s->parent[k];
    s->rng = 0; /* synth's noise draws start again: the same samples */
    for (int f = 0; f < nf; f++) {
        struct skc_sample smp[SYNTH_MAX];
        synth_samples(s, f / 60.0, smp);
        double Rc[9], Rp[9], xc[3], xl[3];
        skc_quat_to_matrix(smp[k].q, Rc);
        skc_quat_to_matrix(smp[p].q, Rp);
        skc_mat3_apply(Rc, c, xc);
        skc_mat3_apply(Rp, l, xl);
        for (int i = 0; i < 3; i++) {
            double e = xc[i] + smp[k].t_m[i] - xl[i] - smp[p].t_m[i];
            sum += e * e;
        }
    }
    return sqrt(sum / nf);
}

static void test_residual_independent_of_point(void **state)
{
    (void)state;
    for (int noisy = 0; noisy < 2; noisy++) {
        struct synth s;
        leg(&s, 17, 0.06, -0.04);
        if (noisy) {
            s.noise_pos_m = 1e-3;
            s.noise_rot_rad = 0.3 * M_PI / 180.0;
        }
        s.rng = 0;
        solve(&s, 3000);
        const struct skc_joint *j = &cal.joint[2];
        assert_int_equal(j->type, SKC_JOINT_HINGE);
        assert_true(fabs(j->shift_m) > 0.02); /* the point did move */
        struct skc_joint mn;
        min_norm(2, &mn);
        double r_placed = rms_at(&s, 2, j->c, j->l, 3000);
        double r_mn = rms_at(&s, 2, mn.c, mn.l, 3000);
        print_message("%s: rms %.3g m placed, %.3g m at the min-norm point, reported %.3g m\n",
                      noisy ? "noisy" : "exact", r_placed, r_mn, j->rms_m);
        if (!noisy) {
            assert_true(r_placed < 1e-9);
            assert_true(r_mn < 1e-9);
        } else {
            assert_near(r_placed, r_mn, 0.01 * r_mn);
            assert_near(j->rms_m, r_placed, 1e-6 * r_placed); /* reported at the placed point */
            assert_true(dist3(j->c, s.c[2]) < 3e-3);
            assert_int_equal(j->rule, SKC_CENTRE_LIMB_LINE);
        }
    }
}

/* Text written by fn into a temporary file. */
static char text[1 << 16];

static void slurp(FILE *f)
{
    rewind(f);
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = '\0';
    fclose(f);
}

static void read_vec(const char *from, const char *key, const char *fmt, double v[3])
{
    const char *p = strstr(from, key);
    assert_non_null(p);
    assert_int_equal(sscanf(p + strlen(key), fmt, &v[0], &v[1], &v[2]), 3);
}

struct lines {
    char text[8192];
};

static void collect(void *ctx, const char *line)
{
    struct lines *ls = ctx;
    size_t n = strlen(ls->text);
    snprintf(ls->text + n, sizeof ls->text - n, "%s", line);
}

static void test_outputs_use_the_placed_centre(void **state)
{
    (void)state;
    struct synth s;
    leg(&s, 11, 0.08, -0.05);
    solve(&s, 2400);
    const struct skc_joint *j = &cal.joint[2];
    assert_int_equal(j->rule, SKC_CENTRE_LIMB_LINE);
    double v[3];
    /* JSON: centres, rule, shift, the thigh's limb, the shank's placement */
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(skc_report_json(f, &cal, NULL), SKC_OK);
    slurp(f);
    const char *knee = strstr(text, "{\"child\": \"b2\"");
    assert_non_null(knee);
    read_vec(knee, "\"c_child_m\": [", "%lf, %lf, %lf", v);
    assert_true(dist3(v, s.c[2]) < 1e-3);
    read_vec(knee, "\"c_parent_m\": [", "%lf, %lf, %lf", v);
    assert_true(dist3(v, s.l[2]) < 1e-3);
    char want[128];
    snprintf(want, sizeof want, "\"centre_rule\": \"limb_line\", \"centre_shift_m\": %.10g",
             j->shift_m);
    assert_non_null(strstr(knee, want));
    double len;
    const char *thigh = strstr(text, "{\"sensor\": \"b1\"");
    assert_non_null(thigh);
    const char *lp = strstr(thigh, "{\"to\": \"b2\", \"length_m\": ");
    assert_non_null(lp);
    assert_int_equal(sscanf(lp + strlen("{\"to\": \"b2\", \"length_m\": "), "%lf", &len), 1);
    assert_near(len, 0.42, 1e-3);
    const char *shank = strstr(text, "{\"sensor\": \"b2\"");
    assert_non_null(shank);
    read_vec(shank, "\"placement_m\": [", "%lf, %lf, %lf", v);
    for (int i = 0; i < 3; i++)
        assert_near(v[i], -s.c[2][i], 1e-3);
    /* table */
    f = tmpfile();
    assert_non_null(f);
    assert_int_equal(skc_report_table(f, &cal), SKC_OK);
    slurp(f);
    snprintf(want, sizeof want, "centre by limb_line, %+.1f mm along the axis", 1e3 * j->shift_m);
    assert_non_null(strstr(text, want));
    /* status line of the hinge */
    struct skc_watch w;
    skc_watch_init(&w, 0);
    static struct lines ls;
    ls.text[0] = '\0';
    assert_true(skc_console_events(&w, &cal, 0, collect, &ls) > 0);
    const char *hl = strstr(ls.text, "event=hinge joint=b2 ");
    assert_non_null(hl);
    read_vec(hl, " c_child_mm=", "%lf,%lf,%lf", v);
    for (int i = 0; i < 3; i++)
        assert_near(v[i], 1e3 * s.c[2][i], 1.0);
    snprintf(want, sizeof want, " centre_rule=limb_line centre_shift_mm=%.1f", 1e3 * j->shift_m);
    assert_non_null(strstr(hl, want));
    /* BVH: the shank's offset is the thigh bone, knee minus hip in the thigh */
    static struct skc_bvh b;
    f = tmpfile();
    assert_non_null(f);
    assert_int_equal(skc_bvh_begin(&b, f, &cal, 1.0 / 60, 0, 100.0), SKC_OK);
    slurp(f);
    const char *bj = strstr(text, "JOINT b2");
    assert_non_null(bj);
    read_vec(bj, "OFFSET ", "%lf %lf %lf", v);
    for (int i = 0; i < 3; i++)
        assert_near(v[i], 100.0 * (s.l[2][i] - s.c[1][i]), 0.1);
}

/* e = R_c c + t_c - R_p l - t_p of one frame's samples, by hand */
static void residual_by_hand(const struct skc_sample *sc, const struct skc_sample *sp,
                             const double c[3], const double l[3], double e[3])
{
    double Rc[9], Rp[9];
    skc_quat_to_matrix(sc->q, Rc);
    skc_quat_to_matrix(sp->q, Rp);
    for (int i = 0; i < 3; i++) {
        e[i] = sc->t_m[i] - sp->t_m[i];
        for (int k = 0; k < 3; k++)
            e[i] += Rc[3 * i + k] * c[k] - Rp[3 * i + k] * l[k];
    }
}

/* The residual log is written at the placed centre (noisy data, where a
** point elsewhere on the axis gives a measurably different vector). */
static void test_residual_log_at_the_placed_centre(void **state)
{
    (void)state;
    struct synth s;
    leg(&s, 17, 0.06, -0.04);
    s.noise_pos_m = 1e-3;
    s.noise_rot_rad = 0.3 * M_PI / 180.0;
    solve(&s, 3000);
    const struct skc_joint *j = &cal.joint[2];
    assert_int_equal(j->type, SKC_JOINT_HINGE);
    struct skc_joint mn;
    min_norm(2, &mn);
    struct skc_sample smp[SYNTH_MAX];
    struct skc_pose pose[SYNTH_MAX];
    synth_samples(&s, 3000 / 60.0, smp);
    for (int b = 0; b < s.m; b++) {
        skc_quat_to_matrix(smp[b].q, pose[b].R);
        memcpy(pose[b].t, smp[b].t_m, sizeof pose[b].t);
    }
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(skc_residual_frame(f, &cal, 50.0, pose, 15), SKC_OK);
    slurp(f);
    const char *row = strstr(text, ",b2,b1,");
    assert_non_null(row);
    double r, e[3], want[3], other[3];
    assert_int_equal(sscanf(row + 7, "%lf,%lf,%lf,%lf", &r, &e[0], &e[1], &e[2]), 4);
    residual_by_hand(&smp[2], &smp[1], j->c, j->l, want);
    residual_by_hand(&smp[2], &smp[1], mn.c, mn.l, other);
    for (int i = 0; i < 3; i++)
        assert_near(e[i], want[i], 2e-9);
    assert_true(dist3(want, other) > 1e-6);
    assert_near(r, sqrt(dot3(want, want)), 2e-9);
}

/* Fed frames k0..k1-1 of s at 60 Hz into cal as it is. */
static void more(struct synth *s, int k0, int k1)
{
    struct skc_frame f;
    for (int k = k0; k < k1; k++) {
        synth_samples(s, k / 60.0, f.sample);
        f.time_s = k / 60.0;
        f.present = ((uint64_t)1 << s->m) - 1;
        assert_int_equal(skc_calib_add_frame(&cal, &f), SKC_OK);
    }
    assert_int_equal(skc_calib_solve(&cal), SKC_OK);
}

/* Live: the hip still, the knee is placed by the midpoint rule; once the hip
** has turned, by the limb line, and the status line says so again. */
static void test_status_line_follows_the_rule(void **state)
{
    (void)state;
    struct synth s;
    leg(&s, 11, 0.08, -0.05);
    s.still[1] = 1;
    solve(&s, 1200);
    assert_int_equal(cal.joint[1].type, SKC_JOINT_UNDETERMINED);
    assert_int_equal(cal.joint[2].rule, SKC_CENTRE_MIDPOINT);
    struct skc_watch w;
    skc_watch_init(&w, 0);
    static struct lines ls;
    ls.text[0] = '\0';
    assert_true(skc_console_events(&w, &cal, 0, collect, &ls) > 0);
    assert_non_null(strstr(ls.text, "event=hinge joint=b2 "));
    assert_non_null(strstr(ls.text, " centre_rule=midpoint "));
    ls.text[0] = '\0';
    more(&s, 1200, 1300); /* nothing new */
    skc_console_events(&w, &cal, 0, collect, &ls);
    assert_null(strstr(ls.text, "event=hinge "));
    s.still[1] = 0;
    more(&s, 1300, 4000);
    assert_int_equal(cal.joint[1].type, SKC_JOINT_BALL);
    assert_int_equal(cal.joint[2].rule, SKC_CENTRE_LIMB_LINE);
    skc_console_events(&w, &cal, 0, collect, &ls);
    const char *hl = strstr(ls.text, "event=hinge joint=b2 ");
    assert_non_null(hl);
    assert_non_null(strstr(hl, " centre_rule=limb_line "));
    double v[3];
    read_vec(hl, " c_parent_mm=", "%lf,%lf,%lf", v);
    for (int i = 0; i < 3; i++)
        assert_near(v[i], 1e3 * s.l[2][i], 1.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_limb_line_any_placement),
        cmocka_unit_test(test_two_hinges_in_a_row),
        cmocka_unit_test(test_midpoint),
        cmocka_unit_test(test_fit),
        cmocka_unit_test(test_residual_independent_of_point),
        cmocka_unit_test(test_outputs_use_the_placed_centre),
        cmocka_unit_test(test_status_line_follows_the_rule),
        cmocka_unit_test(test_residual_log_at_the_placed_centre),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
