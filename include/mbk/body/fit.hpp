#pragma once
// Fitting a body model to 3D keypoints: one shape beta shared by all frames, a pose theta and a
// translation t per frame, minimising
//
//   sum_f sum_i rho(w_i c_fi |x_i(beta, theta_f, t_f) - y_fi|^2)
//     + lambda_beta |beta|^2 + lambda_theta sum_f sum_{k>=1} |theta_fk|^2
//
// with x_i the model point keypoint i observes (a posed joint or landmark vertex,
// body/keypoint_map.hpp), y_fi the observation (NaN = missing), c_fi its confidence, and rho a
// robust loss of the squared distance s (Huber or Geman-McClure with scale sigma, or none).
// Box bounds on theta (joint limits, per axis-angle component) are honoured by the LM's
// projection (optim/levenberg_marquardt.hpp).
//
// The robust loss enters the least-squares solver exactly: each keypoint's residual
// e = sqrt(w c) (x - y) becomes r = g(s) e with g = sqrt(rho(s) / s), so |r|^2 = rho(s), and its
// Jacobian is dr = g (I + q e e^T) de with q = (s rho'(s) - rho(s)) / (s rho(s)) (the
// derivative of g(s) e; g -> 1, q -> 0 as s -> 0).
//
// Strategy (the problem is block-arrow shaped: beta couples every frame): stage 1 fits beta
// jointly with the poses of up to `shape_frames` frames spread over the sequence (the frames
// with the most observed keypoints in each stretch); stage 2 fits each frame's pose and
// translation with beta fixed, warm-started from the previous frame. Every frame starts from a
// rigid (Kabsch) alignment of the neutral body's keypoint points when it has no neighbour.
// Keypoints fix the skeleton's lengths but not the body's girth: directions that move no
// observed point are held at 0 by the shape prior.
//
// Shape-bias correction (optional, `shape_bias_draws`): with noisy keypoints the least-squares
// shape is biased, not only noisy. Each frame's pose absorbs the noise across a segment but not
// along it, so the fitted segments come out longer, by an amount second order in the noise that
// more frames do not remove (the incidental-parameter problem of Neyman and Scott, 1948): the
// procedural body's stature is +0.5 .. +1.1 cm long at 1 cm noise per coordinate and +1.7 ..
// +3.9 cm at 2 cm. The correction is a parametric bootstrap (Efron and Tibshirani, An
// Introduction to the Bootstrap, 1993, ch. 10): simulate the stage-1 observations from the
// stage-1 estimate with the data's noise, refit, and subtract the mean shift of beta from beta
// (detail::estimate_shape_bias). It needs no noise level from the caller (the data's residuals
// give it) and works with any data term that can simulate itself (point_term, pixel_term). It is
// off by default because it takes every residual for random noise: where the residuals are
// model mismatch (a detector's keypoints that sit elsewhere than the body's landmarks) it
// over-corrects; on Pose2Sim's static trial (a 1.72 m participant) it moves the stature from
// 1.676 m to 1.601 m.
//
// The data term is a parameter (detail::fit_with_term): point_term here (3D keypoints) and
// pixel_term in body/fit_2d.hpp (2D keypoints through calibrated cameras) share the problem,
// the priors, the LM loop and the two stages.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "mbk/body/body_model.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/jacobians.hpp"
#include "mbk/body/keypoint_map.hpp"
#include "mbk/camera/rodrigues.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/optim/levenberg_marquardt.hpp"

