#include "core/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/sensor/sensor_calibration.h"

namespace vantage {
namespace {

const char* const kCity = VANTAGE_DATA_DIR "/city.exr";

std::shared_ptr<const Panorama> city() {
  static const auto panorama = std::make_shared<const Panorama>(Panorama::load(kCity));
  return panorama;
}

SimulatorOptions shortRun(double durationSec) {
  SimulatorOptions o;
  o.panorama = city();
  o.durationSec = durationSec;
  o.seed = 17;
  return o;
}

// A small camera for the tests that look at image statistics only, and a tiny one for those
// that look at the sensor only (rendering dominates the time under the sanitizers).
CameraIntrinsics smallCamera() { return CameraIntrinsics::fromFov(160, 120, 51.0); }
CameraIntrinsics tinyCamera() { return CameraIntrinsics::fromFov(32, 24, 51.0); }

// Runs a simulator to its end, keeping every step.
std::vector<SourceStep> runAll(Simulator& sim) {
  std::vector<SourceStep> steps;
  SourceStep step;
  while (sim.next(step)) {
    steps.push_back(step);
    step.image = cv::Mat();  // keep the frame: do not let the simulator reuse it
  }
  return steps;
}

SensorModelOptions perfectSensorWithDrift(double driftDegPerHour, double latencyMs) {
  SensorModelOptions o;
  o.latencyMs = latencyMs;
  o.driftDegPerHour = driftDegPerHour;
  o.biasRandomWalkDegPerHourPerSqrtHour = 0;
  o.angleRandomWalkDegPerSqrtHour = 0;
  o.scaleFactor = 0;
  o.tiltErrorDeg = 0;
  o.noiseDeg = 0;
  return o;
}

TEST(Simulator, ShortRunHasFramesSensorSamplesAndTruth) {
  SimulatorOptions o = shortRun(2.0);
  Simulator sim(o);
  EXPECT_EQ(sim.frameCount(), 60);
  EXPECT_DOUBLE_EQ(sim.fps(), 30.0);
  EXPECT_EQ(sim.camera().width, 640);
  const std::vector<SourceStep> steps = runAll(sim);
  ASSERT_EQ(steps.size(), 60u);
  int64_t previousFrameT = -1, previousSampleT = -1;
  size_t samples = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    const SourceStep& s = steps[i];
    EXPECT_EQ(s.frameIndex, static_cast<int64_t>(i));
    EXPECT_EQ(s.frameTNs, std::llround(static_cast<double>(i) * 1e9 / 30.0));
    EXPECT_EQ(s.image.type(), CV_8UC1);
    EXPECT_EQ(s.image.cols, 640);
    EXPECT_EQ(s.image.rows, 480);
    ASSERT_TRUE(s.truth.has_value());
    EXPECT_EQ(s.truth->tNs, s.frameTNs);
    EXPECT_LT(rotationAngleDeg(toMatrix(s.truth->R_VW), sim.trueR_VW(s.frameTNs)), 1e-9);
    // 250 Hz samples, those of (previous frame, this frame].
    EXPECT_GE(s.sensor.size(), i == 0 ? 1u : 8u);
    EXPECT_LE(s.sensor.size(), 9u);
    for (const SensorSample& x : s.sensor) {
      EXPECT_GT(x.tNs, previousFrameT);
      EXPECT_LE(x.tNs, s.frameTNs);
      if (previousSampleT >= 0) {
        EXPECT_EQ(x.tNs - previousSampleT, 4000000);
      }
      previousSampleT = x.tNs;
      ++samples;
    }
    previousFrameT = s.frameTNs;
  }
  EXPECT_EQ(samples, static_cast<size_t>(steps.back().frameTNs / 4000000 + 1));
  SourceStep after;
  EXPECT_FALSE(sim.next(after));  // the end stays the end
}

TEST(Simulator, FramesShowTheSceneAtTheTrueOrientation) {
  SimulatorOptions o = shortRun(2.0);
  o.imageNoiseSigma = 0;
  Simulator sim(o);
  const PanoramaCamera renderer(city(), o.camera);
  SourceStep step;
  while (sim.next(step)) {
    if (step.frameIndex % 10 != 0) continue;
    const cv::Mat expected = renderer.render(toMatrix(step.truth->R_VW));
    EXPECT_EQ(cv::norm(step.image, expected, cv::NORM_INF), 0.0) << step.frameIndex;
  }
}

TEST(Simulator, TheForwardModelIsConsistentWithTheTruth) {
  // Calibrating from the first sample (taken during the hold at Ry(initial)) with the true
  // thetaSV, eq. (5) reproduces the truth at later samples apart from the drift.
  SimulatorOptions o = shortRun(20.0);
  o.camera = tinyCamera();
  o.head.initialAzimuthDeg = 65.0;
  o.sensor = perfectSensorWithDrift(360.0, 2.0);  // 0.1 deg/s
  o.imageNoiseSigma = 0;
  Simulator sim(o);
  SourceStep step;
  std::optional<SensorCalibration> c;
  int checked = 0;
  const int64_t lag = 2000000;
  while (sim.next(step)) {
    ASSERT_FALSE(step.sensor.empty());
    if (!c) {
      c = SensorCalibration::fromAlignment(o.head.initialAzimuthDeg,
                                           toMatrix(step.sensor.front().R_ST), sim.thetaSVDeg());
      EXPECT_TRUE(c->R_VS().isApprox(sim.R_VS(), 1e-9));
      EXPECT_NEAR(angleDiffDeg(c->thetaTWDeg, sim.thetaTWDeg()), 0.0, 1e-9);
    }
    const SensorSample& s = step.sensor.back();
    const Mat3 estimated = c->viewFromSensor(toMatrix(s.R_ST));
    const Mat3 truth = sim.trueR_VW(s.tNs - lag);
    const double driftDeg = 0.1 * static_cast<double>(s.tNs) * 1e-9;
    // The drift is a rotation about the vertical: estimated = truth Ry(drift).
    EXPECT_LT(rotationAngleDeg(estimated, truth * Ry(driftDeg)), 1e-6) << s.tNs;
    ++checked;
  }
  EXPECT_EQ(checked, 600);
}

TEST(Simulator, DefaultSensorStaysNearTheTruthAfterCalibration) {
  SimulatorOptions o = shortRun(30.0);
  o.camera = tinyCamera();
  Simulator sim(o);
  SourceStep step;
  std::optional<SensorCalibration> c;
  double maxError = 0;
  while (sim.next(step)) {
    if (!c)
      c = SensorCalibration::fromAlignment(o.head.initialAzimuthDeg,
                                           toMatrix(step.sensor.front().R_ST), sim.thetaSVDeg());
    const Mat3 estimated = c->viewFromSensor(toMatrix(step.sensor.back().R_ST));
    maxError = std::max(maxError, rotationAngleDeg(estimated, toMatrix(step.truth->R_VW)));
  }
  // Tilt errors (+-0.5 deg each, slowly varying), the scale factor over a turn (0.36 deg),
  // 2 ms latency at up to 60 deg/s (0.12 deg): under 2 deg in 30 s.
  EXPECT_LT(maxError, 2.0);
  EXPECT_GT(maxError, 0.01);
}

TEST(Simulator, SameSeedSameRunOtherSeedOtherRun) {
  SimulatorOptions o = shortRun(1.0);
  o.camera = smallCamera();
  o.occluders = true;
  o.occluderIntervalSec = 0.5;
  o.exposureDriftPercent = 10;
  o.head.holdSec = 0.2;
  Simulator a(o), b(o);
  o.seed = 18;
  Simulator c(o);
  const auto sa = runAll(a), sb = runAll(b), sc = runAll(c);
  ASSERT_EQ(sa.size(), sb.size());
  int differentImages = 0;
  for (size_t i = 0; i < sa.size(); ++i) {
    EXPECT_EQ(cv::norm(sa[i].image, sb[i].image, cv::NORM_INF), 0.0) << i;
    ASSERT_EQ(sa[i].sensor.size(), sb[i].sensor.size());
    for (size_t k = 0; k < sa[i].sensor.size(); ++k)
      EXPECT_EQ(sa[i].sensor[k].R_ST.coeffs(), sb[i].sensor[k].R_ST.coeffs());
    EXPECT_EQ(sa[i].truth->R_VW.coeffs(), sb[i].truth->R_VW.coeffs());
    differentImages += cv::norm(sa[i].image, sc[i].image, cv::NORM_INF) > 0;
  }
  EXPECT_EQ(differentImages, static_cast<int>(sa.size()));
  EXPECT_FALSE(a.R_VS().isApprox(c.R_VS(), 1e-6));
}

TEST(Simulator, ImageNoiseHasItsSigmaAndChangesEveryFrame) {
  SimulatorOptions o = shortRun(1.0);
  o.camera = smallCamera();
  o.imageNoiseSigma = 3.0;
  o.sensor = perfectSensorWithDrift(0, 0);
  Simulator noisy(o);
  o.imageNoiseSigma = 0;
  Simulator clean(o);
  const auto n = runAll(noisy), c = runAll(clean);
  ASSERT_EQ(n.size(), c.size());
  cv::Mat previousNoise;
  for (size_t i = 0; i < n.size(); i += 5) {
    cv::Mat noise, mask;
    cv::subtract(n[i].image, c[i].image, noise, cv::noArray(), CV_32F);
    // Only where clipping at 0 or 255 cannot bias it.
    cv::inRange(c[i].image, 20, 235, mask);
    cv::Scalar mean, stddev;
    cv::meanStdDev(noise, mean, stddev, mask);
    EXPECT_NEAR(mean[0], 0.0, 0.1) << i;
    EXPECT_NEAR(stddev[0], std::sqrt(9.0 + 1.0 / 12), 0.2) << i;  // rounded to grey levels
    if (!previousNoise.empty()) {
      // Successive frames' noise is uncorrelated.
      cv::Mat product;
      cv::multiply(noise, previousNoise, product);
      EXPECT_LT(std::abs(cv::mean(product, mask)[0]), 0.5) << i;
    }
    previousNoise = noise;
  }
}

TEST(Simulator, OccludersDarkenPartOfSomeFramesAndChangeNothingElse) {
  SimulatorOptions o = shortRun(20.0);
  o.camera = CameraIntrinsics::fromFov(80, 60, 51.0);
  o.imageNoiseSigma = 0;
  Simulator plain(o);
  o.occluders = true;
  o.occluderIntervalSec = 2.0;
  Simulator occluded(o);
  SourceStep a, b;
  int framesWithOccluder = 0;
  while (plain.next(a)) {
    ASSERT_TRUE(occluded.next(b));
    EXPECT_EQ(a.truth->R_VW.coeffs(), b.truth->R_VW.coeffs());
    cv::Mat darker;
    cv::subtract(a.image, b.image, darker);  // saturates: only where b is darker
    const double share = cv::countNonZero(darker > 10) / static_cast<double>(darker.total());
    cv::Mat brighter;
    cv::subtract(b.image, a.image, brighter);
    // An occluder is dark (grey 20-70); anti-aliased edges may brighten a black pixel a bit.
    EXPECT_LT(cv::countNonZero(brighter > 70), 1) << a.frameIndex;
    framesWithOccluder += share > 0.01;
  }
  EXPECT_GT(framesWithOccluder, 10);
  EXPECT_LT(framesWithOccluder, 600);
}

TEST(Simulator, ExposureDriftScalesTheImageWithinItsBound) {
  SimulatorOptions o = shortRun(2.0);
  o.camera = smallCamera();
  o.imageNoiseSigma = 0;
  o.exposurePeriodSec = 1.0;
  Simulator plain(o);
  o.exposureDriftPercent = 20;
  Simulator exposed(o);
  SourceStep a, b;
  double minRatio = 10, maxRatio = 0;
  while (plain.next(a) && exposed.next(b)) {
    cv::Mat mask;
    cv::inRange(a.image, 40, 200, mask);
    const double ratio = cv::mean(b.image, mask)[0] / cv::mean(a.image, mask)[0];
    minRatio = std::min(minRatio, ratio);
    maxRatio = std::max(maxRatio, ratio);
  }
  EXPECT_GE(minRatio, 0.8 - 0.01);
  EXPECT_LE(maxRatio, 1.2 + 0.01);
  EXPECT_GT(maxRatio - minRatio, 0.1);
}

TEST(Simulator, DoesNotOverwriteAFrameTheCallerKeeps) {
  SimulatorOptions o = shortRun(1.0);
  o.camera = smallCamera();
  Simulator sim(o);
  SourceStep step;
  ASSERT_TRUE(sim.next(step));
  const cv::Mat kept = step.image;  // shares the buffer
  const cv::Mat copy = kept.clone();
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(sim.next(step));
  EXPECT_EQ(cv::norm(kept, copy, cv::NORM_INF), 0.0);
  EXPECT_NE(step.image.data, kept.data);
}

// Colour costs nothing when off and changes nothing in the grey frame when on: with noise,
// exposure drift and occluders, frame for frame the same grey pixels; the colour view gets
// the same effects (its grey stays near the grey frame, its noise the same per channel).
TEST(Simulator, ColourOnLeavesTheGreyFrameAsItIs) {
  SimulatorOptions o = shortRun(6.0);
  o.camera = smallCamera();
  o.imageNoiseSigma = 3.0;
  o.exposureDriftPercent = 20;
  o.exposurePeriodSec = 2.0;
  o.occluders = true;
  o.occluderIntervalSec = 1.0;
  Simulator grey(o);
  o.renderColour = true;
  Simulator colour(o);
  EXPECT_FALSE(grey.recordingMeta(FrameStorage::kPngSequence).colourFrames);
  EXPECT_TRUE(colour.recordingMeta(FrameStorage::kPngSequence).colourFrames);
  SourceStep a, b;
  int frames = 0;
  double worstMeanDiff = 0;
  while (grey.next(a)) {
    ASSERT_TRUE(colour.next(b));
    ASSERT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0) << a.frameIndex;
    EXPECT_TRUE(a.colour.empty());
    ASSERT_EQ(b.colour.type(), CV_8UC3);
    ASSERT_EQ(b.colour.size(), b.image.size());
    cv::Mat colourGrey, diff;
    cv::cvtColor(b.colour, colourGrey, cv::COLOR_BGR2GRAY);
    cv::absdiff(colourGrey, b.image, diff);
    worstMeanDiff = std::max(worstMeanDiff, cv::mean(diff)[0]);
    ++frames;
  }
  EXPECT_EQ(frames, 180);
  EXPECT_LT(worstMeanDiff, 4.0);

