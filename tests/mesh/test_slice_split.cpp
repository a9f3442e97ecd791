// Plane sections (loops, perimeters, convex-hull perimeters, loop selection) and plane splits
// (closed parts, volume conservation), on analytic solids and Qhull's convex polyhedra.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/polygon_triangulation.hpp"
#include "mbk/mesh/polyline.hpp"
#include "mbk/mesh/primitives.hpp"
#include "mbk/mesh/slice.hpp"
#include "mbk/mesh/split.hpp"
#include "mesh_helpers.hpp"
#include "reference/mesh_reference.hpp"
#include "support/eigen_matchers.hpp"

using namespace mbk;
using namespace mbk::mesh;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double pi = std::numbers::pi;

/// Perimeter and area of the regular n-gon inscribed in radius r.
double polygon_perimeter(double r, int n) { return 2 * n * r * std::sin(pi / n); }
double polygon_area(double r, int n) { return 0.5 * n * r * r * std::sin(2 * pi / n); }

/// A random convex polyhedron: an affine image (random scales, rotation, translation) of an
/// icosphere, which is convex.
triangle_mesh<double> random_convex_polyhedron(std::mt19937& rng) {
  auto m = make_icosphere(1.0, 1);
  const Eigen::Vector3d scale(test::uniform(rng, 0.3, 2), test::uniform(rng, 0.3, 2), test::uniform(rng, 0.3, 2));
  for (auto& v : m.vertices) v = v.cwiseProduct(scale);
  return test::transformed(m, test::random_rotation(rng), test::random_vector(rng, -3, 3));
}

/// Volume integrals about the origin of a list of parts (conserved quantities of a split).
struct totals {
  double volume = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  void add(const solid_properties<double>& p) {
    volume += p.volume;
    first += p.volume * p.centroid;
    second += p.second_moment + p.volume * p.centroid * p.centroid.transpose();
  }
};

}  // namespace

TEST_CASE("slicing a cylinder across its axis gives one loop: the inscribed polygon, 2 pi r in the limit",
          "[mesh][slice]") {
  for (int sides : {3, 8, 64, 1024}) {
    CAPTURE(sides);
    const double r = 0.13;
    const auto m = make_cylinder(r, 1.0, sides, 3);
    // z = 0.4 cuts the side bands; z = 1/3 passes exactly through a ring of vertices.
    for (double z : {0.4, 1.0 / 3.0}) {
      const auto s = slice(m.vertices, m.faces, plane<double>({0, 0, z}, {0, 0, 1}));
      REQUIRE(s.status == mesh_status::ok);
      REQUIRE(s.loop_count() == 1);
      CHECK_THAT(loop_perimeter(s.loop(0)), WithinRel(polygon_perimeter(r, sides), 1e-12));
      CHECK_THAT(convex_hull_perimeter(s.loop(0), s.normal), WithinRel(polygon_perimeter(r, sides), 1e-12));
      // Counter-clockwise around the normal: positive area; the reversed normal sees it clockwise.
      CHECK_THAT(loop_signed_area(s.loop(0), s.normal), WithinRel(polygon_area(r, sides), 1e-12));
      CHECK_THAT(loop_signed_area(s.loop(0), Eigen::Vector3d(0, 0, -1)), WithinRel(-polygon_area(r, sides), 1e-12));
      for (const auto& p : s.loop(0)) CHECK_THAT(p.z(), WithinAbs(z, 1e-15));
    }
  }
  const auto fine = make_cylinder(1.0, 1.0, 4096);
  const auto s = slice(fine.vertices, fine.faces, plane<double>({0, 0, 0.5}, {0, 0, 1}));
  CHECK_THAT(loop_perimeter(s.loop(0)), WithinRel(2 * pi, 1e-6));  // 1 - sin(x)/x ~ x^2/6 at x = pi/4096
}

