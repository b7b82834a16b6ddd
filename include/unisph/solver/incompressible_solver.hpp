#pragma once
/// One incompressible SPH solver for IISPH, DFSPH and IISPH-RIC (docs/method.md §1): the
/// formulation is the list of PPE solves in SolverConfig::solves; everything else is shared.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <cmath>
#include <cstdio>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "unisph/boundary/walls.hpp"
#include "unisph/neighbor/cell_grid.hpp"
#include "unisph/neighbor/neighbor_search.hpp"
#include "unisph/neighbor/pair_builder.hpp"
#include "unisph/solver/alpha_control.hpp"
#include "unisph/solver/config.hpp"
#include "unisph/solver/fields.hpp"
#include "unisph/solver/jacobi.hpp"
#include "unisph/solver/initial_pressure.hpp"
#include "unisph/solver/poisson_start.hpp"
#include "unisph/solver/run_statistics.hpp"
#include "unisph/solver/scene.hpp"
#include "unisph/solver/state.hpp"
#include "unisph/solver/time_step.hpp"
#include "unisph/sph/density.hpp"
#include "unisph/sph/shifting.hpp"
#include "unisph/sph/surface_tension.hpp"
#include "unisph/sph/viscosity.hpp"
#include "unisph/util/errors.hpp"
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
  /// The speed scale of the blow-up check at time t (SolverConfig::blowup_speed): what the
  /// scene's own energy allows, before blowup_speed_factor.
  double blowup_speed_bound(double t) const;

  /// The complete state between steps (every fluid field, the time, the step control, the
  /// relaxation and alpha in use, the run statistics), for a checkpoint. load_state() puts it
  /// into a solver built from the same scene and configuration, which then continues bit for
  /// bit as the saved one would have; a state that does not fit (other fields, particle count
  /// or layout) is a ConfigError, and the solver is unchanged then.
  SolverState save_state() const;
  void load_state(const SolverState& state);

  double time() const { return t_; }
  std::int64_t steps() const { return stats_.steps(); }
  const StepStats& last_step() const { return last_; }
  RunSummary summary() const;
  const SolverConfig& config() const { return cfg_; }
  const Kernel& kernel() const { return kernel_; }
  const Scene<Dim, Scalar>& scene() const { return scene_; }
  const ParticleSet<Dim, Scalar>& fluid() const { return scene_.fluid; }
  const ParticleSet<Dim, Scalar>& boundary() const { return scene_.boundary; }

  /// SPH density of the current state (valid after construction and after every step).
  std::span<const Scalar> density() const { return scene_.fluid[fields_.rho]; }
  /// Reported pressure: the sum of every solve's pressure of the last step (method.md §1.7).
  std::span<const Scalar> pressure() const { return scene_.fluid[fields_.p]; }
  /// Pressure of solve k of the last step.
  std::span<const Scalar> solve_pressure(std::size_t k) const { return scene_.fluid[fields_.p_solve.at(k)]; }
  /// Mean over particles of max(rho_i/rho0 - 1, 0) for the current state.
  double density_error() const;
  /// max_i (rho_i/rho0 - 1) for the current state (the step rejection's density bound).
  double max_density_error() const;
  /// Fluid particles beyond a wall surface or the domain box on a non-periodic axis (leaked
  /// through a wall, sunk into a solid box or behind a plane, splashed out of an open tank;
  /// still inside the neighbour grid, which would throw).
  Index count_outside_domain() const;
  /// Largest distance of a fluid particle beyond a wall surface or the domain box (0 when
  /// every particle is where fluid may be).
  double outside_depth() const;
  double beyond_walls(Index i) const;
  /// Bytes held by particle fields, neighbour tables, grids and scratch.
  std::size_t bytes() const;
  /// Non-pressure acceleration a_np of the last step (gravity, viscosity, surface tension).
  std::span<const VecT> acceleration() const { return scene_.fluid[fields_.a]; }
  /// PPE diagonal a_ii of the last solve (0 for particles given zero pressure).
  std::span<const Scalar> diagonal() const { return scene_.fluid[fields_.a_ii]; }
  /// Fluid neighbours of the current state per particle.
  Index neighbor_count(Index i) const { return ff_.list.end(i) - ff_.list.begin(i); }
  /// Every per-particle field of the fluid with its roles (solver/fields.hpp): frames write the
  /// role_output ones and the role_optional_output ones a case asks for.
  const std::vector<FieldInfo>& fields() const { return scene_.fluid.fields(); }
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
  const PairTable<Dim, Scalar>& wall_pairs() const { return walls_.pairs(); }
  /// The wall pressure per boundary sample (the boundary set's order) of the current state:
  /// the reported fluid pressure extrapolated to each sample with its hydrostatic part
  /// (Adami et al. 2012; boundary/walls.hpp, Walls::sample_pressure), for every boundary model.
  /// Recomputed by each call; the span is valid until the next call.
  std::span<const Scalar> wall_pressure() const {
    return walls_.sample_pressure(scene_.boundary, scene_.domain, std::span<const VecT>(scene_.fluid.x()), pressure(),
                                  density(), gravity(), wall_gradient());
  }

  void set_log(LogSink log) { log_ = std::move(log); }

 private:
  /// solver.wall_gradient = "fluid", at the end of a step's solves: the summed pressure accelerations of the step's solves
  /// (minus: grad p / rho) kept as their component along gravity, clamped to [0, 2|g|]. The
  /// normal gradient at a wall at rest is rho g.n (Adami et al. 2012); what rho g gets wrong is
  /// the tangential one beside a vertical wall, where a film or jet in free flight has none.
  /// The clamp is symmetric about g (a column at rest keeps its mean support); above it (an
  /// impact decelerating the fluid) the PPE's own pressure carries the load. The horizontal
  /// component is dropped: it fed the impact's pressure back into the next step's wall pressure
  /// (measured on lobovsky_2d_ci, DFSPH: 21 % more steps and a noisier sensor). Opt-in, not
  /// the default: method.md §2.1 has the measurements.
  void clip_wall_gradient() {
    const VecT g = gravity();
    const Scalar gn = g.norm();
    const auto grad_p = scene_.fluid[fields_.grad_p];
    if (!(gn > 0)) {
      for (auto& e : grad_p) e = VecT::Zero();
      return;
    }
    const VecT e = g / gn;
    parallel_for(scene_.fluid.size(), [&](Index i) { grad_p[i] = std::clamp(grad_p[i].dot(e), Scalar(0), Scalar(2) * gn) * e; });
  }
  /// The per-particle gradient of the extrapolated wall pressure (boundary/wall_pressure.hpp):
  /// the last step's (clip_wall_gradient) with wall_gradient = "fluid", empty (rho g) otherwise.
  std::span<const VecT> wall_gradient() const {
    if (!fluid_wall_gradient()) return {};
    return scene_.fluid[fields_.grad_p];
  }
  bool fluid_wall_gradient() const {
    return cfg_.wall_gradient == WallGradient::fluid && walls_.present() && cfg_.boundary_pressure == BoundaryPressure::extrapolate;
  }

  void rebuild();
  void non_pressure(Scalar dt);
  void ensure_diagonal();
  JacobiSystem<Dim, Scalar> jacobi_system(Scalar dt);
  SolveStats pressure_solve(std::size_t k, Scalar dt);
  void run_solves(bool divergence_stage, Scalar dt);
  void advect(Scalar dt);
  void shift_particles(Scalar dt);
  void sum_pressures();
  void finish_step(double dt, Clock::time_point t_begin);
  void try_step(Scalar dt);
  const char* rejection_reason(double dt) const;
  void restore_checkpoint();
  void log_rejection(double dt, int tries, const char* why, double next_dt) const;
  double solve_error_ratio(const char* why) const;
  void start_hydrostatic();
  /// The first density solve starts from the hydrostatic pressure (warm start 1) until a step
  /// is accepted (start_hydrostatic).
  bool hydrostatic_pending_ = false;
  /// Every axis periodic, no walls, no clamp: the fluid fills a volume fixed by the topology.
  bool sealed_periodic_ = false;
  /// With shifting on (resolve_shifting): in a sealed periodic box the density-type sources are
  /// made mean-free (the mean over-density of a strained particle set is the kernel sum's bias,
  /// not compression; the shifting keeps the particles from the clumping that a mean-free
  /// source alone does not resist); in any box without a free surface a density-invariance
  /// solve (IISPH, DFSPH) takes the shift into its prediction (predict_shift) instead of it
  /// following the position update, so that the solve and the shift do not both correct the
  /// same density error.
  bool mean_free_density_ = false, shift_in_prediction_ = false;
  void predict_shift(Scalar dt);
  ShiftingInput<Dim, Scalar> shifting_input(Scalar dt) const;
  void resolve_shifting();
  /// rejection_reason()'s answer for a missed solve (compared by address).
  static constexpr const char* solve_missed_reason = "a solve missed its tolerance";
  static constexpr const char* density_bound_reason = "max density error above reject_density_error";
  static constexpr const char* state_density_reason =
      "mean density error after the step above max(1 %, 10x the tolerance or the start state's)";
  /// With solver.chebyshev: the mean density error a step may leave, 10 max(tolerance, the
  /// start state's), at least 1 %. The accelerated solve also converges the linearised problem of a step too
  /// long for it (a column at rest, dt 40x the CFL step: tolerance 1e-3 met, 10.7 % after the
  /// step), which relaxed Jacobi's miss rejects (docs/performance.md 0k). 0: no such bound.
  double state_density_bound() const;
  /// The density bound of a try: reject_density_error, or the start state's largest error where
  /// that is higher (a step is rejected for the error it adds, not for the one it inherits).
  double density_bound() const { return std::max(cfg_.reject_density_error, state_error_.second); }
  [[noreturn]] void throw_exhausted(double dt, int tries, const char* why) const;
  void check_blowup() const;
  double max_speed() const;
  double pressure_cfl_scale() const;
  BoundaryView<Dim, Scalar> wall_view() const { return walls_.view(scene_.boundary); }
  /// gamma of the PPE's wall term: the mirror model's, or 1 where the wall pressure is
  /// extrapolated (its p_b enters explicitly, jacobi_pressure_pass).
  Scalar ppe_wall_gamma() const {
    return cfg_.boundary_pressure == BoundaryPressure::extrapolate ? Scalar(1) : static_cast<Scalar>(cfg_.boundary_gamma);
  }
  /// Gravity of the current time (ramped as non_pressure ramps it).
  VecT gravity() const {
    VecT g;
    for (int a = 0; a < Dim; ++a) g[a] = static_cast<Scalar>(cfg_.gravity[static_cast<std::size_t>(a)]);
    if (cfg_.gravity_ramp_time > 0) g *= static_cast<Scalar>(std::min(1.0, t_ / cfg_.gravity_ramp_time));
    return g;
  }
  static double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

  Scene<Dim, Scalar> scene_;
  SolverConfig cfg_;
  LogSink log_;
  Kernel kernel_;
  /// The per-particle arrays are registered fields of scene_.fluid (solver/fields.hpp): the
  /// registry sizes them and ParticleSet::reorder moves the role_reorder ones with the particles.
  /// Exceptions, scratch only: shift_dr_/shift_dv_ and m_a_ (one entry more than the particles).
  SolverFields<Dim, Scalar> fields_;
  CellGrid<Dim, Scalar> fluid_grid_;
  Walls<Dim, Scalar> walls_;
  PairTable<Dim, Scalar> ff_;
  PairBuilder<Dim, Scalar> ff_builder_;
  TimeStepControl time_step_;
  std::vector<Index> order_;
  bool valid_ = false;
  std::int64_t searches_ = 0;
  /// The diagonal and G_i belong to the current neighbour search; the previous diagonal is
  /// that of the one before, which every solve's previous call ran at (the warm start's scale).
  bool diagonal_valid_ = false;
  double t_ = 0;
  /// The fastest fluid particle at the start or prescribed wall sample velocity (blowup_speed_bound).
  double initial_speed_ = 0;
  /// The fluid's role_reorder fields before the step being tried (SolverConfig::reject_steps),
  /// restored when a try is rejected: every field that carries state across a step (the try's
  /// Morton reorder moves them all), not the scratch that each step recomputes.
  std::vector<typename ParticleSet<Dim, Scalar>::Column> checkpoint_;
  /// density_error() and max_density_error() of the state a step starts from (set at
  /// construction and by finish_step; the step rejection compares a try's solves with them)
  std::pair<double, double> state_error_{0.0, 0.0};
  StepStats last_;
  /// Per solve: the Jacobi relaxation in use, solver.omega until a solve diverged with it and
  /// halved it (relaxed_jacobi); kept for the rest of the run.
  std::vector<double> omega_;
  RunStatistics stats_;
  // Particle shifting / adaptive alpha.
  AlphaControl alpha_control_{cfg_};  ///< alpha_auto: sets the blended solves' alpha after each step
  std::vector<VecT> shift_dr_, shift_dv_;  ///< scratch of shift_particles and predict_shift
  std::vector<VecT> m_a_;  ///< scratch of the solves: m_i a_i^p, one entry more than the fluid (jacobi_system)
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

