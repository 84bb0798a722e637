// vantage-sensor-send run as an operator runs it, on recordings the tests write, sending to
// a receiver on loopback.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "core/io/live_source.h"
#include "core/io/recording.h"
#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
using ::testing::HasSubstr;

struct CliRun {
  int exitCode;
  std::string output;
  double seconds;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(VANTAGE_SENSOR_SEND_EXE) + " " + args + " 2>&1";
  const auto start = std::chrono::steady_clock::now();
  CliRun r{0, "", 0.0};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

// A recording of two small frames and sensor samples at the given times.
std::string writeRecording(const TempDir& tmp, const std::vector<int64_t>& sensorTNs,
                           const std::string& name = "rec") {
  const std::string dir = (tmp / name).string();
  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(64, 48, 60.0);
  meta.source = "test";
  RecordingWriter w(dir, meta);
  w.addFrame(1'000'000'000, cv::Mat(48, 64, CV_8UC1, cv::Scalar(90)));
  w.addFrame(1'033'000'000, cv::Mat(48, 64, CV_8UC1, cv::Scalar(120)));
  for (const int64_t t : sensorTNs) {
    SensorSample s;
    s.tNs = t;
    w.addSensor(s);
  }
  w.finish();
  return dir;
}

std::vector<int64_t> everyFourMs(int count) {
  std::vector<int64_t> t;
  for (int i = 0; i < count; ++i) t.push_back(1'000'000'000 + int64_t(i) * 4'000'000);
  return t;
}

TEST(VantageSensorSend, SendsEverySampleToALoopbackReceiver) {
  TempDir tmp;
  const std::string rec = writeRecording(tmp, everyFourMs(25));
  UdpSensorReceiver rx(0);
  const CliRun r = run(rec + " --port " + std::to_string(rx.port()) + " --speed 10");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sent 25 samples in 25 datagrams to 127.0.0.1:" +
                                  std::to_string(rx.port())));
  EXPECT_THAT(r.output, HasSubstr("(0 datagrams could not be sent)"));
  std::vector<SensorSample> got;
  for (int i = 0; i < 1000 && got.size() < 25; ++i) {
    for (const SensorSample& s : rx.poll()) got.push_back(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(got.size(), 25u);
  EXPECT_EQ(rx.malformed() + rx.outOfOrder() + rx.ahead(), 0);
}

TEST(VantageSensorSend, ExitsWithAnErrorWhenSendsFail) {
  // The limited broadcast address fails locally: a socket without SO_BROADCAST (the
  // tool never sets it) gets EACCES from sendto, so nothing leaves the host.
  const int probe = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(probe, 0);
  int broadcast = -1;
  socklen_t len = sizeof broadcast;
  ASSERT_EQ(::getsockopt(probe, SOL_SOCKET, SO_BROADCAST, &broadcast, &len), 0);
  ::close(probe);
  ASSERT_EQ(broadcast, 0);

  TempDir tmp;
  const std::string rec = writeRecording(tmp, everyFourMs(2500));  // a 10 s replay
  const CliRun r = run(rec + " --host 255.255.255.255 --port 9");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("vantage-sensor-send: error: cannot send to --host "
                                  "255.255.255.255 --port 9: "));
  EXPECT_THAT(r.output, HasSubstr("nothing was sent"));
  EXPECT_LT(r.seconds, 5.0);  // stopped at the first datagram, not after the replay
}

TEST(VantageSensorSend, RefusesALogThatWouldSleepForCenturies) {
  TempDir tmp;
  std::vector<int64_t> t = everyFourMs(5);
  t.push_back(9'000'000'000'000'000'000);  // the last sample, 285 years on
  const std::string rec = writeRecording(tmp, t);
  UdpSensorReceiver rx(0);
  const CliRun r = run(rec + " --port " + std::to_string(rx.port()));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("vantage-sensor-send: error: " + rec +
                                  "/sensor.csv: replaying it at --speed 1 would take 285 years "
                                  "(at most 24.0 h): its samples run from t_ns 1000000000 "
                                  "(line 2) to 9000000000000000000 (line 7), and the largest "
                                  "gap, 9e+09 s, is between lines 6 and 7 (a wrong t_ns?)"));
  EXPECT_LT(r.seconds, 5.0);
  EXPECT_TRUE(rx.poll().empty());  // nothing sent
}

TEST(VantageSensorSend, RefusesASpeedThatWouldTakeDays) {
  TempDir tmp;
  UdpSensorReceiver rx(0);
  const std::string shortRec = writeRecording(tmp, everyFourMs(5), "short");
  const CliRun slow = run(shortRec + " --port " + std::to_string(rx.port()) + " --speed 1e-7");
  EXPECT_EQ(slow.exitCode, 2) << slow.output;
  EXPECT_THAT(slow.output, HasSubstr("/sensor.csv: replaying it at --speed 1e-07 would take "
                                     "44.4 h (at most 24.0 h)"));
  EXPECT_TRUE(rx.poll().empty());
}

}  // namespace
}  // namespace vantage
