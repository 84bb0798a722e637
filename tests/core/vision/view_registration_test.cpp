// A view's orientation from the arcs of traced edges seen in it: synthesised from a known
// orientation and a sensor's wrong one, recovered; a turn no arc observes stays the
// sensor's; an arc that disagrees is left out; none, all disagreeing and too large a turn
// refused, with why.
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

// An edge seen from the viewpoint: the arc from `from` over arcDeg of its great circle.
struct Edge {
  Vec3 normalW, fromW, toW;
};

// An edge of arcDeg in view of R_VW, through the view direction turned by a random small
// angle: its circle's normal at a random roll about that direction.
Edge edgeInView(const Mat3& R_VW, double arcDeg, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 lookW = R_VW.transpose() * Vec3(0.3 * u(rng), 0.2 * u(rng), -1.0).normalized();
  const Vec3 normalW = lookW.cross(randomUnit(rng)).normalized();
  const Vec3 along = normalW.cross(lookW).normalized();
  const double half = degToRad(arcDeg / 2);
  return {normalW, std::cos(half) * lookW - std::sin(half) * along,
          std::cos(half) * lookW + std::sin(half) * along};
}

// What a fit through R0 sees of `edge` when the view is at R_VW: the camera sees R_VW d,
// expressed through R0; its normal tilted by noiseDeg about a random axis.
CircleObservation seenThrough(const Mat3& R0, const Mat3& R_VW, const Edge& edge, double noiseDeg,
                              std::mt19937& rng) {
  const Mat3 toSeen = R0.transpose() * turned(Mat3::Identity(), randomUnit(rng), noiseDeg) * R_VW;
  return {edge.normalW, toSeen * edge.normalW, toSeen * edge.fromW, toSeen * edge.toW, 0.3};
}

TEST(ViewRegistration, RecoversTheOrientationFromArcsOfTracedEdges) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 truth = fromEuler(20.0 * (trial % 5) - 40, 3.0 * (trial % 7) - 9, 18.0 * trial);
    const Mat3 R0 = turned(truth, randomUnit(rng), 0.2 + 0.1 * (trial % 8));  // the sensor's
    std::vector<CircleObservation> arcs;
    for (int i = 0; i < 3 + trial % 4; ++i)
      arcs.push_back(seenThrough(R0, truth, edgeInView(truth, 8.0 + 3.0 * i, rng), 0.005, rng));
    const ViewRegistration r = registerView(R0, arcs);
    ASSERT_TRUE(r.ok) << r.why;
    // The noise turns short arcs about their middles: the roll they observe is that loose.
    EXPECT_LT(angleBetweenDeg(r.R_VW, truth), 0.03) << trial;
    EXPECT_NEAR(r.correctionDeg, angleBetweenDeg(R0, truth), 0.03);
    EXPECT_LT(r.rmsDeg, 0.02);
    EXPECT_EQ(r.circles, static_cast<int>(arcs.size()));
    EXPECT_EQ(r.axes, 3);
  }
}

TEST(ViewRegistration, ATurnNoArcObservesStaysTheSensors) {
  const Mat3 truth = fromEuler(1, 6, 120);
  std::mt19937 rng(5);
  const Edge roof = edgeInView(truth, 20.0, rng);
  const Vec3 normalInCamera = truth * roof.normalW;
  // Off about the circle's normal: the arc slides along itself, nothing says so.
  const Mat3 R0about = turned(truth, normalInCamera, 0.5);
  const ViewRegistration about = registerView(R0about, {seenThrough(R0about, truth, roof, 0, rng)});
  ASSERT_TRUE(about.ok) << about.why;
  EXPECT_EQ(about.axes, 2);
  EXPECT_LT(about.correctionDeg, 0.001);
  // Off about an axis across it: observed, recovered.
  const Vec3 across = normalInCamera.cross(truth * roof.fromW).normalized();
  for (const Vec3& axis : {normalInCamera.cross(across), across}) {
    const Mat3 R0 = turned(truth, axis, 0.5);
    const ViewRegistration r = registerView(R0, {seenThrough(R0, truth, roof, 0, rng)});
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_LT(angleBetweenDeg(r.R_VW, truth), 0.005);
  }
}

// The seen arc moved across itself by deg (about its chord).
void shift(CircleObservation& o, double deg) {
  const Mat3 R = turned(Mat3::Identity(), o.seenFromW - o.seenToW, deg);
  o.seenNormalW = R * o.seenNormalW;
  o.seenFromW = R * o.seenFromW;
  o.seenToW = R * o.seenToW;
}

TEST(ViewRegistration, AnArcThatDisagreesIsLeftOut) {
  const Mat3 truth = fromEuler(-3, 2, -70);
  const Mat3 R0 = turned(truth, Vec3(0.2, 1, 0.1), 0.4);
  std::mt19937 rng(11);
  std::vector<CircleObservation> arcs;
  for (int i = 0; i < 4; ++i)
    arcs.push_back(seenThrough(R0, truth, edgeInView(truth, 12, rng), 0, rng));
  // One edge fitted to another 0.3 deg (3 px) beside it.
  shift(arcs[2], 0.3);
  const ViewRegistration r = registerView(R0, arcs);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(r.circles, 3);
  EXPECT_LT(angleBetweenDeg(r.R_VW, truth), 0.005);
}

TEST(ViewRegistration, RefusesWhatDoesNotAgreeOnAView) {
  const Mat3 truth = fromEuler(0, 4, -70);
  std::mt19937 rng(7);
  const ViewRegistration none = registerView(truth, {});
  EXPECT_FALSE(none.ok);
  EXPECT_EQ(none.why, "no traced edge seen");
  // A sensor 5 deg off is not believed to be corrected by a few edges.
  const Mat3 farOff = turned(truth, Vec3::UnitY(), 5.0);
  std::vector<CircleObservation> far;
  for (int i = 0; i < 3; ++i)
    far.push_back(seenThrough(farOff, truth, edgeInView(truth, 15, rng), 0, rng));
  const ViewRegistration r = registerView(farOff, far);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.why.find("not believed"), std::string::npos) << r.why;
  EXPECT_NEAR(r.correctionDeg, 5.0, 0.01);
  EXPECT_LT(angleBetweenDeg(r.R_VW, farOff), 1e-12);  // the sensor's stands
  // Two arcs that cannot both be right: nothing says which.
  const Mat3 R0 = turned(truth, Vec3::UnitX(), 0.3);
  const Edge e = edgeInView(truth, 15, rng);
  CircleObservation a = seenThrough(R0, truth, e, 0, rng), b = a;
  shift(a, 0.3);
  shift(b, -0.3);
  const ViewRegistration split = registerView(R0, {a, b});
  EXPECT_FALSE(split.ok);
  EXPECT_NE(split.why.find("disagree"), std::string::npos) << split.why;
}

}  // namespace
}  // namespace vantage
