// Marker augmentation on synthetic augmenters whose network is known in closed form: the input
// normalisation and output scaling of marker_augmenter, the trajectory-level procedure of
// augment_trajectory (marker order, feet on floor, units), missing data, and the errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "mbk/augment/augment.hpp"

using mbk::index_t;
using mbk::MarkerTrajectory;
namespace aug = mbk::augment;
namespace nn = mbk::nn;

namespace {

const std::vector<std::string> keypoints = {"RHip", "LHip", "Neck", "RKnee"};

/// A trajectory of the four keypoints moving randomly around a standing height.
MarkerTrajectory random_trajectory(std::mt19937& rng, index_t frames, const std::string& units = "m") {
  MarkerTrajectory t(keypoints, frames, 60.0, units);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const double k = units == "mm" ? 1000.0 : 1.0;
  for (index_t f = 0; f < frames; ++f)
    for (index_t m = 0; m < t.markers(); ++m)
      t.at(f, m) = mbk::Vec3<double>(u(rng), 0.9 + 0.3 * static_cast<double>(m) + u(rng), u(rng)) * k;
  return t;
}

/// An augmenter reading (Neck, RKnee) whose network is one linear Dense layer copying input
/// features [c, c + 3) to output marker 0 and [d, d + 3) to output marker 1 (0 past the last
/// feature); so marker = feature * scale + reference in closed form.
aug::marker_augmenter<double> copying_augmenter(std::mt19937& rng, index_t c, index_t d, bool with_normalisation) {
  const index_t features = 2 * 3 + 2;
  nn::dense<double> copy;
  copy.kernel = nn::row_matrix<double>::Zero(features, 6);
  for (index_t i = 0; i < 3; ++i) {
    copy.kernel(c + i, i) = 1;
    if (d + i < features) copy.kernel(d + i, 3 + i) = 1;
  }
  copy.bias = nn::row_vector<double>::Zero(6);
  copy.time_distributed = true;
  aug::augmenter_io io;
  io.input_markers = {"Neck", "RKnee"};
  io.reference_of = {"RHip", "LHip"};
  io.output_markers = {"A_study", "B_study"};
  if (with_normalisation) {
    std::uniform_real_distribution<double> u(0.1, 2.0);
    io.input_mean = Eigen::VectorXd::NullaryExpr(features, [&] { return u(rng) - 1.0; });
    io.input_std = Eigen::VectorXd::NullaryExpr(features, [&] { return u(rng); });
  }
  return aug::marker_augmenter<double>(nn::sequential<double>(features, {copy}), io);
}

/// A small random LSTM augmenter over the same keypoints (3 output markers).
template <class T>
aug::marker_augmenter<T> lstm_augmenter(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const auto random = [&](index_t r, index_t c) { return nn::row_matrix<T>::NullaryExpr(r, c, [&] { return static_cast<T>(u(rng)); }); };
  nn::lstm<T> l;
  l.kernel = random(8, 4 * 6);
  l.recurrent_kernel = random(6, 4 * 6);
  l.bias = random(1, 4 * 6);
  nn::dense<T> head;
  head.kernel = random(6, 9);
  head.bias = random(1, 9);
  head.time_distributed = true;
  aug::augmenter_io io;
  io.input_markers = {"Neck", "RKnee"};
  io.reference_of = {"RHip", "LHip"};
  io.output_markers = {"X_study", "Y_study", "Z_study"};
  io.input_mean = Eigen::VectorXd::Constant(8, 0.1);
  io.input_std = Eigen::VectorXd::Constant(8, 0.5);
  return aug::marker_augmenter<T>(nn::sequential<T>(8, {l, head}), io);
}

mbk::Vec3<double> midhip(const MarkerTrajectory& t, index_t f) {
  return (t.at(f, *t.marker_index("RHip")) + t.at(f, *t.marker_index("LHip"))) / 2;
}

}  // namespace

