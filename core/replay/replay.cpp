#include "core/replay/replay.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/runtime/drift_compensator.h"
#include "core/util/svg_plot.h"

namespace vantage {

namespace {

std::string describeCamera(const CameraIntrinsics& k) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%dx%d fx %.3f fy %.3f cx %.3f cy %.3f%s", k.width, k.height, k.fx,
                k.fy, k.cx, k.cy, k.distortion.isZero() ? "" : " with distortion");
  return buf;
}

bool near(double a, double b) { return std::abs(a - b) <= 1e-6; }

std::string fmt(double v, const char* format = "%.9g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void appendOrientation(std::string& out, bool valid, const Mat3& R) {
  if (!valid) {
    out += ",,,,,,,";
    return;
  }
  const Quat q = toQuat(R);
  const EulerZXY e = toEuler(R);
  for (double v : {q.w(), q.x(), q.y(), q.z()}) out += ',' + fmt(v, "%.10f");
  for (double v : {e.rollDeg, e.pitchDeg, e.azimuthDeg}) out += ',' + fmt(v, "%.6f");
}

nlohmann::json statsJson(const ReplayErrorSummary& s) {
  return {
      {"median_px", s.px.median}, {"p95_px", s.px.p95},           {"p99_px", s.px.p99},
      {"max_px", s.px.max},       {"mean_px", s.px.mean},         {"median_deg", s.deg.median},
      {"p95_deg", s.deg.p95},     {"p99_deg", s.deg.p99},         {"max_deg", s.deg.max},
      {"mean_deg", s.deg.mean},   {"max_point_px", s.maxPointPx}, {"max_point_deg", s.maxPointDeg}};
}

}  // namespace

std::string cameraMismatch(const CameraIntrinsics& site, const std::string& siteName,
                           const CameraIntrinsics& source, const std::string& sourceName) {
  const Distortion &a = site.distortion, &b = source.distortion;
  const bool same = site.width == source.width && site.height == source.height &&
                    near(site.fx, source.fx) && near(site.fy, source.fy) &&
                    near(site.cx, source.cx) && near(site.cy, source.cy) && near(a.k1, b.k1) &&
                    near(a.k2, b.k2) && near(a.p1, b.p1) && near(a.p2, b.p2) && near(a.k3, b.k3);
  if (same) return {};
  return "camera mismatch: site " + siteName + " has " + describeCamera(site) + ", " + sourceName +
         " has " + describeCamera(source);
}

Replay::Replay(Site site, std::string siteName, ReplayOptions options)
    : site_(std::move(site)), siteName_(std::move(siteName)), options_(std::move(options)) {
  if (std::string p = siteRuntimeProblem(site_, siteName_); !p.empty()) throw ReplayError(p);
  compensatorOptions_ = options_.compensator ? *options_.compensator : site_.matcher.compensator;
  if (std::string e = compensatorOptions_.check(); !e.empty())
    throw ReplayError("compensator options: " + e);
  for (const Landmark& lm : site_.landmarks)
    if (lm.enabled) landmarks_.push_back(lm);
}

