#pragma once
// The median of a sample, by partial sorting (std::nth_element: O(n), the sample reordered):
// the middle value for an odd count, the mean of the two middle values for an even one (as
// numpy.median), NaN for an empty sample.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>

namespace mbk {

[[nodiscard]] inline double median_in_place(std::span<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));  // the lower middle: the largest below mid
}

}  // namespace mbk
