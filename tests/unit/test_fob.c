/*
** test_fob.c: the Flock of Birds driver. The worked byte examples of
** docs/protocols.md 1.5 and 1.11 decoded and encoded byte for byte; the orientation
** conventions checked against the manual's matrix formula (docs/protocols.md 1.4);
** random poses through the emulated bird and back in every record format and
** scale, and through the encoder written from the spec (wire_spec.h, which
** reproduces the worked examples); resynchronisation after garbage, a dropped
** byte, a flipped bit and a cut stream; the start-up dialogue against the
** emulated flock (standalone, flock, ERC, expanded addressing, matrix format)
** and its failures.
*/
#include "testutil.h"

#define DRIVERTEST_SEED 0x9E3779B97F4A7C15u
#include "drivertest.h"
#include "wire_spec.h"

#include <stdio.h>

#include "fob.h"
#include "skelcal/driver.h"
#include "skelcal/pose.h"

/* ---- helpers ------------------------------------------------------------- */

/* The docs/protocols.md 1.4 formula (S2 MatrixFromAngles): M row-major, degrees. */
static void manual_M(double A, double E, double Rl, double M[9])
{
    double k = M_PI / 180.0;
    double cA = cos(A * k), sA = sin(A * k), cE = cos(E * k), sE = sin(E * k);
    double cR = cos(Rl * k), sR = sin(Rl * k);
    M[0] = cE * cA;
    M[1] = cE * sA;
    M[2] = -sE;
    M[3] = -cR * sA + sR * sE * cA;
    M[4] = cR * cA + sR * sE * sA;
    M[5] = sR * cE;
    M[6] = sR * sA + cR * sE * cA;
    M[7] = -sR * cA + cR * sE * sA;
    M[8] = cR * cE;
}

static struct skc_sample pose_sample(unsigned sensor, const double t_in[3], const double q[4])
{
    struct skc_sample s;
    memset(&s, 0, sizeof s);
    s.time_s = (double)NAN;
    s.sensor = sensor;
    for (int i = 0; i < 3; i++)
        s.t_m[i] = t_in[i] * IN;
    s.form = SKC_ROT_QUAT;
    memcpy(s.q, q, sizeof s.q);
    return s;
}

static struct skc_sample random_sample(unsigned sensor, double fs_in)
{
    return random_pose(sensor, (double)NAN, 0.9 * fs_in * IN);
}

/* ---- packing and the worked examples ------------------------------------------ */

/* S7 p.45: words 0x1122 0x3344 0x5566 -> C8 08 51 19 59 2A. */
static void test_word_packing_manual_example(void **state)
{
    (void)state;
    static const uint8_t wire[6] = {0xC8, 0x08, 0x51, 0x19, 0x59, 0x2A};
    const int16_t words[3] = {0x1122, 0x3344, 0x5566};
    uint8_t out[6];
    for (int i = 0; i < 3; i++)
        skc_fob_pack_word(words[i], i == 0, out + 2 * i);
    assert_memory_equal(out, wire, sizeof wire);
    for (int i = 0; i < 3; i++) /* bits 1..0 are not sent */
        assert_int_equal(skc_fob_unpack_word(wire[2 * i], wire[2 * i + 1]), words[i] & ~3);
    assert_int_equal(skc_fob_unpack_word(0x00, 0x40), -32768);
    assert_int_equal(skc_fob_unpack_word(0x7F, 0x3F), 32764);
}

/* docs/protocols.md 1.11: POSITION/ANGLES, group mode, bird 2, 36 in. */
static const uint8_t ex_angles[13] = {0xE3, 0x11, 0x0E, 0x77, 0x39, 0x04, 0x00,
                                      0x20, 0x00, 0x70, 0x55, 0x0A, 0x02};

static void test_pos_angles_example_decode(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 2, .euler = 1, .scale_in = 36};
    struct skc_parser p;
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    struct skc_sample s[2];
    assert_int_equal(feed_all(&p, ex_angles, sizeof ex_angles, s, 2), 1);
    assert_int_equal(s[0].sensor, 1); /* FBB address 2 */
    assert_true(isnan(s[0].time_s));
    assert_near(s[0].t_m[0] / IN, 9.9976, 5e-5);
    assert_near(s[0].t_m[1] / IN, -5.0010, 5e-5);
    assert_near(s[0].t_m[2] / IN, 2.5005, 5e-5);
    /* R must be M^T for the manual's formula at the decoded angles. */
    double M[9];
    manual_M(90.0, -45.0, 5460.0 * 180.0 / 32768.0, M);
    assert_int_equal(s[0].form, SKC_ROT_MATRIX);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            assert_near(s[0].R[3 * i + j], M[3 * j + i], 1e-12);
    struct skc_driver_stats st;
    skc_parser_stats(&p, &st);
    assert_int_equal(st.records, 1);
    assert_int_equal(st.bad_records, 0);
    assert_int_equal(st.skipped, 0);
    assert_int_equal(st.bytes, 13);

    /* A position word at full scale either way is the bird clipping out of
    ** range: flagged. One step inside is a position like any other. */
    uint8_t sat[sizeof ex_angles];
    const uint8_t words[4][2] = {{0x7F, 0x3F}, {0x00, 0x40}, {0x7E, 0x3F}, {0x01, 0x40}};
    for (int k = 0; k < 4; k++)
        for (int w = 0; w < 3; w++) {
            memcpy(sat, ex_angles, sizeof sat);
            sat[2 * w] = (uint8_t)(words[k][0] | (w == 0 ? 0x80 : 0));
            sat[2 * w + 1] = words[k][1];
            assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
            assert_int_equal(feed_all(&p, sat, sizeof sat, s, 2), 1);
            assert_int_equal(s[0].saturated, k < 2);
            assert_near(fabs(s[0].t_m[w]) / IN, 36.0 * (k < 2 ? (k ? 1.0 : 32764.0 / 32768)
                                                                : (k == 2 ? 32760.0 : 32764.0) / 32768),
                        1e-12);
        }

    /* The ERT's 144 in: four times the positions. */
    o.scale_in = 144;
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    assert_int_equal(feed_all(&p, ex_angles, sizeof ex_angles, s, 2), 1);
    assert_near(s[0].t_m[0] / IN, 39.99, 0.005);
    assert_near(s[0].t_m[1] / IN, -20.00, 0.005);
    assert_near(s[0].t_m[2] / IN, 10.00, 0.005);
}

