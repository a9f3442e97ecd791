#pragma once
// Fitting a body model to 2D keypoints seen by calibrated cameras: the same two-stage fit as
// body/fit.hpp (one beta shared by all frames, theta and t per frame, the same priors and LM),
// with the data term
//
//   sum_f sum_i sum_c rho(w_i q_cfi |proj_c(x_i(beta, theta_f, t_f)) - u_cfi|^2)
//
// over every camera c and keypoint i whose detection u_cfi is present with confidence q_cfi
// above `min_confidence` (a missing detection, NaN, or one at or below the threshold adds
// nothing: its rows are 0 with a 0 Jacobian). proj_c is the camera's Brown-Conrady projection
// (camera/pinhole_camera.hpp); its derivative d(pixel)/d(point) is the bundle adjustment's
// (calibration::detail::project_with_jacobians), chained with the body's d(point)/d(params)
// (body/jacobians.hpp) and the robust loss's dr/de (detail::robust_scaling).
//
// Units: the loss scale is in pixels and the priors weigh against squared pixels. The defaults
// (pixel_fit_options()) are the 3D defaults converted at ~250 px per metre (a 700 px focal length
// at ~3 m) and 4 views per keypoint: 1e-4 m^2 -> 25 px^2 for the shape prior, 1e-5 -> 2.5 for the
// pose prior, 5 cm -> 10 px for the Huber scale.
//
// Start: each frame's rigid start (fit.hpp) aligns the neutral body to the keypoints
// triangulated from the detections (weighted DLT on undistorted pixels, triangulation/
// weighted_dlt.hpp); a keypoint seen by one camera only still enters the fit, it just does not
// anchor the start. A frame with fewer than 3 triangulable keypoints starts from its neighbour.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "mbk/body/fit.hpp"
#include "mbk/calibration/bundle_adjustment.hpp"
#include "mbk/camera/camera_set.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/triangulation/weighted_dlt.hpp"

namespace mbk::body {

/// fit_options with the pixel-unit defaults of the file comment.
[[nodiscard]] inline fit_options pixel_fit_options() {
  fit_options o;
  o.loss_scale = 10.0;
  o.shape_prior = 25.0;
  o.pose_prior = 2.5;
  return o;
}

struct fit_2d_options {
  fit_options fit = pixel_fit_options();  ///< loss_scale in pixels, priors against px^2
  double min_confidence = 0.3;            ///< detections at or below are skipped (Pose2Sim's default)
};

namespace detail {

/// The 2D data term: for each camera view, the robust residual of sqrt(w_i q) (proj(x) - u)
/// (2 rows per view, 2 x views rows per keypoint).
class pixel_term {
 public:
  /// view_cameras[v]: the camera of Keypoints2D camera v.
  pixel_term(const Keypoints2D& detections, std::vector<const Camera*> view_cameras, double min_confidence,
             robust_loss loss, double loss_scale)
      : kp_(detections), min_conf_(min_confidence), loss_(loss), scale_(loss_scale) {
    for (const Camera* c : view_cameras) {
      cams_.push_back(calibration::detail::to_ba_camera(*c));
      views_.push_back(c);
    }
  }

