/* cli.c: command-line helpers shared by skelcal's programs (tools/cli.h). */
#define _XOPEN_SOURCE 700 /* posix_openpt, grantpt, unlockpt, ptsname; cfmakeraw below */
#define _DEFAULT_SOURCE
#include "cli.h"

#include "skelcal/config.h"
#include "skelcal/driver.h"
#include "skelcal/report.h"
#include "skelcal/stream.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

int skc_cli_usage(const char *prog, const char *usage, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: ", prog);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n\n%s", usage);
    return 2;
}

int skc_cli_number(const char *s, double *out)
{
    char *end;
    if (!s || !*s)
        return 0;
    errno = 0;
    *out = strtod(s, &end);
    return *end == '\0' && errno == 0 && isfinite(*out);
}

int skc_cli_slurp(const char *path, char *buf, size_t cap, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s: %s\n", path, strerror(errno));
        return -1;
    }
    size_t n = fread(buf, 1, cap - 1, f);
    int bad = ferror(f), more = !feof(f) && fgetc(f) != EOF;
    fclose(f);
    if (bad || more) {
        fprintf(stderr, "%s: %s\n", path, bad ? "read error" : "file too large");
        return -1;
    }
    buf[n] = '\0';
    *len = n;
    return 0;
}

int skc_cli_split(const char *list, char *buf, size_t cap, const char **out, int max)
{
    if (!list)
        return 0;
    size_t n = strlen(list);
    if (n + 1 > cap)
        return -1;
    memcpy(buf, list, n + 1);
    int k = 0;
    char *p = buf;
    for (;;) {
        if (k >= max)
            return -1;
        out[k++] = p;
        char *c = strchr(p, ',');
        if (!c)
            break;
        *c = '\0';
        p = c + 1;
    }
    return k;
}

extern char **environ;

