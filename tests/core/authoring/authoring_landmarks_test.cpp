// The authoring tool's landmark work without a window (paper 3.2-3.3): clicks refined to
// the corner nearby, captures at the calibrated orientation, nudges and recaptures with
// undo, the selector's suggestions, the coverage strip, the validated export, and the live
// verification with the runtime's DriftCompensator on the simulator.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/authoring/authoring_session.h"
#include "core/site/site_file.h"
#include "core/site/site_warnings.h"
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
  while (s.source().frameIndex() < index || !s.source().hasFrame()) {
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  }
}

// Opens the demo and calibrates it during the hold.
void openCalibrated(AuthoringSession& s, const TempDir& dir) {
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  stepTo(s, 15);
  ASSERT_TRUE(s.calibration().capture());
}

// The strongest corners of the shown frame, well inside the image.
std::vector<Vec2> strongCorners(const AuthoringSession& s, int count) {
  std::vector<cv::Point2f> corners;
  const cv::Mat& image = s.source().frameImage();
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
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  stepTo(s, 15);
  const Result<int> uncalibrated = s.landmarks().addAt(Vec2(320, 240), true);
  EXPECT_FALSE(uncalibrated);  // not calibrated yet
  EXPECT_NE(uncalibrated.why().find("calibrate"), std::string::npos) << uncalibrated.why();
  ASSERT_TRUE(s.calibration().capture());

  const std::vector<Vec2> corners = strongCorners(s, 4);
  ASSERT_GE(corners.size(), 2u);
  const Vec2 corner = corners[0];
  // Clicks a few px off on either side reach the same sub-pixel corner.
  const Vec2 a = s.landmarks().refinePixel(corner + Vec2(2.0, -1.5));
  const Vec2 b = s.landmarks().refinePixel(corner + Vec2(-1.5, 2.0));
  EXPECT_LT((a - b).norm(), 0.1);
  EXPECT_LT((a - corner).norm(), 2.0);  // the corner measures differ by a px or so

  const Result<int> id = s.landmarks().addAt(corner + Vec2(2.0, -1.5), true);
  ASSERT_TRUE(id) << id.why();
  EXPECT_EQ(s.landmarks().selected(), *id);
  const Landmark* lm = s.landmarks().find(*id);
  ASSERT_NE(lm, nullptr);
  EXPECT_EQ(lm->tmpl.rows, s.site().matcher.templateSizePx);
  EXPECT_FALSE(lm->quality.weakTexture);
  // The captured direction, seen at the calibrated orientation, is the refined pixel.
  ASSERT_TRUE(s.landmarks().pixelOf(*id));
  EXPECT_LT((*s.landmarks().pixelOf(*id) - a).norm(), 0.05);
  // The true orientation of the frame sees the same direction there too (tilt error 0,
  // aligned view: the calibration is exact).
  const Projection truthSees =
      PinholeCamera(s.site().camera).project(*s.source().frameTruthR_VW() * lm->directionC0);
  EXPECT_LT((truthSees.pixel - a).norm(), 0.5);
  // Too near the border for the template: refused with the reason.
  const Result<int> border = s.landmarks().addAt(Vec2(3, 3), false);
  EXPECT_FALSE(border);
  EXPECT_FALSE(border.why().empty());
  EXPECT_EQ(s.site().landmarks.size(), 1u);
}

