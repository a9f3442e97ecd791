#pragma once
// The measurements of a body mesh (method.md section 7): the circumferences, lengths, volume,
// weight and segment masses of a definitions table, on any mesh of the body model it was
// planned for. Model/data split: make_plan() resolves the definitions once against the model's
// rest mesh (vertex and joint indices, the faces each circumference and each cut looks at);
// measure() then evaluates them on a posed mesh with a reusable workspace.
//
// Per measurement:
//   circumference: the plane through the point with the normal along the segment; among the
//     loops of the section of the plan's face subset, the one nearest_loop() designates (the
//     smallest around the point); the tape measure reading is the perimeter of the loop's convex
//     hull in the plane, loop_m the loop's own perimeter. If the subset yields no loop around the
//     point, the whole mesh is sliced.
//   length: the distance between the two points.
//   volume and segments: the mesh is cut along the boundary planes in turn (each at the loop
//     region around its joint, capped on both sides: mesh/split.hpp), the closed parts are the
//     connected components, and each segment is the part containing its point. The volume is
//     the sum of the parts (that of the uncut mesh to rounding).
//   weight: estimate_weight() on the volume and the height length, or the subject's stature when
//     the options give it (weight_options::known_stature_m; weight.hpp). Segment masses:
//     body_fat model, the tissue density x the segment volume (the gas volume removed from the
//     gas segment, the lungs being in the torso); other models, the effective density (weight /
//     volume) x the segment volume. Segment inertias about their centres of mass are the
//     uniform-density solid's scaled to the segment's mass.

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mbk/anthropometry/body_point.hpp"
#include "mbk/anthropometry/definitions.hpp"
#include "mbk/anthropometry/weight.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/polyline.hpp"
#include "mbk/mesh/slice.hpp"
#include "mbk/mesh/split.hpp"
#include "mbk/mesh/topology.hpp"
#include "mbk/mesh/triangle_mesh.hpp"

