/*
** csv.c: pose CSV v1 reader (include/skelcal/csv.h).
**
** Lines are collected up to SKC_CSV_LINE_MAX bytes (longer ones are refused
** whole) and must have exactly 9 fields. Numbers are what strtod gives (the
** C locale: skelcal never calls setlocale) and must use the whole field. A
** row whose numbers are all plain decimals is read in one pass where it lies,
** digits 8 at a time, without strtod: in the bulk feed straight from the
** caller's buffer, its end found by reading it (no search for the newline
** first). Any other row is copied, split at its commas and read field by
** field, strtod where needed, to the same doubles and with the first
** problem's message. Validation of the values themselves (NaN,
** quaternion norm, jumps) is not the reader's job: src/pose.c does it for
** every source alike.
*/
#include "skelcal/csv.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char header[] = "time,sensor,x,y,z,qw,qx,qy,qz";

void skc_csv_init(struct skc_csv *p)
{
    memset(p, 0, sizeof *p);
}

const char *skc_csv_name(const struct skc_csv *p, unsigned i)
{
    return i < (unsigned)p->n_names ? p->names[i] : NULL;
}

static void fail(struct skc_csv *p, const char *what)
{
    p->bad_rows++;
    if (!p->error[0])
        snprintf(p->error, sizeof p->error, "line %llu: %s", (unsigned long long)p->lineno,
                 what);
}

/* 10^0 .. 10^22: every one exact in a double. */
static const double exact_pow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* w (up to 19 digits, above 2^53) times 10^e, |e| <= 22, where long double
** has a 64-bit significand (x86's extended format): w and 10^|e| are exact
** there, the one operation rounds to 64 bits, and rounding that to a double
** gives the correctly rounded result unless the 64-bit value is exactly
** halfway between two doubles (its low 11 bits 10000000000): the true value
** may then lie on either side, and strtod decides. 0 when it must. */
static int wide_decimal(uint64_t w, int e, double *out)
{
#if LDBL_MANT_DIG == 64
    long double x = (long double)w, p = (long double)exact_pow10[e < 0 ? -e : e];
    x = e < 0 ? x / p : x * p;
    uint64_t bits;
#if defined(__x86_64__) || defined(__i386__)
    /* x87's format stores the 64-bit significand, leading 1 included, in
    ** its first 8 bytes: the value frexpl and ldexpl would give (x is
    ** normal here), without two calls into libm */
    memcpy(&bits, &x, sizeof bits);
#else
    int ex;
    bits = (uint64_t)ldexpl(frexpl(x, &ex), 64);
#endif
    if ((bits & 0x7ff) == 0x400)
        return 0;
    *out = (double)x;
    return 1;
#else
    (void)w;
    (void)e;
    (void)out;
    return 0;
#endif
}

#if defined(__GNUC__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define SWAR_DIGITS 1
static const uint64_t pow10_u64[9] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000,
                                      100000000};

static inline uint64_t load8(const char *p)
{
    uint64_t x;
    memcpy(&x, p, sizeof x);
    return x;
}

/* How many of the 8 bytes of x (in memory order) lead as digits, 0..8,
** without a branch. A byte b is a digit when neither b + 0x46 nor b - 0x30
** sets its top bit; a carry or borrow between bytes only starts at a byte
** that already failed, so the first failure is exact. The flags, moved to
** bits 8i and with a sentinel at 63, give (ctz + 1) / 8: i, or 8 when every
** byte is a digit. */
static inline unsigned lead_digits(uint64_t x)
{
    uint64_t bad = ((x + 0x4646464646464646u) | (x - 0x3030303030303030u)) & 0x8080808080808080u;
    return ((unsigned)__builtin_ctzll(bad >> 7 | (uint64_t)1 << 63) + 1) >> 3;
}

/* The value of the first k (0..8) digits of x, without a branch: the k
** digits are shifted to the top of the word (zeros before them; two shifts
** because one of 64 bits is undefined), neighbours pair up into 2-digit
** numbers in the even bytes (10 d0 + d1, ...), and two multiplies place the
** four pairs (x 1e6, 1e4, 1e2, 1) in the upper half. */
static inline uint64_t digits_value(uint64_t x, unsigned k)
{
    uint64_t t = x - 0x3030303030303030u;
    unsigned half = 32 - 4 * k;
    t = t << half << half;
    t = t * 10 + (t >> 8);
    const uint64_t even = 0x000000FF000000FFu;
    return ((t & even) * (100 + (1000000ull << 32)) + ((t >> 16) & even) * (1 + (10000ull << 32))) >>
           32;
}

