#pragma once
/// The relaxed Jacobi solve of the PPE (docs/method.md §2), written once for every source term;
/// the operator it applies is sph/pressure.hpp's.
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "unisph/solver/config.hpp"
#include "unisph/solver/sources.hpp"
#include "unisph/sph/pressure.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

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
  std::span<Vec<Dim, Scalar>> m_a;       ///< scratch: m_i a_i^p (n entries, or n + 1: ppe_product_row)
  std::span<Scalar> q;                   ///< scratch: m_i p_i / rho_i^2
  /// The walls; with the extrapolated wall pressure (walls.extrapolated_pressure()) each
  /// pressure pass extrapolates the iterate to the samples (walls.p) and adds their force,
  /// explicitly: the diagonal holds the p_i part only (gamma = 1).
  BoundaryView<Dim, Scalar> walls;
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
  double local_tolerance = 0;  ///< > 0: also max_i e_i / rho0 <= local_tolerance
  /// Subtract the source's mean (make_mean_free, sources.hpp): the solver sets it where the
  /// PPE is a Neumann problem whose source's mean is discretisation error (method.md "Closed
  /// boxes"): divergence solves without the clamp, and every solve in a sealed periodic box.
  bool mean_free = false;
  /// Polled once per iteration: true ends the solve at once, not converged, with
  /// SolveStats::interrupted (a stop signal must not wait for max_iterations).
  bool (*interrupted)() = nullptr;
  /// The stop test one iterate earlier, and one Jacobi update past the iterate that passed it
  /// (SPlisHSPlasH's order: test the residual, then update): the same minimum final iterate,
  /// p^max(1, min_iterations - 1), for one residual pass less. The error reported is that of the
  /// iterate tested; the returned one is not measured.
  bool trailing_update = false;
  /// Chebyshev semi-iterative acceleration of the relaxed Jacobi updates (Golub & Varga 1961;
  /// as Wang 2015 applies it to projective dynamics): after `chebyshev_delay` plain updates,
  /// p^(k+1) = w_k (J(p^k) - p^(k-1)) + p^(k-1), J the relaxed Jacobi update, with
  /// w = 2 / (2 - rho^2), then w <- 4 / (4 - rho^2 w), rho the spectral radius of the
  /// iteration measured as the ratio of the last two plain iterates' errors (no acceleration
  /// while that ratio is >= chebyshev_rho_max). A rise of the error restarts it from plain
  /// updates (detail::ChebyshevWeights).
  /// It also converges the density solve of a step far too long for the linearisation (a 1 m
  /// column at rest, dt = 0.04 s: converged at tol 1e-3, then 10.7 % mean density error after
  /// the step), where relaxed Jacobi's miss is what rejected such a step: the solver bounds the
  /// state after the step when it is on (IncompressibleSolver::state_density_bound).
  bool chebyshev = false;
  int chebyshev_delay = 2;
  double chebyshev_rho_max = 0.95;
};

