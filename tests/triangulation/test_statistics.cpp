// Triangulation statistics (include/mbk/triangulation/statistics.hpp) on a hand-made trial whose
// figures are computed by hand with Pose2Sim's definitions, the JSON report that carries them,
// and triangulate_trial on a synthetic capture.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "mbk/io/triangulation_report.hpp"
#include "mbk/triangulation/statistics.hpp"
#include "mbk/triangulation/triangulate_trial.hpp"
#include "support/eigen_matchers.hpp"
#include "support/random.hpp"

using namespace mbk;

namespace {

triangulated_point<double> ok_point(double error, int excluded, std::uint64_t used) {
  triangulated_point<double> p;
  p.position = Eigen::Vector3d(1, 2, 3);
  p.reprojection_error = error;
  p.cameras_excluded = excluded;
  p.cameras_used = used;
  p.status = point_status::ok;
  return p;
}

/// 3 frames x 2 markers x 3 cameras:
///   frame 0: A ok (2 px, all cams), B ok (4 px, cams 0,1)
///   frame 1: A ok (6 px, cams 1,2), B failed over threshold (best attempt cams 0,2)
///   frame 2: A never attempted,     B ok (3 px, all cams)
trial_triangulation<double> hand_made_trial() {
  trial_triangulation<double> t{MarkerTrajectory({"A", "B"}, 3, 60.0), {}, 3};
  triangulated_point<double> failed;
  failed.status = point_status::reprojection_error_too_large;
  failed.cameras_used = 0b101;
  failed.cameras_excluded = 1;
  triangulated_point<double> never;  // too_few_views, nothing used
  never.cameras_excluded = 3;
  t.points = {ok_point(2, 0, 0b111), ok_point(4, 1, 0b011), ok_point(6, 1, 0b110), failed, never, ok_point(3, 0, 0b111)};
  return t;
}

}  // namespace

TEST_CASE("Statistics follow Pose2Sim's definitions (hand-computed trial)", "[statistics]") {
  const auto s = compute_statistics(hand_made_trial(), {"c0", "c1", "c2"});
  CHECK(s.frames == 3);
  CHECK(s.markers == 2);
  CHECK(s.cameras == 3);
  CHECK(s.points == 6);
  CHECK(s.missing_points == 2);
  CHECK(s.missing_percent == Approx(100.0 * 2 / 6));
  // Per-frame means of the triangulated errors: (2+4)/2 = 3, 6, 3 -> mean 4.
  CHECK(s.mean_error_px == Approx(4.0));
  // Sample std of {2, 4, 6, 3}: mean 3.75, squares 3.0625+0.0625+5.0625+0.5625 = 8.75, /3.
  CHECK(s.std_error_px == Approx(std::sqrt(8.75 / 3)));
  // Per-frame means of excluded counts: (0+1)/2, (1+1)/2, (3+0)/2 -> (0.5 + 1 + 1.5) / 3 = 1.
  CHECK(s.mean_cameras_excluded == Approx(1.0));
  CHECK(s.excluded_cameras_percent == Approx(100.0 / 3));
  // Camera 0 is missing from the kept set of points (f1, A) and (f2, A): 2 of 6.
  REQUIRE(s.camera_exclusion.size() == 3);
  CHECK(s.camera_exclusion[0].name == "c0");
  CHECK(s.camera_exclusion[0].excluded_percent == Approx(100.0 * 2 / 6));
  CHECK(s.camera_exclusion[1].excluded_percent == Approx(100.0 * 2 / 6));  // (f1, B), (f2, A)
  CHECK(s.camera_exclusion[2].excluded_percent == Approx(100.0 * 2 / 6));  // (f0, B), (f2, A)
  REQUIRE(s.keypoints.size() == 2);
  CHECK(s.keypoints[0].name == "A");
  CHECK(s.keypoints[0].missing_frames == 1);
  CHECK(s.keypoints[0].mean_error_px == Approx(4.0));
  CHECK(s.keypoints[0].std_error_px == Approx(std::sqrt(8.0)));
  CHECK(s.keypoints[0].mean_cameras_excluded == Approx(4.0 / 3));
  CHECK(s.keypoints[1].missing_frames == 1);
  CHECK(s.keypoints[1].mean_error_px == Approx(3.5));
  CHECK(s.keypoints[1].mean_cameras_excluded == Approx(2.0 / 3));
}

