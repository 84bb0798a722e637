// Automatic correspondences for the calibration assistant (vantage-site estimate-theta-sv):
// distinctive features picked in a few frames of a recording, captured as temporary
// landmarks at the sensor-derived view, and found again by template matching in later
// frames around where the sensor predicts them. No truth is used. The feature directions
// are left unknown: the fit estimates them together with the calibration.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/calibration/calibration_assistant.h"
#include "core/io/recording.h"
#include "core/vision/landmark.h"

namespace vantage {

struct CorrespondenceOptions {
  int64_t fromFrame = 0;
  double seconds = 30.0;  // how much of the recording from fromFrame
  int everyFrames = 3;    // look at one frame in this many
  // New features are picked whenever fewer than this many are predicted in the view.
  int minFeaturesInView = 8;
  int featuresPerPick = 12;
  double minSeparationDeg = 3.0;  // between any two features
  // Search window around the predicted position, +- px: the prediction is off by the
  // theta_SV error times the tilt, the sensor latency during turns and the drift.
  int searchRadiusPx = 20;
  double minSimilarity = 0.8;  // matches below are not kept
  CaptureOptions capture;      // template size and score of the temporary landmarks

  std::string check() const;
};

struct CorrespondenceSet {
  std::vector<CalibrationObservation> observations;  // directions unknown
  int features = 0;                                  // temporary landmarks picked
  int frames = 0;                                    // frames looked at
  int picks = 0;                                     // frames features were picked in
  int attempts = 0;  // matches tried (feature predicted inside the image)
  int matches = 0;   // kept
  int64_t firstFrame = 0, lastFrame = 0;
};

// Collects correspondences over the window; `calibration` gives the predicted views
// (its theta_SV may be wrong: that is what the correspondences reveal).
CorrespondenceSet collectCorrespondences(const Recording& recording,
                                         const SensorCalibration& calibration,
                                         const CorrespondenceOptions& options);

}  // namespace vantage
