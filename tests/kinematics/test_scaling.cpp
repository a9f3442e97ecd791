// Scaling (OpenSim ScaleTool semantics):
//  - scaling by factors multiplies every position expressed in a body's frame (checked on random
//    models: with uniform factor s everywhere, every marker and body position in the default pose
//    is s times the original; masses sum to the subject mass, in proportion);
//  - a measurement factor is the mean ratio of experimental to model marker distances (random
//    models whose "experimental" markers are the model's own scaled markers give the factor back);
//  - in a moving trial the per-pair median of the per-frame distances gives the factors of
//    single-segment pairs exactly whatever the poses (test_builtin_model.cpp);
//  - marker placement moves unfixed markers onto the static observations at the IK pose;
//  - on OpenSim's Gait2354 scaling example (../shared/data): the factors equal OpenSim's
//    subject01_scaleSet_applied.xml, the scaled model's joint frames and masses equal OpenSim's
//    scaled model, and the placed markers and static pose are close to OpenSim's.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "mbk/io/opensim_setup.hpp"
#include "mbk/io/osim.hpp"
#include "mbk/io/storage_file.hpp"
#include "mbk/io/trc.hpp"
#include "mbk/kinematics/motion.hpp"
#include "mbk/kinematics/scaling.hpp"
#include "random_model.hpp"
#include "support/shared_data.hpp"

using namespace mbk;
using namespace mbk::kinematics;
using mbk::test::marker_names;
using mbk::test::markers_at;

TEST_CASE("uniform scaling scales every default-pose position, masses follow the subject mass", "[scaling]") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  auto info = mbk::test::random_model(rng, 2 + static_cast<int>(seed % 6), 3);
  // Translation functions other than f(q) = q scale by |a| . s (not s on an oblique axis; the
  // Gait2354 case below checks them against OpenSim): make them all f(q) = q, and the defaults 0,
  // so that every translation along a joint axis is 0 in the default pose.
  for (auto& c : info.def.coordinates) c.default_value = 0;
  for (auto& jt : info.def.joints)
    for (auto& a : jt.axes)
      if (a.kind == axis_kind::translation) a.function = coordinate_function::identity();
  for (std::size_t b = 1; b < info.def.bodies.size(); ++b) info.def.bodies[b].mass = mbk::test::uniform(rng, 0.5, 10);
  const model m(info.def);
  const double s = mbk::test::uniform(rng, 0.7, 1.4);
  const model scaled = scale_model(m, std::vector<Vector3d>(static_cast<std::size_t>(m.num_bodies()), Vector3d::Constant(s)), 70.0);
  CHECK(markers_at(scaled, scaled.default_coordinates()).isApprox(s * markers_at(m, m.default_coordinates()), 1e-12));
  double total = 0;
  for (std::size_t b = 0; b < scaled.bodies().size(); ++b) {
    total += scaled.bodies()[b].mass;
    CHECK(scaled.bodies()[b].mass == Approx(m.bodies()[b].mass * scaled.bodies()[1].mass / m.bodies()[1].mass));
    CHECK(scaled.bodies()[b].mass_center.isApprox(s * m.bodies()[b].mass_center));
  }
  CHECK(total == Approx(70.0).epsilon(1e-12));
  CHECK_THROWS_AS(scale_model(m, {}), invalid_argument);
}

TEST_CASE("inertia scaling follows the scaled mass distribution", "[scaling]") {
  // A point mass m at r has I = m (|r|^2 1 - r r^T); scaling r by S gives I' = m (|Sr|^2 1 - Sr (Sr)^T).
  model_definition d;
  const index_t b = d.add_body(body{"b", 2.0});
  const Vector3d r(0.3, -0.2, 0.5);
  d.bodies[static_cast<std::size_t>(b)].inertia = 2.0 * (r.squaredNorm() * Matrix3d::Identity() - r * r.transpose());
  const index_t q = d.add_coordinate({"q"});
  d.add_joint({"j", joint_type::pin, 0, {}, b, {}, joint_axes(joint_type::pin, {q}), {q}});
  const model m(d);
  const Vector3d S(1.1, 0.8, 1.3);
  const model scaled = scale_model(m, {Vector3d::Ones(), S});
  const Vector3d rs = S.cwiseProduct(r);
  CHECK(scaled.bodies()[1].inertia.isApprox(2.0 * (rs.squaredNorm() * Matrix3d::Identity() - rs * rs.transpose()), 1e-14));
}

TEST_CASE("a measurement factor is the mean ratio of experimental to model marker distances", "[scaling]") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto info = mbk::test::random_model(rng, 3 + static_cast<int>(seed % 5), 3);
  const model m(info.def);
  const RowsX3<double> x = markers_at(m, m.default_coordinates());
  const double s = mbk::test::uniform(rng, 0.6, 1.5);
  const auto names = marker_names(m);
  // Observations: the model's markers stretched by s about the first marker.
  const RowsX3<double> obs = (s * (x.rowwise() - x.row(0))).rowwise() + x.row(0);
  scale_measurement meas{"all", {{names[0], names[1]}, {names[1], names[2]}}, {{m.bodies()[1].name, {true, false, true}}}};
  CHECK(measurement_factor(m, meas, names, obs) == Approx(s).epsilon(1e-12));
  const scaling_plan plan{{scaling_step::measurements, scaling_step::manual}, {meas}, {{m.bodies()[2].name, Vector3d(1, 2, 3)}}};
  const auto f = compute_scale_factors(m, plan, names, obs);
  CHECK(f[1].x() == Approx(s));
  CHECK(f[1].y() == 1.0);  // axis not listed
  CHECK(f[2] == Vector3d(1, 2, 3));  // the manual step comes later and wins
  RowsX3<double> missing = obs;
  missing.row(1).setConstant(NAN);
  CHECK_THROWS_WITH(measurement_factor(m, meas, names, missing), Catch::Contains(names[0] + " " + names[1]));
  meas.pairs[0].first = "nowhere";
  CHECK_THROWS_WITH(measurement_factor(m, meas, names, obs), Catch::Contains("nowhere"));
}

