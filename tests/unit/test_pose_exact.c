/*
** test_pose_exact.c: skc_pose_check, which decides from squares and cheap
** bounds wherever they are clear, against the straightforward exact check
** it replaced (tools/bench/pose_ref.h: a sqrt for every distance and norm,
** acos and sin for every rotation), sample by
** sample: the same
** verdict, reason, pose to the last bit, and track state. The samples are
** random motion and adversarial ones placed at every threshold of the
** check, from a relative 1e-16 to 1e-1 either side: quaternion norm, range,
** the jump and mirror bounds, which of t and -t is nearer, the transmitter's
** neighbourhood, the spike test's position and rotation bounds, the stamps'
** ratios, and garbage.
*/
#include "testutil.h"

#include "bench/pose_ref.h"
#include "sim/rng.h"
#include "skelcal/pose.h"

/* ---- the generator ------------------------------------------------------ */

static struct skc_sim_rng rng;

static double uni(double a, double b)
{
    return a + (b - a) * skc_sim_rng_uniform(&rng);
}

static int pick(int n)
{
    return (int)(skc_sim_rng_uniform(&rng) * n) % n;
}

static void unit_vec(double v[3])
{
    double n;
    do {
        for (int i = 0; i < 3; i++)
            v[i] = uni(-1.0, 1.0);
        n = skc_v3_norm(v);
    } while (n < 0.1 || n > 1.0);
    for (int i = 0; i < 3; i++)
        v[i] /= n;
}

/* A relative offset from a threshold: exactly on it, a few roundings, or
** well away, either side. */
static double nudge(void)
{
    static const double mag[] = {0.0, 1e-16, 3e-16, 1e-15, 1e-13, 1e-12, 3e-12, 1e-10,
                                 1e-8, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1};
    double m = mag[pick((int)(sizeof mag / sizeof mag[0]))];
    return (pick(2) ? m : -m) * uni(0.5, 1.0);
}

/* The motion the samples follow: a body moving and turning smoothly. */
struct motion {
    double time_s, dt;
    double p[3], v[3];
    double R[9], w[3]; /* angular velocity, rad/s, world frame */
};

static void motion_init(struct motion *m)
{
    static const double rates[] = {1.0 / 240, 1.0 / 120, 1.0 / 30, 0.001, 0.02};
    memset(m, 0, sizeof *m);
    m->time_s = uni(0.0, 100.0);
    m->dt = rates[pick(5)];
    for (int i = 0; i < 3; i++) {
        m->p[i] = uni(-1.5, 1.5);
        m->v[i] = uni(-3.0, 3.0) * (pick(4) == 0 ? 5.0 : 1.0);
        m->w[i] = uni(-8.0, 8.0) * (pick(4) == 0 ? 4.0 : 1.0);
    }
    double ax[3];
    unit_vec(ax);
    skc_axis_angle_to_matrix(ax, uni(0.0, 3.1), m->R);
}

static void motion_step(struct motion *m, double dt)
{
    m->time_s += dt;
    for (int i = 0; i < 3; i++) {
        m->v[i] += (uni(-50.0, 50.0) - 20.0 * m->p[i] - 2.0 * m->v[i]) * dt; /* kept near */
        m->p[i] += m->v[i] * dt;
        m->w[i] += uni(-500.0, 500.0) * dt;
    }
    double wn = skc_v3_norm(m->w), R[9];
    if (wn > 0.0) {
        double ax[3] = {m->w[0] / wn, m->w[1] / wn, m->w[2] / wn}, T[9];
        skc_axis_angle_to_matrix(ax, wn * dt, T);
        skc_mat3_mul(T, m->R, R);
        skc_mat3_copy(m->R, R);
    }
}

static void quat_of(const double R[9], double q[4])
{
    skc_matrix_to_quat(R, q);
    if (pick(3) == 0) /* the same rotation, the other sign */
        for (int i = 0; i < 4; i++)
            q[i] = -q[i];
}

