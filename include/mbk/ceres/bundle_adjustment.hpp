#pragma once
// Bundle adjustment with Ceres (target mbk::ceres): the problem of
// calibration/bundle_adjustment_problem.hpp (same observations, options, gauge and report as the
// Eigen solver calibration::bundle_adjust), solved by Ceres' Levenberg-Marquardt with its Schur
// linear solver. Parameter blocks per camera: rotation vector (3), translation (3), fx fy cx cy (4),
// Brown-Conrady coefficients (5; k3 held at 0 when the camera has 4); one block per point. The
// residual runs the library's own projection (project_point) with automatic differentiation, and
// the loss is Ceres' HuberLoss / SoftLOneLoss / CauchyLoss, whose rho is optim::robust_loss's.

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <memory>
#include <span>
#include <vector>

#include "mbk/calibration/bundle_adjustment_problem.hpp"
#include "mbk/camera/pinhole_camera.hpp"
#include "mbk/camera/rodrigues.hpp"
#include "mbk/core/result.hpp"

namespace mbk::ceres_backend {

/// Weighted pixel residual w (proj(X) - q) as a function of every camera parameter and the point.
struct camera_point_reprojection_cost {
  Vec2<double> observed;
  double weight = 1.0;

  template <class J>
  bool operator()(const J* rvec, const J* tvec, const J* intrinsics, const J* distortion, const J* point, J* residual) const {
    const Mat3<J> R = rodrigues_to_matrix<J>(Vec3<J>(rvec[0], rvec[1], rvec[2]));
    const camera_intrinsics<J> K{intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3], J(0)};
    lens_distortion<J> D;
    for (std::size_t i = 0; i < 5; ++i) D.coeffs[i] = distortion[i];
    const Vec3<J> X(point[0], point[1], point[2]);
    const Vec3<J> Xc = R * X + Vec3<J>(tvec[0], tvec[1], tvec[2]);
    if (!(Xc.z() > J(0))) return false;  // behind the camera: Ceres rejects the step
    const Vec2<J> u = project_point<J, J>(R, Vec3<J>(tvec[0], tvec[1], tvec[2]), K, D, X);
    residual[0] = J(weight) * (u.x() - J(observed.x()));
    residual[1] = J(weight) * (u.y() - J(observed.y()));
    return true;
  }
};

struct ceres_bundle_adjustment_options {
  int threads = 1;
  ::ceres::LinearSolverType linear_solver = ::ceres::DENSE_SCHUR;  ///< the camera system is small and dense
};

[[nodiscard]] inline ::ceres::LossFunction* make_loss(const optim::robust_loss& loss) {
  switch (loss.kind) {
    case optim::loss_kind::trivial: return nullptr;
    case optim::loss_kind::huber: return new ::ceres::HuberLoss(loss.scale);
    case optim::loss_kind::soft_l1: return new ::ceres::SoftLOneLoss(loss.scale);
    case optim::loss_kind::cauchy: return new ::ceres::CauchyLoss(loss.scale);
  }
  return nullptr;
}

