// mbk calib intrinsics / extrinsics end to end. With OpenCV: rendered photographs of known
// cameras (checkerboards: tests/support/board_renderer.hpp; ChArUco boards, with the aruco module:
// charuco_renderer.hpp) go in, the calibration file that comes out must hold those cameras; bad
// input exits 1 (2 for usage) and writes nothing. Without OpenCV: both subcommands say that the
// build has no OpenCV component.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "mbk/io/calibration.hpp"
#include "support/run_cli.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#if MBK_HAVE_OPENCV
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mbk/opencv/charuco_detection.hpp"
#include "mbk/opencv/chessboard_detection.hpp"
#include "mbk/opencv/image_source.hpp"
#include "mbk/opencv/intrinsics.hpp"
#include "support/board_renderer.hpp"
#if MBK_HAVE_CHARUCO
#include "support/charuco_renderer.hpp"
#endif
#endif

namespace fs = std::filesystem;
using mbk::test::run_cli;

#if !MBK_HAVE_OPENCV

TEST_CASE("Without OpenCV, calib intrinsics and extrinsics say the build lacks the component", "[cli][calib][minimal]") {
  const auto dir = mbk::test::temp_dir("noopencv");
  const auto i = run_cli({"calib", "intrinsics", "--images", dir.string(), "--board", "9x6", "--square", "0.025", "--out",
                          (dir / "c.toml").string()});
  CHECK(i.status == 1);
  CHECK_THAT(i.err, Catch::Contains("no OpenCV component"));
  CHECK(std::count(i.err.begin(), i.err.end(), '\n') == 1);
  const auto e = run_cli({"calib", "extrinsics", "--intrinsics", (dir / "c.toml").string(), "--out",
                          (dir / "o.toml").string(), "--points", (dir / "p.txt").string()});
  CHECK(e.status == 1);
  CHECK_THAT(e.err, Catch::Contains("no OpenCV component"));
  // The help still documents the command, and says why it cannot run here.
  const auto h = run_cli({"calib", "intrinsics", "--help"});
  CHECK(h.status == 0);
  CHECK_THAT(h.out, Catch::Contains("NOT AVAILABLE"));
  CHECK_THAT(h.out, Catch::Contains("--board"));
  // A ChArUco board too (its parsing needs no OpenCV), intrinsics and extrinsics.
  const auto c = run_cli({"calib", "intrinsics", "--images", dir.string(), "--board", "charuco:7x5", "--square", "0.04",
                          "--marker", "0.03", "--out", (dir / "c.toml").string()});
  CHECK(c.status == 1);
  CHECK_THAT(c.err, Catch::Contains("no OpenCV component"));
  const auto ce = run_cli({"calib", "extrinsics", "--intrinsics", (dir / "c.toml").string(), "--images", dir.string(), "--board",
                           "charuco:7x5", "--square", "0.04", "--marker", "0.03", "--out", (dir / "o.toml").string()});
  CHECK(ce.status == 1);
  CHECK_THAT(ce.err, Catch::Contains("no OpenCV component"));
  // Usage errors are still usage errors.
  CHECK(run_cli({"calib", "intrinsics", "--board", "9x6"}).status == 2);
  CHECK(run_cli({"calib", "intrinsics", "--images", dir.string(), "--board", "charuco:7x5", "--square", "0.04", "--marker",
                 "0.05", "--out", (dir / "c.toml").string()})
            .status == 2);
  CHECK_FALSE(fs::exists(dir / "c.toml"));
  CHECK_FALSE(fs::exists(dir / "o.toml"));
  fs::remove_all(dir);
}

#else

namespace {

const mbk::calibration::chessboard board96{9, 6, 0.025};

/// Writes `n` rendered views of board96 through `cam` as PNG files in `dir`.
void write_board_images(const mbk::Camera& cam, std::mt19937& rng, int n, const fs::path& dir) {
  fs::create_directories(dir);
  const mbk::test::board_renderer renderer(board96);
  for (int i = 0; i < n; ++i) {
    const auto [r, t] = renderer.random_pose(cam, rng, 0.3, 0.6);
    REQUIRE(cv::imwrite((dir / ("view" + std::to_string(i + 1) + ".png")).string(), renderer.render(cam, r, t, rng)));
  }
}

}  // namespace

