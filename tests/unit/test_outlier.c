/*
** test_outlier.c: corrupted records refused at the joints (src/outlier.c).
** The reference for every take is the same take with the corrupted samples
** simply missing: the calibrator must end with exactly its sums.
*/
#include "testutil.h"

#include "skelcal/calib.h"
#include "skelcal/outlier.h"
#include "skelcal/tree.h"
#include "synth.h"

static struct skc_calib cal, ref;

#define RATE 120.0

/* Which sample of frame k is corrupted (-1: none) and by how much. */
struct fault {
    int frame, body;
    double d[3];    /* added to the position, m */
    double turn[3]; /* or a turn in the sensor's frame (rotation vector, rad) */
};

/* Called after each frame k of run(), when set; run() solves after frame k
** when k % 120 is solve_phase. */
static void (*hook)(struct skc_calib *c, int k);
static int solve_phase = 119;

/* A 60 s noisy take of the synthetic human, solving every second, with
** faults[] applied (corrupt: 1) or their samples left out (corrupt: 0). */
static void run(struct skc_calib *c, uint64_t seed, int given, const struct fault *faults,
                int nf, int corrupt)
{
    struct synth s;
    synth_init_human(&s, seed);
    s.noise_pos_m = 0.0018;
    s.noise_rot_rad = 0.5 * M_PI / 180.0;
    skc_calib_init(c, given ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    synth_name_all(c, s.m);
    if (given)
        for (int i = 0; i < s.m; i++)
            assert_int_equal(skc_calib_set_parent(c, i, s.parent[i]), SKC_OK);
    else
        assert_int_equal(skc_calib_set_root(c, 0), SKC_OK);
    struct skc_frame f;
    for (int k = 0; k < (int)(60 * RATE); k++) {
        double t = k / RATE;
        synth_samples(&s, t, f.sample);
        f.time_s = t;
        f.present = ((uint64_t)1 << s.m) - 1;
        for (int q = 0; q < nf; q++) {
            if (faults[q].frame != k)
                continue;
            struct skc_sample *x = &f.sample[faults[q].body];
            if (!corrupt) {
                f.present &= ~((uint64_t)1 << faults[q].body);
                continue;
            }
            for (int a = 0; a < 3; a++)
                x->t_m[a] += faults[q].d[a];
            const double *u = faults[q].turn;
            double th = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            if (th > 0.0) { /* q * (cos th/2, sin th/2 u/th) */
                double b[4] = {cos(th / 2), 0, 0, 0}, a4[4];
                for (int a = 0; a < 3; a++)
                    b[1 + a] = sin(th / 2) * u[a] / th;
                memcpy(a4, x->q, sizeof a4);
                x->q[0] = a4[0] * b[0] - a4[1] * b[1] - a4[2] * b[2] - a4[3] * b[3];
                x->q[1] = a4[0] * b[1] + a4[1] * b[0] + a4[2] * b[3] - a4[3] * b[2];
                x->q[2] = a4[0] * b[2] - a4[1] * b[3] + a4[2] * b[0] + a4[3] * b[1];
                x->q[3] = a4[0] * b[3] + a4[1] * b[2] - a4[2] * b[1] + a4[3] * b[0];
            }
        }
        assert_int_equal(skc_calib_add_frame(c, &f), SKC_OK);
        if (hook)
            hook(c, k);
        if (k % 120 == solve_phase)
            assert_int_equal(skc_calib_solve(c), SKC_OK);
    }
}

static void same_sums(void)
{
    assert_int_equal(cal.frames, ref.frames);
    int np = cal.n * (cal.n - 1) / 2;
    for (int k = 0; k < np; k++) {
        assert_int_equal(cal.pair[k].n, ref.pair[k].n);
        assert_memory_equal(&cal.pair[k], &ref.pair[k], sizeof cal.pair[k]);
    }
    for (int i = 0; i < cal.n; i++)
        for (int a = 0; a < 3; a++) {
            assert_near(cal.joint[i].c[a], ref.joint[i].c[a], 0.0);
            assert_near(cal.joint[i].l[a], ref.joint[i].l[a], 0.0);
        }
}

/* Faults of many kinds on many bodies once the joints have settled (after
** 30 s), apart in time: every one refused as an outlier, nothing else. */
static void test_corrupted_records_refused(void **state)
{
    (void)state;
    struct fault faults[64];
    uint64_t rng = 99;
    int nf = 0;
    for (int q = 0; q < 40; q++) {
        struct fault *x = &faults[nf++];
        memset(x, 0, sizeof *x);
        x->frame = (int)(30 * RATE) + 60 * q + (int)(30 * synth_uniform(&rng));
        x->body = (int)(15 * synth_uniform(&rng)) % 15;
        /* 3.5 cm to 25 cm (a joint's threshold is ~3 cm here), any
        ** direction: what a flipped high bit does */
        double len = (q % 2 ? 0.035 : 0.05) + (q % 2 ? 0.01 : 0.2) * synth_uniform(&rng);
        double n = 0.0;
        for (int a = 0; a < 3; a++) {
            x->d[a] = synth_normal(&rng);
            n += x->d[a] * x->d[a];
        }
        for (int a = 0; a < 3; a++)
            x->d[a] *= len / sqrt(n);
    }
    /* and turns of 35 deg (within the per-sensor bound of 41 deg) of the
    ** forearms (bodies 4 and 7), about the normal of their two joints' lever
    ** arms: each joint point moves 2 sin(35/2) |p| */
    struct synth truth;
    synth_init_human(&truth, 5);
    for (int q = 0; q < 8; q++) {
        int b = q % 2 ? 7 : 4;
        const double *pc = truth.c[b], *pl = truth.l[b + 1];
        double u[3] = {pc[1] * pl[2] - pc[2] * pl[1], pc[2] * pl[0] - pc[0] * pl[2],
                       pc[0] * pl[1] - pc[1] * pl[0]};
        double un = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        double move = 2.0 * sin(35.0 * M_PI / 360.0) *
                      fmin(sqrt(pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]),
                           sqrt(pl[0] * pl[0] + pl[1] * pl[1] + pl[2] * pl[2]));
        assert_true(move > 0.04); /* beyond both joints' thresholds (~3 cm) */
        struct fault *x = &faults[nf++];
        memset(x, 0, sizeof *x);
        x->frame = (int)(30 * RATE) + 60 * (40 + q);
        x->body = b;
        for (int a = 0; a < 3; a++)
            x->turn[a] = 35.0 * M_PI / 180.0 * u[a] / un;
    }
    for (int given = 0; given < 2; given++) {
        run(&cal, 5, given, faults, nf, 1);
        run(&ref, 5, given, faults, nf, 0);
        print_message("%s: outliers %llu, jumps %llu, spikes %llu, complete %d\n",
                      given ? "given" : "inferred",
                      (unsigned long long)cal.rejected[SKC_POSE_OUTLIER],
                      (unsigned long long)cal.rejected[SKC_POSE_JUMP],
                      (unsigned long long)cal.rejected[SKC_POSE_SPIKE], cal.complete);
        uint64_t other = 0;
        for (int r = 0; r < SKC_POSE_REASONS; r++)
            other += r == SKC_POSE_OUTLIER ? 0 : cal.rejected[r];
        /* some gross ones may fall to the per-sensor checks first */
        assert_int_equal(cal.rejected[SKC_POSE_OUTLIER] + other, (uint64_t)nf);
        /* most of the small half (3.5-4.5 cm) pass the per-sensor checks */
        assert_true(cal.rejected[SKC_POSE_OUTLIER] >= (uint64_t)nf / 4);
        assert_int_equal(ref.rejected[SKC_POSE_OUTLIER], 0);
        for (int r = 0; r < SKC_POSE_REASONS; r++)
            assert_int_equal(ref.rejected[r], 0);
        /* per sensor: the corrupted one, never its neighbour */
        for (int i = 0; i < cal.n; i++) {
            uint64_t want = 0;
            for (int q = 0; q < nf; q++)
                want += faults[q].body == i;
            assert_int_equal(cal.sensor[i].rejected, want);
        }
        same_sums();
        assert_int_equal(cal.slip.events, 0);
    }
}

