// mbk calib intrinsics / extrinsics: camera calibration from images (needs the mbk::opencv
// component; without it these subcommands say so and exit 1). With OpenCV this file is the
// module mbk_opencv_commands.so, loaded only when one of its subcommands runs (module.hpp).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "args.hpp"
#include "calib_images.hpp"
#include "command.hpp"
#include "progress.hpp"
#include "mbk/calibration/charuco.hpp"
#include "mbk/calibration/chessboard.hpp"
#include "mbk/io/calibration.hpp"
#include "mbk/io/camera_matching.hpp"
#include "mbk/io/natural_sort.hpp"
#include "mbk/io/scene_points.hpp"

#if MBK_HAVE_OPENCV
#include "mbk/opencv/charuco_detection.hpp"
#include "mbk/opencv/chessboard_detection.hpp"
#include "mbk/opencv/extrinsics.hpp"
#include "mbk/opencv/image_source.hpp"
#include "mbk/opencv/intrinsics.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using mbk::cli::usage_error;

constexpr const char* no_opencv_message =
    "this build of mbk has no OpenCV component (mbk::opencv), which calibration from images needs; "
    "rebuild with OpenCV >= 4.5 installed (Debian: libopencv-dev) and MBK_WITH_OPENCV=ON";

/// Help text plus, in a build without OpenCV, the reason the command cannot run.
std::string describe(std::string text) {
#if !MBK_HAVE_OPENCV
  text += "\n\nNOT AVAILABLE: ";
  text += no_opencv_message;
  text += ".";
#endif
  return text;
}

/// "COLSxROWS" (inner corners) and the square side in metres.
mbk::calibration::chessboard parse_board(const std::string& text, double square) {
  const auto x = text.find_first_of("xX");
  const auto cols = x == std::string::npos ? std::nullopt : mbk::io::parse_integer<int>(std::string_view(text).substr(0, x));
  const auto rows = x == std::string::npos ? std::nullopt : mbk::io::parse_integer<int>(std::string_view(text).substr(x + 1));
  if (!cols || !rows || *cols < 2 || *rows < 2)
    throw usage_error("--board: expected COLSxROWS inner corners, each >= 2 (e.g. 9x6), got '" + text + "'");
  if (!(square > 0) || !std::isfinite(square)) throw usage_error("--square: expected a positive size in metres");
  if (square >= 1.0)
    std::cerr << "warning: --square " << square << " m is a very large square; the unit is metres (60 mm = 0.06)\n";
  return {*cols, *rows, square};
}

/// The board of calib intrinsics / extrinsics: a checkerboard, or a ChArUco board
/// ("charuco:COLSxROWS" squares, with --marker and --dictionary, default DICT_4X4_50).
struct board_spec {
  std::optional<mbk::calibration::chessboard> chessboard;
  std::optional<mbk::calibration::charuco_board> charuco;
};

board_spec parse_board_spec(const std::string& text, double square, double marker, const std::string& dictionary) {
  board_spec b;
  if (!text.starts_with("charuco:")) {
    if (marker != 0) throw usage_error("--marker: only for a ChArUco board (--board charuco:COLSxROWS)");
    if (!dictionary.empty()) throw usage_error("--dictionary: only for a ChArUco board (--board charuco:COLSxROWS)");
    b.chessboard = parse_board(text, square);
    return b;
  }
  // COLSxROWS squares parse as inner corners COLS x ROWS, each >= 2; a ChArUco board needs >= 3.
  const auto squares = parse_board(text.substr(8), square);
  if (squares.cols < 3 || squares.rows < 3)
    throw usage_error("--board: expected charuco:COLSxROWS squares, each >= 3 (e.g. charuco:7x5), got '" + text + "'");
  if (!(marker > 0) || !(marker < square))
    throw usage_error("--marker: expected the marker side in metres, below the square side (--square)");
  b.charuco = mbk::calibration::charuco_board{squares.cols, squares.rows, square, marker,
                                              dictionary.empty() ? "DICT_4X4_50" : dictionary};
  try {
    b.charuco->validate();
  } catch (const mbk::invalid_argument& e) {
    throw usage_error(std::string("--board/--dictionary: ") + e.what());
  }
  return b;
}

