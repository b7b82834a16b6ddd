#pragma once
/// The run loop of `unisph run`, written once for every (dimension, scalar, kernel): build the
/// scene, write frame 0, step to time.end writing steps.csv every step, frames every
/// output.every and probes every probe_every seconds (every step when 0), then the final
/// frame. Errors are caught here, where the solver's statistics still exist, and turned into
/// a status, a message and an exit code; commands.cpp writes summary.json from them.
#include <cmath>
#include <filesystem>
#include <memory>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "frames.hpp"
#include "outputs.hpp"
#include "probes.hpp"
#include "progress.hpp"
#include "scene_builder.hpp"
#include "setup.hpp"
#include "signals.hpp"

namespace unisph::cli {

/// What the run loop needs from the command, and what it reports back.
struct RunContext {
  std::filesystem::path out_dir;
  std::string case_text;  ///< the resolved case (stored in frames.h5)
  RunLog& log;
  Progress& progress;
  RunReport& report;
};

/// Times t_k = k * interval (k = 1, 2, ...): due(t) is true once per crossing, when t reached
/// the next t_k (within eps); a step longer than the interval passes several t_k at once.
class Schedule {
 public:
  Schedule(double interval, double eps) : interval_(interval), eps_(eps) {}
  bool due(double t) {
    if (!(interval_ > 0)) return true;
    if (t < double(next_) * interval_ - eps_) return false;
    while (double(next_) * interval_ <= t + eps_) ++next_;
    return true;
  }

