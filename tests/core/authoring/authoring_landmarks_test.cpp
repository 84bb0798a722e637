// The authoring tool's landmark work without a window (paper 3.2-3.3): clicks refined to
// the corner nearby, captures at the calibrated orientation, nudges and recaptures with
// undo, the selector's suggestions, the coverage strip, the validated export, and the live
// verification with the runtime's DriftCompensator on the simulator.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/authoring/authoring_session.h"
#include "core/site/site_file.h"
#include "tests/core/demo_project_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

AuthoringSessionOptions pausedOptions() {
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  return o;
}

void stepTo(AuthoringSession& s, int64_t index) {
  while (s.frameIndex() < index || !s.hasFrame()) {
    s.runner()->step();
    ASSERT_TRUE(s.waitForFrame(0.0)) << s.sourceError();
  }
}

// Opens the demo and calibrates it during the hold.
void openCalibrated(AuthoringSession& s, const TempDir& dir) {
  s.open(test::copyDemoProject(dir));
  stepTo(s, 15);
  ASSERT_TRUE(s.capture().ok);
}

// The strongest corners of the shown frame, well inside the image.
std::vector<Vec2> strongCorners(const AuthoringSession& s, int count) {
  std::vector<cv::Point2f> corners;
  const cv::Mat& image = s.frameImage();
  cv::Mat mask = cv::Mat::zeros(image.size(), CV_8UC1);
  mask(cv::Rect(80, 80, image.cols - 160, image.rows - 160)).setTo(255);
  cv::goodFeaturesToTrack(image, corners, count, 0.05, 40.0, mask, 5);
  std::vector<Vec2> out;
  for (const cv::Point2f& c : corners) out.emplace_back(c.x, c.y);
  return out;
}

TEST(AuthoringLandmarks, AClickSnapsToTheCornerAndTheLandmarkIsSeenThere) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  std::string why;
  s.open(test::copyDemoProject(dir));
  stepTo(s, 15);
  EXPECT_FALSE(s.addLandmarkAt(Vec2(320, 240), true, &why));  // not calibrated yet
  EXPECT_NE(why.find("calibrate"), std::string::npos) << why;
  ASSERT_TRUE(s.capture().ok);

  const std::vector<Vec2> corners = strongCorners(s, 4);
  ASSERT_GE(corners.size(), 2u);
  const Vec2 corner = corners[0];
  // Clicks a few px off on either side reach the same sub-pixel corner.
  const Vec2 a = s.refineLandmarkPixel(corner + Vec2(2.0, -1.5));
  const Vec2 b = s.refineLandmarkPixel(corner + Vec2(-1.5, 2.0));
  EXPECT_LT((a - b).norm(), 0.1);
  EXPECT_LT((a - corner).norm(), 2.0);  // the corner measures differ by a px or so

  const std::optional<int> id = s.addLandmarkAt(corner + Vec2(2.0, -1.5), true, &why);
  ASSERT_TRUE(id) << why;
  EXPECT_EQ(s.selectedLandmark(), id);
  const Landmark* lm = s.landmark(*id);
  ASSERT_NE(lm, nullptr);
  EXPECT_EQ(lm->tmpl.rows, s.site().matcher.templateSizePx);
  EXPECT_FALSE(lm->quality.weakTexture);
  // The captured direction, seen at the calibrated orientation, is the refined pixel.
  ASSERT_TRUE(s.landmarkPixel(*id));
  EXPECT_LT((*s.landmarkPixel(*id) - a).norm(), 0.05);
  // The true orientation of the frame sees the same direction there too (tilt error 0,
  // aligned view: the calibration is exact).
  const Projection truthSees =
      PinholeCamera(s.site().camera).project(*s.frameTruthR_VW() * lm->directionC0);
  EXPECT_LT((truthSees.pixel - a).norm(), 0.5);
  // Too near the border for the template: refused with the reason.
  EXPECT_FALSE(s.addLandmarkAt(Vec2(3, 3), false, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(s.site().landmarks.size(), 1u);
}

TEST(AuthoringLandmarks, NudgesAreOneUndoStepAndEditsUndo) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  const std::vector<Vec2> corners = strongCorners(s, 4);
  ASSERT_GE(corners.size(), 2u);
  const std::optional<int> id = s.addLandmarkAt(corners[0], false);
  ASSERT_TRUE(id);
  const Vec2 p0 = *s.landmarkPixel(*id);
  const cv::Mat tmpl0 = s.landmark(*id)->tmpl.clone();

  for (int i = 0; i < 3; ++i) ASSERT_TRUE(s.nudgeLandmark(*id, Vec2(1.0, 0.0)));
  ASSERT_TRUE(s.nudgeLandmark(*id, Vec2(0.0, 0.1)));
  EXPECT_LT((*s.landmarkPixel(*id) - (p0 + Vec2(3.0, 0.1))).norm(), 0.02);
  // The template followed: it is no longer the one captured at p0.
  EXPECT_GT(cv::norm(s.landmark(*id)->tmpl, tmpl0, cv::NORM_L1), 1000.0);
  EXPECT_EQ(s.document().undoDescription(), "Nudge landmark " + std::to_string(*id));

  s.undo();  // the whole run of nudges
  EXPECT_LT((*s.landmarkPixel(*id) - p0).norm(), 1e-6);
  EXPECT_EQ(cv::norm(s.landmark(*id)->tmpl, tmpl0, cv::NORM_L1), 0.0);
  s.undo();  // the add
  EXPECT_TRUE(s.site().landmarks.empty());
  s.redo();
  s.redo();
  EXPECT_LT((*s.landmarkPixel(*id) - (p0 + Vec2(3.0, 0.1))).norm(), 0.02);

  s.renameLandmark(*id, "chimney");
  s.setLandmarkEnabled(*id, false);
  EXPECT_EQ(s.landmark(*id)->label, "chimney");
  EXPECT_FALSE(s.landmark(*id)->enabled);
  s.undo();
  EXPECT_TRUE(s.landmark(*id)->enabled);
  s.undo();
  EXPECT_EQ(s.landmark(*id)->label, "L" + std::to_string(*id));

  // Recapture at a later frame keeps the id, label and direction.
  const Vec3 d = s.landmark(*id)->directionC0;
  stepTo(s, 40);
  ASSERT_TRUE(s.recaptureLandmark(*id));
  EXPECT_EQ(s.landmark(*id)->captureTNs, s.frameTNs());
  EXPECT_LT(radToDeg(std::acos(std::min(1.0, s.landmark(*id)->directionC0.dot(d)))), 0.01);

  s.removeLandmark(*id);
  EXPECT_TRUE(s.site().landmarks.empty());
  EXPECT_FALSE(s.selectedLandmark());
  s.undo();
  EXPECT_EQ(s.site().landmarks.size(), 1u);
}

