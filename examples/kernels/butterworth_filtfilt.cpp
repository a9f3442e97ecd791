// Zero-phase Butterworth low-pass (mbk/filter/butterworth.hpp + filtfilt.hpp, = scipy's
// butter(output='sos') + sosfiltfilt): a 1 Hz movement with 20 Hz jitter, sampled at 100 Hz,
// filtered at 6 Hz keeps the movement without phase lag and removes the jitter.
#include <cmath>
#include <cstdio>
#include <numbers>

#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"

int main() {
  const double fs = 100.0, two_pi = 2.0 * std::numbers::pi;
  Eigen::VectorXd movement(300), noisy(300);
  for (Eigen::Index i = 0; i < movement.size(); ++i) {
    const double t = static_cast<double>(i) / fs;
    movement[i] = std::sin(two_pi * 1.0 * t);
    noisy[i] = movement[i] + 0.2 * std::sin(two_pi * 20.0 * t);
  }
  const auto sos = mbk::butter_sos(4, 6.0, mbk::filter_band::lowpass, fs);  // order 4, 6 Hz
  const Eigen::VectorXd smooth = mbk::sosfiltfilt(sos, noisy);
  // Away from the ends (the padding's transient), the filtered series is the movement.
  const double before = (noisy - movement).segment(50, 200).cwiseAbs().maxCoeff();
  const double after = (smooth - movement).segment(50, 200).cwiseAbs().maxCoeff();
  std::printf("%ld sections; max error vs the 1 Hz movement: %.4f before, %.2e after\n",
              static_cast<long>(sos.rows()), before, after);
  return after < 1e-3 && before > 0.1 ? 0 : 1;
}
