// The check-point rule shared by Replay and LiveVerification: the grid less the points within
// N / 2 px (both axes) of an enabled landmark in view in the true image, and the errors there.
#include "core/replay/check_points.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/vision/landmark.h"
#include "tests/core/test_random.h"

namespace vantage {
namespace {

Landmark landmarkAt(const PinholeCamera& camera, const Mat3& R_VW, const Vec2& px,
                    bool enabled = true) {
  Landmark lm;
  lm.directionC0 = landmarkDirection(camera, px, R_VW);
  lm.enabled = enabled;
  return lm;
}

std::vector<Vec2> without(std::vector<Vec2> grid, std::vector<size_t> indices) {
  std::sort(indices.rbegin(), indices.rend());
  for (size_t i : indices) grid.erase(grid.begin() + static_cast<std::ptrdiff_t>(i));
  return grid;
}

TEST(CheckPoints, LeaveOutGridPointsNearEnabledLandmarksInView) {
  test::Random random(3);
  for (int trial = 0; trial < 20; ++trial) {
    Site site;
    site.camera = CameraIntrinsics::paperCamera();  // 640 x 480: grid cells of 80 px
    site.matcher.templateSizePx = 50;
    const PinholeCamera camera(site.camera);
    const Mat3 R = fromEuler(random.euler(60.0));
    const std::vector<Vec2> grid = checkPointGrid(site.camera, kCheckCols, kCheckRows);
    ASSERT_EQ(grid.size(), 48u);
    site.landmarks = {
        landmarkAt(camera, R, grid[9] + Vec2(24.0, -24.0)),       // within N / 2: out
        landmarkAt(camera, R, grid[20] + Vec2(26.0, 0.0)),        // just beyond in x: kept
        landmarkAt(camera, R, grid[27] + Vec2(3.0, 26.0)),        // just beyond in y: kept
        landmarkAt(camera, R, grid[30] + Vec2(1.0, 2.0), false),  // disabled: kept
        landmarkAt(camera, R, grid[44] + Vec2(-10.0, 20.0)),      // out
    };
    // One behind the camera, straight behind grid point 40, is not in view.
    Landmark behind = landmarkAt(camera, R, grid[40]);
    behind.directionC0 = -behind.directionC0;
    site.landmarks.push_back(behind);

    const CheckPoints checkPoints(site);
    EXPECT_EQ(checkPoints.grid(), grid);
    EXPECT_EQ(checkPoints.at(R), without(grid, {9, 44}));

    // A larger template reaches further: N = 100 takes both neighbours of a landmark halfway
    // between two grid points (40 px from each).
    site.matcher.templateSizePx = 100;
    site.landmarks = {landmarkAt(camera, R, 0.5 * (grid[12] + grid[13]))};
    EXPECT_EQ(CheckPoints(site).at(R), without(grid, {12, 13}));

    // Turned around, the landmark is behind the camera and the whole grid is measured.
    const Mat3 away = Eigen::AngleAxisd(kPi, Vec3::UnitY()).toRotationMatrix() * R;
    EXPECT_EQ(CheckPoints(site).at(away), grid);
  }
}

TEST(CheckPoints, OtherGridsAndEveryPointExcluded) {
  Site site;
  site.camera = CameraIntrinsics::paperCamera();
  const PinholeCamera camera(site.camera);
  const Mat3 R = fromEuler(1.0, -4.0, 33.0);
  site.landmarks = {landmarkAt(camera, R, Vec2(320, 240))};
  EXPECT_EQ(CheckPoints(site, 5, 4).grid(), checkPointGrid(site.camera, 5, 4));
  site.matcher.templateSizePx = 2000;  // the template covers the view
  const FrameErrors e = CheckPoints(site).measure(R, fromEuler(1.0, -4.0, 35.0), {});
  EXPECT_TRUE(e.points.empty());
  EXPECT_EQ(e.uncorrected.meanPx, 0.0);
  EXPECT_EQ(e.corrected.maxPx, 0.0);
}

TEST(CheckPoints, MeasureTheSensorAndTheCorrectedOrientationAtThem) {
  test::Random random(11);
  Site site;
  site.camera = CameraIntrinsics::paperCamera();
  const PinholeCamera camera(site.camera);
  for (int trial = 0; trial < 50; ++trial) {
    const EulerZXY t = random.euler(60.0);
    const Mat3 R_true = fromEuler(t);
    site.landmarks.clear();
    for (int i = 0; i < 5; ++i)
      site.landmarks.push_back(
          landmarkAt(camera, R_true, Vec2(random.uniform(0, 640), random.uniform(0, 480))));
    const CheckPoints checkPoints(site);
    // Drift injected into the sensor, then taken out by the correction.
    DriftCorrection c;
    c.azimuthDeg = random.uniform(-3, 3);
    c.pitchDeg = random.uniform(-1, 1);
    c.rollDeg = random.uniform(-1, 1);
    const Mat3 R_sensor =
        fromEuler(t.rollDeg - c.rollDeg, t.pitchDeg - c.pitchDeg, t.azimuthDeg - c.azimuthDeg);
    const FrameErrors e = checkPoints.measure(R_true, R_sensor, c);
    ASSERT_EQ(e.points, checkPoints.at(R_true));
    EXPECT_GE(e.points.size(), 48u - 5u);
    const RegistrationError u = registrationErrorAt(camera, R_sensor, R_true, e.points);
    EXPECT_EQ(e.uncorrected.meanPx, u.meanPx);
    EXPECT_EQ(e.uncorrected.maxDeg, u.maxDeg);
    EXPECT_EQ(e.corrected.meanPx,
              registrationErrorAt(camera, c.apply(R_sensor), R_true, e.points).meanPx);
    EXPECT_GT(e.uncorrected.meanPx, 0.5);
    EXPECT_LT(e.corrected.maxPx, 1e-6);
  }
}

}  // namespace
}  // namespace vantage
