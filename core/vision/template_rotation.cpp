#include "core/vision/template_rotation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#if defined(__x86_64__)
#include <immintrin.h>
#define VANTAGE_HAVE_X86 1
#else
#define VANTAGE_HAVE_X86 0
#endif

#include "core/vision/template_matcher.h"

namespace vantage {

namespace {

// The smallest template the fit accepts: 3 x 3 interior pixels for three parameters.
constexpr int kMinTemplateSidePx = 5;
// Below this ratio of the Hessian's smallest to largest eigenvalue (after scaling the angle
// by the template's radius, so that all three are in px) one parameter is not pinned down:
// a straight edge slides along itself.
constexpr double kMinHessianConditioning = 1e-4;

// Sums over one row of the warped sample's interior, v = pixel - 128 (small, so that the float
// sums of a row stay exact or nearly): v, v^2, and v times the template and its three
// steepest-descent images.
struct RowSums {
  float v = 0, vv = 0, tv = 0, u = 0, w = 0, angle = 0;
};

RowSums rowSumsScalar(const uint8_t* row, const float* t, const float* su, const float* sv,
                      const float* sa, int count) {
  RowSums r;
  for (int x = 0; x < count; ++x) {
    const float v = static_cast<float>(row[x]) - 128.f;
    r.v += v;
    r.vv += v * v;
    r.tv += t[x] * v;
    r.u += su[x] * v;
    r.w += sv[x] * v;
    r.angle += sa[x] * v;
  }
  return r;
}

#if VANTAGE_HAVE_X86
__attribute__((target("avx2"))) float horizontalSum(__m256 v) {
  const __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 h = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(h, _mm_shuffle_ps(h, h, 1)));
}

__attribute__((target("avx2"))) RowSums rowSumsAvx2(const uint8_t* row, const float* t,
                                                    const float* su, const float* sv,
                                                    const float* sa, int count) {
  const __m256 bias = _mm256_set1_ps(128.f);
  __m256 sV = _mm256_setzero_ps(), sVV = sV, sT = sV, sU = sV, sW = sV, sA = sV;
  int x = 0;
  for (; x + 8 <= count; x += 8) {
    const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row + x));
    const __m256 v = _mm256_sub_ps(_mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(bytes)), bias);
    sV = _mm256_add_ps(sV, v);
    sVV = _mm256_add_ps(sVV, _mm256_mul_ps(v, v));
    sT = _mm256_add_ps(sT, _mm256_mul_ps(_mm256_loadu_ps(t + x), v));
    sU = _mm256_add_ps(sU, _mm256_mul_ps(_mm256_loadu_ps(su + x), v));
    sW = _mm256_add_ps(sW, _mm256_mul_ps(_mm256_loadu_ps(sv + x), v));
    sA = _mm256_add_ps(sA, _mm256_mul_ps(_mm256_loadu_ps(sa + x), v));
  }
  RowSums r = rowSumsScalar(row + x, t + x, su + x, sv + x, sa + x, count - x);
  r.v += horizontalSum(sV);
  r.vv += horizontalSum(sVV);
  r.tv += horizontalSum(sT);
  r.u += horizontalSum(sU);
  r.w += horizontalSum(sW);
  r.angle += horizontalSum(sA);
  return r;
}
#endif