void Replay::run(Source& source, const std::string& sourceName) {
  if (std::string m = cameraMismatch(site_.camera, siteName_, source.camera(), sourceName);
      !m.empty())
    throw ReplayError(m);
  const auto start = std::chrono::steady_clock::now();
  const CheckPoints checkPoints(site_, options_.checkCols, options_.checkRows);

  DriftCompensator compensator(site_.camera, site_.calibration, landmarks_, compensatorOptions_,
                               /*dropFramesWhenBusy=*/false);
  records_.clear();
  scoreLog_.clear();
  if (source.frameCount() > 0) records_.reserve(static_cast<size_t>(source.frameCount()));
  summary_ = {};

  struct InFlight {
    int64_t frameIndex, tNs;
    std::optional<Mat3> trueR_VW;
  };
  std::optional<InFlight> inFlight;
  bool anySensor = false;

  // Completes the record of the frame the matcher has (or had) in hand.
  auto finish = [&](const InFlight& f) {
    compensator.flush();
    // The sensor samples in are those up to the frame's, as the matcher had them.
    const std::optional<FrameResult> result = compensator.takeResult();
    if (result) scoreLog_.add(*result);
    ReplayFrame r = recordFrame(checkPoints, f.tNs, result, compensator.correction(),
                                compensator.sensorOrientation(f.tNs), f.trueR_VW);
    r.frameIndex = f.frameIndex;
    records_.push_back(r);
    if (options_.onFrame) options_.onFrame(static_cast<int64_t>(records_.size()));
  };

  SourceStep step;
  // The source prepares frame i + 1 while the matcher works on frame i.
  while (source.next(step)) {
    if (inFlight) finish(*inFlight);
    for (const SensorSample& s : step.sensor) compensator.addSensorSample(s);
    anySensor |= !step.sensor.empty();
    compensator.addFrame(step.frameTNs, step.image);
    inFlight =
        InFlight{step.frameIndex, step.frameTNs,
                 step.truth ? std::optional<Mat3>(toMatrix(step.truth->R_VW)) : std::nullopt};
  }
  if (inFlight) finish(*inFlight);
  if (!anySensor) throw ReplayError(sourceName + " has no sensor samples: nothing to track");

  // The summary.
  ReplaySummary& s = summary_;
  s.frames = static_cast<int64_t>(records_.size());
  std::vector<double> cost, corrPx, corrDeg, rawPx, rawDeg, tH, azErr;
  double unwrap = 0.0, previous = 0.0;
  bool firstAz = true;
  for (const ReplayFrame& r : records_) {
    s.updates += r.updated;
    if (r.hasSensor) cost.push_back(r.costUs);
    if (r.visible > 0) {
      ++s.framesWithLandmarkVisible;
      if (!s.firstLandmarkVisibleSec) s.firstLandmarkVisibleSec = static_cast<double>(r.tNs) * 1e-9;
    }
    if (!r.hasTruth || r.checkPoints == 0) continue;
    ++s.framesWithTruth;
    corrPx.push_back(r.corrected.meanPx);
    corrDeg.push_back(r.corrected.meanDeg);
    rawPx.push_back(r.uncorrected.meanPx);
    rawDeg.push_back(r.uncorrected.meanDeg);
    s.corrected.maxPointPx = std::max(s.corrected.maxPointPx, r.corrected.maxPx);
    s.corrected.maxPointDeg = std::max(s.corrected.maxPointDeg, r.corrected.maxDeg);
    s.uncorrected.maxPointPx = std::max(s.uncorrected.maxPointPx, r.uncorrected.maxPx);
    s.uncorrected.maxPointDeg = std::max(s.uncorrected.maxPointDeg, r.uncorrected.maxDeg);
    // Unwrapped, so a drift past +-180 deg still fits a line.
    if (!firstAz)
      unwrap += angleDiffDeg(r.uncorrectedAzimuthErrorDeg, previous);
    else
      unwrap = r.uncorrectedAzimuthErrorDeg;
    firstAz = false;
    previous = r.uncorrectedAzimuthErrorDeg;
    tH.push_back(static_cast<double>(r.tNs) * 1e-9 / 3600.0);
    azErr.push_back(unwrap);
  }
  s.costUs = summarizeErrors(cost);
  s.corrected.px = summarizeErrors(corrPx);
  s.corrected.deg = summarizeErrors(corrDeg);
  s.uncorrected.px = summarizeErrors(rawPx);
  s.uncorrected.deg = summarizeErrors(rawDeg);
  s.uncorrectedDriftDegPerHour = fitSlope(tH, azErr);
  s.wallSec = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.framesPerSec = s.wallSec > 0 ? static_cast<double>(s.frames) / s.wallSec : 0.0;
}

std::string orientationCsv(const std::vector<ReplayFrame>& records) {
  std::string out =
      "frame,t_ns,sensor_qw,sensor_qx,sensor_qy,sensor_qz,sensor_roll_deg,sensor_pitch_deg,"
      "sensor_azimuth_deg,corrected_qw,corrected_qx,corrected_qy,corrected_qz,"
      "corrected_roll_deg,corrected_pitch_deg,corrected_azimuth_deg,correction_azimuth_deg,"
      "correction_pitch_deg,correction_roll_deg,visible,reliable,used,updated,cost_us,"
      "visual_inliers\n";
  out.reserve(out.size() + records.size() * 240);
  for (const ReplayFrame& r : records) {
    out += std::to_string(r.frameIndex) + ',' + std::to_string(r.tNs);
    appendOrientation(out, r.hasSensor, r.sensorR_VW);
    appendOrientation(out, r.hasSensor, r.correctedR_VW);
    for (double v : {r.correction.azimuthDeg, r.correction.pitchDeg, r.correction.rollDeg})
      out += ',' + fmt(v, "%.6f");
    out += ',' + std::to_string(r.visible) + ',' + std::to_string(r.reliable) + ',' +
           std::to_string(r.used) + ',' + (r.updated ? "1" : "0") + ',' + fmt(r.costUs, "%.1f") +
           ',' + std::to_string(r.visualInliers) + '\n';
  }
  return out;
}

