// vantage-demo: the whole method on the simulator, in the terminal. A simulated operator
// stands on the Portland rooftop (city.exr), holds the calibration pose, then looks around;
// the sensor is calibrated from the hold (paper 5.2), landmarks are chosen automatically
// from the first seconds, and the DriftCompensator corrects the drift from then on. Every
// few seconds it prints the registration error with and without correction.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "core/runtime/drift_compensator.h"
#include "core/runtime/registration_error.h"
#include "core/sensor/sensor_track.h"
#include "core/sim/simulator.h"
#include "core/util/message_text.h"
#include "core/vision/landmark_selector.h"

using namespace vantage;

int main(int argc, char** argv) {
  CLI::App app{"vantage-demo: drift compensation on the simulated demo viewing spot"};
  std::string panorama = std::string(VANTAGE_DATA_DIR) + "/city.exr";
  double minutes = 2.0;
  std::string sensorName = "mems", modeName = "full";
  uint64_t seed = 3;
  app.add_option("--panorama", panorama, "equirectangular panorama")->capture_default_str();
  app.add_option("--minutes", minutes, "simulated minutes")->check(CLI::Range(0.2, 600.0));
  app.add_option("--sensor", sensorName, "sensor profile")
      ->check(CLI::IsMember({"fog", "mems"}))
      ->capture_default_str();
  app.add_option("--mode", modeName, "correction mode")
      ->check(CLI::IsMember({"paper", "full"}))
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    SimulatorOptions so;
    so.panoramaPath = panorama;
    so.durationSec = minutes * 60.0;
    so.sensor = sensorProfile(sensorName);
    so.seed = seed;
    so.head.initialAzimuthDeg = 0.0;
    Simulator sim(so);
    const PinholeCamera camera(sim.camera());
    std::printf("Vantage demo: %s, %s sensor, %.1f simulated minutes, %s mode\n",
                sim.panorama().name().c_str(), sensorName.c_str(), minutes, modeName.c_str());

    // 1. Calibration from the hold at R_VW^0 = Ry(0): average the sensor over 1 s.
    std::vector<SensorSample> samples;
    std::vector<std::pair<int64_t, cv::Mat>> early;  // frames for landmark selection
    SourceStep step;
    const int64_t holdEndNs = 2'000'000'000, selectEndNs = 20'000'000'000;
    while (sim.next(step)) {
      samples.insert(samples.end(), step.sensor.begin(), step.sensor.end());
      if (step.frameTNs > holdEndNs && step.frameIndex % 10 == 0)
        early.emplace_back(step.frameTNs, step.image.clone());
      if (step.frameTNs >= selectEndNs) break;
    }
    const SensorAverage hold = averageSensor(samples, 500'000'000, 1'500'000'000);
    // theta_SV is what the operator tunes by eye in the tool; the demo takes the true one.
    const SensorCalibration calibration =
        SensorCalibration::fromAlignment(0.0, hold.R_ST, sim.thetaSVDeg());
    std::printf("calibrated from %d samples: phi_SV %.3f psi_SV %.3f theta_SV %.3f theta_TW %.3f\n",
                hold.count, calibration.phiSVDeg, calibration.psiSVDeg, calibration.thetaSVDeg,
                calibration.thetaTWDeg);

    // 2. Landmarks from the frames right after calibration.
    LandmarkSelectorOptions lso;
    std::vector<LandmarkCandidate> candidates;
    for (const auto& [tNs, image] : early) {
      const Mat3 R = calibration.viewFromSensor(toMatrix(*sensorAt(samples, tNs)));
      auto found = findLandmarkCandidates(image, camera, R, 0, lso);
      candidates.insert(candidates.end(), found.begin(), found.end());
    }
    std::vector<Landmark> landmarks;
    for (LandmarkCandidate& c : chooseLandmarks(candidates, lso)) {
      c.landmark.id = static_cast<int>(landmarks.size());
      landmarks.push_back(c.landmark);
    }
    std::printf("%zu landmarks chosen from %zu candidates in %zu frames\n\n", landmarks.size(),
                candidates.size(), early.size());

    // 3. The runtime over the rest of the run.
    CompensatorOptions to;
    to.mode = modeName == "full" ? CorrectionMode::kFull : CorrectionMode::kPaper;
    DriftCompensator compensator(sim.camera(), calibration, landmarks, to, false);
    for (const SensorSample& s : samples) compensator.addSensorSample(s);
    std::printf("%8s %14s %14s %9s\n", "time s", "sensor only px", "corrected px", "updates");
    double nextReportSec = 0.0;
    while (sim.next(step)) {
      for (const SensorSample& s : step.sensor) compensator.addSensorSample(s);
      compensator.addFrame(step.frameTNs, step.image);
      const double tS = step.frameTNs * 1e-9;
      if (tS < nextReportSec) continue;
      nextReportSec = tS + minutes * 6.0;  // ten lines per run
      compensator.flush();
      const Mat3 truth = toMatrix(step.truth->R_VW);
      const RegistrationError raw =
          registrationError(camera, *compensator.sensorOrientation(step.frameTNs), truth);
      const RegistrationError fixed =
          registrationError(camera, *compensator.correctedOrientation(step.frameTNs), truth);
      std::printf("%8.1f %14.2f %14.2f %9lld\n", tS, raw.meanPx, fixed.meanPx,
                  static_cast<long long>(compensator.stats().updates));
    }
    compensator.flush();
    std::printf("\n%lld frames, %lld updates\n",
                static_cast<long long>(compensator.stats().framesProcessed),
                static_cast<long long>(compensator.stats().updates));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-demo: %s\n", terminalSafe(e.what()).c_str());
    return 1;
  }
}
