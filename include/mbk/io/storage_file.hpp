#pragma once
// OpenSim storage files (.mot motions, .sto results): read into mbk::Storage plus a
// storage_header, and written as OpenSim 4 writes them (name, version=1, nRows, nColumns,
// inDegrees, endheader, then tab-separated columns with time first).
//
// Reading accepts both header styles found in practice:
//   OpenSim:  <name> / version=1 / nRows=N / nColumns=C / inDegrees=yes|no / ... / endheader
//   SIMM:     name <name> / datacolumns C / datarows N / range a b / ... / endheader
// (nColumns and datacolumns count the time column.) Header lines that are not one of these keys
// are kept in order as notes and written back. Header cells may carry trailing tabs (files exported
// from spreadsheets); the column labels and cells may be padded with spaces; columns are separated
// by tabs, or by runs of spaces when the label line has no tab. Checked: the first column is time,
// every row has one cell per label, every cell is a number or empty (missing, NaN), times are
// finite, and nRows / nColumns (when given) match the data.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/storage.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/tabular_text.hpp"
#include "mbk/io/text.hpp"

namespace mbk::io {

/// The header of a storage file beyond what mbk::Storage holds.
struct storage_header {
  /// First header line: "Coordinates" for IK motions, "Inverse Dynamics", a trial name, ...
  std::string name = "Coordinates";
  int version = 1;
  /// Other header lines, in order (OpenSim's "Units are S.I. units ...", SIMM's "range a b").
  std::vector<std::string> notes;

