// Timings of one frame's landmark detection (paper 3.4: 10 landmarks, N = 50, m = 5, n = 3,
// SSD) with Vantage's matcher and with an OpenCV baseline, and of a +-50 px reacquisition.
//
// Run: build/bench/vantage_bench (add --benchmark_filter=Correct10 for the headline pair).
// Every benchmark first checks that its step finds the known answers, then warms up (a fresh
// process runs OpenCV 2-3x slower until glibc's malloc thresholds have grown), and reports
// the median of 10 repetitions.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "core/vision/template_matcher.h"

namespace vantage {
namespace {

const cv::Size kTemplateSize(50, 50);  // N x N
const cv::Size kTargetSize(60, 56);    // (N + 2m) x (N + 2n), m = 5, n = 3
constexpr int kSearchU = 5, kSearchV = 3;
constexpr double kRollDeg = 7.3;
constexpr int kLandmarks = 10;
constexpr int kReacquirePx = 50;  // +-50 px: a 150 x 150 target

// A 640 x 480 frame of smoothed seeded noise, textured like rock or foliage at a distance.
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

// Image position of offset (du, dv) in the roll-removed frame around centre (eq. (1)).
Vec2 rollRemovedToImage(const Vec2& centre, double rollDeg, double du, double dv) {
  const double c = std::cos(degToRad(rollDeg)), s = std::sin(degToRad(rollDeg));
  return centre + Vec2(du * c - dv * s, du * s + dv * c);
}

// One frame: where the landmarks are predicted, where they really are (the templates were
// cut there) and the offsets a matcher should find.
struct Frame {
  cv::Mat image;
  std::vector<Vec2> predictions;
  std::vector<double> rollsDeg;
  std::vector<cv::Mat> templates;
  std::vector<Vec2> trueOffsets;  // in the roll-removed target
};

Frame makeFrame() {
  Frame f;
  f.image = texturedFrame(2002);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> du(-kSearchU + 1.0, kSearchU - 1.0);
  std::uniform_real_distribution<double> dv(-kSearchV + 1.0, kSearchV - 1.0);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  for (int i = 0; i < kLandmarks; ++i) {
    // Spread over the frame (5 x 2 grid), sub-pixel, away from the edges.
    const Vec2 predicted(80.0 + 120.0 * (i % 5) + frac(rng), 150.0 + 180.0 * (i / 5) + frac(rng));
    const Vec2 offset(du(rng), dv(rng));
    cv::Mat tmpl;
    sampleRotatedPatch(f.image, rollRemovedToImage(predicted, kRollDeg, offset.x(), offset.y()),
                       kRollDeg, kTemplateSize, tmpl);
    f.predictions.push_back(predicted);
    f.rollsDeg.push_back(kRollDeg);
    f.templates.push_back(tmpl);
    f.trueOffsets.push_back(offset);
  }
  return f;
}

// One frame's detection step (paper 3.4, steps 2-3) for every visible landmark: cut the
// target around its prediction, rotated by the roll, and match its template. Results are
// offsets in the roll-removed target, the input of eq. (1). The lead's drift-correction step
// can replace this function.
void correctFrameVantage(const cv::Mat& image, const std::vector<Vec2>& predictions,
                         const std::vector<double>& rollsDeg, const std::vector<cv::Mat>& templates,
                         std::vector<MatchResult>& results) {
  thread_local cv::Mat target;
  const MatchOptions options;  // SSD, as in the paper
  results.resize(predictions.size());
  for (size_t i = 0; i < predictions.size(); ++i) {
    if (!sampleRotatedPatch(image, predictions[i], rollsDeg[i], kTargetSize, target)) {
      results[i] = MatchResult();
      continue;
    }
    results[i] = matchTemplate(target, templates[i], options);
  }
}

// The same step built from OpenCV: warpAffine computing only the 60 x 56 target (rotation
// about the predicted point, the inverse map given directly), matchTemplate(TM_SQDIFF),
// minMaxLoc. Integer offsets only.
void correctFrameOpenCv(const cv::Mat& image, const std::vector<Vec2>& predictions,
                        const std::vector<double>& rollsDeg, const std::vector<cv::Mat>& templates,
                        std::vector<MatchResult>& results) {
  thread_local cv::Mat target, scores;
  results.resize(predictions.size());
  const double halfW = 0.5 * (kTargetSize.width - 1), halfH = 0.5 * (kTargetSize.height - 1);
  for (size_t i = 0; i < predictions.size(); ++i) {
    const double c = std::cos(degToRad(rollsDeg[i])), s = std::sin(degToRad(rollsDeg[i]));
    // Target pixel (x, y) samples the image at centre + R(roll) (x - halfW, y - halfH).
    const cv::Matx23d targetToImage(c, -s, predictions[i].x() - c * halfW + s * halfH,  //
                                    s, c, predictions[i].y() - s * halfW - c * halfH);
    cv::warpAffine(image, target, targetToImage, kTargetSize,
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT);
    cv::matchTemplate(target, templates[i], scores, cv::TM_SQDIFF);
    double minSsd = 0;
    cv::Point minLoc;
    cv::minMaxLoc(scores, &minSsd, nullptr, &minLoc);
    results[i].offsetPx = Vec2(minLoc.x - kSearchU, minLoc.y - kSearchV);
    results[i].reliable = true;
  }
}

using FrameStep = void (*)(const cv::Mat&, const std::vector<Vec2>&, const std::vector<double>&,
                           const std::vector<cv::Mat>&, std::vector<MatchResult>&);

// Runs the step until it has had time to settle; false (with a message) when it misses a
// known offset by more than tolerancePx.
bool checkAndWarmUp(FrameStep step, const Frame& f, double tolerancePx, benchmark::State& state) {
  std::vector<MatchResult> results;
  step(f.image, f.predictions, f.rollsDeg, f.templates, results);
  for (size_t i = 0; i < results.size(); ++i) {
    if (!results[i].reliable || (results[i].offsetPx - f.trueOffsets[i]).norm() > tolerancePx) {
      char message[160];
      std::snprintf(message, sizeof message, "landmark %zu: found (%.2f, %.2f), true (%.2f, %.2f)",
                    i, results[i].offsetPx.x(), results[i].offsetPx.y(), f.trueOffsets[i].x(),
                    f.trueOffsets[i].y());
      state.SkipWithError(message);
      return false;
    }
  }
  for (int k = 0; k < 300; ++k) step(f.image, f.predictions, f.rollsDeg, f.templates, results);
  return true;
}

void runFrameStep(benchmark::State& state, FrameStep step, double tolerancePx) {
  static const Frame frame = makeFrame();
  if (!checkAndWarmUp(step, frame, tolerancePx, state)) return;
  std::vector<MatchResult> results;
  for (auto _ : state) {
    step(frame.image, frame.predictions, frame.rollsDeg, frame.templates, results);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetItemsProcessed(state.iterations() * kLandmarks);
}

void BM_Correct10_Vantage(benchmark::State& state) {
  runFrameStep(state, correctFrameVantage, 0.1);
}

void BM_Correct10_OpenCvBaseline(benchmark::State& state) {
  runFrameStep(state, correctFrameOpenCv, 1.0);  // integer peaks
}

// The same step on the portable scalar kernels (what a CPU without AVX2 runs).
void BM_Correct10_VantagePortable(benchmark::State& state) {
  detail::setSimdEnabled(false);
  runFrameStep(state, correctFrameVantage, 0.1);
  detail::setSimdEnabled(true);
}

// Parts of the step, per landmark.
void BM_SampleTarget60x56(benchmark::State& state) {
  static const Frame frame = makeFrame();
  cv::Mat target;
  for (int k = 0; k < 1000; ++k) {
    sampleRotatedPatch(frame.image, frame.predictions[0], kRollDeg, kTargetSize, target);
  }
  for (auto _ : state) {
    sampleRotatedPatch(frame.image, frame.predictions[0], kRollDeg, kTargetSize, target);
    benchmark::DoNotOptimize(target.data);
  }
  state.SetItemsProcessed(state.iterations() * kTargetSize.area());  // output pixels
}

void matchOne(benchmark::State& state, MatchScore score) {
  static const Frame frame = makeFrame();
  cv::Mat target;
  sampleRotatedPatch(frame.image, frame.predictions[0], kRollDeg, kTargetSize, target);
  MatchOptions options;
  options.score = score;
  for (int k = 0; k < 1000; ++k) matchTemplate(target, frame.templates[0], options);
  for (auto _ : state) {
    MatchResult r = matchTemplate(target, frame.templates[0], options);
    benchmark::DoNotOptimize(r);
  }
}

void BM_MatchSsd50in60x56(benchmark::State& state) { matchOne(state, MatchScore::kSsd); }
void BM_MatchZncc50in60x56(benchmark::State& state) { matchOne(state, MatchScore::kZncc); }

// Reacquiring one lost landmark +-50 px from its prediction: cut the 150 x 150 target with
// the roll, then search it, coarse to fine (matchTemplateWide) or exhaustively.
void reacquire(benchmark::State& state, bool wide) {
  static const Frame frame = makeFrame();
  const Vec2 predicted(320.3, 240.6);
  const Vec2 trueOffset(-38.6, 41.3);
  cv::Mat tmpl, target;
  sampleRotatedPatch(frame.image,
                     rollRemovedToImage(predicted, kRollDeg, trueOffset.x(), trueOffset.y()),
                     kRollDeg, kTemplateSize, tmpl);
  const cv::Size size(kTemplateSize.width + 2 * kReacquirePx,
                      kTemplateSize.height + 2 * kReacquirePx);
  const MatchOptions options;
  auto step = [&] {
    sampleRotatedPatch(frame.image, predicted, kRollDeg, size, target);
    return wide ? matchTemplateWide(target, tmpl, options) : matchTemplate(target, tmpl, options);
  };
  const MatchResult check = step();
  if (!check.reliable || (check.offsetPx - trueOffset).norm() > 0.1) {
    state.SkipWithError("reacquisition missed the known offset");
    return;
  }
  for (int k = 0; k < (wide ? 300 : 10); ++k) step();
  for (auto _ : state) {
    MatchResult r = step();
    benchmark::DoNotOptimize(r);
  }
}

void BM_Reacquire50(benchmark::State& state) { reacquire(state, true); }
void BM_Reacquire50_FullSearch(benchmark::State& state) { reacquire(state, false); }

#define VANTAGE_BENCH(fn) \
  BENCHMARK(fn)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true)

VANTAGE_BENCH(BM_Correct10_Vantage);
VANTAGE_BENCH(BM_Correct10_OpenCvBaseline);
VANTAGE_BENCH(BM_Correct10_VantagePortable);
VANTAGE_BENCH(BM_SampleTarget60x56);
VANTAGE_BENCH(BM_MatchSsd50in60x56);
VANTAGE_BENCH(BM_MatchZncc50in60x56);
VANTAGE_BENCH(BM_Reacquire50);
VANTAGE_BENCH(BM_Reacquire50_FullSearch);

}  // namespace
}  // namespace vantage

BENCHMARK_MAIN();
