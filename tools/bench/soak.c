/*
** soak: an hour of a 16-sensor 120 Hz take (432,000 frames) replayed as fast
** as possible through the real chain:
**
**     simulator -> skc_device_encode (Polhemus Liberty, 16 stations) -> pty
**       -> skelcald --port SLAVE --tracker liberty --sensors <16 names>
**                   --status FILE --report FILE --exit-on-hangup
**
** The take: the CMU motion tests/data/cmu/131_01.bvh ("start, walk, stop",
** 994 frames at 120 Hz) through the simulator with 16 sensor bones (legs,
** spine, neck, upper arms and forearms; the head and the wrists, leaves,
** left out), FOB-like noise (1.8 mm, 0.5 deg), generated frame by frame as
** the pty takes them. Frame k of the hour shows file frame k mirrored at the
** file's ends (0 1 .. 993 992 .. 1 0 1 ..): plain modulo would teleport the
** performer back across the room every 8.3 s, and the daemon rightly refuses
** every sensor's samples for a quarter second after each jump (SKC_REACQUIRE_S),
** about 3 % of the frames (--wrap modulo shows it). Time stamps (the
** Liberty's, in ms) run on at 120 Hz: the daemon sees an hour of take.
**
** Measured: the daemon's peak RSS (VmHWM) and RSS (VmRSS, /proc/PID/status) at
** the start of the stream, after its first minute, every tenth of the take,
** and at the end (every frame read and accumulated, before the hang-up);
** frames accumulated (its last status line), bad records, bytes skipped,
** samples refused, warning / error lines; wall time and throughput; its CPU.
**
** Passes (exit 0) only if the daemon exited 0, accumulated at least 99 % of
** the frames sent, and its RSS at the end is within 1 MiB of its RSS after the
** first minute of stream. Exit 1 otherwise, 2 for a usage error.
**
**   build/bench/soak [PATH/skelcald] [--frames N] [--data DIR] [--wrap mirror|modulo] [--keep]
**
** Built and run by `make soak`, not by `make bench`: it takes minutes.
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
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "measure.h"
#include "tracker.h"
#include "cli.h"
#include "sim/gen.h"
#include "skelcal/driver.h"

#define SENSORS 16
#define RATE_HZ 120.0
#define MINUTE_FRAMES 7200
#define OUTQ (1 << 18)

static const char *const bones[SENSORS] = {
    "Hips",     "LeftHip",   "LeftKnee",     "LeftAnkle", "RightHip",     "RightKnee",
    "RightAnkle", "lowerback", "Chest",      "Chest2",    "lowerneck",    "Neck",
    "LeftShoulder", "LeftElbow", "RightShoulder", "RightElbow"};

static void die(const char *what)
{
    fprintf(stderr, "soak: %s%s%s\n", what, errno ? ": " : "", errno ? strerror(errno) : "");
    exit(1);
}

/* ---- the take ------------------------------------------------------------ */

static struct skc_sim sim;
static int wrap_modulo;

static void open_take(const char *data)
{
    struct skc_sim_config cfg;
    skc_sim_config_default(&cfg);
    snprintf(cfg.motion, sizeof cfg.motion, "%s/cmu/131_01.bvh", data);
    size_t off = 0;
    for (int i = 0; i < SENSORS; i++)
        off += (size_t)snprintf(cfg.bones + off, sizeof cfg.bones - off, "%s%s", i ? "," : "",
                                bones[i]);
    cfg.seed = 1;
    cfg.meas.pos_sigma_m = SKC_SIM_FOB_POS_SIGMA_M;
    cfg.meas.rot_sigma_deg = SKC_SIM_FOB_ROT_SIGMA_DEG;
    char err[512];
    if (skc_sim_open(&sim, &cfg, err, sizeof err) != SKC_OK) {
        fprintf(stderr, "soak: %s\n", err);
        exit(1);
    }
    if (sim.rig.n != SENSORS) {
        fprintf(stderr, "soak: the simulator made %d sensors, not %d\n", sim.rig.n, SENSORS);
        exit(1);
    }
}

/* File frame for frame k of the hour. */
static size_t file_frame(uint64_t k)
{
    uint64_t n = sim.frames;
    if (wrap_modulo || n < 2)
        return (size_t)(k % n);
    uint64_t p = 2 * (n - 1), r = k % p;
    return (size_t)(r < n ? r : p - r);
}

/* ---- the pty, the daemon, /proc ----------------------------------------------- */

