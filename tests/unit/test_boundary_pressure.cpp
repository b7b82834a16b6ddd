// The extrapolated wall model of boundary/wall_pressure.hpp (Adami, Hu & Adams 2012; method.md
// §2.1) on a fluid at rest in a tank: with the hydrostatic field p = rho0 g (H - y) the wall
// pressure of every sample with fluid neighbours is rho0 g (H - y_b), the pressure at the
// sample's own depth; the no-slip wall velocity mirrors a linear shear flow about the wall.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "../support/check.hpp"
#include "unisph/boundary/samplers.hpp"
#include "unisph/boundary/wall_terms.hpp"
#include "unisph/boundary/walls.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/solver/scene.hpp"
#include "unisph/sph/density.hpp"

using namespace unisph;

namespace {

constexpr double kRho0 = 1000, kG = 9.81;

/// A 2D tank of width W = 1, fluid depth H = 0.6 (lattice dx = 0.05, jittered by `jitter` dx),
/// walls of 2 layers; the pair tables as the solver builds them.
struct Tank {
  using V = Vec<2, double>;
  Scene<2, double> scene;
  CubicSpline<2, double> kernel;
  CellGrid<2, double> grid;
  Walls<2, double> walls;
  std::vector<double> rho, p;
  static constexpr double H = 0.6, dx = 0.05;

  explicit Tank(double jitter)
      : scene(make_scene(jitter)), kernel(scene.h),
        grid(scene.domain, V(-0.3, -0.3), V(1.3, 1.3), kernel.support()),
        walls(scene.boundary, scene.wall_volume, scene.rho0, false, grid) {
    walls.configure(true, true, scene.boundary.size());
    grid.build(scene.fluid.x(), scene.fluid.id());
    walls.build_pairs(kernel, scene.boundary, std::span<const V>(scene.fluid.x()));
    const Index n = scene.fluid.size();
    rho.assign(static_cast<std::size_t>(n), kRho0);
    p.resize(rho.size());
    for (Index i = 0; i < n; ++i) p[i] = kRho0 * kG * (H - scene.fluid.x()[i][1]);
  }

  static Scene<2, double> make_scene(double jitter) {
    Domain<2, double> d;
    d.min = V(0, 0);
    d.max = V(1, 1);
    auto s = Scene<2, double>::for_kernel<CubicSpline<2, double>>(d, dx, 1.0, kRho0);
    auto pts = sample_box<2, double>(V(0, 0), V(1, H), dx);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (auto& q : pts) q += jitter * dx * V(u(rng), u(rng));
    s.add_fluid(pts);
    s.add_boundary(sample_tank<2, double>(d.min, d.max, dx, 2, false));
    return s;
  }

  /// Largest |p_b / (rho0 g (H - y_b)) - 1| over the samples with fluid neighbours below the
  /// free surface's support, in units of rho0 g H; with gravity `g` in the extrapolation.
  double worst_error(double g) const {
    const auto pb = walls.sample_pressure(scene.boundary, scene.domain, std::span<const V>(scene.fluid.x()), p, rho, V(0, -g));
    const auto& rows = walls.sample_rows(scene.boundary.size());
    double worst = 0;
    int checked = 0;
    for (Index b = 0; b < scene.boundary.size(); ++b) {
      const double y = scene.boundary.x()[b][1];
      if (rows.begin[b + 1] == rows.begin[b] || y > H - 2 * kernel.support()) continue;
      worst = std::max(worst, std::abs(pb[b] - kRho0 * kG * (H - y)) / (kRho0 * kG * H));
      ++checked;
    }
    CHECK_MSG(checked > 30, checked);  // the floor and both side walls below the surface
    return worst;
  }
};

}  // namespace

