/*
** peer.h: the paper's batch method, the peer the benchmarks measure skelcal
** beside (bench_core, bench_peers, bench_load): per pair, stack Q = [R_a -R_b]
** (3n x 6) and d = t_b - t_a over the frames, SVD through LAPACKE dgesvd, the
** pseudo-inverse solution (singular values under 1e-7 of the largest
** dropped). Q is column-major, LAPACK's own order: the row-major interface
** transposes a 3n x 6 matrix first, at about 5x the SVD's cost, which would
** handicap the peer.
**
** Besides the system's LAPACK (Debian's alternative: netlib's reference
** code), the same methods on OpenBLAS, the library a user who cares about
** speed would link: loaded by the benchmark alone, from its own directory
** (dlopen with RTLD_DEEPBIND, so its LAPACK calls its own BLAS and nothing
** of it reaches the system's), on one thread. And skelcal's own algorithm
** done with a library: the normal equations Q^T Q by dsyrk, Q^T d by dgemv,
** their eigen-decomposition by dsyev, the same pseudo-inverse.
*/
#ifndef SKELCAL_TOOLS_PEER_H
#define SKELCAL_TOOLS_PEER_H

#include <stddef.h>
#include <stdio.h>

/* One frame's three rows, from row r, of the rows-row system. */
void skc_peer_rows(double *Q, double *d, size_t rows, size_t r, const double Ra[9],
                   const double ta[3], const double Rb[9], const double tb[3]);

/* x = pinv(Q) d through the system's LAPACKE_dgesvd. Q (rows x 6, destroyed)
** and U (rows x 6) are the caller's. 0, or -1 when dgesvd fails. */
int skc_peer_solve(double *Q, const double *d, double *U, size_t rows, double x[6]);

/* ---- the same on a chosen library ----------------------------------------- */

/* LAPACK's and BLAS's Fortran entries (gfortran's hidden string lengths
** last), as LAPACKE calls them. */
typedef void skc_dgesvd_fn(const char *, const char *, const int *, const int *, double *,
                           const int *, double *, double *, const int *, double *, const int *,
                           double *, const int *, int *, size_t, size_t);
typedef void skc_dsyev_fn(const char *, const char *, const int *, double *, const int *,
                          double *, double *, const int *, int *, size_t, size_t);
typedef void skc_dsyrk_fn(const char *, const char *, const int *, const int *, const double *,
                          const double *, const int *, const double *, double *, const int *,
                          size_t, size_t);
typedef void skc_dgemv_fn(const char *, const int *, const int *, const double *, const double *,
                          const int *, const double *, const int *, const double *, double *,
                          const int *, size_t);

struct skc_peer_lib {
    const char *name;   /* "netlib" or "OpenBLAS" */
    int lapacke;        /* the SVD through the linked LAPACKE_dgesvd (the system's) */
    char lapack[256];   /* the file dgesvd_ was found in */
    char blas[256];     /* the file dsyrk_ was found in */
    char detail[256];   /* OpenBLAS: its configuration, kernel, threads */
    skc_dgesvd_fn *dgesvd;
    skc_dsyev_fn *dsyev;
    skc_dsyrk_fn *dsyrk;
    skc_dgemv_fn *dgemv;
};

/* The system's libraries, as the program was linked (LAPACKE, liblapack.so.3,
** libblas.so.3). 0, or -1 when a symbol is missing. */
int skc_peer_lib_system(struct skc_peer_lib *l);

/* OpenBLAS from $SKC_OPENBLAS (a libopenblas.so.0), else from where
** `sh tools/deps.sh bench` unpacks Debian's libopenblas0-pthread
** (SKC_OPENBLAS_DEFAULT), on one thread (OPENBLAS_NUM_THREADS=1, then
** openblas_set_num_threads(1)). 0, or -1 with the reason in why. */
#ifndef SKC_OPENBLAS_DEFAULT
#define SKC_OPENBLAS_DEFAULT \
    "/opt/skelcal-openblas/usr/lib/x86_64-linux-gnu/openblas-pthread/libopenblas.so.0"
#endif
int skc_peer_lib_openblas(struct skc_peer_lib *l, char *why, size_t cap);

/* Both of the above, and the lines saying which file every peer ran on
** (printed to out). Returns 1 with OpenBLAS, 0 without (said in the lines),
** -1 when the system's LAPACK lacks a symbol (nothing printed). */
int skc_peer_libs_open(struct skc_peer_lib *sys, struct skc_peer_lib *ob, FILE *out);

enum skc_peer_method {
    SKC_PEER_SVD,    /* the paper's: dgesvd of the stack */
    SKC_PEER_NORMAL  /* skelcal's algorithm in a library: dsyrk + dgemv + dsyev */
};

/* x = pinv(Q) d by the method on library l. Q (rows x 6) is destroyed by the
** SVD and kept by the normal equations; U (rows x 6, the SVD's only) is the
** caller's. 0, or -1 when the library reports a failure. */
int skc_peer_solve_on(const struct skc_peer_lib *l, enum skc_peer_method how, double *Q,
                      const double *d, double *U, size_t rows, double x[6]);

#endif