/* Up to 8 digits at once from the 8 bytes at p: how many lead, their value
** appended to *v. */
static inline unsigned some_digits(const char *p, uint64_t *v)
{
    uint64_t x = load8(p);
    unsigned k = lead_digits(x);
    *v = *v * pow10_u64[k] + digits_value(x, k);
    return k;
}
#else
#define SWAR_DIGITS 0
#endif

/* The digits from p (up to end) appended to *w, wrapping past 19 of them
** (the caller counts them and refuses such); the first non-digit. */
static inline const char *digits(const char *p, const char *end, uint64_t *w)
{
    uint64_t v = *w;
#if SWAR_DIGITS
    while (end - p >= 8) {
        unsigned k = some_digits(p, &v);
        p += k;
        if (k < 8) {
            *w = v;
            return p;
        }
    }
#endif
    for (; p < end && (unsigned)(*p - '0') < 10u; p++)
        v = 10 * v + (uint64_t)(*p - '0');
    *w = v;
    return p;
}

/* A plain decimal ([+-]digits[.digits][e[+-]digits]) at the start of
** [s, end) whose digits, leading zeros aside, make an integer w of at most
** 19 digits and whose power of ten is within 10^+-22: *out, and the first
** character after it. For w <= 2^53, w and 10^|e| are exact doubles, so
** w * 10^e and w / 10^-e are each one correctly rounded operation, the
** double strtod gives (Clinger's fast path); wider w go through
** wide_decimal. NULL for anything else, left to strtod: more digits, far
** exponents, hexadecimal, inf and nan, blanks. Needs doubles evaluated in
** double (FLT_EVAL_METHOD 0), not x87's extended registers. */
#if defined(__GNUC__)
__attribute__((always_inline)) /* into the row's loop: 8 calls a row */
#endif
static inline const char *plain_decimal(const char *s, const char *end, double *out)
{
    const char *p = s;
    int neg = p < end && *p == '-';
    if (p < end && (*p == '-' || *p == '+'))
        p++;
    uint64_t w = 0;
    const char *digit0 = p;
    while (p < end && *p == '0')
        p++;
    const char *first = p; /* the first significant digit, if any */
    p = digits(p, end, &w);
    int any = p > digit0, n = (int)(p - first), e = 0;
    if (p < end && *p == '.') {
        const char *frac = ++p;
        if (n == 0)
            while (p < end && *p == '0')
                p++;
        first = p;
        p = digits(p, end, &w);
        n += (int)(p - first);
        e = -(int)(p - frac);
        any |= p > frac;
    }
    if (!any || n > 19 || FLT_EVAL_METHOD != 0)
        return NULL;
    if (p < end && (*p == 'e' || *p == 'E')) {
        p++;
        int eneg = p < end && *p == '-', x = 0, k = 0;
        if (p < end && (*p == '-' || *p == '+'))
            p++;
        for (; p < end && (unsigned)(*p - '0') < 10u && k < 4; p++, k++)
            x = 10 * x + (*p - '0');
        if (k == 0)
            return NULL;
        e += eneg ? -x : x;
    }
    double v = (double)w;
    if (w != 0) {
        if (e < -22 || e > 22)
            return NULL;
        if (w <= (uint64_t)1 << 53)
            v = e < 0 ? v / exact_pow10[-e] : v * exact_pow10[e];
        else if (!wide_decimal(w, e, &v))
            return NULL;
    }
    *out = neg ? -v : v;
    return p;
}

/* How far number() may read ahead of a field's first byte: a sign, 8
** bytes of integer digits, the point, 16 bytes of fraction and the one
** after them. */
#define SHAPE_READ 27

