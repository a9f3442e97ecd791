// mbk::nn layers (activations, Dense, LSTM, GRU) against the independent scalar reference of
// nn_reference.hpp on random weights and inputs, in float and double; closed-form cases; state
// hand-over; and the allocation-free time loop.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "mbk/nn/dense.hpp"
#include "mbk/nn/gru.hpp"
#include "mbk/nn/lstm.hpp"
#include "support/nn_reference.hpp"

namespace ref = mbk::test::nnref;
using mbk::index_t;
using mbk::nn::activation;

namespace {

template <class T>
constexpr double tolerance() {
  // double: rounding of ~100-term sums; float: a few ulp of float per step, accumulated over the
  // short sequences used here.
  return std::is_same_v<T, double> ? 1e-12 : 2e-5;
}

index_t draw(std::mt19937& rng, index_t lo, index_t hi) { return std::uniform_int_distribution<index_t>(lo, hi)(rng); }

template <class T>
ref::seq run_lstm_sequence(const mbk::nn::lstm<T>& l, const mbk::nn::sequence_batch<T>& in, index_t b) {
  mbk::nn::sequence_batch<T> out;
  mbk::nn::recurrent_workspace<T> ws;
  l.forward(in, out, ws);
  return ref::sequence_of(out, b);
}

}  // namespace

TEST_CASE("activation names round-trip and unknown names are rejected", "[nn][activation]") {
  for (auto a : {activation::linear, activation::relu, activation::tanh, activation::sigmoid, activation::hard_sigmoid})
    CHECK(mbk::nn::activation_from_name(mbk::nn::activation_name(a)) == a);
  CHECK_FALSE(mbk::nn::activation_from_name("softmax").has_value());
  CHECK_FALSE(mbk::nn::activation_from_name("Tanh").has_value());
  CHECK(mbk::nn::activation_names() == "linear, relu, tanh, sigmoid, hard_sigmoid");
}

TEMPLATE_TEST_CASE("activations match their Keras 2 definitions", "[nn][activation]", float, double) {
  // Known values, including the clip points of hard_sigmoid (0.2 x + 0.5 reaches 0 at -2.5 and
  // 1 at 2.5) and saturation far out.
  std::vector<TestType> x = {-100, -3, -2.5, -1, -1e-3, 0, 1e-3, 0.5, 2.5, 3, 100};
  for (auto a : {activation::linear, activation::relu, activation::tanh, activation::sigmoid, activation::hard_sigmoid}) {
    CAPTURE(mbk::nn::activation_name(a));
    std::vector<TestType> y = x;
    mbk::nn::apply_activation(a, std::span<TestType>(y));
    for (std::size_t i = 0; i < x.size(); ++i) {
      CAPTURE(x[i]);
      CHECK(static_cast<double>(y[i]) == Approx(ref::activate(a, static_cast<double>(x[i]))).margin(
                                             std::is_same_v<TestType, float> ? 1e-6 : 1e-15));
    }
  }
  std::vector<TestType> nan = {std::numeric_limits<TestType>::quiet_NaN()};
  mbk::nn::apply_activation(activation::relu, std::span<TestType>(nan));
  CHECK(std::isnan(nan[0]));  // relu keeps missing values missing
}

TEMPLATE_TEST_CASE("activations agree with the reference on random inputs", "[nn][activation]", float, double) {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::vector<TestType> x(257);  // odd length: vector body plus a scalar tail
  for (auto& v : x) v = static_cast<TestType>(ref::activate(activation::linear, std::uniform_real_distribution<double>(-20, 20)(rng)));
  for (auto a : {activation::relu, activation::tanh, activation::sigmoid, activation::hard_sigmoid}) {
    CAPTURE(mbk::nn::activation_name(a));
    std::vector<TestType> y = x;
    mbk::nn::apply_activation(a, std::span<TestType>(y));
    double worst = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      worst = std::fmax(worst, std::fabs(static_cast<double>(y[i]) - ref::activate(a, static_cast<double>(x[i]))));
    CHECK(worst <= (std::is_same_v<TestType, float> ? 1e-6 : 1e-15));
  }
}

