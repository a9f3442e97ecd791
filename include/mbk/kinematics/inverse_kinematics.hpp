#pragma once
// Inverse kinematics: per frame, the coordinates q that minimise OpenSim's IK objective (the
// Simbody Assembler's goals as OpenSim's InverseKinematicsSolver sets them up)
//
//   F(q) = 1/2 sum_i w_i |x_i(q) - o_i|^2 / sum_i w_i  +  1/2 sum_j w_j (q_j - q*_j)^2
//
// over the marker tasks i whose observation o_i is present in the frame (NaN markers are
// skipped; the marker term is the weighted mean, SimTK::Markers::calcGoal) and the coordinate
// tasks j (SimTK::QValue goals), subject to the clamped coordinates' ranges. Locked coordinates
// stay at their default value, coupled coordinates follow their couplers exactly (they are
// eliminated: the parameters are the free independent coordinates, and the chain rule carries
// the couplers' derivatives into the Jacobian). F is minimised as 1/2 |r|^2 by
// optim::levenberg_marquardt with analytic Jacobians, warm-started from the previous frame.
//
// Stopping rule: OpenSim's optimizer (LBFGS) stops when |grad F| <= accuracy * max(1, |q|); the
// Levenberg-Marquardt gradient test here, max_k |grad F|_k <= accuracy * max(1, |q|) / sqrt(n),
// implies it.
//
// Per frame the report holds what OpenSim's InverseKinematicsTool prints: the total squared
// marker error sum_i |x_i - o_i|^2 (unweighted), the RMS sqrt(total / n) and the largest marker
// error, over the markers used in that frame.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/optim/levenberg_marquardt.hpp"

namespace mbk::kinematics {

/// A model marker to track, by name (OpenSim's IKMarkerTask).
struct ik_marker_task {
  std::string name;
  double weight = 1.0;
};

/// A coordinate to hold near a target (OpenSim's IKCoordinateTask). No target: the
/// coordinate's default value (value_type default_value); otherwise manual_value, in the
/// model's units (radians, metres).
struct ik_coordinate_task {
  std::string name;
  double weight = 0.0;
  std::optional<double> target;
};

struct ik_task_set {
  std::vector<ik_marker_task> markers;
  std::vector<ik_coordinate_task> coordinates;
};

/// Every model marker with weight 1 (the tasks used when no IK setup is given).
[[nodiscard]] inline ik_task_set all_markers_task_set(const model& m) {
  ik_task_set t;
  for (const auto& mk : m.markers()) t.markers.push_back({mk.name, 1.0});
  return t;
}

struct ik_options {
  /// OpenSim's `accuracy` (the IK setup's value, 1e-5 by default): see the stopping rule above.
  double accuracy = 1e-5;
  int max_iterations = 500;
  /// Weight mu of a term 1/2 mu |p - p_start|^2 added while solving (p_start: the previous
  /// frame's solution, or the defaults), in units of F per squared coordinate unit (m^2 / rad^2
  /// with the default normalised marker term). It keeps what the markers cannot determine (the
  /// rotation of an arm whose elbow is straight, a twist with one marker per segment) where it
  /// was instead of letting it drift along a flat valley of F, as damped-least-squares IK does
  /// (Nakamura & Hanafusa 1986). Where the markers determine q it moves the solution by about
  /// mu / H (H the curvature of F, ~0.1 m^2 per rad^2): 1e-6 shifts joint angles by < 1e-5 deg.
  /// 0 solves F alone. The reported cost is always F without this term.
  double stillness = 1e-6;
  /// On the first frame (from the default pose), solve for the coordinates of the joints of
  /// ground first (the pelvis), then for all: see solve_frame.
  bool align_root_first = true;
  /// Robust IK: after the solve, `robust_iterations` re-solves with each marker's weight times the
  /// Cauchy weight 1 / (1 + (e / robust_scale)^2) of its distance e (m) at the previous solution
  /// (iteratively reweighted least squares). 0: OpenSim's plain weighted least squares.
  double robust_scale = 0.0;
  int robust_iterations = 2;
};

enum class ik_status {
  ok,             ///< converged (or no further decrease at working precision)
  no_markers,     ///< no tracked marker is present in the frame: q is NaN
  not_converged,  ///< the iteration limit was reached (q is the best point found)
  failed,         ///< the solver could not evaluate the objective (q is NaN)
};

struct ik_frame_report {
  ik_status status = ik_status::ok;
  double total_squared_error = std::numeric_limits<double>::quiet_NaN();  ///< sum |x_i - o_i|^2, m^2
  double rms_error = std::numeric_limits<double>::quiet_NaN();            ///< m
  double max_error = std::numeric_limits<double>::quiet_NaN();            ///< m
  index_t worst_marker = -1;   ///< model marker index of max_error
  index_t markers_used = 0;    ///< tracked markers present in the frame
  double cost = std::numeric_limits<double>::quiet_NaN();  ///< F at the solution
  optim::lm_summary solver;
  [[nodiscard]] bool ok() const noexcept { return status == ik_status::ok; }
};

/// The immutable part of an IK problem: the model, the tasks resolved against it and against
/// the names of the observed markers, the free parameters and their bounds.
class ik_solver {
 public:
  struct marker_term {
    index_t marker;       ///< model marker
    index_t observation;  ///< row in the observations of a frame
    double weight;
  };
  struct coordinate_term {
    index_t coordinate;
    double weight;
    double target;
  };

