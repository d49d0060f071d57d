/*
** fastrak.c: Polhemus FASTRAK (and the ISOTRAK II / IS-900 that speak its
** command set) over RS-232, binary ('f') and ASCII ('F') data records.
**
** Wire (docs/protocols.md 2.2-2.4; S9 p.57-60, S1, S4, S5):
**
**   '0' | station '1'..'4' | error char | items of the station's output list
**
**   error char: ' ' = no error, a letter = a BIT warning (S1 accepts them)
**   item  0 / 50  ' '                          1 byte
**   item  1 / 51  CR LF                        2 bytes
**   item  2 / 52  x, y, z position             3 values
**   item  3 / 53  relative movement x, y, z    3 values (decoded, not used)
**   item  4 / 54  azimuth, elevation, roll     3 values, degrees
**   item  5 / 55  x components of the receiver's x, y, z axes   3 values
**   item  6 / 56  y components ...             3 values
**   item  7 / 57  z components ...             3 values
**   item 11 / 61  quaternion Q0 (scalar), Q1, Q2, Q3             4 values
**
**   binary ('f'): each value an IEEE-754 float32, little-endian (S9 p.47)
**   ASCII  ('F'): each value 7 characters, "Sxxx.xx" (position, angles) or
**                 "Sx.xxxx" (cosines, quaternion); extended items
**                 "Sx.xxxxxESxxb", 13 characters (S9 p.59). No length field:
**                 the record length follows from the list.
**   position in inches after 'U', centimetres after 'u' (S4, S1, S9 flags).
**
** Orientation conventions, as concluded from the sources:
**   Euler: R = Rz(az) Ry(el) Rx(roll), sensor-to-world (Vrui PolhemusFastrak.cpp
**     builds exactly this from the three floats; VESS vsFastrak sets ZYX Euler
**     unchanged).
**   Direction cosines: item 5 holds the x components of the receiver's x, y, z
**     axes, so items 5, 6, 7 are the rows of R whose columns are the receiver
**     axes in source coordinates (S9 p.57, Note 3 on p.60: the "a" column is the
**     line of sight, the receiver's x axis). VESS reads them row by row, no
**     transpose.
**   Quaternion: already sensor-to-world, Q0 first (VRPN vrpn_Tracker_Fastrak.C
**     reads W then X Y Z and uses it as the source-from-sensor transform, as
**     every VRPN tracker; VESS vsFastrak uses it unchanged, unlike its Flock
**     driver which conjugates).
**
** Start-up (S1 reset(), S4): 'c', 'S' (status: is it there), 'l1' when no
** stations were asked for (which are on), per station l<st>,1 H<st>,x,y,z O<st>,list (l<st>,0 for stations not used),
** 'U' or 'u', 'f' or 'F', 'S' again (the status flags must show the format and
** units asked for), 'C'. Single-letter commands take no CR; commands with
** parameters end with CR (S9 p.34).
**
** Parser: byte at a time, a record is at most 3 + 254 bytes (S9 p.57). It
** syncs on the header '0' station error-char (S1); a record that fails its
** checks (CR LF and spaces where the list puts them, finite numbers, numbers
** that parse) is dropped, counted, and the bytes after its first are searched
** again for a header. Our lists end with item 1, so each record carries its own
** trailer (S4's resync).
*/
#include "fastrak.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "skelcal/pose.h"
#include "wire.h"

#define HEADER 3
#define MAX_RECORD (HEADER + 254)
/* The 'S' record is 55 bytes (S9 p.69), an IS-900's 54 (S1): ask for what both
** send; the rest is flushed before the next step. */
#define STATUS_ASK 54
#define ACTIVE_REPLY 9 /* "21l1010" CR LF */
#define LINE_MAX 128

/* ---- protocol tables -------------------------------------------------------- */

enum kind { K_SPACE = 0, K_CRLF, K_POS, K_REL, K_EULER, K_DCX, K_DCY, K_DCZ, K_QUAT };

