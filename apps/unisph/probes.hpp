#pragma once
/// Probes: time series the case names in [[probe]], sampled from the solver state. A case
/// without probes computes nothing. Definitions (dx the particle spacing):
///   pressure p, velocity u at a point x: the Shepard-normalised SPH interpolation over the
///     fluid particles j within the kernel support of x,
///       q(x) = sum_j V_j q_j W(|x - x_j|) / sum_j V_j W(|x - x_j|),  V_j = m_j / rho_j;
///     0 when no fluid particle is within the support (a dry point).
///   water_height at gauge x (2D) or (x, z) (3D): the highest centre y_j of the fluid particles
///     within dx of the gauge horizontally (|x_j - x| <= dx in 2D, the distance in the x-z
///     plane in 3D), plus dx/2: the free-surface height; 0 when no particle is there.
///   surge_front along axis a (x or z): the largest x_j[a] of the fluid particles whose centre
///     is less than 2 dx above the floor, plus dx/2; 0 when there is none.
/// Periodic axes use the minimum image.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "unisph/io/case.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph::cli {

/// The probes.csv header: "t", then one column per probe; a velocity probe has one column per
/// component, name_x, name_y[, name_z].
std::vector<std::string> probe_columns(const io::Case& c);

template <class Solver>
class ProbeSampler {
 public:
  using VecT = typename Solver::VecT;
  using Scalar = typename VecT::Scalar;
  static constexpr int dim = VecT::RowsAtCompileTime;

  explicit ProbeSampler(const io::Case& c) : probes_(c.probes) {}

  bool empty() const { return probes_.empty(); }

  /// One probes.csv row: t, then the probe values in column order.
  std::vector<double> sample(const Solver& s) const {
    std::vector<double> row{s.time()};
    for (const auto& p : probes_) {
      switch (p.kind) {
        case io::ProbeKind::pressure: row.push_back(interpolate_pressure(s, point(p.point))); break;
        case io::ProbeKind::velocity: {
          const VecT u = interpolate_velocity(s, point(p.point));
          for (int a = 0; a < dim; ++a) row.push_back(double(u[a]));
          break;
        }
        case io::ProbeKind::water_height: row.push_back(water_height(s, p)); break;
        case io::ProbeKind::surge_front: row.push_back(surge_front(s, p)); break;
      }
    }
    return row;
  }

 private:
  static VecT point(const io::Vec3& v) {
    VecT x;
    for (int a = 0; a < dim; ++a) x[a] = static_cast<Scalar>(v[static_cast<std::size_t>(a)]);
    return x;
  }

  /// sum_j V_j q_j W / sum_j V_j W over the fluid near x; q(j) returns the value of j.
  template <class Value, class Q>
  static Value shepard(const Solver& s, const VecT& x, Value zero, Q&& q) {
    const auto m = s.fluid()[s.scene().mass];
    const auto rho = s.density();
    double wsum = 0;
    Value qsum = zero;
    s.for_each_fluid_near(x, [&](Index j, Scalar r) {
      const double vw = double(m[j]) / double(rho[j]) * double(s.kernel().w(r));
      wsum += vw;
      qsum += vw * q(j);
    });
    return wsum > 0 ? Value(qsum / wsum) : zero;
  }

  static double interpolate_pressure(const Solver& s, const VecT& x) {
    const auto p = s.pressure();
    return shepard(s, x, 0.0, [&](Index j) { return double(p[j]); });
  }

  static VecT interpolate_velocity(const Solver& s, const VecT& x) {
    using VD = Vec<dim, double>;
    const auto v = s.fluid().v();
    const VD u = shepard(s, x, VD(VD::Zero()), [&](Index j) { return VD(v[j].template cast<double>()); });
    return u.template cast<Scalar>();
  }

  /// Horizontal (x, z) distance from particle position xj to the gauge.
  static double horizontal_distance(const Solver& s, const VecT& xj, const io::Probe& p) {
    VecT g = xj;
    g[0] = static_cast<Scalar>(p.x);
    if constexpr (dim == 3) g[2] = static_cast<Scalar>(p.z);
    return double(s.scene().domain.delta(xj, g).norm());
  }

  static double water_height(const Solver& s, const io::Probe& p) {
    const auto x = s.fluid().x();
    const double dx = double(s.scene().dx);
    constexpr double none = -std::numeric_limits<double>::infinity();
    const double top = parallel_max<double>(s.fluid().size(), none, [&](Index j) {
      return horizontal_distance(s, x[j], p) <= dx ? double(x[j][1]) : none;
    });
    return top == none ? 0.0 : top + 0.5 * dx;
  }

  static double surge_front(const Solver& s, const io::Probe& p) {
    const auto x = s.fluid().x();
    const double dx = double(s.scene().dx);
    const int axis = p.axis;
    constexpr double none = -std::numeric_limits<double>::infinity();
    const double front = parallel_max<double>(s.fluid().size(), none, [&](Index j) {
      return double(x[j][1]) < p.floor + 2 * dx ? double(x[j][axis]) : none;
    });
    return front == none ? 0.0 : front + 0.5 * dx;
  }

  std::vector<io::Probe> probes_;
};

}  // namespace unisph::cli
