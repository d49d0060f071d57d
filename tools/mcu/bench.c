/*
** bench.c: what the skelcal core costs on a Cortex-M4F, in executed
** instructions counted by QEMU (tools/mcu/README.md, "Cycles").
**
** QEMU runs with -icount shift=3: the virtual clock advances 8 ns per
** executed instruction, and the mps2-an386 timer counts at 25 MHz (40 ns),
** so one timer tick is exactly 5 instructions. main checks that ratio on a
** loop of known length before it measures anything, and prints
** "bench_error" and fails when QEMU does not give it.
**
** A binary tree of n bodies (ball joints, sensors 6-7 cm off each joint) moves
** at 240 Hz. For n = 8, 16 and 32 (up to SKC_MAX_SENSORS), with the hierarchy
** given and inferred, a take in two phases, solved once a second as a
** firmware solves: the start, until every joint of the tree judges and the
** early-seconds store of held frames (src/outlier.c) is empty and idle,
** each of its skc_calib_add_frame timed (mode=start: every frame's count,
** for budget.sh's queue); then the steady take, a second of frames after
** it (sample validation, pair updates, slip watch; every sensor present),
** the solve after that second (joints, and in the inferred mode the tree
** over all pairs), one skc_joint_solve, and inferred, the solve in parts
** (one skc_calib_weigh of one pair, mean and most; skc_calib_solve_weighed).
** The same frames as Flock of Birds bytes through skc_stream_feed: the
** parser and framer's share of a feed, the feed less its calibrator calls
** (linked with --wrap=skc_calib_add_frame). tools/mcu/budget.sh turns the
** lines into cycles and the real-time budget.
*/
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "mcu.h"
#include "skelcal/calib.h"
#include "skelcal/driver.h"
#include "skelcal/pose.h"
#include "skelcal/stream.h"

#define RATE_HZ 240
#define FRAMES RATE_HZ /* one second of take per configuration */

/* CMSDK APB timer 0 of the mps2 boards: a 32-bit down-counter at 25 MHz. */
#define TIMER ((volatile uint32_t *)0x40000000u)
#define INSN_PER_TICK 5u

static struct skc_calib cal;
static struct skc_stream stream;
static struct skc_device dev;
static struct skc_frame frame;
static struct skc_pose pose[SKC_MAX_SENSORS];
static char name_buf[SKC_MAX_SENSORS][8];
static const char *names[SKC_MAX_SENSORS];

static uint32_t ticks(void)
{
    return TIMER[1];
}

static void put_num(uint64_t v)
{
    char d[24], *p = d + sizeof d;
    *--p = '\0';
    do {
        *--p = (char)('0' + v % 10u);
        v /= 10u;
    } while (v);
    skc_mcu_puts(p);
}

static void put_u(const char *key, uint64_t v)
{
    skc_mcu_puts(" ");
    skc_mcu_puts(key);
    skc_mcu_puts("=");
    put_num(v);
}

static uint64_t insns(uint32_t t0, uint32_t t1)
{
    return (uint64_t)(uint32_t)(t0 - t1) * INSN_PER_TICK;
}

static int parent_of(int k)
{
    return k == 0 ? -1 : (k - 1) / 2;
}

/* Poses of the tree at time t (s), forward kinematics from body 0: every
** joint 6 cm from both sensors, each body turning on three axes. */
static void tree_pose(int n, double t)
{
    double A[9], B[9], T[9];
    const double ax[3] = {0.0, 0.0, 1.0}, ay[3] = {0.0, 1.0, 0.0}, axx[3] = {1.0, 0.0, 0.0};
    skc_axis_angle_to_matrix(ax, 0.6 * sin(0.9 * t), A);
    skc_axis_angle_to_matrix(ay, 0.4 * sin(1.7 * t + 0.3), B);
    skc_mat3_mul(A, B, pose[0].R);
    pose[0].t[0] = 0.8 + 0.05 * sin(0.6 * t);
    pose[0].t[1] = 0.04 * cos(0.8 * t);
    pose[0].t[2] = 0.1 + 0.03 * sin(1.1 * t);
    for (int k = 1; k < n; k++) {
        int p = parent_of(k);
        double f = 1.0 + 0.13 * (double)k;
        skc_axis_angle_to_matrix(axx, 0.7 * sin(1.3 * f * t), A);
        skc_axis_angle_to_matrix(ay, 0.6 * sin(0.7 * f * t + 1.0), B);
        skc_mat3_mul(A, B, T);
        skc_axis_angle_to_matrix(ax, 0.5 * sin(1.1 * f * t + 2.0), A);
        skc_mat3_mul(T, A, B);
        skc_mat3_mul(pose[p].R, B, pose[k].R);
        /* siblings' joints 4 cm apart on the parent: at one point, any
        ** two siblings would fit a joint there as well as their own */
        const double c[3] = {0.02, 0.03, 0.05}, l[3] = {-0.03, k % 2 ? 0.02 : -0.02, -0.05};
        double lw[3], cw[3];
        skc_mat3_apply(pose[p].R, l, lw);
        skc_mat3_apply(pose[k].R, c, cw);
        for (int i = 0; i < 3; i++)
            pose[k].t[i] = pose[p].t[i] + lw[i] - cw[i];
    }
}