static void test_pos_angles_example_encode(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 2, .euler = 1, .scale_in = 36};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    struct skc_sample s = example_sample(); /* protocols.md 1.11's pose, bird 1 */
    s.sensor = 1;
    uint8_t out[32];
    assert_int_equal(skc_device_encode(&d, &s, out, sizeof out), 13);
    assert_memory_equal(out, ex_angles, 13);
    assert_int_equal(skc_device_encode(&d, &s, out, 12), 0); /* too small */
    s.sensor = 2;
    assert_int_equal(skc_device_encode(&d, &s, out, sizeof out), 0); /* no such bird */
}

/* docs/protocols.md 1.11: POSITION/QUATERNION, not group mode. The example's
** q = (0.7071, 0, 0, 0.7071) is what goes on the wire, which is the inverse of
** the sensor-to-world rotation: ours is (0.7071, 0, 0, -0.7071). */
static const uint8_t ex_quat[14] = {0xE3, 0x11, 0x0E, 0x77, 0x39, 0x04, 0x20,
                                    0x2D, 0x00, 0x00, 0x00, 0x00, 0x20, 0x2D};

static void test_pos_quat_example(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 1};
    struct skc_parser p;
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    struct skc_sample s[2];
    assert_int_equal(feed_all(&p, ex_quat, sizeof ex_quat, s, 2), 1);
    assert_int_equal(s[0].sensor, 0);
    assert_int_equal(s[0].form, SKC_ROT_QUAT);
    assert_near(s[0].t_m[0] / IN, 9.9976, 5e-5);
    assert_near(s[0].q[0], 0.70703, 5e-6);
    assert_near(s[0].q[1], 0.0, 0);
    assert_near(s[0].q[2], 0.0, 0);
    assert_near(s[0].q[3], -0.70703, 5e-6);
    /* Raw wire words as the example lists them. */
    assert_near(skc_fob_unpack_word(ex_quat[12], ex_quat[13]) / 32768.0, 0.70703, 5e-6);

    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    const double t[3] = {10.0, -5.0, 2.5}, q[4] = {sqrt(0.5), 0, 0, -sqrt(0.5)};
    struct skc_sample in = pose_sample(0, t, q);
    uint8_t out[32];
    assert_int_equal(skc_device_encode(&d, &in, out, sizeof out), 14);
    assert_memory_equal(out, ex_quat, 14);
}

/* ---- the decoded numbers, exactly ------------------------------------------------ */

/* Records of random words (and the extremes) in every format and scale, in
** group mode: each decoded value is the word's own arithmetic done here in
** double (w x scale x inch / 32768, w / 32768, w x 180 / 32768 degrees),
** to the bit, and the saturation flag the word's; the same bytes, with
** garbage and a cut record among them, give the same samples and counters
** fed byte by byte and in chunks of every size (skc_parser_feed_many). */
static void test_decode_exact_and_chunked(void **state)
{
    (void)state;
    static const double scales[] = {36.0, 72.0, 144.0};
    static const int extremes[] = {-32768, -32764, -4, 0, 4, 32760, 32764};
    enum { RECS = 120 };
    for (int sc = 0; sc < 3; sc++)
        for (int fm = 0; fm < 3; fm++) {
            struct skc_driver_opts o = {.n_sensors = 2, .euler = fm == 1, .matrix = fm == 2,
                                        .scale_in = scales[sc]};
            int words = fm == 0 ? 7 : fm == 1 ? 6 : 12;
            static uint8_t wire[RECS * 32];
            static int word[RECS][12];
            size_t n = 0;
            for (int r = 0; r < RECS; r++) {
                if (r % 17 == 5) /* garbage with no phasing bit, then a cut record */
                    for (int g = 0; g < 5; g++)
                        wire[n++] = g == 1 ? 0x80u | (uint8_t)r : (uint8_t)(r + g) & 0x7Fu;
                for (int i = 0; i < words; i++) {
                    int w = (int)(uniform() * 65536.0) - 32768;
                    if (r < 7)
                        w = extremes[(r + i) % 7];
                    word[r][i] = w & ~3;
                    skc_fob_pack_word((int16_t)word[r][i], i == 0, wire + n);
                    n += 2;
                }
                wire[n++] = (uint8_t)(1 + r % 2); /* FBB address */
            }
            static struct skc_sample one[RECS], many[RECS];
            struct skc_parser p;
            assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
            assert_int_equal(feed_all(&p, wire, n, one, RECS), RECS);
            struct skc_driver_stats st1, st2;
            skc_parser_stats(&p, &st1);
            for (int r = 0; r < RECS; r++) {
                const struct skc_sample *x = &one[r];
                const int *w = word[r];
                assert_int_equal(x->sensor, (unsigned)(r % 2));
                assert_true(isnan(x->time_s));
                for (int i = 0; i < 3; i++)
                    assert_true(x->t_m[i] == (double)w[i] * (scales[sc] * IN / 32768.0));
                int sat = 0;
                for (int i = 0; i < 3; i++)
                    sat |= w[i] == -32768 || w[i] == 32764;
                assert_int_equal(x->saturated, sat);
                if (fm == 0) {
                    assert_int_equal(x->form, SKC_ROT_QUAT);
                    assert_true(x->q[0] == (double)w[3] / 32768.0);
                    for (int i = 1; i < 4; i++)
                        assert_true(x->q[i] == -(double)w[3 + i] / 32768.0);
                } else {
                    double R[9], deg[3];
                    for (int i = 0; i < 3; i++)
                        deg[i] = (double)w[3 + i] * 180.0 / 32768.0;
                    if (fm == 1)
                        skc_euler_deg_to_matrix(deg, R);
                    for (int i = 0; i < 9; i++)
                        assert_true(x->R[i] == (fm == 1 ? R[i] : (double)w[3 + i] / 32768.0));
                }
            }
            for (size_t chunk = 1; chunk <= 40; chunk += 3) {
                assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
                size_t k = 0, at = 0;
                while (at < n) {
                    size_t len = n - at < chunk ? n - at : chunk;
                    enum skc_feed got;
                    size_t used = skc_parser_feed_many(&p, wire + at, len, &many[k], &got);
                    assert_true(used >= 1 && used <= len);
                    if (got == SKC_FEED_SAMPLE)
                        k++;
                    else
                        assert_int_equal(used, len);
                    at += used;
                }
                assert_int_equal(k, RECS);
                for (int r = 0; r < RECS; r++) {
                    assert_true(same_sample(&one[r], &many[r]));
                    assert_int_equal(one[r].saturated, many[r].saturated);
                }
                skc_parser_stats(&p, &st2);
                assert_int_equal(st2.bytes, n);
                assert_int_equal(st2.bytes, st1.bytes);
                assert_int_equal(st2.records, st1.records);
                assert_int_equal(st2.bad_records, st1.bad_records);
                assert_int_equal(st2.skipped, st1.skipped);
            }
            assert_int_equal(st1.records, RECS);
            assert_int_equal(st1.bad_records, (RECS + 11) / 17); /* the cut records */
            assert_int_equal(st1.skipped, 5 * ((RECS + 11) / 17)); /* a byte hunted, 4 cut */
        }
}

