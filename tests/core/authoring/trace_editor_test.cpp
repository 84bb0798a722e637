// Trace mode driven headless as the tool drives it: the demo project on a panorama of a
// known facade, the manual head turned to it, a polyline clicked a little off its edges,
// snapped on the shown frame, saved as a glTF model of the spot and added to the project;
// every edit one undo step, and every refusal says why.
#include "core/authoring/trace_editor.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "core/authoring/authoring_session.h"
#include "core/sensor/panorama.h"
#include "core/site/site_file.h"
#include "core/util/sha256.h"
#include "core/vision/wireframe.h"
#include "tests/core/authoring/manual_head_fixture.h"
#include "tests/core/demo_project_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

AuthoringSessionOptions pausedOptions() {
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  o.rememberedFoldersPath = "";
  return o;
}

void stepOne(AuthoringSession& s) {
  s.source().stepOne();
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
}

// A dark facade (60) on a bright sky (210) where the demo's head looks first (azimuth
// -70 deg): 200 m away, 70 m wide, from 20 m below the eye to 45 m above it.
constexpr double kFacadeAzimuthDeg = -70.0;
Vec3 facadeCornerW(int i) {  // bottom-left, top-left, top-right, bottom-right
  const double xs[4] = {-40, -40, 30, 30}, ys[4] = {-20, 45, 45, -20};
  return fromEuler(0, 0, kFacadeAzimuthDeg).transpose() * Vec3(xs[i], ys[i], -200);
}

bool facadeAt(const Mat3& R0, const Vec2& px, int w, int h) {
  const Vec3 d = R0 * Panorama::directionFromPixel(px, w, h);
  if (d.z() >= -1e-9) return false;
  const Vec3 p = d * (-200.0 / d.z());
  return p.x() >= -40 && p.x() <= 30 && p.y() >= -20 && p.y() <= 45;
}

// 4096 x 2048 (13.8 px/deg, the camera's 12.6): each pixel that an edge crosses is the
// average of 4 x 4 samples.
std::string writeFacadePanorama(const fs::path& path) {
  constexpr int kW = 4096, kH = 2048;
  const Mat3 R0 = fromEuler(0, 0, kFacadeAzimuthDeg);
  cv::Mat corners(kH + 1, kW + 1, CV_8UC1);
  for (int v = 0; v <= kH; ++v)
    for (int u = 0; u <= kW; ++u)
      corners.at<uint8_t>(v, u) = facadeAt(R0, Vec2(u - 0.5, v - 0.5), kW, kH);
  cv::Mat img(kH, kW, CV_8UC1);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const int n = corners.at<uint8_t>(v, u) + corners.at<uint8_t>(v, u + 1) +
                    corners.at<uint8_t>(v + 1, u) + corners.at<uint8_t>(v + 1, u + 1);
      int dark = 16 * n / 4;
      if (n != 0 && n != 4) {
        dark = 0;
        for (int k = 0; k < 16; ++k)
          dark +=
              facadeAt(R0, Vec2(u - 0.375 + 0.25 * (k % 4), v - 0.375 + 0.25 * (k / 4)), kW, kH);
      }
      img.at<uint8_t>(v, u) = static_cast<uint8_t>(210 - 150 * dark / 16);
    }
  }
  EXPECT_TRUE(cv::imwrite(path.string(), img));
  return path.string();
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

struct FacadeSpot {
  TempDir dir;
  std::string project;
  AuthoringSession session{pausedOptions()};
  Mat3 R_VW = Mat3::Identity();  // the manual head's, true
  PinholeCamera camera{CameraIntrinsics::paperCamera()};

  FacadeSpot() {
    test::useStateDir(dir);
    project = test::copyDemoProject(dir);
    const std::string pano = writeFacadePanorama(dir / "facade.png");
    EXPECT_TRUE(session.open(project));
    stepOne(session);
    EXPECT_TRUE(session.setup().setPanorama(pano));
    session.setManualHead(true);
    stepOne(session);
    stepOne(session);
    R_VW = *session.source().frameTruthR_VW();
    camera = PinholeCamera(session.site().camera);
  }
  // Where a world point is seen in the shown frame.
  Vec2 seen(const Vec3& pW) const { return camera.project(R_VW * pW).pixel; }
};

