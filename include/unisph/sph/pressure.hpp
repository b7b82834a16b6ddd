#pragma once
/// The shared PPE operator of method.md §2: pressure acceleration, the diagonal a_ii and the
/// matrix-free product (A p)_i. Written once for every source term.
#include <span>

#include "unisph/core/domain.hpp"

#include "unisph/sph/views.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

/// a_i^p = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) gradW_ij - gamma sum_b Psi_b (p_i/rho_i^2) gradW_ib
/// (symmetric form; boundary by pressure mirroring, Akinci et al. 2012 eq. 10 for gamma = 1).
/// `p_rho2` holds p_i / rho_i^2.
/// `wall_grad_i` is sum_b Psi_b gradW_ib (see compute_wall_gradient; zero without walls).
template <int Dim, class Scalar>
inline Vec<Dim, Scalar> pressure_acceleration_row(Index i, const PairTable<Dim, Scalar>& ff,
                                                  const Vec<Dim, Scalar>& wall_grad_i, std::span<const Scalar> m,
                                                  std::span<const Scalar> p_rho2, Scalar gamma) {
  const Scalar pi = p_rho2[i];
  Vec<Dim, Scalar> a = (-gamma * pi) * wall_grad_i;
  for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
    const Index j = ff.list.indices[k];
    a -= (m[j] * (pi + p_rho2[j])) * ff.grad_w[k];
  }
  return a;
}

/// g_i = sum_b Psi_b gradW_ib: fixed while positions are, so computed once per neighbour search.
template <int Dim, class Scalar>
void compute_wall_gradient(const BoundaryView<Dim, Scalar>& wall, Index n, std::span<Vec<Dim, Scalar>> g) {
  if (!wall.present()) {
    parallel_for(n, [&](Index i) { g[i] = Vec<Dim, Scalar>::Zero(); });
    return;
  }
  const auto& fb = *wall.pairs;
  parallel_for(n, [&](Index i) {
    Vec<Dim, Scalar> sum = Vec<Dim, Scalar>::Zero();
    for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) sum += wall.psi[fb.list.indices[k]] * fb.grad_w[k];
    g[i] = sum;
  });
}

/// The explicit part of the wall pressure when the mirrored wall pressure is extrapolated
/// hydrostatically, p_b = p_i + rho_i g.(x_b - x_i) (in the spirit of Adami et al. 2012, eq. 27):
/// the symmetric wall term sum_b Psi_b (p_i + p_b)/rho_i^2 gradW_ib splits into the implicit
/// gamma = 2 term of the PPE and this pressure-independent one,
///   a_i -= 1/rho_i sum_b Psi_b (g.(x_b - x_i)) gradW_ib.
/// Without it a wall-adjacent particle misses the wall side of the vertical pressure gradient
/// and slides down a vertical slip wall (16 % of g at h = dx).
template <int Dim, class Scalar>
void add_wall_hydrostatic_pressure(const BoundaryView<Dim, Scalar>& wall, const Domain<Dim, Scalar>& dom,
                                   std::span<const Vec<Dim, Scalar>> x, std::span<const Vec<Dim, Scalar>> xb,
                                   std::span<const Scalar> rho, const Vec<Dim, Scalar>& g, std::span<Vec<Dim, Scalar>> a) {
  if (!wall.present()) return;
  const auto& fb = *wall.pairs;
  parallel_for(fb.rows(), [&](Index i) {
    Vec<Dim, Scalar> sum = Vec<Dim, Scalar>::Zero();
    for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
      const Index b = fb.list.indices[k];
      sum += (wall.psi[b] * g.dot(-dom.delta(x[i], xb[b]))) * fb.grad_w[k];
    }
    a[i] -= sum / rho[i];
  });
}

template <int Dim, class Scalar>
void compute_pressure_acceleration(const PairTable<Dim, Scalar>& ff, std::span<const Vec<Dim, Scalar>> wall_grad,
                                   std::span<const Scalar> m, std::span<const Scalar> p_rho2, Scalar gamma,
                                   std::span<Vec<Dim, Scalar>> a) {
  parallel_for(ff.rows(), [&](Index i) { a[i] = pressure_acceleration_row(i, ff, wall_grad[i], m, p_rho2, gamma); });
}

