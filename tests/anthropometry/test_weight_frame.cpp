// Weight models (density only, the paper's Eq. 5 as written, body fat from BMI by Deurenberg and
// Siri with the gas volume removed) and the choice of the anthropometry frame.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "mbk/anthropometry/frame_selection.hpp"
#include "mbk/anthropometry/weight.hpp"
#include "mbk/io/trc.hpp"
#include "support/random.hpp"
#include "support/shared_data.hpp"

using namespace mbk;
using namespace mbk::anthropometry;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("WHO BMI categories and their medians", "[anthropometry][weight]") {
  CHECK(classify_bmi(18.49) == bmi_category::underweight);
  CHECK(classify_bmi(18.5) == bmi_category::normal);
  CHECK(classify_bmi(24.99) == bmi_category::normal);
  CHECK(classify_bmi(25.0) == bmi_category::overweight);
  CHECK(classify_bmi(30.0) == bmi_category::obese);
  CHECK(bmi_category_median(bmi_category::normal) == 21.75);
  CHECK(bmi_category_median(bmi_category::overweight) == 27.5);
}

TEST_CASE("density_only and the paper's Eq. 5 as written", "[anthropometry][weight]") {
  const double V = 0.080, h = 1.75;  // w_ext = 78.8 kg, BMI 25.73: overweight (median 27.5)
  weight_options o;
  o.model = weight_model::density_only;
  const auto d = estimate_weight(V, h, o);
  CHECK_THAT(d.weight_kg, WithinRel(78.8, 1e-14));
  CHECK_THAT(d.density_kg_m3, WithinRel(985.0, 1e-14));
  o.model = weight_model::paper_eq5;
  const auto p = estimate_weight(V, h, o);
  // w = w_ext + (BMI_cal - 27.5) h^2 = 2 w_ext - 27.5 h^2.
  CHECK_THAT(p.weight_kg, WithinRel(2 * 78.8 - 27.5 * h * h, 1e-14));
  // As written, a BMI above its category's median moves further up, below it further down.
  CHECK(p.weight_kg < d.weight_kg);  // 25.73 < 27.5: pushed down, away from the median
  o.density_kg_m3 = 1000;
  const auto q = estimate_weight(0.095, h, o);  // BMI 31.0 > 32.5? no: 31.0 < 32.5, down again
  CHECK_THAT(q.weight_kg, WithinRel(2 * 95.0 - 32.5 * h * h, 1e-14));
  CHECK_THROWS_AS(estimate_weight(-1, h, o), mbk::invalid_argument);
  CHECK_THROWS_AS(estimate_weight(V, std::nan(""), o), mbk::invalid_argument);
}

TEST_CASE("body-fat model: a fixed point of Deurenberg + Siri with the gas volume removed", "[anthropometry][weight]") {
  const double h = 1.756, age = 30;
  weight_options o;
  o.model = weight_model::body_fat;
  o.subject_sex = sex::male;
  o.age_years = age;
  SECTION("the result satisfies its own equations") {
    const double V = 0.085;
    const auto e = estimate_weight(V, h, o);
    REQUIRE(e.converged);
    CHECK(e.iterations < 20);
    const double bmi = e.weight_kg / (h * h);
    const double bf = 1.2 * bmi + 0.23 * age - 10.8 - 5.4;
    const double D = 495.0 / (bf + 450.0) * 1000.0;
    const double gas = (2.34 * h + 0.009 * age - 1.09 + 0.35) / 1000.0;
    CHECK_THAT(e.gas_volume_m3, WithinRel(gas, 1e-14));
    CHECK_THAT(e.body_fat_percent, WithinRel(bf, 1e-9));
    CHECK_THAT(e.weight_kg, WithinRel(D * (V - gas), 1e-9));
    CHECK(e.density_kg_m3 < e.tissue_density_kg_m3);  // the mesh encloses air
  }
  SECTION("a body built from a known mass and fat is recovered") {
    // Forward: an 85.5 kg man of 1.756 m (ANSUR II means), BF% by Deurenberg, tissue volume by
    // Siri, plus the predicted gas: the mesh volume such a body would have.
    const double w = 85.5, bf = 1.2 * w / (h * h) + 0.23 * age - 10.8 - 5.4;
    const double V = w / (495.0 / (bf + 450.0) * 1000.0) + predicted_gas_volume_m3(h, age, sex::male);
    const auto e = estimate_weight(V, h, o);
    CHECK_THAT(e.weight_kg, WithinRel(w, 1e-9));
    // density_only at 985 kg/m^3 is off by a few percent on the same body.
    weight_options d;
    d.model = weight_model::density_only;
    CHECK(std::abs(estimate_weight(V, h, d).weight_kg - w) > 0.01 * w);
  }
  SECTION("heavier bodies are less dense; unknown sex and age are averaged / assumed") {
    const auto lean = estimate_weight(0.060, h, o), heavy = estimate_weight(0.120, h, o);
    CHECK(heavy.tissue_density_kg_m3 < lean.tissue_density_kg_m3);
    weight_options u;
    u.model = weight_model::body_fat;
    const auto e = estimate_weight(0.085, h, u);
    CHECK(e.age_years_used == 30);
    o.subject_sex = sex::female;
    const auto f = estimate_weight(0.085, h, o);
    o.subject_sex = sex::male;
    const auto m = estimate_weight(0.085, h, o);
    CHECK(f.weight_kg < e.weight_kg);  // women carry more fat at equal BMI: lower density
    CHECK(e.weight_kg < m.weight_kg);
    o.age_years = -3;
    CHECK_THROWS_AS(estimate_weight(0.085, h, o), mbk::invalid_argument);
  }
}