TEST(TraceEditor, TracesAFacadeSnapsItAndSavesItAsAModelOfTheSpot) {
  FacadeSpot spot;
  AuthoringSession& s = spot.session;
  TraceEditor& trace = s.trace();
  ASSERT_TRUE(trace.viewR_VW()) << trace.viewR_VW().why();
  EXPECT_LT(angleDeg(trace.viewR_VW()->row(2).transpose(), spot.R_VW.row(2).transpose()), 1e-5);
  trace.setMode(true);

  // The outline clicked by eye: each corner up to 2 px off, the bottom ends 15 px above the
  // bottom.
  const Vec2 offPx[4] = {Vec2(1.5, -15.0), Vec2(-1.6, 1.8), Vec2(2.0, -1.4), Vec2(-1.2, -15.0)};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(i)) + offPx[i]));
    EXPECT_EQ(s.files().document().undoDescription(),
              "Trace vertex " + std::to_string(i + 1) + " of polyline 1");
  }
  EXPECT_EQ(trace.state().open, 0);
  ASSERT_TRUE(trace.endPolyline());
  EXPECT_EQ(trace.state().open, -1);
  EXPECT_EQ(trace.segmentCount(), 3u);
  trace.update();
  ASSERT_EQ(trace.fittedCount(), 3u);
  for (int i = 0; i < 3; ++i) {
    const GreatCircleFit fit = trace.fitOf(0, i);
    EXPECT_TRUE(fit.ok) << fit.why;
    std::printf("segment %d: %d/%d edge points, rms %.3f px\n", i, fit.inliers, fit.tried,
                fit.rmsPx);
  }
  const std::vector<Vec3> snapped = trace.snapped(0);
  ASSERT_EQ(snapped.size(), 4u);
  for (int i : {1, 2}) {  // the roof corners, where the fitted edges meet
    const double px =
        (spot.seen(snapped[static_cast<size_t>(i)]) - spot.seen(facadeCornerW(i))).norm();
    std::printf("corner %d: clicked %.2f px off, snapped %.3f px off\n", i, offPx[i].norm(), px);
    EXPECT_LT(px, 0.15) << "corner " << i;
  }
  // The drawing: every segment fitted, snapped where the edges are.
  const std::vector<TraceSegmentDrawing> drawn = trace.drawingAt(spot.R_VW);
  ASSERT_EQ(drawn.size(), 3u);
  for (const TraceSegmentDrawing& d : drawn) {
    EXPECT_TRUE(d.fitted);
    EXPECT_GE(d.tracedPx.size(), 2u);
    EXPECT_GE(d.snappedPx.size(), 2u);
  }
  EXPECT_EQ(trace.vertexNear(spot.seen(facadeCornerW(1)) + offPx[1], 3.0), TraceVertex(0, 1));
  EXPECT_EQ(trace.vertexNear(Vec2(5, 5), 3.0), std::nullopt);

  // 200 m away, and saved: a model of the project, drawn at once.
  ASSERT_TRUE(trace.setDistanceM(0, 150.0));
  ASSERT_TRUE(trace.setDistanceM(0, 200.0));
  EXPECT_EQ(s.files().document().undoDescription(), "Set polyline 1 at 200 m");
  s.undo();  // both distance changes are one step
  EXPECT_EQ(trace.state().polylines[0].distanceM, TraceEditor::kDefaultDistanceM);
  s.redo();
  EXPECT_EQ(trace.state().polylines[0].distanceM, 200.0);
  const size_t modelsBefore = s.files().project().models.size();
  const Result<std::string> saved = trace.save("traced facade");
  ASSERT_TRUE(saved) << saved.why();
  EXPECT_EQ(*saved, (spot.dir / "traced facade.gltf").string());
  EXPECT_EQ(s.files().project().models.size(), modelsBefore + 1);
  EXPECT_EQ(s.files().project().models.back().path, "traced facade.gltf");
  EXPECT_EQ(s.wireframes().models().size(), modelsBefore + 1);
  const Wireframe w = loadWireframe(*saved);
  ASSERT_EQ(w.segments.size(), 3u);
  const Vec3 eye = s.site().viewpointW;
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR((w.segments[i].aW - eye).norm(), 200.0, 1e-3);
    if (i + 1 < 3) {
      EXPECT_LT((w.segments[i].bW - w.segments[i + 1].aW).norm(), 1e-4) << i;
    }
  }
  // The roof line's ends are the facade's roof corners, seen from the viewpoint.
  EXPECT_LT(angleDeg(w.segments[1].aW - eye, facadeCornerW(1)), 0.01);
  EXPECT_LT(angleDeg(w.segments[1].bW - eye, facadeCornerW(2)), 0.01);
  std::printf("saved roof corners %.4f and %.4f deg from the truth\n",
              angleDeg(w.segments[1].aW - eye, facadeCornerW(1)),
              angleDeg(w.segments[1].bW - eye, facadeCornerW(2)));

  // Save writes the project with the model; opening it draws the model.
  ASSERT_TRUE(s.trySave());
  const Project reread = loadProject(spot.project);
  EXPECT_EQ(reread.models.back().path, "traced facade.gltf");

  // A second polyline (the bottom edge, 1 vertex dropped by Backspace), saved over the same
  // file: drawn anew.
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(0)) + Vec2(3, 1)));
  ASSERT_TRUE(trace.click(Vec2(3, 3)));
  ASSERT_TRUE(trace.deleteLastVertex());
  EXPECT_EQ(trace.state().polylines[1].verticesW.size(), 1u);
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(3)) + Vec2(-3, 1)));
  ASSERT_TRUE(trace.endPolyline());
  trace.update();
  EXPECT_TRUE(trace.fitOf(1, 0).ok) << trace.fitOf(1, 0).why;
  ASSERT_TRUE(trace.save("traced facade"));
  EXPECT_EQ(s.files().project().models.size(), modelsBefore + 1);
  EXPECT_EQ(loadWireframe(*saved).segments.size(), 4u);
  size_t drawnSegments = 0;
  for (const Wireframe& m : s.wireframes().models()) drawnSegments += m.segments.size();
  size_t fileSegments = 0;
  for (size_t i = 0; i < s.wireframes().files().size(); ++i)
    fileSegments += s.wireframes().fileModel(i)->segments.size();
  EXPECT_EQ(drawnSegments, fileSegments);
  EXPECT_EQ(s.wireframes().fileModel(modelsBefore)->segments.size(), 4u);

  // Undo goes back through the trace: the add of the model, then the edits.
  while (s.files().project().models.size() > modelsBefore) s.undo();
  EXPECT_EQ(trace.state().polylines.size(), 1u);
  EXPECT_EQ(s.wireframes().models().size(), modelsBefore);
  s.undo();  // the distance
  s.undo();  // the end of polyline 1
  EXPECT_EQ(trace.state().open, 0);
  s.undo();  // its last vertex
  EXPECT_EQ(trace.state().polylines[0].verticesW.size(), 3u);
  s.redo();
  EXPECT_EQ(trace.state().polylines[0].verticesW.size(), 4u);
}

