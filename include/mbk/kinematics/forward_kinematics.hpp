#pragma once
// Forward kinematics and analytic Jacobians of points fixed on bodies (markers, stations) with
// respect to the generalised coordinates.
//
// The workspace is Pinocchio's Data: sized once from a model, reused for every configuration.
// forward_kinematics() fills the pose of every body and, for every joint axis, its direction in
// ground, a point on it and its rate. The Jacobian of a point x on body b is then the sum over the
// joints on the path from b to ground (the geometric Jacobian of a serial chain):
//   d x / d q_c += rate * (w x (x - o))   for a rotation axis (direction w through o)
//   d x / d q_c += rate * w               for a translation axis
// where rate = +-f'(q_c) of the axis function (negative when the tree traverses the joint
// reversed, since the child then moves relative to the parent by the inverse joint motion).
// Derivation: with P_T_C = [R1 R2 R3, t], d/df_k (R x) = (R1..R_{k-1} a_k) x (R x) and
// d/df_k t = a_k, expressed in ground through the frame P the axes are written in.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/kinematics/rigid_transform.hpp"

namespace mbk::kinematics {

template <Scalar T>
struct kinematics_workspace {
  kinematics_workspace() = default;
  explicit kinematics_workspace(const model& m)
      : body_pose(static_cast<std::size_t>(m.num_bodies())),
        axis_direction(static_cast<std::size_t>(m.num_axes()), Vec3<T>::Zero()),
        axis_rate(static_cast<std::size_t>(m.num_axes()), T(0)),
        joint_point(static_cast<std::size_t>(m.num_joints()), Vec3<T>::Zero()) {}