TEST_CASE("marker placement moves unfixed markers onto the observations", "[scaling]") {
  std::mt19937 rng(7);
  auto info = mbk::test::random_model(rng, 4, 3);
  info.def.markers[0].fixed = true;
  const model m(info.def);
  const auto names = marker_names(m);
  RowsX3<double> obs = markers_at(m, m.default_coordinates()) + 0.01 * RowsX3<double>::Random(m.num_markers(), 3);
  const auto placed = place_markers(m, all_markers_task_set(m), names, obs);
  const RowsX3<double> x = markers_at(placed.placed, placed.coordinates);
  CHECK(placed.placed.markers()[0].location == m.markers()[0].location);  // fixed
  for (index_t i = 1; i < m.num_markers(); ++i) CHECK((x.row(i) - obs.row(i)).norm() < 1e-12);
}

TEST_CASE("OpenSim Gait2354 scaling: factors, scaled model and placed markers match OpenSim", "[scaling][shared]") {
  MBK_REQUIRE_SHARED("opensim/gait2354-walk-ik/subject01_Setup_Scale.xml");
  const auto dir = mbk::test::shared_path("opensim/gait2354-walk-ik");
  const auto setup = io::read_scale_setup(dir / "subject01_Setup_Scale.xml");
  REQUIRE(setup.plan.measurements.size() == 5);
  REQUIRE(setup.plan.manual.size() == 4);
  const model bare = io::read_osim(setup.model_file);
  const model generic = attach_markers(bare, io::read_marker_set(setup.marker_set_file, bare));
  const MarkerTrajectory trc = io::read_trc(setup.scale_marker_file);
  const auto [first, last] = frames_in_time_range(trc, setup.scale_time_range);
  const RowsX3<double> averaged = average_marker_positions(trc, first, last);
  const auto factors = compute_scale_factors(generic, setup.plan, trc.marker_names(), averaged);

  // OpenSim's applied factors (printed with 6 significant digits).
  for (const auto& ref : io::read_scale_set(dir / "subject01_scaleSet_applied.xml")) {
    CAPTURE(ref.body);
    const auto b = generic.find_body(ref.body);
    REQUIRE(b.has_value());
    for (int k = 0; k < 3; ++k) CHECK(factors[static_cast<std::size_t>(*b)][k] == Approx(ref.factors[k]).epsilon(6e-6));
  }

  // The scaled model: OpenSim's subject01_simbody.osim (scaled, then markers placed).
  const model scaled = scale_model(generic, factors, setup.preserve_mass_distribution ? std::optional(setup.mass) : std::nullopt);
  const model theirs = io::read_osim(dir / "subject01_simbody.osim");
  REQUIRE(theirs.num_bodies() == scaled.num_bodies());
  kinematics_workspace<double> a(scaled), b(theirs);
  for (int pose = 0; pose < 2; ++pose) {
    // The default pose, and a walking pose (knee flexed: the knee's translation splines scaled).
    VecX<double> q = scaled.default_coordinates();
    if (pose == 1)
      for (const char* c : {"knee_angle_r", "hip_flexion_l", "ankle_angle_r"}) q[*scaled.find_coordinate(c)] = -0.6;
    forward_kinematics(scaled, a, q);
    forward_kinematics(theirs, b, q);
    for (index_t k = 0; k < scaled.num_bodies(); ++k) {
      const auto& name = scaled.bodies()[static_cast<std::size_t>(k)].name;
      CAPTURE(name, pose);
      const auto kb = static_cast<std::size_t>(*theirs.find_body(name));
      CHECK((a.body_pose[static_cast<std::size_t>(k)].p - b.body_pose[kb].p).norm() < 1e-6);
      CHECK(scaled.bodies()[static_cast<std::size_t>(k)].mass == Approx(theirs.bodies()[kb].mass).epsilon(1e-6));
    }
  }

  // Marker placement. OpenSim's static pose (subject01_static_output.mot) came from OpenSim 2.x,
  // whose IK weighed markers against coordinate tasks differently (the marker term was not
  // divided by the sum of the weights, so the 1000-weight coordinate tasks here pull far less):
  // at that pose, our placement must give OpenSim's placed markers.
  const auto [pf, pl] = frames_in_time_range(trc, setup.placement_time_range);
  const RowsX3<double> static_markers = average_marker_positions(trc, pf, pl);
  const MatXRowMajor<double> their_pose = storage_to_motion(scaled, io::read_storage(dir / "subject01_static_output.mot"));
  const model placed = place_markers_at(scaled, their_pose.row(0).transpose(), trc.marker_names(), static_markers);
  for (const auto& mk : placed.markers()) {
    CAPTURE(mk.name);
    const auto k = theirs.find_marker(mk.name);
    REQUIRE(k.has_value());
    CHECK((mk.location - theirs.markers()[static_cast<std::size_t>(*k)].location).norm() < 1e-5);
  }
  // Our own placement (OpenSim 4's objective) fits the static markers at least as well as OpenSim
  // 2.x's pose does with our weights.
  ik_options opt;
  opt.accuracy = 1e-8;
  const auto ours = place_markers(scaled, setup.placement_tasks, trc.marker_names(), static_markers, opt);
  ik_solver solver(scaled, setup.placement_tasks, trc.marker_names());
  ik_workspace w(solver);
  CHECK(ours.report.cost <= ik_objective(solver, w, static_markers, their_pose.row(0).transpose()) * (1 + 1e-9));
}
