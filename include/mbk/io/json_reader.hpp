#pragma once
// A strict, allocation-light JSON pull reader (RFC 8259) for the formats mbk reads in bulk
// (OpenPose keypoint files: thousands of small documents, where a DOM costs more than the data).
// The caller walks the document it expects (objects, arrays, numbers) and skips the rest; every
// skipped value is still fully validated. Errors are mbk::parse_error with the 1-based line and
// the JSON path of the value ("people[1].pose_keypoints_2d[7]").
//
// Grammar checked: literals, numbers as RFC 8259 section 6 (no leading zeros, no '+', no bare
// '.', no NaN / Infinity), strings of well-formed UTF-8 without raw control characters and with
// valid escapes (surrogates paired), no
// trailing commas, nothing after the top-level value. Nesting is limited to max_depth, so a
// hostile document cannot exhaust the stack (skip_value() is iterative anyway).

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "mbk/core/error.hpp"

namespace mbk::io {

class json_reader {
 public:
  static constexpr std::size_t max_depth = 256;

  /// What the next value is, from its first character.
  enum class kind { object, array, string, number, boolean, null };

  json_reader(std::string_view text, std::string source) : s_(text), source_(std::move(source)) {
    if (s_.starts_with("\xEF\xBB\xBF")) pos_ = 3;  // UTF-8 byte-order mark
  }

  /// Kind of the next value; parse_error when the next character cannot start one.
  [[nodiscard]] kind peek() {
    skip_ws();
    if (pos_ >= s_.size()) fail("unexpected end of document, expected a value");
    switch (s_[pos_]) {
      case '{': return kind::object;
      case '[': return kind::array;
      case '"': return kind::string;
      case 't':
      case 'f': return kind::boolean;
      case 'n': return kind::null;
      default:
        if (s_[pos_] == '-' || (s_[pos_] >= '0' && s_[pos_] <= '9')) return kind::number;
        fail(std::string("unexpected character '") + printable(s_[pos_]) + "', expected a value");
    }
  }

  /// Enters an object: then call next_member() until it returns false.
  void begin_object() { open('{', "an object", false); }
  /// The key of the next member (its value is next), or false at the closing brace.
  [[nodiscard]] bool next_member(std::string& key) {
    skip_ws();
    level& l = path_.back();
    if (peek_char() == '}') return close();
    if (pos_ >= s_.size()) fail("unexpected end of document, expected ',' or '}'");
    if (l.count > 0) {
      if (peek_char() != ',') fail("expected ',' or '}' after an object member");
      ++pos_;
      skip_ws();
    }
    if (peek_char() != '"') fail(l.count > 0 ? "expected a member name after ','" : "expected a member name in double quotes");
    string_into(key);
    skip_ws();
    if (peek_char() != ':') fail("expected ':' after the member name");
    ++pos_;
    ++l.count;
    l.key = key;
    return true;
  }

  /// Enters an array: then call next_element() until it returns false.
  void begin_array() { open('[', "an array", true); }
  /// True when another element follows (it is next), false at the closing bracket.
  [[nodiscard]] bool next_element() {
    skip_ws();
    level& l = path_.back();
    if (peek_char() == ']') return close();
    if (pos_ >= s_.size()) fail("unexpected end of document, expected ',' or ']'");
    if (l.count > 0) {
      if (peek_char() != ',') fail("expected ',' or ']' after an array element");
      ++pos_;
      skip_ws();
      if (peek_char() == ']') fail("trailing comma before ']'");
    }
    ++l.count;
    return true;
  }

  /// The next value as a number (parse_error naming the path when it is not one).
  [[nodiscard]] double number() {
    skip_ws();
    const std::size_t start = pos_;
    if (peek_char() != '-' && !(peek_char() >= '0' && peek_char() <= '9'))
      fail(pos_ < s_.size() ? "expected a number" : "unexpected end of document, expected a number");
    scan_number();
    double v = 0;
    const auto r = std::from_chars(s_.data() + start, s_.data() + pos_, v);
    if (r.ec == std::errc::result_out_of_range) fail_at(start, "number out of the range of a double");
    return v;
  }
  [[nodiscard]] bool boolean() {
    skip_ws();
    if (s_.substr(pos_, 4) == "true") {
      pos_ += 4;
      return true;
    }
    if (s_.substr(pos_, 5) == "false") {
      pos_ += 5;
      return false;
    }
    fail("expected true or false");
  }
  /// The next value as a string (escapes decoded; \u escapes as UTF-8).
  [[nodiscard]] std::string string() {
    skip_ws();
    if (peek_char() != '"') fail("expected a string");
    std::string out;
    string_into(out);
    return out;
  }

