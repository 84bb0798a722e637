// The calibration assistant recovers a known mounting from synthetic correspondences.
#include "core/calibration/calibration_assistant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/core/test_random.h"

namespace vantage {
namespace {

// The true mounting of the synthetic sensor.
constexpr double kPhiSV = 1.2, kPsiSV = -0.8, kThetaSV = 2.3, kThetaTW = 40.0;
constexpr double kThetaVW0 = 30.0;

Mat3 trueR_VS() { return fromEuler(kPhiSV, kPsiSV, kThetaSV).transpose(); }

struct Scene {
  CameraIntrinsics camera = CameraIntrinsics::paperCamera();
  std::vector<CalibrationObservation> observations;
  int outliers = 0;
};

struct SceneOptions {
  double maxPitchDeg = 15.0;
  double maxRollDeg = 3.0;
  int views = 40;
  int points = 30;
  bool knownDirections = true;
  double noisePx = 0.3;
  int grossOutliers = 6;
  unsigned seed = 7;
  // The sensor's roll and pitch error, growing linearly from 0 at the first view; views
  // are one second apart.
  double rollDriftDegPerSec = 0.0, pitchDriftDegPerSec = 0.0;
};

// Views around the alignment azimuth with random pitch and roll, and distant points spread
// over the scene in front of them; each point is seen wherever it projects into the image.
Scene makeScene(const SceneOptions& o) {
  test::Random rnd(o.seed);
  Scene s;
  const PinholeCamera camera(s.camera);
  std::vector<Vec3> directions;
  for (int j = 0; j < o.points; ++j) {
    const double az = kThetaVW0 + rnd.uniform(-45, 45), el = rnd.uniform(-12, 12);
    // The C0 direction at azimuth az (left positive) and elevation el: -z turned by az.
    directions.push_back(Vec3(-std::sin(degToRad(az)) * std::cos(degToRad(el)),
                              std::sin(degToRad(el)),
                              -std::cos(degToRad(az)) * std::cos(degToRad(el))));
  }
  std::normal_distribution<double> noise(0.0, o.noisePx);
  for (int v = 0; v < o.views; ++v) {
    const Mat3 R_VW =
        fromEuler(rnd.uniform(-o.maxRollDeg, o.maxRollDeg),
                  rnd.uniform(-o.maxPitchDeg, o.maxPitchDeg), kThetaVW0 + rnd.uniform(-30, 30));
    const double tS = v;
    EulerZXY reading = toEuler(sensorReading(trueR_VS(), kThetaTW, R_VW));
    reading.rollDeg += o.rollDriftDegPerSec * tS;  // where the sensor model adds its tilt error
    reading.pitchDeg += o.pitchDriftDegPerSec * tS;
    const Mat3 R_ST = fromEuler(reading);
    for (int j = 0; j < o.points; ++j) {
      const Projection p = camera.project(R_VW * directions[j]);
      if (!p.inImage()) continue;
      CalibrationObservation ob;
      ob.R_ST = R_ST;
      ob.pixel = p.pixel + Vec2(noise(rnd.engine()), noise(rnd.engine()));
      ob.pointId = 100 + j;
      ob.tNs = static_cast<int64_t>(tS * 1e9);
      if (o.knownDirections) ob.directionW = directions[j];
      s.observations.push_back(ob);
    }
  }
  // Mismatches: a few observations tens of pixels off.
  for (int i = 0; i < o.grossOutliers; ++i) {
    CalibrationObservation& ob =
        s.observations[(static_cast<size_t>(i) * 7919 + 13) % s.observations.size()];
    ob.pixel += Vec2(rnd.uniform(25, 80), rnd.uniform(-60, 60));
    ++s.outliers;
  }
  return s;
}

// The operator's calibration (paper 5.2) with theta_SV not tuned yet; alignment error
// optional (the camera was at R_VW0 while the operator believed it at Ry(thetaVW0)).
SensorCalibration operatorCalibration(const Mat3& R_VW0 = Ry(kThetaVW0)) {
  return SensorCalibration::fromAlignment(kThetaVW0, sensorReading(trueR_VS(), kThetaTW, R_VW0),
                                          0.0);
}

TEST(CalibrationAssistantTest, ThetaSVFromKnownDirectionsKeepsTheAlignedViewExact) {
  const Scene s = makeScene({});
  const SensorCalibration initial = operatorCalibration();
  const CalibrationFit fit =
      fitCalibration(s.camera, initial, s.observations, CalibrationRefinement::kThetaSV);
  ASSERT_TRUE(fit.ok) << fit.why;
  EXPECT_NEAR(fit.calibration.thetaSVDeg, kThetaSV, 0.05);
  EXPECT_NEAR(fit.calibration.thetaTWDeg, kThetaTW, 0.05);
  // Eq. (11): the view at the alignment's sensor reading is still exactly R_VW^0.
  const Mat3 R_ST0 = sensorReading(trueR_VS(), kThetaTW, Ry(kThetaVW0));
  EXPECT_LT(rotationAngleDeg(fit.calibration.viewFromSensor(R_ST0), Ry(kThetaVW0)), 1e-9);
  EXPECT_NEAR(fit.calibration.phiSVDeg, initial.phiSVDeg, 1e-12);
  EXPECT_NEAR(fit.calibration.psiSVDeg, initial.psiSVDeg, 1e-12);

  // A wrong theta_SV shows as a roll error of about thetaSV x pitch and a pitch error of
  // thetaSV x roll (pixels at the image edges); the fit leaves the noise.
  EXPECT_GT(fit.rmsBeforePx, 1.0);
  EXPECT_LT(fit.rmsAfterPx, 0.5);
  EXPECT_LT(fit.rmsAfterDeg, 0.05);
  EXPECT_GT(fit.thetaSVStdDeg, 0.0);
  EXPECT_LT(fit.thetaSVStdDeg, 0.03);
  EXPECT_GE(fit.outliers, s.outliers);
  EXPECT_LT(fit.outliers, s.outliers + 5);
  EXPECT_EQ(fit.points, 30);
}

TEST(CalibrationAssistantTest, FullRefinementRecoversTheMountingDespiteAnAlignmentError) {
  const Scene s = makeScene({});
  // The operator's view was off by a few tenths of a degree: pitch and roll of R_SV
  // absorbed it.
  const SensorCalibration initial = operatorCalibration(fromEuler(0.3, -0.4, kThetaVW0 + 0.5));
  ASSERT_GT(std::abs(initial.psiSVDeg - kPsiSV), 0.2);
  const CalibrationFit fit =
      fitCalibration(s.camera, initial, s.observations, CalibrationRefinement::kFull);
  ASSERT_TRUE(fit.ok) << fit.why;
  EXPECT_NEAR(fit.calibration.phiSVDeg, kPhiSV, 0.05);
  EXPECT_NEAR(fit.calibration.psiSVDeg, kPsiSV, 0.05);
  EXPECT_NEAR(fit.calibration.thetaSVDeg, kThetaSV, 0.05);
  EXPECT_NEAR(fit.calibration.thetaTWDeg, kThetaTW, 0.05);
  EXPECT_LT(rotationAngleDeg(fit.calibration.R_VS(), trueR_VS()), 0.05);
  EXPECT_LT(fit.rmsAfterPx, 0.5);
}

TEST(CalibrationAssistantTest, ThetaSVFromLandmarksOfUnknownDirection) {
  SceneOptions o;
  o.knownDirections = false;
  o.seed = 11;
  const Scene s = makeScene(o);
  const CalibrationFit fit = fitCalibration(s.camera, operatorCalibration(), s.observations,
                                            CalibrationRefinement::kThetaSV);
  ASSERT_TRUE(fit.ok) << fit.why;
  EXPECT_NEAR(fit.calibration.thetaSVDeg, kThetaSV, 0.05);
  EXPECT_NEAR(fit.calibration.thetaTWDeg, kThetaTW, 0.05);
  EXPECT_LT(fit.rmsAfterPx, 0.5);
  EXPECT_LT(fit.thetaSVStdDeg, 0.05);
  EXPECT_GE(fit.outliers, s.outliers);

  // Full refinement without a known direction: the alignment fixes theta_TW by eq. (11).
  const CalibrationFit full =
      fitCalibration(s.camera, operatorCalibration(), s.observations, CalibrationRefinement::kFull);
  ASSERT_TRUE(full.ok) << full.why;
  EXPECT_NEAR(full.calibration.thetaSVDeg, kThetaSV, 0.1);
  EXPECT_LT(rotationAngleDeg(full.calibration.R_VS(), trueR_VS()), 0.1);
}

TEST(CalibrationAssistantTest, TiltErrorDriftIsFittedAlongsideThetaSV) {
  SceneOptions o;
  o.knownDirections = false;
  o.seed = 23;
  o.views = 60;
  o.rollDriftDegPerSec = 0.012;  // 0.7 deg over the minute
  o.pitchDriftDegPerSec = -0.01;
  const Scene s = makeScene(o);
  // Without the drift model the changing tilt is read as theta_SV.
  const CalibrationFit plain = fitCalibration(s.camera, operatorCalibration(), s.observations,
                                              CalibrationRefinement::kThetaSV);
  ASSERT_TRUE(plain.ok) << plain.why;
  EXPECT_GT(std::abs(plain.calibration.thetaSVDeg - kThetaSV), 0.3);

  TiltDriftModel drift;  // zero at the first view, where the calibration was aligned
  const CalibrationFit fit = fitCalibration(s.camera, operatorCalibration(), s.observations,
                                            CalibrationRefinement::kThetaSV, drift);
  ASSERT_TRUE(fit.ok) << fit.why;
  EXPECT_NEAR(fit.calibration.thetaSVDeg, kThetaSV, 0.1);
  EXPECT_EQ(fit.tiltKnots, 6);  // 10, 20, .., 60 s
  EXPECT_NEAR(fit.largestTiltDriftDeg, 0.012 * 59, 0.15);
  EXPECT_LT(fit.rmsAfterPx, 0.5);

  // Without a drift in the data the model keeps theta_SV where the plain fit finds it.
  o.rollDriftDegPerSec = o.pitchDriftDegPerSec = 0.0;
  const Scene level = makeScene(o);
  const CalibrationFit still =
      fitCalibration(level.camera, operatorCalibration(), level.observations,
                     CalibrationRefinement::kThetaSV, drift);
  ASSERT_TRUE(still.ok) << still.why;
  EXPECT_NEAR(still.calibration.thetaSVDeg, kThetaSV, 0.1);

  drift.knotSpacingSec = 0.0;
  const CalibrationFit bad = fitCalibration(s.camera, operatorCalibration(), s.observations,
                                            CalibrationRefinement::kThetaSV, drift);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.why.find("knot spacing"), std::string::npos) << bad.why;
}

TEST(CalibrationAssistantTest, LevelViewsAreRefusedAsNotObservable) {
  SceneOptions o;
  o.maxPitchDeg = 0.0;
  o.maxRollDeg = 0.0;
  o.knownDirections = false;
  const Scene s = makeScene(o);
  const CalibrationFit fit = fitCalibration(s.camera, operatorCalibration(), s.observations,
                                            CalibrationRefinement::kThetaSV);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("not observable"), std::string::npos) << fit.why;
  EXPECT_EQ(fit.calibration.thetaSVDeg, 0.0);  // the initial one