/// calibration::bundle_adjust with Ceres. Skew is held at 0 (Ceres' model has none; a camera with
/// skew is an invalid_argument when intrinsics are refined).
inline result<calibration::bundle_adjustment_report, calibration::bundle_adjustment_status> bundle_adjust(
    CameraSet& cameras, RowsX3<double>& points, std::span<const calibration::observation> obs,
    const calibration::bundle_adjustment_options& opt = {}, const ceres_bundle_adjustment_options& copt = {}) {
  using calibration::bundle_adjustment_status;
  result<calibration::bundle_adjustment_report, bundle_adjustment_status> out;
  calibration::bundle_adjustment_report& rep = out.value;
  const calibration::bundle_adjustment_setup setup = calibration::begin_bundle_adjustment(cameras, points, obs, opt, rep);
  if (setup.used.empty()) {
    out.status = bundle_adjustment_status::too_few_observations;
    return out;
  }
  for (const Camera& c : cameras)
    MBK_EXPECTS(c.intrinsics().skew == 0.0, "camera " + c.name() + " skew", c.intrinsics().skew,
                "expected 0 (the Ceres bundle adjustment has no skew parameter)");

  // Parameter blocks (stable addresses: sized once).
  const std::size_t nc = cameras.size();
  std::vector<std::array<double, 3>> r(nc), t(nc);
  std::vector<std::array<double, 4>> K(nc);
  std::vector<std::array<double, 5>> D(nc);
  for (std::size_t j = 0; j < nc; ++j) {
    const Camera& c = cameras[j];
    for (int k = 0; k < 3; ++k) {
      r[j][static_cast<std::size_t>(k)] = c.rotation_vector()[k];
      t[j][static_cast<std::size_t>(k)] = c.translation()[k];
    }
    K[j] = {c.intrinsics().fx, c.intrinsics().fy, c.intrinsics().cx, c.intrinsics().cy};
    D[j] = c.distortion().coeffs;
  }
  std::vector<double> X(static_cast<std::size_t>(points.size()));
  for (index_t i = 0; i < points.rows(); ++i)
    for (int k = 0; k < 3; ++k) X[static_cast<std::size_t>(3 * i + k)] = points(i, k);

  ::ceres::Problem::Options popt;
  popt.loss_function_ownership = ::ceres::TAKE_OWNERSHIP;
  ::ceres::Problem problem(popt);
  std::vector<char> point_added(static_cast<std::size_t>(points.rows()), 0), camera_added(nc, 0);
  for (std::size_t k : setup.used) {
    const calibration::observation& o = obs[k];
    const auto j = static_cast<std::size_t>(o.camera);
    auto* cost = new ::ceres::AutoDiffCostFunction<camera_point_reprojection_cost, 2, 3, 3, 4, 5, 3>(
        new camera_point_reprojection_cost{o.pixel, o.weight});
    problem.AddResidualBlock(cost, make_loss(opt.loss), r[j].data(), t[j].data(), K[j].data(), D[j].data(),
                             X.data() + 3 * o.point);
    point_added[static_cast<std::size_t>(o.point)] = 1;
    camera_added[j] = 1;
  }
  for (std::size_t j = 0; j < nc; ++j) {
    if (!camera_added[j]) continue;  // no observation: not in the problem, left as it is
    if (!opt.refine_extrinsics || static_cast<index_t>(j) == opt.reference_camera) {
      problem.SetParameterBlockConstant(r[j].data());
      problem.SetParameterBlockConstant(t[j].data());
    }
    if (!opt.refine_intrinsics) problem.SetParameterBlockConstant(K[j].data());
    if (!opt.refine_distortion) {
      problem.SetParameterBlockConstant(D[j].data());
    } else if (cameras[j].distortion().count == 4) {
      problem.SetManifold(D[j].data(), new ::ceres::SubsetManifold(5, {4}));  // k3 stays 0
    }
  }
  if (!opt.refine_points)
    for (index_t i = 0; i < points.rows(); ++i)
      if (point_added[static_cast<std::size_t>(i)]) problem.SetParameterBlockConstant(X.data() + 3 * i);

  ::ceres::Solver::Options so;
  so.linear_solver_type = copt.linear_solver;
  so.num_threads = copt.threads;
  so.max_num_iterations = opt.solver.max_iterations;
  so.function_tolerance = opt.solver.cost_tolerance;
  so.gradient_tolerance = opt.solver.gradient_tolerance;
  so.parameter_tolerance = opt.solver.step_tolerance;
  so.initial_trust_region_radius = 1.0 / opt.solver.initial_lambda;
  so.logging_type = ::ceres::SILENT;
  ::ceres::Solver::Summary summary;
  ::ceres::Solve(so, &problem, &summary);

  rep.solver.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  rep.solver.evaluations = summary.num_residual_evaluations;
  rep.solver.initial_cost = summary.initial_cost;
  rep.solver.final_cost = summary.final_cost;
  rep.solver.status = summary.termination_type == ::ceres::CONVERGENCE      ? optim::lm_status::ok
                      : summary.termination_type == ::ceres::NO_CONVERGENCE ? optim::lm_status::max_iterations
                                                                            : optim::lm_status::stalled;
  if (!summary.IsSolutionUsable()) {
    out.status = bundle_adjustment_status::solver_failed;
    return out;
  }
  for (std::size_t j = 0; j < nc; ++j) {
    if (!camera_added[j]) continue;
    Camera& c = cameras[j];
    c.set_pose(Vec3<double>(r[j][0], r[j][1], r[j][2]), Vec3<double>(t[j][0], t[j][1], t[j][2]));
    c.set_intrinsics({K[j][0], K[j][1], K[j][2], K[j][3], 0.0});
    lens_distortion<double> dist = c.distortion();
    dist.coeffs = D[j];
    c.set_distortion(dist);
  }
  for (index_t i = 0; i < points.rows(); ++i)
    if (point_added[static_cast<std::size_t>(i)])
      for (int k = 0; k < 3; ++k) points(i, k) = X[static_cast<std::size_t>(3 * i + k)];
  calibration::end_bundle_adjustment(cameras, points, obs, opt, setup, rep);
  return out;
}

}  // namespace mbk::ceres_backend
