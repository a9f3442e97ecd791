#pragma once
// The measurement engine (measure.hpp) on a body::body_model: the names its definitions are
// resolved against (joint names, landmark vertices), the plan made on the model's template (the
// rest mesh at beta = 0, rest joints J_T), and the definitions table of a model by its name.
// A plan made once serves every shape and pose of the model: it holds vertex and joint indices
// and face subsets, which the model's fixed topology keeps valid (the face subsets are chosen
// generously, and measure() falls back to the whole mesh when a subset has no loop around the
// point).

#include <string>
#include <string_view>

#include "mbk/anthropometry/definitions.hpp"
#include "mbk/anthropometry/measure.hpp"
#include "mbk/body/body_model.hpp"
#include "mbk/core/error.hpp"

namespace mbk::anthropometry {

/// The joint names and landmarks of a body model.
template <RealScalar Real>
[[nodiscard]] model_names names_of(const body::body_model<Real>& m) {
  MBK_EXPECTS(static_cast<index_t>(m.joint_names.size()) == m.joints(), "body_model.joint_names", m.joint_names.size(),
              "expected named joints (the measurement definitions refer to joints by name)");
  model_names n;
  n.joints = m.joint_names;
  for (const auto& l : m.landmarks) n.landmarks.emplace_back(l.name, l.vertex);
  return n;
}

/// The definitions written for a body model by its name: "procedural", "makehuman" or "smplx"
/// (definitions.hpp). Throws mbk::invalid_argument for another name.
[[nodiscard]] inline definitions definitions_for(std::string_view body_name) {
  if (body_name == "procedural") return procedural_definitions();
  if (body_name == "makehuman") return makehuman_definitions();
  if (body_name == "smplx") return smplx_definitions();
  MBK_EXPECTS(false, "body model", std::string(body_name), "expected procedural, makehuman or smplx");
  return {};
}

/// The plan of `defs` on the model's template mesh and rest joints.
template <RealScalar Real>
[[nodiscard]] plan make_plan(const definitions& defs, const body::body_model<Real>& m) {
  MBK_EXPECTS(m.faces.rows() > 0, "body_model.faces", m.faces.rows(), "expected a mesh (faces) to measure");
  return make_plan(defs, names_of(m), m.template_vertices.rowwise(), m.faces.rowwise(), m.joint_template.rowwise());
}

/// The plan of the model's own definitions (definitions_for(m.name)).
template <RealScalar Real>
[[nodiscard]] plan make_plan(const body::body_model<Real>& m) {
  return make_plan(definitions_for(m.name), m);
}

}  // namespace mbk::anthropometry
