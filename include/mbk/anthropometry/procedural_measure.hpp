#pragma once
// Measurements of the built-in procedural body for a shape (stature, girth, sex), in the rest
// pose: the anthropometry a pipeline reports when it has no silhouettes to fit the girth to
// (girth 0 = the population mean at that stature), and the ground truth of synthetic subjects.

#include <cmath>

#include "mbk/anthropometry/body_model_plan.hpp"
#include "mbk/anthropometry/measure.hpp"
#include "mbk/anthropometry/weight.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/mesh/mass_properties.hpp"

namespace mbk::anthropometry {

/// The weight options for a procedural body of sex `body_sex` (-1 female .. +1 male): a body of
/// known sex is a person of that sex, so options that leave the subject's sex unknown take the
/// body's (its sign; 0 stays unknown, which averages the sex-specific equations of body_fat).
[[nodiscard]] inline weight_options with_body_sex(weight_options w, double body_sex) noexcept {
  if (w.subject_sex == sex::unknown && body_sex != 0) w.subject_sex = body_sex < 0 ? sex::female : sex::male;
  return w;
}

/// The procedural body model and its measurement plan, built once.
struct procedural_measurer {
  body::body_model<double> model = body::make_procedural_body<double>();
  plan measurement_plan = make_plan(model);

  /// Rest-pose vertices and joints of a shape.
  void pose(const body::procedural_shape& shape, RowsX3<double>& vertices, RowsX3<double>& joints) const {
    body::body_parameters<double> p(model);
    p.beta = body::procedural_beta(shape);
    body::body_workspace<double> ws(model);
    vertices.resize(model.vertices(), 3);
    body::forward(model, p, ws, vertices);
    joints = ws.posed_joints;
  }

  [[nodiscard]] measurements measure_shape(const body::procedural_shape& shape, const weight_options& w = {}) const {
    RowsX3<double> v, j;
    pose(shape, v, j);
    measure_workspace ws;
    return measure(measurement_plan, v.rowwise(), model.faces.rowwise(), j.rowwise(), with_body_sex(w, shape.sex), ws);
  }

  /// Enclosed volume of a shape (m^3).
  [[nodiscard]] double volume(const body::procedural_shape& shape) const {
    RowsX3<double> v, j;
    pose(shape, v, j);
    return mesh::mass_properties(v.rowwise(), model.faces.rowwise(), mesh::assume_closed).volume;
  }

  /// The girth at which the shape's estimated weight is `mass_kg` (bisection on [-0.6, 1.5]; the
  /// volume grows monotonically with girth). NaN when the mass is outside the family's range.
  [[nodiscard]] double girth_for_mass(double stature, double body_sex, double mass_kg, const weight_options& w = {}) const {
    const weight_options options = with_body_sex(w, body_sex);
    const auto weight_at = [&](double g) {
      return estimate_weight(volume({stature, g, body_sex}), stature, options).weight_kg;
    };
    double lo = -0.6, hi = 1.5;
    if (!(weight_at(lo) <= mass_kg && mass_kg <= weight_at(hi))) return std::nan("");
    for (int i = 0; i < 50 && hi - lo > 1e-6; ++i) {
      const double mid = 0.5 * (lo + hi);
      (weight_at(mid) < mass_kg ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

}  // namespace mbk::anthropometry
