#pragma once
// Natural interpolating quintic spline: the C^4 piecewise quintic through (x_i, y_i), i = 0..n-1,
// whose third and fourth derivatives vanish at both end knots. It is the interpolant that
// minimises the integral of (S''')^2, the spline Woltring's GCVSPL computes with half-order M = 3
// and error variance 0 (Woltring H.J. (1986), Adv. Eng. Software 8:104-113: "if VAR = 0 an
// interpolating spline is calculated"; natural splines of degree 2M-1 have derivatives M..2M-2
// zero at the ends). OpenSim's GCVSplineSet(5, storage) - the differentiator of its
// InverseDynamicsTool - is that spline, so this class reproduces OpenSim's coordinate
// derivatives. scipy: make_interp_spline(x, y, k=5, bc_type=([(3, 0), (4, 0)], [(3, 0), (4, 0)])).
//
// Representation: knot values y_i, slopes d_i = S'(x_i) and second derivatives s_i = S''(x_i). On
// segment k, with h = x_{k+1} - x_k and u = (x - x_k) / h in [0, 1], the quintic Hermite
// interpolant of (y, h d, h^2 s) at both ends is
//   p(u) = y_k + D_0 u + S_0 u^2 / 2 + a3 u^3 + a4 u^4 + a5 u^5,  D = h d, S = h^2 s,
//   A = y_{k+1} - y_k - D_0 - S_0 / 2,  B = D_1 - D_0 - S_0,  C = S_1 - S_0,
//   a3 = 10 A - 4 B + C / 2,   a4 = -15 A + 7 B - C,   a5 = 6 A - 3 B + C / 2,
// which is C^2 by construction. The 2n unknowns (d_i, s_i) come from continuity of S''' and
// S'''' at the n-2 interior knots and S''' = S'''' = 0 at both ends: a banded system (3 sub- and
// 3 super-diagonals in the interleaved order d_0 s_0 d_1 s_1 ...) solved by sparse LU with partial
// pivoting on abscissae scaled by the mean knot spacing. One factorisation serves every series
// sampled at the same knots (quintic_spline_basis), the common case of the columns of a motion.
//
// Outside [x_0, x_{n-1}] the natural spline continues as the quadratic with the end knot's value,
// slope and second derivative (its third derivative is zero there).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"

