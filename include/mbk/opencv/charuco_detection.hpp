#pragma once
// ChArUco board detection (target mbk::opencv, with OpenCV's contrib aruco module): the ArUco
// markers are found (cv::aruco::detectMarkers), then the inner chessboard corners between them are
// interpolated by the local homography of the neighbouring markers and refined by cornerSubPix
// (cv::aruco::interpolateCornersCharuco). Every corner keeps its id, so a partial view (occluded,
// or cut by the image border) gives the corners it shows with their own board-frame points, which
// calibrate_intrinsics (intrinsics.hpp) takes as a point_view.
//
// Availability. The aruco module is in opencv_contrib (Debian: libopencv-contrib-dev, which
// libopencv-dev depends on). Its API changed in OpenCV 4.7 (CharucoBoard::create and Ptr-based
// dictionaries were replaced by constructors and cv::aruco::CharucoDetector); this header uses the
// pre-4.7 API, so MBK_HAVE_CHARUCO is 1 only when <opencv2/aruco/charuco.hpp> exists and OpenCV is
// 4.x with x < 7. Otherwise detect_charuco returns charuco_status::aruco_unavailable and everything
// else still compiles.
//
// A view is usable for calibration when it has at least `min_corners` corners spanning at least
// two rows and two columns of the board (corners on one line give no homography and make
// cv::calibrateCamera fail for all views).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/core/version.hpp>

#include <algorithm>
#include <limits>
#include <set>
#include <vector>

#include "mbk/calibration/charuco.hpp"
#include "mbk/core/result.hpp"
#include "mbk/opencv/chessboard_detection.hpp"
#include "mbk/opencv/convert.hpp"

#if __has_include(<opencv2/aruco/charuco.hpp>) && CV_VERSION_MAJOR == 4 && CV_VERSION_MINOR < 7
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#define MBK_HAVE_CHARUCO 1
#else
#define MBK_HAVE_CHARUCO 0
#endif

namespace mbk::opencv {

/// True when this build can detect ChArUco boards (see the header comment).
inline constexpr bool charuco_available = MBK_HAVE_CHARUCO == 1;

enum class charuco_status {
  ok,
  aruco_unavailable,  ///< built without OpenCV's contrib aruco module (or with its >= 4.7 API)
  empty_image,        ///< the image has no pixels
  no_markers,         ///< no marker of the board's dictionary in the image
  too_few_corners,    ///< fewer than min_corners corners, or all on one row or column
};

[[nodiscard]] constexpr const char* describe(charuco_status s) noexcept {
  switch (s) {
    case charuco_status::ok: return "ok";
    case charuco_status::aruco_unavailable:
      return "this build has no ChArUco support (OpenCV's contrib aruco module with its pre-4.7 API, Debian: "
             "libopencv-contrib-dev)";
    case charuco_status::empty_image: return "the image is empty";
    case charuco_status::no_markers: return "no marker of the board's dictionary found";
    case charuco_status::too_few_corners: return "too few board corners found (or all on one row or column)";
  }
  return "unknown status";
}

struct charuco_options {
  int min_corners = 6;  ///< fewer corners: too_few_corners
  int min_markers = 2;  ///< adjacent markers a corner needs to be interpolated (OpenCV's minMarkers)
  /// Let refineDetectedMarkers look for the board's markers that the first pass missed.
  bool refine_markers = true;
  int max_subpix_window = 11;    ///< upper bound of the cornerSubPix half window (pixels)
  int subpix_iterations = 30;    ///< cornerSubPix stopping rule (count) ...
  double subpix_epsilon = 1e-3;  ///< ... or corner displacement below this (pixels)
};

struct charuco_corners {
  std::vector<int> ids;         ///< corner ids (calibration::charuco_board), increasing
  RowsX2<double> corners;       ///< pixels, one row per id
  RowsX3<double> object_points; ///< board-frame metres, one row per id
  int markers = 0;              ///< markers of the board found in the image
};

#if MBK_HAVE_CHARUCO
namespace detail {
[[nodiscard]] inline cv::Ptr<cv::aruco::CharucoBoard> make_charuco_board(const calibration::charuco_board& b) {
  return cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y, static_cast<float>(b.square), static_cast<float>(b.marker),
                                         cv::aruco::getPredefinedDictionary(calibration::aruco_dictionary_id(b.dictionary)));
}
}  // namespace detail
#endif

