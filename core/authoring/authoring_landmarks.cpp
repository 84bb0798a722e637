// AuthoringSession: landmarks, suggestions, coverage, export and live verification.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/authoring/authoring_session.h"
#include "core/site/site_file.h"

namespace vantage {

namespace fs = std::filesystem;

cv::Mat AuthoringSession::greyFrame() const {
  const cv::Mat& image = frameImage();
  if (image.empty() || image.type() == CV_8UC1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

Vec2 AuthoringSession::refineLandmarkPixel(const Vec2& pixel, double snapRadiusPx) const {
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

std::optional<Landmark> AuthoringSession::captureAt(const Vec2& pixel, std::string* why) const {
  const std::optional<Mat3> R_VW = calibratedR_VW();
  if (!R_VW) {
    if (why)
      *why = isOpen() && site().calibrationInfo.calibrated ? "no sensor sample yet"
                                                           : "calibrate first (Space)";
    return std::nullopt;
  }
  const PinholeCamera camera(site().camera);
  const CaptureOptions o = captureOptionsOf(site().matcher);
  std::optional<Landmark> lm =
      captureLandmark(greyFrame(), camera, *R_VW, landmarkDirection(camera, pixel, *R_VW), o, why);
  if (lm) lm->captureTNs = frameTNs();
  return lm;
}

std::optional<int> AuthoringSession::addLandmarkAt(const Vec2& pixel, bool snap, std::string* why) {
  if (!isOpen() || !hasFrame()) {
    if (why) *why = "no frame yet";
    return std::nullopt;
  }
  const Vec2 px = snap ? refineLandmarkPixel(pixel) : pixel;
  std::optional<Landmark> lm = captureAt(px, why);
  if (!lm) return std::nullopt;
  lm->id = site().nextLandmarkId();
  lm->label = "L" + std::to_string(lm->id);
  const int id = lm->id;
  document_->execute(commands::addLandmark(std::move(*lm)));
  selectedLandmark_ = id;
  return id;
}

const Landmark* AuthoringSession::landmark(int id) const {
  if (!isOpen()) return nullptr;
  for (const Landmark& lm : site().landmarks)
    if (lm.id == id) return &lm;
  return nullptr;
}

std::optional<Vec2> AuthoringSession::landmarkPixel(int id) const {
  const Landmark* lm = landmark(id);
  const std::optional<Mat3> R_VW = calibratedR_VW();
  if (!lm || !R_VW) return std::nullopt;
  const Projection p = PinholeCamera(site().camera).project(*R_VW * lm->directionC0);
  if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
  return p.pixel;
}

void AuthoringSession::removeLandmark(int id) {
  if (!landmark(id)) return;
  document_->execute(commands::removeLandmark(id));
  if (selectedLandmark_ == id) selectedLandmark_.reset();
}

void AuthoringSession::renameLandmark(int id, const std::string& label) {
  const Landmark* lm = landmark(id);
  if (lm && lm->label != label) document_->execute(commands::renameLandmark(id, label));
}

void AuthoringSession::setLandmarkEnabled(int id, bool enabled) {
  const Landmark* lm = landmark(id);
  if (lm && lm->enabled != enabled) document_->execute(commands::setLandmarkEnabled(id, enabled));
}

bool AuthoringSession::recaptureLandmark(int id, std::string* why) {
  const Landmark* old = landmark(id);
  const std::optional<Vec2> px = landmarkPixel(id);
  if (!old || !px) {
    if (why) *why = old ? "the landmark is not in view" : "no such landmark";
    return false;
  }
  std::optional<Landmark> lm = captureAt(*px, why);
  if (!lm) return false;
  lm->id = id;
  lm->label = old->label;
  lm->enabled = old->enabled;
  document_->execute(commands::replaceLandmark(std::move(*lm)));
  return true;
}

bool AuthoringSession::nudgeLandmark(int id, const Vec2& deltaPx, std::string* why) {
  const Landmark* old = landmark(id);
  const std::optional<Vec2> px = landmarkPixel(id);
  if (!old || !px) {
    if (why) *why = old ? "the landmark is not in view" : "no such landmark";
    return false;
  }
  std::optional<Landmark> lm = captureAt(*px + deltaPx, why);
  if (!lm) return false;
  lm->id = id;
  lm->label = old->label;
  lm->enabled = old->enabled;
  document_->execute(commands::nudgeLandmark(std::move(*lm)));
  return true;
}

int AuthoringSession::suggestLandmarks(int count) {
  suggestions_.clear();
  const std::optional<Mat3> R_VW = calibratedR_VW();
  if (!R_VW || !hasFrame()) return 0;
  LandmarkSelectorOptions o;
  o.count = static_cast<int>(site().landmarks.size()) + std::max(count, 1);
  o.capture = captureOptionsOf(site().matcher);
  const PinholeCamera camera(site().camera);
  std::vector<LandmarkCandidate> found =
      findLandmarkCandidates(greyFrame(), camera, *R_VW, frameIndex(), o);
  suggestions_ = chooseLandmarks(std::move(found), o, site().landmarks);
  if (static_cast<int>(suggestions_.size()) > count)
    suggestions_.resize(static_cast<size_t>(count));
  for (LandmarkCandidate& c : suggestions_) c.landmark.captureTNs = frameTNs();
  return static_cast<int>(suggestions_.size());
}

std::optional<int> AuthoringSession::acceptSuggestion(size_t index) {
  if (!isOpen() || index >= suggestions_.size()) return std::nullopt;
  Landmark lm = suggestions_[index].landmark;
  lm.id = site().nextLandmarkId();
  lm.label = "L" + std::to_string(lm.id);
  const int id = lm.id;
  document_->execute(commands::addLandmark(std::move(lm)));
  suggestions_.erase(suggestions_.begin() + static_cast<long>(index));
  selectedLandmark_ = id;
  return id;
}

void AuthoringSession::rejectSuggestion(size_t index) {
  if (index < suggestions_.size())
    suggestions_.erase(suggestions_.begin() + static_cast<long>(index));
}

std::vector<CoverageSector> AuthoringSession::landmarkCoverage(int sectors) const {
  sectors = std::max(sectors, 1);
  std::vector<CoverageSector> out(static_cast<size_t>(sectors));
  const double width = 360.0 / sectors;
  for (int i = 0; i < sectors; ++i) {
    out[static_cast<size_t>(i)].fromDeg = -180.0 + i * width;
    out[static_cast<size_t>(i)].toDeg = -180.0 + (i + 1) * width;
  }
  if (!isOpen()) return out;
  for (const Landmark& lm : site().landmarks) {
    if (!lm.enabled) continue;
    const double az = wrapDeg(directionAzimuthDeg(lm.directionC0));
    const int i = std::clamp(static_cast<int>(std::floor((az + 180.0) / width)), 0, sectors - 1);
    ++out[static_cast<size_t>(i)].landmarks;
  }
  return out;
}

std::pair<double, double> AuthoringSession::viewAzimuthSpanDeg() const {
  if (!isOpen()) return {0.0, 0.0};
  // The direction the image centre sees, in C0.
  const Mat3 R_VW = overlayR_VW();
  const Vec3 d = R_VW.transpose() * Vec3(0, 0, -1);
  return {wrapDeg(directionAzimuthDeg(d)), 0.5 * site().camera.hfovDeg()};
}

void AuthoringSession::exportSite(const std::string& path) {
  if (!isOpen()) throw SiteFileError("", {{"", "no site open"}});
  const std::string target = fs::absolute(path).lexically_normal().string();
  // The runtime's checks on the very bytes that will be saved, next to the target (model
  // paths are relative to its folder), before the target is touched.
  const std::string probe = target + ".validate.tmp";
  AtomicWriteOptions noBackup;
  noBackup.keepBackup = false;
  saveSite(site(), probe, noBackup);
  std::vector<SiteProblem> problems = validateSite(probe);
  std::error_code ec;
  fs::remove(probe, ec);
  if (!problems.empty()) throw SiteFileError(target, std::move(problems));
  saveSite(site(), target);
}

bool AuthoringSession::startVerification(std::string* why) {
  verification_.reset();
  if (!isOpen() || !site().calibrationInfo.calibrated) {
    if (why) *why = "calibrate first";
    return false;
  }
  const bool any = std::any_of(site().landmarks.begin(), site().landmarks.end(),
                               [](const Landmark& lm) { return lm.enabled; });
  if (!any) {
    if (why) *why = "no enabled landmark";
    return false;
  }
  verification_ = std::make_unique<LiveVerification>(site());
  verification_->addSensor(historyView_);
  return true;
}

void AuthoringSession::stopVerification() { verification_.reset(); }

std::optional<Mat3> AuthoringSession::correctedR_VW() const {
  if (!verification_ || !hasFrame()) return std::nullopt;
  return verification_->correctedOrientation(frameTNs());
}

std::vector<Polyline2> AuthoringSession::overlayPolylinesAt(const Mat3& R_VW) const {
  std::vector<Polyline2> out;
  if (!isOpen()) return out;
  const PinholeCamera camera(site().camera);
  for (const Wireframe& w : wireframes_) {
    std::vector<Polyline2> p = projectWireframe(w, camera, R_VW, site().viewpointW);
    out.insert(out.end(), std::make_move_iterator(p.begin()), std::make_move_iterator(p.end()));
  }
  return out;
}

}  // namespace vantage
