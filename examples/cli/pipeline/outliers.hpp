#pragma once
// Spike rejection on triangulated keypoints, before gap filling and filtering: an outlier
// identifier in the manner of Hampel's (Hampel 1974; Pearson 2002 for its use on series), with
// the window's median replaced by a local quadratic so that it follows motion. For every marker
// and frame f, with the window W of the other present samples among the 2h + 1 frames centred
// on f (times t relative to f):
//   q(t) = the least-squares quadratic through W (per coordinate), p = q(0) the prediction at f,
//   r_i  = |x_i - q(t_i)| for i in W,   s = 1.4826 median_i r_i   (a robust standard deviation),
//   x_f is rejected (set missing) when |x_f - p| > max(k s, floor).
// Why the quadratic: the plain Hampel identifier measures each sample against the window's
// median, and a swinging arm's window median is far from every sample (at 1 m/s the window spans
// 45 cm), so its scale grows with the speed and an 8 cm elbow outlier passes (measured on the
// synthetic walk: docs/accuracy_diagnostics.md, fourth pass). A quadratic through +-h frames
// leaves millimetres of a gait-like motion at the centre (the window is symmetric, so the odd
// terms vanish there), and leaving x_f out of the fit keeps a spike from hiding itself.
// Why spikes are there at all: the triangulation keeps a point whenever some camera set
// reprojects within the threshold, and when a keypoint is hidden from both lateral cameras the
// anterior and posterior cameras, which face each other, see it along nearly the same line, so
// its depth is unconstrained (metres off on synthetic captures) while the reprojection error
// stays small. A 6 Hz low-pass does not remove such spikes (it spreads them over neighbouring
// frames), and IK then bends the whole chain towards them. The floor keeps the identifier from
// rejecting genuine motion where the fit is near perfect (s near 0).

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/median.hpp"

namespace mbk::pipeline {

struct spike_options {
  index_t half_window = 7;  ///< h: frames on each side (0.23 s at 30 fps)
  double k = 3.0;           ///< threshold in robust standard deviations
  double floor_m = 0.03;    ///< never reject a sample closer than this to the prediction
};

namespace detail::spikes {
inline double median(std::vector<double>& v) { return median_in_place(v); }
}  // namespace detail::spikes

/// Sets the rejected samples of `t` to NaN (see the file comment); returns how many.
inline long reject_spikes(MarkerTrajectory& t, const spike_options& o = {}) {
  const index_t F = t.frames();
  long rejected = 0;
  std::vector<double> residual, times;
  std::vector<Vec3<double>> samples;
  std::vector<char> reject(static_cast<std::size_t>(F));
  for (index_t k = 0; k < t.markers(); ++k) {
    std::fill(reject.begin(), reject.end(), 0);
    for (index_t f = 0; f < F; ++f) {
      const Vec3<double> x = t.frame(f).row(k).transpose();
      if (!x.allFinite()) continue;
      samples.clear();
      times.clear();
      for (index_t g = std::max<index_t>(0, f - o.half_window); g <= std::min(F - 1, f + o.half_window); ++g) {
        const Vec3<double> y = t.frame(g).row(k).transpose();
        if (g == f || !y.allFinite()) continue;
        samples.push_back(y);
        times.push_back(static_cast<double>(g - f));
      }
      if (samples.size() < 5) continue;  // too few samples to tell a spike from motion
      // The quadratic's coefficients (rows: constant, t, t^2; a column per coordinate) from its
      // 3 x 3 normal equations (t is a few frames, so they are well conditioned).
      Mat3<double> AtA = Mat3<double>::Zero(), AtY = Mat3<double>::Zero();
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const Vec3<double> a(1.0, times[i], times[i] * times[i]);
        AtA += a * a.transpose();
        AtY += a * samples[i].transpose();
      }
      const Mat3<double> coef = AtA.ldlt().solve(AtY);
      residual.clear();
      for (std::size_t i = 0; i < samples.size(); ++i)
        residual.push_back((samples[i] - coef.transpose() * Vec3<double>(1.0, times[i], times[i] * times[i])).norm());
      const double s = 1.4826 * detail::spikes::median(residual);
      if ((x - coef.row(0).transpose()).norm() > std::max(o.k * s, o.floor_m)) reject[static_cast<std::size_t>(f)] = 1;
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
