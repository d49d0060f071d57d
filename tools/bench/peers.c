/*
** bench_peers: skelcal beside the paper's batch method, in one run on the
** same frames.
**
** The take: the simulator's human (15 sensors), the exercise routine, 60 s at
** 120 Hz (7200 frames), Flock of Birds noise (1.8 mm, 0.5 deg, 14-bit words
** at 36 in), every joint a ball joint (see below), written once as a pose
** CSV v1 file in $TMPDIR and read by all three:
**
**   skelcal   skc_stream over the CSV bytes (parse, validate, accumulate the
**             6x6 normal equations) and skc_calib_solve: the hierarchy given
**             (14 joints) and inferred (all 105 pairs + minimum spanning tree)
**   LAPACKE   the paper's batch method: per pair the stacked Q (3n x 6) and d,
**             dgesvd, the pseudo-inverse solution, the residual; the tree by
**             Prim over the residuals. Timed from poses already in memory
**             (the very poses skelcal accepted): the solve only, no parsing
**   NumPy     tools/bench/paper_numpy.py, the same method in plain NumPy
**             (numpy.linalg.svd per pair), run with /usr/bin/python3 when it
**             has numpy (Debian python3-numpy: sh tools/deps.sh bench); it
**             reads the same CSV and reports its compute time apart from its
**             start-up (interpreter + import numpy) and its CSV parse
**
** skelcal's inferred tree is its own rule: with SKC_TREE_EVIDENCE (tree.h, the
** default) the pairs are weighed by motion-weighted evidence and the tree is
** taken over the weights less each sensor's floor; the peers do the paper's
** plain MST over each pair's residual rms. Both are printed against the
** simulator's tree, and every pair's plain rms is compared across the three.
**
** Ball joints only: on a hinge skelcal reports the minimum-norm point of the
** axis (it drops the hinge direction), while a pseudo-inverse with a fixed
** threshold keeps the noise-determined point along it: the two would differ
** by design, not by arithmetic. With ball joints all three compute the same
** least-squares fit, so their largest difference (centres, limb lengths,
** tree edges) says how far the arithmetic differs.
**
** Numbers are printed, not asserted. Every timing is the best of a few runs.
**
**   build/bench/peers [PATH/paper_numpy.py]   (default tools/bench/paper_numpy.py,
**                                              then beside the program's ../tools)
*/
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "measure.h"
#include "peer.h"
#include "sim/gen.h"
#include "sim/out.h"
#include "skelcal/calib.h"
#include "skelcal/stream.h"

#define SECONDS 60
#define RATE_HZ 120
#define NF (SECONDS * RATE_HZ)
#ifndef SKC_PEERS_PYTHON
#define SKC_PEERS_PYTHON "/usr/bin/python3" /* Debian's, where python3-numpy goes */
#endif
#define PY SKC_PEERS_PYTHON
#define KEEP_MAX 16 /* sensors kept per frame for the in-memory runs */

static void die(const char *what)
{
    fprintf(stderr, "bench_peers: %s\n", what);
    exit(1);
}

/* The machine's load, for the record: timings on a shared machine vary. */
static void print_load(void)
{
    char load[64];
    skc_measure_load(load, sizeof load);
    printf("load average at the start: %s\nclock: %s\n", load, skc_measure_clock_name());
}

/* ---- the take ------------------------------------------------------------ */

static struct skc_sim sim;
static int m;                           /* sensors */
static int given_parent[SKC_MAX_SENSORS];
static char csv_path[512];
static uint8_t *csv_bytes;
static size_t csv_len;

static void remove_csv(void)
{
    if (csv_path[0])
        remove(csv_path);
}

static void make_take(void)
{
    struct skc_sim_config cfg;
    skc_sim_config_default(&cfg);
    snprintf(cfg.motion, sizeof cfg.motion, "exercise");
    cfg.seed = 1;
    cfg.rate_hz = RATE_HZ;
    cfg.frames = NF;
    cfg.hinges = 0;
    cfg.meas.pos_sigma_m = SKC_SIM_FOB_POS_SIGMA_M;
    cfg.meas.rot_sigma_deg = SKC_SIM_FOB_ROT_SIGMA_DEG;
    cfg.meas.quant_in = SKC_SIM_FOB_RANGE_IN;
    snprintf(cfg.preset, sizeof cfg.preset, "fob");
    char err[256];
    if (skc_sim_open(&sim, &cfg, err, sizeof err) != SKC_OK)
        die(err);
    m = sim.rig.n;
    if (m > KEEP_MAX || m > SKC_MAX_SENSORS)
        die("more sensors than this bench keeps");
    for (int i = 0; i < m; i++)
        given_parent[i] = sim.rig.b[i].parent;
    const char *tmp = getenv("TMPDIR");
    snprintf(csv_path, sizeof csv_path, "%s/skc_peers_XXXXXX", tmp && *tmp ? tmp : "/tmp");
    int fd = mkstemp(csv_path);
    if (fd >= 0)
        atexit(remove_csv);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f)
        die("cannot create the temporary CSV");
    if (skc_sim_write_csv(&sim, f) != SKC_OK || fclose(f) != 0)
        die("cannot write the temporary CSV");
    f = fopen(csv_path, "rb");
    if (!f || fseek(f, 0, SEEK_END) != 0)
        die("cannot read the temporary CSV back");
    long len = ftell(f);
    rewind(f);
    csv_len = len > 0 ? (size_t)len : 0;
    csv_bytes = malloc(csv_len + 1);
    if (!csv_bytes || fread(csv_bytes, 1, csv_len, f) != csv_len)
        die("cannot read the temporary CSV back");
    fclose(f);
}

