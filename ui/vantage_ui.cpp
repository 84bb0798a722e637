#include "ui/vantage_ui.h"

#include <algorithm>

#include "ui/actions.h"
#include "ui/keys.h"

namespace vantage::ui {

void VantageUi::draw(AuthoringSession& session, ImTextureID texture,
                     const std::vector<KeyEvent>& keys, ThumbnailSource* thumbnails,
                     double nowSec) {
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
  } else if (view_.showSite) {
    const float calH = bodyH * 0.30f;
    calibration_.draw(session, view_, ImVec2(sideX, top), ImVec2(kSidePanelWidth, calH));
    if (view_.focusSiteCamera) site_.focusCamera();
    view_.focusSiteCamera = false;
    site_.draw(session, ImVec2(sideX, top + calH), ImVec2(kSidePanelWidth, bodyH - calH));
  } else if (session.isOpen() && session.trace().mode()) {
    const float calH = bodyH * 0.30f;
    calibration_.draw(session, view_, ImVec2(sideX, top), ImVec2(kSidePanelWidth, calH));
    trace_.draw(session, ImVec2(sideX, top + calH), ImVec2(kSidePanelWidth, bodyH - calH));
  } else if (session.isOpen() && session.landmarks().mode()) {
    const float calH = bodyH * 0.26f;
    calibration_.draw(session, view_, ImVec2(sideX, top), ImVec2(kSidePanelWidth, calH));
    landmarks_.draw(session, view_, thumbnails, ImVec2(sideX, top + calH),
                    ImVec2(kSidePanelWidth, bodyH - calH));
  } else {
    const float calH = bodyH * 0.56f, srcH = bodyH * 0.24f;
    calibration_.draw(session, view_, ImVec2(sideX, top), ImVec2(kSidePanelWidth, calH));
    source_.draw(session, view_, ImVec2(sideX, top + calH), ImVec2(kSidePanelWidth, srcH));
    assistant_.draw(session, ImVec2(sideX, top + calH + srcH),
                    ImVec2(kSidePanelWidth, bodyH - calH - srcH));
  }
  status_.draw(session, view_, ImVec2(0, display.y - kStatusBarHeight),
               ImVec2(display.x, kStatusBarHeight));
  drawHelpWindow(view_);
  menu_.drawDialogs(session, view_);
  handleShortcuts(session, keys, nowSec < 0 ? ImGui::GetTime() : nowSec);
}

void VantageUi::handleShortcuts(AuthoringSession& session, const std::vector<KeyEvent>& keys,
                                double nowSec) {
  const ImGuiIO& io = ImGui::GetIO();
  // Manual head: held keys turn at 30 deg/s for the time they were really down (always
  // taken, so that a release during text input is not missed).
  headKeys_.take(keys);
  const double j = headKeys_.heldSec(keys::letter('J'), nowSec);
  const double l = headKeys_.heldSec(keys::letter('L'), nowSec);
  const double i = headKeys_.heldSec(keys::letter('I'), nowSec);
  const double k = headKeys_.heldSec(keys::letter('K'), nowSec);
  const double u = headKeys_.heldSec(keys::letter('U'), nowSec);
  const double o = headKeys_.heldSec(keys::letter('O'), nowSec);
  if (io.WantTextInput) return;
  for (const KeyEvent& e : keys)
    if (!e.release) handleKey(session, e);
  if (ImGui::IsPopupOpen(nullptr, ImGuiPopupFlags_AnyPopupId) || !session.isOpen()) return;
  constexpr double kTurnDegPerSec = 30.0;
  const double dAz = kTurnDegPerSec * (j - l), dPitch = kTurnDegPerSec * (i - k);
  const double dRoll = kTurnDegPerSec * (u - o);
  if (dAz == 0 && dPitch == 0 && dRoll == 0) return;
  if (session.source().manualHead()) {
    session.source().turnHead(dAz, dPitch, dRoll);
  } else {
    view_.headHint = "the head is scripted: tick \"manual head\" in the Source panel to turn it";
    view_.headHintUntilSec = ImGui::GetTime() + 4.0;
  }
}

