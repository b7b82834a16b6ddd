#pragma once
// Reference helpers of the neighbour-search tests (test_neighbor_search, test_pair_tables,
// test_pair_builder_simd): brute-force rows with their own minimum-image code, structural
// comparison of CSR lists, test domains and labels, sanitizer-scaled set sizes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../support/check.hpp"
#include "unisph/core/domain.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_list.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph::test {

template <int Dim, class Scalar>
using VecList = std::vector<Vec<Dim, Scalar>>;

/// Set sizes: as given in optimised builds; a quarter in unoptimised (asan/debug) ones, where
/// Eigen at -O0 under the sanitizers is ~100x slower. The same code paths run either way.
#ifdef NDEBUG
inline constexpr bool optimised = true;
constexpr int scaled(int n) { return n; }
#else
inline constexpr bool optimised = false;
constexpr int scaled(int n) { return std::max(1, n / 4); }
#endif
/// A support radius scaled with the set size so that the neighbours per particle stay the same.
template <int Dim, class Scalar>
Scalar scaled_support(double s) {
  return Scalar(s * std::pow(double(scaled(1000)) / 1000.0, -1.0 / Dim));
}

/// Sets the OpenMP thread count for one test case and restores it. The brute-force comparisons
/// run on one thread: they build hundreds of small grids, and on an oversubscribed machine
/// libgomp's default spin-wait makes every two-thread region slow (5x overall, measured here).
/// One case runs on two threads; bitwise thread-count independence is test_parallel's job.
struct ThreadScope {
  int saved = max_threads();
  explicit ThreadScope(int n) { set_num_threads(n); }
  ~ThreadScope() { set_num_threads(saved); }
};

/// x_i - x_j, minimum image on periodic axes, written independently of Domain::delta: the image
/// shift k len (k in -2..2) with the smallest |d|; on a tie the unshifted (k = 0) value wins.
template <int Dim, class Scalar>
Vec<Dim, Scalar> min_image(const Domain<Dim, Scalar>& dom, const Vec<Dim, Scalar>& xi, const Vec<Dim, Scalar>& xj) {
  Vec<Dim, Scalar> d = xi - xj;
  for (int a = 0; a < Dim; ++a) {
    if (!dom.periodic[a]) continue;
    const Scalar len = dom.max[a] - dom.min[a];
    Scalar best = d[a];
    for (int k : {-2, -1, 1, 2}) {
      const Scalar c = d[a] + Scalar(k) * len;
      if (std::abs(c) < std::abs(best)) best = c;
    }
    d[a] = best;
  }
  return d;
}

/// The positions x in the cell order of `grid` (as the solver's Morton reorder puts them);
/// `grid` is left built on the returned positions.
template <int Dim, class Scalar>
VecList<Dim, Scalar> in_cell_order(CellGrid<Dim, Scalar>& grid, const VecList<Dim, Scalar>& x) {
  grid.build(x);
  VecList<Dim, Scalar> sorted;
  sorted.reserve(x.size());
  for (Index i : grid.order()) sorted.push_back(x[static_cast<std::size_t>(i)]);
  grid.build(sorted);
  return sorted;
}

/// Brute-force rows: j ascending with |x_i - x_j|^2 < support^2 (the library's criterion).
/// The distance is symmetric to the bit (negation is exact), so same-set pairs are tested once.
template <int Dim, class Scalar>
std::vector<std::vector<Index>> brute_force(const Domain<Dim, Scalar>& dom, const VecList<Dim, Scalar>& sources,
                                            const VecList<Dim, Scalar>& targets, bool same_set, Scalar support) {
  std::vector<std::vector<Index>> rows(targets.size());
  const Scalar r2max = support * support;
  const bool periodic = dom.any_periodic();
  auto r2 = [&](const Vec<Dim, Scalar>& a, const Vec<Dim, Scalar>& b) {
    // Cheap conservative pre-test: one component of |x_i - x_j| (minimum image) >= support
    // means r^2 >= support^2 whatever the rounding (rounding is monotone).
    for (int c = 0; c < Dim; ++c) {
      const Scalar d0 = a[c] - b[c];
      Scalar d = d0;
      if (dom.periodic[c]) {
        const Scalar len = dom.max[c] - dom.min[c];
        for (int k : {-2, -1, 1, 2})
          if (std::abs(d0 + Scalar(k) * len) < std::abs(d)) d = d0 + Scalar(k) * len;
      }
      if (!(std::abs(d) < support)) return r2max;
    }
    return periodic ? min_image(dom, a, b).squaredNorm() : (a - b).squaredNorm();
  };
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (same_set) {
      for (std::size_t j = i + 1; j < sources.size(); ++j)
        if (r2(targets[i], sources[j]) < r2max) {
          rows[i].push_back(static_cast<Index>(j));
          rows[j].push_back(static_cast<Index>(i));  // i ascending: rows stay sorted
        }
    } else {
      for (std::size_t j = 0; j < sources.size(); ++j)
        if (r2(targets[i], sources[j]) < r2max) rows[i].push_back(static_cast<Index>(j));
    }
  }
  return rows;
}

