/*
** fuzz_logfmt.c: the status-line reader (src/logfmt.c) and the console's
** model (tools/console/model.c) on any bytes. The whole input is parsed as
** one line; then it is split at newlines and fed to the console's model,
** which is laid out at 80x24.
**
** Checks: the status is one of the enum's; at most SKC_LOGFMT_PAIRS pairs;
** every key non-empty with no space, '=', quote, backslash or control
** character, every value without control characters; a line that read OK
** reads the same after the writer (src/console.c) writes its pairs again;
** the layout fits 80x24 and every row is NUL-terminated within 80 columns.
*/
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "console/model.h"
#include "fuzz_common.h"
#include "skelcal/console.h"
#include "skelcal/logfmt.h"

static struct skc_logfmt f, again;
static struct skc_line l;
static struct con_model m;
static struct con_screen s;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    enum skc_logfmt_status st = skc_logfmt_parse(&f, (const char *)data, size);
    FZ_CHECK(st >= SKC_LOGFMT_OK && st <= SKC_LOGFMT_PAIRS_FULL);
    FZ_CHECK(f.n >= 0 && f.n <= SKC_LOGFMT_PAIRS);
    for (int k = 0; k < f.n; k++) {
        FZ_CHECK(f.key[k][0] != '\0');
        for (const char *c = f.key[k]; *c; c++)
            FZ_CHECK((unsigned char)*c > 0x20 && *c != 0x7f && *c != '=' && *c != '"' &&
                     *c != '\\');
        for (const char *c = f.val[k]; *c; c++)
            FZ_CHECK((unsigned char)*c >= 0x20 && *c != 0x7f);
    }
    if (st == SKC_LOGFMT_OK) {
        /* written again by the writer, read again: the same pairs */
        skc_line_begin(&l, 0, "x");
        l.len = 0; /* no ts and event of its own: only the pairs read */
        l.buf[0] = '\0';
        for (int k = 0; k < f.n; k++)
            skc_line_str(&l, f.key[k], f.val[k]);
        const char *line = skc_line_end(&l);
        if (!l.truncated) {
            FZ_CHECK(skc_logfmt_parse(&again, line, strlen(line)) == SKC_LOGFMT_OK);
            FZ_CHECK(again.n == f.n);
            for (int k = 0; k < f.n; k++) {
                FZ_CHECK(strcmp(again.key[k], f.key[k]) == 0);
                FZ_CHECK(strcmp(again.val[k], f.val[k]) == 0);
            }
        }
    }
    con_model_init(&m, "fuzz");
    size_t start = 0;
    for (size_t i = 0; i <= size; i++)
        if (i == size || data[i] == '\n') {
            con_model_line(&m, (const char *)data + start, i - start);
            if (i < size && data[i] == '\n' && (i & 7) == 0)
                con_model_ack(&m);
            start = i + 1;
        }
    FZ_CHECK(m.n_nodes <= CON_NODES && m.n_alerts <= CON_ALERTS && m.n_log <= CON_LOG);
    con_render(&m, 80, 24, &s);
    FZ_CHECK(s.n <= 24);
    for (int i = 0; i < s.n; i++)
        FZ_CHECK(strnlen(s.row[i].text, sizeof s.row[i].text) <= 80);
    con_render(&m, 80, 0, &s);
    FZ_CHECK(s.n <= CON_ROWS_MAX);
    return 0;
}