  /// A marker task is used when its name is a model marker and an observed marker and its
  /// weight is > 0 (OpenSim ignores the others, as it ignores observed markers without a task).
  /// Coordinate tasks on locked coordinates are dropped (OpenSim's AssemblySolver does so).
  /// Throws invalid_argument for a coordinate task naming no coordinate or a negative weight.
  ik_solver(const model& m, const ik_task_set& tasks, const std::vector<std::string>& observed_markers) : model_(&m) {
    for (const auto& t : tasks.markers) {
      MBK_EXPECTS(std::isfinite(t.weight) && t.weight >= 0, "marker task " + t.name + " weight", t.weight,
                  "expected a finite weight >= 0");
      const auto mk = m.find_marker(t.name);
      if (!mk || !(t.weight > 0)) continue;
      for (std::size_t o = 0; o < observed_markers.size(); ++o)
        if (observed_markers[o] == t.name) {
          markers_.push_back({*mk, static_cast<index_t>(o), t.weight});
          break;
        }
    }
    observations_ = static_cast<index_t>(observed_markers.size());
    for (const auto& t : tasks.coordinates) {
      const auto c = m.find_coordinate(t.name);
      MBK_EXPECTS(c.has_value(), "coordinate task", t.name, "expected a coordinate of the model");
      MBK_EXPECTS(std::isfinite(t.weight) && t.weight >= 0, "coordinate task " + t.name + " weight", t.weight,
                  "expected a finite weight >= 0");
      const auto& coord = m.coordinates()[static_cast<std::size_t>(*c)];
      if (coord.locked || !(t.weight > 0)) continue;
      coordinates_.push_back({*c, t.weight, t.target.value_or(coord.default_value)});
    }
    // Free parameters: unlocked coordinates that no coupler sets.
    const index_t nq = m.num_coordinates();
    parameter_of_.assign(static_cast<std::size_t>(nq), -1);
    base_q_ = m.default_coordinates();
    for (index_t c = 0; c < nq; ++c) {
      const auto& coord = m.coordinates()[static_cast<std::size_t>(c)];
      if (coord.locked || m.coupler_of(c) >= 0) continue;
      parameter_of_[static_cast<std::size_t>(c)] = static_cast<index_t>(free_.size());
      free_.push_back(c);
    }
    // Periodic parameters: unclamped coordinates that only turn rotation axes through functions
    // of slope +-1, drive no coupler and have no coordinate task: q and q + 2 pi give the same
    // pose and the same F.
    for (index_t k = 0; k < num_parameters(); ++k) {
      const index_t c = free_[static_cast<std::size_t>(k)];
      bool periodic = !m.coordinates()[static_cast<std::size_t>(c)].clamped;
      for (const auto& jt : m.joints())
        for (const auto& a : jt.axes)
          if (a.coordinate == c)
            periodic = periodic && a.kind == axis_kind::rotation && a.function.type() == coordinate_function::kind::linear &&
                       std::abs(a.function.scale() * a.function.coefficients()[0]) == 1.0;
      for (const auto& cp : m.couplers()) periodic = periodic && cp.independent != c;
      for (const auto& t : coordinates_) periodic = periodic && t.coordinate != c;
      if (periodic) periodic_.push_back(k);
    }
    bounds_.lower.resize(num_parameters());
    bounds_.upper.resize(num_parameters());
    for (index_t k = 0; k < num_parameters(); ++k) {
      const auto& coord = m.coordinates()[static_cast<std::size_t>(free_[static_cast<std::size_t>(k)])];
      bounds_.lower[k] = coord.clamped ? coord.range_min : -std::numeric_limits<double>::infinity();
      bounds_.upper[k] = coord.clamped ? coord.range_max : std::numeric_limits<double>::infinity();
    }
  }