namespace detail {
/// Source, diagonal and warm start of a solve (fixed during its iterations). The reference
/// |a_ii| scales the threshold below which a particle (isolated, spray) gets zero pressure:
/// such a particle is marked inactive by a_ii = 0.
template <int Dim, class Scalar, class Policy>
void jacobi_prepare(const Policy& policy, const JacobiSystem<Dim, Scalar>& sys, const JacobiControl& ctl,
                    std::span<Scalar> p) {
  const Index n = sys.ff->rows();
  const Scalar dt2 = sys.dt * sys.dt;
  const Scalar warm = static_cast<Scalar>(ctl.warm_start);
  const SourceContext<Scalar> ctx{sys.dt, sys.rho0, sys.rho, sys.drho_dt};
  const Scalar aii_max = parallel_max<Scalar>(n, Scalar(0), [&](Index i) {
    sys.source[i] = policy(ctx, i);
    sys.a_ii[i] = dt2 * sys.diag0[i];
    return -sys.a_ii[i];
  });
  if (ctl.mean_free) make_mean_free(sys.source);  // closed boxes: a solvable Neumann problem (sources.hpp)
  const Scalar aii_min = Scalar(1e-6) * aii_max;
  const bool scaled = !sys.diag_prev.empty();
  parallel_for(n, [&](Index i) {
    const bool active = -sys.a_ii[i] > aii_min;
    const Scalar w = scaled ? warm * warm_start_scale(sys.diag_prev[i], sys.diag0[i]) : warm;
    p[i] = active ? (ctl.clamp ? std::max(Scalar(0), w * p[i]) : w * p[i]) : Scalar(0);
    if (!active) sys.a_ii[i] = 0;  // marks the particle as inactive below
  });
}

/// p_i/rho_i^2 and q_i = m_i p_i/rho_i^2 of row i.
template <int Dim, class Scalar>
inline void jacobi_update_p_rho2(const JacobiSystem<Dim, Scalar>& sys, std::span<const Scalar> p, Index i) {
  const Scalar pr2 = p[i] / (sys.rho[i] * sys.rho[i]);
  sys.p_rho2[i] = pr2;
  sys.q[i] = sys.m[i] * pr2;
}

/// a^p(p) and m_i a_i^p of every row (sph/pressure.hpp); with the extrapolated wall pressure,
/// first p_b of the iterate at every sample, then its wall force -1/rho_i^2 sum_b Psi_b p_b gradW_ib.
template <int Dim, class Scalar>
void jacobi_pressure_pass(const JacobiSystem<Dim, Scalar>& sys, std::span<const Scalar> p) {
  const auto q = std::span<const Scalar>(sys.q);
  const bool extrapolated = sys.walls.extrapolated_pressure();
  if (extrapolated) extrapolate_to_samples<Dim, Scalar>(sys.walls, [&](Index f) { return p[f]; }, sys.walls.p);
  const auto p_b = std::span<const Scalar>(sys.walls.p);
  parallel_for(sys.ff->rows(), [&](Index i) {
    Vec<Dim, Scalar> a =
        pressure_acceleration_row<Dim, Scalar>(i, *sys.ff, sys.grad_sum[i], sys.wall_grad[i], sys.p_rho2[i], q, sys.gamma);
    if (extrapolated) a -= wall_pressure_gradient_row<Dim, Scalar>(i, sys.walls, p_b) / (sys.rho[i] * sys.rho[i]);
    sys.a_p[i] = a;
    sys.m_a[i] = sys.m[i] * a;
  });
}

/// Sum and largest e_i of a solve's rows (jacobi_residual).
struct ResidualNorms {
  double sum = 0, max = 0;
};

/// The residual s - A p of every row (into sys.residual) and the sum and maximum of e_i.
template <int Dim, class Scalar>
ResidualNorms jacobi_residual(const JacobiSystem<Dim, Scalar>& sys, const JacobiControl& ctl, std::span<const Scalar> p) {
  const Scalar dt2 = sys.dt * sys.dt;
  const auto m_a = std::span<const Vec<Dim, Scalar>>(sys.m_a);
  return parallel_reduce(
      sys.ff->rows(), ResidualNorms{},
      [&](Index i) -> ResidualNorms {
        const Scalar resid =
            sys.source[i] - ppe_product_row<Dim, Scalar>(i, *sys.ff, sys.grad_sum[i], sys.wall_grad[i], sys.a_p[i], m_a, dt2);
        sys.residual[i] = resid;
        // A particle under pressure must meet its target both ways; a free one (p = 0) only
        // must not be compressed: its deficit cannot be corrected and counts zero.
        const double e = (p[i] > Scalar(0) || !ctl.clamp) ? std::abs(resid) : std::max(Scalar(0), -resid);
        return {e, e};
      },
      [](ResidualNorms a, ResidualNorms b) { return ResidualNorms{a.sum + b.sum, std::max(a.max, b.max)}; });
}

/// The weight of each Chebyshev update (JacobiControl::chebyshev): 0 for a plain one.
class ChebyshevWeights {
 public:
  explicit ChebyshevWeights(const JacobiControl& ctl) : delay_(ctl.chebyshev_delay), rho_max_(ctl.chebyshev_rho_max) {}

  /// Back to plain updates, forgetting the errors seen (a restarted solve).
  void restart() { *this = ChebyshevWeights(delay_, rho_max_); }

  /// The weight of the update that follows an iterate with this error; `last`: the solve's
  /// last update (a plain one: no extrapolation past the last measured iterate).
  double next(double error, bool last) {
    if (w_ > 0 && !(error < prev_error_)) {  // the error rose: plain updates again
      w_ = 0;
      plain_ = 0;
    }
    // Accelerate only an iteration seen to contract, ratio < rho_max (with min(ratio, rho_max)
    // instead, a non-contracting iteration was extrapolated at rho_max; stability.
    // step_and_tolerance then missed 1.5 tol at tol 1e-4: 0.032 % mean density error).
    const double ratio = prev_error_ > 0 ? error / prev_error_ : 1.0;
    if (w_ == 0 && plain_ >= delay_ && ratio < rho_max_) {
      rho2_ = ratio * ratio;
      w_ = 2.0 / (2.0 - rho2_);
    } else if (w_ > 0) {
      w_ = 4.0 / (4.0 - rho2_ * w_);
    }
    prev_error_ = error;
    const double w = last ? 0.0 : w_;
    if (w == 0) ++plain_;
    return w;
  }

