#include "core/field/field_session.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/field/pose_line.h"
#include "core/io/stream_clock.h"

namespace vantage {
namespace {

using Clock = std::chrono::steady_clock;

std::string secondsText(int64_t ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", static_cast<double>(ns) * 1e-9);
  return text;
}

// Messages about one kind of refused input go out at most this often (with a count).
constexpr int64_t kMessageIntervalNs = 1'000'000'000;

}  // namespace

FieldSession::FieldSession(const FieldSessionOptions& options, MessageSink messages)
    : options_(options), messages_(std::move(messages)) {
  runtime_ = FieldRuntime::open(options_.sitePath, options_.runtime);
  sensor_ = openSensorInput(options_.sensor, options_.sensorInput);
  for (const std::string& spec : options_.poseOutputs)
    outputs_.push_back(std::make_unique<PoseOutput>(spec));
  camera_ = std::make_unique<CameraFeed>(
      options_.camera, [this](int64_t tNs, const cv::Mat& grey) { onFrame(tNs, grey); });
  if (!options_.recordDir.empty()) {
    RecordingMeta meta;
    meta.camera = runtime_->site().camera;
    meta.fps = camera_->status().fps;
    meta.sensorRateHz = 0.0;  // measured from the first samples
    meta.source = "vantage-run";
    meta.storage = options_.recordStorage;
    meta.provenance.get() = {{"tool", "vantage-run"},
                             {"site", options_.sitePath},
                             {"camera", camera_->status().name},
                             {"sensor", sensor_->name()},
                             {"sensor_layout", options_.sensorInput.layout.name()},
                             {"clock", "CLOCK_REALTIME in nanoseconds (docs/sensor-stream.md)"}};
    recorder_ = std::make_unique<BackgroundRecordingWriter>(options_.recordDir, meta);
  }
  camera_->start();
  rateWindowStartNs_ = sensorStreamClockNs();
}

FieldSession::~FieldSession() {
  try {
    finish();
  } catch (...) {
  }
}

std::string FieldSession::sensorName() const { return sensor_ ? sensor_->name() : options_.sensor; }

void FieldSession::report(std::string message) {
  std::lock_guard<std::mutex> lock(messageMutex_);
  pending_.push_back(std::move(message));
}

void FieldSession::drainMessages() {
  std::vector<std::string> messages;
  {
    std::lock_guard<std::mutex> lock(messageMutex_);
    messages.swap(pending_);
  }
  if (camera_)
    for (std::string& e : camera_->takeEvents()) messages.push_back("camera: " + e);
  if (messages_)
    for (const std::string& m : messages) messages_(m);
}

// On the camera's thread.
void FieldSession::onFrame(int64_t tNs, const cv::Mat& grey) {
  std::string why;
  if (runtime_->addFrame(tNs, grey, &why) == FieldInput::kTaken) {
    if (recorder_) recorder_->addFrame(tNs, grey);
    return;
  }
  const int64_t refused = ++frameRefusals_;
  if (lastFrameMessageNs_ && tNs - *lastFrameMessageNs_ < kMessageIntervalNs) return;
  lastFrameMessageNs_ = tNs;
  report("camera: frame refused: " + why + " (" + std::to_string(refused) +
         " refused so far); poses go on from the sensor alone");
}

uint32_t FieldSession::cameraFaults() const {
  if (!camera_) return 0;
  switch (camera_->state()) {
    case CameraState::kLost:
      return kFaultCameraLost;
    case CameraState::kEnded:
      return kFaultCameraEnded;
    default:
      return 0;
  }
}

void FieldSession::emitPose(int64_t nowNs) {
  const std::optional<FieldPose> pose = runtime_->poseAt(nowNs);
  if (!pose) return;
  PoseLine line;
  line.tNs = nowNs;
  line.R_VW = pose->R_VW;
  line.sensorTNs = pose->sensorTNs;
  line.landmarksUsed = pose->landmarksUsed;
  line.sinceUpdateSec = pose->sinceUpdateSec;
  line.correctionDeg = pose->correctionDeg;
  line.faults = pose->faults | cameraFaults();
  const std::string text = formatPoseLine(line);
  for (const auto& out : outputs_) out->send(text);
  ++poses_;
}

FieldSessionStatus FieldSession::status() const {
  FieldSessionStatus s;
  const int64_t now = sensorStreamClockNs();
  s.runtime = runtime_->status(now);
  if (camera_) s.camera = camera_->status();
  s.faults = s.runtime.faults | cameraFaults();
  if (sensor_) s.sensor = sensor_->counts();
  s.sensorName = sensorName();
  s.sensorRateHz = sensorRateHz_;
  s.cameraFps = cameraFps_;
  s.poses = poses_;
  if (recorder_) s.recording = recorder_->counts();
  return s;
}

void FieldSession::checkTransitions(const FieldSessionStatus& s) {
  const int64_t now = sensorStreamClockNs();
  const uint32_t on = s.faults & ~previousFaults_, off = previousFaults_ & ~s.faults;
  previousFaults_ = s.faults;
  if ((on & kFaultSensorSilent) && s.runtime.newestSampleTNs) {
    sensorSilentSinceNs_ = *s.runtime.newestSampleTNs;
    report("sensor silent: no sample from " + s.sensorName + " for " +
           secondsText(now - *s.runtime.newestSampleTNs) +
           "; poses go on, held at the last orientation and flagged sensor_silent");
  }
  if ((off & kFaultSensorSilent) && sensorSilentSinceNs_) {
    report("sensor back after " + secondsText(now - *sensorSilentSinceNs_) + " without samples");
    sensorSilentSinceNs_.reset();
  }
  if (s.runtime.newestFrameTNs) sawFrame_ = true;
  if ((on & kFaultCameraSilent) && sawFrame_ && s.runtime.newestFrameTNs) {
    cameraSilentSinceNs_ = *s.runtime.newestFrameTNs;
    report("camera silent: no frame from " + s.camera.name + " for " +
           secondsText(now - *s.runtime.newestFrameTNs) +
           "; poses go on from the sensor alone, flagged camera_silent");
  }
  if ((off & kFaultCameraSilent) && cameraSilentSinceNs_) {
    report("camera: frames again after " + secondsText(now - *cameraSilentSinceNs_));
    cameraSilentSinceNs_.reset();
  }
  // The rates, over about a second.
  const int64_t span = now - rateWindowStartNs_;
  if (span >= 1'000'000'000) {
    sensorRateHz_ = static_cast<double>(rateSamples_) * 1e9 / static_cast<double>(span);
    cameraFps_ =
        static_cast<double>(s.runtime.frames - rateFrames_) * 1e9 / static_cast<double>(span);
    rateSamples_ = 0;
    rateFrames_ = s.runtime.frames;
    rateWindowStartNs_ = now;
  }
}

void FieldSession::run(const std::atomic<bool>& stop,
                       const std::function<void(const FieldSessionStatus&)>& onStatus) {
  const Clock::time_point start = Clock::now();
  Clock::time_point lastPose = start, lastStatus = start - std::chrono::seconds(1);
  Clock::time_point nextReopen = start;
  const auto heartbeat = std::chrono::milliseconds(options_.heartbeatMs);
  report("waiting for the sensor on " + sensorName() +
         (camera_->status().state == CameraState::kWaiting
              ? " (the video file starts with its first sample)"
              : ""));
  while (!stop) {
    if (options_.durationSec > 0 &&
        Clock::now() - start >= std::chrono::duration<double>(options_.durationSec))
      break;
    if (!sensor_) {  // a serial port that failed: open it again once a second
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (Clock::now() >= nextReopen) {
        nextReopen = Clock::now() + std::chrono::seconds(1);
        try {
          sensor_ = openSensorInput(options_.sensor, options_.sensorInput);
          report("sensor " + sensor_->name() + " is open again");
          sensorRefusalsReported_ = 0;
        } catch (const std::exception&) {
        }
      }
    } else {
      sensor_->wait(20);
      const Clock::time_point in = Clock::now();
      const std::vector<SensorSample> samples = sensor_->poll();
      const SensorInputCounts counts = sensor_->counts();
      if (counts.dropped() > sensorRefusalsReported_) {
        runtime_->noteRefusedSample(counts.lastProblem);
        sensorRefusalsReported_ = counts.dropped();
        const int64_t now = sensorStreamClockNs();
        if (!lastRefusalMessageNs_ || now - *lastRefusalMessageNs_ >= kMessageIntervalNs) {
          lastRefusalMessageNs_ = now;
          report("sensor: line refused: " + counts.lastProblem + " (so far " +
                 std::to_string(counts.malformed) + " malformed, " +
                 std::to_string(counts.outOfOrder) + " out of order, " +
                 std::to_string(counts.ahead) + " ahead of the clock)");
        }
      }
      for (const SensorSample& s : samples) {
        std::string why;
        if (runtime_->addSensorSample(s, &why) != FieldInput::kTaken) {
          const int64_t now = sensorStreamClockNs();
          if (!lastRefusalMessageNs_ || now - *lastRefusalMessageNs_ >= kMessageIntervalNs) {
            lastRefusalMessageNs_ = now;
            report("sensor: sample refused: " + why);
          }
          continue;
        }
        if (firstSample_) {
          firstSample_ = false;
          camera_->startClock(s.tNs);
          report("sensor: first sample from " + sensorName());
          rateWindowStartNs_ = sensorStreamClockNs();  // the rates from here on
          rateFrames_ = runtime_->status(rateWindowStartNs_).frames;
        }
        if (recorder_) recorder_->addSensor(s);
        const int64_t now = sensorStreamClockNs();
        emitPose(now);
        lastPose = Clock::now();
        ++rateSamples_;
        if (options_.measureLatency) {
          std::lock_guard<std::mutex> lock(latencyMutex_);
          inToOutUs_.push_back(std::chrono::duration<double, std::micro>(lastPose - in).count());
          stampToOutUs_.push_back(static_cast<double>(now - s.tNs) * 1e-3);
        }
      }
      if (!sensor_->failure().empty()) {
        report("sensor: " + sensor_->failure() + "; opening it again every 1 s");
        sensor_.reset();
        nextReopen = Clock::now() + std::chrono::seconds(1);
      }
    }
    if (!firstSample_ && Clock::now() - lastPose >= heartbeat) {
      const int64_t now = sensorStreamClockNs();
      emitPose(now);
      lastPose = Clock::now();
    }
    if (Clock::now() - lastStatus >= std::chrono::milliseconds(250)) {
      lastStatus = Clock::now();
      const FieldSessionStatus s = status();
      checkTransitions(s);
      if (onStatus) onStatus(s);
    }
    drainMessages();
  }
  drainMessages();
}

void FieldSession::finish() {
  if (finished_) return;
  finished_ = true;
  camera_->stop();
  std::exception_ptr failure;
  try {
    if (recorder_) recorder_->finish();
  } catch (...) {
    failure = std::current_exception();
  }
  camera_.reset();  // joins its thread
  if (failure) std::rethrow_exception(failure);
}

LatencyReport FieldSession::latencyReport() const {
  std::lock_guard<std::mutex> lock(latencyMutex_);
  LatencyReport r;
  r.poses = static_cast<int64_t>(inToOutUs_.size());
  r.inToOutUs = summarizeErrors(inToOutUs_);
  r.stampToOutUs = summarizeErrors(stampToOutUs_);
  return r;
}

}  // namespace vantage
