/* peer.c: the paper's batch method through LAPACKE, and on a chosen library (peer.h). */
#define _GNU_SOURCE /* RTLD_DEEPBIND, dladdr */
#include "peer.h"

#include <dlfcn.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void skc_peer_rows(double *Q, double *d, size_t rows, size_t r, const double Ra[9],
                   const double ta[3], const double Rb[9], const double tb[3])
{
    for (int i = 0; i < 3; i++, r++) {
        for (int j = 0; j < 3; j++) {
            Q[(size_t)j * rows + r] = Ra[3 * i + j];
            Q[(size_t)(3 + j) * rows + r] = -Rb[3 * i + j];
        }
        d[r] = tb[i] - ta[i];
    }
}

/* x from the SVD's factors: sum over kept singular values of (u_k . d) / s_k v_k. */
static void svd_solution(const double s[6], const double *U, const double VT[36],
                         const double *d, size_t rows, double x[6])
{
    for (int i = 0; i < 6; i++)
        x[i] = 0.0;
    for (int k = 0; k < 6; k++) {
        if (s[k] <= 1e-7 * s[0])
            continue;
        double ud = 0.0;
        const double *uk = U + (size_t)k * rows;
        for (size_t q = 0; q < rows; q++)
            ud += uk[q] * d[q];
        for (int i = 0; i < 6; i++)
            x[i] += ud / s[k] * VT[k + 6 * i];
    }
}

int skc_peer_solve(double *Q, const double *d, double *U, size_t rows, double x[6])
{
    double s[6], VT[36], superb[5];
    lapack_int lr = (lapack_int)rows;
    for (int i = 0; i < 6; i++)
        x[i] = 0.0;
    if (LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'S', 'A', lr, 6, Q, lr, s, U, lr, VT, 6, superb) != 0)
        return -1;
    svd_solution(s, U, VT, d, rows, x);
    return 0;
}

/* ---- libraries ---------------------------------------------------------------- */

static void where(void *fn, char *out, size_t cap)
{
    Dl_info info;
    char real[4096];
    if (fn && dladdr(fn, &info) && info.dli_fname) {
        const char *f = realpath(info.dli_fname, real) ? real : info.dli_fname;
        size_t n = strlen(f);
        if (n >= cap)
            f += n - (cap - 1); /* the tail: the name, not the root */
        memcpy(out, f, strlen(f) + 1);
    } else {
        snprintf(out, cap, "?");
    }
}

/* dlsym's void * to a function pointer: POSIX guarantees the conversion. */
#define SYM(h, name, type) ((type *)(size_t)dlsym((h), (name)))

static int fill(struct skc_peer_lib *l, void *h)
{
    l->dgesvd = SYM(h, "dgesvd_", skc_dgesvd_fn);
    l->dsyev = SYM(h, "dsyev_", skc_dsyev_fn);
    l->dsyrk = SYM(h, "dsyrk_", skc_dsyrk_fn);
    l->dgemv = SYM(h, "dgemv_", skc_dgemv_fn);
    where((void *)(size_t)l->dgesvd, l->lapack, sizeof l->lapack);
    where((void *)(size_t)l->dsyrk, l->blas, sizeof l->blas);
    return l->dgesvd && l->dsyev && l->dsyrk && l->dgemv ? 0 : -1;
}

int skc_peer_lib_system(struct skc_peer_lib *l)
{
    memset(l, 0, sizeof *l);
    l->name = "netlib";
    l->lapacke = 1;
    /* LAPACKE_dgesvd is linked: its LAPACK and BLAS are in the global scope */
    snprintf(l->detail, sizeof l->detail, "the system's liblapack.so.3 / libblas.so.3");
    return fill(l, RTLD_DEFAULT);
}

int skc_peer_lib_openblas(struct skc_peer_lib *l, char *why, size_t cap)
{
    memset(l, 0, sizeof *l);
    l->name = "OpenBLAS";
    const char *path = getenv("SKC_OPENBLAS");
    if (!path || !*path)
        path = SKC_OPENBLAS_DEFAULT;
    /* read by OpenBLAS when it loads: one thread from the start */
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND);
    if (!h) {
        snprintf(why, cap, "%s (install it: sh tools/deps.sh bench; or set SKC_OPENBLAS)",
                 dlerror());
        return -1;
    }
    typedef void set_fn(int);
    typedef char *str_fn(void);
    typedef int int_fn(void);
    set_fn *set_threads = SYM(h, "openblas_set_num_threads", set_fn);
    str_fn *config = SYM(h, "openblas_get_config", str_fn);
    str_fn *core = SYM(h, "openblas_get_corename", str_fn);
    int_fn *threads = SYM(h, "openblas_get_num_threads", int_fn);
    if (!set_threads || !config || !core || !threads) {
        snprintf(why, cap, "%s is not OpenBLAS (no openblas_get_config)", path);
        return -1;
    }
    set_threads(1);
    const char *ct = getenv("OPENBLAS_CORETYPE");
    snprintf(l->detail, sizeof l->detail, "%s; kernel %s%s%s; %d thread(s)", config(), core(),
             ct ? ", OPENBLAS_CORETYPE=" : "", ct ? ct : "", threads());
    if (fill(l, h) != 0) {
        snprintf(why, cap, "%s lacks dgesvd_, dsyev_, dsyrk_ or dgemv_", path);
        return -1;
    }
    return 0;
}

