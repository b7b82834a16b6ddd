#pragma once
/// Non-pressure forces: physical (Laplacian) viscosity and XSPH velocity smoothing.
#include <span>
#include <type_traits>

#include "unisph/core/domain.hpp"
#include "unisph/boundary/wall_terms.hpp"
#include "unisph/util/parallel.hpp"
#include "unisph/util/xyz_simd.hpp"

namespace unisph {

#if UNISPH_XYZ_SIMD
namespace detail {
/// The fluid sum of add_laplacian_viscosity for row i, 3D float without periodic axes, one pair
/// per vector (util/xyz_simd.hpp): four pairs at a time, their offsets and gradients transposed
/// to components, so that x_ij.gradW and r^2 of the four come out of plain multiplies and one
/// division; the last pairs one by one (dot products through _mm_dp_ps, whose latency bound the
/// whole row when every pair went that way).
inline Vec<3, float> viscous_sum_xyz(const PairTable<3, float>& ff, Index i, std::span<const Vec<3, float>> x,
                                     std::span<const Vec<3, float>> v, std::span<const float> m,
                                     std::span<const float> rho, float eta2) {
  const Index* idx = ff.list.indices.data();
  const float* xs = scalar_data(x);
  const float* vs = scalar_data(v);
  const float* ms = m.data();
  const float* rs = rho.data();
  const float* g = scalar_data(ff.grad_w);
  const Index n = static_cast<Index>(x.size());
  const float rhoi = rs[i];
  const __m128 xi4 = xyz::load3(xs + 3 * i), vi4 = xyz::load3(vs + 3 * i);
  const __m128 rhoi4 = _mm_set1_ps(rhoi), eta4 = _mm_set1_ps(eta2);
  const Index kb = ff.list.begin(i), ke = ff.list.end(i);
  __m128 acc0 = _mm_setzero_ps(), acc1 = acc0;
  Index k = kb;
  for (; k + 4 < ke; k += 4) {  // k + 3 is not the row's last pair: 16-byte gradient loads
    const Index j0 = idx[k], j1 = idx[k + 1], j2 = idx[k + 2], j3 = idx[k + 3];
    __m128 d0 = _mm_sub_ps(xi4, xyz::values(xs, j0, n)), d1 = _mm_sub_ps(xi4, xyz::values(xs, j1, n));
    __m128 d2 = _mm_sub_ps(xi4, xyz::values(xs, j2, n)), d3 = _mm_sub_ps(xi4, xyz::values(xs, j3, n));
    __m128 g0 = xyz::load4(g + 3 * k), g1 = xyz::load4(g + 3 * k + 3);
    __m128 g2 = xyz::load4(g + 3 * k + 6), g3 = xyz::load4(g + 3 * k + 9);
    _MM_TRANSPOSE4_PS(d0, d1, d2, d3);  // d0: the four x offsets, d1: y, d2: z
    _MM_TRANSPOSE4_PS(g0, g1, g2, g3);
    const __m128 xg = _mm_add_ps(_mm_add_ps(_mm_mul_ps(d0, g0), _mm_mul_ps(d1, g1)), _mm_mul_ps(d2, g2));
    const __m128 r2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(d0, d0), _mm_mul_ps(d1, d1)), _mm_mul_ps(d2, d2));
    const __m128 rj = _mm_set_ps(rs[j3], rs[j2], rs[j1], rs[j0]);
    const __m128 mj = _mm_set_ps(ms[j3], ms[j2], ms[j1], ms[j0]);
    const __m128 c = _mm_div_ps(_mm_mul_ps(_mm_mul_ps(mj, _mm_add_ps(rhoi4, rj)), xg),
                                _mm_mul_ps(_mm_mul_ps(rhoi4, rj), _mm_add_ps(r2, eta4)));
    acc0 = _mm_fmadd_ps(_mm_shuffle_ps(c, c, 0x00), _mm_sub_ps(vi4, xyz::values(vs, j0, n)), acc0);
    acc1 = _mm_fmadd_ps(_mm_shuffle_ps(c, c, 0x55), _mm_sub_ps(vi4, xyz::values(vs, j1, n)), acc1);
    acc0 = _mm_fmadd_ps(_mm_shuffle_ps(c, c, 0xAA), _mm_sub_ps(vi4, xyz::values(vs, j2, n)), acc0);
    acc1 = _mm_fmadd_ps(_mm_shuffle_ps(c, c, 0xFF), _mm_sub_ps(vi4, xyz::values(vs, j3, n)), acc1);
  }
  for (; k < ke; ++k) {
    const Index j = idx[k];
    const __m128 d = _mm_sub_ps(xi4, xyz::values(xs, j, n));
    const __m128 gk = xyz::grad(g, k, ke);
    const float xg = _mm_cvtss_f32(_mm_dp_ps(d, gk, 0x71)), r2 = _mm_cvtss_f32(_mm_dp_ps(d, d, 0x71));
    const float rhoj = rs[j];
    const float c = (ms[j] * (rhoi + rhoj) * xg) / (rhoi * rhoj * (r2 + eta2));  // one division
    acc0 = _mm_fmadd_ps(_mm_set1_ps(c), _mm_sub_ps(vi4, xyz::values(vs, j, n)), acc0);
  }
  return xyz::to_vec(_mm_add_ps(acc0, acc1));
}
}  // namespace detail
#endif

