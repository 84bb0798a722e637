// vantage-site run as an operator runs it, on a recording made by vantage-sim.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/recording.h"
#include "core/runtime/drift_corrector.h"
#include "core/sensor/sensor_track.h"
#include "core/site/site_file.h"
#include "core/util/file_lock.h"
#include "tests/core/test_seeds.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exitCode;
  std::string output;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(VANTAGE_SITE_EXE) + " " + args + " 2>&1";
  CliRun r{0, ""};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// One short simulated session shared by the tests: 3 s calibration hold, then looking around.
class VantageSiteTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("vantage_site_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string cmd =
        std::string(VANTAGE_SIM_EXE) + " --panorama " + VANTAGE_DATA_DIR + "/city.exr --out " +
        (dir_ / "rec").string() +
        " --seconds 24 --seed 5 --initial-azimuth-deg 30 --tilt-error-deg 0 > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string rec() { return (dir_ / "rec").string(); }
  static fs::path dir_;
};

fs::path VantageSiteTest::dir_;

TEST_F(VantageSiteTest, CalibrateAndAutoLandmarksGiveASiteTheRuntimeTracks) {
  const std::string site = (dir_ / "rooftop.site.json").string();
  CliRun r = run("new --out " + site + " --camera-from " + rec() + " --name Rooftop");
  ASSERT_EQ(r.exitCode, 0) << r.output;

  const Recording recording = Recording::open(rec());
  ASSERT_TRUE(recording.meta().simulation);
  // The operator tunes theta_SV by eye; here it is taken from the simulated mounting.
  const double thetaSV = toEuler(recording.meta().simulation->R_VS.transpose()).azimuthDeg;
  r = run("calibrate " + site + " --recording " + rec() +
          " --at-frame 45 --initial-azimuth-deg 30 --theta-sv-deg " + std::to_string(thetaSV));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // The sensor's latency (the simulator's fibre-optic gyro lags 2 ms), from the turns.
  r = run("estimate-latency " + site + " --recording " + rec() + " --from-frame 45 --dry-run");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("(dry run: not saved)"), std::string::npos) << r.output;
  EXPECT_EQ(loadSite(site).calibration.sensorLatencyMs, 0.0);
  r = run("estimate-latency " + site + " --recording " + rec() + " --from-frame 45");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const double latencyMs = loadSite(site).calibration.sensorLatencyMs;
  EXPECT_NEAR(latencyMs,
              recording.meta().simulation->sensorModel.get().at("latencyMs").get<double>(), 1.5)
      << r.output;
  EXPECT_NE(loadSite(site).calibrationInfo.method.find("; sensor latency"), std::string::npos);
  // Calibrating again keeps it: it is the sensor's and the camera's, not the alignment's.
  r = run("calibrate " + site + " --recording " + rec() +
          " --at-frame 45 --initial-azimuth-deg 30 --theta-sv-deg " + std::to_string(thetaSV));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(loadSite(site).calibration.sensorLatencyMs, latencyMs);

  r = run("auto-landmarks " + site + " --recording " + rec() + " --count 10 --from-frame 90");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run("validate " + site);
  EXPECT_EQ(r.exitCode, 0) << r.output;
  // Tracked over the recording, the head looking round a still scene: no landmark's match
  // score drifts (core/replay/landmark_score_drift_test has the scene with a thing moving).
  r = run("validate " + site + " --recording " + rec());
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.find("match score"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(": valid"), std::string::npos) << r.output;
  // The same site with only two neighbouring landmarks left enabled: valid, with the
  // warning that they cover one part of the horizon (the head turns through 360 deg).
  {
    Site bunched = loadSite(site);
    for (size_t i = 2; i < bunched.landmarks.size(); ++i) bunched.landmarks[i].enabled = false;
    bunched.landmarks[0].quality.weakUniqueness = true;
    saveSite(bunched, (dir_ / "bunched.site.json").string());
    const CliRun b = run("validate " + (dir_ / "bunched.site.json").string());
    EXPECT_EQ(b.exitCode, 0) << b.output;
    EXPECT_NE(b.output.find("warning: /landmarks: all 2 enabled landmarks lie within"),
              std::string::npos)
        << b.output;
    EXPECT_NE(b.output.find("warning: /landmarks/0: landmark "), std::string::npos) << b.output;
    EXPECT_NE(b.output.find("weak uniqueness"), std::string::npos) << b.output;
    EXPECT_NE(b.output.find(": valid"), std::string::npos) << b.output;
  }
  r = run("info " + site);
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("Rooftop"), std::string::npos);

  const Site s = loadSite(site);
  EXPECT_TRUE(s.calibrationInfo.calibrated);
  ASSERT_GE(s.landmarks.size(), 6u) << r.output;
  // The calibration made from the hold matches the simulator's true mounting (this run's
  // sensor has no pitch/roll error, which a calibration would otherwise absorb).
  const Mat3 trueR_VS = recording.meta().simulation->R_VS;
  EXPECT_LT(rotationAngleDeg(s.calibration.R_VS(), trueR_VS), 0.05);

  // The runtime matches those landmarks on the rest of the recording.
  DriftCorrector corrector(s.camera, s.landmarks, s.matcher.compensator);
  FrameReader reader(recording);
  int visible = 0, reliable = 0, updates = 0;
  double worstDeg = 0;
  for (int64_t f = 120; f < recording.frameCount(); f += 3) {
    const int64_t t = recording.frameTimesNs()[static_cast<size_t>(f)];
    const Mat3 sensor = s.calibration.viewFromSensor(
        toMatrix(*sensorAt(recording.sensor(), t + s.calibration.sensorLatencyNs())));
    const FrameResult fr = corrector.processFrame(t, reader.read(f), sensor);
    visible += fr.visible;
    reliable += fr.reliable;
    updates += fr.updated;
    const auto truth = interpolateTruth(recording.truth(), t);
    ASSERT_TRUE(truth);
    worstDeg = std::max(
        worstDeg, rotationAngleDeg(corrector.correction().apply(sensor), toMatrix(truth->R_VW)));
  }
  EXPECT_GT(visible, 0);
  EXPECT_GT(reliable, 0.7 * visible) << reliable << " of " << visible;
  EXPECT_GT(updates, 0);
  // What correction cannot remove: the sensor's 2 ms latency during fast turns (about
  // 0.1 deg at 50 deg/s) and the drift between updates.
  EXPECT_LT(worstDeg, 0.25);
}

