#pragma once
/// The time step of IncompressibleSolver (docs/method.md §1), stage by stage. Included by
/// incompressible_solver.hpp.
#include "unisph/solver/incompressible_solver.hpp"

namespace unisph {

/// Stage 1: a_np = gravity (ramped) + viscosity + surface tension, then v* = v + dt a_np.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::non_pressure(Scalar dt) {
  auto& f = scene_.fluid;
  const Index n = f.size();
  const VecT g = gravity();
  const auto a_np = f[fields_.a];
  parallel_for(n, [&](Index i) { a_np[i] = g; });
  const auto m = f[scene_.mass];
  const auto rho = std::span<const Scalar>(f[fields_.rho]);
  const auto x = std::span<const VecT>(f.x());
  if (walls_.present() && cfg_.wall_hydrostatic && g.squaredNorm() > 0)
    add_wall_hydrostatic_pressure<Dim, Scalar>(wall_view(), scene_.domain, x, scene_.boundary.x(), rho, g, a_np,
                                               cfg_.clamp_pressure ? std::span<const Scalar>(f[fields_.p]) : std::span<const Scalar>{},
                                               wall_gradient());
  if (fluid_wall_gradient()) {  // this step's solves sum into it (pressure_solve)
    const auto grad_p = f[fields_.grad_p];
    parallel_for(n, [&](Index i) { grad_p[i] = VecT::Zero(); });
  }
  const auto v = std::span<const VecT>(f.v());
  const Scalar nu = static_cast<Scalar>(cfg_.viscosity_value);
  switch (cfg_.viscosity) {
    case ViscosityModel::none: break;
    case ViscosityModel::laplacian:
      add_laplacian_viscosity<Dim, Scalar>(ff_, wall_view(), cfg_.wall_no_slip, scene_.domain, x, scene_.boundary.x(), v, m,
                                           rho, nu, scene_.h, a_np);
      break;
    case ViscosityModel::xsph: add_xsph<Dim, Scalar>(ff_, v, m, rho, nu, dt, a_np); break;
  }
  if (cfg_.surface_tension == SurfaceTensionModel::akinci) {
    const auto normals = f[fields_.normals];
    compute_surface_normals<Dim, Scalar>(ff_, m, rho, kernel_.support(), normals);
    add_akinci_surface_tension<Dim, Scalar>(ff_, scene_.domain, x, normals, m, rho, scene_.rho0,
                                            static_cast<Scalar>(cfg_.surface_tension_coefficient), kernel_.support(), a_np);
  }
  auto vw = f.v();
  parallel_for(n, [&](Index i) { vw[i] += dt * a_np[i]; });
}

/// The density rate of the current velocities, and once per neighbour search the PPE diagonal
/// (the divergence solve of a step and the density solve of the next one run at the same
/// positions and densities), in the same sweep as the density rate: the row is read once.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::ensure_diagonal() {
  auto& f = scene_.fluid;
  const auto m = std::span<const Scalar>(f[scene_.mass]);
  const auto rho = std::span<const Scalar>(f[fields_.rho]);
  const BoundaryView<Dim, Scalar> walls = wall_view();
  const auto v_now = std::span<const VecT>(f.v());
  const auto drho = f[fields_.drho];
  // sum_b Psi_b gradW_ib of every row (at these positions): the walls' density rate at rest.
  const auto wall_grad = f[fields_.wall_grad];
  if (diagonal_valid_) {
    compute_density_rate<Dim, Scalar>(ff_, walls, m, v_now, drho, wall_grad);
    return;
  }
  const Scalar gamma = ppe_wall_gamma();
  const auto diag0 = f[fields_.diag0], diag_prev = f[fields_.diag_prev];
  const auto grad_sum = f[fields_.grad_sum];
  parallel_for(f.size(), [&](Index i) {
    drho[i] = density_rate_row<Dim, Scalar>(i, ff_, walls, m, v_now, std::span<const VecT>(wall_grad));
    diag_prev[i] = diag0[i];
    const VecT self = walls.extrapolated_pressure() ? wall_pressure_self_row<Dim, Scalar>(i, walls) : VecT(VecT::Zero());
    diag0[i] = ppe_diagonal_row(i, ff_, wall_grad[i], m, rho, Scalar(1), gamma, &grad_sum[i], self);
  });
  diagonal_valid_ = true;
}

