// A stream of camera frames and orientation-sensor samples: the simulator, a recording
// being replayed, or (in the tool) a live camera with a sensor stream all look alike.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/sensor/camera.h"

namespace vantage {

// One output of the orientation sensor: R_ST (sensor body S in its reference frame T).
struct SensorSample {
  int64_t tNs = 0;
  Quat R_ST = Quat::Identity();
};

// The true viewpoint orientation at a time, when a source knows it (simulator, datasets).
struct TruthSample {
  int64_t tNs = 0;
  Quat R_VW = Quat::Identity();
};

// One camera frame with the sensor samples that arrived since the previous frame.
struct SourceStep {
  int64_t frameIndex = 0;
  int64_t frameTNs = 0;
  cv::Mat image;  // CV_8UC1, the source camera's size: what matching uses
  // CV_8UC3 BGR of the same size when the source has colour (for people to look at), else
  // empty. image is the same whether or not colour is given.
  cv::Mat colour;
  std::vector<SensorSample> sensor;  // t in (previous frame's t, this frame's t], ascending
  std::optional<TruthSample> truth;  // at frameTNs, when known
};

class Source {
 public:
  virtual ~Source() = default;
  virtual const CameraIntrinsics& camera() const = 0;
  virtual double fps() const = 0;
  // Total frames, or -1 when the source is unbounded (live).
  virtual int64_t frameCount() const = 0;
  // Fills the next step; false at the end of the stream. Bad data from outside throws a
  // typed error naming what and where (e.g. RecordingError).
  virtual bool next(SourceStep& step) = 0;
  // Makes the next step frame `index`, when the source can jump (recordings, the
  // simulator); false when it cannot or the index is outside [0, frameCount()).
  virtual bool seek(int64_t /*index*/) { return false; }
};

}  // namespace vantage
