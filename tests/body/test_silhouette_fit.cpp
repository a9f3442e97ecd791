// Silhouette fitting (body/silhouette_fit.hpp): the girth of a procedural body of known shape is
// recovered from the masks the project's rasterizer renders of it in the method's four-camera rig
// (noise-free and with a ragged outline), keypoints alone leave it at the prior, and the visual hull
// of the same masks bounds the fitted volume from above.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "mbk/body/fit.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/body/silhouette_fit.hpp"
#include "mbk/body/silhouette_outline.hpp"
#include "mbk/camera/rodrigues.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/render/visual_hull.hpp"
#include "mbk/synth/camera_rig.hpp"

namespace {

using mbk::gray_image;
using mbk::index_t;
using namespace mbk::body;

const body_model<double>& procedural() {
  static const auto m = make_procedural_body<double>({1});
  return m;
}

const mbk::CameraSet& rig() {
  static const mbk::CameraSet r = [] {
    mbk::synth::camera_rig_options o;  // the method's rig at half resolution (same field of view)
    o.width = 960;
    o.height_px = 540;
    o.facing_focal_px = 350;
    o.lateral_focal_px = 250;
    return mbk::synth::method_camera_rig(o);
  }();
  return r;
}

struct scene {
  body_parameters<double> params;
  mbk::RowsX3<double> vertices;
  std::vector<gray_image> masks;
  double volume = 0;
};

// The body of shape `shape` facing +y (the rig's convention) with a small random pose.
scene make_scene(const mbk::body::procedural_shape& shape, std::mt19937& rng) {
  const auto& m = procedural();
  scene s{body_parameters<double>(m), mbk::RowsX3<double>(m.vertices(), 3), {}, 0};
  s.params.beta = procedural_beta(shape);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  for (index_t i = 3; i < s.params.theta.size(); ++i) s.params.theta[i] = u(rng);
  s.params.theta[2] = M_PI / 2 + u(rng);
  s.params.translation = mbk::Vec3<double>(u(rng), u(rng), 0);
  body_workspace<double> ws(m);
  forward(m, s.params, ws, s.vertices);
  for (std::size_t c = 0; c < rig().size(); ++c) s.masks.push_back(render_mask(rig()[c], s.vertices, m.faces));
  s.volume = mbk::mesh::mass_properties(s.vertices.rowwise(), m.faces.rowwise(), mbk::mesh::assume_closed).volume;
  return s;
}

std::vector<silhouette_frame<mbk::Camera>> frames_of(const scene& s, const std::vector<gray_image>& masks) {
  silhouette_frame<mbk::Camera> f;
  f.theta = s.params.theta;
  f.translation = s.params.translation;
  for (std::size_t c = 0; c < rig().size(); ++c) f.views.push_back({&rig()[c], &masks[c]});
  return {f};
}

// d beta / d g at stature H and sex s: beta = (H - H_ref, H g, H s, H g s).
mbk::MatX<double> girth_direction(double H, double sex) {
  mbk::MatX<double> B(4, 1);
  B << 0, H, 0, H * sex;
  return B;
}

double volume_of(const mbk::VecX<double>& beta, const scene& s) {
  const auto& m = procedural();
  body_parameters<double> p = s.params;
  p.beta = beta;
  body_workspace<double> ws(m);
  mbk::RowsX3<double> v(m.vertices(), 3);
  forward(m, p, ws, v);
  return mbk::mesh::mass_properties(v.rowwise(), m.faces.rowwise(), mbk::mesh::assume_closed).volume;
}

// Each outline pixel (a mask pixel with a background 4-neighbour, or the reverse) flipped with
// probability p: a ragged outline like a segmentation network's.
gray_image ragged(const gray_image& m, double p, std::mt19937& rng) {
  gray_image out = m;
  std::bernoulli_distribution flip(p);
  for (index_t y = 1; y + 1 < m.height(); ++y)
    for (index_t x = 1; x + 1 < m.width(); ++x) {
      const bool in = m(x, y) != 0;
      const bool edge = (m(x - 1, y) != 0) != in || (m(x + 1, y) != 0) != in || (m(x, y - 1) != 0) != in ||
                        (m(x, y + 1) != 0) != in;
      if (edge && flip(rng)) out(x, y) = in ? 0 : 255;
    }
  return out;
}

}  // namespace