void VantageUi::handleKey(AuthoringSession& session, const KeyEvent& e) {
  const int key = e.key;
  if (key == keys::kF1 && !e.repeat) view_.showHelp = !view_.showHelp;
  if (e.ctrl) {
    if (key == keys::letter('Z')) e.shift ? session.redo() : session.undo();
    if (key == keys::letter('Y')) session.redo();
    if (e.repeat) return;
    if (key == keys::letter('Q')) session.unsavedWork().requestQuit();
    if (key == keys::letter('O')) view_.openDialog = true;
    if (key == keys::letter('N')) view_.newSpotDialog = true;
    if (key == keys::letter('E') && session.isOpen()) view_.exportDialog = true;
    if (key == keys::letter('S')) {
      if (e.shift)
        view_.saveAsDialog = true;
      else
        session.trySave();
    }
    return;
  }
  // The rest act on the image: not while a dialog is up.
  if (ImGui::IsPopupOpen(nullptr, ImGuiPopupFlags_AnyPopupId) || !session.isOpen()) return;
  LandmarkEditor& landmarks = session.landmarks();
  CalibrationWorkflow& calibration = session.calibration();
  SourceFeed& source = session.source();
  if (key == keys::letter('A') && !e.repeat) toggleLandmarksMode(session);
  if (key == keys::letter('T') && !e.repeat) toggleTraceMode(session);
  TraceEditor& trace = session.trace();
  if (trace.mode()) {
    // Trace mode's keys; a refusal (nothing to end or delete) is said in the panel's list.
    if (key == keys::kEnter || key == keys::kKeypadEnter) (void)trace.endPolyline();
    if (key == keys::kBackspace) (void)trace.deleteLastVertex();
    if (key == keys::letter('W') && !e.repeat) trace_.save(session);
    if (key == keys::kDelete && trace.selected()) (void)trace.deleteVertex(*trace.selected());
    if (key == keys::kEscape) {
      if (trace.state().open >= 0)
        (void)trace.endPolyline();
      else
        trace.select(std::nullopt);
    }
  }
  if (key == keys::letter('V') && !e.repeat) toggleVerification(session, view_);
  if (key == keys::letter('S') && !e.repeat) toggleSitePanel(view_);
  if (key == keys::letter('D') && !e.repeat && view_.showVerification) injectDrift(session, view_);
  const std::optional<int> selected = landmarks.selected();
  if (landmarks.mode() && selected && calibration.stage() == WorkflowStage::kTuning &&
      (key == keys::kLeft || key == keys::kRight || key == keys::kUp || key == keys::kDown)) {
    // The arrows move the selected landmark (image v grows downwards).
    const double step = e.shift ? 0.1 : 1.0;
    const Vec2 d = key == keys::kLeft    ? Vec2(-step, 0)
                   : key == keys::kRight ? Vec2(step, 0)
                   : key == keys::kUp    ? Vec2(0, -step)
                                         : Vec2(0, step);
    session.messages().check(landmarks.nudge(*selected, d), "nudge");
  } else if (calibration.stage() == WorkflowStage::kAligning) {
    if (key == keys::kSpace && !e.repeat) calibration.capture();
  } else {
    const double step = e.shift ? 0.01 : 0.1;
    if (key == keys::kLeft) calibration.nudgeThetaSV(-step);
    if (key == keys::kRight) calibration.nudgeThetaSV(step);
    if (key == keys::letter('R') && !e.repeat) calibration.realign();
  }
  if (key == keys::kPeriod) source.stepOne();
  if (e.repeat) return;
  if (key == keys::letter('P')) source.togglePlay();
  if (key == keys::kLeftBracket) source.setSpeed(source.speed() * 0.5);
  if (key == keys::kRightBracket) source.setSpeed(source.speed() * 2.0);
  if (key == keys::kHome) source.seek(0);
  if (key == keys::kDelete && landmarks.mode() && selected) landmarks.remove(*selected);
  if (key == keys::kEscape) landmarks.deselect();
  if (key == keys::letter('M')) view_.loupe = !view_.loupe;
  if (key == keys::letter('C')) view_.colourImage = !view_.colourImage;
  if (key == keys::letter('H')) session.setManualHead(!source.manualHead());
  if (key == keys::letter('F')) autoRefine(session, view_);
  if (key == keys::k0) fitImage(view_);
}

}  // namespace vantage::ui
