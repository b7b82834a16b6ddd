#pragma once
/// The time step of IncompressibleSolver (method.md §1). Included by incompressible_solver.hpp.
#include <sstream>

#include "unisph/solver/incompressible_solver.hpp"

namespace unisph {

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::choose_dt() const {
  if (cfg_.dt_fixed > 0) return cfg_.dt_fixed;
  const auto v = scene_.fluid.v();
  const double vmax2 = parallel_max<double>(scene_.fluid.size(), 0.0, [&](Index i) { return double(v[i].squaredNorm()); });
  const double vmax = std::sqrt(vmax2);
  double dt = vmax > 0 ? cfg_.cfl * double(scene_.dx) / vmax : cfg_.dt_max;
  dt = std::clamp(dt, cfg_.dt_min, cfg_.dt_max);
  if (cfg_.viscosity == ViscosityModel::laplacian && cfg_.viscosity_value > 0)
    dt = std::min(dt, 0.125 * double(scene_.h) * double(scene_.h) / cfg_.viscosity_value);
  return dt;
}

/// a_np = gravity (ramped) + viscosity + surface tension, then v* = v + dt a_np.
template <int Dim, class Scalar, class Kernel>
void IncompressibleSolver<Dim, Scalar, Kernel>::non_pressure(Scalar dt) {
  auto& f = scene_.fluid;
  const Index n = f.size();
  VecT g;
  for (int a = 0; a < Dim; ++a) g[a] = static_cast<Scalar>(cfg_.gravity[static_cast<std::size_t>(a)]);
  if (cfg_.gravity_ramp_time > 0) g *= static_cast<Scalar>(std::min(1.0, t_ / cfg_.gravity_ramp_time));
  parallel_for(n, [&](Index i) { a_[i] = g; });
  const auto m = f[scene_.mass];
  const auto rho = std::span<const Scalar>(f[rho_]);
  const auto x = std::span<const VecT>(f.x());
  if (has_walls_ && cfg_.wall_hydrostatic && g.squaredNorm() > 0)
    add_wall_hydrostatic_pressure<Dim, Scalar>(wall_view(), scene_.domain, x, scene_.boundary.x(), rho, g, a_);
  const auto v = std::span<const VecT>(f.v());
  const Scalar nu = static_cast<Scalar>(cfg_.viscosity_value);
  switch (cfg_.viscosity) {
    case ViscosityModel::none: break;
    case ViscosityModel::laplacian:
      add_laplacian_viscosity<Dim, Scalar>(ff_, wall_view(), cfg_.wall_no_slip, scene_.domain, x, scene_.boundary.x(), v, m,
                                           rho, nu, scene_.h, a_);
      break;
    case ViscosityModel::xsph: add_xsph<Dim, Scalar>(ff_, v, m, rho, nu, dt, a_); break;
  }
  if (cfg_.surface_tension == SurfaceTensionModel::akinci) {
    compute_surface_normals<Dim, Scalar>(ff_, m, rho, kernel_.support(), normals_);
    add_akinci_surface_tension<Dim, Scalar>(ff_, scene_.domain, x, normals_, m, rho, scene_.rho0,
                                            static_cast<Scalar>(cfg_.surface_tension_coefficient), kernel_.support(), a_);
  }
  auto vw = f.v();
  parallel_for(n, [&](Index i) { vw[i] += dt * a_[i]; });
}

/// Solve k of the formulation at the current positions and velocities; v += dt a^p.
template <int Dim, class Scalar, class Kernel>
SolveStats IncompressibleSolver<Dim, Scalar, Kernel>::pressure_solve(std::size_t k, Scalar dt) {
  auto& f = scene_.fluid;
  const auto m = std::span<const Scalar>(f[scene_.mass]);
  const auto rho = std::span<const Scalar>(f[rho_]);
  const BoundaryView<Dim, Scalar> walls = wall_view();
  const auto v_now = std::span<const VecT>(f.v());
  if (!diagonal_valid_) {
    // The diagonal once per neighbour search (the divergence solve of a step and the density
    // solve of the next one run at the same positions and densities), in the same sweep as
    // the density rate: the row is read from memory once.
    const Scalar gamma = static_cast<Scalar>(cfg_.boundary_gamma);
    parallel_for(f.size(), [&](Index i) {
      drho_[i] = density_rate_row<Dim, Scalar>(i, ff_, walls, m, v_now);
      diag_prev_[i] = diag0_[i];
      diag0_[i] = ppe_diagonal_row(i, ff_, wall_grad_[i], m, rho, Scalar(1), gamma, &grad_sum_[i]);
    });
    diagonal_valid_ = true;
  } else {
    compute_density_rate<Dim, Scalar>(ff_, walls, m, v_now, drho_);
  }
  JacobiSystem<Dim, Scalar> sys;
  sys.ff = &ff_;
  sys.wall_grad = wall_grad_;
  sys.m = m;
  sys.rho = rho;
  sys.drho_dt = drho_;
  sys.dt = dt;
  sys.rho0 = scene_.rho0;
  sys.gamma = static_cast<Scalar>(cfg_.boundary_gamma);
  sys.source = source_;
  sys.diag0 = diag0_;
  sys.a_ii = a_ii_;
  sys.p_rho2 = p_rho2_;
  sys.residual = residual_;
  sys.a_p = a_p_;
  sys.grad_sum = grad_sum_;
  sys.diag_prev = diag_prev_;
  sys.m_a = m_a_;
  sys.q = q_;
  const Source& src = cfg_.solves[k];
  JacobiControl ctl{cfg_.omega, is_divergence(src) ? cfg_.divergence_tolerance : cfg_.tolerance,
                    is_divergence(src) ? cfg_.divergence_min_iterations : cfg_.min_iterations,
                    cfg_.max_iterations, cfg_.warm_start, cfg_.clamp_pressure};
  const auto p = f[p_solve_[k]];
  const SolveStats st = std::visit([&](const auto& policy) { return relaxed_jacobi<Dim, Scalar>(policy, sys, ctl, p); }, src);
  auto v = f.v();
  parallel_for(f.size(), [&](Index i) { v[i] += dt * a_p_[i]; });
  return st;
}

template <int Dim, class Scalar, class Kernel>
const StepStats& IncompressibleSolver<Dim, Scalar, Kernel>::step(double max_dt) {
  const auto t_begin = Clock::now();
  last_ = StepStats{};
  if (!valid_) rebuild();
  auto& f = scene_.fluid;
  const Index n = f.size();
  // A step capped at the time left would be arbitrarily short; a density-type solve then
  // corrects the accumulated error within it (pressure ~ 1/dt^2) and kicks the fluid. So the
  // last two steps share what is left: every step is at least half the CFL step.
  double dt_d = choose_dt();
  // (1e-9: an end time that is a whole number of steps must not split the last one in two,
  // the solve of a shorter step meets the same density tolerance with a coarser pressure.)
  if (max_dt > 0) {
    if (max_dt <= dt_d * (1 + 1e-9)) dt_d = max_dt;
    else if (max_dt < 2 * dt_d) dt_d = 0.5 * max_dt;
  }
  const Scalar dt = static_cast<Scalar>(dt_d);

  auto t0 = Clock::now();
  non_pressure(dt);
  auto t1 = Clock::now();
  last_.time.non_pressure = seconds(t0, t1);

  auto run = [&](bool divergence_stage) {
    for (std::size_t k = 0; k < cfg_.solves.size(); ++k) {
      if (is_divergence(cfg_.solves[k]) != divergence_stage) continue;
      const auto s0 = Clock::now();
      last_.solves[k] = pressure_solve(k, dt);
      last_.time.solve[k] = seconds(s0, Clock::now());
    }
  };
  run(false);

  // Position update; the neighbourhood of the new positions serves the divergence stage and the
  // next step (method.md §1.7).
  t0 = Clock::now();
  {
  auto x = f.x();
  const auto v = f.v();
  const bool periodic = scene_.domain.any_periodic();
  parallel_for(n, [&](Index i) {
    x[i] += dt * v[i];
    if (periodic) scene_.domain.wrap(x[i]);
  });
  }
  last_.time.integrate = seconds(t0, Clock::now());
  valid_ = false;
  rebuild();
  run(true);

  // Reported pressure: the sum of every solve's pressure.
  auto p = f[p_];
  parallel_for(n, [&](Index i) {
    Scalar sum = 0;
    for (const auto& h : p_solve_) sum += f[h][i];
    p[i] = sum;
  });

  t_ += dt_d;
  last_.step = ++summary_.steps;
  last_.t = t_;
  last_.dt = dt_d;
  last_.n_solves = static_cast<int>(cfg_.solves.size());
  last_.density_error = density_error();
  // rebuild() reordered the particles: spans taken before it are stale.
  const auto v_now = std::span<const VecT>(f.v());
  last_.max_speed = std::sqrt(parallel_max<double>(n, 0.0, [&](Index i) { return double(v_now[i].squaredNorm()); }));
  last_.outside_domain = count_outside_domain();
  last_.outside_depth = last_.outside_domain > 0 ? outside_depth() : 0.0;
  last_.wall = seconds(t_begin, Clock::now());

  for (std::size_t k = 0; k < cfg_.solves.size(); ++k) {
    const SolveStats& s = last_.solves[k];
    auto& sum = summary_.solves[k];
    iter_sum_[k] += s.iterations;
    sum.total_iterations += s.iterations;
    sum.max_iterations = std::max(sum.max_iterations, s.iterations);
    if (!s.converged) {
      ++sum.not_converged;
      if (log_) {
        std::ostringstream os;
        os << "step " << last_.step << ", t = " << t_ << " s: " << s.name << " solve did not converge: error " << s.error
           << " after " << s.iterations << " iterations (tolerance "
           << (is_divergence(cfg_.solves[k]) ? cfg_.divergence_tolerance : cfg_.tolerance) << ")";
        log_(LogLevel::warning, os.str());
      }
    }
  }
  density_error_sum_ += last_.density_error;
  summary_.max_density_error = std::max(summary_.max_density_error, last_.density_error);
  summary_.max_outside_domain = std::max(summary_.max_outside_domain, last_.outside_domain);
  summary_.max_outside_depth = std::max(summary_.max_outside_depth, last_.outside_depth);
  dt_sum_ += dt_d;
  auto& T = summary_.time;
  T.neighbors += last_.time.neighbors;
  T.density += last_.time.density;
  T.non_pressure += last_.time.non_pressure;
  T.integrate += last_.time.integrate;
  T.solve[0] += last_.time.solve[0];
  T.solve[1] += last_.time.solve[1];
  summary_.wall_time += last_.wall;
  return last_;
}

template <int Dim, class Scalar, class Kernel>
Index IncompressibleSolver<Dim, Scalar, Kernel>::count_outside_domain() const {
  const auto x = scene_.fluid.x();
  const auto& d = scene_.domain;
  return parallel_sum<Index>(scene_.fluid.size(), [&](Index i) -> Index {
    for (int a = 0; a < Dim; ++a)
      if (!d.periodic[a] && (x[i][a] < d.min[a] || x[i][a] > d.max[a])) return 1;
    return 0;
  });
}

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::outside_depth() const {
  const auto x = scene_.fluid.x();
  const auto& d = scene_.domain;
  return parallel_max<double>(scene_.fluid.size(), 0.0, [&](Index i) {
    double depth = 0;
    for (int a = 0; a < Dim; ++a)
      if (!d.periodic[a]) depth = std::max({depth, double(d.min[a]) - double(x[i][a]), double(x[i][a]) - double(d.max[a])});
    return depth;
  });
}

template <int Dim, class Scalar, class Kernel>
double IncompressibleSolver<Dim, Scalar, Kernel>::density_error() const {
  const auto rho = scene_.fluid[rho_];
  const Index n = scene_.fluid.size();
  if (n == 0) return 0;
  const double inv_rho0 = 1.0 / double(scene_.rho0);
  return parallel_sum<double>(n, [&](Index i) { return std::max(0.0, double(rho[i]) * inv_rho0 - 1.0); }) / double(n);
}

template <int Dim, class Scalar, class Kernel>
RunSummary IncompressibleSolver<Dim, Scalar, Kernel>::summary() const {
  RunSummary s = summary_;
  s.sim_time = t_;
  if (s.steps > 0) {
    for (std::size_t k = 0; k < s.solves.size(); ++k) s.solves[k].mean_iterations = iter_sum_[k] / double(s.steps);
    s.mean_density_error = density_error_sum_ / double(s.steps);
    s.mean_dt = dt_sum_ / double(s.steps);
  }
  if (s.wall_time > 0) s.particle_steps_per_second = double(s.fluid_particles) * double(s.steps) / s.wall_time;
  return s;
}

template <int Dim, class Scalar, class Kernel>
std::size_t IncompressibleSolver<Dim, Scalar, Kernel>::bytes() const {
  std::size_t b = scene_.fluid.bytes() + scene_.boundary.bytes() + ff_.bytes() + fb_.bytes() + fluid_grid_.bytes() +
                  wall_grid_.bytes();
  b += (a_.capacity() + a_p_.capacity() + wall_grad_.capacity() + normals_.capacity() + grad_sum_.capacity() +
        m_a_.capacity()) * sizeof(VecT);
  b += (drho_.capacity() + source_.capacity() + a_ii_.capacity() + diag0_.capacity() + diag_prev_.capacity() +
        p_rho2_.capacity() + residual_.capacity() + q_.capacity() + psi_.capacity()) * sizeof(Scalar);
  return b;
}

}  // namespace unisph
