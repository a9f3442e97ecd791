#pragma once
// Filtered differentiation of coordinate trajectories (the q, qdot, qddot that inverse dynamics
// needs from an IK motion). Three documented methods:
//
//  opensim  OpenSim's InverseDynamicsTool (opensim-core 4.x, InverseDynamicsTool::run with
//           lowpass_cutoff_frequency_for_coordinates >= 0): pad n / 2 samples at each end by odd
//           reflection (values and times, Storage::pad); if the time step is not uniform (mean step
//           - smallest step > machine epsilon) resample at the smallest step by the natural quintic
//           interpolating spline from the first padded time while t <= the last (Storage::resample,
//           GCVSplineSet degree 5); low-pass with OpenSim's third-order Butterworth run forward and
//           backward (Signal::LowpassIIR); convert degrees to radians; fit the natural quintic
//           interpolating spline (GCVSplineSet(5, ...), error variance 0) and take q, qdot, qddot
//           from it analytically. A negative cut-off skips padding, resampling and filtering, as
//           OpenSim does. Frames are the (resampled) grid times (sample_times()).
//  butterworth_spline  zero-lag Butterworth of overall order `order` (a design of order / 2 run
//           forward and backward, scipy's sosfiltfilt with odd padding) at `cutoff`, then the
//           not-a-knot cubic spline through the filtered samples, differentiated analytically.
//  butterworth_central the same filter, then central differences at the samples
//           (qdot_i = (q_{i+1} - q_{i-1}) / (t_{i+1} - t_{i-1}), qddot the second divided difference
//           on the non-uniform stencil; one-sided second-order formulas at the two end samples).
//           Between samples the derivatives are interpolated linearly.
// `cutoff <= 0` disables the Butterworth filter of the butterworth_* methods.
//
// Input: times (strictly increasing) and a frames x columns matrix of finite values; each column
// has a factor applied after filtering (pi / 180 for angles stored in degrees, 1 otherwise:
// OpenSim converts after filtering, which is the same for linear filters).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/filter/opensim_signal.hpp"
#include "mbk/interp/cubic_spline.hpp"
#include "mbk/interp/quintic_spline.hpp"

namespace mbk::kinetics {

enum class derivative_method { opensim, butterworth_spline, butterworth_central };

struct derivative_options {
  derivative_method method = derivative_method::opensim;
  double cutoff = 6.0;  ///< Hz; opensim: < 0 = no filtering; butterworth_*: <= 0 = no filtering
  int order = 4;        ///< overall order of the zero-lag Butterworth (butterworth_* methods, even)
};

/// Value, first and second time derivative of every column at one time.
struct coordinate_sample {
  VecX<double> q, qdot, qddot;
};

/// Differentiable coordinate trajectories built once from samples, evaluated at any time.
class coordinate_trajectories {
 public:
  coordinate_trajectories(std::span<const double> times, const MatXRowMajor<double>& values,
                          std::span<const double> column_factor, const derivative_options& options = {})
      : options_(options), columns_(values.cols()) {
    const index_t n = static_cast<index_t>(times.size());
    MBK_EXPECTS(values.rows() == n, "coordinate rows", values.rows(), "expected one row per time");
    MBK_EXPECTS(static_cast<index_t>(column_factor.size()) == columns_, "column factors", column_factor.size(),
                "expected one per column");
    MBK_EXPECTS(n >= 4, "coordinate samples", n, "expected at least 4 frames to differentiate");
    for (index_t i = 0; i < n; ++i) {
      MBK_EXPECTS(std::isfinite(times[static_cast<std::size_t>(i)]), "time", i, "expected finite times");
      if (i > 0)
        MBK_EXPECTS(times[static_cast<std::size_t>(i)] > times[static_cast<std::size_t>(i - 1)], "time", i,
                    "expected strictly increasing times");
    }
    for (index_t r = 0; r < n; ++r)
      for (index_t c = 0; c < columns_; ++c)
        MBK_EXPECTS(std::isfinite(values(r, c)), "coordinate value at frame", r,
                    "expected finite coordinates (fill gaps before differentiating)");
    MBK_EXPECTS(options.method == derivative_method::opensim || options.order % 2 == 0, "Butterworth order",
                options.order, "expected an even overall order");
    switch (options.method) {
      case derivative_method::opensim: build_opensim(times, values, column_factor); break;
      case derivative_method::butterworth_spline:
      case derivative_method::butterworth_central: build_butterworth(times, values, column_factor); break;
    }
  }

