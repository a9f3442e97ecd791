#pragma once
// A skeletal model: a tree of rigid bodies joined by joints whose motion is a function of
// generalised coordinates, with markers fixed on the bodies and coordinate couplers
// (dependent = f(independent)). The semantics are OpenSim's (CustomJoint / SpatialTransform):
//
//   A joint connects a frame P fixed on its parent body (parent_offset = parent_T_P) to a frame
//   C fixed on its child body (child_offset = child_T_C). Its spatial transform is
//     P_T_C(q) = [ R1(f1) R2(f2) R3(f3),  f4 a4 + f5 a5 + f6 a6 ]
//   where Rk(fk) rotates by fk = function_k(q) about the unit axis a_k; the rotation axes are
//   applied in order, each about the frame left by the previous ones (intrinsic), and the
//   translation axes are expressed in P (Simbody's MobilizedBody::FunctionBased).
//   Pin (z), slider (x), universal (x then new y), planar (z, then x y), gimbal and ball
//   (X-Y-Z body-fixed), free (X-Y-Z body-fixed + x y z translation) and weld joints are the same
//   transform with identity functions on fixed axes (joint_axes()).
//
// The model is immutable once built (Pinocchio's Model): kinematics write into a separate
// workspace (forward_kinematics.hpp). Building validates the definition and orients the tree
// from ground: a joint whose child body is nearer ground than its parent body (OpenSim's
// `reverse`, or a 4.x joint listed against the tree) keeps its P_T_C(q) but is traversed
// inverted (tree_joint::reversed).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/kinematics/coordinate_function.hpp"
#include "mbk/kinematics/rigid_transform.hpp"

namespace mbk::kinematics {

/// How a coordinate is written to a motion file: rotational ones in degrees, the others as they
/// are (OpenSim converts only Rotational coordinates; Coupled ones stay in radians).
enum class motion_type { rotational, translational, coupled };

/// A rigid body. Mass properties are OpenSim's: mass (kg), mass_center in the body frame (m),
/// inertia (kg m^2) about the mass centre, expressed in the body frame.
struct body {
  std::string name;
  double mass = 0.0;
  Vector3d mass_center = Vector3d::Zero();
  Matrix3d inertia = Matrix3d::Zero();
};

struct coordinate {
  std::string name;
  motion_type motion = motion_type::rotational;
  double default_value = 0.0;
  double range_min = -std::numeric_limits<double>::infinity();
  double range_max = std::numeric_limits<double>::infinity();
  bool clamped = false;  ///< the range is a hard bound (IK keeps the coordinate inside it)
  bool locked = false;   ///< held at default_value
};

enum class axis_kind { rotation, translation };

/// One axis of a joint's spatial transform: a rotation about, or a translation along,
/// `direction` (unit length after building) by function(q[coordinate]); coordinate -1 means the
/// function of no coordinate (evaluated at 0: a fixed offset).
struct transform_axis {
  axis_kind kind = axis_kind::rotation;
  Vector3d direction = Vector3d::UnitZ();
  index_t coordinate = -1;
  coordinate_function function = coordinate_function::identity();
};

enum class joint_type { custom, pin, slider, universal, planar, gimbal, ball, free, weld };

struct joint {
  std::string name;
  joint_type type = joint_type::custom;
  index_t parent_body = 0;
  rigid_transform<double> parent_offset;  ///< parent_T_P
  index_t child_body = 0;
  rigid_transform<double> child_offset;  ///< child_T_C
  /// Rotations in the order they apply, then translations (at most 3 of each).
  std::vector<transform_axis> axes;
  /// The coordinates this joint owns, in the joint's order.
  std::vector<index_t> coordinates;
};

/// A point fixed on a body (location in the body frame). `fixed` is OpenSim's flag for marker
/// placement: a fixed marker is not moved to the static trial.
struct marker {
  std::string name;
  index_t body = 0;
  Vector3d location = Vector3d::Zero();
  bool fixed = false;
};

/// q[dependent] = function(q[independent]) (OpenSim's CoordinateCouplerConstraint, with its
/// scale_factor folded into the function).
struct coordinate_coupler {
  std::string name;
  index_t dependent = -1;
  index_t independent = -1;
  coordinate_function function = coordinate_function::identity();
};

/// Axes of the standard joints on the given coordinates (Simbody's mobilizer definitions).
/// custom and weld take no coordinates here (custom joints list their axes themselves).
[[nodiscard]] inline std::vector<transform_axis> joint_axes(joint_type type, const std::vector<index_t>& q) {
  const auto rot = [](const Vector3d& a, index_t c) {
    return transform_axis{axis_kind::rotation, a, c, coordinate_function::identity()};
  };
  const auto trans = [](const Vector3d& a, index_t c) {
    return transform_axis{axis_kind::translation, a, c, coordinate_function::identity()};
  };
  const Vector3d x = Vector3d::UnitX(), y = Vector3d::UnitY(), z = Vector3d::UnitZ();
  std::size_t expected = 0;
  switch (type) {
    case joint_type::custom: expected = q.size(); break;
    case joint_type::weld: expected = 0; break;
    case joint_type::pin:
    case joint_type::slider: expected = 1; break;
    case joint_type::universal: expected = 2; break;
    case joint_type::planar:
    case joint_type::gimbal:
    case joint_type::ball: expected = 3; break;
    case joint_type::free: expected = 6; break;
  }
  MBK_EXPECTS(q.size() == expected, "joint coordinates", q.size(), "expected as many as the joint type has");
  switch (type) {
    case joint_type::custom:
    case joint_type::weld: return {};
    case joint_type::pin: return {rot(z, q[0])};
    case joint_type::slider: return {trans(x, q[0])};
    case joint_type::universal: return {rot(x, q[0]), rot(y, q[1])};
    case joint_type::planar: return {rot(z, q[0]), trans(x, q[1]), trans(y, q[2])};
    case joint_type::gimbal:
    case joint_type::ball: return {rot(x, q[0]), rot(y, q[1]), rot(z, q[2])};
    case joint_type::free: return {rot(x, q[0]), rot(y, q[1]), rot(z, q[2]), trans(x, q[3]), trans(y, q[4]), trans(z, q[5])};
  }
  return {};
}

/// Everything a model is made of, as plain data; model(definition) validates it. Body 0 is
/// ground.
struct model_definition {
  std::string name = "model";
  std::vector<body> bodies{body{"ground"}};
  std::vector<coordinate> coordinates;
  std::vector<joint> joints;
  std::vector<marker> markers;
  std::vector<coordinate_coupler> couplers;

