// Live input: a camera through OpenCV's VideoCapture and an orientation-sensor stream over
// UDP (line format in docs/sensor-stream.md), together as a Source.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/sensor/source.h"

namespace vantage {

// A live input that cannot be opened or has failed: names the device, address or port.
class LiveSourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One line of the sensor stream: "<t_ns> <qw> <qx> <qy> <qz>" (R_ST, Hamilton, w first).
// nullopt for a malformed line, with the reason in `why`.
std::optional<SensorSample> parseSensorLine(std::string_view line, std::string* why = nullptr);

// How far a sent quaternion's norm may be from 1 (it is normalised; larger errors refused).
inline constexpr double kSensorQuatNormTolerance = 1e-3;
// Blank lines and lines whose first non-blank character is '#': skipped by the receiver,
// neither samples nor malformed.
bool isSensorLineIgnored(std::string_view line);
// The line for a sample, without '\n': t_ns and the quaternion with 17 significant digits.
std::string formatSensorLine(const SensorSample& sample);
// The clock of the stream (docs/sensor-stream.md): CLOCK_REALTIME in nanoseconds. Live frames
// are stamped with it, and senders must stamp samples with it too.
int64_t sensorStreamClockNs();

// Receives the sensor stream on a UDP port: one or more lines per datagram. Binds to
// loopback unless another address is given. Malformed lines are counted and dropped.
class UdpSensorReceiver {
 public:
  // port 0 picks a free port (see port()). Throws LiveSourceError when binding fails.
  explicit UdpSensorReceiver(int port, const std::string& bindAddress = "127.0.0.1");
  ~UdpSensorReceiver();
  UdpSensorReceiver(const UdpSensorReceiver&) = delete;
  UdpSensorReceiver& operator=(const UdpSensorReceiver&) = delete;

  // Never blocks: the well-formed samples received since the last call, in time order
  // (samples older than the newest one already returned are dropped and counted).
  std::vector<SensorSample> poll();
  int port() const;
  int64_t received() const;         // well-formed samples
  int64_t malformed() const;        // lines dropped as malformed or out of order
  std::string lastProblem() const;  // the newest reason a line was dropped, "" when none

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct LiveSourceOptions {
  std::string camera = "0";  // a device index ("0") or a path/URL VideoCapture opens
  CameraIntrinsics intrinsics = CameraIntrinsics::paperCamera();  // frames must match its size
  int udpPort = 5555;
  std::string bindAddress = "127.0.0.1";
};

// Opens the camera and the sensor port. The source is unbounded (frameCount() == -1);
// next() blocks until the camera's next frame. Throws LiveSourceError.
std::unique_ptr<Source> openLiveSource(const LiveSourceOptions& options);

// What a live source has taken in so far, for display; safe to ask from any thread.
struct LiveSourceStatus {
  int udpPort = 0;  // the port bound (the free one picked when the options said 0)
  int64_t frames = 0;
  int64_t sensorReceived = 0;
  int64_t sensorMalformed = 0;  // malformed or out-of-order lines
  std::string lastSensorProblem;
};
// nullopt when the source is not one openLiveSource made.
std::optional<LiveSourceStatus> liveSourceStatus(const Source& source);

}  // namespace vantage