/* ---- orientation conventions ------------------------------------------------- */

/* Encode one rotation in all three formats; compare the wire values with the
** manual: the MATRIX words are M (column by column) for the ANGLES words, and
** the QUATERNION words are M's quaternion (S7 p.69: extracted from MATRIX). */
static void test_conventions_agree_with_manual(void **state)
{
    (void)state;
    static const unsigned flags[3][2] = {{1, 0}, {0, 1}, {0, 0}}; /* euler, matrix */
    for (int trial = 0; trial < 50; trial++) {
        double qs[4], t[3] = {1, 2, 3};
        random_quat(qs);
        struct skc_sample s = pose_sample(0, t, qs);
        int16_t words[3][12];
        for (int f = 0; f < 3; f++) {
            struct skc_driver_opts o = {.n_sensors = 1, .euler = (int)flags[f][0],
                                        .matrix = (int)flags[f][1]};
            struct skc_device d;
            assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
            uint8_t out[32];
            size_t n = skc_device_encode(&d, &s, out, sizeof out);
            assert_true(n == 12 || n == 24 || n == 14);
            for (size_t k = 0; k < n / 2; k++)
                words[f][k] = skc_fob_unpack_word(out[2 * k], out[2 * k + 1]);
        }
        double deg[3], M[9], Mwire[9], Mq[9], q[4];
        for (int i = 0; i < 3; i++)
            deg[i] = words[0][3 + i] * 180.0 / 32768.0;
        manual_M(deg[0], deg[1], deg[2], M);
        for (int j = 0; j < 3; j++) /* column by column: M11 M21 M31 M12 ... */
            for (int i = 0; i < 3; i++)
                Mwire[3 * i + j] = words[1][3 + 3 * j + i] / 32768.0;
        for (int i = 0; i < 4; i++)
            q[i] = words[2][3 + i] / 32768.0;
        skc_quat_to_matrix(q, Mq);
        for (int i = 0; i < 9; i++) {
            assert_near(Mwire[i], M[i], 2e-3);
            assert_near(Mq[i], M[i], 2e-3);
        }
        /* and x_world = R x_sensor: the sensor x axis in the world is M's row 1 */
        double Rs[9];
        skc_quat_to_matrix(qs, Rs);
        for (int i = 0; i < 3; i++)
            assert_near(Rs[3 * i], M[i], 2e-3);
    }
}

/* A bird turned 90 degrees in azimuth: its x axis points along world +y. */
static void test_azimuth_90_matrix(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 1, .matrix = 1};
    struct skc_parser p;
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    uint8_t rec[24];
    /* M at A = 90: M12 = 1, M21 = -1, M33 = 1; column by column on the wire */
    const int16_t w[12] = {0, 0, 0, 0, -32768, 0, 32764, 0, 0, 0, 0, 32764};
    for (int i = 0; i < 12; i++)
        skc_fob_pack_word(w[i], i == 0, rec + 2 * i);
    struct skc_sample s[1];
    assert_int_equal(feed_all(&p, rec, sizeof rec, s, 1), 1);
    double x[3] = {1, 0, 0}, y[3];
    skc_mat3_apply(s[0].R, x, y);
    assert_near(y[0], 0.0, 1e-9);
    assert_near(y[1], 1.0, 2e-4);
    assert_near(y[2], 0.0, 1e-9);
}

/* ---- round trips ---------------------------------------------------------------- */

/* 400 random poses through the emulated bird's encoder, or (spec) through the one
** written from docs/protocols.md (wire_spec.h), to a parser told the format, scale and
** birds. Group mode (an address byte, FBB address sensor + 1) for several birds, and
** at 144 in: an ERC, so a flock, even with one bird. To the wire's quantisation:
** rounded, then bits 1..0 dropped, 3.5 counts at most. */
static void roundtrip(int euler, int matrix, double scale, unsigned birds, int spec)
{
    struct skc_driver_opts o = {.n_sensors = birds, .euler = euler, .matrix = matrix,
                                .scale_in = scale};
    enum spec_fob_format f = euler    ? SPEC_FOB_POS_ANGLES
                             : matrix ? SPEC_FOB_POS_MATRIX
                                      : SPEC_FOB_POS_QUAT;
    int group = birds > 1 || scale == 144.0;
    struct skc_device d;
    struct skc_parser p;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    /* a 14-bit step: 180/8192 deg an angle, three of them; 1/8192 a matrix element
    ** (+1.0 goes as 0x7FFF); R from the quaternion up to 4 component steps */
    const double step = 4.0 / 32768.0, pos_tol = 3.6 * scale / 32768.0 * IN;
    const double rot_tol = euler ? 3 * step * M_PI : matrix ? 1.05 * step : 4.5 * step;
    size_t len = 2u * (euler ? 6 : matrix ? 12 : 7) + (group ? 1u : 0u);
    for (int k = 0; k < 400; k++) {
        struct skc_sample in = random_sample((unsigned)k % birds, scale), out[1];
        uint8_t buf[32];
        int addr = group ? (int)in.sensor + 1 : -1;
        size_t n = spec ? spec_fob_record(&in, f, scale, addr, buf, sizeof buf)
                        : skc_device_encode(&d, &in, buf, sizeof buf);
        assert_int_equal(n, len);
        assert_int_equal(feed_all(&p, buf, n, out, 1), 1);
        assert_int_equal(out[0].sensor, in.sensor);
        assert_int_equal(out[0].form, f == SPEC_FOB_POS_QUAT ? SKC_ROT_QUAT : SKC_ROT_MATRIX);
        assert_true(isnan(out[0].time_s));
        double want[3]; /* the emulated bird's forward hemisphere; the spec's as given */
        spec_hemisphere(in.t_m, spec ? SKC_HEMI_DEFAULT : SKC_HEMI_POS_X, want);
        if (spec)
            memcpy(want, in.t_m, sizeof want);
        for (int i = 0; i < 3; i++)
            assert_near(out[0].t_m[i], want[i], pos_tol);
        double e = rot_err(&out[0], &in);
        if (!(e < rot_tol))
            fail_msg("format %d/%d, spec %d: rotation off by %g rad", euler, matrix, spec, e);
    }
    struct skc_driver_stats st;
    skc_parser_stats(&p, &st);
    assert_int_equal(st.records, 400);
    assert_near(st.scale_in, scale, 0);
    if (st.bad_records + st.skipped != 0)
        fail_msg("format %d/%d, %u birds: %llu bad records, %llu bytes skipped", euler, matrix,
                 birds, (unsigned long long)st.bad_records, (unsigned long long)st.skipped);
}