TEST(AuthoringLandmarks, NudgesAreOneUndoStepAndEditsUndo) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  const std::vector<Vec2> corners = strongCorners(s, 4);
  ASSERT_GE(corners.size(), 2u);
  const Result<int> id = s.landmarks().addAt(corners[0], false);
  ASSERT_TRUE(id);
  const Vec2 p0 = *s.landmarks().pixelOf(*id);
  const cv::Mat tmpl0 = s.landmarks().find(*id)->tmpl.clone();

  for (int i = 0; i < 3; ++i) ASSERT_TRUE(s.landmarks().nudge(*id, Vec2(1.0, 0.0)));
  ASSERT_TRUE(s.landmarks().nudge(*id, Vec2(0.0, 0.1)));
  EXPECT_LT((*s.landmarks().pixelOf(*id) - (p0 + Vec2(3.0, 0.1))).norm(), 0.02);
  // The template followed: it is no longer the one captured at p0.
  EXPECT_GT(cv::norm(s.landmarks().find(*id)->tmpl, tmpl0, cv::NORM_L1), 1000.0);
  EXPECT_EQ(s.files().document().undoDescription(), "Nudge landmark " + std::to_string(*id));

  s.undo();  // the whole run of nudges
  EXPECT_LT((*s.landmarks().pixelOf(*id) - p0).norm(), 1e-6);
  EXPECT_EQ(cv::norm(s.landmarks().find(*id)->tmpl, tmpl0, cv::NORM_L1), 0.0);
  s.undo();  // the add
  EXPECT_TRUE(s.site().landmarks.empty());
  s.redo();
  s.redo();
  EXPECT_LT((*s.landmarks().pixelOf(*id) - (p0 + Vec2(3.0, 0.1))).norm(), 0.02);

  s.landmarks().rename(*id, "chimney");
  s.landmarks().setEnabled(*id, false);
  EXPECT_EQ(s.landmarks().find(*id)->label, "chimney");
  EXPECT_FALSE(s.landmarks().find(*id)->enabled);
  s.undo();
  EXPECT_TRUE(s.landmarks().find(*id)->enabled);
  s.undo();
  EXPECT_EQ(s.landmarks().find(*id)->label, "L" + std::to_string(*id));

  // Recapture at a later frame keeps the id, label and direction.
  const Vec3 d = s.landmarks().find(*id)->directionC0;
  stepTo(s, 40);
  ASSERT_TRUE(s.landmarks().recapture(*id));
  EXPECT_EQ(s.landmarks().find(*id)->captureTNs, s.source().frameTNs());
  EXPECT_LT(radToDeg(std::acos(std::min(1.0, s.landmarks().find(*id)->directionC0.dot(d)))), 0.01);

  s.landmarks().remove(*id);
  EXPECT_TRUE(s.site().landmarks.empty());
  EXPECT_FALSE(s.landmarks().selected());
  s.undo();
  EXPECT_EQ(s.site().landmarks.size(), 1u);
}

TEST(AuthoringLandmarks, SuggestionsCoverageAndValidatedExport) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  const Result<int> suggested = s.landmarks().suggest(5);
  ASSERT_TRUE(suggested) << suggested.why();
  ASSERT_GT(*suggested, 0);
  ASSERT_LE(s.landmarks().suggestions().size(), 5u);
  const CameraIntrinsics& cam = s.site().camera;
  for (const LandmarkCandidate& c : s.landmarks().suggestions()) {
    EXPECT_GT(c.pixel.x(), 0);
    EXPECT_LT(c.pixel.x(), cam.width);
    EXPECT_FALSE(c.landmark.tmpl.empty());
  }
  const size_t offered = s.landmarks().suggestions().size();
  s.landmarks().rejectSuggestion(0);
  EXPECT_EQ(s.landmarks().suggestions().size(), offered - 1);
  while (!s.landmarks().suggestions().empty()) ASSERT_TRUE(s.landmarks().acceptSuggestion(0));
  const int accepted = static_cast<int>(offered) - 1;
  ASSERT_EQ(static_cast<int>(s.site().landmarks.size()), accepted);

  // Coverage: every enabled landmark in one sector, all of them in the view's span.
  const std::vector<CoverageSector> sectors = s.landmarks().coverage(36);
  ASSERT_EQ(sectors.size(), 36u);
  int total = 0;
  const auto [centreDeg, halfDeg] = s.landmarks().viewAzimuthSpanDeg();
  EXPECT_NEAR(centreDeg, s.calibration().thetaVW0Deg(),
              0.05);  // the aligned view looks along theta_VW^0
  EXPECT_NEAR(halfDeg, 25.5, 0.01);
  for (const CoverageSector& sec : sectors) {
    total += sec.landmarks;
    if (sec.landmarks > 0) {
      EXPECT_GT(sec.toDeg, centreDeg - halfDeg - 10.0);
      EXPECT_LT(sec.fromDeg, centreDeg + halfDeg + 10.0);
    }
  }
  EXPECT_EQ(total, accepted);
  s.landmarks().setEnabled(s.site().landmarks[0].id, false);
  total = 0;
  for (const CoverageSector& sec : s.landmarks().coverage(12)) total += sec.landmarks;
  EXPECT_EQ(total, accepted - 1);

  // Export: validated, loads back with the landmarks; the document keeps its own path.
  const std::string exported = (dir / "exported.json").string();
  ASSERT_TRUE(s.files().exportSite(exported));
  EXPECT_TRUE(validateSite(exported).empty());
  const Site back = loadSite(exported);
  ASSERT_EQ(back.landmarks.size(), s.site().landmarks.size());
  EXPECT_EQ(cv::norm(back.landmarks[1].tmpl, s.site().landmarks[1].tmpl, cv::NORM_L1), 0.0);
  EXPECT_NE(s.files().sitePath(), fs::absolute(exported).string());
  EXPECT_FALSE(fs::exists(exported + ".validate.tmp"));
  // Reopening the exported file to fine-tune it: calibrated, landmarks in place.
  AuthoringSession again(pausedOptions());
  ASSERT_TRUE(again.open(exported));
  EXPECT_TRUE(again.site().calibrationInfo.calibrated);
  EXPECT_EQ(again.site().landmarks.size(), back.landmarks.size());

  // An invalid site is refused with the problem named, and nothing is written.
  Landmark broken = s.site().landmarks[0];
  broken.tmpl = cv::Mat(10, 10, CV_8UC1, cv::Scalar(5));
  s.files().document().execute(commands::replaceLandmark(broken));
  const std::string bad = (dir / "bad.json").string();
  const Status refused = s.files().exportSite(bad);  // the SiteFileError's problems
  EXPECT_FALSE(refused) << "exported an invalid site";
  EXPECT_NE(refused.why().find("/landmarks/0/template"), std::string::npos) << refused.why();
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_FALSE(fs::exists(bad + ".validate.tmp"));
}

