// Linear-blend-skinned body forward pass (mbk/body/forward.hpp) on mbk's built-in procedural body
// (mbk/body/procedural_body.hpp): the shaped mesh spans z = 0 .. stature exactly, and turning the
// root joint 90 degrees about the vertical moves every vertex rigidly (skinning weights sum to 1).
#include <cmath>
#include <cstdio>
#include <numbers>

#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"

int main() {
  const auto model = mbk::body::make_procedural_body<double>({.subdivision_levels = 1});
  mbk::body::body_parameters<double> p(model);
  p.beta = mbk::body::procedural_beta({.stature = 1.82, .girth = 0.1, .sex = 1.0});
  mbk::body::body_workspace<double> ws(model);
  mbk::RowsX3<double> rest(model.vertices(), 3), turned(model.vertices(), 3);
  mbk::body::forward(model, p, ws, rest);
  const mbk::Vector3d root = ws.posed_joints.row(0).transpose();

  p.theta.head<3>() = mbk::Vector3d(0, 0, std::numbers::pi / 2);  // root: axis-angle, 90 deg about z
  mbk::body::forward(model, p, ws, turned);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(std::numbers::pi / 2, mbk::Vector3d::UnitZ()).toRotationMatrix();
  const double rigid_err =
      ((rest.rowwise() - root.transpose()) * Rz.transpose() - (turned.rowwise() - root.transpose())).cwiseAbs().maxCoeff();
  const double height = rest.col(2).maxCoeff() - rest.col(2).minCoeff();
  std::printf("%ld vertices, %ld joints; height %.6f m; max |turned - R rest| = %.2e m\n",
              static_cast<long>(model.vertices()), static_cast<long>(model.joints()), height, rigid_err);
  return std::abs(height - 1.82) < 1e-9 && rest.col(2).minCoeff() > -1e-12 && rigid_err < 1e-12 ? 0 : 1;
}
