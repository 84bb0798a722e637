#include "core/authoring/trace_editor.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/util/message_text.h"
#include "core/util/sha256.h"
#include "core/vision/traced_wireframe.h"

namespace vantage {

namespace fs = std::filesystem;

// Swaps the editor's trace between two states. Commands with the same non-empty mergeKey
// executed one after the other are one step (a drag, typed digits).
class TraceEditor::Change : public SiteCommand {
 public:
  Change(TraceEditor& editor, TraceState before, TraceState after, std::string description,
         std::string mergeKey)
      : editor_(editor),
        before_(std::move(before)),
        after_(std::move(after)),
        description_(std::move(description)),
        mergeKey_(std::move(mergeKey)) {}
  std::string describe() const override { return description_; }
  void redo(Site& /*site*/) override { editor_.state_ = after_; }
  void undo(Site& /*site*/) override { editor_.state_ = before_; }
  bool absorb(const SiteCommand& next) override {
    const auto* n = dynamic_cast<const Change*>(&next);
    if (mergeKey_.empty() || !n || n->mergeKey_ != mergeKey_ || &n->editor_ != &editor_)
      return false;
    after_ = n->after_;  // keep before_: undo returns to before the whole run
    description_ = n->description_;
    return true;
  }

 private:
  TraceEditor& editor_;
  TraceState before_, after_;
  std::string description_;
  std::string mergeKey_;
};

namespace {

std::string vertexName(const TraceVertex& v) {
  return "vertex " + std::to_string(v.second + 1) + " of polyline " + std::to_string(v.first + 1);
}

bool validVertex(const TraceState& s, const TraceVertex& v) {
  return v.first >= 0 && static_cast<size_t>(v.first) < s.polylines.size() && v.second >= 0 &&
         static_cast<size_t>(v.second) < s.polylines[static_cast<size_t>(v.first)].verticesW.size();
}

// A file name part the operator typed: letters, digits, '-', '_', '.', ' ' only.
std::string nameProblem(const std::string& name) {
  if (name.empty()) return "type a name for the model";
  if (name.size() > 100) return "the model's name is longer than 100 characters";
  if (name.front() == '.' || name.front() == ' ')
    return "the model's name must not start with '.' or a space";
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.' || c == ' ';
    if (!ok) return "the model's name may hold letters, digits, '-', '_', '.' and spaces only";
  }
  return "";
}

std::string absolute(const std::string& path) {
  std::error_code ec;
  const fs::path a = fs::absolute(fs::path(path), ec);
  return (ec ? fs::path(path) : a).lexically_normal().string();
}

}  // namespace

TraceEditor::TraceEditor(DocumentFiles& files, const SourceFeed& feed,
                         const CalibrationWorkflow& calibration, SiteSetup& setup)
    : files_(files), feed_(feed), calibration_(calibration), setup_(setup) {}

Result<Mat3> TraceEditor::viewR_VW() const {
  if (const ViewRegistration* r = registration(); r && r->ok) return r->R_VW;
  return sensorR_VW();
}

const ViewRegistration* TraceEditor::registration() const {
  if (registeredSerial_ == 0 || !feed_.hasFrame() || feed_.frameSerial() != registeredSerial_)
    return nullptr;
  return &registration_;
}

Status TraceEditor::setTypedOrientation(const std::optional<EulerZXY>& typed) {
  if (typed && (!std::isfinite(typed->rollDeg) || !std::isfinite(typed->pitchDeg) ||
                !std::isfinite(typed->azimuthDeg) || std::abs(typed->pitchDeg) >= 90.0))
    return Failure{
        "the typed orientation must be finite numbers of degrees, the pitch within "
        "-90 to 90"};
  typed_ = typed;
  registeredSerial_ = 0;  // register the shown frame again from the new orientation
  return Done{};
}

