/*
** bench_accuracy: skelcal's accuracy beside the paper's (O'Brien et al.,
** GI 2000; docs/method.md "Paper's figures"), produced by
** the whole chain
**
**     skelcal-sim -> PREFIX.csv -> skelcal-rig -> pty -> skelcald -> report
**
** and compared with the simulator's ground truth (PREFIX.truth.json), or for
** tests/data/real with the third-party answers in reference.json. Every take
** is also solved offline (skelcal-solve on the same CSV), so the table shows
** what the wire costs. The hierarchy rules are also compared in process on
** harder takes (tools/accuracy/hier.c). tools/accuracy/ACCURACY.md says what each row
** means and holds the numbers measured.
**
**   build/bench/accuracy [--bin DIR] [--data DIR] [--seeds N] [--keep] [--strict]
**                        [--only SECTIONS] [--hier-seeds A-B]
**
** --bin: the programs (default $BIN or bin); --data: the test data (default
** $SKC_DATA or tests/data); --seeds: human takes per motion (default 6);
** --keep: keep the work directory; --strict: exit 2 when an aim is missed;
** --only: some of exact,linkage,human,slipwatch,hierarchy,real; --hier-seeds:
** the seeds of the in-process hierarchy study (default 1-20).
** Exit 0 (aims are reported, not asserted), 1 when a program failed.
*/
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE
#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cmp.h"
#include "hier.h"
#include "json.h"
#include "run.h"
#include "skelcal/tree.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MM(x) (1e3 * (x))
#define DNAN ((double)NAN)

static const char *bin_dir = "bin", *data_dir = "tests/data";
static char work[1024];
static int keep, strict, failures, misses;
static int hier_from = 1, hier_to = 20;    /* seeds of the in-process hierarchy study */
static const char *only;                   /* sections to run, comma-separated */

static int wanted(const char *section_name)
{
    if (!only)
        return 1;
    char list[256];
    snprintf(list, sizeof list, ",%s,", only);
    char probe[64];
    snprintf(probe, sizeof probe, ",%s,", section_name);
    return strstr(list, probe) != NULL;
}
static double t_start;

/* ---- small helpers ------------------------------------------------------- */

static void die(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("bench_accuracy: ", stderr);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(1);
}

static void problem(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("  FAILED: ", stdout);
    vprintf(fmt, ap);
    va_end(ap);
    fputc('\n', stdout);
    fflush(stdout);
    failures++;
}

static int rm_one(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb;
    (void)flag;
    (void)ftw;
    return remove(path);
}

static void cleanup(void)
{
    if (!work[0])
        return;
    if (keep)
        printf("work directory kept: %s\n", work);
    else
        nftw(work, rm_one, 16, FTW_DEPTH | FTW_PHYS);
}

/* path = work/name */
static const char *wpath(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", work, name);
    return buf;
}

/* Run a program of bin_dir with the NULL-terminated args; logs work/STEM.{out,err}. */
static int run_argv(const char *prog, const char *log_stem, double timeout_s,
                    const char *const *args)
{
    char path[4200], out[4200], err[4200], why[512] = "";
    char *argv[64];
    int n = 0;
    snprintf(path, sizeof path, "%s/%s", bin_dir, prog);
    argv[n++] = path;
    for (int i = 0; args[i] && n < 63; i++)
        argv[n++] = (char *)args[i];
    argv[n] = NULL;
    snprintf(out, sizeof out, "%s/%s.out", work, log_stem);
    snprintf(err, sizeof err, "%s/%s.err", work, log_stem);
    int st = skc_accuracy_run(argv, out, err, timeout_s, why, sizeof why);
    if (st != 0)
        problem("%s exit %d %s(see %s)", prog, st, why, err);
    return st;
}

/* The same with the args listed, NULL last. */
static int run_prog(const char *prog, const char *log_stem, double timeout_s, ...)
{
    const char *args[64];
    int n = 0;
    va_list ap;
    va_start(ap, timeout_s);
    const char *a;
    while (n < 63 && (a = va_arg(ap, const char *)) != NULL)
        args[n++] = a;
    va_end(ap);
    args[n] = NULL;
    return run_argv(prog, log_stem, timeout_s, args);
}

/* Sensor names of a pose CSV in order of first appearance, comma-joined. */
static int csv_sensors(const char *csv, char *out, size_t n)
{
    FILE *f = fopen(csv, "r");
    if (!f)
        return -1;
    char line[1024];
    int header = 0, count = 0;
    out[0] = '\0';
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#')
            continue;
        if (!header) {
            header = 1;
            continue;
        }
        char *c1 = strchr(line, ','), *c2 = c1 ? strchr(c1 + 1, ',') : NULL;
        if (!c2)
            continue;
        *c2 = '\0';
        const char *name = c1 + 1;
        /* known already? */
        char probe[256];
        snprintf(probe, sizeof probe, ",%s,", name);
        char have[4096];
        snprintf(have, sizeof have, ",%s,", out);
        if (strstr(have, probe))
            continue;
        size_t len = strlen(out);
        if (len + strlen(name) + 2 >= n)
            break;
        snprintf(out + len, n - len, "%s%s", len ? "," : "", name);
        count++;
    }
    fclose(f);
    return count;
}

static struct skc_accuracy_json *load(const char *path)
{
    char err[512];
    struct skc_accuracy_json *j = skc_accuracy_json_load(path, err, sizeof err);
    if (!j)
        problem("%s", err);
    return j;
}

static double dist3(const double *a, const double *b)
{
    double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return sqrt(x * x + y * y + z * z);
}

/* ---- one simulated take through the chain and offline ------------------- */

struct take {
    const char *model, *motion, *preset;
    int hinges;
    int seed;
    const char *tracker;
    double scale_in;
    const char *const *only_limbs;
    int slip_watch; /* 1: the daemon as it starts by default; 0: --no-slip */
};

/* The daemon without slip detection: see ACCURACY.md ("slip watch") */
static const char *const no_slip[] = {"--no-slip", NULL};
/* With it (its default), solving about once a second of take as it would
** live: the rig at 10x the take's 120 Hz, a solve every 0.1 s */
#define SLIP_RIG_HZ 1200.0
static const char *const slip_cadence[] = {"--solve-interval", "0.1", NULL};