inline SolverConfig checked(SolverConfig cfg) {
  if (cfg.divergence_min_iterations == 0) cfg.divergence_min_iterations = cfg.min_iterations;
  if (cfg.solves.empty()) throw ConfigError("solver: a formulation has at least one solve");
  if (!(cfg.omega > 0 && cfg.omega <= 1)) throw ConfigError("solver: omega must be in (0, 1]");
  if (!(cfg.tolerance > 0) || !(cfg.divergence_tolerance > 0)) throw ConfigError("solver: tolerances must be positive");
  if (cfg.max_iterations < 1 || cfg.min_iterations < 1 || cfg.divergence_min_iterations < 1)
    throw ConfigError("solver: iteration bounds must be >= 1");
  if (!(cfg.dt_fixed > 0) && !(cfg.dt_min > 0 && cfg.dt_min <= cfg.dt_max))
    throw ConfigError("solver: need 0 < dt_min <= dt_max");
  return cfg;
}
}  // namespace detail

template <int Dim, class Scalar, class Kernel>
IncompressibleSolver<Dim, Scalar, Kernel>::IncompressibleSolver(Scene<Dim, Scalar> scene, SolverConfig cfg, LogSink log)
    : scene_(std::move(scene)), cfg_(detail::checked(std::move(cfg))), log_(std::move(log)), kernel_(scene_.h),
      fluid_grid_(scene_.domain, detail::grid_extent(scene_, kernel_.support()).first,
                  detail::grid_extent(scene_, kernel_.support()).second, kernel_.support()),
      walls_(scene_.boundary, scene_.wall_volume, scene_.rho0, scene_.has_moving_walls(), fluid_grid_),
      time_step_(cfg_, double(scene_.dx), double(scene_.h)),
      stats_(cfg_, scene_.fluid.size(), scene_.boundary.size()) {
  register_fields(scene_.fluid, solver_field_specs(cfg_));
  fields_.bind(scene_.fluid, cfg_);
  if (fields_.grad_p.valid()) {
    const auto grad_p = scene_.fluid[fields_.grad_p];
    const VecT g = gravity();
    for (auto& e : grad_p) e = g;  // the fluid at rest until the first solve
  }
  walls_.configure(cfg_.boundary_pressure == BoundaryPressure::extrapolate,
                   cfg_.wall_no_slip && cfg_.boundary_velocity == BoundaryVelocity::extrapolate, scene_.boundary.size());
  sealed_periodic_ = scene_.domain.all_periodic() && !walls_.present() && !cfg_.clamp_pressure;
  resolve_shifting();
  last_.solves.resize(cfg_.solves.size());
  last_.time.solve.assign(cfg_.solves.size(), 0.0);
  omega_.assign(cfg_.solves.size(), cfg_.omega);
  rebuild();
  start_hydrostatic();
  state_error_ = {density_error(), max_density_error()};
  double wall_speed2 = 0;
  for (const auto& v : scene_.boundary.v()) wall_speed2 = std::max(wall_speed2, double(v.squaredNorm()));
  initial_speed_ = max_speed() + std::sqrt(wall_speed2);
}

