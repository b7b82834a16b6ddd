// The SPH operators of method.md §2 on small lattices built with Scene::for_kernel, sample_box
// and sample_tank: density (interior and next to walls), the pressure acceleration (momentum
// conservation, brute force), the PPE diagonal a_ii against the diagonal of A probed with unit
// vectors, and the continuity equation's density rate; the Jacobi warm start's scaling.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../support/check.hpp"
#include "unisph/boundary/samplers.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/kernel/wendland_c2.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/solver/jacobi.hpp"
#include "unisph/solver/scene.hpp"
#include "unisph/sph/density.hpp"
#include "unisph/sph/pressure.hpp"
#include "unisph/sph/viscosity.hpp"
#include "unisph/util/parallel.hpp"

using namespace unisph;

namespace {

template <class Scalar>
constexpr bool is_double = std::is_same_v<Scalar, double>;

/// Brute-force references are evaluated for every particle in optimised builds and for every
/// 7th in unoptimised (asan/debug) ones, where Eigen at -O0 under the sanitizers is ~100x
/// slower; the sets are the same.
#ifdef NDEBUG
constexpr int brute_stride = 1;
constexpr bool optimised = true;
#else
constexpr int brute_stride = 7;
constexpr bool optimised = false;
#endif

/// One OpenMP thread for these numerical checks (restored afterwards): the probing of A runs
/// thousands of tiny parallel loops, and on a loaded machine libgomp's default spin-wait makes
/// each two-thread region cost milliseconds (12 s instead of 0.1 s measured here). Thread-count
/// independence of these operators is checked bitwise in test_parallel.
struct ThreadScope {
  int saved = max_threads();
  explicit ThreadScope(int n) { set_num_threads(n); }
  ~ThreadScope() { set_num_threads(saved); }
};

/// A fluid lattice of n^Dim particles filling the box [0, n dx]^Dim, optionally inside a tank of
/// `layers` wall layers (sample_tank) and optionally jittered; the pair tables are built as the
/// solver does: one grid over the fluid, a separate one over the wall samples, both covering
/// the domain and the samples padded by one support.
template <int Dim, class Scalar, class Kernel>
struct Block {
  using V = Vec<Dim, Scalar>;
  Scene<Dim, Scalar> scene;
  Kernel kernel;
  PairTable<Dim, Scalar> ff, fb;
  std::vector<Scalar> psi, rho;
  std::vector<V> wall_grad;
  bool walls = false;

  Block(int n, double h_over_dx, int layers, bool open_top, double jitter, bool periodic, unsigned seed = 1)
      : scene(make_scene(n, h_over_dx, periodic)), kernel(scene.h) {
    const Scalar dx = scene.dx;
    auto pts = sample_box<Dim, Scalar>(scene.domain.min, scene.domain.max, dx);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (auto& p : pts)
      for (int a = 0; a < Dim; ++a) p[a] += Scalar(jitter * u(rng)) * dx;
    scene.add_fluid(pts);
    walls = layers > 0;
    if (walls) {
      const auto wb = sample_tank<Dim, Scalar>(scene.domain.min, scene.domain.max, dx, layers, open_top);
      scene.add_boundary(wb);
    }
    rebuild();
  }

  static Scene<Dim, Scalar> make_scene(int n, double h_over_dx, bool periodic) {
    Domain<Dim, Scalar> d;
    const Scalar dx = Scalar(0.1);
    d.min = V::Zero();
    d.max = V::Constant(Scalar(n) * dx);
    for (int a = 0; a < Dim; ++a) d.periodic[a] = periodic;
    return Scene<Dim, Scalar>::template for_kernel<Kernel>(d, dx, h_over_dx, Scalar(1000));
  }

