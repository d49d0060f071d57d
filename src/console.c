/* console.c: status lines for the operator console (include/skelcal/console.h). */
#include "skelcal/console.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static void put(struct skc_line *l, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void put(struct skc_line *l, const char *fmt, ...)
{
    /* room is kept for " truncated=1\n" */
    const size_t reserve = 16;
    if (l->truncated)
        return;
    size_t room = sizeof l->buf - reserve - l->len;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(l->buf + l->len, room, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= room) {
        l->buf[l->len] = '\0';
        l->truncated = 1;
        return;
    }
    l->len += (size_t)n;
}

/* Append s in the room put() keeps in reserve: what closes a cut line. */
static void force(struct skc_line *l, const char *s)
{
    size_t n = strlen(s);
    if (l->len + n + 2 > sizeof l->buf)
        return;
    memcpy(l->buf + l->len, s, n + 1);
    l->len += n;
}

void skc_line_begin(struct skc_line *l, double unix_time_s, const char *event)
{
    l->len = 0;
    l->truncated = 0;
    l->buf[0] = '\0';
    time_t secs = (time_t)floor(unix_time_s);
    int ms = (int)((unix_time_s - floor(unix_time_s)) * 1000.0);
    struct tm tm;
    if (gmtime_r(&secs, &tm) == NULL)
        memset(&tm, 0, sizeof tm);
    put(l, "ts=%04d-%02d-%02dT%02d:%02d:%02d.%03dZ event=%s", tm.tm_year + 1900, tm.tm_mon + 1,
        tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms > 999 ? 999 : ms, event);
}

void skc_line_str(struct skc_line *l, const char *key, const char *value)
{
    if (!value)
        value = "";
    int quote = value[0] == '\0'; /* and anything that could end the pair or the line */
    for (const char *c = value; *c && !quote; c++)
        quote = *c == ' ' || *c == '=' || *c == '"' || *c == '\\' || (unsigned char)*c < 0x20 ||
                *c == 0x7f;
    if (!quote) {
        put(l, " %s=%s", key, value);
        return;
    }
    put(l, " %s=\"", key);
    if (l->truncated)
        return; /* not even the key fitted */
    for (const char *c = value; *c; c++) {
        if (*c == '"' || *c == '\\')
            put(l, "\\%c", *c);
        else if ((unsigned char)*c < 0x20 || *c == 0x7f)
            put(l, " ");
        else
            put(l, "%c", *c);
    }
    if (!l->truncated)
        put(l, "\"");
    if (l->truncated)
        force(l, "\""); /* cut inside the quotes: closed, so the line stays logfmt */
}

void skc_line_int(struct skc_line *l, const char *key, long long value)
{
    put(l, " %s=%lld", key, value);
}

void skc_line_num(struct skc_line *l, const char *key, double value, int decimals)
{
    if (isnan(value))
        put(l, " %s=nan", key);
    else if (isinf(value))
        put(l, " %s=%sinf", key, value < 0 ? "-" : "");
    else
        put(l, " %s=%.*f", key, decimals, value);
}

void skc_line_vec(struct skc_line *l, const char *key, const double v[3], double scale,
                  int decimals)
{
    put(l, " %s=%.*f,%.*f,%.*f", key, decimals, v[0] * scale, decimals, v[1] * scale, decimals,
        v[2] * scale);
}

const char *skc_line_end(struct skc_line *l)
{
    if (l->truncated)
        force(l, " truncated=1");
    l->buf[l->len++] = '\n';
    l->buf[l->len] = '\0';
    return l->buf;
}

void skc_watch_init(struct skc_watch *w, double done_sigma_m)
{
    memset(w, 0, sizeof *w);
    w->done_sigma_m = done_sigma_m > 0.0 ? done_sigma_m : SKC_DONE_SIGMA_M;
    for (int i = 0; i < SKC_MAX_SENSORS; i++)
        w->parent[i] = -1;
}

static void slip_line(struct skc_line *l, const struct skc_calib *c,
                      const struct skc_slip_event *ev, double t);

