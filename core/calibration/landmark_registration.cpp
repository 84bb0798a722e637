#include "core/calibration/landmark_registration.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/runtime/drift_corrector.h"
#include "core/sensor/sensor_track.h"

namespace vantage {

std::vector<Landmark> registerLandmarksInOrder(const Site& site, const Recording& recording,
                                               const std::vector<LandmarkCandidate>& chosen,
                                               int64_t fromFrame, RegistrationReport* report) {
  RegistrationReport rep;
  rep.registeredFlags.assign(chosen.size(), false);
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
  CompensatorOptions compensator = site.matcher.compensator;
  compensator.mode = CorrectionMode::kFull;  // the tilt error moves landmarks too
  // Not the templates' rotation: the chain then follows the roll error of the first
  // captures, and the landmarks were registered further off (docs/results.md).
  compensator.landmarkRoll = false;
  // Nor the visual gyro: landmarks are registered only where matches make the correction
  // current, and the chain is measured without it (docs/results.md).
  compensator.visualGyro = false;
  DriftCorrector corrector(site.camera, site.landmarks, compensator);
  const CaptureOptions capture = captureOptionsOf(site.matcher);

  // Helpers: the strongest corners of the frame, found when the chain needs them.
  constexpr int kWantedInView = 3;
  constexpr int kHelpersPerFrame = 2;
  constexpr double kHelperSpacingPx = 80.0;
  LandmarkSelectorOptions helperOptions;
  helperOptions.capture = capture;
  helperOptions.candidatesPerFrame = 12;

  // A landmark is captured only where the correction is current: some landmark was used
  // in this frame, or the calibration was moments ago. A chosen landmark whose frame is not
  // such a moment waits (pending) and is found again, by a wide search around where its
  // first capture predicts it, in the next frame that is.
  constexpr int64_t kCalibrationFreshFrames = 30;
  // Where the calibration view has nothing to match (a sky, a low sun: the sunset panorama)
  // the chain starts from the first corners the head turns to, if it does within 10 s: the
  // gyro's error after one turn is small next to a landmark never registered, and the
  // adjustment (landmark_adjustment.h) ties them back to the calibration frame.
  constexpr int64_t kCalibrationFirstLandmarkFrames = 300;
  struct Pending {
    size_t index;
    TangentFrame tangent;
  };
  std::vector<Pending> pending;
  // The first capture may be off by degrees (a MEMS gyro's 1% scale factor): search wide.
  const int wideHalfPx = std::max(2 * compensator.reacquireHalfRangePx, 100);
  auto locate = [&](const Landmark& lm, const TangentFrame& tangent, const cv::Mat& image,
                    const Mat3& R, Vec2& pixel) {
    const PatchGeometry g = patchGeometry(camera, tangent, R);
    if (!g.valid || !camera.isInside(g.centrePx)) return false;
    const cv::Size size(lm.tmpl.cols + 2 * wideHalfPx, lm.tmpl.rows + 2 * wideHalfPx);
    cv::Mat target;
    if (!sampleAffinePatch(image, g.centrePx, g.axes, size, target)) return false;
    const MatchResult m = matchTemplateWide(target, lm.tmpl, compensator.match);
    if (!m.reliable) return false;
    pixel = g.centrePx + g.axes * m.offsetPx;
    return true;
  };
  auto registerAt = [&](size_t index, const cv::Mat& image, const Mat3& R, const Vec2& pixel,
                        int64_t tNs) {
    Landmark& lm = out[index];
    auto again = captureLandmark(image, camera, R, landmarkDirection(camera, pixel, R), capture);
    if (!again) return false;
    again->id = lm.id;
    again->label = lm.label;
    again->enabled = lm.enabled;
    again->captureTNs = tNs;
    rep.largestShiftDeg = std::max(
        rep.largestShiftDeg,
        radToDeg(std::acos(std::clamp(again->directionC0.dot(lm.directionC0), -1.0, 1.0))));
    lm = *again;
    ++rep.registered;
    rep.registeredFlags[index] = true;
    corrector.addLandmark(lm);
    return true;
  };

  FrameReader reader(recording);
  const int64_t lastFrame = recording.frameCount() - 1;
  size_t next = 0;
  const int64_t first = std::max<int64_t>(0, fromFrame);
  for (int64_t f = first; f <= lastFrame && (next < order.size() || !pending.empty()); ++f) {
    const int64_t tNs = recording.frameTimesNs()[static_cast<size_t>(f)];
    const cv::Mat image = reader.read(f);
    const Mat3 R_sensor = site.calibration.viewFromSensor(
        toMatrix(*sensorAt(recording.sensor(), tNs + site.calibration.sensorLatencyNs())));
    const FrameResult result = corrector.processFrame(tNs, image, R_sensor);
    const Mat3 R_corrected = corrector.correction().apply(R_sensor);
    const bool chainEmpty = site.landmarks.empty() && rep.registered == 0 && rep.helpers == 0;
    const bool current = result.used > 0 || f - first <= kCalibrationFreshFrames ||
                         (chainEmpty && f - first <= kCalibrationFirstLandmarkFrames);
    if (current) {
      for (size_t k = 0; k < pending.size();) {
        Vec2 pixel;
        const size_t i = pending[k].index;
        if (locate(out[i], pending[k].tangent, image, R_corrected, pixel) &&
            registerAt(i, image, R_corrected, pixel, tNs)) {
          pending.erase(pending.begin() + static_cast<long>(k));
        } else {
          ++k;
        }
      }
    }
    // Landmarks near the border are about to leave the view (the head turns up to 2 deg a
    // frame): the chain wants kWantedInView in the middle of the image.
    const cv::Rect2d middle(0.2 * camera.width(), 0.2 * camera.height(), 0.6 * camera.width(),
                            0.6 * camera.height());
    int inMiddle = 0;
    std::vector<Vec2> seen;
    for (const LandmarkObservation& o : result.landmarks) {
      if (!o.visible) continue;
      seen.push_back(o.reliable ? o.observedPx : o.predictedPx);
      if (o.used && middle.contains(cv::Point2d(o.observedPx.x(), o.observedPx.y()))) ++inMiddle;
    }
    if (current && inMiddle < kWantedInView) {
      std::vector<LandmarkCandidate> found =
          findLandmarkCandidates(image, camera, R_corrected, f, helperOptions);
      std::sort(found.begin(), found.end(),
                [](const auto& x, const auto& y) { return x.score > y.score; });
      int added = 0;
      for (LandmarkCandidate& c : found) {
        if (inMiddle + added >= kWantedInView || added == kHelpersPerFrame) break;
        const bool apart = std::all_of(seen.begin(), seen.end(), [&](const Vec2& q) {
          return (q - c.pixel).norm() > kHelperSpacingPx;
        });
        if (!apart) continue;
        seen.push_back(c.pixel);
        c.landmark.id = -1 - rep.helpers;
        c.landmark.captureTNs = tNs;
        corrector.addLandmark(c.landmark);
        rep.helperLandmarks.push_back(c.landmark);
        ++rep.helpers;
        ++added;
      }
    }
    while (next < order.size() && chosen[order[next]].frameIndex <= f) {
      const size_t i = order[next++];
      const LandmarkCandidate& c = chosen[i];
      if (c.frameIndex == f && current && registerAt(i, image, R_corrected, c.pixel, tNs)) continue;
      if (auto tangent = TangentFrame::of(out[i].directionC0)) pending.push_back({i, *tangent});
    }
  }
  // What never met a current frame keeps its first capture (and a false flag).
  rep.failed = static_cast<int>(pending.size());
  if (report) *report = rep;
  return out;
}

}  // namespace vantage
