/*
** bench_slip: slip detection on simulated takes, against the targets the README states.
**
** Takes: the simulator's human (15 sensors, knees and elbows hinges), 120 Hz,
** Flock of Birds noise (1.8 mm, 0.5 deg, 14-bit at 36 in) plus 3 mm skin
** motion, the hierarchy given. A 10 mm slip of one sensor (each sensor in
** turn, random direction) after the joints have been exercised once: exercise
** takes slip at 65-85 s, walks at 35-55 s. The calibrator solves once a
** second, as the daemon does. Measured: detection latency, the sensor named,
** the shift, and, on the walks (where every joint keeps moving: an exercise
** routine may not move a restarted joint again for a minute), the affected
** joints 10 s later against the new truth, beside the same joints' error
** against the old truth just before the slip (skin motion limits both). Then
** 30 minutes of clean takes (15 min exercise, 15 min walk) for false alarms,
** with the time the joints were actually watched.
**
** Three configurations: the realistic one above (the README's targets); the
** same without skin motion (how much of the recovery error is the skin's: it
** bounds the fit before the slip as much as after); and the paper's suit,
** whose pelvis sensor sits loose on a battery pack the right thigh pushes
** 15 mm. That one is outside the targets: the loose sensor's swings look like
** slips until two of them have come back (then it is reported as loose and
** no longer restarted), and its slips are found late or not confirmed.
**
** With --take / --row it serves tools/bench/slip_routes.sh: one take per
** slipped sensor (a 60 s walk at 100 Hz, quantised as a Flock at 72 in) and
** its row of the routes table, computed in-process or from a program's
** report by the same function, so that the routes' tables compare.
*/
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "measure.h"
#include "sim/gen.h"
#include "sim/out.h"
#include "skelcal/calib.h"
#include "skelcal/skeleton.h"

static struct skc_calib cal;
static struct skc_sim sim;
static double skin_m = 0.003;
static double loose_m = 0.0; /* the pelvis sensor on a battery pack */
static double rate_hz = 120.0;
static double quant_in = 36.0;
static double transmitter[3] = {0.0, 0.0, 0.0}; /* all 0: the simulator's default */

static int open_take(const char *motion, uint64_t seed, size_t frames, const char *slip_sensor,
                     double slip_t)
{
    struct skc_sim_config cfg;
    skc_sim_config_default(&cfg);
    snprintf(cfg.motion, sizeof cfg.motion, "%s", motion);
    cfg.seed = seed;
    cfg.frames = frames;
    cfg.rate_hz = rate_hz;
    if (transmitter[0] != 0.0 || transmitter[1] != 0.0 || transmitter[2] != 0.0)
        memcpy(cfg.transmitter, transmitter, sizeof transmitter);
    cfg.meas.pos_sigma_m = 0.0018;
    cfg.meas.rot_sigma_deg = 0.5;
    cfg.meas.quant_in = quant_in;
    cfg.skin_m = skin_m;
    if (loose_m > 0) {
        snprintf(cfg.loose_sensor, sizeof cfg.loose_sensor, "pelvis");
        cfg.loose_m = loose_m;
    }
    if (slip_sensor) {
        cfg.nslips = 1;
        snprintf(cfg.slips[0].sensor, sizeof cfg.slips[0].sensor, "%s", slip_sensor);
        cfg.slips[0].time_s = slip_t;
        cfg.slips[0].shift_m = 0.010;
    }
    char err[256];
    if (skc_sim_open(&sim, &cfg, err, sizeof err) != SKC_OK) {
        fprintf(stderr, "bench_slip: %s\n", err);
        return -1;
    }
    skc_calib_init(&cal, SKC_HIER_GIVEN);
    for (int i = 0; i < sim.rig.n; i++) {
        int idx;
        if (skc_calib_sensor(&cal, sim.rig.b[i].name, &idx) != SKC_OK || idx != i)
            return -1;
    }
    for (int i = 0; i < sim.rig.n; i++)
        if (skc_calib_set_parent(&cal, i, sim.rig.b[i].parent) != SKC_OK)
            return -1;
    return 0;
}

/* Joint-seconds watched (armed) while feeding, for the false-alarm line. */
static double watched_s;