TEST_CASE("wall pressure: the hydrostatic field is extrapolated to the sample's depth") {
  for (double jitter : {0.0, 0.2}) {
    Tank t(jitter);
    // Shepard sum plus the g term is exact for a linear field and constant density, on any
    // particle arrangement.
    const double with_g = t.worst_error(kG);
    CHECK_MSG(with_g < 1e-9, "jitter " << jitter << ": worst |p_b - rho0 g (H - y_b)| / rho0 g H = " << with_g);
    // Without the g term the samples read the pressure of the fluid around them, about
    // rho0 g dx too low (the samples lie below the fluid): the g term matters.
    const double without_g = t.worst_error(0.0);
    CHECK_MSG(without_g > 0.05, "without g: " << without_g);
  }
}

// solver.wall_gradient = "fluid": the hydrostatic part along the Shepard mean of the fluid
// neighbours' own gradient. A field at rest (every G_f = g) gives the gravity path's sample
// pressures; a fluid without pressure gradient (a film in free flight, G_f = 0) gives every
// sample just the Shepard mean of the fluid pressure; G_f = g / 2 halves the hydrostatic part.
TEST_CASE("wall pressure: the fluid's own gradient") {
  using V = Vec<2, double>;
  Tank t(0.2);
  const auto x = std::span<const V>(t.scene.fluid.x());
  const V g(0, -kG);
  const std::vector<double> zero(t.p.size(), 0.0);
  auto samples = [&](std::span<const double> p, double scale) {
    const std::vector<V> grad(t.p.size(), scale * g);
    const auto pb = t.walls.sample_pressure(t.scene.boundary, t.scene.domain, x, p, t.rho, g, grad);
    return std::vector<double>(pb.begin(), pb.end());
  };
  const auto pg = t.walls.sample_pressure(t.scene.boundary, t.scene.domain, x, t.p, t.rho, g);
  const std::vector<double> at_rest(pg.begin(), pg.end());
  const auto own = samples(t.p, 1.0), none = samples(t.p, 0.0), half = samples(t.p, 0.5);
  const auto hydro_only = samples(zero, 1.0), hydro_half = samples(zero, 0.5);
  const auto pz = t.walls.sample_pressure(t.scene.boundary, t.scene.domain, x, t.p, t.rho, V(0, 0));
  const std::vector<double> shepard(pz.begin(), pz.end());
  double worst_rest = 0, worst_none = 0, worst_half = 0, largest = 0;
  for (std::size_t b = 0; b < own.size(); ++b) {
    worst_rest = std::max(worst_rest, std::abs(own[b] - at_rest[b]));
    worst_none = std::max(worst_none, std::abs(none[b] - shepard[b]));
    worst_half = std::max(worst_half, std::abs(hydro_half[b] - 0.5 * hydro_only[b]));
    worst_half = std::max(worst_half, std::abs(half[b] - (shepard[b] + 0.5 * hydro_only[b])));
    largest = std::max(largest, std::abs(hydro_only[b]));
  }
  const double tol = 1e-9 * kRho0 * kG * Tank::H;
  CHECK_MSG(worst_rest < tol, "G = g differs from the gravity path by " << worst_rest << " Pa");
  CHECK_MSG(worst_none < tol, "G = 0 is not the Shepard pressure: " << worst_none << " Pa");
  CHECK_MSG(worst_half < tol, "G = g/2 does not halve the hydrostatic part: " << worst_half << " Pa");
  CHECK_MSG(largest > 0.5 * kRho0 * kG * Tank::dx, "the hydrostatic part is too small to test: " << largest << " Pa");
}

