// Body measurements (mbk/anthropometry/measure.hpp + body_model_plan.hpp) on the procedural body
// shaped as ANSUR II's mean man (1.756 m, 85.5 kg): the measured stature is the body's, the
// volume is the closed mesh's, and the weight (the default body_fat model for a man of 30) is
// within 5 % of 85.5 kg (3.2 % heavy: weight.hpp says why the procedural man is too voluminous).
#include <cmath>
#include <cstdio>

#include "mbk/anthropometry/body_model_plan.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/mesh/mass_properties.hpp"

int main() {
  const auto model = mbk::body::make_procedural_body<double>();
  const auto plan = mbk::anthropometry::make_plan(model);  // once per model
  mbk::body::body_parameters<double> p(model);
  p.beta = mbk::body::procedural_beta({.stature = 1.756, .girth = 0.0, .sex = 1.0});
  mbk::body::body_workspace<double> ws(model);
  mbk::RowsX3<double> vertices(model.vertices(), 3);
  mbk::body::forward(model, p, ws, vertices);

  mbk::anthropometry::weight_options weight;  // body_fat: Deurenberg + Siri, lung gas removed
  weight.subject_sex = mbk::anthropometry::sex::male;
  weight.age_years = 30;
  mbk::anthropometry::measure_workspace mws;
  const auto m = mbk::anthropometry::measure(plan, vertices.rowwise(), model.faces.rowwise(),
                                             ws.posed_joints.rowwise(), weight, mws);
  const auto* waist = m.circumference("waist");
  if (!waist) return 1;
  const double mesh_volume = mbk::mesh::signed_volume(vertices.rowwise(), model.faces.rowwise());
  std::printf("height %.3f m, waist %.3f m, volume %.4f m^3, weight %.1f kg, %zu segments, %zu warnings\n",
              m.height_m, waist->tape_m, m.volume_m3, m.weight.weight_kg, m.segments.size(),
              m.warnings.size());
  return std::abs(m.height_m - 1.756) < 0.01 * 1.756 && std::abs(m.volume_m3 - mesh_volume) < 1e-9 &&
                 std::abs(m.weight.weight_kg - 85.5) < 0.05 * 85.5 && m.warnings.empty()
             ? 0
             : 1;
}
