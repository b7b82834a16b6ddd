/// Case loader: one test per class of bad input, overrides, resolution, round trip, and every
/// case file in cases/.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "case_loader_support.hpp"
#include "check.hpp"
#include "unisph/io/case_loader.hpp"
#include "unisph/kernel/cubic_spline.hpp"
#include "unisph/kernel/wendland_c2.hpp"
#include "unisph/solver/config.hpp"

using namespace unisph::io;
using namespace case_test;

TEST_CASE("base case loads") {
  const auto issues = issues_of(base);
  CHECK_MSG(issues.empty(), dump(issues));
}

TEST_CASE("syntax error names file and line") {
  const auto issues = issues_of("dimension = 2\n[solver]\nomega = \n");
  CHECK_MSG(issues.size() == 1, dump(issues));
  if (issues.size() != 1) return;
  CHECK(issues[0].file == "t.toml");
  CHECK(issues[0].line == 3);
  const std::string text = format_issue(issues[0]);
  CHECK_MSG(text.rfind("t.toml:3: syntax error", 0) == 0, text);
  CHECK_MSG(text.find('^') != std::string::npos, text);  // toml11's caret under the line
}

TEST_CASE("wrong type") {
  const auto issues = issues_of(base + "[fluid]\nrest_density = \"abc\"\n");
  CHECK_MSG(issues.size() == 1, dump(issues));
  CHECK_MSG(has_issue(issues, "fluid.rest_density", "expected a number, got string \"abc\""), dump(issues));
  CHECK(!issues.empty() && issues[0].line == 17);
  CHECK(has_issue(issues_of(base + "[solver]\nmax_iterations = 10.5\n"), "solver.max_iterations",
                  "expected an integer"));
  CHECK(has_issue(issues_of(base + "[output]\ncompress = 1\n"), "output.compress", "expected a boolean"));
}

TEST_CASE("unknown key with suggestion") {
  const auto issues = issues_of(base + "[output]\nevry = 0.1\n");
  CHECK_MSG(issues.size() == 1, dump(issues));
  CHECK_MSG(error_text(base + "[output]\nevry = 0.1\n") ==
                "t.toml:17: output.evry: unknown key (did you mean \"every\"?)",
            dump(issues));
  CHECK(has_issue(issues_of(base + "[solver]\nomgea = 0.5\n"), "solver.omgea", "did you mean \"omega\""));
  CHECK(has_issue(issues_of(base + "[solver]\nzzzzzz = 0.5\n"), "solver.zzzzzz", "unknown key; valid: method, omega"));
  CHECK(has_issue(issues_of("solvr = 1\n" + base), "solvr", "did you mean \"solver\""));
  CHECK(has_issue(issues_of(base + "[time.x]\n"), "time.x", "unknown key"));
  // A key of another kind is named as such.
  CHECK(has_issue(issues_of(base + "[[wall]]\nkind = \"plane\"\npoint = [0.0, 0.0]\n"
                                   "normal = [0.0, 1.0]\nopen_top = true\n"),
                  "wall[1].open_top", "not used by a \"plane\" wall"));
}

TEST_CASE("unknown enum value lists the valid ones") {
  CHECK(error_text(base + "[solver]\nmethod = \"dfsp\"\n") ==
        "t.toml:17: solver.method: unknown value \"dfsp\"; valid: iisph, dfsph, iisph-ric");
  CHECK(has_issue(issues_of(R"(dimension = 2
[particles]
spacing = 0.1
kernel = "gauss"
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
[[block]]
min = [0.0, 0.0]
max = [1.0, 1.0]
[time]
end = 1.0
)"),
                  "particles.kernel", "valid: cubic_spline, wendland_c2"));
}

