#pragma once
// The triangulation statistics (mbk/triangulation/statistics.hpp) as a JSON report: what
// `mbk triangulate --report stats.json` writes. Missing numbers (NaN: a keypoint never
// triangulated, a standard deviation of fewer than two samples) are JSON null.
//
//   { "frames": 100, "markers": 21, "cameras": 4, "points": 2100,
//     "missing_points": 6, "missing_percent": 0.29,
//     "reprojection_error_px": {"mean": 10.02, "std": 3.1},
//     "cameras_excluded": {"mean_per_point": 0.55, "percent": 13.8},
//     "per_camera": [{"name": "cam_01", "excluded_percent": 9.1}, ...],
//     "keypoints": [{"name": "RHip", "missing_frames": 0, "mean_cameras_excluded": 0.2,
//                    "reprojection_error_px": {"mean": 8.1, "std": 2.0}}, ...],
//     "settings": {...} }                      (when options are given)

#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "mbk/io/atomic_file.hpp"
#include "mbk/triangulation/robust_triangulation.hpp"
#include "mbk/triangulation/statistics.hpp"

namespace mbk::io {

namespace detail::report {
[[nodiscard]] inline nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }
[[nodiscard]] inline nlohmann::json mean_std(double mean, double std) {
  return {{"mean", number(mean)}, {"std", number(std)}};
}
}  // namespace detail::report

/// The report as JSON text (2-space indentation, trailing newline).
[[nodiscard]] inline std::string format_triangulation_report(const triangulation_statistics& s,
                                                             const robust_triangulation_options* options = nullptr) {
  namespace r = detail::report;
  nlohmann::json j;
  j["frames"] = s.frames;
  j["markers"] = s.markers;
  j["cameras"] = s.cameras;
  j["points"] = s.points;
  j["missing_points"] = s.missing_points;
  j["missing_percent"] = r::number(s.missing_percent);
  j["reprojection_error_px"] = r::mean_std(s.mean_error_px, s.std_error_px);
  j["cameras_excluded"] = {{"mean_per_point", r::number(s.mean_cameras_excluded)},
                           {"percent", r::number(s.excluded_cameras_percent)}};
  nlohmann::json cams = nlohmann::json::array();
  for (const auto& c : s.camera_exclusion) cams.push_back({{"name", c.name}, {"excluded_percent", r::number(c.excluded_percent)}});
  j["per_camera"] = std::move(cams);
  nlohmann::json kps = nlohmann::json::array();
  for (const auto& k : s.keypoints)
    kps.push_back({{"name", k.name},
                   {"missing_frames", k.missing_frames},
                   {"mean_cameras_excluded", r::number(k.mean_cameras_excluded)},
                   {"reprojection_error_px", r::mean_std(k.mean_error_px, k.std_error_px)}});
  j["keypoints"] = std::move(kps);
  if (options) {
    j["settings"] = {{"likelihood_threshold", options->likelihood_threshold},
                     {"max_reprojection_error_px", options->max_reprojection_error_px},
                     {"min_cameras", options->min_cameras},
                     {"exclusion", options->strategy == exclusion_strategy::exhaustive ? "exhaustive" : "greedy"},
                     {"undistort", options->undistort},
                     {"reject_behind_camera", options->reject_behind_camera}};
  }
  return j.dump(2) + "\n";
}

/// Writes the report atomically (io::write_file_atomically).
inline void write_triangulation_report(const std::filesystem::path& path, const triangulation_statistics& s,
                                       const robust_triangulation_options* options = nullptr) {
  write_file_atomically(path, format_triangulation_report(s, options));
}

}  // namespace mbk::io
