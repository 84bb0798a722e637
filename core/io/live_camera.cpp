#include "core/io/live_camera.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include "core/util/message_text.h"

namespace vantage {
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
        "--allow-camera-pipeline STRING, vantage-run --allow-camera-pipeline), never from a "
        "project file alone");
  }
  if (statError == ENOENT || statError == ENOTDIR) {
    const bool devicePath = camera.compare(0, 5, "/dev/") == 0;
    throw LiveSourceError("cannot open " + c.name + ": no such " +
                          (devicePath ? "device" : "file"));
  }
  throw LiveSourceError("cannot open " + c.name + ": " + std::strerror(statError));
}

struct LiveCameraCapture::Impl {
  LiveCamera camera;
  cv::VideoCapture capture;
  double fps = 30.0;
};

LiveCameraCapture::LiveCameraCapture(const std::string& camera, bool allowPipeline)
    : impl_(std::make_unique<Impl>()) {
  impl_->camera = resolveLiveCamera(camera, allowPipeline);
  const LiveCamera& cam = impl_->camera;
  if (!cv::videoio_registry::hasBackend(static_cast<cv::VideoCaptureAPIs>(cam.backend))) {
    throw LiveSourceError("cannot open " + cam.name + ": this OpenCV has no " +
                          backendText(cam.backend) + " backend");
  }
  try {
    if (cam.kind == LiveCamera::Kind::kDevice) {
      impl_->capture.open(cam.deviceIndex, cam.backend);
    } else {
      impl_->capture.open(cam.target, cam.backend);
    }
  } catch (const cv::Exception& e) {
    throw LiveSourceError("cannot open " + cam.name + ": " + e.what());
  }
  if (!impl_->capture.isOpened()) {
    const std::string why = cam.kind == LiveCamera::Kind::kDevice ? "no such device, or it is busy"
                            : cam.kind == LiveCamera::Kind::kFile
                                ? "not a video file OpenCV's FFmpeg backend can read"
                                : std::string("not a stream OpenCV's ") + backendText(cam.backend) +
                                      " backend can open";
    throw LiveSourceError("cannot open " + cam.name + ": " + why);
  }
  const double fps = impl_->capture.get(cv::CAP_PROP_FPS);
  impl_->fps = std::isfinite(fps) && fps > 0 && fps <= 1000 ? fps : 30.0;
}

LiveCameraCapture::~LiveCameraCapture() = default;

const LiveCamera& LiveCameraCapture::camera() const { return impl_->camera; }
double LiveCameraCapture::fps() const { return impl_->fps; }

bool LiveCameraCapture::read(cv::Mat& grey, cv::Mat* colour) {
  const std::string& name = impl_->camera.name;
  cv::Mat raw;
  try {
    if (!impl_->capture.read(raw) || raw.empty()) return false;
  } catch (const cv::Exception& e) {
    throw LiveSourceError(name + ": reading a frame failed: " + e.what());
  }
  if (raw.depth() == CV_16U) raw.convertTo(raw, CV_8U, 1.0 / 256);
  if (raw.depth() != CV_8U) {
    throw LiveSourceError(name + " gives frames of OpenCV depth " + std::to_string(raw.depth()) +
                          ", not 8 or 16 bits");
  }
  if (colour) colour->release();
  switch (raw.channels()) {
    case 1:
      grey = raw;
      return true;
    case 3:
      cv::cvtColor(raw, grey, cv::COLOR_BGR2GRAY);
      if (colour) *colour = raw;
      return true;
    case 4:
      cv::cvtColor(raw, grey, cv::COLOR_BGRA2GRAY);
      if (colour) cv::cvtColor(raw, *colour, cv::COLOR_BGRA2BGR);
      return true;
    default:
      throw LiveSourceError(name + " gives frames with " + std::to_string(raw.channels()) +
                            " channels");
  }
}

}  // namespace vantage
