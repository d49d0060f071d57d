/*
** pair.c: O(1) update of a pair's normal equations (include/skelcal/pair.h).
**
** With Q = [R_a  -R_b] and d = t_b - t_a:
**     Q^T Q = [ R_a^T R_a   -R_a^T R_b ]      Q^T d = [  R_a^T d ]
**             [ -R_b^T R_a   R_b^T R_b ]              [ -R_b^T d ]
** The diagonal blocks are each sensor's own R^T R, the identity for the
** orthonormal rotations validation leaves (docs/method.md: only the off-diagonal
** block and b carry information), so a frame adds I to each; the
** off-diagonal block and b cost 27 + 18 multiply-adds.
*/
#include "skelcal/pair.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "skelcal/config.h"

/* packed position of (i, j), i <= j: rows of length 6, 5, 4, ... */
#define PK(i, j) ((i) * 6 - (i) * ((i) - 1) / 2 + ((j) - (i)))

int skc_pair_packed_index(int i, int j)
{
    if (i > j) {
        int t = i;
        i = j;
        j = t;
    }
    return PK(i, j);
}

void skc_pair_reset(struct skc_pair *p)
{
    memset(p, 0, sizeof *p);
}

/* The frame's sums are formed in locals first, then added, with every load
** done once and no loop or branch. Each element is computed as the textbook
** formulas have it, the products added in the same order
** (-(R_a^T R_b)_ij = -((Ra[0][i] Rb[0][j] + Ra[1][i] Rb[1][j]) + Ra[2][i] Rb[2][j]),
** (R^T d)_i likewise), so every sum is the same double to the last bit
** whichever branch below is compiled: the vector one only computes two
** neighbouring elements in one instruction. */
#define M(i, j) (Ra[i] * Rb[j] + Ra[3 + (i)] * Rb[3 + (j)] + Ra[6 + (i)] * Rb[6 + (j)])
#define BV(R, i) ((R)[i] * d0 + (R)[3 + (i)] * d1 + (R)[6 + (i)] * d2)
#if defined(__GNUC__) && !defined(SKC_PAIR_SCALAR)
/* Two doubles a register (SSE2, NEON; generic code elsewhere). Left to
** itself the compiler spills scalars here and pairs few of them. */
typedef double v2d __attribute__((vector_size(16)));
static inline v2d ld2(const double *p)
{
    v2d v;
    memcpy(&v, p, sizeof v);
    return v;
}
static inline void st2(double *p, v2d v)
{
    memcpy(p, &v, sizeof v);
}
/* inlined into both callers: called, it costs a third more */
__attribute__((always_inline)) static inline void
pair_add(double *restrict A, double *restrict b, double *restrict dd,
                            const double *restrict Ra, const double *restrict ta,
                            const double *restrict Rb, const double *restrict tb)
{
    const double d0 = tb[0] - ta[0], d1 = tb[1] - ta[1], d2 = tb[2] - ta[2];
    const v2d rb0 = ld2(Rb), rb1 = ld2(Rb + 3), rb2 = ld2(Rb + 6); /* Rb[k][0..1] */
    const v2d ra0 = ld2(Ra), ra1 = ld2(Ra + 3), ra2 = ld2(Ra + 6); /* Ra[k][0..1] */
    /* rows i = 0, 1, 2 of the block, columns 0 and 1 */
    const v2d m0 = Ra[0] * rb0 + Ra[3] * rb1 + Ra[6] * rb2;
    const v2d m1 = Ra[1] * rb0 + Ra[4] * rb1 + Ra[7] * rb2;
    const v2d m2 = Ra[2] * rb0 + Ra[5] * rb1 + Ra[8] * rb2;
    /* column 2, rows 0 and 1 */
    const v2d mc = ra0 * Rb[2] + ra1 * Rb[5] + ra2 * Rb[8];
    /* b: R_a^T d and R_b^T d, elements 0 and 1; element 2 of both */
    const v2d ba = ra0 * d0 + ra1 * d1 + ra2 * d2;
    const v2d bb = rb0 * d0 + rb1 * d1 + rb2 * d2;
    const v2d r2a = {Ra[2], Rb[2]}, r2b = {Ra[5], Rb[5]}, r2c = {Ra[8], Rb[8]};
    const v2d b2 = r2a * d0 + r2b * d1 + r2c * d2;
    const double m22 = M(2, 2);
    /* diagonal blocks: R^T R = I */
    A[PK(0, 0)] += 1.0; A[PK(1, 1)] += 1.0; A[PK(2, 2)] += 1.0;
    A[PK(3, 3)] += 1.0; A[PK(4, 4)] += 1.0; A[PK(5, 5)] += 1.0;
    st2(&A[PK(0, 3)], ld2(&A[PK(0, 3)]) - m0);
    st2(&A[PK(1, 3)], ld2(&A[PK(1, 3)]) - m1);
    st2(&A[PK(2, 3)], ld2(&A[PK(2, 3)]) - m2);
    A[PK(0, 5)] -= mc[0];
    A[PK(1, 5)] -= mc[1];
    A[PK(2, 5)] -= m22;
    st2(&b[0], ld2(&b[0]) + ba);
    st2(&b[3], ld2(&b[3]) - bb);
    b[2] += b2[0];
    b[5] -= b2[1];
    *dd += d0 * d0 + d1 * d1 + d2 * d2;
}
#else
static inline void pair_add(double *restrict A, double *restrict b, double *restrict dd,
                            const double *restrict Ra, const double *restrict ta,
                            const double *restrict Rb, const double *restrict tb)
{
    const double d0 = tb[0] - ta[0], d1 = tb[1] - ta[1], d2 = tb[2] - ta[2];
    const double m00 = M(0, 0), m01 = M(0, 1), m02 = M(0, 2);
    const double m10 = M(1, 0), m11 = M(1, 1), m12 = M(1, 2);
    const double m20 = M(2, 0), m21 = M(2, 1), m22 = M(2, 2);
    const double a0 = BV(Ra, 0), a1 = BV(Ra, 1), a2 = BV(Ra, 2);
    const double b0 = BV(Rb, 0), b1 = BV(Rb, 1), b2 = BV(Rb, 2);
    A[PK(0, 0)] += 1.0; A[PK(1, 1)] += 1.0; A[PK(2, 2)] += 1.0;
    A[PK(3, 3)] += 1.0; A[PK(4, 4)] += 1.0; A[PK(5, 5)] += 1.0;
    A[PK(0, 3)] -= m00; A[PK(0, 4)] -= m01; A[PK(0, 5)] -= m02;
    A[PK(1, 3)] -= m10; A[PK(1, 4)] -= m11; A[PK(1, 5)] -= m12;
    A[PK(2, 3)] -= m20; A[PK(2, 4)] -= m21; A[PK(2, 5)] -= m22;
    b[0] += a0; b[1] += a1; b[2] += a2;
    b[3] -= b0; b[4] -= b1; b[5] -= b2;
    *dd += d0 * d0 + d1 * d1 + d2 * d2;
}
#endif
#undef M
#undef BV