struct row {
    const char *label;
    int takes, hier_ok[2];               /* [0] chain, [1] offline */
    double centre_max[2], limb_max[2], limb_sum[2];
    int limb_n[2], limb_missing[2];
    double arm_sum[2];                   /* upper arms: shoulder to elbow */
    int arm_n[2];
    int hinges, hinges_typed[2];
    long slips;
    double wall_s, chain_s;
    char worst[2][160], cworst[2][64], wrong[2][600];
};

static void row_add(struct row *r, int which, const struct skc_accuracy_cmp *c)
{
    r->hier_ok[which] += c->hierarchy_ok;
    if (c->centre_max_m > r->centre_max[which]) {
        r->centre_max[which] = c->centre_max_m;
        snprintf(r->cworst[which], sizeof r->cworst[which], "%s", c->centre_worst);
    }
    if (c->limb_max_m >= r->limb_max[which]) {
        r->limb_max[which] = c->limb_max_m;
        snprintf(r->worst[which], sizeof r->worst[which], "%s", c->limb_worst);
    }
    r->limb_sum[which] += c->limb_sum_m;
    r->limb_n[which] += c->limb_n;
    r->limb_missing[which] += c->limbs_truth - c->limb_n;
    for (int k = 0; k < c->limbs_truth; k++) {
        const struct skc_accuracy_limb *L = &c->limb[k];
        if (isfinite(L->err_m) && (strncmp(L->name, "l_upperarm:", 11) == 0 ||
                                   strncmp(L->name, "r_upperarm:", 11) == 0)) {
            r->arm_sum[which] += L->err_m;
            r->arm_n[which]++;
        }
    }
    if (which == 0) {
        r->hinges += c->hinges;
        r->slips += c->slips > 0 ? c->slips : 0;
    }
    r->hinges_typed[which] += c->hinges_typed;
    if (!c->hierarchy_ok) {
        size_t len = strlen(r->wrong[which]);
        snprintf(r->wrong[which] + len, sizeof r->wrong[which] - len, "%s[%s]", len ? " " : "",
                 c->wrong);
    }
}

static int run_take(struct row *r, const struct take *tk, const char *const *extra)
{
    char tag[160], prefix[1200], csv[1300], truth_p[1300], rep_d[1300], rep_s[1300], seed[32];
    snprintf(tag, sizeof tag, "%s_%s_%s%s%s_%d", tk->model, tk->motion, tk->preset,
             tk->hinges ? "_h" : "", tk->slip_watch ? "_slipwatch" : "", tk->seed);
    for (char *p = tag; *p; p++)
        if (*p == '/' || *p == ',')
            *p = '_';
    wpath(prefix, sizeof prefix, tag);
    snprintf(csv, sizeof csv, "%s.csv", prefix);
    snprintf(truth_p, sizeof truth_p, "%s.truth.json", prefix);
    snprintf(rep_d, sizeof rep_d, "%s.daemon.json", prefix);
    snprintf(rep_s, sizeof rep_s, "%s.solve.json", prefix);
    snprintf(seed, sizeof seed, "%d", tk->seed);
    double t0 = skc_accuracy_now();
    const char *sargv[40];
    int n = 0;
    sargv[n++] = "--model";
    sargv[n++] = tk->model;
    sargv[n++] = "--motion";
    sargv[n++] = tk->motion;
    sargv[n++] = "--preset";
    sargv[n++] = tk->preset;
    sargv[n++] = "--seed";
    sargv[n++] = seed;
    if (!tk->hinges && !strcmp(tk->model, "human"))
        sargv[n++] = "--no-hinges";
    for (int i = 0; extra && extra[i] && n < 36; i++)
        sargv[n++] = extra[i];
    sargv[n++] = "--out";
    sargv[n++] = prefix;
    sargv[n] = NULL;
    char log[200];
    snprintf(log, sizeof log, "%s.sim", tag);
    if (run_argv("skelcal-sim", log, 300.0, sargv) != 0)
        return -1;
    struct skc_accuracy_json *truth = load(truth_p);
    if (!truth)
        return -1;
    /* sensors in CSV order, the truth's root */
    char sensors[2048] = "";
    const struct skc_accuracy_json *names = skc_accuracy_json_get(truth, "sensors");
    for (const struct skc_accuracy_json *s = names ? names->child : NULL; s; s = s->next) {
        size_t len = strlen(sensors);
        snprintf(sensors + len, sizeof sensors - len, "%s%s", len ? "," : "", skc_accuracy_json_str(s));
    }
    const char *root = skc_accuracy_json_str(skc_accuracy_json_get(truth, "root"));
    if (!root || !sensors[0]) {
        problem("%s: truth without sensors / root", truth_p);
        skc_accuracy_json_free(truth);
        return -1;
    }
    /* the chain */
    struct skc_accuracy_chain ch = {bin_dir, work, tag, tk->tracker, csv, sensors, root, NULL,
                               tk->scale_in, rep_d, 600.0, tk->slip_watch ? slip_cadence : no_slip,
                               tk->slip_watch ? SLIP_RIG_HZ : 0.0};
    struct skc_accuracy_chain_result cr;
    char why[600];
    int chain_ok = skc_accuracy_chain_run(&ch, &cr, why, sizeof why) == 0;
    if (!chain_ok) {
        /* once more: a program being rebuilt underneath cannot be started */
        printf("  %s: %s; once more\n", tag, why);
        chain_ok = skc_accuracy_chain_run(&ch, &cr, why, sizeof why) == 0;
    }
    if (!chain_ok)
        problem("%s: %s", tag, why);
    /* offline */
    snprintf(log, sizeof log, "%s.solve", tag);
    int solve_ok = run_prog("skelcal-solve", log, 300.0, "--quiet", "--root", root, "--report",
                            rep_s, csv, NULL) == 0;
    struct skc_accuracy_cmp c[2];
    const char *reps[2] = {rep_d, rep_s};
    int ok[2] = {chain_ok, solve_ok};
    for (int w = 0; w < 2; w++) {
        if (!ok[w])
            continue;
        struct skc_accuracy_json *rep = load(reps[w]);
        char err[300];
        if (!rep || skc_accuracy_compare(rep, truth, tk->only_limbs, &c[w], err, sizeof err) != 0) {
            if (rep)
                problem("%s: %s", reps[w], err);
            ok[w] = 0;
        } else {
            row_add(r, w, &c[w]);
        }
        skc_accuracy_json_free(rep);
    }
    skc_accuracy_json_free(truth);
    r->takes++;
    r->chain_s += cr.wall_s;
    r->wall_s += skc_accuracy_now() - t0;
    printf("  %-34s chain %5.1f s %6ld frames: hierarchy %s, centre max %7.3f mm, limbs max "
           "%7.3f mm | offline: %s, %7.3f mm%s\n",
           tag, cr.wall_s, cr.frames, ok[0] ? (c[0].hierarchy_ok ? "right" : "WRONG") : "-",
           ok[0] ? MM(c[0].centre_max_m) : DNAN, ok[0] ? MM(c[0].limb_max_m) : DNAN,
           ok[1] ? (c[1].hierarchy_ok ? "right" : "WRONG") : "-", ok[1] ? MM(c[1].limb_max_m) : DNAN,
           ok[0] && c[0].slips > 0 ? " (slips reported)" : "");
    if (ok[0] && !c[0].hierarchy_ok)
        printf("      chain hierarchy: %s\n", c[0].wrong);
    fflush(stdout);
    if (!keep) {
        remove(csv);
        char p[1300];
        snprintf(p, sizeof p, "%s.tty", prefix);
        remove(p);
    }
    return ok[0] && ok[1] ? 0 : -1;
}

