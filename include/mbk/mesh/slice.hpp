#pragma once
// Sections of a closed triangle mesh by a plane: the closed polylines (loops) along which the
// plane cuts the surface. A circumference is the perimeter of one of them.
//
// Robustness: each vertex is classified once, as below (signed distance d < 0) or above
// (d >= 0: a vertex on the plane counts as above, a symbolic perturbation of the plane). An edge
// is crossed when its two ends differ, and its crossing point is computed from the (below, above)
// ordered pair, so the two faces sharing the edge get the bit-identical point and every loop of a
// closed mesh closes, whatever the vertices on the plane. Each crossed face holds one segment,
// from its edge traversed above -> below to its edge traversed below -> above; for faces
// counter-clockwise seen from outside this chains the segments into loops counter-clockwise
// around the plane normal for outer boundaries (clockwise for holes, e.g. the inner circle of a
// torus cut through its equator), so loop_signed_area(loop, normal) > 0 for a limb's section.
//
// Cost: one pass over the vertices (signed distances) and one over the faces, then a hash table
// over the crossed faces only. A plane_section is reused across calls without reallocating.

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <ranges>
#include <span>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/concepts.hpp"
#include "mbk/mesh/plane.hpp"
#include "mbk/mesh/polyline.hpp"
#include "mbk/mesh/topology.hpp"

namespace mbk::mesh {

/// The loops of a plane section, stored one after another, plus where each point comes from.
template <class T>
struct plane_section {
  using scalar_type = T;
  /// Loop points; loop i is points[loop_offsets[i] .. loop_offsets[i + 1]).
  std::vector<Vec3<T>> points;
  /// For each point, the mesh edge it lies on as {vertex below the plane, vertex above}.
  std::vector<std::array<index_t, 2>> edges;
  /// For each point k, the face holding the segment from point k to the next point of its loop.
  std::vector<index_t> faces;
  std::vector<index_t> loop_offsets{0};
  /// The normal of the cutting plane (loops turn counter-clockwise around it, holes clockwise).
  Vec3<T> normal = Vec3<T>::UnitZ();
  /// Chains of segments that do not close: they run into the boundary of an open mesh or of the
  /// face subset that was sliced. Their points are not stored.
  index_t open_chains = 0;
  /// ok; open_section when open_chains > 0; non_manifold_edge when an edge is crossed by more
  /// than two faces (the loops through it are then cut arbitrarily).
  mesh_status status = mesh_status::ok;

  [[nodiscard]] index_t loop_count() const noexcept { return static_cast<index_t>(loop_offsets.size()) - 1; }
  [[nodiscard]] std::span<const Vec3<T>> loop(index_t i) const {
    MBK_EXPECTS(i >= 0 && i < loop_count(), "loop index", i, "expected in [0, loop_count())");
    const auto b = static_cast<std::size_t>(loop_offsets[static_cast<std::size_t>(i)]);
    const auto e = static_cast<std::size_t>(loop_offsets[static_cast<std::size_t>(i) + 1]);
    return std::span<const Vec3<T>>(points.data() + b, e - b);
  }
  /// The index range [begin, end) of loop i into points / edges / faces.
  [[nodiscard]] std::array<index_t, 2> loop_range(index_t i) const {
    return {loop_offsets[static_cast<std::size_t>(i)], loop_offsets[static_cast<std::size_t>(i) + 1]};
  }

  void clear() {
    points.clear();
    edges.clear();
    faces.clear();
    loop_offsets.assign(1, 0);
    open_chains = 0;
    status = mesh_status::ok;
  }