template <int Dim, class Scalar, class Kernel>
JacobiSystem<Dim, Scalar> IncompressibleSolver<Dim, Scalar, Kernel>::jacobi_system(Scalar dt) {
  auto& f = scene_.fluid;
  JacobiSystem<Dim, Scalar> sys;
  sys.ff = &ff_;
  sys.wall_grad = f[fields_.wall_grad];
  sys.m = f[scene_.mass];
  sys.rho = f[fields_.rho];
  sys.drho_dt = f[fields_.drho];
  sys.dt = dt;
  sys.rho0 = scene_.rho0;
  sys.gamma = ppe_wall_gamma();
  sys.walls = wall_view();
  sys.source = f[fields_.source];
  sys.diag0 = f[fields_.diag0];
  sys.a_ii = f[fields_.a_ii];
  sys.p_rho2 = f[fields_.p_rho2];
  sys.residual = f[fields_.residual];
  sys.a_p = f[fields_.a_p];
  sys.grad_sum = f[fields_.grad_sum];
  sys.diag_prev = f[fields_.diag_prev];
  // m_j a_j: one entry more than the particles (never written), so that the PPE product's 3D
  // float rows read every m_j a_j with one 16-byte load (detail::gather_dot_sum).
  m_a_.resize(static_cast<std::size_t>(f.size()) + 1, VecT::Zero());
  sys.m_a = m_a_;
  sys.q = f[fields_.q];
  return sys;
}

/// Stages 2 and 5: solve k of the formulation at the current positions and velocities;
/// v += dt a^p.
template <int Dim, class Scalar, class Kernel>
SolveStats IncompressibleSolver<Dim, Scalar, Kernel>::pressure_solve(std::size_t k, Scalar dt) {
  auto& f = scene_.fluid;
  ensure_diagonal();
  JacobiSystem<Dim, Scalar> sys = jacobi_system(dt);
  const Source& src = cfg_.solves[k];
  const bool div = is_divergence(src);
  JacobiControl ctl{omega_[k], div ? cfg_.divergence_tolerance : cfg_.tolerance,
                          div ? cfg_.divergence_min_iterations : cfg_.min_iterations,
                          cfg_.max_iterations, cfg_.warm_start, cfg_.clamp_pressure,
                          std::holds_alternative<DensityInvariance>(src) ? cfg_.local_tolerance_factor * cfg_.tolerance : 0.0,
                          div ? !cfg_.clamp_pressure : mean_free_density_, cfg_.interrupted};
  ctl.trailing_update = div && cfg_.divergence_trailing_update;
  ctl.chebyshev = !div && cfg_.chebyshev;
  if (hydrostatic_pending_ && !div) {  // the hydrostatic start: warm start 1, not scaled
    ctl.warm_start = 1.0;
    sys.diag_prev = {};
  }
  const auto p = f[fields_.p_solve[k]];
  const SolveStats st = std::visit([&](const auto& policy) { return relaxed_jacobi<Dim, Scalar>(policy, sys, ctl, p); }, src);
  if (st.interrupted) throw StepInterrupted("solve " + std::string(st.name) + " stopped after " +
                                            std::to_string(st.iterations) + " iterations by a stop request");
  if (st.omega < omega_[k]) {
    if (log_) {
      std::ostringstream os;
      os << "solve " << st.name << ": relaxed Jacobi diverged with omega " << omega_[k]
         << " (the relaxation must shrink as the kernel's neighbourhood grows: h/dx " << double(scene_.h / scene_.dx)
         << "); omega " << st.omega << " from now on";
      log_(LogLevel::warning, os.str());
    }
    omega_[k] = st.omega;
  }
  auto v = f.v();
  const auto a_p = std::span<const VecT>(sys.a_p);
  const bool sum_gradient = fluid_wall_gradient();  // the step's grad p / rho (clip_wall_gradient after the last solve)
  const auto grad_p = sum_gradient ? f[fields_.grad_p] : std::span<VecT>{};
  parallel_for(f.size(), [&](Index i) {
    v[i] += dt * a_p[i];
    if (sum_gradient) grad_p[i] -= a_p[i];
  });
  return st;
}

/// Every solve of one stage (density-type before the position update, divergence after it).
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::run_solves(bool divergence_stage, Scalar dt) {
  for (std::size_t k = 0; k < cfg_.solves.size(); ++k) {
    if (is_divergence(cfg_.solves[k]) != divergence_stage) continue;
    const auto s0 = Clock::now();
    last_.solves[k] = pressure_solve(k, dt);
    last_.time.solve[k] = seconds(s0, Clock::now());
  }
}

