// A view's orientation from the circles of traced edges: synthesised from a known
// orientation and a wrong starting one, recovered; with circles alike, the two observed
// axes recovered and the third left; an edge that disagrees left out; none, two that
// disagree and too large a turn refused, with why.
#include "core/vision/view_registration.h"

#include <gtest/gtest.h>

#include <random>

namespace vantage {
namespace {

double angleBetweenDeg(const Mat3& a, const Mat3& b) {
  return radToDeg(Eigen::AngleAxisd(a * b.transpose()).angle());
}

Vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

Mat3 turned(const Mat3& R, const Vec3& axis, double deg) {
  return Eigen::AngleAxisd(degToRad(deg), axis.normalized()).toRotationMatrix() * R;
}

// What a fit through R0 sees of circle `tracedW` when the view is really at R_VW, its
// normal tilted by noiseDeg about a random axis.
CircleObservation seenThrough(const Mat3& R0, const Mat3& R_VW, const Vec3& tracedW,
                              double noiseDeg, std::mt19937& rng) {
  const Vec3 cameraSees = turned(Mat3::Identity(), randomUnit(rng), noiseDeg) * (R_VW * tracedW);
  return {tracedW, R0.transpose() * cameraSees, 50.0};
}

TEST(ViewRegistration, RecoversTheOrientationFromTheCirclesOfTracedEdges) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 truth = fromEuler(20.0 * (trial % 5) - 40, 3.0 * (trial % 7) - 9, 18.0 * trial);
    const Mat3 R0 = turned(truth, randomUnit(rng), 0.2 + 0.1 * (trial % 8));  // the sensor's
    std::vector<CircleObservation> circles;
    for (int i = 0; i < 3 + trial % 4; ++i)
      circles.push_back(seenThrough(R0, truth, randomUnit(rng), 0.005, rng));
    const ViewRegistration r = registerView(R0, circles);
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_LT(angleBetweenDeg(r.R_VW, truth), 0.01) << trial;
    EXPECT_NEAR(r.correctionDeg, angleBetweenDeg(R0, truth), 0.01);
    EXPECT_LT(r.rmsDeg, 0.02);
    EXPECT_EQ(r.circles, static_cast<int>(circles.size()));
  }
}

TEST(ViewRegistration, TwoCrossingEdgesAreEnoughAndExact) {
  const Mat3 truth = fromEuler(2, -5, 40);
  const Mat3 R0 = turned(truth, Vec3(1, 2, 3), 1.5);
  std::mt19937 rng(1);
  const ViewRegistration r =
      registerView(R0, {seenThrough(R0, truth, Vec3::UnitX(), 0, rng),
                        seenThrough(R0, truth, Vec3(0.2, 1, 0).normalized(), 0, rng)});
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_LT(angleBetweenDeg(r.R_VW, truth), 1e-9);
}

TEST(ViewRegistration, CirclesAlikeCorrectTheTwoAxesTheyObserve) {
  const Mat3 truth = fromEuler(1, 6, 120);
  std::mt19937 rng(5);
  // Two roof lines 5 deg apart and one alone: their normals near the camera's up.
  const Vec3 roofW = truth.transpose() * Vec3(0.02, 1, 0.05).normalized();
  const Vec3 otherRoofW = Eigen::AngleAxisd(degToRad(5), truth.transpose() * Vec3::UnitX()) * roofW;
  const Vec3 normalInCamera = truth * roofW;
  // The sensor off about an axis across the normal: both axes it turns are observed.
  const Vec3 across = normalInCamera.cross(Vec3(0.3, 0.1, 1)).normalized();
  for (const std::vector<Vec3>& edges :
       {std::vector<Vec3>{roofW}, std::vector<Vec3>{roofW, otherRoofW}}) {
    const Mat3 R0 = turned(truth, across, 0.5);
    std::vector<CircleObservation> circles;
    for (const Vec3& n : edges) circles.push_back(seenThrough(R0, truth, n, 0, rng));
    const ViewRegistration r = registerView(R0, circles);
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_EQ(r.axes, 2);
    EXPECT_LT(angleBetweenDeg(r.R_VW, truth), edges.size() == 1 ? 1e-9 : 0.03);
    // Off about the normal itself: nothing seen says so, the sensor's stands.
    const Mat3 R0about = turned(truth, normalInCamera, 0.5);
    circles.clear();
    for (const Vec3& n : edges) circles.push_back(seenThrough(R0about, truth, n, 0, rng));
    const ViewRegistration about = registerView(R0about, circles);
    ASSERT_TRUE(about.ok) << about.why;
    EXPECT_LT(about.correctionDeg, 0.03);
  }
}

TEST(ViewRegistration, RefusesWhatDoesNotDetermineOrAgreeOnAView) {
  const Mat3 truth = fromEuler(0, 4, -70);
  const Mat3 R0 = turned(truth, Vec3(0, 1, 0.3), 0.4);
  std::mt19937 rng(7);
  auto refused = [&](const std::vector<CircleObservation>& circles, const std::string& why) {
    const ViewRegistration r = registerView(R0, circles);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.why.find(why), std::string::npos) << r.why;
    EXPECT_LT(angleBetweenDeg(r.R_VW, R0), 1e-12);  // the starting orientation stands
  };
  refused({}, "no traced edge seen");
  // One edge fitted to something else, 1 deg off: left out, the other two register.
  std::vector<CircleObservation> circles;
  for (int axis = 0; axis < 3; ++axis)
    circles.push_back(seenThrough(R0, truth, Mat3::Identity().col(axis), 0, rng));
  circles[1].seenW = turned(Mat3::Identity(), Vec3::UnitZ(), 1.0) * circles[1].seenW;
  const ViewRegistration without = registerView(R0, circles);
  ASSERT_TRUE(without.ok) << without.why;
  EXPECT_EQ(without.circles, 2);
  EXPECT_LT(angleBetweenDeg(without.R_VW, truth), 1e-9);
  // Two that disagree: nothing says which is right.
  circles.erase(circles.begin() + 2);
  refused(circles, "disagree");
  // A sensor 5 deg off is not believed to be corrected by a few edges.
  const Mat3 farOff = turned(truth, Vec3::UnitY(), 5.0);
  std::vector<CircleObservation> far;
  for (int axis = 0; axis < 3; ++axis)
    far.push_back(seenThrough(farOff, truth, Mat3::Identity().col(axis), 0, rng));
  const ViewRegistration r = registerView(farOff, far);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.why.find("not believed"), std::string::npos) << r.why;
  EXPECT_NEAR(r.correctionDeg, 5.0, 1e-6);
}

}  // namespace
}  // namespace vantage
