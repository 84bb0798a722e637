#include "core/authoring/source_feed.h"

#include <algorithm>
#include <mutex>

#include "core/authoring/project_source.h"
#include "core/sensor/sensor_track.h"
#include "core/sim/simulator.h"

namespace vantage {

struct PanoramaCache {
  std::mutex mutex;
  std::string path;
  std::shared_ptr<const Panorama> panorama;
};

struct SourceFeed::TruthSlot {
  std::mutex mutex;
  std::optional<SimulatorTruth> truth;
};

struct SourceFeed::WarningSlot {
  std::mutex mutex;
  std::vector<std::string> warnings;
};

std::shared_ptr<PanoramaCache> makePanoramaCache() { return std::make_shared<PanoramaCache>(); }

SourceFeed::SourceFeed(const SourceSettings& settings, std::string basePath, const Site& site,
                       const SourceFeedOptions& options, std::shared_ptr<PanoramaCache> panoramas)
    : options_(options),
      settings_(settings),
      basePath_(std::move(basePath)),
      panoramas_(panoramas ? std::move(panoramas) : makePanoramaCache()),
      truth_(std::make_shared<TruthSlot>()),
      warnings_(std::make_shared<WarningSlot>()) {
  start(site);
}

SourceFeed::~SourceFeed() { runner_.reset(); }

void SourceFeed::start(const Site& site) {
  camera_ = site.camera;
  SourceRunnerOptions ro;
  ro.startPaused = options_.startPaused;
  ro.paced = options_.paced && settings_.kind != SourceKind::kLive;
  ro.loop = settings_.kind == SourceKind::kRecording;
  std::shared_ptr<const HeadPoseProvider> headPose;
  if (settings_.kind == SourceKind::kSimulator && settings_.simulator.manualHead) {
    if (!manualHead_) {
      manualHead_ = std::make_shared<ManualHeadPose>(
          HeadPose{0.0, 0.0, settings_.simulator.initialAzimuthDeg});
    }
    headPose = manualHead_;
  }
  {
    std::lock_guard<std::mutex> lock(truth_->mutex);
    truth_->truth.reset();
  }
  runner_ = std::make_unique<SourceRunner>(
      [settings = settings_, basePath = basePath_, site, headPose, cache = panoramas_,
       truth = truth_, warnings = warnings_, allowed = options_.allowedCameraPipeline,
       colour = options_.colour]() mutable -> std::unique_ptr<Source> {
        if (settings.kind != SourceKind::kSimulator) {
          // Only the operator's opt-in opens a pipeline; the project's own flag is never set.
          settings.live.allowPipeline = !allowed.empty() && settings.live.camera == allowed;
          std::vector<std::string> found;
          std::unique_ptr<Source> source = openProjectSource(settings, basePath, site, {}, &found);
          std::lock_guard<std::mutex> lock(warnings->mutex);
          warnings->warnings.insert(warnings->warnings.end(), found.begin(), found.end());
          return source;
        }
        SimulatorOptions o = simulatorOptionsFor(settings.simulator, basePath, site);
        o.headPose = headPose;
        o.renderColour = colour;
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

void SourceFeed::restart(const SourceSettings& settings, const Site& site) {
  runner_.reset();
  settings_ = settings;
  frame_ = RunnerFrame{};
  seekingTo_.reset();
  history_.clear();
  historyView_.clear();
  start(site);
}

void SourceFeed::switchHead(bool manual, const Site& site, const Mat3& startR_VW) {
  if (settings_.kind != SourceKind::kSimulator || manual == settings_.simulator.manualHead) return;
  SourceSettings s = settings_;
  s.simulator.manualHead = manual;
  if (manual) {
    // Take over where the head is now, so the view does not jump.
    const EulerZXY e = toEuler(startR_VW);
    manualHead_ = std::make_shared<ManualHeadPose>(HeadPose{e.rollDeg, e.pitchDeg, e.azimuthDeg});
  }
  restartAtFrame(s, site);
}

void SourceFeed::restartAtFrame(const SourceSettings& settings, const Site& site) {
  // The frame shown, or the one the last restart went to when none is shown since (two
  // changes in a row).
  const std::optional<int64_t> frame =
      hasFrame() ? std::optional<int64_t>(std::max<int64_t>(0, frameIndex())) : seekingTo_;
  const bool wasPaused = paused();
  restart(settings, site);
  if (frame) {
    runner_->seek(*frame);  // paused, the frame sought is shown
    seekingTo_ = frame;
  }
  if (wasPaused) runner_->pause();
}

std::optional<FeedStep> SourceFeed::accept(RunnerFrame f) {
  FeedStep step;
  for (const SensorSample& s : f.sensor) {
    if (!history_.empty() && s.tNs <= history_.back().tNs) {
      history_.clear();  // a seek back
      step.wentBack = true;
    }
    history_.push_back(s);
  }
  samplesReceived_ += static_cast<int64_t>(f.sensor.size());
  const int64_t keepNs = static_cast<int64_t>(options_.sensorHistorySec * 1e9);
  const int64_t newest = std::max(f.step.frameTNs, history_.empty() ? 0 : history_.back().tNs);
  while (!history_.empty() && history_.front().tNs < newest - keepNs) history_.pop_front();
  historyView_.assign(history_.begin(), history_.end());
  step.newSamples = std::move(f.sensor);
  f.sensor.clear();
  frame_ = std::move(f);
  seekingTo_.reset();
  return step;
}

std::optional<FeedStep> SourceFeed::takeNewest() {
  RunnerFrame f;
  if (!runner_->takeNewest(f)) return std::nullopt;
  return accept(std::move(f));
}

std::optional<FeedStep> SourceFeed::waitNewest() {
  RunnerFrame f;
  if (!runner_->waitNewest(f, frame_.serial)) return std::nullopt;
  return accept(std::move(f));
}

void SourceFeed::togglePlay() { paused() ? play() : pause(); }
void SourceFeed::play() { runner_->play(); }
void SourceFeed::pause() { runner_->pause(); }
bool SourceFeed::paused() const { return runner_->paused(); }

void SourceFeed::stepOne() {
  runner_->pause();
  runner_->step();
}

void SourceFeed::seek(int64_t frame) { runner_->seek(frame); }
void SourceFeed::setSpeed(double speed) { runner_->setSpeed(speed); }
double SourceFeed::speed() const { return runner_->speed(); }
int64_t SourceFeed::frameCount() const { return runner_->frameCount(); }
bool SourceFeed::ready() const { return runner_->ready(); }
std::string SourceFeed::error() const { return runner_->error(); }
std::optional<LiveSourceStatus> SourceFeed::liveStatus() const { return runner_->liveStatus(); }

std::vector<std::string> SourceFeed::takeWarnings() {
  std::lock_guard<std::mutex> lock(warnings_->mutex);
  std::vector<std::string> out;
  out.swap(warnings_->warnings);
  return out;
}

std::optional<Mat3> SourceFeed::frameTruthR_VW() const {
  if (!frame_.step.truth) return std::nullopt;
  return toMatrix(frame_.step.truth->R_VW);
}

std::optional<Mat3> SourceFeed::sensorAtFrame() const {
  if (!hasFrame()) return std::nullopt;
  const std::optional<Quat> q = sensorAt(historyView_, frame_.step.frameTNs);
  if (!q) return std::nullopt;
  return toMatrix(*q);
}

bool SourceFeed::manualHead() const {
  return settings_.kind == SourceKind::kSimulator && settings_.simulator.manualHead;
}

void SourceFeed::turnHead(double dAzimuthDeg, double dPitchDeg, double dRollDeg) {
  if (manualHead_ && manualHead()) manualHead_->turn(dAzimuthDeg, dPitchDeg, dRollDeg);
}

void SourceFeed::dragHead(const Vec2& deltaPx) {
  // The scene follows the mouse: dragging right turns the head left (azimuth up).
  const double degPerPx = camera_.hfovDeg() / static_cast<double>(camera_.width);
  turnHead(-deltaPx.x() * degPerPx, deltaPx.y() * degPerPx);
}

std::optional<SimulatorTruth> SourceFeed::simulatorTruth() const {
  std::lock_guard<std::mutex> lock(truth_->mutex);
  return truth_->truth;
}

}  // namespace vantage
