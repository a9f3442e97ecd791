#pragma once
// Per-frame IK weights of the triangulated keypoints (issue 11): how far each frame's 3D
// keypoint can be trusted, from the detections it was triangulated from.
//
// A keypoint the cameras barely see (a knee behind a carried box: confidences 0.05-0.4 in every
// view where a visible knee has 0.8-0.9) is still triangulated from its least bad views, tens of
// millimetres off, and filled or filtered from its neighbours in time. With the constant weights
// of OpenSim's IK it pulls its joint angles as hard as a well-seen keypoint does; weighted by its
// detections' confidence it gives way to the kinematic chain through its neighbours (the knee's
// angle follows from the well-seen hip and ankle and the scaled segment lengths).
//
// The weight of keypoint k in frame f is the mean confidence of the views the robust
// triangulation kept for it; a sample the triangulation could not make or the spike rejection
// removed (later filled, or left missing) gets `floor`, as does any weight below it. Measured on
// the accuracy study's captures (docs/accuracy_diagnostics.md, fifth pass): the square of the
// confidence did no better than the confidence; a floor of 0.2 left the lift's knees at 4.3 deg
// (0.05: 3.3), 0.01 cost the lean's knees 0.4 deg.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/triangulation/triangulate_trial.hpp"

namespace mbk::pipeline {

/// frames x markers of `markers` (the trajectory after the spike rejection, before filling; its
/// keypoints are the first `columns.size()` markers of `tri`, their 2D indices `columns`).
[[nodiscard]] inline MatXRowMajor<double> keypoint_confidence_weights(const trial_triangulation<double>& tri,
                                                                      const MarkerTrajectory& markers, const Keypoints2D& kp,
                                                                      const std::vector<index_t>& columns, double floor) {
  MBK_EXPECTS(floor > 0 && floor <= 1, "floor", floor, "expected 0 < floor <= 1");
  MBK_EXPECTS(markers.frames() == tri.markers.frames() && markers.markers() == tri.markers.markers() &&
                  static_cast<index_t>(columns.size()) == markers.markers(),
              "keypoint weights", markers.markers(), "expected the triangulation's frames and keypoints");
  MatXRowMajor<double> w = MatXRowMajor<double>::Constant(markers.frames(), markers.markers(), floor);
  for (index_t f = 0; f < markers.frames(); ++f)
    for (index_t k = 0; k < markers.markers(); ++k) {
      const auto& p = tri.point(f, k);
      if (!p.ok() || !markers.frame(f).row(k).allFinite() || f >= kp.frames()) continue;
      double sum = 0;
      int n = 0;
      for (index_t c = 0; c < kp.cameras() && c < 64; ++c)
        if ((p.cameras_used >> c) & 1u) {
          sum += kp.at(c, f, columns[static_cast<std::size_t>(k)]).z();
          ++n;
        }
      if (n > 0) w(f, k) = std::clamp(sum / n, floor, 1.0);
    }
  return w;
}

}  // namespace mbk::pipeline