static int master = -1, slave = -1;
static char slave_path[128];
static pid_t pid = -1;
static int io_fd = -1, sc_fd = -1;

static void pty_open(void)
{
    const char *what;
    if (skc_cli_pty_open(&master, &slave, slave_path, sizeof slave_path, &what) != 0)
        die(what);
}

struct mem {
    long hwm_kb, rss_kb;
};

static struct mem proc_mem(void)
{
    struct mem m = {-1, -1};
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
    FILE *f = fopen(path, "r");
    if (!f)
        return m;
    while (fgets(line, sizeof line, f)) {
        if (!strncmp(line, "VmHWM:", 6))
            m.hwm_kb = atol(line + 6);
        else if (!strncmp(line, "VmRSS:", 6))
            m.rss_kb = atol(line + 6);
    }
    fclose(f);
    return m;
}

/* ---- the stream ---------------------------------------------------------- */

static uint8_t outq[OUTQ];
static struct skc_bench_tracker tr = {.q = outq, .cap = OUTQ, .io_fd = -1, .rchar_base = -1};
static uint64_t queued; /* stream bytes encoded */

static void encode_frame(uint64_t k)
{
    static struct skc_sim_frame fr;
    skc_sim_frame(&sim, file_frame(k), &fr);
    uint8_t buf[SENSORS * 128];
    size_t len = 0;
    for (int i = 0; i < SENSORS; i++) {
        struct skc_sample s;
        skc_sim_sample(&fr, i, &s);
        s.time_s = (double)k / RATE_HZ; /* the take's own clock: frames wrap in the file */
        len += skc_device_encode(&tr.dev, &s, buf + len, sizeof buf - len);
    }
    if (skc_bench_tracker_queue(&tr, buf, len) < len)
        die("output queue full");
    queued += len;
}

/* ---- the status file ------------------------------------------------------- */

struct status {
    long long lines, summaries, frames, bad_records, bad_bytes, rejected, corrected;
    long long stopped_frames, stopped_exit, warnings, errors, device_lost, slips, slip_susp;
    char first_error[512];
    char reasons[512]; /* "spike 545, jump 3": refusals by reason (bad_data lines) */
};

static long long field(const char *line, const char *key)
{
    char k[64];
    snprintf(k, sizeof k, " %s=", key);
    const char *p = strstr(line, k);
    return p ? atoll(p + strlen(k)) : -1;
}

/* The last total of each bad_data reason and action. */
static void note_bad_data(struct status *s, const char *line)
{
    static char seen[32][48];
    static long long total[32];
    static int n;
    char reason[32] = "?", action[12] = "?", key[48];
    const char *r = strstr(line, " reason="), *a = strstr(line, " action=");
    if (r)
        sscanf(r + 8, "%31[a-z_]", reason);
    if (a)
        sscanf(a + 8, "%11[a-z]", action);
    snprintf(key, sizeof key, "%s %s", reason, action);
    int i = 0;
    while (i < n && strcmp(seen[i], key) != 0)
        i++;
    if (i == n && n < 32)
        snprintf(seen[n++], sizeof seen[0], "%s", key);
    if (i < n)
        total[i] = field(line, "total");
    size_t off = 0;
    s->reasons[0] = '\0';
    for (int k = 0; k < n && off < sizeof s->reasons; k++)
        off += (size_t)snprintf(s->reasons + off, sizeof s->reasons - off, "%s%s %lld",
                                k ? ", " : "", seen[k], total[k]);
}

static void read_status(const char *path, struct status *s)
{
    memset(s, 0, sizeof *s);
    s->stopped_frames = s->stopped_exit = -1;
    FILE *f = fopen(path, "r");
    if (!f)
        return;
    static char line[8192];
    while (fgets(line, sizeof line, f)) {
        s->lines++;
        if (strstr(line, "event=summary ")) {
            s->summaries++;
            s->frames = field(line, "frames");
            s->bad_records = field(line, "bad_records");
            s->bad_bytes = field(line, "bad_bytes");
            s->rejected = field(line, "rejected");
            s->corrected = field(line, "corrected");
        } else if (strstr(line, "event=stopped ")) {
            s->stopped_frames = field(line, "frames");
            s->stopped_exit = field(line, "exit");
        } else if (strstr(line, "event=device_lost ")) {
            s->device_lost++;
        } else if (strstr(line, "event=bad_data ")) {
            note_bad_data(s, line);
        } else if (strstr(line, "event=slip ")) {
            s->slips++;
        } else if (strstr(line, "event=slip_suspected ")) {
            s->slip_susp++;
        } else if (strstr(line, "event=warning ")) {
            s->warnings++;
            if (!s->first_error[0])
                snprintf(s->first_error, sizeof s->first_error, "%.500s", line);
        } else if (strstr(line, "event=device_unavailable ") || strstr(line, "event=giving_up ") ||
                   strstr(line, "error")) {
            s->errors++;
            if (!s->first_error[0])
                snprintf(s->first_error, sizeof s->first_error, "%.500s", line);
        }
    }
    fclose(f);
}

