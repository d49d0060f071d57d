/*
** test_checkpoint.c: checkpoint images: a round trip resumes exactly; every
** corruption (a bit flipped anywhere, a cut anywhere, another version or
** capacity, another session) is refused with a reason, never loaded.
*/
#include "testutil.h"

#include "skelcal/checkpoint.h"
#include "synth.h"

static struct skc_calib a, b, scratch;
static uint8_t img[1 << 19];

static void name_all(struct skc_calib *c, int m)
{
    synth_name_all(c, m);
    assert_int_equal(c->n, m);
}

static void feed(struct skc_calib *c, struct synth *s, int from, int to)
{
    struct skc_frame f;
    for (int k = from; k < to; k++) {
        synth_samples(s, k / 60.0, f.sample);
        f.time_s = k / 60.0;
        f.present = ((uint64_t)1 << s->m) - 1;
        assert_int_equal(skc_calib_add_frame(c, &f), SKC_OK);
    }
}

static size_t make_image(int given)
{
    struct synth s;
    synth_init(&s, SKC_MAX_SENSORS < 6 ? SKC_MAX_SENSORS : 6, 4);
    s.noise_pos_m = 0.001;
    skc_calib_init(&a, given ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    name_all(&a, s.m);
    if (given)
        for (int i = 0; i < s.m; i++)
            assert_int_equal(skc_calib_set_parent(&a, i, s.parent[i]), SKC_OK);
    feed(&a, &s, 0, 300);
    /* three more samples of b0, rejected as jumps */
    a.rejected[SKC_POSE_JUMP] = 3;
    a.sensor[0].samples += 3;
    a.sensor[0].rejected += 3;
    size_t len = 0;
    assert_true(skc_checkpoint_max_size() <= sizeof img);
    assert_int_equal(skc_checkpoint_encode(&a, img, sizeof img, &len), SKC_OK);
    assert_true(len <= skc_checkpoint_max_size());
    return len;
}

static void test_round_trip_resumes_exactly(void **state)
{
    (void)state;
    for (int given = 0; given <= 1; given++) {
        size_t len = make_image(given);
        char err[200] = "";
        assert_int_equal(skc_checkpoint_decode(img, len, &b, err, sizeof err), SKC_OK);
        assert_int_equal(b.n, a.n);
        assert_int_equal(b.frames, a.frames);
        assert_int_equal(b.rejected[SKC_POSE_JUMP], 3);
        assert_memory_equal(b.pair, a.pair, sizeof a.pair);
        for (int i = 0; i < a.n; i++) { /* the validator's state goes on too */
            assert_memory_equal(&b.sensor[i].track, &a.sensor[i].track,
                                sizeof a.sensor[i].track);
            assert_int_equal(b.outlier.run[i], a.outlier.run[i]);
        }
        assert_int_equal(skc_checkpoint_match(&b, &a, err, sizeof err), SKC_OK);
        /* both go on with the same frames: the same answer */
        struct synth s;
        synth_init(&s, a.n, 4);
        s.noise_pos_m = 0.001;
        feed(&a, &s, 300, 600);
        synth_init(&s, a.n, 4);
        s.noise_pos_m = 0.001;
        /* b goes on from the tracks the checkpoint kept */
        feed(&b, &s, 300, 600);
        assert_int_equal(skc_calib_solve(&a), SKC_OK);
        assert_int_equal(skc_calib_solve(&b), SKC_OK);
        for (int i = 0; i < a.n; i++) {
            assert_int_equal(a.tree.parent[i], b.tree.parent[i]);
            for (int k = 0; k < 3; k++)
                assert_near(a.joint[i].c[k], b.joint[i].c[k], 0.0);
        }
    }
}

static void test_every_corruption_refused(void **state)
{
    (void)state;
    size_t len = make_image(1);
    char err[200];
    static uint8_t bad[1 << 19];
    /* a bit flipped in every byte (one bit each, cycling) */
    for (size_t k = 0; k < len; k++) {
        memcpy(bad, img, len);
        bad[k] ^= (uint8_t)(1u << (k % 8));
        err[0] = '\0';
        if (skc_checkpoint_decode(bad, len, &scratch, err, sizeof err) == SKC_OK)
            fail_msg("a flipped bit at byte %zu was loaded", k);
        assert_non_null(strstr(err, "checkpoint refused: "));
    }
    /* cut anywhere */
    for (size_t k = 0; k < len; k += 7)
        assert_int_equal(skc_checkpoint_decode(img, k, &scratch, err, sizeof err), SKC_ERR_PROTO);
    /* the reasons a person reads */
    memcpy(bad, img, len);
    bad[0] = 'X';
    assert_int_equal(skc_checkpoint_decode(bad, len, &scratch, err, sizeof err), SKC_ERR_PROTO);
    assert_string_equal(err, "checkpoint refused: not a skelcal checkpoint");
    memcpy(bad, img, len);
    bad[8] = 3; /* the image before the held frames went in */
    assert_int_equal(skc_checkpoint_decode(bad, len, &scratch, err, sizeof err), SKC_ERR_PROTO);
    assert_string_equal(err, "checkpoint refused: version 3, this skelcal reads 4");
    memcpy(bad, img, len);
    bad[12] ^= 0x40;
    assert_int_equal(skc_checkpoint_decode(bad, len, &scratch, err, sizeof err), SKC_ERR_PROTO);
    assert_non_null(strstr(err, "written by a build for"));
    memcpy(bad, img, len);
    bad[len - 1] ^= 1;
    assert_int_equal(skc_checkpoint_decode(bad, len, &scratch, err, sizeof err), SKC_ERR_PROTO);
    assert_string_equal(err, "checkpoint refused: checksum mismatch (the file is corrupt)");
    assert_int_equal(skc_checkpoint_decode(img, len - 1, &scratch, err, sizeof err),
                     SKC_ERR_PROTO);
    assert_non_null(strstr(err, "truncated"));
    /* a buffer too small to encode into */
    size_t l2;
    assert_int_equal(skc_checkpoint_encode(&a, img, 100, &l2), SKC_ERR_FULL);
}

/* An image whose checksum is right but whose content is not what a
** calibrator can hold: a crafted file, or a bug. Each refused with its reason. */
static void expect_content_refused(const struct skc_calib *c, const char *why)
{
    size_t len = 0;
    char err[200] = "";
    assert_int_equal(skc_checkpoint_encode(c, img, sizeof img, &len), SKC_OK);
    assert_int_equal(skc_checkpoint_decode(img, len, &scratch, err, sizeof err), SKC_ERR_PROTO);
    if (!strstr(err, why))
        fail_msg("expected \"%s\", got \"%s\"", why, err);
}

static void test_inconsistent_content_refused(void **state)
{
    (void)state;
    static struct skc_calib good;
    make_image(1);
    good = a;
    int k = skc_calib_pair_index(1, 0); /* synth puts sensor 1 under 0 */
    a.sensor[0].given_parent = 1; /* with 1 under 0 (synth's tree): a cycle */
    a.sensor[1].given_parent = 0;
    expect_content_refused(&a, "cycle");
    a = good;
    a.rejected[SKC_POSE_NONFINITE] += 1;
    expect_content_refused(&a, "by reason and by sensor differ");
    a = good;
    a.sensor[2].rejected = a.sensor[2].samples + 1;
    expect_content_refused(&a, "counts do not add up");
    a = good;
    a.frames = a.pair[k].n - 1; /* a pair with more frames than the session */
    expect_content_refused(&a, "frames its sensors did not give");
    a = good;
    int e = -1; /* a given session with frames in a pair off its tree */
    for (int i = 0; i < a.n && e < 0; i++)
        for (int j = 0; j < i && e < 0; j++)
            if (a.sensor[i].given_parent != j && a.sensor[j].given_parent != i)
                e = skc_calib_pair_index(i, j);
    assert_true(e >= 0);
    a.pair[e] = a.pair[k];
    expect_content_refused(&a, "frames its sensors did not give");
    a = good;
    a.pair[k].A[3] *= 1e160; /* finite, but no rotation gives it */
    expect_content_refused(&a, "no rotations and positions could give");
    a = good;
    a.pair[k].A[0] += 1.0; /* R^T R is I: its diagonal block is n I */
    expect_content_refused(&a, "no rotations and positions could give");
    a = good;
    a.pair[k].b[2] = NAN;
    expect_content_refused(&a, "no rotations and positions could give");
    a = good;
    a.pair[k].dd = INFINITY;
    expect_content_refused(&a, "no rotations and positions could give");
    a = good;
    a.mode = SKC_HIER_INFER; /* an inferring session with given parents */
    expect_content_refused(&a, "bad given parent");
    assert_true(good.outlier.n_held > 0); /* the early-seconds store */
    a = good;
    a.outlier.held[0].judge = ~a.outlier.held[0].ok; /* to judge a sensor not in it */
    expect_content_refused(&a, "a held frame is impossible");
    a = good;
    a.outlier.held[0].parent[1] = 1; /* its own parent */
    expect_content_refused(&a, "a held frame's tree is impossible");
    a = good;
    a.outlier.held[0].pose[0].q[0] *= 2.0f; /* not a unit quaternion */
    expect_content_refused(&a, "a held pose is impossible");
    a = good;
    a.outlier.course[0].ss_t = -1.0;
    expect_content_refused(&a, "course sums are impossible");
    a = good;
    a.outlier.held_dropped = a.outlier.held_frames + 1;
    expect_content_refused(&a, "bad held frame count");
    /* and the untouched one still loads */
    size_t len = 0;
    char err[200];
    assert_int_equal(skc_checkpoint_encode(&good, img, sizeof img, &len), SKC_OK);
    assert_int_equal(skc_checkpoint_decode(img, len, &scratch, err, sizeof err), SKC_OK);
}

static void test_foreign_session_refused(void **state)
{
    (void)state;
    size_t len = make_image(1);
    char err[200], want[200];
    assert_int_equal(skc_checkpoint_decode(img, len, &b, err, sizeof err), SKC_OK);
    static struct skc_calib other;
    skc_calib_init(&other, SKC_HIER_INFER);
    name_all(&other, b.n);
    assert_int_equal(skc_checkpoint_match(&b, &other, err, sizeof err), SKC_ERR_ARG);
    assert_string_equal(err, "checkpoint is from a session with the hierarchy given");
    skc_calib_init(&other, SKC_HIER_GIVEN);
    int idx;
    assert_int_equal(skc_calib_sensor(&other, "pelvis", &idx), SKC_OK);
    assert_int_equal(skc_checkpoint_match(&b, &other, err, sizeof err), SKC_ERR_ARG);
    assert_string_equal(err, "checkpoint's sensor 1 is b0, this session's is pelvis");
    /* a prefix of its sensors, or none: another sensor set */
    skc_calib_init(&other, SKC_HIER_GIVEN);
    name_all(&other, b.n - 1);
    for (int i = 0; i < b.n - 1; i++)
        if (b.sensor[i].given_parent < b.n - 1)
            assert_int_equal(skc_calib_set_parent(&other, i, b.sensor[i].given_parent), SKC_OK);
    assert_int_equal(skc_checkpoint_match(&b, &other, err, sizeof err), SKC_ERR_ARG);
    snprintf(want, sizeof want, "checkpoint has %d sensors, this session names %d", b.n, b.n - 1);
    assert_string_equal(err, want);
    skc_calib_init(&other, SKC_HIER_GIVEN);
    assert_int_equal(skc_checkpoint_match(&b, &other, err, sizeof err), SKC_ERR_ARG);
    assert_string_equal(err, "checkpoint's sensor 1 is b0, this session names none (s1)");
    /* the same names but another hierarchy */
    skc_calib_init(&other, SKC_HIER_GIVEN);
    name_all(&other, b.n);
    for (int i = 1; i < b.n; i++)
        assert_int_equal(skc_calib_set_parent(&other, i, 0), SKC_OK);
    int differs = 0;
    for (int i = 0; i < b.n; i++)
        differs |= b.sensor[i].given_parent != other.sensor[i].given_parent;
    if (differs) {
        assert_int_equal(skc_checkpoint_match(&b, &other, err, sizeof err), SKC_ERR_ARG);
        assert_non_null(strstr(err, "hierarchy differs"));
    }
}

/* The session description goes in and comes back as it was; a corrupt one
** is refused; one the writer cannot carry is not written. */
static void test_session(void **state)
{
    (void)state;
    make_image(1);
    size_t len;
    char got[SKC_CHECKPOINT_SESSION_MAX + 1], err[200];
    const char *s = "tracker=fob scale_in=72 rate_hz=0";
    assert_int_equal(skc_checkpoint_encode_session(&a, s, img, sizeof img, &len), SKC_OK);
    assert_int_equal(skc_checkpoint_decode_session(img, len, &b, got, err, sizeof err), SKC_OK);
    assert_string_equal(got, s);
    /* the last bytes of the image are the description, after its length */
    assert_memory_equal(img + len - strlen(s), s, strlen(s));
    assert_int_equal(img[len - strlen(s) - 4], strlen(s));
    /* a control byte in it: refused (the checksum made to agree) */
    img[len - 1] = '\n';
    uint32_t crc = skc_crc32(img + 32, len - 32);
    for (int k = 0; k < 4; k++)
        img[24 + k] = (uint8_t)(crc >> (8 * k));
    assert_int_equal(skc_checkpoint_decode_session(img, len, &b, got, err, sizeof err),
                     SKC_ERR_PROTO);
    assert_string_equal(err, "checkpoint refused: bad session description");
    /* the plain encoder writes an empty one */
    assert_int_equal(skc_checkpoint_encode(&a, img, sizeof img, &len), SKC_OK);
    assert_int_equal(skc_checkpoint_decode_session(img, len, &b, got, err, sizeof err), SKC_OK);
    assert_string_equal(got, "");
    char longer[SKC_CHECKPOINT_SESSION_MAX + 2];
    memset(longer, 'x', sizeof longer - 1);
    longer[sizeof longer - 1] = '\0';
    assert_int_equal(skc_checkpoint_encode_session(&a, longer, img, sizeof img, &len), SKC_ERR_ARG);
    assert_int_equal(skc_checkpoint_encode_session(&a, "a\tb", img, sizeof img, &len), SKC_ERR_ARG);
}

#if SKC_MAX_SENSORS >= 6
/* A take killed in its first seconds, while its frames are still held to be
** judged (skelcal/outlier.h), and resumed from the checkpoint then goes on
** exactly as the
** uninterrupted take: the same sums, counts and joints to the bit. The take
** has corrupted records (4 cm off) in its first seconds that only the held
** frames can take back: resumed without them, it keeps some. */
#define RT_FRAMES 1500
#define RT_M 6
static struct skc_sample rt_take[RT_FRAMES][SKC_MAX_SENSORS];

static void rt_feed(struct skc_calib *c, int from, int to)
{
    static struct skc_frame f;
    for (int k = from; k < to; k++) {
        memcpy(f.sample, rt_take[k], sizeof rt_take[k]);
        f.time_s = k / 60.0;
        f.present = ((uint64_t)1 << RT_M) - 1;
        assert_int_equal(skc_calib_add_frame(c, &f), SKC_OK);
        if (c->frames % 60 == 0)
            assert_int_equal(skc_calib_solve(c), SKC_OK);
    }
}

static void rt_start(struct skc_calib *c, const struct synth *s)
{
    skc_calib_init(c, SKC_HIER_GIVEN);
    c->slip.enabled = 0;
    name_all(c, s->m);
    for (int i = 0; i < s->m; i++)
        assert_int_equal(skc_calib_set_parent(c, i, s->parent[i]), SKC_OK);
}

static void test_resume_keeps_held_frames(void **state)
{
    (void)state;
    static struct skc_calib forgetful;
    struct synth s;
    synth_init(&s, RT_M, 7);
    s.noise_pos_m = 0.0005;
    int corrupted = 0;
    for (int k = 0; k < RT_FRAMES; k++) {
        synth_samples(&s, k / 60.0, rt_take[k]);
        if (k >= 30 && k < 400 && k % 23 == 0) { /* one sensor's record 4 cm off */
            rt_take[k][1 + k % (RT_M - 1)].t_m[k % 3] += 0.04;
            corrupted++;
        }
    }
    /* at 0.9 s, before the first solve (held frames chosen by their own
    ** course), and at 4 s: no joint has settled yet */
    static const int cuts[2] = {55, 240};
    for (int c = 0; c < 2; c++) {
        int cut = cuts[c];
        rt_start(&a, &s);
        rt_feed(&a, 0, cut);
        assert_true(a.outlier.n_held > 0);
        size_t len = 0;
        char err[200] = "";
        assert_int_equal(skc_checkpoint_encode(&a, img, sizeof img, &len), SKC_OK);
        assert_true(len <= skc_checkpoint_max_size());
        assert_int_equal(skc_checkpoint_decode(img, len, &b, err, sizeof err), SKC_OK);
        /* the store as it was, field by field */
        assert_memory_equal(b.outlier.course, a.outlier.course, sizeof a.outlier.course);
        assert_int_equal(b.outlier.n_held, a.outlier.n_held);
        assert_int_equal(b.outlier.joint_frames, a.outlier.joint_frames);
        for (int k = 0; k < a.outlier.n_held; k++) {
            const struct skc_outlier_held *ha = &a.outlier.held[k], *hb = &b.outlier.held[k];
            assert_int_equal(hb->frame, ha->frame);
            assert_int_equal(hb->ok, ha->ok);
            assert_int_equal(hb->judge, ha->judge);
            assert_int_equal(hb->held_out, ha->held_out);
            assert_int_equal(hb->scored_by, ha->scored_by);
            assert_memory_equal(&hb->score, &ha->score, sizeof ha->score);
            assert_memory_equal(hb->parent, ha->parent, RT_M);
            for (int i = 0; i < RT_M; i++)
                if (ha->ok >> i & 1u)
                    assert_memory_equal(&hb->pose[i], &ha->pose[i], sizeof ha->pose[i]);
        }
        b.slip.enabled = 0;
        forgetful = b;
        forgetful.outlier.n_held = 0; /* a resume that forgets them */
        rt_feed(&a, cut, RT_FRAMES);
        rt_feed(&b, cut, RT_FRAMES);
        rt_feed(&forgetful, cut, RT_FRAMES);
        assert_int_equal(skc_calib_solve(&a), SKC_OK);
        assert_int_equal(skc_calib_solve(&b), SKC_OK);
        assert_int_equal(skc_calib_solve(&forgetful), SKC_OK);
        print_message("cut at frame %d, %d corrupted records; uninterrupted: %llu refused at "
                      "the joints, %llu of them taken back; resumed: %llu, %llu; resumed "
                      "without the held frames: %llu taken back\n", cut, corrupted,
                      (unsigned long long)a.rejected[SKC_POSE_OUTLIER],
                      (unsigned long long)a.outlier.late,
                      (unsigned long long)b.rejected[SKC_POSE_OUTLIER],
                      (unsigned long long)b.outlier.late,
                      (unsigned long long)forgetful.outlier.late);
        /* held frames of before the cut were taken back after it */
        assert_true(a.outlier.late > forgetful.outlier.late);
        assert_int_equal(b.frames, a.frames);
        assert_memory_equal(b.rejected, a.rejected, sizeof a.rejected);
        assert_memory_equal(b.pair, a.pair, sizeof a.pair);
        assert_int_equal(b.outlier.late, a.outlier.late);
        assert_int_equal(b.outlier.late_joints, a.outlier.late_joints);
        assert_int_equal(b.outlier.held_frames, a.outlier.held_frames);
        assert_int_equal(b.outlier.held_dropped, a.outlier.held_dropped);
        for (int i = 0; i < a.n; i++) {
            assert_int_equal(b.sensor[i].rejected, a.sensor[i].rejected);
            for (int k = 0; k < 3; k++) {
                assert_near(b.joint[i].c[k], a.joint[i].c[k], 0.0);
                assert_near(b.joint[i].l[k], a.joint[i].l[k], 0.0);
            }
            assert_near(b.joint[i].rms_m, a.joint[i].rms_m, 0.0);
        }
    }
}
#endif

#if SKC_MAX_SENSORS >= 16
/* A take with a slip (10 mm at 40 s), killed anywhere and
** resumed from a checkpoint written there: every frame after the cut gets
** the residuals the uninterrupted take gave it (the residual log, the BVH's
** joints), and the end is the same to the bit: sums, joints, tree, slips,
** counts (the report). Cuts: between solves, before the watch arms, while
** the slip is suspected and not yet confirmed, after it. */
#define SL_RATE 120.0
#define SL_FRAMES 6000
#define SL_CUTS 6
static struct skc_sample sl_take[SL_FRAMES][SKC_MAX_SENSORS];
static float sl_res[SL_FRAMES][SKC_MAX_SENSORS];
static struct skc_calib sl_cut[SL_CUTS];

static void sl_frame(struct skc_calib *c, int k, int m)
{
    static struct skc_frame f;
    memcpy(f.sample, sl_take[k], sizeof sl_take[k]);
    f.time_s = k / SL_RATE;
    f.present = ((uint64_t)1 << m) - 1;
    assert_int_equal(skc_calib_add_frame(c, &f), SKC_OK);
    if (k % 120 == 119)
        assert_int_equal(skc_calib_solve(c), SKC_OK);
}

static int same_double(double x, double y)
{
    return memcmp(&x, &y, sizeof x) == 0;
}

static void same_event(const struct skc_slip_event *x, const struct skc_slip_event *y)
{
    assert_int_equal(x->sensor, y->sensor);
    assert_true(same_double(x->time_s, y->time_s));
    assert_true(same_double(x->detect_s, y->detect_s));
    assert_true(same_double(x->confirm_s, y->confirm_s));
    assert_int_equal(x->found_at_end, y->found_at_end);
    assert_int_equal(x->transient, y->transient);
    assert_true(same_double(x->end_s, y->end_s));
    assert_true(same_double(x->shift_m, y->shift_m));
    assert_memory_equal(x->shift, y->shift, sizeof x->shift);
    assert_int_equal(x->n_joints, y->n_joints);
    for (int k = 0; k < x->n_joints; k++) {
        assert_int_equal(x->joint[k], y->joint[k]);
        assert_int_equal(x->before[k].type, y->before[k].type);
        assert_memory_equal(x->before[k].c, y->before[k].c, sizeof x->before[k].c);
        assert_memory_equal(x->before[k].l, y->before[k].l, sizeof x->before[k].l);
        assert_true(same_double(x->before[k].rms_m, y->before[k].rms_m));
        assert_int_equal(x->before[k].frames, y->before[k].frames);
    }
}

static void same_block(const struct skc_slip_block *x, const struct skc_slip_block *y)
{
    assert_memory_equal(&x->pair, &y->pair, sizeof x->pair);
    assert_memory_equal(x->m_c, y->m_c, sizeof x->m_c);
    assert_memory_equal(x->m_p, y->m_p, sizeof x->m_p);
    assert_int_equal(x->n, y->n);
    assert_true(same_double(x->t0_s, y->t0_s));
}

/* What the checkpoint carries of the last solve and the slip watch, as it
** was when written (a field the checkpoint drops fails here even where this
** take would not show it). */
static void same_watch(const struct skc_calib *x, const struct skc_calib *y)
{
    assert_int_equal(x->solved, y->solved);
    assert_int_equal(x->complete, y->complete);
    assert_int_equal(x->settled, y->settled);
    assert_true(x->steady == y->steady);
    assert_int_equal(x->tree.n, y->tree.n);
    assert_int_equal(x->tree.root, y->tree.root);
    assert_int_equal(x->tree.components, y->tree.components);
    for (int i = 0; i < y->n; i++) {
        const struct skc_joint *jx = &x->joint[i], *jy = &y->joint[i];
        const struct skc_slip_joint *wx = &x->slip.j[i], *wy = &y->slip.j[i];
        assert_int_equal(x->tree.parent[i], y->tree.parent[i]);
        assert_int_equal(x->tree.order[i], y->tree.order[i]);
        assert_int_equal(x->tree.component[i], y->tree.component[i]);
        assert_int_equal(x->stable[i], y->stable[i]);
        assert_int_equal(jx->type, jy->type);
        assert_int_equal(jx->rule, jy->rule);
        assert_int_equal(jx->rank, jy->rank);
        assert_int_equal(jx->n, jy->n);
        assert_true((jx->why == NULL) == (jy->why == NULL));
        if (jx->why)
            assert_string_equal(jx->why, jy->why);
        assert_memory_equal(jx->c, jy->c, sizeof jx->c);
        assert_memory_equal(jx->l, jy->l, sizeof jx->l);
        assert_memory_equal(jx->axis_c, jy->axis_c, sizeof jx->axis_c);
        assert_memory_equal(jx->axis_l, jy->axis_l, sizeof jx->axis_l);
        assert_memory_equal(jx->weak_c, jy->weak_c, sizeof jx->weak_c);
        assert_memory_equal(jx->sv, jy->sv, sizeof jx->sv);
        assert_memory_equal(jx->V, jy->V, sizeof jx->V);
        assert_true(same_double(jx->shift_m, jy->shift_m));
        assert_true(same_double(jx->rms_m, jy->rms_m));
        assert_true(same_double(jx->sigma_m, jy->sigma_m));
        assert_int_equal(wx->parent, wy->parent);
        same_block(&wx->cur, &wy->cur);
        for (int k = 0; k < SKC_SLIP_BLOCKS; k++)
            same_block(&wx->ring[k], &wy->ring[k]);
        assert_int_equal(wx->head, wy->head);
        assert_int_equal(wx->filled, wy->filled);
        assert_int_equal(wx->quiet, wy->quiet);
        assert_int_equal(wx->over, wy->over);
        assert_int_equal(wx->flagged, wy->flagged);
        assert_true(same_double(wx->base2, wy->base2));
        assert_memory_equal(wx->win_c, wy->win_c, sizeof wx->win_c);
        assert_memory_equal(wx->win_p, wy->win_p, sizeof wx->win_p);
    }
    assert_memory_equal(x->weight, y->weight, sizeof x->weight);
    const struct skc_slip_pending *px = &x->slip.pending, *py = &y->slip.pending;
    assert_int_equal(px->active, py->active);
    if (py->active) {
        same_event(&px->ev, &py->ev);
        assert_true(same_double(px->deadline_s, py->deadline_s));
        assert_int_equal(px->windows, py->windows);
        assert_int_equal(px->agree, py->agree);
        assert_memory_equal(px->shadow, py->shadow, sizeof px->shadow);
    }
}

static void resume_anywhere(int given, int body)
{
    struct synth s;
    synth_init_human(&s, 7);
    s.noise_pos_m = 0.0018;
    s.noise_rot_rad = 0.5 * M_PI / 180.0;
    s.slip_body = body;
    s.slip_t = 40.0;
    s.slip_d[0] = 0.006;
    s.slip_d[1] = -0.008;
    s.slip_d[2] = 0.0;
    for (int k = 0; k < SL_FRAMES; k++)
        synth_samples(&s, k / SL_RATE, sl_take[k]);
    skc_calib_init(&a, given ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    name_all(&a, s.m);
    for (int i = 0; given && i < s.m; i++)
        assert_int_equal(skc_calib_set_parent(&a, i, s.parent[i]), SKC_OK);
    if (!given)
        assert_int_equal(skc_calib_set_root(&a, 0), SKC_OK);
    /* the fixed cuts, and one while the slip is suspected (found as it runs) */
    int cut[SL_CUTS] = {7 * 120 + 37, 15 * 120 + 119, 25 * 120 + 1, 38 * 120 + 61, -1,
                        46 * 120 + 90};
    int pending_seen = 0;
    for (int k = 0; k < SL_FRAMES; k++) {
        for (int c = 0; c < SL_CUTS; c++) {
            int here = cut[c] == k || (cut[c] < 0 && a.slip.pending.active && !pending_seen);
            if (!here)
                continue;
            if (cut[c] < 0) {
                pending_seen = 1;
                cut[c] = k;
            }
            size_t len = 0;
            char err[200] = "";
            assert_int_equal(skc_checkpoint_encode(&a, img, sizeof img, &len), SKC_OK);
            assert_int_equal(skc_checkpoint_decode(img, len, &sl_cut[c], err, sizeof err), SKC_OK);
            same_watch(&sl_cut[c], &a);
        }
        sl_frame(&a, k, s.m);
        for (int i = 0; i < s.m; i++)
            sl_res[k][i] = (float)skc_calib_last_residual(&a, i, (double[3]){0});
    }
    assert_true(pending_seen);
    assert_int_equal(a.slip.events, 1);
    assert_int_equal(a.slip.ev[0].sensor, body);
    for (int c = 0; c < SL_CUTS; c++) {
        struct skc_calib *r = &sl_cut[c];
        print_message("%s, cut at %.3f s: %s\n", given ? "given" : "inferred", cut[c] / SL_RATE,
                      r->slip.pending.active ? "slip suspected" : r->slip.events ? "after the slip"
                                                                                : "before the slip");
        for (int k = cut[c]; k < SL_FRAMES; k++) {
            sl_frame(r, k, s.m);
            for (int i = 0; i < s.m; i++) {
                float e = (float)skc_calib_last_residual(r, i, (double[3]){0});
                assert_memory_equal(&e, &sl_res[k][i], sizeof e);
            }
        }
        assert_int_equal(r->frames, a.frames);
        assert_memory_equal(r->pair, a.pair, sizeof a.pair);
        assert_memory_equal(r->rejected, a.rejected, sizeof a.rejected);
        assert_memory_equal(r->corrected, a.corrected, sizeof a.corrected);
        assert_memory_equal(r->stable, a.stable, sizeof a.stable);
        assert_memory_equal(r->tree.parent, a.tree.parent, sizeof a.tree.parent);
        for (int i = 0; i < a.n; i++) {
            assert_int_equal(r->joint[i].type, a.joint[i].type);
            assert_memory_equal(r->joint[i].c, a.joint[i].c, sizeof a.joint[i].c);
            assert_memory_equal(r->joint[i].l, a.joint[i].l, sizeof a.joint[i].l);
            assert_memory_equal(r->joint[i].axis_c, a.joint[i].axis_c, sizeof a.joint[i].axis_c);
            assert_true(same_double(r->joint[i].rms_m, a.joint[i].rms_m));
            assert_true(same_double(r->joint[i].sigma_m, a.joint[i].sigma_m));
            assert_int_equal(r->joint[i].n, a.joint[i].n);
            assert_int_equal(r->sensor[i].rejected, a.sensor[i].rejected);
            assert_int_equal(r->sensor[i].corrected, a.sensor[i].corrected);
        }
        assert_int_equal(r->slip.events, a.slip.events);
        assert_int_equal(r->slip.suspected, a.slip.suspected);
        assert_int_equal(r->slip.transient, a.slip.transient);
        assert_int_equal(r->slip.n_events, a.slip.n_events);
        for (int k = 0; k < a.slip.n_events; k++)
            same_event(&r->slip.ev[k], &a.slip.ev[k]);
        assert_int_equal(r->outlier.late, a.outlier.late);
        assert_int_equal(r->outlier.joint_frames, a.outlier.joint_frames);
    }
}

static void test_resume_anywhere_is_exact(void **state)
{
    (void)state;
    resume_anywhere(1, 10); /* a shank: knee and ankle */
    resume_anywhere(0, 1);  /* the chest, hierarchy inferred */
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_resumes_exactly),
        cmocka_unit_test(test_every_corruption_refused),
        cmocka_unit_test(test_inconsistent_content_refused),
        cmocka_unit_test(test_foreign_session_refused),
        cmocka_unit_test(test_session),
#if SKC_MAX_SENSORS >= 6
        cmocka_unit_test(test_resume_keeps_held_frames),
#endif
#if SKC_MAX_SENSORS >= 16
        cmocka_unit_test(test_resume_anywhere_is_exact),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
