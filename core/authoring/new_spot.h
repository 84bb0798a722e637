// A new viewing spot (File > New viewing spot...): what the operator chooses (a name and a
// folder, the source, the camera, the models), checked with a message for each problem, and
// written as a project and its site file in that folder, ready to calibrate
// (docs/authoring-tool.md, "New viewing spot").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/project_file.h"
#include "core/sensor/camera.h"

namespace vantage {

// Where the new spot's camera intrinsics come from.
enum class SpotCameraFrom {
  kRecording,    // the recording's camera (with a recording as the source)
  kFieldOfView,  // widthPx x heightPx at hfovDeg (and vfovDeg, or square pixels)
  kIntrinsics,   // fx, fy, cx, cy and distortion typed in
  kFile,         // an OpenCV or Kalibr calibration file (core/io/camera_import.h)
};

struct SpotCamera {
  SpotCameraFrom from = SpotCameraFrom::kFieldOfView;
  int widthPx = 640;  // kFieldOfView and kIntrinsics
  int heightPx = 480;
  double hfovDeg = 51.0;                          // kFieldOfView: the paper's camera
  double vfovDeg = 0.0;                           // kFieldOfView: 0 means square pixels
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // kIntrinsics, px
  Distortion distortion;                          // kIntrinsics, OpenCV's coefficients
  std::string file;                               // kFile
};

// The files a new spot is written as, in its folder.
inline constexpr const char* kSpotProjectFile = "project.json";
inline constexpr const char* kSpotSiteFile = "site.json";

// A new spot. Paths are absolute or relative to the working folder; the project stores
// them relative to its folder when they lie inside it, else absolute.
struct NewSpot {
  std::string name;
  std::string folder;     // created when missing
  SourceSettings source;  // its kind, and simulator.panorama, recordingPath or live
  SpotCamera camera;
  std::vector<std::string> modelPaths;  // .gltf / .glb wireframe models; none is allowed
};

// The settings a new spot starts with: the simulator holding its initial azimuth for 20 s
// (time to capture: a new spot has no calibration yet), the paper's camera by its field of
// view, no models.
NewSpot defaultNewSpot();

// The part of the dialog a problem belongs to.
enum class SpotField { kName, kFolder, kSource, kCamera, kModels };

struct SpotProblem {
  SpotField field = SpotField::kName;
  std::string message;  // names the file and the value: "panorama /d/x.jpg: a panorama ..."
};

// Everything wrong with the spot, reading what it names (the panorama's header, the
// recording, the camera file, the models); empty when it can be written.
std::vector<SpotProblem> checkNewSpot(const NewSpot& spot);

// What is wrong with a wireframe model file ("" when it can be drawn): not .gltf/.glb, does
// not load, has nothing to draw. Reads the file.
std::string modelFileProblem(const std::string& path);

// The camera the spot gets, or why there is none (the camera's problems of checkNewSpot).
Result<CameraIntrinsics> spotCameraOf(const NewSpot& spot);

// The size of the frames a live camera gives (a device index, /dev/videoN or a video file:
// the allow-list of core/io/live_camera.h, never a pipeline): the camera is opened and one
// frame read, only when the operator asks (the dialog's "Frame size from the camera"). Why
// not, in the camera's words, when it does not open or gives no frame.
struct FrameSizePx {
  int widthPx = 0;
  int heightPx = 0;
};
Result<FrameSizePx> liveCameraFrameSize(const std::string& camera);

// The absolute paths of the spot's project and site files.
struct SpotFiles {
  std::string projectPath;
  std::string sitePath;
};
SpotFiles spotFilesOf(const NewSpot& spot);
// The spot's files that exist already (and writing it would replace).
std::vector<std::string> existingSpotFiles(const NewSpot& spot);

// Checks the spot and writes its site file (the camera, an uncalibrated default
// calibration, no landmarks) and its project (name, site, models, source), each atomically
// with the core's writers; the folder is created when missing. Refused, with every problem
// a line, when checkNewSpot finds any, and when a file of the spot exists and
// replaceExisting is false.
Result<SpotFiles> writeNewSpot(const NewSpot& spot, bool replaceExisting);

// A file that is not a project or a site but can start a spot: an image (JPEG, PNG or
// OpenEXR) as the simulator's panorama, or a recording folder with its camera.
struct NewSpotOffer {
  NewSpot spot;      // prefilled: name and folder after the file, its source and camera
  std::string what;  // "courtyard.exr is an image (OpenEXR 4096x2048, ...), not a project"
};
std::optional<NewSpotOffer> newSpotOfferFor(const std::string& path);

}  // namespace vantage