/* Frames [from, to) into the calibrator, solving once a second. */
static void feed(size_t from, size_t to)
{
    static struct skc_sim_frame fr;
    static struct skc_frame f;
    for (size_t k = from; k < to; k++) {
        skc_sim_measured_frame(&sim, k, &fr, &f);
        if (skc_calib_add_frame(&cal, &f) != SKC_OK)
            exit(1);
        if (k % 120 == 119 && skc_calib_solve(&cal) != SKC_OK)
            exit(1);
        for (int i = 0; i < sim.rig.n; i++)
            watched_s += cal.slip.j[i].quiet >= SKC_SLIP_BLOCKS && cal.slip.j[i].parent >= 0
                             ? 1.0 / 120.0
                             : 0.0;
    }
}

/* Distance of point x from the truth: the point, or for a hinge the axis line. */
static double centre_error(const double x[3], const double truth[3], const double *axis)
{
    double d[3] = {x[0] - truth[0], x[1] - truth[1], x[2] - truth[2]};
    if (axis) {
        double t = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
        for (int a = 0; a < 3; a++)
            d[a] -= t * axis[a];
    }
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* Worst error of child's joint (both frames) against the truth at time t. */
static double joint_error(const struct skc_joint *j, int child, double t)
{
    struct skc_sim_joint_truth jt;
    if (j->type == SKC_JOINT_UNDETERMINED)
        return (double)INFINITY;
    skc_sim_joint_at(&sim, child, t, &jt);
    int hinge = j->type == SKC_JOINT_HINGE;
    return fmax(centre_error(j->c, jt.c_child, hinge ? jt.axis_child : NULL),
                centre_error(j->l, jt.c_parent, hinge ? jt.axis_parent : NULL));
}


static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int bench(int verbose)
{
    enum { TRIALS = 45 };
    double t_start = skc_measure_now_s();
    double latency[TRIALS], shift_err[TRIALS];
    int n_det = 0, named = 0, missed = 0, early = 0, recovered = 0, recov_total = 0;
    uint64_t transients = 0;
    double worst_recovery = 0.0, worst_before = 0.0, sum_before = 0.0, sum_after = 0.0;
    printf("\n== human, 120 Hz, FOB noise + %.0f mm skin motion%s, 10 mm slips\n\n", 1e3 * skin_m,
           loose_m > 0 ? " + the pelvis sensor loose (15 mm)" : "");
    if (verbose)
        printf("%-5s %-9s %-11s %8s %9s %-11s %9s %10s %10s\n", "trial", "motion", "slipped",
           "at s", "latency", "named", "shift mm", "err before", "after 10s");
    for (int k = 0; k < TRIALS; k++) {
        int walk = k % 2 == 1;
        uint64_t seed = 1000 + (uint64_t)k;
        double t_slip = walk ? 35.0 + (k * 7 % 20) : 65.0 + (k * 7 % 20);
        size_t frames = (size_t)((t_slip + 12.0) * 120.0);
        char body[SKC_SIM_NAME_MAX];
        struct skc_sim_rig rig;
        skc_sim_human(&rig, 1);
        snprintf(body, sizeof body, "%s", rig.b[k % rig.n].name);
        if (open_take(walk ? "walk" : "exercise", seed, frames, body, t_slip) != 0)
            return 1;
        int b = skc_sim_rig_find(&sim.rig, body);
        size_t k_slip = (size_t)(t_slip * 120.0);
        feed(0, k_slip);
        int before = (int)cal.slip.events;
        /* the fit just before the slip, against the truth then */
        double err_before = 0.0;
        for (int i = 0; i < sim.rig.n; i++)
            if (sim.rig.b[i].parent >= 0 && (i == b || sim.rig.b[i].parent == b))
                err_before = fmax(err_before, joint_error(&cal.joint[i], i, t_slip - 1.0));
        feed(k_slip, (size_t)((t_slip + 10.0) * 120.0) + 1);
        if (skc_calib_solve(&cal) != SKC_OK)
            return 1;
        char named_s[SKC_SIM_NAME_MAX + 4] = "-";
        char lat[16] = "missed", sh[16] = "-", rec[16] = "-", bef[16];
        snprintf(bef, sizeof bef, isfinite(err_before) ? "%.1f mm" : "unsolved", 1e3 * err_before);
        early += before > 0;
        if ((int)cal.slip.events > before) {
            const struct skc_slip_event *ev = &cal.slip.ev[before];
            latency[n_det] = ev->detect_s - t_slip;
            shift_err[n_det] = fabs(ev->shift_m - 0.010);
            n_det++;
            named += ev->sensor == b;
            snprintf(named_s, sizeof named_s, "%s%s", cal.sensor[ev->sensor].name,
                     ev->sensor == b ? "" : " !");
            snprintf(lat, sizeof lat, "%.2f s", ev->detect_s - t_slip);
            snprintf(sh, sizeof sh, "%.1f", 1e3 * ev->shift_m);
            /* the affected joints, 10 s after the slip, against the new truth */
            double worst = 0.0;
            for (int m = 0; m < ev->n_joints; m++)
                worst = fmax(worst, joint_error(&cal.joint[ev->joint[m]], ev->joint[m],
                                                t_slip + 10.0));
            if (walk) {
                recov_total++;
                recovered += worst <= 0.002;
                worst_recovery = fmax(worst_recovery, worst);
                worst_before = fmax(worst_before, err_before);
                sum_before += err_before;
                sum_after += worst;
            }
            snprintf(rec, sizeof rec, isfinite(worst) ? "%.1f mm" : "unsolved", 1e3 * worst);
        } else {
            missed++;
        }
        if (verbose)
            printf("%-5d %-9s %-11s %8.1f %9s %-11s %9s %10s %10s\n", k, walk ? "walk" : "exercise",
               body, t_slip, lat, named_s, sh, bef, rec);
        transients += cal.slip.transient;
        skc_sim_close(&sim);
    }
    qsort(latency, (size_t)n_det, sizeof *latency, cmp_double);
    qsort(shift_err, (size_t)n_det, sizeof *shift_err, cmp_double);

    /* false alarms: 30 minutes of clean takes */
    double t_fa = skc_measure_now_s();
    uint64_t alarms = 0, clean_transients = 0;
    double clean_s = 0.0;
    watched_s = 0.0;
    const char *motions[2] = {"exercise", "walk"};
    for (int m = 0; m < 2; m++) {
        size_t frames = 15 * 60 * 120;
        if (open_take(motions[m], 77 + (uint64_t)m, frames, NULL, 0) != 0)
            return 1;
        feed(0, frames);
        alarms += cal.slip.events;
        clean_transients += cal.slip.transient;
        clean_s += (double)frames / 120.0;
        skc_sim_close(&sim);
    }
    t_fa = skc_measure_now_s() - t_fa;

    printf("%s%-44s %12s %14s\n", verbose ? "\n" : "", "measure", "skelcal", "target");
    printf("%-44s %9d/%-2d %14s\n", "slips detected", n_det, TRIALS, "");
    if (n_det) {
        printf("%-44s %10.2f s %14s\n", "latency, median", latency[n_det / 2], "<= 0.5 s");
        printf("%-44s %10.2f s %14s\n", "latency, worst", latency[n_det - 1], "<= 1 s");
        printf("%-44s %10.1f %% %14s\n", "right sensor named", 100.0 * named / n_det, ">= 95 %");
        printf("%-44s %9.1f mm %14s\n", "shift error, median", 1e3 * shift_err[n_det / 2], "");
        printf("%-44s %9.1f mm %14s\n", "shift error, worst", 1e3 * shift_err[n_det - 1],
               "<= 3 mm");
        printf("%-44s %8d/%-3d %14s\n", "walks: slipped bodies within 2 mm after 10 s",
               recovered, recov_total, "all");
        printf("%-44s %9.1f mm %14s\n", "  worst, 10 s after (new truth)", 1e3 * worst_recovery,
               "<= 2 mm");
        printf("%-44s %9.1f mm %14s\n", "  mean, 10 s after (new truth)",
               1e3 * sum_after / (recov_total ? recov_total : 1), "");
        printf("%-44s %9.1f mm %14s\n", "  worst, just before (old truth)", 1e3 * worst_before,
               "");
        printf("%-44s %9.1f mm %14s\n", "  mean, just before (old truth)",
               1e3 * sum_before / (recov_total ? recov_total : 1), "");
    }
    printf("%-44s %12d %14s\n", "missed", missed, "0");
    printf("%-44s %12d %14s\n", "slips confirmed before the slip in the trials", early, "0");
    printf("%-44s %12llu %14s\n", "  suspicions found transient (trials)",
           (unsigned long long)transients, "");
    printf("%-44s %9llu in %.0f min %8s\n", "false alarms, clean exercise + walk",
           (unsigned long long)alarms, clean_s / 60.0, "0 in 30 min");
    printf("%-44s %9.0f joint-min %8s\n", "  of which watched (joints armed)", watched_s / 60.0,
           "");
    printf("%-44s %12llu %14s\n", "  suspicions found transient (clean)",
           (unsigned long long)clean_transients, "");
    printf("\n(%.0f s for the trials, %.0f s for the 30 clean minutes)\n", t_fa > 0 ? skc_measure_now_s() - t_start - t_fa : 0.0, t_fa);
    return 0;
}

/* ---- one take by every route (tools/bench/slip_routes.sh) ----------------
** The same take goes to the calibrator in-process here and through the
** programs (skelcal-solve on its CSV, the daemon on a rig replay, the
** daemon's capture offline); each route's row comes from this one function,
** from the calibrator in-process and from the route's report otherwise. */
enum { R_RATE = 100, R_SECONDS = 60 };
static const double r_slip_t = 45.0, r_slip_m = 0.010;
static struct skc_calib rep; /* a route's report read back */

static void routes_config(void)
{
    rate_hz = R_RATE;  /* the Flock's 100 Hz */
    quant_in = 72;     /* its 14-bit words at 72 in: the wire adds nothing */
    transmitter[0] = 0.7;
}

static int routes_open(const char *sensor)
{
    routes_config();
    /* one seed per sensor: the cases are different takes */
    uint64_t seed = 3;
    for (const char *p = sensor; *p; p++)
        seed = seed * 31 + (uint64_t)(unsigned char)*p;
    return open_take("walk", seed, (size_t)(R_SECONDS * R_RATE), sensor, r_slip_t);
}

/* Distance of a joint's two centres from the truth at t (hinges: from the
** axis line), the joint of sensor name `child` in calibrator k's numbering. */
static double err_named(const struct skc_calib *k, const double c[3], const double l[3],
                        enum skc_joint_type type, const char *child, double t)
{
    int b = skc_sim_rig_find(&sim.rig, child);
    if (b < 0 || type == SKC_JOINT_UNDETERMINED)
        return (double)INFINITY;
    (void)k;
    struct skc_sim_joint_truth jt;
    skc_sim_joint_at(&sim, b, t, &jt);
    int hinge = type == SKC_JOINT_HINGE;
    return fmax(centre_error(c, jt.c_child, hinge ? jt.axis_child : NULL),
                centre_error(l, jt.c_parent, hinge ? jt.axis_parent : NULL));
}

static void row_header(void)
{
    printf("%-8s %-11s %6s %-11s %8s %8s %8s %8s %8s %6s %9s %9s\n", "route", "slipped", "mm",
           "found", "onset_s", "onset_er", "delay_s", "shift_mm", "shift_er", "false", "before_mm",
           "after_mm");
}

/* The row of route for the take whose slipped sensor is want, from k (its
** final joints) and its slip events ev[0..n) (total: confirmed, also past
** the stored ones). */
static void row_print(const char *route, const char *want, const struct skc_calib *k,
                      const struct skc_slip_event *ev, int n, uint64_t total)
{
    int hit = -1;
    for (int e = 0; e < n && hit < 0; e++)
        if (!strcmp(k->sensor[ev[e].sensor].name, want))
            hit = e;
    int first = hit >= 0 ? hit : (n > 0 ? 0 : -1);
    long false_alarms = (long)total - (hit >= 0);
    if (first < 0) {
        printf("%-8s %-11s %6.1f %-11s %8s %8s %8s %8s %8s %6ld %9s %9s\n", route, want,
               1e3 * r_slip_m, "missed", "-", "-", "-", "-", "-", false_alarms, "-", "-");
        return;
    }
    const struct skc_slip_event *v = &ev[first];
    /* before: the segment the slip ended, against the truth then; after:
    ** the same joints at the end of the take, against the new truth */
    double before = 0.0, after = 0.0;
    for (int m = 0; m < v->n_joints; m++) {
        const struct skc_slip_segment *sg = &v->before[m];
        const char *child = k->sensor[sg->child].name;
        before = fmax(before, err_named(k, sg->c, sg->l, sg->type, child, r_slip_t - 1.0));
        const struct skc_joint *j = &k->joint[v->joint[m]];
        after = fmax(after, err_named(k, j->c, j->l, j->type, k->sensor[v->joint[m]].name,
                                      (double)R_SECONDS - 1.0 / R_RATE));
    }
    char found[SKC_SIM_NAME_MAX + 4];
    snprintf(found, sizeof found, "%s%s", k->sensor[v->sensor].name, hit >= 0 ? "" : "!");
    printf("%-8s %-11s %6.1f %-11s %8.3f %8.3f %8.3f %8.2f %8.2f %6ld %9.2f %9.2f\n", route, want,
           1e3 * r_slip_m, found, v->time_s, v->time_s - r_slip_t, v->detect_s - r_slip_t,
           1e3 * v->shift_m, 1e3 * fabs(v->shift_m - r_slip_m), false_alarms, 1e3 * before,
           1e3 * after);
}

/* The take in-process, the stream's cadence: a solve at the first frame at
** or past each second of take time, and one at the end. */
static int routes_inprocess(const char *sensor)
{
    static struct skc_sim_frame fr;
    static struct skc_frame f;
    if (routes_open(sensor) != 0)
        return 1;
    for (size_t k = 0; k < sim.cfg.frames; k++) {
        skc_sim_measured_frame(&sim, k, &fr, &f);
        if (skc_calib_add_frame(&cal, &f) != SKC_OK)
            return 1;
        if (k > 0 && k % R_RATE == 0 && skc_calib_solve(&cal) != SKC_OK)
            return 1;
    }
    if (skc_calib_solve(&cal) != SKC_OK)
        return 1;
    row_print("inproc", sensor, &cal, cal.slip.ev, cal.slip.n_events, cal.slip.events);
    skc_sim_close(&sim);
    return 0;
}

/* the number after key in [p, end), or NaN */
static double num_after(const char *p, const char *end, const char *key)
{
    const char *q = strstr(p, key);
    return q && q < end ? strtod(q + strlen(key), NULL) : (double)NAN;
}

/* the quoted name after key in [p, end) into out, its calibrator index (-1) */
static int name_after(const struct skc_calib *k, const char *p, const char *end, const char *key,
                      char *out, size_t cap)
{
    const char *q = strstr(p, key);
    if (!q || q >= end)
        return -1;
    q += strlen(key);
    size_t n = 0;
    while (q[n] && q[n] != '"' && n + 1 < cap)
        n++;
    memcpy(out, q, n);
    out[n] = '\0';
    return skc_calib_find(k, out);
}

static int vec_after(const char *p, const char *end, const char *key, double v[3])
{
    const char *q = strstr(p, key);
    if (!q || q >= end)
        return -1;
    q += strlen(key);
    char *e;
    for (int a = 0; a < 3; a++) {
        v[a] = strtod(q, &e);
        if (e == q)
            v[a] = (double)NAN; /* null */
        q = e + strcspn(e, ",]");
        if (*q == ',')
            q++;
    }
    return 0;
}

/* The route's row from its report: the final joints through the skeleton
** reader, the slips from the report's "slips" list (sensor, time_s,
** detected_s, shift_m, segment_before). */
static int routes_report(const char *route, const char *sensor, const char *path)
{
    static char text[1 << 20];
    static struct skc_slip_event ev[SKC_MAX_SLIPS];
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "bench_slip: %s: cannot open\n", path);
        return 1;
    }
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    char err[256], name[SKC_NAME_MAX + 1];
    if (skc_skeleton_parse(&rep, text, len, err, sizeof err) != SKC_OK) {
        fprintf(stderr, "bench_slip: %s: %s\n", path, err);
        return 1;
    }
    if (routes_open(sensor) != 0)
        return 1;
    const char *p = strstr(text, "\n  \"slips\": [");
    const char *stop = strstr(text, "\"slips_detected\": ");
    if (!p || !stop) {
        fprintf(stderr, "bench_slip: %s: no slips list\n", path);
        return 1;
    }
    int n = 0;
    p = strstr(p, "{\"sensor\": \"");
    while (p && p < stop && n < SKC_MAX_SLIPS) {
        const char *next = strstr(p + 1, "{\"sensor\": \"");
        const char *end = next && next < stop ? next : stop;
        struct skc_slip_event *v = &ev[n];
        memset(v, 0, sizeof *v);
        v->sensor = name_after(&rep, p, end, "{\"sensor\": \"", name, sizeof name);
        v->time_s = num_after(p, end, "\"time_s\": ");
        v->detect_s = num_after(p, end, "\"detected_s\": ");
        v->shift_m = num_after(p, end, "\"shift_m\": ");
        const char *sg = strstr(p, "\"segment_before\": [");
        for (sg = sg && sg < end ? strstr(sg, "{\"child\": \"") : NULL;
             sg && sg < end && v->n_joints < SKC_SLIP_SEG_MAX; sg = strstr(sg + 1, "{\"child\": \"")) {
            const char *se = strchr(sg, '}');
            struct skc_slip_segment *s = &v->before[v->n_joints];
            char type[32];
            s->child = name_after(&rep, sg, se, "{\"child\": \"", name, sizeof name);
            s->parent = name_after(&rep, sg, se, "\"parent\": \"", name, sizeof name);
            name_after(&rep, sg, se, "\"type\": \"", type, sizeof type);
            s->type = !strcmp(type, "ball")    ? SKC_JOINT_BALL
                      : !strcmp(type, "hinge") ? SKC_JOINT_HINGE
                                               : SKC_JOINT_UNDETERMINED;
            if (s->child < 0 || vec_after(sg, se, "\"c_child_m\": [", s->c) != 0 ||
                vec_after(sg, se, "\"c_parent_m\": [", s->l) != 0) {
                fprintf(stderr, "bench_slip: %s: a slip's segment_before unreadable\n", path);
                return 1;
            }
            v->joint[v->n_joints++] = s->child;
        }
        if (v->sensor < 0 || !isfinite(v->time_s) || !isfinite(v->detect_s)) {
            fprintf(stderr, "bench_slip: %s: a slip unreadable\n", path);
            return 1;
        }
        n++;
        p = next;
    }
    double total = strtod(stop + strlen("\"slips_detected\": "), NULL);
    row_print(route, sensor, &rep, ev, n, (uint64_t)total);
    skc_sim_close(&sim);
    return 0;
}