/* Every format at 36, 72 and 144 in, one bird (standalone but at 144) and a flock. */
static void roundtrip_all(int spec)
{
    static const double scales[3] = {36, 72, 144};
    for (int s = 0; s < 3; s++) {
        roundtrip(0, 0, scales[s], 1, spec);
        roundtrip(0, 1, scales[s], 1, spec);
        roundtrip(1, 0, scales[s], 1, spec);
        roundtrip(0, 0, scales[s], 5, spec);
        roundtrip(0, 1, scales[s], 3, spec);
        roundtrip(1, 0, scales[s], 2, spec);
    }
}

static void test_roundtrip_all_formats_and_scales(void **state)
{
    (void)state;
    roundtrip_all(0);
}

/* ---- the encoder written from the spec (wire_spec.h) ------------------------------ */

/* It reproduces docs/protocols.md's bytes: S7 p.45's words (1.5) and both 1.11 records. */
static void test_spec_encoder_examples(void **state)
{
    (void)state;
    static const uint8_t s7[6] = {0xC8, 0x08, 0x51, 0x19, 0x59, 0x2A};
    static const int16_t s7w[3] = {0x1122, 0x3344, 0x5566};
    uint8_t out[32];
    for (int i = 0; i < 3; i++)
        spec_fob_pack(s7w[i], i == 0, out + 2 * i);
    assert_memory_equal(out, s7, sizeof s7);
    /* POSITION/ANGLES, group mode, bird 2, 36 in: the words, then the bytes */
    static const uint16_t words[6] = {0x238E, 0xEE39, 0x08E4, 0x4000, 0xE000, 0x1555};
    const double t[3] = {10.0, -5.0, 2.5}, q[4] = {sqrt(0.5), 0, 0, -sqrt(0.5)};
    struct skc_sample s = pose_sample(1, t, q);
    s.form = SKC_ROT_MATRIX;
    zyx(90, -45, 30, s.R);
    int16_t w[12];
    assert_int_equal(spec_fob_words(&s, SPEC_FOB_POS_ANGLES, 36, w), 6);
    for (int i = 0; i < 6; i++)
        assert_int_equal((uint16_t)w[i], words[i]);
    assert_int_equal(spec_fob_record(&s, SPEC_FOB_POS_ANGLES, 36, 2, out, sizeof out), 13);
    assert_memory_equal(out, ex_angles, sizeof ex_angles);
    /* POSITION/QUATERNION, standalone: 1.11's q (0.7071, 0, 0, 0.7071) is M's, the
    ** conjugate of the sensor-to-world q */
    s = pose_sample(0, t, q);
    assert_int_equal(spec_fob_record(&s, SPEC_FOB_POS_QUAT, 36, -1, out, sizeof out), 14);
    assert_memory_equal(out, ex_quat, sizeof ex_quat);
}

static void test_spec_roundtrip(void **state)
{
    (void)state;
    roundtrip_all(1);
}

/* A capture replayed without start-up: the flock's addresses from its .meta
** (an ERC at 1, birds at 2, 3, 5); records of address 1 or 4 are nobody's. */
static void test_replay_with_addresses(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 3, .scale_in = 144, .fob_address = {2, 3, 5}};
    struct skc_parser p;
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    assert_null(skc_parser_error(&p));
    uint8_t addr[SKC_MAX_SENSORS];
    skc_fob_parser_addresses(&p, addr);
    assert_int_equal(addr[0], 2);
    assert_int_equal(addr[2], 5);
    assert_int_equal(addr[3], 0);
    static const int at[5] = {2, 3, 5, 1, 4};
    for (int k = 0; k < 5; k++) {
        double t[3] = {10.0 * k, -5, 2}, q[4] = {1, 0, 0, 0};
        struct skc_sample in = pose_sample(0, t, q), out[1] = {in};
        uint8_t rec[32];
        size_t n = spec_fob_record(&in, SPEC_FOB_POS_QUAT, 144.0, at[k], rec, sizeof rec);
        assert_int_equal(n, 15);
        size_t got = feed_all(&p, rec, n, out, 1);
        assert_int_equal(got, k < 3 ? 1 : 0);
        if (got) {
            assert_int_equal(out[0].sensor, (unsigned)k);
            assert_near(out[0].t_m[0], 10.0 * k * IN, 144.0 * IN / 32768 * 4);
        }
    }
    /* two sensors at one address, or one past the flock's: refused, said */
    struct skc_driver_opts bad = {.n_sensors = 2, .fob_address = {3, 3}};
    assert_int_equal(skc_parser_init(&p, "fob", &bad), SKC_OK);
    assert_non_null(skc_parser_error(&p));
    assert_non_null(strstr(skc_parser_error(&p), "its own"));
    bad.fob_address[1] = 31;
    assert_int_equal(skc_parser_init(&p, "fob", &bad), SKC_OK);
    assert_non_null(skc_parser_error(&p));
    /* the emulated flock puts its birds there too, the ERC at the address left */
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    struct skc_parser h;
    assert_int_equal(skc_parser_init(&h, "fob", NULL), SKC_OK);
    assert_int_equal(run_dialogue(&h, &d, NULL, 0, NULL, NULL), SKC_STEP_STREAMING);
    skc_fob_parser_addresses(&h, addr);
    assert_memory_equal(addr, ((uint8_t[4]){2, 3, 5, 0}), 4);
    struct skc_driver_stats st;
    skc_parser_stats(&h, &st);
    assert_int_equal(st.sensors, 3);
    assert_near(st.scale_in, 144.0, 0);
}

/* ---- resynchronisation --------------------------------------------------------- */

enum { NREC = 30, NBIRDS = 3 };

