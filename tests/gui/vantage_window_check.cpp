// The Xvfb window test's helper (tests/gui/vantage_window_test.sh):
//   prepare DIR            writes DIR/project.json + site.json: the demo, sensor tilt error 0,
//                          a 60 s calibration hold
//   verify DIR THETA_SV    the saved site against the truth of the same simulator (same
//                          settings and seed: same mounting): phi_SV, psi_SV within 0.1 deg,
//                          theta_SV as nudged, theta_TW by eq. (11)
//   screenshot PNG         not blank, and overlay-coloured (magenta) pixels present
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "core/project_file.h"
#include "core/project_source.h"
#include "core/sensor_calibration.h"
#include "core/simulator.h"
#include "core/site_file.h"

using namespace vantage;
namespace fs = std::filesystem;

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "FAIL: %s\n", what.c_str());
  return 1;
}

int prepare(const std::string& dir) {
  const std::string demo = std::string(VANTAGE_SOURCE_DIR) + "/projects/demo/project.json";
  Project project = loadProject(demo);
  for (std::string& m : project.modelPaths) m = resolveProjectPath(demo, m);
  project.source.simulator.panorama = findPanorama(project.source.simulator.panorama, demo);
  project.source.simulator.tiltErrorDeg = 0.0;
  project.source.simulator.holdS = 60.0;
  fs::copy_file(std::string(VANTAGE_SOURCE_DIR) + "/projects/demo/site.json", dir + "/site.json",
                fs::copy_options::overwrite_existing);
  saveProject(project, dir + "/project.json");
  return 0;
}

int verify(const std::string& dir, double thetaSVExpectedDeg) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
  if (!site.calibrationInfo.calibrated) return fail("the saved site is not calibrated");
  SimulatorOptions o = simulatorOptionsFor(project.source.simulator, projectPath, site);
  o.durationS = 1.0;  // the mounting depends on the seed only
  const Simulator sim(o);
  const EulerZXY mount = toEuler(sim.R_VS().transpose());
  const SensorCalibration& c = site.calibration;
  const double phiErr = c.phiSVDeg - mount.rollDeg, psiErr = c.psiSVDeg - mount.pitchDeg;
  // Eq. (11): theta_TW from the true sensor output at the aligned pose and the saved theta_SV.
  const Mat3 R_ST0 = sensorReading(sim.R_VS(), sim.thetaTWDeg(), Ry(c.thetaVW0Deg));
  const double thetaTWExpected =
      SensorCalibration::fromAlignment(c.thetaVW0Deg, R_ST0, c.thetaSVDeg).thetaTWDeg;
  const double twErr = angleDiffDeg(c.thetaTWDeg, thetaTWExpected);
  std::printf(
      "saved: theta_VW0 %.3f phi_SV %.4f psi_SV %.4f theta_SV %.4f theta_TW %.4f\n"
      "truth: phi_SV %.4f psi_SV %.4f theta_SV %.4f theta_TW %.4f\n"
      "errors: phi_SV %+.4f deg, psi_SV %+.4f deg, theta_TW vs eq. (11) %+.4f deg\n",
      c.thetaVW0Deg, c.phiSVDeg, c.psiSVDeg, c.thetaSVDeg, c.thetaTWDeg, mount.rollDeg,
      mount.pitchDeg, mount.azimuthDeg, sim.thetaTWDeg(), phiErr, psiErr, twErr);
  if (std::abs(phiErr) > 0.1) return fail("phi_SV off by more than 0.1 deg");
  if (std::abs(psiErr) > 0.1) return fail("psi_SV off by more than 0.1 deg");
  if (std::abs(c.thetaSVDeg - thetaSVExpectedDeg) > 1e-6)
    return fail("theta_SV is " + std::to_string(c.thetaSVDeg) + ", expected " +
                std::to_string(thetaSVExpectedDeg));
  if (std::abs(twErr) > 0.1) return fail("theta_TW does not follow eq. (11)");
  if (std::abs(angleDiffDeg(c.thetaVW0Deg, project.source.simulator.initialAzimuthDeg)) > 1e-9)
    return fail("theta_VW0 is not the hold's azimuth");
  return 0;
}

int screenshot(const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) return fail("cannot read " + path);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  int overlay = 0;
  for (int r = 0; r < image.rows; ++r) {
    const cv::Vec3b* row = image.ptr<cv::Vec3b>(r);
    for (int c = 0; c < image.cols; ++c) {
      const cv::Vec3b& p = row[c];  // BGR
      if (p[2] > 150 && p[0] > 120 && p[1] < 110 && p[2] - p[1] > 80) ++overlay;
    }
  }
  std::printf("screenshot %dx%d: grey stddev %.1f, overlay-coloured pixels %d\n", image.cols,
              image.rows, stddev[1], overlay);
  if (stddev[1] < 10) return fail("the screenshot is blank");
  if (overlay < 200) return fail("no overlay in the screenshot");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "prepare" && argc == 3) return prepare(argv[2]);
    if (cmd == "verify" && argc == 4) return verify(argv[2], std::stod(argv[3]));
    if (cmd == "screenshot" && argc == 3) return screenshot(argv[2]);
    std::fprintf(stderr, "usage: %s prepare DIR | verify DIR THETA_SV | screenshot PNG\n", argv[0]);
    return 2;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
