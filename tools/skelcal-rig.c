/*
** skelcal-rig: the serial-replay rig. Opens a pseudo-terminal pair itself,
** prints the slave's path as its first line on stdout (and links --link PATH
** to it), then behaves like the tracker on the other side: answers the host's
** configuration commands the way the tracker does (the driver's device side,
** drivers/<tracker>.c) and, once the host starts the stream, sends records:
** a pose CSV v1 encoded into the protocol (one bird / station per sensor in
** order of first appearance), or a raw capture replayed byte for byte.
**
** Faults on demand (--faults, comma-separated, times in seconds of the take):
**   drop=P          drop each byte with probability P
**   flip=P          flip one random bit (any of the 8) of each byte with
**                   probability P
**   dup=P           send each byte twice with probability P
**   stuck=N@T       the line sticks at take time T: the next byte is sent in
**                   place of the N that follow it
**   swap=P          records only: two neighbouring records of a frame (birds,
**                   stations) sent in each other's place, per frame with
**                   probability P
**   cut=P           records only: a record cut short (the rest never sent) at
**                   the end of a write, so a read ends there, with
**                   probability P per record
**   garbage=N@T     N random bytes at take time T
**   stall=S@T       send nothing for S seconds at take time T
**   hangup=S@T      close the pty at take time T; a new one (relinked at
**                   --link) after S seconds, where the host must configure the
**                   tracker again; the take goes on where it stopped
**   unplug=S@T      the same, but the tracker samples on meanwhile: the
**                   frames of those S seconds of take are lost, the take goes
**                   on after them; at the tracker's pace (no --fast) also
**                   those until the host has started the stream again
**   mute=NAME@T     sensor NAME stops reporting from take time T
**   seed=N          the fault generator's seed (default 1)
**
** Exits 0 when the input is done and the reader has read every byte.
**   exit 1 runtime failure, 2 usage, 3 nobody used the tracker for
**   --idle-timeout seconds (no host byte, nothing read: a host that refused
**   to start or died); stopped by SIGINT or SIGTERM before
**   that, it cleans up and dies of the signal (shell status 130 or 143)
*/
#define _XOPEN_SOURCE 600
#define _DEFAULT_SOURCE
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "options.h"
#include "sim/rng.h"
#include "skelcal/capture.h"
#include "skelcal/config.h"
#include "skelcal/csv.h"
#include "skelcal/driver.h"
#include "skelcal/frame.h"

static const char usage_head[] =
    "usage: skelcal-rig --tracker fob|fastrak|liberty [options] INPUT\n"
    "\n"
    "Plays INPUT (a pose CSV v1 file, or a raw capture with --raw) through a new\n"
    "pseudo-terminal, behaving like the tracker: prints the slave path first.\n"
    "\n";
static char usage[8192]; /* usage_head and the option table */
static const struct skc_opt_prog cmdline = {
    "skelcal-rig", usage_head, NULL, "one INPUT only", usage, sizeof usage};

/* ---- the take: frames of the input ------------------------------------- */

#define MAX_FRAMES_BUF (1 << 20)

struct faults {
    double drop, flip, dup, swap, cut;
    long stuck_n;
    double stuck_t;
    long stuck_left;
    int stuck_have;
    uint8_t stuck_byte;
    uint64_t duplicated, stuck, swapped, cut_records;
    long garbage_n;
    double garbage_t, stall_s, stall_t, hangup_s, hangup_t, mute_t;
    char mute[SKC_NAME_MAX];
    uint64_t seed;
    int garbage_done, stall_done, hangup_done;
    int unplug; /* the hang-up is an unplug: the tracker samples on meanwhile */
    uint64_t dropped, flipped, injected;
};

static struct faults fl = {.garbage_t = -1, .stall_t = -1, .hangup_t = -1, .mute_t = -1,
                           .stuck_t = -1, .seed = 1};

static double uniform(void)
{
    return skc_rng_uniform64(&fl.seed);
}