TEST_CASE("out of range values") {
  CHECK(error_text(base + "[solver]\nomega = 1.4\n") == "t.toml:17: solver.omega: 1.4 is outside (0, 1]");
  CHECK(has_issue(issues_of(base + "[solver]\ntolerance = 0\n"), "solver.tolerance", "outside (0, 0.1]"));
  CHECK(has_issue(issues_of(base + "[solver]\nmax_iterations = 1\n"), "solver.max_iterations", "1 is outside [2, 100000]"));
  CHECK(has_issue(issues_of(base, {"time.end=-1"}), "time.end", "must be > 0"));
  const auto bounds = issues_of(base, {"time.dt_min=0.01", "time.dt_max=0.001"});
  CHECK_MSG(has_issue(bounds, "time.dt_min", "exceeds time.dt_max"), dump(bounds));
  CHECK(has_issue(issues_of(base, {"time.cfl=inf"}), "time.cfl", "finite"));
  CHECK(has_issue(issues_of(base, {"fluid.viscosity.value=nan"}), "fluid.viscosity.value", "finite"));
  CHECK(has_issue(issues_of(base, {"gravity=[0, -9.81, 0]"}), "gravity", "expected 2 numbers (dimension = 2), got 3"));
  CHECK(has_issue(issues_of(base, {"domain.max=[0, 1]"}), "domain.max", "must exceed domain.min"));
  CHECK(has_issue(issues_of(base, {"fluid.viscosity.value=0.01"}), "fluid.viscosity.value", "no effect"));
  CHECK(has_issue(issues_of(base, {"fluid.viscosity.model=laplacian"}), "fluid.viscosity.value", "must be > 0"));
  CHECK(has_issue(issues_of(base, {"domain.periodic=[true, false]", "wall=[]", "domain.max=[2.05, 1.0]"}),
                  "domain.periodic", "not a multiple of particles.spacing"));
  CHECK(has_issue(issues_of(base + "[[probe]]\nkind = \"pressure\"\nname = \"a\"\npoint = [1.0, 0.5]\n"
                                   "[[probe]]\nkind = \"velocity\"\nname = \"a\"\npoint = [1.0, 0.5]\n"),
                  "probe[1].name", "unique"));
}

TEST_CASE("fluid block outside the domain names the block and its line") {
  const auto issues = issues_of(base, {"block.0.max=[2.5, 0.8]"});
  CHECK_MSG(has_issue(issues, "block[0].max", "outside the domain"), dump(issues));
  const auto in_file = issues_of(base + "[[block]]\nshape = \"circle\"\ncenter = [1.9, 0.5]\nradius = 0.2\n");
  CHECK_MSG(has_issue(in_file, "block[1]", "not inside the domain"), dump(in_file));
  CHECK(!in_file.empty() && in_file[0].line == 16);
  CHECK_MSG(format_issue(in_file.at(0)).rfind("t.toml:16: block[1]: ", 0) == 0, dump(in_file));
  // Inside the domain but not inside the tank, and overlapping a solid box.
  const auto tank = issues_of(base, {"domain.max=[3.0, 1.0]", "block.0.max=[2.5, 0.8]"});
  CHECK_MSG(has_issue(tank, "block[0]", "not inside the tank"), dump(tank));
  const auto obstacle = issues_of(base + "[[wall]]\nkind = \"box\"\nmin = [0.4, 0.0]\nmax = [0.6, 0.2]\n");
  CHECK_MSG(has_issue(obstacle, "block[0]", "overlaps the solid box wall[1]"), dump(obstacle));
  CHECK(has_issue(issues_of(base, {"block=[]"}), "block", "at least one fluid block"));
}

TEST_CASE("missing file is a CaseError") {
  const std::filesystem::path missing = source_dir() / "cases" / "no_such_case.toml";
  CHECK_THROWS(load_case(missing), CaseError);
  try {
    (void)load_case(missing);
  } catch (const CaseError& e) {
    CHECK(e.issues().size() == 1);
    CHECK(e.issues()[0].file == missing.string());
    CHECK(e.issues()[0].line == 0);
    CHECK_MSG(std::string(e.what()).find("not found") != std::string::npos, e.what());
  }
  CHECK_THROWS(load_case(source_dir() / "cases"), CaseError);  // a directory
}

