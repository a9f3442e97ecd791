#pragma once
// Measurement definitions as data, per body model (method.md section 7): where each
// circumference plane passes and which way it faces, the end points of each length, the planes
// that separate the segments, and which segments make up the reported torso and arm weights.
//
// One generic table (standard_definitions) is written against a body's semantic joints; each
// model supplies the names of those joints and, where the method gives them, fixed landmark
// vertices (SMPL-X). The choices, as fractions along segments between joint centres:
//   circumferences (the plane through the point, normal along the segment; the loop around the
//   point, its convex-hull perimeter in the plane as a tape measure reads it):
//     head     neck -> head extended to 1.5 (about the glabella, above the ears)
//     neck     halfway between the neck (C7/T1) and head (C0/C1) joints
//     chest    0.59 of pelvis -> neck (nipple level: 0.72 H between 0.53 H and 0.85 H)
//     waist    0.22 of pelvis -> neck (omphalion, 0.60 H)
//     thigh    0.25 of hip -> knee (just below the gluteal fold), calf 0.34 and ankle 0.91 of
//              knee -> ankle, forearm 0.25 of elbow -> wrist, wrist at the wrist joint
//     (the right side; the left side is measured too, as left_<name>)
//     Heights as in ANSUR II (Gordon et al. 2014) relative to Drillis & Contini's joint heights.
//   lengths: height = head top (highest vertex near the head) to the mean of the two soles
//     (lowest vertex near each ankle); shoulder width = the tops of the shoulders (highest vertex
//     near each shoulder joint, the acromion region); arm length = top of the right shoulder to
//     the right wrist joint; torso length = neck joint (C7/T1) to pelvis (hip-centre midpoint).
//   segment boundaries (plane through the joint, normal towards the distal side along
//     segment axis + w x lateral axis, or along a segment axis that turns with the joint, see
//     boundary_def::turn_from): neck (neck -> head, turning with the neck against the thorax),
//     shoulders (shoulder -> elbow plus
//     1 x the pelvis -> shoulder direction: the plane bisecting the angle between the arm and
//     the trunk, from the top of the shoulder down into the armpit as Dempster's
//     acromion-axilla boundary, and out through the gap between arm and trunk for any
//     abduction; a plane more lateral than that cuts into the trunk below the armpit), elbows
//     (elbow -> wrist, turning against the upper arm), wrists (elbow -> wrist), hips (hip -> knee
//     plus 1.5 x pelvis -> hip: 56 degrees from the transverse plane, so that it passes below the
//     crotch as Dempster's oblique thigh boundary does; at 45 degrees it grazes the crotch of a
//     body whose legs start 0.05 H below the hip joints), knees (knee -> ankle, turning against
//     the thigh), ankles (knee -> ankle, turning with the foot, ankle -> toe), lumbar (pelvis ->
//     neck, through L5/S1, separating pelvis and torso, turning against the pelvis, pelvis ->
//     lumbar).
//     Why the planes turn: a plane fixed to one segment of a flexed joint runs into the other
//     segment (a plane square to the shank through a flexed knee cuts along the thigh; square to
//     the neck through C7 it dips into the shoulders when the head bends), so the section
//     around the joint merges with the neighbour's surface and no cut separates the two. Turned
//     by half of the joint's flexion, the plane bisects the joint as in the rest pose, where
//     linear blend skinning leaves the skin of both segments on their own side.
//   segments: head, torso, pelvis, and per side upper_arm, forearm, hand, thigh, shank, foot,
//     each found as the closed part that contains a point of it (the rest vertex nearest a point
//     along its axis). Torso weight = torso + pelvis (the trunk without head and limbs); arm
//     weight = upper arm + forearm + hand.

#include <string>
#include <vector>

#include "mbk/anthropometry/body_point.hpp"
#include "mbk/core/eigen_types.hpp"

