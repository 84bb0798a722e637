// The authoring tool's core without a window: the calibration workflow of paper 5.2 on the
// in-process simulator, theta_SV nudges with undo and redo, saving, autosave and recovery,
// and the question before unsaved work is discarded.
#include "core/authoring/authoring_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "core/authoring/recovery_file.h"
#include "core/site/site_file.h"
#include "core/util/file_lock.h"
#include "tests/core/demo_project_fixture.h"

namespace vantage {
namespace {

using test::TempDir;

AuthoringSessionOptions pausedOptions() {
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  return o;
}

// Steps the paused source until frame `index` is shown.
void stepTo(AuthoringSession& s, int64_t index) {
  while (s.source().frameIndex() < index || !s.source().hasFrame()) {
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  }
}

void seekTo(AuthoringSession& s, int64_t index) {
  s.source().seek(index);
  while (s.source().frameIndex() != index) ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
}

TEST(AuthoringSession, CaptureDuringTheHoldRecoversRollAndPitchOfTheMounting) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  EXPECT_EQ(s.calibration().stage(), WorkflowStage::kAligning);
  EXPECT_DOUBLE_EQ(s.calibration().thetaVW0Deg(),
                   s.files().project().source.simulator.initialAzimuthDeg);
  EXPECT_FALSE(s.wireframes().models().empty());
  EXPECT_FALSE(s.calibration().overlayPolylines().empty());  // the model is in view at R_VW^0
  stepTo(s, 15);

  const Result<Capture> c = s.calibration().capture();
  ASSERT_TRUE(c) << c.why();
  EXPECT_GE(c->average.count, 40);  // 0.2 s at 250 Hz
  EXPECT_LT(c->average.spreadDeg, 0.05);
  EXPECT_EQ(s.calibration().stage(), WorkflowStage::kTuning);
  EXPECT_TRUE(s.files().dirty());

  const auto truth = s.source().simulatorTruth();
  ASSERT_TRUE(truth);
  const EulerZXY mount = toEuler(truth->R_VS.transpose());
  const SensorCalibration& cal = s.site().calibration;
  EXPECT_NEAR(cal.phiSVDeg, mount.rollDeg, 0.1);
  EXPECT_NEAR(cal.psiSVDeg, mount.pitchDeg, 0.1);
  // Aligned view: the calibrated sensor gives R_VW^0 exactly.
  EXPECT_LT(rotationAngleDeg(*s.calibration().calibratedR_VW(), Ry(s.calibration().thetaVW0Deg())),
            0.02);

  // With the true theta_SV the overlay follows the head after the hold.
  s.calibration().setThetaSV(truth->thetaSVDeg);
  seekTo(s, 70 * 30);  // 70 s: 10 s into the head motion
  ASSERT_TRUE(s.source().frameTruthR_VW());
  EXPECT_GT(rotationAngleDeg(*s.source().frameTruthR_VW(), Ry(s.calibration().thetaVW0Deg())),
            5.0);  // moved
  // What is left is the sensor's own azimuth error over 70 s and the turns (drift 5 deg/h,
  // scale factor 0.1%), which the runtime's landmarks correct.
  EXPECT_LT(rotationAngleDeg(*s.calibration().calibratedR_VW(), *s.source().frameTruthR_VW()), 0.4);
  EXPECT_LT(rotationAngleDeg(s.calibration().overlayR_VW(), *s.source().frameTruthR_VW()), 0.4);
}

TEST(AuthoringSession, ThetaSVNudgesAreOneUndoStepAndKeepEquation11) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  stepTo(s, 5);
  ASSERT_TRUE(s.calibration().capture());
  const SensorCalibration captured = s.site().calibration;
  const double thetaST0 = captured.thetaST0Deg();

