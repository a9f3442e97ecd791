#pragma once
// TRC marker files (OpenSim, Pose2Sim, Motion Analysis): read into mbk::MarkerTrajectory plus a
// trc_header with the fields the trajectory does not hold, and written the way Pose2Sim writes
// them (which OpenSim's TRCFileAdapter and Pose2Sim's pandas reader both read), at 17 significant
// digits by default so that values read back exactly.
//
// Layout (tab separated):
//   1  PathFileType <tab> 4 <tab> (X/Y/Z) <tab> <file name>
//   2  DataRate CameraRate NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames
//   3  their values
//   4  Frame# <tab> Time <tab> marker1 <tab><tab><tab> marker2 ...
//   5  <tab><tab> X1 <tab> Y1 <tab> Z1 <tab> X2 ...
//   6+ (optional blank line) rows: frame number, time, then X Y Z of every marker
// Reading follows OpenSim's tolerances: the fields of lines 2, 4 and 5 are the non-empty ones
// (files pad marker names with 1 or 2 empty cells); blank lines between rows are skipped; empty
// cells are missing (NaN); trailing tabs, trailing spaces, CRLF line ends and a UTF-8 BOM are
// accepted. Everything else is checked: NumMarkers against the names and every row, NumFrames
// against the rows, every cell is a number or empty, Frame# an integer, Time a finite number.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/io/atomic_file.hpp"
#include "mbk/io/tabular_text.hpp"
#include "mbk/io/text.hpp"

namespace mbk::io {

/// The TRC header fields that MarkerTrajectory does not hold. Unset optional fields are written
/// with OpenSim's defaults (DataRate for the rates, 0 for OrigDataStartFrame, NumFrames for
/// OrigNumFrames).
struct trc_header {
  int path_file_type = 4;
  std::string path_format = "(X/Y/Z)";
  /// Fourth field of line 1 (producers write the file's name or folder); empty: write_trc uses
  /// the name of the file it writes.
  std::string file_name;
  std::optional<double> camera_rate;
  std::optional<double> orig_data_rate;
  std::optional<index_t> orig_data_start_frame;
  std::optional<index_t> orig_num_frames;
  /// The Frame# column when it is not first_frame, first_frame + 1, ... (empty otherwise).
  std::vector<index_t> frame_numbers;

