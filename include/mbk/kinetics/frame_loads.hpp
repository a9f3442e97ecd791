#pragma once
// The external loads of one frame of an inverse-dynamics run, as the Loads argument of
// inverse_dynamics_over_time (motion_dynamics.hpp) takes them: measured ground reactions
// (measured_loads.hpp), an estimated ground reaction (estimated_ground_reaction.hpp), or both,
// plus a carried mass (a box in the hands).
//
// The carried mass m is split evenly between the carrier bodies and moves with their origins
// (the hands' origins are the wrists): each carrier gets the force (m / n) (g - a) at its origin,
// a its origin's acceleration (d'Alembert: the hand must hold the load up and accelerate it).
// The load's own rotation is neglected (a point mass). When `carried_during` is not empty the
// mass is carried only at times inside one of its closed intervals (a box picked up and put down).
// Note for the estimated ground reaction: its whole-body momentum covers the model's bodies only,
// so a carried mass that the estimate does not know of ends up in the root residuals.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/kinetics/estimated_ground_reaction.hpp"
#include "mbk/kinetics/inverse_dynamics.hpp"
#include "mbk/kinetics/measured_loads.hpp"

namespace mbk::kinetics {

struct frame_loads {
  const measured_loads* measured = nullptr;
  const estimated_ground_reaction* estimated = nullptr;
  std::vector<index_t> carriers;  ///< bodies holding the carried mass
  double carried_mass = 0;        ///< kg
  Vector3d gravity = standard_gravity();
  std::vector<std::array<double, 2>> carried_during;  ///< [t0, t1] intervals; empty: always

  /// Whether the mass is carried at time t.
  [[nodiscard]] bool carrying(double t) const noexcept {
    if (carriers.empty() || !(carried_mass > 0)) return false;
    if (carried_during.empty()) return true;
    for (const auto& [t0, t1] : carried_during)
      if (t >= t0 && t <= t1) return true;
    return false;
  }

  template <class Kinematics>
  void evaluate(double t, const Kinematics& kin, std::vector<external_load<double>>& out) const {
    out.clear();
    if (measured) measured->evaluate(t, kin, out);
    if (estimated) estimated->evaluate(t, kin, out);
    if (!carrying(t)) return;
    const double share = carried_mass / double(carriers.size());
    for (const index_t b : carriers) {
      const auto& p = kin.body_pose[static_cast<std::size_t>(b)].p;
      const Vector3d a(p[0].dd, p[1].dd, p[2].dd), at(p[0].v, p[1].v, p[2].v);
      out.push_back({b, share * (gravity - a), at, Vector3d::Zero()});
    }
  }
};

}  // namespace mbk::kinetics