  for (int i = 0; i < 5; ++i) s.calibration().nudgeThetaSV(0.1);
  s.calibration().nudgeThetaSV(-0.01);
  s.calibration().nudgeThetaSV(-0.01);
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, captured.thetaSVDeg + 0.48, 1e-9);
  EXPECT_NEAR(angleDiffDeg(s.site().calibration.thetaTWDeg, captured.thetaTWDeg), 0.48, 1e-9);
  EXPECT_NEAR(s.site().calibration.thetaST0Deg(), thetaST0, 1e-9);  // eq. (11) kept
  EXPECT_LT(rotationAngleDeg(*s.calibration().calibratedR_VW(), Ry(s.calibration().thetaVW0Deg())),
            0.02);

  s.undo();  // the whole run of nudges
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, captured.thetaSVDeg, 1e-12);
  EXPECT_TRUE(s.site().calibrationInfo.calibrated);
  s.undo();  // the capture
  EXPECT_FALSE(s.site().calibrationInfo.calibrated);
  EXPECT_EQ(s.calibration().stage(), WorkflowStage::kAligning);
  EXPECT_FALSE(s.files().dirty());
  s.redo();
  s.redo();
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, captured.thetaSVDeg + 0.48, 1e-9);
  EXPECT_EQ(s.calibration().stage(), WorkflowStage::kTuning);
}

TEST(AuthoringSession, CentringACueSetsTheInitialAzimuth) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  const double before = s.calibration().thetaVW0Deg();
  const CameraIntrinsics& k = s.site().camera;
  // A cue 100 px right of the centre: turning right (azimuth down) centres it.
  s.calibration().centreCueAt(Vec2(k.cx + 100.0, k.cy));
  EXPECT_NEAR(angleDiffDeg(s.calibration().thetaVW0Deg(), before),
              -radToDeg(std::atan(100.0 / k.fx)), 1e-6);
  s.calibration().centreCueAt(Vec2(k.cx, k.cy + 50.0));  // only the azimuth moves
  EXPECT_NEAR(angleDiffDeg(s.calibration().thetaVW0Deg(), before),
              -radToDeg(std::atan(100.0 / k.fx)), 1e-6);
}

TEST(AuthoringSession, SaveAutosaveRecoveryAndTheUnsavedQuestion) {
  TempDir dir;
  test::useStateDir(dir);
  const std::string project = test::copyDemoProject(dir);
  double phi = 0.0;
  {
    AuthoringSession s(pausedOptions());
    ASSERT_TRUE(s.open(project));
    EXPECT_FALSE(s.files().dirty());
    EXPECT_FALSE(s.files().recovery());
    stepTo(s, 3);
    ASSERT_TRUE(s.calibration().capture());
    s.calibration().nudgeThetaSV(0.3);
    phi = s.site().calibration.phiSVDeg;
    EXPECT_NE(s.title().find('*'), std::string::npos);
    s.update(100.0);
    s.update(106.0);  // past the autosave interval
    const auto r = findRecovery(s.files().sitePath());
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->site.calibrationInfo.calibrated);
    EXPECT_NEAR(r->site.calibration.thetaSVDeg, s.site().calibration.thetaSVDeg, 1e-9);

    s.unsavedWork().requestQuit();  // unsaved work: asked, not quit
    EXPECT_EQ(s.unsavedWork().question(), GuardedAction::kQuit);
    EXPECT_FALSE(s.unsavedWork().quitApproved());
    s.unsavedWork().answer(UnsavedAnswer::kCancel);
    EXPECT_FALSE(s.unsavedWork().quitApproved());
    EXPECT_TRUE(s.files().dirty());
  }  // as if the tool crashed: the recovery file stays

  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(project));
  EXPECT_FALSE(s.site().calibrationInfo.calibrated);  // the file on disk was never saved
  ASSERT_TRUE(s.files().recovery());
  s.restoreRecovery();
  EXPECT_TRUE(s.site().calibrationInfo.calibrated);
  EXPECT_NEAR(s.site().calibration.phiSVDeg, phi, 1e-12);
  EXPECT_TRUE(s.files().dirty());
  ASSERT_TRUE(s.files().save());
  EXPECT_FALSE(s.files().dirty());
  EXPECT_EQ(s.title().find('*'), std::string::npos);
  EXPECT_FALSE(findRecovery(s.files().sitePath()));
  const Site saved = loadSite(s.files().sitePath());
  EXPECT_TRUE(saved.calibrationInfo.calibrated);
  EXPECT_NEAR(saved.calibration.phiSVDeg, phi, 1e-9);

  s.calibration().nudgeThetaSV(0.1);
  s.unsavedWork().requestOpen(project);  // reopening asks first
  EXPECT_EQ(s.unsavedWork().question(), GuardedAction::kOpen);
  s.unsavedWork().answer(UnsavedAnswer::kDiscard);
  EXPECT_FALSE(s.files().dirty());
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, saved.calibration.thetaSVDeg, 1e-9);
  s.unsavedWork().requestQuit();
  EXPECT_TRUE(s.unsavedWork().quitApproved());
}