/* ---- the final table ----------------------------------------------------- */

struct line {
    char measure[240], paper[40], aim[40], chain[48], offline[48], verdict[8];
};
static struct line table[64];
static int n_table;

static void add_line(const char *measure, const char *paper, const char *aim, int met,
                     const char *fmt_chain, double v_chain, const char *fmt_off, double v_off)
{
    if (n_table >= 64)
        return;
    struct line *l = &table[n_table++];
    snprintf(l->measure, sizeof l->measure, "%s", measure);
    snprintf(l->paper, sizeof l->paper, "%s", paper);
    snprintf(l->aim, sizeof l->aim, "%s", aim);
    if (fmt_chain)
        snprintf(l->chain, sizeof l->chain, fmt_chain, v_chain);
    else
        snprintf(l->chain, sizeof l->chain, "-");
    if (fmt_off)
        snprintf(l->offline, sizeof l->offline, fmt_off, v_off);
    else
        snprintf(l->offline, sizeof l->offline, "-");
    snprintf(l->verdict, sizeof l->verdict, "%s", met < 0 ? "" : met ? "ok" : "MISS");
    misses += met == 0;
}

/* "k/n" lines */
static void add_rate(const char *measure, const char *paper, const char *aim, int k0, int k1,
                     int n, int need_all)
{
    char a[48], b[48];
    snprintf(a, sizeof a, "%d/%d", k0, n);
    snprintf(b, sizeof b, "%d/%d", k1, n);
    if (n_table >= 64)
        return;
    struct line *l = &table[n_table++];
    snprintf(l->measure, sizeof l->measure, "%s", measure);
    snprintf(l->paper, sizeof l->paper, "%s", paper);
    snprintf(l->aim, sizeof l->aim, "%s", aim);
    snprintf(l->chain, sizeof l->chain, "%s", a);
    snprintf(l->offline, sizeof l->offline, "%s", b);
    int met = need_all < 0 ? -1 : k0 == n;
    snprintf(l->verdict, sizeof l->verdict, "%s", met < 0 ? "" : met ? "ok" : "MISS");
    misses += met == 0;
}

static void add_note(const char *text)
{
    if (n_table >= 64)
        return;
    struct line *l = &table[n_table++];
    memset(l, 0, sizeof *l);
    snprintf(l->measure, sizeof l->measure, "%s", text);
}

static void print_table(void)
{
    printf("\n%-52s %-18s %-12s %-20s %-20s %s\n", "measure", "paper", "aim",
           "chain (rig>daemon)", "offline (CSV>solve)", "");
    for (int i = 0; i < 116; i++)
        putchar('-');
    putchar('\n');
    for (int i = 0; i < n_table; i++) {
        const struct line *l = &table[i];
        if (!l->paper[0] && !l->aim[0] && !l->chain[0])
            printf("%s\n", l->measure);
        else
            printf("  %-50s %-18s %-12s %-20s %-20s %s\n", l->measure, l->paper, l->aim, l->chain,
                   l->offline, l->verdict);
    }
}

/* ---- sections ------------------------------------------------------------- */

static void section(const char *title)
{
    printf("\n== %s  (%.0f s so far)\n", title, skc_accuracy_now() - t_start);
    fflush(stdout);
}

static void exact_rows(void)
{
    section("exact rigid simulation: human, 15 segments, every joint a 3-DOF ball (48 DOF)");
    struct row r;
    memset(&r, 0, sizeof r);
    r.label = "exact";
    static const char *const motions[] = {"exercise", "walk"};
    for (int m = 0; m < 2; m++) {
        struct take tk = {"human", motions[m], "exact", 0, 1, "liberty", 0.0, NULL, 0};
        run_take(&r, &tk, NULL);
    }
    add_note("exact rigid human (exercise + walk, seed 1), Liberty float32 on the wire");
    add_line("  max centre error (m)", "-", "~1e-9", r.centre_max[1] < 1e-8,
             "%.2e", r.centre_max[0], "%.2e", r.centre_max[1]);
    add_line("  max limb-length error (m)", "< 1e-5", "~1e-9", r.limb_max[1] < 1e-8, "%.2e",
             r.limb_max[0], "%.2e", r.limb_max[1]);
    add_rate("  hierarchy right", "right", "every take", r.hier_ok[0], r.hier_ok[1], r.takes, 1);
}