/* Output-list items (S9 p.57, p.59). ascii_w: characters per value (1 / 2 for
** the space and CR LF items); decimals: digits after the point in ASCII. */
struct item {
    uint8_t id;
    uint8_t kind;
    uint8_t nvals;
    uint8_t ascii_w;
    uint8_t decimals; /* 0xFF: extended "Sx.xxxxxESxxb" */
};
#define EXT 0xFF
static const struct item items[] = {
    {0, K_SPACE, 0, 1, 0},   {1, K_CRLF, 0, 2, 0},     {2, K_POS, 3, 7, 2},
    {3, K_REL, 3, 7, 2},     {4, K_EULER, 3, 7, 2},    {5, K_DCX, 3, 7, 4},
    {6, K_DCY, 3, 7, 4},     {7, K_DCZ, 3, 7, 4},      {11, K_QUAT, 4, 7, 4},
    {50, K_SPACE, 0, 1, 0},  {51, K_CRLF, 0, 2, 0},    {52, K_POS, 3, 13, EXT},
    {53, K_REL, 3, 13, EXT}, {54, K_EULER, 3, 13, EXT}, {55, K_DCX, 3, 13, EXT},
    {56, K_DCY, 3, 13, EXT}, {57, K_DCZ, 3, 13, EXT},  {61, K_QUAT, 4, 13, EXT},
};
#define N_ITEMS (sizeof items / sizeof items[0])

