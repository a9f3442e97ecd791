#pragma once
// Segment inertial parameters from a BSIP table row (segment_tables.hpp), scaled to a subject:
//   mass      m = fraction * body mass
//   centre    c = proximal + com * (distal - proximal)
//   inertia   I = R diag(m (r_sag L)^2, m (r_long L)^2, m (r_trans L)^2) R^T   about c,
// with L = |distal - proximal| and R = [e_ap e_long e_ml] the segment's anatomical axes expressed
// in the segment frame: e_long = (proximal - distal) / L (pointing proximally, "up" in the
// anatomical pose), e_ap the given anterior direction made orthogonal to e_long, e_ml = e_ap x
// e_long (to the subject's right, OpenSim's z). In OpenSim's convention (x anterior, y up, z
// right) and a segment frame aligned with it, R is the identity.
//
// Tables without a published longitudinal radius (Dempster) take it from `longitudinal_fallback`
// (default: de Leva's ratio for the same segment name, else NaN, which is rejected).

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/kinetics/segment_tables.hpp"

namespace mbk::kinetics {

/// Mass properties of one segment, OpenSim's convention: mass (kg), centre of mass in the segment
/// frame (m), inertia about the centre of mass expressed in the segment frame (kg m^2).
struct mass_properties {
  double mass = 0.0;
  Vector3d center = Vector3d::Zero();
  Matrix3d inertia = Matrix3d::Zero();
};

/// The geometry of a segment in its own frame (metres): endpoints as the table defines them and a
/// direction pointing anteriorly (need not be orthogonal to the segment).
struct segment_geometry {
  Vector3d proximal = Vector3d::Zero();
  Vector3d distal = -Vector3d::UnitY();
  Vector3d anterior = Vector3d::UnitX();
};

/// Scales one table row to a subject of `body_mass` kg whose segment has the given geometry.
/// `longitudinal_ratio` overrides the row's r_longitudinal (required when the row has none).
[[nodiscard]] inline mass_properties scale_segment(const segment_fractions& row, double body_mass,
                                                   const segment_geometry& g,
                                                   std::optional<double> longitudinal_ratio = std::nullopt) {
  MBK_EXPECTS(std::isfinite(body_mass) && body_mass > 0.0, "body mass", body_mass, "expected a positive mass (kg)");
  const Vector3d axis = g.proximal - g.distal;
  const double L = axis.norm();
  MBK_EXPECTS(std::isfinite(L) && L > 0.0, "segment " + std::string(row.segment) + " length", L,
              "expected distinct finite endpoints");
  const Vector3d e_long = axis / L;
  Vector3d e_ap = g.anterior - g.anterior.dot(e_long) * e_long;
  MBK_EXPECTS(e_ap.norm() > 1e-9 * std::max(1.0, g.anterior.norm()), "segment " + std::string(row.segment) + " anterior",
              g.anterior.norm(), "expected a direction not parallel to the segment axis");
  e_ap.normalize();
  const Vector3d e_ml = e_ap.cross(e_long);
  const double r_long = longitudinal_ratio.value_or(row.r_longitudinal);
  MBK_EXPECTS(std::isfinite(row.r_sagittal) && std::isfinite(row.r_transverse) && std::isfinite(r_long),
              "segment " + std::string(row.segment) + " radii of gyration", r_long,
              "expected published radii (give the longitudinal ratio for tables without one)");

  mass_properties p;
  p.mass = row.mass * body_mass;
  p.center = g.proximal + row.com * (g.distal - g.proximal);
  Matrix3d R;
  R.col(0) = e_ap;
  R.col(1) = e_long;
  R.col(2) = e_ml;
  const auto moment = [&](double r) { return p.mass * (r * L) * (r * L); };
  const Vector3d principal(moment(row.r_sagittal), moment(r_long), moment(row.r_transverse));
  p.inertia = R * principal.asDiagonal() * R.transpose();
  return p;
}

/// de Leva's longitudinal radius ratio for a segment of the same name (the fallback for tables
/// that publish none), NaN when de Leva has no such segment.
[[nodiscard]] inline double de_leva_longitudinal_ratio(std::string_view segment, sex s) {
  const auto row = de_leva_1996(s).find(segment);
  return row ? row->r_longitudinal : detail::unpublished;
}

/// Scales `segment` of `table`; throws mbk::invalid_argument when the table has no such segment.
/// Rows without a longitudinal radius borrow de Leva's (same sex) when no ratio is given.
[[nodiscard]] inline mass_properties scale_segment(const segment_table& table, std::string_view segment,
                                                   double body_mass, const segment_geometry& g, sex s = sex::male) {
  const auto row = table.find(segment);
  if (!row) throw_invalid_argument("segment", segment, "expected a segment of " + std::string(table.name));
  std::optional<double> r_long;
  if (!std::isfinite(row->r_longitudinal)) r_long = de_leva_longitudinal_ratio(segment, s);
  return scale_segment(*row, body_mass, g, r_long);
}

}  // namespace mbk::kinetics
