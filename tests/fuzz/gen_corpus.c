/*
** gen_corpus.c: writes the seed corpus of every harness (make fuzz-seeds):
**
**   gen_corpus OUTDIR DATADIR      (tests/fuzz/corpus tests/data)
**
** Records are real poses (DATADIR/real/ktk_walk.csv, a Vicon walk, read
** with the pose CSV reader) encoded by the drivers' own device side; the
** start-up dialogues are the host's against the emulated trackers, replies
** recorded as fz_dialogue reads them; text seeds are cut from DATADIR's
** files. Each seed starts with the option bytes its harness reads (the
** layouts are in the harnesses' head comments). The merged corpus in the
** tree (make fuzz-merge) grew from these.
*/
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fastrak.h"
#include "fob.h"
#include "liberty.h"
#include "skelcal/calib.h"
#include "skelcal/checkpoint.h"
#include "skelcal/csv.h"
#include "skelcal/driver.h"
#include "skelcal/pose.h"

static const char *outdir, *datadir;

/* ---- output ---------------------------------------------------------------- */

struct buf {
    uint8_t b[1 << 17];
    size_t n;
};

static void put(struct buf *b, const void *p, size_t n)
{
    if (n == 0)
        return;
    if (b->n + n > sizeof b->b) {
        fprintf(stderr, "gen_corpus: seed too big\n");
        exit(1);
    }
    memcpy(b->b + b->n, p, n);
    b->n += n;
}

static void put8(struct buf *b, unsigned v)
{
    uint8_t x = (uint8_t)v;
    put(b, &x, 1);
}

static void save(const char *harness, const char *name, const struct buf *b)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", outdir, harness);
    if (mkdir(path, 0777) != 0 && errno != EEXIST) {
        perror(path);
        exit(1);
    }
    snprintf(path, sizeof path, "%s/%s/%s", outdir, harness, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(b->b, 1, b->n, f) != b->n || fclose(f) != 0) {
        perror(path);
        exit(1);
    }
}

static size_t slurp(const char *rel, char *dst, size_t cap)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", datadir, rel);
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        exit(1);
    }
    size_t n = fread(dst, 1, cap, f);
    fclose(f);
    return n;
}

/* The first lines of a text file, at most cap bytes, whole lines. */
static size_t head_lines(const char *rel, char *dst, size_t cap, int lines)
{
    static char tmp[1 << 20];
    size_t n = slurp(rel, tmp, sizeof tmp), k = 0;
    int seen = 0;
    while (k < n && seen < lines) {
        size_t e = k;
        while (e < n && tmp[e] != '\n')
            e++;
        if (e + 1 > cap)
            break;
        k = e + 1;
        seen++;
    }
    memcpy(dst, tmp, k);
    return k;
}

/* ---- real poses ---------------------------------------------------------------- */

#define WALK_SENSORS 7
#define WALK_FRAMES 200
static struct skc_sample walk[WALK_FRAMES][WALK_SENSORS];
static int walk_frames;

static void load_walk(void)
{
    static char text[1 << 20];
    size_t n = slurp("real/ktk_walk.csv", text, sizeof text);
    struct skc_csv csv;
    skc_csv_init(&csv);
    int count[WALK_SENSORS] = {0};
    for (size_t i = 0; i < n; i++) {
        struct skc_sample s;
        if (skc_csv_feed(&csv, (uint8_t)text[i], &s) != SKC_FEED_SAMPLE || s.sensor >= WALK_SENSORS)
            continue;
        int k = count[s.sensor]++;
        if (k < WALK_FRAMES)
            walk[k][s.sensor] = s;
    }
    walk_frames = WALK_FRAMES;
    for (int i = 0; i < WALK_SENSORS; i++)
        if (count[i] < walk_frames)
            walk_frames = count[i];
    if (walk_frames < 20) {
        fprintf(stderr, "gen_corpus: ktk_walk.csv: too few frames\n");
        exit(1);
    }
}

/* A walk sample for sensor s (< WALK_SENSORS) at frame k, no time stamp, as
** the given form. */
static struct skc_sample walk_sample(int k, unsigned s, int matrix)
{
    struct skc_sample x = walk[k % walk_frames][s % WALK_SENSORS];
    x.sensor = s;
    x.time_s = (double)NAN;
    if (matrix) {
        skc_quat_to_matrix(x.q, x.R);
        x.form = SKC_ROT_MATRIX;
    }
    return x;
}