TEST_CASE("a table override merges into the file's table") {
  // Issue 17, item 14: --set 'fluid={rest_density=998.0}' replaced [fluid] and dropped its
  // viscosity. Now the keys it names change and the others stay.
  const std::string text = base + "[fluid]\nrest_density = 1000.0\nviscosity = { model = \"laplacian\", value = 0.01 }\n";
  const Case c = load_case_from_string(text, "t.toml", {"fluid={rest_density=998.0}"});
  CHECK_NEAR(c.fluid.rest_density, 998.0, 0.0);
  CHECK_NEAR(c.fluid.viscosity.value, 0.01, 0.0);
  // Nested: the viscosity's value changes, its model stays.
  const Case n = load_case_from_string(text, "t.toml", {"fluid={viscosity={value=0.02}}"});
  CHECK_NEAR(n.fluid.viscosity.value, 0.02, 0.0);
  CHECK(n.fluid.viscosity.model == c.fluid.viscosity.model);
  CHECK_NEAR(n.fluid.rest_density, 1000.0, 0.0);
  // An entry of an array of tables: block[0]={velocity=[1, 0]} keeps the block's extent.
  const Case b = load_case_from_string(text, "t.toml", {"block[0]={velocity=[1.0, 0.0]}"});
  CHECK_NEAR(b.blocks[0].max[1], 0.8, 0.0);
  CHECK_NEAR(b.blocks[0].velocity[0], 1.0, 0.0);
}

TEST_CASE("several errors at once, in line order, counted") {
  const std::string text = base + R"([solver]
method = "dfsp"
omega = 1.4
[output]
evry = 0.1
)";
  try {
    (void)load_case_from_string(text, "cases/dam_break_2d.toml");
    CHECK_MSG(false, "no CaseError");
  } catch (const CaseError& e) {
    const std::string expected =
        "cases/dam_break_2d.toml:17: solver.method: unknown value \"dfsp\"; valid: iisph, dfsph, iisph-ric\n"
        "cases/dam_break_2d.toml:18: solver.omega: 1.4 is outside (0, 1]\n"
        "cases/dam_break_2d.toml:20: output.evry: unknown key (did you mean \"every\"?)";
    CHECK_MSG(e.what() == expected, e.what());
    CHECK(e.issues().size() == 3);
    CHECK(e.count_text() == "3 errors in case file");
  }
  // Problems in different sections, plus a missing required key (line-less, after the rest).
  const auto many = issues_of("dimension = 2\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n[time]\nend = 0\n"
                              "[[block]]\nmin = [0.0, 0.0]\nmax = [1.0, \"x\"]\n[solver]\nalpha = 2\n");
  CHECK_MSG(many.size() == 5, dump(many));  // end, max[1], alpha range, alpha method, spacing
  CHECK(has_issue(many, "particles.spacing", "required key is missing"));
  CHECK(has_issue(many, "block[0].max[1]", "expected a number"));
  CHECK(has_issue(many, "solver.alpha", "iisph-ric only"));
  CHECK(!many.empty() && many.back().key == "particles.spacing" && many.back().line == 0);
  CHECK(CaseError({CaseIssue{"f", 1, "k", "m"}}).count_text() == "1 error in case file");
}

TEST_CASE("overrides replace values") {
  const Case c = load_case_from_string(base, "t.toml",
                                       {"solver.method=dfsph", "time.end=0.5", "fluid.viscosity.model=laplacian",
                                        "fluid.viscosity.value=1e-3", "block.0.velocity=[1, 0]",
                                        "wall[0].velocity=[0.5, 0]", "output.formats=[\"vtk\", \"hdf5\"]",
                                        "particles.kernel = wendland_c2", "description=\"a b\""});
  CHECK(c.solver.method == Method::dfsph);
  CHECK(c.time.end == 0.5);
  CHECK(c.fluid.viscosity.model == ViscosityModel::laplacian);
  CHECK(c.fluid.viscosity.value == 1e-3);
  CHECK(c.blocks.at(0).velocity[0] == 1.0 && c.blocks.at(0).velocity[1] == 0.0);
  CHECK(c.walls.at(0).velocity[0] == 0.5);
  CHECK(c.output.formats.size() == 2 && c.output.formats[1] == OutputFormat::hdf5);
  CHECK(c.particles.kernel == KernelType::wendland_c2);
  CHECK(c.description == "a b");
  CHECK_NEAR(c.output.every, 0.5 / 50, 1e-15);  // resolved from the overridden end
  const Case p = load_case_from_string(base, "t.toml", {"domain.periodic=[true,false]", "wall=[]"});
  CHECK(p.domain.periodic[0] && !p.domain.periodic[1]);
  // Later overrides win.
  CHECK(load_case_from_string(base, "t.toml", {"time.end=2", "time.end=3"}).time.end == 3.0);
}