namespace mbk::anthropometry {

/// The definitions resolved against one body model.
struct plan {
  definitions defs;
  index_t vertex_count = 0, face_count = 0, joint_count = 0;
  struct circumference {
    std::string name;
    resolved_point through;
    index_t axis_from, axis_to;
    std::vector<index_t> faces;  ///< empty: all
    std::vector<index_t> vertices{};  ///< the vertices of `faces`, each once
  };
  struct length {
    std::string name;
    resolved_point a, b;
  };
  struct boundary {
    std::string name;
    index_t joint, axis_from, axis_to, lateral_from;
    double lateral_weight;
    std::vector<index_t> faces;
    std::vector<index_t> vertices{};       ///< the vertices of `faces`, each once
    std::vector<char> overlaps{};          ///< per earlier boundary: do their face subsets share a face
    index_t turn_from = -1, turn_to = -1;  ///< the axis the normal turns against (-1: none)
    double rest_angle = 0;                 ///< angle (rad) between the two axes in the rest pose
  };
  struct segment {
    std::string name;
    index_t vertex;
  };
  std::vector<circumference> circumferences;
  std::vector<length> lengths;
  std::vector<boundary> boundaries;
  std::vector<segment> segments;
  std::vector<index_t> torso, left_arm, right_arm;  ///< segment indices
  index_t height = -1;       ///< length index
  index_t gas_segment = -1;  ///< segment index, -1 none
  /// The faces that no boundary cut sees (outside every boundary's subset) united once: they are
  /// never cut, so per call only the faces of the subsets and those the cuts append are united.
  mesh::fixed_face_union uncut;
};

namespace detail {
/// Faces with a vertex within radius of centre (all faces when radius <= 0).
template <mesh::PointRange V, mesh::TriangleRange F>
[[nodiscard]] std::vector<index_t> faces_near(const V& vertices, const F& faces, const Vector3d& centre, double radius) {
  std::vector<index_t> out;
  if (!(radius > 0)) return out;
  for (index_t f = 0; f < mesh::count_of(faces); ++f)
    for (index_t v : mesh::triangle_at(faces, f))
      if ((mesh::point_at<double>(vertices, v) - centre).norm() <= radius) {
        out.push_back(f);
        break;
      }
  return out;
}
/// The angle (rad) between two vectors, NaN when one is zero or not finite.
[[nodiscard]] inline double angle_between(const Vector3d& a, const Vector3d& b) {
  if (!(a.norm() > 0 && b.norm() > 0) || !a.allFinite() || !b.allFinite()) return missing();
  return std::atan2(a.cross(b).norm(), a.dot(b));
}
/// The normal of a boundary plane on posed joints (definitions.hpp, boundary_def): the segment
/// axis plus the lateral term, or the segment axis turned with the joint towards the other axis
/// by half the change of their angle from the rest pose. NaN when an axis is degenerate.
template <class JointAt, class Boundary>
[[nodiscard]] Vector3d boundary_normal(const Boundary& b, JointAt joint) {
  const Vector3d axis = joint(b.axis_to) - joint(b.axis_from);
  if (!(axis.norm() > 0) || !axis.allFinite()) return Vector3d::Constant(missing());
  const Vector3d a = axis.normalized();
  if (b.lateral_from >= 0) return a + b.lateral_weight * (joint(b.joint) - joint(b.lateral_from)).normalized();
  if (b.turn_from < 0) return a;
  const Vector3d other = joint(b.turn_to) - joint(b.turn_from);
  const double alpha = angle_between(a, other);
  if (!std::isfinite(alpha)) return Vector3d::Constant(missing());
  const Vector3d across = other - other.dot(a) * a;  // towards the other axis, square to a
  // Axes (nearly) parallel: the plane of the two axes is undefined, but then the turn is at
  // most half the rest angle, which the turning plane exists to follow, not to create.
  if (!(across.norm() > 1e-12 * other.norm())) return a;
  const double half_turn = (alpha - b.rest_angle) / 2;
  return std::cos(half_turn) * a + std::sin(half_turn) * across.normalized();
}
/// The vertices of the listed faces, each once, in increasing order.
template <mesh::TriangleRange F>
[[nodiscard]] std::vector<index_t> vertices_of(const F& faces, const std::vector<index_t>& subset, index_t vertex_count) {
  std::vector<char> used(static_cast<std::size_t>(vertex_count), 0);
  for (index_t f : subset)
    for (index_t v : mesh::triangle_at(faces, f)) used[static_cast<std::size_t>(v)] = 1;
  std::vector<index_t> out;
  for (index_t v = 0; v < vertex_count; ++v)
    if (used[static_cast<std::size_t>(v)]) out.push_back(v);
  return out;
}
/// The region around `centre` that a section's loop around it needs: faces within 1.5 x the
/// largest distance from `centre` of that loop in the rest pose plus 2 cm (the loop moves and
/// grows a little in a pose), at most `radius`. The definitions' radii are generous (they must
/// hold any model's loop); this keeps a slice from scanning a whole trunk for a wrist. A posed
/// loop that leaves the subset is no loss: measure() then slices the whole mesh. Without a closed
/// loop around the point in the rest pose the subset is kept as it is.
template <mesh::PointRange V, mesh::TriangleRange F>
[[nodiscard]] std::vector<index_t> tightened_faces(const V& vertices, const F& faces, std::vector<index_t> subset,
                                                   const Vector3d& centre, const Vector3d& normal, double radius) {
  if (subset.empty() || !(normal.norm() > 0) || !normal.allFinite()) return subset;
  mesh::plane_section<double> section;
  mesh::slice(vertices, faces, mesh::plane<double>(centre, normal.normalized()), section, subset);
  const index_t loop = mesh::nearest_loop(section, centre);
  if (loop < 0 || mesh::loop_winding_number(section.loop(loop), centre, section.normal) == 0) return subset;
  double reach = 0;
  for (const auto& x : section.loop(loop)) reach = std::max(reach, (x - centre).norm());
  const double tight = 1.5 * reach + 0.02;
  return tight < radius ? faces_near(vertices, faces, centre, tight) : subset;
}
[[nodiscard]] inline index_t find_name(const std::vector<std::string>& names, const std::string& n) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<index_t>(i);
  return -1;
}
}  // namespace detail

