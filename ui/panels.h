// The side panels of the authoring tool, one class each: they show the session's state and
// turn input into session calls (which are core commands). No GL in here.
#pragma once

#include <imgui.h>

#include <cstdint>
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

// The spot's settings, all editable after it was made (docs/authoring-tool.md, "Site
// panel"): the camera and what changing it does to the landmarks, the simulator's panorama,
// sensor profile and seed, the matcher, the models and where they sit, the viewpoint. Each
// change is a SiteSetup action (a command on the undo stack); the panel keeps drafts of the
// fields that are applied together (camera, matcher).
class SitePanel {
 public:
  void draw(AuthoringSession& session, ImVec2 pos, ImVec2 size);
  // The next draw opens the camera section with the field of view ready to type.
  void focusCamera() { focusRequested_ = true; }

 private:
  void drawCamera(AuthoringSession& session);
  void drawSimulator(AuthoringSession& session);
  void drawMatcher(AuthoringSession& session);
  void drawModels(AuthoringSession& session);
  void drawViewpoint(AuthoringSession& session);
  void loadCamera(const CameraIntrinsics& camera);
  CameraIntrinsics draftCamera() const;
  void applyCamera(AuthoringSession& session, LandmarkPolicy policy);
  void applyPanorama(AuthoringSession& session);
  void addModel(AuthoringSession& session);

  uint64_t shownOpen_ = 0;  // the session's openCount() the drafts belong to
  bool focusRequested_ = false, focusFov_ = false;
  // The camera draft: 0 field of view, 1 fx fy cx cy + distortion, 2 a calibration file.
  int cameraFrom_ = 0;
  bool cameraEdited_ = false;
  int widthPx_ = 640, heightPx_ = 480;
  double hfovDeg_ = 51.0, vfovDeg_ = 0.0;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  double distortion_[5] = {0, 0, 0, 0, 0};
  char cameraFile_[1024] = "";
  std::string cameraProblem_;
  bool offerRecapture_ = false;
  // The simulator.
  char panorama_[1024] = "";
  bool panoramaEdited_ = false;
  uint64_t seed_ = 1;
  bool seedActive_ = false;
  std::string simulatorProblem_;
  // The matcher draft.
  SiteMatcher matcher_;
  bool matcherEdited_ = false;
  std::string matcherProblem_;
  bool offerMatcherRecapture_ = false;
  // Models and viewpoint.
  int selectedModel_ = -1;
  char modelPath_[1024] = "";
  std::string modelProblem_, viewpointProblem_;
  FileBrowser cameraBrowser_, panoramaBrowser_, modelBrowser_;
};

// A bare site (a site file without a project) that records no source: asks for the
// panorama or the recording it is authored on, once per open, instead of running the demo's
// panorama without saying so.
class SourceChoiceDialog {
 public:
  void draw(AuthoringSession& session);

 private:
  uint64_t askedFor_ = 0;  // the session's openCount() asked about
  char path_[1024] = "";
  int kind_ = 0;  // 0 panorama, 1 recording
  std::string problem_;
  FileBrowser browser_;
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
  SourceChoiceDialog sourceChoice_;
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

// Trace mode: how to trace, the orientation clicks are taken at, the polylines with their
// distances and the snap of each segment (or why not), the selected vertex, and the save
// of the traced model into the spot.
class TracePanel {
 public:
  void draw(AuthoringSession& session, ImVec2 pos, ImVec2 size);
  // W in Trace mode and the Save model button: the traced model under the typed name.
  void save(AuthoringSession& session);

 private:
  uint64_t shownOpen_ = 0;  // the session's openCount() the message belongs to
  char name_[128] = "traced";
  std::string message_;
  bool savedOk_ = false;
};

void drawHelpWindow(ViewState& view);

}  // namespace vantage::ui
