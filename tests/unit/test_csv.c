/* test_csv.c: the pose CSV v1 reader, good input and every kind of bad row. */
#include "testutil.h"

#include "skelcal/csv.h"
#include "skelcal/driver.h"
#include "sim/rng.h"

static int feed_all(struct skc_csv *p, const char *text, struct skc_sample *out, int max)
{
    int n = 0;
    struct skc_sample s;
    for (const char *c = text; *c; c++)
        if (skc_csv_feed(p, (uint8_t)*c, &s) == SKC_FEED_SAMPLE && n < max)
            out[n++] = s;
    if (skc_csv_finish(p, &s) == SKC_FEED_SAMPLE && n < max)
        out[n++] = s;
    return n;
}

static void test_good_file(void **state)
{
    (void)state;
    static const char text[] =
        "# skelcal-poses v1\r\n"
        "time,sensor,x,y,z,qw,qx,qy,qz\r\n"
        "0.000000,pelvis,0.559305,0.592775,0.983532,1.000000,-0.000000,-0.000000,0.000000\r\n"
        "# a comment between rows\n"
        "\n"
        "0.000000,r_thigh,0.776037,0.420106,0.780904,0.5,0.5,0.5,-0.5\n"
        "0.010000,pelvis,1e-3,-2.5E-1,3,1,0,0,0"; /* no final newline */
    struct skc_csv p;
    skc_csv_init(&p);
    struct skc_sample s[8];
    int n = feed_all(&p, text, s, 8);
    assert_int_equal(n, 3);
    assert_int_equal(p.bad_rows, 0);
    assert_string_equal(p.error, "");
    assert_int_equal(s[0].sensor, 0);
    assert_int_equal(s[1].sensor, 1);
    assert_int_equal(s[2].sensor, 0);
    assert_string_equal(skc_csv_name(&p, 1), "r_thigh");
    assert_null(skc_csv_name(&p, 2));
    assert_near(s[1].t_m[2], 0.780904, 0);
    assert_near(s[1].q[3], -0.5, 0);
    assert_int_equal(s[1].form, SKC_ROT_QUAT);
    assert_near(s[2].time_s, 0.01, 0);
    assert_near(s[2].t_m[1], -0.25, 0);
}

static void test_bad_rows_are_counted_and_skipped(void **state)
{
    (void)state;
    static const char text[] =
        "time,sensor,x,y,z,qw,qx,qy,qz\n"
        "0,a,1,2,3,1,0,0,0\n"
        "0,b,1,2,3,1,0,0\n"          /* 8 fields */
        "0,b,1,2,3,1,0,0,0,9\n"      /* 10 fields */
        "0,b,1,2,x3,1,0,0,0\n"       /* not a number */
        "0,b,1,2,,1,0,0,0\n"         /* empty number */
        "0,,1,2,3,1,0,0,0\n"         /* empty name */
        "0,b c,1,2,3,1,0,0,0\n"      /* space in the name */
        "0,b,1,2,3,1,0,0,0\n";
    struct skc_csv p;
    skc_csv_init(&p);
    struct skc_sample s[8];
    int n = feed_all(&p, text, s, 8);
    assert_int_equal(n, 2);
    assert_int_equal(p.bad_rows, 6);
    assert_string_equal(p.error, "line 3: fewer than 9 fields");
    assert_int_equal(s[1].sensor, 1);
    /* NaN is a number to the reader: validation (src/pose.c) refuses it */
    skc_csv_init(&p);
    n = feed_all(&p, "time,sensor,x,y,z,qw,qx,qy,qz\n0,a,nan,0,0,1,0,0,0\n", s, 8);
    assert_int_equal(n, 1);
    assert_true(isnan(s[0].t_m[0]));
}

