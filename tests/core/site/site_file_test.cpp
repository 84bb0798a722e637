#include "core/site/site_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/util/base64.h"
#include "core/util/sha256.h"
#include "tests/core/test_random.h"

namespace vantage {

void PrintTo(const SiteProblem& p, std::ostream* os) { *os << "{\"" << p.toString() << "\"}"; }

namespace {

using json = nlohmann::json;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::HasSubstr;
using ::testing::SizeIs;
using ::testing::StartsWith;

const std::string kFixtures = std::string(VANTAGE_SOURCE_DIR) + "/tests/fixtures/site";

// ---------------------------------------------------------------------------------------
// Helpers

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeAll(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

std::vector<std::string> listDir(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") names.push_back(n);
    }
    ::closedir(d);
  }
  return names;
}

// A fresh folder, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = ::testing::TempDir() + "site_file_XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

Vec3 directionFromAngles(double azimuthDeg, double elevationDeg) {
  const double az = degToRad(azimuthDeg), el = degToRad(elevationDeg);
  return Vec3(-std::sin(az) * std::cos(el), std::sin(el), -std::cos(az) * std::cos(el));
}

cv::Mat noise(int rows, int cols, std::mt19937& rng, int type = CV_8UC1) {
  cv::Mat m(rows, cols, type);
  for (size_t i = 0; i < m.total() * m.elemSize(); ++i) m.data[i] = static_cast<uint8_t>(rng());
  return m;
}

// A site with every field set to an arbitrary value (full-precision doubles).
Site makeSite(int n, int landmarks, unsigned seed) {
  test::Random r(seed);
  Site s;
  s.name = "Rooftop \xc3\xbc " + std::to_string(seed);  // UTF-8
  s.notes = "line 1\nline 2 with \"quotes\", a tab\t and a backslash \\";
  s.viewpointW = Vec3(r.uniform(-100, 100), r.uniform(0, 3), r.uniform(-100, 100));
  s.wgs84 = Wgs84{r.uniform(-90, 90), r.uniform(-180, 180), r.uniform(-10, 3000)};
  s.camera = CameraIntrinsics::fromFov(640, 480, r.uniform(40, 60), r.uniform(30, 45));
  s.camera.distortion =
      Distortion{r.uniform(-0.3, 0.3), r.uniform(-0.1, 0.1), r.uniform(-1e-3, 1e-3),
                 r.uniform(-1e-3, 1e-3), r.uniform(-0.01, 0.01)};
  s.calibration =
      SensorCalibration::fromAlignment(r.uniform(-180, 180), r.rotation(), r.uniform(-5, 5));
  s.calibrationInfo = {true, "2026-12-13T07:00:00Z", "visual cue (paper 5.2), frame 45"};
  s.matcher.templateSizePx = n;
  s.matcher.compensator.searchHalfWidthPx = 6;
  s.matcher.compensator.searchHalfHeightPx = 4;
  s.matcher.compensator.match.score = seed % 2 ? MatchScore::kZncc : MatchScore::kSsd;
  s.matcher.compensator.match.minSimilarity = r.uniform(0.5, 0.8);
  s.matcher.compensator.mode = seed % 2 ? CorrectionMode::kFull : CorrectionMode::kPaper;
  s.matcher.compensator.minReliable = 3;
  s.matcher.compensator.outlierMadFactor = r.uniform(2, 4);
  s.matcher.compensator.outlierFloorDeg = r.uniform(0.01, 0.1);
  s.matcher.compensator.maxStepDeg = r.uniform(0.5, 2);
  s.matcher.compensator.reacquire = seed % 3 != 0;
  s.matcher.compensator.lostAfterFrames = 12;
  s.matcher.compensator.reacquireHalfRangePx = 60;
  s.matcher.compensator.reacquireAgreementDeg = r.uniform(0.1, 0.5);
  s.matcher.compensator.landmarkRoll = seed % 2 == 0;
  s.matcher.compensator.azimuthModel = seed % 3 != 0;
  s.matcher.compensator.visualGyro = seed % 4 != 1;
  for (int i = 0; i < landmarks; ++i) {
    Landmark lm;
    lm.id = 3 * i + 1;
    lm.label = "landmark " + std::to_string(i);
    lm.directionC0 = directionFromAngles(r.uniform(-180, 180), r.uniform(-60, 60));
    lm.tmpl = noise(n, n, r.engine());
    lm.captureRollDeg = r.uniform(-30, 30);
    lm.captureR_VW = r.rotation();
    lm.captureTNs = static_cast<int64_t>(r.uniform(0, 9e18));
    lm.quality = {r.uniform(0, 5000), r.uniform(0, 1), r.uniform(0, 1), i % 2 == 0, i % 3 == 0};
    lm.enabled = i % 4 != 3;
    s.landmarks.push_back(lm);
  }
  s.models = {{"models/city.gltf", sha256Hex("city")}, {"terrain.glb", sha256Hex("terrain")}};
  return s;
}

void expectSameSite(const Site& a, const Site& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_TRUE(a.viewpointW == b.viewpointW);
  ASSERT_EQ(a.wgs84.has_value(), b.wgs84.has_value());
  if (a.wgs84) {
    EXPECT_EQ(a.wgs84->latitudeDeg, b.wgs84->latitudeDeg);
    EXPECT_EQ(a.wgs84->longitudeDeg, b.wgs84->longitudeDeg);
    EXPECT_EQ(a.wgs84->altitudeM, b.wgs84->altitudeM);
  }
  EXPECT_TRUE(a.authoredWith == b.authoredWith);
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_EQ(a.camera.fx, b.camera.fx);
  EXPECT_EQ(a.camera.fy, b.camera.fy);
  EXPECT_EQ(a.camera.cx, b.camera.cx);
  EXPECT_EQ(a.camera.cy, b.camera.cy);
  EXPECT_EQ(a.camera.distortion.k1, b.camera.distortion.k1);
  EXPECT_EQ(a.camera.distortion.k2, b.camera.distortion.k2);
  EXPECT_EQ(a.camera.distortion.p1, b.camera.distortion.p1);
  EXPECT_EQ(a.camera.distortion.p2, b.camera.distortion.p2);
  EXPECT_EQ(a.camera.distortion.k3, b.camera.distortion.k3);
  EXPECT_EQ(a.calibration.thetaVW0Deg, b.calibration.thetaVW0Deg);
  EXPECT_EQ(a.calibration.phiSVDeg, b.calibration.phiSVDeg);
  EXPECT_EQ(a.calibration.psiSVDeg, b.calibration.psiSVDeg);
  EXPECT_EQ(a.calibration.thetaSVDeg, b.calibration.thetaSVDeg);
  EXPECT_EQ(a.calibration.thetaTWDeg, b.calibration.thetaTWDeg);
  EXPECT_EQ(a.calibration.sensorLatencyMs, b.calibration.sensorLatencyMs);
  EXPECT_EQ(a.calibrationInfo.calibrated, b.calibrationInfo.calibrated);
  EXPECT_EQ(a.calibrationInfo.createdUtc, b.calibrationInfo.createdUtc);
  EXPECT_EQ(a.calibrationInfo.method, b.calibrationInfo.method);
  const CompensatorOptions &ta = a.matcher.compensator, &tb = b.matcher.compensator;
  EXPECT_EQ(a.matcher.templateSizePx, b.matcher.templateSizePx);
  EXPECT_EQ(ta.searchHalfWidthPx, tb.searchHalfWidthPx);
  EXPECT_EQ(ta.searchHalfHeightPx, tb.searchHalfHeightPx);
  EXPECT_EQ(ta.match.score, tb.match.score);
  EXPECT_EQ(ta.match.minSimilarity, tb.match.minSimilarity);
  EXPECT_EQ(ta.mode, tb.mode);
  EXPECT_EQ(ta.minReliable, tb.minReliable);
  EXPECT_EQ(ta.outlierMadFactor, tb.outlierMadFactor);
  EXPECT_EQ(ta.outlierFloorDeg, tb.outlierFloorDeg);
  EXPECT_EQ(ta.maxStepDeg, tb.maxStepDeg);
  EXPECT_EQ(ta.reacquire, tb.reacquire);
  EXPECT_EQ(ta.lostAfterFrames, tb.lostAfterFrames);
  EXPECT_EQ(ta.reacquireHalfRangePx, tb.reacquireHalfRangePx);
  EXPECT_EQ(ta.reacquireAgreementDeg, tb.reacquireAgreementDeg);
  EXPECT_EQ(ta.landmarkRoll, tb.landmarkRoll);
  EXPECT_EQ(ta.azimuthModel, tb.azimuthModel);
  EXPECT_EQ(ta.visualGyro, tb.visualGyro);
  ASSERT_EQ(a.landmarks.size(), b.landmarks.size());
  for (size_t i = 0; i < a.landmarks.size(); ++i) {
    const Landmark &la = a.landmarks[i], &lb = b.landmarks[i];
    SCOPED_TRACE("landmark " + std::to_string(i));
    EXPECT_EQ(la.id, lb.id);
    EXPECT_EQ(la.label, lb.label);
    EXPECT_TRUE(la.directionC0 == lb.directionC0);
    ASSERT_EQ(la.tmpl.type(), lb.tmpl.type());
    ASSERT_EQ(la.tmpl.size(), lb.tmpl.size());
    EXPECT_EQ(cv::norm(la.tmpl, lb.tmpl, cv::NORM_INF), 0.0);  // byte-exact
    EXPECT_EQ(la.captureRollDeg, lb.captureRollDeg);
    // Stored as a quaternion (w, x, y, z): the matrix comes back to rounding.
    EXPECT_LT((la.captureR_VW - lb.captureR_VW).cwiseAbs().maxCoeff(), 4e-15);
    EXPECT_EQ(la.captureTNs, lb.captureTNs);
    EXPECT_EQ(la.quality.texture, lb.quality.texture);
    EXPECT_EQ(la.quality.uniqueness, lb.quality.uniqueness);
    EXPECT_EQ(la.quality.reacquisitionUniqueness, lb.quality.reacquisitionUniqueness);
    EXPECT_EQ(la.quality.weakTexture, lb.quality.weakTexture);
    EXPECT_EQ(la.quality.weakUniqueness, lb.quality.weakUniqueness);
    EXPECT_EQ(la.enabled, lb.enabled);
  }
  ASSERT_EQ(a.models.size(), b.models.size());
  for (size_t i = 0; i < a.models.size(); ++i) {
    EXPECT_EQ(a.models[i].path, b.models[i].path);
    EXPECT_EQ(a.models[i].sha256, b.models[i].sha256);
  }
}

std::vector<SiteProblem> problemsOf(const std::string& text, const std::string& siteDir = "") {
  try {
    parseSite(text, siteDir);
  } catch (const SiteFileError& e) {
    return e.problems();
  }
  return {};
}

std::vector<SiteProblem> problemsOfDoc(const json& doc, const std::string& siteDir = "") {
  return problemsOf(doc.dump(), siteDir);
}

auto Problem(const std::string& pointer, const std::string& message) {
  return AllOf(Field(&SiteProblem::pointer, pointer), Field(&SiteProblem::message, message));
}
template <class P, class M>
auto ProblemLike(P pointer, M message) {
  return AllOf(Field(&SiteProblem::pointer, pointer), Field(&SiteProblem::message, message));
}

// A valid document with three 50x50 landmarks, to break in one place at a time.
json validDoc() {
  static const std::string text = serializeSite(makeSite(50, 3, 11));
  return json::parse(text);
}

// Sets a landmark's template to these PNG bytes with a matching hash.
void setTemplateBytes(json& doc, const std::vector<uint8_t>& bytes) {
  json& t = doc["landmarks"][0]["template"];
  t["png_base64"] = base64Encode(bytes);
  t["sha256"] = sha256Hex(bytes.data(), bytes.size());
}

// ---------------------------------------------------------------------------------------
// Round trips

TEST(SiteFile, RoundTripIsExact) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    for (int n : {50, 8, 4, 256}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + ", N " + std::to_string(n));
      const Site site = makeSite(n, n == 256 ? 2 : 5, seed);
      const Site back = parseSite(serializeSite(site), "");
      expectSameSite(site, back);
    }
  }
}

