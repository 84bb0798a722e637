#include "core/sensor/camera.h"

#include <cmath>
#include <sstream>

namespace vantage {

namespace {

bool positiveFinite(double v) { return std::isfinite(v) && v > 0; }

// OpenCV's distortion of normalised coordinates, with its Jacobian.
Vec2 distort(const Distortion& d, const Vec2& p, Eigen::Matrix2d* jacobian) {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const Vec2 out(x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
                 y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y);
  if (jacobian) {
    const double dRadialDr2 = d.k1 + r2 * (2 * d.k2 + 3 * r2 * d.k3);
    const double drx = 2 * x * dRadialDr2, dry = 2 * y * dRadialDr2;
    (*jacobian)(0, 0) = radial + x * drx + 2 * d.p1 * y + 6 * d.p2 * x;
    (*jacobian)(0, 1) = x * dry + 2 * d.p1 * x + 2 * d.p2 * y;
    (*jacobian)(1, 0) = y * drx + 2 * d.p1 * x + 2 * d.p2 * y;
    (*jacobian)(1, 1) = radial + y * dry + 6 * d.p1 * y + 2 * d.p2 * x;
  }
  return out;
}

}  // namespace

std::string CameraIntrinsics::check() const {
  std::ostringstream err;
  if (width <= 0 || height <= 0)
    err << "image size must be positive, got " << width << "x" << height;
  else if (!positiveFinite(fx))
    err << "fx must be positive and finite, got " << fx;
  else if (!positiveFinite(fy))
    err << "fy must be positive and finite, got " << fy;
  else if (!std::isfinite(cx) || !std::isfinite(cy))
    err << "principal point must be finite, got (" << cx << ", " << cy << ")";
  else if (!std::isfinite(distortion.k1) || !std::isfinite(distortion.k2) ||
           !std::isfinite(distortion.p1) || !std::isfinite(distortion.p2) ||
           !std::isfinite(distortion.k3))
    err << "distortion coefficients must be finite";
  if (!err.str().empty()) return err.str();

  // Plausible for the image size: a field of view a camera can have, the principal point in
  // the image, and a distortion that neither folds the image (where undistortion's Newton
  // steps would not converge) nor scales its edge beyond what lenses do.
  const double hfovDeg = radToDeg(2.0 * std::atan(0.5 * width / fx));
  const double vfovDeg = radToDeg(2.0 * std::atan(0.5 * height / fy));
  if (!(hfovDeg >= kMinFovDeg && hfovDeg <= kMaxFovDeg)) {
    err << "fx " << fx << " gives a horizontal field of view of " << hfovDeg << " deg for " << width
        << " px (expected " << kMinFovDeg << " to " << kMaxFovDeg << " deg)";
  } else if (!(vfovDeg >= kMinFovDeg && vfovDeg <= kMaxFovDeg)) {
    err << "fy " << fy << " gives a vertical field of view of " << vfovDeg << " deg for " << height
        << " px (expected " << kMinFovDeg << " to " << kMaxFovDeg << " deg)";
  } else if (!(cx >= -0.5 && cx <= width - 0.5 && cy >= -0.5 && cy <= height - 0.5)) {
    err << "principal point (" << cx << ", " << cy << ") lies outside the " << width << "x"
        << height << " image";
  } else {
    constexpr int kSteps = 8;
    for (int i = 0; i <= kSteps && err.str().empty(); ++i) {
      for (int j = 0; j <= kSteps && err.str().empty(); ++j) {
        const double u = -0.5 + width * i / double(kSteps);
        const double v = -0.5 + height * j / double(kSteps);
        const Vec2 p((u - cx) / fx, (v - cy) / fy);
        Eigen::Matrix2d J;
        const Vec2 d = distort(distortion, p, &J);
        const double scale = p.norm() > 1e-9 ? d.norm() / p.norm() : 1.0;
        if (!(J.determinant() > 0.0) || !(scale >= 0.2 && scale <= 5.0)) {
          err << "distortion coefficients (" << distortion.k1 << ", " << distortion.k2 << ", "
              << distortion.p1 << ", " << distortion.p2 << ", " << distortion.k3
              << ") are not a lens's: they " << (J.determinant() > 0.0 ? "scale" : "fold")
              << " the image near pixel (" << u << ", " << v << ")";
        }
      }
    }
  }
  return err.str();
}

CameraIntrinsics CameraIntrinsics::fromFov(int width, int height, double hfovDeg, double vfovDeg) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(degToRad(0.5 * hfovDeg));
  k.fy = vfovDeg > 0 ? 0.5 * height / std::tan(degToRad(0.5 * vfovDeg)) : k.fx;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

CameraIntrinsics CameraIntrinsics::paperCamera() { return fromFov(640, 480, 51.0, 39.0); }

double CameraIntrinsics::hfovDeg() const { return 2 * radToDeg(std::atan(0.5 * width / fx)); }
double CameraIntrinsics::vfovDeg() const { return 2 * radToDeg(std::atan(0.5 * height / fy)); }

PinholeCamera::PinholeCamera(const CameraIntrinsics& intrinsics) : k_(intrinsics) {}

Vec2 PinholeCamera::normalizedToPixel(const Vec2& xy) const {
  const Vec2 d = k_.distortion.isZero() ? xy : distort(k_.distortion, xy, nullptr);
  return Vec2(k_.fx * d.x() + k_.cx, k_.fy * d.y() + k_.cy);
}

Vec2 PinholeCamera::pixelToNormalized(const Vec2& pixel) const {
  const Vec2 target((pixel.x() - k_.cx) / k_.fx, (pixel.y() - k_.cy) / k_.fy);
  if (k_.distortion.isZero()) return target;
  // Newton's method on distort(p) = target, from the undistorted guess; converges to
  // machine precision in a few steps for any lens OpenCV's model describes sensibly.
  Vec2 p = target;
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d J;
    const Vec2 r = distort(k_.distortion, p, &J) - target;
    if (r.squaredNorm() < 1e-30) break;
    p -= J.partialPivLu().solve(r);
  }
  return p;
}

Projection PinholeCamera::project(const Vec3& d) const {
  Projection out;
  if (!(d.z() < 0)) return out;  // also rejects NaN
  const Vec2 xy(d.x() / -d.z(), -d.y() / -d.z());
  out.pixel = normalizedToPixel(xy);
  out.status = isInside(out.pixel) ? ProjectionStatus::kInImage : ProjectionStatus::kOutsideImage;
  return out;
}

Vec3 PinholeCamera::backProject(const Vec2& pixel) const {
  const Vec2 xy = pixelToNormalized(pixel);
  return Vec3(xy.x(), -xy.y(), -1.0).normalized();
}

bool PinholeCamera::isInside(const Vec2& p, double marginPx) const {
  return p.x() >= -0.5 + marginPx && p.y() >= -0.5 + marginPx &&
         p.x() < k_.width - 0.5 - marginPx && p.y() < k_.height - 0.5 - marginPx;
}

}  // namespace vantage
