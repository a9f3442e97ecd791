#pragma once
// The pipeline's scaling step: a video capture has no separate static trial, so the "static"
// pose is the set of frames where the subject stands most upright (the largest head-to-floor
// distances), and the built-in model is scaled segment by segment to the keypoint positions
// (component-wise medians) over those frames (kinematics::builtin_scaling_plan, OpenSim ScaleTool semantics).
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

/// Component-wise median (metres) of each marker's positions over the given frames, NaN rows for
/// markers never present: robust to the triangulation's occasional wild points, which a mean
/// over the static frames would carry into the segment lengths.
[[nodiscard]] inline RowsX3<double> median_over_frames(const MarkerTrajectory& t, const std::vector<index_t>& frames) {
  const double unit = kinematics::metres_per_unit(t.units());
  RowsX3<double> out(t.markers(), 3);
  std::vector<double> v;
  for (index_t i = 0; i < t.markers(); ++i)
    for (int a = 0; a < 3; ++a) {
      v.clear();
      for (index_t f : frames)
        if (t.frame(f).row(i).allFinite()) v.push_back(t.frame(f)(i, a) * unit);
      if (v.empty()) {
        out(i, a) = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      std::sort(v.begin(), v.end());
      const std::size_t n = v.size();
      out(i, a) = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    }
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
                                                   median_over_frames(t, frames));
  auto m = kinematics::scale_model(generic, factors);
  return {std::move(m), std::move(factors), std::move(frames)};
}

}  // namespace mbk::pipeline