TEST_CASE("override of an unknown or bad key") {
  const auto issues = issues_of(base, {"solver.omgea=0.3"});
  CHECK_MSG(issues.size() == 1, dump(issues));
  if (issues.size() != 1) return;
  CHECK(issues[0].file == "--set" && issues[0].line == 0);
  CHECK(format_issue(issues[0]) == "--set solver.omgea: unknown key (did you mean \"omega\"?)");
  CHECK(error_text(base, {"solver.omega=1.5"}) == "--set solver.omega: 1.5 is outside (0, 1]");
  CHECK(has_issue(issues_of(base, {"block.3.velocity=[1, 0]"}), "block[3].velocity", "past the end"));
  CHECK(has_issue(issues_of(base, {"probe[0].name=x"}), "probe[0].name", "no probe entries"));
  CHECK(has_issue(issues_of(base, {"solver.omega"}), "solver.omega", "expected key=value"));
  CHECK(has_issue(issues_of(base, {"solver.omega=[1,"}), "solver.omega", "cannot read"));
  CHECK(has_issue(issues_of(base, {"time.end.x=1"}), "time.end.x", "time.end is not a table"));
  CHECK(has_issue(issues_of(base, {"solver..omega=1"}), "solver..omega", "not a key"));
  // File issues come first, override issues after them.
  const auto both = issues_of(base + "[solver]\nomega = 2.0\n", {"time.cfl=2"});
  CHECK_MSG(both.size() == 2 && both[0].file == "t.toml" && both[1].file == "--set", dump(both));
}

TEST_CASE("method-specific keys") {
  CHECK(has_issue(issues_of(base + "[solver]\nalpha = 0.1\n"), "solver.alpha", "iisph-ric only"));
  CHECK(has_issue(issues_of(base + "[solver]\ndivergence_tolerance = 1e-4\n"), "solver.divergence_tolerance",
                  "dfsph only"));
  const std::string ric = base + "[solver]\nmethod = \"iisph-ric\"\nalpha = 0.1\n";
  CHECK(load_case_from_string(ric, "t.toml").solver.alpha == 0.1);
  // A study switches the method from the command line: the alpha is ignored, not an error.
  const Case switched = load_case_from_string(ric, "t.toml", {"solver.method=dfsph"});
  CHECK(switched.solver.method == Method::dfsph);
  CHECK(switched.solver.alpha == Solver{}.alpha);
  CHECK(load_case_from_string(to_toml(switched), "r.toml") == switched);
  // ... but an alpha given on the command line for another method is still an error.
  CHECK(has_issue(issues_of(base, {"solver.alpha=0.2"}), "solver.alpha", "iisph-ric only"));
}

