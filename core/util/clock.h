// Wall-clock time as people read it in files: the one definition of "now" written into
// site, recovery and project files.
#pragma once

#include <string>

namespace vantage {

// The current UTC time as ISO 8601 to the second, e.g. "2026-12-17T05:49:17Z".
std::string utcNow();

}  // namespace vantage
