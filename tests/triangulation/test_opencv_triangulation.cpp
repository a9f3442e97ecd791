// Two-view DLT against OpenCV's cv::triangulatePoints (the same unweighted algebraic least
// squares when the two confidences are equal).
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <random>
#include <vector>

#include "mbk/triangulation/weighted_dlt.hpp"
#include "support/eigen_matchers.hpp"
#include "support/random.hpp"

using namespace mbk;

TEST_CASE("Two-view weighted DLT with equal weights equals cv::triangulatePoints", "[dlt][opencv][property]") {
  const auto seed = GENERATE(take(30, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  const std::vector<Camera> cams{test::random_camera(rng, 4.0, false), test::random_camera(rng, 4.0, false)};
  const double w = test::uniform(rng, 0.3, 1.0);
  cv::Mat P1(3, 4, CV_64F), P2(3, 4, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      P1.at<double>(i, j) = cams[0].projection()(i, j);
      P2.at<double>(i, j) = cams[1].projection()(i, j);
    }
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d X = test::random_vector(rng, -1, 1);
    std::vector<observation2d<double>> obs;
    for (const auto& c : cams) {
      const Eigen::Vector2d q = c.project(X) + 3.0 * Eigen::Vector2d(g(rng), g(rng));
      obs.push_back({q.x(), q.y(), w});
    }
    cv::Mat x1 = (cv::Mat_<double>(2, 1) << obs[0].x, obs[0].y), x2 = (cv::Mat_<double>(2, 1) << obs[1].x, obs[1].y);
    cv::Mat Xh;
    cv::triangulatePoints(P1, P2, x1, x2, Xh);
    const Eigen::Vector3d ref(Xh.at<double>(0) / Xh.at<double>(3), Xh.at<double>(1) / Xh.at<double>(3),
                              Xh.at<double>(2) / Xh.at<double>(3));
    const auto r = triangulate_weighted_dlt(cams, obs);
    REQUIRE(r.ok());
    CHECK_THAT(r.value, test::IsNear(ref, 1e-9));
  }
}