static void linkage_rows(void)
{
    section("the paper's wooden linkage, magnetic-level noise (--preset fob), six sets");
    static const char *const table1[] = {"torso:head-l_upperarm", "torso:head-r_upperarm",
                                         "torso:l_upperarm-r_upperarm",
                                         "l_upperarm:l_upperarm-l_lowerarm",
                                         "r_upperarm:r_upperarm-r_lowerarm", NULL};
    struct row r;
    memset(&r, 0, sizeof r);
    r.label = "linkage";
    for (int s = 1; s <= 6; s++) {
        struct take tk = {"linkage", "exercise", "fob", 0, s, "fob", 72.0, table1, 0};
        run_take(&r, &tk, NULL);
    }
    add_note("linkage, fob preset (1.8 mm, 0.5 deg, 14 bit), 6 sets, Flock of Birds 72 in");
    add_line("  max limb-length error, Table 1 limbs (cm)", "1.1", "< 0.5",
             MM(r.limb_max[0]) < 5.0, "%.3f", MM(r.limb_max[0]) / 10, "%.3f",
             MM(r.limb_max[1]) / 10);
    add_line("  mean limb-length error, Table 1 limbs (cm)", "-", "-", -1, "%.3f",
             MM(r.limb_sum[0] / (r.limb_n[0] ? r.limb_n[0] : 1)) / 10, "%.3f",
             MM(r.limb_sum[1] / (r.limb_n[1] ? r.limb_n[1] : 1)) / 10);
    add_rate("  hierarchy right", "6/6", "6/6", r.hier_ok[0], r.hier_ok[1], r.takes, 1);
    printf("  worst limb (chain): %s\n", r.worst[0]);
}

static void human_rows(int seeds)
{
    static const char *const motions[] = {"exercise", "walk"};
    for (int h = 0; h < 2; h++) {
        for (int m = 0; m < 2; m++) {
            char title[200];
            snprintf(title, sizeof title,
                     "human %s, --preset suit (fob noise + 3 mm skin motion + pelvis sensor "
                     "loose by 15 mm)%s",
                     motions[m], h ? ", elbows and knees hinges" : ", every joint a ball");
            section(title);
            struct row r;
            memset(&r, 0, sizeof r);
            r.label = motions[m];
            int n = h ? (seeds + 1) / 2 : seeds;
            for (int s = 1; s <= n; s++) {
                struct take tk = {"human", motions[m], "suit", h, s, "liberty", 0.0, NULL, 0};
                run_take(&r, &tk, NULL);
            }
            char note[200], meas[240];
            snprintf(note, sizeof note, "human %s, suit preset, %d seeds, %s, Liberty", motions[m],
                     n, h ? "hinged elbows/knees" : "ball joints");
            add_note(note);
            if (!h) {
                double mean0 = r.limb_n[0] ? r.limb_sum[0] / r.limb_n[0] : DNAN;
                double mean1 = r.limb_n[1] ? r.limb_sum[1] / r.limb_n[1] : DNAN;
                add_line("  mean limb-length error (cm)", "< 1", "< 1", MM(mean0) < 10.0, "%.3f",
                         MM(mean0) / 10, "%.3f", MM(mean1) / 10);
                add_line("  mean upper-arm length error (cm)", "1.4 / 2.2", "< 1",
                         MM(r.arm_sum[0] / (r.arm_n[0] ? r.arm_n[0] : 1)) < 10.0, "%.3f",
                         MM(r.arm_sum[0] / (r.arm_n[0] ? r.arm_n[0] : 1)) / 10, "%.3f",
                         MM(r.arm_sum[1] / (r.arm_n[1] ? r.arm_n[1] : 1)) / 10);
                snprintf(meas, sizeof meas, "  max limb-length error (cm) [%s]", r.worst[0]);
                add_line(meas, "-", "-", -1, "%.3f", MM(r.limb_max[0]) / 10, "%.3f",
                         MM(r.limb_max[1]) / 10);
                snprintf(meas, sizeof meas, "  max joint-centre error (cm) [joint of %s]",
                         r.cworst[0]);
                add_line(meas, "-", "-", -1, "%.3f", MM(r.centre_max[0]) / 10, "%.3f",
                         MM(r.centre_max[1]) / 10);
            } else {
                char a[48], b[48];
                snprintf(a, sizeof a, "%d/%d", r.hinges_typed[0], r.hinges);
                snprintf(b, sizeof b, "%d/%d", r.hinges_typed[1], r.hinges);
                add_line("  hinges reported as hinges", "-", "all", r.hinges_typed[0] == r.hinges,
                         NULL, 0, NULL, 0);
                snprintf(table[n_table - 1].chain, sizeof table[0].chain, "%s", a);
                snprintf(table[n_table - 1].offline, sizeof table[0].offline, "%s", b);
                add_line("  max centre error (ball; hinge: from the axis) (cm)", "-", "-", -1,
                         "%.3f", MM(r.centre_max[0]) / 10, "%.3f", MM(r.centre_max[1]) / 10);
            }
            const char *paper = m == 0 ? "5/5 (all)" : "2/5";
            add_rate("  hierarchy right", paper, "every take", r.hier_ok[0], r.hier_ok[1],
                     r.takes, 1);
            if (r.slips > 0) {
                char s[80];
                snprintf(s, sizeof s, "  (the daemon reported %ld slip event(s) in these takes)",
                         r.slips);
                add_note(s);
            }
            if (r.wrong[0][0])
                printf("  chain, wrong hierarchies: %s\n", r.wrong[0]);
        }
    }
}

