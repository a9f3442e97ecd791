#pragma once
// Lumbar (L5/S1 or L4/L5) disc compression and shear from the net joint load with a
// single-equivalent-muscle model (Chaffin D.B., Andersson G.B.J., Martin B.J., Occupational
// Biomechanics, Wiley, ch. 6 "static sagittal-plane low-back model"; Morris, Lucas & Bresler
// (1961) for the abdominal-pressure mechanism), compared with the NIOSH limits (Work Practices
// Guide for Manual Lifting, 1981: action limit 3.4 kN, maximum permissible limit 6.4 kN).
//
// Input: the net force R and moment M that the body below the joint exerts on the body above it
// at the joint centre (what inverse dynamics gives), in the disc frame: x anterior, y along the
// spine (superior), z to the right (OpenSim's axes, so +M_z is an extension moment, the sign of
// OpenSim's lumbar_extension coordinate).
//
// The extensor moment M_z is produced by one equivalent muscle (the erector spinae) parallel to
// the spine at moment arm d behind the disc (default 0.05 m, Chaffin et al.), optionally helped by
// the abdominal pressure force F_A acting upward at D_A in front of the disc:
//   F_muscle = max(0, M_z - F_A D_A) / d
// The muscle pulls the upper body down onto the disc and F_A pushes it up, so the disc contact
// force on the upper body is C = R + (F_muscle - F_A) y:
//   compression = R_y + F_muscle - F_A,   anteroposterior shear = R_x,   lateral shear = R_z.
// Flexor moments (M_z < 0) are carried by the abdominal wall, not modelled: F_muscle = 0 and the
// unbalanced moment is reported.
//
// Abdominal pressure (optional, chaffin): P_A = 1e-4 (43 - 0.36 (theta_H + theta_T)) M^1.8 mmHg
// with M the extensor moment in N m and theta_H, theta_T the hip and trunk angles in degrees as
// defined by Chaffin et al. (valid for theta_H + theta_T < 90 deg; P_A is clamped at >= 0), acting
// on the diaphragm area A_D = 465 cm^2 (F_A = P_A A_D, 1 mmHg = 133.322 Pa) at D_A = 0.11 m.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"

namespace mbk::workload {

enum class abdominal_pressure_model { none, chaffin };

struct lumbar_model {
  double extensor_moment_arm = 0.05;  ///< d, m
  abdominal_pressure_model abdominal_pressure = abdominal_pressure_model::none;
  double diaphragm_area = 465e-4;     ///< A_D, m^2
  double abdominal_moment_arm = 0.11; ///< D_A, m
};

/// NIOSH (1981) compressive-force limits, N.
inline constexpr double niosh_action_limit = 3400.0;
inline constexpr double niosh_maximum_permissible_limit = 6400.0;

struct lumbar_load {
  double extensor_moment = 0;      ///< M_z, N m
  double abdominal_pressure = 0;   ///< P_A, mmHg
  double abdominal_force = 0;      ///< F_A, N
  double muscle_force = 0;         ///< F_muscle, N
  double compression = 0;          ///< N, positive = compressive
  double shear_anteroposterior = 0;  ///< N, force on the upper body, positive anterior
  double shear_lateral = 0;        ///< N, positive to the right
  double unbalanced_flexor_moment = 0;  ///< max(0, -M_z), N m (flexor demand, not modelled)
  /// 0 below the action limit, 1 between the action limit and the maximum permissible limit, 2
  /// above it (NaN compression gives -1).
  int niosh_zone = 0;
};

[[nodiscard]] inline int niosh_compression_zone(double compression) {
  if (!std::isfinite(compression)) return -1;
  if (compression < niosh_action_limit) return 0;
  if (compression < niosh_maximum_permissible_limit) return 1;
  return 2;
}

[[nodiscard]] inline std::string_view niosh_zone_text(int zone) {
  switch (zone) {
    case 0: return "below the NIOSH action limit (3.4 kN)";
    case 1: return "between the NIOSH action limit (3.4 kN) and maximum permissible limit (6.4 kN)";
    case 2: return "above the NIOSH maximum permissible limit (6.4 kN)";
    default: return "unknown (missing data)";
  }
}

/// Disc load from the net joint force and moment (disc frame, see above). theta_sum_deg is
/// theta_H + theta_T, used only by the chaffin abdominal-pressure model. NaN inputs give NaN.
[[nodiscard]] inline lumbar_load lumbar_disc_load(const Vector3d& force, const Vector3d& moment, const lumbar_model& m = {},
                                                  double theta_sum_deg = 0.0) {
  MBK_EXPECTS(m.extensor_moment_arm > 0.0, "extensor moment arm", m.extensor_moment_arm, "expected > 0 m");
  lumbar_load r;
  r.extensor_moment = moment.z();
  const double extensor = std::max(0.0, moment.z());
  r.unbalanced_flexor_moment = std::max(0.0, -moment.z());
  if (m.abdominal_pressure == abdominal_pressure_model::chaffin && extensor > 0.0) {
    r.abdominal_pressure = std::max(0.0, 1e-4 * (43.0 - 0.36 * theta_sum_deg) * std::pow(extensor, 1.8));
    constexpr double pascal_per_mmhg = 133.322;
    r.abdominal_force = r.abdominal_pressure * pascal_per_mmhg * m.diaphragm_area;
  }
  r.muscle_force = std::max(0.0, extensor - r.abdominal_force * m.abdominal_moment_arm) / m.extensor_moment_arm;
  r.compression = force.y() + r.muscle_force - r.abdominal_force;
  r.shear_anteroposterior = force.x();
  r.shear_lateral = force.z();
  if (!std::isfinite(moment.z()) || !force.allFinite()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.muscle_force = r.compression = r.shear_anteroposterior = r.shear_lateral = nan;
  }
  r.niosh_zone = niosh_compression_zone(r.compression);
  return r;
}

}  // namespace mbk::workload
