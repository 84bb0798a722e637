#include "core/field/pose_line.h"

#include <gtest/gtest.h>

#include "core/field/field_faults.h"

namespace vantage {
namespace {

TEST(PoseLine, ReadsWhatItWrites) {
  PoseLine p;
  p.tNs = 1797156594234007993;
  p.R_VW = Quat(-0.5551, 0.0073, -0.8312, -0.0262).normalized();  // written with w >= 0
  p.sensorTNs = 1797156594233912000;
  p.landmarksUsed = 4;
  p.sinceUpdateSec = 0.031;
  p.correctionDeg = 0.4125;
  p.faults = kFaultCameraSilent | kFaultSensorRejected;
  const std::string line = formatPoseLine(p);
  EXPECT_EQ(line,
            "1797156594234007993 0.5551640752 -0.0073008426 0.8312959454 0.0262030243 "
            "1797156594233912000 4 0.031 0.4125 sensor_rejected,camera_silent");
  std::string why;
  const std::optional<PoseLine> back = parsePoseLine(line, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->tNs, p.tNs);
  EXPECT_EQ(back->sensorTNs, p.sensorTNs);
  EXPECT_LT(back->R_VW.angularDistance(p.R_VW), 1e-9);
  EXPECT_EQ(back->landmarksUsed, 4);
  EXPECT_NEAR(*back->sinceUpdateSec, 0.031, 1e-12);
  EXPECT_NEAR(back->correctionDeg, 0.4125, 1e-12);
  EXPECT_EQ(back->faults, p.faults);

  p.sinceUpdateSec.reset();
  p.faults = 0;
  const std::string none = formatPoseLine(p);
  EXPECT_NE(none.find(" -1.000 0.4125 ok"), std::string::npos) << none;
  EXPECT_FALSE(parsePoseLine(none)->sinceUpdateSec);
  EXPECT_EQ(parsePoseLine(none)->faults, 0u);
}

TEST(PoseLine, RefusesWhatIsNotOne) {
  std::string why;
  EXPECT_FALSE(parsePoseLine("1 1 0 0 0", &why));
  EXPECT_EQ(why, "expected 10 fields, got 5");
  EXPECT_FALSE(parsePoseLine("1 1 0 0 0 1 2 0.5 0.1 wobbly", &why));
  EXPECT_EQ(why, "faults: unknown 'wobbly'");
  EXPECT_FALSE(parsePoseLine("1 1 x 0 0 1 2 0.5 0.1 ok", &why));
  EXPECT_EQ(why, "qx: not a number ('x')");
}

TEST(FieldFaults, NamesEveryBit) {
  EXPECT_EQ(faultsText(0), "ok");
  const uint32_t all = kFaultSensorSilent | kFaultSensorRejected | kFaultCameraSilent |
                       kFaultCameraLost | kFaultCameraEnded | kFaultFrameRefused;
  EXPECT_EQ(faultsText(all),
            "sensor_silent,sensor_rejected,camera_silent,camera_lost,camera_ended,frame_refused");
  uint32_t back = 0;
  ASSERT_TRUE(parseFaultsText(faultsText(all), back));
  EXPECT_EQ(back, all);
  EXPECT_FALSE(parseFaultsText("sensor_silent,nope", back));
}

}  // namespace
}  // namespace vantage
