/*
** test_stream.c: the take's clock and the solve cadence (drivers/stream.c).
** The same Flock of Birds bytes, fed whole, in random chunks with nonsense
** arrival times, and across a reconnect, give every frame the time k / rate
** and solve at the same frames: the first at or past each multiple of the
** solve interval, recomputed here from k / rate alone.
*/
#include "testutil.h"

#include "skelcal/driver.h"
#include "skelcal/stream.h"
#include "synth.h"

enum { N = 700, SENSORS = 2 };
static const double RATE = 100.0016000256004, EVERY = 0.5;

static struct skc_calib cal;
static struct skc_stream st;
static uint8_t bytes[N * SENSORS * 16];
static size_t frame_end[N]; /* byte offset after frame k */
static double times[N + 8];
static int nt, solved_at[64], ns;

static void on_frame(void *ctx, const struct skc_frame *f)
{
    (void)ctx;
    if (nt < N + 8)
        times[nt] = f->time_s;
    nt++;
}

static void on_solve(void *ctx, skc_status s)
{
    (void)ctx;
    assert_int_equal(s, SKC_OK);
    if (ns < 64)
        solved_at[ns] = nt - 1; /* the frame that crossed the interval */
    ns++;
}

static size_t encode_take(void)
{
    struct skc_driver_opts o = {.n_sensors = SENSORS, .scale_in = 72};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    struct synth s;
    synth_init(&s, SENSORS, 5);
    size_t len = 0;
    for (int k = 0; k < N; k++) {
        struct skc_sample smp[SENSORS];
        synth_samples(&s, k / 100.0, smp);
        for (int i = 0; i < SENSORS; i++) {
            smp[i].sensor = (unsigned)i;
            smp[i].t_m[0] += 0.5; /* in front of the transmitter */
            size_t n = skc_device_encode(&d, &smp[i], bytes + len, sizeof bytes - len);
            assert_true(n > 0);
            len += n;
        }
        frame_end[k] = len;
    }
    return len;
}

static void start(void)
{
    static const char *const names[SENSORS] = {"a", "b"};
    struct skc_driver_opts o = {.n_sensors = SENSORS, .scale_in = 72};
    skc_calib_init(&cal, SKC_HIER_INFER);
    assert_int_equal(skc_stream_init(&st, &cal, "fob", &o, names, SENSORS, RATE), SKC_OK);
    st.solve_interval_s = EVERY;
    st.on_frame = on_frame;
    st.on_solve = on_solve;
    nt = ns = 0;
}

/* Every frame at k / RATE, the solves where the interval is crossed. */
static void check(int first)
{
    assert_int_equal(nt, N - first);
    for (int k = first; k < N; k++)
        assert_true(times[k - first] == (double)k / RATE);
    int want = 0;
    double t0 = (double)first / RATE;
    for (int k = first, j = 1; k < N; k++)
        if ((double)k / RATE - t0 >= j * EVERY - 1e-9) {
            assert_true(want < ns);
            assert_int_equal(solved_at[want], k - first);
            want++;
            j++;
        }
    assert_int_equal(ns, want);
    print_message("%d frames from %d, %d solves\n", nt, first, ns);
    assert_true(want >= 8);
}

static void test_clock_and_cadence_by_every_route(void **state)
{
    (void)state;
    size_t len = encode_take();

    start(); /* whole, no arrival time (offline) */
    skc_stream_feed(&st, bytes, len, NAN);
    skc_stream_finish(&st, NAN);
    check(0);

    start(); /* in chunks, arrival times from a stalling, jumping wall clock */
    uint64_t rng = 99;
    for (size_t at = 0; at < len;) {
        size_t n = 1 + (size_t)(synth_uniform(&rng) * 97.0);
        if (n > len - at)
            n = len - at;
        skc_stream_feed(&st, bytes + at, n, 1e6 * synth_uniform(&rng));
        at += n;
    }
    skc_stream_finish(&st, 3.0);
    check(0);

    start(); /* a hang-up after frame 300: the clock runs on, the gap counted */
    skc_stream_feed(&st, bytes, frame_end[300], 10.0);
    assert_int_equal(skc_stream_restart(&st, 11.0), SKC_OK);
    skc_stream_feed(&st, bytes + frame_end[300], len - frame_end[300], 900.0);
    skc_stream_finish(&st, 901.0);
    check(0);
    assert_int_equal(st.gaps, 1);
    assert_true(st.gap_take_s == 301 / RATE);

    start(); /* a resumed take re-reading its capture: frames to 2 s skipped */
    st.skip = 1;
    st.skip_until_s = 2.0;
    skc_stream_feed(&st, bytes, len, NAN);
    skc_stream_finish(&st, NAN);
    int first = 0;
    while ((double)first / RATE <= 2.0)
        first++;
    check(first);
}

