// The PPE solve's controls in the solver, on the 2D dam break: the divergence solve's minimum
// and its trailing update, the Chebyshev-accelerated density solve, and k_max misses counted
// and warned. Each TEST_CASE runs as its own CTest test (tests/solver/CMakeLists.txt).
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "check.hpp"
#include "scenes.hpp"

using namespace solver_test;

TEST_CASE("dfsph_divergence_within_tolerance") {
  // Both minimum iteration counts: method.md's 2, and the peer's 1 (divergence_min_iterations),
  // which must meet the same tolerance on every step with fewer iterations.
  double mean_iterations[2] = {0, 0};
  for (int min_it : {2, 1}) {
    SolverConfig c = base_config(Method::dfsph);
    c.divergence_min_iterations = min_it;
    c.divergence_trailing_update = false;  // (its minimum: test_jacobi, dfsph_trailing_update below)
    Solver2 s(dam_break_scene(0.05), c);
    int checked = 0, below_two = 0;
    while (s.time() < 0.5) {
      const StepStats& st = s.step();
      CHECK(st.solves.size() == 2);
      CHECK(std::string(st.solves[1].name) == "divergence");
      CHECK_MSG(st.solves[1].iterations >= min_it, "step " << st.step << ": " << st.solves[1].iterations << " iterations");
      CHECK_MSG(st.solves[0].iterations >= c.min_iterations, "density solve ran " << st.solves[0].iterations);
      if (st.solves[1].iterations < 2) ++below_two;
      if (st.solves[1].converged) {
        CHECK_MSG(st.solves[1].error <= c.divergence_tolerance, "step " << st.step << " error " << st.solves[1].error);
        ++checked;
      }
    }
    CHECK(checked == s.steps());  // every divergence solve converged
    if (min_it == 1) CHECK_MSG(below_two > 0, "divergence_min_iterations = 1 never stopped after one iteration");
    mean_iterations[min_it - 1] = s.summary().solves[1].mean_iterations;
  }
  std::printf("divergence iterations per step: min 2: %.2f, min 1: %.2f\n", mean_iterations[1], mean_iterations[0]);
  CHECK(mean_iterations[0] < mean_iterations[1]);
}

namespace {
/// The 2D dam break to t = 0.5 s under `c`: solve k converged within `tol` on every step (and
/// ran at least once); returns its mean iterations per step and the mean density error.
std::pair<double, double> dam_break_solve(const SolverConfig& c, std::size_t k, double tol) {
  Solver2 s(dam_break_scene(0.05), c);
  while (s.time() < 0.5) {
    const StepStats& st = s.step();
    CHECK_MSG(st.solves[k].converged && st.solves[k].error <= tol && st.solves[k].iterations >= 1,
              "step " << st.step << ": solve " << st.solves[k].name << " error " << st.solves[k].error);
  }
  return {s.summary().solves[k].mean_iterations, s.summary().mean_density_error};
}
}  // namespace

TEST_CASE("chebyshev_density_solve") {
  // solver.chebyshev (the default, docs/performance.md 0k): the density solves converge
  // on every step of the 2D dam break with fewer iterations than plain relaxed Jacobi, and the
  // state is measured beside plain Jacobi's.
  for (const Method method : {Method::iisph, Method::dfsph}) {
    SolverConfig c = base_config(method);
    c.chebyshev = false;
    const auto [it_plain, err_plain] = dam_break_solve(c, 0, c.tolerance);
    c.chebyshev = true;
    const auto [it_cheb, err_cheb] = dam_break_solve(c, 0, c.tolerance);
    std::printf("%s density iterations per step: %.2f plain, %.2f Chebyshev; mean density error %.4f %% and %.4f %%\n",
                method == Method::iisph ? "iisph" : "dfsph", it_plain, it_cheb, 100 * err_plain, 100 * err_cheb);
    CHECK(it_cheb < 0.9 * it_plain);
    CHECK(err_cheb <= 1.5 * err_plain);
  }
}

TEST_CASE("dfsph_trailing_update") {
  // The divergence solve's trailing update (the default): the stop test one iterate earlier,
  // then one more update. Fewer residual passes than without it at the same minimum, every
  // tested iterate within the tolerance, and the state no more compressed.
  SolverConfig c = base_config(Method::dfsph);
  c.divergence_trailing_update = false;
  const auto [it_off, err_off] = dam_break_solve(c, 1, c.divergence_tolerance);
  c.divergence_trailing_update = true;
  const auto [it_on, err_on] = dam_break_solve(c, 1, c.divergence_tolerance);
  std::printf("divergence iterations per step: %.2f without the trailing update, %.2f with it; mean density error "
              "%.4f %% and %.4f %%\n", it_off, it_on, 100 * err_off, 100 * err_on);
  CHECK(it_on < it_off - 0.5);
  CHECK(err_on <= 1.1 * err_off);
}

TEST_CASE("kmax_warnings_counted") {
  SolverConfig c = base_config(Method::dfsph);
  c.reject_steps = false;  // counted, not redone (the rejection has its own tests)
  c.max_iterations = 2;
  c.tolerance = c.divergence_tolerance = 1e-12;
  std::vector<std::string> warnings;
  Solver2 s(dam_break_scene(0.1), c, [&](LogLevel l, std::string_view msg) {
    if (l == LogLevel::warning) warnings.emplace_back(msg);
  });
  for (int k = 0; k < 20; ++k) s.step();
  const RunSummary sum = s.summary();
  CHECK(s.steps() == 20);
  CHECK(sum.solves[0].not_converged == 20);
  CHECK(sum.solves[0].max_iterations == 2);
  CHECK(static_cast<std::int64_t>(warnings.size()) == sum.solves[0].not_converged + sum.solves[1].not_converged);
  CHECK(!warnings.empty() && warnings[0].find("did not converge") != std::string::npos);
  CHECK(!warnings.empty() && warnings[0].find("step 1") != std::string::npos);
}
