#pragma once
// Fitting a body model to the keypoints of a marker trajectory (a TRC of triangulated BODY_25B
// keypoints): the trajectory's marker names bound through a keypoint map, its units converted to
// metres, and, when asked, only some of its frames fitted (body::fit fits every frame it is given;
// measuring one frame needs that frame and a spread of others for the shape).

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "mbk/body/body_model.hpp"
#include "mbk/body/fit.hpp"
#include "mbk/body/keypoint_map.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/length_units.hpp"
#include "mbk/core/marker_trajectory.hpp"

namespace mbk::body {

struct trajectory_fit {
  fit_result fit;                        ///< rows follow `frames`
  std::vector<index_t> frames;           ///< the trajectory's rows that were fitted, increasing
  std::vector<keypoint_binding> bindings;
  double metres_per_unit = 1.0;

  /// Row of fit.thetas / fit.residuals for trajectory row `frame` (-1 when not fitted).
  [[nodiscard]] index_t row_of(index_t frame) const noexcept {
    const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
    return it != frames.end() && *it == frame ? static_cast<index_t>(it - frames.begin()) : -1;
  }
  /// RMS keypoint distance (m) of fitted row r (NaN when nothing was observed).
  [[nodiscard]] double rms(index_t r) const {
    double sum = 0;
    int n = 0;
    for (index_t k = 0; k < fit.residuals.cols(); ++k)
      if (std::isfinite(fit.residuals(r, k))) {
        sum += fit.residuals(r, k) * fit.residuals(r, k);
        ++n;
      }
    return n ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
  }
};

/// `count` rows spread evenly over [0, frames) plus `include` (when >= 0), increasing, no repeats.
[[nodiscard]] inline std::vector<index_t> spread_frames(index_t frames, index_t count, index_t include = -1) {
  MBK_EXPECTS(frames >= 0 && count >= 1, "spread_frames", count, "expected frames >= 0 and count >= 1");
  std::vector<index_t> out;
  const index_t n = std::min(frames, count);
  for (index_t i = 0; i < n; ++i) out.push_back(n == 1 ? 0 : i * (frames - 1) / (n - 1));
  if (include >= 0 && include < frames) out.push_back(include);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// Fits `m` to the keypoints of `t` named as `map` says, on the rows `frames` (empty: all).
/// Returns fit.status == no_data when fewer than `min_keypoints` keypoints bind (the caller
/// reports the names), or when no fitted frame has enough observations.
template <RealScalar Real>
[[nodiscard]] trajectory_fit fit_trajectory(const body_model<Real>& m, const MarkerTrajectory& t,
                                            std::span<const keypoint_map_entry> map, const fit_options& options = {},
                                            std::vector<index_t> frames = {}, std::size_t min_keypoints = 6) {
  trajectory_fit out;
  out.metres_per_unit = metres_per_length_unit(t.units());
  out.bindings = bind_keypoints(m, std::span<const std::string>(t.marker_names()), map);
  if (frames.empty())
    for (index_t f = 0; f < t.frames(); ++f) frames.push_back(f);
  for (const index_t f : frames)
    MBK_EXPECTS(f >= 0 && f < t.frames(), "frame", f, "expected a row of the trajectory");
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  out.frames = frames;
  if (out.bindings.size() < min_keypoints) return out;
  MatXRowMajor<double> y(static_cast<index_t>(frames.size()), t.channels());
  for (std::size_t i = 0; i < frames.size(); ++i)
    y.row(static_cast<index_t>(i)) = t.channels_view().row(frames[i]) * out.metres_per_unit;
  out.fit = fit(m, out.bindings, y, nullptr, options);
  return out;
}

}  // namespace mbk::body