namespace mbk {

/// S, S', S'' and S''' at one abscissa.
struct spline_derivatives {
  double value = 0, first = 0, second = 0, third = 0;
};

namespace detail::quintic {
/// S''' and S'''' at the left (u = 0) and right (u = 1) end of a segment, as affine functions of
/// (y_k, y_k+1, d_k, s_k, d_k+1, s_k+1): returns {T_left, T_right, F_left, F_right}.
inline std::array<double, 4> end_derivatives(double h, double y0, double y1, double d0, double s0, double d1, double s1) {
  const double D0 = h * d0, D1 = h * d1, S0 = h * h * s0, S1 = h * h * s1;
  const double A = y1 - y0 - D0 - 0.5 * S0, B = D1 - D0 - S0, C = S1 - S0;
  const double a3 = 10 * A - 4 * B + 0.5 * C, a4 = -15 * A + 7 * B - C, a5 = 6 * A - 3 * B + 0.5 * C;
  const double h3 = h * h * h, h4 = h3 * h;
  return {6 * a3 / h3, (6 * a3 + 24 * a4 + 60 * a5) / h3, 24 * a4 / h4, (24 * a4 + 120 * a5) / h4};
}
}  // namespace detail::quintic

/// The factorised system of a natural quintic spline on fixed knots; fit() turns values into a
/// spline. Knots must be finite and strictly increasing, n >= 3 (else mbk::invalid_argument).
class quintic_spline_basis {
 public:
  explicit quintic_spline_basis(std::span<const double> x) : x_(x.begin(), x.end()) {
    const index_t n = static_cast<index_t>(x_.size());
    MBK_EXPECTS(n >= 3, "quintic spline knots", n, "expected at least 3");
    for (index_t i = 0; i < n; ++i) {
      MBK_EXPECTS(std::isfinite(x_[static_cast<std::size_t>(i)]), "quintic spline knot", i, "expected finite knots");
      if (i > 0)
        MBK_EXPECTS(x_[static_cast<std::size_t>(i)] > x_[static_cast<std::size_t>(i - 1)], "quintic spline knot", i,
                    "expected strictly increasing knots");
    }
    scale_ = (x_.back() - x_.front()) / double(n - 1);
    // Matrix of the homogeneous part (values 0) in scaled abscissae u = x / scale.
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(12 * n));
    const auto add_row = [&](index_t row, index_t k, int which, double sign) {
      // Column j of the affine map = its value at the unit vector minus its value at zero, which
      // is 0 for the homogeneous part (values set to 0).
      const double h = h_scaled(k);
      for (int j = 0; j < 4; ++j) {
        std::array<double, 4> unit{0, 0, 0, 0};
        unit[static_cast<std::size_t>(j)] = 1;
        const auto e = detail::quintic::end_derivatives(h, 0, 0, unit[0], unit[1], unit[2], unit[3]);
        const double v = sign * e[static_cast<std::size_t>(which)];
        if (v != 0.0) entries.emplace_back(row, 2 * k + j, v);
      }
    };
    const index_t last = n - 2;  // last segment
    add_row(0, 0, 0, 1.0);       // S'''(x_0) = 0
    add_row(1, 0, 2, 1.0);       // S''''(x_0) = 0
    for (index_t i = 1; i + 1 < n; ++i) {
      add_row(2 * i, i - 1, 1, 1.0);   // S''' from the left segment ...
      add_row(2 * i, i, 0, -1.0);      // ... equals S''' of the right one
      add_row(2 * i + 1, i - 1, 3, 1.0);
      add_row(2 * i + 1, i, 2, -1.0);
    }
    add_row(2 * n - 2, last, 1, 1.0);  // S'''(x_{n-1}) = 0
    add_row(2 * n - 1, last, 3, 1.0);  // S''''(x_{n-1}) = 0
    Eigen::SparseMatrix<double> A(2 * n, 2 * n);
    // Row equilibration (each equation divided by its largest coefficient): the S''' and S''''
    // rows scale as 1/h^3 and 1/h^4, so uneven spacing would otherwise leave partial pivoting
    // with rows of very different magnitudes (1e-8 errors at a 100:1 spacing ratio).
    row_scale_.assign(static_cast<std::size_t>(2 * n), 0.0);
    for (const auto& e : entries)
      row_scale_[static_cast<std::size_t>(e.row())] = std::max(row_scale_[static_cast<std::size_t>(e.row())], std::abs(e.value()));
    for (auto& e : entries) e = Eigen::Triplet<double>(e.row(), e.col(), e.value() / row_scale_[static_cast<std::size_t>(e.row())]);
    A.setFromTriplets(entries.begin(), entries.end());
    A.makeCompressed();
    lu_ = std::make_shared<Eigen::SparseLU<Eigen::SparseMatrix<double>>>();
    lu_->compute(A);
    MBK_EXPECTS(lu_->info() == Eigen::Success, "quintic spline system", "singular", "expected distinct knots");
  }

  [[nodiscard]] const std::vector<double>& knots() const noexcept { return x_; }
  [[nodiscard]] index_t size() const noexcept { return static_cast<index_t>(x_.size()); }

