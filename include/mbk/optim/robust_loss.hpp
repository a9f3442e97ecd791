#pragma once
// Robust losses for least squares: a residual block r contributes rho(s) / 2 with s = |r|^2
// instead of s / 2, so that a gross outlier pulls the solution with a bounded (Huber, soft L1)
// or vanishing (Cauchy) force. With scale a (where the loss leaves the quadratic):
//   trivial  rho(s) = s
//   huber    rho(s) = s                      for s <= a^2,   2 a sqrt(s) - a^2  beyond
//   soft_l1  rho(s) = 2 a^2 (sqrt(1 + s / a^2) - 1)
//   cauchy   rho(s) = a^2 log(1 + s / a^2)
// These are the definitions of Ceres' HuberLoss, SoftLOneLoss and CauchyLoss (and of
// scipy.optimize.least_squares' loss with f_scale = a), so both backends minimise the same cost.
// Gauss-Newton solvers use rho'(s) as an iteratively reweighted least-squares weight: the block's
// residual and Jacobian are scaled by sqrt(rho'(s)) (Triggs et al. 2000, "Bundle adjustment - a
// modern synthesis", section 6.8, without the second-order correction).

#include <cmath>

#include "mbk/core/error.hpp"

namespace mbk::optim {

enum class loss_kind { trivial, huber, soft_l1, cauchy };

struct robust_loss {
  loss_kind kind = loss_kind::trivial;
  double scale = 1.0;  ///< a: residual norm where the loss leaves the quadratic (e.g. pixels)

  void validate() const {
    MBK_EXPECTS(std::isfinite(scale) && scale > 0, "loss scale", scale, "expected a positive finite number");
  }

  /// rho(s) for s = |r|^2 >= 0.
  [[nodiscard]] double value(double s) const {
    const double a2 = scale * scale;
    switch (kind) {
      case loss_kind::trivial: return s;
      case loss_kind::huber: return s <= a2 ? s : 2.0 * scale * std::sqrt(s) - a2;
      case loss_kind::soft_l1: return 2.0 * a2 * (std::sqrt(1.0 + s / a2) - 1.0);
      case loss_kind::cauchy: return a2 * std::log1p(s / a2);
    }
    return s;
  }

  /// rho'(s), in (0, 1]: the reweighting factor of the block.
  [[nodiscard]] double derivative(double s) const {
    const double a2 = scale * scale;
    switch (kind) {
      case loss_kind::trivial: return 1.0;
      case loss_kind::huber: return s <= a2 ? 1.0 : scale / std::sqrt(s);
      case loss_kind::soft_l1: return 1.0 / std::sqrt(1.0 + s / a2);
      case loss_kind::cauchy: return 1.0 / (1.0 + s / a2);
    }
    return 1.0;
  }
};

}  // namespace mbk::optim
