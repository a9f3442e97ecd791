// Confidence-weighted DLT triangulation (mbk/triangulation/weighted_dlt.hpp): four cameras around
// a point see it exactly; the DLT recovers it. A fifth view 40 px off moves the point a lot at
// confidence 1 and little at confidence 0.1, since a view's rows are scaled by its confidence.
#include <Eigen/Geometry>
#include <cstdio>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "mbk/camera/pinhole_camera.hpp"
#include "mbk/triangulation/weighted_dlt.hpp"

int main() {
  const mbk::camera_intrinsics<double> K{1500.0, 1500.0, 960.0, 540.0};
  std::vector<mbk::Camera> cams;
  for (int c = 0; c < 5; ++c) {  // on a horizontal circle of radius 4 m, looking at the origin
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                              Eigen::AngleAxisd(-1.2 * c, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cams.emplace_back("cam" + std::to_string(c), Eigen::Vector2d(1920, 1080), K, mbk::lens_distortion<double>{},
                      Eigen::AngleAxisd(R).angle() * Eigen::AngleAxisd(R).axis(), Eigen::Vector3d(0, 0, 4));
  }
  const Eigen::Vector3d X(0.1, -0.2, 0.3);
  std::vector<mbk::observation2d<double>> views;
  for (const auto& cam : cams) views.push_back({cam.project(X).x(), cam.project(X).y(), 1.0});
  views[4].x += 40.0;  // a bad detection in the fifth view
  const auto four = mbk::triangulate_weighted_dlt(std::span(cams).first(4), std::span(views).first(4));
  const auto trusted = mbk::triangulate_weighted_dlt(cams, views);
  views[4].confidence = 0.1;
  const auto doubted = mbk::triangulate_weighted_dlt(cams, views);
  if (!four || !trusted || !doubted) return 1;
  const double e4 = (four.value - X).norm(), e1 = (trusted.value - X).norm(), e01 = (doubted.value - X).norm();
  std::printf("error: 4 exact views %.1e m; + a 40 px view at confidence 1 %.4f m, at 0.1 %.4f m\n", e4, e1, e01);
  return e4 < 1e-9 && e01 < 0.05 * e1 ? 0 : 1;
}
