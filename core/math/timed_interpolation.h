// Orientation at a time between timed samples: the one lookup that sensor streams, ground
// truth and imported datasets share. Samples have an int64_t tNs and are in increasing time.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/math/rotation.h"

namespace vantage {

enum class OutsideSpan {
  kNone,  // nullopt before the first sample and after the last
  kHold,  // the first (last) sample's orientation
};

// The orientation quatOf(sample) at tNs: a sample's own where tNs is its time, otherwise
// the slerp between the samples either side (not renormalised: callers pick normalized()
// or canonical()). nullopt when there are no samples, or outside their span with kNone.
template <class Sample, class QuatOf>
std::optional<Quat> slerpAtTime(const std::vector<Sample>& samples, int64_t tNs, QuatOf quatOf,
                                OutsideSpan outside) {
  if (samples.empty()) return std::nullopt;
  if (tNs < samples.front().tNs || tNs > samples.back().tNs) {
    if (outside == OutsideSpan::kNone) return std::nullopt;
    return quatOf(tNs < samples.front().tNs ? samples.front() : samples.back());
  }
  // The first sample after tNs; the one before it is at or before tNs.
  const auto after = std::upper_bound(samples.begin(), samples.end(), tNs,
                                      [](int64_t t, const Sample& s) { return t < s.tNs; });
  const Sample& before = *(after - 1);
  if (before.tNs == tNs || after == samples.end()) return quatOf(before);
  const double f =
      static_cast<double>(tNs - before.tNs) / static_cast<double>(after->tNs - before.tNs);
  return quatOf(before).slerp(f, quatOf(*after));
}

}  // namespace vantage
