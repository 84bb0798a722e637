#include "core/calibration/calibration_correspondences.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/sensor/sensor_track.h"
#include "core/vision/landmark_selector.h"

namespace vantage {

std::string CorrespondenceOptions::check() const {
  std::ostringstream err;
  if (fromFrame < 0)
    err << "the first frame must not be negative, got " << fromFrame;
  else if (!(seconds > 0) || !std::isfinite(seconds))
    err << "seconds must be positive, got " << seconds;
  else if (everyFrames < 1)
    err << "everyFrames must be at least 1, got " << everyFrames;
  else if (minFeaturesInView < 1 || featuresPerPick < 1)
    err << "minFeaturesInView and featuresPerPick must be at least 1";
  else if (searchRadiusPx < 2 || searchRadiusPx > 200)
    err << "searchRadiusPx must be in [2, 200], got " << searchRadiusPx;
  else if (!(minSimilarity > 0 && minSimilarity <= 1))
    err << "minSimilarity must be in (0, 1], got " << minSimilarity;
  else if (capture.templateSizePx < 8)
    err << "the template size must be at least 8 px, got " << capture.templateSizePx;
  return err.str();
}

namespace {

struct Feature {
  int id = 0;
  TangentFrame tangent;
  cv::Mat tmpl;
  int misses = 0;  // consecutive failed matches while predicted in view
  bool dropped = false;
};

// A feature that keeps failing while in view is occluded, moved out of its texture or was
// never a good one: stop looking for it.
constexpr int kMaxConsecutiveMisses = 6;

bool farFromAll(const Vec3& d, const std::vector<Feature>& features, double minSeparationDeg) {
  const double cosMin = std::cos(degToRad(minSeparationDeg));
  for (const Feature& f : features)
    if (!f.dropped && f.tangent.d.dot(d) > cosMin) return false;
  return true;
}

}  // namespace

CorrespondenceSet collectCorrespondences(const Recording& recording,
                                         const SensorCalibration& calibration,
                                         const CorrespondenceOptions& options) {
  if (const std::string err = options.check(); !err.empty())
    throw std::invalid_argument("correspondence options: " + err);
  const PinholeCamera camera(recording.meta().camera);
  const std::vector<int64_t>& times = recording.frameTimesNs();
  CorrespondenceSet out;
  if (options.fromFrame >= recording.frameCount()) return out;
  out.firstFrame = options.fromFrame;

  LandmarkSelectorOptions pick;
  pick.capture = options.capture;
  pick.candidatesPerFrame = 3 * options.featuresPerPick;
  // Room for the wide search window around later predictions.
  pick.borderPx = options.searchRadiusPx;
  const int side = options.capture.templateSizePx + 2 * options.searchRadiusPx;
  MatchOptions match;
  match.score = options.capture.score;
  match.minSimilarity = options.minSimilarity;

  std::vector<Feature> features;
  FrameReader reader(recording);
  cv::Mat target;
  const int64_t t0 = times[static_cast<size_t>(options.fromFrame)];
  for (int64_t f = options.fromFrame; f < recording.frameCount(); f += options.everyFrames) {
    const int64_t t = times[static_cast<size_t>(f)];
    if ((t - t0) * 1e-9 > options.seconds) break;
    // The plain lookup, without the site's latency: with it, theta_SV moved further from the
    // truth on both simulated sensors (city, seed 1, truth -2.92 deg: fog -2.69 -> -2.51,
    // MEMS -1.94 -> -0.89 deg). The estimate's bias is the sensor's unmodelled scale-factor
    // error (docs/calibration.md, Limits), which weighs more when the turning frames agree
    // better; until the fit models it, the turning frames are left as they were.
    const std::optional<Quat> q = sensorAt(recording.sensor(), t);
    if (!q) break;
    const Mat3 R_ST = toMatrix(*q);
    const Mat3 R_VW = calibration.viewFromSensor(R_ST);
    const cv::Mat frame = reader.read(f);
    ++out.frames;
    out.lastFrame = f;

    int inView = 0;
    for (Feature& feat : features) {
      if (feat.dropped) continue;
      const PatchGeometry g = patchGeometry(camera, feat.tangent, R_VW);
      if (!g.valid || !sampleAffinePatch(frame, g.centrePx, g.axes, cv::Size(side, side), target))
        continue;
      ++inView;
      ++out.attempts;
      const MatchResult m = matchTemplateWide(target, feat.tmpl, match);
      if (!m.reliable || m.onBorder) {
        if (++feat.misses >= kMaxConsecutiveMisses) feat.dropped = true;
        continue;
      }
      feat.misses = 0;
      CalibrationObservation ob;
      ob.R_ST = R_ST;
      ob.tNs = t;
      ob.pixel = g.centrePx + g.axes * m.offsetPx;
      ob.pointId = feat.id;
      out.observations.push_back(ob);
      ++out.matches;
    }

    if (inView >= options.minFeaturesInView) continue;
    // Too few features in view (the head turned): pick new ones in this frame.
    std::vector<LandmarkCandidate> candidates =
        findLandmarkCandidates(frame, camera, R_VW, f, pick);
    std::sort(
        candidates.begin(), candidates.end(),
        [](const LandmarkCandidate& a, const LandmarkCandidate& b) { return a.score > b.score; });
    int added = 0;
    for (const LandmarkCandidate& c : candidates) {
      if (added >= options.featuresPerPick) break;
      const Vec3 d = c.landmark.directionC0.normalized();
      if (!farFromAll(d, features, options.minSeparationDeg)) continue;
      const std::optional<TangentFrame> tangent = TangentFrame::of(d);
      if (!tangent) continue;
      Feature feat;
      feat.id = static_cast<int>(features.size());
      feat.tangent = *tangent;
      feat.tmpl = c.landmark.tmpl.clone();
      features.push_back(std::move(feat));
      // The pick itself is the feature's first observation.
      CalibrationObservation ob;
      ob.R_ST = R_ST;
      ob.tNs = t;
      ob.pixel = c.pixel;
      ob.pointId = features.back().id;
      out.observations.push_back(ob);
      ++added;
    }
    if (added > 0) ++out.picks;
  }
  out.features = static_cast<int>(features.size());
  return out;
}

}  // namespace vantage
