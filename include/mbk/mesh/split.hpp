#pragma once
// Splitting a closed mesh by planes into closed parts, for segment volumes (a forearm is the part
// of the arm between the elbow and wrist planes).
//
// cut_by_plane() cuts the surface along loops of the plane section (all of them, or the region a
// point designates, see nearest_loop) and closes both sides: each crossed face is replaced by its
// pieces on either side (a triangle and a quadrilateral split in two), each crossing point is
// duplicated so that the sides share no vertex, and each cut region (an outer loop with the holes
// inside it) gets two caps, one per side with opposite orientation, triangulated by ear clipping
// (polygon_triangulation.hpp). The result is one mesh whose connected components are the closed
// parts; a loop that separates the surface (any loop of a genus-0 body) makes two of them.
//
// The caps lie in the plane and their boundary is exactly the cut loops, so the parts' volumes,
// centroids and inertias are exact (mass_properties' sums) and sum to the whole's to rounding.
// Because an ear-clipped cap stays inside the section (a fan of a concave loop would not), a
// later plane that crosses it cuts it like any other part of the surface: split_by_planes()
// applies planes one after another.

#include <algorithm>
#include <span>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/result.hpp"
#include "mbk/mesh/concepts.hpp"
#include "mbk/mesh/plane.hpp"
#include "mbk/mesh/polygon_triangulation.hpp"
#include "mbk/mesh/slice.hpp"
#include "mbk/mesh/topology.hpp"
#include "mbk/mesh/triangle_mesh.hpp"

namespace mbk::mesh {

/// A connected planar region of a section: an outer loop (counter-clockwise around the normal)
/// and the holes directly inside it (clockwise). loops[0] is the outer loop.
struct section_region {
  std::vector<index_t> loops;
};

/// The regions of a section: each hole is assigned to the smallest outer loop around it (islands
/// inside holes are regions of their own).
template <class T>
[[nodiscard]] std::vector<section_region> section_regions(const plane_section<T>& section) {
  using S = accumulator_t<T>;
  using std::abs;
  const index_t n = section.loop_count();
  std::vector<S> area(static_cast<std::size_t>(n));
  for (index_t i = 0; i < n; ++i) area[static_cast<std::size_t>(i)] = S(loop_signed_area(section.loop(i), section.normal));
  std::vector<section_region> regions;
  std::vector<index_t> region_of(static_cast<std::size_t>(n), -1);
  for (index_t i = 0; i < n; ++i)
    if (!(area[static_cast<std::size_t>(i)] < S(0))) {
      region_of[static_cast<std::size_t>(i)] = static_cast<index_t>(regions.size());
      regions.push_back({{i}});
    }
  for (index_t h = 0; h < n; ++h) {
    if (!(area[static_cast<std::size_t>(h)] < S(0))) continue;
    const auto probe = section.loop(h)[0];
    index_t parent = -1;
    for (index_t o = 0; o < n; ++o) {
      if (area[static_cast<std::size_t>(o)] < S(0) || loop_winding_number(section.loop(o), probe, section.normal) == 0)
        continue;
      if (parent < 0 || area[static_cast<std::size_t>(o)] < area[static_cast<std::size_t>(parent)]) parent = o;
    }
    if (parent >= 0) {
      regions[static_cast<std::size_t>(region_of[static_cast<std::size_t>(parent)])].loops.push_back(h);
    } else {  // a hole in nothing (not from a closed mesh): capped on its own
      regions.push_back({{h}});
    }
  }
  return regions;
}

/// Which loops of the section cut_by_plane() cuts along.
template <class T>
struct cut_selection {
  bool all_loops = true;
  /// When !all_loops: the region (outer loop and its holes) of nearest_loop(section, near).
  Vec3<T> near = Vec3<T>::Zero();
  /// When !all_loops: only a loop around near's projection (non-zero winding number) qualifies;
  /// without one nothing is cut (status empty) instead of cutting the loop closest to near.
  bool around_only = false;

