/*
** pose_ref.h: the reference for skc_pose_check, the straightforward exact
** check it replaced: a sqrt for every distance and norm, acos and sin for
** every rotation, no cheap tier. src/pose.c decides every sample as this
** does (tests/unit/test_pose_exact.c checks it sample by sample; bench_pose
** times both). What the rework left exact, the two share (pose.h: the
** matrix's orthonormality, the reach, the predicted rotation and its
** angle); here is the old decision logic. Static functions: include it in
** one file of a program.
*/
#ifndef SKELCAL_BENCH_POSE_REF_H
#define SKELCAL_BENCH_POSE_REF_H

#include <math.h>
#include <string.h>

#include "skelcal/pose.h"

static double ref_dist3(const double a[3], const double b[3])
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

static int ref_all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Orientation of s into out->R; 0 with *reason on refusal. */
static int ref_check_rotation(const struct skc_sample *s, struct skc_pose *out,
                          enum skc_pose_reason *reason)
{
    if (s->form == SKC_ROT_QUAT) {
        if (!ref_all_finite(s->q, 4)) {
            *reason = SKC_POSE_NONFINITE;
            return 0;
        }
        double n = sqrt(s->q[0] * s->q[0] + s->q[1] * s->q[1] + s->q[2] * s->q[2] +
                        s->q[3] * s->q[3]);
        if (fabs(n - 1.0) > SKC_QUAT_NORM_TOL) {
            *reason = SKC_POSE_QUAT_NORM;
            return 0;
        }
        skc_quat_to_matrix(s->q, out->R);
        return 1;
    }
    if (s->form != SKC_ROT_MATRIX || !ref_all_finite(s->R, 9)) {
        *reason = SKC_POSE_NONFINITE;
        return 0;
    }
    if (!skc_pose_matrix_rotation(s->R, out->R)) { /* exact in both */
        *reason = SKC_POSE_NOT_ROTATION;
        return 0;
    }
    return 1;
}

/* The constant-velocity prediction at time_s from the last two accepted
** samples into pred; 0 where there is none (fewer than two, no stamps, a
** gap over SKC_SPIKE_GAP_S). even: only where the stamps are even enough for
** the spike test's bound (repeated rows and jitter are not): the new
** interval at most twice the last, and at least a quarter of it, since the
** last may span up to SKC_SPIKE_RUN refused samples (at 0.5 the test was
** off right after every refused sample half the time: the Liberty's
** millisecond stamps at 120 Hz give 8 / 17; a record with its w's sign bit
** flipped, 127 degrees off, got in there); else wherever the last interval
** is long enough to measure a velocity (SKC_SPEED_MIN_DT_S). */
static int ref_predict(const struct skc_pose_track *tr, double time_s, int even, double pred[3])
{
    double dt = time_s - tr->last_time_s, dt0 = tr->last_time_s - tr->prev_time_s;
    if (!tr->have2 || !(dt > 0.0) || !(dt0 > 0.0) || dt > SKC_SPIKE_GAP_S ||
        dt0 > SKC_SPIKE_GAP_S)
        return 0;
    double r = dt / dt0;
    if (even ? r < 0.25 || r > 2.0 : dt0 < SKC_SPEED_MIN_DT_S)
        return 0;
    for (int i = 0; i < 3; i++)
        pred[i] = tr->last_t[i] + (tr->last_t[i] - tr->prev_t[i]) * r;
    return 1;
}

/* The spike test (see the top of this file); counts the run in tr. */
static int ref_is_spike(struct skc_pose_track *tr, double time_s, const struct skc_pose *p)
{
    double pred[3];
    if (!ref_predict(tr, time_s, 1, pred)) {
        tr->spikes = 0;
        return 0;
    }
    double dt = time_s - tr->last_time_s, dt0 = tr->last_time_s - tr->prev_time_s;
    double r = dt / dt0;
    double dd = 0.5 * dt * (dt + dt0); /* the second difference's a -> offset */
    double bound = SKC_SPIKE_M + SKC_MAX_ACCEL_M_S2 * dd;
    double bound_rad = (SKC_SPIKE_DEG + SKC_MAX_ANG_ACCEL_DEG_S2 * dd) * 0.017453292519943295;
    /* rotation: the last step (prev -> last) again, scaled to dt */
    double Rpred[9], E[9];
    skc_pose_predict_rotation(tr, r, Rpred);
    skc_mat3_tmul(Rpred, p->R, E);
    int spike = ref_dist3(p->t, pred) > bound || skc_pose_angle(E) > bound_rad;
    if (!spike || tr->spikes >= SKC_SPIKE_RUN) {
        tr->spikes = 0;
        return 0;
    }
    tr->spikes++;
    return 1;
}

