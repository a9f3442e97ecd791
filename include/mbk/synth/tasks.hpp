#pragma once
// Joint-angle trajectories of the method's tasks (../shared/docs/method.md section 1), written as
// an OpenSim motion: a Storage of coordinate values in degrees (rotations) and metres
// (translations), columns named as the built-in model's coordinates
// (kinematics/builtin_model.hpp; OpenSim Gait2354 names and signs: flexion positive, knee flexion
// negative, lumbar flexion = negative lumbar_extension, ankle dorsiflexion positive).
//
// Each task is one cycle of smooth curves, repeated to fill the duration:
// - walk: gait on the spot (treadmill kinematics, so the subject stays in the capture area),
//   1.1 s cycle; sagittal hip, knee and ankle curves shaped like published adult gait
//   (Winter 2009, ch. 2: hip +30 .. -10 deg, knee flexion about 15 deg in loading response and
//   60 deg in swing, ankle +10 .. -15 deg), arms swinging in opposition, pelvis rotation and
//   list of a few degrees, vertical pelvis motion at twice the stride frequency;
// - lean: reaching forward (trunk inclined 43 deg, shoulders 80-85 deg), 4 s cycle;
// - bend: lifting a box from the floor with straight knees and putting it back (trunk horizontal,
//   hips 76 deg, knees 10 deg, the hips shifted back over slightly plantarflexed ankles), 6 s
//   cycle;
// - squat / lift: squatting down to lift a box and drop it (knees 100 deg, hips 95 deg, ankles 25
//   deg dorsiflexion, trunk inclined 45 deg), 6 s cycle ("squat" without the box).
// The lean, bend and squat postures are built from the segments' inclinations in the world
// (sagittal_posture below), not joint by joint: the feet stay flat, the trunk's inclination is
// shared between the pelvis and the lumbar spine with the lumbar spine leading early in the
// movement and the pelvis late (the lumbopelvic rhythm: for a stoop to a horizontal trunk about
// 30 deg lumbar flexion and 60 deg anterior pelvic tilt), and the hip, knee, ankle and lumbar
// angles are the differences. Setting the joint angles directly with a level pelvis, as an
// earlier version did, gave postures no one adopts (in the straight-knee bend the thighs pointed
// 70 deg forward; in the squat the heels left the floor) and a ground truth with pelvis_tilt = 0
// in every task, which an IK prior towards a level pelvis matched by construction.
// Transitions use the raised cosine s(u) = (1 - cos(pi u)) / 2, whose velocity is zero at both
// ends, so every curve is C1 and physiologically smooth. The pelvis translations are left at 0:
// the caller places the body so that the feet stay on the floor (synth/subject.hpp), because
// that depends on the segment lengths.

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/storage.hpp"