// What a site was authored on (1.1) comes back; a file without it reads as none, and a
// broken one names the key.
TEST(SiteFile, TheSourceASiteWasAuthoredOnRoundTrips) {
  Site site = makeSite(8, 1, 3);
  for (const AuthoredWith& a : {AuthoredWith{AuthoredWith::Kind::kPanorama, "city.exr"},
                                AuthoredWith{AuthoredWith::Kind::kRecording, "../recs/walk 1"}}) {
    site.authoredWith = a;
    const std::string text = serializeSite(site);
    const json doc = json::parse(text);
    EXPECT_EQ(doc["site"]["authored_with"]["path"], a.path);
    expectSameSite(site, parseSite(text, ""));
  }
  site.authoredWith.reset();
  EXPECT_FALSE(json::parse(serializeSite(site))["site"].contains("authored_with"));
  EXPECT_FALSE(parseSite(validDoc().dump(), "").authoredWith);

  json doc = validDoc();
  doc["site"]["authored_with"] = {{"kind", "camera"}, {"path", "x"}};
  EXPECT_THAT(problemsOfDoc(doc),
              ElementsAre(Problem("/site/authored_with/kind",
                                  "expected one of \"panorama\", \"recording\", got \"camera\"")));
  doc["site"]["authored_with"] = {{"kind", "panorama"}, {"path", ""}};
  EXPECT_THAT(problemsOfDoc(doc), ElementsAre(Problem("/site/authored_with/path",
                                                      "expected a path, got an empty string")));
  doc["site"]["authored_with"] = {{"kind", "recording"}};
  EXPECT_THAT(problemsOfDoc(doc), ElementsAre(Problem("/site/authored_with/path", "missing")));
  site.authoredWith = AuthoredWith{AuthoredWith::Kind::kPanorama, "a\nb"};
  EXPECT_THROW(serializeSite(site), SiteFileError);
}

TEST(SiteFile, RoundTripKeepsAwkwardNumbersExactly) {
  Site site = makeSite(8, 2, 5);
  site.camera.distortion.k3 = -0.0;
  site.landmarks[0].quality.texture = 5e-324;  // the smallest denormal
  site.landmarks[0].quality.uniqueness = 1.7976931348623157e308;
  site.landmarks[0].captureTNs = std::numeric_limits<int64_t>::min();
  site.landmarks[1].captureTNs = std::numeric_limits<int64_t>::max();
  site.viewpointW = Vec3(0.1, 1.0 / 3.0, -1e-300);
  site.wgs84.reset();
  site.calibrationInfo = {false, "", ""};
  site.models.clear();
  const Site back = parseSite(serializeSite(site), "");
  expectSameSite(site, back);
  EXPECT_TRUE(std::signbit(back.camera.distortion.k3));
  EXPECT_FALSE(back.wgs84.has_value());
}

