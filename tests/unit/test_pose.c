/*
** test_pose.c: rotation conversions, and every path by which a sample is
** refused or repaired before it may reach an accumulator.
*/
#include "testutil.h"

#include "skelcal/calib.h"
#include "skelcal/pose.h"

static struct skc_sample quat_sample(double t, double x, double y, double z)
{
    struct skc_sample s;
    memset(&s, 0, sizeof s);
    s.time_s = t;
    s.t_m[0] = x;
    s.t_m[1] = y;
    s.t_m[2] = z;
    s.form = SKC_ROT_QUAT;
    s.q[0] = cos(0.3);
    s.q[1] = sin(0.3) * 0.6;
    s.q[2] = sin(0.3) * 0.8;
    return s;
}

static enum skc_pose_verdict check(struct skc_pose_track *tr, struct skc_sample s,
                                   enum skc_pose_reason *why, struct skc_pose *out)
{
    *why = SKC_POSE_REASONS;
    return skc_pose_check(tr, &s, out, why);
}

static void test_conversions_round_trip(void **state)
{
    (void)state;
    for (int k = 0; k < 500; k++) {
        double q[4] = {cos(0.01 * k), sin(0.01 * k) * sin(0.1 * k),
                       sin(0.01 * k) * cos(0.1 * k) * 0.6, sin(0.01 * k) * cos(0.1 * k) * 0.8};
        if (q[0] < 0)
            for (int i = 0; i < 4; i++)
                q[i] = -q[i];
        double R[9], q2[4], G[9];
        skc_quat_to_matrix(q, R);
        skc_mat3_tmul(R, R, G);
        for (int i = 0; i < 9; i++)
            assert_near(G[i], i % 4 == 0 ? 1.0 : 0.0, 1e-14);
        skc_matrix_to_quat(R, q2);
        for (int i = 0; i < 4; i++)
            assert_near(q2[i], q[i], 1e-12);
    }
    /* 90 deg about z maps x to y */
    double R[9], y[3];
    skc_axis_angle_to_matrix((double[3]){0, 0, 1}, M_PI / 2, R);
    skc_mat3_apply(R, (double[3]){1, 0, 0}, y);
    assert_near(y[0], 0, 1e-15);
    assert_near(y[1], 1, 1e-15);
    double x[3];
    skc_mat3_tapply(R, y, x);
    assert_near(x[0], 1, 1e-15);
}

static void test_accepts_and_normalises(void **state)
{
    (void)state;
    struct skc_pose_track tr;
    struct skc_pose p;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    struct skc_sample s = quat_sample(0.0, 0.5, 0.2, 0.1);
    for (int i = 0; i < 4; i++)
        s.q[i] *= 1.005; /* within SKC_QUAT_NORM_TOL: normalised */
    assert_int_equal(check(&tr, s, &why, &p), SKC_POSE_ACCEPT);
    double G[9];
    skc_mat3_tmul(p.R, p.R, G);
    assert_near(G[0], 1.0, 1e-14);
    assert_near(p.t[0], 0.5, 0);
    /* a matrix sample, slightly off orthonormal (14-bit quantised) */
    struct skc_sample m = s;
    m.form = SKC_ROT_MATRIX;
    m.time_s = 0.01;
    skc_quat_to_matrix(s.q, m.R);
    for (int i = 0; i < 9; i++)
        m.R[i] = round(m.R[i] * 8192) / 8192;
    assert_int_equal(check(&tr, m, &why, &p), SKC_POSE_ACCEPT);
    skc_mat3_tmul(p.R, p.R, G);
    for (int i = 0; i < 9; i++)
        assert_near(G[i], i % 4 == 0 ? 1.0 : 0.0, 1e-14);
}

