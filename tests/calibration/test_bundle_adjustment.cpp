// Bundle adjustment without Ceres (calibration/bundle_adjustment.hpp) and the robust losses:
// analytic Jacobians against central differences, recovery of known cameras from noisy
// observations with gross outliers, the gauge (reference pose fixed, scale kept), bad input, and
// the Pose2Sim demo's balancing trial (the Qualisys calibration's reprojection error goes down).
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "mbk/calibration/bundle_adjustment.hpp"
#include "mbk/io/calibration.hpp"
#include "mbk/io/pose_trial.hpp"
#include "mbk/io/trc.hpp"
#include "support/finite_diff.hpp"
#include "support/random.hpp"
#include "support/shared_data.hpp"

using namespace mbk;
using calibration::bundle_adjust;
using calibration::bundle_adjustment_options;
using calibration::bundle_adjustment_status;
using calibration::observation;

namespace {

/// A capture: cameras at about 4 m around a cube of points (side 2 * half_extent) at the origin,
/// every point seen by every camera.
struct scene {
  CameraSet cameras;
  RowsX3<double> points;
  std::vector<observation> obs;
  std::vector<bool> outlier;
};

scene make_scene(std::mt19937& rng, int n_cameras, int n_points, double noise_px, double outlier_fraction,
                 double half_extent = 0.5) {
  scene s;
  for (int j = 0; j < n_cameras; ++j) {
    Camera c = test::random_camera(rng, 4.0, true);
    c.set_name("cam" + std::to_string(j + 1));
    s.cameras.add(c);
  }
  s.points.resize(n_points, 3);
  for (int i = 0; i < n_points; ++i) s.points.row(i) = test::random_vector(rng, -half_extent, half_extent).transpose();
  std::normal_distribution<double> noise(0.0, noise_px);
  for (int j = 0; j < n_cameras; ++j)
    for (int i = 0; i < n_points; ++i) {
      observation o{j, i, s.cameras[static_cast<std::size_t>(j)].project(s.points.row(i).transpose()), 1.0};
      o.pixel += Vec2<double>(noise(rng), noise(rng));
      const bool out = test::uniform(rng, 0, 1) < outlier_fraction;
      if (out) o.pixel += Vec2<double>(test::uniform(rng, -80, 80), test::uniform(rng, -80, 80));
      s.obs.push_back(o);
      s.outlier.push_back(out);
    }
  return s;
}

/// Moves every camera but the first by about `angle` rad and `shift` m, every point by `shift`.
void perturb(std::mt19937& rng, CameraSet& cams, RowsX3<double>& points, double angle, double shift) {
  for (std::size_t j = 1; j < cams.size(); ++j) {
    const Vec3<double> d = test::random_vector(rng, -angle, angle);
    const Mat3<double> R = rodrigues_to_matrix<double>(d) * cams[j].rotation();
    cams[j].set_pose(matrix_to_rodrigues<double>(R), cams[j].translation() + test::random_vector(rng, -shift, shift));
  }
  for (index_t i = 0; i < points.rows(); ++i) points.row(i) += test::random_vector(rng, -shift, shift).transpose();
}

double rms_of_inliers(const scene& s, const CameraSet& cams, const RowsX3<double>& points) {
  double sum2 = 0;
  int n = 0;
  for (std::size_t k = 0; k < s.obs.size(); ++k)
    if (!s.outlier[k]) {
      const double e = cams[static_cast<std::size_t>(s.obs[k].camera)].reprojection_error(points.row(s.obs[k].point).transpose(),
                                                                                           s.obs[k].pixel);
      sum2 += e * e;
      ++n;
    }
  return std::sqrt(sum2 / n);
}

/// The bundle adjustment's cost 1/2 sum rho(|proj - q|^2) of every observation.
double robust_cost(const scene& s, const CameraSet& cams, const RowsX3<double>& points, const optim::robust_loss& loss) {
  double c = 0;
  for (const observation& o : s.obs) {
    const double e = cams[static_cast<std::size_t>(o.camera)].reprojection_error(points.row(o.point).transpose(), o.pixel);
    c += 0.5 * loss.value(e * e);
  }
  return c;
}

double rotation_angle(const Mat3<double>& A, const Mat3<double>& B) {
  return Eigen::AngleAxisd(A * B.transpose()).angle();
}

/// Largest rotation error and largest centre error (after scaling the estimate about camera 0 to
/// the truth's spread: the scale is not observable) of cameras 1.. against the truth.
std::pair<double, double> pose_errors(const CameraSet& est, const CameraSet& truth) {
  const double s = calibration::camera_spread(truth, 0) / calibration::camera_spread(est, 0);
  const Vec3<double> c0 = est[0].position();
  double rot = 0, centre = 0;
  for (std::size_t j = 1; j < est.size(); ++j) {
    rot = std::max(rot, rotation_angle(est[j].rotation(), truth[j].rotation()));
    centre = std::max(centre, (c0 + s * (est[j].position() - c0) - truth[j].position()).norm());
  }
  return {rot, centre};
}

}  // namespace

