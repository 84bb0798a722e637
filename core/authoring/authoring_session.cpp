#include "core/authoring/authoring_session.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>

#include "core/authoring/project_source.h"
#include "core/math/direction.h"
#include "core/sim/simulator.h"
#include "core/site/site_file.h"
#include "core/util/clock.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {

// A project file says so in its "format"; anything else is read as a site file (whose
// loader then names what is wrong with it).
bool looksLikeProject(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text(1 << 20, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  return doc.is_object() && doc.contains("format") && doc["format"] == "vantage-project";
}

std::string relativeTo(const std::string& path, const std::string& baseFile) {
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(path), fs::absolute(baseFile).parent_path(), ec);
  return ec || rel.empty() ? fs::absolute(path).string() : rel.generic_string();
}

}  // namespace

// Panoramas stay loaded across source restarts (switching the head mode, seeking).
struct AuthoringSession::PanoramaCache {
  std::mutex mutex;
  std::string path;
  std::shared_ptr<const Panorama> panorama;
};

struct AuthoringSession::TruthSlot {
  std::mutex mutex;
  std::optional<SimulatorTruth> truth;
};

AuthoringSession::AuthoringSession(const AuthoringSessionOptions& options)
    : options_(options),
      recent_(options.recentFilesPath),
      panoramas_(std::make_shared<PanoramaCache>()),
      truth_(std::make_shared<TruthSlot>()) {}

AuthoringSession::~AuthoringSession() { stopSource(); }

// ---------------------------------------------------------------- files

void AuthoringSession::open(const std::string& path) {
  Project project;
  std::string projectPath, sitePath;
  if (looksLikeProject(path)) {
    project = loadProject(path);
    projectPath = fs::absolute(path).lexically_normal().string();
    sitePath = resolveProjectPath(projectPath, project.sitePath);
  } else {
    sitePath = fs::absolute(path).lexically_normal().string();
    project.name = fs::path(sitePath).stem().string();
    project.sitePath = fs::path(sitePath).filename().string();
  }
  Site site = loadSite(sitePath);

  stopSource();
  verification_.reset();
  selectedLandmark_.reset();
  suggestions_.clear();
  landmarkMode_ = false;
  project_ = std::move(project);
  projectPath_ = projectPath;
  sitePath_ = sitePath;
  projectChanged_ = false;
  document_ = std::make_unique<SiteDocument>(std::move(site));
  const Site& s = document_->site();
  thetaVW0Deg_ = s.calibrationInfo.calibrated ? s.calibration.thetaVW0Deg
                 : project_.source.kind == SourceKind::kSimulator
                     ? project_.source.simulator.initialAzimuthDeg
                     : 0.0;
  realigning_ = false;
  lastCapture_.reset();
  observations_.clear();
  lastFit_.reset();
  pickedVertex_.reset();
  frame_ = RunnerFrame{};
  history_.clear();
  historyView_.clear();
  samplesReceived_ = 0;
  lastAutosaveS_ = -1.0;
  autosavedRevision_ = document_->revision();
  recoveryWritten_ = false;
  manualHead_.reset();

  std::string problem;
  recovery_ = findRecovery(sitePath_, &problem);
  if (!problem.empty()) report("recovery file: " + problem);
  loadWireframes();
  recent_.add(projectPath_.empty() ? sitePath_ : projectPath_);
  startSource();
}

void AuthoringSession::loadWireframes() {
  wireframes_.clear();
  modelProblems_.clear();
  vertices_.clear();
  std::vector<std::string> paths;
  if (!projectPath_.empty()) {
    for (const std::string& m : project_.modelPaths)
      paths.push_back(resolveProjectPath(projectPath_, m));
  }
  for (const ModelRef& m : site().models)
    paths.push_back((fs::path(sitePath_).parent_path() / m.path).string());
  for (const std::string& p : paths) {
    try {
      wireframes_.push_back(loadWireframe(p));
    } catch (const std::exception& e) {
      modelProblems_.push_back(e.what());
      report(e.what());
    }
  }
  // The segments' end points, deduplicated to a millimetre: the assistant's known points.
  for (const Wireframe& w : wireframes_) {
    for (const WireframeSegment& seg : w.segments) {
      for (const Vec3& p : {seg.aW, seg.bW}) {
        const bool known = std::any_of(vertices_.begin(), vertices_.end(),
                                       [&](const auto& v) { return (v.pointW - p).norm() < 1e-3; });
        if (!known) vertices_.push_back({p, static_cast<int>(vertices_.size())});
      }
    }
  }
}

