// Weighted DLT (include/mbk/triangulation/weighted_dlt.hpp): exact recovery without noise for
// random cameras and points with every solver, invariance to camera order and to a global scale of
// the weights, unusable observations ignored, points behind a camera, and one test per status.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include "mbk/linalg/eigen_svd_solvers.hpp"
#include "mbk/linalg/gram_solvers.hpp"
#include "mbk/triangulation/weighted_dlt.hpp"
#include "support/eigen_matchers.hpp"
#include "support/random.hpp"

using namespace mbk;
using mbk::test::IsNear;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct scene {
  std::vector<Camera> cams;
  Eigen::Vector3d X;
  std::vector<observation2d<double>> obs;
};

/// n random cameras around the origin looking at a random point, exact (undistorted) pixels,
/// confidences in [0.3, 1].
scene random_scene(std::mt19937& rng, int n, double noise_px = 0.0) {
  std::normal_distribution<double> g;
  scene s;
  s.X = test::random_vector(rng, -1, 1);
  for (int c = 0; c < n; ++c) {
    s.cams.push_back(test::random_camera(rng, 4.0, true));
    const Eigen::Vector2d q = s.cams.back().project(s.X, false) + noise_px * Eigen::Vector2d(g(rng), g(rng));
    s.obs.push_back({q.x(), q.y(), test::uniform(rng, 0.3, 1.0)});
  }
  return s;
}

template <class Solver>
triangulation_result<double> dlt_with(const scene& s) {
  dlt_workspace<double, Solver> ws;
  return triangulate_weighted_dlt<double>(s.cams, s.obs, ws);
}

}  // namespace

