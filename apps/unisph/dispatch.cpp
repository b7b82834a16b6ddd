// The one switch from the runtime (dimension, scalar, kernel) of a case to the solver's
// template instantiations (design.md, principle 3), and the steps.csv rows.
#include "run_loop.hpp"

namespace unisph::cli {

int run_dispatched(const io::Case& c, RunContext& ctx) {
  return c.dimension == 3 ? run_3d(c, ctx) : run_2d(c, ctx);
}

std::vector<std::string> step_columns(const std::vector<std::string>& names) {
  std::vector<std::string> cols{"step", "t", "dt"};
  for (const auto& n : names) {
    // "solve_" keeps the density solve's "solve_density_error" apart from the state's
    // "density_error" column.
    cols.push_back("solve_" + n + "_iterations");
    cols.push_back("solve_" + n + "_error");
    cols.push_back("solve_" + n + "_converged");
  }
  for (const char* n : {"density_error", "max_speed", "wall_s"}) cols.emplace_back(n);
  return cols;
}

std::vector<double> step_row(const StepStats& st) {
  std::vector<double> row{double(st.step), st.t, st.dt};
  for (int k = 0; k < st.n_solves; ++k) {
    const SolveStats& s = st.solves[static_cast<std::size_t>(k)];
    row.push_back(s.iterations);
    row.push_back(s.error);
    row.push_back(s.converged ? 1 : 0);
  }
  row.push_back(st.density_error);
  row.push_back(st.max_speed);
  row.push_back(st.wall);
  return row;
}

}  // namespace unisph::cli