/// Stage 3: x += dt v (wrapped on periodic axes); stage 4: the neighbourhood of the new
/// positions, which serves the divergence stage and the next step (method.md §1.7).
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::advect(Scalar dt) {
  const auto t0 = Clock::now();
  auto& f = scene_.fluid;
  auto x = f.x();
  const auto v = f.v();
  const bool periodic = scene_.domain.any_periodic();
  parallel_for(f.size(), [&](Index i) {
    x[i] += dt * v[i];
    if (periodic) scene_.domain.wrap(x[i]);
    if (shift_in_prediction_) {  // the shift was in v (predict_shift): take it back out
      const auto k = static_cast<std::size_t>(i);
      v[i] += shift_dv_[k] - shift_dr_[k] / dt;
    }
  });
  shift_particles(dt);  // solver.shifting after the fact (sph/shifting.hpp); nothing with "none" or shift_in_prediction_
  last_.time.integrate = seconds(t0, Clock::now());
  valid_ = false;
  rebuild();
}

/// Reported pressure: the sum of every solve's pressure.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::sum_pressures() {
  auto& f = scene_.fluid;
  auto p = f[fields_.p];
  parallel_for(f.size(), [&](Index i) {
    Scalar sum = 0;
    for (const auto& h : fields_.p_solve) sum += f[h][i];
    p[i] = sum;
  });
}

/// The pressure scale of the pressure CFL at the current positions and time, p/rho0 = |g| H_f: the hydrostatic pressure of the
/// fluid's whole height along gravity, H_f = max - min of x.g/|g| over the fluid (0 without
/// gravity). Not the solve's own pressure: a density-type solve answers a density deviation d
/// within one step with p ~ d dx^2/dt^2, so a step limited by that pressure shrinks itself
/// (measured with max_i p_i: Taylor-Green, no gravity, went to dt 1e-6 s and exit 1 at
/// t = 0.046 s), and it grows where the solve lets the pressure sag (a resting tank at
/// dx = 0.005: 19 of 63 steps rejected with min(max_i p_i, rho0 |g| H_f), 11 with |g| H_f).
template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::pressure_cfl_scale() const {
  const VecT g = gravity();
  const double gn = double(g.norm());
  const Index n = scene_.fluid.size();
  if (!(gn > 0) || n == 0) return 0.0;
  const VecT e = g / static_cast<Scalar>(gn);
  const auto x = std::span<const VecT>(scene_.fluid.x());
  using Range = std::pair<double, double>;  // (min, max) of x.e
  const double inf = std::numeric_limits<double>::infinity();
  const Range r = parallel_reduce(
      n, Range{inf, -inf}, [&](Index i) { const double h = double(x[i].dot(e)); return Range{h, h}; },
      [](Range a, Range b) { return Range{std::min(a.first, b.first), std::max(a.second, b.second)}; });
  return gn * (r.second - r.first);
}

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::max_speed() const {
  // Spans taken after the step's reorder (rebuild() moves the fields).
  const auto v = std::span<const VecT>(scene_.fluid.v());
  return std::sqrt(parallel_max<double>(scene_.fluid.size(), 0.0, [&](Index i) { return double(v[i].squaredNorm()); }));
}

/// The step's statistics, added to the run's.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::finish_step(double dt, Clock::time_point t_begin) {
  t_ += dt;
  last_.step = stats_.next_step();
  last_.t = t_;
  last_.dt = dt;
  // max_speed, density_error, max_density_error: try_step
  last_.at_dt_min = time_step_.at_dt_min(dt);
  last_.outside_domain = count_outside_domain();
  last_.outside_depth = last_.outside_domain > 0 ? outside_depth() : 0.0;
  last_.wall = seconds(t_begin, Clock::now());
  stats_.add(last_, log_);
  state_error_ = {last_.density_error, last_.max_density_error};  // the next step's start
}

/// One try of a step of length dt from the current state (stages 1-5), and the largest speed
/// and the mean and largest density error of its result (read by rejection_reason and
/// finish_step).
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::try_step(Scalar dt) {
  last_.time = PhaseTimes{};
  last_.time.solve.assign(cfg_.solves.size(), 0.0);
  std::fill(last_.solves.begin(), last_.solves.end(), SolveStats{});
  const auto t0 = Clock::now();
  non_pressure(dt);
  last_.time.non_pressure = seconds(t0, Clock::now());
  if (shift_in_prediction_) predict_shift(dt);
  run_solves(false, dt);
  advect(dt);
  run_solves(true, dt);
  if (fluid_wall_gradient()) clip_wall_gradient();
  last_.max_speed = max_speed();
  last_.density_error = density_error();
  last_.max_density_error = max_density_error();
}