static void report_held(const char *what)
{
    print_message("%s: outliers %llu (taken back %llu), %llu frames held, %llu unjudged\n", what,
                  (unsigned long long)cal.rejected[SKC_POSE_OUTLIER],
                  (unsigned long long)cal.outlier.late,
                  (unsigned long long)cal.outlier.held_frames,
                  (unsigned long long)cal.outlier.held_dropped);
}

/* cal's sums are ref's to rounding: a held pose is kept in float, each
** contribution taken back is the one added within ~1e-7 of its terms
** (rotations' entries, positions of a few metres and their squares: up to
** ~10), where a sample left in would leave a whole frame's (~0.01 to 10) */
static void sums_near_ref(void)
{
    double tol = 1e-6 * (double)cal.outlier.late;
    int np = cal.n * (cal.n - 1) / 2;
    for (int k = 0; k < np; k++) {
        assert_int_equal(cal.pair[k].n, ref.pair[k].n);
        for (int a = 0; a < 21; a++)
            assert_near(cal.pair[k].A[a], ref.pair[k].A[a], tol);
        for (int a = 0; a < 6; a++)
            assert_near(cal.pair[k].b[a], ref.pair[k].b[a], tol);
        assert_near(cal.pair[k].dd, ref.pair[k].dd, tol);
    }
}

