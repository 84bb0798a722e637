#include "core/authoring/recent_files.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/authoring/state_file.h"

namespace vantage {

namespace fs = std::filesystem;

std::string RecentFiles::defaultStorePath() {
  const char* state = std::getenv("XDG_STATE_HOME");
  const char* home = std::getenv("HOME");
  fs::path dir;
  if (state && *state)
    dir = fs::path(state) / "vantage";
  else if (home && *home)
    dir = fs::path(home) / ".local/state/vantage";
  else
    return "";
  return (dir / "recent-files.txt").string();
}

RecentFiles::RecentFiles(std::string storePath, size_t maxEntries)
    : storePath_(std::move(storePath)), maxEntries_(maxEntries) {
  if (storePath_.empty()) return;
  std::ifstream in(storePath_);
  std::string line;
  while (std::getline(in, line) && paths_.size() < maxEntries_)
    if (!line.empty() && std::find(paths_.begin(), paths_.end(), line) == paths_.end())
      paths_.push_back(line);
}

void RecentFiles::add(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  const std::string p = ec ? path : absolute.string();
  paths_.erase(std::remove(paths_.begin(), paths_.end(), p), paths_.end());
  paths_.insert(paths_.begin(), p);
  if (paths_.size() > maxEntries_) paths_.resize(maxEntries_);
  save();
}

void RecentFiles::remove(const std::string& path) {
  paths_.erase(std::remove(paths_.begin(), paths_.end(), path), paths_.end());
  save();
}

void RecentFiles::save() {
  if (storePath_.empty()) return;
  std::string text;
  for (const std::string& p : paths_) text += p + "\n";
  problem_ = saveStateFile(storePath_, text);
}

}  // namespace vantage
