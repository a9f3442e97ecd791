#pragma once
// Writes a synthetic capture (synth/capture.hpp) as a Pose2Sim-style trial folder:
//   calibration/calib.toml                  the four cameras (Pose2Sim TOML)
//   pose/camNN_json/camNN_<frame>_keypoints.json   OpenPose BODY_25B detections
//   masks/camNN/camNN_<frame>.png           binary silhouettes (255 = subject), when rendered
//   ground_truth/keypoints.trc              the 21 triangulated keypoints (Pose2Sim order)
//   ground_truth/markers.trc                every model marker (keypoints, OpenCap's 43 markers)
//   ground_truth/joint_angles.mot           the model's coordinates (OpenSim .mot)
//   ground_truth/subject.json               stature, mass, sex, task, seed and every option
//   ground_truth/anthropometry.json         height, mass and the measurements of the subject's
//                                           body: the procedural body of its stature and sex
//                                           whose girth gives its mass (the default weight
//                                           model, body_fat, with the subject's sex)
//   ground_truth/joint_moments.sto          generalised forces of the exact motion (OpenSim's
//                                           inverse-dynamics columns; synth/true_loads.hpp says
//                                           how, and which columns are exact; so does its header)
//   ground_truth/lumbar_load.json           the true L5/S1 load series (io/lumbar_report.hpp)
// 3D files are in OpenSim's frame (y up; see core/frames.hpp), metres, at the capture's rate.
// Every file is written atomically; frame numbers start at 0 (OpenPose's numbering).

#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "mbk/anthropometry/procedural_measure.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/calibration_toml.hpp"
#include "mbk/io/lumbar_report.hpp"
#include "mbk/io/openpose_writer.hpp"
#include "mbk/io/png.hpp"
#include "mbk/io/storage_file.hpp"
#include "mbk/io/text.hpp"
#include "mbk/io/trc.hpp"
#include "mbk/kinematics/motion.hpp"
#include "mbk/synth/capture.hpp"
#include "mbk/synth/true_loads.hpp"