/* ---- skelcal -------------------------------------------------------------- */

static struct skc_calib cal;
static struct skc_stream stream;

/* What the stream accepted, kept once for the in-memory runs and the peers. */
static struct skc_sample (*raw)[KEEP_MAX];
static struct skc_pose (*pose)[KEEP_MAX];
static uint64_t *raw_present, *pose_present;
static size_t nkept;

static void keep_frame(void *ctx, const struct skc_frame *f)
{
    (void)ctx;
    if (nkept >= NF)
        return;
    for (int i = 0; i < m; i++) {
        raw[nkept][i] = f->sample[i];
        pose[nkept][i] = cal.last[i];
    }
    raw_present[nkept] = f->present;
    pose_present[nkept] = cal.last_present;
    nkept++;
}

static void calib_setup(enum skc_hier_mode mode)
{
    skc_calib_init(&cal, mode);
    for (int i = 0; i < m; i++) {
        int idx;
        if (skc_calib_sensor(&cal, sim.rig.b[i].name, &idx) != SKC_OK || idx != i)
            die("sensor names");
    }
    if (mode == SKC_HIER_GIVEN)
        for (int i = 0; i < m; i++)
            if (skc_calib_set_parent(&cal, i, given_parent[i]) != SKC_OK)
                die("hierarchy");
}

/* The take is solved every second of take time inside the stream, as
** skelcal-solve and skelcald do by default (--solve-interval): once its
** joints settle, the early-seconds store of held frames (src/outlier.c)
** goes idle, as in a real take. */
#define SOLVE_EVERY_S 1.0

/* CSV bytes -> stream -> calibrator, solved on the take's cadence; returns
** seconds (without the final solve). */
static double run_stream(enum skc_hier_mode mode, int keep)
{
    calib_setup(mode);
    if (skc_stream_init(&stream, &cal, "csv", NULL, NULL, 0, 0.0) != SKC_OK)
        die("stream");
    stream.solve_interval_s = SOLVE_EVERY_S;
    if (keep) {
        stream.on_frame = keep_frame;
        nkept = 0;
    }
    double t0 = skc_measure_now_s();
    skc_stream_feed(&stream, csv_bytes, csv_len, (double)NAN);
    skc_stream_finish(&stream, (double)NAN);
    double dt = skc_measure_now_s() - t0;
    if (stream.last_error != SKC_OK)
        die("the calibrator refused a frame");
    return dt;
}

/* CSV bytes -> samples, the reader alone (the driver table's "csv" row, in
** bulk as skc_stream feeds it); returns seconds. The samples are summed so
** that none of the reading can be left out. */
static double run_reader(void)
{
    static struct skc_parser p;
    if (skc_parser_init(&p, "csv", NULL) != SKC_OK)
        die("parser");
    struct skc_sample s;
    uint64_t n = 0;
    double sum = 0.0, t0 = skc_measure_now_s();
    for (size_t at = 0; at < csv_len;) {
        enum skc_feed got;
        at += skc_parser_feed_many(&p, csv_bytes + at, csv_len - at, &s, &got);
        if (got == SKC_FEED_SAMPLE) {
            n++;
            sum += s.time_s + s.t_m[0] + s.q[3];
        }
    }
    if (skc_parser_finish(&p, &s) == SKC_FEED_SAMPLE)
        n++;
    double dt = skc_measure_now_s() - t0;
    struct skc_driver_stats st;
    skc_parser_stats(&p, &st);
    if (st.records != n || st.bad_records != 0 || !isfinite(sum))
        die("the reader refused a row");
    return dt;
}

static double run_solve(void)
{
    double t0 = skc_measure_now_s();
    if (skc_calib_solve(&cal) != SKC_OK)
        die("solve");
    return skc_measure_now_s() - t0;
}

/* The same frames from memory: validate + accumulate, no parsing, solved
** on the same cadence as the stream (drivers/stream.c); returns seconds,
** *solves_s the part of them the take's solves took. */
static double run_memory(enum skc_hier_mode mode, double *solves_s)
{
    static struct skc_frame f;
    uint64_t solved_k = 0;
    calib_setup(mode);
    *solves_s = 0.0;
    double t0 = skc_measure_now_s();
    for (size_t k = 0; k < nkept; k++) {
        f.present = raw_present[k];
        f.time_s = (double)NAN;
        for (int i = 0; i < m; i++)
            if (f.present >> i & 1u) {
                f.sample[i] = raw[k][i];
                if (isnan(f.time_s))
                    f.time_s = raw[k][i].time_s;
            }
        if (skc_calib_add_frame(&cal, &f) != SKC_OK)
            die("add_frame");
        double grid = skc_stream_grid(f.time_s, cal.first_time_s, SOLVE_EVERY_S);
        if (cal.frames > 0 && grid > (double)solved_k) {
            solved_k = (uint64_t)grid;
            double s0 = skc_measure_now_s();
            if (skc_calib_solve(&cal) != SKC_OK)
                die("solve");
            *solves_s += skc_measure_now_s() - s0;
        }
    }
    return skc_measure_now_s() - t0;
}

