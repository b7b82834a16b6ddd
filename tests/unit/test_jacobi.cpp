// relaxed_jacobi (solver/jacobi.hpp, docs/method.md §2) on its own, with a source given per
// particle: the operator it applies against an O(n^2) evaluation of the formulas of method.md
// §2 (no neighbour list, no call into sph/pressure.hpp's rows); a small system it must solve;
// the iteration limits, the clamp p >= 0, the warm start and the error measure it reports.
// The scene: a jittered fluid block with unequal masses in an open tank of two wall layers, in
// 2D and 3D.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "../support/check.hpp"
#include "unisph/boundary/samplers.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/solver/jacobi.hpp"
#include "unisph/solver/scene.hpp"
#include "unisph/sph/density.hpp"
#include "unisph/sph/pressure.hpp"
#include "unisph/util/parallel.hpp"

using namespace unisph;

namespace {

/// A source given per particle (the policy interface of solver/sources.hpp).
struct GivenSource {
  static constexpr const char* name = "given";
  static constexpr bool divergence = false;
  const std::vector<double>* s = nullptr;
  double operator()(const SourceContext<double>&, Index i) const { return (*s)[static_cast<std::size_t>(i)]; }
};

/// The jittered block in its tank, with what a JacobiSystem reads and the scratch it writes.
template <int Dim>
struct System {
  using V = Vec<Dim, double>;
  using K = CubicSpline<Dim, double>;
  Scene<Dim, double> scene;
  K kernel;
  PairTable<Dim, double> ff, fb;
  std::vector<double> m, psi, rho, drho_dt, diag0, source, a_ii, p_rho2, residual, q;
  std::vector<V> wall_grad, grad_sum, a_p, m_a;
  double dt = 2e-3, gamma = 2;

  /// side^Dim particles of spacing 0.1, jittered by up to `jitter` dx, masses 0.8-1.2 rho0 dx^d;
  /// `lone`: one more particle far above the block, without any neighbour.
  System(int side, double jitter, bool lone) : scene(make_scene(side)), kernel(scene.h) {
    const double dx = scene.dx;
    const V lo = V::Zero(), hi = V::Constant(side * dx);
    auto pts = sample_box<Dim, double>(lo, hi, dx);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (auto& x : pts)
      for (int a = 0; a < Dim; ++a) x[a] += jitter * dx * u(rng);
    if (lone) {
      V far = V::Constant(0.5 * side * dx);
      far[Dim - 1] = 2.5 * side * dx;
      pts.push_back(far);
    }
    scene.add_fluid(pts);
    scene.add_boundary(sample_tank<Dim, double>(lo, hi, dx, 2, true));
    auto mass = scene.fluid[scene.mass];
    for (auto& mi : mass) mi *= 1 + 0.2 * u(rng);
    m.assign(mass.begin(), mass.end());
    const auto vol = scene.boundary[scene.wall_volume];
    for (double v : vol) psi.push_back(scene.rho0 * v);
    build_tables();
    const std::size_t n = m.size();
    rho.assign(n, 0);
    wall_grad.assign(n, V::Zero());
    BoundaryView<Dim, double> wall;
    wall.pairs = &fb;
    wall.psi = psi;
    compute_density<Dim, double>(ff, wall, m, kernel.w(0), rho);
    compute_wall_gradient<Dim, double>(wall, static_cast<Index>(n), wall_grad);
    // The diagonal without dt^2 and G_i, as the solver hands them to the solve.
    diag0.assign(n, 0);
    grad_sum.assign(n, V::Zero());
    for (std::size_t i = 0; i < n; ++i)
      diag0[i] = ppe_diagonal_row(Index(i), ff, wall_grad[i], std::span<const double>(m), std::span<const double>(rho),
                                  1.0, gamma, &grad_sum[i]);
    drho_dt.assign(n, 0);
    for (auto* v : {&source, &a_ii, &p_rho2, &residual, &q}) v->assign(n, 0);
    a_p.assign(n, V::Zero());
    m_a.assign(n, V::Zero());
  }

