// mbk pipeline: the reference pipeline from 2D keypoints to joint angles, anthropometry and a
// report (issue 11):
//   mbk pipeline [PROJECT_DIR] [--config pipeline.toml] [--print-config]
// Stages: calibration -> 2D keypoints -> triangulation (+ gap filling) -> filtering ->
// augmentation (when configured) -> IK on the built-in model -> anthropometry -> kinetics ->
// report (+ accuracy.json when PROJECT_DIR/ground_truth exists). Outputs use Pose2Sim's folder
// names: pose-3d/<trial>.trc, pose-3d/<trial>_filt.trc, kinematics/<trial>.mot, plus
// anthropometry.json, loads.sto + lumbar_load.json (kinetics), triangulation.json, report.html and
// pipeline.log (timings per stage).
// Without PROJECT_DIR the default capture (a squat-lift, seed 1) is synthesised into a temporary
// folder first.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "args.hpp"
#include "command.hpp"
#include "mbk/anthropometry/procedural_measure.hpp"
#include "mbk/augment/augment.hpp"
#include "mbk/io/marker_augmenter.hpp"
#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/io/calibration.hpp"
#include "mbk/io/natural_sort.hpp"
#include "mbk/io/pose_trial.hpp"
#include "mbk/io/storage_file.hpp"
#include "mbk/io/synthetic_trial.hpp"
#include "mbk/io/trc.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/inverse_kinematics.hpp"
#include "mbk/kinematics/motion.hpp"
#include "mbk/triangulation/skeleton_triangulation.hpp"
#include "mbk/triangulation/statistics.hpp"
#include "mbk/io/lumbar_report.hpp"
#include "pipeline/body_fit.hpp"
#include "pipeline/config.hpp"
#include "pipeline/filtering.hpp"
#include "pipeline/kinetics.hpp"
#include "pipeline/report.hpp"
#include "pipeline/outliers.hpp"
#include "pipeline/keypoint_weights.hpp"
#include "pipeline/pelvis_tilt.hpp"
#include "pipeline/scaling.hpp"

namespace fs = std::filesystem;

namespace {

using json = nlohmann::json;

/// Times the stages and keeps the log lines.
struct stage_log {
  std::vector<std::pair<std::string, double>> timings;
  std::string text;
  void run(const std::string& name, const std::function<std::string()>& body) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string summary = body();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timings.emplace_back(name, s);
    std::ostringstream os;
    os << name << ": " << summary << " (" << mbk::pipeline::fixed(s * 1000, 1) << " ms)\n";
    text += os.str();
    std::cerr << os.str();
  }
};

fs::path find_calibration(const fs::path& project) {
  const fs::path dir = project / "calibration";
  std::vector<fs::path> files;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && (e.path().extension() == ".toml" || e.path().extension() == ".qca" ||
                                  e.path().extension() == ".yml" || e.path().extension() == ".yaml" ||
                                  e.path().extension() == ".txt"))
        files.push_back(e.path());
  if (files.empty()) throw mbk::parse_error(dir.string(), 0, "", "no calibration file (expected calibration/*.toml)");
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return mbk::io::natural_less(a.filename().string(), b.filename().string());
  });
  return files.front();
}

/// Stature from the keypoints: the 90th percentile over frames of head top minus the lowest
/// foot keypoint (y up), robust to the frames where the subject bends and to outliers.
double estimate_height(const mbk::MarkerTrajectory& t) {
  std::vector<double> h;
  for (double v : mbk::pipeline::head_to_floor(t))
    if (std::isfinite(v)) h.push_back(v);
  if (h.empty()) return std::nan("");
  std::sort(h.begin(), h.end());
  return h[std::size_t(0.9 * double(h.size() - 1))];
}

/// The IK tasks: every model marker (keypoints weigh 1, the augmenters' markers
/// cfg.augmented_marker_weight) and the configured priors.
mbk::kinematics::ik_task_set ik_tasks(const mbk::kinematics::model& m, const mbk::pipeline::config& cfg,
                                      const std::vector<std::string>& augmented) {
  auto tasks = mbk::kinematics::all_markers_task_set(m);
  const auto is_augmented = [&](const std::string& n) { return std::find(augmented.begin(), augmented.end(), n) != augmented.end(); };
  const auto on_listed_body = [&](const std::string& n) {
    if (cfg.augmented_bodies.empty()) return true;
    const auto& body = m.bodies()[std::size_t(m.markers()[std::size_t(*m.find_marker(n))].body)].name;
    return std::find(cfg.augmented_bodies.begin(), cfg.augmented_bodies.end(), body) != cfg.augmented_bodies.end();
  };
  std::erase_if(tasks.markers, [&](const auto& t) { return is_augmented(t.name) && !on_listed_body(t.name); });
  for (auto& t : tasks.markers)
    if (is_augmented(t.name)) t.weight = cfg.augmented_marker_weight;
  if (cfg.pelvis_tilt_prior > 0) tasks.coordinates.push_back({"pelvis_tilt", cfg.pelvis_tilt_prior, std::nullopt});
  if (cfg.lumbar_prior > 0) tasks.coordinates.push_back({"lumbar_extension", cfg.lumbar_prior, std::nullopt});
  return tasks;
}

