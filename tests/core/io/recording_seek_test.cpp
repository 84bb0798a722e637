// A recording replayed as a Source can seek: frame k after a seek carries what frame k
// carries when stepped to (the image and the sensor samples since frame k - 1).
#include <gtest/gtest.h>

#include "core/io/recording.h"
#include "core/sim/simulator.h"
#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

TEST(RecordingSource, SeekGivesTheStepOfSteppingThere) {
  test::TempDir dir;
  SimulatorOptions o;
  cv::Mat pano(128, 256, CV_8UC1);
  cv::randu(pano, 0, 255);
  o.panorama = std::make_shared<const Panorama>(Panorama::fromImage(pano, "noise"));
  o.camera = CameraIntrinsics::fromFov(64, 48, 50.0);
  o.durationSec = 2.0;
  Simulator sim(o);
  {
    RecordingWriter writer((dir / "rec").string(), sim.recordingMeta(FrameStorage::kPngSequence));
    SourceStep step;
    while (sim.next(step)) writer.add(step);
    writer.finish();
  }
  const Recording rec = Recording::open((dir / "rec").string());
  std::unique_ptr<Source> stepped = makeRecordingSource(rec), sought = makeRecordingSource(rec);
  SourceStep a, b;
  for (int i = 0; i <= 37; ++i) ASSERT_TRUE(stepped->next(a));
  ASSERT_TRUE(sought->seek(50));
  ASSERT_TRUE(sought->next(b));
  EXPECT_EQ(b.frameIndex, 50);
  ASSERT_TRUE(sought->seek(37));
  ASSERT_TRUE(sought->next(b));
  EXPECT_EQ(b.frameIndex, 37);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  ASSERT_EQ(a.sensor.size(), b.sensor.size());
  ASSERT_FALSE(a.sensor.empty());
  for (size_t k = 0; k < a.sensor.size(); ++k) EXPECT_EQ(a.sensor[k].tNs, b.sensor[k].tNs);
  ASSERT_TRUE(sought->seek(0));
  ASSERT_TRUE(sought->next(b));
  EXPECT_EQ(b.frameIndex, 0);
  EXPECT_EQ(b.sensor.front().tNs, rec.sensor().front().tNs);
  EXPECT_FALSE(sought->seek(rec.frameCount()));
}

}  // namespace
}  // namespace vantage
