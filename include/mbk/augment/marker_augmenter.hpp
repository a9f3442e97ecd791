#pragma once
// marker_augmenter: a trained network that predicts anatomical markers from a few keypoint
// trajectories (OpenCap's marker augmenter and any model of the same form), and the description of
// how its inputs and outputs relate to marker positions.
//
// For every frame, with r the reference position (the mean of `reference_of`, e.g. OpenCap's
// midHip = (RHip + LHip) / 2) and s the position scale (the subject's height in m, or 1):
//   features = [(p_1 - r) / s, ..., (p_K - r) / s, extra features (height m, mass kg)]
//   input    = (features - mean) / std                      (mean, std: one value per feature)
//   marker_j = output_j * s + r                              (output: 3 values per marker)
// The network runs over the whole sequence (it is recurrent), so a frame's markers depend on
// the frames before it. Class invariant: the sizes of all of these agree with the network's.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/nn/sequential.hpp"

namespace mbk::augment {

/// A per-subject value appended to the position features.
enum class extra_feature { height, mass };

/// "height" / "mass".
[[nodiscard]] constexpr std::string_view feature_name(extra_feature f) noexcept {
  return f == extra_feature::height ? "height" : "mass";
}
[[nodiscard]] constexpr std::optional<extra_feature> feature_from_name(std::string_view name) noexcept {
  if (name == "height") return extra_feature::height;
  if (name == "mass") return extra_feature::mass;
  return std::nullopt;
}

/// What positions are divided by before the network and multiplied by after it.
enum class position_scale { height, none };

[[nodiscard]] constexpr std::string_view scale_name(position_scale s) noexcept {
  return s == position_scale::height ? "height" : "none";
}
[[nodiscard]] constexpr std::optional<position_scale> scale_from_name(std::string_view name) noexcept {
  if (name == "height") return position_scale::height;
  if (name == "none") return position_scale::none;
  return std::nullopt;
}

/// The subject-level inputs of an augmenter.
struct subject {
  double height_m = 0;
  double mass_kg = 0;
};

/// Everything but the network: which markers go in and come out, and how they are normalised.
struct augmenter_io {
  std::vector<std::string> input_markers;   ///< keypoints read, in feature order
  std::string reference_name = "midHip";    ///< for messages
  std::vector<std::string> reference_of;    ///< markers averaged into the reference position
  std::vector<extra_feature> extra_features = {extra_feature::height, extra_feature::mass};
  position_scale scale = position_scale::height;
  Eigen::VectorXd input_mean;               ///< one per feature; empty: 0
  Eigen::VectorXd input_std;                ///< one per feature; empty: 1
  std::vector<std::string> output_markers;  ///< markers predicted, in output order
};

template <std::floating_point T>
class marker_augmenter {
 public:
  using scalar_type = T;

  /// Throws mbk::invalid_argument when the description does not fit the network (feature and
  /// output counts, normalisation sizes, a zero or non-finite std, empty or repeated names).
  marker_augmenter(nn::sequential<T> network, augmenter_io io) : network_(std::move(network)), io_(std::move(io)) {
    const index_t features = 3 * static_cast<index_t>(io_.input_markers.size()) +
                             static_cast<index_t>(io_.extra_features.size());
    MBK_EXPECTS(!io_.input_markers.empty(), "input_markers", "none", "expected at least one input marker");
    MBK_EXPECTS(!io_.output_markers.empty(), "output_markers", "none", "expected at least one output marker");
    MBK_EXPECTS(!io_.reference_of.empty(), "reference_marker.mean_of", "none",
                "expected at least one marker to define " + io_.reference_name);
    MBK_EXPECTS(features == network_.input_size(), "input features (3 x input markers + extra features)", features,
                "expected the network's input size " + std::to_string(network_.input_size()));
    MBK_EXPECTS(3 * static_cast<index_t>(io_.output_markers.size()) == network_.output_size(),
                "outputs (3 x output markers)", 3 * io_.output_markers.size(),
                "expected the network's output size " + std::to_string(network_.output_size()));
    MBK_EXPECTS(network_.returns_sequences(), "network", "returns the last step only",
                "expected a network that returns one output per frame");
    check_normalisation(io_.input_mean, "input_mean", features, false);
    check_normalisation(io_.input_std, "input_std", features, true);
    check_unique(io_.input_markers, "input_markers");
    check_unique(io_.output_markers, "output_markers");
  }