TEST(TraceEditor, EditsAreUndoableAndRefusalsSayWhy) {
  FacadeSpot spot;
  AuthoringSession& s = spot.session;
  TraceEditor& trace = s.trace();
  ASSERT_TRUE(trace.click(Vec2(100, 100)));
  ASSERT_TRUE(trace.click(Vec2(300, 110)));
  ASSERT_TRUE(trace.click(Vec2(320, 300)));
  // A drag: many moves of one vertex, one undo step.
  const Vec3 before = trace.state().polylines[0].verticesW[1];
  for (int k = 1; k <= 5; ++k) ASSERT_TRUE(trace.moveVertex({0, 1}, Vec2(300 + k, 110 + k)));
  EXPECT_EQ(s.files().document().undoDescription(), "Move traced vertex 2 of polyline 1");
  EXPECT_LT((spot.seen(trace.state().polylines[0].verticesW[1]) - Vec2(305, 115)).norm(), 1e-6);
  s.undo();
  EXPECT_EQ(trace.state().polylines[0].verticesW[1], before);
  // Deleting the middle vertex joins its neighbours; a polyline left with one vertex goes.
  ASSERT_TRUE(trace.endPolyline());
  ASSERT_TRUE(trace.deleteVertex({0, 1}));
  EXPECT_EQ(trace.state().polylines[0].verticesW.size(), 2u);
  ASSERT_TRUE(trace.deleteVertex({0, 0}));
  EXPECT_TRUE(trace.state().polylines.empty());
  s.undo();
  EXPECT_EQ(trace.state().polylines.size(), 1u);
  ASSERT_TRUE(trace.deletePolyline(0));
  EXPECT_TRUE(trace.state().polylines.empty());

  // A single click ended is dropped.
  ASSERT_TRUE(trace.click(Vec2(50, 60)));
  ASSERT_TRUE(trace.endPolyline());
  EXPECT_TRUE(trace.state().polylines.empty());

  EXPECT_NE(trace.click(Vec2(-30, 10)).why().find("outside the image"), std::string::npos);
  EXPECT_FALSE(trace.endPolyline());
  EXPECT_FALSE(trace.deleteVertex({3, 0}));
  EXPECT_NE(trace.setDistanceM(0, 5).why().find("no polyline 1"), std::string::npos);
  EXPECT_FALSE(trace.setNewDistanceM(-1));
  EXPECT_EQ(trace.fitOptions().searchPx, 5.0);
  GreatCircleFitOptions wide = trace.fitOptions();
  wide.searchPx = 80;
  EXPECT_NE(trace.setFitOptions(wide).why().find("0.5 to 50 px"), std::string::npos);
  EXPECT_NE(trace.save("empty").why().find("nothing to save"), std::string::npos);
  ASSERT_TRUE(trace.click(Vec2(100, 100)));
  ASSERT_TRUE(trace.click(Vec2(300, 110)));
  EXPECT_NE(trace.save("").why().find("name"), std::string::npos);
  EXPECT_NE(trace.save("a/b").why().find("letters, digits"), std::string::npos);
  // A file of that name that is not a model of the spot is not overwritten.
  std::ofstream(spot.dir / "notes.gltf") << "mine";
  const Result<std::string> refused = trace.save("notes");
  EXPECT_NE(refused.why().find("exists and is not one of the spot's models"), std::string::npos)
      << refused.why();
  std::ifstream in(spot.dir / "notes.gltf");
  std::string kept;
  in >> kept;
  EXPECT_EQ(kept, "mine");

  // Many segments are fitted a few at a time, new ones first: the frame loop stays quick.
  ASSERT_TRUE(trace.clear());
  for (int i = 0; i <= 15; ++i) ASSERT_TRUE(trace.click(Vec2(40 + 35 * i, 200 + 40 * (i % 2))));
  ASSERT_EQ(trace.segmentCount(), 15u);
  auto looked = [&] {
    size_t n = 0;
    for (int i = 0; i < 15; ++i) n += trace.fitOf(0, i).why != "not fitted yet";
    return n;
  };
  EXPECT_EQ(looked(), 0u);
  trace.setMode(true);
  trace.update();
  EXPECT_EQ(looked(), TraceEditor::kFitsPerUpdate);
  trace.update();
  EXPECT_EQ(looked(), 15u);

  // Without an orientation (scripted head, not calibrated), clicks are refused with what to do.
  s.setManualHead(false);
  stepOne(s);
  const Status refusedClick = trace.click(Vec2(100, 100));
  EXPECT_NE(refusedClick.why().find("calibrate first"), std::string::npos) << refusedClick.why();
}