namespace mbk::io {

/// Options as JSON (the ground truth records how it was made).
[[nodiscard]] inline nlohmann::json to_json(const synth::capture_options& o) {
  nlohmann::json j;
  j["task"] = std::string(synth::task_name(o.activity));
  j["seed"] = o.seed;
  j["fps"] = o.fps;
  j["duration_s"] = o.duration;
  j["subject"] = {{"stature_m", o.subject.stature}, {"mass_kg", o.subject.mass}, {"sex", o.subject.sex}};
  const auto& d = o.detection;
  j["detection"] = {{"noise_px", d.noise_px},         {"occlusion", d.occlusion},
                    {"outliers", d.outliers},         {"swaps", d.swaps},
                    {"missed_frames", d.missed_frames}, {"outlier_radius_px", d.outlier_radius_px}};
  j["masks"] = o.render_masks;
  j["box_mass_kg"] = synth::task_box(o.activity).used ? o.box_mass : 0.0;
  return j;
}

/// The 21 triangulated keypoints (Pose2Sim's order) of a capture, OpenSim frame.
[[nodiscard]] inline MarkerTrajectory triangulated_ground_truth(const synth::capture& cap, const skeleton& skel = body_25b) {
  const auto names = skel.triangulated_names();
  MarkerTrajectory t(names, cap.keypoints3d.frames(), cap.keypoints3d.rate_hz());
  for (std::size_t k = 0; k < names.size(); ++k) {
    const index_t src = *cap.keypoints3d.marker_index(names[k]);
    for (index_t f = 0; f < t.frames(); ++f) t.frame(f).row(index_t(k)) = cap.keypoints3d.frame(f).row(src);
  }
  return t;
}

/// Measurements as JSON: height, weight, volume, every circumference (tape) and length.
[[nodiscard]] inline nlohmann::json to_json(const anthropometry::measurements& m) {
  nlohmann::json j;
  j["height_m"] = m.height_m;
  j["weight_kg"] = m.weight.weight_kg;
  j["volume_m3"] = m.volume_m3;
  for (const auto& c : m.circumferences) j["measurements_m"][c.name] = c.tape_m;
  for (const auto& l : m.lengths) j["measurements_m"][l.name] = l.m;
  for (const auto& s : m.segments) j["segment_mass_kg"][s.name] = s.mass_kg;
  return j;
}

/// The ground-truth anthropometry of a synthetic subject (see the file comment).
[[nodiscard]] inline nlohmann::json subject_anthropometry(const synth::subject_options& s) {
  const anthropometry::procedural_measurer pm;
  const body::procedural_shape shape = synth::subject_shape(s, pm);
  nlohmann::json j = to_json(pm.measure_shape(shape));
  j["height_m"] = s.stature;
  j["mass_kg"] = s.mass;
  j["girth"] = shape.girth;
  j["sex"] = s.sex;
  return j;
}

/// ground_truth/joint_moments.sto and lumbar_load.json of a capture made with `o`.
inline void write_true_loads(const std::filesystem::path& dir, const synth::capture_options& o) {
  synth::true_loads_options lo;
  lo.box_mass = o.box_mass;
  const auto t = synth::compute_true_loads(o.activity, o.subject, o.fps, o.duration, lo);
  std::string box_kg;
  append_double(box_kg, o.box_mass);
  storage_header h;
  h.name = "Inverse Dynamics";
  h.notes = {
      "mbk synth ground truth: inverse dynamics of the exact synthetic motion on the true subject's built-in model",
      "with de Leva (1996) segment parameters; derivatives by central differences of the motion re-animated at " +
          std::to_string(static_cast<int>(std::lround(t.fine_rate_hz))) + " Hz: joint angles exact, pelvis translations",
      "low-passed at 20 Hz first (the feet-on-floor placement has kinks where the lowest foot point changes).",
      "Ground reaction: estimated from the whole-body momentum, shared between the feet by contact and the centre of",
      "pressure (the pipeline's rule). Box: " +
          (t.box_held.empty() ? std::string("none.")
                              : box_kg + " kg in the hands while they hold it (" +
                                    std::to_string(t.box_held.size()) + " intervals)."),
      "Exact columns (independent of the ground-reaction split in the pelvis-rooted tree): lumbar_*, neck_*, arm_*,",
      "elbow_flex_*, pro_sup_*, wrist_*. Depending on the split rule: hip_*, knee_angle_*, ankle_angle_*, subtalar_*,",
      "pelvis_* (the box's weight, not in the estimate, stays in the pelvis residual forces)."};
  write_storage(dir / "joint_moments.sto", t.moments, h);
  const auto rep = lumbar_report_json(*t.lumbar, {"builtin (true subject)", "estimated", "ground_truth/joint_angles.mot", "torso"});
  write_file_atomically(dir / "lumbar_load.json", rep.dump(2) + "\n");
}

/// Simulates the capture of `o` and writes it under `dir` (created). Returns the capture.
inline synth::capture write_synthetic_trial(const std::filesystem::path& dir, const synth::capture_options& o) {
  namespace fs = std::filesystem;
  fs::create_directories(dir / "calibration");
  fs::create_directories(dir / "ground_truth");
  const CameraSet rig = synth::method_camera_rig(o.rig);
  if (o.render_masks)
    for (const auto& cam : rig) fs::create_directories(dir / "masks" / cam.name());
  const auto cap = synth::simulate_capture(o, [&](index_t c, index_t f, const gray_image& mask) {
    const std::string& name = rig[std::size_t(c)].name();
    char num[24];
    std::snprintf(num, sizeof num, "%012lld", static_cast<long long>(f));
    write_png(dir / "masks" / name / (name + "_" + num + ".png"), mask);
  });
  write_calibration_toml(dir / "calibration" / "calib.toml", cap.cameras);
  write_openpose_trial(dir / "pose", cap.detections);

  write_trc(dir / "ground_truth" / "keypoints.trc", triangulated_ground_truth(cap));
  const auto& m = cap.motion.model;
  std::vector<std::string> marker_names;
  for (const auto& mk : m.markers()) marker_names.push_back(mk.name);
  MarkerTrajectory all(marker_names, cap.motion.q.rows(), o.fps);
  for (index_t f = 0; f < all.frames(); ++f)
    for (index_t k = 0; k < all.markers(); ++k) all.frame(f).row(k) = cap.motion.marker(f, k).transpose();
  write_trc(dir / "ground_truth" / "markers.trc", all);
  write_storage(dir / "ground_truth" / "joint_angles.mot", kinematics::motion_to_storage(m, cap.motion.times, cap.motion.q));

  nlohmann::json subject = to_json(o);
  subject["height_m"] = o.subject.stature;
  subject["mass_kg"] = o.subject.mass;
  subject["model"] = m.name();
  subject["frames"] = cap.motion.q.rows();
  write_file_atomically(dir / "ground_truth" / "subject.json", subject.dump(2) + "\n");
  write_file_atomically(dir / "ground_truth" / "anthropometry.json", subject_anthropometry(o.subject).dump(2) + "\n");
  write_true_loads(dir / "ground_truth", o);
  return cap;
}

}  // namespace mbk::io
