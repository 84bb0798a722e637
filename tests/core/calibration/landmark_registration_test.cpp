// Landmark choice, chained registration and the adjustment that follows it, on a simulated
// recording with a known truth: a sensor with a large azimuth scale-factor error makes first
// captures wrong by the error the sensor had at their moment; registration in time order
// must bring them back to the calibration's frame, and the adjustment must bring back
// landmarks registered off (as a tilt error of the moment leaves them) without moving the
// good ones. The registration and the adjustment share one recording (a 40 s replay is the
// expensive part of both).
#include "core/calibration/landmark_registration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <optional>

#include "core/calibration/landmark_adjustment.h"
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

// The true direction of the feature a landmark's template shows.
Vec3 trueDirection(const Landmark& lm, const Simulator& sim) {
  return (sim.trueR_VW(lm.captureTNs).transpose() * (lm.captureR_VW * lm.directionC0)).normalized();
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

// How far a landmark's direction is from the true direction of the pixel it was taken at.
double directionErrorDeg(const Landmark& lm, const Simulator& sim) {
  return angleDeg(trueDirection(lm, sim), lm.directionC0);
}

// A 40 s simulated recording, its true calibration, eight chosen landmarks and their chained
// registration, made once for the tests below.
struct RegisteredChain {
  SimulatorOptions options;
  std::unique_ptr<Simulator> sim;
  TempDir dir;
  std::optional<Recording> rec;
  Site site;
  std::vector<LandmarkCandidate> chosen;
  std::vector<Landmark> registered;
  RegistrationReport report;
  int count = 8;
};

class ChainedRegistration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    chain_ = std::make_unique<RegisteredChain>();
    RegisteredChain& c = *chain_;
    SimulatorOptions& o = c.options;
    o.panorama = test::cityPanorama();
    o.durationSec = 40.0;
    o.seed = 3;
    o.head.initialAzimuthDeg = 30.0;
    o.sensor.tiltErrorDeg = 0.0;
    o.sensor.latencyMs = 0.0;
    o.sensor.driftDegPerHour = 0.0;
    o.sensor.scaleFactor = 0.01;  // 1 deg per 100 deg turned
    c.sim = std::make_unique<Simulator>(o);
    const std::string recDir = (c.dir / "rec").string();
    {
      RecordingWriter writer(recDir, c.sim->recordingMeta(FrameStorage::kMjpgAvi));
      SourceStep step;
      while (c.sim->next(step)) writer.add(step);
      writer.finish();
    }
    c.rec = Recording::open(recDir);
    const Recording& rec = *c.rec;

    // The true calibration, made from the hold (frame 45).
    c.site.camera = o.camera;
    const Mat3 R_ST0 = toMatrix(*sensorAt(rec.sensor(), rec.frameTimesNs()[45]));
    c.site.calibration =
        SensorCalibration::fromAlignment(o.head.initialAzimuthDeg, R_ST0, c.sim->thetaSVDeg());
    c.site.calibrationInfo.calibrated = true;

    const PinholeCamera camera(c.site.camera);
    LandmarkSelectorOptions selector;
    selector.count = c.count;
    std::vector<LandmarkCandidate> candidates;
    FrameReader reader(rec);
    for (int64_t f = 45; f < rec.frameCount(); f += 15) {
      const int64_t tNs = rec.frameTimesNs()[static_cast<size_t>(f)];
      const Mat3 R = c.site.calibration.viewFromSensor(toMatrix(*sensorAt(rec.sensor(), tNs)));
      auto found = findLandmarkCandidates(reader.read(f), camera, R, f, selector);
      for (auto& cand : found) cand.landmark.captureTNs = tNs;
      candidates.insert(candidates.end(), found.begin(), found.end());
    }
    c.chosen = chooseLandmarks(candidates, selector);
    for (size_t i = 0; i < c.chosen.size(); ++i) c.chosen[i].landmark.id = static_cast<int>(i);
    c.registered = registerLandmarksInOrder(c.site, rec, c.chosen, 45, &c.report);
  }
  static void TearDownTestSuite() { chain_.reset(); }

  static std::unique_ptr<RegisteredChain> chain_;
};
std::unique_ptr<RegisteredChain> ChainedRegistration::chain_;

