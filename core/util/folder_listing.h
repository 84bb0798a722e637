// What a file browser shows of a folder: its subfolders and the files of the wanted types,
// sorted by name (case-insensitively), hidden entries (".name") left out.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vantage {

struct FolderEntry {
  std::string name;  // the file or folder name, no path
  bool isFolder = false;
  uintmax_t sizeBytes = 0;  // files only
};

struct FolderListing {
  std::string folder;                // absolute, normalised
  std::vector<FolderEntry> entries;  // folders first, then files
  std::string problem;               // why the folder could not be read; "" when it was
};

// True when `name` ends in one of `extensions` (".gltf", ".tar.gz"; case-insensitive); any
// name when `extensions` is empty.
bool hasExtension(const std::string& name, const std::vector<std::string>& extensions);

// The folder's subfolders and the files with one of `extensions` (all files when empty).
// At most maxEntries are listed (a huge folder is cut short, and problem says so). A folder
// that cannot be read gives no entries and the reason in problem.
FolderListing listFolder(const std::string& folder, const std::vector<std::string>& extensions,
                         size_t maxEntries = 10000);

}  // namespace vantage