void AuthoringSession::save() {
  if (!isOpen()) return;
  saveSite(site(), sitePath_);
  if (!projectPath_.empty() && projectChanged_) saveProject(project_, projectPath_);
  document_->markSaved();
  projectChanged_ = false;
  discardRecovery(sitePath_);
  recoveryWritten_ = false;
  autosavedRevision_ = document_->revision();
}

void AuthoringSession::saveSiteAs(const std::string& sitePath) {
  if (!isOpen()) return;
  const std::string absolute = fs::absolute(sitePath).lexically_normal().string();
  saveSite(site(), absolute);
  const std::string old = sitePath_;
  sitePath_ = absolute;
  if (!projectPath_.empty()) {
    project_.sitePath = relativeTo(absolute, projectPath_);
    saveProject(project_, projectPath_);
  } else {
    recent_.add(absolute);
  }
  document_->markSaved();
  projectChanged_ = false;
  if (recoveryWritten_) discardRecovery(old);
  recoveryWritten_ = false;
}

bool AuthoringSession::dirty() const { return isOpen() && (document_->dirty() || projectChanged_); }

std::string AuthoringSession::title() const {
  if (!isOpen()) return "Vantage";
  const std::string name =
      project_.name.empty() ? fs::path(sitePath_).stem().string() : project_.name;
  return name + " - " + fs::path(sitePath_).filename().string() + (dirty() ? " *" : "") +
         " - Vantage";
}

void AuthoringSession::undo() {
  if (isOpen()) document_->undo();
}

void AuthoringSession::redo() {
  if (isOpen()) document_->redo();
}

// ---------------------------------------------------------------- unsaved work

void AuthoringSession::requestOpen(const std::string& path) {
  if (dirty()) {
    pending_ = GuardedAction::kOpen;
    pendingPath_ = path;
    return;
  }
  performOpen(path);
}

void AuthoringSession::requestQuit() {
  if (dirty()) {
    pending_ = GuardedAction::kQuit;
    return;
  }
  quitApproved_ = true;
}

void AuthoringSession::answer(UnsavedAnswer answer) {
  const GuardedAction action = pending_;
  pending_ = GuardedAction::kNone;
  if (action == GuardedAction::kNone || answer == UnsavedAnswer::kCancel) return;
  if (answer == UnsavedAnswer::kSave) {
    try {
      save();
    } catch (const std::exception& e) {
      report(std::string("not saved: ") + e.what());
      return;  // nothing is discarded when the save failed
    }
  } else {
    discardRecovery(sitePath_);
    recoveryWritten_ = false;
  }
  if (action == GuardedAction::kQuit) quitApproved_ = true;
  if (action == GuardedAction::kOpen) performOpen(pendingPath_);
}

void AuthoringSession::performOpen(const std::string& path) {
  try {
    open(path);
  } catch (const std::exception& e) {
    report(e.what());
  }
}

void AuthoringSession::restoreRecovery() {
  if (!recovery_ || !isOpen()) return;
  document_->execute(
      commands::replaceSite(recovery_->site, "Restore unsaved work of " + recovery_->savedUtc));
  recovery_.reset();
  if (site().calibrationInfo.calibrated) thetaVW0Deg_ = site().calibration.thetaVW0Deg;
}

void AuthoringSession::dismissRecovery() {
  if (!recovery_) return;
  discardRecovery(recovery_->documentPath);
  recovery_.reset();
}

std::vector<std::string> AuthoringSession::takeMessages() {
  std::vector<std::string> out;
  out.swap(messages_);
  return out;
}

void AuthoringSession::autosave(double nowSec) {
  if (!isOpen()) return;
  if (lastAutosaveS_ < 0) lastAutosaveS_ = nowSec;
  if (nowSec - lastAutosaveS_ < options_.autosaveIntervalSec) return;
  lastAutosaveS_ = nowSec;
  if (!document_->dirty()) {
    // Undone back to the saved state: the recovery file would only offer the saved site.
    if (recoveryWritten_) discardRecovery(sitePath_);
    recoveryWritten_ = false;
    return;
  }
  if (document_->revision() == autosavedRevision_ && recoveryWritten_) return;
  try {
    writeRecovery(sitePath_, site());
    recoveryWritten_ = true;
    autosavedRevision_ = document_->revision();
  } catch (const std::exception& e) {
    report(std::string("autosave failed: ") + e.what());
  }
}