/// Per-coordinate RMSE and mean error (degrees for rotations) between two motions on common
/// frames (matched by row; the ground truth starts at frame 0 as the estimate does).
json angle_errors(const mbk::Storage& est, const mbk::Storage& truth, const std::vector<std::string>& names, json& me) {
  json rmse = json::object();
  me = json::object();
  for (const auto& n : names) {
    const auto ie = est.column_index(n), it = truth.column_index(n);
    if (!ie || !it) continue;
    const mbk::index_t rows = std::min(est.rows(), truth.rows());
    double s2 = 0, s1 = 0;
    long k = 0;
    for (mbk::index_t r = 0; r < rows; ++r) {
      const double d = est.values()(r, *ie) - truth.values()(r, *it);
      if (!std::isfinite(d)) continue;
      s2 += d * d;
      s1 += d;
      ++k;
    }
    if (k == 0) continue;
    rmse[n] = std::sqrt(s2 / double(k));
    me[n] = s1 / double(k);
  }
  return rmse;
}

/// Share (%) of the views of the triangulated keypoints that are absent or under the likelihood
/// threshold: Pose2Sim's "cameras excluded" counts these too, so the difference between the two
/// is what the reprojection-error test removed.
double views_below_likelihood_percent(const mbk::Keypoints2D& kp, const std::vector<std::string>& names, double threshold) {
  long low = 0, all = 0;
  for (const auto& n : names) {
    const auto k = kp.keypoint_index(n);
    if (!k) continue;
    for (mbk::index_t c = 0; c < kp.cameras(); ++c)
      for (mbk::index_t f = 0; f < kp.frames(); ++f) {
        ++all;
        const double l = kp.at(c, f, *k).z();
        low += !(kp.present(c, f, *k) && l >= threshold);
      }
  }
  return all ? 100.0 * double(low) / double(all) : NAN;
}

struct run_result {
  fs::path report;
  std::string summary;
};

