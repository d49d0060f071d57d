/*
** skelcal/csv.h: pose CSV v1 reader (docs: docs/formats.md), byte at a time like
** the tracker drivers; it never touches a file.
**
**   # comment lines anywhere
**   time,sensor,x,y,z,qw,qx,qy,qz          the header, exactly, first
**   0.000000,pelvis,0.5593,0.5928,0.9835,1,0,0,0
**
** Sensor names get indices 0, 1, ... in order of first appearance
** (skc_csv_name). A bad row is counted and skipped, never fatal; the first
** error is kept with its line number. A missing or wrong header is fatal:
** nothing after it is read.
*/
#ifndef SKELCAL_CSV_H
#define SKELCAL_CSV_H

#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/driver.h"
#include "skelcal/sample.h"

#ifndef SKC_CSV_LINE_MAX
#define SKC_CSV_LINE_MAX 512
#endif

/* Slots of the sensor-name table: a power of two, at least twice
** SKC_MAX_SENSORS (at most 64), and index + 1 must fit a byte. */
#define SKC_CSV_SLOTS 128

struct skc_csv {
    char line[SKC_CSV_LINE_MAX];
    uint64_t bytes;        /* bytes fed through the driver table */
    unsigned len;
    int overflow;          /* this line is longer than SKC_CSV_LINE_MAX */
    int nul;               /* this line has a NUL byte */
    uint64_t lineno;       /* lines seen */
    int have_header;
    int fatal;             /* the header was wrong: the rest is ignored */
    int n_names;
    char names[SKC_MAX_SENSORS][SKC_NAME_MAX];
    unsigned char name_len[SKC_MAX_SENSORS];
    /* name -> index: the one after the last row's first (rows come in the
    ** same order frame after frame), then an open-addressing hash table of
    ** index + 1 (0: empty), at most half full */
    int guess;
    unsigned char slot[SKC_CSV_SLOTS];
    uint64_t rows;         /* good rows delivered */
    uint64_t bad_rows;     /* rows refused */
    char error[160];       /* first error, "line N: ..."; empty if none */
};

/* The reader as the driver table's "csv" row (host side only). */
extern const struct skc_driver skc_driver_csv;

void skc_csv_init(struct skc_csv *p);

/* Feed one byte; SKC_FEED_SAMPLE when it completed a good row (*out). */
enum skc_feed skc_csv_feed(struct skc_csv *p, uint8_t byte, struct skc_sample *out);

/* End of input: a last line without a newline. */
enum skc_feed skc_csv_finish(struct skc_csv *p, struct skc_sample *out);

/* One field as a number, the whole of s: 1 and *out exactly what strtod
** gives (the C locale), 0 when strtod would not use every character or s is
** empty. Plain decimals are read without strtod, several times faster. */
int skc_csv_number(const char *s, double *out);

/* Name of sensor index i, or NULL. */
const char *skc_csv_name(const struct skc_csv *p, unsigned i);

#endif
