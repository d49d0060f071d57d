/* console/model.c: the console's model and layout (console/model.h). */
#include "console/model.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "skelcal/logfmt.h"

static void copy(char *dst, size_t cap, const char *src)
{
    snprintf(dst, cap, "%s", src ? src : "");
}

void con_model_init(struct con_model *m, const char *source)
{
    memset(m, 0, sizeof *m);
    copy(m->source, sizeof m->source, source);
    copy(m->device, sizeof m->device, "?");
}

static struct con_node *node(struct con_model *m, const char *name)
{
    if (!name || !*name || strcmp(name, "-") == 0)
        return NULL;
    for (int i = 0; i < m->n_nodes; i++)
        if (strcmp(m->node[i].name, name) == 0)
            return &m->node[i];
    if (m->n_nodes == CON_NODES) {
        m->nodes_missed++;
        return NULL;
    }
    struct con_node *n = &m->node[m->n_nodes++];
    memset(n, 0, sizeof *n);
    copy(n->name, sizeof n->name, name);
    n->rms_mm = n->sigma_mm = n->progress = (double)NAN;
    n->fit_rms_mm = n->fit_max_mm = n->fit_worst_s = n->fit_shift_mm = n->fit_tol_mm = (double)NAN;
    return n;
}

/* A joint line's body and its parent; the parent becomes a node too, so a
** root shows even though no joint is named after it. */
static struct con_node *joint(struct con_model *m, const struct skc_logfmt *f)
{
    const char *p = skc_logfmt_get(f, "parent");
    struct con_node *n = node(m, skc_logfmt_get(f, "joint"));
    if (!n)
        return NULL;
    if (p) {
        copy(n->parent, sizeof n->parent, strcmp(p, "-") == 0 ? "" : p);
        node(m, p);
    }
    return n;
}

static void num(const struct skc_logfmt *f, const char *key, double *v)
{
    skc_logfmt_num(f, key, v);
}

static void llnum(const struct skc_logfmt *f, const char *key, long long *v)
{
    double x;
    /* a count beyond what a long long holds is not one: left as it was
    ** (the cast would be undefined) */
    if (skc_logfmt_num(f, key, &x) && isfinite(x) && x > -9.2e18 && x < 9.2e18)
        *v = (long long)x;
}

static void str(const struct skc_logfmt *f, const char *key, char *dst, size_t cap)
{
    const char *s = skc_logfmt_get(f, key);
    if (s)
        copy(dst, cap, s);
}

static void fit(struct con_node *n, const struct skc_logfmt *f)
{
    str(f, "type", n->type, sizeof n->type);
    if (strcmp(n->type, "undetermined") == 0) {
        n->rms_mm = n->sigma_mm = (double)NAN;
        n->progress = 0.0;
    }
    num(f, "rms_mm", &n->rms_mm);
    num(f, "sigma_mm", &n->sigma_mm);
    n->has_axis = strcmp(n->type, "hinge") == 0 && skc_logfmt_vec(f, "axis_child", n->axis);
}

static void alert(struct con_model *m, const char *kind, const char *sensor, const char *text)
{
    if (m->n_alerts == CON_ALERTS) {
        m->alerts_missed++;
        return;
    }
    struct con_alert *a = &m->alert[m->n_alerts++];
    copy(a->kind, sizeof a->kind, kind);
    copy(a->sensor, sizeof a->sensor, sensor);
    copy(a->text, sizeof a->text, text);
}

/* A slip dated back at the end (slip_located): its alert (the sensor's, at
** the time it was seen), while still shown, gives the onset and keeps that
** time. */
static void slip_located(struct con_model *m, const struct skc_logfmt *f)
{
    const char *sensor = skc_logfmt_get(f, "sensor"), *t = skc_logfmt_get(f, "time_s"),
               *was = skc_logfmt_get(f, "was_s");
    if (!sensor || !t || !was)
        return;
    char at[48], text[CON_TEXT];
    snprintf(at, sizeof at, " at %s s,", was);
    for (int k = 0; k < m->n_alerts; k++) {
        struct con_alert *a = &m->alert[k];
        const char *p = strstr(a->text, at);
        if (strcmp(a->kind, "SLIP") != 0 || strcmp(a->sensor, sensor) != 0 || !p)
            continue;
        snprintf(text, sizeof text, "%.*s at %s s (seen %s s),%s", (int)(p - a->text), a->text, t,
                 was, p + strlen(at));
        copy(a->text, sizeof a->text, text);
        return;
    }
}