static int parse_at(const char *v, double *a, double *t)
{
    const char *at = strchr(v, '@');
    if (!at)
        return 0;
    char first[64];
    size_t n = (size_t)(at - v);
    if (n >= sizeof first)
        return 0;
    memcpy(first, v, n);
    first[n] = '\0';
    return skc_cli_number(first, a) && skc_cli_number(at + 1, t);
}

static int parse_faults(char *spec)
{
    for (char *tok = strtok(spec, ","); tok; tok = strtok(NULL, ",")) {
        char *eq = strchr(tok, '=');
        if (!eq)
            return 0;
        *eq = '\0';
        const char *k = tok, *v = eq + 1;
        double a, t;
        if (!strcmp(k, "drop") && skc_cli_number(v, &fl.drop) && fl.drop >= 0 && fl.drop <= 1)
            continue;
        if (!strcmp(k, "flip") && skc_cli_number(v, &fl.flip) && fl.flip >= 0 && fl.flip <= 1)
            continue;
        if (!strcmp(k, "dup") && skc_cli_number(v, &fl.dup) && fl.dup >= 0 && fl.dup <= 1)
            continue;
        if (!strcmp(k, "swap") && skc_cli_number(v, &fl.swap) && fl.swap >= 0 && fl.swap <= 1)
            continue;
        if (!strcmp(k, "cut") && skc_cli_number(v, &fl.cut) && fl.cut >= 0 && fl.cut <= 1)
            continue;
        if (!strcmp(k, "stuck") && parse_at(v, &a, &t) && a >= 1) {
            fl.stuck_n = (long)a;
            fl.stuck_t = t;
            continue;
        }
        if (!strcmp(k, "seed") && skc_cli_number(v, &a) && a >= 0) {
            fl.seed = (uint64_t)a;
            continue;
        }
        if (!strcmp(k, "garbage") && parse_at(v, &a, &t) && a > 0) {
            fl.garbage_n = (long)a;
            fl.garbage_t = t;
            continue;
        }
        if (!strcmp(k, "stall") && parse_at(v, &a, &t) && a > 0) {
            fl.stall_s = a;
            fl.stall_t = t;
            continue;
        }
        if ((!strcmp(k, "hangup") || !strcmp(k, "unplug")) && parse_at(v, &a, &t) && a >= 0) {
            fl.hangup_s = a;
            fl.hangup_t = t;
            fl.unplug = !strcmp(k, "unplug");
            continue;
        }
        if (!strcmp(k, "mute")) {
            const char *at = strchr(v, '@');
            size_t n = at ? (size_t)(at - v) : 0;
            if (at && n > 0 && n < sizeof fl.mute && skc_cli_number(at + 1, &fl.mute_t)) {
                memcpy(fl.mute, v, n);
                fl.mute[n] = '\0';
                continue;
            }
        }
        fprintf(stderr, "skelcal-rig: --faults: bad item %s=%s\n", k, v);
        return 0;
    }
    return 1;
}

/* ---- the pty ---------------------------------------------------------- */

struct pty {
    int master, slave;
    char path[128];
};

static int pty_open(struct pty *p, const char *link)
{
    const char *what;
    if (skc_cli_pty_open(&p->master, &p->slave, p->path, sizeof p->path, &what) != 0) {
        fprintf(stderr, "skelcal-rig: %s: %s\n", what, strerror(errno));
        return -1;
    }
    if (link) {
        char tmp[4200];
        snprintf(tmp, sizeof tmp, "%s.new", link);
        unlink(tmp);
        if (symlink(p->path, tmp) != 0 || rename(tmp, link) != 0) {
            fprintf(stderr, "skelcal-rig: --link %s: %s\n", link, strerror(errno));
            return -1;
        }
    }
    return 0;
}

static void pty_close(struct pty *p)
{
    if (p->master >= 0)
        close(p->master);
    if (p->slave >= 0)
        close(p->slave);
    p->master = p->slave = -1;
}

static size_t unread(const struct pty *p)
{
    int n = 0;
    if (p->slave < 0 || ioctl(p->slave, FIONREAD, &n) != 0 || n < 0)
        return 0;
    return (size_t)n;
}

/* ---- main -------------------------------------------------------------- */

