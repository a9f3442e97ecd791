#pragma once
// Little-endian loads and stores for the binary formats (NPY, ZIP). Byte-wise through memcpy, so
// unaligned input is fine and the code is correct on big-endian hosts too.

#include <bit>
#include <concepts>
#include <cstddef>
#include <cstring>
#include <string>

namespace mbk::io {

/// Reverses the bytes of a trivially copyable value (C++23's std::byteswap, for any size).
template <class T>
[[nodiscard]] T byteswap_value(T v) noexcept {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) {
    const unsigned char t = b[i];
    b[i] = b[sizeof(T) - 1 - i];
    b[sizeof(T) - 1 - i] = t;
  }
  std::memcpy(&v, b, sizeof(T));
  return v;
}

/// The little-endian T stored at p (sizeof(T) readable bytes, any alignment).
template <class T>
[[nodiscard]] T load_le(const char* p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) v = byteswap_value(v);
  return v;
}

/// Appends v to out as little-endian bytes.
template <class T>
void append_le(std::string& out, T v) {
  if constexpr (std::endian::native == std::endian::big) v = byteswap_value(v);
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

/// The big-endian T stored at p (network order: PNG, zlib headers).
template <class T>
[[nodiscard]] T load_be(const char* p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::little) v = byteswap_value(v);
  return v;
}

/// Appends v to out as big-endian bytes.
template <class T>
void append_be(std::string& out, T v) {
  if constexpr (std::endian::native == std::endian::little) v = byteswap_value(v);
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

}  // namespace mbk::io