/* The method alone, from the accepted poses: the O(1) update
** of every pair fitted (what skc_calib_add_frame does after validation). */
static double run_accumulate(enum skc_hier_mode mode)
{
    static struct skc_pair acc[SKC_MAX_PAIRS];
    double t0 = skc_measure_now_s();
    for (int k = 0; k < SKC_MAX_PAIRS; k++)
        skc_pair_reset(&acc[k]);
    for (size_t k = 0; k < nkept; k++) {
        uint64_t ok = pose_present[k];
        for (int j = 1; j < m; j++) {
            if (!(ok >> j & 1u))
                continue;
            if (mode == SKC_HIER_INFER) { /* as skc_calib_add_frame does it */
                skc_pair_add_row(&acc[skc_calib_pair_index(0, j)], pose[k], ok, j, &pose[k][j]);
                continue;
            }
            for (int i = 0; i < j; i++) {
                if (!(ok >> i & 1u))
                    continue;
                if (mode == SKC_HIER_GIVEN && given_parent[i] != j && given_parent[j] != i)
                    continue;
                skc_pair_add(&acc[skc_calib_pair_index(i, j)], &pose[k][i], &pose[k][j]);
            }
        }
    }
    double dt = skc_measure_now_s() - t0;
    volatile double sink = acc[0].A[0] + acc[SKC_MAX_PAIRS - 1].dd;
    (void)sink;
    return dt;
}

/* ---- an answer: every tree joint's centres, child first ------------------ */

struct answer {
    int parent[SKC_MAX_SENSORS];
    double x[SKC_MAX_SENSORS][6]; /* joint i: c (child i's frame), l (parent's) */
    int have[SKC_MAX_SENSORS];
};

static void answer_of_calib(struct answer *a)
{
    memset(a, 0, sizeof *a);
    for (int i = 0; i < m; i++) {
        a->parent[i] = cal.tree.parent[i];
        if (a->parent[i] < 0 || cal.joint[i].type == SKC_JOINT_UNDETERMINED)
            continue;
        memcpy(a->x[i], cal.joint[i].c, sizeof cal.joint[i].c);
        memcpy(a->x[i] + 3, cal.joint[i].l, sizeof cal.joint[i].l);
        a->have[i] = 1;
    }
}

/* Pair solutions, lower index first (x = [point in lo's frame; in hi's]). */
struct pairs {
    double x[SKC_MAX_PAIRS > 0 ? SKC_MAX_PAIRS : 1][6];
    double rms[SKC_MAX_PAIRS > 0 ? SKC_MAX_PAIRS : 1];
    int have[SKC_MAX_PAIRS > 0 ? SKC_MAX_PAIRS : 1];
};

/* The joint child-parent of a tree out of pair solutions. */
static void answer_of_pairs(struct answer *a, const int *parent, const struct pairs *p)
{
    memset(a, 0, sizeof *a);
    for (int i = 0; i < m; i++) {
        a->parent[i] = parent[i];
        if (parent[i] < 0)
            continue;
        int k = skc_calib_pair_index(i, parent[i]);
        if (!p->have[k])
            continue;
        int child_lo = i < parent[i];
        for (int r = 0; r < 3; r++) {
            a->x[i][r] = p->x[k][child_lo ? r : 3 + r];
            a->x[i][3 + r] = p->x[k][child_lo ? 3 + r : r];
        }
        a->have[i] = 1;
    }
}

static double dist3(const double *u, const double *v)
{
    return sqrt((u[0] - v[0]) * (u[0] - v[0]) + (u[1] - v[1]) * (u[1] - v[1]) +
                (u[2] - v[2]) * (u[2] - v[2]));
}

/* The points of the joints on body b (its inboard joint, its children's),
** in b's frame: n of them into pt, 3 each. */
static int body_points(const struct answer *a, int b, double pt[][3])
{
    int n = 0;
    if (a->parent[b] >= 0 && a->have[b])
        memcpy(pt[n++], a->x[b], 3 * sizeof(double));
    for (int k = 0; k < m; k++)
        if (a->parent[k] == b && a->have[k])
            memcpy(pt[n++], a->x[k] + 3, 3 * sizeof(double));
    return n;
}

/* Largest difference of centres (both frames) and of limb lengths (every
** distance between two joints of one body) between two answers on the same
** tree. Returns the edges the trees share; *same_tree 1 when all. */
static int compare(const struct answer *a, const struct answer *b, double *centre,
                   double *limb, int *same_tree)
{
    int shared = 0;
    *centre = *limb = 0.0;
    *same_tree = 1;
    for (int i = 0; i < m; i++) {
        if (a->parent[i] < 0)
            continue;
        int in_b = b->parent[i] == a->parent[i] || (a->parent[i] >= 0 &&
                                                    b->parent[a->parent[i]] == i);
        if (!in_b) {
            *same_tree = 0;
            continue;
        }
        shared++;
    }
    if (!*same_tree)
        return shared;
    for (int i = 0; i < m; i++) {
        if (a->parent[i] < 0 || !a->have[i] || !b->have[i])
            continue;
        *centre = fmax(*centre, fmax(dist3(a->x[i], b->x[i]), dist3(a->x[i] + 3, b->x[i] + 3)));
    }
    for (int body = 0; body < m; body++) {
        double pa[SKC_MAX_SENSORS + 1][3], pb[SKC_MAX_SENSORS + 1][3];
        int na = body_points(a, body, pa), nb = body_points(b, body, pb);
        if (na != nb)
            continue;
        for (int u = 0; u < na; u++)
            for (int v = u + 1; v < na; v++)
                *limb = fmax(*limb, fabs(dist3(pa[u], pa[v]) - dist3(pb[u], pb[v])));
    }
    return shared;
}

