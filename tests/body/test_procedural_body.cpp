// The built-in procedural body: a closed, oriented 2-manifold of genus 0 without self-
// intersections over its shape range; exact stature; joints equal to the proportion tables;
// mean female and male masses close to ANSUR II's; landmarks where the tables put them; and
// skinning that carries each limb with its joints.
#include <catch2/catch.hpp>

#include <random>

#include "body_test_support.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/self_intersection.hpp"
#include "mbk/mesh/topology.hpp"
#include "mbk/mesh/vertex_manifold.hpp"
#include "support/random.hpp"

using namespace mbk;
using namespace mbk::body;
namespace P = mbk::body::proportions;

namespace {
const body_model<double>& procedural() {
  static const body_model<double> m = make_procedural_body<double>();
  return m;
}
RowsX3<double> vertices_of(const body_model<double>& m, const body_parameters<double>& p) {
  body_workspace<double> ws(m);
  RowsX3<double> v(m.vertices(), 3);
  forward(m, p, ws, v);
  return v;
}
body_parameters<double> shaped(const body_model<double>& m, const procedural_shape& s) {
  body_parameters<double> p(m);
  p.beta = procedural_beta(s);
  return p;
}
/// A shape drawn uniformly from the procedural body's stated range: stature 1.45-2.05 m, girth
/// -0.25 to +0.35 (waist girth -25 % to +35 %), any sex.
procedural_shape random_shape_in_range(std::mt19937& rng) {
  return {mbk::test::uniform(rng, 1.45, 2.05), mbk::test::uniform(rng, -0.25, 0.35), mbk::test::uniform(rng, -1.0, 1.0)};
}
}  // namespace

TEST_CASE("Procedural body is a closed oriented genus-0 2-manifold at every subdivision level", "[body][procedural]") {
  for (int level = 0; level <= 3; ++level) {
    CAPTURE(level);
    const auto m = make_procedural_body<double>({level});
    const auto rep = mesh::check_closed_manifold(m.faces.rowwise(), m.vertices());
    CAPTURE(rep.describe());
    CHECK(rep.ok());
    CHECK(rep.euler_characteristic() == 2);  // genus 0: one sphere-like surface
    CHECK(rep.vertices == m.vertices());     // no unused vertex
    CHECK(mesh::count_non_manifold_vertices(m.faces.rowwise(), m.vertices()) == 0);
    CHECK(mesh::signed_volume(m.template_vertices.rowwise(), m.faces.rowwise()) > 0);  // normals outwards
  }
  CHECK(procedural().vertices() > 7000);
  CHECK(procedural().joints() == P::joint_count);
}

