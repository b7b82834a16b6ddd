#pragma once
/// The only place in unisph that holds OpenMP pragmas (design.md, principle 4).
/// parallel_for runs a body over [0, n) with a static schedule; parallel_reduce combines fixed
/// blocks of BLOCK indices in a fixed order, so a reduction gives the same bits for any thread
/// count (principle 5).
#include <algorithm>
#include <cstddef>
#include <vector>

#include "unisph/core/types.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

/// UNISPH_SIMD_SUM(a, b, ...) before a loop: vectorise it, summing into the scalars a, b, ...
/// in vector lanes (OpenMP `simd reduction(+)`). The loop's sums are then reassociated: the
/// same bits for a given build and any thread count (the reduction is inside one loop, which
/// one thread runs), not the bits of the sequential order.
#define UNISPH_PRAGMA(x) _Pragma(#x)
#if defined(_OPENMP)
#define UNISPH_SIMD_SUM(...) UNISPH_PRAGMA(omp simd reduction(+ : __VA_ARGS__))
#else
#define UNISPH_SIMD_SUM(...)
#endif

namespace unisph {

/// Threads the next parallel region will use.
inline int max_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Sets the number of threads for subsequent parallel loops (n <= 0: leave unchanged).
inline void set_num_threads(int n) {
#if defined(_OPENMP)
  if (n > 0) omp_set_num_threads(n);
#else
  (void)n;
#endif
}

/// body(i) for i in [0, n). Each i must write only its own outputs (gather, not scatter).
template <class Body>
void parallel_for(Index n, Body&& body) {
#if defined(_OPENMP)
#pragma omp parallel for schedule(static)
#endif
  for (Index i = 0; i < n; ++i) body(i);
}

/// As parallel_for, with iterations handed out one at a time: for a few coarse work items of
/// uneven cost (blocks of particles). The result must not depend on which thread runs which.
template <class Body>
void parallel_for_dynamic(Index n, Body&& body) {
#if defined(_OPENMP)
#pragma omp parallel for schedule(dynamic, 1)
#endif
  for (Index i = 0; i < n; ++i) body(i);
}

/// Deterministic reduction: value(i) is summed with combine() within fixed blocks of 1024
/// indices, then the block results are combined in block order.
template <class T, class Value, class Combine>
T parallel_reduce(Index n, T identity, Value&& value, Combine&& combine) {
  constexpr Index block = 1024;
  const Index nblocks = (n + block - 1) / block;
  std::vector<T> partial(static_cast<std::size_t>(nblocks), identity);
#if defined(_OPENMP)
#pragma omp parallel for schedule(static)
#endif
  for (Index b = 0; b < nblocks; ++b) {
    T acc = identity;
    const Index end = std::min(n, (b + 1) * block);
    for (Index i = b * block; i < end; ++i) acc = combine(acc, value(i));
    partial[static_cast<std::size_t>(b)] = acc;
  }
  T total = identity;
  for (const T& p : partial) total = combine(total, p);
  return total;
}

/// Deterministic sum of value(i) over [0, n).
template <class T, class Value>
T parallel_sum(Index n, Value&& value) {
  return parallel_reduce(n, T(0), value, [](T a, T b) { return a + b; });
}

/// Deterministic maximum of value(i) over [0, n); `lowest` when n == 0.
template <class T, class Value>
T parallel_max(Index n, T lowest, Value&& value) {
  return parallel_reduce(n, lowest, value, [](T a, T b) { return a < b ? b : a; });
}

}  // namespace unisph
