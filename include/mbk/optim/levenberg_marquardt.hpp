#pragma once
// Levenberg-Marquardt for dense nonlinear least squares, with optional box bounds:
//
//   minimise F(x) = 1/2 |r(x)|^2   subject to  lower <= x <= upper
//
// Each iteration solves the damped normal equations (Marquardt's scaling of the damping by the
// diagonal of J^T J, so the step is invariant to the units of each parameter):
//   (J^T J + lambda D) dx = -J^T r,   D = diag(max(diag(J^T J), eps))
// projects x + dx onto the box, and accepts the step when F decreases. lambda follows Nielsen's
// rule (H. B. Nielsen, "Damping parameter in Marquardt's method", IMM-REP-1999-05): with the gain
// ratio rho = (F(x) - F(x_new)) / (L(0) - L(h)) of the actual to the predicted decrease,
// an accepted step sets lambda *= max(1/3, 1 - (2 rho - 1)^3) and nu = 2, a rejected one sets
// lambda *= nu, nu *= 2.
//
// Stopping rules (whichever comes first): the projected gradient's infinity norm <=
// gradient_tolerance; the step <= step_tolerance (|x| + step_tolerance); the relative decrease of
// F <= cost_tolerance; max_iterations. The problem and the workspace are separate (the model/data
// split): a workspace sized once is reused across solves without allocating.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"

namespace mbk::optim {

/// A dense least-squares problem. evaluate() fills the residuals r (size residuals()) at x (size
/// parameters()) and, when J is not null, the Jacobian dr/dx (residuals() x parameters()). It
/// returns false when r cannot be computed at x (the step is then rejected, never used).
template <class P>
concept LeastSquaresProblem = requires(const P& p, const VecX<double>& x, VecX<double>& r, MatX<double>* J) {
  { p.parameters() } -> std::convertible_to<index_t>;
  { p.residuals() } -> std::convertible_to<index_t>;
  { p.evaluate(x, r, J) } -> std::convertible_to<bool>;
};

struct lm_options {
  int max_iterations = 100;
  double initial_lambda = 1e-3;
  double gradient_tolerance = 1e-10;  ///< on the projected gradient, infinity norm
  double step_tolerance = 1e-12;      ///< relative to |x|
  double cost_tolerance = 1e-15;      ///< relative decrease of F in one accepted step
};

enum class lm_status {
  ok,                  ///< a convergence test was met
  max_iterations,      ///< stopped by the iteration limit (x is the best point found)
  not_finite,          ///< the start point gives non-finite residuals or Jacobian
  evaluation_failed,   ///< evaluate() returned false at the start point
  invalid_dimensions,  ///< sizes of x, bounds or problem disagree
  stalled,             ///< no step decreases the cost although the gradient is not small
                       ///< (a minimum to working precision, or an inconsistent Jacobian)
};

struct lm_summary {
  lm_status status = lm_status::ok;
  int iterations = 0;           ///< accepted + rejected steps
  int evaluations = 0;          ///< calls of evaluate()
  double initial_cost = std::numeric_limits<double>::quiet_NaN();
  double final_cost = std::numeric_limits<double>::quiet_NaN();  ///< F = 1/2 |r|^2 at the result
  double gradient_norm = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] bool ok() const noexcept { return status == lm_status::ok; }
};

/// Box constraints; either side may be +-infinity. Empty vectors mean "unbounded".
struct box_bounds {
  VecX<double> lower;
  VecX<double> upper;
};

/// Buffers of one solve, reusable across solves of the same sizes.
struct lm_workspace {
  VecX<double> r, r_trial, x_trial, g, step, diag;
  MatX<double> J, J_trial, JtJ, A;
  Eigen::LDLT<MatX<double>> ldlt;

  void resize(index_t n, index_t m) {
    if (r.size() != m) {
      r.resize(m);
      r_trial.resize(m);
    }
    if (x_trial.size() != n) {
      x_trial.resize(n);
      g.resize(n);
      step.resize(n);
      diag.resize(n);
      JtJ.resize(n, n);
      A.resize(n, n);
      // The LDLT allocates on its first compute() and reuses that storage afterwards. (Assigning
      // a fresh LDLT(n) would copy its uninitialised ComputationInfo, which UBSan rejects.)
    }
    if (J.rows() != m || J.cols() != n) {
      J.resize(m, n);
      J_trial.resize(m, n);
    }
  }
};

/// Nielsen's damping rule (the header comment): the state of lambda between iterations, shared by
/// every LM loop of mbk (this dense one, the Schur-complement bundle adjustment).
struct nielsen_damping {
  double lambda = 1e-3;
  double nu = 2.0;
  /// After an accepted step of gain ratio rho.
  void accept(double rho) {
    lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
    nu = 2.0;
  }
  /// After a rejected step; false when lambda has grown so large that no descent is possible.
  [[nodiscard]] bool reject() {
    lambda *= nu;
    nu *= 2.0;
    return std::isfinite(lambda) && lambda <= 1e32;
  }
};