static void to_sample(int k, double time_s, struct skc_sample *s)
{
    memset(s, 0, sizeof *s);
    s->time_s = time_s;
    s->sensor = (unsigned)k;
    memcpy(s->t_m, pose[k].t, sizeof s->t_m);
    s->form = SKC_ROT_QUAT;
    skc_matrix_to_quat(pose[k].R, s->q);
}

/* parents 0: the sensors are named and validated, no pair is accumulated */
static int setup(int n, enum skc_hier_mode mode, int parents)
{
    skc_calib_init(&cal, mode);
    for (int k = 0; k < n; k++) {
        int idx;
        if (skc_calib_sensor(&cal, names[k], &idx) != SKC_OK || idx != k)
            return 0;
    }
    for (int k = 1; k < n && mode == SKC_HIER_GIVEN && parents; k++)
        if (skc_calib_set_parent(&cal, k, parent_of(k)) != SKC_OK)
            return 0;
    return mode == SKC_HIER_GIVEN || skc_calib_set_root(&cal, 0) == SKC_OK;
}

/* The tree's poses of frame f of a take at rate_hz as a frame of n samples. */
static void make_frame(int n, int f, double rate_hz)
{
    double t = (double)f / rate_hz;
    tree_pose(n, t);
    frame.time_s = t;
    frame.present = 0;
    for (int k = 0; k < n; k++) {
        to_sample(k, t, &frame.sample[k]);
        frame.present |= (uint64_t)1 << k;
    }
}

/* The calibrator's frames, timed wherever they come from (the stream calls
** skc_calib_add_frame itself): the images are linked with
** --wrap=skc_calib_add_frame. */
static uint64_t calib_insn;
skc_status __real_skc_calib_add_frame(struct skc_calib *c, const struct skc_frame *f);
skc_status __wrap_skc_calib_add_frame(struct skc_calib *c, const struct skc_frame *f);
skc_status __wrap_skc_calib_add_frame(struct skc_calib *c, const struct skc_frame *f)
{
    uint32_t t0 = ticks();
    skc_status st = __real_skc_calib_add_frame(c, f);
    calib_insn += insns(t0, ticks());
    return st;
}

/* Frame f of the take in, and the joints solved after each second of it as
** a firmware solves; the frame's instructions, UINT64_MAX on a failure. */
static uint64_t take_frame(int n, int f)
{
    make_frame(n, f, RATE_HZ);
    uint64_t before = calib_insn;
    if (skc_calib_add_frame(&cal, &frame) != SKC_OK)
        return UINT64_MAX;
    uint64_t i = calib_insn - before;
    if ((f + 1) % FRAMES == 0 && skc_calib_solve(&cal) != SKC_OK)
        return UINT64_MAX;
    return i;
}

/* The start of a take: frames until, after the first second, one leaves the
** store of held frames empty and holds none (every joint judges, so none is
** held again); at most START_MAX. Each frame's instructions into start_i[];
** returns the frames, 0 on a failure. */
#define START_MAX (12 * RATE_HZ)
static uint32_t start_i[START_MAX];

static int settle(int n)
{
    for (int f = 0; f < START_MAX; f++) {
        uint64_t held = cal.outlier.held_frames;
        uint64_t i = take_frame(n, f);
        if (i == UINT64_MAX)
            return 0;
        start_i[f] = (uint32_t)i;
        if (f >= FRAMES && cal.outlier.n_held == 0 && cal.outlier.held_frames == held)
            return f + 1;
    }
    return 0;
}