static void test_long_line_and_nul(void **state)
{
    (void)state;
    struct skc_csv p;
    skc_csv_init(&p);
    struct skc_sample s;
    const char *h = "time,sensor,x,y,z,qw,qx,qy,qz\n";
    for (const char *c = h; *c; c++)
        skc_csv_feed(&p, (uint8_t)*c, &s);
    for (int i = 0; i < 3 * SKC_CSV_LINE_MAX; i++)
        assert_int_equal(skc_csv_feed(&p, '1', &s), SKC_FEED_NONE);
    assert_int_equal(skc_csv_feed(&p, '\n', &s), SKC_FEED_NONE);
    assert_int_equal(p.bad_rows, 1);
    assert_string_equal(p.error, "line 2: line too long");
    const char row[] = "0,a,1,2,3,1,0,0,0\n";
    for (size_t i = 0; i + 1 < sizeof row; i++)
        assert_int_equal(skc_csv_feed(&p, (uint8_t)row[i], &s),
                         row[i] == '\n' ? SKC_FEED_SAMPLE : SKC_FEED_NONE);
    /* a NUL in a row: refused, though the text before it would parse */
    const char nul[] = "0,a,1,2,3,1,0,0,0\0junk\n";
    enum skc_feed r = SKC_FEED_NONE;
    for (size_t i = 0; i + 1 < sizeof nul; i++)
        r = skc_csv_feed(&p, (uint8_t)nul[i], &s);
    assert_int_equal(r, SKC_FEED_NONE);
    assert_int_equal(p.bad_rows, 2);
    /* an overlong line with a NUL in it: one bad row, and the good row after
    ** it is read (the NUL belongs to the refused line only) */
    for (int i = 0; i < 2 * SKC_CSV_LINE_MAX; i++)
        skc_csv_feed(&p, i == 7 ? '\0' : 'x', &s);
    assert_int_equal(skc_csv_feed(&p, '\n', &s), SKC_FEED_NONE);
    assert_int_equal(p.bad_rows, 3);
    for (size_t i = 0; i + 1 < sizeof row; i++)
        r = skc_csv_feed(&p, (uint8_t)row[i], &s);
    assert_int_equal(r, SKC_FEED_SAMPLE);
    assert_int_equal(p.bad_rows, 3);
}

static void test_wrong_header_is_fatal(void **state)
{
    (void)state;
    struct skc_csv p;
    skc_csv_init(&p);
    struct skc_sample s[4];
    int n = feed_all(&p, "# c\nt,sensor,x,y,z,qw,qx,qy,qz\n0,a,1,2,3,1,0,0,0\n", s, 4);
    assert_int_equal(n, 0);
    assert_true(p.fatal);
    assert_non_null(strstr(p.error, "line 2: not a pose CSV v1"));
    /* a byte-order mark before the header is named */
    skc_csv_init(&p);
    n = feed_all(&p, "\xEF\xBB\xBFtime,sensor,x,y,z,qw,qx,qy,qz\n0,a,1,2,3,1,0,0,0\n", s, 4);
    assert_int_equal(n, 0);
    assert_true(p.fatal);
    assert_non_null(strstr(p.error, "line 1: not a pose CSV v1: it begins with a UTF-8 "
                                    "byte-order mark (EF BB BF)"));
}

static void test_too_many_sensors(void **state)
{
    (void)state;
    struct skc_csv p;
    skc_csv_init(&p);
    struct skc_sample s;
    char line[64];
    const char *h = "time,sensor,x,y,z,qw,qx,qy,qz\n";
    for (const char *c = h; *c; c++)
        skc_csv_feed(&p, (uint8_t)*c, &s);
    int good = 0;
    for (int i = 0; i < SKC_MAX_SENSORS + 2; i++) {
        snprintf(line, sizeof line, "0,s%d,1,2,3,1,0,0,0\n", i);
        for (char *c = line; *c; c++)
            good += skc_csv_feed(&p, (uint8_t)*c, &s) == SKC_FEED_SAMPLE;
    }
    assert_int_equal(good, SKC_MAX_SENSORS);
    assert_int_equal(p.bad_rows, 2);
}

/* strtod on the whole field: the reference skc_csv_number must match. */
static int strtod_whole(const char *s, double *v)
{
    char *end;
    if (!*s)
        return 0;
    *v = strtod(s, &end);
    return *end == '\0';
}

static unsigned long checked, accepted;

static void same_as_strtod(const char *s)
{
    double a = -1.0, b = -2.0;
    int ra = skc_csv_number(s, &a), rb = strtod_whole(s, &b);
    if (ra != rb || (ra && memcmp(&a, &b, sizeof a) != 0)) {
        print_error("'%s': skc_csv_number %d %.17g (%a), strtod %d %.17g (%a)\n", s, ra, a, a,
                    rb, b, b);
        fail();
    }
    checked++;
    accepted += (unsigned long)ra;
}