/* ---- trackers ---------------------------------------------------------------------- */

/* Append frames of records for sensors 0..n-1 encoded by d. */
static void put_records(struct buf *b, struct skc_device *d, unsigned n, int frames, int from)
{
    for (int k = 0; k < frames; k++)
        for (unsigned s = 0; s < n; s++) {
            uint8_t rec[512];
            struct skc_sample x = walk_sample(from + k, s, k & 1);
            size_t len = skc_device_encode(d, &x, rec, sizeof rec);
            put(b, rec, len);
        }
}

/* The host's start-up against the emulated tracker: replies appended as
** fz_dialogue reads them, the host's bytes into sent (if given). */
static int put_dialogue(struct buf *b, struct skc_parser *p, struct skc_device *d,
                        struct buf *sent)
{
    uint8_t reply[1024];
    size_t rlen = 0;
    for (int step = 0; step < 256; step++) {
        struct skc_cmd cmd;
        enum skc_step st = skc_parser_start(p, reply, rlen, &cmd);
        if (st == SKC_STEP_STREAMING)
            return 1;
        if (st == SKC_STEP_FAIL) {
            fprintf(stderr, "gen_corpus: start-up failed: %s\n", skc_parser_error(p));
            return 0;
        }
        size_t got = 0;
        for (size_t k = 0; k < cmd.out_len; k++) {
            size_t m = 0;
            (void)skc_device_host_byte(d, cmd.out[k], reply + got, sizeof reply - got, &m);
            got += m;
        }
        if (sent)
            put(sent, cmd.out, cmd.out_len);
        rlen = got < cmd.reply_len ? got : cmd.reply_len;
        if (cmd.reply_len) {
            put8(b, (unsigned)rlen);
            put(b, reply, rlen);
        }
    }
    return 0;
}

struct tracker_seed {
    const char *name; /* file name */
    uint8_t b0, b1;
    struct skc_driver_opts o;
    const uint8_t *list; /* set_list items, or NULL */
    size_t n_list;
    unsigned sensors;    /* how many the records are for */
    const char *tag;     /* Liberty device tag */
};

static void tracker_seeds(const char *tracker, const struct tracker_seed *t, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        static struct buf b, sent;
        b.n = sent.n = 0;
        put8(&b, t[i].b0);
        put8(&b, t[i].b1);
        struct skc_parser p;
        struct skc_device d;
        if (skc_parser_init(&p, tracker, &t[i].o) != SKC_OK ||
            skc_device_init(&d, tracker, &t[i].o) != SKC_OK)
            exit(1);
        if (t[i].tag)
            skc_liberty_dev_set_tag(&d, t[i].tag);
        if (t[i].list) {
            put8(&b, (unsigned)(t[i].n_list - 1));
            put(&b, t[i].list, t[i].n_list);
            skc_status st = strcmp(tracker, "fastrak") == 0
                                ? skc_fastrak_parser_set_list(&p, t[i].list, t[i].n_list)
                                : skc_liberty_parser_set_list(&p, t[i].list, t[i].n_list);
            if (st != SKC_OK)
                exit(1);
            /* the device outputs that list too: its O command */
            char cmd[128];
            int k = snprintf(cmd, sizeof cmd, "%s", strcmp(tracker, "fastrak") == 0 ? "O1" : "O*");
            for (size_t j = 0; j < t[i].n_list; j++)
                k += snprintf(cmd + k, sizeof cmd - (size_t)k, ",%u", t[i].list[j]);
            snprintf(cmd + k, sizeof cmd - (size_t)k, "\r");
            for (unsigned st2 = 1; st2 <= 4 && strcmp(tracker, "fastrak") == 0; st2++) {
                cmd[1] = (char)('0' + st2);
                for (char *c = cmd; *c; c++) {
                    size_t m;
                    uint8_t r[256];
                    (void)skc_device_host_byte(&d, (uint8_t)*c, r, sizeof r, &m);
                }
            }
            if (strcmp(tracker, "liberty") == 0)
                for (char *c = cmd; *c; c++) {
                    size_t m;
                    uint8_t r[256];
                    (void)skc_device_host_byte(&d, (uint8_t)*c, r, sizeof r, &m);
                }
        }
        if (t[i].b0 & 0x10) {
            if (!put_dialogue(&b, &p, &d, &sent))
                exit(1);
        }
        put_records(&b, &d, t[i].sensors, 4, (int)i * 7);
        put8(&b, 0x00); /* and a stray byte */
        put_records(&b, &d, t[i].sensors, 1, 50);
        save(tracker, t[i].name, &b);

        /* the device harness: the host's bytes as its commands, two samples */
        if (sent.n) {
            static struct buf dv;
            dv.n = 0;
            const struct skc_driver_opts *o = &t[i].o;
            unsigned sc = o->scale_in == 36 ? 1 : o->scale_in == 72 ? 2 : o->scale_in == 144 ? 3 : 0;
            put8(&dv, (unsigned)(o->matrix ? 1 : o->euler ? 2 : 0) | sc << 2 |
                          (unsigned)(o->ascii ? 0x10 : 0) | (unsigned)(o->metric ? 0x20 : 0));
            put8(&dv, o->n_sensors & 0x3F);
            put8(&dv, 255);
            put8(&dv, 0);
            put8(&dv, 2);
            for (int k = 0; k < 2; k++) {
                struct skc_sample x = walk_sample(k, 0, k);
                put8(&dv, (unsigned)(k ? 0x80 : 0));
                double v[13] = {k ? 1.25 : (double)NAN, x.t_m[0], x.t_m[1], x.t_m[2]};
                memcpy(v + 4, k ? x.R : x.q, (k ? 9 : 4) * sizeof(double));
                put(&dv, v, sizeof v);
            }
            put(&dv, sent.b, sent.n);
            char dev[32];
            snprintf(dev, sizeof dev, "%s_dev", tracker);
            save(dev, t[i].name, &dv);
        }
    }
}

