/*
** liberty.c: Polhemus LIBERTY and PATRIOT (and Liberty Latus) binary frames
** over RS-232.
**
** Wire (docs/protocols.md 3.1, 3.2; S1 vrpn_Tracker_Liberty.C and
** vrpn_Tracker_LibertyHS.C, S11 liberty_protocol.h):
**
**   byte 0-1  frame tag  'L''Y' Liberty, 'P''A' Patriot, 'L''U' Latus
**        2    station, binary, 1-based
**        3    initiating command: 'C' continuous, 'P' single, 21 (^U) stations
**        4    error indicator (0 or ' ' = none; anything else is flagged)
**        5    reserved
**        6-7  size, uint16 little-endian
**   payload   the output-list items in list order:
**     item  0 ' ' (1)          1 CR LF (2)
**     item  2 position x y z   3 float32      3 extended position (3 float32)
**     item  4 az el roll       3 float32      5 extended Euler    (3 float32)
**     item  7 quaternion W X Y Z   4 float32
**     item  8 timestamp, ms    uint32         9 frame count   uint32
**     item 10 stylus           uint32        11 distortion    int32
**   all little-endian; positions in inches (default) or centimetres.
**
** The size field. Very probably the payload length after the 8-byte header
** (the worked example says 26 for list 2,4,1), but neither open driver checks
** it and no manual text was found (docs/protocols.md 3.1 [U]). Decision: the record
** length comes from the output list, as both drivers do; the size field is
** compared with it and a mismatch is counted (skc_liberty_size_mismatches) but
** the record is not dropped. A tracker whose field means something else (the
** frame length, say) then still works, and the count says so. The emulated
** tracker writes the payload length.
**
** Orientation conventions, as concluded from the sources:
**   Quaternion: W first, sensor-to-world as sent (VRPN vrpn_Tracker_Liberty.C
**     reads W X Y Z into its source-from-sensor quaternion unchanged; S11
**     publishes it unchanged as the ROS transform source -> station).
**   Euler: the FASTRAK's az, el, roll, R = Rz(az) Ry(el) Rx(roll), taken as the
**     same in the Polhemus family (S11 names the floats azimuth, elevation,
**     roll); not checked against a Liberty manual.
**   Item 6 (direction-cosine matrix) is not verified and not supported.
**
** Start-up (S1 reset(), S11): CR 'P' (single record: ends continuous output),
** F1 (binary), U0 / U1 (inches / cm) [U: the Patriot manual lists "U Set
** Units" without its values in what is stored; ana-GT/trackerd, written for a
** Liberty HS, sends U1 "in cm"; VRPN and S11 send no U and read inches, our
** default], H*,x,y,z, O*,2,7,8,1
** (position, quaternion, timestamp, CR LF; 4 for Euler), Q0 (zero the
** timestamp, S1; not after a reconnect within a take, opts.keep_clock: the
** timestamp is the take's clock and runs on across the gap), ^U0 (active
** stations: uint16 detected and active bitmaps, S11), C (continuous).
** Commands end with CR; 'P' takes none (S1).
**
** Parser: byte at a time, at most 8 + 256 bytes a frame. It syncs on the tag,
** a station in use and a data command ('C' or 'P'); a frame whose trailing
** CR LF / spaces are wrong or whose floats are not finite is dropped, counted,
** and the bytes after its first are searched again for a tag.
*/
#include "liberty.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "skelcal/pose.h"
#include "wire.h"

#define HEADER 8
#define MAX_PAYLOAD 256
#define LINE_MAX 96
#define CMD_STATIONS 21 /* ^U */
#define STATIONS_REPLY (HEADER + 4)
#define LIBERTY_HZ 240.0

/* ---- protocol tables -------------------------------------------------------- */

enum kind {
    K_SPACE = 0, K_CRLF, K_POS, K_EULER, K_QUAT, K_TIME, K_FRAME, K_STYLUS, K_DISTORTION
};

/* Output-list items (docs/protocols.md 3.1; S1, S11): bytes on the wire. */
struct item {
    uint8_t id;
    uint8_t kind;
    uint8_t size;
};
static const struct item items[] = {
    {0, K_SPACE, 1},  {1, K_CRLF, 2},  {2, K_POS, 12},   {3, K_POS, 12},
    {4, K_EULER, 12}, {5, K_EULER, 12}, {7, K_QUAT, 16},  {8, K_TIME, 4},
    {9, K_FRAME, 4},  {10, K_STYLUS, 4}, {11, K_DISTORTION, 4},
};
#define N_ITEMS (sizeof items / sizeof items[0])

