// A new viewing spot written from the tool's choices and opened again with the project and
// site loaders: its camera, source and models as chosen; every wrong choice refused with a
// message naming the file and the value; an image or a recording offered as a spot.
#include "core/authoring/new_spot.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/authoring/authoring_session.h"
#include "core/io/recording.h"
#include "core/sensor/panorama.h"
#include "core/site/site_file.h"
#include "core/vision/wireframe.h"
#include "tests/core/camera_video_fixture.h"
#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

const std::string kCourtyard = std::string(VANTAGE_DATA_DIR) + "/courtyard.exr";

// A square of lines 20 m ahead, 4 m wide, around eye height.
std::string writeModel(const fs::path& path) {
  Wireframe w;
  w.name = "square";
  const Vec3 a(-2, 0, -20), b(2, 0, -20), c(2, 4, -20), d(-2, 4, -20);
  w.segments = {{a, b}, {b, c}, {c, d}, {d, a}};
  fs::create_directories(path.parent_path());
  saveWireframeGltf(w, path.string());
  return path.string();
}

NewSpot courtyardSpot(const TempDir& dir) {
  NewSpot spot = defaultNewSpot();
  spot.name = "Courtyard";
  spot.folder = (dir / "spot").string();
  spot.source.simulator.panorama = kCourtyard;
  spot.camera.from = SpotCameraFrom::kFieldOfView;
  spot.camera.widthPx = 800;
  spot.camera.heightPx = 600;
  spot.camera.hfovDeg = 60.0;
  return spot;
}

// The messages of the problems in one part of the dialog, joined.
std::string problemsIn(const NewSpot& spot, SpotField field) {
  std::string out;
  for (const SpotProblem& p : checkNewSpot(spot))
    if (p.field == field) out += (out.empty() ? "" : "\n") + p.message;
  return out;
}

AuthoringSessionOptions pausedOptions() {
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  o.rememberedFoldersPath = "";
  return o;
}

TEST(NewSpot, WrittenSpotLoadsWithItsCameraSourceAndModels) {
  TempDir dir;
  NewSpot spot = courtyardSpot(dir);
  spot.folder += "/";  // as typed
  const std::string inside = writeModel(dir / "spot" / "models" / "square.gltf");
  const std::string outside = writeModel(dir / "elsewhere" / "square.glb.gltf");
  spot.modelPaths = {inside, outside};
  ASSERT_TRUE(checkNewSpot(spot).empty()) << checkNewSpot(spot).front().message;

  const Result<SpotFiles> files = writeNewSpot(spot, false);
  ASSERT_TRUE(files) << files.why();
  EXPECT_EQ(files->projectPath, (dir / "spot" / "project.json").string());
  EXPECT_EQ(files->sitePath, (dir / "spot" / "site.json").string());

  const Project project = loadProject(files->projectPath);
  EXPECT_EQ(project.name, "Courtyard");
  EXPECT_EQ(project.sitePath, "site.json");
  EXPECT_EQ(project.source.kind, SourceKind::kSimulator);
  EXPECT_EQ(findPanorama(project.source.simulator.panorama, files->projectPath),
            fs::path(kCourtyard).lexically_normal().string());
  EXPECT_DOUBLE_EQ(project.source.simulator.holdSec, 20.0);
  // Inside the folder: relative, so the folder can move; outside: absolute.
  ASSERT_EQ(project.models.size(), 2u);
  EXPECT_EQ(project.models[0].path, "models/square.gltf");
  EXPECT_EQ(project.models[1].path, outside);

  const Site site = loadSite(files->sitePath);
  EXPECT_EQ(site.name, "Courtyard");
  const CameraIntrinsics expected = CameraIntrinsics::fromFov(800, 600, 60.0);
  EXPECT_EQ(site.camera.width, 800);
  EXPECT_EQ(site.camera.height, 600);
  EXPECT_DOUBLE_EQ(site.camera.fx, expected.fx);
  EXPECT_DOUBLE_EQ(site.camera.fy, expected.fy);
  EXPECT_DOUBLE_EQ(site.camera.cx, 399.5);
  EXPECT_FALSE(site.calibrationInfo.calibrated);
  EXPECT_TRUE(site.landmarks.empty());
  EXPECT_TRUE(validateSite(files->sitePath).empty());

  // The tool opens it ready to calibrate: the panorama's view at the hold's azimuth, both
  // models drawn.
  AuthoringSession s(pausedOptions());
  ASSERT_TRUE(s.open(files->projectPath));
  EXPECT_EQ(s.wireframes().models().size(), 2u);
  EXPECT_TRUE(s.wireframes().problems().empty());
  EXPECT_EQ(s.calibration().stage(), WorkflowStage::kAligning);
  s.source().stepOne();
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  const cv::Mat& frame = s.source().frameImage();
  ASSERT_EQ(frame.cols, 800);
  ASSERT_EQ(frame.rows, 600);
  const PanoramaCamera view(std::make_shared<Panorama>(Panorama::load(kCourtyard)), site.camera);
  cv::Mat diff;
  cv::absdiff(frame, view.render(Ry(0.0)), diff);
  EXPECT_LT(cv::mean(diff)[0], 4.0);  // the simulator's image noise, nothing more
  cv::Scalar mean, stddev;
  cv::meanStdDev(frame, mean, stddev);
  EXPECT_GT(stddev[0], 10.0);
  EXPECT_FALSE(s.calibration().overlayPolylines().empty());  // the square is ahead
}

