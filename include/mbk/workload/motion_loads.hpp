#pragma once
// Inverse dynamics of a whole motion with its loads, and the L5/S1 series: the one sequence that
// `mbk kinetics`, `mbk pipeline`'s kinetics stage and `mbk synth`'s ground-truth joint moments
// share.
//   1. The loads of each frame (kinetics/frame_loads.hpp): measured ground reactions when given;
//      with `estimate_ground_reaction`, the estimate of kinetics/estimated_ground_reaction.hpp
//      built on the model's default feet (heel and toe markers) and calibrated on the motion's
//      own frames (floor height = the lowest foot point, floor velocity = the stance feet's
//      median); a carried mass on the carrier bodies.
//   2. inverse_dynamics_over_time at the frames: the generalised forces, OpenSim's columns.
//   3. With a lumbar joint, its reaction through the single-equivalent-muscle model at every
//      frame (workload/lumbar_series.hpp).
// The estimated ground reaction balances the model's own momentum only: a carried mass is not in
// it, so its weight ends up in the root residuals (pelvis_t*_force) and not in the legs; the
// lumbar and upper-body moments include it fully (they are computed from the hands down).

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/storage.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/kinetics/coordinate_derivatives.hpp"
#include "mbk/kinetics/estimated_ground_reaction.hpp"
#include "mbk/kinetics/frame_loads.hpp"
#include "mbk/kinetics/measured_loads.hpp"
#include "mbk/kinetics/motion_dynamics.hpp"
#include "mbk/workload/lumbar_series.hpp"

namespace mbk::workload {

struct motion_load_options {
  Vector3d gravity = kinetics::standard_gravity();
  const kinetics::measured_loads* measured = nullptr;  ///< force plates (or none)
  bool estimate_ground_reaction = false;
  kinetics::ground_contact_options contact;
  std::vector<index_t> carriers;  ///< bodies holding `carried_mass` (kg)
  double carried_mass = 0;
  std::vector<std::array<double, 2>> carried_during;  ///< empty: carried throughout
  std::optional<index_t> lumbar_joint;                 ///< joint whose reaction is the L5/S1 load
  lumbar_model lumbar;
};

struct motion_load_result {
  Storage forces;                                           ///< generalised forces, OpenSim's columns
  std::optional<lumbar_series> lumbar;                      ///< with a lumbar joint
  std::optional<kinetics::estimated_ground_reaction> ground;  ///< with the estimate (its floor, ...)
};

/// The analysis of the file comment at `frames` of `traj`. `per_frame(i, ws, ground)` (optional)
/// sees each frame's solved workspace and the ground-reaction estimator (nullptr without one).
[[nodiscard]] inline motion_load_result analyse_motion_loads(
    const kinematics::model& m, const kinetics::coordinate_trajectories& traj, std::span<const double> frames,
    const motion_load_options& o,
    const std::function<void(std::size_t, const kinetics::dynamics_workspace<double>&,
                             const kinetics::estimated_ground_reaction*)>& per_frame = {}) {
  motion_load_result r;
  if (o.estimate_ground_reaction) {
    r.ground.emplace(m, kinetics::default_feet(m), o.gravity, o.contact);
    r.ground->calibrate(traj, frames);
  }
  kinetics::frame_loads loads{o.measured, r.ground ? &*r.ground : nullptr, o.carriers, o.carried_mass, o.gravity,
                              o.carried_during};
  if (o.lumbar_joint) {
    r.lumbar.emplace(m, *o.lumbar_joint, o.lumbar);
    r.lumbar->reserve(frames.size());
  }
  r.forces = kinetics::inverse_dynamics_over_time(m, traj, frames, loads, o.gravity,
                                                  [&](std::size_t i, const kinetics::dynamics_workspace<double>& ws) {
                                                    if (r.lumbar) r.lumbar->record(frames[i], ws);
                                                    if (per_frame) per_frame(i, ws, r.ground ? &*r.ground : nullptr);
                                                  });
  return r;
}

}  // namespace mbk::workload
