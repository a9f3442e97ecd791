#pragma once
// Synthetic checkerboard photographs with exactly known cameras, for testing detection and
// calibration end to end. The board texture has an integer number of texels per square, the
// square edges falling on texel boundaries, so the texture itself is exact; every output pixel q
// is looked up through the true camera: q -> undistorted pixel (mbk's undistortion, checked
// against cv::undistortPoints in test_opencv_camera.cpp) -> board plane (inverse homography
// K [r1 r2 t]) -> texel, bilinear. A light blur and pixel noise make the detectors work as on
// photographs.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <random>
#include <stdexcept>
#include <tuple>

#include "mbk/calibration/chessboard.hpp"
#include "mbk/camera/pinhole_camera.hpp"
#include "random.hpp"

namespace mbk::test {

/// Board pose (board -> camera) and the image it gives.
struct board_shot {
  Eigen::Vector3d rvec, tvec;
  cv::Mat image;
};

/// Image of a planar texture at pose (rvec, tvec) board -> camera through `cam`'s intrinsics and
/// distortion (its own pose is ignored); `texel(a, b)` gives the texture coordinates (OpenCV
/// pixel-centre convention) of board point (a, b, 0) in metres.
template <class TexelOf>
[[nodiscard]] cv::Mat render_plane(const cv::Mat& texture, TexelOf texel, const Camera& cam, const Eigen::Vector3d& rvec,
                                   const Eigen::Vector3d& tvec, std::mt19937& rng, double blur_sigma, double noise) {
  const int W = static_cast<int>(cam.image_size().x()), H = static_cast<int>(cam.image_size().y());
  const Eigen::Matrix3d R = rodrigues_to_matrix<double>(rvec);
  Eigen::Matrix3d Hb;  // board (a, b, 1) -> undistorted pixel
  Hb.col(0) = R.col(0);
  Hb.col(1) = R.col(1);
  Hb.col(2) = tvec;
  const Eigen::Matrix3d Hinv = (cam.camera_matrix() * Hb).inverse();
  cv::Mat map(H, W, CV_32FC2);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Eigen::Vector2d u = cam.undistort_pixel({double(x), double(y)});
      const Eigen::Vector3d p = Hinv * Eigen::Vector3d(u.x(), u.y(), 1.0);
      const Eigen::Vector2d t = texel(p.x() / p.z(), p.y() / p.z());
      map.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(t.x()), static_cast<float>(t.y()));
    }
  cv::Mat img;
  cv::remap(texture, img, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  if (blur_sigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur_sigma);
  if (noise > 0) {
    cv::Mat n(img.size(), CV_16S);
    cv::theRNG().state = rng();
    cv::randn(n, 0, noise);
    cv::Mat sum;
    img.convertTo(sum, CV_16S);
    sum += n;
    sum.convertTo(img, CV_8U);
  }
  return img;
}

class board_renderer {
 public:
  board_renderer(const calibration::chessboard& b, int texels_per_square = 16) : board_(b), tps_(texels_per_square) {
    // Squares cover [-s, cols s] x [-s, rows s]; one more square of white paper around them.
    const int w = (b.cols + 3) * tps_, h = (b.rows + 3) * tps_;
    texture_ = cv::Mat(h, w, CV_8U, cv::Scalar(235));
    for (int j = 0; j < b.rows + 1; ++j)
      for (int i = 0; i < b.cols + 1; ++i)
        if ((i + j) % 2 == 0) texture_(cv::Rect((i + 1) * tps_, (j + 1) * tps_, tps_, tps_)).setTo(25);
  }

  /// Texture coordinates (texel units, OpenCV pixel-centre convention) of board point (a, b) in
  /// metres: the square edge a = 0 lies between texels 2 tps - 1 and 2 tps.
  [[nodiscard]] Eigen::Vector2d texel(double a, double b) const {
    const double k = tps_ / board_.square;
    return {a * k + 2 * tps_ - 0.5, b * k + 2 * tps_ - 0.5};
  }

  /// Image of the board at pose (rvec, tvec) board -> camera, through `cam`'s intrinsics and
  /// distortion (its own pose is ignored).
  [[nodiscard]] cv::Mat render(const Camera& cam, const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec,
                               std::mt19937& rng, double blur_sigma = 0.6, double noise = 2.0) const {
    return render_plane(texture_, [this](double a, double b) { return texel(a, b); }, cam, rvec, tvec, rng, blur_sigma, noise);
  }