  friend bool operator==(const trc_header&, const trc_header&) = default;
};

/// A TRC file: the markers and the remaining header fields.
struct trc_file {
  MarkerTrajectory trajectory;
  trc_header header;
};

struct trc_write_options {
  /// Significant digits of times and coordinates: 17 reads back exactly; 0 writes Python's repr
  /// (the shortest text that reads back exactly, what Pose2Sim writes).
  int significant_digits = 17;
};

namespace detail::trc {

inline constexpr std::string_view keys[] = {"DataRate",     "CameraRate",         "NumFrames",    "NumMarkers",
                                            "Units",        "OrigDataRate",       "OrigDataStartFrame",
                                            "OrigNumFrames"};

[[nodiscard]] inline bool valid_units(std::string_view u) noexcept { return u == "m" || u == "mm" || u == "cm"; }

/// Splits the first line into PathFileType, its value, the path format and the rest.
inline void parse_first_line(std::string_view line, std::size_t number, const std::string& source, trc_header& h) {
  constexpr std::string_view ws = " \t";
  auto token = [&](std::string_view& rest) {
    const auto b = rest.find_first_not_of(ws);
    if (b == std::string_view::npos) {
      rest = {};
      return std::string_view();
    }
    const auto e = std::min(rest.find_first_of(ws, b), rest.size());
    const auto t = rest.substr(b, e - b);
    rest = rest.substr(e);
    return t;
  };
  std::string_view rest = line;
  if (token(rest) != "PathFileType")
    throw parse_error(source, number, "PathFileType", "not a TRC file: expected the first line to start with PathFileType");
  const auto type_text = token(rest);
  const auto type = parse_integer<int>(type_text);
  if (!type) throw parse_error(source, number, "PathFileType", "expected an integer, got '" + std::string(type_text) + "'");
  h.path_file_type = *type;
  h.path_format = std::string(token(rest));
  h.file_name = std::string(trim(rest));
}

}  // namespace detail::trc

/// Parses the text of a TRC file; `source` names it in errors.
[[nodiscard]] inline trc_file parse_trc(std::string_view text, const std::string& source) {
  namespace d = detail::trc;
  line_reader lines(text);
  std::string_view line;
  auto need_line = [&](const char* what) {
    if (!lines.next(line))
      throw parse_error(source, lines.line_number() + 1, "", std::string("truncated: expected ") + what);
  };

  trc_file out;
  trc_header& h = out.header;
  need_line("the PathFileType line");
  d::parse_first_line(line, lines.line_number(), source, h);

  need_line("the header keys (DataRate, NumFrames, ...)");
  const auto keys = nonempty_fields(line, "\t");
  need_line("the header values");
  const std::size_t values_line = lines.line_number();
  const auto values = nonempty_fields(line, "\t");
  if (keys.size() != values.size())
    throw parse_error(source, values_line, "",
                      std::to_string(keys.size()) + " header keys on line " + std::to_string(values_line - 1) + " but " +
                          std::to_string(values.size()) + " values");
  std::optional<double> rate;
  std::optional<index_t> num_frames, num_markers;
  std::optional<std::string> units;
  std::vector<std::string_view> seen;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string key(keys[i]);
    const std::string_view v = values[i];
    if (std::find(std::begin(d::keys), std::end(d::keys), keys[i]) == std::end(d::keys))
      throw parse_error(source, values_line - 1, key,
                        "unknown header key; expected DataRate, CameraRate, NumFrames, NumMarkers, Units, OrigDataRate, "
                        "OrigDataStartFrame, OrigNumFrames");
    if (std::find(seen.begin(), seen.end(), keys[i]) != seen.end())
      throw parse_error(source, values_line - 1, key, "header key given twice");
    seen.push_back(keys[i]);
    auto number = [&](bool positive) {
      const auto x = parse_double(v);
      if (!x || !std::isfinite(*x) || (positive && !(*x > 0)))
        throw parse_error(source, values_line, key,
                          std::string(positive ? "expected a positive number" : "expected a number") + ", got '" +
                              std::string(cell_excerpt(v)) + "'");
      return *x;
    };
    auto count = [&] {
      const auto n = parse_integer<index_t>(v);
      if (!n || *n < 0)
        throw parse_error(source, values_line, key, "expected a non-negative integer, got '" + std::string(cell_excerpt(v)) + "'");
      return *n;
    };
    if (key == "DataRate") rate = number(true);
    else if (key == "CameraRate") h.camera_rate = number(false);
    else if (key == "NumFrames") num_frames = count();
    else if (key == "NumMarkers") num_markers = count();
    else if (key == "OrigDataRate") h.orig_data_rate = number(false);
    else if (key == "OrigDataStartFrame") h.orig_data_start_frame = count();
    else if (key == "OrigNumFrames") h.orig_num_frames = count();
    else {  // Units
      if (!d::valid_units(v))
        throw parse_error(source, values_line, key, "expected m, cm or mm, got '" + std::string(cell_excerpt(v)) + "'");
      units = std::string(v);
    }
  }
  for (const char* required : {"DataRate", "NumFrames", "NumMarkers", "Units"})
    if (std::find(seen.begin(), seen.end(), std::string_view(required)) == seen.end())
      throw parse_error(source, values_line - 1, required, "missing header key");

  need_line("the marker names (Frame# Time ...)");
  const std::size_t names_line = lines.line_number();
  const auto labels = nonempty_fields(line, "\t");
  if (labels.size() < 2 || labels[0] != "Frame#" || labels[1] != "Time")
    throw parse_error(source, names_line, "", "expected the marker names line to start with Frame# and Time");
  std::vector<std::string> names(labels.begin() + 2, labels.end());
  const auto markers = static_cast<index_t>(names.size());
  if (markers != *num_markers)
    throw parse_error(source, names_line, "NumMarkers",
                      "NumMarkers is " + std::to_string(*num_markers) + " but " + std::to_string(markers) +
                          " marker names follow Frame# and Time");
  need_line("the coordinate labels (X1 Y1 Z1 ...)");
  const auto coords = nonempty_fields(line, "\t");
  if (static_cast<index_t>(coords.size()) != 3 * markers)
    throw parse_error(source, lines.line_number(), "",
                      "expected 3 x NumMarkers = " + std::to_string(3 * markers) + " coordinate labels (X1 Y1 Z1 ...), found " +
                          std::to_string(coords.size()));

