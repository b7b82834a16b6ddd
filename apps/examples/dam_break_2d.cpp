// A 2D dam break with the unisph library (no case file): a water column 1 m wide and 2 m high
// at the left wall of a 4 m x 3 m tank collapses under gravity. Prints the run summary.
//   dam_break_2d [iisph|dfsph|iisph-ric] [spacing] [end time]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "unisph/instantiations.hpp"

int main(int argc, char** argv) {
  using namespace unisph;
  using V = Vec<2, double>;
  const std::string method = argc > 1 ? argv[1] : "dfsph";
  const double dx = argc > 2 ? std::atof(argv[2]) : 0.02;
  const double end = argc > 3 ? std::atof(argv[3]) : 1.0;

  Domain<2, double> domain{V(0, 0), V(4, 6), {false, false}};
  auto scene = Scene<2, double>::for_kernel<CubicSpline<2, double>>(domain, dx, 0, 1000.0);
  scene.add_fluid(sample_box<2, double>(V(0, 0), V(1, 2), dx));
  scene.add_boundary(sample_tank<2, double>(V(0, 0), V(4, 3), dx, 2, /*open_top=*/true));

  SolverConfig cfg;
  cfg.solves = formulation(method == "iisph" ? Method::iisph : method == "iisph-ric" ? Method::iisph_ric : Method::dfsph, 0.05);
  cfg.tolerance = 1e-3;
  cfg.viscosity = ViscosityModel::laplacian;
  cfg.viscosity_value = 1e-6;
  IncompressibleSolver<2, double, CubicSpline<2, double>> solver(
      std::move(scene), cfg, [](LogLevel l, std::string_view m) { std::fprintf(stderr, "%s: %.*s\n", to_string(l), int(m.size()), m.data()); });
  while (solver.time() < end) solver.step();

  const RunSummary s = solver.summary();
  std::printf("%s: %lld fluid + %lld wall particles, %lld steps to t = %.3f s in %.2f s wall (%.1f s per simulated s)\n",
              method.c_str(), (long long)s.fluid_particles, (long long)s.boundary_particles, (long long)s.steps, s.sim_time,
              s.wall_time, s.wall_time / s.sim_time);
  for (const auto& sv : s.solves)
    std::printf("  %-10s mean %.2f iterations, max %d, not converged %lld\n", sv.name.c_str(), sv.mean_iterations,
                sv.max_iterations, (long long)sv.not_converged);
  std::printf("  mean density error %.4f %%, max %.4f %%\n", 100 * s.mean_density_error, 100 * s.max_density_error);
  return 0;
}