  /// Scratch buffers of the computation (kept to avoid reallocating on the next call).
  struct scratch_buffers {
    std::vector<accumulator_t<T>> distance;  // signed distance of each vertex
    std::vector<std::uint32_t> stamp;        // epoch at which distance[v] was computed
    std::uint32_t epoch = 0;
    struct segment {
      std::uint64_t start, end;  // edge keys below * V + above
      index_t face;
      std::array<index_t, 2> start_edge;
    };
    std::vector<segment> segments;
    std::vector<std::pair<std::uint64_t, index_t>> by_start;  // hash table: start edge -> segment
    std::vector<index_t> next;
    std::vector<std::uint8_t> state;  // 0 unvisited, 1 has predecessor, 2 visited
  } scratch;
};

namespace detail {

/// The slicing pass over `nf` faces given by face_index(k), k in [0, nf). Signed distances: of
/// every vertex (all_faces), of the listed vertices (vertex_subset: every vertex of the faces),
/// or else of each vertex on first use.
template <PointRange Vertices, TriangleRange Faces, class FaceIndex>
void slice_faces(const Vertices& vertices, const Faces& faces, const plane<point_scalar_t<Vertices>>& pl,
                 plane_section<point_scalar_t<Vertices>>& out, index_t nf, FaceIndex face_index, bool all_faces,
                 std::span<const index_t> vertex_subset = {}) {
  using T = point_scalar_t<Vertices>;
  using S = accumulator_t<T>;
  out.clear();
  out.normal = pl.normal;
  auto& w = out.scratch;
  const index_t nv = count_of(vertices);
  const plane<S> p = pl.template cast<S>();

  // Signed distances, each vertex evaluated once (the classification must be the same from every
  // face around it). All vertices when slicing the whole mesh, else on demand with an epoch stamp.
  auto& distance = w.distance;
  if (distance.size() < static_cast<std::size_t>(nv)) distance.resize(static_cast<std::size_t>(nv));
  const bool listed = !all_faces && !vertex_subset.empty();
  if (all_faces) {
    for (index_t v = 0; v < nv; ++v) distance[static_cast<std::size_t>(v)] = p.signed_distance(point_at<S>(vertices, v));
  } else if (listed) {
    for (const index_t v : vertex_subset) {
      MBK_EXPECTS(v >= 0 && v < nv, "vertex subset index", v, "expected in [0, vertex count)");
      distance[static_cast<std::size_t>(v)] = p.signed_distance(point_at<S>(vertices, v));
    }
  } else {
    if (w.stamp.size() < static_cast<std::size_t>(nv)) w.stamp.resize(static_cast<std::size_t>(nv), 0);
    if (++w.epoch == 0) {  // wrapped around: reset the stamps
      std::fill(w.stamp.begin(), w.stamp.end(), 0);
      w.epoch = 1;
    }
  }
  auto dist = [&](index_t v) -> S {
    const auto i = static_cast<std::size_t>(v);
    if (!all_faces && !listed && w.stamp[i] != w.epoch) {
      distance[i] = p.signed_distance(point_at<S>(vertices, v));
      w.stamp[i] = w.epoch;
    }
    return distance[i];
  };
  const auto key = [nv](index_t below, index_t above) {
    return static_cast<std::uint64_t>(below) * static_cast<std::uint64_t>(nv) + static_cast<std::uint64_t>(above);
  };

  w.segments.clear();
  for (index_t k = 0; k < nf; ++k) {
    const index_t f = face_index(k);
    const auto t = triangle_at(faces, f);
    for (index_t v : t) MBK_EXPECTS(v >= 0 && v < nv, "face vertex index", v, "expected in [0, vertex count)");
    const bool up0 = !(dist(t[0]) < S(0)), up1 = !(dist(t[1]) < S(0)), up2 = !(dist(t[2]) < S(0));
    if (up0 == up1 && up1 == up2) continue;
    const bool up[3] = {up0, up1, up2};
    // The edge traversed above -> below starts the segment, the one below -> above ends it.
    std::array<index_t, 2> down_edge{-1, -1}, up_edge{-1, -1};
    for (int e = 0; e < 3; ++e) {
      const index_t a = t[static_cast<std::size_t>(e)], b = t[static_cast<std::size_t>((e + 1) % 3)];
      if (up[e] && !up[(e + 1) % 3]) down_edge = {b, a};  // {below, above}
      if (!up[e] && up[(e + 1) % 3]) up_edge = {a, b};
    }
    w.segments.push_back({key(down_edge[0], down_edge[1]), key(up_edge[0], up_edge[1]), f, down_edge});
  }

  // Chain: the successor of a segment starts at the edge where it ends, found in an open-
  // addressing table from start edge to the first segment starting there (two segments starting
  // at one edge: a non-manifold edge, the first one taken). Multiplicative hashing, linear probing.
  const auto ns = w.segments.size();
  constexpr std::uint64_t no_key = ~std::uint64_t{0};  // keys are < V^2
  int bits = 4;
  while ((std::size_t{1} << bits) < 2 * ns) ++bits;
  const std::size_t mask = (std::size_t{1} << bits) - 1;
  w.by_start.assign(mask + 1, {no_key, index_t{-1}});
  const auto home = [bits](std::uint64_t k) {
    return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> (64 - bits));
  };
  for (std::size_t s = 0; s < ns; ++s) {
    const std::uint64_t k = w.segments[s].start;
    std::size_t i = home(k);
    while (w.by_start[i].first != no_key && w.by_start[i].first != k) i = (i + 1) & mask;
    if (w.by_start[i].first == k) {
      out.status = mesh_status::non_manifold_edge;
    } else {
      w.by_start[i] = {k, static_cast<index_t>(s)};
    }
  }
  w.next.assign(ns, -1);
  w.state.assign(ns, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    const std::uint64_t k = w.segments[s].end;
    std::size_t i = home(k);
    while (w.by_start[i].first != no_key && w.by_start[i].first != k) i = (i + 1) & mask;
    if (w.by_start[i].first == k) {
      const index_t n = w.by_start[i].second;
      w.next[s] = n;
      if (w.state[static_cast<std::size_t>(n)] == 0) w.state[static_cast<std::size_t>(n)] = 1;
    }
  }
  // Open chains start at a segment without predecessor: walk and discard them.
  for (std::size_t s = 0; s < ns; ++s) {
    if (w.state[s] != 0) continue;
    ++out.open_chains;
    for (index_t c = static_cast<index_t>(s); c >= 0 && w.state[static_cast<std::size_t>(c)] != 2;
         c = w.next[static_cast<std::size_t>(c)])
      w.state[static_cast<std::size_t>(c)] = 2;
  }
  // What remains are cycles.
  for (std::size_t s = 0; s < ns; ++s) {
    if (w.state[s] == 2) continue;
    for (index_t c = static_cast<index_t>(s); c >= 0 && w.state[static_cast<std::size_t>(c)] != 2;
         c = w.next[static_cast<std::size_t>(c)]) {
      const auto& seg = w.segments[static_cast<std::size_t>(c)];
      w.state[static_cast<std::size_t>(c)] = 2;
      const index_t a = seg.start_edge[0], b = seg.start_edge[1];
      const S da = dist(a), db = dist(b);
      const S t = da / (da - db);  // in (0, 1]: da < 0 <= db
      const Vec3<S> va = point_at<S>(vertices, a);
      out.points.push_back((va + t * (point_at<S>(vertices, b) - va)).template cast<T>());
      out.edges.push_back(seg.start_edge);
      out.faces.push_back(seg.face);
    }
    out.loop_offsets.push_back(static_cast<index_t>(out.points.size()));
  }
  if (out.open_chains > 0 && out.status == mesh_status::ok) out.status = mesh_status::open_section;
}

}  // namespace detail

