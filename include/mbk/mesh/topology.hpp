#pragma once
// Topology of a triangle mesh: the closed-manifold check every volume computation relies on, and
// connected components (the parts a plane cut separates).
//
// A mesh encloses a solid, and the divergence theorem turns its volume integrals into surface
// sums, exactly when the surface is closed and consistently oriented:
//   - every undirected edge belongs to exactly two faces (no boundary, no fin of 3+ faces);
//   - the two faces traverse it in opposite directions (a consistent orientation);
//   - no face repeats a vertex and every index is in range.
// check_closed_manifold() tests these with one sort of the 3F half-edges (O(F log F)). It does not
// test vertex manifoldness (two cones touching at a vertex) nor self-intersection: neither changes
// the surface integrals, which stay exact for such meshes.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/concepts.hpp"

namespace mbk::mesh {

enum class mesh_status {
  ok,
  empty,                     ///< no faces
  index_out_of_range,        ///< a face refers to a vertex < 0 or >= the vertex count
  degenerate_face,           ///< a face repeats a vertex index
  boundary_edge,             ///< an edge with one face: the mesh is open
  non_manifold_edge,         ///< an edge shared by three faces or more
  inconsistent_orientation,  ///< two faces traverse an edge in the same direction
  open_section,              ///< a plane section does not close (the cut part of the mesh is open)
};

[[nodiscard]] inline const char* to_string(mesh_status s) noexcept {
  switch (s) {
    case mesh_status::ok: return "ok";
    case mesh_status::empty: return "empty mesh (no faces)";
    case mesh_status::index_out_of_range: return "a face refers to a vertex index out of range";
    case mesh_status::degenerate_face: return "a face repeats a vertex";
    case mesh_status::boundary_edge: return "open mesh: an edge belongs to one face only";
    case mesh_status::non_manifold_edge: return "non-manifold mesh: an edge belongs to three faces or more";
    case mesh_status::inconsistent_orientation: return "inconsistent orientation: two faces traverse an edge in the same direction";
    case mesh_status::open_section: return "a plane section does not close";
  }
  return "unknown mesh status";
}

/// What check_closed_manifold() found. status is the first failing rule in the order of the
/// enum; the counts are always complete, and first_edge / first_face locate one offending element.
struct manifold_report {
  mesh_status status = mesh_status::ok;
  index_t vertices = 0;  ///< distinct vertices referenced by faces
  index_t edges = 0;     ///< distinct undirected edges
  index_t faces = 0;
  index_t out_of_range_faces = 0;
  index_t degenerate_faces = 0;
  index_t boundary_edges = 0;
  index_t non_manifold_edges = 0;
  index_t misoriented_edges = 0;
  std::array<index_t, 2> first_edge{-1, -1};  ///< vertex indices of an offending edge
  index_t first_face = -1;                     ///< an offending face

  [[nodiscard]] bool ok() const noexcept { return status == mesh_status::ok; }
  /// V - E + F: 2 for a closed genus-0 surface (sphere, body), 0 for a torus, 2c for c spheres.
  [[nodiscard]] index_t euler_characteristic() const noexcept { return vertices - edges + faces; }
  /// One line for error messages: the status, the count and where.
  [[nodiscard]] std::string describe() const {
    std::string s = to_string(status);
    auto add_edge = [&](index_t n, const char* what) {
      s += " (" + std::to_string(n) + " " + what;
      if (first_edge[0] >= 0)
        s += ", first: vertices " + std::to_string(first_edge[0]) + "-" + std::to_string(first_edge[1]);
      if (first_face >= 0) s += " of face " + std::to_string(first_face);
      s += ")";
    };
    switch (status) {
      case mesh_status::index_out_of_range:
        s += " (" + std::to_string(out_of_range_faces) + " faces, first: face " + std::to_string(first_face) + ")";
        break;
      case mesh_status::degenerate_face:
        s += " (" + std::to_string(degenerate_faces) + " faces, first: face " + std::to_string(first_face) + ")";
        break;
      case mesh_status::boundary_edge: add_edge(boundary_edges, "boundary edges"); break;
      case mesh_status::non_manifold_edge: add_edge(non_manifold_edges, "non-manifold edges"); break;
      case mesh_status::inconsistent_orientation: add_edge(misoriented_edges, "misoriented edges"); break;
      default: break;
    }
    return s;
  }
};

/// Checks that faces (indices into a vertex array of vertex_count entries) form a closed,
/// edge-manifold, consistently oriented surface.
template <TriangleRange Faces>
[[nodiscard]] manifold_report check_closed_manifold(const Faces& faces, index_t vertex_count) {
  manifold_report rep;
  rep.faces = count_of(faces);
  if (rep.faces == 0) {
    rep.status = mesh_status::empty;
    return rep;
  }
  struct half_edge {
    index_t lo, hi, face;
    bool forward;  // traversed lo -> hi
  };
  std::vector<half_edge> half_edges;
  half_edges.reserve(static_cast<std::size_t>(3 * rep.faces));
  std::vector<bool> used(static_cast<std::size_t>(std::max<index_t>(vertex_count, 0)), false);
  for (index_t f = 0; f < rep.faces; ++f) {
    const auto t = triangle_at(faces, f);
    bool in_range = true;
    for (index_t v : t) in_range = in_range && v >= 0 && v < vertex_count;
    if (!in_range) {
      if (rep.out_of_range_faces++ == 0) rep.first_face = f;
      continue;
    }
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      if (rep.degenerate_faces++ == 0 && rep.out_of_range_faces == 0) rep.first_face = f;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const index_t a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      used[static_cast<std::size_t>(a)] = true;
      half_edges.push_back({std::min(a, b), std::max(a, b), f, a < b});
    }
  }
  rep.vertices = static_cast<index_t>(std::count(used.begin(), used.end(), true));
  std::sort(half_edges.begin(), half_edges.end(), [](const half_edge& x, const half_edge& y) {
    return x.lo != y.lo ? x.lo < y.lo : (x.hi != y.hi ? x.hi < y.hi : x.face < y.face);
  });

