// The measurement engine on solids with closed-form answers: a tessellated cylinder "limb" with
// joints on its axis (circumference = the inscribed polygon's perimeter, lengths, two segments
// of exact prism volumes and inertias), and the failure reports (a cut that cannot separate).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "mbk/anthropometry/measure.hpp"
#include "mbk/mesh/primitives.hpp"

using namespace mbk;
using namespace mbk::anthropometry;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double pi = std::numbers::pi;

/// A cylinder of radius r from z = 0 to 1 (32 sides, 20 bands) with joints a, b, c on its axis
/// at z = 0.1, 0.5, 0.9, and definitions that measure it.
struct limb {
  double r = 0.05;
  int sides = 32;
  mesh::triangle_mesh<double> m = mesh::make_cylinder(r, 1.0, sides, 20);
  std::vector<Vector3d> joints = {{0, 0, 0.1}, {0, 0, 0.5}, {0, 0, 0.9}};
  model_names names{{"a", "b", "c"}, {{"bottom", 21 * 32}, {"top", 21 * 32 + 1}}};
  definitions defs() const {
    definitions d;
    d.body = "limb";
    d.circumferences = {{"mid", on_segment("a", "b", 0.5), "a", "b", 0.2}, {"whole_mesh", on_segment("b", "c", 0.4), "a", "c", 0}};
    d.lengths = {{"height", highest_near("c", 0.2), lowest_near("a", 0.2)}, {"ab", at_joint("a"), at_joint("b")},
                 {"landmarks", at_landmark("top"), mean_of({at_landmark("bottom"), at_landmark("top")})}};
    d.boundaries = {{"b", "b", "a", "b", "", 0, 0.1, "", ""}};
    d.segments = {{"lower", on_segment("a", "b", 0.5)}, {"upper", on_segment("b", "c", 0.5)}};
    d.torso = {"lower"};
    d.left_arm = {"upper"};
    d.right_arm = {"upper"};
    d.gas_segment = "";
    return d;
  }
};

}  // namespace

TEST_CASE("measure: circumference, lengths, volume and segments of a cylinder", "[anthropometry][measure]") {
  const limb L;
  const plan p = make_plan(L.defs(), L.names, L.m.vertices, L.m.faces, L.joints);
  REQUIRE(p.circumferences[0].faces.size() > 0);
  CHECK(p.circumferences[0].faces.size() < L.m.faces.size());  // a subset around the point
  measure_workspace ws;
  weight_options w;
  w.model = weight_model::density_only;
  w.density_kg_m3 = 1000;
  const auto r = measure(p, L.m.vertices, L.m.faces, L.joints, w, ws);
  CHECK(r.warnings.empty());
  const double polygon = 2 * L.sides * L.r * std::sin(pi / L.sides);
  for (const char* name : {"mid", "whole_mesh"}) {
    const auto* c = r.circumference(name);
    REQUIRE(c);
    REQUIRE(c->ok);
    CHECK_THAT(c->tape_m, WithinRel(polygon, 1e-12));
    CHECK_THAT(c->loop_m, WithinRel(polygon, 1e-12));
  }
  CHECK_THAT(r.length("height"), WithinRel(1.0, 1e-14));
  CHECK_THAT(r.height_m, WithinRel(1.0, 1e-14));
  CHECK_THAT(r.length("ab"), WithinRel(0.4, 1e-14));
  CHECK_THAT(r.length("landmarks"), WithinRel(0.5, 1e-14));
  CHECK(std::isnan(r.length("no such length")));
  // Volume: the regular prism; two segments cut at z = 0.5, each a prism of height 0.5.
  const double area = 0.5 * L.sides * L.r * L.r * std::sin(2 * pi / L.sides);
  CHECK_THAT(r.volume_m3, WithinRel(area, 1e-12));
  CHECK_THAT(r.weight.weight_kg, WithinRel(1000 * area, 1e-12));
  const auto* lower = r.segment("lower");
  const auto* upper = r.segment("upper");
  REQUIRE(lower);
  REQUIRE(upper);
  REQUIRE(lower->ok);
  REQUIRE(upper->ok);
  CHECK_THAT(lower->volume_m3, WithinRel(area / 2, 1e-12));
  CHECK_THAT(upper->mass_kg, WithinRel(1000 * area / 2, 1e-12));
  CHECK_THAT(lower->centre_of_mass.z(), WithinRel(0.25, 1e-12));
  CHECK_THAT(upper->centre_of_mass.z(), WithinRel(0.75, 1e-12));
  // Inertia of a prism of height h about its centre: I_zz = rho h J, I_xx = rho h (J/2 + A h^2/12).
  const double J = area * L.r * L.r * (2 + std::cos(2 * pi / L.sides)) / 6, h = 0.5, m = 1000 * area * h;
  CHECK_THAT(lower->inertia_kg_m2(2, 2), WithinRel(1000 * h * J, 1e-10));
  CHECK_THAT(lower->inertia_kg_m2(0, 0), WithinRel(1000 * h * J / 2 + m * h * h / 12, 1e-10));
  CHECK_THAT(lower->inertia_kg_m2(0, 1), WithinAbs(0, 1e-12));
  CHECK_THAT(r.torso_kg, WithinRel(m, 1e-12));
  CHECK_THAT(r.left_arm_kg, WithinRel(m, 1e-12));
  CHECK(r.unassigned_volume_m3 == 0);
  // The workspace is reused: the same result on a second call.
  const auto again = measure(p, L.m.vertices, L.m.faces, L.joints, w, ws);
  CHECK(again.volume_m3 == r.volume_m3);
  CHECK(again.segment("upper")->mass_kg == upper->mass_kg);
}