static void test_rejections(void **state)
{
    (void)state;
    struct skc_pose_track tr;
    struct skc_pose p;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    struct skc_sample s = quat_sample(0.0, 0.5, 0.2, 0.1);
    assert_int_equal(check(&tr, s, &why, &p), SKC_POSE_ACCEPT);

    struct skc_sample bad = s;
    bad.t_m[1] = NAN;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_NONFINITE);
    bad = s;
    bad.q[2] = INFINITY;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_NONFINITE);
    bad = s;
    bad.q[0] *= 1.2;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_QUAT_NORM);
    bad = s;
    for (int i = 0; i < 4; i++)
        bad.q[i] = 0;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_QUAT_NORM);
    /* matrices: sheared, a reflection (det -1), NaN */
    bad = s;
    bad.form = SKC_ROT_MATRIX;
    skc_quat_to_matrix(s.q, bad.R);
    bad.R[1] += 0.05;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_NOT_ROTATION);
    skc_quat_to_matrix(s.q, bad.R);
    for (int i = 0; i < 3; i++)
        bad.R[3 * i] = -bad.R[3 * i];
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_NOT_ROTATION);
    bad.R[4] = NAN;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_NONFINITE);
    /* out of range */
    bad = s;
    bad.t_m[0] = 25.0;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_RANGE);
    /* a position the tracker clipped at full scale: out of range wherever
    ** the numbers put it */
    bad = s;
    bad.saturated = 1;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_RANGE);
    /* time backwards */
    struct skc_sample later = quat_sample(1.0, 0.5, 0.2, 0.1);
    assert_int_equal(check(&tr, later, &why, &p), SKC_POSE_ACCEPT);
    bad = quat_sample(0.5, 0.5, 0.2, 0.1);
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_TIME);
    bad.time_s = INFINITY;
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_TIME);
    /* an absurd jump: 1 m in 10 ms */
    bad = quat_sample(1.01, 1.5, 0.2, 0.1);
    assert_int_equal(check(&tr, bad, &why, &p), SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_JUMP);
    /* but a real move of 5 cm in 10 ms (5 m/s) is fine */
    struct skc_sample fast = quat_sample(1.02, 0.55, 0.2, 0.1);
    assert_int_equal(check(&tr, fast, &why, &p), SKC_POSE_ACCEPT);
}

static void test_hemisphere_flip_unflipped(void **state)
{
    (void)state;
    struct skc_pose_track tr;
    struct skc_pose p;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    /* a sensor moving slowly along y across the x = 0 plane (the boundary of
    ** the +x hemisphere); the tracker reports -t while x < 0 */
    int flipped = 0, accepted = 0;
    for (int k = 0; k < 200; k++) {
        double t = k / 100.0, x = 0.1 - 0.001 * k;
        double rx = x, ry = -0.3 + 0.0005 * k, rz = 0.05;
        int mirrored = x < 0;
        struct skc_sample s = mirrored ? quat_sample(t, -rx, -ry, -rz) : quat_sample(t, rx, ry, rz);
        enum skc_pose_verdict v = check(&tr, s, &why, &p);
        if (mirrored) {
            assert_int_equal(v, SKC_POSE_CORRECT);
            assert_int_equal(why, SKC_POSE_HEMISPHERE);
            flipped++;
        } else {
            assert_int_equal(v, SKC_POSE_ACCEPT);
            accepted++;
        }
        assert_near(p.t[0], rx, 1e-15);
        assert_near(p.t[1], ry, 1e-15);
    }
    assert_true(flipped > 90 && accepted > 90);
}

static void test_passing_the_transmitter_is_not_a_flip(void **state)
{
    /* a hand passing 2 cm from the transmitter at 1.5 m/s: t and -t are a
    ** few cm apart there; it stays as measured, and so after it */
    (void)state;
    struct skc_pose_track tr;
    struct skc_pose p;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    for (int k = 0; k < 120; k++) {
        double t = k / 120.0, x = -0.75 + 1.5 * t;
        struct skc_sample s = quat_sample(t, x, 0.02, 0.0);
        assert_int_equal(check(&tr, s, &why, &p), SKC_POSE_ACCEPT);
        assert_near(p.t[0], x, 1e-15);
    }
}

