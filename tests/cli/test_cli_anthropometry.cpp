// mbk anthropometry end to end on the procedural body (rest pose): the JSON holds every
// measurement with its unit, agrees with the mesh it writes (re-read: closed, same volume, same
// stature), and the weight is near the ANSUR II mean man's; --trc on the Pose2Sim demo's static
// trial fits the body and finds the participant's stature; usage errors exit 2 and write
// nothing; an unwritable output or a missing trajectory exits 1.
#include <catch2/catch.hpp>

#include <filesystem>

#include "mbk/anthropometry/procedural_measure.hpp"
#include "mbk/io/json.hpp"
#include "mbk/io/mesh_obj.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/topology.hpp"
#include "support/run_cli.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::WithinRel;
using mbk::test::run_cli;

namespace {
/// The torso and arm weights are positive numbers and the 15 segments (each with a mass and an
/// inertia) sum to the weight.
template <class Json>
void check_weights_and_segments(const Json& j) {
  for (const char* key : {"torso_weight_kg", "left_arm_weight_kg", "right_arm_weight_kg"}) {
    CAPTURE(key);
    REQUIRE(j[key].is_number());
    CHECK(j[key].template get<double>() > 0);
  }
  REQUIRE(j["segments"].size() == 15);
  double mass = 0;
  for (const auto& s : j["segments"]) {
    CAPTURE(s["name"]);
    REQUIRE(s["mass_kg"].is_number());
    mass += s["mass_kg"].template get<double>();
    CHECK(s["inertia_kg_m2"].size() == 3);
  }
  CHECK_THAT(mass, WithinRel(j["weight_kg"].template get<double>(), 1e-12));
}
}  // namespace

TEST_CASE("anthropometry --rest-pose --body procedural writes every measurement and the mesh", "[cli][anthropometry]") {
  const fs::path dir = mbk::test::temp_dir("anthropometry");
  const auto json_path = dir / "a.json", obj_path = dir / "a.obj";
  const auto r = run_cli({"anthropometry", "--rest-pose", "--body", "procedural", "--stature", "1.756", "--sex", "m",
                          "--age", "30", "--out", json_path.string(), "--mesh", obj_path.string()});
  CAPTURE(r.err);
  REQUIRE(r.status == 0);
  const auto j = mbk::io::read_json(json_path);
  CHECK(j["body"] == "procedural");
  CHECK(j["source"] == "rest_pose");
  CHECK(j["frame"].is_null());
  CHECK(j["fit"].is_null());
  CHECK(j["shape"]["names"].size() == 4);
  CHECK(j["warnings"].empty());
  CHECK_THAT(j["height_m"].get<double>(), WithinRel(1.756, 0.01));
  // The default weight model on the measured body: the library's measurement of the same shape.
  const auto expected = mbk::anthropometry::procedural_measurer{}.measure_shape({1.756, 0.0, 1.0});
  CHECK_THAT(j["weight_kg"].get<double>(), WithinRel(expected.weight.weight_kg, 1e-9));
  CHECK(j["weight_model"]["model"] == "body_fat");
  CHECK(j["weight_model"]["sex"] == "m");
  for (const char* name : {"head", "neck", "chest", "waist", "wrist", "forearm", "thigh", "calf", "ankle"}) {
    CAPTURE(name);
    const auto& c = j[std::string(name) + "_circumference_m"];
    REQUIRE(c.is_number());
    CHECK(c.get<double>() > 0.1);
    CHECK(c.get<double>() < 1.5);
  }
  for (const char* key : {"shoulder_width_m", "arm_length_m", "torso_length_m", "volume_m3"}) {
    CAPTURE(key);
    REQUIRE(j[key].is_number());
    CHECK(j[key].get<double>() > 0);
  }
  check_weights_and_segments(j);
  // The mesh written is the one measured: closed, same volume, spanning the stature.
  const auto obj = mbk::io::read_obj(obj_path);
  const auto tri = obj.triangles();
  CHECK(mbk::mesh::check_closed_manifold(tri.rowwise(), obj.vertices.rows()).ok());
  CHECK_THAT(mbk::mesh::signed_volume(obj.vertices.rowwise(), tri.rowwise()), WithinRel(j["volume_m3"].get<double>(), 1e-12));
  CHECK_THAT(obj.vertices.col(2).maxCoeff() - obj.vertices.col(2).minCoeff(), WithinRel(1.756, 1e-12));
  fs::remove_all(dir);
}

