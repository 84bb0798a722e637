// The real per-frame correction step, DriftCorrector::processFrame, with 10 and with 30
// landmarks in view (a site may carry more than 10; each costs about 2 us): patch geometry, target
// sampling (roll and perspective removed), SSD matching and the paper-mode update, on a view
// rendered from a synthetic textured panorama; and the same landmarks' target sampling and
// matching built from OpenCV, the baseline of the same run.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "bench/noise_panorama.h"
#include "core/runtime/drift_corrector.h"

namespace vantage {
namespace {

struct Scene {
  std::unique_ptr<PanoramaCamera> view;
  std::vector<Landmark> landmarks;  // 30, on a 6 x 5 grid over the view
  cv::Mat frame;
  Mat3 truth, sensor;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    sc.view = std::make_unique<PanoramaCamera>(bench::noisePanorama(7, 2.0),
                                               CameraIntrinsics::paperCamera());
    const PinholeCamera camera(sc.view->intrinsics());
    sc.truth = fromEuler(7.3, 4.0, 30.0);
    sc.frame = sc.view->render(sc.truth);
    for (int i = 0; i < 30; ++i) {
      const Vec2 px(80 + 96 * (i % 6), 100 + 70 * (i / 6));
      auto lm = captureLandmark(sc.frame, camera, sc.truth, landmarkDirection(camera, px, sc.truth),
                                CaptureOptions{});
      if (!lm) continue;
      lm->id = i;
      sc.landmarks.push_back(*lm);
    }
    const EulerZXY e = toEuler(sc.truth);
    sc.sensor = fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + 0.2);
    return sc;
  }();
  return s;
}

// state.range(0) landmarks: the first of the grid's rows.
void BM_Correct_DriftCorrector(benchmark::State& state) {
  const Scene& s = scene();
  const size_t count = static_cast<size_t>(state.range(0));
  if (s.landmarks.size() < count) {
    state.SkipWithError("could not capture the landmarks");
    return;
  }
  const std::vector<Landmark> landmarks(s.landmarks.begin(),
                                        s.landmarks.begin() + static_cast<std::ptrdiff_t>(count));
  DriftCorrector corrector(s.view->intrinsics(), landmarks, CompensatorOptions{});
  for (int i = 0; i < 200; ++i) corrector.processFrame(i, s.frame, s.sensor);  // warm up
  int64_t t = 0;
  for (auto _ : state) {
    corrector.setCorrection({});  // every iteration does the same work: 0.2 deg to correct
    FrameResult r = corrector.processFrame(t++, s.frame, s.sensor);
    benchmark::DoNotOptimize(r);
    if (r.used != static_cast<int>(count)) state.SkipWithError("not every landmark was used");
  }
}
BENCHMARK(BM_Correct_DriftCorrector)
    ->Arg(10)
    ->Arg(30)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

// Full mode, state.range(0) landmarks, state.range(1) = 1 with each template's in-plane
// rotation measured (CompensatorOptions::landmarkRoll), 0 without.
void BM_Correct_DriftCorrectorFull(benchmark::State& state) {
  const Scene& s = scene();
  const size_t count = static_cast<size_t>(state.range(0));
  if (s.landmarks.size() < count) {
    state.SkipWithError("could not capture the landmarks");
    return;
  }
  const std::vector<Landmark> landmarks(s.landmarks.begin(),
                                        s.landmarks.begin() + static_cast<std::ptrdiff_t>(count));
  CompensatorOptions options;
  options.mode = CorrectionMode::kFull;
  options.landmarkRoll = state.range(1) != 0;
  DriftCorrector corrector(s.view->intrinsics(), landmarks, options);
  int64_t tNs = 0;
  const int64_t frameNs = 33'333'333;
  for (int i = 0; i < 200; ++i) corrector.processFrame(tNs += frameNs, s.frame, s.sensor);
  for (auto _ : state) {
    corrector.setCorrection({});
    FrameResult r = corrector.processFrame(tNs += frameNs, s.frame, s.sensor);
    benchmark::DoNotOptimize(r);
    if (r.used != static_cast<int>(count)) state.SkipWithError("not every landmark was used");
  }
}
BENCHMARK(BM_Correct_DriftCorrectorFull)
    ->Args({10, 0})
    ->Args({10, 1})
    ->Args({30, 0})
    ->Args({30, 1})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

// The baseline: per landmark, the target around its prediction cut with cv::warpAffine
// (the tangent-plane axes as the inverse map, the same (N + 2m) x (N + 2n) window),
// cv::matchTemplate (TM_SQDIFF) and cv::minMaxLoc: integer peaks, no update, so it is the
// lower bound of the same work done with OpenCV.
void BM_Correct_OpenCvBaseline(benchmark::State& state) {
  const Scene& s = scene();
  const size_t count = static_cast<size_t>(state.range(0));
  if (s.landmarks.size() < count) {
    state.SkipWithError("could not capture the landmarks");
    return;
  }
  const PinholeCamera camera(s.view->intrinsics());
  const CompensatorOptions options;
  std::vector<TangentFrame> tangents;
  for (size_t i = 0; i < count; ++i)
    tangents.push_back(*TangentFrame::of(s.landmarks[i].directionC0));
  cv::Mat target, scores;
  auto step = [&]() {
    int found = 0;
    for (size_t i = 0; i < count; ++i) {
      const cv::Mat& tmpl = s.landmarks[i].tmpl;
      const PatchGeometry g = patchGeometry(camera, tangents[i], s.sensor);
      if (!g.valid) continue;
      const cv::Size size(tmpl.cols + 2 * options.searchHalfWidthPx,
                          tmpl.rows + 2 * options.searchHalfHeightPx);
      const double halfW = 0.5 * (size.width - 1), halfH = 0.5 * (size.height - 1);
      const Eigen::Matrix2d& a = g.axes;
      const cv::Matx23d targetToImage(
          a(0, 0), a(0, 1), g.centrePx.x() - a(0, 0) * halfW - a(0, 1) * halfH,  //
          a(1, 0), a(1, 1), g.centrePx.y() - a(1, 0) * halfW - a(1, 1) * halfH);
      cv::warpAffine(s.frame, target, targetToImage, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                     cv::BORDER_CONSTANT);
      cv::matchTemplate(target, tmpl, scores, cv::TM_SQDIFF);
      double minSsd = 0;
      cv::Point minLoc;
      cv::minMaxLoc(scores, &minSsd, nullptr, &minLoc);
      // a peak on the window's border is no match
      found +=
          minLoc.x > 0 && minLoc.x < scores.cols - 1 && minLoc.y > 0 && minLoc.y < scores.rows - 1;
    }
    return found;
  };
  for (int i = 0; i < 200; ++i) step();  // warm up
  for (auto _ : state) {
    const int found = step();
    benchmark::DoNotOptimize(found);
    if (found != static_cast<int>(count)) state.SkipWithError("a landmark was not found");
  }
}
BENCHMARK(BM_Correct_OpenCvBaseline)
    ->Arg(10)
    ->Arg(30)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace vantage
