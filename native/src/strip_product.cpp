#include "strip_product.h"

#include <cstring>

namespace shape_manifold::detail {
namespace {

// Four doubles: one AVX register, two SSE2 ones in the baseline build. GCC's vector extensions let
// one source serve both instruction sets.
typedef double Vec __attribute__((vector_size(32)));

// Eight rows of A at a time, their three products held in six accumulators across the depth.
__attribute__((always_inline)) inline void strip_product_body(const double* const* columns, int rows, int depth, double* out) {
  int i = 0;
  for (; i + 8 <= rows; i += 8) {
    Vec c[6] = {};
    for (int p = 0; p < depth; ++p) {
      const double* column = columns[p];
      Vec x0, x1;
      std::memcpy(&x0, column + i, sizeof x0);
      std::memcpy(&x1, column + i + 4, sizeof x1);
      c[0] += x0 * column[0], c[1] += x0 * column[1], c[2] += x0 * column[2];
      c[3] += x1 * column[0], c[4] += x1 * column[1], c[5] += x1 * column[2];
    }
    for (int k = 0; k < 3; ++k) {
      std::memcpy(out + k * rows + i, &c[k], sizeof c[k]);
      std::memcpy(out + k * rows + i + 4, &c[k + 3], sizeof c[k]);
    }
  }
  for (; i < rows; ++i) {
    double c0 = 0.0, c1 = 0.0, c2 = 0.0;
    for (int p = 0; p < depth; ++p) {
      const double* column = columns[p];
      c0 += column[i] * column[0], c1 += column[i] * column[1], c2 += column[i] * column[2];
    }
    out[i] = c0, out[rows + i] = c1, out[2 * rows + i] = c2;
  }
}

__attribute__((target("avx2,fma"))) void strip_product_avx2(const double* const* columns, int rows, int depth, double* out) {
  strip_product_body(columns, rows, depth, out);
}

void strip_product_baseline(const double* const* columns, int rows, int depth, double* out) {
  strip_product_body(columns, rows, depth, out);
}

}  // namespace

void strip_product(const double* const* columns, int rows, int depth, double* out) {
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  (avx2 ? strip_product_avx2 : strip_product_baseline)(columns, rows, depth, out);
}

}  // namespace shape_manifold::detail
