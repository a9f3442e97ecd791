#pragma once
// NumPy .npy files: read (format versions 1.0, 2.0 and 3.0; little-endian float32, float64,
// int32, int64, and uint32 widened exactly to int64; C order) into mbk::any_ndarray, and write ndarray<T> byte-for-byte as NumPy 1.24's
// np.save does.
//
// Format facts (numpy/lib/format.py, "NPY format"): the 6-byte magic "\x93NUMPY", a major and a
// minor version byte, the header length (uint16 little-endian for 1.0, uint32 for 2.0 and 3.0),
// then the header: a Python dict literal {'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }
// padded with spaces and ended by '\n' so that the data starts on a multiple of 64 bytes; then the
// raw elements. 3.0 differs from 2.0 only in allowing a UTF-8 header.
//
// Bad input (not NPY, truncated, unsupported dtype, Fortran order, wrong data length) throws
// mbk::parse_error naming the source and the header field.

#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/ndarray.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/byte_order.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mbk::io {

namespace detail::npy {

inline constexpr std::string_view magic{"\x93NUMPY", 6};
inline constexpr std::size_t array_align = 64;        // data offset alignment of NumPy >= 1.14
inline constexpr std::size_t growth_axis_digits = 21;  // NumPy's spare header space (GROWTH_AXIS_MAX_DIGITS)

struct header {
  element_type type = element_type::float64;
  std::vector<index_t> shape;
  bool uint32_on_disk = false;  ///< '<u4' data, read into int64 (exact)
};

/// NumPy's dtype string of an element type (little-endian).
[[nodiscard]] constexpr std::string_view descr_of(element_type t) noexcept {
  switch (t) {
    case element_type::float32: return "<f4";
    case element_type::float64: return "<f8";
    case element_type::int32: return "<i4";
    case element_type::int64: return "<i8";
  }
  return "";
}

/// Parser of the header dict literal. Accepts what np.save writes (any key order, either quote,
/// a trailing comma, Python 2 "3L" integers) and nothing that needs Python to evaluate.
class header_parser {
 public:
  header_parser(std::string_view text, std::string source) : s_(text), source_(std::move(source)) {}

