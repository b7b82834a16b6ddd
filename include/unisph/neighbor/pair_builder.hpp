#pragma once
/// Single-pass construction of a PairTable (neighbour list + cached W_ij and grad W_ij).
///
/// build_neighbor_list + compute_pair_kernels make three sweeps (count, fill, kernels) and
/// sort every row. This builder makes one: fixed blocks of target particles append their rows
/// to per-block buffers that persist between calls, and a copy pass packs them into CSR.
/// When the targets are the sources in cell order (ParticleSet::reorder with the grid's order()
/// just before the grid was built), visiting the neighbour cells in ascending Morton rank
/// yields ascending j without a sort; otherwise rows are sorted. The block layout does not
/// depend on the thread count, so the table is bitwise identical for any number of threads.
#include <algorithm>
#include <numeric>
#include <span>
#include <vector>

#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_list.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

template <int Dim, class Scalar>
class PairBuilder {
 public:
  using VecT = Vec<Dim, Scalar>;
  static constexpr Index block = 512;

  /// Fills `t` with the pairs |x_i - x_j| < support between targets i and sources j (grid over
  /// the sources), self pairs excluded when `same_set`. `sorted_sources`: the sources are in
  /// the grid's cell order, so rows come out ascending without sorting.
  template <class Kernel>
  void build(const CellGrid<Dim, Scalar>& grid, const Kernel& kernel, std::span<const VecT> sources,
             std::span<const VecT> targets, bool same_set, bool sorted_sources, PairTable<Dim, Scalar>& t) {
    const Index n = static_cast<Index>(targets.size());
    const Index nblocks = (n + block - 1) / block;
    if (static_cast<Index>(blocks_.size()) < nblocks) blocks_.resize(static_cast<std::size_t>(nblocks));
    t.list.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
    const Scalar r2max = grid.support() * grid.support();
    const auto& dom = grid.domain();
    const bool periodic = dom.any_periodic();

    parallel_for(nblocks, [&](Index bk) {
      Buffer& buf = blocks_[static_cast<std::size_t>(bk)];
      buf.clear();
      const Index end = std::min(n, (bk + 1) * block);
      typename CellGrid<Dim, Scalar>::Coord last{};
      typename CellGrid<Dim, Scalar>::Stencil stencil;
      bool have = false;
      for (Index i = bk * block; i < end; ++i) {
        const VecT xi = targets[static_cast<std::size_t>(i)];
        const std::size_t row_begin = buf.j.size();
        const auto c = grid.coord(xi);
        if (!have || c != last) {  // particles in cell order share their stencil
          grid.neighbor_cells(c, stencil);
          last = c;
          have = true;
        }
        const VecT* src = sources.data();
        grid.for_each_in_cells(stencil, c, xi, grid.support(), [&](Index j) {
          VecT d;
          if (periodic) d = dom.delta(xi, src[j]);
          else
            for (int a = 0; a < Dim; ++a) d[a] = xi[a] - src[j][a];
          Scalar r2 = d[0] * d[0];
          for (int a = 1; a < Dim; ++a) r2 += d[a] * d[a];
          if (!(r2 < r2max) || (same_set && j == i)) return;
          const Scalar r = std::sqrt(r2);
          buf.j.push_back(j);
          buf.w.push_back(kernel.w(r));
          buf.g.push_back(d * kernel.dw_over_r(r));
        });
        const std::size_t row_end = buf.j.size();
        if (!sorted_sources) buf.sort_row(row_begin, row_end);
        t.list.offsets[static_cast<std::size_t>(i) + 1] = static_cast<Index>(row_end - row_begin);
      }
    });
    for (Index i = 0; i < n; ++i) t.list.offsets[static_cast<std::size_t>(i) + 1] += t.list.offsets[static_cast<std::size_t>(i)];
    const auto nnz = static_cast<std::size_t>(t.list.offsets.back());
    t.list.indices.resize(nnz);
    t.w.resize(nnz);
    t.grad_w.resize(nnz);
    parallel_for(nblocks, [&](Index bk) {
      const Buffer& buf = blocks_[static_cast<std::size_t>(bk)];
      const auto at = static_cast<std::size_t>(t.list.offsets[static_cast<std::size_t>(bk * block)]);
      std::copy(buf.j.begin(), buf.j.end(), t.list.indices.begin() + static_cast<std::ptrdiff_t>(at));
      std::copy(buf.w.begin(), buf.w.end(), t.w.begin() + static_cast<std::ptrdiff_t>(at));
      std::copy(buf.g.begin(), buf.g.end(), t.grad_w.begin() + static_cast<std::ptrdiff_t>(at));
    });
  }

  std::size_t bytes() const {
    std::size_t b = 0;
    for (const auto& buf : blocks_) b += buf.j.capacity() * sizeof(Index) + buf.w.capacity() * sizeof(Scalar) + buf.g.capacity() * sizeof(VecT);
    return b;
  }

 private:
  struct Buffer {
    std::vector<Index> j;
    std::vector<Scalar> w;
    std::vector<VecT> g;
    void clear() {
      j.clear();
      w.clear();
      g.clear();
    }
    /// Insertion sort of one row by j (rows are short, and nearly sorted between reorders).
    void sort_row(std::size_t b, std::size_t e) {
      for (std::size_t k = b + 1; k < e; ++k) {
        const Index jk = j[k];
        const Scalar wk = w[k];
        const VecT gk = g[k];
        std::size_t m = k;
        while (m > b && j[m - 1] > jk) {
          j[m] = j[m - 1];
          w[m] = w[m - 1];
          g[m] = g[m - 1];
          --m;
        }
        j[m] = jk;
        w[m] = wk;
        g[m] = gk;
      }
    }
  };
  std::vector<Buffer> blocks_;
};

}  // namespace unisph
