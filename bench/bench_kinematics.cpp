// Kinematics, one thread:
//  - forward kinematics + every marker's position and Jacobian (3 x nq per marker), for OpenSim's
//    scaled Gait2354 (23 coordinates, 39 markers) and the built-in
//    full-body model (38 coordinates, 64 markers);
//  - IK per frame on OpenSim's real gait trial (subject01_walk1, 73 frames at the setup's weights
//    and coordinate tasks) with OpenSim's stopping rule at accuracy 1e-5, each frame warm-started
//    from the previous one (the whole trial per iteration, time reported per frame);
//  - IK per frame of the built-in model on Pose2Sim's demo (BODY_25B + augmented markers);
//  - with Ceres (MBK_HAVE_CERES): the gait trial's IK with the Ceres backend (same problem,
//    same stopping rule), for comparison with the Eigen LM.
// The gait and demo data come from ../shared/data (MBK_SHARED_DATA_DIR); without it those
// benchmarks report an error and are skipped.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "mbk/io/opensim_setup.hpp"
#include "mbk/io/osim.hpp"
#include "mbk/io/trc.hpp"
#include "mbk/kinematics/builtin_model.hpp"
#include "mbk/kinematics/inverse_kinematics.hpp"
#if MBK_HAVE_CERES
#include "mbk/ceres/inverse_kinematics.hpp"
#endif

namespace {

namespace kin = mbk::kinematics;

std::filesystem::path shared(const std::string& relative) { return std::filesystem::path(MBK_SHARED_DATA_DIR) / relative; }

const std::string kGaitDir = "opensim/gait2354-walk-ik/";
const std::string kDemoTrc =
    "pose2sim-demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial/pose-3d/"
    "S00_P00_T01_BalancingTrial_0-100_filt_butterworth_LSTM.trc";

void fk_and_jacobians(benchmark::State& state, const kin::model& m) {
  kin::kinematics_workspace<double> ws(m);
  const mbk::VecX<double> q = m.default_coordinates().array() + 0.1;
  mbk::MatX<double> J(3 * m.num_markers(), m.num_coordinates());
  for (auto _ : state) {
    kin::forward_kinematics(m, ws, q);
    J.setZero();
    for (mbk::index_t i = 0; i < m.num_markers(); ++i) {
      const auto& mk = m.markers()[static_cast<std::size_t>(i)];
      const mbk::Vec3<double> x = kin::station_position(ws, mk.body, mk.location);
      kin::for_each_station_jacobian_term(m, ws, mk.body, x,
                                          [&](mbk::index_t c, const mbk::Vec3<double>& col) { J.block<3, 1>(3 * i, c) += col; });
    }
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["coordinates"] = static_cast<double>(m.num_coordinates());
  state.counters["markers"] = static_cast<double>(m.num_markers());
}

void BM_FkJacobian_Gait2354(benchmark::State& state) {
  if (!std::filesystem::exists(shared(kGaitDir))) return state.SkipWithError("../shared/data absent");
  fk_and_jacobians(state, mbk::io::read_osim(shared(kGaitDir + "subject01_simbody.osim")));
}

void BM_FkJacobian_Builtin(benchmark::State& state) { fk_and_jacobians(state, kin::builtin_full_body_model()); }

/// Solves frames of `data` in order per iteration; reports time per frame.
template <class Minimiser = kin::eigen_lm_minimiser>
void solve_trial(benchmark::State& state, const kin::ik_solver& s, const mbk::MarkerTrajectory& data, mbk::index_t first,
                 mbk::index_t last, const kin::ik_options& opt, const Minimiser& minimise = {}) {
  double iterations = 0;
  for (auto _ : state) {
    const auto t = kin::solve_trajectory(s, data, first, last, opt, {}, minimise);
    for (const auto& r : t.reports) iterations += r.solver.iterations;
    benchmark::DoNotOptimize(t.coordinates.data());
  }
  const auto frames = static_cast<double>(last - first + 1);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * (last - first + 1));
  state.counters["frames"] = frames;
  state.counters["lm_iterations_per_frame"] = iterations / (frames * static_cast<double>(state.iterations()));
  state.counters["ms_per_frame"] =
      benchmark::Counter(frames / 1e3, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <class Minimiser = kin::eigen_lm_minimiser>
void ik_gait_walk(benchmark::State& state, const Minimiser& minimise = {}) {
  if (!std::filesystem::exists(shared(kGaitDir))) return state.SkipWithError("../shared/data absent");
  const auto setup = mbk::io::read_ik_setup(shared(kGaitDir + "subject01_Setup_IK.xml"));
  const kin::model m = mbk::io::read_osim(setup.model_file);
  const mbk::MarkerTrajectory trc = mbk::io::read_trc(setup.marker_file);
  const kin::ik_solver s(m, setup.tasks, trc.marker_names());
  const auto [first, last] = kin::frames_in_time_range(trc, setup.time_range);
  kin::ik_options opt;
  opt.accuracy = 1e-5;
  solve_trial(state, s, trc, first, last, opt, minimise);
}

void BM_IK_Gait2354_Walk(benchmark::State& state) { ik_gait_walk(state); }
#if MBK_HAVE_CERES
void BM_IK_Gait2354_Walk_Ceres(benchmark::State& state) { ik_gait_walk(state, mbk::ceres_backend::ik_minimiser{}); }
#endif

void BM_IK_Builtin_Pose2SimDemo(benchmark::State& state) {
  if (!std::filesystem::exists(shared(kDemoTrc))) return state.SkipWithError("../shared/data absent");
  const mbk::MarkerTrajectory trc = mbk::io::read_trc(shared(kDemoTrc));
  const kin::model m = kin::builtin_full_body_model({.height = 1.72});
  const kin::ik_solver s(m, kin::all_markers_task_set(m), trc.marker_names());
  solve_trial(state, s, trc, 0, trc.frames() - 1, {});
}

}  // namespace

BENCHMARK(BM_FkJacobian_Gait2354)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FkJacobian_Builtin)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IK_Gait2354_Walk)->Unit(benchmark::kMillisecond);
#if MBK_HAVE_CERES
BENCHMARK(BM_IK_Gait2354_Walk_Ceres)->Unit(benchmark::kMillisecond);
#endif
BENCHMARK(BM_IK_Builtin_Pose2SimDemo)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
