// Landmarks on things that move: score series with a known trend recovered, and the replay
// of a simulated view in which one landmark's patch is slowly covered by a moving copy of
// its surroundings, warned about alone.
#include "core/replay/landmark_score_drift.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/replay/replay.h"
#include "core/sim/simulator.h"
#include "tests/core/replay/simulated_site_fixture.h"

namespace vantage {
namespace {

LandmarkObservation matched(int id, double similarity) {
  LandmarkObservation o;
  o.id = id;
  o.visible = true;
  o.state = ObservationState::kUsed;
  o.match.similarity = similarity;
  return o;
}

FrameResult frameAt(double tSec, std::vector<LandmarkObservation> landmarks, bool updated = true) {
  FrameResult f;
  f.tNs = static_cast<int64_t>(std::llround(tSec * 1e9));
  f.updated = updated;
  f.landmarks = std::move(landmarks);
  return f;
}

Site siteWithLandmarks(std::initializer_list<int> ids) {
  Site site;
  for (int id : ids) {
    Landmark lm;
    lm.id = id;
    lm.label = "lm" + std::to_string(id);
    site.landmarks.push_back(lm);
  }
  return site;
}

// Landmark 1 is still (0.93 with +-0.03 noise), landmark 2 fades linearly from 0.95 at 0 s
// to 0.55 at 60 s: the medians of the first and last thirds are its values at 10 and 50 s.
TEST(LandmarkScoreLog, RecoversTheTrendOfAFadingLandmarkAndNotOfAStillOne) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(-0.03, 0.03);
  LandmarkScoreLog log;
  for (int i = 0; i <= 1800; ++i) {
    const double t = i / 30.0;
    log.add(frameAt(100.0 + t, {matched(1, 0.93 + noise(rng)), matched(2, 0.95 - 0.4 * t / 60.0)}));
  }
  const std::vector<ScoreDrift> drifts = log.drifts();
  ASSERT_EQ(drifts.size(), 2u);
  EXPECT_EQ(drifts[0].id, 1);
  EXPECT_NEAR(drifts[0].earlyScore, 0.93, 0.01);
  EXPECT_NEAR(drifts[0].change(), 0.0, 0.01);
  EXPECT_EQ(drifts[1].id, 2);
  EXPECT_EQ(drifts[1].samples, 1801);
  EXPECT_NEAR(drifts[1].spanSec, 60.0, 1e-3);
  EXPECT_NEAR(drifts[1].earlyScore, 0.95 - 0.4 * 10.0 / 60.0, 0.002);
  EXPECT_NEAR(drifts[1].lateScore, 0.95 - 0.4 * 50.0 / 60.0, 0.002);

  const Site site = siteWithLandmarks({1, 2});
  const std::vector<SiteWarning> warnings = scoreDriftWarnings(site, log, "the recording rec/");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].pointer, "/landmarks/1");
  EXPECT_NE(warnings[0].message.find("landmark 2 \"lm2\": its match score fell from 0.88 to 0.62 "
                                     "over 60 s of the recording rec/"),
            std::string::npos)
      << warnings[0].message;
  EXPECT_NE(warnings[0].message.find("moves"), std::string::npos);
}

TEST(LandmarkScoreLog, ARisingScoreIsWarnedAboutToo) {
  LandmarkScoreLog log;
  for (int i = 0; i < 300; ++i) log.add(frameAt(i / 30.0, {matched(4, i < 150 ? 0.6 : 0.95)}));
  const std::vector<SiteWarning> warnings =
      scoreDriftWarnings(siteWithLandmarks({7, 4}), log, "this verification run");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].pointer, "/landmarks/1");
  EXPECT_NE(warnings[0].message.find("rose from 0.60 to 0.95"), std::string::npos)
      << warnings[0].message;
}

TEST(LandmarkScoreLog, CountsOnlyMatchesOnUpdatedFramesAndNeedsEnoughOfThem) {
  LandmarkScoreLog log;
  // Not updated (the correction may be off), out of view, or no finite score: not counted.
  for (int i = 0; i < 300; ++i) {
    log.add(frameAt(i / 30.0, {matched(1, 0.2)}, /*updated=*/false));
    LandmarkObservation out = matched(1, 0.1);
    out.visible = false;
    out.state = ObservationState::kOutOfView;
    log.add(frameAt(i / 30.0, {out, matched(2, std::nan(""))}));
  }
  EXPECT_TRUE(log.drifts().empty());
  // Matched over less than kMinScoreSpanSec, or fewer than kMinScoreSamples times.
  for (int i = 0; i < 120; ++i) log.add(frameAt(20.0 + i / 30.0, {matched(1, 0.9 - 0.004 * i)}));
  for (int i = 0; i < kMinScoreSamples - 1; ++i)
    log.add(frameAt(20.0 + i, {matched(3, i < 10 ? 0.9 : 0.3)}));
  EXPECT_TRUE(log.drifts().empty());
  EXPECT_TRUE(scoreDriftWarnings(siteWithLandmarks({1, 2, 3}), log, "run").empty());
}

