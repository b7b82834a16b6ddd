// Pair tables (neighbour lists with cached W_ij and grad W_ij): compute_pair_kernels against
// the kernel of the minimum-image distance, and the solver's single-pass PairBuilder against
// brute force and the three-pass builder, 2D/3D, float/double, both kernels, with and without
// periodic axes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../support/check.hpp"
#include "neighbor_reference.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/kernel/wendland_c2.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/neighbor/pair_builder.hpp"

using namespace unisph;
using namespace unisph::test;

namespace {

/// compute_pair_kernels: W and grad W of the minimum-image x_i - x_j of every listed pair.
template <int Dim, class Scalar, class Kernel>
void check_pair_kernels() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int mask : periodic_masks<Dim>()) {
    const auto dom = box_domain<Dim, Scalar>(0, 1, mask);
    const Kernel k(Scalar(0.06));
    VecList<Dim, Scalar> x(static_cast<std::size_t>(scaled(Dim == 2 ? 600 : 1200))), xb(static_cast<std::size_t>(scaled(300)));
    for (auto& p : x)
      for (int a = 0; a < Dim; ++a) p[a] = Scalar(u(rng));
    for (auto& p : xb)
      for (int a = 0; a < Dim; ++a) p[a] = Scalar(u(rng));
    CellGrid<Dim, Scalar> grid(dom, dom.min, dom.max, k.support());
    for (bool same : {true, false}) {
      const auto& src = same ? x : xb;
      grid.build(src);
      PairTable<Dim, Scalar> t;
      build_neighbor_list<Dim, Scalar>(grid, src, x, same, t.list);
      compute_pair_kernels<Dim, Scalar>(k, dom, src, x, t);
      CHECK(t.w.size() == std::size_t(t.nnz()) && t.grad_w.size() == std::size_t(t.nnz()) && t.nnz() > 0);
      // Same formula on an independently computed distance: agreement to a few ulps
      // (min_image may round differently only at exact ties).
      const double eps = std::numeric_limits<Scalar>::epsilon();
      double worst = 0;
      for (Index i = 0; i < t.rows(); ++i)
        for (Index kk = t.list.begin(i); kk < t.list.end(i); ++kk) {
          const Index j = t.list.indices[kk];
          const Vec<Dim, Scalar> d = min_image(dom, x[i], src[j]);
          const Scalar r = d.norm();
          const double ew = std::abs(double(t.w[kk]) - double(k.w(r))) / double(k.w(0));
          const double eg = double((t.grad_w[kk] - k.grad_w(d, r)).norm()) / double(k.dw_over_r(k.h()) * k.h());
          worst = std::max({worst, ew, eg});
          // The cached gradient points along x_i - x_j (the minimum image, not the raw difference).
          if (r > 0) CHECK(t.grad_w[kk].dot(d) <= Scalar(0));
        }
      CHECK_MSG(worst <= 8 * eps, "pair kernels differ by " << worst << " (relative to the kernel peak)");
      CHECK(t.bytes() >= std::size_t(t.nnz()) * (sizeof(Index) + sizeof(Scalar) + sizeof(Vec<Dim, Scalar>)));
    }
  }
}

