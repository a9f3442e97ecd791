// Body-segment inertial parameter tables and their scaling (kinetics/segment_parameters.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "mbk/kinetics/segment_parameters.hpp"
#include "support/eigen_matchers.hpp"
#include "support/random.hpp"

using namespace mbk;
using namespace mbk::kinetics;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
double mass_fraction(const segment_table& t, const char* s) { return t.find(s).value().mass; }

double whole_body(const segment_table& t, const char* head, const char* trunk) {
  double limbs = 0;
  for (const char* s : {"upper_arm", "forearm", "hand", "thigh", "shank", "foot"}) limbs += mass_fraction(t, s);
  return mass_fraction(t, head) + mass_fraction(t, trunk) + 2 * limbs;
}
}  // namespace

TEST_CASE("de Leva 1996 mass fractions sum to the published totals (100.00 % male, 99.99 % female)") {
  CHECK_THAT(whole_body(de_leva_1996(sex::male), "head", "trunk"), WithinAbs(1.0, 1e-12));
  CHECK_THAT(whole_body(de_leva_1996(sex::female), "head", "trunk"), WithinAbs(0.9999, 1e-12));
  // The upper, middle and lower trunk are a split of the trunk (Table 4).
  for (const sex s : {sex::male, sex::female}) {
    const auto t = de_leva_1996(s);
    CHECK_THAT(mass_fraction(t, "upper_trunk") + mass_fraction(t, "middle_trunk") + mass_fraction(t, "lower_trunk"),
               WithinAbs(mass_fraction(t, "trunk"), 1e-12));
  }
  // Spot values of Table 4 (male thigh: 14.16 %, CoM 40.95 % from the hip, radii 32.9 / 32.9 / 14.9 %).
  const auto thigh = de_leva_1996(sex::male).find("thigh").value();
  CHECK(thigh.mass == Approx(0.1416));
  CHECK(thigh.com == Approx(0.4095));
  CHECK(thigh.r_sagittal == Approx(0.329));
  CHECK(thigh.r_longitudinal == Approx(0.149));
  CHECK(thigh.proximal == "HJC");
}

TEST_CASE("Dempster (Winter 2009 Table 4.1) fractions add up: body = 1, trunk = thorax + abdomen + pelvis") {
  const auto t = dempster_winter();
  CHECK_THAT(whole_body(t, "head_and_neck", "trunk"), WithinAbs(1.0, 1e-12));
  CHECK_THAT(mass_fraction(t, "thorax") + mass_fraction(t, "abdomen") + mass_fraction(t, "pelvis"),
             WithinAbs(mass_fraction(t, "trunk"), 1e-12));
  // Composite segments are the sums of their parts.
  CHECK_THAT(mass_fraction(t, "forearm") + mass_fraction(t, "hand"), WithinAbs(mass_fraction(t, "forearm_and_hand"), 1e-12));
  CHECK_THAT(mass_fraction(t, "thigh") + mass_fraction(t, "shank") + mass_fraction(t, "foot"),
             WithinAbs(mass_fraction(t, "total_leg"), 1e-12));
  CHECK(std::isnan(t.find("thigh")->r_longitudinal));
  CHECK_FALSE(t.find("wing").has_value());
}

TEST_CASE("Scaling a segment: mass, centre and principal inertia in OpenSim's axes") {
  // A 80 kg man's thigh, 0.42 m long, hanging along -y from the hip at the origin.
  const segment_geometry g{Vector3d::Zero(), Vector3d(0, -0.42, 0), Vector3d::UnitX()};
  const auto row = de_leva_1996(sex::male).find("thigh").value();
  const mass_properties p = scale_segment(row, 80.0, g);
  CHECK_THAT(p.mass, WithinRel(0.1416 * 80.0, 1e-12));
  CHECK_THAT(p.center.y(), WithinRel(-0.4095 * 0.42, 1e-12));
  // I_xx = m (r_sag L)^2 about the anteroposterior axis, I_yy longitudinal, I_zz mediolateral.
  const double m = p.mass, L = 0.42;
  CHECK_THAT(p.inertia(0, 0), WithinRel(m * std::pow(0.329 * L, 2), 1e-12));
  CHECK_THAT(p.inertia(1, 1), WithinRel(m * std::pow(0.149 * L, 2), 1e-12));
  CHECK_THAT(p.inertia(2, 2), WithinRel(m * std::pow(0.329 * L, 2), 1e-12));
  CHECK_THAT(p.inertia(0, 1), WithinAbs(0.0, 1e-15));
}

TEST_CASE("Scaled inertia rotates with the segment frame (property: R I R^T, invariants kept)") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto row = de_leva_1996(sex::female).find("forearm").value();
  const segment_geometry g0{Vector3d(0, 0.1, 0), Vector3d(0, -0.16, 0), Vector3d::UnitX()};
  const Matrix3d R = Eigen::Quaterniond(Eigen::Vector4d(test::random_vector(rng, -1, 1).homogeneous()).normalized())
                         .toRotationMatrix();
  const Vector3d shift = test::random_vector(rng, -1, 1);
  // The same segment described in a rotated, shifted frame; the anterior hint need not be
  // orthogonal to the axis.
  const segment_geometry g1{R * g0.proximal + shift, R * g0.distal + shift,
                            R * (g0.anterior + 0.3 * Vector3d::UnitY())};
  const auto p0 = scale_segment(row, 61.0, g0), p1 = scale_segment(row, 61.0, g1);
  CHECK_THAT(p1.mass, WithinRel(p0.mass, 1e-14));
  CHECK_THAT(p1.center, test::IsNear(Vector3d(R * p0.center + shift), 1e-12));
  CHECK_THAT(p1.inertia, test::IsNear(Matrix3d(R * p0.inertia * R.transpose()), 1e-12));
  CHECK_THAT(p1.inertia.trace(), WithinRel(p0.inertia.trace(), 1e-12));
}

TEST_CASE("Dempster rows borrow de Leva's longitudinal radius, bad geometry and masses are rejected") {
  const segment_geometry g{Vector3d::Zero(), Vector3d(0, -0.4, 0), Vector3d::UnitX()};
  const auto p = scale_segment(dempster_winter(), "thigh", 70.0, g, sex::male);
  CHECK_THAT(p.inertia(1, 1), WithinRel(7.0 * std::pow(0.149 * 0.4, 2), 1e-12));
  CHECK_THAT(p.inertia(0, 0), WithinRel(7.0 * std::pow(0.323 * 0.4, 2), 1e-12));
  // The thorax has no published radius at all.
  CHECK_THROWS_AS(scale_segment(dempster_winter(), "thorax", 70.0, g), mbk::invalid_argument);
  CHECK_THROWS_AS(scale_segment(dempster_winter(), "tail", 70.0, g), mbk::invalid_argument);
  const auto row = de_leva_1996(sex::male).find("shank").value();
  CHECK_THROWS_AS(scale_segment(row, -1.0, g), mbk::invalid_argument);
  CHECK_THROWS_AS(scale_segment(row, std::nan(""), g), mbk::invalid_argument);
  CHECK_THROWS_AS(scale_segment(row, 70.0, segment_geometry{Vector3d::Zero(), Vector3d::Zero(), Vector3d::UnitX()}),
                  mbk::invalid_argument);
  CHECK_THROWS_AS(scale_segment(row, 70.0, segment_geometry{Vector3d::Zero(), Vector3d(0, -0.4, 0), Vector3d::UnitY()}),
                  mbk::invalid_argument);
}
