#include "core/calibration/edge_refinement.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <utility>

namespace vantage {

namespace {

constexpr double kEpsDeg = 1e-3;  // finite-difference step

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The calibration with the global parameters' increments applied: theta_SV (theta_TW
// following by eq. 11) and, for kFull, phi_SV, psi_SV and theta_TW's own change.
SensorCalibration withGlobal(const SensorCalibration& c0, const double* g, bool full) {
  SensorCalibration c = c0;
  c.setThetaSV(c0.thetaSVDeg + g[0]);
  if (full) {
    c.phiSVDeg += g[1];
    c.psiSVDeg += g[2];
    c.thetaTWDeg = wrapDeg(c.thetaTWDeg + g[3]);
  }
  return c;
}

// One edge sample as an equation: measured offset y = sum of j's (column, value) times the
// parameters (the global ones as increments, the segments' terms as totals).
struct Row {
  int segment = 0;  // over all models
  double y = 0.0;
  std::vector<std::pair<int, double>> j;
};

struct Solution {
  Eigen::VectorXd x;
  Eigen::MatrixXd H;  // the weighted normal matrix with the priors
  std::vector<double> weights;
  std::vector<double> residuals;
  double sigmaPx = 0.0;
};

// Iteratively reweighted least squares (Huber, far outliers left out) over the rows, with a
// zero-mean prior of variance priorVar[c] on column c (its unit squared; 0: none).
Solution solveRobust(const std::vector<Row>& rows, int columns, const std::vector<double>& priorVar,
                     const EdgeFitOptions& options) {
  Solution s;
  s.weights.assign(rows.size(), 1.0);
  s.residuals.resize(rows.size());
  std::vector<double> abs0;
  for (const Row& r : rows) abs0.push_back(std::abs(r.y));
  s.sigmaPx = std::max(1.4826 * median(abs0), options.minSigmaPx);
  // The residuals of a fit with many parameters are smaller than the noise.
  const double n = static_cast<double>(rows.size());
  const double dof = n > columns + 1 ? std::sqrt(n / (n - columns)) : 1.0;
  for (int pass = 0; pass < 6; ++pass) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(columns, columns);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(columns);
    for (size_t i = 0; i < rows.size(); ++i) {
      const double w = s.weights[i];
      if (w <= 0) continue;
      for (const auto& [ca, va] : rows[i].j) {
        b(ca) += w * va * rows[i].y;
        for (const auto& [cb, vb] : rows[i].j) H(ca, cb) += w * va * vb;
      }
    }
    const double sigma2 = s.sigmaPx * s.sigmaPx;
    for (int c = 0; c < columns; ++c) {
      if (priorVar[static_cast<size_t>(c)] > 0)
        H(c, c) += sigma2 / priorVar[static_cast<size_t>(c)];
      if (H(c, c) <= 1e-12) H(c, c) = 1.0;  // a column no row reaches stays at zero
    }
    s.x = H.ldlt().solve(b);
    s.H = H;
    std::vector<double> absr;
    for (size_t i = 0; i < rows.size(); ++i) {
      double pred = 0;
      for (const auto& [c, v] : rows[i].j) pred += v * s.x(c);
      s.residuals[i] = rows[i].y - pred;
      absr.push_back(std::abs(s.residuals[i]));
    }
    s.sigmaPx = std::max(1.4826 * median(absr) * dof, options.minSigmaPx);
    for (size_t i = 0; i < rows.size(); ++i) {
      const double z = absr[i] / s.sigmaPx;
      s.weights[i] = z > options.rejectSigmas  ? 0.0
                     : z > options.huberSigmas ? options.huberSigmas / z
                                               : 1.0;
    }
  }
  return s;
}

}  // namespace

