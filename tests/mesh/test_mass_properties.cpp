// Closed-manifold check and mass properties: analytic solids (box, regular prism exactly; sphere
// and torus at the O(h^2) rate of inscribed tessellations), Qhull's convex polyhedra, invariance
// under rigid motions and re-indexing, container genericity, rejection of open meshes.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <vector>

#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/primitives.hpp"
#include "mbk/mesh/topology.hpp"
#include "mesh_helpers.hpp"
#include "reference/mesh_reference.hpp"
#include "support/eigen_matchers.hpp"

using namespace mbk;
using namespace mbk::mesh;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

triangle_mesh<double> reference_polyhedron(const ref::mesh::polyhedron_case& c) {
  triangle_mesh<double> m;
  for (std::size_t i = 0; i < c.vertex_count; ++i)
    m.vertices.emplace_back(c.vertices[3 * i], c.vertices[3 * i + 1], c.vertices[3 * i + 2]);
  for (std::size_t i = 0; i < c.face_count; ++i) m.faces.push_back({c.faces[3 * i], c.faces[3 * i + 1], c.faces[3 * i + 2]});
  return m;
}

}  // namespace

TEST_CASE("primitives are closed manifolds with the Euler characteristic of their topology", "[mesh][topology]") {
  const auto check = [](const triangle_mesh<double>& m, index_t chi) {
    const auto rep = check_closed_manifold(m.faces, m.vertex_count());
    CHECK(rep.ok());
    CHECK(rep.boundary_edges == 0);
    CHECK(rep.euler_characteristic() == chi);
    CHECK(rep.edges * 2 == rep.faces * 3);  // every edge in exactly two triangles
  };
  check(make_box<double>({1, 2, 3}), 2);
  check(make_uv_sphere(1.0, 7, 5), 2);
  check(make_icosphere(1.0, 3), 2);
  check(make_cylinder(1.0, 2.0, 5, 3), 2);
  check(make_torus(2.0, 0.5, 9, 6), 0);  // genus 1
  check(test::merged(make_box<double>({1, 1, 1}), make_icosphere(1.0, 1)), 4);
}

TEST_CASE("check_closed_manifold names each defect", "[mesh][topology]") {
  const auto sphere = make_icosphere(1.0, 2);
  const auto nv = sphere.vertex_count();

  SECTION("a missing face leaves three boundary edges: an open mesh") {
    auto m = sphere;
    m.faces.erase(m.faces.begin() + 7);
    const auto rep = check_closed_manifold(m.faces, nv);
    CHECK(rep.status == mesh_status::boundary_edge);
    CHECK(rep.boundary_edges == 3);
    CHECK(rep.first_face >= 0);
    CHECK(rep.describe().find("open mesh") != std::string::npos);
    CHECK(rep.describe().find("3 boundary edges") != std::string::npos);
    // The checked mass properties refuse it, with NaN values.
    const auto props = mass_properties(m.vertices, m.faces);
    CHECK_FALSE(props.ok());
    CHECK(props.status == mesh_status::boundary_edge);
    CHECK(std::isnan(props.value.volume));
    CHECK(std::isnan(props.value.centroid.x()));
  }
  SECTION("one flipped face: inconsistent orientation on its three edges") {
    auto m = sphere;
    std::swap(m.faces[11][1], m.faces[11][2]);
    const auto rep = check_closed_manifold(m.faces, nv);
    CHECK(rep.status == mesh_status::inconsistent_orientation);
    CHECK(rep.misoriented_edges == 3);
    CHECK(rep.first_face == 11);
  }
  SECTION("a duplicated face makes three edges non-manifold") {
    auto m = sphere;
    m.faces.push_back(m.faces[3]);
    const auto rep = check_closed_manifold(m.faces, nv);
    CHECK(rep.status == mesh_status::non_manifold_edge);
    CHECK(rep.non_manifold_edges == 3);
  }
  SECTION("index out of range and repeated vertex") {
    auto m = sphere;
    m.faces[5][2] = nv;
    CHECK(check_closed_manifold(m.faces, nv).status == mesh_status::index_out_of_range);
    CHECK(check_closed_manifold(m.faces, nv).first_face == 5);
    m = sphere;
    m.faces[4][1] = m.faces[4][0];
    CHECK(check_closed_manifold(m.faces, nv).status == mesh_status::degenerate_face);
    m.faces[2][0] = -1;
    CHECK(check_closed_manifold(m.faces, nv).status == mesh_status::index_out_of_range);
  }
  SECTION("no faces") {
    std::vector<face_t> none;
    CHECK(check_closed_manifold(none, 0).status == mesh_status::empty);
    std::vector<Vec3<double>> no_vertices;
    CHECK(mass_properties(no_vertices, none).status == mesh_status::empty);
  }
  SECTION("a closed but flat mesh (two faces back to back) has zero volume: rejected as empty") {
    std::vector<Vec3<double>> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    std::vector<face_t> f = {{0, 1, 2}, {0, 2, 1}};
    CHECK(check_closed_manifold(f, 3).ok());
    CHECK(mass_properties(v, f).status == mesh_status::empty);
  }
}