static void device_extra(const char *tracker, const char *name, uint8_t b0, uint8_t b1,
                         uint8_t cap, uint8_t b3, const char *cmds, size_t n_cmds, int samples)
{
    static struct buf dv;
    dv.n = 0;
    put8(&dv, b0);
    put8(&dv, b1);
    put8(&dv, cap);
    put8(&dv, b3);
    put8(&dv, (unsigned)samples);
    for (int k = 0; k < samples; k++) {
        struct skc_sample x = walk_sample(k, (unsigned)k % 2, 0);
        put8(&dv, (unsigned)k % 2);
        double v[13] = {k * 0.01, x.t_m[0], x.t_m[1], x.t_m[2], x.q[0], x.q[1], x.q[2], x.q[3]};
        put(&dv, v, sizeof v);
    }
    put(&dv, cmds, n_cmds);
    char dev[32];
    snprintf(dev, sizeof dev, "%s_dev", tracker);
    save(dev, name, &dv);
}

static void trackers(void)
{
    static const struct tracker_seed fob[] = {
        {"raw_quat_1", 0x00, 0x00, {0}, NULL, 0, 1, NULL},
        {"raw_matrix_72_7", 0x09, 0x07, {.n_sensors = 7, .matrix = 1, .scale_in = 72}, NULL, 0, 7,
         NULL},
        {"raw_angles_144_2", 0x0E, 0x02, {.n_sensors = 2, .euler = 1, .scale_in = 144}, NULL, 0,
         2, NULL},
        {"raw_quat_36_3", 0x04, 0x03, {.n_sensors = 3, .scale_in = 36}, NULL, 0, 3, NULL},
        {"start_standalone", 0x10, 0x00, {0}, NULL, 0, 1, NULL},
        {"start_flock_3", 0x10, 0x03, {.n_sensors = 3}, NULL, 0, 3, NULL},
        {"start_erc_matrix_2", 0x1D, 0x02, {.n_sensors = 2, .matrix = 1, .scale_in = 144}, NULL,
         0, 2, NULL},
        {"start_angles_72_4", 0x1A, 0x04, {.n_sensors = 4, .euler = 1, .scale_in = 72}, NULL, 0,
         4, NULL},
        {"start_expanded_16", 0x10, 0x10, {.n_sensors = 16}, NULL, 0, 16, NULL},
        {"start_lower_hemi", 0xB0, 0x02, {.n_sensors = 2, .hemisphere = SKC_HEMI_POS_Z}, NULL, 0,
         2, NULL},
    };
    tracker_seeds("fob", fob, sizeof fob / sizeof fob[0]);

    static const uint8_t ext[] = {52, 61, 1}, spaced[] = {2, 0, 4, 0, 1},
                         cosines[] = {2, 5, 6, 7, 11, 1};
    static const struct tracker_seed fastrak[] = {
        {"raw_binary_quat_4", 0x00, 0x00, {0}, NULL, 0, 4, NULL},
        {"raw_ascii_euler_2", 0x06, 0x02, {.n_sensors = 2, .euler = 1, .ascii = 1}, NULL, 0, 2,
         NULL},
        {"raw_binary_cosines_cm_1", 0x09, 0x01, {.n_sensors = 1, .matrix = 1, .metric = 1}, NULL,
         0, 1, NULL},
        {"start_binary_quat", 0x10, 0x00, {0}, NULL, 0, 4, NULL},
        {"start_ascii_cosines_2", 0x15, 0x02, {.n_sensors = 2, .matrix = 1, .ascii = 1}, NULL, 0,
         2, NULL},
        {"list_extended_binary", 0x00, 0x0A, {.n_sensors = 2}, ext, sizeof ext, 2, NULL},
        {"list_extended_ascii", 0x04, 0x0A, {.n_sensors = 2, .ascii = 1}, ext, sizeof ext, 2,
         NULL},
        {"list_spaces_ascii", 0x06, 0x09, {.n_sensors = 1, .euler = 1, .ascii = 1}, spaced,
         sizeof spaced, 1, NULL},
        {"start_list_cosines", 0x10, 0x0C, {.n_sensors = 4}, cosines, sizeof cosines, 4, NULL},
    };
    tracker_seeds("fastrak", fastrak, sizeof fastrak / sizeof fastrak[0]);

    static const uint8_t framed[] = {2, 7, 9, 8, 1}, ext2[] = {3, 5, 0, 10, 11, 1};
    static const struct tracker_seed liberty[] = {
        {"raw_quat_4", 0x00, 0x04, {.n_sensors = 4}, NULL, 0, 4, NULL},
        {"raw_euler_cm_2", 0x0A, 0x02, {.n_sensors = 2, .euler = 1, .metric = 1}, NULL, 0, 2,
         NULL},
        {"start_all", 0x10, 0x00, {0}, NULL, 0, 4, NULL},
        {"start_patriot_2", 0x10, 0x02, {.n_sensors = 2}, NULL, 0, 2, "PA"},
        {"start_latus_euler_3", 0x12, 0x03, {.n_sensors = 3, .euler = 1}, NULL, 0, 3, "LU"},
        {"list_frame_count", 0x00, 0x22, {.n_sensors = 2}, framed, sizeof framed, 2, NULL},
        {"list_extended_euler", 0x02, 0x21, {.n_sensors = 1, .euler = 1}, ext2, sizeof ext2, 1,
         NULL},
    };
    tracker_seeds("liberty", liberty, sizeof liberty / sizeof liberty[0]);

    /* device commands beyond the host's dialogue */
    static const char fob_cmds[] = "B" "O\x00" "O\x0f" "O\x24" "O\x10" "P\x32\x02" "\xF1" "]"
                                   "\xF2" "L\x0C\x01" "P\x03\x01\x00" "\xE0" "V" "\xA0\x05" "X"
                                   "O\xff" "@" "F" "G" "M" "b" "P\x23\x01" "\x2F";
    device_extra("fob", "commands_flock_3", 0x00, 0x03, 64, 0x00, fob_cmds, sizeof fob_cmds - 1,
                 0);
    device_extra("fob", "standby_error_2", 0x00, 0x02, 255, 0x22, fob_cmds, sizeof fob_cmds - 1,
                 1);
    device_extra("fob", "roundtrip_quat", 0x08, 0x02, 255, 0x00, "", 0, 4);
    static const char fastrak_cmds[] = "S" "O1\r" "l1\r" "O2,2,4,1\r" "H1,0,0,-1\r" "l3,0\r"
                                       "x1\r" "O1,2,0,11,1\r" "F" "P" "C" "c" "\x19" "u" "D"
                                       "O9,2\r" "l1,2\r" "O1,1.5\r" "Z\r" "W";
    device_extra("fastrak", "commands", 0x00, 0x00, 255, 0, fastrak_cmds, sizeof fastrak_cmds - 1,
                 2);
    device_extra("fastrak", "small_reply", 0x10, 0x02, 20, 0, fastrak_cmds,
                 sizeof fastrak_cmds - 1, 0);
    device_extra("fastrak", "roundtrip_ascii", 0x12, 0x02, 255, 0, "", 0, 4);
    static const char liberty_cmds[] = "\x15" "0\r" "\x16\r" "O*,2,7,9,1\r" "H1,0,0,1\r" "U1\r"
                                       "F1\r" "Q0\r" "C\r" "P" "o2,2,4,8,1\r" "h*,1,0,0\r" "F0\r"
                                       "\x19\r" "O17,2\r" "c\r";
    device_extra("liberty", "commands", 0x00, 0x00, 255, 0, liberty_cmds,
                 sizeof liberty_cmds - 1, 2);
    device_extra("liberty", "patriot_small_reply", 0x00, 0x00, 11, 1, liberty_cmds,
                 sizeof liberty_cmds - 1, 1);
    device_extra("liberty", "roundtrip_euler", 0x02, 0x02, 255, 0, "", 0, 4);
}

