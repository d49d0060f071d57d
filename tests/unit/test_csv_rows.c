/*
** test_csv_rows.c: the pose CSV reader's rows read where they lie (the bulk
** feed), against strtod and against the byte-by-byte feed: numbers at the
** edges of the shape read 8 digits at a time without a branch on their
** length (15 and 16 fraction digits, 7 and 8 integer digits, 19 and 20
** digits in all, 2^53 and past it, signs, leading zeros, exponents, what
** strtod reads and the reader must hand on), in every field, at every
** distance from the end of the caller's buffer; the line-length limit for
** rows that read whole; the counts of refused rows by their reason.
*/
#include "testutil.h"

#include "skelcal/csv.h"
#include "skelcal/driver.h"
#include "sim/rng.h"

/* Fields at the edges of the fast shape ([-]d{1,7}.d{0,15}, at most 19
** digits, w <= 2^53) and past them, each of them a number strtod reads
** whole, so a row with it is good. */
static const char *const edge[] = {
    "0.0", "-0.0", "0.", "-0.", "5.", "-5.", ".5", "-.5", "+.5", "+1.5", "+0.0", "0",
    "-0", "1", "-7", "00.5", "-00.5", "0000000.5", "00000000.5", "000000000000000000000.5",
    "1234567.5", "12345678.5", "123456789.5", "-1234567.000000000000001",
    "0.123456789012345", "0.1234567890123456", "0.12345678901234567",
    "-0.123456789012345", "-0.1234567890123456", "0.000000000000001", "0.0000000000000001",
    "0.00000000000000001", "1.23456789012345", "9.87654321098765", "9.876543210987654",
    "9.8765432109876543", "1234.567890123456", "1234567.890123456789",
    "1234567.89012345678", "9007199.254740992", "9007199.254740993", "900719.9254740993",
    "9007199254740992.", "9007199254740993.", "0.9007199254740992", "0.9007199254740993",
    "-0.9007199254740993", "9.007199254740993", "1.00000000000000011102230246251565",
    "0.30000000000000004", "0.1", "0.2", "0.3", "0.7071067811865476",
    "-0.7071067811865476", "0.88549013671875", "-0.0000762939453125",
    "1e5", "1E5", "1.5e-3", "-1.5E+3", "1.e2", "5e-324", "1e308", "1.7976931348623157e308",
    "2.2250738585072014e-308", "0.5e-22", "0.5e22", "1.5e0", "1.5e-0", "1.5e0001",
    "0x1p3", "0X1.8p1", "inf", "-inf", "nan", "infinity", "12.008333333",
    "59.991666667", "0.000000000", "-0.000000", "1.000000", "0.559305", "-0.807263",
};
enum { NEDGE = sizeof edge / sizeof edge[0] };

static double strtod_of(const char *s)
{
    char *end;
    double v = strtod(s, &end);
    assert_true(*s && *end == '\0');
    return v;
}

/* A typical field of the given kind: positions to 14 places, quaternion
** parts to 13, the time to 9, as skelcal-sim writes them. */
static void typical(struct skc_sim_rng *r, int field, char *out, size_t n)
{
    double x = 2.0 * skc_sim_rng_uniform(r) - 1.0;
    if (field == 0)
        snprintf(out, n, "%.9f", 60.0 * skc_sim_rng_uniform(r));
    else
        snprintf(out, n, "%.*f", field < 5 ? 14 : 13, x);
}

static void same_bits(double a, double b, int row, int field, const char *text)
{
    if (memcmp(&a, &b, sizeof a) != 0) {
        print_error("row %d field %d '%s': %a (%.17g), strtod %a (%.17g)\n", row, field, text,
                    a, a, b, b);
        fail();
    }
}

/* One sample's eight numbers in the order of a row's fields. */
static void values(const struct skc_sample *s, double v[8])
{
    const double w[8] = {s->time_s, s->t_m[0], s->t_m[1], s->t_m[2],
                         s->q[0],   s->q[1],   s->q[2],   s->q[3]};
    memcpy(v, w, sizeof w);
}

