// What became of a landmark on a frame, in words for the operator: "used", or why not, with
// the numbers that say by how much (verification table, vantage-track's reports).
#pragma once

#include <string>

#include "core/runtime/drift_corrector.h"

namespace vantage {

// "used", "out of view", "below threshold", "on window border", "outlier", "rejected jump",
// "too few agree".
const char* observationStateName(ObservationState state);

// One line: "similarity 0.62 below the threshold 0.80 (by 0.18)", "peak on the border of the
// +-5 x +-3 px search window (offset +5.0, -1.2 px): the error is larger than the window",
// "correction 0.42 deg from the others' median (bound 0.05 deg)", ...
std::string observationReason(const LandmarkObservation& obs, const CompensatorOptions& options);

// Said once per frame when peaks lie on the window border: the error seen is larger than
// the search window, and what re-acquisition does about it; "" when no peak is on it.
std::string searchWindowAdvice(const FrameResult& result, const CompensatorOptions& options);

}  // namespace vantage