/// Structural checks of a CSR list and equality with the brute-force rows. Returns nnz.
template <int Dim, class Scalar>
std::size_t compare(const NeighborList& nl, const std::vector<std::vector<Index>>& ref, bool same_set,
                    const std::string& what) {
  bool ok = nl.rows() == static_cast<Index>(ref.size()) && nl.offsets.size() == ref.size() + 1;
  if (ok && nl.packed()) {
    ok = nl.offsets[0] == 0 && nl.nnz() == static_cast<Index>(nl.indices.size());
  } else if (ok) {
    // Blocked (PairBuilder): every row inside the arrays, no two rows overlapping, nnz their sum.
    ok = nl.ends.size() == ref.size();
    std::vector<std::pair<Index, Index>> ranges;
    Index sum = 0;
    for (Index i = 0; ok && i < nl.rows(); ++i) {
      ok = 0 <= nl.begin(i) && nl.begin(i) <= nl.end(i) && nl.end(i) <= static_cast<Index>(nl.indices.size());
      if (nl.end(i) > nl.begin(i)) ranges.emplace_back(nl.begin(i), nl.end(i));
      sum += nl.end(i) - nl.begin(i);
    }
    std::sort(ranges.begin(), ranges.end());
    for (std::size_t r = 1; ok && r < ranges.size(); ++r) ok = ranges[r - 1].second <= ranges[r].first;
    ok = ok && sum == nl.nnz();
  }
  CHECK_MSG(ok, what << ": CSR shape");
  if (!ok) return 0;
  int reported = 0;
  std::size_t nnz = 0;
  for (Index i = 0; i < nl.rows(); ++i) {
    const auto row = nl.row(i);
    const auto& r = ref[static_cast<std::size_t>(i)];
    nnz += r.size();
    bool ascending = true, self = false;
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (k > 0 && !(row[k - 1] < row[k])) ascending = false;
      if (same_set && row[k] == i) self = true;
    }
    const bool equal = std::equal(row.begin(), row.end(), r.begin(), r.end());
    if ((!ascending || self || !equal) && reported++ < 5) {
      std::ostringstream os;
      for (Index j : row)
        if (!std::binary_search(r.begin(), r.end(), j)) os << " +" << j;
      for (Index j : r)
        if (std::find(row.begin(), row.end(), j) == row.end()) os << " -" << j;
      CHECK_MSG(false, what << ": row " << i << (ascending ? "" : " not ascending") << (self ? " has the self pair" : "")
                            << (equal ? "" : " differs from brute force:") << os.str());
    }
  }
  CHECK_MSG(reported == 0, what << ": " << reported << " bad rows");
  return nnz;
}

/// Grid over the domain (non-periodic axes: [dom.min, dom.max]), same-set list vs brute force.
template <int Dim, class Scalar>
std::size_t check_same_set(const Domain<Dim, Scalar>& dom, const VecList<Dim, Scalar>& x, Scalar support,
                           const std::string& what) {
  CellGrid<Dim, Scalar> grid(dom, dom.min, dom.max, support);
  grid.build(x);
  NeighborList nl;
  build_neighbor_list<Dim, Scalar>(grid, x, x, true, nl);
  return compare<Dim, Scalar>(nl, brute_force(dom, x, x, true, support), true, what);
}

template <int Dim, class Scalar>
Domain<Dim, Scalar> box_domain(double lo, double hi, int periodic_axes /* bit mask */) {
  Domain<Dim, Scalar> d;
  d.min = Vec<Dim, Scalar>::Constant(Scalar(lo));
  d.max = Vec<Dim, Scalar>::Constant(Scalar(hi));
  for (int a = 0; a < Dim; ++a) d.periodic[a] = (periodic_axes >> a) & 1;
  return d;
}

inline std::string label(int dim, std::size_t scalar_bytes, int mask, const char* set) {
  return std::string(set) + " " + std::to_string(dim) + "D " + (scalar_bytes == 4 ? "float" : "double") +
         " periodic mask " + std::to_string(mask);
}

// The periodic cases: none, axis 0 only, one other single axis, all axes.
template <int Dim>
std::vector<int> periodic_masks() {
  return {0, 1, 2, (1 << Dim) - 1};
}

}  // namespace unisph::test
