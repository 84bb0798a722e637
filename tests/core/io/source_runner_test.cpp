// The source runner: frames handed over in order with every sensor sample (also those of
// frames the taker skipped), single steps while paused, seeks, the end of a bounded
// source, and errors from the source kept rather than thrown across threads.
#include "core/io/source_runner.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace vantage {
namespace {

// Frame i at i * 100 ms with two sensor samples per frame; can seek.
class CountingSource : public Source {
 public:
  explicit CountingSource(int64_t frames, int64_t failAt = -1) : frames_(frames), failAt_(failAt) {}
  const CameraIntrinsics& camera() const override { return camera_; }
  double fps() const override { return 10.0; }
  int64_t frameCount() const override { return frames_; }
  bool next(SourceStep& step) override {
    if (next_ >= frames_) return false;
    if (next_ == failAt_) throw std::runtime_error("frame " + std::to_string(next_) + " is bad");
    step.frameIndex = next_;
    step.frameTNs = next_ * 100'000'000;
    step.image = cv::Mat(4, 4, CV_8UC1, cv::Scalar(static_cast<double>(next_ % 256)));
    step.sensor = {{step.frameTNs - 50'000'000, Quat::Identity()},
                   {step.frameTNs, Quat::Identity()}};
    ++next_;
    return true;
  }
  bool seek(int64_t index) override {
    if (index < 0 || index >= frames_) return false;
    next_ = index;
    return true;
  }

 private:
  CameraIntrinsics camera_ = CameraIntrinsics::paperCamera();
  int64_t frames_, failAt_, next_ = 0;
};

SourceRunnerOptions paused() {
  SourceRunnerOptions o;
  o.startPaused = true;
  return o;
}

TEST(SourceRunner, StepsWhilePausedAndSeeks) {
  SourceRunner runner([] { return std::make_unique<CountingSource>(100); }, paused());
  RunnerFrame f;
  for (int64_t i = 0; i < 3; ++i) {
    runner.step();
    ASSERT_TRUE(runner.waitNewest(f, f.serial));
    EXPECT_EQ(f.step.frameIndex, i);
    EXPECT_EQ(f.step.image.at<uint8_t>(0, 0), i);
    EXPECT_EQ(f.sensor.size(), 2u);
  }
  EXPECT_TRUE(runner.ready());
  EXPECT_EQ(runner.frameCount(), 100);
  EXPECT_FALSE(runner.takeNewest(f));  // nothing new while paused
  runner.seek(42);                     // shows the frame sought, stays paused
  ASSERT_TRUE(runner.waitNewest(f, f.serial));
  EXPECT_EQ(f.step.frameIndex, 42);
  EXPECT_TRUE(runner.paused());
  runner.seek(7);
  ASSERT_TRUE(runner.waitNewest(f, f.serial));
  EXPECT_EQ(f.step.frameIndex, 7);
}

TEST(SourceRunner, HandsOverTheNewestFrameWithEverySensorSample) {
  SourceRunnerOptions o;
  o.paced = false;  // as fast as the source goes: the taker falls behind
  SourceRunner runner([] { return std::make_unique<CountingSource>(500); }, o);
  RunnerFrame f;
  size_t samples = 0;
  int64_t last = -1;
  uint64_t takes = 0;
  while (runner.waitNewest(f, f.serial)) {
    EXPECT_GT(f.step.frameIndex, last);
    last = f.step.frameIndex;
    samples += f.sensor.size();
    ++takes;
  }
  while (runner.takeNewest(f)) {
    last = f.step.frameIndex;
    samples += f.sensor.size();
  }
  EXPECT_TRUE(runner.finished());
  EXPECT_EQ(last, 499);
  EXPECT_EQ(samples, 1000u);  // none lost, however many frames were skipped
  EXPECT_GE(takes, 1u);
}

TEST(SourceRunner, KeepsTheSourcesErrors) {
  SourceRunner failing([] { return std::make_unique<CountingSource>(10, 3); },
                       SourceRunnerOptions{});
  RunnerFrame f;
  while (failing.waitNewest(f, f.serial)) {
  }
  EXPECT_EQ(failing.error(), "frame 3 is bad");
  SourceRunner unbuildable(
      []() -> std::unique_ptr<Source> { throw std::runtime_error("no camera"); });
  EXPECT_FALSE(unbuildable.waitNewest(f, 0));
  EXPECT_EQ(unbuildable.error(), "no camera");
  EXPECT_FALSE(unbuildable.ready());
}

TEST(SourceRunner, OnlyALiveSourceHasALiveStatus) {
  SourceRunner runner([] { return std::make_unique<CountingSource>(3); });
  RunnerFrame f;
  while (runner.waitNewest(f, f.serial)) {
  }
  EXPECT_TRUE(runner.finished());
  EXPECT_FALSE(runner.liveStatus());
}

}  // namespace
}  // namespace vantage