/* Frame tags (S1). */
static const char tags[][3] = {"LY", "PA", "LU"};
#define N_TAGS (sizeof tags / sizeof tags[0])

/* Hemisphere zenith vectors per enum skc_hemisphere (H*,x,y,z; S11). */
static const int8_t hemispheres[][3] = {
    {1, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
};
#define N_HEMIS (sizeof hemispheres / sizeof hemispheres[0])

static const struct item *item_of(unsigned id)
{
    for (unsigned i = 0; i < N_ITEMS; i++)
        if (items[i].id == id)
            return &items[i];
    return NULL;
}

/* Payload bytes of a list; 0 if an item is unknown or it is too long. */
static size_t payload_len(const uint8_t *ids, size_t n)
{
    size_t len = 0;
    for (size_t i = 0; i < n; i++) {
        const struct item *it = item_of(ids[i]);
        if (!it)
            return 0;
        len += it->size;
    }
    return len <= MAX_PAYLOAD ? len : 0;
}

static size_t host_list(const struct skc_driver_opts *o, uint8_t *ids)
{
    size_t n = 0;
    ids[n++] = 2;
    ids[n++] = o->euler ? 4 : 7;
    ids[n++] = 8;
    ids[n++] = 1;
    return n;
}

static int is_tag(uint8_t a, uint8_t b)
{
    for (unsigned i = 0; i < N_TAGS; i++)
        if (a == (uint8_t)tags[i][0] && b == (uint8_t)tags[i][1])
            return 1;
    return 0;
}

/* ---- host side ------------------------------------------------------------------- */

enum host_step {
    H_BEGIN = 0, H_STOP, H_BINARY, H_UNITS, H_HEMI, H_LIST, H_CLEAR, H_STATIONS, H_STREAM,
    H_DONE
};

struct host {
    uint8_t list[SKC_LIBERTY_MAX_ITEMS];
    uint8_t n_list;
    uint8_t metric;
    uint8_t n_stations; /* stations 1..n in use */
    uint16_t payload;   /* bytes after the header */
    uint8_t buf[HEADER + MAX_PAYLOAD];
    uint16_t len;
    uint8_t step;
    struct skc_driver_opts opts;
    struct skc_driver_stats stats;
    uint64_t size_mismatch;
    char err[160];
};
_Static_assert(sizeof(struct host) <= SKC_DRIVER_STATE_MAX, "liberty host state too big");

/* The first error wins (wire.h). */
#define set_error(h, ...) skc_wire_error((h)->err, sizeof (h)->err, __VA_ARGS__)

static void host_init(void *st, const struct skc_driver_opts *opts)
{
    struct host *h = st;
    memset(h, 0, sizeof *h);
    if (opts)
        h->opts = *opts;
    unsigned n = h->opts.n_sensors ? h->opts.n_sensors : SKC_LIBERTY_STATIONS;
    if (n > SKC_LIBERTY_STATIONS) {
        set_error(h, "liberty: %u stations asked for; at most %d", n, SKC_LIBERTY_STATIONS);
        n = SKC_LIBERTY_STATIONS;
    }
    if ((unsigned)h->opts.hemisphere >= N_HEMIS)
        set_error(h, "liberty: unknown hemisphere %d", (int)h->opts.hemisphere);
    h->n_stations = (uint8_t)n;
    h->n_list = (uint8_t)host_list(&h->opts, h->list);
    h->payload = (uint16_t)payload_len(h->list, h->n_list);
    h->metric = h->opts.metric != 0;
}

static enum skc_step send(struct host *h, enum host_step step)
{
    h->step = (uint8_t)step;
    return SKC_STEP_SEND;
}

/* The ^U0 reply: which stations have a sensor detected and active. */
static int read_stations(struct host *h, const uint8_t *r, size_t n)
{
    if (n >= STATIONS_REPLY && (!is_tag(r[0], r[1]) || r[3] != CMD_STATIONS)) {
        set_error(h, "liberty: the reply to the active-station query ^U0 is not a LIBERTY's "
                     "(it begins %02X %02X %02X %02X): is --tracker right, is the baud rate?",
                  r[0], r[1], r[2], r[3]);
        return 0;
    }
    if (n < STATIONS_REPLY) {
        set_error(h, "liberty: no answer to the active-station query ^U0 (got %zu of %d "
                     "bytes): check the cable, the baud rate and that the tracker is on",
                  n, STATIONS_REPLY);
        return 0;
    }
    unsigned on = skc_wire_u16(r + HEADER) & skc_wire_u16(r + HEADER + 2);
    if (!h->opts.n_sensors) {
        unsigned top = 0;
        for (unsigned s = 1; s <= SKC_LIBERTY_STATIONS; s++)
            if (on & (1u << (s - 1)))
                top = s;
        if (!top) {
            set_error(h, "liberty: no station has a sensor (detected 0x%04X, active 0x%04X)",
                      skc_wire_u16(r + HEADER), skc_wire_u16(r + HEADER + 2));
            return 0;
        }
        h->n_stations = (uint8_t)top;
        return 1;
    }
    for (unsigned s = 1; s <= h->n_stations; s++)
        if (!(on & (1u << (s - 1)))) {
            set_error(h, "liberty: station %u has no active sensor (detected 0x%04X, active "
                         "0x%04X): check that it is plugged in", s, skc_wire_u16(r + HEADER),
                      skc_wire_u16(r + HEADER + 2));
            return 0;
        }
    return 1;
}

static enum skc_step host_start(void *st, const uint8_t *r, size_t n, struct skc_cmd *c)
{
    struct host *h = st;
    if (h->err[0])
        return SKC_STEP_FAIL;
    if (!r)
        n = 0;
    switch ((enum host_step)h->step) {
    case H_BEGIN:
        skc_cmd_begin(c, 300, 0);
        skc_cmd_text(c, "\rP"); /* a single record ends continuous output */
        return send(h, H_STOP);
    case H_STOP:
        skc_cmd_begin(c, 100, 0);
        skc_cmd_text(c, "F1\r");
        return send(h, H_BINARY);
    case H_BINARY:
        skc_cmd_begin(c, 100, 0);
        skc_cmd_text(c, "U%d\r", h->metric);
        return send(h, H_UNITS);
    case H_UNITS: {
        const int8_t *v = hemispheres[h->opts.hemisphere];
        skc_cmd_begin(c, 100, 0);
        skc_cmd_text(c, "H*,%d,%d,%d\r", v[0], v[1], v[2]);
        return send(h, H_HEMI);
    }
    case H_HEMI: {
        char txt[64];
        size_t k = 0;
        for (unsigned i = 0; i < h->n_list && k + 5 < sizeof txt; i++)
            k += (size_t)snprintf(txt + k, sizeof txt - k, ",%u", h->list[i]);
        txt[k] = '\0';
        skc_cmd_begin(c, 100, 0);
        skc_cmd_text(c, "O*%s\r", txt);
        return send(h, H_LIST);
    }
    case H_LIST:
        if (!h->opts.keep_clock) {
            skc_cmd_begin(c, 100, 0);
            skc_cmd_text(c, "Q0\r");
            return send(h, H_CLEAR);
        }
        /* a reconnect: the timestamp keeps counting from the take's zero */
        /* fall through */
    case H_CLEAR:
        skc_cmd_begin(c, 500, STATIONS_REPLY);
        skc_cmd_text(c, "\x15" "0\r");
        return send(h, H_STATIONS);
    case H_STATIONS:
        if (!read_stations(h, r, n))
            return SKC_STEP_FAIL;
        skc_cmd_begin(c, 0, 0);
        skc_cmd_text(c, "C\r");
        return send(h, H_STREAM);
    case H_STREAM:
        h->step = H_DONE;
        h->len = 0;
        return SKC_STEP_STREAMING;
    case H_DONE:
        return SKC_STEP_STREAMING;
    }
    set_error(h, "liberty: start-up in an unknown state");
    return SKC_STEP_FAIL;
}

/* ---- parser ---- */

static int header_ok(const void *ctx, const uint8_t *b, size_t n)
{
    const struct host *h = ctx;
    if (n >= 1 && b[0] != 'L' && b[0] != 'P')
        return 0;
    if (n >= 2 && !is_tag(b[0], b[1]))
        return 0;
    if (n >= 3 && (b[2] < 1 || b[2] > h->n_stations))
        return 0;
    if (n >= 4 && b[3] != 'C' && b[3] != 'P')
        return 0;
    return 1;
}

static int decode(struct host *h, struct skc_sample *out)
{
    const uint8_t *p = h->buf + HEADER;
    double pos[3], deg[3], q[4], time_s = (double)NAN;
    int have_pos = 0, have_e = 0, have_q = 0;
    double unit = h->metric ? CM_M : INCH_M;
    for (unsigned i = 0; i < h->n_list; i++) {
        const struct item *it = item_of(h->list[i]);
        switch ((enum kind)it->kind) {
        case K_SPACE:
            if (p[0] != ' ')
                return 0;
            break;
        case K_CRLF:
            if (p[0] != '\r' || p[1] != '\n')
                return 0;
            break;
        case K_POS:
            for (int k = 0; k < 3; k++)
                pos[k] = skc_wire_f32(p + 4 * k) * unit;
            have_pos = 1;
            break;
        case K_EULER:
            for (int k = 0; k < 3; k++)
                deg[k] = skc_wire_f32(p + 4 * k);
            have_e = 1;
            break;
        case K_QUAT:
            for (int k = 0; k < 4; k++)
                q[k] = skc_wire_f32(p + 4 * k);
            have_q = 1;
            break;
        case K_TIME:
            time_s = skc_wire_u32(p) / 1000.0;
            break;
        case K_FRAME:
        case K_STYLUS:
        case K_DISTORTION:
            break;
        }
        p += it->size;
    }
    if (!have_pos || !(have_q || have_e))
        return 0;
    for (int k = 0; k < 3; k++)
        if (!isfinite(pos[k]) || (have_e && !isfinite(deg[k])))
            return 0;
    for (int k = 0; have_q && k < 4; k++)
        if (!isfinite(q[k]))
            return 0;
    memset(out, 0, sizeof *out);
    out->time_s = time_s;
    out->sensor = h->buf[2] - 1u;
    memcpy(out->t_m, pos, sizeof pos);
    if (have_q) {
        out->form = SKC_ROT_QUAT;
        memcpy(out->q, q, sizeof q);
    } else {
        out->form = SKC_ROT_MATRIX;
        skc_euler_deg_to_matrix(deg, out->R);
    }
    return 1;
}

static enum skc_feed host_feed(void *st, uint8_t b, struct skc_sample *out)
{
    struct host *h = st;
    h->stats.bytes++;
    if (h->payload == 0)
        return SKC_FEED_NONE;
    if (!skc_wire_push(h->buf, &h->len, b, 4, HEADER + (size_t)h->payload, header_ok, h,
                       &h->stats.skipped))
        return SKC_FEED_NONE;
    if (!decode(h, out)) {
        h->stats.bad_records++;
        skc_wire_resync(h->buf, &h->len, header_ok, h, &h->stats.skipped);
        return SKC_FEED_NONE;
    }
    if (skc_wire_u16(h->buf + 6) != h->payload)
        h->size_mismatch++;
    if (h->buf[4] != 0 && h->buf[4] != ' ')
        h->stats.flagged++;
    h->stats.records++;
    h->len = 0;
    return SKC_FEED_SAMPLE;
}

static void host_stats(const void *st, struct skc_driver_stats *out)
{
    const struct host *h = st;
    *out = h->stats;
    out->sensors = h->n_stations;
}

static const char *host_error(const void *st)
{
    const struct host *h = st;
    return h->err[0] ? h->err : NULL;
}

uint64_t skc_liberty_size_mismatches(const struct skc_parser *p)
{
    if (!p || p->drv != &skc_driver_liberty)
        return 0;
    const struct host *h = (const void *)p->st.bytes;
    return h->size_mismatch;
}

skc_status skc_liberty_parser_set_list(struct skc_parser *p, const unsigned char *ids,
                                       size_t n)
{
    if (!p || p->drv != &skc_driver_liberty || !ids || n == 0 || n > SKC_LIBERTY_MAX_ITEMS)
        return SKC_ERR_ARG;
    size_t len = payload_len(ids, n);
    int pos = 0, rot = 0;
    for (size_t i = 0; len && i < n; i++) {
        const struct item *it = item_of(ids[i]);
        pos |= it->kind == K_POS;
        rot |= it->kind == K_QUAT || it->kind == K_EULER;
    }
    if (!len || !pos || !rot)
        return SKC_ERR_ARG;
    struct host *h = (void *)p->st.bytes;
    memcpy(h->list, ids, n);
    h->n_list = (uint8_t)n;
    h->payload = (uint16_t)len;
    h->len = 0;
    return SKC_OK;
}

/* ---- device side (the rig's emulated LIBERTY) ---------------------------------------- */

struct station {
    uint8_t present;
    uint8_t n_list;
    uint8_t list[SKC_LIBERTY_MAX_ITEMS];
    int8_t hemi[3];
    uint32_t frames;
};

struct dev {
    struct skc_driver_opts opts;
    struct station st[SKC_LIBERTY_STATIONS];
    uint8_t n_stations;
    uint8_t binary;
    uint8_t metric;
    uint8_t continuous;
    uint8_t zero_pending; /* Q0 seen: the next sample's time is the timestamp's zero */
    uint8_t have_zero;
    double zero_s;
    char tag[2];
    char line[LINE_MAX];
    uint8_t line_len;
    uint8_t overflow;
};
_Static_assert(sizeof(struct dev) <= SKC_DRIVER_STATE_MAX, "liberty device state too big");

static void dev_reset(struct dev *d)
{
    const struct skc_driver_opts *o = &d->opts;
    unsigned n = o->n_sensors ? o->n_sensors : 4;
    if (n > SKC_LIBERTY_STATIONS)
        n = SKC_LIBERTY_STATIONS;
    const int8_t *hemi = hemispheres[(unsigned)o->hemisphere < N_HEMIS ? o->hemisphere : 0];
    memset(d->st, 0, sizeof d->st);
    /* As a host with the same options would have configured it. */
    for (unsigned s = 0; s < SKC_LIBERTY_STATIONS; s++) {
        d->st[s].present = s < n;
        d->st[s].n_list = (uint8_t)host_list(o, d->st[s].list);
        memcpy(d->st[s].hemi, hemi, sizeof d->st[s].hemi);
    }
    d->n_stations = (uint8_t)n;
    d->binary = 1;
    d->metric = o->metric != 0;
    d->continuous = 0;
    d->zero_pending = 0;
    d->have_zero = 0;
    d->line_len = 0;
    d->overflow = 0;
}

static void dev_init(void *st, const struct skc_driver_opts *opts)
{
    struct dev *d = st;
    memset(d, 0, sizeof *d);
    if (opts)
        d->opts = *opts;
    memcpy(d->tag, "LY", 2);
    dev_reset(d);
}

/* Power-on: ASCII output (S1 sends F1 for binary, and starts its reset with
** F0 to read WhoAmI as text), the default list 2,4,1 (S11), inches (S1, S11),
** the +X hemisphere, not continuous. */
static void dev_power_on(void *st)
{
    struct dev *d = st;
    static const uint8_t factory[3] = {2, 4, 1};
    for (unsigned s = 0; s < SKC_LIBERTY_STATIONS; s++) {
        memcpy(d->st[s].list, factory, sizeof factory);
        d->st[s].n_list = sizeof factory;
        memcpy(d->st[s].hemi, hemispheres[0], sizeof d->st[s].hemi);
    }
    d->binary = 0;
    d->metric = 0;
    d->continuous = 0;
    d->line_len = 0;
    d->overflow = 0;
}

void skc_liberty_dev_set_tag(struct skc_device *d, const char *tag)
{
    if (!d || d->drv != &skc_driver_liberty || !tag || strlen(tag) != 2 ||
        !is_tag((uint8_t)tag[0], (uint8_t)tag[1]))
        return;
    struct dev *v = (void *)d->st.bytes;
    memcpy(v->tag, tag, 2);
    if (strcmp(tag, "PA") == 0 && v->n_stations > 2) { /* a PATRIOT has 2 sensor ports */
        for (unsigned s = 2; s < SKC_LIBERTY_STATIONS; s++)
            v->st[s].present = 0;
        v->n_stations = 2;
    }
}

static void frame_header(const struct dev *d, uint8_t *out, unsigned station, uint8_t cmd,
                         size_t payload)
{
    out[0] = (uint8_t)d->tag[0];
    out[1] = (uint8_t)d->tag[1];
    out[2] = (uint8_t)station;
    out[3] = cmd;
    out[4] = 0;
    out[5] = 0;
    skc_wire_put_u16(out + 6, (unsigned)payload);
}

/* Station list "*" or 1..16 from p; the rest after the comma. */
static int parse_station(const char *p, unsigned *lo, unsigned *hi, const char **rest)
{
    if (*p == '*') {
        *lo = 1;
        *hi = SKC_LIBERTY_STATIONS;
        p++;
    } else {
        unsigned s = 0;
        int digits = 0;
        for (; *p >= '0' && *p <= '9' && s < 100; p++, digits++)
            s = s * 10 + (unsigned)(*p - '0');
        if (!digits || s < 1 || s > SKC_LIBERTY_STATIONS)
            return 0;
        *lo = *hi = s;
    }
    if (*p == ',')
        p++;
    else if (*p)
        return 0;
    *rest = p;
    return 1;
}

/* The WhoAmI answer: WHOAMI_LEN bytes of text that start with '0', what S1
** reads (vrpn_Tracker_Liberty.h: whoamilen = 195, the record must begin with
** '0'; its comment says about 196), the lines padded with blanks so that the
** length holds whatever the strings; 0 when cap is too small. */
#define WHOAMI_LEN 195
static size_t whoami(const struct dev *d, uint8_t *out, size_t cap)
{
    char lines[4][64];
    const char *model = memcmp(d->tag, "PA", 2) == 0 ? "PATRIOT" : memcmp(d->tag, "LU", 2) == 0
                                                                       ? "LIBERTY LATUS"
                                                                       : "LIBERTY";
    snprintf(lines[0], sizeof lines[0], "01%c POLHEMUS %s", 0x16, model);
    snprintf(lines[1], sizeof lines[1], "skelcal serial-replay rig");
    snprintf(lines[2], sizeof lines[2], "stations %u, 240 Hz", (unsigned)d->n_stations);
    snprintf(lines[3], sizeof lines[3], "firmware emulated");
    if (cap < WHOAMI_LEN)
        return 0;
    memset(out, ' ', WHOAMI_LEN);
    /* four lines of 48 bytes and 1 blank: 46 characters, CR LF each */
    for (unsigned i = 0; i < 4; i++) {
        size_t n = strlen(lines[i]);
        memcpy(out + 48 * i, lines[i], n < 46 ? n : 46);
        out[48 * i + 46] = '\r';
        out[48 * i + 47] = '\n';
    }
    out[WHOAMI_LEN - 3] = ' ';
    out[WHOAMI_LEN - 2] = '\r';
    out[WHOAMI_LEN - 1] = '\n';
    return WHOAMI_LEN;
}

/* One CR-terminated command in d->line; the event, the reply into out. */
static enum skc_dev_event line_command(struct dev *d, uint8_t *out, size_t cap,
                                       size_t *out_len)
{
    d->line[d->line_len] = '\0';
    char c = d->line[0];
    const char *rest;
    unsigned lo, hi;
    int v[SKC_LIBERTY_MAX_ITEMS + 1];
    int was = d->continuous;
    if (c >= 'a' && c <= 'z') /* not case sensitive, it seems (S1 F1 vs S11 f1) [U] */
        c = (char)(c - 'a' + 'A');
    switch (c) {
    case 'C': /* S1 "C\r"; S11 uses "c\r" for the same */
        d->continuous = 1;
        return SKC_DEV_STREAM_ON;
    case 'F':
        if (d->line[1] == '0' || d->line[1] == '1')
            d->binary = d->line[1] == '1';
        return SKC_DEV_NONE;
    case 'U':
        if (d->line[1] == '0' || d->line[1] == '1')
            d->metric = d->line[1] == '1';
        return SKC_DEV_NONE;
    case 'Q':
        d->zero_pending = 1; /* clear counters: timestamp and frame count */
        for (unsigned s = 0; s < SKC_LIBERTY_STATIONS; s++)
            d->st[s].frames = 0;
        return SKC_DEV_NONE;
    case 'O':
    case 'H': {
        if (!parse_station(d->line + 1, &lo, &hi, &rest))
            return SKC_DEV_NONE;
        int n = skc_wire_parse_ints(rest, v, SKC_LIBERTY_MAX_ITEMS);
        if (n < 0)
            return SKC_DEV_NONE;
        if (c == 'H') {
            if (n != 3)
                return SKC_DEV_NONE;
            for (unsigned s = lo; s <= hi; s++)
                for (int i = 0; i < 3; i++)
                    d->st[s - 1].hemi[i] = (int8_t)(v[i] > 0 ? 1 : v[i] < 0 ? -1 : 0);
            return SKC_DEV_NONE;
        }
        uint8_t ids[SKC_LIBERTY_MAX_ITEMS];
        for (int i = 0; i < n; i++) {
            if (v[i] < 0 || v[i] > 255 || !item_of((unsigned)v[i]))
                return SKC_DEV_NONE; /* refused: the list stays */
            ids[i] = (uint8_t)v[i];
        }
        if (n == 0 || !payload_len(ids, (size_t)n))
            return SKC_DEV_NONE;
        for (unsigned s = lo; s <= hi; s++) {
            memcpy(d->st[s - 1].list, ids, (size_t)n);
            d->st[s - 1].n_list = (uint8_t)n;
        }
        return SKC_DEV_NONE;
    }
    case CMD_STATIONS: /* ^U: active stations, "detected" and "active" bitmaps */
        if (cap >= STATIONS_REPLY) {
            unsigned map = 0;
            for (unsigned s = 0; s < SKC_LIBERTY_STATIONS; s++)
                if (d->st[s].present)
                    map |= 1u << s;
            frame_header(d, out, 0, CMD_STATIONS, 4);
            skc_wire_put_u16(out + HEADER, map);
            skc_wire_put_u16(out + HEADER + 2, map);
            *out_len = STATIONS_REPLY;
        }
        return SKC_DEV_NONE;
    case 0x16: /* ^V: WhoAmI */
        *out_len = whoami(d, out, cap);
        return SKC_DEV_NONE;
    case 0x19: /* ^Y: reinitialise */
        dev_power_on(d);
        return was ? SKC_DEV_STREAM_OFF : SKC_DEV_NONE;
    default:
        return SKC_DEV_NONE; /* filters, boresight, alignment ...: accepted */
    }
}

static enum skc_dev_event dev_host_byte(void *st, uint8_t b, uint8_t *out, size_t cap,
                                        size_t *out_len)
{
    struct dev *d = st;
    *out_len = 0;
    if (d->line_len == 0 && !d->overflow && (b == 'P' || b == 'p')) {
        d->continuous = 0; /* a single record; ends continuous output (S1) */
        return SKC_DEV_POINT;
    }
    if (b == '\r' || b == '\n') {
        enum skc_dev_event ev = SKC_DEV_NONE;
        if (d->line_len && !d->overflow)
            ev = line_command(d, out, cap, out_len);
        d->line_len = 0;
        d->overflow = 0;
        return ev;
    }
    if (d->line_len + 1u < sizeof d->line)
        d->line[d->line_len++] = (char)b;
    else
        d->overflow = 1;
    return SKC_DEV_NONE;
}

/* One item's values in ASCII output (F0) at p: numbers right-aligned in
** fields of 9 (position, angles: 3 decimals; quaternion: 4), counters in 11,
** item 0 a blank and item 1 CR LF. The field widths are skelcal's [U]: no
** Liberty manual at hand. Bytes written, 0 when they do not fit. */
static size_t ascii_item(const struct item *it, const double *v, unsigned nv, uint32_t u,
                         uint8_t *p, size_t cap)
{
    char tmp[64];
    int n = 0;
    switch ((enum kind)it->kind) {
    case K_SPACE:
        n = snprintf(tmp, sizeof tmp, " ");
        break;
    case K_CRLF:
        n = snprintf(tmp, sizeof tmp, "\r\n");
        break;
    case K_TIME:
    case K_FRAME:
    case K_STYLUS:
    case K_DISTORTION:
        n = snprintf(tmp, sizeof tmp, "%11lu", (unsigned long)u);
        break;
    default:
        for (unsigned k = 0; k < nv && n >= 0 && (size_t)n < sizeof tmp; k++)
            n += snprintf(tmp + n, sizeof tmp - (size_t)n, it->kind == K_QUAT ? "%9.4f" : "%9.3f",
                          v[k]);
        break;
    }
    if (n <= 0 || (size_t)n >= sizeof tmp || (size_t)n > cap)
        return 0;
    memcpy(p, tmp, (size_t)n);
    return (size_t)n;
}

static size_t dev_encode(void *st, const struct skc_sample *s, uint8_t *out, size_t cap)
{
    struct dev *d = st;
    if (!s || s->sensor >= SKC_LIBERTY_STATIONS)
        return 0;
    struct station *t = &d->st[s->sensor];
    if (!t->present)
        return 0;
    size_t payload = payload_len(t->list, t->n_list);
    if (!payload || (d->binary && cap < HEADER + payload))
        return 0;
    if (d->zero_pending && isfinite(s->time_s)) {
        d->zero_s = s->time_s;
        d->have_zero = 1;
        d->zero_pending = 0;
    }
    double ms;
    if (isfinite(s->time_s))
        ms = (s->time_s - (d->have_zero ? d->zero_s : 0.0)) * 1000.0;
    else
        ms = t->frames * 1000.0 / LIBERTY_HZ;
    ms = ms < 0.0 ? 0.0 : ms > 4294967295.0 ? 4294967295.0 : ms;
    double R[9], q[4], deg[3], pos[3], unit = d->metric ? CM_M : INCH_M;
    skc_sample_rotation(s, R, q);
    skc_matrix_to_euler_deg(R, deg);
    /* in the half the H vector points into (protocols.md 3.1) */
    double zen[3] = {t->hemi[0], t->hemi[1], t->hemi[2]};
    skc_wire_hemisphere(s->t_m, zen, pos);
    for (int k = 0; k < 3; k++)
        pos[k] /= unit;
    uint8_t cmd = d->continuous ? 'C' : 'P';
    size_t len;
    if (d->binary) {
        frame_header(d, out, s->sensor + 1u, cmd, payload);
        len = HEADER;
    } else {
        /* ASCII: the station in 2 digits, the command, the error (a blank) [U] */
        if (cap < 4)
            return 0;
        snprintf((char *)out, 3, "%02u", s->sensor + 1u);
        out[2] = cmd;
        out[3] = ' ';
        len = 4;
    }
    for (unsigned i = 0; i < t->n_list; i++) {
        const struct item *it = item_of(t->list[i]);
        uint8_t *p = out + len;
        const double *v = it->kind == K_POS ? pos : it->kind == K_EULER ? deg : q;
        unsigned nv = it->kind == K_QUAT ? 4u : 3u;
        uint32_t u = it->kind == K_TIME ? (uint32_t)llround(ms)
                     : it->kind == K_FRAME ? t->frames
                                           : 0u;
        if (!d->binary) {
            size_t n = ascii_item(it, v, nv, u, p, cap - len);
            if (!n)
                return 0;
            len += n;
            continue;
        }
        switch ((enum kind)it->kind) {
        case K_SPACE:
            p[0] = ' ';
            break;
        case K_CRLF:
            p[0] = '\r';
            p[1] = '\n';
            break;
        case K_POS:
        case K_EULER:
        case K_QUAT:
            for (unsigned k = 0; k < nv; k++)
                skc_wire_put_f32(p + 4 * k, v[k]);
            break;
        case K_TIME:
        case K_FRAME:
        case K_STYLUS:
        case K_DISTORTION:
            skc_wire_put_u32(p, u);
            break;
        }
        len += it->size;
    }
    t->frames++;
    return len;
}

const struct skc_driver skc_driver_liberty = {
    .name = "liberty",
    .title = "Polhemus LIBERTY / PATRIOT",
    .default_baud = 115200,
    .default_rate_hz = LIBERTY_HZ, /* S11: 240 Hz for all sensors; a PATRIOT 60 [U] */
    .max_sensors = SKC_LIBERTY_STATIONS,
    .sensor_word = "stations",
    .init = host_init,
    .start = host_start,
    .feed = host_feed,
    .stats = host_stats,
    .error = host_error,
    .dev_init = dev_init,
    .dev_power_on = dev_power_on,
    .dev_host_byte = dev_host_byte,
    .dev_encode = dev_encode,
};