int con_model_ack(struct con_model *m)
{
    if (m->n_alerts == 0)
        return 0;
    memmove(&m->alert[0], &m->alert[1], (size_t)(m->n_alerts - 1) * sizeof m->alert[0]);
    m->n_alerts--;
    return 1;
}

/* The time of day of a line's ts (ISO 8601 UTC). */
static const char *clock_of(const char *ts)
{
    return ts && strlen(ts) >= 19 ? ts + 11 : "--:--:--";
}

/* The log entry: the time of day, the event, then its pairs as written. */
static void log_event(struct con_model *m, const struct skc_logfmt *f, const char *event)
{
    char *out = m->log[m->log_next];
    const char *ts = skc_logfmt_get(f, "ts");
    size_t off = 0;
    int w = snprintf(out, CON_TEXT, "%.8s %s", clock_of(ts), event);
    off = w < 0 ? 0 : (size_t)w;
    for (int k = 0; k < f->n && off < CON_TEXT; k++) {
        if (strcmp(f->key[k], "ts") == 0 || strcmp(f->key[k], "event") == 0)
            continue;
        const char *q = strchr(f->val[k], ' ') || !*f->val[k] ? "\"" : "";
        w = snprintf(out + off, CON_TEXT - off, " %s=%s%s%s", f->key[k], q, f->val[k], q);
        off += w < 0 ? 0 : (size_t)w;
    }
    m->log_next = (m->log_next + 1) % CON_LOG;
    if (m->n_log < CON_LOG)
        m->n_log++;
}

