/*
** fuzz_csv.c: the pose CSV v1 reader (drivers/csv.c): skc_csv_feed on every
** byte of the input, then skc_csv_finish.
**
** Checks: rows == samples delivered; every sample a quaternion sample whose
** sensor index has a name (non-empty, shorter than SKC_NAME_MAX, no space or
** comma); names unique; at most SKC_MAX_SENSORS of them; good and bad rows
** together never more than the lines read; a fatal header delivers nothing
** and is counted; the first error NUL-terminated and set as soon as
** anything was refused; line numbers count newlines. Then the same input
** through the driver table's bulk path (skc_parser_feed_many), in chunks of
** 1 to 64 bytes the input's own bytes choose and as one buffer (its rows
** read where they lie, up to its last byte and never past it): the same
** samples, counters and first error as byte by byte.
*/
#include "fuzz_common.h"

#include "skelcal/csv.h"
#include "skelcal/driver.h"

static struct skc_csv g_csv;
static struct skc_parser g_bulk;
enum { KEEP = 4096 };
static struct skc_sample g_one[KEEP];

/* The bytes again through skc_parser_feed_many, in chunks (whole: each
** call given the rest); the samples, the counters and the error must be
** those of the byte-by-byte run. */
static void check_bulk(const struct skc_csv *p, const uint8_t *data, size_t size, uint64_t n,
                       int whole)
{
    struct skc_parser *q = &g_bulk;
    FZ_CHECK(skc_parser_init(q, "csv", NULL) == SKC_OK);
    uint64_t k = 0;
    struct skc_sample s;
    for (size_t i = 0; i < size;) {
        size_t chunk = whole ? size - i : 1 + (size_t)data[i] % 64;
        if (chunk > size - i)
            chunk = size - i;
        enum skc_feed got;
        size_t used = skc_parser_feed_many(q, data + i, chunk, &s, &got);
        FZ_CHECK(used >= 1 && used <= chunk);
        FZ_CHECK(got == SKC_FEED_SAMPLE || used == chunk);
        if (got == SKC_FEED_SAMPLE) {
            FZ_CHECK(k < n);
            if (k < KEEP)
                FZ_CHECK(memcmp(&s, &g_one[k], sizeof s) == 0);
            k++;
        }
        i += used;
    }
    if (skc_parser_finish(q, &s) == SKC_FEED_SAMPLE) {
        FZ_CHECK(k < n);
        if (k < KEEP)
            FZ_CHECK(memcmp(&s, &g_one[k], sizeof s) == 0);
        k++;
    }
    FZ_CHECK(k == n);
    struct skc_driver_stats st;
    skc_parser_stats(q, &st);
    FZ_CHECK(st.bytes == size && st.records == p->rows && st.bad_records == p->bad_rows);
    FZ_CHECK(st.sensors == (unsigned)p->n_names);
    const char *e = skc_parser_error(q);
    FZ_CHECK((e != NULL) == (p->error[0] != '\0'));
    FZ_CHECK(!e || strcmp(e, p->error) == 0);
}

static void check_sample(const struct skc_csv *p, const struct skc_sample *s)
{
    FZ_CHECK(s->form == SKC_ROT_QUAT);
    FZ_CHECK(s->sensor < (unsigned)p->n_names);
    const char *name = skc_csv_name(p, s->sensor);
    FZ_CHECK(name != NULL);
    size_t len = strnlen(name, SKC_NAME_MAX);
    FZ_CHECK(len > 0 && len < SKC_NAME_MAX);
    FZ_CHECK(strchr(name, ' ') == NULL && strchr(name, ',') == NULL);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct skc_csv *p = &g_csv;
    skc_csv_init(p);
    uint64_t delivered = 0, newlines = 0;
    struct skc_sample s;
    for (size_t i = 0; i < size; i++) {
        enum skc_feed r = skc_csv_feed(p, data[i], &s);
        FZ_CHECK(r == SKC_FEED_NONE || r == SKC_FEED_SAMPLE);
        newlines += data[i] == '\n';
        if (r == SKC_FEED_SAMPLE) {
            if (delivered < KEEP)
                g_one[delivered] = s;
            delivered++;
            check_sample(p, &s);
        }
        FZ_CHECK(p->len < sizeof p->line);
        FZ_CHECK(p->fatal || p->lineno == newlines);
    }
    enum skc_feed r = skc_csv_finish(p, &s);
    FZ_CHECK(r == SKC_FEED_NONE || r == SKC_FEED_SAMPLE);
    if (r == SKC_FEED_SAMPLE) {
        if (delivered < KEEP)
            g_one[delivered] = s;
        delivered++;
        check_sample(p, &s);
    }
    FZ_CHECK(p->rows == delivered);
    check_bulk(p, data, size, delivered, 0);
    check_bulk(p, data, size, delivered, 1);
    FZ_CHECK(p->lineno <= newlines + 1);
    FZ_CHECK(p->rows + p->bad_rows <= p->lineno);
    FZ_CHECK(p->n_names >= 0 && p->n_names <= SKC_MAX_SENSORS);
    FZ_CHECK(memchr(p->error, '\0', sizeof p->error) != NULL);
    FZ_CHECK((p->bad_rows > 0) == (p->error[0] != '\0'));
    if (p->fatal) {
        FZ_CHECK(p->rows == 0 && p->bad_rows >= 1 && !p->have_header);
        /* nothing after a fatal header is read */
        FZ_CHECK(skc_csv_feed(p, '\n', &s) == SKC_FEED_NONE);
        FZ_CHECK(skc_csv_finish(p, &s) == SKC_FEED_NONE);
    }
    for (int i = 0; i < p->n_names; i++) {
        const char *a = skc_csv_name(p, (unsigned)i);
        FZ_CHECK(a && memchr(a, '\0', SKC_NAME_MAX));
        for (int j = 0; j < i; j++)
            FZ_CHECK(strcmp(a, skc_csv_name(p, (unsigned)j)) != 0);
    }
    FZ_CHECK(skc_csv_name(p, (unsigned)p->n_names) == NULL);
    return 0;
}