  static Scene<Dim, double> make_scene(int side) {
    Domain<Dim, double> d;
    d.min = V::Constant(-1.0);
    d.max = V::Constant(0.1 * side + 1.0);
    d.max[Dim - 1] = 0.1 * side * 3 + 1.0;
    return Scene<Dim, double>::template for_kernel<K>(d, 0.1, 1.0, 1000.0);
  }

  void build_tables() {
    const auto x = scene.fluid.x();
    const auto xb = scene.boundary.x();
    CellGrid<Dim, double> grid(scene.domain, scene.domain.min, scene.domain.max, kernel.support());
    grid.build(x, scene.fluid.id());
    build_neighbor_list<Dim, double>(grid, x, x, true, ff.list);
    compute_pair_kernels<Dim, double>(kernel, scene.domain, x, x, ff);
    CellGrid<Dim, double> wgrid(scene.domain, scene.domain.min, scene.domain.max, kernel.support());
    wgrid.build(xb, scene.boundary.id());
    build_neighbor_list<Dim, double>(wgrid, xb, x, false, fb.list);
    compute_pair_kernels<Dim, double>(kernel, scene.domain, xb, x, fb);
  }

  Index n() const { return static_cast<Index>(m.size()); }

  JacobiSystem<Dim, double> jacobi(std::span<const double> diag_prev = {}) {
    return {.ff = &ff, .wall_grad = wall_grad, .m = m, .rho = rho, .drho_dt = drho_dt, .dt = dt,
            .rho0 = scene.rho0, .gamma = gamma, .diag0 = diag0, .grad_sum = grad_sum, .diag_prev = diag_prev,
            .source = source, .a_ii = a_ii, .p_rho2 = p_rho2, .residual = residual, .a_p = a_p, .m_a = m_a, .q = q};
  }

  SolveStats solve(const std::vector<double>& s, const JacobiControl& ctl, std::vector<double>& p) {
    return relaxed_jacobi<Dim, double>(GivenSource{&s}, jacobi(), ctl, std::span<double>(p));
  }

  // ---- the O(n^2) reference: every fluid particle and wall sample, method.md §2 -------------
  /// grad W(x_i - y) when |x_i - y| is inside the support, else zero.
  V grad(const V& xi, const V& y) const {
    const V d = xi - y;
    const double r = d.norm();
    return r < kernel.support() ? V(kernel.grad_w(d, r)) : V(V::Zero());
  }

  /// a_i^p = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) gradW_ij - gamma sum_b Psi_b (p_i/rho_i^2) gradW_ib
  std::vector<V> brute_acceleration(const std::vector<double>& p) const {
    const auto x = scene.fluid.x();
    const auto xb = scene.boundary.x();
    std::vector<V> a(m.size(), V::Zero());
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double pi = p[i] / (rho[i] * rho[i]);
      for (std::size_t j = 0; j < m.size(); ++j) a[i] -= m[j] * (pi + p[j] / (rho[j] * rho[j])) * grad(x[i], x[j]);
      for (std::size_t b = 0; b < psi.size(); ++b) a[i] -= gamma * psi[b] * pi * grad(x[i], xb[b]);
    }
    return a;
  }

  /// (A p)_i = dt^2 [ sum_j m_j (a_i - a_j).gradW_ij + sum_b Psi_b a_i.gradW_ib ]
  std::vector<double> brute_product(const std::vector<double>& p) const {
    const auto x = scene.fluid.x();
    const auto xb = scene.boundary.x();
    const std::vector<V> a = brute_acceleration(p);
    std::vector<double> ap(m.size(), 0);
    for (std::size_t i = 0; i < m.size(); ++i) {
      double sum = 0;
      for (std::size_t j = 0; j < m.size(); ++j) sum += m[j] * (a[i] - a[j]).dot(grad(x[i], x[j]));
      for (std::size_t b = 0; b < psi.size(); ++b) sum += psi[b] * a[i].dot(grad(x[i], xb[b]));
      ap[i] = dt * dt * sum;
    }
    return ap;
  }