/* Hemisphere vectors per enum skc_hemisphere (H<st>,x,y,z; S4, S1: +X default). */
static const int8_t hemispheres[][3] = {
    {1, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
};
#define N_HEMIS (sizeof hemispheres / sizeof hemispheres[0])

/* Status flag bits (S9 p.69): 0 binary, 1 centimetres, 2 compensation, 3
** continuous; bits 4-9 read 1. */
#define SF_BINARY 0x1u
#define SF_CM 0x2u
#define SF_COMP 0x4u
#define SF_CONT 0x8u
#define SF_ONES 0x3F0u

static const struct item *item_of(unsigned id)
{
    for (unsigned i = 0; i < N_ITEMS; i++)
        if (items[i].id == id)
            return &items[i];
    return NULL;
}

static size_t item_size(const struct item *it, int binary)
{
    if (it->kind == K_SPACE)
        return 1;
    if (it->kind == K_CRLF)
        return 2;
    return (size_t)it->nvals * (binary ? 4u : it->ascii_w);
}

/* Record length for a list; 0 if an item is unknown or it is too long. */
static size_t list_len(const uint8_t *ids, size_t n, int binary)
{
    size_t len = HEADER;
    for (size_t i = 0; i < n; i++) {
        const struct item *it = item_of(ids[i]);
        if (!it)
            return 0;
        len += item_size(it, binary);
    }
    return len <= MAX_RECORD ? len : 0;
}

/* The list a host with these options configures: position, orientation, CR LF. */
static size_t host_list(const struct skc_driver_opts *o, uint8_t *ids)
{
    size_t n = 0;
    ids[n++] = 2;
    if (o->euler) {
        ids[n++] = 4;
    } else if (o->matrix) {
        ids[n++] = 5;
        ids[n++] = 6;
        ids[n++] = 7;
    } else {
        ids[n++] = 11;
    }
    ids[n++] = 1;
    return n;
}

/* ---- little-endian float32 and ASCII numbers ------------------------------------ */

int skc_fastrak_parse_number(const char *f, size_t w, double *v)
{
    size_t i = 0;
    double m = 0.0, scale = 1.0;
    int sign = 1, digits = 0, e = 0, esign = 1;
    while (i < w && f[i] == ' ')
        i++;
    if (i < w && (f[i] == '-' || f[i] == '+'))
        sign = f[i++] == '-' ? -1 : 1;
    while (i < w && f[i] == ' ') /* "- 5.00": a sign byte then blanks */
        i++;
    for (; i < w && f[i] >= '0' && f[i] <= '9'; i++, digits++)
        m = m * 10.0 + (f[i] - '0');
    if (i < w && f[i] == '.')
        for (i++; i < w && f[i] >= '0' && f[i] <= '9'; i++, digits++) {
            m = m * 10.0 + (f[i] - '0');
            scale *= 10.0;
        }
    if (!digits)
        return 0;
    if (i < w && (f[i] == 'E' || f[i] == 'e')) {
        int ed = 0;
        i++;
        if (i < w && (f[i] == '-' || f[i] == '+'))
            esign = f[i++] == '-' ? -1 : 1;
        for (; i < w && f[i] >= '0' && f[i] <= '9' && e < 400; i++, ed++)
            e = e * 10 + (f[i] - '0');
        if (!ed)
            return 0;
    }
    while (i < w && f[i] == ' ')
        i++;
    if (i != w)
        return 0;
    *v = sign * m / scale * pow(10.0, esign * e);
    return isfinite(*v);
}

/* One value in the record's ASCII format, exactly width characters. */
static int put_ascii(char *dst, const struct item *it, double v)
{
    char tmp[32];
    int n;
    if (it->decimals == EXT) {
        /* "Sx.xxxxxESxxb": sign byte ('-' or blank), mantissa, exponent, blank */
        n = snprintf(tmp, sizeof tmp, "%c%.5E ", v < 0 ? '-' : ' ', fabs(v));
    } else {
        n = snprintf(tmp, sizeof tmp, "%*.*f", it->ascii_w, it->decimals, v);
    }
    if (n != it->ascii_w)
        return 0;
    memcpy(dst, tmp, (size_t)n);
    return 1;
}

/* ---- host side --------------------------------------------------------------------- */

enum host_step {
    H_BEGIN = 0, H_STOP, H_STATUS, H_ACTIVE, H_STATION, H_UNITS, H_FORMAT, H_VERIFY, H_STREAM,
    H_DONE
};

struct host {
    /* how records are decoded */
    uint8_t list[SKC_FASTRAK_MAX_ITEMS];
    uint8_t n_list;
    uint8_t binary;
    uint8_t metric;
    uint8_t stations;   /* bit s-1: station s in use */
    uint16_t rec_len;
    uint8_t buf[MAX_RECORD];
    uint16_t len;
    /* start-up */
    uint8_t step;
    uint8_t cursor;     /* station 1..4 and which of its commands (l, H, O) */
    uint8_t sub;
    struct skc_driver_opts opts;
    struct skc_driver_stats stats;
    char err[160];
};
_Static_assert(sizeof(struct host) <= SKC_DRIVER_STATE_MAX, "fastrak host state too big");

/* The first error wins (wire.h). */
#define set_error(h, ...) skc_wire_error((h)->err, sizeof (h)->err, __VA_ARGS__)

static unsigned highest_station(unsigned mask)
{
    unsigned n = 0;
    for (unsigned s = 1; s <= SKC_FASTRAK_STATIONS; s++)
        if (mask & (1u << (s - 1)))
            n = s;
    return n;
}

static void host_init(void *st, const struct skc_driver_opts *opts)
{
    struct host *h = st;
    memset(h, 0, sizeof *h);
    if (opts)
        h->opts = *opts;
    unsigned n = h->opts.n_sensors ? h->opts.n_sensors : SKC_FASTRAK_STATIONS;
    if (n > SKC_FASTRAK_STATIONS) {
        set_error(h, "fastrak: %u stations asked for; the FASTRAK has %d", n,
                  SKC_FASTRAK_STATIONS);
        n = SKC_FASTRAK_STATIONS;
    }
    if ((unsigned)h->opts.hemisphere >= N_HEMIS)
        set_error(h, "fastrak: unknown hemisphere %d", (int)h->opts.hemisphere);
    h->stations = (uint8_t)((1u << n) - 1u);
    h->n_list = (uint8_t)host_list(&h->opts, h->list);
    h->binary = !h->opts.ascii;
    h->metric = h->opts.metric != 0;
    h->rec_len = (uint16_t)list_len(h->list, h->n_list, h->binary);
}

static enum skc_step send(struct host *h, enum host_step step)
{
    h->step = (uint8_t)step;
    return SKC_STEP_SEND;
}

static int status_ok(const uint8_t *r, size_t n)
{
    return n >= STATUS_ASK && r[0] == '2' && r[2] == 'S';
}

static int hexval(uint8_t c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

/* The status flags H3 (bytes 4-6), or -1. */
static int status_flags(const uint8_t *r)
{
    int v = 0;
    for (int i = 3; i < 6; i++) {
        int d = hexval(r[i]);
        if (d < 0)
            return -1;
        v = v * 16 + d;
    }
    return v;
}

/* The next per-station command: l<st>,1 / H<st>,... / O<st>,... for stations in
** use, l<st>,0 for the others. */
static enum skc_step station_cmd(struct host *h, struct skc_cmd *c)
{
    while (h->cursor <= SKC_FASTRAK_STATIONS) {
        unsigned s = h->cursor;
        int used = (h->stations >> (s - 1)) & 1;
        unsigned sub = h->sub++;
        if (!used && sub == 0) {
            skc_cmd_begin(c, 100, 0);
            skc_cmd_text(c, "l%u,0\r", s);
            return send(h, H_STATION);
        }
        if (used && sub == 0) {
            skc_cmd_begin(c, 100, 0);
            skc_cmd_text(c, "l%u,1\r", s);
            return send(h, H_STATION);
        }
        if (used && sub == 1) {
            const int8_t *v = hemispheres[h->opts.hemisphere];
            skc_cmd_begin(c, 100, 0);
            skc_cmd_text(c, "H%u,%d,%d,%d\r", s, v[0], v[1], v[2]);
            return send(h, H_STATION);
        }
        if (used && sub == 2) {
            skc_cmd_begin(c, 100, 0);
            skc_cmd_text(c, "O%u", s);
            for (unsigned i = 0; i < h->n_list; i++) {
                size_t k = c->out_len;
                int m = snprintf((char *)c->out + k, sizeof c->out - k, ",%u", h->list[i]);
                if (m < 0 || (size_t)m >= sizeof c->out - k) { /* a list set_list allowed */
                    set_error(h, "fastrak: the output list is too long for one O command");
                    return SKC_STEP_FAIL;
                }
                c->out_len += (size_t)m;
            }
            c->out[c->out_len++] = '\r';
            return send(h, H_STATION);
        }
        h->cursor++;
        h->sub = 0;
    }
    skc_cmd_begin(c, 100, 0);
    skc_cmd_text(c, "%c", h->metric ? 'u' : 'U');
    return send(h, H_UNITS);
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
        skc_cmd_begin(c, 200, 0);
        skc_cmd_text(c, "c"); /* continuous output off */
        return send(h, H_STOP);
    case H_STOP:
        skc_cmd_begin(c, 1000, STATUS_ASK);
        skc_cmd_text(c, "S");
        return send(h, H_STATUS);
    case H_STATUS: {
        if (!status_ok(r, n)) {
            set_error(h, "fastrak: no status record in answer to 'S' (got %zu bytes): check "
                         "the cable, the baud rate and that the FASTRAK is on", n);
            return SKC_STEP_FAIL;
        }
        if (h->opts.n_sensors) {
            h->cursor = 1;
            h->sub = 0;
            return station_cmd(h, c);
        }
        /* None asked for: which stations are on (a station is on when it has
        ** a receiver, S9 p.54). Byte 13 of the status, "the map of present
        ** sensors" (S9 p.69), has no documented encoding: it is the fallback
        ** (as a hex digit, bit s-1 for station s) when the query is not
        ** answered. */
        int map = hexval(r[12]);
        if (map > 0)
            h->stations = (uint8_t)(map & 0xF);
        skc_cmd_begin(c, 200, ACTIVE_REPLY);
        skc_cmd_text(c, "l1\r");
        return send(h, H_ACTIVE);
    }
    case H_ACTIVE: {
        /* "21l" and a '0' or '1' for each of the four stations (S9 p.54; the
        ** IS-900 guide's example "21l1010"; VRPN's first Fastrak driver read
        ** it so) */
        unsigned on = 0;
        int ok = n >= ACTIVE_REPLY - 2 && r[0] == '2' && r[2] == 'l';
        for (unsigned i = 0; ok && i < SKC_FASTRAK_STATIONS; i++) {
            ok = r[3 + i] == '0' || r[3 + i] == '1';
            on |= (r[3 + i] == '1' ? 1u : 0u) << i;
        }
        if (ok && on)
            h->stations = (uint8_t)on;
        h->cursor = 1;
        h->sub = 0;
        return station_cmd(h, c);
    }
    case H_STATION:
        return station_cmd(h, c);
    case H_UNITS:
        skc_cmd_begin(c, 100, 0);
        skc_cmd_text(c, "%c", h->binary ? 'f' : 'F');
        return send(h, H_FORMAT);
    case H_FORMAT:
        skc_cmd_begin(c, 1000, STATUS_ASK);
        skc_cmd_text(c, "S");
        return send(h, H_VERIFY);
    case H_VERIFY: {
        int f = status_ok(r, n) ? status_flags(r) : -1;
        unsigned want = (h->binary ? SF_BINARY : 0u) | (h->metric ? SF_CM : 0u);
        if (f < 0 || ((unsigned)f & (SF_BINARY | SF_CM)) != want) {
            set_error(h, "fastrak: after configuration the status flags are %.3s, expected "
                         "%s and %s", n >= 6 ? (const char *)r + 3 : "???",
                      h->binary ? "binary" : "ASCII", h->metric ? "centimetres" : "inches");
            return SKC_STEP_FAIL;
        }
        skc_cmd_begin(c, 0, 0);
        skc_cmd_text(c, "C");
        return send(h, H_STREAM);
    }
    case H_STREAM:
        h->step = H_DONE;
        h->len = 0;
        return SKC_STEP_STREAMING;
    case H_DONE:
        return SKC_STEP_STREAMING;
    }
    set_error(h, "fastrak: start-up in an unknown state");
    return SKC_STEP_FAIL;
}

/* ---- parser ---- */

/* Could b[0..n) be the start of a record? */
static int header_ok(const void *ctx, const uint8_t *b, size_t n)
{
    const struct host *h = ctx;
    if (n >= 1 && b[0] != '0')
        return 0;
    if (n >= 2 && (b[1] < '1' || b[1] > '4' || !((h->stations >> (b[1] - '1')) & 1)))
        return 0;
    if (n >= 3 && b[2] != ' ' && !((b[2] >= 'A' && b[2] <= 'Z') || (b[2] >= 'a' && b[2] <= 'z')))
        return 0;
    return 1;
}

static int decode(struct host *h, struct skc_sample *out)
{
    const uint8_t *p = h->buf + HEADER;
    double v[4], pos[3], R[9], q[4], deg[3];
    int have_pos = 0, have_q = 0, have_e = 0, have_dc = 0;
    double unit = h->metric ? CM_M : INCH_M;
    for (unsigned i = 0; i < h->n_list; i++) {
        const struct item *it = item_of(h->list[i]);
        if (it->kind == K_SPACE) {
            if (*p != ' ')
                return 0;
            p++;
            continue;
        }
        if (it->kind == K_CRLF) {
            if (p[0] != '\r' || p[1] != '\n')
                return 0;
            p += 2;
            continue;
        }
        for (unsigned k = 0; k < it->nvals; k++) {
            if (h->binary) {
                v[k] = skc_wire_f32(p);
                p += 4;
            } else {
                if (!skc_fastrak_parse_number((const char *)p, it->ascii_w, &v[k]))
                    return 0;
                p += it->ascii_w;
            }
            if (!isfinite(v[k]))
                return 0;
        }
        switch ((enum kind)it->kind) {
        case K_POS:
            for (int k = 0; k < 3; k++)
                pos[k] = v[k] * unit;
            have_pos = 1;
            break;
        case K_EULER:
            memcpy(deg, v, sizeof deg);
            have_e = 1;
            break;
        case K_DCX:
        case K_DCY:
        case K_DCZ: {
            int row = it->kind - K_DCX;
            for (int k = 0; k < 3; k++)
                R[3 * row + k] = v[k];
            have_dc |= 1 << row;
            break;
        }
        case K_QUAT:
            memcpy(q, v, sizeof q);
            have_q = 1;
            break;
        default:
            break;
        }
    }
    if (!have_pos || !(have_q || have_e || have_dc == 7))
        return 0;
    memset(out, 0, sizeof *out);
    out->time_s = (double)NAN;
    out->sensor = (unsigned)(h->buf[1] - '1');
    memcpy(out->t_m, pos, sizeof pos);
    if (have_q) {
        out->form = SKC_ROT_QUAT;
        memcpy(out->q, q, sizeof q);
    } else {
        out->form = SKC_ROT_MATRIX;
        if (have_dc == 7)
            memcpy(out->R, R, sizeof R);
        else
            skc_euler_deg_to_matrix(deg, out->R);
    }
    return 1;
}

/* Drop a bad record's first byte and look for the next header in the rest. */
static enum skc_feed host_feed(void *st, uint8_t b, struct skc_sample *out)
{
    struct host *h = st;
    h->stats.bytes++;
    if (h->rec_len == 0)
        return SKC_FEED_NONE;
    if (!skc_wire_push(h->buf, &h->len, b, HEADER, h->rec_len, header_ok, h, &h->stats.skipped))
        return SKC_FEED_NONE;
    if (!decode(h, out)) {
        h->stats.bad_records++;
        skc_wire_resync(h->buf, &h->len, header_ok, h, &h->stats.skipped);
        return SKC_FEED_NONE;
    }
    if (h->buf[2] != ' ')
        h->stats.flagged++;
    h->stats.records++;
    h->len = 0;
    return SKC_FEED_SAMPLE;
}

static void host_stats(const void *st, struct skc_driver_stats *out)
{
    const struct host *h = st;
    *out = h->stats;
    out->sensors = highest_station(h->stations);
}

static const char *host_error(const void *st)
{
    const struct host *h = st;
    return h->err[0] ? h->err : NULL;
}

size_t skc_fastrak_parser_list(const struct skc_parser *p, unsigned char *ids, size_t cap)
{
    if (!p || p->drv != &skc_driver_fastrak)
        return 0;
    const struct host *h = (const void *)p->st.bytes;
    size_t n = h->n_list < cap ? h->n_list : cap;
    memcpy(ids, h->list, n);
    return h->n_list;
}

skc_status skc_fastrak_parser_set_list(struct skc_parser *p, const unsigned char *ids,
                                       size_t n)
{
    if (!p || p->drv != &skc_driver_fastrak || !ids || n == 0 || n > SKC_FASTRAK_MAX_ITEMS)
        return SKC_ERR_ARG;
    struct host *h = (void *)p->st.bytes;
    size_t len = list_len(ids, n, h->binary);
    int pos = 0, rot = 0, dc = 0;
    for (size_t i = 0; len && i < n; i++) {
        const struct item *it = item_of(ids[i]);
        pos |= it->kind == K_POS;
        rot |= it->kind == K_QUAT || it->kind == K_EULER;
        dc |= it->kind >= K_DCX && it->kind <= K_DCZ ? 1 << (it->kind - K_DCX) : 0;
    }
    if (!len || !pos || !(rot || dc == 7))
        return SKC_ERR_ARG;
    memcpy(h->list, ids, n);
    h->n_list = (uint8_t)n;
    h->rec_len = (uint16_t)len;
    h->len = 0;
    return SKC_OK;
}

/* ---- device side (the rig's emulated FASTRAK) ------------------------------------- */

struct station {
    uint8_t present; /* a receiver is plugged in */
    uint8_t enabled;
    uint8_t n_list;
    uint8_t list[SKC_FASTRAK_MAX_ITEMS];
    int8_t hemi[3];
    double last[3];  /* for item 3, relative movement */
};

struct dev {
    struct skc_driver_opts opts; /* what ^Y / W return to */
    struct station st[SKC_FASTRAK_STATIONS];
    uint8_t binary;
    uint8_t metric;
    uint8_t comp;
    uint8_t continuous;
    char line[LINE_MAX];
    uint8_t line_len;
    uint8_t overflow;
};
_Static_assert(sizeof(struct dev) <= SKC_DRIVER_STATE_MAX, "fastrak device state too big");

static void dev_reset(struct dev *d)
{
    struct skc_driver_opts o = d->opts;
    unsigned n = o.n_sensors ? o.n_sensors : SKC_FASTRAK_STATIONS;
    if (n > SKC_FASTRAK_STATIONS)
        n = SKC_FASTRAK_STATIONS;
    const int8_t *hemi = hemispheres[(unsigned)o.hemisphere < N_HEMIS ? o.hemisphere : 0];
    memset(d->st, 0, sizeof d->st);
    /* As a host with the same options would have configured it, so a stream
    ** encoded without a dialogue decodes with those options. */
    for (unsigned s = 0; s < SKC_FASTRAK_STATIONS; s++) {
        struct station *t = &d->st[s];
        t->present = s < n;
        t->enabled = s < n;
        t->n_list = (uint8_t)host_list(&o, t->list);
        memcpy(t->hemi, hemi, sizeof t->hemi);
    }
    d->binary = !o.ascii;
    d->metric = o.metric != 0;
    d->comp = 0;
    d->continuous = 0;
    d->line_len = 0;
    d->overflow = 0;
}

static void dev_init(void *st, const struct skc_driver_opts *opts)
{
    struct dev *d = st;
    memset(d, 0, sizeof *d);
    if (opts)
        d->opts = *opts;
    dev_reset(d);
}

/* Power-on (S9 p.33, p.47, p.E-2): ASCII output, the list 2,4,1 on every
** station, inches, the +X hemisphere, non-continuous; a station is on when a
** receiver is plugged in (S9 p.54). */
static void dev_power_on(void *st)
{
    struct dev *d = st;
    static const uint8_t factory[3] = {2, 4, 1};
    for (unsigned s = 0; s < SKC_FASTRAK_STATIONS; s++) {
        struct station *t = &d->st[s];
        t->enabled = t->present;
        memcpy(t->list, factory, sizeof factory);
        t->n_list = sizeof factory;
        memcpy(t->hemi, hemispheres[0], sizeof t->hemi);
    }
    d->binary = 0;
    d->metric = 0;
    d->comp = 0;
    d->continuous = 0;
    d->line_len = 0;
    d->overflow = 0;
}

PRINTF_LIKE(3, 4) static size_t put_text(uint8_t *out, size_t cap, const char *fmt, ...)
{
    char tmp[160];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof tmp || (size_t)n > cap)
        return 0;
    memcpy(out, tmp, (size_t)n);
    return (size_t)n;
}

