#pragma once
/// One incompressible SPH solver for IISPH, DFSPH and IISPH-RIC (method.md §1): the
/// formulation is the list of PPE solves in SolverConfig::solves; everything else is shared.
#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/neighbor/pair_builder.hpp"
#include "unisph/solver/config.hpp"
#include "unisph/solver/jacobi.hpp"
#include "unisph/solver/scene.hpp"
#include "unisph/sph/density.hpp"
#include "unisph/sph/surface_tension.hpp"
#include "unisph/sph/viscosity.hpp"
#include "unisph/util/log.hpp"

namespace unisph {

template <int Dim, class Scalar, class Kernel>
class IncompressibleSolver {
 public:
  using VecT = Vec<Dim, Scalar>;
  using Clock = std::chrono::steady_clock;

  /// Takes the scene by value: a simulation is a value, two never share state.
  IncompressibleSolver(Scene<Dim, Scalar> scene, SolverConfig cfg, LogSink log = {});

  /// Advances one time step and returns its statistics. With max_dt > 0 (the time left to an
  /// end time) the step never passes it, and when less than two CFL steps are left the last
  /// two split the remainder, so no step is shorter than half the CFL step.
  const StepStats& step(double max_dt = 0);

  double time() const { return t_; }
  std::int64_t steps() const { return summary_.steps; }
  const StepStats& last_step() const { return last_; }
  RunSummary summary() const;
  const SolverConfig& config() const { return cfg_; }
  const Kernel& kernel() const { return kernel_; }
  const Scene<Dim, Scalar>& scene() const { return scene_; }
  const ParticleSet<Dim, Scalar>& fluid() const { return scene_.fluid; }
  const ParticleSet<Dim, Scalar>& boundary() const { return scene_.boundary; }

  /// SPH density of the current state (valid after construction and after every step).
  std::span<const Scalar> density() const { return scene_.fluid[rho_]; }
  /// Reported pressure: the sum of every solve's pressure of the last step (method.md §1.7).
  std::span<const Scalar> pressure() const { return scene_.fluid[p_]; }
  /// Pressure of solve k of the last step.
  std::span<const Scalar> solve_pressure(std::size_t k) const { return scene_.fluid[p_solve_.at(k)]; }
  /// Mean over particles of max(rho_i/rho0 - 1, 0) for the current state.
  double density_error() const;
  /// Fluid particles outside the domain box on a non-periodic axis (leaked through a wall or
  /// splashed out of an open tank; still inside the neighbour grid, which would throw).
  Index count_outside_domain() const;
  /// Largest distance of a fluid particle beyond the domain box on a non-periodic axis (0 when
  /// every particle is inside).
  double outside_depth() const;
  /// Bytes held by particle fields, neighbour tables, grids and scratch.
  std::size_t bytes() const;
  /// Non-pressure acceleration a_np of the last step (gravity, viscosity, surface tension).
  std::span<const VecT> acceleration() const { return a_; }
  /// PPE diagonal a_ii of the last solve (0 for particles given zero pressure).
  std::span<const Scalar> diagonal() const { return a_ii_; }
  /// Fluid neighbours of the current state per particle.
  Index neighbor_count(Index i) const { return ff_.list.end(i) - ff_.list.begin(i); }
  /// Calls f(j, r) for every fluid particle j within the kernel support of point x (current
  /// positions; minimum image on periodic axes). For probes.
  template <class F>
  void for_each_fluid_near(const VecT& x, F&& f) const {
    const auto xs = scene_.fluid.x();
    const Scalar r2max = kernel_.support() * kernel_.support();
    fluid_grid_.for_each_candidate(fluid_grid_.coord(x), [&](Index j) {
      const VecT d = scene_.domain.delta(x, xs[j]);
      const Scalar r2 = detail::squared_norm_unfused(d);  // rounded as the pair tables are
      if (r2 < r2max) f(j, std::sqrt(r2));
    });
  }
  const PairTable<Dim, Scalar>& fluid_pairs() const { return ff_; }
  const PairTable<Dim, Scalar>& wall_pairs() const { return fb_; }

  void set_log(LogSink log) { log_ = std::move(log); }

