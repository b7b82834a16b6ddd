#pragma once
/// Compressed sparse row neighbour lists: row i holds the neighbours j of particle i in
/// ascending order, and (optionally) the kernel value and gradient of each pair.
#include <span>
#include <vector>

#include "unisph/core/types.hpp"

namespace unisph {

struct NeighborList {
  std::vector<Index> offsets{0};  ///< size n + 1
  std::vector<Index> indices;     ///< size nnz; row i is indices[offsets[i] .. offsets[i+1])

  Index rows() const { return static_cast<Index>(offsets.size()) - 1; }
  Index nnz() const { return offsets.back(); }
  std::span<const Index> row(Index i) const {
    return {indices.data() + offsets[static_cast<std::size_t>(i)],
            static_cast<std::size_t>(offsets[static_cast<std::size_t>(i) + 1] - offsets[static_cast<std::size_t>(i)])};
  }
  Index begin(Index i) const { return offsets[static_cast<std::size_t>(i)]; }
  Index end(Index i) const { return offsets[static_cast<std::size_t>(i) + 1]; }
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
    return list.offsets.capacity() * sizeof(Index) + list.indices.capacity() * sizeof(Index) +
           w.capacity() * sizeof(Scalar) + grad_w.capacity() * sizeof(Vec<Dim, Scalar>);
  }
};

}  // namespace unisph