/* Where the hand of the sweep below is at time t (k-th sample, 120 Hz), and
** what a tracker with the +x hemisphere reports for it (-t while x < 0). */
static void sweep_at(int k, double truth[3], double reported[3])
{
    /* at 5 m/s along (-0.2, -0.98, 0)/|.|, from x = +0.1: crossing x = 0 at
    ** 15 cm from the transmitter, then passing 3.2 cm from it on the -x side */
    static const double c[3] = {-0.03, 0.0, 0.01};
    double u[3] = {0.2, 0.98, 0.0}, n = sqrt(0.2 * 0.2 + 0.98 * 0.98);
    double sp = 0.65 - 5.0 * k / 120.0;
    for (int i = 0; i < 3; i++)
        truth[i] = c[i] + sp * u[i] / n;
    for (int i = 0; i < 3; i++)
        reported[i] = truth[0] < 0 ? -truth[i] : truth[i];
}

static void test_sweeping_past_the_transmitter_mirrored(void **state)
{
    /* The hand of skelcal-sim's walk (test_wire_faults, seed 3, l_hand) sweeps
    ** past the transmitter at 5 m/s on the mirrored side: 4.2 cm a frame,
    ** while t and -t are 6 to 13 cm apart. The mirror image's last position
    ** is nearer than the sensor's own: the track used to take the image as
    ** measured (within SKC_HEMI_MIN_SEP_M / 2 of the transmitter) or as the
    ** nearer one, and follow the image from there on. The course (the
    ** constant-velocity prediction) tells them apart. Then again with every
    ** sample within 10 cm of the transmitter refused by the joints
    ** (src/outlier.c; calib.c restores the track to before it): the next
    ** sample, judged against a position two or three frames old, still. */
    (void)state;
    for (int refuse = 0; refuse <= 1; refuse++) {
        struct skc_pose_track tr;
        struct skc_pose p;
        enum skc_pose_reason why;
        skc_pose_track_init(&tr);
        int unflipped = 0, near = 0;
        for (int k = 0; k < 30; k++) {
            double truth[3], rep[3];
            sweep_at(k, truth, rep);
            struct skc_pose_track before = tr;
            struct skc_sample s = quat_sample(k / 120.0, rep[0], rep[1], rep[2]);
            enum skc_pose_verdict v = check(&tr, s, &why, &p);
            assert_int_not_equal(v, SKC_POSE_REJECT);
            double r = sqrt(truth[0] * truth[0] + truth[1] * truth[1] + truth[2] * truth[2]);
            for (int i = 0; i < 3; i++)
                assert_near(p.t[i], truth[i], 1e-12);
            unflipped += v == SKC_POSE_CORRECT && why == SKC_POSE_HEMISPHERE;
            near += 2.0 * r < SKC_HEMI_MIN_SEP_M;
            if (refuse && r < 0.1)
                tr = before;
        }
        assert_true(near >= 1 && unflipped >= 10);
    }
}

static void test_spike_right_after_a_refused_sample(void **state)
{
    /* The Liberty stamps in milliseconds: at 120 Hz the intervals are 8 and
    ** 9 ms, and after a refused sample the last accepted interval spans two
    ** of them. A record whose w has its sign bit flipped (the norm stays 1,
    ** the rotation is 127 degrees off) right after one is a spike still
    ** (test_wire_faults, liberty seed 6: it used to get in there). */
    (void)state;
    struct skc_pose_track tr;
    struct skc_pose p;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    for (int k = 0; k < 8; k++) {
        double t = round(k * 1000.0 / 120.0) / 1000.0;
        struct skc_sample s = quat_sample(t, 0.5 + t, 0.2, 0.1);
        if (k == 5)
            s.t_m[1] = NAN; /* refused: the track stays at k = 4 */
        if (k == 7)
            s.q[0] = -s.q[0];
        enum skc_pose_verdict v = check(&tr, s, &why, &p);
        if (k == 5) {
            assert_int_equal(v, SKC_POSE_REJECT);
        } else if (k == 7) {
            assert_int_equal(v, SKC_POSE_REJECT);
            assert_int_equal(why, SKC_POSE_SPIKE);
        } else {
            assert_int_equal(v, SKC_POSE_ACCEPT);
        }
    }
}

