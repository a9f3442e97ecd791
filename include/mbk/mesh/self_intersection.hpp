#pragma once
// Self-intersection test of a triangle mesh: pairs of triangles that share no vertex and whose
// interiors cross. A closed surface that passes through itself still has a well-defined signed
// volume, but it counts the overlap twice (the divergence theorem integrates the winding
// number), so volume-based anthropometry needs a mesh without such crossings.
//
// Method: triangles are binned by their bounding boxes into a uniform grid; for each pair in a
// common cell with overlapping boxes, the three edges of each triangle are intersected with the
// other triangle (Moller and Trumbore, "Fast, minimum storage ray/triangle intersection", 1997),
// strictly inside both, which finds every transversal crossing. Pairs that share a vertex or an
// edge are not tested (neighbours always touch), so a fold between neighbours is not reported.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/mesh/concepts.hpp"

namespace mbk::mesh {

namespace detail {
/// True when the open segment p -> q crosses the interior of triangle (a, b, c).
[[nodiscard]] inline bool segment_crosses_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                                   const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                   const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  const double scale = e1.norm() * e2.norm() * d.norm();
  if (std::abs(det) <= 1e-12 * scale) return false;  // parallel (coplanar contact is not a crossing)
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = s.dot(h) * inv;
  if (u <= 0 || u >= 1) return false;
  const Eigen::Vector3d k = s.cross(e1);
  const double v = d.dot(k) * inv;
  if (v <= 0 || u + v >= 1) return false;
  const double t = e2.dot(k) * inv;
  return t > 0 && t < 1;
}
}  // namespace detail

/// Number of pairs of vertex-disjoint triangles that cross each other (0 for a mesh that does
/// not pass through itself); `pairs`, when given, receives them (face indices, sorted).
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] index_t count_self_intersections(const Vertices& vertices, const Faces& faces,
                                               std::vector<std::pair<index_t, index_t>>* pairs = nullptr) {
  const index_t nf = count_of(faces);
  if (nf < 2) return 0;
  std::vector<Eigen::AlignedBox3d> boxes(static_cast<std::size_t>(nf));
  Eigen::AlignedBox3d all;
  double mean_extent = 0;
  for (index_t f = 0; f < nf; ++f) {
    const auto t = triangle_at(faces, f);
    auto& box = boxes[static_cast<std::size_t>(f)];
    for (index_t v : t) box.extend(point_at<double>(vertices, v));
    all.extend(box);
    mean_extent += box.diagonal().maxCoeff();
  }
  mean_extent /= static_cast<double>(nf);
  const double cell = std::max(2.0 * mean_extent, 1e-12 * all.diagonal().norm() + 1e-300);
  auto cell_of = [&](const Eigen::Vector3d& x) {
    return ((x - all.min()) / cell).array().floor().cast<std::int64_t>().matrix().eval();
  };
  auto key = [](std::int64_t i, std::int64_t j, std::int64_t k) { return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791); };
  std::unordered_map<std::int64_t, std::vector<index_t>> grid;
  for (index_t f = 0; f < nf; ++f) {
    const auto lo = cell_of(boxes[static_cast<std::size_t>(f)].min()), hi = cell_of(boxes[static_cast<std::size_t>(f)].max());
    for (auto i = lo[0]; i <= hi[0]; ++i)
      for (auto j = lo[1]; j <= hi[1]; ++j)
        for (auto k = lo[2]; k <= hi[2]; ++k) grid[key(i, j, k)].push_back(f);
  }
  std::vector<std::pair<index_t, index_t>> crossing;
  for (const auto& [k, list] : grid)
    for (std::size_t x = 0; x < list.size(); ++x)
      for (std::size_t y = x + 1; y < list.size(); ++y) {
        const index_t f = std::min(list[x], list[y]), g = std::max(list[x], list[y]);
        if (!boxes[static_cast<std::size_t>(f)].intersects(boxes[static_cast<std::size_t>(g)])) continue;
        const auto a = triangle_at(faces, f), b = triangle_at(faces, g);
        bool shared = false;
        for (index_t i : a)
          for (index_t j : b) shared = shared || i == j;
        if (shared) continue;
        Eigen::Vector3d A[3], Bv[3];
        for (int i = 0; i < 3; ++i) {
          A[i] = point_at<double>(vertices, a[static_cast<std::size_t>(i)]);
          Bv[i] = point_at<double>(vertices, b[static_cast<std::size_t>(i)]);
        }
        bool hit = false;
        for (int i = 0; i < 3 && !hit; ++i) {
          hit = detail::segment_crosses_triangle(A[i], A[(i + 1) % 3], Bv[0], Bv[1], Bv[2]) ||
                detail::segment_crosses_triangle(Bv[i], Bv[(i + 1) % 3], A[0], A[1], A[2]);
        }
        if (hit) crossing.emplace_back(f, g);
      }
  // A pair seen in several cells is one intersection.
  std::sort(crossing.begin(), crossing.end());
  crossing.erase(std::unique(crossing.begin(), crossing.end()), crossing.end());
  const auto n = static_cast<index_t>(crossing.size());
  if (pairs) *pairs = std::move(crossing);
  return n;
}

}  // namespace mbk::mesh
