/*
** pose.c: the per-sensor validation every sample passes before it may reach
** an accumulator.
**
** Hemisphere flips. A magnetic tracker measures the sensor's position only up
** to sign: t and -t induce the same field. It reports the one in the
** configured hemisphere, so a sensor that crosses the hemisphere's boundary
** plane is reported mirrored through the transmitter, -t instead of t, while
** its orientation stays right. Seen in the track, that is a jump of 2|t|
** (tens of centimetres in one frame) after which the mirror image -t moves on
** smoothly from where the sensor was. So each sample is compared with the
** last accepted position p: if t is within the speed bound of p and nearer
** than -t to the track's course (the constant-velocity prediction from the
** last two accepted samples; p where there is none), it is taken as
** measured; else if -t is within the bound, it
** is unflipped (counted "hemisphere"), if the track is mirrored already or
** the sample follows the last accepted one closely, nothing rejected between
** (a flip starts between two samples: after a gap the speed bound is wide enough for the mirror image of
** a sensor carried elsewhere to fit, so no new flip starts after one); else it
** is an absurd jump (rejected). Jumps that keep agreeing with one another for
** SKC_REACQUIRE_S (and SKC_REACQUIRE_SAMPLES samples) mean the sensor really
** is elsewhere (it was carried there during a dropout): the track follows it. A sensor whose very first
** sample is already mirrored cannot be told from its own track alone: the
** calibrator judges that one against the rest of the suit (src/calib.c,
** first_mirrored) and hands it here unflipped.
**
** Spikes. A record corrupted on the line (a flipped bit that no checksum
** catches: the Flock of Birds has none) can land off the track and within the
** speed bound. A body cannot leave its course faster than physics lets it:
** from the two samples before, a constant-velocity prediction is off by at
** most a dt (dt + dt0) / 2 for the largest acceleration a a body reaches
** (config.h, with its sources) plus noise (sqrt 6 sigma), so a sample off by
** more (in position or rotation) is refused. SKC_SPIKE_RUN of them in a row
** are the motion itself: followed. Gaps longer than SKC_SPIKE_GAP_S, and
** stamps so uneven that the new interval is more than twice the last or
** less than a quarter of it (predict()), are not
** tested. Smaller corruption is the joints' to catch (src/outlier.c).
**
** Range. Farther than SKC_MAX_RANGE_M, or a position the tracker itself
** marks as at its limit (a word at full scale: skc_sample.saturated), is out
** of range: where the sensor really is, is unknown.
**
** Cost. Every decision is the one the plain exact check makes (a sqrt for
** each distance and norm; for the spike test the last step through a
** quaternion, acos, sin and an axis-angle matrix, and the acos of the
** error's trace: tools/bench/pose_ref.h keeps it, tests/unit/
** test_pose_exact.c compares the two sample by sample), but reached cheaply
** where it is clear: squares against squared bounds, the rotation from the
** Frobenius distances of the matrices (rot_clear), each with a margin far
** beyond its roundings; only a sample that near a threshold, or off course,
** takes the exact path. Where the FPU has no double (SKC_POSE_FLOAT) that
** first tier is single precision, with its own error bounds, before the
** squares in double.
*/
#include "skelcal/pose.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>

/* The cheap tiers' arithmetic (pose.h, SKC_POSE_FLOAT): single precision
** where the FPU has no double, else double. */
#if SKC_POSE_FLOAT
typedef float tier;
#else
typedef double tier;
#endif

static const char *const reason_names[SKC_POSE_REASONS] = {
    "nonfinite", "quat_norm", "not_rotation", "range",
    "jump", "time", "hemisphere", "reacquired", "spike", "outlier",
};

const char *skc_pose_reason_str(enum skc_pose_reason r)
{
    return (unsigned)r < SKC_POSE_REASONS ? reason_names[r] : "unknown";
}

void skc_pose_track_init(struct skc_pose_track *tr)
{
    *tr = (struct skc_pose_track){0};
}

