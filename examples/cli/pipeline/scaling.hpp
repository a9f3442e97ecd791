#pragma once
// The pipeline's scaling step: a video capture has no separate static trial, so the "static"
// pose is the set of frames where the subject stands most upright (the largest head-to-floor
// distances), and the built-in model is scaled segment by segment to the keypoint distances
// (per pair, the median over those frames: kinematics::median_distances_over_frames) with
// kinematics::builtin_scaling_plan (OpenSim ScaleTool semantics).
//
// Why per-segment scaling and not only the stature: the generic model's proportions are a
// population mean, and a subject's differ (sex alone moves the hip width and the shoulders by
// centimetres). With unscaled segments IK absorbs the length mismatch through the joints it can
// least observe: the pelvis tilt (two hip keypoints only, on the tilt axis) and the lumbar
// joint trade off, and on synthetic captures of a male subject tracked with the sex-averaged
// model the hip flexion and lumbar errors were 4-10 deg from the mismatch alone, 0.2-0.5 deg
// once scaled (docs/accuracy.md).

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/median.hpp"
#include "mbk/kinematics/inverse_kinematics.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/scaling.hpp"

namespace mbk::pipeline {

/// Per frame, head top minus the lowest foot keypoint along y (the stature when upright); NaN
/// where the head or every foot keypoint is missing.
[[nodiscard]] inline std::vector<double> head_to_floor(const MarkerTrajectory& t) {
  std::vector<double> out(static_cast<std::size_t>(t.frames()), std::numeric_limits<double>::quiet_NaN());
  const auto head = t.marker_index("Head");
  if (!head) return out;
  std::vector<index_t> feet;
  for (auto n : {"RHeel", "LHeel", "RBigToe", "LBigToe", "RSmallToe", "LSmallToe"})
    if (const auto k = t.marker_index(n)) feet.push_back(*k);
  for (index_t f = 0; f < t.frames(); ++f) {
    double low = std::numeric_limits<double>::infinity();
    for (index_t k : feet)
      if (std::isfinite(t.frame(f)(k, 1))) low = std::min(low, t.frame(f)(k, 1));
    const double top = t.frame(f)(*head, 1);
    if (std::isfinite(top) && std::isfinite(low)) out[static_cast<std::size_t>(f)] = top - low;
  }
  return out;
}

/// The `fraction` of frames (at least one) with the largest head-to-floor distance, in
/// increasing frame order; empty when no frame has it.
[[nodiscard]] inline std::vector<index_t> upright_frames(const MarkerTrajectory& t, double fraction) {
  const auto h = head_to_floor(t);
  std::vector<std::pair<double, index_t>> ranked;
  for (std::size_t f = 0; f < h.size(); ++f)
    if (std::isfinite(h[f])) ranked.emplace_back(h[f], static_cast<index_t>(f));
  if (ranked.empty()) return {};
  const auto n = std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(fraction * double(ranked.size()))), 1, ranked.size());
  std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(n), ranked.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<index_t> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(ranked[i].second);
  std::sort(out.begin(), out.end());
  return out;
}

struct scaled_model {
  kinematics::model model;
  std::vector<Vector3d> factors;  ///< per body
  std::vector<index_t> static_frames;
};

/// The built-in model at `options`, scaled to the upright frames of `t` (see the file comment).
/// Throws invalid_argument when a measurement's keypoints are missing from every upright frame.
[[nodiscard]] inline scaled_model scale_builtin_to_upright_frames(const MarkerTrajectory& t,
                                                                  const kinematics::builtin_model_options& options,
                                                                  double fraction) {
  auto generic = kinematics::builtin_full_body_model(options);
  auto frames = upright_frames(t, fraction);
  MBK_EXPECTS(!frames.empty(), "scaling", "static frames", "expected frames with the head and a foot keypoint");
  auto factors = kinematics::compute_scale_factors(generic, kinematics::builtin_scaling_plan(), t.marker_names(),
                                                   kinematics::median_distances_over_frames{t, frames});
  auto m = kinematics::scale_model(generic, factors);
  return {std::move(m), std::move(factors), std::move(frames)};
}