TEST(NewSpot, AnExistingSpotIsReplacedOnlyWhenAsked) {
  TempDir dir;
  NewSpot spot = courtyardSpot(dir);
  ASSERT_TRUE(writeNewSpot(spot, false));
  EXPECT_EQ(existingSpotFiles(spot).size(), 2u);
  spot.name = "Courtyard 2";
  const Result<SpotFiles> again = writeNewSpot(spot, false);
  ASSERT_FALSE(again);
  EXPECT_EQ(again.why(), (dir / "spot" / "project.json").string() +
                             " exists; not replaced (choose another folder, or replace it)");
  EXPECT_EQ(loadSite((dir / "spot" / "site.json").string()).name, "Courtyard");
  ASSERT_TRUE(writeNewSpot(spot, true));
  EXPECT_EQ(loadSite((dir / "spot" / "site.json").string()).name, "Courtyard 2");
  EXPECT_TRUE(fs::exists(dir / "spot" / "site.json.bak"));  // the core's atomic save
}

TEST(NewSpot, BadChoicesAreRefusedWithTheFileAndTheValue) {
  TempDir dir;
  NewSpot spot = courtyardSpot(dir);
  spot.name = "  ";
  EXPECT_EQ(problemsIn(spot, SpotField::kName), "give the spot a name");
  spot.name = "x";

  spot.folder = "";
  EXPECT_EQ(problemsIn(spot, SpotField::kFolder), "choose a folder for the spot's files");
  test::writeText(dir / "file", "x");
  spot.folder = (dir / "file").string();
  EXPECT_EQ(problemsIn(spot, SpotField::kFolder),
            (dir / "file").string() + " is a file, not a folder");
  spot.folder = (dir / "spot").string();

  spot.camera.hfovDeg = 0.0;
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera),
            "the horizontal field of view must be 1 to 179 deg, got 0 deg");
  spot.camera.hfovDeg = std::nan("");
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera),
            "the horizontal field of view must be 1 to 179 deg, got nan deg");
  spot.camera.hfovDeg = 60.0;
  spot.camera.vfovDeg = 200.0;
  EXPECT_EQ(
      problemsIn(spot, SpotField::kCamera),
      "the vertical field of view must be 1 to 179 deg (or 0 for square pixels), got 200 deg");
  spot.camera.vfovDeg = 0.0;
  spot.camera.widthPx = 0;
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera),
            "the image size must be 1 to 16384 px each way, got 0x600");
  spot.camera.widthPx = 800;

  spot.camera.from = SpotCameraFrom::kIntrinsics;
  spot.camera.fx = 500;
  spot.camera.fy = 500;
  spot.camera.cx = 900;  // outside the 800 px image
  spot.camera.cy = 299.5;
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera),
            "intrinsics: principal point (900, 299.5) lies outside the 800x600 image");
  spot.camera.cx = 399.5;
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera), "");

  spot.camera.from = SpotCameraFrom::kFile;
  spot.camera.file = (dir / "calib.yaml").string();
  test::writeText(dir / "calib.yaml",
                  "cam0:\n  camera_model: pinhole\n  distortion_model: radtan\n"
                  "  intrinsics: [500, 500, 399.5]\n  resolution: [800, 600]\n");
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera),
            (dir / "calib.yaml").string() +
                ": cam0.intrinsics: expected 4 numbers [fu, fv, pu, pv], got 3");
  test::writeText(dir / "calib.yaml",
                  "cam0:\n  camera_model: pinhole\n  distortion_model: radtan\n"
                  "  distortion_coeffs: [0, 0, 0, 0]\n"
                  "  intrinsics: [500, 500, 399.5, 299.5]\n  resolution: [800, 600]\n");
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera), "");
  EXPECT_DOUBLE_EQ(spotCameraOf(spot)->fx, 500.0);

  spot.camera.from = SpotCameraFrom::kRecording;
  EXPECT_EQ(problemsIn(spot, SpotField::kCamera),
            "the camera can come from the recording only when the source is one");
  spot.camera.from = SpotCameraFrom::kFieldOfView;

  spot.source.simulator.panorama = (dir / "missing.exr").string();
  EXPECT_EQ(problemsIn(spot, SpotField::kSource),
            "panorama " + (dir / "missing.exr").string() + ": no such file");
  cv::imwrite((dir / "photo.png").string(), cv::Mat(30, 40, CV_8UC1, cv::Scalar(100)));
  spot.source.simulator.panorama = (dir / "photo.png").string();
  EXPECT_EQ(problemsIn(spot, SpotField::kSource),
            "panorama " + (dir / "photo.png").string() +
                ": a panorama must be 2:1 (width = 2 x height), got PNG 40x30, 8-bit grey");
  spot.source.simulator.panorama = "";
  EXPECT_EQ(problemsIn(spot, SpotField::kSource),
            "choose a panorama image for the simulator (JPEG, PNG or OpenEXR, 2:1)");
  spot.source.simulator.panorama = kCourtyard;

  spot.source.kind = SourceKind::kLive;
  spot.source.live.udpPort = 70000;
  EXPECT_EQ(problemsIn(spot, SpotField::kSource),
            "the sensor's UDP port must be 0 to 65535, got 70000");
  spot.source.kind = SourceKind::kSimulator;

  test::writeText(dir / "model.obj", "v 0 0 0\n");
  test::writeText(dir / "broken.gltf", "{\"asset\": ");
  spot.modelPaths = {(dir / "model.obj").string(), (dir / "broken.gltf").string()};
  const std::string models = problemsIn(spot, SpotField::kModels);
  EXPECT_NE(models.find("model 1: " + (dir / "model.obj").string() +
                        ": not a glTF model (.gltf or .glb)"),
            std::string::npos)
      << models;
  EXPECT_NE(models.find("model 2: " + (dir / "broken.gltf").string()), std::string::npos) << models;

  // Nothing is written while there are problems; the reason lists each.
  const Result<SpotFiles> refused = writeNewSpot(spot, false);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.why().find("model 1:"), std::string::npos);
  EXPECT_NE(refused.why().find("\nmodel 2:"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "spot"));
}