// `new` records the recording or the panorama the site is authored on (relative to the
// site's folder), for the tool to open the bare site on it.
TEST_F(VantageSiteTest, NewRecordsTheSourceTheSiteIsAuthoredOn) {
  const std::string fromRecording = (dir_ / "from-rec.site.json").string();
  CliRun r = run("new --out " + fromRecording + " --camera-from " + rec());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Site a = loadSite(fromRecording);
  ASSERT_TRUE(a.authoredWith);
  EXPECT_EQ(a.authoredWith->kind, AuthoredWith::Kind::kRecording);
  EXPECT_EQ(a.authoredWith->path, "rec");

  const std::string panorama = std::string(VANTAGE_DATA_DIR) + "/city.exr";
  const std::string fromPanorama = (dir_ / "from-pano.site.json").string();
  r = run("new --out " + fromPanorama + " --panorama " + panorama);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Site b = loadSite(fromPanorama);
  ASSERT_TRUE(b.authoredWith);
  EXPECT_EQ(b.authoredWith->kind, AuthoredWith::Kind::kPanorama);
  EXPECT_EQ(b.authoredWith->path, fs::path(panorama).lexically_normal().string());  // outside

  r = run("new --out " + (dir_ / "two.site.json").string() + " --panorama " + panorama +
          " --camera-from " + rec());
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("two sources"), std::string::npos) << r.output;
  r = run("new --out " + (dir_ / "bad.site.json").string() + " --panorama " + fromPanorama);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_FALSE(fs::exists(dir_ / "bad.site.json"));
}