TEST_CASE("calib intrinsics recovers the camera of rendered images, --update keeps other cameras", "[cli][calib][opencv]") {
  const auto dir = mbk::test::temp_dir("intr");
  std::mt19937 rng(2024);
  const mbk::Camera truth = mbk::test::vga_camera(rng);
  write_board_images(truth, rng, 10, dir / "imgs");
  { std::ofstream(dir / "imgs" / "readme.txt") << "not an image"; }
  const auto r = run_cli({"calib", "intrinsics", "--images", (dir / "imgs").string(), "--board", "9x6", "--square", "0.025",
                          "--out", (dir / "c.toml").string(), "--camera-name", "vga"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("camera vga: 10 images, board found in 10"));
  CHECK_THAT(r.out, Catch::Contains("view10.png"));
  const mbk::CameraSet cams = mbk::io::read_calibration(dir / "c.toml");
  REQUIRE(cams.size() == 1);
  CHECK(cams[0].name() == "vga");
  CHECK(cams[0].image_size() == truth.image_size());
  CHECK(cams[0].intrinsics().fx == Approx(truth.intrinsics().fx).epsilon(0.003));
  CHECK(cams[0].intrinsics().cy == Approx(truth.intrinsics().cy).margin(0.5));
  CHECK(cams[0].distortion().count == 5);

  // --update into a file with another camera and a pose: the other camera is untouched, the
  // recalibrated one keeps its pose and gets the new intrinsics.
  mbk::CameraSet two;
  two.add(mbk::Camera("other", {100, 100}, {90, 90, 50, 50, 0}, {}, {0.1, 0.2, 0.3}, {1, 2, 3}));
  two.add(mbk::Camera("vga", {640, 480}, {1, 1, 1, 1, 0}, {}, {0.3, 0.2, 0.1}, {3, 2, 1}));
  mbk::io::write_calibration(dir / "two.yml", two);
  REQUIRE(run_cli({"calib", "intrinsics", "--images", (dir / "imgs").string(), "--board", "9x6", "--square", "0.025",
                   "--out", (dir / "two.yml").string(), "--camera-name", "vga", "--update", "--dist", "4"})
              .status == 0);
  const mbk::CameraSet back = mbk::io::read_calibration(dir / "two.yml");
  REQUIRE(back.size() == 2);
  CHECK(back[0].intrinsics().fx == 90);
  CHECK(back[1].translation() == Eigen::Vector3d(3, 2, 1));
  CHECK(back[1].intrinsics().fx == Approx(truth.intrinsics().fx).epsilon(0.005));
  CHECK(back[1].distortion().count == 4);
  fs::remove_all(dir);
}

TEST_CASE("calib intrinsics calibrates one camera per sub-folder (Pose2Sim's layout)", "[cli][calib][opencv]") {
  const auto dir = mbk::test::temp_dir("intr2");
  std::mt19937 rng(99);
  const mbk::Camera a = mbk::test::vga_camera(rng), b = mbk::test::vga_camera(rng);
  write_board_images(a, rng, 6, dir / "intrinsics" / "int_cam01_img");
  write_board_images(b, rng, 6, dir / "intrinsics" / "int_cam02_img");
  const auto r = run_cli({"calib", "intrinsics", "--images", (dir / "intrinsics").string(), "--board", "9x6", "--square",
                          "0.025", "--out", (dir / "c.toml").string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const mbk::CameraSet cams = mbk::io::read_calibration(dir / "c.toml");
  REQUIRE(cams.names() == std::vector<std::string>{"cam01", "cam02"});
  CHECK(cams[0].intrinsics().fx == Approx(a.intrinsics().fx).epsilon(0.005));
  CHECK(cams[1].intrinsics().fx == Approx(b.intrinsics().fx).epsilon(0.005));
  // --camera-name cannot name two cameras.
  CHECK(run_cli({"calib", "intrinsics", "--images", (dir / "intrinsics").string(), "--board", "9x6", "--square", "0.025",
                 "--out", (dir / "d.toml").string(), "--camera-name", "x"})
            .status == 2);
  CHECK_FALSE(fs::exists(dir / "d.toml"));
  fs::remove_all(dir);
}

TEST_CASE("calib intrinsics on OpenCV's left images equals the library's calibration", "[cli][calib][opencv][shared]") {
  MBK_REQUIRE_SHARED("opencv-chessboard/left01.jpg");
  const auto dir = mbk::test::temp_dir("intr3");
  const fs::path data = mbk::test::shared_path("opencv-chessboard");
  const auto r = run_cli({"calib", "intrinsics", "--images", data.string(), "--pattern", "left*.jpg", "--board", "9x6",
                          "--square", "0.025", "--out", (dir / "left.yml").string(), "--camera-name", "left"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("13 images, board found in 13"));
  std::vector<mbk::opencv::board_view> views;
  for (const auto& f : mbk::opencv::list_images(data))
    if (f.filename().string().starts_with("left"))
      views.push_back({f.filename().string(), mbk::opencv::detect_chessboard(mbk::opencv::read_grey_image(f), board96).value.corners});
  const auto lib = mbk::opencv::calibrate_intrinsics(views, board96, {640, 480}, "left");
  REQUIRE(lib.ok());
  const mbk::CameraSet cams = mbk::io::read_calibration(dir / "left.yml");
  REQUIRE(cams.size() == 1);
  CHECK(cams[0].intrinsics().fx == Approx(lib.value.camera.intrinsics().fx).epsilon(1e-12));
  CHECK(cams[0].intrinsics().cx == Approx(lib.value.camera.intrinsics().cx).epsilon(1e-12));
  CHECK(cams[0].distortion().coeffs[4] == Approx(lib.value.camera.distortion().coeffs[4]).epsilon(1e-12));
  fs::remove_all(dir);
}

TEST_CASE("calib intrinsics: usage errors exit 2, data errors exit 1, nothing is written", "[cli][calib][opencv][errors]") {
  const auto dir = mbk::test::temp_dir("intr4");
  const std::string out = (dir / "c.toml").string();
  fs::create_directories(dir / "blank");
  for (int i = 0; i < 3; ++i)
    REQUIRE(cv::imwrite((dir / "blank" / ("b" + std::to_string(i) + ".png")).string(), cv::Mat(480, 640, CV_8U, cv::Scalar(200))));
  const std::string imgs = (dir / "blank").string();
  CHECK(run_cli({"calib", "intrinsics", "--images", imgs, "--square", "0.025", "--out", out}).status == 2);  // no --board
  CHECK(run_cli({"calib", "intrinsics", "--images", imgs, "--board", "9by6", "--square", "0.025", "--out", out}).status == 2);
  CHECK(run_cli({"calib", "intrinsics", "--images", imgs, "--board", "9x6", "--square", "-1", "--out", out}).status == 2);
  CHECK(run_cli({"calib", "intrinsics", "--images", imgs, "--video", "v.mp4", "--board", "9x6", "--square", "0.025", "--out", out})
            .status == 2);
  CHECK(run_cli({"calib", "intrinsics", "--images", imgs, "--board", "9x6", "--square", "0.025", "--out", (dir / "c.qca.txt").string()})
            .status == 2);
  CHECK(run_cli({"calib", "intrinsics", "--images", imgs, "--board", "9x6", "--square", "0.025", "--out", out, "--dist", "3"})
            .status == 2);
  const auto none = run_cli({"calib", "intrinsics", "--images", imgs, "--board", "9x6", "--square", "0.025", "--out", out});
  CHECK(none.status == 1);
  CHECK_THAT(none.err, Catch::Contains("(" + imgs + "): the board was found in 0 of 3 images"));
  CHECK_THAT(none.out, Catch::Contains("no board"));
  const auto missing = run_cli({"calib", "intrinsics", "--images", (dir / "absent").string(), "--board", "9x6", "--square",
                                "0.025", "--out", out});
  CHECK(missing.status == 1);
  CHECK_THAT(missing.err, Catch::Contains("absent"));
  const auto video = run_cli({"calib", "intrinsics", "--video", (dir / "absent.mp4").string(), "--board", "9x6", "--square",
                              "0.025", "--out", out});
  CHECK(video.status == 1);
  CHECK_THAT(video.err, Catch::Contains("absent.mp4"));
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

namespace {

/// Three cameras looking down from different sides at a board on the ground whose inner corners
/// are the checkerboard `b`, turned at random about each optical axis; writes intrinsics-only
/// `intr.toml` and one image per camera in `dir/ext`, drawn by `render(camera index, camera, r, t)`
/// with (r, t) the pose of `b`'s frame (origin on its first corner). Returns the true cameras
/// (poses world -> camera, world frame Z-up on the board).
template <class Render>
mbk::CameraSet ground_scene(const fs::path& dir, std::mt19937& rng, const mbk::calibration::chessboard& b, double min_dist,
                            double max_dist, Render render) {
  const mbk::test::board_renderer renderer(b);
  const Eigen::Matrix3d board_to_world = mbk::calibration::chessboard::board_to_world(mbk::calibration::up_axis::z);
  mbk::CameraSet truth, intr;
  fs::create_directories(dir / "ext");
  for (int c = 1; c <= 3; ++c) {
    mbk::Camera cam = mbk::test::vga_camera(rng);
    cam.set_name("cam_0" + std::to_string(c));
    const auto [r, t, roll] = mbk::test::turned_pose(renderer, cam, rng, b, min_dist, max_dist, 0.5);
    REQUIRE(cv::imwrite((dir / "ext" / ("cam0" + std::to_string(c) + "_ext.png")).string(), render(c, cam, r, t)));
    intr.add(cam);
    // world -> camera = (board -> camera) o (world -> board).
    cam.set_pose(mbk::matrix_to_rodrigues<double>(mbk::rodrigues_to_matrix<double>(r) * board_to_world.transpose()), t);
    truth.add(cam);
  }
  mbk::io::write_calibration(dir / "intr.toml", intr);
  return truth;
}

}  // namespace

TEST_CASE("calib extrinsics from a board on the ground gives every camera's true pose", "[cli][calib][opencv]") {
  const auto dir = mbk::test::temp_dir("extr");
  std::mt19937 rng(7);
  const mbk::calibration::chessboard b{7, 4, 0.06};
  const mbk::test::board_renderer renderer(b);
  const mbk::CameraSet truth = ground_scene(dir, rng, b, 1.0, 1.3, [&](int, const mbk::Camera& cam, const Eigen::Vector3d& r,
                                                                      const Eigen::Vector3d& t) {
    return renderer.render(cam, r, t, rng);
  });
  const auto r = run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--images",
                          (dir / "ext").string(), "--board", "7x4", "--square", "0.06", "--out", (dir / "c.toml").string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const mbk::CameraSet cams = mbk::io::read_calibration(dir / "c.toml");
  REQUIRE(cams.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CAPTURE(i);
    CHECK((cams[i].rotation() - truth[i].rotation()).norm() < 3e-3);
    CHECK((cams[i].position() - truth[i].position()).norm() < 5e-3);  // metres, cameras ~1.2 m away
    CHECK(cams[i].position().z() > 0.5);                               // above the ground, Z up
  }
  CHECK(cams.metadata.error > 0);
  CHECK(cams.metadata.error < 0.1);
  // Y up: the same cameras, the world turned by -90 degrees about X (y_new = z_old).
  REQUIRE(run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--images", (dir / "ext").string(),
                   "--board", "7x4", "--square", "0.06", "--up", "y", "--out", (dir / "y.toml").string()})
              .status == 0);
  const mbk::CameraSet ycams = mbk::io::read_calibration(dir / "y.toml");
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d z = cams[i].position(), y = ycams[i].position();
    CHECK(y.x() == Approx(z.x()).margin(1e-6));
    CHECK(y.y() == Approx(z.z()).margin(1e-6));
    CHECK(y.z() == Approx(-z.y()).margin(1e-6));
  }
  fs::remove_all(dir);
}

TEST_CASE("calib extrinsics --points: scene points give the poses, malformed files exit 1 naming the line",
          "[cli][calib][opencv][errors]") {
  const auto dir = mbk::test::temp_dir("extp");
  std::mt19937 rng(11);
  mbk::CameraSet truth, intr;
  for (int c = 1; c <= 2; ++c) {
    mbk::Camera cam = mbk::test::random_camera(rng);
    cam.set_name("cam" + std::to_string(c));
    truth.add(cam);
    intr.add(mbk::Camera(cam.name(), cam.image_size(), cam.intrinsics(), cam.distortion(), Eigen::Vector3d::Zero(),
                         Eigen::Vector3d::Zero()));
  }
  mbk::io::write_calibration(dir / "intr.toml", intr);
  std::string text = "# camera X Y Z u v\n";
  for (const auto& cam : truth)
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d X = mbk::test::random_vector(rng, -1, 1);
      const Eigen::Vector2d q = cam.project(X) + Eigen::Vector2d(mbk::test::uniform(rng, -0.2, 0.2), mbk::test::uniform(rng, -0.2, 0.2));
      text += cam.name() + ", " + std::to_string(X.x()) + ", " + std::to_string(X.y()) + ", " + std::to_string(X.z()) + ", " +
              mbk::io::format_double(q.x()) + ", " + mbk::io::format_double(q.y()) + "\n";
    }
  { std::ofstream(dir / "pts.txt") << text; }
  const std::string out = (dir / "c.toml").string();
  const auto r = run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--points",
                          (dir / "pts.txt").string(), "--out", out});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const mbk::CameraSet cams = mbk::io::read_calibration(out);
  for (std::size_t i = 0; i < 2; ++i) CHECK((cams[i].position() - truth[i].position()).norm() < 0.05);
  fs::remove(out);

  const auto fails = [&](const std::string& content, const std::string& message) {
    { std::ofstream(dir / "bad.txt") << content; }
    const auto b = run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--points",
                            (dir / "bad.txt").string(), "--out", out});
    CHECK(b.status == 1);
    CHECK_THAT(b.err, Catch::Contains(message));
    CHECK_FALSE(fs::exists(out));
  };
  fails(text + "cam1 1 2 3 4\n", "bad.txt:18: expected 6 fields 'camera X Y Z u v', got 5");
  fails(text + "cam1 1 2 zero 4 5\n", "bad.txt:18: Z: expected a finite number, got 'zero'");
  fails(text + "cam9 1 2 3 4 5\n", "bad.txt:18: camera: 'cam9' is not a camera of");
  fails("cam1 0 0 0 1 1\ncam1 1 0 0 2 1\ncam1 0 1 0 1 2\n" + text.substr(text.find("cam2")), "camera cam1: 3 points");
  CHECK(run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--out", out}).status == 2);
  fs::remove_all(dir);
}