// A model traced in an earlier session is not written over by a new trace of the same
// name: it is loaded into the trace (its polylines as they were saved), edited, saved again.
TEST(TraceEditor, AModelTracedEarlierIsLoadedBeforeItIsSavedAgain) {
  FacadeSpot spot;
  AuthoringSession& s = spot.session;
  s.trace().setMode(true);
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(s.trace().click(spot.seen(facadeCornerW(i)) + Vec2(1, 1)));
  ASSERT_TRUE(s.trace().endPolyline());
  ASSERT_TRUE(s.trace().click(Vec2(100, 400)));
  ASSERT_TRUE(s.trace().click(Vec2(300, 420)));
  ASSERT_TRUE(s.trace().setDistanceM(1, 50.0));
  s.trace().update();
  const Result<std::string> saved = s.trace().save("traced");
  ASSERT_TRUE(saved) << saved.why();
  const Wireframe before = loadWireframe(*saved);
  ASSERT_TRUE(s.trySave());

  // Save (Ctrl+S) takes the trace to its model too.
  EXPECT_FALSE(s.trace().unsaved());
  ASSERT_TRUE(s.trace().click(Vec2(400, 300)));
  ASSERT_TRUE(s.trace().click(Vec2(450, 300)));
  EXPECT_TRUE(s.trace().unsaved());
  ASSERT_TRUE(s.trySave());
  EXPECT_FALSE(s.trace().unsaved());
  EXPECT_EQ(loadWireframe(*saved).segments.size(),
            before.segments.size() + 2);  // polyline 2 goes on
  s.undo();                               // back to the model as first saved
  s.undo();
  ASSERT_TRUE(s.trySave());
  EXPECT_EQ(loadWireframe(*saved).segments.size(), before.segments.size());

  ASSERT_TRUE(s.open(spot.project));  // a later session: the trace is empty
  stepOne(s);
  s.setManualHead(true);
  stepOne(s);
  TraceEditor& trace = s.trace();
  EXPECT_TRUE(trace.state().polylines.empty());
  ASSERT_TRUE(trace.click(Vec2(200, 200)));
  ASSERT_TRUE(trace.click(Vec2(250, 200)));
  // A trace never saved as a model is not lost unasked: Save in the question keeps it.
  EXPECT_TRUE(trace.unsaved());
  s.unsavedWork().requestQuit();
  ASSERT_EQ(s.unsavedWork().question(), GuardedAction::kQuit);
  s.unsavedWork().answer(UnsavedAnswer::kSave);
  EXPECT_FALSE(s.unsavedWork().quitApproved());
  std::string said;
  for (const std::string& m : s.messages().take()) said += m;
  EXPECT_NE(said.find("not saved as a model yet"), std::string::npos) << said;
  const Result<std::string> refused = trace.save("traced");
  EXPECT_NE(refused.why().find("did not make: Load it"), std::string::npos) << refused.why();
  EXPECT_EQ(loadWireframe(*saved).segments.size(), before.segments.size());

  const Result<size_t> loaded = trace.load("traced");
  ASSERT_TRUE(loaded) << loaded.why();
  EXPECT_EQ(*loaded, 2u);
  EXPECT_EQ(s.files().document().undoDescription(), "Load traced.gltf into the trace");
  ASSERT_EQ(trace.state().polylines.size(), 2u);
  EXPECT_EQ(trace.state().polylines[0].verticesW.size(), 4u);
  EXPECT_EQ(trace.state().polylines[1].verticesW.size(), 2u);
  EXPECT_NEAR(trace.state().polylines[0].distanceM, 100.0, 1e-4);
  EXPECT_NEAR(trace.state().polylines[1].distanceM, 50.0, 1e-4);
  const Vec3 eye = s.site().viewpointW;
  EXPECT_LT(angleDeg(trace.state().polylines[0].verticesW[1], before.segments[0].bW - eye), 1e-4);
  // Saved again unedited, with the trace's fits of this frame: the same model.
  trace.setMode(true);
  trace.update();
  ASSERT_TRUE(trace.save("traced"));
  const Wireframe again = loadWireframe(*saved);
  ASSERT_EQ(again.segments.size(), before.segments.size());
  for (size_t i = 0; i < again.segments.size(); ++i)
    EXPECT_LT((again.segments[i].aW - before.segments[i].aW).norm(), 0.01) << i;
  s.undo();  // the load, and what was there before it
  EXPECT_EQ(trace.state().polylines.size(), 1u);
  EXPECT_NE(trace.load("missing").why().find("missing.gltf"), std::string::npos);
}

