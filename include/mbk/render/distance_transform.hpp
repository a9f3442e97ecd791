#pragma once
// Exact Euclidean distance transforms of binary masks, and the signed distance field of a
// silhouette that the silhouette term of body fitting samples (body/silhouette_fit.hpp).
//
// The squared distance to the nearest feature pixel is separable: a 1D lower envelope of
// parabolas along every column, then along every row of that result (Felzenszwalb and
// Huttenlocher, "Distance Transforms of Sampled Functions", Theory of Computing 8, 2012,
// Algorithm 1), O(pixels) and exact.
//
// Signed distance: a mask pixel is a unit square centred on its integer coordinates (the
// convention of core/image.hpp), so the silhouette's outline runs half a pixel from the centres
// of its boundary pixels. sdf(p) = d(p, mask) - 1/2 outside the mask and 1/2 - d(p, background)
// inside it, both measured between pixel centres: the zero level lies between the last mask pixel
// and the first background pixel (exactly so along rows and columns), negative inside, positive
// outside, in pixels, with a gradient of unit length away from the boundary.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/image.hpp"

namespace mbk::render {

/// A float raster (row-major, (x, y) = (column, row)), e.g. a distance field.
class float_image {
 public:
  float_image() = default;
  float_image(index_t width, index_t height, float fill = 0.0f) : width_(width), height_(height) {
    MBK_EXPECTS(width >= 0 && height >= 0, "image size", width, "expected width, height >= 0");
    pixels_.assign(static_cast<std::size_t>(width * height), fill);
  }
  [[nodiscard]] index_t width() const noexcept { return width_; }
  [[nodiscard]] index_t height() const noexcept { return height_; }
  [[nodiscard]] float& operator()(index_t x, index_t y) noexcept { return pixels_[static_cast<std::size_t>(y * width_ + x)]; }
  [[nodiscard]] float operator()(index_t x, index_t y) const noexcept {
    return pixels_[static_cast<std::size_t>(y * width_ + x)];
  }
  [[nodiscard]] std::vector<float>& pixels() noexcept { return pixels_; }
  [[nodiscard]] const std::vector<float>& pixels() const noexcept { return pixels_; }

  /// Bilinear interpolation at the continuous point (x, y) (pixel centres at integers), with its
  /// gradient; the point is clamped to the image. grad may be null.
  [[nodiscard]] double sample(double x, double y, Vec2<double>* grad = nullptr) const {
    const double cx = std::clamp(x, 0.0, static_cast<double>(width_ - 1));
    const double cy = std::clamp(y, 0.0, static_cast<double>(height_ - 1));
    const auto x0 = std::min(static_cast<index_t>(cx), std::max<index_t>(width_ - 2, 0));
    const auto y0 = std::min(static_cast<index_t>(cy), std::max<index_t>(height_ - 2, 0));
    const index_t x1 = std::min(x0 + 1, width_ - 1), y1 = std::min(y0 + 1, height_ - 1);
    const double fx = cx - static_cast<double>(x0), fy = cy - static_cast<double>(y0);
    const double a = (*this)(x0, y0), b = (*this)(x1, y0), c = (*this)(x0, y1), d = (*this)(x1, y1);
    if (grad) {
      // Outside the image the field is continued as a constant: no gradient across the border.
      const double gx = (b - a) * (1 - fy) + (d - c) * fy, gy = (c - a) * (1 - fx) + (d - b) * fx;
      *grad = Vec2<double>(x == cx ? gx : 0.0, y == cy ? gy : 0.0);
    }
    return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
  }

 private:
  index_t width_ = 0, height_ = 0;
  std::vector<float> pixels_;
};

namespace detail::edt {

/// One line of the transform in place: f holds 0 at features and +inf elsewhere (or squared
/// distances from the previous pass); on return f(p) = min_q (p - q)^2 + f(q).
/// v, z, d: scratch of size n, n + 1, n.
inline void squared_distance_1d(double* f, index_t n, index_t stride, std::vector<index_t>& v, std::vector<double>& z,
                                std::vector<double>& d) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto at = [&](index_t i) -> double& { return f[i * stride]; };
  index_t k = -1;  // rightmost parabola of the lower envelope
  for (index_t q = 0; q < n; ++q) {
    if (at(q) == inf) continue;
    double s = -inf;
    while (k >= 0) {
      const index_t p = v[static_cast<std::size_t>(k)];
      // Intersection of the parabolas rooted at q and p (Felzenszwalb-Huttenlocher Eq. 6).
      s = ((at(q) + static_cast<double>(q * q)) - (at(p) + static_cast<double>(p * p))) / (2.0 * static_cast<double>(q - p));
      if (s > z[static_cast<std::size_t>(k)]) break;
      --k;
    }
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = k == 0 ? -inf : s;
    z[static_cast<std::size_t>(k) + 1] = inf;
  }
  if (k < 0) return;  // no feature on this line: everything stays +inf
  index_t j = 0;
  for (index_t q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(j) + 1] < static_cast<double>(q)) ++j;
    const index_t p = v[static_cast<std::size_t>(j)];
    d[static_cast<std::size_t>(q)] = static_cast<double>((q - p) * (q - p)) + at(p);
  }
  for (index_t q = 0; q < n; ++q) at(q) = d[static_cast<std::size_t>(q)];
}

}  // namespace detail::edt

