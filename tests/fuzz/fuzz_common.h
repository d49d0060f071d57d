/*
** fuzz_common.h: what every libFuzzer harness in tests/fuzz/ shares: reading
** options from the front of the input, the invariant check, the checks on a
** delivered sample and on a driver's counters, and the tracker harnesses'
** common body (options -> optional start-up dialogue -> bytes, one at a time).
**
** An invariant that fails prints what and where, then __builtin_trap(): the
** fuzzer reports it as a crash and keeps the input (README.md).
*/
#ifndef SKELCAL_FUZZ_COMMON_H
#define SKELCAL_FUZZ_COMMON_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "skelcal/driver.h"
#include "skelcal/pose.h"
#include "skelcal/sample.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FZ_CHECK(cond)                                                                     \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            fprintf(stderr, "fuzz invariant failed: %s (%s:%d)\n", #cond, __FILE__,        \
                    __LINE__);                                                             \
            __builtin_trap();                                                              \
        }                                                                                  \
    } while (0)

/* FZ_VERBOSE=1 in the environment: harnesses say what an input did (to check
** what a seed reaches; costs nothing otherwise). */
static inline int fz_verbose(void)
{
    static int v = -1;
    if (v < 0) {
        const char *e = getenv("FZ_VERBOSE");
        v = e && *e && *e != '0';
    }
    return v;
}

/* The input, consumed from the front. Past its end every read gives 0. */
struct fz {
    const uint8_t *p;
    size_t n;
};

static inline uint8_t fz_u8(struct fz *z)
{
    if (!z->n)
        return 0;
    z->n--;
    return *z->p++;
}

/* The next len bytes (fewer at the end); *got says how many. */
static inline const uint8_t *fz_bytes(struct fz *z, size_t len, size_t *got)
{
    const uint8_t *p = z->p;
    if (len > z->n)
        len = z->n;
    z->p += len;
    z->n -= len;
    *got = len;
    return p;
}

/* A NUL-terminated string of at most cap bytes (counted) or NULL. */
static inline int fz_str_ok(const char *s, size_t cap)
{
    return s == NULL || memchr(s, '\0', cap) != NULL;
}

/* R is a rotation to tol: |R^T R - I| and |det - 1|. */
static inline int fz_is_rotation(const double R[9], double tol)
{
    double G[9];
    skc_mat3_tmul(R, R, G);
    for (int i = 0; i < 9; i++)
        if (!(fabs(G[i] - (i % 4 == 0 ? 1.0 : 0.0)) <= tol))
            return 0;
    double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                 R[2] * (R[3] * R[7] - R[4] * R[6]);
    return fabs(det - 1.0) <= tol;
}

static inline int fz_all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* A sample as any tracker driver hands it on: a known form, finite
** numbers, a sensor index the counters announce. */
static inline void fz_check_tracker_sample(const struct skc_sample *s,
                                           const struct skc_driver_stats *st)
{
    FZ_CHECK(s->form == SKC_ROT_QUAT || s->form == SKC_ROT_MATRIX);
    FZ_CHECK(fz_all_finite(s->t_m, 3));
    if (s->form == SKC_ROT_QUAT)
        FZ_CHECK(fz_all_finite(s->q, 4));
    else
        FZ_CHECK(fz_all_finite(s->R, 9));
    FZ_CHECK(s->sensor < st->sensors);
    FZ_CHECK(s->sensor < SKC_MAX_SENSORS);
    FZ_CHECK(isnan(s->time_s) || (isfinite(s->time_s) && s->time_s >= 0.0));
}

/* Counters every driver keeps consistent. */
static inline void fz_check_stats(const struct skc_driver_stats *st, uint64_t fed,
                                  uint64_t delivered)
{
    FZ_CHECK(st->bytes == fed);
    FZ_CHECK(st->records == delivered);
    FZ_CHECK(st->skipped <= st->bytes);
    FZ_CHECK(st->bad_records <= st->bytes);
    FZ_CHECK(st->flagged <= st->records);
    FZ_CHECK(st->records <= st->bytes);
    FZ_CHECK(st->sensors <= SKC_MAX_SENSORS);
    FZ_CHECK(isfinite(st->rate_hz) && st->rate_hz >= 0.0);
    FZ_CHECK(isfinite(st->scale_in) && st->scale_in >= 0.0);
}