TEST_F(ChainedRegistration, RecapturesDriftedLandmarksAtTheCorrectedOrientation) {
  const RegisteredChain& c = *chain_;
  ASSERT_EQ(static_cast<int>(c.chosen.size()), c.count);
  const std::vector<Landmark>& registered = c.registered;
  const RegistrationReport& report = c.report;
  ASSERT_EQ(registered.size(), c.chosen.size());
  ASSERT_EQ(report.registeredFlags.size(), c.chosen.size());
  std::vector<double> before, after;
  for (const LandmarkCandidate& cand : c.chosen)
    before.push_back(directionErrorDeg(cand.landmark, *c.sim));
  for (size_t i = 0; i < registered.size(); ++i) {
    if (report.registeredFlags[i]) {
      after.push_back(directionErrorDeg(registered[i], *c.sim));
    } else {  // flagged: its first capture, unchanged
      EXPECT_EQ(registered[i].directionC0, c.chosen[i].landmark.directionC0);
    }
  }

  EXPECT_EQ(report.registered + report.failed, c.count);
  // A landmark never seen again while the correction is current keeps its first capture.
  EXPECT_GE(report.registered, c.count / 2);
  EXPECT_GT(report.helpers, 0);
  EXPECT_EQ(static_cast<int>(report.helperLandmarks.size()), report.helpers);
  // The first captures carry the scale-factor error of their moment; the registered ones
  // agree with the calibration to a few hundredths of a degree
  // (measured: 1.2-4.0 deg before, 0.01-0.09 deg after, 5-6 of 8 registered).
  EXPECT_GT(medianOf(before), 1.0);
  EXPECT_LT(medianOf(after), 0.1);
  EXPECT_LT(medianOf(after), medianOf(before) / 10);
}

// The landmark as a capture orientation `deg` too low in pitch leaves it: the same pixel,
// its direction raised by `deg`.
Landmark registeredOff(Landmark lm, double deg) {
  const TangentFrame t = *TangentFrame::of(lm.directionC0);
  const Mat3 Q =
      Eigen::AngleAxisd(degToRad(deg), t.d.cross(-t.down).normalized()).toRotationMatrix();
  lm.directionC0 = Q * lm.directionC0;
  lm.captureR_VW = lm.captureR_VW * Q.transpose();
  return lm;
}

TEST_F(ChainedRegistration, AdjustmentBringsBackLandmarksRegisteredOff) {
  const RegisteredChain& c = *chain_;
  std::vector<Landmark> landmarks;
  std::vector<Vec3> truth;
  for (size_t i = 0; i < c.registered.size(); ++i) {
    if (!c.report.registeredFlags[i]) continue;
    landmarks.push_back(c.registered[i]);
    truth.push_back(trueDirection(c.registered[i], *c.sim));
  }
  ASSERT_GE(landmarks.size(), 4u);
  // Three landmarks registered off in elevation by as much as the measured worst ones.
  const std::vector<double> offDeg = {0.45, -0.35, 0.3};
  for (size_t k = 0; k < offDeg.size(); ++k) {
    landmarks[k] = registeredOff(landmarks[k], offDeg[k]);
    ASSERT_NEAR(angleDeg(landmarks[k].directionC0, truth[k]), std::abs(offDeg[k]), 0.1);
  }

  LandmarkAdjustmentReport report;
  const std::vector<Landmark> adjusted =
      adjustLandmarks(c.site, *c.rec, landmarks, c.report.helperLandmarks, 45,
                      LandmarkAdjustmentOptions{}, &report);
  ASSERT_TRUE(report.ok) << report.why;
  ASSERT_EQ(adjusted.size(), landmarks.size());
  ASSERT_EQ(report.shiftDeg.size(), landmarks.size());
  EXPECT_GT(report.frames, 500);  // every second frame of 40 s from the calibration on
  EXPECT_GT(report.observations, report.frames);
  EXPECT_LT(report.rmsAfterPx, 1.0);
  for (size_t k = 0; k < adjusted.size(); ++k) {
    EXPECT_EQ(adjusted[k].id, landmarks[k].id);
    const double errorDeg = angleDeg(adjusted[k].directionC0, truth[k]);
    // measured: 0.48, 0.33, 0.32 deg off before, 0.05, 0.04, 0.02 after; the good one
    // 0.015 before, 0.009 after
    EXPECT_LT(errorDeg, 0.1) << "landmark " << adjusted[k].id;
    if (k < offDeg.size()) {
      EXPECT_GT(report.shiftDeg[k], std::abs(offDeg[k]) - 0.1);
    }
  }
}

