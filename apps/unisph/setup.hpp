#pragma once
/// From a loaded Case to what the solver takes: the SolverConfig, and the checks of a case
/// that only the CLI can make (which frame fields exist for the chosen method).
#include <string>
#include <vector>

#include "unisph/io/case.hpp"
#include "unisph/solver/config.hpp"

namespace unisph::cli {

/// The SolverConfig of a resolved case: every [solver], [time] and [fluid] value is mapped
/// (the method and the fluid models are the solver's enums already; boundary_pressure_gamma
/// -> boundary_gamma, clamp_pressure, viscosity.no_slip -> wall_no_slip, time.dt_fixed unset
/// -> 0).
SolverConfig solver_config(const io::Case& c);

/// Checks output.fields against the method's fields (io::extra_output_fields(method)). A field
/// that does not exist for the method is a case error (CaseError, exit 2), unless
/// `method_overridden` (solver.method came from --set: a study switching methods on a case):
/// then it is dropped from `c.output.fields`, so that case.resolved.toml stays a valid case,
/// and a warning is added to `warnings`.
void check_output_fields(io::Case& c, const std::string& file, bool method_overridden,
                         std::vector<std::string>& warnings);

/// True when one of the overrides sets solver.method.
bool overrides_method(const std::vector<std::string>& overrides);

}  // namespace unisph::cli