TEST_CASE("defaults are resolved") {
  const Case c = load_case_from_string(base, "t.toml");
  CHECK(c.particles.h_over_dx == 1.0);
  CHECK((c.particles.h_over_dx == unisph::CubicSpline<2, double>::default_h_over_dx));
  CHECK(c.walls.at(0).layers == 2);  // support 2h = 2 dx
  CHECK(c.solver.divergence_tolerance == c.solver.tolerance);
  CHECK_NEAR(c.output.every, 1.0 / 50, 1e-15);
  CHECK(c.gravity[0] == 0.0 && c.gravity[1] == -9.81 && c.gravity[2] == 0.0);
  CHECK(c.scalar == Precision::float64 && c.solver.method == Method::iisph && c.solver.omega == 0.5);
  CHECK(c.output.formats == std::vector<OutputFormat>{OutputFormat::vtk});
  const Case w = load_case_from_string(base, "t.toml", {"particles.kernel=wendland_c2"});
  CHECK(w.particles.h_over_dx == 1.6);
  CHECK((w.particles.h_over_dx == unisph::WendlandC2<2, double>::default_h_over_dx));
  CHECK(w.walls.at(0).layers == 4);  // support 2h = 3.2 dx: ceil gives 4 layers
  const Case e = load_case_from_string(base, "t.toml", {"particles.h_over_dx=1.2", "wall.0.layers=1"});
  CHECK(e.particles.h_over_dx == 1.2 && e.walls.at(0).layers == 1);
  const Case d = load_case_from_string(base, "t.toml", {"solver.method=dfsph", "solver.tolerance=1e-4"});
  CHECK(d.solver.divergence_tolerance == 1e-4);
  const Case f = load_case_from_string(base + "[[probe]]\nkind = \"surge_front\"\nname = \"front\"\n", "t.toml");
  CHECK(f.probes.at(0).floor == 0.0 && f.probes.at(0).axis == 0 && f.probes.at(0).axis_sign == 1);
  // A front running towards -x (the water starts at the +x end), and a word that is not an axis.
  const Case m = load_case_from_string(base + "[[probe]]\nkind = \"surge_front\"\nname = \"front\"\naxis = \"-x\"\n", "t.toml");
  CHECK(m.probes.at(0).axis == 0 && m.probes.at(0).axis_sign == -1);
  CHECK_THROWS(load_case_from_string(base + "[[probe]]\nkind = \"surge_front\"\nname = \"front\"\naxis = \"+y\"\n", "t.toml"),
               CaseError);
}

TEST_CASE("the case uses the solver's enums and defaults") {
  static_assert(std::is_same_v<Method, unisph::Method>);
  static_assert(std::is_same_v<ViscosityModel, unisph::ViscosityModel>);
  static_assert(std::is_same_v<SurfaceTensionModel, unisph::SurfaceTensionModel>);
  const unisph::SolverConfig cfg;
  const Case c;
  CHECK(c.solver.omega == cfg.omega && c.solver.tolerance == cfg.tolerance);
  CHECK(c.solver.divergence_tolerance == cfg.divergence_tolerance);
  CHECK(c.solver.max_iterations == cfg.max_iterations && c.solver.min_iterations == cfg.min_iterations);
  CHECK(c.solver.divergence_min_iterations == cfg.divergence_min_iterations);
  CHECK(c.solver.warm_start == cfg.warm_start && c.solver.clamp_pressure == cfg.clamp_pressure);
  CHECK(c.solver.boundary_pressure_gamma == cfg.boundary_gamma);
  CHECK(c.time.cfl == cfg.cfl && c.time.dt_min == cfg.dt_min && c.time.dt_max == cfg.dt_max);
  CHECK(c.gravity == cfg.gravity && c.gravity_ramp_time == cfg.gravity_ramp_time);
  CHECK(c.fluid.viscosity.model == cfg.viscosity && c.fluid.surface_tension.model == cfg.surface_tension);
  // One alpha: the case's default is the blended constraint's.
  CHECK(c.solver.alpha == unisph::Blended{}.alpha && c.solver.alpha == 0.2);
  // The solver's words are the case file's.
  CHECK(std::string(unisph::to_string(Method::iisph_ric)) == "iisph-ric");
  CHECK(load_case_from_string(base, "t.toml", {"solver.method=iisph-ric"}).solver.method == Method::iisph_ric);
  CHECK(load_case_from_string(base, "t.toml", {"fluid.viscosity.model=xsph", "fluid.viscosity.value=0.5"})
            .fluid.viscosity.model == ViscosityModel::xsph);
}

TEST_CASE("divergence_min_iterations resolves to min_iterations") {
  const Case d = load_case_from_string(base, "t.toml", {"solver.method=dfsph", "solver.min_iterations=3"});
  CHECK(d.solver.divergence_min_iterations == 3);
  const Case i = load_case_from_string(base, "t.toml");
  CHECK(i.solver.divergence_min_iterations == i.solver.min_iterations);
  const Case g = load_case_from_string(base, "t.toml", {"solver.method=dfsph", "solver.divergence_min_iterations=1"});
  CHECK(g.solver.divergence_min_iterations == 1);
  CHECK(error_text(base, {"solver.method=dfsph", "solver.divergence_min_iterations=0"}) ==
        "--set solver.divergence_min_iterations: 0 must be >= 1");
  CHECK(error_text(base, {"solver.method=dfsph", "solver.divergence_min_iterations=200"}) ==
        "--set solver.divergence_min_iterations: 200 exceeds solver.max_iterations (100)");
}