TEST_CASE("connected_components separates disjoint solids", "[mesh][topology]") {
  const auto m = test::merged(test::merged(make_box<double>({1, 1, 1}), make_icosphere(1.0, 1)), make_torus(3.0, 1.0, 5, 4));
  const auto c = connected_components(m.faces, m.vertex_count());
  REQUIRE(c.count == 3);
  CHECK(c.face_component.front() == 0);
  CHECK(c.face_component[12] == 1);  // the box has 12 faces, then the sphere's
  CHECK(c.face_component.back() == 2);
}

TEST_CASE("box: volume, area, centroid and inertia are exact", "[mesh][mass]") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Eigen::Vector3d size(test::uniform(rng, 0.01, 3), test::uniform(rng, 0.01, 3), test::uniform(rng, 0.01, 3));
  const Eigen::Matrix3d R = test::random_rotation(rng);
  const Eigen::Vector3d t = test::random_vector(rng, -100, 100);
  const auto m = test::transformed(make_box<double>(size), R, t);
  const auto p = mass_properties(m.vertices, m.faces);
  REQUIRE(p.ok());
  const double V = size.prod();
  CHECK_THAT(p.value.volume, WithinRel(V, 1e-12));
  CHECK_THAT(signed_volume(m.vertices, m.faces), WithinRel(V, 1e-12));
  CHECK_THAT(surface_area(m.vertices, m.faces),
             WithinRel(2 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x()), 1e-12));
  CHECK_THAT(p.value.centroid, test::IsNear(t, 1e-12));  // relative (or absolute near 0)
  // Body frame: S = V/12 diag(a^2, b^2, c^2); world frame R S R^T. Inertia = tr(S) I - S.
  const Eigen::Matrix3d S = R * (V / 12 * size.cwiseProduct(size)).asDiagonal() * R.transpose();
  CHECK_THAT(p.value.second_moment, test::IsNear(S, 1e-11));
  const Eigen::Matrix3d I = 985.0 * (S.trace() * Eigen::Matrix3d::Identity() - S);
  CHECK_THAT(p.value.inertia(985.0), test::IsNear(I, 1e-11));
  CHECK_THAT(p.value.mass(985.0), WithinRel(985.0 * V, 1e-12));
}

TEST_CASE("regular prisms (tessellated cylinders) match the exact polygon formulas", "[mesh][mass]") {
  for (int sides : {3, 4, 7, 32, 500}) {
    for (index_t stacks : {1, 4}) {
      CAPTURE(sides, stacks);
      const auto m = make_cylinder(0.3, 1.7, sides, stacks);
      const auto p = mass_properties(m.vertices, m.faces);
      REQUIRE(p.ok());
      CHECK(test::max_relative_error(p.value, surface_area(m.vertices, m.faces), test::regular_prism(0.3, 1.7, sides)) < 1e-12);
    }
  }
  // And they converge to the smooth cylinder: V_n = V (sin(2 pi/n) n / 2pi) = V (1 - O(1/n^2)).
  const double pi = std::numbers::pi;
  const auto m = make_cylinder(0.3, 1.7, 2000);
  CHECK_THAT(signed_volume(m.vertices, m.faces), WithinRel(pi * 0.09 * 1.7, 2e-6));
}

TEST_CASE("convex polyhedra agree with Qhull (volume, area) and a Delaunay decomposition (moments)", "[mesh][mass]") {
  for (const auto& c : ref::mesh::polyhedra) {
    CAPTURE(c.vertex_count, c.face_count);
    const auto m = reference_polyhedron(c);
    const auto p = mass_properties(m.vertices, m.faces);
    REQUIRE(p.ok());
    CHECK_THAT(p.value.volume, WithinRel(c.volume, 1e-12));
    CHECK_THAT(p.value.volume, WithinRel(c.tet_volume, 1e-12));
    CHECK_THAT(surface_area(m.vertices, m.faces), WithinRel(c.area, 1e-12));
    const Eigen::Vector3d centroid(c.centroid[0], c.centroid[1], c.centroid[2]);
    CHECK_THAT(p.value.centroid, test::IsNear(centroid, 1e-12));
    const Eigen::Matrix3d S = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.second_moment);
    CHECK_THAT(p.value.second_moment, test::IsNear(S, 1e-11));
  }
}