/* ---- the paper's method through LAPACKE ---------------------------------- */

static double *Q, *dvec, *U;

/* Poses per frame: what skelcal accepted, or every CSV row as it is. */
struct poses {
    struct skc_pose (*p)[KEEP_MAX];
    uint64_t *present;
};
static struct poses accepted, every_row;

/* The library and method the peer runs on (peer.h). */
static const struct skc_peer_lib *peer_lib;
static enum skc_peer_method peer_how = SKC_PEER_SVD;

/* Pair a (first half of x), b: the peer (tools/bench/peer.h), then the residual. */
static int batch_pair(const struct poses *src, int a, int b, double x[6], double *rms)
{
    uint64_t both = (uint64_t)1 << a | (uint64_t)1 << b;
    size_t n = 0;
    for (size_t k = 0; k < nkept; k++)
        n += (src->present[k] & both) == both;
    if (n < 2)
        return 0;
    size_t rows = 3 * n, r = 0;
    for (size_t k = 0; k < nkept; k++) {
        if ((src->present[k] & both) != both)
            continue;
        const struct skc_pose *pa = &src->p[k][a], *pb = &src->p[k][b];
        skc_peer_rows(Q, dvec, rows, r, pa->R, pa->t, pb->R, pb->t);
        r += 3;
    }
    if (skc_peer_solve_on(peer_lib, peer_how, Q, dvec, U, rows, x) != 0)
        die(peer_how == SKC_PEER_SVD ? "dgesvd" : "dsyev");
    /* residual: e_k = R_a c + t_a - (R_b l + t_b) over the same frames */
    double sse = 0.0;
    for (size_t k = 0; k < nkept; k++) {
        if ((src->present[k] & both) != both)
            continue;
        const struct skc_pose *pa = &src->p[k][a], *pb = &src->p[k][b];
        for (int i = 0; i < 3; i++) {
            double e = pa->t[i] - pb->t[i];
            for (int j = 0; j < 3; j++)
                e += pa->R[3 * i + j] * x[j] - pb->R[3 * i + j] * x[3 + j];
            sse += e * e;
        }
    }
    *rms = sqrt(sse / (double)n);
    return 1;
}

/* Prim over w (n x n), from body 0: parent[] of an undirected tree. */
static void prim(int n, const double *w, int *parent)
{
    int in[SKC_MAX_SENSORS] = {0}, from[SKC_MAX_SENSORS];
    double best[SKC_MAX_SENSORS];
    in[0] = 1;
    parent[0] = -1;
    for (int i = 1; i < n; i++) {
        best[i] = w[i * n];
        from[i] = 0;
    }
    for (int step = 1; step < n; step++) {
        int j = -1;
        for (int i = 1; i < n; i++)
            if (!in[i] && (j < 0 || best[i] < best[j]))
                j = i;
        in[j] = 1;
        parent[j] = from[j];
        for (int i = 1; i < n; i++)
            if (!in[i] && w[i * n + j] < best[i]) {
                best[i] = w[i * n + j];
                from[i] = j;
            }
    }
}

static struct pairs lp_given, lp_infer, lp_every, np_given, np_infer;
static int lp_tree[SKC_MAX_SENSORS], np_tree[SKC_MAX_SENSORS];

static double batch_given(const struct poses *src, struct pairs *out)
{
    double t0 = skc_measure_now_s();
    memset(out, 0, sizeof *out);
    for (int i = 0; i < m; i++) {
        int p = given_parent[i];
        if (p < 0)
            continue;
        int k = skc_calib_pair_index(i, p), lo = i < p ? i : p, hi = i < p ? p : i;
        out->have[k] = batch_pair(src, lo, hi, out->x[k], &out->rms[k]);
    }
    return skc_measure_now_s() - t0;
}

/* Every pair, untimed (the comparison on every CSV row). */
static void batch_all(const struct poses *src, struct pairs *out)
{
    memset(out, 0, sizeof *out);
    for (int j = 0; j < m; j++)
        for (int i = 0; i < j; i++) {
            int k = skc_calib_pair_index(i, j);
            out->have[k] = batch_pair(src, i, j, out->x[k], &out->rms[k]);
        }
}

static double batch_infer(struct pairs *out, int *tree)
{
    double t0 = skc_measure_now_s();
    double w[SKC_MAX_SENSORS * SKC_MAX_SENSORS];
    memset(out, 0, sizeof *out);
    for (int j = 0; j < m; j++) {
        w[j * m + j] = (double)INFINITY;
        for (int i = 0; i < j; i++) {
            int k = skc_calib_pair_index(i, j);
            out->have[k] = batch_pair(&accepted, i, j, out->x[k], &out->rms[k]);
            w[i * m + j] = w[j * m + i] = out->have[k] ? out->rms[k] : (double)INFINITY;
        }
    }
    prim(m, w, tree);
    return skc_measure_now_s() - t0;
}

/* ---- the NumPy peer -------------------------------------------------------- */

struct numpy_run {
    int ran;
    double wall_s, import_s, parse_s, given_s, infer_s, body_s;
    char why[160];
};

static int name_index(const char *name)
{
    return skc_calib_find(&cal, name);
}

/* Store pair solution x (a first) into p at the pair's slot, lower index first. */
static void put_pair(struct pairs *p, int a, int b, const double x[6], double rms)
{
    int k = skc_calib_pair_index(a, b), a_lo = a < b;
    for (int r = 0; r < 3; r++) {
        p->x[k][r] = x[a_lo ? r : 3 + r];
        p->x[k][3 + r] = x[a_lo ? 3 + r : r];
    }
    p->rms[k] = rms;
    p->have[k] = 1;
}

