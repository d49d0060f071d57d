/* test_frame.c: the framer: by time (CSV) and by repetition / completeness (trackers). */
#include "testutil.h"

#include "skelcal/frame.h"

static struct skc_sample smp(unsigned sensor, double t)
{
    struct skc_sample s;
    memset(&s, 0, sizeof s);
    s.sensor = sensor;
    s.time_s = t;
    s.q[0] = 1.0;
    s.t_m[0] = sensor;
    return s;
}

static void test_by_time(void **state)
{
    (void)state;
    struct skc_framer fr;
    struct skc_frame f;
    skc_framer_init(&fr, 1, 0);
    struct skc_sample s = smp(0, 0.0);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, 0.0);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, 0.0); /* same sensor, same time: a duplicate, dropped */
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    assert_int_equal(fr.duplicates, 1);
    s = smp(0, 0.01); /* new time closes the frame */
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 3);
    assert_near(f.time_s, 0.0, 0);
    assert_near(f.sample[1].t_m[0], 1.0, 0);
    s = smp(1, 0.005); /* before the open frame's time: dropped */
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    assert_int_equal(fr.backwards, 1);
    s = smp(SKC_MAX_SENSORS, 0.01);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    assert_int_equal(fr.out_of_range, 1);
    assert_int_equal(skc_framer_flush(&fr, &f), 1);
    assert_int_equal(f.present, 1);
    assert_near(f.time_s, 0.01, 0);
    assert_int_equal(skc_framer_flush(&fr, &f), 0);
    assert_int_equal(fr.frames, 2);
}

