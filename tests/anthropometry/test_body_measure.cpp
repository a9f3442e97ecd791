// The measurement engine on the procedural body (body/procedural_body.hpp), a closed body mesh of
// known stature whose mean female and male bodies are built to ANSUR II's mean subjects
// (Gordon et al. 2014: 1.629 m / 67.8 kg, 1.756 m / 85.5 kg): stature, weight, every
// measurement found, segments that partition the body, segment mass fractions near de Leva's
// (1996), and exact properties of the model (the body scales with stature; rigid motions).
// Also the shared MakeHuman base mesh (real data): closed, its volume and stature.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "mbk/anthropometry/body_model_plan.hpp"
#include "mbk/anthropometry/procedural_measure.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/io/mesh_obj.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/topology.hpp"
#include "support/random.hpp"
#include "support/shared_data.hpp"

using namespace mbk;
using namespace mbk::anthropometry;
namespace P = mbk::body::proportions;
using Catch::Matchers::WithinRel;

namespace {

const body::body_model<double>& procedural() {
  static const body::body_model<double> m = body::make_procedural_body<double>();
  return m;
}
const plan& procedural_plan() {
  static const plan p = make_plan(procedural());
  return p;
}

/// A posed procedural body: vertices and posed joints.
struct posed_body {
  RowsX3<double> vertices, joints;
};
posed_body pose(const body::procedural_shape& shape, const Vector3d& rotation = Vector3d::Zero(),
                const Vector3d& translation = Vector3d::Zero()) {
  const auto& m = procedural();
  body::body_parameters<double> p(m);
  p.beta = body::procedural_beta(shape);
  p.theta.head<3>() = rotation;
  p.translation = translation;
  body::body_workspace<double> ws(m);
  posed_body b{RowsX3<double>(m.vertices(), 3), {}};
  body::forward(m, p, ws, b.vertices);
  b.joints = ws.posed_joints;
  return b;
}

measurements measure_body(const posed_body& b, const weight_options& w = {}) {
  measure_workspace ws;
  return measure(procedural_plan(), b.vertices.rowwise(), procedural().faces.rowwise(), b.joints.rowwise(), w, ws);
}

weight_options options(weight_model model, double sex) {
  weight_options w;
  w.model = model;
  w.subject_sex = sex < 0 ? anthropometry::sex::female : anthropometry::sex::male;
  w.age_years = 30;
  return w;
}

}  // namespace

