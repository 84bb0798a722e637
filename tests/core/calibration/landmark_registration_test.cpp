// Landmark choice and chained registration on a simulated recording with a known truth:
// a sensor with a large azimuth scale-factor error makes first captures wrong by the error
// the sensor had at their moment; registration in time order must bring them back to the
// calibration's frame.
#include "core/calibration/landmark_registration.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/sensor/sensor_track.h"
#include "core/sim/simulator.h"
#include "tests/core/recording_fixture.h"
#include "tests/core/scene_fixture.h"

namespace vantage {
namespace {

using test::TempDir;

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// How far a landmark's direction is from the true direction of the pixel it was taken at.
double directionErrorDeg(const Landmark& lm, const Simulator& sim) {
  const Vec3 inCamera = lm.captureR_VW * lm.directionC0;
  const Vec3 truth = sim.trueR_VW(lm.captureTNs).transpose() * inCamera;
  return radToDeg(std::acos(std::clamp(truth.normalized().dot(lm.directionC0), -1.0, 1.0)));
}

TEST(LandmarkRegistration, RecapturesDriftedLandmarksAtTheCorrectedOrientation) {
  SimulatorOptions o;
  o.panorama = test::cityPanorama();
  o.durationSec = 40.0;
  o.seed = 3;
  o.head.initialAzimuthDeg = 30.0;
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.latencyMs = 0.0;
  o.sensor.driftDegPerHour = 0.0;
  o.sensor.scaleFactor = 0.01;  // 1 deg per 100 deg turned
  Simulator sim(o);
  TempDir dir;
  const std::string recDir = (dir / "rec").string();
  {
    RecordingWriter writer(recDir, sim.recordingMeta(FrameStorage::kMjpgAvi));
    SourceStep step;
    while (sim.next(step)) writer.add(step);
    writer.finish();
  }
  const Recording rec = Recording::open(recDir);

  // The true calibration, made from the hold (frame 45).
  Site site;
  site.camera = o.camera;
  const Mat3 R_ST0 = toMatrix(*sensorAt(rec.sensor(), rec.frameTimesNs()[45]));
  site.calibration =
      SensorCalibration::fromAlignment(o.head.initialAzimuthDeg, R_ST0, sim.thetaSVDeg());
  site.calibrationInfo.calibrated = true;

  const PinholeCamera camera(site.camera);
  LandmarkSelectorOptions selector;
  selector.count = 8;
  std::vector<LandmarkCandidate> candidates;
  FrameReader reader(rec);
  for (int64_t f = 45; f < rec.frameCount(); f += 15) {
    const int64_t tNs = rec.frameTimesNs()[static_cast<size_t>(f)];
    const Mat3 R = site.calibration.viewFromSensor(toMatrix(*sensorAt(rec.sensor(), tNs)));
    auto found = findLandmarkCandidates(reader.read(f), camera, R, f, selector);
    for (auto& c : found) c.landmark.captureTNs = tNs;
    candidates.insert(candidates.end(), found.begin(), found.end());
  }
  const std::vector<LandmarkCandidate> chosen = chooseLandmarks(candidates, selector);
  ASSERT_EQ(static_cast<int>(chosen.size()), selector.count);

  std::vector<double> before, after;
  for (const LandmarkCandidate& c : chosen) before.push_back(directionErrorDeg(c.landmark, sim));
  RegistrationReport report;
  const std::vector<Landmark> registered = registerLandmarksInOrder(site, rec, chosen, 45, &report);
  ASSERT_EQ(registered.size(), chosen.size());
  ASSERT_EQ(report.registeredFlags.size(), chosen.size());
  for (size_t i = 0; i < registered.size(); ++i) {
    if (report.registeredFlags[i]) {
      after.push_back(directionErrorDeg(registered[i], sim));
    } else {  // flagged: its first capture, unchanged
      EXPECT_EQ(registered[i].directionC0, chosen[i].landmark.directionC0);
    }
  }

  EXPECT_EQ(report.registered + report.failed, selector.count);
  // A landmark never seen again while the correction is current keeps its first capture.
  EXPECT_GE(report.registered, selector.count / 2);
  EXPECT_GT(report.helpers, 0);
  // The first captures carry the scale-factor error of their moment; the registered ones
  // agree with the calibration to a few hundredths of a degree
  // (measured: 1.2-4.0 deg before, 0.01-0.09 deg after, 5-6 of 8 registered).
  EXPECT_GT(medianOf(before), 1.0);
  EXPECT_LT(medianOf(after), 0.1);
  EXPECT_LT(medianOf(after), medianOf(before) / 10);
}

TEST(LandmarkSelector, CoversTheHorizonBeforeTakingTheStrongest) {
  // Strong candidates crowd one quarter of the horizon; weak ones are spread all around.
  auto candidate = [](double azimuthDeg, double score) {
    LandmarkCandidate c;
    const double a = degToRad(azimuthDeg);
    c.landmark.directionC0 = Vec3(-std::sin(a), 0.0, -std::cos(a));
    c.score = score;
    return c;
  };
  std::vector<LandmarkCandidate> candidates;
  for (int i = 0; i < 40; ++i) candidates.push_back(candidate(-90.0 + 2.0 * i, 1000.0 + i));
  for (int i = 0; i < 12; ++i) candidates.push_back(candidate(-175.0 + 30.0 * i, 1.0));
  LandmarkSelectorOptions options;
  options.count = 10;
  const std::vector<LandmarkCandidate> chosen = chooseLandmarks(candidates, options);
  ASSERT_EQ(chosen.size(), 10u);
  std::vector<bool> sector(10, false);
  for (const LandmarkCandidate& c : chosen)
    sector[std::min(
        9, static_cast<int>((directionAzimuthDeg(c.landmark.directionC0) + 180.0) / 36.0))] = true;
  EXPECT_EQ(std::count(sector.begin(), sector.end(), true), 10);
  // Where several candidates share a sector, the strongest wins.
  const auto strongest = std::max_element(chosen.begin(), chosen.end(),
                                          [](auto& a, auto& b) { return a.score < b.score; });
  EXPECT_GE(strongest->score, 1000.0);
}

}  // namespace
}  // namespace vantage
