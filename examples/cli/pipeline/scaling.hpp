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