/* A number at the start of [s, limit), as plain_decimal reads it (the same
** double and the same end wherever both read one), quicker in the shape a
** pose CSV's numbers are written in: [-]d{1,7}.d{0,15} with at most 19
** digits, no exponent after it, w <= 2^53. Its digits go 8 at a time, and
** how many there are decides no branch (a row's fields change that from one
** to the next, which a predictor cannot follow) but two the data predict
** well: one integer digit or more, more than 8 fraction digits or not. One
** test, almost always passed, decides whether the shape held: then w / 10^k
** is plain_decimal's one correctly rounded division. Everything else goes
** to plain_decimal.
** Reads nothing at or past limit: the shape is only tried with SHAPE_READ
** bytes before it. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline const char *number(const char *s, const char *limit, double *out)
{
#if SWAR_DIGITS
    if (FLT_EVAL_METHOD == 0 && limit - s >= SHAPE_READ) {
        unsigned neg = *s == '-';
        const char *ip = s + neg;
        unsigned ki;
        uint64_t vi;
        if (ip[1] == '.' && (unsigned)(ip[0] - '0') < 10u) {
            ki = 1;
            vi = (uint64_t)(ip[0] - '0');
        } else {
            uint64_t a = load8(ip);
            ki = lead_digits(a);
            vi = digits_value(a, ki);
            if (ki - 1u >= 7u || ip[ki] != '.')
                return plain_decimal(s, limit, out);
        }
        const char *fp = ip + ki + 1;
        uint64_t b = load8(fp);
        unsigned k1 = lead_digits(b), kf = k1;
        uint64_t w = vi * pow10_u64[k1] + digits_value(b, k1);
        if (k1 == 8) {
            uint64_t c = load8(fp + 8);
            unsigned k2 = lead_digits(c);
            w = w * pow10_u64[k2] + digits_value(c, k2);
            kf += k2;
        }
        if (kf < 16 && ki + kf <= 19 && (fp[kf] | 0x20) != 'e' && w <= (uint64_t)1 << 53) {
            /* the sign by its bit: a branch on it would be mispredicted on
            ** half the fields of a take */
            double v = (double)w / exact_pow10[kf];
            uint64_t bits;
            memcpy(&bits, &v, sizeof bits);
            bits ^= (uint64_t)neg << 63;
            memcpy(out, &bits, sizeof bits);
            return fp + kf;
        }
    }
#endif
    return plain_decimal(s, limit, out);
}

/* A field read through number() as a row's fields are, from a copy with
** room for its look-ahead (the NUL ends the number there as a comma does in
** a row), so the strtod tests of this function test the rows' reader too;
** strtod for what that does not read. */
int skc_csv_number(const char *s, double *out)
{
    size_t n = strlen(s);
    char pad[64 + SHAPE_READ] = {0};
    if (n < 64) {
        memcpy(pad, s, n);
        if (number(pad, pad + sizeof pad, out) == pad + n)
            return 1;
    } else if (plain_decimal(s, s + n, out) == s + n) {
        return 1;
    }
    char *stop;
    if (!*s)
        return 0;
    *out = strtod(s, &stop);
    return *stop == '\0';
}

static int same_name(const struct skc_csv *p, int i, const char *name, size_t len)
{
    return p->name_len[i] == len && memcmp(p->names[i], name, len) == 0;
}

/* FNV-1a, folded: the slot a name's probe starts at. */
static unsigned name_slot(const char *name, size_t len)
{
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < len; i++)
        h = (h ^ (unsigned char)name[i]) * 16777619u;
    return (h ^ h >> 16) & (SKC_CSV_SLOTS - 1);
}

_Static_assert(SKC_CSV_SLOTS >= 2 * SKC_MAX_SENSORS && SKC_CSV_SLOTS <= 256 &&
                   (SKC_CSV_SLOTS & (SKC_CSV_SLOTS - 1)) == 0,
               "SKC_CSV_SLOTS: a power of two, at least twice SKC_MAX_SENSORS, at most 256");
_Static_assert(SKC_NAME_MAX <= 256, "a name's length must fit name_len's byte");

