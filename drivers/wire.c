/*
** wire.c: what the tracker drivers share (wire.h).
*/
#include "wire.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

_Static_assert(sizeof(float) == 4, "binary32 on the wire");

unsigned skc_wire_u16(const uint8_t *p)
{
    return (unsigned)p[0] | (unsigned)p[1] << 8;
}

uint32_t skc_wire_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

double skc_wire_f32(const uint8_t *p)
{
    uint32_t u = skc_wire_u32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return (double)f;
}

void skc_wire_put_u16(uint8_t *p, unsigned v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
}

void skc_wire_hemisphere(const double t[3], const double zen[3], double out[3])
{
    double d = t[0] * zen[0] + t[1] * zen[1] + t[2] * zen[2];
    for (int i = 0; i < 3; i++)
        out[i] = d < 0 ? -t[i] : t[i];
}

void skc_wire_put_u32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

void skc_wire_put_f32(uint8_t *p, double v)
{
    float f = (float)v;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    skc_wire_put_u32(p, u);
}

void skc_cmd_begin(struct skc_cmd *c, unsigned wait_ms, size_t reply_len)
{
    memset(c, 0, sizeof *c);
    c->wait_ms = wait_ms;
    c->reply_len = reply_len;
    c->flush_input = 1;
}

void skc_cmd_put(struct skc_cmd *c, uint8_t b)
{
    if (c->out_len < sizeof c->out)
        c->out[c->out_len++] = b;
}

void skc_cmd_text(struct skc_cmd *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf((char *)c->out, sizeof c->out, fmt, ap);
    va_end(ap);
    c->out_len = n < 0 ? 0 : (size_t)n < sizeof c->out ? (size_t)n : sizeof c->out - 1;
}

void skc_wire_error(char *err, size_t cap, const char *fmt, ...)
{
    if (err[0])
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, cap, fmt, ap);
    va_end(ap);
}

void skc_wire_resync(uint8_t *buf, uint16_t *len, skc_wire_header_fn ok, const void *ctx,
                     uint64_t *skipped)
{
    size_t p = 1;
    while (p < *len && !ok(ctx, buf + p, *len - p))
        p++;
    *skipped += p;
    memmove(buf, buf + p, *len - p);
    *len = (uint16_t)(*len - p);
}

int skc_wire_push(uint8_t *buf, uint16_t *len, uint8_t b, size_t head, size_t rec_len,
                  skc_wire_header_fn ok, const void *ctx, uint64_t *skipped)
{
    buf[(*len)++] = b;
    if (*len <= head && !ok(ctx, buf, *len)) {
        skc_wire_resync(buf, len, ok, ctx, skipped); /* this byte may itself start one */
        return 0;
    }
    return *len >= rec_len;
}

int skc_wire_parse_ints(const char *p, int *v, int cap)
{
    int n = 0;
    while (*p) {
        int sign = 1, x = 0, digits = 0;
        if (*p == '-' || *p == '+')
            sign = *p++ == '-' ? -1 : 1;
        for (; *p >= '0' && *p <= '9' && x < 100000; p++, digits++)
            x = x * 10 + (*p - '0');
        if (*p == '.') /* "1.0": a float where an integer is meant */
            for (p++; *p >= '0' && *p <= '9'; p++)
                ;
        if (!digits || n == cap)
            return -1;
        v[n++] = sign * x;
        if (*p == ',')
            p++;
        else if (*p)
            return -1;
    }
    return n;
}
