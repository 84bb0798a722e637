#include "core/vision/view_registration.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vantage {

namespace {

constexpr int kPointsPerArc = 5;
constexpr int kIterations = 3;

std::string degText(double deg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f deg", deg);
  return buf;
}

Mat3 exp3(const Vec3& w) {
  const double a = w.norm();
  return a < 1e-15 ? Mat3::Identity() : Mat3(Eigen::AngleAxisd(a, w / a));
}

// Points along the seen arc, on the seen circle, in the camera frame.
std::vector<Vec3> arcPoints(const Mat3& R0, const CircleObservation& o) {
  const Vec3 n = o.seenNormalW.normalized();
  auto onCircle = [&n](const Vec3& d) { return (d - d.dot(n) * n).normalized(); };
  const Vec3 a = onCircle(o.seenFromW), b = onCircle(o.seenToW);
  const double arc = std::atan2(a.cross(b).norm(), a.dot(b));
  const Vec3 axis = a.cross(b).norm() > 1e-12 ? Vec3(a.cross(b).normalized()) : n;
  std::vector<Vec3> out;
  for (int k = 0; k < kPointsPerArc; ++k)
    out.push_back(R0 * (Eigen::AngleAxisd(arc * k / (kPointsPerArc - 1), axis) * a));
  return out;
}

struct Solution {
  Mat3 R;
  Mat3 information;               // of the arcs alone (1/rad^2)
  std::vector<double> arcRmsRad;  // per arc, after
};

// Axes the arcs pin to better than maxAxisSigmaDeg: the eigenvalues of their information
// (1/rad^2) above 1 / sigma^2.
double observedThreshold(const ViewRegistrationOptions& o) {
  return 1.0 / std::pow(degToRad(o.maxAxisSigmaDeg), 2);
}

int observedAxes(const Mat3& information, const ViewRegistrationOptions& o) {
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(information);
  return static_cast<int>((eig.eigenvalues().array() > observedThreshold(o)).count());
}

// Gauss-Newton on R = exp(omega) R0 over the points' distances from their traced circles,
// each step only along the axes the arcs observe (the rest stay R0's).
Solution solve(const Mat3& R0, const std::vector<CircleObservation>& circles,
               const std::vector<std::vector<Vec3>>& points, const ViewRegistrationOptions& o) {
  Solution s{R0, Mat3::Zero(), {}};
  for (int it = 0; it < kIterations; ++it) {
    Vec3 g = Vec3::Zero();
    s.information.setZero();
    for (size_t i = 0; i < circles.size(); ++i) {
      // The points of one arc share the fit's error: together they count as two points.
      const double sigma =
          std::max(circles[i].rmsPx, o.pointFloorPx) * o.radPerPx * std::sqrt(kPointsPerArc / 2.0);
      const double w = 1.0 / (sigma * sigma);
      const Vec3 m = s.R * circles[i].tracedW.normalized();  // the traced circle, camera
      for (const Vec3& c : points[i]) {
        const Vec3 J = m.cross(c);  // d(m . c)/d(omega) for R <- exp(omega) R
        s.information += w * J * J.transpose();
        g -= w * J * m.dot(c);
      }
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(s.information);
    Vec3 step = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const double lambda = eig.eigenvalues()(k);
      if (lambda <= observedThreshold(o)) continue;
      const Vec3 v = eig.eigenvectors().col(k);
      step += v * (v.dot(g) / lambda);
    }
    s.R = exp3(step) * s.R;
  }
  for (size_t i = 0; i < circles.size(); ++i) {
    const Vec3 m = s.R * circles[i].tracedW.normalized();
    double sq = 0;
    for (const Vec3& c : points[i]) sq += std::pow(m.dot(c), 2);
    s.arcRmsRad.push_back(std::sqrt(sq / points[i].size()));
  }
  return s;
}

}  // namespace

ViewRegistration registerView(const Mat3& R0_VW, const std::vector<CircleObservation>& circles,
                              const ViewRegistrationOptions& options) {
  ViewRegistration out;
  out.R_VW = R0_VW;
  std::vector<CircleObservation> used = circles;
  std::vector<std::vector<Vec3>> points;
  for (const CircleObservation& c : used) points.push_back(arcPoints(R0_VW, c));
  while (!used.empty()) {
    const Solution s = solve(R0_VW, used, points, options);
    // Each arc against the solution of the others (its own pull taken out, so that an
    // outlier cannot hide by bending the fit towards it), where the others observe as many
    // axes; else, and of 2, against the joint fit.
    std::vector<double> offRad = s.arcRmsRad;
    if (used.size() > 2) {
      for (size_t i = 0; i < used.size(); ++i) {
        std::vector<CircleObservation> others = used;
        std::vector<std::vector<Vec3>> otherPoints = points;
        others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
        otherPoints.erase(otherPoints.begin() + static_cast<std::ptrdiff_t>(i));
        const Solution without = solve(R0_VW, others, otherPoints, options);
        // Without it, an axis only it observed would be the sensor's: then its own fit.
        if (observedAxes(without.information, options) < observedAxes(s.information, options))
          continue;
        const Vec3 m = without.R * used[i].tracedW.normalized();
        double sq = 0;
        for (const Vec3& c : points[i]) sq += std::pow(m.dot(c), 2);
        offRad[i] = std::sqrt(sq / points[i].size());
      }
    }
    const auto worst = std::max_element(offRad.begin(), offRad.end());
    if (radToDeg(*worst) > options.maxArcRmsDeg) {
      if (used.size() <= 2) {
        out.why = "the traced edges seen disagree (" + degText(radToDeg(*worst)) +
                  " from their circles): nothing says which is right";
        return out;
      }
      // An edge fitted to another one nearby, or not where it was traced: without it.
      const auto k = worst - offRad.begin();
      used.erase(used.begin() + k);
      points.erase(points.begin() + k);
      continue;
    }
    out.circles = static_cast<int>(used.size());
    double sq = 0;
    for (double r : s.arcRmsRad) sq += r * r;
    out.rmsDeg = radToDeg(std::sqrt(sq / s.arcRmsRad.size()));
    out.axes = observedAxes(s.information, options);
    out.correctionDeg = radToDeg(Eigen::AngleAxisd(s.R * R0_VW.transpose()).angle());
    if (out.correctionDeg > options.maxCorrectionDeg) {
      out.why = "the traced edges would turn the view by " + degText(out.correctionDeg) +
                ": not believed";
      return out;
    }
    out.ok = true;
    out.R_VW = s.R;
    return out;
  }
  out.why = "no traced edge seen";
  return out;
}

}  // namespace vantage
