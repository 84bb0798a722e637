#include "core/io/live_source.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::TempDir;
using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------------
// Lines

TEST(ParseSensorLine, AcceptsWellFormedLines) {
  struct Case {
    const char* line;
    int64_t tNs;
    double w, x, y, z;  // after normalisation
  };
  const double h = std::sqrt(0.5);
  const std::vector<Case> cases = {
      {"1000 1 0 0 0", 1000, 1, 0, 0, 0},
      {"  42\t0.7071067811865476   0.7071067811865476 0 0\r", 42, h, h, 0, 0},
      {"7 1.0005 0 0 0", 7, 1, 0, 0, 0},  // within the norm tolerance: normalised
      {"0 -1 0 0 0", 0, -1, 0, 0, 0},
      {"9223372036854775807 0 0 -1e0 0.0", 9223372036854775807, 0, 0, -1, 0},
      {"1700000000123456789 0.5 0.5 0.5 0.5", 1700000000123456789, 0.5, 0.5, 0.5, 0.5},
  };
  for (const Case& c : cases) {
    std::string why = "stale";
    const std::optional<SensorSample> s = parseSensorLine(c.line, &why);
    ASSERT_TRUE(s) << c.line << ": " << why;
    EXPECT_EQ(why, "") << c.line;
    EXPECT_EQ(s->tNs, c.tNs) << c.line;
    EXPECT_NEAR(s->R_ST.w(), c.w, 1e-15) << c.line;
    EXPECT_NEAR(s->R_ST.x(), c.x, 1e-15) << c.line;
    EXPECT_NEAR(s->R_ST.y(), c.y, 1e-15) << c.line;
    EXPECT_NEAR(s->R_ST.z(), c.z, 1e-15) << c.line;
    EXPECT_NEAR(s->R_ST.norm(), 1.0, 1e-15) << c.line;
  }
}

TEST(ParseSensorLine, RefusesMalformedLinesWithTheReason) {
  struct Case {
    const char* line;
    const char* why;
  };
  const std::vector<Case> cases = {
      {"", "a blank line, not a sample"},
      {" \t\r", "a blank line, not a sample"},
      {"# t_ns qw qx qy qz", "a comment, not a sample"},
      {"1000 1 0 0", "expected 5 fields \"t_ns qw qx qy qz\", got 4"},
      {"1000 1 0 0 0 0", "expected 5 fields \"t_ns qw qx qy qz\", got 6"},
      {"1000,1,0,0,0", "expected 5 fields \"t_ns qw qx qy qz\", got 1"},
      {"1.5 1 0 0 0", "t_ns: expected a non-negative integer of nanoseconds, got '1.5'"},
      {"-5 1 0 0 0", "t_ns: expected a non-negative integer of nanoseconds, got '-5'"},
      {"1e9 1 0 0 0", "t_ns: expected a non-negative integer of nanoseconds, got '1e9'"},
      {"99999999999999999999 1 0 0 0", "t_ns: '99999999999999999999' is out of range"},
      {"1000 abc 0 0 0", "qw: not a number ('abc')"},
      {"1000 1 0 0 0x1", "qz: not a number ('0x1')"},
      {"1000 1 2a 0 0", "qx: not a number ('2a')"},
      {"1000 1 nan 0 0", "qx: not finite ('nan')"},
      {"1000 1 0 inf 0", "qy: not finite ('inf')"},
      {"1000 1 0 0 1e400", "qz: not finite ('1e400')"},
      {"1000 0.9 0 0 0", "quaternion norm 0.9 is not within 0.001 of 1"},
      {"1000 0 0 0 0", "quaternion norm 0 is not within 0.001 of 1"},
      {"1000 1.002 0 0 0", "quaternion norm 1.002 is not within 0.001 of 1"},
  };
  for (const Case& c : cases) {
    std::string why;
    EXPECT_FALSE(parseSensorLine(c.line, &why)) << c.line;
    EXPECT_EQ(why, c.why) << c.line;
  }
  EXPECT_TRUE(isSensorLineIgnored("  # note"));
  EXPECT_TRUE(isSensorLineIgnored("\r"));
  EXPECT_FALSE(isSensorLineIgnored("1 1 0 0 0"));
}