run_result run_pipeline(const fs::path& project, const mbk::pipeline::config& cfg) {
  stage_log log;
  const std::string trial = cfg.trial_name.empty() ? fs::absolute(project).lexically_normal().filename().string() : cfg.trial_name;
  fs::create_directories(project / "pose-3d");
  fs::create_directories(project / "kinematics");
  mbk::CameraSet cams;
  mbk::io::pose_trial poses;
  std::optional<mbk::trial_triangulation<double>> tri;
  mbk::triangulation_statistics stats;
  mbk::MarkerTrajectory markers, filtered;
  std::optional<mbk::MatXRowMajor<double>> keypoint_weights;  // per-frame IK weights of the keypoints
  std::optional<mbk::kinematics::model> model;
  mbk::Storage motion;
  mbk::kinematics::ik_trajectory ik_motion;  // the IK stage's solution (radians, metres)
  double height = cfg.height_m, mass = cfg.mass_kg;
  double low_likelihood_percent = NAN;
  mbk::anthropometry::measurements anthro;
  std::vector<std::string> notes;

  log.run("calibration", [&] {
    const fs::path f = find_calibration(project);
    cams = mbk::io::read_calibration(f);
    return std::to_string(cams.size()) + " cameras from " + f.filename().string();
  });
  log.run("keypoints", [&] {
    poses = mbk::io::read_pose_trial(project, cams);
    for (const auto& n : poses.notes) notes.push_back(n);
    return std::to_string(poses.keypoints.frames()) + " frames x " + std::to_string(poses.keypoints.cameras()) +
           " cameras from " + poses.pose_folder.filename().string() + "/";
  });
  log.run("triangulation", [&] {
    mbk::robust_triangulation_options o;
    o.likelihood_threshold = cfg.likelihood_threshold;
    o.max_reprojection_error_px = cfg.reprojection_error_px;
    o.min_cameras = cfg.min_cameras;
    o.undistort = cfg.undistort;
    const mbk::robust_triangulator triangulator(cams, o);
    tri = mbk::triangulate_skeleton(poses.keypoints, triangulator, mbk::body_25b, cfg.frame_rate, poses.first_frame);
    stats = mbk::compute_statistics(*tri, cams.names());
    markers = tri->markers;
    long spikes = 0;
    if (cfg.reject_spikes) spikes = mbk::pipeline::reject_spikes(markers, {cfg.spike_half_window, cfg.spike_k, cfg.spike_floor_m});
    if (cfg.confidence_weights)
      keypoint_weights = mbk::pipeline::keypoint_confidence_weights(
          *tri, markers, poses.keypoints, mbk::triangulation_columns(poses.keypoints, mbk::body_25b), cfg.confidence_floor);
    mbk::marker_output_options mo;
    mo.gap_fill.max_gap = cfg.max_gap;
    // No extrapolation at the ends (Pose2Sim's default): a cubic through the first samples of a
    // keypoint that appears late diverges; IK skips missing markers instead.
    mo.gap_fill.extrapolate = false;
    const auto filled = mbk::finish_markers(markers, mo);
    mbk::io::write_trc(project / "pose-3d" / (trial + ".trc"), markers);
    low_likelihood_percent = views_below_likelihood_percent(poses.keypoints, markers.marker_names(), cfg.likelihood_threshold);
    return mbk::pipeline::fixed(stats.missing_percent, 1) + " % points missing before filling, mean reprojection error " +
           mbk::pipeline::fixed(stats.mean_error_px, 2) + " px, " + mbk::pipeline::fixed(stats.excluded_cameras_percent, 1) +
           " % cameras excluded (Pose2Sim's count; " + mbk::pipeline::fixed(low_likelihood_percent, 1) +
           " % of the views are missing or under the likelihood threshold); " + std::to_string(spikes) +
           " spikes rejected; " + std::to_string(filled.filled) + " samples filled";
  });
  log.run("filtering", [&] {
    filtered = markers;
    if (cfg.filter == "none") return std::string("skipped (filter = none)");
    if (cfg.cutoff_selection != "fixed") {
      if (!(cfg.max_cutoff_hz < cfg.frame_rate / 2))
        throw mbk::parse_error(project.string(), 0, "filtering.max_cutoff_hz",
                               "expected a cut-off below half the frame rate (" + mbk::pipeline::fixed(cfg.frame_rate / 2, 1) + " Hz)");
      const auto chosen = mbk::pipeline::filter_each_keypoint_at_its_residual_cutoff(
          filtered, cfg.frame_rate, {cfg.filter_order, cfg.min_cutoff_hz, cfg.max_cutoff_hz, 0.5, 0.4}, cfg.cutoff_hz,
          cfg.cutoff_selection == "least-risk");
      mbk::io::write_trc(project / "pose-3d" / (trial + "_filt.trc"), filtered);
      return "Butterworth order " + std::to_string(cfg.filter_order) + ", zero lag, per-keypoint cut-offs (" +
             cfg.cutoff_selection + ") " + chosen;
    }
    const auto sos = mbk::butter_sos<double>(cfg.filter_order / 2, cfg.cutoff_hz, mbk::filter_band::lowpass, cfg.frame_rate);
    mbk::sosfiltfilt_segments_in_place(sos, filtered);
    mbk::io::write_trc(project / "pose-3d" / (trial + "_filt.trc"), filtered);
    return "Butterworth order " + std::to_string(cfg.filter_order) + ", " + mbk::pipeline::fixed(cfg.cutoff_hz, 1) +
           " Hz, zero lag";
  });
  std::vector<std::string> augmented;  // names of the augmenters' markers, in IK with the keypoints
  log.run("augmentation", [&] {
    if (cfg.augmenters.empty()) return std::string("skipped (no [augmentation] model configured)");
    std::vector<mbk::augment::marker_augmenter<float>> models;
    for (const auto& dir : cfg.augmenters) models.push_back(mbk::io::read_marker_augmenter<float>(dir));
    // The augmenters read the keypoints divided by the stature and take the mass as an input:
    // the configured values, else the keypoints' head-to-floor estimate (the scaling refines the
    // stature later) and OpenCap's 70 kg when no mass is known yet.
    if (!(height > 0)) height = estimate_height(filtered);  // the scaling stage starts from it too
    const double h = height;
    const double kg = mass > 0 ? mass : 70.0;
    if (!(h > 1.0 && h < 2.5)) throw mbk::parse_error(project.string(), 0, "subject.height_m",
                                                      "could not estimate the stature for the augmenter; set it in the config");
    const auto before = filtered.markers();
    filtered = mbk::augment::augment_trajectory<float>(filtered, models, {h, kg});
    for (mbk::index_t k = before; k < filtered.markers(); ++k) augmented.push_back(filtered.marker_names()[std::size_t(k)]);
    mbk::io::write_trc(project / "pose-3d" / (trial + "_filt_LSTM.trc"), filtered);
    return std::to_string(models.size()) + " augmenter(s): " + std::to_string(augmented.size()) +
           " markers added (stature " + mbk::pipeline::fixed(h, 3) + " m, mass " + mbk::pipeline::fixed(kg, 1) + " kg)";
  });
  // The subject's sex as the model stages use it: the configured value, replaced by the one the
  // silhouettes give when the anthropometry stage fits it (then the model is scaled again).
  double sex = cfg.sex;
  // The scaled model (the scaling stage; `imply_stature`: the stature from the scaled segments).
  const auto scale_model = [&](bool imply_stature) {
    if (!cfg.scale) {
      model.emplace(mbk::kinematics::builtin_full_body_model({height, sex}));
      return "skipped (scaling.enabled = false): built-in model at the stature " + mbk::pipeline::fixed(height, 3) + " m";
    }
    auto scaled = mbk::pipeline::scale_builtin_to_upright_frames(filtered, {height, sex}, cfg.static_fraction);
    if (imply_stature) {
      // The head-to-floor estimate only seeds the generic model; the stature is what the scaled
      // segments imply, refined once (the generic proportions of the unmeasured dimensions
      // follow the stature they are built at).
      for (int pass = 0; pass < 2; ++pass) {
        height = mbk::pipeline::implied_stature(scaled, height, sex);
        scaled = mbk::pipeline::scale_builtin_to_upright_frames(filtered, {height, sex}, cfg.static_fraction);
      }
    }
    model.emplace(std::move(scaled.model));
    std::string placed;
    if (!augmented.empty()) {
      // The augmenters' markers go where they sit on this subject (marker placement on the
      // upright frames, the pose from the keypoints and the priors of the IK stage).
      auto pose_tasks = ik_tasks(*model, cfg, {});
      std::erase_if(pose_tasks.markers, [&](const auto& t) { return std::find(augmented.begin(), augmented.end(), t.name) != augmented.end(); });
      model.emplace(mbk::pipeline::place_markers_over_frames(*model, filtered, scaled.static_frames, augmented, pose_tasks));
      placed = "; " + std::to_string(augmented.size()) + " augmented markers placed";
    }
    std::string factors;
    for (const char* b : {"pelvis", "femur_r", "tibia_r", "torso", "humerus_r", "ulna_r", "head"})
      if (const auto i = model->find_body(b)) factors += std::string(factors.empty() ? "" : ", ") + b + " " +
                                                         mbk::pipeline::fixed(scaled.factors[std::size_t(*i)].x(), 3);
    return "built-in model at " + mbk::pipeline::fixed(height, 3) + " m scaled to the " +
           std::to_string(scaled.static_frames.size()) + " most upright frames (" + factors + ")" + placed;
  };
  log.run("scaling", [&] {
    if (!(height > 0)) height = estimate_height(filtered);
    if (!(height > 1.0 && height < 2.5)) throw mbk::parse_error(project.string(), 0, "subject.height_m",
                                                               "could not estimate the stature from the keypoints; set it in the config");
    return scale_model(!(cfg.height_m > 0));
  });
  // The IK weights of every observed marker (the keypoints' confidence weights); nullopt:
  // constant weights.
  std::optional<mbk::MatXRowMajor<double>> ik_weights;
  const auto ik_weights_of = [&](const mbk::MarkerTrajectory& t) -> std::optional<mbk::MatXRowMajor<double>> {
    if (!keypoint_weights) return std::nullopt;
    // The augmenters' markers are predicted from the keypoints: each frame's mean keypoint weight.
    mbk::MatXRowMajor<double> w(t.frames(), t.markers());
    const auto K = keypoint_weights->cols();
    w.leftCols(K) = *keypoint_weights;
    for (mbk::index_t f = 0; f < t.frames(); ++f) w.row(f).tail(t.markers() - K).setConstant(keypoint_weights->row(f).mean());
    return w;
  };
  // The motion (degrees) of coordinates q, on a time axis that starts where the ground truth's
  // does (frame 0 at t = 0). kinematics/<trial>.mot is written once the kinematic stages are done.
  const auto set_motion = [&](const mbk::MatXRowMajor<double>& q) {
    std::vector<double> times(std::size_t(q.rows()));
    for (std::size_t i = 0; i < times.size(); ++i) times[i] = double(i) / cfg.frame_rate;
    motion = mbk::kinematics::motion_to_storage(*model, times, q);
  };
  const auto solve_ik = [&] {
    const mbk::kinematics::ik_solver solver(*model, ik_tasks(*model, cfg, augmented), filtered.marker_names());
    mbk::kinematics::ik_options io;
    io.accuracy = cfg.ik_accuracy;
    io.robust_scale = cfg.ik_robust_scale_m;
    ik_weights = ik_weights_of(filtered);
    ik_motion = mbk::kinematics::solve_trajectory(solver, filtered, 0, filtered.frames() - 1, io, {}, {},
                                                  ik_weights ? &*ik_weights : nullptr);
    const auto& traj = ik_motion;
    set_motion(traj.coordinates);
    double rms = 0;
    long n = 0;
    for (const auto& r : traj.reports)
      if (std::isfinite(r.rms_error)) {
        rms += r.rms_error;
        ++n;
      }
    return std::to_string(traj.reports.size()) + " frames, mean marker RMS error " +
           mbk::pipeline::fixed(n ? 1000 * rms / double(n) : NAN, 1) + " mm";
  };
  log.run("IK", solve_ik);
  const mbk::anthropometry::procedural_measurer pm;
  std::optional<mbk::pipeline::silhouette_body_result> fitted;
  const bool sex_fitted = cfg.silhouette_fit_sex && cfg.sex == 0;  // when the silhouettes are fitted
  std::optional<mbk::io::mask_trial> masks;
  log.run("anthropometry", [&] {
    std::string why = "the project has no masks/ folder";
    if (!cfg.silhouettes) why = "anthropometry.silhouettes = false";
    else if ((masks = mbk::io::find_mask_trial(project, cams))) {
      for (const auto& n : masks->notes()) notes.push_back("masks: " + n);
      mbk::pipeline::silhouette_body_options so;
      so.frames = cfg.silhouette_frames;
      so.fit_sex = sex_fitted;
      so.loss_scale_px = cfg.silhouette_loss_px;
      so.crop_margin_px = cfg.silhouette_crop_margin_px;
      so.visual_hull = cfg.visual_hull;
      so.hull_cell_m = cfg.hull_cell_m;
      so.hull_refinements = cfg.hull_refinements;
      fitted = mbk::pipeline::fit_body_to_silhouettes(pm.model, pm, cams, *masks, poses.keypoints, cfg.likelihood_threshold, filtered,
                                                      poses.first_frame, height,
                                                      cfg.sex, so, why);
    }
    anthro = fitted ? fitted->measurements : pm.measure_shape({height, 0.0, cfg.sex});
    const std::string weight_model = std::string(mbk::anthropometry::to_string(anthro.weight.model)) + " weight model";
    json j = mbk::io::to_json(anthro);
    std::string source;
    if (fitted) {
      source = "silhouette fit (procedural body, girth " + mbk::pipeline::fixed(fitted->shape.girth, 3) +
               (sex_fitted ? ", sex " + mbk::pipeline::fixed(fitted->shape.sex, 2) : std::string()) +
               " from the masks of " +
               std::to_string(fitted->frames.size()) + " frames, " + weight_model + ")";
      j["silhouette_fit"] = mbk::pipeline::silhouette_json(*fitted);
    } else {
      source = "population prior (procedural body, mean girth, " + weight_model + ")";
      notes.push_back("anthropometry: no silhouette fit (" + why + "), so the body is the procedural body of the estimated "
                      "stature with the population-mean girth; its weight is a population prior, not a measurement");
      j["silhouette_fit"] = {{"skipped", why}};
    }
    if (!(mass > 0)) mass = anthro.weight.weight_kg;
    j["weight_source"] = cfg.mass_kg > 0 ? "config" : source;
    j["mass_kg"] = mass;
    mbk::io::write_file_atomically(project / "anthropometry.json", j.dump(2) + "\n");
    std::string check;
    if (fitted && j["silhouette_fit"].contains("hull_to_body_volume_ratio"))
      check = "; visual hull / fitted body volume " + mbk::pipeline::fixed(j["silhouette_fit"]["hull_to_body_volume_ratio"].get<double>(), 3);
    return "height " + mbk::pipeline::fixed(height, 3) + " m, weight " + mbk::pipeline::fixed(mass, 1) + " kg (" +
           j["weight_source"].get<std::string>() + ")" + check;
  });
  log.run("rescaling", [&] {
    if (!fitted || !sex_fitted) return std::string("skipped (the sex was given, or no silhouette fit)");
    sex = fitted->shape.sex;
    // The stature stays the one the anthropometry measured at; the segments' generic proportions
    // (the dimensions the keypoints do not measure) follow the fitted sex.
    const std::string scaled = scale_model(false);
    return "sex " + mbk::pipeline::fixed(sex, 2) + " from the silhouettes: " + scaled + "; IK: " + solve_ik();
  });
  log.run("pelvis", [&] {
    if (!cfg.pelvis_from_silhouettes) return std::string("skipped (kinematics.pelvis_from_silhouettes = false)");
    if (!fitted) return std::string("skipped (no silhouette fit: the tilt stays the IK priors')");
    mbk::pipeline::pelvis_tilt_options po;
    po.frame_step = cfg.pelvis_frame_step;
    po.search_deg = cfg.pelvis_search_deg;
    po.frame_rate = cfg.frame_rate;
    po.ik_robust_scale = cfg.ik_robust_scale_m;
    po.loss_scale_px = cfg.silhouette_loss_px;
    po.crop_margin_px = cfg.silhouette_crop_margin_px;
    const auto r = mbk::pipeline::resolve_pelvis_tilt(*model, ik_tasks(*model, cfg, augmented), filtered, ik_motion.coordinates,
                                                      pm.model, fitted->fit.beta, cams, *masks, poses.first_frame, po,
                                                      ik_weights ? &*ik_weights : nullptr);
    if (r.measured == 0) {
      notes.push_back("pelvis: no frame's silhouettes gave a tilt; the tilt is the IK priors'");
      return std::string("no frame measured (the tilt stays the IK priors')");
    }
    set_motion(r.coordinates);
    double mean = 0, lo = INFINITY, hi = -INFINITY;
    for (const double d : r.offset_deg)
      if (std::isfinite(d)) {
        mean += d;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    return "tilt from the silhouettes of " + std::to_string(r.measured) + " of " + std::to_string(r.frames.size()) +
           " frames (every " + std::to_string(po.frame_step) + "), offset from IK's " + mbk::pipeline::fixed(mean / double(r.measured), 2) +
           " deg on average (" + mbk::pipeline::fixed(lo, 2) + " .. " + mbk::pipeline::fixed(hi, 2) + ")" +
           (std::isfinite(r.tilt_cutoff_hz) ? ", smoothed at " + mbk::pipeline::fixed(r.tilt_cutoff_hz, 2) + " Hz" : std::string());
  });
  log.run("observability", [&] {
    // A coordinate with no tracked keypoint on the bodies its joint moves (the right leg's angles
    // on a frame without its knee, ankle and foot keypoints) is not measured on that frame: missing.
    const mbk::kinematics::ik_solver solver(*model, ik_tasks(*model, cfg, augmented), filtered.marker_names());
    const double unit = mbk::kinematics::metres_per_unit(filtered.units());
    // Coordinates that no frame observes (a hand's, without hand keypoints) are the priors' and
    // stay as they are; the others are set missing on the frames that do not observe them.
    const mbk::index_t frames = std::min(filtered.frames(), motion.rows());
    std::vector<std::vector<bool>> seen;
    std::vector<bool> ever(std::size_t(model->num_coordinates()), false);
    for (mbk::index_t f = 0; f < frames; ++f) {
      seen.push_back(mbk::kinematics::observed_coordinates(solver, filtered.frame(f) * unit));
      for (std::size_t c = 0; c < ever.size(); ++c) ever[c] = ever[c] || seen.back()[c];
    }
    long missing = 0;
    for (mbk::index_t f = 0; f < frames; ++f) {
      for (mbk::index_t c = 0; c < model->num_coordinates(); ++c) {
        if (seen[std::size_t(f)][std::size_t(c)] || !ever[std::size_t(c)]) continue;
        const auto col = motion.column_index(model->coordinates()[std::size_t(c)].name);
        if (!col || !std::isfinite(motion.values()(f, *col))) continue;
        motion.values()(f, *col) = NAN;
        ++missing;
      }
    }
    return std::to_string(missing) + " coordinate samples without a tracked keypoint below their joint set missing";
  });
  log.run("smoothing", [&] {
    if (!cfg.smooth_coordinates) return std::string("skipped (kinematics.smooth_coordinates = false)");
    mbk::residual_analysis_options ro;
    ro.order = cfg.filter_order;
    ro.min_hz = cfg.min_cutoff_hz;
    ro.max_hz = std::min(cfg.max_cutoff_hz, 0.45 * cfg.frame_rate);
    const std::string chosen = mbk::pipeline::smooth_each_coordinate(motion, cfg.frame_rate, ro);
    return "each coordinate at its least-risk cut-off: " + chosen;
  });
  mbk::io::write_storage(project / "kinematics" / (trial + ".mot"), motion);
  std::optional<mbk::pipeline::kinetics_result> loads;
  log.run("kinetics", [&] {
    if (!cfg.kinetics) return std::string("skipped (kinetics.enabled = false)");
    loads = mbk::pipeline::run_kinetics(*model, {height, sex}, mass, motion, cfg);
    mbk::io::storage_header h;
    h.name = "Inverse Dynamics";
    h.notes = {"mbk pipeline: generalised forces of the IK motion (N m, N), built-in model with de Leva segments, "
               "estimated ground reaction"};
    mbk::io::write_storage(project / "loads.sto", loads->forces, h);
    const auto rep = mbk::io::lumbar_report_json(*loads->lumbar, {"builtin (scaled)", "estimated",
                                                                  (project / "kinematics" / (trial + ".mot")).string(), "torso"});
    mbk::io::write_file_atomically(project / "lumbar_load.json", rep.dump(2) + "\n");
    const auto peak = loads->lumbar->peak();
    return std::to_string(loads->forces.rows()) + " frames, estimated ground reaction (floor at " +
           mbk::pipeline::fixed(loads->floor_height, 3) + " m), peak L5/S1 compression " +
           mbk::pipeline::fixed(peak.load.compression, 0) + " N at " + mbk::pipeline::fixed(peak.time, 2) + " s" +
           (loads->interpolated_frames ? ", " + std::to_string(loads->interpolated_frames) + " unsolved IK frames interpolated"
                                       : std::string());
  });

  // Accuracy against ground truth.
  json accuracy;
  std::optional<mbk::Storage> truth_motion, truth_moments;
  std::optional<std::vector<double>> truth_compression_kN, truth_compression_times;
  const fs::path gt = project / "ground_truth";
  if (fs::is_directory(gt)) {
    log.run("accuracy", [&] {
      truth_motion = mbk::io::read_storage(gt / "joint_angles.mot");
      const std::vector<std::string> coords{"hip_flexion_r",  "hip_flexion_l", "knee_angle_r",     "knee_angle_l",
                                            "elbow_flex_r",   "elbow_flex_l",  "ankle_angle_r",    "ankle_angle_l",
                                            "hip_adduction_r", "hip_adduction_l", "lumbar_extension", "arm_flex_r",
                                            "arm_flex_l"};
      json me;
      accuracy["joint_angle_rmse_deg"] = angle_errors(motion, *truth_motion, coords, me);
      accuracy["joint_angle_me_deg"] = me;
      const json truth_anthro = json::parse(mbk::io::read_file(gt / "anthropometry.json"));
      const double h_true = truth_anthro["height_m"].get<double>(), m_true = truth_anthro["mass_kg"].get<double>();
      accuracy["height_error_percent"] = 100 * (height - h_true) / h_true;
      accuracy["weight_error_percent"] = 100 * (mass - m_true) / m_true;
      json meas = json::object();
      for (const auto& c : anthro.circumferences)
        if (truth_anthro["measurements_m"].contains(c.name))
          meas[c.name] = 100 * (c.tape_m - truth_anthro["measurements_m"][c.name].get<double>()) /
                         truth_anthro["measurements_m"][c.name].get<double>();
      for (const auto& l : anthro.lengths)
        if (truth_anthro["measurements_m"].contains(l.name))
          meas[l.name] = 100 * (l.m - truth_anthro["measurements_m"][l.name].get<double>()) /
                         truth_anthro["measurements_m"][l.name].get<double>();
      accuracy["measurement_error_percent"] = meas;
      const auto truth_kp = mbk::io::read_trc(gt / "keypoints.trc");
      double s2 = 0;
      long n = 0;
      for (mbk::index_t f = 0; f < std::min(truth_kp.frames(), filtered.frames()); ++f)
        for (mbk::index_t k = 0; k < filtered.markers(); ++k) {
          const auto it = truth_kp.marker_index(filtered.marker_names()[std::size_t(k)]);
          if (!it) continue;
          const double d2 = (filtered.frame(f).row(k) - truth_kp.frame(f).row(*it)).squaredNorm();
          if (std::isfinite(d2)) {
            s2 += d2;
            ++n;
          }
        }
      accuracy["marker_rmse_m"] = n ? std::sqrt(s2 / double(n)) : NAN;
      accuracy["reprojection_error_px"] = stats.mean_error_px;
      accuracy["excluded_cameras_percent"] = stats.excluded_cameras_percent;
      accuracy["views_below_likelihood_percent"] = low_likelihood_percent;
      accuracy["missing_points_percent"] = stats.missing_percent;
      if (loads && fs::exists(gt / "joint_moments.sto")) {
        truth_moments = mbk::io::read_storage(gt / "joint_moments.sto");
        json percent;
        accuracy["joint_moment_rmse_Nm"] = mbk::pipeline::moment_errors(loads->forces, *truth_moments, percent);
        accuracy["joint_moment_rmse_percent_of_range"] = percent;
        const json subject = fs::exists(gt / "subject.json") ? json::parse(mbk::io::read_file(gt / "subject.json")) : json();
        if (subject.contains("box_mass_kg") && subject["box_mass_kg"].get<double>() > 0 && !(cfg.hand_load_kg > 0))
          accuracy["joint_moment_note"] =
              "the ground truth holds a " + mbk::pipeline::fixed(subject["box_mass_kg"].get<double>(), 1) +
              " kg box in the hands while lifting; the pipeline does not know when a box is held and models none, so the "
              "lumbar and arm moment errors while lifting include the unmodelled box";
      }
      if (loads && fs::exists(gt / "lumbar_load.json")) {
        const json tl = json::parse(mbk::io::read_file(gt / "lumbar_load.json"));
        truth_compression_kN.emplace();
        truth_compression_times.emplace();
        for (const auto& f : tl["frames"]) {
          truth_compression_times->push_back(f["time"].get<double>());
          truth_compression_kN->push_back(f["compression"].is_number() ? f["compression"].get<double>() / 1000 : NAN);
        }
        const double est = loads->lumbar->peak().load.compression, truth = tl["peak_compression_N"].get<double>();
        accuracy["peak_l5s1_compression_N"] = {{"estimate", est}, {"truth", truth}, {"error_percent", 100 * (est - truth) / truth}};
      }
      mbk::io::write_file_atomically(project / "accuracy.json", accuracy.dump(2) + "\n");
      return "marker RMSE " + mbk::pipeline::fixed(1000 * accuracy["marker_rmse_m"].get<double>(), 1) + " mm, height error " +
             mbk::pipeline::fixed(accuracy["height_error_percent"].get<double>(), 2) + " %";
    });
  }

  // Report.
  namespace P = mbk::pipeline;
  std::vector<std::pair<std::string, std::string>> sections;
  {
    std::string plots;
    const char* pairs[][2] = {{"hip_flexion_r", "hip_flexion_l"}, {"knee_angle_r", "knee_angle_l"},
                              {"elbow_flex_r", "elbow_flex_l"},   {"ankle_angle_r", "ankle_angle_l"},
                              {"lumbar_extension", "pelvis_tilt"}};
    for (const auto& pr : pairs) {
      std::vector<P::plot_series> series;
      const char* colours[] = {"#d62728", "#1f77b4"};
      for (int s = 0; s < 2; ++s) {
        const auto c = motion.column_index(pr[s]);
        if (!c) continue;
        P::plot_series ps{pr[s], {}, {}, colours[s], false};
        for (mbk::index_t r = 0; r < motion.rows(); ++r) {
          ps.x.push_back(motion.times()[std::size_t(r)]);
          ps.y.push_back(motion.values()(r, *c));
        }
        series.push_back(ps);
        if (truth_motion)
          if (const auto t = truth_motion->column_index(pr[s])) {
            P::plot_series ts{std::string(pr[s]) + " (truth)", {}, {}, colours[s], true};
            for (mbk::index_t r = 0; r < truth_motion->rows(); ++r) {
              ts.x.push_back(truth_motion->times()[std::size_t(r)]);
              ts.y.push_back(truth_motion->values()(r, *t));
            }
            series.push_back(ts);
          }
      }
      plots += P::svg_plot(std::string(pr[0]) + " / " + pr[1], "deg", series);
    }
    sections.emplace_back("Joint angles", plots);
  }
  {
    std::vector<std::vector<std::string>> rows{{"keypoint", "mean reprojection error (px)", "missing frames", "cameras excluded (mean)"}};
    for (const auto& k : stats.keypoints)
      rows.push_back({k.name, P::fixed(k.mean_error_px, 2), std::to_string(k.missing_frames), P::fixed(k.mean_cameras_excluded, 2)});
    rows.push_back({"<b>all</b>", P::fixed(stats.mean_error_px, 2), P::fixed(stats.missing_percent, 1) + " %",
                    P::fixed(stats.mean_cameras_excluded, 2) + " (" + P::fixed(stats.excluded_cameras_percent, 1) + " %)"});
    sections.emplace_back("Triangulation (the method's Table 3 form; published: 1.9-2.8 px leaning/bending, 5.4-6.1 px squatting)",
                          P::html_table(rows) + "<p class=\"note\">Cameras excluded is Pose2Sim's count: it includes the " +
                              P::fixed(low_likelihood_percent, 1) +
                              " % of views that are missing or under the likelihood threshold (occlusion), not only "
                              "those removed for their reprojection error.</p>");
  }
  {
    std::vector<std::vector<std::string>> rows{{"measurement", "value"}};
    rows.push_back({"height (m)", P::fixed(height, 3)});
    rows.push_back({"weight (kg)", P::fixed(mass, 1)});
    for (const auto& c : anthro.circumferences) rows.push_back({c.name + " circumference (m)", P::fixed(c.tape_m, 3)});
    for (const auto& l : anthro.lengths) rows.push_back({l.name + " (m)", P::fixed(l.m, 3)});
    sections.emplace_back("Anthropometry", P::html_table(rows));
  }
  if (loads)
    sections.emplace_back("Loads", P::loads_section(*loads, truth_moments ? &*truth_moments : nullptr,
                                                    truth_compression_kN ? &*truth_compression_kN : nullptr,
                                                    truth_compression_times ? &*truth_compression_times : nullptr));
  else
    sections.emplace_back("Loads", "<p class=\"note\">The kinetics stage was skipped (kinetics.enabled = false).</p>");
  if (!accuracy.is_null()) {
    std::vector<std::vector<std::string>> rows{{"joint angle", "RMSE (deg)", "mean error (deg)"}};
    for (const auto& [k, v] : accuracy["joint_angle_rmse_deg"].items())
      rows.push_back({k, P::fixed(v.get<double>(), 2), P::fixed(accuracy["joint_angle_me_deg"][k].get<double>(), 2)});
    std::string body = P::html_table(rows);
    body += "<p>Published RMSE against markers (walking, the method's Table 4): the paper 4.2-6.3 deg for hip, knee and "
            "elbow; Pose2Sim and Theia3D report errors of the same order. Height error " +
            P::fixed(accuracy["height_error_percent"].get<double>(), 2) + " %, weight error " +
            P::fixed(accuracy["weight_error_percent"].get<double>(), 2) + " %, marker RMSE " +
            P::fixed(1000 * accuracy["marker_rmse_m"].get<double>(), 1) + " mm.</p>";
    if (accuracy.contains("joint_moment_rmse_Nm")) {
      std::vector<std::vector<std::string>> mrows{{"joint moment", "RMSE (N m)", "RMSE (% of the true range)"}};
      for (const auto& [k, v] : accuracy["joint_moment_rmse_Nm"].items())
        mrows.push_back({k, P::fixed(v.get<double>(), 1), P::fixed(accuracy["joint_moment_rmse_percent_of_range"][k].is_number()
                                                                       ? accuracy["joint_moment_rmse_percent_of_range"][k].get<double>()
                                                                       : NAN,
                                                                   1)});
      body += "<h3>Joint moments against the ground truth (ground_truth/joint_moments.sto)</h3>" + P::html_table(mrows);
      if (accuracy.contains("peak_l5s1_compression_N")) {
        const auto& pk = accuracy["peak_l5s1_compression_N"];
        body += "<p>Peak L5/S1 compression " + P::fixed(pk["estimate"].get<double>(), 0) + " N, truth " +
                P::fixed(pk["truth"].get<double>(), 0) + " N (" + P::fixed(pk["error_percent"].get<double>(), 1) + " %).</p>";
      }
      if (accuracy.contains("joint_moment_note"))
        body += "<p class=\"note\">Note: " + P::html_escape(accuracy["joint_moment_note"].get<std::string>()) + ".</p>";
    }
    sections.emplace_back("Accuracy against the ground truth (the method's Table 4 form)", body);
  }
  {
    std::vector<std::vector<std::string>> rows{{"stage", "time (ms)"}};
    for (const auto& [n, s] : log.timings) rows.push_back({n, P::fixed(1000 * s, 1)});
    std::string body = P::html_table(rows);
    for (const auto& n : notes) body += "<p class=\"note\">" + P::html_escape(n) + "</p>";
    sections.emplace_back("Run log", body);
  }
  const fs::path report = project / "report.html";
  mbk::io::write_file_atomically(report, P::html_page("mbk report: " + trial, sections));
  std::string timings;
  for (const auto& [n, s] : log.timings) timings += n + "\t" + P::fixed(1000 * s, 3) + " ms\n";
  mbk::io::write_file_atomically(project / "pipeline.log", log.text + "\n" + timings);
  return {report, log.text};
}

int pipeline_command(mbk::cli::arguments args) {
  std::string project, config_path;
  bool print_config = false;
  mbk::cli::arg_parser p("pipeline [PROJECT_DIR] [--config pipeline.toml] [--print-config]",
                         "Run the reference pipeline on a Pose2Sim-style project folder (calibration/, pose/),\n"
                         "writing pose-3d/, kinematics/, anthropometry.json, report.html and pipeline.log into it.\n"
                         "Without PROJECT_DIR, a synthetic squat-lift capture is generated and analysed.");
  p.positional("PROJECT_DIR", "project folder (default: a synthetic capture in a temporary folder)", &project, false);
  p.option("config", "FILE", "configuration TOML (see --print-config)", &config_path);
  p.flag("print-config", "print the documented default configuration and exit", &print_config);
  if (!p.parse(args)) return 0;
  if (print_config) {
    std::cout << mbk::pipeline::config::documented_defaults();
    return 0;
  }
  mbk::pipeline::config cfg;
  if (!config_path.empty()) cfg = mbk::pipeline::read_config(config_path);
  if (project.empty()) {
    const fs::path dir = fs::temp_directory_path() / ("mbk-pipeline-" + std::to_string(::getpid()));
    mbk::synth::capture_options o;
    o.duration = 12;
    o.render_masks = false;
    std::cerr << "synthesising the default capture (squat-lift, seed 1) into " << dir.string() << "\n";
    (void)mbk::io::write_synthetic_trial(dir, o);
    project = dir.string();
    cfg.frame_rate = o.fps;
  }
  if (!fs::is_directory(project)) throw mbk::parse_error(project, 0, "", "no such project folder");
  const auto r = run_pipeline(project, cfg);
  std::cout << "report: " << r.report.string() << "\n";
  return 0;
}

}  // namespace

MBK_CLI_COMMAND("pipeline", "run the reference pipeline on a project folder (or on a synthetic capture)", pipeline_command);