int con_model_line(struct con_model *m, const char *line, size_t len)
{
    static struct skc_logfmt f;
    m->lines++;
    const char *ev;
    if (skc_logfmt_parse(&f, line, len) != SKC_LOGFMT_OK || !(ev = skc_logfmt_get(&f, "event")) ||
        !*ev) {
        m->ignored++;
        return 0;
    }
    char text[CON_TEXT];
    struct con_node *n;
    const char *sensor = skc_logfmt_get(&f, "sensor");
    if (strcmp(ev, "started") == 0 && (m->have_summary || m->n_nodes || m->n_alerts || m->n_log)) {
        /* a daemon started again: a new take, nothing of the last one holds */
        char source[sizeof m->source], link[sizeof m->link];
        unsigned long lines = m->lines, ignored = m->ignored;
        memcpy(source, m->source, sizeof source);
        memcpy(link, m->link, sizeof link);
        con_model_init(m, source);
        memcpy(m->link, link, sizeof link);
        m->lines = lines;
        m->ignored = ignored;
    }
    if (strcmp(ev, "summary") == 0) {
        m->have_summary = 1;
        num(&f, "elapsed_s", &m->elapsed_s);
        num(&f, "rate_hz", &m->rate_hz);
        llnum(&f, "frames", &m->frames);
        llnum(&f, "bad_records", &m->bad_records);
        llnum(&f, "bad_bytes", &m->bad_bytes);
        llnum(&f, "rejected", &m->rejected);
        llnum(&f, "corrected", &m->corrected);
        llnum(&f, "slips", &m->slips);
        if (m->slips > m->slips_told) {
            /* slips before this console connected (or lines it lost) */
            snprintf(text, sizeof text, "%lld slip%s not seen here: see the daemon's log and "
                                        "report",
                     m->slips - m->slips_told, m->slips - m->slips_told > 1 ? "s" : "");
            alert(m, "SLIP", "", text);
            m->slips_told = m->slips;
        }
        str(&f, "joints_solved", m->solved, sizeof m->solved);
        str(&f, "done", m->done, sizeof m->done);
        str(&f, "hierarchy", m->hierarchy, sizeof m->hierarchy);
        str(&f, "device", m->device, sizeof m->device);
        if (!*m->tracker)
            str(&f, "tracker", m->tracker, sizeof m->tracker);
        return 1;
    }
    if (strcmp(ev, "joint_status") == 0) {
        if ((n = joint(m, &f)) != NULL) {
            fit(n, &f);
            str(&f, "state", n->state, sizeof n->state);
            str(&f, "advice", n->advice, sizeof n->advice);
            num(&f, "progress", &n->progress);
        }
        return 1;
    }
    if (strcmp(ev, "joint_fit") == 0) {
        if ((n = joint(m, &f)) != NULL) {
            const char *fits = skc_logfmt_get(&f, "fits");
            n->has_fit = 1;
            n->fits = fits && strcmp(fits, "yes") == 0;
            llnum(&f, "frames", &n->fit_frames);
            num(&f, "rms_mm", &n->fit_rms_mm);
            num(&f, "max_mm", &n->fit_max_mm);
            num(&f, "worst_s", &n->fit_worst_s);
            num(&f, "shift_mm", &n->fit_shift_mm);
            num(&f, "tol_mm", &n->fit_tol_mm);
        }
        return 1;
    }
    if (strcmp(ev, "joint_solved") == 0 || strcmp(ev, "hinge") == 0 ||
        strcmp(ev, "joint_lost") == 0) {
        if ((n = joint(m, &f)) != NULL)
            fit(n, &f);
    } else if (strcmp(ev, "guidance") == 0) {
        if ((n = joint(m, &f)) != NULL) {
            str(&f, "state", n->state, sizeof n->state);
            str(&f, "advice", n->advice, sizeof n->advice);
            num(&f, "sigma_mm", &n->sigma_mm);
            if (strcmp(n->state, "done") == 0)
                n->progress = 1.0;
        }
    } else if (strcmp(ev, "hierarchy") == 0) {
        /* parents=child:parent,... */
        const char *p = skc_logfmt_get(&f, "parents");
        while (p && *p) {
            const char *end = strchr(p, ',');
            size_t len_pair = end ? (size_t)(end - p) : strlen(p);
            char pair[2 * CON_NAME + 2];
            if (len_pair < sizeof pair) {
                memcpy(pair, p, len_pair);
                pair[len_pair] = '\0';
                char *colon = strchr(pair, ':');
                if (colon) {
                    *colon = '\0';
                    struct con_node *c = node(m, pair);
                    if (c)
                        copy(c->parent, sizeof c->parent,
                             strcmp(colon + 1, "-") == 0 ? "" : colon + 1);
                }
            }
            p = end ? end + 1 : NULL;
        }
    } else if (strcmp(ev, "slip") == 0) {
        const char *shift = skc_logfmt_get(&f, "shift_mm"), *t = skc_logfmt_get(&f, "time_s");
        const char *joints = skc_logfmt_get(&f, "joints");
        if (sensor)
            snprintf(text, sizeof text, "%s %s mm at %s s, restarted %s", sensor,
                     shift ? shift : "?", t ? t : "?", joints && *joints ? joints : "nothing");
        else
            snprintf(text, sizeof text, "a slip: %s", skc_logfmt_get(&f, "detail")
                                                          ? skc_logfmt_get(&f, "detail")
                                                          : "no detail");
        alert(m, "SLIP", sensor, text);
        m->slips_told++;
    } else if (strcmp(ev, "slip_located") == 0) {
        slip_located(m, &f);
    } else if (strcmp(ev, "sensor_moved") == 0) {
        /* the sensor no longer sits where the skeleton has it: kept until
        ** acknowledged, a new take clears it */
        const char *shift = skc_logfmt_get(&f, "shift_mm"), *seen = skc_logfmt_get(&f, "seen");
        const char *v = skc_logfmt_get(&f, "shift_sensor_mm"), *ts = skc_logfmt_get(&f, "ts");
        const char *advice = skc_logfmt_get(&f, "advice");
        char how[48];
        if (seen && strcmp(seen, "persistently") == 0)
            snprintf(how, sizeof how, "in %d solves in a row", SKC_MOVED_PERSIST);
        else
            copy(how, sizeof how, seen && strcmp(seen, "at_end") == 0 ? "found at the end"
                                  : seen                               ? seen
                                                                       : "seen");
        snprintf(text, sizeof text, "%s moved %s mm at %.8s (%s; %s mm in its frame): %s",
                 sensor ? sensor : "?", shift ? shift : "?", clock_of(ts), how, v ? v : "?",
                 advice ? advice : "re-estimate its placement");
        alert(m, "MOVED", sensor, text);
    } else if (strcmp(ev, "slip_transient") == 0) {
        const char *advice = skc_logfmt_get(&f, "advice");
        if (advice && strstr(advice, "is loose")) {
            const char *shift = skc_logfmt_get(&f, "shift_mm");
            snprintf(text, sizeof text, "%s moved %s mm and back: re-tape it; its slips "
                                        "restart nothing",
                     sensor ? sensor : "?", shift ? shift : "?");
            alert(m, "LOOSE", sensor, text);
        }
    } else if (strcmp(ev, "started") == 0 || strcmp(ev, "device_up") == 0 ||
               strcmp(ev, "device_back") == 0) {
        str(&f, "port", m->port, sizeof m->port);
        str(&f, "tracker", m->tracker, sizeof m->tracker);
        if (strcmp(ev, "started") != 0)
            copy(m->device, sizeof m->device, "up");
        m->stopped = 0;
    } else if (strcmp(ev, "device_lost") == 0 || strcmp(ev, "giving_up") == 0) {
        const char *why = skc_logfmt_get(&f, "reason"), *port = skc_logfmt_get(&f, "port");
        copy(m->device, sizeof m->device, "down");
        snprintf(text, sizeof text, "%s %s: %s", port ? port : "the port",
                 strcmp(ev, "giving_up") == 0 ? "given up" : "lost", why ? why : "?");
        alert(m, "DEVICE", port, text);
    } else if (strcmp(ev, "stopped") == 0) {
        m->stopped = 1;
        llnum(&f, "exit", &m->exit_code);
        llnum(&f, "frames", &m->frames);
    }
    log_event(m, &f, ev);
    return 1;
}

