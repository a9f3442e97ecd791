// Filtering: sosfiltfilt / filtfilt over a 6,000-frame x 171-channel trajectory (57 markers x 3,
// row-major as MarkerTrajectory stores it), one thread; the segment-wise variant on the same data
// with 5 % of the samples missing; one long series; the design itself.
//
// Peer mode (used by bench/peers/filter.py, which times scipy on the same data in the same run):
//   bench_filter --peer IN.npy OUT_SOS.npy OUT_BA.npy REPEATS
// reads a frames x channels float64 array, filters every column with butter(2, 6/30) as sections
// and as (b, a), writes both results and prints the best wall time of REPEATS runs of each.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/filter/residual_analysis.hpp"
#include "mbk/io/npy.hpp"
#include "peer_timing.hpp"

namespace {

constexpr mbk::index_t kFrames = 6000, kChannels = 171;

/// Smooth random walks plus noise: what marker coordinates look like.
mbk::MatXRowMajor<double> trajectory_like(mbk::index_t frames, mbk::index_t channels, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  mbk::MatXRowMajor<double> x(frames, channels);
  for (mbk::index_t c = 0; c < channels; ++c) {
    double v = n(rng), p = n(rng);
    for (mbk::index_t f = 0; f < frames; ++f) {
      v += 0.01 * n(rng);
      p += 0.01 * v;
      x(f, c) = p + 0.002 * n(rng);
    }
  }
  return x;
}

void BM_SosFiltFiltTrajectory(benchmark::State& state) {
  // Pose2Sim's setting: --order 4 = a 2nd-order design run forward and backward, 6 Hz at 60 Hz;
  // range(0) is the design order (sections = order / 2).
  const auto sos = mbk::butter_sos<double>(static_cast<int>(state.range(0)), 6.0, mbk::filter_band::lowpass, 60.0);
  const auto x = trajectory_like(kFrames, kChannels);
  for (auto _ : state) {
    auto y = mbk::sosfiltfilt(sos, x);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * kFrames * kChannels);  // samples/s
  state.SetBytesProcessed(state.iterations() * kFrames * kChannels * static_cast<std::int64_t>(sizeof(double)));
}
BENCHMARK(BM_SosFiltFiltTrajectory)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_FiltFiltBaTrajectory(benchmark::State& state) {
  const auto tf = mbk::butter_ba<double>(static_cast<int>(state.range(0)), 6.0, mbk::filter_band::lowpass, 60.0);
  const auto x = trajectory_like(kFrames, kChannels);
  for (auto _ : state) {
    auto y = mbk::filtfilt(tf, x);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * kFrames * kChannels);
}
BENCHMARK(BM_FiltFiltBaTrajectory)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_SosFiltFiltSegments(benchmark::State& state) {
  // 5 % missing in gaps of 1..10 frames on every channel: every run is filtered on its own.
  const auto sos = mbk::butter_sos<double>(2, 6.0, mbk::filter_band::lowpass, 60.0);
  auto base = trajectory_like(kFrames, kChannels);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (mbk::index_t c = 0; c < kChannels; ++c)
    for (mbk::index_t f = static_cast<mbk::index_t>(u(rng) * 200); f < kFrames; f += 1 + static_cast<mbk::index_t>(u(rng) * 200)) {
      const auto len = 1 + static_cast<mbk::index_t>(u(rng) * 10);
      for (mbk::index_t k = f; k < std::min(kFrames, f + len); ++k) base(k, c) = mbk::missing();
      f += len;
    }
  mbk::MatXRowMajor<double> work(kFrames, kChannels);
  for (auto _ : state) {
    work = base;
    auto r = mbk::sosfiltfilt_segments_in_place(sos, work);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * kFrames * kChannels);
}
BENCHMARK(BM_SosFiltFiltSegments)->Unit(benchmark::kMillisecond);

void BM_SosFiltFiltSeries(benchmark::State& state) {
  const auto sos = mbk::butter_sos<double>(static_cast<int>(state.range(0)), 6.0, mbk::filter_band::lowpass, 60.0);
  const Eigen::VectorXd x = trajectory_like(static_cast<mbk::index_t>(1) << 16, 1).col(0);
  for (auto _ : state) {
    auto y = mbk::sosfiltfilt(sos, x);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * x.size());
}
BENCHMARK(BM_SosFiltFiltSeries)->Arg(2)->Arg(8)->Unit(benchmark::kMicrosecond);

// Residual analysis of one keypoint (x, y, z) of a 40 s capture at 30 fps: 23 candidate
// cut-offs (1-12 Hz), each a segment-wise zero-lag filter plus Stein's risk; the pipeline runs
// it once per keypoint.
void BM_ResidualAnalysisKeypoint(benchmark::State& state) {
  const Eigen::MatrixXd x = trajectory_like(1200, 3);
  for (auto _ : state) {
    auto r = mbk::residual_analysis(x, 30.0);
    benchmark::DoNotOptimize(r.least_risk_cutoff_hz);
  }
  state.SetItemsProcessed(state.iterations() * x.rows());
}
BENCHMARK(BM_ResidualAnalysisKeypoint)->Unit(benchmark::kMillisecond);

void BM_ButterDesign(benchmark::State& state) {
  const int order = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto sos = mbk::butter_sos<double>(order, 0.2);
    benchmark::DoNotOptimize(sos.data());
  }
}
BENCHMARK(BM_ButterDesign)->Arg(2)->Arg(10)->Unit(benchmark::kMicrosecond);

using mbk::bench::best_seconds;

int run_peer(const char* in, const char* out_sos, const char* out_ba, int repeats) {
  const auto x = mbk::io::read_npy(in).cast<double>();
  const mbk::MatXRowMajor<double> data = x.matrix();
  const auto sos = mbk::butter_sos<double>(2, 6.0 / 30.0);
  const auto tf = mbk::butter_ba<double>(2, 6.0 / 30.0);
  mbk::MatXRowMajor<double> y_sos, y_ba;
  const double t_sos = best_seconds(repeats, [&] { y_sos = mbk::sosfiltfilt(sos, data); });
  const double t_ba = best_seconds(repeats, [&] { y_ba = mbk::filtfilt(tf, data); });
  mbk::io::write_npy(out_sos, mbk::ndarray<double>::from_matrix(y_sos));
  mbk::io::write_npy(out_ba, mbk::ndarray<double>::from_matrix(y_ba));
  std::printf("mbk_sosfiltfilt_seconds %.9g\nmbk_filtfilt_seconds %.9g\n", t_sos, t_ba);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--peer") {
    if (argc != 6) {
      std::fprintf(stderr, "usage: %s --peer IN.npy OUT_SOS.npy OUT_BA.npy REPEATS\n", argv[0]);
      return 2;
    }
    return run_peer(argv[2], argv[3], argv[4], std::max(1, std::atoi(argv[5])));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
