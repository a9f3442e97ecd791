// PNG: decoding files written by an independent encoder (Pillow, every colour type and bit depth),
// every row filter, exact write -> read round trips, and clear errors on damaged files.
#include <catch2/catch.hpp>
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>

#include "mbk/io/png.hpp"
#include "reference/png_reference.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

namespace {

std::string as_bytes(const unsigned char* p, std::size_t n) { return {reinterpret_cast<const char*>(p), n}; }

// Independent forward filter (PNG specification section 9) used to build test files by hand.
unsigned char predict(int type, int a, int b, int c) {
  switch (type) {
    case 1: return static_cast<unsigned char>(a);
    case 2: return static_cast<unsigned char>(b);
    case 3: return static_cast<unsigned char>((a + b) / 2);
    case 4: {
      const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
      return static_cast<unsigned char>(pa <= pb && pa <= pc ? a : (pb <= pc ? b : c));
    }
    default: return 0;
  }
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string out;
  mbk::io::png_detail::append_chunk(out, type, data);
  return out;
}

// An 8-bit RGB PNG whose row y uses filter (y % 5): covers none, sub, up, average and Paeth.
std::string rgb_with_every_filter(const std::vector<unsigned char>& rgb, int w, int h) {
  std::string raw;
  const int rb = 3 * w;
  for (int y = 0; y < h; ++y) {
    const int type = y % 5;
    raw.push_back(static_cast<char>(type));
    for (int i = 0; i < rb; ++i) {
      const int a = i >= 3 ? rgb[std::size_t(y * rb + i - 3)] : 0;
      const int b = y > 0 ? rgb[std::size_t((y - 1) * rb + i)] : 0;
      const int c = (y > 0 && i >= 3) ? rgb[std::size_t((y - 1) * rb + i - 3)] : 0;
      raw.push_back(static_cast<char>(rgb[std::size_t(y * rb + i)] - predict(type, a, b, c)));
    }
  }
  uLongf n = compressBound(uLong(raw.size()));
  std::string z(n, '\0');
  REQUIRE(compress(reinterpret_cast<Bytef*>(z.data()), &n, reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size())) == Z_OK);
  z.resize(n);
  std::string ihdr;
  mbk::io::png_detail::append_be32(ihdr, std::uint32_t(w));
  mbk::io::png_detail::append_be32(ihdr, std::uint32_t(h));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);
  std::string out(reinterpret_cast<const char*>(mbk::io::png_detail::signature.data()), 8);
  // Split the image data over two IDAT chunks: the stream is their concatenation.
  out += chunk("IHDR", ihdr) + chunk("IDAT", z.substr(0, n / 2)) + chunk("tEXt", std::string("k\0v", 3)) +
         chunk("IDAT", z.substr(n / 2)) + chunk("IEND", "");
  return out;
}

}  // namespace

TEST_CASE("PNG files written by Pillow decode to the documented gray values", "[io][png]") {
  for (const auto& c : mbk_ref::png::png_cases) {
    CAPTURE(c.name);
    const mbk::gray_image img = mbk::io::parse_png(as_bytes(c.png, c.png_size), c.name);
    REQUIRE(img.width() == c.width);
    REQUIRE(img.height() == c.height);
    int mismatches = 0;
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) mismatches += img(x, y) != c.gray[y * c.width + x];
    CHECK(mismatches == 0);
  }
}

TEST_CASE("every PNG row filter (none, sub, up, average, Paeth) is inverted exactly", "[io][png]") {
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const int w = 17, h = 11;
  std::vector<unsigned char> rgb(std::size_t(3 * w * h));
  for (auto& v : rgb) v = static_cast<unsigned char>(rng() & 0xFFu);
  const mbk::gray_image img = mbk::io::parse_png(rgb_with_every_filter(rgb, w, h), "filters.png");
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto* p = &rgb[std::size_t(3 * (y * w + x))];
      const unsigned expect = (299u * p[0] + 587u * p[1] + 114u * p[2] + 500u) / 1000u;
      REQUIRE(img(x, y) == expect);
    }
}