static void test_reacquire_after_a_real_move(void **state)
{
    (void)state;
    struct skc_pose_track tr;
    struct skc_pose p;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    struct skc_sample s = quat_sample(0.0, 0.5, 0.2, 0.1);
    assert_int_equal(check(&tr, s, &why, &p), SKC_POSE_ACCEPT);
    /* the sensor comes back 8 m away after a 10 ms gap: rejected until the
    ** new place has held for SKC_REACQUIRE_S, then followed */
    int k = 1;
    double t = 0.01;
    for (; t < 0.01 + SKC_REACQUIRE_S - 1e-9; k++, t = 0.01 * k) {
        assert_int_equal(check(&tr, quat_sample(t, 8.5, 0.2, 0.1), &why, &p), SKC_POSE_REJECT);
        assert_int_equal(why, SKC_POSE_JUMP);
    }
    assert_int_equal(check(&tr, quat_sample(t, 8.5, 0.2, 0.1), &why, &p), SKC_POSE_CORRECT);
    assert_int_equal(why, SKC_POSE_REACQUIRED);
    assert_int_equal(check(&tr, quat_sample(t + 0.01, 8.5, 0.2, 0.1), &why, &p), SKC_POSE_ACCEPT);
    /* a sensor carried far away, to where its mirror image fits the speed
    ** bound once it has grown over the rejected samples (0.15 s): it is
    ** re-acquired as it is, never mirrored */
    skc_pose_track_init(&tr);
    assert_int_equal(check(&tr, quat_sample(0.0, 0.5, 0.2, 0.1), &why, &p), SKC_POSE_ACCEPT);
    assert_int_equal(check(&tr, quat_sample(0.01, 0.5, 0.2, 0.1), &why, &p), SKC_POSE_ACCEPT);
    int mirrored = 0;
    for (int j = 2; j <= 60; j++) {
        enum skc_pose_verdict v = check(&tr, quat_sample(0.01 * j, -2.0, -0.3, 0.1), &why, &p);
        mirrored += v == SKC_POSE_CORRECT && why == SKC_POSE_HEMISPHERE;
    }
    assert_int_equal(mirrored, 0);
    assert_near(p.t[0], -2.0, 1e-15);
    /* jumps that do not agree with each other never reacquire */
    for (int j = 0; j < 20; j++) {
        double x = j % 2 ? 12.0 : -12.0;
        assert_int_equal(check(&tr, quat_sample(t + 0.02 + 0.01 * j, x, 3.0, 0.1), &why, &p),
                         SKC_POSE_REJECT);
    }
    assert_string_equal(skc_pose_reason_str(SKC_POSE_HEMISPHERE), "hemisphere");
    assert_string_equal(skc_pose_reason_str(SKC_POSE_REASONS), "unknown");
}

static void test_fast_motion_is_data(void **state)
{
    /* A pitcher's hand: from rest to 45 m/s in 0.1 s at 120 Hz, a smooth
    ** whip (450 m/s^2 mean), then stopped within 4 samples (1,350 m/s^2):
    ** every sample is motion, none refused. */
    (void)state;
    struct skc_pose_track tr;
    struct skc_pose p;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    double x = 0.3, v = 0.0, dt = 1.0 / 120.0;
    int k = 0;
    for (; k < 12; k++) {
        assert_int_equal(check(&tr, quat_sample(k * dt, x, 0.2, 0.1), &why, &p), SKC_POSE_ACCEPT);
        v = 45.0 * (k + 1) / 12.0;
        x += v * dt;
    }
    for (int j = 0; j < 10; j++, k++) {
        assert_int_equal(check(&tr, quat_sample(k * dt, x, 0.2, 0.1), &why, &p), SKC_POSE_ACCEPT);
        v = j < 3 ? 45.0 * (3 - j) / 4.0 : 0.0;
        x += v * dt;
    }
    for (int j = 0; j < 3; j++, k++)
        assert_int_equal(check(&tr, quat_sample(k * dt, x, 0.2, 0.1), &why, &p), SKC_POSE_ACCEPT);
    /* A sensor at rest does not cover 40 cm in 25 ms (it would need
    ** 1,280 m/s^2 from a standstill): refused as a jump, though a limb in
    ** full flight goes that far. */
    double t = (k - 1) * dt; /* the last sample */
    assert_int_equal(check(&tr, quat_sample(t + 0.025, x + 0.4, 0.2, 0.1), &why, &p),
                     SKC_POSE_REJECT);
    assert_int_equal(why, SKC_POSE_JUMP);
}

