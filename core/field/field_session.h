// A field session, what vantage-run runs (docs/field-runtime.md): a site, a live camera and
// a sensor input wired to the FieldRuntime, and the corrected orientation sent out at the
// sensor's rate, each pose predicted to the moment it is sent. Faults (camera gone or
// ended, sensor silent, lines refused, frames of the wrong size) are reported as messages
// and as flags in every pose, and poses go on from the sensor alone; with a recording
// folder, what came in is written as a recording vantage-track replays.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/field/camera_feed.h"
#include "core/field/field_runtime.h"
#include "core/field/pose_output.h"
#include "core/io/background_recording_writer.h"
#include "core/io/sensor_input.h"
#include "core/math/error_stats.h"

namespace vantage {

struct FieldSessionOptions {
  std::string sitePath;
  CameraFeedOptions camera;
  std::string sensor;  // "udp://ADDR:PORT" or "serial:/dev/ttyX" (openSensorInput)
  SensorInputOptions sensorInput;
  std::vector<std::string> poseOutputs;                     // "udp://HOST:PORT" or "-" (PoseOutput)
  std::string recordDir;                                    // empty: no recording
  FrameStorage recordStorage = FrameStorage::kPngSequence;  // lossless
  FieldRuntimeOptions runtime;
  // Without sensor samples, a pose (held, flagged sensor_silent) goes out this often.
  int heartbeatMs = 100;
  bool measureLatency = false;  // keep each pose's latency for latencyReport()
  double durationSec = 0.0;     // > 0: run() returns after this long
};

// What a session has done so far, for its status line.
struct FieldSessionStatus {
  FieldStatus runtime;
  uint32_t faults = 0;  // the runtime's and the camera's
  CameraFeedStatus camera;
  SensorInputCounts sensor;
  std::string sensorName;
  double sensorRateHz = 0.0;  // samples taken over the last second or so
  double cameraFps = 0.0;     // frames taken over the last second or so
  int64_t poses = 0;
  std::optional<BackgroundRecordingCounts> recording;
};

// Pose output latency: from the moment a sensor datagram (or serial read) was taken in to
// the moment its pose was sent, and from the sample's own stamp (the sender's clock) to then.
struct LatencyReport {
  int64_t poses = 0;
  ErrorStats inToOutUs;
  ErrorStats stampToOutUs;
};

class FieldSession {
 public:
  using MessageSink = std::function<void(const std::string&)>;
  // Opens the site, the camera, the sensor input, the outputs and the recording folder;
  // throws (SiteFileError, FieldRuntimeError, LiveSourceError, RecordingError) naming what
  // cannot be opened. Messages (faults as they come and go) go to `messages`, from the
  // thread that calls run().
  FieldSession(const FieldSessionOptions& options, MessageSink messages);
  ~FieldSession();
  FieldSession(const FieldSession&) = delete;
  FieldSession& operator=(const FieldSession&) = delete;

  // Runs until `stop` is set (a signal handler may set it) or durationSec has passed;
  // onStatus is called about four times a second.
  void run(const std::atomic<bool>& stop,
           const std::function<void(const FieldSessionStatus&)>& onStatus = {});
  // Stops the camera and completes the recording (RecordingError when writing it failed).
  void finish();

  FieldSessionStatus status() const;
  LatencyReport latencyReport() const;
  const FieldRuntime& runtime() const { return *runtime_; }
  std::string sensorName() const;

 private:
  void onFrame(int64_t tNs, const cv::Mat& grey);
  void emitPose(int64_t nowNs);
  void report(std::string message);  // from any thread; sent from run()'s
  void drainMessages();
  void checkTransitions(const FieldSessionStatus& status);
  uint32_t cameraFaults() const;

  FieldSessionOptions options_;
  MessageSink messages_;
  std::unique_ptr<FieldRuntime> runtime_;
  std::unique_ptr<SensorInput> sensor_;
  std::vector<std::unique_ptr<PoseOutput>> outputs_;
  std::unique_ptr<BackgroundRecordingWriter> recorder_;
  std::unique_ptr<CameraFeed> camera_;  // last: its thread uses the members above

  mutable std::mutex messageMutex_;
  std::vector<std::string> pending_;
  std::atomic<int64_t> frameRefusals_{0};
  int64_t sensorRefusalsReported_ = 0;
  std::optional<int64_t> lastRefusalMessageNs_, lastFrameMessageNs_;

  std::atomic<int64_t> poses_{0};
  bool firstSample_ = true;
  uint32_t previousFaults_ = 0;
  std::optional<int64_t> sensorSilentSinceNs_, cameraSilentSinceNs_;
  bool sawFrame_ = false;
  // Rates over the last second or so.
  int64_t rateWindowStartNs_ = 0, rateSamples_ = 0, rateFrames_ = 0;
  double sensorRateHz_ = 0.0, cameraFps_ = 0.0;

  mutable std::mutex latencyMutex_;
  std::vector<double> inToOutUs_, stampToOutUs_;
  bool finished_ = false;
};

}  // namespace vantage
