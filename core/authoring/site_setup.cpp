#include "core/authoring/site_setup.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/authoring/new_spot.h"
#include "core/authoring/project_commands.h"
#include "core/io/camera_import.h"
#include "core/io/recording.h"
#include "core/replay/replay.h"
#include "core/sensor/panorama.h"
#include "core/sim/sensor_model.h"
#include "core/site/site_file.h"
#include "core/util/message_text.h"
#include "core/util/sha256.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {

bool sameCamera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  const Distortion &da = a.distortion, &db = b.distortion;
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && da.k1 == db.k1 && da.k2 == db.k2 && da.p1 == db.p1 &&
         da.p2 == db.p2 && da.k3 == db.k3;
}

std::string absolute(const std::string& path) {
  std::error_code ec;
  const fs::path a = fs::absolute(fs::path(path), ec);
  return (ec ? fs::path(path) : a).lexically_normal().string();
}

std::string fileName(const std::string& path) { return fs::path(path).filename().string(); }

std::string landmarkName(const Site& site, int id) {
  for (const Landmark& lm : site.landmarks)
    if (lm.id == id) return lm.label.empty() ? "landmark " + std::to_string(id) : lm.label;
  return "landmark " + std::to_string(id);
}

std::string plural(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

bool finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

}  // namespace

SiteSetup::SiteSetup(DocumentFiles& files, SourceFeed& source, SiteWireframes& wireframes,
                     const CalibrationWorkflow& calibration, const LandmarkEditor& landmarks,
                     AssistantObservations& assistant, VerificationRun& verification,
                     OperatorMessages& messages)
    : files_(files),
      source_(source),
      wireframes_(wireframes),
      calibration_(calibration),
      landmarks_(landmarks),
      assistant_(assistant),
      verification_(verification),
      messages_(messages),
      drawnViewpointW_(files.site().viewpointW) {}

// --- camera

std::string SiteSetup::cameraChangeEffect() const {
  const size_t n = files_.site().landmarks.size();
  if (n == 0) return "";
  return plural(n, "landmark was", "landmarks were") +
         " captured through the current camera: with another camera their templates and "
         "where they are drawn would not fit. Change and recapture takes each again from the "
         "first frame of the new camera, at the calibrated orientation (one undo step); one "
         "not in that frame is disabled until recaptured. Or delete the landmarks first.";
}

Result<CameraIntrinsics> SiteSetup::recordingCamera() const {
  const SourceSettings& s = files_.project().source;
  if (s.kind != SourceKind::kRecording) return Failure{"the source is not a recording"};
  const std::string dir = resolveProjectPath(files_.basePath(), s.recordingPath);
  try {
    return Recording::open(dir).meta().camera;
  } catch (const std::exception& e) {
    return Failure{std::string("no camera from the recording: ") + e.what()};
  }
}

Status SiteSetup::setCamera(const CameraIntrinsics& camera, LandmarkPolicy policy) {
  if (std::string why = camera.check(); !why.empty()) return Failure{"camera: " + why};
  const Site& site = files_.site();
  if (files_.project().source.kind == SourceKind::kRecording) {
    // The recording's frames were taken with its camera: any other would give landmarks and
    // the overlay wrong directions (the source refuses such a site).
    const Result<CameraIntrinsics> recorded = recordingCamera();
    if (!recorded) return Failure{recorded.why()};
    if (std::string m = cameraMismatch(camera, "the new camera", *recorded, "the recording");
        !m.empty())
      return Failure{m +
                     ": the site's camera must be the recording's (use the recording's camera)"};
  }
  if (sameCamera(camera, site.camera)) {
    cancelCameraChange();
    return Done{};
  }
  if (site.landmarks.empty()) {
    pendingCamera_.reset();
    files_.document().execute(commands::setCamera(camera));
    sync();
    return Done{};
  }
  if (policy == LandmarkPolicy::kRefuse)
    return Failure{"camera not changed: " + cameraChangeEffect()};
  if (!site.calibrationInfo.calibrated)
    return Failure{
        "camera not changed: the landmarks are recaptured at the calibrated orientation and "
        "the site is not calibrated (calibrate first, or delete the landmarks)"};
  // The landmarks are recaptured from a frame of the new camera: the source restarts with
  // it, and the change is made when that frame is shown (finishCameraChange).
  pendingCamera_ = camera;
  sync();
  return Done{};
}

