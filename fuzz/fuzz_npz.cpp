// Fuzzes the NPZ reader (ZIP central directory, ZIP64, stored and deflated members, CRC, NPY
// members): any bytes either read or raise parse_error, for every member.
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "mbk/io/npz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const mbk::io::npz_file npz(std::string(reinterpret_cast<const char*>(data), size), "fuzz.npz");
    for (const auto& name : npz.names()) {
      try {
        (void)npz.read(name);
      } catch (const mbk::parse_error&) {
      }
    }
  } catch (const mbk::parse_error&) {
  }
  return 0;
}
