#pragma once
/// The wall's share of every SPH operator (Akinci et al. 2012 boundary samples, docs/method.md
/// §2): density, density rate, the wall-pressure gradient sum, the hydrostatic wall pressure
/// and the no-slip viscous term. The fluid operators in sph/ call these for their wall part, so
/// the wall model has one owner (boundary/).
#include <algorithm>
#include <span>
#include <vector>

#include "unisph/boundary/wall_pressure.hpp"
#include "unisph/boundary/wall_view.hpp"
#include "unisph/core/domain.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

/// Psi_b = rho0 V_b of every boundary sample (Akinci et al. 2012, eq. 4).
template <class Scalar>
std::vector<Scalar> wall_psi(Scalar rho0, std::span<const Scalar> volume) {
  std::vector<Scalar> psi(volume.size());
  for (std::size_t b = 0; b < volume.size(); ++b) psi[b] = rho0 * volume[b];
  return psi;
}

/// sum + sum_b Psi_b W_ib, added term by term onto `sum` (the wall part of the density).
template <int Dim, class Scalar>
inline Scalar add_wall_density_row(Index i, const BoundaryView<Dim, Scalar>& wall, Scalar sum) {
  const auto& fb = *wall.pairs;
  for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) sum += wall.psi[fb.list.indices[k]] * fb.w[k];
  return sum;
}

/// sum + sum_b Psi_b (u_i - u_b).gradW_ib (the wall part of the density rate; u_b = 0 for
/// walls at rest). `g_i`, where given, is row i's sum_b Psi_b gradW_ib (compute_wall_gradient
/// at these positions): walls at rest then need no pass over the wall pairs, the term is
/// u_i.g_i (the same sum, rounded in another order).
template <int Dim, class Scalar>
inline Scalar add_wall_density_rate_row(Index i, const BoundaryView<Dim, Scalar>& wall, const Vec<Dim, Scalar>& ui,
                                        Scalar sum, const Vec<Dim, Scalar>* g_i = nullptr) {
  const bool moving = !wall.v.empty();
  if (!moving && g_i != nullptr) return sum + ui.dot(*g_i);
  const auto& fb = *wall.pairs;
  for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
    const Index b = fb.list.indices[k];
    const Vec<Dim, Scalar> ub = moving ? Vec<Dim, Scalar>(ui - wall.v[b]) : ui;
    sum += wall.psi[b] * ub.dot(fb.grad_w[k]);
  }
  return sum;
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
/// With the extrapolated wall pressure (wall.extrapolated_pressure()) the term is that model's
/// hydrostatic part instead, a_i -= 1/rho_i^2 sum_b Psi_b p_b^g gradW_ib (wall_pressure.hpp).
/// Given the fluid pressure `p` of the last step (non-empty), p_b^g is bounded below by minus
/// that pressure extrapolated to the sample, so that the sample's whole pressure stays >= 0: a
/// sample above the free surface (x_b above every fluid neighbour) has p_b^g < 0, and unbounded
/// it pulls the surface particles beside the wall up the wall (measured: a resting 0.25 m tank,
/// dx = 0.02, the top corner particles rising at 0.03 m/s after 0.05 s, 0.12 m/s after 0.2 s).
template <int Dim, class Scalar>
void add_wall_hydrostatic_pressure(const BoundaryView<Dim, Scalar>& wall, const Domain<Dim, Scalar>& dom,
                                   std::span<const Vec<Dim, Scalar>> x, std::span<const Vec<Dim, Scalar>> xb,
                                   std::span<const Scalar> rho, const Vec<Dim, Scalar>& g, std::span<Vec<Dim, Scalar>> a,
                                   std::span<const Scalar> p = {}, std::span<const Vec<Dim, Scalar>> grad = {}) {
  if (!wall.present()) return;
  const auto& fb = *wall.pairs;
  if (wall.extrapolated_pressure()) {  // the extrapolated model: p_b^g per sample, then its force
    wall_hydrostatic_samples<Dim, Scalar>(wall, dom, x, xb, rho, g, wall.p_g, grad);
    if (!p.empty()) {  // wall.p is scratch here: every Jacobi pass rewrites it
      extrapolate_to_samples<Dim, Scalar>(wall, [&](Index f) { return p[f]; }, wall.p);
      // The samples both arrays hold (wall_pressure.hpp).
      for_each_wet_sample(*wall.rows, [&](Index b) { wall.p_g[b] = std::max(wall.p_g[b], -wall.p[b]); });
    }
    const auto p_g = std::span<const Scalar>(wall.p_g);
    parallel_for(fb.rows(), [&](Index i) { a[i] -= wall_pressure_gradient_row<Dim, Scalar>(i, wall, p_g) / (rho[i] * rho[i]); });
    return;
  }
  parallel_for(fb.rows(), [&](Index i) {
    Vec<Dim, Scalar> sum = Vec<Dim, Scalar>::Zero();
    for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
      const Index b = fb.list.indices[k];
      sum += (wall.psi[b] * g.dot(-dom.delta(x[i], xb[b]))) * fb.grad_w[k];
    }
    a[i] -= sum / rho[i];
  });
}

/// The no-slip wall's viscous sum of Morris et al. (1997), eq. 8, against each wall sample
/// (mass Psi_b, rho_b = rho_i, velocity v_b: the prescribed one, or with the extrapolated wall
/// velocity v_b = 2 v_wall - v~_b, wall_pressure.hpp):  sum_b Psi_b (x_ib.gradW_ib)/(r_ib^2 + eta2) (v_i - v_b).
/// The caller scales it by 2 nu / rho_i (sph/viscosity.hpp).
template <int Dim, class Scalar>
inline Vec<Dim, Scalar> wall_viscous_sum(Index i, const BoundaryView<Dim, Scalar>& wall, const Domain<Dim, Scalar>& dom,
                                         const Vec<Dim, Scalar>& xi, std::span<const Vec<Dim, Scalar>> xb,
                                         const Vec<Dim, Scalar>& vi, Scalar eta2) {
  using V = Vec<Dim, Scalar>;
  const auto& fb = *wall.pairs;
  const bool moving = !wall.v.empty(), extrapolated = wall.extrapolated_velocity();
  V sb = V::Zero();
  for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
    const Index b = fb.list.indices[k];
    const V x_ib = dom.delta(xi, xb[b]);
    const Scalar f = x_ib.dot(fb.grad_w[k]) / (x_ib.squaredNorm() + eta2);
    sb += (wall.psi[b] * f) * (extrapolated ? V(vi - wall.v_noslip[b]) : moving ? V(vi - wall.v[b]) : vi);
  }
  return sb;
}

}  // namespace unisph