/* ---- text formats ----------------------------------------------------------------- */

static void text_seed(const char *harness, const char *name, const uint8_t *prefix,
                      size_t n_prefix, const char *text, size_t n)
{
    static struct buf b;
    b.n = 0;
    put(&b, prefix, n_prefix);
    put(&b, text, n);
    save(harness, name, &b);
}

static void texts(void)
{
    static char t[1 << 15];
    size_t n;
    /* pose CSV */
    static const char *const csvs[] = {"ktk_walk", "biobuddy_right_hip", "polhemus_90degX_clean"};
    for (int i = 0; i < 3; i++) {
        char rel[128];
        snprintf(rel, sizeof rel, "real/%s.csv", csvs[i]);
        n = head_lines(rel, t, 4000, 40);
        text_seed("csv", csvs[i], NULL, 0, t, n);
    }
    static const char edge[] =
        "\r\n# a comment first\r\ntime,sensor,x,y,z,qw,qx,qy,qz\r\n"
        "0.0,a,0.1,0.2,0.3,1,0,0,0\r\n0.0,b,1e-3,-2.5E+0,0,0.7071068,0.7071068,0,0 \r\n"
        "# mid comment\n0.01,a,0.1,0.2,0.3,1,0,0,0,9\n0.01,a,x,0,0,1,0,0,0\n"
        "0.01,,0,0,0,1,0,0,0\n0.02,c c,0,0,0,1,0,0,0\nnan,a,inf,0,0,1,0,0,0\n0.03,a,0,0,0,1,0,0";
    text_seed("csv", "edge_cases", NULL, 0, edge, sizeof edge - 1);
    static const char badhead[] = "time,sensor,x,y,z,qx,qy,qz,qw\n0,a,0,0,0,1,0,0,0\n";
    text_seed("csv", "wrong_header", NULL, 0, badhead, sizeof badhead - 1);

    /* hierarchy: byte 0 calibrator set-up, byte 1 error buffer size */
    static const uint8_t h0[2] = {0x00, 0xFF}, h3[2] = {0x0B, 0x40};
    n = slurp("real/biobuddy_hip.hier", t, sizeof t);
    text_seed("hierarchy", "biobuddy_hip", h0, 2, t, n);
    static const char pig[] = "# Plug-in Gait, ktk_walk.csv's sensors\n"
                              "pelvis   -\t# the root\nl_femur  pelvis\r\nl_tibia l_femur\n"
                              "l_foot l_tibia\n\n  r_femur pelvis\nr_tibia r_femur\nr_foot r_tibia";
    text_seed("hierarchy", "plug_in_gait", h0, 2, pig, sizeof pig - 1);
    static const char pre[] = "x p2\np0 -\nq x # p1, p2 chained to p0 already\n";
    text_seed("hierarchy", "prenamed_chain", h3, 2, pre, sizeof pre - 1);
    static const char cyc[] = "a b\nb a\nc -\n";
    text_seed("hierarchy", "cycle", h0, 2, cyc, sizeof cyc - 1);

    /* capture description */
    n = slurp("fob/ktk_walk.fob.meta", t, sizeof t);
    text_seed("meta", "ktk_walk_fob", NULL, 0, t, n);
    static const char m2[] = "tracker=liberty\r\nsensors=s1,s2\r\nrate_hz=240\r\n# note\r\n"
                             "started=2026-12-14T10:00:00Z\r\nport=/dev/ttyUSB0\r\nfuture=1\r\n";
    text_seed("meta", "liberty_crlf", NULL, 0, m2, sizeof m2 - 1);
    static const char m3[] = "tracker=fastrak\nsensors=\nscale_in=0\nrate_hz=1.2e2 \n";
    text_seed("meta", "fastrak_no_sensors", NULL, 0, m3, sizeof m3 - 1);
    static const char m4[] = "tracker=csv\nsensors=a,b,a,,c\n";
    text_seed("meta", "csv_names", NULL, 0, m4, sizeof m4 - 1);
}

