#include "core/io/live_source.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <limits>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <set>
#include <thread>

#include "core/util/message_text.h"
#include "core/util/text.h"

namespace vantage {
namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

bool fail(std::string* why, std::string message) {
  if (why) *why = std::move(message);
  return false;
}

bool parseTime(std::string_view field, int64_t& out, std::string* why) {
  const bool digits = !field.empty() && std::all_of(field.begin(), field.end(),
                                                    [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) {
    return fail(why,
                "t_ns: expected a non-negative integer of nanoseconds, got " + inQuotes(field));
  }
  const auto r = std::from_chars(field.data(), field.data() + field.size(), out);
  if (r.ec == std::errc::result_out_of_range) {
    return fail(why, "t_ns: " + inQuotes(field) + " is out of range");
  }
  return r.ec == std::errc() && r.ptr == field.data() + field.size();
}

bool parseNumber(const char* name, std::string_view field, double& out, std::string* why) {
  const auto r = std::from_chars(field.data(), field.data() + field.size(), out);
  const bool whole = r.ptr == field.data() + field.size();
  if (!whole || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
    return fail(why, std::string(name) + ": not a number (" + inQuotes(field) + ")");
  }
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(out)) {
    return fail(why, std::string(name) + ": not finite (" + inQuotes(field) + ")");
  }
  return true;
}

std::string endpointText(const sockaddr_in& a) {
  char host[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &a.sin_addr, host, sizeof host);
  return std::string(host) + ":" + std::to_string(ntohs(a.sin_port));
}

std::string secondsText(int64_t ns) {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f s", static_cast<double>(ns) * 1e-9);
  return text;
}

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Lines

bool isSensorLineIgnored(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

std::optional<SensorSample> parseSensorLine(std::string_view line, std::string* why) {
  const std::string_view text = trim(line);
  if (text.empty() || text.front() == '#') {
    fail(why, text.empty() ? "a blank line, not a sample" : "a comment, not a sample");
    return std::nullopt;
  }
  std::string_view fields[5];
  size_t count = 0;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && isBlank(text[i])) ++i;
    if (i >= text.size()) break;
    const size_t start = i;
    while (i < text.size() && !isBlank(text[i])) ++i;
    if (count < 5) fields[count] = text.substr(start, i - start);
    ++count;
  }
  if (count != 5) {
    fail(why, "expected 5 fields \"t_ns qw qx qy qz\", got " + std::to_string(count));
    return std::nullopt;
  }
  SensorSample sample;
  if (!parseTime(fields[0], sample.tNs, why)) return std::nullopt;
  double q[4];
  static const char* kNames[4] = {"qw", "qx", "qy", "qz"};
  for (int k = 0; k < 4; ++k) {
    if (!parseNumber(kNames[k], fields[k + 1], q[k], why)) return std::nullopt;
  }
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::fabs(norm - 1.0) <= kSensorQuatNormTolerance)) {
    fail(why, "quaternion norm " + numberText(norm) + " is not within " +
                  numberText(kSensorQuatNormTolerance) + " of 1");
    return std::nullopt;
  }
  sample.R_ST = Quat(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
  if (why) why->clear();
  return sample;
}

std::string formatSensorLine(const SensorSample& sample) {
  char text[160];
  const Quat& q = sample.R_ST;
  std::snprintf(text, sizeof text, "%lld %.17g %.17g %.17g %.17g",
                static_cast<long long>(sample.tNs), q.w(), q.x(), q.y(), q.z());
  return text;
}

int64_t sensorStreamClockNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// ---------------------------------------------------------------------------------------
// UDP receiver

struct UdpSensorReceiver::Impl {
  int fd = -1;
  int port = 0;
  std::atomic<int64_t> received{0};
  std::atomic<int64_t> malformed{0};
  std::atomic<int64_t> outOfOrder{0};
  std::atomic<int64_t> ahead{0};
  mutable std::mutex problemMutex;
  std::string lastProblem;
  bool haveNewest = false;
  int64_t newestTNs = 0;
  std::vector<char> buffer = std::vector<char>(65536);  // the largest UDP payload fits

