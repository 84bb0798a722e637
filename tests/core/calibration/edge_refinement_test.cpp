// theta_SV from image edges (core/calibration/edge_refinement.h): synthesise views at known
// orientations with a known mounting, calibrate at the aligned pose with theta_SV 0 as the
// operator does, fit, and compare with the mounting. On a scene whose model is exact, then
// with tracing errors and a drifting sensor added, then on the demo model (traced by hand on
// city.exr) with the bound measured on it (docs/calibration.md).
#include "core/calibration/edge_refinement.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "core/sensor/panorama.h"
#include "core/site/site_file.h"
#include "tests/core/calibration/box_scene.h"
#include "tests/core/test_seeds.h"

namespace vantage {
namespace {

constexpr double kAlignedAzimuthDeg = -70.0;

struct Pose {
  double rollDeg, pitchDeg, azimuthDeg;
};

struct Mount {
  EulerZXY sv;  // R_SV
  double thetaTWDeg;
};

// Two mountings (theta_SV of either sign) and two sets of views: tilted both ways about the
// aligned azimuth, and mostly pitched over a wider range.
const Mount kMounts[] = {{{1.5, -2.5, -2.9}, 25.0}, {{-2.0, 1.2, 2.4}, -140.0}};
const std::vector<Pose> kTilted = {{-12, -6, -100}, {12, 8, -90}, {10, -8, -80},  {-10, 10, -65},
                                   {0, 12, -55},    {14, 0, -45}, {-14, -4, -75}, {8, 12, -95},
                                   {-8, 6, -60},    {12, -4, -70}};
const std::vector<Pose> kPitched = {{-3, -10, -110}, {3, 12, -95},  {-3, 10, -80}, {3, -10, -65},
                                    {-3, 12, -50},   {3, -10, -35}, {0, 14, -60},  {0, -8, -85}};

struct Scene {
  CameraIntrinsics camera;
  std::vector<Wireframe> models;
  std::vector<cv::Mat> frames;  // one per pose, the true view
};

// The views of `poses` with the sensor mounted as `m` (its output exact unless the azimuth
// error is given: degrees per view index), and the operator's calibration: aligned at
// kAlignedAzimuthDeg, theta_SV 0.
std::vector<EdgeView> viewsFor(const Scene& scene, const std::vector<Pose>& poses, const Mount& m,
                               double azimuthErrorDegPerView = 0.0) {
  const Mat3 R_VS = fromEuler(m.sv).transpose();
  std::vector<EdgeView> views;
  for (size_t i = 0; i < poses.size(); ++i) {
    const Pose& p = poses[i];
    const Mat3 R_VW = fromEuler(p.rollDeg, p.pitchDeg, p.azimuthDeg);
    const double error = azimuthErrorDegPerView * static_cast<double>(i);
    const Mat3 R_ST = sensorReading(R_VS, m.thetaTWDeg + error, R_VW);
    views.push_back(
        makeEdgeView(static_cast<int64_t>(i) * 2'000'000'000, scene.frames[i], R_ST, p.azimuthDeg));
  }
  return views;
}

SensorCalibration operatorCalibration(const Mount& m) {
  const Mat3 R_VS = fromEuler(m.sv).transpose();
  return SensorCalibration::fromAlignment(
      kAlignedAzimuthDeg, sensorReading(R_VS, m.thetaTWDeg, Ry(kAlignedAzimuthDeg)), 0.0);
}

const test::BoxScene& boxScene() {
  static const test::BoxScene scene;
  return scene;
}

Scene renderBoxes(const std::vector<Pose>& poses, const Wireframe& model) {
  Scene s;
  s.camera = CameraIntrinsics::paperCamera();
  s.models = {model};
  const PinholeCamera camera(s.camera);
  for (size_t i = 0; i < poses.size(); ++i) {
    const Pose& p = poses[i];
    s.frames.push_back(boxScene().render(camera, fromEuler(p.rollDeg, p.pitchDeg, p.azimuthDeg),
                                         2.0, static_cast<uint32_t>(i + 1)));
  }
  return s;
}

// Each segment's ends moved across it by up to maxDeg (a hand tracing's error).
Wireframe traced(const Wireframe& exact, double maxDeg, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-maxDeg, maxDeg);
  Wireframe w = exact;
  for (WireframeSegment& s : w.segments) {
    const Vec3 normal = s.aW.cross(s.bW).normalized();  // of the plane through the viewpoint
    auto move = [&](Vec3& p) {
      p = Eigen::AngleAxisd(degToRad(u(rng)), p.cross(normal).normalized()) * p;
    };
    move(s.aW);
    move(s.bW);
  }
  return w;
}

TEST(EdgeScore, IsSmallWhereTheExactModelIsDrawnAndGrowsWithAnError) {
  const std::vector<Pose> poses = {kTilted[0], kTilted[1]};
  const Scene s = renderBoxes(poses, boxScene().model());
  const PinholeCamera camera(s.camera);
  for (size_t i = 0; i < poses.size(); ++i) {
    const Mat3 R = fromEuler(poses[i].rollDeg, poses[i].pitchDeg, poses[i].azimuthDeg);
    const cv::Mat smoothed = smoothedForAlignment(s.frames[i]);
    const EdgeScore right = edgeScore(s.models, camera, R, Vec3::Zero(), smoothed);
    const EdgeScore off = edgeScore(s.models, camera, Ry(0.3) * R, Vec3::Zero(), smoothed);
    std::printf("view %zu: score %.3f px at the truth, %.3f px 0.3 deg off (%d samples)\n", i,
                right.meanPx, off.meanPx, right.samples);
    EXPECT_GT(right.samples, 100);
    EXPECT_LT(right.meanPx, 1.5);
    EXPECT_GT(off.meanPx, right.meanPx + 2.0);
  }
}

TEST(EdgeRefinement, RecoversThetaSVWhereTheModelIsExact) {
  for (const auto* poses : {&kTilted, &kPitched}) {
    const Scene s = renderBoxes(*poses, boxScene().model());
    for (const Mount& m : test::testCases(kMounts)) {
      EdgeFitOptions o;
      o.azimuthModel = EdgeAzimuthModel::kNone;  // the sensor is exact here
      const EdgeFit f = fitToEdges(s.camera, operatorCalibration(m), viewsFor(s, *poses, m),
                                   s.models, Vec3::Zero(), o);
      ASSERT_TRUE(f.ok) << f.problem;
      const double error = f.calibration.thetaSVDeg - m.sv.azimuthDeg;
      std::printf("%s, theta_SV %+.1f: error %+.4f deg, sigma %.4f, score %.2f -> %.2f px\n",
                  poses == &kTilted ? "tilted" : "pitched", m.sv.azimuthDeg, error,
                  f.thetaSVSigmaDeg, f.scoreBefore.meanPx, f.scoreAfter.meanPx);
      EXPECT_LT(std::abs(error), 0.03);
      EXPECT_LT(std::abs(error), 3.0 * f.thetaSVSigmaDeg + 0.01);
      EXPECT_LT(f.scoreAfter.meanPx, 0.7);
      // theta_TW followed by eq. (11): the aligned view is still exact.
      EXPECT_LT(
          rotationAngleDeg(f.calibration.viewFromSensor(sensorReading(
                               fromEuler(m.sv).transpose(), m.thetaTWDeg, Ry(kAlignedAzimuthDeg))),
                           Ry(kAlignedAzimuthDeg)),
          1e-9);
    }
  }
}

TEST(EdgeRefinement, EachSegmentsOwnErrorIsFittedSoTracingErrorsDoNotBiasThetaSV) {
  // The model traced with errors up to 0.2 deg at each end: the images are unchanged.
  const Wireframe model = traced(boxScene().model(), 0.2, 7);
  const Scene s = renderBoxes(kPitched, model);
  const Mount& m = kMounts[0];
  double errorWithout = 0.0, errorWith = 0.0;
  for (int terms : {0, 2}) {
    EdgeFitOptions o;
    o.azimuthModel = EdgeAzimuthModel::kNone;
    o.segmentTerms = terms;
    const EdgeFit f = fitToEdges(s.camera, operatorCalibration(m), viewsFor(s, kPitched, m),
                                 s.models, Vec3::Zero(), o);
    ASSERT_TRUE(f.ok) << f.problem;
    (terms == 0 ? errorWithout : errorWith) = f.calibration.thetaSVDeg - m.sv.azimuthDeg;
    std::printf("segment terms %d: error %+.3f deg, sigma %.3f\n", terms,
                f.calibration.thetaSVDeg - m.sv.azimuthDeg, f.thetaSVSigmaDeg);
  }
  EXPECT_GT(std::abs(errorWithout), 0.1);
  EXPECT_LT(std::abs(errorWith), 0.05);
}

TEST(EdgeRefinement, TheSensorsAzimuthErrorIsFittedAsDriftAndScale) {
  // The sensor's azimuth off by 0.08 deg more at each view (a drift in time): left in, it
  // moves the lines sideways; the drift-and-turn model takes it out.
  const Scene s = renderBoxes(kTilted, boxScene().model());
  const Mount& m = kMounts[1];
  double errorNone = 0.0, errorModelled = 0.0;
  for (EdgeAzimuthModel model : {EdgeAzimuthModel::kNone, EdgeAzimuthModel::kDriftAndTurn}) {
    EdgeFitOptions o;
    o.azimuthModel = model;
    const EdgeFit f = fitToEdges(s.camera, operatorCalibration(m), viewsFor(s, kTilted, m, 0.08),
                                 s.models, Vec3::Zero(), o);
    ASSERT_TRUE(f.ok) << f.problem;
    const double error = f.calibration.thetaSVDeg - m.sv.azimuthDeg;
    (model == EdgeAzimuthModel::kNone ? errorNone : errorModelled) = error;
    std::printf("azimuth model %d: error %+.3f deg, sigma %.3f, score after %.2f px\n",
                static_cast<int>(model), error, f.thetaSVSigmaDeg, f.scoreAfter.meanPx);
  }
  EXPECT_LT(std::abs(errorModelled), 0.03);
  EXPECT_LT(std::abs(errorModelled), std::abs(errorNone));
}

TEST(EdgeRefinement, SaysWhatIsMissing) {
  const std::vector<Pose> level = {{0, 0, -100}, {0, 0, -80}, {0, 0, -60}, {0, 0, -40}};
  const Scene s = renderBoxes(level, boxScene().model());
  const Mount& m = kMounts[0];
  const std::vector<EdgeView> views = viewsFor(s, level, m);
  EdgeFit f =
      fitToEdges(s.camera, operatorCalibration(m), {views[0], views[1]}, s.models, Vec3::Zero());
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.problem.find("2 view(s) kept, at least 4"), std::string::npos) << f.problem;
  f = fitToEdges(s.camera, operatorCalibration(m), views, s.models, Vec3::Zero());
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.problem.find("lean at most"), std::string::npos) << f.problem;
  std::vector<EdgeView> flat = views;
  for (EdgeView& v : flat) v.smoothed = cv::Mat(v.smoothed.size(), CV_32F, cv::Scalar(128));
  f = fitToEdges(s.camera, operatorCalibration(m), flat, s.models, Vec3::Zero());
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.problem.find("meets only 0 image edges"), std::string::npos) << f.problem;
  EdgeFitOptions bad;
  bad.searchPx = {};
  EXPECT_NE(fitToEdges(s.camera, operatorCalibration(m), views, s.models, Vec3::Zero(), bad)
                .problem.find("searchPx"),
            std::string::npos);
}

