// mbk::nn inference: the two networks of OpenCap's v0.3 marker augmenter (lower body: 4 LSTM(128)
// + TimeDistributed(Dense(105)) on 47 features; upper body: 5 LSTM(128) + TimeDistributed(Dense(24))
// on 23 features) over one sequence of 100, 1,000 and 10,000 frames, one thread, float and
// double. The weights are random with the trained models' shapes (the arithmetic does not depend
// on their values); bench/peers/lstm.py times the real weights against PyTorch and NumPy.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "mbk/nn/sequential.hpp"

namespace {

using mbk::index_t;

template <class T>
mbk::nn::row_matrix<T> random_matrix(std::mt19937& rng, index_t rows, index_t cols, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  mbk::nn::row_matrix<T> m(rows, cols);
  for (index_t i = 0; i < m.size(); ++i) m.data()[i] = static_cast<T>(d(rng));
  return m;
}

/// `depth` LSTM(units) layers returning sequences, then TimeDistributed(Dense(outputs)).
template <class T>
mbk::nn::sequential<T> augmenter_like(std::mt19937& rng, index_t inputs, index_t depth, index_t units, index_t outputs) {
  std::vector<mbk::nn::layer<T>> layers;
  index_t width = inputs;
  for (index_t i = 0; i < depth; ++i) {
    mbk::nn::lstm<T> l;
    l.kernel = random_matrix<T>(rng, width, 4 * units, 0.15);
    l.recurrent_kernel = random_matrix<T>(rng, units, 4 * units, 0.15);
    l.bias = random_matrix<T>(rng, 1, 4 * units, 0.3);
    layers.emplace_back(std::move(l));
    width = units;
  }
  mbk::nn::dense<T> head;
  head.kernel = random_matrix<T>(rng, width, outputs, 0.1);
  head.bias = random_matrix<T>(rng, 1, outputs, 0.1);
  head.time_distributed = true;
  layers.emplace_back(std::move(head));
  return mbk::nn::sequential<T>(inputs, std::move(layers));
}

/// Multiply-adds x 2 per frame: input and recurrent products of every LSTM layer, and the head.
template <class T>
double flops_per_frame(const mbk::nn::sequential<T>& m) {
  double f = 0;
  for (const auto& l : m.layers()) {
    if (const auto* s = std::get_if<mbk::nn::lstm<T>>(&l))
      f += 2.0 * static_cast<double>((s->input_size() + s->units()) * 4 * s->units());
    else if (const auto* d = std::get_if<mbk::nn::dense<T>>(&l))
      f += 2.0 * static_cast<double>(d->input_size() * d->units());
  }
  return f;
}

template <class T>
void BM_OpenCapAugmenterNetworks(benchmark::State& state) {
  const index_t frames = state.range(0);
  std::mt19937 rng(42);
  const auto lower = augmenter_like<T>(rng, 47, 4, 128, 105);
  const auto upper = augmenter_like<T>(rng, 23, 5, 128, 24);
  mbk::nn::sequence_batch<T> in_lower(1, frames, 47), in_upper(1, frames, 23), out_lower, out_upper;
  std::normal_distribution<double> n(0, 1);
  for (T& v : in_lower.data()) v = static_cast<T>(n(rng));
  for (T& v : in_upper.data()) v = static_cast<T>(n(rng));
  mbk::nn::sequential_workspace<T> ws;
  for (auto _ : state) {
    lower.predict(in_lower, out_lower, ws);
    upper.predict(in_upper, out_upper, ws);
    benchmark::DoNotOptimize(out_lower.data().data());
    benchmark::DoNotOptimize(out_upper.data().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * frames);
  state.counters["GFLOP/s"] =
      benchmark::Counter((flops_per_frame(lower) + flops_per_frame(upper)) * static_cast<double>(frames) / 1e9,
                         benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_TEMPLATE(BM_OpenCapAugmenterNetworks, float)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_OpenCapAugmenterNetworks, double)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

/// One LSTM(128) layer's time loop alone (the GEMV-bound part) on 1,000 steps.
template <class T>
void BM_LstmRecurrence(benchmark::State& state) {
  const index_t steps = 1000, units = 128;
  std::mt19937 rng(7);
  mbk::nn::lstm<T> l;
  l.kernel = random_matrix<T>(rng, units, 4 * units, 0.15);
  l.recurrent_kernel = random_matrix<T>(rng, units, 4 * units, 0.15);
  l.bias = random_matrix<T>(rng, 1, 4 * units, 0.3);
  mbk::nn::sequence_batch<T> in(1, steps, units), out;
  std::normal_distribution<double> n(0, 1);
  for (T& v : in.data()) v = static_cast<T>(n(rng));
  mbk::nn::recurrent_workspace<T> ws;
  l.prepare(in, out, ws);
  const std::vector<T> gates = ws.gates;
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(gates.begin(), gates.end(), ws.gates.begin());
    std::fill(ws.state.begin(), ws.state.end(), T(0));
    state.ResumeTiming();
    l.run_recurrence(1, steps, ws, out);
    benchmark::DoNotOptimize(out.data().data());
  }
  state.SetItemsProcessed(state.iterations() * steps);
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * units * 4 * units * steps / 1e9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_TEMPLATE(BM_LstmRecurrence, float)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_LstmRecurrence, double)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
