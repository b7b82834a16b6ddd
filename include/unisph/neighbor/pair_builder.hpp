#pragma once
/// Single-pass construction of a PairTable (neighbour list + cached W_ij and grad W_ij).
///
/// build_neighbor_list + compute_pair_kernels make three sweeps (count, fill, kernels) and
/// sort every row. This builder makes one: fixed blocks of target particles append their rows
/// to per-block buffers that persist between calls, and a copy pass packs them into CSR.
///
/// Targets that share a cell (consecutive targets in cell order) share one candidate set: the
/// positions of every source in the 3^Dim cells around it, gathered once into per-axis arrays.
/// Each target then tests all candidates in a branch-free loop the compiler vectorises, keeps
/// the indices that pass (|x_i - x_j| < support, stable compaction) and evaluates the kernel
/// for those only (3D float without periodic axes: the AVX-512 selection of select_avx512.hpp
/// where the CPU has it). Testing every candidate this way is cheaper than culling cells per
/// particle.
/// When the sources are in cell order (ParticleSet::reorder with the grid's order() just before
/// the grid was built), the candidates come in ascending j, so rows need no sort; otherwise rows
/// are sorted. The block layout does not depend on the thread count, so the table is bitwise
/// identical for any number of threads.
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_list.hpp"
#include "unisph/neighbor/select_avx512.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

template <int Dim, class Scalar>
class PairBuilder {
 public:
  using VecT = Vec<Dim, Scalar>;
  static constexpr Index block = 512;
  static_assert(std::endian::native == std::endian::little, "the candidate flags are read as little-endian words");

  /// Fills `t` with the pairs |x_i - x_j| < support between targets i and sources j (grid over
  /// the sources), self pairs excluded when `same_set`. `sorted_sources`: the sources are in
  /// the grid's cell order, so rows come out ascending without sorting.
  template <class Kernel>
  void build(const CellGrid<Dim, Scalar>& grid, const Kernel& kernel, std::span<const VecT> sources,
             std::span<const VecT> targets, bool same_set, bool sorted_sources, PairTable<Dim, Scalar>& t) {
    if (grid.domain().any_periodic()) build_impl<true>(grid, kernel, sources, targets, same_set, sorted_sources, t);
    else build_impl<false>(grid, kernel, sources, targets, same_set, sorted_sources, t);
  }

  /// Select candidates with AVX-512 where the CPU has it (3D float scenes without periodic
  /// axes); false forces the portable loops (the tests compare both).
  bool simd = true;

  std::size_t bytes() const {
    std::size_t b = 0;
    for (const auto& buf : blocks_) b += buf.bytes();
    return b;
  }

 private:
  struct Buffer {
    // The rows of this block.
    std::vector<Index> j;
    std::vector<Scalar> w;
    std::vector<VecT> g;
    std::size_t size = 0;
    // The candidate set of the current cell and the per-target scratch.
    std::array<std::vector<Scalar>, Dim> cx;
    std::vector<Index> cj;
    std::vector<Scalar> r2;
    std::vector<Index> keep;
    std::vector<unsigned char> flag;
    std::vector<Scalar> r2s, f;  // survivors' r^2 and dW/dr / r

    void reserve_rows(std::size_t more) {
      if (size + more <= j.size()) return;
      const std::size_t cap = std::max<std::size_t>(2 * j.size(), size + more);
      j.resize(cap);
      w.resize(cap);
      g.resize(cap);
    }
    void reserve_candidates(std::size_t n) {
      if (n <= cj.size()) return;
      const std::size_t cap = std::max<std::size_t>(2 * cj.size(), n);
      for (auto& c : cx) c.resize(cap);
      cj.resize(cap);
      r2.resize(cap + 16);  // the AVX-512 selection writes whole vectors of 16
      keep.resize(cap + 16);
      flag.resize(cap + 8);
      r2s.resize(cap);
      f.resize(cap);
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
    std::size_t bytes() const {
      std::size_t b = j.capacity() * sizeof(Index) + w.capacity() * sizeof(Scalar) + g.capacity() * sizeof(VecT);
      for (const auto& c : cx) b += c.capacity() * sizeof(Scalar);
      return b + (cj.capacity() + keep.capacity()) * sizeof(Index) + (r2.capacity() + r2s.capacity() + f.capacity()) * sizeof(Scalar) +
             flag.capacity();
    }
  };