// A recording as the source, its camera taken from it; another camera is refused.
TEST(NewSpot, ARecordingGivesItsCamera) {
  TempDir dir;
  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(320, 240, 51.0);
  meta.source = "test";
  {
    RecordingWriter writer((dir / "rec").string(), meta);
    writer.addSensor({0, Quat::Identity()});
    writer.addFrame(0, cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)));
    writer.finish();
  }
  NewSpot spot = courtyardSpot(dir);
  spot.folder = (dir / "rec-spot").string();
  spot.source.kind = SourceKind::kRecording;
  spot.source.recordingPath = (dir / "rec").string();
  const std::string mismatch = problemsIn(spot, SpotField::kCamera);  // 800x600 typed
  EXPECT_NE(mismatch.find("camera mismatch"), std::string::npos) << mismatch;
  EXPECT_NE(mismatch.find("take the camera from the recording"), std::string::npos) << mismatch;
  spot.camera.from = SpotCameraFrom::kRecording;
  const Result<SpotFiles> files = writeNewSpot(spot, false);
  ASSERT_TRUE(files) << files.why();
  const Project project = loadProject(files->projectPath);
  EXPECT_EQ(project.source.kind, SourceKind::kRecording);
  EXPECT_EQ(resolveProjectPath(files->projectPath, project.source.recordingPath),
            (dir / "rec").string());
  EXPECT_EQ(loadSite(files->sitePath).camera.width, 320);

  spot.source.recordingPath = (dir / "none").string();
  EXPECT_NE(problemsIn(spot, SpotField::kSource).find("recording: "), std::string::npos);
}

