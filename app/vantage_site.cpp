// vantage-site: headless authoring of site files. Each subcommand loads the site, applies
// one edit through the same SiteDocument commands the GUI uses, and saves atomically.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "app/cli_common.h"
#include "core/authoring/project_file.h"
#include "core/calibration/calibration_assistant.h"
#include "core/calibration/calibration_correspondences.h"
#include "core/calibration/landmark_adjustment.h"
#include "core/calibration/landmark_registration.h"
#include "core/calibration/sensor_latency.h"
#include "core/io/recording.h"
#include "core/replay/replay.h"
#include "core/sensor/panorama.h"
#include "core/sensor/sensor_track.h"
#include "core/site/site_document.h"
#include "core/site/site_file.h"
#include "core/site/site_warnings.h"
#include "core/util/clock.h"
#include "core/util/file_lock.h"
#include "core/util/message_text.h"
#include "core/vision/landmark_selector.h"

using namespace vantage;

namespace {

struct CliError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string describeCamera(const CameraIntrinsics& k) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%dx%d fx %.2f fy %.2f cx %.2f cy %.2f (%.1f x %.1f deg)", k.width,
                k.height, k.fx, k.fy, k.cx, k.cy, k.hfovDeg(), k.vfovDeg());
  return buf;
}

bool sameCamera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  auto near = [](double x, double y) {
    return std::abs(x - y) <= 1e-6 * std::max(1.0, std::abs(x));
  };
  return a.width == b.width && a.height == b.height && near(a.fx, b.fx) && near(a.fy, b.fy) &&
         near(a.cx, b.cx) && near(a.cy, b.cy) && near(a.distortion.k1, b.distortion.k1) &&
         near(a.distortion.k2, b.distortion.k2) && near(a.distortion.p1, b.distortion.p1) &&
         near(a.distortion.p2, b.distortion.p2) && near(a.distortion.k3, b.distortion.k3);
}

Recording openRecordingFor(const Site& site, const std::string& dir) {
  Recording rec = Recording::open(dir);
  for (const std::string& w : rec.warnings())
    std::fprintf(stderr, "vantage-site: warning: %s: %s\n", terminalSafe(dir).c_str(),
                 terminalSafe(w).c_str());
  if (!sameCamera(rec.meta().camera, site.camera))
    throw CliError("the recording's camera (" + describeCamera(rec.meta().camera) +
                   ") differs from the site's (" + describeCamera(site.camera) + ")");
  if (rec.sensor().empty()) throw CliError(dir + ": the recording has no sensor data");
  return rec;
}

void checkFrame(const Recording& rec, int64_t frame) {
  if (frame < 0 || frame >= rec.frameCount())
    throw CliError("frame " + std::to_string(frame) + " is outside the recording (0.." +
                   std::to_string(rec.frameCount() - 1) + ")");
}

// Why a calibration at `frame` has no sensor sample to average: the window and the
// nearest sample. The recording has sensor samples (openRecordingFor).
std::string noSensorSampleNear(const Recording& rec, const std::string& dir, int64_t frame,
                               double averageMs) {
  const int64_t t = rec.frameTimesNs()[static_cast<size_t>(frame)];
  const std::vector<SensorSample>& s = rec.sensor();
  const auto after = std::lower_bound(s.begin(), s.end(), t,
                                      [](const SensorSample& a, int64_t b) { return a.tNs < b; });
  auto distance = [t](const SensorSample& x) {
    return std::abs(static_cast<double>(x.tNs) - static_cast<double>(t)) * 1e-9;
  };
  const SensorSample& nearest = after == s.end() ? s.back()
                                : after == s.begin() || distance(*after) < distance(after[-1])
                                    ? *after
                                    : after[-1];
  char text[256];
  std::snprintf(text, sizeof text,
                "frame %" PRId64 " (t_ns %" PRId64
                ") has no sensor sample within its averaging "
                "window (--average-ms %g); the nearest is at t_ns %" PRId64
                ", %.3f s away, and R_ST^0 from it would not be the aligned view's",
                frame, t, averageMs, nearest.tNs, distance(nearest));
  return dir + "/sensor.csv: " + text +
         " (calibrate at a frame the sensor covers, or widen --average-ms)";
}

// The frame the calibration was aligned at, from its note ("...: REC frame F, ..."), when
// the note names this recording; else -1.
int64_t alignedFrameOf(const Site& site, const std::string& recording) {
  const std::string& m = site.calibrationInfo.method;
  const std::string name = std::filesystem::path(recording).filename().string();
  const std::string key = ": " + name + " frame ";
  const size_t at = m.find(key);
  if (name.empty() || at == std::string::npos) return -1;
  char* end = nullptr;
  const long long frame = std::strtoll(m.c_str() + at + key.size(), &end, 10);
  return end == m.c_str() + at + key.size() ? -1 : static_cast<int64_t>(frame);
}

