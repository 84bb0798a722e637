// The side panels of the authoring tool, one class each: they show the session's state and
// turn input into session calls (which are core commands). No GL in here.
#pragma once

#include <imgui.h>

#include <optional>
#include <string>

#include "core/authoring/authoring_session.h"
#include "ui/file_browser.h"
#include "ui/new_spot_dialog.h"
#include "ui/view_state.h"

namespace vantage::ui {

// Paper 5.2: theta_VW^0, capture of R_ST^0, the calibration and theta_SV tuning, with the
// alignment score from the image's edges, its history and the auto-refine.
class CalibrationPanel {
 public:
  void draw(AuthoringSession& session, ViewState& view, ImVec2 pos, ImVec2 size);
};

// Source choice and playback, the simulated head, the overlay style.
class SourcePanel {
 public:
  void draw(AuthoringSession& session, ViewState& view, ImVec2 pos, ImVec2 size);

 private:
  char recordingPath_[512] = "";
  char camera_[256] = "0";
  int udpPort_ = 5555;
  bool edited_ = false;
};

// Beyond the paper: theta_SV (and optionally the mounting) from correspondences.
class AssistantPanel {
 public:
  void draw(AuthoringSession& session, ImVec2 pos, ImVec2 size);

 private:
  int refinement_ = 0;  // CalibrationRefinement
};

// Live numbers along the bottom: sensor and calibrated orientation, fps, dirty marker.
class StatusBar {
 public:
  void draw(const AuthoringSession& session, const ViewState& view, ImVec2 pos, ImVec2 size);
};

// Menus, the open (a file browser), new spot, save-as and export dialogs, the offer of a
// new spot for an opened image or recording, the questions about unsaved work and recovery,
// messages, and the help window.
class MainMenu {
 public:
  void draw(AuthoringSession& session, ViewState& view);
  void drawDialogs(AuthoringSession& session, ViewState& view);

 private:
  char path_[1024] = "";
  char exportPath_[1024] = "";
  std::string exportError_;
  std::string message_;
  std::optional<NewSpotOffer> offer_;
  NewSpotDialog newSpot_;
  FileBrowser openBrowser_;    // File > Open, at the top level
  FileBrowser dialogBrowser_;  // inside the save-as and export dialogs
};

// Paper 3.2-3.3: the landmarks (thumbnails, quality, rename, disable, delete, recapture),
// the selector's suggestions and the azimuth coverage.
class LandmarkPanel {
 public:
  void draw(AuthoringSession& session, ViewState& view, ThumbnailSource* thumbnails, ImVec2 pos,
            ImVec2 size);

 private:
  void drawCoverage(const AuthoringSession& session);
  char label_[128] = "";
  int labelFor_ = -1;
  int suggestCount_ = 6;
  std::string message_;
};

// Live verification: the DriftCompensator on the current source, per-landmark scores and
// residuals, the correction and the registration error over time, inject drift.
class VerificationPanel {
 public:
  void draw(AuthoringSession& session, ViewState& view, ImVec2 pos, ImVec2 size);
};

void drawHelpWindow(ViewState& view);

}  // namespace vantage::ui
