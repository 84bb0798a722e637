#include "core/calibration/sensor_latency.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "core/sensor/sensor_track.h"
#include "core/util/message_text.h"

namespace vantage {

namespace {

// Residuals beyond this count as this much: a mismatched pair (a repeated pattern, a
// moving object) cannot pull the lag.
constexpr double kTruncatePx = 3.0;
constexpr size_t kJackknifeBlocks = 5;
constexpr double kCoarseStepMs = 2.0;  // the first pass over the whole search

struct FramePair {
  int64_t t0Ns, t1Ns;
  Vec2 measuredPx;
};

struct LagCost {
  double cost = 0.0;
  double scale = 1.0;
  double rmsPx = 0.0;
};

constexpr int kSmoothSteps = 5;

class MovePredictor {
 public:
  MovePredictor(const Recording& recording, const CameraIntrinsics& camera,
                const SensorCalibration& calibration, double smoothMs)
      : samples_(recording.sensor()),
        camera_(camera),
        calibration_(calibration),
        smoothNs_(static_cast<int64_t>(std::llround(smoothMs * 1e6))) {
    centre_ = Vec2(camera.cx, camera.cy);
    ray_ = camera_.backProject(centre_);
  }

  // Where the image centre of the frame at t0 is in the frame at t1, by the sensor at lag L,
  // averaged over shifts of both times by -smooth..+smooth.
  std::optional<Vec2> move(int64_t t0Ns, int64_t t1Ns, int64_t lagNs) const {
    Vec2 sum = Vec2::Zero();
    for (int k = 0; k < kSmoothSteps; ++k) {
      const int64_t shift = lagNs + smoothNs_ * (2 * k - (kSmoothSteps - 1)) / (kSmoothSteps - 1);
      const std::optional<Vec2> m = moveAt(t0Ns + shift, t1Ns + shift);
      if (!m) return std::nullopt;
      sum += *m;
    }
    return sum / kSmoothSteps;
  }

 private:
  std::optional<Vec2> moveAt(int64_t t0Ns, int64_t t1Ns) const {
    const std::optional<Quat> q0 = sensorAt(samples_, t0Ns);
    const std::optional<Quat> q1 = sensorAt(samples_, t1Ns);
    if (!q0 || !q1) return std::nullopt;
    const Mat3 R0 = calibration_.viewFromSensor(toMatrix(*q0));
    const Mat3 R1 = calibration_.viewFromSensor(toMatrix(*q1));
    const Projection p = camera_.project(R1 * (R0.transpose() * ray_));  // eq. (5) both ends
    if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
    return p.pixel - centre_;
  }

  const std::vector<SensorSample>& samples_;
  PinholeCamera camera_;
  SensorCalibration calibration_;
  int64_t smoothNs_;
  Vec2 centre_;
  Vec3 ray_;
};

// The cost of one lag's moves over the pairs outside [skipBegin, skipEnd): the sensor's
// moves scaled by their least-squares gain, residuals truncated.
LagCost costOf(const std::vector<std::optional<Vec2>>& predicted,
               const std::vector<FramePair>& pairs, size_t skipBegin, size_t skipEnd) {
  double mp = 0.0, pp = 0.0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if ((i >= skipBegin && i < skipEnd) || !predicted[i]) continue;
    mp += pairs[i].measuredPx.dot(*predicted[i]);
    pp += predicted[i]->squaredNorm();
  }
  LagCost c;
  c.scale = pp > 0.0 ? mp / pp : 1.0;
  int n = 0;
  double sumSq = 0.0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if ((i >= skipBegin && i < skipEnd) || !predicted[i]) continue;
    const double r2 = (pairs[i].measuredPx - c.scale * *predicted[i]).squaredNorm();
    c.cost += std::min(r2, kTruncatePx * kTruncatePx);
    sumSq += r2;
    ++n;
  }
  c.rmsPx = n > 0 ? std::sqrt(sumSq / n) : 0.0;
  return c;
}

