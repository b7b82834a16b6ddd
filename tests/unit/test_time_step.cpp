// Time-step control (solver/time_step.hpp): the CFL and pressure CFL criteria, which one binds,
// the pressure CFL's off switch, the fixed step that ignores both, and the rejection cap.
#include <cmath>
#include <limits>

#include "../support/check.hpp"
#include "unisph/solver/time_step.hpp"

using namespace unisph;

namespace {
SolverConfig config(double cfl_pressure) {
  SolverConfig cfg;
  cfg.cfl = 0.4;
  cfg.cfl_pressure = cfl_pressure;
  cfg.dt_min = 1e-6;
  cfg.dt_max = 5e-3;
  return cfg;
}
}  // namespace

TEST_CASE("time_step.pressure_step_formula") {
  // 0.5 dx / sqrt(p/rho0): water 0.25 m deep (p/rho0 = g H = 2.4525 m^2/s^2) at dx = 0.005.
  CHECK_NEAR(pressure_step(0.5, 0.005, 9.81 * 0.25), 0.5 * 0.005 / std::sqrt(9.81 * 0.25), 1e-15);
  CHECK(pressure_step(0.5, 0.005, 0.0) == std::numeric_limits<double>::infinity());
}

TEST_CASE("time_step.pressure_cfl_binds_a_fluid_at_rest") {
  // At rest the velocity CFL gives dt_max; the resting tank at dx = 0.005 blows up there
  // (docs/stability.md, "The pressure CFL"): the pressure CFL must take over.
  const TimeStepControl c(config(0.5), 0.005, 0.005);
  const double p_rho = 9.81 * 0.25;
  CHECK_NEAR(c.choose(0.0, 0.0), 5e-3, 1e-15);                                  // no pressure: dt_max
  CHECK_NEAR(c.choose(0.0, p_rho), 0.5 * 0.005 / std::sqrt(p_rho), 1e-15);      // 1.6e-3 s
  // A fast flow: the velocity CFL is the smaller one and binds.
  CHECK_NEAR(c.choose(10.0, p_rho), 0.4 * 0.005 / 10.0, 1e-15);
  // Coarse: the pressure CFL step exceeds dt_max, which binds.
  const TimeStepControl coarse(config(0.5), 0.05, 0.05);
  CHECK_NEAR(coarse.choose(0.0, p_rho), 5e-3, 1e-15);
}

TEST_CASE("time_step.pressure_cfl_off_and_fixed_step") {
  const TimeStepControl off(config(0.0), 0.005, 0.005);
  CHECK_NEAR(off.choose(0.0, 1e6), 5e-3, 1e-15);
  SolverConfig fixed = config(0.5);
  fixed.dt_fixed = 2e-3;
  const TimeStepControl f(fixed, 0.005, 0.005);
  CHECK_NEAR(f.choose(0.0, 1e6), 2e-3, 1e-15);
}

TEST_CASE("time_step.dt_min_floors_the_pressure_cfl") {
  // A pressure scale that would ask for less than dt_min gets dt_min (the run then says so:
  // dt_min_warn_steps), never a step below it.
  const TimeStepControl c(config(0.5), 0.005, 0.005);
  CHECK_NEAR(c.choose(0.0, 1e12), 1e-6, 1e-18);
}

TEST_CASE("time_step.rejection_cap_and_growth") {
  TimeStepControl c(config(0.5), 0.005, 0.005);
  const double p_rho = 9.81 * 0.25;
  const double dt = c.choose(0.0, p_rho);
  CHECK(c.reject(dt));
  CHECK_NEAR(c.choose(0.0, p_rho), 0.5 * dt, 1e-15);
  c.accept(0.5 * dt);
  CHECK_NEAR(c.choose(0.0, p_rho), 0.5 * dt * 1.2, 1e-15);
}

TEST_CASE("time_step.fit_to_end_shares_the_time_left") {
  const double dt = 2.5e-4;
  // Far from the end, or no end: the CFL step.
  CHECK(fit_to_end(dt, 1.0) == dt);
  CHECK(fit_to_end(dt, 0.0) == dt);
  CHECK(fit_to_end(dt, -1.0) == dt);
  // Within fit_steps CFL steps: the fewest equal steps not longer than (1 + fit_slack) dt, so
  // that no step of the approach is more than 1/fit_steps shorter than dt (the old rule halved
  // the last two: a resting tank's final pressure read 3.3x).
  for (const double left : {0.3 * dt, dt, 1.0001 * dt, 1.04 * dt, 1.06 * dt, 1.5 * dt, 2.5 * dt, 7.3 * dt, 31.9 * dt,
                            32.0 * dt}) {
    const double s = fit_to_end(dt, left);
    const double n = left / s;
    CHECK_MSG(s <= dt * (1 + fit_slack) * (1 + 1e-6), "left " << left << ": step " << s << " longer than the slack");
    CHECK_MSG(std::abs(n - std::round(n)) < 1e-9, "left " << left << ": " << n << " steps do not land on the end");
    CHECK_MSG(std::round(n) == std::max(1.0, std::ceil(left / (dt * (1 + fit_slack)) - 1e-6)),
              "left " << left << ": not the fewest steps");
  }
  CHECK(fit_to_end(dt, 1.04 * dt) == 1.04 * dt);  // one step, not two of 0.52 dt
  // An approach whose CFL step shrinks by 0.2 % per step (a flow speeding up, as the 2D dam
  // break's last 36 steps in stability.end_step): no step ends up far below the CFL step of
  // its time (without the slack the last two were 0.52 x).
  {
    double left = 30.0 * dt, cfl = dt, worst = 2;
    for (int k = 0; left > 1e-12 && k < 1000; ++k, cfl *= 0.998) {
      const double s = fit_to_end(cfl, left);
      worst = std::min(worst, s / cfl);
      left -= s;
    }
    CHECK_MSG(worst >= 1 - 1.0 / fit_steps - 1e-9, "a step of " << worst << " x the CFL step");
  }
  // A run's approach to its end at a constant CFL step: every step is within 1/fit_steps of dt
  // (the old rule: the last two were 0.5 dt when the time left was just over dt).
  for (const double total : {40.37 * dt, 33.0001 * dt, 100 * dt + 1e-9}) {
    double left = total, shortest = dt;
    int steps = 0;
    while (left > 1e-12 && steps < 1000) {
      const double s = fit_to_end(dt, left);
      shortest = std::min(shortest, s);
      left -= s;
      ++steps;
    }
    CHECK_MSG(std::abs(left) < 1e-12, "total " << total << ": " << left << " s left after " << steps << " steps");
    CHECK_MSG(shortest >= dt * (1 - 1.0 / fit_steps), "total " << total << ": a step of " << shortest << " s");
  }
  // A time left that is a whole number of steps up to accumulated rounding is not split.
  CHECK(fit_to_end(dt, 3 * dt * (1 + 2e-8)) == 3 * dt * (1 + 2e-8) / 3);
  CHECK(fit_to_end(dt, dt * (1 + 2e-8)) == dt * (1 + 2e-8));
  // Beyond fit_steps CFL steps the step is not touched.
  CHECK(fit_to_end(dt, 34.0 * dt) == dt);  // > fit_steps x (1 + fit_slack)
}
