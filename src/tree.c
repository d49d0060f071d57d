/*
** tree.c: hierarchies (include/skelcal/tree.h). Undirected edges are kept as
** parent links; orienting or re-rooting walks them from the new root.
*/
#include "skelcal/tree.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "skelcal/joint.h"

/* adjacency from parent links (both directions) */
static void adjacency(const struct skc_tree *t, unsigned char adj[SKC_MAX_SENSORS][SKC_MAX_SENSORS])
{
    for (int i = 0; i < t->n; i++)
        for (int j = 0; j < t->n; j++)
            adj[i][j] = 0;
    for (int i = 0; i < t->n; i++)
        if (t->parent[i] >= 0)
            adj[i][t->parent[i]] = adj[t->parent[i]][i] = 1;
}

/* Breadth-first from src over adj: hop distances (-1 unreachable), parents,
** visit order appended to order[*k]. */
static void bfs(int n, unsigned char adj[SKC_MAX_SENSORS][SKC_MAX_SENSORS], int src, int *dist,
                int *parent, int *order, int *k)
{
    int queue[SKC_MAX_SENSORS], head = 0, tail = 0;
    for (int i = 0; i < n; i++)
        dist[i] = -1;
    dist[src] = 0;
    parent[src] = -1;
    queue[tail++] = src;
    while (head < tail) {
        int u = queue[head++];
        if (order)
            order[(*k)++] = u;
        for (int v = 0; v < n; v++)
            if (adj[u][v] && dist[v] < 0) {
                dist[v] = dist[u] + 1;
                parent[v] = u;
                queue[tail++] = v;
            }
    }
}

/* Orient every component from roots[comp] (roots[0] = main root). */
static void orient(struct skc_tree *t, const int *roots)
{
    unsigned char adj[SKC_MAX_SENSORS][SKC_MAX_SENSORS];
    int dist[SKC_MAX_SENSORS], k = 0;
    adjacency(t, adj);
    for (int c = 0; c < t->components; c++)
        bfs(t->n, adj, roots[c], dist, t->parent, t->order, &k);
    t->root = roots[0];
}

/* Label components, the one holding `first` as 0. */
static void label(struct skc_tree *t, int first, int *roots)
{
    unsigned char adj[SKC_MAX_SENSORS][SKC_MAX_SENSORS];
    int dist[SKC_MAX_SENSORS], par[SKC_MAX_SENSORS];
    adjacency(t, adj);
    for (int i = 0; i < t->n; i++)
        t->component[i] = -1;
    t->components = 0;
    for (int s = -1; s < t->n; s++) {
        int src = s < 0 ? first : s;
        if (t->component[src] >= 0)
            continue;
        bfs(t->n, adj, src, dist, par, NULL, NULL);
        for (int i = 0; i < t->n; i++)
            if (dist[i] >= 0)
                t->component[i] = t->components;
        roots[t->components++] = src;
    }
}

int skc_tree_centre(const struct skc_tree *t, int comp)
{
    unsigned char adj[SKC_MAX_SENSORS][SKC_MAX_SENSORS];
    int dist[SKC_MAX_SENSORS], par[SKC_MAX_SENSORS], best = -1, best_ecc = 0, best_sum = 0;
    adjacency(t, adj);
    for (int u = 0; u < t->n; u++) {
        if (t->component[u] != comp)
            continue;
        bfs(t->n, adj, u, dist, par, NULL, NULL);
        int ecc = 0, sum = 0;
        for (int v = 0; v < t->n; v++)
            if (dist[v] > 0) {
                ecc = dist[v] > ecc ? dist[v] : ecc;
                sum += dist[v];
            }
        if (best < 0 || ecc < best_ecc || (ecc == best_ecc && sum < best_sum)) {
            best = u;
            best_ecc = ecc;
            best_sum = sum;
        }
    }
    return best;
}

/* Edge (u, v) as the tree sees it: the weight itself, or with sensor floors
** (floor2 != NULL) its excess w^2 - share (b_u^2 + b_v^2). */
static double edge(int n, const double *w, const double *floor2, double share, int u, int v)
{
    double x = w[u * n + v];
    if (!floor2 || !isfinite(x))
        return x;
    return x * x - share * (floor2[u] + floor2[v]);
}