/* isfinite and isnan from the bits: without an FPU for double, the
** macros are library comparisons (and a freestanding build calls memcpy
** for 8 bytes: a union reads them in place) */
static uint64_t bits_of(double x)
{
    union {
        double d;
        uint64_t u;
    } b = {x};
    return b.u;
}

static int finite_bits(double x)
{
    return (bits_of(x) >> 52 & 0x7ffu) != 0x7ffu;
}

static int nan_bits(double x)
{
    return (bits_of(x) & 0x7fffffffffffffffu) > 0x7ff0000000000000u;
}

static int all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!finite_bits(v[i]))
            return 0;
    return 1;
}

/* The comparisons of a correctly rounded sqrt against a bound, decided from
** the square where the square is clearly on one side (a relative 1e-12 is
** thousands of roundings of either side), by the sqrt itself where it is
** not: the same answer as taking the sqrt always, without its cost in the
** common case (a library call of ~850 instructions on an FPU without
** double). */
static double sq3(const double a[3], const double b[3])
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

int skc_pose_sqrt_side(double x, double b)
{
    if (b > 1e-100 && b < 1e100) {
        double b2 = b * b;
        if (x < b2 * (1.0 - 1e-12))
            return 1;
        if (x > b2 * (1.0 + 1e-12))
            return 0;
    }
    return -1;
}

/* sqrt(x) <= b, and sqrt(x) < b */
static int sqrt_le(double x, double b)
{
    int side = skc_pose_sqrt_side(x, b);
    return side >= 0 ? side : sqrt(x) <= b;
}

static int sqrt_lt(double x, double b)
{
    int side = skc_pose_sqrt_side(x, b);
    return side >= 0 ? side : sqrt(x) < b;
}

/* sqrt(x) <= sqrt(y): the sqrt is monotonic, so x <= y decides it; above,
** two squares a relative 1e-12 apart have sqrts apart too */
static int sqrt_le_sqrt(double x, double y)
{
    if (x <= y)
        return 1;
    if (x > y * (1.0 + 1e-12))
        return 0;
    return sqrt(x) <= sqrt(y);
}

#if SKC_POSE_FLOAT
/* The first tier in single precision: a distance and its rounding error
** in one FPU instruction each. With u = 2^-24: each coordinate rounds by
** u |a_i| and u |b_i| to float, their difference by u |d_i|, the sum of
** squares and the sqrtf by ~2.5u relative; so |dist - |a - b|| <=
** u (sum |a_i| + |b_i|) + 5u dist. err allows 4 times that, plus an
** absolute 1e-37 for subnormals; an Inf or a coordinate too large for a
** float makes err Inf, and so "unsure". */
static float fdist(const double a[3], const double b[3], float *err)
{
    float s = 0.0f, m = 0.0f;
    for (int i = 0; i < 3; i++) {
        float x = (float)a[i], y = (float)b[i], d = x - y;
        s += d * d;
        m += fabsf(x) + fabsf(y);
    }
    float dist = sqrtf(s);
    *err = 2.5e-7f * m + 1e-6f * dist + 1e-37f;
    return dist;
}

/* |a - b| against a bound bf known to a relative rel (a float of the double
** bound: 1e-6, far beyond its rounding and the double test's; a bound
** computed in float: 2e-6, beyond the ten roundings of its formula) from the
** float distance: 1 clearly under it, 0 clearly over, -1 unsure. */
static int fdist_side_f(const double a[3], const double b[3], float bf, float rel)
{
    if (!(bf > 1e-30f && bf < 1e30f))
        return -1;
    float err, dist = fdist(a, b, &err);
    if (dist + err < bf * (1.0f - rel))
        return 1;
    if (dist - err > bf * (1.0f + rel))
        return 0;
    return -1;
}

static int fdist_side(const double a[3], const double b[3], double bound)
{
    if (!(bound > 1e-30 && bound < 1e30))
        return -1;
    return fdist_side_f(a, b, (float)bound, 1e-6f);
}
#endif

