#pragma once
/// Runtime configuration of an IncompressibleSolver and the statistics it reports, as plain
/// structs (the CLI and the tests read them directly).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "unisph/solver/sources.hpp"

namespace unisph {

namespace detail {
/// names[e] of an enumerator, "?" for a value outside the table.
template <class E, std::size_t N>
inline const char* enum_name(const std::array<std::string_view, N>& names, E e) {
  const auto i = static_cast<std::size_t>(e);
  return i < N ? names[i].data() : "?";
}
}  // namespace detail

enum class Method { iisph, dfsph, iisph_ric };
/// The words of each enumerator (indexed by it), the ones the case file reads and writes.
inline constexpr std::array<std::string_view, 3> method_names{"iisph", "dfsph", "iisph-ric"};

inline const char* to_string(Method m) { return detail::enum_name(method_names, m); }

/// A formulation is the list of solves it runs in one step (method.md §3):
/// IISPH = [density], IISPH-RIC = [blended(alpha)], DFSPH = [density, divergence].
inline std::vector<Source> formulation(Method m, double alpha) {
  switch (m) {
    case Method::iisph: return {DensityInvariance{}};
    case Method::dfsph: return {DensityInvariance{}, DivergenceFree{}};
    case Method::iisph_ric: return {Blended{alpha}};
  }
  return {};
}

/// Viscosity: laplacian, Morris, Fox & Zhu 1997, eq. 8 (value = kinematic nu, m^2/s); xsph,
/// XSPH velocity smoothing, Monaghan 1989 (value = dimensionless factor epsilon).
enum class ViscosityModel { none, laplacian, xsph };
inline constexpr std::array<std::string_view, 3> viscosity_model_names{"none", "laplacian", "xsph"};
inline const char* to_string(ViscosityModel m) { return detail::enum_name(viscosity_model_names, m); }

/// Surface tension: akinci, cohesion + curvature, Akinci et al. 2013.
enum class SurfaceTensionModel { none, akinci };
inline constexpr std::array<std::string_view, 2> surface_tension_model_names{"none", "akinci"};
inline const char* to_string(SurfaceTensionModel m) { return detail::enum_name(surface_tension_model_names, m); }

/// Wall pressure model (boundary/wall_pressure.hpp, docs/method.md §2.1): mirror, p_b = p_i
/// per pair (Akinci et al. 2012) with the gamma factor and the explicit hydrostatic term;
/// extrapolate, p_b of each wall sample extrapolated from the fluid (Adami, Hu & Adams 2012).
enum class BoundaryPressure { mirror, extrapolate };
inline constexpr std::array<std::string_view, 2> boundary_pressure_names{"mirror", "extrapolate"};
inline const char* to_string(BoundaryPressure m) { return detail::enum_name(boundary_pressure_names, m); }
/// Wall velocity seen by the no-slip viscous term: sample, the prescribed v_wall at the sample
/// (no-slip at the sample layer); extrapolate, v_b = 2 v_wall - v~_b (Adami et al. 2012).
enum class BoundaryVelocity { sample, extrapolate };
inline constexpr std::array<std::string_view, 2> boundary_velocity_names{"sample", "extrapolate"};
inline const char* to_string(BoundaryVelocity m) { return detail::enum_name(boundary_velocity_names, m); }
/// The gradient along which the extrapolated wall pressure carries each fluid neighbour's
/// pressure to a sample (boundary/wall_pressure.hpp): gravity, rho g (the fluid taken at rest,
/// Adami et al. 2012 with a_b = 0; the default); fluid, the Shepard mean of the fluid neighbours'
/// own vertical pressure gradient of the last step, each clamped to [0, 2 rho |g|] (a film or jet
/// in free flight gets no buoyant push from the samples below it; method.md §2.1).
enum class WallGradient { gravity, fluid };
inline constexpr std::array<std::string_view, 2> wall_gradient_names{"gravity", "fluid"};
inline const char* to_string(WallGradient m) { return detail::enum_name(wall_gradient_names, m); }
/// Particle shifting after the position update (sph/shifting.hpp): fickian, Lind et al. 2012
/// with the velocity-scaled diffusion coefficient of Skillen et al. 2013; streamwise, only the
/// component of that shift along the particle's own velocity (a wall-bounded shear flow is not
/// slowed by it, method.md "Shifting").
/// automatic: fickian in a sealed periodic box (every axis periodic, no walls, no clamp),
/// streamwise in a walled box without a free surface (no clamp), none elsewhere (method.md
/// "Closed boxes").
enum class ShiftingModel { none, fickian, automatic, streamwise };
inline constexpr std::array<std::string_view, 4> shifting_model_names{"none", "fickian", "auto", "streamwise"};
inline const char* to_string(ShiftingModel m) { return detail::enum_name(shifting_model_names, m); }

/// The pressure a run starts from, the first density solve's initial guess: zero; hydrostatic
/// for fluid resting on a wall (p = rho0 |g| depth per column, solver/initial_pressure.hpp); or
/// poisson, the pressure of the fluid released from rest (the hydrostatic guess corrected to 0
/// on every free surface, dam faces included: solver/poisson_start.hpp).
enum class InitialPressure { zero, hydrostatic, poisson };
inline constexpr std::array<std::string_view, 3> initial_pressure_names{"zero", "hydrostatic", "poisson"};
inline const char* to_string(InitialPressure m) { return detail::enum_name(initial_pressure_names, m); }

struct SolverConfig {
  /// Solves of one step, in order. Divergence solves run after the position update.
  std::vector<Source> solves = formulation(Method::dfsph, 0.0);
  double omega = 0.5;                  ///< Jacobi under-relaxation, (0, 1]
  double tolerance = 1e-3;             ///< density-type solves: average relative compression
  double divergence_tolerance = 1e-3;  ///< divergence solves
  int max_iterations = 100;
  int min_iterations = 2;
  int divergence_min_iterations = 0;  ///< divergence solves; 0: min_iterations (the peer, SPlisHSPlasH, uses 1)
  /// Divergence solves test the residual, then update once more (JacobiControl::trailing_update,
  /// SPlisHSPlasH's order): one residual pass less per solve (docs/performance.md 0k).
  bool divergence_trailing_update = true;
  /// Density-type solves with Chebyshev-accelerated Jacobi (JacobiControl::chebyshev) instead
  /// of plain relaxed Jacobi (docs/performance.md 0k); with it the step control also bounds the
  /// mean density error after a step (IncompressibleSolver::state_density_bound).
  bool chebyshev = true;
  double warm_start = 0.5;             ///< p^0 = warm_start * previous solution (less where the diagonal grew: warm_start_scale)
  bool clamp_pressure = true;          ///< p >= 0 (method.md §2); false for scenes without a free surface
  double boundary_gamma = 2.0;         ///< gamma of the boundary pressure term (method.md §2): 2 = p_b = p_i
  bool wall_hydrostatic = true;        ///< extrapolate the mirrored wall pressure hydrostatically
  // Boundary model (boundary/wall_pressure.hpp, method.md §2.1).
  BoundaryPressure boundary_pressure = BoundaryPressure::extrapolate;  // the default since the pressure CFL: method.md §2.1
  BoundaryVelocity boundary_velocity = BoundaryVelocity::extrapolate;  // measured: method.md §2.1
  WallGradient wall_gradient = WallGradient::gravity;                  // measured: method.md §2.1 ("fluid" is opt-in)
  /// Density-invariance solves (not the blended one) converge only when also max_i e_i / rho0 <= local_tolerance_factor *
  /// tolerance (a bound per particle; the average alone lets a column of N rows compress its
  /// bottom rows by ~N tolerance, docs/stability.md). 0: the average only.
  double local_tolerance_factor = 10.0;
  /// hydrostatic: resting columns start at p = rho0 |g| depth (not with a gravity ramp, which
  /// starts at g = 0); measured in docs/stability.md. poisson: the released fluid's pressure
  /// (opt-in; why it is not the default: method.md "Initial pressure").
  InitialPressure initial_pressure = InitialPressure::hydrostatic;

