#pragma once
// OpenSim's own signal conditioning of coordinates (OpenSim/Common/Signal.cpp and Storage.cpp,
// opensim-core 4.x), reproduced so that mbk's inverse dynamics can match OpenSim's
// InverseDynamicsTool:
//
//  - odd_reflect_pad (Signal::Pad, Storage::pad): p samples prepended and appended, each the
//    reflection of a sample through the end value: 2 x_0 - x_{p..1} before, 2 x_{n-1} - x_{n-2..n-1-p}
//    after (value and slope preserved). The InverseDynamicsTool pads by n / 2 (integer division)
//    and pads the time column the same way, so padded times mirror the real ones.
//  - opensim_lowpass_iir (Signal::LowpassIIR): a third-order Butterworth low-pass by the bilinear
//    transform with pre-warping, wa = tan(pi fc T),
//      H(z) = wa^3 (1 + z^-1)^3 / den,  den = (wa + 1)(wa^2 + wa + 1) normalised, i.e.
//      a = wa^3 / den [1 3 3 1],
//      b = [1, (3 wa^3 + 2 wa^2 - 2 wa - 3) / den, (3 wa^3 - 2 wa^2 - 2 wa + 3) / den,
//           (wa - 1)(wa^2 - wa + 1) / den]
//    (the same coefficients as scipy's butter(3, fc, fs = 1/T)), run forward with the first three
//    outputs set to the inputs, then the same on the reversed output, and reversed back. The cut-off
//    is lowered to 0.49 fs when it is not below fs / 2 (OpenSim warns and does the same).
// Storage::lowpassIIR first resamples a non-uniform series at its smallest time step (when the
// mean step exceeds it by more than machine epsilon); the kinetics differentiation does that step
// (kinetics/coordinate_derivatives.hpp).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"

namespace mbk {

/// x extended by `pad` samples at each end, reflected and negated through the end values.
template <class Vec>
[[nodiscard]] VecX<double> odd_reflect_pad(const Vec& x, index_t pad) {
  const index_t n = static_cast<index_t>(x.size());
  MBK_EXPECTS(pad >= 0 && pad < n, "pad", pad, "expected 0 <= pad < number of samples");
  VecX<double> out(n + 2 * pad);
  for (index_t i = 0; i < pad; ++i) out[i] = 2.0 * x[0] - x[pad - i];
  for (index_t i = 0; i < n; ++i) out[pad + i] = x[i];
  for (index_t i = 0; i < pad; ++i) out[pad + n + i] = 2.0 * x[n - 1] - x[n - 2 - i];
  return out;
}

/// Numerator (a) and denominator (b) of OpenSim's third-order low-pass, OpenSim's naming.
struct opensim_iir_coefficients {
  std::array<double, 4> a{}, b{};
};

[[nodiscard]] inline opensim_iir_coefficients opensim_lowpass_coefficients(double dt, double cutoff) {
  MBK_EXPECTS(std::isfinite(dt) && dt > 0.0, "sample interval", dt, "expected > 0 s");
  MBK_EXPECTS(std::isfinite(cutoff) && cutoff > 0.0, "cut-off frequency", cutoff, "expected > 0 Hz");
  const double fs = 1.0 / dt;
  if (cutoff >= 0.5 * fs) cutoff = 0.49 * fs;
  const double wa = std::tan(std::numbers::pi * cutoff * dt), wa2 = wa * wa, wa3 = wa2 * wa;
  const double den = (wa + 1.0) * (wa2 + wa + 1.0);
  opensim_iir_coefficients c;
  c.a = {wa3 / den, 3.0 * wa3 / den, 3.0 * wa3 / den, wa3 / den};
  c.b = {1.0, (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / den, (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / den,
         (wa - 1.0) * (wa2 - wa + 1.0) / den};
  return c;
}

namespace detail {
/// One causal pass of OpenSim's recursion over `in` into `out` (the first three outputs copy the
/// inputs, the fourth onwards follow the difference equation).
inline void opensim_iir_pass(const opensim_iir_coefficients& c, const double* in, double* out, index_t n) {
  for (index_t i = 0; i < std::min<index_t>(n, 3); ++i) out[i] = in[i];
  for (index_t i = 3; i < n; ++i)
    out[i] = c.a[0] * in[i] + c.a[1] * in[i - 1] + c.a[2] * in[i - 2] + c.a[3] * in[i - 3] - c.b[1] * out[i - 1] -
             c.b[2] * out[i - 2] - c.b[3] * out[i - 3];
}
}  // namespace detail

/// OpenSim's zero-phase third-order low-pass (Signal::LowpassIIR) of a uniformly sampled series.
/// Requires at least 4 finite samples.
template <class Vec>
[[nodiscard]] VecX<double> opensim_lowpass_iir(const Vec& x, double dt, double cutoff) {
  const index_t n = static_cast<index_t>(x.size());
  MBK_EXPECTS(n >= 4, "samples", n, "expected at least 4 to filter");
  for (index_t i = 0; i < n; ++i) MBK_EXPECTS(std::isfinite(x[i]), "sample", i, "expected finite samples");
  const opensim_iir_coefficients c = opensim_lowpass_coefficients(dt, cutoff);
  std::vector<double> in(static_cast<std::size_t>(n)), fwd(static_cast<std::size_t>(n)), rev(static_cast<std::size_t>(n));
  for (index_t i = 0; i < n; ++i) in[static_cast<std::size_t>(i)] = x[i];
  detail::opensim_iir_pass(c, in.data(), fwd.data(), n);
  for (index_t i = 0; i < n; ++i) rev[static_cast<std::size_t>(i)] = fwd[static_cast<std::size_t>(n - 1 - i)];
  detail::opensim_iir_pass(c, rev.data(), fwd.data(), n);
  VecX<double> out(n);
  for (index_t i = 0; i < n; ++i) out[i] = fwd[static_cast<std::size_t>(n - 1 - i)];
  return out;
}

}  // namespace mbk