/* sqrt(sq3(a, b)) <= bound and < bound, as the double decides them */
static int dist_le(const double a[3], const double b[3], double bound)
{
#if SKC_POSE_FLOAT
    int f = fdist_side(a, b, bound);
    if (f >= 0)
        return f;
#endif
    return sqrt_le(sq3(a, b), bound);
}

static int dist_lt(const double a[3], const double b[3], double bound)
{
#if SKC_POSE_FLOAT
    int f = fdist_side(a, b, bound);
    if (f >= 0)
        return f;
#endif
    return sqrt_lt(sq3(a, b), bound);
}

/* sqrt(sq3(a, c)) <= sqrt(sq3(b, c)), as the double decides it */
static int nearer(const double a[3], const double b[3], const double c[3])
{
#if SKC_POSE_FLOAT
    float ea, eb, da = fdist(a, c, &ea), db = fdist(b, c, &eb);
    if ((da + ea) * (1.0f + 1e-6f) < (db - eb) * (1.0f - 1e-6f))
        return 1;
    if ((da - ea) * (1.0f - 1e-6f) > (db + eb) * (1.0f + 1e-6f))
        return 0;
#endif
    return sqrt_le_sqrt(sq3(a, c), sq3(b, c));
}

/* Orientation of s into out->R; 0 with *reason on refusal. */
static int check_rotation(const struct skc_sample *s, struct skc_pose *out,
                          enum skc_pose_reason *reason)
{
    if (s->form == SKC_ROT_QUAT) {
        if (!all_finite(s->q, 4)) {
            *reason = SKC_POSE_NONFINITE;
            return 0;
        }
        /* |n - 1| <= tol is (1 - tol)^2 <= n^2 <= (1 + tol)^2: clearly inside
        ** (n^2 is off by 6 roundings at most: 4e-7 relative in float, 1e-5
        ** allowed; 1e-15 in double, 1e-12 allowed), no sqrt; near either
        ** end (or a tolerance too wide for the squares, or a quaternion a
        ** float cannot hold), the sqrt */
        const double tol = SKC_QUAT_NORM_TOL, g = SKC_POSE_FLOAT ? 1e-5 : 1e-12;
        tier q0 = (tier)s->q[0], q1 = (tier)s->q[1], q2 = (tier)s->q[2], q3 = (tier)s->q[3];
        tier n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3;
        int inside = tol < 0.5 && n2 > (tier)((1.0 - tol) * (1.0 - tol) * (1.0 + g)) &&
                     n2 < (tier)((1.0 + tol) * (1.0 + tol) * (1.0 - g));
        if (!inside && fabs(sqrt(s->q[0] * s->q[0] + s->q[1] * s->q[1] + s->q[2] * s->q[2] +
                                 s->q[3] * s->q[3]) -
                            1.0) > SKC_QUAT_NORM_TOL) {
            *reason = SKC_POSE_QUAT_NORM;
            return 0;
        }
        skc_quat_to_matrix(s->q, out->R);
        return 1;
    }
    if (s->form != SKC_ROT_MATRIX || !all_finite(s->R, 9)) {
        *reason = SKC_POSE_NONFINITE;
        return 0;
    }
    if (!skc_pose_matrix_rotation(s->R, out->R)) {
        *reason = SKC_POSE_NOT_ROTATION;
        return 0;
    }
    return 1;
}

int skc_pose_matrix_rotation(const double M[9], double R[9])
{
    /* max |M^T M - I| and the determinant */
    double G[9], worst = 0.0;
    skc_mat3_tmul(M, M, G);
    for (int i = 0; i < 9; i++) {
        double e = fabs(G[i] - (i % 4 == 0 ? 1.0 : 0.0));
        worst = e > worst ? e : worst;
    }
    double det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
                 M[2] * (M[3] * M[7] - M[4] * M[6]);
    if (worst > SKC_ORTHO_TOL || det <= 0.0)
        return 0;
    /* Re-orthonormalise through the quaternion: for a matrix this close to a
    ** rotation it lands on (first order) the nearest rotation. */
    double q[4];
    skc_matrix_to_quat(M, q);
    skc_quat_to_matrix(q, R);
    return 1;
}

