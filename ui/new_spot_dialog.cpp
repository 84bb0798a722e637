#include "ui/new_spot_dialog.h"

#include <algorithm>
#include <cstdio>

#include "core/util/message_text.h"
#include "core/util/text.h"
#include "ui/keys.h"

namespace vantage::ui {

namespace {

const char* kPopup = "New viewing spot";
const ImVec4 kRed(1.0f, 0.4f, 0.4f, 1.0f);

const BrowseFor kFolderFor{
    "spot-folder", "The spot's folder (created when missing)", {}, true, true, ""};
const BrowseFor kPanoramaFor{"panorama",
                             "A panorama for the simulator (360 x 180 deg, 2:1)",
                             {".exr", ".png", ".jpg", ".jpeg"},
                             false,
                             false,
                             ""};
const BrowseFor kRecordingFor{"recording", "A recording folder", {}, false, false, "meta.json"};
const BrowseFor kCameraFileFor{"camera-file",
                               "A camera calibration (OpenCV YAML/JSON, Kalibr camchain)",
                               {".yaml", ".yml", ".json"},
                               false,
                               false,
                               ""};
const BrowseFor kModelFor{"model", "A wireframe model (glTF)", {".gltf", ".glb"}, false, false, ""};

// A message in the dialog, wrapped at its width: red for a problem, grey for a note.
void drawMessage(const std::string& text, bool problem) {
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 680.0f);
  if (problem)
    ImGui::TextColored(kRed, "%s", displaySafe(text).c_str());
  else
    ImGui::TextDisabled("%s", displaySafe(text).c_str());
  ImGui::PopTextWrapPos();
}

void copy(char* buf, size_t size, const std::string& text) {
  std::snprintf(buf, size, "%s", text.c_str());
}

std::string describe(const CameraIntrinsics& k) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%d x %d px, fx %.2f fy %.2f, cx %.2f cy %.2f (%.1f x %.1f deg)%s",
                k.width, k.height, k.fx, k.fy, k.cx, k.cy, k.hfovDeg(), k.vfovDeg(),
                k.distortion.isZero() ? "" : ", with distortion");
  return buf;
}

bool numberField(const char* label, double* v, float width = 90.0f) {
  ImGui::SetNextItemWidth(width);
  return ImGui::InputDouble(label, v, 0.0, 0.0, "%.6g");
}

bool intField(const char* label, int* v, float width = 90.0f) {
  ImGui::SetNextItemWidth(width);
  return ImGui::InputInt(label, v, 0, 0);
}

}  // namespace

void NewSpotDialog::open(const NewSpot& spot) {
  base_ = spot;
  copy(name_, sizeof name_, spot.name);
  copy(folder_, sizeof folder_, spot.folder);
  sourceKind_ = static_cast<int>(spot.source.kind);
  copy(panorama_, sizeof panorama_, spot.source.simulator.panorama);
  copy(recording_, sizeof recording_, spot.source.recordingPath);
  copy(liveCamera_, sizeof liveCamera_, spot.source.live.camera);
  udpPort_ = spot.source.live.udpPort;
  frameSizeNote_.clear();
  frameSizeFailed_ = false;
  const SpotCamera& c = spot.camera;
  cameraFrom_ = static_cast<int>(c.from);
  widthPx_ = c.widthPx;
  heightPx_ = c.heightPx;
  hfovDeg_ = c.hfovDeg;
  vfovDeg_ = c.vfovDeg;
  fx_ = c.fx;
  fy_ = c.fy;
  cx_ = c.cx;
  cy_ = c.cy;
  const Distortion& d = c.distortion;
  const double coeffs[5] = {d.k1, d.k2, d.p1, d.p2, d.k3};
  std::copy(coeffs, coeffs + 5, distortion_);
  copy(cameraFile_, sizeof cameraFile_, c.file);
  models_.clear();
  for (const std::string& m : spot.modelPaths) copy(models_.emplace_back().data(), 1024, m);
  problems_.clear();
  error_.clear();
  replacing_.clear();
  summaryKey_.clear();
  openRequested_ = true;
}

NewSpot NewSpotDialog::spot() const {
  NewSpot s = base_;
  auto path = [](const char* typed) { return expandHome(std::string(trim(typed))); };
  s.name = name_;
  s.folder = path(folder_);
  s.source.kind = static_cast<SourceKind>(sourceKind_);
  s.source.simulator.panorama = path(panorama_);
  s.source.recordingPath = path(recording_);
  s.source.live.camera = std::string(trim(liveCamera_));
  s.source.live.udpPort = udpPort_;
  SpotCamera& c = s.camera;
  c.from = static_cast<SpotCameraFrom>(cameraFrom_);
  c.widthPx = widthPx_;
  c.heightPx = heightPx_;
  c.hfovDeg = hfovDeg_;
  c.vfovDeg = vfovDeg_;
  c.fx = fx_;
  c.fy = fy_;
  c.cx = cx_;
  c.cy = cy_;
  c.distortion = {distortion_[0], distortion_[1], distortion_[2], distortion_[3], distortion_[4]};
  c.file = path(cameraFile_);
  s.modelPaths.clear();
  for (const auto& m : models_)
    if (!trim(m.data()).empty()) s.modelPaths.push_back(path(m.data()));  // else an unused row
  return s;
}

