#include "core/authoring/recovery_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "core/math/rotation.h"
#include "core/util/sha256.h"
#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::readText;
using test::TempDir;
using test::writeText;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// XDG_STATE_HOME pointed at a fresh folder for one test, restored after.
class RecoveryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* old = std::getenv("XDG_STATE_HOME")) old_ = old;
    ::setenv("XDG_STATE_HOME", (state_ / "state").c_str(), 1);
  }
  void TearDown() override {
    if (old_) {
      ::setenv("XDG_STATE_HOME", old_->c_str(), 1);
    } else {
      ::unsetenv("XDG_STATE_HOME");
    }
  }
  fs::path recoveryFolder() const { return state_ / "state/vantage/recovery"; }

  TempDir state_;
  TempDir documents_;

 private:
  std::optional<std::string> old_;
};

cv::Mat gradientTemplate(int size, int seed) {
  cv::Mat t(size, size, CV_8UC1);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) t.at<uint8_t>(r, c) = static_cast<uint8_t>(seed + 7 * r + 3 * c);
  }
  return t;
}

// A site with two landmarks (templates) and a measured calibration.
Site sampleSite() {
  Site site;
  site.name = "Rooftop west";
  site.notes = "unsaved edits";
  site.viewpointW = Vec3(12.5, 1.6, -3.25);
  site.calibration.thetaVW0Deg = 30.0;
  site.calibration.phiSVDeg = 1.5;
  site.calibration.psiSVDeg = -2.25;
  site.calibration.thetaSVDeg = 0.75;
  site.calibration.thetaTWDeg = 42.125;
  site.calibrationInfo.calibrated = true;
  site.calibrationInfo.createdUtc = "2026-12-13T07:00:00Z";
  site.calibrationInfo.method = "visual cue (paper 5.2), recording frame 45";
  for (int i = 0; i < 2; ++i) {
    Landmark lm;
    lm.id = 3 + i;
    lm.label = i == 0 ? "chimney" : "antenna";
    lm.directionC0 = Vec3(-0.3 + 0.5 * i, 0.08, -0.9).normalized();
    lm.tmpl = gradientTemplate(site.matcher.templateSizePx, 11 * i);
    lm.captureRollDeg = 0.5 * i;
    lm.captureR_VW = fromEuler(0.5, 1.0, 20.0 + 40 * i);
    lm.captureTNs = 1500000000 + i;
    lm.quality.texture = 812.5;
    lm.quality.uniqueness = 0.75;
    lm.enabled = i == 0;
    site.landmarks.push_back(lm);
  }
  return site;
}

void expectSameSite(const Site& a, const Site& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_EQ(a.viewpointW, b.viewpointW);
  EXPECT_EQ(a.calibration.thetaVW0Deg, b.calibration.thetaVW0Deg);
  EXPECT_EQ(a.calibration.phiSVDeg, b.calibration.phiSVDeg);
  EXPECT_EQ(a.calibration.psiSVDeg, b.calibration.psiSVDeg);
  EXPECT_EQ(a.calibration.thetaSVDeg, b.calibration.thetaSVDeg);
  EXPECT_EQ(a.calibration.thetaTWDeg, b.calibration.thetaTWDeg);
  EXPECT_EQ(a.calibrationInfo.calibrated, b.calibrationInfo.calibrated);
  EXPECT_EQ(a.calibrationInfo.createdUtc, b.calibrationInfo.createdUtc);
  EXPECT_EQ(a.calibrationInfo.method, b.calibrationInfo.method);
  ASSERT_EQ(a.landmarks.size(), b.landmarks.size());
  for (size_t i = 0; i < a.landmarks.size(); ++i) {
    const Landmark& x = a.landmarks[i];
    const Landmark& y = b.landmarks[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.label, y.label);
    EXPECT_EQ(x.directionC0, y.directionC0);
    ASSERT_EQ(x.tmpl.size(), y.tmpl.size());
    ASSERT_EQ(y.tmpl.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(x.tmpl, y.tmpl, cv::NORM_INF), 0.0) << "template " << i;
    EXPECT_EQ(x.captureRollDeg, y.captureRollDeg);
    EXPECT_LT(rotationAngleDeg(x.captureR_VW, y.captureR_VW), 1e-9);  // stored as a quaternion
    EXPECT_EQ(x.captureTNs, y.captureTNs);
    EXPECT_EQ(x.quality.texture, y.quality.texture);
    EXPECT_EQ(x.enabled, y.enabled);
  }
}

// What the recovery file records: the absolute path with symbolic links resolved.
std::string recordedPath(const fs::path& p) { return fs::weakly_canonical(p).string(); }