/* ---- layout --------------------------------------------------------------- */

void con_bar(const struct con_node *j, int width, char *out)
{
    int fill = 0;
    if (strcmp(j->state, "done") == 0)
        fill = width;
    else if (isfinite(j->progress) && j->progress > 0.0)
        fill = (int)floor(fmin(j->progress, 1.0) * width);
    /* full only when done: a bar that looks full must mean it */
    if (fill == width && strcmp(j->state, "done") != 0)
        fill = width - 1;
    for (int k = 0; k < width; k++)
        out[k] = k < fill ? '#' : '.';
    out[width] = '\0';
}

static enum con_color state_color(const struct con_node *j)
{
    if (strcmp(j->state, "done") == 0)
        return CON_DONE;
    if (strcmp(j->state, "weak") == 0 || strcmp(j->state, "one_axis") == 0)
        return CON_WORKING;
    return CON_NEEDS;
}

static struct con_row *add(struct con_screen *s, enum con_color color, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static struct con_row *add(struct con_screen *s, enum con_color color, const char *fmt, ...)
{
    if (s->n == CON_ROWS_MAX)
        return NULL;
    struct con_row *r = &s->row[s->n++];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->text, sizeof r->text, fmt, ap);
    va_end(ap);
    r->text[s->cols] = '\0'; /* cut to the terminal */
    r->color = color;
    return r;
}

static int is_root(const struct con_model *m, const struct con_node *n)
{
    if (!*n->parent)
        return 1;
    for (int i = 0; i < m->n_nodes; i++)
        if (strcmp(m->node[i].name, n->parent) == 0)
            return 0;
    return 1;
}

