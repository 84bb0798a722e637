// The tool's own small state files (recent files, remembered folders): written whole and
// atomically, their folder created, no backup kept. A failure is kept as a message, not
// thrown: losing a list of recent files must not stop the tool.
#pragma once

#include <string>

namespace vantage {

// "" when written, else why not.
std::string saveStateFile(const std::string& path, const std::string& text);

}  // namespace vantage