  [[nodiscard]] const kinematics::model& model() const noexcept { return *model_; }
  [[nodiscard]] index_t num_parameters() const noexcept { return static_cast<index_t>(free_.size()); }
  [[nodiscard]] index_t num_residuals() const noexcept {
    return 3 * static_cast<index_t>(markers_.size()) + static_cast<index_t>(coordinates_.size());
  }
  /// Number of observed markers a frame must provide (rows of solve_frame's observations).
  [[nodiscard]] index_t num_observations() const noexcept { return observations_; }
  [[nodiscard]] const std::vector<marker_term>& marker_terms() const noexcept { return markers_; }
  [[nodiscard]] const std::vector<coordinate_term>& coordinate_terms() const noexcept { return coordinates_; }
  /// The coordinate of each parameter.
  [[nodiscard]] const std::vector<index_t>& free_coordinates() const noexcept { return free_; }
  /// The parameter of coordinate c, -1 for locked and dependent coordinates.
  [[nodiscard]] index_t parameter_of(index_t c) const { return parameter_of_[static_cast<std::size_t>(c)]; }
  [[nodiscard]] const optim::box_bounds& bounds() const noexcept { return bounds_; }
  /// Parameters whose value is defined modulo a full turn (see the constructor).
  [[nodiscard]] const std::vector<index_t>& periodic_parameters() const noexcept { return periodic_; }

  /// A copy whose coordinate task on coordinate `c` aims at `target` instead: a target that
  /// changes from frame to frame (a coordinate measured by other means, such as the pipeline's
  /// pelvis tilt from silhouettes) without rebuilding the tasks. An mbk::invalid_argument when no
  /// task acts on c.
  [[nodiscard]] ik_solver with_coordinate_target(index_t c, double target) const {
    MBK_EXPECTS(std::isfinite(target), "coordinate task target", target, "expected a finite value");
    ik_solver out = *this;
    for (auto& t : out.coordinates_)
      if (t.coordinate == c) {
        t.target = target;
        return out;
      }
    throw_invalid_argument("coordinate task", c, "expected a coordinate with a task (weight > 0, not locked)");
  }

  /// Full coordinates from the parameters: locked ones at their default, free ones from p,
  /// dependent ones from their couplers.
  void coordinates_from_parameters(const VecX<double>& p, VecX<double>& q) const {
    q = base_q_;
    for (std::size_t k = 0; k < free_.size(); ++k) q[free_[k]] = p[static_cast<index_t>(k)];
    model_->apply_couplers(q);
  }

  /// The parameters of full coordinates q (projected into the bounds).
  [[nodiscard]] VecX<double> parameters_from_coordinates(const VecX<double>& q) const {
    VecX<double> p(num_parameters());
    for (std::size_t k = 0; k < free_.size(); ++k) p[static_cast<index_t>(k)] = q[free_[k]];
    return p.cwiseMax(bounds_.lower).cwiseMin(bounds_.upper);
  }

