#pragma once
// Triangulation of a planar polygon with holes by ear clipping (Eberly, "Triangulation by Ear
// Clipping", Geometric Tools 2002; holes joined to the outer boundary by bridges as there).
// Used for the caps of plane cuts: unlike a fan, an ear-clipped cap never leaves the section, so
// a later cut through the cap splits it like any other surface.
//
// Input: 2D points and rings of indices into them, ring 0 the outer boundary counter-clockwise,
// the others holes clockwise, all disjoint. Output: triangles of point indices, counter-clockwise,
// whose boundary (as a chain of directed edges) is exactly the rings: the signed area and moments
// of the triangles are those of the region whatever the rounding (zero-length edges, which plane
// sections through mesh vertices create, become zero-area triangles).
// O(n^2) for n points; sections of body meshes have 10^2 points.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "mbk/core/eigen_types.hpp"

namespace mbk::mesh {

namespace detail {

template <class S>
class ear_clipper {
 public:
  explicit ear_clipper(const std::vector<Vec2<S>>& points) : pts_(points) {}

  std::vector<std::array<index_t, 3>> run(const std::vector<std::vector<index_t>>& rings) {
    std::vector<std::array<index_t, 3>> tris;
    if (rings.empty() || rings[0].size() < 3) return tris;
    const int outer = add_ring(rings[0]);
    // Holes from the rightmost one leftwards, so a bridge never crosses a hole joined later.
    std::vector<std::pair<S, int>> holes;
    for (std::size_t h = 1; h < rings.size(); ++h) {
      if (rings[h].size() < 3) continue;
      const int start = add_ring(rings[h]);
      int right = start;
      for (int n = nodes_[start].next; n != start; n = nodes_[n].next)
        if (x(n) > x(right) || (x(n) == x(right) && y(n) < y(right))) right = n;
      holes.push_back({x(right), right});
    }
    std::sort(holes.begin(), holes.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& h : holes) join_hole(h.second, outer);
    clip(outer, tris);
    return tris;
  }

 private:
  struct node {
    index_t point;
    int prev, next;
    bool reflex = false;  ///< reflex(n) as of the last change of prev / next (kept by clip)
    bool clipped = false;
  };
  const std::vector<Vec2<S>>& pts_;
  std::vector<node> nodes_;
  std::vector<int> reflex_nodes_;  ///< during clip: every node of the ring whose flag is set (and stale ones)