void check_output_name(const std::string& out) {
  try {
    if (mbk::io::calibration_format_of(out) == mbk::io::calibration_format::qca)
      throw usage_error("--out: writing Qualisys .qca.txt is not supported; use .toml or .yml");
  } catch (const mbk::invalid_argument& e) {
    throw usage_error(std::string("--out: ") + e.what());
  }
}

#if MBK_HAVE_OPENCV

/// Shell-style pattern with * and ? (for --pattern).
bool glob_match(std::string_view pat, std::string_view s) {
  std::size_t p = 0, i = 0, star = std::string_view::npos, mark = 0;
  while (i < s.size()) {
    if (p < pat.size() && (pat[p] == '?' || pat[p] == s[i])) {
      ++p;
      ++i;
    } else if (p < pat.size() && pat[p] == '*') {
      star = p++;
      mark = i;
    } else if (star != std::string_view::npos) {
      p = star + 1;
      i = ++mark;
    } else {
      return false;
    }
  }
  while (p < pat.size() && pat[p] == '*') ++p;
  return p == pat.size();
}

/// Camera name of a Pose2Sim-style folder: "int_cam01_img" -> "cam01".
std::string camera_name_of_folder(std::string name) {
  if (name.starts_with("int_") || name.starts_with("ext_")) name = name.substr(4);
  if (name.ends_with("_img")) name.resize(name.size() - 4);
  return name;
}

/// The images of one camera: a folder (filtered by pattern) or a video.
struct camera_source {
  std::string name;
  std::vector<fs::path> images;
  fs::path video;
  /// For messages: the video, or the images' folder.
  [[nodiscard]] std::string location() const {
    return !video.empty() ? video.string() : images.empty() ? std::string() : images.front().parent_path().string();
  }
};

std::vector<fs::path> images_matching(const fs::path& dir, const std::string& pattern) {
  std::vector<fs::path> out;
  for (auto& f : mbk::opencv::list_images(dir))
    if (pattern.empty() || glob_match(pattern, f.filename().string())) out.push_back(f);
  return out;
}

const char* detector_name(mbk::opencv::corner_detector d) {
  return d == mbk::opencv::corner_detector::classic ? "classic" : "sector-based";
}

