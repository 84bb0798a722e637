#include <cinttypes>
#include <cstdio>
#include <filesystem>

#include "core/sim/sensor_model.h"
#include "core/util/message_text.h"
#include "ui/keys.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

const ImVec4 kRed(1.0f, 0.4f, 0.4f, 1.0f);
const ImVec4 kAmber(1.0f, 0.8f, 0.2f, 1.0f);

const BrowseFor kPanoramaFor{"panorama",
                             "A panorama for the simulator (360 x 180 deg, 2:1)",
                             {".exr", ".png", ".jpg", ".jpeg"},
                             false,
                             false,
                             ""};
const BrowseFor kCameraFileFor{"camera-file",
                               "A camera calibration (OpenCV YAML/JSON, Kalibr camchain)",
                               {".yaml", ".yml", ".json"},
                               false,
                               false,
                               ""};
const BrowseFor kModelFor{"model", "Add a wireframe model (glTF)", {".gltf", ".glb"}, false, false,
                          ""};

// Enter pressed in the field just left: apply what was typed.
bool enterOn() { return ImGui::IsItemDeactivated() && ImGui::IsKeyPressed(keys::kEnter, false); }

bool number(const char* label, double* v, float width = 80.0f, const char* format = "%.6g") {
  ImGui::SetNextItemWidth(width);
  return ImGui::InputDouble(label, v, 0.0, 0.0, format);
}

bool integer(const char* label, int* v, float width = 80.0f) {
  ImGui::SetNextItemWidth(width);
  return ImGui::InputInt(label, v, 0, 0);
}

void problem(const std::string& text) {
  if (text.empty()) return;
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextColored(kRed, "%s", displaySafe(text).c_str());
  ImGui::PopTextWrapPos();
}

void note(const std::string& text) {
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextDisabled("%s", text.c_str());
  ImGui::PopTextWrapPos();
}

std::string fileName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

}  // namespace

void SitePanel::loadCamera(const CameraIntrinsics& k) {
  widthPx_ = k.width;
  heightPx_ = k.height;
  hfovDeg_ = k.hfovDeg();
  vfovDeg_ = k.vfovDeg();
  fx_ = k.fx;
  fy_ = k.fy;
  cx_ = k.cx;
  cy_ = k.cy;
  const Distortion& d = k.distortion;
  distortion_[0] = d.k1;
  distortion_[1] = d.k2;
  distortion_[2] = d.p1;
  distortion_[3] = d.p2;
  distortion_[4] = d.k3;
}

CameraIntrinsics SitePanel::draftCamera() const {
  if (cameraFrom_ == 0) return CameraIntrinsics::fromFov(widthPx_, heightPx_, hfovDeg_, vfovDeg_);
  CameraIntrinsics k;
  k.width = widthPx_;
  k.height = heightPx_;
  k.fx = fx_;
  k.fy = fy_;
  k.cx = cx_;
  k.cy = cy_;
  k.distortion = {distortion_[0], distortion_[1], distortion_[2], distortion_[3], distortion_[4]};
  return k;
}

void SitePanel::applyCamera(AuthoringSession& session, LandmarkPolicy policy) {
  SiteSetup& setup = session.setup();
  const Status done = cameraFrom_ == 2 ? setup.setCameraFromFile(cameraFile_, policy)
                                       : setup.setCamera(draftCamera(), policy);
  cameraProblem_ = done ? "" : done.why();
  // A refusal because of the landmarks offers the recapture; other problems do not.
  offerRecapture_ = !done && policy == LandmarkPolicy::kRefuse &&
                    !setup.cameraChangeEffect().empty() &&
                    done.why().find(setup.cameraChangeEffect()) != std::string::npos;
  if (done) cameraEdited_ = false;
}

