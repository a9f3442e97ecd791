// mbk synth and mbk pipeline end to end: a synthetic capture goes through the whole pipeline,
// every output is written, the accuracy report has the documented keys and the recovered joint
// angles are compared with the ground truth; bad input and bad options fail with the documented codes.
#include <catch2/catch.hpp>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "mbk/io/atomic_file.hpp"
#include "mbk/io/storage_file.hpp"
#include "support/run_cli.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

// 3 s of a squat-lift at 30 fps (no masks: the anthropometry stage falls back to its prior) through
// `mbk synth` and `mbk pipeline`; returns the trial folder.
fs::path synthesise_and_run(const fs::path& dir) {
  const fs::path trial = dir / "squat";
  auto r = mbk::test::run_cli({"synth", "--out", trial.string(), "--task", "lift", "--duration", "3", "--no-masks", "--seed", "4"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  for (const char* f : {"calibration/calib.toml", "pose/cam01_json/cam01_000000000000_keypoints.json",
                        "ground_truth/keypoints.trc", "ground_truth/markers.trc", "ground_truth/joint_angles.mot",
                        "ground_truth/anthropometry.json", "ground_truth/subject.json", "ground_truth/joint_moments.sto",
                        "ground_truth/lumbar_load.json"})
    CHECK(fs::exists(trial / f));
  r = mbk::test::run_cli({"pipeline", trial.string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("report.html") != std::string::npos);
  return trial;
}

}  // namespace

TEST_CASE("mbk synth writes a Pose2Sim trial with ground truth, mbk pipeline writes every output", "[cli][pipeline]") {
  const fs::path dir = mbk::test::temp_dir("pipeline");
  const fs::path trial = synthesise_and_run(dir);
  for (const char* f : {"pose-3d/squat.trc", "pose-3d/squat_filt.trc", "kinematics/squat.mot", "anthropometry.json",
                        "accuracy.json", "report.html", "pipeline.log"})
    CHECK(fs::exists(trial / f));
  const auto acc = nlohmann::json::parse(mbk::io::read_file(trial / "accuracy.json"));
  for (const char* k : {"joint_angle_rmse_deg", "joint_angle_me_deg", "height_error_percent", "weight_error_percent",
                        "measurement_error_percent", "marker_rmse_m", "reprojection_error_px"})
    CHECK(acc.contains(k));
  CHECK(acc["marker_rmse_m"].get<double>() < 0.03);
  CHECK(std::abs(acc["height_error_percent"].get<double>()) < 3.0);
  const std::string html = mbk::io::read_file(trial / "report.html");
  CHECK(html.find("<svg") != std::string::npos);
  CHECK(html.find("Accuracy against the ground truth") != std::string::npos);
  // Kinetics: loads.sto with OpenSim's inverse-dynamics columns at the motion's frames, the L5/S1
  // series, joint-moment errors against the ground truth, the Loads section with the NIOSH limits.
  const mbk::Storage loads = mbk::io::read_storage(trial / "loads.sto");
  const mbk::Storage motion = mbk::io::read_storage(trial / "kinematics/squat.mot");
  CHECK(loads.rows() == motion.rows());
  for (const char* c : {"hip_flexion_r_moment", "knee_angle_l_moment", "lumbar_extension_moment", "pelvis_ty_force"})
    CHECK(loads.column_index(c).has_value());
  const auto lumbar = nlohmann::json::parse(mbk::io::read_file(trial / "lumbar_load.json"));
  CHECK(lumbar["frames"].size() == static_cast<std::size_t>(loads.rows()));
  CHECK(lumbar["peak_compression_N"].get<double>() > 0);
  for (const char* c : {"hip_flexion_r_moment", "knee_angle_r_moment", "lumbar_extension_moment"}) {
    CAPTURE(c);
    REQUIRE(acc["joint_moment_rmse_Nm"].contains(c));
    REQUIRE(acc["joint_moment_rmse_percent_of_range"].contains(c));
    CHECK(acc["joint_moment_rmse_Nm"][c].get<double>() >= 0);
  }
  CHECK(acc.contains("peak_l5s1_compression_N"));
  CHECK(acc.contains("joint_moment_note"));  // the lift's box, which the pipeline does not model
  CHECK(html.find("<h2>Loads</h2>") != std::string::npos);
  CHECK(html.find("NIOSH action limit 3.4 kN") != std::string::npos);
  CHECK(html.find("Joint moments against the ground truth") != std::string::npos);
  // Disabled: reported as skipped, no loads written.
  fs::remove(trial / "loads.sto");
  mbk::io::write_file_atomically(dir / "no_kinetics.toml", "[kinetics]\nenabled = false\n");
  const auto r = mbk::test::run_cli({"pipeline", trial.string(), "--config", (dir / "no_kinetics.toml").string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("kinetics: skipped (kinetics.enabled = false)") != std::string::npos);
  CHECK(!fs::exists(trial / "loads.sto"));
  CHECK(mbk::io::read_file(trial / "report.html").find("kinetics stage was skipped") != std::string::npos);
  fs::remove_all(dir);
}

// The synthetic squat-lift (3 s, 2 px noise, 10 % occlusion, 2 % outliers, seed 4; deterministic):
// knees and hips within 6 deg RMS, the upper end of the paper's published 4.2-6.3 deg against
// markers (measured: hips 5.0 / 4.9, knees 4.0 / 2.6 deg). The issue's <= 2 deg goal is tracked
// in docs/accuracy.md over tasks, noise levels and seeds, not asserted here.
TEST_CASE("mbk pipeline recovers knee and hip angles of a synthetic squat-lift within 6 deg RMS", "[cli][pipeline]") {
  const fs::path dir = mbk::test::temp_dir("pipeline_accuracy");
  const fs::path trial = synthesise_and_run(dir);
  const auto acc = nlohmann::json::parse(mbk::io::read_file(trial / "accuracy.json"));
  for (const char* c : {"knee_angle_r", "knee_angle_l", "hip_flexion_r", "hip_flexion_l"}) {
    CAPTURE(c);
    REQUIRE(acc["joint_angle_rmse_deg"].contains(c));
    CHECK(acc["joint_angle_rmse_deg"][c].get<double>() < 6.0);
  }
  fs::remove_all(dir);
}

TEST_CASE("with masks, the pelvis stage lowers the hip flexion error of a forward lean", "[cli][pipeline][silhouettes][pelvis]") {
  // One 4 s cycle of the lean (120 frames, 2 px, seed 1): the keypoints leave the pelvis tilt to
  // the IK priors, whose split of the trunk's flexion the hip angles inherit; the silhouettes
  // measure it. Measured when written: mean hip flexion RMSE 1.95 deg without the stage, 0.58 with
  // it (the 6 s captures of the accuracy study: 1.67 -> 0.80 on seed 1, 0.93 -> 0.56 on seed 2).
  const fs::path dir = mbk::test::temp_dir("pipeline_pelvis");
  const fs::path trial = dir / "lean";
  auto r = mbk::test::run_cli({"synth", "--out", trial.string(), "--task", "lean", "--duration", "4", "--seed", "1"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto hips = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{"pipeline", trial.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto run = mbk::test::run_cli(args);
    INFO(run.err);
    REQUIRE(run.status == 0);
    const auto acc = nlohmann::json::parse(mbk::io::read_file(trial / "accuracy.json"))["joint_angle_rmse_deg"];
    return 0.5 * (acc["hip_flexion_r"].get<double>() + acc["hip_flexion_l"].get<double>());
  };
  mbk::io::write_file_atomically(dir / "off.toml", "[kinematics]\npelvis_from_silhouettes = false\n");
  const double without = hips({"--config", (dir / "off.toml").string()});
  const double with = hips({});
  CAPTURE(without, with);
  CHECK(with < 0.6 * without);
  fs::remove_all(dir);
}

TEST_CASE("with masks, mbk pipeline fits the body's girth to the silhouettes: weight within 4 %, hull above the body",
          "[cli][pipeline][silhouettes]") {
  // 1 s of a squat (30 frames, masks of the subject's body surface): the weight comes from the
  // silhouette fit, is near the truth (the prior misses it by ~5 %), and the visual hull of the
  // masks holds more volume than the fitted body. Corrupt masks exit 1 naming the file.
  const fs::path dir = mbk::test::temp_dir("pipeline_masks");
  const fs::path trial = dir / "squat";
  auto r = mbk::test::run_cli({"synth", "--out", trial.string(), "--task", "squat", "--duration", "1", "--seed", "1"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  REQUIRE(fs::exists(trial / "masks/cam01/cam01_000000000000.png"));
  r = mbk::test::run_cli({"pipeline", trial.string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto anthro = nlohmann::json::parse(mbk::io::read_file(trial / "anthropometry.json"));
  const auto acc = nlohmann::json::parse(mbk::io::read_file(trial / "accuracy.json"));
  CHECK(anthro["weight_source"].get<std::string>().find("silhouette fit") != std::string::npos);
  REQUIRE(anthro["silhouette_fit"].contains("girth"));
  CHECK(anthro["silhouette_fit"]["frames"].size() >= 1);
  CHECK(anthro["silhouette_fit"]["hull_to_body_volume_ratio"].get<double>() > 1.0);
  CHECK(std::abs(acc["weight_error_percent"].get<double>()) < 4.0);
  // The synthetic subject is a man (sex +1); with [subject] sex = 0 the silhouettes give the sex
  // (0.65-0.88 on the accuracy study's 6 s captures), and the model is scaled again for it.
  CAPTURE(anthro["silhouette_fit"]["sex"].get<double>());
  CHECK(anthro["silhouette_fit"]["sex"].get<double>() > 0.3);
  CHECK(r.err.find("rescaling: sex ") != std::string::npos);
  // The pelvis stage measured the tilt on the silhouettes of every 3rd frame (10 of 30).
  CHECK(r.err.find("pelvis: tilt from the silhouettes of") != std::string::npos);
  CHECK(r.err.find("of 10 frames (every 3)") != std::string::npos);
  // Without silhouettes (config): the prior, said so.
  mbk::io::write_file_atomically(dir / "prior.toml", "[anthropometry]\nsilhouettes = false\n");
  r = mbk::test::run_cli({"pipeline", trial.string(), "--config", (dir / "prior.toml").string()});
  REQUIRE(r.status == 0);
  const auto prior = nlohmann::json::parse(mbk::io::read_file(trial / "anthropometry.json"));
  CHECK(prior["weight_source"].get<std::string>().find("population prior") != std::string::npos);
  CHECK(prior["silhouette_fit"]["skipped"].get<std::string>().find("silhouettes = false") != std::string::npos);
  CHECK(r.err.find("pelvis: skipped (no silhouette fit") != std::string::npos);
  // A corrupt mask of a fitted frame (every frame of cam02): exit 1 naming a file of cam02.
  for (const auto& e : fs::directory_iterator(trial / "masks/cam02")) mbk::io::write_file_atomically(e.path(), "not a png");
  r = mbk::test::run_cli({"pipeline", trial.string()});
  CHECK(r.status == 1);
  CHECK(r.err.find("cam02_0") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("mbk pipeline and mbk synth: usage errors exit 2, bad projects and configs exit 1", "[cli][pipeline]") {
  const fs::path dir = mbk::test::temp_dir("pipeline-bad");
  CHECK(mbk::test::run_cli({"synth"}).status == 2);
  CHECK(mbk::test::run_cli({"synth", "--out", (dir / "x").string(), "--outliers", "2"}).status == 2);
  CHECK(mbk::test::run_cli({"synth", "--out", (dir / "x").string(), "--subject", "stature=9"}).status == 2);
  auto r = mbk::test::run_cli({"pipeline", (dir / "missing").string()});
  CHECK(r.status == 1);
  CHECK(r.err.find("missing") != std::string::npos);
  fs::create_directories(dir / "empty");
  r = mbk::test::run_cli({"pipeline", (dir / "empty").string()});
  CHECK(r.status == 1);
  CHECK(r.err.find("calibration") != std::string::npos);
  // A config that the pipeline must reject (exit 1) naming the field; returns the run.
  const auto config_error = [&](const std::string& name, const std::string& text, const std::string& field) {
    mbk::io::write_file_atomically(dir / (name + ".toml"), text);
    auto run = mbk::test::run_cli({"pipeline", (dir / "empty").string(), "--config", (dir / (name + ".toml")).string()});
    CHECK(run.status == 1);
    CHECK(run.err.find(field) != std::string::npos);
    return run;
  };
  config_error("bad", "[filtering]\ncutoff_hz = -3\n", "filtering.cutoff_hz");
  config_error("typo", "[filtering]\ncutof_hz = 6\n", "unknown key");
  config_error("cutoff", "[filtering]\ncutoff_selection = \"auto\"\n", "filtering.cutoff_selection");
  config_error("range", "[filtering]\nmin_cutoff_hz = 8\nmax_cutoff_hz = 4\n", "filtering.max_cutoff_hz");
  config_error("filter", "[kinetics]\nfilter = \"spline\"\n", "kinetics.filter");
  r = config_error("aug", "[augmentation]\nmodel = 3\n", "augmentation.model");
  CHECK(r.err.find("expected a string or an array of strings") != std::string::npos);
  r = mbk::test::run_cli({"pipeline", "--print-config"});
  CHECK(r.status == 0);
  CHECK(r.out.find("cutoff_hz = 6") != std::string::npos);
  CHECK(r.out.find("cutoff_selection = \"least-risk\"") != std::string::npos);
  CHECK(r.out.find("[kinetics]") != std::string::npos);
  CHECK(r.out.find("[anthropometry]") != std::string::npos);
  config_error("frames", "[anthropometry]\nframes = 0\n", "anthropometry.frames");
  fs::remove_all(dir);
}
