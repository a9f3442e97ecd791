#pragma once
// OpenSim setup and set files for inverse kinematics:
//  - IK setup (<InverseKinematicsTool>, also OpenSim's own misspelt <InverseKinemtaticsTool>):
//    model_file, marker_file, output_motion_file, coordinate_file (resolved relative to the setup
//    file's folder, as OpenSim does), accuracy, constraint_weight, time_range, report_errors and
//    the IKTaskSet, inline or in the file its `file` attribute names;
//  - IK task sets (<IKTaskSet>): IKMarkerTask (apply, weight) and IKCoordinateTask (apply,
//    weight, value_type default_value / manual_value, value). OpenSim's defaults: apply true,
//    weight 0, value_type default_value. value_type from_file needs a coordinate file and GCV
//    smoothing, which mbk does not do: it is a parse error naming the task;
//  - marker sets (<MarkerSet>, 4.x socket_parent_frame "/bodyset/<body>" or 3.x <body>): markers
//    to attach to a model (kinematics::attach_markers).

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pugixml.hpp>

#include "mbk/core/error.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/opensim_xml.hpp"
#include "mbk/kinematics/inverse_kinematics.hpp"
#include "mbk/kinematics/model.hpp"

namespace mbk::io {

struct ik_setup {
  std::filesystem::path model_file;          ///< empty when the setup names none
  std::filesystem::path marker_file;
  std::filesystem::path output_motion_file;
  std::filesystem::path coordinate_file;
  double accuracy = 1e-5;
  double constraint_weight = std::numeric_limits<double>::infinity();  ///< read, not used (couplers are exact)
  std::optional<std::pair<double, double>> time_range;
  bool report_errors = true;
  kinematics::ik_task_set tasks;
};

namespace detail::setup {

using opensim::xml_reader;

/// A file property resolved against `dir`; empty for "" and OpenSim's "Unassigned".
inline std::filesystem::path file_property(const pugi::xml_node& n, const char* name, const std::filesystem::path& dir) {
  const std::string s = xml_reader::text(n, name);
  if (s.empty() || s == "Unassigned") return {};
  const std::filesystem::path p(s);
  return p.is_absolute() ? p : (dir / p).lexically_normal();
}

inline void read_task_objects(const xml_reader& x, const pugi::xml_node& set, kinematics::ik_task_set& out) {
  for (const pugi::xml_node t : xml_reader::set_objects(set)) {
    const std::string_view tag = t.name();
    const std::string name = t.attribute("name").value();
    const std::string where = xml_reader::describe(t);
    if (name.empty()) x.fail(t, where, "expected a name attribute");
    if (!x.boolean(t, "apply", true)) continue;
    const double weight = x.number(t, "weight", 0.0);
    if (weight < 0) x.fail(t, where + "/weight", "expected a weight >= 0");
    if (tag == "IKMarkerTask") {
      out.markers.push_back({name, weight});
    } else if (tag == "IKCoordinateTask") {
      const std::string type = xml_reader::text(t, "value_type", "default_value");
      kinematics::ik_coordinate_task task{name, weight, std::nullopt};
      if (type == "manual_value")
        task.target = x.number(t, "value", 0.0);
      else if (type == "from_file")
        x.fail(t, where + "/value_type", "from_file is not supported (give default_value or manual_value)");
      else if (type != "default_value")
        x.fail(t, where + "/value_type", "expected default_value, manual_value or from_file, got '" + type + "'");
      out.coordinates.push_back(std::move(task));
    } else {
      x.fail(t, where, "expected IKMarkerTask or IKCoordinateTask");
    }
  }
}

inline kinematics::ik_task_set parse_task_set(std::string_view text, const std::string& source,
                                              const std::filesystem::path& dir, int depth);

/// The tasks of an <IKTaskSet> element: its objects, or those of the file its `file` names.
inline kinematics::ik_task_set task_set_of(const xml_reader& x, const pugi::xml_node& set, const std::filesystem::path& dir,
                                           int depth) {
  const std::string file = std::string(trim(set.attribute("file").value()));
  if (!file.empty() && file != "Unassigned") {
    if (depth > 8) x.fail(set, "IKTaskSet@file", "task set files refer to each other in a cycle");
    std::filesystem::path p(file);
    if (!p.is_absolute()) p = dir / p;
    return parse_task_set(read_file(p), p.string(), p.parent_path(), depth + 1);
  }
  kinematics::ik_task_set out;
  read_task_objects(x, set, out);
  return out;
}

inline kinematics::ik_task_set parse_task_set(std::string_view text, const std::string& source,
                                              const std::filesystem::path& dir, int depth) {
  const xml_reader x(text, source);
  int version = 0;
  const pugi::xml_node root = x.root(version);
  if (std::string_view(root.name()) != "IKTaskSet") x.fail(root, root.name(), "expected an IKTaskSet");
  return task_set_of(x, root, dir, depth);
}

}  // namespace detail::setup

/// Parses an IK setup; `dir` is the folder file names are relative to (the setup's folder).
[[nodiscard]] inline ik_setup parse_ik_setup(std::string_view text, const std::string& source,
                                             const std::filesystem::path& dir) {
  using detail::setup::xml_reader;
  const xml_reader x(text, source);
  int version = 0;
  const pugi::xml_node tool = x.root(version);
  const std::string_view tag = tool.name();
  if (tag != "InverseKinematicsTool" && tag != "InverseKinemtaticsTool")
    x.fail(tool, std::string(tag), "expected an InverseKinematicsTool setup");
  ik_setup s;
  s.model_file = detail::setup::file_property(tool, "model_file", dir);
  s.marker_file = detail::setup::file_property(tool, "marker_file", dir);
  s.output_motion_file = detail::setup::file_property(tool, "output_motion_file", dir);
  s.coordinate_file = detail::setup::file_property(tool, "coordinate_file", dir);
  s.accuracy = x.number(tool, "accuracy", 1e-5);
  if (!(s.accuracy > 0)) x.fail(tool.child("accuracy"), "accuracy", "expected a positive accuracy");
  const std::string cw = xml_reader::text(tool, "constraint_weight");
  if (!cw.empty() && cw != "Inf" && cw != "inf" && cw != "Infinity") s.constraint_weight = x.number(tool, "constraint_weight", 0);
  if (tool.child("time_range")) {
    const auto r = x.numbers(tool, "time_range", 2);
    if (!(r[0] <= r[1])) x.fail(tool.child("time_range"), "time_range", "expected start <= end");
    s.time_range = std::pair{r[0], r[1]};
  }
  s.report_errors = x.boolean(tool, "report_errors", true);
  if (const pugi::xml_node set = tool.child("IKTaskSet")) s.tasks = detail::setup::task_set_of(x, set, dir, 0);
  return s;
}

/// Reads an IK setup file (names resolved relative to its folder).
[[nodiscard]] inline ik_setup read_ik_setup(const std::filesystem::path& path) {
  return parse_ik_setup(read_file(path), path.string(), path.has_parent_path() ? path.parent_path() : ".");
}

/// Reads a standalone IK task set file.
[[nodiscard]] inline kinematics::ik_task_set read_ik_task_set(const std::filesystem::path& path) {
  return detail::setup::parse_task_set(read_file(path), path.string(), path.has_parent_path() ? path.parent_path() : ".", 0);
}

/// Parses a marker set for model `m` (bodies by name: "/bodyset/<body>", "<body>", or 3.x <body>).
[[nodiscard]] inline std::vector<kinematics::marker> parse_marker_set(std::string_view text, const std::string& source,
                                                                    const kinematics::model& m) {
  using detail::setup::xml_reader;
  const xml_reader x(text, source);
  int version = 0;
  const pugi::xml_node root = x.root(version);
  const pugi::xml_node set = std::string_view(root.name()) == "MarkerSet" ? root : root.child("MarkerSet");
  if (!set) x.fail(root, root.name(), "expected a MarkerSet");
  std::vector<kinematics::marker> out;
  for (const pugi::xml_node mk : xml_reader::set_objects(set)) {
    const std::string where = xml_reader::describe(mk);
    kinematics::marker marker;
    marker.name = mk.attribute("name").value();
    if (marker.name.empty()) x.fail(mk, where, "expected a name attribute");
    std::string frame = xml_reader::text(mk, "socket_parent_frame");
    if (frame.empty()) frame = xml_reader::text(mk, "body");
    const std::string prefix = "/bodyset/";
    if (frame.rfind(prefix, 0) == 0) frame = frame.substr(prefix.size());
    if (frame == "/ground") frame = "ground";
    const auto body = m.find_body(frame);
    if (!body) x.fail(mk, where, "'" + frame + "' is not a body of model '" + m.name() + "'");
    marker.body = *body;
    marker.location = x.vec3(mk, "location");
    marker.fixed = x.boolean(mk, "fixed", false);
    out.push_back(std::move(marker));
  }
  return out;
}

[[nodiscard]] inline std::vector<kinematics::marker> read_marker_set(const std::filesystem::path& path,
                                                                   const kinematics::model& m) {
  return parse_marker_set(read_file(path), path.string(), m);
}

}  // namespace mbk::io