/// solver.initial_pressure = "hydrostatic" (solver/initial_pressure.hpp): the first
/// density-type solve starts from the pressure of the fluid at rest, warm-started in full.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::start_hydrostatic() {
  if (cfg_.initial_pressure == InitialPressure::zero || cfg_.gravity_ramp_time > 0 || !walls_.present()) return;
  auto& f = scene_.fluid;
  for (std::size_t k = 0; k < cfg_.solves.size(); ++k) {
    if (is_divergence(cfg_.solves[k])) continue;
    const auto& fb = walls_.pairs();
    const auto p = f[fields_.p_solve[k]];
    const Index given = hydrostatic_pressure<Dim, Scalar>(std::span<const VecT>(f.x()), gravity(), scene_.rho0, scene_.dx,
                                                          [&](Index i) { return fb.list.end(i) > fb.list.begin(i); }, p);
    if (given > 0) hydrostatic_pending_ = true;
    if (given > 0 && cfg_.initial_pressure == InitialPressure::poisson) {
      const auto st = poisson_start_pressure<Dim, Scalar>(std::span<const VecT>(f.x()), scene_.domain, ff_, f[scene_.mass],
                                                          f[fields_.rho], f[fields_.wall_grad], gravity(), scene_.rho0,
                                                          scene_.dx, p);
      if (log_) {
        std::ostringstream os;
        os << "poisson start: " << st.unknowns << " particles solved, " << st.surface << " on a free surface, "
           << st.iterations << " CG iterations, relative residual " << st.residual;
        log_(LogLevel::info, os.str());
      }
    }
    break;
  }
  sum_pressures();
}