namespace mbk::synth {

enum class task { walk, lean, bend, squat, lift };

[[nodiscard]] inline std::string_view task_name(task t) noexcept {
  switch (t) {
    case task::walk: return "walk";
    case task::lean: return "lean";
    case task::bend: return "bend";
    case task::squat: return "squat";
    case task::lift: return "lift";
  }
  return "?";
}

[[nodiscard]] inline task parse_task(std::string_view s) {
  for (task t : {task::walk, task::lean, task::bend, task::squat, task::lift})
    if (task_name(t) == s) return t;
  throw_invalid_argument("task", std::string(s), "expected walk, lean, bend, squat or lift");
}

/// Whether a task carries a box, and when (as fractions of its cycle).
struct box_schedule {
  bool used = false;
  double pick = 0, place = 0;  ///< the hands hold the box for cycle phase in [pick, place]
};

[[nodiscard]] inline box_schedule task_box(task t) noexcept {
  switch (t) {
    case task::bend:
    case task::lift: return {true, 0.25, 0.75};
    default: return {};
  }
}

/// Cycle length in seconds.
[[nodiscard]] inline double task_period(task t) noexcept {
  switch (t) {
    case task::walk: return 1.1;
    case task::lean: return 4.0;
    case task::bend:
    case task::squat:
    case task::lift: return 6.0;
  }
  return 1.0;
}

namespace detail::tasks {

inline constexpr double pi = std::numbers::pi;

/// Raised cosine from 0 (u <= 0) to 1 (u >= 1).
[[nodiscard]] inline double ease(double u) noexcept {
  u = std::clamp(u, 0.0, 1.0);
  return 0.5 * (1.0 - std::cos(pi * u));
}

/// Gaussian bump of height 1 centred at c (phase, periodic on [0, 1)) with width w.
[[nodiscard]] inline double bump(double phase, double c, double w) noexcept {
  double d = phase - c;
  d -= std::round(d);
  return std::exp(-(d * d) / (w * w));
}

/// 0 -> 1 -> 0 over a cycle: rise on [0, rise], hold, fall on [1 - rise, 1].
[[nodiscard]] inline double go_and_return(double phase, double rise) noexcept {
  return phase < 0.5 ? ease(phase / rise) : ease((1.0 - phase) / rise);
}

/// Down-up twice per cycle (the box is picked at the first bottom, placed at the second).
[[nodiscard]] inline double two_dips(double phase) noexcept {
  // bottoms at phase 0.25 and 0.75, standing at 0, 0.5 and 1
  const double p = std::fmod(phase * 2.0, 1.0);
  return go_and_return(p, 0.4);
}

using angles = std::map<std::string, double, std::less<>>;

inline void both_sides(angles& a, const std::string& name, double right, double left) {
  a[name + "_r"] = right;
  a[name + "_l"] = left;
}

/// A sagittal posture at full depth, as inclinations in the world (degrees; rotations about the
/// model's z axis, the built-in model's flexion axis: positive turns a segment's distal end
/// forward, so a trunk or head leaning forward is negative and a shank whose knee is ahead of
/// the ankle is negative).
struct sagittal_posture {
  double trunk;   ///< torso inclination
  double lumbar;  ///< the lumbar spine's share of it (lumbar_extension); the pelvis tilts the rest
  double thigh, shank;
  double head;  ///< head inclination (the gaze follows the task)
};

/// The joint angles of `full` scaled to depth s in [0, 1]: segment inclinations grow with s,
/// the lumbar share as sin(pi s / 2) (leading early, the pelvis late: the lumbopelvic rhythm),
/// and each joint angle is the difference of the inclinations of its two segments (the joints
/// share the z axis): hip = thigh - pelvis, knee = shank - thigh, ankle = -shank (the foot flat),
/// lumbar_extension = trunk - pelvis, neck_flexion = head - trunk (positive: the head turned
/// back relative to the trunk, i.e. extension in this model's geometry).
inline void set_sagittal(angles& a, double s, const sagittal_posture& full) {
  const double trunk = full.trunk * s, lumbar = full.lumbar * std::sin(0.5 * pi * s);
  const double pelvis = trunk - lumbar, thigh = full.thigh * s, shank = full.shank * s;
  a["pelvis_tilt"] = pelvis;
  a["lumbar_extension"] = lumbar;
  both_sides(a, "hip_flexion", thigh - pelvis, thigh - pelvis);
  both_sides(a, "knee_angle", shank - thigh, shank - thigh);
  both_sides(a, "ankle_angle", -shank, -shank);
  a["neck_flexion"] = full.head * s - trunk;
}

/// Coordinate values (degrees) of a task at cycle phase in [0, 1).
[[nodiscard]] inline angles pose_at(task t, double phase) {
  angles a;
  switch (t) {
    case task::walk: {
      for (int side = 0; side < 2; ++side) {
        const double p = phase + 0.5 * side;  // the left leg half a cycle later
        const double hip = 10.0 + 20.0 * std::cos(2 * pi * p);
        const double knee = 5.0 + 12.0 * bump(p, 0.13, 0.07) + 55.0 * bump(p, 0.72, 0.11);
        const double ankle = 2.0 + 8.0 * bump(p, 0.45, 0.12) - 16.0 * bump(p, 0.63, 0.06);
        const double arm = -18.0 * std::cos(2 * pi * p);  // opposite to the same-side leg
        const double elbow = 18.0 + 10.0 * (0.5 - 0.5 * std::cos(2 * pi * p));
        const std::string s = side == 0 ? "_r" : "_l";
        a["hip_flexion" + s] = hip;
        a["hip_adduction" + s] = 3.0 * std::sin(2 * pi * p);
        a["knee_angle" + s] = -knee;
        a["ankle_angle" + s] = ankle;
        a["arm_flex" + s] = arm;
        a["arm_add" + s] = -8.0;
        a["elbow_flex" + s] = elbow;
      }
      a["pelvis_rotation"] = 5.0 * std::sin(2 * pi * phase);
      a["pelvis_list"] = 4.0 * std::sin(4 * pi * phase);
      a["pelvis_tilt"] = 2.0 * std::cos(4 * pi * phase);
      a["lumbar_rotation"] = -4.0 * std::sin(2 * pi * phase);  // thorax counter-rotates
      break;
    }
    case task::lean: {
      const double s = go_and_return(phase, 0.35);
      set_sagittal(a, s, {-43.0, -22.0, 4.0, -4.0, -20.0});
      both_sides(a, "arm_flex", 85.0 * s, 80.0 * s);
      both_sides(a, "arm_add", -5.0, -5.0);
      both_sides(a, "elbow_flex", 15.0 + 5.0 * (1 - s), 15.0 + 5.0 * (1 - s));
      break;
    }
    case task::bend: {
      const double s = two_dips(phase);
      set_sagittal(a, s, {-90.0, -30.0, 16.0, 6.0, -55.0});
      both_sides(a, "arm_flex", 80.0 * s, 80.0 * s);  // hanging towards the box
      both_sides(a, "arm_add", -10.0, -10.0);
      both_sides(a, "elbow_flex", 15.0, 15.0);
      break;
    }
    case task::squat:
    case task::lift: {
      const double s = two_dips(phase);
      set_sagittal(a, s, {-45.0, -25.0, 75.0, -25.0, -20.0});
      both_sides(a, "hip_adduction", -8.0 * s, -8.0 * s);  // knees apart
      both_sides(a, "arm_flex", 45.0 * s, 45.0 * s);       // hanging between the knees
      both_sides(a, "arm_add", -10.0, -10.0);
      both_sides(a, "elbow_flex", 15.0 + 10.0 * s, 15.0 + 10.0 * s);
      break;
    }
  }
  return a;
}

}  // namespace detail::tasks

/// The task's coordinates sampled at `fps` for `duration` seconds (inDegrees = yes; columns in a
/// fixed alphabetical order). Coordinates the task does not move are absent (they stay at the
/// model's defaults).
[[nodiscard]] inline Storage task_motion(task t, double fps, double duration) {
  MBK_EXPECTS(std::isfinite(fps) && fps > 0 && fps <= 1000, "fps", fps, "expected 0 < fps <= 1000");
  MBK_EXPECTS(std::isfinite(duration) && duration > 0 && duration <= 3600, "duration", duration,
              "expected 0 < duration <= 3600 s");
  const auto frames = static_cast<index_t>(std::floor(duration * fps + 1e-9));
  MBK_EXPECTS(frames >= 2, "duration x fps", duration * fps, "expected at least 2 frames");
  const auto first = detail::tasks::pose_at(t, 0.0);
  std::vector<std::string> names;
  for (const auto& [name, value] : first) names.push_back(name);
  Storage s(names, frames, true);
  const double period = task_period(t);
  for (index_t f = 0; f < frames; ++f) {
    const double time = double(f) / fps;
    s.times()[std::size_t(f)] = time;
    const auto pose = detail::tasks::pose_at(t, std::fmod(time / period, 1.0));
    for (index_t c = 0; c < s.columns(); ++c) s.values()(f, c) = pose.at(names[std::size_t(c)]);
  }
  return s;
}

/// Whether the hands hold the box at `time` (false for tasks without a box).
[[nodiscard]] inline bool box_held(task t, double time) noexcept {
  const box_schedule b = task_box(t);
  if (!b.used) return false;
  const double phase = std::fmod(time / task_period(t), 1.0);
  return phase >= b.pick && phase <= b.place;
}

}  // namespace mbk::synth
