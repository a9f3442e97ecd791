#pragma once
// JSON documents with mbk's error convention: parse_json() turns nlohmann's syntax errors into
// mbk::parse_error with the 1-based line, and json_fields gives typed access to the members of an
// object, naming the file and the JSON path ("layers[2].units") of anything missing or of the
// wrong type.

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/io/atomic_file.hpp"

namespace mbk::io {

/// Parses `text`; a syntax error throws parse_error(source, line, "", nlohmann's explanation).
[[nodiscard]] inline nlohmann::json parse_json(std::string_view text, const std::string& source) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t end = std::min(text.size(), e.byte > 0 ? e.byte - 1 : 0);
    std::size_t line = 1;
    for (std::size_t i = 0; i < end; ++i) line += text[i] == '\n' ? 1 : 0;
    std::string message = e.what();
    if (const auto p = message.find("syntax error"); p != std::string::npos) message = message.substr(p);
    throw parse_error(source, line, "", "not valid JSON: " + message);
  }
}

/// Reads and parses a JSON file (io_error when it cannot be read).
[[nodiscard]] inline nlohmann::json read_json(const std::filesystem::path& path) {
  return parse_json(read_file(path), path.string());
}

/// Typed, located access to one JSON object (or array) of a document read from `source`.
class json_fields {
 public:
  /// `path` is the location of `node` in the document ("" for the root).
  json_fields(const nlohmann::json& node, std::string source, std::string path = "")
      : node_(&node), source_(std::move(source)), path_(std::move(path)) {
    if (!node_->is_object() && !node_->is_array()) fail_here("expected a JSON object");
  }

  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] const nlohmann::json& json() const noexcept { return *node_; }
  [[nodiscard]] bool has(std::string_view key) const { return node_->is_object() && node_->contains(key); }

  /// The JSON path of member `key` (or of element i of this array).
  [[nodiscard]] std::string path_of(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  [[nodiscard]] std::string path_of(std::size_t i) const { return path_ + "[" + std::to_string(i) + "]"; }

  /// Throws parse_error(source, 0, path of key, message).
  [[noreturn]] void fail(std::string_view key, const std::string& message) const {
    throw parse_error(source_, 0, path_of(key), message);
  }
  [[noreturn]] void fail_here(const std::string& message) const {
    throw parse_error(source_, 0, path_.empty() ? "(document)" : path_, message);
  }

  /// Member `key` as an object (or array).
  [[nodiscard]] json_fields object(std::string_view key) const {
    const auto& v = member(key, "an object");
    if (!v.is_object()) fail(key, "expected an object");
    return {v, source_, path_of(key)};
  }
  /// Member `key` as an array; its elements through element().
  [[nodiscard]] json_fields array(std::string_view key) const {
    const auto& v = member(key, "an array");
    if (!v.is_array()) fail(key, "expected an array");
    return {v, source_, path_of(key)};
  }
  /// Number of elements of this array.
  [[nodiscard]] std::size_t size() const { return node_->size(); }
  /// Element i of this array, as an object.
  [[nodiscard]] json_fields element(std::size_t i) const {
    const auto& v = node_->at(i);
    if (!v.is_object()) throw parse_error(source_, 0, path_of(i), "expected an object");
    return {v, source_, path_of(i)};
  }

  [[nodiscard]] std::string string(std::string_view key) const {
    const auto& v = member(key, "a string");
    if (!v.is_string()) fail(key, "expected a string");
    return v.get<std::string>();
  }
  [[nodiscard]] std::optional<std::string> optional_string(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return string(key);
  }
  /// Member `key` as an integer in [lo, hi].
  [[nodiscard]] index_t integer(std::string_view key, index_t lo, index_t hi) const {
    const auto& v = member(key, "an integer");
    if (!v.is_number_integer()) fail(key, "expected an integer");
    const auto x = v.get<long long>();
    if (x < lo || x > hi) fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " + std::to_string(x));
    return static_cast<index_t>(x);
  }
  [[nodiscard]] bool boolean(std::string_view key) const {
    const auto& v = member(key, "true or false");
    if (!v.is_boolean()) fail(key, "expected true or false");
    return v.get<bool>();
  }
  [[nodiscard]] bool boolean(std::string_view key, bool fallback) const { return has(key) ? boolean(key) : fallback; }
  /// Member `key` as an array of strings.
  [[nodiscard]] std::vector<std::string> strings(std::string_view key) const {
    const auto& v = member(key, "an array of strings");
    if (!v.is_array()) fail(key, "expected an array of strings");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string()) throw parse_error(source_, 0, path_of(key) + "[" + std::to_string(i) + "]", "expected a string");
      out.push_back(v[i].get<std::string>());
    }
    return out;
  }

 private:
  [[nodiscard]] const nlohmann::json& member(std::string_view key, std::string_view what) const {
    if (!has(key)) fail(key, "missing; expected " + std::string(what));
    return node_->at(std::string(key));
  }

  const nlohmann::json* node_;
  std::string source_;
  std::string path_;
};

}  // namespace mbk::io