/* A fresh stream at each call. */
static const struct stream *fob_stream(void)
{
    static struct stream s;
    struct skc_driver_opts o = {.n_sensors = NBIRDS};
    make_stream(&s, "fob", &o, NREC, NBIRDS, 0.9 * 30 * IN, 15);
    return &s;
}

/* What the bird promises beyond what every tracker does. */
static void promises(const struct damage *dm)
{
    const struct skc_driver_stats *st = &dm->st;
    switch (dm->kind) {
    case DAMAGE_DROPPED:
        /* the lost record was counted (phase error), or skipped (its start) */
        assert_true(st->bad_records == 1 || (dm->at == 0 && st->skipped == 14) ||
                    (dm->k == NREC - 1));
        break;
    case DAMAGE_FLIPPED:
        if (dm->bit == 7 && dm->at != 0 && dm->k < NREC - 1)
            assert_true(st->bad_records >= 1); /* a phasing bit mid-record */
        break;
    case DAMAGE_CUT:
        assert_int_equal(st->bad_records, dm->at ? 1 : 0);
        break;
    default:
        break;
    }
}

static void test_resync_garbage_prepended(void **state)
{
    (void)state;
    resync_garbage(fob_stream(), NULL, 5, 0, promises);
}

static void test_resync_dropped_byte(void **state)
{
    (void)state;
    resync_dropped(fob_stream(), promises);
}

static void test_resync_bit_flips(void **state)
{
    (void)state;
    resync_bit_flips(fob_stream(), promises);
}

static void test_stream_cut_at_every_byte(void **state)
{
    (void)state;
    resync_cut(fob_stream(), promises);
}

/* ---- the emulated bird: EXAMINE VALUE and commands -------------------------- */

static void test_device_examine_values(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 3, .scale_in = 72};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    uint8_t out[64];
    struct {
        uint8_t param;
        size_t len;
    } sizes[] = {{0, 2}, {1, 2}, {2, 2}, {3, 2}, {6, 2}, {10, 1}, {15, 10}, {35, 1}, {36, 14}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        uint8_t cmd[2] = {'O', sizes[i].param};
        assert_int_equal(host_bytes(&d, cmd, 2, out, sizeof out, NULL), sizes[i].len);
    }
    uint8_t o3[2] = {'O', 3};
    assert_int_equal(host_bytes(&d, o3, 2, out, sizeof out, NULL), 2);
    assert_int_equal(out[0], 1); /* 72 in */
    assert_int_equal(out[1], 0);
    uint8_t o1[2] = {'O', 1};
    host_bytes(&d, o1, 2, out, sizeof out, NULL);
    assert_int_equal(out[0], 3); /* revision 3.67: integer part first */
    assert_int_equal(out[1], 67);
    uint8_t o15[3] = {0xF2, 'O', 15};
    assert_int_equal(host_bytes(&d, o15, 3, out, sizeof out, NULL), 10);
    assert_memory_equal(out, "6DFOB     ", 10);
    /* before auto-config: accessible, receivers, not running */
    uint8_t o36[2] = {'O', 36};
    assert_int_equal(host_bytes(&d, o36, 2, out, sizeof out, NULL), 14);
    for (int a = 0; a < 3; a++)
        assert_int_equal(out[a] & 0xE0, 0xA0);
    assert_int_equal(out[3], 0);
    uint8_t ac[3] = {'P', 0x32, 3};
    assert_int_equal(host_bytes(&d, ac, 3, out, sizeof out, NULL), 0);
    host_bytes(&d, o36, 2, out, sizeof out, NULL);
    for (int a = 0; a < 3; a++)
        assert_int_equal(out[a] & 0xE0, 0xE0);
    /* group mode remembered */
    uint8_t o35[2] = {'O', 35}, p35[3] = {'P', 35, 1};
    host_bytes(&d, o35, 2, out, sizeof out, NULL);
    assert_int_equal(out[0], 1); /* the rig powers up as configured */
    p35[2] = 0;
    host_bytes(&d, p35, 3, out, sizeof out, NULL);
    host_bytes(&d, o35, 2, out, sizeof out, NULL);
    assert_int_equal(out[0], 0);
    /* bird status of bird 2: format POSITION/QUATERNION (code 8), running */
    uint8_t o0[3] = {0xF2, 'O', 0};
    host_bytes(&d, o0, 3, out, sizeof out, NULL);
    unsigned w = out[0] | (unsigned)out[1] << 8;
    assert_int_equal((w >> 1) & 0xF, 8);
    assert_true(w & (1u << 12));
    assert_false(w & (1u << 15)); /* bird 2 is not the master */
    /* format change for bird 2 only */
    uint8_t fz[2] = {0xF2, 'Z'};
    host_bytes(&d, fz, 2, out, sizeof out, NULL);
    host_bytes(&d, o0, 3, out, sizeof out, NULL);
    assert_int_equal((out[0] >> 1) & 0xF, 5);
    uint8_t o0m[2] = {'O', 0};
    host_bytes(&d, o0m, 2, out, sizeof out, NULL);
    assert_int_equal((out[0] >> 1) & 0xF, 8);
    assert_true((out[0] | (unsigned)out[1] << 8) & (1u << 15));
    /* error code after a byte that is no command */
    uint8_t junk[1] = {0x01}, o10[2] = {'O', 10};
    host_bytes(&d, junk, 1, out, sizeof out, NULL);
    host_bytes(&d, o10, 2, out, sizeof out, NULL);
    assert_int_equal(out[0], 6);
}

static void test_device_events(void **state)
{
    (void)state;
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", NULL), SKC_OK);
    uint8_t out[16];
    enum skc_dev_event ev;
    uint8_t b = 'B';
    host_bytes(&d, &b, 1, out, sizeof out, &ev);
    assert_int_equal(ev, SKC_DEV_POINT);
    b = '@';
    host_bytes(&d, &b, 1, out, sizeof out, &ev);
    assert_int_equal(ev, SKC_DEV_STREAM_ON);
    b = ']'; /* a format command ends the stream */
    host_bytes(&d, &b, 1, out, sizeof out, &ev);
    assert_int_equal(ev, SKC_DEV_STREAM_OFF);
    b = '@';
    host_bytes(&d, &b, 1, out, sizeof out, &ev);
    b = '?';
    host_bytes(&d, &b, 1, out, sizeof out, &ev);
    assert_int_equal(ev, SKC_DEV_STREAM_OFF);
    uint8_t hemi[3] = {'L', 0x0C, 0x00};
    host_bytes(&d, hemi, 3, out, sizeof out, &ev);
    assert_int_equal(ev, SKC_DEV_NONE);
    /* a reply that does not fit is not written */
    size_t k = 99;
    uint8_t o36[2] = {'O', 36};
    skc_device_host_byte(&d, o36[0], out, 4, &k);
    skc_device_host_byte(&d, o36[1], out, 4, &k);
    assert_int_equal(k, 0);
}


