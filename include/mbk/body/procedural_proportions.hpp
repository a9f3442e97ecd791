#pragma once
// The single source of truth for the proportions of mbk's built-in body: the joint layout
// (names, hierarchy, joint centres), surface landmarks and cross-section girths, all as fractions
// of stature H. The procedural body mesh (body/procedural_body.hpp) and the built-in kinematic
// model of the inverse-kinematics component are both built from these tables, so that their
// skeletons are the same; docs/architecture.md ("Body models") describes how to use them.
//
// Frame and pose. Body frame: x anterior, y to the subject's left, z up (right-handed; ROS
// REP 103's body frame, and ISB's x-anterior / y-superior / z-right frame rotated to z-up). The
// origin is on the floor, below the midpoint of the hip joint centres. Positions are given in the
// anatomical standing pose: upright, feet parallel, arms hanging at the sides with the palms
// facing the thighs. Multiply a fraction by the stature (m) to get metres.
//
// Sex. Every quantity is a `sexed` pair {female, male}; `at(sex)` interpolates linearly with
// sex in [-1, 1] (-1 female mean, +1 male mean, 0 their average). Quantities with equal values
// have no published sex difference at this precision.
//
// Sources (facts only; the tables below are written for mbk):
// - Heights and segment lengths: Drillis & Contini (1966), "Body segment parameters", report
//   1166-03, New York University, as reproduced in D. A. Winter, "Biomechanics and Motor Control
//   of Human Movement", 4th ed., Wiley 2009, Fig. 4.1: shoulder 0.818 H, elbow 0.630 H, wrist
//   0.485 H, fingertip 0.377 H (hand 0.108 H), hip 0.530 H, knee 0.285 H, ankle 0.039 H, eye
//   0.936 H, chin 0.870 H, foot length 0.152 H, foot breadth 0.055 H.
// - Hip joint centre separation: Harrington et al. (2007), J. Biomech. 40:595, mediolateral
//   HJC = 0.33 x inter-ASIS width + 7.3 mm, with adult inter-ASIS widths of about 0.23-0.26 m.
// - Girths, breadths and the heights of the trunk levels: rounded means of the 2012 U.S. Army
//   anthropometric survey ANSUR II (Gordon et al. 2014, NATICK/TR-15/007; men: stature 1756 mm,
//   mass 85.5 kg; women: 1629 mm, 67.8 kg), each divided by the mean stature of its sex. Rounded
//   to about 2 %: an anthropometric approximation of a population mean, not a measurement of a
//   subject.
// - Spinal joint heights (L5/S1, T12/L1, C7/T1, C0/C1) are placed from surface landmarks
//   (iliac crest about 0.60 H, cervicale about 0.86 H, tragion about 0.925 H) and typical
//   vertebral-body offsets; they are the least certain numbers here (about +-0.01 H).
// - `adiposity` (girth growth per unit of the procedural body's girth parameter g: a girth is
//   multiplied by 1 + adiposity x g) is a modelling choice, not a published table: 1 for the
//   waist, so that g is the relative change of the waist girth, and less elsewhere, since fat is
//   deposited mostly on the trunk (waist > hips > chest) and least on the distal limbs, head and
//   feet.

#include <array>
#include <cmath>
#include <string_view>

