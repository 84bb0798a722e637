// A recording written on its own thread while a live session runs (vantage-run --record):
// adding a frame or a sample never waits on the disk. The recording is the format of
// docs/recording-format.md, made by RecordingWriter, so vantage-track replays it.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/io/recording.h"

namespace vantage {

struct BackgroundRecordingOptions {
  // Frames waiting for the disk beyond this are left out of the recording (and counted):
  // a slow disk loses frames, never memory.
  size_t maxQueuedFrames = 60;
  size_t maxQueuedSamples = size_t{1} << 16;
  // meta.sensorRateHz, when 0, becomes the median rate of the first this many samples.
  size_t samplesForRate = 50;
};

struct BackgroundRecordingCounts {
  int64_t framesWritten = 0, samplesWritten = 0;
  int64_t framesLeftOut = 0, samplesLeftOut = 0;  // the queue was full
  std::string error;                              // why writing stopped, "" while it works
};

class BackgroundRecordingWriter {
 public:
  // The folder must not exist or be empty (RecordingError otherwise, now); it is created.
  BackgroundRecordingWriter(const std::string& dir, const RecordingMeta& meta,
                            const BackgroundRecordingOptions& options = {});
  ~BackgroundRecordingWriter();  // finish()es, reporting nothing
  BackgroundRecordingWriter(const BackgroundRecordingWriter&) = delete;
  BackgroundRecordingWriter& operator=(const BackgroundRecordingWriter&) = delete;

  // In increasing time per stream. The image (CV_8UC1 of the meta's size) is kept by
  // reference, not copied: the caller must not write into it afterwards.
  void addFrame(int64_t tNs, const cv::Mat& image);
  void addSensor(const SensorSample& sample);
  // Writes what is queued and completes the recording (meta.json "complete": true). Throws
  // RecordingError when any write failed; a second call does nothing.
  void finish();
  BackgroundRecordingCounts counts() const;
  const std::string& dir() const { return dir_; }

 private:
  struct Frame {
    int64_t tNs;
    cv::Mat image;
  };
  void run();
  RecordingMeta metaLocked() const;  // with the sensor's rate measured

  std::string dir_;
  RecordingMeta meta_;
  BackgroundRecordingOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Frame> frames_;
  std::deque<SensorSample> samples_;
  std::vector<int64_t> firstSampleTNs_;  // for the rate
  bool closing_ = false, finished_ = false;
  BackgroundRecordingCounts counts_;
  std::unique_ptr<RecordingWriter> writer_;  // made once the sensor's rate is known
  std::thread worker_;
};

}  // namespace vantage