double skc_pose_angle(const double R[9])
{
    double c = 0.5 * (R[0] + R[4] + R[8] - 1.0);
    return acos(c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c);
}

/* The speed over the track's last step (pose.h: speed_m_s NaN), worked out
** only when a bound needs it: most samples are decided without (in float,
** reach_in_f), and on an FPU without double its sqrt and division are
** library calls of ~1,000 instructions. The same double as computing it
** when the step was taken: the same operands, last_t - prev_t over
** last_time_s - prev_time_s. */
static double step_speed(const struct skc_pose_track *tr)
{
    double sp = sqrt(sq3(tr->last_t, tr->prev_t)) / (tr->last_time_s - tr->prev_time_s);
    return sp < SKC_MAX_SPEED_M_S ? sp : SKC_MAX_SPEED_M_S;
}

double skc_pose_speed(const struct skc_pose_track *tr)
{
    if (!tr->have_speed)
        return (double)NAN;
    return nan_bits(tr->speed_m_s) ? step_speed(tr) : tr->speed_m_s;
}

/* limbs within reach of a running trunk, and from the speed it had no
** farther than the strongest push a body gives carries it */
double skc_pose_reach(const struct skc_pose_track *tr, double dt)
{
    double limb = SKC_MAX_SPEED_M_S * dt;
    double r = SKC_MAX_BODY_SPEED_M_S * dt + (limb < SKC_MAX_REACH_M ? limb : SKC_MAX_REACH_M);
    if (tr && tr->have_speed) {
        double course = skc_pose_speed(tr) * dt + 0.5 * SKC_MAX_PUSH_M_S2 * dt * dt;
        r = course < r ? course : r;
    }
    return r + SKC_JUMP_SLACK_M;
}

#if SKC_POSE_FLOAT
/* step_speed in float: the step and its interval in double (an exact
** difference but for one rounding), then the squares, sqrtf and the division
** in float: ~5 roundings against the double's 1, inside reach_in_f's
** allowance */
static float step_speed_f(const struct skc_pose_track *tr)
{
    float s = 0.0f;
    for (int i = 0; i < 3; i++) {
        float d = (float)(tr->last_t[i] - tr->prev_t[i]);
        s += d * d;
    }
    float sp = sqrtf(s) / (float)(tr->last_time_s - tr->prev_time_s);
    return sp < (float)SKC_MAX_SPEED_M_S ? sp : (float)SKC_MAX_SPEED_M_S;
}

/* skc_pose_reach in float, each step rounding once on positive terms (the
** speed itself up to 5 times: 15 roundings in all, 2e-6 allowed) */
static float reach_in_f(const struct skc_pose_track *tr, double dt)
{
    float t = (float)dt, limb = (float)SKC_MAX_SPEED_M_S * t;
    float r = (float)SKC_MAX_BODY_SPEED_M_S * t +
              (limb < (float)SKC_MAX_REACH_M ? limb : (float)SKC_MAX_REACH_M);
    if (tr->have_speed) {
        float sp = nan_bits(tr->speed_m_s) ? step_speed_f(tr) : (float)tr->speed_m_s;
        float course = sp * t + (float)(0.5 * SKC_MAX_PUSH_M_S2) * t * t;
        r = course < r ? course : r;
    }
    return r + (float)SKC_JUMP_SLACK_M;
}
#endif

