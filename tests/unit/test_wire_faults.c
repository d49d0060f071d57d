/*
** test_wire_faults.c: the wire as nasty as a real one, through each tracker's
** own encoder (the rig's device side) and the daemon's input path (parser,
** framer, calibrator, solved every second of take as the daemon does):
** bit flips anywhere in any byte and dropped bytes, each at 1e-3, over
** several seeds. Against the clean run of the same take:
**   - no phantom frame: no more frames than were sent, and every accepted
**     sample is the one its sensor sent in the matching frame (a corrupted
**     address never puts one sensor's pose on another);
**   - no accepted sample more than 5 sigma (its joint's rms in the clean run)
**     off any joint;
**   - every joint within 0.5 mm of the clean run;
**   - no sample beyond 5 sigma of the first seconds, before the joints can
**     tell, left in once they can (with the host's early-seconds store:
**     SKC_OUTLIER_HOLD 24; with the chips' 12 they are counted).
*/
#include "testutil.h"

#include "sim/cli.h"
#include "sim/gen.h"
#include "sim/rng.h"
#include "skelcal/driver.h"
#include "skelcal/stream.h"

#define MAXF 3600

static struct skc_calib cal, clean;
static struct skc_stream st;
static struct skc_frame sent[MAXF];
static size_t n_sent;
static int n_sensors;
static int parent[SKC_MAX_SENSORS];
static uint8_t *wire;
static size_t wire_len;

/* the human model's tree (skelcal-sim(1)) */
static const int human_parent[15] = {-1, 0, 1, 1, 3, 4, 1, 6, 7, 0, 9, 10, 0, 12, 13};

static uint64_t rng;
static double uniform(void)
{
    return skc_rng_uniform64(&rng);
}

/* The take: skelcal-sim's walk, 30 s at 120 Hz with the fob preset, the
** transmitter at the centre of its circle so that every sensor stays within
** 72 in of it (|x|, |y| < 1.53 m, |z| < 1.02 m). */
static void make_take_at(int n, uint64_t seed, const char *transmitter)
{
    static char a[12][32];
    char sd[32];
    snprintf(sd, sizeof sd, "%llu", (unsigned long long)seed);
    const char *args[12] = {"skelcal-sim", "--motion", "walk", "--frames", "3600",
                            "--transmitter", transmitter, "--preset", "fob", "--seed", sd,
                            "--out=x"};
    char *argv[12];
    for (int i = 0; i < 12; i++) {
        snprintf(a[i], sizeof a[i], "%s", args[i]);
        argv[i] = a[i];
    }
    struct skc_sim_config cfg;
    char out[64], err[512] = "";
    int help = 0;
    if (skc_sim_cli_parse(12, argv, &cfg, out, sizeof out, &help, err, sizeof err) != SKC_OK)
        fail_msg("%s", err);
    struct skc_sim *sim = calloc(1, sizeof *sim);
    assert_non_null(sim);
    if (skc_sim_open(sim, &cfg, err, sizeof err) != SKC_OK)
        fail_msg("%s", err);
    static struct skc_sim_frame sf;
    n_sent = sim->frames < MAXF ? sim->frames : MAXF;
    for (size_t k = 0; k < n_sent; k++) {
        skc_sim_measured_frame(sim, k, &sf, &sent[k]);
        sent[k].present &= ((uint64_t)1 << n) - 1;
    }
    n_sensors = n;
    for (int i = 0; i < n; i++)
        parent[i] = human_parent[i] < n ? human_parent[i] : -1;
    skc_sim_close(sim);
    free(sim);
}

static void make_take(int n, uint64_t seed)
{
    make_take_at(n, seed, "0.9,0,0");
}

static void encode(const char *tracker, const struct skc_driver_opts *o)
{
    static struct skc_device dev;
    assert_int_equal(skc_device_init(&dev, tracker, o), SKC_OK);
    free(wire);
    wire = malloc(n_sent * (size_t)n_sensors * 128);
    assert_non_null(wire);
    wire_len = 0;
    for (size_t k = 0; k < n_sent; k++)
        for (int i = 0; i < n_sensors; i++) {
            struct skc_sample s = sent[k].sample[i];
            s.sensor = (unsigned)i;
            wire_len += skc_device_encode(&dev, &s, wire + wire_len, 128);
        }
}

