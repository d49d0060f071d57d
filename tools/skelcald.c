/*
** skelcald: the capture daemon. Opens the tracker's serial port, runs the
** tracker's start-up dialogue, reads its records, feeds the calibrator and
** tells the operator what is happening in status lines (logfmt).
**
** One process, one thread, one poll loop. Signal handlers only set flags.
** A lost device is reported and retried with backoff; nothing accumulated is
** lost meanwhile. SIGINT / SIGTERM stop cleanly: final solve, report written
** atomically (temporary file, fsync, rename).
**
** Exit status:
**   0  stopped cleanly (signal, or end of a replay with --exit-on-hangup);
**      the report is written
**   1  runtime failure (report could not be written, no data at all)
**   2  usage error
**   3  the device could not be opened or configured within --retries
*/
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "apply.h"
#include "cli.h"
#include "options.h"
#include "replay.h"
#include "skelcal/calib.h"
#include "skelcal/capture.h"
#include "skelcal/checkpoint.h"
#include "skelcal/console.h"
#include "skelcal/hierarchy.h"
#include "skelcal/report.h"
#include "skelcal/serial.h"
#include "skelcal/skeleton.h"
#include "skelcal/stream.h"

static const char usage_head[] =
    "usage: skelcald --port PATH --tracker fob|fastrak|liberty [options]\n"
    "\n"
    "The skelcal capture daemon: reads a magnetic tracker over a serial port,\n"
    "calibrates the performer's skeleton while they move, and prints status lines.\n"
    "\n";
static const char usage_tail[] =
    "\n"
    "Exit status: 0 clean stop, 1 failure, 2 usage or the take's sensors are not\n"
    "the --skeleton's, 3 device unavailable.\n";
static char usage[8192]; /* usage_head, the option table, usage_tail */
static const struct skc_opt_prog cmdline = {
    "skelcald", usage_head, usage_tail, "options only, no argument", usage, sizeof usage};


static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- status output ---------------------------------------------------- */

#define MAX_CLIENTS 8

struct status_out {
    FILE *file;                /* stdout or an appended file */
    int listen_fd;             /* unix:PATH, else -1 */
    int client[MAX_CLIENTS];   /* connected readers, -1 free */
    char path[108];
    unsigned long dropped;     /* lines a slow socket reader missed */
};

static struct status_out out = {NULL, -1, {-1, -1, -1, -1, -1, -1, -1, -1}, "", 0};

static void emit(void *ctx, const char *line)
{
    (void)ctx;
    if (out.file) {
        fputs(line, out.file);
        fflush(out.file);
    }
    size_t n = strlen(line);
    for (int i = 0; i < MAX_CLIENTS; i++) {
        if (out.client[i] < 0)
            continue;
        ssize_t w = send(out.client[i], line, n, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (w == (ssize_t)n)
            continue;
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            out.dropped++;
            continue;
        }
        close(out.client[i]); /* gone, or a partial line: drop the reader */
        out.client[i] = -1;
    }
}

static int status_open(const char *spec)
{
    if (!spec || strcmp(spec, "-") == 0) {
        out.file = stdout;
        return 0;
    }
    if (strncmp(spec, "unix:", 5) != 0) {
        out.file = fopen(spec, "a");
        if (!out.file) {
            fprintf(stderr, "skelcald: --status %s: %s\n", spec, strerror(errno));
            return -1;
        }
        return 0;
    }
    struct sockaddr_un addr;
    memset(&addr, 0, sizeof addr);
    addr.sun_family = AF_UNIX;
    if (strlen(spec + 5) >= sizeof addr.sun_path) {
        fprintf(stderr, "skelcald: --status %s: path too long\n", spec);
        return -1;
    }
    strcpy(addr.sun_path, spec + 5);
    strcpy(out.path, spec + 5);
    out.listen_fd = socket(AF_UNIX, SOCK_STREAM, 0);
    unlink(addr.sun_path);
    if (out.listen_fd < 0 || bind(out.listen_fd, (struct sockaddr *)&addr, sizeof addr) != 0 ||
        listen(out.listen_fd, MAX_CLIENTS) != 0) {
        fprintf(stderr, "skelcald: --status %s: %s\n", spec, strerror(errno));
        return -1;
    }
    fcntl(out.listen_fd, F_SETFL, O_NONBLOCK);
    return 0;
}

static void status_accept(void)
{
    int fd = accept(out.listen_fd, NULL, NULL);
    if (fd < 0)
        return;
    for (int i = 0; i < MAX_CLIENTS; i++)
        if (out.client[i] < 0) {
            out.client[i] = fd;
            return;
        }
    close(fd);
}

static void status_close(void)
{
    for (int i = 0; i < MAX_CLIENTS; i++)
        if (out.client[i] >= 0)
            close(out.client[i]);
    if (out.listen_fd >= 0) {
        close(out.listen_fd);
        unlink(out.path);
    }
    if (out.file && out.file != stdout)
        fclose(out.file);
}

/* ---- the daemon --------------------------------------------------------- */

struct opts {
    const char *port, *tracker, *hierarchy, *root, *report, *capture, *status;
    const char *bvh, *residuals, *plots, *checkpoint, *skeleton;
    const char *sensors;
    unsigned baud;
    double solve_interval, scale, rate, done_sigma, checkpoint_interval;
    enum skc_hemisphere hemisphere;
    enum skc_serial_backend transport;
    long retries;
    int exit_on_hangup, no_slip, overwrite;
};

struct daemon {
    struct opts o;
    struct skc_serial port;
    int up;                   /* port open and streaming */
    double t0, next_retry, backoff;
    long failures;            /* reconnects failed in a row */
    FILE *capture;
    int capture_open_failed;  /* said once */
    int report_written;
    uint64_t frames_at_summary;
    double last_summary, last_checkpoint;
    double lost_at;           /* skc_cli_mono_s() when the device was last lost */
    double last_read_at;      /* skc_cli_mono_s() after the last read that had bytes */
    int gap_open;             /* 1: lost after bytes; the first bytes after the
                              ** reconnect measure the gap (count_gap) */
    int gap_mark;             /* the gap's restart in meta.restart, -1 = none */
    int resumed;              /* the accumulators came from a checkpoint */
    int checkpoint_kept_in_place; /* a refused one could not be moved aside */
    struct skc_watch watch;
    char started[32];
    struct skc_capture_meta meta; /* the capture's .meta as written */
    uint64_t capture_bytes;       /* bytes in the capture file */
    int rate_known;               /* the take's rate is the tracker's or the capture's */
};

static struct skc_calib cal;
static struct skc_stream stream;
static struct daemon d;

static void event_simple(const char *event, const char *k1, const char *v1, const char *k2,
                         const char *v2)
{
    struct skc_line l;
    skc_line_begin(&l, wall_s(), event);
    if (k1)
        skc_line_str(&l, k1, v1);
    if (k2)
        skc_line_str(&l, k2, v2);
    emit(NULL, skc_line_end(&l));
}

/* Wait for fd to be readable (or the stop flag), at most ms. 1 readable. */
static int wait_readable(int fd, int ms)
{
    struct pollfd p = {fd, POLLIN, 0};
    int r = poll(&p, 1, ms);
    return r > 0 && (p.revents & (POLLIN | POLLHUP | POLLERR));
}

