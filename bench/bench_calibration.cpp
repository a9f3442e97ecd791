// Calibration: bundle adjustment time per 1,000 observations (the Eigen Schur solver and, when
// built, Ceres), checkerboard detection + intrinsic calibration per image on OpenCV's sample
// images (when OpenCV and ../shared/data are present), and ChArUco detection + calibration per
// image (with OpenCV's aruco module) on rendered photographs: ../shared/data has no ChArUco
// images, so charuco_images() draws 12 views of a 7x5 board (40 mm squares, 30 mm markers,
// DICT_4X4_50) through a known 640x480 camera with tests/support/charuco_renderer.hpp, every
// other one partly covered (charuco_renderer::render_views, as the tests).
//
// Peer modes (used by bench/peers/calibration.py, which times python3-opencv on the same images):
//   bench_calibration --peer-chessboard DIR REPEATS
// detects the 9x6 board in DIR/left*.jpg and calibrates, best of REPEATS, and prints
// "key value" lines: detect_seconds, calibrate_seconds (best CPU seconds of the process,
// bench/peer_timing.hpp: the fair measure on a shared machine), images, views, fx, fy, cx, cy, rms.
//   bench_calibration --render-charuco DIR       writes the ChArUco views as DIR/viewNN.png
//   bench_calibration --peer-charuco DIR REPEATS the same measures as --peer-chessboard on them
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "../tests/support/random.hpp"
#include "mbk/calibration/bundle_adjustment.hpp"
#include "peer_timing.hpp"
#include "mbk/camera/camera_set.hpp"
#ifdef MBK_HAVE_CERES
#include <glog/logging.h>

#include "mbk/ceres/bundle_adjustment.hpp"
#endif
#ifdef MBK_HAVE_OPENCV
#include <opencv2/imgcodecs.hpp>

#include "mbk/opencv/charuco_detection.hpp"
#include "mbk/opencv/chessboard_detection.hpp"
#include "mbk/opencv/image_source.hpp"
#include "mbk/opencv/intrinsics.hpp"
#if MBK_HAVE_CHARUCO
#include "../tests/support/charuco_renderer.hpp"
#endif
#endif

namespace {

using namespace mbk;

using test::uniform;

/// Four cameras on a 4 m circle looking at a 1 m cube of points, every point seen by every camera,
/// 0.5 px noise and 5 % outliers; cameras (but the first) and points perturbed by 1-2 degrees / 3 cm.
struct ba_scene {
  CameraSet cameras;
  RowsX3<double> points;
  std::vector<calibration::observation> obs;
};

ba_scene make_scene(int n_points) {
  std::mt19937 rng(5);
  ba_scene s;
  for (int j = 0; j < 4; ++j) {
    const double a = 2.0 * 3.141592653589793 * j / 4 + 0.3;
    const Vec3<double> C(4 * std::cos(a), 4 * std::sin(a), 1.5);
    const Vec3<double> z = (-C).normalized(), x = Vec3<double>(0, 0, 1).cross(z).normalized(), y = z.cross(x);
    Mat3<double> R;
    R.row(0) = x;
    R.row(1) = y;
    R.row(2) = z;
    lens_distortion<double> D;
    D.coeffs = {-0.05, 0.01, 0, 0, 0};
    s.cameras.add(Camera("cam" + std::to_string(j + 1), {1920, 1080}, {1400, 1400, 960, 540, 0}, D,
                         matrix_to_rodrigues<double>(R), -R * C));
  }
  s.points.resize(n_points, 3);
  for (int i = 0; i < n_points; ++i) s.points.row(i) << uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), uniform(rng, 0, 1.8);
  std::normal_distribution<double> noise(0, 0.5);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < n_points; ++i) {
      Vec2<double> q = s.cameras[static_cast<std::size_t>(j)].project(s.points.row(i).transpose()) + Vec2<double>(noise(rng), noise(rng));
      if (uniform(rng, 0, 1) < 0.05) q += Vec2<double>(uniform(rng, -50, 50), uniform(rng, -50, 50));
      s.obs.push_back({j, i, q, 1.0});
    }
  for (std::size_t j = 1; j < 4; ++j) {
    Vec3<double> d(uniform(rng, -0.03, 0.03), uniform(rng, -0.03, 0.03), uniform(rng, -0.03, 0.03));
    const Mat3<double> R = rodrigues_to_matrix<double>(d) * s.cameras[j].rotation();
    s.cameras[j].set_pose(matrix_to_rodrigues<double>(R), s.cameras[j].translation() + Vec3<double>(0.03, -0.02, 0.02));
  }
  for (int i = 0; i < n_points; ++i) s.points.row(i) += Eigen::RowVector3d(uniform(rng, -0.03, 0.03), uniform(rng, -0.03, 0.03), 0.02);
  return s;
}

calibration::bundle_adjustment_options ba_options(bool intrinsics) {
  calibration::bundle_adjustment_options opt;
  opt.refine_intrinsics = intrinsics;
  opt.loss = {optim::loss_kind::huber, 4.0};
  return opt;
}