  [[nodiscard]] S x(int n) const { return pts_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(n)].point)].x(); }
  [[nodiscard]] S y(int n) const { return pts_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(n)].point)].y(); }
  [[nodiscard]] const Vec2<S>& p(int n) const {
    return pts_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(n)].point)];
  }
  node& at(int n) { return nodes_[static_cast<std::size_t>(n)]; }

  static S cross(const Vec2<S>& o, const Vec2<S>& a, const Vec2<S>& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  }

  int add_ring(const std::vector<index_t>& ring) {
    const int first = static_cast<int>(nodes_.size());
    const int n = static_cast<int>(ring.size());
    for (int i = 0; i < n; ++i)
      nodes_.push_back({ring[static_cast<std::size_t>(i)], first + (i + n - 1) % n, first + (i + 1) % n, false, false});
    return first;
  }

  /// Joins the hole through its rightmost node m to a vertex of the outer ring visible from m:
  /// cast a ray from m towards +x, take the nearest outer edge it hits and that edge's rightmost
  /// end P; if reflex vertices lie inside the triangle (m, hit, P), the one closest in angle to the
  /// ray is visible instead (Eberly, section 3).
  void join_hole(int m, int outer) {
    const Vec2<S> M = p(m);
    S best_x = -std::numeric_limits<S>::infinity();
    int bridge = -1;
    int n = outer;
    do {
      const int nn = at(n).next;
      const Vec2<S>& a = p(n);
      const Vec2<S>& b = p(nn);
      // An edge crossing the ray's line (the nearest such crossing faces m).
      if (std::min(a.y(), b.y()) <= M.y() && M.y() <= std::max(a.y(), b.y()) && b.y() != a.y()) {
        const S xi = a.x() + (M.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
        if (xi >= M.x() && (bridge < 0 || xi < best_x)) {
          best_x = xi;
          bridge = a.x() > b.x() ? n : nn;
          if (xi == M.x()) break;
        }
      }
      n = nn;
    } while (n != outer);
    if (bridge < 0) {  // no edge to the right (a hole outside its outer ring): nearest vertex
      S best = std::numeric_limits<S>::infinity();
      n = outer;
      do {
        const S d = (p(n) - M).squaredNorm();
        if (d < best) best = d, bridge = n;
        n = at(n).next;
      } while (n != outer);
    } else {
      const Vec2<S> I(best_x, M.y());
      const Vec2<S> P = p(bridge);
      S best_tan = std::numeric_limits<S>::infinity();
      const int stop = bridge;
      n = at(stop).next;
      while (n != stop) {
        const Vec2<S>& q = p(n);
        if (q != P && q.x() >= M.x() && in_triangle(M, I, P, q, true) && reflex(n)) {
          const S tan = std::abs(M.y() - q.y()) / (q.x() - M.x() + std::numeric_limits<S>::min());
          if (tan < best_tan || (tan == best_tan && q.x() < p(bridge).x())) best_tan = tan, bridge = n;
        }
        n = at(n).next;
      }
    }
    // A vertex already used by a bridge appears twice in the ring: join the copy whose interior
    // sector contains m, so the new bridge does not cross the old one.
    if (!in_sector(bridge, M)) {
      n = outer;
      do {
        if (n != bridge && p(n) == p(bridge) && in_sector(n, M)) {
          bridge = n;
          break;
        }
        n = at(n).next;
      } while (n != outer);
    }
    // outer: ... bridge -> m -> (hole) -> m' -> bridge' -> old next ...
    const int b2 = static_cast<int>(nodes_.size());
    nodes_.push_back({at(bridge).point, -1, -1, false, false});
    const int m2 = static_cast<int>(nodes_.size());
    nodes_.push_back({at(m).point, -1, -1, false, false});
    const int bn = at(bridge).next, mp = at(m).prev;
    at(bridge).next = m;
    at(m).prev = bridge;
    at(mp).next = m2;
    at(m2).prev = mp;
    at(m2).next = b2;
    at(b2).prev = m2;
    at(b2).next = bn;
    at(bn).prev = b2;
  }

  /// q lies in the interior angle of the ring at node n (the ring's inside is on the left).
  [[nodiscard]] bool in_sector(int n, const Vec2<S>& q) const {
    const Vec2<S>&u = p(nodes_[static_cast<std::size_t>(n)].prev), &v = p(n), &w = p(nodes_[static_cast<std::size_t>(n)].next);
    const bool left_in = cross(u, v, q) >= S(0), left_out = cross(v, w, q) >= S(0);
    return cross(u, v, w) > S(0) ? (left_in && left_out) : (left_in || left_out);
  }

  [[nodiscard]] bool reflex(int n) const {
    return cross(p(nodes_[static_cast<std::size_t>(n)].prev), p(n), p(nodes_[static_cast<std::size_t>(n)].next)) <= S(0);
  }

  static bool in_triangle(const Vec2<S>& a, const Vec2<S>& b, const Vec2<S>& c, const Vec2<S>& q, bool closed) {
    const S d1 = cross(a, b, q), d2 = cross(b, c, q), d3 = cross(c, a, q);
    // Orientation-independent: all of one sign (or zero, when the boundary counts).
    if (closed) return (d1 >= 0 && d2 >= 0 && d3 >= 0) || (d1 <= 0 && d2 <= 0 && d3 <= 0);
    return (d1 > 0 && d2 > 0 && d3 > 0) || (d1 < 0 && d2 < 0 && d3 < 0);
  }

  /// (prev, n, next) is an ear: convex, and no other vertex inside or on it (vertices at the
  /// same place as a corner, such as the two ends of a bridge, do not block). Only a reflex
  /// vertex can lie in an ear without an edge crossing it (Eberly), so only the ring's reflex
  /// vertices are tested, from the list clip() keeps of them.
  [[nodiscard]] bool is_ear(int n) const {
    const int a = nodes_[static_cast<std::size_t>(n)].prev, c = nodes_[static_cast<std::size_t>(n)].next;
    const Vec2<S>&A = p(a), &B = p(n), &C = p(c);
    if (!(cross(A, B, C) > S(0))) return false;
    for (const int q : reflex_nodes_) {
      const node& nq = nodes_[static_cast<std::size_t>(q)];
      if (!nq.reflex || nq.clipped || q == a || q == n || q == c) continue;
      const Vec2<S>& Q = p(q);
      if (Q == A || Q == B || Q == C) continue;
      if (in_triangle(A, B, C, Q, true)) return false;
    }
    return true;
  }

  void clip(int start, std::vector<std::array<index_t, 3>>& tris) {
    int count = 0;
    reflex_nodes_.clear();
    int n = start;
    do {
      ++count;
      if ((at(n).reflex = reflex(n))) reflex_nodes_.push_back(n);
      n = at(n).next;
    } while (n != start);
    // The ring's reflex set changes only at the two neighbours of a clipped node.
    const auto update = [&](int v) {
      const bool was = at(v).reflex;
      if ((at(v).reflex = reflex(v)) && !was) reflex_nodes_.push_back(v);
    };
    auto emit = [&](int v) {
      const int a = at(v).prev, c = at(v).next;
      tris.push_back({at(a).point, at(v).point, at(c).point});
      at(a).next = c;
      at(c).prev = a;
      at(v).clipped = true;
      update(a);
      update(c);
      --count;
      return c;
    };
    // Zero-length edges first: (prev, v, next) with v at prev's place is a zero-area ear.
    for (int i = 0, len = count; i < len && count > 3; ++i) {
      const int nx = at(n).next;
      if (p(n) == p(at(n).prev)) {
        if (n == start) start = nx;
        n = emit(n);
      } else {
        n = nx;
      }
    }
    int misses = 0;
    while (count > 3) {
      if (is_ear(n)) {
        n = emit(n);
        misses = 0;
        continue;
      }
      n = at(n).next;
      if (++misses > count) {
        // No ear by the strict test (rounding, touching rings): clip the most convex vertex. The
        // triangles still close the rings exactly; only their overlap-freeness is lost here.
        int best = n;
        S best_cross = -std::numeric_limits<S>::infinity();
        int q = n;
        do {
          const S c = cross(p(at(q).prev), p(q), p(at(q).next));
          if (c > best_cross) best_cross = c, best = q;
          q = at(q).next;
        } while (q != n);
        n = emit(best);
        misses = 0;
      }
    }
    tris.push_back({at(at(n).prev).point, at(n).point, at(at(n).next).point});
  }
};

}  // namespace detail

/// Triangles (counter-clockwise, indices into points) of the region bounded by rings[0]
/// (counter-clockwise) minus the holes rings[1..] (clockwise).
template <class S>
[[nodiscard]] std::vector<std::array<index_t, 3>> triangulate_polygon(const std::vector<Vec2<S>>& points,
                                                                      const std::vector<std::vector<index_t>>& rings) {
  return detail::ear_clipper<S>(points).run(rings);
}

}  // namespace mbk::mesh
