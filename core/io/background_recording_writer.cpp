#include "core/io/background_recording_writer.h"

#include <algorithm>
#include <filesystem>

#include "core/math/sample_rate.h"

namespace vantage {

namespace fs = std::filesystem;

BackgroundRecordingWriter::BackgroundRecordingWriter(const std::string& dir,
                                                     const RecordingMeta& meta,
                                                     const BackgroundRecordingOptions& options)
    : dir_(dir), meta_(meta), options_(options) {
  // RecordingWriter's own checks, now rather than when it is made.
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw RecordingError("recording " + dir + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec))
      throw RecordingError("recording " + dir +
                           ": folder exists and is not empty (refusing to overwrite; choose a "
                           "new folder)");
  } else if (!fs::create_directories(dir, ec) || ec) {
    throw RecordingError("recording " + dir + ": cannot create the folder: " + ec.message());
  }
  worker_ = std::thread([this] { run(); });
}

BackgroundRecordingWriter::~BackgroundRecordingWriter() {
  try {
    finish();
  } catch (...) {
  }
}

void BackgroundRecordingWriter::addFrame(int64_t tNs, const cv::Mat& image) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_) return;
    if (frames_.size() >= options_.maxQueuedFrames) {
      ++counts_.framesLeftOut;
      return;
    }
    frames_.push_back({tNs, image});
  }
  wake_.notify_one();
}

void BackgroundRecordingWriter::addSensor(const SensorSample& sample) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_) return;
    if (samples_.size() >= options_.maxQueuedSamples) {
      ++counts_.samplesLeftOut;
      return;
    }
    samples_.push_back(sample);
    if (firstSampleTNs_.size() < options_.samplesForRate) firstSampleTNs_.push_back(sample.tNs);
  }
  wake_.notify_one();
}

RecordingMeta BackgroundRecordingWriter::metaLocked() const {
  RecordingMeta meta = meta_;
  if (meta.sensorRateHz == 0) {
    const double rateHz = medianRateHz(firstSampleTNs_);
    if (rateHz > 0) meta.sensorRateHz = rateHz;
  }
  return meta;
}

void BackgroundRecordingWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const bool rateKnown = meta_.sensorRateHz > 0 ||
                           firstSampleTNs_.size() >= options_.samplesForRate ||
                           frames_.size() >= options_.maxQueuedFrames / 2;
    const bool ready = writer_ || closing_ || (!frames_.empty() && rateKnown);
    if (!ready || (writer_ && frames_.empty() && samples_.empty() && !closing_)) {
      wake_.wait(lock);
      continue;
    }
    if (!counts_.error.empty()) {  // writing failed: drop what comes, keep the reason
      frames_.clear();
      samples_.clear();
      if (closing_) return;
      continue;
    }
    try {
      const bool start = !writer_;
      const RecordingMeta meta = start ? metaLocked() : RecordingMeta{};
      std::deque<Frame> frames;
      std::deque<SensorSample> samples;
      frames.swap(frames_);
      samples.swap(samples_);
      lock.unlock();
      // The writer is this thread's alone; the lock guards the queues.
      if (start) writer_ = std::make_unique<RecordingWriter>(dir_, meta);
      for (const SensorSample& s : samples) writer_->addSensor(s);
      for (const Frame& f : frames) writer_->addFrame(f.tNs, f.image);
      lock.lock();
      counts_.samplesWritten += static_cast<int64_t>(samples.size());
      counts_.framesWritten += static_cast<int64_t>(frames.size());
      if (closing_ && frames_.empty() && samples_.empty()) {
        lock.unlock();
        writer_->finish();
        return;
      }
    } catch (const std::exception& e) {
      if (!lock.owns_lock()) lock.lock();
      counts_.error = e.what();
      if (closing_) return;
    }
  }
}

void BackgroundRecordingWriter::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    finished_ = true;
    closing_ = true;
  }
  wake_.notify_all();
  worker_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!counts_.error.empty()) throw RecordingError("recording " + dir_ + ": " + counts_.error);
}

BackgroundRecordingCounts BackgroundRecordingWriter::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

}  // namespace vantage