TEST_CASE("procedural mean bodies: stature, weight, every measurement, segments partitioning the body",
          "[anthropometry][procedural]") {
  for (double sex : {-1.0, 1.0}) {
    CAPTURE(sex);
    const double H = P::mean_stature.at(sex), mass = P::mean_mass.at(sex);
    const auto b = pose({H, 0.0, sex});
    const auto r = measure_body(b, options(weight_model::body_fat, sex));
    CAPTURE(r.warnings.size(), r.weight.weight_kg);
    CHECK(r.warnings.empty());
    // Stature: head top to soles (the mesh spans z = 0 .. H exactly by construction).
    CHECK_THAT(r.height_m, WithinRel(H, 0.01));
    // Weight. The ranking that made body_fat the default (weight.hpp): on both known-mass bodies
    // it is closer to the mean subject's mass than Eq. 5 as written (measured: 1.4 % / 3.2 % vs
    // 9.8 % / 4.4 %). At the method's 985 kg/m^3 the bodies' volumes weigh within 3 % of the
    // means (1.1 % / 1.8 %).
    const double density_only = measure_body(b, options(weight_model::density_only, sex)).weight.weight_kg;
    const double eq5 = measure_body(b, options(weight_model::paper_eq5, sex)).weight.weight_kg;
    CAPTURE(density_only, eq5);
    CHECK(weight_options{}.model == weight_model::body_fat);
    CHECK(std::abs(r.weight.weight_kg - mass) < std::abs(eq5 - mass));
    CHECK_THAT(density_only, WithinRel(mass, 0.03));
    // The volume is the closed mesh's (the cut parts sum to it), and the segments partition it.
    CHECK_THAT(r.volume_m3, WithinRel(mesh::signed_volume(b.vertices.rowwise(), procedural().faces.rowwise()), 1e-12));
    CHECK(r.unassigned_volume_m3 == 0);
    double segment_volume = 0, segment_mass = 0;
    for (const auto& s : r.segments) {
      CAPTURE(s.name);
      REQUIRE(s.ok);
      CHECK(s.volume_m3 > 0);
      CHECK(s.inertia_kg_m2.isApprox(s.inertia_kg_m2.transpose(), 1e-12));
      CHECK(Eigen::SelfAdjointEigenSolver<Matrix3d>(s.inertia_kg_m2).eigenvalues().minCoeff() > 0);
      segment_volume += s.volume_m3;
      segment_mass += s.mass_kg;
    }
    CHECK_THAT(segment_volume, WithinRel(r.volume_m3, 1e-12));
    CHECK_THAT(segment_mass, WithinRel(r.weight.weight_kg, 1e-12));  // the gas is in the torso's volume
    for (const auto& c : r.circumferences) {
      CAPTURE(c.name);
      CHECK(c.ok);
      CHECK(c.tape_m <= c.loop_m * (1 + 1e-12));  // the hull spans concavities: never longer
      CHECK(c.tape_m > 0.1);
    }
    // Mirror-image sides measure alike (the procedural body is symmetric up to its triangulation).
    for (const char* n : {"thigh", "calf", "ankle", "forearm", "wrist"})
      CHECK_THAT(r.circumference(std::string("left_") + n)->tape_m, WithinRel(r.circumference(n)->tape_m, 0.01));
    CHECK_THAT(r.left_arm_kg, WithinRel(r.right_arm_kg, 0.01));
  }
}

TEST_CASE("the procedural man is more voluminous relative to the woman than their masses", "[anthropometry][procedural]") {
  // Why the known-mass bodies above cannot rank weight models closer than a few percent: ANSUR
  // II's mean man is 1.261 times as heavy as its mean woman, and whole-body densities of men and
  // women differ by about 1 % (body_fat's tissue density and lung gas), but the procedural mean
  // man encloses 1.298 times the woman's volume (measured). If the bodies are ever corrected,
  // this test fails and weight.hpp's ranking should be measured again.
  const double vf = measure_body(pose({P::mean_stature.female, 0.0, -1.0})).volume_m3;
  const double vm = measure_body(pose({P::mean_stature.male, 0.0, 1.0})).volume_m3;
  const double mass_ratio = P::mean_mass.male / P::mean_mass.female, volume_ratio = vm / vf;
  CAPTURE(mass_ratio, volume_ratio);
  CHECK(volume_ratio > 1.02 * mass_ratio);
}

TEST_CASE("procedural segment masses are near de Leva's fractions of body mass", "[anthropometry][procedural]") {
  // de Leva (J Biomech 29:1223, 1996), percent of body mass, women / men. The procedural body has
  // no fingers and its shoulder boundary leaves the deltoid with the arm, so the fractions are
  // expected within a factor 1.5, not to the decimal.
  struct fraction {
    const char* segment;
    double female, male;
  };
  const fraction de_leva[] = {{"head", 6.68, 6.94},     {"upper_arm_r", 2.55, 2.71}, {"forearm_r", 1.38, 1.62},
                              {"hand_r", 0.56, 0.61},   {"thigh_r", 14.78, 14.16},   {"shank_r", 4.81, 4.33},
                              {"foot_r", 1.29, 1.37}};
  for (double sex : {-1.0, 1.0}) {
    const auto r = measure_body(pose({P::mean_stature.at(sex), 0.0, sex}), options(weight_model::body_fat, sex));
    for (const auto& f : de_leva) {
      const double ours = 100 * r.segment(f.segment)->mass_kg / r.weight.weight_kg, ref = sex < 0 ? f.female : f.male;
      CAPTURE(sex, f.segment, ours, ref);
      CHECK(ours > ref / 1.5);
      CHECK(ours < ref * 1.5);
    }
    // Trunk (torso + pelvis): 42.57 % / 43.46 %.
    const double trunk = 100 * r.torso_kg / r.weight.weight_kg;
    CAPTURE(trunk);
    CHECK(std::abs(trunk - (sex < 0 ? 42.57 : 43.46)) < 6.0);
  }
}

