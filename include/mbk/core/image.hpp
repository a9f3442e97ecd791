#pragma once
// gray_image: an 8-bit single-channel raster (silhouette masks, rendered views).
//
// Row-major, top row first; (x, y) = (column, row). Pixel (x, y) is centred on the continuous
// image coordinates (x, y), OpenCV's convention and the one the camera model projects into.

#include <cstdint>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/eigen_types.hpp"

namespace mbk {

class gray_image {
 public:
  gray_image() = default;
  gray_image(index_t width, index_t height, std::uint8_t fill = 0) : width_(width), height_(height) {
    MBK_EXPECTS(width >= 0, "image width", width, "expected >= 0");
    MBK_EXPECTS(height >= 0, "image height", height, "expected >= 0");
    pixels_.assign(static_cast<std::size_t>(width * height), fill);
  }

  [[nodiscard]] index_t width() const noexcept { return width_; }
  [[nodiscard]] index_t height() const noexcept { return height_; }
  [[nodiscard]] bool empty() const noexcept { return pixels_.empty(); }
  [[nodiscard]] bool contains(index_t x, index_t y) const noexcept {
    return x >= 0 && y >= 0 && x < width_ && y < height_;
  }

  [[nodiscard]] std::uint8_t& operator()(index_t x, index_t y) noexcept {
    return pixels_[static_cast<std::size_t>(y * width_ + x)];
  }
  [[nodiscard]] std::uint8_t operator()(index_t x, index_t y) const noexcept {
    return pixels_[static_cast<std::size_t>(y * width_ + x)];
  }

  [[nodiscard]] std::vector<std::uint8_t>& pixels() noexcept { return pixels_; }
  [[nodiscard]] const std::vector<std::uint8_t>& pixels() const noexcept { return pixels_; }

  friend bool operator==(const gray_image&, const gray_image&) = default;

 private:
  index_t width_ = 0;
  index_t height_ = 0;
  std::vector<std::uint8_t> pixels_;
};

}  // namespace mbk