  void drop(std::atomic<int64_t>& counter, std::string problem) {
    ++counter;
    std::lock_guard<std::mutex> lock(problemMutex);
    lastProblem = std::move(problem);
  }

  // nowNs: the stream clock when the datagram was taken.
  void takeDatagram(std::string_view data, const std::string& from, int64_t nowNs,
                    std::vector<SensorSample>& out) {
    size_t lineNo = 0;
    size_t start = 0;
    while (start <= data.size()) {
      size_t end = data.find('\n', start);
      if (end == std::string_view::npos) end = data.size();
      const std::string_view line = data.substr(start, end - start);
      start = end + 1;
      ++lineNo;
      if (isSensorLineIgnored(line)) continue;
      const std::string where = "from " + from + ", line " + std::to_string(lineNo) + ": ";
      std::string why;
      const std::optional<SensorSample> sample = parseSensorLine(line, &why);
      if (!sample) {
        drop(malformed, where + why);
      } else if (sample->tNs > nowNs && sample->tNs - nowNs > kSensorMaxAheadNs) {
        // Taken as the newest, it would make every sample of the next (tNs - now) "out of
        // order": a sender's clock far ahead, or a forged stamp.
        drop(ahead, where + "t_ns " + std::to_string(sample->tNs) + " is " +
                        secondsText(sample->tNs - nowNs) + " ahead of the local clock (at most " +
                        secondsText(kSensorMaxAheadNs) +
                        "; is the sender's clock synchronised?), dropped");
      } else if (haveNewest && sample->tNs <= newestTNs) {
        drop(outOfOrder, where + "t_ns " + std::to_string(sample->tNs) +
                             " is not after the newest sample's " + std::to_string(newestTNs) +
                             " (out of order, dropped)");
      } else {
        haveNewest = true;
        newestTNs = sample->tNs;
        ++received;
        out.push_back(*sample);
      }
    }
  }
};

UdpSensorReceiver::UdpSensorReceiver(int port, const std::string& bindAddress)
    : impl_(std::make_unique<Impl>()) {
  const std::string where = bindAddress + ":" + std::to_string(port);
  if (port < 0 || port > 65535) {
    throw LiveSourceError("sensor stream: UDP port " + std::to_string(port) +
                          " is outside 0..65535");
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, bindAddress.c_str(), &addr.sin_addr) != 1) {
    throw LiveSourceError("sensor stream: bind address " + inQuotes(bindAddress) +
                          " is not an IPv4 address");
  }
  impl_->fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (impl_->fd < 0) {
    throw LiveSourceError("sensor stream: cannot create a UDP socket: " +
                          std::string(std::strerror(errno)));
  }
  const int one = 1;
  ::setsockopt(impl_->fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const int bufferBytes = 1 << 20;  // ~4 s of a 250 Hz stream even if polling stalls
  ::setsockopt(impl_->fd, SOL_SOCKET, SO_RCVBUF, &bufferBytes, sizeof bufferBytes);
  if (::bind(impl_->fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(impl_->fd);
    throw LiveSourceError("sensor stream: cannot bind UDP " + where + ": " + std::strerror(err));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(impl_->fd, reinterpret_cast<sockaddr*>(&bound), &len);
  impl_->port = ntohs(bound.sin_port);
}

UdpSensorReceiver::~UdpSensorReceiver() {
  if (impl_ && impl_->fd >= 0) ::close(impl_->fd);
}

std::vector<SensorSample> UdpSensorReceiver::poll() {
  std::vector<SensorSample> out;
  std::vector<char>& buffer = impl_->buffer;
  // Bounded, so a flooding sender cannot keep the caller here for ever.
  for (int datagrams = 0; datagrams < 100000; ++datagrams) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(impl_->fd, buffer.data(), buffer.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        std::lock_guard<std::mutex> lock(impl_->problemMutex);
        impl_->lastProblem = std::string("receiving failed: ") + std::strerror(errno);
      }
      break;
    }
    impl_->takeDatagram(std::string_view(buffer.data(), static_cast<size_t>(n)), endpointText(from),
                        sensorStreamClockNs(), out);
  }
  return out;
}

