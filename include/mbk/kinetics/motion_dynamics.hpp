#pragma once
// Inverse dynamics over a whole motion (OpenSim's InverseDynamicsTool): the coordinates of a motion
// (kinematics::storage_to_motion of an IK .mot) are differentiated (coordinate_derivatives.hpp)
// and at every output time the generalised forces are computed with the loads of that time.
// Output columns are named as OpenSim names them: `<coordinate>_moment` for rotational
// coordinates, `<coordinate>_force` for the others, in model coordinate order, time first.

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/storage.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/kinetics/coordinate_derivatives.hpp"
#include "mbk/kinetics/inverse_dynamics.hpp"

namespace mbk::kinetics {

/// OpenSim's names of the generalised forces, one per coordinate.
[[nodiscard]] inline std::vector<std::string> generalized_force_names(const kinematics::model& m) {
  std::vector<std::string> names;
  for (const auto& c : m.coordinates())
    names.push_back(c.name + (c.motion == kinematics::motion_type::rotational ? "_moment" : "_force"));
  return names;
}

/// Loads of no kind (the motion's requirement then ends up in the root joint's residuals).
struct no_loads {
  template <class Kinematics>
  void evaluate(double, const Kinematics&, std::vector<external_load<double>>& out) const {
    out.clear();
  }
};

/// Generalised forces at each of `times` (a Storage with generalized_force_names columns).
/// `loads.evaluate(t, ws.kinematics, out)` supplies the external loads of a frame (measured_loads,
/// no_loads, or a ground-reaction estimator); `per_frame(i, ws)` (optional) sees each frame's
/// workspace after the solve (joint reactions for lumbar loads, ...).
template <class Loads, class PerFrame>
[[nodiscard]] Storage inverse_dynamics_over_time(const kinematics::model& m, const coordinate_trajectories& traj,
                                                 std::span<const double> times, const Loads& loads,
                                                 const Vector3d& gravity, PerFrame&& per_frame) {
  MBK_EXPECTS(traj.columns() == m.num_coordinates(), "coordinate trajectories", traj.columns(),
              "expected one column per model coordinate");
  Storage out(generalized_force_names(m), static_cast<index_t>(times.size()), false);
  dynamics_workspace<double> ws(m);
  VecX<double> q, qd, qdd;
  std::vector<external_load<double>> frame_loads;
  for (std::size_t i = 0; i < times.size(); ++i) {
    traj.evaluate(times[i], q, qd, qdd);
    body_accelerations(m, ws, q, qd, qdd);
    loads.evaluate(times[i], ws.kinematics, frame_loads);
    inverse_dynamics_from_accelerations(m, ws, std::span<const external_load<double>>(frame_loads), gravity);
    out.times()[i] = times[i];
    out.values().row(static_cast<index_t>(i)) = ws.tau.transpose();
    per_frame(i, ws);
  }
  return out;
}

template <class Loads>
[[nodiscard]] Storage inverse_dynamics_over_time(const kinematics::model& m, const coordinate_trajectories& traj,
                                                 std::span<const double> times, const Loads& loads,
                                                 const Vector3d& gravity = standard_gravity()) {
  return inverse_dynamics_over_time(m, traj, times, loads, gravity, [](std::size_t, const dynamics_workspace<double>&) {});
}

}  // namespace mbk::kinetics
