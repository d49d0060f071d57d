/*
** skelcal/pair.h: the normal-equation accumulators of one pair of sensors.
**
** For sensors a and b, each frame k in which both are present gives three
** equations in x = [c; l] (c a point in a's frame, l the same point in b's):
**     Q_k x = d_k,   Q_k = [ R_a  -R_b ] (3x6),   d_k = t_b - t_a
** (docs/method.md eq. 2 with a the child, b the parent). The pair keeps their sums
**     A = sum Q_k^T Q_k (6x6 symmetric, 21 numbers),  b = sum Q_k^T d_k (6),
**     dd = sum |d_k|^2,  n = frames
** updated in O(1) per frame; no frame is stored. Sums are additive: two
** segments' accumulators add to the whole's (skc_pair_merge), and a window is
** the difference of two running sums (skc_pair_sub).
*/
#ifndef SKELCAL_PAIR_H
#define SKELCAL_PAIR_H

#include <stdint.h>

#include "skelcal/pose.h"

/* A packed: the upper triangle of the 6x6 row by row, (0,0) (0,1) ... (0,5)
** (1,1) ... (5,5). skc_pair_unpack gives the full matrix. */
struct skc_pair {
    double A[21];
    double b[6];
    double dd;
    uint64_t n;
};

void skc_pair_reset(struct skc_pair *p);

/* One frame of sensors a (first half of x) and b (second half). Their
** rotations must be orthonormal to rounding, as every pose that passed
** skc_pose_check is: the diagonal blocks of Q^T Q are R^T R = I then, and each
** frame adds exactly I to them. */
void skc_pair_add(struct skc_pair *p, const struct skc_pose *a, const struct skc_pose *b);

/* A frame of many pairs sharing sensor b: skc_pair_add(&row[i], &a[i], b) for
** every i < count (count <= 64) whose bit is set in mask, in order of i: the
** same sums to the last bit, b's pose loaded once. */
void skc_pair_add_row(struct skc_pair *row, const struct skc_pose *a, uint64_t mask, int count,
                      const struct skc_pose *b);

/* The kernel skc_pair_add and skc_pair_add_row use, for tests and
** benchmarks: the widest this CPU runs of at most `most` doubles an
** instruction (x86-64: 8 with AVX-512F, 4 with AVX2; SKC_PAIR_WIDEST the
** widest there is, the default), the portable one below that. Returns the
** lanes in use (1 scalar, 2, 4, 8). Every kernel gives the same doubles to
** the last bit. */
#define SKC_PAIR_WIDEST 64
int skc_pair_kernel(int most);

/* dst += src; dst -= src (window = running sum minus an older running sum). */
void skc_pair_merge(struct skc_pair *dst, const struct skc_pair *src);
void skc_pair_sub(struct skc_pair *dst, const struct skc_pair *src);

/* The same pair seen with a and b exchanged: x = [l; c]. */
void skc_pair_swap(const struct skc_pair *p, struct skc_pair *out);

/* Full symmetric 6x6 A, row-major. */
void skc_pair_unpack(const struct skc_pair *p, double A[36]);

/* 1 when p could have been accumulated by skc_pair_add from rotations and
** positions validation passes (|t| <= SKC_MAX_RANGE_M) and by merging and
** subtracting such: everything finite, diagonal blocks exactly n I, the
** off-diagonal block within n, |b| within 2 n SKC_MAX_RANGE_M, 0 <= dd
** within (2 SKC_MAX_RANGE_M)^2 n (a little slack for the rounding of
** subtractions). For data from outside, a checkpoint: the solver is never
** handed numbers it could overflow on. */
int skc_pair_plausible(const struct skc_pair *p);

/* Index of A's element (i, j), 0 <= i, j < 6, in the packed array. */
int skc_pair_packed_index(int i, int j);

#endif