/// Detects the board in every image of the source and calibrates the camera; prints the report.
mbk::Camera calibrate_source(const camera_source& src, const board_spec& board, double every,
                             const mbk::opencv::detection_options& det, const mbk::opencv::intrinsics_options& opt) {
  std::vector<mbk::opencv::point_view> views;
  std::vector<std::string> names;      // every image, in input order
  std::vector<std::string> detectors;  // per image: the detector that found the board, or empty
  const mbk::RowsX3<double> chess_points = board.chessboard ? board.chessboard->object_points() : mbk::RowsX3<double>();
  cv::Size size(0, 0);
  const auto take = [&](const cv::Mat& img, const std::string& name) {
    if (size.width == 0) size = img.size();
    if (img.size() != size)
      throw std::runtime_error(name + ": image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                               " but the camera's first image is " + std::to_string(size.width) + "x" + std::to_string(size.height));
    names.push_back(name);
    if (board.charuco) {
      const auto d = mbk::opencv::detect_charuco(img, *board.charuco);
      detectors.emplace_back(d.ok() ? "charuco " + std::to_string(d.value.ids.size()) : "");
      if (d.ok()) views.push_back({name, d.value.object_points, d.value.corners});
      return;
    }
    const auto d = mbk::opencv::detect_chessboard(img, *board.chessboard, det);
    detectors.emplace_back(d.ok() ? detector_name(d.value.detector) : "");
    if (d.ok()) views.push_back({name, chess_points, d.value.corners});
  };
  if (!src.video.empty()) {
    mbk::cli::progress_bar bar(src.name + " (video)", 100);
    mbk::opencv::sample_video(src.video, every, [&](const mbk::opencv::video_frame& f) {
      take(f.image, "frame " + std::to_string(f.index));
      bar.update(static_cast<long>(f.time));
      return true;
    });
  } else {
    mbk::cli::progress_bar bar(src.name, static_cast<long>(src.images.size()));
    for (std::size_t i = 0; i < src.images.size(); ++i) {
      take(mbk::opencv::read_grey_image(src.images[i]), src.images[i].filename().string());
      bar.update(static_cast<long>(i + 1));
    }
  }
  const auto cal = mbk::opencv::calibrate_intrinsics(std::span<const mbk::opencv::point_view>(views), size, src.name, opt);
  std::printf("camera %s: %zu images, board found in %zu\n", src.name.c_str(), names.size(), views.size());
  std::printf("  %-28s %-13s %9s\n", "image", "detector", "RMS [px]");
  for (std::size_t i = 0, v = 0; i < names.size(); ++i) {
    if (detectors[i].empty()) {
      std::printf("  %-28s %-13s %9s\n", names[i].c_str(), "-", "no board");
      continue;
    }
    const auto& r = cal.value.views[v++];
    std::printf("  %-28s %-13s %9.3f%s\n", r.name.c_str(), detectors[i].c_str(), r.rms, r.rejected ? "  rejected (outlier)" : "");
  }
  switch (cal.status) {
    case mbk::opencv::intrinsics_status::ok: break;
    case mbk::opencv::intrinsics_status::too_few_views:
      throw std::runtime_error("camera " + src.name + " (" + src.location() + "): the board was found in " +
                               std::to_string(views.size()) + " of " + std::to_string(names.size()) +
                               " images (after outlier rejection: " + std::to_string(cal.value.kept_views()) +
                               "), at least " + std::to_string(opt.min_views) + " are needed");
    case mbk::opencv::intrinsics_status::solver_failed:
      throw std::runtime_error("camera " + src.name + ": cv::calibrateCamera failed on these views (degenerate board poses?)");
  }
  const auto& K = cal.value.camera.intrinsics();
  const auto& D = cal.value.camera.distortion().coeffs;
  std::printf("  fx %.3f  fy %.3f  cx %.3f  cy %.3f  (+- %.2f %.2f %.2f %.2f)\n", K.fx, K.fy, K.cx, K.cy, cal.value.stddev[0],
              cal.value.stddev[1], cal.value.stddev[2], cal.value.stddev[3]);
  std::printf("  k1 %.6g  k2 %.6g  p1 %.6g  p2 %.6g  k3 %.6g\n", D[0], D[1], D[2], D[3], D[4]);
  std::printf("  RMS reprojection error %.3f px over %d images\n", cal.value.rms, cal.value.kept_views());
  return cal.value.camera;
}

#endif  // MBK_HAVE_OPENCV

int calib_intrinsics(mbk::cli::arguments args) {
  std::string images, out, board_text, camera_name, pattern, dictionary;
  std::vector<std::string> videos;
  double square = 0, marker = 0, every = 1.0, max_view_rms = 1.0, outlier_factor = 3.0;
  int dist = 5, subpix_window = 0, min_views = 3;
  bool fix_aspect = false, zero_tangent = false, fix_pp = false, keep_outliers = false, update = false;
  mbk::cli::arg_parser p(
      "calib intrinsics (--images DIR | --video FILE) --board COLSxROWS --square METRES --out C.toml [options]\n"
      "       calib intrinsics (--images DIR | --video FILE) --board charuco:COLSxROWS --square METRES --marker METRES\n"
      "                        [--dictionary DICT_4X4_50] --out C.toml [options]",
      describe("Calibrate camera intrinsics (focal lengths, principal point, distortion k1 k2 p1 p2 [k3]) from\n"
               "photographs or a video of a checkerboard (cv::calibrateCamera). DIR holds one camera's images,\n"
               "or one sub-folder per camera (Pose2Sim's intrinsics/int_cam01_img/ layout: camera cam01).\n"
               "Views whose RMS error exceeds both --max-view-rms and --outlier-factor x the median are\n"
               "rejected one at a time and reported. Output: .toml (Pose2Sim) or .yml (OpenCV), identity poses.\n"
               "A ChArUco board (--board charuco:COLSxROWS, counted in squares, with ArUco markers of side --marker\n"
               "from --dictionary) identifies its corners, so partly hidden boards still count; it needs OpenCV's\n"
               "contrib aruco module (pre-4.7 API; Debian: libopencv-contrib-dev)."));
  p.option("images", "DIR", "folder of images, or of per-camera image folders", &images);
  p.option("video", "FILE", "video of the board (repeat for several cameras)", &videos);
  p.option("board", "COLSxROWS", "inner corners of the board, e.g. 9x6; or charuco:COLSxROWS squares, e.g. charuco:7x5",
           &board_text);
  p.option("square", "METRES", "side of a square in metres (60 mm = 0.06)", &square);
  p.option("marker", "METRES", "ChArUco: side of a marker in metres (below --square)", &marker);
  p.option("dictionary", "NAME", "ChArUco: ArUco dictionary (default DICT_4X4_50; OpenCV's DICT_* names)", &dictionary);
  p.option("out", "FILE", "output calibration (.toml, .yml)", &out);
  p.option("camera-name", "NAME", "name of the camera (one camera only; default: folder or video name)", &camera_name);
  p.option("pattern", "GLOB", "only images whose file name matches, e.g. 'left*.jpg'", &pattern);
  p.option("every", "SECONDS", "video: one frame every SECONDS (default 1)", &every);
  p.option("dist", "4|5", "distortion coefficients: 4 (k1 k2 p1 p2) or 5 (+ k3, default)", &dist);
  p.flag("fix-aspect", "hold fx = fy", &fix_aspect);
  p.flag("zero-tangent", "hold p1 = p2 = 0", &zero_tangent);
  p.flag("fix-principal-point", "hold the principal point at the image centre", &fix_pp);
  p.flag("keep-outliers", "do not reject outlier views", &keep_outliers);
  p.option("max-view-rms", "PX", "views below this RMS are never outliers (default 1)", &max_view_rms);
  p.option("outlier-factor", "F", "... nor views below F x the median view RMS (default 3)", &outlier_factor);
  p.option("min-views", "N", "fewer usable views is an error (default 3)", &min_views);
  p.option("subpix-window", "N", "cornerSubPix half window (default: adaptive; OpenCV's samples use 11)", &subpix_window);
  p.flag("update", "replace these cameras' intrinsics in an existing --out, keeping the others", &update);
  if (!p.parse(args)) return 0;
  if (images.empty() == videos.empty()) throw usage_error("give either --images DIR or --video FILE");
  if (out.empty()) throw usage_error("missing --out FILE");
  check_output_name(out);
  [[maybe_unused]] const board_spec board = parse_board_spec(board_text, square, marker, dictionary);
  if (dist != 4 && dist != 5) throw usage_error("--dist: expected 4 or 5");
  if (!(every > 0)) throw usage_error("--every: expected a positive number of seconds");
  if (!(max_view_rms >= 0) || !(outlier_factor >= 1)) throw usage_error("--max-view-rms >= 0 and --outlier-factor >= 1 expected");
  if (min_views < 1) throw usage_error("--min-views: expected >= 1");
  if (subpix_window < 0) throw usage_error("--subpix-window: expected >= 1 (or 0 for adaptive)");
#if !MBK_HAVE_OPENCV
  (void)fix_aspect, (void)zero_tangent, (void)fix_pp, (void)keep_outliers, (void)update;
  throw std::runtime_error(no_opencv_message);
#else
  if (board.charuco && !mbk::opencv::charuco_available)
    throw std::runtime_error(mbk::opencv::describe(mbk::opencv::charuco_status::aruco_unavailable));
  std::vector<camera_source> sources;
  if (!images.empty()) {
    auto direct = images_matching(images, pattern);
    if (!direct.empty()) {
      sources.push_back({camera_name.empty() ? camera_name_of_folder(fs::path(images).filename().string()) : camera_name,
                         std::move(direct), {}});
    } else {
      std::vector<fs::path> dirs;
      for (const auto& e : fs::directory_iterator(images))
        if (e.is_directory()) dirs.push_back(e.path());
      std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) {
        return mbk::io::natural_less(a.filename().string(), b.filename().string());
      });
      for (const auto& d : dirs) {
        auto imgs = images_matching(d, pattern);
        if (!imgs.empty()) sources.push_back({camera_name_of_folder(d.filename().string()), std::move(imgs), {}});
      }
      if (sources.empty()) throw std::runtime_error(images + ": no images (nor folders of images) found");
      if (sources.size() > 1 && !camera_name.empty())
        throw usage_error("--camera-name: " + images + " holds " + std::to_string(sources.size()) + " cameras' folders");
      if (sources.size() == 1 && !camera_name.empty()) sources[0].name = camera_name;
    }
  } else {
    if (videos.size() > 1 && !camera_name.empty()) throw usage_error("--camera-name: several --video given");
    for (const auto& v : videos) sources.push_back({camera_name.empty() ? fs::path(v).stem().string() : camera_name, {}, v});
  }
  mbk::opencv::detection_options det;
  det.subpix_window = subpix_window;
  mbk::opencv::intrinsics_options opt;
  opt.distortion_coefficients = dist;
  opt.fix_aspect_ratio = fix_aspect;
  opt.zero_tangent = zero_tangent;
  opt.fix_principal_point = fix_pp;
  opt.reject_outliers = !keep_outliers;
  opt.max_view_rms = max_view_rms;
  opt.outlier_factor = outlier_factor;
  opt.min_views = min_views;
  mbk::CameraSet result;
  if (update && fs::exists(out)) result = mbk::io::read_calibration(out);
  for (const auto& src : sources) {
    const mbk::Camera cam = calibrate_source(src, board, every, det, opt);
    if (const auto i = result.find(cam.name())) {
      mbk::Camera& old = result[*i];
      old.set_image_size(cam.image_size());
      old.set_intrinsics(cam.intrinsics());
      old.set_distortion(cam.distortion());
    } else {
      result.add(cam);
    }
  }
  mbk::io::write_calibration(out, result);
  std::cerr << "wrote " << out << " (" << result.size() << " camera" << (result.size() == 1 ? "" : "s") << ")\n";
  return 0;
