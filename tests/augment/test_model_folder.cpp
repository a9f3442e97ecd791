// mbk model folders (io/nn_model.hpp, io/marker_augmenter.hpp): write/read round trips give the
// same network, and every kind of bad folder fails with a parse_error or io_error naming the file
// and what was expected.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "support/nn_reference.hpp"
#include "mbk/io/marker_augmenter.hpp"
#include "mbk/io/nn_model.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
namespace ref = mbk::test::nnref;
namespace nn = mbk::nn;
using mbk::index_t;

namespace {

/// LSTM(6, seqs) -> GRU(5, seqs) -> TimeDistributed(Dense(4, relu)) on 3 inputs.
template <class T>
nn::sequential<T> small_model(std::mt19937& rng) {
  auto l = ref::random_lstm<T>(rng, 3, 6, true, true);
  l.name = "lstm_a";
  auto g = ref::random_gru<T>(rng, 6, 5, true, true);
  g.name = "gru_b";
  auto d = ref::random_dense<T>(rng, 5, 4, false);
  d.name = "head";
  d.act = nn::activation::relu;
  d.time_distributed = true;
  return nn::sequential<T>(3, {l, g, d});
}

nlohmann::json load(const fs::path& p) { return nlohmann::json::parse(mbk::test::slurp(p)); }
void save(const fs::path& p, const nlohmann::json& j) { std::ofstream(p) << j.dump(2); }

template <class T>
double max_diff(const nn::sequence_batch<T>& a, const nn::sequence_batch<T>& b) {
  double m = a.size() == b.size() ? 0.0 : INFINITY;
  for (index_t i = 0; i < std::min(a.size(), b.size()); ++i)
    m = std::fmax(m, std::fabs(static_cast<double>(a.data()[static_cast<std::size_t>(i)] - b.data()[static_cast<std::size_t>(i)])));
  return m;
}

/// A fresh valid model folder (double weights) for the error cases to break.
struct folder {
  fs::path dir = mbk::test::temp_dir("model");
  folder() {
    std::mt19937 rng(3);
    mbk::io::write_sequential(dir, small_model<double>(rng));
  }
  ~folder() { fs::remove_all(dir); }
  fs::path model_json() const { return dir / "model.json"; }
};

}  // namespace

TEMPLATE_TEST_CASE("a written model folder reads back as the same network", "[io][nn_model]", float, double) {
  const auto seed = GENERATE(take(5, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto model = small_model<TestType>(rng);
  const fs::path dir = mbk::test::temp_dir("model-rt");
  mbk::io::write_sequential(dir, model);
  const auto back = mbk::io::read_sequential<TestType>(dir);
  REQUIRE(back.layers().size() == 3);
  const auto in = ref::random_batch<TestType>(rng, 2, 7, 3);
  CHECK(max_diff(back.predict(in), model.predict(in)) == 0.0);  // the same weights, bit for bit
  // Read in the other precision: the weights convert exactly float -> double.
  if constexpr (std::is_same_v<TestType, float>) {
    const auto as_double = mbk::io::read_sequential<double>(dir);
    const auto expected = model.template cast<double>();
    nn::sequence_batch<double> in_d(2, 7, 3);
    for (index_t i = 0; i < in.size(); ++i) in_d.data()[static_cast<std::size_t>(i)] = in.data()[static_cast<std::size_t>(i)];
    CHECK(max_diff(as_double.predict(in_d), expected.predict(in_d)) == 0.0);
  }
  CHECK(load(dir / "model.json")["layers"][1]["weights"]["recurrent_bias"] == "gru_b.recurrent_bias.npy");
  fs::remove_all(dir);
}

TEST_CASE("bad model folders fail with the file and what was expected", "[io][nn_model][errors]") {
  using mbk::io::read_sequential;
  SECTION("no such folder / no model.json") {
    CHECK_THROWS_AS(read_sequential<double>("/nonexistent/mbk/model"), mbk::io_error);
    const fs::path empty = mbk::test::temp_dir("model-empty");
    CHECK_THROWS_WITH(read_sequential<double>(empty), Catch::Contains("model.json: missing"));
    fs::remove_all(empty);
  }
  folder f;
  auto j = load(f.model_json());
  SECTION("invalid JSON names the line") {
    std::ofstream(f.model_json()) << "{\n  \"format\": \"mbk-sequential\",\n  \"layers\": [\n}\n";
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("model.json:4:") && Catch::Contains("not valid JSON"));
  }
  SECTION("wrong format or a future version") {
    j["format"] = "keras";
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("format: expected \"mbk-sequential\""));
    j["format"] = "mbk-sequential";
    j["format_version"] = 2;
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("format_version: expected an integer in [1, 1]"));
  }
  SECTION("unknown layer type") {
    j["layers"][1]["type"] = "conv1d";
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir),
                      Catch::Contains("layers[1].type: unknown layer type 'conv1d'; expected lstm, gru or dense"));
  }
  SECTION("unknown activation") {
    j["layers"][0]["recurrent_activation"] = "softsign";
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("layers[0].recurrent_activation: unknown activation 'softsign'") &&
                                                          Catch::Contains("hard_sigmoid"));
  }
  SECTION("missing field") {
    j["layers"][2].erase("units");
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("layers[2].units: missing; expected an integer"));
  }
  SECTION("missing weight file") {
    fs::remove(f.dir / "gru_b.kernel.npy");
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("layers[1].weights.kernel: weight file") &&
                                                          Catch::Contains("gru_b.kernel.npy does not exist"));
  }
  SECTION("weight of the wrong shape") {
    mbk::io::write_npy(f.dir / "lstm_a.recurrent_kernel.npy", mbk::ndarray<float>({6, 23}));
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("lstm_a.recurrent_kernel.npy: shape: expected (6, 24)") &&
                                                          Catch::Contains("units x 4 units") && Catch::Contains("found (6, 23)"));
    // units that disagree with the weights are the same error, seen from the other side
    j["layers"][0]["units"] = 7;
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("lstm_a.kernel.npy: shape: expected (3, 28)"));
  }
  SECTION("integer weights") {
    mbk::io::write_npy(f.dir / "head.bias.npy", mbk::ndarray<std::int64_t>({4}));
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("head.bias.npy: descr: expected float32 or float64"));
  }
  SECTION("a weight file outside the folder") {
    j["layers"][2]["weights"]["bias"] = "../head.bias.npy";
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("layers[2].weights.bias: expected a file name inside the model folder"));
  }
  SECTION("a stack Keras would reject") {
    j["layers"][0]["return_sequences"] = false;  // the GRU after it needs a sequence
    save(f.model_json(), j);
    CHECK_THROWS_WITH(read_sequential<double>(f.dir), Catch::Contains("model.json: layers: layers[1] (gru 'gru_b') input"));
  }
}