TEST(EdgeRefinement, DemoModelOnCityViewsWithinTheMeasuredBound) {
  // The demo spot: its model traced by hand from city.exr, views rendered from the panorama.
  const std::string source = VANTAGE_SOURCE_DIR;
  const Site site = loadSite(source + "/projects/demo/site.json");
  Scene s;
  s.camera = site.camera;
  s.models = {loadWireframe(source + "/models/portland-rooftop.gltf")};
  const auto pano =
      std::make_shared<const Panorama>(Panorama::load(std::string(VANTAGE_DATA_DIR) + "/city.exr"));
  const PanoramaCamera renderer(pano, site.camera);
  for (const auto* poses : {&kTilted, &kPitched}) {
    s.frames.clear();
    for (size_t i = 0; i < poses->size(); ++i) {
      const Pose& p = (*poses)[i];
      cv::Mat frame = renderer.render(fromEuler(p.rollDeg, p.pitchDeg, p.azimuthDeg));
      cv::Mat noise(frame.size(), CV_16S);
      cv::randn(noise, 0.0, 2.0);
      cv::Mat noisy;
      cv::add(frame, noise, noisy, cv::noArray(), CV_8U);
      s.frames.push_back(noisy);
    }
    for (const Mount& m : test::testCases(kMounts)) {
      const EdgeFit f = fitToEdges(s.camera, operatorCalibration(m), viewsFor(s, *poses, m),
                                   s.models, site.viewpointW);
      ASSERT_TRUE(f.ok) << f.problem;
      const double error = f.calibration.thetaSVDeg - m.sv.azimuthDeg;
      std::printf("demo, %s, theta_SV %+.1f: error %+.3f deg, sigma %.3f, score %.2f -> %.2f px\n",
                  poses == &kTilted ? "tilted" : "pitched", m.sv.azimuthDeg, error,
                  f.thetaSVSigmaDeg, f.scoreBefore.meanPx, f.scoreAfter.meanPx);
      EXPECT_LT(std::abs(error), 0.1);
      EXPECT_LT(std::abs(error), 3.0 * f.thetaSVSigmaDeg);
    }
  }
}

}  // namespace
}  // namespace vantage