std::string errorsCsv(const std::vector<ReplayFrame>& records) {
  std::string out =
      "frame,t_ns,check_points,uncorrected_mean_px,uncorrected_max_px,uncorrected_mean_deg,"
      "uncorrected_max_deg,corrected_mean_px,corrected_max_px,corrected_mean_deg,"
      "corrected_max_deg,uncorrected_azimuth_error_deg\n";
  out.reserve(out.size() + records.size() * 120);
  for (const ReplayFrame& r : records) {
    out += std::to_string(r.frameIndex) + ',' + std::to_string(r.tNs) + ',' +
           std::to_string(r.checkPoints);
    if (r.hasTruth && r.checkPoints > 0) {
      for (const RegistrationError* e : {&r.uncorrected, &r.corrected})
        for (double v : {e->meanPx, e->maxPx, e->meanDeg, e->maxDeg}) out += ',' + fmt(v, "%.5f");
      out += ',' + fmt(r.uncorrectedAzimuthErrorDeg, "%.6f");
    } else {
      out += ",,,,,,,,,";
    }
    out += '\n';
  }
  return out;
}

nlohmann::json summaryJson(const Replay& run, const nlohmann::json& extra) {
  const ReplaySummary& s = run.summary();
  nlohmann::json j = {
      {"frames", s.frames},
      {"updates", s.updates},
      {"frames_with_truth", s.framesWithTruth},
      {"frames_with_landmark_visible", s.framesWithLandmarkVisible},
      {"first_landmark_visible_s", s.firstLandmarkVisibleSec
                                       ? nlohmann::json(*s.firstLandmarkVisibleSec)
                                       : nlohmann::json(nullptr)},
      {"cost_us_median", s.costUs.median},
      {"cost_us_p99", s.costUs.p99},
      {"cost_us_max", s.costUs.max},
      {"landmarks", run.enabledLandmarks()},
      {"template_size_px", run.site().matcher.templateSizePx},
      {"mode", run.compensatorOptions().mode == CorrectionMode::kFull ? "full" : "paper"},
      {"score", run.compensatorOptions().match.score == MatchScore::kZncc ? "zncc" : "ssd"},
      {"wall_s", s.wallSec},
      {"frames_per_s", s.framesPerSec}};
  if (s.framesWithTruth > 0) {
    j["corrected"] = statsJson(s.corrected);
    j["uncorrected"] = statsJson(s.uncorrected);
    j["uncorrected_drift_deg_per_hour"] = s.uncorrectedDriftDegPerHour;
  }
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

std::string errorSvg(const std::vector<ReplayFrame>& records, const std::string& title,
                     size_t maxPoints) {
  SvgSeries raw{"without correction (sensor only)", "#d62728", {}, {}};
  SvgSeries fixed{"with correction", "#1f77b4", {}, {}};
  std::vector<const ReplayFrame*> measured;
  for (const ReplayFrame& r : records)
    if (r.hasTruth && r.checkPoints > 0) measured.push_back(&r);
  const size_t bucket =
      maxPoints == 0 ? 1 : std::max<size_t>(1, (measured.size() + maxPoints - 1) / maxPoints);
  for (size_t i = 0; i < measured.size(); i += bucket) {
    const size_t end = std::min(measured.size(), i + bucket);
    double t = 0, a = 0, b = 0;
    for (size_t k = i; k < end; ++k) {
      t += static_cast<double>(measured[k]->tNs) * 1e-9 / 60.0;
      a += measured[k]->uncorrected.meanPx;
      b += measured[k]->corrected.meanPx;
    }
    const double n = static_cast<double>(end - i);
    raw.x.push_back(t / n);
    raw.y.push_back(a / n);
    fixed.x.push_back(t / n);
    fixed.y.push_back(b / n);
  }
  SvgPlot plot;
  plot.title = title;
  plot.xLabel = "time (min)";
  plot.yLabel = "registration error (px)";
  plot.series = {raw, fixed};
  return renderSvgPlot(plot);
}

}  // namespace vantage