/* The median of the two distances from t (or -t) to a and b. */
static double mean2(const double t[3], double sign, const double a[3], const double b[3])
{
    double da = 0.0, db = 0.0;
    for (int k = 0; k < 3; k++) {
        da += (sign * t[k] - a[k]) * (sign * t[k] - a[k]);
        db += (sign * t[k] - b[k]) * (sign * t[k] - b[k]);
    }
    return 0.5 * (sqrt(da) + sqrt(db));
}

/* First samples all in one frame: a sensor's side is judged against the
** others where this frame has put them, a sensor unflipped before it where
** it was unflipped to (its track's position), not where it was reported. */
static void test_first_samples_judged_where_unflipped(void **state)
{
    (void)state;
    static struct skc_calib c;
    static const double raw[3][3] = {
        {0.313, -0.374, 0.483}, {0.146, -0.636, -0.292}, {-0.764, 0.239, -0.785}};
    skc_calib_init(&c, SKC_HIER_INFER);
    struct skc_frame f;
    memset(&f, 0, sizeof f);
    for (int i = 0; i < 3; i++) {
        char name[8] = {'s', (char)('0' + i), 0};
        int idx;
        assert_int_equal(skc_calib_sensor(&c, name, &idx), SKC_OK);
        f.sample[i] = quat_sample(0.0, raw[i][0], raw[i][1], raw[i][2]);
        f.present |= 1u << i;
    }
    f.time_s = 0.0;
    /* the rule (calib.c, first_mirrored), by hand: sensor 0 against the
    ** others as reported, mirrored (nearer by the margin as -t) */
    int m0 = mean2(raw[0], -1.0, raw[1], raw[2]) + SKC_HEMI_BODY_MARGIN_M <
             mean2(raw[0], 1.0, raw[1], raw[2]);
    assert_true(m0);
    double at0[3] = {-raw[0][0], -raw[0][1], -raw[0][2]};
    int m1 = mean2(raw[1], -1.0, at0, raw[2]) + SKC_HEMI_BODY_MARGIN_M <
             mean2(raw[1], 1.0, at0, raw[2]);
    assert_false(m1);
    /* sensor 2 against 0 where it is now and 1: as reported; against 0 as
    ** reported it would be mirrored, so the two readings differ here */
    int m2 = mean2(raw[2], -1.0, at0, raw[1]) + SKC_HEMI_BODY_MARGIN_M <
             mean2(raw[2], 1.0, at0, raw[1]);
    int m2_raw = mean2(raw[2], -1.0, raw[0], raw[1]) + SKC_HEMI_BODY_MARGIN_M <
                 mean2(raw[2], 1.0, raw[0], raw[1]);
    assert_false(m2);
    assert_true(m2_raw);
    assert_int_equal(skc_calib_add_frame(&c, &f), SKC_OK);
    assert_int_equal(c.last_present, 7);
    assert_int_equal(c.corrected[SKC_POSE_HEMISPHERE], 1);
    for (int k = 0; k < 3; k++) {
        assert_true(c.last[0].t[k] == at0[k]);
        assert_true(c.sensor[0].track.last_t[k] == at0[k]);
        assert_true(c.last[1].t[k] == raw[1][k]);
        assert_true(c.last[2].t[k] == raw[2][k]);
    }
    assert_int_equal(c.sensor[0].track.flipped, 1);
    assert_int_equal(c.sensor[2].track.flipped, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_conversions_round_trip),
        cmocka_unit_test(test_accepts_and_normalises),
        cmocka_unit_test(test_rejections),
        cmocka_unit_test(test_hemisphere_flip_unflipped),
        cmocka_unit_test(test_passing_the_transmitter_is_not_a_flip),
        cmocka_unit_test(test_sweeping_past_the_transmitter_mirrored),
        cmocka_unit_test(test_spike_right_after_a_refused_sample),
        cmocka_unit_test(test_reacquire_after_a_real_move),
        cmocka_unit_test(test_fast_motion_is_data),
        cmocka_unit_test(test_first_samples_judged_where_unflipped),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
