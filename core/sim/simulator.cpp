#include "core/sim/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "core/sim/sim_random.h"

namespace vantage {

namespace {

// Independent random streams of one seed.
enum Stream : uint64_t {
  kHeadStream = 1,
  kSensorStream = 2,
  kNoiseTileStream = 3,
  kNoiseOffsetStream = 4,
  kOccluderStream = 5,
  kExposureStream = 6,
};

constexpr double kShare[3] = {0.5, 0.3, 0.2};  // of a bounded sum of three sinusoids

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// Unit world direction at an azimuth (the direction a camera at Ry(azimuth) looks along
// when pitched by elevation): Ry(azimuth)^T (0, 0, -1) tilted up.
Vec3 worldDirection(double azimuthDeg, double elevationDeg) {
  const double a = degToRad(azimuthDeg), e = degToRad(elevationDeg);
  return {-std::sin(a) * std::cos(e), std::sin(e), -std::cos(a) * std::cos(e)};
}

std::string fileName(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

// A passer-by: a vertical capsule at a world azimuth that moves linearly over its crossing,
// from the ground (elevation -60) up to topElevationDeg.
struct Simulator::Occluder {
  double startSec, durationSec;
  double fromAzimuthDeg, toAzimuthDeg;
  double widthDeg, topElevationDeg;
  int grey;
};

std::string SimulatorOptions::check() const {
  std::ostringstream err;
  auto atLeast0 = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!panorama && panoramaPath.empty()) return "no panorama given";
  if (std::string e = camera.check(); !e.empty()) return "camera: " + e;
  if (std::string e = sensor.check(); !e.empty()) return "sensor: " + e;
  if (std::string e = head.check(); !e.empty()) return "head motion: " + e;
  if (!std::isfinite(fps) || fps <= 0 || fps > 1000)
    err << "fps must be in (0, 1000], got " << fps;
  else if (!std::isfinite(durationSec) || durationSec <= 0 || durationSec > 7 * 24 * 3600.0)
    err << "duration must be positive (at most a week), got " << durationSec << " s";
  else if (!atLeast0(imageNoiseSigma) || imageNoiseSigma > 100)
    err << "image noise sigma must be in [0, 100], got " << imageNoiseSigma;
  else if (!atLeast0(exposureDriftPercent) || exposureDriftPercent > 90)
    err << "exposure drift must be in [0, 90] percent, got " << exposureDriftPercent;
  else if (!std::isfinite(exposurePeriodSec) || exposurePeriodSec <= 0)
    err << "exposure period must be positive, got " << exposurePeriodSec;
  else if (!std::isfinite(occluderIntervalSec) || occluderIntervalSec <= 0)
    err << "occluder interval must be positive, got " << occluderIntervalSec;
  else if (!std::isfinite(occluderCrossingSec) || occluderCrossingSec <= 0)
    err << "occluder crossing time must be positive, got " << occluderCrossingSec;
  else if (std::llround(durationSec * fps) < 1)
    err << "duration " << durationSec << " s gives no frame at " << fps << " fps";
  return err.str();
}

nlohmann::json imagingJson(const SimulatorOptions& o) {
  return {{"fps", o.fps},
          {"durationSec", o.durationSec},
          {"imageNoiseSigma", o.imageNoiseSigma},
          {"exposureDriftPercent", o.exposureDriftPercent},
          {"exposurePeriodSec", o.exposurePeriodSec},
          {"occluders", o.occluders},
          {"occluderIntervalSec", o.occluderIntervalSec},
          {"occluderCrossingSec", o.occluderCrossingSec}};
}

Simulator::Simulator(const SimulatorOptions& options)
    : options_(options), noiseOffsets_(deriveSeed(options.seed, kNoiseOffsetStream)) {
  if (const std::string err = options_.check(); !err.empty())
    throw std::invalid_argument("simulator: " + err);
  panorama_ = options_.panorama
                  ? options_.panorama
                  : std::make_shared<const Panorama>(Panorama::load(options_.panoramaPath));
  renderer_ = std::make_unique<PanoramaCamera>(panorama_, options_.camera);
  frameCount_ = std::llround(options_.durationSec * options_.fps);

  // One second of motion beyond the last frame, for the sensor's samples after it.
  head_ = std::make_shared<const HeadMotion>(options_.head, deriveSeed(options_.seed, kHeadStream),
                                             options_.durationSec + 1.0);
  headPose_ = options_.headPose ? options_.headPose : std::make_shared<ScriptedHeadPose>(head_);
  sensor_ = makeSensor();

  const int w = options_.camera.width, h = options_.camera.height;
  if (options_.imageNoiseSigma > 0) {
    SimRandom tile(deriveSeed(options_.seed, kNoiseTileStream));
    noiseTile_.create(2 * h, 2 * w, CV_16SC1);
    for (int r = 0; r < noiseTile_.rows; ++r) {
      auto* row = noiseTile_.ptr<int16_t>(r);
      for (int c = 0; c < noiseTile_.cols; ++c)
        row[c] = cv::saturate_cast<int16_t>(std::lround(tile.normal(options_.imageNoiseSigma)));
    }
    if (options_.renderColour) {
      cv::Mat up, down;
      cv::max(noiseTile_, 0, up);
      cv::max(-noiseTile_, 0, down);
      up.convertTo(up, CV_8U);  // |noise| > 255 saturates: as adding it would
      down.convertTo(down, CV_8U);
      cv::merge(std::vector<cv::Mat>(3, up), noiseUpColour_);
      cv::merge(std::vector<cv::Mat>(3, down), noiseDownColour_);
    }
  }

  SimRandom exposure(deriveSeed(options_.seed, kExposureStream));
  for (int k = 0; k < 3; ++k) {
    gainOmegaRadPerS_[k] = 2.0 * kPi / (options_.exposurePeriodSec * exposure.uniform(0.5, 2.0));
    gainPhaseRad_[k] = exposure.uniform(0.0, 2.0 * kPi);
  }

  if (options_.occluders) {
    SimRandom r(deriveSeed(options_.seed, kOccluderStream));
    double t = options_.head.holdSec;  // nobody walks by during the calibration
    while (true) {
      t += -options_.occluderIntervalSec * std::log(1.0 - r.uniform01());
      if (t >= options_.durationSec) break;
      Occluder o;
      o.startSec = t;
      o.durationSec = options_.occluderCrossingSec * r.uniform(0.7, 1.4);
      o.fromAzimuthDeg = r.uniform(-180.0, 180.0);
      const double crossing = r.uniform(30.0, 90.0);
      o.toAzimuthDeg = o.fromAzimuthDeg + (r.uniform01() < 0.5 ? crossing : -crossing);
      o.widthDeg = r.uniform(6.0, 15.0);
      o.topElevationDeg = r.uniform(5.0, 30.0);
      o.grey = static_cast<int>(r.uniformInt(20, 70));
      occluders_.push_back(o);
    }
  }
}

Simulator::~Simulator() = default;

std::unique_ptr<SimulatedSensor> Simulator::makeSensor() const {
  return std::make_unique<SimulatedSensor>(
      options_.sensor, deriveSeed(options_.seed, kSensorStream),
      [pose = headPose_](int64_t tNs) { return pose->R_VW(tNs); });
}

bool Simulator::seek(int64_t index) {
  if (index < 0 || index >= frameCount_) return false;
  if (index < frameIndex_) {
    sensor_ = makeSensor();
    frameIndex_ = 0;
  }
  if (index > 0 && index > frameIndex_) {
    std::vector<SensorSample> skipped;
    sensor_->generateUntil(frameTNs(index - 1), skipped);
  }
  frameIndex_ = index;
  return true;
}

const Mat3& Simulator::R_VS() const { return sensor_->R_VS(); }
double Simulator::thetaTWDeg() const { return sensor_->thetaTWDeg(); }
double Simulator::thetaSVDeg() const { return toEuler(R_VS().transpose()).azimuthDeg; }

int64_t Simulator::frameTNs(int64_t index) const {
  return std::llround(static_cast<double>(index) * 1e9 / options_.fps);
}

SimulationInfo Simulator::simulationInfo() const {
  SimulationInfo info;
  info.R_VS = R_VS();
  info.thetaTWDeg = thetaTWDeg();
  info.panorama =
      options_.panoramaPath.empty() ? panorama_->name() : fileName(options_.panoramaPath);
  info.seed = options_.seed;
  info.sensorModel = nlohmann::json(options_.sensor);
  info.headMotion = nlohmann::json(options_.head);
  return info;
}

RecordingMeta Simulator::recordingMeta(FrameStorage storage) const {
  RecordingMeta meta;
  meta.camera = options_.camera;
  meta.fps = options_.fps;
  meta.sensorRateHz = options_.sensor.rateHz;
  meta.source = "simulator";
  meta.storage = storage;
  meta.colourFrames = options_.renderColour && panorama_->hasColour();
  meta.simulation = simulationInfo();
  meta.provenance.get() = {{"simulator", imagingJson(options_)}};
  return meta;
}

double Simulator::gainAt(double tS) const {
  double g = 0;
  for (int k = 0; k < 3; ++k)
    g += kShare[k] * std::sin(gainOmegaRadPerS_[k] * tS + gainPhaseRad_[k]);
  return 1.0 + 0.01 * options_.exposureDriftPercent * g;
}

void Simulator::drawOccluders(double tS, const Mat3& R_VW, cv::Mat& image) const {
  const PinholeCamera cam(options_.camera);
  const double lookAzimuthDeg = toEuler(R_VW).azimuthDeg;
  const double pxPerDeg = options_.camera.fx * kPi / 180.0;
  const double reachDeg = 0.5 * options_.camera.hfovDeg() + 30.0;
  for (const Occluder& o : occluders_) {
    if (o.startSec > tS) break;
    const double s = (tS - o.startSec) / o.durationSec;
    if (s >= 1.0) continue;
    const double azimuthDeg = o.fromAzimuthDeg + s * (o.toAzimuthDeg - o.fromAzimuthDeg);
    if (std::abs(angleDiffDeg(azimuthDeg, lookAzimuthDeg)) > reachDeg) continue;
    // A meridian projects to a straight line, so the capsule is a thick line in the image.
    const Vec3 top = R_VW * worldDirection(azimuthDeg, o.topElevationDeg);
    const Vec3 bottom = R_VW * worldDirection(azimuthDeg, -60.0);
    const Projection pt = cam.project(top), pb = cam.project(bottom);
    if (pt.status == ProjectionStatus::kBehindCamera ||
        pb.status == ProjectionStatus::kBehindCamera)
      continue;
    constexpr int kShift = 4;  // sub-pixel bits of the end points
    auto fixed = [](const Vec2& p) {
      return cv::Point(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                       static_cast<int>(std::lround(p.y() * (1 << kShift))));
    };
    const int thickness = std::max(1, static_cast<int>(std::lround(o.widthDeg * pxPerDeg)));
    cv::line(image, fixed(pt.pixel), fixed(pb.pixel), cv::Scalar::all(o.grey), thickness,
             cv::LINE_AA, kShift);
  }
}

void Simulator::addNoise(cv::Mat& image, int x0, int y0) const {
  const cv::Rect window(x0, y0, image.cols, image.rows);
  if (image.channels() == 1) {
    cv::add(image, noiseTile_(window), image, cv::noArray(), CV_8U);
    return;
  }
  cv::add(image, noiseUpColour_(window), image);
  cv::subtract(image, noiseDownColour_(window), image);
}

bool Simulator::next(SourceStep& step) {
  if (frameIndex_ >= frameCount_) return false;
  const auto start = std::chrono::steady_clock::now();
  const int64_t tNs = frameTNs(frameIndex_);
  const double tS = static_cast<double>(tNs) * 1e-9;
  const Mat3 R_VW = headPose_->R_VW(tNs);

  step.frameIndex = frameIndex_;
  step.frameTNs = tNs;
  step.sensor.clear();
  sensor_->generateUntil(tNs, step.sensor);
  step.truth = TruthSample{tNs, toQuat(R_VW)};

  // Render into the step's buffers unless someone else still holds them (a frame queued).
  if (step.image.u != nullptr && step.image.u->refcount > 1) step.image = cv::Mat();
  if (step.colour.u != nullptr && step.colour.u->refcount > 1) step.colour = cv::Mat();
  const auto renderStart = std::chrono::steady_clock::now();
  if (options_.renderColour) {
    renderer_->renderWithColour(R_VW, step.image, step.colour);
  } else {
    renderer_->render(R_VW, step.image);
    step.colour.release();
  }
  lastRenderMs_ = msSince(renderStart);

  // The same effects on both views, the noise one window for both (grey stays as it was).
  const bool colour = !step.colour.empty();
  if (!occluders_.empty()) {
    drawOccluders(tS, R_VW, step.image);
    if (colour) drawOccluders(tS, R_VW, step.colour);
  }
  if (options_.exposureDriftPercent > 0) {
    const double gain = gainAt(tS);
    step.image.convertTo(step.image, CV_8U, gain);
    if (colour) step.colour.convertTo(step.colour, CV_8U, gain);
  }
  if (!noiseTile_.empty()) {
    // A random window of the tile: as good as fresh noise for matching, at a memory
    // read's cost.
    const int x0 = static_cast<int>(noiseOffsets_.uniformInt(0, noiseTile_.cols - step.image.cols));
    const int y0 = static_cast<int>(noiseOffsets_.uniformInt(0, noiseTile_.rows - step.image.rows));
    addNoise(step.image, x0, y0);
    if (colour) addNoise(step.colour, x0, y0);
  }

  ++frameIndex_;
  lastStepMs_ = msSince(start);
  return true;
}

}  // namespace vantage