TEST_CASE("tessellated sphere and torus converge to the closed forms at O(h^2)", "[mesh][mass]") {
  // Inscribed meshes: halving the edge length divides the error of every quantity by ~4.
  SECTION("icosphere, subdivisions 3, 4, 5") {
    std::vector<double> err;
    for (int s = 3; s <= 5; ++s) {
      const auto m = make_icosphere(0.7, s);
      const auto p = mass_properties(m.vertices, m.faces);
      REQUIRE(p.ok());
      err.push_back(test::max_relative_error(p.value, surface_area(m.vertices, m.faces), test::sphere(0.7)));
    }
    CAPTURE(err[0], err[1], err[2]);
    CHECK(err[2] < 1e-3);
    CHECK(err[0] / err[1] == Approx(4).margin(0.4));
    CHECK(err[1] / err[2] == Approx(4).margin(0.4));
  }
  SECTION("torus, 32^2, 64^2, 128^2 quads") {
    std::vector<double> err;
    for (index_t n : {32, 64, 128}) {
      const auto m = make_torus(1.0, 0.35, n, n);
      const auto p = mass_properties(m.vertices, m.faces);
      REQUIRE(p.ok());
      err.push_back(test::max_relative_error(p.value, surface_area(m.vertices, m.faces), test::torus(1.0, 0.35)));
    }
    CAPTURE(err[0], err[1], err[2]);
    CHECK(err[2] < 2e-3);
    CHECK(err[0] / err[1] == Approx(4).margin(0.4));
    CHECK(err[1] / err[2] == Approx(4).margin(0.4));
  }
}

