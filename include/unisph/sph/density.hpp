#pragma once
#include <span>
#include <type_traits>

#include "unisph/boundary/wall_terms.hpp"
#include "unisph/util/parallel.hpp"
#include "unisph/util/xyz_simd.hpp"

namespace unisph {

/// rho_i = m_i W(0) + sum_j m_j W_ij + sum_b Psi_b W_ib   (method.md §1; Akinci et al. 2012, eq. 4)
template <int Dim, class Scalar>
void compute_density(const PairTable<Dim, Scalar>& ff, const BoundaryView<Dim, Scalar>& wall,
                     std::span<const Scalar> m, Scalar w0, std::span<Scalar> rho) {
  const bool walls = wall.present();
  parallel_for(ff.rows(), [&](Index i) {
    // The fluid sum vectorised across the row's pairs (UNISPH_SIMD_SUM).
    const Index* idx = ff.list.indices.data();
    const Scalar* w = ff.w.data();
    Scalar s = 0;
    UNISPH_SIMD_SUM(s)
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) s += m[idx[k]] * w[k];
    Scalar sum = m[i] * w0 + s;
    rho[i] = walls ? add_wall_density_row<Dim, Scalar>(i, wall, sum) : sum;
  });
}

/// (Drho/Dt)_i(u) = sum_j m_j (u_i - u_j).gradW_ij + sum_b Psi_b (u_i - u_b).gradW_ib  (method.md §2)
/// of one row. `wall_grad` (empty, or every row's sum_b Psi_b gradW_ib at these positions:
/// compute_wall_gradient) spares walls at rest their pass over the wall pairs.
template <int Dim, class Scalar>
inline Scalar density_rate_row(Index i, const PairTable<Dim, Scalar>& ff, const BoundaryView<Dim, Scalar>& wall,
                               std::span<const Scalar> m, std::span<const Vec<Dim, Scalar>> u,
                               std::span<const Vec<Dim, Scalar>> wall_grad = {}) {
  const Vec<Dim, Scalar> ui = u[i];
  // Vectorised across the row's pairs (UNISPH_SIMD_SUM).
  const Index* idx = ff.list.indices.data();
  const Scalar* g = scalar_data(ff.grad_w);
  const Scalar* us = scalar_data(u);
  Scalar sum = 0;
#if UNISPH_XYZ_SIMD
  if constexpr (Dim == 3 && std::is_same_v<Scalar, float>) {
    const __m128 uiv = xyz::load3(us + 3 * i);
    const Index n = static_cast<Index>(u.size());
    sum = xyz::sum3(xyz::row_sum(g, ff.list.begin(i), ff.list.end(i), static_cast<Index>(ff.grad_w.size()), [&](Index k) {
      const Index j = idx[k];
      return _mm_mul_ps(_mm_broadcast_ss(m.data() + j), _mm_sub_ps(uiv, xyz::values(us, j, n)));
    }));
  } else if constexpr (Dim == 2 && std::is_same_v<Scalar, float>) {
    const __m128 ui = xyz::load2(us + 2 * i);
    sum = xyz::sum2(xyz::row_sum_xy(g, ff.list.begin(i), ff.list.end(i), [&](Index k) {
      const Index j = idx[k];
      return _mm_mul_ps(_mm_broadcast_ss(m.data() + j), _mm_sub_ps(ui, xyz::load2(us + 2 * j)));
    }));
  } else
#endif
  {
    UNISPH_SIMD_SUM(sum)
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
      const Index j = idx[k];
      Scalar d = 0;
      for (int a = 0; a < Dim; ++a) d += (ui[a] - us[Dim * j + a]) * g[Dim * k + a];
      sum += m[j] * d;
    }
  }
  return wall.present() ? add_wall_density_rate_row<Dim, Scalar>(i, wall, ui, sum, wall_grad.empty() ? nullptr : &wall_grad[i])
                        : sum;
}

/// density_rate_row for every fluid particle.
template <int Dim, class Scalar>
void compute_density_rate(const PairTable<Dim, Scalar>& ff, const BoundaryView<Dim, Scalar>& wall,
                          std::span<const Scalar> m, std::span<const Vec<Dim, Scalar>> u,
                          std::span<Scalar> drho_dt, std::span<const Vec<Dim, Scalar>> wall_grad = {}) {
  parallel_for(ff.rows(), [&](Index i) { drho_dt[i] = density_rate_row<Dim, Scalar>(i, ff, wall, m, u, wall_grad); });
}

}  // namespace unisph
