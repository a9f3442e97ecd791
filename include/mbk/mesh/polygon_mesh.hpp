#pragma once
// Index lists of polygon meshes with a fixed number of corners per face (triangles, quads), and
// their orientation: making neighbouring faces agree (each shared edge traversed in opposite
// directions), pointing the normals outwards, and splitting quads into triangles.

#include <Eigen/Core>
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/mass_properties.hpp"

namespace mbk::mesh {

/// Faces with N corners each, one per row.
template <int N>
using polygon_list = Eigen::Matrix<std::int32_t, Eigen::Dynamic, N, Eigen::RowMajor>;
using triangle_list = polygon_list<3>;
using quad_list = polygon_list<4>;

/// Reverses the faces that disagree with their neighbours, component by component (the first
/// face of each component keeps its orientation). Returns false, leaving the faces partly
/// reoriented, when the mesh is not orientable or has an edge shared by more than two faces.
template <int N>
[[nodiscard]] bool orient_consistently(polygon_list<N>& faces) {
  const index_t F = faces.rows();
  auto key = [](std::int64_t a, std::int64_t b) { return (std::min(a, b) << 32) | std::max(a, b); };
  std::unordered_map<std::int64_t, std::vector<index_t>> edge_faces;
  edge_faces.reserve(static_cast<std::size_t>(N * F));
  for (index_t f = 0; f < F; ++f)
    for (int i = 0; i < N; ++i) edge_faces[key(faces(f, i), faces(f, (i + 1) % N))].push_back(f);
  for (const auto& [k, list] : edge_faces)
    if (list.size() > 2) return false;
  // Direction in which face f traverses edge (a, b): +1 for a -> b, -1 for b -> a.
  auto direction = [&](index_t f, std::int32_t a, std::int32_t b) {
    for (int i = 0; i < N; ++i) {
      if (faces(f, i) == a && faces(f, (i + 1) % N) == b) return 1;
      if (faces(f, i) == b && faces(f, (i + 1) % N) == a) return -1;
    }
    return 0;
  };
  std::vector<char> done(static_cast<std::size_t>(F), 0);
  for (index_t seed = 0; seed < F; ++seed) {
    if (done[static_cast<std::size_t>(seed)]) continue;
    done[static_cast<std::size_t>(seed)] = 1;
    std::queue<index_t> todo;
    todo.push(seed);
    while (!todo.empty()) {
      const index_t f = todo.front();
      todo.pop();
      for (int i = 0; i < N; ++i) {
        const std::int32_t a = faces(f, i), b = faces(f, (i + 1) % N);
        for (index_t g : edge_faces[key(a, b)]) {
          if (g == f) continue;
          const bool agrees = direction(g, a, b) == -1;
          if (done[static_cast<std::size_t>(g)]) {
            if (!agrees) return false;  // a Moebius-like loop
            continue;
          }
          if (!agrees) faces.row(g) = faces.row(g).reverse().eval();
          done[static_cast<std::size_t>(g)] = 1;
          todo.push(g);
        }
      }
    }
  }
  return true;
}

/// Reverses every face when the consistently oriented closed surface encloses a negative
/// volume (mesh/mass_properties.hpp's signed_volume of the fan triangles), so that the normals
/// point outwards.
template <int N, class Points>
void orient_outward(polygon_list<N>& faces, const Points& points) {
  triangle_list fan((N - 2) * faces.rows(), 3);
  for (index_t f = 0; f < faces.rows(); ++f)
    for (int i = 1; i + 1 < N; ++i) fan.row((N - 2) * f + i - 1) << faces(f, 0), faces(f, i), faces(f, i + 1);
  if (signed_volume(points.rowwise(), fan.rowwise()) < 0)
    for (index_t f = 0; f < faces.rows(); ++f) faces.row(f) = faces.row(f).reverse().eval();
}

/// Splits each quad (a, b, c, d) into (a, b, c) and (a, c, d), keeping the orientation.
[[nodiscard]] inline triangle_list triangulate(const quad_list& quads) {
  triangle_list t(2 * quads.rows(), 3);
  for (index_t f = 0; f < quads.rows(); ++f) {
    t.row(2 * f) << quads(f, 0), quads(f, 1), quads(f, 2);
    t.row(2 * f + 1) << quads(f, 0), quads(f, 2), quads(f, 3);
  }
  return t;
}

}  // namespace mbk::mesh
