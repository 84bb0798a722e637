// The source of the open site as the tool shows it: the runner on its worker thread and its
// playback (play, pause, step, seek, speed), the frame shown with the sensor samples around
// it, the simulator's truth and the manual head. Never blocks the frame loop.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/authoring/project_file.h"
#include "core/io/source_runner.h"
#include "core/sim/head_pose_provider.h"
#include "core/site/site.h"

namespace vantage {

struct SourceFeedOptions {
  double sensorHistorySec = 10.0;     // samples kept for lookups at the displayed frame
  bool startPaused = false;           // the source starts paused (tests step it)
  bool paced = true;                  // false: frames as fast as the source gives them
  std::string allowedCameraPipeline;  // a live camera that may be this pipeline or URL
  // The simulator renders its colour view too (SimulatorOptions::renderColour), for the
  // image view; recordings and live cameras give colour when they have it either way.
  bool colour = true;
};

// The simulated sensor's true mounting while a simulator runs.
struct SimulatorTruth {
  Mat3 R_VS = Mat3::Identity();
  double thetaTWDeg = 0.0;
  double thetaSVDeg = 0.0;
};

// What a newly shown frame brought.
struct FeedStep {
  std::vector<SensorSample> newSamples;  // since the previous frame, ascending
  bool wentBack = false;                 // time went back (a seek back, a recording's loop)
};

// Panoramas stay loaded across source restarts and opens (switching the head, seeking).
struct PanoramaCache;
std::shared_ptr<PanoramaCache> makePanoramaCache();

class SourceFeed {
 public:
  // Starts the source at once. basePath: what the settings' relative paths resolve against.
  SourceFeed(const SourceSettings& settings, std::string basePath, const Site& site,
             const SourceFeedOptions& options, std::shared_ptr<PanoramaCache> panoramas);
  ~SourceFeed();
  SourceFeed(const SourceFeed&) = delete;
  SourceFeed& operator=(const SourceFeed&) = delete;

  // Restarts with new settings (the shown frame and the sensor history start again).
  void restart(const SourceSettings& settings, const Site& site);
  // The same, going on at the shown frame's index with playback paused or playing as now
  // (the same moment seen through another camera, panorama or sensor).
  void restartAtFrame(const SourceSettings& settings, const Site& site);
  // The camera the source runs with (the site's when it was started).
  const CameraIntrinsics& camera() const { return camera_; }
  // Switches the simulated head between scripted and manual, keeping the frame and the
  // paused state; a manual head starts at startR_VW (where the head is now).
  void switchHead(bool manual, const Site& site, const Mat3& startR_VW);
  const SourceSettings& settings() const { return settings_; }

  // Takes the newest frame when there is one (never blocks long).
  std::optional<FeedStep> takeNewest();
  // Blocks until the worker has produced a newer frame; nullopt when the source ended or
  // failed. For tests and command-line drivers only.
  std::optional<FeedStep> waitNewest();

  // --- playback
  void togglePlay();
  void play();
  void pause();
  bool paused() const;
  void stepOne();               // pauses and shows the next frame
  void seek(int64_t frame);     // the next frame shown is `frame`; paused stays paused
  void setSpeed(double speed);  // clamped to [0.05, 16]
  double speed() const;
  int64_t frameCount() const;  // 0 for a live source
  bool ready() const;          // the source has been built
  std::string error() const;   // why the source stopped, "" while it runs
  // What a live camera + sensor source has taken in (drops and why); nullopt for others.
  std::optional<LiveSourceStatus> liveStatus() const;
  // What the source found suspect when it was opened (a recording's warnings), each once.
  std::vector<std::string> takeWarnings();

  // --- the shown frame
  bool hasFrame() const { return frame_.serial > 0; }
  const cv::Mat& frameImage() const { return frame_.step.image; }  // empty before the first
  // The shown frame in colour (CV_8UC3 BGR) when the source has it, else empty.
  const cv::Mat& frameColour() const { return frame_.step.colour; }
  // What the image view shows: the colour frame when `colour` is asked for and there is
  // one, else the grey frame the matcher sees.
  const cv::Mat& frameForView(bool colour) const {
    return colour && !frameColour().empty() ? frameColour() : frameImage();
  }
  int64_t frameIndex() const { return frame_.step.frameIndex; }
  int64_t frameTNs() const { return frame_.step.frameTNs; }
  uint64_t frameSerial() const { return frame_.serial; }
  // The true R_VW of the shown frame when the source knows it.
  std::optional<Mat3> frameTruthR_VW() const;
  // Sensor output R_ST at the shown frame (interpolated), when there are samples.
  std::optional<Mat3> sensorAtFrame() const;
  // The samples kept around the shown frame, ascending.
  const std::vector<SensorSample>& sensorHistory() const { return historyView_; }
  int64_t sensorSamplesReceived() const { return samplesReceived_; }

  // --- the simulated head
  bool manualHead() const;
  // Turns the manual head (no-op with a scripted head or another source); roll positive
  // tilts it to the left (docs/conventions.md).
  void turnHead(double dAzimuthDeg, double dPitchDeg, double dRollDeg = 0.0);
  // Turns it so that the scene follows a drag of deltaPx image pixels (right drag).
  void dragHead(const Vec2& deltaPx);
  // The simulated sensor's true mounting while a simulator runs; nullopt otherwise.
  std::optional<SimulatorTruth> simulatorTruth() const;

 private:
  struct TruthSlot;
  void start(const Site& site);
  std::optional<FeedStep> accept(RunnerFrame frame);

  SourceFeedOptions options_;
  SourceSettings settings_;
  std::string basePath_;
  CameraIntrinsics camera_;
  std::shared_ptr<PanoramaCache> panoramas_;
  std::shared_ptr<ManualHeadPose> manualHead_;
  std::shared_ptr<TruthSlot> truth_;  // written by the worker when it builds a simulator
  struct WarningSlot;
  std::shared_ptr<WarningSlot> warnings_;  // written by the worker when it opens the source
  std::unique_ptr<SourceRunner> runner_;
  RunnerFrame frame_;
  std::optional<int64_t> seekingTo_;  // restartAtFrame's frame until one is shown
  std::deque<SensorSample> history_;
  std::vector<SensorSample> historyView_;  // history_ as a vector for lookups
  int64_t samplesReceived_ = 0;
};

}  // namespace vantage
