/*
** skelcal-plot: residual plots like the paper's figures 6-8, from a residual
** log (skelcal-solve --residuals, skelcald --residuals), through gnuplot.
**
** For every joint, OUTDIR/<joint>.png: the residual magnitude over time (mm)
** and the histogram of the magnitudes; and OUTDIR/overview.png: every joint's
** residual over time on one page, with its rms, 95th percentile and maximum.
** The data files and the gnuplot script stay in OUTDIR for anyone who wants
** to change the look (gnuplot OUTDIR/plots.gp).
**
**   exit 0 plots written; 1 failure (log unreadable, gnuplot missing or
**   failing); 2 usage
*/
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "options.h"

static const char usage_head[] =
    "usage: skelcal-plot [--title TEXT] [--bins N] RESIDUALS.csv OUTDIR\n"
    "\n"
    "Residual plots per joint (magnitude over time and its histogram, as in\n"
    "O'Brien et al. figures 6-8) and a one-page overview, as PNG through gnuplot.\n"
    "\n";
static const char usage_tail[] = "\nExit status: 0 written, 1 failure, 2 usage.\n";
static char usage[4096]; /* usage_head, the option table, usage_tail */
static const struct skc_opt_prog cmdline = {
    "skelcal-plot", usage_head, usage_tail, "too many arguments", usage, sizeof usage};

#define MAX_JOINTS 64
#define GQ_MAX 8800 /* a quoted path or title */

struct joint {
    char name[132];     /* child-parent */
    char file[64];      /* safe file stem */
    FILE *data;
    double *r;          /* magnitudes (mm), for the histogram and percentiles */
    size_t n, cap;
    double sum2, max;
};

static struct joint joints[MAX_JOINTS];
static int n_joints;

/* s as a gnuplot single-quoted string into buf: the one quoting gnuplot
** does no substitution in (double quotes still run `backquoted` commands, and
** joint names come from a pose file); ' doubled, control characters as '?'. */
static const char *gq(char *buf, size_t cap, const char *s)
{
    size_t k = 0;
    buf[k++] = '\'';
    for (; *s && k + 3 < cap; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '\'')
            buf[k++] = '\'';
        buf[k++] = ch < 32 || ch == 127 ? '?' : (char)ch;
    }
    buf[k++] = '\'';
    buf[k] = '\0';
    return buf;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static struct joint *joint_of(const char *child, const char *parent, const char *dir)
{
    char name[132];
    snprintf(name, sizeof name, "%s-%s", child, parent);
    for (int i = 0; i < n_joints; i++)
        if (!strcmp(joints[i].name, name))
            return &joints[i];
    if (n_joints >= MAX_JOINTS)
        return NULL;
    struct joint *j = &joints[n_joints];
    snprintf(j->name, sizeof j->name, "%s", name);
    snprintf(j->file, sizeof j->file, "%s", child);
    for (char *c = j->file; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
              *c == '_' || *c == '-'))
            *c = '_';
    for (int i = 0; i < n_joints; i++) /* two names made the same stem */
        if (!strcmp(joints[i].file, j->file)) {
            char stem[sizeof j->file];
            snprintf(stem, sizeof stem, "%.50s-%d", j->file, n_joints + 1);
            memcpy(j->file, stem, sizeof stem);
            break;
        }
    char path[4200];
    snprintf(path, sizeof path, "%s/%s.dat", dir, j->file);
    j->data = fopen(path, "w");
    if (!j->data) {
        fprintf(stderr, "skelcal-plot: cannot write %s: %s\n", path, strerror(errno));
        return NULL;
    }
    n_joints++;
    return j;
}