/* ---- power-on, a lone bird in group mode, the hemisphere --------------------- */

/* Switched on, the bird is in POINT mode, POSITION/ANGLES, group mode off. */
static void test_device_power_on(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 3};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    skc_device_power_on(&d);
    uint8_t out[64];
    uint8_t o0[3] = {0xF2, 'O', 0}, o35[2] = {'O', 35};
    assert_int_equal(host_bytes(&d, o0, 3, out, sizeof out, NULL), 2);
    unsigned w = out[0] | (unsigned)out[1] << 8;
    assert_int_equal((w >> 1) & 0xF, 4); /* POSITION/ANGLES (S7 p.52 code 4) */
    assert_false(w & 1u);                /* POINT mode */
    assert_int_equal(host_bytes(&d, o35, 2, out, sizeof out, NULL), 1);
    assert_int_equal(out[0], 0); /* group mode off */
    /* records: 12 bytes of POSITION/ANGLES, no address byte */
    struct skc_sample s = example_sample(); /* protocols.md 1.11's pose, bird 1 */
    s.sensor = 1;
    assert_int_equal(skc_device_encode(&d, &s, out, sizeof out), 12);
    assert_memory_equal(out, ex_angles, 12); /* protocols.md 1.11 without its address */
}

/* What VRPN sends a single bird (S1 reset(): B, P 50 1, P 35 1, F1 ], F1 L 0C 00, then
** O 36): the lone bird at address 1 takes group mode and ends each record with its
** address, 15 bytes of POSITION/QUATERNION (S1 get_report). */
static void test_lone_bird_group_mode(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 1};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    skc_device_power_on(&d);
    uint8_t out[64];
    static const uint8_t vrpn[] = {'B',  'P', 50, 1, 'P', 35, 1, 0xF1, ']',
                                   0xF1, 'L', 0x0C, 0x00};
    host_bytes(&d, vrpn, sizeof vrpn, out, sizeof out, NULL);
    uint8_t o36[2] = {'O', 36}, o35[2] = {'O', 35}, o21[2] = {'O', 21}, o10[2] = {'O', 10};
    assert_int_equal(host_bytes(&d, o36, 2, out, sizeof out, NULL), 14);
    assert_int_equal(out[0] & 0xC0, 0xC0); /* accessible and running, as S1 checks */
    assert_int_equal(host_bytes(&d, o35, 2, out, sizeof out, NULL), 1);
    assert_int_equal(out[0], 1);
    assert_int_equal(host_bytes(&d, o21, 2, out, sizeof out, NULL), 1);
    assert_int_equal(out[0], 1);
    assert_int_equal(host_bytes(&d, o10, 2, out, sizeof out, NULL), 1);
    assert_int_equal(out[0], 0); /* every command understood */
    /* the worked example of protocols.md 1.11 (it is in the +Z half), then address 1 */
    const double t[3] = {10.0, -5.0, 2.5}, q[4] = {sqrt(0.5), 0, 0, -sqrt(0.5)};
    struct skc_sample in = pose_sample(0, t, q);
    assert_int_equal(skc_device_encode(&d, &in, out, sizeof out), 15);
    assert_memory_equal(out, ex_quat, 14);
    assert_int_equal(out[14], 1);
    /* VRPN's sensor number from that byte: address - 1 - useERT(0) = 0 */
    assert_int_equal(out[14] - 1, 0);
    /* and group mode off again: 14 bytes */
    uint8_t p35[3] = {'P', 35, 0};
    host_bytes(&d, p35, 3, out, sizeof out, NULL);
    assert_int_equal(skc_device_encode(&d, &in, out, sizeof out), 14);
}

/* HEMISPHERE: a sensor beyond the chosen half's boundary plane is reported at -t,
** its orientation as it is (protocols.md 1.7). Each case: the L bytes, the sign the
** example position (10, -5, 2.5 in) comes out with. */
static void test_device_hemisphere(void **state)
{
    (void)state;
    const struct {
        uint8_t axis, sign;
        double m;
    } cases[] = {
        {0x00, 0x00, 1.0},  /* forward, +X: x = 10 is in it */
        {0x00, 0x01, -1.0}, /* aft */
        {0x06, 0x00, -1.0}, /* right, +Y: y = -5 is not */
        {0x06, 0x01, 1.0},  /* left */
        {0x0C, 0x00, 1.0},  /* lower, +Z */
        {0x0C, 0x01, -1.0}, /* upper */
    };
    const double t[3] = {10.0, -5.0, 2.5}, q[4] = {sqrt(0.5), 0, 0, -sqrt(0.5)};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        struct skc_driver_opts o = {.n_sensors = 1};
        struct skc_device d;
        assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
        uint8_t out[64], want[64];
        uint8_t cmd[5] = {']', 'L', cases[c].axis, cases[c].sign};
        host_bytes(&d, cmd, 4, out, sizeof out, NULL);
        struct skc_sample in = pose_sample(0, t, q), mir = in;
        for (int i = 0; i < 3; i++)
            mir.t_m[i] = cases[c].m * in.t_m[i];
        size_t n = skc_device_encode(&d, &in, out, sizeof out);
        assert_int_equal(n, 14);
        assert_int_equal(spec_fob_record(&mir, SPEC_FOB_POS_QUAT, 36.0, -1, want, sizeof want), 14);
        assert_memory_equal(out, want, 14);
        if (cases[c].m > 0)
            assert_memory_equal(out, ex_quat, 14);
        /* read back: the mirrored position, the same rotation */
        struct skc_parser p;
        assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
        struct skc_sample got[2];
        assert_int_equal(feed_all(&p, out, n, got, 2), 1);
        for (int i = 0; i < 3; i++) /* within a 14-bit step of 36 in */
            assert_near(got[0].t_m[i] / IN, cases[c].m * t[i], 36.0 / 8192.0);
        assert_near(got[0].q[3], -0.70703, 5e-6);
    }
    /* a sensor that crosses x = 0 under forward: its reports jump to the mirror image */
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", NULL), SKC_OK);
    struct skc_parser p;
    assert_int_equal(skc_parser_init(&p, "fob", NULL), SKC_OK);
    for (int k = 0; k < 4; k++) {
        const double tk[3] = {1.5 - k, 4.0, 6.0}; /* x = 1.5, 0.5, -0.5, -1.5 */
        struct skc_sample in = pose_sample(0, tk, q), got[2];
        uint8_t out[32];
        size_t n = skc_device_encode(&d, &in, out, sizeof out);
        assert_int_equal(feed_all(&p, out, n, got, 2), 1);
        double m = tk[0] < 0 ? -1.0 : 1.0;
        assert_near(got[0].t_m[0] / IN, m * tk[0], 0.005);
        assert_near(got[0].t_m[1] / IN, m * 4.0, 0.005);
        assert_near(got[0].t_m[2] / IN, m * 6.0, 0.005);
    }
}

