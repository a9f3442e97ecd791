// Distance transforms of masks (exact against brute force, the signed field's zero level) and the
// visual hull's volume (Steinmetz solid of three near-orthographic views of a sphere, monotone in
// the cameras, containing the body it was carved from).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "mbk/body/procedural_body.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/silhouette_fit.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/primitives.hpp"
#include "mbk/render/distance_transform.hpp"
#include "mbk/render/mask_crop.hpp"
#include "mbk/render/rasterizer.hpp"
#include "mbk/render/visual_hull.hpp"
#include "mbk/synth/camera_rig.hpp"

namespace {

using mbk::gray_image;
using mbk::index_t;

gray_image random_blobs(std::mt19937& rng, index_t w, index_t h, int blobs) {
  gray_image m(w, h);
  std::uniform_real_distribution<double> ux(0, double(w)), uy(0, double(h)), ur(0.5, 6.0);
  for (int b = 0; b < blobs; ++b) {
    const double cx = ux(rng), cy = uy(rng), r = ur(rng);
    for (index_t y = 0; y < h; ++y)
      for (index_t x = 0; x < w; ++x)
        if ((double(x) - cx) * (double(x) - cx) + (double(y) - cy) * (double(y) - cy) <= r * r) m(x, y) = 255;
  }
  return m;
}

// A camera at `centre` looking at the origin (up = +z unless looking along z).
mbk::Camera looking_at_origin(const std::string& name, const mbk::Vec3<double>& centre, double f, int size) {
  mbk::Vec3<double> fwd = -centre.normalized();
  mbk::Vec3<double> up = std::abs(fwd.z()) > 0.9 ? mbk::Vec3<double>::UnitY() : mbk::Vec3<double>::UnitZ();
  const mbk::Vec3<double> right = fwd.cross(up).normalized();
  const mbk::Vec3<double> down = fwd.cross(right);
  mbk::Mat3<double> R;
  R.row(0) = right.transpose();
  R.row(1) = down.transpose();
  R.row(2) = fwd.transpose();
  mbk::camera_intrinsics<double> K{f, f, (size - 1) / 2.0, (size - 1) / 2.0, 0.0};
  return mbk::Camera(name, mbk::Vec2<double>(size, size), K, {}, mbk::matrix_to_rodrigues<double>(R), -(R * centre));
}

// The method's four cameras at half the image size (960 x 540): the body spans fewer pixels, so
// the tests render and carve quickly.
auto half_size_method_rig() {
  mbk::synth::camera_rig_options ro;
  ro.width = 960;
  ro.height_px = 540;
  ro.facing_focal_px = 350;
  ro.lateral_focal_px = 250;
  return mbk::synth::method_camera_rig(ro);
}

template <class V, class F>
gray_image render(const mbk::Camera& cam, const V& vertices, const F& faces) {
  mbk::render::depth_buffer buf(index_t(cam.image_size().x()), index_t(cam.image_size().y()));
  mbk::render::rasterize(cam, vertices, faces, 1, buf);
  return buf.mask(1);
}

}  // namespace

TEST_CASE("the squared distance transform equals the brute-force minimum over feature pixels", "[render][distance]") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const index_t w = 23 + index_t(rng() % 20), h = 17 + index_t(rng() % 20);
  const gray_image m = random_blobs(rng, w, h, 1 + int(rng() % 4));
  for (const bool feature : {true, false}) {
    const auto d2 = mbk::render::squared_distance_transform(m, feature);
    for (index_t y = 0; y < h; ++y)
      for (index_t x = 0; x < w; ++x) {
        double best = std::numeric_limits<double>::infinity();
        for (index_t yy = 0; yy < h; ++yy)
          for (index_t xx = 0; xx < w; ++xx)
            if ((m(xx, yy) != 0) == feature) best = std::min(best, double((x - xx) * (x - xx) + (y - yy) * (y - yy)));
        REQUIRE(d2[std::size_t(y * w + x)] == best);  // integers: exact
      }
  }
}

TEST_CASE("an empty mask is infinitely far, a full one has no background", "[render][distance]") {
  const gray_image empty(8, 5), full(8, 5, 255);
  const auto d_empty = mbk::render::distance_to_mask(empty), s_empty = mbk::render::signed_distance(empty);
  const auto s_full = mbk::render::signed_distance(full), d_full = mbk::render::distance_to_mask(full);
  for (float v : d_empty.pixels()) CHECK(std::isinf(v));
  for (float v : s_empty.pixels()) CHECK((std::isinf(v) && v > 0));
  for (float v : s_full.pixels()) CHECK((std::isinf(v) && v < 0));
  for (float v : d_full.pixels()) CHECK(v == 0.0f);
}