TEST(SiteFile, WritingIsDeterministicAndStable) {
  const Site site = makeSite(50, 4, 7);
  const std::string text = serializeSite(site);
  EXPECT_EQ(serializeSite(site), text);
  // Keys in a fixed order, the format first; the document ends with a newline.
  EXPECT_THAT(text, StartsWith("{\n  \"format\": \"vantage-site\",\n  \"version\": \"1.1\",\n"));
  EXPECT_EQ(text.back(), '\n');
  // Loading and saving again changes nothing but (at most) the last bit of a quaternion.
  const std::string again = serializeSite(parseSite(text, ""));
  json a = json::parse(text), b = json::parse(again);
  for (size_t i = 0; i < a["landmarks"].size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(a["landmarks"][i]["capture"]["R_VW"][k].get<double>(),
                  b["landmarks"][i]["capture"]["R_VW"][k].get<double>(), 1e-15);
    }
    a["landmarks"][i]["capture"].erase("R_VW");
    b["landmarks"][i]["capture"].erase("R_VW");
  }
  EXPECT_EQ(a, b);
}

TEST(SiteFile, SaveLoadAndBackup) {
  TempDir dir;
  const std::string path = dir / "site.json";
  const Site first = makeSite(50, 3, 1), second = makeSite(50, 4, 2);
  saveSite(first, path);
  EXPECT_FALSE(exists(path + ".bak"));
  expectSameSite(first, loadSite(path));
  saveSite(second, path);
  expectSameSite(second, loadSite(path));
  expectSameSite(first, loadSite(path + ".bak"));
  EXPECT_EQ(readAll(path), serializeSite(second));
}

// ---------------------------------------------------------------------------------------
// Fixtures and versions

TEST(SiteFile, LoadsTheFixture) {
  const Site s = loadSite(kFixtures + "/site_1_0.json");
  EXPECT_EQ(s.name, "Rooftop west");
  EXPECT_TRUE(s.viewpointW == Vec3(12.5, 1.6, -3.25));
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.distortion.k1, -0.25);
  EXPECT_EQ(s.calibration.thetaVW0Deg, 30.0);
  EXPECT_EQ(s.calibration.thetaTWDeg, 42.125);
  EXPECT_TRUE(s.calibrationInfo.calibrated);
  EXPECT_EQ(s.matcher.templateSizePx, 8);
  ASSERT_EQ(s.landmarks.size(), 2u);
  EXPECT_EQ(s.landmarks[1].label, "antenna");
  EXPECT_FALSE(s.landmarks[1].enabled);
  EXPECT_EQ(s.landmarks[0].tmpl.at<uint8_t>(1, 2), (2 * 29 + 1 * 17) % 256);
  EXPECT_NEAR(toEuler(s.landmarks[1].captureR_VW).azimuthDeg, -20.0, 1e-12);
  EXPECT_EQ(s.landmarks[1].captureTNs, 1533333333);
  // Written before the re-acquisition range was judged: not judged.
  EXPECT_EQ(s.landmarks[0].quality.reacquisitionUniqueness, 1.0);
  ASSERT_EQ(s.models.size(), 1u);
  EXPECT_EQ(s.models[0].path, "models/rooftop.gltf");
  // The fixture's model file is there with its hash.
  EXPECT_THAT(validateSite(kFixtures + "/site_1_0.json"), SizeIs(0));
}

TEST(SiteFile, MigratesVersion0_9) {
  const Site old = loadSite(kFixtures + "/site_0_9.json");
  const Site current = loadSite(kFixtures + "/site_1_0.json");
  expectSameSite(current, old);
  // Reacquisition arrived in 1.0: a 0.9 site gets the defaults.
  const CompensatorOptions defaults;
  EXPECT_EQ(old.matcher.compensator.reacquire, defaults.reacquire);
  EXPECT_EQ(old.matcher.compensator.reacquireHalfRangePx, defaults.reacquireHalfRangePx);
  // Saving writes the current layout.
  const json saved = json::parse(serializeSite(old));
  EXPECT_EQ(saved["version"], "1.1");
  EXPECT_TRUE(saved["calibration"].contains("theta_SV_deg"));
  EXPECT_TRUE(saved["landmarks"][0].contains("direction_c0"));
}

TEST(SiteFile, MigrationLeavesBrokenOldFilesToTheChecks) {
  json old = json::parse(readAll(kFixtures + "/site_0_9.json"));
  old["calibration"]["phi_sv"] = "1.5";
  old["landmarks"][0]["direction"] = {0, 0};
  old["landmarks"][1]["template"]["png_base64"] = "!!!!";
  const auto problems = problemsOfDoc(old);
  EXPECT_THAT(problems,
              Contains(Problem("/calibration/phi_SV_deg", "expected a number, got a string")));
  EXPECT_THAT(problems, Contains(Problem("/landmarks/0/direction_c0",
                                         "expected an array of 3 numbers, got an array of 2")));
  EXPECT_THAT(problems, Contains(Problem("/landmarks/1/template/png_base64",
                                         "invalid base64: invalid character '!' at offset 0")));
}

TEST(SiteFile, ReadsANewerMinorVersionIgnoringUnknownKeys) {
  json doc = validDoc();
  doc["version"] = "1.7";
  doc["future_section"] = {{"anything", {1, 2, 3}}};
  doc["camera"]["rolling_shutter_ns"] = 12345;
  doc["landmarks"][0]["descriptor"] = "ORB...";
  doc["conventions"]["new_note"] = "more words";
  const Site site = parseSite(doc.dump(), "");
  expectSameSite(parseSite(validDoc().dump(), ""), site);
}

TEST(SiteFile, RefusesNewerMajorVersions) {
  json doc = validDoc();
  doc["version"] = "2.0";
  doc["camera"] = "whatever 2.0 keeps here";
  EXPECT_THAT(problemsOfDoc(doc),
              ElementsAre(Problem("/version",
                                  "the file is version 2.0, newer than this reader, which reads "
                                  "version 1.1 and older: a newer Vantage is needed")));
  doc = validDoc();
  doc["version"] = "1.4";
  doc["min_reader_version"] = "1.3";
  EXPECT_THAT(problemsOfDoc(doc), ElementsAre(Problem("/min_reader_version",
                                                      "the file (version 1.4) needs a reader of "
                                                      "version 1.3 or newer; this reader is "
                                                      "version 1.1")));
}

TEST(SiteFile, VersionStrings) {
  for (const char* bad : {"1", "1.", ".0", "01.0", "1.00", "1.0.0", "v1.0", "1.0 ", "99999.0"}) {
    json doc = validDoc();
    doc["version"] = bad;
    EXPECT_THAT(
        problemsOfDoc(doc),
        ElementsAre(Problem("/version", std::string("expected a version \"major.minor\" such as "
                                                    "\"1.0\", got \"") +
                                            bad + "\"")))
        << bad;
  }
  json doc = validDoc();
  doc["version"] = "0.5";
  EXPECT_THAT(problemsOfDoc(doc),
              ElementsAre(Problem("/version",
                                  "version 0.5 is older than any this reader migrates (0.9 and "
                                  "newer)")));
  doc["version"] = 1.0;
  EXPECT_THAT(problemsOfDoc(doc),
              ElementsAre(Problem("/version", "expected a string, got a number")));
}