static void run_numpy(const char *script, struct numpy_run *r)
{
    memset(r, 0, sizeof *r);
    if (access(PY, X_OK) != 0 || system(PY " -c 'import numpy' >/dev/null 2>&1") != 0) {
        snprintf(r->why, sizeof r->why, "not installed (sh tools/deps.sh bench)");
        return;
    }
    if (access(script, R_OK) != 0) {
        snprintf(r->why, sizeof r->why, "%.120s not found", script);
        return;
    }
    static char cmd[8192];
    int off = snprintf(cmd, sizeof cmd, "%s %s --repeat 3 %s --given ", PY, script, csv_path);
    for (int i = 0; i < m && off > 0 && (size_t)off < sizeof cmd; i++)
        if (given_parent[i] >= 0)
            off += snprintf(cmd + off, sizeof cmd - (size_t)off, "%s%s:%s",
                            cmd[off - 1] == ' ' ? "" : ",", sim.rig.b[i].name,
                            sim.rig.b[given_parent[i]].name);
    double t0 = skc_measure_now_s();
    FILE *p = popen(cmd, "r");
    if (!p) {
        snprintf(r->why, sizeof r->why, "cannot run %s", PY);
        return;
    }
    memset(&np_given, 0, sizeof np_given);
    memset(&np_infer, 0, sizeof np_infer);
    for (int i = 0; i < SKC_MAX_SENSORS; i++)
        np_tree[i] = -1;
    char line[1024], a[64], b[64];
    double x[6], rms;
    int times = 0;
    while (fgets(line, sizeof line, p)) {
        if (sscanf(line, "time import_s=%lf parse_s=%lf given_s=%lf infer_s=%lf body_s=%lf",
                   &r->import_s, &r->parse_s, &r->given_s, &r->infer_s, &r->body_s) == 5) {
            times = 1;
        } else if (sscanf(line, "G %63s %63s %lf %lf %lf %lf %lf %lf %lf", a, b, &x[0], &x[1],
                          &x[2], &x[3], &x[4], &x[5], &rms) == 9) {
            int ia = name_index(a), ib = name_index(b);
            if (ia >= 0 && ib >= 0 && ia != ib)
                put_pair(&np_given, ia, ib, x, rms);
        } else if (sscanf(line, "P %63s %63s %lf %lf %lf %lf %lf %lf %lf", a, b, &x[0], &x[1],
                          &x[2], &x[3], &x[4], &x[5], &rms) == 9) {
            int ia = name_index(a), ib = name_index(b);
            if (ia >= 0 && ib >= 0 && ia != ib)
                put_pair(&np_infer, ia, ib, x, rms);
        } else if (sscanf(line, "T %63s %63s", a, b) == 2) {
            int ia = name_index(a), ib = name_index(b);
            if (ia >= 0)
                np_tree[ia] = ib;
        }
    }
    int st = pclose(p);
    r->wall_s = skc_measure_now_s() - t0;
    if (st != 0 || !times) {
        snprintf(r->why, sizeof r->why, "the script failed (status %d)", st);
        return;
    }
    r->ran = 1;
}

/* ---- output ----------------------------------------------------------------- */

static void row_ms(const char *what, double given_s, double infer_s)
{
    char g[32] = "-", i[32] = "-";
    if (isfinite(given_s))
        snprintf(g, sizeof g, "%.3f ms", 1e3 * given_s);
    if (isfinite(infer_s))
        snprintf(i, sizeof i, "%.3f ms", 1e3 * infer_s);
    printf("  %-50s %14s %14s\n", what, g, i);
}

static void row_x(const char *what, double given, double infer)
{
    char g[32] = "-", i[32] = "-";
    if (isfinite(given))
        snprintf(g, sizeof g, "%.1f x", given);
    if (isfinite(infer))
        snprintf(i, sizeof i, "%.1f x", infer);
    printf("  %-50s %14s %14s\n", what, g, i);
}

static void row_diff(const char *what, const struct answer *a, const struct answer *b,
                     const struct answer *c, const struct answer *d)
{
    double cg, lg, ci, li;
    int same_g, same_i;
    compare(a, b, &cg, &lg, &same_g);
    int shared = compare(c, d, &ci, &li, &same_i);
    printf("  %-50s %12.2e m %12.2e m\n", what, cg, ci);
    printf("  %-50s %12.2e m %12.2e m\n", "  limb lengths", lg, li);
    if (!same_i)
        printf("  %-50s %d of %d edges shared: centres not compared\n",
               "  the inferred trees differ:", shared, m - 1);
}

static double best_of(double a, double b)
{
    return a < b ? a : b;
}