/* |a - last_t| <= skc_pose_reach(tr, dt), as the double decides it; the exact
** bound is computed once, into *bound (*have), when the float cannot tell */
static int within_reach(const double a[3], const struct skc_pose_track *tr, double dt,
                        double *bound, int *have)
{
#if SKC_POSE_FLOAT
    if (!*have && dt >= 0.0) {
        int side = fdist_side_f(a, tr->last_t, reach_in_f(tr, dt), 2e-6f);
        if (side >= 0)
            return side;
    }
#endif
    if (!*have)
        *bound = skc_pose_reach(tr, dt);
    *have = 1;
    return sqrt_le(sq3(a, tr->last_t), *bound);
}

/* The constant-velocity prediction at time_s from the last two accepted
** samples into pred, with the ratio of the intervals r = dt / dt0; 0 where
** there is none (fewer than two, no stamps, a gap over SKC_SPIKE_GAP_S), else
** the uses it serves, computed once for both. PRED_EVEN: where the stamps
** are even enough for the spike test's bound (repeated rows and jitter are
** not): the new
** interval at most twice the last, and at least a quarter of it, since the
** last may span up to SKC_SPIKE_RUN refused samples (at 0.5 the test was
** off right after every refused sample half the time: the Liberty's
** millisecond stamps at 120 Hz give 8 / 17; a record with its w's sign bit
** flipped, 127 degrees off, got in there). PRED_COURSE: the course the
** hemisphere test follows, wherever the last interval is long enough to
** measure a velocity (SKC_SPEED_MIN_DT_S). */
enum { PRED_COURSE = 1, PRED_EVEN = 2 };
static int predict(const struct skc_pose_track *tr, double time_s, double pred[3], double *ratio)
{
    double dt = time_s - tr->last_time_s, dt0 = tr->last_time_s - tr->prev_time_s;
    if (!tr->have2 || !(dt > 0.0) || !(dt0 > 0.0) || dt > SKC_SPIKE_GAP_S ||
        dt0 > SKC_SPIKE_GAP_S)
        return 0;
    double r = dt / dt0;
    int uses = (r < 0.25 || r > 2.0 ? 0 : PRED_EVEN) | (dt0 < SKC_SPEED_MIN_DT_S ? 0 : PRED_COURSE);
    if (uses)
        for (int i = 0; i < 3; i++)
            pred[i] = tr->last_t[i] + (tr->last_t[i] - tr->prev_t[i]) * r;
    *ratio = r;
    return uses;
}

void skc_pose_predict_rotation(const struct skc_pose_track *tr, double r, double Rpred[9])
{
    double dR[9], q[4], Rstep[9];
    skc_mat3_tmul(tr->prev_R, tr->last_R, dR);
    skc_matrix_to_quat(dR, q);
    double half = acos(q[0] > 1.0 ? 1.0 : q[0]), sh = sin(half);
    double axis[3] = {1, 0, 0};
    if (sh > 1e-12)
        for (int i = 0; i < 3; i++)
            axis[i] = q[1 + i] / sh;
    skc_axis_angle_to_matrix(axis, 2.0 * half * r, Rstep);
    skc_mat3_mul(tr->last_R, Rstep, Rpred);
}

/* The rotation half of the spike test, exactly: the angle from the
** prediction to R over bound_rad. */
static int rot_off_exact(const struct skc_pose_track *tr, double r, const double R[9],
                         double bound_rad)
{
    double Rpred[9], E[9];
    skc_pose_predict_rotation(tr, r, Rpred);
    skc_mat3_tmul(Rpred, R, E);
    return skc_pose_angle(E) > bound_rad;
}