namespace {

/// A stick figure (BODY_25B marker names, Y up) with the given hip flexion, knee flexion and
/// arm abduction (radians), for frame-selection tests. The shoulders are right above the hips, so
/// a straight stance scores exactly 0 (a real body's wider shoulders add a constant).
void set_pose(MarkerTrajectory& t, index_t f, double hip_flexion, double knee_flexion, double abduction) {
  auto put = [&](const char* name, const Vector3d& p) { t.at(f, *t.marker_index(name)) = p; };
  for (int side : {-1, 1}) {
    const std::string s = side < 0 ? "R" : "L";
    const Vector3d hip(0, 0.9, side * 0.09);
    // Thigh rotated forward (towards +x) by the hip flexion, shank back by the knee flexion.
    const Vector3d knee = hip + 0.42 * Vector3d(std::sin(hip_flexion), -std::cos(hip_flexion), 0);
    const double shank = hip_flexion - knee_flexion;
    const Vector3d ankle = knee + 0.4 * Vector3d(std::sin(shank), -std::cos(shank), 0);
    const Vector3d shoulder(0, 1.42, side * 0.09);
    const Vector3d elbow = shoulder + 0.3 * Vector3d(0, -std::cos(abduction), side * std::sin(abduction));
    put((s + "Hip").c_str(), hip);
    put((s + "Knee").c_str(), knee);
    put((s + "Ankle").c_str(), ankle);
    put((s + "Shoulder").c_str(), shoulder);
    put((s + "Elbow").c_str(), elbow);
  }
}

}  // namespace

TEST_CASE("frame selection picks the straightest stance, then the T-pose", "[anthropometry][frame]") {
  const std::vector<std::string> names = {"RHip", "RKnee", "RAnkle", "LHip", "LKnee", "LAnkle",
                                          "RShoulder", "RElbow", "LShoulder", "LElbow", "Nose"};
  const double deg = std::numbers::pi / 180;
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  MarkerTrajectory t(names, 40, 60.0);
  std::uniform_int_distribution<index_t> pick(0, 39);
  const index_t straight = pick(rng);
  for (index_t f = 0; f < 40; ++f) {
    if (f == straight) {
      set_pose(t, f, 0.0, 0.0, 10 * deg);
    } else {
      set_pose(t, f, test::uniform(rng, 5, 60) * deg, test::uniform(rng, 5, 60) * deg, test::uniform(rng, 0, 90) * deg);
    }
  }
  auto c = select_anthropometry_frame(t);
  REQUIRE(c.ok());
  CHECK(c.value.frame == straight);
  CHECK_THAT(c.value.score.hip_r, WithinAbs(0, 1e-12));
  CHECK_THAT(c.value.score.knee_l, WithinAbs(0, 1e-12));
  // Among equally straight stances the T-pose wins; a frame with a missing marker never does.
  index_t tpose = (straight + 7) % 40;
  set_pose(t, tpose, 0.0, 0.0, 90 * deg);
  c = select_anthropometry_frame(t);
  CHECK(c.value.frame == tpose);
  CHECK_THAT(c.value.score.arms, WithinAbs(0, 1e-12));
  t.at(tpose, *t.marker_index("LKnee")).setConstant(std::nan(""));
  c = select_anthropometry_frame(t);
  CHECK(c.value.frame == straight);
  CHECK(std::isnan(c.value.totals[static_cast<std::size_t>(tpose)]));
}

TEST_CASE("frame selection reports missing markers and empty trajectories", "[anthropometry][frame]") {
  MarkerTrajectory no_knees({"RHip", "LHip", "RShoulder", "LShoulder", "RAnkle", "LAnkle"}, 3, 30.0);
  CHECK(select_anthropometry_frame(no_knees).status == frame_status::no_markers);
  MarkerTrajectory all_missing({"RHip", "RKnee", "RAnkle", "LHip", "LKnee", "LAnkle", "RShoulder", "LShoulder"}, 5, 30.0);
  const auto c = select_anthropometry_frame(all_missing);
  CHECK(c.status == frame_status::no_complete_frame);
  CHECK(c.value.frame == -1);
}

TEST_CASE("frame selection on the Pose2Sim demo: the static trial stands straighter than the balancing one",
          "[anthropometry][frame][shared]") {
  const std::string dir = "pose2sim-demo/S00_P00_SingleParticipant/";
  const std::string stat = dir + "S00_P00_T00_StaticTrial/pose-3d/S00_P00_T00_StaticTrial_0-12_filt_butterworth.trc";
  const std::string bal = dir + "S00_P00_T01_BalancingTrial/pose-3d/S00_P00_T01_BalancingTrial_0-100_filt_butterworth.trc";
  MBK_REQUIRE_SHARED(stat);
  MBK_REQUIRE_SHARED(bal);
  const auto s = select_anthropometry_frame(io::read_trc(test::shared_path(stat)));
  const auto b = select_anthropometry_frame(io::read_trc(test::shared_path(bal)));
  REQUIRE(s.ok());
  REQUIRE(b.ok());
  CAPTURE(s.value.frame, s.value.score.total(), b.value.frame, b.value.score.total());
  // Standing still: every joint within 15 degrees of straight on the chosen frame; and the
  // balancing trial's every frame is less straight than the static trial's best.
  for (double a : {s.value.score.hip_r, s.value.score.hip_l, s.value.score.knee_r, s.value.score.knee_l})
    CHECK(a < 15 * std::numbers::pi / 180);
  CHECK(s.value.score.total() < b.value.score.total());
}