TEST(AuthoringLandmarks, SuggestionsCoverageAndValidatedExport) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  ASSERT_GT(s.suggestLandmarks(5), 0);
  ASSERT_LE(s.suggestions().size(), 5u);
  const CameraIntrinsics& cam = s.site().camera;
  for (const LandmarkCandidate& c : s.suggestions()) {
    EXPECT_GT(c.pixel.x(), 0);
    EXPECT_LT(c.pixel.x(), cam.width);
    EXPECT_FALSE(c.landmark.tmpl.empty());
  }
  const size_t offered = s.suggestions().size();
  s.rejectSuggestion(0);
  EXPECT_EQ(s.suggestions().size(), offered - 1);
  while (!s.suggestions().empty()) ASSERT_TRUE(s.acceptSuggestion(0));
  const int accepted = static_cast<int>(offered) - 1;
  ASSERT_EQ(static_cast<int>(s.site().landmarks.size()), accepted);

  // Coverage: every enabled landmark in one sector, all of them in the view's span.
  const std::vector<CoverageSector> sectors = s.landmarkCoverage(36);
  ASSERT_EQ(sectors.size(), 36u);
  int total = 0;
  const auto [centreDeg, halfDeg] = s.viewAzimuthSpanDeg();
  EXPECT_NEAR(centreDeg, s.thetaVW0Deg(), 0.05);  // the aligned view looks along theta_VW^0
  EXPECT_NEAR(halfDeg, 25.5, 0.01);
  for (const CoverageSector& sec : sectors) {
    total += sec.landmarks;
    if (sec.landmarks > 0) {
      EXPECT_GT(sec.toDeg, centreDeg - halfDeg - 10.0);
      EXPECT_LT(sec.fromDeg, centreDeg + halfDeg + 10.0);
    }
  }
  EXPECT_EQ(total, accepted);
  s.setLandmarkEnabled(s.site().landmarks[0].id, false);
  total = 0;
  for (const CoverageSector& sec : s.landmarkCoverage(12)) total += sec.landmarks;
  EXPECT_EQ(total, accepted - 1);

  // Export: validated, loads back with the landmarks; the document keeps its own path.
  const std::string exported = (dir / "exported.json").string();
  s.exportSite(exported);
  EXPECT_TRUE(validateSite(exported).empty());
  const Site back = loadSite(exported);
  ASSERT_EQ(back.landmarks.size(), s.site().landmarks.size());
  EXPECT_EQ(cv::norm(back.landmarks[1].tmpl, s.site().landmarks[1].tmpl, cv::NORM_L1), 0.0);
  EXPECT_NE(s.sitePath(), fs::absolute(exported).string());
  EXPECT_FALSE(fs::exists(exported + ".validate.tmp"));
  // Reopening the exported file to fine-tune it: calibrated, landmarks in place.
  AuthoringSession again(pausedOptions());
  again.open(exported);
  EXPECT_TRUE(again.site().calibrationInfo.calibrated);
  EXPECT_EQ(again.site().landmarks.size(), back.landmarks.size());

  // An invalid site is refused with the problem named, and nothing is written.
  Landmark broken = s.site().landmarks[0];
  broken.tmpl = cv::Mat(10, 10, CV_8UC1, cv::Scalar(5));
  s.document().execute(commands::replaceLandmark(broken));
  const std::string bad = (dir / "bad.json").string();
  try {
    s.exportSite(bad);
    ADD_FAILURE() << "exported an invalid site";
  } catch (const SiteFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/landmarks/0/template"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_FALSE(fs::exists(bad + ".validate.tmp"));
}