/* The daemon as it starts by default: slip detection on. */
static void slip_watch_rows(int seeds)
{
    static const char *const motions[] = {"exercise", "walk"};
    for (int m = 0; m < 2; m++) {
        char title[200];
        snprintf(title, sizeof title,
                 "human %s, suit preset, every joint a ball, skelcald with its slip watch on "
                 "(its default), solving once a second of take (rig at 10x real time)",
                 motions[m]);
        section(title);
        struct row r;
        memset(&r, 0, sizeof r);
        r.label = motions[m];
        int n = (seeds + 1) / 2;
        for (int s = 1; s <= n; s++) {
            struct take tk = {"human", motions[m], "suit", 0, s, "liberty", 0.0, NULL, 1};
            run_take(&r, &tk, NULL);
        }
        char note[200];
        snprintf(note, sizeof note,
                 "human %s, suit, %d seeds, skelcald default (slip watch on; no sensor slips)",
                 motions[m], n);
        add_note(note);
        add_rate("  hierarchy right", m == 0 ? "5/5 (all)" : "2/5", "every take", r.hier_ok[0],
                 r.hier_ok[1], r.takes, 1);
        add_line("  slip events reported (none happened)", "-", "0", r.slips == 0, "%.0f",
                 (double)r.slips, NULL, 0);
        double mean0 = r.limb_n[0] ? r.limb_sum[0] / r.limb_n[0] : DNAN;
        double mean1 = r.limb_n[1] ? r.limb_sum[1] / r.limb_n[1] : DNAN;
        add_line("  mean limb-length error, limbs found (cm)", "< 1", "< 1", MM(mean0) < 10.0,
                 "%.3f", MM(mean0) / 10, "%.3f", MM(mean1) / 10);
    }
}

/* In process: the plain and the robust hierarchy rule on harder takes. */
static void hierarchy_rows(void)
{
    section("hierarchy rules, in process (sim -> calibrator sums; not the chain): plain MST "
            "vs motion-weighted evidence + sensor floors");
    /* the simulator's --model, --motion, --preset and, when not NULL, --loose */
    struct cond {
        const char *label, *model, *motion, *preset, *loose;
    };
    static const struct cond conds[] = {
        {"exercise, suit (pelvis loose 15 mm)", "human", "exercise", "suit", NULL},
        {"exercise, pelvis loose 45 mm", "human", "exercise", "suit", "pelvis:45"},
        {"exercise, pelvis loose 60 mm", "human", "exercise", "suit", "pelvis:60"},
        {"exercise, pelvis loose 80 mm", "human", "exercise", "suit", "pelvis:80"},
        {"exercise, chest loose 45 mm", "human", "exercise", "suit", "chest:45:l_upperarm"},
        {"walk, suit (pelvis loose 15 mm)", "human", "walk", "suit", NULL},
        {"walk, pelvis loose 60 mm", "human", "walk", "suit", "pelvis:60"},
        {"walk, pelvis loose 70 mm", "human", "walk", "suit", "pelvis:70"},
        {"walk, left thigh loose 45 mm", "human", "walk", "suit", "l_thigh:45:l_shank"},
        {"linkage walk, fob", "linkage", "walk", "fob", NULL},
    };
    printf("  seeds %d-%d (the rule was chosen on seeds 1001-1020 and checked on 2001-2030)\n",
           hier_from, hier_to);
    printf("  %-36s %-14s %-14s  %s\n", "take", "plain wrong", "robust wrong",
           "first plain failure: true edge vs the edge that won (plain rms | motion-weighted)");
    for (size_t c = 0; c < sizeof conds / sizeof conds[0]; c++) {
        int wp = 0, wr = 0, n = 0;
        char why[256] = "";
        double t0 = skc_accuracy_now();
        for (int s = hier_from; s <= hier_to; s++) {
            const struct cond *cd = &conds[c];
            const char *args[16] = {"--model", cd->model, "--motion", cd->motion, "--preset",
                                    cd->preset, "--loose", cd->loose};
            int k = cd->loose ? 8 : 6;
            char seed[16];
            snprintf(seed, sizeof seed, "%d", s);
            args[k++] = "--seed";
            args[k++] = seed;
            struct skc_accuracy_hier h;
            char err[300];
            if (skc_accuracy_hier_take(k, args, &h, err, sizeof err) != 0) {
                problem("%s seed %d: %s", conds[c].label, s, err);
                continue;
            }
            n++;
            wp += h.wrong_plain > 0;
            wr += h.wrong_robust > 0;
            if (h.wrong_plain && !why[0] && h.child[0])
                snprintf(why, sizeof why,
                         "seed %d: %s-%s %.1f vs %s-%s %.1f mm | %.1f vs %.1f mm", s, h.child,
                         h.true_parent, MM(h.plain_true_m), h.child, h.got_parent,
                         MM(h.plain_got_m), MM(h.robust_true_m), MM(h.robust_got_m));
        }
        char a[32], b[32];
        snprintf(a, sizeof a, "%d/%d", wp, n);
        snprintf(b, sizeof b, "%d/%d", wr, n);
        printf("  %-36s %-14s %-14s  %s (%.1f s)\n", conds[c].label, a, b, why,
               skc_accuracy_now() - t0);
        fflush(stdout);
        if (c == 0 || c == 5) {
            char meas[240];
            snprintf(meas, sizeof meas, "  in process, %s: right (plain | robust)", conds[c].label);
            add_line(meas, "-", "-", -1, NULL, 0, NULL, 0);
            snprintf(table[n_table - 1].chain, sizeof table[0].chain, "plain %d/%d", n - wp, n);
            snprintf(table[n_table - 1].offline, sizeof table[0].offline, "robust %d/%d", n - wr, n);
        }
    }

    /* why, over time: the paper's failure (an upper leg under the other) */
    static const char *const ex60[] = {"--model", "human", "--motion", "exercise", "--preset",
                                       "suit", "--loose", "pelvis:60", "--seed", "1"};
    static const char *const wk60[] = {"--model", "human", "--motion", "walk", "--preset",
                                       "suit", "--loose", "pelvis:60", "--seed", "6"};
    char err[300];
    printf("\n  why, over time: exercise, pelvis loose 60 mm, seed 1, the left thigh's true edge "
           "(pelvis) and the one that wins (r_thigh); per 2.5 s: residual rms of the take's fit, "
           "the bin's relative rotation s5/s1, the bin's own best rms (mm)\n");
    if (skc_accuracy_hier_series(10, ex60, "l_thigh", "pelvis", "r_thigh", 2.5, stdout, err,
                            sizeof err) != 0)
        problem("series: %s", err);
    printf("\n  why, over time: walk, pelvis loose 60 mm, seed 6: left thigh, pelvis vs chest, "
           "per 2 s\n");
    if (skc_accuracy_hier_series(10, wk60, "l_thigh", "pelvis", "chest", 2.0, stdout, err,
                            sizeof err) != 0)
        problem("series: %s", err);
}

