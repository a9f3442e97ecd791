#pragma once
// Stanford PLY writer for triangle meshes (posed bodies, for viewing in MeshLab, Blender,
// Open3D): binary little-endian by default (float32 or float64 vertices, "list uchar int"
// faces), or ASCII. Format: Greg Turk, "The PLY Polygon File Format" (1994).

#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/mesh_obj.hpp"

namespace mbk::io {

enum class ply_encoding { binary_little_endian, ascii };

namespace detail {
template <class T>
void append_le(std::string& out, T x) {
  static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big);
  char b[sizeof(T)];
  std::memcpy(b, &x, sizeof(T));
  if constexpr (std::endian::native == std::endian::big)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(b, sizeof(T));
}
}  // namespace detail

/// PLY bytes of a triangle mesh; vertex coordinates keep their type (float32 or float64).
template <class Points, class Faces>
[[nodiscard]] std::string format_ply(const Points& vertices, const Faces& faces,
                                     ply_encoding encoding = ply_encoding::binary_little_endian,
                                     std::string_view comment = {}) {
  using T = typename Points::Scalar;
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>, "PLY vertices are float or double");
  MBK_EXPECTS(vertices.allFinite(), "vertices", "non-finite", "expected finite coordinates");
  MBK_EXPECTS(faces.cols() == 3, "faces columns", faces.cols(), "expected triangles");
  const bool binary = encoding == ply_encoding::binary_little_endian;
  std::string out = "ply\nformat ";
  out += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  if (!comment.empty()) out.append("comment ").append(comment).append("\n");
  const char* type = std::is_same_v<T, float> ? "float" : "double";
  out += "element vertex " + std::to_string(vertices.rows()) + "\n";
  for (const char* axis : {"x", "y", "z"}) out.append("property ").append(type).append(" ").append(axis).append("\n");
  out += "element face " + std::to_string(faces.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (index_t v = 0; v < vertices.rows(); ++v)
    for (int c = 0; c < 3; ++c) {
      if (binary) {
        detail::append_le<T>(out, vertices(v, c));
      } else {
        detail::append_number(out, vertices(v, c));
        out += c < 2 ? ' ' : '\n';
      }
    }
  for (index_t f = 0; f < faces.rows(); ++f) {
    if (binary) out += static_cast<char>(3);
    else out += "3";
    for (int c = 0; c < 3; ++c) {
      const auto i = faces(f, c);
      MBK_EXPECTS(i >= 0 && i < vertices.rows(), "face vertex", i, "expected a vertex index");
      if (binary) {
        detail::append_le<std::int32_t>(out, static_cast<std::int32_t>(i));
      } else {
        out += ' ';
        detail::append_number(out, static_cast<std::int64_t>(i));
      }
    }
    if (!binary) out += '\n';
  }
  return out;
}

/// Writes a triangle mesh as PLY, atomically.
template <class Points, class Faces>
void write_ply(const std::filesystem::path& path, const Points& vertices, const Faces& faces,
               ply_encoding encoding = ply_encoding::binary_little_endian, std::string_view comment = {}) {
  write_file_atomically(path, format_ply(vertices, faces, encoding, comment));
}

}  // namespace mbk::io
