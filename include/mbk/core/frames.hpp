#pragma once
// The two world frames mbk meets, and the rotation between them.
// - Calibration world (cameras, triangulation): z up, the floor at z = 0, as a checkerboard laid
//   on the ground defines it.
// - OpenSim / TRC world: y up.
// mbk converts between them as Pose2Sim does (its triangulation writes TRC (X, Y, Z) = world
// (Y, Z, X)), a proper rotation (a cyclic permutation of the axes, det +1), so lengths and
// angles are kept. A subject facing OpenSim's +x (anterior) with its right along OpenSim's +z
// therefore faces the calibration world's +y, with its right along world +x: that is how mbk's
// synthetic captures place the subject.

#include "mbk/core/eigen_types.hpp"

namespace mbk {

/// Calibration world (z up) -> OpenSim (y up): (x, y, z) -> (y, z, x).
template <class T>
[[nodiscard]] Vec3<T> yup_from_zup(const Vec3<T>& p) {
  return Vec3<T>(p.y(), p.z(), p.x());
}

/// OpenSim (y up) -> calibration world (z up); inverse of yup_from_zup: (x, y, z) -> (z, x, y).
template <class T>
[[nodiscard]] Vec3<T> zup_from_yup(const Vec3<T>& p) {
  return Vec3<T>(p.z(), p.x(), p.y());
}

/// The rotation matrix of zup_from_yup (columns: OpenSim's x, y, z axes in the calibration world),
/// for rotating frames rather than points.
template <class T = double>
[[nodiscard]] Mat3<T> zup_from_yup_rotation() {
  Mat3<T> W;
  W << T(0), T(0), T(1), T(1), T(0), T(0), T(0), T(1), T(0);
  return W;
}

}  // namespace mbk
