#pragma once
// The pipeline's per-keypoint low-pass (`[filtering] cutoff_selection = "residual"` or
// "least-risk"): each keypoint's x, y and z get the cut-off the residual analysis finds for them
// (filter/residual_analysis.hpp: Winter's balance, or the least Stein risk), so a slow keypoint
// (a hip) is smoothed more than a fast one (a wrist in a lift) at the same noise. A keypoint
// whose residuals never reach their noise line keeps the fixed cut-off. The same analysis smooths
// the IK motion's coordinates afterwards (smooth_each_coordinate).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/storage.hpp"
#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/filter/residual_analysis.hpp"
#include "pipeline/report.hpp"

namespace mbk::pipeline {

/// Low-passes each group of `width` adjacent columns of `channels` (a keypoint's x, y, z; one
/// coordinate) in place at the cut-off its residual analysis finds for it; a group whose analysis
/// finds none gets `fixed_hz`, or is left as it is when fixed_hz is NaN. Returns "min .. max Hz
/// (median M), K at the fixed F Hz" (or "K left unfiltered") for the run log.
template <class M>
std::string filter_groups_at_their_residual_cutoffs(M&& channels, index_t width, double rate,
                                                    const residual_analysis_options& options, double fixed_hz, bool least_risk) {
  std::vector<double> chosen;
  int fallbacks = 0;
  for (index_t k = 0; k + width <= channels.cols(); k += width) {
    auto group = channels.middleCols(k, width);
    const auto analysis = residual_analysis(group, rate, options);
    const double fc = !analysis.found ? fixed_hz : least_risk ? analysis.least_risk_cutoff_hz : analysis.cutoff_hz;
    if (analysis.found) chosen.push_back(fc);
    else ++fallbacks;
    if (std::isfinite(fc)) sosfiltfilt_segments_in_place(butter_sos<double>(options.order / 2, fc, filter_band::lowpass, rate), group);
  }
  const std::string rest = std::isfinite(fixed_hz) ? std::to_string(fallbacks) + " at the fixed " + fixed(fixed_hz, 1) + " Hz"
                                                   : std::to_string(fallbacks) + " left unfiltered";
  if (chosen.empty()) return "(none found: " + rest + ")";
  std::sort(chosen.begin(), chosen.end());
  return fixed(chosen.front(), 1) + " .. " + fixed(chosen.back(), 1) + " Hz (median " + fixed(chosen[chosen.size() / 2], 1) +
         "), " + rest;
}

/// Filters every marker of `t` in place at its own cut-off (see above).
inline std::string filter_each_keypoint_at_its_residual_cutoff(MarkerTrajectory& t, double rate,
                                                               const residual_analysis_options& options,
                                                               double fixed_hz, bool least_risk) {
  return filter_groups_at_their_residual_cutoffs(t.channels_view(), 3, rate, options, fixed_hz, least_risk);
}

/// The joint-angle smoothing (`[kinematics] smooth_coordinates`): every coordinate of the IK
/// motion (columns of a storage, time down the rows) at its own least-risk cut-off, the
/// coordinates whose analysis finds none left as they are. The keypoints were low-passed at cut-offs
/// set by how fast they move (a swinging wrist's is high), while a joint angle moves slower than
/// the positions of its segments (the elbow's angle barely changes in a walker's arm swing), so
/// its own analysis can remove noise the keypoints' filters had to keep.
inline std::string smooth_each_coordinate(Storage& motion, double rate, const residual_analysis_options& options) {
  return filter_groups_at_their_residual_cutoffs(motion.values(), 1, rate, options, std::nan(""), true);
}

}  // namespace mbk::pipeline
