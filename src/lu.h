/* The paper's dense LU (src/lu.c): fbf_lu_decompose, fbf_lu_backsubstitute and fbf_matrix_alloc
 * are declared in fiberfluid/paper.h; this header adds what the tests need. */
#ifndef FBF_LU_H
#define FBF_LU_H

#include "fiberfluid.h"

/* fbf_lu_decompose with the kernel version `version` of fbf__dense_kernels_pick (0 automatic,
 * 1 baseline C, 2 AVX2+FMA, 3 AVX-512); FBF_E_UNSUPPORTED when this build or CPU lacks it. */
fbf_status fbf__lu_decompose_version(double **a, int n, int *indx, double *d, int version);

#endif
