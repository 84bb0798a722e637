// The C interface as a foreign caller uses it: a site file on disk, samples and frames as
// plain numbers and pixel buffers, error codes and messages, and never an exception.
#include "core/capi/vantage_runtime.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "core/sim/simulator.h"
#include "core/site/site_file.h"
#include "tests/core/recording_fixture.h"
#include "tests/core/replay/simulated_site_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
using ::testing::HasSubstr;

SimulatorOptions options(double driftDegPerHour, double seconds) {
  SimulatorOptions o;
  o.panorama = test::cityPanorama();
  o.seed = 4;
  o.durationSec = seconds;
  o.head.initialAzimuthDeg = 30.0;
  o.head.holdSec = seconds;
  o.sensor.tiltErrorDeg = 0.0;
  o.sensor.driftDegPerHour = driftDegPerHour;
  return o;
}

// A site file for the simulator's spot, written where a caller would find one.
std::string writeSite(const TempDir& dir, const Simulator& sim) {
  const std::string path = (dir / "spot.site.json").string();
  saveSite(test::siteFor(sim), path);
  return path;
}

TEST(CApi, OpensASiteAndCorrectsAFastDrift) {
  TempDir tmp;
  Simulator sim(options(1800.0, 3.0));
  const std::string site = writeSite(tmp, sim);
  vantage_runtime* rt = nullptr;
  ASSERT_EQ(vantage_runtime_open(site.c_str(), &rt), VANTAGE_OK) << vantage_last_error();
  ASSERT_NE(rt, nullptr);
  EXPECT_STREQ(vantage_last_error(), "");

  SourceStep step;
  Mat3 lastTruth = Mat3::Identity();
  int64_t lastT = 0;
  std::vector<uint8_t> padded;
  while (sim.next(step)) {
    for (const SensorSample& s : step.sensor) {
      const Quat& q = s.R_ST;
      ASSERT_EQ(vantage_runtime_add_sensor_sample(rt, s.tNs, q.w(), q.x(), q.y(), q.z()),
                VANTAGE_OK)
          << vantage_last_error();
    }
    ASSERT_EQ(vantage_runtime_flush(rt), VANTAGE_OK);  // offline: every frame matched
    // Rows 16 bytes longer than the image, as a texture's might be.
    const int w = step.image.cols, h = step.image.rows, stride = w + 16;
    padded.assign(static_cast<size_t>(stride * h), 0xee);
    for (int y = 0; y < h; ++y)
      std::memcpy(&padded[static_cast<size_t>(y * stride)], step.image.ptr(y), w);
    ASSERT_EQ(vantage_runtime_add_frame(rt, padded.data(), w, h, stride, step.frameTNs), VANTAGE_OK)
        << vantage_last_error();
    ASSERT_EQ(vantage_runtime_flush(rt), VANTAGE_OK);
    lastTruth = toMatrix(step.truth->R_VW);
    lastT = step.frameTNs;
  }
  double q[4];
  ASSERT_EQ(vantage_runtime_orientation(rt, lastT, q), VANTAGE_OK) << vantage_last_error();
  EXPECT_GE(q[0], 0.0);
  EXPECT_LT(rotationAngleDeg(toMatrix(Quat(q[0], q[1], q[2], q[3])), lastTruth), 0.05);

  vantage_status status{};
  ASSERT_EQ(vantage_runtime_status(rt, lastT, &status), VANTAGE_OK);
  EXPECT_EQ(status.landmarks_enabled, static_cast<int>(test::siteFor(sim).landmarks.size()));
  EXPECT_GT(status.landmarks_used, 2);
  EXPECT_GE(status.seconds_since_update, 0.0);
  EXPECT_LT(status.seconds_since_update, 0.1);
  EXPECT_GT(status.correction_deg, 1.0);  // 0.5 deg/s for 3 s, undone
  EXPECT_NEAR(std::abs(status.correction_azimuth_deg), status.correction_deg, 0.05);
  EXPECT_EQ(status.frames, sim.frameCount());
  EXPECT_GT(status.updates, sim.frameCount() / 2);
  EXPECT_EQ(status.frames_refused, 0);
  EXPECT_EQ(status.faults, 0u);
  vantage_runtime_close(rt);
}

