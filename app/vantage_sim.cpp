// vantage-sim: simulates a head camera at the viewing spot (rendered from a panorama) with a
// drifting orientation sensor, and writes a recording with the exact truth
// (docs/simulator.md, docs/recording-format.md). --bench measures the speed instead.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "core/recording.h"
#include "core/simulator.h"

using namespace vantage;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Bad command-line input: reported as one line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Applies KEY=VALUE overrides (VALUE is JSON, or else taken as a string) to options that
// read themselves from JSON.
template <typename Options>
void applyParams(const std::vector<std::string>& params, const char* flag, Options& options) {
  for (const std::string& p : params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError(std::string(flag) + " " + p + ": expected KEY=VALUE");
    const std::string key = p.substr(0, eq), text = p.substr(eq + 1);
    nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
    if (value.is_discarded()) value = text;
    try {
      nlohmann::json{{key, value}}.get_to(options);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string(flag) + " " + p + ": " + e.what());
    }
  }
}

// Progress on stderr: a bar redrawn in place on a terminal, else a line every 10%.
class Progress {
 public:
  Progress(int64_t total, double fps)
      : total_(total), fps_(fps), tty_(isatty(STDERR_FILENO) != 0), start_(Clock::now()) {}

  void update(int64_t done) {
    if (tty_) {
      const auto now = Clock::now();
      if (done != total_ && now - lastDraw_ < std::chrono::milliseconds(100)) return;
      lastDraw_ = now;
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(kWidth * done / std::max<int64_t>(total_, 1));
      const double wall = std::max(secondsSince(start_), 1e-9);
      std::fprintf(stderr, "\r[%s%s] %3d%%  %.1f/%.1f s  %.0f frames/s",
                   std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(),
                   static_cast<int>(100 * done / std::max<int64_t>(total_, 1)),
                   static_cast<double>(done) / fps_, static_cast<double>(total_) / fps_,
                   static_cast<double>(done) / wall);
      if (done == total_) std::fputc('\n', stderr);
      std::fflush(stderr);
    } else {
      const int percent = static_cast<int>(100 * done / std::max<int64_t>(total_, 1));
      if (percent / 10 > lastTenth_) {
        lastTenth_ = percent / 10;
        std::fprintf(stderr, "vantage-sim: %d%%\n", lastTenth_ * 10);
      }
    }
  }

 private:
  int64_t total_;
  double fps_;
  bool tty_;
  Clock::time_point start_, lastDraw_{};
  int lastTenth_ = 0;
};

