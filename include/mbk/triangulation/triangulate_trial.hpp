#pragma once
// Robust triangulation of a whole trial: every frame and every selected keypoint of a
// Keypoints2D (cameras x frames x keypoints), camera c of the keypoints being camera c of the
// triangulator. The result is a MarkerTrajectory in the calibration's world frame (no axis
// swap, no gap filling: those are separate steps) plus the per-point record the statistics and
// the report are computed from.

#include <concepts>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/skeleton.hpp"
#include "mbk/triangulation/observation.hpp"
#include "mbk/triangulation/robust_triangulation.hpp"

namespace mbk {

template <RealScalar T = double>
struct trial_triangulation {
  basic_marker_trajectory<T> markers;        ///< frames x markers, NaN where missing
  std::vector<triangulated_point<T>> points;  ///< frames x markers, row-major
  index_t cameras = 0;

  [[nodiscard]] const triangulated_point<T>& point(index_t frame, index_t marker) const {
    return points[static_cast<std::size_t>(frame * markers.markers() + marker)];
  }
};

/// Indices into keypoints.keypoint_names() of the skeleton's triangulated keypoints, in its
/// triangulation order (Pose2Sim's TRC order). Throws mbk::invalid_argument naming a keypoint of
/// the skeleton that the keypoints do not have.
template <RealScalar T>
[[nodiscard]] std::vector<index_t> triangulation_columns(const basic_keypoints2d<T>& keypoints, const skeleton& sk) {
  std::vector<index_t> out;
  for (const std::string& name : sk.triangulated_names()) {
    const auto k = keypoints.keypoint_index(name);
    if (!k) throw_invalid_argument("keypoint", name, "is in skeleton " + std::string(sk.name) + " but not in the keypoints");
    out.push_back(*k);
  }
  return out;
}

/// Called after each frame with (frames done, frames total); the default does nothing.
struct no_progress {
  void operator()(index_t, index_t) const noexcept {}
};

/// Triangulates keypoint columns `columns` (indices into the keypoint axis) of every frame.
/// marker_names[i] names column i in the output; rate_hz is the trajectory's sampling rate.
template <CameraModel Camera, class Solver, RealScalar T, class OnFrame = no_progress>
  requires std::same_as<typename Camera::scalar_type, T>
[[nodiscard]] trial_triangulation<T> triangulate_trial(const basic_keypoints2d<T>& keypoints,
                                                       const robust_triangulator<Camera, Solver>& triangulator,
                                                       std::span<const index_t> columns,
                                                       std::vector<std::string> marker_names, double rate_hz,
                                                       OnFrame&& on_frame = {}) {
  MBK_EXPECTS(keypoints.cameras() == triangulator.cameras(), "keypoint cameras", keypoints.cameras(),
              "expected as many cameras as the calibration has (" + std::to_string(triangulator.cameras()) + ")");
  MBK_EXPECTS(marker_names.size() == columns.size(), "marker names", marker_names.size(),
              "expected one name per keypoint column");
  for (index_t k : columns)
    MBK_EXPECTS(k >= 0 && k < keypoints.keypoints(), "keypoint column", k, "expected an index into the keypoints");

  const index_t frames = keypoints.frames();
  const auto markers = static_cast<index_t>(columns.size());
  trial_triangulation<T> out{basic_marker_trajectory<T>(std::move(marker_names), frames, rate_hz), {},
                             triangulator.cameras()};
  out.points.resize(static_cast<std::size_t>(frames * markers));

  auto ws = triangulator.make_workspace();
  std::vector<observation2d<T>> views(static_cast<std::size_t>(keypoints.cameras()));
  for (index_t f = 0; f < frames; ++f) {
    for (index_t m = 0; m < markers; ++m) {
      for (index_t c = 0; c < keypoints.cameras(); ++c) {
        const auto o = keypoints.at(c, f, columns[static_cast<std::size_t>(m)]);
        views[static_cast<std::size_t>(c)] = {o[0], o[1], o[2]};
      }
      auto p = triangulator.triangulate(views, ws);
      out.markers.at(f, m) = p.position.template cast<T>();
      out.points[static_cast<std::size_t>(f * markers + m)] = p;
    }
    on_frame(f + 1, frames);
  }
  return out;
}

}  // namespace mbk