// A bare site (no project) keeps the traced model in its site file, with the file's hash,
// which a second save brings up to date.
TEST(TraceEditor, ABareSiteKeepsTheTracedModelInItsSiteFile) {
  TempDir dir;
  test::useStateDir(dir);
  const std::string pano = writeFacadePanorama(dir / "facade.png");
  const std::string sitePath = (dir / "bare.site.json").string();
  saveSite(Site{}, sitePath);
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(sitePath));
  ASSERT_TRUE(s.files().bare());
  ASSERT_TRUE(s.setup().chooseSource(AuthoredWith::Kind::kPanorama, pano));
  stepOne(s);
  s.setManualHead(true);
  // The switch restarts the source: two frames first, so that the frame shown is the manual
  // head's (in the sanitizer build the next one still came from the scripted head, and the
  // turn below was taken from it).
  stepOne(s);
  stepOne(s);
  s.source().turnHead(kFacadeAzimuthDeg - toEuler(*s.source().frameTruthR_VW()).azimuthDeg, 0);
  for (int i = 0; i < 30 && std::abs(toEuler(*s.source().frameTruthR_VW()).azimuthDeg -
                                     kFacadeAzimuthDeg) > 0.01;
       ++i)
    stepOne(s);
  ASSERT_NEAR(toEuler(*s.source().frameTruthR_VW()).azimuthDeg, kFacadeAzimuthDeg, 0.01);
  const Mat3 R = *s.source().frameTruthR_VW();
  const PinholeCamera camera(s.site().camera);
  TraceEditor& trace = s.trace();
  trace.setMode(true);
  for (int i : {0, 1, 2})
    ASSERT_TRUE(trace.click(camera.project(R * facadeCornerW(i)).pixel + Vec2(0, 1)));
  trace.update();
  EXPECT_EQ(trace.fittedCount(), 2u);
  const Result<std::string> saved = trace.save("facade");
  ASSERT_TRUE(saved) << saved.why();
  ASSERT_EQ(s.site().models.size(), 1u);
  EXPECT_EQ(s.site().models[0].path, "facade.gltf");
  EXPECT_EQ(s.site().models[0].sha256, *sha256FileHex(*saved));
  ASSERT_TRUE(trace.click(camera.project(R * facadeCornerW(3)).pixel + Vec2(0, -20)));
  ASSERT_TRUE(trace.save("facade"));
  EXPECT_EQ(loadWireframe(*saved).segments.size(), 3u);
  EXPECT_EQ(s.site().models[0].sha256, *sha256FileHex(*saved));
  EXPECT_EQ(s.wireframes().fileModel(0)->segments.size(), 3u);
  ASSERT_TRUE(s.trySave());
  EXPECT_TRUE(validateSite(sitePath).empty());
}

}  // namespace
}  // namespace vantage