static void sample_of(const struct motion *m, double noise_m, double noise_rad,
                      struct skc_sample *s)
{
    memset(s, 0, sizeof *s);
    s->time_s = m->time_s;
    for (int i = 0; i < 3; i++)
        s->t_m[i] = m->p[i] + noise_m * skc_sim_rng_gauss(&rng);
    double ax[3], E[9], R[9];
    unit_vec(ax);
    skc_axis_angle_to_matrix(ax, noise_rad * skc_sim_rng_gauss(&rng), E);
    skc_mat3_mul(m->R, E, R);
    s->form = SKC_ROT_QUAT;
    quat_of(R, s->q);
}

/* What the reference's spike test would predict for a sample at time_s on
** tr: position and rotation, and both bounds; 0 where it does not test. */
static int spike_bounds(const struct skc_pose_track *tr, double time_s, double pred[3],
                        double Rpred[9], double *bound, double *bound_rad)
{
    if (!tr->have || isnan(tr->last_time_s) || !ref_predict(tr, time_s, 1, pred))
        return 0;
    double dt = time_s - tr->last_time_s, dt0 = tr->last_time_s - tr->prev_time_s;
    double r = dt / dt0, dd = 0.5 * dt * (dt + dt0);
    *bound = SKC_SPIKE_M + SKC_MAX_ACCEL_M_S2 * dd;
    *bound_rad = (SKC_SPIKE_DEG + SKC_MAX_ANG_ACCEL_DEG_S2 * dd) * 0.017453292519943295;
    skc_pose_predict_rotation(tr, r, Rpred);
    return 1;
}

/* The next interval: mostly the rate, sometimes at or about the spike
** test's ratio limits (a quarter, twice), repeated, a gap, or backwards. */
static double next_dt(const struct motion *m, const struct skc_pose_track *tr)
{
    double dt0 = tr->have2 ? tr->last_time_s - tr->prev_time_s : m->dt;
    if (!(dt0 > 0.0 && dt0 < 0.05))
        dt0 = m->dt;
    switch (pick(16)) {
    case 0:
        return dt0 * 2.0 * (1.0 + nudge());
    case 1:
        return dt0 * 0.25 * (1.0 + nudge());
    case 2:
        return 0.0;
    case 3:
        return SKC_SPIKE_GAP_S * (1.0 + nudge());
    case 4:
        return SKC_FLIP_MAX_GAP_S * (1.0 + nudge());
    case 5:
        return SKC_SPEED_MIN_DT_S * (1.0 + nudge());
    case 6:
        return m->dt * uni(0.5, 1.5);
    default:
        return m->dt;
    }
}

struct tally {
    unsigned long n, verdict[3], reason[SKC_POSE_REASONS];
};

/* skc_pose_check's two halves on a copy of a (before the check): judging
** an accepted sample leaves the track as it was to the bit, and the commit
** then gives what skc_pose_check gives (a: after it); a refused one changes
** the track as skc_pose_check does. */
static void halves(const struct skc_pose_track *before, const struct skc_pose_track *a,
                   const struct skc_sample *s, enum skc_pose_verdict va,
                   const struct skc_pose *pa, unsigned long n)
{
    struct skc_pose_track c = *before;
    struct skc_pose pc;
    struct skc_pose_accept acc;
    enum skc_pose_reason rc = SKC_POSE_REASONS;
    memset(&pc, 0, sizeof pc);
    enum skc_pose_verdict vc = skc_pose_judge(&c, s, &pc, &rc, &acc);
    int kept = memcmp(&c, before, sizeof c) == 0;
    if (vc != SKC_POSE_REJECT)
        skc_pose_commit(&c, &acc, &pc);
    if (vc != va || (vc != SKC_POSE_REJECT && !kept) || memcmp(&pc, pa, sizeof pc) != 0 ||
        memcmp(&c, a, sizeof c) != 0) {
        print_error("sample %lu: judge + commit: verdict %d / %d, track %s while judged, "
                    "then %s\n", n, (int)vc, (int)va, kept ? "kept" : "changed",
                    memcmp(&c, a, sizeof c) ? "differs" : "same");
        fail();
    }
}

