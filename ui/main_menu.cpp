#include <cstring>
#include <filesystem>

#include "core/site/site_warnings.h"
#include "core/util/message_text.h"
#include "ui/actions.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

const char* kUnsavedPopup = "Unsaved changes";
const char* kRecoveryPopup = "Recover unsaved work?";
const char* kMessagePopup = "Message";
const char* kOfferPopup = "Not a project";
const char* kSaveAsPopup = "Save site as";
const char* kExportPopup = "Export site file";

// Opening takes projects and sites, and images and recordings (which offer a new spot).
const BrowseFor kOpenFor{"open",
                         "Open a project or site file (an image or a recording: a new spot)",
                         {".json", ".exr", ".png", ".jpg", ".jpeg"},
                         false,
                         false,
                         "meta.json"};
const BrowseFor kSiteFileFor{"site-file", "Save the site file as", {".json"}, false, true, ""};
const BrowseFor kExportFor{"export", "Export the site file to", {".json"}, false, true, ""};

}  // namespace

void MainMenu::draw(AuthoringSession& session, ViewState& view) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("New viewing spot...", "Ctrl+N")) view.newSpotDialog = true;
    if (ImGui::MenuItem("Open...", "Ctrl+O")) view.openDialog = true;
    if (ImGui::BeginMenu("Open recent", !session.recentFiles().paths().empty())) {
      for (const std::string& p : session.recentFiles().paths())
        if (ImGui::MenuItem((terminalSafe(p) + "###" + p).c_str()))
          session.unsavedWork().requestOpen(p);
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Save", "Ctrl+S", false, session.isOpen())) session.trySave();
    if (ImGui::MenuItem("Save site as...", "Ctrl+Shift+S", false, session.isOpen()))
      view.saveAsDialog = true;
    if (ImGui::MenuItem("Export site file...", "Ctrl+E", false, session.isOpen()))
      view.exportDialog = true;
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) session.unsavedWork().requestQuit();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    const SiteDocument* doc = session.isOpen() ? &session.files().document() : nullptr;
    const bool canUndo = doc && doc->canUndo();
    const bool canRedo = doc && doc->canRedo();
    const std::string undo = canUndo ? "Undo " + doc->undoDescription() : "Undo";
    const std::string redo = canRedo ? "Redo " + doc->redoDescription() : "Redo";
    if (ImGui::MenuItem(undo.c_str(), "Ctrl+Z", false, canUndo)) session.undo();
    if (ImGui::MenuItem(redo.c_str(), "Ctrl+Shift+Z", false, canRedo)) session.redo();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Overlay", nullptr, &view.overlay.visible);
    ImGui::MenuItem("Loupe", "M", &view.loupe);
    ImGui::MenuItem("Colour image", "C", &view.colourImage);
    const bool open = session.isOpen();
    if (ImGui::MenuItem("Landmarks mode", "A", open && session.landmarks().mode(), open))
      toggleLandmarksMode(session);
    if (ImGui::MenuItem("Trace mode", "T", open && session.trace().mode(), open))
      toggleTraceMode(session);
    if (ImGui::MenuItem("Verification", "V", view.showVerification, open))
      toggleVerification(session, view);
    if (ImGui::MenuItem("Site panel", "S", view.showSite, open)) toggleSitePanel(view);
    if (ImGui::MenuItem("Fit image", "0")) fitImage(view);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::MenuItem("Shortcuts", "F1", &view.showHelp);
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

