#pragma once
/// The relaxed Jacobi solve of the PPE (method.md §2), written once for every source term.
#include <algorithm>
#include <cmath>
#include <span>

#include "unisph/solver/config.hpp"
#include "unisph/solver/sources.hpp"
#include "unisph/sph/pressure.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

namespace detail {
/// sum_k c[j_k] g_k over the pairs [kb, ke) of a row (g: the pair gradients, Dim scalars each),
/// vectorised across the pairs (UNISPH_SIMD_SUM).
template <int Dim, class Scalar>
inline Vec<Dim, Scalar> gather_grad_sum(const Index* idx, const Scalar* g, const Scalar* c, Index kb, Index ke) {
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

/// sum_k u[j_k].g_k over the pairs [kb, ke) of a row (u: Dim scalars per particle).
template <int Dim, class Scalar>
inline Scalar gather_dot_sum(const Index* idx, const Scalar* g, const Scalar* u, Index kb, Index ke) {
  Scalar s = 0;
  UNISPH_SIMD_SUM(s)
  for (Index k = kb; k < ke; ++k) {
    const Index j = idx[k];
    Scalar d = u[Dim * j] * g[Dim * k] + u[Dim * j + 1] * g[Dim * k + 1];
    if constexpr (Dim == 3) d += u[Dim * j + 2] * g[Dim * k + 2];
    s += d;
  }
  return s;
}
}  // namespace detail

/// Everything a solve reads and the scratch it writes. Spans are sized to the fluid count.
template <int Dim, class Scalar>
struct JacobiSystem {
  const PairTable<Dim, Scalar>* ff = nullptr;
  std::span<const Vec<Dim, Scalar>> wall_grad;  ///< sum_b Psi_b gradW_ib
  std::span<const Scalar> m, rho, drho_dt;
  Scalar dt = 0, rho0 = 0, gamma = 1;
  /// a_ii / dt^2 and G_i = sum_j m_j gradW_ij (ppe_diagonal_row with dt = 1): they depend on
  /// the positions and densities only, so solves at the same positions share them.
  std::span<const Scalar> diag0;
  std::span<const Vec<Dim, Scalar>> grad_sum;
  /// diag0 of each particle at this solve's previous call, which scales the warm start (empty:
  /// not scaled).
  std::span<const Scalar> diag_prev;
  // scratch
  std::span<Scalar> source, a_ii, p_rho2, residual;
  std::span<Vec<Dim, Scalar>> a_p;
  std::span<Vec<Dim, Scalar>> m_a;       ///< scratch: m_i a_i^p
  std::span<Scalar> q;                   ///< scratch: m_i p_i / rho_i^2
};

/// The factor on the warm start of a particle whose PPE diagonal went from d_prev to d
/// (both < 0): 1 unless |d| more than doubled, then 2 d_prev / d, so that the diagonal part of
/// the warm start's density correction, d p^0, is at most twice that of the previous solution.
/// 0 where d_prev is 0 (no previous solve) or d is 0 (no neighbours: its pressure is 0 anyway).
template <class Scalar>
inline Scalar warm_start_scale(Scalar d_prev, Scalar d) {
  if (!(d < Scalar(0)) || !(d_prev < Scalar(0))) return Scalar(0);
  const Scalar twice = Scalar(2) * d_prev;  // <= 0
  return twice <= d ? Scalar(1) : twice / d;
}

struct JacobiControl {
  double omega = 0.5, tolerance = 1e-3;
  int min_iterations = 2, max_iterations = 100;
  double warm_start = 0.5;
  bool clamp = true;  ///< p >= 0 (free surfaces); off for closed or periodic boxes
};

/// Solves A p = s with relaxed Jacobi, p_i <- max(0, p_i + omega (s_i - (A p)_i) / a_ii).
/// `p` holds the previous solution on entry (warm start) and the new one on exit. The warm
/// start is p_i^0 = warm_start p_i min(1, 2 d_i'/d_i), d' and d the diagonal (sys.diag0,
/// without dt^2) at the previous and the current call (warm_start_scale): a row whose diagonal
/// more than doubled is another equation, and its old pressure another answer. Example from the
/// 3D dam break (59k): a spray particle with no fluid neighbour reaches a wall, its first wall
/// sample at the edge of the support, and gets p = 2.0e6 Pa from a diagonal of -7.5e-8; one
/// step later its diagonal is -1.6e-5, and an unscaled warm start, 1.6e6 Pa, would be 12x the
/// pressure that stops it: the particle is thrown back faster than it came and then sets the
/// CFL step (test: solver.lone_particle_wall_rebound). sys.a_p
/// holds a^p(p) on exit. The error after iteration k is eta = avg_i e_i / rho0 with the residual
/// r_i = (A p^k)_i - s_i, i.e. the predicted density deviation (density-type sources) or dt times
/// the divergence (divergence source): e_i = max(0, r_i) where p_i = 0 (free-surface deficits
/// count zero, method.md §3) and e_i = |r_i| where p_i > 0. The second case is stricter than
/// method.md's max(0, r_i) everywhere: that measure cannot see over-pressure (predicted
/// expansion of a particle under pressure), so a warm start that overshoots passes as converged
/// and the column blows up (measured: hydrostatic column, warm start 1, tol 1e-5). The solve stops at
/// the first p^k with eta <= tol and k >= min_iterations - 1 (so at least min_iterations operator
/// applications), keeping p^k, or after max_iterations. Iterations = operator applications.
template <int Dim, class Scalar, class Policy>
SolveStats relaxed_jacobi(const Policy& policy, const JacobiSystem<Dim, Scalar>& sys, const JacobiControl& ctl,
                          std::span<Scalar> p) {
  const auto& ff = *sys.ff;
  const Index n = ff.rows();
  const Scalar dt2 = sys.dt * sys.dt;
  const Scalar omega = static_cast<Scalar>(ctl.omega);
  const Scalar warm = static_cast<Scalar>(ctl.warm_start);
  const SourceContext<Scalar> ctx{sys.dt, sys.rho0, sys.rho, sys.drho_dt};
  SolveStats st;
  st.name = Policy::name;
  if (n == 0) return st;

  // Source and diagonal (fixed during the solve). The reference |a_ii| scales the threshold
  // below which a particle (isolated, spray) gets zero pressure.
  const Scalar aii_max = parallel_max<Scalar>(n, Scalar(0), [&](Index i) {
    sys.source[i] = policy(ctx, i);
    sys.a_ii[i] = dt2 * sys.diag0[i];
    return -sys.a_ii[i];
  });
  const Scalar aii_min = Scalar(1e-6) * aii_max;
  const bool scaled = !sys.diag_prev.empty();
  parallel_for(n, [&](Index i) {
    const bool active = -sys.a_ii[i] > aii_min;
    const Scalar w = scaled ? warm * warm_start_scale(sys.diag_prev[i], sys.diag0[i]) : warm;
    p[i] = active ? (ctl.clamp ? std::max(Scalar(0), w * p[i]) : w * p[i]) : Scalar(0);
    if (!active) sys.a_ii[i] = 0;  // marks the particle as inactive below
  });

  // The two neighbour passes of A p, rearranged so that each pair reads one value of j:
  //   a_i    = -(p_i/rho_i^2) (G_i + gamma g_i) - sum_j q_j gradW_ij,   q_j = m_j p_j/rho_j^2
  //   (Ap)_i = dt^2 [ a_i.(G_i + g_i) - sum_j (m_j a_j).gradW_ij ]
  // (the same operator as pressure_acceleration_row / ppe_product_row, g_i the wall sum).
  const double inv_n_rho0 = 1.0 / (double(n) * double(sys.rho0));
  auto update_p_rho2 = [&](Index i) {
    const Scalar pr2 = p[i] / (sys.rho[i] * sys.rho[i]);
    sys.p_rho2[i] = pr2;
    sys.q[i] = sys.m[i] * pr2;
  };
  // The neighbour sums are vectorised across a row's pairs (detail::gather_*_sum).
  const Index* idx = ff.list.indices.data();
  const Scalar* grad = scalar_data(ff.grad_w);
  const Scalar* m_a = scalar_data(sys.m_a);
  auto pressure_pass = [&] {
    parallel_for(n, [&](Index i) {
      const Vec<Dim, Scalar> a = -sys.p_rho2[i] * (sys.grad_sum[i] + sys.gamma * sys.wall_grad[i]) -
                                 detail::gather_grad_sum<Dim, Scalar>(idx, grad, sys.q.data(), ff.list.begin(i), ff.list.end(i));
      sys.a_p[i] = a;
      sys.m_a[i] = sys.m[i] * a;
    });
  };
  parallel_for(n, update_p_rho2);
  bool done = false;
  for (int k = 0; k < ctl.max_iterations; ++k) {
    pressure_pass();
    // Residual s - A p^k and the error of p^k.
    const double err_sum = parallel_sum<double>(n, [&](Index i) -> double {
      const Scalar sum = sys.a_p[i].dot(sys.grad_sum[i] + sys.wall_grad[i]) -
                         detail::gather_dot_sum<Dim, Scalar>(idx, grad, m_a, ff.list.begin(i), ff.list.end(i));
      const Scalar resid = sys.source[i] - dt2 * sum;
      sys.residual[i] = resid;
      // A particle under pressure must meet its target both ways; a free one (p = 0) only
      // must not be compressed: its deficit cannot be corrected and counts zero.
      return (p[i] > Scalar(0) || !ctl.clamp) ? std::abs(resid) : std::max(Scalar(0), -resid);
    });
    st.iterations = k + 1;
    st.error = err_sum * inv_n_rho0;
    if (k + 1 >= ctl.min_iterations && st.error <= ctl.tolerance) {
      done = true;
      break;
    }
    parallel_for(n, [&](Index i) {
      if (sys.a_ii[i] != Scalar(0)) {
        const Scalar q = p[i] + omega * sys.residual[i] / sys.a_ii[i];
        p[i] = ctl.clamp ? std::max(Scalar(0), q) : q;
      }
      update_p_rho2(i);
    });
  }
  st.converged = done;
  if (!done) pressure_pass();  // p was updated after the last evaluated error
  return st;
}

}  // namespace unisph
