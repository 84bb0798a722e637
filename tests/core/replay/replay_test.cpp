// Replay on the in-process simulator with a site built here from the simulator's truth:
// the site's landmarks come from a drift-free view, the run's sensor drifts fast.
#include "core/replay/replay.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/sim/simulator.h"
#include "tests/core/replay/simulated_site_fixture.h"

namespace vantage {
namespace {

SimulatorOptions options(double driftDegPerHour) {
  SimulatorOptions o;
  o.panorama = test::cityPanorama();
  o.seed = 4;
  o.durationSec = 5.0;
  o.head.initialAzimuthDeg = 30.0;
  o.head.holdSec = 5.0;  // the head stays on the landmarks the whole run
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.driftDegPerHour = driftDegPerHour;
  return o;
}

using test::siteFor;

TEST(Replay, CorrectsAFastDriftAndRecordsEveryFrame) {
  Simulator drifting(options(1800.0));  // 0.5 deg/s: 2.5 deg after 5 s
  const Site site = siteFor(drifting);
  ASSERT_GE(site.landmarks.size(), 4u);
  int64_t progressCalls = 0;
  ReplayOptions ro;
  ro.onFrame = [&](int64_t) { ++progressCalls; };
  Replay run(site, "test.site.json", ro);
  run.run(drifting, "simulator");

  const ReplaySummary& s = run.summary();
  ASSERT_EQ(s.frames, drifting.frameCount());
  EXPECT_EQ(progressCalls, s.frames);
  ASSERT_EQ(run.records().size(), static_cast<size_t>(s.frames));
  EXPECT_EQ(s.framesWithTruth, s.frames);
  EXPECT_GT(s.updates, s.frames / 2);
  // Uncorrected: the drift, about 0.5 deg/s * 5 s / 2 on average, ~14 px.
  EXPECT_GT(s.uncorrected.px.median, 8.0);
  EXPECT_GT(s.uncorrected.px.max, 20.0);
  EXPECT_NEAR(s.uncorrectedDriftDegPerHour, 1800.0, 100.0);
  // Corrected: within a pixel or so throughout.
  EXPECT_LT(s.corrected.px.median, 0.8);
  EXPECT_LT(s.corrected.px.p99, 1.5);
  EXPECT_LE(s.corrected.px.median, s.corrected.px.p95);
  EXPECT_LE(s.corrected.px.p95, s.corrected.px.p99);
  EXPECT_LE(s.corrected.px.p99, s.corrected.px.max);
  EXPECT_GT(s.costUs.median, 0.0);

  // Check points near landmarks in view are left out; the rest of the grid is measured.
  for (const ReplayFrame& r : run.records()) {
    ASSERT_TRUE(r.hasSensor && r.hasTruth);
    EXPECT_LT(r.checkPoints, 48);
    EXPECT_GE(r.checkPoints, 48 - 2 * static_cast<int>(site.landmarks.size()));
  }
  // The last frame's correction undoes the drift: the corrected azimuth is the true one.
  const ReplayFrame& last = run.records().back();
  EXPECT_NEAR(
      angleDiffDeg(toEuler(last.correctedR_VW).azimuthDeg, toEuler(last.trueR_VW).azimuthDeg), 0.0,
      0.05);
  EXPECT_GT(std::abs(last.uncorrectedAzimuthErrorDeg), 2.0);

  // Outputs: one row per frame and a plot with both lines.
  const std::string csv = orientationCsv(run.records());
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), s.frames + 1);
  const std::string errors = errorsCsv(run.records());
  EXPECT_EQ(std::count(errors.begin(), errors.end(), '\n'), s.frames + 1);
  const nlohmann::json j = summaryJson(run, {{"site", "test.site.json"}});
  EXPECT_EQ(j["frames"], s.frames);
  EXPECT_EQ(j["site"], "test.site.json");
  EXPECT_DOUBLE_EQ(j["corrected"]["p99_px"].get<double>(), s.corrected.px.p99);
  const std::string svg = errorSvg(run.records(), "test", 50);
  size_t polylines = 0;
  for (size_t at = svg.find("<polyline"); at != std::string::npos;
       at = svg.find("<polyline", at + 1))
    ++polylines;
  EXPECT_EQ(polylines, 2u);
}

TEST(Replay, RefusesSitesAndSourcesItCannotTrack) {
  Simulator sim(options(5.0));
  Site site = siteFor(sim);

  Site uncalibrated = site;
  uncalibrated.calibrationInfo.calibrated = false;
  try {
    Replay run(uncalibrated, "a.site.json");
    FAIL() << "an uncalibrated site was accepted";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("a.site.json is not calibrated"), std::string::npos);
  }

  Site disabled = site;
  for (Landmark& lm : disabled.landmarks) lm.enabled = false;
  try {
    Replay run(disabled, "b.site.json");
    FAIL() << "a site without enabled landmarks was accepted";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("no landmark enabled"), std::string::npos);
  }

  Site otherCamera = site;
  otherCamera.camera = CameraIntrinsics::fromFov(320, 240, 51.0);
  Replay run(otherCamera, "c.site.json");
  try {
    run.run(sim, "simulator");
    FAIL() << "a camera mismatch was accepted";
  } catch (const ReplayError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("camera mismatch"), std::string::npos) << what;
    EXPECT_NE(what.find("320x240"), std::string::npos) << what;
    EXPECT_NE(what.find("640x480"), std::string::npos) << what;
  }
  EXPECT_EQ(cameraMismatch(site.camera, "x", sim.camera(), "y"), "");
}

}  // namespace
}  // namespace vantage