void SitePanel::drawCamera(AuthoringSession& session) {
  SiteSetup& setup = session.setup();
  const CameraIntrinsics& k = session.site().camera;
  if (!cameraEdited_) loadCamera(k);
  ImGui::Text("%d x %d, fx %.2f fy %.2f, cx %.1f cy %.1f", k.width, k.height, k.fx, k.fy, k.cx,
              k.cy);
  ImGui::TextDisabled("%.2f x %.2f deg%s", k.hfovDeg(), k.vfovDeg(),
                      k.distortion.isZero() ? ", no distortion" : ", with distortion");
  if (session.files().project().source.kind == SourceKind::kRecording) {
    note("The source is a recording: its frames are its camera's, which the site's must be.");
    if (ImGui::Button("Use the recording's camera")) {
      const Result<CameraIntrinsics> recorded = setup.recordingCamera();
      if (recorded) {
        loadCamera(*recorded);
        cameraFrom_ = 1;
        applyCamera(session, LandmarkPolicy::kRefuse);
      } else {
        cameraProblem_ = recorded.why();
      }
    }
  }
  ImGui::RadioButton("field of view", &cameraFrom_, 0);
  ImGui::SameLine();
  ImGui::RadioButton("fx fy cx cy", &cameraFrom_, 1);
  ImGui::SameLine();
  ImGui::RadioButton("file", &cameraFrom_, 2);
  bool edited = false, enter = false;
  if (cameraFrom_ != 2) {
    edited |= integer("width px", &widthPx_, 60.0f);
    enter |= enterOn();
    ImGui::SameLine();
    edited |= integer("height px", &heightPx_, 60.0f);
    enter |= enterOn();
  }
  if (cameraFrom_ == 0) {
    if (focusFov_) {
      ImGui::SetKeyboardFocusHere();  // S opens the panel ready to type the field of view
      focusFov_ = false;
    }
    edited |= number("h fov deg", &hfovDeg_, 70.0f, "%.4g");
    enter |= enterOn();
    ImGui::SameLine();
    edited |= number("v fov deg", &vfovDeg_, 70.0f, "%.4g");
    enter |= enterOn();
    note("v fov 0: square pixels; the principal point at the centre.");
  } else if (cameraFrom_ == 1) {
    edited |= number("fx", &fx_, 75.0f);
    enter |= enterOn();
    ImGui::SameLine();
    edited |= number("fy", &fy_, 75.0f);
    enter |= enterOn();
    edited |= number("cx", &cx_, 75.0f);
    enter |= enterOn();
    ImGui::SameLine();
    edited |= number("cy", &cy_, 75.0f);
    enter |= enterOn();
    static const char* const kNames[] = {"k1", "k2", "p1", "p2", "k3"};
    for (int i = 0; i < 5; ++i) {
      if (i > 0) ImGui::SameLine();
      edited |= number(kNames[i], &distortion_[i], 40.0f, "%.3g");
      enter |= enterOn();
    }
  } else {
    bool entered = false;
    edited |= pathField("file", cameraFile_, sizeof cameraFile_, kCameraFileFor, cameraBrowser_,
                        session.folders(), 250.0f, &entered);
    enter |= entered;
  }
  cameraEdited_ |= edited;
  if (setup.pendingCamera()) {
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextColored(kAmber,
                       "Changing the camera: waiting for the first frame of the new camera to "
                       "recapture the landmarks (play or step the source).");
    ImGui::PopTextWrapPos();
    if (ImGui::Button("Cancel the camera change")) setup.cancelCameraChange();
    return;
  }
  if (ImGui::Button("Apply camera") || enter) applyCamera(session, LandmarkPolicy::kRefuse);
  ImGui::SameLine();
  if (ImGui::Button("Revert##camera")) {
    cameraEdited_ = false;
    cameraProblem_.clear();
    offerRecapture_ = false;
  }
  if (const std::string effect = setup.cameraChangeEffect(); !effect.empty() && !offerRecapture_)
    note("With landmarks a new camera is refused unless they are recaptured.");
  problem(cameraProblem_);
  if (offerRecapture_) {
    const std::string label = "Change and recapture the " +
                              std::to_string(session.site().landmarks.size()) + " landmarks";
    if (ImGui::Button(label.c_str())) applyCamera(session, LandmarkPolicy::kRecapture);
  }
}

void SitePanel::applyPanorama(AuthoringSession& session) {
  const Status done = session.setup().setPanorama(panorama_);
  simulatorProblem_ = done ? "" : done.why();
  if (done) panoramaEdited_ = false;
}

