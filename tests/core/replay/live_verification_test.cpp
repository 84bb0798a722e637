// LiveVerification (the tool's verification panel) and Replay (vantage-track) on the same
// simulated source: fed every frame and flushed, the live path reports, frame for frame,
// the correction, the check points and the errors Replay reports.
#include "core/replay/live_verification.h"

#include <gtest/gtest.h>

#include <set>

#include "core/replay/replay.h"
#include "core/sim/simulator.h"
#include "tests/core/replay/simulated_site_fixture.h"

namespace vantage {
namespace {

// The head holds on the landmarks for a second and then turns, so landmarks come into and
// out of view and the number of check points changes from frame to frame.
SimulatorOptions turningHead() {
  SimulatorOptions o;
  o.panorama = test::cityPanorama();
  o.seed = 7;
  o.durationSec = 4.0;
  o.head.initialAzimuthDeg = 30.0;
  o.head.holdSec = 1.0;
  o.head.minSpeedDegPerSec = 10.0;
  o.head.maxSpeedDegPerSec = 20.0;
  o.head.minTurnDeg = 10.0;
  o.head.maxTurnDeg = 25.0;
  o.head.minPauseSec = 0.3;
  o.head.maxPauseSec = 0.6;
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.driftDegPerHour = 1800.0;  // 0.5 deg/s
  return o;
}

// The site (landmarks captured at the start pose) and vantage-track's records of the source,
// made once for the tests below.
const Site& site() {
  static const Site s = [] {
    const Simulator sim(turningHead());
    return test::siteFor(sim, 10);
  }();
  return s;
}

const std::vector<ReplayFrame>& replayed() {
  static const std::vector<ReplayFrame> records = [] {
    Simulator sim(turningHead());
    Replay replay(site(), "test.site.json");
    replay.run(sim, "simulator");
    EXPECT_EQ(replay.records().size(), static_cast<size_t>(sim.frameCount()));
    return replay.records();
  }();
  return records;
}

// The tool's verification of the same source, every frame handed in and processed (flushed)
// before the next. The tool polls once per UI frame, after taking the newest frame and its
// sensor samples: kAfterTheNextSamples polls a frame's result once the next frame's sensor
// samples are in.
enum class Poll { kAfterEachFrame, kAfterTheNextSamples };
std::deque<VerificationSample> verified(Poll when) {
  Simulator sim(turningHead());
  LiveVerification live(site());
  SourceStep step;
  while (sim.next(step)) {
    live.addSensor(step.sensor);
    if (when == Poll::kAfterTheNextSamples) live.poll();
    live.addFrame(step.frameTNs, step.image,
                  step.truth ? std::optional<Mat3>(toMatrix(step.truth->R_VW)) : std::nullopt);
    live.flush();  // no frame dropped; the matcher used the samples up to the frame
    if (when == Poll::kAfterEachFrame) live.poll();
  }
  live.poll();
  EXPECT_EQ(live.stats().framesDropped, 0);
  return live.history();
}

void expectTheSameFrames(const std::vector<ReplayFrame>& records,
                         const std::deque<VerificationSample>& samples) {
  ASSERT_EQ(samples.size(), records.size());  // every frame has a sensor sample
  std::set<int> checkPointCounts;
  for (size_t i = 0; i < records.size(); ++i) {
    const ReplayFrame& r = records[i];
    const VerificationSample& s = samples[i];
    SCOPED_TRACE("frame " + std::to_string(r.frameIndex));
    ASSERT_EQ(s.tNs, r.tNs);
    ASSERT_TRUE(r.hasTruth);
    EXPECT_EQ(s.used, r.used);
    EXPECT_NEAR(s.correction.azimuthDeg, r.correction.azimuthDeg, 1e-12);
    EXPECT_NEAR(s.correction.pitchDeg, r.correction.pitchDeg, 1e-12);
    EXPECT_NEAR(s.correction.rollDeg, r.correction.rollDeg, 1e-12);
    EXPECT_EQ(s.checkPoints, r.checkPoints);
    if (r.checkPoints == 0) {
      EXPECT_FALSE(s.uncorrected || s.corrected);
      continue;
    }
    checkPointCounts.insert(r.checkPoints);
    ASSERT_TRUE(s.uncorrected && s.corrected);
    for (const auto& [fromLive, fromReplay] :
         {std::pair{*s.uncorrected, r.uncorrected}, std::pair{*s.corrected, r.corrected}}) {
      EXPECT_NEAR(fromLive.meanPx, fromReplay.meanPx, 1e-9);
      EXPECT_NEAR(fromLive.maxPx, fromReplay.maxPx, 1e-9);
      EXPECT_NEAR(fromLive.meanDeg, fromReplay.meanDeg, 1e-9);
      EXPECT_NEAR(fromLive.maxDeg, fromReplay.maxDeg, 1e-9);
    }
  }
  // The rule left grid points out near landmarks in view, more or fewer as the head turned.
  EXPECT_GE(checkPointCounts.size(), 2u);
  EXPECT_LT(*checkPointCounts.rbegin(), 48);
  // And the errors compared are the drift and its correction, not zeros.
  EXPECT_GT(records.back().uncorrected.meanPx, 10.0);
  EXPECT_LT(records.back().corrected.meanPx, 0.5);
}

TEST(LiveVerification, ReportsTheErrorsReplayReportsForTheSameFrames) {
  ASSERT_GE(site().landmarks.size(), 4u);
  expectTheSameFrames(replayed(), verified(Poll::kAfterEachFrame));
}

// The tool polls after taking the next frame and its sensor samples: the record still uses
// the sensor orientation the matcher used, as Replay does.
TEST(LiveVerification, MeasuresWithTheSensorOrientationTheMatcherUsed) {
  expectTheSameFrames(replayed(), verified(Poll::kAfterTheNextSamples));
}

}  // namespace
}  // namespace vantage
