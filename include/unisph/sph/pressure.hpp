#pragma once
/// The PPE operator of docs/method.md §2, written once: pressure acceleration, the diagonal a_ii
/// and the matrix-free product (A p)_i, for every source term. relaxed_jacobi
/// (solver/jacobi.hpp) calls these rows; so do the compute_* loops below, which tests and
/// benchmarks use.
///
/// The operator is the symmetric pressure force with the boundary by pressure mirroring
/// (Akinci et al. 2012, eq. 10 for gamma = 1), factorised so that each pair reads one value of j:
///   a_i    = -(p_i/rho_i^2) (G_i + gamma g_i) - sum_j q_j gradW_ij,   q_j = m_j p_j/rho_j^2
///   (Ap)_i = dt^2 [ a_i.(G_i + g_i) - sum_j (m_j a_j).gradW_ij ]
/// with G_i = sum_j m_j gradW_ij and g_i = sum_b Psi_b gradW_ib (compute_wall_gradient). This is
///   a_i    = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) gradW_ij - gamma sum_b Psi_b (p_i/rho_i^2) gradW_ib
///   (Ap)_i = dt^2 [ sum_j m_j (a_i - a_j).gradW_ij + sum_b Psi_b a_i.gradW_ib ]
/// rearranged (gradW_ji = -gradW_ij).
#include <span>
#include <type_traits>

#include "unisph/boundary/wall_terms.hpp"
#include "unisph/util/parallel.hpp"
#include "unisph/util/xyz_simd.hpp"