int main(int argc, char **argv)
{
    enum { REPS = 3, SOLVES = 200 };
    const char *script = argc > 1 ? argv[1] : "tools/bench/paper_numpy.py";
    static char beside[1100];
    if (argc <= 1 && access(script, R_OK) != 0) {
        /* the program is build/bench/peers: try ../tools beside it */
        snprintf(beside, sizeof beside, "%s", argv[0]);
        char *slash = strrchr(beside, '/');
        if (slash) {
            snprintf(slash + 1, sizeof beside - (size_t)(slash + 1 - beside),
                     "../tools/bench/paper_numpy.py");
            script = beside;
        }
    }
    if (SKC_MAX_SENSORS < 15) {
        printf("bench_peers: needs SKC_MAX_SENSORS >= 15 (this build: %d)\n", SKC_MAX_SENSORS);
        return 0;
    }
    make_take();
    raw = malloc(NF * sizeof *raw);
    pose = malloc(NF * sizeof *pose);
    raw_present = malloc(NF * sizeof *raw_present);
    pose_present = malloc(NF * sizeof *pose_present);
    every_row.p = malloc(NF * sizeof *every_row.p);
    Q = malloc(3 * NF * 6 * sizeof *Q);
    U = malloc(3 * NF * 6 * sizeof *U);
    dvec = malloc(3 * NF * sizeof *dvec);
    if (!raw || !pose || !raw_present || !pose_present || !every_row.p || !Q || !U || !dvec)
        die("out of memory");
    accepted.p = pose;
    accepted.present = pose_present;
    every_row.present = raw_present;

    printf("skelcal beside the paper's batch method, same frames, one run\n");
    print_load();
    static struct skc_peer_lib sys, ob;
    int have_ob = skc_peer_libs_open(&sys, &ob, stdout);
    if (have_ob < 0)
        die("the system's LAPACK lacks dgesvd_/dsyev_/dsyrk_/dgemv_");
    printf("\n");
    printf("take: simulated human, %d sensors, ball joints, exercise routine, %d s at %d Hz "
           "(%d frames),\n      FOB noise (1.8 mm, 0.5 deg, 14-bit at 36 in); one pose CSV v1 "
           "of %.1f MB read by all three\n",
           m, SECONDS, RATE_HZ, NF, (double)csv_len / 1e6);

    /* skelcal, once to keep what it accepted (for the in-memory runs and the
    ** peers), then timed */
    (void)run_stream(SKC_HIER_INFER, 1);
    uint64_t rejected = 0, corrected = 0, samples = 0;
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        rejected += cal.rejected[r];
        corrected += cal.corrected[r];
    }
    for (int i = 0; i < m; i++)
        samples += cal.sensor[i].samples;
    /* every CSV row as it is (no validation), for the NumPy comparison */
    for (size_t k = 0; k < nkept; k++)
        for (int i = 0; i < m; i++) {
            const struct skc_sample *smp = &raw[k][i];
            if (!(raw_present[k] >> i & 1u))
                continue;
            if (smp->form == SKC_ROT_QUAT)
                skc_quat_to_matrix(smp->q, every_row.p[k][i].R);
            else
                memcpy(every_row.p[k][i].R, smp->R, sizeof smp->R);
            memcpy(every_row.p[k][i].t, smp->t_m, sizeof smp->t_m);
        }
    printf("      %llu samples, %llu rejected, %llu corrected by skelcal's validation; the "
           "peers use the poses it accepted\n\n",
           (unsigned long long)samples, (unsigned long long)rejected,
           (unsigned long long)corrected);

    double st_g = 1e9, st_i = 1e9, so_g = 1e9, so_i = 1e9, me_g = 1e9, me_i = 1e9;
    double ac_g = 1e9, ac_i = 1e9, rd = 1e9;
    double mv_g = 1e9, mv_i = 1e9; /* in memory less the take's own solves */
    static struct answer sk_g, sk_i;
    static double sk_rms[SKC_MAX_PAIRS];
    for (int rep = 0; rep < REPS; rep++) {
        st_g = best_of(st_g, run_stream(SKC_HIER_GIVEN, 0));
        for (int k = 0; k < SOLVES / 10; k++)
            so_g = best_of(so_g, run_solve());
        answer_of_calib(&sk_g);
        st_i = best_of(st_i, run_stream(SKC_HIER_INFER, 0));
        for (int k = 0; k < SOLVES / 10; k++)
            so_i = best_of(so_i, run_solve());
        answer_of_calib(&sk_i);
        double sv, t = run_memory(SKC_HIER_GIVEN, &sv);
        me_g = best_of(me_g, t);
        mv_g = best_of(mv_g, t - sv);
        t = run_memory(SKC_HIER_INFER, &sv);
        me_i = best_of(me_i, t);
        mv_i = best_of(mv_i, t - sv);
        ac_g = best_of(ac_g, run_accumulate(SKC_HIER_GIVEN));
        ac_i = best_of(ac_i, run_accumulate(SKC_HIER_INFER));
        for (int k = 0; k < 3; k++)
            rd = best_of(rd, run_reader());
    }
    /* the peers: the stacked SVD and the normal equations, on each library */
    struct peer_run {
        const struct skc_peer_lib *lib;
        enum skc_peer_method how;
        const char *what;
        double g, i;
        struct pairs given, infer;
        int tree[SKC_MAX_SENSORS];
    };
    static struct peer_run run[4];
    const char *names[4] = {"LAPACKE dgesvd, netlib", "dgesvd, OpenBLAS", "dsyrk+dsyev, netlib",
                            "dsyrk+dsyev, OpenBLAS"};
    for (int r = 0; r < 4; r++) {
        run[r].what = names[r];
        run[r].how = r < 2 ? SKC_PEER_SVD : SKC_PEER_NORMAL;
        run[r].g = run[r].i = 1e9;
    }
    run[0].lib = run[2].lib = &sys;
    run[1].lib = run[3].lib = have_ob ? &ob : NULL;
    for (int rep = 0; rep < REPS; rep++)
        for (int r = 0; r < 4; r++) {
            if (!run[r].lib)
                continue;
            peer_lib = run[r].lib;
            peer_how = run[r].how;
            run[r].g = best_of(run[r].g, batch_given(&accepted, &run[r].given));
            run[r].i = best_of(run[r].i, batch_infer(&run[r].infer, run[r].tree));
        }
    double lp_g = run[0].g, lp_i = run[0].i;
    lp_given = run[0].given;
    lp_infer = run[0].infer;
    memcpy(lp_tree, run[0].tree, sizeof lp_tree);
    peer_lib = &sys;
    peer_how = SKC_PEER_SVD;
    /* every pair's plain residual rms, from skelcal's accumulators (cal holds
    ** the last in-memory INFER run: the same frames, all pairs) */
    for (int k = 0; k < m * (m - 1) / 2; k++) {
        struct skc_joint jt;
        if (skc_joint_solve(&cal.pair[k], &jt) != SKC_OK)
            die("joint solve");
        sk_rms[k] = jt.type == SKC_JOINT_UNDETERMINED ? (double)INFINITY : jt.rms_m;
    }
    static struct answer lg, li, ng, ni, eg, ei;
    answer_of_pairs(&lg, given_parent, &lp_given);
    answer_of_pairs(&li, sk_i.parent, &lp_infer);
    batch_all(&every_row, &lp_every);
    answer_of_pairs(&eg, given_parent, &lp_every);
    answer_of_pairs(&ei, sk_i.parent, &lp_every);

    struct numpy_run np;
    run_numpy(script, &np);
    if (np.ran) {
        answer_of_pairs(&ng, given_parent, &np_given);
        answer_of_pairs(&ni, sk_i.parent, &np_infer);
    }

    printf("%-52s %14s %14s\n", "", "given", "inferred");
    printf("%-52s %14s %14s\n", "", "14 joints", "105 pairs+MST");
    printf("skelcal (streaming: O(1) per frame, no frame kept)\n");
    row_ms("CSV bytes -> skc_stream -> calibrator", st_g, st_i);
    row_ms("  + skc_calib_solve", st_g + so_g, st_i + so_i);
    row_ms("samples in memory: validate + accumulate + solve", mv_g + so_g, mv_i + so_i);
    row_ms("the take's own solves, every 1 s (in the CSV rows)", me_g - mv_g, me_i - mv_i);
    row_ms("poses in memory: accumulate + solve (the method)", ac_g + so_g, ac_i + so_i);
    row_ms("skc_calib_solve alone (what each answer costs)", so_g, so_i);
    printf("skelcal per sample and per byte (%llu samples, %.1f MB)\n",
           (unsigned long long)samples, (double)csv_len / 1e6);
    printf("  %-50s %11.1f ns %11.1f ns\n", "validation / sample (in memory, minus the method)",
           1e9 * (mv_g - ac_g) / (double)samples, 1e9 * (mv_i - ac_i) / (double)samples);
    printf("  %-50s %9.1f MB/s %9.1f MB/s\n", "CSV bytes -> answer, throughput",
           (double)csv_len / 1e6 / (st_g + so_g), (double)csv_len / 1e6 / (st_i + so_i));
    printf("  %-50s %11.3f ms %9.1f MB/s\n", "CSV bytes -> samples: the reader alone", 1e3 * rd,
           (double)csv_len / 1e6 / rd);
    row_ms("  bytes -> frames in (stream minus in memory)", st_g - me_g, st_i - me_i);
    {
        /* the calibrator's per-sample work (validation and the rest of
        ** skc_calib_add_frame beside the method) at its goal instead */
        double at40 = 40e-9 * (double)samples;
        row_ms("CSV bytes -> answer, per-sample work at 40 ns",
               st_g + so_g - (mv_g - ac_g) + at40, st_i + so_i - (mv_i - ac_i) + at40);
    }
    printf("peers: per pair stack Q, d, solve, pinv, residual (+ Prim), poses in memory\n"
           "  (dsyrk+dsyev: Q^T Q by dsyrk, Q^T d by dgemv, eigen-decomposition by dsyev)\n");
    for (int r = 0; r < 4; r++) {
        if (!run[r].lib) {
            printf("  %-50s not run (no OpenBLAS)\n", run[r].what);
            continue;
        }
        row_ms(run[r].what, run[r].g, run[r].i);
    }
    printf("peer: the paper's batch method, NumPy %s\n",
           np.ran ? "(" PY ", tools/bench/paper_numpy.py)" : "");
    if (np.ran) {
        row_ms("compute: stack + numpy.linalg.svd + residual (+ MST)", np.given_s, np.infer_s);
        row_ms("CSV parse (once, both modes)", np.parse_s, (double)NAN);
        row_ms("interpreter start + import numpy", np.wall_s - np.body_s + np.import_s,
               (double)NAN);
        row_ms("  of which import numpy", np.import_s, (double)NAN);
    } else {
        printf("numpy: %s\n", np.why);
    }
    printf("ratios (peer / skelcal, same work)\n");
    row_x("LAPACKE / skelcal, poses in memory: the method", lp_g / (ac_g + so_g),
          lp_i / (ac_i + so_i));
    row_x("LAPACKE / skelcal validate + accumulate + solve", lp_g / (mv_g + so_g),
          lp_i / (mv_i + so_i));
    row_x("LAPACKE / skelcal from CSV bytes (parse included)", lp_g / (st_g + so_g),
          lp_i / (st_i + so_i));
    row_x("LAPACKE / skc_calib_solve alone (per answer)", lp_g / so_g, lp_i / so_i);
    for (int r = 1; r < 4; r++) {
        if (!run[r].lib)
            continue;
        char what[96];
        snprintf(what, sizeof what, "%s / skelcal, the method", run[r].what);
        row_x(what, run[r].g / (ac_g + so_g), run[r].i / (ac_i + so_i));
        snprintf(what, sizeof what, "%s / skelcal from CSV", run[r].what);
        row_x(what, run[r].g / (st_g + so_g), run[r].i / (st_i + so_i));
    }
    if (np.ran) {
        row_x("NumPy compute / skelcal, poses in memory: method", np.given_s / (ac_g + so_g),
              np.infer_s / (ac_i + so_i));
        row_x("NumPy compute / skelcal validate + acc. + solve", np.given_s / (mv_g + so_g),
              np.infer_s / (mv_i + so_i));
        row_x("NumPy parse + compute / skelcal from CSV bytes", (np.parse_s + np.given_s) /
                                                                    (st_g + so_g),
              (np.parse_s + np.infer_s) / (st_i + so_i));
        row_x("NumPy compute / LAPACKE solve", np.given_s / lp_g, np.infer_s / lp_i);
    }
    {
        double val = 1e9 * (mv_g - ac_g) / (double)samples, csv = st_g + so_g;
        printf("against the targets (given hierarchy)\n");
        printf("  %-50s %11.1f ns %14s  %s\n", "validation per sample", val, "<= 40 ns",
               val <= 40.0 ? "met" : "NOT met");
        printf("  %-50s %11.1f ms %14s  %s\n", "CSV bytes -> answer", 1e3 * csv, "<= 35 ms",
               csv <= 0.035 ? "met" : "NOT met");
        if (run[1].lib)
            printf("  %-50s %11.1f ms %14s  %s\n", "  vs dgesvd on OpenBLAS from poses in memory",
                   1e3 * run[1].g, "slower", run[1].g > csv ? "met" : "NOT met");
    }
    printf("agreement (largest difference, every joint, both frames)\n");
    row_diff("centres: skelcal vs LAPACKE", &sk_g, &lg, &sk_i, &li);
    for (int r = 1; r < 4; r++) {
        if (!run[r].lib)
            continue;
        static struct answer pg, pi;
        char what[96];
        answer_of_pairs(&pg, given_parent, &run[r].given);
        answer_of_pairs(&pi, sk_i.parent, &run[r].infer);
        snprintf(what, sizeof what, "centres: skelcal vs %s", run[r].what);
        row_diff(what, &sk_g, &pg, &sk_i, &pi);
    }
    if (np.ran) {
        row_diff("centres: skelcal vs NumPy", &sk_g, &ng, &sk_i, &ni);
        row_diff("centres: LAPACKE vs NumPy", &lg, &ng, &li, &ni);
        printf("  NumPy fits every CSV row; skelcal and the LAPACKE peer the %llu rows fewer\n"
               "  that skelcal's validation accepted. LAPACKE on every row:\n",
               (unsigned long long)rejected);
        row_diff("centres: LAPACKE (every row) vs NumPy", &eg, &ng, &ei, &ni);
    }
    /* the inferred trees, as edge sets */
    int same_lp = 1, same_np = 1, truth = 1;
    for (int i = 0; i < m; i++) {
        int p = sk_i.parent[i];
        if (p < 0)
            continue;
        same_lp &= lp_tree[i] == p || lp_tree[p] == i;
        same_np &= np_tree[i] == p || np_tree[p] == i;
        truth &= given_parent[i] == p || given_parent[p] == i;
    }
    int lp_truth = 1, np_truth = 1;
    for (int i = 0; i < m; i++) {
        int p = given_parent[i];
        if (p < 0)
            continue;
        lp_truth &= lp_tree[i] == p || lp_tree[p] == i;
        np_truth &= np_tree[i] == p || np_tree[p] == i;
    }