/* One configuration: the start (settle), a second of the steady take, then
** the solve and the joints; the inferred solve also in its parts (each
** skc_calib_weigh of one pair, and skc_calib_solve_weighed). parents 0
** (validation only, nothing held): a second of frames, then a second timed.
** 0 on a failure. */
static int run(int n, enum skc_hier_mode mode, int parents)
{
    if (!setup(n, mode, parents))
        return 0;
    int f0 = FRAMES;
    if (parents && !(f0 = settle(n))) {
        skc_mcu_puts("bench mode=start");
        put_u("sensors", (uint64_t)n);
        skc_mcu_puts(" failed=held_frames_never_judged\n");
        return 0;
    }
    for (int f = 0; f < f0 && !parents; f++)
        if (take_frame(n, f) == UINT64_MAX)
            return 0;
    uint64_t frame_i = 0;
    for (int f = f0; f < f0 + FRAMES; f++) {
        uint64_t i = take_frame(n, f);
        if (i == UINT64_MAX)
            return 0;
        frame_i += i;
    }
    uint32_t t0 = ticks();
    skc_status st = skc_calib_solve(&cal);
    uint64_t solve_i = insns(t0, ticks());
    if (st != SKC_OK)
        return 0;
    uint64_t weigh_i = 0, weigh_max = 0, weighed_i = 0;
    if (mode == SKC_HIER_INFER && parents) {
        int swept = 0;
        while (!swept) {
            t0 = ticks();
            st = skc_calib_weigh(&cal, 1, &swept);
            uint64_t i = insns(t0, ticks());
            if (st != SKC_OK)
                return 0;
            weigh_i += i;
            weigh_max = i > weigh_max ? i : weigh_max;
        }
        t0 = ticks();
        st = skc_calib_solve_weighed(&cal);
        weighed_i = insns(t0, ticks());
        if (st != SKC_OK)
            return 0;
    }
    if (!parents) {
        skc_mcu_puts("bench mode=validate");
        put_u("sensors", (uint64_t)n);
        put_u("frame_insn", frame_i / FRAMES);
        skc_mcu_puts("\n");
        return 1;
    }
    uint64_t joint_i = 0;
    int joints = 0, good = 0;
    for (int k = 1; k < n; k++) {
        int p = cal.tree.parent[k];
        struct skc_pair pr;
        struct skc_joint jt;
        if (p < 0)
            continue;
        skc_calib_joint_pair(&cal, k, p, &pr);
        t0 = ticks();
        st = skc_joint_solve(&pr, &jt);
        joint_i += insns(t0, ticks());
        joints++;
        good += st == SKC_OK && p == parent_of(k) && jt.type == SKC_JOINT_BALL;
    }
    int pairs = mode == SKC_HIER_GIVEN ? n - 1 : n * (n - 1) / 2;
    skc_mcu_puts(mode == SKC_HIER_GIVEN ? "bench mode=given" : "bench mode=inferred");
    put_u("sensors", (uint64_t)n);
    put_u("pairs", (uint64_t)pairs);
    put_u("float_block", SKC_PAIR_FLOAT_BLOCK);
    put_u("frames", FRAMES);
    put_u("frame_insn", frame_i / FRAMES);
    put_u("solve_insn", solve_i);
    put_u("joint_insn", joints ? joint_i / (uint64_t)joints : 0);
    if (mode == SKC_HIER_INFER) {
        put_u("weigh_insn", weigh_i / (uint64_t)pairs);
        put_u("weigh_max_insn", weigh_max);
        put_u("weighed_solve_insn", weighed_i);
    }
    put_u("joints_right", (uint64_t)good);
    uint64_t start_sum = 0, start_max = 0;
    for (int f = 0; f < f0; f++) {
        start_sum += start_i[f];
        start_max = start_i[f] > start_max ? start_i[f] : start_max;
    }
    put_u("start_frames", (uint64_t)f0);
    put_u("start_mean_insn", start_sum / (uint64_t)f0);
    put_u("start_worst_insn", start_max);
    put_u("held_frames", cal.outlier.held_frames);
    skc_mcu_puts("\n");
    /* every frame of the start, for the queue it builds (budget.sh) */
    skc_mcu_puts(mode == SKC_HIER_GIVEN ? "start mode=given" : "start mode=inferred");
    put_u("sensors", (uint64_t)n);
    skc_mcu_puts(" insn=");
    for (int f = 0; f < f0; f++) {
        skc_mcu_puts(f ? "," : "");
        put_num(start_i[f]);
    }
    skc_mcu_puts("\n");
    return 1;
}