/* The 'S' record (S9 p.68-69), 55 bytes. */
static size_t status_record(const struct dev *d, uint8_t *out, size_t cap)
{
    unsigned flags = SF_ONES | (d->binary ? SF_BINARY : 0u) | (d->metric ? SF_CM : 0u) |
                     (d->comp ? SF_COMP : 0u) | (d->continuous ? SF_CONT : 0u);
    unsigned map = 0, first = 1;
    for (unsigned s = SKC_FASTRAK_STATIONS; s >= 1; s--)
        if (d->st[s - 1].present) {
            map |= 1u << (s - 1);
            first = s;
        }
    /* '2' station 'S' flags(3) BIT(3, blank = none) blank "F3" map blank(2)
    ** version(6) system id(32) CR LF */
    return put_text(out, cap, "2%uS%03X    F3%X  4.0.00%-32.32s\r\n", first, flags, map,
                    "skelcal serial-replay rig");
}

/* "2 E*ERROR*<command>*ERROR* EC<code>" (S9 p.89). */
static size_t error_record(const struct dev *d, int code, uint8_t *out, size_t cap)
{
    return put_text(out, cap, "2 E*ERROR*%.*s*ERROR* EC%d\r\n", (int)d->line_len, d->line,
                    code);
}

/* "<st>,rest" -> station 1..4 in *s and rest; 0 if there is no valid station. */
static int parse_station(const char *p, unsigned *s, const char **rest)
{
    if (*p < '1' || *p > '4')
        return 0;
    *s = (unsigned)(*p - '0');
    p++;
    if (*p == ',')
        p++;
    else if (*p != '\0')
        return 0;
    *rest = p;
    return 1;
}

