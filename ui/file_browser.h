// The tool's file browser: a modal over the dialog that opened it, listing a folder's
// subfolders and the files of the wanted types (core/util/folder_listing.h), going up and
// into folders, opening where that use last chose (core/authoring/remembered_folders.h).
// Typing a path still works, in the dialog's field or in the browser's.
#pragma once

#include <imgui.h>

#include <cstddef>
#include <string>
#include <vector>

#include "core/authoring/remembered_folders.h"
#include "core/util/folder_listing.h"

namespace vantage::ui {

// What one file choice browses for.
struct BrowseFor {
  std::string use;    // the key of its remembered folder: "panorama", "model", "open"...
  std::string title;  // "Choose a panorama"
  std::vector<std::string> extensions;  // the files shown (".exr"); empty: every file
  bool folder = false;                  // choose a folder rather than a file
  bool mayNotExist = false;             // a new file or folder (save as, a spot's folder)
  // A folder holding this file is chosen like a file ("meta.json": a recording).
  std::string folderMarker;
};

class FileBrowser {
 public:
  // Opens the browser (in the next draw()) for the path buffer `target`: in the folder of
  // the path in it when there is one, else where this use last chose, else the working
  // folder.
  void open(const BrowseFor& what, char* target, size_t targetSize, RememberedFolders& folders);
  // Draws the browser while it is open, inside the ImGui window or popup that called open().
  // True in the frame a path is chosen: it is in the target, absolute, and its folder is
  // remembered for the use.
  bool draw(RememberedFolders& folders);
  bool isOpen() const { return target_ != nullptr; }

 private:
  void go(const std::string& folder);
  // The typed or selected path, absolute (relative ones against the shown folder).
  std::string typedPath() const;
  // Takes the typed path: a folder is entered (or chosen, for a folder), a file chosen.
  bool accept(RememberedFolders& folders);

  BrowseFor what_;
  char* target_ = nullptr;
  size_t targetSize_ = 0;
  bool openRequested_ = false;
  FolderListing listing_;
  char path_[1024] = "";
  std::string problem_;
};

// A typed path with a leading "~" or "~/" read as the home folder, as a shell does.
std::string expandHome(const std::string& path);

// A path field with a "Browse..." button beside it that opens `browser` for it; true when
// the text changed (typed or chosen). `enter`, when given, is set when Enter left the field.
bool pathField(const char* label, char* buf, size_t size, const BrowseFor& what,
               FileBrowser& browser, RememberedFolders& folders, float width = 460.0f,
               bool* enter = nullptr);

}  // namespace vantage::ui
