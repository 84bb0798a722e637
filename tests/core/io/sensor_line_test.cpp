#include "core/io/sensor_line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/math/rotation.h"

namespace vantage {
namespace {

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
// Layouts

TEST(SensorLineLayout, NamesReadBack) {
  for (const char* name : {"quat-wxyz", "quat-xyzw", "euler-deg:zxy", "euler-deg:zyx",
                           "euler-deg:xyz", "euler-deg:yxz"}) {
    std::string why;
    const std::optional<SensorLineLayout> layout = parseSensorLineLayout(name, &why);
    ASSERT_TRUE(layout) << name << ": " << why;
    EXPECT_EQ(layout->name(), name);
  }
  EXPECT_EQ(SensorLineLayout{}.name(), "quat-wxyz");
  EXPECT_EQ(parseSensorLineLayout("euler-deg:zxy")->fieldsText(), "t_ns z_deg x_deg y_deg");
  EXPECT_EQ(parseSensorLineLayout("quat-xyzw")->fieldsText(), "t_ns qx qy qz qw");
}

TEST(SensorLineLayout, RefusesUnknownLayoutsWithTheReason) {
  std::string why;
  EXPECT_FALSE(parseSensorLineLayout("quaternion", &why));
  EXPECT_EQ(why,
            "sensor layout 'quaternion': expected quat-wxyz, quat-xyzw or euler-deg:AXES (e.g. "
            "euler-deg:zxy)");
  for (const char* bad :
       {"euler-deg:", "euler-deg:zxz", "euler-deg:zx", "euler-deg:abc", "euler-deg:zxyy"}) {
    EXPECT_FALSE(parseSensorLineLayout(bad, &why)) << bad;
    EXPECT_NE(why.find("the Euler axes must be x, y and z, each once"), std::string::npos) << why;
  }
}

// One orientation, written in each layout, reads back as the same R_ST.
TEST(SensorLineLayout, EveryLayoutGivesTheSameRotation) {
  const double roll = 12.5, pitch = -7.25, azimuth = 131.0;
  const Quat q = toQuat(fromEuler(roll, pitch, azimuth));  // Rz(roll) Rx(pitch) Ry(azimuth)
  char wxyz[200], xyzw[200], zxy[200], xzy[200];
  std::snprintf(wxyz, sizeof wxyz, "77 %.17g %.17g %.17g %.17g", q.w(), q.x(), q.y(), q.z());
  std::snprintf(xyzw, sizeof xyzw, "77 %.17g %.17g %.17g %.17g", q.x(), q.y(), q.z(), q.w());
  std::snprintf(zxy, sizeof zxy, "77 %.17g %.17g %.17g", roll, pitch, azimuth);
  // Another order, the same rotation: R = Rx(a) Rz(b) Ry(c), angles solved numerically below.
  const Mat3 R = fromEuler(roll, pitch, azimuth);
  // For R = Rx(a) Rz(b) Ry(c) (passive): R(0,1) = sin b, R(2,1) = -sin a cos b,
  // R(1,1) = cos a cos b, R(0,0) = cos b cos c, R(0,2) = -cos b sin c.
  const double b = radToDeg(std::asin(R(0, 1)));
  const double a = radToDeg(std::atan2(-R(2, 1), R(1, 1)));
  const double c = radToDeg(std::atan2(-R(0, 2), R(0, 0)));
  ASSERT_LT(rotationAngleDeg(Rx(a) * Rz(b) * Ry(c), R), 1e-9);
  std::snprintf(xzy, sizeof xzy, "77 %.17g %.17g %.17g", a, b, c);

  const struct {
    const char* layout;
    const char* line;
  } cases[] = {
      {"quat-wxyz", wxyz}, {"quat-xyzw", xyzw}, {"euler-deg:zxy", zxy}, {"euler-deg:xzy", xzy}};
  for (const auto& c2 : cases) {
    std::string why;
    const std::optional<SensorSample> s =
        parseSensorLine(c2.line, *parseSensorLineLayout(c2.layout), &why);
    ASSERT_TRUE(s) << c2.layout << ": " << why;
    EXPECT_EQ(s->tNs, 77);
    EXPECT_LT(rotationAngleDeg(toMatrix(s->R_ST), R), 1e-9) << c2.layout;
  }
}

TEST(SensorLineLayout, RefusalsNameTheLayoutsFields) {
  const SensorLineLayout xyzw = *parseSensorLineLayout("quat-xyzw");
  const SensorLineLayout euler = *parseSensorLineLayout("euler-deg:zxy");
  std::string why;
  EXPECT_FALSE(parseSensorLine("1 0 0 0", xyzw, &why));
  EXPECT_EQ(why, "expected 5 fields \"t_ns qx qy qz qw\", got 4");
  EXPECT_FALSE(parseSensorLine("1 0 0 nan 1", xyzw, &why));
  EXPECT_EQ(why, "qz: not finite ('nan')");
  EXPECT_FALSE(parseSensorLine("1 0 0 0 1", euler, &why));
  EXPECT_EQ(why, "expected 4 fields \"t_ns z_deg x_deg y_deg\", got 5");
  EXPECT_FALSE(parseSensorLine("1 0 abc 0", euler, &why));
  EXPECT_EQ(why, "x_deg: not a number ('abc')");
  EXPECT_FALSE(parseSensorLine("1 0 0 400", euler, &why));
  EXPECT_EQ(why, "y_deg: 400 deg is outside +-360");
  EXPECT_TRUE(parseSensorLine("1 -360 360 0", euler, &why)) << why;
}

}  // namespace
}  // namespace vantage