// The calibrated orientation of the camera at a frame, from the sensor alone (eq. 5).
Mat3 viewAtFrame(const Site& site, const Recording& rec, int64_t frame) {
  if (!site.calibrationInfo.calibrated)
    throw CliError("the site is not calibrated yet: run `vantage-site calibrate` first");
  const int64_t tNs = rec.frameTimesNs()[static_cast<size_t>(frame)];
  const Quat q = *sensorAt(rec.sensor(), tNs + site.calibration.sensorLatencyNs());
  return site.calibration.viewFromSensor(toMatrix(q));
}

// How fast the sensor turns around a frame (over +-50 ms).
double turnRateDegPerSec(const Recording& rec, int64_t frame) {
  constexpr int64_t kHalfNs = 50'000'000;
  const int64_t t = rec.frameTimesNs()[static_cast<size_t>(frame)];
  const Quat a = *sensorAt(rec.sensor(), t - kHalfNs);
  const Quat b = *sensorAt(rec.sensor(), t + kHalfNs);
  return rotationAngleDeg(toMatrix(a), toMatrix(b)) / (2 * kHalfNs * 1e-9);
}

void printLandmark(const Landmark& lm) {
  std::printf(
      "  %3d  %-20s az %8.3f el %7.3f  texture %8.1f uniqueness %.3f%s%s%s\n", lm.id,
      lm.label.empty() ? "-" : terminalSafe(lm.label).c_str(), directionAzimuthDeg(lm.directionC0),
      directionElevationDeg(lm.directionC0), lm.quality.texture, lm.quality.uniqueness,
      lm.quality.weakTexture ? "  [weak texture]" : "",
      lm.quality.weakUniqueness ? "  [weak uniqueness]" : "", lm.enabled ? "" : "  (disabled)");
}

