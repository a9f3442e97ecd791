// Fitting body models to 2D keypoints through calibrated cameras (body/fit_2d.hpp): the pixel
// residuals' Jacobian (camera x body x robust loss) against finite differences; recovery of a
// known shape, poses and translations of the procedural body from BODY_25B detections made by
// projecting the same model through 2-4 cameras of the method's rig (with lens distortion),
// noise-free (tight) and with pixel noise (stated tolerance), from the neutral body; keypoints
// seen by one camera only; missing detections (NaN, zero or low confidence) skipped, never 0.
#include <catch2/catch.hpp>

#include <random>

#include "body_test_support.hpp"
#include "mbk/body/fit_2d.hpp"
#include "mbk/body/synthetic_model.hpp"
#include "mbk/synth/camera_rig.hpp"

using namespace mbk;
using namespace mbk::body;
using namespace mbk::test;

namespace {
/// The rig's cameras `first`, `first + 1`, ... (`count` of them, wrapping).
CameraSet rig_subset(const CameraSet& all, std::size_t first, std::size_t count) {
  CameraSet out;
  for (std::size_t i = 0; i < count; ++i) out.add(all[(first + i) % all.size()]);
  return out;
}
/// A standing pose: observable_pose's joints with the root turned about the vertical by any
/// angle and tilted by up to 0.25 rad, so that the body stays in front of every camera.
VecX<double> standing_pose(const body_model<double>& m, std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-1, 1);
  VecX<double> theta = observable_pose(m, rng, amplitude);
  theta.head<3>() = Vec3<double>(0.25 * u(rng), 0.25 * u(rng), M_PI * u(rng));
  return theta;
}
/// Detections (confidence `confidence`) of 3D keypoints y (frames x 3N) in every camera, with
/// N(0, noise_px) pixel noise.
Keypoints2D detect(const CameraSet& cams, const std::vector<std::string>& names, const MatXRowMajor<double>& y,
                   double confidence, double noise_px, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Keypoints2D kp(cams.names(), names, y.rows());
  for (index_t c = 0; c < kp.cameras(); ++c)
    for (index_t f = 0; f < y.rows(); ++f)
      for (index_t k = 0; k < kp.keypoints(); ++k) {
        const Vec3<double> X = y.row(f).segment<3>(3 * k).transpose();
        if (!X.allFinite()) continue;
        const Vec2<double> q = cams[static_cast<std::size_t>(c)].project(X);
        kp.at(c, f, k) << q.x() + noise_px * n(rng), q.y() + noise_px * n(rng), confidence;
      }
  return kp;
}
struct scene {
  VecX<double> beta;
  MatXRowMajor<double> thetas;
  RowsX3<double> t;
  MatXRowMajor<double> y;  ///< 3D keypoints, frames x 75
};
scene random_scene(const std::vector<keypoint_binding>& bindings, index_t frames, std::mt19937& rng) {
  const auto& m = procedural();
  std::uniform_real_distribution<double> u(-1, 1);
  scene s;
  s.beta = procedural_beta({1.70 + 0.15 * u(rng), 0.0, 0.8 * u(rng)});
  s.thetas.resize(frames, 3 * m.joints());
  s.t.resize(frames, 3);
  for (index_t f = 0; f < frames; ++f) {
    s.thetas.row(f) = standing_pose(m, rng, 0.4).transpose();
    s.t.row(f) << 0.3 * u(rng), 0.3 * u(rng), 0.02 * u(rng);
  }
  s.y = keypoints_of(m, bindings, 25, s.beta, s.thetas, s.t);
  return s;
}
std::vector<keypoint_binding> body_25b_bindings() {
  const auto names = body_25b_names();
  return bind_keypoints(procedural(), std::span<const std::string>(names), std::span(body_25b_on_procedural));
}
double root_rotation_error(const scene& s, const fit_result& r, index_t f) {
  const Mat3<double> Rt = rodrigues_to_matrix<double>(s.thetas.row(f).head<3>().transpose());
  const Mat3<double> Re = rodrigues_to_matrix<double>(r.thetas.row(f).head<3>().transpose());
  return (Rt - Re).norm();
}
}  // namespace

