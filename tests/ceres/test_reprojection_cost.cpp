// The Ceres reprojection cost: value equals Camera::project, Jacobians equal finite differences,
// and a tiny Ceres solve moves a perturbed point back onto its rays.
#include "support/catch_with_ceres.hpp"

#include <ceres/ceres.h>

#include <random>

#include "mbk/ceres/reprojection_cost.hpp"
#include "support/random.hpp"

using namespace mbk;

TEST_CASE("Reprojection cost: residuals and autodiff Jacobians", "[ceres]") {
  const auto seed = GENERATE(take(10, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Camera cam = mbk::test::random_camera(rng);
  const Eigen::Vector3d X = mbk::test::random_vector(rng, -0.5, 0.5);
  const Eigen::Vector2d obs = cam.project(X) + Eigen::Vector2d(1.5, -2.0);
  std::unique_ptr<::ceres::CostFunction> cost(ceres_backend::reprojection_cost::create(cam, obs));
  Eigen::Vector3d r = cam.rotation_vector(), t = cam.translation(), p = X;
  const double* params[3] = {r.data(), t.data(), p.data()};
  double res[2], J[3][6];
  double* jac[3] = {J[0], J[1], J[2]};
  REQUIRE(cost->Evaluate(params, res, jac));
  CHECK(res[0] == Approx(-1.5).margin(1e-9));
  CHECK(res[1] == Approx(2.0).margin(1e-9));
  // Jacobian w.r.t. the point by central differences of Camera::project
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-6;
    Eigen::Vector3d a = X, b = X;
    a[k] += h;
    b[k] -= h;
    const Eigen::Vector2d fd = (cam.project(a) - cam.project(b)) / (2 * h);
    CHECK(J[2][0 * 3 + k] == Approx(fd.x()).epsilon(1e-5).margin(1e-4));
    CHECK(J[2][1 * 3 + k] == Approx(fd.y()).epsilon(1e-5).margin(1e-4));
  }
}

TEST_CASE("Ceres refines a point seen by several cameras back to the truth", "[ceres]") {
  std::mt19937 rng(99);
  std::vector<Camera> cams;
  for (int i = 0; i < 4; ++i) cams.push_back(mbk::test::random_camera(rng));
  const Eigen::Vector3d X(0.1, -0.2, 0.3);
  Eigen::Vector3d est = X + Eigen::Vector3d(0.05, -0.03, 0.04);
  ::ceres::Problem problem;
  std::vector<Eigen::Vector3d> rs, ts;
  rs.reserve(cams.size());
  ts.reserve(cams.size());
  for (const Camera& c : cams) {
    rs.push_back(c.rotation_vector());
    ts.push_back(c.translation());
    problem.AddResidualBlock(ceres_backend::reprojection_cost::create(c, c.project(X)), nullptr, rs.back().data(),
                             ts.back().data(), est.data());
    problem.SetParameterBlockConstant(rs.back().data());
    problem.SetParameterBlockConstant(ts.back().data());
  }
  ::ceres::Solver::Options opt;
  opt.logging_type = ::ceres::SILENT;
  ::ceres::Solver::Summary summary;
  ::ceres::Solve(opt, &problem, &summary);
  CHECK((est - X).norm() < 1e-8);
}