/* The nodes in tree order (depth first, children in the order first seen),
** with their depth. A cycle (a line that lied) ends where it closes. */
static int tree_order(const struct con_model *m, int order[], int depth[])
{
    int n = 0, seen[CON_NODES] = {0};
    int stack[CON_NODES], sdepth[CON_NODES], top = 0;
    for (int r = 0; r < m->n_nodes; r++) {
        if (!is_root(m, &m->node[r]) || seen[r])
            continue;
        stack[top] = r;
        sdepth[top++] = 0;
        while (top > 0) {
            int i = stack[--top], d = sdepth[top];
            if (seen[i])
                continue;
            seen[i] = 1;
            order[n] = i;
            depth[n++] = d;
            /* push the children in reverse so the first seen comes out first */
            for (int c = m->n_nodes - 1; c >= 0; c--)
                if (!seen[c] && strcmp(m->node[c].parent, m->node[i].name) == 0 &&
                    top < CON_NODES) {
                    stack[top] = c;
                    sdepth[top++] = d + 1;
                }
        }
    }
    /* what no root reaches (a cycle): after the tree, flat */
    for (int i = 0; i < m->n_nodes; i++)
        if (!seen[i]) {
            order[n] = i;
            depth[n++] = 0;
        }
    return n;
}

static void fmt_mm(char *out, size_t cap, double v)
{
    if (isfinite(v))
        snprintf(out, cap, "%6.2f", v);
    else
        snprintf(out, cap, "%6s", "-");
}

/* The advice in the room of a narrow terminal: what to do, without what the
** row already shows (the state by its colour and bar, sigma by its column).
** "needs more motion: rotate about sensor x or y, +-3.0 mm so far" and "only
** one axis so far (about sensor z), rotate about another" both become
** "rotate about sensor x or y". */
static void advice_short(const char *advice, char *out, size_t cap)
{
    static const char more[] = "needs more motion: ", one[] = "only one axis so far (about sensor ",
                      slip[] = "restarted after a slip: ";
    char axis = strncmp(advice, one, sizeof one - 1) == 0 ? advice[sizeof one - 1] : '\0';
    if (axis == 'x' || axis == 'y' || axis == 'z') {
        int a = axis - 'x';
        snprintf(out, cap, "rotate about sensor %c or %c", 'x' + (a + 1) % 3, 'x' + (a + 2) % 3);
        return;
    }
    if (strncmp(advice, more, sizeof more - 1) == 0 && advice[sizeof more - 1])
        advice += sizeof more - 1;
    if (strncmp(advice, slip, sizeof slip - 1) == 0) {
        snprintf(out, cap, "slipped: %s", advice + sizeof slip - 1);
        return;
    }
    const char *cut = strstr(advice, ", +-");
    snprintf(out, cap, "%.*s", cut ? (int)(cut - advice) : (int)strlen(advice), advice);
}