/* Every edge field in every numeric field of a row, the rest typical,
** rows ending in LF or CR LF; read in one bulk feed over the whole text and
** in random chunks, every number strtod's to the bit. The rows at the end
** of the text lie within the reader's look-ahead of the buffer's end. */
static void test_edge_fields_in_every_position(void **state)
{
    (void)state;
    enum { ROWS = NEDGE * 8 * 3, CAP = 1 << 20 };
    static char text[CAP];
    static double want[ROWS][8];
    static const char *const names[] = {"pelvis", "chest", "head", "l_hand"};
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 21, 0);
    size_t len = (size_t)snprintf(text, CAP, "time,sensor,x,y,z,qw,qx,qy,qz\n");
    int rows = 0;
    for (int rep = 0; rep < 3; rep++)
        for (int e = 0; e < NEDGE; e++)
            for (int at = 0; at < 8; at++) {
                char f[8][48];
                for (int i = 0; i < 8; i++) {
                    if (i == at)
                        snprintf(f[i], sizeof f[i], "%s", edge[e]);
                    else
                        typical(&r, i, f[i], sizeof f[i]);
                    want[rows][i] = strtod_of(f[i]);
                }
                len += (size_t)snprintf(text + len, CAP - len, "%s,%s,%s,%s,%s,%s,%s,%s,%s%s\n",
                                        f[0], names[rows % 4], f[1], f[2], f[3], f[4], f[5],
                                        f[6], f[7], (rows + rep) % 3 == 0 ? "\r" : "");
                rows++;
            }
    assert_int_equal(rows, ROWS);
    assert_true(len < CAP - 1);
    for (int pass = 0; pass < 2; pass++) {
        static struct skc_parser q;
        assert_int_equal(skc_parser_init(&q, "csv", NULL), SKC_OK);
        int got = 0;
        struct skc_sample s;
        for (size_t i = 0; i < len;) {
            size_t chunk = pass == 0 ? len - i : 1 + skc_sim_rng_next(&r) % 700;
            if (chunk > len - i)
                chunk = len - i;
            enum skc_feed g;
            i += skc_parser_feed_many(&q, (const uint8_t *)text + i, chunk, &s, &g);
            if (g != SKC_FEED_SAMPLE)
                continue;
            assert_true(got < ROWS);
            assert_int_equal(s.sensor, (unsigned)(got % 4));
            double v[8];
            values(&s, v);
            for (int c = 0; c < 8; c++)
                same_bits(v[c], want[got][c], got, c, edge[(got / 8) % NEDGE]);
            got++;
        }
        assert_int_equal(got, ROWS);
        struct skc_driver_stats st;
        skc_parser_stats(&q, &st);
        assert_int_equal(st.records, ROWS);
        assert_int_equal(st.bad_records, 0);
        assert_int_equal(st.bytes, len);
    }
}

/* The look-ahead at the buffer's end: one row, its number of every kind,
** placed so the buffer ends 0..40 bytes after the row's newline (and with
** no newline: the row then waits for skc_parser_finish). The buffer is cut
** exactly there, so reading past its end is a fault under ASan. */
static void test_row_at_the_end_of_the_buffer(void **state)
{
    (void)state;
    static const char head[] = "time,sensor,x,y,z,qw,qx,qy,qz\n";
    for (int e = 0; e < NEDGE; e++)
        for (int tail = -1; tail <= 40; tail++) {
            char row[400];
            int n = snprintf(row, sizeof row, "0.5,s1,%s,-0.25,%s,1,0,0,%s\n", edge[e], edge[e],
                             edge[e]);
            size_t body = sizeof head - 1 + (size_t)n - (tail < 0 ? 1u : 0u);
            size_t len = body + (size_t)(tail > 0 ? tail : 0);
            uint8_t *buf = malloc(len);
            assert_non_null(buf);
            memcpy(buf, head, sizeof head - 1);
            memcpy(buf + sizeof head - 1, row, (size_t)n - (tail < 0 ? 1u : 0u));
            for (size_t i = body; i < len; i++) /* comment lines' bytes: nothing */
                buf[i] = i == len - 1 ? '\n' : '#';
            struct skc_parser q;
            assert_int_equal(skc_parser_init(&q, "csv", NULL), SKC_OK);
            struct skc_sample s;
            int got = 0;
            for (size_t i = 0; i < len;) {
                enum skc_feed g;
                i += skc_parser_feed_many(&q, buf + i, len - i, &s, &g);
                got += g == SKC_FEED_SAMPLE;
                if (g == SKC_FEED_SAMPLE) {
                    double want = strtod_of(edge[e]);
                    same_bits(s.t_m[0], want, e, 2, edge[e]);
                    same_bits(s.t_m[2], want, e, 4, edge[e]);
                    same_bits(s.q[3], want, e, 8, edge[e]);
                    same_bits(s.t_m[1], -0.25, e, 3, edge[e]);
                }
            }
            if (skc_parser_finish(&q, &s) == SKC_FEED_SAMPLE) {
                got++;
                same_bits(s.q[3], strtod_of(edge[e]), e, 8, edge[e]);
            }
            assert_int_equal(got, 1);
            free(buf);
        }
}

