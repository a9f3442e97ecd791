// Fitting the built-in procedural body to BODY_25B keypoints, one thread (body/fit.hpp,
// body/fit_2d.hpp): 8 frames of a standing subject with random joint rotations,
// - fit_3d: from the 3D keypoints (1 cm noise);
// - fit_2d: from their detections in the method's four cameras (2 px noise, lens distortion);
// each with the shape stage (beta + 8 poses jointly, then every frame) and with beta known
// (per-frame poses only). Time per call of fit(); items = frames.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "mbk/body/fit.hpp"
#include "mbk/body/fit_2d.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/core/skeleton.hpp"
#include "mbk/synth/camera_rig.hpp"

namespace {

using namespace mbk;
using namespace mbk::body;

constexpr index_t frames = 8;

struct fit_case {
  body_model<double> model = make_procedural_body<double>();
  std::vector<std::string> names;
  std::vector<keypoint_binding> bindings;
  CameraSet cameras = synth::method_camera_rig();
  VecX<double> beta;
  MatXRowMajor<double> points;  ///< frames x 75, 1 cm noise
  Keypoints2D detections;       ///< 2 px noise

  fit_case() {
    for (const auto& k : skeleton_data::body_25b) names.emplace_back(k.name);
    bindings = bind_keypoints(model, std::span<const std::string>(names), std::span(body_25b_on_procedural));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    std::normal_distribution<double> n(0, 1);
    beta = procedural_beta({1.78, 0.0, 0.4});
    detections = Keypoints2D(cameras.names(), names, frames);
    points = MatXRowMajor<double>::Constant(frames, 75, std::nan(""));
    body_workspace<double> ws(model);
    RowsX3<double> v(model.vertices(), 3);
    for (index_t f = 0; f < frames; ++f) {
      body_parameters<double> p(model);
      p.beta = beta;
      for (const char* j : {"hip_r", "hip_l", "shoulder_r", "shoulder_l", "lumbar"})
        for (int c = 0; c < 3; ++c) p.theta[3 * model.joint_index(j) + c] = 0.4 * u(rng);
      for (const char* j : {"knee_r", "knee_l"}) p.theta[3 * model.joint_index(j) + 1] = 0.4 * std::abs(u(rng));
      p.theta.head<3>() = Vec3<double>(0.1 * u(rng), 0.1 * u(rng), M_PI * u(rng));
      p.translation = Vec3<double>(0.3 * u(rng), 0.3 * u(rng), 0.0);
      forward(model, p, ws, v);
      for (const auto& b : bindings) {
        const Vec3<double> X = b.is_joint ? Vec3<double>(ws.posed_joints.row(b.index).transpose())
                                          : Vec3<double>(v.row(b.index).transpose());
        for (int c = 0; c < 3; ++c) points(f, 3 * b.keypoint + c) = X[c] + 0.01 * n(rng);
        for (index_t c = 0; c < detections.cameras(); ++c) {
          const Vec2<double> q = cameras[static_cast<std::size_t>(c)].project(X);
          detections.at(c, f, b.keypoint) << q.x() + 2 * n(rng), q.y() + 2 * n(rng), 0.8;
        }
      }
    }
  }
};

const fit_case& data() {
  static const fit_case c;
  return c;
}

void fit_3d(benchmark::State& state, bool shape, int bias_draws) {
  const auto& d = data();
  fit_options o;
  o.fit_shape = shape;
  o.shape_bias_draws = bias_draws;
  if (!shape) o.initial_beta = d.beta;
  for (auto _ : state) {
    auto r = fit(d.model, d.bindings, d.points, nullptr, o);
    benchmark::DoNotOptimize(r.beta.data());
  }
  state.SetItemsProcessed(state.iterations() * frames);
}

void fit_2d(benchmark::State& state, bool shape) {
  const auto& d = data();
  fit_2d_options o;
  o.fit.fit_shape = shape;
  if (!shape) o.fit.initial_beta = d.beta;
  for (auto _ : state) {
    auto r = fit(d.model, d.bindings, d.cameras, d.detections, o);
    benchmark::DoNotOptimize(r.beta.data());
  }
  state.SetItemsProcessed(state.iterations() * frames);
}

}  // namespace

BENCHMARK_CAPTURE(fit_3d, procedural_8_frames_with_shape, true, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(fit_3d, procedural_8_frames_with_shape_bias_correction_4_draws, true, 4)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(fit_3d, procedural_8_frames_known_shape, false, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(fit_2d, procedural_4_cameras_8_frames_with_shape, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(fit_2d, procedural_4_cameras_8_frames_known_shape, false)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
