// Advice on a site that is valid but will track poorly: weak landmarks, landmarks bunched
// in one part of the horizon, too few of them. Export and `vantage-site validate` print it
// and still write or pass the site.
#pragma once

#include <string>
#include <vector>

#include "core/site/site.h"

namespace vantage {

struct SiteWarning {
  std::string pointer;  // JSON Pointer of what it is about ("/landmarks/3"; "" for the site)
  std::string message;
  std::string toString() const { return pointer.empty() ? message : pointer + ": " + message; }
};

// An empty horizon sector wider than this (no enabled landmark in it) is warned about.
inline constexpr double kWarnEmptySectorDeg = 180.0;

std::vector<SiteWarning> siteWarnings(const Site& site);

// "landmark 3 'roof step'": how the warnings name a landmark.
std::string landmarkName(const Landmark& landmark);

}  // namespace vantage
