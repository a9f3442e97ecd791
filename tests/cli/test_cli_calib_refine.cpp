// mbk calib refine end to end: a synthetic capture (mbk synth: four cameras, 2 px detection noise,
// occlusions and gross outliers) with its calibration perturbed goes in; the refined calibration
// that comes out must be closer to the true one, keep the reference camera and the scale, and the
// printed report must show the reprojection error going down per camera. Bad input exits 1 (2 for
// usage) and writes nothing.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <filesystem>
#include <random>

#include "mbk/calibration/bundle_adjustment_problem.hpp"
#include "mbk/camera/rodrigues.hpp"
#include "mbk/io/calibration.hpp"
#include "mbk/io/text.hpp"
#include "support/run_cli.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using mbk::test::run_cli;

namespace {

double rotation_error(const mbk::Camera& a, const mbk::Camera& b) {
  return Eigen::AngleAxisd(a.rotation() * b.rotation().transpose()).angle();
}

/// Distance of the centres of a and b after a's rig is scaled about its camera 0 to b's spread
/// (the scale of a perturbed rig is not observable from images).
double centre_error(const mbk::CameraSet& a, const mbk::CameraSet& b, std::size_t j) {
  const double s = mbk::calibration::camera_spread(b, 0) / mbk::calibration::camera_spread(a, 0);
  const mbk::Vec3<double> c0 = a[0].position();
  return (c0 + s * (a[j].position() - c0) - b[j].position()).norm();
}

/// Mean of the "all" row's before / after mean error printed by calib refine.
std::pair<double, double> overall_means(const std::string& out) {
  const auto at = out.find("\nall ");
  REQUIRE(at != std::string::npos);
  std::istringstream row(out.substr(at + 5));
  double obs = 0, before = 0, after = 0;
  row >> obs >> before >> after;
  return {before, after};
}

}  // namespace