static void joint_row(struct con_screen *s, const struct con_node *j, int depth, int name_w,
                      int bar_w)
{
    char name[CON_COLS_MAX], rms[16], sig[16], bar[64], what[CON_TEXT];
    int indent = 2 * (depth > 6 ? 6 : depth);
    snprintf(name, sizeof name, "%*s%s", indent, "", j->name);
    const char *type = !*j->parent ? "root" : *j->type ? j->type : "-";
    if (strcmp(type, "undetermined") == 0)
        type = "undet";
    if (!*j->parent) {
        add(s, CON_PLAIN, "%-*.*s %-5s", name_w, name_w, name, type);
        return;
    }
    if (j->has_fit) {
        /* through a given skeleton: the fit, flagged when the joint moved
        ** beyond its tolerance */
        char shift[16], tol[16], max[16], worst[16];
        fmt_mm(rms, sizeof rms, j->fit_rms_mm);
        fmt_mm(shift, sizeof shift, j->fit_shift_mm);
        fmt_mm(tol, sizeof tol, j->fit_tol_mm);
        fmt_mm(max, sizeof max, j->fit_max_mm);
        if (isfinite(j->fit_worst_s))
            snprintf(worst, sizeof worst, "%8.3f", j->fit_worst_s);
        else
            snprintf(worst, sizeof worst, "%8s", "-");
        add(s, j->fits ? CON_DONE : CON_NEEDS, "%-*.*s %-6s %s %s %s %s %s %7lld", name_w, name_w,
            name, j->fits ? "fits" : "NO FIT", rms, shift, tol, max, worst, j->fit_frames);
        return;
    }
    fmt_mm(rms, sizeof rms, j->rms_mm);
    fmt_mm(sig, sizeof sig, j->sigma_mm);
    con_bar(j, bar_w, bar);
    const char *advice = strcmp(j->state, "done") == 0 ? "done" : *j->advice ? j->advice : "waiting";
    char brief[sizeof j->advice];
    if (s->cols < 110) {
        advice_short(advice, brief, sizeof brief);
        advice = brief;
    }
    if (j->has_axis)
        snprintf(what, sizeof what, "%s; axis %+.2f %+.2f %+.2f", advice, j->axis[0], j->axis[1],
                 j->axis[2]);
    else
        snprintf(what, sizeof what, "%s", advice);
    add(s, state_color(j), "%-*.*s %-5s %s %s [%s] %s", name_w, name_w, name, type, rms, sig, bar,
        what);
}

/* An alert is "! KIND text", wrapped at a space onto a second row when it is
** wider than the terminal: the sensor and what was restarted both stay. */
static void alert_text(const struct con_alert *a, char *out, size_t cap)
{
    snprintf(out, cap, "! %s %s", a->kind, a->text);
}

static int alert_split(const char *t, int cols)
{
    int len = (int)strlen(t);
    if (len <= cols)
        return len;
    int cut = cols;
    while (cut > cols / 2 && t[cut] != ' ')
        cut--;
    return t[cut] == ' ' ? cut : cols;
}

static int alert_rows(const struct con_alert *a, int cols)
{
    char t[CON_TEXT + 16];
    alert_text(a, t, sizeof t);
    return alert_split(t, cols) < (int)strlen(t) ? 2 : 1;
}

static int alert_draw(struct con_screen *s, const struct con_alert *a, int room)
{
    char t[CON_TEXT + 16];
    alert_text(a, t, sizeof t);
    int cut = alert_split(t, s->cols);
    add(s, CON_ALERT, "%.*s", cut, t);
    if (cut >= (int)strlen(t) || room < 2)
        return 1;
    add(s, CON_ALERT, "    %s", t + cut + (t[cut] == ' '));
    return 2;
}