// A live camera's frame size, read when asked: from a video file standing in for the device;
// what is not a camera is refused with its name, a pipeline is not run.
TEST(NewSpot, ALiveCamerasFrameSizeIsReadFromIt) {
  TempDir dir;
  const std::string video = (dir / "camera.avi").string();
  ASSERT_NO_FATAL_FAILURE(test::writeCameraVideo(video, 352, 288));
  const Result<FrameSizePx> size = liveCameraFrameSize(video);
  ASSERT_TRUE(size) << size.why();
  EXPECT_EQ(size->widthPx, 352);
  EXPECT_EQ(size->heightPx, 288);
  // A spot on it (no panorama: the simulator is not its source) is written and loads.
  NewSpot spot = defaultNewSpot();
  spot.name = "Live";
  spot.folder = (dir / "live").string();
  spot.source.kind = SourceKind::kLive;
  spot.source.live.camera = video;
  spot.camera.widthPx = size->widthPx;
  spot.camera.heightPx = size->heightPx;
  ASSERT_TRUE(spot.source.simulator.panorama.empty());
  const Result<SpotFiles> files = writeNewSpot(spot, false);
  ASSERT_TRUE(files) << files.why();
  const Project project = loadProject(files->projectPath);
  EXPECT_EQ(project.source.kind, SourceKind::kLive);
  EXPECT_EQ(project.source.live.camera, video);
  EXPECT_EQ(loadSite(files->sitePath).camera.width, 352);

  test::writeText(dir / "notes.txt", "not a video");
  const Result<FrameSizePx> text = liveCameraFrameSize((dir / "notes.txt").string());
  ASSERT_FALSE(text);
  EXPECT_NE(text.why().find("notes.txt"), std::string::npos) << text.why();
  const Result<FrameSizePx> missing = liveCameraFrameSize((dir / "none.avi").string());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.why().find("no such file"), std::string::npos) << missing.why();
  const std::string marker = (dir / "ran").string();
  const Result<FrameSizePx> pipeline =
      liveCameraFrameSize("videotestsrc ! filesink location=" + marker);
  ASSERT_FALSE(pipeline);
  EXPECT_NE(pipeline.why().find("videotestsrc"), std::string::npos) << pipeline.why();
  EXPECT_FALSE(fs::exists(marker));
}

// Opening an image or a recording folder offers a spot from it, not the site reader's
// complaint about its bytes.
TEST(NewSpot, AnImageOrARecordingOpenedOffersASpot) {
  TempDir dir;
  const std::optional<NewSpotOffer> image = newSpotOfferFor(kCourtyard);
  ASSERT_TRUE(image);
  EXPECT_EQ(image->spot.name, "courtyard");
  EXPECT_EQ(image->spot.source.kind, SourceKind::kSimulator);
  EXPECT_EQ(image->spot.source.simulator.panorama,
            fs::path(kCourtyard).lexically_normal().string());
  EXPECT_EQ(image->spot.folder, (fs::path(kCourtyard).parent_path() / "courtyard-spot").string());
  EXPECT_NE(image->what.find("is an image (OpenEXR "), std::string::npos) << image->what;

  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(320, 240, 51.0);
  {
    RecordingWriter writer((dir / "walk").string(), meta);
    writer.addFrame(0, cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)));
    writer.finish();
  }
  const std::optional<NewSpotOffer> rec = newSpotOfferFor((dir / "walk").string() + "/");
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->spot.name, "walk");
  EXPECT_EQ(rec->spot.folder, (dir / "walk-spot").string());
  EXPECT_EQ(rec->spot.source.kind, SourceKind::kRecording);
  EXPECT_EQ(rec->spot.camera.from, SpotCameraFrom::kRecording);

  test::writeText(dir / "notes.txt", "hello");
  EXPECT_FALSE(newSpotOfferFor((dir / "notes.txt").string()));
  EXPECT_FALSE(newSpotOfferFor(dir.path().string()));  // a folder, not a recording

  AuthoringSession s(pausedOptions());
  const Status opened = s.open(kCourtyard);
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.why(), image->what);
  EXPECT_FALSE(s.isOpen());
  ASSERT_TRUE(s.newSpotOffer());
  // Asked through the unsaved-work guard (the menu, a drop): the offer, no message.
  s.takeNewSpotOffer();
  s.unsavedWork().requestOpen((dir / "walk").string());
  EXPECT_TRUE(s.messages().take().empty());
  ASSERT_TRUE(s.newSpotOffer());
  const std::optional<NewSpotOffer> taken = s.takeNewSpotOffer();
  EXPECT_EQ(taken->spot.name, "walk");
  EXPECT_FALSE(s.newSpotOffer());
  s.unsavedWork().requestOpen((dir / "notes.txt").string());
  EXPECT_EQ(s.messages().take().size(), 1u);  // not a spot either: the reader's message

  // Creating the offered spot opens it.
  NewSpot spot = image->spot;
  spot.folder = (dir / "courtyard-spot").string();
  const Result<SpotFiles> created = s.createSpot(spot, false);
  ASSERT_TRUE(created) << created.why();
  ASSERT_TRUE(s.isOpen());
  EXPECT_EQ(s.files().projectPath(), created->projectPath);
}

}  // namespace
}  // namespace vantage
