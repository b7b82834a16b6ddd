#pragma once
/// Private to src/io: the one description of every table of a case file with fixed keys (the
/// top level, [fluid], [fluid.viscosity], [fluid.surface_tension], [particles], [domain],
/// [solver], [time], [output], [probes]). A section lists its keys in file order, each with the
/// Case member it fills, its valid range, when the range applies, whether it is required, the
/// method it belongs to, and a line of help. Its default is the member's initialiser in
/// case.hpp (which takes the solver's values from SolverConfig); nothing here repeats one.
///
/// One table drives the reader (types, required keys, the unknown-key report with its list of
/// valid keys: case_loader.cpp), the range checks (case_model.cpp), the resolved-case writer
/// (case_writer.cpp) and so `unisph check`'s messages. Model: pbrt-v4's ParameterDictionary,
/// whose ReportUnused is our unknown-key report. The arrays of tables ([[block]], [[wall]],
/// [[probe]]), whose keys depend on the entry's kind, are read and written by hand.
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

template <class S>
using Member = std::variant<double S::*, int S::*, bool S::*, std::string S::*, Vec3 S::*,
                            std::array<bool, 3> S::*, std::optional<double> S::*,
                            std::vector<std::string> S::*, Choice<S>, Choices<S>>;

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
};

/// One table: its dotted path ("" for the top level), its keys, and the names of the tables and
/// arrays of tables inside it (valid keys too, listed after the fields).
template <class S>
struct Section {
  std::string_view path;
  std::span<const Field<S>> fields;
  std::span<const std::string_view> tables{};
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

inline const std::array<Field<Solver>, 11> solver_fields{{
    {.key = "method", .member = choice<&Solver::method>(method_names), .help = "the formulation"},
    {.key = "omega", .member = &Solver::omega, .help = "relaxed Jacobi factor", .range = open_closed(0.0, 1.0)},
    {.key = "tolerance", .member = &Solver::tolerance, .help = "relative density error eta",
     .range = open_closed(0.0, 0.1)},
    {.key = "divergence_tolerance", .member = &Solver::divergence_tolerance,
     .help = "divergence solves; default: tolerance", .range = open_closed(0.0, 0.1), .only = Method::dfsph},
    {.key = "max_iterations", .member = &Solver::max_iterations, .help = "per solve", .range = at_least(2)},
    {.key = "min_iterations", .member = &Solver::min_iterations, .help = "per solve, <= max_iterations",
     .range = at_least(1)},
    {.key = "divergence_min_iterations", .member = &Solver::divergence_min_iterations,
     .help = "divergence solves, <= max_iterations; default: min_iterations", .range = at_least(1),
     .when = When::given, .only = Method::dfsph},
    {.key = "alpha", .member = &Solver::alpha, .help = "blended constraint; density error ~ tolerance / alpha",
     .range = closed(0.0, 1.0), .only = Method::iisph_ric},
    {.key = "warm_start", .member = &Solver::warm_start, .help = "p^0 = warm_start * p(previous step)",
     .range = closed(0.0, 1.0)},
    {.key = "boundary_pressure_gamma", .member = &Solver::boundary_pressure_gamma,
     .help = "boundary pressure term; 2: mirrored p_b = p_i", .range = closed(0.0, 2.0)},
    {.key = "clamp_pressure", .member = &Solver::clamp_pressure, .help = "p >= 0; false without a free surface"},
}};
inline const Section<Solver> solver_section{"solver", solver_fields};

inline const std::array<Field<Time>, 5> time_fields{{
    {.key = "end", .member = &Time::end, .help = "[s]", .range = positive, .required = true},
    {.key = "cfl", .member = &Time::cfl, .help = "lambda in dt = lambda dx / max|v|", .range = open_closed(0.0, 1.0)},
    {.key = "dt_min", .member = &Time::dt_min, .help = "[s], <= dt_max", .range = positive},
    {.key = "dt_max", .member = &Time::dt_max, .help = "[s]", .range = positive},
    {.key = "dt_fixed", .member = &Time::dt_fixed, .help = "[s], <= end: a constant dt, CFL and bounds unused",
     .range = positive},
}};
inline const Section<Time> time_section{"time", time_fields};

inline const std::array<Field<Output>, 4> output_fields{{
    {.key = "every", .member = &Output::every, .help = "[s] between frames; default: time.end / 50",
     .range = positive, .when = When::given},
    {.key = "formats", .member = choices<&Output::formats>(output_format_names), .help = "non-empty, no repeats"},
    {.key = "fields", .member = &Output::fields, .help = "extra per-particle fields, no repeats"},
    {.key = "compress", .member = &Output::compress, .help = "zlib (VTK) / gzip (HDF5)"},
}};
inline const Section<Output> output_section{"output", output_fields};

inline const std::array<Field<Case>, 1> probes_fields{{
    {.key = "every", .member = &Case::probe_every, .help = "[s] between samples; 0: every step",
     .range = non_negative},
}};
inline const Section<Case> probes_section{"probes", probes_fields};

/// The valid keys of a section: its fields, then its tables.
template <class S>
std::vector<std::string_view> keys(const Section<S>& s) {
  std::vector<std::string_view> out;
  for (const Field<S>& f : s.fields) out.push_back(f.key);
  out.insert(out.end(), s.tables.begin(), s.tables.end());
  return out;
}

}  // namespace unisph::io::detail