static const char *name(const struct skc_calib *c, int i)
{
    return i >= 0 ? c->sensor[i].name : "-";
}

static void joint_line(struct skc_line *l, const struct skc_calib *c, int i, double t,
                       const char *event)
{
    const struct skc_joint *j = &c->joint[i];
    skc_line_begin(l, t, event);
    skc_line_str(l, "joint", name(c, i));
    skc_line_str(l, "parent", name(c, c->tree.parent[i]));
    skc_line_str(l, "type", skc_joint_type_str(j->type));
    if (j->type == SKC_JOINT_UNDETERMINED) {
        skc_line_str(l, "why", j->why);
    } else {
        skc_line_num(l, "rms_mm", 1e3 * j->rms_m, 2);
        skc_line_num(l, "sigma_mm", 1e3 * j->sigma_m, 2);
        skc_line_vec(l, "c_child_mm", j->c, 1e3, 1);
        skc_line_vec(l, "c_parent_mm", j->l, 1e3, 1);
    }
    if (j->type == SKC_JOINT_HINGE) {
        skc_line_vec(l, "axis_child", j->axis_c, 1.0, 3);
        skc_line_vec(l, "axis_parent", j->axis_l, 1.0, 3);
        skc_line_str(l, "centre_rule", skc_centre_rule_str(j->rule));
        skc_line_num(l, "centre_shift_mm", 1e3 * j->shift_m, 1);
    }
    skc_line_int(l, "frames", (long long)j->n);
}

