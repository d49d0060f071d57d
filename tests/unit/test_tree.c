/* test_tree.c: minimum spanning trees, centres, given parents, re-rooting. */
#include "testutil.h"

#include "sim/rng.h"
#include "skelcal/joint.h"
#include "skelcal/pose.h"
#include "skelcal/tree.h"

#define INF ((double)INFINITY)

static void weights_from_edges(int n, const int (*e)[2], const double *w, int ne, double *W)
{
    for (int i = 0; i < n * n; i++)
        W[i] = 10.0 + i % 7; /* every non-edge heavier than every edge */
    for (int k = 0; k < ne; k++) {
        W[e[k][0] * n + e[k][1]] = W[e[k][1] * n + e[k][0]] = w[k];
    }
}

static void test_mst_recovers_a_tree(void **state)
{
    (void)state;
    /* a chain 0-1-2-3-4 and a branch 2-5 */
    static const int e[5][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {2, 5}};
    static const double w[5] = {1, 2, 3, 4, 5};
    double W[36];
    weights_from_edges(6, e, w, 5, W);
    struct skc_tree t;
    assert_int_equal(skc_tree_mst(6, W, 0, &t), SKC_OK);
    int want[6] = {-1, 0, 1, 2, 3, 2};
    for (int i = 0; i < 6; i++)
        assert_int_equal(t.parent[i], want[i]);
    assert_int_equal(t.root, 0);
    assert_int_equal(t.components, 1);
    /* every body after its parent in order[] */
    int pos[6];
    for (int k = 0; k < 6; k++)
        pos[t.order[k]] = k;
    for (int i = 0; i < 6; i++)
        if (t.parent[i] >= 0)
            assert_true(pos[t.parent[i]] < pos[i]);
    /* rooted at the centre: 2 (eccentricity 2) */
    assert_int_equal(skc_tree_mst(6, W, -1, &t), SKC_OK);
    assert_int_equal(t.root, 2);
    assert_int_equal(t.parent[1], 2);
    assert_int_equal(t.parent[0], 1);
    assert_int_equal(skc_tree_centre(&t, 0), 2);
    /* re-rooted at 4 */
    assert_int_equal(skc_tree_reroot(&t, 4), SKC_OK);
    assert_int_equal(t.parent[4], -1);
    assert_int_equal(t.parent[3], 4);
    assert_int_equal(t.parent[2], 3);
    assert_int_equal(skc_tree_reroot(&t, 9), SKC_ERR_ARG);
}

static void test_unreachable_bodies_root_their_own_trees(void **state)
{
    (void)state;
    double W[16];
    for (int i = 0; i < 16; i++)
        W[i] = INF;
    W[0 * 4 + 1] = W[1 * 4 + 0] = 1.0;
    W[2 * 4 + 3] = W[3 * 4 + 2] = 1.0;
    struct skc_tree t;
    assert_int_equal(skc_tree_mst(4, W, 2, &t), SKC_OK);
    assert_int_equal(t.components, 2);
    assert_int_equal(t.root, 2);
    assert_int_equal(t.component[2], 0);
    assert_int_equal(t.component[3], 0);
    assert_int_equal(t.component[0], 1);
    assert_int_equal(t.parent[3], 2);
    assert_true((t.parent[0] == -1) != (t.parent[1] == -1));
    /* none connected at all */
    for (int i = 0; i < 16; i++)
        W[i] = INF;
    assert_int_equal(skc_tree_mst(4, W, -1, &t), SKC_OK);
    assert_int_equal(t.components, 4);
    for (int i = 0; i < 4; i++)
        assert_int_equal(t.parent[i], -1);
    assert_int_equal(skc_tree_mst(0, W, -1, &t), SKC_ERR_ARG);
    assert_int_equal(skc_tree_mst(4, W, 4, &t), SKC_ERR_ARG);
}

static void test_from_parents(void **state)
{
    (void)state;
    struct skc_tree t;
    int ok[4] = {1, -1, 1, 0};
    assert_int_equal(skc_tree_from_parents(4, ok, &t), SKC_OK);
    assert_int_equal(t.root, 1);
    assert_int_equal(t.order[0], 1);
    int cycle[4] = {1, 2, 0, -1};
    assert_int_equal(skc_tree_from_parents(4, cycle, &t), SKC_ERR_ARG);
    int self[3] = {-1, 1, 0};
    assert_int_equal(skc_tree_from_parents(3, self, &t), SKC_ERR_ARG);
    int none[2] = {1, 0};
    assert_int_equal(skc_tree_from_parents(2, none, &t), SKC_ERR_ARG);
    int range[2] = {-1, 5};
    assert_int_equal(skc_tree_from_parents(2, range, &t), SKC_ERR_ARG);
    int forest[4] = {-1, 0, -1, 2};
    assert_int_equal(skc_tree_from_parents(4, forest, &t), SKC_OK);
    assert_int_equal(t.components, 2);
    assert_int_equal(t.component[3], 1);
}