 private:
  const kinematics::model* model_;
  std::vector<marker_term> markers_;
  std::vector<coordinate_term> coordinates_;
  index_t observations_ = 0;
  std::vector<index_t> free_;
  std::vector<index_t> periodic_;
  std::vector<index_t> parameter_of_;
  VecX<double> base_q_;
  optim::box_bounds bounds_;
};

/// The mutable part (Pinocchio's Data): buffers of one solve, reused frame after frame. `p`
/// carries the warm start: the solution of the previous frame (initially the defaults).
struct ik_workspace {
  explicit ik_workspace(const ik_solver& s)
      : kin(s.model()),
        p(s.parameters_from_coordinates(s.model().default_coordinates())),
        q(s.model().default_coordinates()),
        observations(s.num_observations(), 3),
        driver(static_cast<std::size_t>(s.model().num_coordinates()), -1),
        chain(static_cast<std::size_t>(s.model().num_coordinates()), 0.0),
        scale(s.marker_terms().size(), 0.0) {}

  kinematics_workspace<double> kin;
  optim::lm_workspace lm;
  VecX<double> p;             ///< parameters (free coordinates)
  VecX<double> q;             ///< full coordinates of the last solve
  RowsX3<double> observations;  ///< the frame being solved (m), NaN rows missing
  // Per evaluation: d q_c / d p_driver[c] = chain[c] (driver -1: q_c does not depend on p).
  std::vector<index_t> driver;
  std::vector<double> chain;
  std::vector<double> scale;  ///< sqrt(w_i / sum w) per marker term, 0 when missing
  VecX<double> residual;      ///< r at the solution
  VecX<double> start;         ///< p at the start of the solve (the stillness term's centre)
  bool solved_once = false;   ///< false until the first frame is solved (then warm starts)
  /// Per-frame factors of the marker tasks' weights, one per observed marker (empty: all 1): how
  /// much this frame's observation of the marker is trusted (e.g. the detection confidence of
  /// the views it was triangulated from), so that a keypoint the cameras barely saw gives way to
  /// the kinematic chain through its well-seen neighbours.
  VecX<double> observation_weights;
};

namespace detail {

/// The LeastSquaresProblem the solver hands to levenberg_marquardt: r = (sqrt(w_i/W)(x_i - o_i),
/// sqrt(w_j)(q_j - q*_j)), so that 1/2 |r|^2 = F.
struct ik_least_squares {
  const ik_solver& s;
  ik_workspace& w;
  double stillness = 0.0;  ///< mu of the 1/2 mu |p - w.start|^2 rows (0: none)

  [[nodiscard]] index_t parameters() const { return s.num_parameters(); }
  [[nodiscard]] index_t residuals() const { return s.num_residuals() + (stillness > 0 ? s.num_parameters() : 0); }