static void mst(int n, const double *w, const double *floor2, double share, int root,
                struct skc_tree *t)
{
    t->n = n;
    /* Prim from body 0; bodies no finite edge reaches start trees of their own. */
    int in[SKC_MAX_SENSORS] = {0}, link[SKC_MAX_SENSORS];
    double best[SKC_MAX_SENSORS];
    for (int i = 0; i < n; i++) {
        best[i] = (double)INFINITY;
        link[i] = -1;
        t->parent[i] = -1;
    }
    for (int added = 0; added < n; added++) {
        int u = -1;
        for (int i = 0; i < n; i++)
            if (!in[i] && (u < 0 || best[i] < best[u]))
                u = i;
        in[u] = 1;
        t->parent[u] = isfinite(best[u]) ? link[u] : -1;
        for (int v = 0; v < n; v++) {
            if (in[v])
                continue;
            double e = edge(n, w, floor2, share, u, v);
            if (e < best[v]) {
                best[v] = e;
                link[v] = u;
            }
        }
    }
    int roots[SKC_MAX_SENSORS];
    label(t, root >= 0 ? root : 0, roots);
    if (root < 0) {
        /* the main tree is the largest component; each rooted at its centre */
        int size[SKC_MAX_SENSORS] = {0}, big = 0;
        for (int i = 0; i < n; i++)
            size[t->component[i]]++;
        for (int c = 1; c < t->components; c++)
            if (size[c] > size[big])
                big = c;
        label(t, roots[big], roots);
        for (int c = 0; c < t->components; c++)
            roots[c] = skc_tree_centre(t, c);
    }
    orient(t, roots);
}

skc_status skc_tree_mst(int n, const double *w, int root, struct skc_tree *t)
{
    if (n < 1 || n > SKC_MAX_SENSORS || root >= n)
        return SKC_ERR_ARG;
    mst(n, w, NULL, 0.0, root, t);
    return SKC_OK;
}

skc_status skc_tree_from_parents(int n, const int *parent, struct skc_tree *t)
{
    if (n < 1 || n > SKC_MAX_SENSORS)
        return SKC_ERR_ARG;
    int first_root = -1;
    for (int i = 0; i < n; i++) {
        if (parent[i] < -1 || parent[i] >= n || parent[i] == i)
            return SKC_ERR_ARG;
        if (parent[i] < 0 && first_root < 0)
            first_root = i;
        /* a cycle: walking up never reaches a root */
        int u = i, steps = 0;
        while (u >= 0 && steps <= n) {
            u = parent[u];
            steps++;
        }
        if (u >= 0)
            return SKC_ERR_ARG;
    }
    if (first_root < 0)
        return SKC_ERR_ARG;
    t->n = n;
    for (int i = 0; i < n; i++)
        t->parent[i] = parent[i];
    int roots[SKC_MAX_SENSORS], k = 0;
    /* roots of the given forest, the first one main */
    roots[k++] = first_root;
    for (int i = 0; i < n; i++)
        if (parent[i] < 0 && i != first_root)
            roots[k++] = i;
    /* component numbers follow the roots' order */
    for (int c = 0; c < k; c++)
        for (int i = 0; i < n; i++) {
            int u = i;
            while (parent[u] >= 0)
                u = parent[u];
            if (u == roots[c])
                t->component[i] = c;
        }
    t->components = k;
    orient(t, roots);
    return SKC_OK;
}

skc_status skc_tree_reroot(struct skc_tree *t, int root)
{
    if (root < 0 || root >= t->n)
        return SKC_ERR_ARG;
    int roots[SKC_MAX_SENSORS];
    label(t, root, roots);
    for (int c = 1; c < t->components; c++) {
        /* keep the other trees' roots where they were */
        for (int i = 0; i < t->n; i++)
            if (t->component[i] == c && t->parent[i] < 0)
                roots[c] = i;
    }
    orient(t, roots);
    return SKC_OK;
}