/* ---- real data ----------------------------------------------------------- */

/* One real CSV through the chain and offline; reports at work/TAG.{daemon,solve}.json. */
static int real_take(const char *file, const char *tracker, double scale, const char *root,
                     const char *hier, struct skc_accuracy_json **rep)
{
    char csv[4200], tag[128], rep_d[1300], rep_s[1300], sensors[2048], hierp[4200];
    snprintf(csv, sizeof csv, "%s/real/%s", data_dir, file);
    snprintf(tag, sizeof tag, "real_%s", file);
    char *dot = strrchr(tag, '.');
    if (dot)
        *dot = '\0';
    snprintf(rep_d, sizeof rep_d, "%s/%s.daemon.json", work, tag);
    snprintf(rep_s, sizeof rep_s, "%s/%s.solve.json", work, tag);
    if (hier)
        snprintf(hierp, sizeof hierp, "%s/real/%s", data_dir, hier);
    rep[0] = rep[1] = NULL;
    if (csv_sensors(csv, sensors, sizeof sensors) <= 0) {
        problem("%s: no sensors (missing data?)", csv);
        return -1;
    }
    struct skc_accuracy_chain ch = {bin_dir, work, tag, tracker, csv, sensors, hier ? NULL : root,
                               hier ? hierp : NULL, scale, rep_d, 300.0, NULL, 0.0};
    struct skc_accuracy_chain_result cr;
    char why[600];
    int chain_ok = skc_accuracy_chain_run(&ch, &cr, why, sizeof why) == 0;
    if (!chain_ok) {
        printf("  %s: %s; once more\n", tag, why);
        chain_ok = skc_accuracy_chain_run(&ch, &cr, why, sizeof why) == 0;
    }
    if (!chain_ok)
        problem("%s: %s", tag, why);
    else
        rep[0] = load(rep_d);
    char log[160];
    snprintf(log, sizeof log, "%s.solve", tag);
    int st = hier ? run_prog("skelcal-solve", log, 120.0, "--quiet", "--hierarchy", hierp,
                             "--report", rep_s, csv, NULL)
                  : run_prog("skelcal-solve", log, 120.0, "--quiet", "--root", root, "--report",
                             rep_s, csv, NULL);
    if (st == 0)
        rep[1] = load(rep_s);
    printf("  %-34s %-8s chain %4.1f s %6ld frames\n", file, tracker, cr.wall_s, cr.frames);
    return rep[0] && rep[1] ? 0 : -1;
}

static const struct skc_accuracy_json *joint_of(const struct skc_accuracy_json *rep, const char *child)
{
    const struct skc_accuracy_json *js = skc_accuracy_json_get(rep, "joints");
    for (const struct skc_accuracy_json *j = js ? js->child : NULL; j; j = j->next) {
        const char *c = skc_accuracy_json_str(skc_accuracy_json_get(j, "child"));
        if (c && !strcmp(c, child))
            return j;
    }
    return NULL;
}