TEST(CApi, ABadSiteIsACodeAndAMessageNamingTheFile) {
  TempDir tmp;
  vantage_runtime* rt = reinterpret_cast<vantage_runtime*>(&tmp);  // overwritten with NULL
  const std::string missing = (tmp / "nowhere.site.json").string();
  EXPECT_EQ(vantage_runtime_open(missing.c_str(), &rt), VANTAGE_ERROR_SITE);
  EXPECT_EQ(rt, nullptr);
  EXPECT_THAT(vantage_last_error(), HasSubstr(missing));

  const std::string garbage = (tmp / "garbage.site.json").string();
  test::writeText(garbage, "{ not json");
  EXPECT_EQ(vantage_runtime_open(garbage.c_str(), &rt), VANTAGE_ERROR_SITE);
  EXPECT_THAT(vantage_last_error(), HasSubstr(garbage));

  // The demo's site as shipped: valid, but not calibrated yet.
  const std::string demo = std::string(VANTAGE_SOURCE_DIR) + "/projects/demo/site.json";
  EXPECT_EQ(vantage_runtime_open(demo.c_str(), &rt), VANTAGE_ERROR_SITE);
  EXPECT_THAT(vantage_last_error(), HasSubstr("site " + demo + " is not calibrated"));
  EXPECT_EQ(rt, nullptr);

  EXPECT_EQ(vantage_runtime_open(nullptr, &rt), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_STREQ(vantage_last_error(), "vantage_runtime_open: site_path is NULL");
  EXPECT_EQ(vantage_runtime_open(demo.c_str(), nullptr), VANTAGE_ERROR_NULL_ARGUMENT);
}

TEST(CApi, BadInputIsRefusedWithItsReason) {
  TempDir tmp;
  Simulator sim(options(0.0, 1.0));
  const std::string site = writeSite(tmp, sim);
  vantage_runtime* rt = nullptr;
  ASSERT_EQ(vantage_runtime_open(site.c_str(), &rt), VANTAGE_OK) << vantage_last_error();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  double q[4] = {9, 9, 9, 9};
  EXPECT_EQ(vantage_runtime_orientation(rt, 0, q), VANTAGE_ERROR_NO_ORIENTATION);
  EXPECT_THAT(vantage_last_error(), HasSubstr("no sensor sample yet"));
  EXPECT_EQ(q[0], 9);  // untouched

  EXPECT_EQ(vantage_runtime_add_sensor_sample(rt, 1000, nan, 0, 0, 0),
            VANTAGE_ERROR_INVALID_ARGUMENT);
  EXPECT_STREQ(vantage_last_error(), "sensor sample at t_ns 1000: the quaternion is not finite");
  EXPECT_EQ(vantage_runtime_add_sensor_sample(rt, 1000, 1, inf, 0, 0),
            VANTAGE_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(vantage_runtime_add_sensor_sample(rt, 1000, 0, 0, 0, 0),
            VANTAGE_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(vantage_last_error(), HasSubstr("quaternion norm 0 is not within 0.001 of 1"));
  EXPECT_EQ(vantage_runtime_add_sensor_sample(rt, 2000, 1, 0, 0, 0), VANTAGE_OK);
  EXPECT_STREQ(vantage_last_error(), "");
  EXPECT_EQ(vantage_runtime_add_sensor_sample(rt, 2000, 1, 0, 0, 0), VANTAGE_ERROR_OUT_OF_ORDER);
  EXPECT_THAT(vantage_last_error(), HasSubstr("out of order"));
  EXPECT_EQ(vantage_runtime_orientation(rt, 2000, q), VANTAGE_OK);

  std::vector<uint8_t> pixels(640 * 480, 128);
  EXPECT_EQ(vantage_runtime_add_frame(rt, pixels.data(), 320, 240, 320, 3000),
            VANTAGE_ERROR_FRAME_SIZE);
  EXPECT_STREQ(vantage_last_error(), "frame at t_ns 3000 is 320x240, the site's camera is 640x480");
  // A wrong size far beyond the buffer: refused before a pixel is read.
  EXPECT_EQ(vantage_runtime_add_frame(rt, pixels.data(), 100000, 100000, 100000, 3000),
            VANTAGE_ERROR_FRAME_SIZE);
  EXPECT_EQ(vantage_runtime_add_frame(rt, pixels.data(), 640, 480, 600, 3000),
            VANTAGE_ERROR_INVALID_ARGUMENT);
  EXPECT_THAT(vantage_last_error(), HasSubstr("a stride of at least the width"));
  EXPECT_EQ(vantage_runtime_add_frame(rt, pixels.data(), -640, 480, 640, 3000),
            VANTAGE_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(vantage_runtime_add_frame(rt, pixels.data(), 640, 480, 640, 3000), VANTAGE_OK);
  EXPECT_EQ(vantage_runtime_add_frame(rt, pixels.data(), 640, 480, 640, 3000),
            VANTAGE_ERROR_OUT_OF_ORDER);

  vantage_status s{};
  ASSERT_EQ(vantage_runtime_status(rt, 3000, &s), VANTAGE_OK);
  EXPECT_EQ(s.samples, 1);
  EXPECT_EQ(s.samples_refused, 4);
  EXPECT_EQ(s.frames, 1);
  EXPECT_EQ(s.frames_refused, 3);  // a bad stride or size is refused before the runtime sees it
  EXPECT_EQ(s.seconds_since_update, -1.0);
  EXPECT_EQ(s.faults, VANTAGE_FAULT_SENSOR_REJECTED | VANTAGE_FAULT_FRAME_REFUSED);
  ASSERT_EQ(vantage_runtime_status(rt, 5'000'000'000, &s), VANTAGE_OK);
  EXPECT_EQ(s.faults, VANTAGE_FAULT_SENSOR_SILENT | VANTAGE_FAULT_CAMERA_SILENT);
  vantage_runtime_close(rt);
}

TEST(CApi, ANullHandleOrPointerIsACodeNotACrash) {
  double q[4];
  vantage_status s{};
  const uint8_t pixel = 0;
  EXPECT_EQ(vantage_runtime_add_sensor_sample(nullptr, 0, 1, 0, 0, 0), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_STREQ(vantage_last_error(), "vantage_runtime_add_sensor_sample: runtime is NULL");
  EXPECT_EQ(vantage_runtime_add_frame(nullptr, &pixel, 1, 1, 1, 0), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(vantage_runtime_orientation(nullptr, 0, q), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(vantage_runtime_status(nullptr, 0, &s), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(vantage_runtime_flush(nullptr), VANTAGE_ERROR_NULL_ARGUMENT);
  int32_t w = 0, h = 0;
  EXPECT_EQ(vantage_runtime_frame_size(nullptr, &w, &h), VANTAGE_ERROR_NULL_ARGUMENT);
  vantage_runtime_close(nullptr);

  TempDir tmp;
  Simulator sim(options(0.0, 1.0));
  vantage_runtime* rt = nullptr;
  ASSERT_EQ(vantage_runtime_open(writeSite(tmp, sim).c_str(), &rt), VANTAGE_OK);
  EXPECT_EQ(vantage_runtime_add_frame(rt, nullptr, 640, 480, 640, 0), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_STREQ(vantage_last_error(), "vantage_runtime_add_frame: pixels is NULL");
  EXPECT_EQ(vantage_runtime_orientation(rt, 0, nullptr), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(vantage_runtime_status(rt, 0, nullptr), VANTAGE_ERROR_NULL_ARGUMENT);
  EXPECT_EQ(vantage_runtime_frame_size(rt, &w, nullptr), VANTAGE_ERROR_NULL_ARGUMENT);
  ASSERT_EQ(vantage_runtime_frame_size(rt, &w, &h), VANTAGE_OK);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  vantage_runtime_close(rt);
}

TEST(CApi, MessagesBelongToTheCallingThread) {
  EXPECT_EQ(vantage_runtime_flush(nullptr), VANTAGE_ERROR_NULL_ARGUMENT);
  std::thread other([] {
    EXPECT_STREQ(vantage_last_error(), "");
    EXPECT_EQ(vantage_runtime_orientation(nullptr, 0, nullptr), VANTAGE_ERROR_NULL_ARGUMENT);
  });
  other.join();
  EXPECT_STREQ(vantage_last_error(), "vantage_runtime_flush: runtime is NULL");
  EXPECT_STREQ(vantage_runtime_version(), "0.1.0");
}

}  // namespace
}  // namespace vantage
