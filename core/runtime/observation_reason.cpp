#include "core/runtime/observation_reason.h"

#include <cmath>
#include <cstdio>

namespace vantage {

namespace {

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

std::string windowText(const LandmarkObservation& obs, const CompensatorOptions& options) {
  if (obs.wideSearch)
    return "+-" + std::to_string(options.reacquireHalfRangePx) + " px re-acquisition window";
  return "+-" + std::to_string(options.searchHalfWidthPx) + " x +-" +
         std::to_string(options.searchHalfHeightPx) + " px search window";
}

}  // namespace

const char* observationStateName(ObservationState state) {
  switch (state) {
    case ObservationState::kOutOfView:
      return "out of view";
    case ObservationState::kBelowThreshold:
      return "below threshold";
    case ObservationState::kOnWindowBorder:
      return "on window border";
    case ObservationState::kOutlier:
      return "outlier";
    case ObservationState::kRejectedJump:
      return "rejected jump";
    case ObservationState::kTooFew:
      return "too few agree";
    case ObservationState::kUsed:
      return "used";
  }
  return "?";
}

std::string observationReason(const LandmarkObservation& obs, const CompensatorOptions& options) {
  switch (obs.state) {
    case ObservationState::kOutOfView:
      return "out of view (its search window does not fit inside the image)";
    case ObservationState::kBelowThreshold: {
      const double min = options.match.minSimilarity;
      return format("similarity %.3f below the threshold %.3f (by %.3f)", obs.match.similarity, min,
                    min - obs.match.similarity);
    }
    case ObservationState::kOnWindowBorder:
      return "peak on the border of the " + windowText(obs, options) +
             format(" (offset %+.1f, %+.1f px): the error is larger than the window",
                    obs.match.offsetPx.x(), obs.match.offsetPx.y());
    case ObservationState::kOutlier:
      return format("outlier: %+.3f deg from the other landmarks' median (bound %.3f deg)",
                    obs.outlierOffDeg, obs.outlierBoundDeg);
    case ObservationState::kRejectedJump:
      if (obs.innovationSigma > 0)
        return format("rejected jump: %.1f sigma from the prediction (gate %.1f)",
                      obs.innovationSigma, options.innovationGateSigma);
      return format("rejected jump: the update would be %+.3f deg (more than %.3f)",
                    obs.jumpStepDeg, options.maxStepDeg);
    case ObservationState::kTooFew:
      return "matched, but fewer than " + std::to_string(options.minReliable) +
             " landmark(s) agree: no update";
    case ObservationState::kUsed:
      return format("used (residual %.2f px)", obs.residualPx);
  }
  return "";
}

std::string searchWindowAdvice(const FrameResult& result, const CompensatorOptions& options) {
  int onBorder = 0;
  for (const LandmarkObservation& obs : result.landmarks)
    onBorder += obs.state == ObservationState::kOnWindowBorder;
  if (onBorder == 0) return "";
  std::string text = std::to_string(onBorder) + " peak(s) on the window border: the error is " +
                     "larger than the +-" + std::to_string(options.searchHalfWidthPx) + " x +-" +
                     std::to_string(options.searchHalfHeightPx) + " px search window";
  if (result.reacquiring)
    return text + "; re-acquiring over +-" + std::to_string(options.reacquireHalfRangePx) + " px";
  if (options.reacquire)
    return text + "; re-acquisition (+-" + std::to_string(options.reacquireHalfRangePx) +
           " px) starts after " + std::to_string(options.lostAfterFrames) +
           " frames without an update";
  return text + "; re-acquisition is off: widen the window (m, n) in the site's matcher";
}

}  // namespace vantage