#endif
}

int calib_extrinsics(mbk::cli::arguments args) {
  std::string intrinsics, out, images, board_text, points, up = "z", dictionary;
  double square = 0, marker = 0;
  mbk::cli::arg_parser p(
      "calib extrinsics --intrinsics C.toml --out C.toml (--images DIR --board COLSxROWS --square METRES | --points FILE)\n"
      "       calib extrinsics --intrinsics C.toml --out C.toml --images DIR --board charuco:COLSxROWS --square METRES\n"
      "                        --marker METRES [--dictionary DICT_4X4_50]",
      describe("Calibrate camera poses (R, t world -> camera) from a checkerboard lying on the ground seen by every\n"
               "camera (world frame on the board: origin at its first inner corner, X along a row, Z or Y up), or\n"
               "from scene points of known coordinates located in each image (--points: lines 'camera X Y Z u v').\n"
               "DIR holds one image per camera (or one sub-folder per camera), matched to the cameras by name.\n"
               "The board's inner corner counts should be one odd, one even (e.g. 4x7), so that every camera\n"
               "puts the origin at the same corner. A ChArUco board (--board charuco:COLSxROWS squares, markers\n"
               "of side --marker from --dictionary) names its corners, so the origin (its first inner corner, id 0)\n"
               "is the same for every camera and a camera may see only part of the board."));
  p.option("intrinsics", "FILE", "calibration with the cameras' intrinsics (.toml, .yml, .qca.txt)", &intrinsics);
  p.option("out", "FILE", "output calibration (.toml, .yml)", &out);
  p.option("images", "DIR", "one image (or image folder) per camera, showing the board on the ground", &images);
  p.option("board", "COLSxROWS", "inner corners of the board, e.g. 4x7; or charuco:COLSxROWS squares, e.g. charuco:5x8",
           &board_text);
  p.option("square", "METRES", "side of a square in metres", &square);
  p.option("marker", "METRES", "ChArUco: side of a marker in metres (below --square)", &marker);
  p.option("dictionary", "NAME", "ChArUco: ArUco dictionary (default DICT_4X4_50; OpenCV's DICT_* names)", &dictionary);
  p.choice("up", {"z", "y"}, "world axis pointing up from the board (default z)", &up);
  p.option("points", "FILE", "scene points: 'camera X Y Z u v' per line (metres, pixels)", &points);
  if (!p.parse(args)) return 0;
  if (intrinsics.empty()) throw usage_error("missing --intrinsics FILE");
  if (out.empty()) throw usage_error("missing --out FILE");
  check_output_name(out);
  if (images.empty() == points.empty()) throw usage_error("give either --images DIR (with --board, --square) or --points FILE");
  std::optional<board_spec> board;
  if (!images.empty()) board = parse_board_spec(board_text, square, marker, dictionary);
  try {
    (void)mbk::io::calibration_format_of(intrinsics);
  } catch (const mbk::invalid_argument& e) {
    throw usage_error(std::string("--intrinsics: ") + e.what());
  }
#if !MBK_HAVE_OPENCV
  throw std::runtime_error(no_opencv_message);
#else
  if (board && board->charuco && !mbk::opencv::charuco_available)
    throw std::runtime_error(mbk::opencv::describe(mbk::opencv::charuco_status::aruco_unavailable));
  mbk::CameraSet cams = mbk::io::read_calibration(intrinsics);
  std::vector<double> rms(cams.size());
  const auto apply = [&](std::size_t i, const mbk::RowsX3<double>& world, const mbk::RowsX2<double>& px, const std::string& from) {
    const auto pose = mbk::opencv::estimate_pose(cams[i], world, px);
    switch (pose.status) {
      case mbk::opencv::pose_status::ok: break;
      case mbk::opencv::pose_status::too_few_points:
        throw std::runtime_error("camera " + cams[i].name() + ": " + std::to_string(px.rows()) + " points from " + from +
                                 ", at least 4 are needed");
      case mbk::opencv::pose_status::solver_failed:
        throw std::runtime_error("camera " + cams[i].name() + ": no pose fits the points of " + from + " (collinear?)");
      case mbk::opencv::pose_status::behind_camera:
        throw std::runtime_error("camera " + cams[i].name() + ": the pose from " + from +
                                 " puts some points behind the camera (mislabelled points?)");
    }
    cams[i].set_pose(pose.value.rvec, pose.value.tvec);
    rms[i] = pose.value.rms;
    const auto C = cams[i].position();
    mbk::index_t worst = 0;  // skipping the NaN errors of rows without data
    for (mbk::index_t k = 0; k < pose.value.errors.size(); ++k)
      if (pose.value.errors[k] > pose.value.errors[worst] || std::isnan(pose.value.errors[worst])) worst = k;
    std::printf("%-12s RMS %7.3f px over %3ld points (worst %.3f px: point %ld)   centre [m] %8.3f %8.3f %8.3f\n",
                cams[i].name().c_str(), pose.value.rms, static_cast<long>(px.rows()), pose.value.errors[worst],
                static_cast<long>(worst), C.x(), C.y(), C.z());
  };
  if (board) {
    // Candidates: image files in DIR, and sub-folders holding images (their first image).
    std::vector<fs::path> files = mbk::opencv::list_images(images);
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(images))
      if (e.is_directory() && !mbk::opencv::list_images(e.path()).empty()) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) {
      return mbk::io::natural_less(a.filename().string(), b.filename().string());
    });
    for (const auto& d : dirs) files.push_back(mbk::opencv::list_images(d).front());
    std::vector<std::string> names;
    for (std::size_t k = 0; k < files.size(); ++k)
      names.push_back(k < files.size() - dirs.size() ? files[k].stem().string() : files[k].parent_path().filename().string());
    // Cameras to images by the rule of io/camera_matching.hpp (exact, normalised, number, order).
    const std::vector<std::string> cam_names = cams.names();
    const auto match = mbk::io::match_camera_folders(cam_names, names);
    if (!match) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw std::runtime_error("cannot match the " + std::to_string(cams.size()) + " cameras of " + intrinsics + " to the " +
                               std::to_string(names.size()) + " images of " + images + " (" + list + ")");
    }
    if (match->rule == mbk::io::camera_match_rule::natural_order)
      std::cerr << "note: image names do not identify the cameras; matched in natural order\n";
    const std::vector<std::size_t>& pick = match->folder_of;
    const auto up_axis = up == "z" ? mbk::calibration::up_axis::z : mbk::calibration::up_axis::y;
    const mbk::RowsX3<double> world = board->chessboard ? board->chessboard->world_points(up_axis) : mbk::RowsX3<double>();
    mbk::opencv::detection_options det;
    det.canonical_orientation = true;
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const fs::path& f = files[pick[i]];
      const cv::Mat img = mbk::opencv::read_grey_image(f);
      const auto& sz = cams[i].image_size();
      if (img.cols != static_cast<int>(sz.x()) || img.rows != static_cast<int>(sz.y()))
        throw std::runtime_error(f.string() + ": image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                                 " but camera " + cams[i].name() + " is calibrated for " + std::to_string(long(sz.x())) +
                                 "x" + std::to_string(long(sz.y())));
      if (board->charuco) {
        // The corners found (all, or those of the visible part) with the world points of their ids.
        const auto c = mbk::opencv::detect_charuco(img, *board->charuco);
        if (!c.ok())
          throw std::runtime_error(f.string() + ": no usable " + board_text + " board: " + mbk::opencv::describe(c.status));
        apply(i, board->charuco->world_points(c.value.ids, up_axis), c.value.corners, f.filename().string());
        continue;
      }
      const auto d = mbk::opencv::detect_chessboard(img, *board->chessboard, det);
      if (!d.ok()) throw std::runtime_error(f.string() + ": no complete " + board_text + " board found");
      if (d.value.orientation_ambiguous)
        std::cerr << "warning: " << f.filename().string() << ": a " << board_text
                  << " board looks the same after a half turn; cameras may disagree on the origin\n";
      apply(i, world, d.value.corners, f.filename().string());
    }
  } else {
    const auto obs = mbk::io::read_scene_points(points);
    for (const auto& o : obs)
      if (!cams.find(o.camera))
        throw mbk::parse_error(points, o.line, "camera", "'" + o.camera + "' is not a camera of " + intrinsics);
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const auto c = mbk::io::correspondences_of(obs, cams[i].name());
      apply(i, c.world, c.pixels, points);
    }
  }
  double mean = 0;
  for (double r : rms) mean += r / double(rms.size());
  cams.metadata.adjusted = false;
  cams.metadata.error = mean;
  mbk::io::write_calibration(out, cams);
  std::cerr << "wrote " << out << " (" << cams.size() << " cameras, mean RMS " << mean << " px)\n";
  return 0;
#endif
}

}  // namespace

MBK_CLI_COMMAND(mbk::cli::calib_images::intrinsics_name, mbk::cli::calib_images::intrinsics_summary, calib_intrinsics);
MBK_CLI_COMMAND(mbk::cli::calib_images::extrinsics_name, mbk::cli::calib_images::extrinsics_summary, calib_extrinsics);

#if MBK_CLI_MODULE
// Built as the OpenCV module (module.hpp): the executable asks for the commands registered here.
extern "C" const std::vector<mbk::cli::command>* mbk_cli_module_commands() { return &mbk::cli::registry(); }
#endif
