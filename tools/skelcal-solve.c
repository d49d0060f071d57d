/*
** skelcal-solve: the offline tool. Runs the streaming calibrator over a pose
** CSV v1 file or a raw tracker capture, prints the results as a table and
** writes the report (docs/formats.md).
**
**   exit 0  solved and written
**        1  runtime failure: unreadable input, no usable frames, write error
**        2  usage error
*/
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "skelcal/calib.h"
#include "skelcal/capture.h"
#include "skelcal/checkpoint.h"
#include "skelcal/hierarchy.h"
#include "skelcal/report.h"
#include "skelcal/skeleton.h"
#include "skelcal/stream.h"
#include "apply.h"
#include "cli.h"
#include "options.h"
#include "replay.h"

static const char usage_head[] =
    "usage: skelcal-solve [options] INPUT\n"
    "       skelcal-solve [options] --merge INPUT INPUT...\n"
    "\n"
    "Estimate joint centres, limb lengths, sensor placements and the hierarchy from\n"
    "a pose CSV v1 file or a raw tracker capture, with skelcal's streaming calibrator.\n"
    "\n";
static const char usage_tail[] =
    "\n"
    "Exit status: 0 solved, 1 failure (input, no frames, writing), 2 usage, or\n"
    "the take's sensors are not the --skeleton's.\n";
static char usage[8192]; /* usage_head, the option table, usage_tail */
static const struct skc_opt_prog cmdline = {
    "skelcal-solve", usage_head, usage_tail, "too many INPUTs", usage, sizeof usage};

/* The root as soon as its sensor is named (a CSV names them as rows come):
** the solves inside the stream orient the tree as the daemon's do. */
static const char *root_name;
static int root_set;

static void on_frame(void *ctx, const struct skc_frame *f)
{
    struct skc_calib *cal = ctx;
    (void)f;
    if (root_set || !root_name)
        return;
    int r = skc_calib_find(cal, root_name);
    if (r >= 0 && skc_calib_set_root(cal, r) == SKC_OK)
        root_set = 1;
}

static struct skc_apply apply;
static char hier_text[65536];
static size_t hier_len;

static int ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), k = strlen(tail);
    return n >= k && !strcmp(s + n - k, tail);
}

/* --merge: the tracker of the first input that names one (a raw capture's
** .meta, a checkpoint's session), and the first checkpoint's whole session
** (tracker, scale and rate as asked): the other inputs must have the same. */
static char merge_tracker[32], merge_tracker_of[4200];
static char merge_session[SKC_CHECKPOINT_SESSION_MAX + 1], merge_session_of[4200];

static int same_tracker(const char *path, const char *tracker)
{
    if (!tracker[0])
        return 1;
    if (!merge_tracker[0]) {
        snprintf(merge_tracker, sizeof merge_tracker, "%s", tracker);
        snprintf(merge_tracker_of, sizeof merge_tracker_of, "%s", path);
        return 1;
    }
    if (strcmp(tracker, merge_tracker) == 0)
        return 1;
    fprintf(stderr, "skelcal-solve: --merge: %s is of a %s, %s of a %s\n", path, tracker,
            merge_tracker_of, merge_tracker);
    return 0;
}

/* A checkpoint (skelcald --checkpoint) instead of a take, told by its magic:
** 1 (the image in ckpt_buf, *len bytes), 0 not one (or not readable: the
** take's reader says why), -1 a checkpoint too large. */
static uint8_t ckpt_buf[1 << 20];

static int read_checkpoint(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = fread(ckpt_buf, 1, sizeof ckpt_buf, f);
    int more = n == sizeof ckpt_buf && fgetc(f) != EOF;
    fclose(f);
    if (!skc_checkpoint_is(ckpt_buf, n))
        return 0;
    if (more) {
        fprintf(stderr, "skelcal-solve: %s: a checkpoint larger than %zu bytes\n", path,
                sizeof ckpt_buf);
        return -1;
    }
    *len = n;
    return 1;
}