  index_t add_body(body b) { return append(bodies, std::move(b)); }
  index_t add_coordinate(coordinate c) { return append(coordinates, std::move(c)); }
  index_t add_joint(joint j) { return append(joints, std::move(j)); }
  index_t add_marker(marker m) { return append(markers, std::move(m)); }
  index_t add_coupler(coordinate_coupler c) { return append(couplers, std::move(c)); }

 private:
  template <class Item>
  static index_t append(std::vector<Item>& items, Item item) {
    items.push_back(std::move(item));
    return static_cast<index_t>(items.size()) - 1;
  }
};

/// A joint as the tree traverses it, from the body nearer ground (parent) to the other (child):
/// ground_T_child = ground_T_parent * parent_T_F * F_T_M(q) * M_T_child, where
/// F_T_M = P_T_C(q) for a forward joint and P_T_C(q)^-1 for a reversed one. The joint's axes are
/// expressed in P, which is F (forward) or M (reversed).
struct tree_joint {
  index_t parent = 0;
  index_t child = 0;
  bool reversed = false;
  rigid_transform<double> parent_T_F;
  rigid_transform<double> M_T_child;
};

namespace detail {
template <class Item>
std::optional<index_t> find_by_name(const std::vector<Item>& items, std::string_view name) {
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<index_t>(i);
  return std::nullopt;
}
template <class Item>
void expect_unique_names(const std::vector<Item>& items, std::string_view what) {
  std::vector<std::string_view> names;
  names.reserve(items.size());
  for (const auto& item : items) {
    MBK_EXPECTS(!item.name.empty(), std::string(what) + " name", "\"\"", "expected a non-empty name");
    names.push_back(item.name);
  }
  std::sort(names.begin(), names.end());
  const auto dup = std::adjacent_find(names.begin(), names.end());
  MBK_EXPECTS(dup == names.end(), std::string(what) + " name", dup == names.end() ? std::string() : std::string(*dup),
              "expected unique names");
}
inline bool valid_index(index_t i, std::size_t n) { return i >= 0 && static_cast<std::size_t>(i) < n; }
}  // namespace detail

class model {
 public:
  /// Validates the definition (unique names, indices in range, unit axes, one tree rooted at
  /// ground, acyclic couplers) and orients the tree. Throws mbk::invalid_argument naming the
  /// offending element.
  explicit model(model_definition definition) : def_(std::move(definition)) {
    validate_and_normalise();
    build_tree();
    order_couplers();
  }

