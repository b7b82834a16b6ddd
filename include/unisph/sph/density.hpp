#pragma once
#include <span>

#include "unisph/sph/views.hpp"
#include "unisph/util/parallel.hpp"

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
    if (walls) {
      const auto& fb = *wall.pairs;
      for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) sum += wall.psi[fb.list.indices[k]] * fb.w[k];
    }
    rho[i] = sum;
  });
}

/// (Drho/Dt)_i(u) = sum_j m_j (u_i - u_j).gradW_ij + sum_b Psi_b (u_i - u_b).gradW_ib  (method.md §2)
/// of one row.
template <int Dim, class Scalar>
inline Scalar density_rate_row(Index i, const PairTable<Dim, Scalar>& ff, const BoundaryView<Dim, Scalar>& wall,
                               std::span<const Scalar> m, std::span<const Vec<Dim, Scalar>> u) {
  const Vec<Dim, Scalar> ui = u[i];
  // Vectorised across the row's pairs (UNISPH_SIMD_SUM).
  const Index* idx = ff.list.indices.data();
  const Scalar* g = scalar_data(ff.grad_w);
  const Scalar* us = scalar_data(u);
  Scalar sum = 0;
  UNISPH_SIMD_SUM(sum)
  for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
    const Index j = idx[k];
    Scalar d = 0;
    for (int a = 0; a < Dim; ++a) d += (ui[a] - us[Dim * j + a]) * g[Dim * k + a];
    sum += m[j] * d;
  }
  if (wall.present()) {
    const auto& fb = *wall.pairs;
    const bool moving = !wall.v.empty();
    for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
      const Index b = fb.list.indices[k];
      const Vec<Dim, Scalar> ub = moving ? Vec<Dim, Scalar>(ui - wall.v[b]) : ui;
      sum += wall.psi[b] * ub.dot(fb.grad_w[k]);
    }
  }
  return sum;
}

/// density_rate_row for every fluid particle.
template <int Dim, class Scalar>
void compute_density_rate(const PairTable<Dim, Scalar>& ff, const BoundaryView<Dim, Scalar>& wall,
                          std::span<const Scalar> m, std::span<const Vec<Dim, Scalar>> u,
                          std::span<Scalar> drho_dt) {
  parallel_for(ff.rows(), [&](Index i) { drho_dt[i] = density_rate_row<Dim, Scalar>(i, ff, wall, m, u); });
}

}  // namespace unisph