TEST_CASE("augmenter features and outputs follow OpenCap's normalisation", "[augment]") {
  // With the copying network, output marker A is (input feature block c) * height + midHip where
  // the feature is ((p - midHip) / height - mean) / std: reproduce that from the definition.
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const bool normalised = seed % 2 == 0;
  const auto model = copying_augmenter(rng, 3, 6, normalised);  // A <- RKnee block, B <- [height, mass, ...]
  const auto traj = random_trajectory(rng, 12);
  const aug::subject s{std::uniform_real_distribution<double>(1.4, 2.0)(rng), std::uniform_real_distribution<double>(40, 110)(rng)};
  aug::augment_workspace<double> ws;
  const MarkerTrajectory out = aug::predict_markers(model, traj, s, ws);
  REQUIRE(out.marker_names() == std::vector<std::string>{"A_study", "B_study"});
  REQUIRE(out.frames() == traj.frames());
  const auto& mean = model.io().input_mean;
  const auto& sd = model.io().input_std;
  const auto norm = [&](index_t f, double x) { return normalised ? (x - mean(f)) / sd(f) : x; };
  for (index_t f = 0; f < traj.frames(); ++f) {
    const auto r = midhip(traj, f);
    const auto knee = traj.at(f, *traj.marker_index("RKnee"));
    for (index_t d = 0; d < 3; ++d) {
      const double feature = norm(3 + d, (knee(d) - r(d)) / s.height_m);
      CHECK(out.at(f, 0)(d) == Approx(feature * s.height_m + r(d)).margin(1e-12));
    }
    // Block 6..8 = [height feature, mass feature, nothing]: the extra features in order.
    CHECK(out.at(f, 1)(0) == Approx(norm(6, s.height_m) * s.height_m + r(0)).margin(1e-12));
    CHECK(out.at(f, 1)(1) == Approx(norm(7, s.mass_kg) * s.height_m + r(1)).margin(1e-12));
  }
}

TEST_CASE("augment_trajectory appends every model's markers and can put the feet on the floor", "[augment]") {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto traj = random_trajectory(rng, 30);
  const aug::subject s{1.72, 70};
  std::vector<aug::marker_augmenter<double>> models = {copying_augmenter(rng, 0, 3, true), lstm_augmenter<double>(rng)};
  aug::augment_workspace<double> ws;
  const auto a = aug::predict_markers(models[0], traj, s, ws);
  const auto b = aug::predict_markers(models[1], traj, s, ws);

  const auto plain = aug::augment_trajectory<double>(traj, models, s);
  REQUIRE(plain.markers() == traj.markers() + 5);
  CHECK(plain.marker_names()[4] == "A_study");
  CHECK(plain.marker_names()[6] == "X_study");
  for (index_t f = 0; f < traj.frames(); ++f) {
    CHECK(plain.frame(f).topRows(4) == traj.frame(f));
    CHECK(plain.frame(f).middleRows(4, 2) == a.frame(f));
    CHECK(plain.frame(f).bottomRows(3) == b.frame(f));
  }

  aug::augment_options opt;
  opt.feet_on_floor = true;
  const auto floored = aug::augment_trajectory<double>(traj, models, s, opt);
  // Lowest augmented Y is 0.01 m; every marker moved by the same vertical shift, X and Z untouched.
  double lowest = INFINITY;
  for (index_t f = 0; f < floored.frames(); ++f)
    for (index_t m = 4; m < floored.markers(); ++m) lowest = std::fmin(lowest, floored.at(f, m).y());
  CHECK(lowest == Approx(0.01).margin(1e-12));
  const double shift = floored.at(0, 0).y() - plain.at(0, 0).y();
  for (index_t f = 0; f < floored.frames(); ++f)
    for (index_t m = 0; m < floored.markers(); ++m) {
      CHECK(floored.at(f, m).y() == Approx(plain.at(f, m).y() + shift).margin(1e-12));
      CHECK(floored.at(f, m).x() == plain.at(f, m).x());
      CHECK(floored.at(f, m).z() == plain.at(f, m).z());
    }
}

TEST_CASE("augmentation in millimetres equals augmentation in metres x 1000", "[augment]") {
  std::mt19937 rng(17);
  const auto model = lstm_augmenter<double>(rng);
  const auto metres = random_trajectory(rng, 20);
  MarkerTrajectory mm = metres;
  mm.set_units("mm");
  for (double& v : mm.data()) v *= 1000;
  aug::augment_options opt;
  opt.feet_on_floor = true;
  const std::vector<aug::marker_augmenter<double>> models = {model};
  const auto a = aug::augment_trajectory<double>(metres, models, {1.8, 80}, opt);
  const auto b = aug::augment_trajectory<double>(mm, models, {1.8, 80}, opt);
  CHECK(b.units() == "mm");
  for (index_t i = 0; i < static_cast<index_t>(a.data().size()); ++i)
    CHECK(b.data()[static_cast<std::size_t>(i)] == Approx(a.data()[static_cast<std::size_t>(i)] * 1000).margin(1e-9));
}