TEST_CASE("Weighted DLT recovers the point exactly without noise (2 to 12 views, every solver)", "[dlt][property]") {
  const auto seed = GENERATE(take(40, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const int n = 2 + static_cast<int>(seed % 11);
  const scene s = random_scene(rng, n);
  CAPTURE(n, s.X.transpose());
  for (const auto& r : {dlt_with<linalg::jacobi_svd_solver<double>>(s), dlt_with<linalg::bdc_svd_solver<double>>(s),
                        dlt_with<linalg::gram_jacobi_solver<double>>(s), dlt_with<linalg::gram_inverse_solver<double>>(s)}) {
    REQUIRE(r.ok());
    CHECK_THAT(r.value, IsNear(s.X, 1e-10));
  }
  // The convenience overload (default solver, own workspace) gives the same point.
  const auto r = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(r.ok());
  CHECK_THAT(r.value, IsNear(s.X, 1e-10));
}

TEST_CASE("Weighted DLT accepts projection matrices as well as cameras", "[dlt]") {
  std::mt19937 rng(11);
  const scene s = random_scene(rng, 3);
  std::vector<Matrix34d> P;
  for (const auto& c : s.cams) P.push_back(c.projection());
  const auto a = triangulate_weighted_dlt(P, s.obs);
  const auto b = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(a.ok());
  CHECK(a.value == b.value);
}

TEST_CASE("Weighted DLT is invariant to camera order and to a global scale of the weights", "[dlt][property]") {
  const auto seed = GENERATE(take(30, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const scene s = random_scene(rng, 5, 2.0);  // noisy: the least-squares answer is not the truth
  const auto base = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(base.ok());

  scene permuted = s;
  std::vector<int> order{0, 1, 2, 3, 4};
  std::shuffle(order.begin(), order.end(), rng);
  for (int i = 0; i < 5; ++i) {
    permuted.cams[static_cast<std::size_t>(i)] = s.cams[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
    permuted.obs[static_cast<std::size_t>(i)] = s.obs[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
  }
  const auto p = triangulate_weighted_dlt(permuted.cams, permuted.obs);
  REQUIRE(p.ok());
  CHECK_THAT(p.value, IsNear(base.value, 1e-12));

  for (double f : {1e-3, 0.5, 7.0, 1e3}) {
    scene scaled = s;
    for (auto& o : scaled.obs) o.confidence *= f;
    const auto q = triangulate_weighted_dlt(scaled.cams, scaled.obs);
    REQUIRE(q.ok());
    CHECK_THAT(q.value, IsNear(base.value, 1e-12));
  }
}

TEST_CASE("Weights matter with noise: a view's weight pulls the point towards its ray", "[dlt]") {
  std::mt19937 rng(5);
  scene s = random_scene(rng, 3);
  s.obs[0].x += 25.0;  // view 0 is off by 25 px
  s.obs[0].confidence = 1.0;
  s.obs[1].confidence = s.obs[2].confidence = 1.0;
  const auto equal = triangulate_weighted_dlt(s.cams, s.obs);
  s.obs[0].confidence = 0.1;
  const auto light = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(equal.ok());
  REQUIRE(light.ok());
  CHECK((light.value - s.X).norm() < (equal.value - s.X).norm());
}

TEST_CASE("Unusable observations are ignored: NaN, zero or low confidence, non-finite pixels", "[dlt]") {
  std::mt19937 rng(21);
  const scene s = random_scene(rng, 3, 1.0);
  const auto base = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(base.ok());
  const Camera extra = test::random_camera(rng);
  for (const observation2d<double>& bogus : {observation2d<double>{kNaN, kNaN, kNaN}, observation2d<double>{10, 20, 0.0},
                                            observation2d<double>{10, 20, kNaN}, observation2d<double>{kNaN, 20, 0.9},
                                            observation2d<double>{10, std::numeric_limits<double>::infinity(), 0.9},
                                            observation2d<double>{10, 20, -0.5}}) {
    scene t = s;
    t.cams.insert(t.cams.begin() + 1, extra);
    t.obs.insert(t.obs.begin() + 1, bogus);
    const auto r = triangulate_weighted_dlt(t.cams, t.obs);
    REQUIRE(r.ok());
    CHECK(r.value == base.value);
  }
  SECTION("min_confidence drops views below it, keeps views equal to it") {
    scene t = s;
    t.obs[1].confidence = 0.25;
    const auto without = triangulate_weighted_dlt(std::vector<Camera>{t.cams[0], t.cams[2]},
                                                  std::vector<observation2d<double>>{t.obs[0], t.obs[2]});
    const auto dropped = triangulate_weighted_dlt(t.cams, t.obs, 0.3);
    REQUIRE(dropped.ok());
    CHECK(dropped.value == without.value);
    t.obs[1].confidence = 0.3;
    const auto kept = triangulate_weighted_dlt(t.cams, t.obs, 0.3);
    REQUIRE(kept.ok());
    CHECK(kept.value != without.value);
  }
}

TEST_CASE("A point behind a camera is recovered by the DLT (it is projective)", "[dlt]") {
  std::mt19937 rng(8);
  scene s = random_scene(rng, 3);
  // Move the point behind camera 0: mirror it through camera 0's centre; then re-observe.
  const Eigen::Vector3d C = s.cams[0].position();
  s.X = C - (s.X - C);
  for (std::size_t c = 0; c < s.cams.size(); ++c) {
    const Mat34<double> P = s.cams[c].projection();
    const Eigen::Vector3d h = P * s.X.homogeneous();
    s.obs[c].x = h.x() / h.z();
    s.obs[c].y = h.y() / h.z();
  }
  REQUIRE((s.cams[0].rotation() * s.X + s.cams[0].translation()).z() < 0);
  const auto r = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(r.ok());
  CHECK_THAT(r.value, IsNear(s.X, 1e-9));
}

TEST_CASE("Two views vs N views: consistent extra views do not move an exact point", "[dlt]") {
  const auto seed = GENERATE(take(10, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const scene s = random_scene(rng, 8);
  const std::vector<Camera> two(s.cams.begin(), s.cams.begin() + 2);
  const std::vector<observation2d<double>> two_obs(s.obs.begin(), s.obs.begin() + 2);
  const auto r2 = triangulate_weighted_dlt(two, two_obs);
  const auto r8 = triangulate_weighted_dlt(s.cams, s.obs);
  REQUIRE(r2.ok());
  REQUIRE(r8.ok());
  CHECK_THAT(r2.value, IsNear(s.X, 1e-9));
  CHECK_THAT(r8.value, IsNear(r2.value, 1e-9));
}

TEST_CASE("Status ok", "[dlt][status]") {
  std::mt19937 rng(1);
  const scene s = random_scene(rng, 2);
  const auto r = triangulate_weighted_dlt(s.cams, s.obs);
  CHECK(r.status == triangulation_status::ok);
  CHECK(static_cast<bool>(r));
}

TEST_CASE("Status too_few_views: zero or one usable view", "[dlt][status]") {
  std::mt19937 rng(2);
  scene s = random_scene(rng, 2);
  s.obs[1].confidence = kNaN;
  const auto one = triangulate_weighted_dlt(s.cams, s.obs);
  CHECK(one.status == triangulation_status::too_few_views);
  CHECK(one.value.array().isNaN().all());
  s.obs[0].confidence = 0.0;
  CHECK(triangulate_weighted_dlt(s.cams, s.obs).status == triangulation_status::too_few_views);
  CHECK(triangulate_weighted_dlt(std::vector<Camera>{}, std::vector<observation2d<double>>{}).status ==
        triangulation_status::too_few_views);
}

TEST_CASE("Status degenerate: all views from one optical centre", "[dlt][status]") {
  std::mt19937 rng(3);
  const scene s = random_scene(rng, 1);
  // The same camera twice seeing the same pixel: A has rank 2, the point is anywhere on the ray.
  const std::vector<Camera> cams{s.cams[0], s.cams[0], s.cams[0]};
  const std::vector<observation2d<double>> obs{s.obs[0], s.obs[0], {s.obs[0].x, s.obs[0].y, 0.5}};
  for (const auto& r : {dlt_with<linalg::jacobi_svd_solver<double>>({cams, s.X, obs}),
                        dlt_with<linalg::gram_jacobi_solver<double>>({cams, s.X, obs}),
                        dlt_with<linalg::gram_inverse_solver<double>>({cams, s.X, obs})}) {
    CHECK(r.status == triangulation_status::degenerate);
    CHECK(r.value.array().isNaN().all());
  }
}

TEST_CASE("Status degenerate: parallel rays meet at infinity", "[dlt][status]") {
  // Two cameras translated along x, both observing their principal point: rays parallel to z.
  const camera_intrinsics<double> K{1000, 1000, 500, 400, 0};
  const Camera a("a", {1000, 800}, K, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0));
  const Camera b("b", {1000, 800}, K, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(-1, 0, 0));
  const std::vector<observation2d<double>> obs{{500, 400, 1}, {500, 400, 1}};
  const auto r = triangulate_weighted_dlt(std::vector<Camera>{a, b}, obs);
  CHECK(r.status == triangulation_status::degenerate);
}

TEST_CASE("Status not_finite: a NaN projection matrix of a usable view", "[dlt][status]") {
  std::mt19937 rng(4);
  const scene s = random_scene(rng, 3);
  std::vector<Matrix34d> P;
  for (const auto& c : s.cams) P.push_back(c.projection());
  P[1](0, 3) = kNaN;
  const auto r = triangulate_weighted_dlt(P, s.obs);
  CHECK(r.status == triangulation_status::not_finite);
  CHECK(r.value.array().isNaN().all());
}

TEST_CASE("Single precision DLT", "[dlt][float]") {
  std::mt19937 rng(9);
  const scene s = random_scene(rng, 4);
  std::vector<Mat34<float>> P;
  std::vector<observation2d<float>> obs;
  for (std::size_t c = 0; c < s.cams.size(); ++c) {
    P.push_back(s.cams[c].projection().cast<float>());
    obs.push_back({static_cast<float>(s.obs[c].x), static_cast<float>(s.obs[c].y), static_cast<float>(s.obs[c].confidence)});
  }
  const auto r = triangulate_weighted_dlt(P, obs);
  REQUIRE(r.ok());
  CHECK((r.value.cast<double>() - s.X).norm() < 1e-3);
}
