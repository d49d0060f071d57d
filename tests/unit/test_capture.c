/*
** test_capture.c: the .meta beside a raw capture (src/capture.c): what is
** written reads back the same, the FOB addresses included; a bad line is
** refused, never half-read.
*/
#include "testutil.h"

#include "skelcal/capture.h"

static size_t write_meta(const struct skc_capture_meta *m, char *buf, size_t cap)
{
    FILE *f = fmemopen(buf, cap, "w");
    assert_non_null(f);
    assert_int_equal(skc_capture_meta_write(f, m), SKC_OK);
    long n = ftell(f);
    fclose(f);
    return (size_t)n;
}

static void test_round_trip(void **state)
{
    (void)state;
    struct skc_capture_meta m, r;
    memset(&m, 0, sizeof m);
    snprintf(m.tracker, sizeof m.tracker, "fob");
    snprintf(m.sensors, sizeof m.sensors, "pelvis,l_femur,l_tibia");
    m.scale_in = 144;
    m.rate_hz = 100.0016000256004; /* read back bit for bit, not to 6 digits */
    snprintf(m.started, sizeof m.started, "2026-12-14T10:00:00Z");
    snprintf(m.port, sizeof m.port, "/dev/ttyUSB0");
    m.fob_address[0] = 2;
    m.fob_address[1] = 3;
    m.fob_address[2] = 30;
    m.restart[0] = 4096;
    m.restart[1] = 4096; /* a hang-up right after a resume */
    m.restart[2] = 12345678901234ull;
    m.n_restarts = 3;
    m.gap_frames[1] = 412; /* frames counted across the hang-up, not ascending */
    m.gap_frames[2] = 7;
    char buf[4096];
    size_t n = write_meta(&m, buf, sizeof buf);
    assert_non_null(strstr(buf, "\nfob_addresses=2,3,30\n"));
    assert_non_null(strstr(buf, "\nrestarts=4096,4096,12345678901234\n"));
    assert_non_null(strstr(buf, "\ngap_frames=0,412,7\n"));
    assert_int_equal(skc_capture_meta_parse(buf, n, &r), SKC_OK);
    assert_memory_equal(&r, &m, sizeof m);
    /* no addresses: no line, and none read; no gap counted: no line */
    memset(m.fob_address, 0, sizeof m.fob_address);
    memset(m.gap_frames, 0, sizeof m.gap_frames);
    n = write_meta(&m, buf, sizeof buf);
    assert_null(strstr(buf, "fob_addresses"));
    assert_null(strstr(buf, "gap_frames"));
    assert_int_equal(skc_capture_meta_parse(buf, n, &r), SKC_OK);
    assert_memory_equal(&r, &m, sizeof m);
}

static void test_bad_lines_refused(void **state)
{
    (void)state;
    static const char *const bad[] = {
        "tracker=fob\nfob_addresses=\n",      "tracker=fob\nfob_addresses=0\n",
        "tracker=fob\nfob_addresses=2,,3\n",  "tracker=fob\nfob_addresses=2,3,\n",
        "tracker=fob\nfob_addresses=2;3\n",   "tracker=fob\nfob_addresses=256\n",
        "tracker=fob\nscale_in=-1\n",       "tracker=fob\nrestarts=5,3\n",
        "tracker=fob\nrestarts=5,\n",       "tracker=fob\nrestarts=x\n",         "tracker=fob\nno equals sign\n",
        "tracker=fob\nrestarts=5,9\ngap_frames=3\n", /* one count per restart */
        "tracker=fob\ngap_frames=3\n",      "tracker=fob\nrestarts=5\ngap_frames=3,\n",
        "tracker=fob\nrestarts=5\ngap_frames=-3\n",
        "sensors=a,b\n",                      /* no tracker */
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        struct skc_capture_meta m;
        if (skc_capture_meta_parse(bad[k], strlen(bad[k]), &m) != SKC_ERR_PROTO)
            fail_msg("accepted: %s", bad[k]);
    }
    /* more addresses than sensors a build holds */
    char many[512] = "tracker=fob\nfob_addresses=1";
    for (int i = 2; i <= SKC_MAX_SENSORS + 1; i++)
        snprintf(many + strlen(many), sizeof many - strlen(many), ",%d", i);
    struct skc_capture_meta m;
    assert_int_equal(skc_capture_meta_parse(many, strlen(many), &m), SKC_ERR_PROTO);
    /* a capture written before gap_frames: 0 at each restart */
    static const char old_meta[] = "tracker=fob\nrestarts=5,9\n";
    assert_int_equal(skc_capture_meta_parse(old_meta, strlen(old_meta), &m), SKC_OK);
    assert_int_equal(m.n_restarts, 2);
    assert_true(m.gap_frames[0] == 0 && m.gap_frames[1] == 0);
    /* the counts whichever line comes first */
    static const char gaps_first[] = "tracker=fob\ngap_frames=0,300\nrestarts=5,9\n";
    assert_int_equal(skc_capture_meta_parse(gaps_first, strlen(gaps_first), &m), SKC_OK);
    assert_true(m.gap_frames[0] == 0 && m.gap_frames[1] == 300);
    /* CR LF and unknown keys are fine */
    static const char ok[] = "# a comment\r\ntracker=liberty\r\nnewer_key=x\r\nrate_hz=240\r\n";
    assert_int_equal(skc_capture_meta_parse(ok, sizeof ok - 1, &m), SKC_OK);
    assert_string_equal(m.tracker, "liberty");
    assert_near(m.rate_hz, 240, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_bad_lines_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