/* What the faulty run accepted that the take did not send. */
struct judge {
    size_t next;    /* sent frame the next delivered one should be at or after */
    int phantom;    /* delivered frames most of whose samples no sent frame has */
    int altered;    /* accepted samples more than 2 mm from what was sent */
    int far;        /* accepted samples more than 5 sigma off a joint, where
                    ** the joints could tell (decidable) */
    int early;      /* the same where they could not (yet) */
    double worst_sigma;
};
/* Where they could not: the frame (the calibrator's count) and the joint,
** and what the calibrator took back later, per frame. */
#define MAXE 4096
static struct { uint64_t frame; int joint; } early[MAXE];
static uint64_t taken_back[MAXF + 1], joints_out[MAXF + 1];
static struct judge J;
static int judging;

static double dist(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* Whether a sample of sensor s can be judged at its joints in this frame:
** every joint of s and of its neighbours settled (armed) and both its
** sensors in the frame. Else the joints cannot say which body is off. */
static int decidable(const struct skc_calib *c, uint64_t ok, int s)
{
    for (int k = 0; k < n_sensors; k++) {
        int p = parent[k];
        if (p < 0)
            continue;
        int near = k == s || p == s || (parent[s] >= 0 && (k == parent[s] || p == parent[s]));
        for (int m = 0; m < n_sensors && !near; m++)
            near = parent[m] == s && (k == m || p == m);
        if (near && (!(ok >> k & 1u) || !(ok >> p & 1u) || !skc_outlier_armed(&c->joint[k])))
            return 0;
    }
    return 1;
}

static void on_frame(void *ctx, const struct skc_frame *f)
{
    (void)f;
    struct skc_calib *c = ctx;

    for (int k = 0; judging && k < c->outlier.n_late; k++) {
        assert_true(c->outlier.late_frame[k] <= MAXF);
        taken_back[c->outlier.late_frame[k]] |= c->outlier.late_sensors[k];
        joints_out[c->outlier.late_frame[k]] |= c->outlier.late_joint_mask[k];
    }
    if (c->frames % 120 == 0)
        assert_int_equal(skc_calib_solve(c), SKC_OK);
    if (!judging)
        return;
    /* the sent frame whose samples these are: from J.next on, the one that
    ** most accepted samples match within the tracker's resolution */
    uint64_t ok = c->last_present;
    if (!ok) /* every sample refused: nothing reached the accumulators */
        return;
    size_t best = SIZE_MAX;
    int best_n = 0, n_ok = 0;
    for (int i = 0; i < n_sensors; i++)
        n_ok += (int)(ok >> i & 1u);
    double best_d = 0.0;
    for (size_t k = J.next ? J.next - 1 : 0; k < n_sent && k < J.next + 40; k++) {
        int m = 0;
        double d = 0.0; /* of those, how far in all: equal counts, the nearer */
        for (int i = 0; i < n_sensors; i++) {
            double di = (ok >> i & 1u) ? dist(c->last[i].t, sent[k].sample[i].t_m) : 1.0;
            if (di < 0.002) {
                m++;
                d += di;
            }
        }
        if (m > best_n || (m > 0 && m == best_n && d < best_d)) {
            best_n = m;
            best_d = d;
            best = k;
        }
    }
    /* nothing sent, or the frame before again: a frame the wire did not
    ** carry */
    if (best == SIZE_MAX || best + 1 == J.next) {
        J.phantom++;
    } else {
        J.next = best + 1;
        J.altered += n_ok - best_n;
    }
    for (int i = 0; i < n_sensors; i++) {
        int p = parent[i];
        if (p < 0 || !(ok >> i & 1u) || !(ok >> p & 1u) || (c->outlier.held_out >> i & 1u))
            continue;
        double e[3];
        double r = skc_joint_residual(&clean.joint[i], &c->last[i], &c->last[p], e);
        double sig = r / clean.joint[i].rms_m; /* sigma: the joint's own rms */
        if (!decidable(c, ok, i) || !decidable(c, ok, p)) {
            if (sig > 5.0) {
                assert_true(J.early < MAXE);
                early[J.early].frame = c->frames;
                early[J.early++].joint = i;
            }
            continue;
        }
        J.worst_sigma = fmax(J.worst_sigma, sig);
        J.far += sig > 5.0;
    }
}

static void run(struct skc_calib *c, const char *tracker, const struct skc_driver_opts *o,
                const uint8_t *bytes, size_t len)
{
    static const char *const names[15] = {"pelvis", "chest", "head", "l_upperarm", "l_forearm",
                                          "l_hand", "r_upperarm", "r_forearm", "r_hand",
                                          "l_thigh", "l_shank", "l_foot", "r_thigh",
                                          "r_shank", "r_foot"};
    skc_calib_init(c, SKC_HIER_GIVEN);
    assert_int_equal(skc_stream_init(&st, c, tracker, o, names, n_sensors, 120.0), SKC_OK);
    for (int i = 0; i < n_sensors; i++)
        assert_int_equal(skc_calib_set_parent(c, i, parent[i]), SKC_OK);
    st.on_frame = on_frame;
    st.ctx = c;
    /* reads of 64 bytes, as a serial port hands them over */
    for (size_t i = 0; i < len; i += 64)
        skc_stream_feed(&st, bytes + i, len - i < 64 ? len - i : 64, NAN);
    skc_stream_finish(&st, NAN);
    assert_int_equal(skc_calib_solve(c), SKC_OK);
}

static void faults(const char *tracker, const struct skc_driver_opts *o, int n, int seeds)
{
    const char *from = getenv("SKC_FAULT_SEED_FROM");
    int first = from && atoi(from) > 0 ? atoi(from) : 1;
    const char *only = getenv("SKC_FAULT_TRACKER");
    if (only && *only && strcmp(only, tracker) != 0)
        return;
    int left_all = 0;
    for (int seed = first; seed <= seeds; seed++) {
        make_take(n, (uint64_t)seed);
        encode(tracker, o);
        judging = 0;
        run(&clean, tracker, o, wire, wire_len);
        assert_int_equal(clean.frames, n_sent);
        uint8_t *bad = malloc(wire_len);
        assert_non_null(bad);
        size_t m = 0;
        rng = 1000 + (uint64_t)seed;
        int flips = 0, drops = 0;
        for (size_t i = 0; i < wire_len; i++) {
            uint8_t b = wire[i];
            if (uniform() < 1e-3) {
                drops++;
                continue;
            }
            if (uniform() < 1e-3) {
                b ^= (uint8_t)(1u << (int)(uniform() * 8));
                flips++;
            }
            bad[m++] = b;
        }
        memset(&J, 0, sizeof J);
        memset(taken_back, 0, sizeof taken_back);
        memset(joints_out, 0, sizeof joints_out);
        judging = 1;
        run(&cal, tracker, o, bad, m);
        free(bad);
        /* the early ones: one of the joint's two samples taken back since,
        ** or the joint held out of that frame's sums */
        int left = 0;
        for (int k = 0; k < J.early; k++) {
            int i = early[k].joint;
            uint64_t both = (uint64_t)1 << i | (uint64_t)1 << parent[i];
            if (!(taken_back[early[k].frame] & both) && !(joints_out[early[k].frame] >> i & 1u)) {
                left++;
                print_message("  left in: frame %llu joint %d\n",
                              (unsigned long long)early[k].frame, i);
            }
        }
        double worst = 0.0;
        for (int i = 0; i < n; i++) {
            if (parent[i] < 0)
                continue;
            worst = fmax(worst, dist(cal.joint[i].c, clean.joint[i].c));
            worst = fmax(worst, dist(cal.joint[i].l, clean.joint[i].l));
        }
        struct skc_driver_stats ds, ps;
        skc_stream_stats(&st, &ds);
        skc_parser_stats(&st.parser, &ps);
        /* what the framer dropped is counted with the bad records */
        assert_int_equal(ds.bad_records, ps.bad_records + st.framer.disordered);
        print_message("%s seed %d: %d flips %d drops, %llu bad records, %llu disordered; "
                      "frames %llu of %zu, %d phantom; %d accepted samples altered, %d beyond "
                      "5 sigma where the joints can tell (worst %.1f), %d where not, %d of them "
                      "left in; %llu outliers (%llu taken back); %llu held, %llu unjudged; "
                      "joints within %.3f mm\n",
                      tracker, seed, flips, drops, (unsigned long long)ds.bad_records,
                      (unsigned long long)st.framer.disordered, (unsigned long long)cal.frames,
                      n_sent, J.phantom, J.altered, J.far, J.worst_sigma, J.early, left,
                      (unsigned long long)cal.rejected[SKC_POSE_OUTLIER],
                      (unsigned long long)cal.outlier.late,
                      (unsigned long long)cal.outlier.held_frames,
                      (unsigned long long)cal.outlier.held_dropped, 1e3 * worst);
        assert_true(cal.frames <= n_sent);
        assert_int_equal(J.phantom, 0);
        assert_int_equal(J.far, 0);
        /* the store of the first seconds takes back every one that stayed in
        ** at the host's 24; a smaller one (the chips' 12) only those among
        ** its worst-looking frames: counted, not promised */
#if SKC_OUTLIER_HOLD >= 24
        assert_int_equal(left, 0);
#endif
        left_all += left;
        assert_true(worst < 5e-4);
    }
    print_message("%s: %d samples beyond 5 sigma of the first seconds left in over seeds "
                  "%d to %d (the store holds %d frames)\n", tracker, left_all, first, seeds,
                  SKC_OUTLIER_HOLD);
    free(wire);
    wire = NULL;
}

/* Seeds per tracker: 1 .. 3, or 1 .. $SKC_FAULT_SEEDS (make test-faults runs
** 20); $SKC_FAULT_SEED_FROM the first, $SKC_FAULT_TRACKER one tracker only
** (to look at one seed). */
static int seeds(void)
{
    const char *e = getenv("SKC_FAULT_SEEDS");
    int n = e ? atoi(e) : 0;
    return n > 0 ? n : 3;
}

static void test_fob(void **state)
{
    (void)state;
    /* 15 birds, expanded addressing, group mode, 72 in, POSITION/QUATERNION */
    struct skc_driver_opts o = {.n_sensors = 15, .scale_in = 72};
    faults("fob", &o, 15, seeds());
}

static void test_fastrak(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 4}; /* one unit's four stations */
    faults("fastrak", &o, 4, seeds());
}

