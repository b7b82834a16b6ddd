// Determinism (design.md, principle 5): parallel_for / parallel_reduce and the operators built
// on them give bitwise identical results for 1, 2 and 3 threads (memcmp of the outputs).
// Where parallel regions get one thread (no OpenMP, OMP_THREAD_LIMIT=1) the thread-count
// comparisons SKIP (CTest: "Skipped") instead of comparing one thread with itself; the summation
// order is still checked.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "../support/check.hpp"
#include "../support/threads.hpp"
#include "unisph/boundary/samplers.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/kernel/wendland_c2.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/neighbor/pair_builder.hpp"
#include "unisph/solver/scene.hpp"
#include "unisph/sph/density.hpp"
#include "unisph/sph/pressure.hpp"
#include "unisph/util/parallel.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

using namespace unisph;

namespace {

const int thread_counts[] = {1, 2, 3};

struct ThreadScope {
  int saved = max_threads();
  explicit ThreadScope(int n) { set_num_threads(n); }
  ~ThreadScope() { set_num_threads(saved); }
};

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Values whose sum depends on the order of additions: magnitudes from 1e-300 to 1e16 with
/// both signs, subnormals, exact cancellations.
template <class Scalar>
std::vector<Scalar> awkward_values(Index n) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Scalar> v(static_cast<std::size_t>(n));
  const int emax = std::is_same_v<Scalar, float> ? 20 : 60;
  for (Index i = 0; i < n; ++i) {
    double x;
    switch (i % 7) {
      case 0: x = std::ldexp(u(rng), int(u(rng) * 2 * emax) - emax); break;  // any magnitude
      case 1: x = 1e16 * (u(rng) - 0.5); break;
      case 2: x = -v[static_cast<std::size_t>(i - 1)]; break;  // cancels its predecessor
      case 3: x = double(std::numeric_limits<Scalar>::denorm_min()) * double(i % 97); break;
      case 4: x = 1.0 / (1.0 + i); break;
      case 5: x = (i % 2 ? 1 : -1) * std::pow(10.0, double(i % 17) - 8.0) * (1 + u(rng)); break;
      default: x = 0.1 * i; break;
    }
    v[static_cast<std::size_t>(i)] = Scalar(x);
  }
  return v;
}

template <class Scalar>
void check_sum() {
  for (Index n : {0, 1, 1023, 1024, 1025, 100003}) {  // 100003: ~98 blocks, the last one partial
    const auto v = awkward_values<Scalar>(n);
    // The documented order: blocks of 1024 summed left to right, then the block sums in order.
    Scalar expected = 0;
    for (Index b = 0; b * 1024 < n; ++b) {
      Scalar acc = 0;
      for (Index i = b * 1024; i < std::min(n, (b + 1) * 1024); ++i) acc += v[static_cast<std::size_t>(i)];
      expected += acc;
    }
    Scalar naive = 0;
    for (Scalar x : v) naive += x;
    for (int t : thread_counts) {
      const ThreadScope scope(t);
      const Scalar s = parallel_sum<Scalar>(n, [&](Index i) { return v[static_cast<std::size_t>(i)]; });
      CHECK_MSG(std::memcmp(&s, &expected, sizeof s) == 0,
                "n " << n << ", " << t << " threads: sum " << s << " vs blocked " << expected);
    }
    // The values are order-sensitive: a plain left-to-right sum differs, so the identity above
    // is not a coincidence of exact arithmetic.
    if (n == 100003) CHECK_MSG(naive != expected, "naive " << naive << " == blocked " << expected);
  }
}

void check_reduce_and_for() {
  const Index n = 54321;
  const auto v = awkward_values<double>(n);
  std::vector<double> out_ref;
  double max_ref = 0;
  Index argmin_ref = -1;
  for (int t : thread_counts) {
    const ThreadScope scope(t);
    std::vector<double> out(static_cast<std::size_t>(n));
    parallel_for(n, [&](Index i) { out[static_cast<std::size_t>(i)] = std::sqrt(std::abs(v[static_cast<std::size_t>(i)])) * 3.0; });
    const double mx = parallel_max<double>(n, -std::numeric_limits<double>::infinity(),
                                           [&](Index i) { return v[static_cast<std::size_t>(i)]; });
    // First index of the smallest value: a reduction whose result depends on tie-breaking order.
    const Index am = parallel_reduce(
        n, Index(-1), [&](Index i) { return i; },
        [&](Index a, Index b) {
          if (a < 0) return b;
          if (b < 0) return a;
          const double va = std::floor(v[static_cast<std::size_t>(a)]), vb = std::floor(v[static_cast<std::size_t>(b)]);
          return vb < va ? b : a;
        });
    if (t == 1) {
      out_ref = out;
      max_ref = mx;
      argmin_ref = am;
      double m = -std::numeric_limits<double>::infinity();
      for (double x : v) m = std::max(m, x);
      CHECK(mx == m);
    } else {
      CHECK(same_bits(out, out_ref));
      CHECK(std::memcmp(&mx, &max_ref, sizeof mx) == 0);
      CHECK_MSG(am == argmin_ref, t << " threads: " << am << " vs " << argmin_ref);
    }
  }
  // parallel_max of nothing is `lowest`.
  CHECK(parallel_max<double>(0, -1.5, [](Index) { return 7.0; }) == -1.5);
}

