#pragma once
/// Time-step control (docs/method.md §1 step 3): each criterion is a named function, and
/// TimeStepControl combines them. The robustness work adds step rejection here.
#include <algorithm>
#include <cmath>
#include <limits>

#include "unisph/solver/config.hpp"

namespace unisph {

/// Advective CFL step dt = lambda dx / max|v| (dt_max when the fluid is at rest).
inline double cfl_step(double cfl, double dx, double vmax, double dt_max) { return vmax > 0 ? cfl * dx / vmax : dt_max; }

/// Pressure CFL dt = lambda_p dx / sqrt(p_rho), p_rho the pressure scale over rho0 (|g| H_f:
/// SolverConfig::cfl_pressure); infinite where it is 0.
inline double pressure_step(double cfl_p, double dx, double p_rho) {
  return p_rho > 0 ? cfl_p * dx / std::sqrt(p_rho) : std::numeric_limits<double>::infinity();
}

/// Explicit viscous limit of the Laplacian viscosity (Morris et al. 1997): dt <= 0.125 h^2 / nu.
inline double viscous_step(double h, double nu) { return 0.125 * h * h / nu; }

/// The step that lands on an end time `max_dt` away (max_dt <= 0: no end time). A step capped at
/// the time left would be arbitrarily short; a density-type solve then corrects the accumulated
/// error within it (pressure ~ 1/dt^2) and kicks the fluid. Halving the last two steps is not
/// enough: the final frame's and probes' pressure then reads up to 4x the pressure of the steps
/// before (measured: a resting tank at its 2-iteration floor, 3459 -> 11245 Pa at a 1.25e-4 s
/// last step after 2.5e-4 s ones). So the time left, once it is at most fit_steps CFL steps,
/// is shared equally by the fewest steps not longer than dt: a step is at most 1/fit_steps
/// shorter than the CFL step, and the pressure of the steps that land on the end moves by at
/// most (fit_steps / (fit_steps - 1))^2 - 1 (6.6 %). (At the 2-iteration floor with a partial
/// warm start, the pressure of a fluid at rest is carried by its density error and scales
/// nearly like 1/dt^2 as a whole: the tank above read +15 % at 0.925 dt with fit_steps = 8.) (1e-6: a time
/// left that is a whole number of steps up to the rounding of t, accumulated over many steps,
/// is taken in that many.) A share may be up to fit_slack longer than dt: the CFL step usually
/// shrinks over the approach (the flow speeds up), and without the slack the last share, planned
/// at the earlier CFL step, ends up a little longer than the CFL step and is split in two
/// (measured: the 2D dam break's last two steps 0.52 x the CFL step, stability.end_step).
inline constexpr int fit_steps = 32;
inline constexpr double fit_slack = 0.05;
inline double fit_to_end(double dt, double max_dt) {
  if (!(max_dt > 0) || !(dt > 0)) return dt;
  const double n = std::max(1.0, std::ceil(max_dt / (dt * (1 + fit_slack)) - 1e-6));
  return n <= fit_steps ? max_dt / n : dt;
}

/// The step of a solver configuration: fixed, or the smaller of the CFL and pressure CFL steps
/// clamped to [dt_min, dt_max] and bounded by the viscous limit when the Laplacian viscosity is on.
class TimeStepControl {
 public:
  TimeStepControl() = default;
  TimeStepControl(const SolverConfig& cfg, double dx, double h)
      : fixed_(cfg.dt_fixed), cfl_(cfg.cfl), dt_min_(cfg.dt_min), dt_max_(cfg.dt_max),
        nu_(cfg.viscosity == ViscosityModel::laplacian ? cfg.viscosity_value : 0.0), dx_(dx), h_(h),
        growth_(cfg.dt_growth), speed_factor_(cfg.reject_speed_factor), cfl_p_(cfg.cfl_pressure) {}

  /// The step for a fluid whose largest speed is `vmax` and pressure scale p_rho rho0,
  /// before fit_to_end: the CFL and pressure CFL steps, at most the cap left by a rejection
  /// (which grows by dt_growth per accepted step).
  double choose(double vmax, double p_rho = 0) const {
    if (fixed_ > 0) return std::min(fixed_, cap_);
    double dt = cfl_step(cfl_, dx_, vmax, dt_max_);
    if (cfl_p_ > 0) dt = std::min(dt, pressure_step(cfl_p_, dx_, p_rho));
    dt = std::clamp(dt, dt_min_, dt_max_);
    if (nu_ > 0) dt = std::min(dt, viscous_step(h_, nu_));
    return std::max(dt_min_, std::min(dt, cap_));
  }

  /// A try with step dt was rejected: the next try gets dt/2, and later steps start from it.
  /// False when dt/2 would be below dt_min (the run cannot go on).
  bool reject(double dt) {
    cap_ = 0.5 * dt;
    return cap_ >= (fixed_ > 0 ? 0.0 : dt_min_);
  }
  /// A step of length dt was accepted: the cap grows back by dt_growth.
  void accept(double dt) {
    if (cap_ < std::numeric_limits<double>::infinity()) cap_ = std::max(cap_, dt) * growth_;
    if (cap_ > dt_max_ && cap_ > fixed_) cap_ = std::numeric_limits<double>::infinity();
  }
  /// Whether a step of length dt ended with a speed that breaks its own CFL by more than the
  /// rejection factor (max|v| dt > f cfl dx): the step created that speed itself.
  bool speed_jump(double vmax, double dt) const { return speed_factor_ > 0 && vmax * dt > speed_factor_ * cfl_ * dx_; }
  bool at_dt_min(double dt) const { return fixed_ <= 0 && dt <= dt_min_ * (1 + 1e-12); }
  double dt_min() const { return dt_min_; }
  /// The cap after rejections (infinity: none), for a checkpoint (and back).
  double cap() const { return cap_; }
  void set_cap(double cap) { cap_ = cap; }

 private:
  double fixed_ = 0, cfl_ = 0.4, dt_min_ = 1e-6, dt_max_ = 5e-3, nu_ = 0, dx_ = 0, h_ = 0;
  double growth_ = 1.2, speed_factor_ = 2, cfl_p_ = 0;
  double cap_ = std::numeric_limits<double>::infinity();
};

}  // namespace unisph
