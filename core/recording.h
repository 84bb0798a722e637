// Recordings on disk (docs/recording-format.md): a folder with meta.json, the frames
// (PNG sequence or MJPG .avi) with frames.csv, sensor.csv and optional truth.csv.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/source.h"

namespace vantage {

// Bad recording data. what() names the file, line (when there is one) and field:
// "sensor.csv:17: qw: not a number ('abc')".
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class FrameStorage { kPngSequence, kMjpgAvi };

// What a simulated recording knows about its own making (ground truth of the mounting).
struct SimulationInfo {
  Mat3 R_VS = Mat3::Identity();  // true sensor mounting
  double thetaTWDeg = 0.0;       // true sensor reference azimuth
  std::string panorama;          // file name of the panorama
  uint64_t seed = 0;
  nlohmann::json sensorModel;  // the sensor error parameters, as the simulator wrote them
  nlohmann::json headMotion;   // head-motion parameters
};

struct RecordingMeta {
  CameraIntrinsics camera;
  double fps = 30.0;
  double sensorRateHz = 250.0;
  std::string source;  // "simulator", "euroc", "tum", "camera", ...
  FrameStorage storage = FrameStorage::kPngSequence;
  std::optional<SimulationInfo> simulation;
  bool complete = false;  // set only by RecordingWriter::finish()
};

// Writes a recording. The folder must not exist or be empty. meta.json says
// "complete": false until finish() succeeds, so an interrupted recording is never taken for
// a finished one.
class RecordingWriter {
 public:
  RecordingWriter(const std::string& dir, const RecordingMeta& meta);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  void addFrame(int64_t tNs, const cv::Mat& image);  // CV_8UC1 of the meta's size
  void addSensor(const SensorSample& sample);
  void addTruth(const TruthSample& sample);
  void add(const SourceStep& step);  // frame, its sensor samples and truth
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A recording opened for reading; everything but the frames is read and validated at open.
class Recording {
 public:
  static Recording open(const std::string& dir);

  const RecordingMeta& meta() const { return meta_; }
  const std::string& dir() const { return dir_; }
  const std::vector<int64_t>& frameTimesNs() const { return frameTimesNs_; }
  const std::vector<SensorSample>& sensor() const { return sensor_; }
  const std::vector<TruthSample>& truth() const { return truth_; }  // may be empty
  int64_t frameCount() const { return static_cast<int64_t>(frameTimesNs_.size()); }

  // Frame i, CV_8UC1; throws RecordingError for a missing, unreadable or wrong-sized image.
  cv::Mat readFrame(int64_t index) const;

 private:
  std::string dir_;
  RecordingMeta meta_;
  std::vector<int64_t> frameTimesNs_;
  std::vector<SensorSample> sensor_;
  std::vector<TruthSample> truth_;
};

// Replays a recording as a Source (frames in order, sensor samples between frames, truth
// interpolated at frame times when the recording has it).
std::unique_ptr<Source> makeRecordingSource(const Recording& recording);

}  // namespace vantage
