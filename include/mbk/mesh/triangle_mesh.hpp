#pragma once
// A plain triangle mesh: the container the mesh kernels return when they build new geometry
// (primitives, plane cuts). Kernels that only read a mesh take any (PointRange, TriangleRange)
// pair instead, so this type is never required as input.

#include <array>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/mesh/concepts.hpp"

namespace mbk::mesh {

using face_t = std::array<index_t, 3>;

template <class T = double>
struct triangle_mesh {
  using scalar_type = T;
  std::vector<Vec3<T>> vertices;
  std::vector<face_t> faces;  ///< counter-clockwise seen from outside

  [[nodiscard]] index_t vertex_count() const noexcept { return static_cast<index_t>(vertices.size()); }
  [[nodiscard]] index_t face_count() const noexcept { return static_cast<index_t>(faces.size()); }
};

/// A copy of any (vertices, faces) pair as a triangle_mesh of the same coordinate type.
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] triangle_mesh<point_scalar_t<Vertices>> to_triangle_mesh(const Vertices& vertices, const Faces& faces) {
  using T = point_scalar_t<Vertices>;
  triangle_mesh<T> m;
  m.vertices.reserve(static_cast<std::size_t>(count_of(vertices)));
  for (index_t v = 0; v < count_of(vertices); ++v) m.vertices.push_back(point_at<T>(vertices, v));
  m.faces.reserve(static_cast<std::size_t>(count_of(faces)));
  for (index_t f = 0; f < count_of(faces); ++f) m.faces.push_back(triangle_at(faces, f));
  return m;
}

static_assert(PointRange<std::vector<Vec3<double>>>);
static_assert(TriangleRange<std::vector<face_t>>);

}  // namespace mbk::mesh
