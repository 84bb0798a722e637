// vantage-run under faults, each made here: a sensor that stops for 2 s and comes back,
// malformed and out-of-order lines, a camera file that ends, frames of the wrong size, a
// serial sensor in a declared layout, SIGTERM, and bad flags. No crash; the status in the
// pose lines and the messages report each fault; the poses go on.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/videoio/registry.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/field/field_faults.h"
#include "core/field/pose_line.h"
#include "core/io/recording.h"
#include "core/io/stream_clock.h"
#include "core/sim/simulator.h"
#include "core/site/site_file.h"
#include "tests/app/cli_process.h"
#include "tests/core/io/live_stream_fixture.h"
#include "tests/core/replay/simulated_site_fixture.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::CliProcess;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

class VantageRunFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("vantage_run_faults_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    SimulatorOptions o;
    o.panorama = test::cityPanorama();
    o.durationSec = 1.0;
    Simulator sim(o);
    site_ = new Site(test::siteFor(sim, 3));
    saveSite(*site_, sitePath());
    test::writeVideo(video("camera.avi"), 640, 480, 120);  // 4 s
    test::writeVideo(video("short.avi"), 640, 480, 30);    // 1 s
    test::writeVideo(video("small.avi"), 320, 240, 90);    // the wrong size
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_);
    delete site_;
  }
  static std::string sitePath() { return (dir_ / "spot.site.json").string(); }
  static std::string video(const std::string& name) { return (dir_ / name).string(); }

  // vantage-run on `camera` with a UDP sensor and poses to `receiver`, plus `extra` flags.
  std::unique_ptr<CliProcess> start(const std::string& camera, int sensorPort,
                                    const test::UdpLineReceiver& receiver,
                                    const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {VANTAGE_RUN_EXE,
                                     "--site",
                                     sitePath(),
                                     "--camera",
                                     camera,
                                     "--sensor",
                                     "udp://127.0.0.1:" + std::to_string(sensorPort),
                                     "--pose-out",
                                     "udp://127.0.0.1:" + std::to_string(receiver.port()),
                                     "--quiet"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto p =
        std::make_unique<CliProcess>(argv, (dir_ / "out.txt").string(),
                                     (dir_ / ("err-" + std::to_string(++runs_) + ".txt")).string());
    EXPECT_TRUE(p->waitForStderr("waiting for the sensor", 30)) << p->stderrText();
    return p;
  }

  static fs::path dir_;
  static Site* site_;
  int runs_ = 0;
};

fs::path VantageRunFaults::dir_;
Site* VantageRunFaults::site_ = nullptr;

// What sendSamples sent: the stamps of its first and last sample, and how many.
struct Sent {
  int64_t firstTNs = 0, lastTNs = 0;
  int count = 0;
};

// Sends samples about every 5 ms, stamped with the stream clock, for `seconds`.
Sent sendSamples(test::UdpSender& tx, double seconds) {
  Sent sent;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    const int64_t t = sensorStreamClockNs();
    tx.send(test::lineAt(t));
    if (sent.count++ == 0) sent.firstTNs = t;
    sent.lastTNs = t;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return sent;
}

struct ReceivedPose {
  PoseLine pose;
  Clock::time_point at;
};

std::vector<ReceivedPose> posesOf(const test::UdpLineReceiver& receiver) {
  std::vector<ReceivedPose> out;
  for (const auto& line : receiver.lines()) {
    std::string why;
    const std::optional<PoseLine> p = parsePoseLine(line.text, &why);
    EXPECT_TRUE(p) << line.text << ": " << why;
    if (p) out.push_back({*p, line.at});
  }
  return out;
}

// Poses received in [from, to), and how many of them carry `fault`.
std::pair<int, int> countIn(const std::vector<ReceivedPose>& poses, Clock::time_point from,
                            Clock::time_point to, uint32_t fault) {
  int all = 0, flagged = 0;
  for (const ReceivedPose& p : poses) {
    if (p.at < from || p.at >= to) continue;
    ++all;
    flagged += (p.pose.faults & fault) != 0;
  }
  return {all, flagged};
}