/// The operators on a few thousand particles (jittered lattice in a tank with 2 wall layers):
/// every output array bitwise identical for 1, 2 and 3 threads.
template <int Dim, class Scalar, class Kernel>
void check_operators(int n_side, double h_over_dx) {
  using V = Vec<Dim, Scalar>;
  Domain<Dim, Scalar> dom;
  const Scalar dx = Scalar(0.01);
  dom.min = V::Zero();
  dom.max = V::Constant(Scalar(n_side) * dx);
  auto scene = Scene<Dim, Scalar>::template for_kernel<Kernel>(dom, dx, h_over_dx, Scalar(1000));
  auto pts = sample_box<Dim, Scalar>(dom.min, dom.max, dx);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : pts)
    for (int a = 0; a < Dim; ++a) p[a] += Scalar(0.2 * u(rng)) * dx;
  scene.add_fluid(pts);
  const int layers = int(std::ceil(2 * h_over_dx));
  scene.add_boundary(sample_tank<Dim, Scalar>(dom.min, dom.max, dx, layers, false));
  const Kernel k(scene.h);
  const Index n = scene.fluid.size();
  const auto m = scene.fluid[scene.mass];
  std::vector<Scalar> psi(static_cast<std::size_t>(scene.boundary.size()), scene.rho0 * scene.volume);
  std::vector<Scalar> p_rho2(static_cast<std::size_t>(n));
  std::vector<V> vel(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    p_rho2[i] = Scalar(500 * (1 + u(rng))) / Scalar(1e6);
    for (int a = 0; a < Dim; ++a) vel[i][a] = Scalar(u(rng));
  }
  const V pad = V::Constant(Scalar(layers + 1) * dx + k.support());

  struct Out {
    std::vector<Index> order, off, idx, wall_off, wall_idx, pb_idx;
    std::vector<Scalar> w, wall_w, pb_w, rho, a_ii, ap, drho;
    std::vector<V> g, wall_g, pb_g, wall_grad, acc;
  };
  std::vector<Out> outs;
  for (int t : thread_counts) {
    const ThreadScope scope(t);
    Out o;
    CellGrid<Dim, Scalar> grid(dom, dom.min - pad, dom.max + pad, k.support());
    grid.build(scene.fluid.x(), scene.fluid.id());
    o.order.assign(grid.order().begin(), grid.order().end());
    PairTable<Dim, Scalar> ff, fb, pb;
    build_neighbor_list<Dim, Scalar>(grid, scene.fluid.x(), scene.fluid.x(), true, ff.list);
    compute_pair_kernels<Dim, Scalar>(k, dom, scene.fluid.x(), scene.fluid.x(), ff);
    PairBuilder<Dim, Scalar> builder;
    builder.build(grid, k, std::span<const V>(scene.fluid.x()), std::span<const V>(scene.fluid.x()), true, false, pb);
    CellGrid<Dim, Scalar> wgrid(dom, dom.min - pad, dom.max + pad, k.support());
    wgrid.build(scene.boundary.x());
    build_neighbor_list<Dim, Scalar>(wgrid, scene.boundary.x(), scene.fluid.x(), false, fb.list);
    compute_pair_kernels<Dim, Scalar>(k, dom, scene.boundary.x(), scene.fluid.x(), fb);
    BoundaryView<Dim, Scalar> wall;
    wall.pairs = &fb;
    wall.psi = psi;
    o.rho.resize(static_cast<std::size_t>(n));
    o.a_ii.resize(o.rho.size());
    o.ap.resize(o.rho.size());
    o.drho.resize(o.rho.size());
    o.wall_grad.resize(o.rho.size());
    o.acc.resize(o.rho.size());
    compute_density<Dim, Scalar>(ff, wall, m, k.w(0), o.rho);
    compute_wall_gradient<Dim, Scalar>(wall, n, o.wall_grad);
    std::vector<Vec<Dim, Scalar>> G(o.rho.size()), m_a(o.rho.size());
    std::vector<Scalar> q(o.rho.size());
    compute_fluid_gradient<Dim, Scalar>(ff, m, G);
    compute_pressure_acceleration<Dim, Scalar>(ff, G, o.wall_grad, m, p_rho2, Scalar(1), q, o.acc);
    compute_ppe_diagonal<Dim, Scalar>(ff, o.wall_grad, m, o.rho, Scalar(1e-4), Scalar(1), o.a_ii);
    compute_ppe_product<Dim, Scalar>(ff, G, o.wall_grad, m, o.acc, Scalar(1e-4), m_a, o.ap);
    compute_density_rate<Dim, Scalar>(ff, wall, m, vel, o.drho);
    o.off = ff.list.offsets;
    o.idx = ff.list.indices;
    o.w = ff.w;
    o.g = ff.grad_w;
    o.wall_off = fb.list.offsets;
    o.wall_idx = fb.list.indices;
    o.wall_w = fb.w;
    o.wall_g = fb.grad_w;
    o.pb_idx = pb.list.indices;
    o.pb_w = pb.w;
    o.pb_g = pb.grad_w;
    outs.push_back(std::move(o));
  }