static struct skc_device dev;
static struct skc_driver_opts dopts;
static const struct skc_driver *drv;
static struct pty pt = {-1, -1, ""};
static int streaming, points;
/* The last sign of a host: a byte from it, a byte of ours read, or nothing
** left for it to read while streaming (skc_cli_mono_s()). */
static double last_activity;
static uint64_t consumed; /* bytes of ours the reader has read */

/* Bytes waiting to go out. */
static uint8_t outq[1 << 16];
static size_t outq_len;
static uint64_t bytes_written;
static FILE *record;

static void queue(const uint8_t *b, size_t n)
{
    if (outq_len + n > sizeof outq)
        n = sizeof outq - outq_len;
    memcpy(outq + outq_len, b, n);
    outq_len += n;
}

/* Apply byte faults and queue stream bytes. */
static void queue_stream(const uint8_t *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint8_t c = b[i];
        if (fl.drop > 0 && uniform() < fl.drop) {
            fl.dropped++;
            continue;
        }
        if (fl.flip > 0 && uniform() < fl.flip) {
            c ^= (uint8_t)(1u << (int)(uniform() * 8));
            fl.flipped++;
        }
        if (fl.stuck_left > 0) {
            if (!fl.stuck_have) { /* the byte the line sticks at */
                fl.stuck_byte = c;
                fl.stuck_have = 1;
            } else {
                c = fl.stuck_byte;
                fl.stuck_left--;
                fl.stuck++;
            }
        }
        int copies = fl.dup > 0 && uniform() < fl.dup ? 2 : 1;
        fl.duplicated += (uint64_t)(copies - 1);
        for (int k = 0; k < copies; k++) {
            queue(&c, 1);
            if (record)
                fputc(c, record);
        }
    }
}

/* Host bytes: the device's replies and what it was asked to do. */
static void serve_host(void)
{
    uint8_t in[512], reply[1024];
    ssize_t n = read(pt.master, in, sizeof in);
    if (n > 0)
        last_activity = skc_cli_mono_s();
    for (ssize_t i = 0; i < n; i++) {
        size_t rl = 0;
        enum skc_dev_event ev = skc_device_host_byte(&dev, in[i], reply, sizeof reply, &rl);
        if (rl)
            queue(reply, rl);
        if (ev == SKC_DEV_STREAM_ON)
            streaming = 1;
        else if (ev == SKC_DEV_STREAM_OFF)
            streaming = 0;
        else if (ev == SKC_DEV_POINT) {
            points++;
            streaming = 0; /* POINT also ends continuous output */
        }
    }
}

static int flush_out(void)
{
    while (outq_len) {
        ssize_t w = write(pt.master, outq, outq_len);
        if (w < 0)
            return errno == EAGAIN ? 0 : -1;
        memmove(outq, outq + w, outq_len - (size_t)w);
        outq_len -= (size_t)w;
        bytes_written += (uint64_t)w;
    }
    return 0;
}

/* Wait (serving the host) until t_until or until out has room; ms cap. */
static void pump(double t_until)
{
    do {
        struct pollfd pf = {pt.master, (short)(POLLIN | (outq_len ? POLLOUT : 0)), 0};
        double left = t_until - skc_cli_mono_s();
        int ms = left > 0 ? (int)(left * 1000.0) + 1 : 0;
        if (poll(&pf, 1, ms > 100 ? 100 : ms) > 0) {
            if (pf.revents & POLLIN)
                serve_host();
            if (pf.revents & POLLOUT)
                flush_out();
        }
        size_t pending = outq_len + unread(&pt);
        uint64_t read_now = bytes_written - (pending - outq_len);
        if (read_now > consumed || (streaming && pending == 0))
            last_activity = skc_cli_mono_s();
        consumed = read_now;
    } while (!skc_cli_stop && skc_cli_mono_s() < t_until);
}

/* No sign of a host for timeout s (0: never): 1 after one line saying so. */
static int given_up(double timeout)
{
    if (timeout <= 0 || skc_cli_mono_s() - last_activity <= timeout)
        return 0;
    fprintf(stderr, "skelcal-rig: %s: no host has %s for %g s; giving up (--idle-timeout)\n",
            pt.path, streaming ? "read from the tracker" : "talked to the tracker", timeout);
    return 1;
}

