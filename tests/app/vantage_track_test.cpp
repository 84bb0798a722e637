// vantage-track run as an operator runs it: a site authored on a drift-free recording with
// vantage-site, tracked on a recording of the same head motion whose sensor drifts fast.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/recording.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exitCode;
  std::string output;
};

CliRun run(const std::string& exe, const std::string& args) {
  const std::string cmd = exe + " " + args + " 2>&1";
  CliRun r{0, ""};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}
CliRun site(const std::string& args) { return run(VANTAGE_SITE_EXE, args); }
CliRun track(const std::string& args) { return run(VANTAGE_TRACK_EXE, args); }

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long lines(const fs::path& p) {
  const std::string t = readText(p);
  return static_cast<long>(std::count(t.begin(), t.end(), '\n'));
}

class VantageTrackTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("vantage_track_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string common = std::string(VANTAGE_SIM_EXE) + " --panorama " + VANTAGE_DATA_DIR +
                               "/city.exr --seconds 24 --seed 5 --initial-azimuth-deg 30 "
                               "--tilt-error-deg 0 --frames avi --quiet";
    // The authoring session (fog) and, with the same head motion, a fast-drifting sensor.
    ASSERT_EQ(std::system(
                  (common + " --out " + (dir_ / "author").string() + " > /dev/null 2>&1").c_str()),
              0);
    ASSERT_EQ(std::system((common + " --drift-deg-per-hour 300 --out " + (dir_ / "drift").string() +
                           " > /dev/null 2>&1")
                              .c_str()),
              0);
    const std::string s = sitePath(), rec = (dir_ / "author").string();
    ASSERT_EQ(site("new --out " + s + " --camera-from " + rec + " --name Rooftop").exitCode, 0);
    const Recording recording = Recording::open(rec);
    // The operator tunes theta_SV by eye; here it is taken from the simulated mounting.
    const double thetaSV = toEuler(recording.meta().simulation->R_VS.transpose()).azimuthDeg;
    ASSERT_EQ(
        site("calibrate " + s + " --recording " + rec +
             " --at-frame 45 --initial-azimuth-deg 30 --theta-sv-deg " + std::to_string(thetaSV))
            .exitCode,
        0);
    ASSERT_EQ(site("auto-landmarks " + s + " --recording " + rec + " --count 20 --from-frame 90")
                  .exitCode,
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string sitePath() { return (dir_ / "rooftop.site.json").string(); }
  static fs::path dir_;
};

fs::path VantageTrackTest::dir_;

TEST_F(VantageTrackTest, CorrectsTheDriftAndWritesEveryOutput) {
  const fs::path out = dir_ / "out";
  const CliRun r = track("--site " + sitePath() + " --recording " + (dir_ / "drift").string() +
                         " --out " + out.string() + " --mode full --bench --quiet");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("frames/s"), std::string::npos) << r.output;

  const nlohmann::json j = nlohmann::json::parse(readText(out / "summary.json"));
  EXPECT_EQ(j["frames"], 720);
  EXPECT_EQ(j["mode"], "full");
  EXPECT_EQ(j["landmarks"], 20);
  EXPECT_GT(j["updates"].get<int>(), 300);
  EXPECT_GT(j["cost_us_median"].get<double>(), 0.0);
  EXPECT_GE(j["cost_us_p99"].get<double>(), j["cost_us_median"].get<double>());
  const nlohmann::json& fixed = j["corrected"];
  const nlohmann::json& raw = j["uncorrected"];
  for (const char* key : {"median_px", "p95_px", "p99_px", "max_px", "median_deg", "p99_deg"}) {
    EXPECT_TRUE(fixed.contains(key)) << key;
    EXPECT_TRUE(raw.contains(key)) << key;
  }
  // 300 deg/h: 2 deg (about 23 px) after 24 s without correction. With it, the error is
  // the landmarks' own (captured with a 2 ms latency during turns, from MJPG frames) and
  // the drift while no landmark is in view (9 s of this run look at the sky).
  EXPECT_NEAR(j["uncorrected_drift_deg_per_hour"].get<double>(), 300.0, 40.0);
  EXPECT_GT(raw["p99_px"].get<double>(), 20.0);
  // The bound of this short run, authored with the landmark adjustment (measured with the
  // visual gyro: median 0.27, p99 0.61, max 0.63 px; the 40-minute runs are in
  // docs/results.md).
  EXPECT_LT(fixed["median_px"].get<double>(), 0.5);
  EXPECT_LT(fixed["p99_px"].get<double>(), 1.5);
  EXPECT_LT(fixed["median_px"].get<double>(), 0.25 * raw["median_px"].get<double>());
  EXPECT_LT(fixed["p99_px"].get<double>(), 0.5 * raw["p99_px"].get<double>());

  EXPECT_EQ(lines(out / "orientation.csv"), 721);
  EXPECT_EQ(lines(out / "errors.csv"), 721);
  const std::string svg = readText(out / "error.svg");
  size_t series = 0;
  for (size_t at = svg.find("class=\"series\""); at != std::string::npos;
       at = svg.find("class=\"series\"", at + 1))
    ++series;
  EXPECT_EQ(series, 2u);
  EXPECT_NE(svg.find("with correction"), std::string::npos);
}

