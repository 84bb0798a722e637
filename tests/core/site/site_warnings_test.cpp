// Advice on valid sites that will track poorly: built from landmarks placed at known
// azimuths and with known quality, the warnings name each case and nothing else.
#include "core/site/site_warnings.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/math/direction.h"

namespace vantage {
namespace {

using ::testing::HasSubstr;

Landmark at(int id, double azimuthDeg, double elevationDeg = 2.0) {
  Landmark lm;
  lm.id = id;
  lm.label = "lm" + std::to_string(id);
  // A direction at the given azimuth and elevation, found by search so that the test does
  // not restate the convention: directionAzimuthDeg decides which way azimuth runs.
  const double el = elevationDeg * M_PI / 180.0;
  for (int sign : {1, -1}) {
    const double a = sign * azimuthDeg * M_PI / 180.0;
    const Vec3 d(-std::sin(a) * std::cos(el), std::sin(el), -std::cos(a) * std::cos(el));
    if (std::abs(std::remainder(directionAzimuthDeg(d) - azimuthDeg, 360.0)) < 1e-6) {
      lm.directionC0 = d;
      return lm;
    }
  }
  ADD_FAILURE() << "no direction for azimuth " << azimuthDeg;
  return lm;
}

std::vector<std::string> texts(const Site& site) {
  std::vector<std::string> out;
  for (const SiteWarning& w : siteWarnings(site)) out.push_back(w.toString());
  return out;
}

TEST(SiteWarnings, AWellSpreadStrongSetHasNone) {
  Site site;
  for (int i = 0; i < 8; ++i) site.landmarks.push_back(at(i, -170.0 + 45.0 * i));
  EXPECT_THAT(texts(site), ::testing::IsEmpty());
}

TEST(SiteWarnings, LandmarksBunchedInOneSectorAreWarnedAbout) {
  Site site;
  for (int i = 0; i < 8; ++i) site.landmarks.push_back(at(i, -20.0 + 100.0 * i / 7.0));
  const std::vector<std::string> w = texts(site);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_THAT(w[0], HasSubstr("/landmarks: all 8 enabled landmarks lie within 100 deg of "
                              "azimuth (-20 to 80 deg): looking into the other 260 deg"));
  // Across +-180 the sector is found the same way.
  Site wrapped;
  for (int i = 0; i < 5; ++i) wrapped.landmarks.push_back(at(i, 150.0 + 15.0 * i));  // 150..210
  const std::vector<std::string> v = texts(wrapped);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_THAT(v[0], HasSubstr("within 60 deg of azimuth (150 to -150 deg)"));
  // A disabled landmark does not count as coverage.
  Site disabled = site;
  disabled.landmarks.push_back(at(9, 180.0));
  disabled.landmarks.back().enabled = false;
  EXPECT_EQ(texts(disabled), w);
}

TEST(SiteWarnings, WeakLandmarksAreNamed) {
  Site site;
  for (int i = 0; i < 8; ++i) site.landmarks.push_back(at(i, -170.0 + 45.0 * i));
  site.landmarks[2].quality.weakUniqueness = true;
  site.landmarks[2].quality.uniqueness = 0.04;
  site.landmarks[5].quality.weakTexture = true;
  site.landmarks[5].quality.texture = 9.5;
  // Unique in its search window, not over the re-acquisition range (a window grid).
  site.landmarks[6].quality.weakUniqueness = true;
  site.landmarks[6].quality.uniqueness = 0.9;
  site.landmarks[6].quality.reacquisitionUniqueness = 0.05;
  const std::vector<std::string> w = texts(site);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_THAT(w[0], HasSubstr("/landmarks/2: landmark 2 \"lm2\": weak uniqueness (0.04)"));
  EXPECT_THAT(w[1], HasSubstr("/landmarks/5: landmark 5 \"lm5\": weak texture (9.5, below 16)"));
  EXPECT_THAT(w[2], HasSubstr("/landmarks/6: landmark 6 \"lm6\": weak uniqueness over the "
                              "re-acquisition range (0.05)"));
  EXPECT_THAT(w[2], HasSubstr("+-50 px"));
}

TEST(SiteWarnings, TooFewOrNoLandmarks) {
  Site none;
  EXPECT_THAT(texts(none), ::testing::ElementsAre(HasSubstr("no enabled landmark")));
  Site few;
  few.matcher.compensator.minReliable = 3;
  few.landmarks = {at(0, 0.0), at(1, 120.0)};
  EXPECT_THAT(texts(few), ::testing::Contains(HasSubstr(
                              "2 enabled landmark(s), fewer than the matcher's minimum of 3")));
}

}  // namespace
}  // namespace vantage