// ---------------------------------------------------------------------------------------
// Malformed documents: each gives its precise pointer and message

struct Malformed {
  const char* name;
  std::function<void(json&)> mutate;
  std::string pointer;
  std::string message;  // exact, or with a leading '~' a substring
};

TEST(SiteFile, MalformedDocuments) {
  std::mt19937 rng(1);
  const json valid = validDoc();
  const std::string png0 = valid["landmarks"][0]["template"]["png_base64"];
  const auto bytes0 = *base64Decode(png0);
  const std::vector<Malformed> cases = {
      {"missing field", [](json& d) { d["camera"].erase("fx"); }, "/camera/fx", "missing"},
      {"wrong type", [](json& d) { d["camera"]["fx"] = "670"; }, "/camera/fx",
       "expected a number, got a string"},
      {"not an integer", [](json& d) { d["camera"]["width"] = 640.5; }, "/camera/width",
       "expected an integer, got 640.5"},
      {"huge integer", [](json& d) { d["landmarks"][0]["capture"]["t_ns"] = 1e30; },
       "/landmarks/0/capture/t_ns", "must fit a signed 64-bit integer, got 1e+30"},
      {"template size", [](json& d) { d["landmarks"][0]["template"]["width"] = 49; },
       "/landmarks/0/template", "expected 50x50, got 49x50"},
      {"PNG size",
       [&rng](json& d) {
         std::vector<uint8_t> png;
         cv::imencode(".png", noise(50, 49, rng), png);
         setTemplateBytes(d, png);
       },
       "/landmarks/0/template/png_base64", "the PNG is 49x50, the template says 50x50"},
      {"bad sha256",
       [](json& d) { d["landmarks"][0]["template"]["sha256"] = sha256Hex("something else"); },
       "/landmarks/0/template/sha256",
       "does not match the PNG bytes, which hash to " + sha256Hex(bytes0.data(), bytes0.size())},
      {"sha256 form", [](json& d) { d["landmarks"][0]["template"]["sha256"] = "ABC"; },
       "/landmarks/0/template/sha256", "expected 64 lower-case hex digits, got \"ABC\""},
      {"bad base64",
       [&png0](json& d) { d["landmarks"][0]["template"]["png_base64"] = "!" + png0.substr(1); },
       "/landmarks/0/template/png_base64", "invalid base64: invalid character '!' at offset 0"},
      {"base64 length",
       [&png0](json& d) { d["landmarks"][0]["template"]["png_base64"] = png0 + "A"; },
       "/landmarks/0/template/png_base64",
       "invalid base64: length " + std::to_string(png0.size() + 1) + " is not a multiple of 4"},
      {"not a PNG",
       [](json& d) {
         const std::string s = "GIF89a, not a PNG at all, but long enough to have a header";
         setTemplateBytes(d, std::vector<uint8_t>(s.begin(), s.end()));
       },
       "/landmarks/0/template/png_base64", "not a PNG image (no PNG signature and IHDR chunk)"},
      {"colour PNG",
       [&rng](json& d) {
         std::vector<uint8_t> png;
         cv::imencode(".png", noise(50, 50, rng, CV_8UC3), png);
         setTemplateBytes(d, png);
       },
       "/landmarks/0/template/png_base64",
       "the PNG must be 8-bit greyscale (bit depth 8, colour type 0), got bit depth 8, colour "
       "type 2"},
      {"16-bit PNG",
       [&rng](json& d) {
         std::vector<uint8_t> png;
         cv::imencode(".png", noise(50, 50, rng, CV_16UC1), png);
         setTemplateBytes(d, png);
       },
       "/landmarks/0/template/png_base64",
       "the PNG must be 8-bit greyscale (bit depth 8, colour type 0), got bit depth 16, colour "
       "type 0"},
      {"corrupt PNG",
       [&bytes0](json& d) {
         std::vector<uint8_t> b(bytes0.begin(), bytes0.begin() + bytes0.size() / 2);
         setTemplateBytes(d, b);
       },
       "/landmarks/0/template/png_base64",
       "the PNG data is corrupt or not an 8-bit greyscale image"},
      {"non-unit direction",
       [](json& d) {
         for (auto& x : d["landmarks"][0]["direction_c0"]) x = 2 * x.get<double>();
       },
       "/landmarks/0/direction_c0", "not a unit vector: its norm is 2 (must be 1 within 1e-06)"},
      {"zenith",
       [](json& d) {
         d["landmarks"][0]["direction_c0"] = {0, 1, 0};
         d["landmarks"][0]["azimuth_deg"] = 180;
         d["landmarks"][0]["elevation_deg"] = 90;
       },
       "/landmarks/0/direction_c0",
       "too close to straight up or down: landmarks there cannot be tracked"},
      {"azimuth disagrees",
       [](json& d) {
         d["landmarks"][0]["azimuth_deg"] = d["landmarks"][0]["azimuth_deg"].get<double>() + 0.01;
       },
       "/landmarks/0/azimuth_deg", "~does not agree with direction_c0, whose azimuth is"},
      {"elevation disagrees", [](json& d) { d["landmarks"][1]["elevation_deg"] = 89; },
       "/landmarks/1/elevation_deg", "~does not agree with direction_c0, whose elevation is"},
      {"duplicate id", [](json& d) { d["landmarks"][2]["id"] = d["landmarks"][0]["id"]; },
       "/landmarks/2/id", "duplicate id 1 (also at /landmarks/0)"},
      {"negative id", [](json& d) { d["landmarks"][0]["id"] = -1; }, "/landmarks/0/id",
       "must be between 0 and 2147483646, got -1"},
      {"quaternion",
       [](json& d) {
         d["landmarks"][0]["capture"]["R_VW"] = {2, 0, 0, 0};
       },
       "/landmarks/0/capture/R_VW",
       "not a unit quaternion (w, x, y, z): its norm is 2 (must be 1 within 1e-06)"},
      {"R_VS disagrees",
       [](json& d) {
         d["calibration"]["R_VS"][0][0] = d["calibration"]["R_VS"][0][0].get<double>() + 1e-5;
       },
       "/calibration/R_VS",
       "~does not agree with phi_SV_deg, psi_SV_deg and theta_SV_deg (largest difference"},
      {"R_VS shape", [](json& d) { d["calibration"]["R_VS"] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; },
       "/calibration/R_VS", "expected 3 rows of 3 numbers (row-major), got an array of 9"},
      {"score", [](json& d) { d["matcher"]["score"] = "sad"; }, "/matcher/score",
       "expected one of \"ssd\", \"zncc\", got \"sad\""},
      {"N too small", [](json& d) { d["matcher"]["template_size_px"] = 2; },
       "/matcher/template_size_px", "must be between 4 and 256, got 2"},
      {"compensator options", [](json& d) { d["matcher"]["max_step_deg"] = 0; }, "/matcher",
       "maxStepDeg must be positive, got 0"},
      {"camera", [](json& d) { d["camera"]["fx"] = -3; }, "/camera",
       "fx must be positive and finite, got -3"},
      {"distortion count",
       [](json& d) {
         d["camera"]["distortion_coeffs"] = {0, 0, 0};
       },
       "/camera/distortion_coeffs", "expected 4 or 5 coefficients (k1, k2, p1, p2[, k3]), got 3"},
      {"distortion model", [](json& d) { d["camera"]["distortion_model"] = "equidistant"; },
       "/camera/distortion_model",
       "expected one of \"radtan\", \"plumb_bob\", got \"equidistant\""},
      {"conventions", [](json& d) { d["conventions"]["quaternion_order"] = "xyzw"; },
       "/conventions/quaternion_order", "this reader reads \"wxyz\" only, got \"xyzw\""},
      {"units", [](json& d) { d["conventions"]["units"]["angle"] = "rad"; },
       "/conventions/units/angle", "this reader reads \"deg\" only, got \"rad\""},
      {"created_utc", [](json& d) { d["calibration"]["created_utc"] = "yesterday"; },
       "/calibration/created_utc",
       "expected an ISO 8601 UTC time such as \"2026-12-13T07:00:00Z\" (or \"\"), got "
       "\"yesterday\""},
      {"latitude", [](json& d) { d["site"]["wgs84"]["lat_deg"] = 91; }, "/site/wgs84/lat_deg",
       "must be between -90 and 90, got 91"},
      {"format", [](json& d) { d["format"] = "other"; }, "/format",
       "expected \"vantage-site\", got \"other\": not a Vantage site file"},
      {"landmarks type", [](json& d) { d["landmarks"] = json::object(); }, "/landmarks",
       "expected an array, got an object"},
      {"landmark type", [](json& d) { d["landmarks"][0] = 7; }, "/landmarks/0",
       "expected an object, got a number"},
      {"label length", [](json& d) { d["landmarks"][0]["label"] = std::string(300, 'x'); },
       "/landmarks/0/label", "string of 300 bytes, more than the limit of 256"},
      {"boolean", [](json& d) { d["landmarks"][0]["enabled"] = "yes"; }, "/landmarks/0/enabled",
       "expected true or false, got a string"},
      {"null", [](json& d) { d["site"]["viewpoint"][1] = nullptr; }, "/site/viewpoint/1",
       "expected a number, got null"},
  };
  for (const Malformed& c : cases) {
    json doc = valid;
    c.mutate(doc);
    const auto problems = problemsOfDoc(doc);
    if (c.message[0] == '~') {
      EXPECT_THAT(problems, ElementsAre(ProblemLike(c.pointer, HasSubstr(c.message.substr(1)))))
          << c.name;
    } else {
      EXPECT_THAT(problems, ElementsAre(Problem(c.pointer, c.message))) << c.name;
    }
  }
}