  [[nodiscard]] static cut_selection all() { return {}; }
  [[nodiscard]] static cut_selection nearest_to(const Vec3<T>& point) { return {false, point, false}; }
  [[nodiscard]] static cut_selection around(const Vec3<T>& point) { return {false, point, true}; }
};

/// Cuts `mesh` in place along the selected loops of its section by the plane and closes both
/// sides. Original vertices keep their indices and the crossing points are appended (below
/// copy, then above copy, for each point of the cut loops); each cut face is replaced by one of
/// its pieces and the other pieces and the caps are appended, so the faces of the mesh that are
/// not cut keep their indices too. `face_subset` (empty: all faces) restricts the section to
/// those faces (e.g. the faces around one joint, so that a local cut does not scan the whole
/// mesh); loops leaving the subset are not cut. `section` is the caller's reusable buffer and holds
/// the section afterwards. Status: open_section when a loop of the section does not close (only
/// with the whole mesh: with a subset, leaving it is expected), non_manifold_edge from the
/// section, empty when the selection designates no loop (the plane misses the mesh, or with
/// cut_selection::around no closed loop winds around the point; nothing is cut).
/// `vertex_subset`, when not empty, lists every vertex of the face subset (slice()'s fast form).
template <class T>
mesh_status cut_in_place(triangle_mesh<T>& mesh, const plane<T>& pl, const cut_selection<T>& selection,
                         plane_section<T>& section, std::span<const index_t> face_subset = {},
                         std::span<const index_t> vertex_subset = {}) {
  using S = accumulator_t<T>;
  if (face_subset.empty()) {
    slice(mesh.vertices, mesh.faces, pl, section);
  } else {
    slice(mesh.vertices, mesh.faces, pl, section, face_subset, vertex_subset);
  }
  const std::vector<section_region> all = section_regions(section);
  std::vector<section_region> regions;
  if (selection.all_loops) {
    regions = all;
  } else if (const index_t i = nearest_loop(section, selection.near);
             i >= 0 && (!selection.around_only || loop_winding_number(section.loop(i), selection.near, section.normal) != 0)) {
    for (const auto& r : all)
      if (std::find(r.loops.begin(), r.loops.end(), i) != r.loops.end()) regions.push_back(r);
  }
  mesh_status status = mesh_status::ok;
  if (section.status == mesh_status::non_manifold_edge || (section.status != mesh_status::ok && face_subset.empty()))
    status = section.status;
  else if (regions.empty())
    status = mesh_status::empty;

  // Section point k of a cut loop gets vertices below_copy[k] and below_copy[k] + 1 (above).
  std::vector<index_t> below_copy(section.points.size(), -1);
  std::vector<index_t> next_point(section.points.size(), -1);
  for (const auto& r : regions)
    for (index_t i : r.loops) {
      const auto [b, e] = section.loop_range(i);
      for (index_t k = b; k < e; ++k) {
        next_point[static_cast<std::size_t>(k)] = k + 1 < e ? k + 1 : b;
        below_copy[static_cast<std::size_t>(k)] = mesh.vertex_count();
        mesh.vertices.push_back(section.points[static_cast<std::size_t>(k)]);
        mesh.vertices.push_back(section.points[static_cast<std::size_t>(k)]);
      }
    }

  // The section's own classification of the vertices (recomputing it could round differently).
  const auto& distance = section.scratch.distance;
  auto above = [&](index_t v) { return !(distance[static_cast<std::size_t>(v)] < S(0)); };
  for (std::size_t k = 0; k < section.points.size(); ++k) {
    if (below_copy[k] < 0) continue;  // loop not selected
    const index_t f = section.faces[k];
    const auto t = mesh.faces[static_cast<std::size_t>(f)];
    // The segment of face f runs from point k to point k_next. The lone vertex a (alone on its
    // side), then b, c in the face's order.
    const index_t k_next = next_point[k];
    const bool up[3] = {above(t[0]), above(t[1]), above(t[2])};
    const int lone = up[0] != up[1] ? (up[0] != up[2] ? 0 : 1) : 2;
    const index_t a = t[static_cast<std::size_t>(lone)], b = t[static_cast<std::size_t>((lone + 1) % 3)],
                  c = t[static_cast<std::size_t>((lone + 2) % 3)];
    // Edge a -> b is below -> above (the segment's end) when a is below, else its start.
    const bool a_up = up[lone];
    const index_t ab = a_up ? static_cast<index_t>(k) : k_next, ca = a_up ? k_next : static_cast<index_t>(k);
    const auto copy = [&](index_t point, bool on_above) {
      return below_copy[static_cast<std::size_t>(point)] + (on_above ? 1 : 0);
    };
    mesh.faces[static_cast<std::size_t>(f)] = {a, copy(ab, a_up), copy(ca, a_up)};
    mesh.faces.push_back({copy(ab, !a_up), b, c});
    mesh.faces.push_back({copy(ab, !a_up), c, copy(ca, !a_up)});
  }

  // Caps: the region's triangles are counter-clockwise around the normal, so they face +normal,
  // outward for the part below; the part above gets them reversed.
  const plane_basis<S> basis(pl.normal.template cast<S>());
  std::vector<Vec2<S>> planar(section.points.size());
  std::vector<std::vector<index_t>> rings;
  for (const auto& r : regions) {
    rings.clear();
    for (index_t i : r.loops) {
      const auto [b, e] = section.loop_range(i);
      auto& ring = rings.emplace_back();
      for (index_t k = b; k < e; ++k) {
        ring.push_back(k);
        planar[static_cast<std::size_t>(k)] = basis.coordinates(section.points[static_cast<std::size_t>(k)].template cast<S>());
      }
    }
    for (const auto& tri : triangulate_polygon(planar, rings)) {
      const index_t a = below_copy[static_cast<std::size_t>(tri[0])], b = below_copy[static_cast<std::size_t>(tri[1])],
                    c = below_copy[static_cast<std::size_t>(tri[2])];
      mesh.faces.push_back({a, b, c});
      mesh.faces.push_back({a + 1, c + 1, b + 1});
    }
  }
  return status;
}

/// The mesh cut along the selected loops of its section by the plane, closed on both sides: a
/// copy of the input cut with cut_in_place (same numbering and statuses; with status empty the
/// value is the uncut mesh).
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] result<triangle_mesh<point_scalar_t<Vertices>>, mesh_status> cut_by_plane(
    const Vertices& vertices, const Faces& faces, const plane<point_scalar_t<Vertices>>& pl,
    const cut_selection<point_scalar_t<Vertices>>& selection = {}) {
  using T = point_scalar_t<Vertices>;
  result<triangle_mesh<T>, mesh_status> res;
  res.value = to_triangle_mesh(vertices, faces);
  plane_section<T> section;
  res.status = cut_in_place(res.value, pl, selection, section);
  return res;
}