TEST(ParseSensorLine, ReadsWhatFormatSensorLineWrites) {
  SensorSample s;
  s.tNs = 1700000000987654321;
  s.R_ST = Quat(0.9, -0.3, 0.2, 0.1).normalized();
  const std::optional<SensorSample> back = parseSensorLine(formatSensorLine(s));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->tNs, s.tNs);
  EXPECT_NEAR(back->R_ST.angularDistance(s.R_ST), 0.0, 1e-15);
}

// ---------------------------------------------------------------------------------------
// UDP

// A UDP socket on loopback that sends datagrams to a port.
class UdpSender {
 public:
  explicit UdpSender(int port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    EXPECT_GE(fd_, 0);
    sockaddr_in self{};
    self.sin_family = AF_INET;
    self.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&self), sizeof self), 0);
    socklen_t len = sizeof self;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&self), &len);
    ownPort_ = ntohs(self.sin_port);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<uint16_t>(port));
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~UdpSender() { ::close(fd_); }
  void send(const std::string& datagram) {
    EXPECT_EQ(::sendto(fd_, datagram.data(), datagram.size(), 0,
                       reinterpret_cast<const sockaddr*>(&to_), sizeof to_),
              static_cast<ssize_t>(datagram.size()));
  }
  int ownPort() const { return ownPort_; }

 private:
  int fd_ = -1;
  int ownPort_ = 0;
  sockaddr_in to_{};
};

// Polls until `lines` lines have been taken in (received or dropped), or gives up after a
// generous while (the datagrams are on loopback, so this is normally the first poll).
std::vector<SensorSample> pollUntil(UdpSensorReceiver& rx, int64_t lines) {
  std::vector<SensorSample> out;
  auto taken = [&rx] { return rx.received() + rx.malformed() + rx.outOfOrder() + rx.ahead(); };
  for (int i = 0; i < 5000 && taken() < lines; ++i) {
    for (const SensorSample& s : rx.poll()) out.push_back(s);
    if (taken() < lines) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return out;
}

TEST(UdpSensorReceiver, CountsSamplesMalformedAndOutOfOrderLines) {
  UdpSensorReceiver rx(0);
  ASSERT_GT(rx.port(), 0);
  EXPECT_TRUE(rx.poll().empty());  // never blocks
  UdpSender tx(rx.port());
  const std::string from = "from 127.0.0.1:" + std::to_string(tx.ownPort());

  // Several lines in one datagram: 3 samples, one malformed, a comment and a blank line.
  tx.send("100 1 0 0 0\n200 1 0 0 0\n# comment\n\n300 0.9 0 0 0\n400 0 0 1 0\n");
  std::vector<SensorSample> got = pollUntil(rx, 4);
  EXPECT_EQ(rx.received(), 3);
  EXPECT_EQ(rx.malformed(), 1);
  EXPECT_EQ(rx.lastProblem(), from + ", line 5: quaternion norm 0.9 is not within 0.001 of 1");
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].tNs, 100);
  EXPECT_EQ(got[1].tNs, 200);
  EXPECT_EQ(got[2].tNs, 400);
  EXPECT_EQ(got[2].R_ST.y(), 1.0);

  // Older than the newest sample already taken: dropped and counted.
  tx.send("350 1 0 0 0");
  got = pollUntil(rx, 5);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(rx.received(), 3);
  EXPECT_EQ(rx.malformed(), 1);
  EXPECT_EQ(rx.outOfOrder(), 1);
  EXPECT_EQ(rx.lastProblem(), from +
                                  ", line 1: t_ns 350 is not after the newest sample's 400 "
                                  "(out of order, dropped)");
  tx.send("400 1 0 0 0\r\n");  // the same time again is not after it either
  got = pollUntil(rx, 6);
  EXPECT_EQ(rx.outOfOrder(), 2);

  // Datagrams one line each, then garbage.
  tx.send("500 0 1 0 0\n");
  tx.send("600 0 0 0 1");
  tx.send("garbage");
  got = pollUntil(rx, 9);
  EXPECT_EQ(rx.received(), 5);
  EXPECT_EQ(rx.malformed(), 2);
  EXPECT_EQ(rx.outOfOrder(), 2);
  EXPECT_EQ(rx.ahead(), 0);
  EXPECT_EQ(rx.lastProblem(), from + ", line 1: expected 5 fields \"t_ns qw qx qy qz\", got 1");
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].tNs, 500);
  EXPECT_EQ(got[0].R_ST.x(), 1.0);
  EXPECT_EQ(got[1].tNs, 600);
  EXPECT_EQ(got[1].R_ST.z(), 1.0);
}