TEST_CASE("mass properties are invariant under rigid motion and re-indexing", "[mesh][mass][property]") {
  const auto seed = GENERATE(take(25, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto base = make_torus(test::uniform(rng, 1.0, 2.0), test::uniform(rng, 0.1, 0.9), 24, 12);
  const auto p0 = mass_properties(base.vertices, base.faces);
  REQUIRE(p0.ok());
  const Eigen::Matrix3d R = test::random_rotation(rng);
  const Eigen::Vector3d t = test::random_vector(rng, -50, 50);
  const auto moved = test::reindexed(test::transformed(base, R, t), rng);
  const auto p = mass_properties(moved.vertices, moved.faces);
  REQUIRE(p.ok());
  CHECK_THAT(p.value.volume, WithinRel(p0.value.volume, 1e-12));
  CHECK_THAT(surface_area(moved.vertices, moved.faces), WithinRel(surface_area(base.vertices, base.faces), 1e-12));
  const Eigen::Vector3d c = R * p0.value.centroid + t;
  CHECK_THAT(p.value.centroid, test::IsNear(c, 1e-12));
  const Eigen::Matrix3d S = R * p0.value.second_moment * R.transpose();
  CHECK_THAT(p.value.second_moment, test::IsNear(S, 1e-11));
  // An inside-out mesh is the same solid, with the signed volume negated.
  const auto inverted = test::flipped(moved);
  CHECK_THAT(signed_volume(inverted.vertices, inverted.faces), WithinRel(-p0.value.volume, 1e-12));
  const auto pi = mass_properties(inverted.vertices, inverted.faces);
  REQUIRE(pi.ok());
  CHECK_THAT(pi.value.volume, WithinRel(p0.value.volume, 1e-12));
  CHECK_THAT(pi.value.second_moment, test::IsNear(S, 1e-11));
}

TEST_CASE("the kernels accept vectors of arrays, Eigen matrix rows and float coordinates", "[mesh][mass][concepts]") {
  const auto m = make_icosphere(1.3, 2);
  const auto ref = mass_properties(m.vertices, m.faces, assume_closed);

  std::vector<std::array<double, 3>> va;
  std::vector<std::array<int, 3>> fa;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> V(m.vertex_count(), 3);
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> F(m.face_count(), 3);
  std::vector<Eigen::Vector3f> vf;
  for (index_t i = 0; i < m.vertex_count(); ++i) {
    const auto& p = m.vertices[static_cast<std::size_t>(i)];
    va.push_back({p.x(), p.y(), p.z()});
    V.row(i) = p.transpose();
    vf.push_back(p.cast<float>());
  }
  for (index_t i = 0; i < m.face_count(); ++i) {
    const auto& f = m.faces[static_cast<std::size_t>(i)];
    fa.push_back({int(f[0]), int(f[1]), int(f[2])});
    F.row(i) << int(f[0]), int(f[1]), int(f[2]);
  }
  const auto a = mass_properties(va, fa);
  REQUIRE(a.ok());
  CHECK(a.value.volume == ref.volume);
  const auto e = mass_properties(V.rowwise(), F.rowwise());
  REQUIRE(e.ok());
  CHECK(e.value.volume == ref.volume);
  CHECK(e.value.second_moment == ref.second_moment);
  // float input is accumulated in double: only the input rounding (~6e-8 relative) remains.
  const auto f = mass_properties(vf, fa);
  REQUIRE(f.ok());
  static_assert(std::is_same_v<decltype(f.value.volume), float>);
  CHECK_THAT(double(f.value.volume), WithinRel(ref.volume, 1e-6));
  static_assert(std::is_same_v<decltype(signed_volume(vf, fa)), double>);
}

TEST_CASE("mass_properties_by_label sums each labelled closed part", "[mesh][mass]") {
  const auto a = make_box<double>({1, 2, 3});
  const auto b = test::transformed(make_icosphere(0.5, 2), Eigen::Matrix3d::Identity(), Eigen::Vector3d(5, 0, 0));
  const auto m = test::merged(a, b);
  std::vector<int> label(m.faces.size(), 1);
  std::fill(label.begin(), label.begin() + 12, 0);
  const auto parts = mass_properties_by_label(m.vertices, m.faces, label, 2);
  REQUIRE(parts.size() == 2);
  CHECK_THAT(parts[0].volume, WithinRel(6.0, 1e-12));
  const auto pb = mass_properties(b.vertices, b.faces, assume_closed);
  CHECK_THAT(parts[1].volume, WithinRel(pb.volume, 1e-12));
  CHECK_THAT(parts[1].centroid, test::IsNear(pb.centroid, 1e-12));
  label[0] = 2;
  CHECK_THROWS_AS(mass_properties_by_label(m.vertices, m.faces, label, 2), mbk::invalid_argument);
}

TEST_CASE("mass_properties_by_label: a small part far from the others keeps its second moment", "[mesh][mass]") {
  // Each part's sums are taken about a vertex of its own: about a point 1e3 sizes away the
  // parallel-axis step would subtract numbers 1e6 times the result (~1e-10 relative left).
  const auto seed = GENERATE(take(5, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const Eigen::Vector3d size(test::uniform(rng, 0.5, 1), test::uniform(rng, 0.5, 1), test::uniform(rng, 0.5, 1));
  const Eigen::Matrix3d R = test::random_rotation(rng);
  const auto far = test::transformed(make_box<double>(size), R, 1e3 * test::random_vector(rng, -1, 1).normalized());
  const auto m = test::merged(make_icosphere(1.0, 2), far);
  std::vector<index_t> label(m.faces.size(), 0);
  std::fill(label.end() - 12, label.end(), 1);
  const auto parts = mass_properties_by_label(m.vertices, m.faces, label, 2);
  const double V = size.prod();
  CHECK_THAT(parts[1].volume, WithinRel(V, 1e-13));
  const Eigen::Matrix3d S = R * (V / 12 * size.cwiseProduct(size)).asDiagonal() * R.transpose();
  CHECK_THAT(parts[1].second_moment, test::IsNear(S, 1e-13));
}

TEST_CASE("volume_integrals::add_faces (two faces per SIMD register) equals add() face by face", "[mesh][mass][property]") {
  // The same sums in another order: volume, centroid and second moment to rounding, for even
  // and odd face counts (the last face of an odd count goes through add()).
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto m = test::transformed(make_torus(1.0, test::uniform(rng, 0.2, 0.6), 24 + static_cast<index_t>(rng() % 9), 9),
                                   test::random_rotation(rng), test::random_vector(rng, -10, 10));
  for (const index_t n : {m.face_count(), m.face_count() - 1, index_t{1}, index_t{0}}) {
    CAPTURE(n);
    volume_integrals<double> one(m.vertices[0]), batch(m.vertices[0]);
    for (index_t f = 0; f < n; ++f) {
      const auto& t = m.faces[static_cast<std::size_t>(f)];
      one.add(m.vertices[static_cast<std::size_t>(t[0])], m.vertices[static_cast<std::size_t>(t[1])],
              m.vertices[static_cast<std::size_t>(t[2])]);
    }
    batch.add_faces(m.vertices, m.faces, n, [](index_t f) { return f; });
    CHECK_THAT(batch.signed_volume(), WithinAbs(one.signed_volume(), 1e-14 * std::abs(one.signed_volume()) + 1e-300));
    if (n < m.face_count()) continue;  // an open surface's centroid and moments are not the solid's
    const auto a = one.properties(), b = batch.properties();
    CHECK_THAT(b.volume, WithinRel(a.volume, 1e-13));
    CHECK_THAT(b.centroid, test::IsNear(a.centroid, 1e-13));
    CHECK_THAT(b.second_moment, test::IsNear(a.second_moment, 1e-12));
  }
}