  [[nodiscard]] header parse() {
    header h;
    bool have_descr = false, have_order = false, have_shape = false;
    expect('{', "header");
    skip_ws();
    while (peek() != '}') {
      const std::string key = string_literal("header");
      expect(':', key);
      if (key == "descr") {
        h.type = dtype(key, h.uint32_on_disk);
        have_descr = true;
      } else if (key == "fortran_order") {
        if (boolean(key)) fail(key, "Fortran-order arrays are not supported; expected C order (fortran_order False)");
        have_order = true;
      } else if (key == "shape") {
        h.shape = shape(key);
        have_shape = true;
      } else {
        fail("header", "unexpected key '" + key + "'; expected only 'descr', 'fortran_order' and 'shape'");
      }
      skip_ws();
      if (peek() == ',') {
        ++pos_;
        skip_ws();
      } else if (peek() != '}') {
        fail(key, "expected ',' or '}' after the value");
      }
    }
    ++pos_;
    skip_ws();
    if (pos_ != s_.size()) fail("header", "unexpected text after the closing '}'");
    if (!have_descr || !have_order || !have_shape)
      fail("header", std::string("missing key '") + (!have_descr ? "descr" : !have_order ? "fortran_order" : "shape") + "'");
    return h;
  }

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw parse_error(source_, 0, field, message);
  }
  [[nodiscard]] char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skip_ws() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r')) ++pos_;
  }
  void expect(char c, const std::string& field) {
    skip_ws();
    if (peek() != c) fail(field, std::string("expected '") + c + "' in the header dict");
    ++pos_;
  }
  [[nodiscard]] std::string string_literal(const std::string& field) {
    skip_ws();
    const char q = peek();
    if (q != '\'' && q != '"') fail(field, "expected a quoted string");
    const auto end = s_.find(q, pos_ + 1);
    if (end == std::string_view::npos) fail(field, "unterminated string");
    std::string out(s_.substr(pos_ + 1, end - pos_ - 1));
    if (out.find('\\') != std::string::npos) fail(field, "escape sequences are not supported in header strings");
    pos_ = end + 1;
    return out;
  }
  [[nodiscard]] element_type dtype(const std::string& field, bool& uint32_on_disk) {
    skip_ws();
    if (peek() != '\'' && peek() != '"')
      fail(field, "unsupported dtype (structured or nested); expected one of <f4, <f8, <i4, <i8");
    const std::string d = string_literal(field);
    if (d == "<u4") {  // SMPL-family files store faces and kintree tables as uint32
      uint32_on_disk = true;
      return element_type::int64;
    }
    for (element_type t : {element_type::float32, element_type::float64, element_type::int32, element_type::int64})
      if (d == descr_of(t)) return t;
    fail(field, "unsupported dtype '" + d +
                    "'; expected one of <f4, <f8, <i4, <i8 (little-endian float32, float64, int32, int64)");
  }
  [[nodiscard]] bool boolean(const std::string& field) {
    skip_ws();
    if (s_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (s_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    fail(field, "expected True or False");
  }
  [[nodiscard]] std::vector<index_t> shape(const std::string& field) {
    std::vector<index_t> dims;
    std::size_t commas = 0;
    expect('(', field);
    skip_ws();
    while (peek() != ')') {
      const std::size_t start = pos_;
      index_t v = 0;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') {
        const int digit = s_[pos_] - '0';
        if (v > (std::numeric_limits<index_t>::max() - digit) / 10) fail(field, "extent too large");
        v = v * 10 + digit;
        ++pos_;
      }
      if (pos_ == start) fail(field, "expected a non-negative integer extent");
      if (peek() == 'L') ++pos_;  // Python 2 long literal
      dims.push_back(v);
      skip_ws();
      if (peek() == ',') {
        ++pos_;
        ++commas;
        skip_ws();
      } else if (peek() != ')') {
        fail(field, "expected ',' or ')' in the shape tuple");
      }
    }
    ++pos_;
    if (dims.size() == 1 && commas == 0) fail(field, "expected a tuple: (n,) for one axis, not (n)");
    if (shape_product(dims) < 0) fail(field, "the product of the extents overflows");
    return dims;
  }

  std::string_view s_;
  std::string source_;
  std::size_t pos_ = 0;
};