TEST_CASE("procedural bodies scale with stature: lengths and girths x k, volumes x k^3", "[anthropometry][procedural]") {
  // v(H, g, s) = H [u0 + g ug + s us + g s ugs]: at fixed girth and sex the body and its joints
  // scale with H about the origin, and so do the planes, loops and parts of every measurement.
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const body::procedural_shape a{test::uniform(rng, 1.5, 1.9), test::uniform(rng, -0.2, 0.4), test::uniform(rng, -1, 1)};
  const double k = test::uniform(rng, 0.9, 1.1);
  const auto ra = measure_body(pose(a), options(weight_model::density_only, 0));
  const auto rb = measure_body(pose({k * a.stature, a.girth, a.sex}), options(weight_model::density_only, 0));
  REQUIRE(ra.warnings.empty());
  REQUIRE(rb.warnings.empty());
  for (std::size_t i = 0; i < ra.circumferences.size(); ++i) {
    CAPTURE(ra.circumferences[i].name);
    CHECK_THAT(rb.circumferences[i].tape_m, WithinRel(k * ra.circumferences[i].tape_m, 1e-9));
  }
  for (std::size_t i = 0; i < ra.lengths.size(); ++i)
    CHECK_THAT(rb.lengths[i].m, WithinRel(k * ra.lengths[i].m, 1e-9));
  CHECK_THAT(rb.volume_m3, WithinRel(k * k * k * ra.volume_m3, 1e-9));
  for (std::size_t i = 0; i < ra.segments.size(); ++i)
    CHECK_THAT(rb.segments[i].volume_m3, WithinRel(k * k * k * ra.segments[i].volume_m3, 1e-9));
}

TEST_CASE("procedural measurements do not change under a rigid motion of the body, girth grows the girths",
          "[anthropometry][procedural]") {
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const body::procedural_shape s{test::uniform(rng, 1.55, 1.85), test::uniform(rng, -0.2, 0.3), test::uniform(rng, -1, 1)};
  const auto r0 = measure_body(pose(s));
  const Vector3d rotation = test::uniform(rng, 0.1, 2.0) * test::random_vector(rng, -1, 1).normalized();
  const Vector3d translation(test::uniform(rng, -2, 2), test::uniform(rng, -2, 2), test::uniform(rng, -2, 2));
  const auto r1 = measure_body(pose(s, rotation, translation));
  for (std::size_t i = 0; i < r0.circumferences.size(); ++i)
    CHECK_THAT(r1.circumferences[i].tape_m, WithinRel(r0.circumferences[i].tape_m, 1e-9));
  for (std::size_t i = 0; i < r0.lengths.size(); ++i) CHECK_THAT(r1.lengths[i].m, WithinRel(r0.lengths[i].m, 1e-9));
  CHECK_THAT(r1.weight.weight_kg, WithinRel(r0.weight.weight_kg, 1e-9));
  for (std::size_t i = 0; i < r0.segments.size(); ++i)
    CHECK_THAT(r1.segments[i].mass_kg, WithinRel(r0.segments[i].mass_kg, 1e-9));
  // A larger girth parameter: a larger waist and a heavier body at the same stature.
  const auto fat = measure_body(pose({s.stature, s.girth + 0.2, s.sex}));
  CHECK(fat.circumference("waist")->tape_m > r0.circumference("waist")->tape_m);
  CHECK(fat.weight.weight_kg > r0.weight.weight_kg);
  // Stature: vertical coordinates take no girth, but the head-top and sole vertices move
  // horizontally a little, and the height is the distance between them.
  CHECK_THAT(fat.height_m, WithinRel(r0.height_m, 1e-4));
}