TEST_CASE("Robust losses: rho(0) = 0, rho' is the derivative of rho, Huber is C1 at its scale", "[calibration][ba][loss]") {
  using optim::loss_kind;
  for (loss_kind k : {loss_kind::trivial, loss_kind::huber, loss_kind::soft_l1, loss_kind::cauchy}) {
    const optim::robust_loss L{k, 3.0};
    CAPTURE(static_cast<int>(k));
    CHECK(L.value(0.0) == 0.0);
    CHECK(L.derivative(0.0) == 1.0);  // every loss is s near 0: inliers are plain least squares
    for (double s : {0.01, 1.0, 8.9, 9.1, 50.0, 1e4}) {
      CAPTURE(s);
      const double h = 1e-6 * s;
      CHECK(L.derivative(s) == Approx((L.value(s + h) - L.value(s - h)) / (2 * h)).epsilon(1e-6));
      CHECK(L.value(s) <= s * (1 + 1e-15));  // a robust loss never exceeds the quadratic
    }
  }
  const optim::robust_loss huber{loss_kind::huber, 3.0};
  CHECK(huber.value(9.0) == Approx(9.0));
  CHECK(huber.value(9.0 * (1 + 1e-12)) == Approx(9.0));
  CHECK(huber.value(1e4) == Approx(2 * 3.0 * 100 - 9));  // linear in |r| far out
  CHECK_THROWS_AS((optim::robust_loss{loss_kind::cauchy, 0.0}.validate()), invalid_argument);
  CHECK_THROWS_AS((optim::robust_loss{loss_kind::cauchy, std::nan("")}.validate()), invalid_argument);
}

