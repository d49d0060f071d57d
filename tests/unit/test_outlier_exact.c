/*
** test_outlier_exact.c: the joint judging of src/outlier.c, which decides
** from squares (and in float where the FPU has no double) and computes each
** residual once, makes exactly the decisions of the plain test, one sqrt per
** residual and rule: skc_outlier_far_sq against skc_outlier_far on random
** and near-threshold squares, and skc_outlier_frame against the plain
** judging (below, from the rule's statement in skelcal/outlier.h) frame by
** frame on random trees and poses whose residuals sit at, and a few
** roundings or float errors either side of, every bound; a held frame's
** score (its worst ratio found by the squares) against the plain one, on
** frames whose worst ratios tie within roundings. Built on the host
** (double) and again with the float tier (make test-float).
*/
#include "testutil.h"

#include "skelcal/outlier.h"
#include "skelcal/rot.h"

static uint64_t rng = 0x243f6a8885a308d3u;

static uint64_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

/* uniform in [0, 1) */
static double uni(void)
{
    return (double)(next() >> 11) * 0x1.0p-53;
}

/* ---- the plain judging: every residual by skc_joint_residual (its sqrt),
** every bound by skc_outlier_far, as many times as each rule reads it ---- */

static void ref_across(const int *parent, const struct skc_joint *joint,
                       const struct skc_pose *pose, int s, int k, const double **in_s, double w[3])
{
    int nb = k == s ? parent[k] : k;
    const double *p_nb = k == s ? joint[k].l : joint[k].c;
    *in_s = k == s ? joint[k].c : joint[k].l;
    skc_mat3_apply(pose[nb].R, p_nb, w);
    for (int a = 0; a < 3; a++)
        w[a] += pose[nb].t[a];
}

static int ref_agree(const int *parent, const struct skc_joint *joint, const struct skc_pose *pose,
                     int s, int a, int b)
{
    const double *pa, *pb;
    double wa[3], wb[3], d = 0.0, l = 0.0;
    ref_across(parent, joint, pose, s, a, &pa, wa);
    ref_across(parent, joint, pose, s, b, &pb, wb);
    for (int i = 0; i < 3; i++) {
        d += (wa[i] - wb[i]) * (wa[i] - wb[i]);
        l += (pa[i] - pb[i]) * (pa[i] - pb[i]);
    }
    double tol = SKC_OUTLIER_K_ALL * (joint[a].rms_m + joint[b].rms_m) + SKC_OUTLIER_FLOOR_M;
    return fabs(sqrt(d) - sqrt(l)) <= tol;
}

static double ref_r(const struct skc_joint *joint, const struct skc_pose *pose, const int *parent,
                    int k)
{
    double e[3];
    return skc_joint_residual(&joint[k], &pose[k], &pose[parent[k]], e);
}

static uint64_t ref_suspects(int n, const int *parent, const struct skc_joint *joint,
                             uint64_t settled, uint64_t ok, const struct skc_pose *pose,
                             uint64_t *judged_out)
{
    const uint64_t one = 1;
    uint64_t judged = 0, fits = 0;
    double q[SKC_MAX_SENSORS];
    for (int k = 0; k < n; k++) {
        int p = parent[k];
        if (p < 0 || !(settled & one << k) || !(ok & one << k) || !(ok & one << p) ||
            !isfinite(joint[k].rms_m))
            continue;
        double r = ref_r(joint, pose, parent, k);
        judged |= one << k;
        if (!skc_outlier_far(&joint[k], r, SKC_OUTLIER_K_ALL))
            fits |= one << k;
        q[k] = (r - SKC_OUTLIER_FLOOR_M) / joint[k].rms_m;
    }
    uint64_t off = 0;
    for (int s = 0; s < n; s++) {
        int mine = 0, all_off = 1, confirmed = 0, first = -1;
        double qq = 0.0;
        for (int k = 0; k < n && all_off; k++) {
            if (!(judged & one << k) || (k != s && parent[k] != s))
                continue;
            mine++;
            if (first < 0)
                first = k;
            else if (!confirmed)
                confirmed = ref_agree(parent, joint, pose, s, first, k);
            all_off = !(fits & one << k);
            qq += q[k] > 0.0 ? q[k] * q[k] : 0.0;
            int nb = k == s ? parent[k] : k;
            for (int m = 0; m < n && !confirmed; m++)
                if (m != k && (fits & one << m) && (m == nb || parent[m] == nb))
                    confirmed = 1;
        }
        if (mine > 0 && all_off && qq > SKC_OUTLIER_K * SKC_OUTLIER_K && confirmed)
            off |= one << s;
    }
    *judged_out = judged;
    return off;
}