/// Finds the inner corners of `board` in `image` (any of 1/3/4 channels, 8 or 16 bits). Throws
/// mbk::invalid_argument for an invalid board (e.g. an unknown dictionary name); what the image
/// shows is a status.
[[nodiscard]] inline result<charuco_corners, charuco_status> detect_charuco(const cv::Mat& image,
                                                                           const calibration::charuco_board& board,
                                                                           const charuco_options& opt = {}) {
  board.validate();
  MBK_EXPECTS(opt.min_corners >= 4, "min_corners", opt.min_corners, "expected >= 4");
  MBK_EXPECTS(opt.min_markers >= 1, "min_markers", opt.min_markers, "expected >= 1");
  result<charuco_corners, charuco_status> out;
#if !MBK_HAVE_CHARUCO
  (void)image;
  out.status = charuco_status::aruco_unavailable;
  return out;
#else
  if (image.empty()) {
    out.status = charuco_status::empty_image;
    return out;
  }
  const cv::Mat grey = to_grey8(image);
  const auto cv_board = detail::make_charuco_board(board);
  std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
  std::vector<int> marker_ids;
  const auto params = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(grey, cv_board->dictionary, marker_corners, marker_ids, params, rejected);
  if (opt.refine_markers && !marker_ids.empty())
    cv::aruco::refineDetectedMarkers(grey, cv_board, marker_corners, marker_ids, rejected);
  // Markers of the dictionary that are not on this board (another board in view) are ignored.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < marker_ids.size(); ++i)
    if (marker_ids[i] < board.markers()) {
      marker_ids[kept] = marker_ids[i];
      marker_corners[kept++] = marker_corners[i];
    }
  marker_ids.resize(kept);
  marker_corners.resize(kept);
  out.value.markers = static_cast<int>(kept);
  if (kept == 0) {
    out.status = charuco_status::no_markers;
    return out;
  }
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, cv_board, corners, ids, cv::noArray(), cv::noArray(),
                                       opt.min_markers);
  if (!corners.empty()) {
    // The half window must not reach the markers, whose edges are (square - marker) / 2 from
    // the corner along each axis: 0.8 of that gap in pixels, estimated from the smallest marker
    // side found, at most max_subpix_window.
    double side = std::numeric_limits<double>::infinity();
    for (const auto& m : marker_corners)
      for (std::size_t j = 0; j < 4; ++j) side = std::min(side, double(cv::norm(m[j] - m[(j + 1) % 4])));
    const double gap = side * (board.square - board.marker) / (2 * board.marker);
    const int win = std::clamp(static_cast<int>(0.8 * gap), 2, std::max(2, opt.max_subpix_window));
    cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, opt.subpix_iterations, opt.subpix_epsilon));
  }
  // Sort by id so that views compare row by row.
  std::vector<std::size_t> order(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  const auto n = static_cast<index_t>(ids.size());
  out.value.corners.resize(n, 2);
  out.value.object_points.resize(n, 3);
  std::set<int> cols, rows;
  for (index_t k = 0; k < n; ++k) {
    const std::size_t i = order[static_cast<std::size_t>(k)];
    out.value.ids.push_back(ids[i]);
    out.value.corners.row(k) << double(corners[i].x), double(corners[i].y);
    out.value.object_points.row(k) = board.corner_point(ids[i]).transpose();
    cols.insert(ids[i] % (board.squares_x - 1));
    rows.insert(ids[i] / (board.squares_x - 1));
  }
  if (n < opt.min_corners || cols.size() < 2 || rows.size() < 2) out.status = charuco_status::too_few_corners;
  return out;
#endif
}

}  // namespace mbk::opencv
