// Kernels (CubicSpline, WendlandC2; 2D and 3D; float and double): normalisation by radial
// quadrature, lattice sums at the default h/dx, grad_w against central differences of w,
// compact support, and the vanishing gradient sum over a symmetric lattice neighbourhood.
// Reference values are computed here, in double, independently of the kernel code paths
// under test (quadrature, finite differences, explicit lattice loops).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "../support/check.hpp"
#include "unisph/boundary/samplers.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/kernel/wendland_c2.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/solver/scene.hpp"
#include "unisph/sph/density.hpp"

using namespace unisph;

namespace {

template <class Scalar>
constexpr bool is_double = std::is_same_v<Scalar, double>;

/// Composite Simpson rule of f over [a, b] with n (even) intervals.
template <class F>
double simpson(F&& f, double a, double b, int n) {
  const double hstep = (b - a) / n;
  double s = f(a) + f(b);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4.0 : 2.0) * f(a + k * hstep);
  return s * hstep / 3.0;
}

/// Integral of W over R^Dim: int_0^support S_d r^(d-1) W(r) dr, S_2 = 2 pi, S_3 = 4 pi.
/// Split at r = h (the cubic spline's knot; harmless for Wendland): each piece is a
/// polynomial times r^(d-1), integrated by Simpson with 4000 intervals. For a polynomial of
/// degree <= 6 the Simpson error is ~ (b-a) h^4 f'''' / 180 ~ 1e-14 relative here.
template <int Dim, class Scalar, class Kernel>
double radial_integral(const Kernel& k) {
  const double sd = Dim == 2 ? 2 * std::numbers::pi : 4 * std::numbers::pi;
  auto f = [&](double r) { return sd * std::pow(r, Dim - 1) * double(k.w(Scalar(r))); };
  const double h = double(k.h()), s = double(k.support());
  return simpson(f, 0.0, h, 4000) + simpson(f, h, s, 4000);
}

/// sum over the infinite lattice k dx (k in Z^Dim) of g(k dx vector), with g zero beyond reach.
template <int Dim, class F>
void for_lattice(int reach, F&& f) {
  if constexpr (Dim == 2) {
    for (int a = -reach; a <= reach; ++a)
      for (int b = -reach; b <= reach; ++b) f(std::array<int, 2>{a, b});
  } else {
    for (int a = -reach; a <= reach; ++a)
      for (int b = -reach; b <= reach; ++b)
        for (int c = -reach; c <= reach; ++c) f(std::array<int, 3>{a, b, c});
  }
}

template <int Dim, class Scalar, class Kernel>
double lattice_sum(Scalar dx, Scalar h) {
  const Kernel k(h);
  const int reach = int(std::ceil(double(k.support()) / double(dx))) + 1;
  double sum = 0;
  for_lattice<Dim>(reach, [&](const std::array<int, Dim>& c) {
    Vec<Dim, Scalar> r;
    for (int a = 0; a < Dim; ++a) r[a] = Scalar(c[a]) * dx;
    sum += double(k.w(r.norm()));
  });
  return sum * std::pow(double(dx), Dim);
}

// ---------------------------------------------------------------------------------------

template <template <int, class> class K, int Dim, class Scalar>
void check_normalisation() {
  for (double h : {0.37, 1.0, 2.5}) {
    const K<Dim, Scalar> k{Scalar(h)};
    const double integral = radial_integral<Dim, Scalar>(k);
    // double: quadrature error ~1e-14, so 1e-6 is the required bound with a wide margin.
    // float: sigma and w carry float rounding (~1e-7 relative per value, not cancelling in
    // a sum of positive terms); 1e-5 leaves a 100x margin.
    const double tol = is_double<Scalar> ? 1e-6 : 1e-5;
    CHECK_MSG(std::abs(integral - 1.0) <= tol,
              (K<Dim, Scalar>::name) << " " << Dim << "D h=" << h << ": integral " << integral);
  }
}

/// Lattice sum of dx^d W at the kernel's default h/dx: within 0.5 % of 1 (brief requirement).
template <template <int, class> class K, int Dim, class Scalar>
double check_lattice_sum_default() {
  using Kernel = K<Dim, Scalar>;
  const Scalar dx = Scalar(0.01);
  const Scalar h = Scalar(Kernel::default_h_over_dx * double(dx));
  const double sum = lattice_sum<Dim, Scalar, Kernel>(dx, h);
  CHECK_MSG(std::abs(sum - 1.0) <= 5e-3, Kernel::name << " " << Dim << "D at default h/dx = "
                                                      << Kernel::default_h_over_dx << ": lattice sum of dx^d W = " << sum
                                                      << " (deviation " << 100 * (sum - 1) << " %)");
  return sum;
}

