#pragma once
// Bundle adjustment without Ceres (core: Eigen only): sparse Levenberg-Marquardt on the problem of
// calibration/bundle_adjustment_problem.hpp, with the points eliminated by the Schur complement.
//
// Normal equations of one iteration, cameras c and points p (Triggs et al. 2000, section 6.1;
// Hartley & Zisserman, appendix A6.3):
//   [U + lambda D_U   W             ] [dc]   [-g_c]
//   [W^T              V + lambda D_V] [dp] = [-g_p]
// V is block diagonal (one 3x3 block per point), so
//   S dc = -g_c + W V^-1 g_p,  S = U - W V^-1 W^T     (the reduced camera system, dense and small)
//   dp_i = V_i^-1 (-g_p,i - sum_o W_o^T dc_j(o))
// and an iteration costs O(observations + sum_i k_i^2 + C^3) for k_i cameras seeing point i and C
// camera parameters. D is Marquardt's diagonal scaling, lambda follows Nielsen's rule (shared with
// optim::levenberg_marquardt); the robust loss enters as the IRLS weight sqrt(rho'(s)) of each
// observation (optim/robust_loss.hpp).
//
// Parameters of a camera (the active ones, by option): a rotation increment d (the pose is updated
// as R <- exp([d]x) R, so the Jacobian of R X is -[R X]x: no singularity at any rotation), the
// translation, fx fy cx cy, and the Brown-Conrady coefficients k1 k2 p1 p2 [k3]. Jacobians are
// analytic through the chain pixel <- distorted <- normalised <- camera frame <- world:
//   du/dxd = [fx skew; 0 fy],  dxn/dXc = [1/z 0 -x/z^2; 0 1/z -y/z^2],  dXc/dX = R,
// and the distortion derivatives of distortion.hpp's model, written out below.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "mbk/calibration/bundle_adjustment_problem.hpp"
#include "mbk/camera/rodrigues.hpp"
#include "mbk/core/result.hpp"

