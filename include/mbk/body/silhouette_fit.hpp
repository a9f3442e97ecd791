#pragma once
// Fitting a body model's shape to multi-view silhouettes (binary person masks with calibrated
// cameras): what fixes the girth, hence the volume and the weight, that keypoints leave free
// (body/fit.hpp holds the girth directions at the prior).
//
// The pose of every frame is given (from the keypoint fit) and held; the shape is
// beta = beta_0 + B z with B a basis of the directions to fit (e.g. the procedural body's girth,
// d beta / d g = H (0, 1, 0, s)), and z minimises
//
//   sum_views sum_{i in outline(view)} rho((sdf_view(pi_view(v_i(z))) - c_i)^2) + lambda |z|^2
//
// where sdf_view is the signed distance to the observed mask's outline (render/distance_transform.hpp,
// pixels, negative inside), pi_view the camera's projection (lens distortion included) and
// outline(view) the mesh's outer outline in that view with c_i the rendered model mask's own
// signed distance at vertex i (body/silhouette_outline.hpp; with c_i = 0 the zigzag of a triangle
// mesh's contour generator biases the fit to a fatter body, ~0.6 % in volume). A too thin body has
// its outline inside the mask, sdf < c, and is pushed outwards. rho is the robust loss of
// body/fit.hpp (pixels), for mask errors and parts the pose gets wrong.
//
// With the pose fixed, the skinned vertices are affine in beta (A_k's rotations depend on theta
// only, their translations linearly on J(beta) = J_T + J_S beta), so v(z) = v_0 + (dv/dbeta) B z
// exactly, with dv/dbeta from body/jacobians.hpp, computed once per frame. The outline sets
// depend on z: the solve alternates selecting them (rendering the model, render/rasterizer.hpp)
// and a Levenberg-Marquardt solve of z with them fixed, like ICP, until z stops moving or a
// selection repeats the previous one exactly.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "mbk/body/body_model.hpp"
#include "mbk/body/fit.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/jacobians.hpp"
#include "mbk/body/silhouette_outline.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/image.hpp"
#include "mbk/optim/levenberg_marquardt.hpp"
#include "mbk/render/distance_transform.hpp"
#include "mbk/render/rasterizer.hpp"
#include "mbk/render/visual_hull.hpp"

