/*
** joint.c: one pair solved (include/skelcal/joint.h).
**
** Solution. A = V W V^T (skc_jacobi_eig_from, warm-started from A's block
** structure: structured_start), singular values of Q s_k = sqrt(w_k).
** The minimum-norm least-squares solution over the first r directions is
**     x = sum_{k<r} (v_k . b / w_k) v_k
** (the pseudo-inverse of the paper, docs/method.md, through the normal equations).
** r drops every s_k <= SKC_SV_REL_ZERO * s_1 (numerically zero), and for a
** hinge the hinge direction v_6 as well, so that the solve's centre is the
** point of the axis closest to both sensors' origins instead of a point whose
** position along the axis is set by noise; the calibrator then moves it along
** the axis to where the joint is (src/hinge.c).
**
** The hinge rule. For orthonormal R the eigenvalues of A come in pairs
** n - mu_k, n + mu_k (mu_k the singular values of sum R_a^T R_b), so a single
** axis of relative rotation drives exactly one singular value towards zero,
** no relative rotation drives three. A threshold on s6/s1 alone confuses a
** weakly exercised ball joint with a hinge (docs/method.md: the real Polhemus hinge
** gives s6/s1 = 0.003-0.020, exercised ball joints 0.018-0.2), but the gap
** below the fifth value separates them (hinge s6/s5 = 0.009-0.067, ball
** >= 0.24). So:
**     n < SKC_MIN_FRAMES                  undetermined ("too few frames")
**     s5/s1 < SKC_MIN_ROTATION_RAD / 2    undetermined ("no relative rotation":
**                                         the bodies hardly rotate relative to
**                                         each other; at rest, noise alone
**                                         makes s4..s6 small and alike, so a
**                                         ratio test would not see it)
**     s6/s5 < SKC_HINGE_GAP or s6 ~ 0     hinge, axis = v_6
**     otherwise                           ball
** SKC_HINGE_GAP = 0.12 lies between the measured ranges (near their geometric
** mean); the tests run it on both kinds of real data.
**
** Uncertainty. With e_k the per-frame residual and s^2 = sum|e_k|^2/(3n - r)
** the residual variance per coordinate, cov(x) ~= s^2 A^+ (over the r kept
** directions). sigma_m is the square root of the largest eigenvalue of the
** 3x3 covariance block of c or of l, whichever is larger: the 1-sigma of the
** centre along its worst-determined direction. It assumes independent
** per-frame noise; skin motion is correlated, so treat it as a lower bound.
*/
#include "skelcal/joint.h"

#include <math.h>
#include <string.h>

#include "skelcal/config.h"
#include "skelcal/jacobi.h"

const char *skc_joint_type_str(enum skc_joint_type t)
{
    switch (t) {
    case SKC_JOINT_BALL: return "ball";
    case SKC_JOINT_HINGE: return "hinge";
    case SKC_JOINT_UNDETERMINED: break;
    }
    return "undetermined";
}

const char *skc_centre_rule_str(enum skc_centre_rule r)
{
    switch (r) {
    case SKC_CENTRE_FIT: return "fit";
    case SKC_CENTRE_LIMB_LINE: return "limb_line";
    case SKC_CENTRE_MIDPOINT: return "midpoint";
    case SKC_CENTRE_MIN_NORM: break;
    }
    return "min_norm";
}

double skc_pair_sse(const struct skc_pair *p, const double x[6])
{
    double A[36], xAx = 0.0, bx = 0.0;
    skc_pair_unpack(p, A);
    for (int i = 0; i < 6; i++) {
        double Ax = 0.0;
        for (int j = 0; j < 6; j++)
            Ax += A[6 * i + j] * x[j];
        xAx += x[i] * Ax;
        bx += p->b[i] * x[i];
    }
    double sse = xAx - 2.0 * bx + p->dd;
    return sse > 0.0 ? sse : 0.0;
}

