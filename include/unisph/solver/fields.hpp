#pragma once
/// The per-particle arrays of an IncompressibleSolver, as one table: the solver registers each
/// on its fluid ParticleSet (so the registry sizes them and the Morton reorder moves those with
/// role_reorder), the frame writers walk the output roles, and the case checks take the valid
/// `output.fields` names (the role_optional_output entries) from here.
#include <string>
#include <vector>

#include "unisph/core/particle_set.hpp"
#include "unisph/solver/config.hpp"

namespace unisph {

struct FieldSpec {
  std::string name;
  std::string unit;
  FieldKind kind;
  unsigned roles;
};

/// Every field the solver registers for `cfg`, in registration order (after the particle
/// set's own position, velocity, id and the scene's mass).
inline std::vector<FieldSpec> solver_field_specs(const SolverConfig& cfg) {
  const unsigned optional = role_optional_output;
  std::vector<FieldSpec> f{
      {"density", "kg/m^3", FieldKind::scalar, role_output},
      {"pressure", "Pa", FieldKind::scalar, role_output},  // the sum of every solve's pressure
  };
  for (const auto& s : cfg.solves)  // each solve's pressure warm-starts its next call
    f.push_back({std::string("pressure_") + source_name(s), "Pa", FieldKind::scalar, optional | role_reorder | role_checkpoint});
  const std::vector<FieldSpec> rest{
      {"acceleration", "m/s^2", FieldKind::vector, optional | role_reorder},  // a_np of the last step
      {"a_ii", "s^2/m^2", FieldKind::scalar, optional | role_reorder},        // PPE diagonal of the last solve
      {"neighbors", "1", FieldKind::count, optional},                         // fluid neighbours, current state
      // Internal. The PPE diagonal without dt^2 of the current neighbour search follows the
      // particles: the next diagonal sweep keeps it as the previous one (the warm start's scale).
      {"ppe_diagonal", "s^2/m^2", FieldKind::scalar, role_reorder},
      {"ppe_diagonal_previous", "s^2/m^2", FieldKind::scalar, role_none},
      {"fluid_gradient_sum", "kg/m^4", FieldKind::vector, role_none},  // G_i = sum_j m_j gradW_ij
      {"wall_gradient_sum", "kg/m^4", FieldKind::vector, role_none},   // g_i = sum_b Psi_b gradW_ib
      {"density_rate", "kg/(m^3 s)", FieldKind::scalar, role_none},
      {"ppe_source", "kg/m^3", FieldKind::scalar, role_none},
      {"ppe_residual", "kg/m^3", FieldKind::scalar, role_none},
      {"p_over_rho2", "m^5/(kg s^2)", FieldKind::scalar, role_none},
      {"m_p_over_rho2", "m^5/s^2", FieldKind::scalar, role_none},
      {"pressure_acceleration", "m/s^2", FieldKind::vector, role_none},
  };
  f.insert(f.end(), rest.begin(), rest.end());
  if (cfg.surface_tension != SurfaceTensionModel::none) f.push_back({"surface_normal", "1/m", FieldKind::vector, role_none});
  // wall_gradient = "fluid": grad p / rho of the last step, minus the sum of its pressure
  // accelerations, the wall pressure's extrapolation gradient (boundary/wall_pressure.hpp).
  if (cfg.wall_gradient == WallGradient::fluid)
    f.push_back({"pressure_gradient", "m/s^2", FieldKind::vector, optional | role_reorder | role_checkpoint});
  return f;
}

/// The names a case may list in `output.fields` for `cfg`.
inline std::vector<std::string> optional_output_fields(const SolverConfig& cfg) {
  std::vector<std::string> names;
  for (const auto& f : solver_field_specs(cfg))
    if (f.roles & role_optional_output) names.push_back(f.name);
  return names;
}

/// Registers the specs on `set`.
template <int Dim, class Scalar>
void register_fields(ParticleSet<Dim, Scalar>& set, const std::vector<FieldSpec>& specs) {
  for (const auto& f : specs) {
    switch (f.kind) {
      case FieldKind::scalar: set.add_scalar(f.name, f.unit, f.roles); break;
      case FieldKind::vector: set.add_vector(f.name, f.unit, f.roles); break;
      case FieldKind::count: set.add_count(f.name, f.unit, f.roles); break;
      case FieldKind::id: throw ConfigError("solver field \"" + f.name + "\": ids are the particle set's own");
    }
  }
}

/// Handles of the solver's fields, found by name after register_fields (a missing name throws).
template <int Dim, class Scalar>
struct SolverFields {
  using VecT = Vec<Dim, Scalar>;
  FieldHandle<Scalar> rho, p, a_ii, diag0, diag_prev, drho, source, residual, p_rho2, q;
  FieldHandle<VecT> a, grad_p, grad_sum, wall_grad, a_p, normals;
  FieldHandle<std::int32_t> neighbors;
  std::vector<FieldHandle<Scalar>> p_solve;

  void bind(const ParticleSet<Dim, Scalar>& set, const SolverConfig& cfg) {
    rho = get<Scalar>(set, "density");
    p = get<Scalar>(set, "pressure");
    for (const auto& s : cfg.solves) p_solve.push_back(get<Scalar>(set, std::string("pressure_") + source_name(s)));
    a = get<VecT>(set, "acceleration");
    a_ii = get<Scalar>(set, "a_ii");
    neighbors = get<std::int32_t>(set, "neighbors");
    diag0 = get<Scalar>(set, "ppe_diagonal");
    diag_prev = get<Scalar>(set, "ppe_diagonal_previous");
    grad_sum = get<VecT>(set, "fluid_gradient_sum");
    wall_grad = get<VecT>(set, "wall_gradient_sum");
    drho = get<Scalar>(set, "density_rate");
    source = get<Scalar>(set, "ppe_source");
    residual = get<Scalar>(set, "ppe_residual");
    p_rho2 = get<Scalar>(set, "p_over_rho2");
    q = get<Scalar>(set, "m_p_over_rho2");
    a_p = get<VecT>(set, "pressure_acceleration");
    if (cfg.surface_tension != SurfaceTensionModel::none) normals = get<VecT>(set, "surface_normal");
    if (cfg.wall_gradient == WallGradient::fluid) grad_p = get<VecT>(set, "pressure_gradient");
  }

 private:
  template <class T>
  static FieldHandle<T> get(const ParticleSet<Dim, Scalar>& set, const std::string& name) {
    const auto h = set.template find<T>(name);
    if (!h.valid()) throw ConfigError("solver field \"" + name + "\" is not registered");
    return h;
  }
};

}  // namespace unisph