  // Time step.
  double cfl = 0.4;
  /// Pressure CFL: dt <= cfl_pressure dx / sqrt(|g| H_f), H_f the fluid's height along gravity
  /// (0: off; no gravity: no bound). The pressure force is explicit in the positions: a
  /// displacement that leaves every density unchanged (a lattice shear or zig-zag) is resisted
  /// only by the pressure's kernel-curvature stiffness, frequency ~ sqrt(p/rho)/dx, which the
  /// PPE does not see; symplectic Euler needs omega dt < 2 (docs/stability.md, "The pressure
  /// CFL": the fluid at rest blows up where dt dx^-1 sqrt(p_max/rho0) exceeds 1.33-1.57).
  double cfl_pressure = 0.5;
  double dt_min = 1e-6;
  double dt_max = 5e-3;
  double dt_fixed = 0;  ///< > 0: fixed step, CFL off
  /// Step rejection (docs/stability.md): a step whose solve did not converge, whose max speed
  /// broke its own CFL by reject_speed_factor (max|v| dt > f cfl dx), or whose largest density
  /// error exceeds max(reject_density_error, the start state's largest), is undone and redone
  /// with dt/2, at most max_retries times (a missed solve or density bound only while halving
  /// lowers the error by 25 %; then the best try is kept); after it dt grows back by at most
  /// dt_growth per step.
  bool reject_steps = true;
  int max_retries = 6;
  double reject_speed_factor = 2.0;
  double reject_density_error = 0;  ///< > 0: bound on max_i (rho_i/rho0 - 1) after the step (off: no run needed it)
  double dt_growth = 1.2;
  int dt_min_warn_steps = 100;  ///< warn when this many steps in a row ran at dt_min
  /// Blow-up: an accepted step whose max|v| exceeds this [m/s] ends the run with
  /// SimulationError, as does a mean density error above blowup_density_error. 0: automatic,
  /// blowup_speed_factor x the largest speed the scene's own energy allows (blowup_speed_bound:
  /// the fastest initial fluid or wall velocity, free fall over the domain along its
  /// non-periodic axes, and gravity's impulse |g| t along periodic ones) or one kernel support
  /// per step (support / dt), whichever is larger. A step still inside it is only a step;
  /// rejection (above) is what keeps it there.
  double blowup_speed = 0;
  double blowup_speed_factor = 10;
  double blowup_density_error = 0.5;  ///< mean max(rho/rho0 - 1, 0): 500 x the default tolerance
  /// Polled inside every PPE iteration and between tries: true stops the step at once, puts
  /// the state of the step's start back and throws StepInterrupted (a stop signal). nullptr: never.
  bool (*interrupted)() = nullptr;

