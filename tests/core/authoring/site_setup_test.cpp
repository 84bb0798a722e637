// The Site panel's edits driven headless, as the panel drives them: each is one undo step,
// the source and the overlay follow (frames compared with the simulator's own rendering of
// the new settings), Save writes the site and the project, and every refusal says why.
#include "core/authoring/site_setup.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/authoring/authoring_session.h"
#include "core/authoring/project_source.h"
#include "core/io/recording.h"
#include "core/site/site_file.h"
#include "core/vision/wireframe.h"
#include "tests/core/demo_project_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

const std::string kCourtyard = std::string(VANTAGE_DATA_DIR) + "/courtyard.exr";

AuthoringSessionOptions pausedOptions() {
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  o.rememberedFoldersPath = "";
  return o;
}

void stepTo(AuthoringSession& s, int64_t frame) {
  while (s.source().frameIndex() < frame) {
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  }
}

// The simulator's own frame `index` for the project's settings and this camera.
cv::Mat simulatedFrame(const AuthoringSession& s, const CameraIntrinsics& camera, int64_t index) {
  Site site = s.site();
  site.camera = camera;
  SimulatorOptions o =
      simulatorOptionsFor(s.files().project().source.simulator, s.files().basePath(), site);
  Simulator sim(o);
  SourceStep step;
  for (int64_t i = 0; i <= index; ++i) EXPECT_TRUE(sim.next(step));
  return step.image;
}

double meanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d)[0];
}

double zncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat r;
  cv::matchTemplate(a, b, r, cv::TM_CCOEFF_NORMED);
  return r.at<float>(0, 0);
}

std::string allMessages(AuthoringSession& s) {
  std::string out;
  for (const std::string& m : s.messages().take()) out += m + "\n";
  return out;
}

// A square of lines in millimetres with z up: 4 m wide, 20 m north, from the ground to 4 m.
std::string writeMillimetreModel(const fs::path& path) {
  Wireframe w;
  w.name = "square";
  const Vec3 a(-2000, 20000, 0), b(2000, 20000, 0), c(2000, 20000, 4000), d(-2000, 20000, 4000);
  w.segments = {{a, b}, {b, c}, {c, d}, {d, a}};
  fs::create_directories(path.parent_path());
  saveWireframeGltf(w, path.string());
  return path.string();
}

// A small 2:1 panorama with texture everywhere.
std::string writePanorama(const fs::path& path) {
  cv::Mat image(256, 512, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);
  fs::create_directories(path.parent_path());
  cv::imwrite(path.string(), image);
  return path.string();
}

// Calibrated at the hold, with landmarks from the selector and one near the left edge.
int calibrateWithLandmarks(AuthoringSession& s) {
  stepTo(s, 10);
  EXPECT_TRUE(s.calibration().capture());
  const Result<int> suggested = s.landmarks().suggest(3);
  EXPECT_TRUE(suggested) << suggested.why();
  EXPECT_TRUE(s.landmarks().acceptAllSuggestions());
  const Result<int> edge = s.landmarks().addAt(Vec2(64, 240), false);
  EXPECT_TRUE(edge) << edge.why();
  return edge ? *edge : -1;
}

TEST(SiteSetup, ACameraChangeRestartsTheSourceWithItAndUndoes) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  stepTo(s, 3);
  const CameraIntrinsics before = s.site().camera;
  const CameraIntrinsics wide = CameraIntrinsics::fromFov(640, 480, 60.0, 46.0);

  ASSERT_TRUE(s.setup().setCamera(wide, LandmarkPolicy::kRefuse));  // no landmarks: done
  EXPECT_EQ(s.site().camera.fx, wide.fx);
  EXPECT_EQ(s.files().document().undoDescription(), "Set camera");
  EXPECT_TRUE(s.files().dirty());
  EXPECT_EQ(s.source().camera().fx, wide.fx);  // restarted at the same frame
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  EXPECT_EQ(s.source().frameIndex(), 3);
  EXPECT_LT(meanAbsDiff(s.source().frameImage(), simulatedFrame(s, wide, 3)), 4.0);
  EXPECT_GT(meanAbsDiff(s.source().frameImage(), simulatedFrame(s, before, 3)), 8.0);

  s.undo();
  EXPECT_EQ(s.site().camera.fx, before.fx);
  ASSERT_TRUE(s.waitForFrame(0.0));
  EXPECT_LT(meanAbsDiff(s.source().frameImage(), simulatedFrame(s, before, 3)), 4.0);
  s.redo();
  ASSERT_TRUE(s.trySave());
  EXPECT_FALSE(s.files().dirty());
  EXPECT_EQ(loadSite(s.files().sitePath()).camera.fx, wide.fx);

  // A camera that is no camera is refused with the reason.
  CameraIntrinsics bad = wide;
  bad.fx = -1;
  const Status refused = s.setup().setCamera(bad, LandmarkPolicy::kRecapture);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.why().find("fx"), std::string::npos) << refused.why();
}