#if defined(__x86_64__) && defined(__GNUC__) && !defined(SKC_PAIR_SCALAR)
#define PAIR_AVX2 1
#include <immintrin.h>

/* Four doubles an instruction where the CPU has AVX2 (chosen at run time:
** the build stays baseline x86-64). No FMA: every product is rounded
** before its sum, as above, so the doubles are the same to the bit.
**
** A frame's terms, 4 lanes wide in the packed order of struct skc_pair
** (A[21], b[6], dd consecutive):
**     A[3..6]   -= (m00 m01 m02 -1)     row 0's block, then (1,1) += 1
**     A[8..11]  -= (m10 m11 m12 -1)     row 1's, then (2,2) += 1
**     A[12..15] -= (m20 m21 m22 -1)     row 2's, then (3,3) += 1
**     b[0..3]   += (ba0 ba1 ba2 -bb0)   b[4..5] -= (bb1 bb2)
** with m_ij = (Ra[i] Rb[j] + Ra[3+i] Rb[3+j]) + Ra[6+i] Rb[6+j], ba = R_a^T d
** and bb = R_b^T d in the same order; x - (-1) is x + 1 and x + (-y) is
** x - y, exactly. Rows of R are loaded 4 wide: lane 3 reads on into the
** next row (or the pose's t[0]) and the blend replaces it. */
#define AVX2 __attribute__((target("avx2")))
#define AVX2_INLINE __attribute__((target("avx2"), always_inline)) static inline