/* The index of a name already seen (len bytes, no NUL needed), -1 if none;
** *slot: where its probe ended. The table is never more than half full, so
** an empty slot ends every probe. */
static int find_name(const struct skc_csv *p, const char *name, size_t len, unsigned *slot)
{
    unsigned h = name_slot(name, len);
    while (p->slot[h] && !same_name(p, p->slot[h] - 1, name, len))
        h = (h + 1) & (SKC_CSV_SLOTS - 1);
    *slot = h;
    return (int)p->slot[h] - 1;
}

/* The row after sensor i's is usually i + 1's (the first one's after the
** last): that one name is compared first, the table probed only when it is
** not the one. */
static void seen(struct skc_csv *p, int i)
{
    p->guess = i + 1 < p->n_names ? i + 1 : 0;
}

/* The index of the name, a new one on first sight. */
static int sensor_index(struct skc_csv *p, const char *name, size_t len, unsigned *out)
{
    int i = p->guess;
    if (i >= p->n_names || !same_name(p, i, name, len)) {
        unsigned h;
        i = find_name(p, name, len, &h);
        if (i < 0) {
            if (len == 0 || len >= SKC_NAME_MAX || memchr(name, ' ', len)) {
                fail(p, len ? "sensor name too long or has a space" : "empty sensor name");
                return 0;
            }
            if (p->n_names >= SKC_MAX_SENSORS) {
                fail(p, "too many sensors (SKC_MAX_SENSORS)");
                return 0;
            }
            i = p->n_names++;
            memcpy(p->names[i], name, len);
            p->names[i][len] = '\0';
            p->name_len[i] = (unsigned char)len;
            p->slot[h] = (unsigned char)(i + 1);
        }
    }
    seen(p, i);
    *out = (unsigned)i;
    return 1;
}

/* A row's 9 fields in one pass from s, reading nothing at or past limit:
** the first byte after the ninth field, or NULL when a number is not one
** number() reads or a separator is not a comma (the general path then
** gives the same numbers where there are any, and the first problem's
** message). The name is the bytes up to the next comma: *name, *len, and
** *known its index when it is the expected sensor's (compared in place),
** else -1. A name is searched for no further than SKC_NAME_MAX bytes: a
** longer one is refused whatever it is, and the general path says why. */
static const char *fields(const struct skc_csv *p, const char *s, const char *limit,
                          double v[9], const char **name, size_t *len, int *known)
{
    const char *c = number(s, limit, &v[0]);
    if (!c || c == limit || *c != ',')
        return NULL;
    c++;
    int g = p->guess;
    size_t n = g < p->n_names ? p->name_len[g] : 0;
    *name = c;
    *known = -1;
    if (g < p->n_names && (size_t)(limit - c) > n && memcmp(c, p->names[g], n) == 0 &&
        c[n] == ',') {
        *known = g;
    } else {
        size_t room = (size_t)(limit - c) < SKC_NAME_MAX ? (size_t)(limit - c) : SKC_NAME_MAX;
        const char *comma = memchr(c, ',', room);
        if (!comma)
            return NULL;
        n = (size_t)(comma - c);
    }
    *len = n;
    c += n + 1;
    for (int i = 2; i < 9; i++) {
        c = number(c, limit, &v[i]);
        if (!c || (i < 8 && (c == limit || *c++ != ',')))
            return NULL;
    }
    return c;
}

/* A good row: the sample, counted. Copied over from a blank one, not
** memset: a memset of this size is a string instruction, slow to start,
** and the unused R and the padding must still be zeros. */
static void put_sample(struct skc_csv *p, const double v[9], unsigned idx,
                       struct skc_sample *out)
{
    static const struct skc_sample blank;
    *out = blank;
    out->time_s = v[0];
    out->sensor = idx;
    out->t_m[0] = v[2];
    out->t_m[1] = v[3];
    out->t_m[2] = v[4];
    out->form = SKC_ROT_QUAT;
    for (int i = 0; i < 4; i++)
        out->q[i] = v[5 + i];
    p->rows++;
}