/* The same decision, cheaply where it is clear. For rotations A, B at angle
** th apart, |A - B|^2 (Frobenius) = 8 sin^2(th / 2): a distance, unchanged
** by a rotation applied to both, and growing with th over [0, pi]. From the
** triangle inequality through last_R,
**   |Rpred - R| <= |last_R - R| + |I - Rstep|,
** Rstep turning r times the last step's angle a, so
**   |I - Rstep|^2 = 8 sin^2(r a / 2) <= 8 (r a / 2)^2, and a / 2 = asin(s),
**   s^2 = |prev_R - last_R|^2 / 8, asin(s) <= s / sqrt(1 - s^2) <= s / (1 - s^2);
** and (x + y)^2 <= 2 (x^2 + y^2). The threshold's side: 8 sin^2(B / 2) with
** sin(x) >= x - x^3 / 6 (B <= pi). So the sample is on course when
**   2 (|last_R - R|^2 + 8 r^2 s^2 / (1 - s^2)^2) + margin < 8 (B/2 - (B/2)^3 / 6)^2.
** The margin covers the roundings of both this and the exact path, whose
** prediction is ~1e-8 rad off where the step is ~1e-8 rad (the acos of a
** cosine near 1): 1e-6 at most in the squares. In float (SKC_POSE_FLOAT,
** u = 2^-24, entries of at most 1) each squared distance is off by ~70u
** (4e-6) absolute at most, 8 r^2 s^2 / (1 - s^2)^2 (r <= 2, s^2 < 1/2) by
** 2e-4: a margin of 1e-3; in double 1e-5. Either is small beside the
** threshold (over 0.02 for B >= SKC_SPIKE_DEG). 1 when clear; otherwise,
** and for every sample off course, the caller takes the exact test: a spike
** is always judged by it. */
static int rot_clear(const struct skc_pose_track *tr, double r, const double R[9], tier bound_rad)
{
    if (bound_rad > (tier)3.142) /* over pi: acos never exceeds it */
        return 1;
    const tier margin = (tier)(SKC_POSE_FLOAT ? 1e-3 : 1e-5);
    tier x = (tier)0.5 * (tier)bound_rad, sx = x - x * x * x * ((tier)1 / (tier)6);
    tier a2 = 0, s2 = 0;
    for (int i = 0; i < 9; i++) {
        tier l = (tier)tr->last_R[i], e = l - (tier)R[i], f = (tier)tr->prev_R[i] - l;
        a2 += e * e;
        s2 += f * f;
    }
    s2 *= (tier)0.125;
    if (s2 < (tier)0.5) {
        tier rt = (tier)r, u = 1 - s2, e2 = 8 * rt * rt * s2 / (u * u);
        if (2 * (a2 + e2) + margin < 8 * sx * sx)
            return 1;
    }
    return 0;
}

/* The spike test (see the top of this file) of p at time_s, from predict()'s
** uses, pred and r; counts a refused one's run in tr (an accepted sample
** ends the run: skc_pose_commit). */
static int is_spike(struct skc_pose_track *tr, double time_s, const struct skc_pose *p, int uses,
                    const double pred[3], double r)
{
    if (!(uses & PRED_EVEN))
        return 0;
    double dt = time_s - tr->last_time_s, dt0 = tr->last_time_s - tr->prev_time_s;
    int spike;
#if SKC_POSE_FLOAT
    /* the bounds in float (ten roundings at most), the exact ones only
    ** where the float cannot tell */
    float dtf = (float)dt, ddf = 0.5f * dtf * (dtf + (float)dt0);
    int side = fdist_side_f(p->t, pred, (float)SKC_SPIKE_M + (float)SKC_MAX_ACCEL_M_S2 * ddf, 2e-6f);
    float brf = ((float)SKC_SPIKE_DEG + (float)SKC_MAX_ANG_ACCEL_DEG_S2 * ddf) *
                (float)0.017453292519943295;
    if (side == 0) {
        spike = 1;
    } else if (side == 1 && rot_clear(tr, r, p->R, brf)) {
        spike = 0;
    } else
#endif
    {
        double dd = 0.5 * dt * (dt + dt0); /* the second difference's a -> offset */
        double bound = SKC_SPIKE_M + SKC_MAX_ACCEL_M_S2 * dd;
        double bound_rad = (SKC_SPIKE_DEG + SKC_MAX_ANG_ACCEL_DEG_S2 * dd) * 0.017453292519943295;
        spike = !dist_le(p->t, pred, bound) ||
                (!rot_clear(tr, r, p->R, (tier)bound_rad) && rot_off_exact(tr, r, p->R, bound_rad));
    }
    if (!spike || tr->spikes >= SKC_SPIKE_RUN)
        return 0;
    tr->spikes++;
    return 1;
}

