#pragma once
// The subject of a kinetics run from an anthropometry JSON file: what `mbk anthropometry` writes
// (io/anthropometry_json.hpp) or the pipeline's / `mbk synth`'s anthropometry.json
// (io/synthetic_trial.hpp's to_json). Read:
//   stature      "height_m" (required, 0.5 .. 3 m)
//   body mass    "mass_kg" when present (the pipeline's estimate, the synthetic truth), else
//                "weight_kg" (`mbk anthropometry`'s weight model); required, > 0 and < 500 kg
//   sex          the procedural body's shape (shape.values, body/procedural_body.hpp's beta) when
//                "body" is "procedural", else a numeric "sex" (-1 .. 1), else weight_model.sex
//                ("m" +1, "f" -1); absent otherwise
//   segments     "segments": [{"name", "mass_kg", "centre_of_mass_m", "inertia_kg_m2"}] or
//                "segment_mass_kg": {name: kg}. Segments with a null mass (not separated by the
//                measurement) are left out, and so are names that are no built-in body
//                (kinetics::builtin_body_of_segment).
// Centres of mass and inertias are kept only where the measured body's frame is the built-in
// model's default pose: the procedural body ("body": "procedural") measured at its rest pose
// ("source": "rest_pose") shares the model's skeleton (body/procedural_proportions.hpp: both are
// built from the same tables, origin on the floor below the mid-hip), and its head, torso,
// pelvis, thighs, shanks and feet stand as the model's do, so a point (x anterior, y left, z up)
// maps to the model's ground as (x, z, -y) and an inertia J to P J P^T. Its rest pose holds the
// arms abducted, not hanging as the model's default pose does, and a fit to a trajectory
// ("source": a file) is posed at one of its frames: there only the masses are used, and the
// bodies keep de Leva's centre-of-mass fractions and radii of gyration
// (kinetics::with_builtin_inertia).
// A malformed file or value throws mbk::parse_error naming the file and the field.

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbk/body/procedural_body.hpp"
#include "mbk/core/error.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/kinetics/builtin_inertia.hpp"