// ---------------------------------------------------------------- source

void AuthoringSession::startSource() {
  SourceRunnerOptions ro;
  ro.startPaused = options_.startPaused;
  ro.paced = options_.pacedSource && project_.source.kind != SourceKind::kLive;
  ro.loop = project_.source.kind == SourceKind::kRecording;
  const SourceSettings settings = project_.source;
  const std::string projectPath = projectPath_.empty() ? sitePath_ : projectPath_;
  const Site site = this->site();
  std::shared_ptr<const HeadPoseProvider> headPose;
  if (settings.kind == SourceKind::kSimulator && settings.simulator.manualHead) {
    if (!manualHead_) {
      manualHead_ = std::make_shared<ManualHeadPose>(
          HeadPose{0.0, 0.0, settings.simulator.initialAzimuthDeg});
    }
    headPose = manualHead_;
  }
  {
    std::lock_guard<std::mutex> lock(truth_->mutex);
    truth_->truth.reset();
  }
  runner_ = std::make_unique<SourceRunner>(
      [settings, projectPath, site, headPose, cache = panoramas_,
       truth = truth_]() -> std::unique_ptr<Source> {
        if (settings.kind != SourceKind::kSimulator)
          return openProjectSource(settings, projectPath, site);
        SimulatorOptions o = simulatorOptionsFor(settings.simulator, projectPath, site);
        o.headPose = headPose;
        {
          std::lock_guard<std::mutex> lock(cache->mutex);
          if (cache->path != o.panoramaPath || !cache->panorama) {
            cache->panorama = std::make_shared<const Panorama>(Panorama::load(o.panoramaPath));
            cache->path = o.panoramaPath;
          }
          o.panorama = cache->panorama;
        }
        auto sim = std::make_unique<Simulator>(o);
        std::lock_guard<std::mutex> lock(truth->mutex);
        truth->truth = SimulatorTruth{sim->R_VS(), sim->thetaTWDeg(), sim->thetaSVDeg()};
        return sim;
      },
      ro);
}

void AuthoringSession::stopSource() { runner_.reset(); }

std::string AuthoringSession::sourceError() const { return runner_ ? runner_->error() : ""; }

void AuthoringSession::acceptFrame(RunnerFrame f) {
  bool wentBack = false;
  for (const SensorSample& s : f.sensor) {
    if (!history_.empty() && s.tNs <= history_.back().tNs) {
      history_.clear();  // a seek back
      wentBack = true;
    }
    history_.push_back(s);
  }
  // The compensator takes samples in time order only: after a seek back (or a recording's
  // loop) it starts again with the same site.
  if (wentBack && verification_) verification_ = std::make_unique<LiveVerification>(site());
  samplesReceived_ += static_cast<int64_t>(f.sensor.size());
  if (verification_) {
    verification_->addSensor(f.sensor);
    verification_->addFrame(
        f.step.frameTNs, f.step.image,
        f.step.truth ? std::optional<Mat3>(toMatrix(f.step.truth->R_VW)) : std::nullopt);
  }
  const int64_t keepNs = static_cast<int64_t>(options_.sensorHistorySec * 1e9);
  const int64_t newest = std::max(f.step.frameTNs, history_.empty() ? 0 : history_.back().tNs);
  while (!history_.empty() && history_.front().tNs < newest - keepNs) history_.pop_front();
  historyView_.assign(history_.begin(), history_.end());
  f.sensor.clear();
  frame_ = std::move(f);
}

void AuthoringSession::update(double nowSec) {
  RunnerFrame f;
  if (runner_ && runner_->takeNewest(f)) acceptFrame(std::move(f));
  if (verification_) verification_->poll();
  autosave(nowSec);
}

bool AuthoringSession::waitForFrame(double nowSec) {
  if (!runner_) return false;
  const uint64_t after = frame_.serial;
  RunnerFrame f;
  if (!runner_->waitNewest(f, after)) return false;
  acceptFrame(std::move(f));
  if (verification_) verification_->poll();
  autosave(nowSec);
  return true;
}

