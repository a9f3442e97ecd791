// ChArUco boards: detection on photographs rendered through known cameras (charuco_renderer.hpp),
// whole and partly occluded, corner ids and sub-pixel positions against the true projections;
// calibration from partial views recovering the true camera; statuses and errors for bad input.
#include <catch2/catch.hpp>

#include <Eigen/Core>

#include <random>
#include <set>
#include <vector>

#include "mbk/calibration/charuco.hpp"
#include "mbk/opencv/charuco_detection.hpp"
#include "mbk/opencv/intrinsics.hpp"
#include "support/random.hpp"

#if MBK_HAVE_CHARUCO
#include "support/charuco_renderer.hpp"
#endif

using namespace mbk;

namespace {
// 7 x 5 squares of 40 mm, 30 mm markers: 24 inner corners, 17 markers. At 40 texels per square
// the marker margin is 5 texels and a cell of the 6-cell marker (4 bits + border) 5 texels.
const calibration::charuco_board board75{7, 5, 0.04, 0.03, "DICT_4X4_50"};
}  // namespace

TEST_CASE("ChArUco board geometry and dictionary names", "[opencv][charuco]") {
  CHECK(board75.corners() == 24);
  CHECK(board75.markers() == 17);
  // OpenCV's chessboardCorners: id = y (squares_x - 1) + x at ((x + 1) s, (y + 1) s).
  CHECK(board75.corner_point(0).isApprox(Eigen::Vector3d(0.04, 0.04, 0)));
  CHECK(board75.corner_point(7).isApprox(Eigen::Vector3d(0.08, 0.08, 0)));
  CHECK(board75.corner_point(23).isApprox(Eigen::Vector3d(0.24, 0.16, 0)));
  CHECK_THROWS_AS(board75.corner_point(24), mbk::invalid_argument);
  // On the ground: the world frame of the inner checkerboard (origin on corner 0), for any ids.
  const std::vector<int> ids{0, 1, 7, 23, 5};
  const auto Wz = board75.world_points(ids, calibration::up_axis::z);
  CHECK(Wz.row(0).isZero());
  CHECK(Wz.row(2).isApprox(Eigen::RowVector3d(0.04, -0.04, 0)));  // Z up: board Y becomes -Y
  for (const auto up : {calibration::up_axis::z, calibration::up_axis::y}) {
    const auto W = board75.world_points(ids, up);
    const auto C = board75.inner_chessboard().world_points(up);
    for (std::size_t k = 0; k < ids.size(); ++k) CHECK(W.row(index_t(k)).isApprox(C.row(ids[k])));
  }
  CHECK(board75.world_points(std::vector<int>{}, calibration::up_axis::y).rows() == 0);
  CHECK(calibration::aruco_dictionary_id("DICT_4X4_50") == 0);
  CHECK(calibration::aruco_dictionary_id("DICT_6X6_250") == 10);
  CHECK(calibration::aruco_dictionary_id("DICT_APRILTAG_36h11") == 20);
  CHECK_THROWS_WITH(calibration::aruco_dictionary_id("DICT_4x4_50"), Catch::Contains("DICT_4X4_50, DICT_4X4_100"));
  auto bad = board75;
  bad.dictionary = "DICT_9X9_50";
  CHECK_THROWS_AS(bad.validate(), mbk::invalid_argument);
  bad = board75;
  bad.marker = 0.04;  // not smaller than the square
  CHECK_THROWS_AS(bad.validate(), mbk::invalid_argument);
  bad = board75;
  bad.squares_x = 2;
  CHECK_THROWS_AS(bad.validate(), mbk::invalid_argument);
  bad = calibration::charuco_board{11, 11, 0.04, 0.03, "DICT_4X4_50"};  // 60 markers, the dictionary has 50
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("at most 50 markers"));
}

#if !MBK_HAVE_CHARUCO

TEST_CASE("Without the aruco module (pre-4.7 API) detection says so", "[opencv][charuco]") {
  STATIC_REQUIRE_FALSE(opencv::charuco_available);
  const cv::Mat blank(480, 640, CV_8U, cv::Scalar(200));
  CHECK(opencv::detect_charuco(blank, board75).status == opencv::charuco_status::aruco_unavailable);
}

#else