TEST_CASE("double tanh stays within its documented error of std::tanh", "[nn][activation]") {
  // activation.hpp: absolute error <= 4e-16 and relative error <= 5e-14, on a dense grid over
  // [-1, 1] (where the series / exp switch at 0.004 is), plus tiny, subnormal, huge and signed
  // zero inputs.
  std::vector<double> x;
  for (int i = -200000; i <= 200000; ++i) x.push_back(i * 5e-6);
  for (double v : {1e-300, 4e-320, 0.00399999, 0.004, 0.00400001, 19.0, 354.0, 400.0, 1e300}) {
    x.push_back(v);
    x.push_back(-v);
  }
  x.push_back(-0.0);
  std::vector<double> y = x;
  mbk::nn::apply_activation(activation::tanh, std::span<double>(y));
  double worst_abs = 0, worst_rel = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = std::tanh(x[i]);
    worst_abs = std::fmax(worst_abs, std::fabs(y[i] - e));
    if (e != 0) worst_rel = std::fmax(worst_rel, std::fabs(y[i] - e) / std::fabs(e));
  }
  CHECK(worst_abs <= 4e-16);
  CHECK(worst_rel <= 5e-14);
}

TEMPLATE_TEST_CASE("Dense matches the scalar reference on random weights", "[nn][dense]", float, double) {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto l = ref::random_dense<TestType>(rng, draw(rng, 1, 40), draw(rng, 1, 40), true);
  const auto in = ref::random_batch<TestType>(rng, draw(rng, 1, 3), draw(rng, 0, 9), l.input_size());
  mbk::nn::sequence_batch<TestType> out;
  l.forward(in, out);
  REQUIRE(out.batch() == in.batch());
  REQUIRE(out.steps() == in.steps());
  REQUIRE(out.features() == l.units());
  for (index_t b = 0; b < in.batch(); ++b)
    CHECK(ref::max_abs_diff(ref::sequence_of(out, b), ref::dense(l, ref::sequence_of(in, b))) <= tolerance<TestType>());
}