std::optional<Mat3> AuthoringSession::frameTruthR_VW() const {
  if (!frame_.step.truth) return std::nullopt;
  return toMatrix(frame_.step.truth->R_VW);
}

std::optional<Mat3> AuthoringSession::sensorAtFrame() const {
  if (!hasFrame()) return std::nullopt;
  const std::optional<Quat> q = sensorAt(historyView_, frame_.step.frameTNs);
  if (!q) return std::nullopt;
  return toMatrix(*q);
}

void AuthoringSession::setSource(const SourceSettings& settings) {
  if (!isOpen()) return;
  stopSource();
  verification_.reset();  // its sensor history would go back in time
  project_.source = settings;
  projectChanged_ = !projectPath_.empty();
  frame_ = RunnerFrame{};
  history_.clear();
  historyView_.clear();
  startSource();
}

void AuthoringSession::setManualHead(bool manual) {
  if (!isOpen() || project_.source.kind != SourceKind::kSimulator) return;
  if (manual == project_.source.simulator.manualHead) return;
  SourceSettings s = project_.source;
  s.simulator.manualHead = manual;
  if (manual) {
    // Take over where the head is now, so the view does not jump.
    const EulerZXY e = toEuler(frameTruthR_VW().value_or(Ry(thetaVW0Deg_)));
    manualHead_ = std::make_shared<ManualHeadPose>(HeadPose{e.rollDeg, e.pitchDeg, e.azimuthDeg});
  }
  const int64_t frame = std::max<int64_t>(0, frameIndex());
  const bool wasPaused = runner_ && runner_->paused();
  setSource(s);
  if (runner_) {
    if (frame > 0) runner_->seek(frame);
    if (wasPaused) runner_->pause();
  }
}

void AuthoringSession::turnHead(double dAzimuthDeg, double dPitchDeg) {
  if (manualHead_ && manualHead()) manualHead_->turn(dAzimuthDeg, dPitchDeg);
}

std::optional<AuthoringSession::SimulatorTruth> AuthoringSession::simulatorTruth() const {
  std::lock_guard<std::mutex> lock(truth_->mutex);
  return truth_->truth;
}

// ---------------------------------------------------------------- workflow

WorkflowStage AuthoringSession::stage() const {
  if (!isOpen() || !site().calibrationInfo.calibrated || realigning_)
    return WorkflowStage::kAligning;
  return WorkflowStage::kTuning;
}

void AuthoringSession::setThetaVW0Deg(double deg) { thetaVW0Deg_ = wrapDeg(deg); }

void AuthoringSession::centreCueAt(const Vec2& pixel) {
  if (!isOpen()) return;
  const PinholeCamera camera(site().camera);
  const Vec3 dW = Ry(thetaVW0Deg_).transpose() * camera.backProject(pixel);
  // A camera at Ry(a) looks along (-sin a, 0, -cos a).
  setThetaVW0Deg(directionAzimuthDeg(dW));
}

CaptureResult AuthoringSession::capture() {
  CaptureResult r;
  if (!isOpen() || !hasFrame()) {
    r.why = "no frame yet";
    lastCapture_ = r;
    return r;
  }
  const int64_t t1 = frame_.step.frameTNs;
  const int64_t t0 = t1 - static_cast<int64_t>(options_.captureWindowSec * 1e9);
  r.average = averageSensor(historyView_, t0, t1);
  if (r.average.count == 0) {
    r.why = "no sensor samples in the last " +
            std::to_string(static_cast<int>(options_.captureWindowSec * 1000)) + " ms";
    lastCapture_ = r;
    return r;
  }
  const double thetaSV = site().calibrationInfo.calibrated ? site().calibration.thetaSVDeg : 0.0;
  r.calibration = SensorCalibration::fromAlignment(thetaVW0Deg_, r.average.R_ST, thetaSV);
  CalibrationInfo info;
  info.calibrated = true;
  info.createdUtc = utcNow();
  char method[160];
  std::snprintf(method, sizeof method,
                "visual cue (paper 5.2) in the authoring tool, frame %lld, %d samples, spread "
                "%.3f deg",
                static_cast<long long>(frame_.step.frameIndex), r.average.count,
                r.average.spreadDeg);
  info.method = method;
  document_->execute(commands::setCalibration(r.calibration, info));
  realigning_ = false;
  r.ok = true;
  lastCapture_ = r;
  return r;
}