/* The tracker's start-up dialogue, step by step (drivers/<tracker>.c says
** what to send and how many reply bytes to wait for). */
static int start_tracker(char *why, size_t cap)
{
    uint8_t reply[512];
    size_t reply_len = 0;
    /* each attempt talks from the first step with nothing learned: a parser
    ** left by a failed attempt (its error, the step it stopped at, a layout
    ** read from a late reply) would fail every retry or resume midway */
    if (skc_parser_init(&stream.parser, d.o.tracker, &stream.opts) != SKC_OK) {
        snprintf(why, cap, "unknown tracker %s", d.o.tracker);
        return -1;
    }
    for (int step = 0; step < 256 && !skc_cli_stop; step++) {
        struct skc_cmd cmd;
        memset(&cmd, 0, sizeof cmd);
        enum skc_step st = skc_parser_start(&stream.parser, reply, reply_len, &cmd);
        if (st == SKC_STEP_STREAMING)
            return 0;
        if (st == SKC_STEP_FAIL) {
            const char *e = skc_parser_error(&stream.parser);
            snprintf(why, cap, "%s", e ? e : "start-up refused");
            return -1;
        }
        if (cmd.flush_input)
            skc_serial_flush_input(&d.port);
        if (cmd.out_len && skc_serial_write(&d.port, cmd.out, cmd.out_len, 1000) != SKC_OK) {
            snprintf(why, cap, "%s", d.port.error);
            return -1;
        }
        reply_len = 0;
        double deadline = skc_cli_mono_s() + cmd.wait_ms / 1000.0;
        size_t want = cmd.reply_len < sizeof reply ? cmd.reply_len : sizeof reply;
        if (!want) {
            /* a pause, not a reply: bytes arriving now (the stream, once it
            ** is started) are left for the main loop */
            while (!skc_cli_stop && skc_cli_mono_s() < deadline) {
                double left = deadline - skc_cli_mono_s();
                struct timespec ts = {0, (long)(fmin(left, 0.05) * 1e9)};
                nanosleep(&ts, NULL);
            }
            continue;
        }
        while (!skc_cli_stop) {
            double left = deadline - skc_cli_mono_s();
            if (left <= 0.0 || (want && reply_len >= want))
                break;
            if (!wait_readable(d.port.fd, (int)(left * 1000.0) + 1))
                continue;
            size_t got = 0;
            size_t room = (want ? want : sizeof reply) - reply_len;
            if (skc_serial_read(&d.port, reply + reply_len, room, &got) != SKC_OK) {
                snprintf(why, cap, "%s", d.port.error);
                return -1;
            }
            reply_len += got;
        }
        /* a short reply goes to the driver as it is: it knows which steps
        ** matter and says why in words (cable, baud, FLY switch, RTS) */
    }
    snprintf(why, cap, "start-up interrupted");
    return -1;
}

static int write_capture_meta(int learned_now);
static void mark_restart(void);

/* The capture and its .meta are written from the first byte from the
** tracker on, so a daemon that never gets its device leaves an older pair
** alone; a resumed take goes on in the same capture, its new bytes marked as
** a restart of the parser. */
static void open_capture(void)
{
    if (!d.o.capture || d.capture || d.capture_open_failed)
        return;
    d.capture = fopen(d.o.capture, d.resumed ? "ab" : "wb");
    if (!d.capture) {
        d.capture_open_failed = 1;
        event_simple("warning", "what", "cannot write the capture", "reason", strerror(errno));
        return;
    }
    struct stat sb;
    if (d.resumed && fstat(fileno(d.capture), &sb) == 0 && sb.st_size > 0) {
        d.capture_bytes = (uint64_t)sb.st_size;
        mark_restart(); /* the new bytes start afresh after the old */
    }
    if (write_capture_meta(1) != 0)
        event_simple("warning", "what", "cannot write the capture's .meta", "path", d.o.capture);
}

/* OUT.meta beside the capture: what start-up learned, filled in at every
** connect (a hang-up resets the parser, the .meta keeps it), and the
** restart marks; rewritten at each connect and each restart. */
static int write_capture_meta(int learned_now)
{
    char path[4096];
    snprintf(path, sizeof path, "%s.meta", d.o.capture);
    struct skc_capture_meta *m = &d.meta;
    if (learned_now) {
        struct skc_driver_stats ds;
        skc_stream_stats(&stream, &ds);
        snprintf(m->tracker, sizeof m->tracker, "%s", d.o.tracker);
        snprintf(m->sensors, sizeof m->sensors, "%s", d.o.sensors ? d.o.sensors : "");
        struct skc_driver_opts learned;
        skc_parser_learned(&stream.parser, &stream.opts, &learned);
        m->scale_in = ds.scale_in > 0 ? ds.scale_in : d.o.scale;
        m->rate_hz = stream.rate_hz;
        memcpy(m->fob_address, learned.fob_address, sizeof m->fob_address);
        snprintf(m->started, sizeof m->started, "%s", d.started);
        snprintf(m->port, sizeof m->port, "%s", d.o.port);
    }
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    skc_status st = skc_capture_meta_write(f, m);
    return fclose(f) != 0 || st != SKC_OK ? -1 : 0;
}

/* The live parser starts afresh at this byte of the capture: marked, so
** that a replay frames the bytes alike. */
static void mark_restart(void)
{
    if (!d.capture)
        return;
    if (d.meta.n_restarts >= SKC_CAPTURE_RESTARTS) {
        event_simple("warning", "what", "too many restarts to mark in the capture's .meta",
                     "path", d.o.capture);
        return;
    }
    d.meta.restart[d.meta.n_restarts++] = d.capture_bytes;
    if (write_capture_meta(0) != 0)
        event_simple("warning", "what", "cannot write the capture's .meta", "path", d.o.capture);
}

static void connect_port(void)
{
    char why[320];
    skc_status st = skc_serial_open(&d.port, d.o.port, d.o.baud, d.o.transport);
    if (st == SKC_OK && start_tracker(why, sizeof why) == 0) {
        struct skc_driver_stats ds;
        skc_stream_stats(&stream, &ds);
        /* the rate the tracker says it runs at, before this process has
        ** timed frames by another: the .meta holds one rate for the whole
        ** capture, so a take that switched rates at a reconnect (a reply
        ** read late, now or at the first connect) would replay otherwise
        ** than it ran */
        if (d.o.rate <= 0 && ds.rate_hz > 0 && !d.rate_known &&
            (stream.ticks == 0 || stream.gaps == 0)) {
            stream.rate_hz = ds.rate_hz;
            d.rate_known = 1;
        }
        if (d.capture && write_capture_meta(1) != 0)
            event_simple("warning", "what", "cannot write the capture's .meta", "path",
                         d.o.capture);
        d.up = 1;
        d.failures = 0;
        d.backoff = 0.5;
        struct skc_line l;
        int back = d.watch.solved || cal.frames;
        skc_line_begin(&l, wall_s(), back ? "device_back" : "device_up");
        skc_line_str(&l, "port", d.o.port);
        skc_line_str(&l, "tracker", stream.parser.drv->title);
        if (back && stream.gaps) {
            /* the take's clock runs on across the gap: where it is, and how
            ** long the tracker was away by the wall clock */
            char at[32], gap[32];
            snprintf(at, sizeof at, "%.6f", stream.gap_take_s);
            snprintf(gap, sizeof gap, "%.3f", skc_cli_mono_s() - d.lost_at);
            skc_line_str(&l, "take_s", at);
            if (d.lost_at > 0) /* lost in this process, not before a resume */
                skc_line_str(&l, "gap_s", gap);
        }
        emit(NULL, skc_line_end(&l));
        return;
    }
    if (st != SKC_OK)
        snprintf(why, sizeof why, "%s", d.port.error);
    skc_serial_close(&d.port);
    d.failures++;
    char retry[32];
    snprintf(retry, sizeof retry, "%.1f", d.backoff);
    struct skc_line l;
    skc_line_begin(&l, wall_s(), "device_unavailable");
    skc_line_str(&l, "port", d.o.port);
    skc_line_str(&l, "reason", why);
    skc_line_int(&l, "attempt", d.failures);
    skc_line_str(&l, "retry_s", retry);
    emit(NULL, skc_line_end(&l));
    d.next_retry = skc_cli_mono_s() + d.backoff;
    d.backoff = d.backoff * 2.0 > 10.0 ? 10.0 : d.backoff * 2.0;
}