namespace mbk::body {

enum class robust_loss { none, huber, geman_mcclure };

/// rho(s) and rho'(s) of the squared distance s for scale sigma (rho(s) ~ s near 0).
struct loss_value {
  double rho, derivative;
};
[[nodiscard]] inline loss_value evaluate_loss(robust_loss loss, double s, double sigma) noexcept {
  const double c2 = sigma * sigma;
  switch (loss) {
    case robust_loss::huber:
      if (s <= c2) return {s, 1.0};
      return {2 * sigma * std::sqrt(s) - c2, sigma / std::sqrt(s)};
    case robust_loss::geman_mcclure:
      return {c2 * s / (c2 + s), c2 * c2 / ((c2 + s) * (c2 + s))};
    case robust_loss::none: break;
  }
  return {s, 1.0};
}

struct fit_options {
  robust_loss loss = robust_loss::huber;
  double loss_scale = 0.05;       ///< sigma, metres
  double shape_prior = 1e-4;      ///< lambda_beta (m^2 per unit beta^2)
  double pose_prior = 1e-5;       ///< lambda_theta (m^2 per rad^2), joints 1..
  bool fit_shape = true;          ///< false: beta stays `initial_beta`
  int shape_frames = 8;           ///< frames of stage 1
  VecX<double> initial_beta;      ///< empty: zeros
  VecX<double> theta_lower, theta_upper;  ///< joint limits per theta component (3K), or empty
  /// Bootstrap draws of the shape-bias correction (0 = off; see the file comment), rounded up
  /// to antithetic pairs: each costs one more stage-1 fit. The draws' noise comes from a
  /// generator seeded with shape_bias_seed, so a fit stays deterministic.
  int shape_bias_draws = 0;
  std::uint64_t shape_bias_seed = 1;
  /// Keypoint fits stop on the relative cost decrease: with unobserved directions (held only by
  /// the priors) the gradient and step tests are met late.
  optim::lm_options lm{.max_iterations = 200, .gradient_tolerance = 1e-12, .step_tolerance = 1e-10,
                       .cost_tolerance = 1e-10};
};

enum class fit_status {
  ok,                  ///< every frame was fitted and its LM converged (status ok or stalled)
  not_converged,       ///< every frame was fitted, some stopped at the iteration limit (best point kept)
  some_frames_failed,  ///< some frames had too few keypoints or no finite fit (their values NaN)
  no_data,             ///< no frame has enough keypoints
};

struct fit_result {
  fit_status status = fit_status::no_data;
  VecX<double> beta;
  MatXRowMajor<double> thetas;       ///< frames x 3K (NaN rows for failed frames)
  RowsX3<double> translations;       ///< frames x 3
  MatXRowMajor<double> residuals;    ///< frames x keypoints: |x - y| in metres, NaN when unobserved
  std::vector<optim::lm_status> frame_status;
  std::vector<bool> frame_fitted;
  optim::lm_summary shape_summary;   ///< stage 1
  /// The shape-bias correction: the bias estimated and subtracted from beta (empty when off or
  /// when no draw could be fitted), the observation noise it was estimated at (per coordinate,
  /// in the term's unit; NaN when off) and the draws fitted.
  VecX<double> shape_bias;
  double noise_sigma = std::numeric_limits<double>::quiet_NaN();
  int shape_bias_draws = 0;
  [[nodiscard]] bool ok() const noexcept { return status == fit_status::ok; }
};

namespace detail {

/// The robust loss on a weighted residual block e (e.g. sqrt(w c) (x - y)) with s = |e|^2:
/// the residual is r = g e with g = sqrt(rho(s) / s), so |r|^2 = rho(s), and dr/de =
/// g (I + q e e^T) with q = (s rho'(s) - rho(s)) / (s rho(s)) (see the file comment). Shared by
/// every data term.
struct robust_factors {
  double g, q;
};
[[nodiscard]] inline robust_factors robust_scaling(robust_loss loss, double sigma, double s) noexcept {
  const auto [rho, d] = evaluate_loss(loss, s, sigma);
  return {s > 1e-300 ? std::sqrt(rho / s) : 1.0, s > 1e-300 ? (s * d - rho) / (s * rho) : 0.0};
}

/// What a data term says of one keypoint in one frame.
enum class term_status { unobserved, observed, failed };

/// The 3D data term: keypoint i of frame f observes model point x at y_fi (NaN = missing) with
/// confidence c_fi; residual block sqrt(w_i c_fi) (x - y_fi) through the robust loss (3 rows).
class point_term {
 public:
  point_term(const Eigen::Ref<const MatXRowMajor<double>>& observations, const MatXRowMajor<double>* confidence,
             robust_loss loss, double loss_scale)
      : y_(observations), c_(confidence), loss_(loss), scale_(loss_scale) {}

  /// The same term over simulated observations (the bootstrap of estimate_shape_bias): in each
  /// of `frames`, every keypoint this term observes is placed at its model point (points[i]:
  /// bindings x 3 for frames[i]) plus sigma z per coordinate, z standard normal from rng, with
  /// the same confidence (a negative sigma with the same rng state gives the antithetic draw).
  template <class Rng>
  [[nodiscard]] point_term simulated(const std::vector<keypoint_binding>& bindings, const std::vector<index_t>& frames,
                                     const std::vector<RowsX3<double>>& points, double sigma, Rng& rng) const {
    auto y = std::make_shared<MatXRowMajor<double>>(y_);
    std::normal_distribution<double> unit(0.0, 1.0);
    for (std::size_t i = 0; i < frames.size(); ++i)
      for (std::size_t j = 0; j < bindings.size(); ++j) {
        if (!observed(frames[i], bindings[j])) continue;
        for (index_t d = 0; d < 3; ++d)
          (*y)(frames[i], 3 * bindings[j].keypoint + d) = points[i](static_cast<index_t>(j), d) + sigma * unit(rng);
      }
    return point_term(std::move(y), c_, loss_, scale_);
  }

