/*
** bench_latency: the daemon's latency from a record's last byte to the status
** line that includes it.
**
** The bench plays the tracker itself: it opens a pseudo-terminal, answers the
** daemon's start-up dialogue with the Polhemus Liberty's device side
** (skc_device_*), and once the daemon starts the stream sends one frame of 15
** station records (the simulator's human, exercise routine, FOB-like noise)
** every 1/240 s, the Liberty's own rate, each frame in one write. It keeps
** the monotonic time at which each frame's last byte was written. The daemon
** is the real one, spawned on the pty slave:
**
**     skelcald --port SLAVE --tracker liberty --sensors <15 names>
**              --status - (a pipe to this bench) --capture TMP --exit-on-hangup
**
** (--sensors names every station, so a frame is complete, and accumulated, at
** its last record instead of at the next frame's first.)
**
** Two things are measured, because the status lines that count frames are
** periodic:
**
**   end to end   for every summary line (frames=N, once a second) the time it
**                arrived minus t_last_byte(frame N), the newest frame in it;
**                and for every frame, the time until the first summary line
**                that includes it. The latter is set by the 1 s summary
**                period (uniform over 0-1 s): that is what an operator
**                watching the status waits, not what the daemon takes.
**   processing   the daemon emits nothing per frame (its event lines all
**                come from the once-a-second solve, and none carries the
**                frame counter), so the time from a frame's last byte until
**                the daemon has read and accumulated it is observed from
**                outside, each way checking the others:
**                  read          the daemon's read() byte count (rchar in
**                                /proc/PID/io) reaches the frame's last byte
**                  accumulated   after that, the daemon is back asleep in
**                                poll() (/proc/PID/syscall): the read, the
**                                capture write, the parse, validation, the
**                                105 pair updates and the slip watch of that
**                                loop turn are done
**                  capture       the capture file grows past the frame's
**                                bytes. The daemon writes its capture with
**                                stdio, so the file grows in st_blksize
**                                (4 KiB) steps, each made by the read that
**                                holds the step's first byte beyond: only
**                                the frames holding such a byte are timed
**                The bench looks (two /proc reads and an fstat, ~8 us) again
**                and again while a frame is pending, so the figures are good
**                to ~10 us. The peer: the same stream, the same looking, on a
**                fresh pty read by a reader that does nothing (poll, read
**                until empty, poll): what the kernel and the machine cost any
**                program, before the daemon does anything.
**
** On a shared machine the tails (95th, max) are the scheduler's more than the
** daemon's: the peer shows how much. The load average is printed first.
**
** Numbers are printed, not asserted. About 25 s.
**
**   build/bench/latency [PATH/skelcald]     (default ./bin/skelcald)
*/
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "measure.h"
#include "tracker.h"
#include "cli.h"
#include "sim/gen.h"
#include "skelcal/driver.h"

#define STATIONS 15
#define RATE_HZ 240.0
#define STREAM_S 20
#define NFR (STREAM_S * 240) /* frames: STREAM_S at RATE_HZ */
#define MAX_LINES 4096

static void die(const char *what)
{
    fprintf(stderr, "bench_latency: %s%s%s\n", what, errno ? ": " : "",
            errno ? strerror(errno) : "");
    exit(1);
}

/* ---- the take ------------------------------------------------------------ */

static struct skc_sample (*take)[STATIONS];
static char names[STATIONS * 40];

static void make_take(void)
{
    static struct skc_sim sim;
    static struct skc_sim_frame fr;
    struct skc_sim_config cfg;
    skc_sim_config_default(&cfg);
    cfg.rate_hz = RATE_HZ;
    cfg.frames = (size_t)NFR;
    cfg.meas.pos_sigma_m = SKC_SIM_FOB_POS_SIGMA_M;
    cfg.meas.rot_sigma_deg = SKC_SIM_FOB_ROT_SIGMA_DEG;
    char err[256];
    if (skc_sim_open(&sim, &cfg, err, sizeof err) != SKC_OK || sim.rig.n != STATIONS)
        die(err);
    take = malloc((size_t)NFR * sizeof *take);
    if (!take)
        die("out of memory");
    size_t off = 0;
    for (int i = 0; i < STATIONS; i++)
        off += (size_t)snprintf(names + off, sizeof names - off, "%s%s", i ? "," : "",
                                sim.rig.b[i].name);
    for (int k = 0; k < NFR; k++) {
        skc_sim_frame(&sim, (size_t)k, &fr);
        for (int i = 0; i < STATIONS; i++)
            skc_sim_sample(&fr, i, &take[k][i]);
    }
    skc_sim_close(&sim);
}