/* One take, one answer across a hang-up at any byte: the daemon feeds what
** it reads as it comes and restarts the parser where the line dropped; the
** replay of its capture feeds the same bytes in other pieces and restarts at
** the byte the .meta marks. A record cut by the hang-up (its head before the
** mark, its tail or nothing after) must give the same frames, the same
** counts of bad records and skipped bytes, and the same clock either way. */
struct seen {
    int n;
    double t[N + 8], x[N + 8];
    uint64_t present[N + 8];
};
static struct seen live, replay;

static void on_frame_seen(void *ctx, const struct skc_frame *f)
{
    struct seen *v = ctx;
    if (v->n < N + 8) {
        v->t[v->n] = f->time_s;
        v->present[v->n] = f->present;
        v->x[v->n] = 0.0;
        for (int i = 0; i < SENSORS; i++)
            if (f->present >> i & 1u)
                v->x[v->n] += f->sample[i].t_m[0] + 3.0 * f->sample[i].t_m[1];
    }
    v->n++;
}

static void feed_pieces(const uint8_t *b, size_t len, uint64_t *rng)
{
    for (size_t at = 0; at < len;) {
        size_t n = 1 + (size_t)(synth_uniform(rng) * 29.0);
        if (n > len - at)
            n = len - at;
        skc_stream_feed(&st, b + at, n, 1e3 * synth_uniform(rng));
        at += n;
    }
}

static void hang_up_at(size_t len, size_t cut, struct seen *v, uint64_t *rng,
                       struct skc_driver_stats *ds)
{
    start();
    st.solve_interval_s = 0.0; /* the frames are the point here, not the fits */
    st.on_frame = on_frame_seen;
    st.ctx = v;
    v->n = 0;
    if (rng)
        feed_pieces(bytes, cut, rng);
    else
        skc_stream_feed(&st, bytes, cut, NAN);
    assert_int_equal(skc_stream_restart(&st, rng ? 5.0 : (double)NAN), SKC_OK);
    if (rng)
        feed_pieces(bytes + cut, len - cut, rng);
    else
        skc_stream_feed(&st, bytes + cut, len - cut, NAN);
    skc_stream_finish(&st, NAN);
    skc_stream_stats(&st, ds);
}

static void test_hang_up_at_every_byte(void **state)
{
    (void)state;
    size_t len = encode_take();
    uint64_t rng = 7;
    int cuts = 0, short_frames = 0;
    /* every byte of three frames around 3 s, then every 37th to the end */
    for (size_t cut = frame_end[299]; cut <= len; cut += cut < frame_end[302] ? 1 : 37) {
        struct skc_driver_stats a, b;
        hang_up_at(len, cut, &live, &rng, &a);
        hang_up_at(len, cut, &replay, NULL, &b);
        assert_int_equal(live.n, replay.n);
        assert_true(live.n >= N - 1 && live.n <= N + 1);
        for (int k = 0; k < live.n && k < N + 8; k++) {
            assert_true(live.t[k] == replay.t[k]);
            assert_true(live.present[k] == replay.present[k]);
            assert_true(live.x[k] == replay.x[k]);
        }
        assert_int_equal(a.bytes, b.bytes);
        assert_int_equal(a.bytes, len);
        assert_int_equal(a.records, b.records);
        assert_int_equal(a.bad_records, b.bad_records);
        assert_int_equal(a.skipped, b.skipped);
        short_frames += live.n != N;
        cuts++;
    }
    print_message("%d hang-ups, %d of them cut a frame's records\n", cuts, short_frames);
    assert_true(short_frames > 0);
}