/* Rows that read whole but are too long for a line: refused as the byte
** feed refuses them ("line too long"), the next row read; SKC_CSV_LINE_MAX
** - 1 bytes before the newline (a CR counted) is the longest taken. The
** length is made with leading zeros, which every reader of numbers skips. */
static void test_long_rows_that_read_whole(void **state)
{
    (void)state;
    static const char head[] = "time,sensor,x,y,z,qw,qx,qy,qz\n";
    for (int total = SKC_CSV_LINE_MAX - 3; total <= SKC_CSV_LINE_MAX + 2; total++)
        for (int cr = 0; cr < 2; cr++) {
            static char text[4 * SKC_CSV_LINE_MAX];
            const char *rest = ",s1,0.25,-1.5,2,1,0,0,0";
            size_t rl = strlen(rest);
            size_t zeros = (size_t)total - rl - 3 - (size_t)cr; /* "0.5" after the zeros */
            size_t len = 0;
            memcpy(text, head, sizeof head - 1);
            len += sizeof head - 1;
            /* the name seen once before: a new name is always left to line() */
            const char *first = "0.25,s1,1,2,3,1,0,0,0\n";
            memcpy(text + len, first, strlen(first));
            len += strlen(first);
            size_t row0 = len;
            memset(text + len, '0', zeros);
            len += zeros;
            memcpy(text + len, "0.5", 3);
            len += 3;
            memcpy(text + len, rest, rl);
            len += rl;
            if (cr)
                text[len++] = '\r';
            text[len++] = '\n';
            assert_int_equal(len - row0 - 1, (size_t)total);
            len += (size_t)snprintf(text + len, sizeof text - len, "1.5,s1,1,2,3,1,0,0,0\n");
            int take = total < SKC_CSV_LINE_MAX;

            struct skc_csv a;
            skc_csv_init(&a);
            struct skc_sample s, one[3], many[3];
            int na = 0, nb = 0;
            for (size_t i = 0; i < len; i++)
                if (skc_csv_feed(&a, (uint8_t)text[i], &s) == SKC_FEED_SAMPLE)
                    one[na++] = s;
            struct skc_parser b;
            assert_int_equal(skc_parser_init(&b, "csv", NULL), SKC_OK);
            for (size_t i = 0; i < len;) {
                enum skc_feed g;
                i += skc_parser_feed_many(&b, (const uint8_t *)text + i, len - i, &s, &g);
                if (g == SKC_FEED_SAMPLE)
                    many[nb++] = s;
            }
            assert_int_equal(na, 2 + take);
            assert_int_equal(nb, na);
            for (int k = 0; k < na; k++)
                assert_memory_equal(&one[k], &many[k], sizeof one[k]);
            if (take)
                assert_true(one[1].time_s == 0.5 && one[1].t_m[1] == -1.5);
            assert_true(one[na - 1].time_s == 1.5);
            struct skc_driver_stats st;
            skc_parser_stats(&b, &st);
            assert_int_equal(st.bad_records, (uint64_t)!take);
            assert_int_equal(a.bad_rows, (uint64_t)!take);
            const char *err = skc_parser_error(&b);
            if (take)
                assert_null(err);
            else {
                assert_non_null(err);
                assert_string_equal(err, "line 3: line too long");
                assert_string_equal(a.error, err);
            }
        }
}

