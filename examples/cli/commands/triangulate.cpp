// mbk triangulate: calibrated 2D keypoints of a trial (per-camera OpenPose JSON folders) to a TRC
// file of 3D markers, as Pose2Sim's triangulation step does (issue 4):
//   mbk triangulate --calib C.toml --pose DIR --out OUT.trc [--likelihood 0.3] [--reproj-px 15]
//                   [--min-cams 2] [--interp cubic|linear|none] [--max-gap 10] [--up y|z]
//                   [--skeleton body_25b] [--person 0] [--report stats.json] [--rate 60]
//                   [--exclusion exhaustive|greedy] [--undistort] [--no-extrapolate]
// DIR is a folder of camera folders (e.g. a trial's pose-associated/), or a trial folder holding
// pose-associated/ or pose/. Camera folders are matched to the calibration's cameras by
// io::read_pose_trial's rule. The steps are mbk::triangulate_skeleton (robust weighted DLT with
// camera exclusion), mbk::finish_markers (gap filling, Z-up -> Y-up), then the TRC and the
// optional JSON statistics report, both written atomically.

#include <filesystem>
#include <iostream>
#include <string>

#include "args.hpp"
#include "command.hpp"
#include "pose_input.hpp"
#include "mbk/io/calibration.hpp"
#include "mbk/io/pose_trial.hpp"
#include "mbk/io/trc.hpp"
#include "mbk/io/triangulation_report.hpp"
#include "mbk/triangulation/skeleton_triangulation.hpp"
#include "mbk/triangulation/statistics.hpp"
#include "progress.hpp"

