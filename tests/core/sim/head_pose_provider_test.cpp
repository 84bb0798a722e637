// Head pose sources in the simulator: a manual head drives both the rendered view and the
// sensor model; the scripted one is the HeadMotion plan; a seek gives the same sensor
// samples as stepping there.
#include "core/sim/head_pose_provider.h"

#include <gtest/gtest.h>

#include "core/sensor/sensor_calibration.h"
#include "core/sim/simulator.h"

namespace vantage {
namespace {

SimulatorOptions quietOptions() {
  SimulatorOptions o;
  o.panorama = std::make_shared<const Panorama>(
      Panorama::fromImage(cv::Mat(256, 512, CV_8UC1, cv::Scalar(128)), "flat"));
  o.durationSec = 20.0;
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.noiseDeg = 0.0;
  o.sensor.driftDegPerHour = 0.0;
  o.sensor.angleRandomWalkDegPerSqrtHour = 0.0;
  o.sensor.scaleFactor = 0.0;
  o.imageNoiseSigma = 0.0;
  return o;
}

TEST(HeadPoseProvider, ManualHeadDrivesTheViewAndTheSensor) {
  auto head = std::make_shared<ManualHeadPose>(HeadPose{0.0, 0.0, 30.0});
  SimulatorOptions o = quietOptions();
  o.headPose = head;
  Simulator sim(o);
  SourceStep step;
  ASSERT_TRUE(sim.next(step));
  EXPECT_LT(rotationAngleDeg(toMatrix(step.truth->R_VW), Ry(30.0)), 1e-9);
  head->turn(-45.0, 10.0, 2.0);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(sim.next(step));
  const Mat3 expected = fromEuler(2.0, 10.0, -15.0);
  EXPECT_LT(rotationAngleDeg(toMatrix(step.truth->R_VW), expected), 1e-9);
  EXPECT_LT(rotationAngleDeg(sim.trueR_VW(step.frameTNs), expected), 1e-9);
  // The newest sensor sample reports the same pose through the true mounting.
  ASSERT_FALSE(step.sensor.empty());
  const Mat3 reported = toMatrix(step.sensor.back().R_ST);
  EXPECT_LT(rotationAngleDeg(reported, sensorReading(sim.R_VS(), sim.thetaTWDeg(), expected)),
            1e-6);
  head->setPose(HeadPose{0.0, 120.0, 0.0});  // pitch is kept off the gimbal lock
  EXPECT_DOUBLE_EQ(head->pose().pitchDeg, 85.0);
}

TEST(HeadPoseProvider, ScriptedHeadIsTheHeadMotionPlan) {
  Simulator sim(quietOptions());
  for (int64_t t : {int64_t{0}, int64_t{4'000'000'000}, int64_t{12'500'000'000}})
    EXPECT_LT(rotationAngleDeg(sim.trueR_VW(t), sim.headMotion().R_VW(t)), 1e-12);
}

TEST(HeadPoseProvider, SeekGivesTheSensorSamplesOfSteppingThere) {
  Simulator stepped(quietOptions()), sought(quietOptions());
  SourceStep a, b;
  for (int i = 0; i <= 40; ++i) ASSERT_TRUE(stepped.next(a));
  ASSERT_TRUE(sought.next(b));
  ASSERT_TRUE(sought.seek(90));  // ahead, then back
  ASSERT_TRUE(sought.seek(40));
  ASSERT_TRUE(sought.next(b));
  EXPECT_EQ(b.frameIndex, 40);
  ASSERT_EQ(a.sensor.size(), b.sensor.size());
  for (size_t k = 0; k < a.sensor.size(); ++k) {
    EXPECT_EQ(a.sensor[k].tNs, b.sensor[k].tNs);
    EXPECT_LT(rotationAngleDeg(toMatrix(a.sensor[k].R_ST), toMatrix(b.sensor[k].R_ST)), 1e-9);
  }
  EXPECT_FALSE(sought.seek(sought.frameCount()));
}

}  // namespace
}  // namespace vantage