  /// Skips the next value of any kind, validating it.
  void skip_value() {
    std::size_t depth = 0;
    do {
      switch (peek()) {
        case kind::object:
          begin_object();
          ++depth;
          break;
        case kind::array:
          begin_array();
          ++depth;
          break;
        case kind::string: {
          scratch_.clear();
          string_into(scratch_);
          break;
        }
        case kind::number: scan_number(); break;
        case kind::boolean: (void)boolean(); break;
        case kind::null: null(); break;
      }
      // Close every container that ends here; stop at the next value to skip (or when done).
      while (depth > 0) {
        const bool more = path_.back().is_array ? next_element() : next_member(scratch_);
        if (more) break;
        --depth;
      }
    } while (depth > 0);
  }

  void null() {
    skip_ws();
    if (s_.substr(pos_, 4) != "null") fail("expected null");
    pos_ += 4;
  }

  /// Checks that only whitespace follows the top-level value.
  void end() {
    skip_ws();
    if (pos_ != s_.size()) fail("unexpected text after the end of the document");
  }

  /// The path of the current position: "people[1].pose_keypoints_2d[7]".
  [[nodiscard]] std::string path() const {
    std::string p;
    for (const auto& l : path_) {
      if (l.count == 0) continue;
      if (l.is_array) {
        p += "[" + std::to_string(l.count - 1) + "]";
      } else {
        if (!p.empty()) p += '.';
        p += l.key;
      }
    }
    return p;
  }
  /// 1-based line of byte offset `at`.
  [[nodiscard]] std::size_t line_of(std::size_t at) const {
    std::size_t line = 1;
    for (std::size_t i = 0; i < at && i < s_.size(); ++i) line += s_[i] == '\n';
    return line;
  }
  [[nodiscard]] std::size_t offset() const noexcept { return pos_; }

  /// Throws parse_error at the current position and path.
  [[noreturn]] void fail(const std::string& message) const { fail_at(pos_, message); }
  [[noreturn]] void fail_at(std::size_t at, const std::string& message) const {
    throw parse_error(source_, line_of(at), path(), message);
  }

 private:
  struct level {
    bool is_array = false;
    std::size_t count = 0;  ///< elements or members begun so far
    std::string key;        ///< of the current member
  };

  [[nodiscard]] char peek_char() const noexcept { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  static std::string printable(char c) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7F) return std::string(1, c);
    constexpr char hex[] = "0123456789abcdef";
    return std::string("\\x") + hex[u >> 4] + hex[u & 15];
  }
  void skip_ws() noexcept {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\t' || s_[pos_] == '\r')) ++pos_;
  }
  void open(char c, const char* what, bool is_array) {
    skip_ws();
    if (peek_char() != c) fail(std::string("expected ") + what);
    if (path_.size() >= max_depth) fail("nesting deeper than " + std::to_string(max_depth) + " levels");
    ++pos_;
    path_.push_back({is_array, 0, {}});
  }
  bool close() {
    ++pos_;
    path_.pop_back();
    return false;
  }

  void scan_number() {
    const std::size_t start = pos_;
    auto digits = [&] {
      const std::size_t b = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      return pos_ - b;
    };
    if (peek_char() == '-') ++pos_;
    if (peek_char() == '0') {
      ++pos_;
      if (peek_char() >= '0' && peek_char() <= '9') fail_at(start, "invalid number: leading zero");
    } else if (digits() == 0) {
      fail_at(start, "invalid number");
    }
    if (peek_char() == '.') {
      ++pos_;
      if (digits() == 0) fail_at(start, "invalid number: expected digits after '.'");
    }
    if (peek_char() == 'e' || peek_char() == 'E') {
      ++pos_;
      if (peek_char() == '+' || peek_char() == '-') ++pos_;
      if (digits() == 0) fail_at(start, "invalid number: expected digits in the exponent");
    }
  }