TEST(SiteFile, KalibrStyleFourDistortionCoefficients) {
  json doc = validDoc();
  doc["camera"]["distortion_coeffs"] = {-0.25, 0.0625, 0.001, -0.0005};
  doc["camera"]["distortion_model"] = "plumb_bob";
  const Site s = parseSite(doc.dump(), "");
  EXPECT_EQ(s.camera.distortion.p2, -0.0005);
  EXPECT_EQ(s.camera.distortion.k3, 0.0);
}

TEST(SiteFile, ReportsEveryMissingField) {
  // Every key this reader needs, removed one at a time, is reported by its pointer.
  const std::set<std::string> descriptive = {
      "/conventions/reference", "/conventions/units/image", "/conventions/frames",
      "/conventions/rotation_meaning", "/conventions/euler_meaning",
      "/conventions/quaternion_meaning", "/conventions/image", "/conventions/direction",
      "/site/wgs84",
      // optional, 0 when absent (sites before it)
      "/calibration/sensor_latency_ms",
      // optional, off when absent (sites before it)
      "/matcher/landmark_roll",
      // optional, on when absent
      "/matcher/azimuth_model", "/matcher/visual_gyro"};
  const json valid = validDoc();
  int checked = 0;
  std::function<void(const json&, const std::string&)> walk = [&](const json& v,
                                                                  const std::string& ptr) {
    if (v.is_array()) {
      for (size_t i = 0; i < v.size(); ++i) walk(v[i], ptr + "/" + std::to_string(i));
      return;
    }
    if (!v.is_object()) return;
    for (const auto& [key, child] : v.items()) {
      const std::string p = ptr + "/" + key;
      json doc = valid;
      doc[json::json_pointer(ptr)].erase(key);
      const auto problems = problemsOfDoc(doc);
      // Optional, 1 when absent (sites before it).
      const bool optional = key == "reacquisition_uniqueness";
      if (descriptive.count(p) || ptr == "/conventions/frames" || optional) {
        EXPECT_THAT(problems, SizeIs(0)) << p;
      } else {
        EXPECT_THAT(problems, Contains(Problem(p, "missing"))) << p;
        ++checked;
      }
      walk(child, p);
    }
  };
  walk(valid, "");
  EXPECT_GT(checked, 100);
}

TEST(SiteFile, SurvivesWrongTypesEverywhere) {
  // Every value replaced by values of every other type: a SiteFileError pointing at (or
  // under, or next to) it, or a valid site; never a crash or another exception.
  const json valid = validDoc();
  const json replacements[] = {nullptr, "text", json::array(),         json::object(), 1e308, -1,
                               true,    0,      json::array({1, 2, 3})};
  std::vector<std::string> pointers;
  const json flat = valid.flatten();
  for (const auto& [ptr, value] : flat.items()) pointers.push_back(ptr);
  // Containers too.
  for (const char* p : {"/site", "/camera", "/calibration", "/calibration/R_VS", "/matcher",
                        "/landmarks", "/landmarks/0", "/landmarks/0/template",
                        "/landmarks/0/capture", "/models", "/models/0", "/conventions"}) {
    pointers.push_back(p);
  }
  int refused = 0;
  for (const std::string& ptr : pointers) {
    for (const json& r : replacements) {
      json doc = valid;
      doc[json::json_pointer(ptr)] = r;
      try {
        parseSite(doc.dump(), "");
      } catch (const SiteFileError& e) {
        ++refused;
        EXPECT_FALSE(e.problems().empty());
      } catch (const std::exception& e) {
        ADD_FAILURE() << ptr << " = " << r.dump() << ": " << e.what();
      }
    }
  }
  EXPECT_GT(refused, static_cast<int>(pointers.size()) * 5);
}

TEST(SiteFile, ReportsAllProblemsAtOnce) {
  json doc = validDoc();
  doc["camera"].erase("fy");
  doc["landmarks"][0]["template"]["width"] = 49;
  doc["landmarks"][1]["enabled"] = 1;
  doc["models"][0]["path"] = "../x.gltf";
  EXPECT_THAT(problemsOfDoc(doc),
              ElementsAre(Problem("/camera/fy", "missing"),
                          Problem("/landmarks/0/template", "expected 50x50, got 49x50"),
                          Problem("/landmarks/1/enabled", "expected true or false, got a number"),
                          Problem("/models/0/path",
                                  "must stay inside the site's folder, got '..' in "
                                  "\"../x.gltf\"")));
}

TEST(SiteFile, CapsTheNumberOfProblems) {
  json doc = validDoc();
  json broken = json::array();
  for (int i = 0; i < 1000; ++i) broken.push_back(json::object());
  doc["landmarks"] = broken;
  const auto problems = problemsOfDoc(doc);
  ASSERT_EQ(problems.size(), site_limits::kMaxProblems + 1);
  EXPECT_EQ(problems.back().message,
            "... and " + std::to_string(1000 * 9 - site_limits::kMaxProblems) + " more problems");
}

TEST(SiteFile, TooManyLandmarks) {
  json doc = validDoc();
  json many = json::array();
  for (int i = 0; i < site_limits::kMaxLandmarks + 1; ++i) many.push_back(doc["landmarks"][0]);
  doc["landmarks"] = many;
  EXPECT_THAT(problemsOfDoc(doc),
              ElementsAre(Problem("/landmarks", "1001 landmarks, more than the limit of 1000")));
}

