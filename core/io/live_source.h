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

// How far ahead of the local stream clock a sample may be stamped (a sender's clock offset
// on a synchronised network is far below this); a sample further ahead is dropped, never
// taken as the newest, so that one bad stamp cannot make every later sample out of order.
inline constexpr int64_t kSensorMaxAheadNs = 1'000'000'000;

// Receives the sensor stream on a UDP port: one or more lines per datagram. Binds to
// loopback unless another address is given. Malformed lines, and samples out of order or
// stamped too far ahead of the local clock, are counted and dropped.
class UdpSensorReceiver {
 public:
  // port 0 picks a free port (see port()). Throws LiveSourceError when binding fails.
  explicit UdpSensorReceiver(int port, const std::string& bindAddress = "127.0.0.1");
  ~UdpSensorReceiver();
  UdpSensorReceiver(const UdpSensorReceiver&) = delete;
  UdpSensorReceiver& operator=(const UdpSensorReceiver&) = delete;

  // Never blocks: the well-formed samples received since the last call, in time order
  // (samples not after the newest one already returned, and samples stamped more than
  // kSensorMaxAheadNs after sensorStreamClockNs() on arrival, are dropped and counted).
  std::vector<SensorSample> poll();
  int port() const;
  int64_t received() const;         // samples taken
  int64_t malformed() const;        // lines that are not a sample (parseSensorLine refused them)
  int64_t outOfOrder() const;       // samples not after the newest taken (late or repeated)
  int64_t ahead() const;            // samples stamped more than kSensorMaxAheadNs in the future
  std::string lastProblem() const;  // the newest reason a line was dropped, "" when none

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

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

// How a live camera string is opened. The backend is always named: OpenCV's automatic
// choice would hand any string GStreamer accepts to gst_parse_launch.
struct LiveCamera {
  enum class Kind { kDevice, kFile, kPipeline, kUrl };
  Kind kind = Kind::kDevice;
  int deviceIndex = -1;  // kDevice: /dev/video<deviceIndex>, opened with cv::CAP_V4L2
  std::string target;    // kFile: the canonical absolute path (cv::CAP_FFMPEG); kPipeline
                         // (cv::CAP_GSTREAMER), kUrl (cv::CAP_FFMPEG): the string as given
  int backend = 0;       // the cv::VideoCaptureAPIs value to open with
  std::string name;      // for messages: "camera device 0 (/dev/video0)", "camera '...'"
};

// Classifies a live camera string against an allow-list: all digits (a device index), a
// path that resolves to a character device /dev/videoN, or the path of an existing regular
// file (symlinks resolved; FFmpeg gets the absolute path, so no protocol prefix applies).
// Anything else (a GStreamer pipeline, a URL, a FIFO, a directory, a control character) is
// refused with a LiveSourceError naming the string and why, unless allowPipeline is set
// (only ever by the operator, never from a project file); then a string with '!' is a
// GStreamer pipeline and any other string a URL for FFmpeg.
LiveCamera resolveLiveCamera(const std::string& camera, bool allowPipeline);

// Opens the camera (resolveLiveCamera) and the sensor port. The source is unbounded
// (frameCount() == -1); next() blocks until the camera's next frame. Throws LiveSourceError.
std::unique_ptr<Source> openLiveSource(const LiveSourceOptions& options);

// What a live source has taken in so far, for display; safe to ask from any thread.
struct LiveSourceStatus {
  int udpPort = 0;  // the port bound (the free one picked when the options said 0)
  int64_t frames = 0;
  int64_t sensorReceived = 0;
  int64_t sensorMalformed = 0;   // lines that are not a sample
  int64_t sensorOutOfOrder = 0;  // samples dropped as not after the newest one
  int64_t sensorAhead = 0;       // samples dropped as stamped too far in the future
  std::string lastSensorProblem;
};
// nullopt when the source is not one openLiveSource made.
std::optional<LiveSourceStatus> liveSourceStatus(const Source& source);
// The status of the live source opened most recently in this process while it is open,
// for a view that cannot reach the source (it runs inside a SourceRunner); nullopt when
// none is open.
std::optional<LiveSourceStatus> activeLiveSourceStatus();

}  // namespace vantage