/// Text of a shape as Python's repr of a tuple: (), (3,), (3, 4).
[[nodiscard]] inline std::string shape_repr(const std::vector<index_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

/// Where the parts of an .npy file are: the header dict, the data, and what the data holds.
struct layout {
  header h;
  std::size_t data_offset = 0;  ///< bytes before the first element
  std::size_t count = 0;        ///< elements
  std::size_t item = 0;         ///< bytes per element on disk
};

/// Bytes before the header dict (magic, version, length) and the dict's length, from the first
/// bytes of a file (at least 12 of them, or all of a shorter file).
[[nodiscard]] inline std::pair<std::size_t, std::size_t> header_extent(std::string_view head, const std::string& source) {
  if (head.size() < magic.size() + 2 || head.substr(0, magic.size()) != magic)
    throw parse_error(source, 0, "magic", "not an NPY file: expected the magic string \\x93NUMPY");
  const auto major = static_cast<unsigned char>(head[6]);
  const auto minor = static_cast<unsigned char>(head[7]);
  if (!((major == 1 || major == 2 || major == 3) && minor == 0))
    throw parse_error(source, 0, "version",
                      "unsupported NPY format version " + std::to_string(major) + "." + std::to_string(minor) +
                          "; expected 1.0, 2.0 or 3.0");
  const std::size_t length_bytes = major == 1 ? 2 : 4;
  const std::size_t prefix = magic.size() + 2 + length_bytes;
  if (head.size() < prefix) throw parse_error(source, 0, "header", "truncated before the header length");
  const std::size_t header_len =
      major == 1 ? load_le<std::uint16_t>(head.data() + 8) : load_le<std::uint32_t>(head.data() + 8);
  return {prefix, header_len};
}

/// The layout of a file of `file_size` bytes whose first bytes `head` hold at least the whole
/// header; parse_error when the data length does not match the header's shape and dtype.
[[nodiscard]] inline layout parse_layout(std::string_view head, std::size_t file_size, const std::string& source) {
  const auto [prefix, header_len] = header_extent(head, source);
  if (header_len > file_size - prefix)
    throw parse_error(source, 0, "header",
                      "truncated: the header declares " + std::to_string(header_len) + " bytes, " +
                          std::to_string(file_size - prefix) + " remain");
  layout l;
  l.h = header_parser(head.substr(prefix, header_len), source).parse();
  l.data_offset = prefix + header_len;
  l.count = static_cast<std::size_t>(shape_product(l.h.shape));
  l.item = l.h.uint32_on_disk ? 4 : size_of(l.h.type);
  const std::size_t payload = file_size - l.data_offset;
  if (l.count > std::numeric_limits<std::size_t>::max() / l.item || payload != l.count * l.item)
    throw parse_error(source, 0, "data",
                      "expected " + std::to_string(l.count) + " x " + std::to_string(l.item) + " bytes for shape " +
                          shape_repr(l.h.shape) + " of " + std::string(to_string(l.h.type)) + ", found " +
                          std::to_string(payload));
  return l;
}

/// The array of layout `l`; fill(bytes) must write all of `bytes` with the file's data (on a
/// little-endian host it writes straight into the array: no zero-fill, no intermediate copy).
template <class Fill>
[[nodiscard]] any_ndarray make_array(const layout& l, Fill&& fill) {
  auto filled = [&]<class T>(T) -> any_ndarray {
    ndarray<T> a = ndarray<T>::uninitialized(l.h.shape);
    const std::span<T> dst = a.data();
    if constexpr (std::endian::native == std::endian::little) {
      fill(std::span<char>(reinterpret_cast<char*>(dst.data()), dst.size_bytes()));
    } else {
      std::vector<char> raw(dst.size_bytes());
      fill(std::span<char>(raw));
      for (std::size_t i = 0; i < dst.size(); ++i) dst[i] = load_le<T>(raw.data() + i * sizeof(T));
    }
    return a;
  };
  if (l.h.uint32_on_disk) {
    std::vector<char> raw(l.count * 4);
    fill(std::span<char>(raw));
    ndarray<std::int64_t> a = ndarray<std::int64_t>::uninitialized(l.h.shape);
    for (std::size_t i = 0; i < l.count; ++i) a.data()[i] = load_le<std::uint32_t>(raw.data() + 4 * i);
    return a;
  }
  switch (l.h.type) {
    case element_type::float32: return filled(float{});
    case element_type::float64: return filled(double{});
    case element_type::int32: return filled(std::int32_t{});
    case element_type::int64: return filled(std::int64_t{});
  }
  throw invalid_argument("npy: unknown element type");
}

}  // namespace detail::npy

/// Parses the bytes of an .npy file; `source` names it in errors (a path, or "a.npz[x.npy]").
[[nodiscard]] inline any_ndarray parse_npy(std::string_view bytes, const std::string& source) {
  namespace d = detail::npy;
  const d::layout l = d::parse_layout(bytes, bytes.size(), source);
  return d::make_array(l, [&](std::span<char> dst) {
    if (!dst.empty()) std::memcpy(dst.data(), bytes.data() + l.data_offset, dst.size());
  });
}

