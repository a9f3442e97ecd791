#pragma once
// The procedural body (body/procedural_body.hpp) posed by the built-in kinematic model
// (kinematics/builtin_model.hpp): both are built from the same proportion tables, so each joint
// of the mesh has a body of the kinematic model whose frame carries it, and a kinematic state
// (the bodies' poses after forward kinematics) fixes the mesh's theta and translation exactly.
//
// Frames. The kinematic model works in OpenSim's frame (y up); its body frames are parallel to
// ground in the anatomical pose, and a table point p maps to A p with A (x, y, z) = (x, z, -y).
// The mesh's joint k rotates its rest geometry, given in the table frame; its global rotation in
// the output world (W: OpenSim -> world, e.g. core/frames.hpp's zup_from_yup) is therefore
//   G_k = W R_b(k) A Q_k^T
// with R_b(k) the ground rotation of the kinematic body that carries joint k and Q_k the rest
// pose's own rotation of that joint (the shoulders' A-pose abduction, about x by
// +-proportions::rest_arm_abduction_deg, for the whole arm; identity elsewhere). The local
// rotations are theta_k = log(G_parent(k)^T G_k) (body/forward.hpp chains G_k = G_parent R_k), and
// the translation puts the mesh's root joint on the pelvis origin: t = W p_pelvis - J_0(beta).
//
// Joints without a kinematic body of their own follow their parent's: the thoracolumbar joint
// (the kinematic torso is one body from L5/S1 to the neck), the head joint (the kinematic head
// starts at C7/T1) and the metatarsophalangeal joints (the kinematic foot is one body).

#include <array>
#include <cmath>
#include <numbers>
#include <string_view>

#include <Eigen/Geometry>

#include "mbk/body/body_model.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_proportions.hpp"
#include "mbk/camera/rodrigues.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinematics/model.hpp"

namespace mbk::body {

/// Mesh joint -> the built-in kinematic model's body that carries it (see the file comment).
struct kinematic_carrier {
  std::string_view joint, body;
};
inline constexpr std::array<kinematic_carrier, 19> procedural_joint_carriers{{
    {"pelvis", "pelvis"},        {"lumbar", "torso"},        {"thorax", "torso"},       {"neck", "head"},
    {"head", "head"},            {"hip_r", "femur_r"},       {"knee_r", "tibia_r"},     {"ankle_r", "calcn_r"},
    {"mtp_r", "calcn_r"},        {"hip_l", "femur_l"},       {"knee_l", "tibia_l"},     {"ankle_l", "calcn_l"},
    {"mtp_l", "calcn_l"},        {"shoulder_r", "humerus_r"}, {"elbow_r", "radius_r"},  {"wrist_r", "hand_r"},
    {"shoulder_l", "humerus_l"}, {"elbow_l", "radius_l"},    {"wrist_l", "hand_l"},
}};

struct body_pose {
  VecX<double> theta;        ///< 3K axis-angle values, root first
  Vec3<double> translation;  ///< of the root joint
};

/// theta and translation of `m` (the procedural body, any shape `beta`) that place its joints on
/// the bodies of the built-in kinematic model `km` in state `ws` (forward_kinematics done), in the
/// world W x (x in OpenSim's frame). An mbk::invalid_argument when a joint or body is missing.
template <RealScalar Real>
[[nodiscard]] body_pose pose_from_kinematics(const body_model<Real>& m, const VecX<double>& beta, const kinematics::model& km,
                                             const kinematics::kinematics_workspace<double>& ws, const Mat3<double>& W) {
  namespace P = proportions;
  const index_t K = m.joints();
  MBK_EXPECTS(K == static_cast<index_t>(procedural_joint_carriers.size()), "body model joints", K,
              "expected the procedural body's 19 joints");
  Mat3<double> A;
  A << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const double a = P::rest_arm_abduction_deg * std::numbers::pi / 180.0;
  std::vector<Mat3<double>> G(static_cast<std::size_t>(K));
  body_pose out{VecX<double>::Zero(3 * K), Vec3<double>::Zero()};
  for (const auto& c : procedural_joint_carriers) {
    const index_t k = m.joint_index(c.joint);
    MBK_EXPECTS(k >= 0, "body model joint", std::string(c.joint), "expected the procedural body's joint");
    const auto b = km.find_body(c.body);
    MBK_EXPECTS(b.has_value(), "kinematic model body", std::string(c.body), "expected the built-in model's body");
    Mat3<double> Q = Mat3<double>::Identity();
    const bool arm = c.joint.starts_with("shoulder") || c.joint.starts_with("elbow") || c.joint.starts_with("wrist");
    if (arm) Q = Eigen::AngleAxisd(c.joint.ends_with("_l") ? a : -a, Vec3<double>::UnitX()).toRotationMatrix();
    G[static_cast<std::size_t>(k)] = W * ws.body_pose[static_cast<std::size_t>(*b)].R * A * Q.transpose();
  }
  for (index_t k = 0; k < K; ++k) {
    const index_t parent = m.parents[static_cast<std::size_t>(k)];
    const Mat3<double> local =
        parent < 0 ? G[static_cast<std::size_t>(k)] : Mat3<double>(G[static_cast<std::size_t>(parent)].transpose() * G[static_cast<std::size_t>(k)]);
    out.theta.segment<3>(3 * k) = matrix_to_rodrigues<double>(local);
  }
  body_workspace<double> bws(m);
  shape_body(m, beta, bws);
  const auto pelvis = km.find_body("pelvis");
  out.translation = W * ws.body_pose[static_cast<std::size_t>(*pelvis)].p - bws.rest_joints.row(0).transpose();
  return out;
}

}  // namespace mbk::body
