// Camera projection (mbk/camera/pinhole_camera.hpp): a calibrated camera maps a 3D point to a
// pixel; undistorting that pixel gives the ideal pinhole pixel, which is also P [X; 1].
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "mbk/camera/pinhole_camera.hpp"

int main() {
  mbk::camera_intrinsics<double> K{1500.0, 1500.0, 960.0, 540.0};
  mbk::lens_distortion<double> D;
  D.coeffs = {-0.12, 0.05, 0.001, -0.0005, 0.0};  // k1 k2 p1 p2 k3 (OpenCV's order)
  const mbk::Camera cam("cam01", {1920.0, 1080.0}, K, D, {0.1, -0.2, 0.05}, {0.2, -0.1, 4.0});

  const Eigen::Vector3d X(0.3, 0.5, 0.4);                       // world point, metres
  const Eigen::Vector2d px = cam.project(X);                    // with lens distortion
  const Eigen::Vector2d ideal = cam.project(X, false);          // pinhole only
  const Eigen::Vector3d h = cam.projection() * X.homogeneous(); // P = K [R | t]
  const double undistort_err = (cam.undistort_pixel(px) - ideal).norm();
  const double matrix_err = (h.hnormalized() - ideal).norm();
  const bool behind_is_nan = std::isnan(cam.project(cam.position() - 5.0 * cam.rotation().row(2).transpose()).x());
  std::printf("pixel (%.3f, %.3f), ideal (%.3f, %.3f), camera at (%.3f, %.3f, %.3f)\n", px.x(), px.y(), ideal.x(),
              ideal.y(), cam.position().x(), cam.position().y(), cam.position().z());
  std::printf("|undistort(pixel) - ideal| = %.2e px, |P X - ideal| = %.2e px\n", undistort_err, matrix_err);
  return undistort_err < 1e-6 && matrix_err < 1e-9 && behind_is_nan ? 0 : 1;
}