/// OpenSim's marker placement (MarkerPlacer) for a trial in which the subject moves: the model
/// markers named in `movable` (e.g. an augmenter's) go where the trial puts them in `frames`.
/// Per frame the pose is IK on `pose_tasks` (the keypoints, which the scaling fitted the
/// segments to), each movable marker's observation is expressed in its body's frame there, and
/// its new location is the component-wise median of those body-frame locations over the frames:
/// a marker rigid to its body keeps its body-frame location whatever the pose, so this works on
/// a walk, where the median of world positions mixes instants (see the scaling above).
/// Markers never observed keep their place.
[[nodiscard]] inline kinematics::model place_markers_over_frames(const kinematics::model& m, const MarkerTrajectory& t,
                                                                 const std::vector<index_t>& frames,
                                                                 const std::vector<std::string>& movable,
                                                                 const kinematics::ik_task_set& pose_tasks) {
  const kinematics::ik_solver solver(m, pose_tasks, t.marker_names());
  kinematics::ik_workspace w(solver);
  const double unit = kinematics::metres_per_unit(t.units());
  std::vector<std::vector<Vector3d>> local(movable.size());
  std::vector<index_t> column(movable.size()), body(movable.size());
  for (std::size_t i = 0; i < movable.size(); ++i) {
    const auto c = t.marker_index(movable[i]);
    const auto k = m.find_marker(movable[i]);
    MBK_EXPECTS(c && k, "marker placement", movable[i], "expected a marker of both the model and the trial");
    column[i] = *c;
    body[i] = m.markers()[static_cast<std::size_t>(*k)].body;
  }
  RowsX3<double> obs;
  for (index_t f : frames) {
    obs = t.frame(f) * unit;
    const auto rep = kinematics::solve_frame(solver, w, obs);
    if (rep.status == kinematics::ik_status::no_markers || rep.status == kinematics::ik_status::failed) continue;
    kinematics::forward_kinematics(m, w.kin, w.q);
    for (std::size_t i = 0; i < movable.size(); ++i)
      if (obs.row(column[i]).allFinite())
        local[i].push_back(w.kin.body_pose[static_cast<std::size_t>(body[i])].inverse() * Vector3d(obs.row(column[i]).transpose()));
  }
  std::vector<kinematics::marker> markers = m.markers();
  for (std::size_t i = 0; i < movable.size(); ++i) {
    if (local[i].empty()) continue;
    Vector3d med;
    for (int a = 0; a < 3; ++a) {
      std::vector<double> v;
      for (const auto& x : local[i]) v.push_back(x[a]);
      med[a] = median_in_place(v);
    }
    markers[static_cast<std::size_t>(*m.find_marker(movable[i]))].location = med;
  }
  return m.with_markers(std::move(markers));
}

/// Head keypoint above the lowest foot keypoint of a model in its default (standing) pose, m.
[[nodiscard]] inline double standing_head_height(const kinematics::model& m) {
  kinematics::kinematics_workspace<double> ws(m);
  kinematics::forward_kinematics(m, ws, m.default_coordinates());
  const auto height_of = [&](const char* name) {
    const auto k = m.find_marker(name);
    MBK_EXPECTS(k.has_value(), "model marker", name, "expected the built-in model's BODY_25B markers");
    const auto& mk = m.markers()[static_cast<std::size_t>(*k)];
    return kinematics::station_position(ws, mk.body, mk.location).y();
  };
  double low = std::numeric_limits<double>::infinity();
  for (auto n : {"RHeel", "LHeel", "RBigToe", "LBigToe", "RSmallToe", "LSmallToe"}) low = std::min(low, height_of(n));
  return height_of("Head") - low;
}

/// The stature the scaled segments imply: the generic model's stature plus how much taller the
/// scaled model stands (head keypoint over the lowest foot keypoint, default pose). Unlike the
/// head-to-floor distance of the keypoints it does not need a standing frame: the scaling pairs
/// span single segments, whose lengths do not change with the pose (a walk has no frame where
/// the subject stands still; its head-to-floor distance peaks at toe-off, 3-5 cm above the
/// stature, and a squat-lift's upright instants are too brief for the filtered keypoints to
/// reach the full stature).
[[nodiscard]] inline double implied_stature(const scaled_model& s, double generic_stature, double sex) {
  const auto generic = kinematics::builtin_full_body_model({generic_stature, sex});
  return generic_stature + standing_head_height(s.model) - standing_head_height(generic);
}

}  // namespace mbk::pipeline
