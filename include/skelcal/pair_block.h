/*
** skelcal/pair_block.h: the pair accumulators (skelcal/pair.h) fed through
** single-precision blocks, for a CPU whose FPU has no double (Cortex-M4F).
**
** skc_pair_add costs ~48 double multiplies and ~57 double adds per frame; on
** an FPv4-SP each is a libgcc call of tens of cycles. Here each frame's terms
** are summed in float (one FPU instruction each) over a block of at most
** SKC_PAIR_BLOCK_FRAMES frames, and the block is folded into the pair's
** double totals (struct skc_pair, unchanged in meaning) once per block.
**
** Centring. Within a block every sensor's position is taken from its position
** t0 at the block's first frame, p = t - t0 (double subtraction, then float).
** With D0 = t0_b - t0_a (double), d = t_b - t_a = D0 + delta, delta = p_b - p_a,
** so per pair only the small delta enters the float sums:
**     b_c += sum R_a^T delta + (sum R_a)^T D0     b_l -= sum R_b^T delta + (sum R_b)^T D0
**     dd  += sum |delta|^2 + 2 D0 . sum delta + N |D0|^2
**     A_cl -= sum R_a^T R_b,   diagonal blocks += N I (exact, as in pair.c)
** sum R and sum p are per sensor (one sum serves all of its pairs), which is
** why a block holds one presence mask: a frame whose accepted sensors differ
** from the block's starts a new block.
**
** Error (u = 2^-24 = 6.0e-8, float's unit roundoff; B frames per block).
** Inputs: R and p rounded to float, |error| <= u |x|; random across frames,
** so their effect on the totals averages out like sensor noise ~1e-7 of it.
** Sums: B terms summed recursively carry at most (B - 1) u sum|term|, so per
** frame of the block at most (B - 1) u |term|max, typically sqrt(B) u:
**     A_cl, |term| <= 1:          <= 1.9e-6 (B = 32), typically 3.4e-7
**     b, |term| <= |delta|:       <= 1.9e-6 |delta|max; |delta| is the
**                                 relative motion within a block (0.1 m at
**                                 1 m/s, 240 Hz) so <= 2e-7 m
**     (sum R)^T D0:               <= 1.9e-6 |D0| (the pair's separation)
**     dd, |term| <= |delta|^2:    <= 1.9e-6 |delta|max^2
** A block's errors are independent of the next's, so over n frames they add
** as sqrt(n / B), not n / B: relative to the totals they shrink as 1/sqrt(n).
** Through x = A^-1 b (joint.c) the centre moves by at most
** (|db| + |dA| |x|) / (n sigma_min(A / n)); measured (tests/unit/
** test_pair_block.c), over a 1-hour take at 240 Hz: 1.2e-9 m from the
** double path, exact or noisy (it holds them to 1e-6 m and 1e-5 m). The rms from
** dd - 2 b.x + x A x has a floor near sqrt(u) |delta| (~1e-5 m) where the
** double path's is ~1e-9 m: far below any real joint's noise, and it never
** crosses a joint/no-joint decision.
**
** Memory: 68 bytes per pair, 120 per sensor (36.7 KiB at 32 sensors, 9.8 KiB
** at 16); no allocation.
*/
#ifndef SKELCAL_PAIR_BLOCK_H
#define SKELCAL_PAIR_BLOCK_H

#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/pair.h"
#include "skelcal/pose.h"

/* One pair's open block: the float sums of the frames since its last fold. */
struct skc_pair_fsum {
    float M[9];   /* sum R_a^T R_b, row-major (c index, l index) */
    float bc[3];  /* sum R_a^T delta */
    float bl[3];  /* sum R_b^T delta */
    float dd;     /* sum |delta|^2 */
    uint32_t n;   /* frames (0: nothing to fold) */
};

struct skc_pair_blocks {
    uint64_t mask;                        /* sensors of the open block */
    uint32_t frames;                      /* frames in it */
    double t0[SKC_MAX_SENSORS][3];        /* each sensor's t at its first frame */
    float sR[SKC_MAX_SENSORS][9];         /* sum R over the block */
    float sp[SKC_MAX_SENSORS][3];         /* sum p */
    float R[SKC_MAX_SENSORS][9];          /* this frame's R and p, in float */
    float p[SKC_MAX_SENSORS][3];
    struct skc_pair_fsum pair[SKC_MAX_PAIRS];
};

/* Empty: nothing open. */
void skc_pair_blocks_init(struct skc_pair_blocks *B);

/* A frame whose sensors in ok were accepted with poses pose[]: folds the
** open block into pairs[] first when ok differs from its sensors or it is
** full, then converts these poses to float. Then skc_pair_blocks_add for the
** frame's pairs; within one block, the same pairs every frame. */
void skc_pair_blocks_frame(struct skc_pair_blocks *B, struct skc_pair *pairs, int n_sensors,
                           uint64_t ok, const struct skc_pose *pose);

/* Frame terms of pair slot k, sensors a (first half of x) and b, both in the
** frame's ok: the float form of skc_pair_add(&pairs[k], pose a, pose b). */
void skc_pair_blocks_add(struct skc_pair_blocks *B, int k, int a, int b);

/* Fold every open pair sum into pairs[] and close the block: after it,
** pairs[] holds every frame added, as skc_pair_add would have (to the error
** above). Pair slots are those of skc_calib_pair_index. */
void skc_pair_blocks_flush(struct skc_pair_blocks *B, struct skc_pair *pairs, int n_sensors);

/* *out = pairs[k] with the open block's frames of slot k folded in, as
** skc_pair_blocks_flush would give it (the same arithmetic, to the bit);
** the block stays open. */
void skc_pair_blocks_peek(const struct skc_pair_blocks *B, const struct skc_pair *pairs, int k,
                          struct skc_pair *out);

/* One pair summed on its own in float (the slip watch's blocks and shadow
** sums, src/slip.c): the same algebra, centred on the pair's separation at
** its first frame, D0, instead of on each sensor's position; sRa, sRb, sd
** are what the shared per-sensor sums are to skc_pair_blocks. The error
** bounds above hold with B the frames between folds. */
struct skc_pair_fone {
    struct skc_pair_fsum s;
    float sRa[9], sRb[9]; /* sum R_a, sum R_b */
    float sd[3];          /* sum (d - D0) */
    double D0[3];         /* d = t_b - t_a at the first frame */
};

/* One frame of the pair: R_a, R_b in float, d = t_b - t_a (double). */
void skc_pair_fone_add(struct skc_pair_fone *f, const float Ra[9], const float Rb[9],
                       const double d[3]);

/* p += the frames summed in f (as skc_pair_add would have added them, to
** the error above); f unchanged. */
void skc_pair_fone_peek(const struct skc_pair_fone *f, struct skc_pair *p);

/* The same, and f emptied. */
void skc_pair_fone_fold(struct skc_pair_fone *f, struct skc_pair *p);

#endif