TEST(AuthoringSession, ManualHeadTurnsTheCameraAndTheSensorFollows) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  stepTo(s, 3);
  ASSERT_TRUE(s.calibration().capture());
  s.calibration().setThetaSV(s.source().simulatorTruth()->thetaSVDeg);
  s.setManualHead(true);
  EXPECT_TRUE(s.source().manualHead());
  s.source().turnHead(-30.0, 8.0);
  stepTo(s, s.source().frameIndex() + 2);
  const EulerZXY e = toEuler(*s.source().frameTruthR_VW());
  EXPECT_NEAR(angleDiffDeg(e.azimuthDeg, s.calibration().thetaVW0Deg()), -30.0, 1e-9);
  EXPECT_NEAR(e.pitchDeg, 8.0, 1e-9);
  EXPECT_LT(rotationAngleDeg(*s.calibration().calibratedR_VW(), *s.source().frameTruthR_VW()), 0.1);
}

TEST(AuthoringSession, AssistantFindsThetaSVFromVerticesClickedAtSeveralOrientations) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir, /*holdSec=*/3.0)));
  stepTo(s, 10);
  ASSERT_TRUE(s.calibration().capture());  // theta_SV 0: off by the true mounting's azimuth
  const double trueThetaSV = s.source().simulatorTruth()->thetaSVDeg;
  ASSERT_GT(std::abs(trueThetaSV), 0.5);
  const PinholeCamera camera(s.site().camera);

  // At frames of the head motion, click each vertex drawn in the image (where the
  // overlay puts it), then where it really is (its projection at the true pose).
  int views = 0;
  for (int64_t frame = 150; frame < 150 + 30 * 90 && views < 40; frame += 30) {
    seekTo(s, frame);
    const EulerZXY e = toEuler(*s.source().frameTruthR_VW());
    if (std::abs(e.pitchDeg) < 3.0) continue;  // level views do not show theta_SV
    int clicked = 0;
    for (const WireframeVertex& v : s.wireframes().vertices()) {
      const Vec3 d = v.pointW - s.site().viewpointW;
      const Projection drawn = camera.project(s.calibration().overlayR_VW() * d);
      const Projection seen = camera.project(*s.source().frameTruthR_VW() * d);
      if (!drawn.inImage() || !seen.inImage()) continue;
      if (!s.assistant().pickVertex(drawn.pixel, 0.5) || *s.assistant().pickedVertex() != v.pointId)
        continue;
      ASSERT_TRUE(s.assistant().addObservation(seen.pixel));
      ++clicked;
    }
    views += clicked > 0;
  }
  ASSERT_GE(views, 3);
  ASSERT_GE(s.assistant().observations().size(), 6u);

  const Status fitted = s.assistant().fit(CalibrationRefinement::kFull);
  ASSERT_TRUE(fitted) << fitted.why();
  const CalibrationFit& fit = *s.assistant().lastFit();
  ASSERT_TRUE(fit.ok) << fit.why;
  std::printf(
      "assistant: %d observations of %d points in %d views, rms %.2f -> %.2f px, theta_SV %.3f "
      "(truth %.3f) +- %.3f\n",
      fit.observations, fit.points, views, fit.rmsBeforePx, fit.rmsAfterPx,
      fit.calibration.thetaSVDeg, trueThetaSV, fit.thetaSVStdDeg);
  EXPECT_LT(fit.rmsAfterPx, 0.6 * fit.rmsBeforePx);
  // What limits it is the sensor's own azimuth error over the minute of views (drift and
  // scale factor of the fog profile), which no mounting can explain: within 3 sigma, and
  // far closer than the 0 deg it started from.
  const double error = std::abs(fit.calibration.thetaSVDeg - trueThetaSV);
  EXPECT_LT(error, 3.0 * fit.thetaSVStdDeg);
  EXPECT_LT(error, 0.25 * std::abs(trueThetaSV));
  ASSERT_TRUE(s.assistant().applyFit());
  EXPECT_DOUBLE_EQ(s.site().calibration.thetaSVDeg, fit.calibration.thetaSVDeg);
  EXPECT_NEAR(s.site().calibration.thetaST0Deg(), fit.calibration.thetaST0Deg(), 1e-9);
  s.undo();  // one step
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, 0.0, 1e-12);
}