  bool evaluate(const VecX<double>& p, VecX<double>& r, MatX<double>* J) const {
    const model& m = s.model();
    s.coordinates_from_parameters(p, w.q);
    // Chain factors d q_c / d p: 1 for a free coordinate, f'(q_ind) * chain(ind) through a coupler.
    for (index_t c = 0; c < m.num_coordinates(); ++c) {
      const index_t k = s.parameter_of(c);
      w.driver[static_cast<std::size_t>(c)] = k;
      w.chain[static_cast<std::size_t>(c)] = k >= 0 ? 1.0 : 0.0;
    }
    for (const index_t k : m.coupler_order()) {
      const auto& cp = m.couplers()[static_cast<std::size_t>(k)];
      const auto dep = static_cast<std::size_t>(cp.dependent), ind = static_cast<std::size_t>(cp.independent);
      w.driver[dep] = w.driver[ind];
      w.chain[dep] = w.chain[ind] * cp.function.evaluate(w.q[cp.independent]).slope;
    }
    forward_kinematics(m, w.kin, w.q);
    r.setZero(residuals());
    if (J) J->setZero(residuals(), s.num_parameters());
    const auto& terms = s.marker_terms();
    for (std::size_t i = 0; i < terms.size(); ++i) {
      const double si = w.scale[i];
      if (si == 0.0) continue;
      const marker& mk = m.markers()[static_cast<std::size_t>(terms[i].marker)];
      const Vec3<double> x = station_position(w.kin, mk.body, mk.location);
      const index_t row = 3 * static_cast<index_t>(i);
      r.segment<3>(row) = si * (x - w.observations.row(terms[i].observation).transpose());
      if (J)
        for_each_station_jacobian_term(m, w.kin, mk.body, x, [&](index_t c, const Vec3<double>& col) {
          const index_t k = w.driver[static_cast<std::size_t>(c)];
          if (k >= 0) J->block<3, 1>(row, k) += (si * w.chain[static_cast<std::size_t>(c)]) * col;
        });
    }
    const index_t first = 3 * static_cast<index_t>(terms.size());
    const auto& cterms = s.coordinate_terms();
    for (std::size_t j = 0; j < cterms.size(); ++j) {
      const double sw = std::sqrt(cterms[j].weight);
      const index_t c = cterms[j].coordinate, row = first + static_cast<index_t>(j);
      r[row] = sw * (w.q[c] - cterms[j].target);
      const index_t k = w.driver[static_cast<std::size_t>(c)];
      if (J && k >= 0) (*J)(row, k) = sw * w.chain[static_cast<std::size_t>(c)];
    }
    if (stillness > 0) {
      const index_t prior = s.num_residuals(), n = s.num_parameters();
      const double sm = std::sqrt(stillness);
      r.segment(prior, n) = sm * (p - w.start);
      if (J) J->block(prior, 0, n, n).diagonal().setConstant(sm);
    }
    return true;
  }
};

/// Copies a frame's observations into w and sets the marker scales sqrt(w_i / sum w) of the
/// present markers (0 for missing ones). Returns the number of present tracked markers.
inline index_t load_observations(const ik_solver& s, ik_workspace& w, const Eigen::Ref<const RowsX3<double>>& observations) {
  MBK_EXPECTS(observations.rows() == s.num_observations(), "observations rows", observations.rows(),
              "expected one row per observed marker");
  MBK_EXPECTS(w.observation_weights.size() == 0 || w.observation_weights.size() == s.num_observations(),
              "observation_weights size", w.observation_weights.size(), "expected 0 or one per observed marker");
  MBK_EXPECTS(w.observation_weights.size() == 0 || (w.observation_weights.array() >= 0).all(), "observation_weights",
              w.observation_weights.minCoeff(), "expected factors >= 0");
  w.observations = observations;
  const auto& terms = s.marker_terms();
  double weight_sum = 0.0;
  index_t present = 0;
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const bool ok = w.observations.row(terms[i].observation).allFinite();
    const double factor = w.observation_weights.size() ? w.observation_weights[terms[i].observation] : 1.0;
    w.scale[i] = ok ? terms[i].weight * factor : 0.0;
    weight_sum += w.scale[i];
    present += ok ? 1 : 0;
  }
  for (auto& si : w.scale) si = present > 0 ? std::sqrt(si / weight_sum) : 0.0;
  return present;
}

}  // namespace detail

/// The objective F at full coordinates q (free coordinates taken from q and projected into
/// their bounds, locked and dependent ones set as the solver sets them) for one frame's
/// observations: what solve_frame minimises, to compare solutions. NaN when no tracked marker
/// is present.
[[nodiscard]] inline double ik_objective(const ik_solver& s, ik_workspace& w, const Eigen::Ref<const RowsX3<double>>& observations,
                                         const VecX<double>& q) {
  if (detail::load_observations(s, w, observations) == 0) return std::numeric_limits<double>::quiet_NaN();
  const detail::ik_least_squares problem{s, w};
  problem.evaluate(s.parameters_from_coordinates(q), w.residual, nullptr);
  return 0.5 * w.residual.squaredNorm();
}

namespace detail {
/// True when parameter k belongs to a joint of ground (the root of the tree).
inline bool is_root_parameter(const ik_solver& s, index_t k) {
  const model& m = s.model();
  const index_t c = s.free_coordinates()[static_cast<std::size_t>(k)];
  const index_t j = m.coordinate_joint(c);
  return j >= 0 && m.tree(j).parent == 0;
}
}  // namespace detail