/// Neighbour search, kernel tables, density and wall-gradient sums at the current positions.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::rebuild() {
  const auto t0 = Clock::now();
  auto& f = scene_.fluid;
  // A Morton reorder right before the search puts the particles in cell order, which makes
  // the rows come out ascending without a sort (PairBuilder) and keeps neighbours close in
  // memory. Every role_reorder field follows the particles: the previous solutions, the
  // diagonal that the next sweep keeps as the previous one, and the results shown to callers.
  const bool reorder = cfg_.reorder_every > 0 && searches_ % cfg_.reorder_every == 0;
  fluid_grid_.build(f.x(), f.id());
  if (reorder) {
    order_.assign(fluid_grid_.order().begin(), fluid_grid_.order().end());
    f.reorder(order_);
    fluid_grid_.adopt_order(order_);
  }
  ff_builder_.build(fluid_grid_, kernel_, std::span<const VecT>(f.x()), std::span<const VecT>(f.x()), true, reorder, ff_);
  walls_.build_pairs(kernel_, scene_.boundary, std::span<const VecT>(f.x()));
  const auto nb = f[fields_.neighbors];
  parallel_for(f.size(), [&](Index i) { nb[i] = static_cast<std::int32_t>(ff_.list.end(i) - ff_.list.begin(i)); });
  const auto t1 = Clock::now();
  const BoundaryView<Dim, Scalar> w = wall_view();
  compute_density<Dim, Scalar>(ff_, w, f[scene_.mass], kernel_.w(0), f[fields_.rho]);
  compute_wall_gradient<Dim, Scalar>(w, f.size(), f[fields_.wall_grad]);
  const auto t2 = Clock::now();
  last_.time.neighbors += seconds(t0, t1);
  last_.time.density += seconds(t1, t2);
  ++searches_;
  valid_ = true;
  diagonal_valid_ = false;
}

