#pragma once
// The dense kernel of the supernodal block Cholesky: the three columns that one block column of a
// supernode receives from a descendant's panel. Runs with AVX2 and FMA where the CPU has them
// (chosen at run time, so that the build stays portable) and with the baseline instructions
// otherwise. Internal.

namespace shape_manifold::detail {

// out = A B^T. A: rows x depth, column-major with leading dimension lda; B: 3 x depth with the same
// leading dimension (three rows of the same panel). out: rows x 3, column-major, leading dimension rows.
void strip_product(const double* a, int lda, int rows, int depth, const double* b, double* out);

}  // namespace shape_manifold::detail