  [[nodiscard]] index_t columns() const noexcept { return columns_; }
  [[nodiscard]] const derivative_options& options() const noexcept { return options_; }
  /// The frames the method works on: the input times, or (opensim) the padded / resampled grid.
  [[nodiscard]] std::span<const double> sample_times() const noexcept { return grid_; }
  /// The grid times within [t0, t1] as OpenSim's InverseDynamicsTool selects its frames: from the
  /// last grid time <= max(t0, first) (or the first) to the last grid time <= min(t1, last).
  [[nodiscard]] std::vector<double> frames_between(double t0, double t1) const {
    const double first = grid_.front(), last = grid_.back();
    const auto find_index = [&](double t) {
      const auto it = std::upper_bound(grid_.begin(), grid_.end(), t);
      return it == grid_.begin() ? std::size_t{0} : static_cast<std::size_t>(it - grid_.begin()) - 1;
    };
    const std::size_t i0 = find_index(std::max(first, t0)), i1 = find_index(std::min(last, t1));
    return std::vector<double>(grid_.begin() + static_cast<std::ptrdiff_t>(i0),
                               grid_.begin() + static_cast<std::ptrdiff_t>(std::max(i0, i1)) + 1);
  }

  /// q, qdot, qddot of every column at time t (outputs resized to columns()).
  void evaluate(double t, VecX<double>& q, VecX<double>& qdot, VecX<double>& qddot) const {
    q.resize(columns_);
    qdot.resize(columns_);
    qddot.resize(columns_);
    switch (options_.method) {
      case derivative_method::opensim:
        for (index_t c = 0; c < columns_; ++c) {
          const spline_derivatives d = quintic_[static_cast<std::size_t>(c)].evaluate(t);
          q[c] = d.value;
          qdot[c] = d.first;
          qddot[c] = d.second;
        }
        break;
      case derivative_method::butterworth_spline:
        for (index_t c = 0; c < columns_; ++c) {
          const auto& s = cubic_[static_cast<std::size_t>(c)];
          q[c] = s(t);
          qdot[c] = s.first_derivative(t);
          qddot[c] = s.second_derivative(t);
        }
        break;
      case derivative_method::butterworth_central: interpolate_central(t, q, qdot, qddot); break;
    }
  }

  [[nodiscard]] coordinate_sample evaluate(double t) const {
    coordinate_sample s;
    evaluate(t, s.q, s.qdot, s.qddot);
    return s;
  }

 private:
  void build_opensim(std::span<const double> times, const MatXRowMajor<double>& values,
                     std::span<const double> factor) {
    const index_t n = static_cast<index_t>(times.size());
    const Eigen::Map<const VecX<double>> t_in(times.data(), n);
    VecX<double> t = t_in;
    MatX<double> cols = values;  // column-major: one column per coordinate
    if (options_.cutoff >= 0.0) {
      const index_t pad = n / 2;
      t = odd_reflect_pad(t_in, pad);
      MatX<double> padded(n + 2 * pad, columns_);
      for (index_t c = 0; c < columns_; ++c) padded.col(c) = odd_reflect_pad(values.col(c), pad);
      cols = std::move(padded);
      double dt_min = std::numeric_limits<double>::infinity();
      for (index_t i = 1; i < t.size(); ++i) dt_min = std::min(dt_min, t[i] - t[i - 1]);
      const double dt_mean = (t[t.size() - 1] - t[0]) / double(t.size() - 1);
      if (dt_mean - dt_min > std::numeric_limits<double>::epsilon()) resample(t, cols, dt_min);
      for (index_t c = 0; c < columns_; ++c) cols.col(c) = opensim_lowpass_iir(cols.col(c), dt_min, options_.cutoff);
    }
    grid_.assign(t.data(), t.data() + t.size());
    const quintic_spline_basis basis(grid_);
    quintic_.clear();
    quintic_.reserve(static_cast<std::size_t>(columns_));
    std::vector<double> y(grid_.size());
    for (index_t c = 0; c < columns_; ++c) {
      for (std::size_t i = 0; i < y.size(); ++i) y[i] = cols(static_cast<index_t>(i), c) * factor[static_cast<std::size_t>(c)];
      quintic_.emplace_back(basis, y);
    }
  }

