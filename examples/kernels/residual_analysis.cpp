// Choosing a low-pass cut-off from the data (mbk/filter/residual_analysis.hpp): a 1.5 Hz
// movement plus 5 mm of white noise, 100 Hz, 10 s. The residual analysis estimates the noise and
// picks the cut-off of least estimated error (Stein's risk), and that cut-off filters closer to
// the movement than the fixed 12 Hz one.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/filter/residual_analysis.hpp"

int main() {
  const double fs = 100.0, two_pi = 2.0 * std::numbers::pi;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.005);
  Eigen::VectorXd movement(1000), observed(1000);
  for (Eigen::Index i = 0; i < movement.size(); ++i) {
    movement[i] = 0.1 * std::sin(two_pi * 1.5 * static_cast<double>(i) / fs);
    observed[i] = movement[i] + noise(rng);
  }
  const auto r = mbk::residual_analysis(observed, fs);  // candidates 1-12 Hz
  const auto error_at = [&](double fc) {
    const Eigen::VectorXd y = mbk::sosfiltfilt(mbk::butter_sos(2, fc, mbk::filter_band::lowpass, fs), observed);
    return std::sqrt((y - movement).squaredNorm() / static_cast<double>(y.size()));
  };
  std::printf("noise %.2f mm (true 5.00), least-risk cut-off %.1f Hz: error %.2f mm (12 Hz: %.2f mm)\n",
              1000 * r.noise_rms, r.least_risk_cutoff_hz, 1000 * error_at(r.least_risk_cutoff_hz), 1000 * error_at(12.0));
  return r.found && std::abs(r.noise_rms / 0.005 - 1) < 0.1 && error_at(r.least_risk_cutoff_hz) < error_at(12.0) ? 0 : 1;
}