std::string EdgeFitOptions::check() const {
  if (segmentTerms < 0 || segmentTerms > 2) return "segmentTerms must be 0, 1 or 2";
  if (!(segmentPriorPx > 0)) return "segmentPriorPx must be positive";
  if (searchPx.empty()) return "searchPx must not be empty";
  for (double s : searchPx)
    if (!(s >= 1.0 && s <= 100.0)) return "searchPx must be within [1, 100] px";
  if (maxIterations < 1) return "maxIterations must be at least 1";
  if (!(huberSigmas > 0) || !(rejectSigmas > huberSigmas))
    return "huberSigmas must be positive and below rejectSigmas";
  if (minViews < 1 || minSamples < 1) return "minViews and minSamples must be at least 1";
  if (!(maxStepDeg > 0)) return "maxStepDeg must be positive";
  if (!(toleranceDeg > 0) || !(minSigmaPx > 0))
    return "toleranceDeg and minSigmaPx must be positive";
  if (!(scanHalfRangeDeg >= 0) || (scanHalfRangeDeg > 0 && !(scanStepDeg > 0)))
    return "scanHalfRangeDeg must not be negative, and scanStepDeg positive with a scan";
  return "";
}

EdgeView makeEdgeView(int64_t tNs, const cv::Mat& frame, const Mat3& R_ST,
                      double azimuthTurnedDeg) {
  return EdgeView{tNs, smoothedForAlignment(frame), R_ST, azimuthTurnedDeg};
}

EdgeScore edgeScore(const std::vector<Wireframe>& models, const PinholeCamera& camera,
                    const Mat3& R_VW, const Vec3& viewpointW, const cv::Mat& smoothed,
                    const EdgeScoreOptions& options) {
  EdgeScore score;
  double sum = 0.0;
  for (const Wireframe& m : models) {
    for (const EdgeSample& e :
         edgeSamples(m, camera, R_VW, viewpointW, smoothed, options.alignment)) {
      ++score.samples;
      if (e.found) ++score.withEdge;
      sum += e.found ? std::min(std::abs(e.offsetPx), options.truncatePx) : options.truncatePx;
    }
  }
  score.meanPx = score.samples > 0 ? sum / score.samples : options.truncatePx;
  return score;
}

EdgeScore edgeScore(const std::vector<Wireframe>& models, const PinholeCamera& camera,
                    const SensorCalibration& calibration, const std::vector<EdgeView>& views,
                    const Vec3& viewpointW, const EdgeScoreOptions& options) {
  EdgeScore pooled;
  double sum = 0.0;
  for (const EdgeView& v : views) {
    const EdgeScore s = edgeScore(models, camera, calibration.viewFromSensor(v.R_ST), viewpointW,
                                  v.smoothed, options);
    pooled.samples += s.samples;
    pooled.withEdge += s.withEdge;
    sum += s.meanPx * s.samples;
  }
  pooled.meanPx = pooled.samples > 0 ? sum / pooled.samples : options.truncatePx;
  return pooled;
}

