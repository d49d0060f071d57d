/*
** skelcal/joint.h: one pair's accumulators solved: the joint centre in both
** frames, its type, residual and uncertainty.
*/
#ifndef SKELCAL_JOINT_H
#define SKELCAL_JOINT_H

#include <stdint.h>

#include "skelcal/error.h"
#include "skelcal/pair.h"
#include "skelcal/pose.h"

enum skc_joint_type {
    SKC_JOINT_UNDETERMINED = 0, /* no centre: skc_joint.why says why */
    SKC_JOINT_BALL,             /* one centre fits all frames */
    SKC_JOINT_HINGE             /* the centre is any point of an axis: the
                                ** axis, and a point of it placed by a rule
                                ** (enum skc_centre_rule) */
};

const char *skc_joint_type_str(enum skc_joint_type t); /* "ball", ... */

/* How a hinge's centre was chosen on its axis (src/hinge.c, method.md
** "Placing a hinge centre on its axis"). */
enum skc_centre_rule {
    SKC_CENTRE_MIN_NORM = 0, /* the minimum-norm point: closest to both sensor
                             ** origins (skc_joint_solve; ball joints) */
    SKC_CENTRE_FIT,          /* the least-squares point: the data place it (a
                             ** real joint's secondary motion) */
    SKC_CENTRE_LIMB_LINE,    /* where the straightened limb's line through the
                             ** neighbouring joint centres crosses the axis */
    SKC_CENTRE_MIDPOINT      /* the axis point nearest to the midpoint of the two
                             ** bodies' other joints, or sensors where none */
};

const char *skc_centre_rule_str(enum skc_centre_rule r); /* "limb_line", ... */

struct skc_joint {
    enum skc_joint_type type;
    const char *why;     /* undetermined: constant reason; NULL otherwise */
    double c[3];         /* centre in the child's (first sensor's) frame, m */
    double l[3];         /* the same point in the parent's frame, m */
    double axis_c[3];    /* hinge: unit axis in the child's frame */
    double axis_l[3];    /* hinge: the same axis in the parent's frame */
    enum skc_centre_rule rule; /* hinge: what placed c and l on the axis */
    double shift_m;      /* hinge: c minus the minimum-norm point, along axis_c */
    double rms_m;        /* residual rms, sqrt(sum |e_k|^2 / n) */
    double sigma_m;      /* 1-sigma of the centre along its worst-determined
                         ** direction (child or parent frame, the larger);
                         ** INFINITY when undetermined */
    double weak_c[3];    /* that direction, in the child's frame (unit) */
    double sv[6];        /* singular values of Q, descending */
    double V[36];        /* right singular vectors, row-major columns */
    int rank;            /* singular values used in the solution */
    uint64_t n;          /* frames accumulated */
};

/* Solve p for the joint between its first sensor (child) and second (parent):
** minimum-norm least squares through skelcal's Jacobi eigen-decomposition of
** A, dropping singular values below SKC_SV_REL_ZERO * s1, and for a hinge the
** hinge direction as well: a hinge's c and l are the minimum-norm point of
** its axis (rule SKC_CENTRE_MIN_NORM, shift_m 0), which skc_hinge_place
** (skelcal/hinge.h) moves. Classification (the hinge rule, documented in
** src/joint.c): undetermined for n < SKC_MIN_FRAMES or too little relative
** rotation,
** hinge when s6/s5 < SKC_HINGE_GAP, ball otherwise. SKC_ERR_NUM only if the
** eigen-solver fails; an undetermined joint is SKC_OK. */
skc_status skc_joint_solve(const struct skc_pair *p, struct skc_joint *out) SKC_CHECK;

/* Residual of one frame, e = R_child c + t_child - (R_parent l + t_parent) (m,
** world frame), and |e| as the return value. */
double skc_joint_residual(const struct skc_joint *j, const struct skc_pose *child,
                          const struct skc_pose *parent, double e[3]);
/* The same e, and |e|^2 (its sqrt is skc_joint_residual's |e|, bit for bit). */
double skc_joint_residual_sq(const struct skc_joint *j, const struct skc_pose *child,
                             const struct skc_pose *parent, double e[3]);

/* Sum of squared residuals over the accumulated frames of p at the solution
** x = [c; l]: x^T A x - 2 b^T x + dd, clamped at 0. */
double skc_pair_sse(const struct skc_pair *p, const double x[6]);

#endif
