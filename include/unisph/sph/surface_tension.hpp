#pragma once
/// Surface tension of Akinci, Akinci & Teschner (2013): cohesion (eq. 1-2) plus curvature
/// minimisation (eq. 4-5), with the correction factor K_ij = 2 rho0/(rho_i + rho_j) (eq. 6).
#include <cmath>
#include <numbers>
#include <span>

#include "unisph/core/domain.hpp"
#include "unisph/boundary/wall_view.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

/// Akinci's cohesion spline C(r) for support c (eq. 2).
template <class Scalar>
Scalar akinci_cohesion(Scalar r, Scalar c) {
  if (r <= Scalar(0) || r > c) return Scalar(0);
  const Scalar norm = Scalar(32) / (Scalar(std::numbers::pi) * std::pow(c, Scalar(9)));
  const Scalar t = (c - r) * (c - r) * (c - r) * r * r * r;
  if (Scalar(2) * r > c) return norm * t;
  return norm * (Scalar(2) * t - std::pow(c, Scalar(6)) / Scalar(64));
}

/// n_i = c sum_j m_j/rho_j gradW_ij (the scaled surface normal of eq. 5), c = support radius.
template <int Dim, class Scalar>
void compute_surface_normals(const PairTable<Dim, Scalar>& ff, std::span<const Scalar> m, std::span<const Scalar> rho,
                             Scalar support, std::span<Vec<Dim, Scalar>> n_out) {
  parallel_for(ff.rows(), [&](Index i) {
    Vec<Dim, Scalar> sum = Vec<Dim, Scalar>::Zero();
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
      const Index j = ff.list.indices[k];
      sum += (m[j] / rho[j]) * ff.grad_w[k];
    }
    n_out[i] = support * sum;
  });
}

/// a_i += -gamma sum_j K_ij (m_j C(r_ij) x_ij/r_ij + (n_i - n_j)), gamma the coefficient.
template <int Dim, class Scalar>
void add_akinci_surface_tension(const PairTable<Dim, Scalar>& ff, const Domain<Dim, Scalar>& dom,
                                std::span<const Vec<Dim, Scalar>> x, std::span<const Vec<Dim, Scalar>> normals,
                                std::span<const Scalar> m, std::span<const Scalar> rho, Scalar rho0, Scalar gamma,
                                Scalar support, std::span<Vec<Dim, Scalar>> a) {
  using V = Vec<Dim, Scalar>;
  parallel_for(ff.rows(), [&](Index i) {
    V sum = V::Zero();
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
      const Index j = ff.list.indices[k];
      const V x_ij = dom.delta(x[i], x[j]);
      const Scalar r = x_ij.norm();
      const Scalar kij = Scalar(2) * rho0 / (rho[i] + rho[j]);
      V f = normals[i] - normals[j];
      if (r > Scalar(1e-9) * support) f += (m[j] * akinci_cohesion(r, support) / r) * x_ij;
      sum += kij * f;
    }
    a[i] -= gamma * sum;
  });
}

}  // namespace unisph
