// Whether a site can drive the runtime: calibrated, with a landmark enabled and valid
// matcher options. The replay and the field runtime refuse a site that cannot.
#pragma once

#include <string>

#include "core/site/site.h"

namespace vantage {

// Why the site cannot drive the runtime (not calibrated, no landmark enabled, invalid
// matcher options); empty when it can. siteName names it in the message.
std::string siteRuntimeProblem(const Site& site, const std::string& siteName);

}  // namespace vantage
