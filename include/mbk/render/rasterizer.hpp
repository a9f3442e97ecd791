#pragma once
// A z-buffer rasterizer for triangle meshes seen by a calibrated camera: the silhouettes (masks)
// and the visibility tests of the synthetic capture.
//
// Vertices are projected with the camera's full model (lens distortion included) and each
// triangle is filled between its projected corners. Inside a triangle the depth is interpolated
// as 1/Z linearly in the image (exact for a pinhole projection, Z = camera-frame depth = the
// third row of P [X; 1] because K's third row is (0, 0, 1)); with distortion the triangle's
// edges are straight between distorted corners, an error of a fraction of a pixel for triangles a
// few pixels wide, which is what body meshes give at capture distances.
// Pixel (x, y) is sampled at its centre, the integer coordinates (x, y) (OpenCV's convention).
// A triangle with a vertex at or behind the camera is skipped.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "mbk/camera/concepts.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/image.hpp"
#include "mbk/mesh/concepts.hpp"

namespace mbk::render {

/// Depth (camera-frame Z, m; +inf where nothing was drawn) and the label of the nearest surface
/// (0 = background) of every pixel.
class depth_buffer {
 public:
  depth_buffer() = default;
  depth_buffer(index_t width, index_t height) { reset(width, height); }

  /// Resizes (when needed) and clears to background.
  void reset(index_t width, index_t height) {
    MBK_EXPECTS(width > 0 && height > 0, "depth_buffer width", width, "expected width, height > 0");
    width_ = width;
    height_ = height;
    depth_.assign(static_cast<std::size_t>(width * height), std::numeric_limits<float>::infinity());
    label_.assign(static_cast<std::size_t>(width * height), 0);
  }

  [[nodiscard]] index_t width() const noexcept { return width_; }
  [[nodiscard]] index_t height() const noexcept { return height_; }
  [[nodiscard]] float depth(index_t x, index_t y) const noexcept { return depth_[index(x, y)]; }
  [[nodiscard]] std::uint8_t label(index_t x, index_t y) const noexcept { return label_[index(x, y)]; }

  /// Writes (z, label) at (x, y) when z is nearer than what is there.
  void test_and_set(index_t x, index_t y, float z, std::uint8_t lab) noexcept {
    const std::size_t i = index(x, y);
    if (z < depth_[i]) {
      depth_[i] = z;
      label_[i] = lab;
    }
  }

  /// Binary mask (255 where the nearest surface has label `lab`, 0 elsewhere).
  [[nodiscard]] gray_image mask(std::uint8_t lab) const {
    gray_image m(width_, height_);
    for (std::size_t i = 0; i < label_.size(); ++i) m.pixels()[i] = label_[i] == lab ? 255 : 0;
    return m;
  }

 private:
  [[nodiscard]] std::size_t index(index_t x, index_t y) const noexcept { return static_cast<std::size_t>(y * width_ + x); }
  index_t width_ = 0, height_ = 0;
  std::vector<float> depth_;
  std::vector<std::uint8_t> label_;
};

/// Camera-frame depth of world point X: the third row of P [X; 1].
template <ProjectiveCamera C>
[[nodiscard]] double camera_depth(const C& cam, const Vec3<double>& X) {
  const auto P = cam.projection();
  return double(P(2, 0)) * X.x() + double(P(2, 1)) * X.y() + double(P(2, 2)) * X.z() + double(P(2, 3));
}

/// Calls visit(x, y, l0, l1, l2) for every pixel centre of a w x h image inside the triangle of
/// pixels (a, b, c), with its barycentric coordinates (edges included). Degenerate (edge-on)
/// triangles cover no pixel centre.
template <class Visit>
void for_each_covered_pixel(const Vec2<double>& a, const Vec2<double>& b, const Vec2<double>& c, index_t w, index_t h,
                            Visit&& visit) {
  if (!(a.allFinite() && b.allFinite() && c.allFinite())) return;
  // Signed doubled area.
  const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  if (std::abs(area) < 1e-12) return;
  const double x0 = std::max(0.0, std::ceil(std::min({a.x(), b.x(), c.x()})));
  const double x1 = std::min(double(w - 1), std::floor(std::max({a.x(), b.x(), c.x()})));
  const double y0 = std::max(0.0, std::ceil(std::min({a.y(), b.y(), c.y()})));
  const double y1 = std::min(double(h - 1), std::floor(std::max({a.y(), b.y(), c.y()})));
  if (x0 > x1 || y0 > y1) return;
  const double inv_area = 1.0 / area;
  for (double y = y0; y <= y1; y += 1.0) {
    for (double x = x0; x <= x1; x += 1.0) {
      // Barycentric coordinates from the edge functions (same sign as area inside).
      const double l0 = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) * inv_area;
      const double l1 = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) * inv_area;
      const double l2 = 1.0 - l0 - l1;
      if (l0 < 0 || l1 < 0 || l2 < 0) continue;
      visit(index_t(x), index_t(y), l0, l1, l2);
    }
  }
}

