// vantage-run on one machine, end to end: a recording's video as the camera,
// vantage-sensor-send replaying its sensor log as the sensor, the poses received over UDP
// and held against the recording's truth, next to vantage-track's replay of the same
// recording; then the recording vantage-run made, replayed by vantage-track.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/field/pose_line.h"
#include "core/io/recording.h"
#include "core/math/error_stats.h"
#include "tests/app/cli_process.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::CliProcess;
using test::fileText;

int runTool(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class VantageRunLoopback : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("vantage_run_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // The authoring session (fog) and, with the same head motion, a fast-drifting sensor:
    // 300 deg/h, 0.67 deg over the 8 s.
    const std::string common = std::string(VANTAGE_SIM_EXE) + " --panorama " + VANTAGE_DATA_DIR +
                               "/city.exr --seconds 8 --seed 5 --initial-azimuth-deg 30 "
                               "--tilt-error-deg 0 --frames avi --quiet";
    ASSERT_EQ(runTool(common + " --out " + (dir_ / "author").string()), 0);
    ASSERT_EQ(runTool(common + " --drift-deg-per-hour 300 --out " + (dir_ / "drift").string()), 0);
    const std::string site = sitePath(), author = (dir_ / "author").string();
    const std::string tool = VANTAGE_SITE_EXE;
    ASSERT_EQ(runTool(tool + " new --out " + site + " --camera-from " + author), 0);
    const Recording recording = Recording::open(author);
    const double thetaSV = toEuler(recording.meta().simulation->R_VS.transpose()).azimuthDeg;
    ASSERT_EQ(runTool(tool + " calibrate " + site + " --recording " + author +
                      " --at-frame 45 --initial-azimuth-deg 30 --theta-sv-deg " +
                      std::to_string(thetaSV)),
              0);
    ASSERT_EQ(runTool(tool + " auto-landmarks " + site + " --recording " + author +
                      " --count 12 --from-frame 45 --seconds 4"),
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string sitePath() { return (dir_ / "rooftop.site.json").string(); }
  static fs::path dir_;
};

fs::path VantageRunLoopback::dir_;

// The angle (deg) between a quaternion and the truth at tNs on the recording's clock.
std::optional<double> errorToTruth(const Recording& rec, int64_t tNs, const Quat& q) {
  const std::optional<TruthSample> truth = interpolateTruth(rec.truth(), tNs);
  if (!truth) return std::nullopt;
  return radToDeg(truth->R_VW.angularDistance(q));
}

TEST_F(VantageRunLoopback, PosesMatchTheTruthAsTheReplayDoesAndTheRecordingReplays) {
  const std::string driftDir = (dir_ / "drift").string();
  const Recording drift = Recording::open(driftDir);

  // The replay's accuracy on the recording: every frame's corrected orientation.
  const fs::path track = dir_ / "track";
  ASSERT_EQ(runTool(std::string(VANTAGE_TRACK_EXE) + " --site " + sitePath() + " --recording " +
                    driftDir + " --out " + track.string() + " --quiet"),
            0);
  std::vector<double> replayErrors;
  {
    std::istringstream csv(fileText((track / "orientation.csv").string()));
    std::string row;
    std::getline(csv, row);  // header: frame,t_ns,sensor_q*4,sensor euler*3,corrected_qw...
    while (std::getline(csv, row)) {
      std::vector<std::string> f;
      std::stringstream ss(row);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      const Quat q(std::stod(f[9]), std::stod(f[10]), std::stod(f[11]), std::stod(f[12]));
      if (auto e = errorToTruth(drift, std::stoll(f[1]), q.normalized()))
        replayErrors.push_back(*e);
    }
  }
  ASSERT_EQ(replayErrors.size(), static_cast<size_t>(drift.frameCount()));

  // Live: the video plays from the first sensor sample on, the sensor stream at real time.
  test::UdpLineReceiver receiver;
  const int sensorPort = test::freeUdpPort();
  const fs::path rec = dir_ / "field-session";
  CliProcess run(
      {VANTAGE_RUN_EXE, "--site", sitePath(), "--camera", (dir_ / "drift" / "frames.avi").string(),
       "--sensor", "udp://127.0.0.1:" + std::to_string(sensorPort), "--pose-out",
       "udp://127.0.0.1:" + std::to_string(receiver.port()), "--record", rec.string(), "--bench",
       "--quiet"},
      (dir_ / "run.out").string(), (dir_ / "run.err").string());
  ASSERT_TRUE(run.waitForStderr("waiting for the sensor", 30)) << run.stderrText();
  ASSERT_EQ(runTool(std::string(VANTAGE_SENSOR_SEND_EXE) + " " + driftDir + " --port " +
                    std::to_string(sensorPort) + " --quiet"),
            0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  run.signal(SIGINT);
  ASSERT_EQ(run.wait(30), 0) << run.stderrText();
  const std::string log = run.stderrText();

  // Every sample gave a pose; the first is the recording's first sample, which fixes the
  // offset between the stream clock and the recording's.
  std::vector<PoseLine> poses;
  for (const auto& line : receiver.lines()) {
    std::string why;
    const std::optional<PoseLine> p = parsePoseLine(line.text, &why);
    ASSERT_TRUE(p) << line.text << ": " << why;
    poses.push_back(*p);
  }
  const std::vector<SensorSample>& samples = drift.sensor();
  ASSERT_FALSE(poses.empty());
  const int64_t offsetNs = poses.front().sensorTNs - samples.front().tNs;
  std::set<int64_t> recordingTimes;
  for (const SensorSample& s : samples) recordingTimes.insert(s.tNs);
  std::set<int64_t> fromSamples;
  for (const PoseLine& p : poses) {
    ASSERT_TRUE(recordingTimes.count(p.sensorTNs - offsetNs)) << p.sensorTNs;
    fromSamples.insert(p.sensorTNs);
  }
  EXPECT_EQ(fromSamples.size(), samples.size());

  // At the sensor's rate: one pose per sample while the samples come.
  const double spanSec = static_cast<double>(*fromSamples.rbegin() - *fromSamples.begin()) * 1e-9;
  int64_t whileStreaming = 0;
  for (const PoseLine& p : poses) whileStreaming += p.tNs <= *fromSamples.rbegin() + 50'000'000;
  const double rateHz = static_cast<double>(whileStreaming - 1) / spanSec;
  EXPECT_NEAR(rateHz, drift.meta().sensorRateHz, 0.02 * drift.meta().sensorRateHz);

  // Each pose against the truth at the time it was sent (mapped to the recording's clock).
  std::vector<double> liveErrors;
  for (const PoseLine& p : poses)
    if (auto e = errorToTruth(drift, p.tNs - offsetNs, p.R_VW)) liveErrors.push_back(*e);
  const ErrorStats live = summarizeErrors(liveErrors), replay = summarizeErrors(replayErrors);
  std::printf(
      "vantage-run loopback: %zu poses at %.1f Hz; error to the truth median %.4f deg, p99 %.4f, "
      "max %.4f\nvantage-track replay of the same recording: %zu frames, median %.4f deg, p99 "
      "%.4f, max %.4f\n",
      poses.size(), rateHz, live.median, live.p99, live.max, replayErrors.size(), replay.median,
      replay.p99, replay.max);
  EXPECT_GT(live.count, 0.95 * static_cast<double>(samples.size()));
  // The replay's accuracy: live frames are dropped when the matcher is busy (replay drops
  // none), so a little room. The p99 also holds the poses a loaded machine sent late, each
  // predicted that much further on the gyro alone: in CI, under the sanitizers beside
  // other tests, the output latency reached p99 4.5 ms and max 33 ms and the p99 error 0.097 deg
  // against the replay's 0.035 (and 0.67 deg of drift uncorrected).
  EXPECT_LT(live.median, replay.median * 1.25 + 0.02);
  EXPECT_LT(live.p99, replay.p99 * 1.5 + 0.1);
  // The drift (0.67 deg at the end) was being corrected: the last poses report it.
  const auto last = std::find_if(poses.rbegin(), poses.rend(), [&](const PoseLine& p) {
    return p.sensorTNs == *fromSamples.rbegin();
  });
  EXPECT_GT(last->correctionDeg, 0.4);
  EXPECT_GT(last->landmarksUsed, 0);

  // The latency report, against the 1 ms budget.
  const size_t bench = log.find("bench: ");
  ASSERT_NE(bench, std::string::npos) << log;
  std::printf("%s\n", log.substr(bench, log.find('\n', bench) - bench).c_str());
  double medianUs = 0;
  ASSERT_EQ(std::sscanf(log.c_str() + log.find("sample in to pose out): median ", bench),
                        "sample in to pose out): median %lf", &medianUs),
            1);
  EXPECT_LT(medianUs, 1000.0);

  // The recording of the session: complete, and vantage-track replays it.
  const Recording recorded = Recording::open(rec.string());
  EXPECT_EQ(recorded.meta().source, "vantage-run");
  EXPECT_EQ(recorded.meta().storage, FrameStorage::kPngSequence);  // the lossless default
  EXPECT_EQ(recorded.sensor().size(), samples.size());
  EXPECT_GT(recorded.frameCount(), drift.frameCount() * 9 / 10);
  EXPECT_NEAR(recorded.meta().sensorRateHz, 250.0, 1.0);
  const fs::path retrack = dir_ / "retrack";
  ASSERT_EQ(runTool(std::string(VANTAGE_TRACK_EXE) + " --site " + sitePath() + " --recording " +
                    rec.string() + " --out " + retrack.string() + " --quiet"),
            0);
  const nlohmann::json summary =
      nlohmann::json::parse(fileText((retrack / "summary.json").string()));
  EXPECT_EQ(summary["frames"], recorded.frameCount());
  EXPECT_GT(summary["updates"].get<int>(), recorded.frameCount() / 2);
}

}  // namespace
}  // namespace vantage
