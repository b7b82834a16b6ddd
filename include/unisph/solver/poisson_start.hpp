#pragma once
/// The released-column start (solver.initial_pressure = "poisson", docs/stability.md): the
/// pressure of a fluid released from rest, the t = 0+ solution of the pressure Poisson equation.
/// A column behind a dam gate is hydrostatic until the gate opens; at t = 0+ its pressure is
/// harmonic (div a = div g = 0), satisfies dp/dn = rho0 g.n at walls (a.n = 0 there) and is 0 on
/// every free surface, the vertical dam face included (Pohle 1950; Stansby, Chegini & Barnes
/// 1998). The per-column hydrostatic guess (initial_pressure.hpp) keeps the full column pressure
/// next to the face, so the first solve's few iterations leave a drop from rho0 |g| depth to 0
/// over the outer rows and kick the face outward in one step (0.3 m/s at mid-height of a 2 m
/// column, 2-3 x the analytic face velocity at t = 0.02 s). Here
///   p = p_h + q,  p_h = rho0 |g| (Y - u)  (harmonic, meets every wall's condition by itself),
/// with q harmonic, zero flux through walls, and q = p_s - p_h on the free-surface particles
/// (the kernel-sum test of shifting.hpp), p_s the column pressure times max(0, n.up), n the
/// outward normal -grad C / |grad C| of the fluid-and-wall fraction C: p_h on a level surface (a
/// resting tank starts exactly as with the hydrostatic guess), 0 on a vertical face. The
/// Laplacian is the graph Laplacian of the fluid pairs with weights |grad W_ij| / r_ij
/// (Brookshaw's form; missing neighbours beyond a wall make its natural zero-flux condition),
/// an Eigen sparse matrix over the unknown rows (12 bytes per pair, freed when the start is
/// made) solved by Eigen's conjugate gradients. Components of the fluid without a free surface
/// (a sealed, full box) keep the column guess. Finally p = max(0, p).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <vector>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include "unisph/core/domain.hpp"
#include "unisph/core/types.hpp"
#include "unisph/neighbor/neighbor_list.hpp"
#include "unisph/sph/pressure.hpp"
#include "unisph/sph/shifting.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

/// Result of poisson_start_pressure.
struct PoissonStartStats {
  Index surface = 0;     ///< free-surface (Dirichlet) particles
  Index unknowns = 0;    ///< particles solved for
  int iterations = 0;    ///< conjugate-gradient iterations
  double residual = 0;   ///< relative residual reached
};

