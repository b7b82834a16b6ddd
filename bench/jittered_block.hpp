#pragma once
/// The benchmarks' particle block: side^3 lattice points of spacing dx in [0, side dx]^3, each
/// jittered by up to +-0.05 dx (seed 1), put in the Morton cell order of `grid` as the solver's
/// reorder does. On return `grid` is built on the returned positions.
#include <random>
#include <vector>

#include "unisph/neighbor/cell_grid.hpp"

template <class Scalar>
std::vector<unisph::Vec<3, Scalar>> jittered_block(long side, Scalar dx, unisph::CellGrid<3, Scalar>& grid) {
  using V = unisph::Vec<3, Scalar>;
  std::vector<V> x;
  x.reserve(static_cast<std::size_t>(side * side * side));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  for (long k = 0; k < side; ++k)
    for (long j = 0; j < side; ++j)
      for (long i = 0; i < side; ++i)
        x.emplace_back(Scalar((i + 0.5 + jitter(rng)) * double(dx)), Scalar((j + 0.5 + jitter(rng)) * double(dx)),
                       Scalar((k + 0.5 + jitter(rng)) * double(dx)));
  grid.build(x);
  std::vector<V> sorted;
  sorted.reserve(x.size());
  for (unisph::Index i : grid.order()) sorted.push_back(x[static_cast<std::size_t>(i)]);
  grid.build(sorted);
  return sorted;
}
