#include "core/field/camera_feed.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/io/stream_clock.h"

namespace vantage {

CameraFeed::CameraFeed(const CameraFeedOptions& options, FrameHandler onFrame)
    : options_(options), onFrame_(std::move(onFrame)) {
  capture_ = std::make_unique<LiveCameraCapture>(options_.camera, options_.allowPipeline);
  name_ = capture_->name();
  isFile_ = capture_->isFile();
  fps_ = capture_->fps();
  if (!isFile_ || !options_.fileStartsWithSensor) {
    setState(CameraState::kRunning);
    clockStartTNs_ = sensorStreamClockNs();
  }
}

void CameraFeed::setState(CameraState state) {
  state_ = state;
  atomicState_ = state;
}

void CameraFeed::start() {
  if (!worker_.joinable()) worker_ = std::thread([this] { run(); });
}

CameraFeed::~CameraFeed() {
  stop();
  if (worker_.joinable()) worker_.join();
}

void CameraFeed::startClock(int64_t firstSampleTNs) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (clockStartTNs_) return;
    clockStartTNs_ = firstSampleTNs;
    setState(CameraState::kRunning);
  }
  wake_.notify_all();
}

void CameraFeed::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
}

CameraFeedStatus CameraFeed::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  CameraFeedStatus s;
  s.state = state_;
  s.name = name_;
  s.fps = fps_;
  s.frames = frames_;
  return s;
}

std::vector<std::string> CameraFeed::takeEvents() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> e;
  e.swap(events_);
  return e;
}

bool CameraFeed::sleepUntil(Clock::time_point t) {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait_until(lock, t, [this] { return stop_; });
  return !stop_;
}

void CameraFeed::run() {
  const int64_t latencyNs = static_cast<int64_t>(std::llround(options_.latencyMs * 1e6));
  // A video file's frame k is due at start + k / fps, on both clocks.
  Clock::time_point steadyStart;
  int64_t streamStartTNs = 0;
  int64_t index = 0, lastTNs = 0;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [this] { return stop_ || clockStartTNs_.has_value(); });
    if (stop_) return;
    streamStartTNs = *clockStartTNs_;
    // The steady clock's reading at the start time, so that pacing is immune to steps of
    // the system clock.
    steadyStart = Clock::now() - std::chrono::nanoseconds(
                                     std::max<int64_t>(0, sensorStreamClockNs() - streamStartTNs));
  }
  const double periodNs = 1e9 / fps_;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
    }
    if (!capture_) {  // lost: open it again, once a second
      if (!sleepUntil(Clock::now() + std::chrono::milliseconds(options_.reopenIntervalMs))) return;
      try {
        capture_ = std::make_unique<LiveCameraCapture>(options_.camera, options_.allowPipeline);
      } catch (const LiveSourceError&) {
        continue;  // still gone; the loss was reported once
      }
      std::lock_guard<std::mutex> lock(mutex_);
      setState(CameraState::kRunning);
      events_.push_back(name_ + " is back");
      continue;
    }
    int64_t dueTNs = 0;
    if (isFile_) {
      const auto offset =
          std::chrono::nanoseconds(std::llround(static_cast<double>(index) * periodNs));
      if (!sleepUntil(steadyStart + offset)) return;
      dueTNs = streamStartTNs + offset.count();
    }
    cv::Mat grey;  // a fresh buffer each frame: the consumers keep it
    bool got = false;
    std::string problem;
    try {
      got = capture_->read(grey);
    } catch (const LiveSourceError& e) {
      problem = e.what();
    }
    if (!got) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
      if (isFile_) {
        setState(CameraState::kEnded);
        events_.push_back(name_ + (problem.empty() ? " ended" : " failed: " + problem) + " after " +
                          std::to_string(frames_) + " frames; poses go on from the sensor alone");
        return;
      }
      setState(CameraState::kLost);
      char every[32];
      std::snprintf(every, sizeof every, "%.1f s", options_.reopenIntervalMs / 1000.0);
      events_.push_back(name_ + (problem.empty() ? " stopped delivering frames" : ": " + problem) +
                        "; opening it again every " + every +
                        ", poses go on from the sensor alone");
      capture_.reset();
      continue;
    }
    int64_t tNs = isFile_ ? dueTNs : sensorStreamClockNs() - latencyNs;
    if (index > 0) tNs = std::max(tNs, lastTNs + 1);  // should the clock be stepped back
    lastTNs = tNs;
    ++index;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
      ++frames_;
    }
    onFrame_(tNs, grey);
  }
}

}  // namespace vantage
