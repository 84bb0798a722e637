// Timings of one frame's matching of 10 landmarks (N = 50, m = 5, n = 3, SSD) with the
// template's in-plane rotation measured as well (core/vision/template_rotation.h), against the
// plain matcher and against the plain matcher followed by OpenCV's ECC with a Euclidean motion
// (cv::findTransformECC) in the same run. Every benchmark first checks the known answers: the
// templates were cut 0.4 deg rotated against the prediction.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <vector>

#include "core/vision/template_matcher.h"
#include "core/vision/template_rotation.h"

namespace vantage {
namespace {

const cv::Size kTemplateSize(50, 50);
const cv::Size kTargetSize(60, 56);
constexpr double kPredictedRollDeg = 7.3;
constexpr double kRotationDeg = 0.4;  // the templates' rotation against the prediction
constexpr int kLandmarks = 10;

cv::Mat texturedFrame(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  cv::Mat1f f(480, 640);
  for (float& v : f) v = noise(rng);
  cv::GaussianBlur(f, f, cv::Size(0, 0), 1.5);
  cv::Scalar mean, stddev;
  cv::meanStdDev(f, mean, stddev);
  cv::Mat frame;
  f.convertTo(frame, CV_8U, 35.0 / stddev[0], 120.0 - 35.0 * mean[0] / stddev[0]);
  return frame;
}

Eigen::Matrix2d rollAxes(double rollDeg) {
  const double c = std::cos(degToRad(rollDeg)), s = std::sin(degToRad(rollDeg));
  Eigen::Matrix2d axes;
  axes << c, -s, s, c;
  return axes;
}

struct Frame {
  cv::Mat image;
  std::vector<Vec2> predictions;
  std::vector<cv::Mat> templates;
  std::vector<RotationTemplate> prepared;
  Eigen::Matrix2d axes = rollAxes(kPredictedRollDeg);
};

const Frame& frame() {
  static const Frame f = [] {
    Frame fr;
    fr.image = texturedFrame(2002);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> shift(-2.0, 2.0);
    for (int i = 0; i < kLandmarks; ++i) {
      const Vec2 predicted(80.0 + 120.0 * (i % 5), 150.0 + 180.0 * (i / 5));
      cv::Mat tmpl;
      // Cut at roll + rotation: in the target sampled at the roll it appears rotated by it.
      sampleRotatedPatch(fr.image, predicted + Vec2(shift(rng), shift(rng)),
                         kPredictedRollDeg + kRotationDeg, kTemplateSize, tmpl);
      fr.predictions.push_back(predicted);
      fr.templates.push_back(tmpl);
      fr.prepared.push_back(prepareRotationTemplate(tmpl));
    }
    return fr;
  }();
  return f;
}

enum class Refine { kNone, kVantage, kOpenCvEcc };

// One frame's step; angles (deg, the content's rotation in the target) where refined.
void step(const Frame& f, Refine refine, std::vector<double>& anglesDeg) {
  thread_local cv::Mat target;
  anglesDeg.assign(f.predictions.size(), 0.0);
  for (size_t i = 0; i < f.predictions.size(); ++i) {
    if (!sampleAffinePatch(f.image, f.predictions[i], f.axes, kTargetSize, target)) continue;
    const MatchResult m = matchTemplate(target, f.templates[i], MatchOptions{});
    if (refine == Refine::kVantage) {
      const RotationMatch r =
          refineMatchWithRotation(f.image, f.predictions[i], f.axes, f.prepared[i], m.offsetPx);
      anglesDeg[i] = r.converged() ? r.angleDeg : NAN;
    } else if (refine == Refine::kOpenCvEcc) {
      // ECC on the target, from the integer peak (its warp maps template to target pixels).
      const int x0 = static_cast<int>(std::lround(m.offsetPx.x())) + 5;
      const int y0 = static_cast<int>(std::lround(m.offsetPx.y())) + 3;
      cv::Mat warp =
          (cv::Mat_<float>(2, 3) << 1, 0, static_cast<float>(x0), 0, 1, static_cast<float>(y0));
      try {
        cv::findTransformECC(
            f.templates[i], target, warp, cv::MOTION_EUCLIDEAN,
            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 1e-4),
            cv::noArray(), 1);
        anglesDeg[i] = radToDeg(std::atan2(warp.at<float>(1, 0), warp.at<float>(0, 0)));
      } catch (const cv::Exception&) {
        anglesDeg[i] = NAN;
      }
    }
  }
}

void run(benchmark::State& state, Refine refine) {
  const Frame& f = frame();
  std::vector<double> angles;
  step(f, refine, angles);
  if (refine != Refine::kNone) {
    for (size_t i = 0; i < angles.size(); ++i) {
      if (!(std::abs(angles[i] - kRotationDeg) < 0.1)) {
        char message[120];
        std::snprintf(message, sizeof message, "landmark %zu: angle %.3f deg, true %.3f", i,
                      angles[i], kRotationDeg);
        state.SkipWithError(message);
        return;
      }
    }
  }
  for (int k = 0; k < 300; ++k) step(f, refine, angles);  // warm up
  for (auto _ : state) {
    step(f, refine, angles);
    benchmark::DoNotOptimize(angles.data());
  }
  state.SetItemsProcessed(state.iterations() * kLandmarks);
}

void BM_Rotation10_PlainMatcher(benchmark::State& state) { run(state, Refine::kNone); }
void BM_Rotation10_WithRoll(benchmark::State& state) { run(state, Refine::kVantage); }
void BM_Rotation10_OpenCvEcc(benchmark::State& state) { run(state, Refine::kOpenCvEcc); }

BENCHMARK(BM_Rotation10_PlainMatcher)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Rotation10_WithRoll)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_Rotation10_OpenCvEcc)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace vantage
