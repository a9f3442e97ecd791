#pragma once
// OpenSim kinetics documents: ExternalLoads (a set of ExternalForce read from a data file, e.g.
// force-plate ground reactions) and the InverseDynamicsTool setup, plus the model's gravity.
//
// ExternalForce semantics (OpenSim 4.x): the force and torque columns of the data file are
// expressed in `force_expressed_in_body`, the point in `point_expressed_in_body` (both "ground" by
// default); the columns of an identifier are the three whose labels start with it (in file order:
// "ground_force_v" -> ground_force_vx, _vy, _vz); an empty identifier means no such component
// (no point: the body origin; no torque: none). Before OpenSim 4.0 `isDisabled` = true meant not
// applied.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/opensim_xml.hpp"
#include "mbk/io/text.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/kinetics/measured_loads.hpp"

namespace mbk::io {

struct external_force_spec {
  std::string name;
  bool applies = true;
  std::string applied_to_body;
  std::string force_expressed_in_body = "ground";
  std::string point_expressed_in_body = "ground";
  std::string force_identifier, point_identifier, torque_identifier;
  std::string data_source_name;
};

struct external_loads_spec {
  std::vector<external_force_spec> forces;
  /// The data file as written (relative to the XML file's folder when not absolute).
  std::string datafile;
};

/// Parses an ExternalLoads document; `source` names it in errors.
[[nodiscard]] inline external_loads_spec parse_external_loads(std::string_view text, const std::string& source = "") {
  using detail::opensim::xml_reader;
  const xml_reader x(text, source);
  int version = 0;
  const pugi::xml_node root = x.root(version);
  if (std::string_view(root.name()) != "ExternalLoads")
    x.fail(root, root.name(), "expected an <ExternalLoads> document");
  external_loads_spec out;
  out.datafile = xml_reader::text(root, "datafile");
  for (const pugi::xml_node f : xml_reader::set_objects(root)) {
    if (std::string_view(f.name()) != "ExternalForce")
      x.fail(f, xml_reader::describe(f), "expected ExternalForce elements in the set");
    external_force_spec s;
    s.name = f.attribute("name").value();
    s.applies = f.child("appliesForce") ? x.boolean(f, "appliesForce", true) : !x.boolean(f, "isDisabled", false);
    s.applied_to_body = xml_reader::text(f, "applied_to_body");
    if (s.applied_to_body.empty()) x.fail(f, xml_reader::describe(f) + "/applied_to_body", "expected a body name");
    s.force_expressed_in_body = xml_reader::text(f, "force_expressed_in_body", "ground");
    s.point_expressed_in_body = xml_reader::text(f, "point_expressed_in_body", "ground");
    s.force_identifier = xml_reader::text(f, "force_identifier");
    s.point_identifier = xml_reader::text(f, "point_identifier");
    s.torque_identifier = xml_reader::text(f, "torque_identifier");
    s.data_source_name = xml_reader::text(f, "data_source_name");
    if (s.force_identifier.empty() && s.torque_identifier.empty())
      x.fail(f, xml_reader::describe(f), "expected a force_identifier or a torque_identifier");
    out.forces.push_back(std::move(s));
  }
  return out;
}

[[nodiscard]] inline external_loads_spec read_external_loads(const std::filesystem::path& path) {
  return parse_external_loads(read_file(path), path.string());
}

/// The applied forces of `spec` resolved against model bodies (names -> indices; "ground" = 0).
/// Throws mbk::parse_error naming `source` when a body is not in the model.
[[nodiscard]] inline std::vector<kinetics::table_force> resolve_external_forces(const kinematics::model& m,
                                                                              const external_loads_spec& spec,
                                                                              const std::string& source = "") {
  std::vector<kinetics::table_force> out;
  const auto body = [&](const std::string& name, const external_force_spec& f, const char* field) {
    const auto b = m.find_body(name);
    if (!b) throw parse_error(source, 0, "ExternalForce '" + f.name + "'/" + field, "no body '" + name + "' in model " + m.name());
    return *b;
  };
  for (const auto& f : spec.forces) {
    if (!f.applies) continue;
    kinetics::table_force t;
    t.name = f.name;
    t.applied_to_body = body(f.applied_to_body, f, "applied_to_body");
    t.force_expressed_in = body(f.force_expressed_in_body, f, "force_expressed_in_body");
    t.point_expressed_in = body(f.point_expressed_in_body, f, "point_expressed_in_body");
    t.force_identifier = f.force_identifier;
    t.point_identifier = f.point_identifier;
    t.torque_identifier = f.torque_identifier;
    out.push_back(std::move(t));
  }
  return out;
}

/// The settings of an InverseDynamicsTool setup that mbk uses (paths as written).
struct inverse_dynamics_setup {
  std::string model_file, coordinates_file, external_loads_file, output_gen_force_file;
  std::optional<double> time_start, time_end;
  bool coordinates_in_degrees = true;
  double lowpass_cutoff_frequency_for_coordinates = -1.0;  ///< OpenSim's default: no filtering
};

[[nodiscard]] inline inverse_dynamics_setup parse_inverse_dynamics_setup(std::string_view text,
                                                                         const std::string& source = "") {
  using detail::opensim::xml_reader;
  const xml_reader x(text, source);
  int version = 0;
  const pugi::xml_node root = x.root(version);
  if (std::string_view(root.name()) != "InverseDynamicsTool")
    x.fail(root, root.name(), "expected an <InverseDynamicsTool> document");
  inverse_dynamics_setup s;
  s.model_file = xml_reader::text(root, "model_file");
  s.coordinates_file = xml_reader::text(root, "coordinates_file");
  s.external_loads_file = xml_reader::text(root, "external_loads_file");
  s.output_gen_force_file = xml_reader::text(root, "output_gen_force_file");
  if (root.child("time_range")) {
    const auto r = x.numbers(root, "time_range", 2);
    if (!(r[0] <= r[1])) x.fail(root.child("time_range"), "time_range", "expected start <= end");
    s.time_start = r[0];
    s.time_end = r[1];
  }
  s.coordinates_in_degrees = x.boolean(root, "coordinates_in_degrees", true);
  s.lowpass_cutoff_frequency_for_coordinates = x.number(root, "lowpass_cutoff_frequency_for_coordinates", -1.0);
  return s;
}

[[nodiscard]] inline inverse_dynamics_setup read_inverse_dynamics_setup(const std::filesystem::path& path) {
  return parse_inverse_dynamics_setup(read_file(path), path.string());
}

/// The <gravity> of an .osim model (OpenSim's default (0, -9.80665, 0) when absent).
[[nodiscard]] inline Vector3d parse_osim_gravity(std::string_view text, const std::string& source = "") {
  using detail::opensim::xml_reader;
  const xml_reader x(text, source);
  int version = 0;
  const pugi::xml_node model = x.root(version);
  return x.vec3(model, "gravity", Vector3d(0.0, -9.80665, 0.0));
}

[[nodiscard]] inline Vector3d read_osim_gravity(const std::filesystem::path& path) {
  return parse_osim_gravity(read_file(path), path.string());
}

}  // namespace mbk::io