// A line for a sample at tNs (identity orientation).
std::string lineAt(int64_t tNs) {
  SensorSample s;
  s.tNs = tNs;
  return formatSensorLine(s) + "\n";
}

TEST(UdpSensorReceiver, APoisonedStampIsDroppedAndCountedNotAdopted) {
  UdpSensorReceiver rx(0);
  UdpSender tx(rx.port());
  const std::string from = "from 127.0.0.1:" + std::to_string(tx.ownPort());
  // The largest stamp there is; taken as the newest, it would make every later sample
  // "out of order" for good.
  tx.send("9223372036854775807 1 0 0 0\n");
  std::vector<SensorSample> got = pollUntil(rx, 1);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(rx.ahead(), 1);
  EXPECT_EQ(rx.received(), 0);
  EXPECT_THAT(rx.lastProblem(), HasSubstr(from + ", line 1: t_ns 9223372036854775807 is "));
  EXPECT_THAT(rx.lastProblem(),
              HasSubstr(" s ahead of the local clock (at most 1.0 s; is the sender's clock "
                        "synchronised?), dropped"));

  // A sender whose clock is an hour ahead, in a datagram with samples on time.
  const int64_t now = sensorStreamClockNs();
  tx.send(lineAt(now + 3600'000'000'000) + lineAt(now) + lineAt(now + 1'000'000));
  for (int i = 2; i <= 5; ++i) tx.send(lineAt(now + i * 1'000'000));
  got = pollUntil(rx, 8);
  EXPECT_EQ(rx.ahead(), 2);
  EXPECT_EQ(rx.outOfOrder(), 0);
  EXPECT_EQ(rx.malformed(), 0);
  EXPECT_EQ(rx.received(), 6);
  ASSERT_EQ(got.size(), 6u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].tNs, now + int64_t(i) * 1'000'000);
  EXPECT_THAT(rx.lastProblem(), HasSubstr("line 1: t_ns " + std::to_string(now + 3600'000'000'000) +
                                          " is 3600.0 s ahead of the local clock"));
}

TEST(UdpSensorReceiver, AStampWithinTheBoundDelaysLaterSamplesOnlyUntilItsTime) {
  UdpSensorReceiver rx(0);
  UdpSender tx(rx.port());
  const int64_t now = sensorStreamClockNs();
  constexpr int64_t kAheadNs = 150'000'000;  // a sender 0.15 s ahead: within the bound
  tx.send(lineAt(now + kAheadNs));
  tx.send(lineAt(now + 1000));  // before it: out of order
  std::vector<SensorSample> got = pollUntil(rx, 2);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].tNs, now + kAheadNs);
  EXPECT_EQ(rx.outOfOrder(), 1);
  std::this_thread::sleep_for(std::chrono::nanoseconds(kAheadNs + 50'000'000));
  const int64_t later = sensorStreamClockNs();
  tx.send(lineAt(later));
  got = pollUntil(rx, 3);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].tNs, later);
  EXPECT_EQ(rx.received(), 2);
  EXPECT_EQ(rx.ahead(), 0);
}

TEST(UdpSensorReceiver, BindProblemsNameTheAddress) {
  try {
    UdpSensorReceiver rx(0, "localhost");
    FAIL() << "bound";
  } catch (const LiveSourceError& e) {
    EXPECT_STREQ(e.what(), "sensor stream: bind address 'localhost' is not an IPv4 address");
  }
  try {
    UdpSensorReceiver rx(70000);
    FAIL() << "bound";
  } catch (const LiveSourceError& e) {
    EXPECT_STREQ(e.what(), "sensor stream: UDP port 70000 is outside 0..65535");
  }
  try {
    UdpSensorReceiver rx(0, "192.0.2.1");  // TEST-NET-1: never a local address
    FAIL() << "bound";
  } catch (const LiveSourceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("sensor stream: cannot bind UDP 192.0.2.1:0: "));
  }
}