  /// The same term over simulated detections (the bootstrap of detail::estimate_shape_bias):
  /// in each of `frames`, every usable detection of a bound keypoint is moved to the projection
  /// of its model point (points[i]: bindings x 3 for frames[i]) plus sigma z per pixel
  /// coordinate, z standard normal from rng, with the same confidence (missing when the point is
  /// behind the camera; a negative sigma with the same rng state gives the antithetic draw).
  template <class Rng>
  [[nodiscard]] pixel_term simulated(const std::vector<keypoint_binding>& bindings, const std::vector<index_t>& frames,
                                     const std::vector<RowsX3<double>>& points, double sigma, Rng& rng) const {
    auto kp = std::make_shared<Keypoints2D>(kp_);
    std::normal_distribution<double> unit(0.0, 1.0);
    for (std::size_t i = 0; i < frames.size(); ++i)
      for (std::size_t j = 0; j < bindings.size(); ++j)
        for (index_t v = 0; v < views(); ++v) {
          const index_t f = frames[i], k = bindings[j].keypoint;
          if (!usable(v, f, k)) continue;
          Vec2<double> u;
          const Vec3<double> p = points[i].row(static_cast<index_t>(j)).transpose();
          if (!calibration::detail::project_with_jacobians(cams_[static_cast<std::size_t>(v)], p, u, nullptr, nullptr)) {
            kp->at(v, f, k).head<2>().setConstant(std::numeric_limits<double>::quiet_NaN());
            continue;
          }
          const double dx = sigma * unit(rng), dy = sigma * unit(rng);  // x first, then y
          kp->at(v, f, k).head<2>() = Vec2<double>(u.x() + dx, u.y() + dy);
        }
    return pixel_term(std::move(kp), *this);
  }

  using point_derivative = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  [[nodiscard]] index_t rows() const noexcept { return 2 * views(); }
  [[nodiscard]] index_t frames() const noexcept { return kp_.frames(); }
  [[nodiscard]] index_t views() const noexcept { return static_cast<index_t>(cams_.size()); }

  /// Detection of keypoint k in view v, frame f, when usable (present, confidence above the
  /// threshold and > 0).
  [[nodiscard]] bool usable(index_t v, index_t f, index_t k) const {
    return kp_.present(v, f, k) && kp_.at(v, f, k).z() > min_conf_ && kp_.at(v, f, k).z() > 0;
  }

  [[nodiscard]] bool observed(index_t f, const keypoint_binding& b) const {
    for (index_t v = 0; v < views(); ++v)
      if (usable(v, f, b.keypoint)) return true;
    return false;
  }

  /// Writes 2 residuals per view (zeros for unusable detections) and, when dr_dp is given, their
  /// derivative with respect to the model point p. Failed when p is not in front of a camera
  /// that sees it (the pixel does not exist: the LM rejects such a step).
  term_status residual(index_t f, const keypoint_binding& b, const Vec3<double>& p, Eigen::Ref<VecX<double>> r,
                       point_derivative* dr_dp) const {
    bool any = false;
    Vec2<double> u;
    Eigen::Matrix<double, 2, 3> du_dp;
    for (index_t v = 0; v < views(); ++v) {
      if (!usable(v, f, b.keypoint)) {
        r.segment<2>(2 * v).setZero();
        if (dr_dp) dr_dp->middleRows<2>(2 * v).setZero();
        continue;
      }
      const auto d = kp_.at(v, f, b.keypoint);
      if (!calibration::detail::project_with_jacobians(cams_[static_cast<std::size_t>(v)], p, u, nullptr,
                                                       dr_dp ? &du_dp : nullptr))
        return term_status::failed;
      const double w = std::sqrt(b.weight * d.z());
      const Vec2<double> e = w * (u - d.head<2>());
      const auto [g, q] = robust_scaling(loss_, scale_, e.squaredNorm());
      r.segment<2>(2 * v) = g * e;
      if (dr_dp) dr_dp->middleRows<2>(2 * v) = g * w * (Eigen::Matrix2d::Identity() + q * e * e.transpose()) * du_dp;
      any = true;
    }
    return any ? term_status::observed : term_status::unobserved;
  }

  /// RMS over the views that see it of the pixel distance |proj(x) - u|; NaN when unobserved.
  [[nodiscard]] double distance(index_t f, const keypoint_binding& b, const Vec3<double>& p) const {
    double sum = 0;
    int n = 0;
    for (index_t v = 0; v < views(); ++v)
      if (usable(v, f, b.keypoint)) {
        sum += (views_[static_cast<std::size_t>(v)]->project(p) - kp_.at(v, f, b.keypoint).head<2>()).squaredNorm();
        ++n;
      }
    return n ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
  }

