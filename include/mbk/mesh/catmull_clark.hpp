#pragma once
// Catmull-Clark subdivision of a closed quad mesh (E. Catmull and J. Clark, "Recursively
// generated B-spline surfaces on arbitrary topological meshes", CAD 10(6), 1978), returned as a
// linear operator: new points = S old points. Because S is linear and its rows are convex
// combinations (non-negative, summing to 1), it subdivides anything attached to the vertices:
// positions, blend-shape directions, skinning weights (which stay a partition of unity).
//
// Rules (closed mesh, every edge shared by two faces):
//   face point    f = mean of the face's corners
//   edge point    e = (v0 + v1 + f_left + f_right) / 4
//   vertex point  v' = (Q + 2 R + (n - 3) v) / n, n = valence, Q = mean of the adjacent face
//                 points, R = mean of the incident edge midpoints.
// New vertices are ordered [vertex points (V) | edge points (E) | face points (F)]; each quad
// (a, b, c, d) becomes the four quads (v_i', e_i, f, e_{i-1}), which keep its orientation.

#include <Eigen/SparseCore>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/polygon_mesh.hpp"

namespace mbk::mesh {

struct subdivision {
  quad_list quads;                       ///< the refined faces
  Eigen::SparseMatrix<double, Eigen::RowMajor> op;  ///< new_vertices x old_vertices
};

/// One level of Catmull-Clark subdivision; mbk::invalid_argument when an edge does not have
/// exactly two faces.
[[nodiscard]] inline subdivision catmull_clark(const quad_list& quads, index_t vertex_count) {
  const index_t F = quads.rows(), V = vertex_count;
  auto key = [](std::int64_t a, std::int64_t b) { return (std::min(a, b) << 32) | std::max(a, b); };
  struct edge_info {
    std::int32_t a, b;
    index_t id;
    index_t faces[2];
    int count;
  };
  std::unordered_map<std::int64_t, edge_info> edges;
  edges.reserve(static_cast<std::size_t>(2 * F));
  std::vector<std::int64_t> face_edge(static_cast<std::size_t>(4 * F));
  for (index_t f = 0; f < F; ++f)
    for (int i = 0; i < 4; ++i) {
      const std::int32_t a = quads(f, i), b = quads(f, (i + 1) % 4);
      MBK_EXPECTS(a >= 0 && a < V && b >= 0 && b < V, "quad " + std::to_string(f), a, "expected vertex indices < vertex_count");
      const auto k = key(a, b);
      auto [it, fresh] = edges.try_emplace(k, edge_info{a, b, static_cast<index_t>(edges.size()), {f, -1}, 0});
      if (!fresh) MBK_EXPECTS(it->second.count < 2, "edge", std::to_string(a) + "-" + std::to_string(b), "expected at most two faces");
      if (!fresh) it->second.faces[1] = f;
      ++it->second.count;
      face_edge[static_cast<std::size_t>(4 * f + i)] = k;
    }
  for (const auto& [k, e] : edges)
    MBK_EXPECTS(e.count == 2, "edge", std::to_string(e.a) + "-" + std::to_string(e.b), "expected a closed mesh (two faces per edge)");
  const index_t E = static_cast<index_t>(edges.size());
  const index_t edge0 = V, face0 = V + E;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(4 * F + 12 * E + 16 * V));
  // Face points.
  for (index_t f = 0; f < F; ++f)
    for (int i = 0; i < 4; ++i) t.emplace_back(static_cast<int>(face0 + f), quads(f, i), 0.25);
  // Edge points: 1/4 of each endpoint and 1/16 of each corner of the two faces.
  for (const auto& [k, e] : edges) {
    const auto row = static_cast<int>(edge0 + e.id);
    t.emplace_back(row, e.a, 0.25);
    t.emplace_back(row, e.b, 0.25);
    for (index_t f : e.faces)
      for (int i = 0; i < 4; ++i) t.emplace_back(row, quads(f, i), 1.0 / 16.0);
  }
  // Vertex points: (Q + 2R + (n - 3) v) / n, written out in the old vertices.
  std::vector<std::vector<index_t>> vertex_faces(static_cast<std::size_t>(V));
  std::vector<std::vector<std::int32_t>> vertex_neighbours(static_cast<std::size_t>(V));
  for (index_t f = 0; f < F; ++f)
    for (int i = 0; i < 4; ++i) vertex_faces[static_cast<std::size_t>(quads(f, i))].push_back(f);
  for (const auto& [k, e] : edges) {
    vertex_neighbours[static_cast<std::size_t>(e.a)].push_back(e.b);
    vertex_neighbours[static_cast<std::size_t>(e.b)].push_back(e.a);
  }
  for (index_t v = 0; v < V; ++v) {
    const auto& nb = vertex_neighbours[static_cast<std::size_t>(v)];
    const double n = static_cast<double>(nb.size());
    if (nb.empty()) {  // a vertex no face uses stays where it is
      t.emplace_back(static_cast<int>(v), static_cast<int>(v), 1.0);
      continue;
    }
    // Q / n: each adjacent face contributes its corners / (4 n^2) ... expressed per face point.
    for (index_t f : vertex_faces[static_cast<std::size_t>(v)])
      for (int i = 0; i < 4; ++i) t.emplace_back(static_cast<int>(v), quads(f, i), 0.25 / (n * n));
    // 2R / n with R = mean of (v + w) / 2 over the neighbours w.
    t.emplace_back(static_cast<int>(v), static_cast<int>(v), 1.0 / n + (n - 3.0) / n);
    for (std::int32_t w : nb) t.emplace_back(static_cast<int>(v), w, 1.0 / (n * n));
  }
  subdivision out;
  out.op.resize(V + E + F, V);
  out.op.setFromTriplets(t.begin(), t.end());
  out.quads.resize(4 * F, 4);
  for (index_t f = 0; f < F; ++f)
    for (int i = 0; i < 4; ++i) {
      const auto e_next = edges.at(face_edge[static_cast<std::size_t>(4 * f + i)]).id;
      const auto e_prev = edges.at(face_edge[static_cast<std::size_t>(4 * f + (i + 3) % 4)]).id;
      out.quads.row(4 * f + i) << quads(f, i), static_cast<std::int32_t>(edge0 + e_next),
          static_cast<std::int32_t>(face0 + f), static_cast<std::int32_t>(edge0 + e_prev);
    }
  return out;
}

}  // namespace mbk::mesh