/// Resolves the definitions against a model: its joint and landmark names, rest vertices, faces
/// and rest joints. Throws mbk::invalid_argument for an unknown name or an inconsistent table.
template <mesh::PointRange RestVertices, mesh::TriangleRange Faces, mesh::PointRange RestJoints>
[[nodiscard]] plan make_plan(const definitions& defs, const model_names& names, const RestVertices& rest_v,
                             const Faces& faces, const RestJoints& rest_j) {
  plan p;
  p.defs = defs;
  p.vertex_count = mesh::count_of(rest_v);
  p.face_count = mesh::count_of(faces);
  p.joint_count = mesh::count_of(rest_j);
  MBK_EXPECTS(static_cast<index_t>(names.joints.size()) == p.joint_count, "joint names", names.joints.size(),
              "expected one name per rest joint");
  const Vector3d up = defs.up.normalized();
  auto joint = [&](const std::string& n) {
    const index_t j = names.joint(n);
    MBK_EXPECTS(j >= 0, "joint", n, "expected a joint of the body model");
    return j;
  };
  auto rest_joint = [&](index_t j) { return mesh::point_at<double>(rest_j, j); };
  for (const auto& c : defs.circumferences) {
    plan::circumference pc{c.name, resolve(c.through, names, rest_v, rest_j, up), joint(c.axis_from), joint(c.axis_to), {}};
    const Vector3d point = pc.through.evaluate(rest_v, rest_j);
    pc.faces = detail::tightened_faces(rest_v, faces, detail::faces_near(rest_v, faces, point, c.region_radius_m), point,
                                       rest_joint(pc.axis_to) - rest_joint(pc.axis_from), c.region_radius_m);
    pc.vertices = detail::vertices_of(faces, pc.faces, p.vertex_count);
    p.circumferences.push_back(std::move(pc));
  }
  for (const auto& l : defs.lengths)
    p.lengths.push_back({l.name, resolve(l.a, names, rest_v, rest_j, up), resolve(l.b, names, rest_v, rest_j, up)});
  for (const auto& b : defs.boundaries) {
    plan::boundary pb{b.name,           joint(b.joint), joint(b.axis_from), joint(b.axis_to),
                      b.lateral_from.empty() ? index_t{-1} : joint(b.lateral_from), b.lateral_weight, {}};
    if (!b.turn_from.empty()) {
      MBK_EXPECTS(pb.lateral_from < 0, "boundary", b.name, "expected either a lateral axis or a turning axis, not both");
      pb.turn_from = joint(b.turn_from);
      pb.turn_to = joint(b.turn_to);
      pb.rest_angle = detail::angle_between(rest_joint(pb.axis_to) - rest_joint(pb.axis_from),
                                            rest_joint(pb.turn_to) - rest_joint(pb.turn_from));
      MBK_EXPECTS(std::isfinite(pb.rest_angle), "boundary", b.name, "expected non-degenerate axes in the rest pose");
    }
    pb.faces = detail::tightened_faces(rest_v, faces, detail::faces_near(rest_v, faces, rest_joint(pb.joint), b.region_radius_m),
                                       rest_joint(pb.joint), detail::boundary_normal(pb, rest_joint), b.region_radius_m);
    pb.vertices = detail::vertices_of(faces, pb.faces, p.vertex_count);
    for (const auto& earlier : p.boundaries) {  // both subsets are sorted
      std::vector<index_t> common;
      std::set_intersection(pb.faces.begin(), pb.faces.end(), earlier.faces.begin(), earlier.faces.end(),
                            std::back_inserter(common));
      pb.overlaps.push_back(!common.empty() || pb.faces.empty() || earlier.faces.empty() ? 1 : 0);
    }
    p.boundaries.push_back(std::move(pb));
  }
  for (const auto& s : defs.segments) {
    const resolved_point r = resolve(s.inside, names, rest_v, rest_j, up);
    index_t v = r.vertices.size() == 1 && r.segments.empty() ? r.vertices.front() : -1;
    if (v < 0) {  // the rest vertex nearest to the point
      const Vector3d x = r.evaluate(rest_v, rest_j);
      double best = std::numeric_limits<double>::infinity();
      for (index_t i = 0; i < p.vertex_count; ++i) {
        const double d = (mesh::point_at<double>(rest_v, i) - x).squaredNorm();
        if (d < best) best = d, v = i;
      }
    }
    p.segments.push_back({s.name, v});
  }
  std::vector<std::string> segment_names;
  for (const auto& s : p.segments) segment_names.push_back(s.name);
  auto segments_of = [&](const std::vector<std::string>& list, const char* what) {
    std::vector<index_t> out;
    for (const auto& n : list) {
      const index_t i = detail::find_name(segment_names, n);
      MBK_EXPECTS(i >= 0, what, n, "expected a segment of the definitions");
      out.push_back(i);
    }
    return out;
  };
  p.torso = segments_of(defs.torso, "torso segment");
  p.left_arm = segments_of(defs.left_arm, "left arm segment");
  p.right_arm = segments_of(defs.right_arm, "right arm segment");
  std::vector<std::string> length_names;
  for (const auto& l : p.lengths) length_names.push_back(l.name);
  p.height = detail::find_name(length_names, defs.height);
  MBK_EXPECTS(p.height >= 0, "height length", defs.height, "expected a length of the definitions");
  p.gas_segment = defs.gas_segment.empty() ? -1 : detail::find_name(segment_names, defs.gas_segment);
  std::vector<index_t> cut_faces;  // those of every subset; all faces when a subset is the whole mesh
  for (const auto& b : p.boundaries) {
    if (b.faces.empty()) {
      cut_faces.resize(static_cast<std::size_t>(p.face_count));
      std::iota(cut_faces.begin(), cut_faces.end(), index_t{0});
      break;
    }
    cut_faces.insert(cut_faces.end(), b.faces.begin(), b.faces.end());
  }
  std::sort(cut_faces.begin(), cut_faces.end());
  cut_faces.erase(std::unique(cut_faces.begin(), cut_faces.end()), cut_faces.end());
  p.uncut = mesh::unite_fixed_faces(faces, p.vertex_count, cut_faces);
  return p;
}

