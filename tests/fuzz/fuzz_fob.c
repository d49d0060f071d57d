/*
** fuzz_fob.c: the Flock of Birds host parser (drivers/fob.c), optionally
** after its start-up dialogue with fuzzed replies.
**
** Input:
**   byte 0  bits 0-1 record format: 0 POSITION/QUATERNION, 1 POSITION/MATRIX,
**                    2 POSITION/ANGLES, 3 quaternion again
**           bits 2-3 opts.scale_in: 0 (ask the bird), 36, 72, 144
**           bit  4   run skc_parser_start first (replies from the input,
**                    fz_dialogue in fuzz_common.h)
**           bits 5-7 opts.hemisphere (7: an unknown one, an error)
**   byte 1  bits 0-4 opts.n_sensors 0..31 (31: too many, an error)
**           bit  5   opts.scale_in = 50 (not a FOB scale, an error)
**           bit  6   opts.fob_address given: one byte a sensor follows (a
**                    replay's layout; 0, past 30 or twice is an error)
**   [addresses] [dialogue replies]
**   the rest: the tracker's byte stream, fed one byte at a time.
** Checks: the counters (fuzz_common.h), every sample finite with a sensor
** index below stats.sensors, positions within the full scale the parser
** decodes that sensor with, quaternion components and matrix elements
** within [-1, 1], an ANGLES record's matrix a rotation; the sensors'
** addresses distinct, 1..30, the ones given when they were valid.
*/
#include "fuzz_common.h"

#include "fob.h"

static const double scales[4] = {0.0, 36.0, 72.0, 144.0};
static int g_format; /* 0 quat, 1 matrix, 2 angles */

static void check_sample(const struct skc_parser *p, const struct skc_sample *s)
{
    double fs = skc_fob_parser_scale_in(p, s->sensor);
    FZ_CHECK(fs == 36.0 || fs == 72.0 || fs == 144.0);
    FZ_CHECK(isnan(s->time_s));
    for (int i = 0; i < 3; i++)
        FZ_CHECK(fabs(s->t_m[i]) <= fs * 0.0254);
    if (g_format == 0) {
        FZ_CHECK(s->form == SKC_ROT_QUAT);
        for (int i = 0; i < 4; i++)
            FZ_CHECK(fabs(s->q[i]) <= 1.0);
    } else {
        FZ_CHECK(s->form == SKC_ROT_MATRIX);
        for (int i = 0; i < 9; i++)
            FZ_CHECK(fabs(s->R[i]) <= 1.0 + 1e-12);
        if (g_format == 2)
            FZ_CHECK(fz_is_rotation(s->R, 1e-9));
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct fz z = {data, size};
    uint8_t b0 = fz_u8(&z), b1 = fz_u8(&z);
    struct skc_driver_opts o;
    memset(&o, 0, sizeof o);
    g_format = (b0 & 3) == 3 ? 0 : b0 & 3;
    o.matrix = g_format == 1;
    o.euler = g_format == 2;
    o.scale_in = scales[(b0 >> 2) & 3];
    o.hemisphere = (enum skc_hemisphere)(b0 >> 5);
    o.n_sensors = b1 & 0x1F;
    if (b1 & 0x20)
        o.scale_in = 50.0;
    int bad_opts = o.n_sensors > SKC_FOB_MAX_ADDR || o.scale_in == 50.0 ||
                   (unsigned)o.hemisphere > SKC_HEMI_NEG_Z;
    unsigned na = o.n_sensors ? o.n_sensors : 1;
    if (na > SKC_FOB_MAX_ADDR)
        na = SKC_FOB_MAX_ADDR;
    int given = 0;
    if (b1 & 0x40) {
        uint8_t seen[256] = {0};
        for (unsigned i = 0; i < na; i++) {
            uint8_t a = fz_u8(&z);
            o.fob_address[i] = a;
            given |= a != 0;
        }
        for (unsigned i = 0; given && i < na; i++) {
            uint8_t a = o.fob_address[i];
            bad_opts |= a < 1 || a > SKC_FOB_MAX_ADDR || seen[a];
            seen[a] = 1;
        }
    }

    struct skc_parser p;
    FZ_CHECK(skc_parser_init(&p, "fob", &o) == SKC_OK);
    FZ_CHECK((skc_parser_error(&p) != NULL) == bad_opts);
    if (b0 & 0x10) {
        enum skc_step st = fz_dialogue(&p, &z);
        if (bad_opts)
            FZ_CHECK(st == SKC_STEP_FAIL);
        if (st != SKC_STEP_STREAMING)
            return 0;
        struct skc_cmd cmd;
        FZ_CHECK(skc_parser_start(&p, NULL, 0, &cmd) == SKC_STEP_STREAMING);
    }
    struct skc_driver_stats st;
    skc_parser_stats(&p, &st);
    FZ_CHECK(st.sensors >= 1 && st.sensors <= SKC_FOB_MAX_ADDR);
    uint8_t addr[SKC_MAX_SENSORS], used[SKC_FOB_MAX_ADDR + 1] = {0};
    skc_fob_parser_addresses(&p, addr);
    for (unsigned i = 0; i < SKC_MAX_SENSORS; i++) {
        FZ_CHECK((addr[i] != 0) == (i < st.sensors));
        if (!addr[i])
            continue;
        FZ_CHECK(addr[i] <= SKC_FOB_MAX_ADDR && !used[addr[i]]);
        used[addr[i]] = 1;
        if (given && !bad_opts && !(b0 & 0x10))
            FZ_CHECK(addr[i] == o.fob_address[i]);
    }
    FZ_CHECK(st.scale_in == 36.0 || st.scale_in == 72.0 || st.scale_in == 144.0);
    FZ_CHECK(skc_fob_parser_scale_in(&p, st.sensors) == 0.0);
    static const size_t words[3] = {7, 12, 6};
    fz_feed_tracker(&p, &z, 2 * words[g_format], 0, check_sample);
    return 0;
}