// The poses made for the samples `sent` sent (one each: the sensor's rate), and how many of
// them carry `fault`. Held poses in a silence carry the last sample's stamp again: only the
// first pose of each sample counts.
std::pair<int, int> posesFor(const std::vector<ReceivedPose>& poses, const Sent& sent,
                             uint32_t fault) {
  int all = 0, flagged = 0;
  std::set<int64_t> seen;
  for (const ReceivedPose& p : poses) {
    if (p.pose.sensorTNs < sent.firstTNs || p.pose.sensorTNs > sent.lastTNs) continue;
    if (!seen.insert(p.pose.sensorTNs).second) continue;
    ++all;
    flagged += (p.pose.faults & fault) != 0;
  }
  return {all, flagged};
}

TEST_F(VantageRunFaults, TheSensorStopsForTwoSecondsAndComesBack) {
  test::UdpLineReceiver receiver;
  const int port = test::freeUdpPort();
  const fs::path rec = dir_ / "silence-rec";
  auto run = start(video("camera.avi"), port, receiver, {"--record", rec.string()});
  test::UdpSender tx(port);
  const Sent first = sendSamples(tx, 1.0);
  // Lines that are not samples, and a sample older than the newest: refused, counted.
  tx.send("garbage\n");
  tx.send("1000 1 nan 0 0\n");
  tx.send(test::lineAt(sensorStreamClockNs() - 500'000'000));
  const Sent second = sendSamples(tx, 0.3);
  const auto silenceFrom = Clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const auto silenceTo = Clock::now();
  const Sent third = sendSamples(tx, 1.0);
  run->signal(SIGTERM);
  ASSERT_EQ(run->wait(30), 0) << run->stderrText();

  const std::vector<ReceivedPose> poses = posesOf(receiver);
  // Before: a pose per sample, nothing wrong with the sensor.
  const auto [before, beforeSilent] = posesFor(poses, first, kFaultSensorSilent);
  EXPECT_EQ(before, first.count);
  EXPECT_EQ(beforeSilent, 0);
  // The refused lines: flagged for a second after, the poses going on meanwhile.
  const auto [afterBad, rejected] = posesFor(poses, second, kFaultSensorRejected);
  EXPECT_EQ(afterBad, second.count);
  EXPECT_EQ(rejected, second.count);
  // During the silence: held poses, ten a second, flagged once the timeout has passed.
  const auto [during, silent] =
      countIn(poses, silenceFrom + std::chrono::milliseconds(400), silenceTo, kFaultSensorSilent);
  EXPECT_GE(during, 8);
  EXPECT_LE(during, 20);
  EXPECT_EQ(silent, during);
  // After: a pose per sample again, the flag gone.
  const auto [after, afterSilent] = posesFor(poses, third, kFaultSensorSilent);
  EXPECT_EQ(after, third.count);
  EXPECT_EQ(afterSilent, 0);

  const std::string log = run->stderrText();
  EXPECT_THAT(log, HasSubstr("vantage-run: sensor: line refused: from 127.0.0.1:"));
  EXPECT_THAT(log, HasSubstr("sensor silent: no sample from udp://127.0.0.1:"));
  EXPECT_THAT(log, HasSubstr("sensor back after 2."));
  // SIGTERM ended it with the recording complete, every sample taken in it.
  const Recording r = Recording::open(rec.string());
  EXPECT_EQ(r.sensor().size(), static_cast<size_t>(first.count + second.count + third.count));
  EXPECT_GT(r.frameCount(), 60);
}