/* A warm start for the Jacobi method from the block structure of A:
**     A = [ G_a  -M ]    G_a, G_b = n I to rounding (orthonormal R),
**         [ -M^T G_b ]   M = sum R_a^T R_b
** With the SVD M = U S W^T, A's eigenvectors are [u_k; -w_k]/sqrt2 (eigenvalue
** n + s_k) and [u_k; w_k]/sqrt2 (n - s_k). W comes from the 3x3 Jacobi of
** M^T M, U by Gram-Schmidt on M W (completed by a cross product, so it is
** orthonormal even where M is singular). Any orthogonal V0 would do: a good
** one lets the 6x6 Jacobi finish in a sweep or two instead of six. */
static skc_status structured_start(const double A[36], double V0[36])
{
    double M[9], MtM[9], s2[3], W[9], U[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            M[3 * i + j] = -A[6 * i + 3 + j];
    skc_mat3_tmul(M, M, MtM);
    skc_status st = skc_jacobi_eig(3, MtM, s2, W, NULL);
    if (st != SKC_OK)
        return st;
    for (int k = 0; k < 2; k++) {
        double u[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                u[i] += M[3 * i + j] * W[3 * j + k];
        for (int m = 0; m < k; m++) { /* against the earlier columns */
            double d = u[0] * U[m] + u[1] * U[3 + m] + u[2] * U[6 + m];
            for (int i = 0; i < 3; i++)
                u[i] -= d * U[3 * i + m];
        }
        double nu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        if (nu < 1e-6 * sqrt(fabs(s2[0])) || nu == 0.0) {
            /* M (nearly) singular here: any unit vector orthogonal to the rest */
            double e[3] = {k == 0 ? 1.0 : -U[3], k == 0 ? 0.0 : U[0], 0.0};
            if (k == 1 && fabs(U[0]) < 0.5 && fabs(U[3]) < 0.5) {
                e[0] = 0.0;
                e[1] = -U[6];
                e[2] = U[3];
            }
            nu = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
            for (int i = 0; i < 3; i++)
                u[i] = e[i];
        }
        for (int i = 0; i < 3; i++)
            U[3 * i + k] = u[i] / nu;
    }
    U[2] = U[3] * U[7] - U[6] * U[4];
    U[5] = U[6] * U[1] - U[0] * U[7];
    U[8] = U[0] * U[4] - U[3] * U[1];
    const double h = sqrt(0.5);
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 3; i++) {
            V0[6 * i + k] = V0[6 * i + 3 + k] = h * U[3 * i + k];
            V0[6 * (3 + i) + k] = -h * W[3 * i + k];
            V0[6 * (3 + i) + 3 + k] = h * W[3 * i + k];
        }
    return SKC_OK;
}

static void normalise3(const double *v, double out[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++)
        out[i] = n > 0.0 ? v[i] / n : 0.0;
}

/* Largest eigenvalue (and its vector) of the 3x3 block of s2 * sum_k<r
** v_k v_k^T / w_k, taking components off..off+2 of each v_k. */
static skc_status cov_block(const struct skc_joint *j, const double w[6], int off, double s2,
                            double *lmax, double dir[3])
{
    double C[9] = {0}, cw[3], cv[9];
    for (int k = 0; k < j->rank; k++)
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                C[3 * a + b] += j->V[6 * (off + a) + k] * j->V[6 * (off + b) + k] / w[k];
    for (int i = 0; i < 9; i++)
        C[i] *= s2;
    skc_status st = skc_jacobi_eig(3, C, cw, cv, NULL);
    if (st != SKC_OK)
        return st;
    *lmax = cw[0] > 0.0 ? cw[0] : 0.0;
    for (int i = 0; i < 3; i++)
        dir[i] = cv[3 * i];
    return SKC_OK;
}

skc_status skc_joint_solve(const struct skc_pair *p, struct skc_joint *out)
{
    memset(out, 0, sizeof *out);
    out->n = p->n;
    out->sigma_m = (double)INFINITY;
    out->rms_m = (double)NAN;
    if (p->n < SKC_MIN_FRAMES) {
        out->why = "too few frames";
        return SKC_OK;
    }
    double A[36], w[6], V0[36];
    skc_pair_unpack(p, A);
    skc_status st = structured_start(A, V0);
    if (st == SKC_OK)
        st = skc_jacobi_eig_from(6, A, V0, w, out->V, NULL);
    if (st != SKC_OK)
        return st;
    for (int k = 0; k < 6; k++)
        out->sv[k] = w[k] > 0.0 ? sqrt(w[k]) : 0.0;
    const double *s = out->sv;
    double zero = SKC_SV_REL_ZERO * s[0];
    int rank = 0;
    while (rank < 6 && s[rank] > zero)
        rank++;
    if (rank <= 4 || s[4] < 0.5 * SKC_MIN_ROTATION_RAD * s[0]) {
        out->type = SKC_JOINT_UNDETERMINED;
        out->why = "no relative rotation";
        rank = rank < 3 ? rank : 3;
    } else if (rank == 5 || s[5] < SKC_HINGE_GAP * s[4]) {
        out->type = SKC_JOINT_HINGE;
        rank = 5;
    } else {
        out->type = SKC_JOINT_BALL;
    }
    out->rank = rank;
    double x[6] = {0};
    for (int k = 0; k < rank; k++) {
        double vb = 0.0;
        for (int i = 0; i < 6; i++)
            vb += out->V[6 * i + k] * p->b[i];
        for (int i = 0; i < 6; i++)
            x[i] += vb / w[k] * out->V[6 * i + k];
    }
    double sse = skc_pair_sse(p, x);
    out->rms_m = sqrt(sse / (double)p->n);
    if (out->type == SKC_JOINT_UNDETERMINED)
        return SKC_OK; /* no centre reported: leave c, l zero */
    memcpy(out->c, x, sizeof out->c);
    memcpy(out->l, x + 3, sizeof out->l);
    if (out->type == SKC_JOINT_HINGE) {
        double a[6];
        for (int i = 0; i < 6; i++)
            a[i] = out->V[6 * i + 5];
        /* a fixed sign: the child-frame axis's largest component positive */
        int big = 0;
        for (int i = 1; i < 3; i++)
            if (fabs(a[i]) > fabs(a[big]))
                big = i;
        if (a[big] < 0.0)
            for (int i = 0; i < 6; i++)
                a[i] = -a[i];
        normalise3(a, out->axis_c);
        normalise3(a + 3, out->axis_l);
    }
    double dof = 3.0 * (double)p->n - (double)rank;
    double s2 = sse / (dof > 1.0 ? dof : 1.0);
    double lc, ll, dir_l[3];
    st = cov_block(out, w, 0, s2, &lc, out->weak_c);
    if (st == SKC_OK)
        st = cov_block(out, w, 3, s2, &ll, dir_l);
    if (st != SKC_OK)
        return st;
    out->sigma_m = sqrt(lc > ll ? lc : ll);
    return SKC_OK;
}

double skc_joint_residual_sq(const struct skc_joint *j, const struct skc_pose *child,
                             const struct skc_pose *parent, double e[3])
{
    double pc[3], pl[3];
    skc_mat3_apply(child->R, j->c, pc);
    skc_mat3_apply(parent->R, j->l, pl);
    for (int i = 0; i < 3; i++)
        e[i] = pc[i] + child->t[i] - pl[i] - parent->t[i];
    return e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
}

double skc_joint_residual(const struct skc_joint *j, const struct skc_pose *child,
                          const struct skc_pose *parent, double e[3])
{
    return sqrt(skc_joint_residual_sq(j, child, parent, e));
}
