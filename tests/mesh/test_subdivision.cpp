// Catmull-Clark subdivision, orientation repair, vertex manifoldness and self-intersection: the
// cube's known subdivision points, convex rows, closed genus-0 results, and small adversarial
// meshes (bow tie, open sheet, interpenetrating solids).
#include <catch2/catch.hpp>

#include <Eigen/SparseCore>
#include <random>

#include "mbk/mesh/catmull_clark.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/mesh/polygon_mesh.hpp"
#include "mbk/mesh/primitives.hpp"
#include "mbk/mesh/self_intersection.hpp"
#include "mbk/mesh/topology.hpp"
#include "mbk/mesh/vertex_manifold.hpp"
#include "support/eigen_matchers.hpp"

using namespace mbk;
using mbk::test::IsNear;

namespace {
// The cube [-1, 1]^3 as six outward quads; vertex i has bit 0 = +x, bit 1 = +y, bit 2 = +z.
void cube(RowsX3<double>& P, mesh::quad_list& Q) {
  P.resize(8, 3);
  for (int i = 0; i < 8; ++i) P.row(i) << ((i & 1) ? 1 : -1), ((i & 2) ? 1 : -1), ((i & 4) ? 1 : -1);
  Q.resize(6, 4);
  Q << 0, 2, 3, 1,  // -z
      4, 5, 7, 6,   // +z
      0, 1, 5, 4,   // -y
      2, 6, 7, 3,   // +y
      0, 4, 6, 2,   // -x
      1, 3, 7, 5;   // +x
}
}  // namespace

TEST_CASE("Catmull-Clark of a cube gives the textbook points", "[mesh][subdivision]") {
  // Reference: for the cube [-1,1]^3 the vertex point of (1,1,1) is (5/9, 5/9, 5/9) (valence 3:
  // (Q + 2R)/3 with Q = (1/3,1/3,1/3), R = (2/3,2/3,2/3)), the edge point of (1,1,-1)-(1,1,1) is
  // (3/4, 3/4, 0) and the face points are the face centres.
  RowsX3<double> P;
  mesh::quad_list Q;
  cube(P, Q);
  const auto s = mesh::catmull_clark(Q, 8);
  REQUIRE(s.op.rows() == 8 + 12 + 6);
  REQUIRE(s.quads.rows() == 24);
  const RowsX3<double> R = s.op * P;
  CHECK_THAT(R.row(7).transpose().eval(), IsNear(Eigen::Vector3d::Constant(5.0 / 9.0), 1e-15));
  bool found_edge = false, found_face = false;
  for (index_t i = 8; i < 26; ++i) {
    found_edge = found_edge || (R.row(i) - Eigen::RowVector3d(0.75, 0.75, 0)).norm() < 1e-15;
    found_face = found_face || (R.row(i) - Eigen::RowVector3d(1, 0, 0)).norm() < 1e-15;
  }
  CHECK(found_edge);
  CHECK(found_face);
  // Every row is a convex combination.
  for (int r = 0; r < s.op.outerSize(); ++r) {
    double sum = 0;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(s.op, r); it; ++it) {
      CHECK(it.value() > 0);
      sum += it.value();
    }
    CHECK(sum == Approx(1.0).epsilon(1e-14));
  }
}

TEST_CASE("Repeated Catmull-Clark keeps a closed, oriented, genus-0 surface that shrinks", "[mesh][subdivision]") {
  // Properties: each level multiplies the faces by 4, keeps the orientation and V - E + F = 2,
  // and the volume decreases towards the limit surface (inside the convex cage), by steps that
  // shrink geometrically (the levels converge).
  RowsX3<double> P;
  mesh::quad_list Q;
  cube(P, Q);
  double previous = 8.0, previous_step = 8.0;  // the cube's volume
  for (int level = 1; level <= 4; ++level) {
    const auto s = mesh::catmull_clark(Q, P.rows());
    P = (s.op * P).eval();
    Q = s.quads;
    const auto T = mesh::triangulate(Q);
    const auto rep = mesh::check_closed_manifold(T.rowwise(), P.rows());
    CAPTURE(level, rep.describe());
    CHECK(rep.ok());
    CHECK(rep.euler_characteristic() == 2);
    CHECK(mesh::count_non_manifold_vertices(T.rowwise(), P.rows()) == 0);
    const double v = mesh::signed_volume(P.rowwise(), T.rowwise());
    CHECK(v > 0);
    CHECK(v < previous);
    if (level >= 2) CHECK(previous - v < 0.5 * previous_step);
    previous_step = previous - v;
    previous = v;
  }
}

