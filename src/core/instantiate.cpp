// Explicit instantiations of the templated core for Dim 2/3 x float/double (and both kernels
// for the solver), so that users and the CLI link them instead of compiling them again.
#include "unisph/instantiations.hpp"

namespace unisph {

template class CellGrid<2, float>;
template class CellGrid<2, double>;
template class CellGrid<3, float>;
template class CellGrid<3, double>;
template class ParticleSet<2, float>;
template class ParticleSet<2, double>;
template class ParticleSet<3, float>;
template class ParticleSet<3, double>;

#define UNISPH_INSTANTIATE_SOLVER(D, S)                         \
  template class IncompressibleSolver<D, S, CubicSpline<D, S>>; \
  template class IncompressibleSolver<D, S, WendlandC2<D, S>>;
UNISPH_INSTANTIATE_SOLVER(2, float)
UNISPH_INSTANTIATE_SOLVER(2, double)
UNISPH_INSTANTIATE_SOLVER(3, float)
UNISPH_INSTANTIATE_SOLVER(3, double)
#undef UNISPH_INSTANTIATE_SOLVER

}  // namespace unisph
