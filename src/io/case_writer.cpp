/// to_toml: the resolved case as a TOML file, written by hand (no toml11 here), so that the
/// layout is stable and every number is the shortest text that reads back to the same double.
#include <cstdio>
#include <sstream>

#include "case_internal.hpp"
#include "unisph/io/case_loader.hpp"

namespace unisph::io {
namespace {

/// A TOML float: shortest round-trip digits, with ".0" where they would read as an integer.
std::string num(double x) {
  std::string s = detail::format_number(x);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string str(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') out += '\\', out += ch;
    else if (ch == '\n') out += "\\n";
    else if (ch == '\t') out += "\\t";
    else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else out += ch;
  }
  return out + "\"";
}

class Writer {
 public:
  explicit Writer(int dim) : dim_(static_cast<std::size_t>(dim)) {}
  void header(std::string_view h) { os_ << '\n' << h << '\n'; }
  void raw(std::string_view key, const std::string& text) { os_ << key << " = " << text << '\n'; }
  void number(std::string_view key, double x) { raw(key, num(x)); }
  void integer(std::string_view key, int x) { raw(key, std::to_string(x)); }
  void boolean(std::string_view key, bool b) { raw(key, b ? "true" : "false"); }
  void string(std::string_view key, std::string_view s) { raw(key, str(s)); }
  void vec(std::string_view key, const Vec3& v) { raw(key, vec_text(v)); }
  void mat(std::string_view key, const Mat3& m) {
    std::string s = "[";
    for (std::size_t i = 0; i < dim_; ++i) s += (i ? ", " : "") + vec_text(m[i]);
    raw(key, s + "]");
  }
  void bools(std::string_view key, const std::array<bool, 3>& b) {
    std::string s = "[";
    for (std::size_t i = 0; i < dim_; ++i) s += std::string(i ? ", " : "") + (b[i] ? "true" : "false");
    raw(key, s + "]");
  }
  template <class List, class Name>
  void strings(std::string_view key, const List& list, Name name) {
    std::string s = "[";
    for (std::size_t i = 0; i < list.size(); ++i) s += (i ? ", " : "") + str(name(list[i]));
    raw(key, s + "]");
  }
  void comment(std::string_view text) { os_ << "# " << text << '\n'; }
  std::string text() const { return os_.str(); }

 private:
  std::string vec_text(const Vec3& v) const {
    std::string s = "[";
    for (std::size_t i = 0; i < dim_; ++i) s += (i ? ", " : "") + num(v[i]);
    return s + "]";
  }
  std::size_t dim_;
  std::ostringstream os_;
};

}  // namespace

std::string to_toml(const Case& c) {
  Writer w(c.dimension);
  w.comment("unisph resolved case: every value explicit. Loading this file gives the same case.");
  w.string("description", c.description);
  w.integer("dimension", c.dimension);
  w.string("scalar", to_string(c.scalar));
  w.vec("gravity", c.gravity);
  w.number("gravity_ramp_time", c.gravity_ramp_time);

  w.header("[fluid]");
  w.number("rest_density", c.fluid.rest_density);
  w.header("[fluid.viscosity]");
  w.string("model", to_string(c.fluid.viscosity.model));
  w.number("value", c.fluid.viscosity.value);
  w.boolean("no_slip", c.fluid.viscosity.no_slip);
  w.header("[fluid.surface_tension]");
  w.string("model", to_string(c.fluid.surface_tension.model));
  w.number("coefficient", c.fluid.surface_tension.coefficient);

  w.header("[particles]");
  w.number("spacing", c.particles.spacing);
  w.number("h_over_dx", c.particles.h_over_dx);
  w.string("kernel", to_string(c.particles.kernel));

  w.header("[domain]");
  w.vec("min", c.domain.min);
  w.vec("max", c.domain.max);
  w.bools("periodic", c.domain.periodic);

  w.header("[solver]");
  w.string("method", to_string(c.solver.method));
  w.number("omega", c.solver.omega);
  w.number("tolerance", c.solver.tolerance);
  if (c.solver.method == Method::dfsph) w.number("divergence_tolerance", c.solver.divergence_tolerance);
  w.integer("max_iterations", c.solver.max_iterations);
  w.integer("min_iterations", c.solver.min_iterations);
  if (c.solver.method == Method::dfsph) w.integer("divergence_min_iterations", c.solver.divergence_min_iterations);
  if (c.solver.method == Method::iisph_ric) w.number("alpha", c.solver.alpha);
  w.number("warm_start", c.solver.warm_start);
  w.number("boundary_pressure_gamma", c.solver.boundary_pressure_gamma);
  w.boolean("clamp_pressure", c.solver.clamp_pressure);

  w.header("[time]");
  w.number("end", c.time.end);
  w.number("cfl", c.time.cfl);
  w.number("dt_min", c.time.dt_min);
  w.number("dt_max", c.time.dt_max);
  if (c.time.dt_fixed) w.number("dt_fixed", *c.time.dt_fixed);

  w.header("[output]");
  w.number("every", c.output.every);
  w.strings("formats", c.output.formats, [](OutputFormat f) { return to_string(f); });
  w.strings("fields", c.output.fields, [](const std::string& f) { return std::string_view(f); });
  w.boolean("compress", c.output.compress);

  w.header("[probes]");
  w.number("every", c.probe_every);

  for (const FluidBlock& b : c.blocks) {
    w.header("[[block]]");
    if (b.shape == BlockShape::box) {
      w.string("shape", "box");
      w.vec("min", b.min);
      w.vec("max", b.max);
    } else {
      w.string("shape", c.dimension == 2 ? "circle" : "sphere");
      w.vec("center", b.center);
      w.number("radius", b.radius);
    }
    w.string("initial_velocity", to_string(b.initial_velocity));
    if (b.initial_velocity == VelocityField::linear) {
      w.vec("velocity", b.velocity);
      w.mat("velocity_gradient", b.velocity_gradient);
    } else {
      w.raw("taylor_green", "{ amplitude = " + num(b.taylor_green.amplitude) +
                                ", length = " + num(b.taylor_green.length) + " }");
    }
  }
  for (const Wall& x : c.walls) {
    w.header("[[wall]]");
    w.string("kind", to_string(x.kind));
    if (x.kind == WallKind::plane) {
      w.vec("point", x.point);
      w.vec("normal", x.normal);
    } else {
      w.vec("min", x.min);
      w.vec("max", x.max);
      if (x.kind == WallKind::tank) w.boolean("open_top", x.open_top);
    }
    w.vec("velocity", x.velocity);
    w.integer("layers", x.layers);
  }
  for (const Probe& p : c.probes) {
    w.header("[[probe]]");
    w.string("kind", to_string(p.kind));
    w.string("name", p.name);
    switch (p.kind) {
      case ProbeKind::pressure:
      case ProbeKind::velocity: w.vec("point", p.point); break;
      case ProbeKind::water_height:
        w.number("x", p.x);
        if (c.dimension == 3) w.number("z", p.z);
        break;
      case ProbeKind::surge_front:
        w.string("axis", p.axis == 2 ? "z" : "x");
        w.number("floor", p.floor);
        break;
    }
  }
  return w.text();
}

}  // namespace unisph::io
