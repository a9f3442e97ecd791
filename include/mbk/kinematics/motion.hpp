#pragma once
// Motions: the coordinates of a model over time as a Storage (what an OpenSim .mot holds), and
// back. OpenSim writes rotational coordinates in degrees and every other coordinate (translational
// and coupled) as it is (Model::getSimbodyEngine().convertRadiansToDegrees converts only
// Rotational ones); columns are the model's coordinates in model order, with inDegrees=yes.

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/storage.hpp"
#include "mbk/kinematics/model.hpp"

namespace mbk::kinematics {

/// Factor from model units to motion-file units for coordinate c (180/pi for rotational ones).
[[nodiscard]] inline double motion_unit_factor(const model& m, index_t c, bool in_degrees = true) {
  return in_degrees && m.coordinates()[static_cast<std::size_t>(c)].motion == motion_type::rotational
             ? 180.0 / std::numbers::pi
             : 1.0;
}

/// A Storage with one column per coordinate (model order), rotational ones in degrees.
/// q: frames x num_coordinates, radians and metres.
[[nodiscard]] inline Storage motion_to_storage(const model& m, const std::vector<double>& times,
                                               const Eigen::Ref<const MatXRowMajor<double>>& q) {
  MBK_EXPECTS(q.cols() == m.num_coordinates(), "motion columns", q.cols(), "expected model.num_coordinates()");
  MBK_EXPECTS(static_cast<index_t>(times.size()) == q.rows(), "motion times", times.size(), "expected one per row");
  std::vector<std::string> names;
  for (const auto& c : m.coordinates()) names.push_back(c.name);
  Storage s(std::move(names), q.rows(), true);
  for (index_t r = 0; r < q.rows(); ++r) {
    s.times()[static_cast<std::size_t>(r)] = times[static_cast<std::size_t>(r)];
    for (index_t c = 0; c < q.cols(); ++c) s.values()(r, c) = q(r, c) * motion_unit_factor(m, c);
  }
  return s;
}

/// Full coordinates (rows x num_coordinates, radians and metres) from a motion: columns matched by
/// name; a coordinate without a column keeps its default value (dependent ones then follow their
/// couplers when `apply_couplers`). Rotational columns are converted from degrees unless the
/// motion says inDegrees=no (an unset flag counts as degrees, as in old SIMM files).
[[nodiscard]] inline MatXRowMajor<double> storage_to_motion(const model& m, const Storage& s, bool apply_couplers = true) {
  const bool degrees = s.in_degrees().value_or(true);
  std::vector<index_t> column(static_cast<std::size_t>(m.num_coordinates()), -1);
  for (index_t c = 0; c < m.num_coordinates(); ++c)
    if (const auto j = s.column_index(m.coordinates()[static_cast<std::size_t>(c)].name)) column[static_cast<std::size_t>(c)] = *j;
  MatXRowMajor<double> q(s.rows(), m.num_coordinates());
  const VecX<double> defaults = m.default_coordinates();
  VecX<double> row(m.num_coordinates());
  for (index_t r = 0; r < s.rows(); ++r) {
    for (index_t c = 0; c < m.num_coordinates(); ++c) {
      const index_t j = column[static_cast<std::size_t>(c)];
      row[c] = j < 0 ? defaults[c] : s.values()(r, j) / motion_unit_factor(m, c, degrees);
    }
    if (apply_couplers) {
      // Only dependents whose own column is absent are recomputed (a column wins).
      VecX<double> coupled = row;
      m.apply_couplers(coupled);
      for (index_t c = 0; c < m.num_coordinates(); ++c)
        if (column[static_cast<std::size_t>(c)] < 0) row[c] = coupled[c];
    }
    q.row(r) = row.transpose();
  }
  return q;
}

}  // namespace mbk::kinematics