TEST_CASE("wall pressure: SPH densities keep the error at the density error") {
  Tank t(0.1);
  // rho_f from SPH (fluid neighbours only would be far below rho0 at walls): the wall sums.
  std::vector<double> rho(t.rho.size());
  BoundaryView<2, double> w = t.walls.view(t.scene.boundary);
  CellGrid<2, double> g(t.scene.domain, Vec<2, double>(-0.3, -0.3), Vec<2, double>(1.3, 1.3), t.kernel.support());
  g.build(t.scene.fluid.x(), t.scene.fluid.id());
  PairTable<2, double> ff;
  build_neighbor_list<2, double>(g, t.scene.fluid.x(), t.scene.fluid.x(), true, ff.list);
  compute_pair_kernels<2, double>(t.kernel, t.scene.domain, t.scene.fluid.x(), t.scene.fluid.x(), ff);
  compute_density<2, double>(ff, w, t.scene.fluid[t.scene.mass], t.kernel.w(0), rho);
  double worst_rho = 0;
  for (double r : rho) worst_rho = std::max(worst_rho, std::abs(r / kRho0 - 1));
  t.rho = rho;
  const double err = t.worst_error(kG);
  // The g term scales with rho_f: its error is at most (rho/rho0 - 1) times the sample's
  // distance to its fluid, under one support (2 dx), in units of H.
  CHECK_MSG(err <= worst_rho * 2 * Tank::dx / Tank::H + 1e-9, "err " << err << " worst density error " << worst_rho);
}

