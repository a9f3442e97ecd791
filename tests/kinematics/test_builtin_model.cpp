// The built-in full-body model:
//  - it has the coordinates the issue lists and the 21 BODY_25B + 43 OpenCap markers (names as in
//    Pose2Sim's augmented demo TRC);
//  - its default pose is the proportion tables' anatomical pose in OpenSim's frame (head top at
//    the stature, heels near the floor, left = right mirrored in z), scaled by the stature;
//  - coordinate signs follow OpenSim's conventions (flexion, adduction, internal rotation
//    positive, knee flexion negative);
//  - IK recovers random poses within the ranges from its own markers;
//  - scaling it from a moving trial (per-pair median of per-frame distances) gives the factors
//    of single-segment pairs exactly whatever the poses, where averaging positions does not;
//  - on Pose2Sim's demo (BODY_25B + augmented markers) IK fits the generic model to a few cm.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "mbk/io/trc.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/scaling.hpp"
#include "mbk/kinematics/inverse_kinematics.hpp"
#include "random_model.hpp"
#include "support/random.hpp"
#include "support/shared_data.hpp"

using namespace mbk;
using namespace mbk::kinematics;

namespace {

Vec3<double> marker_at(const model& m, const VecX<double>& q, const std::string& name) {
  kinematics_workspace<double> ws(m);
  forward_kinematics(m, ws, q);
  const auto& mk = m.markers()[static_cast<std::size_t>(*m.find_marker(name))];
  return station_position(ws, mk.body, mk.location);
}

VecX<double> with(const model& m, const std::string& coordinate, double value_deg) {
  VecX<double> q = m.default_coordinates();
  q[*m.find_coordinate(coordinate)] = value_deg * M_PI / 180.0;
  return q;
}

const char* const body25b[] = {"Nose",      "Head",   "Neck",   "LShoulder", "RShoulder", "LElbow",   "RElbow",
                               "LWrist",    "RWrist", "LHip",   "RHip",      "LKnee",     "RKnee",    "LAnkle",
                               "RAnkle",    "LBigToe", "LSmallToe", "LHeel", "RBigToe",   "RSmallToe", "RHeel"};

}  // namespace

TEST_CASE("built-in model: coordinates and the BODY_25B + OpenCap markers", "[builtin]") {
  const model m = builtin_full_body_model();
  for (const char* c : {"pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz",
                        "lumbar_extension", "lumbar_bending", "lumbar_rotation", "hip_flexion_r", "hip_adduction_l",
                        "hip_rotation_r", "knee_angle_l", "ankle_angle_r", "subtalar_angle_l", "arm_flex_r", "arm_add_l",
                        "arm_rot_r", "elbow_flex_l", "pro_sup_r", "wrist_flex_l", "wrist_dev_r", "neck_flexion",
                        "neck_bending", "neck_rotation"}) {
    CAPTURE(c);
    CHECK(m.find_coordinate(c).has_value());
  }
  CHECK(m.num_coordinates() == 6 + 3 + 3 + 2 * (3 + 1 + 2 + 3 + 1 + 1 + 2));
  CHECK(m.num_markers() == 21 + 43);
  for (const char* n : body25b) {
    CAPTURE(n);
    CHECK(m.find_marker(n).has_value());
  }
  CHECK_THROWS_AS(builtin_full_body_model({.height = 0.1}), invalid_argument);
  CHECK_THROWS_AS(builtin_full_body_model({.height = 1.7, .sex = 2}), invalid_argument);
}

TEST_CASE("built-in model: every marker of Pose2Sim's augmented demo TRC is a model marker", "[builtin][shared]") {
  const std::string trc = "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial/pose-3d/"
                          "S00_P00_T01_BalancingTrial_0-100_filt_butterworth_LSTM.trc";
  MBK_REQUIRE_SHARED(trc);
  const model m = builtin_full_body_model();
  const auto names = io::read_trc(mbk::test::shared_path(trc)).marker_names();
  CHECK(names.size() == 64);
  for (const auto& n : names) {
    CAPTURE(n);
    CHECK(m.find_marker(n).has_value());
  }
}

