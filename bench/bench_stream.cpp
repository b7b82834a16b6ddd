/// STREAM-like memory bandwidth probe (copy, scale, add, triad; McCalpin's kernels) with OpenMP,
/// to compare the Jacobi sweep's achieved traffic against (docs/performance.md).
///
///     bench_stream [--mib PER_ARRAY] [--reps N] [--threads LIST]     (defaults: 256, 10, 1,2)
///
/// Three double arrays of PER_ARRAY MiB each (default 3 x 256 MiB, far beyond any cache), first
/// touched in parallel. Prints, per thread count and kernel, the best of N repetitions in GB/s
/// (1e9 bytes/s), counting STREAM's bytes: copy/scale 2 words per element, add/triad 3 (write-
/// allocate traffic not counted, as in STREAM). A figure, never a test: it does not fail on timing.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#define STREAM_PARALLEL_FOR _Pragma("omp parallel for schedule(static)")
#else
#define STREAM_PARALLEL_FOR
#endif

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<int> parse_list(const char* s) {
  std::vector<int> v;
  std::string cur;
  for (const char* c = s;; ++c) {
    if (*c == ',' || *c == '\0') {
      if (!cur.empty()) v.push_back(std::atoi(cur.c_str()));
      cur.clear();
      if (*c == '\0') break;
    } else {
      cur += *c;
    }
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  long mib = 256;
  int reps = 10;
  std::vector<int> threads{1, 2};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--mib") && i + 1 < argc) mib = std::atol(argv[++i]);
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = parse_list(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--mib PER_ARRAY] [--reps N] [--threads LIST]\n", argv[0]);
      return 2;
    }
  }
  const long n = mib * 1024L * 1024L / static_cast<long>(sizeof(double));
  std::unique_ptr<double[]> a(new double[static_cast<std::size_t>(n)]);
  std::unique_ptr<double[]> b(new double[static_cast<std::size_t>(n)]);
  std::unique_ptr<double[]> c(new double[static_cast<std::size_t>(n)]);
  double* A = a.get();
  double* B = b.get();
  double* C = c.get();
STREAM_PARALLEL_FOR
  for (long i = 0; i < n; ++i) {
    A[i] = 1.0;
    B[i] = 2.0;
    C[i] = 0.0;
  }
  const double s = 3.0;
  std::printf("bench_stream: 3 arrays x %ld MiB (double), best of %d repetitions, GB/s = 1e9 B/s\n", mib, reps);
  std::printf("%-8s %10s %10s %10s %10s\n", "threads", "copy", "scale", "add", "triad");
  for (int t : threads) {
#ifdef _OPENMP
    omp_set_num_threads(t);
#else
    if (t != 1) continue;
#endif
    double best[4] = {1e30, 1e30, 1e30, 1e30};
    for (int r = 0; r < reps; ++r) {
      double t0 = now();
STREAM_PARALLEL_FOR
      for (long i = 0; i < n; ++i) C[i] = A[i];
      double t1 = now();
STREAM_PARALLEL_FOR
      for (long i = 0; i < n; ++i) B[i] = s * C[i];
      double t2 = now();
STREAM_PARALLEL_FOR
      for (long i = 0; i < n; ++i) C[i] = A[i] + B[i];
      double t3 = now();
STREAM_PARALLEL_FOR
      for (long i = 0; i < n; ++i) A[i] = B[i] + s * C[i];
      double t4 = now();
      best[0] = std::min(best[0], t1 - t0);
      best[1] = std::min(best[1], t2 - t1);
      best[2] = std::min(best[2], t3 - t2);
      best[3] = std::min(best[3], t4 - t3);
    }
    const double w = static_cast<double>(sizeof(double)) * static_cast<double>(n);
    std::printf("%-8d %10.2f %10.2f %10.2f %10.2f\n", t, 2 * w / best[0] * 1e-9, 2 * w / best[1] * 1e-9,
                3 * w / best[2] * 1e-9, 3 * w / best[3] * 1e-9);
  }
  // Keeps the stores observable.
  double check = 0;
  for (long i = 0; i < n; i += 4096) check += A[i] + B[i] + C[i];
  std::printf("checksum %.6g\n", check);
  return 0;
}
