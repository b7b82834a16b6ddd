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
/// with q harmonic, zero flux through walls, and q = p_s - p_h on the free-surface particles,
/// p_s the column pressure times max(0, n.up) (n the outward surface normal): p_h on a level
/// surface (a resting tank starts exactly as with the hydrostatic guess), 0 on a vertical face.
/// The Laplacian is the graph Laplacian of the fluid pairs with weights |grad W_ij| / r_ij
/// (Brookshaw's form; missing neighbours beyond a wall make its natural zero-flux condition),
/// solved by Eigen's conjugate gradients, matrix-free on the pair table (no second copy of the
/// pairs: 1e7 particles hold 3e8). Components of the fluid without a free surface (a sealed,
/// full box) keep the column guess. Finally p = max(0, p).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <vector>

#include <Eigen/IterativeLinearSolvers>

#include "unisph/boundary/wall_view.hpp"
#include "unisph/core/domain.hpp"
#include "unisph/core/types.hpp"
#include "unisph/neighbor/neighbor_list.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph::detail {
struct PoissonStartOperator;
}  // namespace unisph::detail
namespace Eigen::internal {
template <>
struct traits<unisph::detail::PoissonStartOperator> : traits<Eigen::SparseMatrix<double>> {};
}  // namespace Eigen::internal

namespace unisph::detail {

/// The graph Laplacian of the free (non-Dirichlet) rows, as an Eigen operator: y = L x with
/// (L x)_a = sum_{j in row(a)} w_aj (x_a - x_j), x_j = 0 for Dirichlet neighbours (their values
/// are in the right-hand side).
struct PoissonStartOperator : Eigen::EigenBase<PoissonStartOperator> {
  using Scalar = double;
  using RealScalar = double;
  using StorageIndex = int;
  enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic, IsRowMajor = false };
  const std::vector<unisph::Index>* offsets = nullptr;  // per unknown: its range in nbr/w (size n + 1)
  const std::vector<unisph::Index>* nbr = nullptr;      // unknown index of the neighbour, -1 for a Dirichlet one
  const std::vector<double>* w = nullptr;
  Eigen::Index rows() const { return static_cast<Eigen::Index>(offsets->size()) - 1; }
  Eigen::Index cols() const { return rows(); }
  template <class Rhs>
  Eigen::Product<PoissonStartOperator, Rhs, Eigen::AliasFreeProduct> operator*(const Eigen::MatrixBase<Rhs>& x) const {
    return Eigen::Product<PoissonStartOperator, Rhs, Eigen::AliasFreeProduct>(*this, x.derived());
  }
};

}  // namespace unisph::detail

namespace Eigen::internal {
template <class Rhs>
struct generic_product_impl<unisph::detail::PoissonStartOperator, Rhs, SparseShape, DenseShape, GemvProduct>
    : generic_product_impl_base<unisph::detail::PoissonStartOperator, Rhs,
                                generic_product_impl<unisph::detail::PoissonStartOperator, Rhs>> {
  template <class Dest>
  static void scaleAndAddTo(Dest& dst, const unisph::detail::PoissonStartOperator& op, const Rhs& x, const double& alpha) {
    const auto& off = *op.offsets;
    const auto& nbr = *op.nbr;
    const auto& w = *op.w;
    unisph::parallel_for(static_cast<unisph::Index>(op.rows()), [&](unisph::Index a) {
      double s = 0;
      const double xa = x(a);
      for (unisph::Index k = off[a]; k < off[a + 1]; ++k) s += w[k] * (xa - (nbr[k] >= 0 ? x(nbr[k]) : 0.0));
      dst(a) += alpha * s;
    });
  }
};
}  // namespace Eigen::internal