/* b's part of the terms, the same for every pair of a row. */
struct avx2_b {
    __m256d rb0, rb1, rb2; /* R_b's rows */
    __m256d s0, s3, s6;    /* Rb[0], Rb[3], Rb[6] in every lane */
    __m128d rb12, rb45, rb78;
    double t0, t1, t2;
};

AVX2_INLINE void avx2_b_load(struct avx2_b *B, const struct skc_pose *b)
{
    const double *Rb = b->R;
    B->rb0 = _mm256_loadu_pd(Rb);
    B->rb1 = _mm256_loadu_pd(Rb + 3);
    B->rb2 = _mm256_loadu_pd(Rb + 6);
    B->s0 = _mm256_set1_pd(Rb[0]);
    B->s3 = _mm256_set1_pd(Rb[3]);
    B->s6 = _mm256_set1_pd(Rb[6]);
    B->rb12 = _mm_loadu_pd(Rb + 1);
    B->rb45 = _mm_loadu_pd(Rb + 4);
    B->rb78 = _mm_loadu_pd(Rb + 7);
    B->t0 = b->t[0];
    B->t1 = b->t[1];
    B->t2 = b->t[2];
}

AVX2_INLINE void avx2_terms(struct skc_pair *p, const struct skc_pose *a, const struct avx2_b *B)
{
    const __m256d minus1 = _mm256_set1_pd(-1.0), neg3 = _mm256_setr_pd(0.0, 0.0, 0.0, -0.0);
    const double *Ra = a->R, *ta = a->t;
    double *A = p->A, *bv = p->b;
    const double d0 = B->t0 - ta[0], d1 = B->t1 - ta[1], d2 = B->t2 - ta[2];
    const __m256d D0 = _mm256_set1_pd(d0), D1 = _mm256_set1_pd(d1), D2 = _mm256_set1_pd(d2);
#define BLOCK_ROW(r, at)                                                                         \
    do {                                                                                         \
        __m256d m = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(Ra[r]), B->rb0),     \
                                                _mm256_mul_pd(_mm256_set1_pd(Ra[3 + (r)]), B->rb1)), \
                                  _mm256_mul_pd(_mm256_set1_pd(Ra[6 + (r)]), B->rb2));            \
        m = _mm256_blend_pd(m, minus1, 8);                                                       \
        _mm256_storeu_pd(A + (at), _mm256_sub_pd(_mm256_loadu_pd(A + (at)), m));                 \
    } while (0)
    BLOCK_ROW(0, PK(0, 3));
    BLOCK_ROW(1, PK(1, 3));
    BLOCK_ROW(2, PK(2, 3));
#undef BLOCK_ROW
    A[PK(0, 0)] += 1.0;
    A[PK(4, 4)] += 1.0;
    A[PK(5, 5)] += 1.0;
    /* (Ra[k], Ra[k+1], Ra[k+2], Rb[k]) for k = 0, 3, 6 */
    const __m256d q0 = _mm256_blend_pd(_mm256_loadu_pd(Ra), B->s0, 8);
    const __m256d q1 = _mm256_blend_pd(_mm256_loadu_pd(Ra + 3), B->s3, 8);
    const __m256d q2 = _mm256_blend_pd(_mm256_loadu_pd(Ra + 6), B->s6, 8);
    const __m256d b03 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(q0, D0), _mm256_mul_pd(q1, D1)),
                                      _mm256_mul_pd(q2, D2));
    _mm256_storeu_pd(bv, _mm256_add_pd(_mm256_loadu_pd(bv), _mm256_xor_pd(b03, neg3)));
    const __m128d b45 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(B->rb12, _mm256_castpd256_pd128(D0)),
                                              _mm_mul_pd(B->rb45, _mm256_castpd256_pd128(D1))),
                                   _mm_mul_pd(B->rb78, _mm256_castpd256_pd128(D2)));
    _mm_storeu_pd(bv + 4, _mm_sub_pd(_mm_loadu_pd(bv + 4), b45));
    p->dd += d0 * d0 + d1 * d1 + d2 * d2;
    p->n++;
}