/* ---- robust inference: sensor floors, motion-weighted evidence ---------- */

static void test_floor_share_zero_is_the_plain_tree(void **state)
{
    (void)state;
    uint64_t z = 7;
    double W[64];
    for (int round = 0; round < 50; round++) {
        for (int i = 0; i < 8; i++)
            for (int j = 0; j <= i; j++) {
                double v = i == j ? INF : skc_rng_uniform64(&z);
                W[i * 8 + j] = W[j * 8 + i] = v;
            }
        struct skc_tree a, b;
        assert_int_equal(skc_tree_mst(8, W, round % 3 - 1, &a), SKC_OK);
        assert_int_equal(skc_tree_mst_floor(8, W, 0.0, round % 3 - 1, &b), SKC_OK);
        for (int i = 0; i < 8; i++)
            assert_int_equal(a.parent[i], b.parent[i]);
    }
    struct skc_tree t;
    assert_int_equal(skc_tree_mst_floor(8, W, -1.0, 0, &t), SKC_ERR_ARG);
    assert_int_equal(skc_tree_mst_floor(0, W, 1.0, 0, &t), SKC_ERR_ARG);
}

static void test_floor_keeps_a_noisy_hub(void **state)
{
    (void)state;
    /* hub 0 (a loose sensor: every joint of it 20-22 mm), leaves 1, 2, 3 with
    ** clean children 4, 5, 6 (5 mm); a false leaf-leaf pair 1-2 at 18 mm is
    ** lighter than the true 0-2: the plain tree parents 2 to 1 */
    static const int e[9][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 4}, {2, 5}, {3, 6}, {1, 2}, {1, 3}, {2, 3}};
    static const double w[9] = {20, 22, 21, 5, 5, 5, 18, 30, 30};
    double W[49];
    for (int i = 0; i < 49; i++)
        W[i] = 100.0;
    for (int k = 0; k < 9; k++)
        W[e[k][0] * 7 + e[k][1]] = W[e[k][1] * 7 + e[k][0]] = w[k];
    struct skc_tree t;
    assert_int_equal(skc_tree_mst(7, W, 0, &t), SKC_OK);
    assert_int_equal(t.parent[2], 1);
    assert_int_equal(skc_tree_mst_floor(7, W, SKC_TREE_FLOOR_SHARE, 0, &t), SKC_OK);
    static const int want[7] = {-1, 0, 0, 0, 1, 2, 3};
    for (int i = 0; i < 7; i++)
        assert_int_equal(t.parent[i], want[i]);
    /* unreachable bodies still root trees of their own */
    for (int i = 0; i < 49; i++)
        W[i] = INF;
    W[0 * 7 + 1] = W[1 * 7 + 0] = 1.0;
    assert_int_equal(skc_tree_mst_floor(7, W, 1.0, 0, &t), SKC_OK);
    assert_int_equal(t.components, 6);
    assert_int_equal(t.parent[1], 0);
}

/* Two bodies: b moves through the world, a turns relative to b about the
** point l (in b) = c (in a) by amp_rad, plus a wobble: the joint point of a
** is displaced by `off` (in a's frame) times wob(t). Frames k0..k1-1 at 120 Hz
** are added to p (a first, b second). */
static void two_bodies(struct skc_pair *p, int k0, int k1, double amp_rad, const double c[3],
                       const double l[3], const double off[3], double wob)
{
    for (int k = k0; k < k1; k++) {
        double t = k / 120.0, Rb[9], Rr[9], Ra[9], ax[3] = {0.3, 1.0, 0.2};
        double n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        for (int i = 0; i < 3; i++)
            ax[i] /= n;
        skc_axis_angle_to_matrix(ax, 0.4 * sin(0.7 * t), Rb);
        double e1[3] = {1, 0, 0}, e2[3] = {0, 1, 0}, R1[9], R2[9];
        skc_axis_angle_to_matrix(e1, amp_rad * sin(2.1 * t), R1);
        skc_axis_angle_to_matrix(e2, amp_rad * cos(1.3 * t + 0.4), R2);
        skc_mat3_mul(R1, R2, Rr);
        skc_mat3_mul(Rb, Rr, Ra);
        double tb[3] = {0.5 + 0.2 * sin(0.3 * t), 0.1 * cos(0.5 * t), 0.2};
        double cc[3], pa[3], pb[3];
        for (int i = 0; i < 3; i++)
            cc[i] = c[i] + off[i] * wob * sin(5.0 * t);
        skc_mat3_apply(Ra, cc, pa);
        skc_mat3_apply(Rb, l, pb);
        struct skc_pose A, B;
        memcpy(A.R, Ra, sizeof A.R);
        memcpy(B.R, Rb, sizeof B.R);
        for (int i = 0; i < 3; i++) {
            A.t[i] = pb[i] + tb[i] - pa[i];
            B.t[i] = tb[i];
        }
        skc_pair_add(p, &A, &B);
    }
}

