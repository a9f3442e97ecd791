// NPY and NPZ: reading files written by NumPy (tests/reference/gen_npy.py), writing byte-for-byte
// what NumPy writes, round trips over random arrays, and a clear parse_error for every malformed
// or unsupported file (never a crash, never silent garbage).
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include "mbk/io/npy.hpp"
#include "mbk/io/npz.hpp"
#include "formats_support.hpp"
#include "reference/npy_reference.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"
#include "zip_builder.hpp"

namespace ref = mbk::test::npy_ref;
using mbk::any_ndarray;
using mbk::element_type;
using mbk::index_t;
using mbk::ndarray;
using mbk::test::parse_failure;

namespace {

template <std::size_t N>
std::string bytes(const unsigned char (&a)[N]) {
  return std::string(reinterpret_cast<const char*>(a), N);
}

/// Bitwise equality of values, so that NaN == NaN and -0.0 != 0.0.
template <class U, class T, std::size_t N>
bool same_bits(std::span<U> got, const T (&expected)[N]) {
  static_assert(std::is_same_v<std::remove_const_t<U>, T>);
  if (got.size() != N) return false;
  return std::memcmp(got.data(), expected, sizeof(T) * N) == 0;
}

std::vector<index_t> to_shape(std::span<const long> s) { return {s.begin(), s.end()}; }

}  // namespace

TEST_CASE("NPY files written by NumPy read back with their dtype, shape and exact values", "[npy]") {
  SECTION("float64 (2, 3) with NaN, -0.0 and a subnormal") {
    const any_ndarray a = mbk::io::parse_npy(bytes(ref::f64_2x3), "f64.npy");
    CHECK(a.type() == element_type::float64);
    CHECK(a.shape() == to_shape(ref::f64_2x3_shape));
    CHECK(same_bits(a.get<double>().data(), ref::f64_2x3_values));
  }
  SECTION("float32 (4,) with +inf") {
    const any_ndarray a = mbk::io::parse_npy(bytes(ref::f32_4), "f32.npy");
    CHECK(a.type() == element_type::float32);
    CHECK(a.shape() == std::vector<index_t>{4});
    CHECK(same_bits(a.get<float>().data(), ref::f32_4_values));
  }
  SECTION("int32 (2, 2, 2) with INT32_MIN") {
    const any_ndarray a = mbk::io::parse_npy(bytes(ref::i32_2x2x2), "i32.npy");
    CHECK(a.type() == element_type::int32);
    CHECK(a.shape() == to_shape(ref::i32_2x2x2_shape));
    CHECK(same_bits(a.get<std::int32_t>().data(), ref::i32_2x2x2_values));
  }
  SECTION("rank-0 int64 holding INT64_MIN") {
    const any_ndarray a = mbk::io::parse_npy(bytes(ref::i64_scalar), "i64.npy");
    CHECK(a.type() == element_type::int64);
    CHECK(a.rank() == 0);
    CHECK(same_bits(a.get<std::int64_t>().data(), ref::i64_scalar_values));
  }
  SECTION("empty (0, 3)") {
    const any_ndarray a = mbk::io::parse_npy(bytes(ref::f64_empty_0x3), "empty.npy");
    CHECK(a.shape() == std::vector<index_t>{0, 3});
    CHECK(a.size() == 0);
  }
  SECTION("format versions 2.0 and 3.0") {
    for (const std::string& file : {bytes(ref::f64_3x2_v2), bytes(ref::f64_3x2_v3)}) {
      const any_ndarray a = mbk::io::parse_npy(file, "v2.npy");
      CHECK(a.shape() == std::vector<index_t>{3, 2});
      CHECK(same_bits(a.get<double>().data(), ref::f64_3x2_values));
    }
  }
}

