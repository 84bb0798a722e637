// A site: everything the field runtime needs at one viewing spot, as authored by the tool
// and stored in a site file (core/site/site_file.h, docs/site-format.md).
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "core/runtime/drift_corrector.h"
#include "core/sensor/sensor_calibration.h"

namespace vantage {

struct Wgs84 {
  double latitudeDeg = 0.0;
  double longitudeDeg = 0.0;
  double altitudeM = 0.0;
};

// How and when a calibration was made.
struct CalibrationInfo {
  bool calibrated = false;  // false: the calibration fields are defaults, not measured
  std::string createdUtc;   // ISO 8601, e.g. "2026-12-13T07:00:00Z"
  std::string method;       // e.g. "visual cue (paper 5.2), recording frame 45"
};

// The runtime's matcher settings that belong to a site.
struct SiteMatcher {
  int templateSizePx = 50;         // N
  CompensatorOptions compensator;  // m, n, score, thresholds, minimum reliable landmarks, mode
};

// How the tool and the tools capture templates for these matcher settings (N, and m, n, the
// score and the re-acquisition range for the uniqueness measures).
inline CaptureOptions captureOptionsOf(const SiteMatcher& matcher) {
  CaptureOptions c;
  c.templateSizePx = matcher.templateSizePx;
  c.searchHalfWidthPx = matcher.compensator.searchHalfWidthPx;
  c.searchHalfHeightPx = matcher.compensator.searchHalfHeightPx;
  c.score = matcher.compensator.match.score;
  c.reacquireHalfRangePx =
      matcher.compensator.reacquire ? matcher.compensator.reacquireHalfRangePx : 0;
  return c;
}

// A wireframe model drawn for calibration, relative to the site file's folder.
struct ModelRef {
  std::string path;    // relative, '/'-separated, never leaving the site's folder
  std::string sha256;  // lower-case hex of the file's bytes
};

// The source a site was authored on, for the authoring tool to open a bare site (one
// without a project) on it; the runtime does not read it.
struct AuthoredWith {
  enum class Kind { kPanorama, kRecording };
  Kind kind = Kind::kPanorama;
  // The panorama image (a path, or a file name found as the project's panoramas are) or the
  // recording folder: relative to the site file's folder, or absolute.
  std::string path;
  bool operator==(const AuthoredWith& o) const { return kind == o.kind && path == o.path; }
};

struct Site {
  std::string name;
  std::string notes;
  Vec3 viewpointW = Vec3::Zero();  // viewpoint in the models' world frame, metres
  std::optional<Wgs84> wgs84;
  std::optional<AuthoredWith> authoredWith;
  CameraIntrinsics camera = CameraIntrinsics::paperCamera();
  SensorCalibration calibration;
  CalibrationInfo calibrationInfo;
  SiteMatcher matcher;
  std::vector<Landmark> landmarks;
  std::vector<ModelRef> models;

  // The smallest id not used by any landmark.
  int nextLandmarkId() const {
    int id = 0;
    for (const Landmark& lm : landmarks) id = std::max(id, lm.id + 1);
    return id;
  }
};

}  // namespace vantage