int skc_cli_run_sibling(const char *argv0, const char *name, char *const *args)
{
    char path[4096];
    const char *slash = argv0 ? strrchr(argv0, '/') : NULL;
    if (slash && (size_t)(slash - argv0) + strlen(name) + 2 < sizeof path) {
        memcpy(path, argv0, (size_t)(slash - argv0) + 1);
        strcpy(path + (slash - argv0) + 1, name);
        if (access(path, X_OK) != 0)
            snprintf(path, sizeof path, "%s", name);
    } else {
        snprintf(path, sizeof path, "%s", name);
    }
    char *argv[32];
    int n = 0;
    argv[n++] = path;
    for (int i = 1; args[i] && n < 31; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    pid_t pid;
    int rc = posix_spawnp(&pid, path, NULL, NULL, argv, environ);
    if (rc != 0) {
        fprintf(stderr, "cannot run %s: %s\n", path, strerror(rc));
        return -1;
    }
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int skc_cli_pty_open(int *master, int *slave, char *path, size_t cap, const char **what)
{
    *master = *slave = -1;
    *what = "posix_openpt";
    *master = posix_openpt(O_RDWR | O_NOCTTY);
    if (*master < 0 || grantpt(*master) != 0 || unlockpt(*master) != 0)
        return -1;
    *what = "ptsname";
    const char *name = ptsname(*master);
    if (!name || strlen(name) >= cap) {
        errno = name ? ENAMETOOLONG : errno;
        return -1;
    }
    snprintf(path, cap, "%s", name);
    *what = "the pty's slave";
    *slave = open(path, O_RDWR | O_NOCTTY);
    struct termios t;
    if (*slave < 0 || tcgetattr(*slave, &t) != 0)
        return -1;
    cfmakeraw(&t);
    if (tcsetattr(*slave, TCSANOW, &t) != 0)
        return -1;
    *what = "fcntl";
    int fl = fcntl(*master, F_GETFL);
    if (fl < 0 || fcntl(*master, F_SETFL, fl | O_NONBLOCK) != 0)
        return -1;
    return 0;
}

int skc_cli_scale(const char *s, double *out)
{
    double v;
    if (!skc_cli_number(s, &v) || (v != 36.0 && v != 72.0 && v != 144.0))
        return 0;
    *out = v;
    return 1;
}

int skc_cli_sensor_count(const char *prog, const char *what, const char *tracker, int n)
{
    const struct skc_driver *drv = tracker ? skc_driver_find(tracker) : NULL;
    if (drv && drv->max_sensors > 0 && n > (int)drv->max_sensors) {
        fprintf(stderr, "%s: %s: %d sensors; a %s has at most %u %s\n", prog, what, n,
                drv->title, drv->max_sensors, drv->sensor_word);
        return 2;
    }
    if (n > SKC_MAX_SENSORS) {
        fprintf(stderr, "%s: %s: %d sensors; this build takes at most %d (SKC_MAX_SENSORS)\n",
                prog, what, n, SKC_MAX_SENSORS);
        return 2;
    }
    return 0;
}

int skc_cli_sensor_names(const char *prog, const char *list, const char *tracker, char *buf,
                         size_t cap, const char **out, int max)
{
    if (!list)
        return 0;
    int commas = 0;
    for (const char *c = list; *c; c++)
        commas += *c == ',';
    if (skc_cli_sensor_count(prog, "--sensors", tracker, commas + 1) != 0)
        return -1;
    if (commas + 1 > max) {
        fprintf(stderr, "%s: --sensors: %d names; at most %d\n", prog, commas + 1, max);
        return -1;
    }
    int n = skc_cli_split(list, buf, cap, out, max);
    if (n < 0) {
        fprintf(stderr, "%s: --sensors: the list is longer than %zu bytes\n", prog, cap - 1);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        if (!out[i][0]) {
            fprintf(stderr, "%s: --sensors: name %d is empty\n", prog, i + 1);
            return -1;
        }
        if (strlen(out[i]) >= SKC_NAME_MAX) {
            fprintf(stderr, "%s: --sensors: name %d (%s) is longer than %d bytes\n", prog, i + 1,
                    out[i], SKC_NAME_MAX - 1);
            return -1;
        }
        for (const char *c = out[i]; *c; c++)
            if ((unsigned char)*c <= ' ' || *c == 0x7f) {
                fprintf(stderr, "%s: --sensors: name %d (\"%s\") holds a blank or a control "
                        "character\n", prog, i + 1, out[i]);
                return -1;
            }
        for (int k = 0; k < i; k++)
            if (!strcmp(out[k], out[i])) {
                fprintf(stderr, "%s: --sensors: %s is named twice (sensors %d and %d)\n", prog,
                        out[i], k + 1, i + 1);
                return -1;
            }
    }
    return n;
}

/* The directory part of path ("." when there is none). */
static void dir_of(const char *path, char *dir, size_t cap)
{
    snprintf(dir, cap, "%s", path);
    char *slash = strrchr(dir, '/');
    if (!slash)
        snprintf(dir, cap, ".");
    else if (slash == dir)
        slash[1] = '\0';
    else
        *slash = '\0';
}

/* What a path names: the file (exists), or its directory and last component
** (a file still to be made), so that two names of one file compare equal. */
struct file_key {
    dev_t dev;
    ino_t ino;
    int exists;
    const char *base;
};

static int key_of(const char *path, struct file_key *k)
{
    struct stat st;
    memset(k, 0, sizeof *k);
    if (stat(path, &st) == 0) {
        k->exists = 1;
        k->dev = st.st_dev;
        k->ino = st.st_ino;
        return 0;
    }
    char dir[4096];
    dir_of(path, dir, sizeof dir);
    if (stat(dir, &st) != 0)
        return -1;
    const char *slash = strrchr(path, '/');
    k->dev = st.st_dev;
    k->ino = st.st_ino;
    k->base = slash ? slash + 1 : path;
    return 0;
}

static int same_key(const struct file_key *a, const struct file_key *b)
{
    if (a->exists != b->exists || a->dev != b->dev || a->ino != b->ino)
        return 0;
    return a->exists || !strcmp(a->base, b->base);
}

int skc_cli_check_paths(const char *prog, const struct skc_cli_path *in, int n_in,
                        const struct skc_cli_path *out, int n_out)
{
    for (int i = 0; i < n_out; i++) {
        const char *p = out[i].path;
        if (!p)
            continue;
        struct stat st;
        if (!*p) {
            fprintf(stderr, "%s: %s: an empty file name\n", prog, out[i].opt);
            return 2;
        }
        int there = stat(p, &st) == 0;
        if (there && S_ISDIR(st.st_mode)) {
            fprintf(stderr, "%s: %s %s: a directory, not a file\n", prog, out[i].opt, p);
            return 2;
        }
        /* a device or FIFO (/dev/stdout, /dev/null) is written in place, and
        ** may take more than one output */
        int in_place = there && !S_ISREG(st.st_mode);
        if (in_place && access(p, W_OK) != 0) {
            fprintf(stderr, "%s: %s %s: not writable: %s\n", prog, out[i].opt, p,
                    strerror(errno));
            return 2;
        }
        char dir[4096];
        dir_of(p, dir, sizeof dir);
        if (!in_place && (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))) {
            fprintf(stderr, "%s: %s %s: no directory %s\n", prog, out[i].opt, p, dir);
            return 2;
        }
        if (!in_place && access(dir, W_OK) != 0) {
            fprintf(stderr, "%s: %s %s: directory %s is not writable: %s\n", prog, out[i].opt, p,
                    dir, strerror(errno));
            return 2;
        }
        struct file_key ko, k;
        if (key_of(p, &ko) != 0)
            continue;
        for (int j = 0; j < n_in; j++)
            if (in[j].path && key_of(in[j].path, &k) == 0 && same_key(&ko, &k)) {
                fprintf(stderr, "%s: %s %s is the input %s (%s): it would be overwritten\n",
                        prog, out[i].opt, p, in[j].opt, in[j].path);
                return 2;
            }
        for (int j = 0; j < i && !in_place; j++)
            if (out[j].path && key_of(out[j].path, &k) == 0 && same_key(&ko, &k)) {
                fprintf(stderr, "%s: %s %s and %s %s are the same file\n", prog, out[j].opt,
                        out[j].path, out[i].opt, p);
                return 2;
            }
    }
    return 0;
}

int skc_cli_check_out_dir(const char *prog, const char *opt, const char *dir)
{
    struct stat st;
    if (!dir)
        return 0;
    if (stat(dir, &st) == 0) {
        if (!S_ISDIR(st.st_mode)) {
            fprintf(stderr, "%s: %s %s: not a directory\n", prog, opt, dir);
            return 2;
        }
        if (access(dir, W_OK) != 0) {
            fprintf(stderr, "%s: %s %s: not writable: %s\n", prog, opt, dir, strerror(errno));
            return 2;
        }
        return 0;
    }
    /* to be made: checked as a file in its parent */
    const struct skc_cli_path out = {opt, dir};
    return skc_cli_check_paths(prog, NULL, 0, &out, 1);
}

int skc_cli_check_port(const char *prog, const char *opt, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return errno == ENOENT ? 0 : (fprintf(stderr, "%s: %s %s: %s\n", prog, opt, path,
                                              strerror(errno)), 2);
    if (S_ISCHR(st.st_mode))
        return 0;
    fprintf(stderr, "%s: %s %s: %s, not a serial port (a character device or a pty)\n", prog,
            opt, path,
            S_ISREG(st.st_mode) ? "a regular file" : S_ISDIR(st.st_mode) ? "a directory"
            : S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISSOCK(st.st_mode) ? "a socket" : "not a device");
    return 2;
}

FILE *skc_cli_out_open(struct skc_cli_out *o, const char *prog, const char *path)
{
    struct stat st;
    int atomic = stat(path, &st) != 0 ? errno == ENOENT : S_ISREG(st.st_mode);
    o->path = path;
    o->tmp[0] = '\0';
    if (atomic && (size_t)snprintf(o->tmp, sizeof o->tmp, "%s.tmp", path) >= sizeof o->tmp) {
        fprintf(stderr, "%s: %s: name too long\n", prog, path);
        return NULL;
    }
    o->f = fopen(atomic ? o->tmp : path, "w");
    if (!o->f) {
        fprintf(stderr, "%s: cannot write %s: %s\n", prog, atomic ? o->tmp : path,
                strerror(errno));
        o->tmp[0] = '\0';
    }
    return o->f;
}

int skc_cli_out_commit(struct skc_cli_out *o, const char *prog)
{
    if (!o->f)
        return 0;
    int bad = ferror(o->f) || fflush(o->f) != 0 || (o->tmp[0] && fsync(fileno(o->f)) != 0);
    int err = errno;
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (!bad && o->tmp[0] && rename(o->tmp, o->path) != 0)
        bad = 1, err = errno;
    if (bad) {
        fprintf(stderr, "%s: error writing %s: %s (the old file, if any, is as it was)\n", prog,
                o->path, strerror(err ? err : EIO));
        if (o->tmp[0])
            unlink(o->tmp);
        return -1;
    }
    return 0;
}

void skc_cli_out_abort(struct skc_cli_out *o)
{
    if (o->f)
        fclose(o->f);
    o->f = NULL;
    if (o->tmp[0])
        unlink(o->tmp);
}

void skc_cli_unused(const struct skc_stream *s, struct skc_unused *u)
{
    struct skc_driver_stats ds;
    skc_stream_stats(s, &ds);
    u->time_backwards = s->framer.backwards;
    u->duplicate_sensor = s->framer.duplicates;
    u->sensor_out_of_range = s->framer.out_of_range;
    u->bad_records = ds.bad_records;
}

volatile sig_atomic_t skc_cli_stop;

static void on_stop(int sig)
{
    skc_cli_stop = sig;
}

void skc_cli_catch_stop(int hangup)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    if (hangup)
        sigaction(SIGHUP, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
}

double skc_cli_mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