TEST_CASE("a frame with a missing keypoint gets NaN markers, and each complete run is its own sequence", "[augment]") {
  std::mt19937 rng(23);
  const auto model = lstm_augmenter<double>(rng);
  auto traj = random_trajectory(rng, 25);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  traj.at(9, *traj.marker_index("LHip")).x() = nan;   // a reference marker
  traj.at(10, *traj.marker_index("RKnee")).y() = nan;  // an input marker
  aug::augment_workspace<double> ws;
  const auto out = aug::predict_markers(model, traj, {1.7, 65}, ws);
  for (index_t f = 0; f < 25; ++f) {
    CAPTURE(f);
    CHECK((f == 9 || f == 10) == out.frame(f).hasNaN());
    CHECK((out.frame(f).array().isNaN().all() || out.frame(f).allFinite()));
  }
  // Frames 11..24 equal augmenting the trajectory that starts at frame 11 (fresh LSTM state).
  MarkerTrajectory tail(traj.marker_names(), 14, 60.0);
  for (index_t f = 0; f < 14; ++f) tail.frame(f) = traj.frame(11 + f);
  const auto tail_out = aug::predict_markers(model, tail, {1.7, 65}, ws);
  for (index_t f = 0; f < 14; ++f) CHECK(tail_out.frame(f) == out.frame(11 + f));
  // ... and frames 0..8 equal the head alone: the gap does not reach back.
  MarkerTrajectory head(traj.marker_names(), 9, 60.0);
  for (index_t f = 0; f < 9; ++f) head.frame(f) = traj.frame(f);
  const auto head_out = aug::predict_markers(model, head, {1.7, 65}, ws);
  for (index_t f = 0; f < 9; ++f) CHECK(head_out.frame(f) == out.frame(f));
}

TEST_CASE("float and double augmenters agree to well under 1e-5 m", "[augment]") {
  std::mt19937 rng(31);
  const auto d = lstm_augmenter<double>(rng);
  const auto f = d.cast<float>();
  const auto traj = random_trajectory(rng, 200);
  aug::augment_workspace<double> wd;
  aug::augment_workspace<float> wf;
  const auto a = aug::predict_markers(d, traj, {1.72, 70}, wd);
  const auto b = aug::predict_markers(f, traj, {1.72, 70}, wf);
  double worst = 0;
  for (std::size_t i = 0; i < a.data().size(); ++i) worst = std::fmax(worst, std::fabs(a.data()[i] - b.data()[i]));
  CHECK(worst < 1e-5);
}

TEST_CASE("augmentation rejects bad subjects, units, names and descriptions", "[augment][errors]") {
  std::mt19937 rng(5);
  const auto model = lstm_augmenter<double>(rng);
  const auto traj = random_trajectory(rng, 5);
  aug::augment_workspace<double> ws;
  CHECK_THROWS_WITH(aug::predict_markers(model, traj, {0, 70}, ws), Catch::Contains("height"));
  CHECK_THROWS_WITH(aug::predict_markers(model, traj, {1.7, std::nan("")}, ws), Catch::Contains("mass"));
  MarkerTrajectory inches = traj;
  inches.set_units("in");
  CHECK_THROWS_WITH(aug::predict_markers(model, inches, {1.7, 70}, ws), Catch::Contains("expected m, cm or mm"));
  MarkerTrajectory few({"Neck", "RHip"}, 3, 60.0);
  CHECK_THROWS_WITH(aug::predict_markers(model, few, {1.7, 70}, ws),
                    Catch::Contains("missing: RKnee, LHip"));
  // An output name that is already an input marker.
  auto io = model.io();
  io.output_markers = {"X_study", "Neck", "Z_study"};
  const std::vector<aug::marker_augmenter<double>> clash = {aug::marker_augmenter<double>(model.network(), io)};
  CHECK_THROWS_WITH(aug::augment_trajectory<double>(traj, clash, {1.7, 70}), Catch::Contains("augmented marker = Neck"));
  // Descriptions that do not fit the network.
  io = model.io();
  io.input_markers.push_back("LKnee");
  CHECK_THROWS_WITH(aug::marker_augmenter<double>(model.network(), io), Catch::Contains("input features") && Catch::Contains("11"));
  io = model.io();
  io.output_markers.pop_back();
  CHECK_THROWS_WITH(aug::marker_augmenter<double>(model.network(), io), Catch::Contains("outputs"));
  io = model.io();
  io.input_std(3) = 0;
  CHECK_THROWS_WITH(aug::marker_augmenter<double>(model.network(), io), Catch::Contains("input_std[3]"));
  io = model.io();
  io.input_mean.resize(3);
  CHECK_THROWS_WITH(aug::marker_augmenter<double>(model.network(), io), Catch::Contains("input_mean size"));
  io = model.io();
  io.output_markers[2] = "X_study";
  CHECK_THROWS_WITH(aug::marker_augmenter<double>(model.network(), io), Catch::Contains("unique"));
}
