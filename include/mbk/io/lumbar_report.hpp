#pragma once
// The JSON report of an L5/S1 load series (workload/lumbar_series.hpp), as `mbk kinetics --report`
// and `mbk pipeline` (lumbar_load.json) write it:
//   {"model", "ground_reaction", "motion", "lumbar_joint", "extensor_moment_arm_m",
//    "niosh_action_limit_N", "niosh_maximum_permissible_limit_N", "peak_compression_N",
//    "peak_time_s", "niosh_zone", "niosh_assessment",
//    "frames": [{"time", "compression", "shear_anteroposterior", "shear_lateral",
//                "extensor_moment"}, ...]}
// Forces in N, moments in N m, times in s. Missing values (NaN) are written as null.

#include <string>

#include <nlohmann/json.hpp>

#include "mbk/workload/lumbar_series.hpp"

namespace mbk::io {

/// What the series was computed from (written as given).
struct lumbar_report_context {
  std::string model, ground_reaction, motion, lumbar_joint;
};

[[nodiscard]] inline nlohmann::json lumbar_report_json(const workload::lumbar_series& series, const lumbar_report_context& ctx) {
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& s : series.samples())
    frames.push_back({{"time", s.time},
                      {"compression", s.load.compression},
                      {"shear_anteroposterior", s.load.shear_anteroposterior},
                      {"shear_lateral", s.load.shear_lateral},
                      {"extensor_moment", s.load.extensor_moment}});
  const workload::lumbar_sample peak = series.peak();
  const int zone = workload::niosh_compression_zone(peak.load.compression);
  return {{"model", ctx.model},
          {"ground_reaction", ctx.ground_reaction},
          {"motion", ctx.motion},
          {"lumbar_joint", ctx.lumbar_joint},
          {"extensor_moment_arm_m", series.options().extensor_moment_arm},
          {"niosh_action_limit_N", workload::niosh_action_limit},
          {"niosh_maximum_permissible_limit_N", workload::niosh_maximum_permissible_limit},
          {"peak_compression_N", peak.load.compression},
          {"peak_time_s", peak.time},
          {"niosh_zone", zone},
          {"niosh_assessment", std::string(workload::niosh_zone_text(zone))},
          {"frames", std::move(frames)}};
}

}  // namespace mbk::io