TEST_CASE("wall_gradient fluid needs the extrapolated wall pressure") {
  const Case c = load_case_from_string(base, "t.toml", {"solver.wall_gradient=fluid"});
  CHECK(c.solver.wall_gradient == unisph::WallGradient::fluid);
  CHECK(load_case_from_string(base, "t.toml").solver.wall_gradient == unisph::WallGradient::gravity);
  const std::string e = error_text(base, {"solver.wall_gradient=fluid", "solver.boundary_pressure=mirror"});
  CHECK_MSG(e.find("solver.wall_gradient: \"fluid\" needs solver.boundary_pressure = \"extrapolate\"") != std::string::npos, e);
}

TEST_CASE("the key list comes from the schema") {
  // The unknown-key report lists the table's keys in file order.
  CHECK(has_issue(issues_of(base + "[solver]\nzzzzzz = 1\n"), "solver.zzzzzz",
                  "valid: method, omega, tolerance, divergence_tolerance, max_iterations, min_iterations, "
                  "divergence_min_iterations, divergence_trailing_update, chebyshev, alpha, warm_start, boundary_pressure_gamma, clamp_pressure"));
  const std::string keys = case_keys_toml();
  CHECK_MSG(keys.find("omega = 0.5  # (0, 1]; relaxed Jacobi factor\n") != std::string::npos, keys);
  CHECK_MSG(keys.find("alpha = 0.2  # iisph-ric only; [0, 1]; ") != std::string::npos, keys);
  CHECK_MSG(keys.find("method = \"iisph\"  # one of iisph, dfsph, iisph-ric; ") != std::string::npos, keys);
  CHECK_MSG(keys.find("spacing = 0.0  # required; > 0; ") != std::string::npos, keys);
  CHECK_MSG(keys.find("h_over_dx = 0.0  # 0 or [0.5, 4]; ") != std::string::npos, keys);
  CHECK_MSG(keys.find("# dt_fixed: not set; > 0; ") != std::string::npos, keys);
  CHECK_MSG(keys.find("every = 0.0  # > 0 when given; ") != std::string::npos, keys);
  // Every line names a key with its note, and the listing is TOML: the keys of a valid case
  // parse (its defaults, less the required values, are not a valid case on their own).
  std::istringstream in(keys);
  int lines = 0, keyed = 0;
  for (std::string line; std::getline(in, line); ++lines)
    if (line.find(" = ") != std::string::npos) {
      ++keyed;
      CHECK_MSG(line.find("  # ") != std::string::npos, line);
    }
  CHECK_MSG(keys.find("[[wall]]\nkind = \"tank\"  # required; one of tank, plane, box; ") != std::string::npos, keys);
  CHECK_MSG(keys.find("layers = 0  # [0, 10]; ") != std::string::npos, keys);
  CHECK_MSG(keys.find("taylor_green = { amplitude = 1.0, length = 1.0 }  # ") != std::string::npos, keys);
  CHECK_MSG(keyed == 55 + 9 + 8 + 10, keyed << " keys in\n" << keys);
  const auto issues = issues_of(keys);
  for (const CaseIssue& i : issues)
    CHECK_MSG(i.message.find("unknown key") == std::string::npos && i.message.find("expected") == std::string::npos,
              dump(issues));
  CHECK_MSG(!issues.empty(), "the defaults alone are not a valid case");
}

