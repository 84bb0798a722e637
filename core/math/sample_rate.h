// The rate of a stream of timestamps, robust to a few late or dropped samples.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vantage {

// 1e9 / the median gap between consecutive times (ns); 0 with fewer than two times or a
// median gap that is not positive.
inline double medianRateHz(const std::vector<int64_t>& timesNs) {
  if (timesNs.size() < 2) return 0.0;
  std::vector<int64_t> gaps;
  for (size_t i = 1; i < timesNs.size(); ++i) gaps.push_back(timesNs[i] - timesNs[i - 1]);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2),
                   gaps.end());
  const int64_t median = gaps[gaps.size() / 2];
  return median > 0 ? 1e9 / static_cast<double>(median) : 0.0;
}

}  // namespace vantage
