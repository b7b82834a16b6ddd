/// Case file reading: the only translation unit that includes toml11 (it compiles slowly).
/// Here: TOML syntax, `--set` overrides, unknown keys, types, enum words and vector lengths,
/// and where every value came from; the typed TOML access itself is in toml_reader.hpp. The
/// checks on values (ranges, geometry, consistency) and the resolved defaults are in
/// case_model.cpp, on the plain structs.
#include <toml.hpp>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <system_error>
#include <variant>

#include "case_internal.hpp"
#include "case_schema.hpp"
#include "toml_reader.hpp"
#include "unisph/io/case_loader.hpp"

namespace unisph::io {
namespace {

using namespace toml_reading;  // Reader, Node, Words, Diagnostics, Where, KeyPart

/// Reports the keys of `t` not in `allowed`; one that is valid for another kind (in `all`) is
/// explained with `kind_text` ("not used by a \"plane\" wall").
void check_kind_keys(Reader& r, const Node& t, const Words& allowed, const Words& all,
                     const std::string& kind_text) {
  r.check_keys(t, allowed, [&](const std::string& k) {
    return contains(all, k) ? "not used by " + kind_text : std::string();
  });
}

Words operator+(Words a, const Words& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void read_block(Reader& r, const Node& b, FluidBlock& out) {
  bool shape_ok = true;
  std::string shape;
  if (r.string(b, "shape", shape)) {
    if (shape == "box") {
      out.shape = BlockShape::box;
    } else if (shape == "circle" || shape == "sphere") {
      out.shape = BlockShape::sphere;
    } else {
      shape_ok = false;
      r.diag().error(b.key("shape"), "unknown value \"" + shape + "\"; valid: box, circle, sphere");
    }
  } else if (r.has(b, "shape")) {
    shape_ok = false;
  }
  const bool field_ok = !r.has(b, "initial_velocity") ||
                        r.choice(b, "initial_velocity", words(velocity_field_names), out.initial_velocity);
  const Words box{"min", "max"}, sphere{"center", "radius"};
  const Words linear{"velocity", "velocity_gradient"}, tgv{"taylor_green"};
  Words allowed{"shape", "initial_velocity"};
  if (shape_ok) allowed = allowed + (out.shape == BlockShape::box ? box : sphere);
  else allowed = allowed + box + sphere;
  if (field_ok) allowed = allowed + (out.initial_velocity == VelocityField::linear ? linear : tgv);
  else allowed = allowed + linear + tgv;
  const std::string shape_text = out.shape == BlockShape::box ? "a box block"
                                 : r.dim == 3                  ? "a sphere block"
                                                               : "a circle block";
  r.check_keys(b, allowed, [&](const std::string& k) {
    if (contains(box, k) || contains(sphere, k)) return "not used by " + shape_text;
    if (contains(linear, k) || contains(tgv, k))
      return "not used with initial_velocity = \"" + std::string(to_string(out.initial_velocity)) + "\"";
    return std::string();
  });
  if (shape_ok && out.shape == BlockShape::box) {
    if (r.require(b, "min")) r.vec(b, "min", out.min);
    if (r.require(b, "max")) r.vec(b, "max", out.max);
  } else if (shape_ok) {
    if (r.require(b, "center")) r.vec(b, "center", out.center);
    if (r.require(b, "radius")) r.number(b, "radius", out.radius);
  }
  if (field_ok && out.initial_velocity == VelocityField::linear) {
    r.vec(b, "velocity", out.velocity);
    r.mat(b, "velocity_gradient", out.velocity_gradient);
  } else if (field_ok) {
    const Node tg = r.table(b, "taylor_green");
    r.check_keys(tg, {"amplitude", "length"});
    r.number(tg, "amplitude", out.taylor_green.amplitude);
    r.number(tg, "length", out.taylor_green.length);
  }
}

void read_wall(Reader& r, const Node& w, Wall& out) {
  const bool kind_ok = r.require(w, "kind") && r.choice(w, "kind", words(wall_kind_names), out.kind);
  const Words common{"kind", "velocity", "layers"}, tank{"min", "max", "open_top"}, plane{"point", "normal"};
  const Words own = out.kind == WallKind::plane  ? plane
                    : out.kind == WallKind::tank ? tank
                                                 : Words{"min", "max"};
  check_kind_keys(r, w, kind_ok ? common + own : common + tank + plane, common + tank + plane,
                  "a \"" + std::string(to_string(out.kind)) + "\" wall");
  r.vec(w, "velocity", out.velocity);
  r.integer(w, "layers", out.layers);
  if (!kind_ok) return;
  if (out.kind == WallKind::plane) {
    if (r.require(w, "point")) r.vec(w, "point", out.point);
    if (r.require(w, "normal")) r.vec(w, "normal", out.normal);
  } else {
    if (r.require(w, "min")) r.vec(w, "min", out.min);
    if (r.require(w, "max")) r.vec(w, "max", out.max);
    if (out.kind == WallKind::tank) r.boolean(w, "open_top", out.open_top);
  }
}

void read_probe(Reader& r, const Node& p, Probe& out) {
  const bool kind_ok = r.require(p, "kind") && r.choice(p, "kind", words(probe_kind_names), out.kind);
  if (r.require(p, "name")) r.string(p, "name", out.name);
  const Words common{"kind", "name"}, point{"point"}, gauge{"x", "z"}, front{"axis", "floor"};
  Words own = out.kind == ProbeKind::water_height  ? gauge
              : out.kind == ProbeKind::surge_front ? front
                                                   : point;
  if (r.dim == 2 && out.kind == ProbeKind::water_height) own = {"x"};
  r.check_keys(p, kind_ok ? common + own : common + point + gauge + front, [&](const std::string& k) {
    if (k == "z" && r.dim == 2 && out.kind == ProbeKind::water_height) return std::string("not used in 2D");
    if (contains(point + gauge + front, k))
      return "not used by a \"" + std::string(to_string(out.kind)) + "\" probe";
    return std::string();
  });
  if (!kind_ok) return;
  switch (out.kind) {
    case ProbeKind::pressure:
    case ProbeKind::velocity:
      if (r.require(p, "point")) r.vec(p, "point", out.point);
      break;
    case ProbeKind::water_height:
      if (r.require(p, "x")) r.number(p, "x", out.x);
      if (r.dim == 3 && r.require(p, "z")) r.number(p, "z", out.z);
      break;
    case ProbeKind::surge_front: {
      std::string axis;
      if (r.string(p, "axis", axis)) {
        if (axis == "x") out.axis = 0;
        else if (axis == "z" && r.dim != 2) out.axis = 2;
        else
          r.diag().error(p.key("axis"),
                         "unknown value \"" + axis + "\"; valid: " + (r.dim == 2 ? "x" : "x, z"));
      }
      r.number(p, "floor", out.floor);
      break;
    }
  }
}

/// Reads one field of a section into `s`; false when it is absent or bad.
template <class S>
struct FieldReader {
  Reader& r;
  const Node& t;
  std::string_view k;
  S& s;

  bool operator()(double S::*m) { return r.number(t, k, s.*m); }
  bool operator()(int S::*m) { return r.integer(t, k, s.*m); }
  bool operator()(bool S::*m) { return r.boolean(t, k, s.*m); }
  bool operator()(std::string S::*m) { return r.string(t, k, s.*m); }
  bool operator()(Vec3 S::*m) { return r.vec(t, k, s.*m); }
  bool operator()(std::array<bool, 3> S::*m) { return r.bools(t, k, s.*m); }
  bool operator()(std::optional<double> S::*m) {
    double x = 0.0;
    if (!r.number(t, k, x)) return false;
    s.*m = x;
    return true;
  }
  bool operator()(std::vector<std::string> S::*m) {
    const toml::array* a = r.array(t, k, "an array of strings");
    if (a == nullptr) return false;
    (s.*m).clear();
    for (std::size_t i = 0; i < a->size(); ++i) {
      std::string x;
      r.string_value((*a)[i], item(i), x);
      (s.*m).push_back(x);  // the names are checked in case_model.cpp; keeps indices aligned
    }
    return true;
  }
  bool operator()(const detail::Choice<S>& c) {
    int v = 0;
    if (!r.choice(t, k, Words(c.names.begin(), c.names.end()), v)) return false;
    c.set(s, v);
    return true;
  }
  bool operator()(const detail::Choices<S>& c) {
    const toml::array* a = r.array(t, k, "an array of strings");
    if (a == nullptr) return false;
    std::vector<int> v;
    for (std::size_t i = 0; i < a->size(); ++i)
      if (int x = 0; r.choice_value((*a)[i], item(i), Words(c.names.begin(), c.names.end()), x)) v.push_back(x);
    c.set(s, v);
    return true;
  }

 private:
  std::string item(std::size_t i) const { return t.key(k) + "[" + std::to_string(i) + "]"; }
};

/// Reads fields [first, last) of a section: a required one that is missing is reported.
template <class S>
void read_fields(Reader& r, const Node& t, const detail::Section<S>& sec, S& s, std::size_t first = 0,
                 std::size_t last = SIZE_MAX) {
  for (std::size_t i = first; i < sec.fields.size() && i < last; ++i) {
    const detail::Field<S>& f = sec.fields[i];
    if (f.required && !r.require(t, f.key)) continue;
    std::visit(FieldReader<S>{r, t, f.key, s}, f.member);
  }
}

/// Reports the keys of table `t` that `sec` does not have, then reads its fields.
template <class S>
void read_section(Reader& r, const Node& t, const detail::Section<S>& sec, S& s) {
  r.check_keys(t, detail::keys(sec));
  read_fields(r, t, sec, s);
}

/// The top-level keys: the dimension first, which sets the length of every vector after it.
void read_top(Reader& r, const Node& top, Case& c) {
  const auto& sec = detail::top_section;
  r.check_keys(top, detail::keys(sec));
  read_fields(r, top, sec, c, 0, 2);  // description, dimension
  if (r.diag().was_given("dimension") && !r.diag().bad("dimension")) {
    if (c.dimension == 2 || c.dimension == 3) r.dim = c.dimension;
    else r.diag().error("dimension", std::to_string(c.dimension) + " is not valid; valid: 2, 3");
  }
  read_fields(r, top, sec, c, 2);
}

void read_case(const toml::value& root, Case& c, Diagnostics& d) {
  Reader r(d);
  const Node top{&root, ""};
  read_top(r, top, c);
  const Node fluid = r.table(top, "fluid");
  read_section(r, fluid, detail::fluid_section, c.fluid);
  read_section(r, r.table(fluid, "viscosity"), detail::viscosity_section, c.fluid.viscosity);
  read_section(r, r.table(fluid, "surface_tension"), detail::surface_tension_section, c.fluid.surface_tension);
  read_section(r, r.table(top, "particles"), detail::particles_section, c.particles);
  read_section(r, r.table(top, "domain"), detail::domain_section, c.domain);
  for (const Node& b : r.table_array(top, "block")) {
    c.blocks.emplace_back();
    if (b.v != nullptr) read_block(r, b, c.blocks.back());
  }
  for (const Node& w : r.table_array(top, "wall")) {
    c.walls.emplace_back();
    if (w.v != nullptr) read_wall(r, w, c.walls.back());
  }
  read_section(r, r.table(top, "solver"), detail::solver_section, c.solver);
  read_section(r, r.table(top, "time"), detail::time_section, c.time);
  read_section(r, r.table(top, "output"), detail::output_section, c.output);
  read_section(r, r.table(top, "probes"), detail::probes_section, c);
  for (const Node& p : r.table_array(top, "probe")) {
    c.probes.emplace_back();
    if (p.v != nullptr) read_probe(r, p, c.probes.back());
  }
}

// ---- Overrides --------------------------------------------------------------------------

/// A TOML value parsed from override text, located at set_origin; nullopt if it is not one.
std::optional<toml::value> parse_set_value(const std::string& text) {
  std::istringstream in("v = " + text);
  try {
    const toml::value doc = toml::parse(in, std::string(detail::set_origin));
    if (doc.as_table().size() == 1 && doc.contains("v")) return doc.at("v");
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

void apply_override(toml::value& root, const std::string& text, Diagnostics& d) {
  const Where set{std::string(detail::set_origin), 0, 0};
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos)
    return d.error(set, detail::trim(text), "expected key=value, e.g. solver.omega=0.3");
  const std::string key = detail::trim(std::string_view(text).substr(0, eq));
  const std::string value_text = detail::trim(std::string_view(text).substr(eq + 1));
  std::vector<KeyPart> parts;
  if (!detail::split_key(key, parts))
    return d.error(set, key, "not a key; expected names and indices, e.g. solver.omega, block[0].min");
  const std::string shown = detail::key_text(parts, parts.size());
  const bool bare = detail::is_bare_word(value_text);
  const std::optional<toml::value> value = parse_set_value(bare ? "\"" + value_text + "\"" : value_text);
  if (!value)
    return d.error(set, shown, "cannot read \"" + value_text + "\" as a TOML value (a number, "
                                   "true/false, an [array], a \"string\" or a bare word)");
  toml::value* node = &root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const KeyPart& part = parts[i];
    const bool last = i + 1 == parts.size();
    const std::string here = detail::key_text(parts, i);  // the container's key
    if (!part.name.empty()) {
      if (!node->is_table()) {
        const std::string hint = node->is_array() ? "; give an index, e.g. " + here + "[0]." + part.name : "";
        return d.error(set, shown, here + " is not a table" + hint);
      }
      auto& tab = node->as_table();
      const bool next_is_index = !last && parts[i + 1].name.empty();
      if (last) return void(tab[part.name] = *value);
      if (tab.count(part.name) == 0) {
        if (next_is_index)
          return d.error(set, shown, "the case has no " + detail::key_text(parts, i + 1) +
                                         " entries; an override cannot add one");
        tab[part.name] = *parse_set_value("{}");
      }
      node = &tab[part.name];
    } else {
      if (!node->is_array()) return d.error(set, shown, here + " is not an array");
      auto& arr = node->as_array();
      if (part.index >= arr.size())
        return d.error(set, shown, "index " + std::to_string(part.index) + " is past the end (" + here +
                                       " has " + std::to_string(arr.size()) +
                                       " entries); an override cannot add an entry");
      if (last) return void(arr[part.index] = *value);
      node = &arr[part.index];
    }
  }
}

}  // namespace

Case load_case_from_string(std::string_view text, std::string_view display_name,
                           const std::vector<std::string>& overrides) {
  Diagnostics d{std::string(display_name)};
  toml::value root;
  try {
    std::istringstream in{std::string(text)};
    root = toml::parse(in, std::string(display_name));
  } catch (const toml::exception& e) {
    std::string msg = e.what();
    if (msg.rfind("[error] ", 0) == 0) msg.erase(0, 8);
    const int line = static_cast<int>(e.location().line());
    d.error(Where{std::string(display_name), line, 0}, "", "syntax error: " + msg);
    d.raise();
  } catch (const std::exception& e) {  // toml11 reports a few problems as std::runtime_error
    d.error(Where{std::string(display_name), 0, 0}, "", std::string("cannot parse: ") + e.what());
    d.raise();
  }
  for (const std::string& o : overrides) apply_override(root, o, d);
  Case c;
  read_case(root, c, d);
  detail::check_and_resolve(c, d);
  if (d.any()) d.raise();
  return c;
}

Case load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  const std::string name = file.string();
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  std::string problem;
  std::string text;
  if (!std::filesystem::exists(status)) {
    problem = "case file not found";
  } else if (std::filesystem::is_directory(status)) {
    problem = "is a directory, not a case file";
  } else {
    std::ifstream in(file, std::ios::binary);
    if (in) text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!in.is_open() || in.bad()) problem = "cannot read the case file";
  }
  if (!problem.empty()) throw CaseError({CaseIssue{name, 0, "", problem}});
  return load_case_from_string(text, name, overrides);
}

}  // namespace unisph::io