TEST_CASE("the signed distance is zero half a pixel outside the mask's last pixels and grows at unit rate",
          "[render][distance]") {
  // Mask: columns 0..10. The outline is the line x = 10.5.
  gray_image m(40, 12);
  for (index_t y = 0; y < 12; ++y)
    for (index_t x = 0; x <= 10; ++x) m(x, y) = 255;
  const auto sdf = mbk::render::signed_distance(m);
  mbk::Vec2<double> g;
  CHECK(sdf.sample(10.5, 5.0, &g) == Approx(0.0).margin(1e-12));
  CHECK(g.x() == Approx(1.0));
  CHECK(g.y() == Approx(0.0).margin(1e-12));
  CHECK(sdf.sample(20.5, 3.25) == Approx(10.0));
  CHECK(sdf.sample(4.5, 3.25) == Approx(-6.0));
}

TEST_CASE("bilinear sampling: its gradient is the derivative of the sample inside a cell", "[render][distance]") {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto sdf = mbk::render::signed_distance(random_blobs(rng, 30, 30, 3));
  std::uniform_real_distribution<double> u(1.0, 28.0), frac(0.1, 0.9);
  for (int i = 0; i < 20; ++i) {
    const double x = std::floor(u(rng)) + frac(rng), y = std::floor(u(rng)) + frac(rng);
    if (!std::isfinite(sdf.sample(x, y))) continue;
    mbk::Vec2<double> g;
    (void)sdf.sample(x, y, &g);
    const double h = 1e-6;
    CHECK(g.x() == Approx((sdf.sample(x + h, y) - sdf.sample(x - h, y)) / (2 * h)).margin(1e-6));
    CHECK(g.y() == Approx((sdf.sample(x, y + h) - sdf.sample(x, y - h)) / (2 * h)).margin(1e-6));
  }
}

TEST_CASE("visual hull of a sphere from three distant orthogonal views: the Steinmetz tricylinder",
          "[render][visual_hull]") {
  // Cameras 100 m away along x, y and z with a long lens are orthographic to O((r/d)^2) ~ 3e-5:
  // the hull is the intersection of three orthogonal cylinders of the sphere's radius, volume
  // 8 (2 - sqrt 2) r^3 (Steinmetz).
  const double r = 0.5, d = 100.0, f = 36000.0;  // sphere radius 180 px
  const auto sphere = mbk::mesh::make_icosphere<double>(r, 6);
  const std::vector<mbk::Camera> cams{looking_at_origin("x", {d, 0, 0}, f, 400), looking_at_origin("y", {0, d, 0}, f, 400),
                                      looking_at_origin("z", {0, 0.001, d}, f, 400)};
  std::vector<gray_image> masks;
  for (const auto& c : cams) masks.push_back(render(c, sphere.vertices, sphere.faces));
  std::vector<mbk::render::silhouette_view<mbk::Camera>> views;
  for (std::size_t i = 0; i < cams.size(); ++i) views.push_back({&cams[i], &masks[i]});
  mbk::render::visual_hull_options o;
  o.box_min = mbk::Vec3<double>::Constant(-0.6);
  o.box_max = mbk::Vec3<double>::Constant(0.6);
  o.cell = 0.04;
  o.refinements = 3;
  const auto hull = mbk::render::visual_hull_volume<mbk::Camera>(views, o);
  const double steinmetz = 8 * (2 - std::sqrt(2.0)) * r * r * r;
  CAPTURE(hull.volume_m3, steinmetz, hull.boundary_volume_m3);
  // Error budget: the icosphere's outline is inscribed in the circle (0.05 % radius at 6
  // subdivisions, 0.15 % volume); the mask's outline is quantised to the pixel (the covered area of
  // a 180 px disc is within ~ 1/180 of pi r^2); boundary cells of 5 mm count their corner fraction.
  CHECK(hull.volume_m3 == Approx(steinmetz).epsilon(0.01));
  CHECK(hull.boundary_volume_m3 < 0.1 * steinmetz);
}

TEST_CASE("the visual hull never grows when a camera is added, and contains the body it was carved from",
          "[render][visual_hull]") {
  const auto rig = half_size_method_rig();
  const auto m = mbk::body::make_procedural_body<double>({1});
  mbk::body::body_parameters<double> p(m);
  p.beta = mbk::body::procedural_beta({1.72, 0.2, 0.3});
  p.theta[2] = M_PI / 2;  // face +y, as the rig expects
  mbk::body::body_workspace<double> ws(m);
  mbk::RowsX3<double> v(m.vertices(), 3);
  mbk::body::forward(m, p, ws, v);
  const double body_volume = mbk::mesh::mass_properties(v.rowwise(), m.faces.rowwise(), mbk::mesh::assume_closed).volume;
  std::vector<gray_image> masks;
  for (std::size_t c = 0; c < rig.size(); ++c) masks.push_back(render(rig[c], v.rowwise(), m.faces.rowwise()));
  mbk::render::visual_hull_options o;
  o.box_min = mbk::Vec3<double>(-1.0, -0.5, -0.05);
  o.box_max = mbk::Vec3<double>(1.0, 0.5, 1.85);
  o.cell = 0.02;
  o.refinements = 2;
  double previous = std::numeric_limits<double>::infinity();
  for (std::size_t n = 1; n <= rig.size(); ++n) {
    std::vector<mbk::render::silhouette_view<mbk::Camera>> views;
    for (std::size_t c = 0; c < n; ++c) views.push_back({&rig[c], &masks[c]});
    const auto hull = mbk::render::visual_hull_volume<mbk::Camera>(views, o);
    CAPTURE(n, hull.volume_m3, body_volume, hull.boundary_volume_m3);
    CHECK(hull.volume_m3 <= previous);  // an intersection with one more set
    // Every point of the body projects into every mask: the hull holds the body up to the
    // corner-fraction count of the boundary cells.
    CHECK(hull.volume_m3 + hull.boundary_volume_m3 >= body_volume);
    previous = hull.volume_m3;
  }
}

