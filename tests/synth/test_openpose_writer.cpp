// OpenPose writer: what it writes, the trial reader reads back exactly (missing keypoints as
// OpenPose's 0, 0, 0; frames with nobody as "people": []).
#include <catch2/catch.hpp>

#include <random>

#include "mbk/io/openpose_writer.hpp"
#include "mbk/io/pose_trial.hpp"
#include "mbk/synth/camera_rig.hpp"
#include "support/temp_dir.hpp"

TEST_CASE("OpenPose writer: file names as OpenPose writes them", "[io][openpose][writer]") {
  CHECK(mbk::io::openpose_file_name("cam01", 7) == "cam01_000000000007_keypoints.json");
  CHECK_THROWS_AS(mbk::io::openpose_file_name("cam01", -1), mbk::invalid_argument);
}

TEST_CASE("OpenPose writer: a frame with nobody is \"people\":[] and reads back as nobody", "[io][openpose][writer]") {
  const std::vector<double> nobody(25 * 3, std::nan(""));
  const std::string text = mbk::io::format_openpose(nobody, 25);
  CHECK(text == R"({"version":1.3,"people":[]})");
  CHECK(mbk::io::parse_openpose(text, "x.json", mbk::body_25b).people() == 0);
}

TEST_CASE("OpenPose writer: a written trial reads back with the same values", "[io][openpose][writer]") {
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::vector<std::string> names;
  for (const auto& k : mbk::body_25b.keypoints) names.emplace_back(k.name);
  const auto cams = mbk::synth::method_camera_rig();
  const mbk::index_t frames = 6;
  mbk::Keypoints2D kp(cams.names(), names, frames);
  std::uniform_real_distribution<double> px(0, 1900), conf(0, 1);
  for (mbk::index_t c = 0; c < kp.cameras(); ++c)
    for (mbk::index_t f = 0; f < frames; ++f) {
      if (f == 2 && c == 1) continue;  // nobody in this view
      for (mbk::index_t k = 0; k < kp.keypoints(); ++k)
        if (rng() % 5 != 0) kp.at(c, f, k) << px(rng), px(rng) / 2, conf(rng);  // 1 in 5 missing
    }
  const auto dir = mbk::test::temp_dir("openpose-writer");
  mbk::io::write_openpose_trial(dir / "pose", kp, 10);
  const auto trial = mbk::io::read_pose_trial(dir, cams);
  REQUIRE(trial.first_frame == 10);
  REQUIRE(trial.keypoints.frames() == frames);
  for (mbk::index_t c = 0; c < kp.cameras(); ++c)
    for (mbk::index_t f = 0; f < frames; ++f)
      for (mbk::index_t k = 0; k < kp.keypoints(); ++k) {
        CAPTURE(c, f, k);
        const auto back = trial.keypoints.at(c, f, k);
        if (f == 2 && c == 1) {
          CHECK_FALSE(trial.keypoints.present(c, f, k));  // "people": [] -> missing
        } else if (kp.present(c, f, k)) {
          CHECK(back == kp.at(c, f, k));  // shortest round-trip text: exact
        } else {
          CHECK(back == mbk::Vec3<double>::Zero());  // OpenPose's "not found"
        }
      }
  std::filesystem::remove_all(dir);
}