  // The data rows: counted first, so that memory is allocated for what the file holds, not for
  // what its header claims.
  struct row_ref {
    std::string_view text;
    std::size_t line;
  };
  std::vector<row_ref> rows;
  rows.reserve(static_cast<std::size_t>(std::min<index_t>(*num_frames, static_cast<index_t>(text.size() / 4 + 1))));
  while (lines.next(line))
    if (!is_blank(line)) rows.push_back({line, lines.line_number()});

  const auto frames = static_cast<index_t>(rows.size());
  out.trajectory = MarkerTrajectory(std::move(names), frames, *rate, *units);
  MarkerTrajectory& t = out.trajectory;
  const auto& marker_names = t.marker_names();
  const std::size_t cells = 2 + 3 * static_cast<std::size_t>(markers);
  double* values_out = t.data().data();
  std::vector<index_t> frame_numbers(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string_view row = rows[r].text;
    const std::size_t number = rows[r].line;
    const char* p = row.data();
    const char* const end = p + row.size();
    bool more = true;  // false once the last cell of the line has been taken
    for (std::size_t c = 0; c < cells; ++c) {
      if (c >= 2 && more) {
        // Fast path for a coordinate: a bare number ended by a tab or the end of the line.
        const auto [q, ec] = std::from_chars(p, end, *values_out);
        if (ec == std::errc() && (q == end || *q == '\t')) {
          ++values_out;
          more = q != end;
          p = more ? q + 1 : end;
          continue;
        }
      }
      if (!more)
        throw parse_error(source, number, "",
                          "expected " + std::to_string(cells) + " cells (Frame#, Time and 3 x " + std::to_string(markers) +
                              " coordinates), found " + std::to_string(c));
      const char* tab = static_cast<const char*>(std::memchr(p, '\t', static_cast<std::size_t>(end - p)));
      const char* cell_end = tab ? tab : end;
      const std::string_view cell(p, static_cast<std::size_t>(cell_end - p));
      more = tab != nullptr;
      p = tab ? tab + 1 : end;
      if (c == 0) {
        const auto f = parse_integer<index_t>(cell);
        if (!f) throw parse_error(source, number, "Frame#", "expected an integer, got '" + std::string(cell_excerpt(cell)) + "'");
        frame_numbers[r] = *f;
      } else if (c == 1) {
        const auto time = parse_double(cell);
        if (!time || !std::isfinite(*time))
          throw parse_error(source, number, "Time", "expected a number, got '" + std::string(cell_excerpt(cell)) + "'");
        t.times()[r] = *time;
      } else if (!parse_number_cell(cell, *values_out++)) {
        const std::size_t m = (c - 2) / 3;
        throw parse_error(source, number, marker_names[m] + "." + "XYZ"[(c - 2) % 3],
                          "expected a number or an empty cell, got '" + std::string(cell_excerpt(cell)) + "'");
      }
    }
    // Trailing tabs and spaces are tolerated, more cells are not.
    if (more && !is_blank(std::string_view(p, static_cast<std::size_t>(end - p))))
      throw parse_error(source, number, "",
                        "more than the " + std::to_string(cells) + " cells of Frame#, Time and 3 x " +
                            std::to_string(markers) + " coordinates");
  }
  if (frames != *num_frames)
    throw parse_error(source, values_line, "NumFrames",
                      "NumFrames is " + std::to_string(*num_frames) + " but the file has " + std::to_string(frames) +
                          " data rows");

  if (!frame_numbers.empty()) {
    t.set_first_frame(frame_numbers.front());
    for (std::size_t r = 0; r < frame_numbers.size(); ++r)
      if (frame_numbers[r] != frame_numbers.front() + static_cast<index_t>(r)) {
        h.frame_numbers = std::move(frame_numbers);
        break;
      }
  }
  return out;
}

/// Reads a TRC file (mbk::io_error when unreadable, mbk::parse_error when malformed).
[[nodiscard]] inline trc_file read_trc_file(const std::filesystem::path& path) {
  return parse_trc(read_file_bytes(path).view(), path.string());
}

/// The markers of a TRC file; the other header fields go to *header when given.
[[nodiscard]] inline MarkerTrajectory read_trc(const std::filesystem::path& path, trc_header* header = nullptr) {
  trc_file f = read_trc_file(path);
  if (header) *header = std::move(f.header);
  return std::move(f.trajectory);
}