static void test_number_is_strtod_to_the_bit(void **state)
{
    (void)state;
    static const char *const edge[] = {
        "0", "-0", "+0", "0.0", "-0.000", "00012.50", ".5", "5.", "-.5e-3", "+.5E+3", ".",
        "-", "+", "", "e5", "1e", "1e+", "1e-", "1e0005", "1e-0022", "1e22", "1e23", "1e-22",
        "1e-23", "9007199254740992", "9007199254740993", "9007199254740991.0",
        "0.9007199254740993", "1234567890123456789", "12345678901234567890", "0.1", "0.2",
        "0.3", "4.9e-324", "2.2250738585072014e-308", "1.7976931348623157e308", "1e400",
        "-1e400", "1e-400", "0e999999", "inf", "-inf", "nan", "NaN", "infinity", "0x1p3",
        "0X1.8", " 1.5", "1.5 ", "1.5x", "1,5", "--1", "+-1", "1..2", "1.2.3", "1e5.5",
        "0.000000000000000000000000000001", "100000000000000000000000", "3.14159265358979",
        "2.718281828459045", "0.70710678118654757", "-0.000000", "1.000000", "12e-20",
    };
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        same_as_strtod(edge[i]);

    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 3, 0);
    char buf[128];
    /* doubles of every size as printf writes them */
    for (int k = 0; k < 1500000; k++) {
        double mag = pow(10.0, (double)((int)(skc_sim_rng_next(&r) % 51) - 25));
        double x = (2.0 * skc_sim_rng_uniform(&r) - 1.0) * mag;
        int prec = (int)(skc_sim_rng_next(&r) % 18);
        switch (skc_sim_rng_next(&r) % 3) {
        case 0: snprintf(buf, sizeof buf, "%.*g", prec, x); break;
        case 1: snprintf(buf, sizeof buf, "%.*f", prec % 13, fmod(x, 1e15)); break;
        default: snprintf(buf, sizeof buf, "%.*e", prec, x); break;
        }
        same_as_strtod(buf);
    }
    /* the pose CSV's own figures: positions and quaternion parts to 6..9 places */
    for (int k = 0; k < 1000000; k++) {
        double x = 6.0 * skc_sim_rng_uniform(&r) - 3.0;
        snprintf(buf, sizeof buf, "%.*f", 6 + (int)(skc_sim_rng_next(&r) % 4), x);
        same_as_strtod(buf);
    }
    /* random digit strings: signs, leading zeros, up to 24 digits a side, exponents */
    for (int k = 0; k < 1500000; k++) {
        char *o = buf;
        uint64_t u = skc_sim_rng_next(&r);
        if (u % 4 == 1)
            *o++ = '-';
        else if (u % 4 == 2)
            *o++ = '+';
        int ni = (int)(u >> 2) % 25, nf = (int)(u >> 8) % 25;
        for (int i = 0; i < ni; i++)
            *o++ = (char)('0' + ((u >> 14) % 3 == 0 && i < 3 ? 0 : skc_sim_rng_next(&r) % 10));
        if ((u >> 16) % 4 != 0)
            *o++ = '.';
        for (int i = 0; i < nf; i++)
            *o++ = (char)('0' + skc_sim_rng_next(&r) % 10);
        if ((u >> 20) % 3 == 0) {
            *o++ = (u >> 22) % 2 ? 'e' : 'E';
            if ((u >> 23) % 3 == 1)
                *o++ = '-';
            else if ((u >> 23) % 3 == 2)
                *o++ = '+';
            int ne = (int)((u >> 25) % 4);
            for (int i = 0; i < ne; i++)
                *o++ = (char)('0' + skc_sim_rng_next(&r) % (i == 0 ? 4 : 10));
        }
        *o = '\0';
        same_as_strtod(buf);
    }
    /* near the halfway points between neighbouring doubles, where a second
    ** rounding goes wrong: each midpoint (exact in long double) to 15..19
    ** digits, and nudged by one in the last of them */
    for (int k = 0; k < 500000; k++) {
        double mag = pow(10.0, (double)((int)(skc_sim_rng_next(&r) % 41) - 20));
        double x = (1.0 + 9.0 * skc_sim_rng_uniform(&r)) * mag;
        long double mid = ((long double)x + (long double)nextafter(x, 2.0 * x)) / 2.0L;
        int digits = 15 + (int)(skc_sim_rng_next(&r) % 5);
        snprintf(buf, sizeof buf, "%.*Le", digits - 1, mid);
        same_as_strtod(buf);
        char *last = strchr(buf, 'e') - 1;
        if (*last < '9') {
            (*last)++;
            same_as_strtod(buf);
        }
    }
    assert_true(checked > 4000000);
    assert_true(accepted > checked / 2);
}

