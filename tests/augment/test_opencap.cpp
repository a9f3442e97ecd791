// OpenCap's v0.3 marker augmenter, converted by tools/keras_to_mbk.py at build time, reproduces
// Pose2Sim's own augmented files (../shared/data/pose2sim-demo/.../pose-3d/*_LSTM.trc, made with
// TensorFlow from *_filt_butterworth.trc, height 1.72 m, mass 70 kg, feet on floor) to <= 1e-5 m
// on every coordinate, through the library and through `mbk augment`; the command's errors; and
// `mbk pipeline`'s augmentation stage (markers added, placed, used by IK).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "mbk/augment/augment.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/marker_augmenter.hpp"
#include "mbk/io/trc.hpp"
#include "support/nn_reference.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"
#ifdef MBK_CLI_PATH
#include "support/run_cli.hpp"
#endif

namespace fs = std::filesystem;
using mbk::index_t;
using mbk::MarkerTrajectory;

namespace {

// The two Pose2Sim demo trials that have an augmented reference.
const char* const trials[] = {
    "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial/pose-3d/S00_P00_T01_BalancingTrial_0-100",
    "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T00_StaticTrial/pose-3d/S00_P00_T00_StaticTrial_0-12",
};

fs::path models_dir() {
#ifdef MBK_OPENCAP_MODELS_DIR
  return MBK_OPENCAP_MODELS_DIR;
#else
  return {};
#endif
}

bool have_models() { return !models_dir().empty() && fs::exists(models_dir() / "lower" / "augmenter.json"); }

/// Largest |a - b| over every coordinate; names and frame counts must match.
double max_difference(const MarkerTrajectory& a, const MarkerTrajectory& b) {
  REQUIRE(a.marker_names() == b.marker_names());
  REQUIRE(a.frames() == b.frames());
  double worst = 0;
  for (std::size_t i = 0; i < a.data().size(); ++i) worst = std::fmax(worst, std::fabs(a.data()[i] - b.data()[i]));
  return worst;
}

}  // namespace

#define MBK_REQUIRE_OPENCAP_MODELS()                                                                        \
  do {                                                                                                     \
    MBK_REQUIRE_SHARED("opencap-augmenter/keras");                                                         \
    if (!have_models()) {                                                                                  \
      WARN("skipped: the converted OpenCap models are absent (needs /usr/bin/python3 with h5py + numpy)"); \
      return;                                                                                              \
    }                                                                                                      \
  } while (false)

TEMPLATE_TEST_CASE("OpenCap v0.3 lower + upper models reproduce Pose2Sim's augmented TRC to 1e-5 m", "[augment][opencap][shared]",
                   float, double) {
  MBK_REQUIRE_SHARED("pose2sim-demo");
  MBK_REQUIRE_OPENCAP_MODELS();
  const std::vector<mbk::augment::marker_augmenter<TestType>> models = {
      mbk::io::read_marker_augmenter<TestType>(models_dir() / "lower"),
      mbk::io::read_marker_augmenter<TestType>(models_dir() / "upper")};
  CHECK(models[0].output_markers().size() == 35);
  CHECK(models[1].output_markers().size() == 8);
  mbk::augment::augment_options options;
  options.feet_on_floor = true;
  for (const char* trial : trials) {
    CAPTURE(trial);
    const fs::path base = mbk::test::shared_path(trial);
    const MarkerTrajectory in = mbk::io::read_trc(base.string() + "_filt_butterworth.trc");
    const MarkerTrajectory reference = mbk::io::read_trc(base.string() + "_filt_butterworth_LSTM.trc");
    const MarkerTrajectory out = mbk::augment::augment_trajectory<TestType>(in, models, {1.72, 70.0}, options);
    REQUIRE(out.markers() == 64);
    const double worst = max_difference(out, reference);
    CAPTURE(worst);
    CHECK(worst <= 1e-5);
  }
}

#ifdef MBK_CLI_PATH