/// The default minimiser of solve_frame: optim::levenberg_marquardt on Eigen. A minimiser is
/// called as minimise(problem, p, w, lm_options, bounds) -> optim::lm_summary, minimises
/// 1/2 |r(p)|^2 of the problem from p within the bounds (a parameter with lower == upper is
/// held), stops at lm_options' gradient tolerance and leaves the result in p (ceres/
/// inverse_kinematics.hpp has the Ceres one).
struct eigen_lm_minimiser {
  optim::lm_summary operator()(const detail::ik_least_squares& problem, VecX<double>& p, ik_workspace& w,
                               const optim::lm_options& lm, const optim::box_bounds& bounds) const {
    return optim::levenberg_marquardt(problem, p, w.lm, lm, &bounds);
  }
};

namespace detail {
/// Model marker position minus its observation for marker term t, at the pose in w.kin (m).
inline Vec3<double> marker_error(const ik_solver& s, const ik_workspace& w, const ik_solver::marker_term& t) {
  const marker& mk = s.model().markers()[static_cast<std::size_t>(t.marker)];
  return station_position(w.kin, mk.body, mk.location) - w.observations.row(t.observation).transpose();
}

/// One plain (non-robust) solve of solve_frame.
template <class Minimiser>
ik_frame_report solve_frame_once(const ik_solver& s, ik_workspace& w, const Eigen::Ref<const RowsX3<double>>& observations,
                                 const ik_options& options, const Minimiser& minimise) {
  MBK_EXPECTS(std::isfinite(options.accuracy) && options.accuracy > 0, "accuracy", options.accuracy, "expected > 0");
  ik_frame_report rep;
  rep.markers_used = detail::load_observations(s, w, observations);
  if (rep.markers_used == 0) {
    rep.status = ik_status::no_markers;
    w.q.setConstant(std::numeric_limits<double>::quiet_NaN());
    return rep;
  }
  if (!w.p.allFinite()) w.p = s.parameters_from_coordinates(s.model().default_coordinates());  // after a failed frame

  const index_t n = s.num_parameters();
  if (n > 0) {
    optim::lm_options lm;
    lm.max_iterations = options.max_iterations;
    lm.gradient_tolerance = options.accuracy * std::max(1.0, w.p.norm()) / std::sqrt(static_cast<double>(n));
    MBK_EXPECTS(std::isfinite(options.stillness) && options.stillness >= 0, "stillness", options.stillness, "expected >= 0");
    w.start = w.p;
    const detail::ik_least_squares problem{s, w, options.stillness};
    if (!w.solved_once && options.align_root_first) {
      // From the default pose, place the root (pelvis) first with every other coordinate held at
      // its start value (lower = upper bounds), then solve everything from there: the limbs
      // then start from a pose whose gross orientation is right.
      optim::box_bounds root = s.bounds();
      for (index_t k = 0; k < n; ++k)
        if (!detail::is_root_parameter(s, k)) root.lower[k] = root.upper[k] = w.p[k];
      (void)minimise(problem, w.p, w, lm, root);
    }
    rep.solver = minimise(problem, w.p, w, lm, s.bounds());
    if (!w.solved_once) {
      // A solve from the default pose may end a full turn away from the default of a periodic
      // angle: bring it to the equivalent value nearest the default (same pose, same F). Later
      // frames follow continuously from there.
      const VecX<double> defaults = s.parameters_from_coordinates(s.model().default_coordinates());
      for (const index_t k : s.periodic_parameters())
        w.p[k] -= 2.0 * std::numbers::pi * std::round((w.p[k] - defaults[k]) / (2.0 * std::numbers::pi));
    }
    w.solved_once = true;
    switch (rep.solver.status) {
      case optim::lm_status::ok:
      case optim::lm_status::stalled: rep.status = ik_status::ok; break;
      case optim::lm_status::max_iterations: rep.status = ik_status::not_converged; break;
      default: rep.status = ik_status::failed; break;
    }
    if (rep.status == ik_status::failed) {
      w.p.setConstant(std::numeric_limits<double>::quiet_NaN());
      w.q.setConstant(std::numeric_limits<double>::quiet_NaN());
      return rep;
    }
  }
  // Final configuration, cost and OpenSim's error report (unweighted marker errors).
  const detail::ik_least_squares problem{s, w};
  problem.evaluate(w.p, w.residual, nullptr);
  rep.cost = 0.5 * w.residual.squaredNorm();
  rep.total_squared_error = 0.0;
  rep.max_error = 0.0;
  const auto& terms = s.marker_terms();
  for (std::size_t i = 0; i < terms.size(); ++i) {
    if (w.scale[i] == 0.0) continue;
    const double e2 = marker_error(s, w, terms[i]).squaredNorm();
    rep.total_squared_error += e2;
    if (std::sqrt(e2) >= rep.max_error) {
      rep.max_error = std::sqrt(e2);
      rep.worst_marker = terms[i].marker;
    }
  }
  rep.rms_error = std::sqrt(rep.total_squared_error / static_cast<double>(rep.markers_used));
  return rep;
}
}  // namespace detail

