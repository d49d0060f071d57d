/*
** pair_block.c: single-precision block sums of the pair accumulators
** (include/skelcal/pair_block.h has the algebra and the error bounds).
*/
#include "skelcal/pair_block.h"

#include <string.h>

void skc_pair_blocks_init(struct skc_pair_blocks *B)
{
    memset(B, 0, sizeof *B);
}

/* p += one open block of a pair: its float sums s, the sums of both
** sensors' rotations over the same frames (sRa, sRb), the separation D0 the
** frames were centred on and the sum of their offsets from it, sd (the
** algebra of pair_block.h). */
static void fold_sums(const struct skc_pair_fsum *s, const float *sRa, const float *sRb,
                      const double D0[3], const double sd[3], struct skc_pair *p)
{
    double N = (double)s->n;
    for (int i = 0; i < 6; i++)
        p->A[skc_pair_packed_index(i, i)] += N;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            p->A[skc_pair_packed_index(i, 3 + j)] -= (double)s->M[3 * i + j];
    for (int i = 0; i < 3; i++) {
        double ca = 0.0, cb = 0.0; /* (sum R)^T D0, column i */
        for (int r = 0; r < 3; r++) {
            ca += (double)sRa[3 * r + i] * D0[r];
            cb += (double)sRb[3 * r + i] * D0[r];
        }
        p->b[i] += (double)s->bc[i] + ca;
        p->b[3 + i] -= (double)s->bl[i] + cb;
    }
    p->dd += (double)s->dd + 2.0 * (D0[0] * sd[0] + D0[1] * sd[1] + D0[2] * sd[2]) +
             N * (D0[0] * D0[0] + D0[1] * D0[1] + D0[2] * D0[2]);
    p->n += s->n;
}

static void fold(const struct skc_pair_blocks *B, struct skc_pair_fsum *s, struct skc_pair *p,
                 int a, int b)
{
    double D0[3], sd[3];
    for (int r = 0; r < 3; r++) {
        D0[r] = B->t0[b][r] - B->t0[a][r];
        sd[r] = (double)B->sp[b][r] - (double)B->sp[a][r];
    }
    fold_sums(s, B->sR[a], B->sR[b], D0, sd, p);
    memset(s, 0, sizeof *s);
}

void skc_pair_blocks_flush(struct skc_pair_blocks *B, struct skc_pair *pairs, int n_sensors)
{
    if (B->frames > 0)
        for (int j = 1; j < n_sensors; j++)
            for (int i = 0; i < j; i++) {
                int k = j * (j - 1) / 2 + i;
                if (B->pair[k].n > 0)
                    fold(B, &B->pair[k], &pairs[k], i, j);
            }
    B->frames = 0;
    B->mask = 0;
}

void skc_pair_blocks_peek(const struct skc_pair_blocks *B, const struct skc_pair *pairs, int k,
                          struct skc_pair *out)
{
    *out = pairs[k];
    if (B->frames == 0 || B->pair[k].n == 0)
        return;
    int j = 1;
    while ((j + 1) * j / 2 <= k)
        j++;
    int i = k - j * (j - 1) / 2;
    double D0[3], sd[3];
    for (int r = 0; r < 3; r++) {
        D0[r] = B->t0[j][r] - B->t0[i][r];
        sd[r] = (double)B->sp[j][r] - (double)B->sp[i][r];
    }
    fold_sums(&B->pair[k], B->sR[i], B->sR[j], D0, sd, out);
}

void skc_pair_blocks_frame(struct skc_pair_blocks *B, struct skc_pair *pairs, int n_sensors,
                           uint64_t ok, const struct skc_pose *pose)
{
    static const uint64_t one = 1;
    if (B->frames > 0 && (ok != B->mask || B->frames >= SKC_PAIR_BLOCK_FRAMES))
        skc_pair_blocks_flush(B, pairs, n_sensors);
    int first = B->frames == 0;
    B->mask = ok;
    B->frames++;
    for (int s = 0; s < n_sensors; s++) {
        if (!(ok & one << s))
            continue;
        const struct skc_pose *q = &pose[s];
        if (first) {
            memcpy(B->t0[s], q->t, sizeof B->t0[s]);
            memset(B->sR[s], 0, sizeof B->sR[s]);
            memset(B->sp[s], 0, sizeof B->sp[s]);
        }
        for (int i = 0; i < 9; i++) {
            B->R[s][i] = (float)q->R[i];
            B->sR[s][i] += B->R[s][i];
        }
        for (int i = 0; i < 3; i++) {
            B->p[s][i] = (float)(q->t[i] - B->t0[s][i]);
            B->sp[s][i] += B->p[s][i];
        }
    }
}

/* One frame's terms into s, from float rotations and the offset d of the
** separation from the block's (the float arithmetic of skc_pair_add). */
static void add_terms(struct skc_pair_fsum *s, const float *Ra, const float *Rb, float d0, float d1,
                      float d2)
{
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            s->M[3 * i + j] += Ra[i] * Rb[j] + Ra[3 + i] * Rb[3 + j] + Ra[6 + i] * Rb[6 + j];
        s->bc[i] += Ra[i] * d0 + Ra[3 + i] * d1 + Ra[6 + i] * d2;
        s->bl[i] += Rb[i] * d0 + Rb[3 + i] * d1 + Rb[6 + i] * d2;
    }
    s->dd += d0 * d0 + d1 * d1 + d2 * d2;
    s->n++;
}

void skc_pair_blocks_add(struct skc_pair_blocks *B, int k, int a, int b)
{
    add_terms(&B->pair[k], B->R[a], B->R[b], B->p[b][0] - B->p[a][0], B->p[b][1] - B->p[a][1],
              B->p[b][2] - B->p[a][2]);
}

void skc_pair_fone_add(struct skc_pair_fone *f, const float Ra[9], const float Rb[9],
                       const double d[3])
{
    if (f->s.n == 0) {
        memcpy(f->D0, d, sizeof f->D0);
        memset(f->sRa, 0, sizeof f->sRa);
        memset(f->sRb, 0, sizeof f->sRb);
        memset(f->sd, 0, sizeof f->sd);
    }
    float e[3];
    for (int i = 0; i < 3; i++) {
        e[i] = (float)(d[i] - f->D0[i]);
        f->sd[i] += e[i];
    }
    for (int i = 0; i < 9; i++) {
        f->sRa[i] += Ra[i];
        f->sRb[i] += Rb[i];
    }
    add_terms(&f->s, Ra, Rb, e[0], e[1], e[2]);
}

void skc_pair_fone_peek(const struct skc_pair_fone *f, struct skc_pair *p)
{
    if (f->s.n == 0)
        return;
    const double sd[3] = {(double)f->sd[0], (double)f->sd[1], (double)f->sd[2]};
    fold_sums(&f->s, f->sRa, f->sRb, f->D0, sd, p);
}

void skc_pair_fone_fold(struct skc_pair_fone *f, struct skc_pair *p)
{
    skc_pair_fone_peek(f, p);
    memset(f, 0, sizeof *f);
}
