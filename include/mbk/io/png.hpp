#pragma once
// PNG read and write for 8-bit gray images (silhouette masks).
//
// Format facts (PNG specification, ISO/IEC 15948): an 8-byte signature, then chunks of
// {length (4 bytes, big-endian), type (4 ASCII letters), data, CRC-32 of type + data}. IHDR gives
// width, height, bit depth, colour type (0 gray, 2 RGB, 3 palette, 4 gray + alpha, 6 RGBA),
// compression 0, filter method 0 and interlace (0 none, 1 Adam7). The IDAT chunks concatenated
// are one zlib stream of scanlines, each prefixed by a filter byte (0 none, 1 sub, 2 up,
// 3 average, 4 Paeth) applied bytewise with the byte one pixel to the left (a), above (b) and
// above-left (c).
//
// The reader accepts every non-interlaced PNG: any colour type and bit depth is reduced to 8-bit
// gray (palette and RGB by the Rec. 601 luma 0.299 R + 0.587 G + 0.114 B, 16-bit by the high byte,
// alpha multiplied in, so a transparent pixel reads as background). The writer always writes
// colour type 0, bit depth 8, filter 0 on each row (masks compress well without filters).

#include <zlib.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/image.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/byte_order.hpp"

namespace mbk::io {

namespace png_detail {

inline constexpr std::array<unsigned char, 8> signature{0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};

inline std::uint32_t load_be32(const unsigned char* p) noexcept { return load_be<std::uint32_t>(reinterpret_cast<const char*>(p)); }

inline void append_be32(std::string& out, std::uint32_t v) { append_be(out, v); }

inline void append_chunk(std::string& out, std::string_view type, std::string_view data) {
  append_be32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t crc_start = out.size();
  out.append(type);
  out.append(data);
  const auto* bytes = reinterpret_cast<const Bytef*>(out.data() + crc_start);
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), bytes, static_cast<uInt>(out.size() - crc_start));
  append_be32(out, static_cast<std::uint32_t>(crc));
}

/// Paeth predictor (PNG specification, section 9.4).
inline unsigned char paeth(int a, int b, int c) noexcept {
  const int p = a + b - c;
  const int pa = p > a ? p - a : a - p;
  const int pb = p > b ? p - b : b - p;
  const int pc = p > c ? p - c : c - p;
  if (pa <= pb && pa <= pc) return static_cast<unsigned char>(a);
  if (pb <= pc) return static_cast<unsigned char>(b);
  return static_cast<unsigned char>(c);
}

struct header {
  std::uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0, interlace = 0;

  [[nodiscard]] int channels() const noexcept {
    switch (colour_type) {
      case 2: return 3;
      case 4: return 2;
      case 6: return 4;
      default: return 1;
    }
  }
  [[nodiscard]] std::size_t bits_per_pixel() const noexcept { return std::size_t(channels()) * std::size_t(bit_depth); }
  [[nodiscard]] std::size_t row_bytes() const noexcept { return (std::size_t(width) * bits_per_pixel() + 7) / 8; }
  /// Bytes between a byte and "the same byte of the pixel to the left" (at least 1).
  [[nodiscard]] std::size_t filter_stride() const noexcept { return (bits_per_pixel() + 7) / 8; }
};

inline bool valid_depth(int colour_type, int depth) noexcept {
  switch (colour_type) {
    case 0: return depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16;
    case 3: return depth == 1 || depth == 2 || depth == 4 || depth == 8;
    case 2:
    case 4:
    case 6: return depth == 8 || depth == 16;
    default: return false;
  }
}

/// Inverts the per-row filters in place; `raw` is height x (1 + row_bytes).
inline void unfilter(std::vector<unsigned char>& raw, const header& h, const std::string& source) {
  const std::size_t rb = h.row_bytes(), bpp = h.filter_stride();
  for (std::size_t y = 0; y < h.height; ++y) {
    unsigned char* row = raw.data() + y * (rb + 1);
    const unsigned char* prev = y > 0 ? raw.data() + (y - 1) * (rb + 1) + 1 : nullptr;
    const int type = row[0];
    unsigned char* cur = row + 1;
    for (std::size_t i = 0; i < rb; ++i) {
      const int a = i >= bpp ? cur[i - bpp] : 0;
      const int b = prev ? prev[i] : 0;
      const int c = (prev && i >= bpp) ? prev[i - bpp] : 0;
      int predictor = 0;
      switch (type) {
        case 0: predictor = 0; break;
        case 1: predictor = a; break;
        case 2: predictor = b; break;
        case 3: predictor = (a + b) / 2; break;
        case 4: predictor = paeth(a, b, c); break;
        default:
          throw parse_error(source, 0, "row " + std::to_string(y),
                            "unknown PNG filter type " + std::to_string(type) + " (expected 0..4)");
      }
      cur[i] = static_cast<unsigned char>(cur[i] + predictor);
    }
  }
}