TEST(SiteSetup, ACameraChangeWithLandmarksIsRefusedOrRecapturesThemInOneStep) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  const int edge = calibrateWithLandmarks(s);
  const std::vector<Landmark> before = s.site().landmarks;
  ASSERT_EQ(before.size(), 4u);
  const CameraIntrinsics oldCamera = s.site().camera;
  const CameraIntrinsics narrow = CameraIntrinsics::fromFov(640, 480, 36.0, 27.0);

  const Status refused = s.setup().setCamera(narrow, LandmarkPolicy::kRefuse);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.why().find("4 landmarks were captured through the current camera"),
            std::string::npos)
      << refused.why();
  EXPECT_EQ(s.site().camera.fx, oldCamera.fx);
  EXPECT_FALSE(s.setup().pendingCamera());

  // Recapture: the source runs the new camera first; the change is made at its first frame.
  ASSERT_TRUE(s.setup().setCamera(narrow, LandmarkPolicy::kRecapture));
  ASSERT_TRUE(s.setup().pendingCamera());
  EXPECT_EQ(s.site().camera.fx, oldCamera.fx);
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  ASSERT_FALSE(s.setup().pendingCamera());
  EXPECT_EQ(s.site().camera.fx, narrow.fx);
  const std::string report = allMessages(s);
  EXPECT_NE(report.find("disabled until recaptured"), std::string::npos) << report;

  // Each landmark seen in the new frame was captured through the new camera: its template
  // is what that camera sees in its direction (the old one, of another angular scale, is
  // not); the one near the old view's edge is outside the narrow view and disabled.
  const Mat3 R_VW = *s.calibration().calibratedR_VW();
  cv::Mat grey = s.source().frameImage();
  if (grey.channels() == 3) cv::cvtColor(grey, grey, cv::COLOR_BGR2GRAY);
  int recaptured = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    const Landmark& now = s.site().landmarks[i];
    ASSERT_EQ(now.id, before[i].id);
    EXPECT_EQ(now.directionC0, before[i].directionC0);
    if (now.id == edge) {
      EXPECT_FALSE(now.enabled);
      EXPECT_EQ(cv::norm(now.tmpl, before[i].tmpl, cv::NORM_INF), 0.0);
      continue;
    }
    if (!now.enabled) continue;  // a suggestion near the edge may be out of view too
    ++recaptured;
    cv::Mat patch;
    ASSERT_TRUE(sampleLandmarkPatch(grey, PinholeCamera(narrow), *TangentFrame::of(now.directionC0),
                                    R_VW, now.tmpl.size(), patch));
    EXPECT_GT(zncc(now.tmpl, patch), 0.99);
    EXPECT_LT(zncc(before[i].tmpl, patch), zncc(now.tmpl, patch) - 0.05);
  }
  EXPECT_GE(recaptured, 1);

  // One undo step brings back the camera and every landmark as it was.
  EXPECT_EQ(s.files().document().undoDescription().rfind("Change the camera, recapture", 0), 0u);
  s.undo();
  EXPECT_EQ(s.site().camera.fx, oldCamera.fx);
  ASSERT_EQ(s.site().landmarks.size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_TRUE(s.site().landmarks[i].enabled);
    EXPECT_EQ(cv::norm(s.site().landmarks[i].tmpl, before[i].tmpl, cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(s.source().camera().fx, oldCamera.fx);
}

TEST(SiteSetup, ANewTemplateSizeWithLandmarksIsRefusedOrRecapturesThem) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  const int edge = calibrateWithLandmarks(s);
  const size_t count = s.site().landmarks.size();
  SiteMatcher bigger = s.site().matcher;
  bigger.templateSizePx = 128;

  const Status refused = s.setup().setMatcher(bigger, LandmarkPolicy::kRefuse);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.why().find("templates of 50x50 px"), std::string::npos) << refused.why();
  EXPECT_EQ(s.site().matcher.templateSizePx, 50);

  ASSERT_TRUE(s.setup().setMatcher(bigger, LandmarkPolicy::kRecapture));
  EXPECT_EQ(s.site().matcher.templateSizePx, 128);
  for (const Landmark& lm : s.site().landmarks) {
    EXPECT_NE(lm.id, edge);  // 64 px from the border: no room for 128 x 128 px
    EXPECT_EQ(lm.tmpl.cols, 128);
    EXPECT_EQ(lm.tmpl.rows, 128);
  }
  EXPECT_LT(s.site().landmarks.size(), count);
  EXPECT_NE(allMessages(s).find("removed"), std::string::npos);
  ASSERT_TRUE(s.trySave());  // every template fits N: the site file takes it
  EXPECT_EQ(loadSite(s.files().sitePath()).matcher.templateSizePx, 128);
  s.undo();
  EXPECT_EQ(s.site().matcher.templateSizePx, 50);
  EXPECT_EQ(s.site().landmarks.size(), count);

  // m, n, the score and the mode leave the templates as they are: one plain step.
  SiteMatcher wider = s.site().matcher;
  wider.compensator.searchHalfWidthPx = 8;
  wider.compensator.mode = CorrectionMode::kFull;
  ASSERT_TRUE(s.setup().setMatcher(wider, LandmarkPolicy::kRefuse));
  EXPECT_EQ(s.site().matcher.compensator.searchHalfWidthPx, 8);
  EXPECT_EQ(s.files().document().undoDescription(), "Change matcher settings");
  wider.compensator.searchHalfWidthPx = 0;
  EXPECT_FALSE(s.setup().setMatcher(wider, LandmarkPolicy::kRefuse));
  wider.templateSizePx = 2;
  const Status tiny = s.setup().setMatcher(wider, LandmarkPolicy::kRecapture);
  ASSERT_FALSE(tiny);
  EXPECT_NE(tiny.why().find("4 to 256 px, got 2"), std::string::npos) << tiny.why();
}

