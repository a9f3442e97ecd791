#pragma once
// Choosing a low-pass cut-off from the data: Winter's residual analysis (D. A. Winter,
// Biomechanics and Motor Control of Human Movement, 4th ed., 2009, section 3.4.4.3).
//
// For each candidate cut-off fc, the residual R(fc) = RMS(x - filtered_fc(x)) over every present
// sample of the channels. Above the signal's band the residual is the noise that passes less and
// less as fc rises: R falls on a straight line, whose intercept a at fc = 0 estimates the noise's
// RMS (a white noise's residual after a low-pass at fc is sigma sqrt(1 - fc / f_Nyquist), near
// linear). Below the band the residual grows above that line with the signal the filter removes.
// The cut-off is where R meets a: the filter then removes as much signal as the noise it leaves
// (Winter's balance between distortion and noise). Here the line is fitted by least squares to
// the candidates in the upper `tail_fraction` of the range and the crossing interpolated linearly
// between the two candidates that straddle a.
//
// Winter's balance is not the least-error cut-off (it sits above it on band-limited signals).
// `least_risk_cutoff_hz` is the candidate that minimises Stein's unbiased risk estimate of the
// error against the noise-free signal, with the intercept as the noise sigma: for a linear
// smoother y^ = A y of y = mu + e, e ~ N(0, sigma^2 I), E|y^ - mu|^2 / n = R^2 - sigma^2 +
// 2 sigma^2 tr(A) / n (C. M. Stein, Ann. Statist. 9(6), 1981), and for the zero-lag filter tr(A)
// / n is the mean over frequency of its response |H(e^{jw})|^2 (the forward and backward passes
// each apply H), up to the record's ends.
//
// The filter is the zero-lag Butterworth of filter/filtfilt.hpp (order/2 sections forward and
// backward, Pose2Sim's convention), segment-wise over missing samples (filter/segments.hpp), so
// the analysis sees exactly the filter it tunes.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"