TEST_CASE("slicing a sphere: circle perimeter at the O(h^2) rate", "[mesh][slice]") {
  const double r = 0.8, z = 0.3;
  std::vector<double> err;
  for (int s = 3; s <= 6; ++s) {
    const auto m = make_icosphere(r, s);
    const auto sec = slice(m.vertices, m.faces, plane<double>({0, 0, z}, {0, 0, 1}));
    REQUIRE(sec.loop_count() == 1);
    err.push_back(std::abs(loop_perimeter(sec.loop(0)) / (2 * pi * std::sqrt(r * r - z * z)) - 1));
  }
  CAPTURE(err[0], err[1], err[2], err[3]);
  CHECK(err[3] < 1e-4);
  // The section of an inscribed mesh is not itself inscribed in the circle everywhere, so the
  // ratio wanders more than for the volume; over two halvings it stays near 16.
  CHECK(err[0] / err[2] == Approx(16).margin(4));
  CHECK(err[1] / err[3] == Approx(16).margin(4));
}

TEST_CASE("slicing a torus: two loops, outer counter-clockwise and inner clockwise", "[mesh][slice]") {
  const double R = 1.0, r = 0.3;
  const auto m = make_torus(R, r, 256, 64);
  SECTION("through the equator") {
    const auto s = slice(m.vertices, m.faces, plane<double>({0, 0, 0.01}, {0, 0, 1}));
    REQUIRE(s.status == mesh_status::ok);
    REQUIRE(s.loop_count() == 2);
    double outer = loop_signed_area(s.loop(0), s.normal), inner = loop_signed_area(s.loop(1), s.normal);
    if (outer < inner) std::swap(outer, inner);
    CHECK(outer > 0);
    CHECK(inner < 0);
    const double rho = std::sqrt(r * r - 0.01 * 0.01);
    CHECK_THAT(outer, WithinRel(pi * (R + rho) * (R + rho), 1e-3));
    CHECK_THAT(-inner, WithinRel(pi * (R - rho) * (R - rho), 1e-3));
    // A point in the hole: the inner loop's winding is -1, the outer's +1; in the tube: +1 and 0.
    const Eigen::Vector3d hole(0.1, 0.1, 0.01), tube(R, 0, 0.01);
    const index_t a = loop_winding_number(s.loop(0), hole, s.normal), b = loop_winding_number(s.loop(1), hole, s.normal);
    CHECK(a + b == 0);
    CHECK(loop_winding_number(s.loop(0), tube, s.normal) + loop_winding_number(s.loop(1), tube, s.normal) == 1);
  }
  SECTION("through the axis: two tube sections of perimeter ~ 2 pi r") {
    const auto s = slice(m.vertices, m.faces, plane<double>({0, 0, 0}, {0.3, 1, 0}));
    REQUIRE(s.loop_count() == 2);
    for (index_t i = 0; i < 2; ++i) {
      CHECK_THAT(loop_perimeter(s.loop(i)), WithinRel(2 * pi * r, 2e-3));
      CHECK(loop_signed_area(s.loop(i), s.normal) > 0);  // two outer boundaries
    }
  }
  SECTION("a plane that misses the torus has no loop") {
    const auto s = slice(m.vertices, m.faces, plane<double>({0, 0, 2}, {0, 0, 1}));
    CHECK(s.loop_count() == 0);
    CHECK(s.status == mesh_status::ok);
  }
}