TEST_CASE("Pixel-fit residual Jacobian (camera, body and robust loss) matches central differences", "[body][fit2d]") {
  // Property: d(residual)/d(params) = dr/de x d(pixel)/d(point) x d(point)/d(params) equals
  // central differences of the residuals, for every loss, with distorted cameras, joints and
  // landmark vertices, and rows of missing / zero / low-confidence detections exactly 0.
  const auto seed = GENERATE(take(5, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  synthetic_model_sizes n;
  n.vertices = 60;
  n.joints = 6;
  n.shape = 4;
  const auto m = make_synthetic_model<double>(n, seed);
  std::vector<keypoint_binding> bindings;
  for (index_t k = 0; k < m.joints(); ++k) bindings.push_back({k, true, k, 1.0});
  for (index_t v = 0; v < 4; ++v) bindings.push_back({m.joints() + v, false, 7 * v + 3, 0.7});
  const index_t N = m.joints() + 4;
  synth::camera_rig_options ro;
  ro.facing_distance = ro.lateral_distance = 8.0;  // far enough for any point of the random model
  const CameraSet cams = synth::method_camera_rig(ro);
  std::vector<std::string> names;
  for (index_t k = 0; k < N; ++k) names.push_back("k" + std::to_string(k));
  std::uniform_real_distribution<double> u(-1, 1);
  Keypoints2D kp(cams.names(), names, 2);
  for (index_t c = 0; c < 4; ++c)
    for (index_t f = 0; f < 2; ++f)
      for (index_t k = 0; k < N; ++k) kp.at(c, f, k) << 960 + 300 * u(rng), 540 + 300 * u(rng), 0.5 + 0.5 * std::abs(u(rng));
  kp.at(1, 1, 4) << std::nan(""), std::nan(""), std::nan("");  // missing
  kp.at(2, 0, 2).z() = 0.0;                                     // zero confidence
  kp.at(3, 1, 7).z() = 0.1;                                     // below the threshold
  std::vector<const Camera*> views;
  for (const auto& c : cams) views.push_back(&c);
  for (const auto loss : {robust_loss::none, robust_loss::huber, robust_loss::geman_mcclure}) {
    CAPTURE(static_cast<int>(loss));
    fit_options o;
    o.loss = loss;
    o.loss_scale = 150.0;  // pixels: residuals on each side of the Huber threshold
    o.pose_prior = 0.01;
    o.shape_prior = 0.02;
    const body::detail::pixel_term term(kp, views, 0.3, o.loss, o.loss_scale);
    body::detail::keypoint_fit_problem<double, body::detail::pixel_term> problem(m, bindings, term, o, {0, 1}, true, VecX<double>());
    VecX<double> x(problem.parameters());
    for (index_t i = 0; i < x.size(); ++i) x[i] = 0.4 * u(rng);
    for (index_t f = 0; f < 2; ++f)  // the body near the rig's aim point
      x.segment<3>(m.shape_parameters() + f * (3 * m.joints() + 3) + 3 * m.joints()) += Vec3<double>(0, 0, 0.95);
    VecX<double> r(problem.residuals()), rp(problem.residuals()), rm(problem.residuals());
    MatX<double> J(problem.residuals(), problem.parameters());
    REQUIRE(problem.evaluate(x, r, &J));
    // Rows of the skipped detections: frame f, binding k, camera c at f * (8 N + 3 (K - 1)) + 8 k + 2 c.
    const index_t frame_rows = 8 * N + 3 * (m.joints() - 1);
    for (const auto [f, k, c] : {std::array<index_t, 3>{1, 4, 1}, {0, 2, 2}, {1, 7, 3}}) {
      CAPTURE(f, k, c);
      const index_t row = f * frame_rows + 8 * k + 2 * c;
      CHECK(r.segment<2>(row).isZero(0.0));
      CHECK(J.middleRows(row, 2).isZero(0.0));
      CHECK(!r.segment<2>(row + (c == 0 ? 2 : -2)).isZero(0.0));  // a neighbouring view is used
    }
    double worst = 0, largest = 0;
    for (index_t i = 0; i < x.size(); ++i) {
      const double h = 1e-6;
      VecX<double> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      REQUIRE(problem.evaluate(xp, rp, nullptr));
      REQUIRE(problem.evaluate(xm, rm, nullptr));
      worst = std::max(worst, ((rp - rm) / (2 * h) - J.col(i)).cwiseAbs().maxCoeff());
      largest = std::max(largest, J.col(i).cwiseAbs().maxCoeff());
    }
    CAPTURE(largest);
    // Pixel derivatives reach ~1e3 px per unit; central differences with h = 1e-6 are good to
    // ~1e-7 relative there.
    CHECK(worst < 1e-6 * std::max(1.0, largest));
  }
}

TEST_CASE("Fitting the procedural body to noise-free 2D keypoints of 2-4 cameras recovers shape, poses and translations",
          "[body][fit2d]") {
  // Property: detections made by projecting the model's own keypoints through 2, 3 or 4 cameras
  // (distorted) are reproduced to a small fraction of a pixel, and the parameters they
  // determine (stature, sex proportions, root orientation, translation) are recovered, from the
  // neutral body (beta = 0, zero pose) and a rigid alignment to the triangulated keypoints.
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  const auto cameras = GENERATE(as<std::size_t>{}, 2, 3, 4);
  CAPTURE(seed, cameras);
  std::mt19937 rng(seed);
  const auto& m = procedural();
  const auto bindings = body_25b_bindings();
  REQUIRE(bindings.size() == 25);
  const CameraSet cams = rig_subset(synth::method_camera_rig(), seed % 4, cameras);
  const scene s = random_scene(bindings, 3, rng);
  const Keypoints2D kp = detect(cams, body_25b_names(), s.y, 0.9, 0.0, rng);
  fit_2d_options o;
  o.fit.loss = robust_loss::none;
  // Priors small enough to bias by micro-pixels, large enough to fix the directions no
  // keypoint sees (as the 3D test).
  o.fit.shape_prior = 1e-6;
  o.fit.pose_prior = 1e-6;
  const auto res = fit(m, bindings, cams, kp, o);
  CAPTURE(describe(res));
  REQUIRE((res.status == fit_status::ok || res.status == fit_status::not_converged));
  const auto est = procedural_shape_of(res.beta).shape;
  const auto truth = procedural_shape_of(s.beta).shape;
  // Stated tolerances: one pixel is ~4 mm at these distances; the 3D test's bounds in pixels.
  CHECK(std::abs(est.stature - truth.stature) < 2e-4);
  CHECK(std::abs(est.sex - truth.sex) < 5e-3);
  CHECK(res.residuals.maxCoeff() < 0.05);  // RMS pixel distance per keypoint
  for (index_t f = 0; f < 3; ++f) {
    CAPTURE(f);
    CHECK(root_rotation_error(s, res, f) < 1e-2);
    CHECK((res.translations.row(f) - s.t.row(f)).norm() < 2e-3);
  }
}

TEST_CASE("Fitting 2D keypoints with 2 px noise: stature within 1.5 cm, translation within 2 cm, residuals near the noise",
          "[body][fit2d]") {
  // Property (stated tolerance): with N(0, 2 px) noise per pixel coordinate in all 4 cameras
  // (about 8 mm at the subject), the Huber fit over 8 frames finds the stature within 1.5 cm,
  // each frame's translation within 2 cm and leaves an RMS reprojection distance below 3 px (the
  // noise alone gives ~2.8 px per detection, less after the fit absorbs part of it).
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto& m = procedural();
  const auto bindings = body_25b_bindings();
  const CameraSet cams = synth::method_camera_rig();
  const scene s = random_scene(bindings, 8, rng);
  const Keypoints2D kp = detect(cams, body_25b_names(), s.y, 0.8, 2.0, rng);
  const auto res = fit(m, bindings, cams, kp);
  CAPTURE(describe(res));
  REQUIRE((res.status == fit_status::ok || res.status == fit_status::not_converged));
  const auto est = procedural_shape_of(res.beta).shape;
  const auto truth = procedural_shape_of(s.beta).shape;
  CAPTURE(est.stature, truth.stature);
  CHECK(std::abs(est.stature - truth.stature) < 0.015);
  double sum = 0;
  int count = 0;
  for (index_t f = 0; f < 8; ++f) {
    CAPTURE(f);
    CHECK((res.translations.row(f) - s.t.row(f)).norm() < 0.02);
    for (index_t k = 0; k < 25; ++k) {
      REQUIRE(std::isfinite(res.residuals(f, k)));
      sum += res.residuals(f, k) * res.residuals(f, k);
      ++count;
    }
  }
  CAPTURE(std::sqrt(sum / count));
  CHECK(std::sqrt(sum / count) < 3.0);
}

TEST_CASE("2D fitting uses keypoints seen by one camera and skips missing, zero- and low-confidence detections",
          "[body][fit2d]") {
  // Property: a keypoint seen by one camera only still pulls the fit (its single-view residual
  // is reproduced), and detections that are NaN or whose confidence is 0 or below the threshold
  // are skipped, never read as pixel 0: they carry garbage pixels here, and the fit is still
  // exact. A keypoint missing in every camera has a NaN residual.
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto& m = procedural();
  const auto bindings = body_25b_bindings();
  const CameraSet cams = rig_subset(synth::method_camera_rig(), 0, 3);
  const scene s = random_scene(bindings, 2, rng);
  Keypoints2D kp = detect(cams, body_25b_names(), s.y, 0.9, 0.0, rng);
  const index_t one_view = *kp.keypoint_index("LWrist"), gone = *kp.keypoint_index("REar");
  const index_t zero_conf = *kp.keypoint_index("RKnee"), low_conf = *kp.keypoint_index("LElbow");
  for (index_t f = 0; f < 2; ++f) {
    for (index_t c = 1; c < 3; ++c) kp.at(c, f, one_view) << std::nan(""), std::nan(""), std::nan("");
    for (index_t c = 0; c < 3; ++c) kp.at(c, f, gone) << std::nan(""), std::nan(""), std::nan("");
    kp.at(0, f, zero_conf) << 0.0, 0.0, 0.0;       // confidence 0 at pixel (0, 0)
    kp.at(2, f, low_conf) << 5000.0, -300.0, 0.2;  // below the 0.3 threshold, far off
  }
  fit_2d_options o;
  o.fit.loss = robust_loss::none;
  o.fit.shape_prior = 1e-6;
  o.fit.pose_prior = 1e-6;
  const auto res = fit(m, bindings, cams, kp, o);
  CAPTURE(describe(res));
  REQUIRE((res.status == fit_status::ok || res.status == fit_status::not_converged));
  for (index_t f = 0; f < 2; ++f) {
    CAPTURE(f);
    CHECK(std::isnan(res.residuals(f, gone)));
    CHECK(res.residuals(f, one_view) < 0.05);
    CHECK(res.residuals(f, zero_conf) < 0.05);
    CHECK(res.residuals(f, low_conf) < 0.05);
    CHECK(res.residuals.row(f).unaryExpr([](double v) { return std::isnan(v) ? 0.0 : v; }).maxCoeff() < 0.05);
    CHECK((res.translations.row(f) - s.t.row(f)).norm() < 2e-3);
  }
  CHECK(std::abs(procedural_shape_of(res.beta).shape.stature - procedural_shape_of(s.beta).shape.stature) < 2e-4);
}

TEST_CASE("2D fitting reports no data and rejects unknown cameras", "[body][fit2d]") {
  // Property: frames with no usable detection are not fitted (no_data, NaN rows); a detection
  // camera missing from the calibration is an mbk::invalid_argument.
  const auto& m = procedural();
  const auto bindings = body_25b_bindings();
  const CameraSet cams = synth::method_camera_rig();
  Keypoints2D kp(cams.names(), body_25b_names(), 2);  // all NaN
  const auto res = fit(m, bindings, cams, kp);
  CHECK(res.status == fit_status::no_data);
  CHECK(std::isnan(res.thetas(0, 0)));
  CHECK(std::isnan(res.residuals(1, 3)));
  Keypoints2D other({"cam01", "elsewhere"}, body_25b_names(), 1);
  CHECK_THROWS_AS(fit(m, bindings, cams, other), mbk::invalid_argument);
}

TEST_CASE("Simulated detections of the bootstrap: projections of the model points plus pixel noise, antithetic",
          "[body][fit2d]") {
  // Properties of pixel_term::simulated: with sigma 0 every usable detection is the projection
  // of its model point (reprojection distance 0); draws with +sigma and -sigma from one
  // generator state are mirror images about it, with the requested spread; detections under
  // the confidence threshold stay unusable.
  std::mt19937 rng(21);
  const auto& m = procedural();
  const auto bindings = body_25b_bindings();
  const CameraSet cams = synth::method_camera_rig();
  const scene s = random_scene(bindings, 2, rng);
  Keypoints2D kp = detect(cams, body_25b_names(), s.y, 0.8, 2.0, rng);
  kp.at(1, 0, 3).z() = 0.1;  // under the 0.3 threshold
  std::vector<const Camera*> views;
  for (std::size_t c = 0; c < cams.size(); ++c) views.push_back(&cams[c]);
  const body::detail::pixel_term term(kp, views, 0.3, robust_loss::none, 1.0);
  // Model points: the scene's own keypoints displaced by a few centimetres.
  std::vector<RowsX3<double>> points;
  for (index_t f = 0; f < 2; ++f) {
    RowsX3<double> p(static_cast<index_t>(bindings.size()), 3);
    for (std::size_t j = 0; j < bindings.size(); ++j)
      p.row(static_cast<index_t>(j)) = s.y.row(f).segment<3>(3 * bindings[j].keypoint) + RowsX3<double>::Constant(1, 3, 0.03);
    points.push_back(p);
  }
  const std::vector<index_t> frames{0, 1};
  const auto [exact, plus, minus] = simulate_three(term, bindings, frames, points, 1.5, 9);
  double worst_exact = 0, spread = 0, mirror_gap = 0;
  int n = 0;
  for_each_binding(term, bindings, frames, points, [&](index_t f, const keypoint_binding& b, const Vec3<double>& p, bool seen) {
    if (!seen) return;
    worst_exact = std::max(worst_exact, exact.distance(f, b, p));
    // distance() is the RMS over the views: the mirrored draws are equally far from p.
    mirror_gap = std::max(mirror_gap, std::abs(plus.distance(f, b, p) - minus.distance(f, b, p)));
    spread += std::pow(plus.distance(f, b, p), 2);
    n += 2;
  });
  CHECK(worst_exact < 1e-9);
  CHECK(mirror_gap < 1e-9);
  CHECK(std::abs(std::sqrt(spread / n) / 1.5 - 1) < 0.2);  // ~100 keypoints x 4 views
  CHECK(!plus.usable(1, 0, 3));
  CHECK(plus.usable(0, 0, 3));
  (void)m;
}

TEST_CASE("The shape-bias correction through cameras: the pixel noise estimated, the stature shortened", "[body][fit2d]") {
  // Property (2D keypoints, 4 px noise in the method's 4 cameras, 8 frames): the bootstrap's
  // noise estimate is the true 4 px within 10 % (measured 3.83-4.01 px over 4 bodies), the bias
  // it removes lengthened the body by 0.1-1 cm (measured 0.34-0.41 cm), and the mean stature
  // error over two bodies falls (measured over 4 bodies: plain +0.28 .. +0.84 cm, corrected
  // -0.07 .. +0.51 cm).
  const auto seed = GENERATE(take(1, random(1u, 1000000u)));
  CAPTURE(seed);
  const auto& m = procedural();
  const auto bindings = body_25b_bindings();
  const CameraSet cams = synth::method_camera_rig();
  double plain_sum = 0, corrected_sum = 0;
  for (unsigned b = 0; b < 2; ++b) {
    std::mt19937 rng(seed + b);
    const scene s = random_scene(bindings, 8, rng);
    const Keypoints2D kp = detect(cams, body_25b_names(), s.y, 0.8, 4.0, rng);
    fit_2d_options o;
    const auto plain = fit(m, bindings, cams, kp, o);
    o.fit.shape_bias_draws = 4;
    const auto corrected = fit(m, bindings, cams, kp, o);
    const double truth = procedural_shape_of(s.beta).shape.stature;
    REQUIRE(corrected.shape_bias.size() == 4);
    CAPTURE(corrected.noise_sigma, corrected.shape_bias[0]);
    CHECK(std::abs(corrected.noise_sigma / 4.0 - 1) < 0.1);
    CHECK(corrected.shape_bias[0] > 0.001);
    CHECK(corrected.shape_bias[0] < 0.01);
    plain_sum += procedural_shape_of(plain.beta).shape.stature - truth;
    corrected_sum += procedural_shape_of(corrected.beta).shape.stature - truth;
  }
  CAPTURE(plain_sum / 2, corrected_sum / 2);
  CHECK(std::abs(corrected_sum) < std::abs(plain_sum));
}