/// Laminar viscosity of Morris, Fox & Zhu (1997), eq. 8, with mu = rho nu:
///   a_i += sum_j m_j nu (rho_i + rho_j)/(rho_i rho_j) (x_ij.gradW_ij)/(r_ij^2 + 0.01 h^2) v_ij
/// and, when `no_slip`, the same term against each wall sample (mass Psi_b, rho_b = rho_i,
/// velocity v_b): a no-slip wall moving with its prescribed velocity (with the extrapolated wall
/// velocity, v_b = 2 v_wall - v~_b: no-slip at the wall surface). Explicit: dt <= 0.125 h^2/nu.
template <int Dim, class Scalar>
void add_laplacian_viscosity(const PairTable<Dim, Scalar>& ff, const BoundaryView<Dim, Scalar>& wall, bool no_slip,
                             const Domain<Dim, Scalar>& dom, std::span<const Vec<Dim, Scalar>> x,
                             std::span<const Vec<Dim, Scalar>> xb, std::span<const Vec<Dim, Scalar>> v,
                             std::span<const Scalar> m, std::span<const Scalar> rho, Scalar nu, Scalar h,
                             std::span<Vec<Dim, Scalar>> a) {
  using V = Vec<Dim, Scalar>;
  const Scalar eta2 = Scalar(0.01) * h * h;
  const bool walls = no_slip && wall.present();
  if (walls && wall.extrapolated_velocity()) extrapolate_wall_velocity<Dim, Scalar>(wall, v);
  const Index* idx = ff.list.indices.data();
  [[maybe_unused]] const bool plain = !dom.any_periodic();  // x_ij without the minimum image
  parallel_for(ff.rows(), [&](Index i) {
    const V xi = x[i], vi = v[i];
    const Scalar rhoi = rho[i];
    const auto portable = [&] {
      V s = V::Zero();
      for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
        const Index j = idx[k];
        const V x_ij = dom.delta(xi, x[j]);
        const Scalar f = x_ij.dot(ff.grad_w[k]) / (x_ij.squaredNorm() + eta2);
        s += (m[j] * (rhoi + rho[j]) / (rhoi * rho[j]) * f) * (vi - v[j]);
      }
      return s;
    };
    V sum;
#if UNISPH_XYZ_SIMD
    if constexpr (Dim == 3 && std::is_same_v<Scalar, float>)
      sum = plain ? detail::viscous_sum_xyz(ff, i, x, v, m, rho, eta2) : portable();
    else
#endif
      sum = portable();
    sum *= nu;
    if (walls) {
      const V sb = wall_viscous_sum<Dim, Scalar>(i, wall, dom, xi, xb, vi, eta2);
      sum += (Scalar(2) * nu / rhoi) * sb;
    }
    a[i] += sum;
  });
}

/// XSPH (Monaghan 1989): the velocity is pulled towards its neighbourhood average,
///   v_i += eps sum_j 2 m_j/(rho_i + rho_j) (v_j - v_i) W_ij,
/// applied as the acceleration that produces this change over dt.
template <int Dim, class Scalar>
void add_xsph(const PairTable<Dim, Scalar>& ff, std::span<const Vec<Dim, Scalar>> v, std::span<const Scalar> m,
              std::span<const Scalar> rho, Scalar eps, Scalar dt, std::span<Vec<Dim, Scalar>> a) {
  using V = Vec<Dim, Scalar>;
  const Scalar c = eps / dt;
  parallel_for(ff.rows(), [&](Index i) {
    V sum = V::Zero();
    for (Index k = ff.list.begin(i); k < ff.list.end(i); ++k) {
      const Index j = ff.list.indices[k];
      sum += (Scalar(2) * m[j] / (rho[i] + rho[j]) * ff.w[k]) * (v[j] - v[i]);
    }
    a[i] += c * sum;
  });
}

}  // namespace unisph