namespace unisph {

/// Result of poisson_start_pressure.
struct PoissonStartStats {
  Index surface = 0;     ///< free-surface (Dirichlet) particles
  Index unknowns = 0;    ///< particles solved for
  int iterations = 0;    ///< conjugate-gradient iterations
  double residual = 0;   ///< relative residual reached
};

/// Overwrites p (which holds the column guess of hydrostatic_pressure) with the released-column
/// pressure of the file comment. rho: the SPH density of the start (walls included); m: masses.
template <int Dim, class Scalar>
PoissonStartStats poisson_start_pressure(std::span<const Vec<Dim, Scalar>> x, const Domain<Dim, Scalar>& dom,
                                         const PairTable<Dim, Scalar>& ff, const BoundaryView<Dim, Scalar>& wall,
                                         std::span<const Scalar> m, std::span<const Scalar> rho,
                                         const Vec<Dim, Scalar>& g, Scalar rho0, Scalar dx, std::span<Scalar> p,
                                         double surface_fraction = 0.9, double tolerance = 1e-6) {
  using V = Vec<Dim, Scalar>;
  PoissonStartStats st;
  const Index n = static_cast<Index>(x.size());
  const double gn = double(g.norm());
  if (n == 0 || !(gn > 0)) return st;
  const V up = -g / Scalar(gn);
  // Free-surface particles and their Dirichlet pressure.
  std::vector<char> surface(static_cast<std::size_t>(n), 0);
  std::vector<double> p_s(static_cast<std::size_t>(n), 0.0);
  parallel_for(n, [&](Index i) {
    if (!(double(rho[i]) < surface_fraction * double(rho0))) return;
    V grad = V::Zero();  // grad of the fluid (and wall) fraction: points into the fluid
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) grad += (m[ff.list.indices[k]] / rho0) * ff.grad_w[k];
    if (wall.present()) {
      const auto& fb = *wall.pairs;
      for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) grad += (wall.psi[fb.list.indices[k]] / rho0) * fb.grad_w[k];
    }
    const double len = double(grad.norm());
    const double up_n = len > 0 ? -double(grad.dot(up)) / len : 0.0;  // n.up, n = -grad / |grad|
    surface[i] = 1;
    p_s[i] = double(p[i]) * std::max(0.0, up_n);
  });
  // Components of the pair graph (union-find, sequential); which of them have a surface.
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
  std::vector<char> has_surface(static_cast<std::size_t>(n), 0);
  for (Index i = 0; i < n; ++i)
    if (surface[i]) has_surface[find(i)] = 1;
  // Unknowns: the non-surface particles of components with a surface.
  double top = -std::numeric_limits<double>::infinity();
  for (Index i = 0; i < n; ++i) top = std::max(top, double(x[i].dot(up)));
  top += 0.5 * double(dx);
  auto p_h = [&](Index i) { return double(rho0) * gn * (top - double(x[i].dot(up))); };
  std::vector<Index> unknown(static_cast<std::size_t>(n), -1), rows;
  for (Index i = 0; i < n; ++i) {
    st.surface += surface[i];
    if (!surface[i] && has_surface[find(i)]) unknown[i] = static_cast<Index>(rows.size()), rows.push_back(i);
  }
  const Index nu = static_cast<Index>(rows.size());
  st.unknowns = nu;
  if (st.surface == 0) return st;  // no free surface anywhere: the column guess stays
  std::vector<Index> offsets(static_cast<std::size_t>(nu) + 1, 0);
  for (Index a = 0; a < nu; ++a) offsets[a + 1] = offsets[a] + (ff.list.end(rows[a]) - ff.list.begin(rows[a]));
  std::vector<Index> nbr(static_cast<std::size_t>(offsets[nu]));
  std::vector<double> w(nbr.size());
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nu);
  parallel_for(nu, [&](Index a) {
    const Index i = rows[a];
    Index o = offsets[a];
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k, ++o) {
      const Index j = ff.list.indices[k];
      const double r = double(dom.delta(x[i], x[j]).norm());
      const double wij = r > 0 ? double(ff.grad_w[k].norm()) / r : 0.0;
      nbr[o] = unknown[j];
      w[o] = wij;
      if (unknown[j] < 0) b(a) += wij * (p_s[j] - p_h(j));  // a surface neighbour: q_j known
    }
  });
  // Surface particles and components without a surface: their values now.
  for (Index i = 0; i < n; ++i)
    if (surface[i] && has_surface[find(i)]) p[i] = static_cast<Scalar>(p_s[i]);
  if (nu == 0) return st;
  detail::PoissonStartOperator op;
  op.offsets = &offsets;
  op.nbr = &nbr;
  op.w = &w;
  Eigen::ConjugateGradient<detail::PoissonStartOperator, Eigen::Lower | Eigen::Upper, Eigen::IdentityPreconditioner> cg;
  cg.setTolerance(tolerance);
  // CG on a Laplacian needs O(rows across the fluid) iterations per digit: 50 x N^(1/Dim).
  cg.setMaxIterations(std::max<Eigen::Index>(1000, static_cast<Eigen::Index>(50 * std::pow(double(nu), 1.0 / Dim))));
  cg.compute(op);
  const Eigen::VectorXd q = cg.solve(b);
  st.iterations = static_cast<int>(cg.iterations());
  st.residual = cg.error();
  parallel_for(nu, [&](Index a) { p[rows[a]] = static_cast<Scalar>(std::max(0.0, p_h(rows[a]) + q(a))); });
  return st;
}

}  // namespace unisph