  /// x_i - x_j on one axis with the minimum image of Domain::delta (len = 0: not periodic).
  static Scalar wrap_axis(Scalar d, Scalar len, Scalar half) {
    if (len > 0) return d > half ? d - len : (d < -half ? d + len : d);
    return d;
  }

  /// Portable selection: r2[k] for every candidate, and the indices k with r2[k] < lim and
  /// cj[k] != self (ascending) in buf.keep; returns how many.
  template <bool Periodic>
  UNISPH_NO_FP_CONTRACT static Index select_portable(const VecT& xi, const Scalar* const* cxs, const Index* cj, Index nc, Scalar lim, Index self,
                               const std::array<Scalar, Dim>& len, const std::array<Scalar, Dim>& half, Buffer& buf) {
    Scalar* r2 = buf.r2.data();
    // (Periodic: build() takes this path only when some axis is periodic.)
    for (Index k = 0; k < nc; ++k) {
      Scalar s = 0;
      for (int a = 0; a < Dim; ++a) {
        Scalar d = xi[a] - cxs[a][k];
        if constexpr (Periodic) d = wrap_axis(d, len[a], half[a]);
        s += d * d;
      }
      r2[k] = s;
    }
    // Inside-support flags, one byte per candidate (padded to whole words with zeros),
    // then the set bytes word by word: most words are empty, far cells fail as a whole.
    unsigned char* flag = buf.flag.data();
    for (Index k = 0; k < nc; ++k) flag[k] = r2[k] < lim;
    const Index nwords = (nc + 7) / 8;
    for (Index k = nc; k < 8 * nwords; ++k) flag[k] = 0;
    Index* keep = buf.keep.data();
    Index nk = 0;
    for (Index wd = 0; wd < nwords; ++wd) {
      std::uint64_t bits;
      std::memcpy(&bits, flag + 8 * wd, 8);
      while (bits) {
        const Index k = 8 * wd + static_cast<Index>(std::countr_zero(bits) >> 3);
        bits &= bits - 1;
        if (cj[k] == self) continue;
        keep[nk++] = k;
      }
    }
    return nk;
  }