/// Scene::for_kernel chooses m = rho0 V with V its lattice volume: the density of a lattice
/// particle, computed here with the library's neighbour search and compute_density on a
/// lattice block much larger than the support (so its centre particle sees the infinite
/// lattice), equals rho0. This is exact up to summation round-off, so the tolerance is far
/// below the 0.5 % requirement: 1e-10 (double), 1e-5 (float, ~100 terms of ~1e-7 error).
template <template <int, class> class K, int Dim, class Scalar>
void check_scene_lattice_density() {
  using Kernel = K<Dim, Scalar>;
  using V = Vec<Dim, Scalar>;
  const Scalar dx = Scalar(0.1), rho0 = Scalar(1000);
  const int half = int(std::ceil(2 * Kernel::default_h_over_dx)) + 2;  // cells each side of centre
  Domain<Dim, Scalar> dom;
  dom.min = V::Constant(Scalar(0));
  dom.max = V::Constant(Scalar(2 * half + 1) * dx);
  auto scene = Scene<Dim, Scalar>::template for_kernel<Kernel>(dom, dx, 0.0, rho0);
  CHECK_NEAR(double(scene.h), Kernel::default_h_over_dx * double(dx), 1e-6 * double(dx));
  const auto pts = sample_box<Dim, Scalar>(dom.min, dom.max, dx);
  scene.add_fluid(pts);
  const Kernel k(scene.h);
  CellGrid<Dim, Scalar> grid(dom, dom.min, dom.max, k.support());
  grid.build(scene.fluid.x());
  PairTable<Dim, Scalar> ff;
  build_neighbor_list<Dim, Scalar>(grid, scene.fluid.x(), scene.fluid.x(), true, ff.list);
  compute_pair_kernels<Dim, Scalar>(k, dom, scene.fluid.x(), scene.fluid.x(), ff);
  std::vector<Scalar> rho(pts.size());
  compute_density<Dim, Scalar>(ff, {}, scene.fluid[scene.mass], k.w(0), rho);
  // The centre particle: index of lattice coordinate (half, half[, half]).
  Index centre = 0;
  for (int a = Dim - 1; a >= 0; --a) centre = centre * (2 * half + 1) + half;
  const V xc = scene.fluid.x()[centre];
  for (int a = 0; a < Dim; ++a) CHECK_NEAR(double(xc[a]), (half + 0.5) * double(dx), 1e-5);
  const double tol = is_double<Scalar> ? 1e-10 : 1e-5;
  CHECK_MSG(std::abs(double(rho[centre]) / double(rho0) - 1) <= tol,
            Kernel::name << " " << Dim << "D: lattice density " << rho[centre] << " vs rho0 " << rho0);
  // m = rho0 V and V differs from dx^d by exactly the lattice-sum error.
  const double vol_ratio = double(scene.volume) / std::pow(double(dx), Dim);
  const double sum = lattice_sum<Dim, Scalar, Kernel>(dx, scene.h);
  CHECK_MSG(std::abs(vol_ratio * sum - 1) <= (is_double<Scalar> ? 1e-12 : 1e-5),
            "V/dx^d = " << vol_ratio << ", lattice sum " << sum);
}

