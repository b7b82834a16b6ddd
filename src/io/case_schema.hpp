#pragma once
/// Private to src/io: the one description of every table of a case file: the top level,
/// [fluid], [fluid.viscosity], [fluid.surface_tension], [particles], [domain], [solver], [time],
/// [output], [probes], and the entries of [[block]] (with its taylor_green table), [[wall]] and
/// [[probe]]. A section lists its keys in file order, each with the Case member it fills, its
/// valid range and when that applies, whether it is required, the method it belongs to, the
/// kind field it depends on (arrays of tables), and a line of help. Its default is the
/// member's initialiser in case.hpp (which takes the solver's values from SolverConfig);
/// nothing here repeats one.
///
/// One table drives the reader (types, required keys, the unknown-key report with its list of
/// valid keys and, for a key of another kind, the reason: case_loader.cpp), the range checks
/// (case_model.cpp), the resolved-case writer and the key listing (case_writer.cpp), and so
/// `unisph check`'s messages. Model: pbrt-v4's ParameterDictionary, whose ReportUnused is our
/// unknown-key report. Rules between keys (geometry, a model's value, iteration bounds) stay
/// code in case_model.cpp.
#include <array>
#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "unisph/io/case.hpp"

namespace unisph::io::detail {

/// The valid values of a number: lo..hi, each end open or closed; infinite ends are unbounded.
struct Range {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;
  bool bounded() const { return std::isfinite(lo) || std::isfinite(hi); }
  bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
};
inline constexpr Range positive{0.0, INFINITY, true, false};
inline constexpr Range non_negative{0.0, INFINITY, false, false};
constexpr Range closed(double lo, double hi) { return Range{lo, hi, false, false}; }
constexpr Range open_closed(double lo, double hi) { return Range{lo, hi, true, false}; }
constexpr Range at_least(double lo) { return Range{lo, INFINITY, false, false}; }

/// "(0, 1]", "[0.5, 4]"; "> 0", ">= 2" when unbounded above (ranges are bounded below).
std::string range_text(const Range& r);

/// When a key's range is checked.
enum class When {
  always,   ///< on the value, given or default
  given,    ///< only when the file gives it (the default is resolved from other values)
  nonzero,  ///< unless it is 0, which stands for a resolved default
};

/// An enum member read and written as one word of a names table.
template <class S>
struct Choice {
  std::span<const std::string_view> names;
  int (*get)(const S&) = nullptr;
  void (*set)(S&, int) = nullptr;
};
/// A list of words of a names table (output.formats).
template <class S>
struct Choices {
  std::span<const std::string_view> names;
  std::vector<int> (*get)(const S&) = nullptr;
  void (*set)(S&, const std::vector<int>&) = nullptr;
};

/// A block's shape: "box", or "circle" / "sphere" (the same shape; written as the word of the
/// case's dimension).
struct ShapeWord {};
/// A surge-front probe's axis and direction, an index 0 or 2 and a sign, read and written as
/// "x", "-x", "z" or "-z" (z in 3D only).
struct AxisWord {};
/// solver.alpha: a number in [0, 1] (Solver::alpha) or the word "auto" (Solver::alpha_auto).
struct AlphaWord {};

template <class S>
using Member = std::variant<double S::*, int S::*, bool S::*, std::string S::*, Vec3 S::*,
                            std::array<bool, 3> S::*, std::optional<double> S::*,
                            std::vector<std::string> S::*, Mat3 S::*, TaylorGreen S::*, Choice<S>,
                            Choices<S>, ShapeWord, AxisWord, AlphaWord>;

/// One key of a table whose values fill the struct S.
template <class S>
struct Field {
  std::string_view key;
  Member<S> member;
  std::string_view help;
  Range range{};  ///< numbers; unbounded: no range check here (a rule in case_model.cpp)
  When when = When::always;
  bool required = false;
  std::optional<Method> only{};  ///< a method-specific key: accepted and written for this method only
  /// Entries of an array of tables: a kind field (read first; the keys of the others depend on
  /// it), or the index of the kind field this key depends on (-1: every entry has it) and
  /// whether the entry's kind uses it.
  bool kind = false;
  int group = -1;
  bool (*used)(const S&, int dim) = nullptr;
};

/// One table: its dotted path ("" for the top level), its keys, and the names of the tables and
/// arrays of tables inside it (valid keys too, listed after the fields).
template <class S>
struct Section {
  std::string_view path;
  std::span<const Field<S>> fields;
  std::span<const std::string_view> tables{};
  /// Arrays of tables: why an entry does not take the key `f` ("not used by a \"plane\" wall").
  std::string (*why_not)(const S&, int dim, const Field<S>& f) = nullptr;
  std::string key(std::string_view k) const {
    return path.empty() ? std::string(k) : std::string(path) + "." + std::string(k);
  }
};

template <class M>
struct member_of;
template <class S, class T>
struct member_of<T S::*> {
  using owner = S;
  using type = T;
};

/// Choice<S> of the enum member M.
template <auto M>
constexpr auto choice(std::span<const std::string_view> names) {
  using S = typename member_of<decltype(M)>::owner;
  using E = typename member_of<decltype(M)>::type;
  return Choice<S>{names, [](const S& s) { return static_cast<int>(s.*M); },
                   [](S& s, int v) { s.*M = static_cast<E>(v); }};
}

/// Choices<S> of the member M, a std::vector of an enum.
template <auto M>
constexpr auto choices(std::span<const std::string_view> names) {
  using S = typename member_of<decltype(M)>::owner;
  using E = typename member_of<decltype(M)>::type::value_type;
  return Choices<S>{names,
                    [](const S& s) {
                      std::vector<int> v;
                      for (const E e : s.*M) v.push_back(static_cast<int>(e));
                      return v;
                    },
                    [](S& s, const std::vector<int>& v) {
                      (s.*M).clear();
                      for (const int i : v) (s.*M).push_back(static_cast<E>(i));
                    }};
}

// ---- The tables ------------------------------------------------------------------------

inline const std::array<Field<Case>, 5> top_fields{{
    {.key = "description", .member = &Case::description, .help = "free text"},
    {.key = "dimension", .member = &Case::dimension, .help = "2 or 3", .required = true},
    {.key = "scalar", .member = choice<&Case::scalar>(precision_names), .help = "the floating-point type of the state"},
    {.key = "gravity", .member = &Case::gravity, .help = "[m/s^2]; a zero vector turns gravity off"},
    {.key = "gravity_ramp_time", .member = &Case::gravity_ramp_time,
     .help = "[s]: gravity grows linearly from 0 over this time", .range = non_negative},
}};
inline constexpr std::array<std::string_view, 10> top_tables{
    "fluid", "particles", "domain", "block", "wall", "solver", "time", "output", "probes", "probe"};
inline const Section<Case> top_section{"", top_fields, top_tables};

inline const std::array<Field<Fluid>, 1> fluid_fields{{
    {.key = "rest_density", .member = &Fluid::rest_density, .help = "rho0 [kg/m^3]", .range = positive},
}};
inline constexpr std::array<std::string_view, 2> fluid_tables{"viscosity", "surface_tension"};
inline const Section<Fluid> fluid_section{"fluid", fluid_fields, fluid_tables};

inline const std::array<Field<Viscosity>, 3> viscosity_fields{{
    {.key = "model", .member = choice<&Viscosity::model>(viscosity_model_names), .help = "the viscosity model"},
    {.key = "value", .member = &Viscosity::value,
     .help = "laplacian: kinematic nu [m^2/s], > 0; xsph: epsilon, (0, 1]; none: 0"},
    {.key = "no_slip", .member = &Viscosity::no_slip, .help = "laplacian: also against the wall samples"},
}};
inline const Section<Viscosity> viscosity_section{"fluid.viscosity", viscosity_fields};

inline const std::array<Field<SurfaceTension>, 2> surface_tension_fields{{
    {.key = "model", .member = choice<&SurfaceTension::model>(surface_tension_model_names),
     .help = "the surface tension model"},
    {.key = "coefficient", .member = &SurfaceTension::coefficient, .help = "akinci: gamma, > 0; none: 0"},
}};
inline const Section<SurfaceTension> surface_tension_section{"fluid.surface_tension", surface_tension_fields};

inline const std::array<Field<Particles>, 3> particles_fields{{
    {.key = "spacing", .member = &Particles::spacing, .help = "dx [m]", .range = positive, .required = true},
    {.key = "h_over_dx", .member = &Particles::h_over_dx, .help = "h / dx; 0: the kernel's default",
     .range = closed(0.5, 4.0), .when = When::nonzero},
    {.key = "kernel", .member = choice<&Particles::kernel>(kernel_type_names), .help = "SPH kernel"},
}};
inline const Section<Particles> particles_section{"particles", particles_fields};

inline const std::array<Field<Domain>, 3> domain_fields{{
    {.key = "min", .member = &Domain::min, .help = "lower corner [m]", .required = true},
    {.key = "max", .member = &Domain::max, .help = "upper corner [m], > min on every axis", .required = true},
    {.key = "periodic", .member = &Domain::periodic, .help = "per axis; the extent a multiple of dx"},
}};
inline const Section<Domain> domain_section{"domain", domain_fields};

inline const std::array<Field<Solver>, 21> solver_fields{{
    {.key = "method", .member = choice<&Solver::method>(method_names), .help = "the formulation"},
    {.key = "omega", .member = &Solver::omega, .help = "relaxed Jacobi factor", .range = open_closed(0.0, 1.0)},
    {.key = "tolerance", .member = &Solver::tolerance, .help = "relative density error eta",
     .range = open_closed(0.0, 0.1)},
    {.key = "divergence_tolerance", .member = &Solver::divergence_tolerance,
     .help = "divergence solves; default: tolerance", .range = open_closed(0.0, 0.1), .only = Method::dfsph},
    {.key = "max_iterations", .member = &Solver::max_iterations, .help = "per solve, <= 100000",
     .range = closed(2, 100000)},
    {.key = "min_iterations", .member = &Solver::min_iterations, .help = "per solve, <= max_iterations",
     .range = at_least(1)},
    {.key = "divergence_min_iterations", .member = &Solver::divergence_min_iterations,
     .help = "divergence solves, <= max_iterations; default: min_iterations", .range = at_least(1),
     .when = When::given, .only = Method::dfsph},
    {.key = "divergence_trailing_update", .member = &Solver::divergence_trailing_update,
     .help = "divergence solves: one update past the iterate that met the tolerance", .only = Method::dfsph},
    {.key = "chebyshev", .member = &Solver::chebyshev,
     .help = "density-type solves: Chebyshev-accelerated relaxed Jacobi"},
    {.key = "alpha", .member = AlphaWord{},
     .help = "blended constraint, or \"auto\" (target_density_error); density error ~ tolerance / alpha",
     .range = closed(0.0, 1.0), .only = Method::iisph_ric},
    {.key = "warm_start", .member = &Solver::warm_start, .help = "p^0 = warm_start * p(previous step)",
     .range = closed(0.0, 1.0)},
    {.key = "boundary_pressure_gamma", .member = &Solver::boundary_pressure_gamma,
     .help = "boundary pressure term; 2: mirrored p_b = p_i", .range = closed(0.0, 2.0)},
    {.key = "clamp_pressure", .member = &Solver::clamp_pressure, .help = "p >= 0; false without a free surface"},
    {.key = "boundary_pressure", .member = choice<&Solver::boundary_pressure>(boundary_pressure_names),
     .help = "wall pressure: mirror (p_b = p_i, gamma) or extrapolate (Adami 2012)"},
    {.key = "boundary_velocity", .member = choice<&Solver::boundary_velocity>(boundary_velocity_names),
     .help = "no-slip wall velocity: sample or extrapolate (2 v_wall - v~, Adami 2012)"},
    {.key = "wall_gradient", .member = choice<&Solver::wall_gradient>(wall_gradient_names),
     .help = "extrapolated wall pressure: the fluid's own vertical pressure gradient (clamped to [0, 2 rho g]) or gravity's"},
    {.key = "target_density_error", .member = &Solver::target_density_error,
     .help = "alpha = \"auto\": the mean density error alpha holds", .range = open_closed(0.0, 0.1),
     .only = Method::iisph_ric},
    {.key = "shifting", .member = choice<&Solver::shifting>(shifting_model_names),
     .help = "particle shifting after the position update (streamwise: only the part along v); auto: fickian in a sealed periodic box, streamwise in a walled one without clamp, else none"},
    {.key = "shifting_coefficient", .member = &Solver::shifting_coefficient, .help = "A in D = A h |v| dt",
     .range = positive},
    {.key = "initial_pressure", .member = choice<&Solver::initial_pressure>(initial_pressure_names),
     .help = "start: zero; hydrostatic (per column, fluid resting on a wall); poisson (the released fluid's pressure, 0 on every free surface)"},
    {.key = "local_tolerance_factor", .member = &Solver::local_tolerance_factor,
     .help = "density solves: also max_i e_i <= factor * tolerance; 0: average only", .range = non_negative},
}};
inline const Section<Solver> solver_section{"solver", solver_fields};

inline const std::array<Field<Time>, 12> time_fields{{
    {.key = "end", .member = &Time::end, .help = "[s]", .range = positive, .required = true},
    {.key = "cfl", .member = &Time::cfl, .help = "lambda in dt = lambda dx / max|v|", .range = open_closed(0.0, 1.0)},
    {.key = "cfl_pressure", .member = &Time::cfl_pressure,
     .help = "lambda_p in dt <= lambda_p dx / sqrt(|g| H), H the fluid height along gravity; 0: off",
     .range = non_negative},
    {.key = "dt_min", .member = &Time::dt_min, .help = "[s], <= dt_max", .range = positive},
    {.key = "dt_max", .member = &Time::dt_max, .help = "[s]", .range = positive},
    {.key = "dt_fixed", .member = &Time::dt_fixed, .help = "[s], <= end: a constant dt, CFL and bounds unused",
     .range = positive},
    {.key = "reject_steps", .member = &Time::reject_steps, .help = "redo a failed step with dt/2"},
    {.key = "max_retries", .member = &Time::max_retries, .help = "tries with dt/2 per step", .range = at_least(0)},
    {.key = "reject_speed_factor", .member = &Time::reject_speed_factor,
     .help = "reject when max|v| dt > f cfl dx; 0: off", .range = non_negative},
    {.key = "reject_density_error", .member = &Time::reject_density_error,
     .help = "reject when max_i rho_i/rho0 - 1 exceeds it and the start state's; 0: off", .range = non_negative},
    {.key = "dt_growth", .member = &Time::dt_growth, .help = "dt growth per step after a rejection, >= 1",
     .range = at_least(1.0)},
    {.key = "blowup_speed", .member = &Time::blowup_speed,
     .help = "[m/s]: a step faster than it ends the run as a blow-up (exit 1); 0: 10 x the scene's energy bound or one kernel support per step, the larger",
     .range = non_negative},
}};
inline const Section<Time> time_section{"time", time_fields};

inline const std::array<Field<Output>, 5> output_fields{{
    {.key = "every", .member = &Output::every, .help = "[s] between frames; default: time.end / 50",
     .range = positive, .when = When::given},
    {.key = "formats", .member = choices<&Output::formats>(output_format_names), .help = "non-empty, no repeats"},
    {.key = "fields", .member = &Output::fields, .help = "extra per-particle fields, no repeats"},
    {.key = "compress", .member = &Output::compress, .help = "zlib (VTK) / gzip (HDF5)"},
    {.key = "checkpoint_every", .member = &Output::checkpoint_every,
     .help = "[s] between checkpoints (unisph run --restart); 0: only when a signal stops the run",
     .range = non_negative},
}};
inline const Section<Output> output_section{"output", output_fields};

inline const std::array<Field<Case>, 1> probes_fields{{
    {.key = "every", .member = &Case::probe_every, .help = "[s] between samples; 0: every step",
     .range = non_negative},
}};
inline const Section<Case> probes_section{"probes", probes_fields};

// ---- Arrays of tables: the keys of an entry depend on its kind ----------------------------

inline const std::array<Field<TaylorGreen>, 2> taylor_green_fields{{
    {.key = "amplitude", .member = &TaylorGreen::amplitude, .help = "U [m/s], != 0"},
    {.key = "length", .member = &TaylorGreen::length, .help = "L [m], > 0: the period of the field"},
}};
inline const Section<TaylorGreen> taylor_green_section{"taylor_green", taylor_green_fields};

inline bool is_box(const FluidBlock& b, int) { return b.shape == BlockShape::box; }
inline bool is_sphere(const FluidBlock& b, int) { return b.shape == BlockShape::sphere; }
inline bool is_linear(const FluidBlock& b, int) { return b.initial_velocity == VelocityField::linear; }
inline bool is_taylor_green(const FluidBlock& b, int) { return b.initial_velocity == VelocityField::taylor_green; }
std::string block_why_not(const FluidBlock& b, int dim, const Field<FluidBlock>& f);

inline const std::array<Field<FluidBlock>, 9> block_fields{{
    {.key = "shape", .member = ShapeWord{}, .help = "box, circle or sphere", .kind = true},
    {.key = "min", .member = &FluidBlock::min, .help = "box: lower corner [m]", .required = true, .group = 0,
     .used = is_box},
    {.key = "max", .member = &FluidBlock::max, .help = "box: upper corner [m]; extent >= dx", .required = true,
     .group = 0, .used = is_box},
    {.key = "center", .member = &FluidBlock::center, .help = "sphere: [m]", .required = true, .group = 0,
     .used = is_sphere},
    {.key = "radius", .member = &FluidBlock::radius, .help = "sphere: [m], >= dx / 2", .required = true,
     .group = 0, .used = is_sphere},
    {.key = "initial_velocity", .member = choice<&FluidBlock::initial_velocity>(velocity_field_names),
     .help = "the initial velocity field", .kind = true},
    {.key = "velocity", .member = &FluidBlock::velocity, .help = "linear: constant part [m/s]", .group = 5,
     .used = is_linear},
    {.key = "velocity_gradient", .member = &FluidBlock::velocity_gradient, .help = "linear: [1/s], absolute x",
     .group = 5, .used = is_linear},
    {.key = "taylor_green", .member = &FluidBlock::taylor_green, .help = "taylor_green: { amplitude, length }",
     .group = 5, .used = is_taylor_green},
}};
inline const Section<FluidBlock> block_section{"block", block_fields, {}, block_why_not};

inline bool is_plane(const Wall& w, int) { return w.kind == WallKind::plane; }
inline bool is_not_plane(const Wall& w, int) { return w.kind != WallKind::plane; }
inline bool is_tank(const Wall& w, int) { return w.kind == WallKind::tank; }
std::string wall_why_not(const Wall& w, int dim, const Field<Wall>& f);

inline const std::array<Field<Wall>, 8> wall_fields{{
    {.key = "kind", .member = choice<&Wall::kind>(wall_kind_names), .help = "tank, plane or box", .required = true,
     .kind = true},
    {.key = "min", .member = &Wall::min, .help = "tank, box: lower corner [m]", .required = true, .group = 0,
     .used = is_not_plane},
    {.key = "max", .member = &Wall::max, .help = "tank, box: upper corner [m]", .required = true, .group = 0,
     .used = is_not_plane},
    {.key = "open_top", .member = &Wall::open_top, .help = "tank: no wall on the +y face", .group = 0,
     .used = is_tank},
    {.key = "point", .member = &Wall::point, .help = "plane: a point on the wall [m]", .required = true,
     .group = 0, .used = is_plane},
    {.key = "normal", .member = &Wall::normal, .help = "plane: towards the fluid, nonzero", .required = true,
     .group = 0, .used = is_plane},
    {.key = "velocity", .member = &Wall::velocity, .help = "prescribed wall velocity [m/s]"},
    {.key = "layers", .member = &Wall::layers, .help = "sample layers; 0: ceil(kernel support / dx)",
     .range = closed(0, 10)},
}};
inline const Section<Wall> wall_section{"wall", wall_fields, {}, wall_why_not};

inline bool samples_point(const Probe& p, int) {
  return p.kind == ProbeKind::pressure || p.kind == ProbeKind::velocity || p.kind == ProbeKind::wall_pressure;
}
inline bool is_gauge(const Probe& p, int) { return p.kind == ProbeKind::water_height; }
inline bool is_gauge_3d(const Probe& p, int dim) { return p.kind == ProbeKind::water_height && dim != 2; }
inline bool is_front(const Probe& p, int) { return p.kind == ProbeKind::surge_front; }
inline bool has_floor(const Probe& p, int) { return p.kind == ProbeKind::surge_front || p.kind == ProbeKind::water_height; }
inline bool is_sensor(const Probe& p, int) { return p.kind == ProbeKind::wall_pressure; }
std::string probe_why_not(const Probe& p, int dim, const Field<Probe>& f);

inline const std::array<Field<Probe>, 10> probe_fields{{
    {.key = "kind", .member = choice<&Probe::kind>(probe_kind_names), .help = "what is sampled", .required = true,
     .kind = true},
    {.key = "name", .member = &Probe::name, .help = "unique, [A-Za-z0-9_.-]+", .required = true},
    {.key = "point", .member = &Probe::point, .help = "pressure, velocity, wall_pressure (centre on the wall): inside the domain [m]",
     .required = true, .group = 0, .used = samples_point},
    {.key = "x", .member = &Probe::x, .help = "water_height: gauge x [m]", .required = true, .group = 0,
     .used = is_gauge},
    {.key = "z", .member = &Probe::z, .help = "water_height, 3D: gauge z [m]", .required = true, .group = 0,
     .used = is_gauge_3d},
    {.key = "axis", .member = AxisWord{}, .help = "surge_front: the direction the front runs: x or -x, or z or -z in 3D", .group = 0, .used = is_front},
    {.key = "floor", .member = &Probe::floor,
     .help = "surge_front, water_height (where the gauge line starts): floor y [m]; default: the first tank's",
     .group = 0, .used = has_floor},
    {.key = "method", .member = choice<&Probe::method>(gauge_method_names),
     .help = "water_height: shepard (fluid fraction 1/2) or highest (top particle)", .group = 0, .used = is_gauge},
    {.key = "normal", .member = &Probe::normal,
     .help = "wall_pressure: wall normal towards the fluid; default: that of the nearest wall surface (tank or box face, plane), on which the point must lie", .group = 0,
     .used = is_sensor},
    {.key = "size", .member = &Probe::size, .help = "wall_pressure: sensor diameter (3D) / length (2D) [m]",
     .range = non_negative, .group = 0, .used = is_sensor},
}};
inline const Section<Probe> probe_section{"probe", probe_fields, {}, probe_why_not};

/// The valid keys of a section: its fields, then its tables.
template <class S>
std::vector<std::string_view> keys(const Section<S>& s) {
  std::vector<std::string_view> out;
  for (const Field<S>& f : s.fields) out.push_back(f.key);
  out.insert(out.end(), s.tables.begin(), s.tables.end());
  return out;
}

}  // namespace unisph::io::detail
