// Calibration from images with exactly known cameras (board_renderer.hpp): corner detection
// accuracy, canonical corner order, intrinsic calibration recovering the true camera, outlier
// rejection, board-on-the-ground extrinsics in both world conventions, scene-point poses, and the
// image / video sources.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include "support/board_renderer.hpp"
#include "mbk/opencv/chessboard_detection.hpp"
#include "mbk/opencv/extrinsics.hpp"
#include "mbk/opencv/image_source.hpp"
#include "mbk/opencv/intrinsics.hpp"
#include "support/eigen_matchers.hpp"
#include "support/random.hpp"
#include "support/temp_dir.hpp"

using namespace mbk;
using mbk::test::uniform;

namespace {

const calibration::chessboard board96{9, 6, 0.025};

double max_corner_error(const RowsX2<double>& a, const RowsX2<double>& b) { return (a - b).rowwise().norm().maxCoeff(); }

}  // namespace

TEST_CASE("Detection finds every corner of a rendered board to sub-pixel accuracy", "[opencv][detection]") {
  const auto seed = GENERATE(take(6, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Camera cam = test::vga_camera(rng);
  const test::board_renderer renderer(board96);
  const auto [r, t] = renderer.random_pose(cam, rng, 0.35, 0.55);
  const cv::Mat img = renderer.render(cam, r, t, rng);
  const RowsX2<double> truth = renderer.true_corners(cam, r, t);

  opencv::detection_options classic;
  classic.sector_based_fallback = false;
  classic.canonical_orientation = true;  // the detector's own order may start at any grid corner
  const auto a = opencv::detect_chessboard(img, board96, classic);
  REQUIRE(a.ok());
  CHECK(a.value.detector == opencv::corner_detector::classic);
  CHECK_FALSE(a.value.orientation_ambiguous);
  CHECK(max_corner_error(a.value.corners, truth) < 0.15);

  opencv::detection_options sb = classic;
  sb.classic = false;
  sb.sector_based_fallback = true;
  const auto b = opencv::detect_chessboard(img, board96, sb);
  REQUIRE(b.ok());
  CHECK(b.value.detector == opencv::corner_detector::sector_based);
  CHECK(max_corner_error(b.value.corners, truth) < 0.15);
}

TEST_CASE("Canonical orientation gives the board's own corner order at any roll", "[opencv][detection]") {
  // The detector starts from any grid corner; after normalisation corner 0 must be the board's
  // corner 0 whether the board is turned by 0, 90, 180 or 270 degrees in the image (the cameras of
  // a capture see the board on the ground from all sides). 9 + 6 is odd, so nothing is ambiguous.
  const auto seed = GENERATE(take(8, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  Camera cam = test::vga_camera(rng);
  const test::board_renderer renderer(board96);
  const auto [r, t, roll] = test::turned_pose(renderer, cam, rng, board96, 0.55, 0.7, 0.4);
  CAPTURE(roll);
  const cv::Mat img = renderer.render(cam, r, t, rng);
  const RowsX2<double> truth = renderer.true_corners(cam, r, t);
  opencv::detection_options opt;
  opt.canonical_orientation = true;
  const auto d = opencv::detect_chessboard(img, board96, opt);
  REQUIRE(d.ok());
  CHECK_FALSE(d.value.orientation_ambiguous);
  CHECK(max_corner_error(d.value.corners, truth) < 0.15);
}

TEST_CASE("Canonical orientation reports the half-turn ambiguity of a cols + rows even board", "[opencv][detection]") {
  const calibration::chessboard b{7, 5, 0.03};
  std::mt19937 rng(4);
  const Camera cam = test::vga_camera(rng);
  const test::board_renderer renderer(b);
  const auto [r, t] = renderer.random_pose(cam, rng, 0.45, 0.6, 0.3);
  opencv::detection_options opt;
  opt.canonical_orientation = true;
  const auto d = opencv::detect_chessboard(renderer.render(cam, r, t, rng), b, opt);
  REQUIRE(d.ok());
  CHECK(d.value.orientation_ambiguous);
}

TEST_CASE("Detection statuses: an image without a board, an empty image", "[opencv][detection][errors]") {
  const cv::Mat blank(480, 640, CV_8U, cv::Scalar(200));
  CHECK(opencv::detect_chessboard(blank, board96).status == opencv::detection_status::not_found);
  CHECK(opencv::detect_chessboard(cv::Mat(), board96).status == opencv::detection_status::empty_image);
  // Colour and 16-bit images are converted, not rejected.
  const cv::Mat colour(480, 640, CV_8UC3, cv::Scalar(10, 200, 30));
  CHECK(opencv::detect_chessboard(colour, board96).status == opencv::detection_status::not_found);
  const cv::Mat deep(480, 640, CV_16U, cv::Scalar(40000));
  CHECK(opencv::detect_chessboard(deep, board96).status == opencv::detection_status::not_found);
  CHECK_THROWS_AS(opencv::detect_chessboard(blank, calibration::chessboard{1, 6, 0.025}), mbk::invalid_argument);
  CHECK_THROWS_AS(opencv::detect_chessboard(blank, calibration::chessboard{9, 6, 0.0}), mbk::invalid_argument);
}

namespace {
/// `n` rendered views of board96 through `cam`, detected.
std::vector<opencv::board_view> rendered_views(const Camera& cam, std::mt19937& rng, int n,
                                               std::vector<cv::Mat>* images = nullptr) {
  const test::board_renderer renderer(board96);
  std::vector<opencv::board_view> views;
  while (static_cast<int>(views.size()) < n) {
    const auto [r, t] = renderer.random_pose(cam, rng, 0.3, 0.6);
    const cv::Mat img = renderer.render(cam, r, t, rng);
    const auto d = opencv::detect_chessboard(img, board96);
    REQUIRE(d.ok());
    views.push_back({"view" + std::to_string(views.size()), d.value.corners});
    if (images) images->push_back(img);
  }
  return views;
}
}  // namespace

TEST_CASE("calibrate_intrinsics recovers the camera that rendered the views", "[opencv][intrinsics]") {
  const auto seed = GENERATE(take(3, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Camera cam = test::vga_camera(rng);
  const auto views = rendered_views(cam, rng, 12);
  const auto cal = opencv::calibrate_intrinsics(views, board96, {640, 480}, "vga");
  REQUIRE(cal.ok());
  const auto& K = cal.value.camera.intrinsics();
  const auto& K0 = cam.intrinsics();
  CHECK(K.fx == Approx(K0.fx).epsilon(0.003));
  CHECK(K.fy == Approx(K0.fy).epsilon(0.003));
  CHECK(K.cx == Approx(K0.cx).margin(0.5));
  CHECK(K.cy == Approx(K0.cy).margin(0.5));
  CHECK(cal.value.camera.distortion().coeffs[0] == Approx(cam.distortion().coeffs[0]).margin(0.02));
  CHECK(cal.value.rms < 0.15);
  CHECK(cal.value.kept_views() == 12);
  CHECK(cal.value.camera.name() == "vga");
  CHECK(cal.value.camera.distortion().count == 5);
  // The calibrated camera's rays agree with the true ones wherever the boards were seen (what
  // matters downstream, whatever the trade-offs between individual parameters; outside the seen
  // area the distortion polynomial is an extrapolation).
  Eigen::RowVector2d lo = views[0].corners.colwise().minCoeff(), hi = views[0].corners.colwise().maxCoeff();
  for (const auto& v : views) {
    lo = lo.cwiseMin(v.corners.colwise().minCoeff());
    hi = hi.cwiseMax(v.corners.colwise().maxCoeff());
  }
  double worst = 0;
  for (double y = lo.y(); y <= hi.y(); y += 20)
    for (double x = lo.x(); x <= hi.x(); x += 20) {
      const Eigen::Vector2d n0 = cam.intrinsics().to_normalised(cam.undistort_pixel({x, y}));
      const Eigen::Vector2d n1 = cal.value.camera.intrinsics().to_normalised(cal.value.camera.undistort_pixel({x, y}));
      worst = std::max(worst, (n1 - n0).norm() * K0.fx);
    }
  CHECK(worst < 1.0);  // pixels
}

TEST_CASE("Outlier rejection drops a view with corrupted corners and reports it", "[opencv][intrinsics]") {
  std::mt19937 rng(77);
  const Camera cam = test::vga_camera(rng);
  auto views = rendered_views(cam, rng, 8);
  // View 3: corners displaced by up to 4 px, as a blurred or mis-detected image gives.
  for (index_t i = 0; i < views[3].corners.rows(); ++i)
    views[3].corners.row(i) += Eigen::RowVector2d(uniform(rng, -4, 4), uniform(rng, -4, 4));
  const auto with = opencv::calibrate_intrinsics(views, board96, {640, 480}, "vga");
  REQUIRE(with.ok());
  CHECK(with.value.views[3].rejected);
  CHECK(with.value.views[3].rms > 1.0);
  CHECK(with.value.kept_views() == 7);
  CHECK(with.value.rms < 0.15);
  for (int i : {0, 1, 2, 4, 5, 6, 7}) CHECK_FALSE(with.value.views[static_cast<std::size_t>(i)].rejected);

  opencv::intrinsics_options keep;
  keep.reject_outliers = false;
  const auto without = opencv::calibrate_intrinsics(views, board96, {640, 480}, "vga", keep);
  REQUIRE(without.ok());
  CHECK(without.value.kept_views() == 8);
  CHECK(without.value.rms > 2 * with.value.rms);
}

TEST_CASE("calibrate_intrinsics statuses and argument checks", "[opencv][intrinsics][errors]") {
  std::mt19937 rng(5);
  const Camera cam = test::vga_camera(rng);
  auto views = rendered_views(cam, rng, 3);
  opencv::intrinsics_options opt;
  opt.min_views = 4;
  const auto few = opencv::calibrate_intrinsics(views, board96, {640, 480}, "c", opt);
  CHECK(few.status == opencv::intrinsics_status::too_few_views);
  CHECK(std::isnan(few.value.rms));
  CHECK(std::isnan(few.value.camera.intrinsics().fx));
  // Every corner of every view at one pixel: no homography exists.
  std::vector<opencv::board_view> same(4, views[0]);
  for (auto& v : same) v.corners.setConstant(100.0);
  const auto degenerate = opencv::calibrate_intrinsics(same, board96, {640, 480}, "c");
  CHECK_FALSE(degenerate.ok());
  CHECK(std::isnan(degenerate.value.rms));
  views[1].corners.conservativeResize(10, 2);
  CHECK_THROWS_AS(opencv::calibrate_intrinsics(views, board96, {640, 480}, "c"), mbk::invalid_argument);
  opencv::intrinsics_options bad;
  bad.distortion_coefficients = 8;
  CHECK_THROWS_AS(opencv::calibrate_intrinsics(views, board96, {640, 480}, "c", bad), mbk::invalid_argument);
}

TEST_CASE("Four distortion coefficients hold k3 at zero", "[opencv][intrinsics]") {
  std::mt19937 rng(8);
  const Camera cam = test::vga_camera(rng);
  const auto views = rendered_views(cam, rng, 10);
  opencv::intrinsics_options opt;
  opt.distortion_coefficients = 4;
  opt.fix_aspect_ratio = true;
  const auto cal = opencv::calibrate_intrinsics(views, board96, {640, 480}, "c", opt);
  REQUIRE(cal.ok());
  CHECK(cal.value.camera.distortion().count == 4);
  CHECK(cal.value.camera.distortion().coeffs[4] == 0.0);
  CHECK(cal.value.camera.intrinsics().fx == cal.value.camera.intrinsics().fy);
  CHECK(cal.value.camera.intrinsics().fx == Approx(cam.intrinsics().fx).epsilon(0.01));
}

TEST_CASE("estimate_pose recovers random camera poses from exact correspondences", "[opencv][extrinsics]") {
  const auto seed = GENERATE(take(25, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Camera truth = mbk::test::random_camera(rng);
  const bool planar = seed % 2 == 0;
  CAPTURE(planar);
  RowsX3<double> world(12, 3);
  RowsX2<double> image(12, 2);
  for (index_t i = 0; i < 12; ++i) {
    world.row(i) = mbk::test::random_vector(rng, -1, 1).transpose();
    if (planar) world(i, 2) = 0;
    image.row(i) = truth.project(world.row(i).transpose()).transpose();
  }
  const auto p = opencv::estimate_pose(truth, world, image);
  REQUIRE(p.ok());
  CHECK(p.value.rms < 1e-6);
  CHECK_THAT(p.value.rvec, mbk::test::IsNear(truth.rotation_vector(), 1e-7));
  CHECK_THAT(p.value.tvec, mbk::test::IsNear(truth.translation(), 1e-6));

  // With 0.5 px noise the camera centre stays within a few centimetres at 4 m.
  for (index_t i = 0; i < 12; ++i) image.row(i) += Eigen::RowVector2d(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5));
  const auto n = opencv::estimate_pose(truth, world, image);
  REQUIRE(n.ok());
  CHECK(n.value.rms < 0.5);
  Camera est = truth;
  est.set_pose(n.value.rvec, n.value.tvec);
  CHECK((est.position() - truth.position()).norm() < 0.05);
}

TEST_CASE("estimate_pose statuses: too few points, missing rows skipped, a point behind the camera",
          "[opencv][extrinsics][errors]") {
  std::mt19937 rng(12);
  const Camera truth = mbk::test::random_camera(rng);
  RowsX3<double> world(9, 3);
  RowsX2<double> image(9, 2);
  for (index_t i = 0; i < 9; ++i) {
    world.row(i) = mbk::test::random_vector(rng, -1, 1).transpose();
    image.row(i) = truth.project(world.row(i).transpose()).transpose();
  }
  // Rows with NaN are skipped: 3 usable rows are too few.
  RowsX3<double> w3 = world;
  w3.bottomRows(6).setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto few = opencv::estimate_pose(truth, w3, image);
  CHECK(few.status == opencv::pose_status::too_few_points);
  CHECK_FALSE(few.value.rvec.allFinite());
  // Four usable rows suffice, and the skipped rows have a NaN error.
  RowsX3<double> w4 = world;
  w4.bottomRows(5).setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto four = opencv::estimate_pose(truth, w4, image);
  REQUIRE(four.ok());
  CHECK(std::isnan(four.value.errors[8]));
  CHECK(four.value.errors[0] < 1e-6);
  // A listed point that is behind the true camera (so cannot have been seen there).
  RowsX3<double> wb = world;
  wb.row(8) = (truth.position() + 2.0 * (truth.position() - world.row(0).transpose())).transpose();
  const auto behind = opencv::estimate_pose(truth, wb, image);
  CHECK(behind.status == opencv::pose_status::behind_camera);
  // Mismatched sizes are a programming error.
  CHECK_THROWS_AS(opencv::estimate_pose(truth, world, image.topRows(5)), mbk::invalid_argument);
}

TEST_CASE("A board on the ground gives the camera pose in the Z-up and Y-up world frames", "[opencv][extrinsics]") {
  const auto seed = GENERATE(take(4, random(std::uint32_t{1}, std::uint32_t{1000000})));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const calibration::chessboard b{7, 4, 0.06};  // 7 + 4 odd: the origin is unambiguous
  Camera cam = test::vga_camera(rng);
  const test::board_renderer renderer(b);
  // The camera looks down at the board from any side (a half turn included).
  const auto [r, t, roll] = test::turned_pose(renderer, cam, rng, b, 1.0, 1.3, 0.5);
  CAPTURE(roll);
  const Eigen::Matrix3d R = rodrigues_to_matrix<double>(r);
  opencv::detection_options opt;
  opt.canonical_orientation = true;
  const auto d = opencv::detect_chessboard(renderer.render(cam, r, t, rng), b, opt);
  REQUIRE(d.ok());
  for (const auto up : {calibration::up_axis::z, calibration::up_axis::y}) {
    const auto p = opencv::estimate_pose(cam, b.world_points(up), d.value.corners);
    REQUIRE(p.ok());
    CHECK(p.value.rms < 0.1);
    // Expected: world -> camera = (board -> camera) o (world -> board).
    const Eigen::Matrix3d Rwc = R * calibration::chessboard::board_to_world(up).transpose();
    const Eigen::Matrix3d Rest = rodrigues_to_matrix<double>(p.value.rvec);
    CHECK((Rest - Rwc).norm() < 3e-3);
    CHECK((p.value.tvec - t).norm() < 1e-3 * t.norm());
    // The camera is above the ground: positive height along the up axis.
    Camera posed = cam;
    posed.set_pose(p.value.rvec, p.value.tvec);
    CHECK(posed.position()[up == calibration::up_axis::z ? 2 : 1] > 0.3);
  }
}

TEST_CASE("Image folders are listed in natural order, unreadable images are io errors", "[opencv][io]") {
  const auto dir = test::temp_dir("images");
  const cv::Mat img(8, 8, CV_8U, cv::Scalar(100));
  for (const char* n : {"img10.png", "img2.PNG", "img1.jpg"}) REQUIRE(cv::imwrite((dir / n).string(), img));
  { std::ofstream(dir / "notes.txt") << "not an image"; }
  { std::ofstream(dir / "broken.png") << "not a png"; }
  std::filesystem::create_directory(dir / "sub.png");  // a folder, not a file
  const auto files = opencv::list_images(dir);
  REQUIRE(files.size() == 4);
  CHECK(files[0].filename() == "broken.png");
  CHECK(files[1].filename() == "img1.jpg");
  CHECK(files[2].filename() == "img2.PNG");
  CHECK(files[3].filename() == "img10.png");
  CHECK(opencv::read_grey_image(files[3]).size() == cv::Size(8, 8));
  CHECK_THROWS_AS(opencv::read_grey_image(files[0]), mbk::io_error);
  CHECK_THROWS_AS(opencv::read_grey_image(dir / "absent.png"), mbk::io_error);
  CHECK_THROWS_AS(opencv::list_images(dir / "absent"), mbk::io_error);
  std::filesystem::remove_all(dir);
}

TEST_CASE("Video frames are sampled every N seconds and calibrate like the images", "[opencv][video]") {
  std::mt19937 rng(31);
  const Camera cam = test::vga_camera(rng);
  std::vector<cv::Mat> images;
  const auto views = rendered_views(cam, rng, 6, &images);
  const auto dir = test::temp_dir("video");
  const auto file = dir / "board.avi";
  {
    // 10 fps, each board pose held for 5 frames (0.5 s); FFV1 is lossless, so the sampled frames
    // are the rendered images.
    cv::VideoWriter w(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 10.0, cv::Size(640, 480));
    REQUIRE(w.isOpened());
    cv::Mat bgr;
    for (const cv::Mat& img : images) {
      cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
      for (int k = 0; k < 5; ++k) w.write(bgr);
    }
  }
  std::vector<opencv::board_view> sampled;
  std::vector<long> indices;
  const long n = opencv::sample_video(file, 0.5, [&](const opencv::video_frame& f) {
    indices.push_back(f.index);
    const auto d = opencv::detect_chessboard(f.image, board96);
    if (d.ok()) sampled.push_back({"frame" + std::to_string(f.index), d.value.corners});
    return true;
  });
  CHECK(n == 6);
  CHECK(indices == std::vector<long>{0, 5, 10, 15, 20, 25});
  REQUIRE(sampled.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) CHECK(max_corner_error(sampled[i].corners, views[i].corners) < 1e-3);
  // Stopping early.
  long seen = 0;
  CHECK(opencv::sample_video(file, 0.1, [&](const opencv::video_frame&) { return ++seen < 3; }) == 3);
  CHECK_THROWS_AS(opencv::sample_video(dir / "absent.avi", 1.0, [](const opencv::video_frame&) { return true; }), mbk::io_error);
  { std::ofstream(dir / "fake.mp4") << "not a video"; }
  CHECK_THROWS_AS(opencv::sample_video(dir / "fake.mp4", 1.0, [](const opencv::video_frame&) { return true; }), mbk::io_error);
  CHECK_THROWS_AS(opencv::sample_video(file, 0.0, [](const opencv::video_frame&) { return true; }), mbk::invalid_argument);
  std::filesystem::remove_all(dir);
}