TEST(SiteSetup, SimulatorSettingsAreUndoableCommandsSavedInTheProject) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  const std::string projectPath = test::copyDemoProject(dir);
  ASSERT_TRUE(s.open(projectPath));
  stepTo(s, 2);
  const std::string city = s.files().project().source.simulator.panorama;

  ASSERT_TRUE(s.setup().setPanorama(kCourtyard));
  EXPECT_EQ(s.files().project().source.simulator.panorama,
            fs::path(kCourtyard).lexically_normal().string());
  EXPECT_TRUE(s.files().dirty());
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  EXPECT_EQ(s.source().frameIndex(), 2);
  EXPECT_LT(meanAbsDiff(s.source().frameImage(), simulatedFrame(s, s.site().camera, 2)), 4.0);
  s.undo();
  EXPECT_EQ(s.files().project().source.simulator.panorama, city);
  EXPECT_FALSE(s.files().dirty());
  ASSERT_TRUE(s.waitForFrame(0.0));
  EXPECT_LT(meanAbsDiff(s.source().frameImage(), simulatedFrame(s, s.site().camera, 2)), 4.0);

  // Sensor profile and seed: another simulated sensor, with the mounting its settings give.
  ASSERT_TRUE(s.setup().setSensorProfile("mems"));
  ASSERT_TRUE(s.setup().setSeed(7));
  ASSERT_TRUE(s.setup().setSeed(8));  // typed digits: one step
  ASSERT_TRUE(s.waitForFrame(0.0));
  SimulatorOptions o =
      simulatorOptionsFor(s.files().project().source.simulator, projectPath, s.site());
  o.durationSec = 1.0;
  const Simulator truth(o);
  ASSERT_TRUE(s.source().simulatorTruth());
  EXPECT_LT((s.source().simulatorTruth()->R_VS - truth.R_VS()).norm(), 1e-12);
  EXPECT_EQ(s.files().document().undoDescription(), "Set the simulator's seed to 8");
  ASSERT_TRUE(s.trySave());
  const Project saved = loadProject(projectPath);
  EXPECT_EQ(saved.source.simulator.sensorProfile, "mems");
  EXPECT_EQ(saved.source.simulator.seed, 8u);
  s.undo();
  EXPECT_EQ(s.files().project().source.simulator.seed, 1u);
  s.undo();
  EXPECT_EQ(s.files().project().source.simulator.sensorProfile, "fog");
  ASSERT_TRUE(s.trySave());
  EXPECT_EQ(loadProject(projectPath).source.simulator.seed, 1u);

  test::writeText(dir / "notes.txt", "not an image");
  const Status text = s.setup().setPanorama((dir / "notes.txt").string());
  ASSERT_FALSE(text);
  EXPECT_NE(text.why().find("notes.txt"), std::string::npos) << text.why();
  const Status profile = s.setup().setSensorProfile("laser");
  ASSERT_FALSE(profile);
  EXPECT_NE(profile.why().find("unknown sensor profile 'laser'"), std::string::npos)
      << profile.why();
}