/* ---- the pty and the daemon ------------------------------------------------ */

static int master = -1, slave = -1;
static char slave_path[128];

static void pty_open(void)
{
    const char *what;
    if (skc_cli_pty_open(&master, &slave, slave_path, sizeof slave_path, &what) != 0)
        die(what);
}

static pid_t daemon_pid = -1; /* the process reading the slave: skelcald or the baseline */
static int status_fd = -1;
static char work[256], capture[300];

static void spawn(const char *prog)
{
    int p[2];
    if (pipe(p) != 0)
        die("pipe");
    daemon_pid = fork();
    if (daemon_pid < 0)
        die("fork");
    if (daemon_pid == 0) {
        dup2(p[1], 1);
        close(p[0]);
        close(p[1]);
        close(master);
        close(slave);
        const char *args[] = {prog, "--port", slave_path, "--tracker", "liberty",
                              "--sensors", names, "--status", "-", "--capture", capture,
                              "--exit-on-hangup", NULL};
        execv(prog, (char *const *)args);
        fprintf(stderr, "bench_latency: cannot run %s: %s\n", prog, strerror(errno));
        _exit(127);
    }
    close(p[1]);
    status_fd = p[0];
    fcntl(status_fd, F_SETFL, O_NONBLOCK);
}

/* ---- what we watch ------------------------------------------------------- */

static int io_fd = -1, sc_fd = -1, cap_fd = -1;

static long long capture_size(void)
{
    if (cap_fd < 0)
        cap_fd = open(capture, O_RDONLY);
    struct stat st;
    return cap_fd >= 0 && fstat(cap_fd, &st) == 0 ? (long long)st.st_size : 0;
}

/* ---- the stream ---------------------------------------------------------- */

static uint8_t outq[1 << 22]; /* 6 s of stream: a daemon that stops reading */
static struct skc_bench_tracker tr = {.q = outq, .cap = sizeof outq, .io_fd = -1,
                                      .rchar_base = -1, .n_point = STATIONS};
static double t_last[NFR]; /* when frame k's last byte went into the pty */
static uint64_t cum[NFR];  /* stream bytes through frame k */
static int written, stamped;
static double t_read[NFR], t_acc[NFR];
static int n_read, n_acc;
static long long cap_last;
static double cap_lat[NFR];
static int n_cap, n_cap_late;
static uint64_t checks, look_gaps;
static double check_time, look_gap, last_look;

struct line {
    double t;
    long long frames, bytes;
};
static struct line summ[MAX_LINES];
static int n_summ, n_lines, n_events;
static char events_seen[1024];

