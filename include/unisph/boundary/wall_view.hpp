#pragma once
/// What the SPH operators read of the walls: the fluid-boundary pair table with the boundary
/// samples' Psi_b = rho0 V_b and prescribed velocities. Owned by boundary/walls.hpp.
#include <span>

#include "unisph/neighbor/neighbor_list.hpp"

namespace unisph {

template <int Dim, class Scalar>
struct BoundaryView {
  const PairTable<Dim, Scalar>* pairs = nullptr;  ///< rows: fluid particles; indices: samples
  std::span<const Scalar> psi;                    ///< Psi_b = rho0 V_b (Akinci et al. 2012)
  std::span<const Vec<Dim, Scalar>> v;            ///< prescribed wall velocity (may be empty: at rest)
  bool present() const { return pairs != nullptr && pairs->nnz() > 0; }
};

}  // namespace unisph
