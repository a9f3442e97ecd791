#pragma once
// Scaling a model to a subject (OpenSim's ScaleTool semantics):
//
//  1. Static trial: the marker positions averaged over the time range (MarkerData::averageFrames;
//     a marker missing on some frames is averaged over the frames where it is present). For a
//     trial in which the subject moves (a video capture has no static trial), the distances
//     are taken per frame and their median used instead (median_distances_over_frames).
//  2. Measurement-based factors: for each measurement, s = mean over its marker pairs of
//     |a - b|_experimental / |a - b|_model, the model distance measured between the model's
//     markers in the default pose (ModelScaler::computeMeasurementScale). The factor goes to
//     the listed bodies on the listed axes. Manual scales set factors directly. Steps apply in
//     the plan's order, a later one overriding an earlier one on the same body.
//  3. Applying factors s_B (per body, per axis of the body frame): every position expressed in
//     body B's frame is multiplied componentwise by s_B: joint frames on B (a joint's parent
//     offset scales with its parent body, its child offset with its child body), markers, mass
//     centres. Joint translation functions that are not a coordinate itself (not f(q) = q, e.g.
//     the knee's spline translations) are multiplied by |a| . s_parent, a the translation axis
//     (SpatialTransform::scale). Inertia follows the scaled mass distribution: with the second
//     moment P = tr(I)/2 1 - I, P' = S P S and I' = tr(P') 1 - P'. With a subject mass, every
//     body mass (and inertia) is multiplied by mass / total model mass (OpenSim's
//     preserve_mass_distribution).
//  4. Marker placement (MarkerPlacer): IK on the averaged static frame with the placer's tasks,
//     then every marker that is not `fixed` and is observed moves to the observation, expressed
//     in its body's frame at the IK pose.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/median.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinematics/inverse_kinematics.hpp"
#include "mbk/kinematics/model.hpp"

namespace mbk::kinematics {

struct marker_pair {
  std::string first, second;
};

/// A body a measurement scales, on the axes marked true (OpenSim's BodyScale "X Y Z").
struct body_axes {
  std::string body;
  std::array<bool, 3> axes{true, true, true};
};

struct scale_measurement {
  std::string name;
  std::vector<marker_pair> pairs;
  std::vector<body_axes> bodies;
};

struct manual_scale {
  std::string body;
  Vector3d factors = Vector3d::Ones();
};

enum class scaling_step { measurements, manual };

struct scaling_plan {
  std::vector<scaling_step> order{scaling_step::measurements};
  std::vector<scale_measurement> measurements;
  std::vector<manual_scale> manual;
};

/// Marker positions (markers x 3, metres) averaged over frames [first, last]; NaN rows for
/// markers never present there.
[[nodiscard]] inline RowsX3<double> average_marker_positions(const MarkerTrajectory& data, index_t first, index_t last) {
  MBK_EXPECTS(first >= 0 && first <= last && last < data.frames(), "frame range", last, "expected 0 <= first <= last < frames");
  const double unit = metres_per_unit(data.units());
  RowsX3<double> sum = RowsX3<double>::Zero(data.markers(), 3);
  VecX<double> count = VecX<double>::Zero(data.markers());
  for (index_t f = first; f <= last; ++f) {
    const auto frame = data.frame(f);
    for (index_t i = 0; i < data.markers(); ++i)
      if (frame.row(i).allFinite()) {
        sum.row(i) += frame.row(i) * unit;
        count[i] += 1;
      }
  }
  for (index_t i = 0; i < data.markers(); ++i)
    sum.row(i) = count[i] > 0 ? Eigen::RowVector3d(sum.row(i) / count[i]) : Eigen::RowVector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return sum;
}

namespace detail {
inline index_t observed_marker(const std::vector<std::string>& names, const std::string& name, const std::string& where) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<index_t>(i);
  throw_invalid_argument(where, name, "expected a marker of the static trial");
}
}  // namespace detail

/// Where a measurement's experimental distances come from: `distance(a, b)` is the subject's
/// distance (metres) between observed markers a and b (indices into the trial's names), NaN
/// when it is not observed.
template <class D>
concept observed_distances = requires(const D& d, index_t a, index_t b) {
  { d.distance(a, b) } -> std::convertible_to<double>;
};

/// Distances in one static pose: the rows of averaged positions (OpenSim's ScaleTool, step 1).
struct static_pose_distances {
  const RowsX3<double>& observed;
  [[nodiscard]] double distance(index_t a, index_t b) const { return (observed.row(a) - observed.row(b)).norm(); }
};