/// Section of the mesh by the plane: out receives the closed loops (see plane_section).
template <PointRange Vertices, TriangleRange Faces>
void slice(const Vertices& vertices, const Faces& faces, const plane<point_scalar_t<Vertices>>& pl,
           plane_section<point_scalar_t<Vertices>>& out) {
  detail::slice_faces(vertices, faces, pl, out, count_of(faces), [](index_t k) { return k; }, true);
}

/// Section of the faces listed in face_subset only (e.g. the faces around one limb, so that a
/// circumference does not scan the whole body). Loops that leave the subset are open chains.
template <PointRange Vertices, TriangleRange Faces, std::ranges::random_access_range Subset>
  requires std::integral<std::ranges::range_value_t<Subset>>
void slice(const Vertices& vertices, const Faces& faces, const plane<point_scalar_t<Vertices>>& pl,
           plane_section<point_scalar_t<Vertices>>& out, const Subset& face_subset) {
  const auto first = std::ranges::begin(face_subset);
  const index_t nf = count_of(faces);
  detail::slice_faces(
      vertices, faces, pl, out, static_cast<index_t>(std::ranges::size(face_subset)),
      [first, nf](index_t k) {
        const auto f = static_cast<index_t>(first[k]);
        MBK_EXPECTS(f >= 0 && f < nf, "face subset index", f, "expected in [0, face count)");
        return f;
      },
      false);
}

/// Section of the faces listed in face_subset, with `vertex_subset` listing every vertex of those
/// faces (each once, e.g. precomputed for a fixed topology): their signed distances are computed
/// in one pass instead of on first use, the fast form for a subset sliced again and again. A
/// vertex of the faces missing from the list is classified by a stale distance (a wrong section,
/// never an out-of-bounds access).
template <PointRange Vertices, TriangleRange Faces>
void slice(const Vertices& vertices, const Faces& faces, const plane<point_scalar_t<Vertices>>& pl,
           plane_section<point_scalar_t<Vertices>>& out, std::span<const index_t> face_subset,
           std::span<const index_t> vertex_subset) {
  const index_t nf = count_of(faces);
  detail::slice_faces(
      vertices, faces, pl, out, static_cast<index_t>(face_subset.size()),
      [face_subset, nf](index_t k) {
        const index_t f = face_subset[static_cast<std::size_t>(k)];
        MBK_EXPECTS(f >= 0 && f < nf, "face subset index", f, "expected in [0, face count)");
        return f;
      },
      false, vertex_subset);
}

/// Convenience: the section as a new object.
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] plane_section<point_scalar_t<Vertices>> slice(const Vertices& vertices, const Faces& faces,
                                                            const plane<point_scalar_t<Vertices>>& pl) {
  plane_section<point_scalar_t<Vertices>> out;
  slice(vertices, faces, pl, out);
  return out;
}

/// The loop of a section that a point designates: among the loops around the point's projection
/// (non-zero winding number) the smallest one, as a limb's section around its joint centre;
/// otherwise the loop closest to the point, as for a landmark on the skin. -1 when there is none.
template <class T, class P>
[[nodiscard]] index_t nearest_loop(const plane_section<T>& section, const P& point) {
  using S = accumulator_t<T>;
  using std::abs;
  index_t inside = -1, closest = -1;
  S inside_area = S(std::numeric_limits<double>::infinity()), closest_distance = inside_area;
  for (index_t i = 0; i < section.loop_count(); ++i) {
    const auto loop = section.loop(i);
    if (loop_winding_number(loop, point, section.normal) != 0) {
      const S area = abs(S(loop_signed_area(loop, section.normal)));
      if (area < inside_area) inside_area = area, inside = i;
    }
    const S d = S(distance_to_loop(loop, point));
    if (d < closest_distance) closest_distance = d, closest = i;
  }
  return inside >= 0 ? inside : closest;
}

}  // namespace mbk::mesh
