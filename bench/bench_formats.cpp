// File formats: reading the 400 OpenPose JSON files of the shared balancing trial into
// Keypoints2D; reading + writing a 10,000-frame x 64-marker TRC file, a 10,000-row x 64-column
// MOT file and a 10,000 x 192 float64 NPY file. bench/peers/formats.py runs the same work in
// Python (json, pandas, numpy) and prints the ratios.
//
// The TRC file: $MBK_BENCH_TRC when set (the peer script passes the file it generated, so both
// sides read the same bytes), otherwise one generated here with the same recipe; likewise
// $MBK_BENCH_MOT and $MBK_BENCH_NPY.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "mbk/io/calibration.hpp"
#include "mbk/io/npy.hpp"
#include "mbk/io/pose_trial.hpp"
#include "mbk/io/storage_file.hpp"
#include "mbk/io/trc.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path shared = MBK_SHARED_DATA_DIR;
const fs::path trial = shared / "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial";

/// 10,000 frames x 64 markers at 60 Hz: smooth-ish random walks in metres, full double precision.
mbk::MarkerTrajectory generated_trajectory() {
  constexpr int frames = 10000, markers = 64;
  std::vector<std::string> names;
  for (int m = 0; m < markers; ++m) names.push_back("marker_" + std::to_string(m));
  mbk::MarkerTrajectory t(names, frames, 60.0);
  std::mt19937 rng(42);
  std::normal_distribution<double> step(0, 0.002);
  auto d = t.data();
  for (int c = 0; c < 3 * markers; ++c) {
    double x = std::uniform_real_distribution<double>(-1, 1)(rng);
    for (int f = 0; f < frames; ++f) d[static_cast<std::size_t>(f * 3 * markers + c)] = x += step(rng);
  }
  return t;
}

/// The TRC file of the benchmark (see the top of the file).
const fs::path& trc_path() {
  static const fs::path path = [] {
    if (const char* env = std::getenv("MBK_BENCH_TRC")) return fs::path(env);
    const fs::path p = fs::temp_directory_path() / "mbk_bench_10000x64.trc";
    mbk::io::write_trc(p, generated_trajectory(), {}, {0});
    return p;
  }();
  return path;
}

/// 10,000 rows x 64 columns of random walks (radians), time at 100 Hz.
mbk::Storage generated_storage() {
  constexpr int rows = 10000, columns = 64;
  std::vector<std::string> names;
  for (int j = 0; j < columns; ++j) names.push_back("coordinate_" + std::to_string(j));
  mbk::Storage s(names, rows, false);
  std::mt19937 rng(7);
  std::normal_distribution<double> step(0, 0.01);
  auto d = s.data();
  for (int j = 0; j < columns; ++j) {
    double x = 0;
    for (int r = 0; r < rows; ++r) d[static_cast<std::size_t>(r * columns + j)] = x += step(rng);
  }
  for (int r = 0; r < rows; ++r) s.times()[static_cast<std::size_t>(r)] = r / 100.0;
  return s;
}

/// A benchmark input: the file named by environment variable `env` when set, otherwise `name` in
/// the temporary folder, written once by `make`.
template <class Make>
fs::path input_file(const char* env, const char* name, Make make) {
  if (const char* given = std::getenv(env)) return given;
  const fs::path p = fs::temp_directory_path() / name;
  make(p);
  return p;
}

const fs::path& mot_path() {
  static const fs::path path =
      input_file("MBK_BENCH_MOT", "mbk_bench_10000x64.mot", [](const fs::path& p) { mbk::io::write_storage(p, generated_storage(), {}, {0}); });
  return path;
}

const fs::path& npy_path() {
  static const fs::path path = input_file("MBK_BENCH_NPY", "mbk_bench_10000x192.npy", [](const fs::path& p) {
    const auto t = generated_trajectory();
    mbk::io::write_npy(p, mbk::ndarray<double>({10000, 192}, std::vector<double>(t.data().begin(), t.data().end())));
  });
  return path;
}

std::size_t folder_bytes(const fs::path& folder) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (e.is_regular_file() && e.path().extension() == ".json") n += e.file_size();
  return n;
}

