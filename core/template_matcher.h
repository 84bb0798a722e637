// Template capture and matching for landmark detection (paper 3.3-3.4).
//
// Patches are sampled in the roll-removed frame: patch offset (du, dv) from the patch
// centre sits at image position centre + du (cos r, sin r) + dv (-sin r, cos r) for roll r
// (docs/conventions.md, eq. (1)). The centre of a W x H patch is at index ((W-1)/2, (H-1)/2).
#pragma once

#include <opencv2/core.hpp>

#include "core/camera.h"

namespace vantage {

enum class MatchScore { kSsd, kZncc };

// Samples a rotated patch of out.size() (CV_8UC1, preallocated by the caller or allocated
// here when empty) from an 8-bit grey image with sub-pixel bilinear interpolation. Returns
// false (and leaves out unspecified) when any sample would fall outside the image.
bool sampleRotatedPatch(const cv::Mat& image, const Vec2& centrePx, double rollDeg, cv::Size size,
                        cv::Mat& out);

struct MatchOptions {
  MatchScore score = MatchScore::kSsd;
  // Similarity below this is no detection. SSD similarity is 1 - SSD / sum((t - mean t)^2),
  // so a flat patch scores about 0 and a perfect match 1; ZNCC similarity is the ZNCC.
  double minSimilarity = 0.6;
};

struct MatchResult {
  bool reliable = false;         // similarity >= minSimilarity and peak not on the border
  Vec2 offsetPx = Vec2::Zero();  // sub-pixel (u, v) of the template centre from the
                                 // target centre, in the target's (roll-removed) axes
  double similarity = 0.0;       // at the integer peak; see MatchOptions
  double distinctiveness = 0.0;  // best minus the best similarity outside the peak's 3x3
  bool onBorder = false;         // integer peak on the edge of the search window
};

// Matches an N x N template inside an (N + 2m) x (N + 2n) target (both CV_8UC1) over the
// (2m + 1) x (2n + 1) offsets, with a parabola fit around the integer peak.
MatchResult matchTemplate(const cv::Mat& target, const cv::Mat& tmpl, const MatchOptions& options);

// Template quality (paper 3.3, "texture" and "uniqueness").
struct TemplateQuality {
  double texture = 0.0;     // mean squared gradient magnitude, grey levels^2 per px
  double uniqueness = 0.0;  // 1 - best similarity found away from the true peak in the
                            // target: 0 = a copy nearby, 1 = nothing alike
  bool weakTexture = false;
  bool weakUniqueness = false;
};

// Quality of a template against a target of any size larger than the template, centred on
// its own capture point (the runtime's search window, or a wider one for the selector).
TemplateQuality assessTemplate(const cv::Mat& tmpl, const cv::Mat& targetAroundCapture,
                               MatchScore score);

}  // namespace vantage