struct circumference_value {
  std::string name;
  double tape_m = missing();  ///< convex-hull perimeter in the plane
  double loop_m = missing();  ///< perimeter of the loop itself
  Vector3d point = Vector3d::Constant(missing()), normal = Vector3d::Constant(missing());
  bool ok = false;
};

struct length_value {
  std::string name;
  double m = missing();
};

struct segment_value {
  std::string name;
  double volume_m3 = missing();
  double mass_kg = missing();
  Vector3d centre_of_mass = Vector3d::Constant(missing());
  Matrix3d inertia_kg_m2 = Matrix3d::Constant(missing());  ///< about the centre of mass
  bool ok = false;
};

struct measurements {
  std::vector<circumference_value> circumferences;
  std::vector<length_value> lengths;
  double volume_m3 = missing();
  double height_m = missing();
  weight_estimate weight;
  std::vector<segment_value> segments;
  double torso_kg = missing(), left_arm_kg = missing(), right_arm_kg = missing();
  double unassigned_volume_m3 = 0;  ///< parts that no segment point lies in (a cut that failed)
  std::vector<std::string> warnings;

  [[nodiscard]] const circumference_value* circumference(const std::string& name) const {
    for (const auto& c : circumferences)
      if (c.name == name) return &c;
    return nullptr;
  }
  [[nodiscard]] double length(const std::string& name) const {
    for (const auto& l : lengths)
      if (l.name == name) return l.m;
    return missing();
  }
  [[nodiscard]] const segment_value* segment(const std::string& name) const {
    for (const auto& s : segments)
      if (s.name == name) return &s;
    return nullptr;
  }
};

/// Buffers of measure(), reused across calls.
struct measure_workspace {
  mesh::triangle_mesh<double> mesh;
  mesh::plane_section<double> section;
  std::vector<index_t> faces;  ///< a boundary's face subset plus the faces earlier cuts appended
  std::vector<index_t> vertices;  ///< their vertices (the subset's plus those earlier cuts appended)
  /// Where each boundary cut's appended faces and vertices begin, and whether it cut the whole
  /// mesh (a fallback whose pieces can lie outside its subset).
  struct cut_range {
    index_t first_face, first_vertex;
    bool whole_mesh;
  };
  std::vector<cut_range> appended;
  mesh::mesh_components components;
};

