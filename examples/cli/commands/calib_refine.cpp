// mbk calib refine: bundle adjustment of a calibration from the 2D keypoints of a capture (issue
// 12 section 3, as anipose does):
//   mbk calib refine --calib C.toml --pose DIR --out C_refined.toml [--likelihood 0.3]
//                    [--reproj-px 15] [--loss huber|soft_l1|cauchy|none] [--loss-px 4]
//                    [--intrinsics] [--distortion] [--reference CAM] [--kept-views-only]
//                    [--iterations 200] [--solver eigen|ceres] [--skeleton body_25b] [--person 0]
// Both solvers minimise the same cost and reach the same minimum; the Eigen one is the default
// (about 10x less CPU than Ceres' on the Pose2Sim demo, docs/performance.md).
// The keypoints are triangulated with the calibration (mbk::triangulate_skeleton, as
// `mbk triangulate`), the points and the cameras' poses (and optionally intrinsics) are refined
// together under a robust loss, the refined calibration is written atomically, and the
// reprojection error before and after is printed per camera, then that of a new triangulation
// with the refined calibration. Gauge: the reference camera's pose is held and the scale (mean
// distance of the other centres to it) is kept, so the world frame stays the calibration's.

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>

#include "args.hpp"
#include "command.hpp"
#include "pose_input.hpp"
#include "mbk/calibration/bundle_adjustment.hpp"
#include "mbk/calibration/capture_observations.hpp"
#include "mbk/io/calibration.hpp"
#include "mbk/io/pose_trial.hpp"
#include "mbk/triangulation/skeleton_triangulation.hpp"
#include "mbk/triangulation/statistics.hpp"

#if MBK_HAVE_CERES
#include <glog/logging.h>

#include "mbk/ceres/bundle_adjustment.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using mbk::cli::usage_error;

struct refine_request {
  std::string calib, pose, out, reference;
  double likelihood = 0.3;
  double reproj_px = 15.0;
  std::string loss = "huber";
  double loss_px = 4.0;
  bool intrinsics = false, distortion = false, kept_views_only = false;
  int iterations = 200;
  std::string solver = "eigen";
  std::string skeleton = "body_25b";
  int person = 0;
};