Result<Mat3> TraceEditor::sensorR_VW() const {
  if (typed_) return fromEuler(typed_->rollDeg, typed_->pitchDeg, typed_->azimuthDeg);
  if (const std::optional<Mat3> R = calibration_.calibratedR_VW()) return *R;
  if (feed_.manualHead())
    if (const std::optional<Mat3> R = feed_.frameTruthR_VW()) return *R;
  return Failure{
      "tracing needs the view's orientation: calibrate first (Space while aligning), or turn "
      "the simulator's head by hand (H, manual head)"};
}

GreatCircleFitOptions TraceEditor::defaultFitOptions() {
  GreatCircleFitOptions o;
  o.searchPx = 5.0;
  return o;
}

Status TraceEditor::setFitOptions(const GreatCircleFitOptions& options) {
  if (std::string why = options.check(); !why.empty()) return Failure{"snap: " + why};
  fitOptions_ = options;
  for (auto& entry : fits_) entry.second.frameSerial = 0;  // refit with them
  return Done{};
}

Status TraceEditor::setNewDistanceM(double distanceM) {
  if (!(distanceM > 0) || !std::isfinite(distanceM))
    return Failure{"the distance must be a positive number of metres"};
  newDistanceM_ = distanceM;
  return Done{};
}

Result<Vec3> TraceEditor::directionAt(const Vec2& pixel) const {
  if (!feed_.hasFrame()) return Failure{"no frame shown yet"};
  const Result<Mat3> R = viewR_VW();
  if (!R) return Failure{R.why()};
  const PinholeCamera camera(files_.site().camera);
  if (!camera.isInside(pixel)) return Failure{"outside the image"};
  return Vec3((R->transpose() * camera.backProject(pixel)).normalized());
}

void TraceEditor::apply(TraceState next, std::string description, std::string mergeKey) {
  if (next == state_) return;
  files_.document().execute(std::make_unique<Change>(*this, state_, std::move(next),
                                                     std::move(description), std::move(mergeKey)));
}

Status TraceEditor::click(const Vec2& pixel) {
  const Result<Vec3> d = directionAt(pixel);
  if (!d) return Failure{d.why()};
  TraceState next = state_;
  if (next.open < 0 || static_cast<size_t>(next.open) >= next.polylines.size()) {
    TracePolyline p;
    p.distanceM = newDistanceM_;
    next.polylines.push_back(p);
    next.open = static_cast<int>(next.polylines.size()) - 1;
  }
  TracePolyline& p = next.polylines[static_cast<size_t>(next.open)];
  p.verticesW.push_back(*d);
  const TraceVertex v{next.open, static_cast<int>(p.verticesW.size()) - 1};
  apply(std::move(next), "Trace " + vertexName(v));
  selected_ = v;
  return Done{};
}

Status TraceEditor::endPolyline() {
  if (state_.open < 0) return Failure{"no polyline is being traced"};
  TraceState next = state_;
  const size_t i = static_cast<size_t>(next.open);
  next.open = -1;
  std::string what = "End polyline " + std::to_string(i + 1);
  if (i < next.polylines.size() && next.polylines[i].verticesW.size() < 2) {
    next.polylines.erase(next.polylines.begin() + static_cast<std::ptrdiff_t>(i));
    what = "Drop polyline " + std::to_string(i + 1) + " (one vertex)";
  }
  apply(std::move(next), what);
  selected_.reset();
  return Done{};
}

Status TraceEditor::deleteLastVertex() {
  if (state_.polylines.empty()) return Failure{"nothing traced"};
  const int p = state_.open >= 0 ? state_.open : static_cast<int>(state_.polylines.size()) - 1;
  const auto& vertices = state_.polylines[static_cast<size_t>(p)].verticesW;
  return deleteVertex({p, static_cast<int>(vertices.size()) - 1});
}

Status TraceEditor::moveVertex(const TraceVertex& v, const Vec2& pixel) {
  if (!validVertex(state_, v)) return Failure{"no " + vertexName(v)};
  const Result<Vec3> d = directionAt(pixel);
  if (!d) return Failure{d.why()};
  TraceState next = state_;
  next.polylines[static_cast<size_t>(v.first)].verticesW[static_cast<size_t>(v.second)] = *d;
  apply(std::move(next), "Move traced " + vertexName(v),
        "move " + std::to_string(v.first) + " " + std::to_string(v.second));
  return Done{};
}

