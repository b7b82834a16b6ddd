#pragma once
/// What the SPH operators read of the walls: the fluid-boundary pair table with the boundary
/// samples' Psi_b = rho0 V_b and prescribed velocities, and, for the extrapolated wall pressure
/// and wall velocity (boundary/wall_pressure.hpp), the same pairs by sample and per-sample
/// scratch. Owned by boundary/walls.hpp.
#include <span>
#include <vector>

#include "unisph/neighbor/neighbor_list.hpp"

namespace unisph {

/// The fluid-wall pairs grouped by wall sample (the transpose of the pair table): the pairs of
/// sample b are [begin[b], begin[b+1]) with their fluid particle and their kernel value;
/// inv_wsum[b] = 1 / sum_f W_bf (0 without fluid neighbours).
template <class Scalar>
struct SampleRows {
  std::vector<Index> begin, fluid;
  std::vector<Scalar> w;  ///< W_bf of each entry, in sample order (read without the pair table's indirection)
  std::vector<Scalar> inv_wsum;
  std::vector<Index> wet;  ///< the samples with at least one fluid neighbour, ascending
  std::size_t bytes() const {
    return (begin.capacity() + fluid.capacity() + wet.capacity()) * sizeof(Index) +
           (w.capacity() + inv_wsum.capacity()) * sizeof(Scalar);
  }
};

template <int Dim, class Scalar>
struct BoundaryView {
  const PairTable<Dim, Scalar>* pairs = nullptr;  ///< rows: fluid particles; indices: samples
  std::span<const Scalar> psi;                    ///< Psi_b = rho0 V_b (Akinci et al. 2012)
  std::span<const Vec<Dim, Scalar>> v;            ///< prescribed wall velocity (may be empty: at rest)
  /// The pairs by sample (null: the mirror model with the sample velocity needs none).
  const SampleRows<Scalar>* rows = nullptr;
  /// Extrapolated wall model only (empty otherwise): per-sample scratch for the pressure of the
  /// current solve iterate and the hydrostatic part, and the no-slip velocity v_b.
  std::span<Scalar> p, p_g;
  std::span<Vec<Dim, Scalar>> v_noslip;
  bool present() const { return pairs != nullptr && pairs->nnz() > 0; }
  bool extrapolated_pressure() const { return present() && !p.empty(); }
  bool extrapolated_velocity() const { return present() && !v_noslip.empty(); }
};

}  // namespace unisph
