// Projects (docs/project-format.md): what the authoring tool opens. A project file names
// the site file being authored, the wireframe models to draw and the source to run
// (simulator settings, a recording or a live camera); the site file is what the runtime
// gets. Paths in a project are relative to the project file's folder.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/authoring/model_placement.h"
#include "core/io/live_source.h"

namespace vantage {

// A project file that cannot be read: what() names the file and the JSON pointer of the
// problem, like SiteFileError.
class ProjectFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class SourceKind { kSimulator, kRecording, kLive };

struct SimulatorSettings {
  std::string panorama = "city.exr";  // a file name found by findPanorama, or a path
  std::string sensorProfile = "fog";  // sensorProfile(): "fog" or "mems"
  uint64_t seed = 1;
  double durationSec = 3600.0;
  double fps = 30.0;
  double initialAzimuthDeg = 0.0;  // where the head motion's opening hold looks
  double holdSec = 3.0;            // how long the scripted head holds R_VW^0
  bool manualHead = false;         // the operator turns the head instead of the script
  double tiltErrorDeg = -1.0;      // the sensor's pitch/roll error bound; < 0: the profile's
};

struct SourceSettings {
  SourceKind kind = SourceKind::kSimulator;
  SimulatorSettings simulator;
  std::string recordingPath;  // kRecording
  LiveSourceOptions live;     // kLive (intrinsics come from the site)
};

// The settings a project stores are the same (every kind's, as saved).
bool sameSettings(const SimulatorSettings& a, const SimulatorSettings& b);
bool sameSettings(const SourceSettings& a, const SourceSettings& b);

// A wireframe model the project draws: a glTF file and where it sits in W.
struct ProjectModel {
  std::string path;  // relative to the project folder, or absolute
  ModelPlacement placement;
  bool operator==(const ProjectModel& o) const {
    return path == o.path && placement == o.placement;
  }
};

struct Project {
  std::string name;
  std::string sitePath = "site.json";  // relative to the project folder
  std::vector<ProjectModel> models;
  SourceSettings source;
};

Project loadProject(const std::string& path);
void saveProject(const Project& project, const std::string& path);  // atomic

// The "format" and "version" a project file carries; a newer version is refused.
inline constexpr const char* kProjectFormatName = "vantage-project";
inline constexpr int kProjectFormatVersion = 1;

// The same for a document in memory; `file` prefixes the messages ("" for none).
Project parseProject(const std::string& jsonText, const std::string& file = "");
// The document saveProject writes (every setting, pretty-printed, keys in a fixed order).
// Throws ProjectFileError for a project that would not load back (nothing to write then).
std::string serializeProject(const Project& project);

// Absolute path of `relative` against the folder of `projectPath`.
std::string resolveProjectPath(const std::string& projectPath, const std::string& relative);
// A path as a project (or a bare site) at `projectPath` stores it: relative to its folder
// when it lies inside that folder, else absolute.
std::string pathForProject(const std::string& path, const std::string& projectPath);

// A panorama named in simulator settings: an absolute or project-relative path when it
// exists, else the file name looked up in $VANTAGE_DATA_DIR, then in the data folder the
// build was configured with. Throws ProjectFileError naming every place looked in.
std::string findPanorama(const std::string& name, const std::string& projectPath);

}  // namespace vantage