static void test_liberty(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 15};
    faults("liberty", &o, 15, seeds());
}

/* A Flock at 36 in with the walk going 2.4 m from it: the bird clips what
** is out of range at full scale. Every sample with a word at full scale
** (from the take: round(x / 36 in * 32768) at or beyond the largest word the
** 14-bit packing carries, 32764 or -32768) is refused as out of range, and
** nothing else is refused. */
static void test_fob_out_of_range(void **state)
{
    (void)state;
    make_take_at(15, 1, "0,0,0");
    struct skc_driver_opts o = {.n_sensors = 15, .scale_in = 36};
    encode("fob", &o);
    judging = 0;
    run(&cal, "fob", &o, wire, wire_len);
    uint64_t want = 0;
    for (size_t k = 0; k < n_sent; k++)
        for (int i = 0; i < n_sensors; i++) {
            int sat = 0;
            for (int a = 0; a < 3; a++) {
                double w = round(sent[k].sample[i].t_m[a] / (36.0 * 0.0254) * 32768.0);
                sat |= w >= 32764.0 || w <= -32765.0;
            }
            want += (uint64_t)sat;
        }
    uint64_t other = 0;
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        other += r == SKC_POSE_RANGE ? 0 : cal.rejected[r];
        if (r != SKC_POSE_RANGE && cal.rejected[r])
            print_message("  %s %llu\n", skc_pose_reason_str(r), (unsigned long long)cal.rejected[r]);
    }
    print_message("36 in, the walk to 2.4 m: %llu samples saturated, %llu refused as out of "
                  "range, %llu otherwise\n", (unsigned long long)want,
                  (unsigned long long)cal.rejected[SKC_POSE_RANGE], (unsigned long long)other);
    assert_true(want > 1000);
    assert_int_equal(cal.rejected[SKC_POSE_RANGE], want);
    assert_int_equal(other, 0);
    free(wire);
    wire = NULL;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fob),
        cmocka_unit_test(test_fastrak),
        cmocka_unit_test(test_liberty),
        cmocka_unit_test(test_fob_out_of_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
