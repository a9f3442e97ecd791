// Inputs found by the libFuzzer targets (fuzz/, scripts/fuzz.sh), kept so that each finding stays
// fixed. Every case states what went wrong and what the parser must do now.
#include <catch2/catch.hpp>

#include <string>

#include "formats_support.hpp"
#include "mbk/io/json_reader.hpp"
#include "mbk/io/openpose.hpp"

using mbk::test::parse_failure;

TEST_CASE("fuzz_openpose: NUL bytes after a document are rejected", "[fuzz-regression][json]") {
  // Found by fuzz_openpose's differential check: nlohmann_json accepts this (its lexer ends the
  // input at a NUL byte); RFC 8259 allows no NUL outside a string, so json_reader must refuse it.
  const std::string input("{\"verosni\": 1.3}\0\0\0nttrues_3d\": []}]}", 37);
  const auto e = parse_failure([&] {
    mbk::io::json_reader j(input, "crash-6af427c7.json");
    j.skip_value();
    j.end();
  });
  CHECK_THAT(e.message(), Catch::Contains("unexpected text after the end of the document"));
  CHECK_THROWS_AS(mbk::io::parse_openpose(input, "crash-6af427c7.json", mbk::body_25b), mbk::parse_error);
}