TEST_CASE("mbk augment reproduces Pose2Sim's augmented TRC to 1e-5 m", "[augment][opencap][cli][shared]") {
  MBK_REQUIRE_SHARED("pose2sim-demo");
  MBK_REQUIRE_OPENCAP_MODELS();
  const fs::path dir = mbk::test::temp_dir("augment-cli");
  const fs::path base = mbk::test::shared_path(trials[0]);
  const auto r = mbk::test::run_cli({"augment", base.string() + "_filt_butterworth.trc", "--model",
                                     (models_dir() / "lower").string(), "--model", (models_dir() / "upper").string(),
                                     "--height", "1.72", "--mass", "70", "--feet-on-floor", "--out",
                                     (dir / "out.trc").string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("100 frames, 21 + 43 markers"));
  const double worst =
      max_difference(mbk::io::read_trc(dir / "out.trc"), mbk::io::read_trc(base.string() + "_filt_butterworth_LSTM.trc"));
  CAPTURE(worst);
  CHECK(worst <= 1e-5);
  fs::remove_all(dir);
}

TEST_CASE("mbk augment: usage errors exit 2, data errors exit 1 with one line and no output", "[augment][cli][errors]") {
  // A small synthetic augmenter (Neck, RKnee -> 2 markers, midHip reference) and a TRC for it.
  const fs::path dir = mbk::test::temp_dir("augment-errors");
  std::mt19937 rng(1);
  mbk::augment::augmenter_io io;
  io.input_markers = {"Neck", "RKnee"};
  io.reference_of = {"RHip", "LHip"};
  io.output_markers = {"a_study", "b_study"};
  const auto lstm = mbk::test::nnref::random_lstm<double>(rng, 8, 4, true, false);
  const auto head = mbk::test::nnref::random_dense<double>(rng, 4, 6, false);
  mbk::io::write_marker_augmenter(dir / "model",
                                  mbk::augment::marker_augmenter<double>(mbk::nn::sequential<double>(8, {lstm, head}), io));
  MarkerTrajectory t({"RHip", "LHip", "Neck", "RKnee"}, 4, 30.0);
  for (double& v : t.data()) v = std::uniform_real_distribution<double>(0, 1)(rng);
  mbk::io::write_trc(dir / "in.trc", t);
  MarkerTrajectory no_knee({"RHip", "LHip", "Neck"}, 4, 30.0);
  for (double& v : no_knee.data()) v = 0.5;
  mbk::io::write_trc(dir / "no_knee.trc", no_knee);
  const std::string in = (dir / "in.trc").string(), model = (dir / "model").string(), out = (dir / "out.trc").string();
  const auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {"augment"};
    a.insert(a.end(), extra.begin(), extra.end());
    return mbk::test::run_cli(a);
  };

  SECTION("it works on the synthetic model, NaN frames warned about") {
    t.at(2, 3).x() = NAN;
    mbk::io::write_trc(dir / "gap.trc", t);
    const auto r = run({(dir / "gap.trc").string(), "--model", model, "--height", "1.8", "--mass", "80", "--out", out});
    CHECK(r.status == 0);
    CHECK_THAT(r.err, Catch::Contains("4 frames, 4 + 2 markers") && Catch::Contains("warning: 1 frames lack a keypoint"));
    const auto result = mbk::io::read_trc(out);
    CHECK(result.marker_names().back() == "b_study");
    CHECK(result.frame(2).bottomRows(2).array().isNaN().all());
    CHECK(result.frame(3).allFinite());
  }
  SECTION("usage errors") {
    CHECK(run({in, "--height", "1.8", "--mass", "80", "--out", out}).status == 2);                      // no --model
    CHECK(run({in, "--model", model, "--height", "0", "--mass", "80", "--out", out}).status == 2);      // height
    CHECK(run({in, "--model", model, "--height", "1.8", "--mass", "-1", "--out", out}).status == 2);    // mass
    CHECK(run({in, "--model", model, "--height", "1.8", "--mass", "80"}).status == 2);                  // no --out
    CHECK(run({in, "--model", model, "--height", "1.8", "--mass", "80", "--out", "x.csv"}).status == 2);
    CHECK(run({in, "--model", model, "--height", "1.8", "--mass", "80", "--out", out, "--precision", "half"}).status == 2);
    CHECK_FALSE(fs::exists(out));
  }
  SECTION("data errors") {
    const auto missing_model = run({in, "--model", (dir / "nope").string(), "--height", "1.8", "--mass", "80", "--out", out});
    CHECK(missing_model.status == 1);
    CHECK_THAT(missing_model.err, Catch::Contains("nope: not a folder"));
    const auto no_knee_run = run({(dir / "no_knee.trc").string(), "--model", model, "--height", "1.8", "--mass", "80", "--out", out});
    CHECK(no_knee_run.status == 1);
    CHECK_THAT(no_knee_run.err, Catch::Contains("missing: RKnee"));
    std::ofstream(dir / "model" / "model.json") << "{ not json";
    const auto bad_json = run({in, "--model", model, "--height", "1.8", "--mass", "80", "--out", out});
    CHECK(bad_json.status == 1);
    CHECK_THAT(bad_json.err, Catch::Contains("model.json:1:") && Catch::Contains("not valid JSON"));
    for (const auto* r : {&missing_model, &no_knee_run, &bad_json})
      CHECK(std::count(r->err.begin(), r->err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(out));
  }
  fs::remove_all(dir);
}

#endif

#ifdef MBK_CLI_PATH

TEST_CASE("mbk pipeline's augmentation stage: OpenCap's markers added, placed on the scaled model and used by IK",
          "[augment][opencap][cli][pipeline][shared]") {
  MBK_REQUIRE_OPENCAP_MODELS();
  const fs::path dir = mbk::test::temp_dir("augment-pipeline");
  const fs::path trial = dir / "bend";
  auto r = mbk::test::run_cli({"synth", "--out", trial.string(), "--task", "bend", "--duration", "3", "--no-masks", "--seed", "2"});
  REQUIRE(r.status == 0);
  const std::string models = "[\"" + (models_dir() / "lower").string() + "\", \"" + (models_dir() / "upper").string() + "\"]";
  {
    std::ofstream(dir / "aug.toml") << "[augmentation]\nmodel = " << models << "\n";
  }
  r = mbk::test::run_cli({"pipeline", trial.string(), "--config", (dir / "aug.toml").string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("43 markers added"));
  CHECK_THAT(r.err, Catch::Contains("43 augmented markers placed"));
  // The augmented TRC (Pose2Sim's name) has the keypoints and OpenCap's markers, the latter on
  // every frame where the keypoints are complete.
  const MarkerTrajectory aug = mbk::io::read_trc(trial / "pose-3d" / "bend_filt_LSTM.trc");
  REQUIRE(aug.markers() == 21 + 43);
  index_t complete = 0;
  for (index_t f = 0; f < aug.frames(); ++f) complete += aug.frame(f).allFinite() ? 1 : 0;
  CHECK(complete > aug.frames() / 2);
  // The joint angles of a stoop with and without the augmented markers: on this synthetic bend
  // the augmented pelvis and trunk markers lower the hip flexion error of the keypoints alone
  // (the keypoints' two hips lie on the pelvis tilt axis). Measured when written, right / left:
  // 3.6 / 3.5 against 4.2 / 4.0 deg with the default confidence-weighted robust IK, 5.0 / 4.8
  // against 5.4 / 5.3 with OpenSim's plain least squares; with confidence weights but no robust
  // re-solves the augmented markers did worse (docs/accuracy_diagnostics.md, fifth pass).
  const auto with_aug = nlohmann::json::parse(mbk::io::read_file(trial / "accuracy.json"));
  r = mbk::test::run_cli({"pipeline", trial.string()});
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("augmentation: skipped"));
  const auto without = nlohmann::json::parse(mbk::io::read_file(trial / "accuracy.json"));
  for (const char* c : {"hip_flexion_r", "hip_flexion_l"}) {
    const double a = with_aug["joint_angle_rmse_deg"][c].get<double>(), k = without["joint_angle_rmse_deg"][c].get<double>();
    CAPTURE(c, a, k);
    CHECK(a < k);
  }
  fs::remove_all(dir);
}

#endif