int run(int argc, char** argv) {
  CLI::App app{
      "vantage-sim: simulates a head camera at a viewing spot, rendered from an equirectangular "
      "panorama, with a drifting orientation sensor, and writes a recording with the exact "
      "truth."};
  std::string panoramaPath, outDir, sensorName = "fog", frames = "png";
  double minutes = 0, seconds = 0, fps = 30;
  int width = 640, height = 480;
  double hfovDeg = 51, vfovDeg = 0;
  uint64_t seed = 1;
  double drift = 0, biasWalk = 0, arw = 0, scale = 0, tilt = 0, latency = 0, rate = 0;
  double sensorNoise = 0, imageNoise = 2, exposure = 0, occluderInterval = 20;
  double initialAzimuth = 0, holdS = 3, alignmentError = 0;
  std::vector<std::string> sensorParams, headParams;
  bool occluders = false, bench = false, quiet = false;

  app.add_option("--panorama", panoramaPath, "Equirectangular 2:1 panorama (JPEG, PNG, EXR)")
      ->required();
  app.add_option("--out", outDir, "Output folder (must not exist or be empty)");
  auto* minutesOpt = app.add_option("--minutes", minutes, "Duration in minutes");
  auto* secondsOpt = app.add_option("--seconds", seconds, "Duration in seconds (default 60)");
  minutesOpt->excludes(secondsOpt);
  app.add_option("--fps", fps, "Camera frame rate")->capture_default_str();
  auto* widthOpt = app.add_option("--width", width, "Image width (px)")->capture_default_str();
  auto* heightOpt = app.add_option("--height", height, "Image height (px)")->capture_default_str();
  auto* hfovOpt =
      app.add_option("--hfov-deg", hfovDeg, "Horizontal field of view")->capture_default_str();
  auto* vfovOpt =
      app.add_option("--vfov-deg", vfovDeg, "Vertical field of view (default: square pixels)");
  app.add_option("--sensor", sensorName, "Sensor profile")
      ->check(CLI::IsMember(sensorProfileNames()))
      ->capture_default_str();
  app.add_option("--seed", seed, "Random seed (motion, mounting, errors, noise)")
      ->capture_default_str();
  auto* driftOpt = app.add_option("--drift-deg-per-hour", drift, "Azimuth drift (bias), signed");
  auto* biasOpt = app.add_option("--bias-walk", biasWalk, "Bias random walk, deg/h per sqrt(h)");
  auto* arwOpt = app.add_option("--arw", arw, "Angle random walk, deg per sqrt(h)");
  auto* scaleOpt = app.add_option("--scale-factor", scale, "Azimuth scale error (0.001 = 0.1%)");
  auto* tiltOpt = app.add_option("--tilt-error-deg", tilt, "Bound of the pitch and roll errors");
  auto* latencyOpt = app.add_option("--latency-ms", latency, "Sensor latency");
  auto* rateOpt = app.add_option("--sensor-rate-hz", rate, "Sensor output rate");
  auto* sensorNoiseOpt = app.add_option("--sensor-noise-deg", sensorNoise, "Sensor white noise");
  app.add_option("--sensor-param", sensorParams,
                 "Any sensor model parameter, KEY=VALUE (docs/simulator.md), repeatable");
  app.add_option("--head-param", headParams,
                 "Any head motion parameter, KEY=VALUE (docs/simulator.md), repeatable");
  app.add_option("--initial-azimuth-deg", initialAzimuth, "Azimuth of the calibration pose")
      ->capture_default_str();
  app.add_option("--hold-s", holdS, "Calibration hold at the start")->capture_default_str();
  app.add_option("--alignment-error-deg", alignmentError, "Operator's alignment error bound")
      ->capture_default_str();
  app.add_option("--noise,--image-noise", imageNoise, "Image noise sigma (grey levels)")
      ->capture_default_str();
  app.add_option("--exposure", exposure, "Slow exposure drift bound (percent)")
      ->capture_default_str();
  app.add_flag("--occluders", occluders, "Passers-by walk through the view");
  app.add_option("--occluder-interval-s", occluderInterval, "Mean time between passers-by")
      ->capture_default_str();
  app.add_option("--frames", frames, "Frame storage")
      ->check(CLI::IsMember({"png", "avi"}))
      ->capture_default_str();
  app.add_flag("--bench", bench,
               "Print the speed achieved; writes only when --out is given as well");
  app.add_flag("--quiet", quiet, "No progress on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  if (outDir.empty() && !bench) throw UsageError("--out is required (unless --bench)");

  SimulatorOptions o;
  o.panoramaPath = panoramaPath;
  o.fps = fps;
  o.durationS = minutesOpt->count() ? 60.0 * minutes : secondsOpt->count() ? seconds : 60.0;
  if (widthOpt->count() || heightOpt->count() || hfovOpt->count() || vfovOpt->count())
    o.camera = CameraIntrinsics::fromFov(width, height, hfovDeg, vfovDeg);
  o.seed = seed;
  o.sensor = sensorProfile(sensorName);
  if (driftOpt->count()) o.sensor.driftDegPerHour = drift;
  if (biasOpt->count()) o.sensor.biasRandomWalkDegPerHourPerSqrtHour = biasWalk;
  if (arwOpt->count()) o.sensor.angleRandomWalkDegPerSqrtHour = arw;
  if (scaleOpt->count()) o.sensor.scaleFactor = scale;
  if (tiltOpt->count()) o.sensor.tiltErrorDeg = tilt;
  if (latencyOpt->count()) o.sensor.latencyMs = latency;
  if (rateOpt->count()) o.sensor.rateHz = rate;
  if (sensorNoiseOpt->count()) o.sensor.noiseDeg = sensorNoise;
  applyParams(sensorParams, "--sensor-param", o.sensor);
  o.head.initialAzimuthDeg = initialAzimuth;
  o.head.holdS = holdS;
  o.head.alignmentErrorDeg = alignmentError;
  applyParams(headParams, "--head-param", o.head);
  o.imageNoiseSigma = imageNoise;
  o.exposureDriftPercent = exposure;
  o.occluders = occluders;
  o.occluderIntervalS = occluderInterval;
  if (const std::string err = o.check(); !err.empty()) throw UsageError("invalid options: " + err);

  const bool write = !outDir.empty();
  if (write) {
    std::error_code ec;
    if (std::filesystem::exists(outDir, ec) &&
        (!std::filesystem::is_directory(outDir, ec) || !std::filesystem::is_empty(outDir, ec)))
      throw UsageError("output folder " + outDir + " exists and is not an empty folder");
  }

  Simulator sim(o);  // loads the panorama: PanoramaError names the file
  const FrameStorage storage =
      frames == "avi" ? FrameStorage::kMjpgAvi : FrameStorage::kPngSequence;
  std::unique_ptr<RecordingWriter> writer;
  if (write) writer = std::make_unique<RecordingWriter>(outDir, sim.recordingMeta(storage));

  Progress progress(sim.frameCount(), sim.fps());
  std::vector<double> renderMs, stepMs, writeMs;
  renderMs.reserve(static_cast<size_t>(sim.frameCount()));
  stepMs.reserve(renderMs.capacity());
  writeMs.reserve(renderMs.capacity());
  SourceStep step;
  int64_t done = 0, samples = 0;
  const auto start = Clock::now();
  while (sim.next(step)) {
    renderMs.push_back(sim.lastRenderMs());
    stepMs.push_back(sim.lastStepMs());
    samples += static_cast<int64_t>(step.sensor.size());
    if (writer) {
      const auto writeStart = Clock::now();
      writer->add(step);
      writeMs.push_back(1000.0 * secondsSince(writeStart));
    }
    ++done;
    if (!quiet) progress.update(done);
  }
  if (writer) writer->finish();
  const double wallS = secondsSince(start);

  if (bench) {
    std::printf(
        "vantage-sim bench: %lld frames %dx%d at %g fps (%.1f s simulated, %lld sensor samples) "
        "in %.2f s: %.1f frames/s, %.1fx real time\n",
        static_cast<long long>(done), o.camera.width, o.camera.height, o.fps,
        static_cast<double>(done) / o.fps, static_cast<long long>(samples), wallS,
        static_cast<double>(done) / wallS, static_cast<double>(done) / o.fps / wallS);
    std::printf("median per frame: render %.3f ms, whole step %.3f ms", median(renderMs),
                median(stepMs));
    if (writer) std::printf(", writing (%s) %.3f ms", frames.c_str(), median(writeMs));
    std::printf("\n");
  }
  if (writer) {
    const EulerZXY sv = toEuler(sim.R_VS().transpose());
    std::printf(
        "wrote %s: %lld frames, %lld sensor samples; true mounting phi_SV %.3f psi_SV %.3f "
        "theta_SV %.3f theta_TW %.3f deg\n",
        outDir.c_str(), static_cast<long long>(done), static_cast<long long>(samples), sv.rollDeg,
        sv.pitchDeg, sv.azimuthDeg, sim.thetaTWDeg());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const PanoramaError& e) {
    std::fprintf(stderr, "vantage-sim: error: panorama: %s\n", e.what());
    return 1;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vantage-sim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-sim: error: %s\n", e.what());
    return 1;
  }
}