template <int Dim, class Scalar, class Kernel>
SolverState IncompressibleSolver<Dim, Scalar, Kernel>::save_state() const {
  SolverState st;
  std::vector<typename ParticleSet<Dim, Scalar>::Column> cols;
  scene_.fluid.save_columns(0, cols);  // mask 0: every field, scratch included (diag_prev, G_i, ...)
  const auto& info = scene_.fluid.fields();
  for (std::size_t k = 0; k < cols.size(); ++k) {
    StateField f;
    f.name = info[k].name;
    f.type = static_cast<int>(cols[k].index());
    std::visit(
        [&](const auto& vec) {
          f.elements = static_cast<std::int64_t>(vec.size());
          f.bytes.resize(vec.size() * sizeof(vec[0]));
          if (!vec.empty()) std::memcpy(f.bytes.data(), vec.data(), f.bytes.size());
        },
        cols[k]);
    st.fields.push_back(std::move(f));
  }
  StateNumbers n(st.numbers);
  n.put(double(Dim));
  n.put(double(sizeof(Scalar)));
  n.put(double(cfg_.solves.size()));
  n.put(t_);
  n.put(double(searches_));
  n.put(hydrostatic_pending_ ? 1 : 0);
  n.put(diagonal_valid_ ? 1 : 0);
  n.put(state_error_.first);
  n.put(state_error_.second);
  n.put(initial_speed_);
  n.put(time_step_.cap());
  for (const double w : omega_) n.put(w);
  const auto a = alpha_control_.state();
  n.put(a.first);
  n.put(a.second);
  for (const Source& src : cfg_.solves) n.put(std::holds_alternative<Blended>(src) ? std::get<Blended>(src).alpha : 0.0);
  stats_.save(n);
  return st;
}

