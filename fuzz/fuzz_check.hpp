#pragma once
// What every fuzz target asserts: a parser either returns or throws mbk::parse_error (or
// mbk::io_error / mbk::invalid_argument where documented); anything else - a crash, a sanitizer
// report, another exception, a broken round trip - aborts the run and is a finding.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>

namespace mbk::fuzz {

[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what);
  std::abort();
}

/// Exact equality of two value sequences with NaN equal to NaN.
template <class A, class B>
[[nodiscard]] bool same_values(std::span<A> a, std::span<B> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

}  // namespace mbk::fuzz