int main(int argc, char **argv)
{
    const char *title = NULL, *bins_s = NULL, *in = NULL, *dir = NULL;
    const struct skc_opt options[] = {
        {"--title", 0, "TEXT", "a title for the overview (default: the log's name)", &title,
         NULL},
        {"--bins", 0, "N", "histogram bins (default 40)", &bins_s, NULL},
        {"--help", 'h', NULL, "this text", NULL, NULL},
    };
    const char *pos[2] = {NULL, NULL};
    int n_pos = 0;
    int rc_opt = skc_opt_parse(&cmdline, options, SKC_OPT_N(options), argc, argv, pos, 2, &n_pos);
    if (rc_opt != SKC_OPT_GO)
        return rc_opt;
    in = pos[0];
    dir = pos[1];
    if (!in || !dir)
        return skc_cli_usage("skelcal-plot", usage, "RESIDUALS.csv and OUTDIR are needed");
    if (strlen(dir) > 4000)
        return skc_cli_usage("skelcal-plot", usage, "OUTDIR: a shorter path, please");
    double bins = 40;
    if (bins_s && (!skc_cli_number(bins_s, &bins) || bins < 2 || bins > 1000))
        return skc_cli_usage("skelcal-plot", usage, "--bins %s: 2 to 1000", bins_s);
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "skelcal-plot: cannot make %s: %s\n", dir, strerror(errno));
        return 1;
    }
    FILE *f = fopen(in, "r");
    if (!f) {
        fprintf(stderr, "skelcal-plot: cannot open %s: %s\n", in, strerror(errno));
        return 1;
    }
    char line[512];
    long lineno = 0, bad = 0;
    if (!fgets(line, sizeof line, f) || strncmp(line, "time_s,joint,parent,residual_m", 30)) {
        fprintf(stderr, "skelcal-plot: %s: not a skelcal residual log\n", in);
        fclose(f);
        return 1;
    }
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char child[64], parent[64];
        double t, r;
        if (sscanf(line, "%lf,%63[^,],%63[^,],%lf", &t, child, parent, &r) != 4 ||
            !isfinite(t) || !isfinite(r)) {
            bad++;
            continue;
        }
        struct joint *j = joint_of(child, parent, dir);
        if (!j) {
            fclose(f);
            return 1;
        }
        if (j->n == j->cap) {
            j->cap = j->cap ? 2 * j->cap : 4096;
            double *nr = realloc(j->r, j->cap * sizeof *nr);
            if (!nr)
                return 1;
            j->r = nr;
        }
        double mm = 1e3 * r;
        j->r[j->n++] = mm;
        j->sum2 += mm * mm;
        j->max = fmax(j->max, mm);
        fprintf(j->data, "%.6f %.6f\n", t, mm);
    }
    fclose(f);
    if (bad)
        fprintf(stderr, "skelcal-plot: %s: %ld malformed lines skipped\n", in, bad);
    if (n_joints == 0) {
        fprintf(stderr, "skelcal-plot: %s: no residuals\n", in);
        return 1;
    }
    char gp_path[4200];
    snprintf(gp_path, sizeof gp_path, "%s/plots.gp", dir);
    FILE *gp = fopen(gp_path, "w");
    if (!gp) {
        fprintf(stderr, "skelcal-plot: cannot write %s\n", gp_path);
        return 1;
    }
    static char q1[GQ_MAX], q2[GQ_MAX], q3[GQ_MAX];
    char text[4400];
    fprintf(gp, "# skelcal residual plots; run: gnuplot %s\n", gq(q1, sizeof q1, gp_path));
    fprintf(gp, "set terminal pngcairo noenhanced size 1200,450 font 'sans,10'\nset grid\n");
    double p95[MAX_JOINTS];
    for (int i = 0; i < n_joints; i++) {
        struct joint *j = &joints[i];
        fclose(j->data);
        qsort(j->r, j->n, sizeof *j->r, cmp);
        p95[i] = j->r[(size_t)(0.95 * (double)(j->n - 1))];
        double rms = sqrt(j->sum2 / (double)j->n), width = j->max / bins;
        if (!(width > 0))
            width = 1e-3;
        snprintf(text, sizeof text, "%s/%s.png", dir, j->file);
        gq(q1, sizeof q1, text);
        snprintf(text, sizeof text, "%.131s: residual (rms %.2f mm, 95%% %.2f mm, max %.2f mm, %zu "
                 "frames)", j->name, rms, p95[i], j->max, j->n);
        gq(q2, sizeof q2, text);
        snprintf(text, sizeof text, "%s/%s.dat", dir, j->file);
        gq(q3, sizeof q3, text);
        fprintf(gp,
                "set output %s\n"
                "set multiplot layout 1,2 title %s\n"
                "set xlabel 'time (s)'\nset ylabel 'residual (mm)'\nunset key\n"
                "plot %s using 1:2 with lines lc rgb '#1f5fa8'\n"
                "set xlabel 'residual (mm)'\nset ylabel 'frames'\n"
                "bw = %.9g\nbin(x) = bw * floor(x / bw) + bw / 2\nset boxwidth bw\n"
                "set style fill solid 0.6\n"
                "plot %s using (bin($2)):(1.0) smooth frequency with boxes lc rgb '#1f5fa8'\n"
                "unset multiplot\n",
                q1, q2, q3, width, q3);
    }
    int cols = n_joints < 3 ? n_joints : 3, rows = (n_joints + cols - 1) / cols;
    snprintf(text, sizeof text, "%s/overview.png", dir);
    fprintf(gp,
            "set terminal pngcairo noenhanced size %d,%d font 'sans,9'\n"
            "set output %s\n"
            "set multiplot layout %d,%d title %s\nunset key\nset xlabel 'time (s)'\n"
            "set ylabel 'mm'\n",
            420 * cols, 260 * rows + 40, gq(q1, sizeof q1, text), rows, cols,
            gq(q2, sizeof q2, title ? title : in));
    for (int i = 0; i < n_joints; i++) {
        struct joint *j = &joints[i];
        snprintf(text, sizeof text, "%.131s  rms %.2f  95%% %.2f  max %.2f mm", j->name,
                 sqrt(j->sum2 / (double)j->n), p95[i], j->max);
        gq(q1, sizeof q1, text);
        snprintf(text, sizeof text, "%s/%s.dat", dir, j->file);
        fprintf(gp, "set title %s\nplot %s using 1:2 with lines lc rgb '#1f5fa8'\n", q1,
                gq(q2, sizeof q2, text));
    }
    fputs("unset multiplot\n", gp);
    if (fclose(gp) != 0)
        return 1;
    /* no shell between us and gnuplot: the path goes as it is */
    char *args[] = {NULL, gp_path, NULL};
    int rc = skc_cli_run_sibling(NULL, "gnuplot", args);
    if (rc != 0) {
        fprintf(stderr, "skelcal-plot: gnuplot failed (%d); is gnuplot-nox installed? the "
                        "script is %s\n", rc, gp_path);
        return 1;
    }
    printf("%s/overview.png and %d joint plots\n", dir, n_joints);
    for (int i = 0; i < n_joints; i++)
        free(joints[i].r);
    return 0;
}