  using point_derivative = Mat3<double>;  ///< d(residual)/d(point), rows() x 3
  [[nodiscard]] index_t rows() const noexcept { return 3; }
  [[nodiscard]] index_t frames() const noexcept { return y_.rows(); }

  [[nodiscard]] bool observed(index_t f, const keypoint_binding& b) const {
    return y_.row(f).segment<3>(3 * b.keypoint).allFinite() && (!c_ || (*c_)(f, b.keypoint) > 0);
  }

  /// Writes the 3 residuals of keypoint b at model point p into r (zeros when unobserved) and,
  /// when dr_dp is given and the keypoint is observed, their derivative with respect to p (3 x 3).
  term_status residual(index_t f, const keypoint_binding& b, const Vec3<double>& p, Eigen::Ref<VecX<double>> r,
                       point_derivative* dr_dp) const {
    if (!observed(f, b)) {
      r.setZero();
      return term_status::unobserved;
    }
    const Vec3<double> y = y_.row(f).segment<3>(3 * b.keypoint).transpose();
    const double w = std::sqrt(b.weight * (c_ ? (*c_)(f, b.keypoint) : 1.0));
    const Vec3<double> e = w * (p - y);
    const auto [g, q] = robust_scaling(loss_, scale_, e.squaredNorm());
    r = g * e;
    if (dr_dp) *dr_dp = g * w * (Mat3<double>::Identity() + q * e * e.transpose());
    return term_status::observed;
  }

  /// |x - y| in metres, NaN when unobserved.
  [[nodiscard]] double distance(index_t f, const keypoint_binding& b, const Vec3<double>& p) const {
    if (!observed(f, b)) return std::numeric_limits<double>::quiet_NaN();
    return (p - y_.row(f).segment<3>(3 * b.keypoint).transpose()).norm();
  }

  /// 3D points of frame f (1 x 3N, NaN = missing) for the rigid initial alignment.
  [[nodiscard]] MatXRowMajor<double> anchor_points(index_t f) const { return y_.row(f); }

 private:
  point_term(std::shared_ptr<const MatXRowMajor<double>> owned, const MatXRowMajor<double>* confidence,
             robust_loss loss, double loss_scale)
      : owned_(std::move(owned)), y_(*owned_), c_(confidence), loss_(loss), scale_(loss_scale) {}

  std::shared_ptr<const MatXRowMajor<double>> owned_;  ///< simulated observations (null: the caller's)
  Eigen::Ref<const MatXRowMajor<double>> y_;
  const MatXRowMajor<double>* c_;
  robust_loss loss_;
  double scale_;
};

/// The least-squares problem over [beta (when free) | theta_f, t_f for each frame in `frames`]:
/// the data term's residual blocks for every binding, then the pose prior of each frame, then
/// the shape prior. Term: point_term (3D keypoints) or pixel_term (body/fit_2d.hpp); the
/// Jacobian of a block is the term's dr/dp times the body's dp/dparams (body/jacobians.hpp).
template <RealScalar Real, class Term = point_term>
class keypoint_fit_problem {
 public:
  keypoint_fit_problem(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings, const Term& term,
                       const fit_options& options, std::vector<index_t> frames, bool shape_free, VecX<double> beta)
      : m_(m), b_(bindings), term_(term), o_(options), frames_(std::move(frames)),
        shape_free_(shape_free), beta_(std::move(beta)), ws_(m), jw_(m), layout_(m) {
    for (const auto& b : b_)
      if (!b.is_joint) vertex_ids_.push_back(b.index);
    vertex_pos_.resize(static_cast<index_t>(vertex_ids_.size()), 3);
    vertex_jac_.resize(3 * static_cast<index_t>(vertex_ids_.size()), layout_.size());
    joint_jac_.resize(3 * m.joints(), layout_.size());
    dr_dp_.resize(term_.rows(), 3);
  }

