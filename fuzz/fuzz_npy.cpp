// Fuzzes parse_npy: any bytes either parse or raise parse_error; a parsed array written back with
// format_npy parses to the same array.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "mbk/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  mbk::any_ndarray a;
  try {
    a = mbk::io::parse_npy(bytes, "fuzz.npy");
  } catch (const mbk::parse_error&) {
    return 0;
  }
  const std::string again = a.visit([](const auto& arr) { return mbk::io::format_npy(arr); });
  const mbk::any_ndarray b = mbk::io::parse_npy(again, "again.npy");  // must not throw
  if (b.type() != a.type() || b.shape() != a.shape()) mbk::fuzz::finding("npy round trip changed the header");
  const bool same = a.visit([&](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::value_type;
    return std::memcmp(x.data().data(), b.get<T>().data().data(), x.data().size_bytes()) == 0;
  });
  if (!same) mbk::fuzz::finding("npy round trip changed the data");
  return 0;
}