  // One orientation for everything: the same.
  std::vector<CalibrationObservation> one = makeScene({}).observations;
  for (CalibrationObservation& ob : one) ob.R_ST = one.front().R_ST;
  for (CalibrationObservation& ob : one) ob.directionW.reset();
  const CalibrationFit single =
      fitCalibration(s.camera, operatorCalibration(), one, CalibrationRefinement::kThetaSV);
  EXPECT_FALSE(single.ok);
  EXPECT_NE(single.why.find("not observable"), std::string::npos) << single.why;
}

TEST(CalibrationAssistantTest, BadInputIsRefusedClearly) {
  const Scene s = makeScene({});
  std::vector<CalibrationObservation> obs = s.observations;
  obs[5].pixel.x() = std::numeric_limits<double>::quiet_NaN();
  CalibrationFit fit =
      fitCalibration(s.camera, operatorCalibration(), obs, CalibrationRefinement::kThetaSV);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("observation 5"), std::string::npos) << fit.why;
  EXPECT_NE(fit.why.find("not finite"), std::string::npos) << fit.why;

  obs = s.observations;
  obs[3].R_ST(1, 1) = std::numeric_limits<double>::infinity();
  fit = fitCalibration(s.camera, operatorCalibration(), obs, CalibrationRefinement::kFull);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("R_ST"), std::string::npos) << fit.why;

  SensorCalibration nanCalibration = operatorCalibration();
  nanCalibration.thetaTWDeg = std::nan("");
  fit = fitCalibration(s.camera, nanCalibration, s.observations, CalibrationRefinement::kThetaSV);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("non-finite"), std::string::npos) << fit.why;

  // Too few: three observations, and landmarks seen only once each.
  obs.assign(s.observations.begin(), s.observations.begin() + 3);
  fit = fitCalibration(s.camera, operatorCalibration(), obs, CalibrationRefinement::kThetaSV);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("too few"), std::string::npos) << fit.why;
  obs = s.observations;
  for (size_t k = 0; k < obs.size(); ++k) {
    obs[k].pointId = static_cast<int>(k);
    obs[k].directionW.reset();
  }
  fit = fitCalibration(s.camera, operatorCalibration(), obs, CalibrationRefinement::kThetaSV);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("too few"), std::string::npos) << fit.why;
}

}  // namespace
}  // namespace vantage