 private:
  void rebuild();
  double choose_dt() const;
  void non_pressure(Scalar dt);
  SolveStats pressure_solve(std::size_t k, Scalar dt);
  BoundaryView<Dim, Scalar> wall_view() const;
  /// v[k] <- v[order_[k]] (after a Morton reorder), through a scratch array of the same type.
  template <class T>
  void permute(std::vector<T>& v, std::vector<T>& tmp) {
    tmp.resize(v.size());
    parallel_for(static_cast<Index>(v.size()), [&](Index k) {
      tmp[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])];
    });
    v.swap(tmp);
  }
  static double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

  Scene<Dim, Scalar> scene_;
  SolverConfig cfg_;
  LogSink log_;
  Kernel kernel_;
  FieldHandle<Scalar> rho_, p_;
  std::vector<FieldHandle<Scalar>> p_solve_;
  CellGrid<Dim, Scalar> fluid_grid_, wall_grid_;
  PairTable<Dim, Scalar> ff_, fb_;
  PairBuilder<Dim, Scalar> ff_builder_, fb_builder_;
  std::vector<Index> order_;
  std::vector<VecT> tmp_vec_;
  std::vector<Scalar> tmp_scalar_;
  bool has_walls_ = false, moving_walls_ = false, valid_ = false;
  std::int64_t searches_ = 0;
  // Scratch, sized to the fluid count.
  std::vector<VecT> a_, a_p_, wall_grad_, normals_, grad_sum_, m_a_;
  std::vector<Scalar> drho_, source_, a_ii_, diag0_, diag_prev_, p_rho2_, residual_, q_;
  /// diag0_ and grad_sum_ belong to the current neighbour search; diag_prev_ holds diag0_ of the
  /// previous one, which every solve's previous call ran at (the warm start's scale).
  bool diagonal_valid_ = false;
  std::vector<Scalar> psi_;  // Psi_b = rho0 V_b of the boundary samples
  double t_ = 0;
  StepStats last_;
  RunSummary summary_;
  std::vector<double> iter_sum_;
  double density_error_sum_ = 0, dt_sum_ = 0;
};

namespace detail {
template <int Dim, class Scalar>
std::pair<Vec<Dim, Scalar>, Vec<Dim, Scalar>> grid_extent(const Scene<Dim, Scalar>& s, Scalar support) {
  Vec<Dim, Scalar> lo = s.domain.min, hi = s.domain.max;
  for (const auto& p : s.boundary.x()) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec<Dim, Scalar> pad = Vec<Dim, Scalar>::Constant(support);
  return {lo - pad, hi + pad};
}
}  // namespace detail