namespace {

// The fit's state and its equations: the global parameters (theta_SV, and for kFull phi_SV,
// psi_SV and theta_TW's own change) and the nuisance ones (the sensor's azimuth error, each
// segment's own error).
class EdgeProblem {
 public:
  EdgeProblem(const PinholeCamera& camera, const SensorCalibration& initial,
              const std::vector<EdgeView>& views, const std::vector<Wireframe>& models,
              const Vec3& viewpointW, const EdgeFitOptions& options, int64_t referenceTNs,
              double referenceTurnedDeg)
      : camera_(camera),
        initial_(initial),
        views_(views),
        models_(models),
        viewpointW_(viewpointW),
        o_(options),
        full_(options.refinement == CalibrationRefinement::kFull) {
    for (const Wireframe& m : models) {
      segmentBase_.push_back(segments_);
      segments_ += static_cast<int>(m.segments.size());
    }
    G = full_ ? 4 : 1;
    // Each view's azimuth error is azBasis (view x V) times the azimuth parameters.
    const int nViews = static_cast<int>(views.size());
    switch (o_.azimuthModel) {
      case EdgeAzimuthModel::kNone:
        V = 0;
        break;
      case EdgeAzimuthModel::kPerView:
        V = nViews;
        azBasis = Eigen::MatrixXd::Identity(nViews, nViews);
        break;
      case EdgeAzimuthModel::kDriftAndTurn:
        // Minutes since and 100 deg turned since the reference, for well scaled columns.
        V = 3;
        azBasis.resize(nViews, 3);
        for (int v = 0; v < nViews; ++v) {
          const EdgeView& e = views[static_cast<size_t>(v)];
          azBasis(v, 0) = 1.0;
          azBasis(v, 1) = static_cast<double>(e.tNs - referenceTNs) / 60e9;
          azBasis(v, 2) = (e.azimuthTurnedDeg - referenceTurnedDeg) / 100.0;
        }
        break;
    }
    S = o_.segmentTerms;
    colView = G, colSegment = G + V;
    columns = colSegment + S * segments_;
    priorVar.assign(static_cast<size_t>(columns), 0.0);
    for (int c = colSegment; c < columns; ++c)
      priorVar[static_cast<size_t>(c)] = o_.segmentPriorPx * o_.segmentPriorPx;
    for (int c = colView; c < colSegment; ++c) priorVar[static_cast<size_t>(c)] = 1.0;  // deg^2
    azimuth.assign(static_cast<size_t>(V), 0.0);
  }

  SensorCalibration calibration() const { return withGlobal(initial_, g, full_); }

  // One row per edge found along the drawn wireframe at the current state; drawn counts the
  // samples drawn, found or not.
  std::vector<Row> rows(double searchPx, int* drawn = nullptr) const {
    AlignmentOptions alignment = o_.alignment;
    alignment.searchPx = searchPx;
    const SensorCalibration c = calibration();
    std::vector<Row> out;
    int count = 0;
    for (size_t vi = 0; vi < views_.size(); ++vi) {
      const EdgeView& v = views_[vi];
      const double az = viewAzimuthDeg(static_cast<int>(vi));
      const Mat3 R = c.viewFromSensor(v.R_ST) * Ry(az);
      // The drawn orientation with each global parameter stepped either way.
      std::vector<std::pair<Mat3, Mat3>> Rg;
      for (int k = 0; k < G; ++k) {
        double gp[4] = {g[0], g[1], g[2], g[3]}, gm[4] = {g[0], g[1], g[2], g[3]};
        gp[k] += kEpsDeg, gm[k] -= kEpsDeg;
        Rg.emplace_back(withGlobal(initial_, gp, full_).viewFromSensor(v.R_ST) * Ry(az),
                        withGlobal(initial_, gm, full_).viewFromSensor(v.R_ST) * Ry(az));
      }
      const Mat3 RazP = c.viewFromSensor(v.R_ST) * Ry(az + kEpsDeg);
      const Mat3 RazM = c.viewFromSensor(v.R_ST) * Ry(az - kEpsDeg);
      for (size_t mi = 0; mi < models_.size(); ++mi) {
        const Wireframe& model = models_[mi];
        for (const EdgeSample& e :
             edgeSamples(model, camera_, R, viewpointW_, v.smoothed, alignment)) {
          ++count;
          if (!e.found) continue;
          const Vec3& d = e.directionW;
          // The sample's move along its normal per unit of a parameter.
          auto along = [&](const Mat3& Ra, const Mat3& Rb, double eps) {
            const Projection pa = camera_.project(Ra * d), pb = camera_.project(Rb * d);
            if (pa.status == ProjectionStatus::kBehindCamera ||
                pb.status == ProjectionStatus::kBehindCamera)
              return 0.0;
            return e.normal.dot(pa.pixel - pb.pixel) / (2 * eps);
          };
          Row row;
          row.segment = segmentBase_[mi] + e.segment;
          row.y = e.offsetPx;
          for (int k = 0; k < G; ++k)
            row.j.emplace_back(k, along(Rg[k].first, Rg[k].second, kEpsDeg));
          if (V > 0) {
            const double dAz = along(RazP, RazM, kEpsDeg);
            for (int k = 0; k < V; ++k)
              if (const double b = azBasis(static_cast<int>(vi), k); b != 0.0)
                row.j.emplace_back(colView + k, dAz * b);
          }
          if (S >= 1) row.j.emplace_back(colSegment + S * row.segment, 1.0);
          if (S >= 2)
            row.j.emplace_back(colSegment + S * row.segment + 1, 2.0 * e.alongSegment - 1.0);
          out.push_back(std::move(row));
        }
      }
    }
    if (drawn) *drawn = count;
    return out;
  }

