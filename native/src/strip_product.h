#pragma once
// The dense kernel of the supernodal block Cholesky: the three columns that one block column of a
// supernode receives from a descendant's panel. Runs with AVX2 and FMA where the CPU has them
// (chosen at run time, so that the build stays portable) and with the baseline instructions
// otherwise. Internal.

namespace shape_manifold::detail {

// out = A A(0:3, :)^T for a strip A of `rows` rows (at least 3) and `depth` columns, column p
// starting at columns[p] (the panels are packed by block columns, so the columns have no common
// stride). out: rows x 3, column-major, leading dimension rows.
void strip_product(const double* const* columns, int rows, int depth, double* out);

}  // namespace shape_manifold::detail
