#pragma once
/// Builds CSR neighbour lists from a cell grid, without locks, in count / scan / fill passes
/// (design.md, "Neighbour search"), and caches the kernel value and gradient of every pair.
#include <algorithm>
#include <span>
#include <vector>

#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_list.hpp"
#include "unisph/neighbor/select_avx512.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

/// Neighbours of each target position among the sources bucketed in `grid` (built over
/// `sources`): pairs with |x_i - x_j| < support, minimum image on periodic axes, rows ascending.
/// With `same_set`, targets and sources are one set and the self pair is excluded.
template <int Dim, class Scalar>
void build_neighbor_list(const CellGrid<Dim, Scalar>& grid, std::span<const Vec<Dim, Scalar>> sources,
                         std::span<const Vec<Dim, Scalar>> targets, bool same_set, NeighborList& out) {
  const Index n = static_cast<Index>(targets.size());
  const Scalar r2max = grid.support() * grid.support();
  const auto& dom = grid.domain();
  const bool periodic = dom.any_periodic();
  auto visit = [&](Index i, auto&& emit) {
    const auto& xi = targets[static_cast<std::size_t>(i)];
    grid.for_each_candidate(grid.coord(xi), [&](Index j) {
      if (same_set && j == i) return;
      const auto& xj = sources[static_cast<std::size_t>(j)];
      const Scalar r2 = detail::squared_norm_unfused(periodic ? dom.delta(xi, xj) : Vec<Dim, Scalar>(xi - xj));
      if (r2 < r2max) emit(j);
    });
  };
  out.offsets.resize(static_cast<std::size_t>(n) + 1);
  out.offsets[0] = 0;
  out.ends.clear();  // packed
  out.pairs = 0;
  parallel_for(n, [&](Index i) {
    Index count = 0;
    visit(i, [&](Index) { ++count; });
    out.offsets[static_cast<std::size_t>(i) + 1] = count;
  });
  for (Index i = 0; i < n; ++i) out.offsets[static_cast<std::size_t>(i) + 1] += out.offsets[static_cast<std::size_t>(i)];
  out.indices.resize(static_cast<std::size_t>(out.offsets.back()));
  parallel_for(n, [&](Index i) {
    Index* row = out.indices.data() + out.offsets[static_cast<std::size_t>(i)];
    Index k = 0;
    visit(i, [&](Index j) { row[k++] = j; });
    std::sort(row, row + k);
  });
}

/// Fills the cached W_ij and grad W_ij of a list (x_ij = x_i - x_j, minimum image).
template <int Dim, class Scalar, class Kernel>
void compute_pair_kernels(const Kernel& kernel, const Domain<Dim, Scalar>& dom, std::span<const Vec<Dim, Scalar>> sources,
                          std::span<const Vec<Dim, Scalar>> targets, PairTable<Dim, Scalar>& t) {
  const Index n = t.list.rows();
  t.w.resize(t.list.indices.size());
  t.grad_w.resize(t.list.indices.size());
  const bool periodic = dom.any_periodic();
  parallel_for(n, [&](Index i) {
    const auto& xi = targets[static_cast<std::size_t>(i)];
    for (Index k = t.list.begin(i); k < t.list.end(i); ++k) {
      const auto& xj = sources[static_cast<std::size_t>(t.list.indices[static_cast<std::size_t>(k)])];
      const Vec<Dim, Scalar> d = periodic ? dom.delta(xi, xj) : Vec<Dim, Scalar>(xi - xj);
      const Scalar r = d.norm();
      t.w[static_cast<std::size_t>(k)] = kernel.w(r);
      t.grad_w[static_cast<std::size_t>(k)] = kernel.grad_w(d, r);
    }
  });
}

}  // namespace unisph