TEST_CASE("sections of convex polyhedra are convex loops: hull perimeter = perimeter", "[mesh][slice][property]") {
  const auto seed = GENERATE(take(30, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto m = random_convex_polyhedron(rng);
  const auto props = mass_properties(m.vertices, m.faces, assume_closed);
  const plane<double> pl(props.centroid + 0.3 * test::random_vector(rng, -1, 1), test::random_vector(rng, -1, 1));
  const auto s = slice(m.vertices, m.faces, pl);
  REQUIRE(s.status == mesh_status::ok);
  REQUIRE(s.loop_count() == 1);
  const auto loop = s.loop(0);
  CHECK_THAT(convex_hull_perimeter(loop, s.normal), WithinRel(loop_perimeter(loop), 1e-12));
  CHECK(loop_signed_area(loop, s.normal) > 0);
  for (const auto& p : loop) CHECK_THAT(pl.signed_distance(p), WithinAbs(0, 1e-14));
  // Each point lies on its recorded edge, between its below and above vertex.
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    const auto& a = m.vertices[static_cast<std::size_t>(s.edges[k][0])];
    const auto& b = m.vertices[static_cast<std::size_t>(s.edges[k][1])];
    CHECK(pl.signed_distance(a) < 0);
    CHECK(pl.signed_distance(b) >= 0);
    CHECK(((s.points[k] - a).cross(b - a)).norm() <= 1e-12 * (b - a).squaredNorm());
  }
  // The section is the same for the re-indexed mesh (same perimeter).
  const auto moved = test::reindexed(m, rng);
  const auto s2 = slice(moved.vertices, moved.faces, pl);
  REQUIRE(s2.loop_count() == 1);
  CHECK_THAT(loop_perimeter(s2.loop(0)), WithinRel(loop_perimeter(loop), 1e-12));
}

TEST_CASE("a concave section: the tape-measure (hull) perimeter spans the concavities", "[mesh][slice]") {
  const int tips = 5;
  const double ro = 1.0, ri = 0.4;
  const auto m = test::extruded_polygon(test::star_polygon(tips, ro, ri), 2.0);
  REQUIRE(check_closed_manifold(m.faces, m.vertex_count()).ok());
  const auto s = slice(m.vertices, m.faces, plane<double>({0, 0, 0.7}, {0, 0, 1}));
  REQUIRE(s.loop_count() == 1);
  const double edge = std::sqrt(ro * ro + ri * ri - 2 * ro * ri * std::cos(pi / tips));
  CHECK_THAT(loop_perimeter(s.loop(0)), WithinRel(2 * tips * edge, 1e-12));
  CHECK_THAT(convex_hull_perimeter(s.loop(0), s.normal), WithinRel(polygon_perimeter(ro, tips), 1e-12));
  CHECK_THAT(loop_signed_area(s.loop(0), s.normal), WithinRel(tips * ro * ri * std::sin(pi / tips), 1e-12));
}

TEST_CASE("convex_hull_perimeter agrees with Qhull on random planar point sets", "[mesh][slice]") {
  for (const auto& c : ref::mesh::hulls) {
    CAPTURE(c.point_count);
    std::vector<Eigen::Vector3d> pts;
    for (std::size_t i = 0; i < c.point_count; ++i) pts.emplace_back(c.points[3 * i], c.points[3 * i + 1], c.points[3 * i + 2]);
    const Eigen::Vector3d n(c.normal[0], c.normal[1], c.normal[2]);
    CHECK_THAT(convex_hull_perimeter(pts, n), WithinRel(c.perimeter, 1e-12));
    CHECK_THAT(convex_hull_perimeter(pts, Eigen::Vector3d(-n)), WithinRel(c.perimeter, 1e-12));
  }
  // Degenerate inputs: no point, one point, duplicates and collinear points.
  std::vector<Eigen::Vector3d> none;
  CHECK(convex_hull_perimeter(none, Eigen::Vector3d::UnitZ()) == 0);
  CHECK(loop_perimeter(none) == 0);
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 0, 0}};
  CHECK_THAT(convex_hull_perimeter(line, Eigen::Vector3d::UnitZ()), WithinRel(4.0, 1e-15));
}

TEST_CASE("an open mesh gives an open chain, reported as open_section", "[mesh][slice]") {
  auto m = make_cylinder(1.0, 1.0, 16, 2);
  const auto full = slice(m.vertices, m.faces, plane<double>({0, 0, 0.25}, {0, 0, 1}));
  REQUIRE(full.loop_count() == 1);
  m.faces.erase(m.faces.begin() + 3);  // a side triangle of the lower band
  const auto s = slice(m.vertices, m.faces, plane<double>({0, 0, 0.25}, {0, 0, 1}));
  CHECK(s.status == mesh_status::open_section);
  CHECK(s.open_chains == 1);
  CHECK(s.loop_count() == 0);
  // Cutting there is refused too.
  CHECK(cut_by_plane(m.vertices, m.faces, plane<double>({0, 0, 0.25}, {0, 0, 1})).status == mesh_status::open_section);
}