/* Random text that is mostly a pose CSV: rows good and bad, comments, blank
** and CR-ended lines, overlong lines, NUL bytes, sometimes a wrong header
** or no final newline. */
static size_t csv_text(struct skc_sim_rng *r, uint8_t *buf, size_t cap)
{
    size_t n = 0;
    const char *head = skc_sim_rng_next(r) % 8 ? "time,sensor,x,y,z,qw,qx,qy,qz\n"
                                               : "time,sensor,x,y\n";
    n += (size_t)snprintf((char *)buf, cap, "# a comment\n%s", head);
    while (n + 2 * SKC_CSV_LINE_MAX < cap) {
        uint64_t u = skc_sim_rng_next(r);
        char *o = (char *)buf + n;
        size_t left = cap - n;
        switch (u % 16) {
        case 0: { /* an overlong line, sometimes with a NUL */
            size_t len = SKC_CSV_LINE_MAX + (u >> 8) % 64;
            for (size_t i = 0; i < len; i++)
                o[i] = (char)('a' + i % 26);
            if ((u >> 20) % 2)
                o[(u >> 24) % len] = '\0';
            o[len] = '\n';
            n += len + 1;
            break;
        }
        case 1: n += (size_t)snprintf(o, left, "\n"); break;
        case 2: n += (size_t)snprintf(o, left, "# note\r\n"); break;
        case 3: n += (size_t)snprintf(o, left, "1.0,s1,nan,2,3\n"); break;
        case 4: n += (size_t)snprintf(o, left, "1.0,s1,1,2,3,1,0,0,x%c\n", 0); n--; break;
        default: {
            double t = 0.01 * (double)(u >> 40);
            n += (size_t)snprintf(o, left, "%.6f,s%d,%.9f,%.17g,%g,%.6f,0.5,-0.5,0.5%s\n", t,
                                  (int)((u >> 4) % 5), skc_sim_rng_uniform(r),
                                  skc_sim_rng_uniform(r) - 0.5, 1e-3 * skc_sim_rng_uniform(r),
                                  0.5, (u >> 30) % 7 ? "" : "\r");
            break;
        }
        }
    }
    if (skc_sim_rng_next(r) % 2)
        n += (size_t)snprintf((char *)buf + n, cap - n, "2.0,s2,1,2,3,1,0,0,0");
    return n;
}

static void test_bulk_feed_equals_byte_feed(void **state)
{
    (void)state;
    static uint8_t text[1 << 16];
    static struct skc_sample one[4096], many[4096];
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 4, 0);
    for (int trial = 0; trial < 60; trial++) {
        size_t len = csv_text(&r, text, sizeof text);
        static struct skc_parser a, b;
        assert_int_equal(skc_parser_init(&a, "csv", NULL), SKC_OK);
        assert_int_equal(skc_parser_init(&b, "csv", NULL), SKC_OK);
        int na = 0, nb = 0;
        for (size_t i = 0; i < len; i++)
            if (skc_parser_feed(&a, text[i], &one[na]) == SKC_FEED_SAMPLE)
                na++;
        if (skc_parser_finish(&a, &one[na]) == SKC_FEED_SAMPLE)
            na++;
        /* in chunks of 1 to 2000 bytes, sometimes cut inside a line */
        for (size_t i = 0; i < len;) {
            size_t chunk = 1 + skc_sim_rng_next(&r) % 2000;
            if (chunk > len - i)
                chunk = len - i;
            enum skc_feed got;
            size_t used = skc_parser_feed_many(&b, text + i, chunk, &many[nb], &got);
            assert_true(used >= 1 && used <= chunk);
            if (got == SKC_FEED_SAMPLE)
                nb++;
            else
                assert_int_equal(used, chunk);
            i += used;
        }
        if (skc_parser_finish(&b, &many[nb]) == SKC_FEED_SAMPLE)
            nb++;
        assert_int_equal(na, nb);
        for (int k = 0; k < na; k++)
            assert_memory_equal(&one[k], &many[k], sizeof one[k]);
        struct skc_driver_stats sa, sb;
        skc_parser_stats(&a, &sa);
        skc_parser_stats(&b, &sb);
        assert_memory_equal(&sa, &sb, sizeof sa);
        assert_int_equal(sa.bytes, len);
        const char *ea = skc_parser_error(&a), *eb = skc_parser_error(&b);
        assert_true((ea == NULL) == (eb == NULL));
        if (ea)
            assert_string_equal(ea, eb);
        if (trial == 0)
            assert_true(na > 100);
    }
}