namespace detail {
inline void project(VecX<double>& x, const box_bounds* b) {
  if (!b) return;
  if (b->lower.size()) x = x.cwiseMax(b->lower);
  if (b->upper.size()) x = x.cwiseMin(b->upper);
}
/// True when x_i is on a bound and descent (-g_i) points out of the box.
inline bool pushes_against_bound(const VecX<double>& x, const VecX<double>& g, const box_bounds* b, index_t i) {
  if (!b) return false;
  return (b->lower.size() && x[i] <= b->lower[i] && g[i] > 0) || (b->upper.size() && x[i] >= b->upper[i] && g[i] < 0);
}
/// Removes the parameters held by an active bound from the damped normal equations A h = rhs
/// (their row and column become the identity's, their step 0), so that the step spends itself on
/// the free parameters instead of being cut by the projection (the active-set step of projected
/// Newton methods, D. P. Bertsekas, SIAM J. Control Optim. 20:221, 1982).
inline void hold_active_bounds(const VecX<double>& x, const VecX<double>& g, const box_bounds* b, MatX<double>& A,
                               VecX<double>& rhs) {
  if (!b) return;
  for (index_t i = 0; i < x.size(); ++i) {
    if (!pushes_against_bound(x, g, b, i)) continue;
    A.row(i).setZero();
    A.col(i).setZero();
    A(i, i) = 1.0;
    rhs[i] = 0.0;
  }
}
/// Infinity norm of the gradient with the components that push against an active bound removed.
inline double projected_gradient_norm(const VecX<double>& x, const VecX<double>& g, const box_bounds* b) {
  double n = 0;
  for (index_t i = 0; i < x.size(); ++i) {
    if (!pushes_against_bound(x, g, b, i)) n = std::max(n, std::abs(g[i]));  // else descent would leave the box
  }
  return n;
}
}  // namespace detail

/// Minimises problem's cost from x (updated in place). Bounds, when given, must bracket x's size
/// (x is first projected into the box).
template <LeastSquaresProblem P>
lm_summary levenberg_marquardt(const P& problem, VecX<double>& x, lm_workspace& ws, const lm_options& opt = {},
                               const box_bounds* bounds = nullptr) {
  lm_summary s;
  const index_t n = problem.parameters(), m = problem.residuals();
  if (x.size() != n || m < 1 ||
      (bounds && ((bounds->lower.size() && bounds->lower.size() != n) || (bounds->upper.size() && bounds->upper.size() != n)))) {
    s.status = lm_status::invalid_dimensions;
    return s;
  }
  ws.resize(n, m);
  detail::project(x, bounds);
  ++s.evaluations;
  if (!problem.evaluate(x, ws.r, &ws.J)) {
    s.status = lm_status::evaluation_failed;
    return s;
  }
  if (!ws.r.allFinite() || !ws.J.allFinite()) {
    s.status = lm_status::not_finite;
    return s;
  }
  double cost = 0.5 * ws.r.squaredNorm();
  s.initial_cost = cost;
  nielsen_damping damping{opt.initial_lambda};
  s.status = lm_status::max_iterations;
  bool normal_equations_stale = true;
  for (int it = 0; it < opt.max_iterations; ++it) {
    if (normal_equations_stale) {
      // Lower triangle only (a symmetric rank update: half the product's flops); A, the solve
      // and the predicted decrease read it through selfadjointView.
      ws.JtJ.setZero();
      ws.JtJ.selfadjointView<Eigen::Lower>().rankUpdate(ws.J.transpose());
      ws.g.noalias() = ws.J.transpose() * ws.r;
      ws.diag = ws.JtJ.diagonal().cwiseMax(1e-12 * std::max(1.0, ws.JtJ.diagonal().maxCoeff()));
      normal_equations_stale = false;
    }
    s.gradient_norm = detail::projected_gradient_norm(x, ws.g, bounds);
    if (s.gradient_norm <= opt.gradient_tolerance) {
      s.status = lm_status::ok;
      break;
    }
    ++s.iterations;
    ws.A = ws.JtJ.selfadjointView<Eigen::Lower>();
    ws.A.diagonal() += damping.lambda * ws.diag;
    ws.step = -ws.g;
    detail::hold_active_bounds(x, ws.g, bounds, ws.A, ws.step);
    ws.ldlt.compute(ws.A);
    ws.step = ws.ldlt.solve(ws.step);
    ws.x_trial = x + ws.step;
    detail::project(ws.x_trial, bounds);
    ws.step = ws.x_trial - x;  // the step actually taken after projection
    if (ws.step.norm() <= opt.step_tolerance * (x.norm() + opt.step_tolerance)) {
      s.status = lm_status::ok;
      break;
    }
    // Predicted decrease of the Gauss-Newton model: L(0) - L(h) = -h^T g - 1/2 h^T J^T J h.
    const double predicted = -ws.step.dot(ws.g) - 0.5 * ws.step.dot(ws.JtJ.selfadjointView<Eigen::Lower>() * ws.step);
    ++s.evaluations;
    const bool ok = problem.evaluate(ws.x_trial, ws.r_trial, &ws.J_trial) && ws.r_trial.allFinite() && ws.J_trial.allFinite();
    const double trial_cost = ok ? 0.5 * ws.r_trial.squaredNorm() : std::numeric_limits<double>::infinity();
    if (ok && trial_cost < cost && predicted > 0) {
      const double rho = (cost - trial_cost) / predicted;
      const double decrease = cost - trial_cost;
      x.swap(ws.x_trial);
      ws.r.swap(ws.r_trial);
      ws.J.swap(ws.J_trial);
      cost = trial_cost;
      normal_equations_stale = true;
      damping.accept(rho);
      if (decrease <= opt.cost_tolerance * cost) {
        s.status = lm_status::ok;
        break;
      }
    } else {
      if (!damping.reject()) {  // no descent possible from here
        s.status = lm_status::stalled;
        break;
      }
    }
  }
  s.final_cost = cost;
  if (normal_equations_stale) ws.g.noalias() = ws.J.transpose() * ws.r;
  s.gradient_norm = detail::projected_gradient_norm(x, ws.g, bounds);
  return s;
}

}  // namespace mbk::optim