  [[nodiscard]] const std::string& name() const noexcept { return def_.name; }
  [[nodiscard]] const model_definition& definition() const noexcept { return def_; }
  [[nodiscard]] const std::vector<body>& bodies() const noexcept { return def_.bodies; }
  [[nodiscard]] const std::vector<coordinate>& coordinates() const noexcept { return def_.coordinates; }
  [[nodiscard]] const std::vector<joint>& joints() const noexcept { return def_.joints; }
  [[nodiscard]] const std::vector<marker>& markers() const noexcept { return def_.markers; }
  [[nodiscard]] const std::vector<coordinate_coupler>& couplers() const noexcept { return def_.couplers; }

  [[nodiscard]] index_t num_bodies() const noexcept { return static_cast<index_t>(def_.bodies.size()); }
  [[nodiscard]] index_t num_coordinates() const noexcept { return static_cast<index_t>(def_.coordinates.size()); }
  [[nodiscard]] index_t num_joints() const noexcept { return static_cast<index_t>(def_.joints.size()); }
  [[nodiscard]] index_t num_markers() const noexcept { return static_cast<index_t>(def_.markers.size()); }

  [[nodiscard]] std::optional<index_t> find_body(std::string_view n) const { return detail::find_by_name(def_.bodies, n); }
  [[nodiscard]] std::optional<index_t> find_coordinate(std::string_view n) const {
    return detail::find_by_name(def_.coordinates, n);
  }
  [[nodiscard]] std::optional<index_t> find_joint(std::string_view n) const { return detail::find_by_name(def_.joints, n); }
  [[nodiscard]] std::optional<index_t> find_marker(std::string_view n) const { return detail::find_by_name(def_.markers, n); }

  /// Joints in an order where every joint comes after the joint of its parent body.
  [[nodiscard]] const std::vector<index_t>& joint_order() const noexcept { return joint_order_; }
  /// How joint j is traversed from ground.
  [[nodiscard]] const tree_joint& tree(index_t j) const { return tree_[static_cast<std::size_t>(j)]; }
  /// The joint whose tree child is body b (-1 for ground).
  [[nodiscard]] index_t parent_joint(index_t b) const { return parent_joint_[static_cast<std::size_t>(b)]; }
  /// Index of the first axis of joint j in the model-wide list of axes (workspaces store one
  /// entry per axis).
  [[nodiscard]] index_t axis_offset(index_t j) const { return axis_offset_[static_cast<std::size_t>(j)]; }
  [[nodiscard]] index_t num_axes() const noexcept { return axis_offset_.empty() ? 0 : axis_offset_.back(); }
  /// The joint owning coordinate c.
  [[nodiscard]] index_t coordinate_joint(index_t c) const { return coordinate_joint_[static_cast<std::size_t>(c)]; }
  /// Couplers in an order where a coupler comes after those that set its independent coordinate.
  [[nodiscard]] const std::vector<index_t>& coupler_order() const noexcept { return coupler_order_; }
  /// The coupler whose dependent coordinate is c, -1 when c is not dependent.
  [[nodiscard]] index_t coupler_of(index_t c) const { return coupler_of_[static_cast<std::size_t>(c)]; }

  /// Default value of every coordinate, dependent coordinates set by their couplers.
  [[nodiscard]] VecX<double> default_coordinates() const {
    VecX<double> q(num_coordinates());
    for (index_t i = 0; i < q.size(); ++i) q[i] = def_.coordinates[static_cast<std::size_t>(i)].default_value;
    apply_couplers(q);
    return q;
  }

  /// Sets every dependent coordinate from its independent one, in dependency order.
  template <Scalar T>
  void apply_couplers(VecX<T>& q) const {
    for (const index_t k : coupler_order_) {
      const auto& c = def_.couplers[static_cast<std::size_t>(k)];
      q[c.dependent] = c.function(q[c.independent]);
    }
  }