/* Names the reader must tell apart: prefixes of each other, the same
** length differing in one byte, long and short; then s0, s1, ... */
static void sensor_name(int i, char *out, size_t n)
{
    static const char *const tricky[] = {"a", "ab", "abc", "abd", "b", "ba", "s1", "s10",
                                         "s01", "l_hand", "r_hand", "L_hand",
                                         "a_name_of_thirty_one_characters"};
    int nt = (int)(sizeof tricky / sizeof tricky[0]);
    if (i < nt)
        snprintf(out, n, "%s", tricky[i]);
    else
        snprintf(out, n, "s%d", i);
}

/* Frames of every sensor, in the order of first sight in the first frame,
** then in a random order each frame, sometimes with a sensor left out;
** unknown names once the reader is full. Each sample's index is checked
** against the test's own table of names in order of first appearance
** (strcmp), byte by byte and in one bulk feed. */
static void test_sensor_names_many_reordered_unknown(void **state)
{
    (void)state;
    enum { FRAMES = 300, CAP = 1 << 20 };
    static char text[CAP];
    static char want_name[SKC_MAX_SENSORS + 8][SKC_NAME_MAX];
    static int want_index[FRAMES * (SKC_MAX_SENSORS + 2)];
    static double want_time[FRAMES * (SKC_MAX_SENSORS + 2)];
    int n_want = 0, rows = 0, bad = 0;
    size_t len = (size_t)snprintf(text, CAP, "time,sensor,x,y,z,qw,qx,qy,qz\n");
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 7, 0);
    int m = SKC_MAX_SENSORS;
    int order[SKC_MAX_SENSORS];
    for (int i = 0; i < m; i++)
        order[i] = m - 1 - i; /* first seen: the highest names first */
    for (int f = 0; f < FRAMES; f++) {
        if (f > 0 && f % 3 != 0) /* shuffle (Fisher-Yates); every third frame as the last */
            for (int i = m - 1; i > 0; i--) {
                int j = (int)(skc_sim_rng_next(&r) % (uint64_t)(i + 1)), t = order[i];
                order[i] = order[j];
                order[j] = t;
            }
        int skip = f % 5 == 4 ? (int)(skc_sim_rng_next(&r) % (uint64_t)m) : -1;
        for (int k = 0; k < m + (f % 50 == 49); k++) {
            char name[SKC_NAME_MAX];
            if (k == m)
                snprintf(name, sizeof name, "unknown%d", f); /* one too many */
            else if (order[k] == skip)
                continue;
            else
                sensor_name(order[k], name, sizeof name);
            len += (size_t)snprintf(text + len, CAP - len, "%d.5,%s,0.25,-1,2,1,0,0,0\n", f,
                                    name);
            int idx = -1;
            for (int i = 0; i < n_want; i++)
                if (strcmp(want_name[i], name) == 0)
                    idx = i;
            if (idx < 0 && n_want < SKC_MAX_SENSORS) {
                snprintf(want_name[n_want], SKC_NAME_MAX, "%s", name);
                idx = n_want++;
            }
            if (idx < 0)
                bad++;
            else {
                want_time[rows] = f + 0.5;
                want_index[rows++] = idx;
            }
        }
    }
    assert_true(len < CAP - 1);
    assert_int_equal(n_want, m);
    assert_true(bad == FRAMES / 50);

    /* byte by byte */
    struct skc_csv p;
    skc_csv_init(&p);
    struct skc_sample s;
    int got = 0;
    for (size_t i = 0; i < len; i++)
        if (skc_csv_feed(&p, (uint8_t)text[i], &s) == SKC_FEED_SAMPLE) {
            assert_true(got < rows);
            assert_int_equal(s.sensor, want_index[got]);
            assert_true(s.time_s == want_time[got]);
            got++;
        }
    assert_int_equal(got, rows);
    assert_int_equal(p.bad_rows, bad);
    assert_int_equal(p.n_names, m);
    assert_non_null(strstr(p.error, "too many sensors (SKC_MAX_SENSORS)"));
    for (int i = 0; i < m; i++)
        assert_string_equal(skc_csv_name(&p, (unsigned)i), want_name[i]);

    /* all of it in one bulk feed (each row read where it lies) */
    static struct skc_parser q;
    assert_int_equal(skc_parser_init(&q, "csv", NULL), SKC_OK);
    got = 0;
    for (size_t i = 0; i < len;) {
        enum skc_feed g;
        i += skc_parser_feed_many(&q, (const uint8_t *)text + i, len - i, &s, &g);
        if (g == SKC_FEED_SAMPLE) {
            assert_true(got < rows);
            assert_int_equal(s.sensor, want_index[got]);
            got++;
        }
    }
    assert_int_equal(got, rows);
    for (int i = 0; i < m; i++)
        assert_string_equal(skc_parser_sensor_name(&q, (unsigned)i), want_name[i]);
}

