#include "core/sim/head_motion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace vantage {
namespace {

constexpr int64_t kNsPerMs = 1000000;
constexpr int64_t kNsPerSec = 1000000000;

TEST(HeadMotion, HoldsTheCalibrationPoseAtTheStart) {
  for (double initial : {0.0, 37.5, -150.0, 180.0}) {
    HeadMotionOptions o;
    o.initialAzimuthDeg = initial;
    const HeadMotion motion(o, 3, 60);
    for (int64_t t = -100 * kNsPerMs; t < 3 * kNsPerSec; t += 7 * kNsPerMs) {
      const Mat3 R = motion.R_VW(t);
      ASSERT_TRUE(R.isApprox(Ry(initial), 1e-12)) << t;
      ASSERT_DOUBLE_EQ(motion.pose(t).azimuthUnwrappedDeg, initial);
    }
    // It moves soon after.
    double moved = 0;
    for (int64_t t = 3 * kNsPerSec; t < 10 * kNsPerSec; t += 100 * kNsPerMs)
      moved = std::max(moved, rotationAngleDeg(motion.R_VW(t), Ry(initial)));
    EXPECT_GT(moved, 5.0);
  }
}

TEST(HeadMotion, AlignmentErrorOffsetsTheHeldPoseWithinItsBound) {
  HeadMotionOptions o;
  o.initialAzimuthDeg = 20;
  o.alignmentErrorDeg = 0.5;
  o.holdSec = 5;
  double largest = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const HeadMotion motion(o, seed, 30);
    const HeadPose p0 = motion.pose(0);
    EXPECT_LE(std::abs(p0.rollDeg), 0.5);
    EXPECT_LE(std::abs(p0.pitchDeg), 0.5);
    EXPECT_LE(std::abs(p0.azimuthUnwrappedDeg - 20), 0.5);
    largest = std::max(largest, rotationAngleDeg(p0.R_VW(), Ry(20)));
    EXPECT_TRUE(motion.R_VW(4900 * kNsPerMs).isApprox(p0.R_VW(), 1e-12));  // held still
  }
  EXPECT_GT(largest, 0.1);
}

TEST(HeadMotion, LooksAllAroundWithinAFewMinutes) {
  HeadMotionOptions o;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const HeadMotion motion(o, seed, 180);
    std::vector<bool> visited(36, false);
    double minPitch = 0, maxPitch = 0, maxRoll = 0;
    for (int64_t t = 0; t <= 180 * kNsPerSec; t += 10 * kNsPerMs) {
      const HeadPose p = motion.pose(t);
      const double a = wrapDeg(p.azimuthUnwrappedDeg) + 180.0;  // (0, 360]
      visited[static_cast<size_t>(std::min(35.0, std::floor(a / 10.0)))] = true;
      minPitch = std::min(minPitch, p.pitchDeg);
      maxPitch = std::max(maxPitch, p.pitchDeg);
      maxRoll = std::max(maxRoll, std::abs(p.rollDeg));
      // The Euler angles of the matrix agree with the pose's (pitch well away from 90).
      const EulerZXY e = toEuler(p.R_VW());
      ASSERT_NEAR(e.pitchDeg, p.pitchDeg, 1e-9);
      ASSERT_NEAR(angleDiffDeg(e.azimuthDeg, p.azimuthUnwrappedDeg), 0.0, 1e-9);
    }
    EXPECT_EQ(std::count(visited.begin(), visited.end(), true), 36) << "seed " << seed;
    EXPECT_GE(minPitch, -o.maxPitchDeg);
    EXPECT_LE(maxPitch, o.maxPitchDeg);
    EXPECT_LT(minPitch, -0.5 * o.maxPitchDeg);  // it does look up and down
    EXPECT_GT(maxPitch, 0.5 * o.maxPitchDeg);
    EXPECT_LE(maxRoll, o.maxRollDeg);
    EXPECT_GT(maxRoll, 0.3 * o.maxRollDeg);
  }
}