int skc_console_events(struct skc_watch *w, const struct skc_calib *c, double t,
                       void (*emit)(void *ctx, const char *line), void *ctx)
{
    struct skc_line l;
    int lines = 0;
    if (!c->solved)
        return 0;
    int tree_changed = 0;
    for (int i = 0; i < c->n; i++)
        tree_changed |= c->tree.parent[i] != w->parent[i];
    if (tree_changed && c->mode == SKC_HIER_INFER) {
        char parents[SKC_LINE_MAX / 2];
        size_t off = 0;
        parents[0] = '\0';
        for (int i = 0; i < c->n && off < sizeof parents; i++)
            off += (size_t)snprintf(parents + off, sizeof parents - off, "%s%s:%s",
                                    i ? "," : "", name(c, i), name(c, c->tree.parent[i]));
        skc_line_begin(&l, t, "hierarchy");
        skc_line_str(&l, "root", name(c, c->tree.root));
        skc_line_str(&l, "parents", parents);
        skc_line_int(&l, "trees", c->tree.components);
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    for (int k = 0; k < c->n; k++) {
        int i = c->tree.order[k], p = c->tree.parent[i];
        if (p < 0)
            continue;
        enum skc_joint_type now = c->joint[i].type;
        enum skc_joint_type was = w->solved && w->parent[i] == p ? w->type[i]
                                                                  : SKC_JOINT_UNDETERMINED;
        const char *event = NULL;
        /* a hinge is said again when another rule places its centre (its
        ** neighbours got solved): the centre may have moved by centimetres */
        if (now == SKC_JOINT_HINGE && (was != SKC_JOINT_HINGE || w->rule[i] != c->joint[i].rule))
            event = "hinge";
        else if (now == SKC_JOINT_BALL && was != SKC_JOINT_BALL)
            event = "joint_solved";
        else if (now == SKC_JOINT_UNDETERMINED && was != SKC_JOINT_UNDETERMINED)
            event = "joint_lost";
        if (!event)
            continue;
        joint_line(&l, c, i, t, event);
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    /* slips: suspected at once, then confirmed (below) or transient */
    if (c->slip.suspected > w->suspected && c->slip.pending.active) {
        const struct skc_slip_event *ev = &c->slip.pending.ev;
        skc_line_begin(&l, t, "slip_suspected");
        skc_line_str(&l, "sensor", name(c, ev->sensor));
        skc_line_num(&l, "time_s", ev->time_s, 2);
        skc_line_num(&l, "shift_mm", 1e3 * ev->shift_m, 1);
        skc_line_num(&l, "confirm_by_s", c->slip.pending.deadline_s, 2);
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    w->suspected = c->slip.suspected;
    if (c->slip.transient > w->transient) {
        const struct skc_slip_event *ev = &c->slip.last_transient;
        skc_line_begin(&l, t, "slip_transient");
        skc_line_str(&l, "sensor", name(c, ev->sensor));
        skc_line_num(&l, "time_s", ev->time_s, 2);
        skc_line_num(&l, "shift_mm", 1e3 * ev->shift_m, 1);
        skc_line_int(&l, "count", (long long)(c->slip.transient - w->transient));
        skc_line_int(&l, "total", (long long)c->slip.transient);
        int loose = c->slip.transients_of[ev->sensor] >= SKC_SLIP_LOOSE_AFTER;
        skc_line_str(&l, "advice", loose ? "the sensor is loose: re-tape it; its slips no longer "
                                           "restart anything"
                                         : "moved and came back: is the sensor loose? nothing "
                                           "restarted");
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    w->transient = c->slip.transient;
    /* slips confirmed since the last report: the first SKC_MAX_SLIPS in detail */
    for (uint64_t k = w->slips; k < c->slip.events; k++) {
        if (k < SKC_MAX_SLIPS) {
            slip_line(&l, c, &c->slip.ev[k], t);
        } else {
            skc_line_begin(&l, t, "slip");
            skc_line_str(&l, "detail", "beyond SKC_MAX_SLIPS, not kept");
        }
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    w->slips = c->slip.events;
    /* guidance: a joint's state changed; all done */
    int joints = 0, done = 0;
    for (int k = 0; k < c->n; k++) {
        int i = c->tree.order[k];
        if (c->tree.parent[i] < 0)
            continue;
        struct skc_guide g;
        skc_guide_joint(&c->joint[i], w->done_sigma_m, &g);
        joints++;
        done += g.state == SKC_GUIDE_DONE;
        enum skc_guide_state was = w->parent[i] == c->tree.parent[i] ? w->guide[i]
                                                                     : SKC_GUIDE_NO_DATA;
        if (g.state != was && !(g.state == SKC_GUIDE_NO_DATA && !w->solved)) {
            skc_line_begin(&l, t, "guidance");
            skc_line_str(&l, "joint", name(c, i));
            skc_line_str(&l, "parent", name(c, c->tree.parent[i]));
            skc_line_str(&l, "state", skc_guide_state_str(g.state));
            skc_line_num(&l, "sigma_mm", 1e3 * g.sigma_m, 2);
            skc_line_num(&l, "rotation_deg", g.rotation * 57.29577951308232, 1);
            skc_line_num(&l, "s6_rel", g.smallest, 4);
            skc_line_str(&l, "advice", g.advice);
            emit(ctx, skc_line_end(&l));
            lines++;
        }
        w->guide[i] = g.state;
    }
    /* an inferred tree is provisional until settled (calib.h): not done */
    int provisional = c->mode == SKC_HIER_INFER && !c->settled;
    if (c->mode == SKC_HIER_INFER && c->settled != w->settled) {
        skc_line_begin(&l, t, "hierarchy_settled");
        skc_line_str(&l, "settled", c->settled ? "yes" : "no");
        skc_line_str(&l, "advice", c->settled ? "every body has moved against every other"
                                              : "bodies still move as one: move each joint");
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    w->settled = c->settled;
    if (joints > 0 && done == joints && !provisional && !w->all_done) {
        skc_line_begin(&l, t, "all_done");
        skc_line_int(&l, "joints", joints);
        skc_line_num(&l, "done_sigma_mm", 1e3 * w->done_sigma_m, 2);
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    w->all_done = joints > 0 && done == joints && !provisional;
    /* what the live slip watch covers: a slip before it is only found at the
    ** end, looking back over the take */
    int watched = 0;
    for (int i = 0; i < c->n; i++)
        watched += skc_calib_watched(c, i);
    if (joints > 0 && (watched == joints) != w->watch_all) {
        skc_line_begin(&l, t, "slip_watch");
        skc_line_str(&l, "state", watched == joints ? "armed" : "partial");
        skc_line_num(&l, "from_s", c->last_time_s, 2);
        char frac[32];
        snprintf(frac, sizeof frac, "%d/%d", watched, joints);
        skc_line_str(&l, "joints", frac);
        skc_line_str(&l, "advice", watched == joints
                                       ? "every joint watched for slips from here on; "
                                         "earlier ones are found at the end of the take"
                                       : "not every joint watched for slips: those are "
                                         "found at the end of the take");
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    w->watch_all = joints > 0 && watched == joints;
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        uint64_t dr = c->rejected[r] - w->rejected[r], dc = c->corrected[r] - w->corrected[r];
        if (!dr && !dc)
            continue;
        skc_line_begin(&l, t, "bad_data");
        skc_line_str(&l, "reason", skc_pose_reason_str((enum skc_pose_reason)r));
        skc_line_str(&l, "action", dr ? "rejected" : "corrected");
        skc_line_int(&l, "count", (long long)(dr ? dr : dc));
        skc_line_int(&l, "total", (long long)(dr ? c->rejected[r] : c->corrected[r]));
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    w->solved = 1;
    for (int i = 0; i < SKC_MAX_SENSORS; i++) {
        w->parent[i] = i < c->n ? c->tree.parent[i] : -1;
        w->type[i] = i < c->n ? c->joint[i].type : SKC_JOINT_UNDETERMINED;
        w->rule[i] = i < c->n ? c->joint[i].rule : SKC_CENTRE_MIN_NORM;
    }
    memcpy(w->rejected, c->rejected, sizeof w->rejected);
    memcpy(w->corrected, c->corrected, sizeof w->corrected);
    return lines;
}

static void slip_line(struct skc_line *l, const struct skc_calib *c,
                      const struct skc_slip_event *ev, double t)
{
    char joints[SKC_LINE_MAX / 2];
    size_t off = 0;
    joints[0] = '\0';
    for (int k = 0; k < ev->n_joints && off < sizeof joints; k++) {
        int i = ev->joint[k];
        off += (size_t)snprintf(joints + off, sizeof joints - off, "%s%s-%s", k ? "," : "",
                                name(c, i), name(c, ev->before[k].parent));
    }
    skc_line_begin(l, t, "slip");
    skc_line_str(l, "sensor", name(c, ev->sensor));
    skc_line_num(l, "time_s", ev->time_s, 2);
    skc_line_num(l, "detected_s", ev->detect_s, 2);
    skc_line_num(l, "shift_mm", 1e3 * ev->shift_m, 1);
    skc_line_vec(l, "shift_sensor_mm", ev->shift, 1e3, 1);
    skc_line_str(l, "joints", joints);
    if (ev->transient) {
        skc_line_str(l, "kind", "transient");
        skc_line_num(l, "end_s", ev->end_s, 2);
        skc_line_int(l, "found_at_end", 1);
        skc_line_str(l, "action", "moved and came back, found looking back over the take; its "
                                  "joints fitted without those frames");
    } else if (ev->found_at_end) {
        skc_line_int(l, "found_at_end", 1);
        skc_line_str(l, "action", "found looking back over the take; its joints refitted "
                                  "segment by segment");
    } else
        skc_line_str(l, "action", "joints restarted; redo the take if the fit before matters");
}

void skc_console_summary(struct skc_line *l, const struct skc_calib *c,
                         const struct skc_console_stats *s, const struct skc_watch *w,
                         double t)
{
    int joints = 0, solved = 0, hinges = 0, worst = -1, done = 0;
    uint64_t rejected = 0, corrected = 0;
    for (int r = 0; r < SKC_POSE_REASONS; r++) {
        rejected += c->rejected[r];
        corrected += c->corrected[r];
    }
    if (c->solved)
        for (int i = 0; i < c->n; i++) {
            if (c->tree.parent[i] < 0)
                continue;
            joints++;
            const struct skc_joint *j = &c->joint[i];
            struct skc_guide g;
            skc_guide_joint(j, w->done_sigma_m, &g);
            done += g.state == SKC_GUIDE_DONE;
            if (j->type == SKC_JOINT_UNDETERMINED)
                continue;
            solved++;
            hinges += j->type == SKC_JOINT_HINGE;
            if (worst < 0 || j->rms_m > c->joint[worst].rms_m)
                worst = i;
        }
    skc_line_begin(l, t, "summary");
    skc_line_num(l, "elapsed_s", s->elapsed_s, 1);
    skc_line_num(l, "rate_hz", s->rate_hz, 1);
    skc_line_int(l, "frames", (long long)c->frames);
    skc_line_int(l, "bytes", (long long)s->bytes);
    skc_line_int(l, "bad_records", (long long)s->bad_records);
    skc_line_int(l, "bad_bytes", (long long)s->skipped);
    skc_line_int(l, "time_backwards", (long long)s->backwards);
    skc_line_int(l, "duplicates", (long long)s->duplicates);
    skc_line_int(l, "rejected", (long long)rejected);
    skc_line_int(l, "corrected", (long long)corrected);
    char frac[32];
    snprintf(frac, sizeof frac, "%d/%d", solved, joints);
    skc_line_str(l, "joints_solved", frac);
    skc_line_int(l, "hinges", hinges);
    snprintf(frac, sizeof frac, "%d/%d", done, joints);
    skc_line_str(l, "done", frac);
    skc_line_int(l, "slips", (long long)c->slip.events);
    int watched = 0;
    for (int i = 0; i < c->n; i++)
        watched += skc_calib_watched(c, i);
    snprintf(frac, sizeof frac, "%d/%d", watched, joints);
    skc_line_str(l, "slip_watch", frac);
    if (worst >= 0) {
        skc_line_str(l, "worst_joint", name(c, worst));
        skc_line_num(l, "worst_rms_mm", 1e3 * c->joint[worst].rms_m, 2);
    }
    if (c->mode == SKC_HIER_INFER)
        skc_line_str(l, "hierarchy", c->settled ? "settled" : "provisional");
    skc_line_str(l, "device", s->device_up ? "up" : "down");
    if (s->tracker)
        skc_line_str(l, "tracker", s->tracker);
}

int skc_console_joints(const struct skc_watch *w, const struct skc_calib *c, double t,
                       void (*emit)(void *ctx, const char *line), void *ctx)
{
    int lines = 0;
    if (!c->solved)
        return 0;
    for (int k = 0; k < c->n; k++) {
        int i = c->tree.order[k];
        if (c->tree.parent[i] < 0)
            continue;
        const struct skc_joint *j = &c->joint[i];
        struct skc_guide g;
        skc_guide_joint(j, w->done_sigma_m, &g);
        double progress = 0.0;
        if (g.state == SKC_GUIDE_DONE)
            progress = 1.0;
        else if (j->type != SKC_JOINT_UNDETERMINED && j->sigma_m > 0.0 && isfinite(j->sigma_m))
            progress = fmin(1.0, (w->done_sigma_m / j->sigma_m) * (w->done_sigma_m / j->sigma_m));
        struct skc_line l;
        skc_line_begin(&l, t, "joint_status");
        skc_line_str(&l, "joint", name(c, i));
        skc_line_str(&l, "parent", name(c, c->tree.parent[i]));
        skc_line_str(&l, "type", skc_joint_type_str(j->type));
        skc_line_str(&l, "state", skc_guide_state_str(g.state));
        if (j->type != SKC_JOINT_UNDETERMINED) {
            skc_line_num(&l, "rms_mm", 1e3 * j->rms_m, 2);
            skc_line_num(&l, "sigma_mm", 1e3 * j->sigma_m, 2);
        }
        skc_line_num(&l, "progress", progress, 3);
        skc_line_num(&l, "rotation_deg", g.rotation * 57.29577951308232, 1);
        skc_line_num(&l, "s6_rel", g.smallest, 4);
        if (j->type == SKC_JOINT_HINGE)
            skc_line_vec(&l, "axis_child", j->axis_c, 1.0, 3);
        skc_line_int(&l, "frames", (long long)j->n);
        skc_line_str(&l, "advice", g.advice);
        emit(ctx, skc_line_end(&l));
        lines++;
    }
    return lines;
}
