#include "strip_product.h"

#include <cstring>

namespace shape_manifold::detail {

void strip_product_scalar(const double* const* columns, int rows, int depth, double* out, int first_row) {
  for (int i = first_row; i < rows; ++i) {
    double c0 = 0.0, c1 = 0.0, c2 = 0.0;
    for (int p = 0; p < depth; ++p) {
      const double* column = columns[p];
      c0 += column[i] * column[0], c1 += column[i] * column[1], c2 += column[i] * column[2];
    }
    out[i] = c0, out[rows + i] = c1, out[2 * rows + i] = c2;
  }
}

#if defined(__GNUC__) && defined(__x86_64__) && !defined(SHAPE_MANIFOLD_PORTABLE_KERNEL)
namespace {

// GCC and Clang vector extensions let one source serve both instruction sets: four doubles fill an
// AVX register, two an SSE2 one (wider vectors than the target has are split into scalars, not halves).
typedef double Avx __attribute__((vector_size(32)));
typedef double Sse __attribute__((vector_size(16)));

// Rows i .. i + Vectors * lanes - 1: their three products held in 3 * Vectors accumulators across the
// depth.
template <typename Vec, int Vectors>
__attribute__((always_inline)) inline void strip_rows(const double* const* columns, int rows, int i, int depth, double* out) {
  constexpr int lanes = sizeof(Vec) / sizeof(double);
  Vec c[3 * Vectors] = {};
  for (int p = 0; p < depth; ++p) {
    const double* column = columns[p];
    for (int v = 0; v < Vectors; ++v) {
      Vec x;
      std::memcpy(&x, column + i + lanes * v, sizeof x);
      c[3 * v] += x * column[0], c[3 * v + 1] += x * column[1], c[3 * v + 2] += x * column[2];
    }
  }
  for (int v = 0; v < Vectors; ++v) {
    for (int k = 0; k < 3; ++k) std::memcpy(out + k * rows + i + lanes * v, &c[3 * v + k], sizeof c[0]);
  }
}

// Tiles of Vectors registers' rows, then one register's, then single rows. The tile is as tall as the
// registers allow: the loads, not the arithmetic, bound a smaller one.
template <typename Vec, int Vectors>
__attribute__((always_inline)) inline void strip_product_body(const double* const* columns, int rows, int depth, double* out) {
  constexpr int lanes = sizeof(Vec) / sizeof(double);
  int i = 0;
  for (; i + lanes * Vectors <= rows; i += lanes * Vectors) strip_rows<Vec, Vectors>(columns, rows, i, depth, out);
  for (; i + lanes <= rows; i += lanes) strip_rows<Vec, 1>(columns, rows, i, depth, out);
  strip_product_scalar(columns, rows, depth, out, i);
}

__attribute__((target("avx2,fma"))) void strip_product_avx2(const double* const* columns, int rows, int depth, double* out) {
  strip_product_body<Avx, 3>(columns, rows, depth, out);  // twelve rows: nine accumulators
}

void strip_product_baseline(const double* const* columns, int rows, int depth, double* out) {
  strip_product_body<Sse, 4>(columns, rows, depth, out);  // eight rows: twelve of the sixteen registers
}

}  // namespace

void strip_product(const double* const* columns, int rows, int depth, double* out) {
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  (avx2 ? strip_product_avx2 : strip_product_baseline)(columns, rows, depth, out);
}
#else
// Compilers without GCC's vector extensions or CPU dispatch (MSVC), other processors, and builds with
// SHAPE_MANIFOLD_PORTABLE_KERNEL defined: the portable loop, which the compiler may vectorise itself.
void strip_product(const double* const* columns, int rows, int depth, double* out) {
  strip_product_scalar(columns, rows, depth, out, 0);
}
#endif

}  // namespace shape_manifold::detail
