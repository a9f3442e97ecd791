#pragma once
// Random skeletal models for property tests: a random tree of bodies joined by every joint type,
// custom joints with random axes driven by random functions (linear, polynomial, spline,
// constant), some joints defined against the tree (reversed), random offsets and markers.
// Each body b > 0 hangs from tree_parent[b] < b.

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinematics/model.hpp"
#include "support/random.hpp"

namespace mbk::test {

struct random_model_info {
  kinematics::model_definition def;
  std::vector<index_t> tree_parent;  // per body (ground: -1)
  std::vector<bool> defined_reversed;  // per joint: P on the tree child
  std::vector<index_t> joint_of_body;  // joint whose tree child is the body
};

inline kinematics::rigid_transform<double> random_offset(std::mt19937& rng, double reach = 0.3) {
  return kinematics::offset_transform<double>(random_vector(rng, -reach, reach), random_vector(rng, -M_PI, M_PI));
}

inline kinematics::coordinate_function random_function(std::mt19937& rng) {
  using kinematics::coordinate_function;
  switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
    case 0: return coordinate_function::identity();
    case 1: return coordinate_function::linear(uniform(rng, -2, 2), uniform(rng, -0.5, 0.5));
    case 2: return coordinate_function::polynomial({uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -0.2, 0.2)});
    default: {
      std::vector<double> x, y;
      double xi = -2.0;
      const int n = std::uniform_int_distribution<int>(2, 8)(rng);
      for (int i = 0; i < n; ++i) {
        x.push_back(xi);
        y.push_back(uniform(rng, -0.5, 0.5));
        xi += uniform(rng, 0.3, 1.2);
      }
      return coordinate_function::spline(x, y).scaled(uniform(rng, 0.5, 1.5));
    }
  }
}

inline random_model_info random_model(std::mt19937& rng, int bodies, int markers_per_body = 2) {
  using namespace kinematics;
  random_model_info info;
  auto& d = info.def;
  info.tree_parent.assign(static_cast<std::size_t>(bodies) + 1, -1);
  info.joint_of_body.assign(static_cast<std::size_t>(bodies) + 1, -1);
  for (int b = 1; b <= bodies; ++b) {
    kinematics::body bd{"body" + std::to_string(b)};
    bd.mass = uniform(rng, 0.5, 10);
    d.add_body(bd);
  }
  for (int b = 1; b <= bodies; ++b) {
    const index_t parent = std::uniform_int_distribution<index_t>(0, b - 1)(rng);
    info.tree_parent[static_cast<std::size_t>(b)] = parent;
    const auto type = static_cast<joint_type>(std::uniform_int_distribution<int>(0, 8)(rng));
    joint jt;
    jt.name = "joint" + std::to_string(b);
    jt.type = type;
    const auto add_q = [&](int k) {
      coordinate c;
      c.name = jt.name + "_q" + std::to_string(k);
      c.default_value = uniform(rng, -0.5, 0.5);
      const index_t ci = d.add_coordinate(c);
      jt.coordinates.push_back(ci);
      return ci;
    };
    if (type == joint_type::custom) {
      const int nrot = std::uniform_int_distribution<int>(0, 3)(rng), ntrans = std::uniform_int_distribution<int>(0, 3)(rng);
      int k = 0;
      for (int i = 0; i < nrot + ntrans; ++i) {
        transform_axis a;
        a.kind = i < nrot ? axis_kind::rotation : axis_kind::translation;
        a.direction = random_vector(rng, -1, 1);
        if (uniform(rng, 0, 1) < 0.8) {
          // Reuse a coordinate of this joint sometimes (one coordinate driving several axes).
          a.coordinate = (!jt.coordinates.empty() && uniform(rng, 0, 1) < 0.3) ? jt.coordinates.front() : add_q(k++);
          a.function = random_function(rng);
        } else {
          a.coordinate = -1;
          a.function = coordinate_function::constant(uniform(rng, -0.4, 0.4));
        }
        jt.axes.push_back(a);
      }
    } else {
      const std::size_t nq = type == joint_type::weld ? 0
                             : type == joint_type::pin || type == joint_type::slider ? 1
                             : type == joint_type::universal                          ? 2
                             : type == joint_type::free                               ? 6
                                                                                      : 3;
      std::vector<index_t> qs;
      for (std::size_t k = 0; k < nq; ++k) qs.push_back(add_q(static_cast<int>(k)));
      jt.axes = joint_axes(type, qs);
    }
    const bool reversed = uniform(rng, 0, 1) < 0.3;
    jt.parent_body = reversed ? b : parent;
    jt.child_body = reversed ? parent : b;
    jt.parent_offset = random_offset(rng);
    jt.child_offset = random_offset(rng);
    info.defined_reversed.push_back(reversed);
    info.joint_of_body[static_cast<std::size_t>(b)] = d.add_joint(jt);
    for (int m = 0; m < markers_per_body; ++m)
      d.add_marker({"m" + std::to_string(b) + "_" + std::to_string(m), b, random_vector(rng, -0.2, 0.2), false});
  }
  return info;
}

/// Reference forward kinematics written independently of the library (Eigen::Isometry3d and
/// AngleAxisd): ground_T_body for every body.
inline std::vector<Eigen::Isometry3d> reference_body_poses(const random_model_info& info, const Eigen::VectorXd& q) {
  using namespace kinematics;
  const auto iso = [](const rigid_transform<double>& t) {
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    x.linear() = t.R;
    x.translation() = t.p;
    return x;
  };
  std::vector<Eigen::Isometry3d> pose(info.tree_parent.size(), Eigen::Isometry3d::Identity());
  for (std::size_t b = 1; b < info.tree_parent.size(); ++b) {
    const index_t j = info.joint_of_body[b];
    const joint& jt = info.def.joints[static_cast<std::size_t>(j)];
    Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (const auto& a : jt.axes) {
      const double v = a.function(a.coordinate >= 0 ? q[a.coordinate] : 0.0);
      if (a.kind == axis_kind::rotation)
        S.linear() = S.linear() * Eigen::AngleAxisd(v, a.direction.normalized()).toRotationMatrix();
      else
        t += v * a.direction.normalized();
    }
    S.translation() = t;
    const auto& parent = pose[static_cast<std::size_t>(info.tree_parent[b])];
    if (!info.defined_reversed[static_cast<std::size_t>(j)])
      pose[b] = parent * iso(jt.parent_offset) * S * iso(jt.child_offset).inverse();
    else
      pose[b] = parent * iso(jt.child_offset) * S.inverse() * iso(jt.parent_offset).inverse();
  }
  return pose;
}

/// Names of the model's markers, in model order.
inline std::vector<std::string> marker_names(const kinematics::model& m) {
  std::vector<std::string> n;
  for (const auto& mk : m.markers()) n.push_back(mk.name);
  return n;
}

/// Marker positions (markers x 3) of m at full coordinates q.
inline RowsX3<double> markers_at(const kinematics::model& m, const VecX<double>& q) {
  kinematics::kinematics_workspace<double> ws(m);
  kinematics::forward_kinematics(m, ws, q);
  RowsX3<double> x;
  kinematics::marker_positions(m, ws, x);
  return x;
}

}  // namespace mbk::test