static void real_rows(void)
{
    section("real data (tests/data/real) against their reference answers");
    char refp[4200];
    snprintf(refp, sizeof refp, "%s/real/reference.json", data_dir);
    struct skc_accuracy_json *ref = load(refp);
    if (!ref)
        return;
    struct skc_accuracy_json *rep[2];
    double v[2];

    /* biobuddy hip: the hip centre in the pelvis frame against SCoRE */
    double score[3];
    skc_accuracy_json_vec(skc_accuracy_json_get(skc_accuracy_json_get(ref, "biobuddy_right_hip.csv"),
                                      "centre_in_pelvis_m"), score, 3);
    if (real_take("biobuddy_right_hip.csv", "fastrak", 0.0, NULL, "biobuddy_hip.hier", rep) == 0) {
        for (int w = 0; w < 2; w++) {
            double l[3];
            v[w] = skc_accuracy_json_vec(skc_accuracy_json_get(joint_of(rep[w], "r_thigh"), "c_parent_m"), l, 3)
                       ? dist3(l, score) : DNAN;
        }
        add_note("real data (chain: Fastrak binary / Liberty float32; offline: the CSV)");
        add_line("  biobuddy hip centre from SCoRE (mm)", "-", "< 5",
                 MM(v[0]) < 5.0 && MM(v[1]) < 5.0,
                 "%.2f", MM(v[0]), "%.2f", MM(v[1]));
    }
    for (int w = 0; w < 2; w++)
        skc_accuracy_json_free(rep[w]);

    /* biobuddy knee: a hinge, the epicondyle midpoint near its axis */
    double epi[3];
    skc_accuracy_json_vec(skc_accuracy_json_get(skc_accuracy_json_get(ref, "biobuddy_right_knee.csv"),
                                      "epicondyle_midpoint_in_r_thigh_m"), epi, 3);
    if (real_take("biobuddy_right_knee.csv", "fastrak", 0.0, NULL, "biobuddy_hip.hier", rep) == 0) {
        int hinge[2];
        double placed[2];
        for (int w = 0; w < 2; w++) {
            const struct skc_accuracy_json *j = joint_of(rep[w], "r_shank");
            double l[3], a[3];
            const char *type = skc_accuracy_json_str(skc_accuracy_json_get(j, "type"));
            hinge[w] = type && !strcmp(type, "hinge");
            v[w] = DNAN;
            if (skc_accuracy_json_vec(skc_accuracy_json_get(j, "c_parent_m"), l, 3) &&
                skc_accuracy_json_vec(skc_accuracy_json_get(j, "axis_parent"), a, 3)) {
                double u[3] = {epi[0] - l[0], epi[1] - l[1], epi[2] - l[2]};
                double t = u[0] * a[0] + u[1] * a[1] + u[2] * a[2];
                double off[3] = {u[0] - t * a[0], u[1] - t * a[1], u[2] - t * a[2]};
                double z[3] = {0, 0, 0};
                v[w] = dist3(off, z);
            }
            /* the centre the report places on that axis (method.md "Placing a
            ** hinge centre on its axis") */
            placed[w] = skc_accuracy_json_vec(skc_accuracy_json_get(j, "c_parent_m"), l, 3)
                            ? dist3(l, epi)
                            : DNAN;
        }
        add_line("  biobuddy knee: a hinge; epicondyles from its axis (mm)", "-", "hinge, < 20",
                 hinge[0] && hinge[1] && MM(v[0]) < 20.0 && MM(v[1]) < 20.0, "%.2f", MM(v[0]), "%.2f",
                 MM(v[1]));
        add_line("  biobuddy knee: epicondyles from its placed centre (mm)", "-", "< 20",
                 MM(placed[0]) < 20.0 && MM(placed[1]) < 20.0, "%.2f", MM(placed[0]), "%.2f",
                 MM(placed[1]));
    }
    for (int w = 0; w < 2; w++)
        skc_accuracy_json_free(rep[w]);

    /* ktk walk: hierarchy and knees against Vicon Nexus */
    const struct skc_accuracy_json *ktk = skc_accuracy_json_get(ref, "ktk_walk.csv");
    if (real_take("ktk_walk.csv", "liberty", 0.0, "pelvis", NULL, rep) == 0) {
        int hier_ok[2];
        double knee[2] = {0, 0};
        for (int w = 0; w < 2; w++) {
            const struct skc_accuracy_json *rp = skc_accuracy_json_get(rep[w], "parents");
            const struct skc_accuracy_json *tp = skc_accuracy_json_get(ktk, "parents");
            hier_ok[w] = rp && tp;
            for (const struct skc_accuracy_json *t = tp ? tp->child : NULL; t; t = t->next) {
                const char *got = skc_accuracy_json_str(skc_accuracy_json_get(rp, t->key));
                hier_ok[w] &= got && !strcmp(got, skc_accuracy_json_str(t));
            }
            static const char *const knees[2][2] = {{"l_tibia", "l_tibia-l_femur"},
                                                    {"r_tibia", "r_tibia-r_femur"}};
            for (int k = 0; k < 2; k++) {
                const struct skc_accuracy_json *j = joint_of(rep[w], knees[k][0]);
                const struct skc_accuracy_json *nx =
                    skc_accuracy_json_get(skc_accuracy_json_get(ktk, "joints"), knees[k][1]);
                double c[3], l[3], rc[3], rl[3];
                if (!skc_accuracy_json_vec(skc_accuracy_json_get(j, "c_child_m"), c, 3) ||
                    !skc_accuracy_json_vec(skc_accuracy_json_get(j, "c_parent_m"), l, 3) ||
                    !skc_accuracy_json_vec(skc_accuracy_json_get(nx, "in_child_m"), rc, 3) ||
                    !skc_accuracy_json_vec(skc_accuracy_json_get(nx, "in_parent_m"), rl, 3)) {
                    knee[w] = DNAN;
                    continue;
                }
                double d = fmax(dist3(c, rc), dist3(l, rl));
                knee[w] = fmax(knee[w], d);
            }
        }
        add_line("  ktk walk knees from Nexus, worst (mm)", "-", "< 7", knee[0] < 7.0 && knee[1] < 7.0,
                 "%.2f", MM(knee[0]), "%.2f", MM(knee[1]));
        add_rate("  ktk walk hierarchy (Plug-in Gait) right", "-", "right", hier_ok[0], hier_ok[1],
                 1, 1);
    }
    for (int w = 0; w < 2; w++)
        skc_accuracy_json_free(rep[w]);

    /* Polhemus Liberty: hinges, axes, the hemisphere flip */
    static const char *const pol[4] = {"polhemus_90degX_clean.csv", "polhemus_90degX_clean_2.csv",
                                       "polhemus_90degY_2.csv", "polhemus_90degZ_1.csv"};
    double axis[2][4][3];
    int hinges[2] = {0, 0}, have_axis[2][4] = {{0}};
    double gap_max[2] = {0, 0}, rms_max[2] = {0, 0}, rms_flip[2] = {DNAN, DNAN};
    double corrected[2] = {0, 0};
    for (int f = 0; f < 4; f++) {
        if (real_take(pol[f], "liberty", 0.0, "s1", NULL, rep) != 0) {
            for (int w = 0; w < 2; w++)
                skc_accuracy_json_free(rep[w]);
            continue;
        }
        for (int w = 0; w < 2; w++) {
            const struct skc_accuracy_json *j = joint_of(rep[w], "s2");
            const char *type = skc_accuracy_json_str(skc_accuracy_json_get(j, "type"));
            hinges[w] += type && !strcmp(type, "hinge");
            double sv[6];
            if (skc_accuracy_json_vec(skc_accuracy_json_get(j, "singular_values"), sv, 6) && sv[4] > 0)
                gap_max[w] = fmax(gap_max[w], sv[5] / sv[4]);
            double rms = skc_accuracy_json_num(skc_accuracy_json_get(j, "rms_m"));
            rms_max[w] = fmax(rms_max[w], rms);
            if (f == 0)
                rms_flip[w] = rms;
            have_axis[w][f] = skc_accuracy_json_vec(skc_accuracy_json_get(j, "axis_child"), axis[w][f], 3);
            if (f == 0)
                corrected[w] = skc_accuracy_json_num(
                    skc_accuracy_json_get(skc_accuracy_json_get(rep[w], "corrected"), "hemisphere"));
            skc_accuracy_json_free(rep[w]);
        }
    }
    add_rate("  Polhemus Liberty 90 deg turns reported as hinges", "-", "4/4", hinges[0], hinges[1],
             4, 1);
    add_line("  Polhemus hinges: largest s6/s5", "-", "< 0.12", gap_max[0] < 0.12 && gap_max[1] < 0.12,
             "%.3f", gap_max[0], "%.3f", gap_max[1]);
    add_line("  Polhemus X (hemisphere flip) hinge residual rms (mm)", "-", "< 10",
             MM(rms_flip[0]) < 10 && MM(rms_flip[1]) < 10, "%.2f", MM(rms_flip[0]), "%.2f",
             MM(rms_flip[1]));
    add_line("  Polhemus hinges: largest residual rms, 4 files (mm)", "-", "-", -1, "%.2f",
             MM(rms_max[0]), "%.2f", MM(rms_max[1]));
    double mirrored = skc_accuracy_json_num(
        skc_accuracy_json_get(skc_accuracy_json_get(ref, "polhemus_90degX_clean.csv"), "flipped_frames"));
    char aim[40];
    snprintf(aim, sizeof aim, "~%.0f", mirrored);
    add_line("  Polhemus X: hemisphere-flipped samples unflipped", "-", aim,
             corrected[0] >= 450 && corrected[1] >= 450, "%.0f", corrected[0], "%.0f", corrected[1]);
    /* X, Y, Z turns of one sensor: mutually orthogonal axes */
    double worst[2] = {0, 0};
    for (int w = 0; w < 2; w++)
        for (int a = 1; a < 4; a++)
            for (int b = a + 1; b < 4; b++) {
                if (!have_axis[w][a] || !have_axis[w][b]) {
                    worst[w] = DNAN;
                    continue;
                }
                double d = fabs(axis[w][a][0] * axis[w][b][0] + axis[w][a][1] * axis[w][b][1] +
                                axis[w][a][2] * axis[w][b][2]);
                worst[w] = fmax(worst[w], 90.0 - acos(fmin(1.0, d)) * 180.0 / M_PI);
            }
    add_line("  Polhemus X/Y/Z hinge axes: worst off 90 deg (deg)", "-", "< 15",
             worst[0] < 15 && worst[1] < 15, "%.1f", worst[0], "%.1f", worst[1]);
    skc_accuracy_json_free(ref);
}