namespace mbk::body {

/// One frame: its pose (held fixed) and the cameras that see it with their masks.
template <class C>
struct silhouette_frame {
  VecX<double> theta;  ///< 3K axis-angle values (root first)
  Vec3<double> translation = Vec3<double>::Zero();
  std::vector<render::silhouette_view<C>> views;
};

struct silhouette_fit_options {
  MatX<double> shape_basis;    ///< S x n: beta = initial_beta + B z (empty: B = I, every component)
  VecX<double> initial_beta;   ///< empty: zeros
  double shape_prior = 1e-3;   ///< lambda (pixels^2 per unit z^2)
  robust_loss loss = robust_loss::huber;
  double loss_scale = 4.0;     ///< sigma (pixels)
  double outline_band = 1.5;   ///< pixels from the rendered outline for a contour vertex to count
  int outer_iterations = 12;   ///< outline selections
  double z_tolerance = 1e-4;   ///< stop when |dz|_inf between selections is below this
  optim::lm_options lm{.max_iterations = 30, .gradient_tolerance = 1e-10, .step_tolerance = 1e-10,
                       .cost_tolerance = 1e-12};
};

enum class silhouette_fit_status {
  ok,              ///< z stopped moving between outline selections (or a selection repeated)
  not_converged,   ///< the selection limit was reached (the last z is kept)
  no_outline,      ///< no view shows any outline vertex (model out of view, empty masks)
  solve_failed,    ///< the least-squares solve failed (non-finite residuals)
};

struct silhouette_fit_result {
  silhouette_fit_status status = silhouette_fit_status::no_outline;
  VecX<double> beta;
  VecX<double> z;
  std::vector<double> iou;          ///< per view (frames in order, their views in order) at the result
  double rms_outline_px = std::numeric_limits<double>::quiet_NaN();  ///< rms of sdf - c over the outline vertices
  index_t outline_points = 0;       ///< at the result
  int selections = 0;
  [[nodiscard]] bool ok() const noexcept { return status == silhouette_fit_status::ok; }
};

namespace detail::silhouette {

/// Pixel of X and its 2 x 3 derivative by central differences of the camera model (1e-6 m: the
/// error, ~1e-9 relative, is far below that of the sdf's bilinear gradient it multiplies).
template <class C>
[[nodiscard]] bool project_with_jacobian(const C& cam, const Vec3<double>& X, Vec2<double>& q, Eigen::Matrix<double, 2, 3>& dq) {
  using S = typename C::scalar_type;
  q = cam.project(X.template cast<S>()).template cast<double>();
  if (!q.allFinite()) return false;
  constexpr double h = 1e-6;
  for (int c = 0; c < 3; ++c) {
    Vec3<double> Xp = X, Xm = X;
    Xp[c] += h;
    Xm[c] -= h;
    dq.col(c) = (cam.project(Xp.template cast<S>()).template cast<double>() -
                 cam.project(Xm.template cast<S>()).template cast<double>()) / (2 * h);
  }
  return dq.allFinite();
}

/// A frame's vertices as an affine function of z: v(z) = base + D z (rows 3v + c).
struct affine_vertices {
  VecX<double> base;  ///< 3V
  MatXRowMajor<double> D;  ///< 3V x n
};

template <RealScalar Real>
[[nodiscard]] affine_vertices frame_vertices(const body_model<Real>& m, const VecX<double>& beta0, const MatX<double>& B,
                                             const VecX<double>& theta, const Vec3<double>& t) {
  const index_t V = m.vertices(), S = m.shape_parameters(), n = B.cols();
  body_workspace<double> ws(m);
  jacobian_workspace<double> jw(m);
  body_parameters<double> p(m);
  p.beta = beta0;
  p.theta = theta;
  p.translation = t;
  forward_joints(m, p, ws);
  prepare_jacobians(m, theta, ws, jw);
  affine_vertices out{VecX<double>(3 * V), MatXRowMajor<double>(3 * V, n)};
  // In chunks, so that the 3 x (S + 3K + 3) rows of the full Jacobian never exist for all vertices.
  constexpr index_t chunk = 512;
  std::vector<index_t> ids;
  RowsX3<double> pos;
  MatX<double> J;
  for (index_t first = 0; first < V; first += chunk) {
    const index_t c = std::min(chunk, V - first);
    ids.resize(static_cast<std::size_t>(c));
    for (index_t i = 0; i < c; ++i) ids[static_cast<std::size_t>(i)] = first + i;
    pos.resize(c, 3);
    J.resize(3 * c, body_parameter_layout(m).size());
    vertices_jacobian(m, ws, jw, ids, pos, J);
    for (index_t i = 0; i < c; ++i) out.base.segment<3>(3 * (first + i)) = pos.row(i).transpose();
    out.D.middleRows(3 * first, 3 * c) = J.leftCols(S) * B;
  }
  return out;
}

template <class C>
class problem {
 public:
  problem(std::span<const silhouette_frame<C>> frames, const std::vector<affine_vertices>& affine,
          const std::vector<render::float_image>& sdf, const std::vector<index_t>& first_view,
          const std::vector<outline_point>& points, const silhouette_fit_options& o, index_t n)
      : frames_(frames), affine_(affine), sdf_(sdf), first_view_(first_view), points_(points), o_(o), n_(n) {}

  [[nodiscard]] index_t parameters() const noexcept { return n_; }
  [[nodiscard]] index_t residuals() const noexcept { return static_cast<index_t>(points_.size()) + n_; }