static void test_by_repetition_and_expected(void **state)
{
    (void)state;
    struct skc_framer fr;
    struct skc_frame f;
    /* no expected set: a repeated sensor closes the frame once the sample
    ** after it carries on from it */
    skc_framer_init(&fr, 0, 0);
    struct skc_sample s = smp(0, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(0, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 3);
    assert_int_equal(fr.disordered, 0);
    /* expected = {0, 1}: closes as soon as both reported, no waiting */
    skc_framer_init(&fr, 0, 3);
    s = smp(0, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 3);
    /* a lost record never shifts the next cycle into this frame: 1 2 [0 lost]
    ** then 0 1 of the next cycle start a new frame (address order restarts) */
    skc_framer_init(&fr, 0, 7);
    s = smp(1, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(2, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(0, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 6);
    s = smp(2, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 7);
    assert_near(f.sample[0].t_m[0], 0.0, 0);
    skc_framer_init(&fr, 0, 3);
    /* a dropout: 0, 0, 1 closes a frame holding only 0 */
    s = smp(0, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(0, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 1);
    assert_int_equal(skc_framer_flush(&fr, &f), 1);
    assert_int_equal(f.present, 3);
}

#if SKC_MAX_SENSORS >= 5
/* Five sensors 0..4, one cycle after another; a frame is only ever made of
** one cycle, and a corrupted address neither makes a frame nor lands in one. */
static void test_corrupted_addresses(void **state)
{
    (void)state;
    struct skc_framer fr;
    struct skc_frame f;
    skc_framer_init(&fr, 0, 31);
    /* 0 1 [2 read as 0] 3 4: the 0 is dropped, the frame is 0 1 3 4 */
    unsigned seq[] = {0, 1, 0, 3, 4};
    int closed = 0;
    for (int k = 0; k < 5; k++) {
        struct skc_sample s = smp(seq[k], NAN);
        s.t_m[1] = k; /* which record it was */
        closed += skc_framer_add(&fr, &s, &f);
    }
    assert_int_equal(closed, 0); /* 2 is missing: not complete yet */
    struct skc_sample s = smp(0, NAN);
    s.t_m[1] = 5;
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, NAN);
    s.t_m[1] = 6;
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 1 | 2 | 8 | 16);
    assert_near(f.sample[0].t_m[1], 0, 0); /* the first 0, not the corrupted one */
    assert_int_equal(fr.disordered, 1);
    /* the next cycle: 0 1 [2 read as 4] 3 4: the leap ahead is dropped */
    s = smp(4, NAN); /* the corrupted one, after 0 1 */
    s.t_m[1] = 7;
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(3, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(4, NAN);
    s.t_m[1] = 9;
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(0, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 0);
    s = smp(1, NAN);
    assert_int_equal(skc_framer_add(&fr, &s, &f), 1);
    assert_int_equal(f.present, 1 | 2 | 8 | 16);
    assert_near(f.sample[4].t_m[1], 9, 0);
    assert_int_equal(fr.disordered, 2);
    assert_int_equal(fr.frames, 2);
}

/* Time-stamped records (a Liberty) with sensors missing from frames: the
** records' times say where a frame ends, none is taken for a corrupted
** address; without time stamps the same sequence loses one. */
static void test_missing_sensors_with_time_stamps(void **state)
{
    (void)state;
    /* frame 0: 0 1 2 3 (4 missing); frame 1: 0 (1 missing) 2 3 4; frame 2: 0 1 2 3 4 */
    static const unsigned seq[] = {0, 1, 2, 3, 0, 2, 3, 4, 0, 1, 2, 3, 4};
    static const int frame_of[] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 2};
    static const uint64_t want[] = {15, 1 | 4 | 8 | 16, 31};
    for (int stamped = 1; stamped >= 0; stamped--) {
        struct skc_framer fr;
        struct skc_frame f;
        skc_framer_init(&fr, 0, 31);
        int nf = 0;
        for (int k = 0; k < 13; k++) {
            struct skc_sample s = smp(seq[k], stamped ? 0.01 * frame_of[k] : (double)NAN);
            if (skc_framer_add(&fr, &s, &f)) {
                if (stamped) {
                    assert_int_equal(f.present, want[nf]);
                    assert_near(f.time_s, 0.01 * nf, 0);
                }
                nf++;
            }
        }
        if (stamped) {
            assert_int_equal(nf, 3);
            assert_int_equal(fr.disordered, 0);
        } else {
            assert_int_equal(fr.disordered, 1); /* frame 1's 0, taken for a corrupted 1 */
        }
    }
}

/* A Liberty cycle 0..4 whose record 2 carries a corrupted time stamp and
** whose record 3 a corrupted address (read as 0): the 0 is dropped, not taken
** for the next cycle's first, since it and 4 carry the time most of the
** open frame carries, not the last record's; the frame closes when the
** next cycle begins, record 2 dropped for its time. */
static void test_corrupted_time_stamp(void **state)
{
    (void)state;
    static const unsigned seq[] = {0, 1, 2, 0, 4, 0, 1, 2, 3, 4};
    static const double t[] = {0, 0, 8388.608, 0, 0, 0.01, 0.01, 0.01, 0.01, 0.01};
    struct skc_framer fr;
    struct skc_frame f;
    skc_framer_init(&fr, 0, 31);
    int nf = 0;
    uint64_t present[2] = {0, 0};
    double time[2] = {-1, -1};
    for (int k = 0; k < 10; k++) {
        struct skc_sample s = smp(seq[k], t[k]);
        if (skc_framer_add(&fr, &s, &f)) {
            assert_true(nf < 2);
            present[nf] = f.present;
            time[nf++] = f.time_s;
        }
    }
    assert_int_equal(nf, 2); /* the second closed by its 4: complete */
    assert_int_equal(present[0], 1 | 2 | 16);
    assert_near(time[0], 0.0, 0);
    assert_int_equal(present[1], 31);
    assert_int_equal(fr.disordered, 2); /* the 0 read for 3, and 2's time */
    assert_near(f.time_s, 0.01, 0);
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_by_time),
        cmocka_unit_test(test_by_repetition_and_expected),
#if SKC_MAX_SENSORS >= 5
        cmocka_unit_test(test_corrupted_addresses),
        cmocka_unit_test(test_missing_sensors_with_time_stamps),
        cmocka_unit_test(test_corrupted_time_stamp),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