// The coverage strip's advice: sectors filled at known azimuths, the widest empty run and
// the turn to its middle, also across +-180.
TEST(AuthoringLandmarks, TheWidestCoverageGapAndTheTurnToIt) {
  auto sectorsWith = [](std::vector<int> filled) {
    std::vector<CoverageSector> s(24);
    for (int i = 0; i < 24; ++i) s[static_cast<size_t>(i)] = {-180.0 + 15 * i, -165.0 + 15 * i, 0};
    for (int i : filled) s[static_cast<size_t>(i)].landmarks = 1;
    return s;
  };
  EXPECT_FALSE(widestCoverageGap(sectorsWith({}), 0.0));
  std::vector<int> all(24);
  for (int i = 0; i < 24; ++i) all[static_cast<size_t>(i)] = i;
  EXPECT_FALSE(widestCoverageGap(sectorsWith(all), 0.0));
  // Landmarks in sectors 0..11 (azimuth -180..0) and 20 (120..135): the widest gap is
  // 0..120, eight sectors, its middle at 60.
  std::vector<int> filled = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 20};
  std::optional<CoverageGap> g = widestCoverageGap(sectorsWith(filled), -30.0);
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->fromDeg, 0.0);
  EXPECT_DOUBLE_EQ(g->toDeg, 120.0);
  EXPECT_DOUBLE_EQ(g->widthDeg, 120.0);
  EXPECT_DOUBLE_EQ(g->turnLeftDeg, 90.0);  // from -30 to 60: left
  g = widestCoverageGap(sectorsWith(filled), 150.0);
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->turnLeftDeg, -90.0);  // from 150 to 60: right
  // A gap across +-180: landmarks only in sectors 6..17 (-90..90).
  g = widestCoverageGap(sectorsWith({6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17}), 0.0);
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->fromDeg, 90.0);
  EXPECT_DOUBLE_EQ(g->toDeg, -90.0);
  EXPECT_DOUBLE_EQ(g->widthDeg, 180.0);
  EXPECT_NEAR(std::abs(g->turnLeftDeg), 180.0, 1e-9);
}

TEST(AuthoringLandmarks, AcceptingAllSuggestionsIsOneUndoStep) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  const Result<int> suggested = s.landmarks().suggest(4);
  ASSERT_TRUE(suggested) << suggested.why();
  ASSERT_GT(*suggested, 1);
  const Result<int> accepted = s.landmarks().acceptAllSuggestions();
  ASSERT_TRUE(accepted) << accepted.why();
  EXPECT_EQ(*accepted, *suggested);
  EXPECT_TRUE(s.landmarks().suggestions().empty());
  ASSERT_EQ(static_cast<int>(s.site().landmarks.size()), *suggested);
  EXPECT_EQ(s.files().document().undoDescription(),
            "Accept " + std::to_string(*suggested) + " suggested landmarks");
  s.undo();  // all of them
  EXPECT_TRUE(s.site().landmarks.empty());
  EXPECT_TRUE(s.site().calibrationInfo.calibrated);  // the capture before stays
  s.redo();
  EXPECT_EQ(static_cast<int>(s.site().landmarks.size()), *suggested);
  EXPECT_FALSE(s.landmarks().acceptAllSuggestions());  // none left
}