/// grad_w(r_ij, r) against central differences of w(|x_i - x_j|) in x_i.
template <template <int, class> class K, int Dim, class Scalar>
void check_gradient() {
  using V = Vec<Dim, Scalar>;
  const Scalar h = Scalar(0.7);
  const K<Dim, Scalar> k(h);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1, 1);
  // double: step 1e-5 h gives truncation ~ step^2 |W'''| ~ 1e-10 relative and round-off
  // ~ eps |W| / step ~ 1e-11; the required 1e-6 relative has a wide margin. float: step 1e-2 h,
  // truncation ~1e-4 / 6 and round-off ~ 6e-8 / 1e-2 ~ 1e-5 relative: 2e-3.
  // Near the support edge the gradient vanishes like (2 - q)^2 while a float step's truncation
  // error does not, so in float the error is taken relative to |grad| + 5 % of the kernel's
  // peak gradient; double is purely relative.
  const double step = (is_double<Scalar> ? 1e-5 : 1e-2) * double(h);
  const double tol = is_double<Scalar> ? 1e-6 : 2e-3;
  double gpeak = 0;
  for (int t = 1; t < 2000; ++t) {
    const Scalar r = Scalar(t) / Scalar(1000) * h;
    gpeak = std::max(gpeak, std::abs(double(k.dw_over_r(r)) * double(r)));
  }
  const double floor = is_double<Scalar> ? 0.0 : 0.05 * gpeak;
  int tested = 0;
  double worst = 0;
  while (tested < 400) {
    V r;
    for (int a = 0; a < Dim; ++a) r[a] = Scalar(u(rng) * 2.1 * double(h));
    const double q = double(r.norm()) / double(h);
    // Stay away from r = 0 (direction undefined), from the cubic spline knot at q = 1 and from
    // the support edge by more than a step, where a one-sided kink would spoil differences.
    if (q < 0.05 || q > 1.97 || std::abs(q - 1) < 0.03) continue;
    const V g = k.grad_w(r, r.norm());
    V fd;
    for (int a = 0; a < Dim; ++a) {
      V rp = r, rm = r;
      rp[a] += Scalar(step);
      rm[a] -= Scalar(step);
      const double hp = double(rp[a]) - double(r[a]), hm = double(r[a]) - double(rm[a]);
      fd[a] = Scalar((double(k.w(rp.norm())) - double(k.w(rm.norm()))) / (hp + hm));
    }
    const double err = double((fd - g).norm()) / (double(g.norm()) + floor);
    worst = std::max(worst, err);
    CHECK_MSG(err <= tol, (K<Dim, Scalar>::name) << " " << Dim << "D " << sizeof(Scalar) << "B q=" << q << ": |fd - grad|/|grad| = " << err);
    ++tested;
  }
  // Also the direction: grad_w points from j to i times dW/dr < 0, i.e. opposite to r_ij.
  V r = V::Zero();
  r[0] = Scalar(0.5) * h;
  CHECK(k.grad_w(r, r.norm())[0] < 0);
}

template <template <int, class> class K, int Dim, class Scalar>
void check_compact_support() {
  using V = Vec<Dim, Scalar>;
  const Scalar h = Scalar(0.3);
  const K<Dim, Scalar> k(h);
  const Scalar s = k.support();
  CHECK_NEAR(double(s), 2 * double(h), 1e-12);
  for (Scalar r : {s, std::nextafter(s, Scalar(10)), Scalar(1.0001) * s, Scalar(1.5) * s, Scalar(10) * s}) {
    CHECK_MSG(k.w(r) == Scalar(0), "w(" << r << ") = " << k.w(r));
    V d = V::Zero();
    d[Dim - 1] = r;
    CHECK_MSG(k.grad_w(d, r).squaredNorm() == Scalar(0), "grad_w at r = " << r);
  }
  // Strictly positive inside, including just inside the edge; gradient strictly inward.
  const Scalar inner = Scalar(1 - 1e-3) * s;
  for (int t = 0; t <= 200; ++t) {
    const Scalar r = Scalar(t) / Scalar(200) * inner;
    CHECK_MSG(k.w(r) > Scalar(0), "w(" << r << ") = " << k.w(r));
    if (t > 0) {
      V d = V::Zero();
      d[0] = r;
      CHECK_MSG(k.grad_w(d, r)[0] < Scalar(0), "grad_w at r = " << r);
    }
    // Monotone non-increasing in r.
    if (t > 0) CHECK(k.w(r) <= k.w(Scalar(t - 1) / Scalar(200) * inner));
  }
  CHECK(k.w(Scalar(-0.0)) == k.w(Scalar(0)));
  V zero = V::Zero();
  CHECK(k.grad_w(zero, Scalar(0)).squaredNorm() == Scalar(0));  // the self pair contributes nothing
}

