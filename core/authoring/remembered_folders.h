// The folder each file choice of the tool was last made in ("panorama", "model", "open"...),
// so that its file browser opens there the next time. Kept in a small text file next to the
// recent files (core/authoring/recent_files.h): one "use<TAB>folder" a line.
#pragma once

#include <map>
#include <string>

namespace vantage {

class RememberedFolders {
 public:
  // storePath "" keeps the folders in memory only.
  explicit RememberedFolders(std::string storePath = defaultStorePath());

  // $XDG_STATE_HOME/vantage/browse-folders.txt (default ~/.local/state/vantage/...); "" when
  // neither XDG_STATE_HOME nor HOME is set.
  static std::string defaultStorePath();

  // The folder last remembered for `use`; "" when none.
  std::string folderFor(const std::string& use) const;
  // Remembers the absolute form of `folder` for `use` and writes the list (atomically; a list
  // that cannot be written is kept in memory, the reason in lastProblem()).
  void remember(const std::string& use, const std::string& folder);
  const std::string& lastProblem() const { return problem_; }

 private:
  void save();
  std::string storePath_;
  std::map<std::string, std::string> folders_;
  std::string problem_;
};

}  // namespace vantage