TEST_CASE("built-in model: default pose is the tables' anatomical pose, scaled by stature", "[builtin]") {
  for (const double h : {1.5, 1.75, 1.95}) {
    CAPTURE(h);
    const model m = builtin_full_body_model({.height = h});
    const VecX<double> q = m.default_coordinates();
    CHECK(marker_at(m, q, "Head").y() == Approx(h).epsilon(1e-12));  // head top at the stature
    CHECK(marker_at(m, q, "RHeel").y() == Approx(0.010 * h).epsilon(1e-12));
    CHECK(marker_at(m, q, "RHip").y() == Approx(0.530 * h).epsilon(1e-12));
    CHECK(marker_at(m, q, "RHip").z() > 0);  // z to the right
    // BODY_25B's Neck is MPII's upper neck: 0.044 H above the shoulder centres, on the head.
    CHECK(marker_at(m, q, "Neck").y() - marker_at(m, q, "RShoulder").y() == Approx(0.044 * h).epsilon(1e-9));
    CHECK(m.bodies()[static_cast<std::size_t>(m.markers()[static_cast<std::size_t>(*m.find_marker("Neck"))].body)].name == "head");
    for (const auto& mk : m.markers()) {
      std::string other = mk.name;
      if (other[0] == 'R') other[0] = 'L';
      else if (other[0] == 'r') other[0] = 'L';
      else continue;
      CAPTURE(mk.name);
      REQUIRE(m.find_marker(other).has_value());
      const Vec3<double> a = marker_at(m, q, mk.name), b = marker_at(m, q, other);
      CHECK(a.x() == Approx(b.x()).margin(1e-12));
      CHECK(a.y() == Approx(b.y()).margin(1e-12));
      CHECK(a.z() == Approx(-b.z()).margin(1e-12));
    }
  }
}

TEST_CASE("built-in model: coordinate signs follow OpenSim's conventions", "[builtin]") {
  const model m = builtin_full_body_model();
  const VecX<double> q0 = m.default_coordinates();
  const auto moved = [&](const std::string& c, double deg, const std::string& marker) {
    return Vec3<double>(marker_at(m, with(m, c, deg), marker) - marker_at(m, q0, marker));
  };
  for (const char* s : {"_r", "_l"}) {
    const std::string side = s, L = side == "_r" ? "R" : "L";
    const double lateral = side == "_r" ? 1.0 : -1.0;  // +z is right
    CAPTURE(side);
    CHECK(moved("hip_flexion" + side, 30, L + "Knee").x() > 0.1);     // knee forward
    CHECK(moved("knee_angle" + side, -60, L + "Ankle").x() < -0.1);   // flexion: ankle backward
    CHECK(moved("ankle_angle" + side, 20, L + "BigToe").y() > 0.02);  // dorsiflexion: toes up
    CHECK(lateral * moved("hip_adduction" + side, 20, L + "Knee").z() < -0.05);  // adduction: medial
    CHECK(lateral * moved("hip_rotation" + side, 30, L + "BigToe").z() < -0.02); // internal: toes medial
    CHECK(moved("subtalar_angle" + side, 15, L + "SmallToe").y() < 0);  // inversion: lateral edge down
    CHECK(moved("arm_flex" + side, 45, L + "Elbow").x() > 0.1);
    CHECK(lateral * moved("arm_add" + side, -45, L + "Elbow").z() > 0.1);  // abduction: elbow out
    CHECK(moved("elbow_flex" + side, 90, L + "Wrist").x() > 0.15);
  }
  CHECK(moved("lumbar_extension", -30, "Neck").x() > 0.1);  // negative extension = forward flexion
}

