#pragma once
// Catch2 for test files that use Ceres. glog (which Ceres includes) defines CHECK as a fatal
// assertion and Catch2 defines CHECK as a non-fatal test assertion; both are system headers, so
// the one defined last wins without a warning. Ceres comes first here and Catch2 then redefines
// CHECK for the test code (glog's own inline code was expanded before). Include this instead of
// <catch2/catch.hpp>, before anything that includes Catch2.
#ifdef CATCH_VERSION_MAJOR
#error "support/catch_with_ceres.hpp must come before <catch2/catch.hpp>"
#endif
#include <ceres/ceres.h>

#include <catch2/catch.hpp>
