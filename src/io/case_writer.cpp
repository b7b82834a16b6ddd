/// to_toml: the resolved case as a TOML file, written by hand (no toml11 here), so that the
/// layout is stable and every number is the shortest text that reads back to the same double.
#include <cstdio>
#include <sstream>
#include <variant>

#include "case_internal.hpp"
#include "case_schema.hpp"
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
  void raw(std::string_view key, const std::string& text) {
    os_ << key << " = " << text;
    if (!note_.empty()) os_ << "  # " << note_;
    os_ << '\n';
    note_.clear();
  }
  /// A comment for the next key's line.
  void note(std::string text) { note_ = std::move(text); }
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
  std::string note_;
};

/// Writes one field of a section from `s`.
template <class S>
struct FieldWriter {
  Writer& w;
  std::string_view k;
  const S& s;

  void operator()(double S::*m) const { w.number(k, s.*m); }
  void operator()(int S::*m) const { w.integer(k, s.*m); }
  void operator()(bool S::*m) const { w.boolean(k, s.*m); }
  void operator()(std::string S::*m) const { w.string(k, s.*m); }
  void operator()(Vec3 S::*m) const { w.vec(k, s.*m); }
  void operator()(std::array<bool, 3> S::*m) const { w.bools(k, s.*m); }
  void operator()(std::optional<double> S::*m) const {
    if (s.*m) w.number(k, *(s.*m));
  }
  void operator()(std::vector<std::string> S::*m) const {
    w.strings(k, s.*m, [](const std::string& f) { return std::string_view(f); });
  }
  void operator()(const detail::Choice<S>& c) const { w.string(k, c.names[static_cast<std::size_t>(c.get(s))]); }
  void operator()(const detail::Choices<S>& c) const {
    w.strings(k, c.get(s), [&](int i) { return c.names[static_cast<std::size_t>(i)]; });
  }
};

/// What a key of the schema takes: "required; dfsph only; (0, 1]; relaxed Jacobi factor".
template <class S>
std::string field_note(const detail::Field<S>& f) {
  std::string n;
  const auto add = [&](std::string_view part) { n += (n.empty() ? "" : "; ") + std::string(part); };
  if (f.required) add("required");
  if (f.only) add(std::string(to_string(*f.only)) + " only");
  if (f.range.bounded())
    add((f.when == detail::When::nonzero ? "0 or " : "") + detail::range_text(f.range) +
        (f.when == detail::When::given ? " when given" : ""));
  if (const auto c = std::get_if<detail::Choice<S>>(&f.member))
    add("one of " + detail::join({c->names.begin(), c->names.end()}));
  if (const auto c = std::get_if<detail::Choices<S>>(&f.member))
    add("of " + detail::join({c->names.begin(), c->names.end()}));
  add(f.help);
  return n;
}

/// The section's header and every field, but the method-specific keys of other methods; with
/// `annotate`, every field (an unset one as a comment), each with its field_note.
template <class S>
void write_section(Writer& w, const detail::Section<S>& sec, const S& s, Method method, bool annotate = false) {
  if (!sec.path.empty()) w.header("[" + std::string(sec.path) + "]");
  for (const detail::Field<S>& f : sec.fields) {
    if (f.only && *f.only != method && !annotate) continue;
    if (!annotate) {
      std::visit(FieldWriter<S>{w, f.key, s}, f.member);
    } else if (const auto o = std::get_if<std::optional<double> S::*>(&f.member); o && !(s.**o)) {
      w.comment(std::string(f.key) + ": not set; " + field_note(f));
    } else {
      w.note(field_note(f));
      std::visit(FieldWriter<S>{w, f.key, s}, f.member);
    }
  }
}

void write_blocks(Writer& w, const Case& c) {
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
}

void write_walls(Writer& w, const Case& c) {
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
}

void write_probes(Writer& w, const Case& c) {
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
}

/// The tables with fixed keys, in file order.
void write_sections(Writer& w, const Case& c, bool annotate) {
  const Method m = c.solver.method;
  write_section(w, detail::top_section, c, m, annotate);
  write_section(w, detail::fluid_section, c.fluid, m, annotate);
  write_section(w, detail::viscosity_section, c.fluid.viscosity, m, annotate);
  write_section(w, detail::surface_tension_section, c.fluid.surface_tension, m, annotate);
  write_section(w, detail::particles_section, c.particles, m, annotate);
  write_section(w, detail::domain_section, c.domain, m, annotate);
  write_section(w, detail::solver_section, c.solver, m, annotate);
  write_section(w, detail::time_section, c.time, m, annotate);
  write_section(w, detail::output_section, c.output, m, annotate);
  write_section(w, detail::probes_section, c, m, annotate);
}

}  // namespace

std::string case_keys_toml() {
  const Case c;
  Writer w(c.dimension);
  w.comment("unisph case keys: each with its default (a 2D case), range or words, and what it is.");
  w.comment("[[block]], [[wall]] and [[probe]] entries are described in unisph/io/case.hpp.");
  write_sections(w, c, true);
  return w.text();
}

std::string to_toml(const Case& c) {
  Writer w(c.dimension);
  w.comment("unisph resolved case: every value explicit. Loading this file gives the same case.");
  write_sections(w, c, false);
  write_blocks(w, c);
  write_walls(w, c);
  write_probes(w, c);
  return w.text();
}

}  // namespace unisph::io
