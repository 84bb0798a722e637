// The field runtime's camera on its own thread: frames read as they come and handed on with
// their time; a device that stops is opened again every second, a video file plays at its
// own rate from the first sensor sample on and then ends. Nothing here waits on the
// matcher: the consumer (FieldRuntime::addFrame) keeps only the newest frame.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/io/live_camera.h"

namespace vantage {

struct CameraFeedOptions {
  std::string camera;          // as resolveLiveCamera takes it
  bool allowPipeline = false;  // the operator's opt-in for a pipeline or URL
  // Subtracted from the arrival time of a device's or stream's frames: the camera's own
  // exposure-to-delivery delay, when known.
  double latencyMs = 0.0;
  // A video file starts when the first sensor sample arrives (startClock), its frame k at
  // that sample's time + k / fps: a recording's video and its sensor log replayed together
  // line up. Off: it starts at once, each frame stamped when it is due.
  bool fileStartsWithSensor = true;
  int reopenIntervalMs = 1000;
};

enum class CameraState {
  kWaiting,  // a video file waiting for the first sensor sample
  kRunning,
  kLost,   // the device failed; being opened again
  kEnded,  // the video file or stream ended
};

struct CameraFeedStatus {
  CameraState state = CameraState::kWaiting;
  std::string name;  // "camera device 0 (/dev/video0)", "camera '/data/cam.avi'"
  double fps = 0.0;  // what the camera says
  int64_t frames = 0;
};

class CameraFeed {
 public:
  // (frame time on the stream clock, CV_8UC1 frame of the camera's size, a fresh buffer)
  using FrameHandler = std::function<void(int64_t tNs, const cv::Mat& grey)>;
  // Opens the camera now: LiveSourceError for a string refused or a camera that does not
  // open. Nothing is read before start().
  CameraFeed(const CameraFeedOptions& options, FrameHandler onFrame);
  // Reads the camera on its own thread from now on.
  void start();
  ~CameraFeed();  // stop() and join: waits for a device's read in progress
  CameraFeed(const CameraFeed&) = delete;
  CameraFeed& operator=(const CameraFeed&) = delete;

  // The time of the first sensor sample: a waiting video file starts.
  void startClock(int64_t firstSampleTNs);
  // Asks the thread to end after the read in progress; no frame is handed on after it.
  void stop();
  CameraFeedStatus status() const;
  CameraState state() const { return atomicState_; }  // cheap: read for every pose
  // What happened since the last call (lost, back, ended), one message each.
  std::vector<std::string> takeEvents();

 private:
  using Clock = std::chrono::steady_clock;
  void run();
  bool sleepUntil(Clock::time_point t);  // false when stopped
  void setState(CameraState state);      // under mutex_

  CameraFeedOptions options_;
  FrameHandler onFrame_;
  std::unique_ptr<LiveCameraCapture> capture_;  // the thread's
  std::string name_;
  bool isFile_ = false;
  double fps_ = 30.0;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::optional<int64_t> clockStartTNs_;
  CameraState state_ = CameraState::kWaiting;
  std::atomic<CameraState> atomicState_{CameraState::kWaiting};  // state_, for state()
  int64_t frames_ = 0;
  std::vector<std::string> events_;
  std::thread worker_;
};

}  // namespace vantage
