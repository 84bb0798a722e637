// The source a project names, made ready to run: simulator options from a project's
// settings and its site (the same settings and seed always give the same simulated
// mounting, so a test can rebuild the truth of a run), or a recording, or a live input.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/authoring/project_file.h"
#include "core/sim/simulator.h"
#include "core/site/site.h"

namespace vantage {

// The simulator a project describes: the site's camera, the panorama found by
// findPanorama, the sensor profile (with tiltErrorDeg when given), the hold at
// initialAzimuthDeg for holdSec. The head is scripted; set headPose for a manual head.
SimulatorOptions simulatorOptionsFor(const SimulatorSettings& settings,
                                     const std::string& projectPath, const Site& site);

// A recording whose camera is not the site's (size, focal lengths, principal point or
// distortion); what() gives both.
class SourceMismatchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The source of `settings` (simulator options as above; a recording path relative to the
// project, refused with SourceMismatchError when its camera is not the site's; live input
// with the site's camera, whose frames must have its size). Throws the source's typed error.
// What is readable but suspect (a recording's warnings) is appended to `warnings`.
std::unique_ptr<Source> openProjectSource(const SourceSettings& settings,
                                          const std::string& projectPath, const Site& site,
                                          std::shared_ptr<const HeadPoseProvider> headPose = {},
                                          std::vector<std::string>* warnings = nullptr);

}  // namespace vantage