  // Storage::resample: quintic interpolation at t0, t0 + dt, ... (accumulated) while <= t_last.
  static void resample(VecX<double>& t, MatX<double>& cols, double dt) {
    const std::vector<double> knots(t.data(), t.data() + t.size());
    const quintic_spline_basis basis(knots);
    std::vector<double> grid;
    for (double x = knots.front(); x <= knots.back(); x += dt) grid.push_back(x);
    MatX<double> out(static_cast<index_t>(grid.size()), cols.cols());
    std::vector<double> y(knots.size());
    for (index_t c = 0; c < cols.cols(); ++c) {
      for (std::size_t i = 0; i < y.size(); ++i) y[i] = cols(static_cast<index_t>(i), c);
      const quintic_spline s(basis, y);
      for (std::size_t i = 0; i < grid.size(); ++i) out(static_cast<index_t>(i), c) = s(grid[i]);
    }
    t = Eigen::Map<const VecX<double>>(grid.data(), static_cast<index_t>(grid.size()));
    cols = std::move(out);
  }

  void build_butterworth(std::span<const double> times, const MatXRowMajor<double>& values,
                         std::span<const double> factor) {
    const index_t n = static_cast<index_t>(times.size());
    grid_.assign(times.begin(), times.end());
    MatX<double> cols = values;
    if (options_.cutoff > 0.0) {
      const double fs = double(n - 1) / (times.back() - times.front());
      const auto sos = butter_sos<double>(options_.order / 2, options_.cutoff, filter_band::lowpass, fs);
      sosfiltfilt_in_place(sos, cols);
    }
    for (index_t c = 0; c < columns_; ++c) cols.col(c) *= factor[static_cast<std::size_t>(c)];
    if (options_.method == derivative_method::butterworth_spline) {
      cubic_.clear();
      for (index_t c = 0; c < columns_; ++c) {
        const VecX<double> col = cols.col(c);
        cubic_.emplace_back(grid_, std::span<const double>(col.data(), static_cast<std::size_t>(n)));
      }
      return;
    }
    central_q_ = cols;
    central_qdot_.resize(n, columns_);
    central_qddot_.resize(n, columns_);
    for (index_t c = 0; c < columns_; ++c) central_differences(cols.col(c), c);
  }

  // Three-point derivatives on a non-uniform grid (Lagrange interpolation through the stencil;
  // second-order accurate): centred inside, one-sided at the ends.
  void central_differences(const VecX<double>& y, index_t c) {
    const index_t n = y.size();
    const auto stencil = [&](index_t i0, index_t at, index_t out) {
      const double x0 = grid_[static_cast<std::size_t>(i0)], x1 = grid_[static_cast<std::size_t>(i0 + 1)],
                   x2 = grid_[static_cast<std::size_t>(i0 + 2)], x = grid_[static_cast<std::size_t>(at)];
      const double y0 = y[i0], y1 = y[i0 + 1], y2 = y[i0 + 2];
      // Derivatives of the parabola through the three points, at x.
      const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1), dd = 2.0 * (d12 - d01) / (x2 - x0);
      central_qdot_(out, c) = d01 + 0.5 * dd * ((x - x0) + (x - x1));
      central_qddot_(out, c) = dd;
    };
    stencil(0, 0, 0);
    for (index_t i = 1; i + 1 < n; ++i) stencil(i - 1, i, i);
    stencil(n - 3, n - 1, n - 1);
  }

  void interpolate_central(double t, VecX<double>& q, VecX<double>& qdot, VecX<double>& qddot) const {
    const auto it = std::upper_bound(grid_.begin(), grid_.end(), t);
    const std::size_t n = grid_.size();
    const std::size_t k = it == grid_.begin() ? 0 : std::min<std::size_t>(static_cast<std::size_t>(it - grid_.begin()) - 1, n - 2);
    const double w = std::clamp((t - grid_[k]) / (grid_[k + 1] - grid_[k]), 0.0, 1.0);
    const index_t a = static_cast<index_t>(k), b = a + 1;
    q = (1 - w) * central_q_.row(a).transpose() + w * central_q_.row(b).transpose();
    qdot = (1 - w) * central_qdot_.row(a).transpose() + w * central_qdot_.row(b).transpose();
    qddot = (1 - w) * central_qddot_.row(a).transpose() + w * central_qddot_.row(b).transpose();
  }

  derivative_options options_;
  index_t columns_ = 0;
  std::vector<double> grid_;
  std::vector<quintic_spline> quintic_;
  std::vector<cubic_spline<double>> cubic_;
  MatX<double> central_q_, central_qdot_, central_qddot_;
};

}  // namespace mbk::kinetics
