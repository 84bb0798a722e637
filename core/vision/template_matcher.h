// Template capture and matching for landmark detection (paper 3.3-3.4).
//
// Patches are sampled in the roll-removed frame: patch offset (du, dv) from the patch
// centre sits at image position centre + du (cos r, sin r) + dv (-sin r, cos r) for roll r
// (docs/conventions.md, eq. (1)). The centre of a W x H patch is at index ((W-1)/2, (H-1)/2).
#pragma once

#include <opencv2/core.hpp>

#include "core/sensor/camera.h"

namespace vantage {

enum class MatchScore { kSsd, kZncc };

// Samples a rotated patch of `size` into out (CV_8UC1; reallocated only when its size or
// type differ) from an 8-bit grey image with sub-pixel bilinear interpolation (weights in
// 1/256 px). Returns false (and leaves out unspecified) when any sample would fall outside
// the image's pixel centres, [0, cols - 1] x [0, rows - 1].
bool sampleRotatedPatch(const cv::Mat& image, const Vec2& centrePx, double rollDeg, cv::Size size,
                        cv::Mat& out);

// Like sampleRotatedPatch with general axes: patch offset (du, dv) samples the image at
// centre + axes * (du, dv). sampleRotatedPatch is the case axes = [cos r, -sin r; sin r, cos r].
bool sampleAffinePatch(const cv::Mat& image, const Vec2& centrePx, const Eigen::Matrix2d& axes,
                       cv::Size size, cv::Mat& out);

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

// Similarity (see MatchOptions) at every placement of tmpl in target, the surface that
// matchTemplate searches: CV_64FC1 of (target.rows - tmpl.rows + 1) x (target.cols -
// tmpl.cols + 1), element (y, x) for the template's top-left corner at target pixel (x, y),
// so the centre element is offset (0, 0). Costs an allocation; for display and tests.
cv::Mat matchSimilarityMap(const cv::Mat& target, const cv::Mat& tmpl, MatchScore score);

// Coarse-to-fine search for reacquiring a lost landmark in a target much larger than the
// template (for +-50 px: a 150 x 150 target for a 50 x 50 template). A full search on the
// coarsest level of a Gaussian pyramid (cv::pyrDown, coarsest template side >= 12 px), then
// +-2 px refinements down to full resolution, where the result is found as in matchTemplate.
// onBorder refers to the whole target's search window; distinctiveness is taken from the
// coarsest level's full map (its 3x3 is about +-2^levels px at full resolution), since the
// fine levels only see the neighbourhood of the peak.
MatchResult matchTemplateWide(const cv::Mat& target, const cv::Mat& tmpl,
                              const MatchOptions& options);

// Template quality (paper 3.3, "texture" and "uniqueness").
struct TemplateQuality {
  double texture = 0.0;     // mean squared gradient magnitude, grey levels^2 per px
  double uniqueness = 0.0;  // 1 - best similarity found away from the true peak in the
                            // target: 0 = a copy nearby, 1 = nothing alike
  // The same over the runtime's re-acquisition range, at half resolution (captureLandmark);
  // 1 where it was not judged. A window grid's next window is here, not in the target.
  double reacquisitionUniqueness = 1.0;
  bool weakTexture = false;
  bool weakUniqueness = false;
};

// How assessTemplate judges a template.
//
// Texture: central differences of pure sensor noise of standard deviation sigma give a
// texture of sigma^2 (4 for a camera's typical 2 grey levels); below 16 (an RMS gradient of
// 4 grey levels per px, twice the noise's) a template is mostly noise, haze or sky.
constexpr double kWeakTextureBelow = 16.0;
//
// Uniqueness ignores the true peak's main lobe, found along the u and v axes from the peak:
// up to the first offset each way where the similarity falls below a level, and every
// offset inside that box. A fixed neighbourhood would not do: blur and magnification (a
// landmark seen through a lens, a view rendered from a coarser panorama) widen the lobe
// to several pixels, where a smooth template still scores high just from being near its
// peak. The level is a normalised correlation rho of 0.5: for a stationary texture SSD
// similarity is 2 rho - 1 and ZNCC is rho. Where the similarity does not fall below the
// level along an axis within the target (an edge along it, or blur wider than the window),
// the template cannot be told from its own shifted copies: uniqueness 0.
constexpr double kMainLobeLevelSsd = 0.0;
constexpr double kMainLobeLevelZncc = 0.5;
// A competitor outside the lobe with rho >= 0.8 makes a template weak: for SSD it would
// itself pass the default MatchOptions::minSimilarity (0.6 = 2 * 0.8 - 1).
constexpr double kWeakUniquenessBelowSsd = 0.4;
constexpr double kWeakUniquenessBelowZncc = 0.2;
inline double weakUniquenessBelow(MatchScore score) {
  return score == MatchScore::kSsd ? kWeakUniquenessBelowSsd : kWeakUniquenessBelowZncc;
}

// Quality of a template against a target of any size larger than the template, centred on
// its own capture point (the runtime's search window, or a wider one for the selector).
// A flat template has texture 0 and uniqueness 0 (it matches everything equally).
TemplateQuality assessTemplate(const cv::Mat& tmpl, const cv::Mat& targetAroundCapture,
                               MatchScore score);

namespace detail {
// Test hook: false makes every function above use the portable scalar kernels instead of the
// AVX2 ones (which are used only where the CPU has AVX2). Process-wide; both give identical
// results.
void setSimdEnabled(bool enabled);
bool simdActive();  // AVX2 kernels in use now (enabled and supported by this CPU)
}  // namespace detail

}  // namespace vantage
