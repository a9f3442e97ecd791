#pragma once
// Non-linear refinement of a triangulated point on its reprojection error, with Ceres (target
// mbk::ceres): minimises  sum_c w_c^2 |project_c(X) - q_c|^2  over the cameras of a kept set,
// through the full camera model (distortion included), starting from the DLT point. The DLT
// minimises an algebraic error that weights views by their depth; this is the geometric error
// (Hartley & Zisserman Sec. 12.3, the "gold standard" for a point with known cameras).
// Cameras are held fixed: each residual is mbk::ceres_backend::reprojection_cost with its
// rotation and translation blocks set constant.

#include <ceres/ceres.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <ranges>
#include <vector>

#include "mbk/camera/pinhole_camera.hpp"
#include "mbk/ceres/reprojection_cost.hpp"
#include "mbk/core/error.hpp"
#include "mbk/triangulation/observation.hpp"

namespace mbk::ceres_backend {

struct point_refinement_options {
  bool weighted = true;     ///< residuals scaled by the confidences (as the DLT rows)
  int max_iterations = 50;
  /// Ceres' stopping tolerances, tighter than its defaults (1e-6, 1e-8, 1e-10) so that an exact
  /// answer is reached to rounding: a point is 3 unknowns, iterations are cheap.
  double function_tolerance = 1e-16;
  double parameter_tolerance = 1e-14;
  double gradient_tolerance = 1e-16;
};

struct point_refinement {
  Vec3<double> position = Vec3<double>::Constant(missing<double>());
  /// RMS of the residuals at the start and at the end: pixels when unweighted, pixels times
  /// confidence otherwise.
  double initial_rms = missing<double>();
  double final_rms = missing<double>();
  int iterations = 0;
  bool converged = false;  ///< Ceres reported convergence
};

/// Refines `initial` using the cameras c with bit c set in `cameras_used` (and a usable
/// observation). Fewer than 2 such cameras, or a non-finite start, leave the point unrefined
/// (converged == false, position == initial).
template <std::ranges::random_access_range Cams, ObservationRange Obs>
  requires std::convertible_to<std::ranges::range_reference_t<Cams>, const Camera&>
[[nodiscard]] point_refinement refine_point(const Cams& cams, const Obs& observations, std::uint64_t cameras_used,
                                            const Vec3<double>& initial, const point_refinement_options& opt = {}) {
  MBK_EXPECTS(std::ranges::size(cams) == std::ranges::size(observations), "observations", std::ranges::size(observations),
              "expected one observation per camera");
  point_refinement out;
  out.position = initial;
  if (!initial.allFinite()) return out;
  const auto n = static_cast<int>(std::ranges::size(cams));
  std::vector<Vec3<double>> r(static_cast<std::size_t>(n)), t(static_cast<std::size_t>(n));
  ::ceres::Problem problem;
  int used = 0;
  for (int c = 0; c < n && c < 64; ++c) {
    if (!((cameras_used >> c) & 1u)) continue;
    const Camera& cam = cams[static_cast<std::size_t>(c)];
    const auto o = to_observation(observations[static_cast<std::size_t>(c)]);
    if (!usable(o, 0.0)) continue;
    r[static_cast<std::size_t>(c)] = cam.rotation_vector();
    t[static_cast<std::size_t>(c)] = cam.translation();
    problem.AddResidualBlock(reprojection_cost::create(cam, {o.x, o.y}, opt.weighted ? o.confidence : 1.0), nullptr,
                             r[static_cast<std::size_t>(c)].data(), t[static_cast<std::size_t>(c)].data(),
                             out.position.data());
    problem.SetParameterBlockConstant(r[static_cast<std::size_t>(c)].data());
    problem.SetParameterBlockConstant(t[static_cast<std::size_t>(c)].data());
    ++used;
  }
  if (used < 2) return out;
  ::ceres::Solver::Options options;
  options.linear_solver_type = ::ceres::DENSE_QR;
  options.max_num_iterations = opt.max_iterations;
  options.function_tolerance = opt.function_tolerance;
  options.parameter_tolerance = opt.parameter_tolerance;
  options.gradient_tolerance = opt.gradient_tolerance;
  options.logging_type = ::ceres::SILENT;
  ::ceres::Solver::Summary summary;
  ::ceres::Solve(options, &problem, &summary);
  const double residuals = 2.0 * used;
  out.initial_rms = std::sqrt(2.0 * summary.initial_cost / residuals);
  out.final_rms = std::sqrt(2.0 * summary.final_cost / residuals);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ::ceres::CONVERGENCE;
  return out;
}

}  // namespace mbk::ceres_backend