  [[nodiscard]] index_t shape_columns() const noexcept { return shape_free_ ? m_.shape_parameters() : 0; }
  [[nodiscard]] index_t frame_columns() const noexcept { return 3 * m_.joints() + 3; }
  [[nodiscard]] index_t parameters() const noexcept {
    return shape_columns() + static_cast<index_t>(frames_.size()) * frame_columns();
  }
  [[nodiscard]] index_t residuals() const noexcept {
    return static_cast<index_t>(frames_.size()) *
               (term_.rows() * static_cast<index_t>(b_.size()) + 3 * (m_.joints() - 1)) +
           shape_columns();
  }

  bool evaluate(const VecX<double>& x, VecX<double>& r, MatX<double>* J) const {
    const index_t S = m_.shape_parameters(), K = m_.joints(), Sc = shape_columns(), n = term_.rows();
    const VecX<double> beta = shape_free_ ? VecX<double>(x.head(S)) : beta_;
    shape_body(m_, beta, ws_);
    if (J) J->setZero();
    index_t row = 0;
    for (std::size_t fi = 0; fi < frames_.size(); ++fi) {
      const index_t f = frames_[fi], col = Sc + static_cast<index_t>(fi) * frame_columns();
      const VecX<double> theta = x.segment(col, 3 * K);
      pose_body(m_, theta, Vec3<double>(x.segment<3>(col + 3 * K)), ws_);
      if (J) {
        prepare_jacobians(m_, theta, ws_, jw_);
        posed_joints_jacobian(m_, ws_, jw_, joint_jac_);
      }
      if (!vertex_ids_.empty()) {
        if (!J) prepare_jacobians(m_, theta, ws_, jw_);  // vertices_jacobian also gives the positions
        vertices_jacobian(m_, ws_, jw_, vertex_ids_, vertex_pos_, vertex_jac_);
      }
      index_t vq = 0;
      for (const auto& b : b_) {
        const Vec3<double> p = b.is_joint ? Vec3<double>(ws_.posed_joints.row(b.index).transpose())
                                          : Vec3<double>(vertex_pos_.row(vq).transpose());
        const index_t jrow = b.is_joint ? 3 * b.index : 3 * vq;
        const auto& source = b.is_joint ? joint_jac_ : vertex_jac_;
        if (!b.is_joint) ++vq;
        const term_status st = term_.residual(f, b, p, r.segment(row, n), J ? &dr_dp_ : nullptr);
        if (st == term_status::failed) return false;
        if (J && st == term_status::observed) {
          // Chain rule: d(residual)/d(params) = d(residual)/d(point) x d(point)/d(params).
          if (Sc > 0) J->block(row, 0, n, S) = dr_dp_ * source.block(jrow, layout_.beta(), 3, S);
          J->block(row, col, n, frame_columns()) = dr_dp_ * source.block(jrow, layout_.theta(), 3, frame_columns());
        }
        row += n;
      }
      const double sp = std::sqrt(o_.pose_prior);
      for (index_t k = 1; k < K; ++k) {
        r.segment<3>(row) = sp * theta.segment<3>(3 * k);
        if (J) J->block(row, col + 3 * k, 3, 3) = sp * Mat3<double>::Identity();
        row += 3;
      }
    }
    if (Sc > 0) {
      const double sb = std::sqrt(o_.shape_prior);
      r.segment(row, S) = sb * beta;
      if (J) J->block(row, 0, S, S) = sb * MatX<double>::Identity(S, S);
      row += S;
    }
    return r.allFinite() && (!J || J->allFinite());
  }

