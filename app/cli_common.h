// Command-line pieces shared by the tools: usage errors, the simulator's options (so that
// vantage-sim and vantage-track --simulate read them identically, and the same flags give
// the same run) and a progress bar on stderr.
#pragma once

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/sim/simulator.h"

namespace vantage::cli {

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

// The simulator's options as flags (docs/simulator.md). --panorama is added by the caller.
class SimulatorFlags {
 public:
  static constexpr int kMinSidePx = 16;
  static constexpr int kMaxSidePx = 8192;

  // withCamera: --width/--height/--hfov-deg/--vfov-deg too (vantage-track takes the
  // camera from the site instead).
  void add(CLI::App& app, bool withCamera) {
    minutes_ = app.add_option("--minutes", minutes, "Duration in minutes");
    seconds_ = app.add_option("--seconds", seconds, "Duration in seconds (default 60)");
    minutes_->excludes(seconds_);
    app.add_option("--fps", fps, "Camera frame rate")->capture_default_str();
    if (withCamera) {
      // Sizes a camera has (a 100000 px wide frame would not fit in memory).
      width_ = app.add_option("--width", width, "Image width (px)")
                   ->check(CLI::Range(kMinSidePx, kMaxSidePx))
                   ->capture_default_str();
      height_ = app.add_option("--height", height, "Image height (px)")
                    ->check(CLI::Range(kMinSidePx, kMaxSidePx))
                    ->capture_default_str();
      const CLI::Range fov(CameraIntrinsics::kMinFovDeg, CameraIntrinsics::kMaxFovDeg);
      hfov_ = app.add_option("--hfov-deg", hfovDeg, "Horizontal field of view")
                  ->check(fov)
                  ->capture_default_str();
      vfov_ =
          app.add_option("--vfov-deg", vfovDeg, "Vertical field of view (default: square pixels)")
              ->check(fov);
    }
    app.add_option("--sensor", sensorName, "Sensor profile")
        ->check(CLI::IsMember(sensorProfileNames()))
        ->capture_default_str();
    app.add_option("--seed", seed, "Random seed (motion, mounting, errors, noise)")
        ->check(CLI::NonNegativeNumber)  // "-1" would wrap to 2^64 - 1
        ->capture_default_str();
    drift_ = app.add_option("--drift-deg-per-hour", drift, "Azimuth drift (bias), signed");
    biasWalk_ = app.add_option("--bias-walk", biasWalk, "Bias random walk, deg/h per sqrt(h)");
    arw_ = app.add_option("--arw", arw, "Angle random walk, deg per sqrt(h)");
    scale_ = app.add_option("--scale-factor", scale, "Azimuth scale error (0.001 = 0.1%)");
    tilt_ = app.add_option("--tilt-error-deg", tilt, "Bound of the pitch and roll errors");
    latency_ = app.add_option("--latency-ms", latency, "Sensor latency");
    rate_ = app.add_option("--sensor-rate-hz", rate, "Sensor output rate");
    sensorNoise_ = app.add_option("--sensor-noise-deg", sensorNoise, "Sensor white noise");
    app.add_option("--sensor-param", sensorParams,
                   "Any sensor model parameter, KEY=VALUE (docs/simulator.md), repeatable");
    app.add_option("--head-param", headParams,
                   "Any head motion parameter, KEY=VALUE (docs/simulator.md), repeatable");
    app.add_option("--initial-azimuth-deg", initialAzimuth, "Azimuth of the calibration pose")
        ->check(CLI::Range(-360.0, 360.0))
        ->capture_default_str();
    app.add_option("--hold-s", holdSec, "Calibration hold at the start")->capture_default_str();
    app.add_option("--alignment-error-deg", alignmentError, "Operator's alignment error bound")
        ->capture_default_str();
    app.add_option("--noise,--image-noise", imageNoise, "Image noise sigma (grey levels)")
        ->capture_default_str();
    app.add_option("--exposure", exposure, "Slow exposure drift bound (percent)")
        ->capture_default_str();
    app.add_flag("--occluders", occluders, "Passers-by walk through the view");
    app.add_option("--occluder-interval-s", occluderInterval, "Mean time between passers-by")
        ->capture_default_str();
  }