#ifdef NDEBUG
  CHECK(n > 2000);
#endif
  CHECK(outs[0].idx.size() > std::size_t(5 * n) && !outs[0].wall_idx.empty());  // >= 8 neighbours inside
  for (std::size_t r = 1; r < outs.size(); ++r) {
    const Out &a = outs[0], &b = outs[r];
    const int t = thread_counts[r];
    CHECK_MSG(same_bits(a.order, b.order), t << " threads: Morton order");
    CHECK_MSG(same_bits(a.off, b.off) && same_bits(a.idx, b.idx), t << " threads: fluid list");
    CHECK_MSG(same_bits(a.w, b.w) && same_bits(a.g, b.g), t << " threads: pair kernels");
    CHECK_MSG(same_bits(a.wall_off, b.wall_off) && same_bits(a.wall_idx, b.wall_idx), t << " threads: wall list");
    CHECK_MSG(same_bits(a.wall_w, b.wall_w) && same_bits(a.wall_g, b.wall_g), t << " threads: wall kernels");
    CHECK_MSG(same_bits(a.pb_idx, b.pb_idx) && same_bits(a.pb_w, b.pb_w) && same_bits(a.pb_g, b.pb_g),
              t << " threads: PairBuilder table");
    CHECK_MSG(same_bits(a.rho, b.rho), t << " threads: density");
    CHECK_MSG(same_bits(a.wall_grad, b.wall_grad), t << " threads: wall gradient");
    CHECK_MSG(same_bits(a.acc, b.acc), t << " threads: pressure acceleration");
    CHECK_MSG(same_bits(a.a_ii, b.a_ii), t << " threads: PPE diagonal");
    CHECK_MSG(same_bits(a.ap, b.ap), t << " threads: PPE product");
    CHECK_MSG(same_bits(a.drho, b.drho), t << " threads: density rate");
  }
}

}  // namespace

TEST_CASE("thread count is set and used") {
#if defined(_OPENMP)
  for (int t : {1, 2, 3}) {
    const ThreadScope scope(t);
    CHECK(max_threads() == t);
    // parallel_for really runs on t threads (so the comparisons below compare something).
    std::vector<int> who(4096, -1);
    parallel_for(4096, [&](Index i) { who[static_cast<std::size_t>(i)] = omp_get_thread_num(); });
    int highest = 0;
    for (int w : who) highest = std::max(highest, w);
    CHECK_MSG(highest == t - 1, t << " threads requested, highest thread number " << highest);
  }
  const int before = max_threads();
  set_num_threads(0);  // <= 0 leaves it unchanged
  CHECK(max_threads() == before);
#else
  CHECK(max_threads() == 1);
#endif
}

TEST_CASE("parallel_sum is bitwise independent of the thread count") {
  check_sum<double>();
  check_sum<float>();
}

TEST_CASE("parallel_for, parallel_max, parallel_reduce are thread-count independent") {
  test::skip_unless_parallel(3);
  check_reduce_and_for();
}

TEST_CASE("operators are bitwise independent of the thread count") {
  test::skip_unless_parallel(3);
#ifdef NDEBUG
  const int side2 = 50, side3 = 13;  // 2500 and 2197 fluid particles, plus walls
#else
  const int side2 = 30, side3 = 8;  // unoptimised (asan) builds: Eigen at -O0 is ~100x slower
#endif
  check_operators<2, double, CubicSpline<2, double>>(side2, 1.0);
  check_operators<3, double, WendlandC2<3, double>>(side3, 1.5);
  check_operators<3, float, CubicSpline<3, float>>(side3, 1.0);
}