refine_request parse_request(mbk::cli::arguments args, bool& help) {
  refine_request r;
  mbk::cli::arg_parser p(
      "calib refine --calib C.toml --pose DIR --out C_refined.toml [options]",
      "Refine a calibration by bundle adjustment on the 2D keypoints of a capture: the keypoints\n"
      "are triangulated (as mbk triangulate does), then the camera poses (and with --intrinsics /\n"
      "--distortion the lens parameters) and the 3D points are refined together, minimising the\n"
      "robust reprojection error. The reference camera's pose and the scale of the rig are kept,\n"
      "so the world frame stays the calibration's. The reprojection error before and after is\n"
      "printed per camera. DIR holds one folder of JSON files per camera, or is a trial folder\n"
      "with pose-associated/ or pose/.");
  p.option("calib", "C.toml", "calibration to refine (.toml, .qca.txt, .yml; required)", &r.calib);
  p.option("pose", "DIR", "folder of per-camera JSON folders, or a trial folder (required)", &r.pose);
  p.option("out", "C_refined.toml", "refined calibration (.toml or .yml; required)", &r.out);
  p.option("likelihood", "L", "views with a lower confidence are not used (default 0.3)", &r.likelihood);
  p.option("reproj-px", "PX", "triangulation: largest mean reprojection error of a kept point (default 15)",
           &r.reproj_px);
  p.choice("loss", {"huber", "soft_l1", "cauchy", "none"}, "robust loss of the refinement (default huber)", &r.loss);
  p.option("loss-px", "PX", "scale of the robust loss: where it leaves the quadratic (default 4)", &r.loss_px);
  p.flag("intrinsics", "also refine fx, fy, cx, cy", &r.intrinsics);
  p.flag("distortion", "also refine the distortion coefficients", &r.distortion);
  p.option("reference", "CAM", "camera whose pose is held (default: the first)", &r.reference);
  p.flag("kept-views-only", "use only the views the robust triangulation kept for each point", &r.kept_views_only);
  p.option("iterations", "N", "largest number of solver iterations (default 200)", &r.iterations);
  p.choice("solver", {"eigen", "ceres"},
           "eigen: mbk's Schur-complement Levenberg-Marquardt (default); ceres: the same problem on Ceres"
#if !MBK_HAVE_CERES
           " (not in this build: it has no Ceres component)"
#endif
           ,
           &r.solver);
  p.option("skeleton", "NAME", "keypoint set of the JSON files (default body_25b)", &r.skeleton);
  p.option("person", "N", "index in each file's people array (default 0)", &r.person);
  help = !p.parse(args);
  if (help) return r;
  if (r.calib.empty()) throw usage_error("missing --calib C.toml");
  if (r.pose.empty()) throw usage_error("missing --pose DIR");
  if (r.out.empty()) throw usage_error("missing --out C_refined.toml");
  try {
    if (mbk::io::calibration_format_of(r.out) == mbk::io::calibration_format::qca)
      throw usage_error("--out: writing Qualisys .qca.txt is not supported; use .toml or .yml");
  } catch (const mbk::invalid_argument& e) {
    throw usage_error(std::string("--out: ") + e.what());
  }
  if (!(r.likelihood >= 0 && r.likelihood <= 1)) throw usage_error("--likelihood: expected a number in [0, 1]");
  if (!(r.reproj_px >= 0)) throw usage_error("--reproj-px: expected a number of pixels >= 0");
  if (!(r.loss_px > 0) || !std::isfinite(r.loss_px)) throw usage_error("--loss-px: expected a positive number of pixels");
  if (r.iterations < 1) throw usage_error("--iterations: expected at least 1");
  if (r.person < 0) throw usage_error("--person: expected an index >= 0");
  if (!mbk::find_skeleton(r.skeleton)) throw usage_error("--skeleton " + r.skeleton + ": unknown keypoint set");
#if !MBK_HAVE_CERES
  if (r.solver == "ceres") throw usage_error("--solver ceres: this build of mbk has no Ceres component (mbk::ceres)");
#endif
  return r;
}

/// Mean reprojection error of the points a triangulation kept.
double triangulation_error(const mbk::io::pose_trial& trial, const mbk::CameraSet& cams, const mbk::skeleton& sk,
                           const mbk::robust_triangulation_options& ro) {
  const mbk::robust_triangulator triangulator(cams, ro);
  const auto tri = mbk::triangulate_skeleton(trial.keypoints, triangulator, sk, 60.0, trial.first_frame);
  return mbk::compute_statistics(tri, cams.names()).mean_error_px;
}

void print_statistics_row(const std::string& name, const mbk::calibration::reprojection_statistics& before,
                          const mbk::calibration::reprojection_statistics& after) {
  std::printf("%-12s %8lld %10.3f %10.3f %10.3f %10.3f %10.3f %10.3f\n", name.c_str(),
              static_cast<long long>(before.observations), before.mean, after.mean, before.median, after.median, before.rms,
              after.rms);
}