template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::load_state(const SolverState& st) {
  if (st.layout != SolverState::current_layout)
    throw ConfigError("checkpoint: solver state layout " + std::to_string(st.layout) + ", this build reads " +
                      std::to_string(SolverState::current_layout));
  const auto& info = scene_.fluid.fields();
  std::vector<typename ParticleSet<Dim, Scalar>::Column> cols;
  scene_.fluid.save_columns(0, cols);  // the current columns, as the types to fill
  if (st.fields.size() != cols.size())
    throw ConfigError("checkpoint: " + std::to_string(st.fields.size()) + " particle fields, this solver has " +
                      std::to_string(cols.size()) + " (another method or configuration)");
  for (std::size_t k = 0; k < cols.size(); ++k) {
    const StateField& f = st.fields[k];
    if (f.name != info[k].name || f.type != static_cast<int>(cols[k].index()))
      throw ConfigError("checkpoint: field " + std::to_string(k) + " is \"" + f.name + "\", this solver has \"" +
                        info[k].name + "\" (another method or configuration)");
    std::visit(
        [&](auto& vec) {
          const std::size_t expected = vec.size();
          if (f.elements != static_cast<std::int64_t>(expected) || f.bytes.size() != expected * sizeof(vec[0]))
            throw ConfigError("checkpoint: field \"" + f.name + "\" holds " + std::to_string(f.elements) +
                              " particles, this scene " + std::to_string(expected));
          if (!vec.empty()) std::memcpy(static_cast<void*>(vec.data()), f.bytes.data(), f.bytes.size());
        },
        cols[k]);
  }
  StateNumbers n(std::span<const double>(st.numbers));
  if (n.get_int() != Dim || n.get_int() != static_cast<std::int64_t>(sizeof(Scalar)) ||
      n.get_int() != static_cast<std::int64_t>(cfg_.solves.size()))
    throw ConfigError("checkpoint: written by a solver of another dimension, precision or formulation");
  const double t = n.get();
  const double searches = n.get();
  const bool hydro = n.get() != 0, diag_valid = n.get() != 0;
  const double e1 = n.get(), e2 = n.get(), v0 = n.get(), cap = n.get();
  std::vector<double> omega(cfg_.solves.size());
  for (double& w : omega) w = n.get();
  std::pair<double, double> alpha_state;
  alpha_state.first = n.get();
  alpha_state.second = n.get();
  std::vector<double> alphas(cfg_.solves.size());
  for (double& x : alphas) x = n.get();
  RunStatistics stats = stats_;
  stats.load(n);
  if (!n.done()) throw ConfigError("checkpoint: the solver state is longer than this layout");
  // Everything read and checked: now the solver changes.
  scene_.fluid.restore_columns(0, cols);
  rebuild();  // the neighbourhood of the saved positions (their Morton order: no reorder)
  // The rebuild's Morton order of the saved positions is the saved order (the last rebuild
  // made it, and nothing moved since); should it differ, the reordered fields are consistent
  // and the scratch is recomputed (diagonal_valid_ false), which is correct but not bit for bit.
  const auto ids_now = scene_.fluid.id();
  bool same_order = false;
  for (std::size_t k = 0; k < info.size(); ++k)
    if (info[k].name == "id") {
      const auto& id_saved = std::get<std::vector<std::int64_t>>(cols[k]);
      same_order = std::equal(ids_now.begin(), ids_now.end(), id_saved.begin());
    }
  if (same_order) {
    scene_.fluid.restore_columns(0, cols);  // the scratch the next step reads (diag_prev, G_i) as it was
    diagonal_valid_ = diag_valid;
  }
  t_ = t;
  searches_ = static_cast<std::int64_t>(searches);
  hydrostatic_pending_ = hydro;
  state_error_ = {e1, e2};
  initial_speed_ = v0;
  time_step_.set_cap(cap);
  omega_ = omega;
  alpha_control_.set_state(alpha_state);
  for (std::size_t k = 0; k < cfg_.solves.size(); ++k)
    if (auto* b = std::get_if<Blended>(&cfg_.solves[k])) b->alpha = alphas[k];
  stats_ = std::move(stats);
  sum_pressures();
}