AVX2 static void add_row_avx2(struct skc_pair *row, const struct skc_pose *a, uint64_t mask,
                              int count, const struct skc_pose *b)
{
    struct avx2_b B;
    avx2_b_load(&B, b);
    /* the pairs to update, lowest first: no test of a bit per pair */
    uint64_t todo = count >= 64 ? mask : mask & (((uint64_t)1 << count) - 1);
    for (; todo; todo &= todo - 1) {
        const int i = __builtin_ctzll(todo);
        avx2_terms(&row[i], &a[i], &B);
    }
}

AVX2 static void add_one_avx2(struct skc_pair *p, const struct skc_pose *a,
                              const struct skc_pose *b)
{
    struct avx2_b B;
    avx2_b_load(&B, b);
    avx2_terms(p, a, &B);
}

/* Eight doubles an instruction where the CPU has AVX-512F. A frame's terms
** are sums over the rows k = 0, 1, 2 of R and d of X_k * Y_k, added in that
** order, products rounded before the sums as everywhere here, in three
** vectors laid out as the accumulators are in memory:
**     Z0 -> A[3..10]   -m00 -m01 -m02 (1,1)+1 (1,2)-0 -m10 -m11 -m12
**     Z1 -> A[11..18]  (2,2)+1 -m20 -m21 -m22 (3,3)+1 (3,4)-0 (3,5)-0 (4,4)+1
**     Z2 -> b[0..5], dd   ba0 ba1 ba2 -bb0 -bb1 -bb2 |d|^2
** so that each is one load, add and store. -m_ij is summed from Ra (-Rb):
** negation is exact and round-to-nearest symmetric, so the sum is -(m_ij)
** to the bit and A + (-m) is A - m. A constant lane is 1 * 1 for k = 0 and
** 0 * (-0) after, which sums to exactly 1, or -0 throughout, which leaves
** its accumulator as it is (a -0 one too). b's part (the Y_k and -R_b's
** rows) is the same for every pair of a row. No FMA: the target has it, but
** ISO C mode (-std=c11) does not contract, and the tests check the bits. */
#define AVX512 __attribute__((target("avx512f")))
#define AVX512_INLINE __attribute__((target("avx512f"), always_inline)) static inline

struct avx512_b {
    __m512d y0[3], y1[3], t2[3]; /* Y0_k, Y1_k; -Rb's row k in lanes 3..5 of X2_k */
    __m512d tb;                  /* (Rb[8], t) */
};

/* Four doubles from p into lanes 0-3, zeros above. Plain 4-wide loads, and
** whole-vector loads and stores of the accumulators below, since a masked
** one that follows a store to its bytes waits for the store to retire. */
AVX512_INLINE __m512d ld4(const double *p)
{
    return _mm512_zextpd256_pd512(_mm256_loadu_pd(p));
}

AVX512_INLINE __m512d neg512(__m512d x)
{
    return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(x),
                                                _mm512_set1_epi64((long long)0x8000000000000000ull)));
}

AVX512_INLINE void avx512_b_load(struct avx512_b *B, const struct skc_pose *b)
{
    const __m512d one = _mm512_set1_pd(1.0);
    /* lane 4 of -Rb's row is -0: the permutations take it where -0 is wanted */
    const __m512i i0 = _mm512_setr_epi64(0, 1, 2, 4, 4, 0, 1, 2);
    const __m512i i1 = _mm512_setr_epi64(4, 0, 1, 2, 4, 4, 4, 4);
    const __m512i i2 = _mm512_setr_epi64(0, 0, 0, 0, 1, 2, 0, 0);
#pragma GCC unroll 3
    for (int k = 0; k < 3; k++) {
        const __m512d nrb = neg512(ld4(b->R + 3 * k)); /* lane 3 is the next row's */
        B->y0[k] = _mm512_permutexvar_pd(i0, nrb);
        B->y1[k] = _mm512_permutexvar_pd(i1, nrb);
        B->t2[k] = _mm512_maskz_permutexvar_pd(0x38, i2, nrb);
    }
    B->y0[0] = _mm512_mask_mov_pd(B->y0[0], 0x08, one);
    B->y1[0] = _mm512_mask_mov_pd(B->y1[0], 0x91, one);
    B->tb = ld4(b->R + 8);
}

