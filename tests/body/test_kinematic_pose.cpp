// The procedural body posed by the built-in kinematic model (body/kinematic_pose.hpp): for random
// coordinates, every posed mesh joint lands where the kinematic body that carries it puts the
// same table point (its default-pose position moved rigidly with the body), in any world frame;
// the default coordinates give the anatomical pose (arms down, the mesh's A pose undone).
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "body_test_support.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/kinematic_pose.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/body/procedural_proportions.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"

namespace {

using namespace mbk;
namespace P = body::proportions;

/// Posed mesh joints (K x 3) of shape s driven by kinematic state ws of km, in world W.
RowsX3<double> posed_joints(const body::body_model<double>& m, const body::procedural_shape& s, const kinematics::model& km,
                            const kinematics::kinematics_workspace<double>& ws, const Mat3<double>& W) {
  body::body_parameters<double> p(m);
  p.beta = body::procedural_beta(s);
  const auto pose = body::pose_from_kinematics(m, p.beta, km, ws, W);
  p.theta = pose.theta;
  p.translation = pose.translation;
  body::body_workspace<double> bws(m);
  body::forward_joints(m, p, bws);
  return bws.posed_joints;
}

}  // namespace

TEST_CASE("pose_from_kinematics puts every mesh joint on its kinematic body", "[body][kinematic_pose]") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const body::procedural_shape s{1.5 + 0.4 * (u(rng) + 1) / 2, 0.2 * u(rng), u(rng)};
  const auto& m = test::procedural();
  const auto km = kinematics::builtin_full_body_model({s.stature, s.sex});
  kinematics::kinematics_workspace<double> ws0(km), ws(km);
  kinematics::forward_kinematics(km, ws0, km.default_coordinates());
  // Random coordinates: every rotation within +-0.6 rad of its default, clamped to its range.
  VecX<double> q = km.default_coordinates();
  for (index_t i = 0; i < km.num_coordinates(); ++i) {
    const auto& c = km.coordinates()[static_cast<std::size_t>(i)];
    q[i] = std::clamp(q[i] + (c.motion == kinematics::motion_type::translational ? 0.5 : 0.6) * u(rng), c.range_min, c.range_max);
  }
  kinematics::forward_kinematics(km, ws, q);
  // Any world frame: a random rotation of OpenSim's.
  const Mat3<double> W = Eigen::AngleAxisd(3 * u(rng), Vec3<double>(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  const RowsX3<double> J = posed_joints(m, s, km, ws, W);
  for (const auto& c : body::procedural_joint_carriers) {
    CAPTURE(c.joint);
    const index_t k = m.joint_index(c.joint);
    const auto b = static_cast<std::size_t>(*km.find_body(c.body));
    // The joint's table position in the anatomical pose (OpenSim frame), carried by body b.
    const auto t = P::joint_position(P::find_joint(c.joint), s.sex);
    const Vec3<double> x0 = s.stature * Vec3<double>(t[0], t[2], -t[1]);
    const Vec3<double> expected = W * (ws.body_pose[b].R * ws0.body_pose[b].R.transpose() * (x0 - ws0.body_pose[b].p) + ws.body_pose[b].p);
    CHECK((J.row(k).transpose() - expected).norm() < 1e-9);
  }
}

TEST_CASE("pose_from_kinematics: default coordinates give the anatomical pose", "[body][kinematic_pose]") {
  // The built-in model's default pose is the anatomical standing pose: the mesh's joints are the
  // tables' (arms down, not the mesh's rest A pose), its wrists below its shoulders.
  const body::procedural_shape s{1.75, 0.0, 1.0};
  const auto& m = test::procedural();
  const auto km = kinematics::builtin_full_body_model({s.stature, s.sex});
  kinematics::kinematics_workspace<double> ws(km);
  kinematics::forward_kinematics(km, ws, km.default_coordinates());
  const Mat3<double> W = Mat3<double>::Identity();
  const RowsX3<double> J = posed_joints(m, s, km, ws, W);
  for (int j = 0; j < P::joint_count; ++j) {
    const auto t = P::joint_position(j, s.sex);
    CHECK((J.row(j).transpose() - s.stature * Vec3<double>(t[0], t[2], -t[1])).norm() < 1e-9);
  }
  const index_t sh = m.joint_index("shoulder_l"), wr = m.joint_index("wrist_l");
  // W = I: OpenSim's frame, y up. The arm hangs (the drop is almost its whole length), where the
  // mesh's rest A pose would give cos(40 deg) = 0.77 of it.
  CHECK(J(sh, 1) - J(wr, 1) > 0.95 * (J.row(sh) - J.row(wr)).norm());
}
