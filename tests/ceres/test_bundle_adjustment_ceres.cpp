// Bundle adjustment with Ceres (ceres/bundle_adjustment.hpp) against the Eigen solver
// (calibration/bundle_adjustment.hpp): the same problem, so the same minimum (cost, poses,
// intrinsics), and the same report.
#include "support/catch_with_ceres.hpp"

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "mbk/calibration/bundle_adjustment.hpp"
#include "mbk/ceres/bundle_adjustment.hpp"
#include "support/random.hpp"

using namespace mbk;

namespace {

struct capture {
  CameraSet cameras;
  RowsX3<double> points;
  std::vector<calibration::observation> obs;
};

/// Cameras around a 1 m cube of points; 0.5 px noise, 5 % gross outliers, then the cameras (but the
/// first) and the points perturbed.
capture noisy_capture(std::mt19937& rng, int n_cameras, int n_points) {
  capture c;
  for (int j = 0; j < n_cameras; ++j) {
    Camera cam = test::random_camera(rng, 4.0, true);
    cam.set_name("cam" + std::to_string(j));
    c.cameras.add(cam);
  }
  c.points.resize(n_points, 3);
  for (int i = 0; i < n_points; ++i) c.points.row(i) = test::random_vector(rng, -0.5, 0.5).transpose();
  std::normal_distribution<double> noise(0.0, 0.5);
  for (int j = 0; j < n_cameras; ++j)
    for (int i = 0; i < n_points; ++i) {
      Vec2<double> q = c.cameras[static_cast<std::size_t>(j)].project(c.points.row(i).transpose()) +
                       Vec2<double>(noise(rng), noise(rng));
      if (test::uniform(rng, 0, 1) < 0.05) q += Vec2<double>(test::uniform(rng, -60, 60), test::uniform(rng, -60, 60));
      c.obs.push_back({j, i, q, test::uniform(rng, 0.5, 1.0)});
    }
  for (std::size_t j = 1; j < c.cameras.size(); ++j) {
    const Mat3<double> R = rodrigues_to_matrix<double>(test::random_vector(rng, -0.02, 0.02)) * c.cameras[j].rotation();
    c.cameras[j].set_pose(matrix_to_rodrigues<double>(R), c.cameras[j].translation() + test::random_vector(rng, -0.03, 0.03));
  }
  for (index_t i = 0; i < c.points.rows(); ++i) c.points.row(i) += test::random_vector(rng, -0.03, 0.03).transpose();
  return c;
}

}  // namespace

TEST_CASE("Ceres and Eigen bundle adjustment reach the same minimum (extrinsics and points, Huber and Cauchy)",
          "[ceres][ba]") {
  const auto seed = GENERATE(take(8, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const capture start = noisy_capture(rng, 3 + static_cast<int>(seed % 3), 120);
  calibration::bundle_adjustment_options opt;
  opt.loss = {seed % 2 ? optim::loss_kind::cauchy : optim::loss_kind::huber, 3.0};
  opt.solver.cost_tolerance = 1e-14;
  opt.solver.gradient_tolerance = 1e-12;
  opt.solver.step_tolerance = 1e-14;
  opt.solver.max_iterations = 200;

  capture e = start, c = start;
  const auto re = calibration::bundle_adjust(e.cameras, e.points, e.obs, opt);
  const auto rc = ceres_backend::bundle_adjust(c.cameras, c.points, c.obs, opt);
  REQUIRE(re.ok());
  REQUIRE(rc.ok());
  CAPTURE(re.value.solver.final_cost, rc.value.solver.final_cost, re.value.solver.iterations, rc.value.solver.iterations);
  CHECK(re.value.solver.initial_cost == Approx(rc.value.solver.initial_cost).epsilon(1e-12));  // the same cost function
  CHECK(re.value.solver.final_cost == Approx(rc.value.solver.final_cost).epsilon(1e-6));
  for (std::size_t j = 0; j < e.cameras.size(); ++j) {
    CAPTURE(j);
    CHECK((e.cameras[j].position() - c.cameras[j].position()).norm() < 1e-5);
    CHECK(Eigen::AngleAxisd(e.cameras[j].rotation() * c.cameras[j].rotation().transpose()).angle() < 1e-6);
    CHECK(re.value.cameras[j].after.rms == Approx(rc.value.cameras[j].after.rms).epsilon(1e-5));
  }
  CHECK(re.value.before.rms == rc.value.before.rms);
}

TEST_CASE("Ceres and Eigen bundle adjustment agree when intrinsics and distortion are refined too", "[ceres][ba]") {
  const auto seed = GENERATE(take(4, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  capture start = noisy_capture(rng, 5, 200);
  for (Camera& cam : start.cameras) {
    auto K = cam.intrinsics();
    K.fx *= 1.02;
    K.cx += 5;
    cam.set_intrinsics(K);
  }
  calibration::bundle_adjustment_options opt;
  opt.refine_intrinsics = true;
  opt.refine_distortion = true;
  opt.solver.cost_tolerance = 1e-14;
  opt.solver.gradient_tolerance = 1e-12;
  opt.solver.step_tolerance = 1e-14;
  // Focal lengths and distortion trade off against the depths along a flat valley: one of these
  // seeds takes 522 (Eigen) / 336 (Ceres) iterations to converge, the others 67-289.
  opt.solver.max_iterations = 3000;
  capture e = start, c = start;
  const auto re = calibration::bundle_adjust(e.cameras, e.points, e.obs, opt);
  const auto rc = ceres_backend::bundle_adjust(c.cameras, c.points, c.obs, opt);
  REQUIRE(re.ok());
  REQUIRE(rc.ok());
  CAPTURE(re.value.solver.final_cost, rc.value.solver.final_cost, re.value.solver.iterations, rc.value.solver.iterations,
          static_cast<int>(re.value.solver.status));
  CHECK(re.value.solver.final_cost == Approx(rc.value.solver.final_cost).epsilon(1e-5));
  for (std::size_t j = 0; j < e.cameras.size(); ++j) {
    CAPTURE(j);
    CHECK(e.cameras[j].intrinsics().fx == Approx(c.cameras[j].intrinsics().fx).epsilon(1e-5));
    CHECK(e.cameras[j].intrinsics().cy == Approx(c.cameras[j].intrinsics().cy).margin(1e-2));
  }
}

TEST_CASE("Ceres bundle adjustment: nothing usable is a status, and cameras stay untouched", "[ceres][ba]") {
  std::mt19937 rng(3);
  capture c = noisy_capture(rng, 2, 3);
  const CameraSet before = c.cameras;
  std::vector<calibration::observation> lonely{{0, 0, {1, 1}, 1}, {0, 1, {2, 2}, 1}};
  const auto r = ceres_backend::bundle_adjust(c.cameras, c.points, lonely);
  CHECK(r.status == calibration::bundle_adjustment_status::too_few_observations);
  CHECK(c.cameras[1].translation() == before[1].translation());
}