enum skc_pose_verdict skc_pose_judge(struct skc_pose_track *tr, const struct skc_sample *s,
                                     struct skc_pose *out, enum skc_pose_reason *reason,
                                     struct skc_pose_accept *acc)
{
    if (!all_finite(s->t_m, 3)) {
        *reason = SKC_POSE_NONFINITE;
        return SKC_POSE_REJECT;
    }
    if (!check_rotation(s, out, reason))
        return SKC_POSE_REJECT;
    static const double origin[3] = {0.0, 0.0, 0.0};
    if (s->saturated || !dist_le(s->t_m, origin, SKC_MAX_RANGE_M)) {
        *reason = SKC_POSE_RANGE;
        return SKC_POSE_REJECT;
    }
    int timed = !nan_bits(s->time_s);
    if (timed && (!finite_bits(s->time_s) || (tr->have && s->time_s < tr->last_time_s))) {
        *reason = SKC_POSE_TIME;
        return SKC_POSE_REJECT;
    }
    double mirror[3] = {-s->t_m[0], -s->t_m[1], -s->t_m[2]};
    enum skc_pose_verdict v = SKC_POSE_ACCEPT;
    double pred[3], pr = 0.0, pending_since = 0.0;
    int uses = tr->have ? predict(tr, s->time_s, pred, &pr) : 0; /* none without stamps */
    if (!tr->have) {
        for (int i = 0; i < 3; i++)
            out->t[i] = s->t_m[i];
    } else {
        double dt = timed && !nan_bits(tr->last_time_s) ? s->time_s - tr->last_time_s : 0.0;
        double bound = 0.0; /* skc_pose_reach(tr, dt), when needed */
        int have_bound = 0;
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
        int course = uses & PRED_COURSE;
        int as_is_nearer = course ? nearer(s->t_m, mirror, pred)
                                  : nearer(s->t_m, mirror, tr->last_t);
        /* near the transmitter t and -t are nearly the same place: without a
        ** course no flip can be told there, take it as measured */
        int near = !course && dist_lt(s->t_m, origin, 0.5 * SKC_HEMI_MIN_SEP_M); /* 2 r < sep */
        /* after a gap no new flip can start (below): as measured, if it fits */
        int gap = !tr->flipped && dt > SKC_FLIP_MAX_GAP_S;
        if (within_reach(s->t_m, tr, dt, &bound, &have_bound) && (near || gap || as_is_nearer)) {
            for (int i = 0; i < 3; i++)
                out->t[i] = s->t_m[i];
        } else if (within_reach(mirror, tr, dt, &bound, &have_bound) &&
                   (tr->flipped || dt <= SKC_FLIP_MAX_GAP_S)) {
            for (int i = 0; i < 3; i++)
                out->t[i] = mirror[i];
            v = SKC_POSE_CORRECT;
            *reason = SKC_POSE_HEMISPHERE;
        } else {
            /* A jump. Several in a row that agree: the sensor is over there. */
            double pdt = timed && tr->pending > 0 ? s->time_s - tr->pending_time_s : 0.0;
            int agrees = tr->pending > 0 && dist_le(s->t_m, tr->pending_t, skc_pose_reach(NULL, pdt));
            unsigned pending = agrees ? tr->pending + 1 : 1;
            pending_since = pending == 1 ? s->time_s : tr->pending_since_s;
            int settled = timed ? pending >= SKC_REACQUIRE_SAMPLES &&
                                      s->time_s - pending_since >= SKC_REACQUIRE_S
                                : pending >= 6 * SKC_REACQUIRE_SAMPLES;
            if (!settled) {
                tr->pending = pending;
                tr->pending_since_s = pending_since;
                tr->pending_time_s = s->time_s;
                for (int i = 0; i < 3; i++)
                    tr->pending_t[i] = s->t_m[i];
                *reason = SKC_POSE_JUMP;
                return SKC_POSE_REJECT;
            }
            for (int i = 0; i < 3; i++)
                out->t[i] = s->t_m[i];
            v = SKC_POSE_CORRECT;
            *reason = SKC_POSE_REACQUIRED;
        }
    }
    int reacquired = v == SKC_POSE_CORRECT && *reason == SKC_POSE_REACQUIRED;
    int tested = tr->have && timed && !nan_bits(tr->last_time_s) && !reacquired;
    if (tested && is_spike(tr, s->time_s, out, uses, pred, pr)) {
        *reason = SKC_POSE_SPIKE;
        return SKC_POSE_REJECT;
    }
    acc->time_s = s->time_s;
    acc->pending_since_s = pending_since;
    acc->verdict = v;
    acc->reason = v == SKC_POSE_CORRECT ? *reason : SKC_POSE_REASONS;
    acc->spike_tested = tested;
    return v;
}