namespace detail::trc {

/// Estimated length of the text (text_buffer grows if it is short).
[[nodiscard]] inline std::size_t text_size(const MarkerTrajectory& t, int digits) {
  const auto cell = static_cast<std::size_t>(digits > 0 ? digits + 7 : 20);
  return 256 + 24 * static_cast<std::size_t>(t.markers()) +
         static_cast<std::size_t>(t.frames()) * (48 + 3 * static_cast<std::size_t>(t.markers()) * cell);
}

/// Writes the text of a TRC file for `t` into `out` (see format_trc).
inline void write_text(text_buffer& out, const MarkerTrajectory& t, const trc_header& h, const trc_write_options& options,
                       std::string_view file_name) {
  MBK_EXPECTS(valid_units(t.units()), "units", t.units(), "expected m, cm or mm");
  for (const auto& n : t.marker_names())
    MBK_EXPECTS(!n.empty() && n.find_first_of("\t\r\n") == std::string::npos && trim(n) == n, "marker name", n,
                "expected a non-empty name without tabs, line breaks or surrounding spaces");
  const std::string_view name = h.file_name.empty() ? file_name : std::string_view(h.file_name);
  MBK_EXPECTS(name.find_first_of("\r\n") == std::string_view::npos, "file name", name, "expected no line breaks");
  MBK_EXPECTS(h.frame_numbers.empty() || static_cast<index_t>(h.frame_numbers.size()) == t.frames(),
              "header.frame_numbers.size()", h.frame_numbers.size(), "expected 0 or the number of frames");

  const index_t frames = t.frames(), markers = t.markers();
  const int digits = options.significant_digits;
  std::string head = "PathFileType\t" + std::to_string(h.path_file_type) + '\t' + h.path_format + '\t';
  head += name;
  head += "\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  append_double(head, t.rate_hz());
  head += '\t';
  append_double(head, h.camera_rate.value_or(t.rate_hz()));
  head += '\t' + std::to_string(frames) + '\t' + std::to_string(markers) + '\t' + t.units() + '\t';
  append_double(head, h.orig_data_rate.value_or(t.rate_hz()));
  head += '\t' + std::to_string(h.orig_data_start_frame.value_or(0)) + '\t' +
          std::to_string(h.orig_num_frames.value_or(frames)) + '\n';
  // Pose2Sim's layout of the label lines: names 3 cells apart, two tabs after the last one.
  head += "Frame#\tTime\t";
  for (index_t m = 0; m < markers; ++m) {
    if (m > 0) head += "\t\t\t";
    head += t.marker_names()[static_cast<std::size_t>(m)];
  }
  head += "\t\t\n\t\t";
  for (index_t m = 1; m <= markers; ++m) {
    const std::string i = std::to_string(m);
    if (m > 1) head += '\t';
    head += "X" + i + "\tY" + i + "\tZ" + i;
  }
  head += '\n';
  out.append(head);
  const auto data = t.data();
  const auto channels = static_cast<std::size_t>(3 * markers);
  for (index_t f = 0; f < frames; ++f) {
    const auto i = static_cast<std::size_t>(f);
    out.append_integer(h.frame_numbers.empty() ? t.first_frame() + f : h.frame_numbers[i]);
    out.append('\t');
    out.append_number_cell(t.times()[i], digits);
    out.append_cells(data.subspan(i * channels, channels), digits);  // missing: empty cells
    out.append('\n');
    out.end_row();
  }
}

}  // namespace detail::trc

/// The text of a TRC file for `t`. `file_name` fills line 1 when header.file_name is empty.
/// Throws mbk::invalid_argument for what a TRC file cannot hold (a marker name with a tab or a
/// line break, or with surrounding spaces; units other than m, cm, mm).
[[nodiscard]] inline std::string format_trc(const MarkerTrajectory& t, const trc_header& h = {},
                                            const trc_write_options& options = {}, std::string_view file_name = {}) {
  std::string text;
  text.reserve(detail::trc::text_size(t, options.significant_digits));
  text_buffer out(std::size_t{1} << 20, [&](std::string_view piece) { text += piece; });
  detail::trc::write_text(out, t, h, options, file_name);
  out.flush();
  return text;
}

/// Writes `t` as a TRC file atomically (io::atomic_file_writer), in 1 MB pieces.
inline void write_trc(const std::filesystem::path& path, const MarkerTrajectory& t, const trc_header& h = {},
                      const trc_write_options& options = {}) {
  atomic_file_writer file(path);
  text_buffer out(std::size_t{1} << 20, [&](std::string_view piece) { file.write(piece); });
  detail::trc::write_text(out, t, h, options, path.filename().string());
  out.flush();
  file.commit();
}

}  // namespace mbk::io