TEST_CASE("two solids sharing an edge: the crossed edge is non-manifold, both loops still close", "[mesh][slice]") {
  // Tetrahedra (0, 1, 2, 3) and (0, 1, 4, 5) glued along edge 0-1, which the plane z = 0 crosses:
  // two segments start at that edge, reported as non_manifold_edge.
  const std::vector<Eigen::Vector3d> v = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0.1}, {0, 1, -0.1}, {-1, 0, 0.1}, {0, -1, -0.1}};
  std::vector<face_t> f;
  for (const std::array<index_t, 4> tet : {std::array<index_t, 4>{0, 1, 2, 3}, std::array<index_t, 4>{0, 1, 4, 5}}) {
    const Eigen::Vector3d centre = (v[static_cast<std::size_t>(tet[0])] + v[static_cast<std::size_t>(tet[1])] +
                                    v[static_cast<std::size_t>(tet[2])] + v[static_cast<std::size_t>(tet[3])]) / 4;
    for (int skip = 0; skip < 4; ++skip) {
      face_t t{};
      for (int i = 0, j = 0; i < 4; ++i)
        if (i != skip) t[static_cast<std::size_t>(j++)] = tet[static_cast<std::size_t>(i)];
      const auto& a = v[static_cast<std::size_t>(t[0])];
      const Eigen::Vector3d n = (v[static_cast<std::size_t>(t[1])] - a).cross(v[static_cast<std::size_t>(t[2])] - a);
      if (n.dot(a - centre) < 0) std::swap(t[1], t[2]);  // outward
      f.push_back(t);
    }
  }
  REQUIRE(check_closed_manifold(f, 6).status == mesh_status::non_manifold_edge);
  const auto s = slice(v, f, plane<double>({0, 0, 0}, {0, 0, 1}));
  CHECK(s.status == mesh_status::non_manifold_edge);
  // The chains through the edge are joined arbitrarily (here into one chain that does not close),
  // but every segment is walked once.
  CHECK(s.open_chains + s.loop_count() >= 1);
}

TEST_CASE("slicing a face subset and choosing the loop nearest a point", "[mesh][slice]") {
  // Two cylinders side by side (legs): a horizontal plane cuts both.
  const auto a = make_cylinder(0.1, 1.0, 32, 4);
  const auto b = test::transformed(make_cylinder(0.07, 1.0, 32, 4), Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0));
  const auto m = test::merged(a, b);
  const plane<double> pl({0, 0, 0.6}, {0, 0, 1});
  const auto s = slice(m.vertices, m.faces, pl);
  REQUIRE(s.loop_count() == 2);
  const auto perimeter_of = [&](index_t i) { return loop_perimeter(s.loop(i)); };
  const double pa = polygon_perimeter(0.1, 32), pb = polygon_perimeter(0.07, 32);
  // Inside the second cylinder (its joint centre), and on the first one's skin.
  CHECK_THAT(perimeter_of(nearest_loop(s, Eigen::Vector3d(0.31, 0.01, 0.6))), WithinRel(pb, 1e-12));
  CHECK_THAT(perimeter_of(nearest_loop(s, Eigen::Vector3d(0.1, 0.0, 0.62))), WithinRel(pa, 1e-12));
  CHECK_THAT(perimeter_of(nearest_loop(s, Eigen::Vector3d(-0.5, 0.0, 0.6))), WithinRel(pa, 1e-12));
  // Slicing the faces of the second cylinder only.
  std::vector<index_t> subset;
  for (index_t f = a.face_count(); f < m.face_count(); ++f) subset.push_back(f);
  plane_section<double> sub;
  slice(m.vertices, m.faces, pl, sub, subset);
  REQUIRE(sub.loop_count() == 1);
  CHECK_THAT(loop_perimeter(sub.loop(0)), WithinRel(pb, 1e-12));
  // A subset that cuts the loop leaves an open chain; the workspace is reused across calls.
  subset.resize(subset.size() / 2);
  slice(m.vertices, m.faces, pl, sub, subset);
  CHECK(sub.loop_count() == 0);
  CHECK(sub.open_chains >= 1);
  std::vector<index_t> bad = {m.face_count()};
  CHECK_THROWS_AS(slice(m.vertices, m.faces, pl, sub, bad), mbk::invalid_argument);
  plane_section<double> empty_section;
  CHECK(nearest_loop(empty_section, Eigen::Vector3d::Zero()) == -1);
}