namespace mbk::body::proportions {

/// A quantity with a female and a male mean value.
struct sexed {
  double female;
  double male;
  /// Linear interpolation: sex = -1 female, +1 male, 0 their average (extrapolates outside).
  [[nodiscard]] constexpr double at(double sex) const noexcept {
    return female + (male - female) * 0.5 * (sex + 1.0);
  }
};

/// A point as fractions of stature in the body frame (x anterior, y left, z up).
struct sexed_point {
  sexed x, y, z;
};

/// Joints of the built-in body, in an order where every parent precedes its children.
enum class joint : int {
  pelvis,      ///< root: midpoint of the hip joint centres
  lumbar,      ///< L5/S1 (OpenSim's "back")
  thorax,      ///< T12/L1 (thoracolumbar; a kinematic model may lock it)
  neck,        ///< C7/T1
  head,        ///< C0/C1 (atlanto-occipital)
  hip_r,
  knee_r,
  ankle_r,     ///< talocrural centre, midway between the malleoli
  mtp_r,       ///< metatarsophalangeal (toes)
  hip_l,
  knee_l,
  ankle_l,
  mtp_l,
  shoulder_r,  ///< glenohumeral centre
  elbow_r,
  wrist_r,
  shoulder_l,
  elbow_l,
  wrist_l,
};
inline constexpr int joint_count = 19;

[[nodiscard]] constexpr int index(joint j) noexcept { return static_cast<int>(j); }

struct joint_def {
  std::string_view name;
  int parent;  ///< index of the parent joint, -1 for the root; always < the joint's own index
  sexed_point position;
};

// Right side first (OpenSim's order); the left side is the mirror image (y -> -y).
// Hip separation: 2 x 0.049 H = 0.172 m for a 1.756 m man, 2 x 0.051 H = 0.166 m for a 1.629 m
// woman (Harrington's regression with inter-ASIS widths 0.24 m and 0.23 m).
// Shoulders: ANSUR II biacromial breadth (0.236 H men, 0.225 H women) less about 0.013 H on
// each side from the acromion tip to the glenohumeral centre.
// Forearm carrying angle: the wrist is 0.020 H (men) / 0.025 H (women) lateral of the elbow,
// about 8 and 10 degrees over the 0.146 H forearm.
inline constexpr std::array<joint_def, joint_count> joints{{
    {"pelvis", -1, {{0.0, 0.0}, {0.0, 0.0}, {0.530, 0.530}}},
    {"lumbar", 0, {{-0.025, -0.025}, {0.0, 0.0}, {0.580, 0.580}}},
    {"thorax", 1, {{-0.030, -0.030}, {0.0, 0.0}, {0.680, 0.680}}},
    {"neck", 2, {{-0.015, -0.015}, {0.0, 0.0}, {0.850, 0.850}}},
    {"head", 3, {{-0.005, -0.005}, {0.0, 0.0}, {0.912, 0.912}}},
    {"hip_r", 0, {{0.0, 0.0}, {-0.051, -0.049}, {0.530, 0.530}}},
    {"knee_r", 5, {{0.0, 0.0}, {-0.047, -0.049}, {0.285, 0.285}}},
    {"ankle_r", 6, {{0.0, 0.0}, {-0.047, -0.049}, {0.039, 0.039}}},
    {"mtp_r", 7, {{0.076, 0.076}, {-0.051, -0.053}, {0.012, 0.012}}},
    {"hip_l", 0, {{0.0, 0.0}, {0.051, 0.049}, {0.530, 0.530}}},
    {"knee_l", 9, {{0.0, 0.0}, {0.047, 0.049}, {0.285, 0.285}}},
    {"ankle_l", 10, {{0.0, 0.0}, {0.047, 0.049}, {0.039, 0.039}}},
    {"mtp_l", 11, {{0.076, 0.076}, {0.051, 0.053}, {0.012, 0.012}}},
    {"shoulder_r", 2, {{-0.005, -0.005}, {-0.100, -0.105}, {0.818, 0.818}}},
    {"elbow_r", 13, {{-0.010, -0.010}, {-0.100, -0.105}, {0.630, 0.630}}},
    {"wrist_r", 14, {{0.0, 0.0}, {-0.125, -0.125}, {0.485, 0.485}}},
    {"shoulder_l", 2, {{-0.005, -0.005}, {0.100, 0.105}, {0.818, 0.818}}},
    {"elbow_l", 16, {{-0.010, -0.010}, {0.100, 0.105}, {0.630, 0.630}}},
    {"wrist_l", 17, {{0.0, 0.0}, {0.125, 0.125}, {0.485, 0.485}}},
}};

/// Surface landmarks (points on the skin, not joint centres), each attached to the segment of
/// the joint `segment` (the body part that carries it).
enum class landmark : int {
  head_top,     ///< vertex: the highest point of the head, z = H by definition of stature
  nose,         ///< pronasale
  eye_r,
  eye_l,
  ear_r,        ///< tragion
  ear_l,
  heel_r,       ///< posterior point of the heel
  heel_l,
  big_toe_r,    ///< tip of the hallux
  big_toe_l,
  small_toe_r,  ///< tip of the fifth toe
  small_toe_l,
  fingertip_r,  ///< tip of the middle finger (dactylion)
  fingertip_l,
};
inline constexpr int landmark_count = 14;

[[nodiscard]] constexpr int index(landmark l) noexcept { return static_cast<int>(l); }

struct landmark_def {
  std::string_view name;
  int segment;  ///< joint index of the segment that carries the landmark
  sexed_point position;
};

// Feet: heel 0.035 H behind the ankle and the hallux tip 0.117 H in front (foot length
// 0.152 H), foot breadth 0.055 H. Eyes 0.036 H apart (interpupillary distance ~63 mm).
inline constexpr std::array<landmark_def, landmark_count> landmarks{{
    {"head_top", 4, {{-0.010, -0.010}, {0.0, 0.0}, {1.000, 1.000}}},
    {"nose", 4, {{0.062, 0.062}, {0.0, 0.0}, {0.918, 0.918}}},
    {"eye_r", 4, {{0.048, 0.048}, {-0.018, -0.018}, {0.936, 0.936}}},
    {"eye_l", 4, {{0.048, 0.048}, {0.018, 0.018}, {0.936, 0.936}}},
    {"ear_r", 4, {{-0.004, -0.004}, {-0.041, -0.041}, {0.925, 0.925}}},
    {"ear_l", 4, {{-0.004, -0.004}, {0.041, 0.041}, {0.925, 0.925}}},
    {"heel_r", 7, {{-0.035, -0.035}, {-0.047, -0.049}, {0.010, 0.010}}},
    {"heel_l", 11, {{-0.035, -0.035}, {0.047, 0.049}, {0.010, 0.010}}},
    {"big_toe_r", 8, {{0.117, 0.117}, {-0.033, -0.035}, {0.010, 0.010}}},
    {"big_toe_l", 12, {{0.117, 0.117}, {0.033, 0.035}, {0.010, 0.010}}},
    {"small_toe_r", 8, {{0.090, 0.090}, {-0.067, -0.069}, {0.010, 0.010}}},
    {"small_toe_l", 12, {{0.090, 0.090}, {0.067, 0.069}, {0.010, 0.010}}},
    {"fingertip_r", 15, {{0.005, 0.005}, {-0.130, -0.130}, {0.377, 0.377}}},
    {"fingertip_l", 18, {{0.005, 0.005}, {0.130, 0.130}, {0.377, 0.377}}},
}};

/// A horizontal cross-section of the trunk, neck or head (anatomical pose).
struct trunk_section_def {
  std::string_view name;
  sexed z;               ///< height / H
  sexed circumference;   ///< / H
  sexed breadth_to_depth;///< mediolateral over anteroposterior extent (head: breadth / length)
  double x_centre;       ///< anteroposterior centre of the section / H
  double adiposity;      ///< relative girth growth per unit of girth parameter
};

// Bottom to top. Buttock, waist (at the omphalion), chest and neck girths and heights: ANSUR II.
// The axilla level closes the armpits; the neck base is the trunk's top edge around the neck.
inline constexpr std::array<trunk_section_def, 7> trunk_sections{{
    {"buttock", {0.480, 0.490}, {0.618, 0.583}, {1.45, 1.35}, -0.010, 0.80},
    {"waist", {0.606, 0.600}, {0.503, 0.536}, {1.30, 1.25}, 0.000, 1.00},
    {"lower_chest", {0.665, 0.665}, {0.520, 0.560}, {1.30, 1.30}, 0.000, 0.85},
    {"chest", {0.720, 0.720}, {0.562, 0.603}, {1.30, 1.35}, 0.000, 0.70},
    {"axilla", {0.760, 0.760}, {0.540, 0.590}, {1.40, 1.45}, -0.010, 0.60},
    {"neck", {0.855, 0.855}, {0.203, 0.227}, {1.10, 1.10}, -0.005, 0.50},
    {"head", {0.955, 0.955}, {0.336, 0.327}, {0.80, 0.78}, 0.005, 0.03},
}};

/// A cross-section of a limb segment, perpendicular to the segment axis.
struct limb_section_def {
  std::string_view name;
  int joint;               ///< proximal joint of the segment (right side; the left mirrors it)
  double t;                ///< position along the segment, 0 at `joint`, 1 at its child
  sexed circumference;     ///< / H
  sexed breadth_to_depth;  ///< across / along the anteroposterior direction of the segment
  double adiposity;
};

// Thigh (just below the gluteal fold), calf (maximum), ankle (minimum above the malleoli),
// biceps (relaxed, ~0.93 x the flexed ANSUR girth), forearm (maximum, relaxed) and wrist: ANSUR
// II. Knee and elbow girths are interpolated between their neighbours. Hand: ANSUR II hand
// breadth 0.051 H (men) / 0.049 H (women) across a palm about 0.017 H thick.
inline constexpr std::array<limb_section_def, 9> limb_sections{{
    {"thigh", index(joint::hip_r), 0.33, {0.381, 0.354}, {1.00, 1.00}, 0.80},
    {"knee", index(joint::knee_r), 0.00, {0.225, 0.215}, {1.00, 1.00}, 0.35},
    {"calf", index(joint::knee_r), 0.34, {0.225, 0.223}, {1.00, 1.00}, 0.45},
    {"ankle", index(joint::knee_r), 0.91, {0.132, 0.132}, {1.10, 1.10}, 0.15},
    {"upper_arm", index(joint::shoulder_r), 0.40, {0.167, 0.185}, {1.00, 1.00}, 0.80},
    {"elbow", index(joint::elbow_r), 0.00, {0.150, 0.160}, {1.05, 1.05}, 0.35},
    {"forearm", index(joint::elbow_r), 0.25, {0.149, 0.165}, {1.15, 1.15}, 0.45},
    {"wrist", index(joint::elbow_r), 1.00, {0.093, 0.100}, {1.40, 1.40}, 0.17},
    {"palm", index(joint::wrist_r), 0.45, {0.118, 0.124}, {2.90, 3.00}, 0.15},
}};

/// Foot breadth and length / H (Drillis & Contini); the foot takes no girth parameter.
inline constexpr double foot_length = 0.152;
inline constexpr double foot_breadth = 0.055;

/// Population means used to turn fractions into metres and to relate girth to body mass
/// (ANSUR II): stature (m) and mass (kg).
inline constexpr sexed mean_stature{1.629, 1.756};
inline constexpr sexed mean_mass{67.8, 85.5};

/// The procedural mesh is modelled with the arms abducted by this angle (an "A pose"), so that
/// arms and trunk do not touch; its zero pose is therefore the anatomical pose above with each
/// shoulder abducted by this angle (rotation about the x axis through the shoulder centre).
inline constexpr double rest_arm_abduction_deg = 40.0;

/// Joint centre (fractions of H) of joint `j` for the given sex in [-1, 1].
[[nodiscard]] constexpr std::array<double, 3> joint_position(int j, double sex) noexcept {
  const auto& p = joints[static_cast<std::size_t>(j)].position;
  return {p.x.at(sex), p.y.at(sex), p.z.at(sex)};
}

/// Landmark position (fractions of H) for the given sex in [-1, 1].
[[nodiscard]] constexpr std::array<double, 3> landmark_position(int l, double sex) noexcept {
  const auto& p = landmarks[static_cast<std::size_t>(l)].position;
  return {p.x.at(sex), p.y.at(sex), p.z.at(sex)};
}

/// Length (fraction of H) of the segment from the parent of joint `j` to `j`.
[[nodiscard]] inline double segment_length(int j, double sex) noexcept {
  const int p = joints[static_cast<std::size_t>(j)].parent;
  if (p < 0) return 0.0;
  const auto a = joint_position(p, sex), b = joint_position(j, sex);
  return std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
}

/// Index of the joint called `name`, -1 when there is none.
[[nodiscard]] constexpr int find_joint(std::string_view name) noexcept {
  for (int i = 0; i < joint_count; ++i)
    if (joints[static_cast<std::size_t>(i)].name == name) return i;
  return -1;
}

}  // namespace mbk::body::proportions
