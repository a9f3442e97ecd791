// The shared motion-load analysis (workload/motion_loads.hpp) and its pieces: the built-in model's
// inertia on a scaled model and with measured segments (kinetics/builtin_inertia.hpp), the frame
// loads with a carried mass over intervals (kinetics/frame_loads.hpp), the L5/S1 series, and the
// synthetic ground-truth loads (synth/true_loads.hpp): a box held by hand worked statically, the
// lumbar moment independent of the ground-reaction split (the claim the ground truth's header
// makes), the box only while it is held.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <vector>

#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinematics/scaling.hpp"
#include "mbk/kinetics/builtin_inertia.hpp"
#include "mbk/synth/true_loads.hpp"
#include "mbk/workload/motion_loads.hpp"
#include "support/random.hpp"

using namespace mbk;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

/// A smooth random motion of the built-in model: every rotational coordinate but the pelvis's a
/// sum of two sinusoids (amplitudes up to 20 deg, 0.3-1.5 Hz) about its default, 1 s at 100 Hz.
kinetics::coordinate_trajectories random_motion(const kinematics::model& m, std::mt19937& rng, std::vector<double>& times) {
  const index_t n = 101;
  times.resize(static_cast<std::size_t>(n));
  MatXRowMajor<double> q(n, m.num_coordinates());
  const VecX<double> q0 = m.default_coordinates();
  for (index_t c = 0; c < m.num_coordinates(); ++c) {
    const auto& co = m.coordinates()[static_cast<std::size_t>(c)];
    const bool moves = co.motion == kinematics::motion_type::rotational && !co.name.starts_with("pelvis");
    const double a1 = moves ? test::uniform(rng, -0.35, 0.35) : 0, a2 = moves ? test::uniform(rng, -0.2, 0.2) : 0;
    const double f1 = test::uniform(rng, 0.3, 1.5), f2 = test::uniform(rng, 0.3, 1.5), p = test::uniform(rng, 0, 6.3);
    for (index_t i = 0; i < n; ++i) {
      const double t = double(i) / 100.0;
      times[static_cast<std::size_t>(i)] = t;
      q(i, c) = q0[c] + a1 * std::sin(2 * std::numbers::pi * f1 * t + p) + a2 * std::sin(2 * std::numbers::pi * f2 * t);
    }
  }
  const std::vector<double> ones(static_cast<std::size_t>(m.num_coordinates()), 1.0);
  return {times, q, ones, {kinetics::derivative_method::butterworth_spline, 0, 4}};
}

double column_max_abs_difference(const Storage& a, const Storage& b, const std::string& c) {
  double d = 0;
  for (index_t i = 0; i < a.rows(); ++i) d = std::max(d, std::abs(a.column(c)[i] - b.column(c)[i]));
  return d;
}

}  // namespace

TEST_CASE("Anthropometry segments map one to one onto the built-in model's massive bodies") {
  const auto m = kinetics::builtin_model_with_inertia({}, 70);
  std::set<std::string> bodies;
  for (const char* s : {"head", "torso", "pelvis", "upper_arm_r", "forearm_r", "hand_r", "thigh_r", "shank_r", "foot_r",
                        "upper_arm_l", "forearm_l", "hand_l", "thigh_l", "shank_l", "foot_l"}) {
    CAPTURE(s);
    const auto b = kinetics::builtin_body_of_segment(s);
    REQUIRE(b);
    REQUIRE(m.find_body(*b));
    bodies.insert(*b);
  }
  CHECK(bodies.size() == 15);
  // ... and every body with a de Leva mass is one of them (talus and radius carry none).
  for (const auto& b : m.bodies())
    if (b.mass > 0) CHECK(bodies.count(b.name) == 1);
  for (const char* s : {"thigh", "head_r", "neck", "upper_arm_x", ""}) CHECK(!kinetics::builtin_body_of_segment(s));
}