/// Distances in a moving trial: per marker pair, the median over `frames` of that frame's
/// distance (frames where either marker is missing are skipped; NaN when none has both). The
/// pairs of a scaling plan span one segment, so their distances do not change with the pose;
/// averaging the positions first does not work when the subject moves (each marker's
/// component-wise average or median comes from different instants: a walking subject's thigh
/// came out centimetres off).
struct median_distances_over_frames {
  const MarkerTrajectory& trial;
  std::vector<index_t> frames;
  [[nodiscard]] double distance(index_t a, index_t b) const {
    const double unit = metres_per_unit(trial.units());
    std::vector<double> d;
    d.reserve(frames.size());
    for (index_t f : frames) {
      const auto x = trial.frame(f);
      if (x.row(a).allFinite() && x.row(b).allFinite()) d.push_back(unit * (x.row(a) - x.row(b)).norm());
    }
    return median_in_place(d);  // NaN when no frame has both
  }
};

/// The factor of one measurement: mean over its pairs of experimental / model distance, the
/// experimental ones from `observed`. Throws invalid_argument naming a marker absent from the
/// model or the trial, an unobserved pair, or a pair of coincident model markers.
template <observed_distances D>
[[nodiscard]] double measurement_factor(const model& m, const scale_measurement& meas, const std::vector<std::string>& names,
                                        const D& observed) {
  MBK_EXPECTS(!meas.pairs.empty(), "measurement " + meas.name, meas.pairs.size(), "expected at least one marker pair");
  kinematics_workspace<double> ws(m);
  forward_kinematics(m, ws, m.default_coordinates());
  const auto model_point = [&](const std::string& name) {
    const auto k = m.find_marker(name);
    MBK_EXPECTS(k.has_value(), "measurement " + meas.name + " marker", name, "expected a marker of the model");
    const marker& mk = m.markers()[static_cast<std::size_t>(*k)];
    return station_position(ws, mk.body, mk.location);
  };
  double sum = 0;
  for (const auto& p : meas.pairs) {
    const double model_d = (model_point(p.first) - model_point(p.second)).norm();
    MBK_EXPECTS(model_d > 0, "measurement " + meas.name + " pair", p.first + " " + p.second, "expected distinct model markers");
    const std::string where = "measurement " + meas.name + " marker";
    const double d = observed.distance(detail::observed_marker(names, p.first, where), detail::observed_marker(names, p.second, where));
    MBK_EXPECTS(std::isfinite(d), "measurement " + meas.name + " pair", p.first + " " + p.second,
                "expected both markers present in the static trial");
    sum += d / model_d;
  }
  return sum / static_cast<double>(meas.pairs.size());
}

/// `observed` holds the averaged static positions (rows in `names` order).
[[nodiscard]] inline double measurement_factor(const model& m, const scale_measurement& meas, const std::vector<std::string>& names,
                                               const RowsX3<double>& observed) {
  return measurement_factor(m, meas, names, static_pose_distances{observed});
}

/// Per-body factors (one row per model body, ones where nothing applies) of a plan. Bodies the
/// model does not have are skipped, as OpenSim's ScaleTool skips them (a generic setup lists
/// patellae that Gait2354 lacks).
template <observed_distances D>
[[nodiscard]] std::vector<Vector3d> compute_scale_factors(const model& m, const scaling_plan& plan,
                                                          const std::vector<std::string>& names, const D& observed) {
  std::vector<Vector3d> s(static_cast<std::size_t>(m.num_bodies()), Vector3d::Ones());
  for (const scaling_step step : plan.order) {
    if (step == scaling_step::measurements) {
      for (const auto& meas : plan.measurements) {
        const double f = measurement_factor(m, meas, names, observed);
        for (const auto& ba : meas.bodies)
          if (const auto b = m.find_body(ba.body))
            for (int k = 0; k < 3; ++k)
              if (ba.axes[static_cast<std::size_t>(k)]) s[static_cast<std::size_t>(*b)][k] = f;
      }
    } else {
      for (const auto& ms : plan.manual)
        if (const auto b = m.find_body(ms.body)) s[static_cast<std::size_t>(*b)] = ms.factors;
    }
  }
  return s;
}

/// `observed` holds the averaged static positions (rows in `names` order).
[[nodiscard]] inline std::vector<Vector3d> compute_scale_factors(const model& m, const scaling_plan& plan,
                                                                 const std::vector<std::string>& names,
                                                                 const RowsX3<double>& observed) {
  return compute_scale_factors(m, plan, names, static_pose_distances{observed});
}