  bool evaluate(const VecX<double>& z, VecX<double>& r, MatX<double>* J) const {
    if (J) J->setZero();
    Vec2<double> q, grad;
    Eigen::Matrix<double, 2, 3> dq;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const auto& p = points_[i];
      const auto& a = affine_[static_cast<std::size_t>(p.frame)];
      const auto rows = a.D.middleRows(3 * p.vertex, 3);
      const Vec3<double> X = a.base.segment<3>(3 * p.vertex) + rows * z;
      const auto& view = frames_[static_cast<std::size_t>(p.frame)].views[static_cast<std::size_t>(p.view)];
      if (!project_with_jacobian(*view.camera, X, q, dq)) return false;
      const auto& field = sdf_[static_cast<std::size_t>(first_view_[static_cast<std::size_t>(p.frame)] + p.view)];
      const double e = field.sample(q.x(), q.y(), &grad) - p.model_sdf;
      if (!std::isfinite(e)) return false;
      // Exact robust residual r = g(s) e with s = e^2 (body/fit.hpp's construction, 1D case).
      const double s = e * e;
      const auto [rho, d] = evaluate_loss(o_.loss, s, o_.loss_scale);
      const double g = s > 1e-300 ? std::sqrt(rho / s) : 1.0;
      r[static_cast<index_t>(i)] = g * e;
      if (J) {
        const double qq = s > 1e-300 ? (s * d - rho) / (s * rho) : 0.0;
        const double scale = g * (1 + qq * s);  // d(g e)/de
        J->row(static_cast<index_t>(i)) = scale * (grad.transpose() * dq * rows);
      }
    }
    const double sp = std::sqrt(o_.shape_prior);
    const auto base = static_cast<index_t>(points_.size());
    r.segment(base, n_) = sp * z;
    if (J) J->block(base, 0, n_, n_) = sp * MatX<double>::Identity(n_, n_);
    return r.allFinite() && (!J || J->allFinite());
  }

 private:
  std::span<const silhouette_frame<C>> frames_;
  const std::vector<affine_vertices>& affine_;
  const std::vector<render::float_image>& sdf_;
  const std::vector<index_t>& first_view_;
  const std::vector<outline_point>& points_;
  const silhouette_fit_options& o_;
  index_t n_;
};

}  // namespace detail::silhouette

/// Intersection over union of two masks of the same size (1 when both are empty).
[[nodiscard]] inline double mask_iou(const gray_image& a, const gray_image& b) {
  MBK_EXPECTS(a.width() == b.width() && a.height() == b.height(), "mask size", a.width(), "expected equal sizes");
  index_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.pixels().size(); ++i) {
    const bool x = a.pixels()[i] != 0, y = b.pixels()[i] != 0;
    inter += x && y;
    uni += x || y;
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}