  template <bool Periodic, class Kernel>
  void build_impl(const CellGrid<Dim, Scalar>& grid, const Kernel& kernel, std::span<const VecT> sources,
                  std::span<const VecT> targets, bool same_set, bool sorted_sources, PairTable<Dim, Scalar>& t) {
    const Index n = static_cast<Index>(targets.size());
    const Index nblocks = (n + block - 1) / block;
    if (static_cast<Index>(blocks_.size()) < nblocks) blocks_.resize(static_cast<std::size_t>(nblocks));
    t.list.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
    const Scalar r2max = grid.support() * grid.support();
    const auto& dom = grid.domain();
    // Minimum image per axis, as Domain::delta: len = 0 marks a non-periodic axis.
    std::array<Scalar, Dim> len{}, half{};
    if constexpr (Periodic)
      for (int a = 0; a < Dim; ++a)
        if (dom.periodic[a]) {
          len[a] = dom.max[a] - dom.min[a];
          half[a] = Scalar(0.5) * len[a];
        }
    const VecT* src = sources.data();
    [[maybe_unused]] const bool use_avx512 = simd && detail::cpu_has_avx512();

    // Blocks differ in cost (dense and sparse regions): hand them out dynamically. Each block
    // writes only its own buffer, so the table does not depend on the schedule.
    parallel_for_dynamic(nblocks, [&](Index bk) {
      Buffer& buf = blocks_[static_cast<std::size_t>(bk)];
      buf.size = 0;
      const Index end = std::min(n, (bk + 1) * block);
      typename CellGrid<Dim, Scalar>::Coord last{};
      typename CellGrid<Dim, Scalar>::Stencil stencil;
      bool have = false;
      Index nc = 0;
      for (Index i = bk * block; i < end; ++i) {
        const VecT xi = targets[static_cast<std::size_t>(i)];
        const auto c = grid.coord(xi);
        if (!have || c != last) {  // targets in cell order share their candidates
          grid.neighbor_cells(c, stencil);  // empty at once where the grid marked it so
          last = c;
          have = true;
          nc = 0;
          grid.for_each_cell_range(stencil, [&](const Index* p, const Index* e) {
            buf.reserve_candidates(static_cast<std::size_t>(nc + (e - p)));
            for (; p != e; ++p, ++nc) {
              const VecT& xj = src[*p];
              for (int a = 0; a < Dim; ++a) buf.cx[static_cast<std::size_t>(a)][static_cast<std::size_t>(nc)] = xj[a];
              buf.cj[static_cast<std::size_t>(nc)] = *p;
            }
          });
        }
        const std::size_t row_begin = buf.size;
        if (nc > 0) {
          // Squared distances to every candidate and the ones inside the support (same arithmetic
          // as Domain::delta and the reference builders: d = x_i - x_j per axis, minimum image).
          Scalar* r2 = buf.r2.data();
          Index* keep = buf.keep.data();
          const Index* cj = buf.cj.data();
          const Scalar* cxs[Dim];
          for (int a = 0; a < Dim; ++a) cxs[a] = buf.cx[static_cast<std::size_t>(a)].data();
          Index nk = -1;
#if UNISPH_HAVE_AVX512_SELECT
          if constexpr (Dim == 3 && std::is_same_v<Scalar, float> && !Periodic)
            if (use_avx512)
              nk = detail::select_within_avx512(cxs[0], cxs[1], cxs[2], cj, nc, xi[0], xi[1], xi[2], r2max,
                                                same_set ? i : Index(-1), r2, keep);
#endif
          if (nk < 0) nk = select_portable<Periodic>(xi, cxs, cj, nc, r2max, same_set ? i : Index(-1), len, half, buf);
          buf.reserve_rows(static_cast<std::size_t>(nk));
          Index* out_j = buf.j.data() + buf.size;
          Scalar* out_w = buf.w.data() + buf.size;
          VecT* out_g = buf.g.data() + buf.size;
          // Gather the survivors, then evaluate the kernel in a loop of its own (vectorisable:
          // no indirection), then scale the offsets by dW/dr / r.
          Scalar* rr = buf.r2s.data();
          Scalar* f = buf.f.data();
          for (Index m = 0; m < nk; ++m) {
            const Index k = keep[m];
            out_j[m] = cj[k];
            rr[m] = r2[k];
          }
          kernel.evaluate(rr, out_w, f, nk);
          for (Index m = 0; m < nk; ++m) {
            const Index k = keep[m];
            VecT d;
            for (int a = 0; a < Dim; ++a) {
              d[a] = xi[a] - cxs[a][k];
              if constexpr (Periodic) d[a] = wrap_axis(d[a], len[a], half[a]);
            }
            out_g[m] = d * f[m];
          }
          buf.size += static_cast<std::size_t>(nk);
          if (!sorted_sources) buf.sort_row(row_begin, buf.size);
        }
        t.list.offsets[static_cast<std::size_t>(i) + 1] = static_cast<Index>(buf.size - row_begin);
      }
    });
    for (Index i = 0; i < n; ++i) t.list.offsets[static_cast<std::size_t>(i) + 1] += t.list.offsets[static_cast<std::size_t>(i)];
    const auto nnz = static_cast<std::size_t>(t.list.offsets.back());
    t.list.indices.resize(nnz);
    t.w.resize(nnz);
    t.grad_w.resize(nnz);
    parallel_for(nblocks, [&](Index bk) {
      const Buffer& buf = blocks_[static_cast<std::size_t>(bk)];
      const auto at = static_cast<std::ptrdiff_t>(t.list.offsets[static_cast<std::size_t>(bk * block)]);
      const auto sz = static_cast<std::ptrdiff_t>(buf.size);
      std::copy(buf.j.begin(), buf.j.begin() + sz, t.list.indices.begin() + at);
      std::copy(buf.w.begin(), buf.w.begin() + sz, t.w.begin() + at);
      std::copy(buf.g.begin(), buf.g.begin() + sz, t.grad_w.begin() + at);
    });
  }

  std::vector<Buffer> blocks_;
};

}  // namespace unisph