namespace {
/// A random everyday pose of the procedural body (axis-angle per joint in its rest frame: x
/// anterior, y left, z up): a random orientation; trunk, neck and head flexion -10..25 degrees
/// per joint with some lateral bend and twist; hip flexion up to 70 degrees, abduction to 25
/// (no leg crossing); knee flexion 0..90, ankle +-20, toes +-17; shoulder flexion -30..45
/// degrees from the 40-degree abducted rest arm, elbow flexion 0..75; every other axis a few
/// degrees. Poses the lift, squat, walk and bend tasks go through, without self-contact: with
/// more shoulder and elbow flexion the hand can reach the face, whose surfaces then cross (a
/// pose a mesh without collision handling cannot measure: 2 in 600 such poses at 70 / 100
/// degrees found the forearm's section inside the neck's).
body::body_parameters<double> random_everyday_pose(std::mt19937& rng, const body::procedural_shape& shape) {
  namespace J = body::proportions;
  body::body_parameters<double> p(procedural());
  p.beta = body::procedural_beta(shape);
  auto set = [&](J::joint j, double x, double y, double z) { p.theta.segment<3>(3 * J::index(j)) = Vector3d(x, y, z); };
  auto u = [&](double lo, double hi) { return test::uniform(rng, lo, hi); };
  p.theta.head<3>() = u(0, 3.1) * test::random_vector(rng, -1, 1).normalized();
  for (J::joint j : {J::joint::lumbar, J::joint::thorax}) set(j, u(-0.1, 0.1), u(-0.15, 0.3), u(-0.15, 0.15));
  set(J::joint::neck, u(-0.15, 0.15), u(-0.2, 0.45), u(-0.3, 0.3));
  set(J::joint::head, u(-0.1, 0.1), u(-0.2, 0.2), u(-0.3, 0.3));
  for (double side : {-1.0, 1.0}) {  // right, left
    const bool right = side < 0;
    set(right ? J::joint::hip_r : J::joint::hip_l, side * u(-0.05, 0.45), u(-1.2, 0.2), u(-0.25, 0.25));
    set(right ? J::joint::knee_r : J::joint::knee_l, u(-0.05, 0.05), u(0, 1.6), u(-0.05, 0.05));
    set(right ? J::joint::ankle_r : J::joint::ankle_l, u(-0.15, 0.15), u(-0.35, 0.35), u(-0.1, 0.1));
    set(right ? J::joint::mtp_r : J::joint::mtp_l, 0, u(-0.3, 0.3), 0);
    set(right ? J::joint::shoulder_r : J::joint::shoulder_l, u(-0.25, 0.25), u(-0.8, 0.5), u(-0.4, 0.4));
    set(right ? J::joint::elbow_r : J::joint::elbow_l, u(-0.1, 0.1), u(-1.3, 0), u(-0.1, 0.1));
    set(right ? J::joint::wrist_r : J::joint::wrist_l, u(-0.3, 0.3), u(-0.3, 0.3), u(-0.3, 0.3));
  }
  p.translation = test::random_vector(rng, -2, 2);
  return p;
}
}  // namespace