TEST_CASE("the signed distance sampled from a window equals the whole transform's near the outline", "[render][distance]") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const gray_image m = random_blobs(rng, 40, 30, 6);
  const auto sdf = mbk::render::signed_distance(m);
  std::uniform_real_distribution<double> ux(-1.0, 40.0), uy(-1.0, 30.0);
  int near = 0;
  for (int i = 0; i < 400; ++i) {
    const double x = ux(rng), y = uy(rng);
    const double full = sdf.sample(x, y), local = mbk::render::sample_signed_distance_near(m, x, y, 4);
    CAPTURE(x, y, full, local);
    if (std::isfinite(local)) {
      CHECK(local == Approx(full).margin(1e-6));  // exact whenever it answers
      near += std::abs(full) < 1.5;
    } else {
      CHECK(std::abs(full) > 2.0);  // it only declines far from the outline (4 px less a diagonal step)
    }
  }
  CHECK(near > 0);
}

TEST_CASE("a view cropped to its mask projects as the full view shifted, with the same pixels", "[render][crop]") {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  mbk::synth::camera_rig_options ro;  // distorted cameras
  const auto rig = mbk::synth::method_camera_rig(ro);
  const auto& cam = rig[std::size_t(seed % 4)];
  const gray_image m = random_blobs(rng, index_t(cam.image_size().x()), index_t(cam.image_size().y()), 3);
  const index_t margin = index_t(seed % 30);
  const auto crop = mbk::render::crop_to_mask(cam, m, margin);
  REQUIRE(crop.has_value());
  index_t inside_full = 0, inside_crop = 0;
  for (auto p : m.pixels()) inside_full += p != 0;
  for (auto p : crop->mask.pixels()) inside_crop += p != 0;
  CHECK(inside_crop == inside_full);  // the crop holds every mask pixel
  for (index_t y = 0; y < crop->mask.height(); ++y)
    for (index_t x = 0; x < crop->mask.width(); x += 7) REQUIRE(crop->mask(x, y) == m(x + crop->x0, y + crop->y0));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const mbk::Vec3<double> X(u(rng), u(rng), 1.0 + u(rng));
    const mbk::Vec2<double> full = cam.project(X), shifted = crop->camera.project(X);
    CHECK((shifted + mbk::Vec2<double>(double(crop->x0), double(crop->y0)) - full).norm() < 1e-9);
  }
  CHECK_FALSE(mbk::render::crop_to_mask(cam, gray_image(8, 8), 2).has_value());  // empty mask
}

TEST_CASE("render_mask (front faces, no depth test) equals the z-buffer silhouette of a closed body", "[render][mask]") {
  const auto seed = GENERATE(take(6, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto rig = half_size_method_rig();
  const auto m = mbk::body::make_procedural_body<double>({1});
  mbk::body::body_parameters<double> p(m);
  p.beta = mbk::body::procedural_beta({1.75 + 0.2 * u(rng), 0.2 * u(rng), u(rng)});
  p.theta[2] = M_PI / 2 + u(rng);
  for (const char* j : {"shoulder_l", "elbow_r", "hip_l", "knee_r"})
    for (int c = 0; c < 3; ++c) p.theta[3 * m.joint_index(j) + c] = 0.5 * u(rng);
  mbk::body::body_workspace<double> ws(m);
  mbk::RowsX3<double> v(m.vertices(), 3);
  mbk::body::forward(m, p, ws, v);
  for (const auto& cam : rig) {
    const gray_image z = render(cam, v.rowwise(), m.faces.rowwise()), front = mbk::body::render_mask(cam, v, m.faces);
    index_t differ = 0, area = 0;
    for (std::size_t i = 0; i < z.pixels().size(); ++i) {
      differ += (z.pixels()[i] != 0) != (front.pixels()[i] != 0);
      area += z.pixels()[i] != 0;
    }
    CAPTURE(cam.name(), differ, area);
    // Pixel centres exactly on an edge shared by a front and a back face may go either way.
    CHECK(differ <= area / 2000 + 2);
  }
}