TEST(SiteSetup, ModelsAreAddedRemovedAndPlacedInUndoableSteps) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  const std::string projectPath = test::copyDemoProject(dir);
  ASSERT_TRUE(s.open(projectPath));
  SiteSetup& setup = s.setup();
  ASSERT_EQ(setup.models().size(), 1u);
  EXPECT_GT(setup.models()[0].segments, 0u);
  EXPECT_EQ(s.calibration().noModelAdvice(s.files().project().source), "");

  // Without the demo's model the calibration panel says how to align without one.
  ASSERT_TRUE(setup.removeModel(0));
  EXPECT_TRUE(s.wireframes().models().empty());
  const std::string advice = s.calibration().noModelAdvice(s.files().project().source);
  EXPECT_NE(advice.find("holds theta_VW^0 = -70 deg for the first 60 s"), std::string::npos)
      << advice;
  EXPECT_NE(advice.find("assistant's landmark clicks"), std::string::npos) << advice;
  EXPECT_NE(advice.find("trace a model first"), std::string::npos) << advice;
  EXPECT_NE(advice.find("Trace mode"), std::string::npos) << advice;
  s.undo();
  EXPECT_EQ(s.wireframes().models().size(), 1u);

  // A model in millimetres with z up, placed: its corners land where the placement says.
  const std::string square = writeMillimetreModel(dir / "models" / "square.gltf");
  ASSERT_TRUE(setup.addModel(square));
  ASSERT_EQ(setup.models().size(), 2u);
  EXPECT_EQ(setup.models()[1].path, "models/square.gltf");  // inside the project's folder
  ModelPlacement p;
  p.units = LengthUnit::kMillimetre;
  ASSERT_TRUE(setup.setModelPlacement(1, p));
  p.up = UpAxis::kZ;
  ASSERT_TRUE(setup.setModelPlacement(1, p));
  p.azimuthDeg = 90.0;
  p.positionM = Vec3(0, -1.5, 0);
  ASSERT_TRUE(setup.setModelPlacement(1, p));
  ASSERT_EQ(s.wireframes().models().size(), 2u);
  const WireframeSegment& first = s.wireframes().models()[1].segments[0];
  // (-2000, 20000, 0) mm z up is (-2, 0, -20) m; turned 90 deg left: (-20, 0, 2); lowered.
  EXPECT_LT((first.aW - Vec3(-20, -1.5, 2)).norm(), 1e-9) << first.aW.transpose();
  EXPECT_EQ(s.files().document().undoDescription(), "Place model square.gltf");
  ASSERT_TRUE(s.trySave());
  const Project saved = loadProject(projectPath);
  ASSERT_EQ(saved.models.size(), 2u);
  EXPECT_TRUE(saved.models[1].placement == p);
  s.undo();  // the three placements were one step
  EXPECT_TRUE(setup.models()[1].placement.isIdentity());
  EXPECT_LT((s.wireframes().models()[1].segments[0].aW - Vec3(-2000, 20000, 0)).norm(), 1e-9);
  s.undo();
  EXPECT_EQ(setup.models().size(), 1u);

  ASSERT_TRUE(setup.addModel(square));
  const std::string spelled = (dir / "models" / ".." / "models" / "square.gltf").string();
  const Status again = setup.addModel(spelled);
  ASSERT_FALSE(again);
  EXPECT_NE(again.why().find("drawn already"), std::string::npos) << again.why();
  test::writeText(dir / "model.obj", "v 0 0 0\n");
  const Status obj = setup.addModel((dir / "model.obj").string());
  ASSERT_FALSE(obj);
  EXPECT_NE(obj.why().find("not a glTF model"), std::string::npos) << obj.why();
  ModelPlacement nan;
  nan.rollDeg = std::nan("");
  EXPECT_FALSE(setup.setModelPlacement(1, nan));
}

