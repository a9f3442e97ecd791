#pragma once
// Spike rejection on triangulated keypoints, before gap filling and filtering: a Hampel
// identifier on the 3D positions (Hampel 1974; Pearson 2002 for its use on series). For every
// marker and frame f, with the window W of the 2h + 1 frames centred on f (present samples only):
//   m    = component-wise median of the positions in W,
//   d_i  = |x_i - m| for i in W,   s = 1.4826 median_i d_i   (the MAD scaled to a standard deviation),
//   x_f is rejected (set missing) when |x_f - m| > max(k s, floor).
// Why it is needed: the triangulation keeps a point whenever some camera set reprojects within
// the threshold, and when a keypoint is hidden from both lateral cameras the anterior and
// posterior cameras, which face each other, see it along nearly the same line, so its depth
// is unconstrained (metres off on synthetic captures) while the reprojection error stays small.
// A 6 Hz low-pass does not remove such spikes (it spreads them over neighbouring frames), and
// IK then bends the whole chain towards them. The floor keeps the identifier from rejecting
// genuine motion in windows where the keypoint barely moves (s near 0).

#include <algorithm>
#include <cmath>
#include <vector>

#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/median.hpp"

namespace mbk::pipeline {

struct spike_options {
  index_t half_window = 7;  ///< h: frames on each side (0.23 s at 30 fps)
  double k = 3.0;           ///< threshold in robust standard deviations
  double floor_m = 0.03;    ///< never reject a sample closer than this to the window median
};

namespace detail::spikes {
inline double median(std::vector<double>& v) { return median_in_place(v); }
}  // namespace detail::spikes

/// Sets the rejected samples of `t` to NaN (see the file comment); returns how many.
inline long reject_spikes(MarkerTrajectory& t, const spike_options& o = {}) {
  const index_t F = t.frames();
  long rejected = 0;
  std::vector<double> c[3], d;
  std::vector<Vec3<double>> window;
  std::vector<char> reject(static_cast<std::size_t>(F));
  for (index_t k = 0; k < t.markers(); ++k) {
    std::fill(reject.begin(), reject.end(), 0);
    for (index_t f = 0; f < F; ++f) {
      const Vec3<double> x = t.frame(f).row(k).transpose();
      if (!x.allFinite()) continue;
      window.clear();
      for (index_t g = std::max<index_t>(0, f - o.half_window); g <= std::min(F - 1, f + o.half_window); ++g) {
        const Vec3<double> y = t.frame(g).row(k).transpose();
        if (y.allFinite()) window.push_back(y);
      }
      if (window.size() < 5) continue;  // too few samples to tell a spike from motion
      Vec3<double> m;
      for (int a = 0; a < 3; ++a) {
        c[a].clear();
        for (const auto& y : window) c[a].push_back(y[a]);
        m[a] = detail::spikes::median(c[a]);
      }
      d.clear();
      for (const auto& y : window) d.push_back((y - m).norm());
      const double s = 1.4826 * detail::spikes::median(d);
      if ((x - m).norm() > std::max(o.k * s, o.floor_m)) reject[static_cast<std::size_t>(f)] = 1;
    }
    // Decide on the original samples first, then remove, so a spike does not hide its neighbours.
    for (index_t f = 0; f < F; ++f)
      if (reject[static_cast<std::size_t>(f)]) {
        t.frame(f).row(k).setConstant(std::numeric_limits<double>::quiet_NaN());
        ++rejected;
      }
  }
  return rejected;
}

}  // namespace mbk::pipeline