Status TraceEditor::deleteVertex(const TraceVertex& v) {
  if (!validVertex(state_, v)) return Failure{"no " + vertexName(v)};
  TraceState next = state_;
  auto& p = next.polylines[static_cast<size_t>(v.first)];
  p.verticesW.erase(p.verticesW.begin() + v.second);
  const bool open = next.open == v.first;
  if (p.verticesW.size() < (open ? 1u : 2u)) {
    next.polylines.erase(next.polylines.begin() + v.first);
    if (open)
      next.open = -1;
    else if (next.open > v.first)
      --next.open;
  }
  apply(std::move(next), "Delete traced " + vertexName(v));
  selected_.reset();
  return Done{};
}

Status TraceEditor::deletePolyline(int polyline) {
  if (polyline < 0 || static_cast<size_t>(polyline) >= state_.polylines.size())
    return Failure{"no polyline " + std::to_string(polyline + 1)};
  TraceState next = state_;
  next.polylines.erase(next.polylines.begin() + polyline);
  if (next.open == polyline)
    next.open = -1;
  else if (next.open > polyline)
    --next.open;
  apply(std::move(next), "Delete traced polyline " + std::to_string(polyline + 1));
  selected_.reset();
  return Done{};
}

Status TraceEditor::setDistanceM(int polyline, double distanceM) {
  if (polyline < 0 || static_cast<size_t>(polyline) >= state_.polylines.size())
    return Failure{"no polyline " + std::to_string(polyline + 1)};
  if (!(distanceM > 0) || !std::isfinite(distanceM))
    return Failure{"the distance must be a positive number of metres"};
  TraceState next = state_;
  next.polylines[static_cast<size_t>(polyline)].distanceM = distanceM;
  apply(std::move(next),
        "Set polyline " + std::to_string(polyline + 1) + " at " + numberText(distanceM) + " m",
        "distance " + std::to_string(polyline));
  return Done{};
}

Result<std::vector<double>> distancesOnSurfaceM(const std::vector<Vec3>& directionsW,
                                                TraceSurface surface, double distanceM) {
  std::vector<double> out;
  if (surface == TraceSurface::kDistance) return std::vector<double>(directionsW.size(), distanceM);
  Vec3 facing = Vec3::Zero();  // the facade's normal: level, towards the polyline's middle
  for (const Vec3& d : directionsW) facing += d.normalized();
  facing.y() = 0;
  if (surface == TraceSurface::kFacade && facing.norm() < 1e-9)
    return Failure{"the polyline looks straight up or down: no facade faces it"};
  facing.normalize();
  for (size_t i = 0; i < directionsW.size(); ++i) {
    const Vec3 d = directionsW[i].normalized();
    if (surface == TraceSurface::kGround) {
      if (d.y() > -std::sin(degToRad(1.0)))
        return Failure{"vertex " + std::to_string(i + 1) +
                       " is not below the horizon: it cannot lie on the ground"};
      out.push_back(distanceM / -d.y());
    } else {
      const double c = d.dot(facing);
      if (c < std::cos(degToRad(80.0)))
        return Failure{"vertex " + std::to_string(i + 1) +
                       " looks along the facade (more than 80 deg from it): it cannot lie on it"};
      out.push_back(distanceM / c);
    }
  }
  return out;
}

Status TraceEditor::setSurface(int polyline, TraceSurface surface) {
  if (polyline < 0 || static_cast<size_t>(polyline) >= state_.polylines.size())
    return Failure{"no polyline " + std::to_string(polyline + 1)};
  const TracePolyline& line = state_.polylines[static_cast<size_t>(polyline)];
  if (line.surface == surface) return Done{};
  if (const auto on = distancesOnSurfaceM(snapped(polyline), surface, line.distanceM); !on)
    return Failure{"polyline " + std::to_string(polyline + 1) + ": " + on.why()};
  TraceState next = state_;
  next.polylines[static_cast<size_t>(polyline)].surface = surface;
  const char* where = surface == TraceSurface::kGround   ? "on the ground"
                      : surface == TraceSurface::kFacade ? "on a facade"
                                                         : "at a distance";
  apply(std::move(next), "Put polyline " + std::to_string(polyline + 1) + " " + where);
  return Done{};
}