// The assistant before and after a fit: what it still needs, rings that follow the head,
// and a residual per observation that shows the one bad click.
TEST(AuthoringSession, AssistantSaysWhatItNeedsFollowsTheHeadAndShowsABadClick) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir, /*holdSec=*/3.0)));
  stepTo(s, 10);
  ASSERT_TRUE(s.calibration().capture());
  const PinholeCamera camera(s.site().camera);
  EXPECT_EQ(s.assistant().readiness().advice.rfind("8 more observation(s) needed", 0), 0u)
      << s.assistant().readiness().advice;

  // A click exactly on a drawn vertex: its ring must stay on that vertex as the head turns.
  seekTo(s, 300);
  std::optional<int> ringVertex;
  for (const WireframeVertex& v : s.wireframes().vertices()) {
    const Projection drawn =
        camera.project(s.calibration().overlayR_VW() * (v.pointW - s.site().viewpointW));
    if (!drawn.inImage() || !s.assistant().pickVertex(drawn.pixel, 0.5)) continue;
    ASSERT_TRUE(s.assistant().addObservation(drawn.pixel));
    ringVertex = v.pointId;
    break;
  }
  ASSERT_TRUE(ringVertex);
  seekTo(s, 420);
  const std::optional<Vec2> ring = s.assistant().observationPixelNow(0);
  const std::optional<Vec2> vertexNow =
      s.wireframes().vertexPixel(*ringVertex, s.calibration().overlayR_VW());
  ASSERT_TRUE(ring && vertexNow);
  EXPECT_LT((*ring - *vertexNow).norm(), 1e-6);
  s.assistant().clearObservations();

  // Good clicks over several views (the vertex where it really is), and one 25 px off.
  for (int64_t frame = 150; frame < 150 + 30 * 60; frame += 30) {
    seekTo(s, frame);
    if (std::abs(toEuler(*s.source().frameTruthR_VW()).pitchDeg) < 3.0) continue;
    for (const WireframeVertex& v : s.wireframes().vertices()) {
      const Vec3 d = v.pointW - s.site().viewpointW;
      const Projection drawn = camera.project(s.calibration().overlayR_VW() * d);
      const Projection seen = camera.project(*s.source().frameTruthR_VW() * d);
      if (!drawn.inImage() || !seen.inImage() || !s.assistant().pickVertex(drawn.pixel, 0.5) ||
          *s.assistant().pickedVertex() != v.pointId)
        continue;
      const bool bad = s.assistant().observations().size() == 5;
      ASSERT_TRUE(s.assistant().addObservation(seen.pixel + (bad ? Vec2(25, 0) : Vec2(0, 0))));
    }
  }
  const AssistantReadiness ready = s.assistant().readiness();
  ASSERT_GE(ready.observations, 8);
  EXPECT_GT(ready.views, 2);
  EXPECT_GT(ready.pitchSpreadDeg, 3.0);
  ASSERT_TRUE(s.assistant().fit(CalibrationRefinement::kThetaSV));
  const CalibrationFit fit = *s.assistant().lastFit();
  ASSERT_EQ(fit.residualsPx.size(), s.assistant().observations().size());
  const auto worst = std::max_element(fit.residualsPx.begin(), fit.residualsPx.end());
  EXPECT_EQ(worst - fit.residualsPx.begin(), 5);
  EXPECT_TRUE(fit.rejected[5]);
  EXPECT_GT(*worst, 15.0);
  s.assistant().removeObservation(5);
  EXPECT_FALSE(s.assistant().lastFit());  // its residuals were for the old list
  EXPECT_EQ(static_cast<int>(s.assistant().observations().size()), ready.observations - 1);
}

