// A copy of the demo project (projects/demo), or another ready one, in a temporary folder, for
// tests that open, calibrate and save it: the model path made absolute, the sensor's tilt error 0
// and a long calibration hold, so the capture may happen at any frame of the first seconds.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/authoring/project_file.h"
#include "tests/core/recording_fixture.h"

namespace vantage::test {

// A ready project of projects/ ("demo", "courtyard") copied the same way.
inline std::string copyReadyProject(const TempDir& dir, const std::string& name,
                                    double holdSec = 60.0) {
  const std::string folder = std::string(VANTAGE_SOURCE_DIR) + "/projects/" + name;
  const std::string source = folder + "/project.json";
  Project project = loadProject(source);
  for (ProjectModel& m : project.models) m.path = resolveProjectPath(source, m.path);
  project.source.simulator.tiltErrorDeg = 0.0;
  project.source.simulator.holdSec = holdSec;
  project.source.simulator.panorama = findPanorama(project.source.simulator.panorama, source);
  fs::copy_file(folder + "/site.json", dir / "site.json");
  const std::string path = (dir / "project.json").string();
  saveProject(project, path);
  return path;
}

inline std::string copyDemoProject(const TempDir& dir, double holdSec = 60.0) {
  return copyReadyProject(dir, "demo", holdSec);
}

// Recovery and recent files of the run go to the test's folder, not the user's.
inline void useStateDir(const TempDir& dir) {
  ::setenv("XDG_STATE_HOME", (dir / "state").c_str(), 1);
}

}  // namespace vantage::test