  // Scan the groups of half-edges of each undirected edge.
  std::array<index_t, 2> first_boundary{-1, -1}, first_fin{-1, -1}, first_misoriented{-1, -1};
  index_t boundary_face = -1, fin_face = -1, misoriented_face = -1;
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i + 1;
    while (j < half_edges.size() && half_edges[j].lo == half_edges[i].lo && half_edges[j].hi == half_edges[i].hi) ++j;
    ++rep.edges;
    const std::size_t n = j - i;
    const std::array<index_t, 2> edge{half_edges[i].lo, half_edges[i].hi};
    if (n == 1) {
      if (rep.boundary_edges++ == 0) first_boundary = edge, boundary_face = half_edges[i].face;
    } else if (n > 2) {
      if (rep.non_manifold_edges++ == 0) first_fin = edge, fin_face = half_edges[i].face;
    } else if (half_edges[i].forward == half_edges[i + 1].forward) {
      if (rep.misoriented_edges++ == 0) first_misoriented = edge, misoriented_face = half_edges[i + 1].face;
    }
    i = j;
  }

  if (rep.out_of_range_faces > 0) {
    rep.status = mesh_status::index_out_of_range;
  } else if (rep.degenerate_faces > 0) {
    rep.status = mesh_status::degenerate_face;
  } else if (rep.boundary_edges > 0) {
    rep.status = mesh_status::boundary_edge;
    rep.first_edge = first_boundary;
    rep.first_face = boundary_face;
  } else if (rep.non_manifold_edges > 0) {
    rep.status = mesh_status::non_manifold_edge;
    rep.first_edge = first_fin;
    rep.first_face = fin_face;
  } else if (rep.misoriented_edges > 0) {
    rep.status = mesh_status::inconsistent_orientation;
    rep.first_edge = first_misoriented;
    rep.first_face = misoriented_face;
  }
  return rep;
}

/// Connected components of the faces (two faces are connected when they share a vertex).
struct mesh_components {
  std::vector<index_t> face_component;    ///< component of each face, numbered by first face
  std::vector<index_t> vertex_component;  ///< component of each vertex, -1 for unused vertices
  index_t count = 0;
  std::vector<index_t> union_find;        ///< scratch of connected_components (kept for reuse)
};

namespace detail {
// Union-find over vertices with path halving; each face unites its three vertices; a root is
// the smallest vertex of its set, so parent[v] <= v throughout.
inline index_t find_root(std::vector<index_t>& parent, index_t v) {
  while (parent[static_cast<std::size_t>(v)] != v) {
    auto& p = parent[static_cast<std::size_t>(v)];
    p = parent[static_cast<std::size_t>(p)];
    v = p;
  }
  return v;
}
template <TriangleRange Faces>
void unite_face(std::vector<index_t>& parent, const Faces& faces, index_t f, index_t vertex_count) {
  const auto t = triangle_at(faces, f);
  for (index_t v : t) MBK_EXPECTS(v >= 0 && v < vertex_count, "face vertex index", v, "expected in [0, vertex_count)");
  const index_t a = find_root(parent, t[0]), b = find_root(parent, t[1]), c = find_root(parent, t[2]);
  const index_t root = std::min({a, b, c});
  parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(b)] = parent[static_cast<std::size_t>(c)] = root;
}
/// Flattens out.union_find (parent[v] = root of v: roots are smaller than the vertices below
/// them, so one pass in increasing order finds every parent already flat) and numbers the
/// components in the order of their first face.
template <TriangleRange Faces>
void number_components(const Faces& faces, index_t vertex_count, mesh_components& out) {
  auto& parent = out.union_find;
  const index_t nf = count_of(faces);
  for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = parent[static_cast<std::size_t>(parent[v])];
  // vertex_component doubles as the label of each root (-1: not yet numbered).
  out.count = 0;
  out.face_component.resize(static_cast<std::size_t>(nf));
  out.vertex_component.assign(static_cast<std::size_t>(vertex_count), -1);
  for (index_t f = 0; f < nf; ++f) {
    const auto root = static_cast<std::size_t>(parent[static_cast<std::size_t>(triangle_at(faces, f)[0])]);
    auto& l = out.vertex_component[root];
    if (l < 0) l = out.count++;
    out.face_component[static_cast<std::size_t>(f)] = l;
  }
  // Then every vertex takes its root's label (unused vertices are roots of their own, -1).
  for (std::size_t v = 0; v < parent.size(); ++v)
    out.vertex_component[v] = out.vertex_component[static_cast<std::size_t>(parent[v])];
}
}  // namespace detail