namespace vantage {
namespace {

// A view turned away from where tracing began is registered to the segments snapped there:
// calibrated at the facade with theta_SV 2 deg off, the sensor is wrong once the head
// pitches and rolls, and the trace is not.
TEST(TraceEditor, ATurnedViewIsRegisteredToTheSegmentsSnappedBefore) {
  FacadeSpot spot;
  AuthoringSession& s = spot.session;
  TraceEditor& trace = s.trace();
  test::stepFrames(s, 3);
  ASSERT_TRUE(s.calibration().capture());
  s.calibration().setThetaSV(s.site().calibration.thetaSVDeg + 2.0);
  trace.setMode(true);
  spot.R_VW = *s.source().frameTruthR_VW();
  const Vec2 offPx[3] = {Vec2(1.5, -15.0), Vec2(-1.6, 1.8), Vec2(2.0, -1.4)};
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(i)) + offPx[i]));
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(3)) + Vec2(-1.2, -15.0)));
  ASSERT_TRUE(trace.endPolyline());
  trace.update();
  ASSERT_EQ(trace.fittedCount(), 3u);
  const std::vector<Vec3> before = trace.snapped(0);

  test::HeadPose at;
  test::turnHeadTo(s, at, {4.0, 6.0, 5.0}, 3);
  spot.R_VW = *s.source().frameTruthR_VW();
  const double sensorOffDeg = radToDeg(
      Eigen::AngleAxisd(*s.calibration().calibratedR_VW() * spot.R_VW.transpose()).angle());
  trace.update();
  const ViewRegistration* r = trace.registration();
  ASSERT_NE(r, nullptr);
  ASSERT_TRUE(r->ok) << r->why;
  EXPECT_EQ(r->axes, 3);
  EXPECT_EQ(r->circles, 3);
  const double tracedOffDeg =
      radToDeg(Eigen::AngleAxisd(*trace.viewR_VW() * spot.R_VW.transpose()).angle());
  std::printf("turned view: the sensor %.3f deg off, registered %.4f deg off (rms %.4f deg)\n",
              sensorOffDeg, tracedOffDeg, r->rmsDeg);
  EXPECT_GT(sensorOffDeg, 0.15);  // what the registration has to correct
  EXPECT_LT(tracedOffDeg, 0.03);
  // The snapped segments keep the fits of the frame they were traced on.
  const std::vector<Vec3> after = trace.snapped(0);
  for (size_t i = 0; i < before.size(); ++i) EXPECT_LT(angleDeg(before[i], after[i]), 1e-9);

  // The bottom edge clicked here lands on the facade's bottom corners.
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(0)) + Vec2(3, 1)));
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(3)) + Vec2(-3, 1)));
  ASSERT_TRUE(trace.endPolyline());
  trace.update();
  ASSERT_TRUE(trace.fitOf(1, 0).ok) << trace.fitOf(1, 0).why;
  const Vec3 normal = facadeCornerW(0).cross(facadeCornerW(3)).normalized();
  for (const Vec3& v : trace.snapped(1)) {
    const double offDeg = std::abs(90.0 - angleDeg(v, normal));
    std::printf("bottom edge vertex %.4f deg off the edge\n", offDeg);
    EXPECT_LT(offDeg, 0.03);
  }
}

}  // namespace
}  // namespace vantage