/// (A p)_i = dt^2 [ sum_j m_j (a_i - a_j).gradW_ij + sum_b Psi_b a_i.gradW_ib ]  with a = a^p(p).
template <int Dim, class Scalar>
inline Scalar ppe_product_row(Index i, const PairTable<Dim, Scalar>& ff, const Vec<Dim, Scalar>& wall_grad_i,
                              std::span<const Scalar> m, std::span<const Vec<Dim, Scalar>> a, Scalar dt2) {
  const Vec<Dim, Scalar> ai = a[i];
  Scalar sum = ai.dot(wall_grad_i);
  for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
    const Index j = ff.list.indices[k];
    sum += m[j] * (ai - a[j]).dot(ff.grad_w[k]);
  }
  return dt2 * sum;
}

/// Diagonal of A (Ihmsen et al. 2014, eqs. 8-9, with the boundary terms of method.md §2):
///   d_ii = -dt^2/rho_i^2 (sum_j m_j gradW_ij + gamma sum_b Psi_b gradW_ib)
///   a_ii = sum_j m_j (d_ii - d_ji).gradW_ij + sum_b Psi_b d_ii.gradW_ib,  d_ji = dt^2 m_i/rho_i^2 gradW_ij
/// `grad_sum_out`, when given, receives sum_j m_j gradW_ij (computed on the way).
template <int Dim, class Scalar>
inline Scalar ppe_diagonal_row(Index i, const PairTable<Dim, Scalar>& ff, const Vec<Dim, Scalar>& sum_b,
                               std::span<const Scalar> m, std::span<const Scalar> rho, Scalar dt2, Scalar gamma,
                               Vec<Dim, Scalar>* grad_sum_out = nullptr) {
  const Scalar inv_rho2 = Scalar(1) / (rho[i] * rho[i]);
  // Vectorised across the row's pairs (UNISPH_SIMD_SUM).
  const Index* idx = ff.list.indices.data();
  const Scalar* g = scalar_data(ff.grad_w);
  Scalar s0 = 0, s1 = 0, s2 = 0, sum_sq = 0;
  UNISPH_SIMD_SUM(s0, s1, s2, sum_sq)
  for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
    const Scalar mj = m[idx[k]];
    const Scalar g0 = g[Dim * k], g1 = g[Dim * k + 1], g2 = Dim == 3 ? g[Dim * k + Dim - 1] : Scalar(0);
    s0 += mj * g0;
    s1 += mj * g1;
    s2 += mj * g2;
    sum_sq += mj * (g0 * g0 + g1 * g1 + g2 * g2);
  }
  Vec<Dim, Scalar> sum_f;
  sum_f[0] = s0;
  sum_f[1] = s1;
  if constexpr (Dim == 3) sum_f[Dim - 1] = s2;
  if (grad_sum_out) *grad_sum_out = sum_f;
  const Vec<Dim, Scalar> d_ii = (-dt2 * inv_rho2) * (sum_f + gamma * sum_b);
  return d_ii.dot(sum_f + sum_b) - dt2 * m[i] * inv_rho2 * sum_sq;
}

template <int Dim, class Scalar>
void compute_ppe_diagonal(const PairTable<Dim, Scalar>& ff, std::span<const Vec<Dim, Scalar>> wall_grad,
                          std::span<const Scalar> m, std::span<const Scalar> rho, Scalar dt, Scalar gamma,
                          std::span<Scalar> a_ii) {
  parallel_for(ff.rows(), [&](Index i) { a_ii[i] = ppe_diagonal_row(i, ff, wall_grad[i], m, rho, dt * dt, gamma); });
}

template <int Dim, class Scalar>
void compute_ppe_product(const PairTable<Dim, Scalar>& ff, std::span<const Vec<Dim, Scalar>> wall_grad,
                         std::span<const Scalar> m, std::span<const Vec<Dim, Scalar>> a, Scalar dt,
                         std::span<Scalar> ap) {
  parallel_for(ff.rows(), [&](Index i) { ap[i] = ppe_product_row(i, ff, wall_grad[i], m, a, dt * dt); });
}

}  // namespace unisph