namespace mbk {

struct residual_analysis_options {
  int order = 4;              ///< overall order (order/2 per pass), as the pipeline's filter
  double min_hz = 1.0;        ///< lowest candidate cut-off
  double max_hz = 12.0;       ///< highest candidate (below Nyquist)
  double step_hz = 0.5;       ///< spacing of the candidates
  double tail_fraction = 0.4; ///< the upper part of the range that the noise line is fitted to
};

struct residual_analysis_result {
  bool found = false;              ///< false: too few samples, or no noise line above 0
  double cutoff_hz = std::numeric_limits<double>::quiet_NaN();
  double noise_rms = std::numeric_limits<double>::quiet_NaN();  ///< the line's intercept a
  double least_risk_cutoff_hz = std::numeric_limits<double>::quiet_NaN();  ///< NaN when not found
  std::vector<double> cutoffs;     ///< candidates (Hz)
  std::vector<double> residuals;   ///< R(fc), the channels' unit
  std::vector<double> risks;       ///< Stein's estimate of the RMS error at each candidate
};

namespace detail {
/// Mean over [0, pi) of |H(e^{jw})|^2 for second-order sections: the per-sample trace of the
/// zero-lag (forward-backward) filter's operator.
inline double zero_lag_mean_response(const sos_matrix<double>& sos, int points = 1024) {
  double sum = 0;
  for (int i = 0; i < points; ++i) {
    const double w = std::numbers::pi * (static_cast<double>(i) + 0.5) / points;
    const std::complex<double> z1 = std::polar(1.0, -w), z2 = z1 * z1;
    std::complex<double> h = 1.0;
    for (index_t k = 0; k < sos.rows(); ++k)
      h *= (sos(k, 0) + sos(k, 1) * z1 + sos(k, 2) * z2) / (sos(k, 3) + sos(k, 4) * z1 + sos(k, 5) * z2);
    sum += std::norm(h);
  }
  return sum / points;
}
}  // namespace detail

/// Winter's residual analysis of the channels (frames x channels, NaN = missing) sampled at
/// `rate` Hz, jointly: one cut-off for all of them (e.g. the x, y, z of one keypoint).
template <class Derived>
[[nodiscard]] residual_analysis_result residual_analysis(const Eigen::MatrixBase<Derived>& channels, double rate,
                                                         const residual_analysis_options& o = {}) {
  MBK_EXPECTS(std::isfinite(rate) && rate > 0, "rate", rate, "expected a positive sampling rate (Hz)");
  MBK_EXPECTS(o.order >= 2 && o.order % 2 == 0, "order", o.order, "expected an even overall order >= 2");
  MBK_EXPECTS(o.min_hz > 0 && o.max_hz > o.min_hz && o.max_hz < rate / 2, "max_hz", o.max_hz,
              "expected 0 < min_hz < max_hz < rate / 2");
  MBK_EXPECTS(o.step_hz > 0, "step_hz", o.step_hz, "expected a positive step");
  MBK_EXPECTS(o.tail_fraction > 0 && o.tail_fraction < 1, "tail_fraction", o.tail_fraction, "expected (0, 1)");
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;
  const Matrix x = channels.template cast<double>();
  residual_analysis_result res;
  std::vector<double> traces;  // tr(A) / n of each candidate's filter (Stein's risk below)
  for (double fc = o.min_hz; fc <= o.max_hz + 1e-9; fc += o.step_hz) {
    Matrix y = x;
    const auto sos = butter_sos<double>(o.order / 2, fc, filter_band::lowpass, rate);
    const auto report = sosfiltfilt_segments_in_place(sos, y);
    if (report.filtered == 0) return res;  // no run long enough to filter
    traces.push_back(detail::zero_lag_mean_response(sos));
    double sum = 0;
    index_t n = 0;
    for (index_t i = 0; i < x.size(); ++i)
      if (std::isfinite(x.data()[i]) && std::isfinite(y.data()[i])) {
        sum += (x.data()[i] - y.data()[i]) * (x.data()[i] - y.data()[i]);
        ++n;
      }
    res.cutoffs.push_back(fc);
    res.residuals.push_back(n ? std::sqrt(sum / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN());
  }
  // The noise line R = a + b fc through the tail of the candidates (least squares).
  const double tail_start = o.max_hz - o.tail_fraction * (o.max_hz - o.min_hz);
  double s1 = 0, sf = 0, sr = 0, sff = 0, sfr = 0;
  for (std::size_t i = 0; i < res.cutoffs.size(); ++i) {
    if (res.cutoffs[i] < tail_start - 1e-9 || !std::isfinite(res.residuals[i])) continue;
    s1 += 1;
    sf += res.cutoffs[i];
    sr += res.residuals[i];
    sff += res.cutoffs[i] * res.cutoffs[i];
    sfr += res.cutoffs[i] * res.residuals[i];
  }
  const double det = s1 * sff - sf * sf;
  if (s1 < 2 || !(std::abs(det) > 0)) return res;
  const double a = (sr * sff - sf * sfr) / det;
  if (!(a > 0)) return res;
  res.noise_rms = a;
  // Stein's unbiased risk per candidate (file comment), and its minimiser.
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < res.cutoffs.size(); ++i) {
    const double risk2 = res.residuals[i] * res.residuals[i] - a * a + 2 * a * a * traces[i];
    res.risks.push_back(std::sqrt(std::max(0.0, risk2)));
    if (risk2 < least) {
      least = risk2;
      res.least_risk_cutoff_hz = res.cutoffs[i];
    }
  }
  // The first candidate from below whose residual is at or under a; interpolated from its
  // neighbour below. A residual under a everywhere puts the cut-off at the lowest candidate.
  for (std::size_t i = 0; i < res.cutoffs.size(); ++i) {
    if (!(res.residuals[i] <= a)) continue;
    if (i == 0) {
      res.cutoff_hz = res.cutoffs[0];
    } else {
      const double r0 = res.residuals[i - 1], r1 = res.residuals[i];
      const double t = r0 > r1 ? (r0 - a) / (r0 - r1) : 1.0;
      res.cutoff_hz = res.cutoffs[i - 1] + t * (res.cutoffs[i] - res.cutoffs[i - 1]);
    }
    res.found = true;
    return res;
  }
  return res;  // never reaches the noise line: no cut-off in the range balances the two
}

}  // namespace mbk
