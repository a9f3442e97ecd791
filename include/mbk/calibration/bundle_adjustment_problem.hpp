#pragma once
// The bundle-adjustment problem shared by both solvers (the Eigen one in
// calibration/bundle_adjustment.hpp, the Ceres one in ceres/bundle_adjustment.hpp): observations,
// options, validation, the reprojection report and the gauge.
//
// Problem (method.md section 1, as anipose refines a calibration from a capture): cameras j with
// pose (R_j, t_j), intrinsics and distortion, world points X_i, and observations q_o of point i(o)
// in camera j(o) with weight w_o. Minimise
//   F = 1/2 sum_o rho( w_o^2 |proj_j(o)(X_i(o)) - q_o|^2 )
// over the poses (and optionally intrinsics / distortion) and the points, rho a robust loss
// (optim/robust_loss.hpp) whose scale is in pixels.
//
// Gauge. Reprojection errors do not change when the whole scene (cameras and points) is moved by a
// similarity, so the problem has 7 free directions. The pose of `reference_camera` is held fixed
// (6 of them: the world frame stays the calibration's, e.g. the board's) and the scale is restored
// afterwards: points and camera centres are scaled about the reference camera's centre so that the
// mean distance of the other centres to it is the initial one (the Marquardt damping keeps the
// normal equations regular along the free scale direction meanwhile).

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "mbk/camera/camera_set.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/optim/levenberg_marquardt.hpp"
#include "mbk/optim/robust_loss.hpp"

namespace mbk::calibration {

/// Point `point` seen at `pixel` by camera `camera`. A non-finite pixel or a zero weight is a
/// missing observation (skipped).
struct observation {
  index_t camera = 0;
  index_t point = 0;
  Vec2<double> pixel = Vec2<double>::Constant(std::numeric_limits<double>::quiet_NaN());
  double weight = 1.0;  ///< multiplies the residual (e.g. the detection confidence)
};

struct bundle_adjustment_options {
  bool refine_extrinsics = true;   ///< R, t of every camera but reference_camera
  bool refine_intrinsics = false;  ///< fx, fy, cx, cy of every camera
  bool refine_distortion = false;  ///< the Brown-Conrady coefficients the camera has (4 or 5)
  bool refine_points = true;
  index_t reference_camera = 0;  ///< its pose is the gauge (held fixed)
  bool keep_scale = true;        ///< restore the scale of the initial calibration afterwards
  optim::robust_loss loss{optim::loss_kind::huber, 4.0};
  optim::lm_options solver{.max_iterations = 100, .initial_lambda = 1e-3, .gradient_tolerance = 1e-10,
                           .step_tolerance = 1e-10, .cost_tolerance = 1e-10};
};

/// Pixel distances |proj(X) - q| (unweighted, before the loss) of a set of observations.
struct reprojection_statistics {
  index_t observations = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double rms = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

struct camera_reprojection_report {
  std::string camera;
  reprojection_statistics before, after;
};

struct bundle_adjustment_report {
  std::vector<camera_reprojection_report> cameras;  ///< in the camera set's order
  reprojection_statistics before, after;            ///< all used observations
  index_t used_observations = 0;
  /// Missing observations, points behind their camera at the start, and points seen by fewer than
  /// two cameras (their depth is not observable): left out of the problem and of the statistics.
  index_t unused_observations = 0;
  optim::lm_summary solver;  ///< status, iterations, cost before (initial_cost) and after
};

enum class bundle_adjustment_status {
  ok,
  too_few_observations,  ///< no point is seen by two cameras
  solver_failed,         ///< the solver could not evaluate the start point or diverged
};

namespace detail {

[[nodiscard]] inline reprojection_statistics statistics_of(std::vector<double> e) {
  reprojection_statistics s;
  s.observations = static_cast<index_t>(e.size());
  if (e.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double v : e) {
    sum += v;
    sum2 += v * v;
  }
  s.mean = sum / double(e.size());
  s.rms = std::sqrt(sum2 / double(e.size()));
  s.max = *std::max_element(e.begin(), e.end());
  const auto mid = e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2);
  std::nth_element(e.begin(), mid, e.end());
  s.median = e.size() % 2 ? *mid : 0.5 * (*mid + *std::max_element(e.begin(), mid));
  return s;
}

}  // namespace detail

/// Checks indices, weights, options and camera models; throws mbk::invalid_argument.
inline void validate_bundle_adjustment(const CameraSet& cameras, const RowsX3<double>& points,
                                       std::span<const observation> obs, const bundle_adjustment_options& opt) {
  opt.loss.validate();
  MBK_EXPECTS(!cameras.empty(), "cameras", 0, "expected at least one camera");
  MBK_EXPECTS(opt.reference_camera >= 0 && opt.reference_camera < static_cast<index_t>(cameras.size()),
              "reference_camera", opt.reference_camera, "expected a camera index");
  for (const Camera& c : cameras)
    MBK_EXPECTS(!c.fisheye(), "camera " + c.name(), "fisheye",
                "bundle adjustment supports the Brown-Conrady (pinhole) model only");
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const observation& o = obs[k];
    MBK_EXPECTS(o.camera >= 0 && o.camera < static_cast<index_t>(cameras.size()), "observation " + std::to_string(k) + " camera",
                o.camera, "expected a camera index below " + std::to_string(cameras.size()));
    MBK_EXPECTS(o.point >= 0 && o.point < points.rows(), "observation " + std::to_string(k) + " point", o.point,
                "expected a point index below " + std::to_string(points.rows()));
    MBK_EXPECTS(std::isfinite(o.weight) && o.weight >= 0, "observation " + std::to_string(k) + " weight", o.weight,
                "expected a finite weight >= 0");
  }
}

