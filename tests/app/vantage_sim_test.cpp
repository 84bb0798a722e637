// vantage-sim end to end: its errors (exit code and one line naming the problem) and a short
// recording that reads back with the truth of the simulator it came from.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "core/io/recording.h"
#include "core/sim/simulator.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kCity = VANTAGE_DATA_DIR "/city.exr";

struct Result {
  int exitCode = -1;
  std::string output;  // stdout and stderr
  int lines() const { return static_cast<int>(std::count(output.begin(), output.end(), '\n')); }
};

Result runSim(const std::string& args) {
  const std::string command = std::string(VANTAGE_SIM_EXE) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class VantageSim : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vantage_sim_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(VantageSim, MissingPanoramaIsOneLineNamingTheFile) {
  const Result r = runSim("--panorama " + path("nothing.jpg") + " --out " + path("out"));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_EQ(r.lines(), 1) << r.output;
  EXPECT_NE(r.output.find("nothing.jpg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no such file"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("out")));
}

TEST_F(VantageSim, UnreadablePanoramaIsOneLine) {
  std::ofstream(path("broken.jpg")) << "not an image";
  const Result r = runSim("--panorama " + path("broken.jpg") + " --out " + path("out"));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_EQ(r.lines(), 1) << r.output;
  EXPECT_NE(r.output.find("broken.jpg"), std::string::npos) << r.output;
}

TEST_F(VantageSim, PanoramaThatIsNotTwoToOneIsRefused) {
  cv::imwrite(path("square.png"), cv::Mat(200, 300, CV_8UC1, cv::Scalar(128)));
  const Result r = runSim("--panorama " + path("square.png") + " --out " + path("out"));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_EQ(r.lines(), 1) << r.output;
  EXPECT_NE(r.output.find("2:1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("square.png"), std::string::npos) << r.output;
}

TEST_F(VantageSim, NonEmptyOutputFolderIsRefused) {
  fs::create_directories(path("out"));
  std::ofstream(path("out/keep.txt")) << "precious";
  const Result r = runSim("--panorama " + kCity + " --out " + path("out") + " --seconds 1");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_EQ(r.lines(), 1) << r.output;
  EXPECT_NE(r.output.find("not an empty folder"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(path("out/keep.txt")));
  EXPECT_FALSE(fs::exists(path("out/meta.json")));
}

TEST_F(VantageSim, InvalidOptionsAreOneLineNamingTheOption) {
  const std::string base = "--panorama " + kCity + " --out " + path("out") + " ";
  for (const auto& [args, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--fps 0", "fps"},
           {"--seconds -2", "duration"},
           {"--sensor laser", "--sensor"},
           {"--frames gif", "--frames"},
           {"--minutes 1 --seconds 3", "--seconds"},
           {"--drift-deg-per-hour nan", "driftDegPerHour"},
           {"--sensor-param rateHz=0", "rateHz"},
           {"--sensor-param noSuchThing=1", "noSuchThing"},
           {"--head-param maxPitchDeg=95", "maxPitchDeg"},
           {"--width 0", "--width"},
           {"--width 100000", "--width"},  // refused before allocating a frame
           {"--hfov-deg 180", "--hfov-deg"},
           {"--hfov-deg 1e308", "--hfov-deg"},
           {"--seed -1", "--seed"},  // would wrap to 2^64 - 1
           {"--initial-azimuth-deg 1e308", "--initial-azimuth-deg"},
           {"--bogus", "bogus"},
       }) {
    const Result r = runSim(base + args);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.output;
    EXPECT_EQ(r.lines(), 1) << args << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << ": " << r.output;
  }
  const Result noOut = runSim("--panorama " + kCity);
  EXPECT_EQ(noOut.exitCode, 2);
  EXPECT_NE(noOut.output.find("--out"), std::string::npos) << noOut.output;
  EXPECT_FALSE(fs::exists(path("out")));
}

TEST_F(VantageSim, WritesARecordingWithTheSimulatorsTruth) {
  const Result r = runSim("--panorama " + kCity + " --out " + path("rec") +
                          " --seconds 2 --seed 5 --sensor mems --drift-deg-per-hour 40 "
                          "--width 320 --height 240 --hfov-deg 60 --occluders --exposure 5");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Recording rec = Recording::open(path("rec"));
  EXPECT_TRUE(rec.meta().complete);
  EXPECT_EQ(rec.meta().source, "simulator");
  EXPECT_EQ(rec.frameCount(), 60);
  EXPECT_EQ(rec.meta().camera.width, 320);
  EXPECT_DOUBLE_EQ(rec.meta().sensorRateHz, 200.0);
  ASSERT_EQ(rec.truth().size(), 60u);
  EXPECT_EQ(rec.sensor().size(), 1u + rec.frameTimesNs().back() / 5000000);
  ASSERT_TRUE(rec.meta().simulation.has_value());
  EXPECT_EQ(rec.meta().simulation->seed, 5u);
  EXPECT_EQ(rec.meta().simulation->panorama, "city.exr");
  EXPECT_DOUBLE_EQ(rec.meta().simulation->sensorModel.get().at("driftDegPerHour").get<double>(),
                   40.0);

  // The same options in process give the same run: truth, mounting, sensor and frames.
  SimulatorOptions o;
  o.panoramaPath = kCity;
  o.durationSec = 2;
  o.seed = 5;
  o.sensor = sensorProfile("mems");
  o.sensor.driftDegPerHour = 40;
  o.camera = CameraIntrinsics::fromFov(320, 240, 60);
  o.occluders = true;
  o.exposureDriftPercent = 5;
  Simulator sim(o);
  EXPECT_TRUE(rec.meta().simulation->R_VS.isApprox(sim.R_VS(), 1e-9));
  EXPECT_NEAR(rec.meta().simulation->thetaTWDeg, sim.thetaTWDeg(), 1e-9);
  SourceStep step;
  size_t sample = 0;
  for (int64_t i = 0; sim.next(step); ++i) {
    ASSERT_EQ(rec.frameTimesNs()[static_cast<size_t>(i)], step.frameTNs);
    EXPECT_LT(rotationAngleDeg(toMatrix(rec.truth()[static_cast<size_t>(i)].R_VW),
                               toMatrix(step.truth->R_VW)),
              1e-6);
    for (const SensorSample& s : step.sensor) {
      ASSERT_LT(sample, rec.sensor().size());
      EXPECT_EQ(rec.sensor()[sample].tNs, s.tNs);
      EXPECT_LT(rotationAngleDeg(toMatrix(rec.sensor()[sample].R_ST), toMatrix(s.R_ST)), 1e-6);
      ++sample;
    }
    if (i % 15 == 0) {
      EXPECT_EQ(cv::norm(rec.readFrame(i), step.image, cv::NORM_INF), 0.0) << i;
    }
  }
}

TEST_F(VantageSim, WritesAviFrames) {
  const Result r =
      runSim("--panorama " + kCity + " --out " + path("rec") + " --seconds 1 --frames avi --quiet");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Recording rec = Recording::open(path("rec"));
  EXPECT_EQ(rec.meta().storage, FrameStorage::kMjpgAvi);
  EXPECT_EQ(rec.frameCount(), 30);
  const cv::Mat frame = rec.readFrame(29);
  EXPECT_EQ(frame.cols, 640);
  EXPECT_EQ(frame.type(), CV_8UC1);
}

// --colour: colour PNG frames. Their grey reading is the colour's BGR2GRAY, as a colour
// camera's: within a few grey levels of the grey run's frames (city: at most 2).
TEST_F(VantageSim, ColourWritesColourFramesWithTheSameGrey) {
  const std::string common = "--panorama " + kCity + " --seconds 0.2 --quiet --out ";
  ASSERT_EQ(runSim(common + path("grey")).exitCode, 0);
  const Result r = runSim(common + path("colour") + " --colour");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Recording grey = Recording::open(path("grey"));
  const Recording colour = Recording::open(path("colour"));
  EXPECT_FALSE(grey.meta().colourFrames);
  EXPECT_TRUE(colour.meta().colourFrames);
  ASSERT_EQ(colour.frameCount(), grey.frameCount());
  for (int64_t i = 0; i < colour.frameCount(); ++i) {
    cv::Mat bgr;
    const cv::Mat g = colour.readFrame(i, &bgr);
    EXPECT_LE(cv::norm(g, grey.readFrame(i), cv::NORM_INF), 3) << i;
    EXPECT_LT(cv::norm(g, grey.readFrame(i), cv::NORM_L1) / static_cast<double>(g.total()), 0.5)
        << i;
    EXPECT_EQ(bgr.type(), CV_8UC3) << i;
  }
}

TEST_F(VantageSim, BenchPrintsTheSpeedWithoutWriting) {
  const Result r = runSim("--panorama " + kCity + " --bench --seconds 1 --quiet");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("frames/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("x real time"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("render"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(VantageSim, ReportsProgressAsPlainLinesWhenNotOnATerminal) {
  const Result r = runSim("--panorama " + kCity + " --bench --seconds 1");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("vantage-sim: 50%\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("vantage-sim: 100%\n"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos);
}

}  // namespace
}  // namespace vantage