static void lose_port(const char *why)
{
    skc_serial_close(&d.port);
    d.up = 0;
    d.lost_at = skc_cli_mono_s();
    event_simple("device_lost", "port", d.o.port, "reason", why);
    if (skc_stream_restart(&stream, skc_cli_mono_s() - d.t0) != SKC_OK)
        event_simple("warning", "what", "parser restart failed", NULL, NULL);
    int marks = d.meta.n_restarts;
    mark_restart();
    d.gap_open = d.last_read_at > 0.0;
    d.gap_mark = d.meta.n_restarts > marks ? d.meta.n_restarts - 1 : -1;
    d.next_retry = skc_cli_mono_s() + d.backoff;
}

/* The first bytes since a reconnect arrived at now: a tracker without a
** counter of its own (FOB, Fastrak) sampled on while nobody read, and the
** only measure of how long is the wall clock, taken once here: the first
** frame after the gap is round(gap x rate) frames after the last before it,
** the gap from the arrival of the one to that of the other. The count goes
** into the take's clock and the capture's .meta, so every replay of the
** capture (skelcal-solve, the end-of-take pass, a resumed take) counts the
** same frames. */
static void count_gap(double now)
{
    d.gap_open = 0;
    double gap = now - d.last_read_at;
    long long n = llround(gap * stream.rate_hz) - 1;
    skc_stream_gap(&stream, n > 0 ? (uint64_t)n : 0);
    if (stream.stamped)
        return; /* the tracker's own time stamps carry the gap */
    if (d.gap_mark >= 0 && d.capture) {
        d.meta.gap_frames[d.gap_mark] = stream.gap_frames;
        if (write_capture_meta(0) != 0)
            event_simple("warning", "what", "cannot write the capture's .meta", "path",
                         d.o.capture);
    }
    char at[32], g[32];
    snprintf(at, sizeof at, "%.6f", stream.rate_hz > 0.0 ? (double)stream.ticks / stream.rate_hz
                                                         : 0.0);
    snprintf(g, sizeof g, "%.3f", gap);
    struct skc_line l;
    skc_line_begin(&l, wall_s(), "clock_gap");
    skc_line_int(&l, "frames", (long long)stream.gap_frames);
    skc_line_int(&l, "frames_read", (long long)stream.frames);
    skc_line_str(&l, "gap_s", g);
    skc_line_str(&l, "take_s", at);
    emit(NULL, skc_line_end(&l));
}

/* After a solve the stream ran on the take's cadence (or the final one). */
/* ---- a take through a skeleton (--skeleton) -------------------------------
** No fitting: cal is the take on the skeleton's sensors and tree (as
** skelcal-solve --skeleton sets it up), each frame's residuals against the
** skeleton are counted as they come, each solve checks the take's centres
** against the skeleton's, and the end writes what skelcal-solve --skeleton
** writes of the capture. */
static struct skc_calib skel;
static struct skc_apply apply;
static struct skc_replay_out live_fit;
static int moved_run[SKC_MAX_SENSORS], moved_said[SKC_MAX_SENSORS];

static int load_skeleton(const char *const *names, int n)
{
    static char text[1 << 20];
    size_t len;
    char err[4400];
    if (skc_cli_slurp(d.o.skeleton, text, sizeof text, &len) != 0)
        return 1;
    if (skc_skeleton_parse(&skel, text, len, err, sizeof err) != SKC_OK) {
        fprintf(stderr, "skelcald: --skeleton %s: %s\n", d.o.skeleton, err);
        return 1;
    }
    int rc = skc_apply_begin(&cal, &skel, names, n, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "skelcald: --skeleton %s: --sensors: %s\n", d.o.skeleton, err);
        return rc == -2 ? 2 : 1;
    }
    return 0;
}

static void on_frame_fit(void *ctx, const struct skc_frame *f)
{
    static int foreign_said;
    (void)ctx;
    if (cal.n > skel.n && !foreign_said) {
        foreign_said = 1;
        event_simple("warning", "what", "a sensor not in the skeleton: the take will not be "
                     "written through it", "sensor", cal.sensor[skel.n].name);
    }
    if (cal.last_present)
        skc_replay_stats_frame(&live_fit, &skel, &cal, f->time_s);
}

static void say_moved(const struct skc_apply_moved *mv, const char *when)
{
    struct skc_line l;
    skc_line_begin(&l, wall_s(), "sensor_moved");
    skc_line_str(&l, "sensor", skel.sensor[mv->sensor].name);
    skc_line_num(&l, "shift_mm", 1e3 * mv->shift_m, 1);
    skc_line_vec(&l, "shift_sensor_mm", mv->shift, 1e3, 1);
    skc_line_str(&l, "seen", when);
    skc_line_str(&l, "advice", "skelcal-solve --skeleton --reestimate on the capture "
                 "re-estimates its placement");
    emit(NULL, skc_line_end(&l));
}

/* The take so far against the skeleton (cal solved: its pair terms folded).
** A sensor is named once it is found moved in SKC_MOVED_PERSIST checks in a
** row. */
static void fit_check(void)
{
    apply.take = cal;
    skc_apply_check(&apply, &skel, 0);
    int now[SKC_MAX_SENSORS] = {0};
    for (int m = 0; m < apply.n_moved; m++)
        now[apply.moved[m].sensor] = 1;
    for (int m = 0; m < apply.n_moved; m++) {
        int s = apply.moved[m].sensor;
        if (++moved_run[s] >= SKC_MOVED_PERSIST && !moved_said[s]) {
            moved_said[s] = 1;
            say_moved(&apply.moved[m], "persistently");
        }
    }
    for (int s = 0; s < SKC_MAX_SENSORS; s++)
        if (!now[s])
            moved_run[s] = 0;
}

/* Per joint: how well the take so far fits the skeleton. */
static void fit_lines(void)
{
    double t = wall_s();
    for (int k = 0; k < skel.n; k++) {
        const struct skc_apply_joint *j = &apply.j[k];
        if (j->child < 0 || j->frames == 0) /* no data, or no check yet */
            continue;
        struct skc_line l;
        skc_line_begin(&l, t, "joint_fit");
        skc_line_str(&l, "joint", skel.sensor[k].name);
        skc_line_str(&l, "parent", skel.sensor[j->parent].name);
        skc_line_int(&l, "frames", (long long)live_fit.j_frames[k]);
        skc_line_num(&l, "rms_mm", 1e3 * skc_apply_rms(&live_fit, k), 2);
        skc_line_num(&l, "max_mm", 1e3 * live_fit.j_max_m[k], 2);
        skc_line_num(&l, "worst_s", live_fit.j_worst_s[k], 3);
        double dc = sqrt(j->dc[0] * j->dc[0] + j->dc[1] * j->dc[1] + j->dc[2] * j->dc[2]);
        double dl = sqrt(j->dl[0] * j->dl[0] + j->dl[1] * j->dl[1] + j->dl[2] * j->dl[2]);
        skc_line_num(&l, "shift_mm", 1e3 * fmax(dc, dl), 2);
        skc_line_num(&l, "tol_mm", 1e3 * j->tol_m, 2);
        skc_line_str(&l, "fits", j->fits ? "yes" : "no");
        emit(NULL, skc_line_end(&l));
    }
}