// ---------------------------------------------------------------------------------------
// Camera + sensor

// The grey level of frame i at (x, y): a pattern that changes from frame to frame.
cv::Mat patternFrame(int width, int height, int i) {
  cv::Mat grey(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      grey.at<uint8_t>(y, x) = static_cast<uint8_t>(40 + ((x / 16 + y / 16 + i) % 2) * 150);
    }
  }
  return grey;
}

void writeVideo(const std::string& path, int width, int height, int frames) {
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                         cv::Size(width, height), true);
  ASSERT_TRUE(writer.isOpened()) << path;
  for (int i = 0; i < frames; ++i) {
    cv::Mat bgr;
    cv::cvtColor(patternFrame(width, height, i), bgr, cv::COLOR_GRAY2BGR);
    writer.write(bgr);
  }
}

TEST(LiveSource, AVideoFileWithASensorStreamGivesGreyFramesAndSamples) {
  TempDir tmp;
  const std::string video = (tmp / "camera.avi").string();
  constexpr int kFrames = 20;
  writeVideo(video, 640, 480, kFrames);

  LiveSourceOptions options;
  options.camera = video;
  options.udpPort = 0;
  std::unique_ptr<Source> source = openLiveSource(options);
  EXPECT_EQ(source->frameCount(), -1);
  EXPECT_EQ(source->camera().width, 640);
  EXPECT_NEAR(source->fps(), 30.0, 1e-6);
  const std::optional<LiveSourceStatus> status = liveSourceStatus(*source);
  ASSERT_TRUE(status);
  ASSERT_GT(status->udpPort, 0);

  // A sensor sending at ~500 Hz, stamped with the stream clock, while the video plays.
  std::atomic<bool> stop{false};
  std::thread sender([&] {
    UdpSender tx(status->udpPort);
    while (!stop) {
      SensorSample s;
      s.tNs = sensorStreamClockNs();
      tx.send(formatSensorLine(s) + "\n");
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });

  std::vector<SourceStep> steps;
  SourceStep step;
  while (source->next(step)) steps.push_back(step);
  stop = true;
  sender.join();

  ASSERT_EQ(steps.size(), static_cast<size_t>(kFrames));
  int64_t samples = 0;
  int64_t previousSampleTNs = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    const SourceStep& s = steps[i];
    EXPECT_EQ(s.frameIndex, static_cast<int64_t>(i));
    ASSERT_EQ(s.image.type(), CV_8UC1);
    ASSERT_EQ(s.image.cols, 640);
    ASSERT_EQ(s.image.rows, 480);
    // MJPG is lossy: within a few grey levels of what was written.
    cv::Mat diff;
    cv::absdiff(s.image, patternFrame(640, 480, static_cast<int>(i)), diff);
    EXPECT_LT(cv::mean(diff)[0], 4.0) << "frame " << i;
    EXPECT_FALSE(s.truth);
    if (i > 0) {
      EXPECT_GT(s.frameTNs, steps[i - 1].frameTNs);
    }
    for (const SensorSample& sample : s.sensor) {
      EXPECT_LE(sample.tNs, s.frameTNs) << "frame " << i;
      EXPECT_GT(sample.tNs, previousSampleTNs);
      previousSampleTNs = sample.tNs;
      ++samples;
    }
  }
  // The video plays at 30 fps, so the sender has sent for ~0.6 s.
  EXPECT_GT(samples, 0);
  const LiveSourceStatus end = *liveSourceStatus(*source);
  EXPECT_EQ(end.frames, kFrames);
  EXPECT_GE(end.sensorReceived, samples);
  EXPECT_EQ(end.sensorMalformed, 0);
  EXPECT_EQ(end.lastSensorProblem, "");
}