TEST(AuthoringLandmarks, LiveVerificationTracksAndPullsInjectedDriftBack) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  const Status noLandmark = s.verification().start();  // no landmark yet
  EXPECT_FALSE(noLandmark);
  EXPECT_EQ(noLandmark.why(), "no enabled landmark");
  const Result<int> suggested = s.landmarks().suggest(6);
  ASSERT_TRUE(suggested) << suggested.why();
  ASSERT_GT(*suggested, 2);
  while (!s.landmarks().suggestions().empty()) ASSERT_TRUE(s.landmarks().acceptSuggestion(0));
  const Status started = s.verification().start();
  ASSERT_TRUE(started) << started.why();

  auto run = [&](int frames) {
    for (int i = 0; i < frames; ++i) {
      s.source().stepOne();
      ASSERT_TRUE(s.waitForFrame(0.0));
      s.verification().flush();
    }
  };
  run(20);
  const LiveVerification& v = s.verification().live();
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
  s.verification().injectDrift(0.6);
  const Mat3 truth = *s.source().frameTruthR_VW();
  EXPECT_NEAR(rotationAngleDeg(*s.verification().correctedR_VW(), truth), 0.6, 0.1);
  run(1);
  EXPECT_GT(v.history().back().corrected->meanPx, 3.0);  // the frame matched with the offset
  run(30);
  EXPECT_LT(std::abs(v.correction().azimuthDeg), 0.05);
  EXPECT_LT(v.history().back().corrected->meanPx, 0.5);
  EXPECT_LT(rotationAngleDeg(*s.verification().correctedR_VW(), *s.source().frameTruthR_VW()),
            0.05);

  // A seek back restarts the tracking (its sensor history would go back in time).
  s.source().seek(5);
  while (s.source().frameIndex() != 5) ASSERT_TRUE(s.waitForFrame(0.0));
  ASSERT_TRUE(s.verification().running());
  EXPECT_LE(s.verification().live().history().size(), 1u);
  run(5);
  ASSERT_TRUE(s.verification().live().lastResult());
  EXPECT_GT(s.verification().live().lastResult()->used, 2);
  EXPECT_LT(s.verification().live().history().back().corrected->meanPx, 0.5);
}

// The verification keeps each landmark's match scores for export's "things that move"
// warning (core/replay/landmark_score_drift.h): still landmarks give none, and the scores
// outlive the stopped run until the next one starts.
TEST(AuthoringLandmarks, VerificationKeepsTheScoresForExportWarnings) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  openCalibrated(s, dir);
  const Result<int> suggested = s.landmarks().suggest(4);
  ASSERT_TRUE(suggested) << suggested.why();
  while (!s.landmarks().suggestions().empty()) ASSERT_TRUE(s.landmarks().acceptSuggestion(0));
  EXPECT_TRUE(s.verification().scoreLog().empty());
  ASSERT_TRUE(s.verification().start());
  for (int i = 0; i < 170; ++i) {  // 5.7 s of the hold
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0));
    s.verification().flush();
  }
  const std::vector<ScoreDrift> drifts = s.verification().scoreLog().drifts();
  ASSERT_EQ(drifts.size(), s.site().landmarks.size());
  for (const ScoreDrift& d : drifts) {
    EXPECT_GE(d.samples, kMinScoreSamples);
    EXPECT_LT(std::abs(d.change()), 0.05) << "landmark " << d.id;
  }
  EXPECT_TRUE(s.verification().scoreWarnings().empty());
  const std::vector<SiteWarning> exported = s.exportWarnings();
  EXPECT_EQ(exported.size(), siteWarnings(s.site()).size());

  s.verification().stop();
  EXPECT_EQ(s.verification().scoreLog().drifts().size(), drifts.size());
  ASSERT_TRUE(s.verification().start());
  EXPECT_TRUE(s.verification().scoreLog().empty());
}

}  // namespace
}  // namespace vantage
