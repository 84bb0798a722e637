// A wireframe model from polylines traced as directions from the viewpoint (vantage-trace
// build and the tool's Trace mode): a building edge seen along directions d at an assumed
// distance lies at viewpoint + d * distance.
#pragma once

#include <string>
#include <vector>

#include "core/vision/wireframe.h"

namespace vantage {

struct TracedLine {
  std::vector<Vec3> directionsW;  // unit directions from the viewpoint, W frame
  double distanceM = 100.0;       // how far the edge is assumed to be
  // When set, each direction's own distance (the edge on a plane), one per direction.
  std::vector<double> distancesM;
};

// One segment per pair of consecutive directions, its ends at viewpointW + d * distance.
Wireframe tracedWireframe(const std::string& name, const std::vector<TracedLine>& lines,
                          const Vec3& viewpointW = Vec3::Zero());

}  // namespace vantage