Eigen::Matrix2d rotation(double angleRad) {
  const double c = std::cos(angleRad), s = std::sin(angleRad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

}  // namespace

std::string RotationRefineOptions::check() const {
  std::ostringstream err;
  if (maxIterations < 1)
    err << "maxIterations must be at least 1, got " << maxIterations;
  else if (!(convergedPx > 0))
    err << "convergedPx must be positive, got " << convergedPx;
  else if (!(maxShiftPx > 0) || !(maxAngleDeg > 0) || !(maxAngleDeg < 90))
    err << "maxShiftPx must be positive and maxAngleDeg in (0, 90), got " << maxShiftPx << " and "
        << maxAngleDeg;
  return err.str();
}

RotationTemplate prepareRotationTemplate(const cv::Mat& tmpl) {
  RotationTemplate t;
  if (tmpl.empty() || tmpl.type() != CV_8UC1 || tmpl.cols < kMinTemplateSidePx ||
      tmpl.rows < kMinTemplateSidePx) {
    return t;
  }
  t.width = tmpl.cols;
  t.height = tmpl.rows;
  const int iw = t.width - 2, ih = t.height - 2;
  const size_t n = static_cast<size_t>(iw) * ih;
  t.values.resize(n);
  t.sdU.resize(n);
  t.sdV.resize(n);
  t.sdAngle.resize(n);
  const double cx = 0.5 * (t.width - 1), cy = 0.5 * (t.height - 1);
  double sum = 0.0;
  for (int y = 1; y <= ih; ++y)
    for (int x = 1; x <= iw; ++x) sum += tmpl.at<uint8_t>(y, x);
  const double mean = sum / static_cast<double>(n);
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  double sumSq = 0.0;
  size_t k = 0;
  for (int y = 1; y <= ih; ++y) {
    const uint8_t* up = tmpl.ptr<uint8_t>(y - 1);
    const uint8_t* row = tmpl.ptr<uint8_t>(y);
    const uint8_t* down = tmpl.ptr<uint8_t>(y + 1);
    for (int x = 1; x <= iw; ++x, ++k) {
      const double gx = 0.5 * (row[x + 1] - row[x - 1]), gy = 0.5 * (down[x] - up[x]);
      const double qx = x - cx, qy = y - cy;
      // dW/d(u, v, angle) at angle 0 is [1, 0, -qy; 0, 1, qx].
      const Eigen::Vector3d sd(gx, gy, -qy * gx + qx * gy);
      h += sd * sd.transpose();
      const double v = row[x] - mean;
      sumSq += v * v;
      t.values[k] = static_cast<float>(v);
      t.sdU[k] = static_cast<float>(sd(0));
      t.sdV[k] = static_cast<float>(sd(1));
      t.sdAngle[k] = static_cast<float>(sd(2));
    }
  }
  t.contrast = std::sqrt(sumSq / static_cast<double>(n));
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d sd(t.sdU[i], t.sdV[i], t.sdAngle[i]);
    t.sdSum += sd;
    t.sdValueSum += sd * t.values[i];
  }
  // Conditioning with the angle in px at the template's RMS radius.
  const double radiusPx = std::sqrt((cx * cx + cy * cy) / 3.0);
  const Eigen::Vector3d scale(1.0, 1.0, 1.0 / radiusPx);
  const Eigen::Matrix3d hPx = scale.asDiagonal() * h * scale.asDiagonal();
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(hPx).eigenvalues();
  if (!(t.contrast > 0) || !(eig(0) > kMinHessianConditioning * eig(2))) return t;
  t.hessianInverse = h.inverse();
  t.valid = t.hessianInverse.allFinite();
  return t;
}

