// The Ceres IK backend (ceres/inverse_kinematics.hpp) solves the same problem as the Eigen LM:
//  - on OpenSim's real gait trial (Gait2354, setup weights, coordinate tasks, clamped ranges,
//    locked coordinates) it reaches, frame by frame, the cost the Eigen LM reaches (warm starts
//    and all, through solve_trajectory): within the flatness of the cost at the setup's stopping
//    accuracy, and the same minimum and coordinates when both converge tightly;
//  - locked coordinates stay at their default and clamped ones within their range;
//  - on the built-in model with exact synthetic markers it recovers random poses.
#include "support/catch_with_ceres.hpp"

#include <cmath>
#include <random>

#include "mbk/ceres/inverse_kinematics.hpp"
#include "mbk/io/opensim_setup.hpp"
#include "mbk/io/osim.hpp"
#include "mbk/io/trc.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "support/shared_data.hpp"

using namespace mbk;
using namespace mbk::kinematics;

TEST_CASE("Ceres IK reaches the Eigen LM's cost on OpenSim's gait trial", "[ceres][ik][shared]") {
  MBK_REQUIRE_SHARED("opensim/gait2354-walk-ik/subject01_Setup_IK.xml");
  const auto setup = io::read_ik_setup(mbk::test::shared_path("opensim/gait2354-walk-ik/subject01_Setup_IK.xml"));
  const model m = io::read_osim(setup.model_file);
  const MarkerTrajectory trc = io::read_trc(setup.marker_file);
  const ik_solver s(m, setup.tasks, trc.marker_names());
  const auto [first, last] = frames_in_time_range(trc, setup.time_range);
  ik_options opt;
  // The setup's accuracy (1e-5), and converged tightly (1e-10).
  opt.accuracy = GENERATE(as<double>{}, 0.0, 1e-10);
  if (opt.accuracy == 0.0) opt.accuracy = setup.accuracy;
  CAPTURE(opt.accuracy);
  const ik_trajectory eigen = solve_trajectory(s, trc, first, last, opt);
  const ik_trajectory ceres = solve_trajectory(s, trc, first, last, opt, {}, ceres_backend::ik_minimiser{});
  REQUIRE(ceres.reports.size() == eigen.reports.size());
  double worst_relative = 0, worst_deg = 0, worst_excess = -1;
  for (std::size_t f = 0; f < eigen.reports.size(); ++f) {
    CAPTURE(f);
    REQUIRE(ceres.reports[f].ok());
    const double a = ceres.reports[f].cost, b = eigen.reports[f].cost;
    worst_relative = std::max(worst_relative, std::abs(a - b) / b);
    worst_excess = std::max(worst_excess, (a - b) / b);
    for (index_t c = 0; c < m.num_coordinates(); ++c) {
      const auto& coord = m.coordinates()[static_cast<std::size_t>(c)];
      const double q = ceres.coordinates(static_cast<index_t>(f), c);
      if (coord.locked) CHECK(q == coord.default_value);
      if (coord.clamped) CHECK((q >= coord.range_min && q <= coord.range_max));
      if (coord.motion == motion_type::rotational)
        worst_deg = std::max(worst_deg, std::abs(q - eigen.coordinates(static_cast<index_t>(f), c)) * 180 / M_PI);
    }
  }
  INFO("Ceres vs Eigen LM on the gait trial: largest relative cost difference " << worst_relative
                                                                                << ", largest coordinate difference " << worst_deg << " deg, largest excess " << worst_excess);
  if (opt.accuracy >= 1e-6) {
    // Both stop on the same gradient test, where the cost is flat: measured 2.3e-5 relative
    // (either solver may be the lower one) and 0.13 deg at the setup's 1e-5.
    CHECK(worst_relative < 1e-4);
    CHECK(worst_deg < 0.5);
  } else {
    // Converged: the same minimum (measured 4.3e-11 relative, 1.8e-6 deg at 1e-10).
    CHECK(worst_relative < 1e-9);
    CHECK(worst_deg < 1e-4);
  }
}

TEST_CASE("Ceres IK recovers random poses of the built-in model from exact markers", "[ceres][ik]") {
  const auto seed = GENERATE(take(6, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const model m = builtin_full_body_model({.height = std::uniform_real_distribution<double>(1.5, 1.95)(rng)});
  std::vector<std::string> names;
  for (const auto& mk : m.markers()) names.push_back(mk.name);
  const ik_solver s(m, all_markers_task_set(m), names);
  // Within +-23 deg of the default (inside every range) and a walking-like displacement.
  VecX<double> q = m.default_coordinates();
  for (index_t c = 0; c < m.num_coordinates(); ++c) {
    const auto& coord = m.coordinates()[static_cast<std::size_t>(c)];
    const double u = std::uniform_real_distribution<double>(-0.4, 0.4)(rng);
    q[c] = coord.motion == motion_type::translational ? q[c] + 0.75 * u : std::clamp(u, coord.range_min, coord.range_max);
  }
  kinematics_workspace<double> ws(m);
  forward_kinematics(m, ws, q);
  RowsX3<double> obs;
  marker_positions(m, ws, obs);
  ik_workspace w(s);
  ik_options opt;
  opt.accuracy = 1e-10;
  opt.stillness = 0;
  const auto rep = solve_frame(s, w, obs, opt, ceres_backend::ik_minimiser{});
  CHECK(rep.ok());
  CHECK(rep.max_error < 1e-6);
}
