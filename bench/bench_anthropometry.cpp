// The measurements of a body mesh (anthropometry/measure.hpp) on the procedural body at two
// subdivision levels (2: 7.7k vertices; 3: 31k) and on MakeHuman's default human (13,380
// vertices, ../shared/data/makehuman, argument 0; skipped without the shared data): the issue's
// goal is volume + the 17 measurements in <= 1 ms on one thread for a 10k-20k-vertex mesh.
//   BM_MeasureWithoutSegments: volume, 14 circumferences, 5 lengths, weight (no segment cuts).
//   BM_MeasureAll:             the same plus the 14 boundary cuts, the connected parts and the
//                              15 segments' masses, centres of mass and inertias (torso and arm
//                              weights come from those).
//
// Peer mode (used by bench/peers/anthropometry.py, which times NumPy / SciPy code doing the same
// volume and circumferences in the same run):
//   bench_anthropometry --peer OUT_DIR LEVEL REPEATS
// writes OUT_DIR/{vertices,faces,circ_points,circ_normals,circ_tape,volume}.npy for the mean body
// (H 1.70 m) and prints the best times of both measure variants.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "mbk/anthropometry/body_model_plan.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/io/makehuman.hpp"
#include "mbk/io/npy.hpp"

namespace {

namespace A = mbk::anthropometry;

/// A posed procedural body with its plans (all definitions; without boundaries and segments).
struct fixture {
  mbk::body::body_model<double> model;
  mbk::RowsX3<double> vertices, joints;
  A::plan all, without_segments;

  explicit fixture(int level)
      : model(level > 0 ? mbk::body::make_procedural_body<double>({level})
                        : mbk::io::load_makehuman<double>(std::filesystem::path(MBK_SHARED_DATA_DIR) / "makehuman")) {
    mbk::body::body_parameters<double> p(model);
    if (level > 0) p.beta = mbk::body::procedural_beta({1.70, 0.1, 0.3});
    mbk::body::body_workspace<double> ws(model);
    vertices.resize(model.vertices(), 3);
    mbk::body::forward(model, p, ws, vertices);
    joints = ws.posed_joints;
    all = A::make_plan(model);
    A::definitions d = A::definitions_for(model.name);
    d.boundaries.clear();
    d.segments.clear();
    d.torso.clear();
    d.left_arm.clear();
    d.right_arm.clear();
    without_segments = A::make_plan(d, model);
  }
  [[nodiscard]] A::measurements measure(const A::plan& p, A::measure_workspace& ws) const {
    return A::measure(p, vertices.rowwise(), model.faces.rowwise(), joints.rowwise(), {}, ws);
  }
};

bool have_makehuman() { return std::filesystem::exists(std::filesystem::path(MBK_SHARED_DATA_DIR) / "makehuman"); }

const fixture& body_at(int level) {
  static const fixture f2(2), f3(3);
  if (level == 0) {
    static const fixture mh(0);
    return mh;
  }
  return level == 2 ? f2 : f3;
}

void run(benchmark::State& state, bool segments) {
  if (state.range(0) == 0 && !have_makehuman()) {
    state.SkipWithError("../shared/data/makehuman is absent");
    return;
  }
  const auto& f = body_at(static_cast<int>(state.range(0)));
  A::measure_workspace ws;
  for (auto _ : state) {
    auto r = f.measure(segments ? f.all : f.without_segments, ws);
    benchmark::DoNotOptimize(r.volume_m3);
  }
  state.counters["vertices"] = static_cast<double>(f.model.vertices());
  state.counters["faces"] = static_cast<double>(f.model.faces.rows());
  state.SetItemsProcessed(state.iterations() * f.model.faces.rows());  // faces/s
}

void BM_MeasureWithoutSegments(benchmark::State& state) { run(state, false); }
BENCHMARK(BM_MeasureWithoutSegments)->Arg(2)->Arg(0)->Arg(3)->Unit(benchmark::kMicrosecond);

void BM_MeasureAll(benchmark::State& state) { run(state, true); }
BENCHMARK(BM_MeasureAll)->Arg(2)->Arg(0)->Arg(3)->Unit(benchmark::kMicrosecond);

void BM_MakePlan(benchmark::State& state) {
  const auto& f = body_at(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto p = A::make_plan(f.model);
    benchmark::DoNotOptimize(p.vertex_count);
  }
}
BENCHMARK(BM_MakePlan)->Arg(2)->Unit(benchmark::kMillisecond);

/// Best wall time of `repeats` runs of f, in seconds.
template <class F>
double best_seconds(int repeats, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return best;
}

int run_peer(const std::filesystem::path& dir, int level, int repeats) {
  const fixture f(level);
  A::measure_workspace ws;
  A::measurements r;
  const double t_without = best_seconds(repeats, [&] { r = f.measure(f.without_segments, ws); });
  const double t_all = best_seconds(repeats, [&] { benchmark::DoNotOptimize(f.measure(f.all, ws).volume_m3); });
  const auto n = static_cast<mbk::index_t>(r.circumferences.size());
  mbk::MatXRowMajor<double> points(n, 3), normals(n, 3);
  mbk::VecX<double> tape(n);
  for (mbk::index_t i = 0; i < n; ++i) {
    const auto& c = r.circumferences[static_cast<std::size_t>(i)];
    points.row(i) = c.point.transpose();
    normals.row(i) = c.normal.transpose();
    tape[i] = c.tape_m;
  }
  namespace io = mbk::io;
  io::write_npy(dir / "vertices.npy", mbk::ndarray<double>::from_matrix(f.vertices));
  io::write_npy(dir / "faces.npy", mbk::ndarray<std::int32_t>::from_matrix(f.model.faces));
  io::write_npy(dir / "circ_points.npy", mbk::ndarray<double>::from_matrix(points));
  io::write_npy(dir / "circ_normals.npy", mbk::ndarray<double>::from_matrix(normals));
  io::write_npy(dir / "circ_tape.npy", mbk::ndarray<double>::from_matrix(tape));
  io::write_npy(dir / "volume.npy", mbk::ndarray<double>::from_matrix(mbk::VecX<double>::Constant(1, r.volume_m3)));
  std::printf("mbk_without_segments_seconds %.9g\nmbk_all_seconds %.9g\n", t_without, t_all);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--peer") {
    if (argc != 5) {
      std::fprintf(stderr, "usage: %s --peer OUT_DIR LEVEL REPEATS\n", argv[0]);
      return 2;
    }
    return run_peer(argv[2], std::atoi(argv[3]), std::max(1, std::atoi(argv[4])));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
