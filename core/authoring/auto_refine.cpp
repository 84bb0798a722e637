#include "core/authoring/auto_refine.h"

#include <atomic>
#include <chrono>
#include <cstdio>

#include "core/util/clock.h"

namespace vantage {

namespace {

bool sameCalibration(const SensorCalibration& a, const SensorCalibration& b) {
  return a.thetaVW0Deg == b.thetaVW0Deg && a.phiSVDeg == b.phiSVDeg && a.psiSVDeg == b.psiSVDeg &&
         a.thetaSVDeg == b.thetaSVDeg && a.thetaTWDeg == b.thetaTWDeg;
}

}  // namespace

// What the worker thread shares with the frame loop: its inputs (copies), its result
// (written before done is set), and the request to stop.
struct AutoRefine::Job {
  AutoRefineRun run;
  CameraIntrinsics camera;
  std::vector<EdgeView> views;  // the frames are shared, never written
  std::vector<Wireframe> models;
  Vec3 viewpointW = Vec3::Zero();
  std::atomic<bool> done{false};
  std::atomic<bool> cancel{false};
};

AutoRefine::AutoRefine(SiteDocument& document, const SiteWireframes& wireframes,
                       const AlignmentScore& score, const EdgeFitOptions& options)
    : document_(document), wireframes_(wireframes), score_(score), options_(options) {}

AutoRefine::~AutoRefine() {
  if (job_) job_->cancel = true;
  if (thread_.joinable()) thread_.join();
}

Status AutoRefine::start(CalibrationRefinement refinement) {
  if (job_) return Failure{"an auto-refine is running"};
  const Site& site = document_.site();
  if (!site.calibrationInfo.calibrated) return Failure{"calibrate first (Space)"};
  if (wireframes_.models().empty()) return Failure{"no wireframe model: nothing to fit to"};
  const EdgeViewSpread spread = score_.viewSpread();
  if (const std::string advice = edgeViewAdvice(spread, options_.minViews); !advice.empty())
    return Failure{advice};
  auto job = std::make_shared<Job>();
  job->run.refinement = refinement;
  job->run.before = site.calibration;
  job->camera = site.camera;
  job->views = score_.views().views();
  job->models = wireframes_.models();
  job->viewpointW = site.viewpointW;
  EdgeFitOptions options = options_;
  options.refinement = refinement;
  Job* raw = job.get();
  options.cancelled = [raw] { return raw->cancel.load(); };
  job_ = job;
  thread_ = std::thread([job, options] {
    const auto t0 = std::chrono::steady_clock::now();
    job->run.fit =
        fitToEdges(job->camera, job->run.before, job->views, job->models, job->viewpointW, options);
    job->run.fitSec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    job->done = true;
  });
  return Done{};
}

void AutoRefine::poll() {
  if (job_ && job_->done) finish();
}

void AutoRefine::wait() {
  if (thread_.joinable()) thread_.join();
  poll();
}

void AutoRefine::finish() {
  if (thread_.joinable()) thread_.join();
  AutoRefineRun run = std::move(job_->run);
  job_.reset();
  const EdgeFit& f = run.fit;
  char text[400];
  if (!f.ok) {
    run.message = "auto-refine: " + f.problem;
  } else if (f.thetaSVSigmaDeg > kMaxAppliedSigmaDeg) {
    std::snprintf(text, sizeof text,
                  "auto-refine not applied: theta_SV %.2f +- %.2f deg is not pinned down; keep "
                  "views that lean more (look up and down, tilt the head). A sensor whose pitch "
                  "and roll drift looks the same as theta_SV.",
                  f.calibration.thetaSVDeg, f.thetaSVSigmaDeg);
    run.message = text;
  } else if (!sameCalibration(document_.site().calibration, run.before)) {
    run.message = "auto-refine not applied: the calibration changed while it ran; run it again";
  } else {
    const bool full = run.refinement == CalibrationRefinement::kFull;
    CalibrationInfo info = document_.site().calibrationInfo;
    info.createdUtc = utcNow();
    std::snprintf(text, sizeof text,
                  "auto-refine to image edges%s: %d views, theta_SV %.3f -> %.3f +- %.3f deg, "
                  "score %.2f -> %.2f px",
                  full ? " (whole mounting)" : "", f.views, run.before.thetaSVDeg,
                  f.calibration.thetaSVDeg, f.thetaSVSigmaDeg, f.scoreBefore.meanPx,
                  f.scoreAfter.meanPx);
    info.method = text;
    char description[96];
    std::snprintf(description, sizeof description, "Auto-refine %s to %.2f deg",
                  full ? "the mounting, theta_SV" : "theta_SV", f.calibration.thetaSVDeg);
    document_.execute(commands::setCalibration(f.calibration, info, description));
    run.applied = true;
    std::snprintf(text, sizeof text,
                  "theta_SV %.3f +- %.3f deg (was %.3f) from %d views in %.1f s; score %.2f -> "
                  "%.2f px. Ctrl+Z undoes it.",
                  f.calibration.thetaSVDeg, f.thetaSVSigmaDeg, run.before.thetaSVDeg, f.views,
                  run.fitSec, f.scoreBefore.meanPx, f.scoreAfter.meanPx);
    run.message = text;
  }
  last_ = std::move(run);
}

}  // namespace vantage