namespace unisph {

namespace detail {
/// sum_k c[j_k] g_k over the pairs of row i of t (g: the pair gradients), vectorised across
/// the pairs (UNISPH_SIMD_SUM; 3D float: one pair per vector, 2D float two, util/xyz_simd.hpp).
template <int Dim, class Scalar>
inline Vec<Dim, Scalar> gather_grad_sum(const PairTable<Dim, Scalar>& t, Index i, const Scalar* c) {
  const Index* idx = t.list.indices.data();
  const Scalar* g = scalar_data(t.grad_w);
  const Index kb = t.list.begin(i), ke = t.list.end(i);
#if UNISPH_XYZ_SIMD
  if constexpr (Dim == 3 && std::is_same_v<Scalar, float>)
    return xyz::to_vec(xyz::row_sum(g, kb, ke, static_cast<Index>(t.grad_w.size()),
                                    [&](Index k) { return _mm_broadcast_ss(c + idx[k]); }));
  if constexpr (Dim == 2 && std::is_same_v<Scalar, float>)
    return xyz::to_vec2(xyz::row_sum_xy(g, kb, ke, [&](Index k) { return _mm_broadcast_ss(c + idx[k]); }));
#endif
  Scalar s0 = 0, s1 = 0, s2 = 0;
  UNISPH_SIMD_SUM(s0, s1, s2)
  for (Index k = kb; k < ke; ++k) {
    const Scalar cj = c[idx[k]];
    s0 += cj * g[Dim * k];
    s1 += cj * g[Dim * k + 1];
    if constexpr (Dim == 3) s2 += cj * g[Dim * k + 2];
  }
  Vec<Dim, Scalar> r;
  r[0] = s0;
  r[1] = s1;
  if constexpr (Dim == 3) r[2] = s2;
  return r;
}

/// sum_k u_j.g_k over the pairs of row i of t (u: one vector per particle of t's columns, and
/// possibly one more: with u.size() > t.rows() the 3D float rows read each u_j with one
/// 16-byte load, no test for the last particle).
template <int Dim, class Scalar>
inline Scalar gather_dot_sum(const PairTable<Dim, Scalar>& t, Index i, std::span<const Vec<Dim, Scalar>> u) {
  const Index* idx = t.list.indices.data();
  const Scalar* g = scalar_data(t.grad_w);
  const Scalar* us = scalar_data(u);
  const Index kb = t.list.begin(i), ke = t.list.end(i);
#if UNISPH_XYZ_SIMD
  if constexpr (Dim == 3 && std::is_same_v<Scalar, float>) {
    const auto nu = static_cast<Index>(u.size()), slots = static_cast<Index>(t.grad_w.size());
    if (nu > t.rows()) return xyz::sum3(xyz::row_sum(g, kb, ke, slots, [&](Index k) { return xyz::load4(us + 3 * idx[k]); }));
    return xyz::sum3(xyz::row_sum(g, kb, ke, slots, [&](Index k) { return xyz::values(us, idx[k], nu); }));
  }
  if constexpr (Dim == 2 && std::is_same_v<Scalar, float>)
    return xyz::sum2(xyz::row_sum_xy(g, kb, ke, [&](Index k) { return xyz::load2(us + 2 * idx[k]); }));
#endif
  Scalar s = 0;
  UNISPH_SIMD_SUM(s)
  for (Index k = kb; k < ke; ++k) {
    const Index j = idx[k];
    Scalar d = us[Dim * j] * g[Dim * k] + us[Dim * j + 1] * g[Dim * k + 1];
    if constexpr (Dim == 3) d += us[Dim * j + 2] * g[Dim * k + 2];
    s += d;
  }
  return s;
}
}  // namespace detail

/// a_i^p of row i. `p_rho2_i` = p_i/rho_i^2, `q` = m_j p_j/rho_j^2 of every particle, `G_i` and
/// `g_i` the fluid and wall gradient sums of the row.
template <int Dim, class Scalar>
inline Vec<Dim, Scalar> pressure_acceleration_row(Index i, const PairTable<Dim, Scalar>& ff, const Vec<Dim, Scalar>& G_i,
                                                  const Vec<Dim, Scalar>& g_i, Scalar p_rho2_i,
                                                  std::span<const Scalar> q, Scalar gamma) {
  return -p_rho2_i * (G_i + gamma * g_i) - detail::gather_grad_sum<Dim, Scalar>(ff, i, q.data());
}

/// (A p)_i of row i from the pressure accelerations: `a_i` of the row and `m_a` = m_j a_j of
/// every particle (and possibly one entry more, read but never summed: gather_dot_sum).
template <int Dim, class Scalar>
inline Scalar ppe_product_row(Index i, const PairTable<Dim, Scalar>& ff, const Vec<Dim, Scalar>& G_i,
                              const Vec<Dim, Scalar>& g_i, const Vec<Dim, Scalar>& a_i,
                              std::span<const Vec<Dim, Scalar>> m_a, Scalar dt2) {
  return dt2 * (a_i.dot(G_i + g_i) - detail::gather_dot_sum<Dim, Scalar>(ff, i, m_a));
}

/// Diagonal of A (Ihmsen et al. 2014, eqs. 8-9, with the boundary terms of method.md §2):
///   d_ii = -dt^2/rho_i^2 (sum_j m_j gradW_ij + gamma sum_b Psi_b gradW_ib)
///   a_ii = sum_j m_j (d_ii - d_ji).gradW_ij + sum_b Psi_b d_ii.gradW_ib,  d_ji = dt^2 m_i/rho_i^2 gradW_ij
/// `grad_sum_out`, when given, receives G_i = sum_j m_j gradW_ij (computed on the way).
/// `wall_self`, with the extrapolated wall pressure, is s_i = sum_b Psi_b (dp_b/dp_i) gradW_ib
/// (wall_pressure_self_row): the samples' pressure follows p_i, and d_ii gains -dt^2/rho_i^2 s_i.
template <int Dim, class Scalar>
inline Scalar ppe_diagonal_row(Index i, const PairTable<Dim, Scalar>& ff, const Vec<Dim, Scalar>& sum_b,
                               std::span<const Scalar> m, std::span<const Scalar> rho, Scalar dt2, Scalar gamma,
                               Vec<Dim, Scalar>* grad_sum_out = nullptr,
                               const Vec<Dim, Scalar>& wall_self = Vec<Dim, Scalar>::Zero()) {
  const Scalar inv_rho2 = Scalar(1) / (rho[i] * rho[i]);
  // Vectorised across the row's pairs (UNISPH_SIMD_SUM).
  const Index* idx = ff.list.indices.data();
  const Scalar* g = scalar_data(ff.grad_w);
  Vec<Dim, Scalar> sum_f;
  Scalar sum_sq = 0;
#if UNISPH_XYZ_SIMD
  if constexpr (Dim == 3 && std::is_same_v<Scalar, float>) {
    // sum_j m_j g and sum_j m_j g*g lane by lane, in one sweep (g loaded once per pair).
    __m128 sg = _mm_setzero_ps(), sq = sg;
    const Index kb = ff.list.begin(i), ke = ff.list.end(i);
    for (Index k = kb; k < ke; ++k) {
      const __m128 gk = xyz::grad(g, k, ke);
      const __m128 mj = _mm_broadcast_ss(m.data() + idx[k]);
      sg = _mm_fmadd_ps(mj, gk, sg);
      sq = _mm_fmadd_ps(mj, _mm_mul_ps(gk, gk), sq);
    }
    sum_f = xyz::to_vec(sg);
    sum_sq = xyz::sum3(sq);
  } else
#endif
  {
    Scalar s0 = 0, s1 = 0, s2 = 0;
    UNISPH_SIMD_SUM(s0, s1, s2, sum_sq)
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
      const Scalar mj = m[idx[k]];
      const Scalar g0 = g[Dim * k], g1 = g[Dim * k + 1], g2 = Dim == 3 ? g[Dim * k + Dim - 1] : Scalar(0);
      s0 += mj * g0;
      s1 += mj * g1;
      s2 += mj * g2;
      sum_sq += mj * (g0 * g0 + g1 * g1 + g2 * g2);
    }
    sum_f[0] = s0;
    sum_f[1] = s1;
    if constexpr (Dim == 3) sum_f[Dim - 1] = s2;
  }
  if (grad_sum_out) *grad_sum_out = sum_f;
  const Vec<Dim, Scalar> d_ii = (-dt2 * inv_rho2) * (sum_f + gamma * sum_b + wall_self);
  return d_ii.dot(sum_f + sum_b) - dt2 * m[i] * inv_rho2 * sum_sq;
}