/* A CR-terminated command in d->line. */
static size_t line_command(struct dev *d, uint8_t *out, size_t cap)
{
    d->line[d->line_len] = '\0';
    const char *rest;
    unsigned s;
    int v[SKC_FASTRAK_MAX_ITEMS + 1];
    char c = d->line[0];
    if (c == 'O' || c == 'l' || c == 'H') {
        if (!parse_station(d->line + 1, &s, &rest))
            return error_record(d, -3, out, cap);
        struct station *t = &d->st[s - 1];
        int n = skc_wire_parse_ints(rest, v, SKC_FASTRAK_MAX_ITEMS);
        if (n < 0)
            return error_record(d, -2, out, cap);
        if (c == 'O') {
            if (n == 0) { /* the list: "2<st>O" then 2 characters an item */
                char txt[2 * SKC_FASTRAK_MAX_ITEMS + 1];
                for (unsigned i = 0; i < t->n_list; i++)
                    snprintf(txt + 2 * i, 3, "%2u", t->list[i] % 100u);
                txt[2 * t->n_list] = '\0';
                return put_text(out, cap, "2%uO%s\r\n", s, txt);
            }
            uint8_t ids[SKC_FASTRAK_MAX_ITEMS];
            for (int i = 0; i < n; i++) {
                if (v[i] < 0 || v[i] > 255 || !item_of((unsigned)v[i]))
                    return error_record(d, -3, out, cap);
                ids[i] = (uint8_t)v[i];
            }
            if (!list_len(ids, (size_t)n, 1) || !list_len(ids, (size_t)n, 0))
                return error_record(d, -5, out, cap);
            memcpy(t->list, ids, (size_t)n);
            t->n_list = (uint8_t)n;
        } else if (c == 'l') {
            if (n == 0) { /* station states "2<st>l" + 4 characters */
                return put_text(out, cap, "2%ul%d%d%d%d\r\n", s, d->st[0].enabled,
                                d->st[1].enabled, d->st[2].enabled, d->st[3].enabled);
            }
            if (v[0] != 0 && v[0] != 1)
                return error_record(d, -3, out, cap);
            t->enabled = (uint8_t)v[0];
        } else {
            if (n != 3)
                return error_record(d, -1, out, cap);
            for (int i = 0; i < 3; i++)
                t->hemi[i] = (int8_t)(v[i] > 0 ? 1 : v[i] < 0 ? -1 : 0);
        }
        return 0;
    }
    /* accepted, no visible effect here: alignment, boresight, filters, stylus
    ** mode and tip offset, increment, sync, configuration text ... */
    static const char accepted[] = "ABGINQRXbevxyr";
    if (c && strchr(accepted, c))
        return 0;
    return error_record(d, -99, out, cap);
}