/// Measures a posed mesh of the plan's model: vertices and faces (the model's topology, closed),
/// joints (posed joint centres, in the model's joint order).
template <mesh::PointRange Vertices, mesh::TriangleRange Faces, mesh::PointRange Joints>
[[nodiscard]] measurements measure(const plan& p, const Vertices& vertices, const Faces& faces, const Joints& joints,
                                   const weight_options& weight_opt, measure_workspace& ws) {
  MBK_EXPECTS(mesh::count_of(vertices) == p.vertex_count, "vertices", mesh::count_of(vertices),
              "expected the plan's vertex count");
  MBK_EXPECTS(mesh::count_of(faces) == p.face_count, "faces", mesh::count_of(faces), "expected the plan's face count");
  MBK_EXPECTS(mesh::count_of(joints) == p.joint_count, "joints", mesh::count_of(joints), "expected the plan's joint count");
  measurements out;
  auto joint = [&](index_t j) { return mesh::point_at<double>(joints, j); };

  // A double copy of the mesh: sliced as it is for the circumferences, then cut for the segments.
  ws.mesh.vertices.resize(static_cast<std::size_t>(p.vertex_count));
  for (index_t v = 0; v < p.vertex_count; ++v) ws.mesh.vertices[static_cast<std::size_t>(v)] = mesh::point_at<double>(vertices, v);
  ws.mesh.faces.resize(static_cast<std::size_t>(mesh::count_of(faces)));
  for (index_t f = 0; f < mesh::count_of(faces); ++f) ws.mesh.faces[static_cast<std::size_t>(f)] = mesh::triangle_at(faces, f);
  const auto& mv = ws.mesh.vertices;
  const auto& mf = ws.mesh.faces;

  // Circumferences on the uncut mesh.
  for (const auto& c : p.circumferences) {
    circumference_value cv;
    cv.name = c.name;
    cv.point = c.through.evaluate(vertices, joints);
    const Vector3d axis = joint(c.axis_to) - joint(c.axis_from);
    if (!(axis.norm() > 0) || !cv.point.allFinite()) {
      out.warnings.push_back(c.name + " circumference: degenerate plane");
      out.circumferences.push_back(cv);
      continue;
    }
    cv.normal = axis.normalized();
    const mesh::plane<double> pl(cv.point, cv.normal);
    index_t loop = -1;
    if (!c.faces.empty()) {
      mesh::slice(mv, mf, pl, ws.section, std::span<const index_t>(c.faces), std::span<const index_t>(c.vertices));
      loop = mesh::nearest_loop(ws.section, cv.point);
      if (loop >= 0 && mesh::loop_winding_number(ws.section.loop(loop), cv.point, cv.normal) == 0) loop = -1;
    }
    if (loop < 0) {  // no loop around the point in the subset: the whole mesh
      mesh::slice(mv, mf, pl, ws.section);
      loop = mesh::nearest_loop(ws.section, cv.point);
    }
    if (loop >= 0) {
      cv.tape_m = mesh::convex_hull_perimeter(ws.section.loop(loop), cv.normal);
      cv.loop_m = mesh::loop_perimeter(ws.section.loop(loop));
      cv.ok = true;
    } else {
      out.warnings.push_back(c.name + " circumference: the plane misses the mesh");
    }
    out.circumferences.push_back(cv);
  }
  for (const auto& l : p.lengths)
    out.lengths.push_back({l.name, (l.a.evaluate(vertices, joints) - l.b.evaluate(vertices, joints)).norm()});
  out.height_m = out.lengths[static_cast<std::size_t>(p.height)].m;

  // Segments: cut along each boundary, then the closed parts.
  ws.appended.clear();
  bool whole_mesh_cut = false;  // a fallback cut may have cut any face
  for (std::size_t i = 0; i < p.boundaries.size(); ++i) {
    const auto& b = p.boundaries[i];
    const Vector3d centre = joint(b.joint);
    const Vector3d n = detail::boundary_normal(b, joint);
    measure_workspace::cut_range appended{ws.mesh.face_count(), ws.mesh.vertex_count(), false};
    if (!(n.norm() > 0) || !n.allFinite() || !centre.allFinite()) {
      out.warnings.push_back(b.name + " boundary: degenerate plane");
      ws.appended.push_back(appended);
      continue;
    }
    const mesh::plane<double> pl(centre, n);
    // The plan's subset holds faces of the uncut mesh; an earlier cut nearby replaced some of
    // them by pieces and caps appended after the original faces, which the subset must see too
    // (without them a loop crossing an earlier cut's faces would not close): those of the
    // earlier cuts whose subsets share faces with this one, and of any that cut the whole mesh.
    ws.faces.assign(b.faces.begin(), b.faces.end());
    ws.vertices.assign(b.vertices.begin(), b.vertices.end());
    if (!ws.faces.empty())
      for (std::size_t j = 0; j < i; ++j) {
        const auto& r = ws.appended[j];
        if (!r.whole_mesh && !b.overlaps[j]) continue;
        const auto& next = j + 1 < i ? ws.appended[j + 1] : appended;
        for (index_t f = r.first_face; f < next.first_face; ++f) ws.faces.push_back(f);
        for (index_t v = r.first_vertex; v < next.first_vertex; ++v) ws.vertices.push_back(v);
      }
    // Only the loop around the joint is cut. In a pose the section around the joint can be
    // larger than in the rest pose the subset was chosen on and leave it (an open chain there):
    // then the whole mesh is cut, as the circumferences fall back to it.
    const auto selection = mesh::cut_selection<double>::around(centre);
    auto st = mesh::cut_in_place(ws.mesh, pl, selection, ws.section, std::span<const index_t>(ws.faces),
                                 std::span<const index_t>(ws.vertices));
    if (st == mesh::mesh_status::empty && !ws.faces.empty()) {
      st = mesh::cut_in_place(ws.mesh, pl, selection, ws.section);
      appended.whole_mesh = whole_mesh_cut = true;
    }
    if (st != mesh::mesh_status::ok) out.warnings.push_back(b.name + " boundary: " + mesh::to_string(st));
    ws.appended.push_back(appended);
  }
  if (whole_mesh_cut) {
    mesh::connected_components(ws.mesh.faces, ws.mesh.vertex_count(), ws.components);
  } else {
    mesh::connected_components(ws.mesh.faces, ws.mesh.vertex_count(), p.uncut, ws.components);
  }
  const auto& comp = ws.components;
  const auto parts = mesh::mass_properties_by_label(ws.mesh.vertices, ws.mesh.faces, comp.face_component, comp.count);
  out.volume_m3 = 0;
  for (const auto& part : parts) out.volume_m3 += part.volume;
  out.weight = estimate_weight(out.volume_m3, std::isfinite(weight_opt.known_stature_m) ? weight_opt.known_stature_m : out.height_m,
                               weight_opt);

  // Map segments to parts; a part claimed by two segments means a cut did not separate them.
  std::vector<index_t> claims(static_cast<std::size_t>(comp.count), 0);
  std::vector<index_t> part_of(p.segments.size(), -1);
  for (std::size_t s = 0; s < p.segments.size(); ++s) {
    part_of[s] = comp.vertex_component[static_cast<std::size_t>(p.segments[s].vertex)];
    if (part_of[s] >= 0) ++claims[static_cast<std::size_t>(part_of[s])];
  }
  for (index_t c = 0; c < comp.count; ++c)
    if (claims[static_cast<std::size_t>(c)] == 0) out.unassigned_volume_m3 += parts[static_cast<std::size_t>(c)].volume;
  const bool fat = weight_opt.model == weight_model::body_fat;
  const double density = fat ? out.weight.tissue_density_kg_m3 : out.weight.density_kg_m3;
  for (std::size_t s = 0; s < p.segments.size(); ++s) {
    segment_value sv;
    sv.name = p.segments[s].name;
    const index_t c = part_of[s];
    if (c >= 0 && claims[static_cast<std::size_t>(c)] == 1) {
      const auto& part = parts[static_cast<std::size_t>(c)];
      sv.volume_m3 = part.volume;
      const double gas = fat && static_cast<index_t>(s) == p.gas_segment ? out.weight.gas_volume_m3 : 0.0;
      sv.mass_kg = density * (part.volume - gas);
      sv.centre_of_mass = part.centroid;
      sv.inertia_kg_m2 = part.inertia(sv.mass_kg / part.volume);
      sv.ok = std::isfinite(sv.mass_kg);
    } else {
      out.warnings.push_back(sv.name + " segment: not separated from " +
                             (c >= 0 ? std::to_string(claims[static_cast<std::size_t>(c)] - 1) + " other segment(s)"
                                     : std::string("the mesh")));
    }
    out.segments.push_back(sv);
  }
  auto sum = [&](const std::vector<index_t>& list) {
    double m = 0;
    for (index_t s : list) m += out.segments[static_cast<std::size_t>(s)].mass_kg;  // NaN if any is missing
    return m;
  };
  out.torso_kg = sum(p.torso);
  out.left_arm_kg = sum(p.left_arm);
  out.right_arm_kg = sum(p.right_arm);
  return out;
}

}  // namespace mbk::anthropometry
