#pragma once
// The pipeline's kinetics stage: inverse dynamics of the IK motion on the built-in model as the
// scaling stage scaled it, with de Leva (1996) mass properties for the anthropometry stage's body
// mass (kinetics/builtin_inertia.hpp), the ground reaction estimated from the motion (no force
// plates) and the L5/S1 load series (workload/motion_loads.hpp, the same analysis as `mbk
// kinetics --model builtin --estimate-grf`). Writes loads.sto (OpenSim's inverse-dynamics columns,
// time first) and lumbar_load.json (io/lumbar_report.hpp), and gives the report its "Loads"
// section and accuracy.json its joint-moment errors against ground_truth/joint_moments.sto.
//
// The pipeline does not know when a box is held (the synthetic lift's box is in the hands for half
// of each cycle): unless [kinetics] hand_load_kg says so, no hand load is modelled, and the lumbar
// moment error while lifting includes the unmodelled box.

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbk/core/storage.hpp"
#include "mbk/interp/series.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/motion.hpp"
#include "mbk/kinetics/builtin_inertia.hpp"
#include "mbk/workload/motion_loads.hpp"
#include "pipeline/config.hpp"
#include "pipeline/report.hpp"

namespace mbk::pipeline {

struct kinetics_result {
  Storage forces;
  std::optional<workload::lumbar_series> lumbar;
  index_t interpolated_frames = 0;  ///< IK frames without a solution, interpolated linearly
  double floor_height = NAN;
};

/// Rows of q with a non-finite value, filled by linear interpolation between the nearest solved
/// frames (held constant beyond the first / last solved frame); returns how many were filled.
/// Throws invalid_argument when fewer than 4 frames are solved.
inline index_t interpolate_unsolved_frames(std::span<const double> t, MatXRowMajor<double>& q) {
  index_t solved = 0;
  for (index_t r = 0; r < q.rows(); ++r) solved += q.row(r).allFinite() ? 1 : 0;
  MBK_EXPECTS(solved >= 4, "IK frames solved", solved, "expected at least 4 to differentiate");
  return fill_incomplete_rows_linearly(t, q);
}

/// The stage (see the file comment) on `motion` (the IK result of `scaled`, degrees).
[[nodiscard]] inline kinetics_result run_kinetics(const kinematics::model& scaled, const kinematics::builtin_model_options& options,
                                                  double body_mass, const Storage& motion, const config& cfg) {
  const auto model = kinetics::with_builtin_inertia(scaled, options, body_mass);
  MatXRowMajor<double> q = kinematics::storage_to_motion(model, motion, false);
  kinetics_result r;
  r.interpolated_frames = interpolate_unsolved_frames(motion.times(), q);
  const std::vector<double> ones(static_cast<std::size_t>(q.cols()), 1.0);
  kinetics::derivative_options d;
  d.method = cfg.kinetics_filter == "opensim"               ? kinetics::derivative_method::opensim
             : cfg.kinetics_filter == "butterworth-central" ? kinetics::derivative_method::butterworth_central
                                                            : kinetics::derivative_method::butterworth_spline;
  d.cutoff = cfg.kinetics_cutoff_hz;
  const kinetics::coordinate_trajectories traj(motion.times(), q, ones, d);
  const std::vector<double> frames = traj.frames_between(motion.times().front(), motion.times().back());
  workload::motion_load_options o;
  o.estimate_ground_reaction = true;
  o.lumbar_joint = model.find_joint("torso");
  o.lumbar.extensor_moment_arm = cfg.extensor_moment_arm_m;
  if (cfg.hand_load_kg > 0) {
    o.carried_mass = cfg.hand_load_kg;
    o.carriers = {*model.find_body("hand_r"), *model.find_body("hand_l")};
  }
  auto a = workload::analyse_motion_loads(model, traj, frames, o);
  r.forces = std::move(a.forces);
  r.lumbar = std::move(a.lumbar);
  r.floor_height = a.ground->floor_height();
  return r;
}

/// The joint moments the report plots and accuracy.json compares.
[[nodiscard]] inline std::vector<std::string> reported_moments() {
  return {"hip_flexion_r_moment", "hip_flexion_l_moment", "knee_angle_r_moment", "knee_angle_l_moment",
          "ankle_angle_r_moment", "ankle_angle_l_moment", "hip_adduction_r_moment", "hip_adduction_l_moment",
          "lumbar_extension_moment", "lumbar_bending_moment", "lumbar_rotation_moment", "arm_flex_r_moment",
          "arm_flex_l_moment", "elbow_flex_r_moment", "elbow_flex_l_moment"};
}

/// Per column: RMSE (N m) over the rows both have (matched by time to 1e-6 s), and the RMSE as a
/// percentage of the truth's range.
[[nodiscard]] inline nlohmann::json moment_errors(const Storage& est, const Storage& truth, nlohmann::json& percent_of_range) {
  nlohmann::json rmse = nlohmann::json::object();
  percent_of_range = nlohmann::json::object();
  for (const auto& n : reported_moments()) {
    const auto ie = est.column_index(n), it = truth.column_index(n);
    if (!ie || !it) continue;
    double s2 = 0, lo = INFINITY, hi = -INFINITY;
    long k = 0;
    index_t j = 0;
    for (index_t r = 0; r < est.rows(); ++r) {
      const double t = est.times()[static_cast<std::size_t>(r)];
      while (j < truth.rows() && truth.times()[static_cast<std::size_t>(j)] < t - 1e-6) ++j;
      if (j >= truth.rows() || std::abs(truth.times()[static_cast<std::size_t>(j)] - t) > 1e-6) continue;
      const double e = est.values()(r, *ie), g = truth.values()(j, *it);
      if (!std::isfinite(e - g)) continue;
      s2 += (e - g) * (e - g);
      lo = std::min(lo, g);
      hi = std::max(hi, g);
      ++k;
    }
    if (k == 0) continue;
    rmse[n] = std::sqrt(s2 / double(k));
    percent_of_range[n] = hi > lo ? 100 * rmse[n].get<double>() / (hi - lo) : NAN;
  }
  return rmse;
}

/// A column as a plot series (N m), or an empty series when absent.
[[nodiscard]] inline plot_series column_series(const Storage& s, const std::string& column, std::string label, std::string colour,
                                               bool dashed, double scale = 1.0) {
  plot_series p{std::move(label), {}, {}, std::move(colour), dashed};
  if (const auto c = s.column_index(column))
    for (index_t r = 0; r < s.rows(); ++r) {
      p.x.push_back(s.times()[static_cast<std::size_t>(r)]);
      p.y.push_back(scale * s.values()(r, *c));
    }
  return p;
}

/// A horizontal line over [x0, x1] (a limit drawn on a plot).
[[nodiscard]] inline plot_series level(std::string label, double y, double x0, double x1, std::string colour) {
  return {std::move(label), {x0, x1}, {y, y}, std::move(colour), true};
}

/// The report's "Loads" section: the L5/S1 compression over time with the NIOSH limits, its
/// peak, and the hip, knee and lumbar moments (ground truth dashed when known).
[[nodiscard]] inline std::string loads_section(const kinetics_result& k, const Storage* truth_moments,
                                               const std::vector<double>* truth_compression_kN,
                                               const std::vector<double>* truth_times) {
  std::string body;
  if (k.lumbar && !k.lumbar->samples().empty()) {
    plot_series c{"L5/S1 compression", {}, {}, "#d62728", false};
    for (const auto& s : k.lumbar->samples()) {
      c.x.push_back(s.time);
      c.y.push_back(s.load.compression / 1000);
    }
    std::vector<plot_series> series{c};
    if (truth_compression_kN && truth_times)
      series.push_back({"truth", *truth_times, *truth_compression_kN, "#d62728", true});
    const double x0 = c.x.front(), x1 = c.x.back();
    series.push_back(level("NIOSH action limit 3.4 kN", workload::niosh_action_limit / 1000, x0, x1, "#ff7f0e"));
    series.push_back(level("maximum permissible 6.4 kN", workload::niosh_maximum_permissible_limit / 1000, x0, x1, "#7f0000"));
    body += svg_plot("L5/S1 disc compression", "kN", series);
    const auto peak = k.lumbar->peak();
    body += "<p>Peak L5/S1 compression " + fixed(peak.load.compression, 0) + " N at " + fixed(peak.time, 2) + " s: " +
            html_escape(std::string(workload::niosh_zone_text(workload::niosh_compression_zone(peak.load.compression)))) +
            " (single equivalent muscle at " + fixed(100 * k.lumbar->options().extensor_moment_arm, 1) +
            " cm, no abdominal pressure).</p>";
  }
  const char* pairs[][3] = {{"hip_flexion_r_moment", "hip_flexion_l_moment", "Hip flexion moments"},
                            {"knee_angle_r_moment", "knee_angle_l_moment", "Knee moments"},
                            {"lumbar_extension_moment", "", "Lumbar extension moment"}};
  for (const auto& pr : pairs) {
    std::vector<plot_series> series;
    const char* colours[] = {"#d62728", "#1f77b4"};
    for (int s = 0; s < 2; ++s) {
      if (std::string(pr[s]).empty()) continue;
      series.push_back(column_series(k.forces, pr[s], pr[s], colours[s], false));
      if (truth_moments && truth_moments->column_index(pr[s]))
        series.push_back(column_series(*truth_moments, pr[s], std::string(pr[s]) + " (truth)", colours[s], true));
    }
    body += svg_plot(pr[2], "N m", series);
  }
  body += "<p class=\"note\">Inverse dynamics of the IK motion on the scaled built-in model with de Leva segment parameters "
          "for the anthropometry mass; no force plates: the ground reaction is estimated from the whole-body momentum and "
          "shared between the feet by contact and the centre of pressure. The pipeline does not know when a box is held: "
          "no hand load is modelled unless [kinetics] hand_load_kg sets one, so while lifting the lumbar moment lacks the "
          "box's.</p>";
  if (k.interpolated_frames > 0)
    body += "<p class=\"note\">" + std::to_string(k.interpolated_frames) +
            " IK frames had no solution and were interpolated linearly before differentiation.</p>";
  return body;
}

}  // namespace mbk::pipeline
