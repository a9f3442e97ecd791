// Fuzzes parse_trc: any text either parses or raises parse_error; a parsed file written back with
// format_trc (17 digits) parses to the same values, names, times and header.
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "mbk/io/trc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mbk::io::trc_file f;
  try {
    f = mbk::io::parse_trc(text, "fuzz.trc");
  } catch (const mbk::parse_error&) {
    return 0;
  }
  std::string again;
  try {
    again = mbk::io::format_trc(f.trajectory, f.header);
  } catch (const mbk::invalid_argument&) {
    return 0;  // documented: names with characters a TRC line cannot carry are refused on writing
  }
  const mbk::io::trc_file g = mbk::io::parse_trc(again, "again.trc");  // must not throw
  const auto& a = f.trajectory;
  const auto& b = g.trajectory;
  if (a.marker_names() != b.marker_names() || a.rate_hz() != b.rate_hz() || a.units() != b.units() ||
      a.first_frame() != b.first_frame() || !mbk::fuzz::same_values(a.times(), b.times()) ||
      !mbk::fuzz::same_values(a.data(), b.data()) || f.header.frame_numbers != g.header.frame_numbers ||
      f.header.orig_num_frames != g.header.orig_num_frames)
    mbk::fuzz::finding("trc round trip changed the file");
  return 0;
}