/* The host's start-up dialogue with replies from the input: before each
** step's reply one length byte L, then min(L, wanted) reply bytes (a shorter
** reply is a timeout, as skelcald passes it on). At most 256 steps, as
** skelcald. Returns the final step. */
static inline enum skc_step fz_dialogue(struct skc_parser *p, struct fz *z)
{
    uint8_t reply[512];
    size_t reply_len = 0;
    for (int step = 0; step < 256; step++) {
        struct skc_cmd cmd;
        memset(&cmd, 0xA5, sizeof cmd); /* the driver must set every field */
        enum skc_step st = skc_parser_start(p, reply, reply_len, &cmd);
        FZ_CHECK(st == SKC_STEP_SEND || st == SKC_STEP_STREAMING || st == SKC_STEP_FAIL);
        if (st == SKC_STEP_FAIL) {
            const char *e = skc_parser_error(p);
            if (fz_verbose())
                fprintf(stderr, "fuzz: start-up failed at step %d: %s\n", step, e ? e : "?");
            FZ_CHECK(e != NULL && e[0] != '\0' && fz_str_ok(e, 160));
            /* a failed start stays failed */
            FZ_CHECK(skc_parser_start(p, reply, reply_len, &cmd) == SKC_STEP_FAIL);
            return st;
        }
        if (st == SKC_STEP_STREAMING)
            return st;
        FZ_CHECK(cmd.out_len <= sizeof cmd.out);
        FZ_CHECK(cmd.flush_input == 0 || cmd.flush_input == 1);
        FZ_CHECK(cmd.wait_ms <= 10000);
        FZ_CHECK(cmd.reply_len <= sizeof reply);
        size_t want = cmd.reply_len, got = 0;
        reply_len = 0;
        if (want) {
            size_t len = fz_u8(z);
            const uint8_t *b = fz_bytes(z, len < want ? len : want, &got);
            memcpy(reply, b, got);
            reply_len = got;
        }
    }
    return SKC_STEP_SEND;
}

/* Feed the rest of the input to a tracker parser one byte at a time, checking
** the counters after every byte and every sample delivered (plus check(),
** the driver's own checks, when given). rec_len: the record length; exact:
** every byte fed is in a delivered record, counted as skipped or still
** buffered (less than one record), so
**     0 <= bytes - records * rec_len - skipped < rec_len;
** else only records * rec_len + skipped <= bytes (rec_len a lower bound). */
typedef void (*fz_sample_fn)(const struct skc_parser *p, const struct skc_sample *s);

static inline void fz_feed_tracker(struct skc_parser *p, struct fz *z, size_t rec_len,
                                   int exact, fz_sample_fn check)
{
    uint64_t fed = 0, delivered = 0;
    struct skc_driver_stats st;
    skc_parser_stats(p, &st);
    FZ_CHECK(st.bytes == 0 && st.records == 0);
    struct skc_sample s;
    memset(&s, 0x5A, sizeof s); /* garbage a sample delivered must overwrite */
    while (z->n) {
        enum skc_feed r = skc_parser_feed(p, fz_u8(z), &s);
        fed++;
        FZ_CHECK(r == SKC_FEED_NONE || r == SKC_FEED_SAMPLE);
        if (r == SKC_FEED_SAMPLE)
            delivered++;
        skc_parser_stats(p, &st);
        fz_check_stats(&st, fed, delivered);
        uint64_t used = st.records * rec_len + st.skipped;
        FZ_CHECK(used <= st.bytes);
        if (exact)
            FZ_CHECK(st.bytes - used < rec_len);
        if (r == SKC_FEED_SAMPLE) {
            fz_check_tracker_sample(&s, &st);
            if (check)
                check(p, &s);
            memset(&s, 0x5A, sizeof s);
        }
    }
    FZ_CHECK(fz_str_ok(skc_parser_error(p), 160));
    if (fz_verbose())
        fprintf(stderr, "fuzz: %s: %llu bytes, %llu records, %llu bad, %llu skipped, %u sensors%s%s\n",
                p->drv->name, (unsigned long long)st.bytes, (unsigned long long)st.records,
                (unsigned long long)st.bad_records, (unsigned long long)st.skipped, st.sensors,
                skc_parser_error(p) ? "; error: " : "",
                skc_parser_error(p) ? skc_parser_error(p) : "");
}

#endif
