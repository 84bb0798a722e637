// A live camera through OpenCV's VideoCapture (docs/sensor-stream.md, "Camera"): which
// strings may open (an allow-list; pipelines and URLs only with the operator's opt-in), and
// the opened camera giving 8-bit grey frames.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "core/io/live_source_error.h"

namespace vantage {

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

// An opened live camera. Frames come as CV_8UC1 (BGR and BGRA through cvtColor, 16-bit
// scaled by 1/256) of whatever size the camera gives: callers check it against theirs; and,
// when asked and the camera gives colour, as CV_8UC3 BGR beside it.
class LiveCameraCapture {
 public:
  // resolveLiveCamera, then OpenCV with the named backend. Throws LiveSourceError.
  LiveCameraCapture(const std::string& camera, bool allowPipeline);
  ~LiveCameraCapture();
  LiveCameraCapture(const LiveCameraCapture&) = delete;
  LiveCameraCapture& operator=(const LiveCameraCapture&) = delete;

  const LiveCamera& camera() const;
  const std::string& name() const { return camera().name; }
  bool isFile() const { return camera().kind == LiveCamera::Kind::kFile; }
  bool isDevice() const { return camera().kind == LiveCamera::Kind::kDevice; }
  // The camera's frame rate (CAP_PROP_FPS) when it says one in (0, 1000], else 30.
  double fps() const;

  // Blocks for the next frame; false when there is none: the end of a file or stream, or a
  // device that stopped delivering. Throws LiveSourceError for a frame it cannot convert.
  // `colour`, when given, gets the frame's colour (BGR) or is released for a grey camera.
  bool read(cv::Mat& grey, cv::Mat* colour = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
