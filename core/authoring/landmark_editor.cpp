#include "core/authoring/landmark_editor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/math/direction.h"

namespace vantage {

LandmarkEditor::LandmarkEditor(SiteDocument& document, const SourceFeed& feed,
                               const CalibrationWorkflow& calibration)
    : document_(document), feed_(feed), calibration_(calibration) {}

cv::Mat LandmarkEditor::greyFrame() const {
  const cv::Mat& image = feed_.frameImage();
  if (image.empty() || image.type() == CV_8UC1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

Status LandmarkEditor::click(const Vec2& pixel, double nearPx) {
  for (size_t i = 0; i < suggestions_.size(); ++i) {
    if ((suggestions_[i].pixel - pixel).norm() < nearPx) {
      const Result<int> id = acceptSuggestion(i);
      if (!id) return Failure{id.why()};
      return Done{};
    }
  }
  for (const Landmark& lm : document_.site().landmarks) {
    const std::optional<Vec2> p = pixelOf(lm.id);
    if (p && (*p - pixel).norm() < nearPx) {
      selected_ = lm.id;
      return Done{};
    }
  }
  const Result<int> id = addAt(pixel, true);
  if (!id) return Failure{"no landmark there: " + id.why()};
  return Done{};
}

Vec2 LandmarkEditor::refinePixel(const Vec2& pixel, double snapRadiusPx) const {
  const cv::Mat grey = greyFrame();
  if (grey.empty() || snapRadiusPx <= 0) return pixel;
  // A window a little larger than the snap radius, so the corner measure sees the
  // neighbourhood of every pixel it may snap to.
  const int r = static_cast<int>(std::ceil(snapRadiusPx)) + 4;
  const int x0 = static_cast<int>(std::lround(pixel.x())) - r;
  const int y0 = static_cast<int>(std::lround(pixel.y())) - r;
  const cv::Rect window =
      cv::Rect(x0, y0, 2 * r + 1, 2 * r + 1) & cv::Rect(0, 0, grey.cols, grey.rows);
  if (window.width < 7 || window.height < 7) return pixel;
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(grey(window), corners, 8, 0.05, 2.0, cv::noArray(), 5);
  double best = snapRadiusPx;
  std::optional<cv::Point2f> chosen;
  for (const cv::Point2f& c : corners) {
    const Vec2 p(c.x + window.x, c.y + window.y);
    const double d = (p - pixel).norm();
    if (d <= best) {
      best = d;
      chosen = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
  }
  if (!chosen) return pixel;
  std::vector<cv::Point2f> refined{*chosen};
  cv::cornerSubPix(grey, refined, cv::Size(3, 3), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  const Vec2 out(refined[0].x, refined[0].y);
  // cornerSubPix may wander off on a weak corner: keep the snap within the radius.
  return (out - pixel).norm() <= snapRadiusPx + 1.0 ? out : Vec2(chosen->x, chosen->y);
}

Result<Landmark> LandmarkEditor::captureAt(const Vec2& pixel) const {
  const Site& site = document_.site();
  const std::optional<Mat3> R_VW = calibration_.calibratedR_VW();
  if (!R_VW)
    return Failure{site.calibrationInfo.calibrated ? "no sensor sample yet"
                                                   : "calibrate first (Space)"};
  const PinholeCamera camera(site.camera);
  const CaptureOptions o = captureOptionsOf(site.matcher);
  std::string why;
  std::optional<Landmark> lm =
      captureLandmark(greyFrame(), camera, *R_VW, landmarkDirection(camera, pixel, *R_VW), o, &why);
  if (!lm) return Failure{why.empty() ? "the template cannot be captured there" : why};
  lm->captureTNs = feed_.frameTNs();
  return std::move(*lm);
}

Result<int> LandmarkEditor::addAt(const Vec2& pixel, bool snap) {
  if (!feed_.hasFrame()) return Failure{"no frame yet"};
  Result<Landmark> captured = captureAt(snap ? refinePixel(pixel) : pixel);
  if (!captured) return Failure{captured.why()};
  Landmark lm = *captured;
  lm.id = document_.site().nextLandmarkId();
  lm.label = "L" + std::to_string(lm.id);
  const int id = lm.id;
  document_.execute(commands::addLandmark(std::move(lm)));
  selected_ = id;
  return id;
}

void LandmarkEditor::deselect() {
  selected_.reset();
  suggestions_.clear();
}

const Landmark* LandmarkEditor::find(int id) const {
  for (const Landmark& lm : document_.site().landmarks)
    if (lm.id == id) return &lm;
  return nullptr;
}

std::optional<Vec2> LandmarkEditor::pixelOf(int id) const {
  const Landmark* lm = find(id);
  const std::optional<Mat3> R_VW = calibration_.calibratedR_VW();
  if (!lm || !R_VW) return std::nullopt;
  const Projection p = PinholeCamera(document_.site().camera).project(*R_VW * lm->directionC0);
  if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
  return p.pixel;
}

void LandmarkEditor::remove(int id) {
  if (!find(id)) return;
  document_.execute(commands::removeLandmark(id));
  if (selected_ == id) selected_.reset();
}

void LandmarkEditor::rename(int id, const std::string& label) {
  const Landmark* lm = find(id);
  if (lm && lm->label != label) document_.execute(commands::renameLandmark(id, label));
}

void LandmarkEditor::setEnabled(int id, bool enabled) {
  const Landmark* lm = find(id);
  if (lm && lm->enabled != enabled) document_.execute(commands::setLandmarkEnabled(id, enabled));
}

// The landmark `id` captured again where it is seen now, moved by deltaPx.
Result<Landmark> LandmarkEditor::recaptured(int id, const Vec2& deltaPx) const {
  const Landmark* old = find(id);
  const std::optional<Vec2> px = pixelOf(id);
  if (!old || !px) return Failure{old ? "the landmark is not in view" : "no such landmark"};
  Result<Landmark> captured = captureAt(*px + deltaPx);
  if (!captured) return captured;
  Landmark lm = *captured;
  lm.id = id;
  lm.label = old->label;
  lm.enabled = old->enabled;
  return lm;
}

Result<LandmarkEditor::Recaptured> LandmarkEditor::recaptureAll(const CameraIntrinsics& camera,
                                                                const SiteMatcher& matcher) const {
  if (!feed_.hasFrame()) return Failure{"no frame yet"};
  const std::optional<Mat3> R_VW = calibration_.calibratedR_VW();
  if (!R_VW)
    return Failure{document_.site().calibrationInfo.calibrated
                       ? "no sensor sample at the shown frame"
                       : "the site is not calibrated: landmarks are captured at the calibrated "
                         "orientation"};
  const PinholeCamera pinhole(camera);
  const CaptureOptions o = captureOptionsOf(matcher);
  const cv::Mat grey = greyFrame();
  Recaptured out;
  for (const Landmark& old : document_.site().landmarks) {
    std::string why;
    std::optional<Landmark> lm = captureLandmark(grey, pinhole, *R_VW, old.directionC0, o, &why);
    if (!lm) {
      out.missed.emplace_back(old.id, why.empty() ? "not in view" : why);
      continue;
    }
    lm->id = old.id;
    lm->label = old.label;
    lm->enabled = old.enabled;
    lm->captureTNs = feed_.frameTNs();
    out.landmarks.push_back(std::move(*lm));
  }
  return out;
}

Status LandmarkEditor::recapture(int id) {
  Result<Landmark> lm = recaptured(id, Vec2::Zero());
  if (!lm) return Failure{lm.why()};
  document_.execute(commands::replaceLandmark(*lm));
  return Done{};
}

Status LandmarkEditor::nudge(int id, const Vec2& deltaPx) {
  Result<Landmark> lm = recaptured(id, deltaPx);
  if (!lm) return Failure{lm.why()};
  document_.execute(commands::nudgeLandmark(*lm));
  return Done{};
}

Result<int> LandmarkEditor::suggest(int count) {
  suggestions_.clear();
  const std::optional<Mat3> R_VW = calibration_.calibratedR_VW();
  if (!feed_.hasFrame()) return Failure{"no frame yet"};
  if (!R_VW) return Failure{"calibrate first (Space)"};
  const Site& site = document_.site();
  LandmarkSelectorOptions o;
  o.count = static_cast<int>(site.landmarks.size()) + std::max(count, 1);
  o.capture = captureOptionsOf(site.matcher);
  const PinholeCamera camera(site.camera);
  std::vector<LandmarkCandidate> found =
      findLandmarkCandidates(greyFrame(), camera, *R_VW, feed_.frameIndex(), o);
  suggestions_ = chooseLandmarks(std::move(found), o, site.landmarks);
  if (static_cast<int>(suggestions_.size()) > count)
    suggestions_.resize(static_cast<size_t>(std::max(count, 0)));
  for (LandmarkCandidate& c : suggestions_) c.landmark.captureTNs = feed_.frameTNs();
  if (suggestions_.empty()) return Failure{"no suggestion (a textured view?)"};
  return static_cast<int>(suggestions_.size());
}

Result<int> LandmarkEditor::acceptSuggestion(size_t index) {
  if (index >= suggestions_.size()) return Failure{"no such suggestion"};
  Landmark lm = suggestions_[index].landmark;
  lm.id = document_.site().nextLandmarkId();
  lm.label = "L" + std::to_string(lm.id);
  const int id = lm.id;
  document_.execute(commands::addLandmark(std::move(lm)));
  suggestions_.erase(suggestions_.begin() + static_cast<long>(index));
  selected_ = id;
  return id;
}

Result<int> LandmarkEditor::acceptAllSuggestions() {
  const int count = static_cast<int>(suggestions_.size());
  if (count == 0) return Failure{"no suggestion to accept"};
  SiteDocument::Group group(document_, "Accept " + std::to_string(count) + " suggested landmark" +
                                           (count == 1 ? "" : "s"));
  while (!suggestions_.empty()) acceptSuggestion(0);
  return count;
}

void LandmarkEditor::rejectSuggestion(size_t index) {
  if (index < suggestions_.size())
    suggestions_.erase(suggestions_.begin() + static_cast<long>(index));
}

std::vector<CoverageSector> LandmarkEditor::coverage(int sectors) const {
  sectors = std::max(sectors, 1);
  std::vector<CoverageSector> out(static_cast<size_t>(sectors));
  const double width = 360.0 / sectors;
  for (int i = 0; i < sectors; ++i) {
    out[static_cast<size_t>(i)].fromDeg = -180.0 + i * width;
    out[static_cast<size_t>(i)].toDeg = -180.0 + (i + 1) * width;
  }
  for (const Landmark& lm : document_.site().landmarks) {
    if (!lm.enabled) continue;
    const double az = wrapDeg(directionAzimuthDeg(lm.directionC0));
    const int i = std::clamp(static_cast<int>(std::floor((az + 180.0) / width)), 0, sectors - 1);
    ++out[static_cast<size_t>(i)].landmarks;
  }
  return out;
}

std::optional<CoverageGap> widestCoverageGap(const std::vector<CoverageSector>& sectors,
                                             double viewCentreDeg) {
  const int n = static_cast<int>(sectors.size());
  int filled = 0;
  for (const CoverageSector& s : sectors) filled += s.landmarks > 0;
  if (filled == 0 || filled == n) return std::nullopt;
  // Runs of empty sectors, walking once round from a filled one.
  int start = 0;
  while (sectors[static_cast<size_t>(start)].landmarks == 0) ++start;
  int bestFirst = -1, bestLength = 0;
  for (int k = 1, first = -1, length = 0; k <= n; ++k) {
    const int i = (start + k) % n;
    if (sectors[static_cast<size_t>(i)].landmarks == 0) {
      if (length++ == 0) first = i;
      if (length > bestLength) bestLength = length, bestFirst = first;
    } else {
      length = 0;
    }
  }
  const CoverageSector& a = sectors[static_cast<size_t>(bestFirst)];
  const CoverageSector& b = sectors[static_cast<size_t>((bestFirst + bestLength - 1) % n)];
  CoverageGap gap;
  gap.fromDeg = a.fromDeg;
  gap.toDeg = b.toDeg;
  gap.widthDeg = bestLength * (360.0 / n);
  gap.turnLeftDeg = wrapDeg(a.fromDeg + 0.5 * gap.widthDeg - viewCentreDeg);
  return gap;
}

std::pair<double, double> LandmarkEditor::viewAzimuthSpanDeg() const {
  // The direction the image centre sees, in C0.
  const Vec3 d = calibration_.overlayR_VW().transpose() * Vec3(0, 0, -1);
  return {wrapDeg(directionAzimuthDeg(d)), 0.5 * document_.site().camera.hfovDeg()};
}

}  // namespace vantage
