#include "ui/vantage_ui.h"

#include <algorithm>

#include "ui/keys.h"

namespace vantage::ui {

void VantageUi::draw(AuthoringSession& session, ImTextureID texture) {
  const ImGuiIO& io = ImGui::GetIO();
  menu_.draw(session, view_);
  const float top = ImGui::GetFrameHeight();  // the main menu bar
  const ImVec2 display = io.DisplaySize;
  const float sideX = std::max(display.x - kSidePanelWidth, 200.0f);
  const float bodyH = std::max(display.y - top - kStatusBarHeight, 100.0f);

  image_.draw(session, texture, view_, ImVec2(0, top), ImVec2(sideX, bodyH));
  const float calH = bodyH * 0.46f, srcH = bodyH * 0.30f;
  calibration_.draw(session, ImVec2(sideX, top), ImVec2(kSidePanelWidth, calH));
  source_.draw(session, view_, ImVec2(sideX, top + calH), ImVec2(kSidePanelWidth, srcH));
  assistant_.draw(session, ImVec2(sideX, top + calH + srcH),
                  ImVec2(kSidePanelWidth, bodyH - calH - srcH));
  status_.draw(session, ImVec2(0, display.y - kStatusBarHeight), ImVec2(display.x, kStatusBarHeight));
  drawHelpWindow(view_);
  menu_.drawDialogs(session, view_);
  handleShortcuts(session);
}

void VantageUi::handleShortcuts(AuthoringSession& session) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  auto pressed = [](int key, bool repeat = false) { return ImGui::IsKeyPressed(key, repeat); };
  const bool ctrl = io.KeyCtrl, shift = io.KeyShift;
  if (pressed(keys::kF1)) view_.showHelp = !view_.showHelp;
  if (ctrl) {
    if (pressed(keys::letter('Z'), true)) shift ? session.redo() : session.undo();
    if (pressed(keys::letter('Y'), true)) session.redo();
    if (pressed(keys::letter('Q'))) session.requestQuit();
    if (pressed(keys::letter('O'))) view_.openDialog = true;
    if (pressed(keys::letter('S'))) {
      if (shift) {
        view_.saveAsDialog = true;
      } else {
        try {
          session.save();
        } catch (const std::exception& e) {
          session.report(std::string("not saved: ") + e.what());
        }
      }
    }
    return;
  }
  // The rest act on the image: not while a dialog is up.
  if (ImGui::IsPopupOpen(nullptr, ImGuiPopupFlags_AnyPopupId)) return;
  if (!session.isOpen()) return;
  if (session.stage() == WorkflowStage::kAligning) {
    if (pressed(keys::kSpace)) session.capture();
  } else {
    const double step = shift ? 0.01 : 0.1;
    if (pressed(keys::kLeft, true)) session.nudgeThetaSV(-step);
    if (pressed(keys::kRight, true)) session.nudgeThetaSV(step);
    if (pressed(keys::letter('R'))) session.realign();
  }
  if (SourceRunner* runner = session.runner()) {
    if (pressed(keys::letter('P'))) runner->paused() ? runner->play() : runner->pause();
    if (pressed(keys::kPeriod, true)) {
      runner->pause();
      runner->step();
    }
    if (pressed(keys::kLeftBracket)) runner->setSpeed(runner->speed() * 0.5);
    if (pressed(keys::kRightBracket)) runner->setSpeed(runner->speed() * 2.0);
    if (pressed(keys::kHome)) runner->seek(0);
  }
  if (pressed(keys::letter('M'))) view_.loupe = !view_.loupe;
  if (pressed(keys::k0)) {
    view_.zoom = 1.0f;
    view_.panPx = ImVec2(0, 0);
  }
  // Manual head: held keys turn at 30 deg/s.
  const double turn = 30.0 * static_cast<double>(io.DeltaTime);
  double dAz = 0, dPitch = 0;
  if (io.KeysDown[keys::letter('J')]) dAz += turn;
  if (io.KeysDown[keys::letter('L')]) dAz -= turn;
  if (io.KeysDown[keys::letter('I')]) dPitch += turn;
  if (io.KeysDown[keys::letter('K')]) dPitch -= turn;
  if (dAz != 0 || dPitch != 0) session.turnHead(dAz, dPitch);
}

}  // namespace vantage::ui