int calib_refine(mbk::cli::arguments args) {
  bool help = false;
  const refine_request r = parse_request(args, help);
  if (help) return 0;

  mbk::CameraSet cams = mbk::io::read_calibration(r.calib);
  if (cams.size() < 2) throw mbk::parse_error(r.calib, 0, "", "expected at least 2 cameras to refine");
  mbk::calibration::bundle_adjustment_options opt;
  if (!r.reference.empty()) {
    const auto ref = cams.find(r.reference);
    if (!ref) throw usage_error("--reference " + r.reference + ": not a camera of " + r.calib);
    opt.reference_camera = static_cast<mbk::index_t>(*ref);
  }
  for (const mbk::Camera& c : cams)
    if (c.fisheye()) throw mbk::parse_error(r.calib, 0, c.name(), "fisheye cameras cannot be refined (pinhole model only)");
  const mbk::skeleton& sk = *mbk::find_skeleton(r.skeleton);
  const mbk::io::pose_trial trial = mbk::cli::read_pose_input(r.pose, cams, sk, r.person);

  mbk::robust_triangulation_options ro;
  ro.likelihood_threshold = r.likelihood;
  ro.max_reprojection_error_px = r.reproj_px;
  const mbk::robust_triangulator triangulator(cams, ro);
  const auto tri = mbk::triangulate_skeleton(trial.keypoints, triangulator, sk, 60.0, trial.first_frame);
  const double triangulated_before = mbk::compute_statistics(tri, cams.names()).mean_error_px;
  const std::vector<mbk::index_t> columns = mbk::triangulation_columns(trial.keypoints, sk);
  auto problem = mbk::calibration::capture_observations(trial.keypoints, std::span<const mbk::index_t>(columns), tri,
                                                         {.min_confidence = r.likelihood, .kept_views_only = r.kept_views_only});

  opt.refine_intrinsics = r.intrinsics;
  opt.refine_distortion = r.distortion;
  opt.loss = {r.loss == "huber"     ? mbk::optim::loss_kind::huber
              : r.loss == "soft_l1" ? mbk::optim::loss_kind::soft_l1
              : r.loss == "cauchy"  ? mbk::optim::loss_kind::cauchy
                                    : mbk::optim::loss_kind::trivial,
              r.loss_px};
  opt.solver.max_iterations = r.iterations;
  const mbk::CameraSet start = cams;
#if MBK_HAVE_CERES
  // Ceres logs every step its linear solver rejects (the free scale direction of the gauge makes
  // the reduced camera system singular at small damping, which its trust region survives): keep
  // only its errors on stderr.
  FLAGS_minloglevel = google::GLOG_ERROR;
#endif
  const auto res =
#if MBK_HAVE_CERES
      r.solver == "ceres" ? mbk::ceres_backend::bundle_adjust(cams, problem.points, problem.observations, opt) :
#endif
                          mbk::calibration::bundle_adjust(cams, problem.points, problem.observations, opt);
  if (res.status == mbk::calibration::bundle_adjustment_status::too_few_observations)
    throw std::runtime_error("no keypoint of " + r.pose + " is triangulated and seen by two cameras: nothing to refine");
  if (!res.ok()) throw std::runtime_error("the bundle adjustment failed (the solver could not evaluate or diverged)");
  const auto& rep = res.value;

  std::printf("bundle adjustment (%s, %s loss %.3g px): %lld observations of %lld points used, %lld left out, "
              "%d iterations, cost %.6g -> %.6g\n",
              r.solver.c_str(), r.loss.c_str(), r.loss_px, static_cast<long long>(rep.used_observations),
              static_cast<long long>(problem.points.rows()), static_cast<long long>(rep.unused_observations),
              rep.solver.iterations, rep.solver.initial_cost, rep.solver.final_cost);
  std::printf("reprojection error (px)\n%-12s %8s %10s %10s %10s %10s %10s %10s\n", "camera", "obs", "mean", "mean'",
              "median", "median'", "rms", "rms'");
  for (const auto& c : rep.cameras) print_statistics_row(c.camera, c.before, c.after);
  print_statistics_row("all", rep.before, rep.after);
  for (std::size_t j = 0; j < cams.size(); ++j)
    std::printf("%-12s centre moved %.4f m, rotated %.4f deg%s\n", cams[j].name().c_str(),
                (cams[j].position() - start[j].position()).norm(),
                Eigen::AngleAxisd(cams[j].rotation() * start[j].rotation().transpose()).angle() * 180.0 / std::numbers::pi,
                static_cast<mbk::index_t>(j) == opt.reference_camera ? " (reference)" : "");
  const double triangulated_after = triangulation_error(trial, cams, sk, ro);
  std::printf("triangulation (mbk triangulate's): mean reprojection error %.3f -> %.3f px\n", triangulated_before,
              triangulated_after);

  std::fflush(stdout);
  cams.metadata.adjusted = true;
  cams.metadata.error = rep.after.mean;
  mbk::io::write_calibration(r.out, cams);
  std::cerr << "wrote " << r.out << "\n";
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("calib refine", "refine a calibration by bundle adjustment on a capture's 2D keypoints", calib_refine);