  // Solves the rows; with fixGlobal the global parameters stay.
  Solution solve(const std::vector<Row>& rows, bool fixGlobal) const {
    std::vector<double> prior = priorVar;
    if (fixGlobal)
      for (int c = 0; c < colView; ++c) prior[static_cast<size_t>(c)] = 1e-12;
    return solveRobust(rows, columns, prior, o_);
  }

  // Adds the solution's increments (the angles' clamped to stepLimitDeg); returns the
  // largest change of theta_SV and of the others.
  std::pair<double, double> apply(const Solution& s, double stepLimitDeg) {
    double global = 0.0, other = 0.0;
    for (int k = 0; k < G; ++k) {
      const double step = std::clamp(s.x(k), -stepLimitDeg, stepLimitDeg);
      g[k] += step;
      (k == 0 ? global : other) = std::max(k == 0 ? global : other, std::abs(step));
    }
    for (int k = 0; k < V; ++k) {
      const double step = std::clamp(s.x(colView + k), -stepLimitDeg, stepLimitDeg);
      azimuth[static_cast<size_t>(k)] += step;
      other = std::max(other, std::abs(step));
    }
    return {global, other};
  }

  // The profile of the fit at theta_SV increment d: the nuisance parameters fitted from
  // scratch with the rest held, then the mean over the drawn samples of the squared
  // residual in sigmas, capped (an edge not found counts the cap).
  double profileCost(double d) {
    g[0] = d;
    for (int k = 1; k < 4; ++k) g[k] = 0.0;
    std::fill(azimuth.begin(), azimuth.end(), 0.0);
    for (double searchPx : {o_.searchPx.front(), o_.searchPx.back()}) {
      const std::vector<Row> r = rows(searchPx);
      if (r.empty()) break;
      apply(solve(r, true), o_.maxStepDeg);
    }
    int drawn = 0;
    const std::vector<Row> r = rows(o_.searchPx.back(), &drawn);
    if (drawn == 0) return 1e9;
    const Solution s = solve(r, true);
    const double cap = o_.rejectSigmas * o_.rejectSigmas;
    double sum = cap * static_cast<double>(drawn - static_cast<int>(r.size()));
    for (double res : s.residuals)
      sum += std::min(res * res / (o_.minSigmaPx * o_.minSigmaPx), cap);
    return sum / drawn;
  }

  // The azimuth error of view v (deg) for the current parameters.
  double viewAzimuthDeg(int v) const {
    double az = 0.0;
    for (int k = 0; k < V; ++k) az += azBasis(v, k) * azimuth[static_cast<size_t>(k)];
    return az;
  }

  double g[4] = {0, 0, 0, 0};   // the global parameters' increments (deg)
  std::vector<double> azimuth;  // the azimuth model's parameters
  Eigen::MatrixXd azBasis;
  std::vector<double> priorVar;
  int G = 1, V = 0, S = 0, colView = 0, colSegment = 0, columns = 0;