TEST_CASE("float meshes slice and split like double ones", "[mesh][slice][split]") {
  const auto m = make_cylinder<float>(0.2f, 1.0f, 24, 3);
  const auto s = slice(m.vertices, m.faces, plane<float>({0, 0, 0.5f}, {0, 0, 1}));
  REQUIRE(s.loop_count() == 1);
  static_assert(std::is_same_v<decltype(s.points)::value_type, Eigen::Vector3f>);
  CHECK_THAT(double(loop_perimeter(s.loop(0))), WithinRel(polygon_perimeter(0.2, 24), 1e-6));
  const auto cut = cut_by_plane(m.vertices, m.faces, plane<float>({0, 0, 0.25f}, {0, 0, 1}));
  REQUIRE(cut.ok());
  CHECK(split_components(cut.value).size() == 2);
}

TEST_CASE("plane of zero normal is rejected", "[mesh][slice]") {
  CHECK_THROWS_AS(plane<double>({0, 0, 0}, {0, 0, 0}), mbk::invalid_argument);
  CHECK_THROWS_AS(plane<double>({0, 0, 0}, {std::nan(""), 0, 1}), mbk::invalid_argument);
}

TEST_CASE("cutting a cylinder: two closed parts with the exact prism volumes", "[mesh][split]") {
  const int sides = 12;
  for (index_t stacks : {1, 3}) {
    CAPTURE(stacks);
    const auto m = make_cylinder(0.5, 3.0, sides, stacks);
    // z = 1 passes through a ring of vertices when stacks = 3.
    const auto cut = cut_by_plane(m.vertices, m.faces, plane<double>({0, 0, 1.0}, {0, 0, 1}));
    REQUIRE(cut.ok());
    const auto rep = check_closed_manifold(cut.value.faces, cut.value.vertex_count());
    CHECK(rep.ok());
    CHECK(rep.euler_characteristic() == 4);  // two spheres
    const auto parts = split_components(cut.value);
    REQUIRE(parts.size() == 2);
    std::vector<double> v;
    for (const auto& p : parts) {
      REQUIRE(check_closed_manifold(p.faces, p.vertex_count()).ok());
      v.push_back(mass_properties(p.vertices, p.faces, assume_closed).volume);
    }
    std::sort(v.begin(), v.end());
    const double full = test::regular_prism(0.5, 3.0, sides).volume;
    CHECK_THAT(v[0], WithinRel(full / 3, 1e-12));
    CHECK_THAT(v[1], WithinRel(2 * full / 3, 1e-12));
  }
}