Status SiteSetup::setCameraFromFile(const std::string& path, LandmarkPolicy policy) {
  if (path.empty())
    return Failure{"choose a calibration file (OpenCV YAML/JSON or a Kalibr camchain)"};
  try {
    return setCamera(importCameraFile(absolute(path)).intrinsics, policy);
  } catch (const CameraImportError& e) {
    return Failure{e.what()};
  }
}

void SiteSetup::cancelCameraChange() {
  if (!pendingCamera_) return;
  pendingCamera_.reset();
  sync();
}

void SiteSetup::finishCameraChange() {
  if (!sameCamera(source_.camera(), *pendingCamera_)) return;  // not restarted with it yet
  if (!source_.error().empty()) {
    messages_.report("camera not changed: the source does not run with it: " + source_.error());
    pendingCamera_.reset();
    return;
  }
  if (!source_.hasFrame()) return;             // waiting for its first frame
  if (!calibration_.calibratedR_VW()) return;  // no sensor sample at this frame yet
  const Result<LandmarkEditor::Recaptured> r =
      landmarks_.recaptureAll(*pendingCamera_, files_.site().matcher);
  const CameraIntrinsics camera = *pendingCamera_;
  pendingCamera_.reset();
  if (!r) {
    messages_.report("camera not changed: " + r.why());
    return;
  }
  const Site& site = files_.site();
  std::string report = "camera changed; " + plural(r->landmarks.size(), "landmark", "landmarks") +
                       " recaptured from frame " + std::to_string(source_.frameIndex());
  if (!r->missed.empty()) {
    report +=
        "; not in that frame, so disabled until recaptured (turn to each, then recapture it):";
    for (const auto& [id, why] : r->missed) report += "\n  " + landmarkName(site, id) + ": " + why;
  }
  {
    SiteDocument::Group group(
        files_.document(),
        "Change the camera, recapture " + plural(r->landmarks.size(), "landmark", "landmarks"));
    files_.document().execute(commands::setCamera(camera));
    for (const Landmark& lm : r->landmarks)
      files_.document().execute(commands::replaceLandmark(lm));
    for (const auto& missed : r->missed) {
      const int id = missed.first;
      const auto it = std::find_if(site.landmarks.begin(), site.landmarks.end(),
                                   [id](const Landmark& l) { return l.id == id; });
      if (it != site.landmarks.end() && it->enabled)
        files_.document().execute(commands::setLandmarkEnabled(id, false));
    }
  }
  messages_.report(report);
}

// --- matcher

std::string SiteSetup::templateSizeChangeEffect() const {
  const Site& site = files_.site();
  const size_t n = site.landmarks.size();
  if (n == 0) return "";
  const std::string size = std::to_string(site.matcher.templateSizePx);
  return plural(n, "landmark has a template", "landmarks have templates") + " of " + size + "x" +
         size +
         " px, which the runtime matches at that size only. Change and recapture takes each "
         "again at the new size from the shown frame (one undo step); one not in it is "
         "removed (undo brings it back). Or delete the landmarks first.";
}

