#pragma once
// A silhouette view cropped to the mask's bounding box (plus a margin): the camera with its
// principal point moved by the crop's offset and its image size set to the crop's, and the mask's
// pixels inside it. Projection commutes with the crop exactly (lens distortion acts on normalised
// coordinates, before the intrinsics), so fitting in the crop is fitting in the image; a person
// covers a tenth of a 1080p frame, and the distance transforms and renderings of the silhouette
// fit cost in proportion to the pixels.

#include <algorithm>
#include <optional>

#include "mbk/camera/pinhole_camera.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/image.hpp"

namespace mbk::render {

template <class C>
struct cropped_view {
  C camera;
  gray_image mask;
  index_t x0 = 0, y0 = 0;  ///< the crop's top-left pixel in the full image
};

/// Crops `mask` (camera `cam`'s image) to its nonzero pixels' bounding box grown by `margin`
/// pixels on every side (clamped to the image); nullopt when the mask is empty.
template <Scalar T>
[[nodiscard]] std::optional<cropped_view<pinhole_camera<T>>> crop_to_mask(const pinhole_camera<T>& cam, const gray_image& mask,
                                                                          index_t margin) {
  MBK_EXPECTS(margin >= 0, "margin", margin, "expected >= 0 pixels");
  index_t xmin = mask.width(), ymin = mask.height(), xmax = -1, ymax = -1;
  for (index_t y = 0; y < mask.height(); ++y)
    for (index_t x = 0; x < mask.width(); ++x)
      if (mask(x, y) != 0) {
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
  if (xmax < 0) return std::nullopt;
  const index_t x0 = std::max<index_t>(0, xmin - margin), y0 = std::max<index_t>(0, ymin - margin);
  const index_t x1 = std::min(mask.width() - 1, xmax + margin), y1 = std::min(mask.height() - 1, ymax + margin);
  cropped_view<pinhole_camera<T>> out{cam, gray_image(x1 - x0 + 1, y1 - y0 + 1), x0, y0};
  for (index_t y = y0; y <= y1; ++y)
    for (index_t x = x0; x <= x1; ++x) out.mask(x - x0, y - y0) = mask(x, y);
  auto K = cam.intrinsics();
  K.cx -= static_cast<T>(x0);
  K.cy -= static_cast<T>(y0);
  out.camera.set_intrinsics(K);
  out.camera.set_image_size(Vec2<T>(static_cast<T>(x1 - x0 + 1), static_cast<T>(y1 - y0 + 1)));
  return out;
}

}  // namespace mbk::render
