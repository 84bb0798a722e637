#include <cstdio>
#include <filesystem>

#include "core/util/message_text.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

const char* kPopup = "Which panorama or recording?";

const BrowseFor kPanoramaFor{"panorama",
                             "The site's panorama for the simulator (360 x 180 deg, 2:1)",
                             {".exr", ".png", ".jpg", ".jpeg"},
                             false,
                             false,
                             ""};
const BrowseFor kRecordingFor{"recording", "The site's recording", {}, false, false, "meta.json"};

}  // namespace

void SourceChoiceDialog::draw(AuthoringSession& session) {
  if (session.isOpen() && session.setup().needsSource() && askedFor_ != session.openCount() &&
      !ImGui::IsPopupOpen(nullptr, ImGuiPopupFlags_AnyPopupId)) {
    askedFor_ = session.openCount();
    path_[0] = '\0';
    problem_.clear();
    ImGui::OpenPopup(kPopup);
  }
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.4f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal(kPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  if (!session.isOpen() || !session.setup().needsSource()) {
    ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
    return;
  }
  const std::string site = std::filesystem::path(session.files().sitePath()).filename().string();
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 600.0f);
  ImGui::Text(
      "%s is a site file without a project, and it does not record the panorama or the "
      "recording it was authored on. Choose it: the site then records it (Save writes it) and "
      "opens on it next time.",
      displaySafe(site).c_str());
  ImGui::PopTextWrapPos();
  ImGui::RadioButton("panorama (simulator)", &kind_, 0);
  ImGui::SameLine();
  ImGui::RadioButton("recording", &kind_, 1);
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  bool enter = false;
  pathField(kind_ == 0 ? "panorama" : "recording folder", path_, sizeof path_,
            kind_ == 0 ? kPanoramaFor : kRecordingFor, browser_, session.folders(), 460.0f, &enter);
  bool run = browser_.draw(session.folders());
  if (!problem_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", problem_.c_str());
  run |= ImGui::Button("Run the site on it") || enter;
  if (run) {
    const Status done = session.setup().chooseSource(
        kind_ == 0 ? AuthoredWith::Kind::kPanorama : AuthoredWith::Kind::kRecording, path_);
    problem_ = done ? "" : displaySafe(done.why());
    if (done) ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Not now")) ImGui::CloseCurrentPopup();
  ImGui::TextDisabled(
      "Not now: the site runs on nothing; the Site panel chooses a panorama later.");
  ImGui::EndPopup();
}

}  // namespace vantage::ui
