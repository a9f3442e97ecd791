// Winter's residual analysis (filter/residual_analysis.hpp): on signals of known band plus white
// noise of known level, the noise line's intercept estimates the noise, and the cut-off it picks
// filters closer to the truth than the range's ends and near the best candidate; missing samples
// are skipped; bad options are rejected.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/filter/residual_analysis.hpp"

using namespace mbk;

namespace {
struct noisy_signal {
  Eigen::MatrixXd truth, observed;
};
/// `channels` sums of three sines of 0.3-2 Hz (amplitudes 0.02-0.1) plus N(0, sigma) noise,
/// `n` samples at `rate` Hz.
noisy_signal make_signal(unsigned seed, index_t n, index_t channels, double rate, double sigma) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(0.3, 2.0), amp(0.02, 0.1), phase(0, 2 * std::numbers::pi);
  std::normal_distribution<double> noise(0.0, sigma);
  noisy_signal s{Eigen::MatrixXd::Zero(n, channels), {}};
  for (index_t c = 0; c < channels; ++c)
    for (int k = 0; k < 3; ++k) {
      const double f = freq(rng), a = amp(rng), p = phase(rng);
      for (index_t i = 0; i < n; ++i) s.truth(i, c) += a * std::sin(2 * std::numbers::pi * f * static_cast<double>(i) / rate + p);
    }
  s.observed = s.truth;
  for (index_t i = 0; i < s.observed.size(); ++i) s.observed.data()[i] += noise(rng);
  return s;
}
double rms_error_at(const noisy_signal& s, double fc, double rate) {
  Eigen::MatrixXd y = s.observed;
  sosfiltfilt_segments_in_place(butter_sos<double>(2, fc, filter_band::lowpass, rate), y);
  return std::sqrt((y - s.truth).squaredNorm() / static_cast<double>(y.size()));
}
}  // namespace

TEST_CASE("Residual analysis: the noise estimate and a cut-off that beats the range's ends", "[filter][residual]") {
  // Property over random band-limited signals (100 Hz, 10 s, 3 channels) and noise levels
  // (2-10 mm): the intercept estimates the noise within 15 % (measured within 2 %), and the
  // chosen cut-off's error against the truth is a tenth of the error at 1 Hz (the signal
  // removed) and within 1.5x of the best candidate's (measured 1.0-1.35x: Winter's balance of
  // distortion and noise is not the least-error cut-off; it sits above it, here 3.5-4.4 Hz for
  // signals up to 2 Hz), while the least Stein risk picks the best candidate.
  const auto seed = GENERATE(take(8, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const double sigma = std::uniform_real_distribution<double>(0.002, 0.01)(rng);
  const double rate = 100;
  const auto s = make_signal(seed, 1000, 3, rate, sigma);
  const auto r = residual_analysis(s.observed, rate);
  CAPTURE(sigma, r.noise_rms, r.cutoff_hz);
  REQUIRE(r.found);
  CHECK(std::abs(r.noise_rms / sigma - 1) < 0.15);
  const double chosen = rms_error_at(s, r.cutoff_hz, rate);
  double best = std::numeric_limits<double>::infinity();
  for (const double fc : r.cutoffs) best = std::min(best, rms_error_at(s, fc, rate));
  CAPTURE(chosen, best, rms_error_at(s, 1.0, rate), rms_error_at(s, 12.0, rate));
  CHECK(chosen < 0.1 * rms_error_at(s, 1.0, rate));
  CHECK(chosen < 1.5 * best);
  // Stein's risk estimate finds the least-error candidate (measured: the best one, or within
  // 0.1 % of its error).
  const double least_risk = rms_error_at(s, r.least_risk_cutoff_hz, rate);
  CAPTURE(r.least_risk_cutoff_hz, least_risk);
  CHECK(least_risk < 1.05 * best);
  // The risk estimate is the actual error within 15 % at every candidate (measured <= 10.5 %,
  // where the error is mostly passed noise: a difference of the residual and the noise terms).
  for (std::size_t i = 0; i < r.cutoffs.size(); ++i) {
    CAPTURE(r.cutoffs[i]);
    CHECK(std::abs(r.risks[i] / rms_error_at(s, r.cutoffs[i], rate) - 1) < 0.15);
  }
  // The residuals fall as the cut-off rises (each candidate passes more of the signal and noise).
  for (std::size_t i = 1; i < r.residuals.size(); ++i) CHECK(r.residuals[i] <= r.residuals[i - 1] + 1e-12);
}

TEST_CASE("Residual analysis skips missing samples and reports when it cannot decide", "[filter][residual]") {
  // Properties: a gap of NaN in the middle barely moves the result (the runs on either side are
  // analysed, the gap is not counted); a series without a run long enough to filter, or without
  // noise (its line's intercept is not above 0), is not found; bad options are rejected.
  const auto s = make_signal(17, 1000, 3, 100, 0.005);
  const auto whole = residual_analysis(s.observed, 100);
  Eigen::MatrixXd gappy = s.observed;
  gappy.block(480, 0, 40, 3).setConstant(std::numeric_limits<double>::quiet_NaN());
  const auto with_gap = residual_analysis(gappy, 100);
  REQUIRE(whole.found);
  REQUIRE(with_gap.found);
  CHECK(std::abs(with_gap.cutoff_hz - whole.cutoff_hz) < 0.5);
  CHECK(std::abs(with_gap.noise_rms / whole.noise_rms - 1) < 0.05);
  const Eigen::MatrixXd missing = Eigen::MatrixXd::Constant(200, 3, std::numeric_limits<double>::quiet_NaN());
  CHECK(!residual_analysis(missing, 100).found);
  CHECK(!residual_analysis(Eigen::MatrixXd(s.truth.topRows(8)), 100).found);  // too short to filter
  CHECK(!residual_analysis(Eigen::MatrixXd::Zero(500, 2), 100).found);          // no noise at all
  residual_analysis_options bad;
  bad.max_hz = 60;  // above Nyquist at 100 Hz
  CHECK_THROWS_AS(residual_analysis(s.observed, 100, bad), invalid_argument);
  CHECK_THROWS_AS(residual_analysis(s.observed, -1), invalid_argument);
  bad = {};
  bad.order = 3;
  CHECK_THROWS_AS(residual_analysis(s.observed, 100, bad), invalid_argument);
}