void SitePanel::addModel(AuthoringSession& session) {
  SiteSetup& setup = session.setup();
  const Status done = setup.addModel(modelPath_);
  modelProblem_ = done ? "" : done.why();
  if (!done) return;
  selectedModel_ = static_cast<int>(setup.models().size()) - 1;
  modelPath_[0] = '\0';
}

void SitePanel::drawSimulator(AuthoringSession& session) {
  SiteSetup& setup = session.setup();
  const SourceSettings& source = session.files().project().source;
  const SimulatorSettings& sim = source.simulator;
  if (source.kind != SourceKind::kSimulator)
    note("The source is not the simulator: these apply when it runs.");
  if (session.files().bare())
    note(
        "A bare site (no project): its panorama is recorded in the site file; the sensor "
        "profile and seed are not saved (File > New viewing spot makes a project).");
  ImGui::Text("panorama %s", sim.panorama.empty() ? "(none)" : displaySafe(sim.panorama).c_str());
  if (!panoramaEdited_) std::snprintf(panorama_, sizeof panorama_, "%s", sim.panorama.c_str());
  bool enter = false;
  panoramaEdited_ |= pathField("file", panorama_, sizeof panorama_, kPanoramaFor, panoramaBrowser_,
                               session.folders(), 250.0f, &enter);
  if (ImGui::Button("Apply panorama") || enter) applyPanorama(session);
  const std::vector<std::string> profiles = sensorProfileNames();
  int profile = 0;
  for (size_t i = 0; i < profiles.size(); ++i)
    if (profiles[i] == sim.sensorProfile) profile = static_cast<int>(i);
  ImGui::SetNextItemWidth(100);
  if (ImGui::BeginCombo("sensor profile", sim.sensorProfile.c_str())) {
    for (size_t i = 0; i < profiles.size(); ++i) {
      if (ImGui::Selectable(profiles[i].c_str(), static_cast<int>(i) == profile)) {
        const Status done = setup.setSensorProfile(profiles[i]);
        simulatorProblem_ = done ? "" : done.why();
      }
    }
    ImGui::EndCombo();
  }
  if (!seedActive_) seed_ = sim.seed;
  ImGui::SetNextItemWidth(120);
  ImGui::InputScalar("seed", ImGuiDataType_U64, &seed_);
  seedActive_ = ImGui::IsItemActive();
  if (ImGui::IsItemDeactivatedAfterEdit()) {
    const Status done = setup.setSeed(seed_);
    simulatorProblem_ = done ? "" : done.why();
  }
  note(
      "Another seed or sensor profile is another simulated sensor: its mounting and drift "
      "differ, so a calibration made on the old one will not fit it.");
  problem(simulatorProblem_);
}

void SitePanel::drawMatcher(AuthoringSession& session) {
  SiteSetup& setup = session.setup();
  if (!matcherEdited_) matcher_ = session.site().matcher;
  CompensatorOptions& c = matcher_.compensator;
  bool edited = false, enter = false;
  edited |= integer("N template px", &matcher_.templateSizePx, 60.0f);
  enter |= enterOn();
  ImGui::SameLine();
  edited |= integer("m", &c.searchHalfWidthPx, 40.0f);
  enter |= enterOn();
  ImGui::SameLine();
  edited |= integer("n", &c.searchHalfHeightPx, 40.0f);
  enter |= enterOn();
  int score = c.match.score == MatchScore::kZncc ? 1 : 0;
  ImGui::SetNextItemWidth(80);
  if (ImGui::Combo("score", &score, "SSD\0ZNCC\0")) {
    c.match.score = score == 1 ? MatchScore::kZncc : MatchScore::kSsd;
    edited = true;
  }
  ImGui::SameLine();
  int mode = c.mode == CorrectionMode::kFull ? 1 : 0;
  ImGui::SetNextItemWidth(80);
  if (ImGui::Combo("mode", &mode, "paper\0full\0")) {
    c.mode = mode == 1 ? CorrectionMode::kFull : CorrectionMode::kPaper;
    edited = true;
  }
  edited |= number("min similarity", &c.match.minSimilarity, 60.0f, "%.3g");
  enter |= enterOn();
  ImGui::SameLine();
  edited |= integer("min reliable", &c.minReliable, 40.0f);
  enter |= enterOn();
  matcherEdited_ |= edited;
  if (ImGui::Button("Apply matcher") || enter) {
    const Status done = setup.setMatcher(matcher_, LandmarkPolicy::kRefuse);
    matcherProblem_ = done ? "" : done.why();
    offerMatcherRecapture_ = !done && !setup.templateSizeChangeEffect().empty() &&
                             done.why().find(setup.templateSizeChangeEffect()) != std::string::npos;
    if (done) matcherEdited_ = false;
  }
  ImGui::SameLine();
  if (ImGui::Button("Revert##matcher")) {
    matcherEdited_ = false;
    matcherProblem_.clear();
    offerMatcherRecapture_ = false;
  }
  note("The verification picks the new settings up at Restart with the site.");
  problem(matcherProblem_);
  if (offerMatcherRecapture_ && ImGui::Button("Change N and recapture the landmarks")) {
    const Status done = setup.setMatcher(matcher_, LandmarkPolicy::kRecapture);
    matcherProblem_ = done ? "" : done.why();
    offerMatcherRecapture_ = false;
    if (done) matcherEdited_ = false;
  }
}