/* A Liberty's own timestamp (ms) is the take's clock across a reconnect:
** the host starts it again without zeroing it, the frames after the gap
** keep their times (those sampled meanwhile lost, their time not), and
** timestamps that begin again (the tracker was switched off) are moved on
** to one frame after the last. */
static size_t encode_liberty(struct skc_device *d, int from, int to, uint8_t *out, size_t cap)
{
    struct synth sy;
    synth_init(&sy, SENSORS, 7);
    size_t len = 0;
    for (int k = from; k < to; k++) {
        struct skc_sample smp[SENSORS];
        synth_samples(&sy, k / 240.0, smp);
        for (int i = 0; i < SENSORS; i++) {
            smp[i].sensor = (unsigned)i;
            smp[i].time_s = k / 240.0;
            smp[i].t_m[0] += 0.5;
            size_t n = skc_device_encode(d, &smp[i], out + len, cap - len);
            assert_true(n > 0);
            len += n;
        }
    }
    return len;
}

static void test_liberty_clock_across_reconnect(void **state)
{
    (void)state;
    static const char *const names[SENSORS] = {"a", "b"};
    static uint8_t lb[700 * SENSORS * 64];
    struct skc_driver_opts o = {.n_sensors = SENSORS};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "liberty", &o), SKC_OK);
    for (int off = 0; off < 2; off++) {
        skc_calib_init(&cal, SKC_HIER_INFER);
        assert_int_equal(skc_stream_init(&st, &cal, "liberty", &o, names, SENSORS, 0), SKC_OK);
        st.on_frame = on_frame;
        nt = ns = 0;
        size_t len = encode_liberty(&d, 0, 300, lb, sizeof lb);
        skc_stream_feed(&st, lb, len, NAN);
        assert_int_equal(st.opts.keep_clock, 0);
        assert_int_equal(skc_stream_restart(&st, NAN), SKC_OK);
        assert_int_equal(st.opts.keep_clock, 1); /* the next start-up: no Q0 */
        double t299 = round(299 / 240.0 * 1000.0) / 1000.0;
        assert_true(fabs(st.gap_take_s - t299) < 1e-12);
        /* after the gap: frames 400.. (sampled on), or 0.. (switched off) */
        int from = off ? 0 : 400;
        len = encode_liberty(&d, from, from + 200, lb, sizeof lb);
        skc_stream_feed(&st, lb, len, NAN);
        skc_stream_finish(&st, NAN);
        assert_int_equal(nt, 500);
        for (int k = 0; k < 300; k++)
            assert_true(fabs(times[k] - round(k / 240.0 * 1000.0) / 1000.0) < 1e-12);
        for (int k = 0; k < 200; k++) {
            double ts = round((from + k) / 240.0 * 1000.0) / 1000.0;
            double want = off ? t299 + 1.0 / 240.0 + ts : ts;
            assert_true(fabs(times[300 + k] - want) < 1e-9);
        }
    }
    /* the host after a reconnect: no Q0, the rest as at power-on */
    struct skc_parser p;
    o.keep_clock = 1;
    assert_int_equal(skc_parser_init(&p, "liberty", &o), SKC_OK);
    char sent[512] = "";
    size_t ns_ = 0;
    struct skc_cmd cmd;
    enum skc_step stp = skc_parser_start(&p, NULL, 0, &cmd);
    for (int i = 0; i < 20 && stp != SKC_STEP_STREAMING && stp != SKC_STEP_FAIL; i++) {
        uint8_t rep[512];
        size_t nr = 0;
        for (size_t b = 0; b < cmd.out_len; b++) {
            size_t k = 0;
            (void)skc_device_host_byte(&d, cmd.out[b], rep + nr, sizeof rep - nr, &k);
            nr += k;
        }
        if (ns_ + cmd.out_len < sizeof sent) {
            memcpy(sent + ns_, cmd.out, cmd.out_len);
            ns_ += cmd.out_len;
        }
        stp = skc_parser_start(&p, rep, nr < cmd.reply_len ? nr : cmd.reply_len, &cmd);
    }
    assert_int_equal(stp, SKC_STEP_STREAMING);
    sent[ns_] = '\0';
    assert_non_null(strstr(sent, "O*,2,7,8,1\r\x15" "0\rC\r"));
    assert_null(strstr(sent, "Q0"));
}