  [[nodiscard]] const nn::sequential<T>& network() const noexcept { return network_; }
  [[nodiscard]] const augmenter_io& io() const noexcept { return io_; }
  [[nodiscard]] const std::vector<std::string>& input_markers() const noexcept { return io_.input_markers; }
  [[nodiscard]] const std::vector<std::string>& output_markers() const noexcept { return io_.output_markers; }
  [[nodiscard]] index_t feature_count() const noexcept { return network_.input_size(); }

  /// The markers a trajectory must contain: the inputs, then the reference markers not already
  /// among them.
  [[nodiscard]] std::vector<std::string> required_markers() const {
    std::vector<std::string> all = io_.input_markers;
    for (const auto& r : io_.reference_of)
      if (std::find(all.begin(), all.end(), r) == all.end()) all.push_back(r);
    return all;
  }

  /// Normalised input features of one frame: positions (3 per input marker, in input order),
  /// reference position r and subject; writes feature_count() values to `out`.
  void features(const Eigen::Ref<const RowsX3<double>>& positions, const Vec3<double>& reference, const subject& s,
                std::span<T> out) const {
    const double scale = position_scale_of(s);
    const index_t k = static_cast<index_t>(io_.input_markers.size());
    for (index_t m = 0; m < k; ++m)
      for (index_t d = 0; d < 3; ++d) out[static_cast<std::size_t>(3 * m + d)] = static_cast<T>(normalise(
                                          3 * m + d, (positions(m, d) - reference(d)) / scale));
    for (std::size_t e = 0; e < io_.extra_features.size(); ++e) {
      const index_t f = 3 * k + static_cast<index_t>(e);
      const double value = io_.extra_features[e] == extra_feature::height ? s.height_m : s.mass_kg;
      out[static_cast<std::size_t>(f)] = static_cast<T>(normalise(f, value));
    }
  }

  /// Position of output marker j from the network output of one frame (3 values per marker).
  [[nodiscard]] Vec3<double> marker_position(std::span<const T> output, index_t j, const Vec3<double>& reference,
                                             const subject& s) const {
    const double scale = position_scale_of(s);
    Vec3<double> p;
    for (index_t d = 0; d < 3; ++d) p(d) = static_cast<double>(output[static_cast<std::size_t>(3 * j + d)]) * scale + reference(d);
    return p;
  }

  [[nodiscard]] double position_scale_of(const subject& s) const noexcept {
    return io_.scale == position_scale::height ? s.height_m : 1.0;
  }

  /// The same augmenter with the network converted to U.
  template <std::floating_point U>
  [[nodiscard]] marker_augmenter<U> cast() const {
    return marker_augmenter<U>(network_.template cast<U>(), io_);
  }

 private:
  [[nodiscard]] double normalise(index_t f, double x) const {
    if (io_.input_mean.size() > 0) x -= io_.input_mean(f);
    if (io_.input_std.size() > 0) x /= io_.input_std(f);
    return x;
  }
  static void check_normalisation(const Eigen::VectorXd& v, const char* name, index_t features, bool is_std) {
    if (v.size() == 0) return;
    MBK_EXPECTS(v.size() == features, std::string(name) + " size", v.size(),
                "expected one value per input feature (" + std::to_string(features) + ")");
    for (index_t i = 0; i < v.size(); ++i)
      MBK_EXPECTS(std::isfinite(v(i)) && (!is_std || v(i) > 0), std::string(name) + "[" + std::to_string(i) + "]", v(i),
                  is_std ? "expected a positive finite standard deviation" : "expected a finite mean");
  }
  static void check_unique(const std::vector<std::string>& names, const char* what) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      MBK_EXPECTS(!names[i].empty(), std::string(what) + "[" + std::to_string(i) + "]", "\"\"", "expected a marker name");
      for (std::size_t j = 0; j < i; ++j)
        MBK_EXPECTS(names[i] != names[j], std::string(what) + "[" + std::to_string(i) + "]", names[i],
                    "expected unique names (also at index " + std::to_string(j) + ")");
    }
  }

  nn::sequential<T> network_;
  augmenter_io io_;
};

}  // namespace mbk::augment
