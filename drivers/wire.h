/*
** wire.h: what the tracker drivers (fob.c, fastrak.c, liberty.c) share, so
** each file keeps only its tracker: units, little-endian numbers, building a
** start-up command, the first error message, and the framing of fixed-length
** records behind a header that can be checked byte by byte (Fastrak,
** Liberty; the Flock of Birds frames by its phasing bit instead).
*/
#ifndef SKELCAL_DRIVERS_WIRE_H
#define SKELCAL_DRIVERS_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "skelcal/driver.h"

#if defined(__GNUC__) || defined(__clang__)
#define PRINTF_LIKE(f, a) __attribute__((format(printf, f, a)))
#else
#define PRINTF_LIKE(f, a)
#endif

#define INCH_M 0.0254 /* metres per inch */
#define CM_M 0.01     /* metres per centimetre */

/* Little-endian words and IEEE-754 binary32 as the trackers send them. */
unsigned skc_wire_u16(const uint8_t *p);
uint32_t skc_wire_u32(const uint8_t *p);
double skc_wire_f32(const uint8_t *p);
void skc_wire_put_u16(uint8_t *p, unsigned v);
void skc_wire_put_u32(uint8_t *p, uint32_t v);
void skc_wire_put_f32(uint8_t *p, double v);

/* The position an emulated magnetic tracker reports for a sensor at t: the
** field of t and of -t is the same, so the tracker gives the one in the
** hemisphere whose zenith (pole) vector is zen; a sensor beyond the boundary
** plane comes out mirrored through the transmitter, its orientation
** unchanged (protocols.md 1.7, 2.1, 3.1). On the plane t stays as it is. */
void skc_wire_hemisphere(const double t[3], const double zen[3], double out[3]);

/* A command: skc_cmd_begin empties c (input flushed before it is sent, then
** wait_ms and reply_len as skc_parser_start documents); skc_cmd_put appends
** a byte, skc_cmd_text replaces the bytes with formatted text (cut at the
** buffer's end; a caller that cannot accept a cut checks the length). */
void skc_cmd_begin(struct skc_cmd *c, unsigned wait_ms, size_t reply_len);
void skc_cmd_put(struct skc_cmd *c, uint8_t b);
PRINTF_LIKE(2, 3) void skc_cmd_text(struct skc_cmd *c, const char *fmt, ...);

/* Into err[cap], unless an error is there already: the first one wins (it is
** the cause; what follows from it is noise). */
PRINTF_LIKE(3, 4) void skc_wire_error(char *err, size_t cap, const char *fmt, ...);

/* Fixed-length records. ok(ctx, b, n) says whether b[0..n) can start a record
** (it looks at no more than head bytes). skc_wire_push appends byte b to
** buf[*len] (rec_len <= the buffer's size); while the header is incomplete a
** byte that cannot continue it drops bytes, counted in *skipped, up to the
** next place one can start. 1 when buf holds rec_len bytes: the caller
** decodes them and sets *len = 0, or on a bad record calls skc_wire_resync,
** which drops its first byte and looks for a header in the rest. */
typedef int (*skc_wire_header_fn)(const void *ctx, const uint8_t *b, size_t n);
int skc_wire_push(uint8_t *buf, uint16_t *len, uint8_t b, size_t head, size_t rec_len,
                  skc_wire_header_fn ok, const void *ctx, uint64_t *skipped);
void skc_wire_resync(uint8_t *buf, uint16_t *len, skc_wire_header_fn ok, const void *ctx,
                     uint64_t *skipped);

/* Comma-separated integers ("1,-2,3"; "1.0" read as 1) from p into v, at
** most cap: their count, or -1 (no digits, too many, or another byte). */
int skc_wire_parse_ints(const char *p, int *v, int cap);

#endif