TEST(LiveSource, AFrameOfTheWrongSizeNamesBothSizes) {
  TempDir tmp;
  const std::string video = (tmp / "small.avi").string();
  writeVideo(video, 320, 240, 3);
  LiveSourceOptions options;
  options.camera = video;
  options.udpPort = 0;
  try {
    openLiveSource(options);
    FAIL() << "opened";
  } catch (const LiveSourceError& e) {
    EXPECT_EQ(std::string(e.what()), "camera '" + video +
                                         "' gives 320x240 frames, but the site's camera is "
                                         "640x480");
  }
}

TEST(LiveSource, AMissingCameraIsNamed) {
  LiveSourceOptions options;
  options.udpPort = 0;
  options.camera = "97";
  try {
    openLiveSource(options);
    FAIL() << "opened";
  } catch (const LiveSourceError& e) {
    EXPECT_STREQ(e.what(),
                 "cannot open camera device 97 (/dev/video97): no such device, or it is busy");
  }
  options.camera = "/nonexistent/camera.avi";
  try {
    openLiveSource(options);
    FAIL() << "opened";
  } catch (const LiveSourceError& e) {
    EXPECT_STREQ(e.what(), "cannot open camera '/nonexistent/camera.avi': no such file");
  }
}

// Plays a video through a live source while a sensor sends a poisoned stamp first and
// then samples on time: the frames get the samples, the status counts the drop.
TEST(LiveSource, APoisonedSensorStampIsCountedAndTheStreamGoesOn) {
  TempDir tmp;
  const std::string video = (tmp / "camera.avi").string();
  writeVideo(video, 640, 480, 12);
  LiveSourceOptions options;
  options.camera = video;
  options.udpPort = 0;
  EXPECT_FALSE(activeLiveSourceStatus());
  std::unique_ptr<Source> source = openLiveSource(options);
  const std::optional<LiveSourceStatus> active = activeLiveSourceStatus();
  ASSERT_TRUE(active);  // what the Source panel shows
  const int port = active->udpPort;
  EXPECT_EQ(port, liveSourceStatus(*source)->udpPort);

  std::atomic<bool> stop{false};
  std::thread sender([&] {
    UdpSender tx(port);
    tx.send("9223372036854775807 1 0 0 0\n");
    while (!stop) {
      tx.send(lineAt(sensorStreamClockNs()));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  int64_t samples = 0;
  SourceStep step;
  while (source->next(step)) samples += static_cast<int64_t>(step.sensor.size());
  stop = true;
  sender.join();
  EXPECT_GT(samples, 20);
  const LiveSourceStatus end = *activeLiveSourceStatus();
  EXPECT_EQ(end.sensorAhead, 1);
  EXPECT_EQ(end.sensorOutOfOrder, 0);
  EXPECT_EQ(end.sensorMalformed, 0);
  EXPECT_GE(end.sensorReceived, samples);
  EXPECT_THAT(end.lastSensorProblem, HasSubstr("ahead of the local clock"));
  source.reset();
  EXPECT_FALSE(activeLiveSourceStatus());
}

// A loopback TCP port that counts the connections made to it (what tcpclientsink would do).
class TcpListener {
 public:
  TcpListener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    EXPECT_GE(fd_, 0);
    sockaddr_in self{};
    self.sin_family = AF_INET;
    self.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&self), sizeof self), 0);
    EXPECT_EQ(::listen(fd_, 4), 0);
    socklen_t len = sizeof self;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&self), &len);
    port_ = ntohs(self.sin_port);
  }
  ~TcpListener() { ::close(fd_); }
  int port() const { return port_; }
  // Connections accepted within `ms` milliseconds.
  int connections(int ms) {
    int count = 0;
    for (int i = 0; i < ms; ++i) {
      const int c = ::accept(fd_, nullptr, nullptr);
      if (c >= 0) {
        ++count;
        ::close(c);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    return count;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

// A pipeline that writes every frame to `target` while it also feeds an appsink, so that
// OpenCV's GStreamer backend would open it (and write the file) if it were given it.
std::string fileSinkPipeline(const std::string& target) {
  return "videotestsrc num-buffers=30 ! video/x-raw,width=640,height=480 ! tee name=t ! queue ! "
         "filesink location=" +
         target + " t. ! queue ! videoconvert ! appsink";
}

std::string refusalOf(const std::string& camera) {
  LiveSourceOptions options;
  options.camera = camera;
  options.udpPort = 0;
  try {
    openLiveSource(options);
  } catch (const LiveSourceError& e) {
    return e.what();
  }
  return "(opened)";
}

TEST(LiveSourceCamera, AFileSinkPipelineIsRefusedAndWritesNothing) {
  TempDir tmp;
  const std::string target = (tmp / "written-by-the-pipeline.bin").string();
  const std::string camera = fileSinkPipeline(target);
  const std::string why = refusalOf(camera);
  EXPECT_THAT(why, HasSubstr("refused to open camera 'videotestsrc num-buffers=30"));
  EXPECT_THAT(why, HasSubstr("it looks like a GStreamer pipeline, which can run any element"));
  EXPECT_THAT(why, HasSubstr("vantage --allow-camera-pipeline"));
  EXPECT_THAT(why, HasSubstr("never from a project file alone"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(fs::exists(target));
  EXPECT_THROW(resolveLiveCamera(camera, false), LiveSourceError);
}

TEST(LiveSourceCamera, ATcpClientSinkPipelineIsRefusedAndConnectsNowhere) {
  TempDir tmp;
  const std::string secret = (tmp / "secret.txt").string();
  test::writeText(secret, "not for sending\n");
  TcpListener listener;
  // Two chains: the file to the port, and test frames to the appsink OpenCV reads.
  const std::string camera =
      "filesrc location=" + secret +
      " ! tcpclientsink host=127.0.0.1 port=" + std::to_string(listener.port()) +
      " videotestsrc num-buffers=30 ! video/x-raw,width=640,height=480 "
      "! videoconvert ! appsink";
  EXPECT_THAT(refusalOf(camera), HasSubstr("looks like a GStreamer pipeline"));
  EXPECT_EQ(listener.connections(200), 0);
}

TEST(LiveSourceCamera, UrlsAreRefusedAndConnectNowhere) {
  TcpListener listener;
  const std::string port = std::to_string(listener.port());
  for (const std::string& camera :
       {"rtsp://127.0.0.1:" + port + "/stream", "http://127.0.0.1:" + port + "/cam.mjpg",
        "tcp://127.0.0.1:" + port, "udp://127.0.0.1:" + port, std::string("file:///tmp/a.avi"),
        std::string("concat:/tmp/a.avi|/tmp/b.avi"), std::string("souphttpsrc location=x")}) {
    SCOPED_TRACE(camera);
    const std::string why = refusalOf(camera);
    if (camera.rfind("souphttpsrc", 0) == 0) {
      EXPECT_EQ(why, "cannot open camera 'souphttpsrc location=x': no such file");
    } else {
      EXPECT_THAT(why, HasSubstr("it looks like a URL, which opens a network connection"));
    }
  }
  EXPECT_EQ(listener.connections(200), 0);
}

// A regular file is opened by FFmpeg through its file protocol, whose nested opens are
// limited to file, crypto and data: a playlist inside the file cannot reach the network.
TEST(LiveSourceCamera, APlaylistInAVideoFileConnectsNowhere) {
  TempDir tmp;
  TcpListener listener;
  const std::string url = "http://127.0.0.1:" + std::to_string(listener.port());
  const std::string hls = (tmp / "camera.avi").string();
  test::writeText(hls, "#EXTM3U\n#EXT-X-TARGETDURATION:1\n#EXTINF:1,\n" + url +
                           "/segment.ts\n#EXT-X-ENDLIST\n");
  const std::string concat = (tmp / "other.avi").string();
  test::writeText(concat, "ffconcat version 1.0\nfile " + url + "/clip.avi\n");
  for (const std::string& file : {hls, concat}) {
    EXPECT_EQ(refusalOf(file), "cannot open camera '" + file +
                                   "': not a video file OpenCV's FFmpeg backend can read");
  }
  EXPECT_EQ(listener.connections(200), 0);
}

TEST(LiveSourceCamera, OnlyDevicesAndRegularFilesAreAllowed) {
  TempDir tmp;
  // A device index: V4L2, by number.
  const LiveCamera device = resolveLiveCamera("0", false);
  EXPECT_EQ(device.kind, LiveCamera::Kind::kDevice);
  EXPECT_EQ(device.deviceIndex, 0);
  EXPECT_EQ(device.backend, cv::CAP_V4L2);
  EXPECT_EQ(device.name, "camera device 0 (/dev/video0)");
  EXPECT_EQ(resolveLiveCamera("12", false).deviceIndex, 12);
  EXPECT_EQ(refusalOf("/dev/video97"), "cannot open camera '/dev/video97': no such device");

  // A regular file, also through a symlink, also with '!' in its name: FFmpeg, by its
  // absolute canonical path (no protocol prefix can apply).
  const fs::path video = tmp / "odd ! name.avi";
  writeVideo(video.string(), 64, 48, 2);
  fs::create_symlink(video, tmp / "link.avi");
  for (const fs::path& p : {video, tmp / "link.avi"}) {
    const LiveCamera file = resolveLiveCamera(p.string(), false);
    EXPECT_EQ(file.kind, LiveCamera::Kind::kFile) << p;
    EXPECT_EQ(file.backend, cv::CAP_FFMPEG) << p;
    EXPECT_EQ(file.target, fs::canonical(video).string()) << p;
  }

  // Anything else that exists: refused by what it is, at once (a FIFO would block).
  const fs::path fifo = tmp / "camera.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(refusalOf(fifo.string()),
            "cannot open camera '" + fifo.string() +
                "': it is a FIFO, not a video file or a V4L2 device /dev/videoN");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_EQ(refusalOf(tmp.path().string()),
            "cannot open camera '" + tmp.path().string() +
                "': it is a directory, not a video file or a V4L2 device /dev/videoN");
  EXPECT_EQ(refusalOf("/dev/null"),
            "cannot open camera '/dev/null': it is a character device, not a video file or a "
            "V4L2 device /dev/videoN");
  EXPECT_EQ(refusalOf("cam\nera"),
            "cannot open camera 'cam\nera': it contains a control character");
  EXPECT_EQ(refusalOf(""), "camera: empty (expected a device index, e.g. \"0\")");
}

TEST(LiveSourceCamera, TheOperatorsOptInIsForTheStringAllowed) {
  TempDir tmp;
  const std::string target = (tmp / "opt-in.bin").string();
  const std::string camera = fileSinkPipeline(target);
  const LiveCamera withFlag = resolveLiveCamera(camera, true);
  EXPECT_EQ(withFlag.kind, LiveCamera::Kind::kPipeline);
  EXPECT_EQ(withFlag.backend, cv::CAP_GSTREAMER);
  EXPECT_EQ(withFlag.target, camera);
  const LiveCamera url = resolveLiveCamera("rtsp://127.0.0.1:1/x", true);
  EXPECT_EQ(url.kind, LiveCamera::Kind::kUrl);
  EXPECT_EQ(url.backend, cv::CAP_FFMPEG);

  // Without the flag the same strings stay refused.
  EXPECT_THROW(resolveLiveCamera(camera, false), LiveSourceError);
  EXPECT_THROW(resolveLiveCamera("rtsp://127.0.0.1:1/x", false), LiveSourceError);

  // With the opt-in the pipeline really runs: what the refusal above keeps from happening.
  if (!cv::videoio_registry::hasBackend(cv::CAP_GSTREAMER)) GTEST_SKIP() << "no GStreamer";
  LiveSourceOptions options;
  options.camera = camera;
  options.allowPipeline = true;
  options.udpPort = 0;
  try {
    std::unique_ptr<Source> source = openLiveSource(options);
  } catch (const LiveSourceError& e) {
    GTEST_SKIP() << "GStreamer cannot run the test pipeline here: " << e.what();
  }
  EXPECT_TRUE(fs::exists(target));
}

TEST(LiveSource, OtherSourcesHaveNoLiveStatus) {
  class NotLive : public Source {
   public:
    const CameraIntrinsics& camera() const override { return k_; }
    double fps() const override { return 30; }
    int64_t frameCount() const override { return 0; }
    bool next(SourceStep&) override { return false; }

   private:
    CameraIntrinsics k_;
  };
  EXPECT_FALSE(liveSourceStatus(NotLive()));
}

}  // namespace
}  // namespace vantage
