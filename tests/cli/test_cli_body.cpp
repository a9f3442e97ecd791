// mbk body export / fit end to end: the exported procedural mesh reads back with the model's
// counts and stature; fitting the Pose2Sim demo's static trial (BODY_25B keypoints, 12 frames)
// gives the participant's stated height (Config.toml: 1.72 m) within 3 % and keypoint RMS below
// 5 cm (measured: 1.676 m, -2.6 %: BODY_25B's head-top and heel keypoints sit inside the skin); bad input exits 1 with one line and no output; bad options exit 2.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "mbk/body/procedural_body.hpp"
#include "mbk/io/mesh_obj.hpp"
#include "support/run_cli.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using mbk::test::run_cli;

namespace {
std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}
}  // namespace

TEST_CASE("body export writes the procedural body's closed mesh at the requested stature", "[cli][body]") {
  const fs::path dir = mbk::test::temp_dir("body");
  const auto r = run_cli({"body", "export", (dir / "b.obj").string(), "--stature", "1.9", "--sex", "1"});
  REQUIRE(r.status == 0);
  const auto mesh = mbk::io::read_obj(dir / "b.obj");
  const auto m = mbk::body::make_procedural_body<double>();
  CHECK(mesh.vertices.rows() == m.vertices());
  CHECK(mesh.faces() == m.faces.rows());
  CHECK(mesh.vertices.col(2).maxCoeff() - mesh.vertices.col(2).minCoeff() == Approx(1.9).epsilon(1e-9));
  CHECK(run_cli({"body", "export", (dir / "b.stl").string()}).status == 2);
  CHECK(run_cli({"body", "export", (dir / "c.obj").string(), "--stature", "-1"}).status == 2);
  CHECK(run_cli({"body", "export", (dir / "c.obj").string(), "--model", "makehuman"}).status == 2);
  CHECK(!fs::exists(dir / "c.obj"));
  const auto bad_npz = run_cli({"body", "export", (dir / "c.obj").string(), "--model", (dir / "missing.npz").string()});
  CHECK(bad_npz.status == 1);
  CHECK(!fs::exists(dir / "c.obj"));
  fs::remove_all(dir);
}

TEST_CASE("body fit on Pose2Sim's static trial finds the participant's 1.72 m", "[cli][body][shared]") {
  const std::string trial =
      "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T00_StaticTrial/pose-3d/S00_P00_T00_StaticTrial_0-12.trc";
  MBK_REQUIRE_SHARED(trial);
  const fs::path dir = mbk::test::temp_dir("body");
  const auto r = run_cli({"body", "fit", mbk::test::shared_path(trial).string(), (dir / "fit.csv").string(), "--mesh",
                          (dir / "fit.ply").string()});
  CAPTURE(r.err);
  REQUIRE(r.status == 0);
  const auto rows = read_csv(dir / "fit.csv");
  REQUIRE(rows.size() == 13);  // header + 12 frames
  CHECK(rows[0][4] == "stature_m");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    CAPTURE(i);
    CHECK(rows[i][2] == "ok");
    CHECK(std::stod(rows[i][3]) < 0.05);                        // keypoint RMS, m
    CHECK(std::abs(std::stod(rows[i][4]) / 1.72 - 1) < 0.03);  // stature within 3 % (measured 1.676 m)
  }
  CHECK(fs::file_size(dir / "fit.ply") > 1000);
  // The shape-bias correction (opt-in) reports what it subtracted, and the stature it writes is
  // the plain fit's minus that (its beta[0] is the stature offset, body/procedural_body.hpp).
  const auto c = run_cli({"body", "fit", mbk::test::shared_path(trial).string(), (dir / "corrected.csv").string(),
                          "--bias-draws", "2"});
  CAPTURE(c.err);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.err, Catch::Contains("shape-bias correction") && Catch::Contains("(2 draws)"));
  const auto corrected = read_csv(dir / "corrected.csv");
  REQUIRE(corrected.size() == 13);
  CHECK(std::stod(corrected[1][4]) != std::stod(rows[1][4]));
  fs::remove_all(dir);
}

TEST_CASE("body fit rejects input without BODY_25B keypoints with one line and no output", "[cli][body][bad-input]") {
  const fs::path dir = mbk::test::temp_dir("body");
  {
    std::ofstream f(dir / "in.trc", std::ios::binary);
    f << "PathFileType\t4\t(X/Y/Z)\tin.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
         "60\t60\t1\t2\tm\t60\t0\t1\n"
         "Frame#\tTime\tA\t\t\tB\t\t\n"
         "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
         "1\t0\t0.1\t0.2\t0.3\t1\t2\t3\n";
  }
  const auto r = run_cli({"body", "fit", (dir / "in.trc").string(), (dir / "out.csv").string()});
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains("in.trc") && Catch::Contains("BODY_25B"));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(!fs::exists(dir / "out.csv"));
  CHECK(run_cli({"body", "fit", (dir / "in.trc").string(), (dir / "out.csv").string(), "--loss", "cauchy"}).status == 2);
  CHECK(run_cli({"body", "fit", (dir / "in.trc").string(), (dir / "out.csv").string(), "--mesh", "x.stl"}).status == 2);
  CHECK(run_cli({"body", "fit", (dir / "in.trc").string(), (dir / "out.csv").string(), "--bias-draws", "65"}).status == 2);
  CHECK(run_cli({"body", "fit", (dir / "in.trc").string(), (dir / "out.csv").string(), "--bias-draws", "-1"}).status == 2);
  CHECK(!fs::exists(dir / "out.csv"));
  fs::remove_all(dir);
}
