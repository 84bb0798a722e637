#include "core/runtime/correction_filter.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core/math/rotation.h"

namespace vantage {
namespace {

// A head sweeping back and forth over 200 deg at 30 deg/s with pauses, seen by a sensor
// with a scale-factor error, a drift rate and white noise; landmarks only in view where the
// true azimuth is within landmarkSectorDeg of 0. The filter's frame offsets are measured
// there (the true correction plus the sensor's noise, plus the match noise), as the
// corrector's fit gives them.
struct SyntheticRun {
  double scaleFactor = 0.01;      // sensor turn = (1 + scaleFactor) true turn
  double driftDegPerSec = 0.008;  // sensor minus truth
  double sensorNoiseDeg = 0.05;
  double matchNoiseDeg = 0.02;
  double landmarkSectorDeg = 60.0;
  double fps = 30.0;

  // The true azimuth at t: sweeps 0 -> 200 -> 0 deg, 2 s pauses at each end.
  static double trueAzimuthDeg(double tS) {
    const double sweepS = 200.0 / 30.0, periodS = 2 * (sweepS + 2.0);
    const double p = std::fmod(tS, periodS);
    if (p < 2.0) return 0.0;
    if (p < 2.0 + sweepS) return 30.0 * (p - 2.0);
    if (p < 4.0 + sweepS) return 200.0;
    return 200.0 - 30.0 * (p - 4.0 - sweepS);
  }

  struct Stats {
    double worstEmptyErrorDeg = 0;  // |filter azimuth - true correction| where none is in view
    double lastErrorDeg = 0;
    int rejected = 0;  // frames the gate refused
  };