// ---------------------------------------------------------------------------------------
// Model paths: relative, inside the site's folder, nothing fetched

TEST(SiteFile, ModelPathsStayInsideTheFolder) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"../outside.gltf", "must stay inside the site's folder, got '..' in \"../outside.gltf\""},
      {"models/../../x.gltf",
       "must stay inside the site's folder, got '..' in \"models/../../x.gltf\""},
      {"/etc/passwd",
       "must be relative to the site's folder, got the absolute path "
       "\"/etc/passwd\""},
      {"C:/models/x.gltf",
       "must be relative to the site's folder, got a drive letter in \"C:/models/x.gltf\""},
      {"c:x.gltf", "must be relative to the site's folder, got a drive letter in \"c:x.gltf\""},
      {"models\\x.gltf", "must use '/' as the separator, got a backslash in \"models\\x.gltf\""},
      {"\\\\server\\share\\x.gltf",
       "must use '/' as the separator, got a backslash in \"\\\\server\\share\\x.gltf\""},
      {"http://example.com/x.gltf",
       "is a URI (\"http:\"); models are files relative to the site's folder and nothing is "
       "fetched"},
      {"file:///etc/passwd",
       "is a URI (\"file:\"); models are files relative to the site's folder and nothing is "
       "fetched"},
      {"data:model/gltf+json;base64,AAAA",
       "is a URI (\"data:\"); models are files relative to the site's folder and nothing is "
       "fetched"},
      {"models/x.gltf:stream", "must not contain ':', got \"models/x.gltf:stream\""},
      {"models//x.gltf", "has an empty path component in \"models//x.gltf\""},
      {"models/", "has an empty path component in \"models/\""},
      {"./x.gltf", "has a '.' component in \"./x.gltf\""},
      {"", "must not be empty"},
      {"a\nb.gltf", "contains a control character"},
  };
  for (const auto& [path, message] : cases) {
    json doc = validDoc();
    doc["models"][0]["path"] = path;
    EXPECT_THAT(problemsOfDoc(doc), ElementsAre(Problem("/models/0/path", message))) << path;
  }
  json doc = validDoc();
  doc["models"][1]["path"] = doc["models"][0]["path"];
  EXPECT_THAT(problemsOfDoc(doc),
              ElementsAre(Problem("/models/1/path", "the same model as /models/0/path")));
}

TEST(SiteFile, ModelPathsThroughSymbolicLinks) {
  TempDir outside, site;
  ASSERT_EQ(::mkdir((site / "models").c_str(), 0755), 0);
  writeAll(site / "models/inside.gltf", "x");
  writeAll(outside / "secret.gltf", "y");
  ASSERT_EQ(::symlink(outside.path().c_str(), (site / "escape").c_str()), 0);
  ASSERT_EQ(::symlink("models", (site / "alias").c_str()), 0);
  ASSERT_EQ(::symlink((outside / "later.gltf").c_str(), (site / "dangling.gltf").c_str()), 0);
  ASSERT_EQ(::symlink("loop", (site / "loop").c_str()), 0);
  json doc = validDoc();
  doc["models"] = {{{"path", "alias/inside.gltf"}, {"sha256", sha256Hex("x")}},
                   {{"path", "escape/secret.gltf"}, {"sha256", sha256Hex("y")}},
                   {{"path", "escape/not-there-yet.gltf"}, {"sha256", sha256Hex("z")}},
                   {{"path", "dangling.gltf"}, {"sha256", sha256Hex("z")}},
                   {{"path", "loop/x.gltf"}, {"sha256", sha256Hex("z")}},
                   {{"path", "models/new/not-there-yet.gltf"}, {"sha256", sha256Hex("z")}}};
  const auto problems = problemsOfDoc(doc, site.path());
  EXPECT_THAT(
      problems,
      ElementsAre(ProblemLike("/models/1/path", HasSubstr("must stay inside the site's folder, but "
                                                          "\"escape/secret.gltf\" resolves to")),
                  ProblemLike("/models/2/path", HasSubstr("resolves to")),
                  Problem("/models/3/path",
                          "must stay inside the site's folder, but \"dangling.gltf\" "
                          "goes through a dangling symbolic link"),
                  Problem("/models/4/path",
                          "must stay inside the site's folder, but \"loop/x.gltf\" goes "
                          "through a dangling symbolic link")));
  // Without a folder, only the path's own form is checked.
  EXPECT_THAT(problemsOfDoc(doc, ""), SizeIs(0));
}

TEST(SiteFile, ValidateChecksTheModelFiles) {
  TempDir dir;
  Site site = makeSite(8, 2, 3);
  ASSERT_EQ(::mkdir((dir / "models").c_str(), 0755), 0);
  writeAll(dir / "models/city.gltf", "city");
  site.models = {{"models/city.gltf", sha256Hex("city")},
                 {"models/terrain.glb", sha256Hex("terrain")},
                 {"models/changed.glb", sha256Hex("before")}};
  writeAll(dir / "models/changed.glb", "after");
  saveSite(site, dir / "site.json");
  EXPECT_THAT(validateSite(dir / "site.json"),
              ElementsAre(ProblemLike("/models/1/path", HasSubstr("no such file")),
                          Problem("/models/2/sha256", "does not match the file, which hashes to " +
                                                          sha256Hex("after"))));
  // loadSite does not read models: the runtime does not need them.
  EXPECT_NO_THROW(loadSite(dir / "site.json"));
  writeAll(dir / "site.json", "{");
  EXPECT_THAT(validateSite(dir / "site.json"),
              ElementsAre(ProblemLike("", HasSubstr("invalid JSON"))));
}

// ---------------------------------------------------------------------------------------
// Hostile files

TEST(SiteFile, HostileJson) {
  EXPECT_THAT(problemsOf(""), ElementsAre(ProblemLike("", StartsWith("invalid JSON: "))));
  EXPECT_THAT(problemsOf("null"), ElementsAre(Problem("", "expected an object, got null")));
  EXPECT_THAT(problemsOf("[]"), ElementsAre(Problem("", "expected an object, got an array")));
  EXPECT_THAT(problemsOf("{}"), ElementsAre(Problem("/format", "missing")));
  EXPECT_THAT(problemsOf("{\"format\": 1e999}"),
              ElementsAre(ProblemLike("/format", HasSubstr("number overflow parsing '1e999'"))));
  EXPECT_THAT(problemsOf("{\"format\": \"vantage-site\", \"format\": \"vantage-site\"}"),
              ElementsAre(Problem("/format",
                                  "duplicate key (each key may appear once per "
                                  "object)")));
  EXPECT_THAT(problemsOf("{\"a\": [1, {\"b\": tru}]}"),
              ElementsAre(ProblemLike("/a/1/b", StartsWith("invalid JSON: parse error at line "
                                                           "1, column 20"))));
  EXPECT_THAT(problemsOf("{\"format\": \"\xff\"}"),
              ElementsAre(ProblemLike("/format", HasSubstr("ill-formed UTF-8"))));

  // Deep nesting stops at the limit, with the pointer of the level that went too deep.
  std::string deepPointer;
  for (int i = 0; i < site_limits::kMaxNestingDepth; ++i) deepPointer += "/0";
  EXPECT_THAT(problemsOf(std::string(1000000, '[')),
              ElementsAre(Problem(deepPointer, "nested deeper than 32 levels")));
  std::string deepObjects;
  for (int i = 0; i < 100000; ++i) deepObjects += "{\"a\":";
  EXPECT_THAT(problemsOf(deepObjects),
              ElementsAre(ProblemLike(StartsWith("/a/a/a"), "nested deeper than 32 levels")));

  // Many small values, long strings and keys.
  std::string many = "[0";
  for (size_t i = 0; i < site_limits::kMaxJsonValues; ++i) many += ",0";
  many += "]";
  EXPECT_THAT(problemsOf(many), ElementsAre(Problem("/199999", "more than 200000 JSON values")));
  EXPECT_THAT(
      problemsOf("{\"s\": \"" + std::string(3 << 20, 'x') + "\"}"),
      ElementsAre(Problem("/s", "string of 3145728 bytes, more than the limit of 2097152")));
  EXPECT_THAT(problemsOf("{\"" + std::string(300, 'k') + "\": 1}"),
              ElementsAre(ProblemLike("", StartsWith("key of 300 bytes"))));
  // Pointers escape '/' and '~' (RFC 6901).
  EXPECT_THAT(problemsOf("{\"a/b~c\": 1, \"a/b~c\": 2}"),
              ElementsAre(ProblemLike("/a~1b~0c", StartsWith("duplicate key"))));
}

