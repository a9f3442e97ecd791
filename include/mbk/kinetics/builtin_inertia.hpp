#pragma once
// Mass properties for the built-in full-body model (kinematics/builtin_model.hpp) from de Leva's
// (1996) tables (segment_tables.hpp) scaled to a subject's mass and to the model's segment
// lengths (segment_parameters.hpp), so that the kinematic model becomes a dynamic one.
//
// Segment endpoints are the model's joint centres and landmarks in the default (anatomical) pose,
// where every body frame is parallel to ground (x anterior, y up, z right):
//   head       VERT = the Head marker (vertex)           -> CERV = the neck joint (C7/T1)   head
//   trunk      CERV -> MIDH = the pelvis origin (mid-hip), split into de Leva's upper (CERV ->
//              XYPH), middle (XYPH -> OMPH) and lower (OMPH -> MIDH) trunk at the fractions of
//              his Table 1 mean lengths (male 242.1 / 215.5 / 145.7 mm, female 228.0 / 205.3 /
//              181.5 mm of the CERV-MIDH length); upper + middle trunk -> torso, lower -> pelvis
//   thigh      hip -> knee centre                                                            femur
//   shank      knee -> ankle centre (de Leva's LMAL; the model's ankle is between the malleoli) tibia
//   foot       HEEL -> TTIP = the Heel and BigToe markers (long axis horizontal: the "anterior"
//              reference direction given to scale_segment is up)                             calcn
//   upper arm  shoulder -> elbow centre                                                      humerus
//   forearm    elbow -> wrist centre (the ulna carries it: it is the elbow-flexion body)     ulna
//   hand       wrist -> MET3, taken 0.46 of the way from the wrist to the fingertip (de Leva's
//              WJC-MET3 length 86.2 mm over a typical 189 mm wrist-to-dactylion hand length) hand
// talus and radius get no mass (de Leva's segments have none there). Two segments on one body
// are combined about their joint mass centre (parallel-axis theorem).
// Sex: the model's -1 (female) .. +1 (male) weights the two tables' fractions linearly
// (w_male = (sex + 1) / 2), as the proportion tables weight their sexed points.

#include <array>
#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "mbk/body/procedural_proportions.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/kinetics/segment_parameters.hpp"
#include "mbk/kinetics/segment_tables.hpp"

namespace mbk::kinetics {

namespace detail::builtin_inertia {

/// A de Leva row for a sex in [-1, 1] (linear in the fractions).
inline segment_fractions de_leva_row(std::string_view segment, double sex) {
  const auto male = de_leva_1996(sex::male).find(segment), female = de_leva_1996(sex::female).find(segment);
  MBK_EXPECTS(male && female, "de Leva segment", segment, "expected a segment of de Leva's table");
  const double w = 0.5 * (sex + 1.0);
  const auto mix = [&](double a, double b) { return w * a + (1.0 - w) * b; };
  return {segment, male->proximal, male->distal, mix(male->mass, female->mass), mix(male->com, female->com),
          mix(male->r_sagittal, female->r_sagittal), mix(male->r_transverse, female->r_transverse),
          mix(male->r_longitudinal, female->r_longitudinal)};
}

/// Mass properties of two segments on one body, about their joint mass centre.
inline mass_properties combine(const mass_properties& a, const mass_properties& b) {
  mass_properties out;
  out.mass = a.mass + b.mass;
  out.center = (a.mass * a.center + b.mass * b.center) / out.mass;
  const auto shifted = [&](const mass_properties& p) {
    const Vector3d r = p.center - out.center;
    return Matrix3d(p.inertia + p.mass * (r.squaredNorm() * Matrix3d::Identity() - r * r.transpose()));
  };
  out.inertia = shifted(a) + shifted(b);
  return out;
}

}  // namespace detail::builtin_inertia

/// A segment measured on a body model (anthropometry/measure.hpp, `mbk anthropometry`), to
/// replace de Leva's values on the built-in model's body it maps to (builtin_body_of_segment).
struct measured_segment {
  std::string name;                 ///< anthropometry segment name (anthropometry/definitions.hpp)
  double mass = 0.0;                ///< kg
  std::optional<Vector3d> center;   ///< centre of mass, ground frame of the model's default pose (m)
  std::optional<Matrix3d> inertia;  ///< about the centre of mass, ground axes (kg m^2)
};

/// The built-in model's body that an anthropometry segment is (anthropometry/definitions.hpp's
/// standard segments): head -> head, torso -> torso, pelvis -> pelvis, and per side (_r, _l)
/// upper_arm -> humerus, forearm -> ulna, hand -> hand, thigh -> femur, shank -> tibia, foot ->
/// calcn (talus and radius carry no mass). Empty for other names.
[[nodiscard]] inline std::optional<std::string> builtin_body_of_segment(std::string_view segment) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 9> map{{{"head", "head"},
                                                                                    {"torso", "torso"},
                                                                                    {"pelvis", "pelvis"},
                                                                                    {"upper_arm", "humerus"},
                                                                                    {"forearm", "ulna"},
                                                                                    {"hand", "hand"},
                                                                                    {"thigh", "femur"},
                                                                                    {"shank", "tibia"},
                                                                                    {"foot", "calcn"}}};
  std::string_view stem = segment, side;
  if (segment.ends_with("_r") || segment.ends_with("_l")) {
    stem = segment.substr(0, segment.size() - 2);
    side = segment.substr(segment.size() - 2);
  }
  for (const auto& [from, to] : map)
    if (from == stem && (side.empty() == (from == "head" || from == "torso" || from == "pelvis")))
      return std::string(to) + std::string(side);
  return std::nullopt;
}

