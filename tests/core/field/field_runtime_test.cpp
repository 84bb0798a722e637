// The field runtime fed by the in-process simulator, as an application would feed it (a
// sample at a time, a frame at a time), with a site built from the simulator's truth; and
// its refusals of bad input, its fault flags and its prediction.
#include "core/field/field_runtime.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/sim/simulator.h"
#include "tests/core/replay/simulated_site_fixture.h"

namespace vantage {
namespace {

using ::testing::HasSubstr;

SimulatorOptions options(double driftDegPerHour, double seconds = 4.0) {
  SimulatorOptions o;
  o.panorama = test::cityPanorama();
  o.seed = 4;
  o.durationSec = seconds;
  o.head.initialAzimuthDeg = 30.0;
  o.head.holdSec = seconds;  // the head stays on the landmarks the whole run
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.driftDegPerHour = driftDegPerHour;
  return o;
}

double angleTo(const Quat& q, const Mat3& R) { return rotationAngleDeg(toMatrix(q), R); }

TEST(FieldRuntime, CorrectsAFastDriftFedSampleBySample) {
  Simulator sim(options(1800.0));  // 0.5 deg/s: 2 deg after 4 s
  const Site site = test::siteFor(sim);
  FieldRuntime runtime(site, "test.site.json");
  SourceStep step;
  double lastCorrected = 0, lastUncorrected = 0;
  int64_t frames = 0;
  while (sim.next(step)) {
    // Every frame matched, as in a replay: a frame waits for the sample after it, which the
    // next step brings; flushing after the samples and after the frame lets the matcher
    // finish one before the next is handed on (live, the newer one would replace it).
    for (const SensorSample& s : step.sensor)
      ASSERT_EQ(runtime.addSensorSample(s), FieldInput::kTaken);
    runtime.flush();
    ASSERT_EQ(runtime.addFrame(step.frameTNs, step.image), FieldInput::kTaken);
    ++frames;
    runtime.flush();
    const std::optional<FieldPose> pose = runtime.poseAt(step.frameTNs);
    ASSERT_TRUE(pose);
    lastCorrected = angleTo(pose->R_VW, toMatrix(step.truth->R_VW));
    lastUncorrected = angleTo(pose->R_VW_sensor, toMatrix(step.truth->R_VW));
  }
  // The sample after the last frame never comes: it is still waiting.
  const FieldStatus s = runtime.status(*runtime.status(0).newestSampleTNs);
  EXPECT_EQ(s.frames, frames);
  EXPECT_EQ(s.framesProcessed, frames - 1);
  EXPECT_EQ(s.framesDropped, 0);
  EXPECT_GT(s.updates, frames / 2);
  EXPECT_EQ(s.landmarksEnabled, static_cast<int>(site.landmarks.size()));
  EXPECT_GT(s.landmarksUsed, 2);
  ASSERT_TRUE(s.sinceUpdateSec);
  EXPECT_LT(*s.sinceUpdateSec, 0.1);
  EXPECT_EQ(s.faults, 0u) << faultsText(s.faults);
  EXPECT_GT(lastUncorrected, 1.5);  // the drift after 4 s
  EXPECT_LT(lastCorrected, 0.05);   // undone
  EXPECT_NEAR(s.correctionDeg, lastUncorrected, 0.1);
  EXPECT_NEAR(std::abs(s.correction.azimuthDeg), lastUncorrected, 0.1);
}

TEST(FieldRuntime, PredictsWithTheSensorsRateAndHoldsPastTheCap) {
  Simulator sim(options(0.0, 1.0));
  FieldRuntime runtime(test::siteFor(sim, 2), "test.site.json");
  // A body turning at 90 deg/s about the sensor's y axis.
  auto R_ST = [](int64_t t) {
    return Quat(Eigen::AngleAxisd(-degToRad(90.0) * static_cast<double>(t) * 1e-9, Vec3::UnitY()));
  };
  EXPECT_FALSE(runtime.poseAt(0));
  for (int64_t i = 0; i <= 25; ++i) runtime.addSensorSample({i * 4'000'000, R_ST(i * 4'000'000)});
  const int64_t newest = 100'000'000;
  const SensorCalibration& cal = runtime.site().calibration;
  for (const int64_t ahead : {int64_t(0), int64_t(2'000'000), int64_t(30'000'000)}) {
    const FieldPose p = *runtime.poseAt(newest + ahead);
    EXPECT_EQ(p.sensorTNs, newest);
    EXPECT_EQ(p.predictedNs, ahead);
    const Mat3 expected = cal.viewFromSensor(toMatrix(R_ST(newest + ahead)));
    EXPECT_LT(angleTo(p.R_VW_sensor, expected), 1e-6) << ahead;
    EXPECT_LT(angleTo(p.R_VW, expected), 1e-6) << ahead;  // no correction yet
  }
  const FieldPose capped = *runtime.poseAt(newest + 1'000'000'000);
  EXPECT_TRUE(capped.predictionCapped);
  EXPECT_LT(angleTo(capped.R_VW_sensor, cal.viewFromSensor(toMatrix(R_ST(newest + 100'000'000)))),
            1e-6);
  EXPECT_TRUE(capped.faults & kFaultSensorSilent);
  // Between samples: interpolated, not predicted.
  const FieldPose between = *runtime.poseAt(50'000'000 + 2'000'000);
  EXPECT_EQ(between.predictedNs, 0);
  EXPECT_LT(angleTo(between.R_VW_sensor, cal.viewFromSensor(toMatrix(R_ST(52'000'000)))), 1e-6);
}

TEST(FieldRuntime, RefusesBadInputSaysWhyAndFlagsIt) {
  Simulator sim(options(0.0, 1.0));
  FieldRuntime runtime(test::siteFor(sim, 2), "test.site.json");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string why;
  EXPECT_EQ(runtime.addSensorSample({1000, Quat(nan, 0, 0, 0)}, &why), FieldInput::kInvalid);
  EXPECT_EQ(why, "sensor sample at t_ns 1000: the quaternion is not finite");
  EXPECT_EQ(runtime.addSensorSample({1000, Quat(0.9, 0, 0, 0)}, &why), FieldInput::kInvalid);
  EXPECT_EQ(why, "sensor sample at t_ns 1000: quaternion norm 0.9 is not within 0.001 of 1");
  EXPECT_EQ(runtime.addSensorSample({1'000'000'000, Quat(1.0005, 0, 0, 0)}, &why),
            FieldInput::kTaken);  // within the tolerance: normalised
  EXPECT_EQ(runtime.addSensorSample({999, Quat::Identity()}, &why), FieldInput::kOutOfOrder);
  EXPECT_EQ(why,
            "sensor sample at t_ns 999: not after the newest sample's 1000000000 (out of order)");

  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(runtime.addFrame(1'000'000'000, small, &why), FieldInput::kWrongSize);
  EXPECT_EQ(why, "frame at t_ns 1000000000 is 320x240, the site's camera is 640x480");
  EXPECT_EQ(runtime.addFrame(1'000'000'000, cv::Mat(480, 640, CV_8UC3), &why),
            FieldInput::kInvalid);
  EXPECT_THAT(why, HasSubstr("expected 8-bit grey"));
  EXPECT_EQ(runtime.addFrame(1'000'000'000, cv::Mat(), &why), FieldInput::kInvalid);
  const cv::Mat good(480, 640, CV_8UC1, cv::Scalar(100));
  EXPECT_EQ(runtime.addFrame(1'000'000'000, good, &why), FieldInput::kTaken);
  EXPECT_EQ(runtime.addFrame(999'000'000, good, &why), FieldInput::kOutOfOrder);

  FieldStatus s = runtime.status(1'000'000'000);
  EXPECT_EQ(s.samples, 1);
  EXPECT_EQ(s.samplesRefused, 3);
  EXPECT_EQ(s.frames, 1);
  EXPECT_EQ(s.framesRefused, 4);
  EXPECT_THAT(s.lastProblem, HasSubstr("is not after the previous frame's 1000000000"));
  EXPECT_EQ(s.faults, kFaultSensorRejected | kFaultFrameRefused) << faultsText(s.faults);
  // A second on, the refusals are past; with no input the inputs are silent.
  s = runtime.status(3'000'000'000);
  EXPECT_EQ(s.faults, kFaultSensorSilent | kFaultCameraSilent) << faultsText(s.faults);
  runtime.noteRefusedSample("from 127.0.0.1:4000, line 1: garbage");
  EXPECT_TRUE(runtime.status(1'000'000'000).faults & kFaultSensorRejected);
  EXPECT_EQ(runtime.status(1'000'000'000).lastProblem, "from 127.0.0.1:4000, line 1: garbage");
}

TEST(FieldRuntime, FramesWaitForTheSensorAndAreDroppedInItsSilence) {
  Simulator sim(options(0.0, 1.0));
  FieldRuntime runtime(test::siteFor(sim, 2), "test.site.json");
  const cv::Mat frame = [&] {
    SourceStep step;
    sim.next(step);
    return step.image;
  }();
  // Frames before any sample wait, and each one replaces the last.
  runtime.addFrame(10'000'000, frame);
  runtime.addFrame(43'000'000, frame);
  runtime.addSensorSample({40'000'000, Quat::Identity()});  // before the waiting frame
  runtime.flush();
  EXPECT_EQ(runtime.status(40'000'000).framesProcessed, 0);
  runtime.addSensorSample({44'000'000, Quat::Identity()});  // after it: matched now
  runtime.flush();
  FieldStatus s = runtime.status(44'000'000);
  EXPECT_EQ(s.framesProcessed, 1);
  EXPECT_EQ(s.framesDropped, 1);  // the one at 10 ms: no sensor near it
  // The sensor goes silent while frames come: at most 8 wait, the older ones go.
  int64_t sent = 0;
  for (int64_t t = 100'000'000; t < 1'000'000'000; t += 33'000'000, ++sent)
    runtime.addFrame(t, frame);
  runtime.flush();
  s = runtime.status(1'000'000'000);
  EXPECT_EQ(s.framesProcessed, 1);
  EXPECT_EQ(s.framesDropped, 1 + sent - 8);
  EXPECT_TRUE(s.faults & kFaultSensorSilent);
  EXPECT_FALSE(s.faults & kFaultCameraSilent);
  // When it speaks again, the frames of its silence are not matched: their orientation
  // would be a guess across the gap.
  runtime.addSensorSample({1'500'000'000, Quat::Identity()});
  runtime.flush();
  s = runtime.status(1'500'000'000);
  EXPECT_EQ(s.framesProcessed, 1);
  EXPECT_EQ(s.framesDropped, 1 + sent);
  EXPECT_FALSE(s.faults & kFaultSensorSilent);
}

TEST(FieldRuntime, ASiteThatCannotRunIsRefused) {
  Site site;  // not calibrated, no landmarks
  try {
    FieldRuntime runtime(site, "x.site.json");
    FAIL() << "opened";
  } catch (const FieldRuntimeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("site x.site.json is not calibrated"));
  }
}

}  // namespace
}  // namespace vantage