TEST(HeadMotion, TurnsBothWaysAtHumanSpeedsSmoothly) {
  const HeadMotionOptions o;
  const HeadMotion motion(o, 5, 600);
  const int64_t dt = 10 * kNsPerMs;
  double maxRate = 0, maxRateChange = 0, turnedLeft = 0, turnedRight = 0;
  double previousRate = 0;
  int movingSteps = 0, steps = 0;
  for (int64_t t = 0; t < 600 * kNsPerSec; t += dt) {
    const double rate = rotationAngleDeg(motion.R_VW(t), motion.R_VW(t + dt)) / 0.01;
    const double da = motion.pose(t + dt).azimuthUnwrappedDeg - motion.pose(t).azimuthUnwrappedDeg;
    (da > 0 ? turnedLeft : turnedRight) += std::abs(da);
    maxRate = std::max(maxRate, rate);
    maxRateChange = std::max(maxRateChange, std::abs(rate - previousRate));
    previousRate = rate;
    movingSteps += rate > o.minSpeedDegPerSec / 2;
    ++steps;
  }
  // Peak speeds are drawn up to maxSpeed; pitch and roll add a little, jitter a few deg/s.
  EXPECT_LE(maxRate, 1.2 * o.maxSpeedDegPerSec + 2 * kPi * 3.0 * o.jitterDeg * std::sqrt(3.0));
  EXPECT_GT(maxRate, 0.8 * o.maxSpeedDegPerSec);
  // Smooth: no jump in speed between 10 ms steps (below 10 deg/s, i.e. 1000 deg/s^2).
  EXPECT_LT(maxRateChange, 10.0);
  // Moving part of the time, still the rest.
  EXPECT_GT(movingSteps, steps / 5);
  EXPECT_LT(movingSteps, steps * 4 / 5);
  EXPECT_GT(turnedLeft, 720.0);
  EXPECT_GT(turnedRight, 720.0);
}

TEST(HeadMotion, IsContinuous) {
  const HeadMotion motion(HeadMotionOptions{}, 6, 60);
  for (int64_t t = 0; t < 60 * kNsPerSec; t += kNsPerMs)
    ASSERT_LT(rotationAngleDeg(motion.R_VW(t), motion.R_VW(t + kNsPerMs)), 0.1) << t;
}

TEST(HeadMotion, SameSeedSameMotionOtherSeedOthers) {
  const HeadMotionOptions o;
  const HeadMotion a(o, 7, 120), b(o, 7, 120), longer(o, 7, 600), other(o, 8, 120);
  int differing = 0, checked = 0;
  for (int64_t t = 3 * kNsPerSec; t < 120 * kNsPerSec; t += 37 * kNsPerMs) {
    EXPECT_EQ(a.R_VW(t), b.R_VW(t));
    EXPECT_EQ(a.R_VW(t), longer.R_VW(t));  // a plan's prefix does not depend on its length
    differing += rotationAngleDeg(a.R_VW(t), other.R_VW(t)) > 1.0;
    ++checked;
  }
  EXPECT_GT(differing, checked / 2);
}

TEST(HeadMotion, KeepsTheLastPoseAfterItsDuration) {
  const HeadMotion motion(HeadMotionOptions{}, 9, 30);
  const Mat3 last = motion.R_VW(60 * kNsPerSec);
  EXPECT_LT(rotationAngleDeg(motion.R_VW(100 * kNsPerSec), last),
            2.0 * HeadMotionOptions{}.jitterDeg * 3);
}

TEST(HeadMotion, CheckAndJson) {
  HeadMotionOptions o;
  EXPECT_EQ(o.check(), "");
  o.maxSpeedDegPerSec = 5;  // below minSpeed
  EXPECT_NE(o.check().find("speed"), std::string::npos);
  EXPECT_THROW(HeadMotion(o, 1, 10), std::invalid_argument);
  o = {};
  o.holdSec = -1;
  EXPECT_NE(o.check().find("holdSec"), std::string::npos);
  o = {};
  o.jitterDeg = 5;  // more than maxRollDeg
  EXPECT_NE(o.check().find("jitterDeg"), std::string::npos);

  o = {};
  o.initialAzimuthDeg = 42;
  o.maxPitchDeg = 20;
  const nlohmann::json j = o;
  HeadMotionOptions back;
  j.get_to(back);
  EXPECT_EQ(nlohmann::json(back), j);
  EXPECT_DOUBLE_EQ(back.initialAzimuthDeg, 42);
  nlohmann::json{{"holdSec", 5}}.get_to(back);
  EXPECT_DOUBLE_EQ(back.holdSec, 5);
  EXPECT_DOUBLE_EQ(back.maxPitchDeg, 20);
  EXPECT_THROW(nlohmann::json({{"hold", 5}}).get_to(back), std::invalid_argument);
  EXPECT_THROW(nlohmann::json({{"holdSec", "long"}}).get_to(back), std::invalid_argument);
}

}  // namespace
}  // namespace vantage