/// Reads an .npy file. Throws mbk::io_error when it cannot be read, mbk::parse_error when it is
/// not a supported NPY file.
///
/// A regular file is read in place: its header with one pread(2), then the data with pread(2)
/// straight into the new array's uninitialised storage (no mapping, no zero-fill, no copy). The
/// size comes from fstat; a file that changes length while it is read is an io_error. Anything
/// else (a pipe, /proc) is read whole first (read_file_bytes) and parsed.
[[nodiscard]] inline any_ndarray read_npy(const std::filesystem::path& path) {
  namespace d = detail::npy;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw io_error(path.string() + ": cannot open for reading: " + std::strerror(errno));
  struct closer {
    int fd;
    ~closer() { ::close(fd); }
  } const guard{fd};
  struct ::stat st {};
  if (::fstat(fd, &st) != 0) throw io_error(path.string() + ": cannot read: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw io_error(path.string() + ": is a directory, expected a file");
  if (!S_ISREG(st.st_mode)) return parse_npy(read_file_bytes(path).view(), path.string());
  const auto size = static_cast<std::size_t>(st.st_size);
  // pread_all(dst, offset): all of dst from the file at offset; false at a premature end.
  auto pread_all = [&](std::span<char> dst, std::size_t offset) {
    while (!dst.empty()) {
      const ssize_t n = ::pread(fd, dst.data(), dst.size(), static_cast<off_t>(offset));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw io_error(path.string() + ": read error: " + std::strerror(errno));
      if (n == 0) return false;
      dst = dst.subspan(static_cast<std::size_t>(n));
      offset += static_cast<std::size_t>(n);
    }
    return true;
  };
  auto changed = [&] { return io_error(path.string() + ": the file changed size while it was read"); };
  // np.save's headers are 128 bytes or a little more; one pread usually covers them.
  std::string head(std::min<std::size_t>(size, 4096), '\0');
  if (!pread_all(head, 0)) throw changed();
  const auto [prefix, header_len] = d::header_extent(head, path.string());
  if (prefix + header_len > head.size() && header_len <= size - prefix) {
    head.resize(prefix + header_len);
    if (!pread_all(std::span<char>(head).subspan(4096), 4096)) throw changed();
  }
  const d::layout l = d::parse_layout(head, size, path.string());
  return d::make_array(l, [&](std::span<char> dst) {
    if (!pread_all(dst, l.data_offset)) throw changed();
  });
}

/// The header np.save (NumPy 1.24) writes for `a` (magic, version, length, dictionary, padding):
/// format 1.0 unless the header needs 2.0.
template <ndarray_element T>
[[nodiscard]] std::string format_npy_header(const ndarray<T>& a) {
  namespace d = detail::npy;
  std::string dict = "{'descr': '";
  dict += d::descr_of(a.type());
  dict += "', 'fortran_order': False, 'shape': ";
  dict += d::shape_repr(a.shape());
  dict += ", }";
  // NumPy leaves room for the first extent to grow to 21 digits (in-place appends).
  if (a.rank() > 0) dict.append(d::growth_axis_digits - std::to_string(a.shape()[0]).size(), ' ');
  const std::size_t hlen = dict.size() + 1;  // + '\n'
  auto padding = [&](std::size_t length_bytes) {
    return d::array_align - (d::magic.size() + 2 + length_bytes + hlen) % d::array_align;
  };
  const bool v1 = hlen + padding(2) <= 0xFFFF;
  const std::size_t pad = padding(v1 ? 2 : 4);
  std::string out(d::magic);
  out += static_cast<char>(v1 ? 1 : 2);
  out += '\0';
  if (v1) append_le(out, static_cast<std::uint16_t>(hlen + pad));
  else append_le(out, static_cast<std::uint32_t>(hlen + pad));
  out += dict;
  out.append(pad, ' ');
  out += '\n';
  return out;
}

/// The bytes np.save (NumPy 1.24) writes for `a`: format_npy_header then the little-endian data.
template <ndarray_element T>
[[nodiscard]] std::string format_npy(const ndarray<T>& a) {
  std::string out = format_npy_header(a);
  const auto data = a.data();
  if constexpr (std::endian::native == std::endian::little) {
    out.append(reinterpret_cast<const char*>(data.data()), data.size_bytes());
  } else {
    for (T v : data) append_le(out, v);
  }
  return out;
}

/// Writes `a` as an .npy file atomically (io::atomic_file_writer; `d` says whether commit waits
/// for the disk, see io::durability); on a little-endian machine the data goes from the array to
/// the file without a copy.
template <ndarray_element T>
void write_npy(const std::filesystem::path& path, const ndarray<T>& a, durability d = durability::synced) {
  if constexpr (std::endian::native == std::endian::little) {
    atomic_file_writer file(path, d);
    file.write(format_npy_header(a));
    const auto data = a.data();
    file.write(std::string_view(reinterpret_cast<const char*>(data.data()), data.size_bytes()));
    file.commit();
  } else {
    write_file_atomically(path, format_npy(a), d);
  }
}

}  // namespace mbk::io
