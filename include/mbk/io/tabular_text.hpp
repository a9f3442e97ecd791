#pragma once
// Line and cell handling shared by the tab-separated text formats (TRC, MOT / STO): lines ended
// by "\n" or "\r\n" with 1-based numbers, fields split on tabs with empty fields kept, and number
// cells where an empty cell means missing (NaN).

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "mbk/io/text.hpp"

namespace mbk::io {

/// Lines of an in-memory text, without their "\n" / "\r\n" ends. A UTF-8 byte-order mark at the
/// start is skipped.
class line_reader {
 public:
  explicit line_reader(std::string_view text) noexcept : text_(text) {
    if (text_.starts_with("\xEF\xBB\xBF")) pos_ = 3;
  }

  /// The next line into `line`; false at the end of the text.
  [[nodiscard]] bool next(std::string_view& line) noexcept {
    if (pos_ >= text_.size()) return false;
    const char* begin = text_.data() + pos_;
    const void* nl = std::memchr(begin, '\n', text_.size() - pos_);
    const std::size_t len = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - begin) : text_.size() - pos_;
    line = std::string_view(begin, len);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ += len + 1;
    ++number_;
    return true;
  }

  /// 1-based number of the line last returned by next() (0 before the first).
  [[nodiscard]] std::size_t line_number() const noexcept { return number_; }
  /// The text after the line last returned.
  [[nodiscard]] std::string_view rest() const noexcept {
    return pos_ >= text_.size() ? std::string_view() : text_.substr(pos_);
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

/// Splits `line` on `delim` into `out` (cleared first), keeping empty fields: "a\t\tb" has 3.
inline void split_fields(std::string_view line, char delim, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  for (;;) {
    const auto d = line.find(delim, start);
    if (d == std::string_view::npos) {
      out.push_back(line.substr(start));
      return;
    }
    out.push_back(line.substr(start, d - start));
    start = d + 1;
  }
}

/// The fields of `line` separated by any character of `delims`, trimmed, empty ones dropped.
[[nodiscard]] inline std::vector<std::string_view> nonempty_fields(std::string_view line, std::string_view delims) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (pos < line.size()) {
    const auto b = line.find_first_not_of(delims, pos);
    if (b == std::string_view::npos) break;
    auto e = line.find_first_of(delims, b);
    if (e == std::string_view::npos) e = line.size();
    const auto f = trim(line.substr(b, e - b));
    if (!f.empty()) out.push_back(f);
    pos = e;
  }
  return out;
}

/// True when the line holds nothing but spaces and tabs.
[[nodiscard]] constexpr bool is_blank(std::string_view line) noexcept { return trim(line).empty(); }

/// A number cell: empty (or blank) is missing and gives NaN; otherwise the whole cell must be a
/// number (std::from_chars syntax, surrounding spaces and a leading '+' allowed). Returns false
/// when it is not.
[[nodiscard]] inline bool parse_number_cell(std::string_view cell, double& out) noexcept {
  const char* b = cell.data();
  const char* e = b + cell.size();
  if (b == e) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const auto [p, ec] = std::from_chars(b, e, out);  // fast path: a bare number
  if (ec == std::errc() && p == e) return true;
  const std::string_view t = trim(cell);
  if (t.empty()) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const auto v = parse_double(t);
  if (!v) return false;
  out = *v;
  return true;
}

/// The output of a text writer, written through a pointer: room is made once per row (not per
/// character), numbers are formatted in place, and nothing is zero-filled. With a sink, the buffer
/// stays small and hands its content on in pieces (to an atomic_file_writer, say), so a 40 MB file
/// is written without a 40 MB allocation.
class text_buffer {
 public:
  using sink_type = std::function<void(std::string_view)>;

  /// A buffer that grows to hold the whole text (view() is the text).
  explicit text_buffer(std::size_t capacity = 4096) : data_(new char[capacity ? capacity : 1]), capacity_(capacity ? capacity : 1) {}
  /// A buffer that passes its content to `sink` whenever end_row() finds it half full, and at
  /// flush().
  text_buffer(std::size_t capacity, sink_type sink) : text_buffer(capacity) { sink_ = std::move(sink); }

  /// Marks the end of a row: the moment a sink may be handed the rows so far.
  void end_row() {
    if (sink_ && size_ > capacity_ / 2) flush();
  }
  /// Hands everything buffered to the sink.
  void flush() {
    if (sink_ && size_ > 0) {
      sink_(view());
      size_ = 0;
    }
  }

  /// Makes room for n more characters.
  void reserve_more(std::size_t n) {
    if (size_ + n <= capacity_) return;
    std::size_t cap = capacity_;
    while (cap < size_ + n) cap *= 2;
    std::unique_ptr<char[]> bigger(new char[cap]);
    std::memcpy(bigger.get(), data_.get(), size_);
    data_ = std::move(bigger);
    capacity_ = cap;
  }
  void append(std::string_view s) {
    reserve_more(s.size());
    std::memcpy(data_.get() + size_, s.data(), s.size());
    size_ += s.size();
  }
  void append(char c) {
    reserve_more(1);
    data_[size_++] = c;
  }
  void append_integer(long long v) {
    reserve_more(24);
    size_ = static_cast<std::size_t>(std::to_chars(data_.get() + size_, data_.get() + size_ + 24, v).ptr - data_.get());
  }
  /// A number (write_number) or, for NaN, nothing (an empty cell).
  void append_number_cell(double x, int significant_digits) {
    reserve_more(32);
    if (!std::isnan(x)) size_ = static_cast<std::size_t>(write_number(data_.get() + size_, x, significant_digits) - data_.get());
  }
  /// A tab then a number cell for each value.
  void append_cells(std::span<const double> values, int significant_digits) {
    reserve_more(33 * values.size());
    char* p = data_.get() + size_;
    for (double x : values) {
      *p++ = '\t';
      if (!std::isnan(x)) p = write_number(p, x, significant_digits);
    }
    size_ = static_cast<std::size_t>(p - data_.get());
  }

  [[nodiscard]] std::string_view view() const noexcept { return {data_.get(), size_}; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }

 private:
  std::unique_ptr<char[]> data_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  sink_type sink_;
};

/// Cell text shortened for an error message.
[[nodiscard]] inline std::string_view cell_excerpt(std::string_view cell) noexcept {
  return cell.size() > 40 ? cell.substr(0, 40) : cell;
}

}  // namespace mbk::io