// The best lag on the grid, refined by a parabola through it and its neighbours.
double bestLagMs(const std::vector<double>& lagsMs, const std::vector<double>& costs) {
  const size_t k =
      static_cast<size_t>(std::min_element(costs.begin(), costs.end()) - costs.begin());
  if (k == 0 || k + 1 >= costs.size()) return lagsMs[k];
  const double a = costs[k - 1], b = costs[k], c = costs[k + 1];
  const double denom = a - 2 * b + c;
  if (!(denom > 0.0)) return lagsMs[k];
  const double step = lagsMs[k + 1] - lagsMs[k];
  return lagsMs[k] + 0.5 * (a - c) / denom * step;
}

int64_t msToNs(double ms) { return static_cast<int64_t>(std::llround(ms * 1e6)); }

}  // namespace

std::string SensorLatencyOptions::check() const {
  std::ostringstream err;
  if (fromFrame < 0)
    err << "fromFrame must be >= 0, got " << fromFrame;
  else if (!(seconds > 0.0) || seconds > 3600.0)
    err << "seconds must be in (0, 3600], got " << seconds;
  else if (!(searchMs > 0.0) || searchMs > SensorCalibration::kMaxSensorLatencyMs)
    err << "searchMs must be in (0, " << SensorCalibration::kMaxSensorLatencyMs << "], got "
        << searchMs;
  else if (!(stepMs > 0.0) || stepMs > searchMs)
    err << "stepMs must be in (0, searchMs], got " << stepMs;
  else if (downsample < 1 || downsample > 8)
    err << "downsample must be in [1, 8], got " << downsample;
  else if (pairGapFrames < 1 || pairGapFrames > 30)
    err << "pairGapFrames must be in [1, 30], got " << pairGapFrames;
  else if (!(sensorSmoothMs >= 0.0) || sensorSmoothMs > 100.0)
    err << "sensorSmoothMs must be in [0, 100], got " << sensorSmoothMs;
  else if (!(minShiftPx >= 0.0) || !std::isfinite(minShiftPx))
    err << "minShiftPx must be >= 0, got " << minShiftPx;
  else if (!(maxShiftFraction > 0.0) || maxShiftFraction > 0.5)
    err << "maxShiftFraction must be in (0, 0.5], got " << maxShiftFraction;
  else if (!(minResponse >= 0.0) || minResponse > 1.0)
    err << "minResponse must be in [0, 1], got " << minResponse;
  return err.str();
}