AVX512_INLINE void avx512_terms(struct skc_pair *p, const struct skc_pose *a,
                                const struct avx512_b *B)
{
    /* X0_k: Ra[3k] in lanes 0-2, Ra[3k+1] in 5-7; X1_k: Ra[3k+2] in 1-3;
    ** the constant lanes 1 for k = 0, 0 after; X2_k: Ra's row k in 0-2 as
    ** loaded, -Rb's in 3-5, d_k in 6. Permutations only where a lane needs
    ** another's number: they look to be what bounds this kernel (a blend in
    ** place of X2_k's made a 32-sensor frame's pairs ~5 % faster). */
    const __m512i i0 = _mm512_setr_epi64(0, 0, 0, 0, 0, 1, 1, 1);
    const __m512i i1 = _mm512_setr_epi64(0, 2, 2, 2, 0, 0, 0, 0);
    const __m512d c0 = _mm512_setr_pd(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0);
    const __m512d c1 = _mm512_setr_pd(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0);
    const __m512d zero = _mm512_setzero_pd();
    /* lanes 1-3: d = t_b - t_a (lane 0 R[8]'s difference, unused) */
    const __m512d d = _mm512_sub_pd(B->tb, ld4(a->R + 8));
    __m512d z0 = zero, z1 = zero, z2 = zero;
#pragma GCC unroll 3
    for (int k = 0; k < 3; k++) {
        const __m512d ra = ld4(a->R + 3 * k);
        const __m512d dk = _mm512_permutexvar_pd(_mm512_set1_epi64(k + 1), d);
        const __m512d x0 = _mm512_mask_permutexvar_pd(k ? zero : c0, 0xE7, i0, ra);
        const __m512d x1 = _mm512_mask_permutexvar_pd(k ? zero : c1, 0x0E, i1, ra);
        const __m512d x2 = _mm512_mask_mov_pd(_mm512_mask_mov_pd(B->t2[k], 0x40, dk), 0x07, ra);
        const __m512d p0 = _mm512_mul_pd(x0, B->y0[k]), p1 = _mm512_mul_pd(x1, B->y1[k]);
        const __m512d p2 = _mm512_mul_pd(x2, dk);
        z0 = k ? _mm512_add_pd(z0, p0) : p0;
        z1 = k ? _mm512_add_pd(z1, p1) : p1;
        z2 = k ? _mm512_add_pd(z2, p2) : p2;
    }
    double *A = p->A, *bv = p->b;
    _mm512_storeu_pd(A + 3, _mm512_add_pd(_mm512_loadu_pd(A + 3), z0));
    _mm512_storeu_pd(A + 11, _mm512_add_pd(_mm512_loadu_pd(A + 11), z1));
    /* b, dd and n in one vector: lanes 0-6 added, n's lane counted */
    __m512d v = _mm512_loadu_pd(bv);
    v = _mm512_mask_add_pd(v, 0x7F, v, z2);
    v = _mm512_castsi512_pd(
        _mm512_mask_add_epi64(_mm512_castpd_si512(v), 0x80, _mm512_castpd_si512(v), _mm512_set1_epi64(1)));
    _mm512_storeu_pd(bv, v);
    A[PK(0, 0)] += 1.0;
    A[PK(5, 5)] += 1.0;
}

_Static_assert(offsetof(struct skc_pair, dd) == offsetof(struct skc_pair, b) + 6 * sizeof(double) &&
                   offsetof(struct skc_pair, n) == offsetof(struct skc_pair, dd) + sizeof(double) &&
                   sizeof(uint64_t) == sizeof(double),
               "b, dd and n follow each other: the AVX-512 kernel updates them in one vector");

AVX512 static void add_row_avx512(struct skc_pair *row, const struct skc_pose *a, uint64_t mask,
                                  int count, const struct skc_pose *b)
{
    struct avx512_b B;
    avx512_b_load(&B, b);
    uint64_t todo = count >= 64 ? mask : mask & (((uint64_t)1 << count) - 1);
    for (; todo; todo &= todo - 1) {
        const int i = __builtin_ctzll(todo);
        avx512_terms(&row[i], &a[i], &B);
    }
}

AVX512 static void add_one_avx512(struct skc_pair *p, const struct skc_pose *a,
                                  const struct skc_pose *b)
{
    struct avx512_b B;
    avx512_b_load(&B, b);
    avx512_terms(p, a, &B);
}

/* The kernel in use, by its lanes (2 the portable one, 4 AVX2, 8 AVX-512F):
** looked up once, before main, so that each update only reads it. */
static int widest_lanes, lanes = 2;