  // The options given (panorama left empty); throws UsageError when they are invalid.
  SimulatorOptions options(const std::string& panoramaPath) const {
    SimulatorOptions o;
    o.panoramaPath = panoramaPath;
    o.fps = fps;
    o.durationSec = minutes_->count() ? 60.0 * minutes : seconds_->count() ? seconds : 60.0;
    if ((width_ && width_->count()) || (height_ && height_->count()) || (hfov_ && hfov_->count()) ||
        (vfov_ && vfov_->count()))
      o.camera = CameraIntrinsics::fromFov(width, height, hfovDeg, vfovDeg);
    o.seed = seed;
    o.sensor = sensorProfile(sensorName);
    if (drift_->count()) o.sensor.driftDegPerHour = drift;
    if (biasWalk_->count()) o.sensor.biasRandomWalkDegPerHourPerSqrtHour = biasWalk;
    if (arw_->count()) o.sensor.angleRandomWalkDegPerSqrtHour = arw;
    if (scale_->count()) o.sensor.scaleFactor = scale;
    if (tilt_->count()) o.sensor.tiltErrorDeg = tilt;
    if (latency_->count()) o.sensor.latencyMs = latency;
    if (rate_->count()) o.sensor.rateHz = rate;
    if (sensorNoise_->count()) o.sensor.noiseDeg = sensorNoise;
    applyParams(sensorParams, "--sensor-param", o.sensor);
    o.head.initialAzimuthDeg = initialAzimuth;
    o.head.holdSec = holdSec;
    o.head.alignmentErrorDeg = alignmentError;
    applyParams(headParams, "--head-param", o.head);
    o.imageNoiseSigma = imageNoise;
    o.exposureDriftPercent = exposure;
    o.occluders = occluders;
    o.occluderIntervalSec = occluderInterval;
    return o;
  }

  std::string sensorName = "fog";
  double minutes = 0, seconds = 0, fps = 30;
  int width = 640, height = 480;
  double hfovDeg = 51, vfovDeg = 0;
  uint64_t seed = 1;
  double drift = 0, biasWalk = 0, arw = 0, scale = 0, tilt = 0, latency = 0, rate = 0;
  double sensorNoise = 0, imageNoise = 2, exposure = 0, occluderInterval = 20;
  double initialAzimuth = 0, holdSec = 3, alignmentError = 0;
  std::vector<std::string> sensorParams, headParams;
  bool occluders = false;

 private:
  CLI::Option *minutes_ = nullptr, *seconds_ = nullptr;
  CLI::Option *width_ = nullptr, *height_ = nullptr, *hfov_ = nullptr, *vfov_ = nullptr;
  CLI::Option *drift_ = nullptr, *biasWalk_ = nullptr, *arw_ = nullptr, *scale_ = nullptr;
  CLI::Option *tilt_ = nullptr, *latency_ = nullptr, *rate_ = nullptr, *sensorNoise_ = nullptr;
};

// Progress on stderr: a bar redrawn in place on a terminal, else a line every 10%.
class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  Progress(std::string tool, int64_t total, double fps)
      : tool_(std::move(tool)),
        total_(total),
        fps_(fps),
        tty_(isatty(STDERR_FILENO) != 0),
        start_(Clock::now()) {}

  void update(int64_t done) {
    const int64_t total = std::max<int64_t>(total_, 1);
    if (tty_) {
      const auto now = Clock::now();
      if (done != total_ && now - lastDraw_ < std::chrono::milliseconds(100)) return;
      lastDraw_ = now;
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(kWidth * done / total);
      const double wall = std::max(std::chrono::duration<double>(now - start_).count(), 1e-9);
      std::fprintf(stderr, "\r[%s%s] %3d%%  %.1f/%.1f s  %.0f frames/s",
                   std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(),
                   static_cast<int>(100 * done / total), static_cast<double>(done) / fps_,
                   static_cast<double>(total_) / fps_, static_cast<double>(done) / wall);
      if (done == total_) std::fputc('\n', stderr);
      std::fflush(stderr);
    } else {
      const int percent = static_cast<int>(100 * done / total);
      if (percent / 10 > lastTenth_) {
        lastTenth_ = percent / 10;
        std::fprintf(stderr, "%s: %d%%\n", tool_.c_str(), lastTenth_ * 10);
      }
    }
  }

 private:
  std::string tool_;
  int64_t total_;
  double fps_;
  bool tty_;
  Clock::time_point start_, lastDraw_{};
  int lastTenth_ = 0;
};

}  // namespace vantage::cli
