#pragma once
// The optional Ceres backend of inverse kinematics (issue 7 section 3; target mbk::ceres): a
// minimiser for kinematics::solve_frame / solve_trajectory that hands the same least-squares
// problem to Ceres' trust-region Levenberg-Marquardt instead of optim::levenberg_marquardt.
//
// Same objective: the residuals and the analytic Jacobian are those of
// kinematics::detail::ik_least_squares (marker terms, coordinate tasks, the stillness term),
// evaluated through one ceres::CostFunction over one parameter block (the free coordinates), so
// the cost Ceres minimises is exactly F. Same constraints: the clamped ranges are Ceres
// parameter bounds (Ceres projects its steps on the box), parameters with lower == upper (those
// solve_frame holds while it places the root on the first frame) are held by a
// ceres::SubsetManifold, locked and coupled coordinates are not parameters at all (ik_solver
// eliminates them). Same stopping rule: Ceres' gradient_tolerance is a bound on the infinity norm
// of the projected gradient of 1/2 |r|^2 = F, as lm_options::gradient_tolerance is.
//
// Usage: kinematics::solve_trajectory(solver, data, first, last, options, {}, ceres_backend::ik_minimiser{}).

#include <ceres/ceres.h>

#include <cmath>
#include <limits>
#include <vector>

#include "mbk/kinematics/inverse_kinematics.hpp"

namespace mbk::ceres_backend {

namespace detail {

/// r(p) and dr/dp of an ik_least_squares as a Ceres cost with one parameter block.
class ik_cost final : public ::ceres::CostFunction {
 public:
  explicit ik_cost(const kinematics::detail::ik_least_squares& problem) : problem_(problem) {
    set_num_residuals(static_cast<int>(problem.residuals()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(problem.parameters()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const index_t n = problem_.parameters(), m = problem_.residuals();
    p_ = Eigen::Map<const VecX<double>>(parameters[0], n);
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    if (!problem_.evaluate(p_, r_, want_j ? &J_ : nullptr)) return false;
    Eigen::Map<VecX<double>>(residuals, m) = r_;
    // Ceres wants the Jacobian block row-major (residuals x parameters).
    if (want_j) Eigen::Map<MatXRowMajor<double>>(jacobians[0], m, n) = J_;
    return true;
  }

 private:
  const kinematics::detail::ik_least_squares& problem_;
  mutable VecX<double> p_, r_;
  mutable MatX<double> J_;
};

}  // namespace detail

/// Ceres' solver settings that are not set from the IK options.
struct ik_minimiser {
  /// Ceres' relative cost and step tests, tighter than its defaults (1e-6, 1e-8) so that the
  /// gradient test (OpenSim's accuracy) is the one that stops it, as with the Eigen LM.
  double function_tolerance = 1e-15;
  double parameter_tolerance = 1e-12;

  optim::lm_summary operator()(const kinematics::detail::ik_least_squares& problem, VecX<double>& p,
                               kinematics::ik_workspace& /*w*/, const optim::lm_options& lm,
                               const optim::box_bounds& bounds) const {
    optim::lm_summary out;
    const index_t n = problem.parameters();
    ::ceres::Problem::Options po;
    po.cost_function_ownership = ::ceres::TAKE_OWNERSHIP;
    ::ceres::Problem cp(po);
    cp.AddResidualBlock(new detail::ik_cost(problem), nullptr, p.data());
    std::vector<int> held;
    for (index_t k = 0; k < n; ++k) {
      const double lo = bounds.lower.size() ? bounds.lower[k] : -std::numeric_limits<double>::infinity();
      const double hi = bounds.upper.size() ? bounds.upper[k] : std::numeric_limits<double>::infinity();
      if (lo == hi) {
        held.push_back(static_cast<int>(k));
        continue;
      }
      if (std::isfinite(lo)) cp.SetParameterLowerBound(p.data(), static_cast<int>(k), lo);
      if (std::isfinite(hi)) cp.SetParameterUpperBound(p.data(), static_cast<int>(k), hi);
    }
    if (static_cast<index_t>(held.size()) == n) {
      out.status = optim::lm_status::ok;
      return out;
    }
    if (!held.empty()) cp.SetManifold(p.data(), new ::ceres::SubsetManifold(static_cast<int>(n), held));
    ::ceres::Solver::Options so;
    so.trust_region_strategy_type = ::ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ::ceres::DENSE_QR;
    so.max_num_iterations = lm.max_iterations;
    so.gradient_tolerance = lm.gradient_tolerance;
    so.function_tolerance = function_tolerance;
    so.parameter_tolerance = parameter_tolerance;
    so.logging_type = ::ceres::SILENT;
    so.num_threads = 1;
    ::ceres::Solver::Summary summary;
    ::ceres::Solve(so, &cp, &summary);
    out.iterations = static_cast<int>(summary.iterations.size()) - 1;  // iteration 0 is the start
    out.evaluations = summary.num_residual_evaluations;
    out.initial_cost = summary.initial_cost;
    out.final_cost = summary.final_cost;
    switch (summary.termination_type) {
      case ::ceres::CONVERGENCE: out.status = optim::lm_status::ok; break;
      case ::ceres::NO_CONVERGENCE: out.status = optim::lm_status::max_iterations; break;
      default: out.status = summary.IsSolutionUsable() ? optim::lm_status::stalled : optim::lm_status::evaluation_failed; break;
    }
    return out;
  }
};

}  // namespace mbk::ceres_backend
