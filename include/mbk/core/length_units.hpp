#pragma once
// Length units of trajectories (TRC's Units field) in metres.

#include <string>

#include "mbk/core/error.hpp"

namespace mbk {

/// Metres per unit of "m", "cm" or "mm"; throws mbk::invalid_argument for anything else.
[[nodiscard]] inline double metres_per_length_unit(const std::string& units) {
  if (units == "m") return 1.0;
  if (units == "cm") return 1e-2;
  if (units == "mm") return 1e-3;
  throw_invalid_argument("trajectory units", units, "expected m, cm or mm");
}

}  // namespace mbk