TEST_F(VantageSiteTest, BadInputGivesClearErrors) {
  const std::string site = (dir_ / "errors.site.json").string();
  ASSERT_EQ(run("new --out " + site).exitCode, 0);
  CliRun r = run("new --out " + site);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("exists"), std::string::npos) << r.output;

  r = run("add-landmark " + site + " --recording " + rec() + " --frame 10 --pixel 100,100");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("not calibrated"), std::string::npos) << r.output;

  r = run("calibrate " + site + " --recording " + rec() +
          " --at-frame 99999 --initial-azimuth-deg 30");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("outside the recording"), std::string::npos) << r.output;

  ASSERT_EQ(
      run("calibrate " + site + " --recording " + rec() + " --at-frame 45 --initial-azimuth-deg 30")
          .exitCode,
      0);
  r = run("add-landmark " + site + " --recording " + rec() + " --frame 45 --pixel '12;40'");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("--pixel"), std::string::npos) << r.output;
  r = run("add-landmark " + site + " --recording " + rec() + " --frame 45 --pixel 5,5");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("does not fit"), std::string::npos) << r.output;

  // Angles beyond a turn either way are typos, refused naming the flag.
  r = run("set-theta-sv " + site + " --deg 1e308");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("--deg"), std::string::npos) << r.output;
  r = run("calibrate " + site + " --recording " + rec() +
          " --at-frame 45 --initial-azimuth-deg 1e308");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("--initial-azimuth-deg"), std::string::npos) << r.output;

  // A different camera: 320x240.
  const std::string other = (dir_ / "other.site.json").string();
  ASSERT_EQ(run("new --out " + other + " --width 320 --height 240").exitCode, 0);
  r = run("calibrate " + other + " --recording " + rec() +
          " --at-frame 45 --initial-azimuth-deg 30");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("camera"), std::string::npos) << r.output;

  // A damaged site file: validate names the place.
  std::string text;
  {
    std::ifstream in(site);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const size_t pos = text.find("\"fx\"");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 4, "\"fq\"");
  {
    std::ofstream out(site);
    out << text;
  }
  r = run("validate " + site);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("/camera"), std::string::npos) << r.output;
  r = run("info " + site);
  EXPECT_NE(r.exitCode, 0);
}

// A recording whose sensor stops after 0.3 s while the frames go on for 2 s: calibrating
// at a frame the sensor does not cover is refused, and the site is left as it was.
// A site from someone else may carry terminal escape sequences in its names: info prints
// them escaped, so they cannot recolour or rewrite the operator's terminal.
TEST(VantageSiteInfoTest, PrintsNamesFromTheFileEscaped) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_site_info_" + std::to_string(getpid()));
  fs::create_directories(dir);
  Site site;
  site.name = "roof \x1b[31mRED\x1b]0;title\x07";
  site.notes = "line\rover";
  Landmark lm;
  lm.id = 0;
  lm.label = "corner\x1b[2J";
  lm.directionC0 = Vec3(0, 0, -1);
  lm.tmpl =
      cv::Mat(site.matcher.templateSizePx, site.matcher.templateSizePx, CV_8UC1, cv::Scalar(100));
  site.landmarks.push_back(lm);
  saveSite(site, (dir / "site.json").string());
  const CliRun r = run("info " + (dir / "site.json").string());
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("roof \\x1b[31mRED\\x1b]0;title\\x07"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("corner\\x1b[2J"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(VantageSiteCalibrateTest, RefusesAFrameWithNoSensorSampleInTheWindow) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_site_no_sensor_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string rec = (dir / "rec").string();
  const std::string site = (dir / "site.json").string();
  {
    RecordingMeta meta;
    meta.camera = CameraIntrinsics::fromFov(64, 48, 60.0);
    meta.source = "test";
    Site siteDoc;
    siteDoc.name = "no sensor";
    siteDoc.camera = meta.camera;
    RecordingWriter w(rec, meta);
    for (int i = 0; i < 60; ++i)
      w.addFrame(1'000'000'000 + int64_t(i) * 33'333'333, cv::Mat(48, 64, CV_8UC1, cv::Scalar(i)));
    for (int i = 0; i < 75; ++i) {
      SensorSample s;
      s.tNs = 1'000'000'000 + int64_t(i) * 4'000'000;  // up to t = 1.296 s
      w.addSensor(s);
    }
    w.finish();
    saveSite(siteDoc, site);
  }
  const auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string before = read(site);

  // Frame 45 is at t = 2.5 s, 1.2 s after the last sample.
  CliRun r =
      run("calibrate " + site + " --recording " + rec + " --at-frame 45 --initial-azimuth-deg 30");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find(rec + "/sensor.csv: frame 45 (t_ns 2499999985) has no sensor sample "
                                "within its averaging window (--average-ms 100); the nearest is "
                                "at t_ns 1296000000, 1.204 s away"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("widen --average-ms"), std::string::npos) << r.output;
  EXPECT_EQ(read(site), before);
  EXPECT_FALSE(loadSite(site).calibrationInfo.calibrated);

  // A frame the sensor covers calibrates.
  r = run("calibrate " + site + " --recording " + rec + " --at-frame 3 --initial-azimuth-deg 30");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("R_ST^0 from 25 samples"), std::string::npos) << r.output;
  EXPECT_TRUE(loadSite(site).calibrationInfo.calibrated);
  fs::remove_all(dir);
}

// Two writers of one site: while another process holds the site's lock (here the test),
// a writing subcommand waits briefly, then refuses and leaves the site as it was.
TEST(VantageSiteLockTest, ASecondWriterRefusesWhileTheSiteIsBeingWritten) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_site_lock_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string site = (dir / "site.json").string();
  Site s;
  s.name = "locked";
  s.calibrationInfo.calibrated = true;
  saveSite(s, site);
  const auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string before = read(site);
  {
    const FileLock writer(site, std::chrono::milliseconds(0));
    const auto start = std::chrono::steady_clock::now();
    const CliRun r = run("--lock-wait-s 0.2 set-theta-sv " + site + " --deg 2.5");
    EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(200));
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_EQ(r.output, "vantage-site: " + site + " is being written by another process (pid " +
                            std::to_string(::getpid()) + ", holding " + site +
                            ".lock); try again when it has finished\n");
    EXPECT_EQ(read(site), before);
  }
  const CliRun r = run("set-theta-sv " + site + " --deg 2.5");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_DOUBLE_EQ(loadSite(site).calibration.thetaSVDeg, 2.5);
  fs::remove_all(dir);
}

