#pragma once
// The pipeline's per-keypoint low-pass (`[filtering] cutoff_selection = "residual"` or
// "least-risk"): each keypoint's x, y and z get the cut-off the residual analysis finds for them
// (filter/residual_analysis.hpp: Winter's balance, or the least Stein risk), so a slow keypoint
// (a hip) is smoothed more than a fast one (a wrist in a lift) at the same noise. A keypoint
// whose residuals never reach their noise line keeps the fixed cut-off.
#include <algorithm>
#include <string>
#include <vector>

#include "mbk/core/marker_trajectory.hpp"
#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/filter/residual_analysis.hpp"
#include "pipeline/report.hpp"

namespace mbk::pipeline {

/// Filters every marker of `t` in place at its own cut-off; returns "min .. max Hz (median M),
/// K at the fixed F Hz" for the run log.
inline std::string filter_each_keypoint_at_its_residual_cutoff(MarkerTrajectory& t, double rate,
                                                               const residual_analysis_options& options,
                                                               double fixed_hz, bool least_risk) {
  std::vector<double> chosen;
  int fallbacks = 0;
  auto channels = t.channels_view();
  for (index_t k = 0; k < t.markers(); ++k) {
    auto xyz = channels.middleCols(3 * k, 3);
    const auto analysis = residual_analysis(xyz, rate, options);
    const double fc = !analysis.found ? fixed_hz : least_risk ? analysis.least_risk_cutoff_hz : analysis.cutoff_hz;
    if (analysis.found) chosen.push_back(fc);
    else ++fallbacks;
    sosfiltfilt_segments_in_place(butter_sos<double>(options.order / 2, fc, filter_band::lowpass, rate), xyz);
  }
  if (chosen.empty()) return "(none found: every keypoint at the fixed " + fixed(fixed_hz, 1) + " Hz)";
  std::sort(chosen.begin(), chosen.end());
  return fixed(chosen.front(), 1) + " .. " + fixed(chosen.back(), 1) + " Hz (median " +
         fixed(chosen[chosen.size() / 2], 1) + "), " + std::to_string(fallbacks) + " at the fixed " + fixed(fixed_hz, 1) +
         " Hz";
}

}  // namespace mbk::pipeline