int main(int argc, char **argv)
{
    const char *tracker = NULL, *rate_s = NULL, *scale_s = NULL, *faults = NULL, *link = NULL;
    const char *input = NULL, *baud_s = NULL, *record_path = NULL, *addr_s = NULL;
    const char *idle_s = NULL;
    int fast = 0, raw = 0, quiet = 0;
    const struct skc_opt options[] = {
        {"--tracker", 0, "T", "fob, fastrak or liberty", &tracker, NULL},
        {"--rate", 0, "HZ", "frames per second (default: the tracker's rate)", &rate_s, NULL},
        {"--fast", 0, NULL, "as fast as the reader takes them", NULL, &fast},
        {"--scale", 0, "IN", "Flock of Birds position scale 36, 72 or 144 (default 36)",
         &scale_s, NULL},
        {"--fob-addresses", 0, "A,B,...",
         "the birds' FBB addresses, in sensor order (default\n"
         "1..n; with --scale 144 the ERC takes the first one left,\n"
         "e.g. 2,3,4 puts it at 1 as in a real extended-range flock)",
         &addr_s, NULL},
        {"--raw", 0, NULL,
         "INPUT is a raw capture: its bytes go out as they are; its\n"
         "INPUT.meta (skelcald --capture) gives the sensors, scale\n"
         "and FOB addresses",
         NULL, &raw},
        {"--baud", 0, "N",
         "raw captures: pace at N/10 bytes per second (default: the\n"
         "tracker's usual speed)",
         &baud_s, NULL},
        {"--faults", 0, "SPEC",
         "drop=P,flip=P,dup=P,stuck=N@T,swap=P,cut=P,garbage=N@T,stall=S@T,\n"
         "hangup=S@T,unplug=S@T,mute=NAME@T,seed=N",
         &faults, NULL},
        {"--link", 0, "PATH", "make PATH a symlink to the slave (gone while hung up)", &link,
         NULL},
        {"--record", 0, "OUT", "also write the stream bytes sent (after faults) to OUT",
         &record_path, NULL},
        {"--idle-timeout", 0, "S",
         "give up (exit 3) when no host has talked to the tracker or\n"
         "read from it for S seconds (default 60; 0: wait forever)",
         &idle_s, NULL},
        {"--quiet", 0, NULL, "no summary on stderr", NULL, &quiet},
        {"--help", 'h', NULL, "this text", NULL, NULL},
    };
    int n_pos = 0;
    int rc_opt = skc_opt_parse(&cmdline, options, SKC_OPT_N(options), argc, argv, &input, 1, &n_pos);
    if (rc_opt != SKC_OPT_GO)
        return rc_opt;
    if (!tracker || !input)
        return skc_cli_usage("skelcal-rig", usage, "--tracker and INPUT are required");
    drv = skc_driver_find(tracker);
    if (!skc_driver_is_tracker(drv))
        return skc_cli_usage("skelcal-rig", usage, "--tracker %s: fob, fastrak or liberty",
                             tracker);
    double rate = drv->default_rate_hz, scale = 36.0, baud = drv->default_baud;
    if (rate_s && (!skc_cli_number(rate_s, &rate) || rate <= 0))
        return skc_cli_usage("skelcal-rig", usage, "--rate %s: a positive number", rate_s);
    if (scale_s && !skc_cli_scale(scale_s, &scale))
        return skc_cli_usage("skelcal-rig", usage, "--scale %s: 36, 72 or 144", scale_s);
    if (baud_s && (!skc_cli_number(baud_s, &baud) || baud < 300))
        return skc_cli_usage("skelcal-rig", usage, "--baud %s: a line speed", baud_s);
    double idle_timeout = SKC_RIG_IDLE_TIMEOUT_S;
    if (idle_s && (!skc_cli_number(idle_s, &idle_timeout) || idle_timeout < 0))
        return skc_cli_usage("skelcal-rig", usage, "--idle-timeout %s: seconds, 0 or more",
                             idle_s);
    static char fault_buf[512];
    if (faults) {
        if (strlen(faults) >= sizeof fault_buf)
            return skc_cli_usage("skelcal-rig", usage, "--faults: too long");
        strcpy(fault_buf, faults);
        if (!parse_faults(fault_buf))
            return 2;
    }

    /* the input, whole: a pose CSV is parsed into frames up front */
    FILE *f = fopen(input, "rb");
    if (!f) {
        fprintf(stderr, "skelcal-rig: cannot open %s: %s\n", input, strerror(errno));
        return 1;
    }
    static uint8_t data[64 << 20];
    size_t data_len = fread(data, 1, sizeof data, f);
    int too_big = !feof(f);
    fclose(f);
    if (too_big) {
        fprintf(stderr, "skelcal-rig: %s: larger than %zu bytes\n", input, sizeof data);
        return 1;
    }
    static struct skc_csv csv;
    static struct skc_framer framer;
    static struct skc_frame frame;
    struct take_frame {
        double t;
        uint64_t present;
        size_t first;
    };
    static struct take_frame *frames;
    static struct skc_sample *samples;
    size_t n_frames = 0, n_samples = 0;
    if (!raw) {
        frames = malloc(MAX_FRAMES_BUF * sizeof *frames);
        samples = malloc(4 * MAX_FRAMES_BUF * sizeof *samples);
        if (!frames || !samples)
            return 1;
        skc_csv_init(&csv);
        skc_framer_init(&framer, 1, 0);
        struct skc_sample s;
        int more = 1;
        for (size_t i = 0; more; i++) {
            enum skc_feed r = i < data_len ? skc_csv_feed(&csv, data[i], &s)
                                           : skc_csv_finish(&csv, &s);
            int done = r == SKC_FEED_SAMPLE && skc_framer_add(&framer, &s, &frame);
            if (i >= data_len) {
                more = 0;
                if (!done)
                    done = skc_framer_flush(&framer, &frame);
            }
            while (done) {
                if (n_frames >= MAX_FRAMES_BUF ||
                    n_samples + SKC_MAX_SENSORS > 4 * MAX_FRAMES_BUF) {
                    fprintf(stderr, "skelcal-rig: %s: too many frames\n", input);
                    return 1;
                }
                frames[n_frames] = (struct take_frame){frame.time_s, frame.present, n_samples};
                for (unsigned k = 0; k < SKC_MAX_SENSORS; k++)
                    if (frame.present >> k & 1u)
                        samples[n_samples++] = frame.sample[k];
                n_frames++;
                done = !more && skc_framer_flush(&framer, &frame);
            }
        }
        if (csv.error[0])
            fprintf(stderr, "skelcal-rig: %s: %s (%llu bad rows skipped)\n", input, csv.error,
                    (unsigned long long)csv.bad_rows);
        if (csv.fatal || n_frames == 0) {
            fprintf(stderr, "skelcal-rig: %s: no frames\n", input);
            return 1;
        }
        dopts.n_sensors = (unsigned)csv.n_names;
    }
    if (raw) {
        /* the capture's description: how many birds / stations, which scale */
        static char text[4096];
        char path[4200];
        size_t len;
        struct skc_capture_meta m;
        snprintf(path, sizeof path, "%s.meta", input);
        FILE *mf = fopen(path, "rb");
        if (mf) {
            fclose(mf);
            if (skc_cli_slurp(path, text, sizeof text, &len) != 0 ||
                skc_capture_meta_parse(text, len, &m) != SKC_OK) {
                fprintf(stderr, "skelcal-rig: %s: not a capture description\n", path);
                return 1;
            }
            if (strcmp(m.tracker, tracker) != 0)
                fprintf(stderr, "skelcal-rig: warning: %s was captured from a %s\n", input,
                        m.tracker);
            const char *names[SKC_MAX_SENSORS];
            static char buf[1024];
            int n = skc_cli_split(m.sensors[0] ? m.sensors : NULL, buf, sizeof buf, names,
                                  SKC_MAX_SENSORS);
            dopts.n_sensors = n > 0 ? (unsigned)n : 0;
            if (!scale_s && m.scale_in > 0)
                scale = m.scale_in;
            if (!addr_s)
                memcpy(dopts.fob_address, m.fob_address, sizeof dopts.fob_address);
        }
    }
    dopts.scale_in = scale;
    if (skc_cli_sensor_count("skelcal-rig", input, tracker, (int)dopts.n_sensors) != 0)
        return 2;
    if (addr_s) {
        memset(dopts.fob_address, 0, sizeof dopts.fob_address);
        int n = skc_capture_addresses(addr_s, strlen(addr_s), dopts.fob_address);
        for (int k = 0; k < n; k++)
            if (dopts.fob_address[k] > 30)
                n = 0;
        if (n <= 0)
            return skc_cli_usage("skelcal-rig", usage, "--fob-addresses %s: numbers 1 to 30",
                                 addr_s);
    }
    int mute_sensor = -1;
    if (fl.mute[0]) {
        for (int k = 0; !raw && k < csv.n_names; k++)
            if (!strcmp(csv.names[k], fl.mute))
                mute_sensor = k;
        if (mute_sensor < 0) {
            fprintf(stderr, "skelcal-rig: --faults mute=%s: no such sensor\n", fl.mute);
            return 2;
        }
    }
    {
        /* the link is replaced and, at the end, removed: only ever a symlink */
        struct stat ls;
        if (link && lstat(link, &ls) == 0 && !S_ISLNK(ls.st_mode)) {
            fprintf(stderr, "skelcal-rig: --link %s: exists and is not a symlink (it would be "
                    "replaced)\n", link);
            return 2;
        }
        char meta_in[4200];
        snprintf(meta_in, sizeof meta_in, "%s.meta", input);
        const struct skc_cli_path ins[] = {{"INPUT", input}, {"INPUT.meta", meta_in}};
        const struct skc_cli_path outs[] = {{"--record", record_path}};
        if (skc_cli_check_paths("skelcal-rig", ins, 2, outs, 1) != 0)
            return 2;
    }
    if (skc_device_init(&dev, tracker, &dopts) != SKC_OK)
        return 1;
    /* as the tracker is switched on: the host configures what it needs */
    skc_device_power_on(&dev);
    if (record_path && !(record = fopen(record_path, "wb"))) {
        fprintf(stderr, "skelcal-rig: --record %s: %s\n", record_path, strerror(errno));
        return 1;
    }

    skc_cli_catch_stop(0); /* skc_cli_stop: the signal that asked us to stop */
    if (pty_open(&pt, link) != 0)
        return 1;
    printf("%s\n", pt.path);
    fflush(stdout);
    last_activity = skc_cli_mono_s();
    int idle = 0;

    /* stream */
    size_t next_frame = 0, next_byte = 0;
    uint64_t sent_records = 0;
    double t_stream = -1.0, t0_take = raw ? 0.0 : frames[0].t;
    double unplugged_at = -1.0; /* unplugged: when its frame 0 was due, -1 = not */
    size_t raw_chunk = (size_t)fmax(1.0, baud / 10.0 / 100.0); /* 10 ms of line time */
    while (!skc_cli_stop && (raw ? next_byte < data_len : next_frame < n_frames)) {
        if ((idle = given_up(idle_timeout)) != 0)
            break;
        if (!streaming && !points) {
            pump(skc_cli_mono_s() + 0.01);
            continue;
        }
        if (!streaming && raw) {
            /* a raw capture has no frame boundaries to answer a POINT with */
            points = 0;
            continue;
        }
        if (!streaming && t_stream < 0) {
            /* POINT before the stream has started (a host stopping any old
            ** stream, checking the line): the performer stands where the
            ** take is, so answer with the next frame without using it up */
            uint8_t rec[512];
            const struct skc_sample *s0 = &samples[frames[next_frame].first];
            for (unsigned b = 0; b < SKC_MAX_SENSORS; b++)
                if (frames[next_frame].present >> b & 1u) {
                    size_t n = skc_device_encode(&dev, s0++, rec, sizeof rec);
                    queue(rec, n);
                }
            points--;
            flush_out();
            continue;
        }
        if (t_stream < 0 && unplugged_at >= 0 && !fast && !raw) {
            /* at the tracker's pace it sampled on in real time until the
            ** host started the stream again, its reconnect included: those
            ** frames are lost too, as from a real tracker, and the next
            ** comes when it is due */
            size_t lost = 0;
            double now = skc_cli_mono_s();
            while (next_frame < n_frames && unplugged_at + (double)next_frame / rate < now) {
                next_frame++;
                lost++;
            }
            t_stream = unplugged_at; /* its frames come on its own clock */
            unplugged_at = -1.0;
            if (!quiet)
                fprintf(stderr, "skelcal-rig: streaming again; %zu more frames lost while the "
                                "host reconnected\n", lost);
        }
        if (t_stream < 0) /* (re)started: the next frame is due now */
            t_stream = skc_cli_mono_s() - (raw ? (double)next_byte / (baud / 10.0)
                                       : (double)next_frame / rate);
        size_t k = raw ? 0 : next_frame;
        double take_t = raw ? (double)next_byte / (baud / 10.0) : frames[k].t - t0_take;
        /* faults that happen at a take time */
        if (fl.garbage_t >= 0 && !fl.garbage_done && take_t >= fl.garbage_t) {
            for (long g = 0; g < fl.garbage_n; g++) {
                uint8_t c = (uint8_t)(uniform() * 256);
                queue(&c, 1);
            }
            fl.injected += (uint64_t)fl.garbage_n;
            fl.garbage_done = 1;
        }
        if (fl.stuck_t >= 0 && take_t >= fl.stuck_t) {
            fl.stuck_t = -1;
            fl.stuck_left = fl.stuck_n;
        }
        if (fl.stall_t >= 0 && !fl.stall_done && take_t >= fl.stall_t) {
            fl.stall_done = 1;
            pump(skc_cli_mono_s() + fl.stall_s);
            last_activity = skc_cli_mono_s(); /* our silence, not the host's */
            t_stream += fl.stall_s;
        }
        if (fl.hangup_t >= 0 && !fl.hangup_done && take_t >= fl.hangup_t) {
            fl.hangup_done = 1;
            if (fl.unplug)
                unplugged_at = t_stream; /* when frame 0 was due: its clock runs on */
            if (fast) {
                /* at --fast the host reads behind the rig: it reads what was
                ** sent before the line goes, so that the frames a hang-up
                ** loses are the fault's, not the machine's speed */
                double until = skc_cli_mono_s() + 2.0;
                while (outq_len + unread(&pt) > 0 && !skc_cli_stop && skc_cli_mono_s() < until)
                    pump(skc_cli_mono_s() + 0.005);
            }
            pty_close(&pt);
            /* gone from the link too: a closed pty's number is soon another
            ** program's, and a host must not reach that one meanwhile */
            if (link)
                unlink(link);
            outq_len = 0;
            streaming = points = 0;
            struct timespec ts = {(time_t)fl.hangup_s,
                                  (long)((fl.hangup_s - floor(fl.hangup_s)) * 1e9)};
            nanosleep(&ts, NULL);
            last_activity = skc_cli_mono_s();
            if (pty_open(&pt, link) != 0 || skc_device_init(&dev, tracker, &dopts) != SKC_OK)
                return 1;
            skc_device_power_on(&dev);
            /* unplugged, the tracker sampled on while the line was down:
            ** those frames are lost, their take time is not */
            size_t lost = 0;
            while (fl.unplug && !raw && next_frame < n_frames &&
                   frames[next_frame].t - t0_take < take_t + fl.hangup_s) {
                next_frame++;
                lost++;
            }
            if (!quiet)
                fprintf(stderr, "skelcal-rig: hung up; new pty %s; %zu frames lost meanwhile\n",
                        pt.path, lost);
            t_stream = -1.0;
            continue;
        }
        /* pace */
        if (!fast && !points) {
            double due = t_stream + (raw ? (double)next_byte / (baud / 10.0)
                                         : (double)(next_frame - 0) / rate);
            if (skc_cli_mono_s() < due) {
                pump(due);
                continue;
            }
        }
        if (outq_len > sizeof outq / 2) {
            pump(skc_cli_mono_s() + 0.005);
            continue;
        }
        if (raw) {
            size_t n = data_len - next_byte < raw_chunk ? data_len - next_byte : raw_chunk;
            queue_stream(data + next_byte, n);
            next_byte += n;
        } else {
            /* the frame's records, then the record faults on them */
            static uint8_t recs[SKC_MAX_SENSORS][512];
            size_t len[SKC_MAX_SENSORS];
            unsigned nr = 0;
            const struct skc_sample *s = &samples[frames[k].first];
            for (unsigned b = 0; b < SKC_MAX_SENSORS; b++) {
                if (!(frames[k].present >> b & 1u))
                    continue;
                const struct skc_sample *smp = s++;
                if ((int)b == mute_sensor && take_t >= fl.mute_t)
                    continue;
                len[nr] = skc_device_encode(&dev, smp, recs[nr], sizeof recs[nr]);
                nr++;
            }
            if (nr >= 2 && fl.swap > 0 && uniform() < fl.swap) {
                unsigned a = (unsigned)(uniform() * (nr - 1)); /* a and a + 1 */
                uint8_t tmp[512];
                size_t tl = len[a];
                memcpy(tmp, recs[a], tl);
                memcpy(recs[a], recs[a + 1], len[a + 1]);
                len[a] = len[a + 1];
                memcpy(recs[a + 1], tmp, tl);
                len[a + 1] = tl;
                fl.swapped++;
            }
            for (unsigned r = 0; r < nr; r++) {
                size_t n = len[r];
                int cut = n > 1 && fl.cut > 0 && uniform() < fl.cut;
                if (cut) /* 1 to n - 1 bytes of it, and the write ends there */
                    n = 1 + (size_t)(uniform() * (double)(n - 1));
                queue_stream(recs[r], n);
                sent_records += n > 0;
                if (cut) {
                    fl.cut_records++;
                    flush_out();
                    pump(skc_cli_mono_s() + 0.002);
                }
            }
            next_frame++;
            if (points)
                points--;
        }
        flush_out();
    }
    /* done: wait until the reader has everything, then hang up */
    double give_up = skc_cli_mono_s() + 60.0;
    while (!idle && !skc_cli_stop && (outq_len || unread(&pt)) && skc_cli_mono_s() < give_up) {
        pump(skc_cli_mono_s() + 0.02);
        idle = given_up(idle_timeout);
    }
    pump(skc_cli_mono_s() + 0.05);
    if (!quiet)
        fprintf(stderr,
                "skelcal-rig: %zu frames, %llu records, %llu bytes; faults: %llu dropped, "
                "%llu flipped, %llu duplicated, %llu stuck, %llu records swapped, %llu cut, "
                "%llu injected%s\n",
                raw ? 0 : next_frame, (unsigned long long)sent_records,
                (unsigned long long)bytes_written, (unsigned long long)fl.dropped,
                (unsigned long long)fl.flipped, (unsigned long long)fl.duplicated,
                (unsigned long long)fl.stuck, (unsigned long long)fl.swapped,
                (unsigned long long)fl.cut_records, (unsigned long long)fl.injected,
                unread(&pt) ? " (reader did not read everything)" : "");
    int left = unread(&pt) != 0 || idle;
    if (record && fclose(record) != 0)
        left = 1;
    pty_close(&pt);
    if (link)
        unlink(link);
    /* Stopped before the take was played and read: not "done", so die of the
    ** same signal after cleaning up, as the shell and a supervisor expect
    ** (status 128 + N), rather than report success. */
    int played = raw ? next_byte >= data_len : next_frame >= n_frames;
    if (skc_cli_stop && (!played || left)) {
        signal(skc_cli_stop, SIG_DFL);
        raise(skc_cli_stop);
    }
    return idle ? 3 : left ? 1 : 0;
}
