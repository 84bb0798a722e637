// File > New viewing spot (Ctrl+N), and what opening an image or a recording offers: the
// dialog that turns the operator's choices into a NewSpot (core/authoring/new_spot.h),
// shows what is wrong with them beside each part, asks before replacing an existing spot,
// and creates and opens it (AuthoringSession::createSpot).
#pragma once

#include <imgui.h>

#include <array>
#include <deque>
#include <string>
#include <vector>

#include "core/authoring/authoring_session.h"
#include "ui/file_browser.h"

namespace vantage::ui {

class NewSpotDialog {
 public:
  // Shows the dialog (in the next draw()) with the choices of `spot`: the defaults, or what
  // an opened image or recording offers.
  void open(const NewSpot& spot);
  // The dialog while it is open.
  void draw(AuthoringSession& session);

 private:
  NewSpot spot() const;  // the fields as a spot
  void create(AuthoringSession& session, bool replaceExisting);
  void drawProblems(SpotField field) const;
  void drawSource(RememberedFolders& folders);
  void drawCamera(RememberedFolders& folders);
  void drawModels(RememberedFolders& folders);
  // With a live camera as the source: a button that reads the camera's frame size into the
  // width and height, and what it found.
  void drawLiveFrameSize();
  // What the camera will be: computed from the typed numbers, or read from the file or
  // recording when its path changes.
  const std::string& cameraSummary();

  bool openRequested_ = false;
  NewSpot base_;  // settings the dialog does not show (the simulator's seed...), kept
  char name_[256] = "";
  char folder_[1024] = "";
  int sourceKind_ = 0;  // SourceKind
  char panorama_[1024] = "";
  char recording_[1024] = "";
  char liveCamera_[256] = "0";
  int udpPort_ = 5555;
  int cameraFrom_ = 1;  // SpotCameraFrom
  int widthPx_ = 640, heightPx_ = 480;
  double hfovDeg_ = 51.0, vfovDeg_ = 0.0;
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  double distortion_[5] = {0, 0, 0, 0, 0};
  char cameraFile_[1024] = "";
  std::deque<std::array<char, 1024>> models_;  // a deque: the browser writes into one
  std::vector<SpotProblem> problems_;
  std::string error_;
  std::vector<std::string> replacing_;  // existing files: asked before they are replaced
  std::string summaryKey_, summary_;
  std::string frameSizeNote_;  // what the last "Frame size from the camera" found
  bool frameSizeFailed_ = false;
  FileBrowser browser_;
};

}  // namespace vantage::ui