static enum skc_dev_event dev_host_byte(void *st, uint8_t b, uint8_t *out, size_t cap,
                                        size_t *out_len)
{
    struct dev *d = st;
    int was = d->continuous;
    *out_len = 0;
    if (b == 0x19) {
        /* ^Y reinitialises wherever it comes, a partial line dropped: VRPN's
        ** harder resets send it after letters that start no command (S1
        ** vrpn_Tracker_Fastrak.C reset(): CR, 'Y', 't', ^Y, 'c') */
        dev_power_on(d);
        return was ? SKC_DEV_STREAM_OFF : SKC_DEV_NONE;
    }
    if (d->line_len == 0 && !d->overflow) {
        /* commands without parameters act at once, without CR (S9 p.34) */
        switch (b) {
        case 'C':
            d->continuous = 1;
            return SKC_DEV_STREAM_ON;
        case 'c':
            d->continuous = 0;
            return was ? SKC_DEV_STREAM_OFF : SKC_DEV_NONE;
        case 'P':
            d->continuous = 0;
            return SKC_DEV_POINT;
        case 'f':
        case 'F':
            d->binary = b == 'f';
            return SKC_DEV_NONE;
        case 'U':
        case 'u':
            d->metric = b == 'u';
            return SKC_DEV_NONE;
        case 'D':
        case 'd':
            d->comp = b == 'D';
            return SKC_DEV_NONE;
        case 'S':
            *out_len = status_record(d, out, cap);
            return SKC_DEV_NONE;
        case 'W': /* factory defaults */
            dev_power_on(d);
            return was ? SKC_DEV_STREAM_OFF : SKC_DEV_NONE;
        case 0x0B: /* ^K: save to EEPROM */
        case '\r':
        case '\n':
            return SKC_DEV_NONE;
        default:
            break;
        }
    }
    if (b == '\r' || b == '\n') {
        if (!d->overflow)
            *out_len = line_command(d, out, cap);
        else
            *out_len = error_record(d, -5, out, cap);
        d->line_len = 0;
        d->overflow = 0;
        return SKC_DEV_NONE;
    }
    if (d->line_len + 1u < sizeof d->line)
        d->line[d->line_len++] = (char)b;
    else
        d->overflow = 1;
    return SKC_DEV_NONE;
}