/* Which frame holds stream byte b (0-based), among those written; -1 if none. */
static int frame_of_byte(uint64_t b)
{
    int lo = 0, hi = written - 1;
    if (written == 0 || b >= cum[written - 1])
        return -1;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (cum[mid] > b)
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

/* One look at the reader: its read count, whether it sleeps in poll, the
** capture's size. Each event is stamped with the time just before the look
** that saw it. */
static void observe(void)
{
    double t0 = skc_measure_now_s();
    if (last_look > 0.0) {
        look_gap += t0 - last_look;
        look_gaps++;
    }
    if (n_read < written) {
        long long r = skc_measure_rchar(io_fd);
        while (r >= 0 && n_read < written && (uint64_t)(r - tr.rchar_base) >= cum[n_read])
            t_read[n_read++] = t0;
    }
    if (n_acc < n_read) {
        double t1 = skc_measure_now_s();
        if (skc_measure_in_poll(sc_fd))
            while (n_acc < n_read)
                t_acc[n_acc++] = t1;
    }
    if (capture[0]) {
        double t2 = skc_measure_now_s();
        long long sz = capture_size();
        if (sz > cap_last) {
            /* the flush to sz was made by the read holding byte sz (see the top) */
            int k = frame_of_byte((uint64_t)sz);
            if (k >= 0 && n_cap < NFR && !isnan(t_last[k]))
                cap_lat[n_cap++] = t2 - t_last[k];
            else
                n_cap_late++;
            cap_last = sz;
        }
    }
    double t3 = skc_measure_now_s();
    checks++;
    check_time += t3 - t0;
    last_look = n_acc < written ? t0 : 0.0; /* start to start */
}

static char lbuf[8192];
static size_t llen;

static void note_event(const char *line)
{
    const char *e = strstr(line, "event=");
    if (!e)
        return;
    char name[48];
    if (sscanf(e + 6, "%47[a-z_]", name) != 1 || strcmp(name, "summary") == 0)
        return;
    n_events++;
    char key[52];
    snprintf(key, sizeof key, " %s", name);
    if (!strstr(events_seen, key) && strlen(events_seen) + strlen(key) + 1 < sizeof events_seen)
        strcat(events_seen, key);
}

/* Status lines from the daemon, stamped as they arrive. 0 at end of file. */
static int read_status(void)
{
    for (;;) {
        ssize_t n = read(status_fd, lbuf + llen, sizeof lbuf - 1 - llen);
        double now = skc_measure_now_s();
        if (n == 0)
            return 0;
        if (n < 0)
            return errno == EAGAIN || errno == EINTR ? 1 : 0;
        llen += (size_t)n;
        lbuf[llen] = '\0';
        char *nl;
        while ((nl = strchr(lbuf, '\n')) != NULL) {
            *nl = '\0';
            n_lines++;
            if (strstr(lbuf, "event=summary") && n_summ < MAX_LINES) {
                const char *f = strstr(lbuf, " frames="), *b = strstr(lbuf, " bytes=");
                if (f && b)
                    summ[n_summ++] = (struct line){now, atoll(f + 8), atoll(b + 7)};
            } else {
                note_event(lbuf);
            }
            size_t used = (size_t)(nl + 1 - lbuf);
            memmove(lbuf, nl + 1, llen - used + 1);
            llen -= used;
        }
        if (llen == sizeof lbuf - 1)
            llen = 0; /* an absurdly long line: drop it */
    }
}

static uint64_t lost; /* bytes that did not fit in outq */

static void flush_out(void)
{
    skc_bench_tracker_flush(&tr);
    /* a frame's last byte is out: its time (the pty was full when it was sent) */
    if (stamped < written) {
        double now = skc_measure_now_s();
        while (stamped < written && cum[stamped] <= tr.sent)
            t_last[stamped++] = now;
    }
}

/* The host's bytes; a POINT before the stream gets frame 0, not counted (the
** host flushes it). */
static void serve_host(void)
{
    skc_bench_tracker_serve(&tr);
    flush_out();
}

static void send_frame(int k)
{
    uint8_t buf[STATIONS * 128];
    size_t len = 0;
    for (int s = 0; s < STATIONS; s++)
        len += skc_device_encode(&tr.dev, &take[k][s], buf + len, sizeof buf - len);
    cum[k] = (k ? cum[k - 1] : 0) + len;
    t_last[k] = (double)NAN; /* stamped when its last byte is out (flush_out) */
    written = k + 1;
    lost += len - skc_bench_tracker_queue(&tr, buf, len);
    flush_out();
}

/* ---- statistics ------------------------------------------------------------ */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void row(const char *what, double *v, int n, const char *peer)
{
    if (n == 0) {
        printf("%-52s %10s %10s %10s %8d  %s\n", what, "-", "-", "-", 0, peer);
        return;
    }
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    double med = v[n / 2], p95 = v[(int)floor(0.95 * (n - 1))], mx = v[n - 1];
    char a[24], b[24], c[24];
    const char *unit = med >= 0.01 ? "ms" : "us";
    double sc = med >= 0.01 ? 1e3 : 1e6;
    snprintf(a, sizeof a, "%.*f %s", sc > 1e3 ? 0 : 1, med * sc, unit);
    snprintf(b, sizeof b, "%.*f %s", sc > 1e3 ? 0 : 1, p95 * sc, unit);
    snprintf(c, sizeof c, "%.*f %s", sc > 1e3 ? 0 : 1, mx * sc, unit);
    printf("%-52s %10s %10s %10s %8d  %s\n", what, a, b, c, n, peer);
}

/* The baseline reader: what any program reading this pty pays. One poll
** loop reading everything there is, nothing done with it. */
static void baseline_reader(void)
{
    int fd = open(slave_path, O_RDONLY | O_NOCTTY | O_NONBLOCK);
    if (fd < 0)
        _exit(1);
    static uint8_t buf[8192];
    for (;;) {
        struct pollfd p = {fd, POLLIN, 0};
        if (poll(&p, 1, -1) < 0 && errno != EINTR)
            _exit(1);
        for (;;) {
            ssize_t n = read(fd, buf, sizeof buf);
            if (n > 0)
                continue;
            if (n == 0 || (errno != EAGAIN && errno != EINTR))
                _exit(0); /* hung up */
            break;
        }
    }
}

static void spawn_baseline(void)
{
    daemon_pid = fork();
    if (daemon_pid < 0)
        die("fork");
    if (daemon_pid == 0) {
        close(master);
        close(slave);
        baseline_reader();
    }
}

static void watch_open(void)
{
    char path[64];
    snprintf(path, sizeof path, "/proc/%d/io", (int)daemon_pid);
    io_fd = tr.io_fd = open(path, O_RDONLY);
    snprintf(path, sizeof path, "/proc/%d/syscall", (int)daemon_pid);
    sc_fd = open(path, O_RDONLY);
}

static void watch_close(void)
{
    if (io_fd >= 0)
        close(io_fd);
    if (sc_fd >= 0)
        close(sc_fd);
    if (cap_fd >= 0)
        close(cap_fd);
    io_fd = sc_fd = cap_fd = tr.io_fd = -1;
}

/* Stream nframes at the tracker's rate once the reader is ready (the daemon:
** it started the stream; the baseline: it sleeps in poll), watching it. */
static void run_stream(int with_daemon, int nframes)
{
    written = stamped = n_read = n_acc = n_cap = n_cap_late = 0;
    tr.sent = 0;
    checks = look_gaps = 0;
    check_time = look_gap = last_look = 0.0;
    cap_last = 0;
    double t_start = skc_measure_now_s(), t0_stream = 0.0;
    int eof = !with_daemon;
    if (!with_daemon) {
        while (!skc_measure_in_poll(sc_fd) && skc_measure_now_s() - t_start < 5.0)
            usleep(1000);
        tr.rchar_base = skc_measure_rchar(io_fd);
        tr.streaming = 1;
    }
    for (;;) {
        double now = skc_measure_now_s();
        if (!tr.streaming && now - t_start > 20.0) {
            printf("bench_latency: the daemon did not start the stream within 20 s\n");
            break;
        }
        if (tr.streaming && t0_stream == 0.0)
            t0_stream = now + 0.01;
        if (tr.streaming && written < nframes && now >= t0_stream + written / RATE_HZ) {
            send_frame(written);
            continue;
        }
        int pending = n_acc < written;
        double wait = 0.01;
        if (tr.streaming && written < nframes)
            wait = fmin(wait, t0_stream + written / RATE_HZ - now);
        if (pending)
            wait = 0.0; /* spin: look again at once */
        if (wait < 0)
            wait = 0;
        struct pollfd pf[2] = {{master, (short)(POLLIN | (skc_bench_tracker_pending(&tr) ? POLLOUT : 0)), 0},
                               {status_fd, POLLIN, 0}};
        struct timespec ts = {(time_t)wait, (long)((wait - floor(wait)) * 1e9)};
        int r = ppoll(pf, eof ? 1 : 2, &ts, NULL);
        if (r > 0 && !eof && (pf[1].revents & (POLLIN | POLLHUP)))
            eof = !read_status();
        if (r > 0 && (pf[0].revents & POLLIN))
            serve_host();
        if (r > 0 && (pf[0].revents & POLLOUT))
            flush_out();
        if (tr.streaming && n_acc < written)
            observe();
        double late = skc_measure_now_s() - t0_stream - nframes / RATE_HZ;
        if (written == nframes && (n_acc == nframes || late > 5.0))
            break;
        if (with_daemon && eof)
            break; /* the daemon is gone */
    }
    /* hang up: the reader ends (the daemon ends the take, prints its last
    ** lines and exits) */
    close(master);
    close(slave);
    double give_up = skc_measure_now_s() + 15.0;
    while (!eof && skc_measure_now_s() < give_up) {
        struct pollfd pf = {status_fd, POLLIN, 0};
        if (poll(&pf, 1, 100) > 0)
            eof = !read_status();
    }
}

/* Read and accumulated latencies of the last run into rd[], ac[], and the
** turn between the two (read -> back in poll) into tu[]. */
static void collect(double *rd, int *n_rd, double *ac, int *n_ac, double *tu, int *n_tu)
{
    *n_rd = *n_ac = *n_tu = 0;
    for (int k = 0; k < n_acc; k++)
        tu[(*n_tu)++] = t_acc[k] - t_read[k];
    for (int k = 0; k < n_read; k++)
        if (!isnan(t_last[k]))
            rd[(*n_rd)++] = t_read[k] - t_last[k];
    for (int k = 0; k < n_acc; k++)
        if (!isnan(t_last[k]))
            ac[(*n_ac)++] = t_acc[k] - t_last[k];
}

int main(int argc, char **argv)
{
    enum { BASE_FRAMES = 4 * 240 };
    const char *prog = argc > 1 ? argv[1] : "./bin/skelcald";
    if (access(prog, X_OK) != 0) {
        printf("bench_latency: %s not found (make, or give the daemon's path)\n", prog);
        return 0;
    }
    signal(SIGPIPE, SIG_IGN);
    prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL); /* 1 us: fine-grained waits */
    const char *tmp = getenv("TMPDIR");
    snprintf(work, sizeof work, "%s/skc_latency_XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(work))
        die("mkdtemp");
    make_take();
    tr.point = take[0]; /* a POINT before the stream: frame 0 */
    struct skc_driver_opts o = {0};
    o.n_sensors = STATIONS;
    int st = 0;
    static double b_rd[NFR], b_ac[NFR], b_tu[NFR];
    int nb_rd, nb_ac, nb_tu;
    double b_gap;

    char load[64];
    skc_measure_load(load, sizeof load);
    printf("skelcald latency: a Polhemus Liberty emulated on a pty, %d stations at %.0f Hz,\n"
           "one frame per write, %d s of stream; the daemon's status lines on a pipe\n"
           "load average at the start: %s\n\n",
           STATIONS, RATE_HZ, STREAM_S, load);

    /* the baseline: a reader that does nothing, on the same kind of pty */
    if (skc_device_init(&tr.dev, "liberty", &o) != SKC_OK)
        die("liberty device");
    pty_open();
    tr.master = master;
    spawn_baseline();
    watch_open();
    capture[0] = '\0';
    run_stream(0, BASE_FRAMES);
    waitpid(daemon_pid, &st, 0);
    watch_close();
    collect(b_rd, &nb_rd, b_ac, &nb_ac, b_tu, &nb_tu);
    b_gap = look_gaps ? look_gap / (double)look_gaps : 0.0;

    /* the daemon */
    if (skc_device_init(&tr.dev, "liberty", &o) != SKC_OK)
        die("liberty device");
    skc_bench_tracker_reset(&tr);
    snprintf(capture, sizeof capture, "%s/capture.raw", work);
    pty_open();
    tr.master = master;
    spawn(prog);
    watch_open();
    run_stream(1, NFR);
    /* the daemon exits at the hang-up; told to if it has not within 5 s */
    int waited = 0;
    for (int i = 0; i < 100 && !waited; i++) {
        waited = waitpid(daemon_pid, &st, WNOHANG) == daemon_pid;
        if (!waited)
            usleep(50000);
    }
    if (!waited) {
        kill(daemon_pid, SIGTERM);
        waitpid(daemon_pid, &st, 0);
    }
    watch_close();
    double gap = look_gaps ? look_gap / (double)look_gaps : 0.0;
    double look = checks ? check_time / (double)checks : 0.0;

    /* end to end */
    static double e2e_newest[MAX_LINES], e2e_all[NFR], rd[NFR], ac[NFR], tu[NFR];
    int n_new = 0, n_all = 0, consistent = 0, n_rd, n_ac, n_tu;
    for (int i = 0; i < n_summ; i++) {
        long long N = summ[i].frames;
        if (N < 1 || N > written || isnan(t_last[N - 1]))
            continue;
        e2e_newest[n_new++] = summ[i].t - t_last[N - 1];
        consistent += (uint64_t)summ[i].bytes >= cum[N - 1] &&
                      (N == written || (uint64_t)summ[i].bytes < cum[N]);
    }
    for (int k = 0, i = 0; k < written; k++) {
        while (i < n_summ && summ[i].frames < k + 1)
            i++;
        if (i == n_summ)
            break;
        if (!isnan(t_last[k]))
            e2e_all[n_all++] = summ[i].t - t_last[k];
    }
    collect(rd, &n_rd, ac, &n_ac, tu, &n_tu);

    printf("frames sent %d, bytes %llu; summary lines %d (frames=N agrees with bytes=B in %d), "
           "other lines %d\n",
           written, (unsigned long long)(written ? cum[written - 1] : 0), n_summ, consistent,
           n_lines - n_summ);
    printf("event lines besides the summary: %d (%s);\n  all come from the once-a-second solve "
           "or the connection, none carries the frame counter\n",
           n_events, events_seen[0] ? events_seen + 1 : "none");
    printf("daemon exit: %s %d; while a frame was pending it was looked at every %.1f us\n"
           "  (a look: %.1f us; baseline run: every %.1f us)\n\n",
           WIFEXITED(st) ? "status" : "signal", WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st),
           1e6 * gap, 1e6 * look, 1e6 * b_gap);
    printf("%-52s %10s %10s %10s %8s  %s\n", "from a frame's last byte to", "median", "95th",
           "max", "samples", "beside");
    row("end to end: the first summary line that has it", e2e_all, n_all,
        "summary period 1000 ms");
    row("end to end: newest frame in each summary line", e2e_newest, n_new,
        "frame period 4.2 ms");
    row("processing: read by the daemon (/proc/PID/io)", rd, n_rd, "");
    row("  peer: read by a do-nothing poll+read reader", b_rd, nb_rd, "");
    row("processing: read + accumulated (back in poll)", ac, n_ac, "frame period 4.2 ms");
    row("  peer: the do-nothing reader back in poll", b_ac, nb_ac, "");
    row("processing: in the capture file (4 KiB steps)", cap_lat, n_cap, "");
    printf("%-52s\n", "the turn itself, from read to back in poll:");
    row("  the daemon (capture, parse, validate, 105 pairs)", tu, n_tu, "");
    row("  peer: the do-nothing reader", b_tu, nb_tu, "");
    if (n_cap_late)
        printf("(%d capture steps not matched to a frame)\n", n_cap_late);
    if (n_rd < written || n_ac < written)
        printf("(%d frames not seen read, %d not seen accumulated: /proc/PID/io or "
               "/proc/PID/syscall unreadable?)\n",
               written - n_rd, written - n_ac);
    printf("\nA frame waits for the next once-a-second summary line: that period, not the\n"
           "daemon, sets the end-to-end figure. The daemon's own part is the processing rows,\n"
           "beside a reader that does nothing with the bytes on the same kind of pty.\n");
    char meta[320];
    snprintf(meta, sizeof meta, "%s.meta", capture);
    remove(capture);
    remove(meta);
    rmdir(work);
    return 0;
}