TEST_CASE("Catmull-Clark rejects open and non-manifold quad meshes", "[mesh][subdivision]") {
  mesh::quad_list one(1, 4);
  one << 0, 1, 2, 3;
  CHECK_THROWS_AS(mesh::catmull_clark(one, 4), mbk::invalid_argument);
  mesh::quad_list bad(1, 4);
  bad << 0, 1, 2, 9;
  CHECK_THROWS_AS(mesh::catmull_clark(bad, 4), mbk::invalid_argument);
}

TEST_CASE("Orientation repair makes randomly flipped faces agree and point outwards", "[mesh][orientation]") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto sphere = mesh::make_icosphere<double>(1.0, 2);
  mesh::triangle_list T(static_cast<index_t>(sphere.faces.size()), 3);
  RowsX3<double> P(static_cast<index_t>(sphere.vertices.size()), 3);
  for (std::size_t i = 0; i < sphere.vertices.size(); ++i) P.row(static_cast<index_t>(i)) = sphere.vertices[i].transpose();
  for (std::size_t f = 0; f < sphere.faces.size(); ++f) {
    auto tri = sphere.faces[f];
    if (rng() % 2) std::swap(tri[1], tri[2]);
    T.row(static_cast<index_t>(f)) << static_cast<std::int32_t>(tri[0]), static_cast<std::int32_t>(tri[1]),
        static_cast<std::int32_t>(tri[2]);
  }
  REQUIRE(mesh::orient_consistently(T));
  mesh::orient_outward(T, P);
  CHECK(mesh::check_closed_manifold(T.rowwise(), P.rows()).ok());
  CHECK(mesh::signed_volume(P.rowwise(), T.rowwise()) > 4.0);
}

TEST_CASE("Vertex manifoldness: closed solids pass, bow ties and open sheets do not", "[mesh][topology]") {
  // A tetrahedron: every vertex fan is one cycle.
  mesh::triangle_list tet(4, 3);
  tet << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  CHECK(mesh::count_non_manifold_vertices(tet.rowwise(), 4) == 0);
  // Two tetrahedra sharing only vertex 0 (a bow tie): edge-manifold, one non-manifold vertex.
  mesh::triangle_list bow(8, 3);
  bow << tet, (tet.array() + 3).matrix();
  for (int f = 4; f < 8; ++f)
    for (int c = 0; c < 3; ++c)
      if (bow(f, c) == 3) bow(f, c) = 0;
  CHECK(mesh::check_closed_manifold(bow.rowwise(), 7).ok());
  CHECK(mesh::count_non_manifold_vertices(bow.rowwise(), 7) == 1);
  // One triangle: an open fan at each corner.
  mesh::triangle_list one(1, 3);
  one << 0, 1, 2;
  CHECK(mesh::count_non_manifold_vertices(one.rowwise(), 3) == 3);
}

TEST_CASE("Self-intersection finds interpenetrating solids and not touching ones", "[mesh][self_intersection]") {
  auto as_arrays = [](const mesh::triangle_mesh<double>& a, const mesh::triangle_mesh<double>& b, const Eigen::Vector3d& shift) {
    std::vector<Eigen::Vector3d> P = a.vertices;
    std::vector<std::array<index_t, 3>> F(a.faces.begin(), a.faces.end());
    const auto n = static_cast<index_t>(P.size());
    for (const auto& v : b.vertices) P.push_back(v + shift);
    for (const auto& f : b.faces) F.push_back({f[0] + n, f[1] + n, f[2] + n});
    return std::make_pair(P, F);
  };
  const auto s = mesh::make_icosphere<double>(1.0, 2);
  CHECK(mesh::count_self_intersections(s.vertices, s.faces) == 0);
  const auto [P1, F1] = as_arrays(s, s, Eigen::Vector3d(1.0, 0.2, 0.1));  // overlapping spheres
  std::vector<std::pair<index_t, index_t>> pairs;
  CHECK(mesh::count_self_intersections(P1, F1, &pairs) > 0);
  for (const auto& [f, g] : pairs) CHECK(((f < 320) != (g < 320)));  // always one face of each sphere
  const auto [P2, F2] = as_arrays(s, s, Eigen::Vector3d(2.5, 0, 0));  // apart
  CHECK(mesh::count_self_intersections(P2, F2) == 0);
}
