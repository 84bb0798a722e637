// The sensor's latency recovered from a simulated recording whose sensor lags the camera by
// a known time: the head's turns start and stop, and only the lag that is really there
// makes the sensor's frame-to-frame moves agree with the image's.
#include "core/calibration/sensor_latency.h"

#include <gtest/gtest.h>

#include <optional>

#include "core/sensor/sensor_track.h"
#include "core/sim/simulator.h"
#include "tests/core/recording_fixture.h"
#include "tests/core/scene_fixture.h"

namespace vantage {
namespace {

using test::TempDir;

struct SimulatedRecording {
  Recording recording;
  SensorCalibration calibration;  // the true one (latency not set)
  CameraIntrinsics camera;
};

SimulatedRecording record(const TempDir& dir, double latencyMs, double durationSec,
                          double scaleFactor = 0.0) {
  SimulatorOptions o;
  o.panorama = test::cityPanorama();
  o.durationSec = durationSec;
  o.seed = 5;
  o.head.initialAzimuthDeg = 30.0;
  o.sensor.latencyMs = latencyMs;
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.scaleFactor = scaleFactor;
  Simulator sim(o);
  const std::string recDir = (dir / "rec").string();
  {
    RecordingWriter writer(recDir, sim.recordingMeta(FrameStorage::kMjpgAvi));
    SourceStep step;
    while (sim.next(step)) writer.add(step);
    writer.finish();
  }
  Recording rec = Recording::open(recDir);
  const Mat3 R_ST0 = toMatrix(*sensorAt(rec.sensor(), rec.frameTimesNs()[45]));
  const SensorCalibration cal =
      SensorCalibration::fromAlignment(o.head.initialAzimuthDeg, R_ST0, sim.thetaSVDeg());
  return {std::move(rec), cal, o.camera};
}

// Measured on 12 s recordings (seed 5): estimates 0.4-0.6 ms below the truth, 1-sigma
// 1.1-1.8 ms from 76 frame pairs. The fitted gain is 1.036 without a scale error: the
// image's mean move over the frame is larger than its centre's (the pinhole stretches
// towards the edges), which the gain absorbs.
TEST(SensorLatency, RecoversTheSimulatedLatencyAndTheScaleError) {
  std::optional<double> exactGain;
  for (double latencyMs : {0.0, 25.0, 10.0}) {
    const double scaleError = latencyMs == 10.0 ? 0.01 : 0.0;
    TempDir dir;
    const SimulatedRecording sim = record(dir, latencyMs, 12.0, scaleError);
    const SensorLatencyEstimate e =
        estimateSensorLatency(sim.recording, sim.camera, sim.calibration);
    ASSERT_TRUE(e.ok) << e.why;
    EXPECT_NEAR(e.latencyMs, latencyMs, 1.5) << "sigma " << e.sigmaMs;
    EXPECT_LT(e.sigmaMs, 2.5);
    EXPECT_GT(e.pairsUsed, 60);
    if (latencyMs > 5.0) {
      // The lag explains what no lag leaves: the moves' rms drops to the matching noise.
      EXPECT_LT(e.rmsAtBestPx, 0.5 * e.rmsAtZeroPx);
    }
    if (scaleError == 0.0) {
      exactGain = e.scale;
    } else {
      // The sensor's azimuth turns are 1% too large: its moves are scaled back, by a little
      // less than 1/1.01 as their vertical parts (pitching) have no scale error.
      ASSERT_TRUE(exactGain);
      EXPECT_LT(e.scale / *exactGain, 0.997);
      EXPECT_GT(e.scale / *exactGain, 1.0 / 1.012);
    }
  }
}

TEST(SensorLatency, AStillHeadGivesNoEstimateAndSaysWhy) {
  TempDir dir;
  // The first 3 s are the calibration hold: nothing turns.
  const SimulatedRecording sim = record(dir, 10.0, 2.5);
  const SensorLatencyEstimate e = estimateSensorLatency(sim.recording, sim.camera, sim.calibration);
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.why.find("turn the head"), std::string::npos) << e.why;
}

TEST(SensorLatency, OptionsAreChecked) {
  SensorLatencyOptions o;
  EXPECT_EQ(o.check(), "");
  o.searchMs = 0;
  EXPECT_NE(o.check().find("searchMs"), std::string::npos);
  o = {};
  o.downsample = 0;
  EXPECT_NE(o.check().find("downsample"), std::string::npos);
  o = {};
  o.seconds = std::nan("");
  EXPECT_NE(o.check().find("seconds"), std::string::npos);
}

}  // namespace
}  // namespace vantage
