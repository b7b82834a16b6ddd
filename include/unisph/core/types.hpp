#pragma once
/// Basic types: the index type used in every loop and neighbour list, and Eigen fixed vectors.
#include <Eigen/Core>
#include <cstdint>
#include <type_traits>

namespace unisph {

/// Particle and neighbour index. 32 bits: lists hold up to 2^31 pairs, half the memory of 64.
using Index = std::int32_t;

/// Fixed-size position/velocity vector (Eigen, no alignment requirements for Dim = 2, 3).
template <int Dim, class Scalar>
using Vec = Eigen::Matrix<Scalar, Dim, 1, Eigen::DontAlign>;
// Packed (DontAlign): an array of Vec is a strided array of scalars, which the vectorised row
// loops (UNISPH_SIMD_SUM) read as such.
static_assert(sizeof(Vec<2, float>) == 2 * sizeof(float) && sizeof(Vec<3, float>) == 3 * sizeof(float) &&
              sizeof(Vec<2, double>) == 2 * sizeof(double) && sizeof(Vec<3, double>) == 3 * sizeof(double));

/// The scalars of a contiguous array of Vec (vector or span): x0, y0, [z0,] x1, ...; nullptr
/// when it is empty.
template <class R>
auto scalar_data(const R& r) -> const typename std::remove_cvref_t<decltype(r[0])>::Scalar* {
  return r.empty() ? nullptr : r[0].data();
}

template <int Dim>
concept SupportedDim = Dim == 2 || Dim == 3;

}  // namespace unisph
