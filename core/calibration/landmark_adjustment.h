// Landmark adjustment: the chained registration (landmark_registration.h) captures each
// landmark at the correction of its moment, a filter's estimate from the landmarks seen
// before it. Where the head looked at a sector with no registered landmark for a while,
// that estimate carried the sensor's tilt error of the moment (measured: three of ten
// landmarks 0.26-0.45 deg off in elevation, the fibre-optic profile, city), and every later
// frame that sees only them is pinned to their error.
//
// The adjustment replays the recording once more with all landmarks and the chain's
// helpers, records where each one matched, and solves for every landmark's direction
// together with a correction per frame (a smoother, where the registration was a filter):
// matches are unit directions accurate to the matcher's sigma; between frames the correction
// wanders as the runtime's random walk; the calibration frame is where the correction is
// zero; the site's existing landmarks are held. A rotation-only bundle adjustment, like a
// panorama's, with the gyro's short-term accuracy between the frames and the loop the head
// closes when it comes back to a sector it saw.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/io/recording.h"
#include "core/site/site.h"
#include "core/vision/landmark.h"

namespace vantage {

struct LandmarkAdjustmentOptions {
  int frameStep = 2;                   // every n-th frame's matches are used (all are tracked)
  int searchHalfPx = 10;               // match search +-px: a landmark 0.5 deg off is 6 px off
  double huberPx = 1.0;                // matches further than this count less (Huber)
  double rejectPx = 3.0;               // and further than this after the first solve, not at all
  double maxShiftDeg = 2.0;            // a landmark moved further than this: the solve is refused
  double anchorSigmaDeg = 0.005;       // the correction at the calibration frame
  double landmarkPriorSigmaDeg = 2.0;  // keeps a landmark seen in few frames near its capture
  int iterations = 8;
  // theta_SV solved for as well (a theta_SV error shows as roll proportional to pitch, which
  // every frame with a landmark observes); only for a site without landmarks of its own,
  // whose directions were taken at the old theta_SV.
  bool estimateThetaSV = false;
  double thetaSVPriorSigmaDeg = 3.0;  // around the site's theta_SV
  // A theta_SV seen less sharply than this is kept as the site has it (an operator's by eye,
  // or estimate-theta-sv's, is as good) and the landmarks are solved for without it.
  double thetaSVMaxSigmaDeg = 0.25;
  std::function<void(int64_t frame, int64_t lastFrame)> progress;  // optional
};

struct LandmarkAdjustmentReport {
  bool ok = false;
  std::string why;       // when not ok: what is wrong; the landmarks come back unchanged
  int frames = 0;        // frames whose matches were used
  int observations = 0;  // matches used
  int rejected = 0;      // matches left out (beyond rejectPx)
  double rmsBeforePx = 0.0, rmsAfterPx = 0.0;      // of the kept matches
  std::vector<double> shiftDeg;                    // per landmark given: how far it moved
  bool thetaSVEstimated = false;                   // thetaSVDeg is the adjusted theta_SV
  double thetaSVDeg = 0.0, thetaSVSigmaDeg = 0.0;  // sigma also when it was kept
  std::string thetaSVNote;                         // why theta_SV was kept, when it was asked for
};

// Adjusts `landmarks` (those the site does not have yet) with `helpers` (moved too, then
// dropped), replaying `recording` from fromFrame, the calibration frame, with the site's
// calibration and matcher. The site's own landmarks are held where they are. Returns the
// landmarks with their directions (and capture orientations) adjusted; unchanged when the
// report is not ok. With options.estimateThetaSV the landmarks belong to the calibration
// with report->thetaSVDeg (SensorCalibration::setThetaSV), which the caller must then set.
std::vector<Landmark> adjustLandmarks(const Site& site, const Recording& recording,
                                      const std::vector<Landmark>& landmarks,
                                      const std::vector<Landmark>& helpers, int64_t fromFrame,
                                      const LandmarkAdjustmentOptions& options,
                                      LandmarkAdjustmentReport* report);

}  // namespace vantage