  /// The reported error of p (jacobi.hpp, method.md §2 "Convergence" and its deviation):
  /// avg_i e_i / rho0, r_i = (A p)_i - s_i, e_i = |r_i| where p_i > 0 (or no clamp), max(0, r_i)
  /// where p_i = 0.
  double brute_error(const std::vector<double>& s, const std::vector<double>& p, bool clamp) const {
    const std::vector<double> ap = brute_product(p);
    double sum = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double r = ap[i] - s[i];
      sum += (p[i] > 0 || !clamp) ? std::abs(r) : std::max(0.0, r);
    }
    return sum / (double(m.size()) * scene.rho0);
  }
};

double max_abs(const std::vector<double>& v) {
  double w = 0;
  for (double x : v) w = std::max(w, std::abs(x));
  return w;
}

/// Pressures 200-1200 Pa (all > 0), or centred on 0 (about half negative) with `signed_`.
std::vector<double> random_pressure(Index n, unsigned seed, bool signed_ = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> p(static_cast<std::size_t>(n));
  for (auto& x : p) x = signed_ ? 1000 * (u(rng) - 0.5) : 200 + 1000 * u(rng);
  return p;
}

/// One operator application and nothing else: p^0 = p, the error accepted at once.
JacobiControl one_application() {
  JacobiControl c;
  c.min_iterations = 1;
  c.max_iterations = 1;
  c.tolerance = std::numeric_limits<double>::infinity();
  c.warm_start = 1;
  c.clamp = false;
  return c;
}

template <int Dim>
void check_product(int side) {
  System<Dim> sys(side, 0.2, false);
  CHECK(sys.fb.nnz() > 0);
  const std::vector<double> p_in = random_pressure(sys.n(), 3, true);
  const std::vector<double> zero(p_in.size(), 0.0);
  std::vector<double> p = p_in;
  const SolveStats st = sys.solve(zero, one_application(), p);
  CHECK(st.iterations == 1 && st.converged);
  CHECK_MSG(p == p_in, Dim << "D: a warm start of 1 without clamp keeps p");
  // residual = s - A p = -A p; a_p = a^p(p).
  const std::vector<double> ap = sys.brute_product(p_in);
  const std::vector<Vec<Dim, double>> acc = sys.brute_acceleration(p_in);
  const double scale = max_abs(ap);
  double worst = 0, worst_a = 0, scale_a = 0;
  for (std::size_t i = 0; i < ap.size(); ++i) {
    worst = std::max(worst, std::abs(-sys.residual[i] - ap[i]));
    worst_a = std::max(worst_a, (sys.a_p[i] - acc[i]).norm());
    scale_a = std::max(scale_a, acc[i].norm());
  }
  std::printf("%dD, %lld particles, %lld wall pairs: max |A p| %.4g kg/m^3, max |a^p| %.4g m/s^2; "
              "differences from brute force %.3g, %.3g (relative)\n",
              Dim, (long long)sys.n(), (long long)sys.fb.nnz(), scale, scale_a, worst / scale, worst_a / scale_a);
  CHECK(scale > 0 && scale_a > 0);
  CHECK_MSG(worst <= 1e-11 * scale, Dim << "D: A p differs from brute force by " << worst << " (max |A p| " << scale << ")");
  CHECK_MSG(worst_a <= 1e-11 * scale_a, Dim << "D: a^p differs from brute force by " << worst_a);
}

