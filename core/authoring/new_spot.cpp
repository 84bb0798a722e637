#include "core/authoring/new_spot.h"

#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/io/camera_import.h"
#include "core/io/live_camera.h"
#include "core/io/recording.h"
#include "core/replay/replay.h"
#include "core/sensor/panorama.h"
#include "core/site/site_file.h"
#include "core/util/file_lock.h"
#include "core/util/image_header.h"
#include "core/util/message_text.h"
#include "core/util/text.h"
#include "core/vision/wireframe.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {

// How long writing waits for another writer of the site file (vantage-site) to finish.
constexpr std::chrono::milliseconds kWriteLockWait{2000};

std::string absolute(const std::string& path) {
  std::error_code ec;
  const fs::path a = fs::absolute(path, ec);
  fs::path p = (ec ? fs::path(path) : a).lexically_normal();
  if (!p.has_filename() && p.has_relative_path()) p = p.parent_path();  // "spot/" is "spot"
  return p.string();
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool finiteInRange(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}

// The image size typed for a camera; "" when valid.
std::string sizeProblem(const SpotCamera& c) {
  constexpr int kMax = site_limits::kMaxImageSidePx;
  if (c.widthPx < 1 || c.widthPx > kMax || c.heightPx < 1 || c.heightPx > kMax)
    return "the image size must be 1 to " + std::to_string(kMax) + " px each way, got " +
           std::to_string(c.widthPx) + "x" + std::to_string(c.heightPx);
  return "";
}

// The camera and what is wrong with it (the recording's, when it comes from one, is read).
Result<CameraIntrinsics> cameraOf(const NewSpot& spot) {
  const SpotCamera& c = spot.camera;
  switch (c.from) {
    case SpotCameraFrom::kRecording: {
      if (spot.source.kind != SourceKind::kRecording)
        return Failure{"the camera can come from the recording only when the source is one"};
      if (trim(spot.source.recordingPath).empty())
        return Failure{"choose the recording to take the camera from"};
      try {
        return Recording::open(absolute(spot.source.recordingPath)).meta().camera;
      } catch (const std::exception& e) {
        return Failure{std::string("no camera from the recording: ") + e.what()};
      }
    }
    case SpotCameraFrom::kFieldOfView: {
      if (std::string size = sizeProblem(c); !size.empty()) return Failure{size};
      const double lo = CameraIntrinsics::kMinFovDeg, hi = CameraIntrinsics::kMaxFovDeg;
      const std::string range = numberText(lo) + " to " + numberText(hi) + " deg";
      if (!finiteInRange(c.hfovDeg, lo, hi))
        return Failure{"the horizontal field of view must be " + range + ", got " +
                       numberText(c.hfovDeg) + " deg"};
      if (c.vfovDeg != 0.0 && !finiteInRange(c.vfovDeg, lo, hi))
        return Failure{"the vertical field of view must be " + range +
                       " (or 0 for square pixels), got " + numberText(c.vfovDeg) + " deg"};
      const CameraIntrinsics k =
          CameraIntrinsics::fromFov(c.widthPx, c.heightPx, c.hfovDeg, c.vfovDeg);
      if (std::string why = k.check(); !why.empty())
        return Failure{"the field of view gives no usable camera: " + why};
      return k;
    }
    case SpotCameraFrom::kIntrinsics: {
      if (std::string size = sizeProblem(c); !size.empty()) return Failure{size};
      CameraIntrinsics k;
      k.width = c.widthPx;
      k.height = c.heightPx;
      k.fx = c.fx;
      k.fy = c.fy;
      k.cx = c.cx;
      k.cy = c.cy;
      k.distortion = c.distortion;
      if (std::string why = k.check(); !why.empty()) return Failure{"intrinsics: " + why};
      return k;
    }
    case SpotCameraFrom::kFile: {
      if (trim(c.file).empty())
        return Failure{"choose a calibration file (OpenCV YAML/JSON or a Kalibr camchain)"};
      try {
        return importCameraFile(absolute(c.file)).intrinsics;
      } catch (const CameraImportError& e) {
        return Failure{e.what()};
      }
    }
  }
  return Failure{"no camera"};
}

void checkSource(const NewSpot& spot, const std::optional<CameraIntrinsics>& camera,
                 std::vector<SpotProblem>& problems) {
  auto fail = [&](const std::string& m) { problems.push_back({SpotField::kSource, m}); };
  const SourceSettings& s = spot.source;
  switch (s.kind) {
    case SourceKind::kSimulator:
      if (trim(s.simulator.panorama).empty()) {
        fail("choose a panorama image for the simulator (JPEG, PNG or OpenEXR, 2:1)");
        return;
      }
      try {
        readPanoramaHeader(absolute(s.simulator.panorama));
      } catch (const PanoramaError& e) {
        fail(std::string("panorama ") + e.what());
      }
      return;
    case SourceKind::kRecording: {
      if (trim(s.recordingPath).empty()) {
        fail("choose a recording folder");
        return;
      }
      const std::string dir = absolute(s.recordingPath);
      try {
        const Recording recording = Recording::open(dir);
        // Frames of another camera would give landmarks wrong directions (the tool refuses
        // such a source at open: say so here instead).
        if (camera && spot.camera.from != SpotCameraFrom::kRecording) {
          if (std::string m = cameraMismatch(*camera, inQuotes(spot.name), recording.meta().camera,
                                             "recording " + dir);
              !m.empty())
            problems.push_back({SpotField::kCamera, m + " (take the camera from the recording)"});
        }
      } catch (const std::exception& e) {
        fail(std::string("recording: ") + e.what());
      }
      return;
    }
    case SourceKind::kLive:
      if (trim(s.live.camera).empty())
        fail("name the live camera: a device index (0), /dev/videoN or a video file");
      if (s.live.udpPort < 0 || s.live.udpPort > 65535)
        fail("the sensor's UDP port must be 0 to 65535, got " + std::to_string(s.live.udpPort));
      return;
  }
}

void checkModels(const NewSpot& spot, std::vector<SpotProblem>& problems) {
  for (size_t i = 0; i < spot.modelPaths.size(); ++i) {
    const std::string& m = spot.modelPaths[i];
    auto fail = [&](const std::string& what) {
      problems.push_back({SpotField::kModels, "model " + std::to_string(i + 1) + ": " + what});
    };
    if (trim(m).empty()) {
      fail("no file chosen");
      continue;
    }
    if (std::string problem = modelFileProblem(absolute(m)); !problem.empty()) fail(problem);
  }
}

template <typename F>
Status attempt(F&& f) {
  try {
    f();
    return Done{};
  } catch (const std::exception& e) {
    return Failure{e.what()};
  }
}

}  // namespace