void AuthoringSession::realign() {
  realigning_ = true;
  if (isOpen() && site().calibrationInfo.calibrated) thetaVW0Deg_ = site().calibration.thetaVW0Deg;
}

void AuthoringSession::nudgeThetaSV(double deltaDeg) {
  if (!isOpen()) return;
  setThetaSV(site().calibration.thetaSVDeg + deltaDeg);
}

void AuthoringSession::setThetaSV(double deg) {
  if (!isOpen() || !site().calibrationInfo.calibrated) return;
  document_->execute(commands::setThetaSV(deg));
}

std::optional<Mat3> AuthoringSession::calibratedR_VW() const {
  if (!isOpen() || !site().calibrationInfo.calibrated) return std::nullopt;
  const std::optional<Mat3> R_ST = sensorAtFrame();
  if (!R_ST) return std::nullopt;
  return site().calibration.viewFromSensor(*R_ST);
}

Mat3 AuthoringSession::overlayR_VW() const {
  if (stage() == WorkflowStage::kAligning) return Ry(thetaVW0Deg_);
  return calibratedR_VW().value_or(Ry(thetaVW0Deg_));
}

std::vector<Polyline2> AuthoringSession::overlayPolylines() const {
  std::vector<Polyline2> out;
  if (!isOpen()) return out;
  const PinholeCamera camera(site().camera);
  const Mat3 R_VW = overlayR_VW();
  for (const Wireframe& w : wireframes_) {
    std::vector<Polyline2> p = projectWireframe(w, camera, R_VW, site().viewpointW);
    out.insert(out.end(), std::make_move_iterator(p.begin()), std::make_move_iterator(p.end()));
  }
  return out;
}

// ---------------------------------------------------------------- assistant

bool AuthoringSession::pickVertex(const Vec2& pixel, double radiusPx) {
  if (!isOpen()) return false;
  const PinholeCamera camera(site().camera);
  const Mat3 R_VW = overlayR_VW();
  double best = radiusPx;
  std::optional<int> found;
  for (const WireframeVertex& v : vertices_) {
    const Projection p = camera.project(R_VW * (v.pointW - site().viewpointW));
    if (p.status == ProjectionStatus::kBehindCamera) continue;
    const double d = (p.pixel - pixel).norm();
    if (d < best) {
      best = d;
      found = v.pointId;
    }
  }
  pickedVertex_ = found;
  return found.has_value();
}

bool AuthoringSession::addObservation(const Vec2& pixel) {
  const std::optional<Mat3> R_ST = sensorAtFrame();
  if (!R_ST) return false;
  CalibrationObservation o;
  o.R_ST = *R_ST;
  o.pixel = pixel;
  if (pickedVertex_) {
    const WireframeVertex& v = vertices_[static_cast<size_t>(*pickedVertex_)];
    o.pointId = v.pointId;
    o.directionW = (v.pointW - site().viewpointW).normalized();
    pickedVertex_.reset();
  } else {
    o.pointId = landmarkPointId_;
  }
  observations_.push_back(o);
  return true;
}

void AuthoringSession::removeLastObservation() {
  if (!observations_.empty()) observations_.pop_back();
}

void AuthoringSession::clearObservations() {
  observations_.clear();
  lastFit_.reset();
}

const CalibrationFit& AuthoringSession::fit(CalibrationRefinement refinement) {
  lastFit_ = fitCalibration(site().camera, site().calibration, observations_, refinement);
  return *lastFit_;
}

void AuthoringSession::applyFit() {
  if (!lastFit_ || !lastFit_->ok || !isOpen()) return;
  CalibrationInfo info = site().calibrationInfo;
  info.calibrated = true;
  info.createdUtc = utcNow();
  char method[200];
  std::snprintf(method, sizeof method,
                "calibration assistant: %d observations of %d points, rms %.2f -> %.2f px",
                lastFit_->observations, lastFit_->points, lastFit_->rmsBeforePx,
                lastFit_->rmsAfterPx);
  info.method = method;
  document_->execute(commands::setCalibration(lastFit_->calibration, info));
}

}  // namespace vantage