TEST_F(ChainedRegistration, AdjustmentRecoversThetaSV) {
  // The site's theta_SV 1 deg off (theta_TW moved with it by eq. 11, so the calibration view
  // stays exact): its error shows as roll growing with the pitch, which the frames observe.
  const RegisteredChain& c = *chain_;
  const double trueThetaSVDeg = c.sim->thetaSVDeg();
  Site site = c.site;
  site.calibration.setThetaSV(trueThetaSVDeg + 1.0);
  std::vector<Landmark> landmarks;
  for (size_t i = 0; i < c.registered.size(); ++i)
    if (c.report.registeredFlags[i]) landmarks.push_back(c.registered[i]);
  LandmarkAdjustmentOptions options;
  options.estimateThetaSV = true;
  options.thetaSVMaxSigmaDeg = 1.0;
  LandmarkAdjustmentReport report;
  adjustLandmarks(site, *c.rec, landmarks, c.report.helperLandmarks, 45, options, &report);
  ASSERT_TRUE(report.ok) << report.why;
  ASSERT_TRUE(report.thetaSVEstimated) << report.thetaSVNote;
  // measured: 1 deg off before, 0.16 deg after with a std of 0.56 deg (40 s and a pitch of
  // +-15 deg see it weakly; the 120 s authoring recordings of docs/results.md give 0.11 deg)
  EXPECT_NEAR(report.thetaSVDeg, trueThetaSVDeg, 0.3);
  EXPECT_GT(report.thetaSVSigmaDeg, 0.0);
  EXPECT_LT(report.thetaSVSigmaDeg, 1.0);

  // Seen less sharply than asked (the default 0.25 deg): kept, the landmarks solved without.
  options.thetaSVMaxSigmaDeg = 0.25;
  const std::vector<Landmark> kept =
      adjustLandmarks(site, *c.rec, landmarks, c.report.helperLandmarks, 45, options, &report);
  ASSERT_TRUE(report.ok) << report.why;
  EXPECT_FALSE(report.thetaSVEstimated);
  EXPECT_NE(report.thetaSVNote.find("theta_SV kept"), std::string::npos) << report.thetaSVNote;
  EXPECT_EQ(kept.size(), landmarks.size());

  // With landmarks of its own the site's theta_SV is what they were captured at: refused.
  site.landmarks = {landmarks.back()};
  landmarks.pop_back();
  adjustLandmarks(site, *c.rec, landmarks, {}, 45, options, &report);
  EXPECT_FALSE(report.ok);
  EXPECT_NE(report.why.find("theta_SV cannot be adjusted"), std::string::npos) << report.why;
}

TEST_F(ChainedRegistration, AdjustmentRefusesWhatItCannotSolve) {
  const RegisteredChain& c = *chain_;
  LandmarkAdjustmentReport report;
  std::vector<Landmark> none;
  EXPECT_TRUE(adjustLandmarks(c.site, *c.rec, none, {}, 45, {}, &report).empty());
  EXPECT_FALSE(report.ok);
  EXPECT_NE(report.why.find("no landmark"), std::string::npos) << report.why;

  const std::vector<Landmark> one = {c.registered.front()};
  EXPECT_EQ(
      adjustLandmarks(c.site, *c.rec, one, {}, c.rec->frameCount(), {}, &report)[0].directionC0,
      one[0].directionC0);
  EXPECT_FALSE(report.ok);
  EXPECT_NE(report.why.find("not in the recording"), std::string::npos) << report.why;

  const std::vector<Landmark> twice = {c.registered[0], c.registered[0]};
  adjustLandmarks(c.site, *c.rec, twice, {}, 45, {}, &report);
  EXPECT_FALSE(report.ok);
  EXPECT_NE(report.why.find("two landmarks have the id"), std::string::npos) << report.why;

  Site withIt = c.site;
  withIt.landmarks = one;
  adjustLandmarks(withIt, *c.rec, one, {}, 45, {}, &report);
  EXPECT_FALSE(report.ok);
  EXPECT_NE(report.why.find("in the site already"), std::string::npos) << report.why;

  LandmarkAdjustmentOptions bad;
  bad.rejectPx = bad.huberPx / 2;
  adjustLandmarks(c.site, *c.rec, one, {}, 45, bad, &report);
  EXPECT_FALSE(report.ok);
  EXPECT_NE(report.why.find("invalid adjustment options"), std::string::npos) << report.why;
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