#if defined(SKC_TREE_EVIDENCE) && SKC_TREE_EVIDENCE
    const char *rule = "motion-weighted evidence, sensor floors";
#else
    const char *rule = "plain MST over the pair rms";
#endif
    printf("  inferred tree: skelcal's (%s) = the simulator's: %s\n", rule, truth ? "yes" : "NO");
    printf("  inferred tree: LAPACKE's (the paper's plain MST) = the simulator's: %s; = skelcal's: "
           "%s\n",
           lp_truth ? "yes" : "NO", same_lp ? "yes" : "NO");
    if (np.ran)
        printf("  inferred tree: NumPy's (the paper's plain MST) = the simulator's: %s; = "
               "skelcal's: %s\n",
               np_truth ? "yes" : "NO", same_np ? "yes" : "NO");
    double w_lp = 0.0, w_np = 0.0;
    for (int j = 0; j < m; j++)
        for (int i = 0; i < j; i++) {
            int k = skc_calib_pair_index(i, j);
            if (isfinite(sk_rms[k]) && lp_infer.have[k])
                w_lp = fmax(w_lp, fabs(sk_rms[k] - lp_infer.rms[k]));
            if (np.ran && np_infer.have[k] && lp_every.have[k])
                w_np = fmax(w_np, fabs(lp_every.rms[k] - np_infer.rms[k]));
        }
    printf("  %-50s %12.2e m\n", "plain pair rms (all 105): skelcal vs LAPACKE", w_lp);
    if (np.ran)
        printf("  %-50s %12.2e m\n", "plain pair rms (all 105): LAPACKE (every row) vs NumPy",
               w_np);
    free(csv_bytes);
    skc_sim_close(&sim);
    return 0;
}