/// Sample s (0-based) of a row with the header's bit depth, scaled to 0..255.
inline unsigned sample8(const unsigned char* row, std::size_t s, int depth) noexcept {
  switch (depth) {
    case 16: return row[2 * s];
    case 8: return row[s];
    default: {
      const std::size_t bit = s * std::size_t(depth);
      const unsigned v = (row[bit / 8] >> (8 - depth - int(bit % 8))) & ((1u << depth) - 1u);
      return v * 255u / ((1u << depth) - 1u);
    }
  }
}
/// Raw (unscaled) index for palette images.
inline unsigned palette_index(const unsigned char* row, std::size_t s, int depth) noexcept {
  if (depth == 8) return row[s];
  const std::size_t bit = s * std::size_t(depth);
  return (row[bit / 8] >> (8 - depth - int(bit % 8))) & ((1u << depth) - 1u);
}

inline unsigned char luma(unsigned r, unsigned g, unsigned b) noexcept {
  return static_cast<unsigned char>((299u * r + 587u * g + 114u * b + 500u) / 1000u);
}

}  // namespace png_detail

/// Decodes a PNG held in memory into an 8-bit gray image. `source` names the file in errors.
[[nodiscard]] inline gray_image parse_png(std::string_view bytes, const std::string& source = "") {
  using namespace png_detail;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  if (n < 8 || !std::equal(signature.begin(), signature.end(), p))
    throw parse_error(source, 0, "signature", "not a PNG file (expected the 8-byte PNG signature)");
  header h;
  bool have_header = false, have_end = false;
  std::vector<unsigned char> palette_gray;  // luma of each palette entry
  std::vector<unsigned char> palette_alpha;  // tRNS for palette images
  std::string compressed;
  std::size_t pos = 8;
  while (pos < n && !have_end) {
    if (n - pos < 12) throw parse_error(source, 0, "chunk at byte " + std::to_string(pos), "truncated chunk header");
    const std::uint32_t len = load_be32(p + pos);
    const std::string type(reinterpret_cast<const char*>(p + pos + 4), 4);
    if (len > n - pos - 12)
      throw parse_error(source, 0, type + " chunk at byte " + std::to_string(pos),
                        "truncated file: chunk length " + std::to_string(len) + " runs past the end of the file");
    const unsigned char* data = p + pos + 8;
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), p + pos + 4, static_cast<uInt>(len + 4));
    if (static_cast<std::uint32_t>(crc) != load_be32(data + len))
      throw parse_error(source, 0, type + " chunk at byte " + std::to_string(pos), "CRC mismatch (corrupt file)");
    if (type == "IHDR") {
      if (len != 13) throw parse_error(source, 0, "IHDR", "expected 13 bytes");
      h.width = load_be32(data);
      h.height = load_be32(data + 4);
      h.bit_depth = data[8];
      h.colour_type = data[9];
      h.interlace = data[12];
      if (h.width == 0 || h.height == 0 || h.width > (1u << 16) || h.height > (1u << 16))
        throw parse_error(source, 0, "IHDR", "image size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                                                 " (expected 1..65536 per side)");
      if (!valid_depth(h.colour_type, h.bit_depth))
        throw parse_error(source, 0, "IHDR", "colour type " + std::to_string(h.colour_type) + " with bit depth " +
                                                 std::to_string(h.bit_depth) + " is not a valid PNG combination");
      if (data[10] != 0 || data[11] != 0)
        throw parse_error(source, 0, "IHDR", "unknown compression or filter method (expected 0)");
      if (h.interlace != 0) throw parse_error(source, 0, "IHDR", "interlaced (Adam7) PNG is not supported; save it non-interlaced");
      have_header = true;
    } else if (!have_header) {
      throw parse_error(source, 0, type, "expected IHDR as the first chunk");
    } else if (type == "PLTE") {
      if (len % 3 != 0 || len == 0 || len > 768) throw parse_error(source, 0, "PLTE", "expected 1..256 RGB entries");
      for (std::uint32_t i = 0; i < len; i += 3) palette_gray.push_back(luma(data[i], data[i + 1], data[i + 2]));
    } else if (type == "tRNS" && h.colour_type == 3) {
      palette_alpha.assign(data, data + len);
    } else if (type == "IDAT") {
      compressed.append(reinterpret_cast<const char*>(data), len);
    } else if (type == "IEND") {
      have_end = true;
    } else if ((type[0] & 0x20) == 0) {
      throw parse_error(source, 0, type, "unknown critical chunk");
    }
    pos += std::size_t(len) + 12;
  }
  if (!have_header) throw parse_error(source, 0, "IHDR", "missing");
  if (!have_end) throw parse_error(source, 0, "IEND", "missing: the file is truncated");
  if (compressed.empty()) throw parse_error(source, 0, "IDAT", "missing (no image data)");
  if (h.colour_type == 3 && palette_gray.empty()) throw parse_error(source, 0, "PLTE", "missing for a palette image");

  const std::size_t rb = h.row_bytes();
  std::vector<unsigned char> raw(std::size_t(h.height) * (rb + 1));
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) throw io_error(source + ": zlib inflateInit failed");
  zs.next_in = reinterpret_cast<Bytef*>(compressed.data());
  zs.avail_in = static_cast<uInt>(compressed.size());
  zs.next_out = raw.data();
  zs.avail_out = static_cast<uInt>(raw.size());
  const int rc = inflate(&zs, Z_FINISH);
  const std::size_t produced = raw.size() - zs.avail_out;
  inflateEnd(&zs);
  if (rc != Z_STREAM_END || produced != raw.size())
    throw parse_error(source, 0, "IDAT",
                      "image data is truncated or corrupt (inflated " + std::to_string(produced) + " of " +
                          std::to_string(raw.size()) + " bytes)");
  unfilter(raw, h, source);

  gray_image img(index_t(h.width), index_t(h.height));
  const int ch = h.channels();
  for (std::size_t y = 0; y < h.height; ++y) {
    const unsigned char* row = raw.data() + y * (rb + 1) + 1;
    for (std::size_t x = 0; x < h.width; ++x) {
      unsigned g = 0, alpha = 255;
      const std::size_t s = x * std::size_t(ch);
      switch (h.colour_type) {
        case 0: g = sample8(row, s, h.bit_depth); break;
        case 2: g = luma(sample8(row, s, h.bit_depth), sample8(row, s + 1, h.bit_depth), sample8(row, s + 2, h.bit_depth)); break;
        case 3: {
          const unsigned i = palette_index(row, x, h.bit_depth);
          if (i >= palette_gray.size())
            throw parse_error(source, 0, "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")",
                              "palette index " + std::to_string(i) + " out of range");
          g = palette_gray[i];
          if (i < palette_alpha.size()) alpha = palette_alpha[i];
          break;
        }
        case 4: g = sample8(row, s, h.bit_depth); alpha = sample8(row, s + 1, h.bit_depth); break;
        case 6:
          g = luma(sample8(row, s, h.bit_depth), sample8(row, s + 1, h.bit_depth), sample8(row, s + 2, h.bit_depth));
          alpha = sample8(row, s + 3, h.bit_depth);
          break;
        default: break;
      }
      img(index_t(x), index_t(y)) = static_cast<std::uint8_t>((g * alpha + 127u) / 255u);
    }
  }
  return img;
}