int UdpSensorReceiver::port() const { return impl_->port; }
int64_t UdpSensorReceiver::received() const { return impl_->received; }
int64_t UdpSensorReceiver::malformed() const { return impl_->malformed; }
int64_t UdpSensorReceiver::outOfOrder() const { return impl_->outOfOrder; }
int64_t UdpSensorReceiver::ahead() const { return impl_->ahead; }
std::string UdpSensorReceiver::lastProblem() const {
  std::lock_guard<std::mutex> lock(impl_->problemMutex);
  return impl_->lastProblem;
}

// ---------------------------------------------------------------------------------------
// Camera + sensor source

namespace {

bool isDeviceIndex(const std::string& camera) {
  return !camera.empty() && camera.size() <= 6 &&
         std::all_of(camera.begin(), camera.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// N of a canonical path "/dev/videoN"; -1 for any other path.
int videoDeviceNumber(const std::string& path) {
  const std::string prefix = "/dev/video";
  if (path.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string digits = path.substr(prefix.size());
  return isDeviceIndex(digits) ? std::stoi(digits) : -1;
}

bool hasControlCharacter(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 || u == 0x7f;
  });
}

// A scheme such as "rtsp:" or "file:" at the start (two characters at least, so that a
// Windows drive letter is not one), or "://" anywhere.
bool looksLikeUrl(const std::string& s) {
  if (s.find("://") != std::string::npos) return true;
  size_t i = 0;
  while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '+' ||
                          s[i] == '-' || s[i] == '.'))
    ++i;
  return i >= 2 && i < s.size() && s[i] == ':' && std::isalpha(static_cast<unsigned char>(s[0]));
}

const char* fileTypeText(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

const char* backendText(int backend) {
  switch (backend) {
    case cv::CAP_V4L2:
      return "V4L2";
    case cv::CAP_FFMPEG:
      return "FFmpeg";
    case cv::CAP_GSTREAMER:
      return "GStreamer";
    default:
      return "?";
  }
}

}  // namespace

LiveCamera resolveLiveCamera(const std::string& camera, bool allowPipeline) {
  LiveCamera c;
  if (isDeviceIndex(camera)) {
    c.kind = LiveCamera::Kind::kDevice;
    c.deviceIndex = std::stoi(camera);
    c.backend = cv::CAP_V4L2;
    c.name = "camera device " + camera + " (/dev/video" + std::to_string(c.deviceIndex) + ")";
    return c;
  }
  c.name = "camera " + inQuotes(camera);
  if (camera.empty()) throw LiveSourceError("camera: empty (expected a device index, e.g. \"0\")");
  if (hasControlCharacter(camera)) {
    throw LiveSourceError("cannot open " + c.name + ": it contains a control character");
  }
  struct stat st {};
  if (::stat(camera.c_str(), &st) == 0) {
    c.name = "camera '" + camera + "'";  // a path that exists: named in full
    char* resolved = ::realpath(camera.c_str(), nullptr);
    if (!resolved) {
      throw LiveSourceError("cannot open " + c.name + ": " + std::strerror(errno));
    }
    const std::string canonical = resolved;
    std::free(resolved);
    const int device = videoDeviceNumber(canonical);
    if (S_ISCHR(st.st_mode) && device >= 0) {
      c.kind = LiveCamera::Kind::kDevice;
      c.deviceIndex = device;
      c.backend = cv::CAP_V4L2;
      if (canonical != camera) c.name += " (" + canonical + ")";
      return c;
    }
    if (S_ISREG(st.st_mode)) {
      // Absolute, so FFmpeg takes it as a file, never as "concat:", "http:" or the like.
      c.kind = LiveCamera::Kind::kFile;
      c.target = canonical;
      c.backend = cv::CAP_FFMPEG;
      return c;
    }
    throw LiveSourceError("cannot open " + c.name + ": it is " + fileTypeText(st.st_mode) +
                          ", not a video file or a V4L2 device /dev/videoN");
  }
  const int statError = errno;
  const bool pipeline = camera.find('!') != std::string::npos;
  const bool url = !pipeline && looksLikeUrl(camera);
  if (pipeline || url) {
    if (allowPipeline) {
      c.kind = pipeline ? LiveCamera::Kind::kPipeline : LiveCamera::Kind::kUrl;
      c.target = camera;
      c.backend = pipeline ? cv::CAP_GSTREAMER : cv::CAP_FFMPEG;
      return c;
    }
    throw LiveSourceError(
        "refused to open " + c.name + ": it looks like " +
        (pipeline ? "a GStreamer pipeline, which can run any element (write files, send data)"
                  : "a URL, which opens a network connection or a protocol of FFmpeg's") +
        ". A camera is a device index (\"0\"), a device /dev/videoN or a video file; a "
        "pipeline or URL opens only when the operator allows it (vantage "
        "--allow-camera-pipeline STRING), never from a project file alone");
  }
  if (statError == ENOENT || statError == ENOTDIR) {
    const bool devicePath = camera.compare(0, 5, "/dev/") == 0;
    throw LiveSourceError("cannot open " + c.name + ": no such " +
                          (devicePath ? "device" : "file"));
  }
  throw LiveSourceError("cannot open " + c.name + ": " + std::strerror(statError));
}

