#pragma once
#include <cmath>
#include <numbers>

#include "unisph/core/types.hpp"

namespace unisph {

/// Cubic B-spline (Monaghan & Lattanzio 1985; Monaghan 1992, eq. 2.6), support 2h, q = r/h:
///   W = sigma (1 - 3/2 q^2 + 3/4 q^3) for q < 1,  sigma/4 (2 - q)^3 for 1 <= q < 2.
/// sigma = 10/(7 pi h^2) in 2D, 1/(pi h^3) in 3D. Default h/dx = 1 (support = 2 dx, as in
/// SPlisHSPlasH): the lattice sum of dx^d W is 1 within 0.1 %.
template <int Dim, class Scalar>
  requires SupportedDim<Dim>
class CubicSpline {
 public:
  static constexpr const char* name = "cubic_spline";
  static constexpr double default_h_over_dx = 1.0;

  explicit CubicSpline(Scalar h)
      : h_(h), inv_h_(Scalar(1) / h),
        sigma_(Dim == 2 ? Scalar(10.0 / (7.0 * std::numbers::pi)) / (h * h)
                        : Scalar(1.0 / std::numbers::pi) / (h * h * h)) {}

  Scalar h() const { return h_; }
  Scalar support() const { return 2 * h_; }

  Scalar w(Scalar r) const {
    const Scalar q = r * inv_h_;
    if (q < Scalar(1)) return sigma_ * (Scalar(1) + q * q * (Scalar(-1.5) + Scalar(0.75) * q));
    if (q < Scalar(2)) {
      const Scalar t = Scalar(2) - q;
      return sigma_ * Scalar(0.25) * t * t * t;
    }
    return Scalar(0);
  }

  /// dW/dr divided by r, so that grad_w = r_ij * dw_over_r. Finite at r -> 0 only for q > 0;
  /// callers never evaluate the self pair.
  Scalar dw_over_r(Scalar r) const {
    const Scalar q = r * inv_h_;
    if (r <= Scalar(0)) return Scalar(0);
    Scalar dwdq;
    if (q < Scalar(1))
      dwdq = q * (Scalar(-3) + Scalar(2.25) * q);
    else if (q < Scalar(2)) {
      const Scalar t = Scalar(2) - q;
      dwdq = Scalar(-0.75) * t * t;
    } else
      return Scalar(0);
    return sigma_ * dwdq * inv_h_ / r;
  }

  /// Gradient with respect to x_i of W(|x_i - x_j|), r_ij = x_i - x_j, r = |r_ij|.
  Vec<Dim, Scalar> grad_w(const Vec<Dim, Scalar>& r_ij, Scalar r) const { return r_ij * dw_over_r(r); }

  /// w(r) and dw_over_r(r) for n squared distances, written without branches so that the
  /// loop vectorises; the same arithmetic and values as w() and dw_over_r() (0 from the support on).
  void evaluate(const Scalar* r2, Scalar* w_out, Scalar* dwr_out, Index n) const {
    for (Index k = 0; k < n; ++k) {
      const Scalar r = std::sqrt(r2[k]);
      const Scalar q = r * inv_h_;
      const Scalar t = Scalar(2) - q;
      const bool inner = q < Scalar(1), inside = q < Scalar(2);
      const Scalar w_in = sigma_ * (Scalar(1) + q * q * (Scalar(-1.5) + Scalar(0.75) * q));
      const Scalar w_outer = sigma_ * Scalar(0.25) * t * t * t;
      w_out[k] = inside ? (inner ? w_in : w_outer) : Scalar(0);
      const Scalar dwdq = inner ? q * (Scalar(-3) + Scalar(2.25) * q) : Scalar(-0.75) * t * t;
      const Scalar safe_r = r > Scalar(0) ? r : Scalar(1);
      const Scalar dwr = sigma_ * dwdq * inv_h_ / safe_r;
      dwr_out[k] = ((r > Scalar(0)) & inside) ? dwr : Scalar(0);  // & not &&: no branch
    }
  }

 private:
  Scalar h_, inv_h_, sigma_;
};

}  // namespace unisph
