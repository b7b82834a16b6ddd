#pragma once
/// Rest volumes of boundary samples (Akinci et al. 2012, eq. 4): V_b = 1 / sum_k W_bk over the
/// boundary samples k (self included). Psi_b = rho0 V_b.
#include <span>
#include <vector>

#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

template <int Dim, class Scalar, class Kernel>
std::vector<Scalar> akinci_volumes(const Kernel& kernel, const Domain<Dim, Scalar>& dom,
                                   std::span<const Vec<Dim, Scalar>> xb) {
  std::vector<Scalar> vol(xb.size());
  if (xb.empty()) return vol;
  Vec<Dim, Scalar> lo = xb[0], hi = xb[0];
  for (const auto& p : xb) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec<Dim, Scalar> pad = Vec<Dim, Scalar>::Constant(kernel.support());
  CellGrid<Dim, Scalar> grid(dom, lo - pad, hi + pad, kernel.support());
  grid.build(xb);
  const bool periodic = dom.any_periodic();
  parallel_for(static_cast<Index>(xb.size()), [&](Index b) {
    Scalar sum = 0;
    grid.for_each_candidate(grid.coord(xb[b]), [&](Index k) {
      const Scalar r = periodic ? dom.delta(xb[b], xb[k]).norm() : (xb[b] - xb[k]).norm();
      sum += kernel.w(r);
    });
    vol[b] = Scalar(1) / sum;
  });
  return vol;
}

}  // namespace unisph