/// The connected components of a mesh as separate meshes (vertices renumbered, unused ones
/// dropped), in the order of their first face.
template <class T>
[[nodiscard]] std::vector<triangle_mesh<T>> split_components(const triangle_mesh<T>& mesh) {
  const mesh_components comp = connected_components(mesh.faces, mesh.vertex_count());
  std::vector<triangle_mesh<T>> parts(static_cast<std::size_t>(comp.count));
  std::vector<index_t> renumber(mesh.vertices.size(), -1);
  std::vector<index_t> owner(mesh.vertices.size(), -1);
  for (index_t f = 0; f < mesh.face_count(); ++f) {
    const index_t c = comp.face_component[static_cast<std::size_t>(f)];
    auto& part = parts[static_cast<std::size_t>(c)];
    face_t nf{};
    for (std::size_t j = 0; j < 3; ++j) {
      const auto v = static_cast<std::size_t>(mesh.faces[static_cast<std::size_t>(f)][j]);
      if (owner[v] != c) {  // first use of v (a vertex belongs to one component only)
        owner[v] = c;
        renumber[v] = part.vertex_count();
        part.vertices.push_back(mesh.vertices[v]);
      }
      nf[j] = renumber[v];
    }
    part.faces.push_back(nf);
  }
  return parts;
}

/// The closed parts of a closed mesh cut by every plane in turn along all loops of each section.
/// The status is the first failing cut's (empty cuts, planes that miss the mesh, are not failures).
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] result<std::vector<triangle_mesh<point_scalar_t<Vertices>>>, mesh_status> split_by_planes(
    const Vertices& vertices, const Faces& faces, std::span<const plane<point_scalar_t<Vertices>>> planes) {
  using T = point_scalar_t<Vertices>;
  triangle_mesh<T> mesh = to_triangle_mesh(vertices, faces);
  result<std::vector<triangle_mesh<T>>, mesh_status> res;
  plane_section<T> section;
  for (const auto& pl : planes) {
    const mesh_status st = cut_in_place(mesh, pl, cut_selection<T>::all(), section);
    if (st != mesh_status::ok && st != mesh_status::empty) {
      res.status = st;
      return res;
    }
  }
  res.value = split_components(mesh);
  return res;
}

}  // namespace mbk::mesh