/// connected_components into `out`, reusing its buffers (no allocation once they are large
/// enough: the per-frame form for a mesh measured again and again).
template <TriangleRange Faces>
void connected_components(const Faces& faces, index_t vertex_count, mesh_components& out) {
  MBK_EXPECTS(vertex_count >= 0, "vertex_count", vertex_count, "expected >= 0");
  auto& parent = out.union_find;
  parent.resize(static_cast<std::size_t>(vertex_count));
  std::iota(parent.begin(), parent.end(), index_t{0});
  for (index_t f = 0; f < count_of(faces); ++f) detail::unite_face(parent, faces, f, vertex_count);
  detail::number_components(faces, vertex_count, out);
}

/// The vertices of a mesh united through the faces that stay fixed from frame to frame (e.g. all
/// but those a plane cut may replace), prepared once so that connected_components() per frame
/// unites only the others.
struct fixed_face_union {
  std::vector<index_t> root;         ///< per vertex of the prepared mesh: its set's smallest vertex
  std::vector<index_t> other_faces;  ///< the faces that are not fixed, increasing
  index_t face_count = 0;            ///< of the prepared mesh
};

/// The union of the faces of the mesh other than `changing_faces` (indices in [0, face count)).
template <TriangleRange Faces>
[[nodiscard]] fixed_face_union unite_fixed_faces(const Faces& faces, index_t vertex_count,
                                                 std::span<const index_t> changing_faces) {
  MBK_EXPECTS(vertex_count >= 0, "vertex_count", vertex_count, "expected >= 0");
  fixed_face_union u;
  u.face_count = count_of(faces);
  std::vector<char> changing(static_cast<std::size_t>(u.face_count), 0);
  for (index_t f : changing_faces) {
    MBK_EXPECTS(f >= 0 && f < u.face_count, "changing face", f, "expected in [0, face count)");
    changing[static_cast<std::size_t>(f)] = 1;
  }
  u.root.resize(static_cast<std::size_t>(vertex_count));
  std::iota(u.root.begin(), u.root.end(), index_t{0});
  for (index_t f = 0; f < u.face_count; ++f) {
    if (changing[static_cast<std::size_t>(f)]) {
      u.other_faces.push_back(f);
    } else {
      detail::unite_face(u.root, faces, f, vertex_count);
    }
  }
  for (std::size_t v = 0; v < u.root.size(); ++v) u.root[v] = u.root[static_cast<std::size_t>(u.root[v])];
  return u;
}

/// connected_components() of a mesh whose fixed faces (those of `fixed` not in its other_faces)
/// are as when `fixed` was prepared, the other faces changed and faces and vertices appended
/// after the prepared ones: the same result (the same numbering), uniting only the faces that
/// are not fixed.
template <TriangleRange Faces>
void connected_components(const Faces& faces, index_t vertex_count, const fixed_face_union& fixed, mesh_components& out) {
  const auto prepared = static_cast<index_t>(fixed.root.size());
  MBK_EXPECTS(vertex_count >= prepared, "vertex_count", vertex_count, "expected at least the prepared mesh's");
  MBK_EXPECTS(count_of(faces) >= fixed.face_count, "face count", count_of(faces), "expected at least the prepared mesh's");
  auto& parent = out.union_find;
  parent.resize(static_cast<std::size_t>(vertex_count));
  std::copy(fixed.root.begin(), fixed.root.end(), parent.begin());
  std::iota(parent.begin() + prepared, parent.end(), prepared);
  for (index_t f : fixed.other_faces) detail::unite_face(parent, faces, f, vertex_count);
  for (index_t f = fixed.face_count; f < count_of(faces); ++f) detail::unite_face(parent, faces, f, vertex_count);
  detail::number_components(faces, vertex_count, out);
}

template <TriangleRange Faces>
[[nodiscard]] mesh_components connected_components(const Faces& faces, index_t vertex_count) {
  mesh_components out;
  connected_components(faces, vertex_count, out);
  return out;
}

}  // namespace mbk::mesh
