// mbk::nn::sequential: stacks agree with the layer-by-layer scalar reference; shape validation at
// construction names the layer and the mismatch; bad input is rejected, never propagated.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "mbk/nn/sequential.hpp"
#include "support/nn_reference.hpp"

namespace ref = mbk::test::nnref;
using mbk::index_t;
namespace nn = mbk::nn;

namespace {
index_t draw(std::mt19937& rng, index_t lo, index_t hi) { return std::uniform_int_distribution<index_t>(lo, hi)(rng); }

/// A random stack like the augmenters': recurrent layers, then a TimeDistributed(Dense) head
/// (or a Dense head on the last step when the last recurrent layer drops the time axis).
template <class T>
nn::sequential<T> random_stack(std::mt19937& rng, index_t inputs) {
  std::vector<nn::layer<T>> layers;
  index_t width = inputs;
  const index_t recurrent = draw(rng, 1, 3);
  const bool last_step_only = draw(rng, 0, 3) == 0;
  for (index_t i = 0; i < recurrent; ++i) {
    const index_t units = draw(rng, 1, 24);
    const bool seqs = !(last_step_only && i + 1 == recurrent);
    if (draw(rng, 0, 1) == 0) layers.emplace_back(ref::random_lstm<T>(rng, width, units, seqs, false));
    else layers.emplace_back(ref::random_gru<T>(rng, width, units, seqs, false));
    width = units;
  }
  auto head = ref::random_dense<T>(rng, width, draw(rng, 1, 12), false);
  head.time_distributed = !last_step_only;
  layers.emplace_back(head);
  return nn::sequential<T>(inputs, std::move(layers));
}
}  // namespace

TEMPLATE_TEST_CASE("sequential equals its layers applied in turn (scalar reference)", "[nn][sequential]", float, double) {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const index_t inputs = draw(rng, 1, 20);
  const auto model = random_stack<TestType>(rng, inputs);
  const auto in = ref::random_batch<TestType>(rng, draw(rng, 1, 3), draw(rng, 1, 12), inputs);
  nn::sequence_batch<TestType> out;
  nn::sequential_workspace<TestType> ws;
  model.predict(in, out, ws);
  REQUIRE(out.features() == model.output_size());
  REQUIRE(out.steps() == (model.returns_sequences() ? in.steps() : 1));
  const double tol = std::is_same_v<TestType, double> ? 1e-12 : 3e-5;
  for (index_t b = 0; b < in.batch(); ++b)
    CHECK(ref::max_abs_diff(ref::sequence_of(out, b), ref::model(model, ref::sequence_of(in, b))) <= tol);
  // A reused workspace gives the same result, bit for bit.
  nn::sequence_batch<TestType> again;
  model.predict(in, again, ws);
  for (index_t b = 0; b < in.batch(); ++b) CHECK(ref::max_abs_diff(ref::sequence_of(again, b), ref::sequence_of(out, b)) == 0.0);
}

TEST_CASE("sequential::cast converts every layer", "[nn][sequential]") {
  std::mt19937 rng(9);
  const auto model = random_stack<double>(rng, 6);
  const auto f = model.cast<float>();
  REQUIRE(f.layers().size() == model.layers().size());
  CHECK(f.input_size() == model.input_size());
  CHECK(f.output_size() == model.output_size());
  const auto in = ref::random_batch<double>(rng, 1, 8, 6);
  nn::sequence_batch<float> in_f(1, 8, 6);
  for (index_t t = 0; t < 8; ++t)
    for (index_t k = 0; k < 6; ++k) in_f(0, t, k) = static_cast<float>(in(0, t, k));
  const auto yd = model.predict(in);
  const auto yf = f.predict(in_f);
  CHECK(ref::max_abs_diff(ref::sequence_of(yf, 0), ref::sequence_of(yd, 0)) <= 1e-5);
}

TEST_CASE("sequential rejects inconsistent stacks at construction, naming the layer", "[nn][sequential][errors]") {
  std::mt19937 rng(4);
  using L = std::vector<nn::layer<double>>;
  SECTION("input size of the first layer") {
    CHECK_THROWS_WITH(nn::sequential<double>(5, L{ref::random_lstm<double>(rng, 4, 8, true, false)}),
                      Catch::Contains("layers[0] (lstm 'lstm_test') input size = 4") &&
                          Catch::Contains("expected 5, the output size of the model input"));
  }
  SECTION("width between layers") {
    CHECK_THROWS_WITH(nn::sequential<double>(4, L{ref::random_lstm<double>(rng, 4, 8, true, false),
                                                  ref::random_dense<double>(rng, 7, 3, false)}),
                      Catch::Contains("layers[1] (dense 'dense_test') input size = 7") &&
                          Catch::Contains("layers[0] (lstm 'lstm_test')"));
  }
  SECTION("a recurrent layer after the time axis was dropped") {
    CHECK_THROWS_WITH(nn::sequential<double>(4, L{ref::random_lstm<double>(rng, 4, 8, false, false),
                                                  ref::random_gru<double>(rng, 8, 3, true, false)}),
                      Catch::Contains("layers[1] (gru 'gru_test') input") && Catch::Contains("return_sequences = false"));
  }
  SECTION("TimeDistributed after the time axis was dropped") {
    auto head = ref::random_dense<double>(rng, 8, 3, false);
    head.time_distributed = true;
    CHECK_THROWS_WITH(nn::sequential<double>(4, L{ref::random_lstm<double>(rng, 4, 8, false, false), head}),
                      Catch::Contains("layers[1] (dense 'dense_test')") && Catch::Contains("expected a sequence"));
    head.time_distributed = false;  // a plain Dense on the last step is fine
    CHECK_NOTHROW(nn::sequential<double>(4, L{ref::random_lstm<double>(rng, 4, 8, false, false), head}));
  }
  SECTION("weights that do not fit together") {
    auto l = ref::random_lstm<double>(rng, 4, 8, true, false);
    l.recurrent_kernel = ref::random_matrix<double>(rng, 8, 31, 1.0);
    CHECK_THROWS_WITH(nn::sequential<double>(4, L{l}),
                      Catch::Contains("layers[0] (lstm 'lstm_test'): lstm_test.recurrent_kernel shape"));
  }
  SECTION("no layers, no inputs") {
    CHECK_THROWS_AS(nn::sequential<double>(4, L{}), mbk::invalid_argument);
    CHECK_THROWS_AS(nn::sequential<double>(0, L{ref::random_dense<double>(rng, 1, 1, false)}), mbk::invalid_argument);
  }
}

TEST_CASE("sequential::predict rejects a wrong width and non-finite input", "[nn][sequential][errors]") {
  std::mt19937 rng(8);
  const auto model = random_stack<double>(rng, 5);
  nn::sequence_batch<double> bad(1, 4, 6), out;
  nn::sequential_workspace<double> ws;
  CHECK_THROWS_WITH(model.predict(bad, out, ws), Catch::Contains("input features = 6") && Catch::Contains("5"));
  auto in = ref::random_batch<double>(rng, 2, 4, 5);
  in(1, 2, 3) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(model.predict(in, out, ws), Catch::Contains("input(1, 2, 3) = nan") && Catch::Contains("finite"));
  in(1, 2, 3) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(model.predict(in, out, ws), mbk::invalid_argument);
  in(1, 2, 3) = 0;
  CHECK_THROWS_AS(model.predict(in, in, ws), mbk::invalid_argument);  // output over its own input
}