namespace mbk::anthropometry {

struct circumference_def {
  std::string name;
  body_point through;               ///< the plane passes through it; the loop around it is measured
  std::string axis_from, axis_to;   ///< plane normal along joint axis_from -> axis_to
  double region_radius_m = 0.35;    ///< faces within this distance of the rest point are sliced (0: all)
};

struct length_def {
  std::string name;
  body_point a, b;
};

struct boundary_def {
  std::string name;
  std::string joint;                ///< the plane passes through this joint
  std::string axis_from, axis_to;   ///< distal direction of the segment
  std::string lateral_from;         ///< lateral axis lateral_from -> joint (empty: none)
  double lateral_weight = 0;
  double region_radius_m = 0.3;     ///< faces within this distance of the rest joint are cut
  /// The axis of the segment across the joint (from -> to along the chain, e.g. thigh hip -> knee
  /// for the knee's shank axis knee -> ankle), or empty. When given (no lateral axis then), the
  /// normal turns with the joint: with alpha the angle between the two axes and alpha_0 its value
  /// in the model's rest pose, the normal is the segment axis rotated towards the other axis, in
  /// their plane, by (alpha - alpha_0) / 2 (the rest plane when the joint is at rest; the
  /// bisector of a hinge straight at rest; rigid motions do not change it).
  std::string turn_from, turn_to;
};

struct segment_def {
  std::string name;
  body_point inside;                ///< resolved to the rest vertex nearest to it
};

struct definitions {
  std::string body;                 ///< the model they are written for
  Vector3d up = Vector3d::UnitZ();  ///< the rest pose's up axis (for highest / lowest vertices)
  std::vector<circumference_def> circumferences;
  std::vector<length_def> lengths;
  std::vector<boundary_def> boundaries;  ///< applied in this order
  std::vector<segment_def> segments;
  std::vector<std::string> torso, left_arm, right_arm;  ///< segments summed into the reported weights
  std::string height = "height";    ///< the length used as stature (BMI)
  std::string gas_segment = "torso";///< the segment holding the lungs (body-fat weight model)
};

/// Names of a body model's semantic joints.
struct skeleton_names {
  std::string pelvis, lumbar, thorax, neck, head;  ///< thorax: the neck's parent joint (upper trunk)
  struct side {
    std::string hip, knee, ankle, toe, shoulder, elbow, wrist;  ///< toe: the foot's distal joint (MTP)
  } right, left;
};

/// The generic definitions (see the header comment) for a skeleton.
[[nodiscard]] inline definitions standard_definitions(const std::string& body, const skeleton_names& j, const Vector3d& up) {
  definitions d;
  d.body = body;
  d.up = up;
  d.circumferences = {
      {"head", on_segment(j.neck, j.head, 1.5), j.neck, j.head, 0.25},
      {"neck", on_segment(j.neck, j.head, 0.5), j.neck, j.head, 0.2},
      {"chest", on_segment(j.pelvis, j.neck, 0.59), j.pelvis, j.neck, 0.4},
      {"waist", on_segment(j.pelvis, j.neck, 0.22), j.pelvis, j.neck, 0.4},
  };
  for (const auto* s : {&j.right, &j.left}) {
    const std::string prefix = s == &j.right ? "" : "left_";
    d.circumferences.push_back({prefix + "thigh", on_segment(s->hip, s->knee, 0.25), s->hip, s->knee, 0.25});
    d.circumferences.push_back({prefix + "calf", on_segment(s->knee, s->ankle, 0.34), s->knee, s->ankle, 0.2});
    d.circumferences.push_back({prefix + "ankle", on_segment(s->knee, s->ankle, 0.91), s->knee, s->ankle, 0.15});
    d.circumferences.push_back({prefix + "forearm", on_segment(s->elbow, s->wrist, 0.25), s->elbow, s->wrist, 0.15});
    d.circumferences.push_back({prefix + "wrist", on_segment(s->elbow, s->wrist, 1.0), s->elbow, s->wrist, 0.12});
  }
  const body_point head_top = highest_near(j.head, 0.35);
  const body_point soles = mean_of({lowest_near(j.left.ankle, 0.15), lowest_near(j.right.ankle, 0.15)});
  const body_point shoulder_r = highest_near(j.right.shoulder, 0.08), shoulder_l = highest_near(j.left.shoulder, 0.08);
  d.lengths = {
      {"height", head_top, soles},
      {"shoulder_width", shoulder_l, shoulder_r},
      {"arm_length", shoulder_r, at_joint(j.right.wrist)},
      {"left_arm_length", shoulder_l, at_joint(j.left.wrist)},
      {"torso_length", at_joint(j.neck), at_joint(j.pelvis)},
  };
  d.boundaries = {{"neck", j.neck, j.neck, j.head, "", 0, 0.25, j.thorax, j.neck},
                  {"lumbar", j.lumbar, j.pelvis, j.neck, "", 0, 0.35, j.pelvis, j.lumbar}};
  for (const auto* s : {&j.right, &j.left}) {
    const std::string suffix = s == &j.right ? "_r" : "_l";
    d.boundaries.push_back({"shoulder" + suffix, s->shoulder, s->shoulder, s->elbow, j.pelvis, 1.0, 0.25, "", ""});
    d.boundaries.push_back({"elbow" + suffix, s->elbow, s->elbow, s->wrist, "", 0, 0.15, s->shoulder, s->elbow});
    d.boundaries.push_back({"wrist" + suffix, s->wrist, s->elbow, s->wrist, "", 0, 0.12, "", ""});
    d.boundaries.push_back({"hip" + suffix, s->hip, s->hip, s->knee, j.pelvis, 1.5, 0.3, "", ""});
    d.boundaries.push_back({"knee" + suffix, s->knee, s->knee, s->ankle, "", 0, 0.2, s->hip, s->knee});
    d.boundaries.push_back({"ankle" + suffix, s->ankle, s->knee, s->ankle, "", 0, 0.15, s->ankle, s->toe});
  }
  d.segments = {{"head", on_segment(j.neck, j.head, 1.3)},
                {"torso", on_segment(j.lumbar, j.neck, 0.5)},
                {"pelvis", at_joint(j.pelvis)}};
  for (const auto* s : {&j.right, &j.left}) {
    const std::string suffix = s == &j.right ? "_r" : "_l";
    d.segments.push_back({"upper_arm" + suffix, on_segment(s->shoulder, s->elbow, 0.5)});
    d.segments.push_back({"forearm" + suffix, on_segment(s->elbow, s->wrist, 0.5)});
    d.segments.push_back({"hand" + suffix, on_segment(s->elbow, s->wrist, 1.35)});
    d.segments.push_back({"thigh" + suffix, on_segment(s->hip, s->knee, 0.5)});
    d.segments.push_back({"shank" + suffix, on_segment(s->knee, s->ankle, 0.5)});
    d.segments.push_back({"foot" + suffix, lowest_near(s->ankle, 0.15)});
  }
  d.torso = {"torso", "pelvis"};
  d.right_arm = {"upper_arm_r", "forearm_r", "hand_r"};
  d.left_arm = {"upper_arm_l", "forearm_l", "hand_l"};
  return d;
}

/// mbk's procedural body (body/procedural_proportions.hpp: x anterior, y left, z up).
[[nodiscard]] inline definitions procedural_definitions() {
  return standard_definitions("procedural",
                              {"pelvis", "lumbar", "thorax", "neck", "head",
                               {"hip_r", "knee_r", "ankle_r", "mtp_r", "shoulder_r", "elbow_r", "wrist_r"},
                               {"hip_l", "knee_l", "ankle_l", "mtp_l", "shoulder_l", "elbow_l", "wrist_l"}},
                              Vector3d::UnitZ());
}

/// MakeHuman hm08 with its "game_engine" rig (joint = bone head), as io::load_makehuman returns
/// it: metres in mbk's body frame, z up (the file's Y up is turned to z by the loader).
[[nodiscard]] inline definitions makehuman_definitions() {
  return standard_definitions("makehuman",
                              {"pelvis", "spine_01", "spine_03", "neck_01", "head",
                               {"thigh_r", "calf_r", "foot_r", "ball_r", "upperarm_r", "lowerarm_r", "hand_r"},
                               {"thigh_l", "calf_l", "foot_l", "ball_l", "upperarm_l", "lowerarm_l", "hand_l"}},
                              Vector3d::UnitZ());
}

/// SMPL-X (its 55 joints by their standard names; Y up), with the method's landmark vertices:
/// head top 8976, heels 8846 (left) / 8635 (right), wrists 4823 / 7449, shoulders 4442 / 7218.
[[nodiscard]] inline definitions smplx_definitions() {
  definitions d = standard_definitions(
      "smplx",
      {"pelvis", "spine1", "spine3", "neck", "head",
       {"right_hip", "right_knee", "right_ankle", "right_foot", "right_shoulder", "right_elbow", "right_wrist"},
       {"left_hip", "left_knee", "left_ankle", "left_foot", "left_shoulder", "left_elbow", "left_wrist"}},
      Vector3d::UnitY());
  for (auto& l : d.lengths) {
    if (l.name == "height") l = {"height", at_vertex(8976), mean_of({at_vertex(8846), at_vertex(8635)})};
    if (l.name == "shoulder_width") l = {"shoulder_width", at_vertex(4442), at_vertex(7218)};
    if (l.name == "arm_length") l = {"arm_length", at_vertex(7218), at_vertex(7449)};
    if (l.name == "left_arm_length") l = {"left_arm_length", at_vertex(4442), at_vertex(4823)};
  }
  return d;
}

}  // namespace mbk::anthropometry
