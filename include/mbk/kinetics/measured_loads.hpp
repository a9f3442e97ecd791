#pragma once
// External loads from a data table (force plates): each force names the body it is applied to,
// the table columns of its force, point and torque, and the bodies they are expressed in
// (OpenSim's ExternalLoads; io/opensim_tools.hpp reads that document). Between samples the
// columns are interpolated as OpenSim's ExternalForce does: by natural cubic splines (GCVSpline of
// degree 3 with error variance 0, i.e. the interpolating natural cubic spline) when the table has
// at least 4 rows, linearly for 2 or 3 rows, constant for 1.
//
// Missing samples (NaN) are not interpolated through: a table with NaN in a used column is
// rejected when the loads are built (fill or trim the data first).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/storage.hpp"
#include "mbk/interp/cubic_spline.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/kinetics/inverse_dynamics.hpp"

namespace mbk::kinetics {

/// One external force of a table, resolved against a model (body indices; 0 = ground).
struct table_force {
  std::string name;
  index_t applied_to_body = 0;
  index_t force_expressed_in = 0;
  index_t point_expressed_in = 0;
  std::string force_identifier, point_identifier, torque_identifier;  ///< empty: absent
};

/// A time series of scalars, interpolated as OpenSim's ExternalForce does (see file comment).
class table_column {
 public:
  table_column(std::span<const double> t, std::vector<double> y) : t_(t.begin(), t.end()), y_(std::move(y)) {
    if (t_.size() >= 4)
      spline_ = cubic_spline<double>(t_, y_, spline_end<double>::natural(), spline_end<double>::natural());
  }
  [[nodiscard]] double operator()(double t) const {
    const std::size_t n = t_.size();
    if (n == 1) return y_[0];
    if (n >= 4) return spline_(t);
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    const std::size_t k = std::min<std::size_t>(it == t_.begin() ? 0 : static_cast<std::size_t>(it - t_.begin()) - 1, n - 2);
    const double w = (t - t_[k]) / (t_[k + 1] - t_[k]);
    return (1 - w) * y_[k] + w * y_[k + 1];
  }

 private:
  std::vector<double> t_, y_;
  cubic_spline<double> spline_;
};

class measured_loads {
 public:
  /// `data` holds the columns the forces name; `source` names it in errors. Throws
  /// mbk::invalid_argument when an identifier does not select exactly 3 columns or a used column
  /// has missing values.
  measured_loads(std::vector<table_force> forces, const Storage& data, const std::string& source = "data")
      : forces_(std::move(forces)) {
    MBK_EXPECTS(data.rows() >= 1, source + " rows", data.rows(), "expected at least one row of load data");
    const auto times = data.times();
    for (std::size_t i = 1; i < times.size(); ++i)
      MBK_EXPECTS(times[i] > times[i - 1], source + " time at row", i, "expected strictly increasing times");
    t0_ = times.front();
    t1_ = times.back();
    for (const auto& f : forces_) {
      channels c;
      c.force = columns(data, f.force_identifier, source, f.name);
      c.point = columns(data, f.point_identifier, source, f.name);
      c.torque = columns(data, f.torque_identifier, source, f.name);
      channels_.push_back(std::move(c));
    }
  }

  [[nodiscard]] const std::vector<table_force>& forces() const noexcept { return forces_; }
  [[nodiscard]] double first_time() const noexcept { return t0_; }
  [[nodiscard]] double last_time() const noexcept { return t1_; }

  /// The loads at time t, in ground, given the body poses of that frame (forward kinematics done
  /// on kin). `out` is resized to forces().size() (no allocation once it has that size).
  template <Scalar T>
  void evaluate(double t, const kinematics::kinematics_workspace<T>& kin, std::vector<external_load<double>>& out) const {
    out.resize(forces_.size());
    for (std::size_t i = 0; i < forces_.size(); ++i) {
      const table_force& f = forces_[i];
      const channels& c = channels_[i];
      external_load<double>& l = out[i];
      l.body = f.applied_to_body;
      const Matrix3d R_force = rotation(kin, f.force_expressed_in);
      l.force = c.force.empty() ? Vector3d::Zero() : Vector3d(R_force * sample(c.force, t));
      l.torque = c.torque.empty() ? Vector3d::Zero() : Vector3d(R_force * sample(c.torque, t));
      if (c.point.empty()) {  // the body origin
        l.point = position(kin, f.applied_to_body, Vector3d::Zero());
      } else {
        l.point = position(kin, f.point_expressed_in, sample(c.point, t));
      }
    }
  }

 private:
  struct channels {
    std::vector<table_column> force, point, torque;  // 0 or 3 each
  };

  static std::vector<table_column> columns(const Storage& data, const std::string& id, const std::string& source,
                                           const std::string& force) {
    std::vector<table_column> out;
    if (id.empty()) return out;
    for (index_t j = 0; j < data.columns(); ++j) {
      const std::string& label = data.column_names()[static_cast<std::size_t>(j)];
      if (label.compare(0, id.size(), id) != 0) continue;
      const auto col = data.column(j);
      std::vector<double> y(static_cast<std::size_t>(col.size()));
      for (index_t r = 0; r < col.size(); ++r) {
        MBK_EXPECTS(std::isfinite(col[r]), source + " column " + label + " row", r,
                    "expected finite load values (fill or trim missing samples first)");
        y[static_cast<std::size_t>(r)] = col[r];
      }
      out.emplace_back(data.times(), std::move(y));
    }
    MBK_EXPECTS(out.size() == 3, source + " columns starting with '" + id + "' (force " + force + ")", out.size(),
                "expected exactly 3");
    return out;
  }

  static Vector3d sample(const std::vector<table_column>& c, double t) { return {c[0](t), c[1](t), c[2](t)}; }

  template <Scalar T>
  static Matrix3d rotation(const kinematics::kinematics_workspace<T>& kin, index_t body) {
    Matrix3d R;
    const auto& Rt = kin.body_pose[static_cast<std::size_t>(body)].R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = value_of(Rt(r, c));
    return R;
  }
  template <Scalar T>
  static Vector3d position(const kinematics::kinematics_workspace<T>& kin, index_t body, const Vector3d& local) {
    const auto& pose = kin.body_pose[static_cast<std::size_t>(body)];
    Vector3d p;
    for (int r = 0; r < 3; ++r) p[r] = value_of(pose.p[r]);
    return rotation(kin, body) * local + p;
  }
  static double value_of(double x) { return x; }
  template <RealScalar T>
  static double value_of(const taylor2<T>& x) {
    return double(x.v);
  }

  std::vector<table_force> forces_;
  std::vector<channels> channels_;
  double t0_ = 0, t1_ = 0;
};

}  // namespace mbk::kinetics