TEST_CASE("Built-in inertia: measured segments replace their body's values, the others keep de Leva's") {
  const auto seed = GENERATE(take(5, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const kinematics::builtin_model_options o{test::uniform(rng, 1.55, 1.95), test::uniform(rng, -1, 1)};
  const double mass = test::uniform(rng, 50, 100);
  const auto deleva = kinetics::builtin_model_with_inertia(o, mass);
  const auto femur = *deleva.find_body("femur_r"), humerus = *deleva.find_body("humerus_l"), torso = *deleva.find_body("torso");
  // A thigh with a measured mass only: de Leva's centre of mass and radii of gyration at that mass.
  // An upper arm with everything measured. Centres are given in ground at the default pose.
  kinematics::kinematics_workspace<double> kin(deleva);
  kinematics::forward_kinematics(deleva, kin, deleva.default_coordinates());
  const Vector3d humerus_origin = kin.body_pose[static_cast<std::size_t>(humerus)].p;
  const Matrix3d J = Vector3d(0.02, 0.004, 0.019).asDiagonal();
  const std::vector<kinetics::measured_segment> measured{{"thigh_r", 12.5, std::nullopt, std::nullopt},
                                                         {"upper_arm_l", 2.25, humerus_origin + Vector3d(0.01, -0.15, -0.02), J}};
  const auto m = kinetics::builtin_model_with_inertia(o, mass, measured);
  const auto& f0 = deleva.bodies()[static_cast<std::size_t>(femur)];
  const auto& f1 = m.bodies()[static_cast<std::size_t>(femur)];
  CHECK(f1.mass == 12.5);
  CHECK(f1.mass_center.isApprox(f0.mass_center, 1e-12));
  CHECK(f1.inertia.isApprox(f0.inertia * (12.5 / f0.mass), 1e-12));
  const auto& h1 = m.bodies()[static_cast<std::size_t>(humerus)];
  CHECK(h1.mass == 2.25);
  CHECK(h1.mass_center.isApprox(Vector3d(0.01, -0.15, -0.02), 1e-12));
  CHECK(h1.inertia == J);
  CHECK(m.bodies()[static_cast<std::size_t>(torso)].mass == deleva.bodies()[static_cast<std::size_t>(torso)].mass);
  CHECK_THROWS_AS(kinetics::builtin_model_with_inertia(o, mass, std::vector<kinetics::measured_segment>{{"wing", 1.0, {}, {}}}),
                  mbk::invalid_argument);
  CHECK_THROWS_AS(kinetics::builtin_model_with_inertia(o, mass, std::vector<kinetics::measured_segment>{{"thigh_l", -1.0, {}, {}}}),
                  mbk::invalid_argument);
}

TEST_CASE("Built-in inertia on a scaled model: de Leva's masses, centres of mass on the scaled segments") {
  const auto seed = GENERATE(take(5, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const kinematics::builtin_model_options o;
  const auto generic = kinematics::builtin_full_body_model(o);
  std::vector<Vector3d> factors(static_cast<std::size_t>(generic.num_bodies()), Vector3d::Ones());
  const double s = test::uniform(rng, 0.85, 1.2);
  const auto femur = *generic.find_body("femur_r");
  factors[static_cast<std::size_t>(femur)] = Vector3d::Constant(s);
  const auto scaled = kinetics::with_builtin_inertia(kinematics::scale_model(generic, factors), o, 70);
  const auto plain = kinetics::builtin_model_with_inertia(o, 70);
  double total = 0, plain_total = 0;
  for (const auto& b : scaled.bodies()) total += b.mass;
  for (const auto& b : plain.bodies()) plain_total += b.mass;
  CHECK_THAT(total, WithinRel(plain_total, 1e-12));
  // The thigh's centre lies at de Leva's fraction of the hip-knee segment, which scaled by s; its
  // inertia (radii of gyration times length, squared) by s^2.
  const auto& a = plain.bodies()[static_cast<std::size_t>(femur)];
  const auto& b = scaled.bodies()[static_cast<std::size_t>(femur)];
  CHECK(b.mass_center.isApprox(s * a.mass_center, 1e-9));
  CHECK(b.inertia.isApprox(s * s * a.inertia, 1e-9));
}

TEST_CASE("A box held at the wrists of a standing body: the lumbar moment changes by m g times its lever, only while held") {
  const kinematics::builtin_model_options o;
  const auto m = kinetics::builtin_model_with_inertia(o, 75);
  const index_t n = 11;
  std::vector<double> times(static_cast<std::size_t>(n));
  MatXRowMajor<double> q(n, m.num_coordinates());
  for (index_t i = 0; i < n; ++i) {
    times[static_cast<std::size_t>(i)] = 0.01 * double(i);
    q.row(i) = m.default_coordinates().transpose();
  }
  q.col(*m.find_coordinate("lumbar_extension")).setConstant(-0.4);  // leaning forward, standing still,
  q.col(*m.find_coordinate("arm_flex_r")).setConstant(1.0);         // the arms reaching forward
  q.col(*m.find_coordinate("arm_flex_l")).setConstant(1.0);
  const std::vector<double> ones(static_cast<std::size_t>(m.num_coordinates()), 1.0);
  const kinetics::coordinate_trajectories traj(times, q, ones, {kinetics::derivative_method::butterworth_central, 0, 4});
  workload::motion_load_options lo;
  lo.estimate_ground_reaction = true;
  lo.lumbar_joint = m.find_joint("torso");
  const auto without = workload::analyse_motion_loads(m, traj, times, lo);
  const double box = 12.0;
  lo.carriers = {*m.find_body("hand_r"), *m.find_body("hand_l")};
  lo.carried_mass = box;
  lo.carried_during = {{0.025, 0.065}};
  const auto with = workload::analyse_motion_loads(m, traj, times, lo);
  // By hand: each wrist carries m g / 2 downwards; about the lumbar joint's axis (z, through the
  // joint centre) the weights' moment is sum (r x F)_z = -sum r_x F_y = (m g / 2) sum r_x, r the
  // wrist minus the joint centre; the extension moment holds it.
  kinematics::kinematics_workspace<double> kin(m);
  kinematics::forward_kinematics(m, kin, VecX<double>(q.row(0).transpose()));
  const Vector3d joint = kin.joint_point[static_cast<std::size_t>(*m.find_joint("torso"))];
  double lever = 0;
  for (const char* h : {"hand_r", "hand_l"}) lever += (Vector3d(kin.body_pose[static_cast<std::size_t>(*m.find_body(h))].p) - joint).x();
  const double expected = 0.5 * box * 9.80665 * lever;
  REQUIRE(expected > 5.0);  // the wrists are in front of the lumbar joint when reaching forward
  const auto c = *with.forces.column_index("lumbar_extension_moment");
  for (index_t i = 0; i < n; ++i) {
    const double t = times[static_cast<std::size_t>(i)];
    CAPTURE(t);
    const double d = with.forces.values()(i, c) - without.forces.values()(i, c);
    if (t >= 0.025 && t <= 0.065)
      CHECK_THAT(d, WithinAbs(expected, 1e-9 * expected));
    else
      CHECK(d == 0.0);
    // L5/S1: the extensor moment grows by the same amount while the box is held.
    const auto& a = with.lumbar->samples()[static_cast<std::size_t>(i)].load;
    const auto& b = without.lumbar->samples()[static_cast<std::size_t>(i)].load;
    CHECK_THAT(a.extensor_moment - b.extensor_moment, WithinAbs(t >= 0.025 && t <= 0.065 ? expected : 0.0, 1e-9 * expected));
  }
  CHECK(with.lumbar->peak().load.compression > without.lumbar->peak().load.compression);
}

TEST_CASE("The lumbar and arm moments do not depend on the ground reaction, the leg moments do") {
  const auto seed = GENERATE(take(5, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto m = kinetics::builtin_model_with_inertia({test::uniform(rng, 1.6, 1.9), test::uniform(rng, -1, 1)},
                                                      test::uniform(rng, 55, 95));
  std::vector<double> times;
  const auto traj = random_motion(m, rng, times);
  workload::motion_load_options none;
  workload::motion_load_options estimated;
  estimated.estimate_ground_reaction = true;
  const auto a = workload::analyse_motion_loads(m, traj, times, none);
  const auto b = workload::analyse_motion_loads(m, traj, times, estimated);
  for (const char* c : {"lumbar_extension_moment", "lumbar_bending_moment", "lumbar_rotation_moment", "arm_flex_r_moment",
                        "elbow_flex_l_moment", "neck_flexion_moment"}) {
    CAPTURE(c);
    CHECK(column_max_abs_difference(a.forces, b.forces, c) < 1e-9);
  }
  // The estimate carries the body weight through at least one foot (the lower one when neither
  // is in contact), so one leg's moments change by far more than a newton metre.
  for (const char* joint : {"hip_flexion", "knee_angle"}) {
    CAPTURE(joint);
    const std::string j = joint;
    CHECK(std::max(column_max_abs_difference(a.forces, b.forces, j + "_r_moment"),
                   column_max_abs_difference(a.forces, b.forces, j + "_l_moment")) > 1.0);
  }
  CHECK(column_max_abs_difference(a.forces, b.forces, "pelvis_ty_force") > 100.0);
}

TEST_CASE("Synthetic ground-truth loads: the box adds only while held, fine-grid derivatives converge") {
  synth::subject_options subject;
  synth::true_loads_options with_box, no_box;
  no_box.box_mass = 0;
  const auto a = synth::compute_true_loads(synth::task::lift, subject, 30, 6, with_box);
  const auto b = synth::compute_true_loads(synth::task::lift, subject, 30, 6, no_box);
  REQUIRE(a.moments.rows() == 180);
  CHECK(a.moments.times()[30] == 1.0);  // the capture's times (frame / fps)
  REQUIRE(a.box_held.size() == 1);      // picked at phase 0.25, placed at 0.75 of the 6 s cycle
  CHECK_THAT(a.box_held[0][0], WithinAbs(1.5, 1.0 / 30));
  CHECK_THAT(a.box_held[0][1], WithinAbs(4.5, 1.0 / 30));
  const auto c = *a.moments.column_index("lumbar_extension_moment");
  for (index_t i = 0; i < a.moments.rows(); ++i) {
    const double t = a.moments.times()[static_cast<std::size_t>(i)];
    const bool held = synth::box_held(synth::task::lift, t);
    CAPTURE(t);
    if (!held) CHECK(a.moments.values()(i, c) == b.moments.values()(i, c));
    if (held) CHECK(std::abs(a.moments.values()(i, c) - b.moments.values()(i, c)) > 1.0);
  }
  CHECK(a.lumbar->peak().load.compression > b.lumbar->peak().load.compression);
  // Doubling the oversampling changes the lumbar moment by a small fraction of its range (the
  // central differences' truncation error, O(h^2)).
  synth::true_loads_options finer = with_box;
  finer.oversampling = 20;
  const auto f = synth::compute_true_loads(synth::task::lift, subject, 30, 6, finer);
  double lo = INFINITY, hi = -INFINITY;
  for (index_t i = 0; i < a.moments.rows(); ++i) {
    lo = std::min(lo, a.moments.values()(i, c));
    hi = std::max(hi, a.moments.values()(i, c));
  }
  CHECK(column_max_abs_difference(a.moments, f.moments, "lumbar_extension_moment") < 0.01 * (hi - lo));
}