// Two writers of one site: the tool's save takes the site's lock (vantage-site's), and does
// not save over a version another program saved since the tool read it.
TEST(AuthoringSession, SaveNeitherOverwritesAnotherWritersChangeNorWritesUnderItsLock) {
  TempDir dir;
  test::useStateDir(dir);
  const std::string project = test::copyDemoProject(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(project));
  const std::string sitePath = s.files().sitePath();
  stepTo(s, 3);
  ASSERT_TRUE(s.calibration().capture());
  s.calibration().nudgeThetaSV(0.2);
  ASSERT_TRUE(s.files().dirty());
  {
    const FileLock other(sitePath, std::chrono::milliseconds(0));  // another writer, busy
    const Status refused = s.files().save();
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.why().find("being written by another process"), std::string::npos)
        << refused.why();
  }
  ASSERT_TRUE(s.files().save());
  const double savedThetaDeg = loadSite(sitePath).calibration.thetaSVDeg;
  EXPECT_NEAR(savedThetaDeg, s.site().calibration.thetaSVDeg, 1e-9);

  // Another program changes the file; the tool's next save refuses and keeps its own work.
  Site theirs = loadSite(sitePath);
  theirs.notes = "saved by vantage-site";
  saveSite(theirs, sitePath);
  s.calibration().nudgeThetaSV(0.1);
  ASSERT_TRUE(s.files().dirty());
  const Status stale = s.files().save();
  ASSERT_FALSE(stale);
  EXPECT_NE(stale.why().find("changed on disk by another program"), std::string::npos)
      << stale.why();
  EXPECT_EQ(loadSite(sitePath).notes, "saved by vantage-site");
  EXPECT_TRUE(s.files().dirty());
  const std::string mine = (dir / "mine.json").string();
  ASSERT_TRUE(s.files().saveSiteAs(mine));
  EXPECT_NEAR(loadSite(mine).calibration.thetaSVDeg, s.site().calibration.thetaSVDeg, 1e-9);
  s.calibration().nudgeThetaSV(0.1);
  EXPECT_TRUE(s.files().save());  // its own file now, saved by itself last
}

// A project too large to read is said to be one, not "not a Vantage site file".
TEST(AuthoringSession, AnOversizedProjectIsReportedAsAProject) {
  TempDir dir;
  test::useStateDir(dir);
  const std::string project = test::copyDemoProject(dir);
  std::string text = test::readText(project);
  text.insert(text.rfind('}'), ", \"padding\": \"" + std::string(size_t{1} << 20, 'x') + "\"");
  test::writeText(project, text);
  AuthoringSession s(pausedOptions());
  const Status opened = s.open(project);
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.why().find(project), std::string::npos) << opened.why();
  EXPECT_NE(opened.why().find("bytes"), std::string::npos) << opened.why();
  EXPECT_EQ(opened.why().find("site file"), std::string::npos) << opened.why();
}

// A site file that records no source runs on nothing (never the demo's panorama unsaid):
// the source says why and the session asks for one (core/authoring/site_setup_test.cpp
// answers it).
TEST(AuthoringSession, OpensABareSiteFileThatRecordsNoSourceOnNothing) {
  TempDir dir;
  test::useStateDir(dir);
  test::copyDemoProject(dir);
  AuthoringSessionOptions o = pausedOptions();
  AuthoringSession s(o);
  ASSERT_TRUE(s.open((dir / "site.json").string()));
  EXPECT_TRUE(s.files().projectPath().empty());
  EXPECT_EQ(s.files().project().source.kind, SourceKind::kSimulator);
  EXPECT_EQ(s.files().project().source.simulator.panorama, "");
  EXPECT_TRUE(s.setup().needsSource());
  s.source().stepOne();
  EXPECT_FALSE(s.waitForFrame(0.0));
  EXPECT_EQ(s.source().error(), "no panorama named (an empty file name)");
  const Status missing = s.open((dir / "missing.json").string());  // a SiteFileError
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.why().find("missing.json"), std::string::npos) << missing.why();
  EXPECT_TRUE(s.isOpen());  // the open site stays
}

}  // namespace
}  // namespace vantage