/* ---- robust inference (tree.h: motion-weighted evidence, sensor floors) ---- */

void skc_tree_evidence_reset(struct skc_tree_evidence *e)
{
    memset(e, 0, sizeof *e);
}

/* acc += g * blk (sums scaled, frames counted as they are) */
static void add_scaled(struct skc_pair *acc, double *wn, const struct skc_pair *blk, double g)
{
    for (int i = 0; i < 21; i++)
        acc->A[i] += g * blk->A[i];
    for (int i = 0; i < 6; i++)
        acc->b[i] += g * blk->b[i];
    acc->dd += g * blk->dd;
    acc->n += blk->n;
    *wn += g * (double)blk->n;
}

/* A block's weight: (s5/s1)^2 of its own fit; -1 when it cannot be solved. */
static double block_weight(const struct skc_pair *blk)
{
    struct skc_joint j;
    if (skc_joint_solve(blk, &j) != SKC_OK || !(j.sv[0] > 0.0))
        return -1.0;
    double r = j.sv[4] / j.sv[0];
    return r * r;
}

void skc_tree_evidence_close(struct skc_tree_evidence *e, const struct skc_pair *running)
{
    if (running->n < e->mark.n) /* the pair was reset, its evidence not: start again */
        skc_tree_evidence_reset(e);
    struct skc_pair blk = *running;
    skc_pair_sub(&blk, &e->mark);
    if (blk.n < SKC_MIN_FRAMES)
        return;
    double g = block_weight(&blk);
    if (g >= 0.0)
        add_scaled(&e->sum, &e->wn, &blk, g);
    e->mark = *running;
}

void skc_tree_evidence_take_back(struct skc_tree_evidence *e, const struct skc_pair *x)
{
    skc_pair_sub(&e->mark, x);
    if (e->sum.n < x->n || e->sum.n == 0)
        return;
    double g = e->wn / (double)e->sum.n;
    for (int i = 0; i < 21; i++)
        e->sum.A[i] -= g * x->A[i];
    for (int i = 0; i < 6; i++)
        e->sum.b[i] -= g * x->b[i];
    e->sum.dd -= g * x->dd;
    e->sum.n -= x->n;
    e->wn -= g * (double)x->n;
}

skc_status skc_tree_evidence_weight(const struct skc_tree_evidence *e,
                                    const struct skc_pair *running, double *w)
{
    struct skc_pair sum = e->sum, open = *running;
    double wn = e->wn;
    if (running->n < e->mark.n) { /* reset underneath: only the running sums count */
        skc_pair_reset(&sum);
        wn = 0.0;
    } else {
        skc_pair_sub(&open, &e->mark);
    }
    if (open.n >= SKC_MIN_FRAMES) {
        double g = block_weight(&open);
        if (g >= 0.0)
            add_scaled(&sum, &wn, &open, g);
    }
    *w = (double)INFINITY;
    if (!(wn > 0.0))
        return SKC_OK;
    struct skc_joint j;
    skc_status st = skc_joint_solve(&sum, &j);
    if (st != SKC_OK)
        return st;
    if (j.type == SKC_JOINT_UNDETERMINED)
        return SKC_OK;
    double x[6] = {j.c[0], j.c[1], j.c[2], j.l[0], j.l[1], j.l[2]};
    *w = sqrt(skc_pair_sse(&sum, x) / wn);
    return SKC_OK;
}

skc_status skc_tree_mst_floor(int n, const double *w, double share, int root,
                              struct skc_tree *t)
{
    if (n < 1 || n > SKC_MAX_SENSORS || root >= n || !(share >= 0.0))
        return SKC_ERR_ARG;
    /* each body's floor: its lightest pair, squared (0 when it has none) */
    double floor2[SKC_MAX_SENSORS];
    for (int i = 0; i < n; i++) {
        double b = (double)INFINITY;
        for (int j = 0; j < n; j++)
            if (j != i && w[i * n + j] < b)
                b = w[i * n + j];
        floor2[i] = isfinite(b) ? b * b : 0.0;
    }
    mst(n, w, floor2, share, root, t);
    return SKC_OK;
}