  /// The same model with another marker set (e.g. read from a marker-set file or placed on a
  /// static trial).
  [[nodiscard]] model with_markers(std::vector<marker> markers) const {
    model_definition d = def_;
    d.markers = std::move(markers);
    return model(std::move(d));
  }

 private:
  void validate_and_normalise() {
    auto& d = def_;
    MBK_EXPECTS(!d.bodies.empty() && d.bodies[0].name == "ground", "bodies[0]",
                d.bodies.empty() ? std::string() : d.bodies[0].name, "expected ground first");
    detail::expect_unique_names(d.bodies, "body");
    detail::expect_unique_names(d.coordinates, "coordinate");
    detail::expect_unique_names(d.joints, "joint");
    detail::expect_unique_names(d.markers, "marker");
    const std::size_t nb = d.bodies.size(), nq = d.coordinates.size();
    for (const auto& c : d.coordinates) {
      MBK_EXPECTS(std::isfinite(c.default_value), "coordinate " + c.name + " default", c.default_value,
                  "expected a finite value");
      MBK_EXPECTS(!(c.range_min > c.range_max), "coordinate " + c.name + " range", c.range_min,
                  "expected range min <= max");
    }
    coordinate_joint_.assign(nq, -1);
    axis_offset_.assign(1, 0);
    for (std::size_t j = 0; j < d.joints.size(); ++j) {
      auto& jt = d.joints[j];
      const std::string where = "joint " + jt.name;
      MBK_EXPECTS(detail::valid_index(jt.parent_body, nb), where + " parent body", jt.parent_body, "expected a body index");
      MBK_EXPECTS(detail::valid_index(jt.child_body, nb), where + " child body", jt.child_body, "expected a body index");
      MBK_EXPECTS(jt.parent_body != jt.child_body, where + " bodies", jt.child_body, "expected two different bodies");
      for (const index_t c : jt.coordinates) {
        MBK_EXPECTS(detail::valid_index(c, nq), where + " coordinate", c, "expected a coordinate index");
        MBK_EXPECTS(coordinate_joint_[static_cast<std::size_t>(c)] < 0, where + " coordinate",
                    d.coordinates[static_cast<std::size_t>(c)].name, "expected a coordinate owned by one joint only");
        coordinate_joint_[static_cast<std::size_t>(c)] = static_cast<index_t>(j);
      }
      int rotations = 0, translations = 0;
      bool translation_seen = false;
      for (auto& a : jt.axes) {
        const double len = a.direction.norm();
        MBK_EXPECTS(std::isfinite(len) && len > 1e-12, where + " axis", len, "expected a non-zero direction");
        a.direction /= len;
        if (a.kind == axis_kind::rotation) {
          MBK_EXPECTS(!translation_seen, where + " axes", "rotation after translation",
                      "expected rotations before translations");
          ++rotations;
        } else {
          translation_seen = true;
          ++translations;
        }
        if (a.coordinate >= 0) {
          MBK_EXPECTS(std::find(jt.coordinates.begin(), jt.coordinates.end(), a.coordinate) != jt.coordinates.end(),
                      where + " axis coordinate", a.coordinate, "expected one of the joint's own coordinates");
        }
      }
      MBK_EXPECTS(rotations <= 3 && translations <= 3, where + " axes", jt.axes.size(),
                  "expected at most 3 rotation and 3 translation axes");
      axis_offset_.push_back(axis_offset_.back() + static_cast<index_t>(jt.axes.size()));
    }
    for (const auto& m : d.markers)
      MBK_EXPECTS(detail::valid_index(m.body, nb), "marker " + m.name + " body", m.body, "expected a body index");
  }

