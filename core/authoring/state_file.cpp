#include "core/authoring/state_file.h"

#include <exception>
#include <filesystem>

#include "core/util/atomic_file.h"

namespace vantage {

std::string saveStateFile(const std::string& path, const std::string& text) {
  try {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    AtomicWriteOptions options;
    options.keepBackup = false;
    writeFileAtomic(path, text, options);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace vantage