/* Faults in the first seconds (before the joints settle). */
static const struct fault early[] = {
    {60, 4, {0.05, 0.0, 0.0}, {0.0, 0.0, 0.0}},  {200, 10, {0.0, -0.06, 0.0}, {0.0, 0.0, 0.0}},
    {333, 2, {0.0, 0.0, 0.07}, {0.0, 0.0, 0.0}},  {470, 13, {0.04, 0.04, 0.0}, {0.0, 0.0, 0.0}},
    {555, 7, {-0.05, 0.0, 0.03}, {0.0, 0.0, 0.0}},
};
#define N_EARLY ((int)(sizeof early / sizeof early[0]))

/* Faults in the first seconds, before any joint has settled (the first one
** before the first solve): accumulated at first, held, and taken back out of
** the sums once the joints can judge them. The calibrator ends with the sums
** of the take without them, to rounding (a contribution added, then
** subtracted from the held pose in float), every one refused on its own
** sensor. */
static void test_early_faults_taken_back(void **state)
{
    (void)state;
    int nf = N_EARLY;
    run(&cal, 5, 1, early, nf, 1);
    run(&ref, 5, 1, early, nf, 0);
    report_held("early");
    uint64_t other = 0;
    for (int r = 0; r < SKC_POSE_REASONS; r++)
        other += r == SKC_POSE_OUTLIER ? 0 : cal.rejected[r];
    /* the gross ones may fall to the per-sensor checks first; the rest are
    ** the joints', all of them after being held */
    assert_int_equal(cal.rejected[SKC_POSE_OUTLIER] + other, (uint64_t)nf);
    assert_true(cal.outlier.late >= 2);
    assert_int_equal(cal.outlier.late, cal.rejected[SKC_POSE_OUTLIER]);
    for (int i = 0; i < cal.n; i++) {
        uint64_t want = 0;
        for (int q = 0; q < nf; q++)
            want += early[q].body == i;
        assert_int_equal(cal.sensor[i].rejected, want);
    }
    sums_near_ref();
    assert_int_equal(cal.slip.events, 0);
}