TEST_CASE("measure is invariant to a rigid motion of the posed body", "[anthropometry][measure]") {
  const limb L;
  const plan p = make_plan(L.defs(), L.names, L.m.vertices, L.m.faces, L.joints);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Vector3d t(0.3, -1.2, 2.0);
  auto moved = L.m;
  for (auto& v : moved.vertices) v = R * v + t;
  auto joints = L.joints;
  for (auto& j : joints) j = R * j + t;
  measure_workspace ws;
  const auto a = measure(p, L.m.vertices, L.m.faces, L.joints, {}, ws);
  const auto b = measure(p, moved.vertices, moved.faces, joints, {}, ws);
  CHECK_THAT(b.circumference("mid")->tape_m, WithinRel(a.circumference("mid")->tape_m, 1e-12));
  CHECK_THAT(b.volume_m3, WithinRel(a.volume_m3, 1e-12));
  CHECK_THAT(b.weight.weight_kg, WithinRel(a.weight.weight_kg, 1e-12));
  CHECK_THAT(b.segment("upper")->mass_kg, WithinRel(a.segment("upper")->mass_kg, 1e-12));
  const Vector3d com = R * a.segment("upper")->centre_of_mass + t;
  CHECK((b.segment("upper")->centre_of_mass - com).norm() < 1e-12);
}

TEST_CASE("measure reports what it cannot do", "[anthropometry][measure]") {
  SECTION("a boundary that does not separate its segments: both NaN, with a warning") {
    // A torus cut once through its tube stays one part: both segment points lie in it.
    const auto m = mesh::make_torus(1.0, 0.2, 48, 16);
    const std::vector<Vector3d> joints = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
    const model_names names{{"a", "b", "c"}, {}};
    definitions d;
    d.lengths = {{"height", at_joint("a"), at_joint("c")}};
    d.boundaries = {{"cut", "a", "a", "b", "", 0, 0, "", ""}};
    d.segments = {{"one", at_joint("b")}, {"two", at_joint("c")}};
    d.gas_segment = "";
    const plan p = make_plan(d, names, m.vertices, m.faces, joints);
    measure_workspace ws;
    const auto r = measure(p, m.vertices, m.faces, joints, {}, ws);
    CHECK_FALSE(r.segment("one")->ok);
    CHECK(std::isnan(r.segment("two")->mass_kg));
    CHECK(r.warnings.size() == 2);
    CHECK(r.volume_m3 > 0);
  }
  SECTION("unknown names and wrong sizes are invalid arguments") {
    const limb L;
    auto d = L.defs();
    d.circumferences[0].axis_to = "elbow";
    CHECK_THROWS_AS(make_plan(d, L.names, L.m.vertices, L.m.faces, L.joints), mbk::invalid_argument);
    d = L.defs();
    d.lengths[2].a = at_landmark("nose");
    CHECK_THROWS_AS(make_plan(d, L.names, L.m.vertices, L.m.faces, L.joints), mbk::invalid_argument);
    d = L.defs();
    d.torso = {"trunk"};
    CHECK_THROWS_AS(make_plan(d, L.names, L.m.vertices, L.m.faces, L.joints), mbk::invalid_argument);
    d = L.defs();
    d.lengths[0].a = highest_near("c", 1e-6);  // no vertex that close to the axis
    CHECK_THROWS_AS(make_plan(d, L.names, L.m.vertices, L.m.faces, L.joints), mbk::invalid_argument);
    const plan p = make_plan(L.defs(), L.names, L.m.vertices, L.m.faces, L.joints);
    measure_workspace ws;
    std::vector<Vector3d> two_joints(2, Vector3d::Zero());
    CHECK_THROWS_AS(measure(p, L.m.vertices, L.m.faces, two_joints, {}, ws), mbk::invalid_argument);
  }
}

TEST_CASE("the standard definitions resolve for each body model's joint names", "[anthropometry][definitions]") {
  for (const auto& d : {procedural_definitions(), makehuman_definitions(), smplx_definitions()}) {
    CAPTURE(d.body);
    CHECK(d.circumferences.size() == 14);  // head, neck, chest, waist + 5 per side
    std::vector<std::string> expected = {"head", "neck", "chest", "waist", "wrist", "forearm", "thigh", "calf", "ankle"};
    for (const auto& n : expected) {
      bool found = false;
      for (const auto& c : d.circumferences) found = found || c.name == n;
      CHECK(found);
    }
    CHECK(d.segments.size() == 15);
    CHECK(d.boundaries.size() == 14);
  }
}