TEST_CASE("ChArUco detection finds the corners with their ids to sub-pixel accuracy, whole or occluded",
          "[opencv][charuco][detection]") {
  const auto seed = GENERATE(take(6, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Camera cam = test::vga_camera(rng);
  const test::charuco_renderer renderer(board75, 40);
  const auto [r, t] = renderer.random_pose(cam, rng, 0.4, 0.6, 0.5);
  // Half the cases: the squares left of the middle of square column 2 or 3 are covered.
  const bool occluded = seed % 2 == 0;
  const double cut = occluded ? (2.5 + double(seed / 2 % 2)) * board75.square : -1e9;
  CAPTURE(occluded, cut);
  const cv::Mat img = renderer.render(cam, r, t, rng, cut);
  const auto d = opencv::detect_charuco(img, board75);
  REQUIRE(d.ok());
  const auto& c = d.value;
  REQUIRE(c.ids.size() == static_cast<std::size_t>(c.corners.rows()));
  REQUIRE(c.object_points.rows() == c.corners.rows());
  if (!occluded) {
    CHECK(c.ids.size() == 24);  // every corner of a whole board
    CHECK(c.markers == 17);
  } else {
    CHECK(c.ids.size() >= 8);   // at least the 3 visible columns of 4 corners minus the border
  }
  double worst = 0;
  for (std::size_t k = 0; k < c.ids.size(); ++k) {
    const auto i = static_cast<index_t>(k);
    if (k > 0) CHECK(c.ids[k] > c.ids[k - 1]);  // sorted, no duplicate
    const Eigen::Vector3d P = board75.corner_point(c.ids[k]);
    CHECK(c.object_points.row(i).transpose().isApprox(P));
    CHECK(P.x() > cut);  // no corner from the covered part
    worst = std::max(worst, (c.corners.row(i).transpose() - renderer.true_corner(cam, r, t, c.ids[k])).norm());
  }
  CAPTURE(worst);
  // Pixels. Looser than the checkerboard detector's 0.15 on the same renderer: cornerSubPix's
  // window has to stay inside the gap between the corner and the markers (5 texels here, about
  // 6 px), which leaves fewer edge pixels to fit (measured: 0.09 - 0.23 px over the seeds).
  CHECK(worst < 0.3);
}

namespace {
/// `n` rendered ChArUco views through `cam`, every other one occluded, detected.
std::vector<opencv::point_view> charuco_views(const Camera& cam, std::mt19937& rng, int n, index_t* partial_corners = nullptr) {
  std::vector<opencv::point_view> views;
  for (const cv::Mat& img : test::charuco_renderer(board75, 40).render_views(cam, rng, n)) {
    const bool occluded = views.size() % 2 == 1;
    const auto d = opencv::detect_charuco(img, board75);
    REQUIRE(d.ok());
    if (occluded && partial_corners) *partial_corners += d.value.corners.rows();
    views.push_back({"view" + std::to_string(views.size()), d.value.object_points, d.value.corners});
  }
  return views;
}
}  // namespace

TEST_CASE("calibrate_intrinsics from partial ChArUco views recovers the camera that rendered them",
          "[opencv][charuco][intrinsics]") {
  const auto seed = GENERATE(take(3, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Camera cam = test::vga_camera(rng);
  index_t partial = 0;
  const auto views = charuco_views(cam, rng, 14, &partial);
  CHECK(partial < 7 * 24);  // the occluded views really are partial
  const auto cal = opencv::calibrate_intrinsics(views, {640, 480}, "vga");
  REQUIRE(cal.ok());
  const auto& K = cal.value.camera.intrinsics();
  const auto& K0 = cam.intrinsics();
  // Looser than the checkerboard case (0.3 %, 0.5 px): the corners are less accurate (see the
  // detection case) and the partial views cover less of the image. Measured over 13 seeds: fx
  // within 0.24 %, cx, cy within 1.6 px; bounds 0.5 % and 2 px (the real-data bound on
  // the principal point), and the errors within 4 of the standard deviations OpenCV estimates.
  const auto& sd = cal.value.stddev;
  CAPTURE(K.fx, K0.fx, K.cx, K0.cx, K.cy, K0.cy, cal.value.rms, sd[0], sd[2], sd[3]);
  CHECK(K.fx == Approx(K0.fx).epsilon(0.005));
  CHECK(K.fy == Approx(K0.fy).epsilon(0.005));
  CHECK(K.cx == Approx(K0.cx).margin(2.0));
  CHECK(K.cy == Approx(K0.cy).margin(2.0));
  CHECK(std::abs(K.fx - K0.fx) < 4 * sd[0]);
  CHECK(std::abs(K.cx - K0.cx) < 4 * sd[2]);
  CHECK(std::abs(K.cy - K0.cy) < 4 * sd[3]);
  CHECK(cal.value.rms < 0.2);
  CHECK(cal.value.kept_views() == 14);
}

TEST_CASE("ChArUco detection statuses: no board, empty image, too few corners, and an unknown dictionary throws",
          "[opencv][charuco][errors]") {
  const cv::Mat blank(480, 640, CV_8U, cv::Scalar(200));
  CHECK(opencv::detect_charuco(blank, board75).status == opencv::charuco_status::no_markers);
  CHECK(opencv::detect_charuco(cv::Mat(), board75).status == opencv::charuco_status::empty_image);
  CHECK(opencv::detect_charuco(cv::Mat(480, 640, CV_8UC3, cv::Scalar(10, 200, 30)), board75).status ==
        opencv::charuco_status::no_markers);
  auto unknown = board75;
  unknown.dictionary = "DICT_4X4_51";
  CHECK_THROWS_WITH(opencv::detect_charuco(blank, unknown), Catch::Contains("dictionary") && Catch::Contains("DICT_4X4_50"));

  std::mt19937 rng(31);
  const Camera cam = test::vga_camera(rng);
  const test::charuco_renderer renderer(board75, 40);
  const auto [r, t] = renderer.random_pose(cam, rng, 0.4, 0.5, 0.3);
  // Only the last column of corners (x = 6 s) can remain: they are on one line.
  const auto few = opencv::detect_charuco(renderer.render(cam, r, t, rng, 5.5 * board75.square), board75);
  CHECK(few.status == opencv::charuco_status::too_few_corners);
  // The same board printed from another dictionary is not this board.
  auto other = board75;
  other.dictionary = "DICT_6X6_50";
  CHECK(opencv::detect_charuco(renderer.render(cam, r, t, rng), other).status == opencv::charuco_status::no_markers);
  // A point view with fewer than 4 points is rejected before OpenCV sees it.
  std::vector<opencv::point_view> tiny{{"tiny", RowsX3<double>::Zero(3, 3), RowsX2<double>::Zero(3, 2)}};
  CHECK_THROWS_AS(opencv::calibrate_intrinsics(tiny, {640, 480}, "x"), mbk::invalid_argument);
}

#endif