// theta_SV is left at 0 by the calibration and estimated from the recording alone; the
// simulator drew the true mounting (each angle within +-3 deg) from the seed.
TEST(VantageSiteEstimateThetaSVTest, RecoversTheSimulatedMountingFromTheRecording) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_site_theta_sv_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const uint64_t seed : test::testSeeds({5, 1})) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::string rec = (dir / ("rec" + std::to_string(seed))).string();
    const std::string sim = std::string(VANTAGE_SIM_EXE) + " --panorama " + VANTAGE_DATA_DIR +
                            "/city.exr --out " + rec + " --seconds 36 --seed " +
                            std::to_string(seed) + " --sensor fog --initial-azimuth-deg 30" +
                            " --tilt-error-deg 0 --quiet > /dev/null 2>&1";
    ASSERT_EQ(std::system(sim.c_str()), 0);
    const std::string site = (dir / ("s" + std::to_string(seed) + ".site.json")).string();
    ASSERT_EQ(run("new --out " + site + " --camera-from " + rec).exitCode, 0);
    CliRun r = run("calibrate " + site + " --recording " + rec +
                   " --at-frame 45 --initial-azimuth-deg 30");
    ASSERT_EQ(r.exitCode, 0) << r.output;

    const Recording recording = Recording::open(rec);
    ASSERT_TRUE(recording.meta().simulation);
    const Mat3 trueR_VS = recording.meta().simulation->R_VS;
    const double trueThetaSV = toEuler(trueR_VS.transpose()).azimuthDeg;
    ASSERT_GT(std::abs(loadSite(site).calibration.thetaSVDeg - trueThetaSV), 0.3);

    // The hold at the start is level: theta_SV cannot be seen there.
    r = run("estimate-theta-sv " + site + " --recording " + rec + " --seconds 2.5");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("not observable"), std::string::npos) << r.output;

    r = run("estimate-theta-sv " + site + " --recording " + rec + " --seconds 30 --dry-run");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("dry run"), std::string::npos) << r.output;
    EXPECT_EQ(loadSite(site).calibration.thetaSVDeg, 0.0);

    r = run("estimate-theta-sv " + site + " --recording " + rec + " --seconds 30");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const Site s = loadSite(site);
    EXPECT_NEAR(s.calibration.thetaSVDeg, trueThetaSV, 0.1) << r.output;
    EXPECT_LT(rotationAngleDeg(s.calibration.R_VS(), trueR_VS), 0.15) << r.output;
    EXPECT_NE(s.calibrationInfo.method.find("theta_SV estimated"), std::string::npos);
    // theta_TW moved by eq. (11): the sensor's reference azimuth matches the simulator's.
    EXPECT_NEAR(angleDiffDeg(s.calibration.thetaTWDeg, recording.meta().simulation->thetaTWDeg),
                0.0, 0.1);

    // Once the site has landmarks, a new theta_SV would invalidate them: refused.
    ASSERT_EQ(run("add-landmark " + site + " --recording " + rec + " --frame 45 --pixel 320,240")
                  .exitCode,
              0);
    r = run("estimate-theta-sv " + site + " --recording " + rec + " --seconds 10");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("landmarks"), std::string::npos) << r.output;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