static uint64_t ref_frame(struct skc_outlier *o, int n, const int *parent,
                          const struct skc_joint *joint, uint64_t settled, uint64_t ok,
                          const struct skc_pose *pose)
{
    const uint64_t one = 1;
    uint64_t judged, sus = ref_suspects(n, parent, joint, settled, ok, pose, &judged), off = 0;
    for (int s = 0; s < n; s++) {
        int mine = 0, fit = 0;
        for (int k = 0; k < n; k++)
            if ((judged & one << k) && (k == s || parent[k] == s)) {
                mine = 1;
                fit |= !skc_outlier_far(&joint[k], ref_r(joint, pose, parent, k),
                                        SKC_OUTLIER_K_ALL);
            }
        if (sus & one << s) {
            if (o->run[s] < SKC_OUTLIER_RUN)
                off |= one << s;
            if (o->run[s] < UINT32_MAX)
                o->run[s]++;
        } else if (mine && fit) {
            o->run[s] = 0;
        }
    }
    o->held_out = 0;
    for (int k = 0; k < n; k++) {
        int p = parent[k];
        if (!(judged & one << k) || (off & (one << k | one << p)))
            continue;
        if (skc_outlier_far(&joint[k], ref_r(joint, pose, parent, k), SKC_OUTLIER_K_JOINT)) {
            if (o->j_run[k] < SKC_OUTLIER_RUN) {
                o->held_out |= one << k;
                o->joint_frames++;
            }
            if (o->j_run[k] < UINT32_MAX)
                o->j_run[k]++;
        } else {
            o->j_run[k] = 0;
        }
    }
    return off;
}

/* A residual near bound b: at it, within a few roundings, within the float
** tier's margins, or well inside or outside. */
static double near_bound(double b)
{
    switch (next() % 8) {
    case 0:
        return b;
    case 1:
        return b * (1.0 + ((double)(next() % 65) - 32.0) * 0x1.0p-52);
    case 2:
        return b * (1.0 + (uni() - 0.5) * 4e-12);
    case 3:
        return b * (1.0 + (uni() - 0.5) * 4e-6);
    case 4:
        return b * (1.0 + (uni() - 0.5) * 1e-4);
    case 5:
        return b * uni();
    case 6:
        return b * (1.0 + 3.0 * uni());
    default:
        return b * (1.0 + (uni() - 0.5) * 0.1);
    }
}