TEST_CASE("wall velocity: a linear shear is mirrored about the wall surface") {
  using V = Vec<2, double>;
  Tank t(0.0);
  // u = S y: no-slip at y = 0 (the floor's surface); the floor samples lie at y < 0.
  const double S = 2.0;
  std::vector<V> v(t.p.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = V(S * t.scene.fluid.x()[static_cast<Index>(i)][1], 0);
  const BoundaryView<2, double> w = t.walls.view(t.scene.boundary);
  extrapolate_wall_velocity<2, double>(w, v);
  const auto& rows = t.walls.sample_rows(t.scene.boundary.size());
  int checked = 0;
  for (Index b = 0; b < t.scene.boundary.size(); ++b) {
    const V xb = t.scene.boundary.x()[b];
    if (xb[1] > 0 || xb[0] < 2 * t.kernel.support() || xb[0] > 1 - 2 * t.kernel.support()) continue;
    if (rows.begin[b + 1] == rows.begin[b]) continue;
    // v~_b = S y~ with y~ the kernel-weighted mean height of the sample's fluid neighbours
    // (> 0), so v_b = -S y~ < 0: the extrapolated velocity vanishes between sample and fluid.
    double wsum = 0, ysum = 0;
    for (Index q = rows.begin[b]; q < rows.begin[b + 1]; ++q) {
      const double wq = t.kernel.w((xb - t.scene.fluid.x()[rows.fluid[q]]).norm());
      wsum += wq;
      ysum += wq * t.scene.fluid.x()[rows.fluid[q]][1];
    }
    CHECK_NEAR(w.v_noslip[b][0], -S * ysum / wsum, 1e-12);
    CHECK(w.v_noslip[b][0] < 0);
    ++checked;
  }
  CHECK(checked > 10);
}

TEST_CASE("wall pressure: the PPE diagonal holds the samples' dependence on p_i") {
  // The extrapolated p_b follows p_i with weight W_bi / sum_f W_bf: the wall force on i from a
  // unit pressure at i alone, sum_b Psi_b p_b gradW_ib with p_b its extrapolation, must be the
  // self-term the diagonal gets (wall_pressure_self_row); without it Jacobi at omega = 1
  // overshoots near walls (stability.relaxation).
  using V = Vec<2, double>;
  Tank t(0.1);
  const BoundaryView<2, double> w = t.walls.view(t.scene.boundary);
  const Index n = t.scene.fluid.size();
  std::vector<double> unit(static_cast<std::size_t>(n), 0.0), pb(static_cast<std::size_t>(t.scene.boundary.size()));
  int checked = 0;
  for (Index i = 0; i < n; i += 7) {
    if (w.pairs->list.begin(i) == w.pairs->list.end(i)) continue;  // no wall neighbour
    unit[i] = 1;
    extrapolate_to_samples<2, double>(w, [&](Index f) { return unit[f]; }, pb);
    unit[i] = 0;
    const V force = wall_pressure_gradient_row<2, double>(i, w, pb);
    const V self = wall_pressure_self_row<2, double>(i, w);
    CHECK_MSG((force - self).norm() <= 1e-12 * std::max(1.0, self.norm()), "particle " << i);
    CHECK(self.norm() > 0);
    ++checked;
  }
  CHECK_MSG(checked > 5, checked);
}

TEST_CASE("wall pressure: samples above the free surface do not pull the fluid") {
  // A sample above every fluid neighbour has a negative hydrostatic part; given the fluid
  // pressure, add_wall_hydrostatic_pressure bounds it so that the sample's whole pressure is
  // >= 0. Without the pressure the bound is off, and the tank (walls to y = 1, water to 0.6)
  // has such samples.
  using V = Vec<2, double>;
  Tank t(0.0);
  const BoundaryView<2, double> w = t.walls.view(t.scene.boundary);
  const auto x = std::span<const V>(t.scene.fluid.x());
  std::vector<V> a(t.p.size(), V::Zero());
  std::vector<double> shepard(static_cast<std::size_t>(t.scene.boundary.size()));
  const auto lowest = [&](std::span<const double> p) {
    add_wall_hydrostatic_pressure<2, double>(w, t.scene.domain, x, t.scene.boundary.x(), t.rho, V(0, -kG), a, p);
    extrapolate_to_samples<2, double>(w, [&](Index f) { return t.p[f]; }, shepard);
    double low = 0;
    for (std::size_t b = 0; b < shepard.size(); ++b) low = std::min(low, w.p_g[b] + shepard[b]);
    return low;
  };
  const double unbounded = lowest({});
  CHECK_MSG(unbounded < -0.1 * kRho0 * kG * Tank::dx, "lowest unbounded sample pressure " << unbounded);
  const double bounded = lowest(t.p);
  CHECK_MSG(bounded >= -1e-9, "lowest bounded sample pressure " << bounded);
}

TEST_CASE("wall pressure: the extrapolation writes the wet samples and leaves the dry ones") {
  // extrapolate_to_samples runs over SampleRows::wet (the samples with a fluid neighbour) and
  // leaves every other entry of its output as it was: the Jacobi pressure pass calls it in
  // every iteration, and its wall rows read wet samples only. The tank's walls reach y = 1,
  // the water 0.6: the samples above the water's support are dry.
  Tank t(0.1);
  const BoundaryView<2, double> w = t.walls.view(t.scene.boundary);
  const auto nb = static_cast<std::size_t>(t.scene.boundary.size());
  std::vector<double> num(nb, 0.0), den(nb, 0.0);
  const auto& fb = *w.pairs;
  for (Index i = 0; i < fb.rows(); ++i)
    for (Index k = fb.list.begin(i); k < fb.list.end(i); ++k) {
      const auto b = static_cast<std::size_t>(fb.list.indices[k]);
      num[b] += t.p[i] * fb.w[k];
      den[b] += fb.w[k];
    }
  constexpr double untouched = -7.0;
  std::vector<double> out(nb, untouched);
  extrapolate_to_samples<2, double>(w, [&](Index f) { return t.p[f]; }, out);
  std::size_t wet = 0, dry = 0, listed = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const bool in_list = std::binary_search(w.rows->wet.begin(), w.rows->wet.end(), static_cast<Index>(b));
    listed += in_list ? 1 : 0;
    if (den[b] > 0) {
      ++wet;
      CHECK_MSG(in_list, "sample " << b << " has fluid neighbours but is not listed wet");
      CHECK_MSG(std::abs(out[b] - num[b] / den[b]) <= 1e-9 * kRho0 * kG, "sample " << b << ": " << out[b]);
    } else {
      ++dry;
      CHECK_MSG(!in_list, "sample " << b << " has no fluid neighbour but is listed wet");
      CHECK_MSG(out[b] == untouched, "dry sample " << b << " written: " << out[b]);
    }
  }
  CHECK(listed == wet && wet > 10 && dry > 10);
}
