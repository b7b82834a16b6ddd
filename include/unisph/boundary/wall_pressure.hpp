#pragma once
/// Per-sample wall quantities extrapolated from the fluid (Adami, Hu & Adams 2012, J. Comput.
/// Phys. 231, eqs. 22-23 and 27; docs/method.md §2.1), over the fluid-wall pairs grouped by
/// sample (SampleRows):
///   p_b = (sum_f p_f W_bf + (g - a_b).sum_f rho_f (x_b - x_f) W_bf) / sum_f W_bf
///   v_b = 2 v_wall,b - sum_f v_f W_bf / sum_f W_bf          (no-slip at the wall surface)
/// Walls are taken at constant velocity (a_b = 0). The pressure splits into the part of the
/// current pressure iterate (extrapolate_to_samples, every Jacobi iteration) and the
/// hydrostatic part (wall_hydrostatic_samples, once per step).
#include <span>
#include <type_traits>
#include <vector>

#include "unisph/boundary/wall_view.hpp"
#include "unisph/core/domain.hpp"
#include "unisph/util/parallel.hpp"
#include "unisph/util/xyz_simd.hpp"

namespace unisph {

/// Groups the pairs of `fb` (rows: fluid, indices: samples) by sample; `nb` samples.
template <int Dim, class Scalar>
void build_sample_rows(const PairTable<Dim, Scalar>& fb, Index nb, SampleRows<Scalar>& r) {
  r.begin.assign(static_cast<std::size_t>(nb) + 1, 0);
  for (Index i = 0; i < fb.rows(); ++i)
    for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) ++r.begin[static_cast<std::size_t>(fb.list.indices[k]) + 1];
  for (Index b = 0; b < nb; ++b) r.begin[b + 1] += r.begin[b];
  r.fluid.resize(static_cast<std::size_t>(r.begin[nb]));
  r.w.resize(r.fluid.size());
  std::vector<Index> cursor(r.begin.begin(), r.begin.end() - 1);
  for (Index i = 0; i < fb.rows(); ++i)
    for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
      const Index at = cursor[fb.list.indices[k]]++;
      r.fluid[at] = i;
      r.w[at] = fb.w[k];
    }
  r.inv_wsum.resize(static_cast<std::size_t>(nb));
  parallel_for(nb, [&](Index b) {
    Scalar s = 0;
    for (Index q = r.begin[b]; q < r.begin[b + 1]; ++q) s += r.w[q];
    r.inv_wsum[b] = s > Scalar(0) ? Scalar(1) / s : Scalar(0);
  });
  r.wet.clear();
  for (Index b = 0; b < nb; ++b)
    if (r.begin[b + 1] > r.begin[b]) r.wet.push_back(b);
}

/// body(b) for every sample b with fluid neighbours (SampleRows::wet), in parallel.
template <class Scalar, class Body>
void for_each_wet_sample(const SampleRows<Scalar>& r, Body&& body) {
  parallel_for(static_cast<Index>(r.wet.size()), [&](Index q) { body(r.wet[static_cast<std::size_t>(q)]); });
}

/// out_b = sum_f value(f) W_bf / sum_f W_bf (Shepard interpolation at the sample) for the
/// samples with fluid neighbours (SampleRows::wet); the others' entries of `out` are left as they
/// are (a caller that reads them zeroes `out` first). Every wall row of a fluid particle reads
/// wet samples only, and in a tank most samples are dry (3D dam break, 59k particles: 149,504
/// samples, a Jacobi pressure pass extrapolates to them all in every iteration).
template <int Dim, class Scalar, class Value>
void extrapolate_to_samples(const BoundaryView<Dim, Scalar>& wall, Value&& value, std::span<Scalar> out) {
  const auto& r = *wall.rows;
  for_each_wet_sample(r, [&](Index b) {
    Scalar s = 0;
    for (Index q = r.begin[b]; q < r.begin[b + 1]; ++q) s += value(r.fluid[q]) * r.w[q];
    out[b] = s * r.inv_wsum[b];
  });
}

