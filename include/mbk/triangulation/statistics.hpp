#pragma once
// Statistics of a trial's triangulation, per keypoint and overall: the quantities of the method's
// Table 3 (excluded cameras, reprojection error, missing points) with Pose2Sim's definitions, so
// that its log figures can be compared directly:
//  - a keypoint's mean error is the mean over the frames where it was triangulated;
//  - the overall mean error is the mean over frames of each frame's mean over its triangulated
//    keypoints (Pose2Sim's error['mean'].mean()), which weights frames equally;
//  - cameras excluded counts, per point, the cameras not in the kept set (views under the
//    likelihood threshold included; all cameras for a point that was never attempted), averaged
//    like the error but over all points, since every point has a count;
//  - a camera's exclusion percentage is the share of all points (frames x keypoints) whose kept
//    set does not contain it.
// Standard deviations use the n - 1 denominator and are NaN below two samples.

#include <cmath>
#include <string>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/scalar.hpp"
#include "mbk/triangulation/triangulate_trial.hpp"

namespace mbk {

struct keypoint_triangulation_statistics {
  std::string name;
  index_t points = 0;   ///< frames
  index_t missing_frames = 0;  ///< frames where the keypoint could not be triangulated
  double mean_error_px = missing<double>();
  double std_error_px = missing<double>();
  double mean_cameras_excluded = missing<double>();
};

struct camera_exclusion_statistics {
  std::string name;
  double excluded_percent = 0.0;  ///< share of all points whose kept set lacks this camera
};

struct triangulation_statistics {
  index_t frames = 0;
  index_t markers = 0;
  index_t cameras = 0;
  index_t points = 0;          ///< frames x markers
  index_t missing_points = 0;  ///< points not triangulated (before any gap filling)
  double missing_percent = 0.0;
  double mean_error_px = missing<double>();  ///< mean over frames of per-frame means
  double std_error_px = missing<double>();   ///< over all triangulated points
  double mean_cameras_excluded = missing<double>();
  double excluded_cameras_percent = missing<double>();  ///< mean_cameras_excluded / cameras
  std::vector<keypoint_triangulation_statistics> keypoints;
  std::vector<camera_exclusion_statistics> camera_exclusion;
};

namespace detail {
/// Running mean and variance (Welford), for numerically sound standard deviations.
struct running_moments {
  index_t n = 0;
  double mean = 0.0, m2 = 0.0;
  void add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / static_cast<double>(n);
    m2 += d * (x - mean);
  }
  [[nodiscard]] double mean_or_nan() const { return n > 0 ? mean : missing<double>(); }
  [[nodiscard]] double sample_std() const { return n > 1 ? std::sqrt(m2 / static_cast<double>(n - 1)) : missing<double>(); }
};
}  // namespace detail

template <RealScalar T>
[[nodiscard]] triangulation_statistics compute_statistics(const trial_triangulation<T>& trial,
                                                          const std::vector<std::string>& camera_names) {
  MBK_EXPECTS(static_cast<index_t>(camera_names.size()) == trial.cameras, "camera names", camera_names.size(),
              "expected one name per camera");
  triangulation_statistics s;
  s.frames = trial.markers.frames();
  s.markers = trial.markers.markers();
  s.cameras = trial.cameras;
  s.points = s.frames * s.markers;

  std::vector<detail::running_moments> kp_error(static_cast<std::size_t>(s.markers));
  std::vector<detail::running_moments> kp_excluded(static_cast<std::size_t>(s.markers));
  std::vector<index_t> kp_missing(static_cast<std::size_t>(s.markers), 0);
  std::vector<index_t> cam_excluded(static_cast<std::size_t>(s.cameras), 0);
  detail::running_moments all_error, frame_error_means, frame_excluded_means;

  for (index_t f = 0; f < s.frames; ++f) {
    detail::running_moments frame_error, frame_excluded;
    for (index_t m = 0; m < s.markers; ++m) {
      const auto& p = trial.point(f, m);
      const auto mi = static_cast<std::size_t>(m);
      kp_excluded[mi].add(p.cameras_excluded);
      frame_excluded.add(p.cameras_excluded);
      for (index_t c = 0; c < s.cameras; ++c)
        if (!((p.cameras_used >> c) & 1u)) ++cam_excluded[static_cast<std::size_t>(c)];
      if (!p.ok()) {
        ++kp_missing[mi];
        continue;
      }
      const double e = static_cast<double>(p.reprojection_error);
      kp_error[mi].add(e);
      frame_error.add(e);
      all_error.add(e);
    }
    if (frame_error.n > 0) frame_error_means.add(frame_error.mean);
    if (frame_excluded.n > 0) frame_excluded_means.add(frame_excluded.mean);
  }

  for (index_t m = 0; m < s.markers; ++m) {
    const auto mi = static_cast<std::size_t>(m);
    keypoint_triangulation_statistics k;
    k.name = trial.markers.marker_names()[mi];
    k.points = s.frames;
    k.missing_frames = kp_missing[mi];
    k.mean_error_px = kp_error[mi].mean_or_nan();
    k.std_error_px = kp_error[mi].sample_std();
    k.mean_cameras_excluded = kp_excluded[mi].mean_or_nan();
    s.missing_points += k.missing_frames;
    s.keypoints.push_back(std::move(k));
  }
  s.missing_percent = s.points > 0 ? 100.0 * static_cast<double>(s.missing_points) / static_cast<double>(s.points) : 0.0;
  s.mean_error_px = frame_error_means.mean_or_nan();
  s.std_error_px = all_error.sample_std();
  s.mean_cameras_excluded = frame_excluded_means.mean_or_nan();
  s.excluded_cameras_percent = s.cameras > 0 ? 100.0 * s.mean_cameras_excluded / static_cast<double>(s.cameras)
                                             : missing<double>();
  for (index_t c = 0; c < s.cameras; ++c)
    s.camera_exclusion.push_back({camera_names[static_cast<std::size_t>(c)],
                                  s.points > 0 ? 100.0 * static_cast<double>(cam_excluded[static_cast<std::size_t>(c)]) /
                                                     static_cast<double>(s.points)
                                               : 0.0});
  return s;
}

}  // namespace mbk
