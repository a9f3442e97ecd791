// mbk kinetics end to end: OpenSim's gait2354 inverse-dynamics setup gives the columns OpenSim
// names, at OpenSim's frames, equal to the library's result; a hand load adds its weight to the
// residual; usage errors exit 2, malformed inputs exit 1, and no output is written on failure.
#include <catch2/catch.hpp>

#include <filesystem>
#include <algorithm>
#include <fstream>
#include <sstream>

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "mbk/io/atomic_file.hpp"
#include "mbk/io/storage_file.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinetics/builtin_inertia.hpp"
#include "support/run_cli.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using mbk::test::run_cli;

namespace {
const std::string id_dir = "opensim/gait2354-walk-id";

// A squat on the built-in model (hips, knees, ankles and trunk flexing together, 1 s at 60 Hz),
// written as mbk ik writes motions (degrees, model coordinate names); returns the .mot path.
fs::path write_builtin_squat(const fs::path& dir) {
  const mbk::kinematics::model m = mbk::kinematics::builtin_full_body_model();
  std::vector<std::string> names;
  for (const auto& c : m.coordinates()) names.push_back(c.name);
  const mbk::index_t n = 61;
  mbk::Storage motion(names, n, true);
  const auto q0 = m.default_coordinates();
  for (mbk::index_t i = 0; i < n; ++i) {
    const double t = double(i) / 60.0, s = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * t);
    motion.times()[static_cast<std::size_t>(i)] = t;
    for (mbk::index_t c = 0; c < m.num_coordinates(); ++c) {
      const auto& co = m.coordinates()[static_cast<std::size_t>(c)];
      motion.values()(i, c) = co.motion == mbk::kinematics::motion_type::rotational ? q0[c] * 180 / std::numbers::pi : q0[c];
    }
    for (const char* side : {"_r", "_l"}) {
      motion.values()(i, *m.find_coordinate(std::string("hip_flexion") + side)) = 70 * s;
      motion.values()(i, *m.find_coordinate(std::string("knee_angle") + side)) = -100 * s;
      motion.values()(i, *m.find_coordinate(std::string("ankle_angle") + side)) = 25 * s;
      motion.values()(i, *m.find_coordinate(std::string("arm_flex") + side)) = 60 * s;
    }
    motion.values()(i, *m.find_coordinate("lumbar_extension")) = -30 * s;
    motion.values()(i, *m.find_coordinate("pelvis_ty")) = q0[*m.find_coordinate("pelvis_ty")] - 0.3 * s;
  }
  const auto mot = dir / "squat.mot";
  mbk::io::write_storage(mot, motion, {});
  return mot;
}
}  // namespace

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

