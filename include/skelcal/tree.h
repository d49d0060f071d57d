/*
** skelcal/tree.h: the hierarchy of bodies: given, or inferred as the minimum
** spanning tree over the joint residuals (O'Brien et al. section 3.3).
*/
#ifndef SKELCAL_TREE_H
#define SKELCAL_TREE_H

#include "skelcal/config.h"
#include "skelcal/error.h"
#include "skelcal/pair.h"

struct skc_tree {
    int n;                          /* bodies 0..n-1 */
    int root;                       /* the main root; -1 when n == 0 */
    int parent[SKC_MAX_SENSORS];    /* parent body, -1 for a root */
    int order[SKC_MAX_SENSORS];     /* every body, each after its parent */
    int component[SKC_MAX_SENSORS]; /* 0 for the root's tree; bodies no edge
                                    ** reaches form trees 1, 2, ... of their own */
    int components;
};

/* Minimum spanning tree (Prim, O(n^2)) of the complete graph whose edge (i, j)
** weighs w[i*n + j] (symmetric; INFINITY = no edge, e.g. a pair never fitted).
** Oriented away from root when root >= 0, else away from the tree's centre
** (least eccentricity in edges; ties: least total distance, then lowest index).
** Where no edge reaches a body it roots a tree of its own (component > 0).
** SKC_ERR_ARG for n outside 1..SKC_MAX_SENSORS or root >= n. */
skc_status skc_tree_mst(int n, const double *w, int root, struct skc_tree *t) SKC_CHECK;

/* Tree from given parents (-1 marks a root). SKC_ERR_ARG when a parent is out
** of range, a body is its own ancestor (a cycle), or there is no root. The
** first root (lowest index) is the main one. */
skc_status skc_tree_from_parents(int n, const int *parent, struct skc_tree *t) SKC_CHECK;

/* The tree's centre among the bodies of component comp (see skc_tree_mst). */
int skc_tree_centre(const struct skc_tree *t, int comp);

/* Re-orient the tree (same edges) away from a new root in its component. */
skc_status skc_tree_reroot(struct skc_tree *t, int root) SKC_CHECK;

/* ---- robust inference: motion-weighted evidence, sensor floors ------------
**
** The plain rule above weighs each pair by its residual rms over the whole
** take. A sensor that sits loosely (the paper's pelvis sensor on a battery
** pack) inflates every joint of its body, and the tree then routes round it:
** an upper leg parented to the other upper leg (or to the chest), exactly the
** paper's walk failure. Two changes, measured in tools/accuracy/ACCURACY.md:
**
** 1. Evidence weighted by motion. The take is cut into blocks of
**    SKC_TREE_BLOCK_S seconds; each block's sums enter a pair's evidence with
**    the weight g = (s5/s1)^2 of that block alone (s the singular values of
**    its Q; s5/s1 is half the rms relative angle of the two bodies within the
**    block). The weight is the weighted residual rms at the weighted fit. A
**    true joint holds while its bodies turn about it; a loose sensor's wobble
**    is a small relative rotation, and a false pair's inconsistency shows
**    exactly where its bodies turn most. Blocks at rest weigh nothing.
** 2. Sensor floors. Each sensor's floor b_i is its best (lightest) pair; the
**    tree is the minimum spanning tree of e_ij = w_ij^2 - share (b_i^2 + b_j^2):
**    the residual variance in excess of what the two sensors' own best joints
**    show, so a sensor that is noisy everywhere does not lose its children.
**    Only the order of the e_ij matters (they may be negative).
*/

/* The rules' tunables (block length, SKC_TREE_EVIDENCE, the floor share) are
** in skelcal/config.h. */

/* One pair's evidence: the running sums at the start of the open block, and
** the weighted sums of the closed blocks (sum.n counts their frames). Zeroed
** (skc_tree_evidence_reset) it is empty and the open block is everything. */
struct skc_tree_evidence {
    struct skc_pair mark;
    struct skc_pair sum;
    double wn;           /* sum of g * frames over the closed blocks */
    uint64_t mark_frame; /* the caller's: its last frame in mark (0: none) */
};

void skc_tree_evidence_reset(struct skc_tree_evidence *e);

/* Close the open block of the pair whose running sums are `running`: the
** frames since mark enter the evidence with their weight g, and mark becomes
** running. A block of fewer than SKC_MIN_FRAMES frames stays open (it joins
** the next one); one the eigen-solver cannot solve is dropped. Running sums
** with fewer frames than mark (reset without the evidence) start it afresh. */
void skc_tree_evidence_close(struct skc_tree_evidence *e, const struct skc_pair *running);

/* Frame x (its contribution to the pair), of a closed block, leaves the
** evidence (a corrupted record found later: the caller takes it out of the
** running sums too): out of mark, so the open block keeps its frames, and
** out of the closed blocks' sums at their mean weight wn / sum.n (a block's
** own weight is not kept; one frame of the hundreds it weighs barely moves
** it). */
void skc_tree_evidence_take_back(struct skc_tree_evidence *e, const struct skc_pair *x);

/* The pair's weight (m): the weighted residual rms of the closed blocks and
** the open one (running - mark), INFINITY when the weighted fit is
** undetermined or there is no evidence. SKC_ERR_NUM if the eigen-solver fails. */
skc_status skc_tree_evidence_weight(const struct skc_tree_evidence *e,
                                    const struct skc_pair *running, double *w) SKC_CHECK;

/* Minimum spanning tree over the floored weights e_ij (rule 2) of w (as for
** skc_tree_mst: symmetric, INFINITY = no edge); share = 0 is skc_tree_mst.
** Oriented and split into components as skc_tree_mst does. SKC_ERR_ARG as
** skc_tree_mst, or for share < 0. */
skc_status skc_tree_mst_floor(int n, const double *w, double share, int root,
                              struct skc_tree *t) SKC_CHECK;

#endif