/// The hydrostatic part of the extrapolated wall pressure, out_b = G_b.sum_f rho_f (x_b - x_f)
/// W_bf / sum_f W_bf: the fluid neighbours' pressure carried to the sample along the pressure
/// gradient G_b = grad p / rho there. With `grad` empty, G_b = g, the fluid at rest (Adami et al.
/// 2012, eq. 27, a_b = 0); otherwise the Shepard mean of the neighbours' grad[f] (the solver
/// passes the last step's: a film sliding down a wall or a jet in free flight, G = 0, then gets
/// no buoyant push from the samples below it). The mean, not each neighbour's own G_f: a
/// per-particle pressure gradient carries the solve's pressure noise into the wall pressure.
/// Wet samples only, as extrapolate_to_samples.
template <int Dim, class Scalar>
void wall_hydrostatic_samples(const BoundaryView<Dim, Scalar>& wall, const Domain<Dim, Scalar>& dom,
                              std::span<const Vec<Dim, Scalar>> x, std::span<const Vec<Dim, Scalar>> xb,
                              std::span<const Scalar> rho, const Vec<Dim, Scalar>& g, std::span<Scalar> out,
                              std::span<const Vec<Dim, Scalar>> grad = {}) {
  const auto& r = *wall.rows;
  const bool own = !grad.empty();
  for_each_wet_sample(r, [&](Index b) {
    Vec<Dim, Scalar> s = Vec<Dim, Scalar>::Zero(), gs = Vec<Dim, Scalar>::Zero();
    for (Index q = r.begin[b]; q < r.begin[b + 1]; ++q) {
      const Index f = r.fluid[q];
      s += (rho[f] * r.w[q]) * dom.delta(xb[b], x[f]);
      if (own) gs += r.w[q] * grad[f];
    }
    out[b] = (own ? Vec<Dim, Scalar>(gs * r.inv_wsum[b]) : g).dot(s) * r.inv_wsum[b];
  });
}

/// The no-slip velocity of every sample, v_b = 2 v_wall,b - v~_b (v~_b the Shepard-interpolated
/// fluid velocity; v_b = v_wall,b without fluid neighbours), into wall.v_noslip.
template <int Dim, class Scalar>
void extrapolate_wall_velocity(const BoundaryView<Dim, Scalar>& wall, std::span<const Vec<Dim, Scalar>> v) {
  using V = Vec<Dim, Scalar>;
  const auto& r = *wall.rows;
  const bool moving = !wall.v.empty();
  parallel_for(static_cast<Index>(wall.v_noslip.size()), [&](Index b) {
    V s = V::Zero();
    for (Index q = r.begin[b]; q < r.begin[b + 1]; ++q) s += r.w[q] * v[r.fluid[q]];
    const V vw = moving ? wall.v[b] : V(V::Zero());
    wall.v_noslip[b] = r.inv_wsum[b] > Scalar(0) ? V(Scalar(2) * vw - r.inv_wsum[b] * s) : vw;
  });
}

/// s_i = sum_b Psi_b (dp_b/dp_i) gradW_ib of row i, dp_b/dp_i = W_bi / sum_f W_bf: how the
/// extrapolated samples' pressure follows p_i, the part of the wall force on i that belongs on
/// the PPE diagonal (ppe_diagonal_row). Without it the diagonal is too small near walls and
/// Jacobi at omega = 1 overshoots there (stability.relaxation).
template <int Dim, class Scalar>
inline Vec<Dim, Scalar> wall_pressure_self_row(Index i, const BoundaryView<Dim, Scalar>& wall) {
  const auto& fb = *wall.pairs;
  const auto& inv_wsum = wall.rows->inv_wsum;
  Vec<Dim, Scalar> s = Vec<Dim, Scalar>::Zero();
  for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
    const Index b = fb.list.indices[k];
    s += (wall.psi[b] * fb.w[k] * inv_wsum[b]) * fb.grad_w[k];
  }
  return s;
}

/// sum_b Psi_b p_b gradW_ib of row i (the wall part of the symmetric pressure force with the
/// per-sample pressure p_b; the caller divides by rho_i^2, the sample's density taken as rho_i).
template <int Dim, class Scalar>
inline Vec<Dim, Scalar> wall_pressure_gradient_row(Index i, const BoundaryView<Dim, Scalar>& wall,
                                                   std::span<const Scalar> p_b) {
  const auto& fb = *wall.pairs;
#if UNISPH_XYZ_SIMD
  if constexpr (Dim == 3 && std::is_same_v<Scalar, float>) {
    const Index* idx = fb.list.indices.data();
    return xyz::to_vec(xyz::row_sum(scalar_data(fb.grad_w), fb.list.begin(i), fb.list.end(i),
                                    static_cast<Index>(fb.grad_w.size()), [&](Index k) {
      const Index b = idx[k];
      return _mm_set1_ps(wall.psi[b] * p_b[b]);
    }));
  }
  if constexpr (Dim == 2 && std::is_same_v<Scalar, float>) {
    const Index* idx = fb.list.indices.data();
    return xyz::to_vec2(xyz::row_sum_xy(scalar_data(fb.grad_w), fb.list.begin(i), fb.list.end(i), [&](Index k) {
      const Index b = idx[k];
      return _mm_set1_ps(wall.psi[b] * p_b[b]);
    }));
  }
#endif
  Vec<Dim, Scalar> s = Vec<Dim, Scalar>::Zero();
  for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
    const Index b = fb.list.indices[k];
    s += (wall.psi[b] * p_b[b]) * fb.grad_w[k];
  }
  return s;
}

}  // namespace unisph