static enum skc_pose_verdict ref_pose_check(struct skc_pose_track *tr, const struct skc_sample *s,
                                            struct skc_pose *out, enum skc_pose_reason *reason)
{
    if (!ref_all_finite(s->t_m, 3)) {
        *reason = SKC_POSE_NONFINITE;
        return SKC_POSE_REJECT;
    }
    if (!ref_check_rotation(s, out, reason))
        return SKC_POSE_REJECT;
    double r = sqrt(s->t_m[0] * s->t_m[0] + s->t_m[1] * s->t_m[1] + s->t_m[2] * s->t_m[2]);
    if (r > SKC_MAX_RANGE_M || s->saturated) {
        *reason = SKC_POSE_RANGE;
        return SKC_POSE_REJECT;
    }
    int timed = !isnan(s->time_s);
    if (timed && (!isfinite(s->time_s) || (tr->have && s->time_s < tr->last_time_s))) {
        *reason = SKC_POSE_TIME;
        return SKC_POSE_REJECT;
    }
    double mirror[3] = {-s->t_m[0], -s->t_m[1], -s->t_m[2]};
    enum skc_pose_verdict v = SKC_POSE_ACCEPT;
    if (!tr->have) {
        for (int i = 0; i < 3; i++)
            out->t[i] = s->t_m[i];
    } else {
        double dt = timed && !isnan(tr->last_time_s) ? s->time_s - tr->last_time_s : 0.0;
        double bound = skc_pose_reach(tr, dt);
        double d_as_is = ref_dist3(s->t_m, tr->last_t), d_mirror = ref_dist3(mirror, tr->last_t);
        /* Which of t and -t the sensor is at: the one that continues the
        ** track's course, nearer to the constant-velocity prediction where
        ** there is one. The last position alone cannot tell once the sensor
        ** moves about as far between samples as t is from -t: a hand
        ** sweeping past the transmitter on the mirrored side at 5 m/s
        ** (4 cm a frame, 2|t| 6 cm) had its image taken as measured (near,
        ** below), the joints refused it and put the track back, the next
        ** samples, judged against a position two and three frames old, were
        ** nearer to it as the image, and after SKC_OUTLIER_RUN refusals the
        ** image was followed for good (test_pose: the sweep). */
        double pred[3];
        int course = ref_predict(tr, s->time_s, 0, pred); /* none without stamps */
        int as_is_nearer = course ? ref_dist3(s->t_m, pred) <= ref_dist3(mirror, pred)
                                  : d_as_is <= d_mirror;
        /* near the transmitter t and -t are nearly the same place: without a
        ** course no flip can be told there, take it as measured */
        int near = !course && 2.0 * r < SKC_HEMI_MIN_SEP_M;
        /* after a gap no new flip can start (below): as measured, if it fits */
        int gap = !tr->flipped && dt > SKC_FLIP_MAX_GAP_S;
        if (d_as_is <= bound && (near || gap || as_is_nearer)) {
            for (int i = 0; i < 3; i++)
                out->t[i] = s->t_m[i];
        } else if (d_mirror <= bound && (tr->flipped || dt <= SKC_FLIP_MAX_GAP_S)) {
            for (int i = 0; i < 3; i++)
                out->t[i] = mirror[i];
            v = SKC_POSE_CORRECT;
            *reason = SKC_POSE_HEMISPHERE;
        } else {
            /* A jump. Several in a row that agree: the sensor is over there. */
            double pdt = timed && tr->pending > 0 ? s->time_s - tr->pending_time_s : 0.0;
            int agrees = tr->pending > 0 && ref_dist3(s->t_m, tr->pending_t) <= skc_pose_reach(NULL, pdt);
            tr->pending = agrees ? tr->pending + 1 : 1;
            if (tr->pending == 1)
                tr->pending_since_s = s->time_s;
            tr->pending_time_s = s->time_s;
            for (int i = 0; i < 3; i++)
                tr->pending_t[i] = s->t_m[i];
            int settled = timed ? tr->pending >= SKC_REACQUIRE_SAMPLES &&
                                      s->time_s - tr->pending_since_s >= SKC_REACQUIRE_S
                                : tr->pending >= 6 * SKC_REACQUIRE_SAMPLES;
            if (!settled) {
                *reason = SKC_POSE_JUMP;
                return SKC_POSE_REJECT;
            }
            for (int i = 0; i < 3; i++)
                out->t[i] = s->t_m[i];
            v = SKC_POSE_CORRECT;
            *reason = SKC_POSE_REACQUIRED;
        }
    }
    if (tr->have && timed && !isnan(tr->last_time_s) &&
        !(v == SKC_POSE_CORRECT && *reason == SKC_POSE_REACQUIRED)) {
        if (ref_is_spike(tr, s->time_s, out)) {
            *reason = SKC_POSE_SPIKE;
            return SKC_POSE_REJECT;
        }
    }
    /* the speed the next sample starts from; over intervals too short to
    ** measure it (repeated stamps) the last estimate stands; across a gap
    ** (a dropout, out of range) it is unknown */
    double sdt = timed && tr->have && !isnan(tr->last_time_s) ? s->time_s - tr->last_time_s : 0.0;
    if ((v == SKC_POSE_CORRECT && *reason == SKC_POSE_REACQUIRED) || sdt > SKC_SPIKE_GAP_S) {
        tr->have_speed = 0;
    } else if (sdt >= SKC_SPEED_MIN_DT_S) {
        double sp = ref_dist3(out->t, tr->last_t) / sdt;
        tr->speed_m_s = sp < SKC_MAX_SPEED_M_S ? sp : SKC_MAX_SPEED_M_S;
        tr->have_speed = 1;
    }
    if (tr->have) {
        memcpy(tr->prev_t, tr->last_t, sizeof tr->prev_t);
        memcpy(tr->prev_R, tr->last_R, sizeof tr->prev_R);
        tr->prev_time_s = tr->last_time_s;
        tr->have2 = 1;
    }
    memcpy(tr->last_R, out->R, sizeof tr->last_R);
    tr->have = 1;
    tr->pending = 0;
    tr->flipped = v == SKC_POSE_CORRECT && *reason == SKC_POSE_HEMISPHERE;
    for (int i = 0; i < 3; i++)
        tr->last_t[i] = out->t[i];
    tr->last_time_s = timed ? s->time_s : tr->last_time_s;
    return v;
}

#endif