/* A Flock or a Fastrak has no counter: the frames it sent while nobody read
** are counted into the clock (skc_stream_gap, the daemon's measure of the
** gap): the frames after a gap of 100 lost are at their own k / rate, the
** solves where the interval is crossed on that clock; a stamped source's
** times carry the gap themselves, a count given for one is ignored. */
static void test_gap_frames_on_the_clock(void **state)
{
    (void)state;
    size_t len = encode_take();
    start();
    skc_stream_feed(&st, bytes, frame_end[299], NAN);
    assert_int_equal(skc_stream_restart(&st, NAN), SKC_OK);
    skc_stream_gap(&st, 100);
    assert_int_equal(st.gap_frames, 100);
    skc_stream_feed(&st, bytes + frame_end[399], len - frame_end[399], NAN);
    skc_stream_finish(&st, NAN);
    assert_int_equal(nt, N - 100);
    for (int k = 0; k < 300; k++)
        assert_true(times[k] == (double)k / RATE);
    for (int k = 400; k < N; k++)
        assert_true(times[k - 100] == (double)k / RATE);
    /* the solves: at the first frame read at or past each multiple */
    int want = 0;
    for (int k = 0, j = 1; k < N; k++) {
        if (k >= 300 && k < 400)
            continue;
        if ((double)k / RATE >= j * EVERY - 1e-9) {
            assert_true(want < ns);
            assert_int_equal(solved_at[want], k < 300 ? k : k - 100);
            want++;
            while ((double)k / RATE >= j * EVERY - 1e-9)
                j++;
        }
    }
    assert_int_equal(ns, want);

    /* a Liberty: its time stamps say where it is; the count is not added */
    static const char *const names[SENSORS] = {"a", "b"};
    static uint8_t lb[700 * SENSORS * 64];
    struct skc_driver_opts o = {.n_sensors = SENSORS};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "liberty", &o), SKC_OK);
    skc_calib_init(&cal, SKC_HIER_INFER);
    assert_int_equal(skc_stream_init(&st, &cal, "liberty", &o, names, SENSORS, 0), SKC_OK);
    st.on_frame = on_frame;
    nt = ns = 0;
    len = encode_liberty(&d, 0, 100, lb, sizeof lb);
    skc_stream_feed(&st, lb, len, NAN);
    assert_int_equal(skc_stream_restart(&st, NAN), SKC_OK);
    skc_stream_gap(&st, 55);
    assert_int_equal(st.gap_frames, 0);
    len = encode_liberty(&d, 150, 160, lb, sizeof lb);
    skc_stream_feed(&st, lb, len, NAN);
    skc_stream_finish(&st, NAN);
    assert_int_equal(nt, 110);
    assert_true(fabs(times[100] - round(150 / 240.0 * 1000.0) / 1000.0) < 1e-12);
}

/* Across a reconnect nothing says what a sensor did: one that went behind
** the transmitter meanwhile is reported mirrored, -t, and its track from
** before (on the near side, moving slowly) would take that for where it is
** (a gap lets no new flip start). The track starts afresh after the
** reconnect, and the rest of the suit says which of t and -t it is, as
** the track itself does when the flip comes within one stream. */
enum { HS = 4 };
static void test_reconnect_judges_hemispheres_again(void **state)
{
    (void)state;
    static const char *const names[HS] = {"a", "b", "c", "d"};
    static uint8_t hb[400 * HS * 16];
    struct skc_driver_opts o = {.n_sensors = HS, .scale_in = 72};
    struct skc_device d;
    for (int brk = 0; brk < 2; brk++) {
        assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
        size_t len = 0, cut = 0;
        for (int k = 0; k < 400; k++) {
            if (k == 200)
                cut = len;
            for (int i = 0; i < HS; i++) {
                struct skc_sample smp;
                memset(&smp, 0, sizeof smp);
                smp.sensor = (unsigned)i;
                smp.time_s = (double)NAN;
                smp.form = SKC_ROT_QUAT;
                smp.q[0] = 1.0;
                double w = 0.01 * sin(k / 20.0);
                double t[3] = {0.3 + w, 0.3 + 0.05 * i, 0.0};
                if (i == HS - 1) { /* d: near side before, behind after */
                    t[0] = k < 200 ? 0.1 + w : -0.1 + w;
                    t[1] = 0.4;
                }
                if (t[0] < 0.0) /* the front hemisphere's report */
                    for (int a = 0; a < 3; a++)
                        t[a] = -t[a];
                memcpy(smp.t_m, t, sizeof t);
                size_t n = skc_device_encode(&d, &smp, hb + len, sizeof hb - len);
                assert_true(n > 0);
                len += n;
            }
        }
        skc_calib_init(&cal, SKC_HIER_INFER);
        assert_int_equal(skc_stream_init(&st, &cal, "fob", &o, names, HS, 100.0), SKC_OK);
        skc_stream_feed(&st, hb, cut, NAN);
        assert_true(cal.last[HS - 1].t[0] > 0.05);
        if (brk) {
            assert_int_equal(skc_stream_restart(&st, NAN), SKC_OK);
            skc_stream_gap(&st, 100); /* a second away */
        }
        skc_stream_feed(&st, hb + cut, len - cut, NAN);
        skc_stream_finish(&st, NAN);
        double x = cal.last[HS - 1].t[0], y = cal.last[HS - 1].t[1];
        print_message("%s: d at x %.3f, y %.3f (the truth -0.1 .. -0.09, 0.4)\n",
                      brk ? "reconnected" : "one stream", x, y);
        /* in one stream the flip is a jump of 2|t| the track follows (its
        ** first samples held back as a jump); across the reconnect every
        ** sample after is unflipped */
        assert_true(x < -0.08 && x > -0.12 && fabs(y - 0.4) < 1e-3);
        if (brk)
            assert_int_equal(cal.sensor[HS - 1].corrected, 200);
    }
}