/* A whole row at s in the caller's buffer (up to limit) as line() would
** read it, without looking for its end first: its fields are read, then
** its newline must follow (after a CR at most), the line must fit
** p->line and the name be one already seen. The bytes it used, the
** newline's included, or 0 (nothing changed) to leave the line to line():
** comments, blank lines, other trailing bytes, new names, other numbers,
** bad rows. Such a line has no NUL byte: every byte of it is a number's,
** a comma, the CR, or a known name's, and no name has one. */
static size_t fast_row(struct skc_csv *p, const char *s, const char *limit,
                       struct skc_sample *out)
{
    double v[9];
    const char *name = NULL;
    size_t len = 0;
    int idx;
    const char *e = fields(p, s, limit, v, &name, &len, &idx);
    if (!e)
        return 0;
    if (e < limit && *e == '\r')
        e++;
    if (e >= limit || *e != '\n' || (size_t)(e - s) >= sizeof p->line)
        return 0;
    if (idx < 0) {
        unsigned h;
        if ((idx = find_name(p, name, len, &h)) < 0)
            return 0;
    }
    seen(p, idx);
    put_sample(p, v, (unsigned)idx, out);
    return (size_t)(e + 1 - s);
}

/* One complete line of n bytes, no newline: in p->line, or in the caller's
** buffer (then shorter than p->line and without a NUL byte). */
static enum skc_feed line(struct skc_csv *p, const char *s, size_t n, struct skc_sample *out)
{
    while (n && (s[n - 1] == '\r' || s[n - 1] == ' '))
        n--;
    if ((n && s[0] == '#') || (n == 0 && p->have_header))
        return SKC_FEED_NONE;
    if (!p->have_header) {
        if (n == 0)
            return SKC_FEED_NONE;
        if (n != sizeof header - 1 || memcmp(s, header, n) != 0) {
            p->fatal = 1;
            if (n >= 3 && !memcmp(s, "\xEF\xBB\xBF", 3))
                fail(p, "not a pose CSV v1: it begins with a UTF-8 byte-order mark (EF BB BF); "
                        "save it without one");
            else
                fail(p, "not a pose CSV v1: the header must be 'time,sensor,x,y,z,qw,qx,qy,qz'");
            return SKC_FEED_NONE;
        }
        p->have_header = 1;
        return SKC_FEED_NONE;
    }
    double v[9];
    const char *name = NULL;
    size_t name_len = 0;
    int known = -1;
    if (fields(p, s, s + n, v, &name, &name_len, &known) != s + n) {
        known = -1;
        /* the general path, on a NUL-terminated copy split in place */
        if (s != p->line)
            memcpy(p->line, s, n);
        p->line[n] = '\0';
        char *field[9];
        int k = 0;
        field[k++] = p->line;
        for (char *c = p->line; *c; c++)
            if (*c == ',') {
                *c = '\0';
                if (k == 9) {
                    fail(p, "more than 9 fields");
                    return SKC_FEED_NONE;
                }
                field[k++] = c + 1;
            }
        if (k != 9) {
            fail(p, "fewer than 9 fields");
            return SKC_FEED_NONE;
        }
        for (int i = 0; i < 9; i++)
            if (i != 1 && !skc_csv_number(field[i], &v[i])) {
                fail(p, "a field is not a number");
                return SKC_FEED_NONE;
            }
        name = field[1];
        name_len = strlen(name);
    }
    unsigned idx = (unsigned)known;
    if (known >= 0)
        seen(p, known);
    else if (!sensor_index(p, name, name_len, &idx))
        return SKC_FEED_NONE;
    put_sample(p, v, idx, out);
    return SKC_FEED_SAMPLE;
}

enum skc_feed skc_csv_feed(struct skc_csv *p, uint8_t byte, struct skc_sample *out)
{
    if (p->fatal)
        return SKC_FEED_NONE;
    if (byte != '\n') {
        p->nul |= byte == '\0';
        if (p->len + 1 < sizeof p->line)
            p->line[p->len++] = (char)byte;
        else
            p->overflow = 1;
        return SKC_FEED_NONE;
    }
    p->lineno++;
    size_t n = p->len;
    p->line[n] = '\0';
    p->len = 0;
    /* both flags end with their line, even when one of them refused it */
    int overflow = p->overflow, nul = p->nul;
    p->overflow = p->nul = 0;
    if (overflow) {
        fail(p, "line too long");
        return SKC_FEED_NONE;
    }
    if (nul) {
        fail(p, "NUL byte in line");
        return SKC_FEED_NONE;
    }
    return line(p, p->line, n, out);
}