/* The same take as Flock of Birds records through the stream (given mode). */
static int stream_failed(int n, const char *step)
{
    skc_mcu_puts("bench mode=stream");
    put_u("sensors", (uint64_t)n);
    skc_mcu_puts(" failed=");
    skc_mcu_puts(step);
    skc_mcu_puts("\n");
    /* past 16 birds the device side has no addresses for them: the
    ** per-record cost of 8 and 16 stands for it (budget.sh) */
    return n > 16;
}

static int run_stream(int n)
{
    if (!setup(n, SKC_HIER_GIVEN, 1))
        return 0;
    const struct skc_driver_opts opts = {.n_sensors = (unsigned)n, .scale_in = 72.0};
    if (skc_device_init(&dev, "fob", &opts) != SKC_OK)
        return stream_failed(n, "device_init");
    if (skc_stream_init(&stream, &cal, "fob", &opts, names, n, RATE_HZ) != SKC_OK)
        return stream_failed(n, "stream_init");
    static uint8_t wire[SKC_MAX_SENSORS * 32];
    uint64_t feed_i = 0, bytes = 0; /* feed_i: less the calibrator's frames */
    for (int f = 0; f < FRAMES; f++) {
        tree_pose(n, (double)f / RATE_HZ);
        size_t len = 0;
        for (int k = 0; k < n; k++) {
            struct skc_sample s;
            to_sample(k, NAN, &s);
            size_t m = skc_device_encode(&dev, &s, wire + len, sizeof wire - len);
            if (m == 0)
                return stream_failed(n, "encode");
            len += m;
        }
        uint64_t c0 = calib_insn;
        uint32_t t0 = ticks();
        skc_stream_feed(&stream, wire, len, NAN);
        feed_i += insns(t0, ticks()) - (calib_insn - c0);
        bytes += len;
    }
    skc_stream_finish(&stream, NAN);
    if (skc_stream_error(&stream) != NULL)
        return stream_failed(n, skc_stream_error(&stream));
    if (cal.frames + 1 < FRAMES)
        return stream_failed(n, "frames_lost");
    skc_mcu_puts("bench mode=stream");
    put_u("sensors", (uint64_t)n);
    put_u("float_block", SKC_PAIR_FLOAT_BLOCK);
    put_u("frames", cal.frames);
    put_u("bytes_per_frame", bytes / FRAMES);
    put_u("parse_insn", feed_i / FRAMES);
    skc_mcu_puts("\n");
    return 1;
}

/* Trace markers (tools/mcu/cycles.sh): the instructions QEMU executes
** between a call of bench_mark_on and one of bench_mark_off are one kernel. */
__attribute__((noinline)) void bench_mark_on(void);
__attribute__((noinline)) void bench_mark_off(void);
void bench_mark_on(void)
{
    __asm__ volatile("");
}
void bench_mark_off(void)
{
    __asm__ volatile("");
}

/* SKC_BENCH_TRACE: the kernels whose instructions cycles.sh weighs, run
** once each under QEMU's instruction trace (logged only between the marks:
** cycles.sh turns the log on and off there): two frames in of 8 sensors
** with the hierarchy given, two with it inferred, each of the steady take
** (after settle: joints judging, the store idle), and a solve of one joint. */
#ifdef SKC_BENCH_TRACE
static int trace_kernels(void)
{
    for (int m = 0; m < 3; m++) {
        enum skc_hier_mode mode = m == 1 ? SKC_HIER_INFER : SKC_HIER_GIVEN;
        int n = m == 2 ? 2 : 8;
        if (!setup(n, mode, 1))
            return 0;
        skc_status st;
        if (m == 2) { /* one joint, 4 s of motion in 60 frames, then its solve */
            for (int f = 0; f < 60; f++) {
                make_frame(n, f, 15.0);
                if (skc_calib_add_frame(&cal, &frame) != SKC_OK)
                    return 0;
            }
            bench_mark_on();
            st = skc_calib_solve(&cal);
            bench_mark_off();
            if (st != SKC_OK || cal.joint[1].type != SKC_JOINT_BALL)
                return 0;
            continue;
        }
        int f0 = settle(n);
        if (!f0)
            return 0;
        for (int f = f0; f < f0 + 2; f++) {
            make_frame(n, f, RATE_HZ);
            bench_mark_on();
            st = skc_calib_add_frame(&cal, &frame);
            bench_mark_off();
            if (st != SKC_OK)
                return 0;
        }
    }
    return 1;
}
#endif