TEST(SiteSetup, TheViewpointMovesTheOverlayAndCanBeTypedInAModelsCoordinates) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  SiteSetup& setup = s.setup();
  const Mat3 R = Ry(-70.0);
  ASSERT_FALSE(s.wireframes().vertices().empty());
  const WireframeVertex& v = s.wireframes().vertices().front();
  ASSERT_TRUE(setup.setViewpoint(Vec3(0.5, 0, 0)));
  ASSERT_TRUE(setup.setViewpoint(Vec3(1.0, 2.0, 3.0)));
  const Projection expected =
      PinholeCamera(s.site().camera).project(R * (v.pointW - Vec3(1.0, 2.0, 3.0)));
  const std::optional<Vec2> drawn = s.wireframes().vertexPixel(v.pointId, R);
  ASSERT_EQ(drawn.has_value(), expected.status != ProjectionStatus::kBehindCamera);
  if (drawn) {
    EXPECT_LT((*drawn - expected.pixel).norm(), 1e-9);
  }
  s.undo();  // both moves were one step
  EXPECT_EQ(s.site().viewpointW, Vec3::Zero());

  // In a model's own coordinates (millimetres, z up): the same point of W.
  const std::string square = writeMillimetreModel(dir / "square.gltf");
  ASSERT_TRUE(setup.addModel(square));
  ModelPlacement p;
  p.units = LengthUnit::kMillimetre;
  p.up = UpAxis::kZ;
  p.positionM = Vec3(5, 0, 0);
  ASSERT_TRUE(setup.setModelPlacement(1, p));
  ASSERT_TRUE(setup.setViewpointInModel(1, Vec3(0, 0, 1600)));  // 1.6 m above its origin
  EXPECT_LT((s.site().viewpointW - Vec3(5, 1.6, 0)).norm(), 1e-12);
  EXPECT_LT((*setup.viewpointInModel(1) - Vec3(0, 0, 1600)).norm(), 1e-9);
  ASSERT_TRUE(s.trySave());
  EXPECT_LT((loadSite(s.files().sitePath()).viewpointW - Vec3(5, 1.6, 0)).norm(), 1e-12);
  EXPECT_FALSE(setup.setViewpoint(Vec3(0, std::nan(""), 0)));
}

