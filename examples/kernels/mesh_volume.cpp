// Mass properties of a closed mesh (mbk/mesh/mass_properties.hpp): a 1 x 2 x 3 m box has volume
// 6 and the inertia of a uniform box, I_xx = m (b^2 + c^2) / 12; an icosphere (inscribed in the
// unit sphere) approaches 4/3 pi from below as it is refined.
#include <cmath>
#include <cstdio>
#include <numbers>

#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/primitives.hpp"

int main() {
  const auto box = mbk::mesh::make_box<double>({1.0, 2.0, 3.0});
  const auto props = mbk::mesh::mass_properties(box.vertices, box.faces);  // checks the mesh is closed
  if (!props.ok()) return 1;
  const double density = 1000.0;  // kg/m^3: 6000 kg
  const mbk::Matrix3d I = props.value.inertia(density);
  const double mass = props.value.mass(density);
  const double ixx = mass * (4.0 + 9.0) / 12.0, iyy = mass * (1.0 + 9.0) / 12.0, izz = mass * (1.0 + 4.0) / 12.0;
  const double inertia_err = (I - mbk::Vector3d(ixx, iyy, izz).asDiagonal().toDenseMatrix()).norm() / ixx;
  const auto sphere = mbk::mesh::make_icosphere<double>(1.0, 4);
  const double v = mbk::mesh::signed_volume(sphere.vertices, sphere.faces), exact = 4.0 / 3.0 * std::numbers::pi;
  std::printf("box: volume %.12f m^3, I_xx %.3f kg m^2 (relative inertia error %.1e)\n", props.value.volume, I(0, 0),
              inertia_err);
  std::printf("icosphere (%zu faces): volume %.6f vs 4/3 pi = %.6f\n", sphere.faces.size(), v, exact);
  return std::abs(props.value.volume - 6.0) < 1e-12 && inertia_err < 1e-12 && v < exact && v > 0.99 * exact ? 0 : 1;
}