TEST_CASE("write_png then read_png returns the same image, and the file is a valid PNG", "[io][png]") {
  const auto seed = GENERATE(take(3, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto w = mbk::index_t(1 + rng() % 300), h = mbk::index_t(1 + rng() % 200);
  mbk::gray_image img(w, h);
  for (auto& v : img.pixels()) v = (rng() % 4 == 0) ? 255 : static_cast<std::uint8_t>(rng() % 256);
  const auto dir = mbk::test::temp_dir("png");
  mbk::io::write_png(dir / "m.png", img);
  CHECK(mbk::io::read_png(dir / "m.png") == img);
  std::filesystem::remove_all(dir);
}

TEST_CASE("damaged PNG files raise parse_error naming the file and the problem", "[io][png]") {
  mbk::gray_image img(8, 5, 200);
  const std::string good = mbk::io::format_png(img);
  REQUIRE(mbk::io::parse_png(good, "ok.png") == img);

  CHECK_THROWS_WITH(mbk::io::parse_png("GIF89a....", "a.png"), Catch::StartsWith("a.png: signature"));
  CHECK_THROWS_WITH(mbk::io::parse_png(good.substr(0, 20), "t.png"), Catch::StartsWith("t.png") && Catch::Contains("truncated"));
  CHECK_THROWS_WITH(mbk::io::parse_png(good.substr(0, good.size() - 12), "noend.png"), Catch::Contains("noend.png"));
  std::string flipped = good;
  flipped[40] = static_cast<char>(flipped[40] ^ 0x55);  // inside IDAT: CRC must catch it
  CHECK_THROWS_WITH(mbk::io::parse_png(flipped, "crc.png"), Catch::Contains("crc.png") && Catch::Contains("CRC"));
  std::string huge = good;
  huge[8] = '\x7f';  // IHDR length
  CHECK_THROWS_WITH(mbk::io::parse_png(huge, "len.png"), Catch::Contains("runs past the end"));
  // IHDR with bit depth 3 (invalid) and a correct CRC.
  std::string ihdr;
  mbk::io::png_detail::append_be32(ihdr, 4);
  mbk::io::png_detail::append_be32(ihdr, 4);
  ihdr += std::string("\x03\x00\x00\x00\x00", 5);
  const std::string bad_depth = good.substr(0, 8) + chunk("IHDR", ihdr) + good.substr(33);
  CHECK_THROWS_WITH(mbk::io::parse_png(bad_depth, "d.png"), Catch::Contains("bit depth 3"));
  ihdr[12] = 1;  // Adam7
  ihdr[8] = 8;
  const std::string interlaced = good.substr(0, 8) + chunk("IHDR", ihdr) + good.substr(33);
  CHECK_THROWS_WITH(mbk::io::parse_png(interlaced, "i.png"), Catch::Contains("interlaced"));
  CHECK_THROWS_WITH(mbk::io::read_png("/nonexistent/mask.png"), Catch::Contains("/nonexistent/mask.png"));
}

TEST_CASE("the Pose2Sim demo's calibration PNGs decode (RGB photographs)", "[io][png][shared]") {
  MBK_REQUIRE_SHARED("pose2sim-demo/calibration-images/extrinsics/cam01_ext.png");
  for (int c = 1; c <= 4; ++c) {
    const auto path = mbk::test::shared_data_dir() / "pose2sim-demo/calibration-images/extrinsics" /
                      ("cam0" + std::to_string(c) + "_ext.png");
    const mbk::gray_image img = mbk::io::read_png(path);
    CAPTURE(path.string());
    CHECK(img.width() > 100);
    CHECK(img.height() > 100);
    // A photograph: not constant.
    const auto [lo, hi] = std::minmax_element(img.pixels().begin(), img.pixels().end());
    CHECK(int(*hi) - int(*lo) > 50);
  }
}