  // The noise: the same on each channel, as on the grey frame (a clean run against it).
  o = shortRun(0.2);
  o.camera = smallCamera();
  o.renderColour = true;
  o.imageNoiseSigma = 3.0;
  Simulator noisy(o);
  o.imageNoiseSigma = 0;
  Simulator clean(o);
  ASSERT_TRUE(noisy.next(a));
  ASSERT_TRUE(clean.next(b));
  cv::Mat greyNoise, mask;
  cv::subtract(a.image, b.image, greyNoise, cv::noArray(), CV_16S);
  std::vector<cv::Mat> n, c;
  cv::split(a.colour, n);
  cv::split(b.colour, c);
  for (int k = 0; k < 3; ++k) {
    cv::Mat channelNoise;
    cv::subtract(n[k], c[k], channelNoise, cv::noArray(), CV_16S);
    cv::inRange(c[k], 20, 235, mask);  // away from clipping
    cv::Mat greyInRange;
    cv::inRange(b.image, 21, 234, greyInRange);
    cv::bitwise_and(mask, greyInRange, mask);
    EXPECT_EQ(cv::norm(channelNoise, greyNoise, cv::NORM_INF, mask), 0) << k;
  }
}

TEST(Simulator, MetaCarriesTheTruth) {
  SimulatorOptions o = shortRun(1.0);
  o.camera = smallCamera();
  o.panorama.reset();
  o.panoramaPath = kCity;
  o.sensor = sensorProfile("mems");
  Simulator sim(o);
  const RecordingMeta meta = sim.recordingMeta(FrameStorage::kMjpgAvi);
  EXPECT_EQ(meta.source, "simulator");
  EXPECT_DOUBLE_EQ(meta.sensorRateHz, 200.0);
  EXPECT_EQ(meta.storage, FrameStorage::kMjpgAvi);
  ASSERT_TRUE(meta.simulation.has_value());
  EXPECT_EQ(meta.simulation->panorama, "city.exr");
  EXPECT_EQ(meta.simulation->seed, 17u);
  EXPECT_TRUE(meta.simulation->R_VS.isApprox(sim.R_VS()));
  EXPECT_DOUBLE_EQ(meta.simulation->thetaTWDeg, sim.thetaTWDeg());
  EXPECT_EQ(meta.simulation->sensorModel.get().at("profile"), "mems");
  SensorModelOptions back = sensorProfile("fog");
  meta.simulation->sensorModel.get().get_to(back);
  EXPECT_EQ(nlohmann::json(back), nlohmann::json(o.sensor));
  EXPECT_EQ(meta.simulation->headMotion.get(), nlohmann::json(o.head));
}

TEST(Simulator, RefusesBadOptionsAndPanoramas) {
  SimulatorOptions o = shortRun(1.0);
  o.fps = 0;
  EXPECT_NE(o.check().find("fps"), std::string::npos);
  EXPECT_THROW(Simulator{o}, std::invalid_argument);
  o = shortRun(1.0);
  o.sensor.rateHz = -1;
  EXPECT_NE(o.check().find("sensor: rateHz"), std::string::npos);
  o = shortRun(1.0);
  o.camera.fx = 0;
  EXPECT_NE(o.check().find("camera"), std::string::npos);
  o = shortRun(1.0);
  o.panorama.reset();
  EXPECT_NE(o.check().find("panorama"), std::string::npos);
  o.panoramaPath = VANTAGE_DATA_DIR "/no_such_panorama.exr";
  EXPECT_THROW(Simulator{o}, PanoramaError);
}

}  // namespace
}  // namespace vantage