TEST_CASE("silhouettes recover the procedural body's girth from the neutral start (noise-free masks)",
          "[body][silhouette]") {
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ug(-0.25, 0.5), uh(1.55, 1.90), us(-1.0, 1.0);
  const procedural_shape truth{uh(rng), ug(rng), us(rng)};
  CAPTURE(truth.stature, truth.girth, truth.sex);
  const scene s = make_scene(truth, rng);
  silhouette_fit_options o;
  o.initial_beta = procedural_beta({truth.stature, 0.0, truth.sex});  // what keypoints give: no girth
  o.shape_basis = girth_direction(truth.stature, truth.sex);
  const auto frames = frames_of(s, s.masks);
  const auto r = fit_silhouettes(procedural(), std::span<const silhouette_frame<mbk::Camera>>(frames), o);
  const double girth = procedural_shape_of(r.beta).shape.girth;
  CAPTURE(girth, r.rms_outline_px, r.outline_points, r.selections, int(r.status));
  REQUIRE(r.ok());
  // The masks are the truth rendered, so the truth is a fixed point; the fit stops where a girth
  // change no longer moves any pixel of any mask (measured: |error| <= 3e-5).
  CHECK(girth == Approx(truth.girth).margin(1e-3));
  CHECK(volume_of(r.beta, s) == Approx(s.volume).epsilon(1e-3));
  for (double iou : r.iou) CHECK(iou > 0.995);
  CHECK(r.rms_outline_px < 0.1);
}