  /// Reads a string token at pos_ (on its opening quote) into out, decoding escapes.
  void string_into(std::string& out) {
    const std::size_t start = pos_;
    ++pos_;
    out.clear();
    for (;;) {
      const std::size_t run = pos_;
      while (pos_ < s_.size() && s_[pos_] != '"' && s_[pos_] != '\\' && static_cast<unsigned char>(s_[pos_]) >= 0x20 &&
             static_cast<unsigned char>(s_[pos_]) < 0x80)
        ++pos_;
      out.append(s_.data() + run, pos_ - run);
      if (pos_ >= s_.size()) fail_at(start, "unterminated string");
      const char c = s_[pos_];
      if (static_cast<unsigned char>(c) >= 0x80) {
        const std::size_t len = utf8_length(pos_);
        if (len == 0) fail("invalid UTF-8 in a string");
        out.append(s_.data() + pos_, len);
        pos_ += len;
        continue;
      }
      if (c == '"') {
        ++pos_;
        return;
      }
      if (c != '\\') fail("control character in a string (must be escaped)");
      if (++pos_ >= s_.size()) fail_at(start, "unterminated string");
      switch (s_[pos_++]) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': append_utf8(out, unicode_escape()); break;
        default: fail_at(pos_ - 1, "invalid escape sequence in a string");
      }
    }
  }
  /// Length of the well-formed UTF-8 sequence at byte offset p (RFC 3629 section 4: no overlong
  /// forms, no surrogates, nothing above U+10FFFF), 0 when it is not one.
  [[nodiscard]] std::size_t utf8_length(std::size_t p) const noexcept {
    auto byte = [&](std::size_t i) { return p + i < s_.size() ? static_cast<unsigned char>(s_[p + i]) : 0u; };
    auto cont = [&](std::size_t i) { return (byte(i) & 0xC0u) == 0x80u; };
    const unsigned b0 = byte(0), b1 = byte(1);
    if (b0 >= 0xC2 && b0 <= 0xDF) return cont(1) ? 2 : 0;
    if (b0 >= 0xE0 && b0 <= 0xEF) {
      const bool ok1 = b0 == 0xE0 ? (b1 >= 0xA0 && b1 <= 0xBF) : b0 == 0xED ? (b1 >= 0x80 && b1 <= 0x9F) : cont(1);
      return ok1 && cont(2) ? 3 : 0;
    }
    if (b0 >= 0xF0 && b0 <= 0xF4) {
      const bool ok1 = b0 == 0xF0 ? (b1 >= 0x90 && b1 <= 0xBF) : b0 == 0xF4 ? (b1 >= 0x80 && b1 <= 0x8F) : cont(1);
      return ok1 && cont(2) && cont(3) ? 4 : 0;
    }
    return 0;
  }
  /// The code point of a \uXXXX escape (and its low surrogate), pos_ after the 'u'.
  std::uint32_t unicode_escape() {
    auto hex4 = [&] {
      if (s_.size() - pos_ < 4) fail("truncated \\u escape");
      std::uint32_t v = 0;
      for (int i = 0; i < 4; ++i) {
        const char h = s_[pos_++];
        v <<= 4;
        if (h >= '0' && h <= '9') v |= static_cast<std::uint32_t>(h - '0');
        else if (h >= 'a' && h <= 'f') v |= static_cast<std::uint32_t>(h - 'a' + 10);
        else if (h >= 'A' && h <= 'F') v |= static_cast<std::uint32_t>(h - 'A' + 10);
        else fail_at(pos_ - 1, "invalid hex digit in a \\u escape");
      }
      return v;
    };
    std::uint32_t cp = hex4();
    if (cp >= 0xD800 && cp <= 0xDBFF) {  // high surrogate: a low one must follow
      if (s_.substr(pos_, 2) != "\\u") fail("unpaired UTF-16 surrogate in a \\u escape");
      pos_ += 2;
      const std::uint32_t lo = hex4();
      if (lo < 0xDC00 || lo > 0xDFFF) fail("unpaired UTF-16 surrogate in a \\u escape");
      cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
    } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
      fail("unpaired UTF-16 surrogate in a \\u escape");
    }
    return cp;
  }
  static void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string_view s_;
  std::string source_;
  std::size_t pos_ = 0;
  std::vector<level> path_;
  std::string scratch_;
};

}  // namespace mbk::io
