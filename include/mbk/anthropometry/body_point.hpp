#pragma once
// Points of a body model that measurements refer to (landmarks, joint centres, points along a
// segment), as data: a body_point is described by names and fractions, resolved once against a
// model's rest mesh (vertex indices, joint indices), then evaluated on any posed mesh of that
// model. A point is the mean of its terms; each term is
//   - a vertex index (SMPL-X's head top 8976, ...),
//   - a named landmark vertex of the model,
//   - a point on a joint-to-joint segment, from + t (to - from) (t = 0: the joint itself; t > 1
//     extrapolates beyond `to`),
//   - the highest or lowest rest-mesh vertex (along the model's up axis) within a radius of a
//     joint or landmark: the top of the head, the sole under the heel, the top of the shoulder.

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/concepts.hpp"

namespace mbk::anthropometry {

struct point_term {
  enum class kind { vertex, landmark, segment, extreme_vertex };
  kind type = kind::segment;
  index_t vertex = -1;     ///< vertex
  std::string from, to;    ///< landmark: from; segment: from, to; extreme_vertex: from (joint or landmark)
  double t = 0;            ///< segment
  double radius_m = 0;     ///< extreme_vertex
  double direction = 1;    ///< extreme_vertex: +1 highest, -1 lowest
};

struct body_point {
  std::vector<point_term> terms;  ///< the point is their mean
};

[[nodiscard]] inline body_point at_vertex(index_t v) { return {{{point_term::kind::vertex, v, {}, {}, 0, 0, 1}}}; }
[[nodiscard]] inline body_point at_landmark(std::string name) {
  return {{{point_term::kind::landmark, -1, std::move(name), {}, 0, 0, 1}}};
}
[[nodiscard]] inline body_point at_joint(const std::string& joint) {
  return {{{point_term::kind::segment, -1, joint, joint, 0, 0, 1}}};
}
/// from + t (to - from), joints by name.
[[nodiscard]] inline body_point on_segment(std::string from, std::string to, double t) {
  return {{{point_term::kind::segment, -1, std::move(from), std::move(to), t, 0, 1}}};
}
/// The highest rest vertex within radius_m of the joint or landmark `near`.
[[nodiscard]] inline body_point highest_near(std::string near, double radius_m) {
  return {{{point_term::kind::extreme_vertex, -1, std::move(near), {}, 0, radius_m, 1}}};
}
/// The lowest rest vertex within radius_m of the joint or landmark `near`.
[[nodiscard]] inline body_point lowest_near(std::string near, double radius_m) {
  return {{{point_term::kind::extreme_vertex, -1, std::move(near), {}, 0, radius_m, -1}}};
}
/// The mean of several points.
[[nodiscard]] inline body_point mean_of(std::initializer_list<body_point> points) {
  body_point p;
  for (const auto& q : points) p.terms.insert(p.terms.end(), q.terms.begin(), q.terms.end());
  return p;
}

/// A body_point resolved against one model: the mean of `vertices` (posed mesh) and of the
/// segment points joint[from] + t (joint[to] - joint[from]).
struct resolved_point {
  std::vector<index_t> vertices;
  struct segment_term {
    index_t from, to;
    double t;
  };
  std::vector<segment_term> segments;

  [[nodiscard]] std::size_t size() const noexcept { return vertices.size() + segments.size(); }

  template <class Vertices, class Joints>
  [[nodiscard]] Vector3d evaluate(const Vertices& v, const Joints& j) const {
    Vector3d sum = Vector3d::Zero();
    for (index_t i : vertices) sum += mesh::point_at<double>(v, i);
    for (const auto& s : segments) {
      const Vector3d a = mesh::point_at<double>(j, s.from), b = mesh::point_at<double>(j, s.to);
      sum += a + s.t * (b - a);
    }
    return sum / static_cast<double>(size());
  }
};

/// What a body_point is resolved against: names of the joints and landmarks, the rest mesh and
/// rest joints, and the model's up axis (for highest / lowest).
struct model_names {
  std::vector<std::string> joints;
  std::vector<std::pair<std::string, index_t>> landmarks;  ///< name, vertex

  [[nodiscard]] index_t joint(const std::string& name) const {
    for (std::size_t i = 0; i < joints.size(); ++i)
      if (joints[i] == name) return static_cast<index_t>(i);
    return -1;
  }
  [[nodiscard]] index_t landmark(const std::string& name) const {
    for (const auto& [n, v] : landmarks)
      if (n == name) return v;
    return -1;
  }
};

/// Resolves p on the rest mesh (vertices rest_v, joints rest_j). Throws mbk::invalid_argument
/// naming an unknown joint or landmark, an out-of-range vertex, or an extreme with no vertex in
/// its radius.
template <mesh::PointRange RestVertices, mesh::PointRange RestJoints>
[[nodiscard]] resolved_point resolve(const body_point& p, const model_names& names, const RestVertices& rest_v,
                                     const RestJoints& rest_j, const Vector3d& up) {
  MBK_EXPECTS(!p.terms.empty(), "body_point", "empty", "expected at least one term");
  const index_t nv = mesh::count_of(rest_v), nj = mesh::count_of(rest_j);
  auto joint = [&](const std::string& n) {
    const index_t j = names.joint(n);
    MBK_EXPECTS(j >= 0 && j < nj, "joint", n, "expected a joint of the body model");
    return j;
  };
  resolved_point r;
  for (const auto& t : p.terms) {
    switch (t.type) {
      case point_term::kind::vertex:
        MBK_EXPECTS(t.vertex >= 0 && t.vertex < nv, "vertex", t.vertex, "expected a vertex index of the body model");
        r.vertices.push_back(t.vertex);
        break;
      case point_term::kind::landmark: {
        const index_t v = names.landmark(t.from);
        MBK_EXPECTS(v >= 0 && v < nv, "landmark", t.from, "expected a landmark of the body model");
        r.vertices.push_back(v);
        break;
      }
      case point_term::kind::segment: r.segments.push_back({joint(t.from), joint(t.to), t.t}); break;
      case point_term::kind::extreme_vertex: {
        Vector3d centre;
        if (const index_t j = names.joint(t.from); j >= 0 && j < nj) {
          centre = mesh::point_at<double>(rest_j, j);
        } else {
          const index_t v = names.landmark(t.from);
          MBK_EXPECTS(v >= 0 && v < nv, "joint or landmark", t.from, "expected a joint or landmark of the body model");
          centre = mesh::point_at<double>(rest_v, v);
        }
        index_t best = -1;
        double best_h = 0;
        for (index_t v = 0; v < nv; ++v) {
          const Vector3d x = mesh::point_at<double>(rest_v, v);
          if ((x - centre).norm() > t.radius_m) continue;
          const double h = t.direction * up.dot(x);
          if (best < 0 || h > best_h) best = v, best_h = h;
        }
        MBK_EXPECTS(best >= 0, "extreme vertex near " + t.from, t.radius_m, "expected a rest vertex within the radius");
        r.vertices.push_back(best);
        break;
      }
    }
  }
  return r;
}

}  // namespace mbk::anthropometry