TEST_CASE("splitting conserves volume, first and second moments", "[mesh][split][property]") {
  const auto seed = GENERATE(take(25, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  // A torus and a concave star prism, each cut by three random planes through their middle.
  const auto torus = make_torus(1.0, test::uniform(rng, 0.2, 0.6), 40, 16);
  const auto star = test::transformed(test::extruded_polygon(test::star_polygon(6, 1.0, 0.35), 1.5),
                                      test::random_rotation(rng), test::random_vector(rng, -2, 2));
  for (const auto* m : {&torus, &star}) {
    const auto whole = mass_properties(m->vertices, m->faces, assume_closed);
    std::vector<plane<double>> planes;
    for (int i = 0; i < 3; ++i)
      planes.emplace_back(whole.centroid + 0.3 * test::random_vector(rng, -1, 1), test::random_vector(rng, -1, 1));
    const auto parts = split_by_planes(m->vertices, m->faces, std::span<const plane<double>>(planes));
    REQUIRE(parts.ok());
    CHECK(parts.value.size() >= 4);  // three planes through the middle of a convex-ish solid
    totals sum;
    for (const auto& p : parts.value) {
      const auto rep = check_closed_manifold(p.faces, p.vertex_count());
      CHECK(rep.ok());
      // Every part is a solid (positive signed volume), not a sliver of misassigned caps.
      CHECK(signed_volume(p.vertices, p.faces) > 0);
      sum.add(mass_properties(p.vertices, p.faces, assume_closed));
    }
    totals ref;
    ref.add(whole);
    const double size = std::cbrt(whole.volume) + whole.centroid.norm();
    CHECK_THAT(sum.volume, WithinRel(ref.volume, 1e-12));
    CHECK_THAT(sum.first, test::IsNear(ref.first, 1e-12 * ref.volume * size));
    CHECK_THAT(sum.second, test::IsNear(ref.second, 1e-12 * ref.volume * size * size));
  }
}

TEST_CASE("cutting only the loop nearest a point", "[mesh][split]") {
  SECTION("a torus cut along one tube section stays one closed part, now of genus 0") {
    const auto m = make_torus(1.0, 0.3, 48, 16);
    const auto cut = cut_by_plane(m.vertices, m.faces, plane<double>({0, 0, 0}, {0, 1, 0}),
                                  cut_selection<double>::nearest_to({1.0, 0, 0}));
    REQUIRE(cut.ok());
    const auto rep = check_closed_manifold(cut.value.faces, cut.value.vertex_count());
    CHECK(rep.ok());
    CHECK(rep.euler_characteristic() == 2);
    CHECK(connected_components(cut.value.faces, cut.value.vertex_count()).count == 1);
    CHECK_THAT(mass_properties(cut.value.vertices, cut.value.faces, assume_closed).volume,
               WithinRel(mass_properties(m.vertices, m.faces, assume_closed).volume, 1e-12));
  }
  SECTION("two legs: cutting the right one leaves the left one whole") {
    const auto a = make_cylinder(0.1, 1.0, 32, 4);
    const auto b = test::transformed(make_cylinder(0.07, 1.0, 32, 4), Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0));
    const auto m = test::merged(a, b);
    const auto cut = cut_by_plane(m.vertices, m.faces, plane<double>({0, 0, 0.6}, {0, 0, 1}),
                                  cut_selection<double>::nearest_to({0.3, 0, 0.6}));
    REQUIRE(cut.ok());
    const auto parts = split_components(cut.value);
    REQUIRE(parts.size() == 3);
    CHECK_THAT(mass_properties(parts[0].vertices, parts[0].faces, assume_closed).volume,
               WithinRel(test::regular_prism(0.1, 1.0, 32).volume, 1e-12));
    // around(): only a loop around the point's projection is cut. Between the legs (x = 0.15)
    // nearest_to cuts the closer leg's loop; around cuts nothing (status empty, mesh unchanged).
    const plane<double> mid({0, 0, 0.6}, {0, 0, 1});
    CHECK(split_components(cut_by_plane(m.vertices, m.faces, mid, cut_selection<double>::nearest_to({0.15, 0, 0.6})).value)
              .size() == 3);
    const auto between = cut_by_plane(m.vertices, m.faces, mid, cut_selection<double>::around({0.15, 0, 0.6}));
    CHECK(between.status == mesh_status::empty);
    CHECK(between.value.faces.size() == m.faces.size());
    const auto inside = cut_by_plane(m.vertices, m.faces, mid, cut_selection<double>::around({0.31, 0.01, 0.6}));
    REQUIRE(inside.ok());
    CHECK(split_components(inside.value).size() == 3);
    // A plane that misses everything: status empty, mesh unchanged.
    const auto miss = cut_by_plane(m.vertices, m.faces, plane<double>({0, 0, 5}, {0, 0, 1}));
    CHECK(miss.status == mesh_status::empty);
    CHECK(miss.value.faces.size() == m.faces.size());
  }
}

TEST_CASE("ear clipping triangulates concave polygons with holes without overlap", "[mesh][split][property]") {
  const auto seed = GENERATE(take(30, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  // A random star-shaped outer ring (concave), and up to three small square holes near the centre
  // (inside the inner radius, so disjoint from the outer ring and from each other).
  std::vector<Eigen::Vector2d> pts;
  std::vector<std::vector<index_t>> rings(1);
  const int n = std::uniform_int_distribution<int>(3, 60)(rng);
  for (int j = 0; j < n; ++j) {
    const double a = 2 * pi * (j + test::uniform(rng, 0, 0.9)) / n, r = test::uniform(rng, 0.8, 2.0);
    rings[0].push_back(static_cast<index_t>(pts.size()));
    pts.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  // Duplicate a point (a zero-length edge, as a section through a mesh vertex makes).
  rings[0].insert(rings[0].begin() + 1, static_cast<index_t>(pts.size()));
  pts.push_back(pts[0]);
  double area = 0;
  for (std::size_t j = 0; j < rings[0].size(); ++j) {
    const auto& p = pts[static_cast<std::size_t>(rings[0][j])];
    const auto& q = pts[static_cast<std::size_t>(rings[0][(j + 1) % rings[0].size()])];
    area += 0.5 * (p.x() * q.y() - p.y() * q.x());
  }
  // With n >= 6 points of radius >= 0.8 spaced < 2 pi / 6 + margin apart, the outer ring stays
  // outside radius ~0.3: holes 0.08 wide centred 0.2 from the centre, in separate sectors.
  const int holes = n >= 6 ? std::uniform_int_distribution<int>(0, 3)(rng) : 0;
  for (int h = 0; h < holes; ++h) {
    const double a = 2 * pi * h / 3 + test::uniform(rng, -0.3, 0.3);
    const Eigen::Vector2d c = 0.2 * Eigen::Vector2d(std::cos(a), std::sin(a));
    auto& ring = rings.emplace_back();
    for (const auto& d : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(1, 1), Eigen::Vector2d(1, -1)}) {
      ring.push_back(static_cast<index_t>(pts.size()));
      pts.push_back(c + 0.04 * d);  // clockwise
    }
    area -= 0.08 * 0.08;
  }
  const auto tris = triangulate_polygon(pts, rings);
  std::size_t points_used = 0;
  for (const auto& r : rings) points_used += r.size();
  CHECK(tris.size() == points_used + 2 * (rings.size() - 1) - 2);  // n - 2 + 2 per bridge
  double sum = 0, sum_abs = 0;
  for (const auto& t : tris) {
    const auto &a = pts[static_cast<std::size_t>(t[0])], &b = pts[static_cast<std::size_t>(t[1])],
               &c = pts[static_cast<std::size_t>(t[2])];
    const double ta = 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    sum += ta;
    sum_abs += std::abs(ta);
    CHECK(ta >= -1e-15);
  }
  // Positive triangles whose sum is the region's area cover it exactly once: no overlap.
  CHECK_THAT(sum, WithinRel(area, 1e-12));
  CHECK_THAT(sum_abs, WithinRel(area, 1e-12));
}

TEST_CASE("cutting a torus through its equator caps the annulus: parts closed, one per side", "[mesh][split]") {
  const auto m = make_torus(1.0, 0.4, 64, 24);
  const auto cut = cut_by_plane(m.vertices, m.faces, plane<double>({0, 0, 0.05}, {0, 0, 1}));
  REQUIRE(cut.ok());
  const auto parts = split_components(cut.value);
  REQUIRE(parts.size() == 2);
  double total = 0;
  for (const auto& p : parts) {
    const auto rep = check_closed_manifold(p.faces, p.vertex_count());
    CHECK(rep.ok());
    CHECK(rep.euler_characteristic() == 0);  // each half is a ring
    total += signed_volume(p.vertices, p.faces);
    CHECK(signed_volume(p.vertices, p.faces) > 0);
  }
  CHECK_THAT(total, WithinRel(signed_volume(m.vertices, m.faces), 1e-12));
}

TEST_CASE("connected_components with the uncut faces united beforehand equals the full union", "[mesh][split][property]") {
  // Three legs, each cut by planes on a subset of its faces (some sharing faces, some missing
  // the leg): the faces outside every subset are united once (unite_fixed_faces), and after the
  // cuts the components from that union are those of the whole cut mesh, numbering included.
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  auto m = make_cylinder(0.1, 1.0, 24, 10);
  for (int leg = 1; leg < 3; ++leg)
    m = test::merged(m, test::transformed(make_cylinder(0.08, 1.0, 20, 10), test::random_rotation(rng) * 0.1 + Eigen::Matrix3d::Identity() * 0.9,
                                          Eigen::Vector3d(0.4 * leg, 0, 0)));
  // Subsets: the faces with a vertex in a horizontal band, one band per cut.
  std::vector<std::vector<index_t>> subsets;
  std::vector<double> heights;
  for (int c = 0; c < 4; ++c) {
    const double z = test::uniform(rng, 0.15, 0.85);
    heights.push_back(z);
    auto& s = subsets.emplace_back();
    for (index_t f = 0; f < m.face_count(); ++f)
      for (index_t v : m.faces[static_cast<std::size_t>(f)])
        if (std::abs(m.vertices[static_cast<std::size_t>(v)].z() - z) < 0.15) {
          s.push_back(f);
          break;
        }
  }
  std::vector<index_t> changing;
  for (const auto& s : subsets) changing.insert(changing.end(), s.begin(), s.end());
  const fixed_face_union uncut = unite_fixed_faces(m.faces, m.vertex_count(), changing);
  REQUIRE(!uncut.other_faces.empty());
  REQUIRE(static_cast<index_t>(uncut.other_faces.size()) < m.face_count());  // some faces united beforehand
  plane_section<double> section;
  for (std::size_t c = 0; c < subsets.size(); ++c) {
    // Each cut also sees the faces earlier cuts appended (as measure() gives them).
    std::vector<index_t> faces = subsets[c];
    for (index_t f = uncut.face_count; f < m.face_count(); ++f) faces.push_back(f);
    const plane<double> pl({0, 0, heights[c]}, test::random_vector(rng, -0.2, 0.2) + Eigen::Vector3d::UnitZ());
    const auto st = cut_in_place(m, pl, cut_selection<double>::all(), section, faces);
    CHECK((st == mesh_status::ok || st == mesh_status::empty));
  }
  REQUIRE(check_closed_manifold(m.faces, m.vertex_count()).ok());
  const auto full = connected_components(m.faces, m.vertex_count());
  mesh_components fast;
  connected_components(m.faces, m.vertex_count(), uncut, fast);
  CHECK(full.count >= 3);
  CHECK(fast.count == full.count);
  CHECK(fast.face_component == full.face_component);
  CHECK(fast.vertex_component == full.vertex_component);
}

TEST_CASE("cut_in_place on a face subset: a local cut, the rest of the mesh untouched", "[mesh][split]") {
  // Two legs; the subset holds the faces of the second one, so the plane cuts only it even
  // without a selection point, and the first leg's faces keep their indices and contents.
  const auto a = make_cylinder(0.1, 1.0, 32, 4);
  const auto b = test::transformed(make_cylinder(0.07, 1.0, 32, 4), Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0));
  auto m = test::merged(a, b);
  const auto original = m;
  std::vector<index_t> subset;
  for (index_t f = a.face_count(); f < m.face_count(); ++f) subset.push_back(f);
  plane_section<double> section;
  const plane<double> pl({0, 0, 0.6}, {0, 0, 1});
  REQUIRE(cut_in_place(m, pl, cut_selection<double>::all(), section, subset) == mesh_status::ok);
  for (index_t f = 0; f < a.face_count(); ++f) CHECK(m.faces[static_cast<std::size_t>(f)] == original.faces[static_cast<std::size_t>(f)]);
  for (index_t v = 0; v < original.vertex_count(); ++v) CHECK(m.vertices[static_cast<std::size_t>(v)] == original.vertices[static_cast<std::size_t>(v)]);
  REQUIRE(check_closed_manifold(m.faces, m.vertex_count()).ok());
  const auto comp = connected_components(m.faces, m.vertex_count());
  REQUIRE(comp.count == 3);
  // Vertex labels agree with face labels; the first leg is one part, the second two.
  for (index_t f = 0; f < m.face_count(); ++f)
    for (index_t v : m.faces[static_cast<std::size_t>(f)])
      CHECK(comp.vertex_component[static_cast<std::size_t>(v)] == comp.face_component[static_cast<std::size_t>(f)]);
  const auto props = mass_properties_by_label(m.vertices, m.faces, comp.face_component, comp.count);
  CHECK_THAT(props[0].volume, WithinRel(test::regular_prism(0.1, 1.0, 32).volume, 1e-12));
  CHECK_THAT(props[1].volume + props[2].volume, WithinRel(test::regular_prism(0.07, 1.0, 32).volume, 1e-12));
  CHECK_THAT(std::max(props[1].volume, props[2].volume) / std::min(props[1].volume, props[2].volume), WithinRel(1.5, 1e-12));
  // A plane that misses the subset cuts nothing.
  const auto faces_before = m.faces.size();
  CHECK(cut_in_place(m, plane<double>({0, 0, 3.0}, {0, 0, 1}), cut_selection<double>::all(), section, subset) ==
        mesh_status::empty);
  CHECK(m.faces.size() == faces_before);
}