template <int Dim, class Scalar, class Kernel>
IncompressibleSolver<Dim, Scalar, Kernel>::IncompressibleSolver(Scene<Dim, Scalar> scene, SolverConfig cfg, LogSink log)
    : scene_(std::move(scene)), cfg_(std::move(cfg)), log_(std::move(log)), kernel_(scene_.h),
      fluid_grid_(scene_.domain, detail::grid_extent(scene_, kernel_.support()).first,
                  detail::grid_extent(scene_, kernel_.support()).second, kernel_.support()),
      wall_grid_(fluid_grid_) {
  if (cfg_.divergence_min_iterations == 0) cfg_.divergence_min_iterations = cfg_.min_iterations;
  if (cfg_.solves.empty() || cfg_.solves.size() > 2) throw ConfigError("solver: a formulation has one or two solves");
  if (!(cfg_.omega > 0 && cfg_.omega <= 1)) throw ConfigError("solver: omega must be in (0, 1]");
  if (!(cfg_.tolerance > 0) || !(cfg_.divergence_tolerance > 0)) throw ConfigError("solver: tolerances must be positive");
  if (cfg_.max_iterations < 1 || cfg_.min_iterations < 1 || cfg_.divergence_min_iterations < 1) throw ConfigError("solver: iteration bounds must be >= 1");
  if (!(cfg_.dt_fixed > 0) && !(cfg_.dt_min > 0 && cfg_.dt_min <= cfg_.dt_max)) throw ConfigError("solver: need 0 < dt_min <= dt_max");
  auto& f = scene_.fluid;
  rho_ = f.add_scalar("density", "kg/m^3", role_output);
  p_ = f.add_scalar("pressure", "Pa", role_output);
  for (const auto& s : cfg_.solves)
    p_solve_.push_back(f.add_scalar(std::string("pressure_") + source_name(s), "Pa", role_reorder | role_checkpoint));
  const auto n = static_cast<std::size_t>(f.size());
  a_.resize(n);
  a_p_.resize(n);
  wall_grad_.resize(n);
  drho_.resize(n);
  source_.resize(n);
  a_ii_.resize(n);
  diag0_.resize(n);
  diag_prev_.resize(n);
  p_rho2_.resize(n);
  residual_.resize(n);
  q_.resize(n);
  grad_sum_.resize(n);
  m_a_.resize(n);
  if (cfg_.surface_tension != SurfaceTensionModel::none) normals_.resize(n);
  has_walls_ = scene_.boundary.size() > 0;
  moving_walls_ = scene_.has_moving_walls();
  if (has_walls_) {
    // Wall samples are static: put them in cell order once, so wall rows need no sort.
    wall_grid_.build(scene_.boundary.x(), scene_.boundary.id());
    order_.assign(wall_grid_.order().begin(), wall_grid_.order().end());
    scene_.boundary.reorder(order_);
    wall_grid_.build(scene_.boundary.x(), scene_.boundary.id());
    wall_grid_.mark_empty_stencils();  // most fluid particles are far from every wall
    const auto vol = scene_.boundary[scene_.wall_volume];
    psi_.resize(vol.size());
    for (std::size_t b = 0; b < vol.size(); ++b) psi_[b] = scene_.rho0 * vol[b];
  }
  iter_sum_.assign(cfg_.solves.size(), 0.0);
  summary_.fluid_particles = f.size();
  summary_.boundary_particles = scene_.boundary.size();
  for (const auto& s : cfg_.solves) summary_.solves.push_back({source_name(s), 0, 0, 0, 0});
  rebuild();
}

template <int Dim, class Scalar, class Kernel>
BoundaryView<Dim, Scalar> IncompressibleSolver<Dim, Scalar, Kernel>::wall_view() const {
  BoundaryView<Dim, Scalar> w;
  if (!has_walls_) return w;
  w.pairs = &fb_;
  w.psi = psi_;
  if (moving_walls_) w.v = scene_.boundary.v();
  return w;
}

/// Neighbour search, kernel tables, density and wall-gradient sums at the current positions.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::rebuild() {
  const auto t0 = Clock::now();
  auto& f = scene_.fluid;
  // A Morton reorder right before the search puts the particles in cell order, which makes
  // the rows come out ascending without a sort (PairBuilder) and keeps neighbours close in memory.
  const bool reorder = cfg_.reorder_every > 0 && searches_ % cfg_.reorder_every == 0;
  if (reorder) {
    fluid_grid_.build(f.x(), f.id());
    order_.assign(fluid_grid_.order().begin(), fluid_grid_.order().end());
    f.reorder(order_);
    // The per-particle results exposed to callers follow the particles.
    permute(a_, tmp_vec_);
    permute(a_ii_, tmp_scalar_);
    permute(diag0_, tmp_scalar_);  // the next diagonal sweep keeps it as diag_prev_
    fluid_grid_.adopt_order(order_);
  } else {
    fluid_grid_.build(f.x(), f.id());
  }
  ff_builder_.build(fluid_grid_, kernel_, std::span<const VecT>(f.x()), std::span<const VecT>(f.x()), true, reorder, ff_);
  if (has_walls_)
    fb_builder_.build(wall_grid_, kernel_, std::span<const VecT>(scene_.boundary.x()), std::span<const VecT>(f.x()), false,
                      true, fb_);
  const auto t1 = Clock::now();
  const BoundaryView<Dim, Scalar> w = wall_view();
  compute_density<Dim, Scalar>(ff_, w, f[scene_.mass], kernel_.w(0), f[rho_]);
  compute_wall_gradient<Dim, Scalar>(w, f.size(), wall_grad_);
  const auto t2 = Clock::now();
  last_.time.neighbors += seconds(t0, t1);
  last_.time.density += seconds(t1, t2);
  ++searches_;
  valid_ = true;
  diagonal_valid_ = false;
}

}  // namespace unisph

#include "unisph/solver/incompressible_solver_step.hpp"