#if SKC_TREE_EVIDENCE
/* The frames of the corrupted take that took a held sample back, each pair's
** evidence just after (the mark and the closed blocks' frame count); then
** the take without them, at the same frames. */
#define MAX_BACK 8
static int back_at[MAX_BACK], n_back, n_at;
static struct skc_tree_evidence back_ev[MAX_BACK][SKC_MAX_PAIRS];
static uint64_t back_open[MAX_BACK][SKC_MAX_PAIRS];

static void evidence_back(struct skc_calib *c, int k)
{
    if (!c->outlier.n_late)
        return;
    assert_true(n_back < MAX_BACK);
    back_at[n_back] = k;
    for (int p = 0; p < c->n * (c->n - 1) / 2; p++) {
        back_ev[n_back][p] = c->evidence[p];
        back_open[n_back][p] = c->pair[p].n - c->evidence[p].mark.n;
    }
    n_back++;
}

static void evidence_at(struct skc_calib *c, int k)
{
    if (n_at >= n_back || back_at[n_at] != k)
        return;
    double tol = 1e-6 * (double)(n_at + 1);
    int closed = 0;
    for (int p = 0; p < c->n * (c->n - 1) / 2; p++) {
        const struct skc_tree_evidence *e = &back_ev[n_at][p], *r = &c->evidence[p];
        /* the open block holds its frames (none taken from it), the closed
        ** ones all but the taken-back ones, mark their sums */
        assert_int_equal(back_open[n_at][p], c->pair[p].n - r->mark.n);
        assert_int_equal(e->mark.n, r->mark.n);
        assert_int_equal(e->sum.n, r->sum.n);
        for (int a = 0; a < 21; a++)
            assert_near(e->mark.A[a], r->mark.A[a], tol);
        assert_near(e->mark.dd, r->mark.dd, tol);
        closed += r->sum.n > 0;
    }
    assert_true(closed > 0);
    n_at++;
}
#endif

/* The same early faults with the hierarchy inferred: held until the tree
** is complete and stable, then taken back, the sums again those of the take
** without them. In the build that keeps the hierarchy evidence
** (SKC_TREE_EVIDENCE) a sample taken back leaves it too: at each frame that
** takes one back, every pair's mark (the sums at its open block's start),
** open block and closed blocks' frame count are the take's without it
** (its closed sums' weight: test_tree.c). */
static void test_early_faults_taken_back_inferred(void **state)
{
    (void)state;
    int nf = N_EARLY;
    /* solved half-way through the evidence's blocks of 1 s (120 frames), so
    ** that a sample is taken back inside one, not as it closes */
    solve_phase = 59;
#if SKC_TREE_EVIDENCE
    n_back = 0;
    hook = evidence_back;
#endif
    run(&cal, 5, 0, early, nf, 1);
    hook = NULL;
    run(&ref, 5, 0, early, nf, 0);
    report_held("inferred");
    assert_true(cal.outlier.late >= 2);
    for (int i = 0; i < cal.n; i++)
        assert_int_equal(cal.tree.parent[i], ref.tree.parent[i]);
    sums_near_ref();
#if SKC_TREE_EVIDENCE
    /* each frame that took a sample back, the evidence then against the
    ** take's without it at that frame */
    assert_true(n_back > 0);
    n_at = 0;
    hook = evidence_at;
    run(&ref, 5, 0, early, nf, 0);
    hook = NULL;
    assert_int_equal(n_at, n_back);
#endif
    solve_phase = 119;
}