 private:
  const body_model<Real>& m_;
  const std::vector<keypoint_binding>& b_;
  const Term& term_;
  const fit_options& o_;
  std::vector<index_t> frames_;
  bool shape_free_;
  VecX<double> beta_;
  std::vector<index_t> vertex_ids_;
  mutable body_workspace<double> ws_;
  mutable jacobian_workspace<double> jw_;
  body_parameter_layout layout_;
  mutable RowsX3<double> vertex_pos_;
  mutable MatX<double> vertex_jac_, joint_jac_;
  mutable typename Term::point_derivative dr_dp_;  ///< rows() x 3
};

/// Points of the bound keypoints on the model at (beta, zero pose, zero translation).
template <RealScalar Real>
[[nodiscard]] RowsX3<double> rest_points(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings,
                                         const VecX<double>& beta) {
  body_workspace<double> ws(m);
  body_parameters<double> p(m);
  p.beta = beta;
  forward_joints(m, p, ws);
  RowsX3<double> out(static_cast<index_t>(bindings.size()), 3);
  for (std::size_t i = 0; i < bindings.size(); ++i) {
    const auto& b = bindings[i];
    out.row(static_cast<index_t>(i)) = b.is_joint ? ws.posed_joints.row(b.index)
                                                  : ws.shaped_vertices.row(b.index);
  }
  return out;
}

/// Root rotation and translation that best align the rest points to frame f's observations
/// (Kabsch on the observed ones); false with fewer than 3 observed points.
template <RealScalar Real>
bool rigid_start(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings, const RowsX3<double>& rest,
                 const VecX<double>& rest_root, const Eigen::Ref<const MatXRowMajor<double>>& y, index_t f,
                 Eigen::Ref<VecX<double>> frame_params) {
  std::vector<std::pair<Vec3<double>, Vec3<double>>> pairs;
  for (std::size_t i = 0; i < bindings.size(); ++i) {
    const Vec3<double> obs = y.row(f).segment<3>(3 * bindings[i].keypoint).transpose();
    if (obs.allFinite()) pairs.emplace_back(rest.row(static_cast<index_t>(i)).transpose(), obs);
  }
  if (pairs.size() < 3) return false;
  Vec3<double> ca = Vec3<double>::Zero(), cb = Vec3<double>::Zero();
  for (const auto& [a, b] : pairs) {
    ca += a;
    cb += b;
  }
  ca /= static_cast<double>(pairs.size());
  cb /= static_cast<double>(pairs.size());
  Mat3<double> H = Mat3<double>::Zero();
  for (const auto& [a, b] : pairs) H += (a - ca) * (b - cb).transpose();
  Eigen::JacobiSVD<Mat3<double>> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3<double> D = Mat3<double>::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Mat3<double> R = svd.matrixV() * D * svd.matrixU().transpose();
  // posed = R (x - J_root) + J_root + t  and  posed = R x + (cb - R ca).
  const Vec3<double> J0 = rest_root;
  frame_params.setZero();
  frame_params.head<3>() = matrix_to_rodrigues<double>(R);
  frame_params.tail<3>() = cb - R * ca + R * J0 - J0;
  (void)m;
  return true;
}

}  // namespace detail

namespace detail {

/// Validation shared by every fit: options against the model.
template <RealScalar Real>
void validate_fit_options(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings,
                          const fit_options& options) {
  const index_t K = m.joints(), S = m.shape_parameters();
  MBK_EXPECTS(!bindings.empty(), "bindings", 0, "expected at least one keypoint bound to the model");
  MBK_EXPECTS(options.initial_beta.size() == 0 || options.initial_beta.size() == S, "initial_beta size",
              options.initial_beta.size(), "expected 0 or the model's shape parameters");
  MBK_EXPECTS((options.theta_lower.size() == 0 || options.theta_lower.size() == 3 * K) &&
                  (options.theta_upper.size() == 0 || options.theta_upper.size() == 3 * K),
              "theta bounds size", options.theta_lower.size(), "expected 0 or 3 x joints");
}

/// Model points the bindings observe (bindings x 3) at (beta, theta, t): posed joints and
/// posed landmark vertices.
template <RealScalar Real>
[[nodiscard]] RowsX3<double> bound_points(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings,
                                          const VecX<double>& beta, const VecX<double>& theta,
                                          const Vec3<double>& translation, body_workspace<double>& ws,
                                          jacobian_workspace<double>& jw) {
  body_parameters<double> p(m);
  p.beta = beta;
  p.theta = theta;
  p.translation = translation;
  forward_joints(m, p, ws);
  std::vector<index_t> ids;
  for (const auto& b : bindings)
    if (!b.is_joint) ids.push_back(b.index);
  RowsX3<double> vertices(static_cast<index_t>(ids.size()), 3);
  if (!ids.empty()) {
    prepare_jacobians(m, p.theta, ws, jw);
    MatX<double> unused(3 * static_cast<index_t>(ids.size()), body_parameter_layout(m).size());
    vertices_jacobian(m, ws, jw, ids, vertices, unused);
  }
  RowsX3<double> out(static_cast<index_t>(bindings.size()), 3);
  index_t v = 0;
  for (std::size_t i = 0; i < bindings.size(); ++i)
    out.row(static_cast<index_t>(i)) = bindings[i].is_joint ? RowsX3<double>(ws.posed_joints.row(bindings[i].index))
                                                            : RowsX3<double>(vertices.row(v++));
  return out;
}

struct shape_bias_estimate {
  VecX<double> bias;  ///< empty: no estimate
  double sigma = std::numeric_limits<double>::quiet_NaN();
  int draws = 0;
};

/// The parametric bootstrap of the file comment: simulate the stage-1 observations from the
/// stage-1 estimate x (beta, then theta_f and t_f per frame of `frames`), refit each simulation
/// with the same estimator from x, and return the mean shift of beta. Draws come in antithetic
/// pairs (noise e and -e), whose first-order shifts cancel exactly, leaving the second-order
/// bias with a fraction of a plain draw's spread. The noise is calibrated, not assumed: a fit's
/// residuals are smaller than the noise (the poses absorb part of it), so the draws run at
/// sigma0 = the data's median residual, measure the median residual r0 sigma0 leaves, and the
/// bias, second order in the noise, is rescaled to the implied sigma = sigma0 r / r0.
template <RealScalar Real, class Term>
[[nodiscard]] shape_bias_estimate estimate_shape_bias(const body_model<Real>& m,
                                                      const std::vector<keypoint_binding>& bindings, const Term& term,
                                                      const fit_options& o, const std::vector<index_t>& frames,
                                                      const VecX<double>& x, const optim::box_bounds* bounds,
                                                      optim::lm_workspace& lws) {
  const index_t S = m.shape_parameters(), K = m.joints(), P = 3 * K + 3;
  body_workspace<double> ws(m);
  jacobian_workspace<double> jw(m);
  const auto points_at = [&](const VecX<double>& xs) {
    std::vector<RowsX3<double>> points;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const index_t c = S + static_cast<index_t>(i) * P;
      points.push_back(bound_points(m, bindings, xs.head(S), xs.segment(c, 3 * K), xs.segment<3>(c + 3 * K), ws, jw));
    }
    return points;
  };
  // The median residual distance: robust to the outliers the loss down-weights.
  const auto median_residual = [&](const Term& t, const std::vector<RowsX3<double>>& points) {
    std::vector<double> d;
    for (std::size_t i = 0; i < frames.size(); ++i)
      for (std::size_t j = 0; j < bindings.size(); ++j)
        if (t.observed(frames[i], bindings[j]))
          d.push_back(t.distance(frames[i], bindings[j], points[i].row(static_cast<index_t>(j)).transpose()));
    if (d.empty()) return std::numeric_limits<double>::quiet_NaN();
    const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    return *mid;
  };
  const std::vector<RowsX3<double>> estimate_points = points_at(x);
  const double sigma0 = median_residual(term, estimate_points);
  if (!(sigma0 > 0) || !std::isfinite(sigma0)) return {};

