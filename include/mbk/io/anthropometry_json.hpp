#pragma once
// The anthropometry JSON file that `mbk anthropometry` writes (issue 9): every measurement with
// its unit in the key, the measured frame, the shape parameters and the fit residuals.
//   {"body": "procedural", "source": "rest_pose", "frame": null,
//    "shape": {"names": [...], "values": [...]}, "fit": null,
//    "height_m", "volume_m3", "weight_kg", "bmi_kg_m2",
//    "weight_model": {"model", "stature_m" (the stature of the BMI), "density_kg_m3", "body_fat_percent", "tissue_density_kg_m3",
//                     "gas_volume_m3", "age_years_used", "sex", "iterations", "converged"},
//    "<name>_circumference_m" (tape: convex hull in the plane), "<name>_loop_m" (the loop itself),
//    "<name>_m" for each length (height, shoulder_width, arm_length, torso_length, ...),
//    "torso_weight_kg", "left_arm_weight_kg", "right_arm_weight_kg",
//    "segments": [{"name", "volume_m3", "mass_kg", "centre_of_mass_m": [x, y, z],
//                  "inertia_kg_m2": [[...], [...], [...]] (about the centre of mass)}],
//    "warnings": [...]}
// Missing values (NaN) are written as null, never as 0. Numbers are the shortest text that reads
// back exactly (io::append_double).

#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/anthropometry/measure.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/text.hpp"

namespace mbk::io {

/// What the measurements were taken on.
struct anthropometry_context {
  std::string body;                     ///< body model name
  std::string source = "rest_pose";     ///< "rest_pose" or the trajectory file measured
  index_t frame = -1;                   ///< measured frame of the trajectory (-1: none)
  std::vector<std::string> shape_names;
  std::vector<double> shape_values;
  double fit_rms_m = std::numeric_limits<double>::quiet_NaN();  ///< keypoint fit residual (NaN: no fit)
  anthropometry::sex subject_sex = anthropometry::sex::unknown;
};

namespace detail::anthropometry_json {

inline void number(std::string& out, double x) {
  if (std::isfinite(x)) {
    append_double(out, x);
  } else {
    out += "null";
  }
}

inline void string(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\u00";
      out += hex[(c >> 4) & 0xf];
      out += hex[c & 0xf];
    } else {
      out += c;
    }
  }
  out += '"';
}

/// `,\n  "key": ` (the caller appends the value).
inline void key(std::string& out, std::string_view k) {
  out += ",\n  ";
  string(out, k);
  out += ": ";
}

inline void vector3(std::string& out, const Vector3d& v) {
  out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i) out += ", ";
    number(out, v[i]);
  }
  out += ']';
}

}  // namespace detail::anthropometry_json

/// The JSON text of a measurement (see the header comment).
[[nodiscard]] inline std::string format_anthropometry_json(const anthropometry::measurements& m,
                                                           const anthropometry_context& ctx) {
  namespace J = detail::anthropometry_json;
  std::string out = "{\n  \"body\": ";
  J::string(out, ctx.body);
  J::key(out, "source");
  J::string(out, ctx.source);
  J::key(out, "frame");
  if (ctx.frame >= 0) {
    out += std::to_string(ctx.frame);
  } else {
    out += "null";
  }
  J::key(out, "shape");
  out += "{\"names\": [";
  for (std::size_t i = 0; i < ctx.shape_names.size(); ++i) {
    if (i) out += ", ";
    J::string(out, ctx.shape_names[i]);
  }
  out += "], \"values\": [";
  for (std::size_t i = 0; i < ctx.shape_values.size(); ++i) {
    if (i) out += ", ";
    J::number(out, ctx.shape_values[i]);
  }
  out += "]}";
  J::key(out, "fit");
  if (std::isnan(ctx.fit_rms_m)) {
    out += "null";
  } else {
    out += "{\"keypoint_rms_m\": ";
    J::number(out, ctx.fit_rms_m);
    out += '}';
  }
  J::key(out, "height_m");
  J::number(out, m.height_m);
  J::key(out, "volume_m3");
  J::number(out, m.volume_m3);
  J::key(out, "weight_kg");
  J::number(out, m.weight.weight_kg);
  J::key(out, "bmi_kg_m2");
  J::number(out, m.weight.bmi);
  J::key(out, "weight_model");
  out += "{\"model\": ";
  J::string(out, anthropometry::to_string(m.weight.model));
  const std::pair<const char*, double> weight_fields[] = {{"stature_m", m.weight.stature_m},
                                                          {"density_kg_m3", m.weight.density_kg_m3},
                                                          {"body_fat_percent", m.weight.body_fat_percent},
                                                          {"tissue_density_kg_m3", m.weight.tissue_density_kg_m3},
                                                          {"gas_volume_m3", m.weight.gas_volume_m3},
                                                          {"age_years_used", m.weight.age_years_used}};
  for (const auto& [k, v] : weight_fields) {
    out += ", ";
    J::string(out, k);
    out += ": ";
    J::number(out, v);
  }
  out += ", \"sex\": ";
  J::string(out, anthropometry::to_string(ctx.subject_sex));
  out += ", \"iterations\": " + std::to_string(m.weight.iterations);
  out += std::string(", \"converged\": ") + (m.weight.converged ? "true" : "false") + "}";
  for (const auto& c : m.circumferences) {
    J::key(out, c.name + "_circumference_m");
    J::number(out, c.tape_m);
    J::key(out, c.name + "_loop_m");
    J::number(out, c.loop_m);
  }
  for (const auto& l : m.lengths) {
    J::key(out, l.name + "_m");
    J::number(out, l.m);
  }
  J::key(out, "torso_weight_kg");
  J::number(out, m.torso_kg);
  J::key(out, "left_arm_weight_kg");
  J::number(out, m.left_arm_kg);
  J::key(out, "right_arm_weight_kg");
  J::number(out, m.right_arm_kg);
  J::key(out, "segments");
  out += '[';
  for (std::size_t i = 0; i < m.segments.size(); ++i) {
    const auto& s = m.segments[i];
    out += i ? ",\n    {\"name\": " : "\n    {\"name\": ";
    J::string(out, s.name);
    out += ", \"volume_m3\": ";
    J::number(out, s.volume_m3);
    out += ", \"mass_kg\": ";
    J::number(out, s.mass_kg);
    out += ", \"centre_of_mass_m\": ";
    J::vector3(out, s.centre_of_mass);
    out += ", \"inertia_kg_m2\": [";
    for (int r = 0; r < 3; ++r) {
      if (r) out += ", ";
      J::vector3(out, s.inertia_kg_m2.row(r).transpose());
    }
    out += "]}";
  }
  out += m.segments.empty() ? "]" : "\n  ]";
  J::key(out, "warnings");
  out += '[';
  for (std::size_t i = 0; i < m.warnings.size(); ++i) {
    if (i) out += ", ";
    J::string(out, m.warnings[i]);
  }
  out += "]\n}\n";
  return out;
}

/// Writes the JSON file atomically.
inline void write_anthropometry_json(const std::filesystem::path& path, const anthropometry::measurements& m,
                                     const anthropometry_context& ctx) {
  write_file_atomically(path, format_anthropometry_json(m, ctx));
}

}  // namespace mbk::io