SensorLatencyEstimate estimateSensorLatency(const Recording& recording,
                                            const CameraIntrinsics& camera,
                                            const SensorCalibration& calibration,
                                            const SensorLatencyOptions& options) {
  SensorLatencyEstimate out;
  if (std::string e = options.check(); !e.empty()) {
    out.why = "latency options: " + e;
    return out;
  }
  const std::vector<int64_t>& times = recording.frameTimesNs();
  if (recording.sensor().size() < 2 || options.fromFrame + 1 >= recording.frameCount()) {
    out.why = "the recording has fewer than two frames from frame " +
              std::to_string(options.fromFrame) + ", or no sensor stream";
    return out;
  }
  const MovePredictor predictor(recording, camera, calibration, options.sensorSmoothMs);
  const double scaleDown = 1.0 / options.downsample;
  const double maxShiftPx = options.maxShiftFraction * camera.width;
  const size_t gap = static_cast<size_t>(options.pairGapFrames);

  std::vector<FramePair> pairs;
  FrameReader reader(recording);
  std::deque<std::pair<int64_t, cv::Mat>> recent;  // the last `gap` frames, oldest first
  cv::Mat window;
  const int64_t t0 = times[static_cast<size_t>(options.fromFrame)];
  for (int64_t f = options.fromFrame; f < recording.frameCount(); ++f) {
    const int64_t t = times[static_cast<size_t>(f)];
    if (static_cast<double>(t - t0) * 1e-9 > options.seconds) break;
    cv::Mat small, frame;
    cv::resize(reader.read(f), small, cv::Size(), scaleDown, scaleDown, cv::INTER_AREA);
    small.convertTo(frame, CV_32F);
    if (window.empty()) cv::createHanningWindow(window, frame.size(), CV_32F);
    if (recent.size() == gap) {
      ++out.pairsLookedAt;
      const auto& [earlierT, earlier] = recent.front();
      const std::optional<Vec2> nominal = predictor.move(earlierT, t, 0);
      if (nominal && nominal->norm() >= options.minShiftPx && nominal->norm() <= maxShiftPx) {
        double response = 0.0;
        const cv::Point2d shift = cv::phaseCorrelate(earlier, frame, window, &response);
        const Vec2 measured = Vec2(shift.x, shift.y) * options.downsample;
        if (response >= options.minResponse && measured.norm() <= maxShiftPx)
          pairs.push_back({earlierT, t, measured});
      }
      recent.pop_front();
    }
    recent.emplace_back(t, frame);
  }
  out.pairsUsed = static_cast<int>(pairs.size());
  if (pairs.size() < 3 * kJackknifeBlocks) {
    out.why = "only " + std::to_string(pairs.size()) + " of " + std::to_string(out.pairsLookedAt) +
              " frame pairs show the head turning (at least " + numberText(options.minShiftPx) +
              " px over " + std::to_string(gap) +
              " frames): turn the head, starting and stopping, over the part of the recording used";
    return out;
  }

  auto movesAt = [&](double lagMs) {
    std::vector<std::optional<Vec2>> row;
    row.reserve(pairs.size());
    for (const FramePair& p : pairs) row.push_back(predictor.move(p.t0Ns, p.t1Ns, msToNs(lagMs)));
    return row;
  };
  // Coarse to fine: every coarse step over the whole search, then every step around the best
  // coarse lag; each lag's moves are computed once (the jackknife below searches again).
  std::map<int, std::vector<std::optional<Vec2>>> rows;  // by lag in steps
  auto row = [&](int k) -> const std::vector<std::optional<Vec2>>& {
    auto it = rows.find(k);
    if (it == rows.end()) it = rows.emplace(k, movesAt(k * options.stepMs)).first;
    return it->second;
  };
  const int steps = static_cast<int>(std::floor(options.searchMs / options.stepMs + 1e-9));
  const int coarse = std::max(1, static_cast<int>(std::lround(kCoarseStepMs / options.stepMs)));
  auto search = [&](size_t skipBegin, size_t skipEnd, bool keepCurve) {
    auto bestOf = [&](int from, int to, int stride) {
      std::vector<double> lags, costs;
      for (int k = from; k <= to; k += stride) {
        const LagCost c = costOf(row(k), pairs, skipBegin, skipEnd);
        lags.push_back(k * options.stepMs);
        costs.push_back(c.cost);
        if (keepCurve && stride == coarse) {
          out.lagsMs.push_back(lags.back());
          out.rmsPx.push_back(c.rmsPx);
        }
      }
      return bestLagMs(lags, costs);
    };
    const double coarseBest = bestOf(-steps, steps, coarse);
    const int centre = static_cast<int>(std::lround(coarseBest / options.stepMs));
    return bestOf(std::max(-steps, centre - 2 * coarse), std::min(steps, centre + 2 * coarse), 1);
  };
  out.latencyMs = search(0, 0, true);
  const LagCost atBest = costOf(movesAt(out.latencyMs), pairs, 0, 0);
  out.rmsAtBestPx = atBest.rmsPx;
  out.scale = atBest.scale;
  out.rmsAtZeroPx = costOf(row(0), pairs, 0, 0).rmsPx;

  // Leave one block of consecutive pairs out at a time (the pairs of one turn are not
  // independent, so single pairs would understate the spread).
  std::vector<double> leaveOut;
  const size_t block = pairs.size() / kJackknifeBlocks;
  for (size_t b = 0; b < kJackknifeBlocks; ++b)
    leaveOut.push_back(
        search(b * block, b + 1 == kJackknifeBlocks ? pairs.size() : (b + 1) * block, false));
  const double mean = std::accumulate(leaveOut.begin(), leaveOut.end(), 0.0) / kJackknifeBlocks;
  double ss = 0.0;
  for (double v : leaveOut) ss += (v - mean) * (v - mean);
  out.sigmaMs = std::sqrt((kJackknifeBlocks - 1.0) / kJackknifeBlocks * ss);

  const bool atEdge = std::abs(out.latencyMs) >= options.searchMs - options.stepMs;
  if (atEdge) {
    out.why = "the best lag is at the edge of the search (" + numberText(out.latencyMs) +
              " ms): widen the search, or the sensor and camera clocks disagree by more";
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace vantage