static size_t dev_encode(void *st, const struct skc_sample *s, uint8_t *out, size_t cap)
{
    struct dev *d = st;
    if (!s || s->sensor >= SKC_FASTRAK_STATIONS)
        return 0;
    struct station *t = &d->st[s->sensor];
    if (!t->present || !t->enabled)
        return 0;
    size_t len = list_len(t->list, t->n_list, d->binary);
    if (!len || cap < len)
        return 0;
    double R[9], q[4], deg[3], unit = d->metric ? CM_M : INCH_M;
    skc_sample_rotation(s, R, q);
    skc_matrix_to_euler_deg(R, deg);
    /* in the half the H vector points into (protocols.md 2.1) */
    double zen[3] = {t->hemi[0], t->hemi[1], t->hemi[2]}, pos[3];
    skc_wire_hemisphere(s->t_m, zen, pos);
    out[0] = '0';
    out[1] = (uint8_t)('1' + s->sensor);
    out[2] = ' ';
    uint8_t *p = out + HEADER;
    for (unsigned i = 0; i < t->n_list; i++) {
        const struct item *it = item_of(t->list[i]);
        double v[4] = {0, 0, 0, 0};
        switch ((enum kind)it->kind) {
        case K_SPACE:
            *p++ = ' ';
            continue;
        case K_CRLF:
            *p++ = '\r';
            *p++ = '\n';
            continue;
        case K_POS:
        case K_REL:
            for (int k = 0; k < 3; k++) {
                double x = pos[k] / unit;
                v[k] = it->kind == K_POS ? x : x - t->last[k];
            }
            break;
        case K_EULER:
            memcpy(v, deg, sizeof deg);
            break;
        case K_DCX:
        case K_DCY:
        case K_DCZ:
            memcpy(v, R + 3 * (it->kind - K_DCX), 3 * sizeof(double));
            break;
        case K_QUAT:
            memcpy(v, q, sizeof q);
            break;
        }
        for (unsigned k = 0; k < it->nvals; k++) {
            if (d->binary) {
                skc_wire_put_f32(p, v[k]);
                p += 4;
            } else {
                if (!put_ascii((char *)p, it, v[k]))
                    return 0; /* does not fit the field */
                p += it->ascii_w;
            }
        }
    }
    for (int k = 0; k < 3; k++)
        t->last[k] = pos[k] / unit;
    return len;
}

const struct skc_driver skc_driver_fastrak = {
    .name = "fastrak",
    .title = "Polhemus FASTRAK",
    .default_baud = 115200,    /* the fastest the FASTRAK's RS-232 goes (S9 p.33) */
    .default_rate_hz = 120.0,  /* the system rate (S9 p.33, p.E-2) */
    .max_sensors = SKC_FASTRAK_STATIONS,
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
