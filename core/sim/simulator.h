// The simulator (docs/simulator.md): a head camera at the viewing spot rendered from a
// panorama, an orientation sensor with the error model of core/sim/sensor_model.h mounted on
// it, and the operator's head motion of core/sim/head_motion.h, with the exact truth per frame.
// An in-process Source, so the tool and the runtime run on it without files.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/io/recording.h"
#include "core/sensor/camera.h"
#include "core/sensor/panorama.h"
#include "core/sensor/source.h"
#include "core/sim/head_motion.h"
#include "core/sim/head_pose_provider.h"
#include "core/sim/sensor_model.h"

namespace vantage {

struct SimulatorOptions {
  // The scene: a panorama already loaded, or else the file to load (Panorama::load).
  std::shared_ptr<const Panorama> panorama;
  std::string panoramaPath;

  CameraIntrinsics camera = CameraIntrinsics::paperCamera();
  double fps = 30.0;
  double durationSec = 60.0;  // frames at t = i / fps for i in [0, round(durationSec * fps))
  SensorModelOptions sensor = sensorProfile("fog");
  HeadMotionOptions head;
  // When set, this drives the head (e.g. a ManualHeadPose the operator turns) instead of
  // the scripted motion planned from `head`; the sensor model follows it either way.
  std::shared_ptr<const HeadPoseProvider> headPose;
  uint64_t seed = 1;

  // Also render the colour view (SourceStep::colour) when the panorama has colour: for
  // people to look at (the tool). The grey frame is the same either way; off costs nothing.
  bool renderColour = false;

  double imageNoiseSigma = 2.0;  // Gaussian image noise, grey levels (0: none)
  // Slow exposure (gain) drift: the image is scaled by 1 + g(t) with |g| <= this percent,
  // a sum of three sinusoids with periods around exposurePeriodSec (0: none).
  double exposureDriftPercent = 0.0;
  double exposurePeriodSec = 60.0;
  // Passers-by: dark rounded vertical blobs walking across the scene in front of the
  // viewpoint, one every occluderIntervalSec seconds on average (exponential), each taking
  // occluderCrossingSec seconds to cross its path (about 30-90 deg of azimuth).
  bool occluders = false;
  double occluderIntervalSec = 20.0;
  double occluderCrossingSec = 4.0;

  // Empty when valid, else what is wrong (including the sensor's, head's and camera's).
  std::string check() const;
};

// Imaging options of SimulatorOptions as JSON (everything but the panorama, sensor, head).
nlohmann::json imagingJson(const SimulatorOptions& o);

class Simulator : public Source {
 public:
  // Loads the panorama when options.panorama is empty (throws PanoramaError); throws
  // std::invalid_argument when options.check() is not empty.
  explicit Simulator(const SimulatorOptions& options);
  ~Simulator() override;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const CameraIntrinsics& camera() const override { return options_.camera; }
  double fps() const override { return options_.fps; }
  int64_t frameCount() const override { return frameCount_; }
  // Step i: the frame rendered at the true R_VW(t_i), t_i = round(i * 1e9 / fps) ns, the
  // sensor samples stamped in (t_{i-1}, t_i] (step 0: those at t <= 0) and the truth at t_i.
  // step.image (and step.colour) are reused when the caller holds no other reference to
  // them. With options.renderColour the colour view gets the same occluders, exposure gain
  // and noise as the grey one (the same noise on each channel), so it looks alike.
  bool next(SourceStep& step) override;
  // The next step will be frame `index` (its sensor samples those after frame index - 1).
  // The sensor is replayed from the start when going back, so a seek gives the same
  // samples as stepping there.
  bool seek(int64_t index) override;

  const SimulatorOptions& options() const { return options_; }
  const Panorama& panorama() const { return *panorama_; }
  // The scripted motion (planned even when options.headPose drives the head instead).
  const HeadMotion& headMotion() const { return *head_; }
  const HeadPoseProvider& headPose() const { return *headPose_; }
  // The true mounting R_VS and reference azimuth thetaTW of the simulated sensor.
  const Mat3& R_VS() const;
  double thetaTWDeg() const;
  // thetaSV of the true mounting: what the operator must find by hand (paper 5.2).
  double thetaSVDeg() const;
  // The true orientation at any time.
  Mat3 trueR_VW(int64_t tNs) const { return headPose_->R_VW(tNs); }
  int64_t frameTNs(int64_t index) const;

  // What a recording of this run records about its making, and the whole meta.json (colour
  // frames when the run renders colour).
  SimulationInfo simulationInfo() const;
  RecordingMeta recordingMeta(FrameStorage storage) const;

  // Wall time of the last step's rendering (PanoramaCamera::render) and of the whole step.
  double lastRenderMs() const { return lastRenderMs_; }
  double lastStepMs() const { return lastStepMs_; }

 private:
  struct Occluder;
  void drawOccluders(double tS, const Mat3& R_VW, cv::Mat& image) const;
  double gainAt(double tS) const;
  // Adds the noise tile's window at (x0, y0) to each channel of image.
  void addNoise(cv::Mat& image, int x0, int y0) const;
  std::unique_ptr<SimulatedSensor> makeSensor() const;

  SimulatorOptions options_;
  std::shared_ptr<const Panorama> panorama_;
  std::unique_ptr<PanoramaCamera> renderer_;
  std::shared_ptr<const HeadMotion> head_;
  std::shared_ptr<const HeadPoseProvider> headPose_;
  std::unique_ptr<SimulatedSensor> sensor_;
  int64_t frameCount_ = 0;
  int64_t frameIndex_ = 0;

  std::vector<Occluder> occluders_;  // ascending start time
  double gainPhaseRad_[3] = {0, 0, 0};
  double gainOmegaRadPerS_[3] = {0, 0, 0};
  cv::Mat noiseTile_;  // CV_16SC1, twice the image size; each frame adds a random window
  // The same on three channels when rendering colour, split into its positive and negative
  // parts (CV_8UC3): adding one and subtracting the other, both saturating, is exactly
  // saturate(pixel + noise) (one of the two is 0), at SIMD speed.
  cv::Mat noiseUpColour_, noiseDownColour_;
  SimRandom noiseOffsets_;

  double lastRenderMs_ = 0.0;
  double lastStepMs_ = 0.0;
};

}  // namespace vantage