/// Draws every triangle of (vertices, faces) into `target` with label `lab` (1..255).
template <CameraModel C, mesh::PointRange V, mesh::TriangleRange F>
void rasterize(const C& cam, const V& vertices, const F& faces, std::uint8_t lab, depth_buffer& target) {
  MBK_EXPECTS(lab != 0, "label", int(lab), "expected 1..255 (0 is the background)");
  const index_t nv = mesh::count_of(vertices);
  std::vector<Vec2<double>> px(static_cast<std::size_t>(nv));
  std::vector<double> inv_z(static_cast<std::size_t>(nv));
  const Mat34<double> P = cam.projection().template cast<double>();
  for (index_t i = 0; i < nv; ++i) {
    const Vec3<double> X = mesh::point_at<double>(vertices, i);
    const double z = P.row(2).head<3>().dot(X) + P(2, 3);  // camera_depth
    px[std::size_t(i)] = z > 0 ? Vec2<double>(cam.project(X.template cast<typename C::scalar_type>()).template cast<double>())
                               : Vec2<double>::Constant(std::numeric_limits<double>::quiet_NaN());
    inv_z[std::size_t(i)] = z > 0 ? 1.0 / z : 0.0;
  }
  const index_t w = target.width(), h = target.height();
  const index_t nf = mesh::count_of(faces);
  for (index_t f = 0; f < nf; ++f) {
    const auto t = mesh::triangle_at(faces, f);
    const double iz0 = inv_z[std::size_t(t[0])], iz1 = inv_z[std::size_t(t[1])], iz2 = inv_z[std::size_t(t[2])];
    for_each_covered_pixel(px[std::size_t(t[0])], px[std::size_t(t[1])], px[std::size_t(t[2])], w, h,
                           [&](index_t x, index_t y, double l0, double l1, double l2) {
                             const double iz = l0 * iz0 + l1 * iz1 + l2 * iz2;
                             target.test_and_set(x, y, static_cast<float>(1.0 / iz), lab);
                           });
  }
}

/// True when world point X, seen by `cam`, is not hidden: it projects inside the image and no
/// drawn surface lies more than `margin` (m) in front of it. A joint centre sits inside its limb,
/// so the margin is about the limb's radius: the joint counts as visible when the surface in
/// front of it is its own limb's skin.
template <CameraModel C>
[[nodiscard]] bool visible(const C& cam, const depth_buffer& buf, const Vec3<double>& X, double margin) {
  const double z = camera_depth(cam, X);
  if (!(z > 0)) return false;
  const Vec2<double> q = cam.project(X.template cast<typename C::scalar_type>()).template cast<double>();
  if (!q.allFinite()) return false;
  const auto x = index_t(std::lround(q.x())), y = index_t(std::lround(q.y()));
  if (x < 0 || y < 0 || x >= buf.width() || y >= buf.height()) return false;
  return z <= double(buf.depth(x, y)) + margin;
}

}  // namespace mbk::render
