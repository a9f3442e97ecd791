// Point refinement with Ceres (include/mbk/ceres/refine_point.hpp): exact recovery from distorted
// pixels where the linear DLT is biased, and a first-order optimum (zero gradient of the
// geometric cost) with noisy observations.
#include "support/catch_with_ceres.hpp"

#include <random>
#include <vector>

#include "mbk/ceres/refine_point.hpp"
#include "mbk/triangulation/weighted_dlt.hpp"
#include "support/eigen_matchers.hpp"
#include "support/random.hpp"

using namespace mbk;

namespace {
struct scene {
  std::vector<Camera> cams;
  Eigen::Vector3d X;
  std::vector<observation2d<double>> obs;
};
scene distorted_scene(std::mt19937& rng, int n, double noise_px) {
  std::normal_distribution<double> g;
  scene s;
  s.X = test::random_vector(rng, -0.8, 0.8);
  for (int c = 0; c < n; ++c) {
    s.cams.push_back(test::random_camera(rng, 4.0, true));
    const Eigen::Vector2d q = s.cams.back().project(s.X) + noise_px * Eigen::Vector2d(g(rng), g(rng));
    s.obs.push_back({q.x(), q.y(), test::uniform(rng, 0.5, 1.0)});
  }
  return s;
}
/// sum_c w_c^2 |project_c(X) - q_c|^2, the cost the refinement minimises.
double geometric_cost(const scene& s, const Eigen::Vector3d& X) {
  double sum = 0;
  for (std::size_t c = 0; c < s.cams.size(); ++c) {
    const double w = s.obs[c].confidence;
    sum += w * w * (s.cams[c].project(X) - Eigen::Vector2d(s.obs[c].x, s.obs[c].y)).squaredNorm();
  }
  return sum;
}
}  // namespace

TEST_CASE("Ceres refinement recovers the point from distorted pixels exactly", "[refine][ceres][property]") {
  const auto seed = GENERATE(take(15, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const scene s = distorted_scene(rng, 4, 0.0);
  const auto dlt = triangulate_weighted_dlt(s.cams, s.obs);  // ignores distortion: biased
  REQUIRE(dlt.ok());
  const auto r = ceres_backend::refine_point(s.cams, s.obs, 0b1111u, dlt.value);
  CHECK(r.converged);
  CHECK_THAT(r.position, test::IsNear(s.X, 1e-9));
  CHECK(r.final_rms < 1e-7);
  CHECK(r.initial_rms >= r.final_rms);
}

TEST_CASE("Ceres refinement reaches a minimum of the geometric cost with noise", "[refine][ceres][property]") {
  const auto seed = GENERATE(take(15, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const scene s = distorted_scene(rng, 5, 2.0);
  const auto dlt = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(dlt.ok());
  const auto r = ceres_backend::refine_point(s.cams, s.obs, 0b11111u, dlt.value);
  REQUIRE(r.converged);
  CHECK(geometric_cost(s, r.position) <= geometric_cost(s, dlt.value));
  // Central-difference gradient of the cost at the result is ~0 relative to its curvature scale.
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-5;
    Eigen::Vector3d a = r.position, b = r.position;
    a[k] += h;
    b[k] -= h;
    const double slope = (geometric_cost(s, a) - geometric_cost(s, b)) / (2 * h);
    const double curvature = (geometric_cost(s, a) - 2 * geometric_cost(s, r.position) + geometric_cost(s, b)) / (h * h);
    CHECK(std::abs(slope) <= 1e-6 * curvature + 1e-6);
  }
}

TEST_CASE("Ceres refinement uses only the cameras of the kept set", "[refine][ceres]") {
  std::mt19937 rng(4);
  scene s = distorted_scene(rng, 4, 0.0);
  s.obs[3].x += 100;  // an outlier outside the kept set
  const auto r = ceres_backend::refine_point(s.cams, s.obs, 0b0111u, s.X + Eigen::Vector3d(0.01, -0.02, 0.01));
  CHECK_THAT(r.position, test::IsNear(s.X, 1e-9));
  const auto one = ceres_backend::refine_point(s.cams, s.obs, 0b0001u, s.X);
  CHECK_FALSE(one.converged);  // fewer than 2 cameras: left as is
  CHECK(one.position == s.X);
}