/* ---- main ------------------------------------------------------------------ */

static int usage(void)
{
    fprintf(stderr, "usage: soak [PATH/skelcald] [--frames N] [--data DIR] "
                    "[--wrap mirror|modulo] [--keep]\n"
                    "  --frames N   frames at 120 Hz, at least %d (two minutes; default an hour)\n",
            2 * MINUTE_FRAMES);
    return 2;
}

int main(int argc, char **argv)
{
    const char *prog = "./bin/skelcald", *data = getenv("SKC_DATA");
    uint64_t frames = 432000;
    int keep = 0;
    if (!data || !*data)
        data = "tests/data";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--frames") && i + 1 < argc) {
            char *end;
            frames = strtoull(argv[++i], &end, 10);
            if (*end || frames < 2 * MINUTE_FRAMES) /* memory is compared after minute one */
                return usage();
        } else if (!strcmp(argv[i], "--data") && i + 1 < argc) {
            data = argv[++i];
        } else if (!strcmp(argv[i], "--wrap") && i + 1 < argc) {
            const char *w = argv[++i];
            if (strcmp(w, "mirror") && strcmp(w, "modulo"))
                return usage();
            wrap_modulo = !strcmp(w, "modulo");
        } else if (!strcmp(argv[i], "--keep")) {
            keep = 1;
        } else if (argv[i][0] != '-') {
            prog = argv[i];
        } else {
            return usage();
        }
    }
    if (access(prog, X_OK) != 0) {
        fprintf(stderr, "soak: %s: not found (make, or give the daemon's path)\n", prog);
        return 1;
    }
    signal(SIGPIPE, SIG_IGN);
    open_take(data);
    char names[SENSORS * 40], work[256], status_path[320], report_path[320];
    size_t off = 0;
    for (int i = 0; i < SENSORS; i++)
        off += (size_t)snprintf(names + off, sizeof names - off, "%s%s", i ? "," : "",
                                sim.rig.b[i].name);
    const char *tmp = getenv("TMPDIR");
    snprintf(work, sizeof work, "%s/skc_soak_XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(work))
        die("mkdtemp");
    snprintf(status_path, sizeof status_path, "%s/status.log", work);
    snprintf(report_path, sizeof report_path, "%s/report.json", work);

    struct skc_driver_opts o = {0};
    o.n_sensors = SENSORS;
    if (skc_device_init(&tr.dev, "liberty", &o) != SKC_OK)
        die("liberty device");
    pty_open();
    tr.master = master;
    pid = fork();
    if (pid < 0)
        die("fork");
    if (pid == 0) {
        close(master);
        close(slave);
        const char *args[] = {prog, "--port", slave_path, "--tracker", "liberty",
                              "--sensors", names, "--status", status_path, "--report",
                              report_path, "--exit-on-hangup", NULL};
        execv(prog, (char *const *)args);
        fprintf(stderr, "soak: cannot run %s: %s\n", prog, strerror(errno));
        _exit(127);
    }
    char path[64];
    snprintf(path, sizeof path, "/proc/%d/io", (int)pid);
    io_fd = open(path, O_RDONLY);
    snprintf(path, sizeof path, "/proc/%d/syscall", (int)pid);
    sc_fd = open(path, O_RDONLY);
    if (io_fd < 0 || sc_fd < 0)
        die("cannot watch the daemon through /proc");
    tr.io_fd = io_fd;

    char load[64];
    skc_measure_load(load, sizeof load);
    printf("soak: %llu frames (%.1f min of take at %.0f Hz), %d sensors, CMU 131_01.bvh %s,\n"
           "      Polhemus Liberty on a pty, as fast as the daemon reads; load average at the "
           "start: %s\n\n",
           (unsigned long long)frames, (double)frames / RATE_HZ / 60.0, RATE_HZ, SENSORS,
           wrap_modulo ? "modulo its 994 frames" : "mirrored at its ends", load);

    /* start-up: the daemon configures the tracker */
    double t_begin = skc_measure_now_s();
    while (!tr.streaming) {
        struct pollfd pf = {master, (short)(POLLIN | (skc_bench_tracker_pending(&tr) ? POLLOUT : 0)),
                            0};
        if (poll(&pf, 1, 100) > 0) {
            if (pf.revents & POLLIN)
                skc_bench_tracker_serve(&tr);
            if (pf.revents & POLLOUT)
                skc_bench_tracker_flush(&tr);
        }
        int st;
        if (waitpid(pid, &st, WNOHANG) == pid) {
            fprintf(stderr, "soak: the daemon exited during start-up\n");
            return 1;
        }
        if (skc_measure_now_s() - t_begin > 30.0) {
            fprintf(stderr, "soak: the daemon did not start the stream within 30 s\n");
            kill(pid, SIGTERM);
            waitpid(pid, NULL, 0);
            return 1;
        }
    }
    struct mem m_start = proc_mem(), m_minute = {-1, -1}, m_end;
    enum { TENTHS = 10 };
    struct mem m_tenth[TENTHS];
    double t_tenth[TENTHS];
    int tenth = 0;
    uint64_t bytes_per_frame = 0, k = 0;
    double t0 = skc_measure_now_s();

    /* the stream, as fast as the pty takes it */
    while (k < frames || skc_bench_tracker_pending(&tr)) {
        while (k < frames && skc_bench_tracker_pending(&tr) < OUTQ / 2) {
            encode_frame(k++);
            if (k == 1)
                bytes_per_frame = queued;
        }
        skc_bench_tracker_flush(&tr);
        long long r = -1;
        if (m_minute.rss_kb < 0 || tenth < TENTHS) {
            r = skc_measure_rchar(io_fd);
            uint64_t done = r >= tr.rchar_base ? (uint64_t)(r - tr.rchar_base) : 0;
            if (m_minute.rss_kb < 0 && done >= MINUTE_FRAMES * bytes_per_frame)
                m_minute = proc_mem();
            uint64_t next = (uint64_t)(tenth + 1) * frames / TENTHS * bytes_per_frame;
            if (tenth < TENTHS && done >= next) {
                m_tenth[tenth] = proc_mem();
                t_tenth[tenth] = skc_measure_now_s() - t0;
                tenth++;
            }
        }
        struct pollfd pf = {master, (short)(POLLIN | POLLOUT), 0};
        if (poll(&pf, 1, 100) > 0 && (pf.revents & POLLIN))
            skc_bench_tracker_serve(&tr);
        int st;
        if (waitpid(pid, &st, WNOHANG) == pid) {
            fprintf(stderr, "soak: the daemon exited during the stream (frame %llu)\n",
                    (unsigned long long)k);
            return 1;
        }
    }
    double t_written = skc_measure_now_s() - t0;
    /* every byte read and accumulated: nothing unread, the read count there,
    ** the daemon back asleep in poll */
    double give_up = skc_measure_now_s() + 120.0;
    for (;;) {
        int unread = 0;
        ioctl(slave, FIONREAD, &unread);
        long long r = skc_measure_rchar(io_fd);
        if (unread == 0 && r >= 0 && (uint64_t)(r - tr.rchar_base) >= tr.sent && skc_measure_in_poll(sc_fd))
            break;
        if (skc_measure_now_s() > give_up) {
            fprintf(stderr, "soak: the daemon did not read everything within 120 s\n");
            break;
        }
        usleep(2000);
    }
    double t_done = skc_measure_now_s() - t0;
    m_end = proc_mem();
    while (tenth < TENTHS) { /* (a short run: the last tenths at the end) */
        m_tenth[tenth] = m_end;
        t_tenth[tenth++] = t_done;
    }

    /* hang up: the daemon solves, writes its report and exits */
    close(master);
    close(slave);
    int st = 0, waited = 0;
    give_up = skc_measure_now_s() + 60.0;
    while (!(waited = waitpid(pid, &st, WNOHANG) == pid) && skc_measure_now_s() < give_up)
        usleep(20000);
    if (!waited) {
        fprintf(stderr, "soak: the daemon did not exit within 60 s of the hang-up\n");
        kill(pid, SIGTERM);
        waitpid(pid, &st, 0);
    }
    double t_exit = skc_measure_now_s() - t0;
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    double cpu_u = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec;
    double cpu_s = (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;

    struct status s;
    read_status(status_path, &s);
    int exited_ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
    long long acc = s.stopped_frames >= 0 ? s.stopped_frames : s.frames;
    double frac = frames ? (double)acc / (double)frames : 0.0;
    long drift_kb = m_end.rss_kb - m_minute.rss_kb;
    int mem_ok = m_minute.rss_kb > 0 && m_end.rss_kb > 0 && labs(drift_kb) <= 1024;
    int frames_ok = frac >= 0.99;

    printf("%-44s %12s %12s\n", "daemon memory (/proc/PID/status)", "VmHWM", "VmRSS");
    printf("%-44s %9ld kB %9ld kB\n", "start of the stream", m_start.hwm_kb, m_start.rss_kb);
    printf("%-44s %9ld kB %9ld kB\n", "after the first minute of take", m_minute.hwm_kb,
           m_minute.rss_kb);
    for (int i = 0; i < TENTHS; i++) {
        char label[64];
        snprintf(label, sizeof label, "  %3d %% of the take (%.1f s)", 10 * (i + 1), t_tenth[i]);
        printf("%-44s %9ld kB %9ld kB\n", label, m_tenth[i].hwm_kb, m_tenth[i].rss_kb);
    }
    printf("%-44s %9ld kB %9ld kB\n", "end (all read and accumulated)", m_end.hwm_kb,
           m_end.rss_kb);
    printf("%-44s %+9ld kB %12s\n", "RSS end - RSS after the first minute", drift_kb,
           "limit 1024");
    printf("\n");
    printf("%-44s %12llu\n", "frames sent", (unsigned long long)frames);
    printf("%-44s %12llu\n", "stream bytes sent", (unsigned long long)tr.sent);
    printf("%-44s %12lld  (%.3f %% of those sent)\n", "frames accumulated (daemon)", acc,
           100.0 * frac);
    printf("%-44s %12lld\n", "bad records (parser)", s.bad_records);
    printf("%-44s %12lld\n", "bytes skipped resynchronising", s.bad_bytes);
    printf("%-44s %12lld / %lld  of %llu\n", "samples refused / repaired (validation)",
           s.rejected, s.corrected, (unsigned long long)frames * SENSORS);
    if (s.reasons[0])
        printf("%-44s %s\n", "  by reason", s.reasons);
    printf("%-44s %12lld / %lld\n", "slips confirmed / suspected (none simulated)", s.slips,
           s.slip_susp);
    printf("%-44s %12lld\n", "warning lines", s.warnings);
    printf("%-44s %12lld\n", "error lines (unavailable, giving up, error)", s.errors);
    printf("%-44s %12lld  (the hang-up that ends the take)\n", "device_lost lines",
           s.device_lost);
    printf("%-44s %12lld  (%lld summaries)\n", "status lines", s.lines, s.summaries);
    if (s.first_error[0])
        printf("first warning / error: %s", s.first_error);
    printf("\n");
    printf("%-44s %9.1f s\n", "wall: stream written", t_written);
    printf("%-44s %9.1f s\n", "wall: read and accumulated", t_done);
    printf("%-44s %9.1f s\n", "wall: daemon exited (final solve, report)", t_exit);
    printf("%-44s %9.0f frames/s  (%.1f MB/s, %.0f x real time)\n", "throughput",
           (double)frames / t_done, (double)tr.sent / t_done / 1e6,
           (double)frames / RATE_HZ / t_done);
    printf("%-44s %9.1f s user + %.1f s system (%.1f us per frame)\n", "daemon CPU", cpu_u, cpu_s,
           1e6 * (cpu_u + cpu_s) / (double)frames);
    printf("%-44s %12s %d\n", "daemon exit", WIFEXITED(st) ? "status" : "signal",
           WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st));
    printf("\nsoak: %s (daemon exit 0: %s; frames >= 99 %%: %s; RSS within 1 MiB: %s)\n",
           exited_ok && frames_ok && mem_ok ? "PASS" : "FAIL", exited_ok ? "yes" : "NO",
           frames_ok ? "yes" : "NO", mem_ok ? "yes" : "NO");
    if (keep) {
        printf("kept: %s\n", work);
    } else {
        remove(status_path);
        remove(report_path);
        rmdir(work);
    }
    skc_sim_close(&sim);
    return exited_ok && frames_ok && mem_ok ? 0 : 1;
}

