#include "core/site/site_warnings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/math/direction.h"
#include "core/util/message_text.h"

namespace vantage {

namespace {

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

}  // namespace

std::string landmarkName(const Landmark& lm) {
  return "landmark " + std::to_string(lm.id) + (lm.label.empty() ? "" : " " + quote(lm.label));
}

std::vector<SiteWarning> siteWarnings(const Site& site) {
  std::vector<SiteWarning> out;
  std::vector<double> azimuths;
  for (size_t i = 0; i < site.landmarks.size(); ++i) {
    const Landmark& lm = site.landmarks[i];
    if (!lm.enabled) continue;
    azimuths.push_back(directionAzimuthDeg(lm.directionC0));
    const std::string at = "/landmarks/" + std::to_string(i);
    if (lm.quality.weakTexture)
      out.push_back(
          {at, landmarkName(lm) + format(": weak texture (%.1f, below %.0f): mostly noise, "
                                         "haze or sky, its matches will be noisy",
                                         lm.quality.texture, kWeakTextureBelow)});
    if (lm.quality.weakUniqueness) {
      const double weakBelow = weakUniquenessBelow(site.matcher.compensator.match.score);
      if (lm.quality.uniqueness < weakBelow || !(lm.quality.reacquisitionUniqueness < weakBelow))
        out.push_back(
            {at, landmarkName(lm) + format(": weak uniqueness (%.2f): something alike lies "
                                           "within its search window, it may match that",
                                           lm.quality.uniqueness)});
      else
        out.push_back({at, landmarkName(lm) +
                               format(": weak uniqueness over the re-acquisition range (%.2f): "
                                      "something alike (a window of a grid?) lies within +-%.0f "
                                      "px, a re-acquisition may take that",
                                      lm.quality.reacquisitionUniqueness,
                                      site.matcher.compensator.reacquireHalfRangePx)});
    }
  }
  const int minReliable = site.matcher.compensator.minReliable;
  if (azimuths.empty()) {
    out.push_back({"/landmarks", "no enabled landmark: the runtime cannot correct the drift"});
    return out;
  }
  if (static_cast<int>(azimuths.size()) < minReliable)
    out.push_back({"/landmarks", std::to_string(azimuths.size()) +
                                     " enabled landmark(s), fewer than the matcher's minimum of " +
                                     std::to_string(minReliable) + ": it never updates"});
  // The widest sector of the horizon without a landmark, walking the sorted azimuths round.
  std::sort(azimuths.begin(), azimuths.end());
  double widestDeg = 360.0 - (azimuths.back() - azimuths.front());
  double fromDeg = azimuths.back();
  for (size_t i = 1; i < azimuths.size(); ++i) {
    if (azimuths[i] - azimuths[i - 1] > widestDeg) {
      widestDeg = azimuths[i] - azimuths[i - 1];
      fromDeg = azimuths[i - 1];
    }
  }
  if (widestDeg > kWarnEmptySectorDeg) {
    const double spanDeg = 360.0 - widestDeg;
    const double firstDeg = std::remainder(fromDeg + widestDeg, 360.0);
    out.push_back({"/landmarks",
                   "all " + std::to_string(azimuths.size()) +
                       format(" enabled landmarks lie within %.0f deg of azimuth (%.0f to %.0f "
                              "deg): looking into the other %.0f deg there is no correction; add "
                              "landmarks there where the view has texture",
                              spanDeg, firstDeg, std::remainder(fromDeg, 360.0), widestDeg)});
  }
  return out;
}

}  // namespace vantage