/* ---- start-up dialogue ---------------------------------------------------------- */

/* After start-up the device's records decode with the host's settings. */
static void check_birds(struct skc_parser *p, struct skc_device *d, unsigned sensors,
                        double scale, enum skc_rot_form form)
{
    check_stream(p, d, sensors, form, 0, 0.9 * scale * IN, 3.6 * scale / 32768.0 * IN, 6e-4);
}

static void test_dialogue_standalone(void **state)
{
    (void)state;
    struct skc_device d;
    struct skc_parser p;
    assert_int_equal(skc_device_init(&d, "fob", NULL), SKC_OK);
    assert_int_equal(skc_parser_init(&p, "fob", NULL), SKC_OK);
    uint8_t sent[512];
    size_t ns;
    assert_int_equal(run_dialogue(&p, &d, sent, sizeof sent, &ns, NULL), SKC_STEP_STREAMING);
    assert_null(skc_parser_error(&p));
    assert_int_equal(sent[0], 'B');
    assert_int_equal(sent[ns - 1], '@');
    const uint8_t autoconf[2] = {'P', 0x32}, group[3] = {'P', 0x23, 1};
    assert_false(contains(sent, ns, autoconf, 2)); /* no FBB, no group mode */
    assert_false(contains(sent, ns, group, 3));
    assert_near(skc_fob_parser_scale_in(&p, 0), 36.0, 0);
    struct skc_driver_stats st;
    skc_parser_stats(&p, &st);
    assert_int_equal(st.sensors, 1);
    assert_near(st.rate_hz, 100.0, 0.1);
    /* the bird now streams POSITION/QUATERNION: one more start() keeps streaming */
    struct skc_cmd cmd;
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_STREAMING);
    check_birds(&p, &d, 1, 36, SKC_ROT_QUAT);
}

static void test_dialogue_flock_reads_72(void **state)
{
    (void)state;
    struct skc_driver_opts dev_o = {.n_sensors = 3, .scale_in = 72, .euler = 1};
    struct skc_driver_opts host_o = {.n_sensors = 3, .matrix = 1};
    struct skc_device d;
    struct skc_parser p;
    assert_int_equal(skc_device_init(&d, "fob", &dev_o), SKC_OK);
    assert_int_equal(skc_parser_init(&p, "fob", &host_o), SKC_OK);
    uint8_t sent[512];
    size_t ns;
    assert_int_equal(run_dialogue(&p, &d, sent, sizeof sent, &ns, NULL), SKC_STEP_STREAMING);
    assert_null(skc_parser_error(&p));
    for (unsigned k = 0; k < 3; k++)
        assert_near(skc_fob_parser_scale_in(&p, k), 72.0, 0);
    struct skc_driver_stats st;
    skc_parser_stats(&p, &st);
    assert_near(st.scale_in, 72.0, 0);
    const uint8_t autoconf[3] = {'P', 0x32, 3}, group[3] = {'P', 0x23, 1};
    const uint8_t fmt3[2] = {0xF3, 'Z'}, hemi3[4] = {0xF3, 'L', 0, 0}, scale2[3] = {0xF2, 'O', 3};
    assert_true(contains(sent, ns, autoconf, 3));
    assert_true(contains(sent, ns, group, 3));
    assert_true(contains(sent, ns, fmt3, 2));
    assert_true(contains(sent, ns, hemi3, 4));
    assert_true(contains(sent, ns, scale2, 3));
    /* the device powered up in POSITION/ANGLES; the host made it MATRIX */
    check_birds(&p, &d, 3, 72, SKC_ROT_MATRIX);
}

static void test_dialogue_erc_gives_144(void **state)
{
    (void)state;
    struct skc_driver_opts dev_o = {.n_sensors = 2, .scale_in = 144};
    struct skc_device d;
    struct skc_parser p;
    assert_int_equal(skc_device_init(&d, "fob", &dev_o), SKC_OK);
    assert_int_equal(skc_parser_init(&p, "fob", NULL), SKC_OK); /* all birds found */
    uint8_t sent[512];
    size_t ns;
    assert_int_equal(run_dialogue(&p, &d, sent, sizeof sent, &ns, NULL), SKC_STEP_STREAMING);
    struct skc_driver_stats st;
    skc_parser_stats(&p, &st);
    assert_int_equal(st.sensors, 2);
    assert_near(skc_fob_parser_scale_in(&p, 0), 144.0, 0);
    assert_near(skc_fob_parser_scale_in(&p, 1), 144.0, 0);
    assert_near(st.scale_in, 144.0, 0);
    const uint8_t autoconf[3] = {'P', 0x32, 3}; /* two birds and the ERC */
    assert_true(contains(sent, ns, autoconf, 3));
    const uint8_t fmt_erc[2] = {0xF3, ']'};
    assert_false(contains(sent, ns, fmt_erc, 2)); /* no format for the ERC */
    check_birds(&p, &d, 2, 144, SKC_ROT_QUAT);
}

static void test_dialogue_expanded_addressing(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 18};
    struct skc_device d;
    struct skc_parser p;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    uint8_t sent[1024];
    size_t ns;
    assert_int_equal(run_dialogue(&p, &d, sent, sizeof sent, &ns, NULL), SKC_STEP_STREAMING);
    const uint8_t b16[2] = {0xE0, ']'}, b18[2] = {0xE2, ']'}, b15[2] = {0xFF, ']'};
    assert_true(contains(sent, ns, b15, 2));
    assert_true(contains(sent, ns, b16, 2));
    assert_true(contains(sent, ns, b18, 2));
    check_birds(&p, &d, 18, 36, SKC_ROT_QUAT);
}