/* One printed double of a random kind for a row's field. */
static void random_number(struct skc_sim_rng *r, char *buf, size_t n)
{
    double mag = pow(10.0, (double)((int)(skc_sim_rng_next(r) % 31) - 15));
    double x = (2.0 * skc_sim_rng_uniform(r) - 1.0) * mag;
    int prec = (int)(skc_sim_rng_next(r) % 18);
    switch (skc_sim_rng_next(r) % 5) {
    case 0: snprintf(buf, n, "%.*g", prec, x); break;
    case 1: snprintf(buf, n, "%.*f", prec % 13, fmod(x, 1e7)); break;
    case 2: snprintf(buf, n, "%.*e", prec, x); break;
    case 3: snprintf(buf, n, "%.17g", x); break;
    default: snprintf(buf, n, "%.*f", 6 + (int)(skc_sim_rng_next(r) % 4), fmod(x, 4.0)); break;
    }
}

/* The numbers of rows, read in one pass where the rows lie (digits read 8
** bytes at a time, across the commas and the line's end), are strtod's of
** each field to the bit. */
static void test_row_numbers_are_strtod_to_the_bit(void **state)
{
    (void)state;
    enum { ROWS = 10000, CAP = 1 << 22 };
    static char text[CAP];
    static double want[ROWS][8];
    const int names = SKC_MAX_SENSORS < 7 ? SKC_MAX_SENSORS : 7; /* all rows good */
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 8, 0);
    for (int rep = 0; rep < 20; rep++) {
        size_t len = (size_t)snprintf(text, CAP, "time,sensor,x,y,z,qw,qx,qy,qz\n");
        for (int k = 0; k < ROWS; k++) {
            char f[8][48];
            for (int i = 0; i < 8; i++) {
                random_number(&r, f[i], sizeof f[i]);
                want[k][i] = strtod(f[i], NULL);
            }
            len += (size_t)snprintf(text + len, CAP - len, "%s,s%d,%s,%s,%s,%s,%s,%s,%s%s\n",
                                    f[0], k % names, f[1], f[2], f[3], f[4], f[5], f[6], f[7],
                                    k % 5 == 0 ? "\r" : "");
            assert_true(len < CAP - 1000);
        }
        assert_true(len < CAP - 1);
        static struct skc_parser q;
        assert_int_equal(skc_parser_init(&q, "csv", NULL), SKC_OK);
        int got = 0;
        struct skc_sample s;
        for (size_t i = 0; i < len;) {
            enum skc_feed g;
            i += skc_parser_feed_many(&q, (const uint8_t *)text + i, len - i, &s, &g);
            if (g != SKC_FEED_SAMPLE)
                continue;
            assert_true(got < ROWS);
            const double v[8] = {s.time_s, s.t_m[0], s.t_m[1], s.t_m[2],
                                 s.q[0],   s.q[1],   s.q[2],   s.q[3]};
            for (int c = 0; c < 8; c++)
                if (memcmp(&v[c], &want[got][c], sizeof v[c]) != 0) {
                    print_error("row %d field %d: %a, strtod %a\n", got, c, v[c], want[got][c]);
                    fail();
                }
            got++;
        }
        assert_int_equal(got, ROWS);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_file),
        cmocka_unit_test(test_bad_rows_are_counted_and_skipped),
        cmocka_unit_test(test_long_line_and_nul),
        cmocka_unit_test(test_wrong_header_is_fatal),
        cmocka_unit_test(test_too_many_sensors),
        cmocka_unit_test(test_number_is_strtod_to_the_bit),
        cmocka_unit_test(test_bulk_feed_equals_byte_feed),
        cmocka_unit_test(test_sensor_names_many_reordered_unknown),
        cmocka_unit_test(test_row_numbers_are_strtod_to_the_bit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