__attribute__((constructor)) static void pick_kernel(void)
{
    __builtin_cpu_init();
    widest_lanes = __builtin_cpu_supports("avx512f") ? 8 : __builtin_cpu_supports("avx2") ? 4 : 2;
    lanes = widest_lanes;
}
#endif

int skc_pair_kernel(int most)
{
#ifdef PAIR_AVX2
    pick_kernel();
    lanes = most >= 8 && widest_lanes >= 8 ? 8 : most >= 4 && widest_lanes >= 4 ? 4 : 2;
    return lanes;
#else
    (void)most;
#if defined(__GNUC__) && !defined(SKC_PAIR_SCALAR)
    return 2;
#else
    return 1;
#endif
#endif
}

void skc_pair_add(struct skc_pair *p, const struct skc_pose *a, const struct skc_pose *b)
{
#ifdef PAIR_AVX2
    if (lanes == 8) {
        add_one_avx512(p, a, b);
        return;
    }
    if (lanes == 4) {
        add_one_avx2(p, a, b);
        return;
    }
#endif
    pair_add(p->A, p->b, &p->dd, a->R, a->t, b->R, b->t);
    p->n++;
}

void skc_pair_add_row(struct skc_pair *row, const struct skc_pose *a, uint64_t mask, int count,
                      const struct skc_pose *b)
{
#ifdef PAIR_AVX2
    if (lanes == 8) {
        add_row_avx512(row, a, mask, count, b);
        return;
    }
    if (lanes == 4) {
        add_row_avx2(row, a, mask, count, b);
        return;
    }
#endif
    /* b in a local: the stores into row cannot reach it, so its 12 numbers
    ** are loaded once for the whole row, not once a pair. */
    const struct skc_pose bl = *b;
    for (int i = 0; i < count; i++)
        if (mask >> i & 1u) {
            pair_add(row[i].A, row[i].b, &row[i].dd, a[i].R, a[i].t, bl.R, bl.t);
            row[i].n++;
        }
}

void skc_pair_merge(struct skc_pair *dst, const struct skc_pair *src)
{
    for (int i = 0; i < 21; i++)
        dst->A[i] += src->A[i];
    for (int i = 0; i < 6; i++)
        dst->b[i] += src->b[i];
    dst->dd += src->dd;
    dst->n += src->n;
}

void skc_pair_sub(struct skc_pair *dst, const struct skc_pair *src)
{
    for (int i = 0; i < 21; i++)
        dst->A[i] -= src->A[i];
    for (int i = 0; i < 6; i++)
        dst->b[i] -= src->b[i];
    dst->dd -= src->dd;
    dst->n -= src->n;
}

void skc_pair_unpack(const struct skc_pair *p, double A[36])
{
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++)
            A[6 * i + j] = A[6 * j + i] = p->A[PK(i, j)];
}

void skc_pair_swap(const struct skc_pair *p, struct skc_pair *out)
{
    /* x' = [l; c]: index i of the swapped system is (i + 3) % 6 of this one.
    ** Q' = [R_b -R_a], d' = t_a - t_b = -d, so A' is A permuted and so is
    ** b' = [-R_b^T d; R_a^T d]: no sign changes anywhere. */
    struct skc_pair s;
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++)
            s.A[PK(i, j)] = p->A[skc_pair_packed_index((i + 3) % 6, (j + 3) % 6)];
    for (int i = 0; i < 6; i++)
        s.b[i] = p->b[(i + 3) % 6];
    s.dd = p->dd;
    s.n = p->n;
    *out = s;
}

int skc_pair_plausible(const struct skc_pair *p)
{
    double n = (double)p->n, slack = 1e-6 * (n + 1.0);
    double r2 = 2.0 * SKC_MAX_RANGE_M;
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++) {
            double x = p->A[PK(i, j)];
            if (!isfinite(x))
                return 0;
            if ((i < 3) == (j < 3)) { /* a diagonal block: n I exactly */
                if (x != (i == j ? n : 0.0))
                    return 0;
            } else if (fabs(x) > n + slack) {
                return 0;
            }
        }
    for (int i = 0; i < 6; i++)
        if (!isfinite(p->b[i]) || fabs(p->b[i]) > r2 * n + slack)
            return 0;
    return isfinite(p->dd) && p->dd >= -slack && p->dd <= r2 * r2 * n + slack;
}
