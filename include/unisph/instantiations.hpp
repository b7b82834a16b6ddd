#pragma once
/// Declares the explicit instantiations that libunisph provides (src/core/instantiate.cpp),
/// so including code does not instantiate them again.
#include "unisph/unisph.hpp"

namespace unisph {

extern template class CellGrid<2, float>;
extern template class CellGrid<2, double>;
extern template class CellGrid<3, float>;
extern template class CellGrid<3, double>;
extern template class ParticleSet<2, float>;
extern template class ParticleSet<2, double>;
extern template class ParticleSet<3, float>;
extern template class ParticleSet<3, double>;
extern template class IncompressibleSolver<2, float, CubicSpline<2, float>>;
extern template class IncompressibleSolver<2, float, WendlandC2<2, float>>;
extern template class IncompressibleSolver<2, double, CubicSpline<2, double>>;
extern template class IncompressibleSolver<2, double, WendlandC2<2, double>>;
extern template class IncompressibleSolver<3, float, CubicSpline<3, float>>;
extern template class IncompressibleSolver<3, float, WendlandC2<3, float>>;
extern template class IncompressibleSolver<3, double, CubicSpline<3, double>>;
extern template class IncompressibleSolver<3, double, WendlandC2<3, double>>;

}  // namespace unisph
