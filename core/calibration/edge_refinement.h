// Beyond the paper: theta_SV (and optionally the whole mounting) from the image itself. The
// wireframe is drawn over frames the head looked at, with the sensor's output at each, and
// the calibration is moved until its lines sit on the image's edges
// (core/vision/wireframe_alignment). No ground truth and no clicks: what an operator in the
// field has.
//
// Why it is hard: after the alignment of paper 5.2 a theta_SV error of d tilts the drawn
// view by about d times the head's tilt (pitch or roll, in radians), so the lines move only
// where the head is not level, and a 0.2 deg error at 15 deg of roll is 0.05 deg (0.6 px).
// A model traced by hand is off by about as much, line by line, so each segment's own error
// (an offset and a tilt across it, constant over the views) is fitted alongside: theta_SV
// is then what changes between views of different tilt (docs/calibration.md).
#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/calibration/calibration_assistant.h"
#include "core/sensor/sensor_calibration.h"
#include "core/vision/wireframe.h"
#include "core/vision/wireframe_alignment.h"

namespace vantage {

// A frame the head looked at, with the sensor's output at its time.
struct EdgeView {
  int64_t tNs = 0;
  cv::Mat smoothed;  // smoothedForAlignment(frame)
  Mat3 R_ST = Mat3::Identity();
  // The sensor's azimuth turned through since some fixed moment (unwrapped: a whole turn
  // counts 360): a gyro's scale error grows with it (EdgeAzimuthModel::kDriftAndTurn).
  double azimuthTurnedDeg = 0.0;
};

EdgeView makeEdgeView(int64_t tNs, const cv::Mat& frame, const Mat3& R_ST,
                      double azimuthTurnedDeg = 0.0);

// The sensor's azimuth error between the views, fitted alongside (its pitch and roll are
// held to gravity; the azimuth drifts and a gyro's scale error grows with each turn).
enum class EdgeAzimuthModel {
  kNone,          // the sensor's azimuth is right in every view
  kDriftAndTurn,  // an offset, a drift in time and a scale error of the angle turned
  kPerView,       // any azimuth error per view (costs theta_SV precision)
};

// The alignment score: how far the drawn lines lie from the image's edges.
struct EdgeScoreOptions {
  AlignmentOptions alignment;
  // An offset counts at most this much, and a sample with no edge within reach counts this
  // much: a line drawn over flat sky is a bad line, not a missing one.
  double truncatePx = 4.0;
};

struct EdgeScore {
  double meanPx = 0.0;  // mean truncated offset; truncatePx when nothing was drawn
  int samples = 0;      // samples drawn inside the image
  int withEdge = 0;     // of which an edge was found
};

// The score of the models drawn at R_VW over one frame.
EdgeScore edgeScore(const std::vector<Wireframe>& models, const PinholeCamera& camera,
                    const Mat3& R_VW, const Vec3& viewpointW, const cv::Mat& smoothed,
                    const EdgeScoreOptions& options = {});
// Pooled over views with the calibrated sensor at each.
EdgeScore edgeScore(const std::vector<Wireframe>& models, const PinholeCamera& camera,
                    const SensorCalibration& calibration, const std::vector<EdgeView>& views,
                    const Vec3& viewpointW, const EdgeScoreOptions& options = {});

struct EdgeFitOptions {
  CalibrationRefinement refinement = CalibrationRefinement::kThetaSV;
  // Each segment's own error fitted alongside: 0 none, 1 an offset, 2 an offset and a tilt
  // (px across the segment, constant over the views).
  int segmentTerms = 2;
  double segmentPriorPx = 3.0;  // 1 sigma of those terms (keeps a segment seen once bounded)
  EdgeAzimuthModel azimuthModel = EdgeAzimuthModel::kDriftAndTurn;
  // theta_SV is first scanned within +-scanHalfRangeDeg of the start in scanStepDeg steps
  // for the best alignment score (0: no scan).
  double scanHalfRangeDeg = 6.0;
  double scanStepDeg = 0.5;
  // The edge search's reach (+-px) per iteration; the last one repeats.
  std::vector<double> searchPx = {20.0, 20.0, 12.0, 8.0, 6.0};
  int maxIterations = 15;
  double huberSigmas = 1.5;   // residuals beyond this many robust sigmas are down-weighted
  double rejectSigmas = 4.0;  // and beyond this many are left out
  int minViews = 4;
  int minSamples = 60;         // edges found over all views at the starting calibration
  double maxStepDeg = 0.5;     // one step's change of an angle is clamped to this
  double toleranceDeg = 1e-3;  // settled when no angle moves more than this in a step
  double minSigmaPx = 0.25;    // the residuals' scale is taken as at least this (edge noise)
  bool jackknife = true;       // the fit again without each view, for sigmaJackknifeDeg
  AlignmentOptions alignment;
  EdgeScoreOptions score;
  // Asked between steps; true stops the fit ("cancelled"), e.g. when the tool closes.
  std::function<bool()> cancelled;
  std::string check() const;
};

struct EdgeFit {
  bool ok = false;
  std::string problem;            // when !ok: why (too few views, no edges, ...)
  SensorCalibration calibration;  // the fitted calibration (the initial one when !ok)
  // theta_SV's 1 sigma: the largest of the covariance's and the two jackknifes'.
  double thetaSVSigmaDeg = 0.0;
  // From the fit's covariance, robust to the residuals' correlation along a segment (all
  // samples of one segment are one cluster).
  double sigmaCovarianceDeg = 0.0;
  double sigmaJackknifeDeg = 0.0;         // the spread of the fits leaving one view out
  double sigmaSegmentJackknifeDeg = 0.0;  // ... leaving one segment of the models out
  double phiSVSigmaDeg = 0.0, psiSVSigmaDeg = 0.0, thetaTWSigmaDeg = 0.0;  // kFull, covariance
  EdgeScore scoreBefore, scoreAfter;  // the alignment score over the views
  double rmsAfterPx = 0.0;            // the fit's residual (segments' own errors removed)
  int views = 0;
  int samples = 0;  // used in the last iteration
  int iterations = 0;
  double pitchSpreadDeg = 0.0, rollSpreadDeg = 0.0;  // of the views, as the fit saw them
};

// Gauss-Newton with robust weights from `initial`, the edges searched again at every
// iteration: theta_SV (theta_TW following by eq. 11) or the whole mounting.
EdgeFit fitToEdges(const CameraIntrinsics& camera, const SensorCalibration& initial,
                   const std::vector<EdgeView>& views, const std::vector<Wireframe>& models,
                   const Vec3& viewpointW, const EdgeFitOptions& options = {});

}  // namespace vantage