namespace {

class LiveSource;
std::mutex gActiveMutex;
const LiveSource* gActive = nullptr;  // the newest open one, under gActiveMutex

class LiveSource : public Source {
 public:
  explicit LiveSource(const LiveSourceOptions& options)
      : options_(options), receiver_(options.udpPort, options.bindAddress) {
    const CameraIntrinsics& k = options_.intrinsics;
    if (k.width <= 0 || k.height <= 0) {
      throw LiveSourceError("live source: the camera intrinsics have no size (" +
                            sizeText(k.width, k.height) + ")");
    }
    const LiveCamera cam = resolveLiveCamera(options_.camera, options_.allowPipeline);
    name_ = cam.name;
    isDevice_ = cam.kind == LiveCamera::Kind::kDevice;
    isFile_ = cam.kind == LiveCamera::Kind::kFile;
    if (!cv::videoio_registry::hasBackend(static_cast<cv::VideoCaptureAPIs>(cam.backend))) {
      throw LiveSourceError("cannot open " + name_ + ": this OpenCV has no " +
                            backendText(cam.backend) + " backend");
    }
    try {
      if (isDevice_) {
        capture_.open(cam.deviceIndex, cam.backend);
      } else {
        capture_.open(cam.target, cam.backend);
      }
    } catch (const cv::Exception& e) {
      throw LiveSourceError("cannot open " + name_ + ": " + e.what());
    }
    if (!capture_.isOpened()) {
      const std::string why = isDevice_ ? "no such device, or it is busy"
                              : isFile_ ? "not a video file OpenCV's FFmpeg backend can read"
                                        : std::string("not a stream OpenCV's ") +
                                              backendText(cam.backend) + " backend can open";
      throw LiveSourceError("cannot open " + name_ + ": " + why);
    }
    const double fps = capture_.get(cv::CAP_PROP_FPS);
    fps_ = std::isfinite(fps) && fps > 0 && fps <= 1000 ? fps : 30.0;
    // The first frame now, so that a camera of the wrong size is refused at open.
    cv::Mat first;
    if (!readGrey(first)) throw LiveSourceError(name_ + " opened but gave no frame");
    if (isFile_) pendingFirst_ = first;  // a live camera's first frame is stale by next()
    std::lock_guard<std::mutex> lock(gActiveMutex);
    gActive = this;
  }

  ~LiveSource() override {
    std::lock_guard<std::mutex> lock(gActiveMutex);
    if (gActive == this) gActive = nullptr;
  }

  const CameraIntrinsics& camera() const override { return options_.intrinsics; }
  double fps() const override { return fps_; }
  int64_t frameCount() const override { return -1; }

