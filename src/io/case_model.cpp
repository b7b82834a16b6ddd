/// The case model without TOML: issue formatting, the value checks (ranges, geometry,
/// consistency), resolution of dependent defaults, and the resolved-case writer.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "case_internal.hpp"
#include "unisph/io/case_loader.hpp"

namespace unisph::io {

std::string format_issue(const CaseIssue& issue) {
  std::string s;
  if (issue.file == detail::set_origin) s = std::string(detail::set_origin) + (issue.key.empty() ? "" : " " + issue.key) + ": ";
  else s = issue.file + (issue.line > 0 ? ":" + std::to_string(issue.line) : "") + ": " + (issue.key.empty() ? "" : issue.key + ": ");
  return s + issue.message;
}

namespace {
std::string format_issues(const std::vector<CaseIssue>& issues) {
  std::string s;
  for (const CaseIssue& i : issues) s += (s.empty() ? "" : "\n") + format_issue(i);
  return s;
}
}  // namespace

CaseError::CaseError(std::vector<CaseIssue> issues) : Error(format_issues(issues)), issues_(std::move(issues)) {}

std::string CaseError::count_text() const {
  return std::to_string(issues_.size()) + (issues_.size() == 1 ? " error" : " errors") + " in case file";
}

namespace detail {

Where Diagnostics::where(std::string key) const {
  while (!key.empty()) {
    if (const auto it = given_.find(key); it != given_.end()) return it->second;
    const std::size_t cut = key.find_last_of(".[");
    key.resize(cut == std::string::npos ? 0 : cut);
  }
  return Where{file_, 0, 0};
}

void Diagnostics::error(const Where& where, std::string key, std::string message) {
  issues_.push_back(Entry{where, CaseIssue{where.file, where.line, std::move(key), std::move(message)}});
}

bool Diagnostics::bad(std::string_view key) const {
  return std::any_of(issues_.begin(), issues_.end(), [&](const Entry& e) {
    const std::string& k = e.issue.key;
    return k.compare(0, key.size(), key) == 0 && (k.size() == key.size() || k[key.size()] == '.' || k[key.size()] == '[');
  });
}

bool Diagnostics::bad_here(std::string_view key) const {
  return std::any_of(issues_.begin(), issues_.end(), [&](const Entry& e) { return e.issue.key == key; });
}

void Diagnostics::raise() const {
  std::vector<Entry> sorted = issues_;
  const auto rank = [](const Entry& e) { return e.where.from_set() ? 2 : e.where.line > 0 ? 0 : 1; };
  std::stable_sort(sorted.begin(), sorted.end(), [&](const Entry& a, const Entry& b) {
    if (rank(a) != rank(b)) return rank(a) < rank(b);
    if (a.where.line != b.where.line) return a.where.line < b.where.line;
    return a.where.column < b.where.column;
  });
  std::vector<CaseIssue> out;
  for (const Entry& e : sorted) out.push_back(e.issue);
  throw CaseError(std::move(out));
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> d((n + 1) * (m + 1));
  const auto at = [&](std::size_t i, std::size_t j) -> std::size_t& { return d[i * (m + 1) + j]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (std::size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
    }
  return at(n, m);
}

std::string_view closest(std::string_view word, const std::vector<std::string_view>& valid) {
  const std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  std::string_view best;
  std::size_t best_d = limit + 1;
  for (std::string_view v : valid)
    if (const std::size_t dist = edit_distance(word, v); dist < best_d) best = v, best_d = dist;
  return best;
}

std::string join(const std::vector<std::string_view>& words) {
  std::string s;
  for (std::string_view w : words) s += (s.empty() ? "" : ", ") + std::string(w);
  return s;
}

std::string format_number(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string format_vec(const Vec3& v, int dim) {
  std::string s = "[";
  for (int a = 0; a < dim; ++a) s += (a ? ", " : "") + format_number(v[static_cast<std::size_t>(a)]);
  return s + "]";
}

namespace {

constexpr const char* axis_names[] = {"x", "y", "z"};

/// Value checks that stay silent on a key that already has an issue (no cascades).
struct Checker {
  Case& c;
  Diagnostics& d;
  int dim;  // 0 when the dimension is bad: geometry is not checked

  bool in(const std::string& key, double x, double lo, double hi, bool lo_open, bool hi_open) {
    if (d.bad(key) || ((lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi))) return true;
    if (std::isinf(hi)) d.error(key, format_number(x) + " must be " + (lo_open ? "> " : ">= ") + format_number(lo));
    else d.error(key, format_number(x) + " is outside " + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]"));
    return false;
  }
  bool positive(const std::string& key, double x) { return in(key, x, 0.0, INFINITY, true, false); }
  bool non_negative(const std::string& key, double x) { return in(key, x, 0.0, INFINITY, false, false); }

  std::string box_text(const Vec3& lo, const Vec3& hi) const { return format_vec(lo, dim) + ".." + format_vec(hi, dim); }
  /// min < max on every axis; reported at `key`.max.
  bool ordered(const std::string& key, const Vec3& lo, const Vec3& hi) {
    if (dim == 0 || d.bad(key + ".min") || d.bad(key + ".max")) return false;
    std::string axes;
    for (int a = 0; a < dim; ++a)
      if (!(lo[std::size_t(a)] < hi[std::size_t(a)])) axes += (axes.empty() ? "" : ", ") + std::string(axis_names[a]);
    if (axes.empty()) return true;
    d.error(key + ".max", format_vec(hi, dim) + " must exceed " + key + ".min " + format_vec(lo, dim) + " on every axis (not on " + axes + ")");
    return false;
  }
  bool inside(const Vec3& p, const Vec3& lo, const Vec3& hi) const {
    for (std::size_t a = 0; a < std::size_t(dim); ++a)
      if (p[a] < lo[a] || p[a] > hi[a]) return false;
    return true;
  }
};

void check_fluid(Checker& k) {
  Fluid& f = k.c.fluid;
  k.positive("fluid.rest_density", f.rest_density);
  if (!k.d.bad("fluid.viscosity")) {
    const double v = f.viscosity.value;
    if (f.viscosity.model == ViscosityModel::none && v != 0.0)
      k.d.error("fluid.viscosity.value", format_number(v) + " has no effect with fluid.viscosity.model = \"none\"; valid models: laplacian, xsph");
    else if (f.viscosity.model == ViscosityModel::laplacian) k.positive("fluid.viscosity.value", v);
    else if (f.viscosity.model == ViscosityModel::xsph) k.in("fluid.viscosity.value", v, 0.0, 1.0, true, false);
  }
  if (!k.d.bad("fluid.surface_tension")) {
    const double g = f.surface_tension.coefficient;
    if (f.surface_tension.model == SurfaceTensionModel::none && g != 0.0)
      k.d.error("fluid.surface_tension.coefficient", format_number(g) + " has no effect with fluid.surface_tension.model = \"none\"; valid models: akinci");
    else if (f.surface_tension.model == SurfaceTensionModel::akinci) k.positive("fluid.surface_tension.coefficient", g);
  }
}

void check_particles_and_domain(Checker& k, bool& domain_ok) {
  Case& c = k.c;
  k.positive("particles.spacing", c.particles.spacing);
  if (c.particles.h_over_dx == 0.0) c.particles.h_over_dx = default_h_over_dx(c.particles.kernel);
  else k.in("particles.h_over_dx", c.particles.h_over_dx, 0.5, 4.0, false, false);
  domain_ok = k.ordered("domain", c.domain.min, c.domain.max);
  const double dx = c.particles.spacing;
  if (!domain_ok || k.d.bad("particles.spacing") || !(dx > 0)) return;
  for (int a = 0; a < k.dim; ++a) {
    const auto i = std::size_t(a);
    const double extent = c.domain.max[i] - c.domain.min[i];
    if (dx > extent) {
      k.d.error("particles.spacing", format_number(dx) + " exceeds the domain extent along " + axis_names[a] + " (" + format_number(extent) + ")");
    } else if (c.domain.periodic[i] && !k.d.bad("domain.periodic")) {
      const double n = extent / dx;
      if (std::abs(n - std::round(n)) > 1e-6 * n)
        k.d.error("domain.periodic", std::string("the periodic extent along ") + axis_names[a] + " (" + format_number(extent) +
                                         ") is not a multiple of particles.spacing (" + format_number(dx) + "): " + format_number(n) + " spacings");
    }
  }
}

void check_walls(Checker& k, bool domain_ok) {
  Case& c = k.c;
  const int layers = static_cast<int>(std::ceil(2.0 * c.particles.h_over_dx - 1e-9));  // support / dx
  for (std::size_t j = 0; j < c.walls.size(); ++j) {
    Wall& w = c.walls[j];
    const std::string key = "wall[" + std::to_string(j) + "]";
    k.in(key + ".layers", w.layers, 0, 10, false, false);  // 0: auto
    if (w.layers == 0) w.layers = layers;
    if (k.d.bad_here(key) || k.d.bad(key + ".kind") || k.dim == 0) continue;
    if (w.kind == WallKind::plane) {
      if (!k.d.bad(key + ".normal")) {
        bool zero = true;
        for (int a = 0; a < k.dim; ++a) zero = zero && w.normal[std::size_t(a)] == 0.0;
        if (zero) k.d.error(key + ".normal", "must not be zero");
        for (int a = 0; a < k.dim; ++a)
          if (c.domain.periodic[std::size_t(a)] && w.normal[std::size_t(a)] != 0.0 && !k.d.bad("domain.periodic"))
            k.d.error(key + ".normal", std::string("has a component along the periodic axis ") + axis_names[a]);
      }
      if (domain_ok && !k.d.bad(key + ".point") && !k.inside(w.point, c.domain.min, c.domain.max))
        k.d.error(key + ".point", format_vec(w.point, k.dim) + " is outside the domain " + k.box_text(c.domain.min, c.domain.max));
      continue;
    }
    if (!k.ordered(key, w.min, w.max)) continue;
    if (domain_ok) {
      if (!k.inside(w.min, c.domain.min, c.domain.max))
        k.d.error(key + ".min", format_vec(w.min, k.dim) + " is outside the domain " + k.box_text(c.domain.min, c.domain.max));
      if (!k.inside(w.max, c.domain.min, c.domain.max))
        k.d.error(key + ".max", format_vec(w.max, k.dim) + " is outside the domain " + k.box_text(c.domain.min, c.domain.max));
    }
    if (w.kind == WallKind::tank)
      for (int a = 0; a < k.dim; ++a)
        if (c.domain.periodic[std::size_t(a)] && !k.d.bad("domain.periodic"))
          k.d.error(key, std::string("a tank closes the periodic axis ") + axis_names[a] + " (use plane walls)");
  }
}

/// Distance-free overlap tests on axis-aligned bounding boxes and spheres (open sets).
bool boxes_overlap(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1, int dim) {
  for (std::size_t a = 0; a < std::size_t(dim); ++a)
    if (!(a0[a] < b1[a] && b0[a] < a1[a])) return false;
  return true;
}
bool sphere_box_overlap(const Vec3& c, double r, const Vec3& b0, const Vec3& b1, int dim) {
  double d2 = 0.0;
  for (std::size_t a = 0; a < std::size_t(dim); ++a) {
    const double q = std::clamp(c[a], b0[a], b1[a]) - c[a];
    d2 += q * q;
  }
  return d2 < r * r;
}

void check_blocks(Checker& k, bool domain_ok) {
  Case& c = k.c;
  if (c.blocks.empty() && !k.d.bad("block")) k.d.error(Where{k.d.file(), 0, 0}, "block", "at least one fluid block is required ([[block]])");
  const double dx = c.particles.spacing;
  const bool dx_ok = !k.d.bad("particles.spacing") && dx > 0;
  for (std::size_t i = 0; i < c.blocks.size(); ++i) {
    FluidBlock& b = c.blocks[i];
    const std::string key = "block[" + std::to_string(i) + "]";
    if (b.initial_velocity == VelocityField::taylor_green) {
      if (k.dim == 3) k.d.error(key + ".initial_velocity", "taylor_green is 2D only");
      if (b.taylor_green.amplitude == 0.0 && !k.d.bad(key + ".taylor_green.amplitude"))
        k.d.error(key + ".taylor_green.amplitude", "must not be zero");
      k.positive(key + ".taylor_green.length", b.taylor_green.length);
    }
    if (k.d.bad_here(key) || k.d.bad(key + ".shape") || k.dim == 0) continue;
    Vec3 lo = b.min, hi = b.max;  // bounding box
    if (b.shape == BlockShape::box) {
      if (!k.ordered(key, b.min, b.max)) continue;
      for (int a = 0; a < k.dim && dx_ok; ++a)
        if (b.max[std::size_t(a)] - b.min[std::size_t(a)] < dx)
          k.d.error(key, std::string("is thinner than particles.spacing along ") + axis_names[a] + ": it holds no particle");
      if (domain_ok && !k.inside(b.min, c.domain.min, c.domain.max))
        k.d.error(key + ".min", format_vec(b.min, k.dim) + " is outside the domain " + k.box_text(c.domain.min, c.domain.max));
      if (domain_ok && !k.inside(b.max, c.domain.min, c.domain.max))
        k.d.error(key + ".max", format_vec(b.max, k.dim) + " is outside the domain " + k.box_text(c.domain.min, c.domain.max));
    } else {
      if (k.d.bad(key + ".center") || k.d.bad(key + ".radius") || !k.positive(key + ".radius", b.radius)) continue;
      if (dx_ok && b.radius < dx / 2) k.d.error(key + ".radius", format_number(b.radius) + " is below half the particle spacing: it holds no particle");
      for (std::size_t a = 0; a < 3; ++a) lo[a] = b.center[a] - b.radius, hi[a] = b.center[a] + b.radius;
      if (domain_ok && !(k.inside(lo, c.domain.min, c.domain.max) && k.inside(hi, c.domain.min, c.domain.max)))
        k.d.error(key, "the " + std::string(k.dim == 2 ? "circle" : "sphere") + " (center " + format_vec(b.center, k.dim) + ", radius " +
                           format_number(b.radius) + ") is not inside the domain " + k.box_text(c.domain.min, c.domain.max));
    }
    bool has_tank = false, in_tank = false;
    for (std::size_t j = 0; j < c.walls.size(); ++j) {
      const Wall& w = c.walls[j];
      const std::string wk = "wall[" + std::to_string(j) + "]";
      if (w.kind == WallKind::plane || k.d.bad_here(wk) || k.d.bad(wk + ".kind") || k.d.bad(wk + ".min") || k.d.bad(wk + ".max")) continue;
      if (w.kind == WallKind::tank) {
        Vec3 top = w.max;
        if (w.open_top) top[1] = INFINITY;
        has_tank = true;
        in_tank = in_tank || (k.inside(lo, w.min, top) && k.inside(hi, w.min, top));
      } else if (b.shape == BlockShape::box ? boxes_overlap(b.min, b.max, w.min, w.max, k.dim)
                                             : sphere_box_overlap(b.center, b.radius, w.min, w.max, k.dim)) {
        k.d.error(key, "overlaps the solid box wall[" + std::to_string(j) + "] " + k.box_text(w.min, w.max));
      }
    }
    if (has_tank && !in_tank) k.d.error(key, "is not inside the tank: bounding box " + k.box_text(lo, hi));
  }
}

void check_solver_and_time(Checker& k) {
  Case& c = k.c;
  Solver& s = c.solver;
  k.in("solver.omega", s.omega, 0.0, 1.0, true, false);
  k.in("solver.tolerance", s.tolerance, 0.0, 0.1, true, false);
  k.in("solver.divergence_tolerance", s.divergence_tolerance, 0.0, 0.1, true, false);
  k.in("solver.max_iterations", s.max_iterations, 2, INFINITY, false, false);
  k.in("solver.min_iterations", s.min_iterations, 1, INFINITY, false, false);
  if (!k.d.bad("solver.min_iterations") && !k.d.bad("solver.max_iterations") && s.min_iterations > s.max_iterations)
    k.d.error("solver.min_iterations", std::to_string(s.min_iterations) + " exceeds solver.max_iterations (" + std::to_string(s.max_iterations) + ")");
  k.in("solver.alpha", s.alpha, 0.0, 1.0, false, false);
  k.in("solver.warm_start", s.warm_start, 0.0, 1.0, false, false);
  k.in("solver.boundary_pressure_gamma", s.boundary_pressure_gamma, 0.0, 2.0, false, false);
  // Method-specific keys: an error in the file, ignored when the method comes from --set.
  const bool method_from_set = k.d.was_given("solver.method") && k.d.where("solver.method").from_set();
  const auto specific = [&](const char* key, Method owner, double& value, double fallback) {
    if (s.method != owner && k.d.was_given(key) && !k.d.bad("solver.method")) {
      if (!method_from_set || k.d.where(key).from_set())
        k.d.error(key, "is used by method " + std::string(to_string(owner)) + " only (solver.method is \"" + std::string(to_string(s.method)) + "\")");
    }
    if (s.method != owner || !k.d.was_given(key)) value = fallback;
  };
  specific("solver.alpha", Method::iisph_ric, s.alpha, s.method == Method::iisph_ric ? s.alpha : Solver{}.alpha);
  specific("solver.divergence_tolerance", Method::dfsph, s.divergence_tolerance, s.tolerance);

  Time& t = c.time;
  k.positive("time.end", t.end);
  k.in("time.cfl", t.cfl, 0.0, 1.0, true, false);
  const bool bounds_ok = k.positive("time.dt_min", t.dt_min) & k.positive("time.dt_max", t.dt_max);
  if (bounds_ok && !k.d.bad("time.dt_min") && !k.d.bad("time.dt_max") && t.dt_min > t.dt_max)
    k.d.error("time.dt_min", format_number(t.dt_min) + " exceeds time.dt_max (" + format_number(t.dt_max) + ")");
  if (t.dt_fixed && k.positive("time.dt_fixed", *t.dt_fixed) && !k.d.bad("time.end") && t.end > 0 && *t.dt_fixed > t.end)
    k.d.error("time.dt_fixed", format_number(*t.dt_fixed) + " exceeds time.end (" + format_number(t.end) + ")");
}

void check_output_and_probes(Checker& k, bool domain_ok) {
  Case& c = k.c;
  Output& o = c.output;
  if (k.d.was_given("output.every")) k.positive("output.every", o.every);
  else if (!k.d.bad("time.end") && c.time.end > 0) o.every = c.time.end / 50;
  if (o.formats.empty() && !k.d.bad("output.formats"))
    k.d.error("output.formats", "must name at least one format; valid: " + join({output_format_names.begin(), output_format_names.end()}));
  for (std::size_t i = 0; i < o.formats.size(); ++i)
    if (std::count(o.formats.begin(), o.formats.begin() + long(i), o.formats[i]) != 0)
      k.d.error("output.formats", "\"" + std::string(to_string(o.formats[i])) + "\" is listed twice");
  const std::vector<std::string_view> fields(extra_output_fields.begin(), extra_output_fields.end());
  for (std::size_t i = 0; i < o.fields.size(); ++i) {
    const std::string key = "output.fields[" + std::to_string(i) + "]";
    if (k.d.bad(key)) continue;
    const std::string& f = o.fields[i];
    if (std::find(fields.begin(), fields.end(), f) == fields.end()) {
      const std::string_view s = closest(f, fields);
      k.d.error(key, "unknown field \"" + f + "\"" + (s.empty() ? "" : " (did you mean \"" + std::string(s) + "\"?)") + "; valid: " + join(fields));
    } else if (std::count(o.fields.begin(), o.fields.begin() + long(i), f) != 0) {
      k.d.error(key, "\"" + f + "\" is listed twice");
    }
  }

  k.non_negative("probes.every", c.probe_every);
  double floor = c.domain.min[1];
  for (const Wall& w : c.walls)
    if (w.kind == WallKind::tank) {
      floor = w.min[1];
      break;
    }
  std::set<std::string> names;
  for (std::size_t j = 0; j < c.probes.size(); ++j) {
    Probe& p = c.probes[j];
    const std::string key = "probe[" + std::to_string(j) + "]";
    if (p.kind == ProbeKind::surge_front && !k.d.was_given(key + ".floor")) p.floor = floor;
    if (!k.d.bad(key + ".name")) {
      const bool plain = !p.name.empty() && std::all_of(p.name.begin(), p.name.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
      });
      if (!plain) k.d.error(key + ".name", "\"" + p.name + "\" is not a plain name (letters, digits, _ - .)");
      else if (!names.insert(p.name).second) k.d.error(key + ".name", "\"" + p.name + "\" names another probe too; names are unique");
    }
    if (k.d.bad_here(key) || k.d.bad(key + ".kind") || k.dim == 0 || !domain_ok) continue;
    const Vec3& lo = c.domain.min;
    const Vec3& hi = c.domain.max;
    const auto within = [&](const char* field, double x, std::size_t a) {
      if (!k.d.bad(key + "." + field) && (x < lo[a] || x > hi[a]))
        k.d.error(key + "." + field, format_number(x) + " is outside the domain along " + axis_names[a] + " [" + format_number(lo[a]) + ", " + format_number(hi[a]) + "]");
    };
    switch (p.kind) {
      case ProbeKind::pressure:
      case ProbeKind::velocity:
        if (!k.d.bad(key + ".point") && !k.inside(p.point, lo, hi)) k.d.error(key + ".point", format_vec(p.point, k.dim) + " is outside the domain " + k.box_text(lo, hi));
        break;
      case ProbeKind::water_height:
        within("x", p.x, 0);
        if (k.dim == 3) within("z", p.z, 2);
        break;
      case ProbeKind::surge_front: within("floor", p.floor, 1); break;
    }
  }
}

}  // namespace

void check_and_resolve(Case& c, Diagnostics& d) {
  Checker k{c, d, d.bad("dimension") ? 0 : c.dimension};
  k.non_negative("gravity_ramp_time", c.gravity_ramp_time);
  bool domain_ok = false;
  check_fluid(k);
  check_particles_and_domain(k, domain_ok);
  check_walls(k, domain_ok);
  check_blocks(k, domain_ok);
  check_solver_and_time(k);
  check_output_and_probes(k, domain_ok);
}

}  // namespace detail
}  // namespace unisph::io
