// The background recording writer: what a live session hands it becomes a recording the
// reader opens, complete, with the sensor's rate measured; a full folder is refused at once.
#include "core/io/background_recording_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
using ::testing::HasSubstr;

RecordingMeta smallMeta(FrameStorage storage) {
  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(64, 48, 60.0);
  meta.fps = 30.0;
  meta.sensorRateHz = 0.0;  // measured
  meta.source = "vantage-run";
  meta.storage = storage;
  return meta;
}

TEST(BackgroundRecordingWriter, WritesARecordingTheReaderOpens) {
  for (const FrameStorage storage : {FrameStorage::kPngSequence, FrameStorage::kMjpgAvi}) {
    TempDir tmp;
    const std::string dir = (tmp / "rec").string();
    {
      BackgroundRecordingWriter writer(dir, smallMeta(storage));
      for (int i = 0; i < 400; ++i) {
        SensorSample s;
        s.tNs = 1'000'000'000 + int64_t(i) * 4'000'000;  // 250 Hz
        writer.addSensor(s);
        if (i % 8 == 0) writer.addFrame(s.tNs, cv::Mat(48, 64, CV_8UC1, cv::Scalar(i % 200)));
      }
      writer.finish();
      const BackgroundRecordingCounts c = writer.counts();
      EXPECT_EQ(c.framesWritten, 50);
      EXPECT_EQ(c.samplesWritten, 400);
      EXPECT_EQ(c.error, "");
    }
    const Recording r = Recording::open(dir);
    EXPECT_TRUE(r.meta().complete);
    EXPECT_EQ(r.meta().source, "vantage-run");
    EXPECT_NEAR(r.meta().sensorRateHz, 250.0, 1e-9);
    EXPECT_EQ(r.frameCount(), 50);
    EXPECT_EQ(r.sensor().size(), 400u);
    EXPECT_NEAR(r.readFrame(49).at<uint8_t>(10, 10), (49 * 8) % 200, 4);
  }
}

TEST(BackgroundRecordingWriter, NothingAddedStillCompletes) {
  TempDir tmp;
  const std::string dir = (tmp / "empty").string();
  BackgroundRecordingWriter writer(dir, smallMeta(FrameStorage::kMjpgAvi));
  writer.finish();
  writer.finish();  // a second call does nothing
  EXPECT_NE(test::readText(tmp / "empty" / "meta.json").find("\"complete\": true"),
            std::string::npos);
}

TEST(BackgroundRecordingWriter, AFolderInUseIsRefusedAtOnce) {
  TempDir tmp;
  test::writeText(tmp / "full" / "something.txt", "mine\n");
  try {
    BackgroundRecordingWriter writer((tmp / "full").string(), smallMeta(FrameStorage::kMjpgAvi));
    FAIL() << "opened";
  } catch (const RecordingError& e) {
    EXPECT_THAT(e.what(), HasSubstr("folder exists and is not empty"));
  }
}

TEST(BackgroundRecordingWriter, AFullQueueLeavesFramesOutNotMemory) {
  TempDir tmp;
  BackgroundRecordingOptions options;
  options.maxQueuedFrames = 2;
  BackgroundRecordingWriter writer((tmp / "rec").string(), smallMeta(FrameStorage::kPngSequence),
                                   options);
  // Faster than PNGs are written: what the queue cannot hold is counted, not kept.
  for (int i = 0; i < 10; ++i) writer.addFrame(1000 + i, cv::Mat(48, 64, CV_8UC1, cv::Scalar(i)));
  writer.finish();
  const BackgroundRecordingCounts c = writer.counts();
  EXPECT_EQ(c.framesWritten + c.framesLeftOut, 10);
  EXPECT_TRUE(Recording::open((tmp / "rec").string()).meta().complete);
}

}  // namespace
}  // namespace vantage