int main(int argc, char **argv)
{
    int seeds = 6;
    if (getenv("BIN") && *getenv("BIN"))
        bin_dir = getenv("BIN");
    if (getenv("SKC_DATA") && *getenv("SKC_DATA"))
        data_dir = getenv("SKC_DATA");
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--bin") && i + 1 < argc)
            bin_dir = argv[++i];
        else if (!strcmp(argv[i], "--data") && i + 1 < argc)
            data_dir = argv[++i];
        else if (!strcmp(argv[i], "--seeds") && i + 1 < argc)
            seeds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--keep"))
            keep = 1;
        else if (!strcmp(argv[i], "--only") && i + 1 < argc)
            only = argv[++i];
        else if (!strcmp(argv[i], "--hier-seeds") && i + 1 < argc) {
            if (sscanf(argv[++i], "%d-%d", &hier_from, &hier_to) != 2 || hier_from < 0 ||
                hier_to < hier_from)
                die("--hier-seeds A-B");
        }
        else if (!strcmp(argv[i], "--strict"))
            strict = 1;
        else {
            fprintf(stderr, "usage: bench_accuracy [--bin DIR] [--data DIR] [--seeds N] [--keep] "
                            "[--strict] [--only exact,linkage,human,slipwatch,hierarchy,real] "
                            "[--hier-seeds A-B]\n");
            return 2;
        }
    }
    if (seeds < 1 || seeds > 50)
        die("--seeds: 1 to 50");
    static const char *const progs[] = {"skelcal-sim", "skelcal-rig", "skelcald", "skelcal-solve"};
    for (int i = 0; i < 4; i++) {
        char p[4200];
        snprintf(p, sizeof p, "%s/%s", bin_dir, progs[i]);
        if (access(p, X_OK) != 0)
            die("%s: %s (build with make first)", p, strerror(errno));
    }
    const char *tmp = getenv("TMPDIR");
    snprintf(work, sizeof work, "%s/skelcal-accuracy.XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(work))
        die("mkdtemp %s: %s", work, strerror(errno));
    atexit(cleanup);
    t_start = skc_accuracy_now();
    printf("bench_accuracy: skelcal's accuracy beside O'Brien et al. (GI 2000), through "
           "skelcal-sim -> skelcal-rig (--fast) -> pty -> skelcald -> report\n"
           "programs %s, data %s, work %s\n",
           bin_dir, data_dir, work);
    printf("hierarchy rule in tree.h: blocks of %.1f s, floor share %.2f\n", SKC_TREE_BLOCK_S,
           SKC_TREE_FLOOR_SHARE);

    double t_exact = 0, t_link = 0, t_human = 0, t_slip = 0, t_hier = 0, t_real = 0, t0;
    t0 = skc_accuracy_now();
    if (wanted("exact"))
        exact_rows();
    t_exact = skc_accuracy_now() - t0;
    t0 = skc_accuracy_now();
    if (wanted("linkage"))
        linkage_rows();
    t_link = skc_accuracy_now() - t0;
    t0 = skc_accuracy_now();
    if (wanted("human"))
        human_rows(seeds);
    t_human = skc_accuracy_now() - t0;
    t0 = skc_accuracy_now();
    if (wanted("slipwatch"))
        slip_watch_rows(seeds);
    t_slip = skc_accuracy_now() - t0;
    t0 = skc_accuracy_now();
    if (wanted("hierarchy"))
        hierarchy_rows();
    t_hier = skc_accuracy_now() - t0;
    t0 = skc_accuracy_now();
    if (wanted("real"))
        real_rows();
    t_real = skc_accuracy_now() - t0;

    print_table();
    printf("\nwall time: exact %.1f s, linkage %.1f s, human %.1f s, slip-watch rows %.1f s, "
           "hierarchy rules (in process) %.1f s, real data %.1f s; total %.1f s\n",
           t_exact, t_link, t_human, t_slip, t_hier, t_real, skc_accuracy_now() - t_start);
    printf("%d aim(s) missed, %d failure(s)\n", misses, failures);
    if (failures)
        return 1;
    return strict && misses ? 2 : 0;
}