 private:
  const PinholeCamera& camera_;
  SensorCalibration initial_;
  const std::vector<EdgeView>& views_;
  const std::vector<Wireframe>& models_;
  Vec3 viewpointW_;
  const EdgeFitOptions& o_;
  bool full_;
  std::vector<int> segmentBase_;
  int segments_ = 0;
};

struct GaussNewtonResult {
  bool ok = false;
  int iterations = 0;
  std::vector<Row> rows;  // of the last iteration
  Solution solution;
};

// Gauss-Newton from the problem's state, the edges searched again at each iteration with
// the schedule's reach (the last one repeating). The step limit halves whenever theta_SV's
// step turns back (edges that flip between two associations).
GaussNewtonResult gaussNewton(EdgeProblem& p, const std::vector<double>& schedule,
                              const EdgeFitOptions& o) {
  GaussNewtonResult r;
  double limit = o.maxStepDeg, lastStep = 0.0;
  for (int it = 0; it < o.maxIterations; ++it) {
    if (o.cancelled && o.cancelled()) return r;
    const size_t k = std::min(static_cast<size_t>(it), schedule.size() - 1);
    std::vector<Row> rows = p.rows(schedule[k]);
    if (static_cast<int>(rows.size()) < o.minSamples) return r;
    r.solution = p.solve(rows, false);
    r.rows = std::move(rows);
    r.iterations = it + 1;
    const double step = std::clamp(r.solution.x(0), -limit, limit);
    if (step * lastStep < 0) limit *= 0.5;
    lastStep = step;
    const auto [global, other] = p.apply(r.solution, limit);
    const bool settled =
        k + 1 >= schedule.size() && global < o.toleranceDeg && other < 10 * o.toleranceDeg;
    if (settled) break;
  }
  r.ok = true;
  return r;
}

// The covariance of the parameters, robust to correlated residuals: H^-1 (sum over
// clusters of g g^T) H^-1 with each cluster's score g, the samples of one segment (in every
// view) a cluster: what is left of a segment's error after its own terms moves them together.
Eigen::MatrixXd clusterCovariance(const EdgeProblem& p, const GaussNewtonResult& r) {
  std::map<int, Eigen::VectorXd> score;
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const Row& row = r.rows[i];
    const double w = r.solution.weights[i];
    if (w <= 0) continue;
    const int cluster = row.segment;
    auto it = score.find(cluster);
    if (it == score.end()) it = score.emplace(cluster, Eigen::VectorXd::Zero(p.columns)).first;
    for (const auto& [c, v] : row.j) it->second(c) += w * v * r.solution.residuals[i];
  }
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(p.columns, p.columns);
  for (const auto& [cluster, gc] : score) B += gc * gc.transpose();
  const double nc = static_cast<double>(score.size());
  if (nc > 1) B *= nc / (nc - 1.0);
  const Eigen::MatrixXd Hinv =
      r.solution.H.ldlt().solve(Eigen::MatrixXd::Identity(p.columns, p.columns));
  return Hinv * B * Hinv;
}

// The jackknife's standard error from the leave-one-out estimates; 0 for fewer than two.
double jackknifeSigma(const std::vector<double>& estimates) {
  if (estimates.size() < 2) return 0.0;
  const double n = static_cast<double>(estimates.size());
  double mean = 0.0;
  for (double t : estimates) mean += t;
  mean /= n;
  double ss = 0.0;
  for (double t : estimates) ss += (t - mean) * (t - mean);
  return std::sqrt((n - 1.0) / n * ss);
}

}  // namespace