  /// Tables, density and wall gradient at the current positions.
  void rebuild() {
    auto& f = scene.fluid;
    V lo = scene.domain.min, hi = scene.domain.max;
    for (const auto& p : scene.boundary.x()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    for (const auto& p : f.x()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const V pad = V::Constant(kernel.support());
    CellGrid<Dim, Scalar> grid(scene.domain, lo - pad, hi + pad, kernel.support());
    grid.build(f.x(), f.id());
    build_neighbor_list<Dim, Scalar>(grid, f.x(), f.x(), true, ff.list);
    compute_pair_kernels<Dim, Scalar>(kernel, scene.domain, f.x(), f.x(), ff);
    if (walls) {
      CellGrid<Dim, Scalar> wgrid(scene.domain, lo - pad, hi + pad, kernel.support());
      wgrid.build(scene.boundary.x(), scene.boundary.id());
      build_neighbor_list<Dim, Scalar>(wgrid, scene.boundary.x(), f.x(), false, fb.list);
      compute_pair_kernels<Dim, Scalar>(kernel, scene.domain, scene.boundary.x(), f.x(), fb);
      const auto vol = scene.boundary[scene.wall_volume];
      psi.assign(vol.size(), 0);
      for (std::size_t b = 0; b < vol.size(); ++b) psi[b] = scene.rho0 * vol[b];
    }
    rho.assign(static_cast<std::size_t>(f.size()), 0);
    wall_grad.assign(static_cast<std::size_t>(f.size()), V::Zero());
    compute_density<Dim, Scalar>(ff, wall(), f[scene.mass], kernel.w(0), rho);
    compute_wall_gradient<Dim, Scalar>(wall(), f.size(), wall_grad);
  }

  BoundaryView<Dim, Scalar> wall() const {
    BoundaryView<Dim, Scalar> w;
    if (!walls) return w;
    w.pairs = &fb;
    w.psi = psi;
    return w;
  }
  Index n() const { return scene.fluid.size(); }
  std::span<const Scalar> m() const { return scene.fluid[scene.mass]; }
  std::span<const V> x() const { return scene.fluid.x(); }
  /// Distance of particle i from the outside of the fluid box (for "interior" selections).
  Scalar depth(Index i) const {
    Scalar d = std::numeric_limits<Scalar>::max();
    for (int a = 0; a < Dim; ++a) d = std::min({d, x()[i][a] - scene.domain.min[a], scene.domain.max[a] - x()[i][a]});
    return d;
  }
};

/// rho_i by brute force over every fluid particle and wall sample (no neighbour list).
template <int Dim, class Scalar, class Kernel>
double brute_density(const Block<Dim, Scalar, Kernel>& b, Index i) {
  double s = 0;
  for (Index j = 0; j < b.n(); ++j)
    s += double(b.m()[j]) * double(b.kernel.w(b.scene.domain.delta(b.x()[i], b.x()[j]).norm()));
  for (Index k = 0; k < b.scene.boundary.size(); ++k)
    if (b.walls) s += double(b.psi[k]) * double(b.kernel.w((b.x()[i] - b.scene.boundary.x()[k]).norm()));
  return s;
}

// ---------------------------------------------------------------------------------------

/// Full periodic lattice (every particle interior) and an open block: density = rho0 in the
/// interior (the Scene lattice volume makes this exact up to round-off, far inside the 0.5 %
/// requirement: 1e-12 double, 1e-5 float), and equal to the brute-force sum everywhere.
template <int Dim, class Scalar, class Kernel>
void check_interior_density(double h_over_dx) {
  const double tol = is_double<Scalar> ? 1e-12 : 1e-5;
  // The periodic 3D Wendland lattice has 3 cells per axis, so every particle is a candidate of
  // every other: skipped in unoptimised (asan) builds, where that takes seconds.
  if (optimised || Dim == 2 || h_over_dx < 1.2) {
    Block<Dim, Scalar, Kernel> b(Dim == 2 ? 12 : 10, h_over_dx, 0, false, 0.0, true);  // >= 3 supports per period
    double worst = 0;
    for (Index i = 0; i < b.n(); ++i) worst = std::max(worst, std::abs(double(b.rho[i]) / 1000.0 - 1));
    CHECK_MSG(worst <= tol, Kernel::name << " " << Dim << "D periodic lattice: max |rho/rho0 - 1| = " << worst);
  }
  {
    Block<Dim, Scalar, Kernel> b(Dim == 2 ? 16 : 9, h_over_dx, 0, false, 0.0, false);
    double worst = 0, worst_brute = 0;
    int interior = 0;
    for (Index i = 0; i < b.n(); ++i) {
      if (i % brute_stride == 0)
        worst_brute = std::max(worst_brute, std::abs(double(b.rho[i]) - brute_density(b, i)) / 1000.0);
      if (b.depth(i) < b.kernel.support()) continue;
      ++interior;
      worst = std::max(worst, std::abs(double(b.rho[i]) / 1000.0 - 1));
    }
    CHECK(interior > 0);
    CHECK_MSG(worst <= tol, Kernel::name << " " << Dim << "D block interior: max |rho/rho0 - 1| = " << worst);
    CHECK_MSG(worst_brute <= tol, "brute force differs by " << worst_brute);
  }
}

/// A tank filled with fluid, walls 2 layers thick (the support at h = dx) on the fluid lattice
/// with the lattice volume: every fluid particle, wall-adjacent ones and corners included,
/// sees a complete lattice, so rho = rho0 up to round-off. With an open top, the particles more
/// than one support below the free surface. Also the brute-force sum with walls.
template <int Dim, class Scalar>
void check_wall_density() {
  using K = CubicSpline<Dim, Scalar>;
  const double tol = is_double<Scalar> ? 1e-12 : 1e-5;
  for (bool open_top : {false, true}) {
    Block<Dim, Scalar, K> b(Dim == 2 ? 10 : 6, 1.0, 2, open_top, 0.0, false);
    CHECK(b.fb.nnz() > 0);
    double worst = 0, worst_wall = 0, worst_brute = 0;
    int near_wall = 0;
    for (Index i = 0; i < b.n(); ++i) {
      if (i % brute_stride == 0)
        worst_brute = std::max(worst_brute, std::abs(double(b.rho[i]) - brute_density(b, i)) / 1000.0);
      if (open_top && b.scene.domain.max[1] - b.x()[i][1] < b.kernel.support()) continue;
      const double e = std::abs(double(b.rho[i]) / 1000.0 - 1);
      worst = std::max(worst, e);
      if (b.depth(i) < b.kernel.support()) {
        ++near_wall;
        worst_wall = std::max(worst_wall, e);
      }
    }
    CHECK(near_wall > 0);
    CHECK_MSG(worst <= tol, Dim << "D tank" << (open_top ? " (open)" : "") << ": max |rho/rho0 - 1| = " << worst
                                << " (near walls " << worst_wall << ")");
    CHECK_MSG(worst_brute <= tol, "brute force differs by " << worst_brute);
    // Without the wall term the wall-adjacent particles would be far below rho0: the walls matter.
    std::vector<Scalar> rho_nowall(b.rho.size());
    compute_density<Dim, Scalar>(b.ff, {}, b.m(), b.kernel.w(0), rho_nowall);
    Scalar lowest = 2000;
    for (Scalar r : rho_nowall) lowest = std::min(lowest, r);
    CHECK(lowest < Scalar(0.8 * 1000));
  }
}

/// sum_i m_i a_i^p = 0 for any pressures (the symmetric form is antisymmetric in i, j), walls
/// off, on a jittered block; also a_i against a brute-force sum. Round-off bound: the sum of
/// ~n k terms each with relative error eps, relative to sum_i m_i |a_i|: 1e-12 (double),
/// 1e-4 (float).
template <int Dim, class Scalar, class Kernel>
void check_momentum(double h_over_dx) {
  using V = Vec<Dim, Scalar>;
  Block<Dim, Scalar, Kernel> b(Dim == 2 ? 14 : 7, h_over_dx, 0, false, 0.2, false, 3);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Scalar> p_rho2(static_cast<std::size_t>(b.n()));
  for (Index i = 0; i < b.n(); ++i) p_rho2[i] = Scalar(1e4 * u(rng)) / (b.rho[i] * b.rho[i]);
  std::vector<V> a(p_rho2.size()), G(p_rho2.size());
  std::vector<Scalar> q(p_rho2.size());
  compute_fluid_gradient<Dim, Scalar>(b.ff, b.m(), G);
  for (Scalar gamma : {Scalar(1), Scalar(2)}) {  // gamma only scales the (absent) wall term
    compute_pressure_acceleration<Dim, Scalar>(b.ff, G, b.wall_grad, b.m(), p_rho2, gamma, q, a);
    Vec<Dim, double> total = Vec<Dim, double>::Zero();
    double scale = 0, worst = 0, amax = 0;
    for (Index i = 0; i < b.n(); ++i) {
      total += (double(b.m()[i]) * a[i].template cast<double>());
      scale += double(b.m()[i]) * double(a[i].norm());
      if (i % brute_stride != 0) continue;
      // Brute force: every other particle, the kernel evaluated here.
      Vec<Dim, double> ref = Vec<Dim, double>::Zero();
      for (Index j = 0; j < b.n(); ++j) {
        if (j == i) continue;
        const V d = b.x()[i] - b.x()[j];
        const Scalar r = d.norm();
        ref -= double(b.m()[j]) * (double(p_rho2[i]) + double(p_rho2[j])) * b.kernel.grad_w(d, r).template cast<double>();
      }
      worst = std::max(worst, (a[i].template cast<double>() - ref).norm());
      amax = std::max(amax, ref.norm());
    }
    const double tol = is_double<Scalar> ? 1e-12 : 1e-4;
    CHECK_MSG(total.norm() <= tol * scale, Kernel::name << " " << Dim << "D: |sum m a| = " << total.norm()
                                                        << ", sum m |a| = " << scale);
    CHECK_MSG(worst <= tol * amax, "a^p differs from brute force by " << worst << " (max |a| " << amax << ")");
    CHECK(scale > 0);
  }
}

/// a_ii < 0 and equal to the diagonal of A found by probing: A e_k = ppe_product(a^p(e_k)).
/// Small jittered sets in a tank (with walls, gamma 1 and 2) and without walls. Relative
/// 1e-10 (double): both are short sums of the same products in another order; 1e-4 (float).
template <int Dim, class Scalar, class Kernel>
void check_diagonal(double h_over_dx, int layers) {
  using V = Vec<Dim, Scalar>;
  for (bool with_walls : {false, true}) {
    Block<Dim, Scalar, Kernel> b(Dim == 2 ? 9 : (optimised ? 5 : 4), h_over_dx, with_walls ? layers : 0, false, 0.15, false, 5);
    const Index n = b.n();
    const Scalar dt = Scalar(1e-3);
    for (Scalar gamma : {Scalar(1), Scalar(2)}) {
      std::vector<Scalar> a_ii(static_cast<std::size_t>(n)), p_rho2(static_cast<std::size_t>(n)), ap(p_rho2.size());
      std::vector<V> a(p_rho2.size()), G(p_rho2.size()), m_a(p_rho2.size());
      std::vector<Scalar> q(p_rho2.size());
      compute_fluid_gradient<Dim, Scalar>(b.ff, b.m(), G);
      compute_ppe_diagonal<Dim, Scalar>(b.ff, b.wall_grad, b.m(), b.rho, dt, gamma, a_ii);
      double worst = 0, off_diag = 0;
      for (Index k = 0; k < n; ++k) {
        std::fill(p_rho2.begin(), p_rho2.end(), Scalar(0));
        p_rho2[k] = Scalar(1) / (b.rho[k] * b.rho[k]);  // p = e_k
        compute_pressure_acceleration<Dim, Scalar>(b.ff, G, b.wall_grad, b.m(), p_rho2, gamma, q, a);
        compute_ppe_product<Dim, Scalar>(b.ff, G, b.wall_grad, b.m(), a, dt, m_a, ap);
        CHECK_MSG(a_ii[k] < Scalar(0), "a_ii[" << k << "] = " << a_ii[k]);
        worst = std::max(worst, std::abs(double(ap[k]) - double(a_ii[k])) / std::abs(double(a_ii[k])));
        for (Index i = 0; i < n; ++i)
          if (i != k) off_diag = std::max(off_diag, std::abs(double(ap[i])));
      }
      const double tol = is_double<Scalar> ? 1e-10 : 1e-4;
      CHECK_MSG(worst <= tol, Kernel::name << " " << Dim << "D walls " << with_walls << " gamma " << gamma
                                           << ": max |A_kk - a_kk| / |a_kk| = " << worst);
      CHECK(off_diag > 0);  // A is not diagonal: the probe sees the neighbours too
      // Without walls the wall gradient is zero; with walls it is not (wall-adjacent particles).
      double g = 0;
      for (const auto& w : b.wall_grad) g = std::max(g, double(w.norm()));
      CHECK(with_walls ? g > 0 : g == 0);
    }
  }
}

/// (Drho/Dt) of a uniform translation is zero (exactly: u_i - u_j = 0), also with walls moving
/// along; of u = -c x it is positive for every particle and close to Dim c rho0 in the interior
/// (the lattice gradient moment, within 5 %, see test_kernels); matches brute force.
template <int Dim, class Scalar, class Kernel>
void check_density_rate(double h_over_dx) {
  using V = Vec<Dim, Scalar>;
  Block<Dim, Scalar, Kernel> b(Dim == 2 ? 14 : 8, h_over_dx, 0, false, 0.0, false);
  std::vector<Scalar> drho(static_cast<std::size_t>(b.n()));
  V u0;
  for (int a = 0; a < Dim; ++a) u0[a] = Scalar(0.3 + 0.7 * a);
  std::vector<V> u(drho.size(), u0);
  compute_density_rate<Dim, Scalar>(b.ff, {}, b.m(), u, drho);
  bool all_zero = true;
  for (Scalar d : drho) all_zero = all_zero && d == Scalar(0);
  CHECK_MSG(all_zero, "uniform translation changes the density");

  const Scalar c = Scalar(0.5);
  for (Index i = 0; i < b.n(); ++i) u[i] = -c * b.x()[i];
  compute_density_rate<Dim, Scalar>(b.ff, {}, b.m(), u, drho);
  double worst_brute = 0, interior_worst = 0, scale = double(Dim) * double(c) * 1000.0;
  for (Index i = 0; i < b.n(); ++i) {
    CHECK_MSG(drho[i] > Scalar(0), "compression gives drho/dt[" << i << "] = " << drho[i]);
    if (b.depth(i) >= b.kernel.support()) interior_worst = std::max(interior_worst, std::abs(double(drho[i]) / scale - 1));
    if (i % brute_stride != 0) continue;
    double ref = 0;
    for (Index j = 0; j < b.n(); ++j) {
      if (j == i) continue;
      const V d = b.x()[i] - b.x()[j];
      ref += double(b.m()[j]) * double((u[i] - u[j]).dot(b.kernel.grad_w(d, d.norm())));
    }
    worst_brute = std::max(worst_brute, std::abs(double(drho[i]) - ref) / scale);
  }
  CHECK_MSG(worst_brute <= (is_double<Scalar> ? 1e-12 : 1e-5), "density rate differs from brute force by " << worst_brute);
  CHECK_MSG(interior_worst <= 0.05, Kernel::name << " " << Dim << "D: interior drho/dt vs Dim c rho0: " << interior_worst);
}

/// With walls: a translation of fluid and walls together is still zero; fluid moving against
/// walls at rest is not (the wall term is there).
template <int Dim, class Scalar>
void check_density_rate_walls() {
  using V = Vec<Dim, Scalar>;
  using K = CubicSpline<Dim, Scalar>;
  Block<Dim, Scalar, K> b(Dim == 2 ? 8 : 5, 1.0, 2, false, 0.1, false);
  V u0;
  for (int a = 0; a < Dim; ++a) u0[a] = Scalar(1 - 0.4 * a);
  std::vector<V> u(static_cast<std::size_t>(b.n()), u0), vb(static_cast<std::size_t>(b.scene.boundary.size()), u0);
  std::vector<Scalar> drho(u.size());
  auto w = b.wall();
  w.v = vb;
  compute_density_rate<Dim, Scalar>(b.ff, w, b.m(), u, drho);
  bool all_zero = true;
  for (Scalar d : drho) all_zero = all_zero && d == Scalar(0);
  CHECK_MSG(all_zero, "fluid and walls translating together change the density");
  compute_density_rate<Dim, Scalar>(b.ff, b.wall(), b.m(), u, drho);  // walls at rest
  double largest = 0;
  for (Scalar d : drho) largest = std::max(largest, std::abs(double(d)));
  CHECK(largest > 0);
}

}  // namespace

TEST_CASE("interior lattice density is rho0") {
  const ThreadScope one(1);
  check_interior_density<2, double, CubicSpline<2, double>>(1.0);
  check_interior_density<3, double, CubicSpline<3, double>>(1.0);
  check_interior_density<2, double, WendlandC2<2, double>>(1.5);
  check_interior_density<3, double, WendlandC2<3, double>>(1.5);
  check_interior_density<2, float, CubicSpline<2, float>>(1.0);
  check_interior_density<3, float, WendlandC2<3, float>>(1.5);
}

TEST_CASE("near-wall lattice density is rho0") {
  const ThreadScope one(1);
  check_wall_density<2, double>();
  check_wall_density<3, double>();
  check_wall_density<2, float>();
  check_wall_density<3, float>();
}

TEST_CASE("fluid-fluid pressure force sums to zero") {
  const ThreadScope one(1);
  check_momentum<2, double, CubicSpline<2, double>>(1.0);
  check_momentum<3, double, CubicSpline<3, double>>(1.0);
  check_momentum<2, double, WendlandC2<2, double>>(1.5);
  check_momentum<3, double, WendlandC2<3, double>>(1.5);
  check_momentum<2, float, CubicSpline<2, float>>(1.0);
  check_momentum<3, float, WendlandC2<3, float>>(1.5);
  check_momentum<3, float, CubicSpline<3, float>>(1.0);  // 3D float: util/xyz_simd.hpp's rows on AVX2 builds
}

TEST_CASE("a_ii is negative and equals the probed diagonal of A") {
  const ThreadScope one(1);
  check_diagonal<2, double, CubicSpline<2, double>>(1.0, 2);
  check_diagonal<3, double, CubicSpline<3, double>>(1.0, 2);
  check_diagonal<2, double, WendlandC2<2, double>>(1.5, 3);
  check_diagonal<3, double, WendlandC2<3, double>>(1.5, 3);
  check_diagonal<2, float, CubicSpline<2, float>>(1.0, 2);
  check_diagonal<3, float, CubicSpline<3, float>>(1.0, 2);
}

TEST_CASE("density rate of translation and compression") {
  const ThreadScope one(1);
  check_density_rate<2, double, CubicSpline<2, double>>(1.0);
  check_density_rate<3, double, CubicSpline<3, double>>(1.0);
  check_density_rate<2, double, WendlandC2<2, double>>(1.5);
  check_density_rate<3, double, WendlandC2<3, double>>(1.5);
  check_density_rate<2, float, CubicSpline<2, float>>(1.0);
  check_density_rate<3, float, CubicSpline<3, float>>(1.0);
  check_density_rate_walls<2, double>();
  check_density_rate_walls<3, double>();
}

/// The Laplacian viscosity (Morris et al. 1997) of every row against a brute-force double sum
/// over every pair, on a jittered block with a random velocity field, walls off: relative to
/// the largest |a|, 1e-12 (double), 1e-4 (float). A uniform velocity gives exactly zero.
template <int Dim, class Scalar, class Kernel>
void check_viscosity(double h_over_dx) {
  using V = Vec<Dim, Scalar>;
  Block<Dim, Scalar, Kernel> b(Dim == 2 ? 14 : 7, h_over_dx, 0, false, 0.2, false, 4);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<V> v(static_cast<std::size_t>(b.n())), a(v.size(), V::Zero());
  for (auto& vi : v)
    for (int c = 0; c < Dim; ++c) vi[c] = Scalar(u(rng));
  const Scalar nu = Scalar(0.01), h = b.scene.h;
  add_laplacian_viscosity<Dim, Scalar>(b.ff, b.wall(), false, b.scene.domain, b.x(), {}, v, b.m(), b.rho, nu, h, a);
  const double eta2 = 0.01 * double(h) * double(h);
  double worst = 0, amax = 0;
  for (Index i = 0; i < b.n(); ++i) {
    Vec<Dim, double> ref = Vec<Dim, double>::Zero();
    for (Index j = 0; j < b.n(); ++j) {
      if (j == i) continue;
      const V d = b.x()[i] - b.x()[j];
      const Scalar r = d.norm();
      if (!(r < b.kernel.support())) continue;
      const Vec<Dim, double> dd = d.template cast<double>(), g = b.kernel.grad_w(d, r).template cast<double>();
      const double ri = b.rho[i], rj = b.rho[j];
      ref += double(b.m()[j]) * (ri + rj) / (ri * rj) * dd.dot(g) / (dd.squaredNorm() + eta2) *
             (v[i] - v[j]).template cast<double>();
    }
    ref *= double(nu);
    worst = std::max(worst, (a[i].template cast<double>() - ref).norm());
    amax = std::max(amax, ref.norm());
  }
  const double tol = is_double<Scalar> ? 1e-12 : 1e-4;
  CHECK(amax > 0);
  CHECK_MSG(worst <= tol * amax, Kernel::name << " " << Dim << "D: viscosity differs from brute force by " << worst
                                              << " (max |a| " << amax << ")");
  std::vector<V> same(v.size(), v[0]), a0(v.size(), V::Zero());
  add_laplacian_viscosity<Dim, Scalar>(b.ff, b.wall(), false, b.scene.domain, b.x(), {}, same, b.m(), b.rho, nu, h, a0);
  bool zero = true;
  for (const auto& ai : a0) zero = zero && ai == V::Zero();
  CHECK_MSG(zero, "a uniform velocity has a viscous force");
}

TEST_CASE("Laplacian viscosity matches the brute-force sum") {
  const ThreadScope one(1);
  check_viscosity<2, double, CubicSpline<2, double>>(1.0);
  check_viscosity<3, double, CubicSpline<3, double>>(1.0);
  check_viscosity<3, float, CubicSpline<3, float>>(1.0);
  check_viscosity<3, float, WendlandC2<3, float>>(1.5);
}

/// The PPE product with m_a one entry longer than the particles (as the solver passes it: the
/// 3D float rows then read m_j a_j without testing for the last particle) gives the same bits
/// as with m_a of the particles only, and matches the brute-force sum
/// dt^2 [a_i.(G_i + g_i) - sum_j m_j a_j.gradW_ij]. Jittered block in a tank, random a.
template <int Dim, class Scalar, class Kernel>
void check_padded_product(double h_over_dx) {
  using V = Vec<Dim, Scalar>;
  Block<Dim, Scalar, Kernel> b(Dim == 2 ? 9 : 6, h_over_dx, 2, false, 0.15, false, 5);
  const auto n = static_cast<std::size_t>(b.n());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<V> a(n), G(n), m_a(n), m_a_padded(n + 1, V::Zero());
  for (auto& ai : a)
    for (int d = 0; d < Dim; ++d) ai[d] = Scalar(u(rng));
  compute_fluid_gradient<Dim, Scalar>(b.ff, b.m(), G);
  const Scalar dt = Scalar(1e-3);
  std::vector<Scalar> ap(n), ap_padded(n);
  compute_ppe_product<Dim, Scalar>(b.ff, G, b.wall_grad, b.m(), a, dt, m_a, ap);
  compute_ppe_product<Dim, Scalar>(b.ff, G, b.wall_grad, b.m(), a, dt, m_a_padded, ap_padded);
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    CHECK_MSG(ap[i] == ap_padded[i], "row " << i << ": " << ap[i] << " against " << ap_padded[i] << " padded");
    double ref = a[i].template cast<double>().dot((G[i] + b.wall_grad[i]).template cast<double>());
    for (Index k = b.ff.list.begin(Index(i)); k < b.ff.list.end(Index(i)); ++k) {
      const auto j = static_cast<std::size_t>(b.ff.list.indices[k]);
      ref -= double(b.m()[j]) * a[j].template cast<double>().dot(b.ff.grad_w[k].template cast<double>());
    }
    ref *= double(dt) * double(dt);
    worst = std::max(worst, std::abs(ref - double(ap[i])));
    scale = std::max(scale, std::abs(ref));
  }
  CHECK(scale > 0);
  CHECK_MSG(worst <= (is_double<Scalar> ? 1e-12 : 1e-4) * scale, "product differs from brute force by " << worst);
}

/// The extrapolated wall's force row, sum_b Psi_b p_b gradW_ib (wall_pressure_gradient_row; the
/// 3D and 2D float SIMD rows on AVX2 builds), against a double sum over the fluid-wall pairs
/// for random sample pressures, relative 1e-12 (double) / 1e-5 (float) of the largest row.
template <int Dim, class Scalar, class Kernel>
void check_wall_force_row(double h_over_dx) {
  Block<Dim, Scalar, Kernel> b(Dim == 2 ? 9 : 5, h_over_dx, 2, false, 0.15, false, 5);
  const BoundaryView<Dim, Scalar> w = b.wall();
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(0, 2e4);
  std::vector<Scalar> p_b(b.psi.size());
  for (auto& pb : p_b) pb = Scalar(u(rng));
  double worst = 0, scale = 0;
  int rows = 0;
  for (Index i = 0; i < b.n(); ++i) {
    Vec<Dim, double> ref = Vec<Dim, double>::Zero();
    for (Index k = b.fb.list.begin(i); k < b.fb.list.end(i); ++k) {
      const auto s = static_cast<std::size_t>(b.fb.list.indices[k]);
      ref += double(b.psi[s]) * double(p_b[s]) * b.fb.grad_w[k].template cast<double>();
    }
    rows += b.fb.list.end(i) - b.fb.list.begin(i) >= 3 ? 1 : 0;
    const Vec<Dim, Scalar> row = wall_pressure_gradient_row<Dim, Scalar>(i, w, std::span<const Scalar>(p_b));
    worst = std::max(worst, (row.template cast<double>() - ref).norm());
    scale = std::max(scale, ref.norm());
  }
  CHECK(rows > 10 && scale > 0);
  CHECK_MSG(worst <= (is_double<Scalar> ? 1e-12 : 1e-5) * scale, Dim << "D: wall force row differs by " << worst << " of " << scale);
}

TEST_CASE("the wall pressure force row matches the pair sum") {
  check_wall_force_row<2, double, CubicSpline<2, double>>(1.0);
  check_wall_force_row<2, float, CubicSpline<2, float>>(1.0);
  check_wall_force_row<2, float, WendlandC2<2, float>>(1.5);
  check_wall_force_row<3, float, CubicSpline<3, float>>(1.0);
}

TEST_CASE("the PPE product reads a padded m_a to the same bits") {
  check_padded_product<2, double, CubicSpline<2, double>>(1.0);
  check_padded_product<3, double, CubicSpline<3, double>>(1.0);
  check_padded_product<2, float, CubicSpline<2, float>>(1.0);  // 2D float: two pairs per vector (row_sum_xy)
  check_padded_product<2, float, WendlandC2<2, float>>(1.5);
  check_padded_product<3, float, CubicSpline<3, float>>(1.0);
  check_padded_product<3, float, WendlandC2<3, float>>(1.5);
}

// The warm start's factor (solver/jacobi.hpp): 1 while the PPE diagonal at most doubled since
// the previous solve, 2 d'/d beyond, so |d| x factor never exceeds 2 |d'|; 0 without a
// previous diagonal or a current one.
TEST_CASE("warm start scale follows the diagonal") {
  CHECK(warm_start_scale(-1.0, -1.0) == 1.0);
  CHECK(warm_start_scale(-1.0, -2.0) == 1.0);
  CHECK(warm_start_scale(-2.0, -1.0) == 1.0);  // a smaller diagonal: the same pressure does less
  CHECK_NEAR(warm_start_scale(-1.0, -4.0), 0.5, 1e-15);
  CHECK_NEAR(warm_start_scale(-7.5e-8f, -1.6e-5f), 2 * 7.5e-8 / 1.6e-5, 1e-9);  // the 3D dam break's case
  CHECK(warm_start_scale(0.0, -1.0) == 0.0);
  CHECK(warm_start_scale(-1.0, 0.0) == 0.0);
  CHECK(warm_start_scale(-1.0, std::nan("")) == 0.0);
  for (double d = -1e-3; d > -1e3; d *= 1.7) CHECK(std::abs(d) * warm_start_scale(-0.25, d) <= 0.5 * (1 + 1e-15));
}