TEST_CASE("anthropometry: the weight model and the subject change the weight, not the geometry", "[cli][anthropometry]") {
  const fs::path dir = mbk::test::temp_dir("anthropometry");
  const auto a = dir / "a.json", b = dir / "b.json";
  REQUIRE(run_cli({"anthropometry", "--rest-pose", "--body", "procedural", "--sex", "f", "--weight-model", "density_only",
                   "--out", a.string()})
              .status == 0);
  REQUIRE(run_cli({"anthropometry", "--rest-pose", "--body", "procedural", "--sex", "f", "--age", "50", "--weight-model",
                   "body_fat", "--out", b.string()})
              .status == 0);
  const auto ja = mbk::io::read_json(a), jb = mbk::io::read_json(b);
  CHECK(ja["volume_m3"] == jb["volume_m3"]);
  CHECK(ja["waist_circumference_m"] == jb["waist_circumference_m"]);
  CHECK(jb["weight_model"]["model"] == "body_fat");
  CHECK(jb["weight_model"]["age_years_used"] == 50);
  CHECK(jb["weight_model"]["body_fat_percent"].get<double>() > 20);
  CHECK(ja["weight_model"]["body_fat_percent"].is_null());  // not estimated: null, never 0
  CHECK(ja["weight_kg"] != jb["weight_kg"]);
  fs::remove_all(dir);
}

TEST_CASE("anthropometry usage errors exit 2 and write nothing, an unwritable output exits 1", "[cli][anthropometry]") {
  const fs::path dir = mbk::test::temp_dir("anthropometry");
  const auto out = (dir / "a.json").string();
  struct bad {
    std::vector<std::string> args;
    const char* message;
  };
  const bad cases[] = {
      {{"anthropometry", "--body", "procedural", "--out", out}, "exactly one of --trc"},
      {{"anthropometry", "--rest-pose", "--trc", "x.trc", "--body", "procedural", "--out", out}, "exactly one of --trc"},
      {{"anthropometry", "--rest-pose", "--out", out}, "missing --body"},
      {{"anthropometry", "--rest-pose", "--body", "procedural"}, "missing --out"},
      {{"anthropometry", "--rest-pose", "--body", "procedural", "--out", (dir / "a.txt").string()}, "expected a .json"},
      {{"anthropometry", "--trc", "x.trc", "--body", "makehuman:mh", "--out", out}, "procedural body only"},
      {{"anthropometry", "--rest-pose", "--body", "smplx:", "--out", out}, "expected procedural"},
      {{"anthropometry", "--rest-pose", "--body", "robot", "--out", out}, "expected procedural"},
      {{"anthropometry", "--rest-pose", "--body", "procedural", "--sex", "x", "--out", out}, "--sex"},
      {{"anthropometry", "--rest-pose", "--body", "procedural", "--stature", "17", "--out", out}, "--stature"},
      {{"anthropometry", "--rest-pose", "--body", "procedural", "--age", "-1", "--out", out}, "--age"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.args);
    const auto r = run_cli(c.args);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains(c.message));
    CHECK_FALSE(fs::exists(out));
  }
  const auto r = run_cli({"anthropometry", "--rest-pose", "--body", "procedural", "--out", (dir / "no/such/dir/a.json").string()});
  CHECK(r.status == 1);
  const auto missing = run_cli({"anthropometry", "--trc", (dir / "missing.trc").string(), "--body", "procedural", "--out", out});
  CHECK(missing.status == 1);
  const auto no_model = run_cli({"anthropometry", "--rest-pose", "--body", "smplx:" + (dir / "no.npz").string(), "--out", out});
  CHECK(no_model.status == 1);
  CHECK_THAT(no_model.err, Catch::Contains("no.npz"));
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