static void test_evidence_weighs_motion(void **state)
{
    (void)state;
    static const double c[3] = {0.05, -0.1, 0.2}, l[3] = {-0.1, 0.05, -0.15};
    static const double zero[3] = {0, 0, 0}, off[3] = {0.0, 0.02, 0.0};
    struct skc_tree_evidence ev;
    struct skc_pair run;
    double w;
    /* empty, and too few frames: no weight */
    skc_tree_evidence_reset(&ev);
    skc_pair_reset(&run);
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w), SKC_OK);
    assert_true(isinf(w));
    two_bodies(&run, 0, SKC_MIN_FRAMES - 1, 0.6, c, l, zero, 0.0);
    skc_tree_evidence_close(&ev, &run); /* too short: stays open */
    assert_int_equal(ev.mark.n, 0);
    /* an exact joint: weight ~0 however it is cut into blocks */
    two_bodies(&run, SKC_MIN_FRAMES - 1, 600, 0.6, c, l, zero, 0.0);
    for (int k = 0; k < 4; k++) {
        skc_tree_evidence_close(&ev, &run);
        two_bodies(&run, 600 + 120 * k, 720 + 120 * k, 0.6, c, l, zero, 0.0);
    }
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w), SKC_OK);
    assert_true(w < 1e-9);
    /* one block only (nothing closed): the plain residual rms */
    skc_tree_evidence_reset(&ev);
    skc_pair_reset(&run);
    two_bodies(&run, 0, 600, 0.6, c, l, off, 1.0);
    struct skc_joint j;
    assert_int_equal(skc_joint_solve(&run, &j), SKC_OK);
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w), SKC_OK);
    assert_near(w, j.rms_m, 1e-9 * j.rms_m + 1e-15);
    /* 4 s of a joint turning 0.6 rad, then 4 s of a 2 cm wobble while the
    ** bodies turn 0.05 rad: the plain rms sees the wobble, the evidence
    ** (weighted by the motion in each block) hardly does */
    skc_tree_evidence_reset(&ev);
    skc_pair_reset(&run);
    for (int b = 0; b < 8; b++) {
        int still = b >= 4;
        two_bodies(&run, 120 * b, 120 * (b + 1), still ? 0.05 : 0.6, c, l, off, still ? 1.0 : 0.0);
        skc_tree_evidence_close(&ev, &run);
    }
    assert_int_equal(skc_joint_solve(&run, &j), SKC_OK);
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w), SKC_OK);
    print_message("wobble: plain rms %.2f mm, motion-weighted %.2f mm\n", 1e3 * j.rms_m, 1e3 * w);
    assert_true(w < 0.2 * j.rms_m);
    /* the running sums reset underneath (a slip restart that forgot the
    ** evidence): the evidence starts again from them alone */
    skc_pair_reset(&run);
    two_bodies(&run, 0, 240, 0.6, c, l, off, 1.0);
    assert_int_equal(skc_joint_solve(&run, &j), SKC_OK);
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w), SKC_OK);
    assert_near(w, j.rms_m, 1e-9 * j.rms_m);
    skc_tree_evidence_close(&ev, &run);
    assert_int_equal(ev.mark.n, 240);
    /* bodies that never turn: undetermined, no weight */
    skc_tree_evidence_reset(&ev);
    skc_pair_reset(&run);
    two_bodies(&run, 0, 480, 0.0, c, l, zero, 0.0);
    skc_tree_evidence_close(&ev, &run);
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w), SKC_OK);
    assert_true(isinf(w));
}