TEST_CASE("format_npy writes the bytes np.save writes", "[npy]") {
  // Reading then writing a NumPy file must reproduce it exactly (header text, padding, data).
  for (const std::string& file : {bytes(ref::f64_2x3), bytes(ref::f32_4), bytes(ref::i32_2x2x2), bytes(ref::i64_scalar),
                                  bytes(ref::i64_5), bytes(ref::f64_empty_0x3)}) {
    const any_ndarray a = mbk::io::parse_npy(file, "ref.npy");
    const std::string written = a.visit([](const auto& arr) { return mbk::io::format_npy(arr); });
    CHECK(written == file);
  }
}

TEST_CASE("write_npy then read_npy returns the same array, for random shapes and types", "[npy][property]") {
  const auto seed = GENERATE(take(30, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto dir = mbk::test::temp_dir("npy");
  std::vector<index_t> shape(std::uniform_int_distribution<int>(0, 4)(rng));
  for (auto& d : shape) d = std::uniform_int_distribution<index_t>(0, 5)(rng);
  auto check = [&]<class T>(T) {
    ndarray<T> a(shape);
    for (auto& v : a.data()) {
      if constexpr (std::is_floating_point_v<T>) v = static_cast<T>(std::normal_distribution<double>(0, 1e3)(rng));
      else v = static_cast<T>(std::uniform_int_distribution<std::int64_t>(std::numeric_limits<T>::min(),
                                                                           std::numeric_limits<T>::max())(rng));
    }
    mbk::io::write_npy(dir / "a.npy", a);
    const any_ndarray back = mbk::io::read_npy(dir / "a.npy");
    REQUIRE(back.holds<T>());
    CHECK(back.get<T>() == a);
  };
  switch (rng() % 4) {
    case 0: check(float{}); break;
    case 1: check(double{}); break;
    case 2: check(std::int32_t{}); break;
    default: check(std::int64_t{}); break;
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("read_npy reads a file in place to exactly what parse_npy makes of its bytes", "[npy]") {
  // read_npy takes another route than parse_npy (pread of the header, then of the data straight
  // into the array): both must agree bit for bit, also for a header longer than its first read
  // (4096 bytes) and for unsynced writes.
  const auto dir = mbk::test::temp_dir("npy_file");
  auto same = [](const any_ndarray& a, const any_ndarray& b) {
    if (a.type() != b.type() || a.shape() != b.shape()) return false;
    return a.visit([&](const auto& x) {
      using T = typename std::decay_t<decltype(x)>::value_type;
      const auto y = b.get<T>().data();
      return std::memcmp(x.data().data(), y.data(), y.size_bytes()) == 0;
    });
  };
  std::string long_header("\x93NUMPY\x02\x00", 8);
  {
    std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }";
    dict.append(5000 - dict.size() - 12 - 1, ' ');
    dict += '\n';
    const auto n = static_cast<std::uint32_t>(dict.size());
    for (int i = 0; i < 4; ++i) long_header += static_cast<char>((n >> (8 * i)) & 0xFF);
    long_header += dict;
    long_header += std::string(reinterpret_cast<const char*>(ref::f64_3x2_values), sizeof(ref::f64_3x2_values));
  }
  for (const std::string& file : {bytes(ref::f64_2x3), bytes(ref::f32_4), bytes(ref::i32_2x2x2), bytes(ref::i64_scalar),
                                  bytes(ref::f64_empty_0x3), bytes(ref::f64_3x2_v2), bytes(ref::f64_3x2_v3),
                                  long_header}) {
    CAPTURE(file.size());
    mbk::io::write_file_atomically(dir / "f.npy", file, mbk::io::durability::unsynced);
    const any_ndarray parsed = mbk::io::parse_npy(file, "f.npy");
    CHECK(same(mbk::io::read_npy(dir / "f.npy"), parsed));
  }
  SECTION("a long header is read whole") {
    mbk::io::write_file_atomically(dir / "long.npy", long_header);
    const any_ndarray a = mbk::io::read_npy(dir / "long.npy");
    CHECK(a.shape() == std::vector<index_t>{3, 2});
    CHECK(same_bits(a.get<double>().data(), ref::f64_3x2_values));
  }
  SECTION("every truncated file on disk is a parse_error naming the file") {
    const std::string good = bytes(ref::f64_2x3);
    for (std::size_t n = 0; n < good.size(); ++n) {
      CAPTURE(n);
      mbk::io::write_file_atomically(dir / "cut.npy", good.substr(0, n), mbk::io::durability::unsynced);
      CHECK(parse_failure([&] { (void)mbk::io::read_npy(dir / "cut.npy"); }).file() == (dir / "cut.npy").string());
    }
  }
  SECTION("a folder or a missing file is an io_error") {
    CHECK_THROWS_AS(mbk::io::read_npy(dir), mbk::io_error);
    CHECK_THROWS_AS(mbk::io::read_npy(dir / "absent.npy"), mbk::io_error);
  }
  SECTION("unsynced writes round-trip like synced ones") {
    ndarray<double> a = ndarray<double>::uninitialized({7, 3});
    for (std::size_t i = 0; i < a.data().size(); ++i) a.data()[i] = 0.5 * static_cast<double>(i) - 3;
    mbk::io::write_npy(dir / "u.npy", a, mbk::io::durability::unsynced);
    CHECK(mbk::io::read_npy(dir / "u.npy").get<double>() == a);
    CHECK(mbk::io::format_npy(a) == mbk::io::read_file(dir / "u.npy"));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("unsupported NPY files raise parse_error naming the field", "[npy][bad-input]") {
  struct bad_case {
    std::string name, file, field, message;
  };
  const std::vector<bad_case> cases = {
      {"Fortran order", bytes(ref::fortran_2x3), "fortran_order", "C order"},
      {"big-endian float64", bytes(ref::big_endian_f8), "descr", "'>f8'"},
      {"unicode strings", bytes(ref::unicode_u3), "descr", "'<U3'"},
      {"bool", bytes(ref::bool_b1), "descr", "'|b1'"},
      {"float16", bytes(ref::half_f2), "descr", "'<f2'"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.name);
    const auto e = parse_failure([&] { (void)mbk::io::parse_npy(c.file, "x.npy"); });
    CHECK(e.file() == "x.npy");
    CHECK(e.field() == c.field);
    CHECK_THAT(e.message(), Catch::Contains(c.message));
  }
}

TEST_CASE("malformed NPY bytes raise parse_error: bad magic, version, header, data length", "[npy][bad-input]") {
  const std::string good = bytes(ref::f64_2x3);
  SECTION("every truncation") {
    // A file cut at any byte is rejected (the data length no longer matches the shape).
    for (std::size_t n = 0; n < good.size(); ++n) {
      CAPTURE(n);
      CHECK_THROWS_AS(mbk::io::parse_npy(good.substr(0, n), "cut.npy"), mbk::parse_error);
    }
  }
  SECTION("a trailing byte") {
    const auto e = parse_failure([&] { (void)mbk::io::parse_npy(good + "x", "long.npy"); });
    CHECK(e.field() == "data");
    CHECK_THAT(e.message(), Catch::Contains("expected 6 x 8 bytes"));
  }
  SECTION("bad magic") {
    std::string f = good;
    f[1] = 'X';
    CHECK(parse_failure([&] { (void)mbk::io::parse_npy(f, "m.npy"); }).field() == "magic");
  }
  SECTION("unknown version") {
    std::string f = good;
    f[6] = 4;
    CHECK_THAT(parse_failure([&] { (void)mbk::io::parse_npy(f, "v.npy"); }).message(), Catch::Contains("4.0"));
  }
  SECTION("header dict variants") {
    auto with_header = [](const std::string& dict, std::size_t data_bytes) {
      std::string f("\x93NUMPY\x01\x00", 8);
      const std::string h = dict + "\n";
      f += static_cast<char>(h.size() & 0xFF);
      f += static_cast<char>(h.size() >> 8);
      return f + h + std::string(data_bytes, '\0');
    };
    // What NumPy accepts: any key order, double quotes, no trailing comma, Python 2 longs.
    CHECK(mbk::io::parse_npy(with_header(R"({"shape": (2L, 1L), "fortran_order": False, "descr": "<i4"})", 8), "ok")
              .shape() == std::vector<index_t>{2, 1});
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"{'descr': '<f8', 'fortran_order': False}", "missing key 'shape'"},
        {"{'descr': '<f8', 'fortran_order': False, 'shape': (2,), 'extra': 1}", "unexpected key 'extra'"},
        {"{'descr': '<f8', 'fortran_order': False, 'shape': (2)}", "expected a tuple"},
        {"{'descr': '<f8', 'fortran_order': False, 'shape': (-2,)}", "non-negative integer"},
        {"{'descr': '<f8', 'fortran_order': maybe, 'shape': (2,)}", "True or False"},
        {"{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (2,)}", "structured"},
        {"{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999, 99999999999, 99999999999)}", "overflows"},
        {"{'descr': '<f8', 'fortran_order': False, 'shape': (2,)} junk", "after the closing"},
        {"{'descr': '<f8' 'fortran_order': False, 'shape': (2,)}", "expected ',' or '}'"},
        {"{'descr: '<f8', 'fortran_order': False, 'shape': (2,)}", "expected ':'"},
    };
    for (const auto& [dict, message] : bad) {
      CAPTURE(dict);
      CHECK_THAT(parse_failure([&] { (void)mbk::io::parse_npy(with_header(dict, 16), "h.npy"); }).message(),
                 Catch::Contains(message));
    }
  }
}

TEST_CASE("NPZ archives from np.savez and np.savez_compressed read member by member", "[npz]") {
  for (const std::string& file : {bytes(ref::npz_stored), bytes(ref::npz_deflated)}) {
    const mbk::io::npz_file npz(file, "arrays.npz");
    CHECK(npz.names() == std::vector<std::string>{"a", "b"});
    CHECK(npz.contains("a"));
    CHECK(npz.contains("b.npy"));
    CHECK(same_bits(npz.read_as<double>("a").data(), ref::f64_2x3_values));
    CHECK(same_bits(npz.read_as<std::int32_t>("b").data(), ref::i32_2x2x2_values));
    const auto all = npz.read_all();
    REQUIRE(all.size() == 2);
    CHECK(all.at("b").shape() == to_shape(ref::i32_2x2x2_shape));
    // Asking for the wrong element type names the member and both types.
    CHECK_THROWS_WITH(npz.read_as<float>("a"), Catch::Contains("holds float64, expected float32"));
    CHECK_THROWS_WITH(npz.read("c"), Catch::Contains("no such array; the archive holds: a, b"));
  }
}

TEST_CASE("an NPZ member with an unsupported dtype fails alone, naming archive and member", "[npz][bad-input]") {
  const mbk::io::npz_file npz(bytes(ref::npz_mixed), "mixed.npz");
  CHECK(same_bits(npz.read_as<float>("good").data(), ref::f32_4_values));
  const auto e = parse_failure([&] { (void)npz.read("text"); });
  CHECK(e.file() == "mixed.npz[text.npy]");
  CHECK(e.field() == "descr");
  CHECK_THROWS_AS(npz.read_all(), mbk::parse_error);
}

TEST_CASE("corrupt or truncated NPZ archives raise parse_error", "[npz][bad-input]") {
  for (const std::string& good : {bytes(ref::npz_stored), bytes(ref::npz_deflated)}) {
    SECTION("every truncation") {
      // Cutting the archive anywhere loses the end record (or, past it, nothing: then reading
      // every member still has to succeed or fail cleanly).
      for (std::size_t n = 0; n < good.size(); ++n) {
        CAPTURE(n);
        try {
          const mbk::io::npz_file npz(good.substr(0, n), "cut.npz");
          (void)npz.read_all();
          FAIL("a truncated archive was accepted");
        } catch (const mbk::parse_error&) {
        }
      }
    }
    SECTION("every single-byte corruption of the member data is detected or harmless") {
      // Flipping any byte either raises parse_error or (in unused header fields such as times,
      // versions and attributes) leaves the arrays intact: never wrong values.
      const auto expected = mbk::io::npz_file(good, "ok.npz").read_all();
      for (std::size_t i = 0; i < good.size(); ++i) {
        CAPTURE(i);
        std::string f = good;
        f[i] = static_cast<char>(f[i] ^ 0x5A);
        try {
          const auto got = mbk::io::npz_file(f, "flip.npz").read_all();
          CHECK(got.size() == expected.size());
          for (const auto& [name, arr] : expected) {
            const auto it = got.find(name);
            REQUIRE(it != got.end());
            CHECK(it->second.type() == arr.type());
            CHECK(it->second.shape() == arr.shape());
            // NaN compares unequal to itself, so compare the bytes of the values.
            const bool same = it->second.visit([&](const auto& g) {
              using T = typename std::decay_t<decltype(g)>::value_type;
              const auto& w = arr.get<T>();
              return std::memcmp(g.data().data(), w.data().data(), g.data().size_bytes()) == 0;
            });
            CHECK(same);
          }
        } catch (const mbk::parse_error&) {
        }
      }
    }
  }
}

TEST_CASE("ZIP64 end records and extra fields are followed", "[npz]") {
  // np.savez writes ZIP64 extra fields in local headers; archives above 65535 members or 4 GiB
  // use ZIP64 end records and central-directory extras, built here by a small test writer.
  const std::string member = bytes(ref::f64_2x3);
  for (bool zip64 : {false, true}) {
    CAPTURE(zip64);
    const std::string zip = mbk::test::make_stored_zip({{"x.npy", member}, {"y.npy", bytes(ref::i64_5)}}, zip64);
    const mbk::io::npz_file npz(zip, "z.npz");
    CHECK(same_bits(npz.read_as<double>("x").data(), ref::f64_2x3_values));
    CHECK(same_bits(npz.read_as<std::int64_t>("y").data(), ref::i64_5_values));
  }
}

TEST_CASE("ZIP features npz does not support are reported, not misread", "[npz][bad-input]") {
  std::string zip = mbk::test::make_stored_zip({{"x.npy", bytes(ref::f64_2x3)}}, false);
  SECTION("unknown compression method") {
    mbk::test::patch_method(zip, 12);  // bzip2
    CHECK_THROWS_WITH(mbk::io::npz_file(zip, "m.npz").read("x"), Catch::Contains("compression method 12"));
  }
  SECTION("encryption") {
    mbk::test::patch_flags(zip, 1);
    CHECK_THROWS_WITH(mbk::io::npz_file(zip, "e.npz").read("x"), Catch::Contains("encrypted"));
  }
  SECTION("not a zip at all") {
    CHECK_THROWS_WITH(mbk::io::npz_file(bytes(ref::f64_2x3), "n.npz"), Catch::Contains("not a ZIP archive"));
  }
}

TEST_CASE("the OpenCap augmenter's normalisation .npy files read exactly", "[npy][shared]") {
  MBK_REQUIRE_SHARED("opencap-augmenter/keras/v0.3_lower/mean.npy");
  const auto base = mbk::test::shared_path("opencap-augmenter/keras");
  const any_ndarray lower = mbk::io::read_npy(base / "v0.3_lower/mean.npy");
  CHECK(lower.shape() == to_shape(ref::opencap_lower_mean_shape));
  CHECK(same_bits(lower.get<double>().data(), ref::opencap_lower_mean));
  const any_ndarray upper = mbk::io::read_npy(base / "v0.3_upper/mean.npy");
  CHECK(same_bits(upper.get<double>().data(), ref::opencap_upper_mean));
  // The same bytes are shipped with the ONNX export.
  CHECK(mbk::io::read_npy(mbk::test::shared_path("opencap-augmenter/onnx/v0.3_lower/mean.npy")) == lower);
}