EdgeFit fitToEdges(const CameraIntrinsics& intrinsics, const SensorCalibration& initial,
                   const std::vector<EdgeView>& views, const std::vector<Wireframe>& models,
                   const Vec3& viewpointW, const EdgeFitOptions& options) {
  EdgeFit fit;
  fit.calibration = initial;
  fit.views = static_cast<int>(views.size());
  if (const std::string why = options.check(); !why.empty()) {
    fit.problem = "edge fit options: " + why;
    return fit;
  }
  const PinholeCamera camera(intrinsics);
  fit.scoreBefore = edgeScore(models, camera, initial, views, viewpointW, options.score);
  double largestTiltDeg = 0.0;
  if (!views.empty()) {
    double pitchLo = 1e9, pitchHi = -1e9, rollLo = 1e9, rollHi = -1e9;
    for (const EdgeView& v : views) {
      const Mat3 R_VW = initial.viewFromSensor(v.R_ST);
      const EulerZXY e = toEuler(R_VW);
      pitchLo = std::min(pitchLo, e.pitchDeg), pitchHi = std::max(pitchHi, e.pitchDeg);
      rollLo = std::min(rollLo, e.rollDeg), rollHi = std::max(rollHi, e.rollDeg);
      largestTiltDeg =
          std::max(largestTiltDeg, radToDeg(std::acos(std::clamp(R_VW(1, 1), -1.0, 1.0))));
    }
    fit.pitchSpreadDeg = pitchHi - pitchLo;
    fit.rollSpreadDeg = rollHi - rollLo;
  }
  if (fit.views < options.minViews) {
    fit.problem = std::to_string(fit.views) + " view(s) kept, at least " +
                  std::to_string(options.minViews) +
                  " needed: pause at several head orientations, looking up and down and "
                  "tilting the head";
    return fit;
  }
  if (fit.scoreBefore.withEdge < options.minSamples) {
    fit.problem = "the wireframe meets only " + std::to_string(fit.scoreBefore.withEdge) +
                  " image edges in these views (at least " + std::to_string(options.minSamples) +
                  " needed): look where the model has lines";
    return fit;
  }
  if (largestTiltDeg < 3.0) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the views lean at most %.1f deg from level: theta_SV shows only when the head "
                  "is not level; look up and down and tilt the head",
                  largestTiltDeg);
    fit.problem = text;
    return fit;
  }

  const int64_t referenceTNs = views.front().tNs;
  const double referenceTurnedDeg = views.front().azimuthTurnedDeg;
  EdgeProblem p(camera, initial, views, models, viewpointW, options, referenceTNs,
                referenceTurnedDeg);
  std::vector<double> schedule = options.searchPx;
  if (options.scanHalfRangeDeg > 0) {
    // A scan of theta_SV first, each step with the nuisance fitted: far from the answer the
    // edge search locks onto other edges and Gauss-Newton can run off. A parabola through
    // the best step and its neighbours starts Gauss-Newton.
    const int steps = static_cast<int>(std::ceil(options.scanHalfRangeDeg / options.scanStepDeg));
    std::vector<double> cost;
    for (int k = -steps; k <= steps; ++k) {
      if (options.cancelled && options.cancelled()) {
        fit.problem = "cancelled";
        return fit;
      }
      cost.push_back(p.profileCost(k * options.scanStepDeg));
    }
    const size_t best =
        static_cast<size_t>(std::min_element(cost.begin(), cost.end()) - cost.begin());
    double start = (static_cast<int>(best) - steps) * options.scanStepDeg;
    if (best > 0 && best + 1 < cost.size()) {
      const double denom = cost[best - 1] - 2 * cost[best] + cost[best + 1];
      if (denom > 0) start += 0.5 * options.scanStepDeg * (cost[best - 1] - cost[best + 1]) / denom;
    }
    p.profileCost(start);  // the nuisance at the start
    schedule = {options.searchPx.back()};
  }
  GaussNewtonResult gn = gaussNewton(p, schedule, options);
  if (!gn.ok) {
    fit.problem = options.cancelled && options.cancelled()
                      ? "cancelled"
                      : "the fit lost the edges: start from a theta_SV closer to the truth";
    return fit;
  }
  fit.iterations = gn.iterations;
  fit.calibration = p.calibration();

  const Eigen::MatrixXd cov = clusterCovariance(p, gn);
  for (double w : gn.solution.weights) fit.samples += w > 0;
  fit.sigmaCovarianceDeg = std::sqrt(std::max(cov(0, 0), 0.0));
  if (options.refinement == CalibrationRefinement::kFull) {
    fit.phiSVSigmaDeg = std::sqrt(std::max(cov(1, 1), 0.0));
    fit.psiSVSigmaDeg = std::sqrt(std::max(cov(2, 2), 0.0));
    fit.thetaTWSigmaDeg = std::sqrt(std::max(cov(3, 3), 0.0));
  }
  const int nViews = static_cast<int>(views.size());
  if (options.jackknife) {
    // The fit again without each view, then without each segment, from this fit's state: how
    // much one view or one line of the model moves theta_SV.
    auto refitWithout = [&](const std::vector<EdgeView>& someViews,
                            const std::vector<Wireframe>& someModels, int skippedView) {
      EdgeProblem q(camera, initial, someViews, someModels, viewpointW, options, referenceTNs,
                    referenceTurnedDeg);
      std::copy(p.g, p.g + 4, q.g);
      if (options.azimuthModel == EdgeAzimuthModel::kPerView) {
        for (int k = 0, j = 0; k < nViews; ++k)
          if (k != skippedView)
            q.azimuth[static_cast<size_t>(j++)] = p.azimuth[static_cast<size_t>(k)];
      } else {
        q.azimuth = p.azimuth;
      }
      return gaussNewton(q, {options.searchPx.back()}, options).ok ? std::optional(q.g[0])
                                                                   : std::nullopt;
    };
    std::vector<double> withoutView, withoutSegment;
    for (int skip = 0; skip < nViews && nViews >= 3; ++skip) {
      if (options.cancelled && options.cancelled()) break;
      std::vector<EdgeView> rest;
      for (int k = 0; k < nViews; ++k)
        if (k != skip) rest.push_back(views[static_cast<size_t>(k)]);
      if (const auto t = refitWithout(rest, models, skip)) withoutView.push_back(*t);
    }
    size_t segments = 0;
    for (const Wireframe& m : models) segments += m.segments.size();
    std::vector<bool> used(segments, false);
    for (const Row& r : gn.rows) used[static_cast<size_t>(r.segment)] = true;
    for (size_t mi = 0, base = 0; mi < models.size(); base += models[mi].segments.size(), ++mi) {
      for (size_t si = 0; si < models[mi].segments.size(); ++si) {
        if (options.cancelled && options.cancelled()) break;
        if (!used[base + si]) continue;
        std::vector<Wireframe> rest = models;
        rest[mi].segments.erase(rest[mi].segments.begin() + static_cast<std::ptrdiff_t>(si));
        if (const auto t = refitWithout(views, rest, -1)) withoutSegment.push_back(*t);
      }
    }
    if (options.cancelled && options.cancelled()) {
      fit.problem = "cancelled";
      return fit;
    }
    fit.sigmaJackknifeDeg = jackknifeSigma(withoutView);
    fit.sigmaSegmentJackknifeDeg = jackknifeSigma(withoutSegment);
  }
  fit.thetaSVSigmaDeg =
      std::max({fit.sigmaCovarianceDeg, fit.sigmaJackknifeDeg, fit.sigmaSegmentJackknifeDeg});
  double ss = 0.0, sw = 0.0;
  for (size_t i = 0; i < gn.rows.size(); ++i) {
    ss += gn.solution.weights[i] * gn.solution.residuals[i] * gn.solution.residuals[i];
    sw += gn.solution.weights[i];
  }
  fit.rmsAfterPx = sw > 0 ? std::sqrt(ss / sw) : 0.0;
  fit.scoreAfter = edgeScore(models, camera, fit.calibration, views, viewpointW, options.score);
  fit.ok = true;
  return fit;
}

}  // namespace vantage
