#pragma once
// From a triangulated capture to a bundle-adjustment problem (as anipose refines a calibration
// from the triangulated keypoints of a recording): one point per triangulated (frame, keypoint)
// and one observation per camera that detected that keypoint with enough confidence.
//
// Which views become observations is a choice: every confident view (the default; the robust loss
// of the bundle adjustment down-weights the views a camera's error makes wrong), or only the views
// the robust triangulation kept (`kept_views_only`: the cameras it excluded for a large
// reprojection error are left out before the refinement).

#include <cstdint>
#include <span>
#include <vector>

#include "mbk/calibration/bundle_adjustment_problem.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/triangulation/triangulate_trial.hpp"

namespace mbk::calibration {

struct capture_observation_options {
  double min_confidence = 0.3;   ///< views with a lower detection confidence are not observations
  bool kept_views_only = false;  ///< only the cameras the robust triangulation used for the point
};

struct capture_problem {
  /// Row frame * markers + marker: the triangulated point, NaN where the triangulation failed.
  RowsX3<double> points;
  std::vector<observation> observations;
};

/// Builds the problem from the 2D keypoints and their triangulation (triangulate_trial or
/// triangulate_skeleton with the same keypoints; columns[m] is the keypoint column of marker m).
template <RealScalar T>
[[nodiscard]] capture_problem capture_observations(const basic_keypoints2d<T>& keypoints, std::span<const index_t> columns,
                                                   const trial_triangulation<T>& triangulated,
                                                   const capture_observation_options& opt = {}) {
  const index_t frames = keypoints.frames(), markers = static_cast<index_t>(columns.size());
  MBK_EXPECTS(triangulated.markers.frames() == frames && triangulated.markers.markers() == markers, "triangulation",
              triangulated.markers.frames(), "expected the triangulation of these keypoints (same frames and markers)");
  MBK_EXPECTS(keypoints.cameras() <= 64, "cameras", keypoints.cameras(), "expected at most 64 cameras");
  capture_problem p;
  p.points.setConstant(frames * markers, 3, missing<double>());
  for (index_t f = 0; f < frames; ++f)
    for (index_t m = 0; m < markers; ++m) {
      const triangulated_point<T>& tp = triangulated.point(f, m);
      if (!tp.ok()) continue;
      const index_t i = f * markers + m;
      p.points.row(i) = tp.position.template cast<double>().transpose();
      for (index_t c = 0; c < keypoints.cameras(); ++c) {
        if (opt.kept_views_only && !((tp.cameras_used >> static_cast<unsigned>(c)) & std::uint64_t{1})) continue;
        const auto q = keypoints.at(c, f, columns[static_cast<std::size_t>(m)]);
        if (!q.allFinite() || !(static_cast<double>(q.z()) >= opt.min_confidence)) continue;
        p.observations.push_back({c, i, Vec2<double>(static_cast<double>(q.x()), static_cast<double>(q.y())), 1.0});
      }
    }
  return p;
}

}  // namespace mbk::calibration