void MainMenu::drawDialogs(AuthoringSession& session, ViewState& view) {
  const ImVec2 centre(ImGui::GetIO().DisplaySize.x * 0.5f, ImGui::GetIO().DisplaySize.y * 0.4f);
  auto placeNext = [&] { ImGui::SetNextWindowPos(centre, ImGuiCond_Always, ImVec2(0.5f, 0.5f)); };

  if (view.openDialog) {
    std::snprintf(path_, sizeof path_, "%s",
                  session.isOpen() ? session.files().basePath().c_str() : "");
    openBrowser_.open(kOpenFor, path_, sizeof path_, session.folders());
    view.openDialog = false;
  }
  if (view.newSpotDialog) {
    newSpot_.open(defaultNewSpot());
    view.newSpotDialog = false;
  }
  if (view.saveAsDialog) {
    ImGui::OpenPopup(kSaveAsPopup);
    std::snprintf(path_, sizeof path_, "%s",
                  session.isOpen() ? session.files().sitePath().c_str() : "");
    view.saveAsDialog = false;
  }
  if (view.exportDialog) {
    ImGui::OpenPopup(kExportPopup);
    if (exportPath_[0] == '\0') {
      const std::filesystem::path site(session.files().sitePath());
      std::snprintf(exportPath_, sizeof exportPath_, "%s",
                    (site.parent_path() / (site.stem().string() + "-export.json")).c_str());
    }
    exportError_.clear();
    view.exportDialog = false;
  }
  placeNext();
  if (ImGui::BeginPopupModal(kExportPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted("The site file for the runtime, checked as it will load it.");
    ImGui::SetNextItemWidth(560);
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    const bool enter = ImGui::InputText("##export", exportPath_, sizeof exportPath_,
                                        ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if (ImGui::Button("Browse..."))
      dialogBrowser_.open(kExportFor, exportPath_, sizeof exportPath_, session.folders());
    dialogBrowser_.draw(session.folders());
    if (!exportError_.empty())
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", exportError_.c_str());
    if (ImGui::Button("Export") || enter) {
      if (const Status exported = session.files().exportSite(exportPath_)) {
        std::string done = std::string("exported ") + exportPath_ + " (" +
                           std::to_string(session.site().landmarks.size()) + " landmarks)";
        for (const SiteWarning& w : session.exportWarnings()) done += "\nwarning: " + w.toString();
        session.messages().report(done);
        ImGui::CloseCurrentPopup();
      } else {
        exportError_ = "not exported, the site is not valid:\n" + exported.why();
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  if (openBrowser_.draw(session.folders())) session.unsavedWork().requestOpen(path_);
  newSpot_.draw(session);
  sourceChoice_.draw(session);

  // An image or a recording opened: a new spot from it, instead of a reader's message.
  if (!offer_ && session.newSpotOffer()) {
    offer_ = session.takeNewSpotOffer();
    ImGui::OpenPopup(kOfferPopup);
  }
  placeNext();
  if (ImGui::BeginPopupModal(kOfferPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted(offer_ ? displaySafe(offer_->what).c_str() : "");
    ImGui::TextUnformatted("A new viewing spot can start from it: its project and site file.");
    if (ImGui::Button("New viewing spot from it...") && offer_) {
      newSpot_.open(offer_->spot);
      offer_.reset();
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) {
      offer_.reset();
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
  placeNext();
  if (ImGui::BeginPopupModal(kSaveAsPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::SetNextItemWidth(560);
    const bool enter =
        ImGui::InputText("##site file", path_, sizeof path_, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if (ImGui::Button("Browse..."))
      dialogBrowser_.open(kSiteFileFor, path_, sizeof path_, session.folders());
    dialogBrowser_.draw(session.folders());
    if (ImGui::Button("Save") || enter) {
      session.messages().check(session.files().saveSiteAs(path_), "not saved");
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }

  UnsavedWorkGuard& guard = session.unsavedWork();
  if (guard.question() != GuardedAction::kNone && !ImGui::IsPopupOpen(kUnsavedPopup))
    ImGui::OpenPopup(kUnsavedPopup);
  placeNext();
  if (ImGui::BeginPopupModal(kUnsavedPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s has unsaved changes.",
                session.isOpen()
                    ? std::filesystem::path(session.files().sitePath()).filename().c_str()
                    : "The site");
    ImGui::TextUnformatted(guard.question() == GuardedAction::kQuit
                               ? "Save them before quitting?"
                               : "Save them before opening another file?");
    if (session.isOpen() && session.trace().unsaved())
      ImGui::TextUnformatted(session.trace().savedName().empty()
                                 ? "The traced polylines are not saved as a model: Cancel, "
                                   "then Save model (W) in Trace mode."
                                 : "Save writes the traced polylines to their model too.");
    if (ImGui::Button("Save")) guard.answer(UnsavedAnswer::kSave);
    ImGui::SameLine();
    if (ImGui::Button("Discard")) guard.answer(UnsavedAnswer::kDiscard);
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || ImGui::IsKeyPressed(256 /* Escape */))
      guard.answer(UnsavedAnswer::kCancel);
    if (guard.question() == GuardedAction::kNone) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }

  const bool recovery = session.isOpen() && session.files().recovery();
  if (recovery && !ImGui::IsPopupOpen(kRecoveryPopup) && !ImGui::IsPopupOpen(kUnsavedPopup))
    ImGui::OpenPopup(kRecoveryPopup);
  placeNext();
  if (ImGui::BeginPopupModal(kRecoveryPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    if (session.isOpen() && session.files().recovery()) {
      const RecoveredWork& r = *session.files().recovery();
      ImGui::Text("Unsaved work on %s from %s was found", r.documentPath.c_str(),
                  r.savedUtc.c_str());
      ImGui::TextUnformatted("(the tool did not close normally).");
      if (ImGui::Button("Restore")) session.restoreRecovery();
      ImGui::SameLine();
      if (ImGui::Button("Discard it")) session.files().dismissRecovery();
    }
    if (!session.isOpen() || !session.files().recovery()) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }

  if (message_.empty()) {
    for (const std::string& m : session.messages().take())
      message_ += (message_.empty() ? "" : "\n") + m;
    if (!message_.empty()) ImGui::OpenPopup(kMessagePopup);
  }
  placeNext();
  if (ImGui::BeginPopupModal(kMessagePopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted(message_.c_str());
    if (ImGui::Button("OK")) {
      message_.clear();
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

}  // namespace vantage::ui