/// G_i = sum_j m_j gradW_ij of every row (the fluid part of the pressure gradient's factor).
template <int Dim, class Scalar>
void compute_fluid_gradient(const PairTable<Dim, Scalar>& ff, std::span<const Scalar> m, std::span<Vec<Dim, Scalar>> G) {
  parallel_for(ff.rows(), [&](Index i) {
    G[i] = detail::gather_grad_sum<Dim, Scalar>(ff, i, m.data());
  });
}

/// a^p of every row from p_i/rho_i^2 (`p_rho2`); `G` from compute_fluid_gradient, `q` scratch
/// for m_j p_j/rho_j^2.
template <int Dim, class Scalar>
void compute_pressure_acceleration(const PairTable<Dim, Scalar>& ff, std::span<const Vec<Dim, Scalar>> G,
                                   std::span<const Vec<Dim, Scalar>> wall_grad, std::span<const Scalar> m,
                                   std::span<const Scalar> p_rho2, Scalar gamma, std::span<Scalar> q,
                                   std::span<Vec<Dim, Scalar>> a) {
  parallel_for(ff.rows(), [&](Index i) { q[i] = m[i] * p_rho2[i]; });
  parallel_for(ff.rows(), [&](Index i) {
    a[i] = pressure_acceleration_row<Dim, Scalar>(i, ff, G[i], wall_grad[i], p_rho2[i], q, gamma);
  });
}

template <int Dim, class Scalar>
void compute_ppe_diagonal(const PairTable<Dim, Scalar>& ff, std::span<const Vec<Dim, Scalar>> wall_grad,
                          std::span<const Scalar> m, std::span<const Scalar> rho, Scalar dt, Scalar gamma,
                          std::span<Scalar> a_ii) {
  parallel_for(ff.rows(), [&](Index i) { a_ii[i] = ppe_diagonal_row(i, ff, wall_grad[i], m, rho, dt * dt, gamma); });
}

/// (A p) of every row from a = a^p(p); `m_a` scratch for m_j a_j.
template <int Dim, class Scalar>
void compute_ppe_product(const PairTable<Dim, Scalar>& ff, std::span<const Vec<Dim, Scalar>> G,
                         std::span<const Vec<Dim, Scalar>> wall_grad, std::span<const Scalar> m,
                         std::span<const Vec<Dim, Scalar>> a, Scalar dt, std::span<Vec<Dim, Scalar>> m_a,
                         std::span<Scalar> ap) {
  parallel_for(ff.rows(), [&](Index i) { m_a[i] = m[i] * a[i]; });
  const auto m_a_c = std::span<const Vec<Dim, Scalar>>(m_a);
  parallel_for(ff.rows(), [&](Index i) { ap[i] = ppe_product_row<Dim, Scalar>(i, ff, G[i], wall_grad[i], a[i], m_a_c, dt * dt); });
}

}  // namespace unisph