template <class Solve>
void run_ba(benchmark::State& state, Solve solve) {
  const ba_scene start = make_scene(static_cast<int>(state.range(0)) / 4);
  const auto opt = ba_options(state.range(1) != 0);
  int iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    CameraSet cams = start.cameras;
    RowsX3<double> pts = start.points;
    state.ResumeTiming();
    auto r = solve(cams, pts, start.obs, opt);
    iterations = r.value.solver.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["lm_iterations"] = iterations;
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(start.obs.size()));
}

void BM_BundleAdjustEigen(benchmark::State& state) {
  run_ba(state, [](CameraSet& c, RowsX3<double>& p, const std::vector<calibration::observation>& o,
                   const calibration::bundle_adjustment_options& opt) { return calibration::bundle_adjust(c, p, o, opt); });
}
// Args: observations (4 per point), refine intrinsics.
BENCHMARK(BM_BundleAdjustEigen)->Args({1000, 0})->Args({10000, 0})->Args({10000, 1})->Unit(benchmark::kMillisecond);

#ifdef MBK_HAVE_CERES
void BM_BundleAdjustCeres(benchmark::State& state) {
  run_ba(state, [](CameraSet& c, RowsX3<double>& p, const std::vector<calibration::observation>& o,
                   const calibration::bundle_adjustment_options& opt) { return ceres_backend::bundle_adjust(c, p, o, opt); });
}
BENCHMARK(BM_BundleAdjustCeres)->Args({1000, 0})->Args({10000, 0})->Args({10000, 1})->Unit(benchmark::kMillisecond);
#endif

#ifdef MBK_HAVE_OPENCV
// OpenCV runs parts of detection and calibration on its worker threads: the OpenCV benchmarks
// measure the process's CPU time (MeasureProcessCPUTime), as the peer modes do, not the main
// thread's alone.
const calibration::chessboard opencv_sample_board{9, 6, 0.025};

std::vector<std::filesystem::path> left_images(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  for (const auto& p : opencv::list_images(dir))
    if (p.filename().string().rfind("left", 0) == 0) out.push_back(p);
  return out;
}

struct chessboard_run {
  std::vector<opencv::board_view> views;
  cv::Size size;
};

chessboard_run detect_all(const std::vector<cv::Mat>& images, const std::vector<std::filesystem::path>& paths) {
  chessboard_run run;
  for (std::size_t i = 0; i < images.size(); ++i) {
    auto d = opencv::detect_chessboard(images[i], opencv_sample_board);
    if (d.ok()) run.views.push_back({paths[i].filename().string(), d.value.corners});
    run.size = images[i].size();
  }
  return run;
}

/// OpenCV's left sample images (paths and grey images); false (and the benchmark skipped) when
/// ../shared/data/opencv-chessboard is absent.
bool load_left_images(benchmark::State& state, std::vector<std::filesystem::path>& paths, std::vector<cv::Mat>& images) {
  const auto dir = std::filesystem::path(MBK_SHARED_DATA_DIR) / "opencv-chessboard";
  if (!std::filesystem::exists(dir)) {
    state.SkipWithError("../shared/data/opencv-chessboard is absent");
    return false;
  }
  paths = left_images(dir);
  for (const auto& p : paths) images.push_back(opencv::read_grey_image(p));
  return true;
}

void BM_DetectChessboard(benchmark::State& state) {
  std::vector<std::filesystem::path> paths;
  std::vector<cv::Mat> images;
  if (!load_left_images(state, paths, images)) return;
  for (auto _ : state) benchmark::DoNotOptimize(detect_all(images, paths));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(images.size()));  // images/s
}
BENCHMARK(BM_DetectChessboard)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

void BM_CalibrateIntrinsics(benchmark::State& state) {
  std::vector<std::filesystem::path> paths;
  std::vector<cv::Mat> images;
  if (!load_left_images(state, paths, images)) return;
  const chessboard_run run = detect_all(images, paths);
  for (auto _ : state)
    benchmark::DoNotOptimize(opencv::calibrate_intrinsics(run.views, opencv_sample_board, run.size, "left"));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(run.views.size()));  // views/s
}
BENCHMARK(BM_CalibrateIntrinsics)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

/// Prints a peer run's "key value" lines (see the header comment); 1 when the calibration failed.
int print_peer_run(double t_detect, double t_calib, std::size_t images,
                   const result<opencv::intrinsics_calibration, opencv::intrinsics_status>& cal) {
  if (!cal.ok()) {
    std::fprintf(stderr, "calibration failed\n");
    return 1;
  }
  const auto& K = cal.value.camera.intrinsics();
  std::printf("detect_seconds %.9g\ncalibrate_seconds %.9g\nimages %zu\nviews %d\nfx %.17g\nfy %.17g\ncx %.17g\ncy %.17g\nrms %.17g\n",
              t_detect, t_calib, images, cal.value.kept_views(), K.fx, K.fy, K.cx, K.cy, cal.value.rms);
  return 0;
}