// The registered landmarks (flagged in reg) and the chain's helpers adjusted together over
// the recording, with theta_SV if asked; prints what moved, or why nothing did. Returns the
// adjusted theta_SV, which the landmarks now belong to, when it was estimated.
std::optional<double> adjustRegistered(const Site& site, const Recording& rec, int64_t fromFrame,
                                       const RegistrationReport& reg, bool withThetaSV,
                                       std::vector<Landmark>& registered) {
  std::vector<size_t> which;
  std::vector<Landmark> toAdjust;
  for (size_t i = 0; i < registered.size(); ++i) {
    if (!reg.registeredFlags[i]) continue;
    which.push_back(i);
    toAdjust.push_back(registered[i]);
  }
  if (toAdjust.empty()) return std::nullopt;
  LandmarkAdjustmentOptions options;
  options.estimateThetaSV = withThetaSV;
  options.progress = [](int64_t f, int64_t last) {
    if (f % 30 == 0 || f == last)
      std::fprintf(stderr, "\radjusting the landmarks: frame %lld of %lld",
                   static_cast<long long>(f), static_cast<long long>(last));
  };
  LandmarkAdjustmentReport rep;
  const std::vector<Landmark> adjusted =
      adjustLandmarks(site, rec, toAdjust, reg.helperLandmarks, fromFrame, options, &rep);
  std::fprintf(stderr, "\n");
  if (!rep.ok) {
    std::printf("landmarks not adjusted: %s\n", rep.why.c_str());
    return std::nullopt;
  }
  for (size_t k = 0; k < which.size(); ++k) registered[which[k]] = adjusted[k];
  std::vector<double> shifts = rep.shiftDeg;
  std::sort(shifts.begin(), shifts.end());
  std::printf(
      "adjusted %zu landmarks with %zu helpers over %d frames, %d matches (%d left out): rms "
      "%.2f -> %.2f px; moved median %.3f, largest %.3f deg\n",
      toAdjust.size(), reg.helperLandmarks.size(), rep.frames, rep.observations, rep.rejected,
      rep.rmsBeforePx, rep.rmsAfterPx, shifts[shifts.size() / 2], shifts.back());
  if (!rep.thetaSVNote.empty()) std::printf("%s\n", rep.thetaSVNote.c_str());
  if (!rep.thetaSVEstimated) return std::nullopt;
  std::printf("theta_SV %.4f deg (std %.4f, was %.4f) from the adjustment\n", rep.thetaSVDeg,
              rep.thetaSVSigmaDeg, site.calibration.thetaSVDeg);
  return rep.thetaSVDeg;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vantage-site: create and edit Vantage site files without the GUI"};
  app.require_subcommand(1);
  double lockWaitSec = 1.0;
  app.add_option("--lock-wait-s", lockWaitSec,
                 "how long a subcommand that writes the site waits for another writer of it "
                 "to finish before it refuses")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();

  // new
  std::string newOut, newName, newFromRecording;
  int width = 640, height = 480;
  double hfovDeg = 51.0, vfovDeg = 39.0;
  bool force = false;
  auto* cmdNew = app.add_subcommand("new", "create a site file");
  cmdNew->add_option("--out", newOut, "site file to create")->required();
  cmdNew->add_option("--name", newName, "site name");
  cmdNew->add_option("--camera-from", newFromRecording,
                     "take the camera from a recording's meta.json (the site records that it "
                     "was authored on it: the tool opens the site on it)");
  std::string newPanorama;
  cmdNew->add_option("--panorama", newPanorama,
                     "the panorama the site is authored on in the simulator (recorded in the "
                     "site: the tool opens the site on it)");
  cmdNew->add_option("--width", width, "image width px")->check(CLI::Range(16, 16384));
  cmdNew->add_option("--height", height, "image height px")->check(CLI::Range(16, 16384));
  cmdNew->add_option("--hfov-deg", hfovDeg, "horizontal field of view")
      ->check(CLI::Range(1.0, 170.0));
  cmdNew->add_option("--vfov-deg", vfovDeg, "vertical field of view (0: square pixels)")
      ->check(CLI::Range(0.0, 170.0));
  cmdNew->add_flag("--force", force, "replace an existing file");

  // calibrate
  std::string site, recording;
  int64_t frame = 0;
  double initialAzimuthDeg = 0.0, thetaSVDeg = 0.0, averageMs = 100.0;
  auto* cmdCal =
      app.add_subcommand("calibrate", "sensor calibration from an aligned frame (paper 5.2)");
  cmdCal->add_option("site", site, "site file")->required();
  cmdCal->add_option("--recording", recording, "recording folder")->required();
  cmdCal->add_option("--at-frame", frame, "frame at which the view was aligned to R_VW^0")
      ->required();
  // Angles within one turn either way: 1e308 is a typo, not an azimuth.
  const CLI::Range angleRange(-360.0, 360.0);
  cmdCal->add_option("--initial-azimuth-deg", initialAzimuthDeg, "theta_VW^0 of the alignment")
      ->required()
      ->check(angleRange);
  cmdCal->add_option("--theta-sv-deg", thetaSVDeg, "theta_SV (tuned later)")->check(angleRange);
  cmdCal->add_option("--average-ms", averageMs, "average sensor samples over this window")
      ->check(CLI::Range(0.0, 5000.0));

  // add-landmark
  std::string pixelText, label;
  auto* cmdAdd =
      app.add_subcommand("add-landmark", "capture a landmark at a pixel (paper 3.2-3.3)");
  cmdAdd->add_option("site", site, "site file")->required();
  cmdAdd->add_option("--recording", recording, "recording folder")->required();
  cmdAdd->add_option("--frame", frame, "frame to pick from")->required();
  cmdAdd->add_option("--pixel", pixelText, "X,Y in pixels")->required();
  cmdAdd->add_option("--label", label, "label");

  // auto-landmarks
  int count = 10, everyFrames = 5;
  double maxTurnDegPerSec = 3.0;
  double seconds = 90.0;
  auto* cmdAuto = app.add_subcommand("auto-landmarks", "choose distinctive, well-spread landmarks");
  cmdAuto->add_option("site", site, "site file")->required();
  cmdAuto->add_option("--recording", recording, "recording folder")->required();
  cmdAuto->add_option("--count", count, "how many")->check(CLI::Range(1, 1000));
  cmdAuto->add_option("--from-frame", frame, "first frame to look at (right after calibration)");
  cmdAuto->add_option("--seconds", seconds, "how much of the recording to look through")
      ->check(CLI::Range(0.1, 3600.0));
  cmdAuto->add_option("--max-turn-deg-per-s", maxTurnDegPerSec,
                      "look only at frames where the head turns slower than this");
  cmdAuto->add_option("--every-frames", everyFrames, "look at one frame in this many")
      ->check(CLI::Range(1, 10000));
  std::string adjustName = "on";
  cmdAuto
      ->add_option("--adjust", adjustName,
                   "after the registration, adjust all landmark directions together over the "
                   "recording (docs/landmarks.md)")
      ->check(CLI::IsMember({"on", "off"}));
  std::string adjustThetaName = "on";
  cmdAuto
      ->add_option("--adjust-theta-sv", adjustThetaName,
                   "solve for theta_SV in the adjustment too (a site without landmarks only)")
      ->check(CLI::IsMember({"on", "off"}));

  // set-theta-sv
  auto* cmdTheta = app.add_subcommand("set-theta-sv", "set theta_SV; theta_TW follows by eq. (11)");
  cmdTheta->add_option("site", site, "site file")->required();
  cmdTheta->add_option("--deg", thetaSVDeg, "theta_SV in degrees")->required()->check(angleRange);

  // estimate-theta-sv
  CorrespondenceOptions corr;
  corr.seconds = 30.0;
  bool full = false, dryRun = false, forceLandmarks = false;
  TiltDriftModel tiltModel;
  double& tiltKnotSec = tiltModel.knotSpacingSec;
  tiltKnotSec = 0.0;  // off: on a sensor that holds its tilt the model costs accuracy
  int64_t alignedAtFrame = -1;
  auto* cmdEstimate = app.add_subcommand(
      "estimate-theta-sv",
      "estimate theta_SV (or with --full the whole mounting) from features matched over a "
      "recording in which the head pitches and rolls (docs/calibration.md)");
  cmdEstimate->add_option("site", site, "site file (calibrated)")->required();
  cmdEstimate->add_option("--recording", recording, "recording folder")->required();
  cmdEstimate->add_option("--from-frame", corr.fromFrame, "first frame to look at");
  cmdEstimate->add_option("--seconds", corr.seconds, "how much of the recording to use")
      ->check(CLI::Range(0.5, 3600.0));
  cmdEstimate->add_option("--every-frames", corr.everyFrames, "look at one frame in this many")
      ->check(CLI::Range(1, 10000));
  cmdEstimate
      ->add_option("--tilt-knot-s", tiltKnotSec,
                   "fit the sensor's pitch/roll error drift, piecewise linear with knots "
                   "this many seconds apart (0: do not)")
      ->check(CLI::Range(0.0, 3600.0));
  cmdEstimate
      ->add_option("--tilt-prior-deg", tiltModel.priorSigmaDeg,
                   "prior 1-sigma of the pitch/roll error at each knot")
      ->check(CLI::Range(0.001, 30.0));
  cmdEstimate->add_option("--aligned-at-frame", alignedAtFrame,
                          "frame of the recording the calibration was aligned at, where the "
                          "tilt error is zero (default: the frame named by the calibration "
                          "note when it names this recording, else --from-frame)");
  cmdEstimate->add_flag("--full", full,
                        "refine phi_SV and psi_SV too (theta_TW keeps following eq. 11)");
  cmdEstimate->add_flag("--dry-run", dryRun, "print the estimate, leave the site as it is");
  cmdEstimate->add_flag("--force", forceLandmarks,
                        "update the calibration even though the site has landmarks");

  // estimate-latency
  SensorLatencyOptions latency;
  auto* cmdLatency = app.add_subcommand(
      "estimate-latency",
      "estimate how far the sensor's time stamps lag the camera's, from a recording in which "
      "the head turns, starting and stopping (docs/calibration.md)");
  cmdLatency->add_option("site", site, "site file (calibrated)")->required();
  cmdLatency->add_option("--recording", recording, "recording folder")->required();
  cmdLatency->add_option("--from-frame", latency.fromFrame, "first frame to look at");
  cmdLatency->add_option("--seconds", latency.seconds, "how much of the recording to use")
      ->check(CLI::Range(0.5, 3600.0));
  cmdLatency->add_option("--search-ms", latency.searchMs, "the lags tried, this far either way")
      ->check(CLI::Range(1.0, SensorCalibration::kMaxSensorLatencyMs));
  cmdLatency->add_flag("--dry-run", dryRun, "print the estimate, leave the site as it is");

  auto* cmdInfo = app.add_subcommand("info", "print a site file");
  cmdInfo->add_option("site", site, "site file")->required();
  auto* cmdValidate = app.add_subcommand("validate", "check a site file and its models");
  cmdValidate->add_option("site", site, "site file")->required();
  cmdValidate->add_option("--recording", recording,
                          "also track the site over this recording and warn about landmarks "
                          "whose match score drifts (things that move)");

  CLI11_PARSE(app, argc, argv);

  const auto lockWait = std::chrono::milliseconds(static_cast<int64_t>(lockWaitSec * 1000));
  try {
    if (*cmdNew) {
      const FileLock lock(newOut, lockWait);
      if (std::filesystem::exists(newOut) && !force)
        throw CliError(newOut + " exists (use --force to replace it)");
      if (!newFromRecording.empty() && !newPanorama.empty())
        throw CliError("--camera-from and --panorama name two sources: give one");
      Site s;
      s.name = newName.empty() ? std::filesystem::path(newOut).stem().string() : newName;
      s.camera = newFromRecording.empty()
                     ? CameraIntrinsics::fromFov(width, height, hfovDeg, vfovDeg)
                     : Recording::open(newFromRecording).meta().camera;
      // What the site is authored on, relative to its folder when inside it, for the tool
      // to open a bare site on (a site without a project).
      if (!newFromRecording.empty())
        s.authoredWith =
            AuthoredWith{AuthoredWith::Kind::kRecording, pathForProject(newFromRecording, newOut)};
      if (!newPanorama.empty()) {
        readPanoramaHeader(newPanorama);
        s.authoredWith =
            AuthoredWith{AuthoredWith::Kind::kPanorama, pathForProject(newPanorama, newOut)};
      }
      saveSite(s, newOut);
      std::printf("created %s: camera %s\n", newOut.c_str(), describeCamera(s.camera).c_str());
      return 0;
    }
    if (*cmdValidate) {
      const std::vector<SiteProblem> problems = validateSite(site);
      for (const SiteProblem& p : problems)
        std::printf("%s: %s\n", terminalSafe(site).c_str(), terminalSafe(p.toString()).c_str());
      if (!problems.empty()) return 1;
      // Valid, but it may track poorly: said, and still valid (exit 0).
      const Site loaded = loadSite(site);
      std::vector<SiteWarning> warnings = siteWarnings(loaded);
      if (!recording.empty()) {
        // The runtime over the recording, every frame, as vantage-track replays it.
        const std::unique_ptr<Source> source =
            makeRecordingSource(openRecordingFor(loaded, recording));
        cli::Progress progress("vantage-site", source->frameCount(), source->fps());
        ReplayOptions options;
        options.onFrame = [&](int64_t done) { progress.update(done); };
        Replay run(loaded, site, options);  // ReplayError: not calibrated, no enabled landmark
        run.run(*source, "recording " + recording);
        for (SiteWarning& w :
             scoreDriftWarnings(loaded, run.scoreLog(), "the recording " + recording))
          warnings.push_back(std::move(w));
      }
      for (const SiteWarning& w : warnings)
        std::printf("%s: warning: %s\n", terminalSafe(site).c_str(),
                    terminalSafe(w.toString()).c_str());
      std::printf("%s: valid\n", terminalSafe(site).c_str());
      return 0;
    }

    // Held from before the site is read until after it is saved, so that a second
    // writer cannot load the same version and save over this one's change.
    std::optional<FileLock> lock;
    if (!*cmdInfo && !(*cmdEstimate && dryRun)) lock.emplace(site, lockWait);
    SiteDocument doc(loadSite(site));
    if (*cmdInfo) {
      const Site& s = doc.site();
      std::printf("site        %s\n", terminalSafe(s.name).c_str());
      if (!s.notes.empty()) std::printf("notes       %s\n", terminalSafe(s.notes).c_str());
      std::printf("camera      %s\n", describeCamera(s.camera).c_str());
      const SensorCalibration& c = s.calibration;
      if (s.calibrationInfo.calibrated)
        std::printf(
            "calibration theta_VW0 %.3f  phi_SV %.3f  psi_SV %.3f  theta_SV %.3f  "
            "theta_TW %.3f deg\n            %s, %s\n",
            c.thetaVW0Deg, c.phiSVDeg, c.psiSVDeg, c.thetaSVDeg, c.thetaTWDeg,
            terminalSafe(s.calibrationInfo.createdUtc).c_str(),
            terminalSafe(s.calibrationInfo.method).c_str());
      else
        std::printf("calibration none yet\n");
      const CompensatorOptions& t = s.matcher.compensator;
      std::printf(
          "matcher     N %d  m %d  n %d  %s  min similarity %.2f  min reliable %d  %s mode\n",
          s.matcher.templateSizePx, t.searchHalfWidthPx, t.searchHalfHeightPx,
          t.match.score == MatchScore::kSsd ? "SSD" : "ZNCC", t.match.minSimilarity, t.minReliable,
          t.mode == CorrectionMode::kPaper ? "paper" : "full");
      std::printf("landmarks   %zu\n", s.landmarks.size());
      for (const Landmark& lm : s.landmarks) printLandmark(lm);
      for (const ModelRef& m : s.models)
        std::printf("model       %s\n", terminalSafe(m.path).c_str());
      return 0;
    }

    if (*cmdTheta) {
      if (!doc.site().calibrationInfo.calibrated) throw CliError("the site is not calibrated yet");
      doc.execute(commands::setThetaSV(thetaSVDeg));
      std::printf("theta_SV %.3f deg, theta_TW %.3f deg\n", doc.site().calibration.thetaSVDeg,
                  doc.site().calibration.thetaTWDeg);
    } else if (*cmdCal) {
      const Recording rec = openRecordingFor(doc.site(), recording);
      checkFrame(rec, frame);
      const int64_t t = rec.frameTimesNs()[static_cast<size_t>(frame)];
      const int64_t half = static_cast<int64_t>(averageMs * 0.5e6);
      const SensorAverage avg = averageSensor(rec.sensor(), t - half, t + half);
      if (avg.count == 0) throw CliError(noSensorSampleNear(rec, recording, frame, averageMs));
      const Mat3 R_ST0 = avg.R_ST;
      SensorCalibration c = SensorCalibration::fromAlignment(initialAzimuthDeg, R_ST0, thetaSVDeg);
      // The latency is the sensor's and the camera's, not the alignment's: it stays.
      c.sensorLatencyMs = doc.site().calibration.sensorLatencyMs;
      std::ostringstream method;
      method << "visual cue (paper 5.2): " << std::filesystem::path(recording).filename().string()
             << " frame " << frame << ", " << avg.count << " sensor samples averaged";
      doc.execute(commands::setCalibration(c, {true, utcNow(), method.str()}));
      std::printf("R_ST^0 from %d samples (spread %.4f deg)\n", avg.count, avg.spreadDeg);
      std::printf("phi_SV %.4f  psi_SV %.4f  theta_SV %.4f  theta_TW %.4f deg\n", c.phiSVDeg,
                  c.psiSVDeg, c.thetaSVDeg, c.thetaTWDeg);
    } else if (*cmdEstimate) {
      const Recording rec = openRecordingFor(doc.site(), recording);
      checkFrame(rec, corr.fromFrame);
      const Site& s = doc.site();
      if (!s.calibrationInfo.calibrated)
        throw CliError("the site is not calibrated yet: run `vantage-site calibrate` first");
      // Landmark directions were captured through the old calibration: a new theta_SV
      // makes them inconsistent until they are captured again.
      if (!s.landmarks.empty() && !dryRun && !forceLandmarks)
        throw CliError("the site has " + std::to_string(s.landmarks.size()) +
                       " landmarks captured with the current calibration; their directions "
                       "would need capturing again after theta_SV changes (remove them, or use "
                       "--force and capture them again, or --dry-run)");
      if (!s.landmarks.empty())
        std::fprintf(stderr,
                     "warning: the site's %zu landmarks were captured with the old calibration; "
                     "capture them again\n",
                     s.landmarks.size());
      corr.capture = captureOptionsOf(s.matcher);
      const CorrespondenceSet set = collectCorrespondences(rec, s.calibration, corr);
      std::printf("frames %" PRId64 "..%" PRId64
                  ": %d looked at, %d features picked in %d frames, "
                  "%d of %d matches kept, %zu observations\n",
                  set.firstFrame, set.lastFrame, set.frames, set.features, set.picks, set.matches,
                  set.attempts, set.observations.size());
      const CalibrationRefinement refinement =
          full ? CalibrationRefinement::kFull : CalibrationRefinement::kThetaSV;
      std::optional<TiltDriftModel> tiltDrift;
      if (tiltKnotSec > 0) {
        int64_t reference = alignedAtFrame >= 0 ? alignedAtFrame : alignedFrameOf(s, recording);
        if (reference < 0) reference = corr.fromFrame;
        checkFrame(rec, reference);
        tiltModel.referenceTNs = rec.frameTimesNs()[static_cast<size_t>(reference)];
        tiltDrift = tiltModel;
        std::printf("tilt error drift: knots every %.1f s, zero at frame %" PRId64 "\n",
                    tiltKnotSec, reference);
      }
      const CalibrationFit fit =
          tiltDrift
              ? fitCalibration(s.camera, s.calibration, set.observations, refinement, *tiltDrift)
              : fitCalibration(s.camera, s.calibration, set.observations, refinement);
      if (!fit.ok) throw CliError("cannot estimate theta_SV: " + fit.why);
      const SensorCalibration& c = fit.calibration;
      std::printf("residual rms %.3f px (%.4f deg) before, %.3f px (%.4f deg) after, max %.2f px\n",
                  fit.rmsBeforePx, fit.rmsBeforeDeg, fit.rmsAfterPx, fit.rmsAfterDeg,
                  fit.maxAfterPx);
      std::printf("%d observations of %d features used, %d rejected as mismatches\n",
                  fit.observations, fit.points, fit.outliers);
      if (tiltDrift)
        std::printf("tilt error drift: %d knots, largest %.3f deg\n", fit.tiltKnots,
                    fit.largestTiltDriftDeg);
      std::printf("theta_SV %.4f deg (std %.4f, was %.4f)\n", c.thetaSVDeg, fit.thetaSVStdDeg,
                  s.calibration.thetaSVDeg);
      std::printf("phi_SV %.4f  psi_SV %.4f  theta_SV %.4f  theta_TW %.4f deg%s\n", c.phiSVDeg,
                  c.psiSVDeg, c.thetaSVDeg, c.thetaTWDeg, dryRun ? "  (dry run: not saved)" : "");
      if (!dryRun) {
        char method[256];
        std::snprintf(method, sizeof method,
                      "; %s estimated from %s frames %" PRId64 "..%" PRId64
                      " (%d observations of %d features, theta_SV std %.4f deg)",
                      full ? "phi_SV, psi_SV, theta_SV" : "theta_SV",
                      std::filesystem::path(recording).filename().string().c_str(), set.firstFrame,
                      set.lastFrame, fit.observations, fit.points, fit.thetaSVStdDeg);
        // A repeated estimate replaces the previous one's note.
        std::string base = s.calibrationInfo.method;
        for (const char* note : {"; theta_SV estimated", "; phi_SV, psi_SV, theta_SV estimated"})
          if (const size_t at = base.find(note); at != std::string::npos) base.resize(at);
        doc.execute(commands::setCalibration(c, {true, utcNow(), base + method}));
      }
    } else if (*cmdLatency) {
      const Recording rec = openRecordingFor(doc.site(), recording);
      checkFrame(rec, latency.fromFrame);
      const Site& s = doc.site();
      if (!s.calibrationInfo.calibrated)
        throw CliError("the site is not calibrated yet: run `vantage-site calibrate` first");
      const SensorLatencyEstimate e = estimateSensorLatency(rec, s.camera, s.calibration, latency);
      std::printf(
          "%d of %d frame pairs show a turn; image move vs the sensor's: rms %.3f px at "
          "no latency, %.3f px at the estimate (sensor gain %.4f)\n",
          e.pairsUsed, e.pairsLookedAt, e.rmsAtZeroPx, e.rmsAtBestPx, e.scale);
      if (!e.ok) throw CliError("cannot estimate the sensor latency: " + e.why);
      std::printf("sensor latency %.2f ms (1-sigma %.2f ms, was %.2f ms)%s\n", e.latencyMs,
                  e.sigmaMs, s.calibration.sensorLatencyMs, dryRun ? "  (dry run: not saved)" : "");
      if (!dryRun) {
        SensorCalibration c = s.calibration;
        c.sensorLatencyMs = e.latencyMs;
        char note[160];
        std::snprintf(note, sizeof note, "; sensor latency %.2f ms (1-sigma %.2f) from %s",
                      e.latencyMs, e.sigmaMs,
                      std::filesystem::path(recording).filename().string().c_str());
        std::string base = s.calibrationInfo.method;
        if (const size_t at = base.find("; sensor latency"); at != std::string::npos)
          base.resize(at);
        doc.execute(commands::setCalibration(c, {true, utcNow(), base + note}));
      }
    } else if (*cmdAdd) {
      const Recording rec = openRecordingFor(doc.site(), recording);
      checkFrame(rec, frame);
      double x = 0, y = 0;
      char comma = 0;
      std::istringstream in(pixelText);
      if (!(in >> x >> comma >> y) || comma != ',' || !std::isfinite(x) || !std::isfinite(y))
        throw CliError("--pixel: expected X,Y, got '" + pixelText + "'");
      const Site& s = doc.site();
      const PinholeCamera camera(s.camera);
      const Mat3 R = viewAtFrame(s, rec, frame);
      std::string why;
      auto lm = captureLandmark(FrameReader(rec).read(frame), camera, R,
                                landmarkDirection(camera, Vec2(x, y), R),
                                captureOptionsOf(s.matcher), &why);
      if (!lm) throw CliError("cannot capture a landmark at " + pixelText + ": " + why);
      lm->id = s.nextLandmarkId();
      lm->label = label;
      lm->captureTNs = rec.frameTimesNs()[static_cast<size_t>(frame)];
      doc.execute(commands::addLandmark(*lm));
      std::printf("added landmark\n");
      printLandmark(*lm);
    } else if (*cmdAuto) {
      const Recording rec = openRecordingFor(doc.site(), recording);
      checkFrame(rec, frame);
      const Site& s = doc.site();
      const PinholeCamera camera(s.camera);
      LandmarkSelectorOptions options;
      options.count = count;
      options.capture = captureOptionsOf(s.matcher);
      std::vector<LandmarkCandidate> candidates;
      FrameReader reader(rec);
      const int64_t t0 = rec.frameTimesNs()[static_cast<size_t>(frame)];
      int looked = 0;
      for (int64_t f = frame; f < rec.frameCount(); f += everyFrames) {
        if ((rec.frameTimesNs()[static_cast<size_t>(f)] - t0) * 1e-9 > seconds) break;
        // The sensor lags the image by its latency: a frame taken while turning would give
        // its landmarks the lag's error, so only frames where the head is nearly still count.
        if (turnRateDegPerSec(rec, f) > maxTurnDegPerSec) continue;
        auto found =
            findLandmarkCandidates(reader.read(f), camera, viewAtFrame(s, rec, f), f, options);
        for (auto& c : found) c.landmark.captureTNs = rec.frameTimesNs()[static_cast<size_t>(f)];
        candidates.insert(candidates.end(), std::make_move_iterator(found.begin()),
                          std::make_move_iterator(found.end()));
        ++looked;
        std::fprintf(stderr, "\rlooking for landmarks: %d frames, %zu candidates", looked,
                     candidates.size());
      }
      std::fprintf(stderr, "\n");
      std::vector<LandmarkCandidate> chosen = chooseLandmarks(candidates, options, s.landmarks);
      if (chosen.empty()) throw CliError("no usable landmark found in the frames looked at");
      // Spares, chosen around the first choice, take the place of landmarks that cannot be
      // registered again (never seen while the correction was current).
      std::vector<Landmark> taken = s.landmarks;
      for (const LandmarkCandidate& c : chosen) taken.push_back(c.landmark);
      std::vector<LandmarkCandidate> spares = chooseLandmarks(candidates, options, taken);
      const size_t primaries = chosen.size();
      chosen.insert(chosen.end(), spares.begin(), spares.end());
      int id = s.nextLandmarkId();
      for (LandmarkCandidate& c : chosen) {
        c.landmark.id = id++;
        c.landmark.label = "auto " + std::to_string(c.landmark.id);
      }
      RegistrationReport reg;
      std::vector<Landmark> registered = registerLandmarksInOrder(s, rec, chosen, frame, &reg);
      if (adjustName == "on") {
        const bool withTheta = adjustThetaName == "on";
        if (withTheta && !s.landmarks.empty())
          std::printf("theta_SV kept: the site's %zu landmarks were captured at it\n",
                      s.landmarks.size());
        if (const auto theta =
                adjustRegistered(s, rec, frame, reg, withTheta && s.landmarks.empty(), registered))
          doc.execute(commands::setThetaSV(*theta));
      }
      std::vector<bool> used(chosen.size(), false);
      std::vector<Landmark> keep;
      for (size_t i = 0; i < primaries; ++i) {
        size_t pick = i;
        if (!reg.registeredFlags[i]) {  // the registered spare nearest in azimuth
          pick = chosen.size();
          double nearestDeg = 360.0;
          const double az = directionAzimuthDeg(chosen[i].landmark.directionC0);
          for (size_t j = primaries; j < chosen.size(); ++j) {
            if (used[j] || !reg.registeredFlags[j]) continue;
            const double d =
                std::abs(angleDiffDeg(directionAzimuthDeg(chosen[j].landmark.directionC0), az));
            if (d < nearestDeg) {
              nearestDeg = d;
              pick = j;
            }
          }
          if (pick == chosen.size()) continue;
        }
        used[pick] = true;
        // A spare may be a primary's own point, first seen elsewhere with another error.
        const Vec3 d = registered[pick].directionC0;
        const bool apart = std::all_of(keep.begin(), keep.end(), [&](const Landmark& k) {
          return radToDeg(std::acos(std::clamp(k.directionC0.dot(d), -1.0, 1.0))) >=
                 options.minSeparationDeg;
        });
        if (apart) keep.push_back(registered[pick]);
      }
      std::printf(
          "registered in time order: %d of %zu (with %zu spares) again at the corrected "
          "orientation, largest shift %.3f deg, %d helper landmarks; %zu kept\n",
          reg.registered, chosen.size(), chosen.size() - primaries, reg.largestShiftDeg,
          reg.helpers, keep.size());
      if (keep.empty()) throw CliError("no landmark could be registered along the recording");
      std::sort(keep.begin(), keep.end(),
                [](const Landmark& x, const Landmark& y) { return x.id < y.id; });
      for (const Landmark& lm : keep) doc.execute(commands::addLandmark(lm));
      std::printf("added %zu landmarks (of %zu candidates in %d frames)%s\n", keep.size(),
                  candidates.size(), looked,
                  static_cast<int>(keep.size()) < count ? ": fewer than asked" : "");
      for (const Landmark& lm : doc.site().landmarks) printLandmark(lm);
    }
    if (doc.dirty()) saveSite(doc.site(), site);
    return 0;
  } catch (const std::exception& e) {  // SiteFileError, RecordingError, CliError...
    std::fprintf(stderr, "vantage-site: %s\n", terminalSafe(e.what()).c_str());
  }
  return 1;
}
