#pragma once
/// Compressed sparse row neighbour lists: row i holds the neighbours j of particle i in
/// ascending order, and (optionally) the kernel value and gradient of each pair.
#include <span>
#include <vector>

#include "unisph/core/types.hpp"

namespace unisph {

/// Row i is indices[begin(i) .. end(i)). Packed (build_neighbor_list): rows follow each other
/// without gaps and row i ends where row i+1 begins. Blocked (PairBuilder): each block of rows
/// is written where the previous build left room for it, so there can be unused slots between
/// blocks; `ends` then holds the end of every row, and `pairs` how many pairs there are.
struct NeighborList {
  std::vector<Index> offsets{0};  ///< size n + 1; row i begins at offsets[i]
  std::vector<Index> ends;        ///< empty (packed) or size n: row i ends at ends[i]
  std::vector<Index> indices;     ///< the rows' neighbour indices (and unused slots when blocked)
  Index pairs = 0;                ///< the number of pairs when blocked (packed: offsets.back())

  bool packed() const { return ends.empty(); }
  Index rows() const { return static_cast<Index>(offsets.size()) - 1; }
  Index nnz() const { return packed() ? offsets.back() : pairs; }
  Index begin(Index i) const { return offsets[static_cast<std::size_t>(i)]; }
  Index end(Index i) const { return packed() ? offsets[static_cast<std::size_t>(i) + 1] : ends[static_cast<std::size_t>(i)]; }
  std::span<const Index> row(Index i) const {
    return {indices.data() + begin(i), static_cast<std::size_t>(end(i) - begin(i))};
  }
};

/// A neighbour list with the kernel values W_ij and gradients grad W_ij (w.r.t. x_i) of every
/// pair cached, in the same order as the indices. Recomputed whenever positions change.
template <int Dim, class Scalar>
struct PairTable {
  NeighborList list;
  std::vector<Scalar> w;
  std::vector<Vec<Dim, Scalar>> grad_w;

  Index rows() const { return list.rows(); }
  Index nnz() const { return list.nnz(); }
  std::size_t bytes() const {
    return (list.offsets.capacity() + list.ends.capacity() + list.indices.capacity()) * sizeof(Index) +
           w.capacity() * sizeof(Scalar) + grad_w.capacity() * sizeof(Vec<Dim, Scalar>);
  }
};

/// The same rows without gaps (offsets of size n + 1, no ends): for comparing tables built
/// with different layouts, and for callers that want one contiguous pair range.
template <int Dim, class Scalar>
PairTable<Dim, Scalar> packed(const PairTable<Dim, Scalar>& t) {
  PairTable<Dim, Scalar> p;
  const Index n = t.rows();
  p.list.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  p.list.indices.reserve(static_cast<std::size_t>(t.nnz()));
  p.w.reserve(static_cast<std::size_t>(t.nnz()));
  p.grad_w.reserve(static_cast<std::size_t>(t.nnz()));
  for (Index i = 0; i < n; ++i) {
    for (Index k = t.list.begin(i); k < t.list.end(i); ++k) {
      const auto q = static_cast<std::size_t>(k);
      p.list.indices.push_back(t.list.indices[q]);
      if (!t.w.empty()) p.w.push_back(t.w[q]);
      if (!t.grad_w.empty()) p.grad_w.push_back(t.grad_w[q]);
    }
    p.list.offsets[static_cast<std::size_t>(i) + 1] = static_cast<Index>(p.list.indices.size());
  }
  return p;
}

}  // namespace unisph
