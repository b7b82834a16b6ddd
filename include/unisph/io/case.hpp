#pragma once
/// The case model: one simulation setup as plain typed structs, SI units, every value with a
/// default. case_loader.hpp parses it from TOML (and writes it back); no TOML type appears
/// here. Conventions shared by every struct:
///   - Vectors are Vec3; only the first `dimension` components are used, the rest are 0.
///   - y is "up" in 2D and 3D: gravity defaults to (0, -9.81, 0), water heights are along y.
///   - A value documented as "resolved" is 0 in a default-constructed struct and is filled in
///     by the loader (kernel-dependent h/dx, wall layers, ...): a loaded Case has no "auto" left.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "unisph/solver/config.hpp"
#include "unisph/util/errors.hpp"

namespace unisph::io {

/// A position, velocity or direction; components past `Case::dimension` are 0.
using Vec3 = std::array<double, 3>;
/// A row-major matrix, rows[i][j] = d u_i / d x_j; entries past `Case::dimension` are 0.
using Mat3 = std::array<Vec3, 3>;

// ---- Enumerations. Each has a names table indexed by the enumerator, in the order the case
// ---- file's error messages list the valid values, and a to_string.

/// Floating-point type of the simulation state. Case file: "float" | "double".
enum class Precision { float32, float64 };
inline constexpr std::array<std::string_view, 2> precision_names{"float", "double"};

/// The solver's enums and their names tables (solver/config.hpp): the case uses them as they
/// are, so a loaded case hands its method and models to the solver without a translation.
/// Method (method.md §3): IISPH = [density], DFSPH = [density, divergence], IISPH-RIC =
/// [blended(alpha)]; ViscosityModel; SurfaceTensionModel.
using unisph::Method;
using unisph::method_names;
using unisph::SurfaceTensionModel;
using unisph::surface_tension_model_names;
using unisph::ViscosityModel;
using unisph::viscosity_model_names;
using unisph::to_string;

/// SPH kernel; the names match CubicSpline::name and WendlandC2::name.
enum class KernelType { cubic_spline, wendland_c2 };
inline constexpr std::array<std::string_view, 2> kernel_type_names{"cubic_spline", "wendland_c2"};

/// Shape of a fluid block. `sphere` is a circle in 2D; the case file accepts "circle" and
/// "sphere" as the same shape and the resolved file writes the word for its dimension.
enum class BlockShape { box, sphere };
inline constexpr std::array<std::string_view, 2> block_shape_names{"box", "sphere"};

/// Initial velocity field of a fluid block.
///   linear:       u(x) = velocity + velocity_gradient * x (x absolute; a constant by default;
///                 the elliptic drop is u = -100 x, v = 100 y, the rotating square u = w y,
///                 v = -w x).
///   taylor_green: 2D only, u = -U cos(2 pi x / L) sin(2 pi y / L),
///                 v = U sin(2 pi x / L) cos(2 pi y / L) (validation.md, at t = 0).
enum class VelocityField { linear, taylor_green };
inline constexpr std::array<std::string_view, 2> velocity_field_names{"linear", "taylor_green"};

/// Kind of wall. tank: a box whose six (2D: four) faces are walls, the box itself being the
/// fluid side; plane: a half-space wall; box: a solid obstacle whose outside is the fluid side.
enum class WallKind { tank, plane, box };
inline constexpr std::array<std::string_view, 3> wall_kind_names{"tank", "plane", "box"};

/// Kind of probe (sampled every `Case::probe_every` seconds).
///   pressure, velocity: SPH interpolation at a point;
///   water_height:       free-surface height (y) at a gauge at x (2D) or (x, z) (3D);
///   surge_front:        largest coordinate along `axis` of fluid touching the floor;
///   wall_pressure:      mean pressure over a sensor area (2D: a segment) on a wall.
enum class ProbeKind { pressure, velocity, water_height, surge_front, wall_pressure };
inline constexpr std::array<std::string_view, 5> probe_kind_names{"pressure", "velocity", "water_height",
                                                                  "surge_front", "wall_pressure"};

/// How a water_height probe finds the surface on its vertical line. shepard: the first height
/// from the floor up where the fluid fraction sum_j V_j W drops below 1/2 (as DualSPHysics's
/// gauges); highest: the highest particle near the line plus dx/2 (a splash reads as water).
enum class GaugeMethod { shepard, highest };
inline constexpr std::array<std::string_view, 2> gauge_method_names{"shepard", "highest"};

/// Frame file format: VTK PolyData (.vtp + .pvd) or HDF5 (+ .xmf).
enum class OutputFormat { vtk, hdf5 };
inline constexpr std::array<std::string_view, 2> output_format_names{"vtk", "hdf5"};

/// Per-particle fields a case may add to the frames on top of the ones always written: the
/// solver's optional output fields (solver/fields.hpp, the one table of them) of method `m`,
/// in registry order. The CLI checks a case's output.fields against these before a run.
std::vector<std::string> extra_output_fields(Method m);
/// The same of any method (their union, in registry order): the names a case file may list.
std::vector<std::string> extra_output_fields();

/// The case-file word of an enumerator.
constexpr std::string_view to_string(Precision e) { return precision_names[std::size_t(e)]; }
constexpr std::string_view to_string(KernelType e) { return kernel_type_names[std::size_t(e)]; }
constexpr std::string_view to_string(BlockShape e) { return block_shape_names[std::size_t(e)]; }
constexpr std::string_view to_string(VelocityField e) { return velocity_field_names[std::size_t(e)]; }
constexpr std::string_view to_string(WallKind e) { return wall_kind_names[std::size_t(e)]; }
constexpr std::string_view to_string(ProbeKind e) { return probe_kind_names[std::size_t(e)]; }
constexpr std::string_view to_string(GaugeMethod e) { return gauge_method_names[std::size_t(e)]; }
constexpr std::string_view to_string(OutputFormat e) { return output_format_names[std::size_t(e)]; }

/// The kernel's default h/dx; must equal CubicSpline::default_h_over_dx and
/// WendlandC2::default_h_over_dx (a unit test checks).
constexpr double default_h_over_dx(KernelType k) { return k == KernelType::cubic_spline ? 1.0 : 1.6; }

// ---- The model -------------------------------------------------------------------------

/// The solver's defaults: the one source of every default the case shares with SolverConfig
/// ([solver], [time], gravity, the fluid models). solver.alpha's is default_blend_alpha.
inline const SolverConfig& solver_defaults() {
  static const SolverConfig defaults;
  return defaults;
}

/// `[fluid.viscosity]`. model "none" requires value 0; laplacian: value > 0; xsph: (0, 1].
struct Viscosity {
  ViscosityModel model = solver_defaults().viscosity;
  double value = solver_defaults().viscosity_value;  ///< laplacian: kinematic viscosity nu [m^2/s]; xsph: epsilon [-]
  bool no_slip = solver_defaults().wall_no_slip;  ///< laplacian: the viscous term also acts against the wall samples (no-slip walls)
  bool operator==(const Viscosity&) const = default;
};

/// `[fluid.surface_tension]`. model "none" requires coefficient 0; akinci: coefficient > 0.
struct SurfaceTension {
  SurfaceTensionModel model = solver_defaults().surface_tension;
  double coefficient = solver_defaults().surface_tension_coefficient;  ///< Akinci et al. 2013, gamma
  bool operator==(const SurfaceTension&) const = default;
};

/// `[fluid]`: the one fluid of the scene.
struct Fluid {
  double rest_density = 1000.0;  ///< rho0 [kg/m^3], > 0
  Viscosity viscosity;
  SurfaceTension surface_tension;
  bool operator==(const Fluid&) const = default;
};

/// `[particles]`: resolution and kernel.
struct Particles {
  double spacing = 0.0;    ///< dx [m], required, > 0; particle mass is rho0 dx^dimension
  double h_over_dx = 0.0;  ///< h / dx; resolved (0 in the file = kernel default), else [0.5, 4]
  KernelType kernel = KernelType::cubic_spline;
  bool operator==(const Particles&) const = default;
};

/// `[domain]`: the region fluid particles may occupy, and the period along periodic axes. A
/// fluid particle leaving it along a non-periodic axis is an error. Wall surfaces lie inside
/// it (their samples sit outside the surface and may reach beyond it by `layers` spacings).
struct Domain {
  Vec3 min{};                      ///< required; min < max on every axis
  Vec3 max{};                      ///< required
  std::array<bool, 3> periodic{};  ///< per axis; a periodic extent is a multiple of dx
  bool operator==(const Domain&) const = default;
};

/// `[taylor_green]` of a block: U and L of the Taylor-Green field.
struct TaylorGreen {
  double amplitude = 1.0;  ///< U [m/s], != 0
  double length = 1.0;     ///< L [m], > 0 (the period of the field)
  bool operator==(const TaylorGreen&) const = default;
};

/// `[[block]]`: a region initially filled with fluid on a lattice starting at min + dx/2
/// (box) or the lattice points inside the circle/sphere. Lies inside the domain and inside a
/// tank (when the scene has one), outside every solid box.
struct FluidBlock {
  BlockShape shape = BlockShape::box;
  Vec3 min{};           ///< box only, required
  Vec3 max{};           ///< box only, required; extent >= dx on every axis
  Vec3 center{};        ///< sphere only, required
  double radius = 0.0;  ///< sphere only, required, >= dx / 2
  VelocityField initial_velocity = VelocityField::linear;
  Vec3 velocity{};            ///< linear only: constant part [m/s]
  Mat3 velocity_gradient{};   ///< linear only: [1/s]
  TaylorGreen taylor_green;   ///< taylor_green only
  bool operator==(const FluidBlock&) const = default;
};

/// `[[wall]]`: boundary geometry, sampled with Akinci boundary particles.
struct Wall {
  WallKind kind = WallKind::tank;
  Vec3 min{};              ///< tank, box: required; the wall surface (fluid side for a tank)
  Vec3 max{};              ///< tank, box: required
  bool open_top = false;   ///< tank only: no wall on the +y face
  Vec3 point{};            ///< plane only, required: a point on the wall surface
  Vec3 normal{};           ///< plane only, required, nonzero: towards the fluid (not normalised)
  Vec3 velocity{};         ///< prescribed constant wall velocity u_b [m/s] (a moving lid)
  int layers = 0;          ///< sample layers; resolved (0 = ceil(kernel support / dx)), <= 10
  bool operator==(const Wall&) const = default;
};

/// `[solver]` (method.md §2-3).
struct Solver {
  Method method = Method::iisph;
  double omega = solver_defaults().omega;          ///< relaxed Jacobi factor, (0, 1]
  double tolerance = solver_defaults().tolerance;  ///< relative density error eta, (0, 0.1]
  /// dfsph: (0, 0.1]; resolved: defaults to tolerance
  double divergence_tolerance = solver_defaults().divergence_tolerance;
  int max_iterations = solver_defaults().max_iterations;  ///< >= 2, >= min_iterations
  int min_iterations = solver_defaults().min_iterations;  ///< >= 1
  /// dfsph: >= 1 when given. 0 (the solver's convention, "= min_iterations") in a
  /// default-constructed struct; resolved: min_iterations.
  int divergence_min_iterations = solver_defaults().divergence_min_iterations;
  /// dfsph: divergence solves update once past the iterate that passed the stop test
  bool divergence_trailing_update = solver_defaults().divergence_trailing_update;
  /// density-type solves: Chebyshev-accelerated relaxed Jacobi
  bool chebyshev = solver_defaults().chebyshev;
  double alpha = default_blend_alpha;  ///< iisph-ric: relaxation factor, [0, 1] (density error ~ tolerance/alpha)
  double warm_start = solver_defaults().warm_start;  ///< p^0 = warm_start * p(previous step), [0, 1]
  /// gamma of the boundary pressure term, [0, 2]; 2 = mirrored p_b = p_i
  double boundary_pressure_gamma = solver_defaults().boundary_gamma;
  /// wall pressure model (method.md §2.1): "mirror" (Akinci, p_b = p_i) or "extrapolate" (Adami)
  BoundaryPressure boundary_pressure = solver_defaults().boundary_pressure;
  /// no-slip wall velocity: "sample" (v_wall at the sample) or "extrapolate" (2 v_wall - v~_b)
  BoundaryVelocity boundary_velocity = solver_defaults().boundary_velocity;
  /// extrapolated wall pressure's gradient: "fluid" (the fluid's own vertical one, clamped) or "gravity" (rho g)
  WallGradient wall_gradient = solver_defaults().wall_gradient;
  /// p >= 0; false for closed or periodic boxes without a free surface
  bool clamp_pressure = solver_defaults().clamp_pressure;
  // Particle shifting / adaptive alpha.
  bool alpha_auto = solver_defaults().alpha_auto;  ///< iisph-ric: solver.alpha = "auto"
  double target_density_error = solver_defaults().target_density_error;  ///< alpha = "auto": (0, 0.1]
  ShiftingModel shifting = solver_defaults().shifting;
  double shifting_coefficient = solver_defaults().shifting_coefficient;  ///< A in D = A h |v| dt, > 0
  /// density solves also need max_i e_i <= factor * tolerance; 0: the average only
  double local_tolerance_factor = solver_defaults().local_tolerance_factor;
  InitialPressure initial_pressure = solver_defaults().initial_pressure;
  bool operator==(const Solver&) const = default;
};

/// `[time]` (method.md §1 step 3).
struct Time {
  double end = 0.0;      ///< required, > 0 [s]
  double cfl = solver_defaults().cfl;        ///< lambda in dt = lambda dx / max|v|, (0, 1]
  double cfl_pressure = solver_defaults().cfl_pressure;  ///< dt <= it dx / sqrt(|g| H_fluid), >= 0 (0: off)
  double dt_min = solver_defaults().dt_min;  ///< > 0, <= dt_max
  double dt_max = solver_defaults().dt_max;  ///< > 0
  std::optional<double> dt_fixed;  ///< set: constant dt (> 0, <= end) and CFL/bounds unused
  bool reject_steps = solver_defaults().reject_steps;            ///< step rejection (stability.md)
  int max_retries = solver_defaults().max_retries;               ///< >= 0 tries with dt/2 per step
  double reject_speed_factor = solver_defaults().reject_speed_factor;    ///< max|v| dt > f cfl dx rejects; 0: off
  double reject_density_error = solver_defaults().reject_density_error;  ///< max_i rho_i/rho0 - 1 bound; 0: off
  double dt_growth = solver_defaults().dt_growth;                ///< >= 1, per step after a rejection
  double blowup_speed = solver_defaults().blowup_speed;          ///< [m/s] max|v| that ends the run; 0: automatic
  bool operator==(const Time&) const = default;
};

/// `[output]`: frames.
struct Output {
  double every = 0.0;  ///< seconds between frames, > 0; resolved: defaults to time.end / 50
  std::vector<OutputFormat> formats{OutputFormat::vtk};  ///< non-empty, no repeats
  std::vector<std::string> fields;  ///< names from extra_output_fields(), no repeats
  bool compress = false;            ///< zlib (VTK) / gzip (HDF5)
  double checkpoint_every = 0.0;    ///< [s] between checkpoints, >= 0; 0: only at a stop signal
  bool operator==(const Output&) const = default;
};

/// `[[probe]]`: a time series written by the run. Only the fields of its kind are used.
struct Probe {
  ProbeKind kind = ProbeKind::pressure;
  std::string name;      ///< required, unique, [A-Za-z0-9_.-]+ (a column / file name)
  Vec3 point{};          ///< pressure, velocity, wall_pressure (the sensor's centre): required, inside the domain
  double x = 0.0;        ///< water_height: required gauge x
  double z = 0.0;        ///< water_height: required gauge z in 3D
  int axis = 0;          ///< surge_front: 0 (x) or 2 (z, 3D only)
  int axis_sign = 1;     ///< surge_front: +1, the front runs towards +axis (its largest coordinate), or -1 (its smallest)
  double floor = 0.0;    ///< surge_front, water_height: floor height; resolved: first tank's min y, else domain
  GaugeMethod method = GaugeMethod::shepard;  ///< water_height: how the surface is found
  Vec3 normal{};         ///< wall_pressure: unit wall normal towards the fluid; resolved (default: that of the nearest wall surface)
  double size = 0.0;     ///< wall_pressure: sensor diameter (3D) / length (2D) [m]; 0: a point on the wall
  bool operator==(const Probe&) const = default;
};

/// A whole case. `Case{}` is not a valid case (spacing, domain, blocks and end are required);
/// a Case from the loader is valid and fully resolved.
struct Case {
  std::string description;  ///< free text
  int dimension = 2;        ///< 2 or 3, required
  Precision scalar = Precision::float64;
  Vec3 gravity = solver_defaults().gravity;  ///< [m/s^2]; a zero vector turns gravity off
  double gravity_ramp_time = solver_defaults().gravity_ramp_time;  ///< >= 0 [s]: gravity grows linearly from 0 over this time
  Fluid fluid;
  Particles particles;
  Domain domain;
  std::vector<FluidBlock> blocks;  ///< `[[block]]`, at least one
  std::vector<Wall> walls;         ///< `[[wall]]`
  Solver solver;
  Time time;
  Output output;
  double probe_every = 0.0;        ///< `[probes] every`: seconds between samples; 0 = every step
  std::vector<Probe> probes;       ///< `[[probe]]`
  bool operator==(const Case&) const = default;
};

/// Smoothing length h = h_over_dx * spacing of a resolved case.
constexpr double smoothing_length(const Particles& p) { return p.h_over_dx * p.spacing; }

// ---- Errors ----------------------------------------------------------------------------

/// One problem found in a case file or a `--set` override.
struct CaseIssue {
  std::string file;     ///< the case file as named by the caller, or "--set" for an override
  int line = 0;         ///< 1-based; 0 when there is none (override, missing key, missing file)
  std::string key;      ///< dotted key, e.g. "solver.omega", "block[0].min"; may be empty
  std::string message;  ///< what is wrong and what is valid
  bool operator==(const CaseIssue&) const = default;
};

/// One line of text: "file:line: key: message", "file: key: message" (no line) or
/// "--set key: message" (override).
std::string format_issue(const CaseIssue& issue);

/// Every problem of a case, found in one pass. what() is one format_issue line per issue,
/// joined by '\n' (no trailing newline). The CLI maps it to exit code 2; nothing is run.
class CaseError : public Error {
 public:
  explicit CaseError(std::vector<CaseIssue> issues);
  const std::vector<CaseIssue>& issues() const noexcept { return issues_; }
  /// "1 error in case file" / "3 errors in case file", for the CLI's closing line
  /// "unisph: 3 errors in case file; nothing was run.".
  std::string count_text() const;

 private:
  std::vector<CaseIssue> issues_;
};

}  // namespace unisph::io