/* The end of the take: its final check, the moved sensors not yet named;
** skel then describes the take through it (skc_apply_counts). 0, or -1 with
** the take refused (exit code in *code). */
static int fit_end(int *code)
{
    char err[4400];
    apply.take = cal;
    apply.n_moved = 0;
    int rc = skc_apply_end(&apply, &skel, d.o.capture ? d.o.capture : d.o.port, err, sizeof err);
    if (rc != 0) {
        event_simple("warning", "what", "the take does not fit the skeleton", "why", err);
        fprintf(stderr, "skelcald: --skeleton %s: %s\n", d.o.skeleton, err);
        *code = rc == -2 ? 2 : 1;
        return -1;
    }
    skc_apply_check(&apply, &skel, 0);
    for (int m = 0; m < apply.n_moved; m++)
        if (!moved_said[apply.moved[m].sensor])
            say_moved(&apply.moved[m], "at_end");
    skc_apply_counts(&skel, &apply.take);
    skc_cli_unused(&stream, &apply.unused);
    return 0;
}

static void on_solve(void *ctx, skc_status st)
{
    (void)ctx;
    if (st != SKC_OK) {
        event_simple("warning", "what", "solve failed", NULL, NULL);
        return;
    }
    if (d.o.skeleton)
        fit_check();
    else
        skc_console_events(&d.watch, &cal, wall_s(), emit, NULL);
}

static void solve_and_report(void)
{
    if (cal.n == 0)
        return;
    on_solve(NULL, skc_calib_solve(&cal));
}

static void summary(double now)
{
    struct skc_driver_stats ds;
    skc_stream_stats(&stream, &ds);
    struct skc_console_stats cs = {0};
    cs.elapsed_s = now - d.t0;
    double dt = now - d.last_summary;
    cs.rate_hz = dt > 0 ? (double)(cal.frames - d.frames_at_summary) / dt : 0.0;
    cs.bytes = ds.bytes;
    cs.bad_records = ds.bad_records;
    cs.skipped = ds.skipped;
    cs.backwards = stream.framer.backwards;
    cs.duplicates = stream.framer.duplicates;
    cs.device_up = d.up;
    cs.tracker = d.o.tracker;
    struct skc_line l;
    double t = wall_s();
    skc_console_summary(&l, &cal, &cs, &d.watch, t);
    emit(NULL, skc_line_end(&l));
    if (d.o.skeleton)
        fit_lines();
    else
        skc_console_joints(&d.watch, &cal, t, emit, NULL);
    d.frames_at_summary = cal.frames;
    d.last_summary = now;
}

/* A path the atomic write (temporary file, rename) may replace: a regular
** file or nothing yet. Renaming over /dev/stdout or a FIFO would replace the
** device node itself (as root, /dev/null), so those are written in place. */
static int replaceable(const char *path)
{
    struct stat st;
    return stat(path, &st) != 0 ? errno == ENOENT : S_ISREG(st.st_mode);
}

/* What the take brought against the hierarchy: said in status lines, and
** kept in the report. */
static char take_warn[2][320];
static const char *take_warning[2] = {take_warn[0], take_warn[1]};
static int n_take_warnings;

static void check_take(void)
{
    skc_status st = skc_hierarchy_check(&cal, 1, take_warn[0], sizeof take_warn[0],
                                        take_warn[1], sizeof take_warn[1]);
    (void)st; /* at the end of a take, a mismatch is a warning: the data are kept */
    for (int i = 0; i < 2; i++)
        if (take_warn[i][0]) {
            take_warning[n_take_warnings++] = take_warn[i];
            event_simple("warning", "what", take_warn[i], "path", d.o.hierarchy);
        }
}

/* Write the report atomically: a temporary file beside it, fsync, rename
** (in place when it is not a regular file: see replaceable). */
static int write_report(void)
{
    if (!d.o.report)
        return 0;
    if (!cal.solved || cal.frames == 0) {
        fprintf(stderr, "skelcald: report not written (%s): %s left as it was\n",
                cal.frames ? "nothing was solved" : "no frames", d.o.report);
        return -1;
    }
    char frames[32], dur[32], baud[16];
    snprintf(frames, sizeof frames, "%llu", (unsigned long long)cal.frames);
    snprintf(dur, sizeof dur, "%.3f", skc_cli_mono_s() - d.t0);
    snprintf(baud, sizeof baud, "%u", d.o.baud);
    char every[32];
    snprintf(every, sizeof every, "%.17g", d.o.solve_interval);
    const struct skc_kv prov[] = {{"program", "skelcald", 0}, {"port", d.o.port, 0},
                                  {"tracker", d.o.tracker, 0}, {"baud", baud, 1},
                                  {"started", d.started, 0}, {"duration_s", dur, 1},
                                  {"frames", frames, 1},
                                  {"resumed_from", d.resumed ? d.o.checkpoint : "-", 0}};
    const struct skc_kv set[] = {{"hierarchy", d.o.skeleton ? "skeleton"
                                               : d.o.hierarchy ? d.o.hierarchy : "inferred", 0},
                                 {"root", d.o.root ? d.o.root : "centre", 0},
                                 {"sensors", d.o.sensors ? d.o.sensors : "s1..", 0},
                                 {"solve_interval_s", every, 1},
                                 {"skeleton", d.o.skeleton, 0}};
    struct skc_unused unused;
    skc_cli_unused(&stream, &unused);
    struct skc_report_meta meta = {prov, 8, set, d.o.skeleton ? 5 : 4, &unused, take_warning,
                                   n_take_warnings};
    struct skc_cli_out o;
    FILE *f = skc_cli_out_open(&o, "skelcald", d.o.report);
    if (!f)
        return -1;
    const struct skc_apply_fit fit = {&apply, &live_fit, &skel};
    if ((d.o.skeleton ? skc_report_json_extra(f, &skel, &meta, skc_apply_fit_json, &fit)
                      : skc_report_json(f, &cal, &meta)) != SKC_OK) {
        fprintf(stderr, "skelcald: error writing %s\n", d.o.report);
        skc_cli_out_abort(&o);
        return -1;
    }
    if (skc_cli_out_commit(&o, "skelcald") != 0)
        return -1;
    d.report_written = 1;
    return 0;
}

/* ---- checkpoints ---------------------------------------------------------- */

static uint8_t ckpt_buf[1 << 20];

/* fsync the directory holding path, so a rename in it is durable. */
static void sync_dir(const char *path)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *(slash == dir ? slash + 1 : slash) = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    int fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

/* The tracker settings a checkpoint belongs to: another tracker, or another
** scale or rate asked for, is another take. */
static void session_of(char *s, size_t cap)
{
    snprintf(s, cap, "tracker=%s scale_in=%g rate_hz=%g", d.o.tracker, d.o.scale, d.o.rate);
}

