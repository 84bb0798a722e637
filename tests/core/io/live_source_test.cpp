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

#include "core/io/source_runner.h"
#include "tests/core/io/live_stream_fixture.h"
#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::lineAt;
using test::patternFrame;
using test::TempDir;
using test::UdpSender;
using test::writeVideo;
using ::testing::HasSubstr;

// ---------------------------------------------------------------------------------------
// Camera + sensor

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

// A colour camera (here a colour video file): the grey frame for matching, and its colour
// kept beside it for the tool's view.
TEST(LiveSource, AColourCameraKeepsItsColourBesideTheGreyFrame) {
  TempDir tmp;
  const std::string video = (tmp / "colour.avi").string();
  const cv::Scalar orange(30, 140, 230);  // BGR
  {
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                           cv::Size(64, 48), true);
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 3; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, orange));
  }
  LiveSourceOptions options;
  options.camera = video;
  options.udpPort = 0;
  options.intrinsics = CameraIntrinsics::fromFov(64, 48, 60.0);
  std::unique_ptr<Source> source = openLiveSource(options);
  SourceStep step;
  int frames = 0;
  while (source->next(step)) {
    ASSERT_EQ(step.image.type(), CV_8UC1);
    ASSERT_EQ(step.colour.type(), CV_8UC3);
    ASSERT_EQ(step.colour.size(), step.image.size());
    const cv::Scalar mean = cv::mean(step.colour);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean[k], orange[k], 6.0) << k;  // MJPG's loss
    cv::Mat grey;
    cv::cvtColor(step.colour, grey, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::norm(grey, step.image, cv::NORM_INF), 0);  // the grey is the colour's
    ++frames;
  }
  EXPECT_EQ(frames, 3);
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

// Plays a video through a live source, inside a SourceRunner as the tool runs it, while a
// sensor sends a poisoned stamp first and then samples on time: the frames get the samples,
// and the status the runner publishes (what the Source panel shows) counts the drop.
TEST(LiveSource, APoisonedSensorStampIsCountedAndTheStreamGoesOn) {
  TempDir tmp;
  const std::string video = (tmp / "camera.avi").string();
  writeVideo(video, 640, 480, 12);
  LiveSourceOptions options;
  options.camera = video;
  options.udpPort = 0;
  SourceRunnerOptions runnerOptions;
  runnerOptions.paced = false;  // the live source paces itself
  SourceRunner runner([&] { return openLiveSource(options); }, runnerOptions);
  RunnerFrame frame;
  // The port is known once the source is built, before its first step is taken.
  for (int i = 0; i < 5000 && !runner.ready() && runner.error().empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(runner.ready()) << runner.error();
  const std::optional<LiveSourceStatus> first = runner.liveStatus();
  ASSERT_TRUE(first);
  const int port = first->udpPort;
  ASSERT_GT(port, 0);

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
  while (runner.waitNewest(frame, frame.serial))
    samples += static_cast<int64_t>(frame.sensor.size());
  stop = true;
  sender.join();
  EXPECT_TRUE(runner.finished());
  EXPECT_GT(samples, 20);
  const std::optional<LiveSourceStatus> end = runner.liveStatus();
  ASSERT_TRUE(end);
  EXPECT_EQ(end->frames, 12);
  EXPECT_EQ(end->sensorAhead, 1);
  EXPECT_EQ(end->sensorOutOfOrder, 0);
  EXPECT_EQ(end->sensorMalformed, 0);
  EXPECT_GE(end->sensorReceived, samples);
  EXPECT_THAT(end->lastSensorProblem, HasSubstr("ahead of the local clock"));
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