/// PairBuilder (the solver's single-pass table builder): lists equal to brute force and values
/// equal to build_neighbor_list + compute_pair_kernels, for unsorted sources (rows sorted),
/// sources in cell order (no sort), several blocks, reused buffers and another source set.
template <int Dim, class Scalar, class Kernel>
void check_pair_builder() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const double eps = std::numeric_limits<Scalar>::epsilon();
  for (int mask : periodic_masks<Dim>()) {
    const auto dom = box_domain<Dim, Scalar>(0, 1, mask);
    const Kernel k(Scalar(Dim == 2 ? 0.03 : 0.06));
    PairBuilder<Dim, Scalar> builder;
    auto same_values = [&](const PairTable<Dim, Scalar>& blocked, const PairTable<Dim, Scalar>& b, const std::string& what) {
      const PairTable<Dim, Scalar> a = packed(blocked);  // the builder's rows, without the gaps
      bool lists = a.list.offsets == b.list.offsets && a.list.indices == b.list.indices;
      CHECK_MSG(lists, what << ": lists differ");
      if (!lists) return;
      double worst = 0;
      for (std::size_t q = 0; q < a.w.size(); ++q)
        worst = std::max({worst, std::abs(double(a.w[q]) - double(b.w[q])) / double(k.w(0)),
                          double((a.grad_w[q] - b.grad_w[q]).norm()) / double(-k.dw_over_r(k.h()) * k.h())});
      CHECK_MSG(worst <= 8 * eps, what << ": values differ by " << worst);
    };
    auto reference = [&](const CellGrid<Dim, Scalar>& grid, const VecList<Dim, Scalar>& src,
                         const VecList<Dim, Scalar>& tgt, bool same) {
      PairTable<Dim, Scalar> t;
      build_neighbor_list<Dim, Scalar>(grid, src, tgt, same, t.list);
      compute_pair_kernels<Dim, Scalar>(k, dom, src, tgt, t);
      return t;
    };
    const std::string what = label(Dim, sizeof(Scalar), mask, "pair builder");
    for (int n : {std::max(scaled(700), 520), scaled(150)}) {  // 2 blocks of 512, then a smaller set into the reused buffers
      VecList<Dim, Scalar> x(static_cast<std::size_t>(n));
      for (auto& p : x)
        for (int a = 0; a < Dim; ++a) p[a] = Scalar(u(rng));
      CellGrid<Dim, Scalar> grid(dom, dom.min, dom.max, k.support());
      grid.build(x);
      PairTable<Dim, Scalar> t;
      builder.build(grid, k, std::span<const Vec<Dim, Scalar>>(x), std::span<const Vec<Dim, Scalar>>(x), true, false, t);
      compare<Dim, Scalar>(t.list, brute_force(dom, x, x, true, k.support()), true, what + " unsorted");
      same_values(t, reference(grid, x, x, true), what + " unsorted");
      // Sources in cell order: rows come out ascending without the sort.
      const VecList<Dim, Scalar> xs = in_cell_order(grid, x);
      builder.build(grid, k, std::span<const Vec<Dim, Scalar>>(xs), std::span<const Vec<Dim, Scalar>>(xs), true, true, t);
      compare<Dim, Scalar>(t.list, brute_force(dom, xs, xs, true, k.support()), true, what + " cell order");
      same_values(t, reference(grid, xs, xs, true), what + " cell order");
      // Another source set (walls in cell order), targets unsorted.
      VecList<Dim, Scalar> xb(static_cast<std::size_t>(n / 2));
      for (auto& p : xb)
        for (int a = 0; a < Dim; ++a) p[a] = Scalar(u(rng));
      CellGrid<Dim, Scalar> wgrid(dom, dom.min, dom.max, k.support());
      const VecList<Dim, Scalar> xbs = in_cell_order(wgrid, xb);
      builder.build(wgrid, k, std::span<const Vec<Dim, Scalar>>(xbs), std::span<const Vec<Dim, Scalar>>(x), false, true, t);
      compare<Dim, Scalar>(t.list, brute_force(dom, xbs, x, false, k.support()), false, what + " other set");
      same_values(t, reference(wgrid, xbs, x, false), what + " other set");
      // The same particles packed closer (the same count, ~2x the pairs): every block outgrows
      // the region the last build left it, and writes its later rows to its buffer. (On the
      // multi-block set: the small one has too few pairs to outgrow the 64 spare slots.)
      if (n < int(PairBuilder<Dim, Scalar>::block)) continue;
      VecList<Dim, Scalar> xd;
      for (const auto& p : xs) xd.push_back(Scalar(0.8) * p);
      const VecList<Dim, Scalar> xds = in_cell_order(grid, xd);
      builder.build(grid, k, std::span<const Vec<Dim, Scalar>>(xds), std::span<const Vec<Dim, Scalar>>(xds), true, true, t);
      CHECK_MSG(builder.overflowed() > 0 && builder.overflowed() < std::size_t(t.nnz()),
                what << ": denser set: " << builder.overflowed() << " of " << t.nnz() << " pairs overflowed");
      compare<Dim, Scalar>(t.list, brute_force(dom, xds, xds, true, k.support()), true, what + " denser");
      same_values(t, reference(grid, xds, xds, true), what + " denser");
      // Again: now every row fits where the last build left room.
      builder.build(grid, k, std::span<const Vec<Dim, Scalar>>(xds), std::span<const Vec<Dim, Scalar>>(xds), true, true, t);
      CHECK_MSG(builder.overflowed() == 0, what << ": a rebuild of the same set overflowed " << builder.overflowed() << " pairs");
      compare<Dim, Scalar>(t.list, brute_force(dom, xds, xds, true, k.support()), true, what + " denser again");
      same_values(t, reference(grid, xds, xds, true), what + " denser again");
    }
  }
}

}  // namespace

TEST_CASE("cached pair kernels match the kernel of the min-image distance") {
  const ThreadScope one(1);
  check_pair_kernels<2, float, CubicSpline<2, float>>();
  check_pair_kernels<2, double, CubicSpline<2, double>>();
  check_pair_kernels<3, float, WendlandC2<3, float>>();
  check_pair_kernels<3, double, WendlandC2<3, double>>();
  check_pair_kernels<2, double, WendlandC2<2, double>>();
  check_pair_kernels<3, double, CubicSpline<3, double>>();
}

TEST_CASE("PairBuilder matches brute force and the three-pass builder") {
  const ThreadScope one(1);
  check_pair_builder<2, float, CubicSpline<2, float>>();
  check_pair_builder<3, double, CubicSpline<3, double>>();
  if (optimised) {  // the slowest case under the sanitizers: two of four combinations there
    check_pair_builder<2, double, WendlandC2<2, double>>();
    check_pair_builder<3, float, WendlandC2<3, float>>();
  }
}