// A long run keeps at most kMaxSamples matches per landmark, spread over the whole run.
TEST(LandmarkScoreLog, ALongRunKeepsBoundedMatchesAndItsTrend) {
  LandmarkScoreLog log;
  const int frames = 3 * static_cast<int>(LandmarkScoreLog::kMaxSamples) + 17;
  for (int i = 0; i < frames; ++i)
    log.add(frameAt(i / 30.0, {matched(5, 0.9 - 0.3 * i / static_cast<double>(frames))}));
  const std::vector<ScoreDrift> drifts = log.drifts();
  ASSERT_EQ(drifts.size(), 1u);
  EXPECT_LT(drifts[0].samples, static_cast<int>(LandmarkScoreLog::kMaxSamples));
  EXPECT_GT(drifts[0].samples, static_cast<int>(LandmarkScoreLog::kMaxSamples) / 2);
  EXPECT_NEAR(drifts[0].spanSec, (frames - 1) / 30.0, 1.0);
  EXPECT_NEAR(drifts[0].earlyScore, 0.9 - 0.3 / 6.0, 0.005);
  EXPECT_NEAR(drifts[0].lateScore, 0.9 - 0.3 * 5.0 / 6.0, 0.005);
}

// The simulator's view with a thing that moves in: from 2 s on, the patch around one
// landmark is blended more and more (fully at 8 s) with the view 13 px to its right, as
// if an object with the scene's own texture slid over it.
class MovingThingSource : public Source {
 public:
  MovingThingSource(Simulator& sim, const Site& site, const Landmark& moving)
      : sim_(sim),
        camera_(site.camera),
        direction_(moving.directionC0),
        halfPx_(site.matcher.templateSizePx / 2 + 12) {}
  const CameraIntrinsics& camera() const override { return sim_.camera(); }
  double fps() const override { return sim_.fps(); }
  int64_t frameCount() const override { return sim_.frameCount(); }
  bool next(SourceStep& step) override {
    if (!sim_.next(step)) return false;
    const double tSec = 1e-9 * static_cast<double>(step.frameTNs);
    const double weight = std::clamp((tSec - 2.0) / 6.0, 0.0, 1.0);
    const Projection p = camera_.project(toMatrix(step.truth->R_VW) * direction_);
    if (weight <= 0.0 || !p.inImage()) return true;
    const cv::Rect box =
        cv::Rect(static_cast<int>(p.pixel.x()) - halfPx_, static_cast<int>(p.pixel.y()) - halfPx_,
                 2 * halfPx_, 2 * halfPx_) &
        cv::Rect(0, 0, step.image.cols - 13, step.image.rows);
    cv::Mat image = step.image.clone();
    cv::Mat patch = image(box);
    cv::addWeighted(patch, 1.0 - weight, step.image(box + cv::Point(13, 0)), weight, 0.0, patch);
    step.image = image;
    return true;
  }

 private:
  Simulator& sim_;
  PinholeCamera camera_;
  Vec3 direction_;
  int halfPx_;
};

TEST(LandmarkScoreLog, AReplayWarnsAboutTheLandmarkOnAThingThatMovesAlone) {
  SimulatorOptions o;
  o.panorama = test::cityPanorama();
  o.seed = 2;
  o.durationSec = 10.0;
  o.head.initialAzimuthDeg = 30.0;
  o.head.holdSec = 10.0;
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.driftDegPerHour = 360.0;
  Simulator sim(o);
  const Site site = test::siteFor(sim, 6);
  ASSERT_GE(site.landmarks.size(), 4u);
  const Landmark& moving = site.landmarks[2];
  MovingThingSource source(sim, site, moving);
  Replay run(site, "test.site.json");
  run.run(source, "simulator");

  const std::vector<ScoreDrift> drifts = run.scoreLog().drifts();
  ASSERT_EQ(drifts.size(), site.landmarks.size());
  for (const ScoreDrift& d : drifts) {
    std::printf("landmark %d%s: %d matches over %.1f s, score %.3f -> %.3f\n", d.id,
                d.id == moving.id ? " (moving)" : "", d.samples, d.spanSec, d.earlyScore,
                d.lateScore);
    if (d.id == moving.id)
      EXPECT_LT(d.change(), -kWarnScoreChange) << "moving landmark " << d.id;
    else
      EXPECT_LT(std::abs(d.change()), kWarnScoreChange / 3) << "still landmark " << d.id;
  }
  const std::vector<SiteWarning> warnings =
      scoreDriftWarnings(site, run.scoreLog(), "the simulator");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].pointer, "/landmarks/2");
  EXPECT_NE(warnings[0].message.find("fell from"), std::string::npos) << warnings[0].message;
}

}  // namespace
}  // namespace vantage