/* one's accumulators added into cal's: the same sensors (and given parents). */
static int merge_into(struct skc_calib *cal, struct skc_calib *one, const char *path)
{
    int bad;
    if (one->mode != cal->mode) {
        fprintf(stderr, "skelcal-solve: --merge: %s: its hierarchy was %s, this merge's is %s\n",
                path, one->mode == SKC_HIER_GIVEN ? "given" : "inferred",
                cal->mode == SKC_HIER_GIVEN ? "given (--hierarchy)" : "inferred");
        return 2;
    }
    if (skc_calib_merge(cal, one, &bad) != SKC_OK) {
        if (bad >= 0)
            fprintf(stderr, "skelcal-solve: --merge: %s: sensor %s is not in %s%s\n", path,
                    one->sensor[bad].name, "the first take",
                    cal->mode == SKC_HIER_GIVEN ? " (or has another parent there)" : "");
        else
            fprintf(stderr, "skelcal-solve: --merge: %s has no sensor %s, the first take has\n",
                    path, cal->sensor[-1 - bad].name);
        return 2;
    }
    return 0;
}

/* A checkpoint into cal; the first input names cal's sensors (in its order)
** when nothing else did. */
static int merge_checkpoint(struct skc_calib *cal, const char *path, size_t len)
{
    static struct skc_calib one;
    char session[SKC_CHECKPOINT_SESSION_MAX + 1], err[640], tracker[32] = "";
    if (skc_checkpoint_decode_session(ckpt_buf, len, &one, session, err, sizeof err) != SKC_OK) {
        fprintf(stderr, "skelcal-solve: %s: %s\n", path, err);
        return 1;
    }
    if (!merge_session_of[0]) {
        snprintf(merge_session, sizeof merge_session, "%s", session);
        snprintf(merge_session_of, sizeof merge_session_of, "%s", path);
    } else if (strcmp(session, merge_session) != 0) {
        fprintf(stderr, "skelcal-solve: --merge: %s: tracker settings \"%s\", %s has \"%s\"\n",
                path, session, merge_session_of, merge_session);
        return 2;
    }
    if (sscanf(session, "tracker=%31s", tracker) == 1 && !same_tracker(path, tracker))
        return 2;
    if (one.frames == 0) {
        fprintf(stderr, "skelcal-solve: %s: a checkpoint of no frames\n", path);
        return 1;
    }
    if (cal->n == 0 && cal->mode == one.mode)
        for (int i = 0; i < one.n; i++) {
            int idx;
            if (skc_calib_sensor(cal, one.sensor[i].name, &idx) != SKC_OK)
                return 1;
        }
    return merge_into(cal, &one, path);
}

/* --merge: one more input into cal: a checkpoint, or a take read into its
** own calibrator (with its own .meta, or csv for *.csv, else --format) whose
** accumulators are then added; its sensors must be cal's. */
static int merge_take(struct skc_calib *cal, const char *path, const char *format,
                      const char *hier, const char *const *names, int n_names, double rate,
                      double solve_interval, struct skc_unused *unused)
{
    static struct skc_calib one;
    static struct skc_stream s;
    static struct skc_capture_meta m;
    char err[4400];
    size_t len;
    int ck = read_checkpoint(path, &len);
    if (ck != 0)
        return ck < 0 ? 1 : merge_checkpoint(cal, path, len);
    enum skc_replay_meta_status have = skc_replay_meta(path, &m, err, sizeof err);
    if (have == SKC_META_BAD) {
        fprintf(stderr, "skelcal-solve: %s\n", err);
        return 1;
    }
    if (have == SKC_META_READ && !same_tracker(path, m.tracker))
        return 2;
    const char *fmt = have == SKC_META_READ && m.tracker[0] ? m.tracker : ends_with(path, ".csv") ? "csv" : format;
    if (!strcmp(fmt, "checkpoint")) {
        fprintf(stderr, "skelcal-solve: --merge: say --format for %s (csv, fob, fastrak, liberty): "
                        "it has no .meta\n", path);
        return 2;
    }
    static char own_buf[1024];
    const char *own[SKC_MAX_SENSORS];
    if (have && m.sensors[0]) {
        int n = skc_cli_split(m.sensors, own_buf, sizeof own_buf, own, SKC_MAX_SENSORS);
        if (n > 0)
            names = own, n_names = n;
    }
    skc_calib_init(&one, cal->mode);
    if (hier && skc_hierarchy_parse(&one, hier_text, hier_len, err, sizeof err) != SKC_OK) {
        fprintf(stderr, "skelcal-solve: %s: %s\n", hier, err);
        return 1;
    }
    struct skc_driver_opts opts;
    skc_replay_opts(&m, &opts);
    if (skc_stream_init(&s, &one, fmt, &opts, names, n_names, rate) != SKC_OK) {
        fprintf(stderr, "skelcal-solve: %s: format %s\n", path, fmt);
        return 2;
    }
    s.solve_interval_s = solve_interval;
    if (skc_replay_feed(&s, path, have ? &m : NULL, err, sizeof err) != 0) {
        fprintf(stderr, "skelcal-solve: %s\n", err);
        return 1;
    }
    struct skc_unused u;
    skc_cli_unused(&s, &u);
    unused->time_backwards += u.time_backwards;
    unused->duplicate_sensor += u.duplicate_sensor;
    unused->sensor_out_of_range += u.sensor_out_of_range;
    unused->bad_records += u.bad_records;
    if (u.bad_records || u.time_backwards || u.duplicate_sensor || u.sensor_out_of_range)
        fprintf(stderr, "skelcal-solve: %s: not used: %llu bad records, %llu samples whose time "
                        "went back, %llu duplicate, %llu out of range\n",
                path, (unsigned long long)u.bad_records, (unsigned long long)u.time_backwards,
                (unsigned long long)u.duplicate_sensor, (unsigned long long)u.sensor_out_of_range);
    if (one.frames == 0) {
        fprintf(stderr, "skelcal-solve: %s: no usable frames\n", path);
        return 1;
    }
    return merge_into(cal, &one, path);
}
static struct skc_replay_out fit_stats;