Status SiteSetup::setMatcher(const SiteMatcher& matcher, LandmarkPolicy policy) {
  const int n = matcher.templateSizePx;
  if (n < site_limits::kMinTemplateSizePx || n > site_limits::kMaxTemplateSizePx)
    return Failure{
        "the template size N must be " + std::to_string(site_limits::kMinTemplateSizePx) + " to " +
        std::to_string(site_limits::kMaxTemplateSizePx) + " px, got " + std::to_string(n)};
  const CompensatorOptions& c = matcher.compensator;
  if (c.searchHalfWidthPx > site_limits::kMaxSearchHalfSizePx ||
      c.searchHalfHeightPx > site_limits::kMaxSearchHalfSizePx)
    return Failure{"the search window m, n must be 1 to " +
                   std::to_string(site_limits::kMaxSearchHalfSizePx) + " px, got " +
                   std::to_string(c.searchHalfWidthPx) + ", " +
                   std::to_string(c.searchHalfHeightPx)};
  if (std::string why = c.check(); !why.empty()) return Failure{"matcher: " + why};
  const Site& site = files_.site();
  if (n == site.matcher.templateSizePx || site.landmarks.empty()) {
    files_.document().execute(commands::setMatcher(matcher));
    return Done{};
  }
  if (policy == LandmarkPolicy::kRefuse)
    return Failure{"template size not changed: " + templateSizeChangeEffect()};
  const Result<LandmarkEditor::Recaptured> r = landmarks_.recaptureAll(site.camera, matcher);
  if (!r) return Failure{"template size not changed: " + r.why()};
  std::string report = "template size " + std::to_string(n) + " px; " +
                       plural(r->landmarks.size(), "landmark", "landmarks") + " recaptured";
  if (!r->missed.empty()) {
    report += "; not in the shown frame, so removed (undo brings them back):";
    for (const auto& [id, why] : r->missed) report += "\n  " + landmarkName(site, id) + ": " + why;
  }
  {
    SiteDocument::Group group(files_.document(), "Set the template size to " + std::to_string(n) +
                                                     " px, recapture the landmarks");
    files_.document().execute(commands::setMatcher(matcher));
    for (const Landmark& lm : r->landmarks)
      files_.document().execute(commands::replaceLandmark(lm));
    for (const auto& missed : r->missed)
      files_.document().execute(commands::removeLandmark(missed.first));
  }
  messages_.report(report);
  return Done{};
}

// --- the simulator

Status SiteSetup::setPanorama(const std::string& path) {
  if (path.empty()) return Failure{"choose a panorama image (JPEG, PNG or OpenEXR, 2:1)"};
  if (files_.bare()) return chooseSource(AuthoredWith::Kind::kPanorama, path);
  const std::string abs = absolute(path);
  try {
    readPanoramaHeader(abs);
  } catch (const std::exception& e) {
    return Failure{std::string("panorama ") + e.what()};
  }
  const std::string stored = pathForProject(abs, files_.basePath());
  if (stored == files_.project().source.simulator.panorama) return Done{};
  files_.executeOnProject([&](Project& p) { return project_commands::setPanorama(p, stored); });
  sync();
  return Done{};
}

Status SiteSetup::setSensorProfile(const std::string& profile) {
  const std::vector<std::string> names = sensorProfileNames();
  if (std::find(names.begin(), names.end(), profile) == names.end()) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    return Failure{"unknown sensor profile " + inQuotes(profile) + " (known: " + known + ")"};
  }
  if (profile == files_.project().source.simulator.sensorProfile) return Done{};
  files_.executeOnProject(
      [&](Project& p) { return project_commands::setSensorProfile(p, profile); });
  sync();
  return Done{};
}

Status SiteSetup::setSeed(uint64_t seed) {
  if (seed == files_.project().source.simulator.seed) return Done{};
  files_.executeOnProject([&](Project& p) { return project_commands::setSeed(p, seed); });
  sync();
  return Done{};
}

// --- a bare site's source

bool SiteSetup::needsSource() const { return files_.bare() && !files_.site().authoredWith; }