namespace {

namespace fs = std::filesystem;

struct triangulate_request {
  std::string calib, pose, out, report;
  double likelihood = 0.3;
  double reproj_px = 15.0;
  int min_cams = 2;
  std::string interp = "cubic";
  int max_gap = 10;
  std::string up = "y";
  std::string skeleton = "body_25b";
  int person = 0;
  double rate = 60.0;
  std::string exclusion = "exhaustive";
  bool undistort = false;
  bool no_extrapolate = false;
};

triangulate_request parse_request(mbk::cli::arguments args, bool& help) {
  triangulate_request r;
  mbk::cli::arg_parser p(
      "triangulate --calib C.toml --pose DIR --out OUT.trc [options]",
      "Triangulate the 2D keypoints of a trial into 3D markers (TRC, metres), as Pose2Sim does:\n"
      "weighted DLT per keypoint and frame, views under --likelihood ignored, cameras excluded\n"
      "(every combination, fewest first) until the mean reprojection error is <= --reproj-px,\n"
      "then gaps of at most --max-gap frames filled (extrapolating at the ends) and Z-up turned\n"
      "into Y-up. DIR holds one folder of JSON files per camera (a trial's pose-associated/), or\n"
      "is a trial folder with pose-associated/ or pose/.");
  p.option("calib", "C.toml", "calibration file (.toml, .qca.txt, .yml; required)", &r.calib);
  p.option("pose", "DIR", "folder of per-camera JSON folders (required)", &r.pose);
  p.option("out", "OUT.trc", "output marker file (required)", &r.out);
  p.option("likelihood", "L", "views with a lower confidence are ignored (default 0.3)", &r.likelihood);
  p.option("reproj-px", "PX", "largest mean reprojection error of a kept point (default 15)", &r.reproj_px);
  p.option("min-cams", "N", "fewest cameras a point is triangulated from (default 2)", &r.min_cams);
  p.choice("interp", {"cubic", "linear", "none"}, "gap filling of the trajectories (default cubic)", &r.interp);
  p.option("max-gap", "FRAMES", "longest gap to fill, in frames (default 10)", &r.max_gap);
  p.flag("no-extrapolate", "leave missing samples at the start and end missing", &r.no_extrapolate);
  p.choice("up", {"y", "z"}, "up axis of the output: y applies Pose2Sim's Z-up -> Y-up swap (default y)", &r.up);
  p.option("skeleton", "NAME", "keypoint set of the JSON files: body_25b, body_25, coco_17, halpe_26 (default body_25b)",
           &r.skeleton);
  p.option("person", "N", "index in each file's people array (default 0)", &r.person);
  p.option("rate", "HZ", "frame rate written to the TRC (default 60)", &r.rate);
  p.choice("exclusion", {"exhaustive", "greedy"},
           "camera exclusion: Pose2Sim's exhaustive search, or greedy worst-camera removal for many cameras "
           "(default exhaustive)",
           &r.exclusion);
  p.flag("undistort", "undistort the observations before triangulating (default: as Pose2Sim, not)", &r.undistort);
  p.option("report", "stats.json", "also write the triangulation statistics as JSON", &r.report);
  help = !p.parse(args);
  if (help) return r;
  if (r.calib.empty()) throw mbk::cli::usage_error("missing --calib C.toml");
  if (r.pose.empty()) throw mbk::cli::usage_error("missing --pose DIR");
  if (r.out.empty()) throw mbk::cli::usage_error("missing --out OUT.trc");
  if (!r.out.ends_with(".trc")) throw mbk::cli::usage_error("--out: expected a .trc file name, got '" + r.out + "'");
  if (!(r.likelihood >= 0 && r.likelihood <= 1)) throw mbk::cli::usage_error("--likelihood: expected a number in [0, 1]");
  if (!(r.reproj_px >= 0)) throw mbk::cli::usage_error("--reproj-px: expected a number of pixels >= 0");
  if (r.min_cams < 2) throw mbk::cli::usage_error("--min-cams: expected at least 2 cameras");
  if (r.max_gap < 0) throw mbk::cli::usage_error("--max-gap: expected a number of frames >= 0");
  if (r.person < 0) throw mbk::cli::usage_error("--person: expected an index >= 0");
  if (!(r.rate > 0) || !std::isfinite(r.rate)) throw mbk::cli::usage_error("--rate: expected a positive frame rate");
  if (!mbk::find_skeleton(r.skeleton)) throw mbk::cli::usage_error("--skeleton " + r.skeleton + ": unknown keypoint set");
  return r;
}

int triangulate_command(mbk::cli::arguments args) {
  bool help = false;
  const triangulate_request r = parse_request(args, help);
  if (help) return 0;

  const mbk::CameraSet cams = mbk::io::read_calibration(r.calib);
  if (cams.size() < 2) throw mbk::parse_error(r.calib, 0, "", "expected at least 2 cameras to triangulate");
  const mbk::skeleton& sk = *mbk::find_skeleton(r.skeleton);
  const mbk::io::pose_trial trial = mbk::cli::read_pose_input(r.pose, cams, sk, r.person);

  mbk::robust_triangulation_options ro;
  ro.likelihood_threshold = r.likelihood;
  ro.max_reprojection_error_px = r.reproj_px;
  ro.min_cameras = r.min_cams;
  ro.strategy = r.exclusion == "greedy" ? mbk::exclusion_strategy::greedy : mbk::exclusion_strategy::exhaustive;
  ro.undistort = r.undistort;
  const mbk::robust_triangulator triangulator(cams, ro);

  mbk::cli::progress_bar bar("triangulate", static_cast<long>(trial.keypoints.frames()));
  auto result = mbk::triangulate_skeleton(trial.keypoints, triangulator, sk, r.rate, trial.first_frame,
                                          [&](mbk::index_t done, mbk::index_t) { bar.update(static_cast<long>(done)); });
  bar.finish();
  const mbk::triangulation_statistics stats = mbk::compute_statistics(result, cams.names());

  mbk::marker_output_options mo;
  mo.gap_fill.method = r.interp == "cubic"    ? mbk::gap_fill_method::cubic
                       : r.interp == "linear" ? mbk::gap_fill_method::linear
                                              : mbk::gap_fill_method::none;
  mo.gap_fill.max_gap = r.max_gap;
  mo.gap_fill.extrapolate = !r.no_extrapolate;
  mo.up = r.up == "y" ? mbk::up_axis::y : mbk::up_axis::z;
  const mbk::gap_fill_report filled = mbk::finish_markers(result.markers, mo);

  // Pose2Sim writes the shortest text that reads back exactly (Python's repr).
  mbk::io::write_trc(r.out, result.markers, {}, {.significant_digits = 0});
  if (!r.report.empty()) mbk::io::write_triangulation_report(r.report, stats, &ro);

  std::cerr << "triangulated " << stats.frames << " frames x " << stats.markers << " markers from " << stats.cameras
            << " cameras: mean reprojection error " << stats.mean_error_px << " px, " << stats.mean_cameras_excluded
            << " cameras excluded per point, " << stats.missing_points << " points missing";
  if (mo.gap_fill.method != mbk::gap_fill_method::none)
    std::cerr << " (" << filled.filled / 3 << " filled, " << filled.missing / 3 << " still missing)";
  std::cerr << "\nwrote " << r.out << (r.report.empty() ? "" : " and " + r.report) << "\n";
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("triangulate", "triangulate a trial's 2D keypoints into 3D markers (TRC), as Pose2Sim does",
                triangulate_command);