TEST_CASE("BA Jacobians of a pixel w.r.t. pose increment, t, intrinsics, distortion and the point match central differences",
          "[calibration][ba][jacobian]") {
  const auto seed = GENERATE(take(30, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Camera cam = test::random_camera(rng, 4.0, true);
  calibration::detail::ba_camera c;
  c.R = cam.rotation();
  c.t = cam.translation();
  c.K = cam.intrinsics();
  c.D = cam.distortion();
  c.D.count = 5;
  const Vec3<double> X = test::random_vector(rng, -0.7, 0.7);
  Vec2<double> u;
  REQUIRE(calibration::detail::project_with_jacobians(c, X, u, nullptr, nullptr));
  CHECK((u - cam.project(X)).norm() < 1e-9);  // the camera's own model
  c.K.skew = test::uniform(rng, -1, 1);
  calibration::detail::camera_jacobian Jc;
  Eigen::Matrix<double, 2, 3> Jp;
  REQUIRE(calibration::detail::project_with_jacobians(c, X, u, &Jc, &Jp));
  for (int a = 0; a < 15; ++a) c.active.push_back(a);
  const auto f = [&](const Eigen::VectorXd& d) {
    calibration::detail::ba_camera p = c;
    calibration::detail::apply_camera_step(p, d.head(15));
    Vec2<double> v;
    REQUIRE(calibration::detail::project_with_jacobians(p, X + d.tail<3>(), v, nullptr, nullptr));
    return Eigen::VectorXd(v);
  };
  const Eigen::MatrixXd N = test::numeric_jacobian(f, Eigen::VectorXd::Zero(18), 1e-7);
  for (int col = 0; col < 15; ++col) {
    CAPTURE(col);
    const double scale = std::max(1.0, N.col(col).norm());
    CHECK((Jc.col(col) - N.col(col)).norm() <= 1e-5 * scale);
  }
  CHECK((Jp - N.rightCols<3>()).norm() <= 1e-5 * std::max(1.0, N.rightCols<3>().norm()));
  // Behind the camera: no pixel.
  CHECK_FALSE(calibration::detail::project_with_jacobians(c, cam.position() - 2.0 * cam.rotation().row(2).transpose(), u, &Jc, &Jp));
}

TEST_CASE("BA on clean data (plain loss): exact recovery without noise, the least-squares minimum with noise",
          "[calibration][ba][property]") {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  const int n_cameras = 3 + static_cast<int>(seed % 4);
  bundle_adjustment_options opt;
  opt.loss = {optim::loss_kind::trivial, 1.0};
  for (const double noise : {0.0, 0.5}) {
    CAPTURE(noise);
    std::mt19937 rng(seed);
    const scene truth = make_scene(rng, n_cameras, 150, noise, 0.0);
    CameraSet cams = truth.cameras;
    RowsX3<double> points = truth.points;
    perturb(rng, cams, points, 0.02, 0.03);
    const double before = rms_of_inliers(truth, cams, points);
    const auto res = bundle_adjust(cams, points, truth.obs, opt);
    REQUIRE(res.ok());
    const auto& rep = res.value;
    const double after = rms_of_inliers(truth, cams, points);
    const auto [rot, centre] = pose_errors(cams, truth.cameras);
    CAPTURE(before, after, rot, centre, rep.solver.iterations, static_cast<int>(rep.solver.status));
    CHECK(before > 5);  // the perturbation is large: several pixels of error to start from
    CHECK(rep.used_observations == static_cast<index_t>(truth.obs.size()));
    // A minimum: no higher than the cost at the true cameras and points (a point of the problem).
    CHECK(rep.solver.final_cost <= robust_cost(truth, truth.cameras, truth.points, opt.loss) + 1e-12);
    CHECK(rep.solver.final_cost == Approx(robust_cost(truth, cams, points, opt.loss)).epsilon(1e-9).margin(1e-12));
    if (noise == 0) {
      // Exact data: the rig comes back exactly (up to the unobservable scale).
      CHECK(after < 1e-6);
      CHECK(rot < 1e-9);
      CHECK(centre < 1e-8);
    } else {
      // The least-squares residual: E|e|^2 = 2 sigma^2 (m - p) / m per observation for m
      // residuals and p free parameters (6 per camera but the reference, 3 per point, minus the
      // free scale).
      const double m = 2.0 * double(truth.obs.size()), p = 6.0 * (n_cameras - 1) + 3.0 * 150 - 1;
      CHECK(after == Approx(noise * std::sqrt(2.0 * (m - p) / m)).epsilon(0.1));
      // The noise's effect on the rig: a 1 m cloud seen from 4 m couples a camera's rotation with
      // its translation (about 4 m x the angle), so 0.5 px moves rotations by up to ~3 mrad and
      // centres by ~1 cm over these seeds; the bounds are about twice that.
      CHECK(rot < 5e-3);
      CHECK(centre < 0.02);
    }
    // The reference camera is the gauge: untouched.
    CHECK(cams[0].rotation_vector() == truth.cameras[0].rotation_vector());
    CHECK((cams[0].translation() - truth.cameras[0].translation()).norm() < 1e-12);
    for (const auto& cr : rep.cameras) {
      CHECK(cr.before.observations == 150);
      CHECK(cr.after.observations == 150);
      CHECK(cr.after.rms < cr.before.rms);
    }
  }
}

TEST_CASE("BA with 5% gross outliers: a robust loss down-weights them, the plain loss does not",
          "[calibration][ba][property][robust]") {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const int n_cameras = 3 + static_cast<int>(seed % 4);
  const double noise = 0.5;
  const scene truth = make_scene(rng, n_cameras, 150, noise, 0.05);
  CameraSet start = truth.cameras;
  RowsX3<double> start_points = truth.points;
  perturb(rng, start, start_points, 0.02, 0.03);

  auto fit = [&](optim::robust_loss loss, CameraSet& cams, RowsX3<double>& points) {
    bundle_adjustment_options opt;
    opt.loss = loss;
    opt.solver.max_iterations = 300;
    const auto res = bundle_adjust(cams, points, truth.obs, opt);
    REQUIRE(res.ok());
    // Each fit reaches a cost no higher than that of the truth under its own loss.
    CHECK(res.value.solver.final_cost <= robust_cost(truth, truth.cameras, truth.points, loss));
    return res.value;
  };
  CameraSet plain = start, huber = start, cauchy = start;
  RowsX3<double> p_plain = start_points, p_huber = start_points, p_cauchy = start_points;
  const auto r_plain = fit({optim::loss_kind::trivial, 1.0}, plain, p_plain);
  const auto r_huber = fit({optim::loss_kind::huber, 2.0}, huber, p_huber);
  const auto r_cauchy = fit({optim::loss_kind::cauchy, 2.0}, cauchy, p_cauchy);
  const auto e_plain = pose_errors(plain, truth.cameras), e_huber = pose_errors(huber, truth.cameras),
             e_cauchy = pose_errors(cauchy, truth.cameras);
  CAPTURE(n_cameras, e_plain.first, e_huber.first, e_cauchy.first, e_plain.second, e_huber.second, e_cauchy.second);
  CAPTURE(r_plain.after.median, r_huber.after.median, r_cauchy.after.median, r_huber.solver.iterations,
          r_cauchy.solver.iterations);
  // The inliers' median error is near the noise with a robust loss; the outliers drag the plain fit.
  CHECK(r_huber.after.median < 1.5 * noise);
  CHECK(r_cauchy.after.median < 1.5 * noise);
  CHECK(r_plain.after.median > r_huber.after.median);
  // The rig: the outliers turn the plain fit's cameras by ~30 mrad; the robust fits stay within
  // a few mrad (points seen by 2 outliers out of 5 views can still follow the outliers: the cost
  // is then lower than the truth's, as the check above allows).
  CHECK(e_huber.first < 0.25 * e_plain.first);
  CHECK(e_cauchy.first < 0.25 * e_plain.first);
  CHECK(e_huber.second < 0.25 * e_plain.second);
  CHECK(e_cauchy.second < 0.25 * e_plain.second);
}

TEST_CASE("BA keeps the scale of the start (camera spread) and a plain-loss fit matches a Huber fit on clean data",
          "[calibration][ba][gauge]") {
  const auto seed = GENERATE(take(6, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const scene truth = make_scene(rng, 4, 80, 0.3, 0.0);
  CameraSet a = truth.cameras, b;
  RowsX3<double> pa = truth.points, pb;
  perturb(rng, a, pa, 0.01, 0.02);
  b = a;
  pb = pa;
  const double spread = calibration::camera_spread(a, 0);
  bundle_adjustment_options huber, plain;
  huber.loss = {optim::loss_kind::huber, 10.0};  // no residual reaches it: the same cost
  plain.loss = {optim::loss_kind::trivial, 1.0};
  REQUIRE(bundle_adjust(a, pa, truth.obs, huber).ok());
  REQUIRE(bundle_adjust(b, pb, truth.obs, plain).ok());
  CHECK(calibration::camera_spread(a, 0) == Approx(spread).epsilon(1e-12));
  for (std::size_t j = 0; j < a.size(); ++j) CHECK((a[j].position() - b[j].position()).norm() < 1e-6);
  // Rescaling the scene about the reference centre changes no reprojection.
  CameraSet c = a;
  RowsX3<double> pc = pa;
  calibration::restore_scale(c, pc, 0, 1.7 * spread);
  CHECK(calibration::camera_spread(c, 0) == Approx(1.7 * spread).epsilon(1e-12));
  for (const observation& o : truth.obs) {
    const auto j = static_cast<std::size_t>(o.camera);
    CHECK((c[j].project(pc.row(o.point).transpose()) - a[j].project(pa.row(o.point).transpose())).norm() < 1e-8);
  }
}

TEST_CASE("BA refines intrinsics: a 3% focal-length error and a 10 px principal-point error",
          "[calibration][ba][intrinsics]") {
  const auto seed = GENERATE(take(6, random(1u, 1000000u)));
  CAPTURE(seed);
  for (const double noise : {0.0, 0.3}) {
    CAPTURE(noise);
    std::mt19937 rng(seed);
    // A 2 m volume seen from about 4 m: the depth variation separates focal length from distance.
    const scene truth = make_scene(rng, 5, 200, noise, 0.0, 1.0);
    CameraSet cams = truth.cameras;
    RowsX3<double> points = truth.points;
    perturb(rng, cams, points, 0.005, 0.01);
    for (Camera& c : cams) {
      auto K = c.intrinsics();
      K.fx *= 1.03;
      K.fy *= 1.03;
      K.cx += 10;
      K.cy -= 10;
      c.set_intrinsics(K);
    }
    bundle_adjustment_options opt;
    opt.refine_intrinsics = true;
    opt.loss = {optim::loss_kind::trivial, 1.0};
    opt.solver.max_iterations = 300;
    const auto res = bundle_adjust(cams, points, truth.obs, opt);
    REQUIRE(res.ok());
    CAPTURE(res.value.solver.iterations);
    CHECK(res.value.solver.final_cost <= robust_cost(truth, truth.cameras, truth.points, opt.loss) + 1e-12);
    double mean_error = 0;
    for (std::size_t j = 0; j < cams.size(); ++j) {
      const double e = cams[j].intrinsics().fx / truth.cameras[j].intrinsics().fx - 1;
      CAPTURE(j, e, cams[j].intrinsics().cx - truth.cameras[j].intrinsics().cx);
      mean_error += std::abs(e) / double(cams.size());
      if (noise == 0) {  // exact data: exact intrinsics
        CHECK(std::abs(e) < 1e-8);
        CHECK(cams[j].intrinsics().fy == Approx(truth.cameras[j].intrinsics().fy).epsilon(1e-8));
        CHECK(cams[j].intrinsics().cx == Approx(truth.cameras[j].intrinsics().cx).margin(1e-5));
        CHECK(cams[j].intrinsics().cy == Approx(truth.cameras[j].intrinsics().cy).margin(1e-5));
      } else {
        // With noise the focal length trades against the distance and the principal point against
        // the rotation (only perspective separates them): each focal length ends within the
        // start's 3 %, and their mean error drops to under half of it.
        CHECK(std::abs(e) < 0.03);
      }
    }
    if (noise > 0) {
      CHECK(res.value.after.rms < 0.4);
      CHECK(mean_error < 0.015);
    }
  }
}

TEST_CASE("BA bad input: indices and weights are invalid_argument, unusable observations are left out and reported",
          "[calibration][ba][adversarial]") {
  std::mt19937 rng(7);
  scene s = make_scene(rng, 3, 10, 0.0, 0.0);
  auto with = [&](observation o) {
    std::vector<observation> v = s.obs;
    v.push_back(o);
    return v;
  };
  CameraSet cams = s.cameras;
  RowsX3<double> pts = s.points;
  CHECK_THROWS_AS(bundle_adjust(cams, pts, with({3, 0, {1, 1}, 1})), invalid_argument);
  CHECK_THROWS_AS(bundle_adjust(cams, pts, with({-1, 0, {1, 1}, 1})), invalid_argument);
  CHECK_THROWS_AS(bundle_adjust(cams, pts, with({0, 10, {1, 1}, 1})), invalid_argument);
  CHECK_THROWS_AS(bundle_adjust(cams, pts, with({0, 0, {1, 1}, -1})), invalid_argument);
  CHECK_THROWS_AS(bundle_adjust(cams, pts, with({0, 0, {1, 1}, std::nan("")})), invalid_argument);
  bundle_adjustment_options bad;
  bad.reference_camera = 3;
  CHECK_THROWS_AS(bundle_adjust(cams, pts, s.obs, bad), invalid_argument);
  bad = {};
  bad.loss.scale = -1;
  CHECK_THROWS_AS(bundle_adjust(cams, pts, s.obs, bad), invalid_argument);

  // Missing pixels, zero weights, a point seen once, a NaN point: left out, counted.
  std::vector<observation> obs = s.obs;
  obs[0].pixel = Vec2<double>::Constant(std::nan(""));
  obs[1].weight = 0;
  pts.conservativeResize(12, 3);
  pts.row(10) << 0.1, 0.1, 0.1;
  pts.row(11).setConstant(std::nan(""));
  obs.push_back({0, 10, cams[0].project(pts.row(10).transpose()), 1});
  obs.push_back({0, 11, {100, 100}, 1});
  obs.push_back({1, 11, {100, 100}, 1});
  const auto res = bundle_adjust(cams, pts, obs);
  REQUIRE(res.ok());
  CHECK(res.value.unused_observations == 5);
  CHECK(res.value.used_observations == static_cast<index_t>(obs.size()) - 5);
  CHECK(res.value.after.rms < 1e-6);  // noise-free data stays exact
  CHECK(pts.row(11).hasNaN());

  // Nothing usable: a status, cameras and points unchanged.
  std::vector<observation> lonely{{0, 0, {1, 1}, 1}, {0, 1, {2, 2}, 1}};
  CameraSet before = cams;
  RowsX3<double> pts_before = pts;
  const auto none = bundle_adjust(cams, pts, lonely);
  CHECK(none.status == bundle_adjustment_status::too_few_observations);
  CHECK(none.value.after.observations == 0);
  CHECK(std::isnan(none.value.after.rms));
  for (std::size_t j = 0; j < cams.size(); ++j) CHECK(cams[j].translation() == before[j].translation());
  CHECK(pts.topRows(11) == pts_before.topRows(11));

  // A point behind a camera at the start: that observation is left out (the rest is solved).
  std::vector<observation> behind = s.obs;
  RowsX3<double> pts2 = s.points;
  pts2.conservativeResize(11, 3);
  pts2.row(10) = (cams[0].position() - 3.0 * cams[0].rotation().row(2).transpose()).transpose();
  behind.push_back({0, 10, {5, 5}, 1});
  behind.push_back({1, 10, cams[1].project(pts2.row(10).transpose()), 1});
  behind.push_back({2, 10, cams[2].project(pts2.row(10).transpose()), 1});
  const auto res2 = bundle_adjust(cams, pts2, behind);
  REQUIRE(res2.ok());
  CHECK(res2.value.unused_observations == 1);

  // Fisheye cameras are not supported by this solver: said, not silently wrong.
  CameraSet fish;
  fish.add(Camera("f", {100, 100}, {}, {}, Vec3<double>::Zero(), Vec3<double>::Zero(), true));
  CHECK_THROWS_AS(bundle_adjust(fish, pts, lonely), invalid_argument);
}

TEST_CASE("BA on the Pose2Sim demo balancing trial lowers the reprojection error of the Qualisys calibration",
          "[calibration][ba][real]") {
  MBK_REQUIRE_SHARED("pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial");
  const auto demo = test::shared_path("pose2sim-demo");
  const auto trial_dir = demo / "S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial";
  CameraSet cams = io::read_calibration(demo / "S00_Calibration/Calib_qualisys.toml");
  const io::pose_trial trial = io::read_pose_trial(trial_dir, cams);
  const MarkerTrajectory trc = io::read_trc(trial_dir / "pose-3d/S00_P00_T01_BalancingTrial_0-100.trc");
  REQUIRE(trc.frames() == trial.keypoints.frames());
  const auto order = body_25b.triangulation_order;
  REQUIRE(trc.markers() == static_cast<index_t>(order.size()));

  // Start: Pose2Sim's own triangulation, back from its Y-up TRC to the calibration's Z-up frame
  // (Pose2Sim writes (X, Y, Z)_trc = (Y, Z, X)); observations: detections with confidence >= 0.3
  // (Pose2Sim's likelihood threshold), weighted by nothing.
  RowsX3<double> points(trc.frames() * trc.markers(), 3);
  std::vector<observation> obs;
  for (index_t f = 0; f < trc.frames(); ++f)
    for (index_t m = 0; m < trc.markers(); ++m) {
      const auto P = trc.frame(f).row(m);
      const index_t i = f * trc.markers() + m;
      points.row(i) << P(2), P(0), P(1);
      for (index_t c = 0; c < trial.keypoints.cameras(); ++c) {
        const auto q = trial.keypoints.at(c, f, order[static_cast<std::size_t>(m)]);
        if (q.allFinite() && q.z() >= 0.3) obs.push_back({c, i, q.head<2>(), 1.0});
      }
    }
  const CameraSet qualisys = cams;
  bundle_adjustment_options opt;
  opt.loss = {optim::loss_kind::huber, 4.0};
  opt.solver.max_iterations = 500;
  const auto res = bundle_adjust(cams, points, obs, opt);
  REQUIRE(res.ok());
  const auto& rep = res.value;
  for (const auto& c : rep.cameras)
    WARN(c.camera << ": " << c.before.observations << " observations, mean " << c.before.mean << " -> " << c.after.mean
                  << " px, median " << c.before.median << " -> " << c.after.median << " px");
  WARN("all: mean " << rep.before.mean << " -> " << rep.after.mean << " px, median " << rep.before.median << " -> "
                    << rep.after.median << " px, " << rep.solver.iterations << " iterations");
  // The data README: about 10 px with the Qualisys calibration.
  CHECK(rep.before.mean > 5);
  CHECK(rep.before.mean < 15);
  CHECK(rep.after.mean < 0.8 * rep.before.mean);
  CHECK(rep.after.median < 0.8 * rep.before.median);
  for (const auto& c : rep.cameras) CHECK(c.after.median < c.before.median);
  // The refinement is a correction, not a different rig: the reference camera and the scale are
  // kept, and no camera turns by more than 2 deg or moves by more than 5 % of its distance to the
  // reference camera (what it does move fits the detector's per-view biases as much as the
  // calibration's errors: the Qualisys calibration is a marker-based one).
  CHECK(calibration::camera_spread(cams, 0) == Approx(calibration::camera_spread(qualisys, 0)).epsilon(1e-9));
  for (std::size_t j = 0; j < cams.size(); ++j) {
    const double moved = (cams[j].position() - qualisys[j].position()).norm();
    const double turned = rotation_angle(cams[j].rotation(), qualisys[j].rotation());
    WARN(cams[j].name() << ": centre moved " << moved << " m, turned " << turned * 180 / M_PI << " deg");
    CHECK(turned < 2.0 * M_PI / 180);
    if (j > 0) CHECK(moved < 0.05 * (qualisys[j].position() - qualisys[0].position()).norm());
  }
  CHECK(cams[0].rotation_vector() == qualisys[0].rotation_vector());
}
