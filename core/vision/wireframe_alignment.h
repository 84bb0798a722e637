// How well a wireframe sits on the edges of the images it is drawn over: for samples along
// every projected segment, the distance along the segment's normal to the strongest
// intensity edge nearby. Used to check traced building models against the panorama they
// were traced from (docs/tracing-models.md).
#pragma once

#include <vector>

#include "core/sensor/panorama.h"
#include "core/vision/wireframe.h"

namespace vantage {

struct AlignmentOptions {
  double sampleStepPx = 4.0;    // between samples along a projected segment
  double endMarginPx = 10.0;    // no samples this close to a polyline's ends (corners)
  double searchPx = 20.0;       // the edge is looked for within +-searchPx along the normal
  double minGradient = 3.0;     // grey levels per px; weaker maxima are no edge
  double imageMarginPx = 24.0;  // no samples whose search leaves the image
};

struct AlignmentStats {
  int samples = 0;             // samples with an edge found
  int samplesWithoutEdge = 0;  // samples where the search found no gradient above minGradient
  double medianPx = 0, p90Px = 0;
  double medianDeg = 0, p90Deg = 0;  // the same through the camera's focal length
};

// The image as the edge search reads it: float grey levels smoothed by a Gaussian of 1 px
// sigma. Made once per frame when the same frame is searched many times (a fit).
cv::Mat smoothedForAlignment(const cv::Mat& image);

// One sample along a drawn wireframe segment and the edge found across it.
struct EdgeSample {
  int segment = -1;                // index in the wireframe's segments
  Vec2 pixelPx = Vec2::Zero();     // the sample on the drawn segment
  Vec2 normal = Vec2::Zero();      // unit, perpendicular to the drawn segment (image px)
  Vec3 directionW = Vec3::Zero();  // unit world direction of the sample from the viewpoint
  double alongSegment = 0.0;       // where on the segment: 0 at aW, 1 at bW
  bool found = false;              // an edge above minGradient within +-searchPx
  double offsetPx = 0.0;           // signed: the edge is at pixelPx + offsetPx * normal
  double gradient = 0.0;           // grey levels per px at the edge
};

// The samples of the projected wireframe (every sampleStepPx along each segment, not within
// endMarginPx of its ends nor imageMarginPx of the image border) and the strongest edge
// across each in `smoothed` (smoothedForAlignment of an image of the camera's size).
std::vector<EdgeSample> edgeSamples(const Wireframe& wireframe, const PinholeCamera& camera,
                                    const Mat3& R_VW, const Vec3& viewpointW,
                                    const cv::Mat& smoothed, const AlignmentOptions& options = {});

// Offsets (px, >= 0) of the strongest edge from each sample of the projected wireframe in
// `image` (8-bit grey, the camera's size). Samples without an edge are left out and counted.
std::vector<double> edgeOffsetsPx(const Wireframe& wireframe, const PinholeCamera& camera,
                                  const Mat3& R_VW, const Vec3& viewpointW, const cv::Mat& image,
                                  const AlignmentOptions& options = {},
                                  int* samplesWithoutEdge = nullptr);

// Renders the panorama at each orientation and pools edgeOffsetsPx over all views.
AlignmentStats measureAlignment(const Wireframe& wireframe, const PanoramaCamera& renderer,
                                const std::vector<Mat3>& R_VWs, const Vec3& viewpointW,
                                const AlignmentOptions& options = {});

}  // namespace vantage
