#include "core/util/folder_listing.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

namespace vantage {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

bool hasExtension(const std::string& name, const std::vector<std::string>& extensions) {
  if (extensions.empty()) return true;
  const std::string n = lower(name);
  return std::any_of(extensions.begin(), extensions.end(), [&](const std::string& e) {
    const std::string ext = lower(e);
    return n.size() > ext.size() && n.compare(n.size() - ext.size(), ext.size(), ext) == 0;
  });
}

FolderListing listFolder(const std::string& folder, const std::vector<std::string>& extensions,
                         size_t maxEntries) {
  FolderListing out;
  std::error_code ec;
  const fs::path dir = fs::absolute(folder, ec).lexically_normal();
  out.folder = (ec ? fs::path(folder) : dir).string();
  if (out.folder.size() > 1 && out.folder.back() == '/') out.folder.pop_back();
  fs::directory_iterator it(out.folder, fs::directory_options::skip_permission_denied, ec);
  if (ec) {
    out.problem = out.folder + ": " + ec.message();
    return out;
  }
  for (const fs::directory_iterator end; it != end; it.increment(ec)) {
    if (ec) {
      out.problem = out.folder + ": " + ec.message();
      break;
    }
    if (out.entries.size() >= maxEntries) {
      out.problem = "more than " + std::to_string(maxEntries) + " entries: only the first shown";
      break;
    }
    const std::string name = it->path().filename().string();
    if (name.empty() || name.front() == '.') continue;
    std::error_code statEc;
    const fs::file_status st = it->status(statEc);  // follows links: a link to a folder is one
    if (statEc) continue;
    if (fs::is_directory(st)) {
      out.entries.push_back({name, true, 0});
    } else if (fs::is_regular_file(st) && hasExtension(name, extensions)) {
      const uintmax_t size = it->file_size(statEc);
      out.entries.push_back({name, false, statEc ? 0 : size});
    }
  }
  std::sort(out.entries.begin(), out.entries.end(), [](const FolderEntry& a, const FolderEntry& b) {
    if (a.isFolder != b.isFolder) return a.isFolder;
    const std::string la = lower(a.name), lb = lower(b.name);
    return la != lb ? la < lb : a.name < b.name;
  });
  return out;
}

}  // namespace vantage
