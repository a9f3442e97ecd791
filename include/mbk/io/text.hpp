#pragma once
// Number <-> text conversion shared by every mbk reader and writer: std::from_chars and
// std::to_chars (locale-independent, exact round trip), never iostreams or strtod.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace mbk::io {

/// Strips leading and trailing spaces, tabs, CR and LF.
[[nodiscard]] constexpr std::string_view trim(std::string_view s) noexcept {
  constexpr std::string_view ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

/// The whole of `s` (after trimming) as a double; nullopt when it is not a number. Accepts what
/// std::from_chars accepts (decimal, exponent, "nan", "inf"), plus a leading '+'.
[[nodiscard]] inline std::optional<double> parse_double(std::string_view s) noexcept {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

/// The whole of `s` (after trimming) as an integer of type I; nullopt otherwise.
template <class I = long long>
[[nodiscard]] std::optional<I> parse_integer(std::string_view s) noexcept {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  I v{};
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

/// Appends x to out. significant_digits <= 0: the shortest text that reads back to exactly x
/// (like Python's repr); otherwise %.{n}g-style with n significant digits (17 is exact).
/// NaN is written as "nan"; callers that need an empty cell for missing data test for it first.
inline void append_double(std::string& out, double x, int significant_digits = 0) {
  char buf[64];
  std::to_chars_result r{};
  if (significant_digits <= 0)
    r = std::to_chars(buf, buf + sizeof buf, x);
  else
    r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, significant_digits);
  out.append(buf, r.ptr);
}

/// Like append_double(shortest) but always with a decimal point or exponent, so that the value
/// reads back as a float in formats that distinguish integers (TOML, YAML): 2 -> "2.0".
inline void append_float_literal(std::string& out, double x) {
  const auto start = out.size();
  append_double(out, x);
  const std::string_view written(out.data() + start, out.size() - start);
  if (written.find_first_of(".eEn") == std::string_view::npos) out += ".0";  // 'n': nan, inf
}

/// Writes exactly what Python's repr(float) prints for x at `first` (room for 32 characters) and
/// returns the end: the shortest digits that read back to x, in fixed notation when the decimal
/// exponent is in [-4, 16) (with ".0" for integral values), otherwise as d.ddde+XX. Writers use it
/// to reproduce files written by Python (Pose2Sim) byte for byte. Python's rules:
/// PyOS_double_to_string(x, 'r', 0, Py_DTSF_ADD_DOT_0).
inline char* write_repr(char* first, double x) noexcept {
  char* p = first;
  if (std::isnan(x)) return std::copy_n("nan", 3, p);
  if (std::isinf(x)) return x < 0 ? std::copy_n("-inf", 4, p) : std::copy_n("inf", 3, p);
  char sci[32];  // shortest digits in scientific form: [-]d[.ddd]e(+|-)XX
  const char* const end = std::to_chars(sci, sci + sizeof sci, x, std::chars_format::scientific).ptr;
  const char* s = sci;
  if (*s == '-') {
    *p++ = '-';
    ++s;
  }
  char digits[20];
  int n = 0;
  while (*s != 'e') {
    if (*s != '.') digits[n++] = *s;
    ++s;
  }
  ++s;  // 'e'
  const bool negative_exponent = *s == '-';
  ++s;
  int exponent = 0;
  while (s < end) exponent = exponent * 10 + (*s++ - '0');
  if (negative_exponent) exponent = -exponent;
  const int point = exponent + 1;  // digits before the decimal point
  if (point > -4 && point <= 16) {
    if (point <= 0) {
      *p++ = '0';
      *p++ = '.';
      p = std::fill_n(p, -point, '0');
      p = std::copy_n(digits, n, p);
    } else if (point >= n) {
      p = std::copy_n(digits, n, p);
      p = std::fill_n(p, point - n, '0');
      *p++ = '.';
      *p++ = '0';
    } else {
      p = std::copy_n(digits, point, p);
      *p++ = '.';
      p = std::copy_n(digits + point, n - point, p);
    }
  } else {
    *p++ = digits[0];
    if (n > 1) {
      *p++ = '.';
      p = std::copy_n(digits + 1, n - 1, p);
    }
    *p++ = 'e';
    *p++ = exponent < 0 ? '-' : '+';
    const int a = exponent < 0 ? -exponent : exponent;
    if (a >= 100) *p++ = static_cast<char>('0' + a / 100);
    *p++ = static_cast<char>('0' + a / 10 % 10);
    *p++ = static_cast<char>('0' + a % 10);
  }
  return p;
}

/// Appends what Python's repr(float) prints for x (see write_repr).
inline void append_repr(std::string& out, double x) {
  char buf[32];
  out.append(buf, write_repr(buf, x));
}

/// Writes x at `first` (room for 32 characters) and returns the end: with significant_digits > 0
/// as %.{n}g (17 reads back exactly; more than 17 is taken as 17), otherwise as Python's repr
/// (write_repr).
inline char* write_number(char* first, double x, int significant_digits) noexcept {
  if (significant_digits <= 0) return write_repr(first, x);
  return std::to_chars(first, first + 32, x, std::chars_format::general, std::min(significant_digits, 17)).ptr;
}

[[nodiscard]] inline std::string format_double(double x, int significant_digits = 0) {
  std::string s;
  append_double(s, x, significant_digits);
  return s;
}

}  // namespace mbk::io
