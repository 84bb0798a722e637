// Automatic landmark choice (vantage-site auto-landmarks, the tool's suggestions):
// distinctive points (corner strength, uniqueness in the search window) that are well
// spread over azimuth, captured from frames whose orientation is known.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/math/direction.h"
#include "core/vision/landmark.h"

namespace vantage {

struct LandmarkSelectorOptions {
  int count = 10;
  int candidatesPerFrame = 30;    // strongest corners considered in each frame
  double borderPx = 8.0;          // beyond the template and search window
  double minSeparationDeg = 3.0;  // never two landmarks closer than this
  double maxElevationDeg = 60.0;
  CaptureOptions capture;

  std::string check() const;
};

struct LandmarkCandidate {
  Landmark landmark;
  Vec2 pixel = Vec2::Zero();
  int64_t frameIndex = 0;
  double cornerStrength = 0.0;  // Shi-Tomasi minimum eigenvalue at the pixel
  double score = 0.0;           // cornerStrength x uniqueness
};

// The candidates one frame (CV_8UC1) offers, captured at its orientation R_VW.
std::vector<LandmarkCandidate> findLandmarkCandidates(const cv::Mat& frame,
                                                      const PinholeCamera& camera, const Mat3& R_VW,
                                                      int64_t frameIndex,
                                                      const LandmarkSelectorOptions& options);

// The choice of options.count landmarks: the horizon is cut into as many equal azimuth
// sectors as there will be landmarks (with `existing`), each empty sector gets its best
// candidate (log score, less a little for high or low elevations), and what is left goes
// greedily to the best candidates far in azimuth from those already chosen.
std::vector<LandmarkCandidate> chooseLandmarks(std::vector<LandmarkCandidate> candidates,
                                               const LandmarkSelectorOptions& options,
                                               const std::vector<Landmark>& existing = {});

}  // namespace vantage