  // Runs from t = 0 to untilS through the filter, with the statistics from statsFromS on;
  // the true azimuth correction at t is -(scaleFactor * trueAzimuth + drift * t) (the
  // sensor's noise aside).
  Stats run(CorrectionFilter& filter, double untilS, double statsFromS = 0.0) const {
    std::mt19937 rng(1);
    std::normal_distribution<double> sensorNoise(0.0, sensorNoiseDeg),
        matchNoise(0.0, matchNoiseDeg);
    Stats stats;
    double lastSensorDeg = 0.0;
    const int frames = static_cast<int>(untilS * fps);
    for (int k = 0; k < frames; ++k) {
      const double tS = k / fps;
      const double truthDeg = trueAzimuthDeg(tS);
      const double noiseDeg = sensorNoise(rng);
      const double sensorDeg = (1 + scaleFactor) * truthDeg + driftDegPerSec * tS + noiseDeg;
      if (k > 0) filter.predict(1.0 / fps, sensorDeg - lastSensorDeg);
      lastSensorDeg = sensorDeg;
      const double correctionDeg = truthDeg - sensorDeg;  // what this frame needs
      if (std::abs(truthDeg) <= landmarkSectorDeg) {
        const Eigen::Vector3d z(matchNoise(rng), matchNoise(rng), correctionDeg + matchNoise(rng));
        const Eigen::Matrix3d R =
            Eigen::Matrix3d::Identity() * std::pow(degToRad(matchNoiseDeg), 2);
        stats.rejected += !filter.observeOffsets(z, R, 6.0);
      } else if (tS >= statsFromS) {
        // Without a landmark the filter's prediction is all there is: against the smooth
        // part of the correction, the sensor's noise of the moment cannot be predicted.
        const double errorDeg = std::abs(filter.offsetsDeg()(2) - (correctionDeg + noiseDeg));
        stats.worstEmptyErrorDeg = std::max(stats.worstEmptyErrorDeg, errorDeg);
      }
      stats.lastErrorDeg = std::abs(filter.offsetsDeg()(2) - (correctionDeg + noiseDeg));
    }
    return stats;
  }
};

TEST(CorrectionFilter, RecoversTheGainAndTheRate) {
  const SyntheticRun run;
  CorrectionFilter filter;
  EXPECT_EQ(run.run(filter, 120.0).rejected, 0);
  // The gain is minus the scale factor per sensor degree: -0.01 / 1.01.
  EXPECT_NEAR(filter.gain(), -run.scaleFactor / (1 + run.scaleFactor), 0.001);
  EXPECT_LT(filter.gainSigma(), 0.001);
  EXPECT_NEAR(filter.rateDegPerSec(), -run.driftDegPerSec, 0.003);
  EXPECT_LT(std::abs(filter.gain() + 0.0099), 3 * filter.gainSigma() + 1e-4);
}

TEST(CorrectionFilter, CarriesTheAzimuthThroughASectorWithoutLandmarks) {
  const SyntheticRun run;
  CorrectionFilter learning;
  // The first minute's sweeps teach the gain; then every sweep leaves the landmarks.
  const SyntheticRun::Stats with = run.run(learning, 240.0, 60.0);
  // 140 deg beyond the landmarks a 1 % scale factor is 1.4 deg; the gain keeps it within
  // 0.15 deg (the sensor's noise of 0.05 deg included).
  EXPECT_LT(with.worstEmptyErrorDeg, 0.15);
  EXPECT_EQ(with.rejected, 0);

  CorrectionFilterOptions off;
  off.azimuthModel = false;
  CorrectionFilter holding(off);
  const SyntheticRun::Stats without = run.run(holding, 240.0, 60.0);
  EXPECT_GT(without.worstEmptyErrorDeg, 1.0);
  EXPECT_EQ(holding.gain(), 0.0);
}

TEST(CorrectionFilter, TheSensorsNoiseDoesNotBiasTheGain) {
  // The noise of a reading is in the turn and, with the opposite sign, in the frame's
  // correction: taken as part of the state it reads as a gain towards -1.
  SyntheticRun run;
  run.sensorNoiseDeg = 0.1;
  CorrectionFilterOptions modelled;
  modelled.sensorNoiseDeg = run.sensorNoiseDeg;
  CorrectionFilter withNoise(modelled);
  EXPECT_EQ(run.run(withNoise, 120.0).rejected, 0);
  CorrectionFilterOptions unmodelled = modelled;
  unmodelled.sensorNoiseDeg = 0.0;
  CorrectionFilter withoutNoise(unmodelled);
  run.run(withoutNoise, 120.0);
  const double truth = -run.scaleFactor / (1 + run.scaleFactor);
  EXPECT_NEAR(withNoise.gain(), truth, 0.0015);
  EXPECT_GT(std::abs(withoutNoise.gain() - truth), 3 * std::abs(withNoise.gain() - truth));
}

TEST(CorrectionFilter, GatesAMismatchAndKeepsItsState) {
  const SyntheticRun run;
  CorrectionFilter filter;
  // 36 s: the head is back at the landmarks, pausing (a sweep and back takes 17.3 s).
  ASSERT_LE(std::abs(SyntheticRun::trueAzimuthDeg(36.0)), run.landmarkSectorDeg);
  run.run(filter, 36.0);
  const CorrectionFilter::State before = filter.state();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * std::pow(degToRad(0.02), 2);
  double sigmas = 0;
  Eigen::Vector3d z = filter.offsetsDeg();
  z(2) += 1.0;  // a match on the wrong corner: 1 deg off
  EXPECT_FALSE(filter.observeOffsets(z, R, 6.0, &sigmas));
  EXPECT_GT(sigmas, 6.0);
  EXPECT_TRUE(filter.state() == before);
  z(2) -= 0.95;  // 0.05 deg off: within the sensor's noise, taken
  EXPECT_TRUE(filter.observeOffsets(z, R, 6.0, &sigmas));
  EXPECT_LT(sigmas, 6.0);
  // The state moves towards it, but only part of the way: one frame's offsets carry the
  // sensor's noise of that reading (0.05 deg), which the state does not follow.
  const double leftDeg = std::abs(filter.offsetsDeg()(2) - z(2));
  EXPECT_LT(leftDeg, 0.05 - 0.001);
  EXPECT_GT(leftDeg, 0.025);
}

TEST(CorrectionFilter, ResetKeepsWhatItLearntOfTheSensor) {
  const SyntheticRun run;
  CorrectionFilter filter;
  run.run(filter, 60.0);
  const double gain = filter.gain(), rate = filter.rateDegPerSec();
  filter.resetOffsets(Eigen::Vector3d(0.5, -0.5, 2.0));
  EXPECT_DOUBLE_EQ(filter.gain(), gain);
  EXPECT_DOUBLE_EQ(filter.rateDegPerSec(), rate);
  EXPECT_NEAR(filter.offsetsDeg()(2), 2.0, 1e-12);
  EXPECT_NEAR(std::sqrt(filter.offsetCovarianceRad2()(2, 2)), degToRad(1.0), 1e-12);
  EXPECT_EQ(filter.covariance()(CorrectionFilter::kAzimuth, CorrectionFilter::kGain), 0.0);
}

TEST(CorrectionFilter, NoOffsetSigmaGrowsPastTheUnknown) {
  CorrectionFilter filter;
  for (int k = 0; k < 100000; ++k) filter.predict(0.1, 1.0);
  const Eigen::Matrix3d P = filter.offsetCovarianceRad2();
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::sqrt(P(i, i)), degToRad(1.0) * (1 + 1e-9));
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<CorrectionFilter::Covariance>(filter.covariance())
                .eigenvalues()
                .minCoeff(),
            -1e-15);
}

TEST(CorrectionFilterOptions, CheckNamesTheProblem) {
  CorrectionFilterOptions o;
  EXPECT_EQ(o.check(), "");
  o.sensorNoiseDeg = std::nan("");
  EXPECT_NE(o.check().find("sensorNoiseDeg"), std::string::npos);
  o = {};
  o.gainSigma = 0;
  EXPECT_NE(o.check().find("gain"), std::string::npos);
  EXPECT_THROW(CorrectionFilter{o}, std::invalid_argument);
  o.azimuthModel = false;  // the gain's sigma is not used then
  EXPECT_EQ(o.check(), "");
}

}  // namespace
}  // namespace vantage