void SitePanel::drawModels(AuthoringSession& session) {
  SiteSetup& setup = session.setup();
  const std::vector<SiteModelRow> rows = setup.models();
  if (rows.empty()) note("No model: the calibration panel says how to align without one.");
  if (selectedModel_ >= static_cast<int>(rows.size())) selectedModel_ = -1;
  std::optional<size_t> remove;
  for (size_t i = 0; i < rows.size(); ++i) {
    const SiteModelRow& r = rows[i];
    ImGui::PushID(static_cast<int>(i));
    const std::string label = fileName(r.path) + (r.inSiteFile ? " (site file)" : "");
    if (ImGui::Selectable(displaySafe(label).c_str(), selectedModel_ == static_cast<int>(i), 0,
                          ImVec2(220, 0)))
      selectedModel_ = selectedModel_ == static_cast<int>(i) ? -1 : static_cast<int>(i);
    ImGui::SameLine();
    if (r.problem.empty())
      ImGui::TextDisabled("%zu segments", r.segments);
    else
      ImGui::TextColored(kRed, "not loaded");
    ImGui::SameLine();
    if (ImGui::SmallButton("remove")) remove = i;
    if (!r.problem.empty()) problem(r.problem);
    ImGui::PopID();
  }
  if (remove) {
    const Status done = setup.removeModel(*remove);
    modelProblem_ = done ? "" : done.why();
    if (selectedModel_ == static_cast<int>(*remove)) selectedModel_ = -1;
    if (selectedModel_ > static_cast<int>(*remove)) --selectedModel_;
    return;  // `rows` is the list before: drawn anew from the next frame
  }
  bool enter = false;
  pathField("model", modelPath_, sizeof modelPath_, kModelFor, modelBrowser_, session.folders(),
            250.0f, &enter);
  if (ImGui::Button("Add model (.gltf, .glb)") || enter) {
    addModel(session);
    return;  // `rows` is the list before: the new one is drawn from the next frame
  }
  problem(modelProblem_);
  if (selectedModel_ < 0 || selectedModel_ >= static_cast<int>(rows.size())) return;
  const SiteModelRow& r = rows[static_cast<size_t>(selectedModel_)];
  ImGui::Separator();
  ImGui::TextUnformatted(displaySafe(fileName(r.path)).c_str());
  if (r.inSiteFile) {
    note("A model of the site file is drawn as its file is: its coordinates must be W's.");
    return;
  }
  ModelPlacement p = r.placement;
  bool changed = false;
  int units = static_cast<int>(p.units);
  ImGui::SetNextItemWidth(60);
  if (ImGui::Combo("units", &units, "m\0cm\0mm\0ft\0in\0")) {
    p.units = static_cast<LengthUnit>(units);
    changed = true;
  }
  ImGui::SameLine();
  int up = p.up == UpAxis::kZ ? 1 : 0;
  ImGui::SetNextItemWidth(60);
  if (ImGui::Combo("up axis", &up, "y\0z\0")) {
    p.up = up == 1 ? UpAxis::kZ : UpAxis::kY;
    changed = true;
  }
  ImGui::SetNextItemWidth(240);
  changed |= ImGui::DragScalarN("position m", ImGuiDataType_Double, p.positionM.data(), 3, 0.01f,
                                nullptr, nullptr, "%.3f");
  ImGui::SetNextItemWidth(240);
  double angles[3] = {p.azimuthDeg, p.pitchDeg, p.rollDeg};
  if (ImGui::DragScalarN("az pitch roll deg", ImGuiDataType_Double, angles, 3, 0.05f, nullptr,
                         nullptr, "%.2f")) {
    p.azimuthDeg = angles[0];
    p.pitchDeg = angles[1];
    p.rollDeg = angles[2];
    changed = true;
  }
  note(
      "Drag or Ctrl+click to type; the overlay follows. Azimuth turns the model left about "
      "its position, as a camera's azimuth.");
  if (changed) {
    const Status done = setup.setModelPlacement(static_cast<size_t>(selectedModel_), p);
    modelProblem_ = done ? "" : done.why();
  }
}