/// Solves one frame. `observations` has one row per observed marker (ik_solver's
/// observed_markers order), in metres, NaN rows missing. Starts from w.p (the previous
/// solution) and leaves the solution in w.p and w.q.
/// With options.robust_scale > 0, re-solved robust_iterations times with Cauchy-reweighted markers
/// (see ik_options); w.observation_weights is left as it was.
template <class Minimiser = eigen_lm_minimiser>
ik_frame_report solve_frame(const ik_solver& s, ik_workspace& w, const Eigen::Ref<const RowsX3<double>>& observations,
                            const ik_options& options = {}, const Minimiser& minimise = {}) {
  MBK_EXPECTS(std::isfinite(options.robust_scale) && options.robust_scale >= 0 && options.robust_iterations >= 0,
              "robust_scale", options.robust_scale, "expected robust_scale >= 0 and robust_iterations >= 0");
  ik_frame_report rep = detail::solve_frame_once(s, w, observations, options, minimise);
  if (!(options.robust_scale > 0) || options.robust_iterations == 0 || rep.status == ik_status::no_markers ||
      rep.status == ik_status::failed)
    return rep;
  // Iteratively reweighted: each marker's factor is its own times the Cauchy weight
  // 1 / (1 + (e / c)^2) of its distance e at the previous solution (c = robust_scale), so that a
  // marker far off the others' fit (a mis-triangulated keypoint) stops pulling the pose.
  const VecX<double> own = w.observation_weights;
  const VecX<double> base = own.size() ? own : VecX<double>::Ones(s.num_observations());
  VecX<double> factors = base;
  for (int it = 0; it < options.robust_iterations; ++it) {
    for (const auto& t : s.marker_terms()) {
      if (!w.observations.row(t.observation).allFinite()) continue;
      const double e = detail::marker_error(s, w, t).norm() / options.robust_scale;
      factors[t.observation] = base[t.observation] / (1.0 + e * e);
    }
    w.observation_weights = factors;
    rep = detail::solve_frame_once(s, w, observations, options, minimise);
    if (rep.status == ik_status::failed) break;
  }
  w.observation_weights = own;
  return rep;
}

/// Which coordinates one frame's observations determine: coordinate c is observed when a tracked
/// marker (a task of weight > 0 whose observation is present) sits on a body the coordinate's
/// joint moves (the joint's tree child or a body below it). The others keep whatever the solve
/// left them (the warm start), which a report should show as missing, not as a measurement (the
/// right leg's angles on a frame where its knee, ankle and foot keypoints are all missing).
/// Coordinates on no joint (none in a valid model) count as observed.
[[nodiscard]] inline std::vector<bool> observed_coordinates(const ik_solver& s, const Eigen::Ref<const RowsX3<double>>& observations) {
  const model& m = s.model();
  MBK_EXPECTS(observations.rows() == s.num_observations(), "observations rows", observations.rows(),
              "expected one row per observed marker");
  std::vector<bool> below(static_cast<std::size_t>(m.num_bodies()), false);  // a tracked marker on it or under it
  for (const auto& t : s.marker_terms()) {
    if (!(t.weight > 0) || !observations.row(t.observation).allFinite()) continue;
    for (index_t b = m.markers()[static_cast<std::size_t>(t.marker)].body; b > 0 && !below[static_cast<std::size_t>(b)];) {
      below[static_cast<std::size_t>(b)] = true;
      b = m.tree(m.parent_joint(b)).parent;
    }
  }
  std::vector<bool> out(static_cast<std::size_t>(m.num_coordinates()), true);
  for (index_t c = 0; c < m.num_coordinates(); ++c)
    if (const index_t j = m.coordinate_joint(c); j >= 0) out[static_cast<std::size_t>(c)] = below[static_cast<std::size_t>(m.tree(j).child)];
  return out;
}

