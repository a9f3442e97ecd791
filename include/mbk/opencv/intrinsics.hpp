#pragma once
// Intrinsic calibration from checkerboard views (target mbk::opencv): Zhang's method as
// cv::calibrateCamera implements it (closed-form initialisation from the board homographies, then
// Levenberg-Marquardt on the reprojection error of every corner), with OpenCV's camera model
// (fx, fy, cx, cy, k1 k2 p1 p2 [k3]; method.md section 1).
//
// Outlier views. A view whose corners were mis-detected, or whose image is blurred, raises the
// error of every view because it pulls the shared intrinsics. After each calibration the worst
// view is rejected when its RMS reprojection error exceeds both `max_view_rms` pixels and
// `outlier_factor` times the median view RMS, and the calibration is run again without it; one
// view at a time (the worst one may be the only bad one), never below `min_views` views.
//
// Per-view RMS is sqrt(sum_i |q_i - proj(P_i)|^2 / n) over the n corners of the view, and the
// overall RMS the same over all corners of the kept views: the figures cv::calibrateCamera
// reports.
//
// Views. A checkerboard view (board_view) has every corner of the board; a point_view has its own
// planar object points (z = 0), e.g. the corners of a partly visible ChArUco board
// (charuco_detection.hpp). Both go through the same calibration and rejection.

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "mbk/calibration/chessboard.hpp"
#include "mbk/camera/pinhole_camera.hpp"
#include "mbk/core/median.hpp"
#include "mbk/core/result.hpp"
#include "mbk/opencv/convert.hpp"

namespace mbk::opencv {

/// The corners of one board seen in one image.
struct board_view {
  std::string name;        ///< e.g. the image file name, used in reports
  RowsX2<double> corners;  ///< board.corners() pixels, row by row
};

/// Points of one planar target (board frame, z = 0) seen in one image: the corners it shows.
struct point_view {
  std::string name;        ///< e.g. the image file name, used in reports
  RowsX3<double> object;   ///< board-frame metres, z = 0
  RowsX2<double> pixels;   ///< one row per object point
};

struct intrinsics_options {
  int distortion_coefficients = 5;   ///< 5: k1 k2 p1 p2 k3; 4: k3 held at 0
  bool fix_aspect_ratio = false;     ///< fx = fy
  bool zero_tangent = false;         ///< p1 = p2 = 0
  bool fix_principal_point = false;  ///< principal point at the image centre
  bool reject_outliers = true;
  double max_view_rms = 1.0;   ///< pixels: a view below this is never an outlier
  double outlier_factor = 3.0; ///< ... nor one below this times the median view RMS
  int min_views = 3;           ///< fewer views than this: too_few_views
};

struct view_report {
  std::string name;
  double rms = std::numeric_limits<double>::quiet_NaN();  ///< final calibration, or when rejected
  bool rejected = false;
  Vec3<double> rvec = Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());  ///< board -> camera
  Vec3<double> tvec = Vec3<double>::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct intrinsics_calibration {
  Camera camera;                                          ///< identity pose
  double rms = std::numeric_limits<double>::quiet_NaN();  ///< over the kept views' corners
  std::vector<view_report> views;                         ///< in input order
  /// Standard deviations of fx, fy, cx, cy, k1, k2, p1, p2, k3 as cv::calibrateCamera estimates
  /// them (0 for parameters held fixed).
  Eigen::Matrix<double, 9, 1> stddev = Eigen::Matrix<double, 9, 1>::Constant(std::numeric_limits<double>::quiet_NaN());
  [[nodiscard]] int kept_views() const {
    return static_cast<int>(std::count_if(views.begin(), views.end(), [](const view_report& v) { return !v.rejected; }));
  }
};

enum class intrinsics_status {
  ok,
  too_few_views,  ///< fewer than min_views views (before or after outlier rejection)
  solver_failed,  ///< OpenCV rejected the data (degenerate views) or returned non-finite values
};

namespace detail {
[[nodiscard]] inline double median(std::vector<double> v) { return median_in_place(v); }
}  // namespace detail

/// Calibrates one camera from planar point views of images of `image_size` (width, height)
/// pixels. Throws mbk::invalid_argument when a view has fewer than 4 points, object and pixel
/// rows differ, or options are out of range; data-dependent failures are a status.
[[nodiscard]] inline result<intrinsics_calibration, intrinsics_status> calibrate_intrinsics(
    std::span<const point_view> views, cv::Size image_size, std::string camera_name, const intrinsics_options& opt = {}) {
  MBK_EXPECTS(opt.distortion_coefficients == 4 || opt.distortion_coefficients == 5, "distortion_coefficients",
              opt.distortion_coefficients, "expected 4 (k1 k2 p1 p2) or 5 (k1 k2 p1 p2 k3)");
  MBK_EXPECTS(image_size.width > 0 && image_size.height > 0, "image_size",
              std::to_string(image_size.width) + "x" + std::to_string(image_size.height), "expected positive dimensions");
  MBK_EXPECTS(opt.min_views >= 1, "min_views", opt.min_views, "expected >= 1");
  for (const point_view& v : views) {
    MBK_EXPECTS(v.object.rows() == v.pixels.rows(), "pixels of view " + v.name, v.pixels.rows(),
                "expected one per object point (" + std::to_string(v.object.rows()) + ")");
    MBK_EXPECTS(v.object.rows() >= 4, "points of view " + v.name, v.object.rows(), "expected at least 4");
  }

  result<intrinsics_calibration, intrinsics_status> out;
  auto& cal = out.value;
  for (const point_view& v : views) cal.views.push_back({v.name, std::numeric_limits<double>::quiet_NaN(), false, {}, {}});
  cal.camera = Camera(std::move(camera_name), Vec2<double>(image_size.width, image_size.height),
                      {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), 0.0},
                      {}, Vec3<double>::Zero(), Vec3<double>::Zero());