void SitePanel::drawViewpoint(AuthoringSession& session) {
  SiteSetup& setup = session.setup();
  Vec3 v = session.site().viewpointW;
  ImGui::SetNextItemWidth(240);
  if (ImGui::DragScalarN("in W, m", ImGuiDataType_Double, v.data(), 3, 0.01f, nullptr, nullptr,
                         "%.3f")) {
    const Status done = setup.setViewpoint(v);
    viewpointProblem_ = done ? "" : done.why();
  }
  const std::vector<SiteModelRow> rows = setup.models();
  if (selectedModel_ >= 0 && selectedModel_ < static_cast<int>(rows.size())) {
    const SiteModelRow& r = rows[static_cast<size_t>(selectedModel_)];
    if (std::optional<Vec3> inModel = setup.viewpointInModel(static_cast<size_t>(selectedModel_))) {
      const std::string label = "in " + fileName(r.path) + ", " +
                                lengthUnitName(r.placement.units) + ", " +
                                upAxisName(r.placement.up) + " up";
      ImGui::SetNextItemWidth(240);
      if (ImGui::DragScalarN(displaySafe(label).c_str(), ImGuiDataType_Double, inModel->data(), 3,
                             0.01f, nullptr, nullptr, "%.3f")) {
        const Status done =
            setup.setViewpointInModel(static_cast<size_t>(selectedModel_), *inModel);
        viewpointProblem_ = done ? "" : done.why();
      }
    }
  } else {
    note("Select a model to read and type the viewpoint in its own coordinates.");
  }
  note("Where the camera is in the models' world; the overlay follows.");
  problem(viewpointProblem_);
}

void SitePanel::draw(AuthoringSession& session, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin("Site", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  if (!session.isOpen()) {
    ImGui::TextUnformatted("No project open.");
    ImGui::End();
    return;
  }
  if (session.openCount() != shownOpen_) {  // another spot: drop the drafts of the last one
    const bool focus = focusRequested_;
    *this = SitePanel();
    shownOpen_ = session.openCount();
    focusRequested_ = focus;
  }
  if (focusRequested_) {
    focusFov_ = true;
    focusRequested_ = false;
    cameraFrom_ = 0;
    ImGui::SetNextItemOpen(true);
  } else {
    ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  }
  if (ImGui::CollapsingHeader("Camera")) drawCamera(session);
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (ImGui::CollapsingHeader("Simulator")) drawSimulator(session);
  if (ImGui::CollapsingHeader("Matcher")) drawMatcher(session);
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (ImGui::CollapsingHeader("Models")) drawModels(session);
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (ImGui::CollapsingHeader("Viewpoint")) drawViewpoint(session);
  ImGui::Separator();
  note(
      "Every change here is one undo step (Ctrl+Z); Save (Ctrl+S) writes the site and the "
      "project.");
  // The browsers are modal popups of this window, whichever section opened them.
  if (cameraBrowser_.draw(session.folders())) {
    cameraFrom_ = 2;
    applyCamera(session, LandmarkPolicy::kRefuse);
  }
  if (panoramaBrowser_.draw(session.folders())) {
    panoramaEdited_ = true;
    applyPanorama(session);
  }
  if (modelBrowser_.draw(session.folders())) addModel(session);
  ImGui::End();
}

}  // namespace vantage::ui