void NewSpotDialog::create(AuthoringSession& session, bool replaceExisting) {
  const Result<SpotFiles> created = session.createSpot(spot(), replaceExisting);
  replacing_.clear();
  if (created) {
    ImGui::CloseCurrentPopup();
    return;
  }
  error_ = created.why();
}

void NewSpotDialog::drawProblems(SpotField field) const {
  for (const SpotProblem& p : problems_)
    if (p.field == field) drawMessage(p.message, /*problem=*/true);
}

const std::string& NewSpotDialog::cameraSummary() {
  const auto from = static_cast<SpotCameraFrom>(cameraFrom_);
  const bool reads = from == SpotCameraFrom::kFile || from == SpotCameraFrom::kRecording;
  std::string key = std::to_string(cameraFrom_) + "|" + std::to_string(sourceKind_);
  key += from == SpotCameraFrom::kFile ? cameraFile_ : recording_;
  if (reads && key == summaryKey_) return summary_;
  // Typed numbers are cheap to check every frame; files only when their path changes.
  summaryKey_ = key;
  const Result<CameraIntrinsics> camera = spotCameraOf(spot());
  summary_ = camera ? "camera: " + describe(*camera) : "";
  return summary_;
}

void NewSpotDialog::drawSource(RememberedFolders& folders) {
  ImGui::Separator();
  ImGui::TextUnformatted("Source");
  ImGui::RadioButton("panorama (simulator)", &sourceKind_,
                     static_cast<int>(SourceKind::kSimulator));
  ImGui::SameLine();
  if (ImGui::RadioButton("recording", &sourceKind_, static_cast<int>(SourceKind::kRecording)))
    cameraFrom_ = static_cast<int>(SpotCameraFrom::kRecording);  // its frames' camera, surely
  ImGui::SameLine();
  ImGui::RadioButton("live camera + UDP sensor", &sourceKind_, static_cast<int>(SourceKind::kLive));
  switch (static_cast<SourceKind>(sourceKind_)) {
    case SourceKind::kSimulator:
      pathField("panorama", panorama_, sizeof panorama_, kPanoramaFor, browser_, folders);
      ImGui::TextDisabled(
          "JPEG, PNG or OpenEXR, 360 x 180 deg (2:1); the head holds azimuth 0 for %.0f s",
          base_.source.simulator.holdSec);
      break;
    case SourceKind::kRecording:
      pathField("recording", recording_, sizeof recording_, kRecordingFor, browser_, folders);
      break;
    case SourceKind::kLive:
      ImGui::SetNextItemWidth(200);
      ImGui::InputText("camera (0, /dev/video0 or a video file)", liveCamera_, sizeof liveCamera_);
      intField("UDP port of the sensor stream", &udpPort_);
      break;
  }
  drawProblems(SpotField::kSource);
}

void NewSpotDialog::drawCamera(RememberedFolders& folders) {
  ImGui::Separator();
  ImGui::TextUnformatted("Camera");
  ImGui::RadioButton("field of view", &cameraFrom_, static_cast<int>(SpotCameraFrom::kFieldOfView));
  ImGui::SameLine();
  ImGui::RadioButton("fx fy cx cy", &cameraFrom_, static_cast<int>(SpotCameraFrom::kIntrinsics));
  ImGui::SameLine();
  ImGui::RadioButton("calibration file", &cameraFrom_, static_cast<int>(SpotCameraFrom::kFile));
  if (sourceKind_ == static_cast<int>(SourceKind::kRecording)) {
    ImGui::SameLine();
    ImGui::RadioButton("the recording's", &cameraFrom_,
                       static_cast<int>(SpotCameraFrom::kRecording));
  }
  switch (static_cast<SpotCameraFrom>(cameraFrom_)) {
    case SpotCameraFrom::kFieldOfView:
      intField("width px", &widthPx_);
      ImGui::SameLine();
      intField("height px", &heightPx_);
      drawLiveFrameSize();
      numberField("h fov deg", &hfovDeg_);
      ImGui::SameLine();
      numberField("v fov deg (0: square pixels)", &vfovDeg_);
      break;
    case SpotCameraFrom::kIntrinsics:
      intField("width px", &widthPx_);
      ImGui::SameLine();
      intField("height px", &heightPx_);
      drawLiveFrameSize();
      numberField("fx", &fx_);
      ImGui::SameLine();
      numberField("fy", &fy_);
      ImGui::SameLine();
      numberField("cx", &cx_);
      ImGui::SameLine();
      numberField("cy", &cy_);
      ImGui::TextDisabled("distortion, OpenCV's order:");
      for (int i = 0; i < 5; ++i) {
        static const char* const kNames[] = {"k1", "k2", "p1", "p2", "k3"};
        if (i > 0) ImGui::SameLine();
        numberField(kNames[i], &distortion_[i], 80.0f);
      }
      break;
    case SpotCameraFrom::kFile:
      pathField("calibration file", cameraFile_, sizeof cameraFile_, kCameraFileFor, browser_,
                folders);
      break;
    case SpotCameraFrom::kRecording:
      if (sourceKind_ != static_cast<int>(SourceKind::kRecording))
        cameraFrom_ = static_cast<int>(SpotCameraFrom::kFieldOfView);
      break;
  }
  if (const std::string& summary = cameraSummary(); !summary.empty())
    ImGui::TextDisabled("%s", displaySafe(summary).c_str());
  drawProblems(SpotField::kCamera);
}