  friend bool operator==(const storage_header&, const storage_header&) = default;
};

struct storage_file {
  Storage storage;
  storage_header header;
};

struct storage_write_options {
  /// Significant digits of times and values: 17 reads back exactly, 0 writes Python's repr (the
  /// shortest text that reads back exactly).
  int significant_digits = 17;
};

namespace detail::sto {

[[nodiscard]] inline bool iequals(std::string_view a, std::string_view b) noexcept {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

/// "key value" of a SIMM header line ("datarows 73"), when the line is one.
[[nodiscard]] inline bool simm_key(std::string_view line, std::string_view key, std::string_view& value) noexcept {
  if (line.size() <= key.size() || !line.starts_with(key) || (line[key.size()] != ' ' && line[key.size()] != '\t'))
    return false;
  value = trim(line.substr(key.size()));
  return true;
}

/// Splits a label or data line: on tabs (empty cells kept) or on runs of spaces.
inline void split_columns(std::string_view line, bool tabs, std::vector<std::string_view>& out) {
  if (tabs) {
    split_fields(line, '\t', out);
  } else {
    out = nonempty_fields(line, " ");
  }
}

/// A header line that a reader would take for one of the keys it interprets.
[[nodiscard]] inline bool is_header_key(std::string_view line) noexcept {
  std::string_view v;
  if (const auto eq = line.find('='); eq != std::string_view::npos) {
    const auto k = trim(line.substr(0, eq));
    if (k == "version" || k == "nRows" || k == "nColumns" || iequals(k, "inDegrees")) return true;
  }
  return simm_key(line, "datacolumns", v) || simm_key(line, "datarows", v) || trim(line) == "endheader";
}

}  // namespace detail::sto

/// Parses the text of a .mot / .sto file; `source` names it in errors.
[[nodiscard]] inline storage_file parse_storage(std::string_view text, const std::string& source) {
  namespace d = detail::sto;
  line_reader lines(text);
  std::string_view line;
  storage_file out;
  storage_header& h = out.header;
  h.name.clear();
  std::optional<bool> in_degrees;
  struct expectation {
    std::size_t line;
    std::string key;
    index_t value;
  };
  std::vector<expectation> row_counts, column_counts;

  // Header, up to endheader.
  bool first = true, ended = false;
  while (lines.next(line)) {
    const std::string_view l = trim(line);
    const std::size_t number = lines.line_number();
    auto count = [&](std::string_view key, std::string_view value) {
      const auto n = parse_integer<index_t>(value);
      if (!n || *n < 0)
        throw parse_error(source, number, std::string(key),
                          "expected a non-negative integer, got '" + std::string(cell_excerpt(value)) + "'");
      return expectation{number, std::string(key), *n};
    };
    std::string_view v;
    if (l == "endheader") {
      ended = true;
      break;
    }
    if (l.empty()) {
      first = false;
      continue;
    }
    if (const auto eq = l.find('='); eq != std::string_view::npos) {
      const std::string_view key = trim(l.substr(0, eq)), value = trim(l.substr(eq + 1));
      if (key == "version") {
        const auto ver = parse_integer<int>(value);
        if (!ver) throw parse_error(source, number, "version", "expected an integer, got '" + std::string(cell_excerpt(value)) + "'");
        h.version = *ver;
      } else if (key == "nRows") {
        row_counts.push_back(count(key, value));
      } else if (key == "nColumns") {
        column_counts.push_back(count(key, value));
      } else if (d::iequals(key, "inDegrees")) {
        if (d::iequals(value, "yes")) in_degrees = true;
        else if (d::iequals(value, "no")) in_degrees = false;
        else throw parse_error(source, number, "inDegrees", "expected yes or no, got '" + std::string(cell_excerpt(value)) + "'");
      } else if (first) {
        h.name = std::string(l);  // a name that happens to contain '='
      } else {
        h.notes.emplace_back(l);
      }
    } else if (d::simm_key(l, "datarows", v)) {
      row_counts.push_back(count("datarows", v));
    } else if (d::simm_key(l, "datacolumns", v)) {
      column_counts.push_back(count("datacolumns", v));
    } else if (first) {
      h.name = std::string(d::simm_key(l, "name", v) ? v : l);
    } else {
      h.notes.emplace_back(l);
    }
    first = false;
  }
  if (!ended) throw parse_error(source, lines.line_number(), "endheader", "no endheader line: expected the header to end with it");

  // Column labels.
  do {
    if (!lines.next(line)) throw parse_error(source, lines.line_number() + 1, "", "truncated: expected the column labels after endheader");
  } while (is_blank(line));
  const std::size_t labels_line = lines.line_number();
  const bool tabs = line.find('\t') != std::string_view::npos;
  std::vector<std::string_view> cells;
  d::split_columns(line, tabs, cells);
  while (!cells.empty() && trim(cells.back()).empty()) cells.pop_back();  // trailing tabs
  for (auto& c : cells) c = trim(c);
  for (std::size_t j = 0; j < cells.size(); ++j)
    if (cells[j].empty()) throw parse_error(source, labels_line, "column " + std::to_string(j + 1), "empty column label");
  if (cells.empty() || !d::iequals(cells[0], "time"))
    throw parse_error(source, labels_line, "", "expected the first column label to be time");
  const std::size_t n_cells = cells.size();
  std::vector<std::string> names(cells.begin() + 1, cells.end());

  struct row_ref {
    std::string_view text;
    std::size_t line;
  };
  std::vector<row_ref> rows;
  while (lines.next(line))
    if (!is_blank(line)) rows.push_back({line, lines.line_number()});

  out.storage = Storage(std::move(names), static_cast<index_t>(rows.size()), in_degrees);
  Storage& s = out.storage;
  double* values = s.data().data();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::size_t number = rows[r].line;
    d::split_columns(rows[r].text, tabs, cells);
    while (cells.size() > n_cells && is_blank(cells.back())) cells.pop_back();  // trailing tabs
    if (cells.size() != n_cells)
      throw parse_error(source, number, "",
                        "expected " + std::to_string(n_cells) + " cells (time and " + std::to_string(n_cells - 1) +
                            " columns), found " + std::to_string(cells.size()));
    const auto t = parse_double(cells[0]);
    if (!t || !std::isfinite(*t))
      throw parse_error(source, number, "time", "expected a number, got '" + std::string(cell_excerpt(cells[0])) + "'");
    s.times()[r] = *t;
    for (std::size_t j = 1; j < n_cells; ++j)
      if (!parse_number_cell(cells[j], *values++))
        throw parse_error(source, number, s.column_names()[j - 1],
                          "expected a number or an empty cell, got '" + std::string(cell_excerpt(cells[j])) + "'");
  }
  for (const auto& e : row_counts)
    if (e.value != s.rows())
      throw parse_error(source, e.line, e.key,
                        e.key + " is " + std::to_string(e.value) + " but the file has " + std::to_string(s.rows()) + " data rows");
  for (const auto& e : column_counts)
    if (e.value != static_cast<index_t>(n_cells))
      throw parse_error(source, e.line, e.key,
                        e.key + " is " + std::to_string(e.value) + " but line " + std::to_string(labels_line) + " has " +
                            std::to_string(n_cells) + " column labels (time included)");
  return out;
}

/// Reads a .mot / .sto file (mbk::io_error when unreadable, mbk::parse_error when malformed).
[[nodiscard]] inline storage_file read_storage_file(const std::filesystem::path& path) {
  return parse_storage(read_file_bytes(path).view(), path.string());
}

/// The columns of a .mot / .sto file; the other header fields go to *header when given.
[[nodiscard]] inline Storage read_storage(const std::filesystem::path& path, storage_header* header = nullptr) {
  storage_file f = read_storage_file(path);
  if (header) *header = std::move(f.header);
  return std::move(f.storage);
}

namespace detail::sto {

/// Writes the text of a storage file for `s` into `out` (see format_storage).
inline void write_text(text_buffer& out, const Storage& s, const storage_header& h, const storage_write_options& options) {
  // An empty name writes no name line (the file then starts with version=1, and reads back so).
  MBK_EXPECTS(trim(h.name) == h.name && h.name.find_first_of("\r\n") == std::string::npos &&
                  (h.name.empty() || (!is_header_key(h.name) && !h.name.starts_with("name "))),
              "header.name", h.name, "expected one line without surrounding spaces that is not a header key");
  for (const auto& n : h.notes)
    MBK_EXPECTS(!trim(n).empty() && trim(n) == n && n.find_first_of("\r\n") == std::string::npos && !is_header_key(n),
                "header note", n, "expected one line that is not a header key (nRows=, inDegrees=, endheader, ...)");
  for (const auto& n : s.column_names())
    MBK_EXPECTS(!n.empty() && n.find_first_of("\t\r\n") == std::string::npos && trim(n) == n, "column name", n,
                "expected a non-empty name without tabs, line breaks or surrounding spaces");

  const int digits = options.significant_digits;
  const index_t rows = s.rows(), cols = s.columns();
  std::string head;
  if (!h.name.empty()) head += h.name + "\n";
  head += "version=" + std::to_string(h.version) + "\nnRows=" + std::to_string(rows) +
          "\nnColumns=" + std::to_string(cols + 1) + "\n";
  if (s.in_degrees()) head += *s.in_degrees() ? "inDegrees=yes\n" : "inDegrees=no\n";
  for (const auto& n : h.notes) head += n + "\n";
  head += "endheader\ntime";
  for (const auto& n : s.column_names()) head += "\t" + n;
  head += '\n';
  out.append(head);
  const auto data = s.data();
  const auto width = static_cast<std::size_t>(cols);
  for (index_t r = 0; r < rows; ++r) {
    const auto i = static_cast<std::size_t>(r);
    out.append_number_cell(s.times()[i], digits);
    out.append_cells(data.subspan(i * width, width), digits);  // missing: empty cells
    out.append('\n');
    out.end_row();
  }
}

[[nodiscard]] inline std::size_t text_size(const Storage& s, int digits) {
  const auto cell = static_cast<std::size_t>(digits > 0 ? digits + 7 : 20);
  return 512 + 32 * static_cast<std::size_t>(s.columns()) +
         static_cast<std::size_t>(s.rows()) * (static_cast<std::size_t>(s.columns()) + 1) * cell;
}

}  // namespace detail::sto

/// The text of a storage file for `s` (OpenSim 4 layout). Throws mbk::invalid_argument for what
/// the format cannot hold: a column name with a tab, a line break or surrounding spaces, a name or
/// note that would read back as something else.
[[nodiscard]] inline std::string format_storage(const Storage& s, const storage_header& h = {},
                                                const storage_write_options& options = {}) {
  std::string text;
  text.reserve(detail::sto::text_size(s, options.significant_digits));
  text_buffer out(std::size_t{1} << 20, [&](std::string_view piece) { text += piece; });
  detail::sto::write_text(out, s, h, options);
  out.flush();
  return text;
}

/// Writes `s` as a .mot / .sto file atomically (io::atomic_file_writer), in 1 MB pieces.
inline void write_storage(const std::filesystem::path& path, const Storage& s, const storage_header& h = {},
                          const storage_write_options& options = {}) {
  atomic_file_writer file(path);
  text_buffer out(std::size_t{1} << 20, [&](std::string_view piece) { file.write(piece); });
  detail::sto::write_text(out, s, h, options);
  out.flush();
  file.commit();
}

}  // namespace mbk::io