TEST(SiteFile, RefusesOversizedFilesBeforeReadingThem) {
  TempDir dir;
  const std::string path = dir / "huge.json";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(site_limits::kMaxFileBytes) + 1), 0);  // sparse
  ::close(fd);
  try {
    loadSite(path);
    FAIL() << "expected SiteFileError";
  } catch (const SiteFileError& e) {
    EXPECT_THAT(e.problems(),
                ElementsAre(Problem("",
                                    "the file is 67108865 bytes, more than the limit of "
                                    "67108864")));
    EXPECT_EQ(e.file(), path);
  }
  EXPECT_THAT(problemsOf(std::string(site_limits::kMaxFileBytes + 1, ' ')),
              ElementsAre(Problem("",
                                  "the document is 67108865 bytes, more than the limit of "
                                  "67108864")));
}

TEST(SiteFile, RefusesWhatIsNotARegularFile) {
  TempDir dir;
  auto problemsLoading = [](const std::string& path) {
    try {
      loadSite(path);
    } catch (const SiteFileError& e) {
      return e.problems();
    }
    return std::vector<SiteProblem>{};
  };
  EXPECT_THAT(problemsLoading(dir.path()), ElementsAre(Problem("", "not a regular file")));
  EXPECT_THAT(problemsLoading("/dev/zero"), ElementsAre(Problem("", "not a regular file")));
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);  // must not block on open
  EXPECT_THAT(problemsLoading(dir / "fifo"), ElementsAre(Problem("", "not a regular file")));
  EXPECT_THAT(problemsLoading(dir / "missing.json"),
              ElementsAre(Problem("", "cannot open: No such file or directory")));
}

TEST(SiteFile, ErrorTextNamesTheFileAndPointer) {
  TempDir dir;
  json doc = validDoc();
  doc["landmarks"][0]["template"]["width"] = 49;
  doc["camera"].erase("fx");
  writeAll(dir / "site.json", doc.dump());
  try {
    loadSite(dir / "site.json");
    FAIL() << "expected SiteFileError";
  } catch (const SiteFileError& e) {
    EXPECT_EQ(std::string(e.what()), dir / "site.json: /camera/fx: missing\n" + dir.path() +
                                         "/site.json: /landmarks/0/template: expected 50x50, "
                                         "got 49x50");
  }
  try {
    parseSite("[]", "");
    FAIL() << "expected SiteFileError";
  } catch (const SiteFileError& e) {
    EXPECT_STREQ(e.what(), "expected an object, got an array");
  }
}

// ---------------------------------------------------------------------------------------
// Writing refuses sites that would not load back

TEST(SiteFile, SerializeRefusesInvalidSites) {
  std::mt19937 rng(4);
  auto problemsWriting = [](const Site& s) {
    try {
      serializeSite(s);
    } catch (const SiteFileError& e) {
      return e.problems();
    }
    return std::vector<SiteProblem>{};
  };
  const Site valid = makeSite(50, 2, 9);
  Site s = valid;
  s.camera.fx = std::nan("");
  EXPECT_THAT(problemsWriting(s), ElementsAre(Problem("/camera/fx", "not a finite number (nan)")));
  s = valid;
  s.landmarks[1].tmpl = noise(50, 49, rng);
  EXPECT_THAT(problemsWriting(s),
              ElementsAre(Problem("/landmarks/1/template", "expected 50x50, got 49x50")));
  s = valid;
  s.landmarks[0].tmpl = noise(50, 50, rng, CV_8UC3);
  EXPECT_THAT(problemsWriting(s),
              ElementsAre(Problem("/landmarks/0/template",
                                  "must be an 8-bit greyscale image (CV_8UC1), got type 16")));
  s = valid;
  s.landmarks[0].tmpl.release();
  EXPECT_THAT(problemsWriting(s),
              ElementsAre(Problem("/landmarks/0/template",
                                  "must be an 8-bit greyscale image (CV_8UC1), got an empty "
                                  "image")));
  s = valid;
  s.landmarks[0].captureR_VW = 2 * Mat3::Identity();
  EXPECT_THAT(problemsWriting(s), ElementsAre(Problem("/landmarks/0/capture/R_VW",
                                                      "captureR_VW is not a rotation matrix")));
  s = valid;
  s.name = "bad \xff UTF-8";
  EXPECT_THAT(problemsWriting(s), ElementsAre(Problem("/site/name", "not valid UTF-8")));
  s = valid;
  s.landmarks[1].id = s.landmarks[0].id;
  EXPECT_THAT(problemsWriting(s),
              ElementsAre(Problem("/landmarks/1/id", "duplicate id 1 (also at /landmarks/0)")));
  s = valid;
  s.matcher.compensator.minReliable = 0;
  EXPECT_THAT(problemsWriting(s),
              ElementsAre(Problem("/matcher/min_reliable", "must be between 1 and 1000, got 0")));
  s = valid;
  s.landmarks[0].directionC0 *= 1.01;
  EXPECT_THAT(problemsWriting(s), ElementsAre(ProblemLike("/landmarks/0/direction_c0",
                                                          StartsWith("not a unit vector"))));

  // saveSite checks model paths against the target folder, and writes nothing then.
  TempDir dir;
  s = valid;
  s.models = {{"../elsewhere.gltf", sha256Hex("x")}};
  EXPECT_THROW(saveSite(s, dir / "site.json"), SiteFileError);
  EXPECT_FALSE(exists(dir / "site.json"));
}

// ---------------------------------------------------------------------------------------
// The JSON Schema agrees with what is written