  /// A random pose of the board in front of `cam`, tilted up to `max_tilt` radians, with the whole
  /// board (paper margin included) at least 10 pixels inside the image.
  [[nodiscard]] std::pair<Eigen::Vector3d, Eigen::Vector3d> random_pose(const Camera& cam, std::mt19937& rng,
                                                                       double min_dist, double max_dist,
                                                                       double max_tilt = 0.6) const {
    const double s = board_.square;
    const Eigen::Vector3d centre_b((board_.cols - 1) * s / 2, (board_.rows - 1) * s / 2, 0);
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(uniform(rng, -0.4, 0.4), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(uniform(rng, -max_tilt, max_tilt), Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(uniform(rng, -max_tilt, max_tilt), Eigen::Vector3d::UnitY()))
                                    .toRotationMatrix();
      const double z = uniform(rng, min_dist, max_dist);
      const Eigen::Vector3d centre_c(uniform(rng, -0.25, 0.25) * z, uniform(rng, -0.2, 0.2) * z, z);
      const Eigen::Vector3d t = centre_c - R * centre_b;
      const Eigen::Vector3d r = matrix_to_rodrigues<double>(R);
      if (fits(cam, r, t)) return {r, t};
    }
    throw std::runtime_error("board_renderer: no pose fits the image");
  }

  /// True when the whole board, paper margin included, is in front of `cam` and at least
  /// `margin` pixels inside its image at pose (rvec, tvec).
  [[nodiscard]] bool fits(const Camera& cam, const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec, double margin = 10) const {
    const double s = board_.square;
    const Eigen::Matrix3d R = rodrigues_to_matrix<double>(rvec);
    // Sample the paper's outline (edges bulge under distortion, so not only its corners).
    for (int k = 0; k <= 40; ++k) {
      const double u = k / 40.0;
      const double a0 = -2 * s, a1 = (board_.cols + 1) * s, b0 = -2 * s, b1 = (board_.rows + 1) * s;
      for (const Eigen::Vector2d& ab : {Eigen::Vector2d(a0 + u * (a1 - a0), b0), Eigen::Vector2d(a0 + u * (a1 - a0), b1),
                                       Eigen::Vector2d(a0, b0 + u * (b1 - b0)), Eigen::Vector2d(a1, b0 + u * (b1 - b0))}) {
        const Eigen::Vector3d Xc = R * Eigen::Vector3d(ab.x(), ab.y(), 0) + tvec;
        if (!(Xc.z() > 0)) return false;
        const Eigen::Vector2d q = cam.intrinsics().to_pixel<double>(
            cam.distortion().distort<double>(Eigen::Vector2d(Xc.x() / Xc.z(), Xc.y() / Xc.z())));
        if (q.x() < margin || q.y() < margin || q.x() > cam.image_size().x() - margin || q.y() > cam.image_size().y() - margin)
          return false;
      }
    }
    return true;
  }

  /// The true pixels of the board's inner corners at pose (rvec, tvec).
  [[nodiscard]] RowsX2<double> true_corners(const Camera& cam, const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec) const {
    Camera posed = cam;
    posed.set_pose(rvec, tvec);
    const RowsX3<double> P = board_.object_points();
    RowsX2<double> q(P.rows(), 2);
    for (index_t i = 0; i < P.rows(); ++i) q.row(i) = posed.project(P.row(i).transpose()).transpose();
    return q;
  }

 private:
  calibration::chessboard board_;
  int tps_;
  cv::Mat_<unsigned char> texture_;
};

/// A 640 x 480 camera like OpenCV's sample (fx ~ 540) with barrel distortion.
inline Camera vga_camera(std::mt19937& rng) {
  camera_intrinsics<double> K{uniform(rng, 500, 580), 0, uniform(rng, 310, 330), uniform(rng, 230, 250), 0};
  K.fy = K.fx * uniform(rng, 0.995, 1.005);
  lens_distortion<double> D;
  D.coeffs = {uniform(rng, -0.25, -0.1), uniform(rng, 0.0, 0.08), uniform(rng, -1e-3, 1e-3), uniform(rng, -1e-3, 1e-3), 0.0};
  D.count = 5;
  return Camera("vga", {640, 480}, K, D, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
}


/// A random board pose turned about the optical axis (through the board's centre) by a random
/// angle in (-pi, pi), redrawn until the whole paper stays in the image.
inline std::tuple<Eigen::Vector3d, Eigen::Vector3d, double> turned_pose(const board_renderer& renderer, const Camera& cam,
                                                                 std::mt19937& rng, const calibration::chessboard& b,
                                                                 double min_dist, double max_dist, double max_tilt) {
  const Eigen::Vector3d mid((b.cols - 1) * b.square / 2, (b.rows - 1) * b.square / 2, 0);
  for (int attempt = 0; attempt < 200; ++attempt) {
    const auto [r0, t0] = renderer.random_pose(cam, rng, min_dist, max_dist, max_tilt);
    const double roll = uniform(rng, -3.1, 3.1);
    const Eigen::Matrix3d R0 = rodrigues_to_matrix<double>(r0);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R0;
    const Eigen::Vector3d t = R0 * mid + t0 - R * mid;
    const Eigen::Vector3d r = matrix_to_rodrigues<double>(R);
    if (renderer.fits(cam, r, t)) return {r, t, roll};
  }
  throw std::runtime_error("turned_pose: no turned pose fits the image");
}

}  // namespace mbk::test
