#include "core/landmark_registration.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/drift_corrector.h"
#include "core/sensor_track.h"

namespace vantage {

std::vector<Landmark> registerLandmarksInOrder(const Site& site, const Recording& recording,
                                               const std::vector<LandmarkCandidate>& chosen,
                                               const std::vector<LandmarkCandidate>& helpers,
                                               int64_t fromFrame, RegistrationReport* report) {
  RegistrationReport rep;
  std::vector<Landmark> out;
  out.reserve(chosen.size());
  for (const LandmarkCandidate& c : chosen) out.push_back(c.landmark);
  std::vector<size_t> order(chosen.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return chosen[a].frameIndex < chosen[b].frameIndex; });
  if (order.empty() || recording.sensor().empty()) {
    if (report) *report = rep;
    return out;
  }
  const PinholeCamera camera(site.camera);
  TrackerOptions tracker = site.matcher.tracker;
  tracker.mode = CorrectionMode::kFull;  // the tilt error moves landmarks too
  DriftCorrector corrector(site.camera, site.landmarks, tracker);
  CaptureOptions capture;
  capture.templateSizePx = site.matcher.templateSizePx;
  capture.searchHalfWidthPx = tracker.searchHalfWidthPx;
  capture.searchHalfHeightPx = tracker.searchHalfHeightPx;
  capture.score = tracker.match.score;

  // Helper candidates by frame, strongest first.
  std::vector<const LandmarkCandidate*> pool;
  for (const LandmarkCandidate& c : helpers) pool.push_back(&c);
  std::stable_sort(pool.begin(), pool.end(), [](const auto* a, const auto* b) {
    return a->frameIndex != b->frameIndex ? a->frameIndex < b->frameIndex : a->score > b->score;
  });
  size_t nextHelper = 0;
  constexpr int kWantedInView = 2;
  constexpr int kHelpersPerFrame = 2;

  FrameReader reader(recording);
  const int64_t lastFrame = chosen[order.back()].frameIndex;
  size_t next = 0;
  for (int64_t f = std::max<int64_t>(0, fromFrame); f <= lastFrame && next < order.size(); ++f) {
    const int64_t tNs = recording.frameTimesNs()[static_cast<size_t>(f)];
    const cv::Mat image = reader.read(f);
    const Mat3 R_sensor =
        site.calibration.viewFromSensor(toMatrix(*sensorAt(recording.sensor(), tNs)));
    const FrameResult result = corrector.processFrame(tNs, image, R_sensor);
    const Mat3 R_corrected = corrector.correction().apply(R_sensor);
    while (nextHelper < pool.size() && pool[nextHelper]->frameIndex < f) ++nextHelper;
    for (int added = 0; result.used + added < kWantedInView && nextHelper < pool.size() &&
                        pool[nextHelper]->frameIndex == f;
         ++nextHelper) {
      const LandmarkCandidate& c = *pool[nextHelper];
      const Vec3 d = landmarkDirection(camera, c.pixel, R_corrected);
      if (auto helper = captureLandmark(image, camera, R_corrected, d, capture)) {
        helper->id = -1 - rep.helpers;
        corrector.addLandmark(*helper);
        ++rep.helpers;
        if (++added == kHelpersPerFrame) break;
      }
    }
    while (next < order.size() && chosen[order[next]].frameIndex <= f) {
      const LandmarkCandidate& c = chosen[order[next]];
      Landmark& lm = out[order[next]];
      ++next;
      if (c.frameIndex < f) {  // before fromFrame: nothing to correct it with
        ++rep.failed;
        continue;
      }
      const Vec3 d = landmarkDirection(camera, c.pixel, R_corrected);
      auto again = captureLandmark(image, camera, R_corrected, d, capture);
      if (!again) {
        ++rep.failed;
        corrector.addLandmark(lm);
        continue;
      }
      again->id = lm.id;
      again->label = lm.label;
      again->enabled = lm.enabled;
      again->captureTNs = tNs;
      rep.largestShiftDeg = std::max(
          rep.largestShiftDeg,
          radToDeg(std::acos(std::clamp(again->directionC0.dot(lm.directionC0), -1.0, 1.0))));
      lm = *again;
      ++rep.registered;
      corrector.addLandmark(lm);
    }
  }
  if (report) *report = rep;
  return out;
}

}  // namespace vantage
