// The authoring tool's list of recently opened files, newest first, kept in a small text
// file (one absolute path a line) under $XDG_STATE_HOME/vantage (default
// ~/.local/state/vantage/recent-files.txt).
#pragma once

#include <string>
#include <vector>

namespace vantage {

class RecentFiles {
 public:
  // storePath "" keeps the list in memory only.
  explicit RecentFiles(std::string storePath = defaultStorePath(), size_t maxEntries = 10);

  static std::string defaultStorePath();

  const std::vector<std::string>& paths() const { return paths_; }
  // Moves (or adds) the absolute form of path to the front and writes the list (atomically;
  // a list that cannot be written is kept in memory, the reason in lastProblem()).
  void add(const std::string& path);
  void remove(const std::string& path);
  const std::string& lastProblem() const { return problem_; }

 private:
  void save();
  std::string storePath_;
  size_t maxEntries_;
  std::vector<std::string> paths_;
  std::string problem_;
};

}  // namespace vantage