Status TraceEditor::clear() {
  if (state_.polylines.empty()) return Done{};
  apply(TraceState{}, "Clear the trace");
  selected_.reset();
  return Done{};
}

std::optional<TraceVertex> TraceEditor::vertexNear(const Vec2& pixel, double nearPx) const {
  const Result<Mat3> R = viewR_VW();
  if (!R) return std::nullopt;
  std::optional<TraceVertex> best;
  double bestD = nearPx;
  for (size_t p = 0; p < state_.polylines.size(); ++p) {
    for (size_t i = 0; i < state_.polylines[p].verticesW.size(); ++i) {
      const TraceVertex v{static_cast<int>(p), static_cast<int>(i)};
      const std::optional<Vec2> px = vertexPixel(v, *R);
      if (!px) continue;
      const double d = (*px - pixel).norm();
      if (d <= bestD) bestD = d, best = v;
    }
  }
  return best;
}

std::optional<TraceVertex> TraceEditor::selected() const {
  if (selected_ && validVertex(state_, *selected_)) return selected_;
  return std::nullopt;
}

TraceEditor::SegmentKey TraceEditor::keyOf(const Vec3& a, const Vec3& b) {
  return {a.x(), a.y(), a.z(), b.x(), b.y(), b.z()};
}

void TraceEditor::update() {
  if (!mode_ || !feed_.hasFrame() || feed_.frameImage().empty()) return;
  const uint64_t serial = feed_.frameSerial();
  // The segments now: those not snapped yet (no fit, not seen or not fitted, or to be fitted
  // again), the oldest tries first.
  std::vector<std::pair<uint64_t, std::pair<Vec3, Vec3>>> stale;
  std::map<SegmentKey, SegmentFit> kept;
  for (const TracePolyline& p : state_.polylines) {
    for (size_t i = 0; i + 1 < p.verticesW.size(); ++i) {
      const SegmentKey key = keyOf(p.verticesW[i], p.verticesW[i + 1]);
      const auto it = fits_.find(key);
      if (it != fits_.end()) kept[key] = it->second;  // segments edited away drop theirs
      const uint64_t fittedOn = it == fits_.end() ? 0 : it->second.frameSerial;
      const bool snappedBefore = it != fits_.end() && it->second.fit.ok && fittedOn != 0;
      if (!snappedBefore && fittedOn != serial)
        stale.push_back({fittedOn, {p.verticesW[i], p.verticesW[i + 1]}});
    }
  }
  fits_ = std::move(kept);
  const cv::Mat& frame = feed_.frameImage();
  if (frame.type() != CV_8UC1 || frame.cols != files_.site().camera.width ||
      frame.rows != files_.site().camera.height)
    return;
  if (registeredSerial_ != serial) registerFrame(serial);
  if (stale.empty()) return;
  const Result<Mat3> R = viewR_VW();
  if (!R) return;
  std::stable_sort(stale.begin(), stale.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  const CameraFrameSampler sampler(frame, files_.site().camera, *R);
  for (size_t k = 0; k < std::min(stale.size(), kFitsPerUpdate); ++k) {
    const auto& [a, b] = stale[k].second;
    const SegmentKey key = keyOf(a, b);
    const bool fittedBefore = fits_.count(key) > 0;
    SegmentFit& entry = fits_[key];
    const GreatCircleFit fit = fitGreatCircleEdge(sampler, a, b, fitOptions_);
    // Not seen in this frame: the fit from where it was seen stands.
    if (fit.tried > 0 || !fittedBefore) entry.fit = fit;
    entry.frameSerial = serial;
  }
}

void TraceEditor::registerFrame(uint64_t serial) {
  registeredSerial_ = serial;
  registration_ = ViewRegistration{};
  const Result<Mat3> R0 = sensorR_VW();
  if (!R0) {
    registration_.why = R0.why();
    return;
  }
  registration_.R_VW = *R0;
  // The segments snapped on other frames, fitted again here through the sensor's
  // orientation: where the frame sees the circles they were snapped to.
  const CameraFrameSampler sampler(feed_.frameImage(), files_.site().camera, *R0);
  const PinholeCamera camera(files_.site().camera);
  std::vector<CircleObservation> seen;
  size_t tried = 0;
  for (const TracePolyline& p : state_.polylines) {
    for (size_t i = 0; i + 1 < p.verticesW.size() && tried < kRegistrationFits; ++i) {
      const auto it = fits_.find(keyOf(p.verticesW[i], p.verticesW[i + 1]));
      if (it == fits_.end() || !it->second.fit.ok || it->second.frameSerial == 0 ||
          it->second.frameSerial == serial)
        continue;
      const GreatCircleFit here =
          fitGreatCircleEdge(sampler, p.verticesW[i], p.verticesW[i + 1], fitOptions_);
      if (here.tried == 0) continue;  // not in view
      ++tried;
      if (!here.ok) continue;
      // The arc as far as this frame sees it: beyond the image the fit says nothing.
      const Vec3 a = p.verticesW[i], b = p.verticesW[i + 1];
      int first = -1, last = -1;
      constexpr int kSteps = 64;
      for (int k = 0; k <= kSteps; ++k) {
        const Vec3 d = (a + (b - a) * (double(k) / kSteps)).normalized();
        if (!camera.project(*R0 * d).inImage()) continue;
        if (first < 0) first = k;
        last = k;
      }
      if (first < 0 || last == first) continue;
      seen.push_back({it->second.fit.normal, here.normal,
                      (a + (b - a) * (double(first) / kSteps)).normalized(),
                      (a + (b - a) * (double(last) / kSteps)).normalized(), here.rmsPx});
    }
  }
  if (tried == 0) {
    registration_.why = "no segment snapped on another frame is in view";
    return;
  }
  ViewRegistrationOptions options;
  options.radPerPx = 1.0 / files_.site().camera.fx;
  registration_ = registerView(*R0, seen, options);
}

GreatCircleFit TraceEditor::fitOf(int polyline, int segment) const {
  GreatCircleFit none;
  none.why = "not fitted yet";
  if (!validVertex(state_, {polyline, segment + 1}) || segment < 0) return none;
  const auto& d = state_.polylines[static_cast<size_t>(polyline)].verticesW;
  const auto it =
      fits_.find(keyOf(d[static_cast<size_t>(segment)], d[static_cast<size_t>(segment) + 1]));
  return it == fits_.end() ? none : it->second.fit;
}

std::vector<Vec3> TraceEditor::snapped(int polyline) const {
  if (polyline < 0 || static_cast<size_t>(polyline) >= state_.polylines.size()) return {};
  const auto& d = state_.polylines[static_cast<size_t>(polyline)].verticesW;
  std::vector<GreatCircleFit> fits;
  for (size_t i = 0; i + 1 < d.size(); ++i) fits.push_back(fitOf(polyline, static_cast<int>(i)));
  return snapPolyline(d, fits);
}

size_t TraceEditor::segmentCount() const {
  size_t n = 0;
  for (const TracePolyline& p : state_.polylines)
    n += p.verticesW.size() >= 2 ? p.verticesW.size() - 1 : 0;
  return n;
}

size_t TraceEditor::fittedCount() const {
  size_t n = 0;
  for (size_t p = 0; p < state_.polylines.size(); ++p)
    for (size_t i = 0; i + 1 < state_.polylines[p].verticesW.size(); ++i)
      n += fitOf(static_cast<int>(p), static_cast<int>(i)).ok ? 1 : 0;
  return n;
}

std::vector<TraceSegmentDrawing> TraceEditor::drawingAt(const Mat3& R_VW) const {
  std::vector<TraceSegmentDrawing> out;
  const PinholeCamera camera(files_.site().camera);
  // Unit directions as points about the origin: projectWireframe then draws the great circle
  // between them, clipped and subdivided.
  auto project = [&](const Vec3& a, const Vec3& b) {
    Wireframe w;
    w.segments.push_back({a, b});
    std::vector<Vec2> pts;
    for (const Polyline2& line : projectWireframe(w, camera, R_VW, Vec3::Zero(), 4.0))
      pts.insert(pts.end(), line.pointsPx.begin(), line.pointsPx.end());
    return pts;
  };
  for (size_t p = 0; p < state_.polylines.size(); ++p) {
    const auto& d = state_.polylines[p].verticesW;
    const std::vector<Vec3> s = snapped(static_cast<int>(p));
    for (size_t i = 0; i + 1 < d.size(); ++i) {
      TraceSegmentDrawing seg;
      seg.polyline = static_cast<int>(p);
      seg.segment = static_cast<int>(i);
      seg.tracedPx = project(d[i], d[i + 1]);
      seg.snappedPx = project(s[i], s[i + 1]);
      const GreatCircleFit fit = fitOf(seg.polyline, seg.segment);
      seg.fitted = fit.ok;
      seg.why = fit.why;
      out.push_back(std::move(seg));
    }
  }
  return out;
}

std::optional<Vec2> TraceEditor::vertexPixel(const TraceVertex& v, const Mat3& R_VW) const {
  if (!validVertex(state_, v)) return std::nullopt;
  const Vec3& d =
      state_.polylines[static_cast<size_t>(v.first)].verticesW[static_cast<size_t>(v.second)];
  const Projection p = PinholeCamera(files_.site().camera).project(R_VW * d);
  if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
  return p.pixel;
}

Result<Wireframe> TraceEditor::build(const std::string& name) const {
  std::vector<TracedLine> lines;
  for (size_t p = 0; p < state_.polylines.size(); ++p) {
    const TracePolyline& line = state_.polylines[p];
    if (line.verticesW.size() < 2) continue;
    const std::vector<Vec3> d = snapped(static_cast<int>(p));
    const auto distances = distancesOnSurfaceM(d, line.surface, line.distanceM);
    if (!distances) return Failure{"polyline " + std::to_string(p + 1) + ": " + distances.why()};
    lines.push_back({d, line.distanceM, *distances});
  }
  return tracedWireframe(name, lines, files_.site().viewpointW);
}

Result<std::string> TraceEditor::modelPath(const std::string& name) const {
  if (std::string why = nameProblem(name); !why.empty()) return Failure{why};
  const fs::path folder = fs::path(absolute(files_.basePath())).parent_path();
  return (folder / (name + ".gltf")).string();
}

Result<std::string> TraceEditor::save(const std::string& name) {
  const Result<std::string> path = modelPath(name);
  if (!path) return path;
  const Result<Wireframe> built = build(name);
  if (!built) return Failure{"cannot save the model: " + built.why()};
  const Wireframe& w = *built;
  if (w.segments.empty()) return Failure{"nothing to save: trace a polyline of two points or more"};
  bool known = false;
  for (const PlacedModelFile& f : files_.modelFiles()) known = known || absolute(f.path) == *path;
  std::error_code ec;
  const bool own = std::find(ownPaths_.begin(), ownPaths_.end(), *path) != ownPaths_.end();
  if (!known && fs::exists(*path, ec))
    return Failure{*path + " exists and is not one of the spot's models: choose another name"};
  if (known && !own)
    return Failure{*path +
                   " is a model of the spot that this trace did not make: Load it "
                   "into the trace to go on with it, or choose another name"};
  try {
    saveWireframeGltf(w, *path);
  } catch (const std::exception& e) {
    return Failure{std::string("model not saved: ") + e.what()};
  }
  if (!own) ownPaths_.push_back(*path);
  savedState_ = state_;
  savedName_ = name;
  if (!known) {
    const Status added = setup_.addModel(*path);
    if (!added) return Failure{"saved " + *path + " but not added: " + added.why()};
    return *path;
  }
  // Written over one of the models: a bare site's file records its hash, and the drawing
  // reads it again.
  if (files_.bare()) {
    std::vector<ModelRef> models = files_.site().models;
    for (ModelRef& m : models) {
      if (absolute(resolveProjectPath(files_.sitePath(), m.path)) != *path) continue;
      std::string why;
      const std::optional<std::string> sha = sha256FileHex(*path, &why);
      if (!sha) return Failure{*path + ": " + why};
      m.sha256 = *sha;
    }
    files_.document().execute(commands::setModels(models));
  }
  setup_.reloadModel(*path);
  return *path;
}

bool TraceEditor::unsaved() const {
  // An empty trace loses nothing: a model saved before stays as it was saved.
  return !state_.polylines.empty() && state_.polylines != savedState_.polylines;
}

Result<size_t> TraceEditor::load(const std::string& name) {
  const Result<std::string> path = modelPath(name);
  if (!path) return Failure{path.why()};
  Wireframe w;
  try {
    w = loadWireframe(*path);
  } catch (const std::exception& e) {
    return Failure{e.what()};
  }
  const Vec3 eye = files_.site().viewpointW;
  TraceState next;
  std::vector<std::vector<double>> distances;  // each vertex's, per polyline
  constexpr double kSameM = 1e-4;              // the file's float32 coordinates join within this
  Vec3 lastEndW = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (const WireframeSegment& seg : w.segments) {
    const double da = (seg.aW - eye).norm(), db = (seg.bW - eye).norm();
    if (!(da > kSameM) || !(db > kSameM))
      return Failure{*path + ": a segment ends at the viewpoint, so it has no direction"};
    if (next.polylines.empty() || !((lastEndW - seg.aW).norm() < kSameM)) {
      next.polylines.push_back({{Vec3((seg.aW - eye) / da)}, da, TraceSurface::kDistance});
      distances.push_back({da});
    }
    next.polylines.back().verticesW.push_back((seg.bW - eye) / db);
    distances.back().push_back(db);
    lastEndW = seg.bW;
  }
  // Each polyline's surface: the first that puts every vertex back where the file has it
  // (a model traced here comes back as traced; another at its first vertex's distance).
  for (size_t p = 0; p < next.polylines.size(); ++p) {
    TracePolyline& line = next.polylines[p];
    const Vec3 first = line.verticesW.front();
    for (TraceSurface surface :
         {TraceSurface::kDistance, TraceSurface::kGround, TraceSurface::kFacade}) {
      double param = distances[p].front();  // kDistance
      if (surface == TraceSurface::kGround) param = -first.y() * distances[p].front();
      if (surface == TraceSurface::kFacade) {
        Vec3 facing = Vec3::Zero();
        for (const Vec3& d : line.verticesW) facing += d;
        facing.y() = 0;
        if (facing.norm() < 1e-9) continue;
        param = first.dot(facing.normalized()) * distances[p].front();
      }
      if (!(param > 0)) continue;
      const auto on = distancesOnSurfaceM(line.verticesW, surface, param);
      bool same = bool(on);
      for (size_t i = 0; same && i < distances[p].size(); ++i)
        same = std::abs((*on)[i] - distances[p][i]) < 1e-3;
      if (same) {
        line.surface = surface;
        line.distanceM = param;
        break;
      }
    }
  }
  if (next.polylines.empty()) return Failure{*path + " has no segments"};
  const size_t n = next.polylines.size();
  apply(std::move(next), "Load " + fs::path(*path).filename().string() + " into the trace");
  selected_.reset();
  if (std::find(ownPaths_.begin(), ownPaths_.end(), *path) == ownPaths_.end())
    ownPaths_.push_back(*path);
  savedState_ = state_;
  savedName_ = name;
  return n;
}

}  // namespace vantage