TEST(AuthoringLandmarks, LiveVerificationTracksAndPullsInjectedDriftBack) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  std::string why;
  EXPECT_FALSE(s.startVerification(&why));  // no landmark yet
  EXPECT_EQ(why, "no enabled landmark");
  ASSERT_GT(s.suggestLandmarks(6), 2);
  while (!s.suggestions().empty()) s.acceptSuggestion(0);
  ASSERT_TRUE(s.startVerification(&why)) << why;

  auto run = [&](int frames) {
    for (int i = 0; i < frames; ++i) {
      s.runner()->step();
      ASSERT_TRUE(s.waitForFrame(0.0));
      s.verification()->flush();
      s.verification()->poll();
    }
  };
  run(20);
  LiveVerification& v = *s.verification();
  ASSERT_TRUE(v.lastResult());
  EXPECT_GT(v.lastResult()->used, 2);
  EXPECT_EQ(v.landmarkCount(), static_cast<int>(s.site().landmarks.size()));
  ASSERT_FALSE(v.history().empty());
  ASSERT_TRUE(v.history().back().corrected);  // the simulator knows the truth
  EXPECT_LT(v.history().back().corrected->meanPx, 0.5);
  for (const LandmarkObservation& o : v.lastResult()->landmarks)
    if (o.used) {
      EXPECT_LT(o.residualPx, 0.5);
    }

  // Injected drift: the corrected overlay is off by it, then pulled back by the matches.
  v.injectDrift(0.6);
  const Mat3 truth = *s.frameTruthR_VW();
  EXPECT_NEAR(rotationAngleDeg(*s.correctedR_VW(), truth), 0.6, 0.1);
  run(1);
  EXPECT_GT(v.history().back().corrected->meanPx, 3.0);  // the frame matched with the offset
  run(30);
  EXPECT_LT(std::abs(v.correction().azimuthDeg), 0.05);
  EXPECT_LT(v.history().back().corrected->meanPx, 0.5);
  EXPECT_LT(rotationAngleDeg(*s.correctedR_VW(), *s.frameTruthR_VW()), 0.05);

  // A seek back restarts the tracking (its sensor history would go back in time).
  s.runner()->seek(5);
  while (s.frameIndex() != 5) ASSERT_TRUE(s.waitForFrame(0.0));
  ASSERT_NE(s.verification(), nullptr);
  EXPECT_LE(s.verification()->history().size(), 1u);
  run(5);
  ASSERT_TRUE(s.verification()->lastResult());
  EXPECT_GT(s.verification()->lastResult()->used, 2);
  EXPECT_LT(s.verification()->history().back().corrected->meanPx, 0.5);
}

}  // namespace
}  // namespace vantage
