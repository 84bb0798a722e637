// The simulator is prefix-stable: the same seed with a longer duration gives exactly the same
// first frames, sensor samples and truth, so a short recording of a run and a long run of
// the same seed begin alike (scripts/experiment.sh builds a site from the one for the other).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/sim/simulator.h"

namespace vantage {
namespace {

TEST(SimulatorPrefix, LongerRunBeginsExactlyLikeTheShorterOne) {
  SimulatorOptions o;
  o.panoramaPath = std::string(VANTAGE_DATA_DIR) + "/city.exr";
  o.panorama = std::make_shared<const Panorama>(Panorama::load(o.panoramaPath));
  o.camera = CameraIntrinsics::fromFov(160, 120, 51.0);  // small: the content is what counts
  o.seed = 11;
  o.sensor = sensorProfile("mems");  // bias walk, noise, scale, tilt: every random stream
  o.occluders = true;
  o.occluderIntervalSec = 2.0;
  o.exposureDriftPercent = 5.0;
  o.head.alignmentErrorDeg = 1.0;
  o.durationSec = 8.0;
  SimulatorOptions longer = o;
  longer.durationSec = 40.0;
  Simulator a(o), b(longer);
  ASSERT_EQ(a.frameCount(), 240);
  EXPECT_EQ(a.thetaSVDeg(), b.thetaSVDeg());
  EXPECT_EQ(a.thetaTWDeg(), b.thetaTWDeg());

  SourceStep sa, sb;
  int64_t frames = 0, samples = 0;
  while (a.next(sa)) {
    ASSERT_TRUE(b.next(sb));
    ASSERT_EQ(sa.frameTNs, sb.frameTNs);
    ASSERT_EQ(cv::norm(sa.image, sb.image, cv::NORM_INF), 0.0) << "frame " << sa.frameIndex;
    ASSERT_EQ(sa.sensor.size(), sb.sensor.size()) << "frame " << sa.frameIndex;
    for (size_t i = 0; i < sa.sensor.size(); ++i) {
      ASSERT_EQ(sa.sensor[i].tNs, sb.sensor[i].tNs);
      ASSERT_EQ(sa.sensor[i].R_ST.coeffs(), sb.sensor[i].R_ST.coeffs())
          << "frame " << sa.frameIndex << " sample " << i;
    }
    ASSERT_TRUE(sa.truth && sb.truth);
    ASSERT_EQ(sa.truth->R_VW.coeffs(), sb.truth->R_VW.coeffs()) << "frame " << sa.frameIndex;
    ++frames;
    samples += static_cast<int64_t>(sa.sensor.size());
  }
  EXPECT_EQ(frames, 240);
  EXPECT_GT(samples, 1500);
  // The longer run goes on from there: its next frame exists and differs in time.
  ASSERT_TRUE(b.next(sb));
  EXPECT_GT(sb.frameTNs, sa.frameTNs);
}

}  // namespace
}  // namespace vantage