namespace detail {

/// The free-surface particles (rho_i < free_surface_kernel_sum rho0) and their pressure p_s =
/// p_i max(0, n.up), n = -grad C / |grad C|, grad C = (G_i + g_i) / rho0 (fluid and wall parts).
template <int Dim, class Scalar>
void poisson_surface(const PairTable<Dim, Scalar>& ff, std::span<const Scalar> m, std::span<const Scalar> rho,
                     std::span<const Vec<Dim, Scalar>> wall_grad, const Vec<Dim, Scalar>& up, Scalar rho0,
                     std::span<const Scalar> p, std::vector<char>& surface, std::vector<double>& p_s) {
  const Index n = ff.rows();
  std::vector<Vec<Dim, Scalar>> grad(static_cast<std::size_t>(n));
  compute_fluid_gradient<Dim, Scalar>(ff, m, grad);
  surface.assign(static_cast<std::size_t>(n), 0);
  p_s.assign(static_cast<std::size_t>(n), 0.0);
  parallel_for(n, [&](Index i) {
    if (!(rho[i] < static_cast<Scalar>(free_surface_kernel_sum) * rho0)) return;
    const Vec<Dim, Scalar> gc = wall_grad.empty() ? grad[i] : Vec<Dim, Scalar>(grad[i] + wall_grad[i]);
    const double len = double(gc.norm());
    surface[i] = 1;
    p_s[i] = double(p[i]) * std::max(0.0, len > 0 ? -double(gc.dot(up)) / len : 0.0);
  });
}

/// Per particle: whether its component of the pair graph holds a surface particle (union-find).
template <int Dim, class Scalar>
std::vector<char> reaches_surface(const PairTable<Dim, Scalar>& ff, const std::vector<char>& surface) {
  const Index n = ff.rows();
  std::vector<Index> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), Index(0));
  auto find = [&](Index a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (Index i = 0; i < n; ++i)
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
      const Index a = find(i), b = find(ff.list.indices[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<char> root_has(static_cast<std::size_t>(n), 0), out(static_cast<std::size_t>(n), 0);
  for (Index i = 0; i < n; ++i)
    if (surface[i]) root_has[find(i)] = 1;
  for (Index i = 0; i < n; ++i) out[i] = root_has[find(i)];
  return out;
}

}  // namespace detail

/// Overwrites p (which holds the column guess of hydrostatic_pressure) with the released-column
/// pressure of the file comment. rho: the SPH density of the start (walls included); m: masses;
/// wall_grad: g_i = sum_b Psi_b gradW_ib (compute_wall_gradient; empty without walls).
template <int Dim, class Scalar>
PoissonStartStats poisson_start_pressure(std::span<const Vec<Dim, Scalar>> x, const Domain<Dim, Scalar>& dom,
                                         const PairTable<Dim, Scalar>& ff, std::span<const Scalar> m,
                                         std::span<const Scalar> rho, std::span<const Vec<Dim, Scalar>> wall_grad,
                                         const Vec<Dim, Scalar>& g, Scalar rho0, Scalar dx, std::span<Scalar> p,
                                         double tolerance = 1e-6) {
  PoissonStartStats st;
  const Index n = static_cast<Index>(x.size());
  const double gn = double(g.norm());
  if (n == 0 || !(gn > 0)) return st;
  const Vec<Dim, Scalar> up = -g / Scalar(gn);
  std::vector<char> surface;
  std::vector<double> p_s;
  detail::poisson_surface<Dim, Scalar>(ff, m, rho, wall_grad, up, rho0, p, surface, p_s);
  st.surface = static_cast<Index>(std::count(surface.begin(), surface.end(), char(1)));
  if (st.surface == 0) return st;  // no free surface anywhere: the column guess stays
  const std::vector<char> solved = detail::reaches_surface<Dim, Scalar>(ff, surface);
  double top = -std::numeric_limits<double>::infinity();
  for (Index i = 0; i < n; ++i) top = std::max(top, double(x[i].dot(up)));
  top += 0.5 * double(dx);
  auto p_h = [&](Index i) { return double(rho0) * gn * (top - double(x[i].dot(up))); };
  // Unknowns: the non-surface particles of components with a surface.
  std::vector<Index> unknown(static_cast<std::size_t>(n), -1), rows;
  for (Index i = 0; i < n; ++i) {
    if (surface[i]) p[i] = static_cast<Scalar>(p_s[i]);
    else if (solved[i]) unknown[i] = static_cast<Index>(rows.size()), rows.push_back(i);
  }
  const Index nu = st.unknowns = static_cast<Index>(rows.size());
  if (nu == 0) return st;
  Eigen::SparseMatrix<double, Eigen::RowMajor> A(nu, nu);
  Eigen::VectorXi per_row(nu);
  for (Index a = 0; a < nu; ++a) per_row[a] = 1 + (ff.list.end(rows[a]) - ff.list.begin(rows[a]));
  A.reserve(per_row);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nu);
  for (Index a = 0; a < nu; ++a) {  // sequential: SparseMatrix::insert
    const Index i = rows[a];
    double diag = 0;
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
      const Index j = ff.list.indices[k];
      const double r = double(dom.delta(x[i], x[j]).norm());
      const double w = r > 0 ? double(ff.grad_w[k].norm()) / r : 0.0;
      diag += w;
      if (unknown[j] >= 0) A.insert(a, unknown[j]) = -w;
      else b(a) += w * (p_s[j] - p_h(j));  // a surface neighbour: q_j known
    }
    A.insert(a, a) = diag;
  }
  A.makeCompressed();
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double, Eigen::RowMajor>, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(tolerance);
  // CG on a Laplacian needs O(rows across the fluid) iterations per digit: 50 x N^(1/Dim).
  cg.setMaxIterations(std::max<Eigen::Index>(1000, static_cast<Eigen::Index>(50 * std::pow(double(nu), 1.0 / Dim))));
  cg.compute(A);
  const Eigen::VectorXd q = cg.solve(b);
  st.iterations = static_cast<int>(cg.iterations());
  st.residual = cg.error();
  parallel_for(nu, [&](Index a) { p[rows[a]] = static_cast<Scalar>(std::max(0.0, p_h(rows[a]) + q(a))); });
  return st;
}

}  // namespace unisph
