// The pipeline's spike rejection (pipeline/outliers.hpp): a keypoint moving as fast as a
// walker's elbow keeps every genuine sample, and a single 8 cm outlier in it is removed, alone.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "pipeline/outliers.hpp"

namespace {
/// One marker moving on a 3D sinusoid (amplitude a metres, f Hz, 30 fps) plus N(0, noise).
mbk::MarkerTrajectory swinging_marker(double a, double f, double noise, std::mt19937& rng, mbk::index_t frames) {
  mbk::MarkerTrajectory t(std::vector<std::string>{"RElbow"}, frames, 30.0);
  std::normal_distribution<double> n(0.0, noise);
  for (mbk::index_t i = 0; i < frames; ++i) {
    const double w = 2 * std::numbers::pi * f * static_cast<double>(i) / 30.0;
    t.frame(i).row(0) << a * std::sin(w) + n(rng), 0.3 * a * std::cos(w) + n(rng), 1.0 + 0.2 * a * std::sin(2 * w) + n(rng);
  }
  return t;
}
}  // namespace

TEST_CASE("Spike rejection follows fast motion: genuine samples kept, an 8 cm outlier removed alone",
          "[cli][pipeline][outliers]") {
  // Property over random swings (amplitude 5-15 cm, 0.5-1 Hz: up to 0.94 m/s, a walker's elbow)
  // with 2 mm noise, 6 s at 30 fps: nothing is rejected; an 8 cm displacement of one random frame
  // is the only sample rejected. (The plain Hampel identifier's window median lies up to ~30 cm
  // from such samples, so its threshold let 8 cm outliers pass. Faster swings, 25 cm at 1.15 Hz,
  // leave the quadratic residuals large enough that 8 cm passes too.)
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> amp(0.05, 0.15), freq(0.5, 1.0);
  const double a = amp(rng), f = freq(rng);
  CAPTURE(a, f);
  auto clean = swinging_marker(a, f, 0.002, rng, 180);
  auto with_spike = clean;
  CHECK(mbk::pipeline::reject_spikes(clean) == 0);
  const auto frame = static_cast<mbk::index_t>(std::uniform_int_distribution<int>(0, 179)(rng));
  with_spike.frame(frame)(0, 0) += 0.08;
  CAPTURE(frame);
  CHECK(mbk::pipeline::reject_spikes(with_spike) == 1);
  CHECK(std::isnan(with_spike.frame(frame)(0, 0)));
}