/// The model scaled by per-body factors (see the header comment). `mass`, when given, is the
/// subject's total mass: body masses keep their proportions and sum to it.
[[nodiscard]] inline model scale_model(const model& m, const std::vector<Vector3d>& factors,
                                       std::optional<double> mass = std::nullopt) {
  MBK_EXPECTS(static_cast<index_t>(factors.size()) == m.num_bodies(), "scale factors", factors.size(), "expected one per body");
  for (const auto& f : factors)
    MBK_EXPECTS(f.allFinite() && (f.array() > 0).all(), "scale factor", f.minCoeff(), "expected positive factors");
  model_definition d = m.definition();
  const auto s = [&](index_t b) -> const Vector3d& { return factors[static_cast<std::size_t>(b)]; };
  for (auto& jt : d.joints) {
    jt.parent_offset.p = jt.parent_offset.p.cwiseProduct(s(jt.parent_body));
    jt.child_offset.p = jt.child_offset.p.cwiseProduct(s(jt.child_body));
    for (auto& a : jt.axes)
      if (a.kind == axis_kind::translation && !a.function.is_identity())
        a.function = a.function.scaled(a.direction.cwiseAbs().dot(s(jt.parent_body)));
  }
  for (auto& mk : d.markers) mk.location = mk.location.cwiseProduct(s(mk.body));
  double total = 0;
  for (const auto& b : d.bodies) total += b.mass;
  MBK_EXPECTS(!mass || (std::isfinite(*mass) && *mass > 0 && total > 0), "mass", mass.value_or(0),
              "expected a positive subject mass and a model with mass");
  const double mass_ratio = mass ? *mass / total : 1.0;
  for (std::size_t b = 0; b < d.bodies.size(); ++b) {
    auto& body = d.bodies[b];
    const Matrix3d S = factors[b].asDiagonal();
    const Matrix3d P = 0.5 * body.inertia.trace() * Matrix3d::Identity() - body.inertia;  // second moment
    const Matrix3d Ps = S * P * S;
    body.inertia = mass_ratio * (Ps.trace() * Matrix3d::Identity() - Ps);
    body.mass *= mass_ratio;
    body.mass_center = body.mass_center.cwiseProduct(factors[b]);
  }
  return model(std::move(d));
}

struct marker_placement {
  model placed;              ///< the model with its markers moved
  VecX<double> coordinates;  ///< the static pose (all coordinates)
  ik_frame_report report;    ///< the static pose's IK report (before the markers moved)
};

/// The model with every unfixed, observed marker moved onto its observation (rows in `names`
/// order) at the full coordinates q: location = (ground_T_body(q))^-1 o.
[[nodiscard]] inline model place_markers_at(const model& m, const VecX<double>& q, const std::vector<std::string>& names,
                                            const RowsX3<double>& observed) {
  MBK_EXPECTS(q.size() == m.num_coordinates() && q.allFinite(), "coordinates", q.size(), "expected every coordinate, finite");
  kinematics_workspace<double> ws(m);
  forward_kinematics(m, ws, q);
  std::vector<marker> markers = m.markers();
  for (auto& mk : markers) {
    if (mk.fixed) continue;
    const auto it = std::find(names.begin(), names.end(), mk.name);
    if (it == names.end()) continue;
    const auto row = observed.row(it - names.begin());
    if (!row.allFinite()) continue;
    mk.location = ws.body_pose[static_cast<std::size_t>(mk.body)].inverse() * Vector3d(row.transpose());
  }
  return m.with_markers(std::move(markers));
}

/// OpenSim's MarkerPlacer on averaged static positions (rows in `names` order): the IK pose of
/// the static frame with `tasks`, then place_markers_at that pose.
[[nodiscard]] inline marker_placement place_markers(const model& m, const ik_task_set& tasks, const std::vector<std::string>& names,
                                                    const RowsX3<double>& observed, const ik_options& options = {}) {
  const ik_solver solver(m, tasks, names);
  ik_workspace w(solver);
  const ik_frame_report report = solve_frame(solver, w, observed, options);
  MBK_EXPECTS(report.status != ik_status::no_markers && report.status != ik_status::failed, "static trial markers",
              report.markers_used, "expected an IK solution of the static pose");
  return {place_markers_at(m, w.q, names, observed), w.q, report};
}

}  // namespace mbk::kinematics