TEST_CASE("silhouettes recover the girth from ragged masks within a stated tolerance", "[body][silhouette]") {
  const auto seed = GENERATE(take(2, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const procedural_shape truth{1.76, 0.35, 0.4};
  const scene s = make_scene(truth, rng);
  std::vector<gray_image> noisy;
  for (const auto& m : s.masks) noisy.push_back(ragged(m, 0.4, rng));
  silhouette_fit_options o;
  o.initial_beta = procedural_beta({truth.stature, 0.0, truth.sex});
  o.shape_basis = girth_direction(truth.stature, truth.sex);
  const auto frames = frames_of(s, noisy);
  const auto r = fit_silhouettes(procedural(), std::span<const silhouette_frame<mbk::Camera>>(frames), o);
  const double girth = procedural_shape_of(r.beta).shape.girth;
  CAPTURE(girth, r.rms_outline_px);
  REQUIRE(r.status != silhouette_fit_status::no_outline);
  // Flips on both sides of the outline are unbiased: girth within 0.02 (2.7 % of the girth range
  // -0.25 .. 0.5; measured 0.004, 0.005 and 0.012 on three seeds), volume within 2 % (about 1 % per
  // 0.01 of girth).
  CHECK(girth == Approx(truth.girth).margin(0.02));
  CHECK(volume_of(r.beta, s) == Approx(s.volume).epsilon(0.02));
}

TEST_CASE("keypoints leave the girth at its prior, silhouettes then fix it, the visual hull bounds the volume",
          "[body][silhouette]") {
  std::mt19937 rng(7);
  const procedural_shape truth{1.68, 0.45, -0.5};
  const scene s = make_scene(truth, rng);
  const auto& m = procedural();
  // Keypoints: the posed joints themselves (every joint observed, exact).
  std::vector<keypoint_binding> bindings;
  for (index_t k = 0; k < m.joints(); ++k) bindings.push_back({k, true, k, 1.0});
  body_workspace<double> ws(m);
  forward_joints(m, s.params, ws);
  mbk::MatXRowMajor<double> y(1, 3 * m.joints());
  for (index_t k = 0; k < m.joints(); ++k) y.row(0).segment<3>(3 * k) = ws.posed_joints.row(k);
  const auto kp = fit(m, bindings, y);
  REQUIRE(kp.status != fit_status::no_data);
  const auto est = procedural_shape_of(kp.beta).shape;
  CAPTURE(est.stature, est.girth, est.sex);
  CHECK(est.stature == Approx(truth.stature).margin(0.005));
  CHECK(std::abs(est.girth) < 0.05);  // joints do not depend on the girth: held by the prior

  silhouette_fit_options o;
  o.initial_beta = procedural_beta({est.stature, 0.0, est.sex});
  o.shape_basis = girth_direction(est.stature, est.sex);
  silhouette_frame<mbk::Camera> f;
  f.theta = kp.thetas.row(0).transpose();
  f.translation = kp.translations.row(0).transpose();
  for (std::size_t c = 0; c < rig().size(); ++c) f.views.push_back({&rig()[c], &s.masks[c]});
  const std::vector<silhouette_frame<mbk::Camera>> frames{f};
  const auto r = fit_silhouettes(m, std::span<const silhouette_frame<mbk::Camera>>(frames), o);
  const double girth = procedural_shape_of(r.beta).shape.girth;
  CAPTURE(girth);
  REQUIRE(r.ok());
  // The pose and the sex parameter come from the keypoint fit (the joints barely depend on sex),
  // so the girth direction is not exactly the truth's: within 0.02 (measured 0.008).
  CHECK(girth == Approx(truth.girth).margin(0.02));

  // The visual hull of the four views holds the body (measured: 159.5 L around 123.8 L, +29 %:
  // the concavities between the legs and under the arms that four views cannot carve).
  std::vector<mbk::render::silhouette_view<mbk::Camera>> views(f.views.begin(), f.views.end());
  mbk::render::visual_hull_options ho;
  ho.box_min = mbk::Vec3<double>(-1.0, -0.6, -0.05);
  ho.box_max = mbk::Vec3<double>(1.0, 0.6, 1.8);
  ho.refinements = 2;
  const auto hull = mbk::render::visual_hull_volume<mbk::Camera>(views, ho);
  CAPTURE(hull.volume_m3, s.volume, hull.boundary_volume_m3);
  CHECK(hull.volume_m3 + hull.boundary_volume_m3 >= volume_of(r.beta, s) * 0.995);
}

TEST_CASE("silhouette fitting reports a body out of every view and rejects masks of the wrong size",
          "[body][silhouette]") {
  std::mt19937 rng(3);
  const scene s = make_scene({1.7, 0.0, 0.0}, rng);
  silhouette_frame<mbk::Camera> f;
  f.theta = s.params.theta;
  f.translation = mbk::Vec3<double>(0, 0, 50.0);  // far above every camera's view
  for (std::size_t c = 0; c < rig().size(); ++c) f.views.push_back({&rig()[c], &s.masks[c]});
  std::vector<silhouette_frame<mbk::Camera>> frames{f};
  silhouette_fit_options o;
  o.shape_basis = girth_direction(1.7, 0.0);
  const auto r = fit_silhouettes(procedural(), std::span<const silhouette_frame<mbk::Camera>>(frames), o);
  CHECK(r.status == silhouette_fit_status::no_outline);
  const gray_image small(10, 10);
  frames[0].views[0].mask = &small;
  CHECK_THROWS_AS(fit_silhouettes(procedural(), std::span<const silhouette_frame<mbk::Camera>>(frames), o),
                  mbk::invalid_argument);
}

namespace {

// The scene's pose with the pelvis (the root joint) turned by `deg` about the world's x axis (the
// body's lateral axis: it faces +y) and the root's children turned back, so that only what the
// pelvis carries moves: the direction the pipeline's pelvis stage measures.
body_parameters<double> pelvis_tilted(const scene& s, double deg) {
  const auto& m = procedural();
  body_parameters<double> p = s.params;
  const mbk::Mat3<double> G0 = mbk::rodrigues_to_matrix(mbk::Vec3<double>(p.theta.segment<3>(0)));
  const mbk::Mat3<double> G1 = Eigen::AngleAxisd(deg * M_PI / 180, mbk::Vec3<double>::UnitX()).toRotationMatrix() * G0;
  p.theta.segment<3>(0) = mbk::matrix_to_rodrigues(G1);
  for (index_t k = 1; k < m.joints(); ++k)
    if (m.parents[static_cast<std::size_t>(k)] == 0) {
      const mbk::Mat3<double> R = mbk::rodrigues_to_matrix(mbk::Vec3<double>(p.theta.segment<3>(3 * k)));
      p.theta.segment<3>(3 * k) = mbk::matrix_to_rodrigues(mbk::Mat3<double>(G1.transpose() * G0 * R));
    }
  return p;
}

}  // namespace

TEST_CASE("outline distances vanish on a mesh's own masks, and their minimum over a pelvis tilt is the masks' tilt",
          "[body][silhouette][outline]") {
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const double truth = std::uniform_real_distribution<double>(-6, 6)(rng);
  CAPTURE(truth);
  const auto s = make_scene({1.75, 0.0, 0.0}, rng);
  const auto& m = procedural();
  body_workspace<double> ws(m);
  mbk::RowsX3<double> v(m.vertices(), 3);
  const auto pose = [&](double deg) { forward(m, pelvis_tilted(s, deg), ws, v); };
  pose(truth);
  std::vector<gray_image> masks;
  std::vector<mbk::render::float_image> sdf;
  for (std::size_t c = 0; c < rig().size(); ++c) {
    masks.push_back(render_mask(rig()[c], v, m.faces));
    sdf.push_back(mbk::render::signed_distance(masks.back()));
  }
  std::vector<outline_view<mbk::Camera>> views;
  for (std::size_t c = 0; c < rig().size(); ++c) views.push_back({&rig()[c], &sdf[c]});
  const std::span<const outline_view<mbk::Camera>> view_span(views);
  const auto edges = mesh_edges(m.faces);
  view_projection proj;
  std::vector<std::uint8_t> mark;
  std::vector<outline_point> points;
  const auto select_at = [&](double deg) {
    points.clear();
    pose(deg);
    for (std::size_t c = 0; c < rig().size(); ++c)
      select_outline(rig()[c], v, m.faces, edges, 1.5, 0, static_cast<index_t>(c), proj, mark, points);
  };
  // At the masks' own pose every distance is the rendered mask's own: zero.
  select_at(truth);
  REQUIRE(points.size() > 200);
  std::vector<double> e;
  outline_distances(points, v, view_span, e);
  double worst = 0;
  for (const double x : e) worst = std::max(worst, std::abs(x));
  CHECK(worst < 1e-4);
  // From the untilted pose, as the pipeline searches: outline selected there, a 1 deg grid,
  // re-selected at its best, a 0.25 deg grid around it. With and without the per-view centring.
  for (const bool centre : {false, true}) {
    CAPTURE(centre);
    outline_cost_workspace cw;
    const auto best_on = [&](double lo, double hi, double step) {
      double best = lo, best_cost = INFINITY;
      for (double d = lo; d <= hi + 1e-9; d += step) {
        pose(d);
        const double c = mean_outline_cost(points, v, view_span, robust_loss::huber, 4.0, centre, cw);
        if (c < best_cost) best_cost = c, best = d;
      }
      return best;
    };
    select_at(0.0);
    const double coarse = best_on(-9, 9, 1.0);
    select_at(coarse);
    const double fine = best_on(coarse - 1.5, coarse + 1.5, 0.25);
    CHECK(std::abs(fine - truth) <= 0.5);
  }
  outline_cost_workspace empty_ws;
  CHECK(std::isnan(mean_outline_cost({}, v, view_span, robust_loss::huber, 4.0, true, empty_ws)));
}
