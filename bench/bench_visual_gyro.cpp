// The visual gyro's step, VisualGyro::track (core/vision/visual_gyro.h), on consecutive views
// of a head turn rendered from a synthetic textured panorama: as it runs (corners carried
// from frame to frame, new ones found only when too few are left) and from a fresh start
// (corners found on every frame); against the same rotation built from OpenCV alone, the
// baseline of the same run: cv::goodFeaturesToTrack on every frame, cv::calcOpticalFlowPyrLK
// and cv::findHomography (RANSAC), the rotation K^-1 H K made orthonormal. Each reports its
// mean error against the truth as errorDeg.
#include <benchmark/benchmark.h>

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "bench/noise_panorama.h"
#include "core/vision/visual_gyro.h"

namespace vantage {
namespace {

struct Turn {
  std::unique_ptr<PanoramaCamera> view;
  std::vector<cv::Mat> frames;  // a turn out and back, so that every step is to a neighbour
  std::vector<Mat3> truths;
};

const Turn& turn() {
  static const Turn t = [] {
    Turn tu;
    tu.view = std::make_unique<PanoramaCamera>(bench::noisePanorama(11, 2.5),
                                               CameraIntrinsics::paperCamera());
    std::vector<int> order;
    for (int k = 0; k < 24; ++k) order.push_back(k);
    for (int k = 22; k > 0; --k) order.push_back(k);
    for (int k : order) {
      const Mat3 R = fromEuler(0.5 * std::sin(0.3 * k), 2.0 * std::sin(0.2 * k), 1.2 * k);
      tu.truths.push_back(R);
      tu.frames.push_back(tu.view->render(R));
    }
    return tu;
  }();
  return t;
}

double stepErrorDeg(const Turn& t, size_t k, const Mat3& R_currentPrevious) {
  const size_t n = t.frames.size();
  const Mat3 truth = t.truths[k % n] * t.truths[(k + n - 1) % n].transpose();
  return rotationAngleDeg(R_currentPrevious, truth);
}

// state.range(0) = 1: a fresh start on every frame (remember, then track).
void BM_VisualGyro(benchmark::State& state) {
  const Turn& t = turn();
  const bool fresh = state.range(0) != 0;
  VisualGyro gyro(t.view->intrinsics());
  size_t k = 0;
  for (; k < 2 * t.frames.size(); ++k) gyro.track(t.frames[k % t.frames.size()]);  // warm up
  double sumErrorDeg = 0;
  int64_t steps = 0;
  for (auto _ : state) {
    if (fresh) gyro.remember(t.frames[(k + t.frames.size() - 1) % t.frames.size()]);
    const std::optional<VisualRotation> r = gyro.track(t.frames[k % t.frames.size()]);
    if (!r) {
      state.SkipWithError("no rotation");
      break;
    }
    sumErrorDeg += stepErrorDeg(t, k, r->R_currentPrevious);
    ++steps;
    ++k;
  }
  state.counters["errorDeg"] = steps ? sumErrorDeg / static_cast<double>(steps) : 0.0;
}
BENCHMARK(BM_VisualGyro)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

void BM_VisualGyro_OpenCvBaseline(benchmark::State& state) {
  const Turn& t = turn();
  const CameraIntrinsics& k = t.view->intrinsics();
  const VisualGyroOptions o;
  Eigen::Matrix3d K;
  K << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  const Eigen::Matrix3d Kinv = K.inverse();
  // The camera frame of this project looks down -z with y up (core/sensor/camera.h); pixel
  // rays (x right, y down, z forward) map to it by flipping y and z.
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  auto step = [&](const cv::Mat& previous, const cv::Mat& current, Mat3& R) {
    std::vector<cv::Point2f> corners, tracked;
    cv::goodFeaturesToTrack(previous, corners, o.maxFeatures, o.featureQuality,
                            o.minFeatureDistancePx, cv::noArray(), 5);
    std::vector<uchar> status;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(previous, current, corners, tracked, status, error,
                             cv::Size(o.windowPx, o.windowPx), o.pyramidLevels);
    std::vector<cv::Point2f> a, b;
    for (size_t i = 0; i < corners.size(); ++i)
      if (status[i]) {
        a.push_back(corners[i]);
        b.push_back(tracked[i]);
      }
    if (a.size() < 4) return false;
    const cv::Mat H = cv::findHomography(a, b, cv::RANSAC, o.inlierPx);
    if (H.empty()) return false;
    Eigen::Matrix3d h;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) h(r, c) = H.at<double>(r, c);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Kinv * h * K,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d Rpx = svd.matrixU() * svd.matrixV().transpose();
    if (Rpx.determinant() < 0) Rpx = -Rpx;
    R = flip * Rpx * flip;
    return true;
  };
  size_t n = t.frames.size(), i = 1;
  Mat3 R;
  for (; i < 2 * n; ++i) step(t.frames[(i - 1) % n], t.frames[i % n], R);  // warm up
  double sumErrorDeg = 0;
  int64_t steps = 0;
  for (auto _ : state) {
    if (!step(t.frames[(i + n - 1) % n], t.frames[i % n], R)) {
      state.SkipWithError("no rotation");
      break;
    }
    sumErrorDeg += stepErrorDeg(t, i, R);
    ++steps;
    ++i;
  }
  state.counters["errorDeg"] = steps ? sumErrorDeg / static_cast<double>(steps) : 0.0;
}
BENCHMARK(BM_VisualGyro_OpenCvBaseline)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace vantage
