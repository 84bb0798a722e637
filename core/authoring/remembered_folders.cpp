#include "core/authoring/remembered_folders.h"

#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/authoring/recent_files.h"
#include "core/authoring/state_file.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {

// Uses are short names chosen by the tool; a folder is one line.
bool storable(const std::string& use, const std::string& folder) {
  return !use.empty() && use.find_first_of("\t\n") == std::string::npos && !folder.empty() &&
         folder.find('\n') == std::string::npos;
}

}  // namespace

std::string RememberedFolders::defaultStorePath() {
  const std::string recent = RecentFiles::defaultStorePath();  // the tool's state folder
  if (recent.empty()) return "";
  return (fs::path(recent).parent_path() / "browse-folders.txt").string();
}

RememberedFolders::RememberedFolders(std::string storePath) : storePath_(std::move(storePath)) {
  if (storePath_.empty()) return;
  std::ifstream in(storePath_);
  constexpr size_t kMaxUses = 64;  // the tool has a handful; a larger file is not ours
  std::string line;
  while (std::getline(in, line) && folders_.size() < kMaxUses) {
    const size_t tab = line.find('\t');
    if (tab == std::string::npos) continue;
    const std::string use = line.substr(0, tab), folder = line.substr(tab + 1);
    if (storable(use, folder)) folders_[use] = folder;
  }
}

std::string RememberedFolders::folderFor(const std::string& use) const {
  const auto it = folders_.find(use);
  return it == folders_.end() ? "" : it->second;
}

void RememberedFolders::remember(const std::string& use, const std::string& folder) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(folder, ec).lexically_normal();
  const std::string f = ec ? folder : absolute.string();
  if (!storable(use, f) || folderFor(use) == f) return;
  folders_[use] = f;
  save();
}

void RememberedFolders::save() {
  if (storePath_.empty()) return;
  std::string text;
  for (const auto& [use, folder] : folders_) text += use + "\t" + folder + "\n";
  problem_ = saveStateFile(storePath_, text);
}

}  // namespace vantage