 private:
  double interval_, eps_;
  long long next_ = 1;
};

/// The steps.csv header for solves named `names`: step, t, dt, then per solve
/// solve_<name>_iterations, solve_<name>_error (its final relative error), solve_<name>_converged
/// (1/0), then density_error (StepStats::density_error), max_speed, wall_s (the step's wall
/// seconds, output excluded).
std::vector<std::string> step_columns(const std::vector<std::string>& names);
/// The steps.csv row of one step.
std::vector<double> step_row(const StepStats& st);
/// Runs the case at the solver types chosen by dispatch.cpp; returns the exit code.
int run_dispatched(const io::Case& c, RunContext& ctx);
int run_2d(const io::Case& c, RunContext& ctx);
int run_3d(const io::Case& c, RunContext& ctx);

/// When the step statistics are not finite, checks the state itself: throws InvalidParticle
/// for the first fluid particle with a non-finite velocity or density (positions are checked
/// by the solver's neighbour search). A state that is finite throughout is not a failure:
/// StepStats::max_speed is computed from a velocity span taken before the step's Morton
/// reorder (incompressible_solver_step.hpp), so it can read freed memory; then this returns
/// false and the caller logs it.
template <class Solver>
bool check_finite(const Solver& s, const StepStats& st) {
  if (std::isfinite(st.max_speed) && std::isfinite(st.density_error)) return true;
  const auto& f = s.fluid();
  const auto v = f.v();
  const auto rho = s.density();
  for (Index i = 0; i < f.size(); ++i) {
    const bool v_ok = v[i].allFinite(), rho_ok = std::isfinite(double(rho[i]));
    if (v_ok && rho_ok) continue;
    std::ostringstream os;
    os.precision(9);
    os << (v_ok ? "density " : "velocity ") << "is not finite after step " << st.step << " (t = " << st.t << " s)";
    throw InvalidParticle(i, f.id()[i], os.str());
  }
  return false;
}

template <int Dim, class Scalar, class Kernel>
int run_case(const io::Case& c, RunContext& ctx) {
  using Solver = IncompressibleSolver<Dim, Scalar, Kernel>;
  RunReport& rep = ctx.report;
  RunLog& log = ctx.log;
  std::unique_ptr<Solver> solver;
  double output_time = 0;
  int rc = exit_ok;
  try {
    Scene<Dim, Scalar> scene = build_scene<Dim, Scalar, Kernel>(c);
    {
      std::ostringstream os;
      os << "scene: " << scene.fluid.size() << " fluid particles, " << scene.boundary.size()
         << " wall samples; dx = " << scene.dx << " m, h = " << scene.h << " m, particle volume "
         << scene.volume << " m^" << Dim;
      log.info(os.str());
    }
    const SolverConfig cfg = solver_config(c);
    log.info(std::string("solver: wall viscosity ") + (cfg.wall_no_slip ? "no-slip" : "free-slip") +
             ", boundary_gamma " + std::to_string(cfg.boundary_gamma) +
             (cfg.clamp_pressure ? ", pressure clamped at 0" : ", pressure not clamped"));
    solver = std::make_unique<Solver>(std::move(scene), cfg, log.sink());
    rep.solver_started = true;

    FrameSeries frames(ctx.out_dir, c, ctx.case_text);
    for (const auto& f : frames.index_files()) rep.frame_index_files.push_back(f.string());
    FrameBuilder<Solver> builder(c.output.fields);
    const ProbeSampler<Solver> probes(c);
    std::optional<CsvFile> probes_csv;
    if (!probes.empty()) probes_csv.emplace(ctx.out_dir / "probes.csv", probe_columns(c));
    std::vector<std::string> solve_names;
    for (const auto& s : solver->summary().solves) solve_names.push_back(s.name);
    CsvFile steps(ctx.out_dir / "steps.csv", step_columns(solve_names));

    auto write_frame = [&] {
      const double t0 = monotonic_seconds();
      frames.write(builder.build(*solver));
      output_time += monotonic_seconds() - t0;
      rep.frames = frames.count();
    };
    auto sample_probes = [&] {
      if (!probes_csv) return;
      const double t0 = monotonic_seconds();
      probes_csv->row(probes.sample(*solver));
      output_time += monotonic_seconds() - t0;
    };

    const double end = c.time.end, eps = 1e-9 * end;
    Schedule frame_due(c.output.every, eps), probe_due(c.probe_every, eps);
    write_frame();
    sample_probes();
    log.info("frame 0 written (t = 0)");
    const double loop_start = monotonic_seconds();
    bool last_written = true, warned_outside = false;
    while (solver->time() < end - eps && !stop_requested()) {
      const StepStats& st = solver->step(end - solver->time());  // the last step lands on time.end
      const double t0 = monotonic_seconds();
      steps.row(step_row(st));  // before the check: the row of a failed step is the evidence
      output_time += monotonic_seconds() - t0;
      if (!check_finite(*solver, st))
        log.warning("step " + std::to_string(st.step) + ": the solver reported max_speed " +
                    std::to_string(st.max_speed) + " and density_error " + std::to_string(st.density_error) +
                    ", but every particle velocity and density is finite; the run goes on");
      if (st.outside_domain > 0 && !warned_outside) {
        log.warning("step " + std::to_string(st.step) + ": " + std::to_string(st.outside_domain) +
                    " fluid particles are outside the domain box, the deepest " + std::to_string(st.outside_depth) +
                    " m beyond it (into a wall's sample layers, or out of an open tank); summary.json "
                    "max_outside_domain and max_outside_depth_m give the worst step");
        warned_outside = true;
      }
      last_written = false;
      if (frame_due.due(st.t)) {
        write_frame();
        last_written = true;
      }
      if (probe_due.due(st.t)) sample_probes();
      ctx.progress.update(st, monotonic_seconds() - loop_start);
    }
    if (!last_written) write_frame();
    steps.flush();
    if (probes_csv) probes_csv->flush();
    std::ostringstream os;
    os.precision(6);
    os << solver->steps() << " steps to t = " << solver->time() << " s, " << frames.count() << " frames";
    if (stop_requested() && solver->time() < end - eps) {
      rep.status = "interrupted";
      rep.message = std::string("stopped by ") + signal_name(stop_signal()) + " after " + os.str();
      rc = exit_interrupted;
    } else {
      rep.message = os.str();
    }
  } catch (const InvalidParticle& e) {
    rep.status = "failed";
    rep.message = std::string("simulation failed: ") + e.what();
    rc = exit_simulation;
  } catch (const SimulationError& e) {
    rep.status = "failed";
    rep.message = std::string("simulation failed: ") + e.what();
    rc = exit_simulation;
  } catch (const ConfigError& e) {
    rep.status = "failed";
    rep.message = std::string("invalid setup: ") + e.what();
    rc = exit_usage;
  } catch (const IoError& e) {
    rep.status = "failed";
    rep.message = std::string("I/O error: ") + e.what();
    rc = exit_io;
  } catch (const std::bad_alloc&) {
    rep.status = "failed";
    rep.message = "out of memory";
    rc = exit_simulation;
  } catch (const std::exception& e) {
    rep.status = "failed";
    rep.message = std::string("internal error: ") + e.what();
    rc = exit_simulation;
  }
  if (solver) {
    rep.summary = solver->summary();
    rep.memory_bytes = solver->bytes();
  }
  rep.output_time_s = output_time;
  return rc;
}

}  // namespace unisph::cli