enum skc_feed skc_csv_finish(struct skc_csv *p, struct skc_sample *out)
{
    if (p->fatal || (p->len == 0 && !p->overflow))
        return SKC_FEED_NONE;
    return skc_csv_feed(p, '\n', out);
}

/* ---- the pose CSV as a row of the driver table -------------------------------
** Host side only: a file has no start-up dialogue, and nothing emulates a CSV
** (the rig reads it as its input). Rows carry their own time (timed). */

_Static_assert(sizeof(struct skc_csv) <= SKC_DRIVER_STATE_MAX,
               "struct skc_csv must fit a parser's state (SKC_DRIVER_STATE_MAX)");

static void host_init(void *st, const struct skc_driver_opts *opts)
{
    (void)opts;
    skc_csv_init(st);
}

static enum skc_feed host_feed(void *st, uint8_t byte, struct skc_sample *out)
{
    struct skc_csv *p = st;
    p->bytes++;
    return skc_csv_feed(p, byte, out);
}

/* skc_csv_feed over buf: the bytes before a newline are what skc_csv_feed
** does with each (kept up to the line's capacity, overflow and NUL noted)
** done for the run at once; the newline itself goes through skc_csv_feed.
** At the start of a line, fast_row reads the usual row where it is; failing
** that, a whole line in buf that fits the line and has no NUL byte is still
** read where it is, not copied. */
static size_t host_feed_many(void *st, const uint8_t *buf, size_t len, struct skc_sample *out,
                             enum skc_feed *got)
{
    struct skc_csv *p = st;
    *got = SKC_FEED_NONE;
    size_t used = 0;
    while (used < len && !p->fatal) {
        const uint8_t *at = buf + used;
        if (p->len == 0 && !p->overflow && !p->nul && p->have_header) {
            size_t k = fast_row(p, (const char *)at, (const char *)buf + len, out);
            if (k) {
                p->bytes += k;
                p->lineno++;
                *got = SKC_FEED_SAMPLE;
                return used + k;
            }
        }
        const uint8_t *nl = memchr(at, '\n', len - used);
        size_t run = nl ? (size_t)(nl - at) : len - used;
        int nul = memchr(at, '\0', run) != NULL;
        if (nl && p->len == 0 && !p->overflow && !p->nul && run < sizeof p->line && !nul) {
            p->bytes += run + 1;
            p->lineno++;
            used += run + 1;
            if ((*got = line(p, (const char *)at, run, out)) == SKC_FEED_SAMPLE)
                return used;
            continue;
        }
        p->nul |= nul;
        size_t room = sizeof p->line - 1 - p->len, keep = run < room ? run : room;
        memcpy(p->line + p->len, at, keep);
        p->len += (unsigned)keep;
        p->overflow |= run > room;
        p->bytes += run;
        used += run;
        if (!nl)
            return used;
        used++;
        if ((*got = host_feed(p, '\n', out)) == SKC_FEED_SAMPLE)
            return used;
    }
    /* a wrong header: the rest is counted and ignored, as byte by byte */
    p->bytes += len - used;
    return len;
}

static enum skc_feed host_finish(void *st, struct skc_sample *out)
{
    return skc_csv_finish(st, out);
}

static void host_stats(const void *st, struct skc_driver_stats *out)
{
    const struct skc_csv *p = st;
    memset(out, 0, sizeof *out);
    out->bytes = p->bytes;
    out->records = p->rows;
    out->bad_records = p->bad_rows;
    out->sensors = (unsigned)p->n_names;
}

static const char *host_error(const void *st)
{
    const struct skc_csv *p = st;
    return p->error[0] ? p->error : NULL;
}

static const char *host_sensor_name(const void *st, unsigned k)
{
    return skc_csv_name(st, k);
}

const struct skc_driver skc_driver_csv = {
    .name = "csv",
    .title = "pose CSV v1",
    .max_sensors = SKC_MAX_SENSORS,
    .sensor_word = "sensors",
    .timed = 1,
    .init = host_init,
    .feed = host_feed,
    .feed_many = host_feed_many,
    .finish = host_finish,
    .sensor_name = host_sensor_name,
    .stats = host_stats,
    .error = host_error,
};
