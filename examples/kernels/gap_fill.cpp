// Gap filling (mbk/interp/gap_fill.hpp, = Pose2Sim's interpolate_zeros_nans with scipy's
// interp1d(kind='cubic')): missing samples (NaN) are replaced by the not-a-knot cubic spline
// through the present ones, which reproduces a cubic polynomial exactly; gaps longer than
// max_gap stay missing.
#include <cmath>
#include <cstdio>
#include <limits>

#include "mbk/interp/gap_fill.hpp"

int main() {
  const auto cubic = [](double t) { return 0.002 * t * t * t - 0.05 * t * t + 0.3 * t + 1.0; };
  Eigen::VectorXd y(40);
  for (Eigen::Index i = 0; i < y.size(); ++i) y[i] = cubic(static_cast<double>(i));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  y.segment(8, 4).setConstant(nan);   // a 4-frame gap: filled
  y.segment(25, 9).setConstant(nan);  // a 9-frame gap: longer than max_gap, left missing
  mbk::gap_fill_options options;
  options.method = mbk::gap_fill_method::cubic;
  options.max_gap = 5;
  const mbk::gap_fill_report report = mbk::fill_gaps(y, options);
  double worst = 0;
  for (Eigen::Index i = 8; i < 12; ++i) worst = std::max(worst, std::abs(y[i] - cubic(static_cast<double>(i))));
  std::printf("filled %ld samples (max error %.2e), %ld still missing\n", static_cast<long>(report.filled), worst,
              static_cast<long>(report.missing));
  return report.filled == 4 && report.missing == 9 && worst < 1e-9 && std::isnan(y[29]) ? 0 : 1;
}