/// The coordinates of a whole trial: one row per solved frame, every coordinate of the model in
/// its order, radians and metres (NaN rows for frames that could not be solved).
struct ik_trajectory {
  std::vector<double> times;
  MatXRowMajor<double> coordinates;
  std::vector<ik_frame_report> reports;
};

/// Length factor from a trajectory's units to metres (m, cm, mm).
[[nodiscard]] inline double metres_per_unit(const std::string& units) {
  if (units == "m") return 1.0;
  if (units == "mm") return 1e-3;
  if (units == "cm") return 1e-2;
  throw_invalid_argument("units", units, "expected m, cm or mm");
}

/// The frames [first, last] of `data` nearest to the times of `range` (OpenSim's
/// InverseKinematicsTool: the range is clipped to the data, then each end goes to its nearest
/// frame); all frames when no range is given.
[[nodiscard]] inline std::pair<index_t, index_t> frames_in_time_range(const MarkerTrajectory& data,
                                                                     const std::optional<std::pair<double, double>>& range) {
  MBK_EXPECTS(data.frames() > 0, "trajectory frames", data.frames(), "expected at least one frame");
  if (!range) return {0, data.frames() - 1};
  const auto times = data.times();
  const auto nearest = [&](double t) {
    index_t best = 0;
    for (index_t f = 1; f < data.frames(); ++f)
      if (std::abs(times[static_cast<std::size_t>(f)] - t) < std::abs(times[static_cast<std::size_t>(best)] - t)) best = f;
    return best;
  };
  const index_t first = nearest(range->first), last = nearest(range->second);
  MBK_EXPECTS(first <= last, "time range", range->first, "expected start <= end");
  return {first, last};
}

/// Solves frames [first, last] of `data` in order, each warm-started from the previous one
/// (OpenSim's InverseKinematicsTool loop). `progress` (optional) is called after each frame with
/// the number of frames done; `minimise` as in solve_frame.
/// `weights` (optional, frames x markers of `data`): per-frame factors of the marker tasks'
/// weights (ik_workspace::observation_weights), row f for frame f.
template <class Minimiser = eigen_lm_minimiser>
ik_trajectory solve_trajectory(const ik_solver& s, const MarkerTrajectory& data, index_t first, index_t last,
                               const ik_options& options = {}, const std::function<void(index_t)>& progress = {},
                               const Minimiser& minimise = {}, const MatXRowMajor<double>* weights = nullptr) {
  MBK_EXPECTS(data.markers() == s.num_observations(), "trajectory markers", data.markers(),
              "expected the markers the solver was made for");
  MBK_EXPECTS(first >= 0 && first <= last && last < data.frames(), "frame range", last, "expected 0 <= first <= last < frames");
  const double unit = metres_per_unit(data.units());
  ik_workspace w(s);
  ik_trajectory out;
  const index_t frames = last - first + 1;
  out.coordinates.resize(frames, s.model().num_coordinates());
  RowsX3<double> obs(data.markers(), 3);
  if (weights) {
    MBK_EXPECTS(weights->rows() == data.frames() && weights->cols() == data.markers(), "IK weights rows", weights->rows(),
                "expected frames x markers of the trajectory");
  }
  for (index_t f = first; f <= last; ++f) {
    obs = data.frame(f) * unit;
    if (weights) w.observation_weights = weights->row(f).transpose();
    out.reports.push_back(solve_frame(s, w, obs, options, minimise));
    out.times.push_back(data.times()[static_cast<std::size_t>(f)]);
    out.coordinates.row(f - first) = w.q.transpose();
    if (progress) progress(f - first + 1);
  }
  return out;
}

}  // namespace mbk::kinematics
