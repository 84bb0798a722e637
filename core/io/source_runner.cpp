#include "core/io/source_runner.h"

#include <algorithm>
#include <chrono>
#include <exception>

namespace vantage {

using Clock = std::chrono::steady_clock;

SourceRunner::SourceRunner(Factory factory, const SourceRunnerOptions& options)
    : options_(options),
      paused_(options.startPaused),
      speed_(std::clamp(options.speed, 0.05, 16.0)) {
  worker_ = std::thread([this, f = std::move(factory)]() mutable { run(std::move(f)); });
}

SourceRunner::~SourceRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  produced_.notify_all();
  worker_.join();
}

void SourceRunner::play() {
  std::lock_guard<std::mutex> lock(mutex_);
  paused_ = false;
  wake_.notify_all();
}

void SourceRunner::pause() {
  std::lock_guard<std::mutex> lock(mutex_);
  paused_ = true;
}

bool SourceRunner::paused() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return paused_;
}

void SourceRunner::step() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++stepsRequested_;
  wake_.notify_all();
}

void SourceRunner::seek(int64_t frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  seekTo_ = std::max<int64_t>(0, frame);
  finished_ = false;
  wake_.notify_all();
}

void SourceRunner::setSpeed(double speed) {
  std::lock_guard<std::mutex> lock(mutex_);
  speed_ = std::clamp(speed, 0.05, 16.0);
  wake_.notify_all();
}

double SourceRunner::speed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return speed_;
}

bool SourceRunner::takeNewest(RunnerFrame& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (newest_.serial == takenSerial_) return false;
  out.step.frameIndex = newest_.step.frameIndex;
  out.step.frameTNs = newest_.step.frameTNs;
  out.step.image = newest_.step.image;  // shared: the source renders into a fresh buffer
  out.step.colour = newest_.step.colour;
  out.step.truth = newest_.step.truth;
  out.step.sensor.clear();
  out.sensor.swap(pendingSensor_);
  pendingSensor_.clear();
  out.serial = newest_.serial;
  takenSerial_ = newest_.serial;
  return true;
}

bool SourceRunner::waitNewest(RunnerFrame& out, uint64_t afterSerial) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    produced_.wait(lock, [&] {
      return stop_ || !error_.empty() || finished_ || newest_.serial > afterSerial;
    });
    if (newest_.serial <= afterSerial) return false;
  }
  return takeNewest(out);
}

bool SourceRunner::ready() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ready_;
}

bool SourceRunner::finished() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return finished_;
}

std::string SourceRunner::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

CameraIntrinsics SourceRunner::camera() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return camera_;
}

double SourceRunner::fps() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fps_;
}

int64_t SourceRunner::frameCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return frameCount_;
}

int64_t SourceRunner::lastFrameIndex() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lastFrameIndex_;
}

std::optional<LiveSourceStatus> SourceRunner::liveStatus() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return liveStatus_;
}

void SourceRunner::run(Factory factory) {
  std::unique_ptr<Source> source;
  try {
    source = factory();
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = e.what();
    produced_.notify_all();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    camera_ = source->camera();
    fps_ = source->fps();
    frameCount_ = source->frameCount();
    liveStatus_ = liveSourceStatus(*source);
    ready_ = true;
  }

  SourceStep step;
  Clock::time_point due = Clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (seekTo_ >= 0) {
      const int64_t target = seekTo_;
      seekTo_ = -1;
      lock.unlock();
      const bool jumped = source->seek(target);
      lock.lock();
      if (jumped && paused_) ++stepsRequested_;  // show the frame sought
      due = Clock::now();
      continue;
    }
    const bool stepping = paused_ && stepsRequested_ > 0;
    if ((paused_ && !stepping) || finished_) {
      wake_.wait(lock);
      due = Clock::now();
      continue;
    }
    if (options_.paced && !stepping && Clock::now() < due) {
      wake_.wait_until(lock, due);
      continue;
    }
    if (stepping) --stepsRequested_;
    lock.unlock();
    bool more = false;
    std::string problem;
    try {
      more = source->next(step);
      if (!more && options_.loop && source->seek(0)) more = source->next(step);
    } catch (const std::exception& e) {
      problem = e.what();
    }
    // Read outside the lock (the source's counters are its own), published under it.
    std::optional<LiveSourceStatus> live = liveSourceStatus(*source);
    lock.lock();
    liveStatus_ = std::move(live);
    if (!problem.empty()) {
      error_ = problem;
      produced_.notify_all();
      break;
    }
    if (!more) {
      finished_ = true;
      produced_.notify_all();
      continue;
    }
    pendingSensor_.insert(pendingSensor_.end(), step.sensor.begin(), step.sensor.end());
    // A long run of frames nobody took: keep the sensor history bounded (the newest hour
    // of samples is plenty for a taker that comes back).
    constexpr size_t kMaxPendingSamples = 1u << 20;
    if (pendingSensor_.size() > kMaxPendingSamples)
      pendingSensor_.erase(pendingSensor_.begin(),
                           pendingSensor_.end() - static_cast<long>(kMaxPendingSamples));
    newest_.step.frameIndex = step.frameIndex;
    newest_.step.frameTNs = step.frameTNs;
    newest_.step.image = step.image;
    newest_.step.colour = step.colour;
    newest_.step.truth = step.truth;
    ++newest_.serial;
    lastFrameIndex_ = step.frameIndex;
    produced_.notify_all();
    const double period = fps_ > 0 ? 1.0 / (fps_ * speed_) : 0.0;
    due += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
    // Fell far behind (a slow source): restart the pace rather than rushing to catch up.
    if (Clock::now() - due > std::chrono::milliseconds(250)) due = Clock::now();
  }
}

}  // namespace vantage
