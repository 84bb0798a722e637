// Where a model file lands in W: known answers for the units, the z-up axes and the turn,
// and placement then its inverse giving back the file's point for many random placements.
#include "core/authoring/model_placement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace vantage {
namespace {

void expectNear(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_LT((a - b).norm(), tol) << a.transpose() << " vs " << b.transpose();
}

TEST(ModelPlacement, UnitsUpAxisAndTurnHaveTheirKnownAnswers) {
  ModelPlacement p;
  EXPECT_TRUE(p.isIdentity());
  expectNear(p.toWorld(Vec3(1, 2, 3)), Vec3(1, 2, 3));

  p.units = LengthUnit::kMillimetre;
  expectNear(p.toWorld(Vec3(1000, -250, 30)), Vec3(1.0, -0.25, 0.03));
  p.units = LengthUnit::kFoot;
  expectNear(p.toWorld(Vec3(10, 0, 0)), Vec3(3.048, 0, 0));

  // A z-up file (x east, y north, z up): up becomes W's y, north W's -z (ahead at azimuth 0).
  p = {};
  p.up = UpAxis::kZ;
  expectNear(p.toWorld(Vec3(0, 0, 1)), Vec3(0, 1, 0));
  expectNear(p.toWorld(Vec3(0, 1, 0)), Vec3(0, 0, -1));
  expectNear(p.toWorld(Vec3(1, 0, 0)), Vec3(1, 0, 0));

  // Azimuth +90: turned left (counter-clockwise from above), as a camera turns: what was
  // ahead (-z) is now to the left (-x), then moved to the position.
  p = {};
  p.azimuthDeg = 90;
  p.positionM = Vec3(10, 1, -5);
  expectNear(p.toWorld(Vec3(0, 0, -1)), Vec3(9, 1, -5));
  expectNear(p.toWorld(Vec3(0, 2, 0)), Vec3(10, 3, -5));
  // Pitch +90 tips what was ahead up.
  p = {};
  p.pitchDeg = 90;
  expectNear(p.toWorld(Vec3(0, 0, -1)), Vec3(0, 1, 0));

  EXPECT_EQ(lengthUnitNamed("cm"), LengthUnit::kCentimetre);
  EXPECT_FALSE(lengthUnitNamed("yd"));
  EXPECT_EQ(upAxisNamed("z"), UpAxis::kZ);
  EXPECT_FALSE(upAxisNamed("x"));
}

TEST(ModelPlacement, ToFileUndoesToWorldForRandomPlacements) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    ModelPlacement p;
    p.units = static_cast<LengthUnit>(i % 5);
    p.up = i % 2 ? UpAxis::kZ : UpAxis::kY;
    p.positionM = Vec3(100 * u(rng), 10 * u(rng), 100 * u(rng));
    p.azimuthDeg = 180 * u(rng);
    p.pitchDeg = 90 * u(rng);
    p.rollDeg = 180 * u(rng);
    const Vec3 pFile(500 * u(rng), 500 * u(rng), 500 * u(rng));
    const Vec3 pW = p.toWorld(pFile);
    expectNear(p.toFile(pW), pFile, 1e-9);
    // The distance between two points scales with the unit only: the placement is rigid.
    const Vec3 qFile = pFile + Vec3(u(rng), u(rng), u(rng));
    EXPECT_NEAR((p.toWorld(qFile) - pW).norm(), (qFile - pFile).norm() * metresPerUnit(p.units),
                1e-9);
  }
}

TEST(ModelPlacement, PlacedWireframeIsEachSegmentPlaced) {
  Wireframe w;
  w.name = "two";
  w.segments = {{Vec3(0, 0, 0), Vec3(1000, 0, 0)}, {Vec3(0, 0, 0), Vec3(0, 0, 2000)}};
  ModelPlacement p;
  p.units = LengthUnit::kMillimetre;
  p.up = UpAxis::kZ;
  p.azimuthDeg = 30;
  p.positionM = Vec3(0, 1.5, 0);
  const Wireframe placed = placeWireframe(w, p);
  ASSERT_EQ(placed.segments.size(), 2u);
  EXPECT_EQ(placed.name, "two");
  for (size_t i = 0; i < 2; ++i) {
    expectNear(placed.segments[i].aW, p.toWorld(w.segments[i].aW));
    expectNear(placed.segments[i].bW, p.toWorld(w.segments[i].bW));
  }
  expectNear(placed.segments[1].bW, Vec3(0, 3.5, 0));  // 2 m up from 1.5 m
}

TEST(ModelPlacement, CheckRefusesNonFiniteNumbers) {
  ModelPlacement p;
  EXPECT_EQ(p.check(), "");
  p.positionM.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(p.check(), "position_m[1] is not a finite number");
  p = {};
  p.azimuthDeg = std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.check(), "azimuth_deg is not a finite number");
}

}  // namespace
}  // namespace vantage