/// Squared Euclidean distance (pixels^2) from every pixel centre to the nearest pixel whose value
/// is (mask(x, y) != 0) == feature; +inf everywhere when there is no such pixel.
[[nodiscard]] inline std::vector<double> squared_distance_transform(const gray_image& mask, bool feature) {
  const index_t w = mask.width(), h = mask.height();
  std::vector<double> f(static_cast<std::size_t>(w * h));
  for (std::size_t i = 0; i < f.size(); ++i)
    f[i] = ((mask.pixels()[i] != 0) == feature) ? 0.0 : std::numeric_limits<double>::infinity();
  const index_t n = std::max(w, h);
  std::vector<index_t> v(static_cast<std::size_t>(n));
  std::vector<double> z(static_cast<std::size_t>(n) + 1), d(static_cast<std::size_t>(n));
  for (index_t x = 0; x < w; ++x) detail::edt::squared_distance_1d(f.data() + x, h, w, v, z, d);
  for (index_t y = 0; y < h; ++y) detail::edt::squared_distance_1d(f.data() + y * w, w, 1, v, z, d);
  return f;
}

/// Distance (pixels) from every pixel centre to the nearest mask pixel (mask != 0): 0 on the
/// mask, +inf everywhere when the mask is empty.
[[nodiscard]] inline float_image distance_to_mask(const gray_image& mask) {
  const auto d2 = squared_distance_transform(mask, true);
  float_image out(mask.width(), mask.height());
  for (std::size_t i = 0; i < d2.size(); ++i) out.pixels()[i] = static_cast<float>(std::sqrt(d2[i]));
  return out;
}

/// Signed distance to the silhouette's outline (see the file comment): negative inside the mask,
/// positive outside, pixels. An empty mask gives +inf everywhere and a full one -inf.
[[nodiscard]] inline float_image signed_distance(const gray_image& mask) {
  const auto to_mask = squared_distance_transform(mask, true);
  const auto to_background = squared_distance_transform(mask, false);
  float_image out(mask.width(), mask.height());
  for (std::size_t i = 0; i < to_mask.size(); ++i) {
    const bool inside = mask.pixels()[i] != 0;
    out.pixels()[i] = static_cast<float>(inside ? 0.5 - std::sqrt(to_background[i]) : std::sqrt(to_mask[i]) - 0.5);
  }
  return out;
}

namespace detail::edt {

/// signed_distance(mask) at pixel (x, y) from the pixels within `radius` (Chebyshev) of it: exact
/// when the nearest pixel of the other label lies within `radius` (Euclidean), since every pixel
/// nearer than that is then in the window too; NaN otherwise.
[[nodiscard]] inline double local_signed_distance(const gray_image& mask, index_t x, index_t y, index_t radius) {
  const bool inside = mask(x, y) != 0;
  index_t best = std::numeric_limits<index_t>::max();
  for (index_t yy = std::max<index_t>(0, y - radius); yy <= std::min(mask.height() - 1, y + radius); ++yy)
    for (index_t xx = std::max<index_t>(0, x - radius); xx <= std::min(mask.width() - 1, x + radius); ++xx)
      if ((mask(xx, yy) != 0) != inside) best = std::min(best, (xx - x) * (xx - x) + (yy - y) * (yy - y));
  if (best > radius * radius) return std::numeric_limits<double>::quiet_NaN();
  const double d = std::sqrt(static_cast<double>(best));
  return static_cast<double>(static_cast<float>(inside ? 0.5 - d : d - 0.5));
}

}  // namespace detail::edt

/// signed_distance(mask).sample(x, y) computed from the pixels near (x, y) only (no transform of
/// the whole image): exact when the outline passes within `radius` pixels of the four pixels the
/// bilinear sample reads (e.g. at a point known to lie near the outline), NaN otherwise.
[[nodiscard]] inline double sample_signed_distance_near(const gray_image& mask, double x, double y, index_t radius) {
  MBK_EXPECTS(!mask.empty() && radius >= 1, "mask", mask.width(), "expected a non-empty mask and radius >= 1");
  const index_t w = mask.width(), h = mask.height();
  // The same clamping and corner choice as float_image::sample.
  const double cx = std::clamp(x, 0.0, static_cast<double>(w - 1)), cy = std::clamp(y, 0.0, static_cast<double>(h - 1));
  const auto x0 = std::min(static_cast<index_t>(cx), std::max<index_t>(w - 2, 0));
  const auto y0 = std::min(static_cast<index_t>(cy), std::max<index_t>(h - 2, 0));
  const index_t x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = cx - static_cast<double>(x0), fy = cy - static_cast<double>(y0);
  const double a = detail::edt::local_signed_distance(mask, x0, y0, radius), b = detail::edt::local_signed_distance(mask, x1, y0, radius),
               c = detail::edt::local_signed_distance(mask, x0, y1, radius), d = detail::edt::local_signed_distance(mask, x1, y1, radius);
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}

}  // namespace mbk::render