/* Random text of good rows and rows bad in every way the reader names,
** rows cut short by the buffer's end, names new and known, in one bulk feed
** and byte by byte: the same samples and the same count of refused rows
** for each reason (the reasons counted from the first-error message of a
** reader fed each line alone). */
static void test_bad_rows_by_reason_bulk_and_bytes(void **state)
{
    (void)state;
#define ROW(s) {s, sizeof s - 1}
    static const struct {
        const char *s;
        size_t n;
    } bad[] = {
        ROW("0.5,s1,0.25,-1.5,2,1,0,0\n"),          /* fewer than 9 fields */
        ROW("0.5,s1,0.25,-1.5,2,1,0,0,0,1\n"),      /* more than 9 fields */
        ROW("0.5,s1,0.25,-1.5,2,1,0,0,x\n"),        /* not a number */
        ROW("0.5,s1,0.25,-1.5,,1,0,0,0\n"),         /* empty number */
        ROW("0.5,s1,0.25,-1.5,2,1,0,0,0.5.5\n"),    /* two points */
        ROW("0.5,s1,0.25,-1.5,2,1,0,0,1e\n"),       /* exponent without digits */
        ROW("0.5,s1,0.25,-1.5,2,1,0,0,0 x\n"),      /* trailing bytes */
        ROW("0.5,s1,0.2\0005,-1.5,2,1,0,0,0\n"),    /* NUL byte */
        ROW("0.5,,0.25,-1.5,2,1,0,0,0\n"),          /* empty name */
        ROW("0.5,s 1,0.25,-1.5,2,1,0,0,0\n"),       /* space in the name */
        ROW("0.5,a_name_of_forty_characters_xxxxxxxxxx,0.25,-1.5,2,1,0,0,0\n"),
    };
#undef ROW
    static const char *const reason[] = {
        "fewer than 9 fields", "more than 9 fields", "a field is not a number",
        "empty sensor name", "sensor name too long or has a space", "NUL byte in line",
        "too many sensors", "line too long",
    };
    enum { NR = sizeof reason / sizeof reason[0], CAP = 1 << 19 };
    static char text[CAP];
    struct skc_sim_rng r;
    skc_sim_rng_seed(&r, 15, 22, 0);
    for (int trial = 0; trial < 20; trial++) {
        size_t len = (size_t)snprintf(text, CAP, "time,sensor,x,y,z,qw,qx,qy,qz\n");
        int want_good = 0, want_bad[NR] = {0};
        while (len + 1000 < CAP) {
            uint64_t u = skc_sim_rng_next(&r);
            if (u % 4 == 0) {
                size_t k = (u >> 8) % (sizeof bad / sizeof bad[0]);
                memcpy(text + len, bad[k].s, bad[k].n);
                len += bad[k].n;
            } else {
                char f[8][48];
                for (int i = 0; i < 8; i++)
                    typical(&r, i, f[i], sizeof f[i]);
                len += (size_t)snprintf(text + len, CAP - len, "%s,s%d,%s,%s,%s,%s,%s,%s,%s\n",
                                        f[0], (int)((u >> 4) % 40), f[1], f[2], f[3], f[4],
                                        f[5], f[6], f[7]);
            }
        }
        /* byte by byte, each refusal's reason from the error it sets on a
        ** fresh reader fed the same line after the same names */
        struct skc_csv a;
        skc_csv_init(&a);
        struct skc_sample s;
        static struct skc_sample one[CAP / 64];
        int na = 0;
        uint64_t bad_before = 0;
        size_t line_start = 0;
        for (size_t i = 0; i < len; i++) {
            if (skc_csv_feed(&a, (uint8_t)text[i], &s) == SKC_FEED_SAMPLE) {
                one[na++] = s;
                want_good++;
            }
            if (text[i] != '\n')
                continue;
            if (a.bad_rows > bad_before) {
                /* what this line alone is refused for */
                struct skc_csv c = a;
                c.bad_rows = 0;
                c.error[0] = '\0';
                c.lineno = 0;
                for (size_t k = line_start; k <= i; k++)
                    (void)skc_csv_feed(&c, (uint8_t)text[k], &s);
                int found = -1;
                for (int k = 0; k < NR && found < 0; k++)
                    if (strstr(c.error, reason[k]))
                        found = k;
                if (found < 0) {
                    print_error("unnamed refusal: '%s'\n", c.error);
                    fail();
                }
                want_bad[found]++;
                bad_before = a.bad_rows;
            }
            line_start = i + 1;
        }
        int total_bad = 0;
        for (int k = 0; k < NR; k++)
            total_bad += want_bad[k];
        assert_int_equal(a.bad_rows, (uint64_t)total_bad);
        assert_true(want_bad[0] > 0 && want_bad[1] > 0 && want_bad[2] > 0);
        assert_true(want_bad[5] > 0);
        assert_int_equal(a.rows, (uint64_t)want_good);
        /* the same text in one bulk feed, then in random chunks: the same
        ** samples, the same count refused, the same first error */
        for (int pass = 0; pass < 2; pass++) {
            struct skc_parser b;
            assert_int_equal(skc_parser_init(&b, "csv", NULL), SKC_OK);
            int nb = 0;
            for (size_t i = 0; i < len;) {
                size_t chunk = pass == 0 ? len - i : 1 + skc_sim_rng_next(&r) % 300;
                if (chunk > len - i)
                    chunk = len - i;
                enum skc_feed g;
                i += skc_parser_feed_many(&b, (const uint8_t *)text + i, chunk, &s, &g);
                if (g == SKC_FEED_SAMPLE) {
                    assert_true(nb < na);
                    assert_memory_equal(&s, &one[nb], sizeof s);
                    nb++;
                }
            }
            assert_int_equal(nb, na);
            struct skc_driver_stats st;
            skc_parser_stats(&b, &st);
            assert_int_equal(st.bad_records, a.bad_rows);
            assert_int_equal(st.records, a.rows);
            assert_int_equal(st.bytes, len);
            assert_int_equal(st.sensors, (unsigned)a.n_names);
            assert_string_equal(skc_parser_error(&b), a.error);
        }
        assert_true(want_bad[3] > 0 && want_bad[4] > 0 && want_bad[6] > 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edge_fields_in_every_position),
        cmocka_unit_test(test_row_at_the_end_of_the_buffer),
        cmocka_unit_test(test_long_rows_that_read_whole),
        cmocka_unit_test(test_bad_rows_by_reason_bulk_and_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