/// s = A p_true with p_true > 0 everywhere: the solve must find p_true.
template <int Dim>
void check_solves(int side) {
  System<Dim> sys(side, 0.2, false);
  const std::vector<double> p_true = random_pressure(sys.n(), 11);
  const std::vector<double> s = sys.brute_product(p_true);
  JacobiControl c;
  c.omega = 0.5;
  c.tolerance = 1e-10;
  c.max_iterations = 20000;
  c.warm_start = 0;
  std::vector<double> p(p_true.size(), 0.0);
  const SolveStats st = sys.solve(s, c, p);
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) worst = std::max(worst, std::abs(p[i] - p_true[i]));
  const double eta = sys.brute_error(s, p, true);
  std::printf("%dD, %lld particles: converged %d after %d iterations, error %.3g (brute force %.3g), "
              "max |p - p_true| %.3g Pa of %.4g Pa, max |s| %.3g kg/m^3\n",
              Dim, (long long)sys.n(), int(st.converged), st.iterations, st.error, eta, worst, max_abs(p_true), max_abs(s));
  CHECK(st.converged);
  CHECK(st.error <= c.tolerance);
  CHECK_NEAR(st.error, eta, 1e-9 * c.tolerance + 1e-6 * eta);
  CHECK_MSG(worst <= 1e-3 * max_abs(p_true), Dim << "D: max |p - p_true| = " << worst << " Pa");
}

}  // namespace

TEST_CASE("A p and a^p equal a brute-force evaluation (jittered block, walls)") {
  check_product<2>(8);
  check_product<3>(4);
}

TEST_CASE("solves a small system to its known solution") {
  check_solves<2>(6);
  check_solves<3>(3);
}

TEST_CASE("min_iterations and max_iterations are honoured") {
  System<2> sys(6, 0.2, false);
  const std::vector<double> zero(static_cast<std::size_t>(sys.n()), 0.0);
  // Zero source, zero pressure: the error is 0 at once, so only min_iterations keeps it going.
  for (int min_it : {1, 2, 5}) {
    JacobiControl c;
    c.min_iterations = min_it;
    c.warm_start = 0;
    std::vector<double> p(zero.size(), 1.0);
    const SolveStats st = sys.solve(zero, c, p);
    CHECK_MSG(st.iterations == min_it && st.converged, "min_iterations " << min_it << ": " << st.iterations << " iterations");
    CHECK(st.error == 0);
  }
  // Tolerance 0 with a non-trivial source: never met, stops after exactly max_iterations.
  const std::vector<double> s = sys.brute_product(random_pressure(sys.n(), 5));
  for (int max_it : {1, 3, 17}) {
    JacobiControl c;
    c.tolerance = 0;
    c.max_iterations = max_it;
    c.warm_start = 0;
    std::vector<double> p(zero.size(), 0.0);
    const SolveStats st = sys.solve(s, c, p);
    CHECK_MSG(st.iterations == max_it && !st.converged, "max_iterations " << max_it << ": " << st.iterations << " iterations");
    CHECK(st.error > 0);
    // a_p is a^p of the pressure returned, also when the last update came after the last error.
    const auto acc = sys.brute_acceleration(p);
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      worst = std::max(worst, (sys.a_p[i] - acc[i]).norm());
      scale = std::max(scale, acc[i].norm());
    }
    CHECK_MSG(scale > 0 && worst <= 1e-11 * scale, "max_iterations " << max_it << ": a_p is not a^p(p): " << worst);
  }
}