TEST_CASE("built-in model: IK recovers random poses from its own markers", "[builtin][ik]") {
  const auto seed = GENERATE(take(8, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const model m = builtin_full_body_model({.height = mbk::test::uniform(rng, 1.5, 1.95), .sex = mbk::test::uniform(rng, -1, 1)});
  std::vector<std::string> names;
  for (const auto& mk : m.markers()) names.push_back(mk.name);
  const ik_solver s(m, all_markers_task_set(m), names);
  // A pose within +-25 deg of the default (inside every range), walking-like displacement.
  VecX<double> q = m.default_coordinates();
  for (index_t c = 0; c < m.num_coordinates(); ++c) {
    const auto& coord = m.coordinates()[static_cast<std::size_t>(c)];
    if (coord.motion == motion_type::translational) q[c] += mbk::test::uniform(rng, -0.3, 0.3);
    else q[c] = std::clamp(mbk::test::uniform(rng, -0.4, 0.4), coord.range_min, coord.range_max);
  }
  kinematics_workspace<double> ws(m);
  forward_kinematics(m, ws, q);
  RowsX3<double> obs;
  marker_positions(m, ws, obs);
  ik_workspace w(s);
  ik_options opt;
  opt.accuracy = 1e-10;
  opt.stillness = 0;
  const auto rep = solve_frame(s, w, obs, opt);
  CHECK(rep.ok());
  CHECK(rep.max_error < 1e-6);
}

TEST_CASE("built-in model: IK on Pose2Sim's augmented demo markers fits to a few centimetres", "[builtin][ik][shared]") {
  const std::string trc = "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial/pose-3d/"
                          "S00_P00_T01_BalancingTrial_0-100_filt_butterworth_LSTM.trc";
  MBK_REQUIRE_SHARED(trc);
  const MarkerTrajectory data = io::read_trc(mbk::test::shared_path(trc));
  // The demo participant is 1.72 m tall (the augmenter's input, data/README.md). The generic
  // model, then the same scaled with its BODY_25B measurements on the trial's first second (the
  // participant stands still then).
  const model generic = builtin_full_body_model({.height = 1.72});
  const auto factors = compute_scale_factors(generic, builtin_scaling_plan(), data.marker_names(),
                                             average_marker_positions(data, 0, 29));
  const model scaled = scale_model(generic, factors);
  const auto worst_rms = [&](const model& m, const ik_task_set& tasks) {
    const ik_solver s(m, tasks, data.marker_names());
    const auto t = solve_trajectory(s, data, 0, data.frames() - 1);
    double worst = 0;
    for (const auto& r : t.reports) {
      CHECK(r.ok());
      worst = std::max(worst, r.rms_error);
    }
    return worst;
  };
  ik_task_set body25b_only;
  for (const char* n : body25b) body25b_only.markers.push_back({n, 1.0});
  const double generic_all = worst_rms(generic, all_markers_task_set(generic));
  const double scaled_all = worst_rms(scaled, all_markers_task_set(scaled));
  const double scaled_body25b = worst_rms(scaled, body25b_only);
  INFO("worst frame RMS marker error: generic " << generic_all << " m, scaled " << scaled_all << " m, scaled on BODY_25B only "
                                                << scaled_body25b << " m");
  // Measured: 5.4, 5.4 and 3.4 cm (5.4, 5.7 and 4.3 cm before Neck and Head were defined as
  // MPII's upper neck and head top, builtin_model.hpp). What remains is systematic: with BODY_25B
  // alone the head keypoints (Head, Nose: the detector's head top sits lower and more anterior
  // than the vertex) and the shoulders (3-5 cm; narrower and lower than the glenohumeral
  // centres) lead; with the augmented markers those dominate. Marker placement on a static
  // trial removes the systematic part.
  CHECK(generic_all < 0.06);
  CHECK(scaled_all < 0.06);
  CHECK(scaled_body25b < 0.04);
}

TEST_CASE("a moving trial: median per-frame distances give single-segment factors whatever the poses", "[scaling]") {
  const auto seed = GENERATE(take(5, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  // The subject: the built-in model at another stature (its landmarks are fractions of the
  // stature, so every distance scales by the stature ratio), moving through random poses of the
  // hips, knees, ankles, shoulders and elbows while translating (a walk's frames); the lumbar,
  // neck and toe joints stay at 0, so every pair of the thigh, shank, foot, arm, forearm, head
  // and pelvis measurements spans joints whose centres are its markers.
  const double ratio = mbk::test::uniform(rng, 0.85, 1.15);
  const model generic = builtin_full_body_model({1.70, 0.0});
  const model subject = builtin_full_body_model({1.70 * ratio, 0.0});
  std::vector<std::string> names;
  for (const auto& mk : subject.markers()) names.push_back(mk.name);
  const index_t frames = 41;
  kinematics_workspace<double> ws(subject);
  RowsX3<double> x;
  MarkerTrajectory trial(names, frames, 30.0);
  for (index_t f = 0; f < frames; ++f) {
    VecX<double> q = subject.default_coordinates();
    for (const char* c : {"hip_flexion_r", "hip_flexion_l", "knee_angle_r", "knee_angle_l", "ankle_angle_r", "ankle_angle_l",
                          "arm_flex_r", "arm_flex_l", "elbow_flex_r", "elbow_flex_l", "hip_adduction_r", "pelvis_rotation"})
      q[*subject.find_coordinate(c)] = mbk::test::uniform(rng, c[0] == 'k' ? -1.2 : -0.5, c[0] == 'e' ? 1.5 : 0.5);
    q[*subject.find_coordinate("pelvis_tx")] = 0.04 * double(f);
    forward_kinematics(subject, ws, q);
    marker_positions(subject, ws, x);
    trial.frame(f) = x;
  }
  std::vector<index_t> all(static_cast<std::size_t>(frames));
  for (index_t f = 0; f < frames; ++f) all[static_cast<std::size_t>(f)] = f;
  const median_distances_over_frames moving{trial, all};
  const auto plan = builtin_scaling_plan();
  double worst_averaged = 0;
  for (const auto& meas : plan.measurements) {
    if (meas.name == "torso") continue;  // spans the lumbar joint: pose-dependent by design
    CAPTURE(meas.name);
    CHECK(measurement_factor(generic, meas, names, moving) == Approx(ratio).epsilon(1e-12));
    const double averaged = measurement_factor(generic, meas, names, average_marker_positions(trial, 0, frames - 1));
    worst_averaged = std::max(worst_averaged, std::abs(averaged / ratio - 1));
  }
  CHECK(worst_averaged > 0.05);  // why the moving trial needs per-frame distances
  // The median itself: odd and even counts, missing samples skipped, NaN when never observed.
  const index_t r = *trial.marker_index("RShoulder"), h = *trial.marker_index("RHip");
  const auto distance_at = [&](index_t f) { return (trial.frame(f).row(r) - trial.frame(f).row(h)).norm(); };
  std::vector<double> d{distance_at(0), distance_at(1), distance_at(2), distance_at(3)};
  std::sort(d.begin(), d.end());
  CHECK(median_distances_over_frames{trial, {0, 1, 2, 3}}.distance(r, h) == Approx(0.5 * (d[1] + d[2])).epsilon(1e-15));
  trial.frame(3).row(r).setConstant(NAN);
  std::vector<double> d3{distance_at(0), distance_at(1), distance_at(2)};
  std::sort(d3.begin(), d3.end());
  CHECK(median_distances_over_frames{trial, {0, 1, 2, 3}}.distance(r, h) == d3[1]);
  CHECK(std::isnan(median_distances_over_frames{trial, {3}}.distance(r, h)));
}

TEST_CASE("Robust IK: a keypoint 30 cm off stops pulling the pose, clean keypoints are fitted as before", "[ik][robust]") {
  // The built-in full-body model's BODY_25B keypoints at a random posture (hips, knees, trunk and
  // arms flexed by up to 60 deg), noise-free, with one random keypoint moved 30 cm: plain least
  // squares bends the pose towards it; Cauchy-reweighted re-solves (scale 2 cm) bring the other
  // keypoints back within 2 mm. Without an outlier the robust solve is the plain one. The
  // workspace's own weights are kept.
  const auto seed = GENERATE(take(8, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const model m = builtin_full_body_model({1.75, 0.0});
  const ik_solver s(m, all_markers_task_set(m), mbk::test::marker_names(m));
  VecX<double> q_true = m.default_coordinates();
  for (const char* c : {"hip_flexion_r", "hip_flexion_l", "knee_angle_r", "knee_angle_l", "lumbar_extension", "arm_flex_r",
                        "arm_flex_l", "elbow_flex_r", "elbow_flex_l"}) {
    const double sign = std::string(c).starts_with("knee") || std::string(c).starts_with("lumbar") ? -1.0 : 1.0;
    q_true[*m.find_coordinate(c)] = sign * mbk::test::uniform(rng, 0.0, 60.0) * M_PI / 180.0;
  }
  const RowsX3<double> clean = mbk::test::markers_at(m, q_true);
  RowsX3<double> obs = clean;
  const index_t bad = std::uniform_int_distribution<index_t>(0, m.num_markers() - 1)(rng);
  CAPTURE(m.markers()[static_cast<std::size_t>(bad)].name);
  obs.row(bad) += RowsX3<double>::Constant(1, 3, 0.3 / std::sqrt(3.0));
  ik_options plain;
  plain.accuracy = 1e-10;
  ik_options robust = plain;
  robust.robust_scale = 0.02;
  robust.robust_iterations = 4;
  const auto worst_clean_error = [&](const ik_options& o, const RowsX3<double>& observed) {
    ik_workspace w(s);
    w.p = s.parameters_from_coordinates(q_true);
    w.solved_once = true;
    (void)solve_frame(s, w, observed, o);
    const RowsX3<double> fitted = mbk::test::markers_at(m, w.q);
    double worst = 0;
    for (index_t k = 0; k < m.num_markers(); ++k)
      if (k != bad) worst = std::max(worst, (fitted.row(k) - clean.row(k)).norm());
    return worst;
  };
  const double plain_error = worst_clean_error(plain, obs), robust_error = worst_clean_error(robust, obs);
  CAPTURE(plain_error, robust_error);
  CHECK(robust_error < 0.002);
  CHECK(robust_error < 0.25 * plain_error);
  CHECK(worst_clean_error(robust, clean) < 1e-4);
  ik_workspace w(s);
  w.observation_weights = VecX<double>::Constant(m.num_markers(), 0.5);
  (void)solve_frame(s, w, obs, robust);
  CHECK(w.observation_weights == VecX<double>::Constant(m.num_markers(), 0.5));
  robust.robust_scale = -1;
  CHECK_THROWS_AS(solve_frame(s, w, obs, robust), mbk::invalid_argument);
}

TEST_CASE("observed_coordinates: a leg without its knee, ankle and foot keypoints is not observed", "[ik][observed]") {
  // The built-in model's markers all present: every coordinate with a marker below its joint is
  // observed. Without the markers of the right thigh, shank and foot the right hip, knee and ankle
  // coordinates are not (RHip sits on the pelvis), the left leg's and the trunk's still are; a
  // marker with weight 0 counts as absent.
  const model m = builtin_full_body_model({1.75, 0.0});
  const auto names = mbk::test::marker_names(m);
  const ik_solver s(m, all_markers_task_set(m), names);
  RowsX3<double> obs = mbk::test::markers_at(m, m.default_coordinates());
  const auto all = observed_coordinates(s, obs);
  for (const char* c : {"hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "lumbar_extension", "pelvis_tilt"})
    CHECK(all[static_cast<std::size_t>(*m.find_coordinate(c))]);
  // Every marker on the right thigh, shank and foot (the keypoints RKnee, RAnkle, RHeel, RBigToe,
  // RSmallToe and OpenCap's markers there) missing.
  const auto on_leg = [&](index_t k, const char* side) {
    const std::string& body = m.bodies()[static_cast<std::size_t>(m.markers()[static_cast<std::size_t>(k)].body)].name;
    return body.size() > 2 && body.ends_with(side) && !body.starts_with("humerus") && !body.starts_with("ulna") &&
           !body.starts_with("radius") && !body.starts_with("hand");
  };
  for (index_t k = 0; k < m.num_markers(); ++k)
    if (on_leg(k, "_r")) obs.row(k).setConstant(std::nan(""));
  const auto seen = observed_coordinates(s, obs);
  for (const char* c : {"hip_flexion_r", "hip_adduction_r", "knee_angle_r", "ankle_angle_r"}) {
    CAPTURE(c);
    CHECK_FALSE(seen[static_cast<std::size_t>(*m.find_coordinate(c))]);
  }
  for (const char* c : {"hip_flexion_l", "knee_angle_l", "lumbar_extension", "pelvis_tilt", "elbow_flex_r"}) {
    CAPTURE(c);
    CHECK(seen[static_cast<std::size_t>(*m.find_coordinate(c))]);
  }
  auto tasks = all_markers_task_set(m);
  for (index_t k = 0; k < m.num_markers(); ++k)
    if (on_leg(k, "_l")) tasks.markers[static_cast<std::size_t>(k)].weight = 0;
  const ik_solver no_left(m, tasks, names);
  CHECK_FALSE(observed_coordinates(no_left, mbk::test::markers_at(m, m.default_coordinates()))[static_cast<std::size_t>(*m.find_coordinate("knee_angle_l"))]);
  CHECK_THROWS_AS(observed_coordinates(s, RowsX3<double>(2, 3)), mbk::invalid_argument);
}