static void test_far_sq(void **state)
{
    (void)state;
    const double ks[3] = {SKC_OUTLIER_K_ALL, SKC_OUTLIER_K_JOINT, SKC_OUTLIER_K};
    struct skc_joint j;
    memset(&j, 0, sizeof j);
    long near = 0, far = 0;
    for (int i = 0; i < 2000000; i++) {
        j.rms_m = i % 1000 == 0 ? 0.0 : pow(10.0, -6.0 + 5.0 * uni());
        double k = ks[i % 3], b = k * j.rms_m + SKC_OUTLIER_FLOOR_M;
        double r = near_bound(b), r2 = r * r;
        /* squares a few ulps from b^2 too (r itself need not be a double) */
        if (i % 4 == 1)
            r2 = b * b * (1.0 + ((double)(next() % 33) - 16.0) * 0x1.0p-53);
        int want = skc_outlier_far(&j, sqrt(r2), k), got = skc_outlier_far_sq(&j, r2, k);
        if (want != got) {
            print_error("r2 %.17g rms %.17g k %g: far %d, from the square %d\n", r2, j.rms_m, k,
                        want, got);
            fail();
        }
        near += fabs(sqrt(r2) - b) <= 1e-12 * b;
        far += want;
    }
    /* the odd ones: NaN, Inf, 0, subnormal, a bound too wide for squares */
    const double odd[] = {(double)NAN, (double)INFINITY, 0.0, 4.9e-324, 1e-310, 1e300, -1.0};
    const double rms[] = {0.001, (double)INFINITY, (double)NAN, 1e120, 1e-200, 0.0};
    for (size_t a = 0; a < sizeof odd / sizeof odd[0]; a++)
        for (size_t m = 0; m < sizeof rms / sizeof rms[0]; m++) {
            j.rms_m = rms[m];
            assert_int_equal(skc_outlier_far_sq(&j, odd[a], SKC_OUTLIER_K),
                             skc_outlier_far(&j, sqrt(odd[a]), SKC_OUTLIER_K));
        }
    print_message("far from the square: 2000000 residuals, %ld far, %ld within 1e-12 of "
                  "the bound\n",
                  far, near);
    assert_true(near > 10000 && far > 100000);
}

#define NS 10

static int parent[NS];
static struct skc_joint joint[NS];
static struct skc_pose pose[NS];

/* a new tree and fit */
static void new_fit(void)
{
    memset(joint, 0, sizeof joint);
    parent[0] = -1;
    for (int k = 1; k < NS; k++) {
        parent[k] = (int)(next() % (uint64_t)k);
        joint[k].type = SKC_JOINT_BALL;
        for (int a = 0; a < 3; a++) {
            joint[k].c[a] = 0.4 * (uni() - 0.5);
            joint[k].l[a] = 0.4 * (uni() - 0.5);
        }
        joint[k].rms_m = pow(10.0, -4.0 + 2.0 * uni());
    }
}

/* The root anywhere in a 4 m room, each child placed so that its joint's
** residual is len(k), then one of the bounds' neighbourhood (len NULL). */
static void new_poses(double (*len)(int k))
{
    const double ks[3] = {SKC_OUTLIER_K_ALL, SKC_OUTLIER_K_JOINT, SKC_OUTLIER_K};
    for (int k = 0; k < NS; k++) {
        double v[3] = {6.0 * (uni() - 0.5), 6.0 * (uni() - 0.5), 6.0 * (uni() - 0.5)};
        skc_rotvec_to_matrix(v, pose[k].R);
        if (k == 0) {
            for (int a = 0; a < 3; a++)
                pose[0].t[a] = 4.0 * (uni() - 0.5);
            continue;
        }
        int p = parent[k];
        double b = ks[next() % 3] * joint[k].rms_m + SKC_OUTLIER_FLOOR_M;
        double r = len ? len(k) : near_bound(b), u[3], n2 = 0.0, pl[3], pc[3];
        if (!len && next() % 5 == 0)
            r = 0.5 * joint[k].rms_m * uni();
        for (int a = 0; a < 3; a++) {
            u[a] = uni() - 0.5;
            n2 += u[a] * u[a];
        }
        skc_mat3_apply(pose[p].R, joint[k].l, pl);
        skc_mat3_apply(pose[k].R, joint[k].c, pc);
        for (int a = 0; a < 3; a++)
            pose[k].t[a] = pl[a] + pose[p].t[a] - pc[a] + r * u[a] / sqrt(n2);
    }
}