void con_render(const struct con_model *m, int cols, int rows, struct con_screen *s)
{
    cols = cols < CON_COLS_MIN ? CON_COLS_MIN : cols > CON_COLS_MAX ? CON_COLS_MAX : cols;
    int unlimited = rows <= 0;
    rows = unlimited ? CON_ROWS_MAX : rows < CON_ROWS_MIN ? CON_ROWS_MIN : rows;
    if (rows > CON_ROWS_MAX)
        rows = CON_ROWS_MAX;
    s->cols = cols;
    s->rows = rows;
    s->n = 0;
    int order[CON_NODES], depth[CON_NODES];
    int n = tree_order(m, order, depth);

    /* the take */
    add(s, CON_TITLE, "skelcal-console  %s%s%s  %s  device %s  hierarchy %s%s", m->source,
        *m->link ? " " : "", m->link, *m->tracker ? m->tracker : "?", m->device,
        *m->hierarchy ? m->hierarchy : "given", m->stopped ? "  STOPPED" : "");
    int secs = isfinite(m->elapsed_s) && m->elapsed_s > 0 ? (int)m->elapsed_s : 0;
    add(s, CON_PLAIN, "%02d:%02d:%02d  %.1f Hz  frames %lld  bad %lld rec %lld B  rej %lld  "
                      "done %s  slips %lld",
        secs / 3600, secs / 60 % 60, secs % 60, isfinite(m->rate_hz) ? m->rate_hz : 0.0,
        m->frames, m->bad_records, m->bad_bytes, m->rejected, *m->done ? m->done : "-",
        m->slips);
    /* what to do next: the first joint in tree order not done; through a
    ** skeleton, the joints that no longer fit it */
    const struct con_node *next = NULL;
    int joints = 0, fitted = 0, misfits = 0;
    char misfit[CON_TEXT] = "";
    for (int k = 0; k < n; k++) {
        const struct con_node *j = &m->node[order[k]];
        if (!*j->parent)
            continue;
        joints++;
        if (strcmp(j->state, "done") != 0 && !next)
            next = j;
        if (j->has_fit) {
            fitted++;
            if (!j->fits) {
                size_t len = strlen(misfit);
                snprintf(misfit + len, sizeof misfit - len, "%s%s", misfits ? ", " : "", j->name);
                misfits++;
            }
        }
    }
    if (fitted && misfits)
        add(s, CON_NEEDS, "skeleton: %d of %d joints do not fit: %s", misfits, fitted, misfit);
    else if (fitted)
        add(s, CON_DONE, "skeleton: all %d joints fit", fitted);
    else if (next)
        add(s, CON_NEEDS, "next: %s: %s", next->name, *next->advice ? next->advice : "waiting");
    else if (joints > 0)
        add(s, CON_DONE, "all %d joints done", joints);
    else
        add(s, CON_DIM, "waiting for the first solve");

    int name_w = cols >= 110 ? 24 : 16, bar_w = cols >= 110 ? 20 : 10;
    if (fitted)
        add(s, CON_DIM, "%-*s %-6s %6s %6s %6s %6s %8s %7s", name_w, "joint", "fit", "rms mm",
            "shift", "tol mm", "max mm", "worst s", "frames");
    else
        add(s, CON_DIM, "%-*s %-5s %6s %6s %-*s %s", name_w, "joint", "type", "rms mm", "sig mm",
            bar_w + 2, "progress", "advice");

    /* the rows left: alerts first, then the joints, the log what remains
    ** (up to three rows), and the joints keep at least two */
    int footer = 1;
    int alerts = m->alerts_missed ? 1 : 0;
    for (int k = 0; k < m->n_alerts; k++)
        alerts += alert_rows(&m->alert[k], cols);
    int log_rows = m->n_log;
    if (!unlimited) {
        int free_rows = rows - s->n - footer;
        if (alerts > free_rows - 2)
            alerts = free_rows - 2 > 0 ? free_rows - 2 : 0;
        int left = free_rows - alerts - (n > 0 ? n : 1);
        log_rows = left < 0 ? 0 : left < 3 ? left : 3;
        if (log_rows > m->n_log)
            log_rows = m->n_log;
    }
    int room = rows - s->n - footer - log_rows - alerts;
    int shown = unlimited || n <= room ? n : room - 1;
    for (int k = 0; k < shown && k < n; k++)
        joint_row(s, &m->node[order[k]], depth[k], name_w, bar_w);
    if (shown < n)
        add(s, CON_DIM, "... %d more (a taller terminal shows them)", n - shown);
    if (n == 0 && (unlimited || room > 0))
        add(s, CON_DIM, "(no joints yet)");

    int alert_room = alerts;
    for (int k = 0; k < m->n_alerts && alert_room > 0; k++)
        alert_room -= alert_draw(s, &m->alert[k], alert_room);
    if (m->alerts_missed && alert_room > 0)
        add(s, CON_ALERT, "! and %lu more alerts (acknowledge to see the next)",
            m->alerts_missed);
    for (int k = m->n_log - log_rows; k < m->n_log; k++) {
        int i = (m->log_next - m->n_log + k + CON_LOG) % CON_LOG;
        add(s, CON_DIM, "%s", m->log[i]);
    }
    add(s, CON_DIM, "q quit  a acknowledge the oldest alert  %lu lines, %lu ignored", m->lines,
        m->ignored);
}
