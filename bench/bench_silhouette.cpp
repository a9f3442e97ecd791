// Silhouette kernels, one thread: the exact signed distance transform of a 1080p person mask, the
// model-mask rendering of the procedural body, the visual-hull volume of the method's four views,
// and a whole silhouette fit of the girth (one frame, four views at 960 x 540).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/body/silhouette_fit.hpp"
#include "mbk/render/distance_transform.hpp"
#include "mbk/render/visual_hull.hpp"
#include "mbk/synth/camera_rig.hpp"

namespace {

using namespace mbk;

struct scene {
  CameraSet rig;
  body::body_model<double> model = body::make_procedural_body<double>();
  body::body_parameters<double> params{model};
  RowsX3<double> vertices;
  std::vector<gray_image> masks;

  explicit scene(int scale) {
    synth::camera_rig_options o;
    o.width = 1920 / scale;
    o.height_px = 1080 / scale;
    o.facing_focal_px /= scale;
    o.lateral_focal_px /= scale;
    rig = synth::method_camera_rig(o);
    params.beta = body::procedural_beta({1.75, 0.3, 0.2});
    params.theta[2] = M_PI / 2;
    body::body_workspace<double> ws(model);
    vertices.resize(model.vertices(), 3);
    body::forward(model, params, ws, vertices);
    for (std::size_t c = 0; c < rig.size(); ++c) masks.push_back(body::render_mask(rig[c], vertices, model.faces));
  }
};

const scene& full_hd() {
  static const scene s(1);
  return s;
}
const scene& half() {
  static const scene s(2);
  return s;
}

void signed_distance_1080p(benchmark::State& state) {
  const auto& mask = full_hd().masks[0];
  for (auto _ : state) {
    auto sdf = render::signed_distance(mask);
    benchmark::DoNotOptimize(sdf.pixels().data());
  }
  state.SetItemsProcessed(state.iterations() * mask.width() * mask.height());  // pixels
}

void render_body_mask_1080p(benchmark::State& state) {
  const auto& s = full_hd();
  for (auto _ : state) {
    auto m = body::render_mask(s.rig[0], s.vertices, s.model.faces);
    benchmark::DoNotOptimize(m.pixels().data());
  }
  state.SetItemsProcessed(state.iterations() * s.model.faces.rows());  // triangles
}

void visual_hull_four_views(benchmark::State& state) {
  const auto& s = full_hd();
  std::vector<render::silhouette_view<Camera>> views;
  for (std::size_t c = 0; c < s.rig.size(); ++c) views.push_back({&s.rig[c], &s.masks[c]});
  render::visual_hull_options o;
  o.box_min = Vec3<double>(-1.0, -0.6, -0.05);
  o.box_max = Vec3<double>(1.0, 0.6, 1.85);
  o.refinements = static_cast<int>(state.range(0));
  double volume = 0;
  for (auto _ : state) {
    volume = render::visual_hull_volume<Camera>(views, o).volume_m3;
    benchmark::DoNotOptimize(volume);
  }
  state.counters["volume_L"] = volume * 1000;
}

void silhouette_fit_girth(benchmark::State& state) {
  const auto& s = half();
  body::silhouette_frame<Camera> f;
  f.theta = s.params.theta;
  for (std::size_t c = 0; c < s.rig.size(); ++c) f.views.push_back({&s.rig[c], &s.masks[c]});
  const std::vector<body::silhouette_frame<Camera>> frames{f};
  body::silhouette_fit_options o;
  o.initial_beta = body::procedural_beta({1.75, 0.0, 0.2});
  o.shape_basis = MatX<double>(4, 1);
  o.shape_basis << 0, 1.75, 0, 1.75 * 0.2;
  for (auto _ : state) {
    const auto r = body::fit_silhouettes(s.model, std::span<const body::silhouette_frame<Camera>>(frames), o);
    benchmark::DoNotOptimize(r.beta.data());
  }
}

}  // namespace

BENCHMARK(signed_distance_1080p)->Unit(benchmark::kMillisecond);
BENCHMARK(render_body_mask_1080p)->Unit(benchmark::kMillisecond);
BENCHMARK(visual_hull_four_views)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(silhouette_fit_girth)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();