RotationMatch refineMatchWithRotation(const cv::Mat& image, const Vec2& centrePx,
                                      const Eigen::Matrix2d& axes, const RotationTemplate& tmpl,
                                      const Vec2& startOffsetPx,
                                      const RotationRefineOptions& options) {
  RotationMatch m;
  if (image.empty() || image.type() != CV_8UC1 || !tmpl.valid || !centrePx.allFinite() ||
      !axes.allFinite() || !startOffsetPx.allFinite() || !options.check().empty()) {
    return m;  // kBadInput
  }
  thread_local cv::Mat warped;
  const bool avx2 = detail::simdActive();
  const cv::Size size(tmpl.width, tmpl.height);
  const int iw = tmpl.width - 2, ih = tmpl.height - 2;
  const size_t n = static_cast<size_t>(iw) * ih;
  const double halfDiagonalPx = 0.5 * std::hypot(tmpl.width - 1.0, tmpl.height - 1.0);
  const double maxAngleRad = degToRad(options.maxAngleDeg);
  Vec2 t = startOffsetPx;
  double angle = 0.0;
  double residualSq = 0.0;
  Eigen::Vector3d lastScaledStep = Eigen::Vector3d::Zero();
  m.status = RotationMatchStatus::kNotConverged;
  for (int iter = 0; iter < options.maxIterations; ++iter) {
    m.iterations = iter + 1;
    const Eigen::Matrix2d warpAxes = axes * rotation(angle);
    if (!sampleAffinePatch(image, centrePx + axes * t, warpAxes, size, warped)) {
      m.status = RotationMatchStatus::kOutsideImage;
      return m;
    }
    // One pass of sums over the sample's interior. The sample's mean and contrast are matched
    // to the template's, e = gain (I - mean) - T (T zero-mean), so that
    //   sum SD e = gain (sum SD I - mean sum SD) - sum SD T,
    //   sum e^2 = 2 n contrast^2 - 2 gain sum T I.
    double sV = 0, sVV = 0, sTV = 0;
    Eigen::Vector3d sSdV = Eigen::Vector3d::Zero();
    for (int y = 1; y <= ih; ++y) {
      const size_t k = static_cast<size_t>(y - 1) * iw;
      const uint8_t* row = warped.ptr<uint8_t>(y) + 1;
      const RowSums r =
#if VANTAGE_HAVE_X86
          avx2 ? rowSumsAvx2(row, tmpl.values.data() + k, tmpl.sdU.data() + k, tmpl.sdV.data() + k,
                             tmpl.sdAngle.data() + k, iw)
               :
#endif
               rowSumsScalar(row, tmpl.values.data() + k, tmpl.sdU.data() + k, tmpl.sdV.data() + k,
                             tmpl.sdAngle.data() + k, iw);
      sV += r.v, sVV += r.vv, sTV += r.tv;
      sSdV += Eigen::Vector3d(r.u, r.w, r.angle);
    }
    const double nd = static_cast<double>(n);
    const double meanV = sV / nd;  // of v = I - 128
    const double var = sVV / nd - meanV * meanV;
    if (!(var > 0)) return m;  // a flat view: nothing to fit
    const double gain = tmpl.contrast / std::sqrt(var);
    const Eigen::Vector3d b = gain * (sSdV - meanV * tmpl.sdSum) - tmpl.sdValueSum;
    const double ee = std::max(0.0, 2.0 * nd * tmpl.contrast * tmpl.contrast - 2.0 * gain * sTV);
    residualSq = ee;
    Eigen::Vector3d delta = tmpl.hessianInverse * b;
    // Near the minimum the 8-bit samples can make the steps alternate between two points
    // (seen at low contrast): a step that reverses the last one is halved, which ends the
    // cycle between them.
    const Eigen::Vector3d scaledStep(delta(0), delta(1), delta(2) * halfDiagonalPx);
    if (iter > 0 && scaledStep.dot(lastScaledStep) < 0) {
      delta *= 0.5;
    }
    lastScaledStep = scaledStep;
    // Inverse composition: W(q; p) <- W(W^-1(q; delta); p).
    angle -= delta(2);
    t -= rotation(angle) * delta.head<2>();
    if (!t.allFinite() || !std::isfinite(angle) ||
        (t - startOffsetPx).norm() > options.maxShiftPx || std::abs(angle) > maxAngleRad) {
      return m;
    }
    if (delta.head<2>().norm() + std::abs(delta(2)) * halfDiagonalPx < options.convergedPx) {
      m.status = RotationMatchStatus::kConverged;
      break;
    }
  }
  m.offsetPx = t;
  m.angleDeg = radToDeg(angle);
  const double dof = std::max<double>(1.0, static_cast<double>(n) - 3.0);
  const double noiseVar = residualSq / dof;
  m.residualGrey = std::sqrt(noiseVar);
  m.angleSigmaDeg = radToDeg(std::sqrt(noiseVar * tmpl.hessianInverse(2, 2)));
  m.offsetSigmaPx =
      std::sqrt(0.5 * noiseVar * (tmpl.hessianInverse(0, 0) + tmpl.hessianInverse(1, 1)));
  return m;
}

}  // namespace vantage