/// Why the try just taken with step dt must be redone (nullptr: accepted): a solve that did
/// not converge, a speed that breaks the step's own CFL by the rejection factor, a largest
/// density error above the bound, or a non-finite state.
template <int Dim, class Scalar, class Kernel>
const char* IncompressibleSolver<Dim, Scalar, Kernel>::rejection_reason(double dt) const {
  // A density-type solve that missed its tolerance is redone only when it ends worse than the
  // state it started from (mean or largest error): that part comes from the step (g dt^2 and
  // the velocities) and shrinks with dt; the state's own error does not, so a shorter try could
  // not meet the tolerance either (measured at dx = 0.005: 7 tries down to dt_min).
  // The local bound is the pure density solve's (a blended one settles at ~tol/alpha by design).
  const double local_tol = cfg_.local_tolerance_factor * cfg_.tolerance;
  for (std::size_t k = 0; k < last_.solves.size(); ++k) {
    const SolveStats& s = last_.solves[k];
    const bool worse = s.error > std::max(cfg_.tolerance, state_error_.first) ||
                       (local_tol > 0 && std::holds_alternative<DensityInvariance>(cfg_.solves[k]) &&
                        s.max_error > std::max(local_tol, state_error_.second));
    // The blended solve (IISPH-RIC) corrects density by alpha per step and may carry tol/alpha
    // by design: its misses are kept, as before (stability.pressure_noise, relaxed_constraint).
    if (std::holds_alternative<Blended>(cfg_.solves[k])) continue;
    if (!s.converged && (is_divergence(cfg_.solves[k]) || worse)) return solve_missed_reason;
  }
  if (!std::isfinite(last_.max_speed) || !std::isfinite(last_.max_density_error)) return "non-finite state";
  if (time_step_.speed_jump(last_.max_speed, dt)) return "max|v| dt exceeds reject_speed_factor cfl dx";
  if (cfg_.reject_density_error > 0 && last_.max_density_error > density_bound()) return density_bound_reason;
  const double state_bound = state_density_bound();
  if (state_bound > 0 && last_.density_error > state_bound) return state_density_reason;
  return nullptr;
}

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::state_density_bound() const {
  if (!cfg_.chebyshev) return 0;
  // The blended solve (IISPH-RIC) carries ~tol/alpha by design: not bounded here.
  for (const Source& s : cfg_.solves)
    if (std::holds_alternative<Blended>(s)) return 0;
  // (At least 1 %: a tolerance far below the discretisation's own density error, 1e-14 on a
  // lattice, would bound every step by rounding.)
  return std::max(0.01, 10 * std::max(cfg_.tolerance, state_error_.first));
}

/// Puts the state saved before the try back (positions, velocities, every solve's pressure, the
/// PPE diagonal: the role_reorder fields, in the particle order of then) and rebuilds the
/// neighbourhood. The reported pressure and the density are not reordered by a try's rebuild
/// (role_output only) and are recomputed before they are read again.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::restore_checkpoint() {
  scene_.fluid.restore_columns(role_reorder, checkpoint_);
  rebuild();
}

template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::log_rejection(double dt, int tries, const char* why, double next_dt) const {
  if (!log_) return;
  std::ostringstream os;
  os << "step " << stats_.next_step() << ", t = " << t_ << " s: try " << tries << " with dt = " << dt
     << " s rejected (" << why << "; max|v| " << last_.max_speed << " m/s, max density error "
     << last_.max_density_error << "); redone with dt = " << next_dt << " s";
  log_(LogLevel::warning, os.str());
}

template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::throw_exhausted(double dt, int tries, const char* why) const {
  std::ostringstream os;
  os << "step " << stats_.next_step() << " at t = " << t_ << " s: " << why << " with dt = " << dt << " s after " << tries
     << " tries (time.max_retries " << cfg_.max_retries << ", time.dt_min " << time_step_.dt_min()
     << " s); the run cannot go on";
  throw SimulationError(os.str());
}