 private:
  ChebyshevWeights(int delay, double rho_max) : delay_(delay), rho_max_(rho_max) {}
  int delay_;
  double rho_max_;
  double w_ = 0, rho2_ = 0, prev_error_ = -1;
  int plain_ = 0;  // plain updates since the last (re)start
};

/// The relaxed Jacobi update p_i <- max(0, p_i + omega r_i / a_ii) of every active row, then
/// p_i / rho_i^2; with w > 0 the Chebyshev update p_i <- w (J(p)_i - p_prev_i) + p_prev_i.
/// p_prev (empty: not kept) gets the iterate before the update.
template <int Dim, class Scalar>
void jacobi_update(const JacobiSystem<Dim, Scalar>& sys, const JacobiControl& ctl, Scalar omega, Scalar w,
                   std::span<Scalar> p, std::span<Scalar> p_prev) {
  const auto pc = std::span<const Scalar>(p);
  const bool keep = !p_prev.empty();
  parallel_for(sys.ff->rows(), [&](Index i) {
    const Scalar pk = p[i];
    if (sys.a_ii[i] != Scalar(0)) {
      Scalar q = pk + omega * sys.residual[i] / sys.a_ii[i];
      if (w > Scalar(0)) q = w * (q - p_prev[i]) + p_prev[i];
      p[i] = ctl.clamp ? std::max(Scalar(0), q) : q;
    }
    if (keep) p_prev[i] = pk;
    jacobi_update_p_rho2<Dim, Scalar>(sys, pc, i);
  });
}
}  // namespace detail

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
/// With ctl.local_tolerance > 0 it also needs max_i e_i / rho0 <= local_tolerance: the average
/// alone accepts a column of N rows whose bottom rows are compressed by ~N tol (stability.md).
template <int Dim, class Scalar, PpeSource<Scalar> Policy>
SolveStats relaxed_jacobi(const Policy& policy, const JacobiSystem<Dim, Scalar>& sys, const JacobiControl& ctl,
                          std::span<Scalar> p) {
  const Index n = sys.ff->rows();
  SolveStats st;
  st.name = Policy::name;
  if (n == 0) return st;
  detail::jacobi_prepare<Dim, Scalar>(policy, sys, ctl, p);
  const double inv_n_rho0 = 1.0 / (double(n) * double(sys.rho0));
  const auto pc = std::span<const Scalar>(p);
  parallel_for(n, [&](Index i) { detail::jacobi_update_p_rho2<Dim, Scalar>(sys, pc, i); });
  // Relaxed Jacobi converges only for omega < 2 / lambda_max(D^-1 A), and lambda_max grows with
  // the neighbourhood: at h/dx >= 1.7 (cubic spline; 1.8 for Wendland C2) omega = 0.5 diverged
  // and threw the corner particle 1e14 m within the first step, whatever dt (A and D both scale
  // with dt^2). A solve whose error grows past diverge_factor x its first is restarted from its
  // warm start with half the relaxation (at most max_halvings times); st.omega reports it.
  constexpr double diverge_factor = 10;
  constexpr int max_halvings = 4;
  std::vector<Scalar> p_start(p.begin(), p.end());
  Scalar omega = static_cast<Scalar>(ctl.omega);
  double first_error = -1;
  int halvings = 0;
  bool done = false;
  std::vector<Scalar> p_prev(ctl.chebyshev ? p.size() : 0);  // Chebyshev: p^(k-1)
  detail::ChebyshevWeights weights(ctl);
  for (int k = 0, it = 0; it < ctl.max_iterations; ++k, ++it) {
    if (ctl.interrupted != nullptr && ctl.interrupted()) {
      st.interrupted = true;
      break;
    }
    detail::jacobi_pressure_pass<Dim, Scalar>(sys, pc);
    // Residual s - A p^k and the error of p^k.
    const detail::ResidualNorms err = detail::jacobi_residual<Dim, Scalar>(sys, ctl, pc);
    st.iterations = it + 1;
    st.error = err.sum * inv_n_rho0;
    st.max_error = err.max / double(sys.rho0);
    if (k == 0) first_error = st.error;
    if (k > 0 && halvings < max_halvings && !(st.error <= diverge_factor * std::max(first_error, ctl.tolerance))) {
      omega *= Scalar(0.5);  // diverging (or non-finite): restart with half the relaxation
      ++halvings;
      std::copy(p_start.begin(), p_start.end(), p.begin());
      parallel_for(n, [&](Index i) { detail::jacobi_update_p_rho2<Dim, Scalar>(sys, pc, i); });
      k = -1;
      weights.restart();
      continue;
    }
    const bool local_ok = !(ctl.local_tolerance > 0) || st.max_error <= ctl.local_tolerance;
    const bool passed = k + 1 + (ctl.trailing_update ? 1 : 0) >= ctl.min_iterations && st.error <= ctl.tolerance && local_ok;
    if (passed && !ctl.trailing_update) {
      done = true;
      break;
    }
    const Scalar w = ctl.chebyshev ? static_cast<Scalar>(weights.next(st.error, it + 1 == ctl.max_iterations)) : Scalar(0);
    detail::jacobi_update<Dim, Scalar>(sys, ctl, omega, w, p, p_prev);
    if (passed) {  // trailing update: p^{k+1} is the answer
      detail::jacobi_pressure_pass<Dim, Scalar>(sys, pc);
      done = true;
      break;
    }
  }
  st.converged = done;
  st.omega = double(omega);
  if (!done) detail::jacobi_pressure_pass<Dim, Scalar>(sys, pc);  // p was updated after the last evaluated error
  return st;
}

}  // namespace unisph