#if MBK_HAVE_CHARUCO

namespace {

// 7 x 5 squares of 40 mm with 30 mm markers (DICT_4X4_50): 24 inner corners, 17 markers. At 40
// texels per square the marker margin and the marker cells fall on texels (charuco_renderer.hpp).
const mbk::calibration::charuco_board charuco75{7, 5, 0.04, 0.03, "DICT_4X4_50"};

/// Writes `n` rendered views of charuco75 through `cam` as PNG files in `dir` and returns them;
/// every other view shows only part of the board (charuco_renderer::render_views).
std::vector<cv::Mat> write_charuco_images(const mbk::Camera& cam, std::mt19937& rng, int n, const fs::path& dir) {
  fs::create_directories(dir);
  auto images = mbk::test::charuco_renderer(charuco75, 40).render_views(cam, rng, n);
  for (std::size_t i = 0; i < images.size(); ++i)
    REQUIRE(cv::imwrite((dir / ("view" + std::to_string(i + 1) + ".png")).string(), images[i]));
  return images;
}

/// Angle (degrees) of the rotation taking R_true to R.
double rotation_error_degrees(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_true) {
  return Eigen::AngleAxisd(R * R_true.transpose()).angle() * 180.0 / 3.141592653589793;
}

}  // namespace

TEST_CASE("calib intrinsics --board charuco recovers the camera of rendered views, partly hidden ones included",
          "[cli][calib][opencv][charuco]") {
  const auto dir = mbk::test::temp_dir("charuco");
  std::mt19937 rng(808);
  const mbk::Camera truth = mbk::test::vga_camera(rng);
  const auto images = write_charuco_images(truth, rng, 12, dir / "imgs");
  const auto r = run_cli({"calib", "intrinsics", "--images", (dir / "imgs").string(), "--board", "charuco:7x5", "--square",
                          "0.04", "--marker", "0.03", "--out", (dir / "c.toml").string(), "--camera-name", "vga"});
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("camera vga: 12 images, board found in 12"));
  CHECK_THAT(r.out, Catch::Contains("charuco 24"));  // a whole view: every inner corner, with its id
  const mbk::CameraSet cams = mbk::io::read_calibration(dir / "c.toml");
  REQUIRE(cams.size() == 1);
  const auto& K = cams[0].intrinsics();
  const auto& K0 = truth.intrinsics();
  CAPTURE(K.fx, K0.fx, K.fy, K0.fy, K.cx, K0.cx, K.cy, K0.cy);
  // The bounds of the library's ChArUco case (tests/opencv/test_charuco.cpp: measured within
  // 0.24 % and 1.6 px over 13 seeds): the CLI must give the same calibration, not a worse one.
  CHECK(K.fx == Approx(K0.fx).epsilon(0.005));
  CHECK(K.fy == Approx(K0.fy).epsilon(0.005));
  CHECK(K.cx == Approx(K0.cx).margin(2.0));
  CHECK(K.cy == Approx(K0.cy).margin(2.0));
  CHECK(cams[0].distortion().count == 5);

  // The same views as a video (FFV1, lossless; 4 fps, each view held 2 frames) sampled every
  // 0.5 s: the same 12 images, so the same calibration.
  {
    cv::VideoWriter w((dir / "views.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 4.0,
                      cv::Size(640, 480));
    REQUIRE(w.isOpened());
    cv::Mat bgr;
    for (const cv::Mat& img : images) {
      cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
      for (int k = 0; k < 2; ++k) w.write(bgr);
    }
  }
  const auto v = run_cli({"calib", "intrinsics", "--video", (dir / "views.avi").string(), "--every", "0.5", "--board",
                          "charuco:7x5", "--square", "0.04", "--marker", "0.03", "--out", (dir / "v.toml").string()});
  INFO(v.out << v.err);
  REQUIRE(v.status == 0);
  CHECK_THAT(v.out, Catch::Contains("camera views: 12 images, board found in 12"));
  CHECK_THAT(v.out, Catch::Contains("frame 22"));
  const mbk::CameraSet vcams = mbk::io::read_calibration(dir / "v.toml");
  REQUIRE(vcams.size() == 1);
  CHECK(vcams[0].intrinsics().fx == Approx(K.fx).epsilon(1e-9));
  CHECK(vcams[0].intrinsics().cy == Approx(K.cy).epsilon(1e-9));

  // The same images read as a board of another dictionary: no board anywhere, exit 1 naming the
  // folder, nothing written.
  const auto other = run_cli({"calib", "intrinsics", "--images", (dir / "imgs").string(), "--board", "charuco:7x5", "--square",
                              "0.04", "--marker", "0.03", "--dictionary", "DICT_6X6_50", "--out", (dir / "d.toml").string()});
  CHECK(other.status == 1);
  CHECK_THAT(other.err, Catch::Contains((dir / "imgs").string() + "): the board was found in 0 of 12 images"));
  CHECK_THAT(other.out, Catch::Contains("no board"));
  CHECK_FALSE(fs::exists(dir / "d.toml"));
  fs::remove_all(dir);
}