int run_peer_chessboard(const std::filesystem::path& dir, int repeats) {
  const auto paths = left_images(dir);
  std::vector<cv::Mat> images;
  for (const auto& p : paths) images.push_back(opencv::read_grey_image(p));
  chessboard_run run;
  result<opencv::intrinsics_calibration, opencv::intrinsics_status> cal;
  const double t_detect = bench::best_cpu_seconds(repeats, [&] { run = detect_all(images, paths); });
  const double t_calib = bench::best_cpu_seconds(
      repeats, [&] { cal = opencv::calibrate_intrinsics(run.views, opencv_sample_board, run.size, "left"); });
  return print_peer_run(t_detect, t_calib, images.size(), cal);
}

#if MBK_HAVE_CHARUCO
const calibration::charuco_board charuco_board75{7, 5, 0.04, 0.03, "DICT_4X4_50"};

/// The rendered ChArUco views (see the header comment), the same on every call.
const std::vector<cv::Mat>& charuco_images() {
  static const std::vector<cv::Mat> images = [] {
    std::mt19937 rng(808);
    const Camera cam = test::vga_camera(rng);
    return test::charuco_renderer(charuco_board75, 40).render_views(cam, rng, 12);
  }();
  return images;
}

std::vector<opencv::point_view> detect_all_charuco(const std::vector<cv::Mat>& images) {
  std::vector<opencv::point_view> views;
  for (std::size_t i = 0; i < images.size(); ++i) {
    auto d = opencv::detect_charuco(images[i], charuco_board75);
    if (d.ok()) views.push_back({"view" + std::to_string(i + 1), std::move(d.value.object_points), std::move(d.value.corners)});
  }
  return views;
}

void BM_DetectCharuco(benchmark::State& state) {
  const auto& images = charuco_images();
  for (auto _ : state) benchmark::DoNotOptimize(detect_all_charuco(images));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(images.size()));  // images/s
}
BENCHMARK(BM_DetectCharuco)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

void BM_CalibrateCharuco(benchmark::State& state) {
  const auto& images = charuco_images();
  const auto views = detect_all_charuco(images);
  for (auto _ : state) benchmark::DoNotOptimize(opencv::calibrate_intrinsics(views, images[0].size(), "vga"));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(views.size()));  // views/s
}
BENCHMARK(BM_CalibrateCharuco)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

int render_charuco(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const auto& images = charuco_images();
  for (std::size_t i = 0; i < images.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "view%02zu.png", i + 1);
    if (!cv::imwrite((dir / name).string(), images[i])) {
      std::fprintf(stderr, "cannot write %s\n", (dir / name).c_str());
      return 1;
    }
  }
  return 0;
}

int run_peer_charuco(const std::filesystem::path& dir, int repeats) {
  std::vector<cv::Mat> images;
  for (const auto& p : opencv::list_images(dir)) images.push_back(opencv::read_grey_image(p));
  if (images.empty()) {
    std::fprintf(stderr, "%s: no images\n", dir.c_str());
    return 1;
  }
  std::vector<opencv::point_view> views;
  result<opencv::intrinsics_calibration, opencv::intrinsics_status> cal;
  const double t_detect = bench::best_cpu_seconds(repeats, [&] { views = detect_all_charuco(images); });
  const double t_calib =
      bench::best_cpu_seconds(repeats, [&] { cal = opencv::calibrate_intrinsics(views, images[0].size(), "vga"); });
  return print_peer_run(t_detect, t_calib, images.size(), cal);
}
#endif  // MBK_HAVE_CHARUCO
#endif  // MBK_HAVE_OPENCV

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc >= 2 ? argv[1] : "";
  if (mode == "--peer-chessboard" || mode == "--peer-charuco" || mode == "--render-charuco") {
    const int args = mode == "--render-charuco" ? 3 : 4;
    if (argc != args) {
      std::fprintf(stderr, "usage: %s %s DIR%s\n", argv[0], mode.c_str(), args == 4 ? " REPEATS" : "");
      return 2;
    }
#ifdef MBK_HAVE_OPENCV
    if (mode == "--peer-chessboard") return run_peer_chessboard(argv[2], std::max(1, std::atoi(argv[3])));
#if MBK_HAVE_CHARUCO
    if (mode == "--render-charuco") return render_charuco(argv[2]);
    return run_peer_charuco(argv[2], std::max(1, std::atoi(argv[3])));
#else
    std::fprintf(stderr, "%s: this build has no ChArUco support (OpenCV's aruco module, pre-4.7 API)\n", argv[0]);
    return 1;
#endif
#else
    std::fprintf(stderr, "%s: this build has no OpenCV component\n", argv[0]);
    return 1;
#endif
  }
#ifdef MBK_HAVE_CERES
  FLAGS_minloglevel = google::GLOG_ERROR;  // no line per rejected Ceres step
#endif
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