TEST_CASE("Procedural body over its shape range: exact stature, positive faces, no self-intersection", "[body][procedural]") {
  // Shape range: stature 1.45-2.05 m, girth -0.25 to +0.35 (waist girth -25 % to +35 %), any sex.
  const auto seed = GENERATE(take(12, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const procedural_shape s = random_shape_in_range(rng);
  CAPTURE(s.stature, s.girth, s.sex);
  const auto& m = procedural();
  const auto v = vertices_of(m, shaped(m, s));
  CHECK(v.col(2).minCoeff() == Approx(0.0).margin(1e-12));
  CHECK(v.col(2).maxCoeff() == Approx(s.stature).epsilon(1e-12));
  double min_area = 1e9;
  for (index_t f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = v.row(m.faces(f, 0)), b = v.row(m.faces(f, 1)), c = v.row(m.faces(f, 2));
    min_area = std::min(min_area, 0.5 * (b - a).cross(c - a).norm());
  }
  CHECK(min_area > 1e-8);  // m^2: no collapsed triangle
  CHECK(mesh::count_self_intersections(v.rowwise(), m.faces.rowwise()) == 0);
  // Mass grows with girth at fixed stature and sex.
  auto s2 = s;
  s2.girth += 0.05;
  CHECK(mesh::signed_volume(vertices_of(m, shaped(m, s2)).rowwise(), m.faces.rowwise()) >
        mesh::signed_volume(v.rowwise(), m.faces.rowwise()));
}

TEST_CASE("Procedural mean bodies weigh what ANSUR II's mean subjects weigh", "[body][procedural]") {
  // Reference: ANSUR II means (Gordon et al. 2014): women 1.629 m / 67.8 kg, men 1.756 m /
  // 85.5 kg. At the method's density of 985 kg/m^3 the mean bodies (girth 0) are within 3 %.
  const auto& m = procedural();
  for (double sex : {-1.0, 1.0}) {
    CAPTURE(sex);
    const double H = P::mean_stature.at(sex);
    const auto v = vertices_of(m, shaped(m, {H, 0.0, sex}));
    const double mass = 985.0 * mesh::signed_volume(v.rowwise(), m.faces.rowwise());
    CHECK(mass == Approx(P::mean_mass.at(sex)).epsilon(0.03));
  }
}

TEST_CASE("Procedural joints are the proportion tables times stature, arms in the A pose", "[body][procedural]") {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const procedural_shape s{mbk::test::uniform(rng, 1.4, 2.1), mbk::test::uniform(rng, -0.3, 0.4),
                           mbk::test::uniform(rng, -1.0, 1.0)};
  const auto& m = procedural();
  body_workspace<double> ws(m);
  forward_joints(m, shaped(m, s), ws);
  const double a = P::rest_arm_abduction_deg * std::numbers::pi / 180.0;
  for (int j = 0; j < P::joint_count; ++j) {
    CAPTURE(P::joints[static_cast<std::size_t>(j)].name);
    const auto t = P::joint_position(j, s.sex);
    Eigen::Vector3d expected(t[0], t[1], t[2]);
    const std::string_view name = P::joints[static_cast<std::size_t>(j)].name;
    if (name.starts_with("elbow") || name.starts_with("wrist")) {
      // Rotation about x through the shoulder, raising the arm laterally.
      const bool left = name.ends_with("_l");
      const auto sh = P::joint_position(P::find_joint(left ? "shoulder_l" : "shoulder_r"), s.sex);
      const Eigen::Vector3d S(sh[0], sh[1], sh[2]);
      expected = S + Eigen::AngleAxisd(left ? a : -a, Eigen::Vector3d::UnitX()) * (expected - S);
    }
    CHECK((ws.rest_joints.row(j).transpose() - s.stature * expected).norm() < 1e-12);
    CHECK(m.joint_names[static_cast<std::size_t>(j)] == name);
  }
  // Segment lengths scale with stature (e.g. the thigh is 0.245 H).
  const int hip = P::find_joint("hip_l"), knee = P::find_joint("knee_l");
  CHECK((ws.rest_joints.row(knee) - ws.rest_joints.row(hip)).norm() ==
        Approx(s.stature * P::segment_length(knee, s.sex)).epsilon(1e-12));
}

TEST_CASE("Procedural landmarks lie near the tables' landmark positions", "[body][procedural]") {
  // The landmark vertices are the mesh's nearest to the tables' points; on the neutral 1.70 m
  // body they are within 2 cm (the skin of a smooth mesh versus anthropometric points).
  const auto& m = procedural();
  const auto v = vertices_of(m, body_parameters<double>(m));
  REQUIRE(static_cast<int>(m.landmarks.size()) == P::landmark_count);
  const double a = P::rest_arm_abduction_deg * std::numbers::pi / 180.0;
  for (int l = 0; l < P::landmark_count; ++l) {
    const auto& def = P::landmarks[static_cast<std::size_t>(l)];
    CAPTURE(def.name);
    const auto t = P::landmark_position(l, 0.0);
    Eigen::Vector3d target(t[0], t[1], t[2]);
    if (def.name.starts_with("fingertip")) {
      const bool left = def.name.ends_with("_l");
      const auto sh = P::joint_position(P::find_joint(left ? "shoulder_l" : "shoulder_r"), 0.0);
      const Eigen::Vector3d S(sh[0], sh[1], sh[2]);
      target = S + Eigen::AngleAxisd(left ? a : -a, Eigen::Vector3d::UnitX()) * (target - S);
    }
    const index_t vtx = m.landmark_vertex(def.name);
    REQUIRE(vtx >= 0);
    CHECK((v.row(vtx).transpose() - procedural_reference_stature * target).norm() < 0.02);
  }
}

TEST_CASE("Procedural body with covered landmarks: each landmark is under its skin, the mesh stays valid",
          "[body][procedural]") {
  // Property (procedural_options::cover_landmarks): at the female and male mean bodies (g = 0),
  // every landmark but head_top (the highest vertex, by the definition of stature) and the
  // fingertips (no keypoint; the tip of the arm's cap, left as it is) is at least the
  // skin depth (0.003 H) under its nearest vertex along that vertex's outward normal, up to the
  // normal's turn over the moved patch; the moved body stays a closed manifold without
  // self-intersection over the shape range, its stature exact; the nose tip and the heels, which
  // the default body leaves outside its skin, are moved, and nothing moves more than 1.5 cm.
  procedural_options o;
  o.cover_landmarks = true;
  const auto covered = make_procedural_body<double>(o);
  const auto& plain = procedural();
  const auto rep = mesh::check_closed_manifold(covered.faces.rowwise(), covered.vertices());
  CAPTURE(rep.describe());
  CHECK(rep.ok());
  for (const double sex : {-1.0, 1.0}) {
    CAPTURE(sex);
    const procedural_shape s{procedural_reference_stature, 0.0, sex};
    const auto v = vertices_of(covered, shaped(covered, s));
    const auto v0 = vertices_of(plain, shaped(plain, s));
    CHECK((v - v0).rowwise().norm().maxCoeff() < 0.015);
    // Area-weighted vertex normals of the covered body.
    RowsX3<double> n = RowsX3<double>::Zero(v.rows(), 3);
    for (index_t f = 0; f < covered.faces.rows(); ++f) {
      const Eigen::Vector3d a = v.row(covered.faces(f, 0)), b = v.row(covered.faces(f, 1)), c = v.row(covered.faces(f, 2));
      for (int i = 0; i < 3; ++i) n.row(covered.faces(f, i)) += (b - a).cross(c - a).transpose();
    }
    n.rowwise().normalize();
    for (int l = 0; l < P::landmark_count; ++l) {
      const auto& def = P::landmarks[static_cast<std::size_t>(l)];
      if (def.name == "head_top" || def.name.starts_with("fingertip")) continue;
      CAPTURE(def.name);
      const Eigen::Vector3d target = s.stature * mbk::body::detail::procedural::rest_landmark(l, sex);
      index_t best = 0;
      for (index_t u = 0; u < v.rows(); ++u)
        if ((v.row(u).transpose() - target).squaredNorm() < (v.row(best).transpose() - target).squaredNorm()) best = u;
      const double depth = (v.row(best).transpose() - target).dot(n.row(best).transpose());
      CHECK(depth > 0.8 * 0.003 * s.stature);
    }
    for (const char* name : {"nose", "heel_l", "heel_r"})
      CHECK((v.row(covered.landmark_vertex(name)) - v0.row(plain.landmark_vertex(name))).norm() > 0.005);
  }
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const procedural_shape s = random_shape_in_range(rng);
  CAPTURE(s.stature, s.girth, s.sex);
  const auto v = vertices_of(covered, shaped(covered, s));
  CHECK(v.col(2).minCoeff() == Approx(0.0).margin(1e-12));
  CHECK(v.col(2).maxCoeff() == Approx(s.stature).epsilon(1e-12));
  CHECK(mesh::count_self_intersections(v.rowwise(), covered.faces.rowwise()) == 0);
}

TEST_CASE("Procedural skinning carries each limb rigidly with its proximal joint", "[body][procedural]") {
  // Property: rotating only the left hip (or shoulder, or neck) moves every vertex whose weights
  // all lie on that joint's subtree rigidly: the left heel and toes keep their distance to the
  // hip joint, the fingertip to the shoulder, the head top to the neck joint; the other side
  // does not move.
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto& m = procedural();
  const auto p0 = shaped(m, {1.75, 0.1, 0.3});
  body_workspace<double> w0(m), w1(m);
  RowsX3<double> v0(m.vertices(), 3), v1(m.vertices(), 3);
  forward(m, p0, w0, v0);
  struct probe {
    const char* joint;
    std::vector<const char*> carried;
    const char* unmoved;
  };
  const std::vector<probe> probes{{"hip_l", {"heel_l", "big_toe_l", "small_toe_l"}, "heel_r"},
                                  {"shoulder_r", {"fingertip_r"}, "fingertip_l"},
                                  {"neck", {"head_top", "nose", "ear_l"}, "heel_l"}};
  for (const auto& pr : probes) {
    CAPTURE(pr.joint);
    auto p = p0;
    const index_t j = m.joint_index(pr.joint);
    const Eigen::Vector3d r = mbk::test::random_vector(rng, -0.8, 0.8);
    p.theta.segment<3>(3 * j) = r;
    forward(m, p, w1, v1);
    const Eigen::RowVector3d J = w0.posed_joints.row(j);
    for (const char* name : pr.carried) {
      CAPTURE(name);
      const index_t x = m.landmark_vertex(name);
      CHECK((v1.row(x) - J).norm() == Approx((v0.row(x) - J).norm()).epsilon(1e-9));
      CHECK((v1.row(x) - v0.row(x)).norm() > 1e-3);  // it did move
    }
    const index_t u = m.landmark_vertex(pr.unmoved);
    CHECK((v1.row(u) - v0.row(u)).norm() < 1e-12);
  }
}

TEST_CASE("Procedural shape parameters convert to beta and back", "[body][procedural]") {
  const procedural_shape s{1.82, 0.12, -0.4};
  const auto b = procedural_beta(s);
  const auto e = procedural_shape_of(b);
  CHECK(e.shape.stature == Approx(s.stature).epsilon(1e-15));
  CHECK(e.shape.girth == Approx(s.girth).epsilon(1e-14));
  CHECK(e.shape.sex == Approx(s.sex).epsilon(1e-14));
  CHECK(e.mismatch < 1e-15);
  CHECK_THROWS_AS(procedural_beta({-1.0, 0.0, 0.0}), mbk::invalid_argument);
  CHECK_THROWS_AS(procedural_beta({1.7, std::numeric_limits<double>::quiet_NaN(), 0.0}), mbk::invalid_argument);
  CHECK_THROWS_AS(make_procedural_body<double>({7}), mbk::invalid_argument);
  // beta = 0 is the 1.70 m average body.
  const auto& m = procedural();
  const auto v = vertices_of(m, body_parameters<double>(m));
  CHECK(v.col(2).maxCoeff() == Approx(procedural_reference_stature).epsilon(1e-12));
}