/// Fits the shape directions `options.shape_basis` to the silhouettes of `frames` (see the file
/// comment). The model needs faces forming a closed mesh.
template <RealScalar Real, class C>
[[nodiscard]] silhouette_fit_result fit_silhouettes(const body_model<Real>& m, std::span<const silhouette_frame<C>> frames,
                                                    const silhouette_fit_options& o = {}) {
  namespace D = detail::silhouette;
  const index_t S = m.shape_parameters(), K = m.joints(), V = m.vertices();
  MBK_EXPECTS(m.faces.rows() > 0, "body_model.faces", 0, "expected a mesh (the silhouette is rendered)");
  MBK_EXPECTS(o.initial_beta.size() == 0 || o.initial_beta.size() == S, "initial_beta size", o.initial_beta.size(),
              "expected 0 or the model's shape parameters");
  MBK_EXPECTS(o.shape_basis.size() == 0 || o.shape_basis.rows() == S, "shape_basis rows", o.shape_basis.rows(),
              "expected one row per shape parameter");
  MBK_EXPECTS(o.shape_prior >= 0 && o.loss_scale > 0 && o.outline_band > 0 && o.outer_iterations >= 1, "silhouette_fit_options",
              o.loss_scale, "expected shape_prior >= 0, loss_scale > 0, outline_band > 0, outer_iterations >= 1");
  const MatX<double> B = o.shape_basis.size() ? o.shape_basis : MatX<double>::Identity(S, S);
  const index_t n = B.cols();
  MBK_EXPECTS(n >= 1, "shape_basis columns", n, "expected at least one direction to fit");
  const VecX<double> beta0 = o.initial_beta.size() ? o.initial_beta : VecX<double>::Zero(S);

  silhouette_fit_result res;
  res.z = VecX<double>::Zero(n);
  res.beta = beta0;
  std::vector<D::affine_vertices> affine;
  std::vector<render::float_image> sdf;
  std::vector<index_t> first_view;
  for (const auto& f : frames) {
    MBK_EXPECTS(f.theta.size() == 3 * K, "silhouette_frame.theta size", f.theta.size(), "expected 3 x joints");
    first_view.push_back(static_cast<index_t>(sdf.size()));
    for (const auto& v : f.views) {
      MBK_EXPECTS(v.camera && v.mask, "silhouette view", "null", "expected a camera and a mask");
      MBK_EXPECTS(v.mask->width() == static_cast<index_t>(v.camera->image_size().x()) &&
                      v.mask->height() == static_cast<index_t>(v.camera->image_size().y()),
                  "mask size", v.mask->width(), "expected the camera's image size");
      sdf.push_back(render::signed_distance(*v.mask));
    }
    affine.push_back(D::frame_vertices(m, beta0, B, f.theta, f.translation));
  }
  const auto edges = mesh_edges(m.faces);
  RowsX3<double> verts(V, 3);
  const auto vertices_at = [&](std::size_t fi, const VecX<double>& z) {
    Eigen::Map<VecX<double>>(verts.data(), 3 * V) = affine[fi].base + affine[fi].D * z;
  };

  std::vector<outline_point> points;
  std::vector<std::uint8_t> mark(static_cast<std::size_t>(V));
  view_projection proj;
  // Selects the outline vertices of every view at z (and the IoU of every view when `iou`).
  const auto select = [&](const VecX<double>& z, std::vector<double>* iou) {
    points.clear();
    if (iou) iou->clear();
    for (std::size_t fi = 0; fi < frames.size(); ++fi) {
      vertices_at(fi, z);
      for (std::size_t vi = 0; vi < frames[fi].views.size(); ++vi) {
        const auto& view = frames[fi].views[vi];
        select_outline(*view.camera, verts, m.faces, edges, o.outline_band, static_cast<index_t>(fi), static_cast<index_t>(vi),
                          proj, mark, points);
        if (iou) iou->push_back(mask_iou(proj.mask, *view.mask));
      }
    }
  };

  optim::lm_workspace lws;
  VecX<double> z = res.z;
  bool converged = false;
  std::vector<outline_point> previous;
  for (int it = 0; it < o.outer_iterations; ++it) {
    select(z, nullptr);
    ++res.selections;
    if (points.empty()) return res;
    if (points == previous) {  // the same problem again: its solution is z
      converged = true;
      break;
    }
    previous = points;
    const D::problem<C> prob(frames, affine, sdf, first_view, points, o, n);
    VecX<double> z_new = z;
    const auto summary = optim::levenberg_marquardt(prob, z_new, lws, o.lm);
    if (summary.status == optim::lm_status::not_finite || summary.status == optim::lm_status::evaluation_failed ||
        !z_new.allFinite()) {
      res.status = silhouette_fit_status::solve_failed;
      return res;
    }
    const double dz = (z_new - z).cwiseAbs().maxCoeff();
    z = z_new;
    if (dz <= o.z_tolerance) {
      converged = true;
      break;
    }
  }
  res.z = z;
  res.beta = beta0 + B * z;
  select(z, &res.iou);
  res.outline_points = static_cast<index_t>(points.size());
  if (!points.empty()) {
    double sum = 0;
    index_t current = -1;
    for (const auto& p : points) {  // frame-major order: each frame's vertices computed once
      if (p.frame != current) vertices_at(static_cast<std::size_t>(current = p.frame), z);
      const auto& view = frames[static_cast<std::size_t>(p.frame)].views[static_cast<std::size_t>(p.view)];
      const Vec2<double> q =
          view.camera->project(Vec3<double>(verts.row(p.vertex).transpose()).template cast<typename C::scalar_type>())
              .template cast<double>();
      const double e =
          sdf[static_cast<std::size_t>(first_view[static_cast<std::size_t>(p.frame)] + p.view)].sample(q.x(), q.y()) -
          p.model_sdf;
      sum += e * e;
    }
    res.rms_outline_px = std::sqrt(sum / static_cast<double>(points.size()));
  }
  res.status = points.empty() ? silhouette_fit_status::no_outline
               : converged    ? silhouette_fit_status::ok
                              : silhouette_fit_status::not_converged;
  return res;
}

}  // namespace mbk::body