/* The rule itself on one frame of a chain 0 - 1 - 2 - 3: residual beyond
** K rms + floor on every joint of the sensor, a neighbour fitting another. */
static void test_rule(void **state)
{
    (void)state;
    struct skc_outlier o;
    skc_outlier_init(&o);
    int parent[4] = {-1, 0, 1, 2};
    struct skc_joint j[4];
    memset(j, 0, sizeof j);
    for (int i = 1; i < 4; i++) {
        j[i].type = SKC_JOINT_BALL;
        j[i].rms_m = 0.002;
        j[i].c[0] = 0.1; /* child frame */
        j[i].l[0] = -0.1;
    }
    /* identity rotations: body i at x = -0.2 i fits both its joints */
    struct skc_pose p[4];
    for (int i = 0; i < 4; i++) {
        memset(&p[i], 0, sizeof p[i]);
        p[i].R[0] = p[i].R[4] = p[i].R[8] = 1.0;
        p[i].t[0] = -0.2 * i;
    }
    const uint64_t all = 15, judged = 14;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 0);
    /* the threshold: body 1 moved by d is d off at both its joints, far in
    ** all when sqrt(2) (d - floor) / rms > K: 4 / sqrt(2) * 2 mm + 1 mm */
    double thr = SKC_OUTLIER_K / sqrt(2.0) * 0.002 + SKC_OUTLIER_FLOOR_M;
    p[1].t[1] = thr * 0.99;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 0);
    p[1].t[1] = thr * 1.01;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 2); /* body 1 */
    /* with 2's other joint not judged, 0 and 2 still agree with each other:
    ** the points they place for 1's two joints are 1's limb (0.2 m) apart */
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, 6, all, p), 2);
    /* 0 moved 5 cm along x as well: they place them 0.25 m apart, they
    ** disagree, nothing can be told */
    p[0].t[0] = 0.05;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, 6, all, p), 0);
    p[0].t[0] = 0.0;
    /* a leaf: 3 off its only joint, 2 fits its other: 3 is the one */
    p[1].t[1] = 0.0;
    p[3].t[2] = 0.05;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 8);
    /* a sensor missing from the frame: its joints are not judged */
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, 7, p), 0);
    /* two sensors off around a third: 1 is told by 0 and 2 agreeing on its
    ** limb; 3, a leaf whose neighbour now fits no other joint, cannot be */
    p[1].t[1] = 0.05;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 2);
    p[1].t[1] = 0.0;
    /* persisting: SKC_OUTLIER_RUN in a row refused, then passed (a slip) */
    skc_outlier_init(&o);
    for (int k = 0; k < SKC_OUTLIER_RUN; k++)
        assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 8);
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 0);
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 0);
    /* back on its joint, a new fault is refused again */
    p[3].t[2] = 0.0;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 0);
    p[3].t[2] = 0.05;
    assert_int_equal(skc_outlier_frame(&o, 4, parent, j, judged, all, p), 8);
}