TEST(SiteSetup, ABareSiteOpensOnWhatItRecordsElseAsksAndRecordsTheAnswer) {
  TempDir dir;
  test::useStateDir(dir);
  const std::string panorama = writePanorama(dir / "spot" / "pano.png");
  Site bare;
  bare.name = "bare";
  const std::string sitePath = (dir / "spot" / "bare.site.json").string();
  saveSite(bare, sitePath);

  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(sitePath));
  EXPECT_TRUE(s.files().bare());
  EXPECT_TRUE(s.setup().needsSource());
  s.source().stepOne();
  EXPECT_FALSE(s.waitForFrame(0.0));  // no demo panorama behind the operator's back
  EXPECT_NE(s.source().error().find("no panorama named"), std::string::npos) << s.source().error();

  ASSERT_TRUE(s.setup().chooseSource(AuthoredWith::Kind::kPanorama, panorama));
  EXPECT_FALSE(s.setup().needsSource());
  ASSERT_TRUE(s.site().authoredWith);
  EXPECT_EQ(s.site().authoredWith->path, "pano.png");  // relative to the site's folder
  s.source().stepOne();
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  EXPECT_LT(meanAbsDiff(s.source().frameImage(), simulatedFrame(s, s.site().camera, 0)), 4.0);
  ASSERT_TRUE(s.trySave());

  // Opened again it runs on what it records, without asking.
  AuthoringSession again(pausedOptions());
  ASSERT_TRUE(again.open(sitePath));
  EXPECT_FALSE(again.setup().needsSource());
  EXPECT_EQ(again.files().project().source.kind, SourceKind::kSimulator);
  EXPECT_EQ(again.files().project().source.simulator.panorama, "pano.png");
  again.source().stepOne();
  ASSERT_TRUE(again.waitForFrame(0.0)) << again.source().error();

  // A recording of another camera is refused; one of the site's camera runs and is recorded.
  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(320, 240, 51.0);
  meta.source = "test";
  {
    RecordingWriter writer((dir / "small").string(), meta);
    writer.addSensor({0, Quat::Identity()});
    writer.addFrame(0, cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)));
    writer.finish();
  }
  const Status other =
      again.setup().chooseSource(AuthoredWith::Kind::kRecording, (dir / "small").string());
  ASSERT_FALSE(other);
  EXPECT_NE(other.why().find("camera mismatch"), std::string::npos) << other.why();
  meta.camera = bare.camera;
  {
    RecordingWriter writer((dir / "spot" / "rec").string(), meta);
    writer.addSensor({0, Quat::Identity()});
    writer.addSensor({50'000'000, Quat::Identity()});
    writer.addFrame(10'000'000, cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)));
    writer.finish();
  }
  ASSERT_TRUE(
      again.setup().chooseSource(AuthoredWith::Kind::kRecording, (dir / "spot" / "rec").string()));
  EXPECT_EQ(again.files().project().source.kind, SourceKind::kRecording);
  ASSERT_TRUE(again.trySave());
  EXPECT_EQ(loadSite(sitePath).authoredWith->kind, AuthoredWith::Kind::kRecording);
  EXPECT_EQ(loadSite(sitePath).authoredWith->path, "rec");
  AuthoringSession third(pausedOptions());
  ASSERT_TRUE(third.open(sitePath));
  EXPECT_EQ(third.files().project().source.kind, SourceKind::kRecording);
  third.source().stepOne();
  ASSERT_TRUE(third.waitForFrame(0.0)) << third.source().error();
  EXPECT_EQ(third.source().frameImage().at<uint8_t>(100, 100), 90);
  // On a recording the camera is the recording's: another one is refused, naming both.
  const Status wide = third.setup().setCamera(CameraIntrinsics::fromFov(640, 480, 60.0),
                                              LandmarkPolicy::kRecapture);
  ASSERT_FALSE(wide);
  EXPECT_NE(wide.why().find("the site's camera must be the recording's"), std::string::npos)
      << wide.why();
  ASSERT_TRUE(third.setup().recordingCamera());
  EXPECT_EQ(third.setup().recordingCamera()->fx, bare.camera.fx);

  // A bare site keeps models in the site file: inside its folder only.
  const std::string outside = writeMillimetreModel(dir / "elsewhere" / "square.gltf");
  const Status refused = third.setup().addModel(outside);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.why().find("names only files inside its folder"), std::string::npos)
      << refused.why();
  const std::string inside = writeMillimetreModel(dir / "spot" / "models" / "square.gltf");
  ASSERT_TRUE(third.setup().addModel(inside));
  ASSERT_EQ(third.site().models.size(), 1u);
  EXPECT_EQ(third.site().models[0].path, "models/square.gltf");
  EXPECT_EQ(third.wireframes().models().size(), 1u);
  ASSERT_TRUE(third.trySave());
  EXPECT_TRUE(validateSite(sitePath).empty());
  EXPECT_FALSE(third.setup().setModelPlacement(0, ModelPlacement{}));  // the file's own
}

}  // namespace
}  // namespace vantage
