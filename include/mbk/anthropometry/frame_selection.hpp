#pragma once
// Choice of the frame of a trajectory on which to measure the body (method.md section 7): the
// most upright, open pose. Per frame and side, with the markers' 3D positions:
//   hip angle deviation   = pi - angle(hip -> shoulder, hip -> knee)    (0 when trunk and thigh
//                                                                        are in line)
//   knee angle deviation  = pi - angle(knee -> hip, knee -> ankle)      (0 for a straight leg)
// and the score is their sum over both sides: the "smallest leg-segment and trunk-segment angles"
// of the method, read as the smallest departures from a straight stance (the raw hip angle is
// ~180 deg standing and ~90 deg sitting, so its smallest value would pick a sitting frame).
// A T-pose is preferred among straight stances: when elbows are present, each arm adds
// arm_weight x cos^2(abduction), abduction = angle(shoulder -> hip, shoulder -> elbow), which is
// 0 at 90 deg (T-pose) and arm_weight with the arms along the trunk. Frames missing any of the
// required markers are skipped.

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/result.hpp"

namespace mbk::anthropometry {

/// Indices of the markers the score needs (elbows optional: -1).
struct stance_markers {
  index_t hip_r = -1, hip_l = -1, knee_r = -1, knee_l = -1, ankle_r = -1, ankle_l = -1;
  index_t shoulder_r = -1, shoulder_l = -1, elbow_r = -1, elbow_l = -1;

  /// The markers by their Pose2Sim / OpenPose names (RHip, LHip, RKnee, LKnee, RAnkle, LAnkle,
  /// RShoulder, LShoulder, RElbow, LElbow), as every skeleton of mbk names them. nullopt when a
  /// required one is absent.
  [[nodiscard]] static std::optional<stance_markers> find(const std::vector<std::string>& names) {
    auto idx = [&](std::string_view n) -> index_t {
      for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == n) return static_cast<index_t>(i);
      return -1;
    };
    stance_markers m{idx("RHip"),      idx("LHip"),      idx("RKnee"),  idx("LKnee"),  idx("RAnkle"),
                     idx("LAnkle"),    idx("RShoulder"), idx("LShoulder"), idx("RElbow"), idx("LElbow")};
    for (index_t i : {m.hip_r, m.hip_l, m.knee_r, m.knee_l, m.ankle_r, m.ankle_l, m.shoulder_r, m.shoulder_l})
      if (i < 0) return std::nullopt;
    return m;
  }
};

struct frame_selection_options {
  double arm_weight = 0.25;  ///< radians of leg/trunk deviation one arm's T-pose preference is worth
};

/// Score of one frame (radians, NaN when a required marker is missing).
struct stance_score {
  double hip_r = std::numeric_limits<double>::quiet_NaN(), hip_l = hip_r;    ///< pi - hip angle
  double knee_r = hip_r, knee_l = hip_r;                                     ///< pi - knee angle
  double arms = 0;                                                           ///< T-pose preference term
  [[nodiscard]] double total() const noexcept { return hip_r + hip_l + knee_r + knee_l + arms; }
};

enum class frame_status { ok, no_markers, no_complete_frame };

struct frame_choice {
  index_t frame = -1;  ///< 0-based row of the trajectory
  stance_score score;
  std::vector<double> totals;  ///< score of every frame (NaN when incomplete)
};

namespace detail {
/// Angle at b between b -> a and b -> c, NaN when a point is missing or coincides with b.
[[nodiscard]] inline double angle_at(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d u = a - b, v = c - b;
  const double nu = u.norm(), nv = v.norm();
  if (!(nu > 0 && nv > 0)) return std::numeric_limits<double>::quiet_NaN();
  return std::atan2(u.cross(v).norm(), u.dot(v));
}
}  // namespace detail

/// The stance score of frame f.
[[nodiscard]] inline stance_score score_frame(const MarkerTrajectory& t, index_t f, const stance_markers& m,
                                              const frame_selection_options& opt = {}) {
  const double pi = std::numbers::pi;
  auto p = [&](index_t i) -> Vector3d { return t.at(f, i); };
  stance_score s;
  s.hip_r = pi - detail::angle_at(p(m.shoulder_r), p(m.hip_r), p(m.knee_r));
  s.hip_l = pi - detail::angle_at(p(m.shoulder_l), p(m.hip_l), p(m.knee_l));
  s.knee_r = pi - detail::angle_at(p(m.hip_r), p(m.knee_r), p(m.ankle_r));
  s.knee_l = pi - detail::angle_at(p(m.hip_l), p(m.knee_l), p(m.ankle_l));
  const std::pair<index_t, std::pair<index_t, index_t>> arms[] = {{m.shoulder_r, {m.hip_r, m.elbow_r}},
                                                                  {m.shoulder_l, {m.hip_l, m.elbow_l}}};
  for (const auto& [shoulder, other] : arms) {
    if (other.second < 0) continue;
    const double abduction = detail::angle_at(p(other.first), p(shoulder), p(other.second));
    if (std::isnan(abduction)) continue;  // a missing elbow only loses the preference
    s.arms += opt.arm_weight * std::cos(abduction) * std::cos(abduction);
  }
  return s;
}

/// The frame with the smallest stance score. Status no_markers when the trajectory lacks a
/// required marker, no_complete_frame when no frame has all of them.
[[nodiscard]] inline result<frame_choice, frame_status> select_anthropometry_frame(const MarkerTrajectory& t,
                                                                                 const frame_selection_options& opt = {}) {
  const auto markers = stance_markers::find(t.marker_names());
  if (!markers) return {{}, frame_status::no_markers};
  frame_choice c;
  c.totals.resize(static_cast<std::size_t>(t.frames()), std::numeric_limits<double>::quiet_NaN());
  double best = std::numeric_limits<double>::infinity();
  for (index_t f = 0; f < t.frames(); ++f) {
    const stance_score s = score_frame(t, f, *markers, opt);
    const double total = s.total();
    c.totals[static_cast<std::size_t>(f)] = total;
    if (total < best) {  // NaN never wins
      best = total;
      c.frame = f;
      c.score = s;
    }
  }
  if (c.frame < 0) return {c, frame_status::no_complete_frame};
  return {c, frame_status::ok};
}

}  // namespace mbk::anthropometry