  int flags = 0;
  if (opt.distortion_coefficients == 4) flags |= cv::CALIB_FIX_K3;
  if (opt.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (opt.zero_tangent) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (opt.fix_principal_point) flags |= cv::CALIB_FIX_PRINCIPAL_POINT;

  std::vector<std::size_t> active(views.size());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = i;

  while (true) {
    if (static_cast<int>(active.size()) < opt.min_views) {
      out.status = intrinsics_status::too_few_views;
      return out;
    }
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    obj.reserve(active.size());
    img.reserve(active.size());
    for (std::size_t i : active) {
      obj.push_back(to_cv_points(views[i].object));
      img.push_back(to_cv_points(views[i].pixels));
    }
    cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D = cv::Mat::zeros(1, 5, CV_64F), std_int, std_ext, per_view;
    std::vector<cv::Mat> rvecs, tvecs;
    double rms = 0;
    try {
      rms = cv::calibrateCamera(obj, img, image_size, K, D, rvecs, tvecs, std_int, std_ext, per_view, flags);
    } catch (const cv::Exception&) {
      out.status = intrinsics_status::solver_failed;
      return out;
    }
    Mat3<double> Ke;
    cv::cv2eigen(K, Ke);
    if (!std::isfinite(rms) || !Ke.allFinite() || !cv::checkRange(D)) {
      out.status = intrinsics_status::solver_failed;
      return out;
    }
    std::vector<double> errs(active.size());
    for (std::size_t k = 0; k < active.size(); ++k) errs[k] = per_view.at<double>(static_cast<int>(k));
    const auto worst = static_cast<std::size_t>(std::max_element(errs.begin(), errs.end()) - errs.begin());
    const double threshold = std::max(opt.max_view_rms, opt.outlier_factor * detail::median(errs));
    if (opt.reject_outliers && errs[worst] > threshold && static_cast<int>(active.size()) > opt.min_views) {
      view_report& r = cal.views[active[worst]];
      r.rejected = true;
      r.rms = errs[worst];
      active.erase(active.begin() + static_cast<std::ptrdiff_t>(worst));
      continue;
    }
    // Final calibration: fill the camera and the per-view reports.
    lens_distortion<double> dist;
    dist.count = opt.distortion_coefficients;
    for (int i = 0; i < 5; ++i) dist.coeffs[static_cast<std::size_t>(i)] = D.at<double>(i);
    cal.camera.set_intrinsics(camera_intrinsics<double>::from_matrix(Ke));
    cal.camera.set_distortion(dist);
    cal.rms = rms;
    for (int i = 0; i < 9 && i < static_cast<int>(std_int.total()); ++i) cal.stddev[i] = std_int.at<double>(i);
    for (std::size_t k = 0; k < active.size(); ++k) {
      view_report& r = cal.views[active[k]];
      r.rms = errs[k];
      for (int j = 0; j < 3; ++j) {
        r.rvec[j] = rvecs[k].at<double>(j);
        r.tvec[j] = tvecs[k].at<double>(j);
      }
    }
    return out;
  }
}

/// Calibrates one camera from complete checkerboard views (every corner of `board`, row by row).
/// Throws mbk::invalid_argument when a view does not have board.corners() corners or options are
/// out of range; data-dependent failures are a status.
[[nodiscard]] inline result<intrinsics_calibration, intrinsics_status> calibrate_intrinsics(
    std::span<const board_view> views, const calibration::chessboard& board, cv::Size image_size, std::string camera_name,
    const intrinsics_options& opt = {}) {
  board.validate();
  for (const board_view& v : views)
    MBK_EXPECTS(v.corners.rows() == board.corners(), "corners of view " + v.name, v.corners.rows(),
                "expected " + std::to_string(board.corners()) + " corners");
  const RowsX3<double> object = board.object_points();
  std::vector<point_view> points;
  points.reserve(views.size());
  for (const board_view& v : views) points.push_back({v.name, object, v.corners});
  return calibrate_intrinsics(std::span<const point_view>(points), image_size, std::move(camera_name), opt);
}

}  // namespace mbk::opencv