/* Where the suit cannot tell (two sensors: no median to take), the fitted
** joint does: after a break a sensor reported mirrored misses its joint with
** the parent by about 2 |t| as measured, not at all as its mirror image. */
static void test_reconnect_side_from_the_joints(void **state)
{
    (void)state;
    static const double ta[3] = {0.5, 0.0, 0.0}, tb[3] = {-0.2, 0.3, 0.1}; /* b behind */
    static const double J[3] = {0.1, 0.2, 0.05}; /* the joint's centre, world */
    for (int fitted = 0; fitted < 2; fitted++) {
        skc_calib_init(&cal, SKC_HIER_INFER);
        cal.slip.enabled = 0;
        int a, b;
        assert_int_equal(skc_calib_sensor(&cal, "a", &a), SKC_OK);
        assert_int_equal(skc_calib_sensor(&cal, "b", &b), SKC_OK);
        struct skc_frame f;
        memset(&f, 0, sizeof f);
        f.present = 3;
        for (int i = 0; i < 2; i++) {
            f.sample[i].sensor = (unsigned)i;
            f.sample[i].form = SKC_ROT_QUAT;
            f.sample[i].q[0] = 1.0; /* both sensors' frames the world's */
            f.sample[i].time_s = (double)NAN;
        }
        for (int k = 0; k < 3; k++) {
            f.sample[a].t_m[k] = ta[k];
            f.sample[b].t_m[k] = -tb[k]; /* the front hemisphere's report */
        }
        f.time_s = 0.0;
        if (fitted) { /* a fit, as skc_calib_solve leaves one */
            cal.solved = 1;
            cal.tree.n = 2;
            cal.tree.parent[a] = -1;
            cal.tree.parent[b] = a;
            cal.joint[b].type = SKC_JOINT_BALL;
            for (int k = 0; k < 3; k++) {
                cal.joint[b].l[k] = J[k] - ta[k];
                cal.joint[b].c[k] = J[k] - tb[k];
            }
        }
        skc_calib_track_break(&cal);
        assert_int_equal(skc_calib_add_frame(&cal, &f), SKC_OK);
        assert_true(cal.last_present == 3);
        double d = 0.0;
        for (int k = 0; k < 3; k++)
            d += (cal.last[b].t[k] - tb[k]) * (cal.last[b].t[k] - tb[k]);
        print_message("%s: b %.3f m from where it is\n", fitted ? "the joint" : "no fit", sqrt(d));
        if (fitted) {
            assert_true(sqrt(d) < 1e-12);
            assert_int_equal(cal.sensor[b].corrected, 1);
            assert_true(cal.last[a].t[0] == ta[0]); /* the root on its side */
        } else {
            assert_int_equal(cal.sensor[b].corrected, 0); /* as reported */
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_liberty_clock_across_reconnect),
        cmocka_unit_test(test_clock_and_cadence_by_every_route),
        cmocka_unit_test(test_hang_up_at_every_byte),
        cmocka_unit_test(test_gap_frames_on_the_clock),
        cmocka_unit_test(test_reconnect_judges_hemispheres_again),
        cmocka_unit_test(test_reconnect_side_from_the_joints),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