/* Save: image, temporary file, fsync, rename, fsync of the directory. */
static int save_checkpoint(void)
{
    if (!d.o.checkpoint || cal.frames == 0)
        return 0; /* nothing to resume: an older checkpoint is not replaced by an empty one */
    if (d.checkpoint_kept_in_place) {
        event_simple("warning", "what", "checkpoint not written: a refused one is in its place",
                     "path", d.o.checkpoint);
        return -1;
    }
    size_t len;
    char session[SKC_CHECKPOINT_SESSION_MAX + 1];
    session_of(session, sizeof session);
    if (skc_checkpoint_encode_session(&cal, session, ckpt_buf, sizeof ckpt_buf, &len) != SKC_OK) {
        event_simple("warning", "what", "checkpoint too large", NULL, NULL);
        return -1;
    }
    if (d.capture) { /* the capture must hold at least what the checkpoint counts */
        fflush(d.capture);
        fsync(fileno(d.capture));
    }
    if (!replaceable(d.o.checkpoint)) {
        event_simple("warning", "what", "checkpoint not written: not a regular file", "path",
                     d.o.checkpoint);
        return -1;
    }
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp", d.o.checkpoint);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int bad = fd < 0;
    for (size_t off = 0; !bad && off < len;) {
        ssize_t w = write(fd, ckpt_buf + off, len - off);
        if (w < 0 && errno == EINTR)
            continue;
        bad = w <= 0;
        off += w > 0 ? (size_t)w : 0;
    }
    bad |= fd >= 0 && fsync(fd) != 0;
    if (fd >= 0)
        bad |= close(fd) != 0;
    if (bad || rename(tmp, d.o.checkpoint) != 0) {
        event_simple("warning", "what", "checkpoint not written", "reason", strerror(errno));
        unlink(tmp);
        return -1;
    }
    sync_dir(d.o.checkpoint);
    return 0;
}

/* Move path to the first free name of path.refused, path.refused.2, ...:
** never over an earlier one (link fails on a name taken; where there are no
** hard links, rename to a name seen free). 0, or -1 (left where it is). */
static int keep_aside(const char *path, char *aside, size_t cap)
{
    for (int k = 1; k < 1000; k++) {
        if (k == 1)
            snprintf(aside, cap, "%s.refused", path);
        else
            snprintf(aside, cap, "%s.refused.%d", path, k);
        if (link(path, aside) == 0)
            return unlink(path) == 0 ? 0 : -1;
        if (errno == EEXIST)
            continue;
        if (access(aside, F_OK) != 0 && errno == ENOENT)
            return rename(path, aside) == 0 ? 0 : -1;
        return -1;
    }
    return -1;
}

/* Resume from the checkpoint, if there is one and it is this session's. */
static void load_checkpoint(void)
{
    static struct skc_calib loaded;
    char err[640];
    if (!d.o.checkpoint)
        return;
    int fd = open(d.o.checkpoint, O_RDONLY);
    if (fd < 0) {
        if (errno != ENOENT)
            event_simple("checkpoint_refused", "path", d.o.checkpoint, "reason", strerror(errno));
        return;
    }
    size_t len = 0;
    ssize_t r;
    while (len < sizeof ckpt_buf &&
           ((r = read(fd, ckpt_buf + len, sizeof ckpt_buf - len)) > 0 || (r < 0 && errno == EINTR)))
        len += r > 0 ? (size_t)r : 0;
    close(fd);
    char theirs[SKC_CHECKPOINT_SESSION_MAX + 1], ours[SKC_CHECKPOINT_SESSION_MAX + 1];
    session_of(ours, sizeof ours);
    skc_status st = skc_checkpoint_decode_session(ckpt_buf, len, &loaded, theirs, err, sizeof err);
    if (st == SKC_OK)
        st = skc_checkpoint_match(&loaded, &cal, err, sizeof err);
    if (st == SKC_OK && strcmp(theirs, ours) != 0) {
        snprintf(err, sizeof err, "checkpoint's tracker settings (%s) are not this session's (%s)",
                 theirs, ours);
        st = SKC_ERR_ARG;
    }
    if (st != SKC_OK) {
        /* never loaded: kept aside for whoever wants to look, and a new take */
        char aside[4200];
        if (!replaceable(d.o.checkpoint) || keep_aside(d.o.checkpoint, aside, sizeof aside) != 0)
            d.checkpoint_kept_in_place = 1; /* left where it is: never saved over */
        if (d.checkpoint_kept_in_place)
            snprintf(aside, sizeof aside, "-");
        struct skc_line l;
        skc_line_begin(&l, wall_s(), "checkpoint_refused");
        skc_line_str(&l, "path", d.o.checkpoint);
        skc_line_str(&l, "reason", err);
        skc_line_str(&l, "kept_as", aside);
        emit(NULL, skc_line_end(&l));
        return;
    }
    int slip = cal.slip.enabled, root = cal.root_wanted;
    cal = loaded;
    cal.slip.enabled = slip;
    cal.root_wanted = root;
    d.resumed = 1;
    struct skc_line l;
    skc_line_begin(&l, wall_s(), "checkpoint_loaded");
    skc_line_str(&l, "path", d.o.checkpoint);
    skc_line_int(&l, "frames", (long long)cal.frames);
    skc_line_int(&l, "slips", (long long)cal.slip.events);
    emit(NULL, skc_line_end(&l));
}

/* BVH, residual log and plots: a second pass over the capture. */
/* The end of the take looks back over the capture with the final fit: slips
** before the watch armed (tools/replay.h), reported like live ones. */
static int look_back(void)
{
    if (!d.o.capture || !cal.solved || cal.frames == 0 || d.o.no_slip || d.o.skeleton)
        return 0;
    static struct skc_capture_meta m;
    char err[4400];
    enum skc_replay_meta_status rc = skc_replay_meta(d.o.capture, &m, err, sizeof err);
    if (rc != SKC_META_READ) {
        if (rc == SKC_META_NONE)
            snprintf(err, sizeof err, "%s.meta: missing", d.o.capture);
        event_simple("warning", "what", "no look-back over the take", "why", err);
        return -1;
    }
    static char names_buf[2048];
    const char *names[SKC_MAX_SENSORS];
    int n = skc_cli_split(m.sensors[0] ? m.sensors : NULL, names_buf, sizeof names_buf, names,
                          SKC_MAX_SENSORS);
    struct skc_driver_opts dopt;
    skc_replay_opts(&m, &dopt);
    static double was_s[SKC_MAX_SLIPS];
    int live = cal.slip.n_events;
    for (int e = 0; e < live; e++)
        was_s[e] = cal.slip.ev[e].time_s;
    int changed = skc_replay_lookback(d.o.capture, &m, m.tracker, &dopt, names, n > 0 ? n : 0,
                                      m.rate_hz, &cal, err, sizeof err);
    if (changed < 0) {
        event_simple("warning", "what", "no look-back over the take", "why", err);
        return -1;
    }
    /* a live slip dated back to its onset: the time its line gave was when
    ** it was seen */
    for (int e = 0; e < live; e++) {
        const struct skc_slip_event *ev = &cal.slip.ev[e];
        if (ev->time_s == was_s[e])
            continue;
        struct skc_line l;
        skc_line_begin(&l, wall_s(), "slip_located");
        skc_line_str(&l, "sensor", cal.sensor[ev->sensor].name);
        skc_line_num(&l, "time_s", ev->time_s, 2);
        skc_line_num(&l, "was_s", was_s[e], 2);
        skc_line_num(&l, "shift_mm", 1e3 * ev->shift_m, 1);
        skc_line_str(&l, "action", "dated back looking over the take; its joints refitted from "
                                   "there");
        emit(NULL, skc_line_end(&l));
    }
    skc_console_events(&d.watch, &cal, wall_s(), emit, NULL);
    if (changed > 0) /* refitted joints: the last summary is the report's */
        summary(skc_cli_mono_s());
    return 0;
}

