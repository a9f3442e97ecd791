#pragma once
// Included before everything else in every translation unit of test_nn (CMake -include):
// Eigen's assertions throw instead of aborting (and stay on under NDEBUG), and
// EIGEN_RUNTIME_NO_MALLOC lets a test forbid heap allocation by Eigen in a region with
// Eigen::internal::set_is_malloc_allowed(false), which then raises eigen_assertion.

#include <stdexcept>

namespace mbk::test {
struct eigen_assertion : std::logic_error {
  using std::logic_error::logic_error;
};
}  // namespace mbk::test

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                                                     \
  do {                                                                      \
    if (!static_cast<bool>(x)) throw ::mbk::test::eigen_assertion(#x);      \
  } while (false)
