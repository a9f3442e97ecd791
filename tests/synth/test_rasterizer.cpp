// Rasterizer: silhouettes and depths of shapes with closed-form images, occlusion order and the
// visibility test.
#include <catch2/catch.hpp>

#include <cmath>

#include "mbk/mesh/primitives.hpp"
#include "mbk/render/rasterizer.hpp"
#include "mbk/synth/camera_rig.hpp"

namespace {
// A distortion-free camera at (0, 0, -d) looking down +z (world = camera axes).
mbk::Camera axis_camera(double d, double f = 800, int w = 640, int h = 480) {
  mbk::camera_intrinsics<double> K{f, f, (w - 1) / 2.0, (h - 1) / 2.0, 0.0};
  return mbk::Camera("c", mbk::Vec2<double>(w, h), K, {}, mbk::Vec3<double>::Zero(), mbk::Vec3<double>(0, 0, d));
}

mbk::mesh::triangle_mesh<double> translated(mbk::mesh::triangle_mesh<double> m, const mbk::Vec3<double>& t) {
  for (auto& v : m.vertices) v += t;
  return m;
}
}  // namespace

TEST_CASE("a sphere's silhouette has the area of its projected disc and its depth is d - r at the centre",
          "[render][rasterizer]") {
  const double d = GENERATE(2.0, 3.5, 6.0);
  const double r = 0.3, f = 800;
  CAPTURE(d);
  const auto cam = axis_camera(d, f);
  const auto sphere = mbk::mesh::make_icosphere<double>(r, 5);
  mbk::render::depth_buffer buf(640, 480);
  mbk::render::rasterize(cam, sphere.vertices, sphere.faces, 1, buf);
  const auto mask = buf.mask(1);
  double area = 0;
  for (auto v : mask.pixels()) area += v == 255;
  // The sphere's outline is the cone tangent to it: a disc of radius f tan(asin(r / d)).
  const double radius_px = f * std::tan(std::asin(r / d));
  // The icosphere is inscribed in the true sphere: its outline is smaller by at most the
  // relative sagitta of its edges (about 0.2 % at 5 subdivisions) plus one pixel ring of
  // sampling error.
  CHECK(area == Approx(M_PI * radius_px * radius_px).epsilon(2.0 / radius_px + 0.005));
  CHECK(buf.depth(320, 240) == Approx(d - r).epsilon(1e-3));
  CHECK(std::isinf(buf.depth(0, 0)));
  CHECK(buf.label(0, 0) == 0);
}

TEST_CASE("the nearer surface wins whatever the drawing order, and hides points behind it", "[render][rasterizer]") {
  const auto cam = axis_camera(4.0);
  const auto near_box = translated(mbk::mesh::make_box<double>({0.4, 0.4, 0.4}), {0.1, 0, -1.0});
  const auto far_sphere = mbk::mesh::make_icosphere<double>(0.5, 3);
  for (int order = 0; order < 2; ++order) {
    CAPTURE(order);
    mbk::render::depth_buffer buf(640, 480);
    if (order == 0) {
      mbk::render::rasterize(cam, near_box.vertices, near_box.faces, 2, buf);
      mbk::render::rasterize(cam, far_sphere.vertices, far_sphere.faces, 1, buf);
    } else {
      mbk::render::rasterize(cam, far_sphere.vertices, far_sphere.faces, 1, buf);
      mbk::render::rasterize(cam, near_box.vertices, near_box.faces, 2, buf);
    }
    CHECK(buf.label(320 + 27, 240) == 2);  // box centre: x = 0.1 m at depth 3 -> 800 * 0.1 / 3 px
    CHECK(buf.depth(320 + 27, 240) == Approx(4.0 - 1.0 - 0.2).epsilon(1e-6));
    CHECK(buf.label(320 - 60, 240) == 1);  // left of the box: the sphere
    // The sphere's centre is behind the box; its front is visible beside the box.
    CHECK_FALSE(mbk::render::visible(cam, buf, {0.1, 0, 0}, 0.1));
    CHECK(mbk::render::visible(cam, buf, {-0.35, 0, 0}, 0.5));
    CHECK(mbk::render::visible(cam, buf, {0.1, 0, -1.5}, 0.0));  // in front of everything
    CHECK_FALSE(mbk::render::visible(cam, buf, {0, 0, -5}, 1.0));  // behind the camera
    CHECK_FALSE(mbk::render::visible(cam, buf, {10, 0, 0}, 1.0));  // outside the image
  }
}

TEST_CASE("rasterizing with lens distortion follows the distorted projection of the vertices", "[render][rasterizer]") {
  // Every vertex's pixel (through the distortion model) must land on a pixel of the mask.
  const auto cams = mbk::synth::method_camera_rig();
  const auto sphere = translated(mbk::mesh::make_icosphere<double>(0.25, 3), {0.2, 0.1, 1.2});
  for (const auto& cam : cams) {
    CAPTURE(cam.name());
    mbk::render::depth_buffer buf(1920, 1080);
    mbk::render::rasterize(cam, sphere.vertices, sphere.faces, 7, buf);
    int outside = 0;
    for (const auto& v : sphere.vertices) {
      const auto q = cam.project(v);
      // Sample just inside the outline, towards the centre's projection.
      const mbk::Vec2<double> c = cam.project(mbk::Vec3<double>(0.2, 0.1, 1.2));
      const mbk::Vec2<double> p = q + 1.5 * (c - q).normalized();
      outside += buf.label(mbk::index_t(std::lround(p.x())), mbk::index_t(std::lround(p.y()))) != 7;
    }
    CHECK(outside == 0);
  }
}

TEST_CASE("rasterizer rejects a zero label and an empty buffer", "[render][rasterizer]") {
  const auto cam = axis_camera(2.0);
  const auto box = mbk::mesh::make_box<double>({1, 1, 1});
  mbk::render::depth_buffer buf(10, 10);
  CHECK_THROWS_AS(mbk::render::rasterize(cam, box.vertices, box.faces, 0, buf), mbk::invalid_argument);
  CHECK_THROWS_AS(mbk::render::depth_buffer(0, 10), mbk::invalid_argument);
}