static void test_frames(void **state)
{
    (void)state;
    static struct skc_outlier o, r;
    skc_outlier_init(&o);
    skc_outlier_init(&r);
    uint64_t offs = 0, held = 0;
    for (int f = 0; f < 200000; f++) {
        /* a new tree and fit every 50 frames, kept between (the runs) */
        if (f % 50 == 0)
            new_fit();
        uint64_t ok = ~(uint64_t)0, settled = ~(uint64_t)0;
        if (next() % 4 == 0)
            ok &= ~((uint64_t)1 << (next() % NS));
        if (next() % 4 == 0)
            settled &= ~((uint64_t)1 << (next() % NS));
        new_poses(NULL);
        uint64_t want = ref_frame(&r, NS, parent, joint, settled, ok, pose);
        uint64_t got = skc_outlier_frame(&o, NS, parent, joint, settled, ok, pose);
        if (want != got || r.held_out != o.held_out || r.joint_frames != o.joint_frames ||
            memcmp(r.run, o.run, sizeof r.run) || memcmp(r.j_run, o.j_run, sizeof r.j_run)) {
            print_error("frame %d: refused %llx, plain %llx; held out %llx, plain %llx\n", f,
                        (unsigned long long)got, (unsigned long long)want,
                        (unsigned long long)o.held_out, (unsigned long long)r.held_out);
            fail();
        }
        offs += (uint64_t)__builtin_popcountll(want);
        held += (uint64_t)__builtin_popcountll(r.held_out);
    }
    print_message("200000 frames of %d sensors (float tier %d): %llu samples refused, %llu "
                  "joints held out, as the plain judging\n",
                  NS, SKC_OUTLIER_FLOAT, (unsigned long long)offs, (unsigned long long)held);
    assert_true(offs > 1000 && held > 1000);
}

/* a held frame's score: ratios all near one value (ties within roundings) */
static double tie;
static double tied_len(int k)
{
    double b = joint[k].rms_m + SKC_OUTLIER_FLOOR_M;
    switch (next() % 4) {
    case 0:
        return tie * b;
    case 1:
        return tie * b * (1.0 + ((double)(next() % 17) - 8.0) * 0x1.0p-52);
    case 2:
        return tie * b * (1.0 + (uni() - 0.5) * 1e-11);
    default:
        return tie * b * uni();
    }
}

static void test_held_score(void **state)
{
    (void)state;
    static struct skc_outlier o;
    skc_outlier_init(&o);
    const uint64_t one = 1;
    long ties = 0;
    for (int f = 0; f < 100000; f++) {
        if (f % 20 == 0)
            new_fit();
        tie = pow(10.0, -3.0 + 4.0 * uni());
        new_poses(tied_len);
        uint64_t ok = ~(uint64_t)0 >> (64 - NS), judge = ok;
        if (next() % 3 == 0)
            judge &= ~(one << (next() % NS));
        /* the plain score: the worst ratio of a residual to its joint's rms
        ** plus the floor, each by its sqrt, over the joints with a sensor
        ** to judge */
        double want = -1.0, second = -1.0;
        for (int k = 1; k < NS; k++) {
            int p = parent[k];
            if (!((judge & one << k) || (judge & one << p)))
                continue;
            double q = ref_r(joint, pose, parent, k) / (joint[k].rms_m + SKC_OUTLIER_FLOOR_M);
            if (q >= want) {
                second = want;
                want = q;
            } else if (q > second) {
                second = q;
            }
        }
        ties += second >= want * (1.0 - 1e-11);
        o.n_held = 0;
        skc_outlier_hold(&o, (uint64_t)f, NS, parent, joint, ok, judge, 0, pose, NULL, (double)NAN);
        if (memcmp(&o.held[0].score, &want, sizeof want)) {
            print_error("frame %d: score %.17g, plain %.17g\n", f, o.held[0].score, want);
            fail();
        }
    }
    print_message("held scores: 100000 frames as the plain score, %ld with the worst two "
                  "within 1e-11\n",
                  ties);
    assert_true(ties > 10000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_far_sq),
        cmocka_unit_test(test_frames),
        cmocka_unit_test(test_held_score),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