namespace vantage {
namespace {

// A typed orientation is what clicks are taken at, before the sensor's; a wrong one is
// traced into the model as typed (1 deg of azimuth here), and bad numbers are refused.
TEST(TraceEditor, ClicksAreTakenAtATypedOrientation) {
  FacadeSpot spot;
  AuthoringSession& s = spot.session;
  TraceEditor& trace = s.trace();
  trace.setMode(true);
  const EulerZXY e = toEuler(spot.R_VW);
  const Status nan =
      trace.setTypedOrientation(EulerZXY{0, std::numeric_limits<double>::quiet_NaN(), 0});
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.why().find("finite"), std::string::npos) << nan.why();
  EXPECT_FALSE(trace.setTypedOrientation(EulerZXY{0, 95, 0}));
  EXPECT_FALSE(trace.typedOrientation());
  ASSERT_TRUE(trace.setTypedOrientation(EulerZXY{e.rollDeg, e.pitchDeg, e.azimuthDeg + 1.0}));
  const Mat3 typed = fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + 1.0);
  ASSERT_TRUE(trace.viewR_VW());
  EXPECT_LT(radToDeg(Eigen::AngleAxisd(*trace.viewR_VW() * typed.transpose()).angle()), 1e-9);
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(i)) + Vec2(1.0, i == 0 || i == 3 ? -15 : 1)));
  ASSERT_TRUE(trace.endPolyline());
  trace.update();
  ASSERT_EQ(trace.fittedCount(), 3u);
  // The roof corners where the typed view says they are: the true ones turned by its error.
  const std::vector<Vec3> snapped = trace.snapped(0);
  for (int i : {1, 2}) {
    const Vec3 asTyped = typed.transpose() * spot.R_VW * facadeCornerW(i);
    const double offDeg = angleDeg(snapped[static_cast<size_t>(i)], asTyped);
    std::printf("corner %d: %.4f deg from where the typed view puts it, %.3f from the truth\n", i,
                offDeg, angleDeg(snapped[static_cast<size_t>(i)], facadeCornerW(i)));
    EXPECT_LT(offDeg, 0.02);
  }
  ASSERT_TRUE(trace.setTypedOrientation(std::nullopt));
  EXPECT_LT(radToDeg(Eigen::AngleAxisd(*trace.viewR_VW() * spot.R_VW.transpose()).angle()), 1e-6);
}

}  // namespace
}  // namespace vantage