/// The observations the problem uses: present, in front of their camera at the start, of a
/// finite point seen (so) by at least two distinct cameras. Returns their indices into obs.
[[nodiscard]] inline std::vector<std::size_t> usable_observations(const CameraSet& cameras, const RowsX3<double>& points,
                                                                  std::span<const observation> obs) {
  std::vector<std::size_t> candidate;
  candidate.reserve(obs.size());
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const observation& o = obs[k];
    if (!(o.weight > 0) || !o.pixel.allFinite() || !points.row(o.point).allFinite()) continue;
    const Vec3<double> X = points.row(o.point).transpose();
    const Camera& c = cameras[static_cast<std::size_t>(o.camera)];
    if (!((c.rotation() * X + c.translation()).z() > 0)) continue;
    candidate.push_back(k);
  }
  // Distinct cameras per point: sort candidates by (point, camera).
  std::vector<std::size_t> order = candidate;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return obs[a].point != obs[b].point ? obs[a].point < obs[b].point : obs[a].camera < obs[b].camera;
  });
  std::vector<char> keep(obs.size(), 0);
  for (std::size_t begin = 0; begin < order.size();) {
    std::size_t end = begin;
    int cams = 0;
    while (end < order.size() && obs[order[end]].point == obs[order[begin]].point) {
      if (end == begin || obs[order[end]].camera != obs[order[end - 1]].camera) ++cams;
      ++end;
    }
    if (cams >= 2)
      for (std::size_t k = begin; k < end; ++k) keep[order[k]] = 1;
    begin = end;
  }
  std::vector<std::size_t> used;
  for (std::size_t k : candidate)
    if (keep[k]) used.push_back(k);
  return used;
}