/* One sample through both; everything they give and keep must agree. */
static void both(struct skc_pose_track *a, struct skc_pose_track *b, const struct skc_sample *s,
                 struct tally *t)
{
    struct skc_pose_track before = *a;
    struct skc_pose pa, pb;
    memset(&pa, 0, sizeof pa);
    memset(&pb, 0, sizeof pb);
    enum skc_pose_reason ra = SKC_POSE_REASONS, rb = SKC_POSE_REASONS;
    enum skc_pose_verdict va = skc_pose_check(a, s, &pa, &ra);
    enum skc_pose_verdict vb = ref_pose_check(b, s, &pb, &rb);
    halves(&before, a, s, va, &pa, t->n);
    /* the check leaves the speed over the last step to be worked out when
    ** needed (pose.h): compared as worked out, to the bit; without a speed
    ** (have_speed 0) the field is not read, and the reference's holds an
    ** older speed the check may never have worked out */
    struct skc_pose_track ae = *a;
    ae.speed_m_s = ae.have_speed ? skc_pose_speed(a) : b->speed_m_s;
    if (va != vb || ra != rb || memcmp(&pa, &pb, sizeof pa) != 0 ||
        memcmp(&ae, b, sizeof *a) != 0) {
        print_error("sample %lu: verdict %d / %d (reference), reason %s / %s; pose %s; "
                    "track %s\n",
                    t->n, (int)va, (int)vb, skc_pose_reason_str(ra), skc_pose_reason_str(rb),
                    memcmp(&pa, &pb, sizeof pa) ? "differs" : "same",
                    memcmp(&ae, b, sizeof *a) ? "differs" : "same");
        fail();
    }
    t->n++;
    t->verdict[va]++;
    if (va != SKC_POSE_ACCEPT)
        t->reason[ra]++;
}

static void run(uint64_t seed, long samples, struct tally *t)
{
    skc_sim_rng_seed(&rng, seed, 0, 0);
    struct skc_pose_track a, b;
    struct motion m;
    for (long k = 0; k < samples; k++) {
        if (k % 400 == 0) { /* a new track now and then */
            memset(&a, 0, sizeof a);
            memset(&b, 0, sizeof b);
            skc_pose_track_init(&a);
            skc_pose_track_init(&b);
            motion_init(&m);
        }
        double dt = next_dt(&m, &b);
        motion_step(&m, dt);
        struct skc_sample s;
        double noise_m = pick(2) ? 0.0018 : 0.0, noise_rad = pick(2) ? 0.0087 : 0.0;
        sample_of(&m, noise_m, noise_rad, &s);
        double pred[3], Rpred[9], bound, bound_rad, u[3];
        int kind = pick(24);
        switch (kind) {
        case 0: case 1: case 2: /* the rotation on the spike bound */
            if (spike_bounds(&b, s.time_s, pred, Rpred, &bound, &bound_rad)) {
                double E[9], R[9];
                unit_vec(u);
                skc_axis_angle_to_matrix(u, bound_rad * (1.0 + nudge()), E);
                if (pick(2))
                    skc_mat3_mul(Rpred, E, R);
                else
                    skc_mat3_mul(E, Rpred, R);
                quat_of(R, s.q);
                if (pick(2))
                    skc_v3_copy(s.t_m, pred);
            }
            break;
        case 3: case 4: /* the position on the spike bound */
            if (spike_bounds(&b, s.time_s, pred, Rpred, &bound, &bound_rad)) {
                unit_vec(u);
                for (int i = 0; i < 3; i++)
                    s.t_m[i] = pred[i] + u[i] * bound * (1.0 + nudge());
                if (pick(2))
                    quat_of(Rpred, s.q);
            }
            break;
        case 5: case 6: /* on the jump bound, as is or mirrored */
            if (b.have) {
                double dtl = isnan(b.last_time_s) ? 0.0 : s.time_s - b.last_time_s;
                double reach = skc_pose_reach(&b, dtl > 0.0 ? dtl : 0.0);
                unit_vec(u);
                double sign = pick(2) ? 1.0 : -1.0;
                for (int i = 0; i < 3; i++)
                    s.t_m[i] = sign * (b.last_t[i] + u[i] * reach * (1.0 + nudge()));
            }
            break;
        case 7: /* a mirrored sample: a hemisphere flip */
            for (int i = 0; i < 3; i++)
                s.t_m[i] = -s.t_m[i];
            break;
        case 8: { /* t and -t equally near the course: t across it */
            double c[3];
            if (b.have2 && ref_predict(&b, s.time_s, 0, pred))
                skc_v3_copy(c, pred);
            else
                skc_v3_copy(c, b.last_t);
            double cn = skc_v3_norm(c);
            if (cn > 0.0) {
                double along = skc_v3_dot(s.t_m, c) / (cn * cn);
                for (int i = 0; i < 3; i++)
                    s.t_m[i] -= c[i] * along * (1.0 - nudge() * 1e-3);
            }
            break;
        }
        case 9: { /* the quaternion's norm on its tolerance */
            double f = (pick(2) ? 1.0 + SKC_QUAT_NORM_TOL : 1.0 - SKC_QUAT_NORM_TOL) *
                       (1.0 + nudge());
            for (int i = 0; i < 4; i++)
                s.q[i] *= f;
            break;
        }
        case 10: { /* on the range limit, or by the transmitter */
            double lim = pick(2) ? SKC_MAX_RANGE_M : 0.5 * SKC_HEMI_MIN_SEP_M;
            double n = skc_v3_norm(s.t_m);
            if (n > 0.0)
                for (int i = 0; i < 3; i++)
                    s.t_m[i] *= lim * (1.0 + nudge()) / n;
            if (lim < 1.0 && pick(2)) { /* a track there */
                for (int i = 0; i < 3; i++)
                    m.p[i] = s.t_m[i];
            }
            break;
        }
        case 11: /* no stamps */
            s.time_s = NAN;
            break;
        case 12: { /* garbage */
            switch (pick(7)) {
            case 0: s.t_m[pick(3)] = NAN; break;
            case 1: s.q[pick(4)] = INFINITY; break;
            case 2: s.time_s = -INFINITY; break;
            case 3: s.time_s -= uni(0.0, 0.1); break;
            case 4: s.saturated = 1; break;
            case 5: memset(s.q, 0, sizeof s.q); break;
            default: s.form = (enum skc_rot_form)7; break;
            }
            break;
        }
        case 13: case 14: { /* a matrix, quantised as the trackers send it, or
                            ** on the orthonormality bound, or reflected */
            double R[9];
            skc_quat_to_matrix(s.q, R);
            s.form = SKC_ROT_MATRIX;
            int how = pick(4);
            for (int i = 0; i < 9; i++)
                s.R[i] = how == 0 ? R[i] : round(R[i] * 8192) / 8192;
            if (how == 2)
                s.R[pick(9)] += SKC_ORTHO_TOL * 0.5 * (1.0 + nudge()) * (pick(2) ? 1 : -1);
            if (how == 3 && pick(4) == 0)
                for (int i = 0; i < 3; i++)
                    s.R[3 * i] = -s.R[3 * i];
            break;
        }
        case 15: /* carried elsewhere */
            for (int i = 0; pick(8) == 0 && i < 3; i++)
                m.p[i] = uni(-1.5, 1.5);
            break;
        default: /* on course */
            break;
        }
        both(&a, &b, &s, t);
    }
}