void skc_pose_commit(struct skc_pose_track *restrict tr, const struct skc_pose_accept *acc,
                     const struct skc_pose *restrict out)
{
    int timed = !nan_bits(acc->time_s);
    int reacquired = acc->verdict == SKC_POSE_CORRECT && acc->reason == SKC_POSE_REACQUIRED;
    if (reacquired) { /* the jumps it ends, as a refused one would have left them */
        tr->pending_since_s = acc->pending_since_s;
        tr->pending_time_s = acc->time_s;
        for (int i = 0; i < 3; i++)
            tr->pending_t[i] = out->t[i];
    }
    if (acc->spike_tested)
        tr->spikes = 0;
    /* the speed the next sample starts from; over intervals too short to
    ** measure it (repeated stamps) the last estimate stands; across a gap
    ** (a dropout, out of range) it is unknown */
    double sdt = timed && tr->have && !nan_bits(tr->last_time_s) ? acc->time_s - tr->last_time_s
                                                                : 0.0;
    if (reacquired || sdt > SKC_SPIKE_GAP_S) {
        tr->have_speed = 0;
    } else if (sdt >= SKC_SPEED_MIN_DT_S) {
        /* over this step (out->t - last_t over sdt): the step the track
        ** keeps as last and prev below, so worked out when needed */
        tr->speed_m_s = (double)NAN;
        tr->have_speed = 1;
    } else if (tr->have_speed && nan_bits(tr->speed_m_s)) {
        tr->speed_m_s = step_speed(tr); /* the step it was over is about to go */
    }
    /* element by element: a freestanding build's memcpy goes byte by byte */
    if (tr->have) {
        for (int i = 0; i < 3; i++)
            tr->prev_t[i] = tr->last_t[i];
        for (int i = 0; i < 9; i++)
            tr->prev_R[i] = tr->last_R[i];
        tr->prev_time_s = tr->last_time_s;
        tr->have2 = 1;
    }
    for (int i = 0; i < 9; i++)
        tr->last_R[i] = out->R[i];
    tr->have = 1;
    tr->pending = 0;
    tr->flipped = acc->verdict == SKC_POSE_CORRECT && acc->reason == SKC_POSE_HEMISPHERE;
    for (int i = 0; i < 3; i++)
        tr->last_t[i] = out->t[i];
    tr->last_time_s = timed ? acc->time_s : tr->last_time_s;
}

enum skc_pose_verdict skc_pose_check(struct skc_pose_track *tr, const struct skc_sample *s,
                                     struct skc_pose *out, enum skc_pose_reason *reason)
{
    struct skc_pose_accept acc;
    enum skc_pose_verdict v = skc_pose_judge(tr, s, out, reason, &acc);
    if (v != SKC_POSE_REJECT)
        skc_pose_commit(tr, &acc, out);
    return v;
}
