#pragma once
// What a triangulation consumes per view: a 2D observation (x, y) in pixels with a confidence.
//
// observation_traits is the opt-in point for foreign types (mp-units' style): specialise it for a
// detector's keypoint struct and the kernels accept ranges of that struct directly. Provided:
// mbk::observation2d<T> and any Eigen 3-vector (x, y, confidence), which is what one keypoint of
// mbk::Keypoints2D is.

#include <cmath>
#include <concepts>
#include <ranges>
#include <type_traits>

#include "mbk/camera/concepts.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/scalar.hpp"

namespace mbk {

template <RealScalar T = double>
struct observation2d {
  T x = missing<T>();
  T y = missing<T>();
  T confidence = missing<T>();
};

template <class O>
struct observation_traits;

template <RealScalar T>
struct observation_traits<observation2d<T>> {
  using scalar_type = T;
  [[nodiscard]] static T x(const observation2d<T>& o) noexcept { return o.x; }
  [[nodiscard]] static T y(const observation2d<T>& o) noexcept { return o.y; }
  [[nodiscard]] static T confidence(const observation2d<T>& o) noexcept { return o.confidence; }
};

template <class V>
  requires EigenFixedSize<V, 3, 1>
struct observation_traits<V> {
  using scalar_type = typename std::remove_cvref_t<V>::Scalar;
  [[nodiscard]] static scalar_type x(const V& o) { return o[0]; }
  [[nodiscard]] static scalar_type y(const V& o) { return o[1]; }
  [[nodiscard]] static scalar_type confidence(const V& o) { return o[2]; }
};

/// A pixel observation with a confidence, readable through observation_traits.
template <class O>
concept Observation2D = requires(const O& o) {
  typename observation_traits<O>::scalar_type;
  requires RealScalar<typename observation_traits<O>::scalar_type>;
  { observation_traits<O>::x(o) } -> std::convertible_to<typename observation_traits<O>::scalar_type>;
  { observation_traits<O>::y(o) } -> std::convertible_to<typename observation_traits<O>::scalar_type>;
  { observation_traits<O>::confidence(o) } -> std::convertible_to<typename observation_traits<O>::scalar_type>;
};

/// One observation per camera, in camera order.
template <class R>
concept ObservationRange = std::ranges::random_access_range<R> && std::ranges::sized_range<R> &&
                           Observation2D<std::ranges::range_value_t<R>>;

/// The observation of a view as plain numbers.
template <Observation2D O>
[[nodiscard]] observation2d<typename observation_traits<O>::scalar_type> to_observation(const O& o) {
  using tr = observation_traits<O>;
  return {tr::x(o), tr::y(o), tr::confidence(o)};
}

/// Whether a view takes part in a triangulation: x, y and the confidence are finite, and the
/// confidence is >= min_confidence and > 0 (a zero weight would add two zero rows to the DLT;
/// Pose2Sim counts such a view as excluded too). NaN means "not detected".
template <RealScalar T>
[[nodiscard]] bool usable(const observation2d<T>& o, T min_confidence) noexcept {
  return std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.confidence) && o.confidence > T(0) &&
         o.confidence >= min_confidence;
}

/// Something the DLT can take a 3x4 projection matrix from: a ProjectiveCamera, or a 3x4 matrix.
template <class C>
concept ProjectionSource = ProjectiveCamera<C> || EigenFixedSize<C, 3, 4>;

template <ProjectionSource C>
[[nodiscard]] auto projection_matrix(const C& c) {
  if constexpr (ProjectiveCamera<C>)
    return c.projection().eval();
  else
    return c.eval();
}

}  // namespace mbk