/* ---- the whole input path --------------------------------------------------------- */

static void stream_seed(const char *name, const uint8_t hdr[7], const uint8_t *parents,
                        size_t n_parents, const uint8_t *bytes, size_t n)
{
    static struct buf b;
    b.n = 0;
    put(&b, hdr, 7);
    put(&b, parents, n_parents);
    put(&b, bytes, n);
    save("stream", name, &b);
}

static void streams(void)
{
    static char t[1 << 15];
    static uint8_t r[1 << 15];
    /* b0 format|mode|clock|restart|orient|ascii, b1 names|scale|cm, b2 rate,
    ** b3 root, b4 chunk-1, b5 restart point, b6 clock step ms */
    static const uint8_t csv_infer[7] = {0x00, 0x00, 0, 0, 255, 0, 0};
    size_t n = head_lines("real/ktk_walk.csv", t, 6000, 400);
    stream_seed("csv_walk", csv_infer, NULL, 0, (const uint8_t *)t, n);
    static const uint8_t csv_clock[7] = {0x08, 0x00, 0, 2, 63, 0, 9};
    n = head_lines("real/biobuddy_right_hip.csv", t, 6000, 400);
    stream_seed("csv_hip_clock", csv_clock, NULL, 0, (const uint8_t *)t, n);
    n = head_lines("real/polhemus_90degX_clean.csv", t, 6000, 400);
    stream_seed("csv_polhemus", csv_infer, NULL, 0, (const uint8_t *)t, n);

    /* the real FOB capture: 7 birds, 72 in, 100 Hz (its .meta) */
    static const uint8_t fob_walk[7] = {0x01, 0x07 | 2 << 5, 100, 0, 127, 0, 0};
    n = slurp("fob/ktk_walk.fob", (char *)r, 6000);
    stream_seed("fob_capture_walk", fob_walk, NULL, 0, r, n);
    static const uint8_t fob_given[7] = {0x05 | 0x10, 0x07 | 2 << 5, 100, 0, 31, 128, 0};
    static const uint8_t pig[7] = {0, 1, 2, 3, 1, 5, 6}; /* parent + 1 */
    stream_seed("fob_capture_given_restart", fob_given, pig, 7, r, n);

    /* FASTRAK and LIBERTY streams of the walk, encoded */
    struct skc_device d;
    struct skc_driver_opts o = {.n_sensors = 4};
    static struct buf b;
    b.n = 0;
    if (skc_device_init(&d, "fastrak", &o) != SKC_OK)
        exit(1);
    put_records(&b, &d, 4, 45, 0);
    static const uint8_t ft[7] = {0x02 | 0x08, 0x04, 0, 1, 200, 0, 7};
    stream_seed("fastrak_walk_clock", ft, NULL, 0, b.b, b.n);
    b.n = 0;
    o = (struct skc_driver_opts){.n_sensors = 3, .euler = 1, .ascii = 1};
    if (skc_device_init(&d, "fastrak", &o) != SKC_OK)
        exit(1);
    put_records(&b, &d, 3, 40, 20);
    static const uint8_t fta[7] = {0x02 | 0x04 | 2 << 5 | 0x80, 0x03, 60, 0, 0, 0, 0};
    static const uint8_t chain[3] = {0, 1, 2};
    stream_seed("fastrak_ascii_given", fta, chain, 3, b.b, b.n);
    b.n = 0;
    o = (struct skc_driver_opts){.n_sensors = 7};
    if (skc_device_init(&d, "liberty", &o) != SKC_OK)
        exit(1);
    for (int k = 0; k < 20; k++)
        for (unsigned s = 0; s < 7; s++) {
            uint8_t rec[512];
            struct skc_sample x = walk_sample(k, s, 0);
            x.time_s = k / 100.0;
            put(&b, rec, skc_device_encode(&d, &x, rec, sizeof rec));
        }
    static const uint8_t lib[7] = {0x03 | 0x10, 0x07, 0, 0, 90, 100, 0};
    stream_seed("liberty_walk_restart", lib, NULL, 0, b.b, b.n);
}