/* The take as the programs read it: PREFIX.csv and PREFIX.hier. */
static int routes_take(const char *sensor, const char *prefix)
{
    char err[256], path[4096];
    if (routes_open(sensor) != 0)
        return 1;
    if (skc_sim_write_files(&sim, prefix, err, sizeof err) != SKC_OK) {
        fprintf(stderr, "bench_slip: %s\n", err);
        return 1;
    }
    snprintf(path, sizeof path, "%s.hier", prefix);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "bench_slip: %s: cannot write\n", path);
        return 1;
    }
    for (int i = 0; i < sim.rig.n; i++)
        fprintf(f, "%s %s\n", sim.rig.b[i].name,
                sim.rig.b[i].parent >= 0 ? sim.rig.b[sim.rig.b[i].parent].name : "-");
    skc_sim_close(&sim);
    return fclose(f) == 0 ? 0 : 1;
}

static int usage(void)
{
    fprintf(stderr, "usage: bench_slip                              the benchmark\n"
                    "       bench_slip --take SENSOR PREFIX         a routes take: PREFIX.csv, .hier\n"
                    "       bench_slip --header                     the routes table's header\n"
                    "       bench_slip --row inproc SENSOR          its row, in-process\n"
                    "       bench_slip --row ROUTE SENSOR REPORT    its row, from a route's report\n");
    return 2;
}

int main(int argc, char **argv)
{
    if (argc > 1) {
        if (!strcmp(argv[1], "--take") && argc == 4)
            return routes_take(argv[2], argv[3]);
        if (!strcmp(argv[1], "--header") && argc == 2) {
            row_header();
            return 0;
        }
        if (!strcmp(argv[1], "--row") && argc == 4 && !strcmp(argv[2], "inproc"))
            return routes_inprocess(argv[3]);
        if (!strcmp(argv[1], "--row") && argc == 5)
            return routes_report(argv[2], argv[3], argv[4]);
        return usage();
    }
    printf("bench_slip: slip detection on simulated takes (see the header of tools/bench/slip.c)\n");
    if (bench(1) != 0)
        return 1;
    /* the same without skin motion: what the detector and the restart do when
    ** the joint model is exact, i.e. how much of the recovery error above is
    ** the skin's, not the restart's */
    skin_m = 0.0;
    if (bench(0) != 0)
        return 1;
    /* the paper's suit: the pelvis sensor on a battery pack that the right
    ** thigh pushes (the simulator's loose mount) */
    skin_m = 0.003;
    loose_m = 0.015;
    return bench(0);
}
