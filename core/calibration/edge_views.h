// The views an edge fit of theta_SV uses (core/calibration/edge_refinement.h): frames kept
// while the head looked around, each with the sensor's output at its time. A frame is kept
// when the head was still (a moving head's frame and sensor sample disagree by the latency
// times the speed) and it looks somewhere no kept view looks; when the set is full, the
// view closest to another makes room for one that widens it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/calibration/edge_refinement.h"
#include "core/sensor/source.h"

namespace vantage {

struct EdgeViewRules {
  double stillSec = 0.25;         // the head counts as still over this window before a frame
  double maxRateDegPerSec = 2.0;  // ... when it turned less than this on average
  double minSeparationDeg = 3.0;  // from every kept view (the sensor's orientation)
  int maxViews = 30;
  int minEdges = 20;  // edges the wireframe meets in the frame at the current calibration
  std::string check() const;
};

// Why the last offered frame was or was not kept, for the operator.
enum class ViewOffer { kKept, kReplaced, kMoving, kSeen, kFewEdges, kNoSensor };

// The kept views' spread of head tilt as the current calibration sees it.
struct EdgeViewSpread {
  int views = 0;
  double pitchSpreadDeg = 0.0, rollSpreadDeg = 0.0;
  double largestTiltDeg = 0.0;  // the most any view leans from level (pitch and roll together)
};

class EdgeViewCollector {
 public:
  explicit EdgeViewCollector(const EdgeViewRules& rules = {});

  // Offers the frame at tNs (smoothedForAlignment of it, kept by reference) with the
  // sensor's samples around it (ascending; those over the last stillSec decide whether the
  // head was still), the edges the wireframe met in it and the sensor's azimuth turned
  // through so far (EdgeView::azimuthTurnedDeg).
  ViewOffer offer(int64_t tNs, const cv::Mat& smoothed, const std::vector<SensorSample>& samples,
                  int edgesFound, double azimuthTurnedDeg = 0.0);
  const std::vector<EdgeView>& views() const { return views_; }
  void clear() { views_.clear(); }
  EdgeViewSpread spread(const SensorCalibration& calibration) const;
  const EdgeViewRules& rules() const { return rules_; }

 private:
  EdgeViewRules rules_;
  std::vector<EdgeView> views_;
};

// What the operator can do to make the views pin theta_SV down; "" when they can.
std::string edgeViewAdvice(const EdgeViewSpread& spread, int minViews);

}  // namespace vantage