namespace mbk::io {

struct anthropometry_for_kinetics {
  double height_m = 0, mass_kg = 0;
  std::optional<double> sex;  ///< -1 female .. +1 male
  std::vector<kinetics::measured_segment> segments;
};

namespace detail::kinetics_anthropometry {

using json = nlohmann::json;

[[nodiscard]] inline double number(const std::string& file, const json& j, const std::string& field, double lo, double hi) {
  if (!j.is_number()) throw parse_error(file, 0, field, "expected a number");
  const double v = j.get<double>();
  if (!(std::isfinite(v) && v >= lo && v <= hi))
    throw parse_error(file, 0, field, "expected a value in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

[[nodiscard]] inline Vector3d vector3(const std::string& file, const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) throw parse_error(file, 0, field, "expected [x, y, z]");
  Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = number(file, j[static_cast<std::size_t>(i)], field, -1e3, 1e3);
  return v;
}

/// Procedural body frame (x anterior, y left, z up) to OpenSim's ground (x anterior, y up, z right).
[[nodiscard]] inline Matrix3d procedural_to_opensim() {
  Matrix3d P;
  P << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return P;
}

/// The segments whose rest-pose frame is the model's (see the file comment).
[[nodiscard]] inline bool stands_as_the_model(std::string_view name) {
  for (std::string_view s : {"head", "torso", "pelvis", "thigh", "shank", "foot"})
    if (name == s || name.starts_with(std::string(s) + "_")) return true;
  return false;
}

}  // namespace detail::kinetics_anthropometry

[[nodiscard]] inline anthropometry_for_kinetics read_anthropometry_for_kinetics(const std::filesystem::path& path) {
  namespace K = detail::kinetics_anthropometry;
  using json = nlohmann::json;
  const std::string file = path.string();
  json j;
  try {
    j = json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw parse_error(file, 0, "", std::string("expected a JSON document (") + e.what() + ")");
  }
  if (!j.is_object()) throw parse_error(file, 0, "", "expected a JSON object");
  anthropometry_for_kinetics a;
  if (!j.contains("height_m")) throw parse_error(file, 0, "height_m", "missing (expected the stature in metres)");
  a.height_m = K::number(file, j["height_m"], "height_m", 0.5, 3.0);
  const char* mass_key = j.contains("mass_kg") ? "mass_kg" : "weight_kg";
  if (!j.contains(mass_key)) throw parse_error(file, 0, "mass_kg", "missing (expected mass_kg or weight_kg, the body mass)");
  a.mass_kg = K::number(file, j[mass_key], mass_key, 1e-3, 500.0);
  const bool procedural = j.value("body", std::string()) == "procedural";
  const bool rest_pose = j.value("source", std::string()) == "rest_pose";
  if (procedural && j.contains("shape") && j["shape"].is_object() && j["shape"].contains("values")) {
    const json& v = j["shape"]["values"];
    if (!v.is_array() || v.size() != 4) throw parse_error(file, 0, "shape.values", "expected the procedural body's 4 parameters");
    VecX<double> beta(4);
    for (int i = 0; i < 4; ++i) beta[i] = K::number(file, v[static_cast<std::size_t>(i)], "shape.values", -1e3, 1e3);
    a.sex = body::procedural_shape_of(beta).shape.sex;
  } else if (j.contains("sex") && j["sex"].is_number()) {
    a.sex = K::number(file, j["sex"], "sex", -1, 1);
  } else if (j.contains("weight_model") && j["weight_model"].is_object()) {
    const std::string s = j["weight_model"].value("sex", std::string());
    if (s == "m") a.sex = 1.0;
    if (s == "f") a.sex = -1.0;
  }
  if (j.contains("segments")) {
    const json& segs = j["segments"];
    if (!segs.is_array()) throw parse_error(file, 0, "segments", "expected an array of segments");
    const Matrix3d P = K::procedural_to_opensim();
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const std::string field = "segments[" + std::to_string(i) + "]";
      const json& s = segs[i];
      if (!s.is_object() || !s.contains("name") || !s["name"].is_string())
        throw parse_error(file, 0, field + ".name", "expected a segment object with a name");
      kinetics::measured_segment m;
      m.name = s["name"].get<std::string>();
      if (!kinetics::builtin_body_of_segment(m.name) || !s.contains("mass_kg") || s["mass_kg"].is_null()) continue;
      m.mass = K::number(file, s["mass_kg"], field + ".mass_kg", 1e-6, 500.0);
      if (procedural && rest_pose && K::stands_as_the_model(m.name)) {
        if (s.contains("centre_of_mass_m") && !s["centre_of_mass_m"].is_null())
          m.center = P * K::vector3(file, s["centre_of_mass_m"], field + ".centre_of_mass_m");
        if (s.contains("inertia_kg_m2") && !s["inertia_kg_m2"].is_null()) {
          const json& r = s["inertia_kg_m2"];
          if (!r.is_array() || r.size() != 3) throw parse_error(file, 0, field + ".inertia_kg_m2", "expected a 3 x 3 matrix");
          Matrix3d J;
          for (int k = 0; k < 3; ++k) J.row(k) = K::vector3(file, r[static_cast<std::size_t>(k)], field + ".inertia_kg_m2").transpose();
          m.inertia = P * J * P.transpose();
        }
      }
      a.segments.push_back(std::move(m));
    }
  } else if (j.contains("segment_mass_kg")) {
    const json& segs = j["segment_mass_kg"];
    if (!segs.is_object()) throw parse_error(file, 0, "segment_mass_kg", "expected an object of segment masses");
    for (const auto& [name, v] : segs.items()) {
      if (!kinetics::builtin_body_of_segment(name) || v.is_null()) continue;
      a.segments.push_back({name, K::number(file, v, "segment_mass_kg." + name, 1e-6, 500.0), std::nullopt, std::nullopt});
    }
  }
  return a;
}

}  // namespace mbk::io
