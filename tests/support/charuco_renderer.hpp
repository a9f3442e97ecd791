#pragma once
// Synthetic ChArUco photographs with exactly known cameras (needs MBK_HAVE_CHARUCO). The texture
// is cv::aruco's own drawing of the board (CharucoBoard::draw) at an integer number of texels per
// square and per marker cell, so square edges and marker cells fall on texel boundaries and the
// texture is exact, with one square of white paper around it; it is then seen through the true
// camera by render_plane (board_renderer.hpp). An occluder lying on the board (a grey band
// covering the squares left of a board-frame abscissa) makes partial views whose hidden corners
// are known.
//
// Layout checked on OpenCV 4.6: draw() puts square (i, j) at texels [i t, (i + 1) t) x
// [j t, (j + 1) t) with no flip, so board point (a, b) is texel (a k - 0.5, b k - 0.5), k = t / s,
// before the paper margin.

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "board_renderer.hpp"
#include "mbk/calibration/charuco.hpp"
#include "mbk/opencv/charuco_detection.hpp"

namespace mbk::test {

class charuco_renderer {
 public:
  /// `texels_per_square` must make the marker margin (square - marker) / 2 and the marker cells an
  /// integer number of texels; the constructor checks it.
  charuco_renderer(const calibration::charuco_board& b, int texels_per_square) : board_(b), tps_(texels_per_square) {
    b.validate();
    const double k = tps_ / b.square;
    const double margin = (b.square - b.marker) / 2 * k;
    if (std::abs(margin - std::round(margin)) > 1e-6) throw std::invalid_argument("charuco_renderer: marker margin not on texels");
    cv::Mat drawn;
    opencv::detail::make_charuco_board(b)->draw(cv::Size(b.squares_x * tps_, b.squares_y * tps_), drawn, 0, 1);
    // Photograph-like contrast (as board_renderer): black 25, white 235.
    drawn.convertTo(drawn, CV_8U, (235.0 - 25.0) / 255.0, 25.0);
    cv::copyMakeBorder(drawn, texture_, tps_, tps_, tps_, tps_, cv::BORDER_CONSTANT, cv::Scalar(235));
  }

  [[nodiscard]] Eigen::Vector2d texel(double a, double b) const {
    const double k = tps_ / board_.square;
    return {a * k + tps_ - 0.5, b * k + tps_ - 0.5};
  }

  /// Image of the board at pose (rvec, tvec) board -> camera through `cam`; with `occlude_below`
  /// set, the board left of that abscissa (metres, board frame) is covered by a grey band.
  [[nodiscard]] cv::Mat render(const Camera& cam, const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec, std::mt19937& rng,
                               double occlude_below = -1e9) const {
    cv::Mat tex = texture_;
    if (occlude_below > -1e8) {
      tex = texture_.clone();
      const int cut = std::clamp(static_cast<int>(std::lround(texel(occlude_below, 0).x() + 0.5)), 0, tex.cols);
      if (cut > 0) tex(cv::Rect(0, 0, cut, tex.rows)).setTo(120);
    }
    return render_plane(tex, [this](double a, double b) { return texel(a, b); }, cam, rvec, tvec, rng, 0.6, 2.0);
  }

  /// The pose of the ChArUco frame (origin one square before corner 0) from the pose (r, t) of
  /// the equivalent checkerboard (board_.inner_chessboard(), origin on corner 0). That
  /// checkerboard's squares and paper margin cover the ChArUco board's, so board_renderer's poses
  /// of it (random_pose, turned_pose) fit this board in the image too.
  [[nodiscard]] std::pair<Eigen::Vector3d, Eigen::Vector3d> from_inner(const Eigen::Vector3d& r, const Eigen::Vector3d& t) const {
    return {r, t - rodrigues_to_matrix<double>(r) * Eigen::Vector3d(board_.square, board_.square, 0)};
  }

  /// A random pose with the whole board and its paper margin in the image (see from_inner).
  [[nodiscard]] std::pair<Eigen::Vector3d, Eigen::Vector3d> random_pose(const Camera& cam, std::mt19937& rng, double min_dist,
                                                                       double max_dist, double max_tilt = 0.6) const {
    const auto [r, t] = board_renderer(board_.inner_chessboard()).random_pose(cam, rng, min_dist, max_dist, max_tilt);
    return from_inner(r, t);
  }

  /// `n` images of the board through `cam` at random_pose()s 0.3 to 0.5 m away, every other one
  /// (odd indices) with the squares left of 1.5 to 3.5 squares covered: partial views.
  [[nodiscard]] std::vector<cv::Mat> render_views(const Camera& cam, std::mt19937& rng, int n) const {
    std::vector<cv::Mat> out;
    for (int i = 0; i < n; ++i) {
      const auto [r, t] = random_pose(cam, rng, 0.3, 0.5);
      const double cut = i % 2 == 1 ? uniform(rng, 1.5, 3.5) * board_.square : -1e9;
      out.push_back(render(cam, r, t, rng, cut));
    }
    return out;
  }

  /// True pixel of inner corner `id` at pose (rvec, tvec).
  [[nodiscard]] Eigen::Vector2d true_corner(const Camera& cam, const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec,
                                            int id) const {
    Camera posed = cam;
    posed.set_pose(rvec, tvec);
    return posed.project(board_.corner_point(id));
  }

 private:
  calibration::charuco_board board_;
  int tps_;
  cv::Mat texture_;
};

}  // namespace mbk::test