  std::mt19937_64 rng(o.shape_bias_seed);
  VecX<double> shift = VecX<double>::Zero(S);
  double median_sum = 0;
  int n = 0;
  for (int pair = 0; 2 * pair < o.shape_bias_draws; ++pair) {
    const std::mt19937_64 pair_state = rng;
    for (const double sign : {1.0, -1.0}) {
      rng = pair_state;  // the antithetic draw replays the same normals, negated
      const Term simulation = term.simulated(bindings, frames, estimate_points, sign * sigma0, rng);
      keypoint_fit_problem<Real, Term> problem(m, bindings, simulation, o, frames, true, x.head(S));
      VecX<double> xs = x;
      const auto summary = optim::levenberg_marquardt(problem, xs, lws, o.lm, bounds);
      const bool fitted = summary.status == optim::lm_status::ok || summary.status == optim::lm_status::stalled ||
                          summary.status == optim::lm_status::max_iterations;
      const double median = fitted && xs.allFinite() ? median_residual(simulation, points_at(xs))
                                                     : std::numeric_limits<double>::quiet_NaN();
      if (!(median > 0) || !std::isfinite(median)) continue;
      shift += xs.head(S) - x.head(S);
      median_sum += median;
      ++n;
    }
  }
  if (n == 0) return {};
  const double sigma = sigma0 * sigma0 / (median_sum / n);
  return {shift / n * (sigma * sigma) / (sigma0 * sigma0), sigma, n};
}

/// The two-stage fit of the file comment over any data term (point_term, pixel_term): the LM
/// loop, the priors, the frame selection, the starts and the report are the same for all.
/// `keypoints` is the number of residual columns of the report.
template <RealScalar Real, class Term>
[[nodiscard]] fit_result fit_with_term(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings,
                                       const Term& term, index_t keypoints, const fit_options& options) {
  validate_fit_options(m, bindings, options);
  const index_t F = term.frames(), K = m.joints(), S = m.shape_parameters(), P = 3 * K + 3;

  fit_result res;
  res.beta = options.initial_beta.size() ? options.initial_beta : VecX<double>::Zero(S);
  res.thetas = MatXRowMajor<double>::Constant(F, 3 * K, std::numeric_limits<double>::quiet_NaN());
  res.translations = RowsX3<double>::Constant(F, 3, std::numeric_limits<double>::quiet_NaN());
  res.residuals = MatXRowMajor<double>::Constant(F, keypoints, std::numeric_limits<double>::quiet_NaN());
  res.frame_status.assign(static_cast<std::size_t>(F), optim::lm_status::evaluation_failed);
  res.frame_fitted.assign(static_cast<std::size_t>(F), false);

  // Frames with enough observed keypoints to fix a pose (at least 3 and half of the bound ones).
  std::vector<index_t> observed(static_cast<std::size_t>(F), 0);
  std::vector<index_t> usable;
  for (index_t f = 0; f < F; ++f) {
    for (const auto& b : bindings) observed[static_cast<std::size_t>(f)] += term.observed(f, b);
    if (observed[static_cast<std::size_t>(f)] >= std::max<index_t>(3, static_cast<index_t>(bindings.size()) / 2))
      usable.push_back(f);
  }
  if (usable.empty()) return res;

  const auto bounds_for = [&](index_t shape_cols, std::size_t frames) {
    optim::box_bounds bb;
    if (!options.theta_lower.size() && !options.theta_upper.size()) return bb;
    const index_t n = shape_cols + static_cast<index_t>(frames) * P;
    bb.lower = VecX<double>::Constant(n, -std::numeric_limits<double>::infinity());
    bb.upper = VecX<double>::Constant(n, std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < frames; ++i) {
      const index_t c = shape_cols + static_cast<index_t>(i) * P;
      if (options.theta_lower.size()) bb.lower.segment(c, 3 * K) = options.theta_lower;
      if (options.theta_upper.size()) bb.upper.segment(c, 3 * K) = options.theta_upper;
    }
    return bb;
  };
  const auto start_frame = [&](const VecX<double>& beta, index_t f, Eigen::Ref<VecX<double>> params) {
    const RowsX3<double> rest = rest_points(m, bindings, beta);
    body_workspace<double> ws(m);
    body_parameters<double> p(m);
    p.beta = beta;
    forward_joints(m, p, ws);
    const MatXRowMajor<double> anchors = term.anchor_points(f);
    return rigid_start(m, bindings, rest, ws.posed_joints.row(0).transpose(), anchors, 0, params);
  };

  optim::lm_workspace lws;
  std::vector<index_t> stage1_frames;
  VecX<double> stage1_params;
  // Stage 1: beta with the poses of a few well-observed frames spread over the sequence.
  if (options.fit_shape && S > 0) {
    std::vector<index_t> chosen;
    const index_t n = std::min<index_t>(std::max(1, options.shape_frames), static_cast<index_t>(usable.size()));
    for (index_t i = 0; i < n; ++i) {
      const auto lo = static_cast<std::size_t>(i * static_cast<index_t>(usable.size()) / n);
      const auto hi = static_cast<std::size_t>((i + 1) * static_cast<index_t>(usable.size()) / n);
      index_t best = usable[lo];
      for (std::size_t j = lo; j < hi; ++j)
        if (observed[static_cast<std::size_t>(usable[j])] > observed[static_cast<std::size_t>(best)]) best = usable[j];
      chosen.push_back(best);
    }
    // Frames without a rigid start (too few anchor points) leave stage 1.
    std::vector<index_t> startable;
    std::vector<VecX<double>> starts;
    for (const index_t f : chosen) {
      VecX<double> x0(P);
      if (start_frame(res.beta, f, x0)) {
        startable.push_back(f);
        starts.push_back(std::move(x0));
      }
    }
    if (!startable.empty()) {
      keypoint_fit_problem<Real, Term> problem(m, bindings, term, options, startable, true, res.beta);
      VecX<double> x(problem.parameters());
      x.head(S) = res.beta;
      for (std::size_t i = 0; i < startable.size(); ++i) x.segment(S + static_cast<index_t>(i) * P, P) = starts[i];
      const auto bb = bounds_for(S, startable.size());
      res.shape_summary = optim::levenberg_marquardt(problem, x, lws, options.lm, bb.lower.size() ? &bb : nullptr);
      if (x.allFinite()) {
        res.beta = x.head(S);
        stage1_frames = startable;
        stage1_params = x.tail(x.size() - S);
        if (options.shape_bias_draws > 0) {
          const auto bias = estimate_shape_bias(m, bindings, term, options, startable, x, bb.lower.size() ? &bb : nullptr, lws);
          if (bias.bias.size() == S) {
            res.beta -= bias.bias;
            res.shape_bias = bias.bias;
            res.noise_sigma = bias.sigma;
            res.shape_bias_draws = bias.draws;
          }
        }
      }
    }
  }

  // Stage 2: every usable frame, beta fixed, warm-started from the previous fitted frame.
  VecX<double> previous;
  bool all_ok = true, converged = true;
  body_workspace<double> ws(m);
  jacobian_workspace<double> jw(m);
  for (const index_t f : usable) {
    keypoint_fit_problem<Real, Term> problem(m, bindings, term, options, {f}, false, res.beta);
    // Start from whichever is closest (lowest cost): this frame's stage-1 pose, the previous
    // frame's solution, or the rigid alignment of the neutral pose.
    std::vector<VecX<double>> starts;
    for (std::size_t i = 0; i < stage1_frames.size(); ++i)
      if (stage1_frames[i] == f) starts.push_back(stage1_params.segment(static_cast<index_t>(i) * P, P));
    if (previous.size() == P) starts.push_back(previous);
    VecX<double> x(P);
    if (start_frame(res.beta, f, x)) starts.push_back(x);
    VecX<double> r(problem.residuals());
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s0 : starts)
      if (problem.evaluate(s0, r, nullptr) && r.squaredNorm() < best) {
        best = r.squaredNorm();
        x = s0;
      }
    if (!std::isfinite(best)) {  // no start, or none the term can evaluate
      all_ok = false;
      continue;
    }
    const auto bb = bounds_for(0, 1);
    const auto summary = optim::levenberg_marquardt(problem, x, lws, options.lm, bb.lower.size() ? &bb : nullptr);
    res.frame_status[static_cast<std::size_t>(f)] = summary.status;
    const bool usable_result = summary.status == optim::lm_status::ok || summary.status == optim::lm_status::stalled ||
                               summary.status == optim::lm_status::max_iterations;
    if (!usable_result || !x.allFinite()) {
      all_ok = false;
      previous.resize(0);
      continue;
    }
    converged = converged && summary.status != optim::lm_status::max_iterations;
    res.frame_fitted[static_cast<std::size_t>(f)] = true;
    res.thetas.row(f) = x.head(3 * K).transpose();
    res.translations.row(f) = x.tail<3>().transpose();
    previous = x;
    // Residual distances (unweighted, in the term's unit).
    const RowsX3<double> points = bound_points(m, bindings, res.beta, x.head(3 * K), x.tail<3>(), ws, jw);
    for (std::size_t i = 0; i < bindings.size(); ++i)
      if (term.observed(f, bindings[i]))
        res.residuals(f, bindings[i].keypoint) = term.distance(f, bindings[i], points.row(static_cast<index_t>(i)).transpose());
  }
  res.status = !all_ok || usable.size() != static_cast<std::size_t>(F) ? fit_status::some_frames_failed
               : converged                                             ? fit_status::ok
                                                                       : fit_status::not_converged;
  return res;
}

}  // namespace detail