TEST_CASE("Chebyshev acceleration reaches the known solution in fewer iterations") {
  // The system of "solves a small system": the accelerated solve must reach the same solution
  // (same tolerance, the brute-force error agreeing) with fewer operator applications.
  System<3> sys(3, 0.2, false);
  const std::vector<double> p_true = random_pressure(sys.n(), 11);
  const std::vector<double> s = sys.brute_product(p_true);
  int iterations[2] = {0, 0};
  for (int cheb : {0, 1}) {
    JacobiControl c;
    c.tolerance = 1e-8;
    c.max_iterations = 20000;
    c.warm_start = 0;
    c.chebyshev = cheb == 1;
    std::vector<double> p(p_true.size(), 0.0);
    const SolveStats st = sys.solve(s, c, p);
    double worst = 0;
    for (std::size_t i = 0; i < p.size(); ++i) worst = std::max(worst, std::abs(p[i] - p_true[i]));
    std::printf("chebyshev %d: converged %d after %d iterations, error %.3g (brute force %.3g), max |p - p_true| %.3g Pa\n",
                cheb, int(st.converged), st.iterations, st.error, sys.brute_error(s, p, true), worst);
    CHECK(st.converged && st.error <= c.tolerance);
    CHECK_NEAR(st.error, sys.brute_error(s, p, true), 1e-9 * c.tolerance + 1e-6 * st.error);
    CHECK_MSG(worst <= 1e-2 * max_abs(p_true), "max |p - p_true| = " << worst << " Pa");
    iterations[cheb] = st.iterations;
  }
  // (AVX-512 host, release: 55 plain, 41 accelerated.)
  CHECK_MSG(5 * iterations[1] < 4 * iterations[0], iterations[0] << " plain, " << iterations[1] << " accelerated");
}

TEST_CASE("the trailing update returns one update past the iterate that passed the test") {
  // With trailing_update the stop test reads p^k and the solve returns p^(k+1): the same
  // p as a solve without it stopped by max_iterations = k + 1 (which updates after its last
  // evaluated error), with the same iterations and a_p = a^p of the returned p.
  System<2> sys(6, 0.2, false);
  const std::vector<double> s = sys.brute_product(random_pressure(sys.n(), 7));
  for (int min_it : {1, 2, 4}) {
    JacobiControl c;
    c.tolerance = 2e-4;
    c.min_iterations = min_it;
    c.warm_start = 0;
    std::vector<double> plain(static_cast<std::size_t>(sys.n()), 0.0);
    const SolveStats a = sys.solve(s, c, plain);
    c.trailing_update = true;
    std::vector<double> trailing(plain.size(), 0.0);
    const SolveStats b = sys.solve(s, c, trailing);
    const auto acc = sys.brute_acceleration(trailing);
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < trailing.size(); ++i) {
      worst = std::max(worst, (sys.a_p[i] - acc[i]).norm());
      scale = std::max(scale, acc[i].norm());
    }
    JacobiControl capped = c;
    capped.trailing_update = false;
    capped.tolerance = 0;
    capped.max_iterations = b.iterations;
    std::vector<double> reference(plain.size(), 0.0);
    sys.solve(s, capped, reference);
    std::printf("min_iterations %d: %d iterations without the trailing update (error %.3g), %d with it (tested %.3g, "
                "returned %.3g)\n", min_it, a.iterations, a.error, b.iterations, b.error, sys.brute_error(s, trailing, true));
    CHECK(a.converged && b.converged);
    // The same test, its minimum one iterate earlier.
    CHECK_MSG(b.iterations <= a.iterations && b.iterations >= std::max(1, min_it - 1),
              "min_iterations " << min_it << ": " << a.iterations << " and " << b.iterations << " iterations");
    CHECK_MSG(trailing == reference, "min_iterations " << min_it << ": the returned p is not p^(k+1)");
    CHECK_MSG(scale > 0 && worst <= 1e-11 * scale, "a_p is not a^p of the returned p: " << worst);
    CHECK(sys.brute_error(s, trailing, true) <= b.error);  // the update past a passing iterate (here) improves it
  }
  // A solve that passes at once (zero source and pressure) stops one residual pass earlier:
  // p^max(1, min_iterations - 1) after max(1, min_iterations - 1) evaluations.
  const std::vector<double> zero(static_cast<std::size_t>(sys.n()), 0.0);
  for (int min_it : {1, 2, 5}) {
    JacobiControl c;
    c.min_iterations = min_it;
    c.warm_start = 0;
    c.trailing_update = true;
    std::vector<double> p(zero.size(), 1.0);
    const SolveStats st = sys.solve(zero, c, p);
    CHECK_MSG(st.iterations == std::max(1, min_it - 1) && st.converged, "min_iterations " << min_it << ": " << st.iterations);
  }
}