[[nodiscard]] inline gray_image read_png(const std::filesystem::path& path) {
  return parse_png(read_file(path), path.string());
}

/// Encodes an 8-bit gray PNG (colour type 0, no interlace, filter 0 on every row).
[[nodiscard]] inline std::string format_png(const gray_image& img, int compression_level = 6) {
  using namespace png_detail;
  MBK_EXPECTS(img.width() > 0 && img.height() > 0, "image width", img.width(), "expected a non-empty image");
  std::string out(reinterpret_cast<const char*>(signature.data()), signature.size());
  std::string ihdr;
  append_be32(ihdr, static_cast<std::uint32_t>(img.width()));
  append_be32(ihdr, static_cast<std::uint32_t>(img.height()));
  ihdr.append({char(8), char(0), char(0), char(0), char(0)});
  append_chunk(out, "IHDR", ihdr);

  const auto w = static_cast<std::size_t>(img.width()), rows = static_cast<std::size_t>(img.height());
  std::vector<unsigned char> raw(rows * (w + 1), 0);
  for (std::size_t y = 0; y < rows; ++y)
    std::copy_n(img.pixels().data() + y * w, w, raw.data() + y * (w + 1) + 1);
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size, raw.data(), static_cast<uLong>(raw.size()),
                compression_level) != Z_OK)
    throw io_error("PNG: zlib compress2 failed");
  packed.resize(packed_size);
  append_chunk(out, "IDAT", packed);
  append_chunk(out, "IEND", {});
  return out;
}

inline void write_png(const std::filesystem::path& path, const gray_image& img) {
  write_file_atomically(path, format_png(img));
}

}  // namespace mbk::io