/* The fit's print (skc_outlier_fit_print): what a held frame's score reads
** of the fit, the tree and each joint's type, rms, c and l. Any of them
** changed on any joint changes it, restored restores it; what the score
** does not read (a joint's sigma, frame count, axis, singular values; the
** joints past n) leaves it. */
static void test_fit_print(void **state)
{
    (void)state;
    enum { N = SKC_MAX_SENSORS < 5 ? SKC_MAX_SENSORS : 5 };
    static struct skc_joint j[SKC_MAX_SENSORS];
    int parent[SKC_MAX_SENSORS];
    memset(j, 0, sizeof j);
    uint64_t r = 42;
    for (int k = 0; k < SKC_MAX_SENSORS; k++) {
        parent[k] = k - 1;
        j[k].type = k % 2 ? SKC_JOINT_BALL : SKC_JOINT_HINGE;
        j[k].rms_m = 0.001 + 0.001 * synth_uniform(&r);
        j[k].sigma_m = 0.002;
        j[k].n = 700;
        for (int a = 0; a < 3; a++) {
            j[k].c[a] = synth_uniform(&r) - 0.5;
            j[k].l[a] = synth_uniform(&r) - 0.5;
        }
    }
    const uint64_t p0 = skc_outlier_fit_print(N, parent, j);
    assert_true(p0 != 0 && p0 != 1);
    assert_int_equal(skc_outlier_fit_print(N, parent, j), p0);
    assert_int_equal(skc_outlier_fit_print(N, parent, NULL), 1);
    for (int k = 0; k < N; k++) {
        double *field[7] = {&j[k].rms_m, &j[k].c[0], &j[k].c[1], &j[k].c[2],
                            &j[k].l[0],  &j[k].l[1], &j[k].l[2]};
        for (int f = 0; f < 7; f++) {
            double was = *field[f];
            *field[f] = nextafter(was, 1.0); /* the smallest change there is */
            assert_true(skc_outlier_fit_print(N, parent, j) != p0);
            *field[f] = was;
            assert_int_equal(skc_outlier_fit_print(N, parent, j), p0);
        }
        enum skc_joint_type t = j[k].type;
        j[k].type = SKC_JOINT_UNDETERMINED;
        assert_true(skc_outlier_fit_print(N, parent, j) != p0);
        j[k].type = t;
        parent[k] = k == 0 ? 1 : -1; /* the tree */
        assert_true(skc_outlier_fit_print(N, parent, j) != p0);
        parent[k] = k - 1;
        /* what the score does not read */
        j[k].sigma_m *= 3.0;
        j[k].n += 120;
        j[k].axis_c[0] = 1.0;
        j[k].sv[0] = 9.0;
        assert_int_equal(skc_outlier_fit_print(N, parent, j), p0);
    }
    if (N < SKC_MAX_SENSORS) { /* a joint past n */
        j[N].rms_m *= 2.0;
        parent[N] = -1;
        assert_int_equal(skc_outlier_fit_print(N, parent, j), p0);
    }
    assert_int_equal(skc_outlier_fit_print(N, parent, j), p0);
}

/* skc_outlier_judged against its definition, sensor by sensor: s is judged
** when it is in ok, has a joint in the frame (itself and its parent, or a
** child of it, both in ok), and every such joint is settled. Random trees
** (parents of lower index, some sensors roots), masks and sizes up to 64. */
static void test_judged_definition(void **state)
{
    (void)state;
    static const uint64_t one = 1;
    uint64_t x = 0x243f6a8885a308d3u, checked = 0, some = 0;
    for (int rep = 0; rep < 4000; rep++) {
        int parent[SKC_MAX_SENSORS];
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        int n = 1 + (int)(x % (uint64_t)SKC_MAX_SENSORS);
        for (int i = 0; i < n; i++) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            parent[i] = i == 0 || x % 7 == 0 ? -1 : (int)((x >> 8) % (uint64_t)i);
        }
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        uint64_t ok = x | (rep % 3 == 0 ? ~(uint64_t)0 : 0);
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        uint64_t settled = rep % 5 == 0 ? ~(uint64_t)0 : x | (x << 3); /* mostly set */
        if (n < 64)
            ok &= (one << n) - 1;
        uint64_t want = 0;
        for (int s = 0; s < n; s++) {
            int mine = 0, all = 1;
            for (int k = 0; k < n; k++) {
                int p = parent[k];
                if (p < 0 || (k != s && p != s) || !(ok & one << k) || !(ok & one << p))
                    continue;
                mine = 1;
                all &= (settled & one << k) != 0;
            }
            if ((ok & one << s) && mine && all)
                want |= one << s;
        }
        assert_int_equal(skc_outlier_judged(n, parent, settled, ok), want);
        checked++;
        some += want != 0 && want != ok;
    }
    assert_true(some > 100); /* the cases mixed: some judged, some not */
    (void)checked;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rule),
        cmocka_unit_test(test_fit_print),
        cmocka_unit_test(test_judged_definition),
        cmocka_unit_test(test_early_faults_taken_back),
        cmocka_unit_test(test_early_faults_taken_back_inferred),
        cmocka_unit_test(test_corrupted_records_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
