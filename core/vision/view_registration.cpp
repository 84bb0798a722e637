#include "core/vision/view_registration.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vantage {

namespace {

std::string degText(double deg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f deg", deg);
  return buf;
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return radToDeg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

}  // namespace

ViewRegistration registerView(const Mat3& R0_VW, const std::vector<CircleObservation>& circles,
                              const ViewRegistrationOptions& options) {
  ViewRegistration out;
  out.R_VW = R0_VW;
  out.circles = static_cast<int>(circles.size());
  if (circles.empty()) {
    out.why = "no traced edge seen";
    return out;
  }
  double spreadDeg = 0;
  for (size_t i = 0; i < circles.size(); ++i)
    for (size_t j = i + 1; j < circles.size(); ++j) {
      const double a = angleDeg(circles[i].tracedW, circles[j].tracedW);
      spreadDeg = std::max(spreadDeg, std::min(a, 180.0 - a));
    }
  Mat3 R;
  if (spreadDeg < options.minSpreadDeg) {
    // Circles alike (one edge, or edges that run alike, e.g. roof lines): the turn about
    // their common normal is not observed and stays the sensor's; the smallest rotation
    // carries their mean normal onto the seen one.
    Vec3 traced = Vec3::Zero(), seen = Vec3::Zero();
    for (const CircleObservation& o : circles) {
      const double side = o.tracedW.dot(circles.front().tracedW) < 0 ? -1.0 : 1.0;
      traced += side * o.weight * o.tracedW.normalized();
      seen += side * o.weight * (R0_VW * o.seenW.normalized());
    }
    const Mat3 Q = Eigen::Quaterniond::FromTwoVectors(R0_VW * traced, seen).toRotationMatrix();
    R = Q * R0_VW;
    out.axes = 2;
  } else {
    // Wahba: maximise sum w (R t) . c with c = R0 s, the seen normal in the camera frame.
    Mat3 H = Mat3::Zero();
    for (const CircleObservation& o : circles)
      H += o.weight * (R0_VW * o.seenW.normalized()) * o.tracedW.normalized().transpose();
    const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 D = Mat3::Identity();
    D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    R = svd.matrixU() * D * svd.matrixV().transpose();
    out.axes = 3;
  }
  double sumSq = 0, sumW = 0;
  for (const CircleObservation& o : circles) {
    const double e = angleDeg(R * o.tracedW.normalized(), R0_VW * o.seenW.normalized());
    sumSq += o.weight * e * e;
    sumW += o.weight;
  }
  out.rmsDeg = std::sqrt(sumSq / sumW);
  out.correctionDeg = radToDeg(Eigen::AngleAxisd(R * R0_VW.transpose()).angle());
  if (out.correctionDeg > options.maxCorrectionDeg) {
    out.why =
        "the traced edges would turn the view by " + degText(out.correctionDeg) + ": not believed";
    return out;
  }
  if (out.rmsDeg > options.maxRmsDeg) {
    if (circles.size() > 2) {
      // One edge fitted to another edge nearby: without the one that agrees least.
      size_t worst = 0;
      double worstDeg = -1;
      for (size_t i = 0; i < circles.size(); ++i) {
        const double e =
            angleDeg(R * circles[i].tracedW.normalized(), R0_VW * circles[i].seenW.normalized());
        if (e > worstDeg) worst = i, worstDeg = e;
      }
      std::vector<CircleObservation> rest = circles;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(worst));
      return registerView(R0_VW, rest, options);
    }
    out.why = "the traced edges disagree (rms " + degText(out.rmsDeg) + ")";
    return out;
  }
  out.ok = true;
  out.R_VW = R;
  return out;
}

}  // namespace vantage