TEST_CASE("to_toml round-trips") {
  const std::string rich = R"(description = "every feature: \"quoted\" \\ tab	end"
dimension = 3
scalar = "float"
gravity = [0.1, -9.80665, 1e-7]
gravity_ramp_time = 0.3
[fluid]
rest_density = 998.2
viscosity = { model = "xsph", value = 0.05 }
surface_tension = { model = "akinci", coefficient = 0.0728 }
[particles]
spacing = 0.03
h_over_dx = 1.3
kernel = "wendland_c2"
[domain]
min = [-1.0, 0.0, -0.6]
max = [2.0, 1.5, 0.6]
periodic = [false, false, true]
[[block]]
shape = "box"
min = [-1.0, 0.0, -0.6]
max = [0.0, 0.7, 0.6]
velocity = [0.1, 0.0, 0.0]
velocity_gradient = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.5]]
[[block]]
shape = "sphere"
center = [1.5, 1.0, 0.0]
radius = 0.2
[[wall]]
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[wall]]
kind = "box"
min = [0.5, 0.0, -0.1]
max = [0.7, 0.2, 0.1]
velocity = [0.0, 0.0, 0.0]
layers = 4
[[wall]]
kind = "plane"
point = [0.0, 1.5, 0.0]
normal = [0.0, -2.0, 0.0]
velocity = [1.0, 0.0, 0.0]
[solver]
method = "iisph-ric"
omega = 0.3
tolerance = 1e-4
max_iterations = 250
min_iterations = 3
alpha = 0.05
warm_start = 0.0
boundary_pressure_gamma = 2
[time]
end = 0.1
dt_fixed = 1e-4
[output]
every = 0.01
formats = ["hdf5", "vtk"]
fields = ["a_ii", "neighbors"]
compress = true
[probes]
every = 0.001
[[probe]]
kind = "pressure"
name = "p"
point = [1.0, 0.1, 0.0]
[[probe]]
kind = "velocity"
name = "v.1"
point = [1.0, 0.5, 0.0]
[[probe]]
kind = "water_height"
name = "h"
x = 0.5
z = 0.1
[[probe]]
kind = "surge_front"
name = "front-z"
axis = "-z"
floor = 0.1
)";
  const Case c = load_case_from_string(rich, "rich.toml");
  const std::string text = to_toml(c);
  const Case back = load_case_from_string(text, "resolved.toml");
  CHECK_MSG(back == c, text);
  CHECK(to_toml(back) == text);
  CHECK(c.time.dt_fixed && *c.time.dt_fixed == 1e-4);
  CHECK(c.probes.at(3).axis == 2 && c.probes.at(3).axis_sign == -1 && c.walls.at(1).layers == 4 &&
        c.walls.at(0).layers == 3);
  CHECK(c.blocks.at(0).velocity_gradient[2][2] == 0.5 && c.blocks.at(1).shape == BlockShape::sphere);

  const std::string tgv = "dimension = 2\n[particles]\nspacing = 0.1\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n"
                          "periodic = [true, true]\n[time]\nend = 1.0\n[[block]]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n"
                          "initial_velocity = \"taylor_green\"\ntaylor_green = { amplitude = 2.0, length = 0.5 }\n";
  const Case t = load_case_from_string(tgv, "tgv.toml");
  CHECK(t.blocks.at(0).initial_velocity == VelocityField::taylor_green && t.blocks.at(0).taylor_green.length == 0.5);
  CHECK(load_case_from_string(to_toml(t), "r.toml") == t);
  CHECK(has_issue(issues_of(tgv + "velocity = [1.0, 0.0]\n"), "block[0].velocity", "not used with initial_velocity"));
}

TEST_CASE("every case in cases/ loads and round-trips") {
  const std::filesystem::path dir = source_dir() / "cases";
  int n = 0;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    try {
      const Case c = load_case(file);
      CHECK_MSG(load_case_from_string(to_toml(c), "resolved.toml") == c, file.string());
      ++n;
    } catch (const CaseError& e) {
      CHECK_MSG(false, file.string() << ":\n" << e.what());
    }
    // Every full-resolution case has its small CI variant beside it. The stability_* scenes
    // are CI-sized by design (the stability checks and bench/study_stability.py sweep them).
    const std::string stem = file.stem().string();
    const bool study_scene = stem.rfind("stability_", 0) == 0;
    if (!study_scene && (stem.size() < 3 || stem.substr(stem.size() - 3) != "_ci"))
      CHECK_MSG(std::filesystem::exists(dir / (stem + "_ci.toml")), stem << " has no CI variant");
  }
  CHECK_MSG(n >= 6, "only " << n << " cases in " << dir.string());
  for (const char* name : {"dam_break_2d", "dam_break_3d", "hydrostatic_2d"})
    CHECK_MSG(std::filesystem::exists(dir / (std::string(name) + ".toml")), name);
}