namespace mbk::calibration {

namespace detail {

/// Full parameter vector of a camera: rotation increment (3), t (3), fx fy cx cy, k1 k2 p1 p2 k3.
inline constexpr int camera_parameters = 15;
using camera_jacobian = Eigen::Matrix<double, 2, camera_parameters>;

/// A camera in the solver's parametrisation.
struct ba_camera {
  Mat3<double> R = Mat3<double>::Identity();
  Vec3<double> t = Vec3<double>::Zero();
  camera_intrinsics<double> K;
  lens_distortion<double> D;
  std::vector<int> active;  ///< indices into the full parameter vector, increasing
  index_t offset = 0;       ///< of the active parameters in the reduced camera vector
};

/// The solver's parametrisation of a camera (no active parameters yet).
[[nodiscard]] inline ba_camera to_ba_camera(const Camera& camera) {
  ba_camera c;
  c.R = camera.rotation();
  c.t = camera.translation();
  c.K = camera.intrinsics();
  c.D = camera.distortion();
  return c;
}

/// Pixel of X and, when Jc / Jp are given, its Jacobians with respect to the full camera parameters
/// and to X. False when X is not in front of the camera.
inline bool project_with_jacobians(const ba_camera& c, const Vec3<double>& X, Vec2<double>& u, camera_jacobian* Jc,
                                   Eigen::Matrix<double, 2, 3>* Jp) {
  const Vec3<double> RX = c.R * X;
  const Vec3<double> Xc = RX + c.t;
  if (!(Xc.z() > 0)) return false;
  const double iz = 1.0 / Xc.z();
  const double x = Xc.x() * iz, y = Xc.y() * iz;
  const auto& k = c.D.coeffs;  // k1 k2 p1 p2 k3
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  const double xy = x * y;
  const double xd = x * radial + 2.0 * k[2] * xy + k[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * xy;
  u = Vec2<double>(c.K.fx * xd + c.K.skew * yd + c.K.cx, c.K.fy * yd + c.K.cy);
  if (!Jc && !Jp) return true;

  const double dradial = k[0] + r2 * (2.0 * k[1] + 3.0 * r2 * k[4]);  // d radial / d r2
  Eigen::Matrix2d dxd_dxn;
  dxd_dxn(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * k[2] * y + 6.0 * k[3] * x;
  dxd_dxn(0, 1) = 2.0 * xy * dradial + 2.0 * k[2] * x + 2.0 * k[3] * y;
  dxd_dxn(1, 0) = dxd_dxn(0, 1);
  dxd_dxn(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * k[2] * y + 2.0 * k[3] * x;
  Eigen::Matrix2d du_dxd;
  du_dxd << c.K.fx, c.K.skew, 0.0, c.K.fy;
  Eigen::Matrix<double, 2, 3> dxn_dXc;
  dxn_dXc << iz, 0.0, -x * iz, 0.0, iz, -y * iz;
  const Eigen::Matrix<double, 2, 3> A = du_dxd * dxd_dxn * dxn_dXc;  // du / dXc
  if (Jp) *Jp = A * c.R;
  if (Jc) {
    Jc->block<2, 3>(0, 0) = -A * skew<double>(RX);
    Jc->block<2, 3>(0, 3) = A;
    Jc->col(6) << xd, 0.0;
    Jc->col(7) << 0.0, yd;
    Jc->col(8) << 1.0, 0.0;
    Jc->col(9) << 0.0, 1.0;
    Eigen::Matrix<double, 2, 5> dxd_dk;
    dxd_dk << x * r2, x * r2 * r2, 2.0 * xy, r2 + 2.0 * x * x, x * r2 * r2 * r2,  //
        y * r2, y * r2 * r2, r2 + 2.0 * y * y, 2.0 * xy, y * r2 * r2 * r2;
    Jc->block<2, 5>(0, 10) = du_dxd * dxd_dk;
  }
  return true;
}

/// Adds the active parameters' increment dc (at the camera's offset) to the camera.
inline void apply_camera_step(ba_camera& c, const VecX<double>& dc) {
  Vec3<double> d = Vec3<double>::Zero();
  bool rotated = false;
  for (std::size_t a = 0; a < c.active.size(); ++a) {
    const int p = c.active[a];
    const double v = dc[c.offset + static_cast<index_t>(a)];
    if (p < 3) {
      d[p] = v;
      rotated = true;
    } else if (p < 6) {
      c.t[p - 3] += v;
    } else if (p == 6) {
      c.K.fx += v;
    } else if (p == 7) {
      c.K.fy += v;
    } else if (p == 8) {
      c.K.cx += v;
    } else if (p == 9) {
      c.K.cy += v;
    } else {
      c.D.coeffs[static_cast<std::size_t>(p - 10)] += v;
    }
  }
  if (rotated) c.R = rodrigues_to_matrix<double>(d) * c.R;
}

}  // namespace detail

/// Refines `cameras` and `points` (rows = point indices of the observations; non-finite rows are
/// points to leave out) in place from the observations; on failure neither is changed. Throws
/// mbk::invalid_argument for out-of-range indices, negative weights or fisheye cameras.
inline result<bundle_adjustment_report, bundle_adjustment_status> bundle_adjust(CameraSet& cameras, RowsX3<double>& points,
                                                                                std::span<const observation> obs,
                                                                                const bundle_adjustment_options& opt = {}) {
  using detail::camera_jacobian;
  using detail::camera_parameters;
  result<bundle_adjustment_report, bundle_adjustment_status> out;
  bundle_adjustment_report& rep = out.value;
  const bundle_adjustment_setup setup = begin_bundle_adjustment(cameras, points, obs, opt, rep);
  const std::vector<std::size_t>& used = setup.used;
  if (used.empty()) {
    out.status = bundle_adjustment_status::too_few_observations;
    return out;
  }

  // Cameras in the solver's parametrisation, with their active parameters.
  const std::size_t nc = cameras.size();
  std::vector<detail::ba_camera> cams(nc);
  index_t camera_unknowns = 0;
  for (std::size_t j = 0; j < nc; ++j) {
    detail::ba_camera& c = cams[j];
    c = detail::to_ba_camera(cameras[j]);
    if (opt.refine_extrinsics && static_cast<index_t>(j) != opt.reference_camera)
      for (int p = 0; p < 6; ++p) c.active.push_back(p);
    if (opt.refine_intrinsics)
      for (int p = 6; p < 10; ++p) c.active.push_back(p);
    if (opt.refine_distortion)
      for (int p = 0; p < c.D.count; ++p) c.active.push_back(10 + p);
    c.offset = camera_unknowns;
    camera_unknowns += static_cast<index_t>(c.active.size());
  }

  // Used points, compacted, and their observations grouped by point (CSR).
  std::vector<index_t> compact(static_cast<std::size_t>(points.rows()), -1);
  std::vector<index_t> point_row;  // compact -> row of `points`
  for (std::size_t k : used)
    if (compact[static_cast<std::size_t>(obs[k].point)] < 0) {
      compact[static_cast<std::size_t>(obs[k].point)] = static_cast<index_t>(point_row.size());
      point_row.push_back(obs[k].point);
    }
  const std::size_t np = point_row.size(), no = used.size();
  std::vector<index_t> first(np + 1, 0);
  for (std::size_t k : used) ++first[static_cast<std::size_t>(compact[static_cast<std::size_t>(obs[k].point)]) + 1];
  for (std::size_t i = 0; i < np; ++i) first[i + 1] += first[i];
  std::vector<std::size_t> by_point(no);  // observation indices into obs, grouped by point
  {
    std::vector<index_t> fill(first.begin(), first.end() - 1);
    for (std::size_t k : used) by_point[static_cast<std::size_t>(fill[static_cast<std::size_t>(compact[static_cast<std::size_t>(obs[k].point)])]++)] = k;
  }
  std::vector<Vec3<double>> X(np), X_trial(np);
  for (std::size_t i = 0; i < np; ++i) X[i] = points.row(point_row[i]).transpose();

  // Per-observation linearisation (in by_point order) and the blocks of the normal equations.
  std::vector<camera_jacobian> Jc(no);
  std::vector<Eigen::Matrix<double, 2, 3>> Jp(no);
  std::vector<Vec2<double>> r(no);
  std::vector<Eigen::Matrix<double, camera_parameters, 3>> W(no);
  std::vector<Mat3<double>> V(np), Vinv(np);
  std::vector<Vec3<double>> gp(np), dp(np);
  MatX<double> U(camera_unknowns, camera_unknowns), S(camera_unknowns, camera_unknowns);
  VecX<double> gc(camera_unknowns), rhs(camera_unknowns), dc(camera_unknowns), diagU(camera_unknowns);
  Eigen::LDLT<MatX<double>> ldlt(camera_unknowns);
  std::vector<detail::ba_camera> cams_trial = cams;

  // Cost (1/2 sum rho) at (cs, P); with linearise, also r, Jc, Jp scaled by w sqrt(rho').
  auto evaluate = [&](const std::vector<detail::ba_camera>& cs, const std::vector<Vec3<double>>& P, bool linearise) {
    double cost = 0;
    for (std::size_t i = 0; i < np; ++i)
      for (index_t q = first[i]; q < first[i + 1]; ++q) {
        const auto o = static_cast<std::size_t>(q);
        const observation& ob = obs[by_point[o]];
        const detail::ba_camera& c = cs[static_cast<std::size_t>(ob.camera)];
        Vec2<double> u;
        if (!detail::project_with_jacobians(c, P[i], u, linearise ? &Jc[o] : nullptr, linearise ? &Jp[o] : nullptr))
          return std::numeric_limits<double>::infinity();
        const Vec2<double> res = ob.weight * (u - ob.pixel);
        const double s = res.squaredNorm();
        cost += 0.5 * opt.loss.value(s);
        if (linearise) {
          const double f = ob.weight * std::sqrt(opt.loss.derivative(s));
          r[o] = std::sqrt(opt.loss.derivative(s)) * res;
          Jc[o] *= f;
          Jp[o] *= f;
        }
      }
    return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
  };
  auto active_columns = [&](std::size_t o, const detail::ba_camera& c) {
    Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, camera_parameters> J(2, static_cast<index_t>(c.active.size()));
    for (std::size_t a = 0; a < c.active.size(); ++a) J.col(static_cast<index_t>(a)) = Jc[o].col(c.active[a]);
    return J;
  };
  // U, gc, V, gp, W from the current linearisation.
  auto build_normal_equations = [&]() {
    U.setZero();
    gc.setZero();
    for (std::size_t i = 0; i < np; ++i) {
      V[i].setZero();
      gp[i].setZero();
      for (index_t q = first[i]; q < first[i + 1]; ++q) {
        const auto o = static_cast<std::size_t>(q);
        const detail::ba_camera& c = cams[static_cast<std::size_t>(obs[by_point[o]].camera)];
        const auto n = static_cast<index_t>(c.active.size());
        if (opt.refine_points) {
          V[i].noalias() += Jp[o].transpose() * Jp[o];
          gp[i].noalias() += Jp[o].transpose() * r[o];
        }
        if (n == 0) continue;
        const auto J = active_columns(o, c);
        U.block(c.offset, c.offset, n, n).noalias() += J.transpose() * J;
        gc.segment(c.offset, n).noalias() += J.transpose() * r[o];
        if (opt.refine_points) W[o].topRows(n).noalias() = J.transpose() * Jp[o];
      }
    }
    const double floor = camera_unknowns ? 1e-12 * std::max(1.0, U.diagonal().maxCoeff()) : 0.0;
    diagU = U.diagonal().cwiseMax(floor);
  };
  // Solves the damped system for (dc, dp); false when it is not positive definite.
  auto solve_step = [&](double lambda) {
    S = U;
    S.diagonal() += lambda * diagU;
    rhs = -gc;
    for (std::size_t i = 0; i < np; ++i) {
      if (!opt.refine_points) {
        dp[i].setZero();
        continue;
      }
      Mat3<double> Vd = V[i];
      const Vec3<double> dV = V[i].diagonal().cwiseMax(1e-12 * std::max(1.0, V[i].diagonal().maxCoeff()));
      Vd.diagonal() += lambda * dV;
      bool invertible = false;
      Vd.computeInverseWithCheck(Vinv[i], invertible);
      if (!invertible) return false;
      if (camera_unknowns == 0) continue;
      const Vec3<double> vg = Vinv[i] * gp[i];
      for (index_t a = first[i]; a < first[i + 1]; ++a) {
        const auto oa = static_cast<std::size_t>(a);
        const detail::ba_camera& ca = cams[static_cast<std::size_t>(obs[by_point[oa]].camera)];
        const auto na = static_cast<index_t>(ca.active.size());
        if (na == 0) continue;
        rhs.segment(ca.offset, na).noalias() += W[oa].topRows(na) * vg;
        const Eigen::Matrix<double, camera_parameters, 3> WV = W[oa] * Vinv[i];  // rows below na unused
        for (index_t b = first[i]; b < first[i + 1]; ++b) {
          const auto ob = static_cast<std::size_t>(b);
          const detail::ba_camera& cb = cams[static_cast<std::size_t>(obs[by_point[ob]].camera)];
          const auto nb = static_cast<index_t>(cb.active.size());
          if (nb == 0) continue;
          S.block(ca.offset, cb.offset, na, nb).noalias() -= WV.topRows(na) * W[ob].topRows(nb).transpose();
        }
      }
    }
    if (camera_unknowns) {
      ldlt.compute(S);
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return false;
      dc = ldlt.solve(rhs);
      if (!dc.allFinite()) return false;
    }
    if (opt.refine_points)
      for (std::size_t i = 0; i < np; ++i) {
        Vec3<double> b = -gp[i];
        for (index_t a = first[i]; a < first[i + 1]; ++a) {
          const auto oa = static_cast<std::size_t>(a);
          const detail::ba_camera& ca = cams[static_cast<std::size_t>(obs[by_point[oa]].camera)];
          const auto na = static_cast<index_t>(ca.active.size());
          if (na) b.noalias() -= W[oa].topRows(na).transpose() * dc.segment(ca.offset, na);
        }
        dp[i] = Vinv[i] * b;
      }
    return true;
  };
  // Infinity norm of the gradient J^T r.
  auto gradient_norm = [&]() {
    double g = camera_unknowns ? gc.cwiseAbs().maxCoeff() : 0.0;
    if (opt.refine_points)
      for (const Vec3<double>& v : gp) g = std::max(g, v.cwiseAbs().maxCoeff());
    return g;
  };
  // |x| over the additive parameters, for the relative step test.
  auto state_norm = [&]() {
    double s2 = 0;
    for (const Vec3<double>& p : X) s2 += p.squaredNorm();
    for (const detail::ba_camera& c : cams) s2 += c.t.squaredNorm();
    return std::sqrt(s2);
  };

  optim::lm_summary& sum = rep.solver;
  double cost = evaluate(cams, X, true);
  ++sum.evaluations;
  sum.initial_cost = cost;
  if (!std::isfinite(cost)) {
    sum.status = optim::lm_status::not_finite;
    out.status = bundle_adjustment_status::solver_failed;
    return out;
  }
  build_normal_equations();
  optim::nielsen_damping damping{opt.solver.initial_lambda};
  sum.status = optim::lm_status::max_iterations;
  for (int it = 0; it < opt.solver.max_iterations; ++it) {
    sum.gradient_norm = gradient_norm();
    if (sum.gradient_norm <= opt.solver.gradient_tolerance) {
      sum.status = optim::lm_status::ok;
      break;
    }
    ++sum.iterations;
    if (!solve_step(damping.lambda)) {
      if (!damping.reject()) {
        sum.status = optim::lm_status::stalled;
        break;
      }
      continue;
    }
    // Predicted decrease of the Gauss-Newton model: -h^T g - 1/2 |J h|^2.
    double hg = camera_unknowns ? dc.dot(gc) : 0.0, Jh2 = 0, h2 = camera_unknowns ? dc.squaredNorm() : 0.0;
    for (std::size_t i = 0; i < np; ++i) {
      if (opt.refine_points) {
        hg += dp[i].dot(gp[i]);
        h2 += dp[i].squaredNorm();
      }
      for (index_t q = first[i]; q < first[i + 1]; ++q) {
        const auto o = static_cast<std::size_t>(q);
        const detail::ba_camera& c = cams[static_cast<std::size_t>(obs[by_point[o]].camera)];
        Vec2<double> Jh = opt.refine_points ? Vec2<double>(Jp[o] * dp[i]) : Vec2<double>::Zero();
        if (!c.active.empty())
          Jh.noalias() += active_columns(o, c) * dc.segment(c.offset, static_cast<index_t>(c.active.size()));
        Jh2 += Jh.squaredNorm();
      }
    }
    const double x_norm = state_norm();
    if (std::sqrt(h2) <= opt.solver.step_tolerance * (x_norm + opt.solver.step_tolerance)) {
      sum.status = optim::lm_status::ok;
      break;
    }
    const double predicted = -hg - 0.5 * Jh2;
    for (std::size_t j = 0; j < nc; ++j) {
      cams_trial[j].R = cams[j].R;
      cams_trial[j].t = cams[j].t;
      cams_trial[j].K = cams[j].K;
      cams_trial[j].D = cams[j].D;
      if (!cams[j].active.empty()) detail::apply_camera_step(cams_trial[j], dc);
    }
    for (std::size_t i = 0; i < np; ++i) X_trial[i] = X[i] + dp[i];
    ++sum.evaluations;
    const double trial = evaluate(cams_trial, X_trial, false);
    if (trial < cost && predicted > 0) {
      const double rho = (cost - trial) / predicted, decrease = cost - trial;
      for (std::size_t j = 0; j < nc; ++j) {
        cams[j].R = cams_trial[j].R;
        cams[j].t = cams_trial[j].t;
        cams[j].K = cams_trial[j].K;
        cams[j].D = cams_trial[j].D;
      }
      X.swap(X_trial);
      cost = evaluate(cams, X, true);
      ++sum.evaluations;
      build_normal_equations();
      damping.accept(rho);
      if (decrease <= opt.solver.cost_tolerance * cost) {
        sum.status = optim::lm_status::ok;
        break;
      }
    } else if (!damping.reject()) {
      sum.status = optim::lm_status::stalled;
      break;
    }
  }
  sum.final_cost = cost;
  sum.gradient_norm = gradient_norm();

  // Write back, restore the scale, report.
  for (std::size_t j = 0; j < nc; ++j) {
    Camera& cam = cameras[j];
    cam.set_intrinsics(cams[j].K);
    cam.set_distortion(cams[j].D);
    if (std::find(cams[j].active.begin(), cams[j].active.end(), 0) == cams[j].active.end()) continue;  // pose held
    // The log map of the re-orthonormalised rotation (repeated exp updates drift off SO(3) by
    // rounding only; the SVD projection removes it).
    const Eigen::JacobiSVD<Mat3<double>> svd(cams[j].R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    cam.set_pose(matrix_to_rodrigues<double>(Mat3<double>(svd.matrixU() * svd.matrixV().transpose())), cams[j].t);
  }
  for (std::size_t i = 0; i < np; ++i) points.row(point_row[i]) = X[i].transpose();
  end_bundle_adjustment(cameras, points, obs, opt, setup, rep);
  return out;
}

}  // namespace mbk::calibration