  // Orients every joint from ground outwards (breadth first) and checks that the joints form one
  // tree: each body other than ground is reached by exactly one joint.
  void build_tree() {
    const auto& d = def_;
    const std::size_t nb = d.bodies.size(), nj = d.joints.size();
    parent_joint_.assign(nb, -1);
    tree_.assign(nj, tree_joint{});
    std::vector<bool> reached(nb, false), used(nj, false);
    reached[0] = true;
    std::vector<index_t> frontier{0};
    joint_order_.clear();
    while (!frontier.empty()) {
      std::vector<index_t> next;
      for (const index_t b : frontier) {
        for (std::size_t j = 0; j < nj; ++j) {
          if (used[j]) continue;
          const auto& jt = d.joints[j];
          if (jt.parent_body != b && jt.child_body != b) continue;
          const bool reversed = jt.child_body == b;
          const index_t other = reversed ? jt.parent_body : jt.child_body;
          MBK_EXPECTS(!reached[static_cast<std::size_t>(other)], "joint " + jt.name,
                      d.bodies[static_cast<std::size_t>(other)].name,
                      "expected a tree: this body is already connected to ground by another joint");
          used[j] = true;
          reached[static_cast<std::size_t>(other)] = true;
          tree_joint& t = tree_[j];
          t.parent = b;
          t.child = other;
          t.reversed = reversed;
          t.parent_T_F = reversed ? jt.child_offset : jt.parent_offset;
          t.M_T_child = (reversed ? jt.parent_offset : jt.child_offset).inverse();
          parent_joint_[static_cast<std::size_t>(other)] = static_cast<index_t>(j);
          joint_order_.push_back(static_cast<index_t>(j));
          next.push_back(other);
        }
      }
      frontier = std::move(next);
    }
    for (std::size_t b = 1; b < nb; ++b)
      MBK_EXPECTS(reached[b], "body " + d.bodies[b].name, "unconnected", "expected a joint path to ground");
    for (std::size_t j = 0; j < nj; ++j)
      MBK_EXPECTS(used[j], "joint " + d.joints[j].name, "unconnected", "expected a joint path to ground");
  }

  void order_couplers() {
    const auto& d = def_;
    const std::size_t nq = d.coordinates.size(), nc = d.couplers.size();
    coupler_of_.assign(nq, -1);
    for (std::size_t k = 0; k < nc; ++k) {
      const auto& c = d.couplers[k];
      const std::string where = "coupler " + c.name;
      MBK_EXPECTS(detail::valid_index(c.dependent, nq), where + " dependent", c.dependent, "expected a coordinate index");
      MBK_EXPECTS(detail::valid_index(c.independent, nq), where + " independent", c.independent,
                  "expected a coordinate index");
      MBK_EXPECTS(c.dependent != c.independent, where, c.dependent, "expected different coordinates");
      MBK_EXPECTS(coupler_of_[static_cast<std::size_t>(c.dependent)] < 0, where + " dependent",
                  d.coordinates[static_cast<std::size_t>(c.dependent)].name,
                  "expected a coordinate made dependent by one coupler only");
      coupler_of_[static_cast<std::size_t>(c.dependent)] = static_cast<index_t>(k);
    }
    // Depth-first: a coupler is placed after the coupler (if any) of its independent coordinate.
    coupler_order_.clear();
    std::vector<int> state(nc, 0);  // 0 unvisited, 1 in progress, 2 placed
    for (std::size_t k0 = 0; k0 < nc; ++k0) {
      std::vector<std::size_t> chain;
      std::size_t k = k0;
      while (state[k] == 0) {
        state[k] = 1;
        chain.push_back(k);
        const index_t up = coupler_of_[static_cast<std::size_t>(d.couplers[k].independent)];
        if (up < 0) break;
        k = static_cast<std::size_t>(up);
        MBK_EXPECTS(state[k] != 1, "coupler " + d.couplers[k].name, "cycle", "expected acyclic couplers");
      }
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        state[*it] = 2;
        coupler_order_.push_back(static_cast<index_t>(*it));
      }
    }
  }

  model_definition def_;
  std::vector<tree_joint> tree_;
  std::vector<index_t> joint_order_;
  std::vector<index_t> parent_joint_;
  std::vector<index_t> axis_offset_;
  std::vector<index_t> coordinate_joint_;
  std::vector<index_t> coupler_order_;
  std::vector<index_t> coupler_of_;
};

/// The model with `markers` attached: a marker of the same name is replaced, the others are added
/// (OpenSim's Model::updateMarkerSet).
[[nodiscard]] inline model attach_markers(const model& m, const std::vector<marker>& markers) {
  std::vector<marker> all = m.markers();
  for (const auto& mk : markers) {
    const auto same = std::find_if(all.begin(), all.end(), [&](const marker& old) { return old.name == mk.name; });
    if (same != all.end())
      *same = mk;
    else
      all.push_back(mk);
  }
  return m.with_markers(std::move(all));
}

}  // namespace mbk::kinematics
