// Live input as a Source: a camera through OpenCV's VideoCapture and an orientation-sensor
// stream over UDP (line format in docs/sensor-stream.md), stepped frame by frame for the
// authoring tool. The field runtime (core/field/) reads the same inputs on its own threads.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/io/live_camera.h"
#include "core/io/live_source_error.h"
#include "core/io/sensor_intake.h"
#include "core/io/sensor_line.h"
#include "core/io/stream_clock.h"
#include "core/io/udp_sensor_receiver.h"
#include "core/sensor/source.h"

namespace vantage {

struct LiveSourceOptions {
  // A device index ("0"), a V4L2 device path ("/dev/video0") or a regular video file; a
  // GStreamer pipeline or URL only with allowPipeline (see resolveLiveCamera).
  std::string camera = "0";
  CameraIntrinsics intrinsics = CameraIntrinsics::paperCamera();  // frames must match its size
  int udpPort = 5555;
  std::string bindAddress = "127.0.0.1";
  // The operator's opt-in to open `camera` as a GStreamer pipeline or URL, which can run
  // any GStreamer element (write files, open network connections). Set from a command-line
  // flag or an explicit confirmation only: the project reader never sets it and the writer
  // never stores it, so opening a shared project cannot run a pipeline.
  bool allowPipeline = false;
};

// Opens the camera (resolveLiveCamera) and the sensor port. The source is unbounded
// (frameCount() == -1); next() blocks until the camera's next frame. Throws LiveSourceError.
std::unique_ptr<Source> openLiveSource(const LiveSourceOptions& options);

// What a live source has taken in so far, for display.
struct LiveSourceStatus {
  int udpPort = 0;  // the port bound (the free one picked when the options said 0)
  int64_t frames = 0;
  int64_t sensorReceived = 0;
  int64_t sensorMalformed = 0;   // lines that are not a sample
  int64_t sensorOutOfOrder = 0;  // samples dropped as not after the newest one
  int64_t sensorAhead = 0;       // samples dropped as stamped too far in the future
  std::string lastSensorProblem;
};
// nullopt when the source is not one openLiveSource made. Safe from any thread while the
// source lives; a view whose source runs in a SourceRunner reads SourceRunner::liveStatus().
std::optional<LiveSourceStatus> liveSourceStatus(const Source& source);

}  // namespace vantage