/// The largest error of the try's solves relative to each one's tolerance, or for a try over the
/// density bound its largest density error relative to the bound (the measure by which a
/// shorter retry must improve).
template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::solve_error_ratio(const char* why) const {
  if (why == density_bound_reason) return last_.max_density_error / density_bound();
  if (why == state_density_reason) return last_.density_error / state_density_bound();
  double worst = 0;
  for (std::size_t k = 0; k < last_.solves.size(); ++k) {
    const double tol = is_divergence(cfg_.solves[k]) ? cfg_.divergence_tolerance : cfg_.tolerance;
    worst = std::max(worst, last_.solves[k].error / tol);
  }
  return worst;
}

/// A step: tries of dt, dt/2, ... until one is accepted (rejection_reason). A retry for a missed
/// solve is worth it only while halving dt lowers the solve's error: where it does not (a closed
/// periodic box whose PPE stalls at max_iterations whatever dt is, measured on Taylor-Green:
/// 7 halvings raised max|v| from 1.06 to 1.85 m/s), the step is redone once with the best try's
/// dt and kept, its solve counted as not converged, as without rejection.
template <int Dim, class Scalar, class Kernel>
const StepStats& IncompressibleSolver<Dim, Scalar, Kernel>::step(double max_dt) {
  const auto t_begin = Clock::now();
  if (!valid_) rebuild();
  const bool rejecting = cfg_.reject_steps;
  // An interruptible step keeps its start state too: a stop request undoes the step.
  if (rejecting || cfg_.interrupted != nullptr) scene_.fluid.save_columns(role_reorder, checkpoint_);
  double best_dt = 0, best_ratio = std::numeric_limits<double>::infinity();
  bool keep_next = false;
  for (int tries = 0;; ++tries) {
    const double dt_d = keep_next ? best_dt : fit_to_end(time_step_.choose(max_speed(), pressure_cfl_scale()), max_dt);
    try {
      if (cfg_.interrupted != nullptr && cfg_.interrupted())
        throw StepInterrupted("step stopped before try " + std::to_string(tries + 1) + " by a stop request");
      try_step(static_cast<Scalar>(dt_d));
    } catch (const StepInterrupted&) {
      restore_checkpoint();
      sum_pressures();  // the reported pressure of the state put back (frames read it)
      throw;
    }
    const char* why = rejecting ? rejection_reason(dt_d) : nullptr;
    bool improvable = why == solve_missed_reason || why == density_bound_reason || why == state_density_reason;
    if (keep_next && improvable) why = nullptr, improvable = false;
    keep_next = false;
    if (improvable) {
      const double ratio = solve_error_ratio(why);
      if (ratio > 0.75 * best_ratio) {  // halving did not help: keep the best try
        log_rejection(dt_d, tries + 1, "a shorter step did not lower the error", best_dt);
        keep_next = true;
        restore_checkpoint();
        continue;
      }
      if (ratio < best_ratio) best_ratio = ratio, best_dt = dt_d;
    }
    if (why == nullptr) {
      last_.rejected = tries;
      hydrostatic_pending_ = false;
      time_step_.accept(dt_d);
      sum_pressures();
      finish_step(dt_d, t_begin);
      alpha_control_.after_step(last_.density_error, cfg_.solves);  // solver.alpha = "auto" (alpha_control.hpp)
      check_blowup();
      return last_;
    }
    log_rejection(dt_d, tries + 1, why, 0.5 * dt_d);
    if (tries >= cfg_.max_retries || !time_step_.reject(dt_d))
      throw_exhausted(dt_d, tries + 1, why);
    restore_checkpoint();
  }
}

/// The largest speed the scene's own energy allows at time t, before blowup_speed_factor:
/// the fastest fluid particle at the start or wall sample (prescribed), plus free fall over the
/// domain's extent along its non-periodic axes, sqrt(2 |g_w| L) (L the diagonal of those
/// extents, g_w gravity's part along them), plus gravity's impulse along periodic axes, |g_p| t
/// (a body-forced periodic flow accelerates without bound until viscosity holds it). Pressure
/// does no net work on an incompressible fluid, viscosity only takes energy out.
template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::blowup_speed_bound(double t) const {
  double g_wall2 = 0, g_periodic2 = 0, extent2 = 0;
  const auto& d = scene_.domain;
  for (int a = 0; a < Dim; ++a) {
    const double ga = cfg_.gravity[static_cast<std::size_t>(a)];
    if (d.periodic[a]) {
      g_periodic2 += ga * ga;
    } else {
      g_wall2 += ga * ga;
      extent2 += std::pow(double(d.max[a]) - double(d.min[a]), 2);
    }
  }
  return initial_speed_ + std::sqrt(2 * std::sqrt(g_wall2) * std::sqrt(extent2)) + std::sqrt(g_periodic2) * t;
}

