#include "ui/file_browser.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "core/util/message_text.h"
#include "ui/keys.h"

namespace vantage::ui {

namespace fs = std::filesystem;

namespace {

bool isDirectory(const std::string& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool exists(const std::string& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// A folder that stands for a file of this choice (a recording: a folder with meta.json).
bool isMarkedFolder(const BrowseFor& what, const std::string& p) {
  std::error_code ec;
  return !what.folderMarker.empty() && fs::is_regular_file(fs::path(p) / what.folderMarker, ec);
}

std::string sizeText(uintmax_t bytes) {
  char buf[32];
  if (bytes >= (uintmax_t{1} << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  else if (bytes >= 1024)
    std::snprintf(buf, sizeof buf, "%.1f KiB", static_cast<double>(bytes) / 1024);
  else
    std::snprintf(buf, sizeof buf, "%d B", static_cast<int>(bytes));
  return buf;
}

}  // namespace

void FileBrowser::open(const BrowseFor& what, char* target, size_t targetSize,
                       RememberedFolders& folders) {
  what_ = what;
  target_ = target;
  targetSize_ = targetSize;
  openRequested_ = true;
  problem_.clear();
  std::error_code ec;
  const std::string typed = target[0] ? fs::absolute(target, ec).lexically_normal().string() : "";
  std::string start;
  if (!typed.empty() && isDirectory(typed) && (what.folder || isMarkedFolder(what, typed)))
    start = fs::path(typed).parent_path().string();
  else if (!typed.empty() && isDirectory(typed))
    start = typed;
  else if (!typed.empty() && isDirectory(fs::path(typed).parent_path().string()))
    start = fs::path(typed).parent_path().string();
  else if (const std::string remembered = folders.folderFor(what.use); isDirectory(remembered))
    start = remembered;
  else
    start = fs::current_path(ec).string();
  go(start);
  if (!typed.empty()) std::snprintf(path_, sizeof path_, "%s", typed.c_str());
}

void FileBrowser::go(const std::string& folder) {
  std::vector<std::string> extensions = what_.extensions;
  // No file name ends in "/": folders only, for a folder or a marked folder (a recording).
  if (what_.folder || (extensions.empty() && !what_.folderMarker.empty())) extensions = {"/"};
  listing_ = listFolder(folder, extensions);
  const std::string shown = listing_.folder == "/" ? "/" : listing_.folder + "/";
  std::snprintf(path_, sizeof path_, "%s", what_.folder ? listing_.folder.c_str() : shown.c_str());
}

std::string expandHome(const std::string& path) {
  const char* home = std::getenv("HOME");
  if (home && *home && (path == "~" || path.rfind("~/", 0) == 0)) return home + path.substr(1);
  return path;
}

std::string FileBrowser::typedPath() const {
  const std::string p = expandHome(path_);
  if (p.empty()) return listing_.folder;
  fs::path path(p);
  if (path.is_relative()) path = fs::path(listing_.folder) / path;
  std::string out = path.lexically_normal().string();
  if (out.size() > 1 && out.back() == '/') out.pop_back();
  return out;
}

bool FileBrowser::accept(RememberedFolders& folders) {
  const std::string p = typedPath();
  const bool dir = isDirectory(p);
  problem_.clear();
  auto finish = [&] {
    std::snprintf(target_, targetSize_, "%s", p.c_str());
    folders.remember(what_.use, fs::path(p).parent_path().string());
    target_ = nullptr;
    ImGui::CloseCurrentPopup();
    return true;
  };
  if (what_.folder) {
    if (dir) return finish();
    if (what_.mayNotExist && isDirectory(fs::path(p).parent_path().string())) return finish();
    problem_ = p + ": no such folder";
    return false;
  }
  if (dir && isMarkedFolder(what_, p)) return finish();
  if (dir) {
    go(p);
    return false;
  }
  if (exists(p)) return finish();
  if (what_.mayNotExist && isDirectory(fs::path(p).parent_path().string())) return finish();
  problem_ = p + ": no such file";
  return false;
}

bool FileBrowser::draw(RememberedFolders& folders) {
  if (!target_) return false;
  const std::string id = displaySafe(what_.title) + "###file-browser";
  if (openRequested_) {
    ImGui::OpenPopup(id.c_str());
    openRequested_ = false;
  }
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowSize(
      ImVec2(std::min(720.0f, display.x - 40), std::min(520.0f, display.y - 60)),
      ImGuiCond_Appearing);
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(1.0f);  // the dialog it was opened from would show through
  if (!ImGui::BeginPopupModal(id.c_str(), nullptr, ImGuiWindowFlags_NoSavedSettings)) {
    target_ = nullptr;  // closed without a choice
    return false;
  }
  bool chosen = false;
  if (ImGui::Button("Up")) go(fs::path(listing_.folder).parent_path().string());
  ImGui::SameLine();
  if (const char* home = std::getenv("HOME"); home && ImGui::Button("Home")) go(home);
  ImGui::SameLine();
  ImGui::TextUnformatted(displaySafe(listing_.folder).c_str());
  if (!what_.extensions.empty() && !what_.folder) {
    std::string filter = "showing folders and";
    for (const std::string& e : what_.extensions) filter += " *" + e;
    if (!what_.folderMarker.empty()) filter += ", folders with " + what_.folderMarker;
    ImGui::TextDisabled("%s", filter.c_str());
  }

  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  ImGui::SetNextItemWidth(-1);
  if (ImGui::InputText("##browse-path", path_, sizeof path_, ImGuiInputTextFlags_EnterReturnsTrue))
    chosen = accept(folders);

  const float footer = ImGui::GetFrameHeightWithSpacing() * (problem_.empty() ? 1.3f : 2.3f);
  if (!chosen && ImGui::BeginTable(
                     "##entries", 2,
                     ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersOuter,
                     ImVec2(0, -footer))) {
    ImGui::TableSetupColumn("name", ImGuiTableColumnFlags_WidthStretch);
    ImGui::TableSetupColumn("size", ImGuiTableColumnFlags_WidthFixed, 90.0f);
    const std::string selected = typedPath();
    std::string enter, pick;
    for (const FolderEntry& e : listing_.entries) {
      const std::string full = (fs::path(listing_.folder) / e.name).string();
      const bool marked = e.isFolder && isMarkedFolder(what_, full);
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      const std::string label = displaySafe(e.name) + (e.isFolder && !marked ? "/" : "");
      if (ImGui::Selectable(
              label.c_str(), full == selected,
              ImGuiSelectableFlags_SpanAllColumns | ImGuiSelectableFlags_AllowDoubleClick)) {
        std::snprintf(path_, sizeof path_, "%s", full.c_str());
        if (ImGui::IsMouseDoubleClicked(0)) (e.isFolder && !marked ? enter : pick) = full;
      }
      ImGui::TableNextColumn();
      if (marked)
        ImGui::TextDisabled("%s", what_.folderMarker == "meta.json" ? "recording" : "folder");
      else if (!e.isFolder)
        ImGui::TextDisabled("%s", sizeText(e.sizeBytes).c_str());
    }
    ImGui::EndTable();
    if (!enter.empty()) go(enter);
    if (!pick.empty()) chosen = accept(folders);
  }
  if (!listing_.problem.empty())
    ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", displaySafe(listing_.problem).c_str());
  if (!problem_.empty())
    ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", displaySafe(problem_).c_str());
  if (!chosen) {
    if (ImGui::Button(what_.folder ? "Use this folder" : what_.mayNotExist ? "Save" : "Choose"))
      chosen = accept(folders);
    ImGui::SameLine();
    if (!chosen && (ImGui::Button("Cancel") || ImGui::IsKeyPressed(keys::kEscape))) {
      target_ = nullptr;
      ImGui::CloseCurrentPopup();
    }
  }
  ImGui::EndPopup();
  return chosen;
}

bool pathField(const char* label, char* buf, size_t size, const BrowseFor& what,
               FileBrowser& browser, RememberedFolders& folders, float width, bool* enter) {
  ImGui::PushID(label);
  ImGui::SetNextItemWidth(width);
  const bool typed = ImGui::InputText("##path", buf, size);
  if (enter) *enter = ImGui::IsItemDeactivated() && ImGui::IsKeyPressed(keys::kEnter, false);
  ImGui::SameLine();
  if (ImGui::Button("Browse...")) browser.open(what, buf, size, folders);
  ImGui::SameLine();
  ImGui::TextUnformatted(label);
  ImGui::PopID();
  return typed;
}

}  // namespace vantage::ui