TEST_CASE("mbk calib refine brings a perturbed calibration of a synthetic capture back towards the truth",
          "[cli][calib][refine]") {
  const fs::path dir = mbk::test::temp_dir("calib-refine");
  const fs::path trial = dir / "trial";
  auto r = run_cli({"synth", "--out", trial.string(), "--task", "walk", "--duration", "2", "--no-masks", "--seed", "11"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const mbk::CameraSet truth = mbk::io::read_calibration(trial / "calibration/calib.toml");
  REQUIRE(truth.size() == 4);

  // Cameras 2..4 turned by up to 1 deg about a random axis and moved by up to 5 cm.
  mbk::CameraSet perturbed = truth;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t j = 1; j < perturbed.size(); ++j) {
    const mbk::Vec3<double> d = mbk::Vec3<double>(u(rng), u(rng), u(rng)) * (0.0175 / std::sqrt(3.0));
    const mbk::Mat3<double> R = mbk::rodrigues_to_matrix<double>(d) * perturbed[j].rotation();
    perturbed[j].set_pose(mbk::matrix_to_rodrigues<double>(R),
                          perturbed[j].translation() + mbk::Vec3<double>(u(rng), u(rng), u(rng)) * 0.05);
  }
  mbk::io::write_calibration(dir / "perturbed.toml", perturbed);

  // The Ceres solver too when the build has it (the help says when it has not).
  const bool with_ceres = run_cli({"calib", "refine", "--help"}).out.find("no Ceres component") == std::string::npos;
  for (const std::string solver : {"eigen", "ceres"}) {
    if (solver == "ceres" && !with_ceres) continue;
    CAPTURE(solver);
    const auto refine = [&](const fs::path& from) {
      const fs::path out = dir / ("refined_" + solver + ".toml");
      // Run to convergence (the default 200 iterations stop short of it here: ~240 are needed).
      auto res = run_cli({"calib", "refine", "--calib", from.string(), "--pose", trial.string(), "--out", out.string(),
                          "--solver", solver, "--iterations", "2000"});
      INFO(res.out << res.err);
      REQUIRE(res.status == 0);
      REQUIRE(fs::exists(out));
      return std::pair{mbk::io::read_calibration(out), res};
    };
    const auto [refined, res] = refine(dir / "perturbed.toml");
    r = res;
    INFO(r.out << r.err);
    REQUIRE(refined.size() == truth.size());
    CHECK(refined.metadata.adjusted);
    // The reference camera (the first) is the gauge: unchanged.
    CHECK(rotation_error(refined[0], perturbed[0]) < 1e-12);
    CHECK((refined[0].position() - perturbed[0].position()).norm() < 1e-9);
    CHECK(mbk::calibration::camera_spread(refined, 0) == Approx(mbk::calibration::camera_spread(perturbed, 0)).epsilon(1e-9));
    for (std::size_t j = 1; j < truth.size(); ++j) {
      CAPTURE(j, rotation_error(perturbed[j], truth[j]), rotation_error(refined[j], truth[j]),
              centre_error(perturbed, truth, j), centre_error(refined, truth, j));
      // Near the truth, at the data's noise floor: 2 px of noise at a 700 px focal length is ~3
      // mrad per observation, and over 2 s of walking (60 frames) the cameras come out within ~0.1
      // deg (0.08-0.13 deg measured for this seed; started at the true calibration the refinement
      // also ends 0.01-0.03 deg away from it, since the observations kept by the triangulation
      // and the robust loss depend on the start). Bounds: a fifth of the 0.6-0.7 deg perturbation
      // (0.15 deg at least), a third of the 5 cm moves (1.5 cm at least).
      CHECK(rotation_error(refined[j], truth[j]) < std::max(0.2 * rotation_error(perturbed[j], truth[j]), 0.15 * M_PI / 180));
      CHECK(centre_error(refined, truth, j) < std::max(centre_error(perturbed, truth, j) / 3, 0.015));
    }
    // The report: one row per camera, then all; the mean error goes down.
    for (const mbk::Camera& c : truth) CHECK_THAT(r.out, Catch::Contains("\n" + c.name() + " "));
    const auto [before, after] = overall_means(r.out);
    CHECK(after < 0.5 * before);
    CHECK_THAT(r.out, Catch::Contains("triangulation (mbk triangulate's): mean reprojection error"));
  }
  fs::remove_all(dir);
}

TEST_CASE("mbk calib refine: usage errors exit 2, bad input exits 1, nothing is written", "[cli][calib][refine]") {
  const fs::path dir = mbk::test::temp_dir("calib-refine-bad");
  const fs::path trial = dir / "trial";
  REQUIRE(run_cli({"synth", "--out", trial.string(), "--duration", "0.5", "--no-masks", "--seed", "3"}).status == 0);
  const std::string calib = (trial / "calibration/calib.toml").string(), out = (dir / "out.toml").string();
  CHECK(run_cli({"calib", "refine", "--pose", trial.string(), "--out", out}).status == 2);
  CHECK(run_cli({"calib", "refine", "--calib", calib, "--out", out}).status == 2);
  CHECK(run_cli({"calib", "refine", "--calib", calib, "--pose", trial.string()}).status == 2);
  CHECK(run_cli({"calib", "refine", "--calib", calib, "--pose", trial.string(), "--out", (dir / "o.qca.txt").string()}).status ==
        2);
  CHECK(run_cli({"calib", "refine", "--calib", calib, "--pose", trial.string(), "--out", out, "--loss-px", "0"}).status == 2);
  CHECK(run_cli({"calib", "refine", "--calib", calib, "--pose", trial.string(), "--out", out, "--loss", "l2"}).status == 2);
  auto r = run_cli({"calib", "refine", "--calib", calib, "--pose", trial.string(), "--out", out, "--reference", "cam9"});
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("cam9"));
  if (run_cli({"calib", "refine", "--help"}).out.find("no Ceres component") != std::string::npos) {
    r = run_cli({"calib", "refine", "--calib", calib, "--pose", trial.string(), "--out", out, "--solver", "ceres"});
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains("no Ceres component"));
  }
  // A missing calibration, a malformed one, a pose folder without cameras.
  r = run_cli({"calib", "refine", "--calib", (dir / "none.toml").string(), "--pose", trial.string(), "--out", out});
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains("none.toml"));
  mbk::io::write_file_atomically(dir / "bad.toml", "[cam_01]\nname = \"cam_01\"\nsize = [ 1920.0,\n");
  r = run_cli({"calib", "refine", "--calib", (dir / "bad.toml").string(), "--pose", trial.string(), "--out", out});
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains("bad.toml"));
  fs::create_directories(dir / "empty");
  r = run_cli({"calib", "refine", "--calib", calib, "--pose", (dir / "empty").string(), "--out", out});
  CHECK(r.status == 1);
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}