TEST_CASE("the clamp keeps p >= 0, and without it the solve reaches negative pressures") {
  System<2> sys(6, 0.2, false);
  const std::vector<double> p_true = random_pressure(sys.n(), 9, true);  // about half negative
  const std::vector<double> s = sys.brute_product(p_true);
  JacobiControl c;
  c.tolerance = 1e-9;
  c.max_iterations = 20000;
  c.warm_start = 0;
  std::vector<double> p(p_true.size(), 0.0);
  const SolveStats clamped = sys.solve(s, c, p);
  const double lowest = *std::min_element(p.begin(), p.end());
  const auto zeros = std::count(p.begin(), p.end(), 0.0);
  std::printf("clamped: %d iterations, lowest p %.3g Pa, %lld of %lld at 0\n", clamped.iterations, lowest, (long long)zeros,
              (long long)sys.n());
  CHECK(lowest >= 0);
  CHECK(zeros > 0);
  // The reported error is that of the clamp's measure (deficits of p = 0 rows count zero).
  if (clamped.converged) CHECK_NEAR(clamped.error, sys.brute_error(s, p, true), 1e-6 * c.tolerance);
  c.clamp = false;
  std::fill(p.begin(), p.end(), 0.0);
  const SolveStats free = sys.solve(s, c, p);
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) worst = std::max(worst, std::abs(p[i] - p_true[i]));
  std::printf("unclamped: converged %d after %d iterations, max |p - p_true| %.3g Pa\n", int(free.converged), free.iterations,
              worst);
  CHECK(free.converged);
  CHECK(*std::min_element(p.begin(), p.end()) < 0);
  CHECK_MSG(worst <= 1e-3 * max_abs(p_true), "unclamped: max |p - p_true| = " << worst << " Pa");
}

TEST_CASE("warm start scaled by warm_start and the diagonal's growth, no pressure without neighbours") {
  System<2> sys(6, 0.2, true);
  const Index lone = sys.n() - 1;
  CHECK(sys.diag0[static_cast<std::size_t>(lone)] == 0);
  const std::vector<double> p_in = random_pressure(sys.n(), 4);
  const std::vector<double> zero(p_in.size(), 0.0);
  JacobiControl c = one_application();
  c.warm_start = 0.5;
  // Unscaled (no previous diagonal): p^0 = 0.5 p; the lone particle gets 0.
  std::vector<double> p = p_in;
  sys.solve(zero, c, p);
  for (Index i = 0; i < sys.n(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double expected = i == lone ? 0.0 : 0.5 * p_in[k];
    CHECK_MSG(p[k] == expected, "particle " << i << ": p^0 = " << p[k] << ", expected " << expected);
  }
  // Scaled: every diagonal 4x the previous one (factor 2 d'/d = 0.5), except particle 0's, the
  // same as before (factor 1): p^0 = 0.25 p and 0.5 p.
  std::vector<double> prev = sys.diag0;
  for (std::size_t k = 1; k < prev.size(); ++k) prev[k] *= 0.25;
  p = p_in;
  relaxed_jacobi<2, double>(GivenSource{&zero}, sys.jacobi(prev), c, std::span<double>(p));
  CHECK(p[0] == 0.5 * p_in[0]);
  for (std::size_t k = 1; k + 1 < p.size(); ++k)
    CHECK_MSG(std::abs(p[k] - 0.25 * p_in[k]) <= 1e-12 * p_in[k], "particle " << k << ": " << p[k] << " vs " << 0.25 * p_in[k]);
  CHECK(p.back() == 0);
}