  bool next(SourceStep& step) override {
    cv::Mat grey;
    if (!pendingFirst_.empty()) {
      grey = pendingFirst_;
      pendingFirst_.release();
      paceStart_ = std::chrono::steady_clock::now();
    } else {
      if (isFile_) {  // a video file plays at its own rate, like a camera
        std::this_thread::sleep_until(
            paceStart_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(index_ / fps_)));
      }
      if (!readGrey(grey)) {
        if (isDevice_) throw LiveSourceError(name_ + " stopped delivering frames");
        return false;  // the end of a video file or stream
      }
    }
    // Stamped when the frame is available here; kept strictly increasing should the
    // system clock be stepped back.
    int64_t tNs = sensorStreamClockNs();
    if (index_ > 0) tNs = std::max(tNs, lastFrameTNs_ + 1);

    for (const SensorSample& s : receiver_.poll()) waiting_.push_back(s);
    step.sensor.clear();
    while (!waiting_.empty() && waiting_.front().tNs <= tNs) {
      step.sensor.push_back(waiting_.front());
      waiting_.pop_front();
    }
    step.frameIndex = index_++;
    step.frameTNs = tNs;
    step.image = grey;
    step.truth.reset();
    lastFrameTNs_ = tNs;
    frames_ = index_;
    return true;
  }

  LiveSourceStatus status() const {
    LiveSourceStatus s;
    s.udpPort = receiver_.port();
    s.frames = frames_;
    s.sensorReceived = receiver_.received();
    s.sensorMalformed = receiver_.malformed();
    s.sensorOutOfOrder = receiver_.outOfOrder();
    s.sensorAhead = receiver_.ahead();
    s.lastSensorProblem = receiver_.lastProblem();
    return s;
  }

 private:
  // The next frame as CV_8UC1 of the intrinsics' size; false when there is none.
  bool readGrey(cv::Mat& grey) {
    cv::Mat raw;
    try {
      if (!capture_.read(raw) || raw.empty()) return false;
    } catch (const cv::Exception& e) {
      throw LiveSourceError(name_ + ": reading a frame failed: " + e.what());
    }
    const CameraIntrinsics& k = options_.intrinsics;
    if (raw.cols != k.width || raw.rows != k.height) {
      throw LiveSourceError(name_ + " gives " + sizeText(raw.cols, raw.rows) +
                            " frames, but the site's camera is " + sizeText(k.width, k.height));
    }
    if (raw.depth() == CV_16U) raw.convertTo(raw, CV_8U, 1.0 / 256);
    if (raw.depth() != CV_8U) {
      throw LiveSourceError(name_ + " gives frames of OpenCV depth " + std::to_string(raw.depth()) +
                            ", not 8 or 16 bits");
    }
    switch (raw.channels()) {
      case 1:
        grey = raw;
        break;
      case 3:
        cv::cvtColor(raw, grey, cv::COLOR_BGR2GRAY);
        break;
      case 4:
        cv::cvtColor(raw, grey, cv::COLOR_BGRA2GRAY);
        break;
      default:
        throw LiveSourceError(name_ + " gives frames with " + std::to_string(raw.channels()) +
                              " channels");
    }
    return true;
  }

  LiveSourceOptions options_;
  UdpSensorReceiver receiver_;
  cv::VideoCapture capture_;
  std::string name_;
  bool isDevice_ = false;
  bool isFile_ = false;
  double fps_ = 30.0;
  cv::Mat pendingFirst_;
  std::chrono::steady_clock::time_point paceStart_ = std::chrono::steady_clock::now();
  std::deque<SensorSample> waiting_;  // received, stamped after the newest frame
  int64_t index_ = 0;
  int64_t lastFrameTNs_ = 0;
  std::atomic<int64_t> frames_{0};
};

}  // namespace

std::unique_ptr<Source> openLiveSource(const LiveSourceOptions& options) {
  return std::make_unique<LiveSource>(options);
}

std::optional<LiveSourceStatus> liveSourceStatus(const Source& source) {
  const auto* live = dynamic_cast<const LiveSource*>(&source);
  if (!live) return std::nullopt;
  return live->status();
}

std::optional<LiveSourceStatus> activeLiveSourceStatus() {
  std::lock_guard<std::mutex> lock(gActiveMutex);
  if (!gActive) return std::nullopt;
  return gActive->status();
}

}  // namespace vantage
