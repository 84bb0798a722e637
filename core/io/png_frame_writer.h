// A recording's PNG frames written on a few threads (docs/recording-format.md, "Writing"):
// PNG encoding is nearly all the cost of writing a recording, and one frame's encoding does
// not depend on another's, so the frames are encoded side by side while the caller goes on.
// The files are the ones a single thread writes, byte for byte.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <vector>

namespace vantage {

// Encoder threads when none are asked for: one per core, at most 4 (more gain nothing on
// frames of a camera's size).
int defaultPngThreads();

// Writes `folder/NAME` for each frame handed to write(): encoded with OpenCV's default PNG
// settings (SUB filter, zlib level 1, run-length strategy: measured the fastest, see
// bench/bench_recording.cpp), written as `folder/tmp-NAME` and renamed, so a file with its
// final name is whole. While writing, frames may appear out of order; after finish() all are
// there. Failures throw RecordingError (core/io/recording.h) naming the file, from the
// write() or finish() after the one that failed; the first failure stays, later frames are
// not written.
class PngFrameWriter {
 public:
  // threads 0: write() encodes in its caller and returns when the file is there.
  PngFrameWriter(std::filesystem::path folder, int threads);
  ~PngFrameWriter();  // writes what is queued, reports nothing
  PngFrameWriter(const PngFrameWriter&) = delete;
  PngFrameWriter& operator=(const PngFrameWriter&) = delete;

  // Copies the image; waits while 2 frames per thread are queued, so memory stays bounded.
  void write(const std::string& name, const cv::Mat& image);
  // Waits until every frame is on disk (or one failed); then throws the first failure.
  void finish();

 private:
  struct Job {
    std::string name;
    cv::Mat image;
  };
  void run();
  void encode(const Job& job) const;  // throws RecordingError
  void throwIfFailed() const;         // with mutex_ held

  std::filesystem::path folder_;
  size_t maxQueued_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable wake_, room_;
  std::deque<Job> queue_;
  bool closing_ = false;
  std::string error_;  // the first failure, "" while all is well
  std::vector<std::thread> threads_;
};

}  // namespace vantage
