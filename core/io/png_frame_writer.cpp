#include "core/io/png_frame_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

#include "core/io/recording.h"

namespace vantage {

namespace fs = std::filesystem;

int defaultPngThreads() {
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 2 : static_cast<int>(std::min(cores, 4u));
}

PngFrameWriter::PngFrameWriter(fs::path folder, int threads) : folder_(std::move(folder)) {
  maxQueued_ = 2 * static_cast<size_t>(std::max(threads, 0));
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { run(); });
}

PngFrameWriter::~PngFrameWriter() {
  try {
    finish();
  } catch (...) {
  }
}

void PngFrameWriter::throwIfFailed() const {
  if (!error_.empty()) throw RecordingError(error_);
}

void PngFrameWriter::write(const std::string& name, const cv::Mat& image) {
  if (threads_.empty()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      throwIfFailed();
    }
    try {
      encode({name, image});
    } catch (const RecordingError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      throw;
    }
    return;
  }
  Job job{name, image.clone()};  // the caller may reuse its image at once
  std::unique_lock<std::mutex> lock(mutex_);
  room_.wait(lock, [this] { return queue_.size() < maxQueued_ || !error_.empty() || closing_; });
  throwIfFailed();
  if (closing_) throw RecordingError("PngFrameWriter: write after finish()");
  queue_.push_back(std::move(job));
  lock.unlock();
  wake_.notify_one();
}

void PngFrameWriter::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  throwIfFailed();
}

void PngFrameWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
    if (queue_.empty()) return;  // closing, nothing left
    Job job = std::move(queue_.front());
    queue_.pop_front();
    if (!error_.empty()) continue;  // one failure stops the writing; drain what is queued
    lock.unlock();
    room_.notify_one();
    std::string failure;
    try {
      encode(job);
    } catch (const RecordingError& e) {
      failure = e.what();
    }
    lock.lock();
    if (!failure.empty() && error_.empty()) {
      error_ = failure;
      room_.notify_all();  // a caller waiting for room learns of it
    }
  }
}

void PngFrameWriter::encode(const Job& job) const {
  const fs::path dest = folder_ / job.name;
  const fs::path tmp = folder_ / ("tmp-" + job.name);
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(".png", job.image, bytes))
      throw RecordingError(tmp.string() + ": cannot encode the frame as PNG");
  } catch (const cv::Exception& e) {
    throw RecordingError(tmp.string() + ": cannot encode the frame as PNG: " + e.what());
  }
  std::FILE* file = std::fopen(tmp.c_str(), "wb");
  if (!file)
    throw RecordingError(tmp.string() + ": cannot create: " +
                         std::error_code(errno, std::generic_category()).message());
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  const int writeErrno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed)
    throw RecordingError(
        tmp.string() + ": cannot write: " +
        std::error_code(written ? errno : writeErrno, std::generic_category()).message() +
        " (disk full?)");
  std::error_code ec;
  fs::rename(tmp, dest, ec);
  if (ec)
    throw RecordingError(dest.string() + ": cannot rename from " + tmp.filename().string() + ": " +
                         ec.message());
}

}  // namespace vantage