/* A frame of a closed block taken back (a corrupted record found later):
** out of mark exactly, out of the closed sums at their mean weight, the open
** block untouched; the weight then nearer that of the evidence that never
** had the frame than the running sums' take-back alone leaves it. */
static void test_evidence_take_back(void **state)
{
    (void)state;
    static const double c[3] = {0.05, -0.1, 0.2}, l[3] = {-0.1, 0.05, -0.15};
    static const double off[3] = {0.0, 0.02, 0.0};
    struct skc_tree_evidence ev, clean;
    struct skc_pair run, ref, x;
    /* the corrupted frame 130: its child point 3 cm off */
    skc_pair_reset(&x);
    two_bodies(&x, 130, 131, 0.6, c, l, off, 2.0);
    skc_tree_evidence_reset(&ev);
    skc_tree_evidence_reset(&clean);
    skc_pair_reset(&run);
    skc_pair_reset(&ref);
    for (int b = 0; b < 4; b++) {
        int k0 = 120 * b, k1 = k0 + 120;
        if (b == 1) {
            two_bodies(&run, k0, 130, 0.6, c, l, off, 0.1);
            two_bodies(&ref, k0, 130, 0.6, c, l, off, 0.1);
            skc_pair_merge(&run, &x);
            two_bodies(&run, 131, k1, 0.6, c, l, off, 0.1);
            two_bodies(&ref, 131, k1, 0.6, c, l, off, 0.1);
        } else {
            two_bodies(&run, k0, k1, 0.6, c, l, off, 0.1);
            two_bodies(&ref, k0, k1, 0.6, c, l, off, 0.1);
        }
        skc_tree_evidence_close(&ev, &run);
        skc_tree_evidence_close(&clean, &ref);
    }
    two_bodies(&run, 480, 540, 0.6, c, l, off, 0.1); /* the open block */
    two_bodies(&ref, 480, 540, 0.6, c, l, off, 0.1);
    struct skc_tree_evidence before = ev;
    uint64_t open_n = run.n - ev.mark.n;
    skc_pair_sub(&run, &x);
    double w_alone, w, w_clean;
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w_alone), SKC_OK);
    skc_tree_evidence_take_back(&ev, &x);
    assert_int_equal(skc_tree_evidence_weight(&ev, &run, &w), SKC_OK);
    assert_int_equal(skc_tree_evidence_weight(&clean, &ref, &w_clean), SKC_OK);
    /* mark: exactly less x; the open block as it was */
    struct skc_pair want = before.mark;
    skc_pair_sub(&want, &x);
    assert_memory_equal(&ev.mark, &want, sizeof want);
    assert_int_equal(run.n - ev.mark.n, open_n);
    /* the closed sums: less g x, g their mean weight */
    double g = before.wn / (double)before.sum.n;
    assert_int_equal(ev.sum.n, before.sum.n - 1);
    assert_near(ev.wn, before.wn - g, 1e-12 * before.wn);
    for (int i = 0; i < 21; i++)
        assert_near(ev.sum.A[i], before.sum.A[i] - g * x.A[i], 1e-12 * (fabs(before.sum.A[i]) + 1));
    for (int i = 0; i < 6; i++)
        assert_near(ev.sum.b[i], before.sum.b[i] - g * x.b[i], 1e-12 * (fabs(before.sum.b[i]) + 1));
    assert_near(ev.sum.dd, before.sum.dd - g * x.dd, 1e-12 * (fabs(before.sum.dd) + 1));
    assert_int_equal(ev.sum.n, clean.sum.n);
    print_message("weight %.4f mm; without the frame %.4f mm; the running sums' take-back "
                  "alone %.4f mm\n", 1e3 * w, 1e3 * w_clean, 1e3 * w_alone);
    /* nearer, not equal: block 1's own weight grew with the record in it,
    ** and is not kept (here 0.40 mm off against 0.78 mm) */
    assert_true(fabs(w - w_clean) < 0.6 * fabs(w_alone - w_clean));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mst_recovers_a_tree),
        cmocka_unit_test(test_unreachable_bodies_root_their_own_trees),
        cmocka_unit_test(test_from_parents),
        cmocka_unit_test(test_floor_share_zero_is_the_plain_tree),
        cmocka_unit_test(test_floor_keeps_a_noisy_hub),
        cmocka_unit_test(test_evidence_weighs_motion),
        cmocka_unit_test(test_evidence_take_back),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