std::string modelFileProblem(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext != ".gltf" && ext != ".glb") return path + ": not a glTF model (.gltf or .glb)";
  try {
    const Wireframe w = loadWireframe(path);
    if (w.segments.empty()) return path + ": has no lines or edges to draw";
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

NewSpot defaultNewSpot() {
  NewSpot spot;
  spot.source.simulator.panorama.clear();
  spot.source.simulator.holdSec = 20.0;
  return spot;
}

std::vector<SpotProblem> checkNewSpot(const NewSpot& spot) {
  std::vector<SpotProblem> problems;
  const std::string_view name = trim(spot.name);
  if (name.empty())
    problems.push_back({SpotField::kName, "give the spot a name"});
  else if (name.size() > site_limits::kMaxNameBytes)
    problems.push_back({SpotField::kName, "the name is " + std::to_string(name.size()) +
                                              " bytes, more than " +
                                              std::to_string(site_limits::kMaxNameBytes)});
  if (trim(spot.folder).empty()) {
    problems.push_back({SpotField::kFolder, "choose a folder for the spot's files"});
  } else {
    std::error_code ec;
    const fs::file_status st = fs::status(absolute(spot.folder), ec);
    if (fs::exists(st) && !fs::is_directory(st))
      problems.push_back({SpotField::kFolder, absolute(spot.folder) + " is a file, not a folder"});
  }
  const Result<CameraIntrinsics> camera = cameraOf(spot);
  if (!camera) problems.push_back({SpotField::kCamera, camera.why()});
  checkSource(spot, camera ? std::optional<CameraIntrinsics>(*camera) : std::nullopt, problems);
  checkModels(spot, problems);
  return problems;
}

Result<CameraIntrinsics> spotCameraOf(const NewSpot& spot) { return cameraOf(spot); }

Result<FrameSizePx> liveCameraFrameSize(const std::string& camera) {
  try {
    LiveCameraCapture capture(camera, /*allowPipeline=*/false);
    cv::Mat grey;
    if (!capture.read(grey) || grey.empty())
      return Failure{capture.name() + ": opened, but gave no frame"};
    return FrameSizePx{grey.cols, grey.rows};
  } catch (const LiveSourceError& e) {
    return Failure{e.what()};
  }
}

SpotFiles spotFilesOf(const NewSpot& spot) {
  const fs::path folder = absolute(spot.folder);
  return {(folder / kSpotProjectFile).string(), (folder / kSpotSiteFile).string()};
}

std::vector<std::string> existingSpotFiles(const NewSpot& spot) {
  const SpotFiles files = spotFilesOf(spot);
  std::vector<std::string> out;
  std::error_code ec;
  for (const std::string& p : {files.projectPath, files.sitePath})
    if (fs::exists(fs::symlink_status(p, ec))) out.push_back(p);
  return out;
}

Result<SpotFiles> writeNewSpot(const NewSpot& spot, bool replaceExisting) {
  const std::vector<SpotProblem> problems = checkNewSpot(spot);
  if (!problems.empty()) {
    std::string why;
    for (const SpotProblem& p : problems) why += (why.empty() ? "" : "\n") + p.message;
    return Failure{why};
  }
  const SpotFiles files = spotFilesOf(spot);
  const std::string folder = absolute(spot.folder);

  Site site;
  site.name = std::string(trim(spot.name));
  site.camera = *cameraOf(spot);
  Project project;
  project.name = site.name;
  project.sitePath = kSpotSiteFile;
  for (const std::string& m : spot.modelPaths)
    project.models.push_back({pathForProject(absolute(m), files.projectPath), {}});
  project.source = spot.source;
  if (spot.source.kind == SourceKind::kSimulator)
    project.source.simulator.panorama =
        pathForProject(absolute(spot.source.simulator.panorama), files.projectPath);
  if (spot.source.kind == SourceKind::kRecording)
    project.source.recordingPath =
        pathForProject(absolute(spot.source.recordingPath), files.projectPath);

  if (const Status made = attempt([&] { fs::create_directories(folder); }); !made)
    return Failure{"cannot create the folder " + folder + ": " + made.why()};
  bool siteExisted = false;
  const Status written = attempt([&] {
    // Held across the check and both writes, so that another writer of the site cannot
    // slip in between.
    const FileLock lock(files.sitePath, kWriteLockWait);
    if (!replaceExisting) {
      const std::vector<std::string> existing = existingSpotFiles(spot);
      if (!existing.empty())
        throw std::runtime_error(existing.front() +
                                 " exists; not replaced (choose another folder, or replace it)");
    }
    siteExisted = fs::exists(files.sitePath);
    saveSite(site, files.sitePath);
    try {
      saveProject(project, files.projectPath);
    } catch (...) {
      // No half-made spot: a new site file goes when its project cannot be written.
      std::error_code ec;
      if (!siteExisted) fs::remove(files.sitePath, ec);
      throw;
    }
  });
  if (!written) return Failure{written.why()};
  return files;
}

std::optional<NewSpotOffer> newSpotOfferFor(const std::string& path) {
  std::error_code ec;
  fs::path p = absolute(path);
  if (!p.has_filename()) p = p.parent_path();  // "rec/"
  const fs::file_status st = fs::status(p, ec);
  const std::string stem = p.stem().string();
  NewSpotOffer offer;
  offer.spot = defaultNewSpot();
  offer.spot.name = stem;
  offer.spot.folder = (p.parent_path() / (stem + "-spot")).string();
  if (fs::is_directory(st)) {
    if (!fs::is_regular_file(p / "meta.json", ec)) return std::nullopt;
    offer.spot.source.kind = SourceKind::kRecording;
    offer.spot.source.recordingPath = p.string();
    offer.spot.camera.from = SpotCameraFrom::kRecording;
    offer.what = p.string() + " is a recording folder, not a project or site file";
    return offer;
  }
  if (!fs::is_regular_file(st)) return std::nullopt;
  std::optional<ImageHeader> header;
  try {
    header = readImageFileHeader(p.string(), kMaxPanoramaFileBytes);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (!header) return std::nullopt;
  offer.spot.source.kind = SourceKind::kSimulator;
  offer.spot.source.simulator.panorama = p.string();
  offer.what =
      p.string() + " is an image (" + describeImage(*header) + "), not a project or site file";
  return offer;
}

}  // namespace vantage
