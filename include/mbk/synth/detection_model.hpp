#pragma once
// What a 2D keypoint detector makes of a view: the error model of the synthetic capture.
//
// Input: for every camera, frame and keypoint the exact (distorted) pixel of the true 3D keypoint
// and whether it is visible (inside the image, not hidden by the body or an object). Output: the
// detections an OpenPose-like detector would report, with these effects (all rates per
// observation unless stated):
// - visible keypoints: isotropic Gaussian pixel noise of standard deviation `noise_px`,
//   confidence uniform in [visible_confidence_min, visible_confidence_max];
// - hidden keypoints, and visible ones that are randomly occluded with probability `occlusion`
//   (clothing, other objects, motion blur): the detector still guesses, with `occluded_noise_factor`
//   times the noise and a low confidence in [occluded_confidence_min, occluded_confidence_max];
// - outliers with probability `outliers`: a confident detection on the wrong place (a point
//   uniformly within `outlier_radius_px` of the truth, confidence as for visible keypoints);
// - left/right swaps with probability `swaps` per camera and frame: every L/R keypoint pair of
//   the skeleton exchanges its detection (the detector's classic confusion);
// - missed frames with probability `missed_frames` per camera and frame: nobody detected (NaN);
// - keypoints projecting outside the image are missing (NaN).
// Deterministic for a seed on every platform: a SplitMix64 generator and Box-Muller normals
// (the standard library's distributions are implementation-defined).

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/keypoints.hpp"

namespace mbk::synth {

/// SplitMix64 (Steele, Lea & Flood 2014): small, fast, and its sequence is fixed by the seed.
class random_stream {
 public:
  explicit random_stream(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept { return double(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  bool bernoulli(double p) noexcept { return uniform() < p; }
  /// Standard normal by the Box-Muller transform.
  double normal() noexcept {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::uint64_t state_;
};

struct detection_options {
  double noise_px = 2.0;
  double occlusion = 0.10;
  double outliers = 0.02;
  double swaps = 0.0;
  double missed_frames = 0.0;
  double outlier_radius_px = 150.0;
  double occluded_noise_factor = 4.0;
  double visible_confidence_min = 0.7, visible_confidence_max = 0.95;
  double occluded_confidence_min = 0.05, occluded_confidence_max = 0.45;

  void validate() const {
    const auto rate = [](const char* name, double p) {
      MBK_EXPECTS(p >= 0.0 && p <= 1.0, name, p, "expected a probability in [0, 1]");
    };
    MBK_EXPECTS(noise_px >= 0.0 && std::isfinite(noise_px), "noise_px", noise_px, "expected >= 0 pixels");
    rate("occlusion", occlusion);
    rate("outliers", outliers);
    rate("swaps", swaps);
    rate("missed_frames", missed_frames);
    MBK_EXPECTS(visible_confidence_min <= visible_confidence_max && occluded_confidence_min <= occluded_confidence_max,
                "confidence range", visible_confidence_min, "expected min <= max");
  }
};

/// The ideal views of a capture: exact pixels (NaN when behind a camera) and visibility.
struct ideal_views {
  index_t cameras = 0, frames = 0, keypoints = 0;
  std::vector<double> pixels;    ///< cameras x frames x keypoints x 2
  std::vector<std::uint8_t> visible;  ///< cameras x frames x keypoints (1 = visible)

  ideal_views() = default;
  ideal_views(index_t c, index_t f, index_t k)
      : cameras(c), frames(f), keypoints(k),
        pixels(static_cast<std::size_t>(c * f * k * 2), std::nan("")),
        visible(static_cast<std::size_t>(c * f * k), 0) {}
  [[nodiscard]] std::size_t index(index_t c, index_t f, index_t k) const noexcept {
    return static_cast<std::size_t>((c * frames + f) * keypoints + k);
  }
};

/// Pairs (left, right) of keypoint indices whose names differ only by a leading 'L' / 'R'.
[[nodiscard]] inline std::vector<std::pair<index_t, index_t>> left_right_pairs(const std::vector<std::string>& names) {
  std::vector<std::pair<index_t, index_t>> out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].size() < 2 || names[i][0] != 'L') continue;
    const std::string right = "R" + names[i].substr(1);
    for (std::size_t j = 0; j < names.size(); ++j)
      if (names[j] == right) out.emplace_back(index_t(i), index_t(j));
  }
  return out;
}

/// Applies the detector model to `views`; `image_sizes` are (width, height) per camera.
[[nodiscard]] inline Keypoints2D detect(const ideal_views& views, const std::vector<std::string>& camera_names,
                                        const std::vector<std::string>& keypoint_names,
                                        const std::vector<std::pair<double, double>>& image_sizes,
                                        const detection_options& opt, std::uint64_t seed) {
  opt.validate();
  MBK_EXPECTS(index_t(camera_names.size()) == views.cameras, "camera_names", camera_names.size(),
              "expected one name per camera of the views");
  MBK_EXPECTS(index_t(keypoint_names.size()) == views.keypoints, "keypoint_names", keypoint_names.size(),
              "expected one name per keypoint of the views");
  MBK_EXPECTS(index_t(image_sizes.size()) == views.cameras, "image_sizes", image_sizes.size(), "expected one per camera");
  Keypoints2D out(camera_names, keypoint_names, views.frames);
  const auto pairs = left_right_pairs(keypoint_names);
  random_stream rng(seed);
  for (index_t c = 0; c < views.cameras; ++c) {
    const auto [w, h] = image_sizes[std::size_t(c)];
    for (index_t f = 0; f < views.frames; ++f) {
      // Draw the per-frame events first so that the stream does not depend on the outcome.
      const bool missed = rng.bernoulli(opt.missed_frames);
      const bool swapped = rng.bernoulli(opt.swaps);
      for (index_t k = 0; k < views.keypoints; ++k) {
        const std::size_t i = views.index(c, f, k);
        const double x = views.pixels[2 * i], y = views.pixels[2 * i + 1];
        const bool occluded = views.visible[i] == 0 || rng.bernoulli(opt.occlusion);
        const bool outlier = rng.bernoulli(opt.outliers);
        const double n1 = rng.normal(), n2 = rng.normal(), u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
        if (missed || !(std::isfinite(x) && std::isfinite(y))) continue;
        if (x < 0 || y < 0 || x > w - 1 || y > h - 1) continue;  // out of the picture
        auto obs = out.at(c, f, k);
        if (outlier) {
          const double r = opt.outlier_radius_px * std::sqrt(u1), a = 2 * M_PI * u2;
          obs << x + r * std::cos(a), y + r * std::sin(a),
              opt.visible_confidence_min + (opt.visible_confidence_max - opt.visible_confidence_min) * u3;
        } else if (occluded) {
          const double s = opt.noise_px * opt.occluded_noise_factor;
          obs << x + s * n1, y + s * n2,
              opt.occluded_confidence_min + (opt.occluded_confidence_max - opt.occluded_confidence_min) * u3;
        } else {
          obs << x + opt.noise_px * n1, y + opt.noise_px * n2,
              opt.visible_confidence_min + (opt.visible_confidence_max - opt.visible_confidence_min) * u3;
        }
      }
      if (swapped && !missed) {
        auto frame = out.frame(c, f);
        for (const auto& [l, r] : pairs) frame.row(l).swap(frame.row(r));
      }
    }
  }
  return out;
}

}  // namespace mbk::synth