namespace vantage {
namespace {

TEST(TraceSurface, DistancesOnTheGroundAndOnAFacade) {
  const Vec3 down10 = fromEuler(0, -10, 30).transpose() * Vec3(0, 0, -1);  // 10 deg below
  const Vec3 up5 = fromEuler(0, 5, 30).transpose() * Vec3(0, 0, -1);
  const auto ground = distancesOnSurfaceM({down10}, TraceSurface::kGround, 1.6);
  ASSERT_TRUE(ground) << ground.why();
  EXPECT_NEAR((*ground)[0] * std::sin(degToRad(10.0)), 1.6, 1e-9);
  const auto above = distancesOnSurfaceM({down10, up5}, TraceSurface::kGround, 1.6);
  ASSERT_FALSE(above);
  EXPECT_EQ(above.why(), "vertex 2 is not below the horizon: it cannot lie on the ground");
  // A facade 50 m away facing the middle of two directions 20 deg either side of it.
  const Vec3 left = fromEuler(0, 0, 20).transpose() * Vec3(0, 0, -1);
  const Vec3 right = fromEuler(0, 0, -20).transpose() * Vec3(0, 0, -1);
  const auto facade = distancesOnSurfaceM({left, right}, TraceSurface::kFacade, 50.0);
  ASSERT_TRUE(facade) << facade.why();
  for (double d : *facade) EXPECT_NEAR(d * std::cos(degToRad(20.0)), 50.0, 1e-9);
  const Vec3 side = fromEuler(0, 0, 110).transpose() * Vec3(0, 0, -1);
  const Vec3 otherSide = fromEuler(0, 0, -5).transpose() * Vec3(0, 0, -1);
  EXPECT_FALSE(
      distancesOnSurfaceM({side, otherSide, otherSide, otherSide}, TraceSurface::kFacade, 50.0));
}

// The facade's foot traced and put on the ground 20 m below the eye: the saved model's ends
// are the facade's true bottom corners (round trip through clicks, snap and build).
TEST(TraceEditor, AnEdgeOnTheGroundIsSavedWhereItIs) {
  FacadeSpot spot;
  AuthoringSession& s = spot.session;
  TraceEditor& trace = s.trace();
  trace.setMode(true);
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(0)) + Vec2(12, 1.2)));
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(3)) + Vec2(-12, -1.0)));
  ASSERT_TRUE(trace.endPolyline());
  trace.update();
  ASSERT_TRUE(trace.fitOf(0, 0).ok) << trace.fitOf(0, 0).why;
  ASSERT_TRUE(trace.setSurface(0, TraceSurface::kGround));
  EXPECT_EQ(s.files().document().undoDescription(), "Put polyline 1 on the ground");
  ASSERT_TRUE(trace.setDistanceM(0, 20.0));
  const Result<std::string> saved = trace.save("foot");
  ASSERT_TRUE(saved) << saved.why();
  const Wireframe w = loadWireframe(*saved);
  ASSERT_EQ(w.segments.size(), 1u);
  const Vec3 eye = s.site().viewpointW;
  for (const Vec3& p : {w.segments[0].aW, w.segments[0].bW})
    EXPECT_NEAR(p.y() - eye.y(), -20.0, 1e-6);
  // Along the edge each end stays where it was clicked (12 px in): on the true foot line.
  const Vec3 a = facadeCornerW(0), b = facadeCornerW(3);
  for (const Vec3& p : {Vec3(w.segments[0].aW - eye), Vec3(w.segments[0].bW - eye)}) {
    const double t = (p - a).dot(b - a) / (b - a).squaredNorm();
    const double offM = (a + t * (b - a) - p).norm();
    std::printf("on the ground: %.3f m from the facade's foot (at 200 m)\n", offM);
    // 5.7 deg below the horizon a snap 0.01 deg off in elevation is 0.35 m off in depth.
    EXPECT_LT(offM, 0.5);
  }
  s.undo();  // the model added
  s.undo();  // the depth
  EXPECT_EQ(s.files().document().undoDescription(), "Put polyline 1 on the ground");
  s.undo();
  EXPECT_EQ(trace.state().polylines[0].surface, TraceSurface::kDistance);
  // The roof is above the horizon: not on the ground.
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(1)) + Vec2(12, 1)));
  ASSERT_TRUE(trace.click(spot.seen(facadeCornerW(2)) + Vec2(-12, 1)));
  ASSERT_TRUE(trace.endPolyline());
  const Status roof = trace.setSurface(1, TraceSurface::kGround);
  ASSERT_FALSE(roof);
  EXPECT_NE(roof.why().find("not below the horizon"), std::string::npos) << roof.why();
  // Loaded back, the saved foot is on the ground again, 20 m down.
  const Result<size_t> loaded = trace.load("foot");
  ASSERT_TRUE(loaded) << loaded.why();
  ASSERT_EQ(trace.state().polylines.size(), 1u);
  EXPECT_EQ(trace.state().polylines[0].surface, TraceSurface::kGround);
  EXPECT_NEAR(trace.state().polylines[0].distanceM, 20.0, 1e-3);
}

}  // namespace
}  // namespace vantage