/// solver.shifting = "auto": Fickian shifting in a sealed periodic box, streamwise in a walled
/// box without a free surface, none elsewhere. With
/// shifting on (auto or explicit) in a box without a free surface, a density-invariance solve
/// (IISPH, DFSPH) takes the shift into its prediction (shift_in_prediction_), and in a sealed
/// periodic box the density-type sources are mean-free (mean_free_density_). Measured
/// (method.md "Closed boxes"): Taylor-Green at Re 100 meets its gates with IISPH-RIC at both
/// sizes and with DFSPH at full size; IISPH and DFSPH with an after-the-fact shift blow up
/// there (their full density correction and the shift overshoot together), and a blended solve
/// with the shift in its prediction loses part of what the shift evens out (it corrects only
/// alpha of the density error itself). A walled box without a free surface (no clamp: the
/// cavity, Poiseuille) gets the streamwise shift: the full one also orders the cavity, but its
/// cross-stream part slows Poiseuille at full size from 0.4 % to 8 % error; the streamwise part
/// alone leaves Poiseuille at 0.4 % and takes the full-size cavity from 0.060 / 0.057 to
/// 0.044 / 0.042 (IISPH / DFSPH; method.md "Shifting"). Free-surface scenes are not shifted.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::resolve_shifting() {
  if (cfg_.shifting == ShiftingModel::automatic)
    cfg_.shifting = sealed_periodic_                              ? ShiftingModel::fickian
                    : (!cfg_.clamp_pressure && walls_.present()) ? ShiftingModel::streamwise
                                                                  : ShiftingModel::none;
  const bool shifting = cfg_.shifting != ShiftingModel::none;  // auto is resolved above
  bool full_density = false;
  for (const Source& s : cfg_.solves) full_density = full_density || std::holds_alternative<DensityInvariance>(s);
  mean_free_density_ = sealed_periodic_ && shifting;
  shift_in_prediction_ = shifting && !cfg_.clamp_pressure && full_density;
}

template <int Dim, class Scalar, class Kernel>
ShiftingInput<Dim, Scalar> IncompressibleSolver<Dim, Scalar, Kernel>::shifting_input(Scalar dt) const {
  const auto& f = scene_.fluid;
  ShiftingInput<Dim, Scalar> in;
  in.ff = &ff_;
  in.m = f[scene_.mass];
  in.rho = f[fields_.rho];
  in.wall_grad = f[fields_.wall_grad];
  in.rho0 = scene_.rho0;
  in.h = scene_.h;
  in.dx = scene_.dx;
  in.w_dx = kernel_.w(scene_.dx);
  in.coefficient = static_cast<Scalar>(cfg_.shifting_coefficient);
  in.dt = dt;
  in.streamwise = cfg_.shifting == ShiftingModel::streamwise;
  return in;
}

/// The shift of this step from the tables of its initial positions and the velocities v*
/// (after the non-pressure forces), added to v* as the velocity dr/dt: the density-type solve
/// then predicts rho* with it; advect() moves by dt v (= dt v^{n+1} + dr) and takes dr/dt
/// back out of v, adding the velocity correction dv (shift_in_prediction_).
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::predict_shift(Scalar dt) {
  auto& f = scene_.fluid;
  const auto v = f.v();
  compute_shifts<Dim, Scalar>(shifting_input(dt), std::span<const VecT>(v.data(), v.size()), shift_dr_, shift_dv_);
  parallel_for(f.size(), [&](Index i) { v[i] += shift_dr_[static_cast<std::size_t>(i)] / dt; });
}

/// solver.shifting (sph/shifting.hpp), after the position update: read from the tables of the
/// step's initial positions, which rebuild() replaces right after.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::shift_particles(Scalar dt) {
  if (cfg_.shifting == ShiftingModel::none || shift_in_prediction_) return;  // auto: resolved in the constructor
  auto& f = scene_.fluid;
  const ShiftingInput<Dim, Scalar> in = shifting_input(dt);
  unisph::shift_particles<Dim, Scalar>(in, scene_.domain, f.x(), f.v(), shift_dr_, shift_dv_);
}

}  // namespace unisph

#include "unisph/solver/incompressible_solver_step.hpp"
