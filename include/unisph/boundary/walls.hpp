#pragma once
/// The wall model's one owner: the static boundary samples in cell order, their grid, the
/// fluid-wall pair table, Psi_b = rho0 V_b and whether any wall moves (no-slip and the density
/// rate read the sample velocities then). The operators' wall terms are in wall_terms.hpp.
#include <span>
#include <vector>

#include "unisph/boundary/wall_terms.hpp"
#include "unisph/core/particle_set.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/pair_builder.hpp"

namespace unisph {

template <int Dim, class Scalar>
class Walls {
 public:
  using VecT = Vec<Dim, Scalar>;

  /// Puts the samples of `boundary` in cell order of `grid` (a copy of the fluid's grid
  /// geometry) once: wall rows then need no sort.
  Walls(ParticleSet<Dim, Scalar>& boundary, FieldHandle<Scalar> volume, Scalar rho0, bool moving,
        const CellGrid<Dim, Scalar>& grid)
      : grid_(grid), present_(boundary.size() > 0), moving_(moving) {
    if (!present_) return;
    grid_.build(boundary.x(), boundary.id());
    const std::vector<Index> order(grid_.order().begin(), grid_.order().end());
    boundary.reorder(order);
    grid_.adopt_order(order);  // the grid of the reordered samples, without a second build
    grid_.mark_empty_stencils();  // most fluid particles are far from every wall
    psi_ = wall_psi<Scalar>(rho0, boundary[volume]);
  }

  bool present() const { return present_; }

  /// The fluid-wall pairs of the fluid positions `x` (rows: fluid particles).
  template <class Kernel>
  void build_pairs(const Kernel& kernel, const ParticleSet<Dim, Scalar>& boundary, std::span<const VecT> x) {
    if (present_) builder_.build(grid_, kernel, std::span<const VecT>(boundary.x()), x, false, true, pairs_);
  }

  /// What the operators read; empty (present() false) without walls.
  BoundaryView<Dim, Scalar> view(const ParticleSet<Dim, Scalar>& boundary) const {
    BoundaryView<Dim, Scalar> w;
    if (!present_) return w;
    w.pairs = &pairs_;
    w.psi = psi_;
    if (moving_) w.v = boundary.v();
    return w;
  }

  const PairTable<Dim, Scalar>& pairs() const { return pairs_; }
  std::size_t bytes() const { return pairs_.bytes() + grid_.bytes() + psi_.capacity() * sizeof(Scalar); }

 private:
  CellGrid<Dim, Scalar> grid_;
  PairBuilder<Dim, Scalar> builder_;
  PairTable<Dim, Scalar> pairs_;
  std::vector<Scalar> psi_;
  bool present_ = false, moving_ = false;
};

}  // namespace unisph