/// `base` (the built-in model for `options`, possibly scaled segment by segment with
/// kinematics::scale_model) with de Leva mass properties for a subject of `body_mass` kg, on its
/// own segment lengths. Each of `measured` replaces the values of its body (builtin_body_of_segment;
/// unknown names are rejected): its mass; its centre of mass and inertia when given, else de Leva's
/// centre-of-mass fraction and radii of gyration (the inertia scaled by the mass ratio). Bodies
/// without a measured segment keep de Leva's fraction of `body_mass`.
[[nodiscard]] inline kinematics::model with_builtin_inertia(const kinematics::model& base,
                                                            const kinematics::builtin_model_options& options, double body_mass,
                                                            std::span<const measured_segment> measured = {}) {
  namespace bi = detail::builtin_inertia;
  MBK_EXPECTS(std::isfinite(body_mass) && body_mass > 0.0, "body mass", body_mass, "expected a positive mass (kg)");
  kinematics::kinematics_workspace<double> kin(base);
  kinematics::forward_kinematics(base, kin, base.default_coordinates());
  const auto body = [&](const std::string& name) {
    const auto b = base.find_body(name);
    MBK_EXPECTS(b.has_value(), "built-in model body", name, "expected a body of the built-in model");
    return *b;
  };
  const auto origin = [&](const std::string& name) { return Vector3d(kin.body_pose[static_cast<std::size_t>(body(name))].p); };
  const auto marker = [&](const std::string& name) {
    const auto i = base.find_marker(name);
    MBK_EXPECTS(i.has_value(), "built-in model marker", name, "expected a marker of the built-in model");
    const auto& mk = base.markers()[static_cast<std::size_t>(*i)];
    return Vector3d(kin.body_pose[static_cast<std::size_t>(mk.body)] * mk.location);
  };
  kinematics::model_definition d = base.definition();
  const auto scaled = [&](std::string_view segment, const std::string& on, const Vector3d& proximal, const Vector3d& distal,
                          const Vector3d& anterior = Vector3d::UnitX()) {
    // Default pose: body frames parallel to ground, so body-frame points are ground differences.
    const Vector3d o = origin(on);
    return scale_segment(bi::de_leva_row(segment, options.sex), body_mass, {proximal - o, distal - o, anterior});
  };
  const auto assign = [&](const std::string& name, mass_properties p) {
    for (const auto& s : measured) {
      const auto target = builtin_body_of_segment(s.name);
      if (!target || *target != name) continue;
      MBK_EXPECTS(std::isfinite(s.mass) && s.mass > 0.0, "segment " + s.name + " mass", s.mass, "expected a positive mass (kg)");
      p.inertia *= s.mass / p.mass;  // de Leva's radii of gyration at the measured mass
      p.mass = s.mass;
      if (s.center) p.center = *s.center - origin(name);
      if (s.inertia) p.inertia = *s.inertia;
    }
    auto& b = d.bodies[static_cast<std::size_t>(body(name))];
    b.mass = p.mass;
    b.mass_center = p.center;
    b.inertia = p.inertia;
  };
  for (const auto& s : measured)
    if (!builtin_body_of_segment(s.name))
      throw_invalid_argument("measured segment", s.name, "expected an anthropometry segment (head, torso, pelvis, thigh_r, ...)");

  const Vector3d cerv = origin("head"), midh = origin("pelvis");
  // de Leva Table 1 trunk sub-segment lengths (mm), the sexes weighted as the fractions.
  const double w = 0.5 * (options.sex + 1.0);
  const double upper = w * 242.1 + (1 - w) * 228.0, middle = w * 215.5 + (1 - w) * 205.3, lower = w * 145.7 + (1 - w) * 181.5;
  const double total = upper + middle + lower;
  const Vector3d xyph = cerv + upper / total * (midh - cerv), omph = cerv + (upper + middle) / total * (midh - cerv);
  assign("head", scaled("head", "head", marker("Head"), cerv));
  assign("torso", bi::combine(scaled("upper_trunk", "torso", cerv, xyph), scaled("middle_trunk", "torso", xyph, omph)));
  assign("pelvis", scaled("lower_trunk", "pelvis", omph, midh));
  namespace prop = mbk::body::proportions;
  for (const char* s : {"_r", "_l"}) {
    const std::string side = s, L = side == "_r" ? "R" : "L";
    assign("femur" + side, scaled("thigh", "femur" + side, marker(L + "Hip"), marker(L + "Knee")));
    assign("tibia" + side, scaled("shank", "tibia" + side, marker(L + "Knee"), marker(L + "Ankle")));
    assign("calcn" + side, scaled("foot", "calcn" + side, marker(L + "Heel"), marker(L + "BigToe"), Vector3d::UnitY()));
    assign("humerus" + side, scaled("upper_arm", "humerus" + side, marker(L + "Shoulder"), marker(L + "Elbow")));
    assign("ulna" + side, scaled("forearm", "ulna" + side, marker(L + "Elbow"), marker(L + "Wrist")));
    // The fingertip from the proportion tables, relative to the (possibly scaled) wrist.
    const auto tip = prop::landmark_position(prop::index(side == "_r" ? prop::landmark::fingertip_r : prop::landmark::fingertip_l),
                                             options.sex);
    const auto wrist_joint = prop::joint_position(prop::index(side == "_r" ? prop::joint::wrist_r : prop::joint::wrist_l), options.sex);
    const Vector3d wrist = marker(L + "Wrist");
    const Vector3d hand_axis = kinematics::detail::builtin::to_opensim(tip, options.height) -
                               kinematics::detail::builtin::to_opensim(wrist_joint, options.height);
    assign("hand" + side, scaled("hand", "hand" + side, wrist, wrist + 0.46 * hand_axis));
  }
  return kinematics::model(std::move(d));
}

/// The built-in model for `options` with de Leva mass properties for a subject of `body_mass` kg
/// (and the `measured` segments; see with_builtin_inertia).
[[nodiscard]] inline kinematics::model builtin_model_with_inertia(const kinematics::builtin_model_options& options,
                                                                  double body_mass,
                                                                  std::span<const measured_segment> measured = {}) {
  return with_builtin_inertia(kinematics::builtin_full_body_model(options), options, body_mass, measured);
}

}  // namespace mbk::kinetics