Status SiteSetup::chooseSource(AuthoredWith::Kind kind, const std::string& path) {
  if (!files_.bare())
    return Failure{
        "the project names the source: change it in the Source panel or the panorama here"};
  if (path.empty()) return Failure{"choose a panorama image or a recording folder"};
  const std::string abs = absolute(path);
  const Site& site = files_.site();
  const bool recording = kind == AuthoredWith::Kind::kRecording;
  try {
    if (recording) {
      const Recording rec = Recording::open(abs);
      if (std::string m = cameraMismatch(site.camera, inQuotes(site.name), rec.meta().camera,
                                         "recording " + abs);
          !m.empty())
        return Failure{m + ": a site runs on recordings of its own camera"};
    } else {
      readPanoramaHeader(abs);
    }
  } catch (const std::exception& e) {
    return Failure{std::string(recording ? "recording " : "panorama ") + e.what()};
  }
  const std::string stored = pathForProject(abs, files_.sitePath());
  SourceSettings source = files_.project().source;
  if (recording) {
    source.kind = SourceKind::kRecording;
    source.recordingPath = stored;
  } else {
    source.kind = SourceKind::kSimulator;
    source.simulator.panorama = stored;
  }
  {
    SiteDocument::Group group(files_.document(), "Run the site on " + fileName(abs));
    files_.executeOnProject([&](Project& p) {
      return project_commands::setSource(p, source, "Run the site on " + fileName(abs));
    });
    files_.document().execute(commands::setAuthoredWith(AuthoredWith{kind, stored}));
  }
  sync();
  return Done{};
}

// --- models

std::vector<SiteModelRow> SiteSetup::models() const {
  std::vector<SiteModelRow> rows;
  const std::vector<PlacedModelFile> files = files_.modelFiles();
  const Project& project = files_.project();
  const bool drawn = files == wireframes_.files();
  for (size_t i = 0; i < files.size(); ++i) {
    SiteModelRow row;
    row.inSiteFile = i >= project.models.size();
    row.path = row.inSiteFile ? files_.site().models[i - project.models.size()].path
                              : project.models[i].path;
    row.absolutePath = files[i].path;
    row.placement = files[i].placement;
    if (drawn) {
      if (const Wireframe* w = wireframes_.fileModel(i)) row.segments = w->segments.size();
      row.problem = wireframes_.fileProblem(i);
    }
    rows.push_back(row);
  }
  return rows;
}

Status SiteSetup::addModel(const std::string& path) {
  if (path.empty()) return Failure{"choose a .gltf or .glb model"};
  const std::string abs = absolute(path);
  if (std::string problem = modelFileProblem(abs); !problem.empty()) return Failure{problem};
  for (const PlacedModelFile& f : files_.modelFiles())
    if (absolute(f.path) == abs) return Failure{abs + " is drawn already"};
  if (!files_.bare()) {
    std::vector<ProjectModel> models = files_.project().models;
    models.push_back({pathForProject(abs, files_.projectPath()), {}});
    files_.executeOnProject([&](Project& p) {
      return project_commands::setModels(p, models, "Add model " + fileName(abs));
    });
    sync();
    return Done{};
  }
  // No project: the site file keeps the model, by a path inside its folder and its hash.
  const std::string rel = pathForProject(abs, files_.sitePath());
  if (fs::path(rel).is_absolute())
    return Failure{
        "a bare site keeps its models in the site file, which names only files inside "
        "its folder (" +
        fs::path(files_.sitePath()).parent_path().string() +
        "): copy the model there, or make a project for the spot (File > New "
        "viewing spot)"};
  std::string why;
  const std::optional<std::string> sha = sha256FileHex(abs, &why);
  if (!sha) return Failure{abs + ": " + why};
  std::vector<ModelRef> models = files_.site().models;
  models.push_back({rel, *sha});
  files_.document().execute(commands::setModels(models));
  sync();
  return Done{};
}

Status SiteSetup::removeModel(size_t index) {
  const size_t projectModels = files_.project().models.size();
  if (index < projectModels) {
    std::vector<ProjectModel> models = files_.project().models;
    const std::string name = fileName(models[index].path);
    models.erase(models.begin() + static_cast<std::ptrdiff_t>(index));
    files_.executeOnProject(
        [&](Project& p) { return project_commands::setModels(p, models, "Remove model " + name); });
  } else if (index - projectModels < files_.site().models.size()) {
    std::vector<ModelRef> models = files_.site().models;
    models.erase(models.begin() + static_cast<std::ptrdiff_t>(index - projectModels));
    files_.document().execute(commands::setModels(models));
  } else {
    return Failure{"no model " + std::to_string(index + 1)};
  }
  sync();
  return Done{};
}