void BM_ReadPoseTrial(benchmark::State& state) {
  if (!fs::exists(trial)) {
    state.SkipWithError("../shared/data is absent");
    return;
  }
  const mbk::CameraSet cams = mbk::io::read_calibration(shared / "pose2sim-demo/S00_Calibration/Calib_qualisys.toml");
  const std::size_t bytes = folder_bytes(trial / "pose-associated");
  mbk::index_t files = 0;
  for (auto _ : state) {
    auto t = mbk::io::read_pose_trial(trial, cams);
    files = t.keypoints.cameras() * t.keypoints.frames();
    benchmark::DoNotOptimize(t.keypoints.data().data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["files/s"] = benchmark::Counter(static_cast<double>(files), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["files"] = static_cast<double>(files);
}
BENCHMARK(BM_ReadPoseTrial)->Unit(benchmark::kMillisecond);

void BM_ReadTrc(benchmark::State& state) {
  const fs::path& p = trc_path();
  const auto bytes = fs::file_size(p);
  mbk::index_t frames = 0;
  for (auto _ : state) {
    auto t = mbk::io::read_trc(p);
    frames = t.frames();
    benchmark::DoNotOptimize(t.data().data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ReadTrc)->Unit(benchmark::kMillisecond);

/// Writing at full precision: state.range(0) significant digits, 0 = Python's repr (shortest).
/// The whole writer: text, temporary file, fsync, rename.
void BM_WriteTrc(benchmark::State& state) {
  const mbk::MarkerTrajectory t = mbk::io::read_trc(trc_path());
  const fs::path out = fs::temp_directory_path() / "mbk_bench_out.trc";
  const int digits = static_cast<int>(state.range(0));
  for (auto _ : state) mbk::io::write_trc(out, t, {}, {digits});
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * fs::file_size(out)));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(t.frames()), benchmark::Counter::kIsIterationInvariantRate);
  fs::remove(out);
}
BENCHMARK(BM_WriteTrc)->Arg(17)->Arg(0)->Unit(benchmark::kMillisecond);

/// The text alone (no file system), to separate formatting from the disk.
void BM_FormatTrc(benchmark::State& state) {
  const mbk::MarkerTrajectory t = mbk::io::read_trc(trc_path());
  const int digits = static_cast<int>(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string s = mbk::io::format_trc(t, {}, {digits});
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_FormatTrc)->Arg(17)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_ReadMot(benchmark::State& state) {
  const fs::path& p = mot_path();
  const auto bytes = fs::file_size(p);
  for (auto _ : state) {
    auto s = mbk::io::read_storage(p);
    benchmark::DoNotOptimize(s.data().data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_ReadMot)->Unit(benchmark::kMillisecond);

/// Writing a MOT file at Python's repr (0) or 17 significant digits.
void BM_WriteMot(benchmark::State& state) {
  const mbk::Storage s = mbk::io::read_storage(mot_path());
  const fs::path out = fs::temp_directory_path() / "mbk_bench_out.mot";
  const int digits = static_cast<int>(state.range(0));
  for (auto _ : state) mbk::io::write_storage(out, s, {}, {digits});
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * fs::file_size(out)));
  fs::remove(out);
}
BENCHMARK(BM_WriteMot)->Arg(17)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_ReadNpy(benchmark::State& state) {
  const fs::path& p = npy_path();
  const auto bytes = fs::file_size(p);
  for (auto _ : state) {
    auto a = mbk::io::read_npy(p);
    benchmark::DoNotOptimize(&a);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_ReadNpy)->Unit(benchmark::kMillisecond);

/// Arg 0: durability::synced (fsync before the rename, the default), 1: durability::unsynced
/// (rename only, as np.save, which does not fsync either).
void BM_WriteNpy(benchmark::State& state) {
  const mbk::ndarray<double> a = mbk::io::read_npy(npy_path()).get<double>();
  const fs::path out = fs::temp_directory_path() / "mbk_bench_out.npy";
  const auto d = state.range(0) == 0 ? mbk::io::durability::synced : mbk::io::durability::unsynced;
  for (auto _ : state) mbk::io::write_npy(out, a, d);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * fs::file_size(out)));
  fs::remove(out);
}
BENCHMARK(BM_WriteNpy)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
