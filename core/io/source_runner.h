// Runs a Source on a worker thread, so that a frame loop never waits on rendering, decoding
// or a camera: paced playback at the source's fps times a speed, pause, single steps and
// seeks, and the newest frame handed over (frames the taker was too slow for are dropped,
// their sensor samples are not).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/io/live_source.h"
#include "core/sensor/source.h"

namespace vantage {

struct SourceRunnerOptions {
  bool startPaused = false;
  double speed = 1.0;  // playback speed: frames at fps * speed (recordings, simulator)
  bool paced = true;   // false: as fast as the source delivers (live sources pace themselves)
  bool loop = false;   // at the end of a bounded source, seek back to frame 0
};

// What the taker gets: the newest step, and every sensor sample since the previous take.
struct RunnerFrame {
  SourceStep step;
  std::vector<SensorSample> sensor;  // ascending; includes those of dropped frames
  uint64_t serial = 0;               // increases by one per frame produced
};

class SourceRunner {
 public:
  // Builds the source on the worker thread (a simulator loads its panorama there); a throw
  // from the factory or from the source is kept in error() and stops the runner.
  using Factory = std::function<std::unique_ptr<Source>()>;
  explicit SourceRunner(Factory factory, const SourceRunnerOptions& options = {});
  ~SourceRunner();  // stops and joins the worker
  SourceRunner(const SourceRunner&) = delete;
  SourceRunner& operator=(const SourceRunner&) = delete;

  void play();
  void pause();
  bool paused() const;
  void step();                  // one frame, while paused
  void seek(int64_t frame);     // next frame shown is `frame`; paused stays paused
  void setSpeed(double speed);  // clamped to [0.05, 16]
  double speed() const;

  // The newest frame when there is one the caller has not taken yet; never blocks long.
  bool takeNewest(RunnerFrame& out);
  // Blocks until a frame newer than `afterSerial` is taken, an error or the end; for tests
  // and command-line tools, never for a frame loop.
  bool waitNewest(RunnerFrame& out, uint64_t afterSerial);

  bool ready() const;     // the source has been built
  bool finished() const;  // a bounded source reached its end (and does not loop)
  std::string error() const;
  // Valid once ready(): what the source is.
  CameraIntrinsics camera() const;
  double fps() const;
  int64_t frameCount() const;
  int64_t lastFrameIndex() const;  // of the newest frame produced, -1 before the first
  // What a live source (openLiveSource) has taken in, as of its newest step; nullopt for
  // other sources and before the source is built.
  std::optional<LiveSourceStatus> liveStatus() const;

 private:
  void run(Factory factory);

  SourceRunnerOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;      // the worker waits on it (pause, pacing)
  std::condition_variable produced_;  // waitNewest waits on it
  bool stop_ = false;
  bool paused_ = false;
  int stepsRequested_ = 0;
  int64_t seekTo_ = -1;
  double speed_ = 1.0;
  bool ready_ = false, finished_ = false;
  std::string error_;
  CameraIntrinsics camera_;
  double fps_ = 0.0;
  int64_t frameCount_ = 0;
  int64_t lastFrameIndex_ = -1;
  std::optional<LiveSourceStatus> liveStatus_;

  RunnerFrame newest_;
  uint64_t takenSerial_ = 0;
  std::vector<SensorSample> pendingSensor_;
  std::thread worker_;
};

}  // namespace vantage