/// sum_k grad_w(-k dx) over a symmetric lattice neighbourhood: +k and -k cancel exactly, so only
/// summation round-off remains: |sum| <= n eps max|g| with n ~ 100-300 terms (relative to
/// sum |g|): 1e-13 (double), 1e-5 (float).
template <template <int, class> class K, int Dim, class Scalar>
void check_gradient_sum() {
  using V = Vec<Dim, Scalar>;
  const Scalar dx = Scalar(0.02);
  for (double ratio : {1.0, 1.3, 1.5, 2.0}) {
    const K<Dim, Scalar> k(Scalar(ratio) * dx);
    const int reach = int(std::ceil(double(k.support() / dx))) + 1;
    V sum = V::Zero();
    double abs_sum = 0;
    int terms = 0;
    for_lattice<Dim>(reach, [&](const std::array<int, Dim>& c) {
      V r;
      for (int a = 0; a < Dim; ++a) r[a] = -Scalar(c[a]) * dx;  // x_i - x_j with x_i at the origin
      const Scalar rn = r.norm();
      if (rn == Scalar(0)) return;
      const V g = k.grad_w(r, rn);
      sum += g;
      abs_sum += double(g.norm());
      terms += g.squaredNorm() > 0;
    });
    CHECK(terms >= 8);  // 8 = the (+-1, +-1) ring in 2D at h = dx
    const double tol = is_double<Scalar> ? 1e-13 : 1e-5;
    CHECK_MSG(double(sum.norm()) <= tol * abs_sum, (K<Dim, Scalar>::name) << " " << Dim << "D h/dx " << ratio
                                                                        << ": |sum grad| = " << sum.norm()
                                                                        << ", sum |grad| = " << abs_sum);
  }
  // And the gradient moment: sum_j dx^d r_ij (x) grad W_ij = -I (the SPH gradient of x is the
  // identity) within the lattice error, a few %, here 5 %.
  const K<Dim, Scalar> k(Scalar(K<Dim, Scalar>::default_h_over_dx) * dx);
  const int reach = int(std::ceil(double(k.support() / dx))) + 1;
  double moment[Dim][Dim] = {};
  for_lattice<Dim>(reach, [&](const std::array<int, Dim>& c) {
    V r;
    for (int a = 0; a < Dim; ++a) r[a] = -Scalar(c[a]) * dx;
    const V g = k.grad_w(r, r.norm());
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < Dim; ++b) moment[a][b] += std::pow(double(dx), Dim) * double(r[a]) * double(g[b]);
  });
  for (int a = 0; a < Dim; ++a)
    for (int b = 0; b < Dim; ++b) CHECK_NEAR(moment[a][b], a == b ? -1.0 : 0.0, 0.05);
}

/// Runs fn<K, Dim, Scalar> for Dim 2, 3 and Scalar float, double.
#define UNISPH_ALL(fn, K) (fn<K, 2, float>(), fn<K, 2, double>(), fn<K, 3, float>(), fn<K, 3, double>())

}  // namespace

TEST_CASE("normalisation by radial quadrature") {
  UNISPH_ALL(check_normalisation, CubicSpline);
  UNISPH_ALL(check_normalisation, WendlandC2);
}

TEST_CASE("cubic spline lattice sum at default h/dx") {
  // Measured (double): 2D 1.000862, 3D 0.999972.
  const double s2 = check_lattice_sum_default<CubicSpline, 2, double>();
  const double s3 = check_lattice_sum_default<CubicSpline, 3, double>();
  check_lattice_sum_default<CubicSpline, 2, float>();
  check_lattice_sum_default<CubicSpline, 3, float>();
  std::printf("cubic spline, h/dx = %.2f: lattice sum of dx^d W = %.6f (2D), %.6f (3D)\n",
              CubicSpline<2, double>::default_h_over_dx, s2, s3);
}

TEST_CASE("wendland c2 lattice sum at default h/dx") {
  // Measured (double) at h/dx = 1.5: 2D 1.005142 (misses 0.5 % by 0.014 %), 3D 1.003141.
  // h/dx = 1.6 gives 1.004159 / 1.002713, 2.0 gives 1.001206 / 1.000549 (see the report).
  const double s2 = check_lattice_sum_default<WendlandC2, 2, double>();
  const double s3 = check_lattice_sum_default<WendlandC2, 3, double>();
  check_lattice_sum_default<WendlandC2, 2, float>();
  check_lattice_sum_default<WendlandC2, 3, float>();
  std::printf("wendland c2, h/dx = %.2f: lattice sum of dx^d W = %.6f (2D), %.6f (3D)\n",
              WendlandC2<2, double>::default_h_over_dx, s2, s3);
}

TEST_CASE("scene lattice volume gives rho0 on a lattice") {
  UNISPH_ALL(check_scene_lattice_density, CubicSpline);
  UNISPH_ALL(check_scene_lattice_density, WendlandC2);
}

TEST_CASE("grad_w matches central differences of w") {
  UNISPH_ALL(check_gradient, CubicSpline);
  UNISPH_ALL(check_gradient, WendlandC2);
}

TEST_CASE("compact support") {
  UNISPH_ALL(check_compact_support, CubicSpline);
  UNISPH_ALL(check_compact_support, WendlandC2);
}

TEST_CASE("gradient sum over a symmetric lattice vanishes") {
  UNISPH_ALL(check_gradient_sum, CubicSpline);
  UNISPH_ALL(check_gradient_sum, WendlandC2);
}
