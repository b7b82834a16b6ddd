// CellGrid::adopt_order (the solver's Morton reorder without a second grid build) leaves the
// grid exactly as build() on the permuted positions would: identity order and the same
// particles in every cell's stencil, for a non-periodic and a periodic domain, in 2D and 3D.
// CellGrid::mark_empty_stencils marks exactly the cells whose stencil holds nothing, and
// PairBuilder gives the same table with and without the marks.
#include <random>
#include <stdexcept>
#include <vector>

#include "../support/check.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/pair_builder.hpp"

using namespace unisph;

namespace {

template <int Dim>
void check_adopt(bool periodic) {
  using V = Vec<Dim, double>;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  Domain<Dim, double> dom;
  if (periodic) dom.periodic[0] = true;
  std::vector<V> x(3000);
  for (auto& p : x)
    for (int a = 0; a < Dim; ++a) p[a] = u(rng);
  CellGrid<Dim, double> adopted(dom, dom.min, dom.max, 0.07), rebuilt(dom, dom.min, dom.max, 0.07);
  adopted.build(x);
  std::vector<V> xs;
  for (Index i : adopted.order()) xs.push_back(x[static_cast<std::size_t>(i)]);
  const std::vector<Index> order(adopted.order().begin(), adopted.order().end());
  adopted.adopt_order(order);
  bool refused = false;
  try {
    adopted.adopt_order(std::vector<Index>(order.rbegin(), order.rend()));
  } catch (const std::logic_error&) {
    refused = true;
  }
  CHECK_MSG(refused, "adopt_order accepted a permutation other than order()");
  rebuilt.build(xs);
  bool identity = true;
  for (std::size_t k = 0; k < xs.size(); ++k) identity = identity && adopted.order()[k] == static_cast<Index>(k);
  CHECK_MSG(identity, Dim << "D: adopt_order does not leave the identity order");
  bool same = true;
  for (const auto& p : xs) {
    std::vector<Index> a, b;
    adopted.for_each_candidate(adopted.coord(p), [&](Index j) { a.push_back(j); });
    rebuilt.for_each_candidate(rebuilt.coord(p), [&](Index j) { b.push_back(j); });
    same = same && a == b && !a.empty();
  }
  CHECK_MSG(same, Dim << "D" << (periodic ? " periodic" : "") << ": candidates differ from a rebuilt grid");
}

/// Samples on the faces of the unit box only (a wall-like shell); targets everywhere inside.
template <int Dim>
void check_empty_stencils(bool periodic) {
  using V = Vec<Dim, double>;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  Domain<Dim, double> dom;
  if (periodic) dom.periodic[0] = true;
  const double support = 0.05;
  std::vector<V> shell, targets(4000);
  for (int k = 0; k < 3000; ++k) {
    V p;
    for (int a = 0; a < Dim; ++a) p[a] = u(rng);
    p[k % Dim] = (k / Dim) % 2 ? 0.999 : 0.001;  // on a face
    shell.push_back(p);
  }
  for (auto& p : targets)
    for (int a = 0; a < Dim; ++a) p[a] = u(rng);
  CellGrid<Dim, double> grid(dom, dom.min, dom.max, support);
  grid.build(shell);
  const CubicSpline<Dim, double> kernel(support / 2);
  PairTable<Dim, double> plain, marked;
  PairBuilder<Dim, double> builder;
  builder.build(grid, kernel, std::span<const V>(shell), std::span<const V>(targets), false, false, plain);
  CHECK(!grid.stencil_empty(grid.coord(targets[0])));  // no marks yet: "look"
  // Which stencils hold a sample, looked up before the marks (the lookups consult them after).
  std::vector<bool> any(targets.size(), false);
  for (std::size_t t = 0; t < targets.size(); ++t)
    grid.for_each_candidate(grid.coord(targets[t]), [&](Index) { any[t] = true; });
  grid.mark_empty_stencils();
  bool exact = true;
  Index empty = 0;
  for (std::size_t t = 0; t < targets.size(); ++t) {
    exact = exact && grid.stencil_empty(grid.coord(targets[t])) == !any[t];
    empty += any[t] ? 0 : 1;
  }
  CHECK_MSG(exact, Dim << "D: a stencil mark disagrees with the cell contents");
  CHECK_MSG(empty > 1000, Dim << "D: only " << empty << " targets far from the shell");
  builder.build(grid, kernel, std::span<const V>(shell), std::span<const V>(targets), false, false, marked);
  const auto a = packed(plain), b = packed(marked);
  CHECK_MSG(a.list.offsets == b.list.offsets && a.list.indices == b.list.indices && a.w == b.w,
            Dim << "D: the marks changed the pair table");
  grid.build(targets);  // a new build drops the marks
  bool cleared = true;
  for (const auto& p : targets) cleared = cleared && !grid.stencil_empty(grid.coord(p));
  CHECK_MSG(cleared, Dim << "D: marks survived a build()");
}

}  // namespace

TEST_CASE("mark_empty_stencils marks exactly the empty stencils") {
  check_empty_stencils<2>(false);
  check_empty_stencils<3>(false);
  check_empty_stencils<3>(true);
}

TEST_CASE("adopt_order equals a rebuild on the permuted positions") {
  check_adopt<2>(false);
  check_adopt<3>(false);
  check_adopt<2>(true);
  check_adopt<3>(true);
}