/// Ends the run (SimulationError) after an accepted step whose max|v| or mean density error is
/// beyond any physical value (SolverConfig::blowup_speed, blowup_density_error): without this a
/// periodic box stepped at dt_fixed = 1 s reported success at a mean density error of 147 %.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::check_blowup() const {
  // The automatic bound also needs the step to have moved the particle beyond one kernel
  // support: a start that is not in equilibrium (a Poiseuille channel at rest between plane
  // walls, body force 1e-4 m/s^2) releases its lattice's pressure in the first step at far more
  // than g t, but within a fraction of dx.
  const double bound = cfg_.blowup_speed > 0
                           ? cfg_.blowup_speed
                           : std::max(cfg_.blowup_speed_factor * blowup_speed_bound(t_), double(kernel_.support()) / last_.dt);
  const bool fast = bound > 0 && last_.max_speed > bound;
  const bool dense = cfg_.blowup_density_error > 0 && last_.density_error > cfg_.blowup_density_error;
  if (!fast && !dense) return;
  std::ostringstream os;
  os.precision(4);
  os << "blow-up at step " << last_.step << " (t = " << t_ << " s, dt = " << last_.dt << " s): ";
  if (fast)
    os << "max|v| " << last_.max_speed << " m/s exceeds " << bound << " m/s"
       << (cfg_.blowup_speed > 0 ? " (time.blowup_speed)"
                                 : " (10 x what the scene's energy allows, and one kernel support per step; "
                                   "time.blowup_speed sets the bound)");
  if (fast && dense) os << ", and ";
  if (dense)
    os << "the mean density error " << last_.density_error << " exceeds " << cfg_.blowup_density_error
       << " (the fluid is compressed, not incompressible)";
  os << "; a smaller time.dt_fixed or time.dt_max, or time.reject_steps = true, may help";
  throw SimulationError(os.str());
}

/// How far fluid particle i lies beyond the domain box (non-periodic axes) or a wall surface
/// (Scene::regions: outside the tanks, inside a solid box, behind a plane); 0 where fluid may be.
template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::beyond_walls(Index i) const {
  const VecT& x = scene_.fluid.x()[i];
  const auto& d = scene_.domain;
  double depth = 0;
  for (int a = 0; a < Dim; ++a)
    if (!d.periodic[a]) depth = std::max({depth, double(d.min[a]) - double(x[a]), double(x[a]) - double(d.max[a])});
  if (!scene_.regions.empty()) depth = std::max(depth, double(scene_.regions.depth(x)));
  return depth;
}

template <int Dim, class Scalar, class Kernel>
Index IncompressibleSolver<Dim, Scalar, Kernel>::count_outside_domain() const {
  return parallel_sum<Index>(scene_.fluid.size(), [&](Index i) -> Index { return beyond_walls(i) > 0 ? 1 : 0; });
}

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::outside_depth() const {
  return parallel_max<double>(scene_.fluid.size(), 0.0, [&](Index i) { return beyond_walls(i); });
}

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::density_error() const {
  const auto rho = scene_.fluid[fields_.rho];
  const Index n = scene_.fluid.size();
  if (n == 0) return 0;
  const double inv_rho0 = 1.0 / double(scene_.rho0);
  return parallel_sum<double>(n, [&](Index i) { return std::max(0.0, double(rho[i]) * inv_rho0 - 1.0); }) / double(n);
}

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::max_density_error() const {
  const auto rho = scene_.fluid[fields_.rho];
  const double inv_rho0 = 1.0 / double(scene_.rho0);
  return parallel_max<double>(scene_.fluid.size(), 0.0, [&](Index i) { return double(rho[i]) * inv_rho0 - 1.0; });
}

template <int Dim, class Scalar, class Kernel>
RunSummary IncompressibleSolver<Dim, Scalar, Kernel>::summary() const {
  return stats_.summary(t_);
}

template <int Dim, class Scalar, class Kernel>
std::size_t IncompressibleSolver<Dim, Scalar, Kernel>::bytes() const {
  // The fluid set holds the solver's per-particle fields (solver/fields.hpp); the scratch
  // vectors below are the solver's own.
  const std::size_t scratch = (m_a_.capacity() + shift_dr_.capacity() + shift_dv_.capacity()) * sizeof(VecT);
  return scene_.fluid.bytes() + scene_.boundary.bytes() + ff_.bytes() + fluid_grid_.bytes() + walls_.bytes() + scratch;
}

}  // namespace unisph