TEST_CASE("calib intrinsics --board charuco: a bad board, dictionary or marker size exits 2 with the reason",
          "[cli][calib][opencv][charuco][errors]") {
  const auto dir = mbk::test::temp_dir("charuco_err");
  const std::string out = (dir / "c.toml").string();
  fs::create_directories(dir / "blank");
  for (int i = 0; i < 3; ++i)
    REQUIRE(cv::imwrite((dir / "blank" / ("b" + std::to_string(i) + ".png")).string(), cv::Mat(480, 640, CV_8U, cv::Scalar(200))));
  const std::string imgs = (dir / "blank").string();
  const auto usage = [&](std::vector<std::string> board_args, const std::string& message) {
    std::vector<std::string> args{"calib", "intrinsics", "--images", imgs, "--out", out};
    args.insert(args.end(), board_args.begin(), board_args.end());
    const auto r = run_cli(args);
    CAPTURE(board_args, r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(message));
  };
  usage({"--board", "charuco:2x5", "--square", "0.04", "--marker", "0.03"}, "each >= 3");
  usage({"--board", "charuco:7by5", "--square", "0.04", "--marker", "0.03"}, "expected COLSxROWS");
  usage({"--board", "charuco:7x5", "--square", "0.04", "--marker", "0.03", "--dictionary", "DICT_4x4_50"},
        "one of DICT_4X4_50, DICT_4X4_100");
  usage({"--board", "charuco:7x5", "--square", "0.04", "--marker", "0.04"}, "--marker: expected the marker side in metres, below");
  usage({"--board", "charuco:7x5", "--square", "0.04", "--marker", "0.05"}, "below the square side");
  usage({"--board", "charuco:7x5", "--square", "0.04"}, "--marker");  // no --marker
  usage({"--board", "charuco:11x11", "--square", "0.04", "--marker", "0.03"}, "at most 50 markers for DICT_4X4_50");
  usage({"--board", "9x6", "--square", "0.025", "--marker", "0.02"}, "--marker: only for a ChArUco board");
  usage({"--board", "9x6", "--square", "0.025", "--dictionary", "DICT_4X4_50"}, "--dictionary: only for a ChArUco board");
  // A folder without a board is a data error naming the folder.
  const auto none = run_cli({"calib", "intrinsics", "--images", imgs, "--board", "charuco:7x5", "--square", "0.04", "--marker",
                             "0.03", "--out", out});
  CHECK(none.status == 1);
  CHECK_THAT(none.err, Catch::Contains("(" + imgs + "): the board was found in 0 of 3 images"));
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST_CASE("calib extrinsics --board charuco: a ChArUco board on the ground gives every camera's true pose, partial view included",
          "[cli][calib][opencv][charuco]") {
  const auto dir = mbk::test::temp_dir("charuco_ext");
  std::mt19937 rng(17);
  // 8 x 5 squares of 60 mm, 45 mm markers: 7 x 4 inner corners, the checkerboard case's board.
  const mbk::calibration::charuco_board ground{8, 5, 0.06, 0.045, "DICT_4X4_50"};
  const mbk::test::charuco_renderer renderer(ground, 40);
  // Camera 2 sees the board with its first 2.5 columns of squares covered (16 of 28 corners left).
  const mbk::CameraSet truth = ground_scene(dir, rng, ground.inner_chessboard(), 0.7, 0.9,
                                            [&](int c, const mbk::Camera& cam, const Eigen::Vector3d& r, const Eigen::Vector3d& t) {
                                              const auto [rc, tc] = renderer.from_inner(r, t);
                                              return renderer.render(cam, rc, tc, rng, c == 2 ? 2.5 * ground.square : -1e9);
                                            });
  const auto r = run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--images",
                          (dir / "ext").string(), "--board", "charuco:8x5", "--square", "0.06", "--marker", "0.045", "--out",
                          (dir / "c.toml").string()});
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("over  28 points"));  // the whole boards
  CHECK_THAT(r.out, Catch::Contains("over  16 points"));  // the covered one
  const mbk::CameraSet cams = mbk::io::read_calibration(dir / "c.toml");
  REQUIRE(cams.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const double angle = rotation_error_degrees(cams[i].rotation(), truth[i].rotation());
    const double distance = (cams[i].position() - truth[i].position()).norm();
    CAPTURE(i, angle, distance);
    // Measured: 0.010-0.048 degrees, 0.14-0.72 mm; the bounds are those of the checkerboard case
    // (3e-3 in the rotation matrix, about 0.12 degrees) and 2 mm at 0.8 m.
    CHECK(angle < 0.12);     // degrees
    CHECK(distance < 2e-3);  // metres
    CHECK(cams[i].position().z() > 0.3);  // above the ground, Z up
  }
  CHECK(cams.metadata.error > 0);
  CHECK(cams.metadata.error < 0.3);
  // --marker is required for a ChArUco board here too.
  CHECK(run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--images", (dir / "ext").string(),
                 "--board", "charuco:8x5", "--square", "0.06", "--out", (dir / "d.toml").string()})
            .status == 2);
  // A camera whose image shows no marker of the dictionary: exit 1 naming the image.
  const auto other = run_cli({"calib", "extrinsics", "--intrinsics", (dir / "intr.toml").string(), "--images",
                              (dir / "ext").string(), "--board", "charuco:8x5", "--square", "0.06", "--marker", "0.045",
                              "--dictionary", "DICT_5X5_50", "--out", (dir / "d.toml").string()});
  CHECK(other.status == 1);
  CHECK_THAT(other.err, Catch::Contains("cam01_ext.png: no usable charuco:8x5 board: no marker of the board's dictionary"));
  CHECK_FALSE(fs::exists(dir / "d.toml"));
  fs::remove_all(dir);
}

#endif  // MBK_HAVE_CHARUCO

#endif
