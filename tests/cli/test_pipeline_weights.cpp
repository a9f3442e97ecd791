// The pipeline's per-frame IK weights of the keypoints (pipeline/keypoint_weights.hpp): the mean
// confidence of the views the triangulation kept, the floor for samples it could not make or the
// spike rejection removed.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "pipeline/keypoint_weights.hpp"

TEST_CASE("Keypoint weights are the kept views' mean confidence, the floor where no view was kept",
          "[cli][pipeline][weights]") {
  // Property over random confidences and random kept-view masks of 3 keypoints x 5 frames x 4
  // cameras; keypoint 1 (the second column) reads 2D keypoint 2, so the column map is used.
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> conf(0.0, 1.0);
  const mbk::index_t frames = 5, cams = 4, K = 3;
  mbk::Keypoints2D kp({"c1", "c2", "c3", "c4"}, {"a", "b", "c", "d"}, frames);
  for (mbk::index_t c = 0; c < cams; ++c)
    for (mbk::index_t f = 0; f < frames; ++f)
      for (mbk::index_t k = 0; k < 4; ++k) kp.at(c, f, k) = mbk::Vec3<double>(100, 200, conf(rng));
  const std::vector<mbk::index_t> columns{0, 2, 3};
  mbk::trial_triangulation<double> tri;
  tri.markers = mbk::MarkerTrajectory(std::vector<std::string>{"a", "c", "d"}, frames, 30.0);
  tri.cameras = cams;
  tri.points.resize(static_cast<std::size_t>(frames * K));
  for (mbk::index_t f = 0; f < frames; ++f)
    for (mbk::index_t k = 0; k < K; ++k) {
      auto& p = tri.points[static_cast<std::size_t>(f * K + k)];
      p.cameras_used = std::uniform_int_distribution<std::uint64_t>(0, 15)(rng);
      p.status = p.cameras_used ? mbk::point_status::ok : mbk::point_status::too_few_views;
      p.position = mbk::Vec3<double>(0.1 * double(k), 0.2, 1.0);
      tri.markers.frame(f).row(k) = p.position.transpose();
    }
  auto after_spikes = tri.markers;
  after_spikes.frame(2).row(1).setConstant(std::nan(""));  // a rejected spike
  const double floor = 0.05;
  const auto w = mbk::pipeline::keypoint_confidence_weights(tri, after_spikes, kp, columns, floor);
  REQUIRE(w.rows() == frames);
  REQUIRE(w.cols() == K);
  for (mbk::index_t f = 0; f < frames; ++f)
    for (mbk::index_t k = 0; k < K; ++k) {
      CAPTURE(f, k);
      const auto& p = tri.point(f, k);
      double sum = 0;
      int n = 0;
      for (mbk::index_t c = 0; c < cams; ++c)
        if ((p.cameras_used >> c) & 1u) {
          sum += kp.at(c, f, columns[static_cast<std::size_t>(k)]).z();
          ++n;
        }
      const bool usable = p.ok() && !(f == 2 && k == 1);
      const double expected = usable ? std::max(floor, sum / n) : floor;
      CHECK(w(f, k) == Approx(expected).margin(1e-12));
    }
  // A trajectory of other keypoints than the triangulation's is rejected.
  mbk::MarkerTrajectory other(std::vector<std::string>{"a", "c"}, frames, 30.0);
  CHECK_THROWS_AS(mbk::pipeline::keypoint_confidence_weights(tri, other, kp, {0, 2}, floor), mbk::invalid_argument);
  CHECK_THROWS_AS(mbk::pipeline::keypoint_confidence_weights(tri, after_spikes, kp, columns, 0.0), mbk::invalid_argument);
}