static void test_dialogue_scale_override(void **state)
{
    (void)state;
    struct skc_driver_opts dev_o = {.n_sensors = 2, .scale_in = 72};
    struct skc_driver_opts host_o = {.n_sensors = 2, .scale_in = 72};
    struct skc_device d;
    struct skc_parser p;
    assert_int_equal(skc_device_init(&d, "fob", &dev_o), SKC_OK);
    assert_int_equal(skc_parser_init(&p, "fob", &host_o), SKC_OK);
    uint8_t sent[512];
    size_t ns;
    assert_int_equal(run_dialogue(&p, &d, sent, sizeof sent, &ns, NULL), SKC_STEP_STREAMING);
    const uint8_t scale1[3] = {0xF1, 'O', 3};
    assert_false(contains(sent, ns, scale1, 3));
    assert_near(skc_fob_parser_scale_in(&p, 1), 72.0, 0);
    /* a bad override fails before sending anything */
    host_o.scale_in = 50;
    assert_int_equal(skc_parser_init(&p, "fob", &host_o), SKC_OK);
    struct skc_cmd cmd;
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_FAIL);
    assert_non_null(strstr(skc_parser_error(&p), "36, 72 or 144"));
}

static void test_dialogue_bird_not_running(void **state)
{
    (void)state;
    struct skc_driver_opts o = {.n_sensors = 3};
    struct skc_device d;
    struct skc_parser p;
    assert_int_equal(skc_device_init(&d, "fob", &o), SKC_OK);
    skc_fob_dev_set_standby(&d, 2);
    assert_int_equal(skc_parser_init(&p, "fob", &o), SKC_OK);
    assert_int_equal(run_dialogue(&p, &d, NULL, 0, NULL, NULL), SKC_STEP_FAIL);
    const char *e = skc_parser_error(&p);
    assert_non_null(e);
    assert_non_null(strstr(e, "FBB address 2"));
    assert_non_null(strstr(e, "not running"));
    /* it stays failed */
    struct skc_cmd cmd;
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_FAIL);
}

static void test_dialogue_failures(void **state)
{
    (void)state;
    struct skc_parser p;
    struct skc_cmd cmd;
    /* nothing answers */
    assert_int_equal(skc_parser_init(&p, "fob", NULL), SKC_OK);
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_SEND);
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_SEND);
    assert_int_equal(cmd.reply_len, 2);
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_FAIL);
    assert_non_null(strstr(skc_parser_error(&p), "no answer"));

    /* a standalone bird that gives no flock status is still taken */
    assert_int_equal(skc_parser_init(&p, "fob", NULL), SKC_OK);
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_SEND);
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_SEND);
    const uint8_t status[2] = {0x11, 0x50}; /* running, POSITION/QUATERNION */
    assert_int_equal(skc_parser_start(&p, status, 2, &cmd), SKC_STEP_SEND);
    assert_int_equal(cmd.reply_len, 14);
    assert_int_equal(skc_parser_start(&p, NULL, 0, &cmd), SKC_STEP_SEND);
    assert_int_equal(cmd.out_len, 2); /* EXAMINE 3, no prefix */
    assert_int_equal(cmd.out[0], 'O');
    assert_int_equal(cmd.out[1], 3);
    assert_null(skc_parser_error(&p));

    /* more birds asked for than the flock has */
    struct skc_driver_opts dev_o = {.n_sensors = 3}, host_o = {.n_sensors = 4};
    struct skc_device d;
    assert_int_equal(skc_device_init(&d, "fob", &dev_o), SKC_OK);
    assert_int_equal(skc_parser_init(&p, "fob", &host_o), SKC_OK);
    assert_int_equal(run_dialogue(&p, &d, NULL, 0, NULL, NULL), SKC_STEP_FAIL);
    assert_non_null(strstr(skc_parser_error(&p), "4 birds asked for"));

    /* a fatal error code */
    assert_int_equal(skc_device_init(&d, "fob", &dev_o), SKC_OK);
    skc_fob_dev_set_error(&d, 4);
    assert_int_equal(skc_parser_init(&p, "fob", &dev_o), SKC_OK);
    assert_int_equal(run_dialogue(&p, &d, NULL, 0, NULL, NULL), SKC_STEP_FAIL);
    assert_non_null(strstr(skc_parser_error(&p), "transmitter EEPROM"));

    /* a warning code does not stop it */
    assert_int_equal(skc_device_init(&d, "fob", &dev_o), SKC_OK);
    skc_fob_dev_set_error(&d, 32);
    assert_int_equal(skc_parser_init(&p, "fob", &dev_o), SKC_OK);
    assert_int_equal(run_dialogue(&p, &d, NULL, 0, NULL, NULL), SKC_STEP_STREAMING);
    assert_string_equal(skc_fob_error_str(32), "receiver saturated");
    assert_false(skc_fob_error_fatal(32));
    assert_true(skc_fob_error_fatal(200));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_word_packing_manual_example),
        cmocka_unit_test(test_pos_angles_example_decode),
        cmocka_unit_test(test_pos_angles_example_encode),
        cmocka_unit_test(test_pos_quat_example),
        cmocka_unit_test(test_decode_exact_and_chunked),
        cmocka_unit_test(test_conventions_agree_with_manual),
        cmocka_unit_test(test_azimuth_90_matrix),
        cmocka_unit_test(test_roundtrip_all_formats_and_scales),
        cmocka_unit_test(test_spec_encoder_examples),
        cmocka_unit_test(test_spec_roundtrip),
        cmocka_unit_test(test_replay_with_addresses),
        cmocka_unit_test(test_resync_garbage_prepended),
        cmocka_unit_test(test_resync_dropped_byte),
        cmocka_unit_test(test_resync_bit_flips),
        cmocka_unit_test(test_stream_cut_at_every_byte),
        cmocka_unit_test(test_device_examine_values),
        cmocka_unit_test(test_device_events),
        cmocka_unit_test(test_device_power_on),
        cmocka_unit_test(test_lone_bird_group_mode),
        cmocka_unit_test(test_device_hemisphere),
        cmocka_unit_test(test_dialogue_standalone),
        cmocka_unit_test(test_dialogue_flock_reads_72),
        cmocka_unit_test(test_dialogue_erc_gives_144),
        cmocka_unit_test(test_dialogue_expanded_addressing),
        cmocka_unit_test(test_dialogue_scale_override),
        cmocka_unit_test(test_dialogue_bird_not_running),
        cmocka_unit_test(test_dialogue_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
