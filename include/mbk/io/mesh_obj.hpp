#pragma once
// Wavefront OBJ meshes: a reader for polygon meshes with groups (the MakeHuman base mesh) and a
// writer for triangle meshes (posed bodies, for viewing). Only geometry is read: `v` positions
// and `f` faces (v, v/vt, v//vn, v/vt/vn; negative indices count back from the last vertex), with
// `g` / `o` groups; texture coordinates, normals, materials and smoothing groups are skipped.
// Malformed lines throw mbk::parse_error naming the file, the line and what was expected.

#include <Eigen/Core>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/text.hpp"

namespace mbk::io {

/// A polygon mesh as read from an OBJ file. Faces are stored flat: face f has the corners
/// corners[face_offsets[f] .. face_offsets[f + 1]) (0-based vertex indices).
struct obj_mesh {
  RowsX3<double> vertices;
  std::vector<std::int32_t> corners;
  std::vector<index_t> face_offsets{0};
  struct group {
    std::string name;
    index_t first_face = 0;  ///< faces [first_face, last_face) belong to the group
    index_t last_face = 0;
  };
  std::vector<group> groups;

  [[nodiscard]] index_t faces() const noexcept { return static_cast<index_t>(face_offsets.size()) - 1; }
  [[nodiscard]] index_t face_size(index_t f) const noexcept {
    return face_offsets[static_cast<std::size_t>(f) + 1] - face_offsets[static_cast<std::size_t>(f)];
  }
  /// The group called `name`, nullptr when none (the first one when the name repeats).
  [[nodiscard]] const group* find_group(std::string_view name) const noexcept {
    for (const auto& g : groups)
      if (g.name == name) return &g;
    return nullptr;
  }
  /// Triangles of faces [first, last): each polygon fanned from its first corner, so a quad
  /// (a, b, c, d) gives (a, b, c) and (a, c, d) with the orientation kept.
  [[nodiscard]] Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> triangles(index_t first, index_t last) const {
    index_t count = 0;
    for (index_t f = first; f < last; ++f) count += face_size(f) - 2;
    Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> t(count, 3);
    index_t row = 0;
    for (index_t f = first; f < last; ++f) {
      const auto* c = corners.data() + face_offsets[static_cast<std::size_t>(f)];
      for (index_t i = 1; i + 1 < face_size(f); ++i) t.row(row++) << c[0], c[i], c[i + 1];
    }
    return t;
  }
  [[nodiscard]] Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> triangles() const {
    return triangles(0, faces());
  }
};

namespace detail {
[[nodiscard]] inline std::string_view next_token(std::string_view& s) {
  std::size_t b = 0;
  while (b < s.size() && (s[b] == ' ' || s[b] == '\t')) ++b;
  std::size_t e = b;
  while (e < s.size() && s[e] != ' ' && s[e] != '\t') ++e;
  const std::string_view tok = s.substr(b, e - b);
  s.remove_prefix(e);
  return tok;
}
}  // namespace detail

/// Parses OBJ text; `source` names it in errors.
[[nodiscard]] inline obj_mesh parse_obj(std::string_view text, const std::string& source) {
  obj_mesh m;
  std::vector<double> xyz;
  std::size_t line_no = 0;
  auto fail = [&](std::string field, std::string msg) -> parse_error {
    return parse_error(source, line_no, std::move(field), std::move(msg));
  };
  auto close_group = [&] {
    if (!m.groups.empty()) m.groups.back().last_face = m.faces();
  };
  while (!text.empty()) {
    ++line_no;
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    std::string_view rest = line;
    const std::string_view key = detail::next_token(rest);
    if (key.empty()) continue;
    if (key == "v") {
      for (int c = 0; c < 3; ++c) {
        const auto tok = detail::next_token(rest);
        const auto x = parse_double(tok);
        if (!x || !std::isfinite(*x))
          throw fail("v", "expected three finite coordinates, got '" + std::string(tok) + "'");
        xyz.push_back(*x);
      }
      // an optional w (or vertex colour) is ignored
    } else if (key == "f") {
      const auto vertex_count = static_cast<std::int64_t>(xyz.size() / 3);
      int n = 0;
      for (std::string_view tok = detail::next_token(rest); !tok.empty(); tok = detail::next_token(rest)) {
        const std::string_view idx = tok.substr(0, tok.find('/'));
        const auto i = parse_integer<std::int64_t>(idx);
        if (!i || *i == 0) throw fail("f", "expected a vertex index (1-based, or negative), got '" + std::string(tok) + "'");
        const std::int64_t v = *i > 0 ? *i - 1 : vertex_count + *i;
        if (v < 0 || v >= vertex_count)
          throw fail("f", "vertex index " + std::to_string(*i) + " is outside the " + std::to_string(vertex_count) +
                              " vertices read so far");
        m.corners.push_back(static_cast<std::int32_t>(v));
        ++n;
      }
      if (n < 3) throw fail("f", "expected at least 3 corners, got " + std::to_string(n));
      m.face_offsets.push_back(static_cast<index_t>(m.corners.size()));
    } else if (key == "g" || key == "o") {
      close_group();
      std::string name(trim(rest));
      m.groups.push_back({name, m.faces(), m.faces()});
    }
    // vt, vn, s, usemtl, mtllib, l, p: not geometry of the surface, skipped.
  }
  close_group();
  if (xyz.empty()) throw parse_error(source, 0, "v", "no vertices");
  m.vertices = Eigen::Map<const RowsX3<double>>(xyz.data(), static_cast<index_t>(xyz.size() / 3), 3);
  return m;
}

[[nodiscard]] inline obj_mesh read_obj(const std::filesystem::path& path) {
  return parse_obj(read_file(path), path.string());
}

namespace detail {
template <class T>
void append_number(std::string& out, T x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back exactly
  out.append(buf, r.ptr);
}
}  // namespace detail

/// OBJ text of a triangle mesh (vertices V x 3, faces F x 3 with 0-based indices).
template <class Points, class Faces>
[[nodiscard]] std::string format_obj(const Points& vertices, const Faces& faces, std::string_view comment = {}) {
  MBK_EXPECTS(vertices.allFinite(), "vertices", "non-finite", "expected finite coordinates (OBJ has no missing value)");
  std::string out;
  out.reserve(static_cast<std::size_t>(vertices.rows() * 36 + faces.rows() * 24 + 64));
  if (!comment.empty()) out.append("# ").append(comment).append("\n");
  for (index_t v = 0; v < vertices.rows(); ++v) {
    out += "v";
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      detail::append_number(out, vertices(v, c));
    }
    out += '\n';
  }
  for (index_t f = 0; f < faces.rows(); ++f) {
    out += "f";
    for (int c = 0; c < faces.cols(); ++c) {
      MBK_EXPECTS(faces(f, c) >= 0 && faces(f, c) < vertices.rows(), "face vertex", faces(f, c), "expected a vertex index");
      out += ' ';
      detail::append_number(out, static_cast<std::int64_t>(faces(f, c)) + 1);
    }
    out += '\n';
  }
  return out;
}

/// Writes a triangle mesh as OBJ, atomically.
template <class Points, class Faces>
void write_obj(const std::filesystem::path& path, const Points& vertices, const Faces& faces,
               std::string_view comment = {}) {
  write_file_atomically(path, format_obj(vertices, faces, comment));
}

}  // namespace mbk::io