TEST_F(VantageRunFaults, TheCameraFileEndsAndThePosesGoOn) {
  test::UdpLineReceiver receiver;
  const int port = test::freeUdpPort();
  auto run = start(video("short.avi"), port, receiver);
  test::UdpSender tx(port);
  const auto t0 = Clock::now();
  const Sent sent = sendSamples(tx, 2.6);
  run->signal(SIGINT);
  ASSERT_EQ(run->wait(30), 0) << run->stderrText();
  const std::vector<ReceivedPose> poses = posesOf(receiver);
  EXPECT_EQ(posesFor(poses, sent, 0).first, sent.count);
  // The 1 s video has ended after 1.2 s; the poses go on, flagged.
  const auto [after, ended] = countIn(poses, t0 + std::chrono::milliseconds(1300),
                                      t0 + std::chrono::milliseconds(2500), kFaultCameraEnded);
  EXPECT_GT(after, 50);
  EXPECT_EQ(ended, after);
  // And a second after the last frame, camera_silent too.
  const auto [late, silent] = countIn(poses, t0 + std::chrono::milliseconds(2200),
                                      t0 + std::chrono::milliseconds(2500), kFaultCameraSilent);
  EXPECT_EQ(silent, late);
  EXPECT_THAT(run->stderrText(), HasSubstr("camera: camera '" + video("short.avi") +
                                           "' ended after 30 frames; poses go on from the sensor "
                                           "alone"));
}

// A live stream that stops (a GStreamer pipeline that ends, as a device that is unplugged):
// opened again every second, the poses flagged camera_lost meanwhile.
TEST_F(VantageRunFaults, ACameraThatStopsIsOpenedAgain) {
  if (!cv::videoio_registry::hasBackend(cv::CAP_GSTREAMER)) GTEST_SKIP() << "no GStreamer";
  test::UdpLineReceiver receiver;
  const int port = test::freeUdpPort();
  auto run = start(
      "videotestsrc num-buffers=10 ! video/x-raw,width=640,height=480,framerate=30/1 ! "
      "videoconvert ! appsink",
      port, receiver, {"--allow-camera-pipeline"});
  test::UdpSender tx(port);
  const Sent sent = sendSamples(tx, 2.5);
  run->signal(SIGINT);
  ASSERT_EQ(run->wait(30), 0) << run->stderrText();
  const std::vector<ReceivedPose> poses = posesOf(receiver);
  int lost = 0;
  for (const ReceivedPose& p : poses) lost += (p.pose.faults & kFaultCameraLost) != 0;
  EXPECT_EQ(posesFor(poses, sent, 0).first, sent.count);
  EXPECT_GT(lost, 20);
  const std::string log = run->stderrText();
  EXPECT_THAT(log, HasSubstr("stopped delivering frames; opening it again every 1.0 s, poses go "
                             "on from the sensor alone"));
  EXPECT_THAT(log, HasSubstr("' is back"));
}

TEST_F(VantageRunFaults, FramesOfTheWrongSizeAreRefusedAndThePosesGoOn) {
  test::UdpLineReceiver receiver;
  const int port = test::freeUdpPort();
  auto run = start(video("small.avi"), port, receiver);
  test::UdpSender tx(port);
  const auto t0 = Clock::now();
  const Sent sent = sendSamples(tx, 1.5);
  run->signal(SIGINT);
  ASSERT_EQ(run->wait(30), 0) << run->stderrText();
  const std::vector<ReceivedPose> poses = posesOf(receiver);
  EXPECT_EQ(posesFor(poses, sent, 0).first, sent.count);
  const auto [all, refused] = countIn(poses, t0 + std::chrono::milliseconds(200),
                                      t0 + std::chrono::milliseconds(1400), kFaultFrameRefused);
  EXPECT_GT(all, 50);
  EXPECT_EQ(refused, all);
  const std::string log = run->stderrText();
  EXPECT_THAT(log, HasSubstr("camera: frame refused: frame at t_ns "));
  EXPECT_THAT(log, HasSubstr(" is 320x240, the site's camera is 640x480 ("));
  EXPECT_THAT(log, HasSubstr("poses go on from the sensor alone"));
  EXPECT_THAT(log, HasSubstr("0 frames (0 matched, 0 dropped, "));
}

