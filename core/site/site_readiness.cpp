#include "core/site/site_readiness.h"

namespace vantage {

std::string siteRuntimeProblem(const Site& site, const std::string& siteName) {
  if (!site.calibrationInfo.calibrated)
    return "site " + siteName + " is not calibrated (run vantage-site calibrate)";
  int enabled = 0;
  for (const Landmark& lm : site.landmarks) enabled += lm.enabled;
  if (enabled == 0)
    return "site " + siteName + " has no landmark enabled (" +
           std::to_string(site.landmarks.size()) +
           " in the file; run vantage-site auto-landmarks or add-landmark)";
  if (std::string e = site.matcher.compensator.check(); !e.empty())
    return "site " + siteName + ": matcher: " + e;
  return {};
}

}  // namespace vantage
