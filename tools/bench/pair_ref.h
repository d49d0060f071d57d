/*
** pair_ref.h: one frame's system of a pair from its definition
** (skelcal/pair.h), for the references the pair kernels are checked and
** timed against (tests/unit/test_pair.c, tools/bench/core.c):
**     Q = [R_a  -R_b] (3 x 6),   d = t_b - t_a.
*/
#ifndef SKELCAL_BENCH_PAIR_REF_H
#define SKELCAL_BENCH_PAIR_REF_H

#include "skelcal/pose.h"

static inline void skc_pair_ref_frame(const struct skc_pose *a, const struct skc_pose *b,
                                      double Q[3][6], double d[3])
{
    for (int k = 0; k < 3; k++) {
        for (int j = 0; j < 3; j++) {
            Q[k][j] = a->R[3 * k + j];
            Q[k][3 + j] = -b->R[3 * k + j];
        }
        d[k] = b->t[k] - a->t[k];
    }
}

#endif