TEST_F(VantageRunFaults, ASerialSensorInADeclaredLayoutToStandardOutput) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string tty = ::ptsname(master);
  const fs::path out = dir_ / "serial-poses.txt";
  CliProcess run({VANTAGE_RUN_EXE, "--site", sitePath(), "--camera", video("camera.avi"),
                  "--sensor", "serial:" + tty, "--baud", "115200", "--sensor-layout",
                  "euler-deg:zxy", "--pose-out", "-", "--quiet"},
                 out.string(), (dir_ / "serial-err.txt").string());
  ASSERT_TRUE(run.waitForStderr("waiting for the sensor on serial:" + tty + " at 115200 baud", 30))
      << run.stderrText();
  // Roll 2, pitch -3, azimuth 40 (R_ST = Rz Rx Ry), held, at 100 Hz for half a second.
  for (int i = 0; i < 50; ++i) {
    const std::string line = std::to_string(sensorStreamClockNs()) + " 2 -3 40\r\n";
    ASSERT_EQ(::write(master, line.data(), line.size()), static_cast<ssize_t>(line.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  run.signal(SIGINT);
  ASSERT_EQ(run.wait(30), 0) << run.stderrText();
  ::close(master);
  const Mat3 expected = site_->calibration.viewFromSensor(fromEuler(2, -3, 40));
  int poses = 0;
  std::istringstream lines(test::fileText(out.string()));
  for (std::string line; std::getline(lines, line);) {
    const std::optional<PoseLine> p = parsePoseLine(line);
    ASSERT_TRUE(p) << line;
    // The correction may have moved (the video is not of this spot): the sensor's part is
    // the rest.
    EXPECT_LT(rotationAngleDeg(toMatrix(p->R_VW), expected), p->correctionDeg + 1e-6) << line;
    ++poses;
  }
  EXPECT_GE(poses, 50);
}

TEST_F(VantageRunFaults, BadFlagsAndInputsAreNamed) {
  auto runOnce = [&](const std::vector<std::string>& args, std::string& err) {
    std::vector<std::string> argv = {VANTAGE_RUN_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    CliProcess p(argv, (dir_ / "bad.out").string(), (dir_ / "bad.err").string());
    const int code = p.wait(30);
    err = p.stderrText();
    return code;
  };
  std::string err;
  const std::string sensor = "udp://127.0.0.1:" + std::to_string(test::freeUdpPort());
  EXPECT_EQ(runOnce({"--site", sitePath(), "--camera", video("camera.avi"), "--sensor", sensor,
                     "--sensor-layout", "quaternion"},
                    err),
            2);
  EXPECT_THAT(err, HasSubstr("--sensor-layout: sensor layout 'quaternion': expected quat-wxyz"));
  EXPECT_EQ(runOnce({"--site", (dir_ / "missing.json").string(), "--camera", video("camera.avi"),
                     "--sensor", sensor},
                    err),
            1);
  EXPECT_THAT(err, HasSubstr((dir_ / "missing.json").string()));
  EXPECT_EQ(
      runOnce({"--site", sitePath(), "--camera", "videotestsrc ! appsink", "--sensor", sensor},
              err),
      1);
  EXPECT_THAT(err, HasSubstr("it looks like a GStreamer pipeline"));
  EXPECT_EQ(runOnce({"--site", sitePath(), "--camera", video("camera.avi"), "--sensor",
                     "tcp://127.0.0.1:5"},
                    err),
            1);
  EXPECT_THAT(err, HasSubstr("expected udp://ADDR:PORT (e.g. udp://127.0.0.1:5555) or serial:"));
  EXPECT_EQ(runOnce({"--site", sitePath(), "--camera", video("camera.avi"), "--sensor", sensor,
                     "--baud", "9600"},
                    err),
            2);
  EXPECT_THAT(err, HasSubstr("--baud is for a serial sensor"));
}

}  // namespace
}  // namespace vantage
