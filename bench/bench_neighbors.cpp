// Neighbour-search figures (not a test: it prints, never fails on timing).
//
//   bench_neighbors [max_particles [repetitions [cubic|wendland]]]
//
// A 3D fluid block (cubic lattice, spacing dx, uniform jitter of +-0.05 dx) of 1e4 .. 1e6
// particles (capped by max_particles, default 1e6), in float and double, Morton-reordered as
// the solver does before each search. Per particle, best of `repetitions` (default 3):
//   grid     CellGrid::build (validation + stable counting sort by Morton cell rank)
//   list     build_neighbor_list (count / scan / fill, rows sorted)
//   kernels  compute_pair_kernels (W_ij and grad W_ij of every pair)
//   builder  PairBuilder::build (the solver's single pass: list + kernels, no sort)
//   portable the same with PairBuilder::simd = false (no AVX-512 candidate selection; equal to
//            builder where the CPU lacks AVX-512 or the scalar is double)
// and neighbours per particle, bytes per particle of the CSR list (offsets + indices) and of
// the whole pair table (list + W + grad W). Threads: OMP_NUM_THREADS.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "jittered_block.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/kernel/wendland_c2.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/neighbor/pair_builder.hpp"
#include "unisph/util/parallel.hpp"

using namespace unisph;
using Clock = std::chrono::steady_clock;

namespace {

struct Row {
  const char* scalar;
  long n;
  double nbrs, grid_ns, list_ns, kernels_ns, builder_ns, portable_ns, list_bytes, table_bytes;
};

template <class F>
double best_seconds(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

template <class Scalar, class Kernel>
Row measure(long target_n, int reps, double h_over_dx) {
  using V = Vec<3, Scalar>;
  const long side = std::lround(std::cbrt(double(target_n)));
  const Scalar dx = Scalar(0.01);
  Domain<3, Scalar> dom;
  dom.min = V::Zero();
  dom.max = V::Constant(Scalar(side) * dx);
  const Kernel kernel(Scalar(h_over_dx) * dx);
  CellGrid<3, Scalar> grid(dom, dom.min, dom.max, kernel.support());
  const std::vector<V> x = jittered_block<Scalar>(side, dx, grid);  // Morton-ordered, as the solver's
  const Index n = static_cast<Index>(x.size());
  Row row{std::is_same_v<Scalar, float> ? "float" : "double", long(n), 0, 0, 0, 0, 0, 0, 0, 0};
  const double per = 1e9 / double(n);
  row.grid_ns = per * best_seconds(reps, [&] { grid.build(x); });
  PairTable<3, Scalar> t;
  row.list_ns = per * best_seconds(reps, [&] { build_neighbor_list<3, Scalar>(grid, x, x, true, t.list); });
  row.kernels_ns = per * best_seconds(reps, [&] { compute_pair_kernels<3, Scalar>(kernel, dom, x, x, t); });
  row.nbrs = double(t.nnz()) / double(n);
  row.list_bytes = double((t.list.offsets.size() + t.list.indices.size()) * sizeof(Index)) / double(n);
  row.table_bytes = double(t.bytes()) / double(n);
  // The single-pass builder into a separate table (its per-block buffers persist, as in the
  // solver; their size is not counted in table bytes).
  {
    PairTable<3, Scalar> tb;
    PairBuilder<3, Scalar> builder;
    row.builder_ns = per * best_seconds(reps, [&] {
      builder.build(grid, kernel, std::span<const V>(x), std::span<const V>(x), true, true, tb);
    });
    // Every builder rounds the squared distance the same way (detail::squared_norm_unfused and
    // the selections), so all tables hold the same pairs, native builds included.
    PairTable<3, Scalar> tp;
    PairBuilder<3, Scalar> portable;
    portable.simd = false;
    row.portable_ns = per * best_seconds(reps, [&] {
      portable.build(grid, kernel, std::span<const V>(x), std::span<const V>(x), true, true, tp);
    });
    if (tp.list.indices != tb.list.indices || tp.w != tb.w)
      std::fprintf(stderr, "error: N = %d: the AVX-512 and portable selections differ\n", n);
    // PairBuilder's table is blocked (gaps between blocks): compare its packed copy.
    const PairTable<3, Scalar> tb_packed = packed(tb);
    if (tb_packed.list.offsets != t.list.offsets || tb_packed.list.indices != t.list.indices)
      std::fprintf(stderr, "error: N = %d: PairBuilder (%d pairs) and build_neighbor_list (%d) differ\n", n, tb.nnz(), t.nnz());
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const long max_n = argc > 1 ? std::atol(argv[1]) : 1000000;
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const std::string kname = argc > 3 ? argv[3] : "cubic";
  if (max_n < 1 || (kname != "cubic" && kname != "wendland")) {
    std::fprintf(stderr, "usage: %s [max_particles [repetitions [cubic|wendland]]]\n", argv[0]);
    return 2;
  }
  const bool cubic = kname == "cubic";
  const double ratio = cubic ? CubicSpline<3, double>::default_h_over_dx : WendlandC2<3, double>::default_h_over_dx;
  std::printf("bench_neighbors: 3D cubic lattice, jitter +-0.05 dx, Morton-ordered; %s kernel, h = %.2f dx "
              "(support %.1f dx); best of %d; threads = %d\n",
              cubic ? "cubic spline" : "Wendland C2", ratio, 2 * ratio, reps, max_threads());
  std::printf("%-7s %9s %8s %10s %10s %12s %12s %13s %9s %10s\n", "scalar", "N", "nbrs/p", "grid ns/p", "list ns/p",
              "kernels ns/p", "builder ns/p", "portable ns/p", "list B/p", "table B/p");
  const long sizes[] = {10000, 30000, 100000, 300000, 1000000};
  for (int s = 0; s < 2; ++s) {
    for (long n : sizes) {
      if (n > max_n) break;
      const Row r = s == 0 ? (cubic ? measure<float, CubicSpline<3, float>>(n, reps, ratio)
                                    : measure<float, WendlandC2<3, float>>(n, reps, ratio))
                           : (cubic ? measure<double, CubicSpline<3, double>>(n, reps, ratio)
                                    : measure<double, WendlandC2<3, double>>(n, reps, ratio));
      std::printf("%-7s %9ld %8.1f %10.1f %10.1f %12.1f %12.1f %13.1f %9.1f %10.1f\n", r.scalar, r.n, r.nbrs,
                  r.grid_ns, r.list_ns, r.kernels_ns, r.builder_ns, r.portable_ns, r.list_bytes, r.table_bytes);
      std::fflush(stdout);
    }
  }
  return 0;
}
