// The authoring tool's whole UI for one frame: layout, panels and the keyboard shortcuts.
// Only ImGui calls (no GL), so it runs headless with a bare ImGui context.
#pragma once

#include <imgui.h>

#include <vector>

#include "core/authoring/authoring_session.h"
#include "ui/held_keys.h"
#include "ui/image_view.h"
#include "ui/keys.h"
#include "ui/panels.h"
#include "ui/view_state.h"

namespace vantage::ui {

class VantageUi {
 public:
  // Between ImGui::NewFrame() and ImGui::Render(). texture: the current frame, or null;
  // keys: the key events since the previous frame; thumbnails: landmark template textures
  // (null headless); nowSec: the time on the keys' clock (< 0: ImGui::GetTime()).
  void draw(AuthoringSession& session, ImTextureID texture, const std::vector<KeyEvent>& keys = {},
            ThumbnailSource* thumbnails = nullptr, double nowSec = -1.0);
  ViewState& view() { return view_; }

  static constexpr float kSidePanelWidth = 400.0f;
  static constexpr float kStatusBarHeight = 26.0f;

 private:
  void handleShortcuts(AuthoringSession& session, const std::vector<KeyEvent>& keys, double nowSec);
  void handleKey(AuthoringSession& session, const KeyEvent& e);

  ViewState view_;
  HeldKeys headKeys_;  // I/J/K/L for the manual head
  MainMenu menu_;
  ImageView image_;
  CalibrationPanel calibration_;
  SitePanel site_;
  SourcePanel source_;
  AssistantPanel assistant_;
  LandmarkPanel landmarks_;
  TracePanel trace_;
  VerificationPanel verificationPanel_;
  StatusBar status_;
};

}  // namespace vantage::ui
