#include "ui/vantage_ui.h"

#include <algorithm>

#include "ui/keys.h"

namespace vantage::ui {

void VantageUi::draw(AuthoringSession& session, ImTextureID texture,
                     const std::vector<KeyEvent>& keys, ThumbnailSource* thumbnails) {
  const ImGuiIO& io = ImGui::GetIO();
  menu_.draw(session, view_);
  const float top = ImGui::GetFrameHeight();  // the main menu bar
  const ImVec2 display = io.DisplaySize;
  const float sideX = std::max(display.x - kSidePanelWidth, 200.0f);
  const float bodyH = std::max(display.y - top - kStatusBarHeight, 100.0f);

  image_.draw(session, texture, view_, ImVec2(0, top), ImVec2(sideX, bodyH));
  if (view_.showVerification) {
    // Verification: the matcher's view takes the whole side.
    verificationPanel_.draw(session, view_, ImVec2(sideX, top), ImVec2(kSidePanelWidth, bodyH));
  } else if (session.landmarkMode()) {
    const float calH = bodyH * 0.26f;
    calibration_.draw(session, ImVec2(sideX, top), ImVec2(kSidePanelWidth, calH));
    landmarks_.draw(session, view_, thumbnails, ImVec2(sideX, top + calH),
                    ImVec2(kSidePanelWidth, bodyH - calH));
  } else {
    const float calH = bodyH * 0.49f, srcH = bodyH * 0.30f;
    calibration_.draw(session, ImVec2(sideX, top), ImVec2(kSidePanelWidth, calH));
    source_.draw(session, view_, ImVec2(sideX, top + calH), ImVec2(kSidePanelWidth, srcH));
    assistant_.draw(session, ImVec2(sideX, top + calH + srcH),
                    ImVec2(kSidePanelWidth, bodyH - calH - srcH));
  }
  status_.draw(session, ImVec2(0, display.y - kStatusBarHeight),
               ImVec2(display.x, kStatusBarHeight));
  drawHelpWindow(view_);
  menu_.drawDialogs(session, view_);
  handleShortcuts(session, keys);
}

void VantageUi::handleShortcuts(AuthoringSession& session, const std::vector<KeyEvent>& keys) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  for (const KeyEvent& e : keys) handleKey(session, e);
  if (ImGui::IsPopupOpen(nullptr, ImGuiPopupFlags_AnyPopupId)) return;
  // Manual head: held keys turn at 30 deg/s.
  const double turn = 30.0 * static_cast<double>(io.DeltaTime);
  double dAz = 0, dPitch = 0;
  if (io.KeysDown[keys::letter('J')]) dAz += turn;
  if (io.KeysDown[keys::letter('L')]) dAz -= turn;
  if (io.KeysDown[keys::letter('I')]) dPitch += turn;
  if (io.KeysDown[keys::letter('K')]) dPitch -= turn;
  if (dAz != 0 || dPitch != 0) session.turnHead(dAz, dPitch);
}

void VantageUi::handleKey(AuthoringSession& session, const KeyEvent& e) {
  const int key = e.key;
  if (key == keys::kF1 && !e.repeat) view_.showHelp = !view_.showHelp;
  if (e.ctrl) {
    if (key == keys::letter('Z')) e.shift ? session.redo() : session.undo();
    if (key == keys::letter('Y')) session.redo();
    if (e.repeat) return;
    if (key == keys::letter('Q')) session.requestQuit();
    if (key == keys::letter('O')) view_.openDialog = true;
    if (key == keys::letter('E') && session.isOpen()) view_.exportDialog = true;
    if (key == keys::letter('S')) {
      if (e.shift) {
        view_.saveAsDialog = true;
      } else {
        try {
          session.save();
        } catch (const std::exception& ex) {
          session.report(std::string("not saved: ") + ex.what());
        }
      }
    }
    return;
  }
  // The rest act on the image: not while a dialog is up.
  if (ImGui::IsPopupOpen(nullptr, ImGuiPopupFlags_AnyPopupId) || !session.isOpen()) return;
  if (key == keys::letter('A') && !e.repeat) session.setLandmarkMode(!session.landmarkMode());
  if (key == keys::letter('V') && !e.repeat) {
    view_.showVerification = !view_.showVerification;
    if (view_.showVerification && !session.verification()) {
      std::string why;
      if (!session.startVerification(&why)) session.report("cannot verify: " + why);
    }
  }
  if (key == keys::letter('D') && !e.repeat && view_.showVerification && session.verification())
    session.verification()->injectDrift(view_.injectDriftDeg);
  const std::optional<int> selected = session.selectedLandmark();
  if (session.landmarkMode() && selected && session.stage() == WorkflowStage::kTuning &&
      (key == keys::kLeft || key == keys::kRight || key == keys::kUp || key == keys::kDown)) {
    // The arrows move the selected landmark (image v grows downwards).
    const double step = e.shift ? 0.1 : 1.0;
    const Vec2 d = key == keys::kLeft    ? Vec2(-step, 0)
                   : key == keys::kRight ? Vec2(step, 0)
                   : key == keys::kUp    ? Vec2(0, -step)
                                         : Vec2(0, step);
    std::string why;
    if (!session.nudgeLandmark(*selected, d, &why)) session.report("nudge: " + why);
  } else if (session.stage() == WorkflowStage::kAligning) {
    if (key == keys::kSpace && !e.repeat) session.capture();
  } else {
    const double step = e.shift ? 0.01 : 0.1;
    if (key == keys::kLeft) session.nudgeThetaSV(-step);
    if (key == keys::kRight) session.nudgeThetaSV(step);
    if (key == keys::letter('R') && !e.repeat) session.realign();
  }
  if (SourceRunner* runner = session.runner()) {
    if (key == keys::kPeriod) {
      runner->pause();
      runner->step();
    }
    if (e.repeat) return;
    if (key == keys::letter('P')) runner->paused() ? runner->play() : runner->pause();
    if (key == keys::kLeftBracket) runner->setSpeed(runner->speed() * 0.5);
    if (key == keys::kRightBracket) runner->setSpeed(runner->speed() * 2.0);
    if (key == keys::kHome) runner->seek(0);
  }
  if (e.repeat) return;
  if (key == keys::kDelete && session.landmarkMode() && selected) session.removeLandmark(*selected);
  if (key == keys::kEscape) {
    session.selectLandmark(std::nullopt);
    session.clearSuggestions();
  }
  if (key == keys::letter('M')) view_.loupe = !view_.loupe;
  if (key == keys::k0) {
    view_.zoom = 1.0f;
    view_.panPx = ImVec2(0, 0);
  }
}

}  // namespace vantage::ui