TEST_F(RecoveryTest, WriteFindDiscardRoundTrip) {
  const std::string document = recordedPath(documents_ / "rooftop.site.json");
  std::string problem = "stale";
  EXPECT_FALSE(findRecovery(document, &problem));
  EXPECT_EQ(problem, "");  // none is not a problem

  const Site site = sampleSite();
  writeRecovery(document, site);
  const std::string path = recoveryPathFor(document);
  EXPECT_EQ(path, (recoveryFolder() / (sha256Hex(document) + ".json")).string());
  EXPECT_TRUE(fs::is_regular_file(path));

  const std::optional<RecoveredWork> work = findRecovery(document, &problem);
  ASSERT_TRUE(work) << problem;
  EXPECT_EQ(problem, "");
  EXPECT_EQ(work->recoveryPath, path);
  EXPECT_EQ(work->documentPath, document);
  EXPECT_EQ(work->savedUtc.size(), 20u) << work->savedUtc;  // 2026-12-13T07:00:00Z
  EXPECT_EQ(work->savedUtc.back(), 'Z');
  expectSameSite(site, work->site);

  // A later write replaces the earlier one.
  Site edited = site;
  edited.landmarks.pop_back();
  writeRecovery(document, edited);
  ASSERT_TRUE(findRecovery(document));
  EXPECT_EQ(findRecovery(document)->site.landmarks.size(), 1u);

  discardRecovery(document);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(findRecovery(document, &problem));
  EXPECT_EQ(problem, "");
  discardRecovery(document);  // nothing left to discard is fine
}

TEST_F(RecoveryTest, TheWrapperHoldsTheSiteDocument) {
  const std::string document = recordedPath(documents_ / "a.site.json");
  writeRecovery(document, sampleSite());
  const nlohmann::json doc = nlohmann::json::parse(readText(recoveryPathFor(document)));
  EXPECT_EQ(doc["format"], "vantage-recovery");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["document"], document);
  EXPECT_EQ(doc["site"]["format"], "vantage-site");
  EXPECT_EQ(doc["site"]["landmarks"].size(), 2u);
}

TEST_F(RecoveryTest, TwoSpellingsOfOneDocumentShareAFile) {
  const std::string document = recordedPath(documents_ / "a.site.json");
  const std::string other = (documents_ / "sub/../a.site.json").string();
  EXPECT_EQ(recoveryPathFor(document), recoveryPathFor(other));
}

TEST_F(RecoveryTest, TwoDocumentsGetTwoFiles) {
  const std::string a = (documents_ / "a.site.json").string();
  const std::string b = (documents_ / "b.site.json").string();
  Site siteA = sampleSite();
  Site siteB = sampleSite();
  siteB.name = "Courtyard";
  writeRecovery(a, siteA);
  writeRecovery(b, siteB);
  EXPECT_NE(recoveryPathFor(a), recoveryPathFor(b));
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(recoveryFolder())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 2u);
  EXPECT_EQ(findRecovery(a)->site.name, "Rooftop west");
  EXPECT_EQ(findRecovery(b)->site.name, "Courtyard");
  discardRecovery(a);
  EXPECT_FALSE(findRecovery(a));
  ASSERT_TRUE(findRecovery(b));
}

TEST_F(RecoveryTest, ACorruptFileIsReportedAndLeftAlone) {
  const std::string document = recordedPath(documents_ / "a.site.json");
  writeRecovery(document, sampleSite());
  const std::string path = recoveryPathFor(document);
  const std::string good = readText(path);

  struct Case {
    const char* what;
    std::string text;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"cut short", good.substr(0, good.size() / 2), ": invalid JSON: parse error"},
      {"not ours", R"({"format": "vantage-site"})", ": /format: expected \"vantage-recovery\""},
      {"newer", R"({"format": "vantage-recovery", "version": 2})", ": /version: expected 1"},
      {"another document",
       R"({"format": "vantage-recovery", "version": 1, "document": "/x.json", "saved_utc": "",
           "site": {}})",
       ": /document: the file belongs to '/x.json', not '" + document + "'"},
      {"bad site",
       R"({"format": "vantage-recovery", "version": 1, "document": ")" + document +
           R"(", "saved_utc": "2026-01-01T00:00:00Z", "site": {"format": "vantage-site"}})",
       ": /site/version: missing"},
  };
  for (const Case& c : cases) {
    writeText(path, c.text);
    std::string problem;
    EXPECT_FALSE(findRecovery(document, &problem)) << c.what;
    EXPECT_THAT(problem, StartsWith("recovery file " + path)) << c.what;
    EXPECT_THAT(problem, HasSubstr(c.reason)) << c.what;
    EXPECT_EQ(readText(path), c.text) << c.what << ": left alone";
  }
}

TEST_F(RecoveryTest, WithoutXdgStateHomeItLivesUnderHome) {
  ::unsetenv("XDG_STATE_HOME");
  const char* home = std::getenv("HOME");
  if (!home) GTEST_SKIP() << "HOME is not set";
  const std::string path = recoveryPathFor("/data/p.site.json");
  EXPECT_EQ(path, std::string(home) + "/.local/state/vantage/recovery/" +
                      sha256Hex(std::string("/data/p.site.json")) + ".json");
}

}  // namespace
}  // namespace vantage
