// Chained landmark registration. Landmarks chosen from frames all over a recording are
// first captured at the sensor's orientation of their frame, with whatever the sensor had
// drifted by then (the gyro's scale-factor error alone is 0.1 deg per 100 deg turned).
// Registering them again in time order from the calibration on, with a DriftCorrector
// tracking the landmarks registered so far, captures each one at the corrected orientation,
// so that all of them agree with the calibration view rather than with the drift of their
// moment. Between the chosen landmarks, helper landmarks (the strongest corners of the frame,
// never exported) carry the chain wherever fewer than three landmarks are in use. Landmarks
// are captured only in frames where the correction is current (a landmark was used, or the
// calibration was moments ago); a chosen landmark first seen elsewhere waits and is found
// again by a wide search in the next such frame.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/recording.h"
#include "core/site/site.h"
#include "core/vision/landmark_selector.h"

namespace vantage {

struct RegistrationReport {
  int registered = 0;
  int failed = 0;                     // could not be captured again at the corrected orientation
  int helpers = 0;                    // helper landmarks registered to carry the chain
  double largestShiftDeg = 0;         // largest change of a landmark's direction
  std::vector<bool> registeredFlags;  // per chosen landmark: registered again
  std::vector<Landmark> helperLandmarks;  // the helpers, as registered (for the adjustment)
};

// Re-captures `chosen` (candidates found in `recording` with frameIndex set) in frame order,
// replaying frames from fromFrame (the calibration frame) with the site's calibration and
// its existing landmarks. Candidates that cannot be captured again keep their first capture
// and are flagged in the report: they disagree with the others and should not be used.
// Returns the landmarks in the order of `chosen`.
std::vector<Landmark> registerLandmarksInOrder(const Site& site, const Recording& recording,
                                               const std::vector<LandmarkCandidate>& chosen,
                                               int64_t fromFrame, RegistrationReport* report);

}  // namespace vantage