int main(void)
{
    for (int k = 0; k < SKC_MAX_SENSORS; k++) {
        name_buf[k][0] = 's';
        name_buf[k][1] = (char)('0' + k / 10);
        name_buf[k][2] = (char)('0' + k % 10);
        names[k] = name_buf[k];
    }
#ifdef SKC_BENCH_TRACE
    skc_mcu_exit(trace_kernels() ? 0 : 1);
#endif
    TIMER[2] = 0xffffffffu; /* reload */
    TIMER[1] = 0xffffffffu; /* value */
    TIMER[0] = 1u;          /* enable */
    /* the ratio check: 2 instructions an iteration */
    uint32_t loops = 200000u, t0 = ticks();
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(loops));
    uint64_t got = insns(t0, ticks());
    if (got < 400000u || got > 400020u) {
        skc_mcu_puts("bench_error: QEMU is not counting instructions (run it with -icount shift=3)");
        put_u("loop_insn", got);
        skc_mcu_puts("\n");
        skc_mcu_exit(1);
    }
    /* one double multiply and add, called the way the core calls them */
    volatile double x = 1.2345, y = 0.9876, z = 0.0;
    t0 = ticks();
    for (int i = 0; i < 1000; i++)
        z = z + x * y;
    uint64_t dmadd = insns(t0, ticks());
    skc_mcu_puts("bench mode=dmuladd");
    put_u("iterations", 1000);
    put_u("insn", dmadd);
    skc_mcu_puts("\n");
    /* what validation calls per sample (src/pose.c), per call */
    struct skc_pose_track tr;
    struct skc_pose pv;
    enum skc_pose_reason why;
    skc_pose_track_init(&tr);
    uint64_t check_i = 0;
    for (int f = 0; f < 100; f++) {
        tree_pose(1, (double)f / RATE_HZ);
        struct skc_sample smp;
        to_sample(0, (double)f / RATE_HZ, &smp);
        t0 = ticks();
        (void)skc_pose_check(&tr, &smp, &pv, &why);
        check_i += insns(t0, ticks());
    }
    volatile double v = 0.3;
    double R[9], q[4];
    uint32_t c[7];
    c[0] = ticks();
    for (int i = 0; i < 100; i++)
        z = sqrt(v);
    c[1] = ticks();
    for (int i = 0; i < 100; i++)
        z = acos(v);
    c[2] = ticks();
    for (int i = 0; i < 100; i++)
        z = sin(v);
    c[3] = ticks();
    for (int i = 0; i < 100; i++)
        z = cos(v);
    c[4] = ticks();
    for (int i = 0; i < 100; i++)
        skc_matrix_to_quat(pose[0].R, q);
    c[5] = ticks();
    for (int i = 0; i < 100; i++)
        skc_quat_to_matrix(q, R);
    c[6] = ticks();
    (void)z;
    skc_mcu_puts("bench mode=calls");
    put_u("pose_check", check_i / 100);
    put_u("sqrt", insns(c[0], c[1]) / 100);
    put_u("acos", insns(c[1], c[2]) / 100);
    put_u("sin", insns(c[2], c[3]) / 100);
    put_u("cos", insns(c[3], c[4]) / 100);
    put_u("matrix_to_quat", insns(c[4], c[5]) / 100);
    put_u("quat_to_matrix", insns(c[5], c[6]) / 100);
    skc_mcu_puts("\n");
    int ok = 1;
    static const int sizes[] = {8, 16, 32};
    for (unsigned s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        int n = sizes[s];
        if (n > SKC_MAX_SENSORS)
            break;
        ok &= run(n, SKC_HIER_GIVEN, 0);
        ok &= run(n, SKC_HIER_GIVEN, 1);
        ok &= run(n, SKC_HIER_INFER, 1);
        ok &= run_stream(n);
    }
    skc_mcu_exit(ok ? 0 : 1);
}