TEST_CASE("marker augmenter folders round-trip and reject descriptions that do not fit", "[io][augmenter][errors]") {
  std::mt19937 rng(12);
  mbk::augment::augmenter_io io;
  io.input_markers = {"RHip", "LHip", "Neck"};
  io.reference_of = {"RHip", "LHip"};
  io.output_markers = {"m1", "m2"};
  io.input_mean = Eigen::VectorXd::LinSpaced(11, -1, 1);
  io.input_std = Eigen::VectorXd::LinSpaced(11, 0.5, 2);
  auto l = ref::random_lstm<double>(rng, 11, 4, true, false);
  auto d = ref::random_dense<double>(rng, 4, 6, false);
  const mbk::augment::marker_augmenter<double> model(nn::sequential<double>(11, {l, d}), io);
  const fs::path dir = mbk::test::temp_dir("augmenter");
  mbk::io::write_marker_augmenter(dir, model);
  const auto back = mbk::io::read_marker_augmenter<float>(dir);
  CHECK(back.input_markers() == io.input_markers);
  CHECK(back.output_markers() == io.output_markers);
  CHECK(back.io().reference_of == io.reference_of);
  CHECK(back.io().input_mean == io.input_mean);
  CHECK(back.io().input_std == io.input_std);
  CHECK(back.io().extra_features == io.extra_features);

  auto j = load(dir / "augmenter.json");
  SECTION("marker count that does not fit the network") {
    j["output_markers"] = {"m1", "m2", "m3"};
    save(dir / "augmenter.json", j);
    CHECK_THROWS_WITH(mbk::io::read_marker_augmenter<double>(dir), Catch::Contains("augmenter.json: outputs (3 x output markers) = 9"));
  }
  SECTION("unknown extra feature") {
    j["extra_features"] = {"height", "age"};
    save(dir / "augmenter.json", j);
    CHECK_THROWS_WITH(mbk::io::read_marker_augmenter<double>(dir), Catch::Contains("extra_features[1]: unknown feature 'age'"));
  }
  SECTION("normalisation of the wrong size") {
    mbk::io::write_npy(dir / "input_std.npy", mbk::ndarray<double>({10}, 1.0));
    CHECK_THROWS_WITH(mbk::io::read_marker_augmenter<double>(dir), Catch::Contains("input_std.npy: shape: expected (11,)"));
  }
  SECTION("missing augmenter.json") {
    fs::remove(dir / "augmenter.json");
    CHECK_THROWS_WITH(mbk::io::read_marker_augmenter<double>(dir), Catch::Contains("augmenter.json: missing"));
  }
  fs::remove_all(dir);
}