void NewSpotDialog::drawLiveFrameSize() {
  if (sourceKind_ != static_cast<int>(SourceKind::kLive)) return;
  ImGui::SameLine();
  // Opens the camera: only on the operator's click, never while the dialog draws.
  if (ImGui::Button("Frame size from the camera")) {
    const std::string camera(trim(liveCamera_));
    const Result<FrameSizePx> size = liveCameraFrameSize(camera);
    frameSizeFailed_ = !size;
    if (size) {
      widthPx_ = size->widthPx;
      heightPx_ = size->heightPx;
      frameSizeNote_ = "camera " + camera + " gives " + std::to_string(size->widthPx) + "x" +
                       std::to_string(size->heightPx) + " frames";
    } else {
      frameSizeNote_ = size.why();
    }
  }
  if (!frameSizeNote_.empty()) drawMessage(frameSizeNote_, frameSizeFailed_);
}

void NewSpotDialog::drawModels(RememberedFolders& folders) {
  ImGui::Separator();
  ImGui::TextUnformatted("Wireframe models (none is fine: align by landmarks)");
  for (size_t i = 0; i < models_.size(); ++i) {
    ImGui::PushID(static_cast<int>(i));
    pathField("", models_[i].data(), models_[i].size(), kModelFor, browser_, folders, 400.0f);
    ImGui::SameLine();
    const bool remove = ImGui::SmallButton("remove");
    ImGui::PopID();
    if (remove) {
      models_.erase(models_.begin() + static_cast<std::ptrdiff_t>(i));
      break;
    }
  }
  if (ImGui::Button("Add a model...")) {
    std::array<char, 1024>& slot = models_.emplace_back();
    slot[0] = '\0';
    browser_.open(kModelFor, slot.data(), slot.size(), folders);
  }
  drawProblems(SpotField::kModels);
}

void NewSpotDialog::draw(AuthoringSession& session) {
  if (openRequested_) {
    ImGui::OpenPopup(kPopup);
    openRequested_ = false;
  }
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(1.0f);  // a form to read: the panels do not show through
  if (!ImGui::BeginPopupModal(kPopup, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  RememberedFolders& folders = session.folders();
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  ImGui::SetNextItemWidth(460);
  ImGui::InputText("name", name_, sizeof name_);
  drawProblems(SpotField::kName);
  pathField("folder", folder_, sizeof folder_, kFolderFor, browser_, folders);
  ImGui::TextDisabled("%s and %s are written into it", kSpotProjectFile, kSpotSiteFile);
  drawProblems(SpotField::kFolder);
  drawSource(folders);
  drawCamera(folders);
  drawModels(folders);
  ImGui::Separator();

  if (!error_.empty()) drawMessage(error_, /*problem=*/true);
  const bool browsing = browser_.isOpen();  // the keys below are the browser's then
  const bool chosen = browser_.draw(folders);
  if (chosen) summaryKey_.clear();
  if (!replacing_.empty()) {
    // Asked once the spot is otherwise fine: the old files are kept as .bak.
    for (const std::string& f : replacing_) ImGui::Text("%s exists.", displaySafe(f).c_str());
    if (ImGui::Button("Replace it (the old file is kept as .bak)")) create(session, true);
    ImGui::SameLine();
    if (ImGui::Button("Keep it")) replacing_.clear();
  } else {
    const bool enter =
        !browsing && !chosen && ImGui::IsWindowFocused(ImGuiFocusedFlags_RootAndChildWindows) &&
        (ImGui::IsKeyPressed(keys::kEnter) || ImGui::IsKeyPressed(keys::kKeypadEnter));
    if (ImGui::Button("Create and open") || enter) {
      error_.clear();
      const NewSpot s = spot();
      problems_ = checkNewSpot(s);
      if (problems_.empty()) {
        replacing_ = existingSpotFiles(s);
        if (replacing_.empty()) create(session, false);
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || (!browsing && !chosen && ImGui::IsKeyPressed(keys::kEscape)))
      ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace vantage::ui
