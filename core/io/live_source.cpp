#include "core/io/live_source.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <thread>
#include <vector>

namespace vantage {
namespace {

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

class LiveSource : public Source {
 public:
  explicit LiveSource(const LiveSourceOptions& options)
      : options_(options), receiver_(options.udpPort, options.bindAddress) {
    const CameraIntrinsics& k = options_.intrinsics;
    if (k.width <= 0 || k.height <= 0) {
      throw LiveSourceError("live source: the camera intrinsics have no size (" +
                            sizeText(k.width, k.height) + ")");
    }
    capture_ = std::make_unique<LiveCameraCapture>(options_.camera, options_.allowPipeline);
    // The first frame now, so that a camera of the wrong size is refused at open.
    cv::Mat first, firstColour;
    if (!readGrey(first, firstColour))
      throw LiveSourceError(capture_->name() + " opened but gave no frame");
    if (capture_->isFile()) {  // a live camera's first frame is stale by next()
      pendingFirst_ = first;
      pendingFirstColour_ = firstColour;
    }
  }

  const CameraIntrinsics& camera() const override { return options_.intrinsics; }
  double fps() const override { return capture_->fps(); }
  int64_t frameCount() const override { return -1; }

  bool next(SourceStep& step) override {
    cv::Mat grey, colour;
    if (!pendingFirst_.empty()) {
      grey = pendingFirst_;
      colour = pendingFirstColour_;
      pendingFirst_.release();
      pendingFirstColour_.release();
      paceStart_ = std::chrono::steady_clock::now();
    } else {
      if (capture_->isFile()) {  // a video file plays at its own rate, like a camera
        std::this_thread::sleep_until(
            paceStart_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(index_ / capture_->fps())));
      }
      if (!readGrey(grey, colour)) {
        if (capture_->isDevice())
          throw LiveSourceError(capture_->name() + " stopped delivering frames");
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
    step.colour = colour;
    step.truth.reset();
    lastFrameTNs_ = tNs;
    frames_ = index_;
    return true;
  }

  LiveSourceStatus status() const {
    const SensorInputCounts c = receiver_.counts();
    LiveSourceStatus s;
    s.udpPort = receiver_.port();
    s.frames = frames_;
    s.sensorReceived = c.received;
    s.sensorMalformed = c.malformed;
    s.sensorOutOfOrder = c.outOfOrder;
    s.sensorAhead = c.ahead;
    s.lastSensorProblem = c.lastProblem;
    return s;
  }

 private:
  // The next frame as CV_8UC1 of the intrinsics' size, and its colour (BGR, or empty for a
  // grey camera); false when there is none.
  bool readGrey(cv::Mat& grey, cv::Mat& colour) {
    if (!capture_->read(grey, &colour)) return false;
    const CameraIntrinsics& k = options_.intrinsics;
    if (grey.cols != k.width || grey.rows != k.height) {
      throw LiveSourceError(capture_->name() + " gives " + sizeText(grey.cols, grey.rows) +
                            " frames, but the site's camera is " + sizeText(k.width, k.height));
    }
    return true;
  }

  LiveSourceOptions options_;
  UdpSensorReceiver receiver_;
  std::unique_ptr<LiveCameraCapture> capture_;
  cv::Mat pendingFirst_, pendingFirstColour_;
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

}  // namespace vantage