TEST_CASE("Statistics of a keypoint never triangulated are NaN, not 0", "[statistics]") {
  trial_triangulation<double> t{MarkerTrajectory({"A"}, 2, 60.0), {}, 2};
  triangulated_point<double> never;
  never.cameras_excluded = 2;
  t.points = {never, never};
  const auto s = compute_statistics(t, {"a", "b"});
  CHECK(std::isnan(s.mean_error_px));
  CHECK(std::isnan(s.std_error_px));
  CHECK(std::isnan(s.keypoints[0].mean_error_px));
  CHECK(s.missing_percent == 100.0);
  CHECK(s.mean_cameras_excluded == 2.0);
  CHECK_THROWS_AS(compute_statistics(t, {"a"}), mbk::invalid_argument);
}

TEST_CASE("The JSON report carries the statistics, with null for missing numbers", "[statistics][report]") {
  const auto s = compute_statistics(hand_made_trial(), {"c0", "c1", "c2"});
  robust_triangulation_options opt;
  opt.strategy = exclusion_strategy::greedy;
  const auto j = nlohmann::json::parse(io::format_triangulation_report(s, &opt));
  CHECK(j["points"] == 6);
  CHECK(j["missing_points"] == 2);
  CHECK(j["reprojection_error_px"]["mean"].get<double>() == Approx(4.0));
  CHECK(j["cameras_excluded"]["mean_per_point"].get<double>() == Approx(1.0));
  CHECK(j["per_camera"][1]["name"] == "c1");
  CHECK(j["keypoints"][0]["name"] == "A");
  CHECK(j["keypoints"][0]["missing_frames"] == 1);
  CHECK(j["settings"]["exclusion"] == "greedy");
  CHECK(j["settings"]["likelihood_threshold"].get<double>() == Approx(0.3));
  trial_triangulation<double> t{MarkerTrajectory({"A"}, 1, 60.0), {triangulated_point<double>{}}, 1};
  const auto empty = nlohmann::json::parse(io::format_triangulation_report(compute_statistics(t, {"a"})));
  CHECK(empty["reprojection_error_px"]["mean"].is_null());
  CHECK(empty["keypoints"][0]["reprojection_error_px"]["std"].is_null());
  CHECK_FALSE(empty.contains("settings"));
}

TEST_CASE("triangulate_trial: every frame and selected keypoint, in column order", "[trial]") {
  std::mt19937 rng(77);
  std::vector<Camera> cams;
  for (int c = 0; c < 3; ++c) cams.push_back(test::random_camera(rng, 4.0, false));
  Keypoints2D kp({"a", "b", "c"}, {"k0", "k1", "k2"}, 4);
  std::vector<Eigen::Vector3d> truth;
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 3; ++k) {
      truth.push_back(test::random_vector(rng, -0.5, 0.5));
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector2d q = cams[static_cast<std::size_t>(c)].project(truth.back());
        kp.at(c, f, k) = Eigen::Vector3d(q.x(), q.y(), 0.9);
      }
    }
  kp.at(0, 2, 2) = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // not detected
  kp.at(1, 2, 2).z() = 0.1;                                                             // low confidence
  const robust_triangulator tri(cams);
  const std::vector<index_t> columns{2, 0};  // triangulate k2 then k0
  int calls = 0;
  const auto t = triangulate_trial(kp, tri, columns, {"K2", "K0"}, 30.0, [&](index_t done, index_t total) {
    ++calls;
    CHECK(total == 4);
    CHECK(done == calls);
  });
  CHECK(calls == 4);
  CHECK(t.markers.marker_names() == std::vector<std::string>{"K2", "K0"});
  CHECK(t.markers.rate_hz() == 30.0);
  for (index_t f = 0; f < 4; ++f) {
    CHECK_THAT(Eigen::Vector3d(t.markers.at(f, 1)), test::IsNear(truth[static_cast<std::size_t>(3 * f)], 1e-9));
    if (f == 2) {
      CHECK(t.point(f, 0).status == point_status::too_few_views);
      CHECK(t.markers.at(f, 0).array().isNaN().all());
    } else {
      CHECK_THAT(Eigen::Vector3d(t.markers.at(f, 0)), test::IsNear(truth[static_cast<std::size_t>(3 * f + 2)], 1e-9));
    }
  }
  const auto names = triangulation_columns(kp, skeleton{"tiny", {}, {}});
  CHECK(names.empty());
  CHECK_THROWS_AS(triangulate_trial(kp, tri, columns, {"only one"}, 30.0), mbk::invalid_argument);
  CHECK_THROWS_AS(triangulation_columns(kp, body_25b), mbk::invalid_argument);  // no BODY_25B names here
}