Status SiteSetup::setModelPlacement(size_t index, const ModelPlacement& placement) {
  const Project& project = files_.project();
  if (index >= project.models.size())
    return Failure{index < project.models.size() + files_.site().models.size()
                       ? "a model of the site file is drawn as its file is (the site file stores "
                         "no placement): add the file to the project to place it"
                       : "no model " + std::to_string(index + 1)};
  if (std::string why = placement.check(); !why.empty()) return Failure{"placement: " + why};
  if (placement == project.models[index].placement) return Done{};
  files_.executeOnProject(
      [&](Project& p) { return project_commands::setModelPlacement(p, index, placement); });
  sync();
  return Done{};
}

// --- the viewpoint

Status SiteSetup::setViewpoint(const Vec3& viewpointW) {
  if (!finite(viewpointW)) return Failure{"the viewpoint must be finite numbers (metres)"};
  if (viewpointW == files_.site().viewpointW) return Done{};
  files_.document().execute(commands::setViewpoint(viewpointW));
  sync();
  return Done{};
}

std::optional<Vec3> SiteSetup::viewpointInModel(size_t index) const {
  const std::vector<PlacedModelFile> files = files_.modelFiles();
  if (index >= files.size()) return std::nullopt;
  return files[index].placement.toFile(files_.site().viewpointW);
}

Status SiteSetup::setViewpointInModel(size_t index, const Vec3& pFile) {
  const std::vector<PlacedModelFile> files = files_.modelFiles();
  if (index >= files.size()) return Failure{"no model " + std::to_string(index + 1)};
  if (!finite(pFile)) return Failure{"the viewpoint must be finite numbers"};
  return setViewpoint(files[index].placement.toWorld(pFile));
}

// --- keeping the parts in step

void SiteSetup::sync() {
  if (pendingCamera_) finishCameraChange();
  const Site& site = files_.site();
  const SourceSettings& wanted = files_.project().source;
  const CameraIntrinsics& camera = pendingCamera_ ? *pendingCamera_ : site.camera;
  if (!sameSettings(source_.settings(), wanted) || !sameCamera(source_.camera(), camera)) {
    verification_.stop();  // its sensor history would go back in time
    Site running = site;
    running.camera = camera;
    // The same moment through the new camera, panorama or sensor; another kind starts over.
    if (source_.settings().kind == wanted.kind)
      source_.restartAtFrame(wanted, running);
    else
      source_.restart(wanted, running);
  }
  bool geometryChanged = false;
  const std::vector<PlacedModelFile> models = files_.modelFiles();
  if (models != wireframes_.files()) {
    const std::vector<std::string> before = wireframes_.problems();
    wireframes_.setModels(models);
    for (const std::string& problem : wireframes_.problems())
      if (std::find(before.begin(), before.end(), problem) == before.end())
        messages_.report(problem);
    geometryChanged = true;
  }
  if (site.viewpointW != drawnViewpointW_) {
    drawnViewpointW_ = site.viewpointW;
    geometryChanged = true;
  }
  if (geometryChanged) onGeometryChanged();
}

void SiteSetup::reloadModel(const std::string& absolutePath) {
  sync();
  for (const PlacedModelFile& f : wireframes_.files()) {
    if (absolute(f.path) != absolute(absolutePath)) continue;
    wireframes_.reloadFile(f.path);
    for (const std::string& problem : wireframes_.problems()) messages_.report(problem);
    onGeometryChanged();
    return;
  }
}

void SiteSetup::onGeometryChanged() {
  if (const size_t gone = assistant_.forgetModelGeometry(); gone > 0)
    messages_.report("the models or the viewpoint changed: the assistant's " +
                     plural(gone, "observation", "observations") +
                     " of wireframe vertices no longer apply and were removed");
}

}  // namespace vantage