// The fitted, posed mesh used to lose its neck cut (an empty part: head, torso and pelvis not
// separated, a warning); the turning boundary planes fixed it (issue 9), so no warning is expected.
TEST_CASE("anthropometry --trc on Pose2Sim's static trial: the chosen frame, the fit, the participant's 1.72 m",
          "[cli][anthropometry][shared]") {
  const std::string trial =
      "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T00_StaticTrial/pose-3d/S00_P00_T00_StaticTrial_0-12.trc";
  MBK_REQUIRE_SHARED(trial);
  const fs::path dir = mbk::test::temp_dir("anthropometry");
  const auto json_path = dir / "a.json", obj_path = dir / "a.obj";
  const auto r = run_cli({"anthropometry", "--trc", mbk::test::shared_path(trial).string(), "--body", "procedural",
                          "--sex", "m", "--out", json_path.string(), "--mesh", obj_path.string()});
  CAPTURE(r.err);
  REQUIRE(r.status == 0);
  const auto j = mbk::io::read_json(json_path);
  CHECK(j["source"] == mbk::test::shared_path(trial).string());
  REQUIRE(j["frame"].is_number_integer());
  CHECK(j["frame"].get<int>() >= 0);
  CHECK(j["frame"].get<int>() < 12);
  REQUIRE(j["fit"]["keypoint_rms_m"].is_number());
  CHECK(j["fit"]["keypoint_rms_m"].get<double>() < 0.05);
  // Config.toml gives 1.72 m; BODY_25B's head-top and heel keypoints sit inside the skin (body
  // fit finds 1.676 m on this trial), so 4 %.
  CHECK_THAT(j["height_m"].get<double>(), WithinRel(1.72, 0.04));
  CHECK(j["weight_kg"].get<double>() > 40);
  CHECK(j["weight_kg"].get<double>() < 110);
  CHECK(j["warnings"].empty());
  const auto obj = mbk::io::read_obj(obj_path);
  CHECK(mbk::mesh::check_closed_manifold(obj.triangles().rowwise(), obj.vertices.rows()).ok());
  fs::remove_all(dir);
}

TEST_CASE("anthropometry --rest-pose --body makehuman:DIR measures MakeHuman's default human", "[cli][anthropometry][shared]") {
  MBK_REQUIRE_SHARED("makehuman/3dobjs/base.obj");
  const fs::path dir = mbk::test::temp_dir("anthropometry");
  const auto json_path = dir / "mh.json";
  const auto r = run_cli({"anthropometry", "--rest-pose", "--body", "makehuman:" + mbk::test::shared_path("makehuman").string(),
                          "--out", json_path.string()});
  CAPTURE(r.err);
  REQUIRE(r.status == 0);
  const auto j = mbk::io::read_json(json_path);
  CHECK(j["body"] == "makehuman");
  CHECK(j["height_m"].get<double>() > 1.5);
  CHECK(j["height_m"].get<double>() < 1.9);
  CHECK(j["chest_circumference_m"].is_number());
  CHECK(j["segments"].size() == 15);
  fs::remove_all(dir);
}

TEST_CASE("anthropometry --trc on a synthetic walk: a posed frame gets every segment's mass", "[cli][anthropometry][posed]") {
  // Regression: on frame 63 of this walk (mid-stance, knees and ankles flexed, head bent) the
  // ankle and neck cuts found no loop, so the torso, pelvis, shanks and feet had no mass and the
  // torso weight was missing (measure.hpp: boundary planes now turn with their joints and a
  // section that leaves its rest-pose face subset is cut on the whole mesh).
  const fs::path dir = mbk::test::temp_dir("anthropometry");
  const auto trial = dir / "walk", json_path = dir / "a.json";
  REQUIRE(run_cli({"synth", "--out", trial.string(), "--task", "walk", "--duration", "3", "--no-masks"}).status == 0);
  const auto r = run_cli({"anthropometry", "--trc", (trial / "ground_truth" / "keypoints.trc").string(), "--body",
                          "procedural", "--out", json_path.string()});
  CAPTURE(r.err);
  REQUIRE(r.status == 0);
  const auto j = mbk::io::read_json(json_path);
  CHECK(j["frame"] == 63);
  CHECK(j["warnings"].empty());
  check_weights_and_segments(j);
  fs::remove_all(dir);
}