TEST_F(VantageTrackTest, BadInputGivesClearErrors) {
  const std::string rec = (dir_ / "drift").string(), out = (dir_ / "bad").string();
  // A site for another camera.
  const std::string other = (dir_ / "other.site.json").string();
  ASSERT_EQ(site("new --out " + other + " --width 320 --height 240").exitCode, 0);
  CliRun r = track("--site " + other + " --recording " + rec + " --out " + out);
  EXPECT_NE(r.exitCode, 0);
  // Uncalibrated is what this site is first.
  EXPECT_NE(r.output.find("not calibrated"), std::string::npos) << r.output;

  // The real site, but its camera edited to another size.
  {
    nlohmann::json doc = nlohmann::json::parse(readText(sitePath()));
    ASSERT_NE(doc["camera"].find("width"), doc["camera"].end()) << doc["camera"].dump();
    doc["camera"]["width"] = 320;
    doc["camera"]["height"] = 240;
    std::ofstream((dir_ / "resized.site.json").string()) << doc.dump(2);
  }
  r = track("--site " + (dir_ / "resized.site.json").string() + " --recording " + rec + " --out " +
            out);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("camera mismatch"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("320x240"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("640x480"), std::string::npos) << r.output;

  // A recording whose sensor.csv has no rows.
  const fs::path empty = dir_ / "nosensor";
  fs::copy(rec, empty, fs::copy_options::recursive);
  {
    const std::string csv = readText(empty / "sensor.csv");
    const std::string header = csv.substr(0, csv.find('\n') + 1);
    std::ofstream(empty / "sensor.csv") << header;
    nlohmann::json meta = nlohmann::json::parse(readText(empty / "meta.json"));
    if (meta.contains("counts") && meta["counts"].contains("sensor")) meta["counts"]["sensor"] = 0;
    std::ofstream(empty / "meta.json") << meta.dump(2);
  }
  r = track("--site " + sitePath() + " --recording " + empty.string() + " --out " + out);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("sensor"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nosensor"), std::string::npos) << r.output;

  // A recording that is readable but suspect: warned about on stderr, and text from files
  // (here the folder's name, with a terminal escape sequence) printed escaped.
  const fs::path cut = dir_ / "cut\x1b[2J";
  fs::copy(rec, cut, fs::copy_options::recursive);
  {
    std::string csv = readText(cut / "sensor.csv");
    csv.pop_back();  // the last row's line end
    std::ofstream(cut / "sensor.csv", std::ios::binary) << csv;
  }
  // (The resized site makes the run stop after the recording is opened.)
  r = track("--site " + (dir_ / "resized.site.json").string() + " --recording '" + cut.string() +
            "' --out " + out);
  EXPECT_NE(r.output.find("camera mismatch"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("vantage-track: warning: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cut\\x1b[2J: sensor.csv:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the last row has no line end"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << "raw escape in the output";
  fs::remove_all(cut / "meta.json");
  r = track("--site " + sitePath() + " --recording '" + cut.string() + "' --out " + out);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("cut\\x1b[2J"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << "raw escape in the error";

  // Bad flags.
  r = track("--site " + sitePath() + " --recording " + rec + " --out " + out + " --mode fast");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.output.find("--mode"), std::string::npos) << r.output;
  r = track("--site " + sitePath() + " --out " + out);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.output.find("--recording"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace vantage