static int write_outputs(const char *argv0)
{
    static char res_default[4200];
    const char *residuals = d.o.residuals;
    if (!d.o.bvh && !residuals && !d.o.plots)
        return 0;
    if (d.o.plots && !residuals) {
        if (mkdir(d.o.plots, 0777) != 0 && errno != EEXIST) {
            fprintf(stderr, "skelcald: cannot make %s: %s\n", d.o.plots, strerror(errno));
            return -1;
        }
        snprintf(res_default, sizeof res_default, "%s/residuals.csv", d.o.plots);
        residuals = res_default;
    }
    struct skc_replay_out ro = {0};
    struct skc_cli_out ob = {0}, orr = {0};
    ro.bvh_scale = 100.0;
    if (d.o.bvh && !(ro.bvh = skc_cli_out_open(&ob, "skelcald", d.o.bvh)))
        return -1;
    if (residuals && !(ro.residuals = skc_cli_out_open(&orr, "skelcald", residuals))) {
        skc_cli_out_abort(&ob);
        return -1;
    }
    /* the capture's .meta, as start-up wrote it: the parser that read the
    ** port may since have been reset by a hang-up and forgotten it */
    static struct skc_capture_meta m;
    char err[4400];
    enum skc_replay_meta_status have = skc_replay_meta(d.o.capture, &m, err, sizeof err);
    if (have == SKC_META_NONE)
        snprintf(err, sizeof err, "%s.meta: missing", d.o.capture);
    static char names_buf[2048];
    const char *names[SKC_MAX_SENSORS];
    int n = skc_cli_split(m.sensors[0] ? m.sensors : NULL, names_buf, sizeof names_buf, names,
                          SKC_MAX_SENSORS);
    struct skc_driver_opts dopt;
    skc_replay_opts(&m, &dopt);
    int rc = -1;
    if (have == SKC_META_READ)
        rc = skc_replay(d.o.capture, &m, m.tracker, &dopt, names, n > 0 ? n : 0, m.rate_hz,
                        d.o.skeleton ? &skel : &cal, &ro, err, sizeof err);
    if (rc == 0 && d.o.bvh && ro.bvh_frames == 0)
        rc = -1, snprintf(err, sizeof err, "%s: no frame for the BVH", d.o.capture);
    if (rc != 0) {
        fprintf(stderr, "skelcald: %s; the BVH and residual log left as they were\n", err);
        skc_cli_out_abort(&ob);
        skc_cli_out_abort(&orr);
        return -1;
    }
    if (skc_cli_out_commit(&ob, "skelcald") != 0) {
        skc_cli_out_abort(&orr);
        return -1;
    }
    if (skc_cli_out_commit(&orr, "skelcald") != 0)
        return -1;
    struct skc_line l;
    skc_line_begin(&l, wall_s(), "outputs");
    if (d.o.bvh)
        skc_line_str(&l, "bvh", d.o.bvh);
    if (residuals)
        skc_line_str(&l, "residuals", residuals);
    if (d.o.plots) {
        char *args[] = {NULL, (char *)residuals, (char *)d.o.plots, NULL};
        if (skc_cli_run_sibling(argv0, "skelcal-plot", args) != 0) {
            fprintf(stderr, "skelcald: the plots failed\n");
            return -1;
        }
        skc_line_str(&l, "plots", d.o.plots);
    }
    emit(NULL, skc_line_end(&l));
    return 0;
}