/// Per-camera and overall statistics of the used observations.
inline void report_reprojection(const CameraSet& cameras, const RowsX3<double>& points, std::span<const observation> obs,
                                std::span<const std::size_t> used, bool after, bundle_adjustment_report& report) {
  if (report.cameras.size() != cameras.size()) {
    report.cameras.assign(cameras.size(), {});
    for (std::size_t j = 0; j < cameras.size(); ++j) report.cameras[j].camera = cameras[j].name();
  }
  std::vector<std::vector<double>> per_camera(cameras.size());
  std::vector<double> all;
  all.reserve(used.size());
  for (std::size_t k : used) {
    const observation& o = obs[k];
    const double e = cameras[static_cast<std::size_t>(o.camera)].reprojection_error(points.row(o.point).transpose(), o.pixel);
    per_camera[static_cast<std::size_t>(o.camera)].push_back(e);
    all.push_back(e);
  }
  for (std::size_t j = 0; j < cameras.size(); ++j)
    (after ? report.cameras[j].after : report.cameras[j].before) = detail::statistics_of(std::move(per_camera[j]));
  (after ? report.after : report.before) = detail::statistics_of(std::move(all));
}

/// Mean distance of the camera centres to the reference camera's centre.
[[nodiscard]] inline double camera_spread(const CameraSet& cameras, index_t reference) {
  const Vec3<double> c0 = cameras[static_cast<std::size_t>(reference)].position();
  double sum = 0;
  int n = 0;
  for (std::size_t j = 0; j < cameras.size(); ++j)
    if (static_cast<index_t>(j) != reference) {
      sum += (cameras[j].position() - c0).norm();
      ++n;
    }
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

/// Scales the scene about the reference camera's centre so that camera_spread() is `spread`
/// (the similarity leaves every reprojection unchanged). No-op when either spread is not positive.
inline void restore_scale(CameraSet& cameras, RowsX3<double>& points, index_t reference, double spread) {
  const double now = camera_spread(cameras, reference);
  if (!(now > 0) || !(spread > 0) || !std::isfinite(now / spread)) return;
  const double s = spread / now;
  const Vec3<double> c0 = cameras[static_cast<std::size_t>(reference)].position();
  for (Camera& c : cameras) {
    const Vec3<double> C = c0 + s * (c.position() - c0);
    c.set_pose(c.rotation_vector(), -(c.rotation() * C));  // t = -R C
  }
  for (index_t i = 0; i < points.rows(); ++i)
    if (points.row(i).allFinite()) points.row(i) = (c0 + s * (points.row(i).transpose() - c0)).transpose();
}

/// What both solvers do before solving: validate, pick the usable observations, report the
/// errors before, record the scale. `used` is empty when there is nothing to solve.
struct bundle_adjustment_setup {
  std::vector<std::size_t> used;  ///< indices into the observations
  double initial_spread = std::numeric_limits<double>::quiet_NaN();
};

[[nodiscard]] inline bundle_adjustment_setup begin_bundle_adjustment(const CameraSet& cameras, const RowsX3<double>& points,
                                                                     std::span<const observation> obs,
                                                                     const bundle_adjustment_options& opt,
                                                                     bundle_adjustment_report& report) {
  validate_bundle_adjustment(cameras, points, obs, opt);
  bundle_adjustment_setup setup;
  setup.used = usable_observations(cameras, points, obs);
  report.used_observations = static_cast<index_t>(setup.used.size());
  report.unused_observations = static_cast<index_t>(obs.size() - setup.used.size());
  report_reprojection(cameras, points, obs, setup.used, false, report);
  setup.initial_spread = camera_spread(cameras, opt.reference_camera);
  return setup;
}

/// What both solvers do once the refined values are written back: restore the scale, report the
/// errors after.
inline void end_bundle_adjustment(CameraSet& cameras, RowsX3<double>& points, std::span<const observation> obs,
                                  const bundle_adjustment_options& opt, const bundle_adjustment_setup& setup,
                                  bundle_adjustment_report& report) {
  if (opt.keep_scale && opt.refine_extrinsics) restore_scale(cameras, points, opt.reference_camera, setup.initial_spread);
  report_reprojection(cameras, points, obs, setup.used, true, report);
}

}  // namespace mbk::calibration
