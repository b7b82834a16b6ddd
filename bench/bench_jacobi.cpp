// Relaxed-Jacobi figures (not a test: it prints, never fails on timing).
//
//   bench_jacobi [particles [iterations [repetitions]]]
//
// A 3D fluid cube (cubic lattice, spacing dx, uniform jitter of +-0.05 dx, Morton-ordered, no
// walls; default 59,319 = 39^3 particles, the peer's dam-break block) with the cubic spline
// at h = dx, float. Its density, the PPE diagonal and a density source (1 % compression) are
// set up once; then relaxed_jacobi runs a fixed number of iterations (tolerance 0, so it
// never stops early; default 20), best of `repetitions` (default 5). Prints nanoseconds per
// particle per iteration, the pair-table bytes streamed per particle per iteration (two
// passes over index + grad W) and the rate that implies. Threads: OMP_NUM_THREADS.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "jittered_block.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/pair_builder.hpp"
#include "unisph/solver/jacobi.hpp"
#include "unisph/sph/density.hpp"
#include "unisph/util/parallel.hpp"

using namespace unisph;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  using Scalar = float;
  using V = Vec<3, Scalar>;
  const long target = argc > 1 ? std::atol(argv[1]) : 59319;
  const int iters = argc > 2 ? std::max(1, std::atoi(argv[2])) : 20;
  const int reps = argc > 3 ? std::max(1, std::atoi(argv[3])) : 5;
  if (target < 8) {
    std::fprintf(stderr, "usage: %s [particles [iterations [repetitions]]]\n", argv[0]);
    return 2;
  }
  const long side = std::lround(std::cbrt(double(target)));
  const Scalar dx = Scalar(0.025), rho0 = Scalar(1000);
  Domain<3, Scalar> dom;
  dom.min = V::Zero();
  dom.max = V::Constant(Scalar(side) * dx);
  const CubicSpline<3, Scalar> kernel(dx);
  CellGrid<3, Scalar> grid(dom, dom.min, dom.max, kernel.support());
  const std::vector<V> x = jittered_block<Scalar>(side, dx, grid);
  const Index n = static_cast<Index>(x.size());
  const auto un = static_cast<std::size_t>(n);
  std::vector<Scalar> m(un, rho0 * dx * dx * dx), rho(un), drho(un, 0), diag0(un);
  std::vector<V> wall_grad(un, V::Zero()), grad_sum(un);
  PairTable<3, Scalar> ff;
  PairBuilder<3, Scalar> builder;
  builder.build(grid, kernel, std::span<const V>(x), std::span<const V>(x), true, true, ff);
  const BoundaryView<3, Scalar> no_walls;
  compute_density<3, Scalar>(ff, no_walls, m, kernel.w(0), rho);
  parallel_for(n, [&](Index i) {
    diag0[i] = ppe_diagonal_row(i, ff, wall_grad[i], std::span<const Scalar>(m), std::span<const Scalar>(rho), Scalar(1), Scalar(2), &grad_sum[i]);
    drho[i] = Scalar(0.01) * rho0 / Scalar(0.002);  // 1 % compression over one 2 ms step
  });
  std::vector<Scalar> source(un), a_ii(un), p_rho2(un), residual(un), q(un), p(un, 0);
  std::vector<V> a_p(un), m_a(un + 1, V::Zero());  // one entry more, as the solver has (ppe_product_row)
  JacobiSystem<3, Scalar> sys;
  sys.ff = &ff;
  sys.wall_grad = wall_grad;
  sys.m = m;
  sys.rho = rho;
  sys.drho_dt = drho;
  sys.dt = Scalar(0.002);
  sys.rho0 = rho0;
  sys.gamma = 2;
  sys.diag0 = diag0;
  sys.grad_sum = grad_sum;
  sys.source = source;
  sys.a_ii = a_ii;
  sys.p_rho2 = p_rho2;
  sys.residual = residual;
  sys.a_p = a_p;
  sys.m_a = m_a;
  sys.q = q;
  JacobiControl ctl;
  ctl.tolerance = 0;  // never met: every run makes `iters` iterations
  ctl.min_iterations = 1;
  ctl.max_iterations = iters;
  ctl.warm_start = 0;
  const DensityInvariance policy{};
  double best = 1e300;
  SolveStats st;
  for (int r = 0; r < reps; ++r) {
    std::fill(p.begin(), p.end(), Scalar(0));
    const auto t0 = Clock::now();
    st = relaxed_jacobi<3, Scalar>(policy, sys, ctl, std::span<Scalar>(p));
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  const double nbrs = double(ff.nnz()) / double(n);
  const double ns = 1e9 * best / (double(n) * double(st.iterations));
  const double pair_bytes = 2.0 * nbrs * double(sizeof(Index) + sizeof(V));
  std::printf("bench_jacobi: %d particles (float, cubic spline h = dx, no walls), %.1f neighbours/particle, "
              "threads = %d, best of %d\n", n, nbrs, max_threads(), reps);
  std::printf("iterations %d, final error %.3e\n", st.iterations, st.error);
  std::printf("ns per particle per iteration %.1f\n", ns);
  std::printf("pair-table bytes per particle per iteration %.0f (%.1f GB/s of pair data)\n", pair_bytes, pair_bytes / ns);
  return 0;
}