TEST_CASE("posed procedural bodies: every boundary cuts, every segment has a finite mass, the parts sum to the volume",
          "[anthropometry][procedural][posed]") {
  // The boundary planes turn with their joints and a section that leaves the rest-pose face
  // subset is cut on the whole mesh (measure.hpp): on a flexed neck, knee or ankle a plane square
  // to one segment used to merge with the neighbour's surface and leave its subset, so the cut
  // found no loop, head and torso (or shank and foot) stayed one part and their masses, and the
  // torso and head weights, were missing.
  const auto seed = GENERATE(take(12, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const body::procedural_shape shape{test::uniform(rng, 1.5, 1.95), test::uniform(rng, -0.2, 0.4), test::uniform(rng, -1, 1)};
  const auto params = random_everyday_pose(rng, shape);
  CAPTURE(params.theta.transpose());
  const auto& m = procedural();
  body::body_workspace<double> ws(m);
  posed_body b{RowsX3<double>(m.vertices(), 3), {}};
  body::forward(m, params, ws, b.vertices);
  b.joints = ws.posed_joints;
  const auto r = measure_body(b, options(weight_model::body_fat, shape.sex));
  CAPTURE(r.warnings);
  CHECK(r.warnings.empty());
  CHECK(r.unassigned_volume_m3 == 0);
  CHECK_THAT(r.volume_m3, WithinRel(mesh::signed_volume(b.vertices.rowwise(), m.faces.rowwise()), 1e-12));
  double segment_volume = 0, segment_mass = 0;
  for (const auto& sv : r.segments) {
    CAPTURE(sv.name, sv.volume_m3);
    REQUIRE(sv.ok);
    CHECK(std::isfinite(sv.mass_kg));
    CHECK(sv.volume_m3 > 0);
    segment_volume += sv.volume_m3;
    segment_mass += sv.mass_kg;
  }
  CHECK_THAT(segment_volume, WithinRel(r.volume_m3, 1e-12));
  CHECK_THAT(segment_mass, WithinRel(r.weight.weight_kg, 1e-12));
  for (double w : {r.torso_kg, r.left_arm_kg, r.right_arm_kg}) CHECK(std::isfinite(w));
  // Each segment near its rest-pose volume: the cuts bisect the joints, so a pose changes a
  // segment's volume through the skin's deformation only (linear blend skinning loses volume at
  // a flexed joint: over 1500 poses of this generator the ratios stayed in 0.80 (foot, at
  // 20 degrees of dorsiflexion) .. 1.29 (upper arm)), not by a misplaced cut taking a neighbour.
  posed_body rest = pose(shape);
  const auto r0 = measure_body(rest, options(weight_model::body_fat, shape.sex));
  REQUIRE(r0.warnings.empty());
  for (std::size_t i = 0; i < r.segments.size(); ++i) {
    CAPTURE(r.segments[i].name, r.segments[i].volume_m3, r0.segments[i].volume_m3);
    CHECK_THAT(r.segments[i].volume_m3, WithinRel(r0.segments[i].volume_m3, 0.35));
  }
}

TEST_CASE("procedural bodies of known stature and mass: height within 1 %, weight in a standing frame within 3 %",
          "[anthropometry][procedural][posed]") {
  // A subject of stature H and mass M is the procedural body of that stature and sex whose girth
  // makes the default weight model give M in the rest pose (how mbk synth builds its subjects).
  // Posed as an anthropometry frame would find it (frame_selection.hpp picks the frame with the
  // smallest leg and trunk angles: here a quarter of the everyday range of the spine and legs,
  // i.e. knees within 23 deg, hips within 17 deg of flexion; arms and orientation anywhere),
  // linear blend skinning changes the enclosed volume; the weight measured on the posed mesh
  // must stay within issue 9's 3 % of M, and the stature measured on the rest mesh within 1 %.
  // (In the full everyday range a 90-degree knee and a 60-degree hip lose up to 4.4 % of the
  // volume to the skinning, so the weight is not measured on such frames.)
  static const procedural_measurer pm;
  const auto seed = GENERATE(take(6, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const double sex = test::uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
  const double H = test::uniform(rng, 1.5, 1.95), M = test::uniform(rng, 20.0, 30.0) * H * H;  // BMI 20-30
  const double girth = pm.girth_for_mass(H, sex, M);
  CAPTURE(sex, H, M, girth);
  REQUIRE(std::isfinite(girth));
  const body::procedural_shape shape{H, girth, sex};
  const auto rest = measure_body(pose(shape), options(weight_model::body_fat, sex));
  CHECK_THAT(rest.height_m, WithinRel(H, 0.01));
  CHECK_THAT(rest.weight.weight_kg, WithinRel(M, 1e-4));  // the girth was solved for it
  auto params = random_everyday_pose(rng, shape);
  namespace J = body::proportions;
  for (J::joint j : {J::joint::lumbar, J::joint::thorax, J::joint::hip_r, J::joint::hip_l, J::joint::knee_r,
                     J::joint::knee_l, J::joint::ankle_r, J::joint::ankle_l, J::joint::mtp_r, J::joint::mtp_l})
    params.theta.segment<3>(3 * J::index(j)) *= 0.25;
  body::body_workspace<double> ws(procedural());
  posed_body b{RowsX3<double>(procedural().vertices(), 3), {}};
  body::forward(procedural(), params, ws, b.vertices);
  b.joints = ws.posed_joints;
  // The subject's stature, not the posed head-to-soles height, goes into the BMI: with the posed
  // height a flexed pose looked obese and weighed 4.8 % light (seed 473641).
  auto known = options(weight_model::body_fat, sex);
  known.known_stature_m = H;
  const auto posed = measure_body(b, known);
  CAPTURE(params.theta.transpose(), posed.volume_m3 / rest.volume_m3, posed.height_m);
  CHECK(posed.weight.stature_m == H);
  CHECK_THAT(posed.weight.weight_kg, WithinRel(M, 0.03));
}

TEST_CASE("the shared MakeHuman base mesh (rest pose): closed, 54.9 L, 166.6 cm", "[anthropometry][makehuman][shared]") {
  // Reference: ../shared/data/README.md (hm08 base mesh; body group = vertices 0..13379, in
  // decimetres, Y up). Within 0.5 % (issue 9).
  MBK_REQUIRE_SHARED("makehuman/3dobjs/base.obj");
  const auto obj = io::read_obj(test::shared_path("makehuman/3dobjs/base.obj"));
  const auto* body = obj.find_group("body");
  REQUIRE(body);
  const auto faces = obj.triangles(body->first_face, body->last_face);
  constexpr index_t body_vertices = 13380;
  REQUIRE(faces.maxCoeff() < body_vertices);
  const RowsX3<double> v = 0.1 * obj.vertices.topRows(body_vertices);  // decimetres -> metres
  CHECK(mesh::check_closed_manifold(faces.rowwise(), body_vertices).ok());
  const double volume = mesh::signed_volume(v.rowwise(), faces.rowwise());
  CHECK_THAT(volume, WithinRel(0.0549, 0.005));
  CHECK_THAT(v.col(1).maxCoeff() - v.col(1).minCoeff(), WithinRel(1.666, 0.005));
  // The volume is the same from the mass properties and invariant to re-indexing the vertices.
  const auto props = mesh::mass_properties(v.rowwise(), faces.rowwise());
  REQUIRE(props.ok());
  CHECK_THAT(props.value.volume, WithinRel(volume, 1e-12));
  RowsX3<double> shuffled(body_vertices, 3);
  auto f2 = faces;
  std::vector<index_t> perm(static_cast<std::size_t>(body_vertices));
  for (index_t i = 0; i < body_vertices; ++i) perm[static_cast<std::size_t>(i)] = (i * 7919) % body_vertices;  // 7919 prime
  for (index_t i = 0; i < body_vertices; ++i) shuffled.row(perm[static_cast<std::size_t>(i)]) = v.row(i);
  for (index_t f = 0; f < f2.rows(); ++f)
    for (int c = 0; c < 3; ++c) f2(f, c) = static_cast<std::int32_t>(perm[static_cast<std::size_t>(faces(f, c))]);
  CHECK_THAT(mesh::signed_volume(shuffled.rowwise(), f2.rowwise()), WithinRel(volume, 1e-12));
}