/// Fits beta, per-frame theta and translation to 3D keypoints. observations: frames x 3N
/// (x, y, z of keypoint 0, then 1, ...; NaN = missing); confidence: frames x N or null.
/// residuals of the result: |x - y| in metres.
template <RealScalar Real>
[[nodiscard]] fit_result fit(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings,
                             const Eigen::Ref<const MatXRowMajor<double>>& observations,
                             const MatXRowMajor<double>* confidence = nullptr, const fit_options& options = {}) {
  MBK_EXPECTS(!bindings.empty(), "bindings", 0, "expected at least one keypoint bound to the model");
  index_t N = 0;
  for (const auto& b : bindings) N = std::max(N, b.keypoint + 1);
  MBK_EXPECTS(observations.cols() % 3 == 0 && observations.cols() >= 3 * N, "observations columns",
              observations.cols(), "expected 3 per keypoint");
  if (confidence)
    MBK_EXPECTS(confidence->rows() == observations.rows() && confidence->cols() * 3 == observations.cols(),
                "confidence size", confidence->rows(), "expected frames x keypoints");
  const detail::point_term term(observations, confidence, options.loss, options.loss_scale);
  return detail::fit_with_term(m, bindings, term, observations.cols() / 3, options);
}

}  // namespace mbk::body
