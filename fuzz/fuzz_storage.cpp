// Fuzzes parse_storage (.mot / .sto): any text either parses or raises parse_error; a parsed file
// written back with format_storage parses to the same columns, times, values and header.
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "mbk/io/storage_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mbk::io::storage_file f;
  try {
    f = mbk::io::parse_storage(text, "fuzz.mot");
  } catch (const mbk::parse_error&) {
    return 0;
  }
  std::string again;
  try {
    again = mbk::io::format_storage(f.storage, f.header);
  } catch (const mbk::invalid_argument&) {
    return 0;  // documented: names and notes a storage header cannot carry are refused on writing
  }
  const mbk::io::storage_file g = mbk::io::parse_storage(again, "again.mot");  // must not throw
  if (f.storage.column_names() != g.storage.column_names() || f.storage.in_degrees() != g.storage.in_degrees() ||
      !mbk::fuzz::same_values(f.storage.times(), g.storage.times()) ||
      !mbk::fuzz::same_values(f.storage.data(), g.storage.data()) || !(f.header == g.header))
    mbk::fuzz::finding("storage round trip changed the file");
  return 0;
}