TEMPLATE_TEST_CASE("LSTM matches the scalar reference on random weights, sizes and activations", "[nn][lstm]", float,
                   double) {
  const auto seed = GENERATE(take(30, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const bool random_acts = draw(rng, 0, 2) == 0;  // mostly tanh / sigmoid, as trained models
  const auto l = ref::random_lstm<TestType>(rng, draw(rng, 1, 30), draw(rng, 1, 33), draw(rng, 0, 1) == 1, random_acts);
  const auto in = ref::random_batch<TestType>(rng, draw(rng, 1, 3), draw(rng, 0, 15), l.input_size(), 2.0);
  CAPTURE(l.input_size(), l.units(), l.return_sequences, in.batch(), in.steps());
  mbk::nn::sequence_batch<TestType> out;
  mbk::nn::recurrent_workspace<TestType> ws;
  l.forward(in, out, ws);
  REQUIRE(out.steps() == (l.return_sequences ? in.steps() : 1));
  for (index_t b = 0; b < in.batch(); ++b)
    CHECK(ref::max_abs_diff(ref::sequence_of(out, b), ref::lstm(l, ref::sequence_of(in, b))) <= tolerance<TestType>());
}

TEMPLATE_TEST_CASE("GRU (reset_after) matches the scalar reference on random weights", "[nn][gru]", float, double) {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto l = ref::random_gru<TestType>(rng, draw(rng, 1, 30), draw(rng, 1, 33), draw(rng, 0, 1) == 1,
                                           draw(rng, 0, 2) == 0);
  const auto in = ref::random_batch<TestType>(rng, draw(rng, 1, 3), draw(rng, 0, 15), l.input_size(), 2.0);
  CAPTURE(l.input_size(), l.units(), l.return_sequences, in.batch(), in.steps());
  mbk::nn::sequence_batch<TestType> out;
  mbk::nn::recurrent_workspace<TestType> ws;
  l.forward(in, out, ws);
  for (index_t b = 0; b < in.batch(); ++b)
    CHECK(ref::max_abs_diff(ref::sequence_of(out, b), ref::gru(l, ref::sequence_of(in, b))) <= tolerance<TestType>());
}

TEMPLATE_TEST_CASE("a given initial state is used, and chunked processing equals one pass", "[nn][lstm][gru]", float,
                   double) {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const index_t inputs = draw(rng, 1, 12), units = draw(rng, 1, 20), batch = draw(rng, 1, 3), steps = draw(rng, 2, 14);
  const auto in = ref::random_batch<TestType>(rng, batch, steps, inputs);
  const index_t split = draw(rng, 1, steps - 1);
  mbk::nn::sequence_batch<TestType> first(batch, split, inputs), second(batch, steps - split, inputs);
  for (index_t b = 0; b < batch; ++b)
    for (index_t t = 0; t < steps; ++t)
      for (index_t f = 0; f < inputs; ++f) (t < split ? first(b, t, f) : second(b, t - split, f)) = in(b, t, f);
  mbk::nn::recurrent_workspace<TestType> ws;

  SECTION("LSTM") {
    const auto l = ref::random_lstm<TestType>(rng, inputs, units, true, false);
    mbk::nn::lstm_state<TestType> state;
    state.h = ref::random_matrix<TestType>(rng, batch, units, 0.5);
    state.c = ref::random_matrix<TestType>(rng, batch, units, 0.5);
    const auto h0 = state.h, c0 = state.c;
    mbk::nn::sequence_batch<TestType> whole, a, b;
    l.forward(in, whole, ws, &state);
    const auto h_end = state.h, c_end = state.c;
    state.h = h0;
    state.c = c0;
    l.forward(first, a, ws, &state);
    l.forward(second, b, ws, &state);
    for (index_t s = 0; s < batch; ++s) {
      ref::vec h(static_cast<std::size_t>(units)), c(h);
      for (index_t j = 0; j < units; ++j) {
        h[static_cast<std::size_t>(j)] = static_cast<double>(h0(s, j));
        c[static_cast<std::size_t>(j)] = static_cast<double>(c0(s, j));
      }
      const auto expected = ref::lstm(l, ref::sequence_of(in, s), h, c);
      CHECK(ref::max_abs_diff(ref::sequence_of(whole, s), expected) <= tolerance<TestType>());
      auto joined = ref::sequence_of(a, s);
      for (const auto& v : ref::sequence_of(b, s)) joined.push_back(v);
      CHECK(ref::max_abs_diff(joined, ref::sequence_of(whole, s)) <= tolerance<TestType>());
    }
    CHECK((state.h - h_end).cwiseAbs().maxCoeff() <= tolerance<TestType>());
    CHECK((state.c - c_end).cwiseAbs().maxCoeff() <= tolerance<TestType>());
  }
  SECTION("GRU") {
    const auto l = ref::random_gru<TestType>(rng, inputs, units, true, false);
    mbk::nn::row_matrix<TestType> state = ref::random_matrix<TestType>(rng, batch, units, 0.5);
    const auto h0 = state;
    mbk::nn::sequence_batch<TestType> whole, a, b;
    l.forward(in, whole, ws, &state);
    const auto h_end = state;
    state = h0;
    l.forward(first, a, ws, &state);
    l.forward(second, b, ws, &state);
    for (index_t s = 0; s < batch; ++s) {
      ref::vec h(static_cast<std::size_t>(units));
      for (index_t j = 0; j < units; ++j) h[static_cast<std::size_t>(j)] = static_cast<double>(h0(s, j));
      CHECK(ref::max_abs_diff(ref::sequence_of(whole, s), ref::gru(l, ref::sequence_of(in, s), h)) <=
            tolerance<TestType>());
      auto joined = ref::sequence_of(a, s);
      for (const auto& v : ref::sequence_of(b, s)) joined.push_back(v);
      CHECK(ref::max_abs_diff(joined, ref::sequence_of(whole, s)) <= tolerance<TestType>());
    }
    CHECK((state - h_end).cwiseAbs().maxCoeff() <= tolerance<TestType>());
  }
}

TEMPLATE_TEST_CASE("each sequence of a batch is processed independently", "[nn][lstm]", float, double) {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto l = ref::random_lstm<TestType>(rng, draw(rng, 1, 10), draw(rng, 1, 20), true, false);
  const auto in = ref::random_batch<TestType>(rng, 4, draw(rng, 1, 10), l.input_size());
  const auto together = run_lstm_sequence(l, in, 2);
  mbk::nn::sequence_batch<TestType> alone(1, in.steps(), in.features());
  alone.sequence(0) = in.sequence(2);
  // Equal up to rounding: the input GEMM blocks a 4-sequence batch differently from a single one.
  CHECK(ref::max_abs_diff(together, run_lstm_sequence(l, alone, 0)) <= tolerance<TestType>());
}

TEMPLATE_TEST_CASE("LSTM with zero weights has its closed-form bias-only output", "[nn][lstm]", float, double) {
  // W = U = 0: z = b at every step, so with constant gates i, f, g, o
  //   c_t = f c_{t-1} + i g = i g (1 - f^t) / (1 - f),  h_t = o tanh(c_t).
  const index_t units = 5, inputs = 3, steps = 12;
  mbk::nn::lstm<TestType> l;
  l.kernel = mbk::nn::row_matrix<TestType>::Zero(inputs, 4 * units);
  l.recurrent_kernel = mbk::nn::row_matrix<TestType>::Zero(units, 4 * units);
  l.bias.resize(4 * units);
  for (index_t j = 0; j < 4 * units; ++j) l.bias(j) = static_cast<TestType>(0.3 * static_cast<double>(j % 7) - 0.8);
  std::mt19937 rng(7);
  const auto in = ref::random_batch<TestType>(rng, 2, steps, inputs, 10.0);  // inputs must not matter
  mbk::nn::sequence_batch<TestType> out;
  mbk::nn::recurrent_workspace<TestType> ws;
  l.forward(in, out, ws);
  const auto sig = [](double x) { return 1 / (1 + std::exp(-x)); };
  for (index_t j = 0; j < units; ++j) {
    const double i = sig(static_cast<double>(l.bias(j))), f = sig(static_cast<double>(l.bias(units + j)));
    const double g = std::tanh(static_cast<double>(l.bias(2 * units + j))), o = sig(static_cast<double>(l.bias(3 * units + j)));
    for (index_t t = 0; t < steps; ++t) {
      const double c = i * g * (1 - std::pow(f, static_cast<double>(t + 1))) / (1 - f);
      for (index_t b = 0; b < 2; ++b) CHECK(static_cast<double>(out(b, t, j)) == Approx(o * std::tanh(c)).margin(1e-6));
    }
  }
}

TEMPLATE_TEST_CASE("a saturated forget gate with a closed input gate keeps the initial cell state", "[nn][lstm]", float,
                   double) {
  // Bias +50 on f and -50 on i: f = 1 and i = 0 to within 2e-22, so c_t = c_0 for every t and
  // h_t = o tanh(c_0) whatever the input; o = sigmoid(b_o) with the o block of U zero.
  std::mt19937 rng(11);
  const index_t units = 6, inputs = 4, steps = 20;
  auto l = ref::random_lstm<TestType>(rng, inputs, units, true, false);
  for (index_t j = 0; j < units; ++j) {
    l.bias(j) = -50;
    l.bias(units + j) = 50;
    l.bias(3 * units + j) = 0.4f;
  }
  l.kernel.block(0, 0, inputs, 2 * units).setZero();
  l.recurrent_kernel.block(0, 0, units, 2 * units).setZero();
  l.kernel.block(0, 3 * units, inputs, units).setZero();
  l.recurrent_kernel.block(0, 3 * units, units, units).setZero();
  mbk::nn::lstm_state<TestType> state{ref::random_matrix<TestType>(rng, 1, units, 1.0),
                                      ref::random_matrix<TestType>(rng, 1, units, 2.0)};
  const auto c0 = state.c;
  const auto in = ref::random_batch<TestType>(rng, 1, steps, inputs, 5.0);
  mbk::nn::sequence_batch<TestType> out;
  mbk::nn::recurrent_workspace<TestType> ws;
  l.forward(in, out, ws, &state);
  const double o = 1 / (1 + std::exp(-0.4));
  for (index_t t = 0; t < steps; ++t)
    for (index_t j = 0; j < units; ++j)
      CHECK(static_cast<double>(out(0, t, j)) == Approx(o * std::tanh(static_cast<double>(c0(0, j)))).margin(1e-6));
  CHECK((state.c - c0).cwiseAbs().maxCoeff() <= 1e-6);
}

TEMPLATE_TEST_CASE("Dense with a zero kernel outputs act(bias)", "[nn][dense]", float, double) {
  mbk::nn::dense<TestType> l;
  l.kernel = mbk::nn::row_matrix<TestType>::Zero(4, 3);
  l.bias = mbk::nn::row_vector<TestType>(3);
  l.bias << -1, 0.25, 2;
  l.act = activation::relu;
  std::mt19937 rng(3);
  const auto in = ref::random_batch<TestType>(rng, 2, 5, 4, 100.0);
  mbk::nn::sequence_batch<TestType> out;
  l.forward(in, out);
  for (index_t b = 0; b < 2; ++b)
    for (index_t t = 0; t < 5; ++t) {
      CHECK(out(b, t, 0) == 0);
      CHECK(out(b, t, 1) == TestType(0.25));
      CHECK(out(b, t, 2) == 2);
    }
}

TEMPLATE_TEST_CASE("the recurrent time loop allocates nothing", "[nn][lstm][gru]", float, double) {
  // Eigen's heap allocations are forbidden around run_recurrence (EIGEN_RUNTIME_NO_MALLOC with a
  // throwing eigen_assert, see eigen_checked.hpp), with sizes as large as OpenCap's models.
  std::mt19937 rng(5);
  const auto in = ref::random_batch<TestType>(rng, 2, 50, 47);
  mbk::nn::sequence_batch<TestType> out;
  mbk::nn::recurrent_workspace<TestType> ws;
  const auto l = ref::random_lstm<TestType>(rng, 47, 128, true, false);
  const auto g = ref::random_gru<TestType>(rng, 47, 128, true, false);
  Eigen::internal::set_is_malloc_allowed(false);  // self-test of the mechanism
  CHECK_THROWS_AS(mbk::nn::row_matrix<TestType>(64, 64), mbk::test::eigen_assertion);
  Eigen::internal::set_is_malloc_allowed(true);

  l.prepare(in, out, ws);
  Eigen::internal::set_is_malloc_allowed(false);
  CHECK_NOTHROW(l.run_recurrence(in.batch(), in.steps(), ws, out));
  Eigen::internal::set_is_malloc_allowed(true);

  g.prepare(in, out, ws);
  Eigen::internal::set_is_malloc_allowed(false);
  CHECK_NOTHROW(g.run_recurrence(in.batch(), in.steps(), ws, out));
  Eigen::internal::set_is_malloc_allowed(true);
}

TEST_CASE("float and double layers agree over a long sequence", "[nn][lstm]") {
  // Two stacked 64-unit LSTMs over 400 steps, run in float and in double on the same (float-
  // representable) weights and inputs, so only the arithmetic differs: float rounding must not
  // accumulate along the time axis. 1e-5 is the augmentation's target accuracy.
  std::mt19937 rng(2024);
  const auto af = ref::random_lstm<float>(rng, 20, 64, true, false);
  const auto bf = ref::random_lstm<float>(rng, 64, 64, true, false);
  const auto ad = af.cast<double>(), bd = bf.cast<double>();
  const auto in_f = ref::random_batch<float>(rng, 1, 400, 20);
  mbk::nn::sequence_batch<double> in_d(1, 400, 20), tmp_d, out_d;
  for (index_t t = 0; t < 400; ++t)
    for (index_t f = 0; f < 20; ++f) in_d(0, t, f) = in_f(0, t, f);
  mbk::nn::sequence_batch<float> tmp_f, out_f;
  mbk::nn::recurrent_workspace<double> ws_d;
  mbk::nn::recurrent_workspace<float> ws_f;
  af.forward(in_f, tmp_f, ws_f);
  bf.forward(tmp_f, out_f, ws_f);
  ad.forward(in_d, tmp_d, ws_d);
  bd.forward(tmp_d, out_d, ws_d);
  double worst = 0;
  for (index_t t = 0; t < 400; ++t)
    for (index_t j = 0; j < 64; ++j)
      worst = std::fmax(worst, std::fabs(static_cast<double>(out_f(0, t, j)) - out_d(0, t, j)));
  CHECK(worst <= 1e-5);
}

TEST_CASE("layer validation names the layer, the weight and the expected shape", "[nn][errors]") {
  std::mt19937 rng(1);
  auto l = ref::random_lstm<double>(rng, 3, 4, true, false);
  CHECK_NOTHROW(l.validate());
  l.bias = ref::random_matrix<double>(rng, 1, 15, 1.0);
  CHECK_THROWS_WITH(l.validate(), Catch::Contains("lstm_test.bias") && Catch::Contains("1 x 15") &&
                                      Catch::Contains("expected 1 x 16"));
  l = ref::random_lstm<double>(rng, 3, 4, true, false);
  l.kernel = ref::random_matrix<double>(rng, 3, 12, 1.0);
  CHECK_THROWS_WITH(l.validate(), Catch::Contains("lstm_test.kernel") && Catch::Contains("3 x 12"));
  auto g = ref::random_gru<double>(rng, 3, 4, true, false);
  g.recurrent_bias = ref::random_matrix<double>(rng, 1, 4, 1.0);
  CHECK_THROWS_WITH(g.validate(), Catch::Contains("gru_test.recurrent_bias") && Catch::Contains("expected 1 x 12"));
  auto d = ref::random_dense<double>(rng, 3, 4, false);
  d.bias = ref::random_matrix<double>(rng, 1, 3, 1.0);
  CHECK_THROWS_AS(d.validate(), mbk::invalid_argument);
  // Wrong input width at run time.
  mbk::nn::sequence_batch<double> in(1, 2, 5), out;
  CHECK_THROWS_WITH(d.forward(in, out), Catch::Contains("dense_test input features") && Catch::Contains("3"));
  mbk::nn::recurrent_workspace<double> ws;
  mbk::nn::lstm_state<double> wrong{mbk::nn::row_matrix<double>::Zero(2, 4), mbk::nn::row_matrix<double>::Zero(2, 4)};
  l = ref::random_lstm<double>(rng, 5, 4, true, false);
  CHECK_THROWS_WITH(l.forward(in, out, ws, &wrong), Catch::Contains("initial state"));
}
