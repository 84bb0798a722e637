#include "core/vision/great_circle_edge.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/sensor/panorama.h"

namespace vantage {

namespace {

cv::Mat smoothedFloat(const cv::Mat& grey) {
  cv::Mat out;
  grey.convertTo(out, CV_32F);
  cv::GaussianBlur(out, out, cv::Size(0, 0), 0.6);
  return out;
}

// Bilinear at (u, v), pixel centres at integers; columns wrap when `wrapU`, else clamp.
double bilinear(const cv::Mat& img, double u, double v, bool wrapU) {
  const int w = img.cols, h = img.rows;
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  const double fu = u - u0, fv = v - v0;
  auto at = [&](int x, int y) {
    x = wrapU ? ((x % w) + w) % w : std::clamp(x, 0, w - 1);
    y = std::clamp(y, 0, h - 1);
    return static_cast<double>(img.at<float>(y, x));
  };
  return (1 - fv) * ((1 - fu) * at(u0, v0) + fu * at(u0 + 1, v0)) +
         fv * ((1 - fu) * at(u0, v0 + 1) + fu * at(u0 + 1, v0 + 1));
}

Vec3 ontoCircle(const Vec3& d, const Vec3& n) { return (d - n.dot(d) * n).normalized(); }

}  // namespace

PanoramaSampler::PanoramaSampler(const cv::Mat& grey) : smoothed_(smoothedFloat(grey)) {}

std::optional<double> PanoramaSampler::grey(const Vec3& dW) const {
  const Vec2 px = Panorama::pixelFromDirection(dW, smoothed_.cols, smoothed_.rows);
  return bilinear(smoothed_, px.x(), px.y(), /*wrapU=*/true);
}

double PanoramaSampler::radPerPx() const { return 2 * kPi / smoothed_.cols; }

CameraFrameSampler::CameraFrameSampler(const cv::Mat& frame, const CameraIntrinsics& camera,
                                       const Mat3& R_VW)
    : smoothed_(smoothedFloat(frame)), camera_(camera), R_VW_(R_VW) {}

std::optional<double> CameraFrameSampler::grey(const Vec3& dW) const {
  const Projection p = camera_.project(R_VW_ * dW);
  if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
  const double u = p.pixel.x(), v = p.pixel.y();
  if (!(u >= 0 && v >= 0 && u <= smoothed_.cols - 1 && v <= smoothed_.rows - 1))
    return std::nullopt;
  return bilinear(smoothed_, u, v, /*wrapU=*/false);
}

double CameraFrameSampler::radPerPx() const { return 1.0 / camera_.intrinsics().fx; }

std::string GreatCircleFitOptions::check() const {
  if (!(searchPx >= 0.5 && searchPx <= 50))
    return "the search across a segment must be 0.5 to 50 px, got " + std::to_string(searchPx);
  if (!(minGradient > 0) || !std::isfinite(minGradient)) return "minGradient must be positive";
  if (!(cornerFraction >= 0 && cornerFraction < 0.5)) return "cornerFraction must be in [0, 0.5)";
  return "";
}

GreatCircleFit fitGreatCircleEdge(const DirectionSampler& image, const Vec3& aIn, const Vec3& bIn,
                                  const GreatCircleFitOptions& options) {
  GreatCircleFit fit;
  const Vec3 a = aIn.normalized(), b = bIn.normalized();
  const double radPerPx = image.radPerPx();
  Vec3 n = a.cross(b);
  if (n.norm() < 1e-12) {
    fit.why = "its two ends are one direction";
    return fit;
  }
  n.normalize();
  const double arc = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  const double stepRad = 0.5 * radPerPx;
  const int count = static_cast<int>(arc / stepRad);
  std::vector<Vec3> found;
  std::vector<double> strength;
  // Across the edge at 1 px steps: bilinear samples are linear between pixel centres, so a
  // finer step would only find a pixel's interval; a parabola through the three strongest
  // differences gives the sub-pixel position.
  const double dStep = 1.0;
  const int m = static_cast<int>(options.searchPx / dStep);
  std::vector<double> prof(static_cast<size_t>(2 * m + 3));
  for (int i = 0; i <= count; ++i) {
    const double f = static_cast<double>(i) / std::max(count, 1);
    if (f < options.cornerFraction || f > 1 - options.cornerFraction) continue;
    const Vec3 s = (std::cos(f * arc) * a + std::sin(f * arc) * n.cross(a)).normalized();
    bool seen = true;
    for (int k = -m - 1; k <= m + 1 && seen; ++k) {
      const std::optional<double> g = image.grey((s + n * (k * dStep * radPerPx)).normalized());
      if (!g)
        seen = false;
      else
        prof[static_cast<size_t>(k + m + 1)] = *g;
    }
    if (!seen) continue;  // the image does not see across the segment here
    ++fit.tried;
    int best = -1;
    double bestG = 0;
    auto g = [&](int k) {
      return (prof[static_cast<size_t>(k + 1)] - prof[static_cast<size_t>(k - 1)]) / (2 * dStep);
    };
    for (int k = 1; k <= 2 * m + 1; ++k) {
      if (std::abs(g(k)) > std::abs(bestG)) bestG = g(k), best = k;
    }
    if (best <= 1 || best >= 2 * m + 1 || std::abs(bestG) < options.minGradient) continue;
    const double gm = std::abs(g(best - 1)), g0 = std::abs(g(best)), gp = std::abs(g(best + 1));
    double off = (best - m - 1) * dStep;
    const double den = gm - 2 * g0 + gp;
    if (den < 0) off += dStep * 0.5 * (gm - gp) / den;
    found.push_back((s + n * (off * radPerPx)).normalized());
    strength.push_back(bestG);
  }
  if (fit.tried == 0) {
    fit.why = "not in view";
    return fit;
  }
  // Edge polarity: keep the points whose gradient has the sign of the majority (a
  // neighbouring edge of the other polarity is not this one).
  double sum = 0;
  for (double g : strength) sum += g > 0 ? 1 : -1;
  std::vector<Vec3> pts;
  for (size_t i = 0; i < found.size(); ++i) {
    if ((strength[i] > 0) == (sum > 0)) pts.push_back(found[i]);
  }
  const std::string points = " of " + std::to_string(fit.tried) + " points";
  if (pts.size() < 4) {
    fit.why = "no edge under it (" + std::to_string(pts.size()) + points + " found one within " +
              std::to_string(m) + " px)";
    return fit;
  }
  // Great-circle fit (plane through the origin), then twice without the points far off.
  Vec3 normal = n;
  std::vector<char> use(pts.size(), 1);
  for (int pass = 0; pass < 3; ++pass) {
    Mat3 scatter = Mat3::Zero();
    int used = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (use[i]) scatter += pts[i] * pts[i].transpose(), ++used;
    }
    if (used < 4) {
      fit.why = "the edge points do not line up (" + std::to_string(used) + points + ")";
      return fit;
    }
    Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter);
    normal = eig.eigenvectors().col(0);
    if (normal.dot(n) < 0) normal = -normal;
    std::vector<double> res;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (use[i]) res.push_back(std::abs(normal.dot(pts[i])) / radPerPx);
    }
    std::nth_element(res.begin(), res.begin() + static_cast<long>(res.size() / 2), res.end());
    const double cut = std::max(0.3, 2.5 * res[res.size() / 2]);
    for (size_t i = 0; i < pts.size(); ++i) {
      use[i] = std::abs(normal.dot(pts[i])) / radPerPx <= cut;
    }
  }
  double sq = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!use[i]) continue;
    const double r = normal.dot(pts[i]) / radPerPx;
    sq += r * r;
    ++fit.inliers;
  }
  fit.rmsPx = std::sqrt(sq / std::max(fit.inliers, 1));
  fit.normal = normal;
  fit.ok = fit.inliers >= std::max(4, fit.tried / 3);
  if (!fit.ok)
    fit.why = "too few edge points on one line (" + std::to_string(fit.inliers) + points + ")";
  return fit;
}

std::vector<Vec3> snapPolyline(const std::vector<Vec3>& verticesW,
                               const std::vector<GreatCircleFit>& fits) {
  std::vector<Vec3> d;
  for (const Vec3& v : verticesW) d.push_back(v.normalized());
  if (fits.size() + 1 != d.size()) return d;
  std::vector<Vec3> refined = d;
  for (size_t i = 0; i < d.size(); ++i) {
    const GreatCircleFit* before = i > 0 && fits[i - 1].ok ? &fits[i - 1] : nullptr;
    const GreatCircleFit* after = i < fits.size() && fits[i].ok ? &fits[i] : nullptr;
    if (before && after) {
      Vec3 x = before->normal.cross(after->normal);
      if (x.norm() > std::sin(degToRad(10.0))) {  // a corner: where the two edges meet
        x.normalize();
        refined[i] = x.dot(d[i]) > 0 ? x : -x;
      } else {
        refined[i] =
            (ontoCircle(d[i], before->normal) + ontoCircle(d[i], after->normal)).normalized();
      }
    } else if (before || after) {
      refined[i] = ontoCircle(d[i], (before ? before : after)->normal);
    }
  }
  return refined;
}

}  // namespace vantage