static double mm(double m)
{
    return 1e3 * m;
}

static void fit_table(FILE *f, const struct skc_calib *c)
{
    fprintf(f, "\nfit of this take against the skeleton\n%-12s %-12s %8s %8s %9s %9s %9s %8s %s\n",
            "joint", "parent", "rms mm", "max mm", "worst s", "child mm", "parent mm", "tol mm",
            "fits");
    for (int k = 0; k < c->n; k++) {
        const struct skc_apply_joint *j = &apply.j[k];
        if (j->child < 0)
            continue;
        fprintf(f, "%-12s %-12s %8.2f %8.2f %9.3f %9.2f %9.2f %8.2f %s\n", c->sensor[k].name,
                c->sensor[j->parent].name, mm(skc_apply_rms(&fit_stats, k)), mm(fit_stats.j_max_m[k]),
                fit_stats.j_worst_s[k], mm(sqrt(j->dc[0] * j->dc[0] + j->dc[1] * j->dc[1] + j->dc[2] * j->dc[2])),
                mm(sqrt(j->dl[0] * j->dl[0] + j->dl[1] * j->dl[1] + j->dl[2] * j->dl[2])), mm(j->tol_m),
                j->fits ? "yes" : "NO");
    }
}

int main(int argc, char **argv)
{
    static struct skc_calib cal;
    static struct skc_stream stream;
    const char *format = NULL, *hier = NULL, *root = NULL, *report = NULL, *input = NULL;
    const char *sensors = NULL, *bvh = NULL, *residuals = NULL, *plots = NULL;
    static char res_default[4200];
    double rate = 0.0, scale = 0.0, solve_interval = 1.0;
    int quiet = 0, reestimate = 0, merge = 0, n_inputs = 0;
    const char *inputs[64];
    const char *skeleton = NULL;

    const char *rate_s = NULL, *scale_s = NULL, *solve_s = NULL;
    const struct skc_opt options[] = {
        {"--format", 0, "FMT",
         "csv | fob | fastrak | liberty (default: csv for *.csv; for a\n"
         "raw capture, what INPUT.meta says)",
         &format, NULL},
        {"--hierarchy", 0, "FILE", "the hierarchy, one 'name parent' per line ('-' for the root)",
         &hier, NULL},
        {"--root", 0, "NAME",
         "infer the hierarchy (minimum spanning tree), rooted at NAME\n"
         "(default without --hierarchy: inferred, rooted at the centre)",
         &root, NULL},
        {"--report", 0, "OUT", "write the report (JSON v1) to OUT", &report, NULL},
        {"--bvh", 0, "OUT", "write the motion through the fitted skeleton (BVH, cm)", &bvh, NULL},
        {"--residuals", 0, "OUT", "write the residual log (CSV: per frame and joint)",
         &residuals, NULL},
        {"--plots", 0, "DIR",
         "residual plots per joint and an overview (PNG, gnuplot);\n"
         "implies a residual log (DIR/residuals.csv if none given)",
         &plots, NULL},
        {"--sensors", 0, "A,B,..", "tracker captures: names of birds / stations 1, 2, ...",
         &sensors, NULL},
        {"--rate", 0, "HZ", "tracker captures: frame rate (default: the tracker's nominal)",
         &rate_s, NULL},
        {"--scale", 0, "IN", "Flock of Birds captures: position full scale 36, 72 or 144 in",
         &scale_s, NULL},
        {"--solve-interval", 0, "S",
         "solve every S s of take time, as skelcald does: the slip\n"
         "watch sees the same solves (default 1)",
         &solve_s, NULL},
        {"--skeleton", 0, "REPORT",
         "no fitting: play the take through the skeleton of an\n"
         "earlier report (JSON v1); the table and the report say how\n"
         "well each joint still fits and which sensors moved",
         &skeleton, NULL},
        {"--reestimate", 0, NULL,
         "with --skeleton: re-estimate the placement of each moved\n"
         "sensor from this take, keeping the rest of the skeleton",
         NULL, &reestimate},
        {"--merge", 0, NULL,
         "several takes of the same sensors fitted as one (CSVs,\n"
         "captures, skelcald checkpoints): their accumulators added\n"
         "(report and table only)",
         NULL, &merge},
        {"--quiet", 0, NULL, "no table on stdout", NULL, &quiet},
        {"--help", 'h', NULL, "this text", NULL, NULL},
    };
    int rc_opt = skc_opt_parse(&cmdline, options, SKC_OPT_N(options), argc, argv, inputs,
                               (int)(sizeof inputs / sizeof inputs[0]), &n_inputs);
    if (rc_opt != SKC_OPT_GO)
        return rc_opt;
    input = n_inputs ? inputs[0] : NULL;
    if (scale_s && !skc_cli_scale(scale_s, &scale))
        return skc_cli_usage("skelcal-solve", usage, "--scale %s: 36, 72 or 144", scale_s);
    if (rate_s && (!skc_cli_number(rate_s, &rate) || rate <= 0.0))
        return skc_cli_usage("skelcal-solve", usage, "--rate %s: a positive number", rate_s);
    if (solve_s && (!skc_cli_number(solve_s, &solve_interval) || solve_interval <= 0.0))
        return skc_cli_usage("skelcal-solve", usage, "--solve-interval %s: a positive number",
                             solve_s);
    for (int k = 1; k < n_inputs; k++) {
        const struct skc_cli_path more[] = {{"INPUT", inputs[k]}};
        if (skc_cli_check_paths("skelcal-solve", more, 1, NULL, 0) != 0)
            return 2;
    }
    if (!input)
        return skc_cli_usage("skelcal-solve", usage, "no INPUT given");
    if (n_inputs > 1 && !merge)
        return skc_cli_usage("skelcal-solve", usage, "one INPUT only (%s and %s), or --merge",
                             inputs[0], inputs[1]);
    if (merge && (skeleton || bvh || residuals || plots))
        return skc_cli_usage("skelcal-solve", usage,
                             "--merge writes the report of all takes only: play each take "
                             "through it with --skeleton for its BVH and residuals");
    if (hier && root)
        return skc_cli_usage("skelcal-solve", usage, "--hierarchy and --root exclude each other");
    if (skeleton && (hier || root))
        return skc_cli_usage("skelcal-solve", usage,
                             "--skeleton brings its hierarchy: no --hierarchy or --root");
    if (reestimate && !skeleton)
        return skc_cli_usage("skelcal-solve", usage, "--reestimate needs --skeleton");
    if (solve_interval < 0.05)
        return skc_cli_usage("skelcal-solve", usage, "--solve-interval: at least 0.05 s");
    size_t ckpt_len = 0;
    int first_ckpt = read_checkpoint(input, &ckpt_len);
    if (first_ckpt < 0)
        return 1;
    if (first_ckpt && !merge)
        return skc_cli_usage("skelcal-solve", usage,
                             "%s is a checkpoint: give it with --merge (beside takes or alone)",
                             input);
    {
        char meta_in[4200];
        snprintf(meta_in, sizeof meta_in, "%s.meta", input);
        const struct skc_cli_path ins[] = {{"INPUT", input}, {"INPUT.meta", meta_in},
                                           {"--hierarchy", hier}, {"--skeleton", skeleton}};
        /* --plots DIR without --residuals: DIR/residuals.csv, if DIR is there */
        struct stat st;
        if (plots && !residuals && stat(plots, &st) == 0)
            snprintf(res_default, sizeof res_default, "%s/residuals.csv", plots);
        const struct skc_cli_path outs[] = {{"--report", report}, {"--bvh", bvh},
                                            {"--residuals", residuals},
                                            {"--plots' residuals.csv",
                                             res_default[0] ? res_default : NULL}};
        if (skc_cli_check_out_dir("skelcal-solve", "--plots", plots) != 0 ||
            skc_cli_check_paths("skelcal-solve", ins, 4, outs, 4) != 0)
            return 2;
    }
    if (plots && !residuals) {
        if (mkdir(plots, 0777) != 0 && errno != EEXIST) {
            fprintf(stderr, "skelcal-solve: cannot make %s: %s\n", plots, strerror(errno));
            return 1;
        }
        snprintf(res_default, sizeof res_default, "%s/residuals.csv", plots);
        residuals = res_default;
    }
    /* a raw capture describes itself in INPUT.meta (skelcald --capture):
    ** what the live pass learned decodes and stamps it here alike */
    static struct skc_capture_meta cap;
    char merr[4400];
    enum skc_replay_meta_status meta_st = skc_replay_meta(input, &cap, merr, sizeof merr);
    if (meta_st == SKC_META_BAD) {
        fprintf(stderr, "skelcal-solve: %s\n", merr);
        return 1;
    }
    int have_meta = meta_st == SKC_META_READ;
    if (have_meta && !same_tracker(input, cap.tracker))
        return 2;
    if (first_ckpt)
        format = format ? format : "checkpoint";
    if (have_meta) {
        format = format ? format : cap.tracker;
        sensors = sensors ? sensors : (cap.sensors[0] ? cap.sensors : NULL);
        rate = rate > 0 ? rate : cap.rate_hz;
        scale = scale > 0 ? scale : cap.scale_in;
    }
    if (!format) {
        size_t n = strlen(input);
        if (n >= 4 && !strcmp(input + n - 4, ".csv"))
            format = "csv";
        else
            return skc_cli_usage("skelcal-solve", usage,
                                 "say --format for %s (csv, fob, fastrak, liberty)", input);
    }

    const char *names[SKC_MAX_SENSORS];
    static char names_buf[1024];
    int n_names = skc_cli_sensor_names("skelcal-solve", sensors, format, names_buf,
                                       sizeof names_buf, names, SKC_MAX_SENSORS);
    if (n_names < 0)
        return 2;
    struct skc_driver_opts opts;
    skc_replay_opts(&cap, &opts); /* 0s without .meta */
    opts.scale_in = scale;
    struct skc_unused unused = {0};
    const char *warnings[1] = {NULL};
    int n_warnings = 0;
    skc_status st;
    if (skeleton) {
        static char text[1 << 20];
        size_t len;
        char err[4400];
        if (skc_cli_slurp(skeleton, text, sizeof text, &len) != 0)
            return 1;
        if (skc_skeleton_parse(&cal, text, len, err, sizeof err) != SKC_OK) {
            fprintf(stderr, "skelcal-solve: --skeleton %s: %s\n", skeleton, err);
            return 1;
        }
        int rc = skc_apply_take(&apply, &cal, input, have_meta ? &cap : NULL, format, &opts,
                                names, n_names, rate, err, sizeof err);
        if (rc != 0) {
            fprintf(stderr, "skelcal-solve: --skeleton %s: %s\n", skeleton, err);
            return rc == -2 ? 2 : 1;
        }
        skc_apply_check(&apply, &cal, reestimate);
        /* the report describes this take through the skeleton */
        skc_apply_counts(&cal, &apply.take);
        unused = apply.unused;
        for (int m = 0; m < apply.n_moved; m++) {
            const struct skc_apply_moved *mv = &apply.moved[m];
            fprintf(stderr,
                    "skelcal-solve: %s: sensor %s moved %.1f mm on the body since the skeleton "
                    "(%+.1f %+.1f %+.1f mm in its frame)%s\n",
                    input, cal.sensor[mv->sensor].name, mm(mv->shift_m), mm(mv->shift[0]),
                    mm(mv->shift[1]), mm(mv->shift[2]),
                    mv->reestimated ? "; its placement re-estimated from this take"
                                    : "; --reestimate re-estimates its placement from this take");
        }
        goto outputs;
    }

    skc_calib_init(&cal, hier ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    if (hier) {
        size_t len;
        char err[256];
        if (skc_cli_slurp(hier, hier_text, sizeof hier_text, &hier_len) != 0)
            return 1;
        len = hier_len;
        if (skc_hierarchy_parse(&cal, hier_text, len, err, sizeof err) != SKC_OK) {
            fprintf(stderr, "skelcal-solve: %s: %s\n", hier, err);
            return 1;
        }
    }
    if (first_ckpt) {
        int rc = merge_checkpoint(&cal, input, ckpt_len);
        if (rc != 0)
            return rc;
        goto more_takes;
    }

    st = skc_stream_init(&stream, &cal, format, &opts, names, n_names, rate);
    if (st != SKC_OK)
        return skc_cli_usage("skelcal-solve", usage, "--format %s: %s", format,
                             st == SKC_ERR_ARG ? "unknown format" : skc_status_str(st));

    char herr[320], hwarn[320];
    if (skc_hierarchy_check(&cal, 0, herr, sizeof herr, hwarn, sizeof hwarn) != SKC_OK)
        return skc_cli_usage("skelcal-solve", usage, "--sensors, --hierarchy %s: %s", hier, herr);

    stream.solve_interval_s = solve_interval;
    root_name = root;
    stream.on_frame = on_frame;
    stream.ctx = &cal;
    char ferr[4400];
    if (skc_replay_feed(&stream, input, have_meta ? &cap : NULL, ferr, sizeof ferr) != 0) {
        fprintf(stderr, "skelcal-solve: %s\n", ferr);
        return 1;
    }

    struct skc_driver_stats ds;
    skc_stream_stats(&stream, &ds);
    const char *perr = skc_stream_error(&stream);
    if (ds.bad_records || perr)
        fprintf(stderr, "skelcal-solve: %s: %llu bad records%s%s\n", input,
                (unsigned long long)ds.bad_records, perr ? "; first: " : "", perr ? perr : "");
    skc_cli_unused(&stream, &unused);
    if (unused.time_backwards || unused.duplicate_sensor || unused.sensor_out_of_range)
        fprintf(stderr,
                "skelcal-solve: %s: not used: %llu samples whose time went back (takes "
                "concatenated?), %llu duplicate sensor samples, %llu sensors out of range\n",
                input, (unsigned long long)unused.time_backwards,
                (unsigned long long)unused.duplicate_sensor,
                (unsigned long long)unused.sensor_out_of_range);
    if (stream.last_error != SKC_OK)
        fprintf(stderr, "skelcal-solve: %s: frames refused: %s\n", input,
                skc_status_str(stream.last_error));
more_takes:
    for (int k = 1; k < n_inputs; k++) {
        int rc = merge_take(&cal, inputs[k], format, hier, names, n_names, rate, solve_interval,
                            &unused);
        if (rc != 0)
            return rc;
    }
    if (cal.frames == 0) {
        fprintf(stderr, "skelcal-solve: %s: no usable frames\n", input);
        return 1;
    }
    if (skc_hierarchy_check(&cal, 1, herr, sizeof herr, hwarn, sizeof hwarn) != SKC_OK) {
        fprintf(stderr, "skelcal-solve: %s, --hierarchy %s: %s\n", input, hier, herr);
        return 1;
    }
    warnings[0] = hwarn;
    n_warnings = hwarn[0] != '\0';
    if (n_warnings)
        fprintf(stderr, "skelcal-solve: warning: %s, --hierarchy %s: %s\n", input, hier, hwarn);
    if (root) {
        int r = skc_calib_find(&cal, root);
        if (r < 0) {
            fprintf(stderr, "skelcal-solve: --root %s: no such sensor in %s\n", root, input);
            return 2;
        }
        if (skc_calib_set_root(&cal, r) != SKC_OK)
            return 1;
    }
    st = skc_calib_solve(&cal);
    if (st != SKC_OK) {
        fprintf(stderr, "skelcal-solve: solve failed: %s\n", skc_status_str(st));
        return 1;
    }
    if (n_inputs == 1 && !first_ckpt) {
        /* the whole take looked back over with the final fit: slips before
        ** the live watch armed */
        char lerr[4400];
        if (skc_replay_lookback(input, have_meta ? &cap : NULL, format, &opts, names, n_names,
                                rate, &cal, lerr, sizeof lerr) < 0) {
            fprintf(stderr, "skelcal-solve: %s\n", lerr);
            return 1;
        }
    }
outputs:
    if (!quiet && skc_report_table(stdout, &cal) != SKC_OK)
        return 1;
    if (bvh || residuals || skeleton) {
        /* the second pass: the same bytes against the final fit */
        struct skc_replay_out *rop = skeleton ? &fit_stats : NULL, ro_local = {0};
        if (!rop)
            rop = &ro_local;
        struct skc_replay_out ro = *rop;
        ro.stats = skeleton != NULL;
        struct skc_cli_out ob = {0}, orr = {0};
        char err[256];
        ro.bvh_scale = 100.0;
        if (bvh && !(ro.bvh = skc_cli_out_open(&ob, "skelcal-solve", bvh)))
            return 1;
        if (residuals && !(ro.residuals = skc_cli_out_open(&orr, "skelcal-solve", residuals))) {
            skc_cli_out_abort(&ob);
            return 1;
        }
        int rc = skc_replay(input, have_meta ? &cap : NULL, format, &opts, names, n_names, rate, &cal, &ro, err,
                            sizeof err);
        if (rc == 0 && bvh && ro.bvh_frames == 0)
            rc = -1, snprintf(err, sizeof err, "%s: no frame for the BVH", input);
        if (rc != 0) {
            fprintf(stderr, "skelcal-solve: %s; %s%s%s left as they were\n", err,
                    bvh ? bvh : "", bvh && residuals ? " and " : "", residuals ? residuals : "");
            skc_cli_out_abort(&ob);
            skc_cli_out_abort(&orr);
            return 1;
        }
        if (skc_cli_out_commit(&ob, "skelcal-solve") != 0) {
            skc_cli_out_abort(&orr);
            return 1;
        }
        if (skc_cli_out_commit(&orr, "skelcal-solve") != 0)
            return 1;
        *rop = ro;
        if (!quiet && bvh)
            printf("bvh: %s (%llu frames, %llu samples held over dropouts)\n", bvh,
                   (unsigned long long)ro.bvh_frames, (unsigned long long)ro.bvh_held);
        if (!quiet && residuals)
            printf("residuals: %s\n", residuals);
    }
    if (!quiet && skeleton)
        fit_table(stdout, &cal);
    if (report) {
        char nframes[32];
        snprintf(nframes, sizeof nframes, "%llu", (unsigned long long)cal.frames);
        char every[32];
        snprintf(every, sizeof every, "%.17g", solve_interval);
        const struct skc_kv prov[] = {{"program", "skelcal-solve", 0}, {"input", input, 0},
                                      {"format", format, 0}, {"frames", nframes, 1}};
        const struct skc_kv set[] = {{"hierarchy", skeleton ? "skeleton" : hier ? hier : "inferred", 0},
                                     {"root", root ? root : "centre", 0},
                                     {"solve_interval_s", every, 1},
                                     {"skeleton", skeleton, 0}};
        struct skc_report_meta meta = {prov, 4, set, skeleton ? 4 : 3, &unused, warnings, n_warnings};
        struct skc_cli_out ro;
        FILE *out = skc_cli_out_open(&ro, "skelcal-solve", report);
        if (!out)
            return 1;
        const struct skc_apply_fit fit = {&apply, &fit_stats, &cal};
        if (skc_report_json_extra(out, &cal, &meta, skeleton ? skc_apply_fit_json : NULL, &fit) !=
            SKC_OK) {
            fprintf(stderr, "skelcal-solve: error writing %s\n", report);
            skc_cli_out_abort(&ro);
            return 1;
        }
        if (skc_cli_out_commit(&ro, "skelcal-solve") != 0)
            return 1;
        if (!quiet)
            printf("\nreport: %s\n", report);
    }
    if (plots) {
        char *args[] = {NULL, (char *)residuals, (char *)plots, NULL};
        if (skc_cli_run_sibling(argv[0], "skelcal-plot", args) != 0) {
            fprintf(stderr, "skelcal-solve: the plots failed\n");
            return 1;
        }
    }
    return 0;
}