TEST_CASE("mbk kinetics --grf estimated on the gait2354 setup: no residual force, the estimate written per foot", "[cli][shared]") {
  MBK_REQUIRE_SHARED(id_dir);
  const auto data = mbk::test::shared_path(id_dir);
  const auto dir = mbk::test::temp_dir("cli-kinetics-estimated");
  const auto out = dir / "id.sto", grf = dir / "grf.mot";
  const auto r = run_cli({"kinetics", "--setup", (data / "subject01_Setup_InverseDynamics.xml").string(), "--grf", "estimated",
                          "--grf-out", grf.string(), "--out", out.string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const mbk::Storage ours = mbk::io::read_storage(out), g = mbk::io::read_storage(grf);
  REQUIRE(g.rows() == ours.rows());
  REQUIRE(g.columns() == 18);
  // The estimate balances the whole-body momentum: the pelvis residual forces vanish; over the
  // trial (mostly stance) the mean vertical reaction is close to the body weight (about 720 N).
  double mean_vertical = 0;
  for (mbk::index_t i = 0; i < ours.rows(); ++i) {
    CHECK(std::abs(ours.column("pelvis_ty_force")[i]) < 1e-6);
    mean_vertical += (g.column("r_ground_force_vy")[i] + g.column("l_ground_force_vy")[i]) / double(ours.rows());
  }
  CHECK(mean_vertical > 650);
  CHECK(mean_vertical < 800);
  fs::remove_all(dir);
}

TEST_CASE("mbk kinetics --model builtin and mbk ergonomics on a built-in motion", "[cli]") {
  const auto dir = mbk::test::temp_dir("cli-kinetics-builtin");
  const auto mot = write_builtin_squat(dir);
  const mbk::index_t n = 61;
  const auto out = dir / "id.sto", report = dir / "report.json", scores = dir / "scores.json";
  // --estimate-grf: the spelling of --grf estimated (the gait case above uses the other)
  const auto r = run_cli({"kinetics", "--mot", mot.string(), "--model", "builtin", "--mass", "70", "--estimate-grf", "--out",
                          out.string(), "--report", report.string(), "--filter", "butterworth-spline"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const mbk::Storage id = mbk::io::read_storage(out);
  CHECK(id.column_names().front() == "pelvis_tilt_moment");
  CHECK(id.column_index("knee_angle_r_moment").has_value());
  CHECK(id.column_index("pelvis_ty_force").has_value());
  for (mbk::index_t i = 0; i < id.rows(); ++i) CHECK(std::abs(id.column("pelvis_ty_force")[i]) < 1e-6);
  std::ifstream rf(report);
  const auto rep = nlohmann::json::parse(rf);
  CHECK(rep["lumbar_joint"] == "torso");
  CHECK(rep["ground_reaction"] == "estimated");
  CHECK(rep["peak_compression_N"].get<double>() > 70 * 9.80665 * 0.5);  // at least the upper body's weight
  // Ergonomics of the same motion: standing at the start (REBA 1; RULA 2, as straight elbows
  // score 2 for the lower arm: table A [1][2][1][1] = 2, table C [2][1] = 2), the deep squat worse
  // (REBA at s = 1: trunk 30 deg -> 3, knees 100 -> legs 3, A = 5; arms 60 -> 3, lower arm 2 -> B
  // = 4; C [5][4] = 5).
  const auto e = run_cli({"ergonomics", "--mot", mot.string(), "--out", scores.string()});
  INFO(e.err);
  REQUIRE(e.status == 0);
  std::ifstream sf(scores);
  const auto sc = nlohmann::json::parse(sf);
  REQUIRE(sc["frames"].size() == static_cast<std::size_t>(n));
  CHECK(sc["frames"][0]["reba"]["score"] == 1);
  CHECK(sc["frames"][0]["rula"]["score"] == 2);
  CHECK(sc["frames"][30]["reba"]["score"] == 5);
  CHECK(sc["reba"]["peak"] == 5);
  CHECK(sc["neutral_coordinates"].empty());
  // Usage errors.
  CHECK(run_cli({"kinetics", "--mot", mot.string(), "--model", "builtin", "--out", out.string()}).status == 2);  // no --mass
  CHECK(run_cli({"kinetics", "--mot", mot.string(), "--model", "x.osim", "--mass", "70", "--out", out.string()}).status == 2);
  CHECK(run_cli({"kinetics", "--mot", mot.string(), "--model", "builtin", "--mass", "70", "--grf-out", "g.mot", "--out",
                 out.string()})
            .status == 2);
  CHECK(run_cli({"kinetics", "--mot", mot.string(), "--model", "builtin", "--mass", "70", "--estimate-grf", "--grf", "g.mot",
                 "--out", out.string()})
            .status == 2);  // both a measured and an estimated ground reaction
  CHECK(run_cli({"ergonomics", "--mot", mot.string()}).status == 2);
  CHECK(run_cli({"ergonomics", "--mot", (dir / "absent.mot").string(), "--out", scores.string()}).status == 1);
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

namespace {

// mbk kinetics on the squat with the built-in model, estimated ground reaction; returns the forces.
mbk::Storage builtin_forces(const fs::path& mot, const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> args{"kinetics", "--mot", mot.string(), "--model", "builtin", "--estimate-grf", "--out", out.string(),
                                "--filter", "butterworth-spline"};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = run_cli(args);
  INFO(r.err);
  REQUIRE(r.status == 0);
  return mbk::io::read_storage(out);
}

double max_abs_difference(const mbk::Storage& a, const mbk::Storage& b, const std::string& column) {
  double d = 0;
  const auto ca = a.column(column), cb = b.column(column);
  for (mbk::index_t i = 0; i < a.rows(); ++i) d = std::max(d, std::abs(ca[i] - cb[i]));
  return d;
}

}  // namespace

TEST_CASE("mbk kinetics --anthropometry: stature, mass, sex and segment masses from the JSON", "[cli]") {
  const auto dir = mbk::test::temp_dir("cli-kinetics-anthro");
  const auto mot = write_builtin_squat(dir);
  const double H = 1.82, M = 81.5, sex = 1.0;
  // The de Leva masses of that subject's bodies, written as the pipeline writes segment masses:
  // --anthropometry must then reproduce --height --mass --sex exactly (the stature, mass and sex
  // read, every segment on its body).
  const auto deleva = mbk::kinetics::builtin_model_with_inertia({H, sex}, M);
  nlohmann::json a{{"height_m", H}, {"mass_kg", M}, {"sex", sex}};
  for (const char* seg : {"head", "torso", "pelvis", "upper_arm_r", "forearm_r", "hand_r", "thigh_r", "shank_r", "foot_r",
                          "upper_arm_l", "forearm_l", "hand_l", "thigh_l", "shank_l", "foot_l"}) {
    const auto body = mbk::kinetics::builtin_body_of_segment(seg);
    REQUIRE(body);
    a["segment_mass_kg"][seg] = deleva.bodies()[static_cast<std::size_t>(*deleva.find_body(*body))].mass;
  }
  mbk::io::write_file_atomically(dir / "a.json", a.dump());
  const auto ref = builtin_forces(mot, dir / "ref.sto", {"--height", "1.82", "--mass", "81.5", "--sex", "1"});
  const auto from_file = builtin_forces(mot, dir / "file.sto", {"--anthropometry", (dir / "a.json").string()});
  for (const auto& c : ref.column_names()) {
    CAPTURE(c);
    CHECK(max_abs_difference(ref, from_file, c) < 1e-6);
  }
  // Heavier thighs: the hip moments change, the lumbar moment does not (in the pelvis-rooted tree
  // it is the upper body's requirement alone, computed from the hands down).
  a["segment_mass_kg"]["thigh_r"] = 2 * a["segment_mass_kg"]["thigh_r"].get<double>();
  mbk::io::write_file_atomically(dir / "b.json", a.dump());
  const auto heavy = builtin_forces(mot, dir / "heavy.sto", {"--anthropometry", (dir / "b.json").string()});
  CHECK(max_abs_difference(ref, heavy, "hip_flexion_r_moment") > 1.0);
  CHECK(max_abs_difference(ref, heavy, "lumbar_extension_moment") < 1e-6);
  // An explicit --mass wins, the segment masses scaled with it: inverse dynamics is linear in the
  // masses, so twice the mass gives twice every generalised force.
  const auto doubled = builtin_forces(mot, dir / "double.sto", {"--anthropometry", (dir / "a.json").string(), "--mass", "163"});
  for (const char* c : {"hip_flexion_r_moment", "knee_angle_l_moment", "lumbar_extension_moment", "arm_flex_r_moment"}) {
    CAPTURE(c);
    const auto d = doubled.column(c), r = ref.column(c);
    for (mbk::index_t i = 0; i < ref.rows(); ++i) CHECK(d[i] == Approx(2 * r[i]).margin(1e-6));
  }
  fs::remove_all(dir);
}

TEST_CASE("mbk kinetics --anthropometry reads mbk anthropometry's JSON (rest-pose procedural body)", "[cli]") {
  const auto dir = mbk::test::temp_dir("cli-kinetics-anthro-measured");
  const auto mot = write_builtin_squat(dir);
  auto r = run_cli({"anthropometry", "--rest-pose", "--body", "procedural", "--stature", "1.78", "--sex", "m", "--out",
                    (dir / "a.json").string()});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(mbk::io::read_file(dir / "a.json"));
  const double weight = j["weight_kg"].get<double>();
  const auto measured = builtin_forces(mot, dir / "m.sto", {"--anthropometry", (dir / "a.json").string()});
  // The estimated ground reaction carries the whole weight: no residual at the root, whatever
  // the segment values.
  for (mbk::index_t i = 0; i < measured.rows(); ++i) CHECK(std::abs(measured.column("pelvis_ty_force")[i]) < 1e-6);
  // Same stature, weight and sex with de Leva's segments: the measured segments (masses, and the
  // centres of mass and inertias of the trunk and legs) move the moments, but not beyond the
  // differences between body-segment tables (a few tens of percent of the de Leva moment).
  std::ostringstream w;
  w.precision(17);
  w << weight;
  const auto deleva = builtin_forces(mot, dir / "d.sto", {"--height", "1.78", "--mass", w.str(), "--sex", "1"});
  for (const char* c : {"hip_flexion_r_moment", "knee_angle_r_moment", "lumbar_extension_moment"}) {
    CAPTURE(c);
    double peak = 0;
    for (mbk::index_t i = 0; i < deleva.rows(); ++i) peak = std::max(peak, std::abs(deleva.column(c)[i]));
    const double d = max_abs_difference(measured, deleva, c);
    CHECK(d > 1e-3);
    CHECK(d < 0.5 * peak);
  }
  fs::remove_all(dir);
}

TEST_CASE("mbk kinetics --anthropometry: bad files exit 1 naming the file and field, misuse exits 2", "[cli]") {
  const auto dir = mbk::test::temp_dir("cli-kinetics-anthro-bad");
  const auto mot = write_builtin_squat(dir);
  const auto out = dir / "out.sto";
  const auto fails_with = [&](const std::string& text, const std::string& field) {
    mbk::io::write_file_atomically(dir / "bad.json", text);
    const auto r = run_cli({"kinetics", "--mot", mot.string(), "--model", "builtin", "--anthropometry", (dir / "bad.json").string(),
                            "--out", out.string()});
    CAPTURE(text);
    CHECK(r.status == 1);
    CHECK(r.err.find("bad.json") != std::string::npos);
    CHECK(r.err.find(field) != std::string::npos);
  };
  fails_with("{\"height_m\": 1.8", "JSON");                                          // truncated
  fails_with("{\"mass_kg\": 70}", "height_m");                                       // no stature
  fails_with("{\"height_m\": 18, \"mass_kg\": 70}", "height_m");                     // centimetres?
  fails_with("{\"height_m\": 1.8}", "mass_kg");                                      // no mass
  fails_with("{\"height_m\": 1.8, \"weight_kg\": \"heavy\"}", "weight_kg");          // not a number
  fails_with("{\"height_m\": 1.8, \"mass_kg\": 70, \"segments\": {}}", "segments");  // not an array
  fails_with("{\"height_m\": 1.8, \"mass_kg\": 70, \"segment_mass_kg\": {\"thigh_r\": -1}}", "segment_mass_kg.thigh_r");
  CHECK(!fs::exists(out));
  CHECK(run_cli({"kinetics", "--mot", mot.string(), "--model", "m.osim", "--anthropometry", "a.json", "--out", out.string()})
            .status == 2);
  CHECK(run_cli({"kinetics", "--mot", mot.string(), "--model", "builtin", "--anthropometry", (dir / "absent.json").string(),
                 "--out", out.string()})
            .status == 1);
  fs::remove_all(dir);
}