  /// Keypoints of frame f triangulated from the usable detections (1 x 3N; NaN with fewer than
  /// 2 views or a degenerate solve), for the rigid start.
  [[nodiscard]] MatXRowMajor<double> anchor_points(index_t f) const {
    MatXRowMajor<double> out = MatXRowMajor<double>::Constant(1, 3 * kp_.keypoints(), std::numeric_limits<double>::quiet_NaN());
    std::vector<Mat34<double>> P;
    std::vector<observation2d<double>> obs;
    for (index_t k = 0; k < kp_.keypoints(); ++k) {
      P.clear();
      obs.clear();
      for (index_t v = 0; v < views(); ++v) {
        if (!usable(v, f, k)) continue;
        const Camera& c = *views_[static_cast<std::size_t>(v)];
        const Vec2<double> q = c.undistort_pixel(kp_.at(v, f, k).head<2>());
        P.push_back(c.projection());
        obs.push_back({q.x(), q.y(), kp_.at(v, f, k).z()});
      }
      if (obs.size() < 2) continue;
      const auto t = triangulate_weighted_dlt(P, obs);
      if (t.status == triangulation_status::ok) out.block<1, 3>(0, 3 * k) = t.value.transpose();
    }
    return out;
  }

 private:
  pixel_term(std::shared_ptr<const Keypoints2D> owned, const pixel_term& like)
      : owned_(std::move(owned)), kp_(*owned_), cams_(like.cams_), views_(like.views_), min_conf_(like.min_conf_),
        loss_(like.loss_), scale_(like.scale_) {}

  std::shared_ptr<const Keypoints2D> owned_;  ///< simulated detections (null: the caller's)
  const Keypoints2D& kp_;
  std::vector<calibration::detail::ba_camera> cams_;
  std::vector<const Camera*> views_;
  double min_conf_;
  robust_loss loss_;
  double scale_;
};

}  // namespace detail

/// Fits beta, per-frame theta and translation to 2D detections. The cameras of `detections`
/// are looked up by name in `cameras` (an mbk::invalid_argument when one is absent or fisheye);
/// bindings index the detections' keypoints. residuals of the result: the RMS pixel distance
/// over the cameras that see each keypoint (NaN when none does).
template <RealScalar Real>
[[nodiscard]] fit_result fit(const body_model<Real>& m, const std::vector<keypoint_binding>& bindings,
                             const CameraSet& cameras, const Keypoints2D& detections,
                             const fit_2d_options& options = {}) {
  MBK_EXPECTS(!bindings.empty(), "bindings", 0, "expected at least one keypoint bound to the model");
  for (const auto& b : bindings)
    MBK_EXPECTS(b.keypoint >= 0 && b.keypoint < detections.keypoints(), "binding keypoint", b.keypoint,
                "expected a keypoint of the detections");
  MBK_EXPECTS(std::isfinite(options.min_confidence) && options.min_confidence >= 0, "min_confidence",
              options.min_confidence, "expected a finite number >= 0");
  MBK_EXPECTS(std::isfinite(options.fit.loss_scale) && options.fit.loss_scale > 0, "loss_scale",
              options.fit.loss_scale, "expected a positive pixel scale");
  std::vector<const Camera*> views;
  for (const auto& name : detections.camera_names()) {
    const auto i = cameras.find(name);
    MBK_EXPECTS(i.has_value(), "camera", name, "expected a camera of the calibration");
    const Camera& c = cameras[*i];
    MBK_EXPECTS(!c.fisheye(), "camera " + name, "fisheye", "2D fitting supports the Brown-Conrady (pinhole) model only");
    views.push_back(&c);
  }
  const detail::pixel_term term(detections, std::move(views), options.min_confidence, options.fit.loss,
                                options.fit.loss_scale);
  return detail::fit_with_term(m, bindings, term, detections.keypoints(), options.fit);
}

}  // namespace mbk::body
