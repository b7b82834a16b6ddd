#pragma once
#include <cmath>
#include <numbers>

#include "unisph/core/types.hpp"

namespace unisph {

/// Wendland C2 (Wendland 1995; Dehnen & Aly 2012, table 1), support 2h, q = r/h:
///   W = sigma (1 - q/2)^4 (2q + 1) for q < 2,
/// sigma = 7/(4 pi h^2) in 2D, 21/(16 pi h^3) in 3D. Default h/dx = 1.6 (support 3.2 dx): at
/// h/dx = 1 the lattice sum is 3 % high in 3D; at 1.6 it is +0.42 % (2D) and +0.27 % (3D), at
/// 1.5 it would miss 0.5 % in 2D (+0.51 %).
template <int Dim, class Scalar>
  requires SupportedDim<Dim>
class WendlandC2 {
 public:
  static constexpr const char* name = "wendland_c2";
  static constexpr double default_h_over_dx = 1.6;

  explicit WendlandC2(Scalar h)
      : h_(h), inv_h_(Scalar(1) / h),
        sigma_(Dim == 2 ? Scalar(7.0 / (4.0 * std::numbers::pi)) / (h * h)
                        : Scalar(21.0 / (16.0 * std::numbers::pi)) / (h * h * h)) {}

  Scalar h() const { return h_; }
  Scalar support() const { return 2 * h_; }

  Scalar w(Scalar r) const {
    const Scalar q = r * inv_h_;
    if (q >= Scalar(2)) return Scalar(0);
    const Scalar t = Scalar(1) - Scalar(0.5) * q;
    const Scalar t2 = t * t;
    return sigma_ * t2 * t2 * (Scalar(2) * q + Scalar(1));
  }

  /// dW/dr / r: d/dq [(1-q/2)^4 (2q+1)] = -5 q (1-q/2)^3, so dW/dr / r = -5 sigma t^3 / h^2.
  Scalar dw_over_r(Scalar r) const {
    const Scalar q = r * inv_h_;
    if (q >= Scalar(2) || r <= Scalar(0)) return Scalar(0);
    const Scalar t = Scalar(1) - Scalar(0.5) * q;
    return Scalar(-5) * sigma_ * t * t * t * inv_h_ * inv_h_;
  }

  Vec<Dim, Scalar> grad_w(const Vec<Dim, Scalar>& r_ij, Scalar r) const { return r_ij * dw_over_r(r); }

  /// w(r) and dw_over_r(r) for n squared distances, written without branches so that the
  /// loop vectorises; the same arithmetic and values as w() and dw_over_r() (0 from the support on).
  void evaluate(const Scalar* r2, Scalar* w_out, Scalar* dwr_out, Index n) const {
    for (Index k = 0; k < n; ++k) {
      const Scalar r = std::sqrt(r2[k]);
      const Scalar q = r * inv_h_;
      const bool inside = q < Scalar(2);
      const Scalar t = Scalar(1) - Scalar(0.5) * q;
      const Scalar t2 = t * t;
      const Scalar w = sigma_ * t2 * t2 * (Scalar(2) * q + Scalar(1));
      w_out[k] = inside ? w : Scalar(0);
      const Scalar dwr = Scalar(-5) * sigma_ * t * t * t * inv_h_ * inv_h_;
      dwr_out[k] = (r > Scalar(0) && inside) ? dwr : Scalar(0);
    }
  }

 private:
  Scalar h_, inv_h_, sigma_;
};

}  // namespace unisph
