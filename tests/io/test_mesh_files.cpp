// OBJ and PLY mesh files: exact round trips of written meshes, the PLY binary layout, OBJ faces
// in every index form, and malformed OBJ input reported with file, line and field.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include "mbk/io/mesh_obj.hpp"
#include "mbk/io/mesh_ply.hpp"
#include "support/temp_dir.hpp"

using namespace mbk;

namespace {
struct small_mesh {
  RowsX3<double> v;
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> f;
};
small_mesh random_mesh(std::mt19937& rng, index_t nv, index_t nf) {
  std::uniform_real_distribution<double> u(-10, 10);
  small_mesh m{RowsX3<double>(nv, 3), {}};
  for (index_t i = 0; i < m.v.size(); ++i) m.v.data()[i] = u(rng) * std::pow(10.0, static_cast<double>(static_cast<int>(rng() % 9) - 4));
  m.f.resize(nf, 3);
  for (index_t i = 0; i < m.f.size(); ++i) m.f.data()[i] = static_cast<std::int32_t>(rng() % static_cast<unsigned>(nv));
  return m;
}
}  // namespace

TEST_CASE("OBJ written by mbk reads back exactly", "[io][obj]") {
  // Property: format_obj prints the shortest exact text of each coordinate, so parse_obj
  // recovers the same doubles and faces; write_obj writes the same bytes atomically.
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto m = random_mesh(rng, 1 + static_cast<index_t>(rng() % 50), static_cast<index_t>(rng() % 80));
  const std::string text = io::format_obj(m.v, m.f, "a test mesh");
  const auto back = io::parse_obj(text, "mem.obj");
  CHECK(back.vertices == m.v);
  CHECK(back.faces() == m.f.rows());
  if (m.f.rows() > 0) CHECK(back.triangles() == m.f);
  const auto dir = mbk::test::temp_dir("obj");
  io::write_obj(dir / "m.obj", m.v, m.f, "a test mesh");
  CHECK(mbk::test::slurp(dir / "m.obj") == text);
  std::filesystem::remove_all(dir);
}

TEST_CASE("OBJ reader: polygons, groups, slash forms, negative indices, comments", "[io][obj]") {
  const std::string text =
      "# comment\r\nmtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "g first\ns off\nf 1/1/1 2/1/1 3/1/1 4/1/1\no second part\nf 1//1 3//1 4//1\nf -4 -3 -2  # relative\n"
      "usemtl skin\n";
  const auto m = io::parse_obj(text, "quad.obj");
  REQUIRE(m.vertices.rows() == 4);
  CHECK(m.vertices(2, 1) == 1.0);
  REQUIRE(m.faces() == 3);
  CHECK(m.face_size(0) == 4);
  REQUIRE(m.groups.size() == 2);
  CHECK(m.groups[0].name == "first");
  CHECK(m.groups[0].first_face == 0);
  CHECK(m.groups[0].last_face == 1);
  CHECK(m.groups[1].name == "second part");
  CHECK(m.groups[1].last_face == 3);
  CHECK(m.find_group("second part") == &m.groups[1]);
  CHECK(m.find_group("none") == nullptr);
  const auto t = m.triangles();
  REQUIRE(t.rows() == 4);  // the quad fans into two, then two triangles
  CHECK(t.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(t.row(1) == Eigen::RowVector3i(0, 2, 3));
  CHECK(t.row(3) == Eigen::RowVector3i(0, 1, 2));  // -4 -3 -2 of 4 vertices
}

TEST_CASE("OBJ reader rejects malformed input with file, line and field", "[io][obj]") {
  auto error_of = [](const std::string& text) -> std::string {
    try {
      (void)io::parse_obj(text, "bad.obj");
    } catch (const parse_error& e) {
      return e.what();
    }
    return "no error";
  };
  CHECK(error_of("v 0 0\n") == "bad.obj:1: v: expected three finite coordinates, got ''");
  CHECK(error_of("v 0 0 nan\n") == "bad.obj:1: v: expected three finite coordinates, got 'nan'");
  CHECK(error_of("v 0 0 x\n").find("bad.obj:1: v:") == 0);
  CHECK(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n") ==
        "bad.obj:4: f: vertex index 4 is outside the 3 vertices read so far");
  CHECK(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n") == "bad.obj:4: f: expected at least 3 corners, got 2");
  CHECK(error_of("v 0 0 0\nf 0 1 2\n").find("bad.obj:2: f: expected a vertex index") == 0);
  CHECK(error_of("v 0 0 0\nf -2 1 1\n").find("bad.obj:2: f: vertex index -2 is outside") == 0);
  CHECK(error_of("# nothing\n") == "bad.obj: v: no vertices");
  CHECK_THROWS_AS(io::read_obj("/nonexistent/file.obj"), mbk::io_error);
}

TEST_CASE("PLY binary and ASCII layouts", "[io][ply]") {
  // Reference: Turk's PLY format: header, then float32 x y z per vertex, then per face a uchar 3
  // and three little-endian int32.
  RowsX3<float> v(3, 3);
  v << 0.5f, -1.0f, 2.0f, 1, 2, 3, -0.25f, 0, 1e-3f;
  Eigen::Matrix<std::int32_t, 1, 3, Eigen::RowMajor> f(0, 2, 1);
  const std::string bin = io::format_ply(v, f, io::ply_encoding::binary_little_endian, "test");
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  REQUIRE(bin.substr(0, header.size()) == header);
  REQUIRE(bin.size() == header.size() + 9 * 4 + 1 + 3 * 4);
  float x;
  std::memcpy(&x, bin.data() + header.size() + 8 * 4, 4);
  CHECK(x == 1e-3f);
  CHECK(bin[header.size() + 36] == 3);
  std::int32_t i2;
  std::memcpy(&i2, bin.data() + header.size() + 37 + 4, 4);
  CHECK(i2 == 2);
  const std::string ascii = io::format_ply(v.cast<double>().eval(), f, io::ply_encoding::ascii);
  CHECK(ascii.find("property double x\n") != std::string::npos);
  CHECK(ascii.substr(ascii.find("end_header\n") + 11) == "0.5 -1 2\n1 2 3\n-0.25 0 0.0010000000474974513\n3 0 2 1\n");
  // Bad input: non-finite vertices and out-of-range faces are refused before anything is written.
  v(0, 0) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(io::format_ply(v, f), mbk::invalid_argument);
  v(0, 0) = 0;
  f(0, 2) = 3;
  CHECK_THROWS_AS(io::format_ply(v, f), mbk::invalid_argument);
  CHECK_THROWS_AS(io::format_obj(v, f), mbk::invalid_argument);
}
