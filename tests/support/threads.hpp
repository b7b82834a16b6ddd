#pragma once
/// How many threads a parallel region really gets: a thread-count comparison (1 thread against
/// 2 or 3) compares something only when this is more than 1. It is 1 without OpenMP and under
/// OMP_THREAD_LIMIT=1, where such a test SKIPs instead of comparing a run with itself
/// (skip_unless_parallel).
#include "check.hpp"
#include "unisph/util/parallel.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace unisph::test {

/// Threads of a parallel region after set_num_threads(requested); the count is restored.
inline int threads_in_a_parallel_region(int requested) {
  const int saved = max_threads();
  set_num_threads(requested);
  int got = 1;
#if defined(_OPENMP)
#pragma omp parallel
  {
#pragma omp single
    got = omp_get_num_threads();
  }
#endif
  set_num_threads(saved);
  return got;
}

/// SKIPs the calling case when a parallel region asked for `requested` threads gets one only
/// (no OpenMP, or OMP_THREAD_LIMIT=1): a thread-count comparison would compare nothing.
inline void skip_unless_parallel(int requested) {
  const int got = threads_in_a_parallel_region(requested);
  if (got < 2)
    SKIP("a parallel region asked for " << requested << " threads got " << got
                                        << " (no OpenMP, or a thread limit): nothing to compare");
}

}  // namespace unisph::test