static void test_same_decisions_as_the_exact_check(void **state)
{
    (void)state;
    struct tally t;
    memset(&t, 0, sizeof t);
    for (uint64_t seed = 1; seed <= 8; seed++)
        run(seed, 250000, &t);
    printf("    SKC_POSE_FLOAT=%d, %lu samples: accepted %lu, corrected %lu, rejected %lu;",
           SKC_POSE_FLOAT, t.n, t.verdict[0],
           t.verdict[1], t.verdict[2]);
    for (int r = 0; r < SKC_POSE_REASONS; r++)
        if (t.reason[r])
            printf(" %s %lu", skc_pose_reason_str((enum skc_pose_reason)r), t.reason[r]);
    printf("\n");
    /* every outcome was reached, so every threshold was met from both sides */
    assert_true(t.verdict[SKC_POSE_ACCEPT] > t.n / 4);
    static const enum skc_pose_reason seen[] = {
        SKC_POSE_NONFINITE, SKC_POSE_QUAT_NORM, SKC_POSE_NOT_ROTATION, SKC_POSE_RANGE,
        SKC_POSE_JUMP,      SKC_POSE_TIME,      SKC_POSE_HEMISPHERE,   SKC_POSE_REACQUIRED,
        SKC_POSE_SPIKE};
    for (size_t i = 0; i < sizeof seen / sizeof seen[0]; i++)
        assert_true(t.reason[seen[i]] > 100);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_decisions_as_the_exact_check),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