  // Non-pressure forces: each costs nothing when off.
  std::array<double, 3> gravity{0, -9.81, 0};  ///< components beyond Dim are ignored
  double gravity_ramp_time = 0;                ///< gravity grows linearly to full over this time
  ViscosityModel viscosity = ViscosityModel::none;
  double viscosity_value = 0;                  ///< kinematic nu (laplacian) or XSPH epsilon
  bool wall_no_slip = false;                   ///< viscosity also against the wall samples
  SurfaceTensionModel surface_tension = SurfaceTensionModel::none;
  double surface_tension_coefficient = 0;

  int reorder_every = 1;  ///< Morton reorder of the fluid every N neighbour searches (0 = never)

  // Particle shifting / adaptive alpha (docs/method.md "Shifting", "Adaptive alpha").
  /// Blended solves: alpha chosen and adapted between steps to hold target_density_error
  /// (solver/alpha_control.hpp); the alpha in `solves` is only the fallback then.
  bool alpha_auto = false;
  double target_density_error = 0.005;  ///< mean max(rho/rho0 - 1, 0) that alpha_auto holds
  double alpha_min = 0.02;              ///< lower bound of the adapted alpha (the upper is 1)
  ShiftingModel shifting = ShiftingModel::automatic;
  double shifting_coefficient = 2.0;  ///< A in D = A h |v_i| dt
};

struct SolveStats {
  const char* name = "";
  int iterations = 0;
  double error = 0;  ///< final relative error (compression or divergence)
  double max_error = 0;  ///< final max_i e_i / rho0 (the local bound's measure)
  bool converged = true;
  /// The relaxation the solve ended with: below the one it was given when the iteration
  /// diverged and was restarted with half of it (relaxed_jacobi).
  double omega = 0;
  /// The solve was cut short by SolverConfig::interrupted (the step is then undone).
  bool interrupted = false;
};

/// Wall seconds per phase of one step (method.md §4).
struct PhaseTimes {
  double neighbors = 0, density = 0, non_pressure = 0, integrate = 0;
  std::vector<double> solve;  ///< per solve of the formulation
  double total() const {
    double t = neighbors + density + non_pressure + integrate;
    for (const double s : solve) t += s;
    return t;
  }
};

struct StepStats {
  std::int64_t step = 0;  ///< 1-based number of the step just taken
  double t = 0;           ///< time after the step
  double dt = 0;
  std::vector<SolveStats> solves;  ///< per solve of the formulation, in order
  double density_error = 0;  ///< mean_i max(rho_i/rho0 - 1, 0) of the state after the step
  double max_speed = 0;
  double max_density_error = 0;  ///< max_i (rho_i/rho0 - 1) of the state after the step
  int rejected = 0;              ///< tries of this step rejected before it was accepted
  bool at_dt_min = false;        ///< the step ran at dt_min
  /// Fluid particles beyond a wall surface (outside the tanks, inside a solid box, behind a
  /// plane) or outside the domain box after the step.
  std::int64_t outside_domain = 0;
  /// How far the deepest of them is beyond the surface (m; 0 when none is): walls sample their
  /// first layer about dx/2 beyond the surface, so a depth below that has not crossed a layer.
  double outside_depth = 0;
  PhaseTimes time;
  double wall = 0;
};

struct SolveSummary {
  std::string name;
  double mean_iterations = 0;
  int max_iterations = 0;
  std::int64_t total_iterations = 0;
  std::int64_t not_converged = 0;
};

struct RunSummary {
  std::int64_t fluid_particles = 0, boundary_particles = 0;
  std::int64_t steps = 0;
  double sim_time = 0;
  double wall_time = 0;
  std::vector<SolveSummary> solves;
  double mean_density_error = 0;  ///< mean over steps of StepStats::density_error
  double max_density_error = 0;
  std::int64_t max_outside_domain = 0;  ///< most fluid particles outside the domain after any step
  double max_outside_depth = 0;         ///< largest StepStats::outside_depth of any step (m)
  std::int64_t rejected_steps = 0;      ///< tries rejected and redone with a smaller dt (StepStats::rejected)
  std::int64_t dt_min_steps = 0;        ///< steps that ran at dt_min
  PhaseTimes time;                 ///< totals
  double particle_steps_per_second = 0;
  double mean_dt = 0;
};

}  // namespace unisph
