#pragma once
// The dense kernel of the supernodal block Cholesky: the three columns that one block column of a
// supernode receives from a descendant's panel. On x86-64 with GCC or Clang it runs with AVX2 and FMA
// where the CPU has them (chosen at run time, so that the build stays portable) and with SSE2
// otherwise; elsewhere (MSVC, other processors) as a portable loop. Internal.

namespace shape_manifold::detail {

// out = A A(0:3, :)^T for a strip A of `rows` rows (at least 3) and `depth` columns, column p
// starting at columns[p] (the panels are packed by block columns, so the columns have no common
// stride). out: rows x 3, column-major, leading dimension rows.
void strip_product(const double* const* columns, int rows, int depth, double* out);

// The same product by a plain loop over rows first_row .. rows - 1 (the portable route, and the tail of
// the vector one).
void strip_product_scalar(const double* const* columns, int rows, int depth, double* out, int first_row = 0);

}  // namespace shape_manifold::detail
