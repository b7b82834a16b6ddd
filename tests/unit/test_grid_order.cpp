// CellGrid::adopt_order (the solver's Morton reorder without a second grid build) leaves the
// grid exactly as build() on the permuted positions would: identity order and the same
// particles in every cell's stencil, for a non-periodic and a periodic domain, in 2D and 3D.
#include <random>
#include <stdexcept>
#include <vector>

#include "../support/check.hpp"
#include "unisph/neighbor/cell_grid.hpp"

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

}  // namespace

TEST_CASE("adopt_order equals a rebuild on the permuted positions") {
  check_adopt<2>(false);
  check_adopt<3>(false);
  check_adopt<2>(true);
  check_adopt<3>(true);
}
