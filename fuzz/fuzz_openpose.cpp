// Fuzzes the JSON reader and the OpenPose parser: any bytes either parse or raise parse_error;
// the reader accepts exactly the documents nlohmann_json accepts (a differential check of the
// RFC 8259 grammar, below the reader's nesting limit; see below for NUL bytes).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "mbk/io/json_reader.hpp"
#include "mbk/io/openpose.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto f = mbk::io::parse_openpose(text, "fuzz.json", mbk::body_25b);
    if (f.values.size() != static_cast<std::size_t>(f.people() * 75)) mbk::fuzz::finding("openpose: wrong value count");
  } catch (const mbk::parse_error&) {
  }
  bool ours = true;
  bool too_deep = false;
  try {
    mbk::io::json_reader j(text, "fuzz.json");
    j.skip_value();
    j.end();
  } catch (const mbk::parse_error& e) {
    ours = false;
    too_deep = e.message().find("nesting deeper") != std::string::npos;
  }
  // nlohmann_json stops at a NUL byte outside strings (a lexer quirk); RFC 8259 allows NUL nowhere
  // unescaped, so such input must be rejected whatever nlohmann says.
  if (text.find('\0') != std::string_view::npos) {
    if (ours) mbk::fuzz::finding("json_reader accepted a NUL byte");
  } else if (!too_deep && ours != nlohmann::json::accept(text)) {
    mbk::fuzz::finding("json_reader and nlohmann_json disagree");
  }
  return 0;
}