TEST(SiteFile, SchemaAcceptsWrittenFilesAndRefusesBrokenOnes) {
  if (std::system("python3 -c 'import jsonschema' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 with jsonschema is not installed";
  }
  TempDir dir;
  saveSite(makeSite(50, 3, 1), dir / "a.json");
  Site noExtras = makeSite(8, 1, 2);
  noExtras.wgs84.reset();
  noExtras.models.clear();
  saveSite(noExtras, dir / "b.json");
  json doc = validDoc();
  doc["landmarks"][0]["template"]["width"] = "50";
  writeAll(dir / "c.json", doc.dump());
  doc = validDoc();
  doc["models"][0]["path"] = "/etc/passwd";
  writeAll(dir / "d.json", doc.dump());
  // One line per file: 1 when it validates against the schema, 0 when not.
  const std::string cmd =
      "python3 -c 'import json, sys, jsonschema\n"
      "v = jsonschema.Draft202012Validator(json.load(open(sys.argv[1])))\n"
      "for f in sys.argv[2:]: print(int(v.is_valid(json.load(open(f)))))' '" +
      std::string(VANTAGE_SOURCE_DIR) + "/docs/site.schema.json' '" + (dir / "a.json") + "' '" +
      (dir / "b.json") + "' '" + kFixtures + "/site_1_0.json' '" + (dir / "c.json") + "' '" +
      (dir / "d.json") + "'";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buffer[256];
    while (std::fgets(buffer, sizeof buffer, p)) out += buffer;
    ::pclose(p);
  }
  EXPECT_EQ(out, "1\n1\n1\n0\n0\n");
}

// ---------------------------------------------------------------------------------------
// Saving is atomic: a writer killed at any moment leaves a complete old or new file

TEST(SiteFileKill, KilledSaveLeavesACompleteFile) {
  TempDir dir;
  const std::string path = dir / "site.json";
  // About 1 MB each: 200 landmarks with 64 x 64 noise templates.
  const Site a = makeSite(64, 200, 21), b = makeSite(64, 200, 22);
  const std::string textA = serializeSite(a), textB = serializeSite(b);
  ASSERT_GT(textA.size(), 1000000u);
  saveSite(a, path);
  saveSite(b, path);  // path = B, path.bak = A

  // 1. A writer stopped for certain half-way through the temporary file, then killed.
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    AtomicWriteOptions o;
    o.chunkBytes = 4096;
    o.onProgress = [&](size_t written, size_t total) {
      if (written >= total / 2) {
        (void)!::write(ready[1], "x", 1);
        for (;;) ::pause();
      }
    };
    try {
      saveSite(a, path, o);
    } catch (...) {
    }
    ::_exit(1);
  }
  ::close(ready[1]);  // so that the read ends if the child exits without writing
  char c = 0;
  const ssize_t got = ::read(ready[0], &c, 1);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(ready[0]);
  ASSERT_EQ(got, 1) << "the writer did not reach the middle of the file";
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(readAll(path), textB);
  EXPECT_EQ(readAll(path + ".bak"), textA);
  EXPECT_NO_THROW(loadSite(path));
  int partial = 0;
  for (const std::string& n : listDir(dir.path())) {
    if (n.rfind(".site.json.tmp-", 0) == 0) {
      ++partial;
      EXPECT_LT(readAll(dir / n).size(), textA.size());
      ::unlink((dir / n).c_str());
    }
  }
  EXPECT_EQ(partial, 1);  // the half-written temporary, never the target

  // 2. A writer saving A and B in a loop, killed at arbitrary moments.
  std::mt19937 rng(5);
  int sawA = 0, sawB = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const pid_t writer = ::fork();
    ASSERT_GE(writer, 0);
    if (writer == 0) {
      try {
        for (int i = 0;; ++i) saveSite(i % 2 ? b : a, path);
      } catch (...) {
      }
      ::_exit(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20 + rng() % 150));
    ::kill(writer, SIGKILL);
    ::waitpid(writer, &status, 0);
    const std::string now = readAll(path);
    const bool isA = now == textA, isB = now == textB;
    EXPECT_TRUE(isA || isB) << "trial " << trial << ": " << now.size() << " bytes";
    sawA += isA;
    sawB += isB;
    const std::string bak = readAll(path + ".bak");
    EXPECT_TRUE(bak == textA || bak == textB) << "trial " << trial;
    if (trial % 4 == 0) {
      EXPECT_NO_THROW(loadSite(path));
      EXPECT_NO_THROW(loadSite(path + ".bak"));
    }
  }
  RecordProperty("saw_a", sawA);
  RecordProperty("saw_b", sawB);
}

}  // namespace
}  // namespace vantage

namespace vantage {
namespace {

TEST(SiteFile, SensorLatencyRoundTripsIsOptionalAndRangeChecked) {
  json doc = validDoc();
  doc["calibration"]["sensor_latency_ms"] = 9.75;
  const Site withLag = parseSite(doc.dump(), "");
  EXPECT_DOUBLE_EQ(withLag.calibration.sensorLatencyMs, 9.75);
  EXPECT_EQ(withLag.calibration.sensorLatencyNs(), 9'750'000);

  // Saved and loaded again, it is kept.
  TempDir dir;
  const std::string path = dir / "site.json";
  saveSite(withLag, path);
  EXPECT_DOUBLE_EQ(loadSite(path).calibration.sensorLatencyMs, 9.75);

  // Sites written before it have none: no latency.
  doc["calibration"].erase("sensor_latency_ms");
  EXPECT_DOUBLE_EQ(parseSite(doc.dump(), "").calibration.sensorLatencyMs, 0.0);

  doc["calibration"]["sensor_latency_ms"] = 900.0;
  EXPECT_THAT(problemsOfDoc(doc), ElementsAre(Problem("/calibration/sensor_latency_ms",
                                                      "must be between -500 and 500, got 900")));
  doc["calibration"]["sensor_latency_ms"] = "10";
  EXPECT_THAT(problemsOfDoc(doc), ElementsAre(Problem("/calibration/sensor_latency_ms",
                                                      "expected a number, got a string")));
}

TEST(SiteFile, LandmarkRollRoundTripsAndIsOptional) {
  json doc = validDoc();
  doc["matcher"]["landmark_roll"] = true;
  const Site on = parseSite(doc.dump(), "");
  EXPECT_TRUE(on.matcher.compensator.landmarkRoll);
  TempDir dir;
  const std::string path = dir / "site.json";
  saveSite(on, path);
  EXPECT_TRUE(loadSite(path).matcher.compensator.landmarkRoll);
  // Sites written before it keep their behaviour: off, the default.
  doc["matcher"].erase("landmark_roll");
  EXPECT_FALSE(parseSite(doc.dump(), "").matcher.compensator.landmarkRoll);
  doc["matcher"]["landmark_roll"] = "yes";
  EXPECT_THAT(problemsOfDoc(doc), ElementsAre(Problem("/matcher/landmark_roll",
                                                      "expected true or false, got a string")));
}

TEST(SiteFile, AzimuthModelAndVisualGyroRoundTripAndAreOnWhenAbsent) {
  for (const std::string key : {"azimuth_model", "visual_gyro"}) {
    SCOPED_TRACE(key);
    auto flag = [&](const Site& site) {
      const CompensatorOptions& c = site.matcher.compensator;
      return key == "azimuth_model" ? c.azimuthModel : c.visualGyro;
    };
    json doc = validDoc();
    doc["matcher"][key] = false;
    const Site off = parseSite(doc.dump(), "");
    EXPECT_FALSE(flag(off));
    TempDir dir;
    const std::string path = dir / "site.json";
    saveSite(off, path);
    EXPECT_FALSE(flag(loadSite(path)));
    // Sites written before it get the runtime's default: on.
    doc["matcher"].erase(key);
    EXPECT_TRUE(flag(parseSite(doc.dump(), "")));
    doc["matcher"][key] = 1;
    EXPECT_THAT(problemsOfDoc(doc),
                ElementsAre(Problem("/matcher/" + key, "expected true or false, got a number")));
  }
}

}  // namespace
}  // namespace vantage
