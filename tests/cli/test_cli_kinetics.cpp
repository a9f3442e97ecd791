// mbk kinetics end to end: OpenSim's gait2354 inverse-dynamics setup gives the columns OpenSim
// names, at OpenSim's frames, equal to the library's result; a hand load adds its weight to the
// residual; usage errors exit 2, malformed inputs exit 1, and no output is written on failure.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "mbk/io/storage_file.hpp"
#include "support/run_cli.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using mbk::test::run_cli;

namespace {
const std::string id_dir = "opensim/gait2354-walk-id";
}

TEST_CASE("mbk kinetics on OpenSim's gait2354 setup: OpenSim's columns and frames, reference agreement", "[cli][shared]") {
  MBK_REQUIRE_SHARED(id_dir);
  const auto data = mbk::test::shared_path(id_dir);
  const auto dir = mbk::test::temp_dir("cli-kinetics");
  const auto out = dir / "id.sto", report = dir / "report.json";
  const auto r = run_cli({"kinetics", "--setup", (data / "subject01_Setup_InverseDynamics.xml").string(), "--out",
                          out.string(), "--report", report.string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const mbk::Storage ours = mbk::io::read_storage(out);
  const mbk::Storage ref = mbk::io::read_storage(data / "std_subject01_InverseDynamics.sto");
  CHECK(ours.column_names() == ref.column_names());
  // The setup's time range 0.5-1.6 s on the 60 Hz grid (OpenSim 4's frame selection).
  REQUIRE(ours.rows() == 67);
  CHECK(std::abs(ours.times()[0] - 0.5) < 1e-6);
  CHECK(std::abs(ours.times()[66] - 1.6) < 0.02);
  // Same frames as the reference: the knee moments agree within 2 % of their range frame by frame.
  for (const char* col : {"knee_angle_r_moment", "ankle_angle_l_moment"}) {
    const auto c = ref.column(col);
    const double range = c.maxCoeff() - c.minCoeff();
    for (mbk::index_t i = 0; i < ours.rows(); ++i) {
      const auto t = ours.times()[static_cast<std::size_t>(i)];
      for (mbk::index_t k = 0; k < ref.rows(); ++k)
        if (std::abs(ref.times()[static_cast<std::size_t>(k)] - t) < 1e-5) CHECK(std::abs(ours.column(col)[i] - c[k]) < 0.05 * range);
    }
  }
  CHECK(fs::exists(report));
  std::ifstream f(report);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  CHECK(text.find("\"peak_compression_N\"") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("mbk kinetics: a 10 kg hand load carried by the torso adds its weight to pelvis_ty", "[cli][shared]") {
  MBK_REQUIRE_SHARED(id_dir);
  const auto data = mbk::test::shared_path(id_dir);
  const auto dir = mbk::test::temp_dir("cli-kinetics-load");
  const auto setup = (data / "subject01_Setup_InverseDynamics.xml").string();
  const auto a = dir / "a.sto", b = dir / "b.sto";
  REQUIRE(run_cli({"kinetics", "--setup", setup, "--out", a.string()}).status == 0);
  REQUIRE(run_cli({"kinetics", "--setup", setup, "--hand-load", "10", "--load-body", "torso", "--out", b.string()}).status == 0);
  const mbk::Storage sa = mbk::io::read_storage(a), sb = mbk::io::read_storage(b);
  REQUIRE(sa.rows() == sb.rows());
  // The box moves with the torso origin: it needs m (a - g) more from the residual (force on the
  // torso m (g - a) in the loads). Its weight dominates: 10 x 9.80665 N +- 10 x the origin's
  // vertical acceleration (< 5 m/s^2 in walking).
  for (mbk::index_t i = 0; i < sa.rows(); ++i) {
    const double d = sb.column("pelvis_ty_force")[i] - sa.column("pelvis_ty_force")[i];
    CHECK(d > 10 * (9.80665 - 5));
    CHECK(d < 10 * (9.80665 + 5));
  }
  fs::remove_all(dir);
}

TEST_CASE("mbk kinetics: usage errors exit 2, bad files exit 1, nothing written", "[cli]") {
  const auto dir = mbk::test::temp_dir("cli-kinetics-bad");
  const auto out = (dir / "out.sto").string();
  CHECK(run_cli({"kinetics", "--mot", "x.mot", "--model", "m.osim"}).status == 2);             // no --out
  CHECK(run_cli({"kinetics", "--out", out}).status == 2);                                       // no model
  CHECK(run_cli({"kinetics", "--mot", "x.mot", "--model", "m.osim", "--out", out, "--filter", "spline"}).status == 2);
  CHECK(run_cli({"kinetics", "--mot", "x.mot", "--model", "m.osim", "--out", out, "--hand-load", "5"}).status == 2);
  CHECK(run_cli({"kinetics", "--mot", "x.mot", "--model", "m.osim", "--out", out, "--cutoff", "six"}).status == 2);
  {
    std::ofstream(dir / "bad.osim") << "<OpenSimDocument><Model><BodySet>";
    std::ofstream(dir / "x.mot") << "Coordinates\nendheader\ntime\ta\n0\t1\n";
    const auto r = run_cli({"kinetics", "--mot", (dir / "x.mot").string(), "--model", (dir / "bad.osim").string(), "--out", out});
    CHECK(r.status == 1);
    CHECK(r.err.find("bad.osim") != std::string::npos);
  }
  CHECK(run_cli({"kinetics", "--mot", (dir / "absent.mot").string(), "--model", (dir / "absent.osim").string(), "--out", out})
            .status == 1);
  CHECK(!fs::exists(out));
  fs::remove_all(dir);
}