/* ---- the simulator's readers ------------------------------------------------------- */

static void sims(void)
{
    static char t[1 << 20], out[1 << 15];
    size_t n = slurp("cmu/131_01.bvh", t, sizeof t - 1);
    t[n] = '\0';
    /* the hierarchy, then 3 frames */
    char *motion = strstr(t, "MOTION");
    char *time = motion ? strstr(motion, "Frame Time:") : NULL;
    if (!time)
        exit(1);
    char *p = strchr(time, '\n') + 1;
    for (int k = 0; k < 3; k++)
        p = strchr(p, '\n') + 1;
    size_t k = (size_t)snprintf(out, sizeof out, "%.*sMOTION\nFrames: 3\n%.*s",
                                (int)(motion - t), t, (int)(p - time), time);
    text_seed("bvh", "cmu_131_01_3frames", NULL, 0, out, k);
    static const char tiny[] = "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n"
                               "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                               "  JOINT thigh\n  {\n    OFFSET 0 -10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
                               "    JOINT shin\n    {\n      OFFSET 0 -40 0\n      CHANNELS 1 Xrotation\n"
                               "      End Site\n      {\n        OFFSET 0 -40 0\n      }\n    }\n  }\n}\n"
                               "MOTION\nFrames: 2\nFrame Time: 0.01\n"
                               "0 90 0 0 0 0 10 20 30 45\n1 90 0 5 0 0 15 20 35 90\n";
    text_seed("bvh", "tiny_leg", NULL, 0, tiny, sizeof tiny - 1);

    /* ASF, NUL, the AMC's header and first 2 frames */
    n = slurp("cmu/01.asf", t, sizeof t);
    memcpy(out, t, n);
    k = n;
    out[k++] = '\0';
    n = slurp("cmu/01_01.amc", t, sizeof t - 1);
    t[n] = '\0';
    char *f3 = strstr(t, "\n3\r\n");
    if (!f3)
        f3 = strstr(t, "\n3\n");
    if (!f3)
        exit(1);
    memcpy(out + k, t, (size_t)(f3 + 1 - t));
    k += (size_t)(f3 + 1 - t);
    text_seed("asf", "cmu_01_2frames", NULL, 0, out, k);
    static const char asf[] = ":version 1.10\n:units\n  length 0.45\n  angle deg\n:root\n"
                              "   order TX TY TZ RZ RY RX\n   axis XYZ\n   position 0 0 0\n"
                              "   orientation 0 0 0\n:bonedata\n  begin\n    id 1\n    name femur\n"
                              "    direction 0 -1 0\n    length 7\n    axis 0 0 20 XYZ\n"
                              "    dof rx ry rz\n    limits (-160.0 20.0)\n (-70.0 70.0)\n (-60.0 70.0)\n"
                              "  end\n  begin\n    id 2\n    name tibia\n    direction 0 -1 0\n"
                              "    length 7\n    axis 0 0 20 XYZ\n    dof rx\n  end\n:hierarchy\n"
                              "  begin\n    root femur\n    femur tibia\n  end\n";
    static const char amc[] = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nfemur 10 0 5\n"
                              "tibia 20\n2\nroot 1 0 0 0 10 0\nfemur 20 5 5\ntibia 45\n";
    k = 0;
    memcpy(out, asf, sizeof asf - 1);
    k = sizeof asf - 1;
    out[k++] = '\0';
    memcpy(out + k, amc, sizeof amc - 1);
    k += sizeof amc - 1;
    text_seed("asf", "tiny_leg", NULL, 0, out, k);
}

/* ---- checkpoints: the walk accumulated, inferred and given ----------------------- */

static void checkpoint_seed(const char *name, int given, int regress)
{
    static struct skc_calib c;
    static uint8_t img[1 << 17];
    static struct buf b;
    skc_calib_init(&c, given ? SKC_HIER_GIVEN : SKC_HIER_INFER);
    for (int i = 0; i < WALK_SENSORS; i++) {
        char nm[8];
        int idx;
        snprintf(nm, sizeof nm, "s%d", i);
        if (skc_calib_sensor(&c, nm, &idx) != SKC_OK)
            exit(1);
        if (given && i > 0 && skc_calib_set_parent(&c, i, i - 1) != SKC_OK)
            exit(1);
    }
    for (int k = 0; k < walk_frames; k++) {
        struct skc_frame f;
        f.time_s = k / 100.0;
        f.present = (1u << WALK_SENSORS) - 1;
        for (unsigned i = 0; i < WALK_SENSORS; i++)
            f.sample[i] = walk_sample(k, i, k & 1);
        if (skc_calib_add_frame(&c, &f) != SKC_OK)
            exit(1);
    }
    /* solved: the image carries the last solve and the slip watch too */
    if (skc_calib_solve(&c) != SKC_OK)
        exit(1);
    /* src/checkpoint.c: a finite 4.6e165 in a pair's off-diagonal block
    ** passed the reader and overflowed the joint solve, which then failed */
    if (regress)
        c.pair[skc_calib_pair_index(0, 3)].A[5] = 4.6e165;
    size_t len = 0;
    if (skc_checkpoint_encode(&c, img, sizeof img, &len) != SKC_OK || len < 32)
        exit(1);
    /* whole, as read from a file */
    b.n = 0;
    put8(&b, given ? 2 : 0);
    put8(&b, 200);
    put(&b, img, len);
    if (!regress)
        save("checkpoint", name, &b);
    /* the payload, for the harness to seal */
    char sealed[64];
    snprintf(sealed, sizeof sealed, "%s_sealed", name);
    b.n = 0;
    put8(&b, 1);
    put8(&b, 64);
    put(&b, img + 32, len - 32);
    save("checkpoint", sealed, &b);
}

static void checkpoints(void)
{
    checkpoint_seed("walk_inferred", 0, 0);
    checkpoint_seed("walk_given", 1, 0);
    checkpoint_seed("regress_huge_accumulator", 0, 1);
}

/* ---- regressions: inputs that once crashed a reader (README.md) ------------------- */

static void regressions(void)
{
    /* tools/sim/asf.c parse_asf: a second "dof" line overran dof[3] */
    static const char two_dof[] = ":root\n   order TX TY TZ RX RY RZ\n:bonedata\n  begin\n"
                                  "    name a\n    dof rx ry rz\n    dof rx\n  end\n:hierarchy\n"
                                  "  begin\n    root a\n  end\n";
    text_seed("asf", "regress_two_dof_lines", NULL, 0, two_dof, sizeof two_dof - 1);

    /* drivers/fob.c map_plain: a bad replay address fell back to i + 1, which
    ** another sensor could hold: two sensors at one address */
    static const uint8_t fob_addr[] = {0x40, 0xff, 0x24, 0x49, 0x1b, 0x53, 0x01, 0x7b, 0x7c};
    static struct buf fb;
    fb.n = 0;
    put(&fb, fob_addr, sizeof fob_addr);
    save("fob", "regress_address_fallback", &fb);

    /* tools/sim/bvh.c skc_sim_bvh_load: "Frames: 99999999" in a 100-byte file
    ** allocated 3.2 GB before finding the file short */
    static const char big[] = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\n"
                              "MOTION\nFrames: 99999999\nFrame Time: 0.01\n1\n";
    text_seed("bvh", "regress_frames_beyond_file", NULL, 0, big, sizeof big - 1);

    /* tools/sim/bvh.c skc_sim_bvh_load: a frame time over 100 s (rate below
    ** 0.01 Hz) was "rounded" to a rate of 0 Hz */
    static const char slow[] = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\n"
                               "MOTION\nFrames: 2\nFrame Time: 601\n1\n2\n";
    text_seed("bvh", "regress_slow_frame_time", NULL, 0, slow, sizeof slow - 1);

    /* drivers/fastrak.c station_cmd: an output list set with
    ** skc_fastrak_parser_set_list too long for one O command ran its text past
    ** skc_cmd.out[96] */
    static struct buf b;
    b.n = 0;
    static const uint8_t head[2] = {0x10, 0x09};
    put(&b, head, 2);
    uint8_t items[32] = {2, 11};
    memset(items + 2, 50, 30);
    put8(&b, 31);
    put(&b, items, 32);
    struct skc_device d;
    struct skc_driver_opts o = {0};
    uint8_t status[256];
    size_t n = 0;
    if (skc_device_init(&d, "fastrak", &o) != SKC_OK)
        exit(1);
    (void)skc_device_host_byte(&d, 'S', status, sizeof status, &n);
    if (n < 54)
        exit(1);
    put8(&b, 54);
    put(&b, status, 54);
    save("fastrak", "regress_long_output_list", &b);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: gen_corpus OUTDIR DATADIR\n");
        return 2;
    }
    outdir = argv[1];
    datadir = argv[2];
    if (mkdir(outdir, 0777) != 0 && errno != EEXIST) {
        perror(outdir);
        return 1;
    }
    load_walk();
    trackers();
    texts();
    streams();
    sims();
    checkpoints();
    regressions();
    return 0;
}