static int parse_args(int argc, char **argv, struct opts *o)
{
    memset(o, 0, sizeof *o);
    o->solve_interval = 1.0;
    o->retries = -1;
    const char *baud = NULL, *solve = NULL, *scale = NULL, *hemi = NULL, *rate = NULL, *transport = NULL;
    const char *retries = NULL, *done = NULL, *ckpt = NULL;
    const struct skc_opt options[] = {
        {"--port", 0, "PATH", "serial port (/dev/ttyUSB0, /dev/ttyS0) or a pty", &o->port, NULL},
        {"--tracker", 0, "T", "fob (Flock of Birds), fastrak, liberty", &o->tracker, NULL},
        {"--baud", 0, "N", "line speed (default: the tracker's usual)", &baud, NULL},
        {"--sensors", 0, "A,B,..", "body names of birds / stations 1, 2, ... (default s1..)",
         &o->sensors, NULL},
        {"--hierarchy", 0, "FILE", "the hierarchy, 'name parent' per line ('-' for the root)",
         &o->hierarchy, NULL},
        {"--root", 0, "NAME", "infer the hierarchy, rooted at NAME (default: centre)", &o->root,
         NULL},
        {"--skeleton", 0, "REPORT",
         "no fitting: the take through the skeleton of an earlier\n"
         "report (JSON v1); status lines say per joint how well it\n"
         "still fits and name a sensor moved on the body; the\n"
         "report, BVH and residuals are those of the take through it",
         &o->skeleton, NULL},
        {"--report", 0, "OUT", "write the report (JSON v1) there at the end", &o->report, NULL},
        {"--capture", 0, "OUT",
         "record the raw byte stream (and OUT.meta) for offline\n"
         "re-processing with skelcal-solve; an existing OUT is\n"
         "refused (a previous take) unless resumed or --overwrite",
         &o->capture, NULL},
        {"--overwrite", 0, NULL, "replace an existing --capture (once the device is up)", NULL,
         &o->overwrite},
        {"--bvh", 0, "OUT", "at the end, the motion through the fitted skeleton (BVH)", &o->bvh,
         NULL},
        {"--residuals", 0, "OUT",
         "at the end, the residual log (CSV); both need --capture:\n"
         "the daemon keeps no frames, it reads its capture again",
         &o->residuals, NULL},
        {"--plots", 0, "DIR",
         "at the end, residual plots (PNG, gnuplot); implies a\n"
         "residual log (DIR/residuals.csv if none given)",
         &o->plots, NULL},
        {"--checkpoint", 0, "FILE",
         "save the accumulators there every few seconds and at the\n"
         "end; at start, resume from it (a corrupt or foreign one\n"
         "is refused, renamed FILE.refused, and the take starts anew)",
         &o->checkpoint, NULL},
        {"--checkpoint-interval", 0, "S", "seconds between checkpoints (default 5)", &ckpt, NULL},
        {"--status", 0, "OUT",
         "status lines to OUT: '-' (stdout, default), a file\n"
         "(appended), or unix:PATH (a local socket to connect to)",
         &o->status, NULL},
        {"--solve-interval", 0, "S", "seconds between solves (default 1)", &solve, NULL},
        {"--done-mm", 0, "MM", "a joint is done when its centre is known to MM (default 2)",
         &done, NULL},
        {"--no-slip", 0, NULL, "do not watch for sensor slip", NULL, &o->no_slip},
        {"--scale", 0, "IN",
         "Flock of Birds position scale 36, 72 or 144 (default:\n"
         "read from the tracker)",
         &scale, NULL},
        {"--hemisphere", 0, "H",
         "+x, -x, +y, -y, +z or -z: the half-space around the\n"
         "transmitter the sensors are in (default +x)",
         &hemi, NULL},
        {"--rate", 0, "HZ", "frame rate for time stamps (default: the tracker's)", &rate, NULL},
        {"--transport", 0, "T", "auto (default), sp (libserialport) or fd (termios)",
         &transport, NULL},
        {"--retries", 0, "N", "give up after N failed reconnects (default: never)", &retries,
         NULL},
        {"--exit-on-hangup", 0, NULL, "a hang-up ends the take (replays); default: reconnect",
         NULL, &o->exit_on_hangup},
        {"--help", 'h', NULL, "this text", NULL, NULL},
    };
    int n_pos = 0;
    int rc = skc_opt_parse(&cmdline, options, SKC_OPT_N(options), argc, argv, NULL, 0, &n_pos);
    if (rc == 0)
        exit(0);
    if (rc != SKC_OPT_GO)
        return rc;
    if (!o->port || !o->tracker)
        return skc_cli_usage("skelcald", usage, "--port and --tracker are required");
    if (!skc_driver_is_tracker(skc_driver_find(o->tracker)))
        return skc_cli_usage("skelcald", usage, "--tracker %s: not fob, fastrak or liberty",
                             o->tracker);
    if (o->hierarchy && o->root)
        return skc_cli_usage("skelcald", usage, "--hierarchy and --root exclude each other");
    if (o->skeleton && (o->hierarchy || o->root))
        return skc_cli_usage("skelcald", usage,
                             "--skeleton brings its hierarchy: no --hierarchy or --root");
    if (o->skeleton && o->checkpoint)
        return skc_cli_usage("skelcald", usage,
                             "--skeleton and --checkpoint exclude each other (a take through a "
                             "skeleton is not resumed)");
    if ((o->bvh || o->residuals || o->plots) && !o->capture)
        return skc_cli_usage("skelcald", usage,
                             "--bvh, --residuals and --plots need --capture (the daemon keeps "
                             "no frames: it reads its capture again at the end)");
    {
        static char names_buf[2048];
        const char *names[SKC_MAX_SENSORS];
        if (skc_cli_sensor_names("skelcald", o->sensors, o->tracker, names_buf, sizeof names_buf,
                                 names, SKC_MAX_SENSORS) < 0)
            return 2;
    }
    rc = skc_cli_check_port("skelcald", "--port", o->port);
    if (rc)
        return rc;
    {
        static char meta[4200], res_default[4200];
        snprintf(meta, sizeof meta, "%s.meta", o->capture ? o->capture : "");
        struct stat st;
        int plots_there = o->plots && stat(o->plots, &st) == 0; /* else made at the end */
        if (plots_there && !o->residuals)
            snprintf(res_default, sizeof res_default, "%s/residuals.csv", o->plots);
        const struct skc_cli_path ins[] = {{"--hierarchy", o->hierarchy}, {"--port", o->port},
                                           {"--skeleton", o->skeleton}};
        const struct skc_cli_path outs[] = {
            {"--capture", o->capture},   {"--capture's .meta", o->capture ? meta : NULL},
            {"--report", o->report},     {"--bvh", o->bvh},
            {"--residuals", o->residuals},
            {"--plots' residuals.csv", plots_there && !o->residuals ? res_default : NULL},
            {"--checkpoint", o->checkpoint},
            {"--status", o->status && strcmp(o->status, "-") && strncmp(o->status, "unix:", 5)
                             ? o->status : NULL}};
        if ((rc = skc_cli_check_out_dir("skelcald", "--plots", o->plots)) != 0 ||
            (rc = skc_cli_check_paths("skelcald", ins, 3, outs, 8)) != 0)
            return rc;
    }
    double v;
    if (baud) {
        if (!skc_cli_number(baud, &v) || v < 300 || v > 4000000 || v != floor(v))
            return skc_cli_usage("skelcald", usage, "--baud %s: not a line speed", baud);
        o->baud = (unsigned)v;
    } else {
        o->baud = skc_driver_find(o->tracker)->default_baud;
    }
    if (solve && (!skc_cli_number(solve, &o->solve_interval) || o->solve_interval < 0.05))
        return skc_cli_usage("skelcald", usage, "--solve-interval %s: at least 0.05 s", solve);
    if (scale && !skc_cli_scale(scale, &o->scale))
        return skc_cli_usage("skelcald", usage, "--scale %s: 36, 72 or 144", scale);
    if (hemi) {
        static const char *const hn[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
        unsigned k = 0;
        while (k < 6 && strcmp(hemi, hn[k]))
            k++;
        if (k == 6)
            return skc_cli_usage("skelcald", usage, "--hemisphere %s: +x, -x, +y, -y, +z or -z",
                                 hemi);
        o->hemisphere = (enum skc_hemisphere)(SKC_HEMI_POS_X + k);
    }
    if (rate && (!skc_cli_number(rate, &o->rate) || o->rate <= 0))
        return skc_cli_usage("skelcald", usage, "--rate %s: a positive number", rate);
    if (retries && (!skc_cli_number(retries, &v) || v < 0 || v != floor(v)))
        return skc_cli_usage("skelcald", usage, "--retries %s: a whole number", retries);
    if (retries)
        o->retries = (long)v;
    o->checkpoint_interval = 5.0;
    if (ckpt && (!skc_cli_number(ckpt, &o->checkpoint_interval) || o->checkpoint_interval < 0.1))
        return skc_cli_usage("skelcald", usage, "--checkpoint-interval %s: at least 0.1 s", ckpt);
    o->done_sigma = SKC_DONE_SIGMA_M;
    if (done) {
        if (!skc_cli_number(done, &v) || v <= 0)
            return skc_cli_usage("skelcald", usage, "--done-mm %s: a positive number", done);
        o->done_sigma = 1e-3 * v;
    }
    o->transport = SKC_SERIAL_AUTO;
    if (transport) {
        if (!strcmp(transport, "sp"))
            o->transport = SKC_SERIAL_SP;
        else if (!strcmp(transport, "fd"))
            o->transport = SKC_SERIAL_FD;
        else if (strcmp(transport, "auto"))
            return skc_cli_usage("skelcald", usage, "--transport %s: auto, sp or fd", transport);
    }
    return 0;
}

/* A resumed take with its capture: the capture is read again up to its
** end, its frames clocked as offline and those after the checkpoint's last
** one accumulated (they were read but never checkpointed), so the resumed
** take holds what its capture holds. Without a readable .meta the clock
** continues from the checkpoint and those frames are lost. */
static void resume_capture(void)
{
    char err[4400];
    struct stat sb;
    if (stat(d.o.capture, &sb) != 0 || sb.st_size == 0)
        return;
    enum skc_replay_meta_status have = skc_replay_meta(d.o.capture, &d.meta, err, sizeof err);
    if (have != SKC_META_READ || strcmp(d.meta.tracker, d.o.tracker) != 0) {
        memset(&d.meta, 0, sizeof d.meta);
        event_simple("warning", "what", have == SKC_META_BAD ? err : "no .meta of this tracker: the "
                     "capture is not read again", "path", d.o.capture);
        return;
    }
    struct skc_driver_opts live = stream.opts, o;
    skc_replay_opts(&d.meta, &o);
    o.n_sensors = live.n_sensors;
    if (d.o.rate <= 0 && d.meta.rate_hz > 0) {
        stream.rate_hz = d.meta.rate_hz;
        d.rate_known = 1; /* the capture's frames were timed by it */
    }
    stream.opts = o;
    stream.ticks = 0;
    stream.skip = 1;
    stream.skip_until_s = cal.last_time_s;
    skc_status st = skc_parser_init(&stream.parser, d.o.tracker, &o);
    int rc = st == SKC_OK ? skc_replay_feed(&stream, d.o.capture, &d.meta, err, sizeof err) : -1;
    stream.opts = live;
    if (skc_stream_restart(&stream, NAN) != SKC_OK || rc != 0)
        event_simple("warning", "what", "the capture could not be read again", "reason", err);
    stream.skip = 0;
    d.capture_bytes = (uint64_t)sb.st_size;
}

static int setup(void)
{
    static char names_buf[2048];
    const char *names[SKC_MAX_SENSORS];
    int n = skc_cli_sensor_names("skelcald", d.o.sensors, d.o.tracker, names_buf,
                                 sizeof names_buf, names, SKC_MAX_SENSORS);
    if (n < 0)
        return 2;
    skc_calib_init(&cal, d.o.hierarchy ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    cal.slip.enabled = !d.o.no_slip;
    int rc = d.o.skeleton ? load_skeleton(names, n) : 0;
    if (rc != 0)
        return rc;
    if (d.o.hierarchy) {
        static char text[65536];
        size_t len;
        char err[256];
        if (skc_cli_slurp(d.o.hierarchy, text, sizeof text, &len) != 0)
            return 1;
        if (skc_hierarchy_parse(&cal, text, len, err, sizeof err) != SKC_OK) {
            fprintf(stderr, "skelcald: %s: %s\n", d.o.hierarchy, err);
            return 1;
        }
    }
    struct skc_driver_opts dopt = {0};
    dopt.scale_in = d.o.scale;
    dopt.hemisphere = d.o.hemisphere;
    skc_status st = skc_stream_init(&stream, &cal, d.o.tracker, &dopt, names, n, d.o.rate);
    if (st != SKC_OK) {
        fprintf(stderr, "skelcald: --sensors %s: %s\n", d.o.sensors ? d.o.sensors : "",
                skc_status_str(st));
        return 2;
    }
    char herr[320], hwarn[320];
    if (skc_hierarchy_check(&cal, 0, herr, sizeof herr, hwarn, sizeof hwarn) != SKC_OK) {
        fprintf(stderr, "skelcald: --sensors, --hierarchy %s: %s\n", d.o.hierarchy, herr);
        return 2;
    }
    if (d.o.root) {
        int r = skc_calib_find(&cal, d.o.root);
        if (r < 0) {
            fprintf(stderr, "skelcald: --root %s: not among --sensors\n", d.o.root);
            return 2;
        }
        if (skc_calib_set_root(&cal, r) != SKC_OK)
            return 2;
    }
    stream.solve_interval_s = d.o.solve_interval;
    stream.on_solve = on_solve;
    if (d.o.skeleton)
        stream.on_frame = on_frame_fit;
    load_checkpoint();
    if (d.resumed)
        skc_stream_resume(&stream);
    if (d.resumed && d.o.capture)
        resume_capture();
    if (d.o.capture && !d.resumed && !d.o.overwrite) {
        /* a capture may be the only copy of a take: never replaced unasked */
        char meta[4200];
        snprintf(meta, sizeof meta, "%s.meta", d.o.capture);
        struct stat sb;
        const char *there = stat(d.o.capture, &sb) == 0 ? d.o.capture
                            : stat(meta, &sb) == 0   ? meta
                                                     : NULL;
        if (there) {
            fprintf(stderr, "skelcald: --capture %s: %s exists (a previous take?): give a new "
                    "name, or --overwrite to replace it\n", d.o.capture, there);
            return 2;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    int rc = parse_args(argc, argv, &d.o);
    if (rc)
        return rc;
    skc_cli_catch_stop(0);
    if (status_open(d.o.status) != 0)
        return 1;
    time_t now_wall = time(NULL);
    struct tm tm;
    gmtime_r(&now_wall, &tm);
    strftime(d.started, sizeof d.started, "%Y-%m-%dT%H:%M:%SZ", &tm);
    d.port.fd = -1;
    d.backoff = 0.5;
    if ((rc = setup()) != 0) {
        status_close();
        return rc;
    }
    d.t0 = d.last_summary = d.last_checkpoint = skc_cli_mono_s();
    skc_watch_init(&d.watch, d.o.done_sigma);
    event_simple("started", "port", d.o.port, "tracker", d.o.tracker);

    int exit_code = 0;
    static uint8_t buf[8192];
    while (!skc_cli_stop) {
        double now = skc_cli_mono_s();
        if (!d.up && now >= d.next_retry) {
            if (d.o.retries >= 0 && d.failures > d.o.retries) {
                event_simple("giving_up", "port", d.o.port, "reason", "retries exhausted");
                exit_code = 3;
                break;
            }
            connect_port();
            continue;
        }
        struct pollfd pf[2];
        int n = 0, port_i = -1, listen_i = -1;
        if (d.up) {
            pf[n] = (struct pollfd){d.port.fd, POLLIN, 0};
            port_i = n++;
        }
        if (out.listen_fd >= 0) {
            pf[n] = (struct pollfd){out.listen_fd, POLLIN, 0};
            listen_i = n++;
        }
        double next = d.last_summary + 1.0;
        if (!d.up)
            next = fmin(next, d.next_retry);
        int ms = (int)fmax(0.0, (next - now) * 1000.0) + 1;
        int r = poll(pf, (nfds_t)n, ms > 1000 ? 1000 : ms);
        if (r < 0 && errno != EINTR) {
            perror("skelcald: poll");
            exit_code = 1;
            break;
        }
        if (listen_i >= 0 && r > 0 && (pf[listen_i].revents & POLLIN))
            status_accept();
        if (port_i >= 0 && r > 0 && pf[port_i].revents) {
            size_t got = 0;
            skc_status st = skc_serial_read(&d.port, buf, sizeof buf, &got);
            if (got) {
                double at = skc_cli_mono_s();
                if (d.gap_open)
                    count_gap(at);
                d.last_read_at = at;
                open_capture();
                if (d.capture)
                    d.capture_bytes += got;
                if (d.capture && fwrite(buf, 1, got, d.capture) != got) {
                    event_simple("warning", "what", "capture write failed", "path", d.o.capture);
                    fclose(d.capture);
                    d.capture = NULL;
                }
                skc_stream_feed(&stream, buf, got, skc_cli_mono_s() - d.t0);
            }
            if (st != SKC_OK) {
                lose_port(d.port.hung_up ? "hang-up" : d.port.error);
                if (d.o.exit_on_hangup)
                    break;
            }
        }
        now = skc_cli_mono_s();
        if (now - d.last_summary >= 1.0)
            summary(now);
        if (d.o.checkpoint && now - d.last_checkpoint >= d.o.checkpoint_interval) {
            save_checkpoint();
            d.last_checkpoint = now;
        }
    }
    skc_stream_finish(&stream, skc_cli_mono_s() - d.t0);
    solve_and_report();
    summary(skc_cli_mono_s());
    save_checkpoint();
    if (d.capture)
        fclose(d.capture);
    skc_serial_close(&d.port);
    if (look_back() != 0)
        exit_code = exit_code ? exit_code : 1;
    int fits = 1, fit_code = 0;
    if (d.o.skeleton && cal.frames > 0 && fit_end(&fit_code) != 0) {
        fits = 0; /* the take is not the skeleton's: nothing written through it */
        exit_code = exit_code ? exit_code : fit_code;
    }
    if (!d.o.skeleton)
        check_take();
    if (fits && write_report() != 0)
        exit_code = exit_code ? exit_code : 1;
    if (cal.frames == 0 && (d.o.bvh || d.o.residuals || d.o.plots))
        fprintf(stderr, "skelcald: BVH, residual log and plots not written (no frames): the old "
                "files left as they were\n");
    else if (fits && cal.solved && write_outputs(argv[0]) != 0)
        exit_code = exit_code ? exit_code : 1;
    if (cal.frames == 0 && exit_code == 0)
        exit_code = 1;
    struct skc_line l;
    skc_line_begin(&l, wall_s(), "stopped");
    skc_line_int(&l, "frames", (long long)cal.frames);
    if (d.report_written)
        skc_line_str(&l, "report", d.o.report);
    else if (d.o.report)
        skc_line_str(&l, "report_not_written", d.o.report);
    skc_line_int(&l, "exit", exit_code);
    emit(NULL, skc_line_end(&l));
    status_close();
    return exit_code;
}