  /// ground_T_body of every body (ground is the identity).
  std::vector<rigid_transform<T>> body_pose;
  /// Per axis (model::axis_offset order): unit direction in ground and +-df/dq.
  std::vector<Vec3<T>> axis_direction;
  std::vector<T> axis_rate;
  /// Per joint: the point of ground all its rotation axes pass through.
  std::vector<Vec3<T>> joint_point;
};

/// Poses of all bodies and joint axes at the full coordinate vector q (size
/// model.num_coordinates(); dependent coordinates are used as given: call
/// model.apply_couplers(q) first to enforce the couplers).
template <Scalar T>
void forward_kinematics(const model& m, kinematics_workspace<T>& ws, const VecX<T>& q) {
  MBK_EXPECTS(q.size() == m.num_coordinates(), "q size", q.size(), "expected model.num_coordinates()");
  MBK_EXPECTS(static_cast<index_t>(ws.body_pose.size()) == m.num_bodies(), "workspace", ws.body_pose.size(),
              "expected a workspace made for this model");
  ws.body_pose[0] = rigid_transform<T>::identity();
  for (const index_t j : m.joint_order()) {
    const joint& jt = m.joints()[static_cast<std::size_t>(j)];
    const tree_joint& t = m.tree(j);
    const index_t first = m.axis_offset(j);
    // ground_T_F, then P_T_C(q) = [R, p] built axis by axis; each rotation axis's direction in
    // P is R_before * a_k (R_before = the rotations applied before it).
    const rigid_transform<T> ground_T_F = ws.body_pose[static_cast<std::size_t>(t.parent)] * t.parent_T_F.cast<T>();
    Mat3<T> R = Mat3<T>::Identity();
    Vec3<T> p = Vec3<T>::Zero();
    for (std::size_t k = 0; k < jt.axes.size(); ++k) {
      const transform_axis& a = jt.axes[k];
      const T x = a.coordinate >= 0 ? q[a.coordinate] : T(0);
      const function_value<T> f = a.function.evaluate(x);
      const Vec3<T> dir = a.direction.cast<T>();
      const std::size_t slot = static_cast<std::size_t>(first) + k;
      ws.axis_rate[slot] = a.coordinate >= 0 ? (t.reversed ? T(-1) * f.slope : f.slope) : T(0);
      if (a.kind == axis_kind::rotation) {
        ws.axis_direction[slot] = R * dir;  // in P for now
        R = R * axis_angle_rotation<T>(dir, f.value);
      } else {
        ws.axis_direction[slot] = dir;
        p += f.value * dir;
      }
    }
    const rigid_transform<T> P_T_C{R, p};
    rigid_transform<T> ground_T_M, ground_T_P;
    if (!t.reversed) {
      ground_T_M = ground_T_F * P_T_C;
      ground_T_P = ground_T_F;
    } else {
      ground_T_M = ground_T_F * P_T_C.inverse();
      ground_T_P = ground_T_M;
    }
    // The rotations turn about C's origin, p in P.
    ws.joint_point[static_cast<std::size_t>(j)] = ground_T_P * p;
    for (std::size_t k = 0; k < jt.axes.size(); ++k) {
      auto& w = ws.axis_direction[static_cast<std::size_t>(first) + k];
      w = ground_T_P.R * w;
    }
    ws.body_pose[static_cast<std::size_t>(t.child)] = ground_T_M * t.M_T_child.cast<T>();
  }
}

/// Position in ground of the point `location` (body frame) of body b.
template <Scalar T>
[[nodiscard]] Vec3<T> station_position(const kinematics_workspace<T>& ws, index_t b, const Vector3d& location) {
  return ws.body_pose[static_cast<std::size_t>(b)] * location.cast<T>();
}

/// Calls visit(coordinate, column) for every joint axis that moves the ground point x fixed on
/// body b, where column is that axis's contribution to d x / d q[coordinate] (several axes may
/// contribute to one coordinate). Requires forward_kinematics() on ws.
template <Scalar T, class Visitor>
void for_each_station_jacobian_term(const model& m, const kinematics_workspace<T>& ws, index_t b, const Vec3<T>& x,
                                    Visitor&& visit) {
  while (b != 0) {
    const index_t j = m.parent_joint(b);
    const joint& jt = m.joints()[static_cast<std::size_t>(j)];
    const index_t first = m.axis_offset(j);
    const Vec3<T> lever = x - ws.joint_point[static_cast<std::size_t>(j)];
    for (std::size_t k = 0; k < jt.axes.size(); ++k) {
      const transform_axis& a = jt.axes[k];
      if (a.coordinate < 0) continue;
      const std::size_t slot = static_cast<std::size_t>(first) + k;
      const Vec3<T>& w = ws.axis_direction[slot];
      if (a.kind == axis_kind::rotation)
        visit(a.coordinate, Vec3<T>(ws.axis_rate[slot] * w.cross(lever)));
      else
        visit(a.coordinate, Vec3<T>(ws.axis_rate[slot] * w));
    }
    b = m.tree(j).parent;
  }
}

/// d x / d q (3 x num_coordinates) of the point `location` of body b, every coordinate treated as
/// independent (chain through the couplers yourself, or use the IK problem). J is overwritten.
template <Scalar T>
void station_jacobian(const model& m, const kinematics_workspace<T>& ws, index_t b, const Vector3d& location,
                      MatX<T>& J) {
  J.setZero(3, m.num_coordinates());
  const Vec3<T> x = station_position(ws, b, location);
  for_each_station_jacobian_term(m, ws, b, x, [&](index_t c, const Vec3<T>& col) { J.col(c) += col; });
}

/// Positions in ground of all model markers (markers x 3, row-major) after forward_kinematics().
template <Scalar T>
void marker_positions(const model& m, const kinematics_workspace<T>& ws, RowsX3<T>& out) {
  out.resize(m.num_markers(), 3);
  for (index_t i = 0; i < m.num_markers(); ++i) {
    const marker& mk = m.markers()[static_cast<std::size_t>(i)];
    out.row(i) = station_position(ws, mk.body, mk.location).transpose();
  }
}

}  // namespace mbk::kinematics