int skc_peer_libs_open(struct skc_peer_lib *sys, struct skc_peer_lib *ob, FILE *out)
{
    char why[512];
    if (skc_peer_lib_system(sys) != 0)
        return -1;
    int have_ob = skc_peer_lib_openblas(ob, why, sizeof why) == 0;
    fprintf(out, "peers ran on:\n  netlib    LAPACKE_dgesvd; dgesvd_ %s; dsyrk_ %s\n", sys->lapack,
            sys->blas);
    if (have_ob)
        fprintf(out, "  OpenBLAS  dgesvd_ %s (%s)\n", ob->lapack, ob->detail);
    else
        fprintf(out, "  OpenBLAS  not loaded: %s\n", why);
    return have_ob;
}

/* Grown as needed, kept: a benchmark's scratch, not skelcal's memory. */
static double *work;
static int work_len;

static int want_work(int n)
{
    if (n <= work_len)
        return 0;
    double *w = realloc(work, (size_t)n * sizeof *w);
    if (!w)
        return -1;
    work = w;
    work_len = n;
    return 0;
}

static int solve_svd(const struct skc_peer_lib *l, double *Q, const double *d, double *U,
                     size_t rows, double x[6])
{
    if (l->lapacke)
        return skc_peer_solve(Q, d, U, rows, x);
    /* as LAPACKE_dgesvd does it for column-major input: ask, then call */
    int m = (int)rows, n = 6, info = 0, query = -1;
    double s[6], VT[36], best = 0.0;
    l->dgesvd("S", "A", &m, &n, Q, &m, s, U, &m, VT, &n, &best, &query, &info, 1, 1);
    if (info != 0 || want_work((int)best) != 0)
        return -1;
    int lwork = (int)best;
    l->dgesvd("S", "A", &m, &n, Q, &m, s, U, &m, VT, &n, work, &lwork, &info, 1, 1);
    if (info != 0)
        return -1;
    svd_solution(s, U, VT, d, rows, x);
    return 0;
}

static int solve_normal(const struct skc_peer_lib *l, const double *Q, const double *d,
                        size_t rows, double x[6])
{
    int m = (int)rows, n = 6, one = 1, info = 0, query = -1;
    double A[36], b[6], w[6], best = 0.0;
    const double alpha = 1.0, beta = 0.0;
    l->dsyrk("U", "T", &n, &m, &alpha, Q, &m, &beta, A, &n, 1, 1); /* A = Q^T Q */
    l->dgemv("T", &m, &n, &alpha, Q, &m, d, &one, &beta, b, &one, 1); /* b = Q^T d */
    l->dsyev("V", "U", &n, A, &n, w, &best, &query, &info, 1, 1);
    if (info != 0 || want_work((int)best) != 0)
        return -1;
    int lwork = (int)best;
    l->dsyev("V", "U", &n, A, &n, w, work, &lwork, &info, 1, 1);
    if (info != 0)
        return -1;
    /* eigenvalues ascending, A's columns the vectors; the SVD's threshold
    ** on singular values is (1e-7)^2 on these */
    for (int i = 0; i < 6; i++)
        x[i] = 0.0;
    for (int k = 0; k < 6; k++) {
        if (!(w[k] > 1e-14 * w[5]))
            continue;
        const double *v = A + 6 * k;
        double vb = 0.0;
        for (int i = 0; i < 6; i++)
            vb += v[i] * b[i];
        for (int i = 0; i < 6; i++)
            x[i] += vb / w[k] * v[i];
    }
    return 0;
}

int skc_peer_solve_on(const struct skc_peer_lib *l, enum skc_peer_method how, double *Q,
                      const double *d, double *U, size_t rows, double x[6])
{
    return how == SKC_PEER_SVD ? solve_svd(l, Q, d, U, rows, x)
                               : solve_normal(l, Q, d, rows, x);
}
