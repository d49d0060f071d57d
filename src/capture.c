/* capture.c: the .meta file beside a raw capture (include/skelcal/capture.h). */
#include "skelcal/capture.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

skc_status skc_capture_meta_write(FILE *f, const struct skc_capture_meta *m)
{
    fprintf(f, "# skelcal capture v1: the tracker's bytes as read from the port\n");
    /* numbers to full precision: a replay decodes and stamps frames with
    ** exactly what the live pass used (%g kept 6 digits: 100.0016 Hz became
    ** 100.002 and the take's times drifted) */
    fprintf(f, "tracker=%s\nsensors=%s\nscale_in=%.17g\nrate_hz=%.17g\nstarted=%s\nport=%s\n",
            m->tracker, m->sensors, m->scale_in, m->rate_hz, m->started, m->port);
    int n = 0;
    while (n < SKC_MAX_SENSORS && m->fob_address[n])
        n++;
    for (int i = 0; i < n; i++)
        fprintf(f, "%s%u%s", i ? "," : "fob_addresses=", m->fob_address[i], i + 1 < n ? "" : "\n");
    for (int i = 0; i < m->n_restarts && i < SKC_CAPTURE_RESTARTS; i++)
        fprintf(f, "%s%llu%s", i ? "," : "restarts=", (unsigned long long)m->restart[i],
                i + 1 < m->n_restarts ? "" : "\n");
    int counted = 0; /* the line only where a gap was counted: none reads as 0s */
    for (int i = 0; i < m->n_restarts && i < SKC_CAPTURE_RESTARTS; i++)
        counted |= m->gap_frames[i] != 0;
    for (int i = 0; counted && i < m->n_restarts && i < SKC_CAPTURE_RESTARTS; i++)
        fprintf(f, "%s%llu%s", i ? "," : "gap_frames=", (unsigned long long)m->gap_frames[i],
                i + 1 < m->n_restarts ? "" : "\n");
    return ferror(f) ? SKC_ERR_IO : SKC_OK;
}

static void copy(char *dst, size_t cap, const char *src, size_t n)
{
    if (n >= cap)
        n = cap - 1;
    memcpy(dst, src, n);
    dst[n] = '\0';
}

static int number(const char *s, size_t n, double *out)
{
    char buf[64], *end;
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, s, n);
    buf[n] = '\0';
    *out = strtod(buf, &end);
    return *end == '\0' && isfinite(*out) && *out >= 0.0;
}

int skc_capture_addresses(const char *s, size_t n, uint8_t out[SKC_MAX_SENSORS])
{
    int k = 0;
    size_t i = 0;
    while (i < n) {
        unsigned v = 0;
        size_t start = i;
        while (i < n && s[i] >= '0' && s[i] <= '9' && v <= 255)
            v = v * 10u + (unsigned)(s[i++] - '0');
        if (i == start || v < 1 || v > 255 || k >= SKC_MAX_SENSORS || (i < n && s[i] != ','))
            return 0;
        out[k++] = (uint8_t)v;
        if (i < n && ++i == n)
            return 0; /* a trailing comma */
    }
    return k;
}

/* "0,4096": numbers into out[0..], *count of them, ascending if asked; 0 if
** malformed. */
static int u64_list(const char *s, size_t n, uint64_t *out, int *count, int ascending)
{
    size_t i = 0;
    *count = 0;
    while (i < n) {
        uint64_t v = 0;
        size_t start = i;
        while (i < n && s[i] >= '0' && s[i] <= '9' && v < UINT64_MAX / 10 - 9)
            v = v * 10u + (uint64_t)(s[i++] - '0');
        if (i == start || *count >= SKC_CAPTURE_RESTARTS || (i < n && s[i] != ',') ||
            (ascending && *count && v < out[*count - 1]))
            return 0;
        out[(*count)++] = v;
        if (i < n && ++i == n)
            return 0; /* a trailing comma */
    }
    return 1;
}

skc_status skc_capture_meta_parse(const char *text, size_t len, struct skc_capture_meta *m)
{
    memset(m, 0, sizeof *m);
    int n_gaps = 0;
    size_t pos = 0;
    while (pos < len) {
        size_t end = pos;
        while (end < len && text[end] != '\n')
            end++;
        const char *line = text + pos;
        size_t n = end - pos;
        pos = end + 1;
        while (n && (line[n - 1] == '\r' || line[n - 1] == ' '))
            n--;
        if (n == 0 || line[0] == '#')
            continue;
        const char *eq = memchr(line, '=', n);
        if (!eq)
            return SKC_ERR_PROTO;
        size_t kl = (size_t)(eq - line), vl = n - kl - 1;
        const char *v = eq + 1;
        if (kl == 7 && !memcmp(line, "tracker", 7))
            copy(m->tracker, sizeof m->tracker, v, vl);
        else if (kl == 7 && !memcmp(line, "sensors", 7))
            copy(m->sensors, sizeof m->sensors, v, vl);
        else if (kl == 7 && !memcmp(line, "started", 7))
            copy(m->started, sizeof m->started, v, vl);
        else if (kl == 4 && !memcmp(line, "port", 4))
            copy(m->port, sizeof m->port, v, vl);
        else if (kl == 8 && !memcmp(line, "scale_in", 8)) {
            if (!number(v, vl, &m->scale_in))
                return SKC_ERR_PROTO;
        } else if (kl == 7 && !memcmp(line, "rate_hz", 7)) {
            if (!number(v, vl, &m->rate_hz))
                return SKC_ERR_PROTO;
        } else if (kl == 13 && !memcmp(line, "fob_addresses", 13)) {
            memset(m->fob_address, 0, sizeof m->fob_address);
            if (!skc_capture_addresses(v, vl, m->fob_address))
                return SKC_ERR_PROTO;
        } else if (kl == 8 && !memcmp(line, "restarts", 8)) {
            if (!u64_list(v, vl, m->restart, &m->n_restarts, 1))
                return SKC_ERR_PROTO;
        } else if (kl == 10 && !memcmp(line, "gap_frames", 10)) {
            if (!u64_list(v, vl, m->gap_frames, &n_gaps, 0))
                return SKC_ERR_PROTO;
        }
    }
    /* one count per restart, or none (0 each: a capture written before) */
    if (n_gaps && n_gaps != m->n_restarts)
        return SKC_ERR_PROTO;
    return m->tracker[0] ? SKC_OK : SKC_ERR_PROTO;
}