  /// Knot slopes and second derivatives (x units) of the spline through y (size n, finite).
  void solve(std::span<const double> y, std::vector<double>& d, std::vector<double>& s) const {
    const index_t n = size();
    MBK_EXPECTS(static_cast<index_t>(y.size()) == n, "quintic spline values", y.size(), "expected one per knot");
    for (index_t i = 0; i < n; ++i)
      MBK_EXPECTS(std::isfinite(y[static_cast<std::size_t>(i)]), "quintic spline value", i, "expected finite values");
    // Right-hand side: minus the affine part (derivatives 0) of every equation.
    VecX<double> rhs(2 * n);
    const auto constant = [&](index_t k, int which) {
      return detail::quintic::end_derivatives(h_scaled(k), y[static_cast<std::size_t>(k)],
                                              y[static_cast<std::size_t>(k + 1)], 0, 0, 0, 0)[static_cast<std::size_t>(which)];
    };
    const index_t last = n - 2;
    rhs[0] = -constant(0, 0);
    rhs[1] = -constant(0, 2);
    for (index_t i = 1; i + 1 < n; ++i) {
      rhs[2 * i] = -(constant(i - 1, 1) - constant(i, 0));
      rhs[2 * i + 1] = -(constant(i - 1, 3) - constant(i, 2));
    }
    rhs[2 * n - 2] = -constant(last, 1);
    rhs[2 * n - 1] = -constant(last, 3);
    for (index_t r = 0; r < rhs.size(); ++r) rhs[r] /= row_scale_[static_cast<std::size_t>(r)];
    const VecX<double> z = lu_->solve(rhs);
    d.resize(static_cast<std::size_t>(n));
    s.resize(static_cast<std::size_t>(n));
    for (index_t i = 0; i < n; ++i) {
      d[static_cast<std::size_t>(i)] = z[2 * i] / scale_;
      s[static_cast<std::size_t>(i)] = z[2 * i + 1] / (scale_ * scale_);
    }
  }

 private:
  [[nodiscard]] double h_scaled(index_t k) const {
    return (x_[static_cast<std::size_t>(k + 1)] - x_[static_cast<std::size_t>(k)]) / scale_;
  }

  std::vector<double> x_;
  std::vector<double> row_scale_;
  double scale_ = 1.0;
  std::shared_ptr<Eigen::SparseLU<Eigen::SparseMatrix<double>>> lu_;  // shared: copies reuse it
};

/// A natural interpolating quintic spline (see the file comment).
class quintic_spline {
 public:
  quintic_spline(std::span<const double> x, std::span<const double> y) : quintic_spline(quintic_spline_basis(x), y) {}

  quintic_spline(const quintic_spline_basis& basis, std::span<const double> y)
      : x_(basis.knots()), y_(y.begin(), y.end()) {
    basis.solve(y, d_, s_);
  }

  [[nodiscard]] const std::vector<double>& knots() const noexcept { return x_; }
  [[nodiscard]] const std::vector<double>& slopes() const noexcept { return d_; }
  [[nodiscard]] const std::vector<double>& second_derivatives() const noexcept { return s_; }

  /// Value and derivatives at x (NaN for NaN x).
  [[nodiscard]] spline_derivatives evaluate(double x) const {
    const std::size_t n = x_.size();
    if (std::isnan(x)) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      return {nan, nan, nan, nan};
    }
    if (x <= x_.front() || x >= x_.back()) {  // quadratic continuation (exact at the end knots)
      const std::size_t e = x <= x_.front() ? 0 : n - 1;
      const double t = x - x_[e];
      return {y_[e] + d_[e] * t + 0.5 * s_[e] * t * t, d_[e] + s_[e] * t, s_[e], 0.0};
    }
    const std::size_t k =
        std::min<std::size_t>(static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin()) - 1, n - 2);
    const double h = x_[k + 1] - x_[k], u = (x - x_[k]) / h;
    const double D0 = h * d_[k], D1 = h * d_[k + 1], S0 = h * h * s_[k], S1 = h * h * s_[k + 1];
    const double A = y_[k + 1] - y_[k] - D0 - 0.5 * S0, B = D1 - D0 - S0, C = S1 - S0;
    const double a3 = 10 * A - 4 * B + 0.5 * C, a4 = -15 * A + 7 * B - C, a5 = 6 * A - 3 * B + 0.5 * C;
    const double p = y_[k] + u * (D0 + u * (0.5 * S0 + u * (a3 + u * (a4 + u * a5))));
    const double dp = D0 + u * (S0 + u * (3 * a3 + u * (4 * a4 + u * 5 * a5)));
    const double ddp = S0 + u * (6 * a3 + u * (12 * a4 + u * 20 * a5));
    const double dddp = 6 * a3 + u * (24 * a4 + u * 60 * a5);
    return {p, dp / h, ddp / (h * h), dddp / (h * h * h)};
  }

  [[nodiscard]] double operator()(double x) const { return evaluate(x).value; }

 private:
  std::vector<double> x_, y_, d_, s_;
};

}  // namespace mbk
