#include "setup.hpp"

#include <algorithm>

namespace unisph::cli {

namespace {

std::string join(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : ", ") + w;
  return s;
}

}  // namespace

SolverConfig solver_config(const io::Case& c) {
  SolverConfig cfg;
  const auto& s = c.solver;
  cfg.solves = formulation(s.method, s.alpha);
  cfg.omega = s.omega;
  cfg.tolerance = s.tolerance;
  cfg.divergence_tolerance = s.divergence_tolerance;
  cfg.max_iterations = s.max_iterations;
  cfg.min_iterations = s.min_iterations;
  cfg.divergence_min_iterations = s.divergence_min_iterations;
  cfg.divergence_trailing_update = s.divergence_trailing_update;
  cfg.chebyshev = s.chebyshev;
  cfg.warm_start = s.warm_start;
  cfg.clamp_pressure = s.clamp_pressure;
  cfg.boundary_gamma = s.boundary_pressure_gamma;
  cfg.boundary_pressure = s.boundary_pressure;
  cfg.boundary_velocity = s.boundary_velocity;
  cfg.wall_gradient = s.wall_gradient;
  cfg.cfl = c.time.cfl;
  cfg.cfl_pressure = c.time.cfl_pressure;
  cfg.dt_min = c.time.dt_min;
  cfg.dt_max = c.time.dt_max;
  cfg.dt_fixed = c.time.dt_fixed.value_or(0.0);
  cfg.local_tolerance_factor = s.local_tolerance_factor;
  cfg.initial_pressure = s.initial_pressure;
  cfg.reject_steps = c.time.reject_steps;
  cfg.max_retries = c.time.max_retries;
  cfg.reject_speed_factor = c.time.reject_speed_factor;
  cfg.reject_density_error = c.time.reject_density_error;
  cfg.dt_growth = c.time.dt_growth;
  cfg.blowup_speed = c.time.blowup_speed;
  cfg.gravity = c.gravity;
  cfg.gravity_ramp_time = c.gravity_ramp_time;
  cfg.viscosity = c.fluid.viscosity.model;
  cfg.viscosity_value = c.fluid.viscosity.value;
  cfg.wall_no_slip = c.fluid.viscosity.no_slip;
  cfg.surface_tension = c.fluid.surface_tension.model;
  cfg.surface_tension_coefficient = c.fluid.surface_tension.coefficient;
  // Particle shifting / adaptive alpha.
  cfg.alpha_auto = s.alpha_auto;
  cfg.target_density_error = s.target_density_error;
  cfg.shifting = s.shifting;
  cfg.shifting_coefficient = s.shifting_coefficient;
  return cfg;
}

void check_output_fields(io::Case& c, const std::string& file, bool method_overridden,
                         std::vector<std::string>& warnings) {
  const auto valid = io::extra_output_fields(c.solver.method);
  const std::string method(io::to_string(c.solver.method));
  std::vector<io::CaseIssue> issues;
  std::vector<std::string> kept;
  for (const auto& f : c.output.fields) {
    if (std::find(valid.begin(), valid.end(), f) != valid.end()) {
      kept.push_back(f);
      continue;
    }
    const std::string what = "\"" + f + "\" does not exist for method " + method;
    if (method_overridden)
      warnings.push_back("output.fields: " + what + " (set with --set); it is not written");
    else
      issues.push_back({file, 0, "output.fields", what + "; valid for " + method + ": " + join(valid)});
  }
  if (!issues.empty()) throw io::CaseError(std::move(issues));
  c.output.fields = std::move(kept);
}

bool overrides_method(const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    std::string key = o.substr(0, o.find('='));
    key.erase(std::remove_if(key.begin(), key.end(), [](char ch) { return ch == ' ' || ch == '\t'; }),
              key.end());
    if (key == "solver.method") return true;
  }
  return false;
}

}  // namespace unisph::cli
