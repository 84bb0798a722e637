// Auto-refine on the demo project, driven as the operator drives the tool: capture during the
// hold with theta_SV 0, the manual head paused at tilted orientations (the alignment score
// keeps those views), then the fit on its worker thread, applied as one undo step. The demo
// model is traced by hand; the bound is the one measured on it (docs/calibration.md).
#include "core/authoring/auto_refine.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "core/authoring/authoring_session.h"
#include "tests/core/authoring/manual_head_fixture.h"
#include "tests/core/demo_project_fixture.h"
#include "tests/core/test_seeds.h"

namespace vantage {
namespace {

using test::stepFrames;
using test::TempDir;
using Pose = test::HeadPose;

// Heads turned about the demo's buildings, looking up and down and tilted both ways.
const std::vector<Pose> kTilted = {{-12, -4, -30}, {12, 8, -15}, {10, -5, 0},   {-10, 10, 15},
                                   {0, 12, 30},    {14, 2, 20},  {-14, -3, 5},  {8, 12, -20},
                                   {-8, 6, -5},    {12, -2, 10}, {-12, 6, -10}, {6, 10, 25}};
// Another set: mostly pitch, little roll.
const std::vector<Pose> kPitched = {{-3, -6, -30}, {3, 12, -25}, {-2, 10, -10}, {2, -5, 5},
                                    {-3, 12, 20},  {3, -6, 15},  {0, 14, 10},   {0, -6, -15},
                                    {3, 8, 28},    {-3, 2, -32}};

// The demo with the given seed (its sensor mounting): captured at the hold with theta_SV 0,
// then the manual head paused half a second at each pose.
std::unique_ptr<AuthoringSession> lookAround(const TempDir& dir, uint64_t seed,
                                             const std::vector<Pose>& poses,
                                             const std::string& projectName = "demo") {
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  auto s = std::make_unique<AuthoringSession>(o);
  const std::string path = test::copyReadyProject(dir, projectName);
  Project project = loadProject(path);
  project.source.simulator.seed = seed;
  saveProject(project, path);
  EXPECT_TRUE(s->open(path));
  stepFrames(*s, 3);
  EXPECT_TRUE(s->calibration().capture());
  EXPECT_EQ(s->site().calibration.thetaSVDeg, 0.0);
  s->setManualHead(true);
  Pose at;
  for (const Pose& p : poses) test::turnHeadTo(*s, at, p, 15);
  return s;
}

TEST(AutoRefine, FindsThetaSVOnTheDemoFromTheImageEdgesAlone) {
  for (uint64_t seed : test::testSeeds({1, 3})) {
    for (const auto* poses : {&kTilted, &kPitched}) {
      TempDir dir;
      const auto s = lookAround(dir, seed, *poses);
      ASSERT_TRUE(s->alignment().current());
      EXPECT_GT(s->alignment().history().size(), 100u);
      const int kept = static_cast<int>(s->alignment().views().views().size());
      const double truth = s->source().simulatorTruth()->thetaSVDeg;
      ASSERT_TRUE(s->autoRefine().start(CalibrationRefinement::kThetaSV));
      EXPECT_TRUE(s->autoRefine().running());
      EXPECT_FALSE(s->autoRefine().start(CalibrationRefinement::kThetaSV));  // one at a time
      s->autoRefine().wait();
      ASSERT_FALSE(s->autoRefine().running());
      const AutoRefineRun& run = *s->autoRefine().last();
      const EdgeFit& f = run.fit;
      std::printf(
          "seed %llu, %s: %d views kept; theta_SV %.3f (truth %.3f, error %+.3f) +- %.3f deg "
          "(covariance %.3f, jackknife %.3f); score %.2f -> %.2f px; %.2f s\n",
          static_cast<unsigned long long>(seed), poses == &kTilted ? "tilted" : "pitched", kept,
          f.calibration.thetaSVDeg, truth, f.calibration.thetaSVDeg - truth, f.thetaSVSigmaDeg,
          f.sigmaCovarianceDeg, f.sigmaJackknifeDeg, f.scoreBefore.meanPx, f.scoreAfter.meanPx,
          run.fitSec);
      ASSERT_TRUE(run.applied) << run.message;
      EXPECT_GE(kept, 8);
      EXPECT_NEAR(f.calibration.thetaSVDeg, truth, 0.15);
      EXPECT_LT(std::abs(f.calibration.thetaSVDeg - truth), 3.0 * f.thetaSVSigmaDeg);
      EXPECT_LT(f.scoreAfter.meanPx, f.scoreBefore.meanPx);
      EXPECT_NE(run.message.find("Ctrl+Z undoes it"), std::string::npos) << run.message;
      // Applied as one undo step, with theta_TW by eq. (11).
      EXPECT_EQ(s->site().calibration.thetaSVDeg, f.calibration.thetaSVDeg);
      EXPECT_NE(s->files().document().undoDescription().find("Auto-refine theta_SV"),
                std::string::npos);
      SensorCalibration expected = run.before;
      expected.setThetaSV(f.calibration.thetaSVDeg);
      EXPECT_NEAR(s->site().calibration.thetaTWDeg, expected.thetaTWDeg, 1e-9);
      s->undo();
      EXPECT_EQ(s->site().calibration.thetaSVDeg, 0.0);
      s->redo();
      EXPECT_EQ(s->site().calibration.thetaSVDeg, f.calibration.thetaSVDeg);
    }
  }
}

// The courtyard (projects/courtyard): buildings 2 to 20 m away all round the garage, its
// model traced on courtyard.exr with vantage-trace (models/courtyard.trace.json).
TEST(AutoRefine, FindsThetaSVOnTheCourtyardFromTheImageEdgesAlone) {
  for (uint64_t seed : test::testSeeds({1, 3})) {
    for (const auto* poses : {&kTilted, &kPitched}) {
      TempDir dir;
      const auto s = lookAround(dir, seed, *poses, "courtyard");
      const int kept = static_cast<int>(s->alignment().views().views().size());
      const double truth = s->source().simulatorTruth()->thetaSVDeg;
      ASSERT_TRUE(s->autoRefine().start(CalibrationRefinement::kThetaSV));
      s->autoRefine().wait();
      const AutoRefineRun& run = *s->autoRefine().last();
      const EdgeFit& f = run.fit;
      std::printf(
          "courtyard seed %llu, %s: %d views kept; theta_SV %.3f (truth %.3f, error %+.3f) +- "
          "%.3f deg; score %.2f -> %.2f px\n",
          static_cast<unsigned long long>(seed), poses == &kTilted ? "tilted" : "pitched", kept,
          f.calibration.thetaSVDeg, truth, f.calibration.thetaSVDeg - truth, f.thetaSVSigmaDeg,
          f.scoreBefore.meanPx, f.scoreAfter.meanPx);
      ASSERT_TRUE(run.applied) << run.message;
      EXPECT_GE(kept, 8);
      EXPECT_NEAR(f.calibration.thetaSVDeg, truth, 0.2);
    }
  }
}

TEST(AutoRefine, SaysWhyNotAndDoesNotOverwriteANudgeMadeWhileItRan) {
  TempDir dir;
  const auto s = lookAround(dir, 1, {kTilted[0], kTilted[1]});
  Status started = s->autoRefine().start(CalibrationRefinement::kThetaSV);
  ASSERT_FALSE(started);
  EXPECT_NE(started.why().find("more view(s) needed"), std::string::npos) << started.why();

  TempDir dir2;
  const auto t = lookAround(dir2, 1, kTilted);
  ASSERT_TRUE(t->autoRefine().start(CalibrationRefinement::kThetaSV));
  t->calibration().nudgeThetaSV(0.1);  // while the fit runs
  t->autoRefine().wait();
  EXPECT_FALSE(t->autoRefine().last()->applied);
  EXPECT_NE(t->autoRefine().last()->message.find("changed while it ran"), std::string::npos);
  EXPECT_NEAR(t->site().calibration.thetaSVDeg, 0.1, 1e-12);
}

}  // namespace
}  // namespace vantage
